//! `secaflex study`.

use secaflex_model::paper::study;

use super::{create_dir, json_line, write};
use crate::args::StudyArgs;
use crate::progress::Bar;
use crate::Res;

/// Only `--spec` applies: the study runs its own cases at the spec's values.
pub fn run(a: &StudyArgs) -> Res<String> {
    a.model.accept_only(
        "study",
        &["--spec"],
        "the study runs its own techniques, counts and configurations at the spec's values",
    )?;
    let src = a.model.source()?;
    let bar = Bar::new("steps");
    let out = study::run_with(&src, &mut |p| {
        bar.println(&p.note);
        bar.update(p);
    })?;
    drop(bar);
    create_dir(&a.out)?;
    for (name, text) in out.files() {
        write(&a.out.join(name), text)?;
    }
    if a.json {
        let files: Vec<&str> = out.files().map(|(n, _)| n).collect();
        let claims: Vec<serde_json::Value> = out
            .claims
            .iter()
            .map(|c| {
                serde_json::json!({
                    "section": c.section,
                    "claim": c.claim,
                    "criterion": c.criterion,
                    "measured": c.measured,
                    "verdict": c.verdict.text(),
                })
            })
            .collect();
        return Ok(json_line(&serde_json::json!({
            "out": a.out.display().to_string(),
            "files": files,
            "claims": claims,
        })));
    }
    Ok(format!(
        "wrote {} and {} figures to {}\n",
        "report.md",
        out.figures.len(),
        a.out.display()
    ))
}
