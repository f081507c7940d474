//! `secaflex datasheet --technique exact` and `secaflex convergence` as a user runs them.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;
use support::{json, secaflex};

fn roots(v: &serde_json::Value) -> Vec<[f64; 2]> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
        .collect()
}

#[test]
fn exact_json_contract() {
    // On the physical spec: the calibrated one's fitted rotary-inertia factor of the
    // fictitious pieces has no counterpart in the exact beam (it takes the beam as it is).
    let p = "specs/secaflex-physical.toml";
    let v = json(&["datasheet", "--technique", "exact", "--json", "--spec", p]);
    let f = json(&["datasheet", "--json", "--spec", p]);
    assert_eq!(v["technique"], "exact");
    assert_eq!(v["per_link"], 0);
    assert_eq!(v["joints"], "rigid");
    assert_eq!(v["theta2_deg"], 0.0);
    // The same keys as the other techniques, in the same order.
    let keys =
        |x: &serde_json::Value| -> Vec<String> { x.as_object().unwrap().keys().cloned().collect() };
    assert_eq!(keys(&v), keys(&f));
    assert_eq!(keys(&v["zeros"]), keys(&f["zeros"]));
    assert_eq!(keys(&v["locked"]["joint1"]), keys(&f["locked"]["joint1"]));
    let free = roots(&v["free_modes"]);
    assert_eq!(free.len(), 8, "4 modes, ± each");
    // Imaginary pairs near the fictitious values (within the 2-spring model's errors).
    let ff = roots(&f["free_modes"]);
    for (e, x) in free.iter().zip(&ff) {
        assert_eq!(e[0], 0.0);
        assert!(((e[1] - x[1]) / x[1]).abs() < 0.08, "{e:?} vs {x:?}");
    }
    for z in ["nj11", "nj12", "nj22", "ne1", "ne2"] {
        assert_eq!(roots(&v["zeros"][z]).len(), 8, "{z}");
        assert_eq!(v["zeros_at_infinity"][z], 0);
    }
    let m11 = v["rigid_inertia"]["joint1"].as_f64().unwrap();
    let f11 = f["rigid_inertia"]["joint1"].as_f64().unwrap();
    assert!((m11 - f11).abs() < 1e-9 * f11);
}

#[test]
fn exact_options() {
    let v = json(&[
        "datasheet",
        "--technique",
        "exact",
        "--json",
        "--roots",
        "2",
        "--theta2",
        "45",
    ]);
    assert_eq!(v["theta2_deg"], 45.0);
    assert_eq!(roots(&v["free_modes"]).len(), 4);
    // --set works without a rebuild: lighter payload, higher second mode.
    let a = json(&[
        "datasheet",
        "--technique",
        "exact",
        "--json",
        "--roots",
        "2",
    ]);
    let b = json(&[
        "datasheet",
        "--technique",
        "exact",
        "--json",
        "--roots",
        "2",
        "--set",
        "payload.mass=3",
    ]);
    assert!(roots(&b["free_modes"])[2][1].abs() > roots(&a["free_modes"])[2][1].abs());
    let text = secaflex(&["datasheet", "--technique", "exact"]);
    assert!(text.status.success());
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.starts_with("Data sheet: technique exact, distributed parameters"));
}

#[test]
fn exact_bad_command_lines_exit_2() {
    for args in [
        &["datasheet", "--technique", "exact", "--roots", "0"][..],
        &["datasheet", "--technique", "exact", "--set", "nope=1"][..],
        &["datasheet", "--technique", "exact", "--joints", "flexible"][..],
        &["convergence", "--set", "nope=1"][..],
        &["convergence", "--theta2", "x"][..],
    ] {
        let out = secaflex(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.starts_with("error"), "{args:?}: {err}");
        assert!(err.trim_end().lines().count() <= 3, "{args:?}: {err}");
    }
    // A spec error is exit 1 with the file in the message.
    let out = secaflex(&[
        "datasheet",
        "--technique",
        "exact",
        "--spec",
        "no/such.toml",
    ]);
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn convergence_writes_table_plot_and_json() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("secaflex-convergence-{}", std::process::id()));
    // The physical spec (uniform-bar pieces), on which the figures below were measured.
    let out = secaflex(&[
        "convergence",
        "--spec",
        "specs/secaflex-physical.toml",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(table.contains("Count needed for 1 % on the first four free modes: fictitious 7"));
    let svg = std::fs::read_to_string(dir.join("convergence.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("convergence.json")).unwrap())
            .unwrap();
    assert_eq!(j["techniques"][0]["technique"], "fictitious");
    assert_eq!(j["techniques"][0]["runs"].as_array().unwrap().len(), 8);
    assert_eq!(j["techniques"][0]["count_for_1pct_free_modes"], 7);
    let txt = std::fs::read_to_string(dir.join("convergence.txt")).unwrap();
    assert!(table.starts_with(&txt));
    let _ = std::fs::remove_dir_all(&dir);
}
