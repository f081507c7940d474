#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Technique 2, assumed cantilever-free modes (paper §2.2.3), against closed-form theory and
//! independent methods:
//!
//! - a single clamped link reproduces the textbook `β_k L` (the shapes are exact there);
//! - the closed-form shape integrals (orthogonality included) equal Gauss–Legendre quadrature
//!   converged to round-off;
//! - on SECAFLEX the technique is a Rayleigh–Ritz method: its free modes lie above the exact
//!   (dynamic-stiffness) ones and fall towards them as modes are added;
//! - the rough skeleton gives lower frequencies (§3.5.3); the "naked" arm makes the technique
//!   diverge from fictitious joints and the exact model (§3.5.4);
//! - the paper's parametrisation (θ2 from the undeformed link 1) is the same system.

use nalgebra::DMatrix;

use modelgen::numeric::gauss_legendre;
use modelgen::technique::assumed_modes::{self, beta_l, CantileverMode};
use modelgen::{JointModel, ParamValues, Shapes, Skeleton, Technique};
use secaflex_model::analysis::free_modes;
use secaflex_model::model::dynamic::DynamicModel;
use secaflex_model::model::exact::{ExactModel, Search};
use secaflex_model::{Report, Tolerances};

const UNIFORM: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/specs/uniform_beam.toml");
const CALIBRATED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/secaflex.toml");
const PHYSICAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../specs/secaflex-physical.toml"
);

/// §3.5.4's "naked" arm: rotors removed, local masses 1 kg (`secaflex study`'s case).
use secaflex_model::paper::study::NAKED;

fn assumed(modes: usize, skeleton: Skeleton) -> Technique {
    Technique::AssumedModes {
        modes,
        skeleton,
        shapes: Shapes::Free,
    }
}

/// The flexible natural frequencies (rad/s, ascending) of (M, K), rigid modes left out.
fn omegas(m: &DMatrix<f64>, k: &DMatrix<f64>) -> Vec<f64> {
    let fm = free_modes(m, k, &Tolerances::default()).unwrap();
    fm.omega2
        .iter()
        .skip(fm.rigid)
        .map(|w2| w2.sqrt())
        .collect()
}

/// Deletes row and column `i` (locks coordinate i).
fn lock(a: &DMatrix<f64>, i: usize) -> DMatrix<f64> {
    a.clone().remove_row(i).remove_column(i)
}

#[test]
fn single_clamped_link_reproduces_beta_l() {
    // Textbook roots of cos x cosh x = −1 (16 digits, e.g. Blevins table 8-1a); the paper's
    // DESIGN values 1.8751, 4.6941, 7.8548 are these rounded to 4 decimals.
    let book = [
        1.875_104_068_711_961,
        4.694_091_132_974_175,
        7.854_757_438_237_613,
    ];
    let paper: [f64; 3] = [1.8751, 4.6941, 7.8548];
    for (k, (b, p)) in book.iter().zip(paper).enumerate() {
        assert!((b - p).abs() < 0.5e-4);
        assert!((beta_l(k + 1) - b).abs() < 1e-13);
    }
    // uniform_beam.toml: L = 1 m, EI = 1 N m², m = 1 kg, so ω_k = (β_k L)² rad/s; the joint
    // locked is the clamped-free beam.
    let arm = modelgen::parse_file(UNIFORM).unwrap();
    for n in 1..=3 {
        let model = modelgen::derive(&arm, "t", assumed(n, Skeleton::Yokes)).unwrap();
        let e = model.evaluate(&model.default_params());
        let w = omegas(&lock(&e.mass, 0), &lock(&e.stiffness, 0));
        assert_eq!(w.len(), n);
        for (k, wk) in w.iter().enumerate() {
            let bl = wk.sqrt();
            assert!(
                (bl - book[k]).abs() < 1e-6 * book[k],
                "{n} modes: β{}L = {bl}, textbook {}",
                k + 1,
                book[k]
            );
        }
    }
}

/// ∫₀ᴸ f by composite Gauss–Legendre, `panels` panels of 20 points.
fn quad(f: impl Fn(f64) -> f64, l: f64, panels: usize) -> f64 {
    let gl = gauss_legendre(20);
    let h = l / panels as f64;
    (0..panels)
        .map(|p| {
            let a = p as f64 * h;
            gl.iter()
                .map(|(x, w)| w * f(a + 0.5 * h * (x + 1.0)))
                .sum::<f64>()
                * 0.5
                * h
        })
        .sum()
}

type Integrand<'a> = dyn Fn(f64) -> f64 + 'a;

#[test]
fn closed_form_integrals_equal_converged_quadrature() {
    // Independent method: quadrature of the shapes themselves. 8 and 16 panels of 20 points
    // agree to round-off (converged), and both equal the closed forms the technique uses.
    let l = 1.39;
    let modes: Vec<CantileverMode> = (1..=6).map(|k| CantileverMode::new(k, l)).collect();
    let shapes = assumed_modes::shape_set(6, l, &[]);
    let tol = 1e-12;
    for (i, mi) in modes.iter().enumerate() {
        let checks: [(&str, f64, &Integrand); 2] = [
            ("∫φ", shapes.int_phi[i], &|x| mi.derivatives(x)[0]),
            ("∫ξφ", shapes.int_xi_phi[i], &|x| {
                x * mi.derivatives(x)[0]
            }),
        ];
        for (what, closed, f) in checks {
            let (q8, q16) = (quad(f, l, 8), quad(f, l, 16));
            assert!(
                (q8 - q16).abs() < tol * l * l,
                "{what} mode {i}: not converged"
            );
            assert!(
                (q16 - closed).abs() < tol * l * l,
                "{what} mode {i}: {q16} vs {closed}"
            );
        }
        for (j, mj) in modes.iter().enumerate() {
            let pp = quad(|x| mi.derivatives(x)[0] * mj.derivatives(x)[0], l, 16);
            let cc = quad(|x| mi.derivatives(x)[2] * mj.derivatives(x)[2], l, 16);
            // Orthogonality: ∫φiφj = L δij, ∫φi''φj'' = β⁴ L δij.
            assert!(
                (pp - shapes.int_phi_phi[i][j]).abs() < tol * l,
                "∫φ{i}φ{j} = {pp}"
            );
            let scale = mi.int_curv2().max(mj.int_curv2());
            assert!(
                (cc - shapes.int_curv[i][j]).abs() < tol * scale,
                "∫φ{i}''φ{j}'' = {cc}"
            );
        }
        // Tip values: |φ(L)| = 2 in this normalisation.
        assert!((shapes.tip_value[i].abs() - 2.0).abs() < 1e-12);
    }
}

fn report(spec: &str, technique: Technique, sets: &[(&str, f64)]) -> Report {
    let arm = modelgen::parse_file(spec).unwrap();
    let mut m = DynamicModel::new(&arm, technique).unwrap();
    for (n, v) in sets {
        m.params.set(n, *v).unwrap();
    }
    m.report(&Tolerances::default()).unwrap()
}

fn free4(r: &Report) -> Vec<f64> {
    r.free_modes
        .quoted
        .iter()
        .take(4)
        .map(|q| q.modulus())
        .collect()
}

fn exact_free4(spec: &str, sets: &[(&str, f64)]) -> Vec<f64> {
    let arm = modelgen::parse_file(spec).unwrap();
    let mut p = ParamValues::defaults(&arm.params);
    for (n, v) in sets {
        p.set(n, *v).unwrap();
    }
    let m = ExactModel::new(&arm, &p).unwrap();
    free4(
        &m.report(4, &Search::default(), &Tolerances::default())
            .unwrap(),
    )
}

#[test]
fn rayleigh_ritz_bounds_the_exact_free_modes_from_above_and_converges() {
    // Independent method: the exact dynamic-stiffness model of the same (yoke) skeleton.
    // Measured (physical spec, θ2 = 0, rad/s): exact 8.28 15.75 44.18 69.05; assumed modes
    // 2/link 8.36 16.26 51.60 75.37, 4/link 8.31 16.00 47.22 71.47, 8/link 8.29 15.88 45.58
    // 70.22: slow (the free-tip shapes carry no tip moment, and the elbow's inertia imposes one).
    let exact = exact_free4(PHYSICAL, &[]);
    let mut previous = vec![f64::INFINITY; 4];
    for n in [2, 4, 8] {
        let w = free4(&report(PHYSICAL, assumed(n, Skeleton::Yokes), &[]));
        for k in 0..4 {
            assert!(
                w[k] >= exact[k] * (1.0 - 1e-9),
                "{n} modes, mode {k}: {} < exact {}",
                w[k],
                exact[k]
            );
            assert!(w[k] <= previous[k], "{n} modes, mode {k}: not decreasing");
        }
        previous = w;
    }
    // 8 modes per link: within 5 % of the exact model on the four lowest free modes.
    for k in 0..4 {
        assert!(
            (previous[k] / exact[k] - 1.0) < 0.05,
            "mode {k}: {} vs {}",
            previous[k],
            exact[k]
        );
    }
}

#[test]
fn rough_skeleton_lowers_the_frequencies() {
    // §3.5.3: "a general decrease in the frequencies ... the greater apparent length of the
    // flexible members due to a more rough skeleton". Both on the calibrated spec, 2 modes.
    let yokes = free4(&report(CALIBRATED, assumed(2, Skeleton::Yokes), &[]));
    let rough = free4(&report(CALIBRATED, assumed(2, Skeleton::Rough), &[]));
    for k in 0..4 {
        assert!(
            rough[k] < yokes[k],
            "mode {k}: rough {} ≥ yokes {}",
            rough[k],
            yokes[k]
        );
    }
}

#[test]
fn naked_arm_makes_assumed_modes_diverge_while_fictitious_joints_stay_coherent() {
    // §3.5.4. Measured (calibrated spec, θ2 = 0, rad/s): exact 25.72 37.43 70.24 115.92;
    // fictitious 2 springs 25.30 37.07 73.89 114.43 (≤ 5.2 %); assumed modes 2/link
    // 27.86 39.02 100.20 181.53 (+43 %, +57 % on modes 3–4). With the arm loaded, the
    // assumed modes' worst deviation is +23 % (mode 3).
    let exact = exact_free4(CALIBRATED, NAKED);
    let fict = free4(&report(
        CALIBRATED,
        Technique::Fictitious { springs: 2 },
        NAKED,
    ));
    let am = free4(&report(CALIBRATED, assumed(2, Skeleton::Yokes), NAKED));
    let dev = |w: &[f64]| -> Vec<f64> { w.iter().zip(&exact).map(|(a, e)| a / e - 1.0).collect() };
    assert!(
        dev(&fict).iter().all(|d| d.abs() < 0.06),
        "fictitious {:?}",
        dev(&fict)
    );
    let d = dev(&am);
    assert!(d[2] > 0.3 && d[3] > 0.3, "assumed modes {d:?}");
}

#[test]
fn paper_parametrisation_is_the_same_system_with_torque_through_the_tip_slopes() {
    let arm = modelgen::parse_file(PHYSICAL).unwrap();
    let (n, sk) = (2, Skeleton::Yokes);
    let rel = assumed_modes::derive(&arm, "r", n, sk, JointModel::Rigid).unwrap();
    let und = assumed_modes::paper_parametrisation(&arm, "u", n, sk, JointModel::Rigid).unwrap();
    let p = rel.default_params();
    let (er, eu) = (rel.evaluate(&p), und.evaluate(&p));
    // K diagonal (orthogonal shapes) in both; the Γ2 column of B has −φ1j'(L) on link 1's
    // shapes (coordinates 2, 3) in the paper's coordinates.
    for e in [&er, &eu] {
        for i in 0..6 {
            for j in 0..6 {
                if i != j {
                    assert_eq!(e.stiffness[(i, j)], 0.0);
                }
            }
        }
    }
    let links = assumed_modes::beam_links(&arm, n, sk);
    for j in 0..2 {
        assert_eq!(er.input[(2 + j, 1)], 0.0);
        let want = -links[0].shapes.tip_slope[j];
        assert!((eu.input[(2 + j, 1)] - want).abs() < 1e-14 * want.abs());
    }
    // Same free modes (a change of coordinates).
    let (wr, wu) = (
        omegas(&er.mass, &er.stiffness),
        omegas(&eu.mass, &eu.stiffness),
    );
    for (a, b) in wr.iter().zip(&wu) {
        assert!((a - b).abs() < 1e-9 * a, "{a} vs {b}");
    }
}

#[test]
fn clamped_beam_with_a_tip_mass_converges_to_the_textbook_root_from_above() {
    // uniform_beam_tip_mass.toml, joint locked: 1 + cos x cosh x + x (cos x sinh x − sin x
    // cosh x) = 0 (mass ratio 1); its first root by bisection (independent of the model).
    // Measured: β1L = 1.253958, 1.248855, 1.248044, 1.247934 with 1, 2, 4, 8 modes against
    // 1.247917 (the tip shear the free-tip shapes lack makes the convergence slow).
    let f = |x: f64| 1.0 + x.cos() * x.cosh() + x * (x.cos() * x.sinh() - x.sin() * x.cosh());
    let (mut lo, mut hi) = (1.0f64, 1.5f64);
    assert!(f(lo) * f(hi) < 0.0);
    while hi - lo > 1e-14 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) < 0.0) == (f(lo) < 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let book = 0.5 * (lo + hi);
    assert!((book - 1.2479).abs() < 1e-4, "{book}");
    let arm = modelgen::parse_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/specs/uniform_beam_tip_mass.toml"
    ))
    .unwrap();
    let mut previous = f64::INFINITY;
    for n in [1, 2, 4, 8] {
        let model = modelgen::derive(&arm, "t", assumed(n, Skeleton::Yokes)).unwrap();
        let e = model.evaluate(&model.default_params());
        let bl = omegas(&lock(&e.mass, 0), &lock(&e.stiffness, 0))[0].sqrt();
        assert!(
            bl >= book * (1.0 - 1e-12) && bl <= previous,
            "{n} modes: {bl}"
        );
        previous = bl;
        eprintln!("{n} modes: β1L = {bl:.8} (textbook {book:.8})");
    }
    assert!(previous / book - 1.0 < 1e-4);
}

fn loaded(modes: usize) -> Technique {
    Technique::AssumedModes {
        modes,
        skeleton: Skeleton::Yokes,
        shapes: Shapes::Loaded,
    }
}

/// Four lowest moduli of a root list.
fn four(r: &secaflex_model::analysis::datasheet::RootList) -> Vec<f64> {
    r.quoted.iter().take(4).map(|q| q.modulus()).collect()
}

fn exact_report(spec: &str) -> Report {
    let arm = modelgen::parse_file(spec).unwrap();
    let p = ParamValues::defaults(&arm.params);
    ExactModel::new(&arm, &p)
        .unwrap()
        .report(4, &Search::default(), &Tolerances::default())
        .unwrap()
}

#[test]
fn loaded_roots_reduce_to_the_textbook_values() {
    use assumed_modes::{loaded_beta_l, LoadRatios};
    // No load: the cantilever-free roots (closed form, `cos x cosh x = −1`).
    let none = LoadRatios {
        mass: 0.0,
        moment: 0.0,
        inertia: 0.0,
    };
    for (k, x) in loaded_beta_l(5, none).unwrap().iter().enumerate() {
        assert!((x - beta_l(k + 1)).abs() < 1e-13, "{k}: {x}");
    }
    // Tip mass equal to the beam's: β₁L = 1.2479 (Blevins table 8-8, the value the tip-mass
    // test above uses), the root of 1 + cos x cosh x + x (cos x sinh x − sin x cosh x) = 0.
    let unit = LoadRatios {
        mass: 1.0,
        moment: 0.0,
        inertia: 0.0,
    };
    let roots = loaded_beta_l(3, unit).unwrap();
    assert!((roots[0] - 1.2479).abs() < 5e-5, "{}", roots[0]);
    let book = |x: f64| 1.0 + x.cos() * x.cosh() + x * (x.cos() * x.sinh() - x.sin() * x.cosh());
    for x in &roots {
        // The textbook function grows like eˣ: relative zero.
        assert!(
            book(*x).abs() < 1e-12 * x.cosh() * (1.0 + x),
            "{x}: {}",
            book(*x)
        );
    }
    // A load that is not a rigid body (S² > m J) is refused, not a panic.
    let bad = LoadRatios {
        mass: 1.0,
        moment: 2.0,
        inertia: 1.0,
    };
    assert!(loaded_beta_l(2, bad).is_err());
}

#[test]
fn loaded_shapes_satisfy_their_boundary_conditions_and_converged_quadrature() {
    use assumed_modes::{loaded_shape_set_with, LoadRatios, LoadedMode, TipLoad};
    // SECAFLEX-like link 1 load: beam 6.5 kg, 1.39 m; 21 kg at 0.13 m with 0.5 kg m².
    let (l, mb) = (1.39, 6.5);
    let load = TipLoad {
        mass: 21.0,
        offset_moment: 21.0 * 0.13,
        inertia: 0.5 + 21.0 * 0.13 * 0.13,
    };
    let r = LoadRatios::new(load, mb, l);
    let roots = assumed_modes::loaded_beta_l(6, r).unwrap();
    for &x in &roots {
        let m = LoadedMode::new(x, r, l);
        let [w0, s0, ..] = m.derivatives(0.0);
        let [w, s, c, t] = m.derivatives(l);
        let b = x / l;
        assert!(
            w0.abs() < 1e-12 && s0.abs() < 1e-12 * b,
            "{x}: root {w0} {s0}"
        );
        // EI φ'' = ω² (S φ + J φ'), EI φ''' = −ω² (m φ + S φ'), ω²/EI = β⁴/μ.
        let k = b.powi(4) / (mb / l);
        let scale = b.powi(3) * (1.0 + w.abs() + s.abs());
        assert!(
            (c - k * (load.offset_moment * w + load.inertia * s)).abs() < 1e-9 * scale,
            "{x}: moment"
        );
        assert!(
            (t + k * (load.mass * w + load.offset_moment * s)).abs() < 1e-9 * scale,
            "{x}: shear"
        );
    }
    // Two quadrature orders agree to round-off.
    let a = loaded_shape_set_with(6, l, mb, load, &[0.3], 20).unwrap();
    let b = loaded_shape_set_with(6, l, mb, load, &[0.3], 28).unwrap();
    let close = |x: f64, y: f64, s: f64| assert!((x - y).abs() <= 1e-13 * s, "{x} vs {y}");
    for i in 0..6 {
        close(a.int_phi[i], b.int_phi[i], l);
        close(a.int_xi_phi[i], b.int_xi_phi[i], l * l);
        // ∫φ² = L (the normalisation).
        close(a.int_phi_phi[i][i], l, l);
        for j in 0..6 {
            close(a.int_phi_phi[i][j], b.int_phi_phi[i][j], l);
            let s = (a.int_curv[i][i] * a.int_curv[j][j]).sqrt();
            close(a.int_curv[i][j], b.int_curv[i][j], s);
            // Exact modes of a mass-loaded beam are stiffness-orthogonal.
            if i != j {
                assert!(
                    a.int_curv[i][j].abs() < 1e-9 * s,
                    "{i}{j}: {}",
                    a.int_curv[i][j]
                );
            }
        }
    }
}

/// Free modes, nj11, nj22 (four lowest each) of a report.
fn roots12(r: &Report) -> [Vec<f64>; 3] {
    [four(&r.free_modes), four(&r.zeros[0]), four(&r.zeros[2])]
}

#[test]
fn loaded_shapes_meet_the_issue_bar_and_converge_on_both_specs() {
    // Independent method: the exact dynamic-stiffness model. Tolerances: the issue's bar (free
    // modes 1–2 within 2 %, 3–4 within 6 %) with 2 modes per link, 1 % with 3; Rayleigh–Ritz
    // from above. Measured (calibrated, Δ to exact): 1 mode +0.2 +4.7 %, 2 modes 8.34 14.75
    // 38.64 60.73 rad/s (+0.0 +0.6 +1.0 +1.3 %), 3 modes +0.0 +0.1 +0.1 +0.1 %.
    for spec in [CALIBRATED, PHYSICAL] {
        let exact = roots12(&exact_report(spec));
        let mut previous: Option<[Vec<f64>; 3]> = None;
        for n in [1, 2, 3] {
            let got = roots12(&report(spec, loaded(n), &[]));
            let count = if n == 1 { 2 } else { 4 };
            for (what, (g, e)) in ["free", "nj11", "nj22"].iter().zip(got.iter().zip(&exact)) {
                for k in 0..count {
                    let d = g[k] / e[k] - 1.0;
                    assert!(
                        d > -1e-9,
                        "{spec} {n} {what} {k}: {} below exact {}",
                        g[k],
                        e[k]
                    );
                    let bar = match (n, k) {
                        (1, _) => 0.06,
                        (2, 0 | 1) => 0.02,
                        (2, _) => 0.06,
                        _ => 0.01,
                    };
                    assert!(d < bar, "{spec} {n} {what} {k}: {:+.2} %", 100.0 * d);
                }
            }
            if let Some(p) = &previous {
                for (g, q) in got.iter().zip(p) {
                    for k in 0..2 {
                        assert!(g[k] <= q[k] * (1.0 + 1e-9), "{spec} {n}: not decreasing");
                    }
                }
            }
            previous = Some(got);
        }
        // Better than the free shapes at 2 modes per link on every one of the four free modes.
        let free = free4(&report(spec, assumed(2, Skeleton::Yokes), &[]));
        let load = free4(&report(spec, loaded(2), &[]));
        for k in 0..4 {
            assert!(load[k] < free[k], "{spec} {k}");
        }
    }
}

#[test]
fn lumping_the_links_beyond_is_a_small_improvement() {
    // Measured (calibrated, 2 modes, rad/s): cut 8.33996 14.75459 38.64562 60.73078, lumped
    // 8.33986 14.75419 38.64105 60.73469: within 0.02 %, lower on three of the four
    // (Rayleigh–Ritz: lower is closer to the exact model).
    use assumed_modes::Beyond;
    let arm = modelgen::parse_file(CALIBRATED).unwrap();
    let run = |beyond| {
        let sm = assumed_modes::derive_beyond(
            &arm,
            "m",
            2,
            Skeleton::Yokes,
            Shapes::Loaded,
            beyond,
            JointModel::Rigid,
        )
        .unwrap();
        let params = sm.default_params();
        free4(
            &DynamicModel { model: sm, params }
                .report(&Tolerances::default())
                .unwrap(),
        )
    };
    let (cut, lumped) = (run(Beyond::Ignored), run(Beyond::PointMass));
    for k in 0..4 {
        assert!(
            (cut[k] / lumped[k] - 1.0).abs() < 2e-4,
            "{k}: {cut:?} {lumped:?}"
        );
    }
    assert!(
        (0..4).filter(|&k| lumped[k] < cut[k]).count() >= 3,
        "{cut:?} {lumped:?}"
    );
    assert_eq!(assumed_modes::LOADED_BEYOND, Beyond::PointMass);
}

#[test]
#[ignore]
fn measure_loaded_variants() {
    use assumed_modes::Beyond;
    for spec in [CALIBRATED, PHYSICAL] {
        let ex = exact_report(spec);
        println!(
            "{spec}\n exact free {:?} nj11 {:?} nj22 {:?}",
            four(&ex.free_modes),
            four(&ex.zeros[0]),
            four(&ex.zeros[2])
        );
        let arm = modelgen::parse_file(spec).unwrap();
        for beyond in [Beyond::Ignored, Beyond::PointMass] {
            for n in [1, 2, 3] {
                let sm = assumed_modes::derive_beyond(
                    &arm,
                    "m",
                    n,
                    Skeleton::Yokes,
                    Shapes::Loaded,
                    beyond,
                    JointModel::Rigid,
                )
                .unwrap();
                let params = sm.default_params();
                let m = DynamicModel { model: sm, params };
                let r = m.report(&Tolerances::default()).unwrap();
                let rel = |a: Vec<f64>, b: Vec<f64>| {
                    a.iter()
                        .zip(&b)
                        .map(|(x, y)| format!("{x:.2} ({:+.1}%)", 100.0 * (x / y - 1.0)))
                        .collect::<Vec<_>>()
                        .join(" ")
                };
                println!(
                    " {beyond:?} {n}: free {}\n    nj11 {}\n    nj22 {}",
                    rel(four(&r.free_modes), four(&ex.free_modes)),
                    rel(four(&r.zeros[0]), four(&ex.zeros[0])),
                    rel(four(&r.zeros[2]), four(&ex.zeros[2]))
                );
            }
        }
    }
}
