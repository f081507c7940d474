#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The exact model on chains other than SECAFLEX.
//!
//! - The 3-link arm `specs/three-link.toml` against the fictitious joints with many springs
//!   per link (modelgen's evaluator, an independent discretisation whose error is O(1/n²)):
//!   the first free modes, a colocated transfer (shoulder torque → shoulder encoder) and two
//!   non-colocated ones (shoulder torque → tip position, elbow torque → tip gyrometer), with
//!   n = 16, 32, 64 springs per link. Measured: the error falls by 3.99–4.00 per doubling
//!   (second order) on every root; at 64 springs it is 2.5e-6 … 1.02e-4 relative. Asserted:
//!   a ratio of 3 to 5.5 per doubling and an error below 2e-4 at 64 springs.
//! - Locking a joint equals fusing it: two links of equal section, straight (θ2 = 0), joint 2
//!   locked and its rotor without inertia, against one link of the summed length (exact model
//!   on both, 1e-9): free modes and the zeros to the encoder, the tip gyrometer and the tip
//!   position (read at the end of a tip yoke).

use modelgen::{ParamValues, Technique};
use secaflex_model::analysis::datasheet::RootList;
use secaflex_model::analysis::roots::{Quoted, Tolerances};
use secaflex_model::model::dynamic::DynamicModel;
use secaflex_model::model::exact::{ExactModel, RootSet, Search};

const THREE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/three-link.toml");

fn sensor(arm: &modelgen::Arm, name: &str) -> usize {
    arm.sensors.iter().position(|s| s.name == name).unwrap()
}

fn joint(arm: &modelgen::Arm, name: &str) -> usize {
    arm.joints.iter().position(|j| j.name == name).unwrap()
}

fn exact_sets(arm: &modelgen::Arm, sets: &[RootSet], k: usize) -> Vec<RootList> {
    let p = ParamValues::defaults(&arm.params);
    let m = ExactModel::new(arm, &p).unwrap();
    m.root_sets(sets, k, &Search::default(), &Tolerances::default())
        .unwrap()
}

/// Relative errors of the first `k` roots of `approx` against `exact`, the root types equal.
fn errors(approx: &[Quoted], exact: &[Quoted], k: usize, what: &str) -> Vec<f64> {
    assert!(
        approx.len() >= k && exact.len() >= k,
        "{what}: {approx:?} vs {exact:?}"
    );
    (0..k)
        .map(|i| {
            let (a, e) = (approx[i], exact[i]);
            assert_eq!(a.kind(), e.kind(), "{what} root {}: {a:?} vs {e:?}", i + 1);
            (a.modulus() - e.modulus()) / e.modulus()
        })
        .collect()
}

#[test]
fn three_link_exact_is_the_limit_of_the_fictitious_joints() {
    let arm = modelgen::parse_file(THREE).unwrap();
    let (shoulder, elbow) = (joint(&arm, "shoulder"), joint(&arm, "elbow"));
    let (q1, tip, rate) = (
        sensor(&arm, "q1"),
        sensor(&arm, "tip"),
        sensor(&arm, "tip_rate"),
    );
    let k = 3;
    let sets = [
        RootSet {
            locked: vec![],
            transfer: None,
        },
        RootSet {
            locked: vec![],
            transfer: Some((shoulder, q1)),
        },
        RootSet {
            locked: vec![],
            transfer: Some((shoulder, tip)),
        },
        RootSet {
            locked: vec![],
            transfer: Some((elbow, rate)),
        },
    ];
    let names = [
        "free modes",
        "shoulder → q1",
        "shoulder → tip",
        "elbow → tip_rate",
    ];
    let exact = exact_sets(&arm, &sets, k);
    for (name, e) in names.iter().zip(&exact) {
        eprintln!("exact {name}: {:?}", e.quoted);
    }
    let tol = Tolerances::default();
    let mut history: Vec<Vec<Vec<f64>>> = Vec::new();
    for n in [16, 32, 64] {
        let model = DynamicModel::new(&arm, Technique::Fictitious { springs: n }).unwrap();
        let chain = model.chain_with(&model.params);
        let approx = [
            chain.free_modes(&tol).unwrap(),
            chain.transfer_zeros(shoulder, q1, &tol).unwrap(),
            chain.transfer_zeros(shoulder, tip, &tol).unwrap(),
            chain.transfer_zeros(elbow, rate, &tol).unwrap(),
        ];
        let errs: Vec<Vec<f64>> = (0..4)
            .map(|s| errors(&approx[s].quoted, &exact[s].quoted, k, names[s]))
            .collect();
        eprintln!("n = {n}: relative errors {errs:?}");
        history.push(errs);
    }
    for (s, name) in names.iter().enumerate() {
        for i in 0..k {
            let e: Vec<f64> = history.iter().map(|h| h[s][i].abs()).collect();
            assert!(e[2] < 2e-4, "{name} root {}: {e:?} at 64 springs", i + 1);
            // Second order: ≈ 4 per doubling of the count.
            for w in e.windows(2) {
                let ratio = w[0] / w[1];
                assert!(
                    (3.0..5.5).contains(&ratio),
                    "{name} root {}: errors {e:?}",
                    i + 1
                );
            }
        }
    }
}

/// Two links of equal section (EI 3, 1.5 kg/m), straight; joint 2's rotor without inertia;
/// a payload on a tip yoke at the end.
const TWO: &str = r#"
name = "two_straight"
[[link]]
name = "a"
length = 0.7
ei = 3.0
mass = 1.05
[[link]]
name = "b"
length = 0.5
ei = 3.0
mass = 0.75
tip_yoke = { length = 0.08, mass = 0.3, inertia = 0.0004 }
[[joint]]
name = "shoulder"
gear_ratio = 20.0
rotor_inertia = 2.0e-4
[[joint]]
name = "elbow"
gear_ratio = 20.0
rotor_inertia = 0.0
[[sensor]]
name = "q1"
kind = "encoder"
joint = "shoulder"
[[sensor]]
name = "q2"
kind = "encoder"
joint = "elbow"
[[sensor]]
name = "rate"
kind = "gyrometer"
link = "b"
[[sensor]]
name = "tip"
kind = "tip_position"
link = "b"
"#;

/// The same arm with the elbow fused: one link of the summed length and mass.
const FUSED: &str = r#"
name = "one_fused"
[[link]]
name = "ab"
length = 1.2
ei = 3.0
mass = 1.8
tip_yoke = { length = 0.08, mass = 0.3, inertia = 0.0004 }
[[joint]]
name = "shoulder"
gear_ratio = 20.0
rotor_inertia = 2.0e-4
[[sensor]]
name = "q1"
kind = "encoder"
joint = "shoulder"
[[sensor]]
name = "rate"
kind = "gyrometer"
link = "ab"
[[sensor]]
name = "tip"
kind = "tip_position"
link = "ab"
"#;

#[test]
fn locking_a_joint_equals_fusing_it() {
    let two = modelgen::parse_str("two_straight.toml", TWO).unwrap();
    let one = modelgen::parse_str("one_fused.toml", FUSED).unwrap();
    let k = 4;
    let sets = |arm: &modelgen::Arm, locked: Vec<usize>| {
        let mut v = vec![RootSet {
            locked: locked.clone(),
            transfer: None,
        }];
        for s in ["q1", "rate", "tip"] {
            v.push(RootSet {
                locked: locked.clone(),
                transfer: Some((0, sensor(arm, s))),
            });
        }
        v
    };
    let locked = exact_sets(&two, &sets(&two, vec![1]), k);
    let fused = exact_sets(&one, &sets(&one, vec![]), k);
    for (name, (a, b)) in ["free modes", "q1", "rate", "tip"]
        .iter()
        .zip(locked.iter().zip(&fused))
    {
        eprintln!(
            "{name}: locked {:?}\n{name}: fused  {:?}",
            a.quoted, b.quoted
        );
        let e = errors(&a.quoted, &b.quoted, k, name);
        assert!(e.iter().all(|x| x.abs() < 1e-9), "{name}: {e:?}");
    }
    // The tip position of a non-colocated transfer has real zeros; the gyrometer too here.
    assert!(fused[3].quoted.iter().any(|z| matches!(z, Quoted::Real(_))));
}

#[test]
fn a_torquemeter_is_refused_by_name() {
    let text = format!(
        "{TWO}\n[[sensor]]\nname = \"torque2\"\nkind = \"torquemeter\"\njoint = \"elbow\"\n"
    );
    let arm = modelgen::parse_str("with_torquemeter.toml", &text).unwrap();
    let p = ParamValues::defaults(&arm.params);
    let m = ExactModel::new(&arm, &p).unwrap();
    let set = RootSet {
        locked: vec![],
        transfer: Some((1, sensor(&arm, "torque2"))),
    };
    let err = m
        .root_sets(&[set], 2, &Search::default(), &Tolerances::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("with_torquemeter.toml") && err.contains("sensor torque2"),
        "{err}"
    );
    assert!(err.contains("rigid"), "{err}");
    assert!(!err.contains('\n'), "{err}");
}

#[test]
fn a_transfer_through_a_locked_joint_is_refused() {
    let arm = modelgen::parse_str("two_straight.toml", TWO).unwrap();
    let p = ParamValues::defaults(&arm.params);
    let m = ExactModel::new(&arm, &p).unwrap();
    for transfer in [(1, sensor(&arm, "tip")), (0, sensor(&arm, "q2"))] {
        let set = RootSet {
            locked: vec![1],
            transfer: Some(transfer),
        };
        let err = m
            .root_sets(&[set], 2, &Search::default(), &Tolerances::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("elbow is locked"), "{err}");
    }
}
