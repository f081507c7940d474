//! The two back-ends read one derivation: the generated fixed-size code and the runtime
//! evaluator must give the same M, K, B, C to round-off, for every generated model, at several
//! configurations and with perturbed parameters.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use modelgen::Technique;
use secaflex_model::generated::{self, Params};
use secaflex_model::model::dynamic::DynamicModel;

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
    // The assumed-modes models of both skeletons are among them.
    for skeleton in [modelgen::Skeleton::Yokes, modelgen::Skeleton::Rough] {
        assert!(generated::MODELS.iter().any(|m| m.technique
            == modelgen_rt::meta::Technique::AssumedModes
            && m.skeleton == skeleton));
    }
    for entry in generated::MODELS {
        let req = arm.models.iter().find(|m| m.name == entry.name).unwrap();
        let mut dynamic = DynamicModel::new_with(&arm, req.technique, req.joints).unwrap();
        assert_eq!(dynamic.model.n_dof(), entry.n_dof);
        // Both sides list the same parameters in the same order, except the geometry that the
        // generated code folds in at build time, with the evaluator's default values.
        let names: Vec<&str> = dynamic.params.names().iter().map(|s| s.as_str()).collect();
        let runtime: Vec<&str> = names
            .iter()
            .copied()
            .filter(|n| !generated::BUILD_TIME.iter().any(|(b, _)| b == n))
            .collect();
        assert_eq!(runtime, Params::NAMES.to_vec());
        assert_eq!(names.len(), runtime.len() + generated::BUILD_TIME.len());
        assert!(!generated::BUILD_TIME.is_empty());
        for (name, v) in generated::BUILD_TIME {
            assert_eq!(dynamic.params.get(name).unwrap(), v, "{name}");
        }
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
        assert_eq!(entry.technique, req.technique.kind());
        assert_eq!(entry.per_link, req.technique.per_link());
        assert_eq!(entry.skeleton, req.technique.skeleton());
        assert_eq!(entry.shapes, req.technique.shapes());
        assert_eq!(entry.reduction, req.technique.reduction());
        assert_eq!(entry.tip_curvature, req.technique.tip_curvature());
        assert_eq!(entry.variant(), req.technique.variant());
        assert_eq!(entry.joints, req.joints);
        let motors = if req.joints == modelgen::JointModel::Flexible {
            2
        } else {
            0
        };
        match req.technique {
            // Two real joints plus `springs` springs or `modes` modes per link, plus a motor
            // per joint if flexible.
            Technique::Fictitious { springs: n } | Technique::AssumedModes { modes: n, .. } => {
                assert_eq!(entry.n_dof, 2 * (1 + n) + motors);
            }
            Technique::Polynomial {
                reduce,
                tip_curvature: false,
            } => {
                // Paper eq. 2.3: 2 joints + 4 + 3 kinematic parameters (18th order), or
                // 2 + 2 × 2 once reduced (12th order).
                let shapes = if reduce.is_some() { 4 } else { 7 };
                assert_eq!(entry.n_dof, 2 + shapes + motors);
            }
            other => panic!("unexpected technique {other:?}"),
        }
    }
}
