//! Degenerate cases: each gives the right answer or a clear, documented error — never a NaN
//! silently, a panic or a hang.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use modelgen::{JointModel, Technique};
use nalgebra::{Const, Matrix3, Vector3};
use secaflex_model::analysis::{free_modes, zeros, AnalysisError};
use secaflex_model::model::dynamic::DynamicModel;
use secaflex_model::{Error, Tolerances};

const SPEC: &str = "../specs/secaflex.toml";

fn secaflex(joints: JointModel) -> DynamicModel {
    let arm = modelgen::parse_file(SPEC).unwrap();
    DynamicModel::new_with(&arm, Technique::Fictitious { springs: 2 }, joints).unwrap()
}

#[test]
fn zero_rotor_inertia_with_rigid_joints_raises_the_free_modes() {
    let tol = Tolerances::default();
    let base = secaflex(JointModel::Rigid).report(&tol).unwrap();
    let mut m = secaflex(JointModel::Rigid);
    m.params.set("joint1.motor_inertia", 0.0).unwrap();
    m.params.set("joint2.motor_inertia", 0.0).unwrap();
    let r = m.report(&tol).unwrap();
    assert_eq!(r.free_modes.quoted.len(), 4);
    assert!(r
        .free_modes
        .roots
        .iter()
        .all(|z| z.re.is_finite() && z.im.is_finite()));
    // Paper §3.5.4: removing the rotors multiplies the first free mode by about 3.
    let ratio = r.free_modes.quoted[0].modulus() / base.free_modes.quoted[0].modulus();
    assert!(ratio > 2.0, "first mode ×{ratio}");
}

#[test]
fn zero_motor_inertia_with_flexible_joints_is_a_clear_error() {
    // A massless motor on a spring is a static constraint, not a degree of freedom: M is
    // singular. Documented error (README, AnalysisError::MassNotPositiveDefinite).
    let mut m = secaflex(JointModel::Flexible);
    m.params.set("joint2.motor_inertia", 0.0).unwrap();
    let e = m.report(&Tolerances::default()).unwrap_err();
    assert!(
        matches!(e, Error::Analysis(AnalysisError::MassNotPositiveDefinite)),
        "{e}"
    );
    assert!(e.to_string().contains("motor inertia"), "{e}");
}

#[test]
fn massless_payload_is_fine() {
    let mut m = secaflex(JointModel::Rigid);
    m.params.set("payload.mass", 0.0).unwrap();
    m.params.set("payload.inertia", 0.0).unwrap();
    let r = m.report(&Tolerances::default()).unwrap();
    assert_eq!(r.free_modes.quoted.len(), 4);
    for z in &r.zeros {
        assert!(z.roots.iter().all(|x| x.norm().is_finite()));
    }
}

#[test]
fn a_stiff_link_has_a_limit() {
    // `ei = inf` is refused by the checker (values must be finite); a rigid link is the limit
    // of a large EI: the low modes converge and the link's spring modes leave to infinity.
    let tol = Tolerances::default();
    let at = |ei: f64| {
        let mut m = secaflex(JointModel::Rigid);
        m.params.set("link1.ei", ei).unwrap();
        m.report(&tol).unwrap()
    };
    let (a, b) = (at(1e6), at(1e8));
    for (x, y) in a.free_modes.quoted.iter().zip(&b.free_modes.quoted).take(2) {
        assert!(
            (x.modulus() - y.modulus()).abs() < 1e-3 * y.modulus(),
            "{x} vs {y}"
        );
    }
    assert!(
        b.free_modes.quoted[3].modulus() > 1e3,
        "link-1 spring mode goes up: {}",
        b.free_modes.quoted[3]
    );
    let err = modelgen::parse_str(
        "x.toml",
        &std::fs::read_to_string(SPEC)
            .unwrap()
            .replace("ei = 371.0", "ei = inf"),
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("ei must be a finite number"),
        "{err}"
    );
}

#[test]
fn sensor_at_a_node_gives_a_pole_zero_cancellation() {
    // Three unit masses on springs 2/−1 (K tridiagonal): mode 2 = (1, 0, −1) has a node at the
    // middle coordinate, at ω² = 2. The colocated zeros there are the modes with it locked:
    // K without row/column 1 = 2 I, so both zeros are at s² = −2, and one cancels mode 2.
    let m = Matrix3::<f64>::identity();
    let k = Matrix3::new(2.0, -1.0, 0.0, -1.0, 2.0, -1.0, 0.0, -1.0, 2.0);
    let e = Vector3::new(0.0, 1.0, 0.0);
    let tol = Tolerances::default();
    let z = zeros(&m, &k, &e, &e, Const::<2>, &tol).unwrap();
    assert_eq!(z.len, 2);
    for v in z.values() {
        assert!((v.re + 2.0).abs() < 1e-12 && v.im == 0.0, "{v}");
    }
    let modes = free_modes(&m, &k, &tol).unwrap();
    assert!(
        modes.omega2.iter().any(|w| (w - 2.0).abs() < 1e-12),
        "mode 2 at ω² = 2"
    );
}

#[test]
fn folded_and_mirrored_configurations() {
    // θ2 = ±180° (folded arm) is regular; with every body on the link axes the arm at −θ2 is
    // the mirror image of the arm at θ2, so every root is the same.
    let tol = Tolerances::default();
    let at = |deg: f64| {
        let mut m = secaflex(JointModel::Rigid);
        m.params.set("theta2", deg.to_radians()).unwrap();
        m.report(&tol).unwrap()
    };
    for deg in [180.0, 90.0, 37.0] {
        let (a, b) = (at(deg), at(-deg));
        for (x, y) in a
            .zeros
            .iter()
            .zip(&b.zeros)
            .chain([(&a.free_modes, &b.free_modes)])
        {
            assert_eq!(x.roots.len(), y.roots.len());
            for (p, q) in x.roots.iter().zip(&y.roots) {
                assert!((p - q).norm() <= 1e-9 * p.norm(), "θ2 = ±{deg}: {p} vs {q}");
            }
        }
    }
}

#[test]
fn nan_parameter_is_an_error_not_a_nan() {
    // Refused where it is set, with the spec's wording, before any analysis sees it.
    let mut m = secaflex(JointModel::Rigid);
    let e = m.params.set("elbow.mass", f64::NAN).unwrap_err();
    assert!(
        e.to_string()
            .contains("parameter elbow.mass: mass must be a finite number"),
        "{e}"
    );
    assert!(m.report(&Tolerances::default()).is_ok());
}
