//! `secaflex datasheet --error-bars`: the discretisation error of each root against the exact
//! model, checked against the convergence study, which computes the same distances on its own
//! path (the evaluator's data sheet and `ExactModel::lowest_roots`, not the error-bar code).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;

use secaflex_model::paper::convergence::Convergence;
use support::{json, secaflex};

#[test]
fn two_spring_error_bars_are_the_convergence_distances() {
    let d = json(&["datasheet", "--springs", "2", "--error-bars", "--json"]);
    assert_eq!(d["error_kind"], "exact");
    // Independent reference: the convergence study at 2 springs per link, on the calibrated
    // spec the generated models come from.
    let arm = secaflex_model::default_arm().unwrap();
    let p = modelgen::ParamValues::defaults(&arm.params);
    let c = Convergence::run(&arm, &p, &[2]).unwrap();
    let sets = [
        &d["error"]["free_modes"],
        &d["error"]["zeros"]["nj11"],
        &d["error"]["zeros"]["nj22"],
    ];
    for (set, e) in sets.iter().enumerate() {
        for m in 0..4 {
            let want = c.error(0, 0, set, m).unwrap();
            // Root 2m and 2m + 1 are the ± pair of the m-th quoted root.
            for r in [2 * m, 2 * m + 1] {
                let got = e[r].as_f64().unwrap();
                assert!(
                    (got - want).abs() < 1e-9,
                    "set {set} mode {m}: {got} vs convergence {want}"
                );
            }
        }
    }
    // The same shape as the data sheet: one error per root.
    assert_eq!(
        d["error"]["zeros"]["ne1"].as_array().unwrap().len(),
        d["zeros"]["ne1"].as_array().unwrap().len()
    );
    // The largest errors are the high real (non-minimum-phase) tip zeros, too low by > 20 %
    // (docs/exact-model.md's table: the fictitious joints put them too low).
    let largest = d["error_largest"].as_array().unwrap();
    assert!(!largest.is_empty());
    for l in largest.iter().take(3) {
        let root = l["root"].as_array().unwrap();
        assert_eq!(root[1].as_f64().unwrap(), 0.0, "{l}: a real zero");
        assert!(root[0].as_f64().unwrap() > 70.0, "{l}: a high zero");
        assert!(l["error"].as_f64().unwrap() < -0.2, "{l}");
        let name = l["name"].as_str().unwrap();
        assert!(
            name.contains("ne") || name.contains("omega"),
            "{name}: a tip transfer"
        );
    }
}

#[test]
fn flexible_joints_get_a_richardson_estimate() {
    let d = json(&[
        "datasheet",
        "--springs",
        "2",
        "--joints",
        "flexible",
        "--error-bars",
        "--json",
    ]);
    assert_eq!(d["error_kind"], "richardson");
    assert_eq!(d["error_counts"], serde_json::json!([2, 4, 8]));
    // The fictitious joints put the free modes too high (docs/exact-model.md): the estimated
    // errors of the flexible modes are positive where given.
    let e = d["error"]["free_modes"].as_array().unwrap();
    assert_eq!(e.len(), d["free_modes"].as_array().unwrap().len());
    assert!(e.iter().filter_map(|x| x.as_f64()).count() >= 4, "{e:?}");
}

#[test]
fn error_bars_are_refused_where_they_cannot_apply() {
    for args in [
        &["datasheet", "--technique", "exact", "--error-bars"][..],
        &[
            "datasheet",
            "--technique",
            "polynomial",
            "--joints",
            "flexible",
            "--error-bars",
        ][..],
    ] {
        let out = secaflex(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--error-bars"), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}
