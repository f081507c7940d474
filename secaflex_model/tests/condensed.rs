//! The condensed fixed-size analysis against the generic algorithm: the same data sheet to
//! 1e-10 relative, for every generated model, several configurations and perturbed
//! parameters; free-mode shapes that diagonalise the pencil; the fallback when the values
//! break the structure; the shared eigenproblems against independent computations.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::perturbed;

use std::collections::HashMap;

use nalgebra::{Complex, Const, DMatrix, DVector, Dyn};
use secaflex_model::analysis::conditioning::SPREAD;
use secaflex_model::analysis::datasheet::{Report, RootList};
use secaflex_model::analysis::{delete, free_modes, zeros};
use secaflex_model::generated::{self, defs, Params};
use secaflex_model::model::fixed::{fixed_free_modes, owned};
use secaflex_model::model::{condensed, datasheet_rows};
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

/// The generic algorithm's other solve of each non-colocated set of the generated model
/// `name` at `p`: `bᵀ (M s² + K)⁻¹ c` for `cᵀ (M s² + K)⁻¹ b`, the same zeros rounded
/// differently, whose distance to the data sheet's solve measures a zero's conditioning
/// (`secaflex_model::analysis::conditioning`).
fn transposed(name: &str, p: &Params, tol: &Tolerances) -> HashMap<&'static str, RootList> {
    let [m, k, b, c] = generated::matrices_dyn(name, p).unwrap();
    let layout = generated::layout(name).unwrap();
    let [r1, _, rw] = datasheet_rows(layout.sensors, 2).unwrap();
    let (b1, b2): (DVector<f64>, DVector<f64>) = (b.column(0).into(), b.column(1).into());
    let row = |r: usize| -> DVector<f64> { c.row(r).transpose() };
    let (c1, cw) = (row(r1), row(rw));
    let solve = |locked: Option<usize>, b: &DVector<f64>, c: &DVector<f64>| {
        let del = |x: &DMatrix<f64>| match locked {
            Some(j) => delete(x, j, Dyn(x.nrows() - 1)),
            None => x.clone(),
        };
        let dv = |v: &DVector<f64>| match locked {
            Some(j) => v.clone().remove_row(j),
            None => v.clone(),
        };
        let (m, k) = (del(&m), del(&k));
        // The other orientation: c as the input, b as the output.
        RootList::from(&zeros(&m, &k, &dv(c), &dv(b), Dyn(m.nrows() - 1), tol).unwrap())
    };
    let [j1, j2] = [layout.joints[0], layout.joints[1]];
    HashMap::from([
        ("nj12", solve(None, &b2, &c1)),
        ("ne1", solve(None, &b1, &cw)),
        ("ne2", solve(None, &b2, &cw)),
        ("l1.ne2", solve(Some(j1), &b2, &cw)),
        ("l2.ne1", solve(Some(j2), &b1, &cw)),
    ])
}

/// Above this modulus (rad/s) a non-colocated zero of a flexible-joint model is outside the
/// band the models are meant for and is compared loosely (as the generated-vs-runtime test of
/// `tests/tests/joints.rs` does).
const BAND: f64 = 2e4;

/// The condensed set `x` against the generic `y` where the generic is not the more accurate
/// (flexible joints, see [`condensed_data_sheet_equals_the_generic_one`]): each condensed root
/// within 1e-9 of its nearest generic root, or within 10 times that root's conditioning (its
/// distance to the generic's other solve `other`), or above [`BAND`] within 1e-6; a generic
/// root that no condensed root is nearest to only above [`BAND`], the condensed path counting
/// it at infinity. Returns the worst difference over the settled zeros below [`BAND`].
fn within_conditioning(x: &RootList, y: &RootList, other: &RootList, what: &str) -> f64 {
    let nearest = |z: &Complex<f64>, l: &RootList| {
        l.roots
            .iter()
            .map(|w| (z - w).norm())
            .fold(f64::INFINITY, f64::min)
    };
    let mut worst = 0.0f64;
    let mut matched = vec![false; y.roots.len()];
    for p in &x.roots {
        let (i, q) = y
            .roots
            .iter()
            .enumerate()
            .min_by(|a, b| (p - a.1).norm().total_cmp(&(p - b.1).norm()))
            .unwrap();
        matched[i] = true;
        let (d, spread) = ((p - q).norm() / p.norm(), nearest(q, other) / q.norm());
        let high: f64 = if p.norm() > BAND { 1e-6 } else { 1e-9 };
        assert!(
            d <= high.max(10.0 * spread),
            "{what}: {p} vs {q}: {d:.2e}, the generic's two solves {spread:.2e} apart"
        );
        if spread <= SPREAD && p.norm() <= BAND {
            worst = worst.max(d);
        }
    }
    let extra = y.roots.len() as isize - x.roots.len() as isize;
    assert_eq!(
        2 * (x.at_infinity as isize - y.at_infinity as isize),
        extra,
        "{what}: counts"
    );
    for (q, _) in y.roots.iter().zip(matched).filter(|(_, m)| !m) {
        assert!(
            q.norm() > BAND,
            "{what}: the generic's finite {q} is at infinity on the condensed path"
        );
    }
    worst
}

/// Largest relative difference, root by root (same order), between two reports: for the free
/// modes and colocated zeros (symmetric pencils, well conditioned) and for the non-colocated
/// zeros (non-symmetric pencils), apart. `other`: the generic's other solve of the
/// non-colocated sets where the generic is not the reference ([`within_conditioning`]).
fn max_rel(
    a: &Report,
    b: &Report,
    other: Option<&HashMap<&'static str, RootList>>,
    what: &str,
) -> (f64, f64) {
    let mut worst = (0.0f64, 0.0f64);
    for ((name, x), (_, y)) in lists(a).into_iter().zip(lists(b)) {
        if let Some(o) = other.and_then(|o| o.get(name)) {
            let d = within_conditioning(x, y, o, &format!("{what} {name}"));
            worst.1 = worst.1.max(d);
            continue;
        }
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
///
/// Flexible joints: the generic algorithm is not the reference for their non-colocated zeros
/// (compared within its own conditioning instead, [`within_conditioning`]). Against the exact
/// zeros of the exported M, K, b, c (each float taken as an exact rational, the numerator
/// `det [[M λ + K, b], [cᵀ, 0]]` interpolated exactly at integer λ, its roots Newton-refined
/// in rational arithmetic), fictitious2_flexible at θ2 = 0 (perturbed parameters, k = 0): ne1
/// has 5 finite pairs and 1 at infinity (the base motor's row of M is its diagonal and the
/// gyrometer reads no motor, so `cᵀ M⁻¹ b = 0`: the structure's pair at infinity), the highest
/// ±40566.40655j; the generic algorithm gives ±40567.00j (1.5e-5 off) and a sixth, spurious
/// pair ±7472461.92j (its two solves 1.1 apart), with joint 2 locked ±40663.61j (exact
/// ±40663.74859j) and a spurious ±15809485.45; the condensed path gives the exact counts and
/// ±40566.40647j, ±40663.74855j (2e-9). With joint 1 locked, ne2's ±121679.8537927j is
/// ±121679.8519646j on the generic path (1.5e-8 off, its two solves 1.4e-9 apart) and
/// ±121679.8537498j on the condensed one (3.5e-10). At the spec's values (θ2 = 0) ne1's
/// ±8869.834859386j: generic 8869.834903949 (5.0e-9 off), condensed 8869.834860105
/// (8.1e-11).
#[test]
fn condensed_data_sheet_equals_the_generic_one() {
    let tol = Tolerances::default();
    for m in generated::MODELS {
        let mut worst = (0.0f64, 0.0f64);
        let flexible = m.joints == modelgen::JointModel::Flexible;
        for (k, th) in [0.0, 30.0, 90.0, -135.0, 180.0, 7.5]
            .into_iter()
            .enumerate()
        {
            let p = perturbed(k, th);
            let a = generated::datasheet(m.name, &p, &tol).unwrap().unwrap();
            let b = generated::datasheet_generic(m.name, &p, &tol)
                .unwrap()
                .unwrap();
            let other = flexible.then(|| transposed(m.name, &p, &tol));
            let what = format!("{} θ2 = {th}", m.name);
            let (sym, nonsym) = max_rel(&a, &b, other.as_ref(), &what);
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
