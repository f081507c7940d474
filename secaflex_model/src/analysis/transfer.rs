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
//! equations (its coordinate deleted) before anything else, and the
//! locked system is damped in its own modal basis: every pole of every transfer function
//! plotted has exactly the ratio ζ.

use nalgebra::{Complex, DMatrix, DVector, Dyn};

use crate::analysis::chain::{ChainOutput, ChainSystem};
use crate::analysis::datasheet::{RootList, TwoJointSystem};
use crate::analysis::roots::Tolerances;
use crate::analysis::{free_modes, free_values, zeros, FreeModes};
use crate::Error;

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

    /// The transfer it stands for on [`two_joint_chain`]: input joint, output (0 θ1, 1 θ2,
    /// 2 tip), the locked joint.
    pub fn transfer(self) -> Transfer {
        Transfer {
            input: self.input(),
            output: self.output(),
            locked: self.locked().into_iter().collect(),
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
    /// The transfer `tf` of a two-joint system, the locked coordinate deleted if any: the
    /// general [`Siso::of`] on the system as a chain ([`two_joint_chain`]) and the triple `tf`
    /// stands for ([`Tf::transfer`]).
    pub fn new(sys: &TwoJointSystem<Dyn>, tf: Tf) -> Siso {
        let chain = two_joint_chain(sys);
        #[allow(clippy::expect_used)]
        Siso::of(&chain, &tf.transfer()).expect("every Tf names a transfer of the 2-joint chain")
    }

    /// The transfer `t` of a chain: the joints `t.locked` held fixed (their drive coordinates
    /// deleted), then the input column of joint `t.input` and the row of output `t.output`.
    pub fn of(chain: &ChainSystem, t: &Transfer) -> Result<Siso, Error> {
        let out = &chain.outputs[t.output];
        if t.locked.is_empty() {
            return Ok(Siso {
                mass: chain.mass.clone(),
                stiffness: chain.stiffness.clone(),
                input: chain.inputs[t.input].clone(),
                output: out.row.clone(),
                rate: out.rate,
            });
        }
        let sub = chain.locked(&t.locked);
        let name = chain.joint_names[t.input].as_str();
        let missing = || Error::Request(t.name(chain) + ": not a transfer of the locked arm");
        let input = sub.joint(name).ok_or_else(missing)?;
        let output = sub.output(&out.name).ok_or_else(missing)?;
        Ok(Siso {
            input: sub.inputs[input].clone(),
            output: sub.outputs[output].row.clone(),
            rate: sub.outputs[output].rate,
            mass: sub.mass,
            stiffness: sub.stiffness,
        })
    }
}

/// A transfer of a chain: the torque of joint `input` to the output `output` (indices in the
/// free chain), with the joints `locked` held fixed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Transfer {
    /// The joint whose torque drives.
    pub input: usize,
    /// The output (a sensor of the spec).
    pub output: usize,
    /// The joints held fixed, ascending.
    pub locked: Vec<usize>,
}

impl Transfer {
    /// The transfer named by a joint (`hub`, or its input `hub.torque`), a sensor and the
    /// joints locked; a one-line error listing the valid names otherwise.
    pub fn by_name(
        chain: &ChainSystem,
        input: &str,
        output: &str,
        locked: &[String],
    ) -> Result<Transfer, NameError> {
        let joint = |name: &str| {
            let bare = name.strip_suffix(".torque").unwrap_or(name);
            chain.joint(bare).ok_or_else(|| NameError::Joint {
                name: name.to_string(),
                valid: chain.joint_names.clone(),
            })
        };
        let input = joint(input)?;
        let mut held = Vec::new();
        for l in locked {
            let j = joint(l)?;
            if !held.contains(&j) {
                held.push(j);
            }
        }
        held.sort_unstable();
        let output = chain.output(output).ok_or_else(|| NameError::Output {
            name: output.to_string(),
            valid: chain.outputs.iter().map(|o| o.name.clone()).collect(),
        })?;
        let t = Transfer {
            input,
            output,
            locked: held,
        };
        if t.locked.contains(&input) {
            return Err(NameError::Locked(format!(
                "joint {} is locked: its torque drives nothing",
                chain.joint_names[input]
            )));
        }
        if chain.outputs[output]
            .joint
            .is_some_and(|j| t.locked.contains(&j))
        {
            return Err(NameError::Locked(format!(
                "sensor {} reads a locked joint",
                chain.outputs[output].name
            )));
        }
        if t.locked.len() == chain.joint_names.len() {
            return Err(NameError::Locked("every joint is locked".into()));
        }
        Ok(t)
    }

    /// `hub.torque → tip`, with `, elbow locked` (joint names) when joints are held.
    pub fn name(&self, chain: &ChainSystem) -> String {
        let mut s = format!(
            "{} → {}",
            chain.input_name(self.input),
            chain.outputs[self.output].name
        );
        if !self.locked.is_empty() {
            let names: Vec<&str> = self
                .locked
                .iter()
                .map(|&j| chain.joint_names[j].as_str())
                .collect();
            s += &format!(", {} locked", names.join(", "));
        }
        s
    }
}

/// A joint or sensor name a chain does not have, or a transfer its locked joints remove.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NameError {
    /// No such joint.
    #[error("unknown joint {name:?}; the joints are: {}", valid.join(", "))]
    Joint {
        /// The name given.
        name: String,
        /// The arm's joints.
        valid: Vec<String>,
    },
    /// No such sensor.
    #[error("unknown sensor {name:?}; the sensors are: {}", valid.join(", "))]
    Output {
        /// The name given.
        name: String,
        /// The arm's sensors.
        valid: Vec<String>,
    },
    /// The locked joints leave no such transfer.
    #[error("{0}")]
    Locked(String),
}

/// A two-joint system as a chain: joints `joint1`, `joint2`, outputs `theta1`, `theta2` (the
/// joint encoders) and `tip` (the tip angle, read as its rate ω), the names of
/// [`crate::analysis::basis`]'s paper layout.
pub fn two_joint_chain(sys: &TwoJointSystem<Dyn>) -> ChainSystem {
    let names = ["theta1", "theta2", "tip"];
    ChainSystem {
        mass: sys.mass.clone(),
        stiffness: sys.stiffness.clone(),
        joint_names: vec!["joint1".into(), "joint2".into()],
        inputs: sys.inputs.to_vec(),
        joints: sys.joints.to_vec(),
        angles: sys.angles.to_vec(),
        outputs: sys
            .outputs
            .iter()
            .zip(names)
            .enumerate()
            .map(|(i, (row, name))| ChainOutput {
                name: name.to_string(),
                row: row.clone(),
                rate: i == 2,
                joint: (i < 2).then_some(i),
            })
            .collect(),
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
    frequencies_of(modes.omega2.as_slice(), modes.rigid)
}

/// The natural frequencies ω (rad/s) of the modes of `ω²` `omega2` (ascending), the first
/// `rigid` ones exactly 0.
fn frequencies_of(omega2: &[f64], rigid: usize) -> Vec<f64> {
    omega2
        .iter()
        .enumerate()
        .map(|(i, &w2)| if i < rigid { 0.0 } else { w2.max(0.0).sqrt() })
        .collect()
}

/// The zeros of `siso`, undamped.
fn siso_zeros(siso: &Siso, tol: &Tolerances) -> Result<RootList, Error> {
    let n = siso.mass.nrows();
    let z = zeros(
        &siso.mass,
        &siso.stiffness,
        &siso.input,
        &siso.output,
        Dyn(n.saturating_sub(1)),
        tol,
    )?;
    Ok(RootList::from(&z))
}

/// The undamped poles and zeros of a transfer, what a locus draws: [`ModalTf::poles`] and
/// [`ModalTf::zeros`] (the same values, bit for bit) without the mode shapes the residues
/// need.
#[derive(Debug, Clone, PartialEq)]
pub struct PolesZeros {
    /// The flexible poles' natural frequencies (rad/s), ascending.
    pub poles: Vec<f64>,
    /// Zeros of the undamped system (rad/s).
    pub zeros: RootList,
}

impl PolesZeros {
    /// The poles and zeros of `siso`.
    pub fn new(siso: &Siso, tol: &Tolerances) -> Result<PolesZeros, Error> {
        let (omega2, rigid) = free_values(&siso.mass, &siso.stiffness, tol)?;
        let mut poles = frequencies_of(omega2.as_slice(), rigid);
        poles.drain(..rigid.min(poles.len()));
        Ok(PolesZeros {
            poles,
            zeros: siso_zeros(siso, tol)?,
        })
    }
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
        Ok(ModalTf {
            omega,
            residues,
            rigid: modes.rigid,
            zeta,
            rate: siso.rate,
            zeros: siso_zeros(siso, tol)?,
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

impl ArmModel {
    /// The transfer `tf` in modal form with damping ratio `zeta`.
    pub fn transfer(&self, tf: Tf, zeta: f64, tol: &Tolerances) -> Result<ModalTf, Error> {
        ModalTf::new(&Siso::new(&self.system, tf), zeta, tol)
    }

    /// The undamped poles and zeros of `tf` (those of [`ArmModel::transfer`], without the
    /// residues).
    pub fn poles_zeros(&self, tf: Tf, tol: &Tolerances) -> Result<PolesZeros, Error> {
        PolesZeros::new(&Siso::new(&self.system, tf), tol)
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

/// A model of any serial arm with what the analyses need: the chain system (every joint's
/// torque an input, every sensor an output) and names.
#[derive(Debug, Clone)]
pub struct ChainModel {
    /// Technique name.
    pub technique: String,
    /// Springs / modes / elements per link.
    pub per_link: usize,
    /// Joint model.
    pub joints: modelgen::JointModel,
    /// The configuration angles of joints 2, 3, …: (`theta2`, degrees), … (none on a
    /// one-link arm).
    pub angles_deg: Vec<(String, f64)>,
    /// Generalised coordinates.
    pub coordinates: Vec<String>,
    /// M, K, the joints' inputs, the sensors' outputs.
    pub chain: ChainSystem,
}

impl ChainModel {
    /// The transfer `t` in modal form with damping ratio `zeta`.
    pub fn transfer(&self, t: &Transfer, zeta: f64, tol: &Tolerances) -> Result<ModalTf, Error> {
        ModalTf::new(&Siso::of(&self.chain, t)?, zeta, tol)
    }

    /// The undamped poles and zeros of `t` (those of [`ChainModel::transfer`], without the
    /// residues).
    pub fn poles_zeros(&self, t: &Transfer, tol: &Tolerances) -> Result<PolesZeros, Error> {
        PolesZeros::new(&Siso::of(&self.chain, t)?, tol)
    }

    /// A short label: `fictitious 2/link, θ2 = 0°, θ3 = 0°` (as [`ArmModel::label`]; no
    /// angle on a one-link arm).
    pub fn label(&self) -> String {
        let mut s = format!(
            "{} {}/link{}",
            self.technique,
            self.per_link,
            match self.joints {
                modelgen::JointModel::Rigid => "",
                modelgen::JointModel::Flexible => ", flexible joints",
            }
        );
        for (name, deg) in &self.angles_deg {
            s += &format!(", {} = {}°", angle_symbol(name), fmt_deg(*deg));
        }
        s
    }
}

/// `θ2` for the runtime parameter `theta2` (any `thetaK`); other names unchanged.
pub fn angle_symbol(name: &str) -> String {
    match name.strip_prefix("theta") {
        Some(k) if !k.is_empty() && k.chars().all(|c| c.is_ascii_digit()) => format!("θ{k}"),
        _ => name.to_string(),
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
