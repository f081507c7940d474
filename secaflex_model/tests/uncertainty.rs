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

/// The band of `secaflex bode --tf ne2 --uncertainty … --json` (one curve, ζ = 0.02 so that the
/// frequencies away from the resonances are many).
fn ne2_band(extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "bode",
        "--tf",
        "ne2",
        "--damping",
        "0.02",
        "--wmin",
        "1",
        "--wmax",
        "200",
        "--uncertainty",
        COVARIANCE,
        "--json",
    ];
    args.extend(extra);
    json(&args)
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap_or(f64::NAN))
        .collect()
}

/// The shipped covariance: groups of names, fitted values, covariance of ln p.
fn shipped_covariance() -> (Vec<Vec<String>>, Vec<f64>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(format!("{ROOT}/{COVARIANCE}")).unwrap();
    let c: toml::Value = toml::from_str(&text).unwrap();
    let names = c["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| {
            g.as_array()
                .unwrap()
                .iter()
                .map(|n| n.as_str().unwrap().to_string())
                .collect()
        })
        .collect();
    let values = c["values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_float().unwrap())
        .collect();
    let cov = c["covariance_log"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_float().unwrap())
                .collect()
        })
        .collect();
    (names, values, cov)
}

/// The linear ±1-σ band's half-width at frequencies away from the resonances and zeros equals
/// the σ of |ne2(jω)| (dB) and of its phase computed here independently: each fitted group
/// moved by ±10⁻⁴ in ln p (a tenth of the command's step), the response of the model served
/// with those values, the central differences and gᵀCg summed by hand.
#[test]
fn bode_sigma_band_matches_an_independent_central_difference() {
    use secaflex_model::analysis::transfer::Tf;
    use secaflex_model::model::{select, ModelRequest, Source};
    let v = ne2_band(&[]);
    let c = &v["curves"][0];
    assert_eq!(c["band"]["kind"], "sigma");
    let omega = floats(&v["omega_rad_s"]);
    let (mag, phase) = (floats(&c["mag_db"]), floats(&c["phase_deg"]));
    let (lo_db, hi_db) = (
        floats(&c["band"]["lower_db"]),
        floats(&c["band"]["upper_db"]),
    );
    let (lo_deg, hi_deg) = (
        floats(&c["band"]["lower_deg"]),
        floats(&c["band"]["upper_deg"]),
    );
    // The band contains the curve wherever it is given, and is given almost everywhere.
    let given = (0..omega.len()).filter(|&i| lo_db[i].is_finite()).count();
    assert!(given * 10 >= omega.len() * 9, "{given} of {}", omega.len());
    for i in 0..omega.len() {
        if lo_db[i].is_finite() {
            assert!(lo_db[i] <= mag[i] && mag[i] <= hi_db[i], "ω = {}", omega[i]);
        }
        if lo_deg[i].is_finite() {
            assert!(
                lo_deg[i] <= phase[i] && phase[i] <= hi_deg[i],
                "ω = {}",
                omega[i]
            );
        }
    }
    let (names, values, cov) = shipped_covariance();
    let tol = secaflex_model::Tolerances::default();
    let response = |z: &[f64], w: f64| {
        let mut req = ModelRequest::fictitious(2);
        for (g, zi) in names.iter().zip(z) {
            for n in g {
                req = req.set(n, zi.exp());
            }
        }
        let src = Source::Generated;
        let m = select(&src, &req).unwrap().arm_model(&req).unwrap();
        m.transfer(Tf::Ne2, 0.02, &tol).unwrap().at(w)
    };
    let z0: Vec<f64> = values.iter().map(|v| v.ln()).collect();
    let h = 1e-4;
    // Between the poles and zeros of ne2 (±5.49, ±8.47j, 8.49j, 14.76j, …): 2, 11, 25 rad/s.
    for target in [2.0, 11.0, 25.0] {
        let i = omega.partition_point(|&w| w < target);
        let w = omega[i];
        let (mut g_db, mut g_deg) = (Vec::new(), Vec::new());
        for k in 0..z0.len() {
            let (mut zp, mut zm) = (z0.clone(), z0.clone());
            zp[k] += h;
            zm[k] -= h;
            let (a, b) = (response(&zp, w), response(&zm, w));
            g_db.push(20.0 * (a.norm() / b.norm()).log10() / (2.0 * h));
            g_deg.push((a / b).arg().to_degrees() / (2.0 * h));
        }
        let quad = |g: &[f64]| -> f64 {
            let mut s = 0.0;
            for (j, gj) in g.iter().enumerate() {
                for (k, gk) in g.iter().enumerate() {
                    s += gj * cov[j][k] * gk;
                }
            }
            s.sqrt()
        };
        let (s_db, s_deg) = (quad(&g_db), quad(&g_deg));
        let (half_db, half_deg) = ((hi_db[i] - lo_db[i]) / 2.0, (hi_deg[i] - lo_deg[i]) / 2.0);
        assert!(s_db > 0.0 && s_deg > 0.0);
        assert!(
            (half_db - s_db).abs() <= 0.02 * s_db,
            "ω = {w}: band ±{half_db} dB, independent σ {s_db} dB"
        );
        assert!(
            (half_deg - s_deg).abs() <= 0.02 * s_deg,
            "ω = {w}: band ±{half_deg}°, independent σ {s_deg}°"
        );
    }
}

/// The sampled 5–95 % band against the linear one away from the resonances: for a normal
/// spread its half-width is 1.645 σ (the standard normal's 95 % quantile); within 15 % with
/// 200 draws (the sample quantiles' own relative error is then about 8 %).
#[test]
fn bode_sampled_band_agrees_with_the_linear_band() {
    let lin = ne2_band(&[]);
    let mc = ne2_band(&["--samples", "200"]);
    let b = &mc["curves"][0]["band"];
    assert_eq!(b["kind"], "samples");
    assert_eq!(b["samples"], 200);
    assert_eq!(lin["omega_rad_s"], mc["omega_rad_s"], "one grid for both");
    let omega = floats(&lin["omega_rad_s"]);
    let l = &lin["curves"][0]["band"];
    for target in [2.0, 11.0, 25.0] {
        let i = omega.partition_point(|&w| w < target);
        for (lo, hi) in [("lower_db", "upper_db"), ("lower_deg", "upper_deg")] {
            let sigma = (floats(&l[hi])[i] - floats(&l[lo])[i]) / 2.0;
            let half = (floats(&b[hi])[i] - floats(&b[lo])[i]) / 2.0;
            assert!(
                (half - 1.645 * sigma).abs() <= 0.15 * 1.645 * sigma,
                "ω = {}: 5–95 % half-width {half} vs 1.645 σ = {} ({lo})",
                omega[i],
                1.645 * sigma
            );
        }
    }
}

/// Where the band cannot apply the command is refused up front, naming the flag.
#[test]
fn bode_uncertainty_is_refused_where_it_does_not_apply() {
    // A covariance of parameters the one-link arm does not have: a usage error.
    let out = secaflex(&[
        "bode",
        "--spec",
        "specs/one-link.toml",
        "--input",
        "hub",
        "--output",
        "tip",
        "--uncertainty",
        COVARIANCE,
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--uncertainty") && err.contains("elbow.mass"),
        "{err}"
    );
    // --samples needs --uncertainty; the exact model has no matrices to perturb.
    let out = secaflex(&["bode", "--tf", "ne2", "--samples", "10"]);
    assert_eq!(out.status.code(), Some(2));
    let out = secaflex(&[
        "bode",
        "--tf",
        "ne2",
        "--technique",
        "exact",
        "--uncertainty",
        COVARIANCE,
    ]);
    assert_eq!(out.status.code(), Some(2));
    // A fitted value overridden: the covariance is not of this model (as for a data sheet).
    let out = secaflex(&[
        "bode",
        "--tf",
        "ne2",
        "--set",
        "payload.mass=6",
        "--uncertainty",
        COVARIANCE,
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(COVARIANCE) && err.contains("payload.mass"),
        "{err}"
    );
}
