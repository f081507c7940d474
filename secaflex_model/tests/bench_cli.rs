//! `secaflex bench`: runs briefly and prints the operations on both paths (no timing is
//! asserted: figures belong in the benchmark output, not in tests).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;
use support::secaflex;

#[test]
fn bench_json_lists_every_operation_with_both_paths() {
    let out = secaflex(&["bench", "--json", "--budget-ms", "1", "--points", "3"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["model"], "fictitious2");
    assert_eq!(v["n_dof"], 6);
    assert_every_op(
        &v,
        &["fixed_ns", "fixed_generic_ns", "dynamic_ns", "ratio"],
        6,
    );
    // The targets are the for the 6-DOF model, the sweep's 30 ms for 1000 points
    // held in proportion to the 3 points swept here: 90 µs.
    let target = |op: &str| {
        v["operations"]
            .as_array()
            .unwrap()
            .iter()
            .find(|o| o["op"] == op)
            .and_then(|o| o["target_ns"].as_f64())
            .unwrap()
    };
    assert_eq!(target("datasheet"), 30_000.0);
    assert!(
        (target("sweep") - 90_000.0).abs() < 1e-6,
        "{}",
        target("sweep")
    );
}

#[test]
fn bench_text_and_bad_model() {
    let out = secaflex(&[
        "bench",
        "--model",
        "fictitious1",
        "--budget-ms",
        "1",
        "--points",
        "2",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("assembly/*/4dof"), "{text}");
    assert!(text.contains("dyn/fixed"));
    let out = secaflex(&["bench", "--model", "nope"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("no generated model \"nope\""), "{err}");
}

#[test]
fn bench_lists_and_measures_a_three_link_model() {
    let out = secaflex(&["bench", "--list"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    // SECAFLEX's default model and the 3-link arm's, by their prefixed names (9 DOF: three
    // joints and two fictitious springs on each of three links).
    assert!(text.contains("fictitious2 "), "{text}");
    assert!(text.contains("three_link.fictitious2"), "{text}");
    assert!(text.contains("three_link.polynomial"), "{text}");
    assert!(
        text.lines()
            .any(|l| l.starts_with("three_link.fictitious2 ") && l.ends_with(" 9 DOF")),
        "{text}"
    );
    let out = secaflex(&["bench", "--list", "--theta2", "10"]);
    assert_eq!(out.status.code(), Some(2), "a flag that does not apply");

    let out = secaflex(&[
        "bench",
        "--model",
        "three_link.fictitious2",
        "--theta2",
        "20",
        "--json",
        "--budget-ms",
        "1",
        "--points",
        "2",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["model"], "three_link.fictitious2");
    assert_eq!(v["n_dof"], 9);
    assert_eq!(v["theta2_deg"], 20.0);
    assert_eq!(v["sheet"], "chain");
    assert_eq!(v["sweep_param"], "theta2");
    // θ3 stays at the spec's −45°.
    assert_eq!(v["configuration_deg"]["theta3"], -45.0);
    assert_every_op(
        &v,
        &[
            "fixed_ns",
            "fixed_generic_ns",
            "dynamic_ns",
            "ratio",
            "target_ns",
        ],
        9,
    );
}

/// A bench JSON has the five operations in order, each with a finite positive figure under
/// every key of `keys`, named `…/fixed/<dof>dof`.
fn assert_every_op(v: &serde_json::Value, keys: &[&str], dof: usize) {
    let ops: Vec<&str> = v["operations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["op"].as_str().unwrap())
        .collect();
    assert_eq!(
        ops,
        ["assembly", "free_modes", "zeros", "datasheet", "sweep"]
    );
    let suffix = format!("/fixed/{dof}dof");
    for o in v["operations"].as_array().unwrap() {
        for key in keys {
            let x = o[key].as_f64().unwrap();
            assert!(x.is_finite() && x > 0.0, "{key}: {x}");
        }
        assert!(o["bench"].as_str().unwrap().ends_with(&suffix));
    }
}
