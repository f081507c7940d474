#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The exact model of SECAFLEX and of a one-link arm against the fictitious-joints technique:
//! the technique converges to the exact values as its springs per link grow, the root counts
//! agree (no missed or duplicated roots), the rigid inertias are the same, and the tip transfer
//! of a one-link arm with hub and payload has real (non-minimum-phase) zeros in both.

use nalgebra::DVector;

use modelgen::{ParamValues, Technique};
use secaflex_model::analysis::zeros;
use secaflex_model::model::dynamic::DynamicModel;
use secaflex_model::model::exact::{ExactModel, ExactRoots, Search};
use secaflex_model::paper::convergence::Convergence;
use secaflex_model::{Report, Tolerances};

/// The physical spec (uniform-bar pieces): the figures quoted below were measured on it.
const SECAFLEX: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../specs/secaflex-physical.toml"
);
const HUB_PAYLOAD: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/specs/hub_payload.toml");

fn arm(spec: &str) -> modelgen::Arm {
    modelgen::parse_file(spec).unwrap()
}

fn exact(spec: &str, theta2_deg: Option<f64>) -> (modelgen::Arm, ParamValues, ExactModel) {
    let a = arm(spec);
    let mut p = ParamValues::defaults(&a.params);
    if let Some(d) = theta2_deg {
        p.set("theta2", d.to_radians()).unwrap();
    }
    let m = ExactModel::new(&a, &p).unwrap();
    (a, p, m)
}

fn fictitious(a: &modelgen::Arm, p: &ParamValues, n: usize) -> Report {
    let mut m = DynamicModel::new(a, Technique::Fictitious { springs: n }).unwrap();
    m.params = p.clone();
    m.report(&Tolerances::default()).unwrap()
}

fn moduli(r: &secaflex_model::analysis::datasheet::RootList, k: usize) -> Vec<f64> {
    r.quoted.iter().take(k).map(|q| q.modulus()).collect()
}

fn exact_moduli(m: &ExactModel, p: &secaflex_model::model::exact::Problem, k: usize) -> Vec<f64> {
    moduli(
        &m.lowest_roots(p, k, &Search::default())
            .unwrap()
            .root_list(&Tolerances::default()),
        k,
    )
}

/// Free modes and colocated zeros: the fictitious errors fall at order 2 (ratio ≈ 4 per
/// doubling of the springs) towards the exact values.
///
/// Measured at θ2 = 0 (exact, rad/s): free modes 8.2832 15.7498 44.1847 69.0540; nj11
/// 4.2460 15.5810 43.9382 68.6218; nj22 3.9140 9.6277 41.7412 68.5323. Relative errors of
/// the fictitious model with 2 springs per link: free +1.96 % +1.09 % +6.55 % +3.05 %; with
/// 4, 8, 16, 32 springs they fall by ≈ 4 per doubling (mode 4 only from 3 springs on: 3.05 %,
/// 3.48 %, 2.20 % with 2, 3, 4).
#[test]
fn fictitious_converges_to_exact_at_order_two() {
    let (a, p, m) = exact(SECAFLEX, None);
    let sets = [
        ("free", m.modes("free", &[])),
        ("nj11", m.modes("nj11", &[0])),
        ("nj22", m.modes("nj22", &[1])),
    ];
    let ex: Vec<Vec<f64>> = sets.iter().map(|(_, p)| exact_moduli(&m, p, 4)).collect();
    eprintln!("exact: {ex:?}");
    let ns = [4usize, 8, 16, 32];
    let mut errs = Vec::new();
    for &n in &ns {
        let r = fictitious(&a, &p, n);
        let got = [
            moduli(&r.free_modes, 4),
            moduli(&r.zeros[0], 4),
            moduli(&r.zeros[2], 4),
        ];
        let e: Vec<Vec<f64>> = got
            .iter()
            .zip(&ex)
            .map(|(g, x)| g.iter().zip(x).map(|(g, x)| (g - x) / x).collect())
            .collect();
        eprintln!("n = {n}: {e:.3?}");
        errs.push(e);
    }
    for s in 0..3 {
        for mode in 0..4 {
            for w in errs.windows(2) {
                let ratio = w[0][s][mode] / w[1][s][mode];
                assert!(
                    (2.5..6.0).contains(&ratio),
                    "{} mode {}: error ratio {ratio} ({:e} → {:e})",
                    sets[s].0,
                    mode + 1,
                    w[0][s][mode],
                    w[1][s][mode]
                );
            }
            let last = errs[3][s][mode].abs();
            assert!(
                last < 1e-3,
                "{} mode {} at n = 32: {last}",
                sets[s].0,
                mode + 1
            );
        }
    }
}

/// The convergence study: the count of springs the fictitious technique needs for 1 % on the
/// first four free modes, and the errors at 1 … 8 springs.
#[test]
fn convergence_study_counts_for_one_percent() {
    let (a, p, _) = exact(SECAFLEX, None);
    let c = Convergence::run(&a, &p, &[1, 2, 3, 4, 5, 6, 7, 8]).unwrap();
    eprintln!("{}", c.table());
    let run = &c.runs[0];
    assert_eq!(run.technique, "fictitious");
    // The errors of the first four free modes fall below 1 % from 7 springs per link on (the
    // fourth mode is the last: 1.03 % with 6 springs, 0.77 % with 7).
    let worst = |i: usize| {
        (0..4)
            .map(|m| c.error(0, i, 0, m).unwrap().abs())
            .fold(0.0, f64::max)
    };
    assert!(worst(5) > 0.01, "6 springs: {}", worst(5));
    assert!(worst(6) < 0.01, "7 springs: {}", worst(6));
    assert!(worst(7) < worst(6));
    assert_eq!(run.count_for_1pct, Some(7));
    // One spring per link has only two flexible modes: modes 3 and 4 are absent.
    assert!(c.error(0, 0, 0, 2).is_none());
    let svg = c.svg().unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("polyline") && svg.contains("nj22"));
}

/// Non-colocated zeros: the fictitious ones approach the exact ones (the first two of each
/// set, 8 springs per link: within 1 %; types, imaginary or real, the same).
#[test]
fn non_colocated_zeros_match_fictitious() {
    let (a, p, m) = exact(SECAFLEX, None);
    let r = m
        .report(4, &Search::default(), &Tolerances::default())
        .unwrap();
    let f = fictitious(&a, &p, 8);
    let pairs = [
        ("nj12", &r.zeros[1], &f.zeros[1]),
        ("ne1", &r.zeros[3], &f.zeros[3]),
        ("ne2", &r.zeros[4], &f.zeros[4]),
        ("joint 1 locked ne2", &r.locked1[2], &f.locked1[2]),
        ("joint 2 locked ne1", &r.locked2[2], &f.locked2[2]),
    ];
    for (name, e, fi) in pairs {
        eprintln!("{name}: exact {:?}", e.quoted);
        for k in 0..2 {
            let (x, y) = (e.quoted[k], fi.quoted[k]);
            assert_eq!(x.kind(), y.kind(), "{name} root {k}: {x} vs {y}");
            let rel = (y.modulus() - x.modulus()) / x.modulus();
            assert!(rel.abs() < 0.01, "{name} root {k}: {x} vs {y} ({rel:e})");
        }
    }
    // The paper's type sequences (§3.4) hold for the exact model too.
    let kinds = |l: &secaflex_model::analysis::datasheet::RootList| -> Vec<&str> {
        l.quoted.iter().map(|q| q.kind()).collect()
    };
    assert_eq!(kinds(&r.zeros[3]), ["imaginary", "real", "real", "real"]);
    assert_eq!(
        kinds(&r.zeros[4]),
        ["real", "imaginary", "imaginary", "real"]
    );
    assert_eq!(kinds(&r.locked2[2]), ["real", "real", "real", "real"]);
}

/// The rigid inertias of the exact model (rigid motion through the consistent mass) are the
/// fictitious model's `M[θk, θk]` (exact for rigid motion), at several configurations.
#[test]
fn rigid_inertias_agree() {
    for deg in [0.0, 45.0, 90.0, -30.0] {
        let (a, p, m) = exact(SECAFLEX, Some(deg));
        let f = fictitious(&a, &p, 3);
        for k in 0..2 {
            let (x, y) = (m.rigid_inertia(k), f.rigid_inertia[k]);
            assert!(
                (x - y).abs() < 1e-10 * y,
                "θ2 = {deg}: joint {}: {x} vs {y}",
                k + 1
            );
        }
    }
}

/// No missed or duplicated roots: the number of exact roots below a frequency equals the
/// number of the fictitious model with many springs (whose low roots are converged), for the
/// symmetric sets (Wittrick–Williams) at several configurations, and the argument principle
/// agrees with Wittrick–Williams.
#[test]
fn root_counts_agree_with_fictitious() {
    for deg in [0.0, 45.0, 90.0] {
        let (a, p, m) = exact(SECAFLEX, Some(deg));
        let f = fictitious(&a, &p, 24);
        for (name, prob, fset) in [
            ("free", m.modes("free", &[]), &f.free_modes),
            ("nj11", m.modes("nj11", &[0]), &f.zeros[0]),
            ("nj22", m.modes("nj22", &[1]), &f.zeros[2]),
            ("both locked", m.modes("both", &[0, 1]), &f.locked1[1]),
        ] {
            // Between roots: 100 and 150 rad/s lie in gaps of every set.
            for w in [100.0, 150.0] {
                let origin = 1e-6 * m.scale;
                let ww = m.count_below(&prob, w).unwrap() - m.count_below(&prob, origin).unwrap();
                let ap =
                    m.winding_count(&prob, w).unwrap() - m.winding_count(&prob, origin).unwrap();
                let fi = fset.quoted.iter().filter(|q| q.modulus() < w).count();
                eprintln!("θ2 = {deg}, {name} below {w}: WW {ww}, winding {ap}, fictitious {fi}");
                assert_eq!(ww, fi, "θ2 = {deg} {name} below {w}");
                assert_eq!(ap, ww);
            }
        }
    }
}

/// The free modes hardly depend on θ2 (paper §3.5.4), and at every angle the fictitious model
/// with 16 springs is within 0.2 % of the exact one.
#[test]
fn other_configurations() {
    for deg in [45.0, 90.0] {
        let (a, p, m) = exact(SECAFLEX, Some(deg));
        let ex = exact_moduli(&m, &m.modes("free", &[]), 4);
        let f = fictitious(&a, &p, 16);
        let fi = moduli(&f.free_modes, 4);
        eprintln!("θ2 = {deg}: exact {ex:?}, fictitious 16 {fi:?}");
        for (x, y) in ex.iter().zip(&fi) {
            assert!(((y - x) / x).abs() < 2e-3, "θ2 = {deg}: {x} vs {y}");
        }
        // The full data sheet is found (non-colocated sets included) at this angle.
        let r = m
            .report(4, &Search::default(), &Tolerances::default())
            .unwrap();
        assert_eq!(r.theta2_deg, deg);
        for z in &r.zeros {
            assert_eq!(z.quoted.len(), 4);
        }
    }
}

/// One flexible link with a geared hub and a tip payload: torque to tip angular rate has
/// real, non-minimum-phase zeros `±σ` in the exact model, matched by the fictitious technique
/// with many springs.
#[test]
fn one_link_tip_transfer_is_non_minimum_phase() {
    let (a, p, m) = exact(HUB_PAYLOAD, None);
    let prob = m.transfer("tip", &[], m.theta[0], m.tip_rotation[0]);
    let ex: ExactRoots = m.lowest_roots(&prob, 3, &Search::default()).unwrap();
    eprintln!(
        "exact tip zeros: real {:?}, imaginary {:?}",
        ex.real, ex.imaginary
    );
    assert!(ex.real.len() >= 2, "expected real zeros: {ex:?}");
    // The fictitious real zeros approach the exact ones as the springs double.
    let mut last = [f64::INFINITY; 2];
    for n in [3, 6, 12, 24] {
        let model = modelgen::derive(&a, "t", Technique::Fictitious { springs: n }).unwrap();
        let mats = model.evaluate(&p);
        let b: DVector<f64> = mats.input.column(0).into_owned();
        let c: DVector<f64> = mats.output.row(1).transpose();
        let dim = mats.mass.nrows();
        let z = zeros(
            &mats.mass,
            &mats.stiffness,
            &b,
            &c,
            nalgebra::Dyn(dim - 1),
            &Tolerances::default(),
        )
        .unwrap();
        let fq = z.quoted();
        eprintln!("fictitious {n} tip zeros: {:?}", &fq[..3]);
        for (k, &sigma) in ex.real.iter().take(2).enumerate() {
            // The low zeros of the fictitious model are real too.
            assert_eq!(fq[k].kind(), "real", "n = {n}, zero {k}: {:?}", fq[k]);
            let rel = ((fq[k].modulus() - sigma) / sigma).abs();
            assert!(
                rel < last[k],
                "n = {n}, zero {k}: {rel} not below {}",
                last[k]
            );
            last[k] = rel;
        }
    }
    assert!(last[0] < 1e-3 && last[1] < 3e-3, "24 springs: {last:?}");
}

/// Folded arm (θ2 = 120°): the joint-1-to-tip transfer has complex zeros `±a ± bj` (off both
/// axes: counted by the argument principle, located by subdivision and the secant method),
/// matched by the fictitious technique: 6.83±6.42j, 6.87±6.49j, 6.87±6.50j with 4, 8, 16
/// springs against 6.89±6.52j exact.
#[test]
fn folded_arm_has_complex_zeros() {
    let (a, p, m) = exact(SECAFLEX, Some(120.0));
    let r = m
        .report(4, &Search::default(), &Tolerances::default())
        .unwrap();
    let f = fictitious(&a, &p, 16);
    for (name, e, fi) in [
        ("ne1", &r.zeros[3], &f.zeros[3]),
        ("joint 2 locked ne1", &r.locked2[2], &f.locked2[2]),
    ] {
        eprintln!(
            "{name}: exact {:?}, fictitious 16 {:?}",
            e.quoted,
            &fi.quoted[..4]
        );
        for k in 0..2 {
            let (x, y) = (e.quoted[k], fi.quoted[k]);
            assert_eq!(x.kind(), "complex", "{name} {k}: {x}");
            assert_eq!(y.kind(), "complex", "{name} {k}: {y}");
            let (
                secaflex_model::analysis::roots::Quoted::Complex(xa, xb),
                secaflex_model::analysis::roots::Quoted::Complex(ya, yb),
            ) = (x, y)
            else {
                unreachable!()
            };
            let d = (xa - ya).hypot(xb - yb) / x.modulus();
            assert!(d < 0.01, "{name} {k}: {x} vs {y}");
        }
        // Each quadruple gives four roots in the contract's list.
        assert_eq!(e.roots.len(), 4 + 4 + 2 + 2);
    }
}

/// Non-colocated sets: the roots found on both axes below 150 rad/s are as many as the
/// argument principle counts, and as many as the fictitious model's with 8 springs.
#[test]
fn non_colocated_counts_agree() {
    let (a, p, m) = exact(SECAFLEX, None);
    let f = fictitious(&a, &p, 8);
    let (t1, t2) = (m.theta[0], m.theta[1]);
    let gyro = m.tip_rotation[1];
    for (prob, fset) in [
        (m.transfer("nj12", &[], t2, t1), &f.zeros[1]),
        (m.transfer("ne1", &[], t1, gyro), &f.zeros[3]),
        (m.transfer("ne2", &[], t2, gyro), &f.zeros[4]),
        (m.transfer("ne2 locked", &[0], t2, gyro), &f.locked1[2]),
        (m.transfer("ne1 locked", &[1], t1, gyro), &f.locked2[2]),
    ] {
        let w = 150.0;
        let found = m.roots_below(&prob, w, &Search::default()).unwrap();
        let n_found = found.imaginary.len() + found.real.len() + 2 * found.complex.len();
        let origin = 1e-6 * m.scale;
        let counted = m.winding_count(&prob, w).unwrap() - m.winding_count(&prob, origin).unwrap();
        let fi = fset.quoted.iter().filter(|q| q.modulus() < w).count();
        eprintln!(
            "{}: found {n_found}, winding {counted}, fictitious {fi}",
            prob.name
        );
        assert_eq!(n_found, counted, "{}", prob.name);
        assert_eq!(n_found, fi, "{}", prob.name);
    }
}
