//! The SECAFLEX skeleton against the paper's totals (§3.5.4) and its data sheet (§3.4).
//! The skeleton is physically reasoned, not fitted (fitting is the calibration issue), so
//! only the rigid totals, which the spec's two chosen masses are set to meet, and the
//! structure of the data sheet (counts and types of the low roots) are asserted here.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use secaflex_model::generated::{self, Params};
use secaflex_model::paper;
use secaflex_model::roots::Quoted;
use secaflex_model::Tolerances;

#[test]
fn rigid_totals_match_the_paper() {
    let r = generated::datasheet("fictitious2", &Params::default(), &Tolerances::default())
        .unwrap()
        .unwrap();
    // §3.5.4: "15 m² kg over 132 in joint 1, 0.6 m² kg over 17.5 in joint 2" (extended arm).
    assert!(
        (r.rigid_inertia[0] - paper::M11).abs() < 0.01 * paper::M11,
        "{}",
        r.rigid_inertia[0]
    );
    assert!(
        (r.rigid_inertia[1] - paper::M22).abs() < 0.01 * paper::M22,
        "{}",
        r.rigid_inertia[1]
    );
}

#[test]
fn datasheet_has_the_paper_structure() {
    let r = generated::datasheet("fictitious2", &Params::default(), &Tolerances::default())
        .unwrap()
        .unwrap();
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
    // Lowest free mode and lowest colocated zeros within 5 % of the paper: these are governed
    // by the rigid totals and the beams' EI, both from the paper.
    let close = |c: Quoted, p: Quoted| (c.modulus() - p.modulus()).abs() / p.modulus();
    assert!(close(r.free_modes.quoted[0], paper::FREE_MODES[0]) < 0.05);
    assert!(close(r.zeros[0].quoted[0], paper::NJ11[0]) < 0.05);
    assert!(close(r.zeros[2].quoted[0], paper::NJ22[0]) < 0.05);
    // The non-colocated ne2 starts with a real (non-minimum-phase) pair, as in the paper.
    assert_eq!(r.zeros[4].quoted[0].kind(), paper::NE2[0].kind());
    // Joint 2 locked: ω/Γ1 has no imaginary zeros at all (paper §3.5.2).
    assert!(r.locked2[2]
        .quoted
        .iter()
        .all(|q| matches!(q, Quoted::Real(_))));
}
