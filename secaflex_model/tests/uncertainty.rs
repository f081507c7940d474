//! `secaflex datasheet --uncertainty FILE [--samples N]`: the shipped calibration's covariance
//! (`specs/secaflex.covariance.toml`, written by the calibrated spec's header command)
//! propagated to every root. The linear σ is checked against a seeded Monte-Carlo run, an
//! independent method (no derivatives: the sample σ of the roots of sheets at drawn parameter
//! values); the file against the 1-σ the calibrated spec's header prints.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;

use support::{json, secaflex, ROOT};

const COVARIANCE: &str = "specs/secaflex.covariance.toml";

/// Monte-Carlo draws in the test. The note in docs/trust.md gives a 2 000-draw run; 400 keep
/// the test short (the sample σ's own relative standard error is then 1/√800 ≈ 3.5 %).
const SAMPLES: &str = "400";

#[test]
fn linear_sigma_agrees_with_monte_carlo() {
    let d = json(&[
        "datasheet",
        "--springs",
        "2",
        "--uncertainty",
        COVARIANCE,
        "--samples",
        SAMPLES,
        "--json",
    ]);
    assert_eq!(d["samples"], 400);
    // The first four free modes and the tip zeros (ne1, ne2), one σ per root, as the roots.
    for set in ["/free_modes", "/zeros/ne1", "/zeros/ne2"] {
        let lin = d["sigma"].pointer(set).unwrap().as_array().unwrap();
        let mc = d["sigma_samples"].pointer(set).unwrap().as_array().unwrap();
        assert_eq!(lin.len(), d.pointer(set).unwrap().as_array().unwrap().len());
        for (i, (l, m)) in lin.iter().zip(mc).enumerate().take(8) {
            let (l, m) = (l.as_f64().unwrap(), m.as_f64().unwrap());
            assert!(l > 0.0, "{set}[{i}]: σ {l}");
            assert!(
                (l - m).abs() <= 0.10 * m,
                "{set}[{i}]: linear σ {l} vs Monte-Carlo σ {m}"
            );
        }
    }
}

#[test]
fn the_shipped_covariance_matches_the_calibrated_header() {
    let text = std::fs::read_to_string(format!("{ROOT}/{COVARIANCE}")).unwrap();
    let c: toml::Value = toml::from_str(&text).unwrap();
    let spec = std::fs::read_to_string(format!("{ROOT}/specs/secaflex.toml")).unwrap();
    let params = c["parameters"].as_array().unwrap();
    let values = c["values"].as_array().unwrap();
    let cov = c["covariance_log"].as_array().unwrap();
    assert_eq!(params.len(), 11);
    for (i, p) in params.iter().enumerate() {
        let names: Vec<&str> = p
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_str().unwrap())
            .collect();
        let label = names.join(",");
        // The header line `#   NAME   VALUE unit ± SIGMA (…)`: σ_p = p √C_ii to 4 digits.
        let line = spec
            .lines()
            .find(|l| l.starts_with(&format!("#   {label} ")))
            .unwrap_or_else(|| panic!("{label} in the header"));
        let header_sigma: f64 = line
            .split("± ")
            .nth(1)
            .unwrap()
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap();
        let v = values[i].as_float().unwrap();
        let cii = cov[i].as_array().unwrap()[i].as_float().unwrap();
        let sigma = v * cii.sqrt();
        assert!(
            (sigma - header_sigma).abs() <= 1e-3 * header_sigma,
            "{label}: {sigma} vs the header's {header_sigma}"
        );
    }
}

#[test]
fn uncertainty_flags_are_checked() {
    let out = secaflex(&["datasheet", "--samples", "10"]);
    assert_eq!(out.status.code(), Some(2));
    let out = secaflex(&[
        "datasheet",
        "--technique",
        "exact",
        "--uncertainty",
        COVARIANCE,
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--uncertainty"));
    // The physical spec's values are not the calibration's: refused, naming the file.
    let out = secaflex(&[
        "datasheet",
        "--spec",
        "specs/secaflex-physical.toml",
        "--uncertainty",
        COVARIANCE,
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(COVARIANCE) && err.contains("elbow.mass"),
        "{err}"
    );
    let out = secaflex(&["datasheet", "--uncertainty", "specs/secaflex.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("specs/secaflex.toml"));
}
