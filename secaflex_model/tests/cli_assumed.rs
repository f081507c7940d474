//! `secaflex datasheet --technique assumed-modes` and `secaflex compare` as a user runs them:
//! the JSON contract with its new `skeleton` field, generated against dynamic, bad flags.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;
use support::{json, secaflex};

fn free_modes(v: &serde_json::Value) -> Vec<f64> {
    v["free_modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p[0].as_f64().unwrap().hypot(p[1].as_f64().unwrap()))
        .collect()
}

#[test]
fn generated_assumed_modes_models_match_the_evaluator_through_the_cli() {
    for skeleton in ["yokes", "rough"] {
        let base = [
            "datasheet",
            "--technique",
            "assumed-modes",
            "--skeleton",
            skeleton,
        ];
        let g = json(&[&base[..], &["--theta2", "45", "--json"]].concat());
        assert_eq!(g["technique"], "assumed-modes");
        assert_eq!(g["per_link"], 2);
        assert_eq!(g["skeleton"], skeleton);
        assert_eq!(g["n_dof"], 6);
        let d = json(
            &[
                &base[..],
                &["--theta2", "45", "--spec", "specs/secaflex.toml", "--json"],
            ]
            .concat(),
        );
        assert_eq!(d["skeleton"], skeleton);
        let (fg, fd) = (free_modes(&g), free_modes(&d));
        assert_eq!(fg.len(), fd.len());
        for (a, b) in fg.iter().zip(&fd) {
            assert!((a - b).abs() < 1e-9 * a, "{skeleton}: {a} vs {b}");
        }
    }
    // The fictitious contract is unchanged: no skeleton key.
    assert!(json(&["datasheet", "--json"]).get("skeleton").is_none());
}

#[test]
fn any_mode_count_from_a_spec_but_only_generated_counts_without() {
    let v = json(&[
        "datasheet",
        "--technique",
        "assumed-modes",
        "--modes",
        "3",
        "--spec",
        "specs/secaflex.toml",
        "--json",
    ]);
    assert_eq!(v["n_dof"], 8);
    // Without --spec, a count the spec does not generate is served by the evaluator on the
    // spec the generated models come from, and the output says so.
    let out = secaflex(&["datasheet", "--technique", "assumed-modes", "--modes", "3"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("no generated assumed-modes model with 3 per link")
            && text.contains("assumed2")
            && text.contains("dynamic model evaluated from specs/secaflex.toml"),
        "{text}"
    );
    let out = secaflex(&["datasheet", "--technique", "assumed-modes", "--modes", "0"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn compare_prints_both_skeletons_beside_both_references() {
    let out = secaflex(&["compare", "--theta2", "0"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    for row in [
        "fictitious 2 (paper's reference)",
        "fictitious 64 (converged)",
        "exact (dynamic stiffness)",
        "assumed 2, yokes skeleton",
        "assumed 2, rough skeleton",
        "yoke skeleton vs converged",
    ] {
        assert!(text.contains(row), "missing {row:?} in\n{text}");
    }
    let out = secaflex(&["compare", "--set", "nope=1"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn basis_and_bode_take_the_assumed_modes_models() {
    for skeleton in ["yokes", "rough"] {
        let out = secaflex(&[
            "basis",
            "--technique",
            "assumed-modes",
            "--modes",
            "2",
            "--skeleton",
            skeleton,
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.contains("assumed-modes 2/link"), "{text}");
    }
    let out = secaflex(&["bode", "--technique", "assumed-modes", "--tf", "nj22"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn loaded_shapes_through_the_cli_generated_and_evaluated() {
    let base = [
        "datasheet",
        "--technique",
        "assumed-modes",
        "--shapes",
        "loaded",
    ];
    let g = json(&[&base[..], &["--json"]].concat());
    assert_eq!(g["shapes"], "loaded");
    assert_eq!(g["skeleton"], "yokes");
    assert!(g.get("reduce").is_none());
    let d = json(&[&base[..], &["--spec", "specs/secaflex.toml", "--json"]].concat());
    assert_eq!(d["shapes"], "loaded");
    let (fg, fd) = (free_modes(&g), free_modes(&d));
    assert_eq!(fg.len(), fd.len());
    for (a, b) in fg.iter().zip(&fd) {
        assert!((a - b).abs() < 1e-9 * a, "{a} vs {b}");
    }
    // The free shapes say so; a bad family is a usage error, not a panic.
    let f = json(&["datasheet", "--technique", "assumed-modes", "--json"]);
    assert_eq!(f["shapes"], "free");
    let bad = secaflex(&[
        "datasheet",
        "--technique",
        "assumed-modes",
        "--shapes",
        "clamped",
    ]);
    assert!(!bad.status.success());
}
