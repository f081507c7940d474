//! The SECAFLEX models against the paper: the default (generated) model is calibrated to the
//! 28 reference values of §3.4 (`specs/secaflex.toml`, fitted from
//! `specs/secaflex-physical.toml` by `secaflex calibrate`), so it must reproduce them; the
//! facts the calibration did not use (rigid totals of §3.5.4, the 1-spring dipole, the 90°
//! configuration, the rotor-free modes) are checked as predictions.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use modelgen::Technique;
use secaflex_model::analysis::datasheet::Report;
use secaflex_model::analysis::roots::Quoted;
use secaflex_model::generated::{self, Params};
use secaflex_model::model::dynamic::DynamicModel;
use secaflex_model::paper;
use secaflex_model::Tolerances;

const PHYSICAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../specs/secaflex-physical.toml"
);

fn generated_report(model: &str, p: &Params) -> Report {
    generated::datasheet(model, p, &Tolerances::default())
        .unwrap()
        .unwrap()
}

fn default_report() -> Report {
    generated_report("fictitious2", &Params::default())
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b) / b
}

#[test]
fn the_default_model_reproduces_the_28_reference_values_within_half_a_percent() {
    let r = default_report();
    assert_eq!(r.theta2_deg, 0.0);
    let sets: [(&str, &[Quoted], &[Quoted]); 7] = [
        ("free modes", &r.free_modes.quoted, &paper::FREE_MODES),
        ("nj11", &r.zeros[0].quoted, &paper::NJ11),
        ("nj22", &r.zeros[2].quoted, &paper::NJ22),
        ("ne1", &r.zeros[3].quoted, &paper::NE1),
        ("ne2", &r.zeros[4].quoted, &paper::NE2),
        (
            "joint 2 locked: nj^l",
            &r.locked2[1].quoted,
            &paper::NJ_LOCKED,
        ),
        (
            "joint 2 locked: ne^l",
            &r.locked2[2].quoted,
            &paper::NE_LOCKED,
        ),
    ];
    let mut n = 0;
    for (name, computed, reference) in sets {
        assert_eq!(computed.len(), reference.len(), "{name}: {computed:?}");
        for (c, p) in computed.iter().zip(reference) {
            assert_eq!(c.kind(), p.kind(), "{name}: {c} vs paper {p}");
            let e = rel(c.modulus(), p.modulus());
            assert!(
                e.abs() < 0.005,
                "{name}: {c} vs paper {p}: {:+.3} %",
                100.0 * e
            );
            n += 1;
        }
    }
    assert_eq!(n, 28);
    // The paper's identities hold in the model: joint 2 locked free modes = nj22, joint 1
    // locked free modes = nj11, nj^l the same with either joint locked.
    for (a, b) in [
        (&r.locked2[0], &r.zeros[2]),
        (&r.locked1[0], &r.zeros[0]),
        (&r.locked1[1], &r.locked2[1]),
    ] {
        for (x, y) in a.roots.iter().zip(&b.roots) {
            assert!((x - y).norm() <= 1e-8 * x.norm());
        }
    }
}

#[test]
fn rigid_totals_match_the_paper() {
    // §3.5.4: "15 m² kg over 132 in joint 1, 0.6 m² kg over 17.5 in joint 2" (extended arm).
    // The physical spec's elbow and payload masses were set to meet them (within 1 %).
    let arm = modelgen::parse_file(PHYSICAL).unwrap();
    let physical = DynamicModel::new(&arm, Technique::Fictitious { springs: 2 })
        .unwrap()
        .report(&Tolerances::default())
        .unwrap();
    assert!(
        rel(physical.rigid_inertia[0], paper::M11).abs() < 0.01,
        "{}",
        physical.rigid_inertia[0]
    );
    assert!(
        rel(physical.rigid_inertia[1], paper::M22).abs() < 0.01,
        "{}",
        physical.rigid_inertia[1]
    );
    // The calibrated model was fitted to frequencies only: the totals are a prediction, and
    // come out within 2 % (measured: 132.65, +0.5 %; 17.67, +1.0 %).
    let r = default_report();
    assert!(
        rel(r.rigid_inertia[0], paper::M11).abs() < 0.02,
        "{}",
        r.rigid_inertia[0]
    );
    assert!(
        rel(r.rigid_inertia[1], paper::M22).abs() < 0.02,
        "{}",
        r.rigid_inertia[1]
    );
}

#[test]
fn one_spring_per_link_turns_the_ne1_dipole_regular() {
    // §3.5.4: the "inverted" dipole ±8.57j / ±8.47j of ne1 (zero above pole) becomes a
    // "regular" one ±8.07j / ±8.90j with one fictitious joint per link. Not fitted: the
    // calibration used the 2-spring model only. Measured: 8.12j / 8.90j.
    let two = default_report();
    assert!(two.zeros[3].quoted[0].modulus() > two.free_modes.quoted[0].modulus());
    let one = generated_report("fictitious1", &Params::default());
    let (zero, pole) = (one.zeros[3].quoted[0], one.free_modes.quoted[0]);
    assert_eq!(zero.kind(), "imaginary");
    assert!(zero.modulus() < pole.modulus(), "{zero} / {pole}");
    assert!(rel(zero.modulus(), 8.07).abs() < 0.01, "{zero}");
    assert!(rel(pole.modulus(), 8.90).abs() < 0.01, "{pole}");
}

#[test]
fn at_90_degrees_the_lowest_ne1_zeros_are_real() {
    // §3.5.4, Fig. A.7: from 0 to 90° "the pair of imaginary zeros become real symmetric".
    let p = Params {
        theta2: 90f64.to_radians(),
        ..Params::default()
    };
    let r = generated_report("fictitious2", &p);
    assert_eq!(
        r.zeros[3].quoted[0].kind(),
        "real",
        "{:?}",
        r.zeros[3].quoted
    );
    assert_eq!(default_report().zeros[3].quoted[0].kind(), "imaginary");
}

#[test]
fn removing_the_rotor_inertias_multiplies_the_first_two_modes_by_about_3_and_2() {
    // §3.5.4: "multiplication by 3 for the first one, by 2 for the second one". Measured on
    // the calibrated model: ×2.78 and ×2.17.
    let base = default_report();
    let p = Params {
        joint1_motor_inertia: 0.0,
        joint2_motor_inertia: 0.0,
        ..Params::default()
    };
    let bare = generated_report("fictitious2", &p);
    let ratio =
        |i: usize| bare.free_modes.quoted[i].modulus() / base.free_modes.quoted[i].modulus();
    assert!((ratio(0) - 3.0).abs() < 0.3, "×{}", ratio(0));
    assert!((ratio(1) - 2.0).abs() < 0.25, "×{}", ratio(1));
    // "Conversely, the lowest zero of the colocated transfer functions varies very little."
    // True of nj11 (measured ×1.05, against ×2.78 for the first mode); not of nj22, whose lowest zero rises by 20 % (×1.198):
    // a disagreement with the paper's wording, reported (README, "Calibration"), not tuned.
    let z = |k: usize| bare.zeros[k].quoted[0].modulus() / base.zeros[k].quoted[0].modulus();
    assert!((z(0) - 1.0).abs() < 0.1, "nj11 ×{}", z(0));
    assert!(z(2) > 1.15 && z(2) < 1.25, "nj22 ×{}", z(2));
}

#[test]
fn datasheet_has_the_paper_structure() {
    let r = default_report();
    // 6 DOF, 2 rigid modes: 4 flexible modes, and 4 pairs of zeros per transfer function.
    assert_eq!(r.n_dof, 6);
    assert_eq!(r.free_modes.quoted.len(), 4);
    for z in &r.zeros {
        assert_eq!(
            z.roots.len()
                + 4 * z
                    .quoted
                    .iter()
                    .filter(|q| matches!(q, Quoted::Complex(..)))
                    .count()
                    / 2,
            8
        );
    }
    // The colocated sets are all imaginary, as the paper's (a property of colocation).
    for set in [&r.free_modes, &r.zeros[0], &r.zeros[2], &r.locked2[1]] {
        assert!(set.quoted.iter().all(|q| matches!(q, Quoted::Imaginary(_))));
    }
    // Joint 2 locked: ω/Γ1 has no imaginary zeros at all (paper §3.5.2).
    assert!(r.locked2[2]
        .quoted
        .iter()
        .all(|q| matches!(q, Quoted::Real(_))));
}

#[test]
fn the_physical_spec_keeps_the_paper_structure_and_low_roots() {
    // The uniform-bar skeleton, not fitted: the low roots, governed by the rigid totals and
    // the beams' EI (both from the paper), within 5 %; the types as in the paper.
    let arm = modelgen::parse_file(PHYSICAL).unwrap();
    let r = DynamicModel::new(&arm, Technique::Fictitious { springs: 2 })
        .unwrap()
        .report(&Tolerances::default())
        .unwrap();
    let close = |c: Quoted, p: Quoted| rel(c.modulus(), p.modulus()).abs();
    assert!(close(r.free_modes.quoted[0], paper::FREE_MODES[0]) < 0.05);
    assert!(close(r.zeros[0].quoted[0], paper::NJ11[0]) < 0.05);
    assert!(close(r.zeros[2].quoted[0], paper::NJ22[0]) < 0.05);
    assert_eq!(r.zeros[4].quoted[0].kind(), paper::NE2[0].kind());
    for (set, reference) in [
        (&r.free_modes, &paper::FREE_MODES),
        (&r.zeros[0], &paper::NJ11),
        (&r.zeros[2], &paper::NJ22),
        (&r.zeros[3], &paper::NE1),
        (&r.zeros[4], &paper::NE2),
        (&r.locked2[1], &paper::NJ_LOCKED),
        (&r.locked2[2], &paper::NE_LOCKED),
    ] {
        for (c, p) in set.quoted.iter().zip(reference.iter()) {
            assert_eq!(c.kind(), p.kind());
        }
    }
}
