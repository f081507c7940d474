//! `secaflex basis | bode | locus | study` as a user runs them: outputs, files, bad values.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;
use support::{ok, secaflex};

use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("secaflex-cli-study-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn basis_text_and_json() {
    let text = ok(&["basis"]);
    assert!(text.starts_with("Common modal basis"));
    assert!(text.contains("rigid 1") && text.contains("flex 4"));
    let v: serde_json::Value =
        serde_json::from_str(&ok(&["basis", "--json", "--springs", "3"])).unwrap();
    assert_eq!(v["n_dof"], 8);
    assert_eq!(v["minimal"].as_array().unwrap().len(), 6);
    // The same basis from the spec evaluated at runtime.
    let w: serde_json::Value = serde_json::from_str(&ok(&[
        "basis",
        "--json",
        "--springs",
        "3",
        "--spec",
        "specs/secaflex.toml",
    ]))
    .unwrap();
    let om = |x: &serde_json::Value| -> Vec<f64> {
        x["omega"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    for (a, b) in om(&v).iter().zip(om(&w)) {
        assert!((a - b).abs() <= 1e-9 * a.abs().max(1.0));
    }
}

#[test]
fn bode_writes_svg_with_text_and_csv_with_one_column_pair_per_model() {
    let d = scratch("bode");
    let svg = d.join("ne2.svg");
    ok(&[
        "bode",
        "--tf",
        "ne2",
        "--springs",
        "1,2,3",
        "--out",
        svg.to_str().unwrap(),
    ]);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.starts_with("<svg"));
    // Labels are SVG text (no font rasterisation), with units.
    for label in [
        "ω (rad/s)",
        "magnitude (dB)",
        "phase (deg, unwrapped)",
        "fictitious 3/link",
    ] {
        assert!(s.contains(label), "{label}");
    }
    assert!(s.contains("<text"));
    let csv = ok(&["bode", "--tf", "nj22-locked1", "--damping", "0.001,0.01"]);
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("omega_rad_s,"));
    let rows: Vec<&str> = lines.collect();
    assert!(rows.len() > 500);
    for r in &rows {
        assert_eq!(r.split(',').count(), 5, "{r}");
    }
    let w: Vec<f64> = rows
        .iter()
        .map(|r| r.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(w.windows(2).all(|p| p[0] < p[1]), "ascending frequencies");
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn locus_csv_turns_the_lowest_ne1_zero_real() {
    let csv = ok(&["locus", "--tf", "ne1"]);
    // The ne1 zero nearest the origin: imaginary at θ2 = 0, real at θ2 = 90.
    let nearest = |theta: &str| -> (f64, f64) {
        csv.lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|f| f[0] == theta && f[1] == "zero")
            .map(|f| (f[2].parse::<f64>().unwrap(), f[3].parse::<f64>().unwrap()))
            .min_by(|a, b| a.0.hypot(a.1).total_cmp(&b.0.hypot(b.1)))
            .unwrap()
    };
    let (re0, im0) = nearest("0");
    let (re90, im90) = nearest("90");
    assert!(re0.abs() < 1e-9 && im0.abs() > 1.0, "{re0} {im0}");
    assert!(im90.abs() < 1e-9 && re90.abs() > 1.0, "{re90} {im90}");
    let d = scratch("locus");
    let svg = d.join("a7.svg");
    ok(&["locus", "--out", svg.to_str().unwrap()]);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.contains("Re s (rad/s)") && s.contains("θ2 (deg)"));
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn study_writes_the_report_and_the_figures() {
    let d = scratch("study");
    let out = secaflex(&["study", "--out", d.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.lines().filter(|l| l.starts_with('[')).count() >= 10,
        "a progress line per case"
    );
    // Every technique exists now: no case waits for one.
    assert!(!err.contains("not available yet"), "{err}");
    for case in [
        "polynomial ",
        "polynomial_full",
        "naked_polynomial",
        "naked_assumed_modes_rough",
    ] {
        assert!(
            err.lines().any(|l| l.contains(case) && l.contains("DOF")),
            "case {case} computed: {err}"
        );
    }
    let report = std::fs::read_to_string(d.join("report.md")).unwrap();
    for section in ["## 1.", "## 2.", "## 3.", "## 4.", "## 5.", "## 6."] {
        assert!(report.contains(section), "{section}");
    }
    for fig in [
        "fig_a5_nj22_bode.svg",
        "fig_a6_ne2_bode.svg",
        "fig_a7_ne1_locus.svg",
    ] {
        let s = std::fs::read_to_string(d.join(fig)).unwrap();
        assert!(
            s.starts_with("<svg") && s.trim_end().ends_with("</svg>"),
            "{fig}"
        );
        assert!(report.contains(&format!("]({fig})")), "{fig} linked");
    }
    // Every claim row ends with a verdict.
    let claims: Vec<&str> = report
        .lines()
        .skip_while(|l| !l.starts_with("## 6."))
        .filter(|l| l.starts_with("| ") && !l.starts_with("| #"))
        .collect();
    assert!(claims.len() >= 20);
    for c in claims {
        assert!(
            [
                "**agrees**",
                "**partly**",
                "**does not agree**",
                "**not available yet**"
            ]
            .iter()
            .any(|v| c.trim_end().ends_with(&format!("{v} |"))),
            "{c}"
        );
    }
    // The claims that waited for the polynomial technique have computed verdicts.
    let rows: Vec<&str> = report
        .lines()
        .skip_while(|l| !l.starts_with("## 6."))
        .filter(|l| l.starts_with("| ") && !l.starts_with("| #"))
        .collect();
    for needle in [
        "polynomial shapes (12th order) differ very slightly",
        "\"naked\" arm: fictitious joints and polynomial shapes stay coherent",
        "the three techniques give equivalent results",
    ] {
        let row = rows
            .iter()
            .find(|r| r.contains(needle))
            .unwrap_or_else(|| panic!("claim {needle:?} in the report"));
        assert!(!row.contains("not available yet"), "{row}");
        assert!(!row.contains("| — |"), "numbers measured: {row}");
    }
    assert!(report.contains("0 not available yet"), "summary line");
    assert!(
        report.contains("`specs/secaflex-physical.toml` is the chosen physical skeleton"),
        "spec wording"
    );
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn bad_values_exit_with_2_and_an_error_line() {
    let d = scratch("bad");
    let png = d.join("x.png");
    for args in [
        &["bode", "--tf", "nope"][..],
        &["bode", "--tf", "ne2", "--damping", "1.5"],
        &["bode", "--tf", "ne2", "--damping", "-0.1"],
        &["bode", "--tf", "ne2", "--damping", "0"],
        &["bode", "--tf", "ne2", "--damping", "nan"],
        &["bode", "--tf", "ne2", "--out", png.to_str().unwrap()],
        &["bode", "--tf", "ne2", "--wmin", "-1"],
        &["bode", "--tf", "ne2", "--wmin", "100", "--wmax", "10"],
        &["bode", "--tf", "ne2", "--set", "bogus.mass=1"],
        &["basis", "--theta2", "inf"],
        &["basis", "--set", "payload.mass=x"],
        &["locus", "--steps", "1"],
        &["locus", "--radius", "0"],
        &["locus", "--spec", "specs/secaflex.toml", "--set", "nope=1"],
        // The polynomial options need the polynomial technique, as for `datasheet`.
        &["basis", "--reduce", "truncate"],
        &["bode", "--tf", "ne2", "--reduce", "project"],
        &["locus", "--technique", "assumed-modes", "--tip-curvature"],
        &["datasheet", "--technique", "exact", "--reduce", "truncate"],
        // One polynomial model: several --springs make no sense.
        &[
            "bode",
            "--tf",
            "ne2",
            "--technique",
            "polynomial",
            "--springs",
            "1,2",
        ],
        &["basis", "--technique", "polynomial", "--reduce", "bogus"],
    ] {
        let out = secaflex(args);
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.starts_with("error:"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    assert!(!png.exists());
    std::fs::remove_dir_all(d).ok();
}

/// The flexible free modes (rad/s) of `secaflex datasheet ARGS --json`, ascending.
fn datasheet_modes(args: &[&str]) -> Vec<f64> {
    let mut a = vec!["datasheet", "--json"];
    a.extend_from_slice(args);
    let v = support::json(&a);
    let mut w: Vec<f64> = v["free_modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p[1].as_f64().unwrap().abs())
        .collect();
    w.sort_by(f64::total_cmp);
    w.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs());
    w
}

#[test]
fn polynomial_basis_and_bode_poles_are_the_datasheet_free_modes() {
    for (variant, n_dof) in [(&["--reduce", "truncate"][..], 6), (&[][..], 9)] {
        let sheet = datasheet_modes(&[&["--technique", "polynomial"][..], variant].concat());
        assert!(sheet.len() >= 4, "{sheet:?}");
        // The common modal basis of the same model has the same frequencies.
        let mut a = vec!["basis", "--json", "--technique", "polynomial"];
        a.extend_from_slice(variant);
        let b = support::json(&a);
        assert_eq!(b["n_dof"], n_dof, "{variant:?}");
        let omega: Vec<f64> = b["omega"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .filter(|w| *w > 0.0)
            .collect();
        for (w, s) in omega.iter().zip(&sheet) {
            assert!(
                (w / s - 1.0).abs() < 1e-6,
                "{variant:?}: basis {omega:?} vs {sheet:?}"
            );
        }
        // Independent check: the resonance peaks of the frequency response (ζ = 0.001, peak at
        // ω√(1 − 2ζ²)) read off the CSV as local maxima of the magnitude, against the data sheet's
        // free modes (eigenvalues of M⁻¹K).
        let mut a = vec![
            "bode",
            "--tf",
            "nj11",
            "--damping",
            "0.001",
            "--technique",
            "polynomial",
        ];
        a.extend_from_slice(variant);
        let csv = ok(&a);
        let rows: Vec<(f64, f64)> = csv
            .lines()
            .skip(1)
            .map(|l| {
                let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
                (f[0], f[1])
            })
            .collect();
        let peaks: Vec<f64> = rows
            .windows(3)
            .filter(|w| w[1].1 > w[0].1 && w[1].1 > w[2].1)
            .map(|w| w[1].0)
            .collect();
        assert_eq!(
            peaks.len(),
            sheet.len(),
            "{variant:?}: peaks {peaks:?} vs {sheet:?}"
        );
        for (k, s) in sheet.iter().enumerate() {
            assert!(
                (peaks[k] / s - 1.0).abs() < 1e-3,
                "{variant:?}: mode {}: bode peak {} vs data sheet {s} ({peaks:?})",
                k + 1,
                peaks[k]
            );
        }
    }
    // The locus runs on the polynomial model too.
    let csv = ok(&[
        "locus",
        "--technique",
        "polynomial",
        "--reduce",
        "truncate",
        "--steps",
        "3",
    ]);
    assert!(csv.lines().any(|l| l.starts_with("90,zero,")), "{csv}");
}
