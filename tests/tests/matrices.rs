//! Structural and physical checks of the fictitious-joints matrices, with expectations from
//! theory and from hand formulas (not from the code under test).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use modelgen::{ParamValues, Technique};
use nalgebra::{DMatrix, Dyn};
use secaflex_model::analysis::free_modes;
use secaflex_model::model::dynamic::DynamicModel;
use secaflex_model::Tolerances;

const SPEC: &str = "../specs/secaflex.toml";
/// The physical spec: beam pieces as uniform bars (rotary-inertia factor 1), which the hand
/// formula below assumes for the beams.
const PHYSICAL: &str = "../specs/secaflex-physical.toml";

fn model(springs: usize, theta2_deg: f64) -> DynamicModel {
    model_of(SPEC, springs, theta2_deg)
}

fn model_of(spec: &str, springs: usize, theta2_deg: f64) -> DynamicModel {
    let arm = modelgen::parse_file(spec).unwrap();
    let mut m = DynamicModel::new(&arm, Technique::Fictitious { springs }).unwrap();
    m.params.set("theta2", theta2_deg.to_radians()).unwrap();
    m
}

fn symmetric_eigenvalues(a: &DMatrix<f64>) -> Vec<f64> {
    let mut v: Vec<f64> = a
        .clone()
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .copied()
        .collect();
    v.sort_by(f64::total_cmp);
    v
}

#[test]
fn mass_is_spd_and_stiffness_psd_with_two_rigid_modes() {
    for springs in [1, 2, 3, 8] {
        for theta2 in [0.0, 45.0, 90.0, 180.0] {
            let mats = model(springs, theta2).matrices();
            let (m, k) = (&mats.mass, &mats.stiffness);
            assert!(
                (m - m.transpose()).amax() <= 1e-14 * m.amax(),
                "M symmetric"
            );
            assert!((k - k.transpose()).amax() == 0.0, "K symmetric");
            let em = symmetric_eigenvalues(m);
            assert!(
                em[0] > 0.0,
                "M positive definite: smallest eigenvalue {}",
                em[0]
            );
            let ek = symmetric_eigenvalues(k);
            let kmax = ek[ek.len() - 1];
            let zero = ek.iter().filter(|&&x| x.abs() <= 1e-12 * kmax).count();
            assert_eq!(
                zero, 2,
                "exactly two rigid directions (the two real joints): {ek:?}"
            );
            assert!(
                ek.iter().all(|&x| x >= -1e-12 * kmax),
                "K positive semi-definite"
            );
        }
    }
}

#[test]
fn free_modes_satisfy_trace_identity_and_are_mass_normalised() {
    for springs in [1, 2, 3] {
        let mats = model(springs, 30.0).matrices();
        let (m, k) = (&mats.mass, &mats.stiffness);
        let modes = free_modes(m, k, &Tolerances::default()).unwrap();
        // Σ ω² = trace(M⁻¹ K): the eigenvalues of M⁻¹K sum to its trace (independent of the
        // symmetric reduction used by free_modes).
        let mik = m.clone().lu().solve(k).unwrap();
        let sum: f64 = modes.omega2.iter().sum();
        assert!(
            (sum - mik.trace()).abs() <= 1e-10 * mik.trace(),
            "{sum} vs {}",
            mik.trace()
        );
        assert_eq!(modes.rigid, 2);
        let phi = &modes.shapes;
        let gram = phi.transpose() * m * phi;
        assert!((gram - DMatrix::<f64>::identity(m.nrows(), m.nrows())).amax() < 1e-10);
        for (i, w2) in modes.omega2.iter().enumerate() {
            let r = k * phi.column(i) - m * phi.column(i) * *w2;
            assert!(
                r.amax() <= 1e-9 * k.amax().max(1.0),
                "residual of mode {i}: {}",
                r.amax()
            );
        }
    }
}

/// Rigid inertia about joint 1 of the whole arm (all springs and joint 2 locked), from the
/// spec's numbers with the textbook formulas: a point mass `m r²`, a body `I + m d²`
/// (parallel axes), a uniform bar of length l `m (d² + l²/12)`; the rotors: `N² J1`, and
/// rotor 2 carried by link 1 adds its own `J2`.
#[test]
fn rigid_inertia_about_joint_1_matches_hand_formula() {
    let arm = modelgen::parse_file(PHYSICAL).unwrap();
    let v = ParamValues::defaults(&arm.params);
    let g = |n: &str| v.get(n).unwrap();
    let (l1, l2) = (&arm.links[0], &arm.links[1]);
    let (a1, b1, a2, b2) = (
        l1.root_yoke.as_ref().unwrap(),
        l1.tip_yoke.as_ref().unwrap(),
        l2.root_yoke.as_ref().unwrap(),
        l2.tip_yoke.as_ref().unwrap(),
    );
    let big_l1 = l1.total_length();
    for theta2 in [0.0f64, 90.0, 45.0] {
        let (c, s) = (theta2.to_radians().cos(), theta2.to_radians().sin());
        // Squared distance from joint 1 of a point at abscissa x on link 2's axis.
        let d2 = |x: f64| (big_l1 + x * c).powi(2) + (x * s).powi(2);
        let bar = |m: f64, d: f64, l: f64| m * (d * d + l * l / 12.0);
        let mut j = 0.0;
        j += g("link1.root_yoke.mass") * a1.com.powi(2) + g("link1.root_yoke.inertia");
        j += bar(g("link1.mass"), a1.length + l1.length / 2.0, l1.length);
        j += g("link1.tip_yoke.mass") * (l1.beam_end() + b1.com).powi(2)
            + g("link1.tip_yoke.inertia");
        // Bodies on link 1 at (x, y): I + m (x² + y²).
        for b in arm.bodies.iter().filter(|b| b.link == 0) {
            let (x, y) = (b.position[0], b.position[1]);
            j += g(&format!("{}.mass", b.name)) * (x * x + y * y)
                + g(&format!("{}.inertia", b.name));
        }
        j += g("link2.root_yoke.mass") * d2(a2.com) + g("link2.root_yoke.inertia");
        j += g("link2.mass") * d2(a2.length + l2.length / 2.0)
            + g("link2.mass") * l2.length.powi(2) / 12.0;
        j += g("link2.tip_yoke.mass") * d2(l2.beam_end() + b2.com) + g("link2.tip_yoke.inertia");
        // Bodies on link 2 on its axis (the physical spec's are): I + m d²(x).
        for b in arm.bodies.iter().filter(|b| b.link == 1) {
            assert_eq!(b.position[1], 0.0, "{}", b.name);
            j += g(&format!("{}.mass", b.name)) * d2(b.position[0])
                + g(&format!("{}.inertia", b.name));
        }
        assert_eq!(arm.bodies.len(), 3, "elbow, elbow_output, payload");
        j += g("joint1.gear_ratio").powi(2) * g("joint1.motor_inertia") + g("joint2.motor_inertia");
        for springs in [1, 2, 3] {
            let m = model_of(PHYSICAL, springs, theta2).matrices().mass;
            assert!(
                (m[(0, 0)] - j).abs() <= 1e-12 * j,
                "θ2 = {theta2}: M11 = {} vs hand {j}",
                m[(0, 0)]
            );
        }
    }
}

#[test]
fn locked_joint_zeros_are_the_locked_free_modes_on_both_back_ends() {
    // Dyn and Const paths must give the same data sheet (checked in cli tests to 1e-9 through
    // JSON); here the Dyn path alone: free modes with joint 2 locked = nj22 zeros (paper §3.4
    // identity "New free modes Δ1 = nj22").
    let m = model(2, 0.0);
    let sys = m.system().unwrap();
    let n = sys.mass.nrows();
    let ds = sys
        .datasheet(Dyn(n - 1), Dyn(n - 2), &Tolerances::default())
        .unwrap();
    let a = ds.locked2.free_modes.roots();
    let b = ds.nj22.roots();
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).norm() <= 1e-9 * x.norm());
    }
}
