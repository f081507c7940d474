//! The two back-ends read one derivation: the generated fixed-size code and the runtime
//! evaluator must give the same M, K, B, C to round-off, for every generated model, at several
//! configurations and with perturbed parameters.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use modelgen::Technique;
use secaflex_model::dynamic::DynamicModel;
use secaflex_model::generated::{self, Params};

const SPEC: &str = "../specs/secaflex.toml";

fn assert_close(a: &nalgebra::DMatrix<f64>, b: &nalgebra::DMatrix<f64>, what: &str) {
    assert_eq!(a.shape(), b.shape(), "{what}: shapes");
    let scale = a.amax().max(b.amax()).max(1e-300);
    let diff = (a - b).amax();
    assert!(
        diff <= 1e-13 * scale,
        "{what}: generated and evaluated differ by {diff:e} (scale {scale:e})"
    );
}

#[test]
fn every_generated_model_equals_the_evaluator() {
    let arm = modelgen::parse_file(SPEC).unwrap();
    assert!(!generated::MODELS.is_empty());
    assert_eq!(generated::MODELS.len(), arm.models.len());
    for entry in generated::MODELS {
        let req = arm.models.iter().find(|m| m.name == entry.name).unwrap();
        let mut dynamic = DynamicModel::new_with(&arm, req.technique, req.joints).unwrap();
        assert_eq!(dynamic.model.n_dof(), entry.n_dof);
        // Both sides list the same parameters in the same order.
        let names: Vec<&str> = dynamic.params.names().iter().map(|s| s.as_str()).collect();
        assert_eq!(names, Params::NAMES.to_vec());
        for (k, theta2_deg) in [0.0f64, 30.0, 45.0, 90.0, -135.0, 180.0]
            .into_iter()
            .enumerate()
        {
            let mut p = Params {
                theta2: theta2_deg.to_radians(),
                ..Params::default()
            };
            // Perturb every other parameter deterministically, so that each coefficient is seen.
            for (i, name) in Params::NAMES.iter().enumerate() {
                if *name != "theta2" && (i + k) % 2 == 0 {
                    let v = p.get(name).unwrap();
                    assert!(p.set(name, v * (1.0 + 0.1 * (i as f64 + 1.0))));
                }
            }
            for (name, v) in Params::NAMES.iter().zip(p.values()) {
                dynamic.params.set(name, v).unwrap();
            }
            let [m, kk, b, c] = generated::matrices_dyn(entry.name, &p).unwrap();
            let e = dynamic.matrices();
            let what = format!("{} at θ2 = {theta2_deg}°", entry.name);
            assert_close(&m, &e.mass, &format!("M of {what}"));
            assert_close(&kk, &e.stiffness, &format!("K of {what}"));
            assert_close(&b, &e.input, &format!("B of {what}"));
            assert_close(&c, &e.output, &format!("C of {what}"));
        }
    }
}

#[test]
fn generated_models_are_the_ones_the_spec_asks_for() {
    let arm = modelgen::parse_file(SPEC).unwrap();
    for req in &arm.models {
        let entry = generated::MODELS
            .iter()
            .find(|m| m.name == req.name)
            .unwrap();
        assert_eq!(entry.joints, req.joints.name());
        let motors = if req.joints == modelgen::JointModel::Flexible {
            2
        } else {
            0
        };
        match req.technique {
            Technique::Fictitious { springs } => {
                assert_eq!(entry.technique, "fictitious");
                assert_eq!(entry.per_link, springs);
                assert_eq!(entry.variant, "");
                // Two real joints plus `springs` per link, plus a motor per joint if flexible.
                assert_eq!(entry.n_dof, 2 * (1 + springs) + motors);
            }
            Technique::Polynomial {
                reduce,
                tip_curvature: false,
            } => {
                assert_eq!(entry.technique, "polynomial");
                assert_eq!(entry.variant, reduce.map_or("", |r| r.name()));
                // Paper eq. 2.3: 2 joints + 4 + 3 kinematic parameters (18th order), or
                // 2 + 2 × 2 once reduced (12th order).
                let shapes = if reduce.is_some() { 4 } else { 7 };
                assert_eq!(entry.n_dof, 2 + shapes + motors);
            }
            other => panic!("unexpected technique {other:?}"),
        }
    }
}
