//! The transfer functions of the paper (eq. 3.5 and 3.6) as single-input single-output
//! second-order systems, their modal (residue) form with modal damping, and the models they
//! come from.
//!
//! For `M q̈ + D q̇ + K q = b u`, `y = cᵀ q` (or `y = cᵀ q̇` for the gyrometer), with
//! mass-normalised free modes `Φ` (`ΦᵀMΦ = I`, `ΦᵀKΦ = diag ω²`) and modal damping
//! `D = M Φ diag(2 ζ ω) Φᵀ M` (so `ΦᵀDΦ = diag(2 ζ ω)`, rigid modes undamped):
//!
//! ```text
//! H(s) = sᵖ Σₖ rₖ / (s² + 2 ζ ωₖ s + ωₖ²),   rₖ = (cᵀφₖ)(φₖᵀb),   p = 1 for ω, 0 for angles
//! ```
//!
//! The residues `rₖ` do not depend on how the modes are scaled; they are what the common
//! modal basis (`basis.rs`) normalises. A locked joint is removed from the second-order
//! equations (its coordinate deleted) before anything else, as DESIGN.md §2 asks, and the
//! locked system is damped in its own modal basis: every pole of every transfer function
//! plotted has exactly the ratio ζ.

use nalgebra::{Complex, DMatrix, DVector, Dyn};

use crate::analysis::{delete, delete_vec, free_modes, zeros, FreeModes};
use crate::datasheet::{RootList, TwoJointSystem};
use crate::dynamic::DynamicModel;
use crate::fixed::datasheet_rows;
use crate::roots::Tolerances;
use crate::{generated, Error};

/// One transfer function of the paper: free (eq. 3.5) or with a joint locked (eq. 3.6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Tf {
    /// θ1/Γ1 = nj11/Δ (colocated, shoulder).
    Nj11,
    /// θ1/Γ2 = θ2/Γ1 = nj12/Δ.
    Nj12,
    /// θ2/Γ2 = nj22/Δ (colocated, elbow).
    Nj22,
    /// ω/Γ1 = ne1/Δ (non-colocated).
    Ne1,
    /// ω/Γ2 = ne2/Δ (non-colocated).
    Ne2,
    /// Joint 1 locked: θ2/Γ2 = nj^l / nj11.
    Nj22Locked1,
    /// Joint 1 locked: ω/Γ2.
    Ne2Locked1,
    /// Joint 2 locked: θ1/Γ1 = nj^l / nj22.
    Nj11Locked2,
    /// Joint 2 locked: ω/Γ1 = ne^l / nj22.
    Ne1Locked2,
}

impl Tf {
    /// Every transfer function, in CLI order.
    pub const ALL: [Tf; 9] = [
        Tf::Nj11,
        Tf::Nj12,
        Tf::Nj22,
        Tf::Ne1,
        Tf::Ne2,
        Tf::Nj22Locked1,
        Tf::Ne2Locked1,
        Tf::Nj11Locked2,
        Tf::Ne1Locked2,
    ];

    /// CLI name: `nj11` … `ne2`, `nj22-locked1`, `ne2-locked1`, `nj11-locked2`, `ne1-locked2`.
    pub fn name(self) -> &'static str {
        match self {
            Tf::Nj11 => "nj11",
            Tf::Nj12 => "nj12",
            Tf::Nj22 => "nj22",
            Tf::Ne1 => "ne1",
            Tf::Ne2 => "ne2",
            Tf::Nj22Locked1 => "nj22-locked1",
            Tf::Ne2Locked1 => "ne2-locked1",
            Tf::Nj11Locked2 => "nj11-locked2",
            Tf::Ne1Locked2 => "ne1-locked2",
        }
    }

    /// The transfer function named `s` (see [`Tf::name`]).
    pub fn parse(s: &str) -> Option<Tf> {
        Tf::ALL.into_iter().find(|t| t.name() == s)
    }

    /// What it is, in words and units.
    pub fn describe(self) -> &'static str {
        match self {
            Tf::Nj11 => "θ1/Γ1 = nj11/Δ (colocated, shoulder), rad/(N m)",
            Tf::Nj12 => "θ1/Γ2 = nj12/Δ, rad/(N m)",
            Tf::Nj22 => "θ2/Γ2 = nj22/Δ (colocated, elbow), rad/(N m)",
            Tf::Ne1 => "ω/Γ1 = ne1/Δ (tip rate, non-colocated), rad/s/(N m)",
            Tf::Ne2 => "ω/Γ2 = ne2/Δ (tip rate, non-colocated), rad/s/(N m)",
            Tf::Nj22Locked1 => "θ2/Γ2 with joint 1 locked (nj^l/nj11), rad/(N m)",
            Tf::Ne2Locked1 => "ω/Γ2 with joint 1 locked, rad/s/(N m)",
            Tf::Nj11Locked2 => "θ1/Γ1 with joint 2 locked (nj^l/nj22), rad/(N m)",
            Tf::Ne1Locked2 => "ω/Γ1 with joint 2 locked (ne^l/nj22), rad/s/(N m)",
        }
    }

    /// Torque input: 0 for Γ1, 1 for Γ2.
    pub fn input(self) -> usize {
        match self {
            Tf::Nj11 | Tf::Ne1 | Tf::Nj11Locked2 | Tf::Ne1Locked2 => 0,
            Tf::Nj12 | Tf::Nj22 | Tf::Ne2 | Tf::Nj22Locked1 | Tf::Ne2Locked1 => 1,
        }
    }

    /// Output: 0 for θ1, 1 for θ2, 2 for the tip angle (ω is its rate).
    pub fn output(self) -> usize {
        match self {
            Tf::Nj11 | Tf::Nj12 | Tf::Nj11Locked2 => 0,
            Tf::Nj22 | Tf::Nj22Locked1 => 1,
            Tf::Ne1 | Tf::Ne2 | Tf::Ne2Locked1 | Tf::Ne1Locked2 => 2,
        }
    }

    /// The locked joint (0 or 1), if any.
    pub fn locked(self) -> Option<usize> {
        match self {
            Tf::Nj22Locked1 | Tf::Ne2Locked1 => Some(0),
            Tf::Nj11Locked2 | Tf::Ne1Locked2 => Some(1),
            _ => None,
        }
    }

    /// True when the output is the tip rate ω (`y = cᵀ q̇`).
    pub fn is_rate(self) -> bool {
        self.output() == 2
    }

    /// True for the colocated joint-angle transfers (input and output at the same joint).
    pub fn is_colocated(self) -> bool {
        self.output() == self.input()
    }
}

/// A single-input single-output second-order system `M q̈ + K q = b u`, `y = cᵀ q` (or `cᵀ q̇`).
#[derive(Debug, Clone, PartialEq)]
pub struct Siso {
    /// Mass matrix.
    pub mass: DMatrix<f64>,
    /// Stiffness matrix.
    pub stiffness: DMatrix<f64>,
    /// Input column.
    pub input: DVector<f64>,
    /// Output row (as a column).
    pub output: DVector<f64>,
    /// True when `y = cᵀ q̇`.
    pub rate: bool,
}

impl Siso {
    /// The transfer `tf` of a two-joint system, the locked coordinate deleted if any.
    pub fn new(sys: &TwoJointSystem<Dyn>, tf: Tf) -> Siso {
        let b = &sys.inputs[tf.input()];
        let c = &sys.outputs[tf.output()];
        match tf.locked() {
            None => Siso {
                mass: sys.mass.clone(),
                stiffness: sys.stiffness.clone(),
                input: b.clone(),
                output: c.clone(),
                rate: tf.is_rate(),
            },
            Some(j) => {
                let i = sys.joints[j];
                let d1 = Dyn(sys.mass.nrows() - 1);
                Siso {
                    mass: delete(&sys.mass, i, d1),
                    stiffness: delete(&sys.stiffness, i, d1),
                    input: delete_vec(b, i, d1),
                    output: delete_vec(c, i, d1),
                    rate: tf.is_rate(),
                }
            }
        }
    }
}

/// Checks a modal damping ratio: finite, `0 ≤ ζ < 1`.
pub fn check_damping(zeta: f64) -> Result<f64, String> {
    if zeta.is_finite() && (0.0..1.0).contains(&zeta) {
        Ok(zeta)
    } else {
        Err(format!(
            "damping ratio must be a number with 0 <= ζ < 1, got {zeta}"
        ))
    }
}

/// The natural frequencies ω (rad/s) of the free modes, rigid ones exactly 0.
pub fn frequencies(modes: &FreeModes<Dyn>) -> Vec<f64> {
    modes
        .omega2
        .iter()
        .enumerate()
        .map(|(i, &w2)| {
            if i < modes.rigid {
                0.0
            } else {
                w2.max(0.0).sqrt()
            }
        })
        .collect()
}

/// The modal damping matrix `D = M Φ diag(2 ζ ω) Φᵀ M` (rigid modes undamped).
pub fn modal_damping(mass: &DMatrix<f64>, modes: &FreeModes<Dyn>, zeta: f64) -> DMatrix<f64> {
    let w = frequencies(modes);
    let mphi = mass * &modes.shapes;
    let diag = DMatrix::from_diagonal(&DVector::from_iterator(
        w.len(),
        w.iter().map(|&x| 2.0 * zeta * x),
    ));
    let d = &mphi * diag * mphi.transpose();
    (&d + d.transpose()) * 0.5
}

/// A transfer function in modal (residue) form with modal damping, and its undamped poles and
/// zeros.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalTf {
    /// Natural frequency of each mode, rad/s (rigid modes first, 0).
    pub omega: Vec<f64>,
    /// Residue `(cᵀφₖ)(φₖᵀb)` of each mode.
    pub residues: Vec<f64>,
    /// Number of rigid modes.
    pub rigid: usize,
    /// Modal damping ratio of the flexible modes.
    pub zeta: f64,
    /// True when the output is a rate (`H` carries a factor `s`).
    pub rate: bool,
    /// Zeros of the undamped system (rad/s).
    pub zeros: RootList,
}

impl ModalTf {
    /// The modal form of `siso` with damping ratio `zeta` on every flexible mode.
    pub fn new(siso: &Siso, zeta: f64, tol: &Tolerances) -> Result<ModalTf, Error> {
        check_damping(zeta).map_err(Error::Request)?;
        let modes = free_modes(&siso.mass, &siso.stiffness, tol)?;
        let omega = frequencies(&modes);
        let phi = &modes.shapes;
        let residues = (0..omega.len())
            .map(|k| siso.output.dot(&phi.column(k)) * phi.column(k).dot(&siso.input))
            .collect();
        let n = siso.mass.nrows();
        let z = zeros(
            &siso.mass,
            &siso.stiffness,
            &siso.input,
            &siso.output,
            Dyn(n - 1),
            tol,
        )?;
        Ok(ModalTf {
            omega,
            residues,
            rigid: modes.rigid,
            zeta,
            rate: siso.rate,
            zeros: RootList::from(&z),
        })
    }

    /// The flexible poles' natural frequencies (rad/s), ascending.
    pub fn poles(&self) -> &[f64] {
        &self.omega[self.rigid..]
    }

    /// The flexible modes' residues, in the order of [`ModalTf::poles`].
    pub fn flexible_residues(&self) -> &[f64] {
        &self.residues[self.rigid..]
    }

    /// The sum of the rigid modes' residues (the coefficient of `1/s²`).
    pub fn rigid_residue(&self) -> f64 {
        self.residues[..self.rigid].iter().sum()
    }

    /// `H(s)`.
    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        let s2 = s * s;
        let mut h = Complex::new(0.0, 0.0);
        for (k, (&w, &r)) in self.omega.iter().zip(&self.residues).enumerate() {
            let den = if k < self.rigid {
                s2
            } else {
                s2 + s * (2.0 * self.zeta * w) + w * w
            };
            h += Complex::new(r, 0.0) / den;
        }
        if self.rate {
            h * s
        } else {
            h
        }
    }

    /// `H(jω)`.
    pub fn at(&self, omega: f64) -> Complex<f64> {
        self.eval(Complex::new(0.0, omega))
    }
}

/// A model of the arm with what the analyses need: the two-joint system and names.
#[derive(Debug, Clone)]
pub struct ArmModel {
    /// Technique name.
    pub technique: String,
    /// Springs / modes / elements per link.
    pub per_link: usize,
    /// Joint model.
    pub joints: modelgen::JointModel,
    /// Configuration angle θ2, degrees.
    pub theta2_deg: f64,
    /// Generalised coordinates.
    pub coordinates: Vec<String>,
    /// M, K, the inputs Γ1, Γ2, the outputs θ1, θ2, tip angle.
    pub system: TwoJointSystem<Dyn>,
}

/// Which model to build: technique, parameter overrides, configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelRequest {
    /// Technique and its option.
    pub technique: modelgen::Technique,
    /// Joint model (rigid gears, or gear and torquemeter springs).
    pub joints: modelgen::JointModel,
    /// Configuration angle θ2 in degrees (`None`: the spec's).
    pub theta2_deg: Option<f64>,
    /// Runtime parameter overrides, SI.
    pub sets: Vec<(String, f64)>,
}

impl ModelRequest {
    /// Fictitious joints with `springs` per link, spec parameters.
    pub fn fictitious(springs: usize) -> Self {
        ModelRequest {
            technique: modelgen::Technique::Fictitious { springs },
            joints: modelgen::JointModel::Rigid,
            theta2_deg: None,
            sets: Vec::new(),
        }
    }

    /// With flexible joints.
    pub fn flexible_joints(mut self) -> Self {
        self.joints = modelgen::JointModel::Flexible;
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
    Spec(Box<modelgen::Arm>),
}

impl Source {
    /// Reads and checks a spec file.
    pub fn spec(path: &std::path::Path) -> Result<Source, Error> {
        Ok(Source::Spec(Box::new(modelgen::parse_file(path)?)))
    }

    /// The names of the runtime parameters.
    pub fn param_names(&self) -> Vec<String> {
        match self {
            Source::Generated => generated::Params::NAMES
                .iter()
                .chain(generated::BUILD_TIME.iter().map(|(n, _)| n))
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

    /// `Err` with a one-line message if this source cannot build `technique` (a generated
    /// model that the spec's `[[model]]` list does not have).
    pub fn check_technique(
        &self,
        technique: modelgen::Technique,
        joints: modelgen::JointModel,
    ) -> Result<(), String> {
        let (tech, per_link) = (technique.name(), technique.per_link());
        match self {
            Source::Spec(_) => Ok(()),
            Source::Generated => {
                let jm = joints.name();
                if generated_entry(technique, joints).is_some() {
                    return Ok(());
                }
                let have: Vec<String> = generated::MODELS
                    .iter()
                    .filter(|m| m.technique == tech && m.joints == jm)
                    .map(|m| m.per_link.to_string())
                    .collect();
                let variant = match technique.variant() {
                    "" => String::new(),
                    v => format!(" ({v})"),
                };
                Err(format!(
                    "no generated {tech} model{variant} with {per_link} per link and {jm} joints (generated: {}); use --spec specs/secaflex.toml to evaluate any count",
                    have.join(", ")
                ))
            }
        }
    }

    /// The model asked for.
    pub fn model(&self, req: &ModelRequest) -> Result<ArmModel, Error> {
        if matches!(self, Source::Generated)
            && crate::build_time_param(req.sets.iter().map(|(n, _)| n.as_str())).is_some()
        {
            // The generated models fix the geometry at build time: vary it on the evaluator.
            return Source::Spec(Box::new(crate::default_arm()?)).model(req);
        }
        let per_link = req.technique.per_link();
        let tech = req.technique.name();
        let jm = req.joints.name();
        let (system, coordinates, theta2) = match self {
            Source::Generated => {
                let entry = generated_entry(req.technique, req.joints)
                    .ok_or_else(|| {
                        let have: Vec<String> = generated::MODELS
                            .iter()
                            .filter(|m| m.technique == tech && m.joints == jm)
                            .map(|m| m.per_link.to_string())
                            .collect();
                        Error::Request(format!(
                            "no generated {tech} model with {per_link} per link and {jm} joints (generated: {}); use --spec specs/secaflex.toml to evaluate any count",
                            have.join(", ")
                        ))
                    })?;
                let mut p = generated::Params::default();
                for (name, v) in &req.sets {
                    if !p.set(name, *v) {
                        return Err(Error::Request(
                            self.check_param(name).err().unwrap_or_default(),
                        ));
                    }
                }
                if let Some(deg) = req.theta2_deg {
                    p.theta2 = deg.to_radians();
                }
                let missing = || Error::Request(format!("model {} is not registered", entry.name));
                let [m, k, b, c] = generated::matrices_dyn(entry.name, &p).ok_or_else(missing)?;
                let layout = generated::layout(entry.name).ok_or_else(missing)?;
                let sys = two_joint(m, k, &b, &c, &layout)?;
                let coords = layout.coordinates.iter().map(|s| s.to_string()).collect();
                (sys, coords, p.theta2.to_degrees())
            }
            Source::Spec(arm) => {
                let mut model = DynamicModel::new_with(arm, req.technique, req.joints)?;
                for (name, v) in &req.sets {
                    model.params.set(name, *v)?;
                }
                if let Some(deg) = req.theta2_deg {
                    model.params.set("theta2", deg.to_radians())?;
                }
                let theta2 = model.params.get("theta2").unwrap_or(0.0).to_degrees();
                (model.system()?, model.model.coordinates.clone(), theta2)
            }
        };
        Ok(ArmModel {
            technique: tech.to_string(),
            per_link,
            joints: req.joints,
            theta2_deg: theta2,
            coordinates,
            system,
        })
    }
}

/// The generated model of a technique (with its size and skeleton) and joint model, if any.
pub fn generated_entry(
    technique: modelgen::Technique,
    joints: modelgen::JointModel,
) -> Option<&'static crate::GeneratedModel> {
    generated::MODELS.iter().find(|m| {
        m.technique == technique.name()
            && m.per_link == technique.per_link()
            && m.skeleton == technique.skeleton().name()
            && m.variant == technique.variant()
            && m.joints == joints.name()
    })
}

fn two_joint(
    mass: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    input: &DMatrix<f64>,
    output: &DMatrix<f64>,
    layout: &crate::ModelLayout,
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

impl ArmModel {
    /// The transfer `tf` in modal form with damping ratio `zeta`.
    pub fn transfer(&self, tf: Tf, zeta: f64, tol: &Tolerances) -> Result<ModalTf, Error> {
        ModalTf::new(&Siso::new(&self.system, tf), zeta, tol)
    }

    /// A short label: `fictitious 2/link, θ2 = 0°` (`, flexible joints` when they are).
    pub fn label(&self) -> String {
        format!(
            "{} {}/link{}, θ2 = {}°",
            self.technique,
            self.per_link,
            match self.joints {
                modelgen::JointModel::Rigid => "",
                modelgen::JointModel::Flexible => ", flexible joints",
            },
            fmt_deg(self.theta2_deg)
        )
    }
}

/// Degrees without a trailing `.0` when whole.
pub fn fmt_deg(d: f64) -> String {
    if (d - d.round()).abs() < 1e-9 {
        format!("{}", d.round() as i64)
    } else {
        format!("{d:.2}")
    }
}
