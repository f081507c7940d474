#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The exact (dynamic-stiffness) model against textbook Euler–Bernoulli results, on the
//! uniform beam of `tests/specs/uniform_beam.toml` (L = 1 m, EI = 1 N m², m = 1 kg, so that
//! `ω_k = (β_k L)²` rad/s and `β_k L = √ω_k`):
//!
//! - joint locked: clamped-free, `cos x cosh x = −1`;
//! - joint free, no hub inertia: pinned-free, `tan x = tanh x` (plus the rigid mode);
//! - a tip mass equal to the beam's, joint locked: `1 + cos x cosh x + x (cos x sinh x −
//!   sin x cosh x) = 0`;
//! - a hub inertia `J` on the free joint: `→ ∞` clamped-free, `→ 0` pinned-free, and in between
//!   the closed-form hub equation `EI w''(0) = −J ω² w'(0)` solved here independently.
//!
//! The textbook constants are quoted to 7 decimals and checked to 1e-6; the characteristic
//! equations, bisected here independently to 1e-13, check the exact model to 1e-10.
//! No missed or duplicated roots: the Wittrick–Williams counts against the argument
//! principle (an independent count of the zeros of the entire characteristic function).

use modelgen::numeric::bisect;
use modelgen::ParamValues;
use secaflex_model::model::exact::{ExactModel, Search};

const SPEC: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/specs/uniform_beam.toml");
const TIP_MASS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/specs/uniform_beam_tip_mass.toml"
);

fn model(spec: &str, set: &[(&str, f64)]) -> ExactModel {
    let arm = modelgen::parse_file(spec).unwrap();
    let mut p = ParamValues::defaults(&arm.params);
    for (n, v) in set {
        p.set(n, *v).unwrap();
    }
    ExactModel::new(&arm, &p).unwrap()
}

/// `β_k L` (= √ω_k here) of the first `k` modes, joint locked or free.
fn beta_l(m: &ExactModel, locked: bool, k: usize) -> Vec<f64> {
    let locked: &[usize] = if locked { &[0] } else { &[] };
    let p = m.modes("modes", locked);
    let r = m.lowest_roots(&p, k, &Search::default()).unwrap();
    assert!(r.real.is_empty() && r.complex.is_empty());
    r.imaginary.iter().map(|w| w.sqrt()).collect()
}

fn close(x: f64, y: f64, tol: f64, what: &str) {
    eprintln!("{what}: {x:.10} vs {y:.10} (difference {:.2e})", x - y);
    assert!((x - y).abs() < tol, "{what}: {x} vs {y}");
}

#[test]
fn clamped_free() {
    let m = model(SPEC, &[]);
    let x = beta_l(&m, true, 3);
    for (i, book) in [1.875_104_1, 4.694_091_1, 7.854_757_4].iter().enumerate() {
        close(x[i], *book, 1e-6, &format!("clamped-free βL{}", i + 1));
    }
    // cos x cosh x = −1, as cos x + sech x = 0.
    let f = |x: f64| x.cos() + 1.0 / x.cosh();
    for (i, (lo, hi)) in [(1.5, 2.5), (4.5, 5.0), (7.5, 8.0)].iter().enumerate() {
        close(x[i], bisect(f, *lo, *hi), 1e-10, "clamped-free equation");
    }
}

#[test]
fn pinned_free() {
    let m = model(SPEC, &[]);
    let x = beta_l(&m, false, 2);
    for (i, book) in [3.926_602_3, 7.068_582_7].iter().enumerate() {
        close(x[i], *book, 1e-6, &format!("pinned-free βL{}", i + 1));
    }
    let f = |x: f64| x.sin() - x.cos() * x.tanh();
    for (i, (lo, hi)) in [(3.5, 4.5), (6.5, 7.5)].iter().enumerate() {
        close(x[i], bisect(f, *lo, *hi), 1e-10, "pinned-free equation");
    }
    // One rigid mode below the origin threshold, none elsewhere below the first flexible one.
    let p = m.modes("free", &[]);
    assert_eq!(m.count_below(&p, 1e-3).unwrap(), 1);
    assert_eq!(m.count_below(&p, 15.0).unwrap(), 1);
    assert_eq!(m.count_below(&p, 16.0).unwrap(), 2);
}

#[test]
fn clamped_free_with_tip_mass_ratio_one() {
    let m = model(TIP_MASS, &[]);
    let x = beta_l(&m, true, 2);
    close(
        x[0],
        1.247_9,
        1e-4,
        "tip mass ratio 1, βL1 (textbook ≈ 1.2479)",
    );
    // 1 + cos cosh + x (cos sinh − sin cosh) = 0, divided by cosh.
    let f = |x: f64| 1.0 / x.cosh() + x.cos() + x * (x.cos() * x.tanh() - x.sin());
    close(
        x[0],
        bisect(f, 1.0, 1.5),
        1e-10,
        "tip-mass equation, root 1",
    );
    close(
        x[1],
        bisect(f, 3.5, 4.5),
        1e-10,
        "tip-mass equation, root 2",
    );
}

/// The pinned beam with hub inertia `J` (dimensionless `η = J / (ρA L³)`): `w = A cos βx +
/// B sin βx + C cosh βx + D sinh βx`, `w(0) = 0`, `EI w''(0) = −J ω² w'(0)`, `w''(L) = w'''(L)
/// = 0`: the 4×4 determinant, each column of the tip rows divided by cosh x.
fn hub_equation(eta: f64) -> impl Fn(f64) -> f64 {
    move |x: f64| {
        let (c, s, t, h) = (x.cos(), x.sin(), x.tanh(), 1.0 / x.cosh());
        // Rows: w(0); root moment / (EI β²); w''(L)/β²; w'''(L)/β³ (tip rows ÷ cosh x).
        let m = [
            [1.0, 0.0, 1.0, 0.0],
            [-1.0, eta * x.powi(3), 1.0, eta * x.powi(3)],
            [-c * h, -s * h, 1.0, t],
            [s * h, -c * h, t, 1.0],
        ];
        det4(&m)
    }
}

fn det4(m: &[[f64; 4]; 4]) -> f64 {
    let mut a = *m;
    let mut det = 1.0;
    for k in 0..4 {
        let p = (k..4)
            .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
            .unwrap();
        if p != k {
            a.swap(p, k);
            det = -det;
        }
        det *= a[k][k];
        if a[k][k] == 0.0 {
            return 0.0;
        }
        let pivot = a[k];
        for row in a.iter_mut().skip(k + 1) {
            let f = row[k] / pivot[k];
            for (x, p) in row.iter_mut().zip(pivot.iter()).skip(k) {
                *x -= f * p;
            }
        }
    }
    det
}

#[test]
fn hub_inertia_limits_and_closed_form() {
    // The hub is the drive's rotor (gear ratio 1): J on θ.
    let clamped = [1.875_104_1, 4.694_091_1];
    let pinned = [3.926_602_3, 7.068_582_7];
    // Free joint: rigid mode first (left out), then the flexible ones.
    let big = model(SPEC, &[("root.motor_inertia", 1e9)]);
    let x = beta_l(&big, false, 2);
    for i in 0..2 {
        close(x[i], clamped[i], 1e-6, "hub inertia 1e9: clamped limit");
    }
    let small = model(SPEC, &[("root.motor_inertia", 1e-12)]);
    let x = beta_l(&small, false, 2);
    for i in 0..2 {
        close(x[i], pinned[i], 1e-6, "hub inertia 1e-12: pinned limit");
    }
    for eta in [0.1, 1.0, 10.0] {
        let m = model(SPEC, &[("root.motor_inertia", eta)]);
        let x = beta_l(&m, false, 2);
        // The roots lie between the clamped and pinned ones, in (0.5, 4.5) and (4.5, 7.5).
        let f = hub_equation(eta);
        close(
            x[0],
            bisect(&f, 1.8, 4.0),
            1e-10,
            &format!("hub η = {eta}, root 1"),
        );
        close(
            x[1],
            bisect(&f, 4.6, 7.1),
            1e-10,
            &format!("hub η = {eta}, root 2"),
        );
    }
}

#[test]
fn wittrick_williams_counts_match_the_argument_principle() {
    for (spec, set) in [
        (SPEC, vec![]),
        (TIP_MASS, vec![]),
        (SPEC, vec![("root.motor_inertia", 1.0)]),
    ] {
        let m = model(spec, &set);
        let origin = 1e-6 * m.scale;
        for locked in [&[][..], &[0][..]] {
            let p = m.modes("modes", locked);
            // Radii between roots (ω = x², x up to ~ 11).
            for radius in [10.0, 50.0, 130.0] {
                let ww = m.count_below(&p, radius).unwrap() - m.count_below(&p, origin).unwrap();
                let ap =
                    m.winding_count(&p, radius).unwrap() - m.winding_count(&p, origin).unwrap();
                eprintln!("{spec} locked {locked:?} below {radius}: WW {ww}, winding {ap}");
                assert_eq!(ww, ap);
            }
        }
    }
}
