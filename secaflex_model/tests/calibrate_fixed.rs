//! The calibration's fixed-size path (a generated model with runtime geometry) against the
//! runtime evaluator: the same residuals where the generated model serves, and the evaluator
//! kept wherever it cannot.
//!
//! Reference: the runtime path (`Problem::new`: the symbolic model evaluated into dynamic
//! matrices, analysed by the generic algorithm on `Dyn`), an independent assembly and an
//! independent eigen-solver from the fixed path's (generated code, condensation, unrolled
//! Jacobi and Hessenberg QR). A log residual `ln(|s| / value)` differs between the two by the
//! relative difference of the moduli, so 1e-9 on it is 1e-9 relative on every root.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::ROOT;

use modelgen::{JointModel, Technique};
use secaflex_model::calibrate::targets::{parse_file, parse_str};
use secaflex_model::calibrate::{parse_free, FreeGroup, Options, Problem, COMMAND_PATIENCE};
use secaflex_model::model::dynamic::DynamicModel;

/// The free groups of the README's calibration command (docs/calibration.md).
const README_FREE: [&str; 11] = [
    "elbow.mass",
    "elbow.inertia",
    "elbow.position_x=1.2:1.9",
    "elbow_output.inertia",
    "payload.mass",
    "payload.inertia",
    "payload.position_x=1.2:2.5",
    "link1.rotary_inertia_factor,link2.rotary_inertia_factor=0.01:10",
    "link1.root_yoke.length=0.005:0.4",
    "link1.tip_yoke.length=0.005:0.4",
    "link2.root_yoke.length=0.005:0.4",
];

fn arm_of(text: &str) -> modelgen::Arm {
    modelgen::parse_str("specs/secaflex-physical.toml", text).unwrap()
}

fn physical_text() -> String {
    std::fs::read_to_string(format!("{ROOT}/specs/secaflex-physical.toml")).unwrap()
}

fn groups(arm: &modelgen::Arm) -> Vec<FreeGroup> {
    README_FREE
        .iter()
        .map(|f| parse_free(arm, 2, f).unwrap())
        .collect()
}

/// Parameter sets inside the bounds: the spec's values, and fixed fractions of each range in
/// log space (a deterministic spread, every group away from the spec's value).
fn points(groups: &[FreeGroup]) -> Vec<Vec<f64>> {
    let spec: Vec<f64> = groups
        .iter()
        .map(|g| g.spec_value.clamp(g.lower, g.upper))
        .collect();
    let mut out = vec![spec];
    for k in 0..3 {
        out.push(
            groups
                .iter()
                .enumerate()
                .map(|(i, g)| {
                    let f = ((i * 7 + k * 5 + 3) % 11) as f64 / 11.0 * 0.8 + 0.1;
                    (g.lower.ln() + f * (g.upper.ln() - g.lower.ln())).exp()
                })
                .collect(),
        );
    }
    out
}

#[test]
fn the_generated_model_gives_the_evaluators_residuals() {
    let arm = arm_of(&physical_text());
    let model = DynamicModel::new(&arm, Technique::Fictitious { springs: 2 }).unwrap();
    let targets = parse_file(format!("{ROOT}/specs/targets/secaflex-paper.toml")).unwrap();
    let groups = groups(&arm);
    let fixed = Problem::generated(&model, &targets, &groups);
    let runtime = Problem::new(&model, &targets, &groups);
    assert_eq!(fixed.fixed_model(), Some("fictitious2"));
    assert_eq!(runtime.fixed_model(), None);
    for values in points(&groups) {
        let (rows_f, res_f) = fixed.evaluate(&values).unwrap();
        let (rows_r, res_r) = runtime.evaluate(&values).unwrap();
        assert_eq!(res_f.len(), res_r.len());
        for (i, (a, b)) in res_f.iter().zip(&res_r).enumerate() {
            assert!(
                (a - b).abs() <= 1e-9,
                "residual {i} at {values:?}: fixed {a}, runtime {b}"
            );
        }
        for (a, b) in rows_f.iter().zip(&rows_r) {
            assert_eq!(a.type_ok, b.type_ok, "{}", a.target.label());
        }
    }
}

#[test]
fn a_fit_writes_the_same_values_and_sigma_on_either_path() {
    // The reduced calibration of the reproduction test (3 groups, 3 starts, the command's
    // patience). The starts run on the generated model or on the evaluator, whose end points
    // differ by round-off (~1e-7 relative, enough to flip a 6th digit: this fit's
    // elbow.inertia did before the polish); the best one is polished and reported on the
    // evaluator, so the rounded values and the 1-σ must be the evaluator-only run's, bit for
    // bit. Reference: the evaluator-only fit (`Problem::new`).
    let arm = arm_of(&physical_text());
    let model = DynamicModel::new(&arm, Technique::Fictitious { springs: 2 }).unwrap();
    let targets = parse_file(format!("{ROOT}/specs/targets/secaflex-paper.toml")).unwrap();
    let groups: Vec<FreeGroup> = ["payload.mass", "payload.inertia", "elbow.inertia"]
        .iter()
        .map(|f| parse_free(&arm, 2, f).unwrap())
        .collect();
    let opts = Options {
        starts: 3,
        seed: 1,
        patience: COMMAND_PATIENCE,
    };
    let fixed = Problem::generated(&model, &targets, &groups);
    assert_eq!(fixed.fixed_model(), Some("fictitious2"));
    let a = fixed.fit(&opts).unwrap();
    let b = Problem::new(&model, &targets, &groups).fit(&opts).unwrap();
    assert_eq!(a.values, b.values);
    assert_eq!(a.sigma, b.sigma);
    assert_eq!(a.rows, b.rows);
}

#[test]
fn the_evaluator_serves_what_no_generated_model_does() {
    let text = physical_text();
    let arm = arm_of(&text);
    let targets = parse_file(format!("{ROOT}/specs/targets/secaflex-paper.toml")).unwrap();
    let groups = groups(&arm);
    // Five springs per link: no such generated model.
    let five = DynamicModel::new(&arm, Technique::Fictitious { springs: 5 }).unwrap();
    let why = Problem::new(&five, &targets, &groups)
        .fixed_path()
        .unwrap_err();
    assert!(why.contains("no generated calibration model"), "{why}");
    // Flexible joints: the calibration models have rigid ones.
    let flexible = DynamicModel::new_with(
        &arm,
        Technique::Fictitious { springs: 2 },
        JointModel::Flexible,
    )
    .unwrap();
    assert_eq!(
        Problem::generated(&flexible, &targets, &groups).fixed_model(),
        None
    );
    // A link length is folded into the generated code: another one changes the matrices.
    let longer = arm_of(&text.replacen("length = 1.390 ", "length = 1.450 ", 1));
    let model = DynamicModel::new(&longer, Technique::Fictitious { springs: 2 }).unwrap();
    let why = Problem::new(&model, &targets, &groups)
        .fixed_path()
        .unwrap_err();
    assert!(why.contains("differs from the evaluator's"), "{why}");
    // Another arm: other parameters.
    let one = modelgen::parse_file(format!("{ROOT}/specs/one-link.toml")).unwrap();
    let model = DynamicModel::new(&one, Technique::Fictitious { springs: 2 }).unwrap();
    let t = parse_str(
        "t.toml",
        "[[target]]\nset = \"free_modes\"\nvalue = 3.0\ntype = \"imaginary\"\n",
    )
    .unwrap();
    let g = [parse_free(&one, 2, "tip_mass.mass").unwrap()];
    let why = Problem::new(&model, &t, &g).fixed_path().unwrap_err();
    assert!(why.contains("runtime parameters"), "{why}");
}
