//! `secaflex bode | locus | basis` on any arm, transfers named by joint and sensor: a one-link
//! arm's Bode plot against a modal sum computed here, the paper's `--tf` aliases against the
//! same transfers by name, a locus over a mass against data sheets at each mass, the basis of
//! one- and three-link arms against the residues of an eigen-decomposition done here.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;

use nalgebra::{Complex, DMatrix, DVector};
use support::{json, secaflex};

const ONE_LINK: &str = "specs/one-link.toml";
const THREE_LINK: &str = "specs/three-link.toml";

/// Runs `args`, which must fail with exit 2 and one `error:` line containing every `words`.
fn refused(args: &[&str], words: &[&str]) {
    let out = secaflex(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.starts_with("error:"), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    for w in words {
        assert!(err.contains(w), "{args:?} should say {w}: {err}");
    }
}

/// The free modes of `M`, `K` by an eigen-decomposition written here (Cholesky `M = L Lᵀ`,
/// then the symmetric eigenproblem of `L⁻¹ K L⁻ᵀ`): ω² ascending and mass-normalised shapes.
fn modes(m: &DMatrix<f64>, k: &DMatrix<f64>) -> (Vec<f64>, Vec<DVector<f64>>) {
    let l = m.clone().cholesky().unwrap().l();
    let li = l.clone().try_inverse().unwrap();
    let a = &li * k * li.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let e = a.symmetric_eigen();
    let mut idx: Vec<usize> = (0..e.eigenvalues.len()).collect();
    idx.sort_by(|&i, &j| e.eigenvalues[i].total_cmp(&e.eigenvalues[j]));
    let w2 = idx.iter().map(|&i| e.eigenvalues[i]).collect();
    let shapes = idx
        .iter()
        .map(|&i| li.transpose() * e.eigenvectors.column(i))
        .collect();
    (w2, shapes)
}

/// M, K and the input / output vectors of `spec` (fictitious joints, 2 springs per link, its
/// default parameters), from the generator alone.
fn matrices(
    spec: &str,
    input: usize,
    output: usize,
) -> (DMatrix<f64>, DMatrix<f64>, DVector<f64>, DVector<f64>) {
    let path = format!("{}/{spec}", support::ROOT);
    let arm = modelgen::parse_file(std::path::Path::new(&path)).unwrap();
    let model = modelgen::derive_with(
        &arm,
        "test",
        modelgen::Technique::Fictitious { springs: 2 },
        modelgen::JointModel::Rigid,
    )
    .unwrap();
    let mats = model.evaluate(&model.default_params());
    (
        mats.mass.clone(),
        mats.stiffness.clone(),
        mats.input.column(input).into_owned(),
        mats.output.row(output).transpose(),
    )
}

/// The residue `(cᵀφ)(φᵀb)` of each mode, ω² ascending.
fn residues(spec: &str, input: usize, output: usize) -> (Vec<f64>, Vec<f64>) {
    let (m, k, b, c) = matrices(spec, input, output);
    let (w2, shapes) = modes(&m, &k);
    let r = shapes.iter().map(|p| c.dot(p) * p.dot(&b)).collect();
    (w2, r)
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn wrap180(d: f64) -> f64 {
    (d + 180.0).rem_euclid(360.0) - 180.0
}

#[test]
fn one_link_bode_is_the_modal_sum_of_its_eigen_decomposition() {
    // Reference: H(jω) = Σₖ rₖ / (ωₖ² − ω² + 2jζωₖω), the rigid mode rₖ/(−ω²), from the
    // eigen-decomposition above (modal damping ζ on the flexible modes, as documented).
    let zeta = 0.01;
    let v = json(&[
        "bode",
        "--spec",
        ONE_LINK,
        "--input",
        "hub",
        "--output",
        "hub_angle",
        "--damping",
        "0.01",
        "--json",
    ]);
    assert_eq!(v["tf"], "hub.torque → hub_angle");
    let (w2, r) = residues(ONE_LINK, 0, 0);
    assert!(w2[0].abs() < 1e-6 * w2[1], "one rigid mode: {w2:?}");
    let omega = numbers(&v["omega_rad_s"]);
    let curve = &v["curves"][0];
    let (mag, phase) = (numbers(&curve["mag_db"]), numbers(&curve["phase_deg"]));
    assert!(omega.len() > 100);
    for (i, &w) in omega.iter().enumerate() {
        let s = Complex::new(0.0, w);
        let mut h = Complex::new(r[0], 0.0) / (s * s);
        for (&wk2, &rk) in w2.iter().zip(&r).skip(1) {
            let wk = wk2.sqrt();
            h += Complex::new(rk, 0.0) / (s * s + s * (2.0 * zeta * wk) + wk2);
        }
        let db = 20.0 * h.norm().log10();
        assert!((mag[i] - db).abs() < 1e-6, "ω = {w}: {} vs {db} dB", mag[i]);
        let dp = wrap180(phase[i] - h.arg().to_degrees());
        assert!(
            dp.abs() < 1e-6,
            "ω = {w}: phase {} vs {}",
            phase[i],
            h.arg().to_degrees()
        );
    }
    // The flexible poles are the eigen-decomposition's.
    let poles = numbers(&curve["poles_rad_s"]);
    for (p, wk2) in poles.iter().zip(&w2[1..]) {
        assert!((p - wk2.sqrt()).abs() < 1e-9 * p, "{poles:?} vs {w2:?}");
    }
}

/// Every (mag, phase) of two Bode JSON outputs equal to 1e-12 relative.
fn same_curves(a: &serde_json::Value, b: &serde_json::Value) {
    assert_eq!(a["omega_rad_s"], b["omega_rad_s"]);
    let (ca, cb) = (
        a["curves"].as_array().unwrap(),
        b["curves"].as_array().unwrap(),
    );
    assert_eq!(ca.len(), cb.len());
    for (x, y) in ca.iter().zip(cb) {
        for key in ["mag_db", "phase_deg", "poles_rad_s"] {
            for (p, q) in numbers(&x[key]).iter().zip(numbers(&y[key])) {
                assert!(
                    (p - q).abs() <= 1e-12 * p.abs().max(1.0),
                    "{key}: {p} vs {q}"
                );
            }
        }
        assert_eq!(x["zeros"], y["zeros"]);
    }
}

#[test]
fn the_paper_names_are_aliases_of_the_transfers_by_name() {
    // Two paths to one transfer: the alias through the two-joint system, the names through
    // the chain of the spec's joints and sensors.
    for (tf, named) in [
        ("ne1", &["--input", "joint1", "--output", "omega"][..]),
        ("nj22", &["--input", "joint2.torque", "--output", "theta2"]),
        (
            "nj11-locked2",
            &[
                "--input", "joint1", "--output", "theta1", "--lock", "joint2",
            ],
        ),
        (
            "ne2-locked1",
            &["--input", "joint2", "--output", "omega", "--lock", "joint1"],
        ),
    ] {
        let a = json(&["bode", "--tf", tf, "--springs", "1,2", "--json"]);
        let mut args = vec!["bode", "--springs", "1,2", "--json"];
        args.extend_from_slice(named);
        let b = json(&args);
        same_curves(&a, &b);
    }
}

#[test]
fn unknown_names_and_mixed_forms_are_refused() {
    refused(
        &["bode", "--input", "nope", "--output", "omega"],
        &["--input", "nope", "joint1, joint2"],
    );
    refused(
        &["bode", "--input", "joint1", "--output", "nope"],
        &["--output", "theta1, theta2, omega"],
    );
    refused(
        &[
            "bode", "--spec", ONE_LINK, "--input", "hub", "--output", "tip", "--lock", "elbow",
        ],
        &["--lock", "hub"],
    );
    refused(
        &[
            "bode", "--input", "joint1", "--output", "theta2", "--lock", "joint2",
        ],
        &["--lock", "theta2"],
    );
    refused(
        &[
            "bode", "--tf", "ne1", "--input", "joint1", "--output", "omega",
        ],
        &["--tf"],
    );
    refused(&["bode", "--input", "joint1"], &["--output"]);
    // A one-link arm has no θ2 to sweep by default; a geometric sweep cannot cross 0.
    refused(
        &[
            "locus", "--spec", ONE_LINK, "--input", "hub", "--output", "tip",
        ],
        &["--param"],
    );
    refused(
        &[
            "locus",
            "--input",
            "joint1",
            "--output",
            "omega",
            "--param",
            "theta2=-10:10",
            "--log",
        ],
        &["--param", "sign"],
    );
    refused(
        &["locus", "--param", "nope.mass=1:2"],
        &["--param", "payload.mass"],
    );
    refused(
        &["locus", "--param", "payload.mass=-1:2"],
        &["--param", "payload.mass"],
    );
    refused(
        &["locus", "--param", "payload.mass=1:2", "--from", "3"],
        &["--from"],
    );
}

/// The finite zeros of a JSON root list, as complex numbers sorted by (re, im).
fn sorted(v: &[Complex<f64>]) -> Vec<Complex<f64>> {
    let mut z = v.to_vec();
    z.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    z
}

#[test]
fn a_locus_over_the_payload_mass_has_the_data_sheet_zeros_at_each_mass() {
    // The acceptance command, four steps; reference: `datasheet --set payload.mass=m` at each
    // step's mass (the data sheet's own computation of ne1).
    let v = json(&[
        "locus",
        "--input",
        "joint1",
        "--output",
        "omega",
        "--param",
        "payload.mass=1:10",
        "--steps",
        "4",
        "--json",
    ]);
    assert_eq!(v["param"], "payload.mass");
    assert_eq!(v["unit"], "kg");
    let points = v["points"].as_array().unwrap();
    for m in [1.0, 4.0, 7.0, 10.0] {
        let at: Vec<Complex<f64>> = points
            .iter()
            .filter(|p| p["payload.mass_kg"].as_f64() == Some(m) && p["kind"] == "zero")
            .map(|p| {
                Complex::new(
                    p["re_rad_s"].as_f64().unwrap(),
                    p["im_rad_s"].as_f64().unwrap(),
                )
            })
            .collect();
        let sheet = json(&["datasheet", "--set", &format!("payload.mass={m}"), "--json"]);
        let want: Vec<Complex<f64>> = sheet["zeros"]["ne1"]
            .as_array()
            .unwrap()
            .iter()
            .map(|z| Complex::new(z[0].as_f64().unwrap(), z[1].as_f64().unwrap()))
            .collect();
        assert_eq!(at.len(), want.len(), "mass {m}: {at:?} vs {want:?}");
        for (a, b) in sorted(&at).iter().zip(sorted(&want)) {
            assert!((a - b).norm() <= 1e-8 * b.norm(), "mass {m}: {a} vs {b}");
        }
    }
}

#[test]
fn a_geometric_locus_over_a_one_link_tip_mass() {
    let v = json(&[
        "locus",
        "--spec",
        ONE_LINK,
        "--input",
        "hub",
        "--output",
        "tip",
        "--param",
        "tip_mass.mass=0.01:1",
        "--log",
        "--steps",
        "3",
        "--json",
    ]);
    let mut values: Vec<f64> = v["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["tip_mass.mass_kg"].as_f64().unwrap())
        .collect();
    values.dedup();
    // Geometric: 0.01, 0.1, 1.
    assert_eq!(values.len(), 3, "{values:?}");
    for (v, want) in values.iter().zip([0.01, 0.1, 1.0]) {
        assert!((v - want).abs() < 1e-12, "{values:?}");
    }
}

#[test]
fn the_basis_of_one_and_three_link_arms_has_the_residues_of_the_eigen_decomposition() {
    // Reference: the residues (cᵀφ)(φᵀb) of the eigen-decomposition above (independent of the
    // modes' scaling and signs, hence of the basis convention).
    for (spec, joints, outputs) in [(ONE_LINK, 1, 2), (THREE_LINK, 3, 5)] {
        let v = json(&["basis", "--spec", spec, "--json"]);
        assert_eq!(v["rigid"], joints, "{spec}");
        let inputs: Vec<String> = v["inputs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap().to_string())
            .collect();
        let names: Vec<String> = v["outputs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap().to_string())
            .collect();
        assert_eq!((inputs.len(), names.len()), (joints, outputs), "{spec}");
        for (i, u) in inputs.iter().enumerate() {
            for (j, y) in names.iter().enumerate() {
                let got = numbers(&v["residues"][format!("{u} → {y}")]);
                let (_, want) = residues(spec, i, j);
                let want = &want[joints..];
                assert_eq!(got.len(), want.len());
                let scale = want.iter().fold(0.0f64, |a, b| a.max(b.abs()));
                for (g, w) in got.iter().zip(want) {
                    assert!(
                        (g - w).abs() <= 1e-7 * scale,
                        "{spec} {u} → {y}: {got:?} vs {want:?}"
                    );
                }
            }
        }
        // Step 2: the first input is 1 on every flexible mode.
        let b = &v["normalised"]["b"];
        for k in joints..numbers(&v["omega"]).len() {
            assert!((b[k][0].as_f64().unwrap() - 1.0).abs() < 1e-12);
        }
        let text = support::ok(&["basis", "--spec", spec]);
        assert!(text.starts_with("Common modal basis"), "{text}");
    }
}

#[test]
fn three_link_bode_and_locus_by_name() {
    let v = json(&[
        "bode", "--spec", THREE_LINK, "--input", "elbow", "--output", "tip_rate", "--lock",
        "shoulder", "--json",
    ]);
    assert_eq!(v["tf"], "elbow.torque → tip_rate, shoulder locked");
    // 3 joints and 2 springs on each of 3 links: 9 coordinates; the shoulder locked leaves 8,
    // 2 of them rigid: 6 flexible poles.
    let poles = numbers(&v["curves"][0]["poles_rad_s"]);
    assert_eq!(poles.len(), 6, "{poles:?}");
    let l = json(&[
        "locus",
        "--spec",
        THREE_LINK,
        "--input",
        "wrist",
        "--output",
        "q3",
        "--param",
        "theta3=0:90",
        "--steps",
        "3",
        "--json",
    ]);
    assert_eq!(l["param"], "theta3");
    assert_eq!(l["unit"], "deg");
    assert!(l["points"][0].get("theta3_deg").is_some());
}
