//! What a generated model is, as types: its technique, joint model, skeleton, shape family and
//! reduction. The generated code describes each model by a [`ModelMeta`] constant (`META`);
//! `modelgen` derives its models from the same enums, so the generator, the generated code and
//! the programs that use it share one spelling of every name.
//!
//! Each enum's `name()` is its one canonical spelling: the one the spec files, the command line
//! and the JSON outputs use (the technique `assumed-modes` included: a hyphen, never an
//! underscore); `from_name` reads it back.

use core::fmt;

/// Declares a name ↔ variant table: `name()`, `from_name()`, `ALL` and `Display`.
macro_rules! named {
    ($ty:ident { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl $ty {
            /// Every value, in declaration order.
            pub const ALL: &'static [$ty] = &[$($ty::$variant),+];

            /// The canonical spelling (spec files, command line, JSON).
            pub const fn name(self) -> &'static str {
                match self { $($ty::$variant => $name),+ }
            }

            /// The value spelled `name` (its canonical spelling only), if any.
            pub fn from_name(name: &str) -> Option<Self> {
                match name { $($name => Some($ty::$variant),)+ _ => None }
            }
        }

        impl fmt::Display for $ty {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

/// The modelling technique of a model (its options are in [`ModelMeta`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Technique {
    /// Fictitious joints: lumped springs along each flexible link (paper §2.2.2).
    Fictitious,
    /// Assumed Euler–Bernoulli modes per link (paper §2.2.3).
    AssumedModes,
    /// One 5th-order polynomial superelement per link (paper §2.2.4).
    Polynomial,
}

named!(Technique {
    Fictitious => "fictitious",
    AssumedModes => "assumed-modes",
    Polynomial => "polynomial",
});

/// How the joints are modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum JointModel {
    /// Rigid gears: the motor turns at exactly N times the joint (paper §3.1).
    #[default]
    Rigid,
    /// Gear and torquemeter stiffnesses in series between a motor coordinate and the link
    /// (paper Table 1, §3.5.1): one extra coordinate per joint.
    Flexible,
}

named!(JointModel {
    Rigid => "rigid",
    Flexible => "flexible",
});

/// The skeleton of a shape-function technique (paper §3.5.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Skeleton {
    /// The spec's yokes are rigid offsets; the beam spans the flexible length only.
    #[default]
    Yokes,
    /// The paper's rough skeleton: yokes ignored as offsets, the beam spans joint to joint.
    Rough,
}

named!(Skeleton {
    Yokes => "yokes",
    Rough => "rough",
});

/// The shape family of the assumed-modes technique.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Shapes {
    /// The paper's cantilever-free modes (zero moment and shear at the beam tip).
    #[default]
    Free,
    /// The exact modes of the segment clamped at its root and carrying at its tip the rigid
    /// load of the spec (tip yoke, bodies beyond the beam end, the links beyond the distal
    /// joint as a point mass there).
    Loaded,
}

named!(Shapes {
    Free => "free",
    Loaded => "loaded",
});

/// How the polynomial model is reduced to 2 shape coordinates per link (paper §2.2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Reduction {
    /// Modal truncation: the first 2 × links flexible free modes of the full model at the
    /// spec's defaults (rigid joints).
    Truncate,
    /// Projection of each link's kinematic parameters on its first two cantilever-free modes.
    Project,
}

named!(Reduction {
    Truncate => "truncate",
    Project => "project",
});

/// What a generated model is: the `META` constant of each generated module.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ModelMeta {
    /// Model (module) name, as the spec's `[[model]]` names it.
    pub name: &'static str,
    /// Arm name (the spec's `name`).
    pub arm: &'static str,
    /// Technique.
    pub technique: Technique,
    /// Springs (fictitious), modes (assumed modes) or shape coordinates (polynomial: 4 in
    /// full, 2 once reduced) per link.
    pub per_link: usize,
    /// Joint model.
    pub joints: JointModel,
    /// Skeleton the beams span (always [`Skeleton::Yokes`] for the fictitious and polynomial
    /// techniques).
    pub skeleton: Skeleton,
    /// Shape family (meaningful for the assumed-modes technique; [`Shapes::Free`] otherwise).
    pub shapes: Shapes,
    /// Reduction of the polynomial model, if any (`None` for the other techniques).
    pub reduction: Option<Reduction>,
    /// Polynomial model keeping the last link's tip curvature as a coordinate.
    pub tip_curvature: bool,
    /// Degrees of freedom.
    pub n_dof: usize,
    /// Number of inputs (joint torques).
    pub n_inputs: usize,
    /// Number of outputs (sensors).
    pub n_outputs: usize,
}

impl ModelMeta {
    /// The variant beside the technique's name, as the JSON outputs spell it: `""`, `loaded`
    /// (assumed modes with loaded shapes), or the polynomial reduction (`truncate`,
    /// `project`) and/or `tip_curvature`, joined by `+`.
    pub const fn variant(&self) -> &'static str {
        variant(
            self.technique,
            self.shapes,
            self.reduction,
            self.tip_curvature,
        )
    }
}

/// The variant of a model with these options (see [`ModelMeta::variant`]): the one table
/// that the generator and the generated metadata both read.
pub const fn variant(
    technique: Technique,
    shapes: Shapes,
    reduction: Option<Reduction>,
    tip_curvature: bool,
) -> &'static str {
    match (technique, shapes, reduction, tip_curvature) {
        (Technique::AssumedModes, Shapes::Loaded, _, _) => "loaded",
        (Technique::Polynomial, _, None, true) => "tip_curvature",
        (Technique::Polynomial, _, Some(Reduction::Truncate), false) => "truncate",
        (Technique::Polynomial, _, Some(Reduction::Truncate), true) => "truncate+tip_curvature",
        (Technique::Polynomial, _, Some(Reduction::Project), false) => "project",
        (Technique::Polynomial, _, Some(Reduction::Project), true) => "project+tip_curvature",
        _ => "",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_reads_back_and_is_unique() {
        fn check<T: Copy + PartialEq + fmt::Debug>(
            all: &[T],
            name: fn(T) -> &'static str,
            from: fn(&str) -> Option<T>,
        ) {
            for (i, &v) in all.iter().enumerate() {
                assert_eq!(from(name(v)), Some(v));
                assert!(all[..i].iter().all(|&w| name(w) != name(v)));
            }
        }
        check(Technique::ALL, Technique::name, Technique::from_name);
        check(JointModel::ALL, JointModel::name, JointModel::from_name);
        check(Skeleton::ALL, Skeleton::name, Skeleton::from_name);
        check(Shapes::ALL, Shapes::name, Shapes::from_name);
        check(Reduction::ALL, Reduction::name, Reduction::from_name);
        // The JSON contract spells the technique with a hyphen; the underscore is not a name.
        assert_eq!(Technique::AssumedModes.name(), "assumed-modes");
        assert_eq!(Technique::from_name("assumed_modes"), None);
    }
}
