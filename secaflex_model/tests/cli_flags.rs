//! The one command line: every analysis command takes the same model flags, refuses those
//! that do not apply (exit 2, naming the flag), prints JSON with `--json`, and reports clap's
//! errors on one line that keeps the missing argument names and the valid values.
#![allow(clippy::unwrap_used)]

use crate::support;

use std::path::PathBuf;

use support::{json, secaflex};

/// Runs `args`, which must fail with exit 2 and one line naming `flag`.
fn refused(args: &[&str], flag: &str) {
    let out = secaflex(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.starts_with("error:"), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(flag), "{args:?} should name {flag}: {err}");
}

#[test]
fn datasheet_refuses_the_flags_of_other_techniques() {
    refused(&["datasheet", "--modes", "3"], "--modes");
    refused(&["datasheet", "--skeleton", "rough"], "--skeleton");
    refused(&["datasheet", "--shapes", "loaded"], "--shapes");
    refused(&["datasheet", "--roots", "3"], "--roots");
    refused(
        &["datasheet", "--technique", "polynomial", "--springs", "3"],
        "--springs",
    );
    refused(
        &["datasheet", "--technique", "exact", "--modes", "2"],
        "--modes",
    );
    refused(&["datasheet", "--theta2", "0,45"], "--theta2");
}

#[test]
fn basis_refuses_an_inapplicable_flag() {
    refused(&["basis", "--skeleton", "rough"], "--skeleton");
    refused(&["basis", "--technique", "exact"], "--technique exact");
}

#[test]
fn bode_refuses_an_inapplicable_flag() {
    refused(
        &["bode", "--tf", "ne1", "--tip-curvature"],
        "--tip-curvature",
    );
}

#[test]
fn locus_refuses_an_inapplicable_flag_and_a_list() {
    refused(&["locus", "--theta2", "10"], "--theta2");
    refused(&["locus", "--springs", "1,2"], "--springs");
}

#[test]
fn compare_refuses_an_inapplicable_flag() {
    refused(&["compare", "--technique", "fictitious"], "--technique");
    refused(&["compare", "--joints", "flexible"], "--joints");
}

#[test]
fn convergence_refuses_an_inapplicable_flag() {
    refused(&["convergence", "--springs", "3"], "--springs");
}

#[test]
fn study_refuses_an_inapplicable_flag() {
    refused(&["study", "--theta2", "10"], "--theta2");
    refused(&["study", "--springs", "3"], "--springs");
    // `--set` applies, but not to the configuration angle each case sets itself, and each
    // name is checked before the minutes of computing.
    refused(&["study", "--set", "theta2=0.5"], "--set theta2");
    refused(&["study", "--set", "link9.ei=1"], "link9.ei");
}

#[test]
fn bench_refuses_an_inapplicable_flag() {
    refused(&["bench", "--spec", "specs/secaflex.toml"], "--spec");
    refused(&["bench", "--set", "payload.mass=1"], "--set");
}

#[test]
fn json_on_every_command_that_prints_results() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("secaflex-cli-flags-{}", std::process::id()));
    let study = dir.join("study");
    let study = study.to_str().unwrap();
    for args in [
        &["params", "--json"][..],
        &["datasheet", "--json"],
        &["basis", "--json"],
        &["bode", "--tf", "ne1", "--json"],
        &["locus", "--steps", "3", "--json"],
        &["compare", "--theta2", "0", "--json"],
        &["convergence", "--json"],
        &["bench", "--budget-ms", "1", "--points", "2", "--json"],
        &["study", "--out", study, "--json"],
    ] {
        let v = json(args);
        assert!(v.is_object(), "{args:?}: {v}");
    }
    // What each JSON holds, from what the command computed.
    let p = json(&["params", "--json"]);
    assert!(p["models"]
        .as_array()
        .unwrap()
        .iter()
        .any(|m| m["name"] == "fictitious2"));
    let b = json(&["bode", "--tf", "nj22", "--springs", "1,2", "--json"]);
    assert_eq!(b["curves"].as_array().unwrap().len(), 2);
    let l = json(&["locus", "--steps", "2", "--json"]);
    let thetas: Vec<f64> = l["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["theta2_deg"].as_f64().unwrap())
        .collect();
    assert!(
        thetas.contains(&0.0) && thetas.contains(&90.0),
        "{thetas:?}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn version_is_printed() {
    let out = secaflex(&["--version"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.starts_with("secaflex ") && text.contains(env!("CARGO_PKG_VERSION")),
        "{text}"
    );
}

#[test]
fn missing_arguments_are_named_on_the_one_line() {
    refused(&["bode"], "--tf");
    let out = secaflex(&["calibrate"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    for name in ["--spec", "--targets", "--free"] {
        assert!(err.contains(name), "{err}");
    }
}

#[test]
fn a_bad_enum_value_lists_the_valid_ones() {
    refused(&["datasheet", "--technique", "foo"], "--technique");
    let out = secaflex(&["datasheet", "--technique", "foo"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("fictitious, exact, assumed-modes, polynomial"),
        "{err}"
    );
}

#[test]
fn a_count_the_spec_does_not_generate_is_served_by_the_evaluator() {
    let out = secaflex(&["datasheet", "--springs", "64"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("dynamic model evaluated from specs/secaflex.toml")
            && text.contains("no generated fictitious model with 64 per link"),
        "{text}"
    );
    let out = secaflex(&["datasheet", "--springs", "64", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Two links, each with 64 springs: a rigid joint angle and 64 spring angles per link.
    assert_eq!(v["n_dof"], 2 * (64 + 1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no generated fictitious model"));
    // The same model as asked of the spec by name.
    assert_eq!(
        v,
        json(&[
            "datasheet",
            "--springs",
            "64",
            "--json",
            "--spec",
            "specs/secaflex.toml"
        ])
    );
}

#[test]
fn bench_takes_a_generated_model_by_name_or_by_technique() {
    let by_name = json(&[
        "bench",
        "--model",
        "fictitious1",
        "--budget-ms",
        "1",
        "--points",
        "2",
        "--json",
    ]);
    let by_technique = json(&[
        "bench",
        "--springs",
        "1",
        "--budget-ms",
        "1",
        "--points",
        "2",
        "--json",
    ]);
    assert_eq!(by_name["model"], "fictitious1");
    assert_eq!(by_technique["model"], "fictitious1");
    // A model the spec does not generate cannot be measured on the fixed-size path.
    let out = secaflex(&["bench", "--springs", "64"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("generated model"));
}

/// Every `.rs` file under `dir`.
fn rust_files(dir: &std::path::Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn clap_lives_only_in_the_binary() {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let bin = src.join("bin");
    let library: Vec<_> = files.iter().filter(|p| !p.starts_with(&bin)).collect();
    assert!(library.len() > 10, "{library:?}");
    for p in library {
        let text = std::fs::read_to_string(p).unwrap();
        assert!(!text.contains("clap"), "{} uses clap", p.display());
    }
}
