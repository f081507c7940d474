//! The calibration fitter against itself: targets computed by the model at known parameter
//! values must give those values back (an honest self-consistency check of the matching, the
//! log-space bounded Levenberg–Marquardt and the uncertainty estimate), and the shipped
//! calibrated spec must be a stationary point of the fit its header documents.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use modelgen::Technique;
use secaflex_model::analysis::roots::Quoted;
use secaflex_model::calibrate::targets::{PairType, RootSet, Target, Targets};
use secaflex_model::calibrate::{parse_free, FreeGroup, Options, Problem};
use secaflex_model::model::dynamic::DynamicModel;
use secaflex_model::Tolerances;

const PHYSICAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../specs/secaflex-physical.toml"
);

/// Targets made of every imaginary or real pair of the given sets of `report`, scaled by
/// `noise(i)` (1 for exact targets).
fn synthetic(
    report: &secaflex_model::Report,
    sets: &[RootSet],
    noise: impl Fn(usize) -> f64,
) -> Targets {
    let mut targets = Vec::new();
    for &set in sets {
        for (rank, q) in set.of(report).quoted.iter().enumerate() {
            let kind = match q {
                Quoted::Imaginary(_) => PairType::Imaginary,
                Quoted::Real(_) => PairType::Real,
                Quoted::Complex(..) => panic!("no quadruple expected in {set:?}"),
            };
            let i = targets.len();
            targets.push(Target {
                set,
                rank,
                value: q.modulus() * noise(i),
                kind,
                line: 0,
            });
        }
    }
    Targets {
        file: "synthetic".into(),
        description: None,
        technique: Technique::Fictitious { springs: 2 },
        joints: modelgen::JointModel::Rigid,
        theta2_deg: Some(0.0),
        targets,
    }
}

fn physical() -> (modelgen::Arm, DynamicModel) {
    let arm = modelgen::parse_file(PHYSICAL).unwrap();
    let model = DynamicModel::new(&arm, Technique::Fictitious { springs: 2 }).unwrap();
    (arm, model)
}

const SETS: [RootSet; 7] = [
    RootSet::FreeModes,
    RootSet::Nj11,
    RootSet::Nj22,
    RootSet::Ne1,
    RootSet::Ne2,
    RootSet::Locked2Nj11,
    RootSet::Locked2Ne1,
];

#[test]
fn recovers_known_parameters_from_exact_synthetic_targets() {
    let (arm, model) = physical();
    // The "true" arm: three parameters moved away from the spec (a mass, an inertia-like
    // factor shared by both links, a position), the fit starts from the spec's values.
    let truth = [
        ("payload.mass", 4.2),
        ("elbow.inertia", 0.12),
        (
            "link1.rotary_inertia_factor,link2.rotary_inertia_factor",
            0.45,
        ),
    ];
    let mut p = model.params.clone();
    for (names, v) in truth {
        for n in names.split(',') {
            p.set(n, v).unwrap();
        }
    }
    let report = model.report_with(&p, &Tolerances::default()).unwrap();
    let targets = synthetic(&report, &SETS, |_| 1.0);
    assert_eq!(targets.targets.len(), 28);
    let groups: Vec<FreeGroup> = truth
        .iter()
        .map(|(n, _)| parse_free(&arm, 2, n).unwrap())
        .collect();
    let problem = Problem::new(&model, &targets, &groups);
    let cal = problem
        .fit(&Options {
            starts: 2,
            ..Options::default()
        })
        .unwrap();
    for ((names, v), fitted) in truth.iter().zip(&cal.values) {
        assert!(
            (fitted - v).abs() <= 2e-5 * v,
            "{names}: fitted {fitted}, true {v}"
        );
    }
    // Rounded to 6 digits: the table then shows the rounding only.
    assert!(cal.rms() < 1e-5, "rms {}", cal.rms());
    assert_eq!(cal.mismatches(), 0);
    assert!(cal.sigma.iter().all(|s| s.is_some()));
}

#[test]
fn uncertainty_covers_the_truth_with_noisy_targets() {
    // Targets with a deterministic ±0.3 % error (the size of the paper's rounding): the fit
    // no longer hits the truth, and the 1-σ from the Jacobian must say by how much — the truth
    // within 4 σ of every fitted value, and σ neither zero nor absurd.
    let (arm, model) = physical();
    let truth = [("elbow.mass", 13.0), ("payload.mass", 5.5)];
    let mut p = model.params.clone();
    for (n, v) in truth {
        p.set(n, v).unwrap();
    }
    let report = model.report_with(&p, &Tolerances::default()).unwrap();
    let targets = synthetic(&report, &SETS, |i| {
        1.0 + 0.003 * if (i * 7 + 3) % 5 < 2 { 1.0 } else { -1.0 }
    });
    let groups: Vec<FreeGroup> = truth
        .iter()
        .map(|(n, _)| parse_free(&arm, 2, n).unwrap())
        .collect();
    let cal = Problem::new(&model, &targets, &groups)
        .fit(&Options {
            starts: 1,
            ..Options::default()
        })
        .unwrap();
    for ((n, v), (fitted, sigma)) in truth.iter().zip(cal.values.iter().zip(&cal.sigma)) {
        let s = sigma.unwrap();
        assert!(s > 1e-4 * v && s < 0.2 * v, "{n}: σ = {s}");
        assert!(
            (fitted - v).abs() < 4.0 * s,
            "{n}: fitted {fitted} ± {s}, true {v}"
        );
    }
    // The residual of the fit is the noise: rms close to 0.3 %.
    assert!(cal.rms() > 0.001 && cal.rms() < 0.004, "rms {}", cal.rms());
}

#[test]
fn a_type_mismatch_is_shown_and_penalised() {
    // Ask for an imaginary pair where the model has a real one: the row says so and the
    // residual vector carries a type penalty of 1 (φ = π).
    let (_, model) = physical();
    let report = model.report(&Tolerances::default()).unwrap();
    let ne2_first = report.zeros[4].quoted[0];
    assert!(matches!(ne2_first, Quoted::Real(_)), "{ne2_first}");
    let t = Target {
        set: RootSet::Ne2,
        rank: 0,
        value: ne2_first.modulus(),
        kind: PairType::Imaginary,
        line: 0,
    };
    let (rows, res) = secaflex_model::calibrate::compare(&report, &[t]);
    assert!(!rows[0].type_ok);
    assert!(rows[0].rel_error.abs() < 1e-12);
    assert!((res[1] - 1.0).abs() < 1e-12, "{res:?}");
    let table = secaflex_model::calibrate::rows_table(&rows);
    assert!(table.contains("MISMATCH (want imaginary)"), "{table}");
    assert!(table.contains("type mismatches: 1"), "{table}");
}

#[test]
fn the_shipped_calibration_is_a_stationary_point_of_its_documented_fit() {
    // specs/secaflex.toml's header gives the command that produced it; re-running that fit
    // from the shipped values (one start, no multistart search) must stay there: the shipped
    // values are the optimum of the documented problem, not hand-edited.
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let text = std::fs::read_to_string(format!("{root}/specs/secaflex.toml")).unwrap();
    assert!(
        text.starts_with("# CALIBRATED by `secaflex calibrate` from specs/secaflex-physical.toml")
    );
    let free: Vec<&str> = text
        .lines()
        .take_while(|l| l.starts_with('#'))
        .filter_map(|l| l.trim_start_matches('#').trim().strip_prefix("--free "))
        .map(|f| f.trim_end_matches(" \\").trim())
        .collect();
    assert_eq!(free.len(), 11, "{free:?}");
    let arm = modelgen::parse_str("specs/secaflex.toml", &text).unwrap();
    let targets = secaflex_model::calibrate::targets::parse_file(format!(
        "{root}/specs/targets/secaflex-paper.toml"
    ))
    .unwrap();
    assert_eq!(targets.targets.len(), 28);
    let model = DynamicModel::new_with(&arm, targets.technique, targets.joints).unwrap();
    let groups: Vec<FreeGroup> = free
        .iter()
        .map(|f| parse_free(&arm, 2, f).unwrap())
        .collect();
    let shipped: Vec<f64> = groups.iter().map(|g| g.spec_value).collect();
    let cal = Problem::new(&model, &targets, &groups)
        .fit(&Options {
            starts: 1,
            ..Options::default()
        })
        .unwrap();
    for ((g, v), (fitted, sigma)) in groups
        .iter()
        .zip(&shipped)
        .zip(cal.values.iter().zip(&cal.sigma))
    {
        let s = sigma.unwrap();
        assert!(
            (fitted - v).abs() <= 0.01 * s + 2e-6 * v.abs(),
            "{}: shipped {v}, refitted {fitted} (σ {s})",
            g.label()
        );
    }
    // And the documented result: every target within 0.5 % with the right type.
    assert_eq!(cal.mismatches(), 0);
    assert!(cal.max().0 < 0.005, "{}", cal.max().0);
}
