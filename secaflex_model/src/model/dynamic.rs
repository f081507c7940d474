//! The dynamic path: any spec file, any technique option, evaluated at runtime into `DMatrix`
//! and analysed with the same algorithms on `Dyn` dimensions.

use nalgebra::{DVector, Dyn};

use modelgen::ir::SensorKind;
use modelgen::{Arm, JointModel, Matrices, ParamValues, SymbolicModel, Technique};

use crate::analysis::chain::{joint_of, ChainOutput, ChainSheet, ChainSystem};
use crate::analysis::datasheet::{Report, TwoJointSystem};
use crate::analysis::roots::Tolerances;
use crate::model::datasheet_rows;
use crate::Error;

/// From this many flexible coordinates on (a count per link times the links), the evaluator
/// derives a request's model at its parameter values ([`modelgen::derive_at`]: every entry
/// one constant, the mass matrix O(n²) flops) instead of symbolically: the expansion of the
/// symbolic mass matrix grows as n² entries of O(n)–O(n²) terms each and is what dominates
/// a data sheet at 100 DOF. Below it (every golden figure, the calibrated spec), the symbolic
/// derivation serves, whose rounding those files record.
pub const NUMERIC_FROM: usize = 40;

/// A model derived at runtime from a spec.
#[derive(Debug, Clone)]
pub struct DynamicModel {
    /// The derivation: symbolic, or at given values (see [`DynamicModel::at`]).
    pub model: SymbolicModel,
    /// Current parameter values (spec defaults until changed).
    pub params: ParamValues,
}

impl DynamicModel {
    /// Derives `technique` for `arm`, rigid joints.
    pub fn new(arm: &Arm, technique: Technique) -> Result<Self, Error> {
        Self::new_with(arm, technique, JointModel::Rigid)
    }

    /// Derives `technique` for `arm` with the joint model `joints`, symbolically (any
    /// parameter values; what [`modelgen::CompiledModel`] compiles).
    pub fn new_with(arm: &Arm, technique: Technique, joints: JointModel) -> Result<Self, Error> {
        let model = modelgen::derive_with(arm, "dynamic", technique, joints)?;
        let params = model.default_params();
        Ok(DynamicModel { model, params })
    }

    /// The model of `technique` and `joints` for `arm` at the values `params`, derived the
    /// way its size calls for: the one choice between the symbolic derivation and the
    /// derivation at given values ([`NUMERIC_FROM`], [`modelgen::derive_at`]). A model
    /// derived at the values serves only them ([`DynamicModel::serves`]; at other values its
    /// matrices are NaN, which every analysis refuses).
    pub fn at(
        arm: &Arm,
        technique: Technique,
        joints: JointModel,
        params: &ParamValues,
    ) -> Result<Self, Error> {
        let model = if technique.per_link() * arm.links.len() < NUMERIC_FROM {
            modelgen::derive_with(arm, "dynamic", technique, joints)?
        } else {
            modelgen::derive_at(arm, "dynamic", technique, joints, params.as_slice())?
        };
        Ok(DynamicModel {
            model,
            params: params.clone(),
        })
    }

    /// True if the model holds at the values `params` (see [`modelgen::SymbolicModel::serves`]).
    pub fn serves(&self, params: &ParamValues) -> bool {
        self.model.serves(params.as_slice())
    }

    /// M, K, B, C at `params`.
    pub fn evaluate(&self, params: &ParamValues) -> Matrices {
        self.model.evaluate(params)
    }

    /// M, K, B, C at the current parameters.
    pub fn matrices(&self) -> Matrices {
        self.evaluate(&self.params)
    }

    /// The two-joint system of the data sheet.
    pub fn system(&self) -> Result<TwoJointSystem<Dyn>, Error> {
        self.system_with(&self.params)
    }

    /// The two-joint system at parameter values `params` (of this model).
    pub fn system_with(&self, params: &ParamValues) -> Result<TwoJointSystem<Dyn>, Error> {
        self.system_of(self.evaluate(params))
    }

    /// The two-joint system of this model's matrices `mats` (evaluated at some parameters, e.g.
    /// by a [`modelgen::CompiledModel`] of it).
    pub fn system_of(&self, mats: Matrices) -> Result<TwoJointSystem<Dyn>, Error> {
        let rows = datasheet_rows(&self.sensors(), self.model.joint_coordinates.len())?;
        let col = |j: usize| -> DVector<f64> { mats.input.column(j).into_owned() };
        let row = |r: usize| -> DVector<f64> { mats.output.row(r).transpose() };
        let jc = &self.model.joint_coordinates;
        Ok(TwoJointSystem {
            inputs: [col(0), col(1)],
            outputs: [row(rows[0]), row(rows[1]), row(rows[2])],
            joints: [jc[0], jc[1]],
            angles: [self.model.joint_angles[0], self.model.joint_angles[1]],
            mass: mats.mass,
            stiffness: mats.stiffness,
        })
    }

    /// The sensor kind and joint or link index of each output, as the generated models'
    /// `OUTPUT_SENSORS` list them.
    pub fn sensors(&self) -> Vec<(&'static str, usize)> {
        self.model
            .outputs
            .iter()
            .map(|o| sensor_index(o.kind))
            .collect()
    }

    /// The chain system (any number of joints, every sensor an output) at parameter values
    /// `params` (of this model).
    pub fn chain_with(&self, params: &ParamValues) -> ChainSystem {
        self.chain_of(self.evaluate(params))
    }

    /// The chain system of this model's matrices `mats` (see [`DynamicModel::system_of`]).
    pub fn chain_of(&self, mats: Matrices) -> ChainSystem {
        let outputs = self
            .model
            .outputs
            .iter()
            .enumerate()
            .map(|(r, o)| ChainOutput {
                name: o.name.clone(),
                row: mats.output.row(r).transpose(),
                rate: o.kind.is_rate(),
                joint: sensor_joint(o.kind),
            })
            .collect();
        ChainSystem {
            joint_names: self
                .model
                .inputs
                .iter()
                .map(|i| joint_of(i).to_string())
                .collect(),
            inputs: (0..mats.input.ncols())
                .map(|j| mats.input.column(j).into_owned())
                .collect(),
            joints: self.model.joint_coordinates.clone(),
            angles: self.model.joint_angles.clone(),
            outputs,
            mass: mats.mass,
            stiffness: mats.stiffness,
        }
    }

    /// The data sheet on dynamic matrices.
    pub fn report(&self, tol: &Tolerances) -> Result<Report, Error> {
        self.report_with(&self.params, tol)
    }

    /// The data sheet at parameter values `params` (of this model), e.g. for a fit that
    /// evaluates many points without copying the derivation.
    pub fn report_with(&self, params: &ParamValues, tol: &Tolerances) -> Result<Report, Error> {
        self.report_of(self.evaluate(params), params, tol)
    }

    /// The data sheet of this model's matrices `mats`, evaluated at `params` (see
    /// [`DynamicModel::system_of`]).
    pub fn report_of(
        &self,
        mats: Matrices,
        params: &ParamValues,
        tol: &Tolerances,
    ) -> Result<Report, Error> {
        let sys = self.system_of(mats)?;
        let n = sys.mass.nrows();
        if n < 3 {
            return Err(Error::Request(format!(
                "a data sheet needs at least 3 degrees of freedom, the model has {n}"
            )));
        }
        let ds = sys.datasheet(Dyn(n - 1), Dyn(n - 2), tol)?;
        let theta2 = crate::degrees(params.get("theta2").unwrap_or(0.0));
        let per_link = self.model.technique.per_link();
        Ok(self.dress(ds.report(self.model.technique.name(), per_link, theta2, n)))
    }

    /// The data sheet at the current parameters from the general sheet `chain` of the same
    /// model and parameters ([`Report::from_chain`]: every problem solved once), the paper's
    /// sets reading the outputs `outputs` (θ1, θ2, the tip rate).
    pub fn report_from_chain(
        &self,
        chain: &ChainSheet,
        outputs: &[String; 3],
    ) -> Result<Report, Error> {
        let n = chain.n_dof;
        if n < 3 {
            return Err(Error::Request(format!(
                "a data sheet needs at least 3 degrees of freedom, the model has {n}"
            )));
        }
        let theta2 = crate::degrees(self.params.get("theta2").unwrap_or(0.0));
        let t = self.model.technique;
        let r = Report::from_chain(chain, outputs, t.name(), t.per_link(), theta2).ok_or_else(
            || Error::Request("internal: the sheet lacks a set of the paper's".into()),
        )?;
        Ok(self.dress(r))
    }

    /// A report of this model with its joint model and technique options.
    fn dress(&self, mut r: Report) -> Report {
        r.joints = self.model.joints;
        if matches!(self.model.technique, Technique::AssumedModes { .. }) {
            r.skeleton = Some(self.model.technique.skeleton());
        }
        let t = self.model.technique;
        r.set_options(t.shapes(), t.reduction(), t.tip_curvature());
        r
    }
}

/// The joint a sensor reads (encoders, tachometers, torquemeters): with that joint locked the
/// sensor is left out of the data sheet.
pub fn sensor_joint(kind: SensorKind) -> Option<usize> {
    match kind {
        SensorKind::Encoder { joint }
        | SensorKind::Tachometer { joint }
        | SensorKind::Torquemeter { joint } => Some(joint),
        SensorKind::Gyrometer { .. } | SensorKind::TipPosition { .. } => None,
    }
}

/// A sensor's kind and the index of its joint or link, as `OUTPUT_SENSORS` spells them.
pub fn sensor_index(kind: SensorKind) -> (&'static str, usize) {
    match kind {
        SensorKind::Encoder { joint } => ("encoder", joint),
        SensorKind::Tachometer { joint } => ("tachometer", joint),
        SensorKind::Gyrometer { link } => ("gyrometer", link),
        SensorKind::Torquemeter { joint } => ("torquemeter", joint),
        SensorKind::TipPosition { link } => ("tip_position", link),
    }
}
