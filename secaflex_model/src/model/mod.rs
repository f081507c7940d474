//! A request → the model's matrices: the fixed-size models generated at build time
//! ([`fixed`], analysed on the condensed problems of [`condensed`] where their structure
//! allows), the same derivation evaluated at runtime from any spec ([`dynamic`]), and the
//! exact distributed-parameter model ([`exact`]); a served model as named matrices and their
//! first-order form ([`linear`]).
//!
//! [`select`] is the one place that decides which of them serves a [`ModelRequest`], and says
//! why ([`Served`]): a generated model when the spec's `[[model]]` list has it and nothing
//! fixed at build time is varied; otherwise the evaluator, on the spec given or on the one
//! the generated models come from.

#[macro_use]
pub mod generated;
pub mod band;
pub mod chain_condensed;
pub mod colocated;
pub mod condensed;
pub mod dynamic;
pub mod error_bars;
pub mod exact;
pub mod fixed;
pub mod linear;
pub mod sheet;
pub mod sweep;
pub mod uncertainty;

use std::borrow::Cow;
use std::cell::RefCell;

pub use generated::{datasheet_rows, GeneratedModel, ModelLayout, ModelVisitor};

use modelgen::{Arm, JointModel, ParamValues, Technique};

use crate::analysis::datasheet::Report;
use crate::analysis::roots::Tolerances;
use nalgebra::{DMatrix, DVector, Dyn};

use crate::analysis::datasheet::TwoJointSystem;
use crate::analysis::transfer::{ArmModel, ChainModel};
use crate::model::dynamic::DynamicModel;
use crate::Error;

/// Which model to build: technique, parameter overrides, configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelRequest {
    /// Technique and its option.
    pub technique: Technique,
    /// Joint model (rigid gears, or gear and torquemeter springs).
    pub joints: JointModel,
    /// Configuration angle θ2 in degrees (`None`: the spec's).
    pub theta2_deg: Option<f64>,
    /// Runtime parameter overrides, SI.
    pub sets: Vec<(String, f64)>,
}

impl ModelRequest {
    /// `technique` with rigid joints at the spec's parameters.
    pub fn new(technique: Technique) -> Self {
        ModelRequest {
            technique,
            joints: JointModel::Rigid,
            theta2_deg: None,
            sets: Vec::new(),
        }
    }

    /// Fictitious joints with `springs` per link, spec parameters.
    pub fn fictitious(springs: usize) -> Self {
        Self::new(Technique::Fictitious { springs })
    }

    /// With flexible joints.
    pub fn flexible_joints(mut self) -> Self {
        self.joints = JointModel::Flexible;
        self
    }

    /// With the configuration angle θ2 (degrees).
    pub fn theta2(mut self, deg: f64) -> Self {
        self.theta2_deg = Some(deg);
        self
    }

    /// With a parameter override.
    pub fn set(mut self, name: &str, value: f64) -> Self {
        self.sets.push((name.to_string(), value));
        self
    }
}

/// Where models come from: the fixed-size models generated at build time, or a spec file
/// derived and evaluated at runtime.
#[derive(Debug, Clone)]
pub enum Source {
    /// The generated models (`secaflex_model::generated`).
    Generated,
    /// A checked spec, derived at runtime.
    Spec(Box<Arm>),
}

impl Source {
    /// Reads and checks a spec file.
    pub fn spec(path: &std::path::Path) -> Result<Source, Error> {
        Ok(Source::Spec(Box::new(modelgen::parse_file(path)?)))
    }

    /// The spec of the generated models or `path`'s.
    pub fn from_path(path: Option<&std::path::Path>) -> Result<Source, Error> {
        path.map_or(Ok(Source::Generated), Source::spec)
    }

    /// The arm with the overrides `sets` checked and the geometry ones applied (see
    /// [`overridden`]): what the analyses that take an arm and parameter values (the exact
    /// model, convergence, comparisons) run on.
    pub fn arm_for(&self, sets: &[(String, f64)]) -> Result<Cow<'_, Arm>, Error> {
        let arm = self.arm()?;
        Ok(match overridden(&arm, sets)? {
            Some(edited) => Cow::Owned(edited),
            None => arm,
        })
    }

    /// The arm: the spec's, or the one the generated models come from.
    pub fn arm(&self) -> Result<Cow<'_, Arm>, Error> {
        match self {
            Source::Generated => Ok(Cow::Owned(crate::default_arm()?)),
            Source::Spec(arm) => Ok(Cow::Borrowed(arm)),
        }
    }

    /// The name of the spec (its file).
    pub fn spec_name(&self) -> String {
        match self {
            Source::Generated => crate::SPEC_NAME.to_string(),
            Source::Spec(arm) => arm.file.display().to_string(),
        }
    }

    /// The names of the runtime parameters (for the generated models, with the geometry
    /// fixed at build time, which a request may still vary: see [`select`]).
    pub fn param_names(&self) -> Vec<String> {
        match self {
            Source::Generated => crate::generated::Params::NAMES
                .iter()
                .chain(crate::generated::BUILD_TIME.iter().map(|(n, _)| n))
                .map(|s| s.to_string())
                .collect(),
            Source::Spec(arm) => arm.params.iter().map(|p| p.name.clone()).collect(),
        }
    }

    /// `Err` with a one-line message naming the parameters if `name` is not one of them.
    pub fn check_param(&self, name: &str) -> Result<(), String> {
        let names = self.param_names();
        if names.iter().any(|n| n == name) {
            Ok(())
        } else {
            Err(format!(
                "unknown parameter {name:?}; parameters are: {}",
                names.join(", ")
            ))
        }
    }

    /// The model asked for (see [`select`]).
    pub fn model(&self, req: &ModelRequest) -> Result<ArmModel, Error> {
        select(self, req)?.arm_model(req)
    }

    /// The chain model asked for, any arm (see [`select`]).
    pub fn chain_model(&self, req: &ModelRequest) -> Result<ChainModel, Error> {
        select(self, req)?.chain_model(req)
    }
}

/// What serves a request.
#[derive(Debug, Clone)]
pub enum Path<'a> {
    /// A generated fixed-size model.
    Generated(&'static GeneratedModel),
    /// The runtime evaluator on this arm.
    Evaluated(Cow<'a, Arm>),
}

/// The answer of [`select`]: the path and, when the evaluator serves a request that did not
/// name a spec, why.
#[derive(Debug, Clone)]
pub struct Served<'a> {
    /// Generated model or evaluator.
    pub path: Path<'a>,
    /// Why the evaluator serves it (`None` for a generated model or a spec given).
    pub why: Option<String>,
}

thread_local! {
    /// The evaluator's last derivation on this thread (see [`Served::with_dynamic`]).
    static DERIVED: RefCell<Option<(Arm, Technique, JointModel, DynamicModel)>> =
        const { RefCell::new(None) };
}

/// The arm a request's overrides are applied to: each value checked against its parameter's
/// bound (the rule its spec value passed, with the spec's wording), and the geometry ones
/// (yoke lengths, body positions) written into the arm, which is then what the spec edited to
/// hold them gives (`None`: no geometry override).
pub fn overridden(arm: &Arm, sets: &[(String, f64)]) -> Result<Option<Arm>, Error> {
    for (name, v) in sets {
        arm.check_value(name, *v)?;
    }
    Ok(arm.with_geometry(sets.iter().map(|(n, v)| (n.as_str(), *v)))?)
}

/// The one choice between the generated models and the evaluator, for every command and
/// analysis: a spec given → evaluated from it; otherwise the generated model of the request,
/// unless a parameter fixed at build time is varied or the spec's `[[model]]` list has no such
/// model → evaluated from the spec the generated models come from, with the reason. Every
/// override is checked first ([`overridden`]), whichever path serves; a geometry override is
/// derived from the arm with that value, like the edited spec.
pub fn select<'a>(src: &'a Source, req: &ModelRequest) -> Result<Served<'a>, Error> {
    match src {
        Source::Spec(arm) => {
            let path = match overridden(arm, &req.sets)? {
                Some(edited) => Path::Evaluated(Cow::Owned(edited)),
                None => Path::Evaluated(Cow::Borrowed(arm)),
            };
            Ok(Served { path, why: None })
        }
        Source::Generated => {
            let mut arm = None;
            if !req.sets.is_empty() {
                let base = crate::default_arm()?;
                arm = Some(overridden(&base, &req.sets)?.unwrap_or(base));
            }
            let geometry = generated::build_time_param(req.sets.iter().map(|(n, _)| n.as_str()));
            let why = match (geometry, generated::find(req.technique, req.joints)) {
                (None, Some(m)) => {
                    return Ok(Served {
                        path: Path::Generated(m),
                        why: None,
                    })
                }
                (Some(g), _) => format!("{g} is fixed at build time in the generated models"),
                (None, None) => generated::not_generated(req.technique, req.joints),
            };
            let arm = match arm {
                Some(a) => a,
                None => crate::default_arm()?,
            };
            Ok(Served {
                path: Path::Evaluated(Cow::Owned(arm)),
                why: Some(why),
            })
        }
    }
}

impl Served<'_> {
    /// `generated fixed-size model `fictitious2``, or `dynamic model evaluated from FILE`
    /// followed by the reason when there is one.
    pub fn describe(&self) -> String {
        match &self.path {
            Path::Generated(m) => format!("generated fixed-size model `{}`", m.name),
            Path::Evaluated(arm) => format!(
                "dynamic model evaluated from {}{}",
                arm.file.display(),
                self.why
                    .as_ref()
                    .map_or(String::new(), |w| format!(": {w}"))
            ),
        }
    }

    /// The generated model, if one serves.
    pub fn generated(&self) -> Option<&'static GeneratedModel> {
        match self.path {
            Path::Generated(m) => Some(m),
            Path::Evaluated(_) => None,
        }
    }

    /// Calls `f` with the evaluator's model of the request, its parameters set. The
    /// derivation is kept (one per thread, the last one) so that the requests one command
    /// serves on one arm — the values of a locus, a data sheet's chain and its report — derive
    /// it once: only the parameter values change from one request to the next (a model
    /// derived at given values, [`DynamicModel::at`], is derived again for other values).
    pub(crate) fn with_dynamic<R>(
        arm: &Arm,
        req: &ModelRequest,
        f: impl FnOnce(&DynamicModel) -> Result<R, Error>,
    ) -> Result<R, Error> {
        let values = params(arm, &req.sets, req.theta2_deg)?;
        DERIVED.with(|cell| {
            let mut slot = cell.borrow_mut();
            let hit = matches!(&*slot, Some((a, t, j, m))
                if a == arm && *t == req.technique && *j == req.joints && m.serves(&values));
            if !hit {
                // The previous derivation goes before the next one is made.
                *slot = None;
                let model = DynamicModel::at(arm, req.technique, req.joints, &values)?;
                *slot = Some((arm.clone(), req.technique, req.joints, model));
            }
            let Some((.., model)) = slot.as_mut() else {
                return Err(Error::Request("internal: no derived model".into()));
            };
            model.params = values;
            f(model)
        })
    }

    /// The two-joint system of the request, with names.
    pub fn arm_model(&self, req: &ModelRequest) -> Result<ArmModel, Error> {
        let (system, coordinates, theta2) = match &self.path {
            Path::Generated(m) => {
                let Generated {
                    p,
                    matrices: [mm, k, b, c],
                    layout,
                } = generated_model(m, req)?;
                let sys = two_joint(mm, k, &b, &c, &layout)?;
                let coords = layout.coordinates.iter().map(|s| s.to_string()).collect();
                (sys, coords, crate::degrees(p.theta2))
            }
            Path::Evaluated(arm) => Self::with_dynamic(arm, req, |model| {
                let theta2 = crate::degrees(model.params.get("theta2").unwrap_or(0.0));
                Ok((model.system()?, model.model.coordinates.clone(), theta2))
            })?,
        };
        Ok(ArmModel {
            technique: req.technique.name().to_string(),
            per_link: req.technique.per_link(),
            joints: req.joints,
            theta2_deg: theta2,
            coordinates,
            system,
        })
    }

    /// The chain system of the request (any number of joints; every joint's torque an input,
    /// every sensor an output), with names.
    pub fn chain_model(&self, req: &ModelRequest) -> Result<ChainModel, Error> {
        let (chain, coordinates, angles) = match &self.path {
            Path::Generated(m) => {
                let Generated {
                    p,
                    matrices: [mm, k, b, c],
                    layout,
                } = generated_model(m, req)?;
                let angles = config_angles(|n| p.get(n), layout.joints.len());
                let coords = layout.coordinates.iter().map(|s| s.to_string()).collect();
                (
                    sheet::chain_from_layout(mm, k, &b, &c, &layout),
                    coords,
                    angles,
                )
            }
            Path::Evaluated(arm) => Self::with_dynamic(arm, req, |model| {
                let chain = model.chain_with(&model.params);
                let angles = config_angles(|n| model.params.get(n), chain.joint_names.len());
                Ok((chain, model.model.coordinates.clone(), angles))
            })?,
        };
        Ok(ChainModel {
            technique: req.technique.name().to_string(),
            per_link: req.technique.per_link(),
            joints: req.joints,
            angles_deg: angles,
            coordinates,
            chain,
        })
    }

    /// The data sheet of the request (on fixed-size matrices, condensed where the structure
    /// applies, for a generated model).
    pub fn report(&self, req: &ModelRequest, tol: &Tolerances) -> Result<Report, Error> {
        match &self.path {
            Path::Generated(m) => {
                let p = generated_params(req)?;
                let mut r = crate::generated::datasheet(m.name, &p, tol).ok_or_else(|| {
                    Error::Request(format!("model {} is not registered", m.name))
                })??;
                if generated::is_assumed_modes(m) {
                    r.skeleton = Some(m.skeleton);
                }
                Ok(r)
            }
            Path::Evaluated(arm) => Self::with_dynamic(arm, req, |model| model.report(tol)),
        }
    }
}

/// A generated model at a request's parameters: the parameters, M, K, B, C and the layout.
pub(crate) struct Generated {
    pub(crate) p: crate::generated::Params,
    pub(crate) matrices: [DMatrix<f64>; 4],
    pub(crate) layout: ModelLayout,
}

/// The generated model `m` evaluated at the request's parameters.
pub(crate) fn generated_model(m: &GeneratedModel, req: &ModelRequest) -> Result<Generated, Error> {
    let p = generated_params(req)?;
    let missing = || Error::Request(format!("model {} is not registered", m.name));
    let matrices = crate::generated::matrices_dyn(m.name, &p).ok_or_else(missing)?;
    let layout = crate::generated::layout(m.name).ok_or_else(missing)?;
    Ok(Generated {
        p,
        matrices,
        layout,
    })
}

/// The generated models' parameters with the request's overrides and θ2.
fn generated_params(req: &ModelRequest) -> Result<crate::generated::Params, Error> {
    let mut p = crate::generated::Params::default();
    for (name, v) in &req.sets {
        if !p.set(name, *v) {
            return Err(Error::Request(
                Source::Generated
                    .check_param(name)
                    .err()
                    .unwrap_or_default(),
            ));
        }
    }
    if let Some(deg) = req.theta2_deg {
        p.theta2 = deg.to_radians();
    }
    Ok(p)
}

/// The spec's parameter values with the overrides `sets` and θ2 (degrees) applied.
pub fn params(
    arm: &Arm,
    sets: &[(String, f64)],
    theta2_deg: Option<f64>,
) -> Result<ParamValues, Error> {
    let mut p = ParamValues::defaults(&arm.params);
    for (name, v) in sets {
        p.set(name, *v)?;
    }
    if let Some(deg) = theta2_deg {
        p.set("theta2", deg.to_radians())?;
    }
    Ok(p)
}

/// The configuration angles `theta2` … `thetaN` of an arm of `n` joints (degrees), read by
/// `get` (radians).
fn config_angles(get: impl Fn(&str) -> Option<f64>, n: usize) -> Vec<(String, f64)> {
    (2..=n)
        .filter_map(|k| {
            let name = format!("theta{k}");
            get(&name).map(|v| (name, crate::degrees(v)))
        })
        .collect()
}

/// The two-joint system of a generated model from its matrices and layout.
fn two_joint(
    mass: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    input: &DMatrix<f64>,
    output: &DMatrix<f64>,
    layout: &ModelLayout,
) -> Result<TwoJointSystem<Dyn>, Error> {
    let (joints, angles) = (layout.joints, layout.angles);
    let rows = datasheet_rows(layout.sensors, joints.len())?;
    let col = |j: usize| -> DVector<f64> { input.column(j).into_owned() };
    let row = |r: usize| -> DVector<f64> { output.row(r).transpose() };
    Ok(TwoJointSystem {
        inputs: [col(0), col(1)],
        outputs: [row(rows[0]), row(rows[1]), row(rows[2])],
        joints: [joints[0], joints[1]],
        angles: [angles[0], angles[1]],
        mass,
        stiffness,
    })
}
