//! `secaflex export`: the JSON's shape and names; its first-order form against M, D, K, B, C
//! (rebuilt here with an LU inverse, not the exporter's Cholesky solve); the eigenvalues of A
//! against the data sheet's free modes (undamped: ±jω; damped: −ζω ± jω√(1−ζ²), the closed
//! form of modal damping); the CSV and Octave files against the JSON; the errors.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;

use nalgebra::{Complex, DMatrix};
use serde_json::Value;

use support::{json, ok, secaflex};

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows = v.as_array().unwrap();
    let cols = rows.first().map_or(0, |r| r.as_array().unwrap().len());
    DMatrix::from_fn(rows.len(), cols, |i, j| rows[i][j].as_f64().unwrap())
}

fn names(v: &Value) -> Vec<String> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap().to_string())
        .collect()
}

/// The same numbers, up to the reading: serde_json's default float parser is not correctly
/// rounded (one or two units in the last place), Rust's `str::parse` is.
fn same_numbers(a: &DMatrix<f64>, b: &DMatrix<f64>) -> bool {
    a.shape() == b.shape()
        && a.iter()
            .zip(b.iter())
            .all(|(x, y)| (x - y).abs() <= 4.0 * f64::EPSILON * y.abs())
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1e-300)
}

#[test]
fn json_has_the_names_and_shapes() {
    let v = json(&["export", "--format", "json"]);
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    assert_eq!(
        keys,
        [
            "coordinates",
            "inputs",
            "outputs",
            "output_is_rate",
            "M",
            "D",
            "K",
            "B",
            "C",
            "state_space",
            "header"
        ]
    );
    let q = names(&v["coordinates"]);
    assert_eq!(
        q.len(),
        6,
        "fictitious joints, 2 springs per link: 2 + 2·2 coordinates"
    );
    assert_eq!(&q[..3], ["theta1", "theta2", "link1.spring1"]);
    assert_eq!(names(&v["inputs"]), ["joint1.torque", "joint2.torque"]);
    // The spec's sensors (the torquemeters are outputs of flexible-joint models only).
    assert_eq!(names(&v["outputs"]), ["theta1", "theta2", "omega"]);
    assert_eq!(v["output_is_rate"], serde_json::json!([false, false, true]));
    for (k, shape) in [
        ("M", (6, 6)),
        ("D", (6, 6)),
        ("K", (6, 6)),
        ("B", (6, 2)),
        ("C", (3, 6)),
    ] {
        assert_eq!(matrix(&v[k]).shape(), shape, "{k}");
    }
    let ss = &v["state_space"];
    for (k, shape) in [
        ("A", (12, 12)),
        ("B", (12, 2)),
        ("C", (3, 12)),
        ("D", (3, 2)),
    ] {
        assert_eq!(matrix(&ss[k]).shape(), shape, "state_space.{k}");
    }
    assert_eq!(names(&ss["states"])[6], "d(theta1)/dt");
    let m = matrix(&v["M"]);
    assert!(rel(&m, &m.transpose()) < 1e-15, "M symmetric");
    let h = &v["header"];
    assert_eq!(h["technique"], "fictitious");
    assert_eq!(h["per_link"], 2);
    assert_eq!(h["joints"], "rigid");
    assert_eq!(h["model"], "fictitious2");
    assert_eq!(h["spec"], "specs/secaflex.toml");
    assert_eq!(h["theta2_deg"], 0.0);
    assert_eq!(h["damping_ratio"], 0.0);
    // The payload's mass as specs/secaflex.toml gives it.
    assert_eq!(h["parameters"]["payload.mass"], 5.63086);
    // The torque enters the drive coordinate; the data sheet's rigid inertia is M11.
    let ds = json(&["datasheet", "--json"]);
    assert_eq!(m[(0, 0)], ds["rigid_inertia"]["joint1"].as_f64().unwrap());
}

/// The first-order form rebuilt from the second-order matrices with an LU inverse of M.
fn check_state_space(v: &Value) {
    let (m, d, k, b, c) = (
        matrix(&v["M"]),
        matrix(&v["D"]),
        matrix(&v["K"]),
        matrix(&v["B"]),
        matrix(&v["C"]),
    );
    let n = m.nrows();
    let minv = m.clone().lu().try_inverse().unwrap();
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).fill_with_identity();
    a.view_mut((n, 0), (n, n)).copy_from(&(-&minv * &k));
    a.view_mut((n, n), (n, n)).copy_from(&(-&minv * &d));
    let mut bb = DMatrix::zeros(2 * n, b.ncols());
    bb.view_mut((n, 0), (n, b.ncols())).copy_from(&(&minv * &b));
    let mut cc = DMatrix::zeros(c.nrows(), 2 * n);
    for r in 0..c.nrows() {
        let off = if v["output_is_rate"][r].as_bool().unwrap() {
            n
        } else {
            0
        };
        cc.view_mut((r, off), (1, n)).copy_from(&c.row(r));
    }
    let ss = &v["state_space"];
    assert!(rel(&matrix(&ss["A"]), &a) < 1e-9, "A");
    assert!(rel(&matrix(&ss["B"]), &bb) < 1e-9, "B");
    assert_eq!(matrix(&ss["C"]), cc, "C");
    assert_eq!(matrix(&ss["D"]).amax(), 0.0, "D");
}

fn eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let mut e: Vec<Complex<f64>> = a.complex_eigenvalues().iter().copied().collect();
    e.sort_by(|x, y| x.norm().total_cmp(&y.norm()).then(x.im.total_cmp(&y.im)));
    e
}

/// The data sheet's free modes ω (positive imaginary parts of its ±jω list).
fn free_modes(theta: &str) -> Vec<f64> {
    let ds = json(&["datasheet", "--json", "--theta2", theta]);
    let mut w: Vec<f64> = ds["free_modes"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|p| p[1].as_f64().filter(|&im| im > 0.0))
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

#[test]
fn state_space_matches_the_second_order_model_and_the_free_modes() {
    for theta in ["0", "90"] {
        for zeta in ["0", "0.05"] {
            let v = json(&[
                "export",
                "--format",
                "json",
                "--theta2",
                theta,
                "--damping",
                zeta,
            ]);
            check_state_space(&v);
            let z: f64 = zeta.parse().unwrap();
            let a = matrix(&v["state_space"]["A"]);
            let e = eigenvalues(&a);
            let w = free_modes(theta);
            // Two rigid modes: four eigenvalues at the origin (two Jordan blocks).
            let (origin, flexible) = e.split_at(e.len() - 2 * w.len());
            assert_eq!(origin.len(), 4);
            assert!(origin.iter().all(|s| s.norm() < 1e-4 * w[0]), "{origin:?}");
            for (pair, &wk) in flexible.chunks(2).zip(&w) {
                // Modal damping: s = −ζω ± jω√(1 − ζ²).
                let expect = Complex::new(-z * wk, wk * (1.0 - z * z).sqrt());
                for s in pair {
                    let s = if s.im < 0.0 { s.conj() } else { *s };
                    let d = (s - expect).norm() / wk;
                    assert!(
                        d < 1e-9,
                        "θ2 = {theta}, ζ = {zeta}: {s} vs {expect} ({d:e})"
                    );
                }
            }
        }
    }
}

#[test]
fn the_dynamic_model_exports_the_same_matrices() {
    let g = json(&["export", "--format", "json", "--theta2", "30"]);
    let d = json(&[
        "export",
        "--format",
        "json",
        "--theta2",
        "30",
        "--spec",
        "specs/secaflex.toml",
    ]);
    assert_eq!(d["header"]["model"], "dynamic");
    assert_eq!(d["header"]["theta2_deg"], 30.0);
    assert_eq!(d["coordinates"], g["coordinates"]);
    assert_eq!(d["outputs"], g["outputs"]);
    for k in ["M", "K", "B", "C"] {
        assert!(rel(&matrix(&d[k]), &matrix(&g[k])) < 1e-12, "{k}");
    }
    // A length is fixed at build time in the generated models: the evaluator serves it.
    let l = json(&[
        "export",
        "--format",
        "json",
        "--set",
        "payload.position_x=1.5",
    ]);
    assert_eq!(l["header"]["model"], "dynamic");
    assert_eq!(l["header"]["parameters"]["payload.position_x"], 1.5);
}

#[test]
fn flexible_joints_export_the_torquemeters() {
    let v = json(&[
        "export",
        "--format",
        "json",
        "--joints",
        "flexible",
        "--damping",
        "0.01",
    ]);
    assert_eq!(
        names(&v["outputs"]),
        ["theta1", "theta2", "omega", "torque1", "torque2"]
    );
    assert_eq!(
        v["output_is_rate"],
        serde_json::json!([false, false, true, false, false])
    );
    assert_eq!(v["header"]["joints"], "flexible");
    check_state_space(&v);
    let v = json(&[
        "export",
        "--format",
        "json",
        "--technique",
        "assumed-modes",
        "--skeleton",
        "rough",
    ]);
    assert_eq!(v["header"]["skeleton"], "rough");
    check_state_space(&v);
}

fn csv(path: &std::path::Path) -> (Vec<String>, Vec<String>, DMatrix<f64>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let cols: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .skip(1)
        .map(String::from)
        .collect();
    let mut rows = Vec::new();
    let mut values = Vec::new();
    for l in lines {
        let mut f = l.split(',');
        rows.push(f.next().unwrap().to_string());
        values.extend(f.map(|x| x.parse::<f64>().unwrap()));
    }
    let m = DMatrix::from_row_slice(rows.len(), cols.len(), &values);
    (rows, cols, m)
}

#[test]
fn csv_and_m_files_hold_the_json_numbers() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("export-files");
    let _ = std::fs::remove_dir_all(&dir);
    let args = ["--theta2", "45", "--damping", "0.02"];
    let v = json(&[&["export", "--format", "json"][..], &args].concat());
    let csv_dir = dir.join("csv");
    let said = ok(&[
        &[
            "export",
            "--format",
            "csv",
            "--out",
            csv_dir.to_str().unwrap(),
        ][..],
        &args,
    ]
    .concat());
    assert!(said.starts_with("wrote 10 CSV files"), "{said}");
    let q = names(&v["coordinates"]);
    let x = names(&v["state_space"]["states"]);
    let (u, y) = (names(&v["inputs"]), names(&v["outputs"]));
    for (file, json_m, r, c) in [
        ("M.csv", &v["M"], &q, &q),
        ("D.csv", &v["D"], &q, &q),
        ("K.csv", &v["K"], &q, &q),
        ("B.csv", &v["B"], &q, &u),
        ("C.csv", &v["C"], &y, &q),
        ("ss_A.csv", &v["state_space"]["A"], &x, &x),
        ("ss_B.csv", &v["state_space"]["B"], &x, &u),
        ("ss_C.csv", &v["state_space"]["C"], &y, &x),
        ("ss_D.csv", &v["state_space"]["D"], &y, &u),
    ] {
        let (rows, cols, m) = csv(&csv_dir.join(file));
        assert_eq!(&rows, r, "{file} rows");
        assert_eq!(&cols, c, "{file} columns");
        // Shortest round-trip numbers: the f64 of the JSON.
        assert!(same_numbers(&m, &matrix(json_m)), "{file}");
    }
    let header = std::fs::read_to_string(csv_dir.join("header.csv")).unwrap();
    assert!(
        header.contains("\ntheta2_deg,45\n") && header.contains("\nrate_outputs,omega\n"),
        "{header}"
    );

    let m_file = dir.join("model.m");
    ok(&[
        &["export", "--format", "m", "--out", m_file.to_str().unwrap()][..],
        &args,
    ]
    .concat());
    let text = std::fs::read_to_string(&m_file).unwrap();
    assert!(text.contains("if exist('OCTAVE_VERSION', 'builtin')\n  pkg load control\nend\n"));
    assert!(text.contains(
        "sys = ss(A, B, C, D, 'InputName', inputs, 'OutputName', outputs, 'StateName', states);"
    ));
    // The rows of A as the script writes them.
    let start = text.find("\nA = [\n").unwrap() + "\nA = [\n".len();
    let end = start + text[start..].find("];").unwrap();
    let values: Vec<f64> = text[start..end]
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect();
    let a = matrix(&v["state_space"]["A"]);
    assert!(same_numbers(
        &DMatrix::from_row_slice(a.nrows(), a.ncols(), &values),
        &a
    ));
}

#[test]
fn bad_requests_are_usage_or_model_errors() {
    for (args, code, says) in [
        (&["export", "--format", "csv"][..], 2, "--out DIR"),
        (
            &["export", "--format", "json", "--technique", "exact"][..],
            2,
            "exact",
        ),
        (
            &["export", "--format", "json", "--damping", "1"][..],
            2,
            "damping",
        ),
        (
            &["export", "--format", "json", "--set", "nosuch=1"][..],
            2,
            "unknown parameter",
        ),
        (
            &["export", "--format", "json", "--roots", "3"][..],
            2,
            "--roots",
        ),
        (
            &["export", "--format", "json", "--springs", "1,2"][..],
            2,
            "--springs takes one value",
        ),
        (
            &["export", "--format", "json", "--reduce", "truncate"][..],
            2,
            "--reduce applies to --technique polynomial only",
        ),
        (&["export", "--json", "--format", "m"][..], 2, "--out FILE"),
        (&["export"][..], 2, "--format"),
        (&["export", "--format", "xml"][..], 2, "xml"),
        (
            &["export", "--format", "json", "--spec", "no/such/spec.toml"][..],
            1,
            "no/such/spec.toml",
        ),
    ] {
        let out = secaflex(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{args:?}: one line: {err}"
        );
    }
}

/// A count the spec's `[[model]]` list does not generate is evaluated at runtime, with the
/// note on stderr that the other commands print; the size is 2 + 2·7 coordinates.
#[test]
fn an_ungenerated_count_is_evaluated_with_a_note() {
    let out = secaflex(&["export", "--format", "json", "--springs", "7"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.starts_with("note: dynamic model evaluated from specs/secaflex.toml: no generated fictitious model with 7 per link"),
        "{err}"
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["header"]["model"], "dynamic");
    assert_eq!(names(&v["coordinates"]).len(), 16);
    check_state_space(&v);
    // A generated model prints no note.
    let out = secaflex(&["export", "--format", "json"]);
    assert!(out.status.success() && out.stderr.is_empty());
}

/// `--json` means what it means for every command: the JSON on stdout. Alone it is
/// `--format json`; with `--out` the file of `--format` is written as well.
#[test]
fn json_flag_prints_the_json_as_every_command_does() {
    let plain = ok(&["export", "--format", "json", "--theta2", "20"]);
    assert_eq!(ok(&["export", "--json", "--theta2", "20"]), plain);
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("export-json-flag");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let m_file = dir.join("model.m");
    let said = ok(&[
        "export",
        "--format",
        "m",
        "--out",
        m_file.to_str().unwrap(),
        "--json",
        "--theta2",
        "20",
    ]);
    assert_eq!(said, plain);
    assert!(std::fs::read_to_string(&m_file)
        .unwrap()
        .contains("sys = ss(A, B, C, D"));
    // Without --json, --out prints one line naming the file.
    let json_file = dir.join("model.json");
    let said = ok(&[
        "export",
        "--format",
        "json",
        "--out",
        json_file.to_str().unwrap(),
        "--theta2",
        "20",
    ]);
    assert!(
        said.starts_with("wrote ") && said.lines().count() == 1,
        "{said}"
    );
    assert_eq!(std::fs::read_to_string(&json_file).unwrap(), plain);
}
