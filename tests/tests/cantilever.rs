#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Closed-form Euler–Bernoulli checks of the fictitious-joints model on a uniform beam
//! (`tests/specs/uniform_beam.toml`: L = 1 m, EI = 1 N m², m = 1 kg, no yokes, no bodies, a
//! joint with gear ratio 1 and no motor inertia), where `ω_k = (β_k L)² √(EI / (m L³))`:
//!
//! - joint locked (coordinate 0 deleted): the clamped-free cantilever, `cos x cosh x = −1`;
//! - joint free: the pinned-free beam, `tan x = tanh x` (plus one rigid mode).
//!
//! The constants `β_k L` are computed here by bisection, an independent check of the
//! textbook values.

use modelgen::numeric::bisect;
use nalgebra::DMatrix;

use modelgen::Technique;
use secaflex_model::analysis::free_modes;
use secaflex_model::Tolerances;

const SPEC: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/specs/uniform_beam.toml");
/// EI, m, L of the spec.
const EI: f64 = 1.0;
const MASS: f64 = 1.0;
const LENGTH: f64 = 1.0;

/// `β_k L` of the clamped-free beam: `cos x cosh x = −1`, written `cos x + 1/cosh x = 0`.
fn clamped_free(k: usize) -> f64 {
    let f = |x: f64| x.cos() + 1.0 / x.cosh();
    match k {
        1 => bisect(f, 1.5, 2.5),
        2 => bisect(f, 4.5, 5.0),
        _ => unreachable!(),
    }
}

/// `β_k L` of the pinned-free beam: `tan x = tanh x`, written `sin x − cos x tanh x = 0`.
fn pinned_free(k: usize) -> f64 {
    let f = |x: f64| x.sin() - x.cos() * x.tanh();
    match k {
        1 => bisect(f, 3.5, 4.5),
        2 => bisect(f, 6.5, 7.5),
        _ => unreachable!(),
    }
}

fn omega(beta_l: f64) -> f64 {
    beta_l * beta_l * (EI / (MASS * LENGTH.powi(3))).sqrt()
}

/// `(M, K)` of the fictitious model with `n` springs, joint free.
fn matrices(n: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let arm = modelgen::parse_file(SPEC).unwrap();
    let model = modelgen::derive(&arm, "t", Technique::Fictitious { springs: n }).unwrap();
    assert_eq!(model.joint_coordinates, [0]);
    let mats = model.evaluate(&model.default_params());
    (mats.mass, mats.stiffness)
}

/// The flexible natural frequencies (rad/s, ascending), rigid modes left out.
fn flexible_omegas(m: &DMatrix<f64>, k: &DMatrix<f64>) -> (usize, Vec<f64>) {
    let fm = free_modes(m, k, &Tolerances::default()).unwrap();
    (
        fm.rigid,
        fm.omega2
            .iter()
            .skip(fm.rigid)
            .map(|w2| w2.sqrt())
            .collect(),
    )
}

/// Clamped-free modes with `n` springs: joint coordinate 0 deleted.
fn cantilever(n: usize) -> Vec<f64> {
    let (m, k) = matrices(n);
    let (m, k) = (
        m.remove_row(0).remove_column(0),
        k.remove_row(0).remove_column(0),
    );
    let (rigid, w) = flexible_omegas(&m, &k);
    assert_eq!(rigid, 0);
    assert_eq!(w.len(), n);
    w
}

/// Pinned-free modes with `n` springs: one rigid mode, then `n` flexible ones.
fn pinned(n: usize) -> Vec<f64> {
    let (m, k) = matrices(n);
    let (rigid, w) = flexible_omegas(&m, &k);
    assert_eq!(rigid, 1);
    assert_eq!(w.len(), n);
    w
}

#[test]
fn characteristic_roots_match_the_textbook() {
    for (x, book) in [
        (clamped_free(1), 1.875_104_07),
        (clamped_free(2), 4.694_091_13),
        (pinned_free(1), 3.926_602_31),
        (pinned_free(2), 7.068_582_75),
    ] {
        assert!((x - book).abs() < 1e-8, "{x} vs {book}");
    }
}

const NS: [usize; 4] = [8, 16, 32, 64];

/// Relative errors of the first `modes` frequencies for each n in `NS`, and the
/// ratios of successive errors.
fn convergence(modes: &[f64], f: impl Fn(usize) -> Vec<f64>) -> Vec<Vec<f64>> {
    NS.iter()
        .map(|&n| {
            let w = f(n);
            modes
                .iter()
                .enumerate()
                .map(|(i, &exact)| (w[i] - exact) / exact)
                .collect()
        })
        .collect()
}

/// The clamped-free cantilever (joint locked). Measured relative errors (ω_model −
/// ω_exact)/ω_exact, all from above:
///
/// | n  | mode 1    | mode 2    |
/// |----|-----------|-----------|
/// | 8  | 3.596e-3  | 1.257e-2  |
/// | 16 | 8.969e-4  | 3.120e-3  |
/// | 32 | 2.241e-4  | 7.786e-4  |
/// | 64 | 5.601e-5  | 1.946e-4  |
///
/// Error ratios per doubling 4.010, 4.002, 4.001 (mode 1) and 4.030, 4.007, 4.002 (mode 2):
/// order 2. Order-2 Richardson of n = 32, 64 matches theory to −1.1e-8 (mode 1) and
/// −1.1e-7 (mode 2).
#[test]
fn cantilever_converges_at_order_two() {
    let exact = [omega(clamped_free(1)), omega(clamped_free(2))];
    let err = convergence(&exact, cantilever);
    for (n, e) in NS.iter().zip(&err) {
        eprintln!(
            "cantilever n = {n}: relative errors {:.3e} {:.3e}",
            e[0], e[1]
        );
        assert!(e[0] > 0.0 && e[1] > 0.0, "n = {n}: not from above: {e:?}");
    }
    for mode in 0..2 {
        for w in err.windows(2) {
            let ratio = w[0][mode] / w[1][mode];
            eprintln!("cantilever mode {}: error ratio {ratio:.3}", mode + 1);
            assert!(
                (3.0..5.0).contains(&ratio),
                "mode {}: ratio {ratio}",
                mode + 1
            );
        }
    }
    let e64 = &err[3];
    assert!(e64[0].abs() < 1e-4, "mode 1 at n = 64: {}", e64[0]);
    assert!(e64[1].abs() < 4e-4, "mode 2 at n = 64: {}", e64[1]);

    // Richardson extrapolation of n = 32 and 64 (error ∝ 1/n²).
    let (w32, w64) = (cantilever(32), cantilever(64));
    for mode in 0..2 {
        let r = (4.0 * w64[mode] - w32[mode]) / 3.0;
        let rel = (r - exact[mode]) / exact[mode];
        eprintln!(
            "cantilever mode {}: Richardson {r:.9} vs {:.9}, relative {rel:.2e}",
            mode + 1,
            exact[mode]
        );
        assert!(
            rel.abs() < 1e-6,
            "mode {}: Richardson relative error {rel}",
            mode + 1
        );
    }
}

/// The pinned-free beam (joint free, no motor inertia): one rigid mode, then flexible modes
/// converging to `tan x = tanh x`. Measured: this case converges at order 4, not 2, and from
/// below (the cantilever: order 2, from above). The difference is the root boundary: here a
/// moment-free hinge, there a clamp whose moment the first spring, half a cell out, only
/// approximates; we did not analyse it further. Relative errors (ω_model − ω_exact)/ω_exact:
///
/// | n  | mode 1    | mode 2    |
/// |----|-----------|-----------|
/// | 8  | −3.751e-5 | −4.096e-4 |
/// | 16 | −2.475e-6 | −2.618e-5 |
/// | 32 | −1.567e-7 | −1.649e-6 |
/// | 64 | −9.889e-9 | −1.033e-7 |
///
/// Error ratios per doubling 15.16, 15.79, 15.85 (mode 1) and 15.65, 15.88, 15.97 (mode 2);
/// order-4 Richardson of n = 32, 64 matches theory to −9.9e-11 and −2.3e-10.
#[test]
fn pinned_free_converges_at_order_four() {
    let exact = [omega(pinned_free(1)), omega(pinned_free(2))];
    let err = convergence(&exact, pinned);
    for (n, e) in NS.iter().zip(&err) {
        eprintln!(
            "pinned-free n = {n}: relative errors {:.3e} {:.3e}",
            e[0], e[1]
        );
        assert!(e[0] < 0.0 && e[1] < 0.0, "n = {n}: not from below: {e:?}");
    }
    for mode in 0..2 {
        for w in err.windows(2) {
            let ratio = w[0][mode] / w[1][mode];
            eprintln!("pinned-free mode {}: error ratio {ratio:.3}", mode + 1);
            assert!(
                (12.0..20.0).contains(&ratio),
                "mode {}: ratio {ratio}",
                mode + 1
            );
        }
    }
    let e64 = &err[3];
    assert!(e64[0].abs() < 2e-8, "mode 1 at n = 64: {}", e64[0]);
    assert!(e64[1].abs() < 2e-7, "mode 2 at n = 64: {}", e64[1]);

    // Richardson extrapolation of n = 32 and 64 (error ∝ 1/n⁴).
    let (w32, w64) = (pinned(32), pinned(64));
    for mode in 0..2 {
        let r = (16.0 * w64[mode] - w32[mode]) / 15.0;
        let rel = (r - exact[mode]) / exact[mode];
        eprintln!(
            "pinned-free mode {}: Richardson {r:.10} vs {:.10}, relative {rel:.2e}",
            mode + 1,
            exact[mode]
        );
        assert!(
            rel.abs() < 1e-9,
            "mode {}: Richardson relative error {rel}",
            mode + 1
        );
    }
}
