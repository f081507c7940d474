#![allow(clippy::unwrap_used, clippy::expect_used)]
//! An independent second algorithm for the transmission zeros: the Rosenbrock system pencil of
//! the first-order realisation, solved by LAPACK's QZ (`dggev`, through SciPy's
//! `scipy.linalg.eig(a, b)`, the Python client `.ci/run` installs), against
//! `secaflex_model::analysis::zeros` (reduced second-order pencil, nalgebra Schur / symmetric
//! eigen) as reported by the data sheet.
//!
//! For `M q̈ + K q = b u`, `y = cᵀ q` the state is `x = [q; q̇]`,
//! `A = [[0, I], [−M⁻¹K, 0]]`, `B = [0; M⁻¹b]`, `C = [cᵀ, 0]`, and the zeros are the finite
//! generalised eigenvalues of `([[A, B], [C, 0]], [[I, 0], [0, 0]])`. The pencil has size
//! `2n + 1`; with relative degree 2 (`cᵀM⁻¹b ≠ 0`) it has `2n − 2` finite eigenvalues and 3
//! infinite ones, each extra pair of zeros at infinity moves two more to infinity.
//!
//! Agreement achieved (max relative difference, nearest-root matching; all well inside the
//! required 1e-9; LAPACK 3 through SciPy 1.17): five transfers 9.8e-11, locked-joint cases
//! 3.9e-11, free modes 2.0e-14, locked free modes vs colocated zeros 4.2e-13 (faer's QZ, used
//! before, gave 4.3e-11, 5.2e-11, 2.9e-14, 1.9e-13). The worst figures are always the highest,
//! real (non-minimum-phase) zeros ±294, ±353 rad/s of ne1 with 3 springs (fictitious3,
//! θ2 = 0°), against ~1e-13 for the low zeros: the first-order pencil carries `M⁻¹K` (entries
//! up to ω_max²) and works on s rather than s², which costs a few digits at the top of the
//! spectrum. Physically sound, not a defect of either algorithm.

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::sync::{Mutex, OnceLock};

use nalgebra::{Complex, DMatrix, DVector, Dyn};

use modelgen::{JointModel, Technique};
use secaflex_model::analysis::zeros;
use secaflex_model::model::dynamic::DynamicModel;
use secaflex_model::{Report, Tolerances};

use crate::support::clients;

/// Relative agreement required between the two algorithms.
const AGREE: f64 = 1e-9;

/// The physical spec: the agreement figures quoted above were measured on it.
fn spec() -> modelgen::Arm {
    modelgen::parse_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/secaflex-physical.toml"
    ))
    .unwrap()
}

/// One Python process answering QZ requests, a JSON line each way: `{"p", "e"}` (row-major
/// rows) in, `{"alpha", "beta"}` (`[re, im]` pairs: the eigenvalues `α/β`) out.
struct Qz {
    _child: Child,
    input: ChildStdin,
    output: BufReader<ChildStdout>,
}

const QZ_SERVER: &str = r#"
import json, sys
import numpy as np
from scipy.linalg import eig
for line in sys.stdin:
    r = json.loads(line)
    a, b = np.array(r["p"], dtype=float), np.array(r["e"], dtype=float)
    alpha, beta = eig(a, b, right=False, homogeneous_eigvals=True)
    pairs = lambda z: [[float(x.real), float(x.imag)] for x in z]
    print(json.dumps({"alpha": pairs(alpha), "beta": pairs(beta)}), flush=True)
"#;

/// The shared QZ process, or `None` (after saying so; a failure under CI) without SciPy.
fn qz_server() -> Option<&'static Mutex<Qz>> {
    static SERVER: OnceLock<Option<Mutex<Qz>>> = OnceLock::new();
    SERVER
        .get_or_init(|| {
            let py = clients::python_with("numpy, scipy")?;
            let mut child = Command::new(py)
                .args(["-c", QZ_SERVER])
                .stdin(Stdio::piped())
                .stdout(Stdio::piped())
                .spawn()
                .unwrap();
            let input = child.stdin.take().unwrap();
            let output = BufReader::new(child.stdout.take().unwrap());
            Some(Mutex::new(Qz {
                _child: child,
                input,
                output,
            }))
        })
        .as_ref()
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

/// The generalised eigenvalues of `(p, e)` as `(α, β)` pairs, by LAPACK's QZ.
fn qz(p: &DMatrix<f64>, e: &DMatrix<f64>) -> Vec<(Complex<f64>, Complex<f64>)> {
    let server = qz_server().expect("the tests return early without SciPy");
    let mut qz = server.lock().unwrap_or_else(|e| e.into_inner());
    let request = serde_json::json!({"p": rows(p), "e": rows(e)});
    writeln!(qz.input, "{request}").unwrap();
    let mut line = String::new();
    qz.output.read_line(&mut line).unwrap();
    let v: serde_json::Value = serde_json::from_str(&line).expect("QZ did not answer");
    let complex = |key: &str| -> Vec<Complex<f64>> {
        v[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|z| Complex::new(z[0].as_f64().unwrap(), z[1].as_f64().unwrap()))
            .collect()
    };
    complex("alpha").into_iter().zip(complex("beta")).collect()
}

/// The finite generalised eigenvalues of a pencil and how many were set aside.
#[derive(Debug, Clone)]
struct Roots {
    /// Finite roots away from the origin.
    finite: Vec<Complex<f64>>,
    /// Roots at the origin (`|s| < 1e-6 ×` the largest finite one).
    origin: usize,
    /// Infinite roots (`|β| ≤ 1e-9 |α|`, or `|α/β|` above the caller's cutoff).
    infinite: usize,
    /// Smallest `|β|/|α|` among the finite roots and largest among the infinite ones: how
    /// clean the finite / infinite split is.
    split: (f64, f64),
}

/// Generalised eigenvalues of `(P, E)` by LAPACK's QZ, classified; finite roots above
/// `cutoff` in modulus count as infinite (see `zeros_at_infinity_are_counted`).
fn pencil_roots(p: &DMatrix<f64>, e: &DMatrix<f64>, cutoff: f64) -> Roots {
    let pairs = qz(p, e);
    let (alpha, beta): (Vec<_>, Vec<_>) = pairs.into_iter().unzip();
    let mut finite = Vec::new();
    let mut infinite = 0;
    let mut split = (f64::INFINITY, 0.0f64);
    for (a, b) in alpha.iter().zip(&beta) {
        assert!(
            a.norm() > 0.0 || b.norm() > 0.0,
            "singular pencil (α = β = 0)"
        );
        let ratio = b.norm() / a.norm();
        if b.norm() <= 1e-9 * a.norm() || a.norm() > cutoff * b.norm() {
            infinite += 1;
            split.1 = split.1.max(ratio);
        } else {
            finite.push(a / b);
            split.0 = split.0.min(ratio);
        }
    }
    let largest = finite.iter().fold(0.0f64, |m, s| m.max(s.norm()));
    let before = finite.len();
    finite.retain(|s| s.norm() >= 1e-6 * largest);
    Roots {
        origin: before - finite.len(),
        finite,
        infinite,
        split,
    }
}

/// `M⁻¹ X` by Cholesky.
fn minv(m: &DMatrix<f64>, x: &DMatrix<f64>) -> DMatrix<f64> {
    m.clone()
        .cholesky()
        .expect("M not positive definite")
        .solve(x)
}

/// Transmission zeros of `cᵀ (M s² + K)⁻¹ b` from the Rosenbrock pencil.
fn qz_zeros(m: &DMatrix<f64>, k: &DMatrix<f64>, b: &DVector<f64>, c: &DVector<f64>) -> Roots {
    qz_zeros_below(m, k, b, c, f64::INFINITY)
}

/// [`qz_zeros`], counting the roots above `cutoff` in modulus as infinite.
fn qz_zeros_below(
    m: &DMatrix<f64>,
    k: &DMatrix<f64>,
    b: &DVector<f64>,
    c: &DVector<f64>,
    cutoff: f64,
) -> Roots {
    let n = m.nrows();
    let mk = minv(m, k);
    let mb = minv(m, &DMatrix::from_column_slice(n, 1, b.as_slice()));
    let size = 2 * n + 1;
    let p = DMatrix::from_fn(size, size, |i, j| match (i, j) {
        (i, j) if i < n && j >= n && j < 2 * n => f64::from(u8::from(j - n == i)),
        (i, j) if i >= n && i < 2 * n && j < n => -mk[(i - n, j)],
        (i, j) if i >= n && i < 2 * n && j == 2 * n => mb[(i - n, 0)],
        (i, j) if i == 2 * n && j < n => c[j],
        _ => 0.0,
    });
    let e = DMatrix::from_fn(size, size, |i, j| f64::from(u8::from(i == j && i < 2 * n)));
    pencil_roots(&p, &e, cutoff)
}

/// Free modes `s = ±jω` of `(M, K)` from QZ on `(K, M)` (`ω²` = eigenvalue).
fn qz_free_modes(m: &DMatrix<f64>, k: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let r = pencil_roots(k, m, f64::INFINITY);
    assert_eq!(r.infinite, 0);
    let mut out = Vec::new();
    for w2 in r.finite {
        assert!(w2.im.abs() <= 1e-12 * w2.norm() && w2.re > 0.0, "ω² = {w2}");
        let w = w2.re.sqrt();
        out.push(Complex::new(0.0, w));
        out.push(Complex::new(0.0, -w));
    }
    out
}

/// Largest relative distance from each `expected` root to its nearest unused `got` root
/// (matched by nearest root, not by index); the counts must agree.
fn max_rel_diff(what: &str, expected: &[Complex<f64>], got: &[Complex<f64>]) -> f64 {
    assert_eq!(
        expected.len(),
        got.len(),
        "{what}: {} roots expected, {} found\nexpected {expected:?}\nfound {got:?}",
        expected.len(),
        got.len()
    );
    let mut used = vec![false; got.len()];
    let mut worst = 0.0f64;
    for r in expected {
        let (j, d) = got
            .iter()
            .enumerate()
            .filter(|(j, _)| !used[*j])
            .map(|(j, g)| (j, (g - r).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        used[j] = true;
        worst = worst.max(d / r.norm());
    }
    worst
}

/// Input column and output row of each data-sheet transfer, in `Report::zeros` order: inputs
/// Γ1, Γ2; output rows theta1, theta2, omega (the spec's `[[sensor]]` order).
const TRANSFERS: [(&str, usize, usize); 5] = [
    ("nj11", 0, 0),
    ("nj12", 1, 0),
    ("nj22", 1, 1),
    ("ne1", 0, 2),
    ("ne2", 1, 2),
];

/// One SECAFLEX configuration: the data sheet and the matrices it was computed from.
struct Case {
    label: String,
    report: Report,
    m: DMatrix<f64>,
    k: DMatrix<f64>,
    b: [DVector<f64>; 2],
    c: [DVector<f64>; 3],
    joints: [usize; 2],
}

fn cases() -> Vec<Case> {
    let arm = spec();
    let mut out = Vec::new();
    for springs in 1..=3 {
        for deg in [0.0f64, 45.0, 90.0] {
            let mut dm = DynamicModel::new(&arm, Technique::Fictitious { springs }).unwrap();
            dm.params.set("theta2", deg.to_radians()).unwrap();
            let report = dm.report(&Tolerances::default()).unwrap();
            let mats = dm.matrices();
            assert_eq!(
                dm.model
                    .outputs
                    .iter()
                    .map(|o| o.name.as_str())
                    .collect::<Vec<_>>(),
                ["theta1", "theta2", "omega"]
            );
            let jc = &dm.model.joint_coordinates;
            out.push(Case {
                label: format!("fictitious{springs} θ2 = {deg}°"),
                report,
                b: [
                    mats.input.column(0).into_owned(),
                    mats.input.column(1).into_owned(),
                ],
                c: [
                    mats.output.row(0).transpose(),
                    mats.output.row(1).transpose(),
                    mats.output.row(2).transpose(),
                ],
                joints: [jc[0], jc[1]],
                m: mats.mass,
                k: mats.stiffness,
            });
        }
    }
    out
}

fn del(m: &DMatrix<f64>, i: usize) -> DMatrix<f64> {
    m.clone().remove_row(i).remove_column(i)
}

fn del_v(v: &DVector<f64>, i: usize) -> DVector<f64> {
    v.clone().remove_row(i)
}

/// All five data-sheet transfers, 1–3 springs, θ2 = 0°, 45°, 90°. Measured: worst 9.8e-11
/// (fictitious3 θ2 = 0° ne1). Every case has
/// 2 zeros at the origin (the rigid mode of the other joint) and exactly 3 infinite
/// eigenvalues (relative degree 2), with |β|/|α| = 0 exactly for the infinite ones and
/// ≥ 2.8e-3 for the finite ones.
#[test]
fn data_sheet_zeros_match_the_rosenbrock_pencil() {
    if qz_server().is_none() {
        return;
    }
    let mut worst = 0.0f64;
    for case in cases() {
        for (t, &(name, bi, ci)) in TRANSFERS.iter().enumerate() {
            let qz = qz_zeros(&case.m, &case.k, &case.b[bi], &case.c[ci]);
            let rep = &case.report.zeros[t];
            let what = format!("{} {name}", case.label);
            let d = max_rel_diff(&what, &rep.roots, &qz.finite);
            eprintln!(
                "{what}: {} zeros, {} at origin, {} infinite (β/α split {:.1e} | {:.1e}), max rel diff {d:.2e}",
                qz.finite.len(),
                qz.origin,
                qz.infinite,
                qz.split.0,
                qz.split.1
            );
            assert!(d <= AGREE, "{what}: relative difference {d:e}");
            assert_eq!(
                qz.infinite,
                3 + 2 * rep.at_infinity,
                "{what}: infinite zeros"
            );
            worst = worst.max(d);
        }
    }
    eprintln!("five transfers, worst relative difference {worst:.2e}");
}

/// The locked-joint cases of the data sheet (free modes, colocated zeros, tip zeros). Measured:
/// worst 3.9e-11 (fictitious3 θ2 = 90°, joint 2 locked, tip zeros Γ1 → ω).
#[test]
fn locked_joint_zeros_match_the_rosenbrock_pencil() {
    if qz_server().is_none() {
        return;
    }
    let mut worst = 0.0f64;
    for case in cases() {
        // locked1: joint 1 locked, [free modes, nj22, ne2]; locked2: joint 2 locked,
        // [free modes, nj11, ne1].
        for (locked, lists, bi, ci) in [
            (0, &case.report.locked1, 1, 1),
            (1, &case.report.locked2, 0, 0),
        ] {
            let j = case.joints[locked];
            let (m, k) = (del(&case.m, j), del(&case.k, j));
            let b = del_v(&case.b[bi], j);
            let what = format!("{} joint {} locked", case.label, locked + 1);
            let d_free = max_rel_diff(
                &format!("{what} free modes"),
                &lists[0].roots,
                &qz_free_modes(&m, &k),
            );
            let col = qz_zeros(&m, &k, &b, &del_v(&case.c[ci], j));
            let d_col = max_rel_diff(&format!("{what} colocated"), &lists[1].roots, &col.finite);
            let tip = qz_zeros(&m, &k, &b, &del_v(&case.c[2], j));
            let d_tip = max_rel_diff(&format!("{what} tip"), &lists[2].roots, &tip.finite);
            eprintln!("{what}: free modes {d_free:.2e}, colocated {d_col:.2e}, tip {d_tip:.2e}");
            for (d, part) in [
                (d_free, "free modes"),
                (d_col, "colocated zeros"),
                (d_tip, "tip zeros"),
            ] {
                assert!(d <= AGREE, "{what} {part}: relative difference {d:e}");
                worst = worst.max(d);
            }
            assert_eq!(
                col.infinite,
                3 + 2 * lists[1].at_infinity,
                "{what} colocated: infinite zeros"
            );
            assert_eq!(
                tip.infinite,
                3 + 2 * lists[2].at_infinity,
                "{what} tip: infinite zeros"
            );
        }
    }
    eprintln!("locked-joint cases, worst relative difference {worst:.2e}");
}

/// Free modes of the data sheet against QZ on `(K, M)`. Measured: worst 2.0e-14.
#[test]
fn free_modes_match_qz() {
    if qz_server().is_none() {
        return;
    }
    let mut worst = 0.0f64;
    for case in cases() {
        let d = max_rel_diff(
            &case.label,
            &case.report.free_modes.roots,
            &qz_free_modes(&case.m, &case.k),
        );
        assert!(
            d <= AGREE,
            "{} free modes: relative difference {d:e}",
            case.label
        );
        worst = worst.max(d);
    }
    eprintln!("free modes, worst relative difference {worst:.2e}");
}

/// The paper's identity: the free modes with a joint locked are the zeros of that joint's
/// colocated transfer in the free system (both from LAPACK here, neither from the library).
/// Measured: worst 4.2e-13.
#[test]
fn locked_free_modes_are_the_colocated_zeros() {
    if qz_server().is_none() {
        return;
    }
    let mut worst = 0.0f64;
    for case in cases() {
        for (locked, t) in [(1usize, 1usize), (0, 0)] {
            // Joint 2 locked ↔ nj22 (Γ2 → θ2); joint 1 locked ↔ nj11 (Γ1 → θ1).
            let j = case.joints[locked];
            let modes = qz_free_modes(&del(&case.m, j), &del(&case.k, j));
            let z = qz_zeros(&case.m, &case.k, &case.b[t], &case.c[t]);
            let what = format!("{} joint {} locked", case.label, locked + 1);
            let d = max_rel_diff(&what, &modes, &z.finite);
            eprintln!(
                "{what}: locked free modes vs nj{0}{0} QZ zeros {d:.2e}",
                locked + 1
            );
            assert!(d <= AGREE, "{what}: relative difference {d:e}");
            worst = worst.max(d);
        }
    }
    eprintln!("locked free modes = colocated zeros, worst relative difference {worst:.2e}");
}

/// Relative degree above 2: `cᵀ M⁻¹ b = 0` puts zeros at infinity. Measured agreement of the
/// finite zeros: 1.7e-16 for the diagonal mass matrix, 3.5e-16 for the full one.
#[test]
fn zeros_at_infinity_are_counted() {
    if qz_server().is_none() {
        return;
    }
    // Modulus above which a QZ root of these scale-1 problems counts as infinite (see the
    // full-mass case below).
    const BIG: f64 = 1e6;
    let tol = Tolerances::default();
    // M diagonal keeps M⁻¹b exact, so cᵀM⁻¹b is exactly 0 in both algorithms.
    let m = DMatrix::from_diagonal(&DVector::from_vec(vec![2.0, 1.5, 1.0]));
    let k = DMatrix::from_row_slice(3, 3, &[3.0, -1.0, -0.5, -1.0, 2.0, -0.5, -0.5, -0.5, 1.0]);
    let b = DVector::from_vec(vec![1.0, 0.0, 0.0]);
    // cᵀM⁻¹b = 0, cᵀM⁻¹KM⁻¹b = (K21/m2 + 2 K31/m3)/m1 ≠ 0: relative degree 4, one pair at ∞.
    let c = DVector::from_vec(vec![0.0, 1.0, 2.0]);
    assert_eq!(
        c.dot(&minv(&m, &DMatrix::from_column_slice(3, 1, b.as_slice())).column(0)),
        0.0
    );
    let z = zeros(&m, &k, &b, &c, Dyn(2), &tol).unwrap();
    assert_eq!(z.at_infinity, 1, "{z:?}");
    let qz = qz_zeros_below(&m, &k, &b, &c, BIG);
    assert_eq!(qz.infinite, 5);
    let d = max_rel_diff("relative degree 4", &z.roots(), &qz.finite);
    eprintln!(
        "relative degree 4: zeros {:?}, QZ {:?}, max rel diff {d:.2e}",
        z.roots(),
        qz.finite
    );
    assert_eq!(z.roots().len(), 2);
    assert!(d <= AGREE, "relative difference {d:e}");

    // A chain driven at one end and read at the other: constant numerator, no finite zeros,
    // both pairs at infinity (relative degree 6).
    let k = DMatrix::from_row_slice(3, 3, &[2.0, -1.0, 0.0, -1.0, 2.0, -1.0, 0.0, -1.0, 1.0]);
    let c = DVector::from_vec(vec![0.0, 0.0, 1.0]);
    let z = zeros(&m, &k, &b, &c, Dyn(2), &tol).unwrap();
    assert_eq!((z.len, z.at_infinity), (0, 2), "{z:?}");
    let qz = qz_zeros_below(&m, &k, &b, &c, BIG);
    assert_eq!((qz.finite.len(), qz.infinite), (0, 7));

    // A full mass matrix; c = w × e3 with w = M⁻¹b, so cᵀM⁻¹b = w1 w2 − w2 w1 is exactly 0
    // in floating point here too, and the library counts the pair at infinity. So does
    // LAPACK's QZ, without any cutoff (β = 0 exactly for the five infinite eigenvalues). (faer's
    // QZ, which this test used before, did not: its backward error turned the pair at infinity
    // into a finite real pair ±5.7e7, hence the cutoff `BIG` kept for the cases above.)
    let m = DMatrix::from_row_slice(3, 3, &[2.0, 0.5, 0.1, 0.5, 1.5, 0.3, 0.1, 0.3, 1.0]);
    let k = DMatrix::from_row_slice(3, 3, &[3.0, -1.0, 0.0, -1.0, 2.0, -0.5, 0.0, -0.5, 1.0]);
    let w = minv(&m, &DMatrix::from_column_slice(3, 1, b.as_slice()))
        .column(0)
        .into_owned();
    let c = w.cross(&DVector::from_vec(vec![0.0, 0.0, 1.0]));
    let z = zeros(&m, &k, &b, &c, Dyn(2), &tol).unwrap();
    assert_eq!(z.at_infinity, 1, "{z:?}");
    assert_eq!(c.dot(&w), 0.0);
    let qz = qz_zeros(&m, &k, &b, &c);
    eprintln!("full M: library zeros {:?}, QZ {qz:?}", z.roots());
    assert_eq!((qz.finite.len(), qz.origin, qz.infinite), (2, 0, 5));
    let d = max_rel_diff("full M, relative degree 4", &z.roots(), &qz.finite);
    eprintln!("full M, relative degree 4: max rel diff {d:.2e}");
    assert!(d <= AGREE, "relative difference {d:e}");
}

/// Flexible joints: the base motor's row of M is its own inertia alone, so for its torque
/// `b` and a sensor `c` reading the links `cᵀ M⁻¹ b = 0` exactly (relative degree 4: one pair
/// of zeros at infinity, `n − 2` finite pairs), which LAPACK's QZ finds as β = 0. Before the
/// reduced pencil's exactly zero column was deflated, the library's round-off left that pair
/// finite at 85° (±2.7e7 rad/s on the spec's values; ±9.8e6 at 89°) and made the transposed
/// solve disagree on a pair at every angle (the data sheet flagged two roots of this transfer
/// ill-conditioned from 0° to 180°). Checked here on the spec's values and on three
/// perturbations (every third parameter by 7–200 %): the counts, the finite zeros against QZ,
/// and against the transposed problem `bᵀ (M s² + K)⁻¹ c` (the same zeros). QZ works on the
/// first-order pencil, which loses digits at the top of the spectrum (the module doc): the
/// roots below half the largest are held to 1e-8 against it (measured: worst 3.8e-9, pattern 2
/// at 85°), all of them to 1e-6 (measured 1.2e-7, the top pair, 3.3e3 to 3.7e4 rad/s, which
/// goes to infinity as θ2 → 90°, where the pin force of a shoulder torque on link 2 is along
/// link 2 and a second pair leaves), and to 1e-8 against the transposed solve (measured:
/// worst 3.0e-9).
#[test]
fn flexible_joints_base_motor_to_tip_has_one_pair_at_infinity() {
    if qz_server().is_none() {
        return;
    }
    // The calibrated spec, whose flexible-joint sheet showed the spurious pairs.
    let arm = modelgen::parse_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/secaflex.toml"
    ))
    .unwrap();
    let tol = Tolerances::default();
    let (mut worst, mut worst_t) = (0.0f64, 0.0f64);
    for pattern in [None, Some(0), Some(1), Some(2)] {
        for deg in [0.0f64, 30.0, 60.0, 80.0, 85.0] {
            let mut dm = DynamicModel::new_with(
                &arm,
                Technique::Fictitious { springs: 2 },
                JointModel::Flexible,
            )
            .unwrap();
            let names: Vec<String> = dm.params.names().to_vec();
            for (i, name) in names.iter().enumerate() {
                if name != "theta2" && pattern.is_some_and(|k| (i + k) % 3 == 0) {
                    let v = dm.params.get(name).unwrap();
                    dm.params
                        .set(name, v * (1.0 + 0.07 * (i as f64 + 1.0)))
                        .unwrap();
                }
            }
            dm.params.set("theta2", deg.to_radians()).unwrap();
            let mats = dm.matrices();
            let b = mats.input.column(0).into_owned();
            let omega = dm
                .model
                .outputs
                .iter()
                .position(|o| o.name == "omega")
                .unwrap();
            let c = mats.output.row(omega).transpose();
            let (m, k) = (&mats.mass, &mats.stiffness);
            let d1 = Dyn(m.nrows() - 1);
            let z = zeros(m, k, &b, &c, d1, &tol).unwrap();
            let zt = zeros(m, k, &c, &b, d1, &tol).unwrap();
            let qz = qz_zeros(m, k, &b, &c);
            let what = format!("flexible joints, pattern {pattern:?}, θ2 = {deg}°, Γ1 → ω");
            assert_eq!(
                (z.at_infinity, zt.at_infinity),
                (1, 1),
                "{what}: {z:?} {zt:?}"
            );
            assert_eq!(qz.infinite, 5, "{what}: QZ {qz:?}");
            // Every QZ root matched to the nearest library root: below half the largest
            // modulus (the lower pairs, where QZ keeps more digits) to 1e-8, all to 1e-6; all
            // of them against the transposed solve to 1e-8.
            let d = max_rel_diff(&what, &qz.finite, &z.roots());
            let top = z.roots().iter().fold(0.0f64, |m, s| m.max(s.norm()));
            let d_low = qz
                .finite
                .iter()
                .filter(|s| s.norm() < 0.5 * top)
                .map(|s| {
                    let near = z
                        .roots()
                        .iter()
                        .map(|g| (g - s).norm())
                        .fold(f64::INFINITY, f64::min);
                    near / s.norm()
                })
                .fold(0.0f64, f64::max);
            let dt = max_rel_diff(&format!("{what} transposed"), &z.roots(), &zt.roots());
            eprintln!(
                "{what}: {} finite zeros, max rel diff {d_low:.2e} on the lower pairs and {d:.2e} on all (QZ), {dt:.2e} (transposed)",
                qz.finite.len()
            );
            assert!(
                d_low <= 1e-8,
                "{what}: relative difference {d_low:e}, lower pairs"
            );
            assert!(d <= 1e-6, "{what}: relative difference {d:e}");
            assert!(dt <= 1e-8, "{what} transposed: relative difference {dt:e}");
            worst = worst.max(d_low);
            worst_t = worst_t.max(dt);
        }
    }
    eprintln!(
        "flexible joints, base motor to tip: worst relative difference {worst:.2e} (QZ, lower pairs), {worst_t:.2e} (transposed)"
    );
}
