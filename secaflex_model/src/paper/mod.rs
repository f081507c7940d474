//! The reference values of the paper's §3.4 data sheet (fictitious joints, 2 springs per
//! link, θ2 = 0, no damping), in rad/s, with their type, and the rigid inertias of §3.5.4.

pub mod compare;
pub mod convergence;
pub mod study;

use crate::analysis::roots::Quoted;

use Quoted::{Imaginary as I, Real as R};

/// Free modes (non-zero roots of Δ).
pub const FREE_MODES: [Quoted; 4] = [I(8.47), I(14.76), I(42.27), I(66.74)];
/// Roots of nj11.
pub const NJ11: [Quoted; 4] = [I(4.45), I(14.57), I(41.90), I(66.19)];
/// Roots of nj22.
pub const NJ22: [Quoted; 4] = [I(3.88), I(10.01), I(38.56), I(66.70)];
/// Roots of ne1.
pub const NE1: [Quoted; 4] = [I(8.57), R(14.21), R(72.46), R(94.46)];
/// Roots of ne2.
pub const NE2: [Quoted; 4] = [R(5.50), I(8.46), I(64.68), R(75.52)];
/// Locked-joint colocated zeros nj^l (the same with either joint locked).
pub const NJ_LOCKED: [Quoted; 4] = [I(1.90), I(7.22), I(38.23), I(66.13)];
/// Locked-joint tip zeros ne^l (the same with either joint locked).
pub const NE_LOCKED: [Quoted; 4] = [R(1.84), R(11.94), R(72.95), R(94.00)];
/// Rigid inertia seen from joint 1, extended arm, kg m² (§3.5.4).
pub const M11: f64 = 132.0;
/// Rigid inertia seen from joint 2, kg m² (§3.5.4).
pub const M22: f64 = 17.5;

/// The paper's values for each set of the report, in report order: free modes, nj11, nj12
/// (not given), nj22, ne1, ne2, joint 1 locked (free = nj11, nj22 = nj^l), joint 2 locked
/// (free = nj22, nj11 = nj^l, ne1 = ne^l).
///
/// The paper also states that with joint 1 locked the joint-2-to-tip zeros equal ne^l (its
/// eq. 3.6 "by symmetry"). That holds for nj^l (both are the modes with both joints locked)
/// but not for the tip transfer: ω/Γ2 with joint 1 locked (a one-joint arm on a flexible
/// mount) and ω/Γ1 with joint 2 locked (one long arm) are different systems, and the paper's
/// own §3.5.2 describes them differently ("no imaginary zeros at all" versus "more exotic
/// sequences of imaginary and non-minimum-phase zeros"). So that set has no reference here.
pub fn reference_sets() -> [(&'static str, Option<&'static [Quoted]>); 12] {
    [
        ("free modes", Some(&FREE_MODES)),
        ("nj11", Some(&NJ11)),
        ("nj12", None),
        ("nj22", Some(&NJ22)),
        ("ne1", Some(&NE1)),
        ("ne2", Some(&NE2)),
        ("joint 1 locked: free modes", Some(&NJ11)),
        ("joint 1 locked: nj22", Some(&NJ_LOCKED)),
        ("joint 1 locked: ne2", None),
        ("joint 2 locked: free modes", Some(&NJ22)),
        ("joint 2 locked: nj11", Some(&NJ_LOCKED)),
        ("joint 2 locked: ne1", Some(&NE_LOCKED)),
    ]
}

pub use crate::render::text::rel;

/// A modelling technique the paper compares, and how to build it for a count per link.
#[derive(Debug, Clone, Copy)]
pub struct TechniqueEntry {
    /// Name, as in the CLI and the data sheets.
    pub name: &'static str,
    /// The paper's section.
    pub paper: &'static str,
    /// What the count per link counts (an axis label).
    pub count: &'static str,
    /// The technique for a count per link, when it is implemented.
    pub build: Option<fn(usize) -> modelgen::Technique>,
}

/// The fictitious joints with `springs` springs per link.
pub fn fictitious(springs: usize) -> modelgen::Technique {
    modelgen::Technique::Fictitious { springs }
}

/// The paper's reference technique, fictitious joints (§2.2.2).
pub const FICTITIOUS: TechniqueEntry = TechniqueEntry {
    name: modelgen_rt::meta::Technique::Fictitious.name(),
    paper: "§2.2.2 fictitious joints (lumped springs)",
    count: "springs per link",
    build: Some(fictitious),
};

/// The §3.4 data sheet as the reference of a text data sheet (`render::text::datasheet`),
/// for the configuration it was computed at (θ2 = 0).
pub fn datasheet() -> crate::render::text::Reference {
    crate::render::text::Reference {
        caption: "Paper: §3.4 data sheet (fictitious joints, 2 springs per link, θ2 = 0); error = (computed − paper) / paper.",
        rigid_inertia: [M11, M22],
        sets: reference_sets().map(|(_, s)| s),
    }
}
