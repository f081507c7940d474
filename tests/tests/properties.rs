//! Property tests over random valid arms (proptest): structure of M and K, Rayleigh
//! interlacing of colocated poles and zeros, the locked-joint identity, invariance under a
//! change of units and under the order in which bodies are listed, generated == evaluated.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use modelgen::{JointModel, Technique};
use proptest::prelude::*;
use secaflex_model::analysis::datasheet::Report;
use secaflex_model::generated::{self, Params};
use secaflex_model::model::dynamic::DynamicModel;
use secaflex_model::Tolerances;

/// A random two-link arm.
#[derive(Debug, Clone)]
struct ArmCase {
    len: [f64; 2],
    ei: [f64; 2],
    mass: [f64; 2],
    yoke: [(f64, f64, f64); 4],
    gear: [f64; 2],
    rotor: [f64; 2],
    stiff: [f64; 2],
    bodies: Vec<(usize, f64, f64, f64, f64)>,
    theta2: f64,
}

fn arm_case() -> impl Strategy<Value = ArmCase> {
    let pair = |lo: f64, hi: f64| [lo..hi, lo..hi];
    (
        pair(0.3, 2.0),
        pair(10.0, 1000.0),
        pair(0.5, 10.0),
        [
            (0.0..0.2, 0.0..2.0, 0.0..0.01),
            (0.0..0.2, 0.0..2.0, 0.0..0.01),
            (0.0..0.2, 0.0..2.0, 0.0..0.01),
            (0.0..0.2, 0.0..2.0, 0.0..0.01),
        ],
        // Geared drives as on real arms: |N| in 10..100, motor inertia 1e-5..1e-3 kg m², so
        // N² J is 1e-3..10 kg m² (SECAFLEX: 15.6 and 0.58). A massless motor on a flexible
        // joint makes M singular: a documented error, tested in degenerate.rs.
        pair(-90.0, 90.0).prop_map(|g: [f64; 2]| g.map(|x| x + 10.0 * x.signum())),
        pair(1e-5, 1e-3),
        pair(1e3, 1e6),
        prop::collection::vec((0usize..2, 0.0..2.0, -0.2..0.2, 0.0..10.0, 0.0..0.2), 0..4),
        -3.1..3.1,
    )
        .prop_map(
            |(len, ei, mass, yoke, gear, rotor, stiff, bodies, theta2)| ArmCase {
                len,
                ei,
                mass,
                yoke,
                gear,
                rotor,
                stiff,
                bodies,
                theta2,
            },
        )
}

impl ArmCase {
    /// The spec text; `a` scales lengths and `b` masses (see the units property).
    fn toml(&self, a: f64, b: f64, reverse_bodies: bool) -> String {
        let mut s = String::from("name = \"random\"\n");
        for l in 0..2 {
            let (ry, ty) = (self.yoke[2 * l], self.yoke[2 * l + 1]);
            s += &format!(
                "[[link]]\nname = \"link{}\"\nlength = {:e}\nei = {:e}\nmass = {:e}\nroot_yoke = {{ length = {:e}, mass = {:e}, inertia = {:e} }}\ntip_yoke = {{ length = {:e}, mass = {:e}, inertia = {:e} }}\n",
                l + 1,
                self.len[l] * a,
                self.ei[l] * b * a.powi(3),
                self.mass[l] * b,
                ry.0 * a,
                ry.1 * b,
                ry.2 * b * a * a,
                ty.0 * a,
                ty.1 * b,
                ty.2 * b * a * a,
            );
        }
        for j in 0..2 {
            s += &format!(
                "[[joint]]\nname = \"joint{}\"\ngear_ratio = {:e}\nrotor_inertia = {:e}\ngear_stiffness = {:e}\ntorquemeter_stiffness = {:e}\n",
                j + 1,
                self.gear[j],
                self.rotor[j] * b * a * a,
                self.stiff[j] * b * a * a,
                2.0 * self.stiff[j] * b * a * a,
            );
            if j == 1 {
                s += &format!("configuration_deg = {:e}\n", self.theta2.to_degrees());
            }
        }
        let mut bodies: Vec<_> = self.bodies.iter().enumerate().collect();
        if reverse_bodies {
            bodies.reverse();
        }
        for (i, (link, frac, y, m, inertia)) in bodies {
            // `frac` is the body's abscissa as a fraction of its link's reach (root yoke, beam,
            // tip yoke): 0..2, on the link or overhanging its end by at most that reach, as
            // the checker allows.
            let reach = self.yoke[2 * link].0 + self.len[*link] + self.yoke[2 * link + 1].0;
            let x = frac * reach;
            s += &format!(
                "[[body]]\nname = \"b{i}\"\nlink = \"link{}\"\nposition = [{:e}, {:e}]\nmass = {:e}\ninertia = {:e}\n",
                link + 1,
                x * a,
                y * a,
                m * b,
                inertia * b * a * a
            );
        }
        s += "[[sensor]]\nname = \"theta1\"\nkind = \"encoder\"\njoint = \"joint1\"\n";
        s += "[[sensor]]\nname = \"theta2\"\nkind = \"encoder\"\njoint = \"joint2\"\n";
        s += "[[sensor]]\nname = \"omega\"\nkind = \"gyrometer\"\nlink = \"link2\"\n";
        s
    }

    fn model(
        &self,
        a: f64,
        b: f64,
        reverse: bool,
        springs: usize,
        joints: JointModel,
    ) -> DynamicModel {
        let arm = modelgen::parse_str("random.toml", &self.toml(a, b, reverse)).unwrap();
        DynamicModel::new_with(&arm, Technique::Fictitious { springs }, joints).unwrap()
    }
}

fn all_roots(r: &Report) -> Vec<Vec<nalgebra::Complex<f64>>> {
    let mut v = vec![r.free_modes.roots.clone()];
    v.extend(r.zeros.iter().map(|z| z.roots.clone()));
    v.extend(r.locked1.iter().chain(&r.locked2).map(|z| z.roots.clone()));
    v
}

/// Same roots to `tol` below a tenth of the arm's highest free mode. Higher zeros of the
/// non-colocated transfers (nearly at infinity: the zero pencil's reduced mass matrix is
/// nearly singular) are ill-conditioned, may even be counted as infinite in one unit system
/// and finite in another, and lie beyond anything the model represents: not compared.
fn same_roots(a: &Report, b: &Report, tol: f64) -> Result<(), TestCaseError> {
    let top = a.free_modes.roots.last().map_or(0.0, |r| r.norm()) / 10.0;
    for (set, (x, y)) in all_roots(a).into_iter().zip(all_roots(b)).enumerate() {
        let x: Vec<_> = x.into_iter().filter(|p| p.norm() <= top).collect();
        let y: Vec<_> = y
            .into_iter()
            .filter(|p| p.norm() <= top * (1.0 + 1e-6))
            .collect();
        prop_assert_eq!(x.len(), y.len(), "set {}: {:?} vs {:?}", set, x, y);
        for (p, q) in x.iter().zip(&y) {
            prop_assert!(
                (p - q).norm() <= tol * p.norm(),
                "set {}: {} vs {} in {:?}",
                set,
                p,
                q,
                x
            );
        }
    }
    Ok(())
}

proptest! {
    // A fixed seed: CI runs the same cases every time (and no regression files are written).
    #![proptest_config(ProptestConfig {
        cases: 48,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5ECAF1E),
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    #[test]
    fn mass_spd_stiffness_psd(case in arm_case(), springs in 1usize..4) {
        for joints in [JointModel::Rigid, JointModel::Flexible] {
            let mats = case.model(1.0, 1.0, false, springs, joints).matrices();
            let (m, k) = (&mats.mass, &mats.stiffness);
            prop_assert!((m - m.transpose()).amax() <= 1e-12 * m.amax());
            prop_assert!((k - k.transpose()).amax() <= 1e-12 * k.amax());
            let em = m.clone().symmetric_eigen().eigenvalues;
            prop_assert!(em.min() > 0.0, "M not positive definite: {}", em.min());
            let ek = k.clone().symmetric_eigen().eigenvalues;
            let kmax = ek.max();
            prop_assert!(ek.min() >= -1e-10 * kmax);
            // Exactly the two rigid motions (one per joint) cost no energy.
            prop_assert_eq!(ek.iter().filter(|&&x| x.abs() <= 1e-10 * kmax).count(), 2);
        }
    }

    #[test]
    fn colocated_interlacing_and_locked_identity(case in arm_case(), springs in 1usize..4) {
        let r = case.model(1.0, 1.0, false, springs, JointModel::Rigid).report(&Tolerances::default()).unwrap();
        let p: Vec<f64> = r.free_modes.quoted.iter().map(|q| q.modulus()).collect();
        for (zeros, locked) in [(&r.zeros[0], &r.locked1[0]), (&r.zeros[2], &r.locked2[0])] {
            let z: Vec<f64> = zeros.quoted.iter().map(|q| q.modulus()).collect();
            prop_assert!(zeros.quoted.iter().all(|q| q.kind() == "imaginary"));
            prop_assert_eq!(z.len(), p.len());
            for i in 0..p.len() {
                prop_assert!(z[i] <= p[i] * (1.0 + 1e-9));
                if i + 1 < z.len() {
                    prop_assert!(p[i] <= z[i + 1] * (1.0 + 1e-9));
                }
            }
            // Paper §3.4: the free modes with joint i locked are the zeros of nj_ii.
            prop_assert_eq!(locked.roots.len(), zeros.roots.len());
            for (a, b) in locked.roots.iter().zip(&zeros.roots) {
                prop_assert!((a - b).norm() <= 1e-8 * a.norm());
            }
        }
    }

    #[test]
    fn zeros_do_not_depend_on_units_or_body_order(case in arm_case(), a in 0.1f64..10.0, b in 0.1f64..10.0) {
        // Lengths × a, masses × b, inertias × b a², stiffnesses × b a² (EI × b a³): every
        // frequency is unchanged (ω² = stiffness / inertia is invariant).
        let tol = Tolerances::default();
        let base = case.model(1.0, 1.0, false, 2, JointModel::Flexible).report(&tol).unwrap();
        let scaled = case.model(a, b, false, 2, JointModel::Flexible).report(&tol).unwrap();
        // Exact in theory. In doubles, measured over 8 seeds: ≤ 3e-8 relative — on low roots of
        // arms whose modes span ~8 decades (stiff joints, light motors), where eigen-solvers
        // give the low eigenvalues an absolute error ~eps·ω_max².
        same_roots(&base, &scaled, 1e-6)?;
        let reordered = case.model(1.0, 1.0, true, 2, JointModel::Flexible).report(&tol).unwrap();
        // Only the summation order of M changes (same bound, same reason).
        same_roots(&base, &reordered, 1e-6)?;
    }

    #[test]
    fn generated_equals_evaluated_at_random_parameters(scale in prop::collection::vec(0.1f64..3.0, Params::NAMES.len()), theta2 in -3.2f64..3.2) {
        let arm = modelgen::parse_file("../specs/secaflex.toml").unwrap();
        let mut p = Params::default();
        for (name, s) in Params::NAMES.iter().zip(&scale) {
            let v = p.get(name).unwrap();
            let value = if *name == "theta2" { theta2 } else { v * s };
            prop_assert!(p.set(name, value));
        }
        for entry in generated::MODELS {
            let req = arm.models.iter().find(|m| m.name == entry.name).unwrap();
            let mut d = DynamicModel::new_with(&arm, req.technique, req.joints).unwrap();
            for (name, v) in Params::NAMES.iter().zip(p.values()) {
                d.params.set(name, v).unwrap();
            }
            let e = d.matrices();
            let g = generated::matrices_dyn(entry.name, &p).unwrap();
            for (x, y) in g.iter().zip([&e.mass, &e.stiffness, &e.input, &e.output]) {
                prop_assert!((x - y).amax() <= 1e-13 * x.amax().max(1.0));
            }
        }
    }
}
