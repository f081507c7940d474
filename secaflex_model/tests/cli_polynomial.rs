//! `secaflex datasheet --technique polynomial [--reduce truncate|project]`: the JSON contract
//! (technique "polynomial", `reduce` added), generated fixed-size models against the dynamic
//! evaluation of the same spec, and the refusals.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;
use support::{json, secaflex};

fn roots(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| p[0].as_f64().unwrap().hypot(p[1].as_f64().unwrap()))
        .collect()
}

#[test]
fn generated_polynomial_models_match_the_dynamic_path() {
    for (reduce, n_dof) in [(None, 9), (Some("truncate"), 6), (Some("project"), 6)] {
        let mut args = vec!["datasheet", "--technique", "polynomial", "--json"];
        if let Some(r) = reduce {
            args.extend(["--reduce", r]);
        }
        let g = json(&args);
        args.extend(["--spec", "specs/secaflex.toml"]);
        let d = json(&args);
        for v in [&g, &d] {
            assert_eq!(v["technique"], "polynomial");
            assert_eq!(v["n_dof"], n_dof);
            match reduce {
                Some(r) => assert_eq!(v["reduce"], r),
                None => assert!(v.get("reduce").is_none()),
            }
        }
        let (a, b) = (roots(&g["free_modes"]), roots(&d["free_modes"]));
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-9 * y, "{reduce:?}: {x} vs {y}");
        }
    }
    // The fictitious contract is unchanged: no `reduce` key.
    assert!(json(&["datasheet", "--json"]).get("reduce").is_none());
}

#[test]
fn tip_curvature_adds_a_coordinate_and_a_json_field() {
    let v = json(&[
        "datasheet",
        "--technique",
        "polynomial",
        "--tip-curvature",
        "--spec",
        "specs/secaflex.toml",
        "--json",
    ]);
    assert_eq!(v["n_dof"], 10);
    assert_eq!(v["tip_curvature"], true);
    assert!(v.get("reduce").is_none());
    // No generated model has it: the evaluator serves it on the spec the generated models
    // come from (the same model as with --spec specs/secaflex.toml), and says why.
    let out = secaflex(&[
        "datasheet",
        "--technique",
        "polynomial",
        "--tip-curvature",
        "--json",
    ]);
    assert!(out.status.success());
    let w: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(w, v);
    assert!(String::from_utf8_lossy(&out.stderr).contains("no generated polynomial model"));
}

#[test]
fn reduce_without_the_polynomial_technique_is_a_usage_error() {
    let out = secaflex(&["datasheet", "--reduce", "truncate"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--reduce applies to --technique polynomial only"),
        "{err}"
    );
}
