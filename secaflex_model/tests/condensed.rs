//! The condensed fixed-size analysis against the generic algorithm: the same data sheet to
//! 1e-10 relative, for every generated model, several configurations and perturbed
//! parameters; free-mode shapes that diagonalise the pencil; the fallback when the values
//! break the structure; the shared eigenproblems against independent computations.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::perturbed;

use nalgebra::{Complex, Const};
use secaflex_model::analysis::datasheet::{Report, RootList};
use secaflex_model::analysis::{delete, free_modes};
use secaflex_model::generated::{self, defs, Params};
use secaflex_model::model::condensed;
use secaflex_model::model::fixed::{fixed_free_modes, owned};
use secaflex_model::Tolerances;

fn lists(r: &Report) -> Vec<(&'static str, &RootList)> {
    let mut v = vec![("free_modes", &r.free_modes)];
    for (n, z) in ["nj11", "nj12", "nj22", "ne1", "ne2"]
        .into_iter()
        .zip(&r.zeros)
    {
        v.push((n, z));
    }
    for (n, z) in ["l1.free", "l1.nj22", "l1.ne2"].into_iter().zip(&r.locked1) {
        v.push((n, z));
    }
    for (n, z) in ["l2.free", "l2.nj11", "l2.ne1"].into_iter().zip(&r.locked2) {
        v.push((n, z));
    }
    v
}

/// Largest relative difference, root by root (same order), between two reports: for the free
/// modes and colocated zeros (symmetric pencils, well conditioned) and for the non-colocated
/// zeros (non-symmetric pencils), apart.
fn max_rel(a: &Report, b: &Report, what: &str) -> (f64, f64) {
    let mut worst = (0.0f64, 0.0f64);
    for ((name, x), (_, y)) in lists(a).into_iter().zip(lists(b)) {
        assert_eq!(x.roots.len(), y.roots.len(), "{what} {name}: counts");
        assert_eq!(x.at_infinity, y.at_infinity, "{what} {name}: at infinity");
        assert_eq!(x.quoted.len(), y.quoted.len(), "{what} {name}: quoted");
        for (p, q) in x.roots.iter().zip(&y.roots) {
            let d = (p - q).norm() / p.norm();
            if d > 1e-10 {
                eprintln!("{what} {name}: {p} vs {q}: {d:.2e}");
            }
            if name.contains("ne") {
                worst.1 = worst.1.max(d);
            } else {
                worst.0 = worst.0.max(d);
            }
        }
    }
    assert_eq!(a.rigid_inertia, b.rigid_inertia);
    worst
}

/// Measured worst relative differences: fictitious1 and fictitious2 below 2e-11;
/// fictitious3 1.9e-10, the low zero ±0.987j of nj12 at θ2 = 180° (perturbed parameters), where
/// the generic result is the less accurate one: the condensed problem solved for `−1/μ`
/// (small eigenvalues accurate) and for `−A⁻¹` (large ones accurate) agree to 2.2e-11 there,
/// and the generic `−(SMT)⁻¹SKT` on 8 × 8 differs from both by 2.1e-10.
#[test]
fn condensed_data_sheet_equals_the_generic_one() {
    let tol = Tolerances::default();
    for m in generated::MODELS {
        let mut worst = (0.0f64, 0.0f64);
        for (k, th) in [0.0, 30.0, 90.0, -135.0, 180.0, 7.5]
            .into_iter()
            .enumerate()
        {
            let p = perturbed(k, th);
            let a = generated::datasheet(m.name, &p, &tol).unwrap().unwrap();
            let b = generated::datasheet_generic(m.name, &p, &tol)
                .unwrap()
                .unwrap();
            let (sym, nonsym) = max_rel(&a, &b, &format!("{} θ2 = {th}", m.name));
            worst = (worst.0.max(sym), worst.1.max(nonsym));
            // Free modes and colocated zeros: 1e-10 (fictitious3's 1.9e-10 above is nj12's).
            let bound = if m.n_dof <= 6 { 1e-10 } else { 5e-10 };
            assert!(sym <= bound, "{} θ2 = {th}: symmetric sets {sym:e}", m.name);
            // Non-colocated zeros come from non-symmetric pencils whose roots are less well
            // conditioned: assumed2_rough measured 6.1e-10 on the quadruple ±91.7 ± 3.26j of
            // the joint-2-locked ne1 at θ2 = −135° (perturbed parameters), the fictitious
            // models below 2e-10; 1e-9 for all but polynomial18 (9 DOF, a full 7 × 7
            // stiffness block), whose joint-2-locked ne1 at θ2 = 180° (perturbed parameters)
            // differs by 1.46e-9 where the generic result is the less accurate one: against
            // the zeros in 40-digit arithmetic (mpmath, the zero dynamics of the exported
            // M, K, b, c), 106.196854420314 rad/s, the condensed 106.19685444040861 is off
            // by 1.9e-10 and the generic 106.19685459597432 by 1.6e-9; 2e-9 there.
            let nonsym_bound = if m.n_dof <= 8 { 1e-9 } else { 2e-9 };
            assert!(
                nonsym <= nonsym_bound,
                "{} θ2 = {th}: non-colocated sets {nonsym:e}",
                m.name
            );
        }
        eprintln!(
            "{}: condensed vs generic data sheet, worst relative difference {:.2e} (free modes, colocated), {:.2e} (non-colocated)",
            m.name, worst.0, worst.1
        );
    }
}

#[test]
fn condensed_shapes_diagonalise_the_pencil_and_match_the_generic_frequencies() {
    let tol = Tolerances::default();
    let def = defs::fictitious2;
    let s = def.structure().unwrap();
    for th in [0.0f64, 60.0, -120.0] {
        let p = perturbed(1, th);
        let (m, k) = ((def.mass)(&p), (def.stiffness)(&p));
        let c = condensed::free_modes(&m, &k, &s, &tol).unwrap();
        let g = free_modes(&owned(&m), &owned(&k), &tol).unwrap();
        assert_eq!((c.rigid, g.rigid), (2, 2));
        for i in 0..6 {
            let scale = g.omega2[5];
            assert!((c.omega2[i] - g.omega2[i]).abs() <= 1e-10 * scale.max(g.omega2[i]));
        }
        let phi = c.shapes;
        let gram = phi.transpose() * m * phi;
        let kk = phi.transpose() * k * phi;
        for i in 0..6 {
            for j in 0..6 {
                let id = if i == j { 1.0 } else { 0.0 };
                assert!((gram[(i, j)] - id).abs() < 1e-12, "ΦᵀMΦ\n{gram}");
                let w = if i == j { c.omega2[i] } else { 0.0 };
                assert!((kk[(i, j)] - w).abs() < 1e-10 * c.omega2[5], "ΦᵀKΦ\n{kk}");
            }
        }
        // Flexible shapes equal the generic ones up to sign.
        for j in 2..6 {
            let (a, b) = (phi.column(j), g.shapes.column(j));
            let sign = if a.dot(&b) < 0.0 { -1.0 } else { 1.0 };
            assert!((a - b * sign).amax() < 1e-9 * a.amax());
        }
    }
}

#[test]
fn values_that_break_the_structure_fall_back_to_the_generic_algorithm() {
    let tol = Tolerances::default();
    let def = defs::fictitious2;
    let s = def.structure().unwrap();
    // Two springs of zero stiffness: K_f not positive definite.
    let p = Params {
        link2_ei: 0.0,
        ..Params::default()
    };
    let (m, k) = ((def.mass)(&p), (def.stiffness)(&p));
    assert!(condensed::free_modes(&m, &k, &s, &tol).is_none());
    let fm = fixed_free_modes(&m, &k, Some(&s), &tol).unwrap();
    assert_eq!(fm.rigid, 4, "the generic algorithm sees four rigid modes");
    let sys = def.model(&p).system().unwrap();
    assert!(condensed::datasheet::<6, 5, 4, 4>(&sys, &s, &tol).is_none());
    // The fixed path then gives exactly what the generic algorithm gives (here, with two
    // springs of zero stiffness, whatever that is: a data sheet or its error).
    let a = generated::datasheet("fictitious2", &p, &tol).unwrap();
    let b = generated::datasheet_generic("fictitious2", &p, &tol).unwrap();
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
}

/// The data sheet computes the joint-2-locked free modes and the nj22 zeros once; here they
/// are computed independently (the locked system's own free modes, generic algorithm, and the
/// condensed free modes of the deleted system) and compared with the shared result.
#[test]
fn shared_eigenproblems_match_independent_computations() {
    let tol = Tolerances::default();
    let def = defs::fictitious2;
    let s = def.structure().unwrap();
    let p = perturbed(2, 40.0);
    let sys = def.model(&p).system().unwrap();
    let ds = condensed::datasheet::<6, 5, 4, 4>(&sys, &s, &tol).unwrap();
    let close = |a: &[Complex<f64>], b: &[Complex<f64>], what: &str| {
        assert_eq!(a.len(), b.len(), "{what}");
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).norm() <= 1e-10 * x.norm(), "{what}: {x} vs {y}");
        }
    };
    for (j, shared, zeros) in [
        (1usize, &ds.locked2.free_modes, &ds.nj22),
        (0, &ds.locked1.free_modes, &ds.nj11),
    ] {
        let ml = delete(&owned(&sys.mass), j, Const::<5>);
        let kl = delete(&owned(&sys.stiffness), j, Const::<5>);
        let independent = free_modes(&ml, &kl, &tol).unwrap().spectrum;
        close(
            &shared.roots(),
            &independent.roots(),
            "locked free modes vs generic",
        );
        close(
            &zeros.roots(),
            &independent.roots(),
            "colocated zeros vs locked free modes",
        );
    }
    // Both joints locked: the colocated zeros of either locked case.
    let ml = delete(&delete(&owned(&sys.mass), 1, Const::<5>), 0, Const::<4>);
    let kl = delete(
        &delete(&owned(&sys.stiffness), 1, Const::<5>),
        0,
        Const::<4>,
    );
    let both = free_modes(&ml, &kl, &tol).unwrap().spectrum;
    close(
        &ds.locked1.colocated.roots(),
        &both.roots(),
        "joint 1 locked, nj22",
    );
    close(
        &ds.locked2.colocated.roots(),
        &both.roots(),
        "joint 2 locked, nj11",
    );
}
