//! The modelling techniques. Each turns a checked [`Arm`] into a [`SymbolicModel`]: the
//! matrices M, K, B, C of `M q̈ + K q = B u`, `y = C q` as polynomials in the runtime
//! parameters. Emitter and evaluator read only the [`SymbolicModel`].

pub mod chain;
pub mod fictitious;

use crate::error::Error;
use crate::ir::{Arm, Param, SensorKind, Technique};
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
    /// Generalised coordinates, in order.
    pub coordinates: Vec<String>,
    /// For each actuated joint, the index of its coordinate (the one locked in the
    /// locked-joint cases, and on which its torque acts).
    pub joint_coordinates: Vec<usize>,
    /// Inputs (joint torques), in order.
    pub inputs: Vec<String>,
    /// Outputs (sensors), in order.
    pub outputs: Vec<Output>,
    /// Runtime parameters (the arm's).
    pub params: Vec<Param>,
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

/// Derives the model of `arm` with `technique`; `name` is the model (module) name.
pub fn derive(arm: &Arm, name: &str, technique: Technique) -> Result<SymbolicModel, Error> {
    match technique {
        Technique::Fictitious { springs } => fictitious::derive(arm, name, springs),
    }
}
