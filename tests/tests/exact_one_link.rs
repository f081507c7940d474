#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The exact model of the one-link arm (`specs/one-link.toml`: hub inertia J, a uniform
//! clamped beam, a tip mass m) against an independent reference written here: the classical
//! 4×4 Euler–Bernoulli boundary-value determinant of hub + clamped beam + tip mass.
//!
//! The transverse displacement is `w(x) = Σ cᵢ Kᵢ(x)` with the Krylov functions
//! `Kᵢ(x) = Σₙ zⁿ x^{4n+i−1} / (4n+i−1)!`, `z = β⁴ = μ λ / EI`, `λ = −s²` (entire in `λ`,
//! real for either sign; `K₁' = z K₄`, `Kᵢ₊₁' = Kᵢ`), so that `c = (w, w', w'', w''')(0)`.
//! The rows, from Hamilton's principle (`θ = w'(0)` the hub angle, `y = w(L)` the tip position):
//!
//! - `w(0) = 0` (the beam is clamped to the hub on its axis);
//! - hub: `−λ J w'(0) − EI w''(0) = τ`;
//! - tip moment: `EI w''(L) − λ I w'(L) = 0` (`I` the tip body's inertia);
//! - tip force: `−λ m w(L) − EI w'''(L) = 0`.
//!
//! Free modes: `det A(λ) = 0`. The zeros of `θ/τ`: the hub row replaced by `w'(0) = 0`; the
//! zeros of `y/τ` (Cramer: the numerator of `rᵀ A⁻¹ e_hub` is `A` with the hub row replaced by
//! the output row `r`): the hub row replaced by `w(L) = 0`. Roots are found here by a sign
//! scan of the determinant on both semi-axes (`λ = ω²`: imaginary roots `±jω`; `λ = −σ²`:
//! real roots `±σ`) and bisection — an independent root finder (the exact model counts with
//! Wittrick–Williams and the argument principle).
//!
//! And the textbook limits on the same spec: hub inertia → ∞ and no tip mass, clamped-free
//! `βL = 1.87510407, 4.69409113, 7.85475744`; no hub inertia, no tip mass, pinned-free
//! `βL = 3.92660231, 7.06858275` (the first flexible ones).

use modelgen::numeric::bisect;
use modelgen::{ParamValues, Shapes, Skeleton, Technique};
use secaflex_model::analysis::roots::{Quoted, Tolerances};
use secaflex_model::model::dynamic::DynamicModel;
use secaflex_model::model::exact::{ExactModel, RootSet, Search};

const SPEC: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/one-link.toml");

/// The spec's values, as the hand-written determinant needs them (read from the arm, so that
/// a changed spec changes both sides).
struct Beam {
    l: f64,
    ei: f64,
    mu: f64,
    hub: f64,
    tip_mass: f64,
    tip_inertia: f64,
}

fn arm_and_params(set: &[(&str, f64)]) -> (modelgen::Arm, ParamValues, Beam) {
    let arm = modelgen::parse_file(SPEC).unwrap();
    let mut p = ParamValues::defaults(&arm.params);
    for (n, v) in set {
        p.set(n, *v).unwrap();
    }
    let get = |n: &str| p.get(n).unwrap();
    let beam = Beam {
        l: arm.links[0].length,
        ei: get("beam.ei"),
        mu: get("beam.mass") / arm.links[0].length,
        hub: get("hub.motor_inertia") * get("hub.gear_ratio").powi(2),
        tip_mass: get("tip_mass.mass"),
        tip_inertia: get("tip_mass.inertia"),
    };
    // The reference assumes the beam starts on the hub axis and the tip mass sits at its end.
    assert!(arm.links[0].root_yoke.is_none() && arm.links[0].tip_yoke.is_none());
    assert_eq!(arm.bodies[0].position, [arm.links[0].length, 0.0]);
    (arm, p, beam)
}

/// The Krylov functions `K₁ … K₄` at `x` for `z = β⁴`, in closed form (the power series
/// `Σ zⁿ x^{4n+i−1}/(4n+i−1)!` summed): for `z > 0`, `u = z^{1/4} x`,
/// `K = ((cosh u + cos u)/2, (sinh u + sin u)/2β, (cosh u − cos u)/2β², (sinh u − sin u)/2β³)`;
/// for `z = −4a⁴ < 0`, `u = a x`, `K = (cosh u cos u, (cosh u sin u + sinh u cos u)/2a,
/// sinh u sin u/2a², (cosh u sin u − sinh u cos u)/4a³)`. (The series itself alternates for
/// `z < 0` and loses digits there: summed in f64 it moved the 4th real hub → tip zero by
/// 3.1e-6 relative against the same determinant evaluated at 60 digits.)
fn krylov(z: f64, x: f64) -> [f64; 4] {
    if z > 0.0 {
        let b = z.powf(0.25);
        let u = b * x;
        let (ch, sh, (s, c)) = (u.cosh(), u.sinh(), u.sin_cos());
        [
            (ch + c) / 2.0,
            (sh + s) / (2.0 * b),
            (ch - c) / (2.0 * b * b),
            (sh - s) / (2.0 * b.powi(3)),
        ]
    } else if z < 0.0 {
        let a = (-z / 4.0).powf(0.25);
        let u = a * x;
        let (ch, sh, (s, c)) = (u.cosh(), u.sinh(), u.sin_cos());
        [
            ch * c,
            (ch * s + sh * c) / (2.0 * a),
            sh * s / (2.0 * a * a),
            (ch * s - sh * c) / (4.0 * a.powi(3)),
        ]
    } else {
        [1.0, x, x * x / 2.0, x.powi(3) / 6.0]
    }
}

/// The power series of [`krylov`], term by term (accurate where it does not cancel: small
/// `|z| x⁴`).
fn krylov_series(z: f64, x: f64) -> [f64; 4] {
    let mut k = [0.0; 4];
    for (i, ki) in k.iter_mut().enumerate() {
        // Term n: zⁿ x^{4n+i} / (4n+i)!.
        let mut term = x.powi(i as i32) / (1..=i).product::<usize>() as f64;
        for n in 0..80usize {
            *ki += term;
            let p = 4 * n + i;
            term *= z * x.powi(4) / ((p + 1) * (p + 2) * (p + 3) * (p + 4)) as f64;
        }
    }
    k
}

#[test]
fn krylov_closed_forms_sum_the_series() {
    for z in [-50.0, -3.0, 0.0, 3.0, 50.0] {
        for x in [0.3, 1.0] {
            let (c, s) = (krylov(z, x), krylov_series(z, x));
            for i in 0..4 {
                assert!(
                    (c[i] - s[i]).abs() <= 1e-12 * s[i].abs(),
                    "z = {z}, x = {x}, K{}: {} vs {}",
                    i + 1,
                    c[i],
                    s[i]
                );
            }
        }
    }
}

/// Which determinant: the hub row as written, replaced by `w'(0) = 0`, or by `w(L) = 0`.
#[derive(Clone, Copy)]
enum Hub {
    Free,
    Locked,
    TipZero,
}

fn det4(m: &[[f64; 4]; 4]) -> f64 {
    nalgebra::Matrix4::from_fn(|i, j| m[i][j]).determinant()
}

/// The boundary-value determinant at `λ`.
fn determinant(b: &Beam, hub: Hub, lambda: f64) -> f64 {
    let z = b.mu * lambda / b.ei;
    let [k1, k2, k3, k4] = krylov(z, b.l);
    let w = [k1, k2, k3, k4];
    let w1 = [z * k4, k1, k2, k3];
    let w2 = [z * k3, z * k4, k1, k2];
    let w3 = [z * k2, z * k3, z * k4, k1];
    let hub_row = match hub {
        Hub::Free => [0.0, -lambda * b.hub, -b.ei, 0.0],
        Hub::Locked => [0.0, 1.0, 0.0, 0.0],
        Hub::TipZero => w,
    };
    let moment: [f64; 4] = std::array::from_fn(|i| b.ei * w2[i] - lambda * b.tip_inertia * w1[i]);
    let force: [f64; 4] = std::array::from_fn(|i| -lambda * b.tip_mass * w[i] - b.ei * w3[i]);
    det4(&[[1.0, 0.0, 0.0, 0.0], hub_row, moment, force])
}

/// The first `k` roots of the determinant (by modulus, rad/s), found by a sign scan in `ν`
/// (`λ = ±ν²`) from `ν₀` with relative step `1e-3`, refined by bisection; each tagged real or
/// imaginary.
fn reference_roots(b: &Beam, hub: Hub, k: usize) -> Vec<Quoted> {
    let scale = (b.ei / (b.mu * b.l.powi(4))).sqrt();
    let mut out = Vec::new();
    for sign in [1.0, -1.0] {
        let f = |nu: f64| determinant(b, hub, sign * nu * nu);
        let mut nu = 1e-3 * scale;
        let mut prev = f(nu);
        while nu < 400.0 * scale {
            let next = nu * 1.001;
            let fn_ = f(next);
            if fn_.signum() != prev.signum() {
                let r = bisect(f, nu, next);
                out.push(if sign > 0.0 {
                    Quoted::Imaginary(r)
                } else {
                    Quoted::Real(r)
                });
            }
            nu = next;
            prev = fn_;
        }
    }
    out.sort_by(|a, c| a.modulus().total_cmp(&c.modulus()));
    out.truncate(k);
    out
}

fn exact_sets(
    arm: &modelgen::Arm,
    p: &ParamValues,
    sets: &[RootSet],
    k: usize,
) -> Vec<Vec<Quoted>> {
    let m = ExactModel::new(arm, p).unwrap();
    m.root_sets(sets, k, &Search::default(), &Tolerances::default())
        .unwrap()
        .into_iter()
        .map(|r| r.quoted)
        .collect()
}

fn same(exact: &[Quoted], reference: &[Quoted], rel: f64, what: &str) {
    assert_eq!(
        exact.len(),
        reference.len(),
        "{what}: {exact:?} vs {reference:?}"
    );
    for (e, r) in exact.iter().zip(reference) {
        eprintln!("{what}: exact {e:?}, determinant {r:?}");
        assert_eq!(e.kind(), r.kind(), "{what}: {e:?} vs {r:?}");
        let (x, y) = (e.modulus(), r.modulus());
        assert!(
            (x - y).abs() <= rel * y,
            "{what}: {x} vs {y} ({:.2e})",
            (x - y) / y
        );
    }
}

const FREE: RootSet = RootSet {
    locked: Vec::new(),
    transfer: None,
};

#[test]
fn one_link_free_modes_and_zeros_match_the_boundary_value_determinant() {
    let (arm, p, b) = arm_and_params(&[]);
    let hub_angle = arm
        .sensors
        .iter()
        .position(|s| s.name == "hub_angle")
        .unwrap();
    let tip = arm.sensors.iter().position(|s| s.name == "tip").unwrap();
    let sets = [
        FREE,
        RootSet {
            locked: vec![],
            transfer: Some((0, hub_angle)),
        },
        RootSet {
            locked: vec![],
            transfer: Some((0, tip)),
        },
    ];
    let k = 4;
    let exact = exact_sets(&arm, &p, &sets, k);
    same(
        &exact[0],
        &reference_roots(&b, Hub::Free, k),
        1e-9,
        "free modes",
    );
    same(
        &exact[1],
        &reference_roots(&b, Hub::Locked, k),
        1e-9,
        "hub → hub_angle",
    );
    let tip_zeros = reference_roots(&b, Hub::TipZero, k);
    // The f64 determinant cancels at high frequency (entries ~ e^{βL}, the determinant
    // ~ e^{βL} times less): measured 8.7e-8 on the 4th real root (1025.55 rad/s), 4.4e-10 on
    // the 3rd; the exact model is checked to round-off against 60 digits below.
    same(&exact[2], &tip_zeros, 2e-7, "hub → tip");
    // The same determinant at 60 significant digits (mpmath 1.3: Krylov series of 200 terms,
    // bisection to 1e-33; spec values L = 1 m, EI = 2.73 N m², 0.2 kg, tip mass 0.1 kg): the
    // exact model agrees to round-off. The 17 digits quoted round to the nearest f64.
    #[allow(clippy::excessive_precision)]
    let digits60 = [
        41.330_065_505_503_693,
        223.344_269_732_749_12,
        551.520_243_173_473_96,
        1_025.554_163_762_874_2,
    ];
    assert_eq!(
        (b.l, b.ei, b.mu, b.tip_mass, b.tip_inertia),
        (1.0, 2.73, 0.2, 0.1, 0.0)
    );
    for (e, r) in exact[2].iter().zip(digits60) {
        assert!(matches!(e, Quoted::Real(_)), "{e:?}");
        assert!(
            (e.modulus() - r).abs() <= 1e-12 * r,
            "{e:?} vs {r} (60 digits)"
        );
    }
    // The tip position is non-colocated: its zeros include real, non-minimum-phase pairs.
    assert!(tip_zeros.iter().any(|z| matches!(z, Quoted::Real(_))));
}

#[test]
fn one_link_with_a_tip_inertia_and_another_hub() {
    // Off the spec's values, so that every term of the determinant counts.
    let set = [
        ("hub.motor_inertia", 0.013),
        ("tip_mass.inertia", 2e-3),
        ("tip_mass.mass", 0.35),
    ];
    let (arm, p, b) = arm_and_params(&set);
    let tip = arm.sensors.iter().position(|s| s.name == "tip").unwrap();
    let sets = [
        FREE,
        RootSet {
            locked: vec![],
            transfer: Some((0, tip)),
        },
    ];
    let exact = exact_sets(&arm, &p, &sets, 4);
    same(
        &exact[0],
        &reference_roots(&b, Hub::Free, 4),
        1e-9,
        "free modes",
    );
    same(
        &exact[1],
        &reference_roots(&b, Hub::TipZero, 4),
        2e-7, // the f64 determinant's cancellation, see above (measured 5.3e-9)
        "hub → tip",
    );
}

/// `βL = (ω² μ L⁴ / EI)^{1/4}` of imaginary roots.
fn beta_l(b: &Beam, roots: &[Quoted]) -> Vec<f64> {
    roots
        .iter()
        .map(|r| match r {
            Quoted::Imaginary(w) => (w * w * b.mu * b.l.powi(4) / b.ei).powf(0.25),
            other => panic!("not a mode: {other:?}"),
        })
        .collect()
}

#[test]
fn one_link_textbook_limits() {
    // Textbook βL (e.g. Blevins, Formulas for natural frequency and mode shape, table 8-1).
    let cases: [(&str, f64, &[f64]); 2] = [
        (
            "clamped-free (hub inertia → ∞)",
            1e9,
            &[1.875_104_07, 4.694_091_13, 7.854_757_44],
        ),
        (
            "pinned-free (no hub inertia)",
            0.0,
            &[3.926_602_31, 7.068_582_75],
        ),
    ];
    for (what, hub, book) in cases {
        let (arm, p, b) = arm_and_params(&[("hub.motor_inertia", hub), ("tip_mass.mass", 0.0)]);
        let exact = exact_sets(&arm, &p, &[FREE], book.len());
        let reference = reference_roots(&b, Hub::Free, book.len());
        for (name, roots) in [("exact", &exact[0]), ("determinant", &reference)] {
            let x = beta_l(&b, roots);
            for (i, (x, y)) in x.iter().zip(book).enumerate() {
                eprintln!("{what} βL{} {name}: {x:.9} vs {y:.9}", i + 1);
                // 1e9 kg m² against a 0.2 kg beam: clamped to ~1e-9 relative.
                assert!(
                    (x - y).abs() < 5e-8,
                    "{what} {name} βL{}: {x} vs {y}",
                    i + 1
                );
            }
        }
    }
}

/// The assumed modes with the tip-position sensor (free and loaded shapes): the tip row of C
/// is the linear combination `y = L θ + Σ φ_j(L) q_j` (closed form for the free shapes:
/// `φ_j(L) = 2 (−1)^{j+1}` in their normalisation, the tip mass at the beam's end), and the
/// hub → tip zeros converge to the roots of the hand-written determinant (`w(L) = 0` row) as
/// modes are added. Reference: the determinant above, independent of the technique.
#[test]
fn assumed_modes_tip_position_converges_to_the_boundary_value_determinant() {
    let (arm, p, b) = arm_and_params(&[]);
    let reference = reference_roots(&b, Hub::TipZero, 2);
    let tol = Tolerances::default();
    // Measured, free shapes (2, 4, 8 modes): 0.46, 0.12, 4.5e-3 (a poor basis for a tip mass:
    // the free shapes have no shear at the tip, docs/techniques.md).
    for (shapes, limit) in [(Shapes::Free, 1e-2), (Shapes::Loaded, 1e-2)] {
        let mut errors = Vec::new();
        for modes in [2, 4, 8] {
            let technique = Technique::AssumedModes {
                modes,
                skeleton: Skeleton::Yokes,
                shapes,
            };
            let chain = DynamicModel::new(&arm, technique).unwrap().chain_with(&p);
            let tip = chain.output("tip").unwrap();
            let row = &chain.outputs[tip].row;
            assert_eq!(row.len(), modes + 1);
            assert!(
                (row[0] - b.l).abs() < 1e-12,
                "{shapes:?}: ∂y/∂θ = {}",
                row[0]
            );
            if shapes == Shapes::Free {
                for j in 1..=modes {
                    let phi_l = if j % 2 == 1 { 2.0 } else { -2.0 };
                    assert!((row[j] - phi_l).abs() < 1e-9, "φ{j}(L) = {}", row[j]);
                }
            }
            let zeros = chain.transfer_zeros(0, tip, &tol).unwrap().quoted;
            let mut worst = 0.0f64;
            for (z, r) in zeros.iter().zip(&reference) {
                assert_eq!(z.kind(), r.kind(), "{shapes:?} {modes}: {z:?} vs {r:?}");
                worst = worst.max((z.modulus() - r.modulus()).abs() / r.modulus());
            }
            eprintln!("{shapes:?} {modes} modes: hub → tip zeros {zeros:?}, error {worst:.2e}");
            errors.push(worst);
        }
        assert!(
            errors.windows(2).all(|w| w[1] < w[0]) && errors[2] < limit,
            "{shapes:?}: errors {errors:?} (limit {limit:e})"
        );
    }
}
