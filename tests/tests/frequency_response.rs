#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Frequency responses against independent evaluations:
//! - the modal damping matrix equals the closed form `D = 2ζ L √(L⁻¹KL⁻ᵀ) Lᵀ` (`M = LLᵀ`),
//!   which needs no eigenvector normalisation;
//! - Bode magnitudes and phases equal a direct complex solve of `(K − ω²M + jωD) x = b` with
//!   that D, to 1e-9, for every transfer function including the locked ones (whose D is the
//!   closed form on the locked matrices: each system is damped in its own modes);
//! - the locked transfers equal the paper's eq. 3.6 built from the free ones;
//! - the unwrapped phase of a colocated transfer alternates between −180° and 0° across
//!   each dipole, and does not depend on the starting grid resolution.

use nalgebra::{Complex, DMatrix};

use secaflex_model::analysis::bode::{bode, unwrap_deg, BodeOptions};
use secaflex_model::analysis::transfer::{Siso, Tf};
use secaflex_model::model::{ModelRequest, Source};
use secaflex_model::Tolerances;

fn cplx(m: &DMatrix<f64>) -> DMatrix<Complex<f64>> {
    m.map(|x| Complex::new(x, 0.0))
}

/// `2ζ L √(L⁻¹ K L⁻ᵀ) Lᵀ`, the square root by a symmetric eigen-decomposition with negative
/// round-off clipped.
fn closed_form_damping(m: &DMatrix<f64>, k: &DMatrix<f64>, zeta: f64) -> DMatrix<f64> {
    let l = m.clone().cholesky().unwrap().l();
    let li = l.clone().try_inverse().unwrap();
    let a = &li * k * li.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let e = a.symmetric_eigen();
    let sq = DMatrix::from_diagonal(&e.eigenvalues.map(|x| x.max(0.0).sqrt()));
    let root = &e.eigenvectors * sq * e.eigenvectors.transpose();
    (&l * root * l.transpose()) * (2.0 * zeta)
}

fn direct(siso: &Siso, d: &DMatrix<f64>, s: Complex<f64>) -> Complex<f64> {
    let a = cplx(&siso.mass) * (s * s) + cplx(d) * s + cplx(&siso.stiffness);
    let x = a
        .lu()
        .solve(&siso.input.map(|v| Complex::new(v, 0.0)))
        .unwrap();
    let y: Complex<f64> = x.iter().zip(siso.output.iter()).map(|(a, b)| a * *b).sum();
    if siso.rate {
        y * s
    } else {
        y
    }
}

#[test]
fn modal_damping_matrix_is_the_closed_form() {
    let tol = Tolerances::default();
    for springs in [1, 2, 3] {
        let model = Source::Generated
            .model(&ModelRequest::fictitious(springs).theta2(45.0))
            .unwrap();
        let (m, k) = (&model.system.mass, &model.system.stiffness);
        let modes = secaflex_model::analysis::free_modes(m, k, &tol).unwrap();
        let d = secaflex_model::analysis::transfer::modal_damping(m, &modes, 0.01);
        let expect = closed_form_damping(m, k, 0.01);
        assert!(
            (&d - &expect).amax() <= 1e-9 * expect.amax(),
            "{springs} springs: {}",
            (&d - &expect).amax()
        );
    }
}

#[test]
fn bode_magnitude_and_phase_match_a_direct_complex_solve() {
    let tol = Tolerances::default();
    for (springs, theta) in [(2, 0.0), (1, 90.0), (3, 45.0)] {
        let model = Source::Generated
            .model(&ModelRequest::fictitious(springs).theta2(theta))
            .unwrap();
        for tf in Tf::ALL {
            let siso = Siso::new(&model.system, tf);
            for zeta in [0.001, 0.01] {
                let d = closed_form_damping(&siso.mass, &siso.stiffness, zeta);
                let modal = model.transfer(tf, zeta, &tol).unwrap();
                let mut ws = vec![0.7, 3.3, 9.1, 27.0, 150.0];
                // At the poles themselves, where the damping sets the whole value.
                ws.extend(modal.poles().iter().copied());
                for w in ws {
                    let s = Complex::new(0.0, w);
                    let h = direct(&siso, &d, s);
                    let g = modal.at(w);
                    let db = |x: Complex<f64>| 20.0 * x.norm().log10();
                    assert!(
                        (g.norm() - h.norm()).abs() <= 1e-9 * h.norm(),
                        "{} {} ζ={zeta} ω={w}: |modal| {} vs |direct| {} ({} dB)",
                        model.label(),
                        tf.name(),
                        g.norm(),
                        h.norm(),
                        db(h)
                    );
                    assert!((g - h).norm() <= 1e-9 * h.norm(), "phase too");
                }
            }
        }
    }
}

#[test]
fn locked_transfers_are_eq_3_6_of_the_free_ones() {
    let tol = Tolerances::default();
    let model = Source::Generated
        .model(&ModelRequest::fictitious(2).theta2(30.0))
        .unwrap();
    let h = |tf: Tf, s: Complex<f64>| model.transfer(tf, 0.0, &tol).unwrap().eval(s);
    for (re, im) in [(0.2, 1.0), (0.5, 6.0), (3.0, 40.0), (-2.0, 90.0)] {
        let s = Complex::new(re, im);
        let (h11, h12, h22) = (h(Tf::Nj11, s), h(Tf::Nj12, s), h(Tf::Nj22, s));
        let (w1, w2) = (h(Tf::Ne1, s), h(Tf::Ne2, s));
        // Joint 2 locked: Γ2 holds θ2 = 0, so Γ2 = −(h12/h22) Γ1.
        let cases = [
            (Tf::Nj11Locked2, h11 - h12 * h12 / h22),
            (Tf::Ne1Locked2, w1 - w2 * h12 / h22),
            (Tf::Nj22Locked1, h22 - h12 * h12 / h11),
            (Tf::Ne2Locked1, w2 - w1 * h12 / h11),
        ];
        for (tf, expect) in cases {
            let got = h(tf, s);
            assert!(
                (got - expect).norm() <= 1e-8 * expect.norm(),
                "{} at {s}: {got} vs eq. 3.6 {expect}",
                tf.name()
            );
        }
    }
}

#[test]
fn unwrap_follows_continuous_phase() {
    // A phase that goes down by 700° in steps of 70° (wrapped), then up by 200°.
    let truth: Vec<f64> = (0..=10)
        .map(|i| -90.0 - 70.0 * i as f64)
        .chain((1..=4).map(|i| -790.0 + 50.0 * i as f64))
        .collect();
    let wrapped: Vec<f64> = truth
        .iter()
        .map(|p| {
            let x = p.rem_euclid(360.0);
            if x > 180.0 {
                x - 360.0
            } else {
                x
            }
        })
        .collect();
    let u = unwrap_deg(&wrapped);
    for (a, b) in u.iter().zip(&truth) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
}

fn zeta_of_test() -> f64 {
    0.001
}

/// A colocated transfer (θ2/Γ2) has phase −180° below its first zero, 0° between each zero
/// and the next pole, −180° between each pole and the next zero (damped dipoles: ±a few °).
#[test]
fn colocated_phase_alternates_across_each_dipole_at_any_resolution() {
    let tol = Tolerances::default();
    let model = Source::Generated
        .model(&ModelRequest::fictitious(2))
        .unwrap();
    let tf = model.transfer(Tf::Nj22, zeta_of_test(), &tol).unwrap();
    let zeros: Vec<f64> = tf.zeros.quoted.iter().map(|q| q.modulus()).collect();
    let poles = tf.poles().to_vec();
    // Expected values hold for dipoles much wider than the damping (spacing > 10 ζ); the
    // narrower ones (the 4th here: 71.07 / 71.16 rad/s) are smeared and only checked for
    // resolution independence below.
    let zeta = 0.001;
    let mut marks = vec![(zeros[0] / 2.0, Some(-180.0))];
    for k in 0..poles.len() {
        let wide = poles[k] / zeros[k] - 1.0 > 10.0 * zeta;
        marks.push(((zeros[k] * poles[k]).sqrt(), wide.then_some(0.0)));
        let next = zeros.get(k + 1).copied().unwrap_or(2.0 * poles[k]);
        marks.push(((poles[k] * next).sqrt(), Some(-180.0)));
    }
    let mut phases = Vec::new();
    for per_decade in [15, 200, 800] {
        let mut o = BodeOptions::over(1.0, 1000.0);
        o.per_decade = per_decade;
        let b = bode(vec![("nj22".into(), tf.clone())], &o);
        let at: Vec<f64> = marks
            .iter()
            .map(|(w, _)| b.phase_at(0, *w).unwrap())
            .collect();
        for ((w, expect), got) in marks.iter().zip(&at) {
            let Some(expect) = expect else { continue };
            assert!(
                (got - expect).abs() < 5.0,
                "{per_decade}/decade: phase at {w:.2} rad/s = {got:.1}°, expected {expect}°"
            );
        }
        // The whole curve stays in the colocated band (no spurious 360° jumps).
        assert!(b.curves[0]
            .phase_deg
            .iter()
            .all(|p| (-181.0..=1.0).contains(p)));
        // Every step resolved.
        assert!(b.curves[0]
            .phase_deg
            .windows(2)
            .all(|w| (w[1] - w[0]).abs() <= 10.0 + 1e-9));
        phases.push(at);
    }
    for other in &phases[1..] {
        for (a, b) in phases[0].iter().zip(other) {
            assert!(
                (a - b).abs() < 1.0,
                "resolution-dependent phase: {a} vs {b}"
            );
        }
    }
}

/// The non-colocated ne2: the phase starts at −90° (ω/Γ of a rigid body is 1/s) and ends
/// on the high-frequency asymptote `H ≈ (c_ωᵀ M⁻¹ b) / s`: −90° or +90° by the sign of that
/// coefficient (computed here from M directly), modulo whole turns.
#[test]
fn non_colocated_phase_starts_and_ends_on_its_asymptotes() {
    let tol = Tolerances::default();
    let model = Source::Generated
        .model(&ModelRequest::fictitious(2))
        .unwrap();
    let sys = &model.system;
    let lead = sys.outputs[2].dot(&sys.mass.clone().lu().solve(&sys.inputs[1]).unwrap());
    let tf = model.transfer(Tf::Ne2, 0.001, &tol).unwrap();
    let b = bode(vec![("ne2".into(), tf)], &BodeOptions::over(0.1, 1e5));
    let p = &b.curves[0].phase_deg;
    assert!((p[0] + 90.0).abs() < 1.0, "start {}", p[0]);
    let expect = if lead > 0.0 { -90.0 } else { 90.0 };
    let last = *p.last().unwrap();
    let turns = (last - expect) / 360.0;
    assert!(
        (turns - turns.round()).abs() < 0.01,
        "end {last} vs {expect} mod 360"
    );
}
