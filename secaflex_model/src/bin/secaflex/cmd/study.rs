//! `secaflex study`.

use secaflex_model::paper::study;

use super::{create_dir, json_line, write};
use crate::args::StudyArgs;
use crate::progress::Bar;
use crate::{Failure, Res};

/// Only `--spec` and `--set` apply: the study runs its own cases (techniques, counts,
/// configurations) at the spec's values with the `--set` overrides.
pub fn run(a: &StudyArgs) -> Res<String> {
    a.model.accept_only(
        "study",
        &["--spec", "--set"],
        "the study runs its own techniques, counts and configurations",
    )?;
    if a.model.set.iter().any(|(n, _)| n == "theta2") {
        return crate::usage(
            "--set theta2 does not apply to `secaflex study` (each case sets its own configuration)",
        );
    }
    let src = a.model.source()?;
    study::check_arm(&src)?;
    // Fail on an unwritable --out before the minutes of computing, not after.
    create_dir(&a.out)?;
    writable(&a.out)?;
    let bar = Bar::new("steps");
    let out = study::run_with(&src, &a.model.set, &mut |p| {
        bar.println(&p.note);
        bar.update(p);
    })?;
    drop(bar);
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

/// `Err` naming `dir` if a file cannot be created in it (a probe file, removed at once).
fn writable(dir: &std::path::Path) -> Res<()> {
    let probe = dir.join(".secaflex-write-probe");
    std::fs::write(&probe, b"")
        .and_then(|()| std::fs::remove_file(&probe))
        .map_err(|e| {
            Failure::Model(secaflex_model::Error::Request(format!(
                "cannot write in {}: {e}",
                dir.display()
            )))
        })
}
