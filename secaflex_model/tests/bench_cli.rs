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
    for o in v["operations"].as_array().unwrap() {
        for key in ["fixed_ns", "fixed_generic_ns", "dynamic_ns", "ratio"] {
            let x = o[key].as_f64().unwrap();
            assert!(x.is_finite() && x > 0.0, "{key}: {x}");
        }
        assert!(o["bench"].as_str().unwrap().ends_with("/fixed/6dof"));
    }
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
