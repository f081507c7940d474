//! The checked model of an arm: SI units, references resolved, every value that a parametric
//! study may vary turned into a named runtime parameter with the spec's value as default.

use std::path::PathBuf;

pub use modelgen_rt::meta::{JointModel, Reduction, Shapes, Skeleton};

/// Index of a runtime parameter in [`Arm::params`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ParamId(pub usize);

/// What kind of quantity a parameter is (drives its unit and how it enters the equations).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamKind {
    /// A mass, kg.
    Mass,
    /// A rotary inertia, kg m².
    Inertia,
    /// A bending stiffness EI, N m².
    BendingStiffness,
    /// A rotational stiffness, N m/rad.
    Stiffness,
    /// A gear ratio (dimensionless).
    GearRatio,
    /// A configuration angle, rad (enters through its cosine and sine).
    Angle,
    /// A dimensionless factor.
    Factor,
    /// A length or position, m.
    Length,
}

impl ParamKind {
    /// SI unit, for docs and messages.
    pub fn unit(self) -> &'static str {
        match self {
            ParamKind::Mass => "kg",
            ParamKind::Inertia => "kg m²",
            ParamKind::BendingStiffness => "N m²",
            ParamKind::Stiffness => "N m/rad",
            ParamKind::GearRatio => "1",
            ParamKind::Angle => "rad",
            ParamKind::Factor => "1",
            ParamKind::Length => "m",
        }
    }
}

/// A runtime parameter of the generated and evaluated models.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Dotted name, as used by `--set` (`link1.ei`, `payload.mass`, `theta2`).
    pub name: String,
    /// Rust field name (`link1_ei`).
    pub ident: String,
    /// Default value from the spec, SI.
    pub default: f64,
    /// Kind and unit.
    pub kind: ParamKind,
    /// One-line description.
    pub doc: String,
    /// Byte span of the value in the spec text when a single key holds it (in degrees for
    /// angles), so that a calibration can write a new value in place; `None` when the value
    /// is derived (a sum, `mass_per_length × length`) or the key is absent.
    pub source: Option<std::ops::Range<usize>>,
}

/// A rigid yoke along a link axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Yoke {
    /// Length as given in the spec, m (it fixes which rigid piece a body rides on).
    pub length: f64,
    /// Length parameter: the value the matrices use (it moves the beam, the springs and the
    /// next joint).
    pub length_param: ParamId,
    /// Centre of mass from the yoke's inner end as given in the spec (or the middle), m.
    pub com: f64,
    /// True when the spec gives `com`; otherwise the centre of mass stays in the middle of
    /// the (runtime) length.
    pub com_given: bool,
    /// Mass parameter.
    pub mass: ParamId,
    /// Inertia parameter (about its centre of mass).
    pub inertia: ParamId,
}

/// A link: root yoke, beam, tip yoke.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Name.
    pub name: String,
    /// Flexible length, m.
    pub length: f64,
    /// Bending stiffness parameter.
    pub ei: ParamId,
    /// Mass of the flexible part (uniform along it).
    pub mass: ParamId,
    /// Root yoke, if any.
    pub root_yoke: Option<Yoke>,
    /// Tip yoke, if any.
    pub tip_yoke: Option<Yoke>,
    /// Factor on the rotary inertia of the beam's rigid pieces (fictitious joints).
    pub rotary_inertia_factor: ParamId,
}

impl Link {
    /// Abscissa of the beam root in the link frame, m.
    pub fn beam_start(&self) -> f64 {
        self.root_yoke.as_ref().map_or(0.0, |y| y.length)
    }
    /// Abscissa of the beam tip in the link frame, m.
    pub fn beam_end(&self) -> f64 {
        self.beam_start() + self.length
    }
    /// Joint-to-joint (or joint-to-end) length, m.
    pub fn total_length(&self) -> f64 {
        self.beam_end() + self.tip_yoke.as_ref().map_or(0.0, |y| y.length)
    }
}

/// An actuated joint with its geared drive.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name.
    pub name: String,
    /// Gear ratio parameter.
    pub gear_ratio: ParamId,
    /// Total motor-side inertia (rotor + tachometer + wave generator) parameter.
    pub motor_inertia: ParamId,
    /// Gear stiffness parameter, if finite.
    pub gear_stiffness: Option<ParamId>,
    /// Torquemeter stiffness parameter, if finite.
    pub torquemeter_stiffness: Option<ParamId>,
    /// +1 or -1.
    pub rotor_direction: f64,
    /// Configuration-angle parameter (joints 2 and beyond).
    pub angle: Option<ParamId>,
}

/// A local rigid body.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name.
    pub name: String,
    /// Index of the link it is fixed to.
    pub link: usize,
    /// Centre of mass in the link frame as given in the spec, m: it fixes the rigid piece the
    /// body rides on.
    pub position: [f64; 2],
    /// Position parameters (x, y in the link frame): the values the matrices use.
    pub position_params: [ParamId; 2],
    /// Mass parameter.
    pub mass: ParamId,
    /// Inertia parameter (about its centre of mass).
    pub inertia: ParamId,
}

/// What a sensor measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorKind {
    /// Joint angle θk (link side when the joint is rigid).
    Encoder {
        /// Joint index.
        joint: usize,
    },
    /// Joint rate θ̇k.
    Tachometer {
        /// Joint index.
        joint: usize,
    },
    /// Absolute angular rate of the distal end of a link.
    Gyrometer {
        /// Link index.
        link: usize,
    },
    /// Torque in the joint's gear + torquemeter spring, N m (flexible-joint models only: a
    /// rigid joint has no spring, and rigid-joint models leave this output out).
    Torquemeter {
        /// Joint index.
        joint: usize,
    },
    /// Linearised position of the distal end of a link, m: its displacement normal to the
    /// link's undeformed direction (for a 1-dof arm, the tip position `y = L θ + w(L) + …`).
    TipPosition {
        /// Link index.
        link: usize,
    },
}

impl SensorKind {
    /// True when the sensor reads a rate (the C row then applies to q̇).
    pub fn is_rate(self) -> bool {
        matches!(
            self,
            SensorKind::Tachometer { .. } | SensorKind::Gyrometer { .. }
        )
    }
}

/// A sensor: one output row.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensor {
    /// Output name.
    pub name: String,
    /// What it measures.
    pub kind: SensorKind,
}

/// A modelling technique and its options.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Technique {
    /// Fictitious joints (lumped springs), `springs` per link (paper §2.2.2).
    Fictitious {
        /// Springs per link, ≥ 1.
        springs: usize,
    },
    /// Assumed Euler–Bernoulli cantilever-free modes, `modes` per link (paper §2.2.3).
    AssumedModes {
        /// Modes per link, ≥ 1.
        modes: usize,
        /// Which skeleton the beams span.
        skeleton: Skeleton,
        /// Which shape family: the paper's cantilever-free modes or the loaded-beam modes.
        shapes: Shapes,
    },
    /// One 5th-order polynomial superelement per link (paper §2.2.4), the full model (`reduce`
    /// `None`: 4 shape coordinates per link, 3 on the last) or its reduction to 2 per link.
    Polynomial {
        /// How the model is reduced, if it is.
        reduce: Option<Reduction>,
        /// Keep the last link's tip curvature as a coordinate (4 on every link: 20th order for
        /// SECAFLEX) instead of the paper's moment-free tip (9 parameters, 18th order).
        tip_curvature: bool,
    },
}

impl Technique {
    /// The technique without its options, as the generated code's metadata names it.
    pub fn kind(self) -> modelgen_rt::meta::Technique {
        match self {
            Technique::Fictitious { .. } => modelgen_rt::meta::Technique::Fictitious,
            Technique::AssumedModes { .. } => modelgen_rt::meta::Technique::AssumedModes,
            Technique::Polynomial { .. } => modelgen_rt::meta::Technique::Polynomial,
        }
    }

    /// Name used in the spec, the CLI and the JSON (`fictitious`, `assumed-modes`,
    /// `polynomial`): [`modelgen_rt::meta::Technique::name`].
    pub fn name(self) -> &'static str {
        self.kind().name()
    }

    /// The polynomial reduction, if any.
    pub fn reduction(self) -> Option<Reduction> {
        match self {
            Technique::Polynomial { reduce, .. } => reduce,
            _ => None,
        }
    }

    /// True for the polynomial model that keeps the last link's tip curvature.
    pub fn tip_curvature(self) -> bool {
        matches!(
            self,
            Technique::Polynomial {
                tip_curvature: true,
                ..
            }
        )
    }

    /// The technique's variant beside its name: `""`, or for the polynomial technique its
    /// reduction (`truncate`, `project`) and/or `tip_curvature`, joined by `+`.
    pub fn variant(self) -> &'static str {
        modelgen_rt::meta::variant(
            self.kind(),
            self.shapes(),
            self.reduction(),
            self.tip_curvature(),
        )
    }

    /// The technique's size option: springs, modes or elements per link.
    pub fn per_link(self) -> usize {
        match self {
            Technique::Fictitious { springs } => springs,
            Technique::AssumedModes { modes, .. } => modes,
            // Shape coordinates per link: 4 (3 on the last link) in full, 2 once reduced.
            Technique::Polynomial { reduce: None, .. } => 4,
            Technique::Polynomial {
                reduce: Some(_), ..
            } => 2,
        }
    }

    /// The skeleton the model's beams span (the fictitious technique always models the yokes
    /// as rigid offsets).
    pub fn skeleton(self) -> Skeleton {
        match self {
            Technique::Fictitious { .. } => Skeleton::Yokes,
            Technique::AssumedModes { skeleton, .. } => skeleton,
            Technique::Polynomial { .. } => Skeleton::Yokes,
        }
    }

    /// The shape family of the assumed-modes technique (`free` for the others, unused).
    pub fn shapes(self) -> Shapes {
        match self {
            Technique::AssumedModes { shapes, .. } => shapes,
            _ => Shapes::Free,
        }
    }

    /// The option in words, for docs and reports (`2 springs per link`, `1 mode per link,
    /// yokes skeleton`).
    pub fn option_label(self) -> String {
        match self {
            Technique::Fictitious { springs } => {
                format!("{} per link", plural(springs, "spring"))
            }
            Technique::AssumedModes {
                modes,
                skeleton,
                shapes,
            } => format!(
                "{} per link, {} skeleton",
                plural(
                    modes,
                    if shapes == Shapes::Loaded {
                        "loaded mode"
                    } else {
                        "mode"
                    }
                ),
                skeleton.name()
            ),
            Technique::Polynomial {
                reduce,
                tip_curvature,
            } => format!(
                "one quintic superelement per link{}{}",
                reduce.map_or(" (full)".to_string(), |r| format!(
                    ", reduced by {} to 2 shape coordinates per link",
                    r.name()
                )),
                if tip_curvature {
                    ", last tip curvature kept"
                } else {
                    ""
                }
            ),
        }
    }
}

/// A model to generate at build time.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelRequest {
    /// Module name.
    pub name: String,
    /// Technique and options.
    pub technique: Technique,
    /// Joint model.
    pub joints: JointModel,
}

/// A checked arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    /// Arm name (a Rust identifier).
    pub name: String,
    /// The spec file it came from.
    pub file: PathBuf,
    /// Links from the base outwards.
    pub links: Vec<Link>,
    /// Joints: joint k drives link k.
    pub joints: Vec<Joint>,
    /// Local bodies.
    pub bodies: Vec<Body>,
    /// Sensors, in output order.
    pub sensors: Vec<Sensor>,
    /// Models to generate.
    pub models: Vec<ModelRequest>,
    /// Runtime parameters, in declaration order.
    pub params: Vec<Param>,
}

impl Arm {
    /// The parameter with a dotted name.
    pub fn param(&self, name: &str) -> Option<ParamId> {
        self.params.iter().position(|p| p.name == name).map(ParamId)
    }

    /// Default values of all parameters.
    pub fn defaults(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.default).collect()
    }
}

/// `1 spring`, `2 springs`: a count with its noun, singular or plural (regular plurals).
pub fn plural(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}
