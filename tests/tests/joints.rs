//! Flexible joints (gear and torquemeter stiffnesses in series, a motor coordinate per joint)
//! against the rigid-joint model and against theory.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use modelgen::{JointModel, Technique};
use nalgebra::Dyn;
use secaflex_model::analysis::datasheet::{Report, RootList};
use secaflex_model::analysis::{delete, free_modes};
use secaflex_model::model::dynamic::DynamicModel;
use secaflex_model::Tolerances;

const SPEC: &str = "../specs/secaflex.toml";

fn secaflex(joints: JointModel, springs: usize) -> DynamicModel {
    let arm = modelgen::parse_file(SPEC).unwrap();
    DynamicModel::new_with(&arm, Technique::Fictitious { springs }, joints).unwrap()
}

fn sets(r: &Report) -> Vec<(&'static str, &RootList)> {
    vec![
        ("free", &r.free_modes),
        ("nj11", &r.zeros[0]),
        ("nj12", &r.zeros[1]),
        ("nj22", &r.zeros[2]),
        ("ne1", &r.zeros[3]),
        ("ne2", &r.zeros[4]),
        ("locked1 free", &r.locked1[0]),
        ("locked1 nj22", &r.locked1[1]),
        ("locked1 ne2", &r.locked1[2]),
        ("locked2 free", &r.locked2[0]),
        ("locked2 nj11", &r.locked2[1]),
        ("locked2 ne1", &r.locked2[2]),
    ]
}

/// Largest relative distance between the rigid model's roots and the flexible model's roots
/// of the same rank (the flexible model has extra roots that go to infinity).
fn distance(rigid: &Report, flex: &Report) -> f64 {
    let mut worst = 0.0f64;
    for ((name, r), (_, f)) in sets(rigid).into_iter().zip(sets(flex)) {
        assert!(
            f.roots.len() >= r.roots.len(),
            "{name}: flexible has fewer roots"
        );
        for (a, b) in r.roots.iter().zip(&f.roots) {
            worst = worst.max((a - b).norm() / a.norm());
        }
    }
    worst
}

#[test]
fn stiff_joints_converge_to_rigid_joints() {
    let tol = Tolerances::default();
    for theta2 in [0.0f64, 60.0] {
        let mut rigid = secaflex(JointModel::Rigid, 2);
        rigid.params.set("theta2", theta2.to_radians()).unwrap();
        let rigid = rigid.report(&tol).unwrap();
        let mut previous = f64::INFINITY;
        for decade in 0..4 {
            let mut flex = secaflex(JointModel::Flexible, 2);
            flex.params.set("theta2", theta2.to_radians()).unwrap();
            for name in [
                "joint1.gear_stiffness",
                "joint1.torquemeter_stiffness",
                "joint2.gear_stiffness",
                "joint2.torquemeter_stiffness",
            ] {
                let k = flex.params.get(name).unwrap();
                flex.params.set(name, k * 10f64.powi(decade)).unwrap();
            }
            let d = distance(&rigid, &flex.report(&tol).unwrap());
            // Compliance ∝ 1/k: each decade divides the distance by about 10.
            assert!(
                d < previous / 5.0,
                "θ2 = {theta2}, ×1e{decade}: {d:e} (previous {previous:e})"
            );
            previous = d;
        }
        // Measured at θ2 = 0: 2.4e-2 at nominal stiffness, then 1.2e-3, 1.2e-4, 1.25e-5 at
        // ×1e3. At ×1e4 the distance stalls near 1e-5: the joint modes (~1e6 rad/s) and the
        // lowest zeros (~2 rad/s) span 12 decades of s², the conditioning limit of doubles.
        assert!(previous < 2e-5, "{previous:e}");
    }
}

#[test]
fn releasing_the_gear_constraint_lowers_every_free_mode() {
    // Rayleigh's theorem on constraints: the rigid-joint arm is the flexible-joint arm with
    // the constraint ψk = θk, so the i-th frequency of the flexible arm is at most the i-th of
    // the rigid one (and here, at nominal stiffness, only slightly below for the low modes).
    let tol = Tolerances::default();
    for springs in [1, 2, 3] {
        let r = secaflex(JointModel::Rigid, springs).report(&tol).unwrap();
        let f = secaflex(JointModel::Flexible, springs)
            .report(&tol)
            .unwrap();
        let rq = &r.free_modes.quoted;
        let fq = &f.free_modes.quoted;
        assert_eq!(fq.len(), rq.len() + 2, "two extra joint modes");
        for (a, b) in rq.iter().zip(fq) {
            assert!(b.modulus() <= a.modulus() * (1.0 + 1e-12), "{b} above {a}");
        }
        // The first two (the modes the paper's control design relies on) move by < 2 %.
        for (a, b) in rq.iter().zip(fq).take(2) {
            assert!((a.modulus() - b.modulus()) / a.modulus() < 0.02);
        }
    }
}

#[test]
fn joint_mode_sits_at_the_two_inertia_estimate() {
    // Heavy link side: the joint mode is the motor against the hub on k_eq,
    // ω = √(k_eq (1/J_m + 1/J_hub)), J_m = N² J (independent closed form).
    let arm = modelgen::parse_file("specs/heavy_hub_joint.toml").unwrap();
    let m = DynamicModel::new_with(
        &arm,
        Technique::Fictitious { springs: 8 },
        JointModel::Flexible,
    )
    .unwrap();
    let mats = m.matrices();
    let modes = free_modes(&mats.mass, &mats.stiffness, &Tolerances::default()).unwrap();
    let k_eq: f64 = 20000.0 * 20000.0 / 40000.0;
    let (j_m, j_hub) = (100.0 * 0.01, 1000.0);
    let estimate = (k_eq * (1.0 / j_m + 1.0 / j_hub)).sqrt();
    let closest = modes
        .omega2
        .iter()
        .map(|w2| w2.max(0.0).sqrt())
        .min_by(|a, b| (a - estimate).abs().total_cmp(&(b - estimate).abs()))
        .unwrap();
    // The beam (EI = 1, 0.1 kg) couples weakly: measured within 0.1 %.
    assert!(
        (closest - estimate).abs() < 0.005 * estimate,
        "{closest} vs {estimate}"
    );
}

/// Deterministic pseudo-random numbers in [0, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn colocated_motor_side_transfers_alternate_poles_and_zeros() {
    // A colocated transfer function of a conservative system has interlaced imaginary poles
    // and zeros (the zeros are the modes with that coordinate locked, Rayleigh again):
    // z1 < p1 < z2 < p2 < … with the rigid mode of the other joint giving zero at the origin.
    let tol = Tolerances::default();
    let mut rng = Lcg(7);
    let base = secaflex(JointModel::Flexible, 2);
    let names: Vec<String> = base.params.names().to_vec();
    for case in 0..40 {
        let mut m = base.clone();
        for name in &names {
            let v = m.params.get(name).unwrap();
            let f = if name == "theta2" {
                v + rng.next() * 3.0
            } else {
                v * (0.2 + 2.0 * rng.next())
            };
            m.params.set(name, f).unwrap();
        }
        let r = m.report(&tol).unwrap();
        for (label, zeros) in [("nj11", &r.zeros[0]), ("nj22", &r.zeros[2])] {
            let p: Vec<f64> = r.free_modes.quoted.iter().map(|q| q.modulus()).collect();
            let z: Vec<f64> = zeros.quoted.iter().map(|q| q.modulus()).collect();
            assert!(
                zeros.quoted.iter().all(|q| q.kind() == "imaginary"),
                "case {case} {label}"
            );
            assert_eq!(z.len(), p.len(), "case {case} {label}");
            for i in 0..p.len() {
                assert!(
                    z[i] <= p[i] * (1.0 + 1e-9),
                    "case {case} {label}: z{i} {} > p{i} {}",
                    z[i],
                    p[i]
                );
                if i + 1 < z.len() {
                    assert!(
                        p[i] <= z[i + 1] * (1.0 + 1e-9),
                        "case {case} {label}: p{i} > z{}",
                        i + 1
                    );
                }
            }
        }
    }
}

#[test]
fn locking_a_flexible_joint_locks_its_motor() {
    // With flexible joints the drive coordinate is the motor: locking joint 2 deletes ψ2, and
    // the locked free modes are the zeros of the motor-side colocated nj22 (paper identity).
    let m = secaflex(JointModel::Flexible, 2);
    let sys = m.system().unwrap();
    assert_eq!(sys.joints, [2, 3]);
    assert_eq!(sys.angles, [0, 1]);
    let n = sys.mass.nrows();
    let ml = delete(&sys.mass, 3, Dyn(n - 1));
    let kl = delete(&sys.stiffness, 3, Dyn(n - 1));
    let locked = free_modes(&ml, &kl, &Tolerances::default())
        .unwrap()
        .spectrum
        .roots();
    let r = m.report(&Tolerances::default()).unwrap();
    assert_eq!(locked.len(), r.zeros[2].roots.len());
    for (a, b) in locked.iter().zip(&r.zeros[2].roots) {
        assert!((a - b).norm() < 1e-9 * a.norm());
    }
}

/// The data sheet `secaflex datasheet --joints flexible` gives, from the generated model and
/// from the spec at runtime, at configurations spread over the range. The generated model's
/// paper sets are computed on the fixed-size path (its own small eigensolvers), the runtime
/// ones from the evaluator's matrices on the general path (shift-and-invert zero pencils):
/// two methods on matrices equal to round-off. Every root up to 2·10⁴ rad/s (30 times the
/// highest free mode, 653 rad/s) agrees to 1e-6 relative (the largest gap seen is 1.5e-8, a
/// non-colocated zero near 10⁴ rad/s with joint 2 locked); the zeros above, near 10⁶ rad/s,
/// are those of a nearly singular reduced mass matrix, which round-off moves freely.
/// At θ2 = 30° the runtime path used to fail ("the 2 zero(s) at the origin cannot be told
/// from the finite zeros"): a double root of a shifted zero pencil came out as `NaN`
/// (see `a_double_real_root_left_in_a_2x2_block_is_real_not_nan` in `analysis/eigen.rs`).
#[test]
fn flexible_joint_data_sheets_agree_between_the_generated_and_the_runtime_path() {
    use secaflex_model::model::{select, ModelRequest, Source};
    const BAND: f64 = 2e4;
    let tol = Tolerances::default();
    let spec = Source::spec(std::path::Path::new(SPEC)).unwrap();
    for theta2 in [0.0, 15.0, 30.0, 45.0, 60.0, 90.0, 150.0] {
        let mut req = ModelRequest::fictitious(2).flexible_joints();
        req.theta2_deg = Some(theta2);
        let paper = |src: &Source| {
            let sheet = select(src, &req).unwrap().sheet(&req, &[], &tol);
            let sheet = sheet.unwrap_or_else(|e| panic!("θ2 = {theta2}°: {e}"));
            sheet.paper.expect("SECAFLEX has the paper's sets")
        };
        let (fixed, runtime) = (paper(&Source::Generated), paper(&spec));
        for ((name, a), (_, b)) in sets(&fixed).into_iter().zip(sets(&runtime)) {
            let low = |r: &RootList| -> Vec<nalgebra::Complex<f64>> {
                r.roots
                    .iter()
                    .copied()
                    .filter(|x| x.norm() <= BAND)
                    .collect()
            };
            let (a, b) = (low(a), low(b));
            assert_eq!(a.len(), b.len(), "θ2 = {theta2}°, {name}: {a:?} vs {b:?}");
            for (x, y) in a.iter().zip(&b) {
                let d = (x - y).norm() / x.norm();
                assert!(d < 1e-6, "θ2 = {theta2}°, {name}: {x} vs {y}");
            }
        }
    }
}
