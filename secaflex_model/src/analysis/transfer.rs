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

use crate::analysis::datasheet::{RootList, TwoJointSystem};
use crate::analysis::roots::Tolerances;
use crate::analysis::{delete, delete_vec, free_modes, zeros, FreeModes};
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
