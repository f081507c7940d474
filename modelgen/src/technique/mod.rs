//! The modelling techniques. Each turns a checked [`Arm`] into a [`SymbolicModel`]: the
//! matrices M, K, B, C of `M q̈ + K q = B u`, `y = C q` as polynomials in the runtime
//! parameters. Emitter and evaluator read only the [`SymbolicModel`].

pub mod assumed_modes;
pub mod chain;
pub mod deformable;
pub mod fictitious;
pub mod joints;
pub mod polynomial;

use crate::error::Error;
use crate::ir::{Arm, JointModel, Param, SensorKind, Technique};
use crate::symbolic::PolyMatrix;

/// One output of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// Sensor name.
    pub name: String,
    /// What it measures.
    pub kind: SensorKind,
}

/// The result of a derivation: what both back-ends read.
#[derive(Debug, Clone, PartialEq)]
pub struct SymbolicModel {
    /// Model (module) name.
    pub name: String,
    /// Arm name.
    pub arm: String,
    /// Spec file it was derived from.
    pub source: std::path::PathBuf,
    /// Technique and options.
    pub technique: Technique,
    /// Joint model.
    pub joints: JointModel,
    /// Generalised coordinates, in order.
    pub coordinates: Vec<String>,
    /// For each actuated joint, the index of its drive coordinate: the one its torque acts
    /// on, its encoder reads and the locked-joint cases lock (θk for rigid joints, the motor
    /// coordinate ψk for flexible ones).
    pub joint_coordinates: Vec<usize>,
    /// For each joint, the index of its link-side angle θk (the same as the drive coordinate
    /// for rigid joints).
    pub joint_angles: Vec<usize>,
    /// Inputs (joint torques), in order.
    pub inputs: Vec<String>,
    /// Outputs (sensors), in order.
    pub outputs: Vec<Output>,
    /// Runtime parameters (the arm's).
    pub params: Vec<Param>,
    /// The links' names, in order (naming the link lengths of [`crate::symbolic::Var::Length`]).
    pub link_names: Vec<String>,
    /// Mass matrix M (n × n, symmetric).
    pub mass: PolyMatrix,
    /// Stiffness matrix K (n × n, symmetric).
    pub stiffness: PolyMatrix,
    /// Input matrix B (n × inputs).
    pub input: PolyMatrix,
    /// Output matrix C (outputs × n): angles for encoders, the same row applied to q̇ for
    /// rate sensors.
    pub output: PolyMatrix,
}

impl SymbolicModel {
    /// Number of degrees of freedom.
    pub fn n_dof(&self) -> usize {
        self.coordinates.len()
    }
}

/// Derives the rigid-joint model of `arm` with `technique`; `name` is the model (module) name.
pub fn derive(arm: &Arm, name: &str, technique: Technique) -> Result<SymbolicModel, Error> {
    derive_with(arm, name, technique, JointModel::Rigid)
}

/// Derives the model of `arm` with `technique` and the joint model `joints`.
pub fn derive_with(
    arm: &Arm,
    name: &str,
    technique: Technique,
    joints: JointModel,
) -> Result<SymbolicModel, Error> {
    if joints == JointModel::Flexible {
        if let Some(j) = arm
            .joints
            .iter()
            .find(|j| j.gear_stiffness.is_none() && j.torquemeter_stiffness.is_none())
        {
            return Err(Error::Request(format!(
                "{}: flexible joints need a stiffness, and {} has neither gear_stiffness nor torquemeter_stiffness",
                arm.file.display(),
                j.name
            )));
        }
    }
    match technique {
        Technique::Fictitious { springs } => fictitious::derive(arm, name, springs, joints),
        Technique::AssumedModes {
            modes,
            skeleton,
            shapes,
        } => assumed_modes::derive_shapes(arm, name, modes, skeleton, shapes, joints),
        Technique::Polynomial {
            reduce,
            tip_curvature,
        } => polynomial::derive(arm, name, reduce, tip_curvature, joints),
    }
}
