#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The common modal basis (paper §3.3) against independent computations: the transfer
//! functions rebuilt from the basis equal `cᵀ (M s² + K)⁻¹ b` solved directly (complex LU on
//! the original matrices) at several `s`; residues equal the limits `(s² + ωₖ²) H(s)` read
//! off the direct solve; the normalisation has the properties §3.3 states; the rigid-mode
//! choice is the documented one (its θ1 entry is `1/√M[θ1,θ1]` for the fictitious joints).

use nalgebra::{Complex, DMatrix, DVector};

use secaflex_model::analysis::basis::{modal_basis, BasisReport, ModalBasis};
use secaflex_model::analysis::transfer::ArmModel;
use secaflex_model::model::{ModelRequest, Source};
use secaflex_model::Tolerances;

fn spec_source() -> Source {
    Source::spec(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/secaflex.toml"
    )))
    .unwrap()
}

fn models() -> Vec<ArmModel> {
    let mut out = Vec::new();
    for (src, springs) in [
        (Source::Generated, 1),
        (Source::Generated, 2),
        (Source::Generated, 3),
        (spec_source(), 4),
    ] {
        for theta in [0.0, 45.0, 90.0, -30.0] {
            out.push(
                src.model(&ModelRequest::fictitious(springs).theta2(theta))
                    .unwrap(),
            );
        }
    }
    out.push(
        Source::Generated
            .model(
                &ModelRequest::fictitious(2)
                    .set("joint1.motor_inertia", 0.0)
                    .set("joint2.motor_inertia", 0.0),
            )
            .unwrap(),
    );
    out
}

fn cplx(m: &DMatrix<f64>) -> DMatrix<Complex<f64>> {
    m.map(|x| Complex::new(x, 0.0))
}

/// `y/u` at `s` by a direct complex solve of `(M s² + D s + K) x = b`, `y = cᵀx` (× s for
/// a rate output).
fn direct(
    m: &DMatrix<f64>,
    d: &DMatrix<f64>,
    k: &DMatrix<f64>,
    b: &DVector<f64>,
    c: &DVector<f64>,
    rate: bool,
    s: Complex<f64>,
) -> Complex<f64> {
    let a = cplx(m) * (s * s) + cplx(d) * s + cplx(k);
    let x = a
        .lu()
        .solve(&b.map(|v| Complex::new(v, 0.0)))
        .expect("regular");
    let y = x
        .iter()
        .zip(c.iter())
        .map(|(xi, ci)| xi * *ci)
        .sum::<Complex<f64>>();
    if rate {
        y * s
    } else {
        y
    }
}

const POINTS: [(f64, f64); 5] = [
    (0.3, 2.0),
    (0.1, 5.0),
    (20.0, 30.0),
    (-1.0, 70.0),
    (2.0, 0.5),
];

#[test]
fn basis_rebuilds_every_transfer_function() {
    let tol = Tolerances::default();
    for model in models() {
        let sys = &model.system;
        let n = sys.mass.nrows();
        let zero = DMatrix::zeros(n, n);
        let step1 = modal_basis(sys, &tol).unwrap();
        let step2 = step1.normalised().unwrap();
        for (i, b) in sys.inputs.iter().enumerate() {
            for (j, c) in sys.outputs.iter().enumerate() {
                for (re, im) in POINTS {
                    let s = Complex::new(re, im);
                    let h = direct(&sys.mass, &zero, &sys.stiffness, b, c, j == 2, s);
                    for basis in [&step1, &step2] {
                        let g = basis.eval(i, j, s, 0.0);
                        assert!(
                            (g - h).norm() <= 1e-10 * h.norm(),
                            "{} input {i} output {j} at {s}: basis {g} vs direct {h}",
                            model.label()
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn step_one_is_mass_normalised_with_the_documented_rigid_basis() {
    let tol = Tolerances::default();
    for model in models() {
        let sys = &model.system;
        let b = modal_basis(sys, &tol).unwrap();
        let n = sys.mass.nrows();
        let phi = &b.shapes;
        let gram = phi.transpose() * &sys.mass * phi;
        assert!(
            (&gram - DMatrix::<f64>::identity(n, n)).amax() < 1e-10,
            "ΦᵀMΦ = I"
        );
        let kk = phi.transpose() * &sys.stiffness * phi;
        let w2 = DMatrix::from_diagonal(&DVector::from_iterator(n, b.omega.iter().map(|w| w * w)));
        assert!(
            (&kk - w2).amax() <= 1e-9 * sys.stiffness.amax(),
            "ΦᵀKΦ = diag ω²"
        );
        // Rigid block of C for (θ1, θ2): upper triangular, positive diagonal.
        assert!(b.c[(1, 0)].abs() < 1e-12);
        assert!(b.c[(0, 0)] > 0.0 && b.c[(1, 1)] > 0.0);
        // Fictitious joints: the first rigid mode is θ1 alone (every spring angle and θ2
        // zero), mass-normalised: 1/√M[θ1,θ1].
        let j1 = sys.joints[0];
        let expect = 1.0 / sys.mass[(j1, j1)].sqrt();
        assert!((b.c[(0, 0)] - expect).abs() <= 1e-12 * expect);
        for i in 0..n {
            if i != j1 {
                assert!(phi[(i, 0)].abs() <= 1e-12, "rigid mode 1 moves only θ1");
            }
        }
        // Signs: B*[k, Γ1] > 0 for the flexible modes.
        for k in b.rigid..n {
            assert!(b.b[(k, 0)] > 0.0);
        }
    }
}

#[test]
fn step_two_leaves_the_minimum_parameter_set() {
    let tol = Tolerances::default();
    for model in models() {
        let sys = &model.system;
        let a = modal_basis(sys, &tol).unwrap();
        let b = a.normalised().unwrap();
        let n = sys.mass.nrows();
        for k in b.rigid..n {
            assert!((b.b[(k, 0)] - 1.0).abs() < 1e-14, "first column of B is 1");
            // Colocated encoders: the θ rows of C are in the ratio of the columns of B.
            let ratio = b.c[(1, k)] / b.c[(0, k)];
            assert!((ratio - b.b[(k, 1)]).abs() <= 1e-9 * b.b[(k, 1)].abs().max(1.0));
            // Residues are invariant.
            for i in 0..2 {
                for j in 0..3 {
                    let (r1, r2) = (a.residue(i, j, k), b.residue(i, j, k));
                    assert!((r1 - r2).abs() <= 1e-12 * r1.abs().max(1e-300));
                }
            }
        }
        // The minimal set: ω, B[k,Γ2], C[θ1,k], C[ω,k] rebuild the whole flexible part.
        for (m, k) in b.minimal().iter().zip(b.rigid..n) {
            assert_eq!(m.omega, b.omega[k]);
            assert!((m.c_theta2 - m.c_theta1 * m.b2).abs() <= 1e-9 * m.c_theta2.abs().max(1e-12));
        }
    }
}

/// Residue of mode k of the direct transfer: `lim (s² + ωₖ²) H(s)` as `s → jωₖ`, read as
/// the mean of the values at `s = jωₖ(1 ± ε)` (the O(ε) terms cancel, error O(ε²)).
#[test]
fn residues_are_the_limits_of_the_direct_transfer() {
    let tol = Tolerances::default();
    let model = Source::Generated
        .model(&ModelRequest::fictitious(2).theta2(30.0))
        .unwrap();
    let sys = &model.system;
    let n = sys.mass.nrows();
    let zero = DMatrix::zeros(n, n);
    let b = modal_basis(sys, &tol).unwrap().normalised().unwrap();
    for k in b.rigid..n {
        let w = b.omega[k];
        let eps = 1e-6;
        for (i, bi) in sys.inputs.iter().enumerate() {
            for (j, cj) in sys.outputs.iter().take(2).enumerate() {
                let at = |e: f64| {
                    let s = Complex::new(0.0, w * (1.0 + e));
                    (s * s + w * w) * direct(&sys.mass, &zero, &sys.stiffness, bi, cj, false, s)
                };
                let lim = (at(eps) + at(-eps)) * 0.5;
                let r = b.residue(i, j, k);
                let scale = b.residue(0, 0, k).abs().max(r.abs());
                assert!(
                    (lim.re - r).abs() <= 1e-7 * scale && lim.im.abs() <= 1e-7 * scale,
                    "mode {k} ({i}→{j}): limit {lim} vs residue {r}"
                );
            }
        }
    }
}

#[test]
fn basis_is_deterministic_and_its_json_has_the_documented_shape() {
    let tol = Tolerances::default();
    let model = Source::Generated
        .model(&ModelRequest::fictitious(2))
        .unwrap();
    let a = BasisReport::new(&model, &tol).unwrap().to_json();
    let b = BasisReport::new(&model, &tol).unwrap().to_json();
    assert_eq!(a, b);
    assert_eq!(a["n_dof"], 6);
    assert_eq!(a["rigid"], 2);
    assert_eq!(a["omega"].as_array().unwrap().len(), 6);
    assert_eq!(a["normalised"]["b"].as_array().unwrap().len(), 6);
    assert_eq!(a["normalised"]["c"].as_array().unwrap().len(), 3);
    assert_eq!(a["minimal"].as_array().unwrap().len(), 4);
    for key in ["nj11", "nj12", "nj22", "ne1", "ne2"] {
        assert_eq!(a["residues"][key].as_array().unwrap().len(), 4);
    }
    // Free modes of the basis = the data sheet's.
    let omega: Vec<f64> = a["omega"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let basis: ModalBasis = modal_basis(&model.system, &tol).unwrap();
    assert_eq!(omega, basis.omega);
}
