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

/// Largest magnitude accepted for a parameter value (SI units; degrees for a configuration
/// angle in a spec). Far beyond any arm (a gear stiffness of 1e12 N m/rad is rigid for every
/// purpose), and small enough that the products in the mass matrix (N² J, m x²) stay finite.
pub const MAX_MAGNITUDE: f64 = 1e12;

/// The range of values a parameter admits, as the checker reads it from the spec; a value
/// given at runtime (an override, a calibration bound) passes the same rule
/// ([`Bound::check`], [`Arm::check_value`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    /// `> 0`.
    Positive,
    /// `>= 0`.
    NonNegative,
    /// `!= 0` (a gear ratio).
    NonZero,
    /// Any finite value.
    Finite,
}

impl Bound {
    /// True if `x` satisfies the bound (finiteness and magnitude apart).
    pub fn admits(self, x: f64) -> bool {
        match self {
            Bound::Positive => x > 0.0,
            Bound::NonNegative => x >= 0.0,
            Bound::NonZero => x != 0.0,
            Bound::Finite => true,
        }
    }

    /// The rule in words (`> 0`, `>= 0`, `non-zero`, `finite`).
    pub fn what(self) -> &'static str {
        match self {
            Bound::Positive => "> 0",
            Bound::NonNegative => ">= 0",
            Bound::NonZero => "non-zero",
            Bound::Finite => "finite",
        }
    }

    /// `Err((message, help))` if `x` is not a finite number of magnitude at most
    /// [`MAX_MAGNITUDE`] satisfying the bound; `field` and `unit` name it in the message. The
    /// one wording of these rules, for spec values and runtime values alike.
    pub fn check(
        self,
        field: &str,
        unit: &str,
        x: f64,
    ) -> Result<(), (String, Option<&'static str>)> {
        if !x.is_finite() {
            return Err((format!("{field} must be a finite number, got {x}"), None));
        }
        if x.abs() > MAX_MAGNITUDE {
            return Err((
                format!("{field} must be at most {MAX_MAGNITUDE:e} in magnitude, got {x:e}"),
                Some("values are in SI units (m, kg, kg m², N m², N m/rad); an absent stiffness is a rigid joint"),
            ));
        }
        if !self.admits(x) {
            let unit = if unit.is_empty() || unit == "1" {
                String::new()
            } else {
                format!(" {unit}")
            };
            return Err((
                format!("{field} must be {}{unit}, got {x}", self.what()),
                None,
            ));
        }
        Ok(())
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
    /// The values it admits (the rule the checker applied to the spec's value).
    pub bound: Bound,
}

impl Param {
    /// The last segment of the dotted name (`ei` of `link1.ei`), as messages name it.
    pub fn field(&self) -> &str {
        self.name.rsplit('.').next().unwrap_or(&self.name)
    }

    /// `Err` with a one-line message naming the parameter if `value` is outside its
    /// [`Bound`] (the spec's wording: `parameter link1.ei: ei must be > 0 N m², got -5`).
    pub fn check_value(&self, value: f64) -> Result<(), crate::Error> {
        self.bound
            .check(self.field(), self.kind.unit(), value)
            .map_err(|(m, _)| crate::Error::Request(format!("parameter {}: {m}", self.name)))
    }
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
    /// Why a body whose centre of mass is at abscissa `x` cannot be on this link: a body lies
    /// on its link (0 ..= the end of the tip yoke) or overhangs one of its ends by at most
    /// the link's length (a mount cantilevered on a yoke, as a payload may be); farther is a
    /// misplaced value, not a model (a relative 1e-9 absorbs the rounding of the lengths'
    /// sum). The one rule for the spec, `--set` and calibration bounds.
    pub fn off_link(&self, x: f64) -> Option<String> {
        let end = self.total_length();
        let reach = end.abs() * (1.0 + 1e-9);
        (x > end + reach || x < -reach).then(|| {
            // To the µm: the sum of the lengths carries rounding digits.
            let end = format!("{end:.6}");
            let end = end.trim_end_matches('0').trim_end_matches('.');
            format!(
                "x = {x} m is off {}: a body lies on its link (0 to {end} m: root yoke, beam, tip yoke) or overhangs one of its ends by at most that length",
                self.name
            )
        })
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

    /// `Err` naming the parameter if there is none called `name` or `value` is outside its
    /// bound (see [`Param::check_value`]), or puts a body off its link
    /// ([`Link::off_link`]).
    pub fn check_value(&self, name: &str, value: f64) -> Result<(), crate::Error> {
        match self.param(name) {
            Some(id) => {
                self.params[id.0].check_value(value)?;
                let body = self.bodies.iter().find(|b| b.position_params[0] == id);
                match body.and_then(|b| self.links[b.link].off_link(value)) {
                    Some(why) => Err(crate::Error::Request(format!("parameter {name}: {why}"))),
                    None => Ok(()),
                }
            }
            None => Err(crate::Error::Request(format!(
                "unknown parameter {name:?}; parameters are: {}",
                self.params
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))),
        }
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
