//! The `secaflex` command as a user runs it: the JSON contract, fixed-size against dynamic,
//! bad specs and bad flags.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;
use support::{json, secaflex};

/// Every `[re, im]` array of the contract, with its path.
fn root_arrays(v: &serde_json::Value) -> Vec<(String, Vec<[f64; 2]>)> {
    let arr = |x: &serde_json::Value| -> Vec<[f64; 2]> {
        x.as_array()
            .unwrap()
            .iter()
            .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
            .collect()
    };
    let mut out = vec![("free_modes".to_string(), arr(&v["free_modes"]))];
    for z in ["nj11", "nj12", "nj22", "ne1", "ne2"] {
        out.push((format!("zeros.{z}"), arr(&v["zeros"][z])));
    }
    for (j, keys) in [
        ("joint1", ["free_modes", "nj22", "ne2"]),
        ("joint2", ["free_modes", "nj11", "ne1"]),
    ] {
        for k in keys {
            out.push((format!("locked.{j}.{k}"), arr(&v["locked"][j][k])));
        }
    }
    out
}

#[test]
fn json_contract_shape() {
    let v = json(&["datasheet", "--json"]);
    assert_eq!(v["technique"], "fictitious");
    assert_eq!(v["theta2_deg"], 0.0);
    assert_eq!(v["n_dof"], 6);
    for (path, roots) in root_arrays(&v) {
        // Both members of each ± pair, sorted by modulus, no zero root.
        assert_eq!(roots.len() % 2, 0, "{path}");
        let moduli: Vec<f64> = roots.iter().map(|r| r[0].hypot(r[1])).collect();
        assert!(
            moduli.windows(2).all(|w| w[0] <= w[1] * (1.0 + 1e-12)),
            "{path} sorted"
        );
        assert!(
            moduli.iter().all(|&m| m > 1e-6),
            "{path} has no root at the origin"
        );
    }
    assert_eq!(root_arrays(&v)[0].1.len(), 8, "4 flexible modes, ± each");
}

#[test]
fn fixed_and_dynamic_agree_to_1e_9() {
    for (springs, theta2) in [("2", "0"), ("1", "45"), ("3", "90"), ("2", "-30")] {
        let a = json(&[
            "datasheet",
            "--json",
            "--springs",
            springs,
            "--theta2",
            theta2,
        ]);
        let b = json(&[
            "datasheet",
            "--json",
            "--springs",
            springs,
            "--theta2",
            theta2,
            "--spec",
            "specs/secaflex.toml",
        ]);
        assert_eq!(a["n_dof"], b["n_dof"]);
        assert_eq!(a["theta2_deg"], b["theta2_deg"]);
        for ((pa, ra), (_, rb)) in root_arrays(&a).into_iter().zip(root_arrays(&b)) {
            assert_eq!(ra.len(), rb.len(), "{pa} at springs {springs}, θ2 {theta2}");
            for (x, y) in ra.iter().zip(&rb) {
                let m = x[0].hypot(x[1]);
                let d = (x[0] - y[0]).hypot(x[1] - y[1]);
                assert!(d <= 1e-9 * m, "{pa}: {x:?} vs {y:?}");
            }
        }
    }
}

#[test]
fn set_changes_the_model_on_both_paths() {
    let base = json(&["datasheet", "--json"]);
    let a = json(&[
        "datasheet",
        "--json",
        "--set",
        "joint1.motor_inertia=0",
        "--set",
        "joint2.motor_inertia=0",
    ]);
    let b = json(&[
        "datasheet",
        "--json",
        "--spec",
        "specs/secaflex.toml",
        "--set",
        "joint1.motor_inertia=0",
        "--set",
        "joint2.motor_inertia=0",
    ]);
    let first = |v: &serde_json::Value| v["free_modes"][0][1].as_f64().unwrap().abs();
    // Paper §3.5.4: without rotor inertias the free modes rise sharply.
    assert!(
        first(&a) > 1.5 * first(&base),
        "{} vs {}",
        first(&a),
        first(&base)
    );
    assert!((first(&a) - first(&b)).abs() <= 1e-9 * first(&a));
}

#[test]
fn text_datasheet_compares_with_the_paper() {
    let out = secaflex(&["datasheet"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("Free modes (non-zero roots of Δ)"));
    assert!(
        text.contains("±8.47j"),
        "the paper's first free mode is shown"
    );
    assert!(text.contains(" %"), "relative errors are shown");
}

#[test]
fn bad_spec_names_file_line_and_key() {
    let out = secaflex(&[
        "datasheet",
        "--spec",
        "modelgen/tests/invalid/negative_mass.toml",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim(), "error: modelgen/tests/invalid/negative_mass.toml:16:8: link[1].mass: mass must be > 0 kg, got -1.5");
    assert!(out.stdout.is_empty());
}

#[test]
fn missing_spec_file_is_an_error_not_a_panic() {
    let out = secaflex(&["datasheet", "--spec", "specs/does-not-exist.toml"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("specs/does-not-exist.toml"), "{err}");
}

#[test]
fn bad_flags_exit_with_2_and_one_line() {
    for args in [
        &["datasheet", "--technique", "nonsense"][..],
        &["datasheet", "--theta2", "abc"],
        &["datasheet", "--set", "nonexistent.param=1"],
        &["datasheet", "--set", "joint1.motor_inertia=abc"],
        &["datasheet", "--springs", "0"],
        // A flag of another technique is refused, not ignored.
        &["datasheet", "--modes", "3"],
        &[
            "datasheet",
            "--spec",
            "specs/secaflex.toml",
            "--set",
            "nope=1",
        ],
    ] {
        let out = secaflex(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.starts_with("error:"), "{args:?}: {err}");
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{args:?}: one line: {err}"
        );
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn any_spring_count_with_a_spec() {
    let v = json(&[
        "datasheet",
        "--json",
        "--springs",
        "7",
        "--spec",
        "specs/secaflex.toml",
    ]);
    assert_eq!(v["n_dof"], 16);
    assert_eq!(v["free_modes"].as_array().unwrap().len(), 28);
}

/// The ± pairs of a JSON root array as the paper quotes them: `(modulus, kind)` per pair,
/// sorted by modulus (a complex quadruple gives one `complex` entry).
fn quoted_pairs(roots: &[[f64; 2]]) -> Vec<(f64, &'static str)> {
    let mut out: Vec<(f64, &'static str)> = roots
        .iter()
        .filter(|r| r[0] > 0.0 && r[1] >= 0.0 || r[0] == 0.0 && r[1] > 0.0)
        .map(|r| {
            let kind = match (r[0] == 0.0, r[1] == 0.0) {
                (true, _) => "imaginary",
                (_, true) => "real",
                _ => "complex",
            };
            (r[0].hypot(r[1]), kind)
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

#[test]
fn default_datasheet_json_reproduces_the_paper_within_half_a_percent() {
    // Issue 3's acceptance: `secaflex datasheet --json` on the default (calibrated) model,
    // each of the 28 values of §3.4 within 0.5 % with the paper's type.
    use secaflex_model::paper;
    let v = json(&["datasheet", "--json"]);
    let arrays = root_arrays(&v);
    let get = |path: &str| arrays.iter().find(|(p, _)| p == path).unwrap().1.clone();
    let mut n = 0;
    for (path, reference) in [
        ("free_modes", &paper::FREE_MODES),
        ("zeros.nj11", &paper::NJ11),
        ("zeros.nj22", &paper::NJ22),
        ("zeros.ne1", &paper::NE1),
        ("zeros.ne2", &paper::NE2),
        ("locked.joint2.nj11", &paper::NJ_LOCKED),
        ("locked.joint2.ne1", &paper::NE_LOCKED),
    ] {
        let computed = quoted_pairs(&get(path));
        assert_eq!(computed.len(), reference.len(), "{path}: {computed:?}");
        for ((m, kind), p) in computed.iter().zip(reference.iter()) {
            assert_eq!(*kind, p.kind(), "{path}: {m} vs {p}");
            let e = (m - p.modulus()) / p.modulus();
            assert!(e.abs() < 0.005, "{path}: {m} vs {p}: {:+.3} %", 100.0 * e);
            n += 1;
        }
    }
    assert_eq!(n, 28);
}

#[test]
fn geometry_set_on_the_generated_path_is_evaluated_at_runtime() {
    // The generated models fold the geometry in at build time; `--set` of a length must still
    // work without `--spec`: it is served by the evaluator on the spec the models came from,
    // so it must equal the explicit `--spec` run, and differ from the default.
    let set = ["--set", "payload.position_x=1.3"];
    let base = json(&["datasheet", "--json"]);
    let a = json(&[&["datasheet", "--json"][..], &set].concat());
    let b = json(
        &[
            &["datasheet", "--json", "--spec", "specs/secaflex.toml"][..],
            &set,
        ]
        .concat(),
    );
    let modes = |v: &serde_json::Value| root_arrays(v).remove(0).1;
    for (x, y) in modes(&a).iter().zip(&modes(&b)) {
        assert!((x[1] - y[1]).abs() <= 1e-12 * x[1].abs(), "{x:?} vs {y:?}");
    }
    // A payload 0.32 m closer to the elbow: less inertia on link 2, so its mode (the second,
    // mostly link 2 against joint 2; entries come as −ω, +ω) must rise.
    assert!(modes(&a)[3][1] > 1.05 * modes(&base)[3][1]);
    let out = secaflex(&[&["datasheet"][..], &set].concat());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("payload.position_x is fixed at build time"),
        "{text}"
    );
}

#[test]
fn theta2_prints_as_the_user_wrote_it() {
    // 120° goes to radians and back: the text and JSON say 120, not 119.99999999999999; 60°
    // comes back as 59.99999999999999 (computed in f64 by hand), and serves the exact model,
    // whose complex zeros past 90° take seconds to enclose.
    for (args, shown) in [
        (vec!["datasheet", "--json", "--theta2", "120"], "120.0"),
        (vec!["basis", "--json", "--theta2", "120"], "120.0"),
        (
            vec![
                "datasheet",
                "--json",
                "--technique",
                "exact",
                "--theta2",
                "60",
            ],
            "60.0",
        ),
    ] {
        let v = json(&args);
        assert_eq!(v["theta2_deg"].to_string(), shown, "{args:?}");
    }
    let text = support::ok(&["datasheet", "--theta2", "120"]);
    assert!(text.contains("θ2 = 120°,"), "{text}");
}
