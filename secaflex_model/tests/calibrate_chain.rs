//! Calibration on arms other than the 2-joint SECAFLEX: targets named by their transfer
//! (`input`, `output`, `locked`) and measured in their own configuration, on the one-link and
//! the three-link specs.
//!
//! Reference: the targets are the roots the evaluator gives at known parameter values (the
//! chain system's free modes and transfer zeros at those values, computed here without the
//! calibration code); the fit starts from the spec's values, away from the truth, and must
//! give the truth back. The true values have 6 significant digits, the digits the fit rounds
//! to, so a converged fit returns them to 1e-6 relative.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;
use support::{ok, secaflex, ROOT};

use std::fmt::Write as _;

use modelgen::Technique;
use secaflex_model::analysis::chain::ChainSystem;
use secaflex_model::analysis::datasheet::RootList;
use secaflex_model::analysis::roots::Quoted;
use secaflex_model::calibrate::targets::parse_str_for;
use secaflex_model::calibrate::{parse_free, round_sig, vocabulary, FreeGroup, Options, Problem};
use secaflex_model::model::dynamic::DynamicModel;
use secaflex_model::Tolerances;

/// One set of synthetic targets: `set` (`free_modes` or `input → output`), the locked joints
/// and the configuration (`thetaK`, degrees).
struct Set<'a> {
    input: Option<&'a str>,
    output: &'a str,
    locked: &'a [usize],
    pose: &'a [(&'a str, f64)],
}

const FREE: &str = "";

/// The set's roots on the chain at `params` (the chain system's own algorithms).
fn roots(chain: &ChainSystem, s: &Set) -> RootList {
    let tol = Tolerances::default();
    let sys = chain.locked(s.locked);
    match s.input {
        None => sys.free_modes(&tol).unwrap(),
        Some(i) => {
            let i = sys.joint(i).unwrap();
            let o = sys.output(s.output).unwrap();
            sys.transfer_zeros(i, o, &tol).unwrap()
        }
    }
}

/// A targets file holding every imaginary or real pair of `sets`, computed from `model` with
/// `truth` applied.
fn synthetic(model: &DynamicModel, truth: &[(&str, f64)], sets: &[Set]) -> String {
    let mut t = String::from("[model]\nsprings = 2\n");
    for s in sets {
        let mut p = model.params.clone();
        for (n, v) in truth {
            p.set(n, *v).unwrap();
        }
        for (n, deg) in s.pose {
            p.set(n, deg.to_radians()).unwrap();
        }
        let chain = model.chain_with(&p);
        let locked: Vec<String> = s
            .locked
            .iter()
            .map(|&j| format!("{:?}", chain.joint_names[j]))
            .collect();
        let list = roots(&chain, s);
        assert!(!list.quoted.is_empty(), "{}: no roots", s.output);
        for (rank, q) in list.quoted.iter().enumerate() {
            let kind = match q {
                Quoted::Imaginary(_) => "imaginary",
                Quoted::Real(_) => "real",
                Quoted::Complex(..) => continue,
            };
            t.push_str("[[target]]\n");
            match s.input {
                None => t.push_str("set = \"free_modes\"\n"),
                Some(i) => {
                    let _ = write!(
                        t,
                        "set = \"transfer\"\ninput = \"{i}\"\noutput = \"{}\"\n",
                        s.output
                    );
                }
            }
            if !locked.is_empty() {
                let _ = writeln!(t, "locked = [{}]", locked.join(", "));
            }
            for (n, deg) in s.pose {
                let _ = writeln!(t, "{n} = {deg:?}");
            }
            let _ = write!(
                t,
                "rank = {}\nvalue = {:?}\ntype = \"{kind}\"\n",
                rank + 1,
                q.modulus()
            );
        }
    }
    t
}

/// Fits `truth`'s parameters of `spec` to `targets` (starting from the spec's values) and
/// checks they come back to 1e-6 relative, every target met and of the right type.
fn recovers(spec: &str, truth: &[(&str, f64)], targets: &str) {
    let arm = modelgen::parse_file(format!("{ROOT}/{spec}")).unwrap();
    let model = DynamicModel::new(&arm, Technique::Fictitious { springs: 2 }).unwrap();
    let file = parse_str_for("synthetic.toml", targets, Some(&vocabulary(&arm, &model))).unwrap();
    let groups: Vec<FreeGroup> = truth
        .iter()
        .map(|(n, _)| parse_free(&arm, 2, n).unwrap())
        .collect();
    for (g, (n, v)) in groups.iter().zip(truth) {
        // The start is the spec's value, at least 15 % away from the truth.
        assert!((g.spec_value / v - 1.0).abs() > 0.15, "{n}");
    }
    let cal = Problem::new(&model, &file, &groups)
        .fit(&Options {
            starts: 1,
            ..Options::default()
        })
        .unwrap();
    for ((n, v), fitted) in truth.iter().zip(&cal.values) {
        assert!(
            (fitted - v).abs() <= 1e-6 * v,
            "{n}: fitted {fitted}, true {v}"
        );
    }
    assert_eq!(cal.mismatches(), 0);
    assert!(cal.rms() < 1e-6, "rms {}", cal.rms());
}

#[test]
fn one_link_hub_inertia_and_tip_mass_from_transfer_named_targets() {
    let arm = modelgen::parse_file(format!("{ROOT}/specs/one-link.toml")).unwrap();
    let model = DynamicModel::new(&arm, Technique::Fictitious { springs: 2 }).unwrap();
    // Spec: 0.05 kg m² and 0.1 kg.
    let truth = [("hub.motor_inertia", 0.0615), ("tip_mass.mass", 0.0815)];
    let at = |input, output| Set {
        input,
        output,
        locked: &[],
        pose: &[],
    };
    let targets = synthetic(
        &model,
        &truth,
        &[
            at(None, FREE),
            at(Some("hub"), "hub_angle"),
            at(Some("hub"), "tip"),
        ],
    );
    // The non-colocated tip has real (non-minimum-phase) zeros among its targets.
    assert!(targets.contains("type = \"real\""), "{targets}");
    recovers("specs/one-link.toml", &truth, &targets);
}

#[test]
fn three_link_two_parameters_from_targets_at_two_configurations() {
    let arm = modelgen::parse_file(format!("{ROOT}/specs/three-link.toml")).unwrap();
    let model = DynamicModel::new(&arm, Technique::Fictitious { springs: 2 }).unwrap();
    let spec = |n: &str| model.params.get(n).unwrap();
    // The truth: the payload 30 % heavier, the elbow drive 20 % lighter than the spec's.
    let truth = [
        ("payload.mass", round_sig(1.3 * spec("payload.mass"), 6)),
        (
            "elbow_drive.mass",
            round_sig(0.8 * spec("elbow_drive.mass"), 6),
        ),
    ];
    let stretched: &[(&str, f64)] = &[("theta2", 0.0), ("theta3", 0.0)];
    let bent: &[(&str, f64)] = &[("theta2", 90.0), ("theta3", -60.0)];
    let targets = synthetic(
        &model,
        &truth,
        &[
            Set {
                input: None,
                output: FREE,
                locked: &[],
                pose: stretched,
            },
            Set {
                input: None,
                output: FREE,
                locked: &[],
                pose: bent,
            },
            Set {
                input: Some("elbow"),
                output: "tip",
                locked: &[0],
                pose: bent,
            },
            Set {
                input: Some("shoulder"),
                output: "q1",
                locked: &[],
                pose: stretched,
            },
        ],
    );
    assert!(targets.contains("locked = [\"shoulder\"]"), "{targets}");
    recovers("specs/three-link.toml", &truth, &targets);
}

#[test]
fn the_documented_one_link_example_recovers_its_values() {
    // docs/calibration.md: specs/targets/one-link.toml holds the roots of specs/one-link.toml
    // with a 0.0615 kg m² hub and a 0.0815 kg tip mass (to 9 digits); the printed command
    // fits both from the spec's 0.05 and 0.1.
    let out = ok(&[
        "calibrate",
        "--spec",
        "specs/one-link.toml",
        "--targets",
        "specs/targets/one-link.toml",
        "--free",
        "hub.motor_inertia",
        "--free",
        "tip_mass.mass",
        "--starts",
        "2",
    ]);
    assert!(out.contains("hub → tip"), "{out}");
    assert!(out.contains("type mismatches: 0"), "{out}");
    let fitted = |name: &str| -> f64 {
        let line = out
            .lines()
            .find(|l| l.trim_start().starts_with(name))
            .unwrap_or_else(|| panic!("{name} in {out}"));
        line.split_whitespace().nth(2).unwrap().parse().unwrap()
    };
    assert!(
        (fitted("hub.motor_inertia") / 0.0615 - 1.0).abs() < 1e-4,
        "{out}"
    );
    assert!(
        (fitted("tip_mass.mass") / 0.0815 - 1.0).abs() < 1e-4,
        "{out}"
    );
}

#[test]
fn bad_names_are_one_line_errors_at_file_line_col_and_key() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("secaflex-calibrate-chain-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let head = "[[target]]\nvalue = 5.0\ntype = \"real\"\n";
    let cases = [
        (
            "set = \"transfer\"\ninput = \"elbow\"\noutput = \"tip\"\n",
            ":5:9: target[0].input: unknown joint \"elbow\" (joints: \"hub\"",
        ),
        (
            "set = \"transfer\"\ninput = \"hub\"\noutput = \"tacho\"\n",
            ":6:10: target[0].output: unknown sensor \"tacho\" (sensors: \"hub_angle\", \"tip\")",
        ),
        (
            "set = \"free_modes\"\ntheta2 = 45\n",
            ":5:10: target[0].theta2: this arm has no configuration angle theta2",
        ),
        (
            "set = \"nj11\"\n",
            ":4:7: target[0].set: set \"nj11\" is a name of the paper's 2-joint data sheet",
        ),
        (
            "set = \"transfer\"\ninput = \"hub\"\noutput = \"hub_angle\"\nlocked = [\"hub\"]\n",
            ":5:9: target[0].input: joint \"hub\" is locked in this target",
        ),
    ];
    for (i, (body, expected)) in cases.iter().enumerate() {
        let path = dir.join(format!("bad{i}.toml"));
        std::fs::write(&path, format!("{head}{body}")).unwrap();
        let out = secaflex(&[
            "calibrate",
            "--spec",
            "specs/one-link.toml",
            "--targets",
            path.to_str().unwrap(),
            "--free",
            "tip_mass.mass",
        ]);
        assert_eq!(out.status.code(), Some(1), "{body}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{body}: {err}");
        assert!(
            err.contains(&format!("{}{expected}", path.display())),
            "{body}: {err}"
        );
    }
}

#[test]
fn transfer_names_on_secaflex_are_the_paper_sets() {
    // Reference: the 2-joint data sheet (TwoJointSystem, the paper's path) gives nj11, ne1 and
    // the joint-2-locked sets; the same sets named by transfer go through the chain system.
    let arm = modelgen::parse_file(format!("{ROOT}/specs/secaflex-physical.toml")).unwrap();
    let model = DynamicModel::new(&arm, Technique::Fictitious { springs: 2 }).unwrap();
    let pairs = [
        (
            "set = \"nj11\"",
            "set = \"transfer\"\ninput = \"joint1\"\noutput = \"theta1\"",
        ),
        (
            "set = \"ne1\"",
            "set = \"transfer\"\ninput = \"joint1.torque\"\noutput = \"omega\"",
        ),
        (
            "set = \"nj22\"\ntheta2 = 60",
            "set = \"transfer\"\ninput = \"joint2\"\noutput = \"theta2\"\ntheta2 = 60",
        ),
        (
            "set = \"locked.joint2.nj11\"",
            "set = \"transfer\"\ninput = \"joint1\"\noutput = \"theta1\"\nlocked = [\"joint2\"]",
        ),
        (
            "set = \"locked.joint2.free_modes\"",
            "set = \"free_modes\"\nlocked = [\"joint2\"]",
        ),
    ];
    let mut text = String::new();
    for (paper, transfer) in pairs {
        for set in [paper, transfer] {
            let _ = write!(
                text,
                "[[target]]\n{set}\nvalue = 1.0\ntype = \"imaginary\"\n"
            );
        }
    }
    let file = parse_str_for("t.toml", &text, Some(&vocabulary(&arm, &model))).unwrap();
    let groups: Vec<FreeGroup> = Vec::new();
    let sets = Problem::new(&model, &file, &groups).sets(&[]).unwrap();
    for (k, (paper, _)) in pairs.iter().enumerate() {
        let (a, b) = (&sets[2 * k], &sets[2 * k + 1]);
        assert_eq!(a.quoted.len(), b.quoted.len(), "{paper}");
        assert!(!a.quoted.is_empty(), "{paper}");
        for (x, y) in a.roots.iter().zip(&b.roots) {
            assert!((x - y).norm() <= 1e-8 * x.norm(), "{paper}: {x} vs {y}");
        }
    }
}
