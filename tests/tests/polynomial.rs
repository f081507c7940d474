#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Technique 3, polynomial superelements (paper §2.2.4): the exact element integrals against an
//! independent quadrature, the clamped link against Euler–Bernoulli theory, the hub interface
//! condition (eq. 2.2), the 1-dof arm's non-minimum-phase tip zeros, and SECAFLEX's reduced
//! models against the converged beam solution (fictitious joints, 64 springs per link).

use nalgebra::{DMatrix, DVector, Dyn};

use modelgen::technique::polynomial::{cantilever_end_values, shape_set};
use modelgen::{JointModel, ParamValues, Reduction, Technique};
use secaflex_model::analysis::{free_modes, zeros};
use secaflex_model::model::dynamic::DynamicModel;
use secaflex_model::{Report, Tolerances};

const SECAFLEX: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/secaflex.toml");
const ONE_LINK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/one-link.toml");

/// The cardinal quintics written out by hand from their end conditions (N(0) = N'(0) = 0 and
/// one of N''(0), N(1), N'(1), N''(1) equal to 1): independent of the rational solve.
fn hand_cardinal(j: usize, s: f64) -> [f64; 3] {
    let c: [f64; 6] = match j {
        0 => [0.0, 0.0, 0.5, -1.5, 1.5, -0.5],
        1 => [0.0, 0.0, 0.0, 10.0, -15.0, 6.0],
        2 => [0.0, 0.0, 0.0, -4.0, 7.0, -3.0],
        _ => [0.0, 0.0, 0.0, 0.5, -1.0, 0.5],
    };
    let v: f64 = (0..6).map(|k| c[k] * s.powi(k as i32)).sum();
    let d1: f64 = (1..6).map(|k| k as f64 * c[k] * s.powi(k as i32 - 1)).sum();
    let d2: f64 = (2..6)
        .map(|k| (k * (k - 1)) as f64 * c[k] * s.powi(k as i32 - 2))
        .sum();
    [v, d1, d2]
}

/// Gauss–Legendre nodes and weights on [0, 1] (n points, exact to degree 2n − 1): the
/// library's rule on [−1, 1], mapped.
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    modelgen::numeric::gauss_legendre(n)
        .into_iter()
        .map(|(x, w)| (0.5 * (x + 1.0), 0.5 * w))
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn element_integrals_match_gauss_legendre_on_the_hand_written_quintics() {
    // Second method: 8-point Gauss–Legendre in f64 (exact for the degree-10 products) on the
    // hand-written cardinals, with the physical scalings L^p, p = (2, 0, 1, 2).
    let l = 1.39;
    let p = [2, 0, 1, 2];
    let xi_b = 0.61;
    let s = shape_set(l, 4, &[xi_b]);
    let gl = gauss_legendre(8);
    let phi = |j: usize, xi: f64| {
        let [v, d1, d2] = hand_cardinal(j, xi / l);
        let sc = l.powi(p[j]);
        [sc * v, sc * d1 / l, sc * d2 / (l * l)]
    };
    let quad = |f: &dyn Fn(f64) -> f64| gl.iter().map(|&(x, w)| w * l * f(x * l)).sum::<f64>();
    for i in 0..4 {
        let int = quad(&|x| phi(i, x)[0]);
        let int_x = quad(&|x| x * phi(i, x)[0]);
        assert!(rel(s.int_phi[i], int) < 1e-13, "∫φ{i}");
        assert!(rel(s.int_xi_phi[i], int_x) < 1e-13, "∫ξφ{i}");
        for j in 0..4 {
            let m = quad(&|x| phi(i, x)[0] * phi(j, x)[0]);
            let k = quad(&|x| phi(i, x)[2] * phi(j, x)[2]);
            assert!(rel(s.int_phi_phi[i][j], m) < 1e-13, "∫φ{i}φ{j}");
            assert!(rel(s.int_curv[i][j], k) < 1e-13, "∫φ{i}''φ{j}''");
        }
        assert!(rel(s.tip_value[i] + 1e-300, phi(i, l)[0] + 1e-300) < 1e-13);
        assert!((s.tip_slope[i] - phi(i, l)[1]).abs() < 1e-13);
        assert!((s.at[0].value[i] - phi(i, xi_b)[0]).abs() < 1e-14);
        assert!((s.at[0].slope[i] - phi(i, xi_b)[1]).abs() < 1e-14);
    }
}

/// βL of the lowest modes of a clamped-free segment from the element pencil (μ = EI = 1).
fn clamped_beta_l(l: f64, count: usize) -> Vec<f64> {
    let s = shape_set(l, count, &[]);
    let n = count;
    let m = DMatrix::from_fn(n, n, |i, j| s.int_phi_phi[i][j]);
    let k = DMatrix::from_fn(n, n, |i, j| s.int_curv[i][j]);
    let fm = free_modes(&m, &k, &Tolerances::default()).unwrap();
    fm.omega2
        .iter()
        .map(|w2| (w2 * l.powi(4)).powf(0.25))
        .collect()
}

#[test]
fn clamped_link_first_frequency_is_euler_bernoulli_theory() {
    // Theory: βL = 1.875104068711961 (1 + cos βL cosh βL = 0), ω = (βL)² √(EI/(μL⁴)).
    for (l, count) in [(1.0, 4), (1.39, 4), (1.4, 3)] {
        let bl = clamped_beta_l(l, count);
        let e = rel(bl[0], 1.875_104_068_711_961);
        assert!(
            e < 1e-3,
            "L = {l}, {count} coordinates: βL = {} ({e:e})",
            bl[0]
        );
        println!(
            "L = {l}, {count} coordinates: βL1 = {:.6}, βL2 = {:.4} (theory 4.6941)",
            bl[0], bl[1]
        );
    }
}

#[test]
fn cantilever_projection_rows_are_the_modes_end_values() {
    // The projection's rows (analytic cantilever modes, unit tip deflection) against the
    // element's own clamped-free eigenvector (Ritz on the quintic, an independent route):
    // mode 1's root curvature and tip slope agree to the Ritz accuracy, and φ''(L) = 0.
    let l = 2.0;
    let e = cantilever_end_values(l);
    assert_eq!(e[0][1], 1.0);
    assert!(e[0][3].abs() < 1e-9 && e[1][3].abs() < 1e-9);
    let s = shape_set(l, 4, &[]);
    let m = DMatrix::from_fn(4, 4, |i, j| s.int_phi_phi[i][j]);
    let k = DMatrix::from_fn(4, 4, |i, j| s.int_curv[i][j]);
    let fm = free_modes(&m, &k, &Tolerances::default()).unwrap();
    let v = fm.shapes.column(0);
    let (k0, slope, kl) = (v[0] / v[1], v[2] / v[1], v[3] / v[1]);
    println!(
        "mode 1: κ0 {k0:.5} vs {:.5}, α {slope:.5} vs {:.5}, κL {kl:.2e}",
        e[0][0], e[0][2]
    );
    assert!(rel(slope, e[0][2]) < 2e-3, "{slope} vs {}", e[0][2]);
    assert!(rel(k0, e[0][0]) < 2e-2, "{k0} vs {}", e[0][0]);
    assert!(kl.abs() < 0.05 * k0.abs());
}

fn one_link(technique: Technique) -> DynamicModel {
    let arm = modelgen::parse_file(ONE_LINK).unwrap();
    DynamicModel::new_with(&arm, technique, JointModel::Rigid).unwrap()
}

const FULL: Technique = Technique::Polynomial {
    reduce: None,
    tip_curvature: false,
};

#[test]
fn hub_interface_condition_holds_on_the_free_modes() {
    // Paper eq. 2.2: EI q3 = J_h q̈2 at a hub of inertia J_h (q3 the root curvature, q2 the hub
    // angle), i.e. EI κ0 = −ω² J_h θ in a free mode. Not imposed: it is the natural boundary
    // condition of the energy formulation, met by the Ritz solution to the accuracy of the mode.
    let m = one_link(FULL);
    assert_eq!(
        m.model.coordinates,
        [
            "theta1",
            "beam.root_curvature",
            "beam.tip_deflection",
            "beam.tip_slope"
        ]
    );
    let mats = m.matrices();
    let fm = free_modes(&mats.mass, &mats.stiffness, &Tolerances::default()).unwrap();
    assert_eq!(fm.rigid, 1);
    let (ei, jh) = (
        m.params.get("beam.ei").unwrap(),
        m.params.get("hub.motor_inertia").unwrap(),
    );
    for (mode, tol) in [(1, 0.02), (2, 0.15)] {
        let w2 = fm.omega2[mode];
        let v = fm.shapes.column(mode);
        let moment = ei * v[1];
        let hub = -w2 * jh * v[0];
        println!(
            "mode {mode}: ω = {:.3} rad/s, EI κ0 = {moment:.5}, J_h θ̈ = {hub:.5}",
            w2.sqrt()
        );
        assert!(rel(moment, hub) < tol, "mode {mode}: {moment} vs {hub}");
    }
}

/// Zeros (as s) of the hub-torque → output `row` transfer of a 1-dof model.
fn transfer_zeros(m: &DynamicModel, row: usize) -> Vec<nalgebra::Complex<f64>> {
    let mats = m.matrices();
    let n = mats.mass.nrows();
    let b: DVector<f64> = mats.input.column(0).into_owned();
    let c: DVector<f64> = mats.output.row(row).transpose();
    zeros(
        &mats.mass,
        &mats.stiffness,
        &b,
        &c,
        Dyn(n - 1),
        &Tolerances::default(),
    )
    .unwrap()
    .roots()
}

#[test]
fn one_link_tip_position_has_non_minimum_phase_zeros() {
    // The tip position y = L θ + w(L) of a hub-driven beam is non-colocated with the torque:
    // its lowest zeros are a real pair ±σ (one in the right half-plane). Independent check:
    // the fictitious joints with 64 springs (a consistent discretisation, O(1/n²)).
    let poly = one_link(FULL);
    let fic = one_link(Technique::Fictitious { springs: 64 });
    // The C rows by hand (L = 1 m, no yokes): y = L θ + w(L), i.e. [L, 0, 1, 0] on
    // (θ, κ0, y, α); with springs at ξ_k = (2k − 1)/128, y = L θ + Σ (L − ξ_k) φ_k.
    let x = poly.params.as_slice();
    let row: Vec<f64> = (0..4)
        .map(|i| poly.model.output.get(1, i).eval(x))
        .collect();
    assert_eq!(row, [1.0, 0.0, 1.0, 0.0]);
    for k in 1..=64 {
        let c = fic.model.output.get(1, k).eval(fic.params.as_slice());
        assert!(
            (c - (1.0 - (2 * k - 1) as f64 / 128.0)).abs() < 1e-14,
            "spring {k}: {c}"
        );
    }
    let zp = transfer_zeros(&poly, 1);
    let zf = transfer_zeros(&fic, 1);
    println!("polynomial tip zeros: {:?}", &zp[..zp.len().min(6)]);
    println!("fictitious 64 tip zeros: {:?}", &zf[..6]);
    let real = |z: &[nalgebra::Complex<f64>]| {
        z.iter()
            .find(|r| r.re > 0.0 && r.im.abs() < 1e-9 * r.re)
            .map(|r| r.re)
    };
    let (sp, sf) = (real(&zp).unwrap(), real(&zf).unwrap());
    assert!(rel(sp, sf) < 0.02, "NMP zero {sp} vs {sf}");
    // The lowest zero is that real pair (no imaginary zero below it).
    assert!(zp[0].im.abs() < 1e-9 * zp[0].re.abs() && rel(zp[0].re.abs(), sp) < 1e-12);
    // The colocated hub-angle transfer has only imaginary zeros (minimum phase).
    let zc = transfer_zeros(&poly, 0);
    assert!(zc.iter().all(|z| z.re.abs() <= 1e-9 * z.im.abs()), "{zc:?}");
}

fn report(technique: Technique, sets: &[(&str, f64)]) -> Report {
    let arm = modelgen::parse_file(SECAFLEX).unwrap();
    let mut m = DynamicModel::new_with(&arm, technique, JointModel::Rigid).unwrap();
    let mut p = ParamValues::defaults(&arm.params);
    for (k, v) in sets {
        p.set(k, *v).unwrap();
    }
    m.params = p;
    m.report(&Tolerances::default()).unwrap()
}

fn moduli(r: &secaflex_model::analysis::datasheet::RootList) -> Vec<f64> {
    r.quoted.iter().map(|q| q.modulus()).collect()
}

/// Worst relative error of the first `n` roots from `from`, over free modes, nj11 and nj22.
fn worst(a: &Report, b: &Report, from: usize, n: usize) -> f64 {
    let sets = [
        (&a.free_modes, &b.free_modes),
        (&a.zeros[0], &b.zeros[0]),
        (&a.zeros[2], &b.zeros[2]),
    ];
    sets.iter()
        .flat_map(|(x, y)| {
            let (x, y) = (moduli(x), moduli(y));
            (from..from + n).map(move |i| rel(x[i], y[i]))
        })
        .fold(0.0, f64::max)
}

#[test]
fn secaflex_reduced_models_against_the_converged_beam_solution() {
    // Truth: the converged beam solution of the same skeleton, fictitious joints with 64
    // springs per link (independent discretisation). Truncation: the first two free modes and
    // colocated zeros within 2 %, the next two within 6 % (issue 9). The cantilever projection
    // is a poorer basis for beams loaded by the elbow and payload: measured 3.8 % / 17 %.
    let truth = report(Technique::Fictitious { springs: 64 }, &[]);
    let trunc = report(
        Technique::Polynomial {
            reduce: Some(Reduction::Truncate),
            tip_curvature: false,
        },
        &[],
    );
    let proj = report(
        Technique::Polynomial {
            reduce: Some(Reduction::Project),
            tip_curvature: false,
        },
        &[],
    );
    let full = report(FULL, &[]);
    assert_eq!((trunc.n_dof, proj.n_dof, full.n_dof), (6, 6, 9));
    let (t12, t34) = (worst(&trunc, &truth, 0, 2), worst(&trunc, &truth, 2, 2));
    let (p12, p34) = (worst(&proj, &truth, 0, 2), worst(&proj, &truth, 2, 2));
    println!(
        "truncate: {:.2} % / {:.2} %, project: {:.2} % / {:.2} %",
        100.0 * t12,
        100.0 * t34,
        100.0 * p12,
        100.0 * p34
    );
    assert!(t12 < 0.02 && t34 < 0.06, "truncate {t12} {t34}");
    assert!(p12 < 0.045 && p34 < 0.19, "project {p12} {p34}");
    // Keeping the last link's tip curvature (20th order) instead of the paper's moment-free
    // tip closes the rest: the payload's inertia loads link 2's tip. Measured ≤ 0.05 %.
    let curv = report(
        Technique::Polynomial {
            reduce: None,
            tip_curvature: true,
        },
        &[],
    );
    assert_eq!(curv.n_dof, 10);
    let c14 = worst(&curv, &truth, 0, 4);
    println!("full with tip curvature: {:.3} %", 100.0 * c14);
    assert!(c14 < 0.005, "tip curvature {c14}");
    // At the defaults, truncation keeps the full model's first four free modes exactly.
    let (a, b) = (moduli(&trunc.free_modes), moduli(&full.free_modes));
    for i in 0..4 {
        assert!(rel(a[i], b[i]) < 1e-9, "mode {i}: {} vs {}", a[i], b[i]);
    }
}

#[test]
fn naked_arm_stays_coherent_with_fictitious_joints() {
    // §3.5.4: rotor inertias 0, local masses 1 kg. The full polynomial model and the
    // fictitious joints (2 springs, the paper's reference) still agree on the first two free
    // modes; the truth is the 64-spring model. (The truncation basis, computed at the
    // defaults, is not asked to follow such a change: see the README.)
    let naked = [
        ("joint1.motor_inertia", 0.0),
        ("joint2.motor_inertia", 0.0),
        ("elbow.mass", 1.0),
        ("payload.mass", 1.0),
    ];
    let truth = report(Technique::Fictitious { springs: 64 }, &naked);
    let full = report(FULL, &naked);
    let fic2 = report(Technique::Fictitious { springs: 2 }, &naked);
    let (f, t, c) = (
        moduli(&full.free_modes),
        moduli(&truth.free_modes),
        moduli(&fic2.free_modes),
    );
    println!(
        "naked free modes: polynomial {:?}\n  fictitious 2 {:?}\n  fictitious 64 {:?}",
        &f[..4],
        &c[..4],
        &t[..4]
    );
    for i in 0..2 {
        assert!(rel(f[i], t[i]) < 0.025, "mode {i}: {} vs {}", f[i], t[i]);
        assert!(
            rel(f[i], c[i]) < 0.04,
            "mode {i}: {} vs fictitious 2 {}",
            f[i],
            c[i]
        );
    }
}
