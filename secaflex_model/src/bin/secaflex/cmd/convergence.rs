//! `secaflex convergence`.

use secaflex_model::model;
use secaflex_model::paper::convergence::{default_counts, Convergence};

use super::{create_dir, json_line, write};
use crate::args::ConvergenceArgs;
use crate::progress::Bar;
use crate::Res;

/// `--spec`, `--set` and one `--theta2` apply: every technique runs at counts 1 to 8.
pub fn run(a: &ConvergenceArgs) -> Res<String> {
    let m = &a.model;
    m.accept_only(
        "convergence",
        &["--spec", "--set", "--theta2"],
        "it runs every technique at counts 1 to 8",
    )?;
    m.single_values("convergence")?;
    let src = m.source()?;
    let arm = src.arm_for(&m.set)?;
    let p = model::params(&arm, &m.set, m.theta2.first().copied())?;
    let bar = Bar::new("models");
    let c = Convergence::run_with(&arm, &p, &default_counts(), &mut bar.callback())?;
    drop(bar);
    let mut table = c.table();
    if let Some(dir) = &a.out {
        create_dir(dir)?;
        write(&dir.join("convergence.txt"), &table)?;
        write(&dir.join("convergence.svg"), &c.svg()?)?;
        write(&dir.join("convergence.json"), &json_line(&c.to_json()))?;
        table.push_str(&format!(
            "wrote {0}/convergence.txt, {0}/convergence.svg, {0}/convergence.json\n",
            dir.display()
        ));
    }
    Ok(if a.json {
        json_line(&c.to_json())
    } else {
        table
    })
}
