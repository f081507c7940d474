//! A served model as a linear model for control design tools: the second-order matrices
//! `M q̈ + D q̇ + K q = B u`, `y = C q` (rate sensors: `y = C q̇`) with the names of the
//! coordinates, inputs and outputs, and the first-order form with state `x = [q, q̇]`:
//!
//! ```text
//! A = [ 0       I      ]    B = [ 0     ]    C = [ C_pos  C_rate ]    D = 0
//!     [ −M⁻¹K  −M⁻¹D   ]        [ M⁻¹B  ]
//! ```
//!
//! where each output row of `C` goes into `C_pos` (position sensors: encoders, torquemeters,
//! tip positions) or `C_rate` (tachometers, gyrometers). `D` is the modal damping of
//! [`crate::analysis::transfer::modal_damping`]: ratio ζ on every flexible mode, rigid modes
//! undamped. The writers (JSON, Octave/MATLAB, CSV) are in [`crate::render::export`].

use modelgen_rt::meta::Technique;
use nalgebra::DMatrix;

use modelgen::ir::SensorKind;

use super::dynamic::DynamicModel;
use super::{generated_params, GeneratedModel, ModelRequest, Path, Served};
use crate::analysis::free_modes;
use crate::analysis::roots::Tolerances;
use crate::analysis::transfer::{check_damping, modal_damping};
use crate::{default_arm, generated, Error, SPEC_NAME};

/// What a linear model is: technique, configuration, parameters, spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// Technique name.
    pub technique: String,
    /// Springs / modes / elements per link.
    pub per_link: usize,
    /// Technique variant (`""`, the polynomial reduction, `loaded` shapes …).
    pub variant: String,
    /// Skeleton of the assumed-modes technique (`None` for the others).
    pub skeleton: Option<String>,
    /// Joint model: `rigid` or `flexible`.
    pub joints: String,
    /// The generated model's module name, or `dynamic` for a model evaluated at runtime.
    pub model: String,
    /// Configuration angle θ2, degrees (`None` for an arm without a second joint).
    pub theta2_deg: Option<f64>,
    /// Modal damping ratio ζ of the flexible modes.
    pub damping: f64,
    /// Every parameter and its value, SI units (rad for angles).
    pub parameters: Vec<(String, f64)>,
    /// The spec the model comes from.
    pub spec: String,
}

/// A linear model with named coordinates, inputs and outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    /// What the model is.
    pub header: Header,
    /// Generalised coordinates `q`, in order.
    pub coordinates: Vec<String>,
    /// Inputs `u` (joint torques `<joint>.torque`), in order.
    pub inputs: Vec<String>,
    /// Outputs `y` (the spec's sensor names), in order.
    pub outputs: Vec<String>,
    /// For each output, true when its row of `C` applies to `q̇`.
    pub output_is_rate: Vec<bool>,
    /// Mass matrix M.
    pub mass: DMatrix<f64>,
    /// Damping matrix D (modal, ratio [`Header::damping`]).
    pub damping: DMatrix<f64>,
    /// Stiffness matrix K.
    pub stiffness: DMatrix<f64>,
    /// Input matrix B.
    pub input: DMatrix<f64>,
    /// Output matrix C (on `q`, or on `q̇` for rate outputs).
    pub output: DMatrix<f64>,
}

/// The first-order form `ẋ = A x + B u`, `y = C x + D u`, `x = [q, q̇]`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// State names: the coordinates, then their rates `d(q)/dt`.
    pub states: Vec<String>,
    /// A (2n × 2n).
    pub a: DMatrix<f64>,
    /// B (2n × inputs).
    pub b: DMatrix<f64>,
    /// C (outputs × 2n).
    pub c: DMatrix<f64>,
    /// D (outputs × inputs), zero.
    pub d: DMatrix<f64>,
}

/// A sensor kind as the generated models list it (`OUTPUT_SENSORS`).
fn sensor_key(kind: SensorKind) -> (&'static str, usize) {
    match kind {
        SensorKind::Encoder { joint } => ("encoder", joint),
        SensorKind::Tachometer { joint } => ("tachometer", joint),
        SensorKind::Gyrometer { link } => ("gyrometer", link),
        SensorKind::Torquemeter { joint } => ("torquemeter", joint),
        SensorKind::TipPosition { link } => ("tip_position", link),
    }
}

impl LinearModel {
    /// The model `served` serves for `req` (see [`super::select`]), with modal damping ratio
    /// `zeta` (`0 ≤ ζ < 1`).
    pub fn of(
        served: &Served,
        req: &ModelRequest,
        zeta: f64,
        tol: &Tolerances,
    ) -> Result<LinearModel, Error> {
        let mut m = match &served.path {
            Path::Generated(entry) => {
                Self::from_generated(entry, &generated_params(req)?, zeta, tol)?
            }
            Path::Evaluated(arm) => Served::with_dynamic(arm, req, |model| {
                Self::from_dynamic(model, &arm.file.display().to_string(), zeta, tol)
            })?,
        };
        m.header.theta2_deg = req.theta2_deg.or(m.header.theta2_deg);
        Ok(m)
    }

    /// The runtime-evaluated `model` at its current parameters; `spec` names its spec.
    pub fn from_dynamic(
        model: &DynamicModel,
        spec: &str,
        zeta: f64,
        tol: &Tolerances,
    ) -> Result<LinearModel, Error> {
        let sym = &model.model;
        let mats = model.matrices();
        let technique = sym.technique;
        let header = Header {
            technique: technique.name().to_string(),
            per_link: technique.per_link(),
            variant: technique.variant().to_string(),
            skeleton: matches!(technique, modelgen::Technique::AssumedModes { .. })
                .then(|| technique.skeleton().name().to_string()),
            joints: sym.joints.name().to_string(),
            model: "dynamic".to_string(),
            theta2_deg: model.params.get("theta2").map(crate::degrees),
            damping: zeta,
            parameters: model
                .params
                .names()
                .iter()
                .cloned()
                .zip(model.params.as_slice().iter().copied())
                .collect(),
            spec: spec.to_string(),
        };
        Self::new(
            header,
            sym.coordinates.clone(),
            sym.inputs.clone(),
            sym.outputs.iter().map(|o| o.name.clone()).collect(),
            sym.outputs.iter().map(|o| o.kind.is_rate()).collect(),
            [mats.mass, mats.stiffness, mats.input, mats.output],
            tol,
        )
    }

    /// The generated model `entry` at parameters `p`. Its inputs and outputs are named after
    /// the joints and sensors of the spec it was generated from.
    pub fn from_generated(
        entry: &GeneratedModel,
        p: &generated::Params,
        zeta: f64,
        tol: &Tolerances,
    ) -> Result<LinearModel, Error> {
        let missing = || Error::Request(format!("model {} is not registered", entry.name));
        let mats = generated::matrices_dyn(entry.name, p).ok_or_else(missing)?;
        let layout = generated::layout(entry.name).ok_or_else(missing)?;
        let arm = default_arm()?;
        let mut outputs = Vec::new();
        let mut rates = Vec::new();
        for &(kind, index) in layout.sensors {
            let s = arm
                .sensors
                .iter()
                .find(|s| sensor_key(s.kind) == (kind, index))
                .ok_or_else(|| {
                    Error::Request(format!(
                        "model {}: no {kind} sensor {index} in {SPEC_NAME}",
                        entry.name
                    ))
                })?;
            outputs.push(s.name.clone());
            rates.push(s.kind.is_rate());
        }
        let inputs = arm
            .joints
            .iter()
            .take(layout.joints.len())
            .map(|j| format!("{}.torque", j.name))
            .collect();
        let parameters = generated::Params::NAMES
            .iter()
            .map(|n| (n.to_string(), p.get(n).unwrap_or(f64::NAN)))
            .chain(
                generated::BUILD_TIME
                    .iter()
                    .map(|(n, v)| (n.to_string(), *v)),
            )
            .collect();
        let header = Header {
            technique: entry.technique.name().to_string(),
            per_link: entry.per_link,
            variant: entry.variant().to_string(),
            skeleton: (entry.technique == Technique::AssumedModes)
                .then(|| entry.skeleton.name().to_string()),
            joints: entry.joints.name().to_string(),
            model: entry.name.to_string(),
            theta2_deg: Some(crate::degrees(p.theta2)),
            damping: zeta,
            parameters,
            spec: SPEC_NAME.to_string(),
        };
        let coords = layout.coordinates.iter().map(|s| s.to_string()).collect();
        Self::new(header, coords, inputs, outputs, rates, mats, tol)
    }

    /// Checks the sizes and values of `[M, K, B, C]` and adds the modal damping of ratio
    /// `header.damping`.
    pub(crate) fn new(
        header: Header,
        coordinates: Vec<String>,
        inputs: Vec<String>,
        outputs: Vec<String>,
        output_is_rate: Vec<bool>,
        [mass, stiffness, input, output]: [DMatrix<f64>; 4],
        tol: &Tolerances,
    ) -> Result<LinearModel, Error> {
        let zeta = check_damping(header.damping).map_err(Error::Request)?;
        let n = coordinates.len();
        let shapes = [
            ("M", &mass, (n, n)),
            ("K", &stiffness, (n, n)),
            ("B", &input, (n, inputs.len())),
            ("C", &output, (outputs.len(), n)),
        ];
        for (name, m, shape) in shapes {
            if m.shape() != shape {
                return Err(Error::Request(format!(
                    "{name} is {}×{}, the model's names make it {}×{}",
                    m.nrows(),
                    m.ncols(),
                    shape.0,
                    shape.1
                )));
            }
            if let Some(v) = m.iter().find(|v| !v.is_finite()) {
                return Err(Error::Request(format!(
                    "{name} has a non-finite entry ({v}) at these parameters"
                )));
            }
        }
        let modes = free_modes(&mass, &stiffness, tol)?;
        let damping = modal_damping(&mass, &modes, zeta);
        Ok(LinearModel {
            header,
            coordinates,
            inputs,
            outputs,
            output_is_rate,
            mass,
            damping,
            stiffness,
            input,
            output,
        })
    }

    /// The first-order form (needs a positive definite M).
    pub fn state_space(&self) -> Result<StateSpace, Error> {
        let n = self.coordinates.len();
        let (nu, ny) = (self.inputs.len(), self.outputs.len());
        let chol = self.mass.clone().cholesky().ok_or_else(|| {
            Error::Request("the mass matrix is not positive definite at these parameters".into())
        })?;
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n))
            .copy_from(&-chol.solve(&self.stiffness));
        a.view_mut((n, n), (n, n))
            .copy_from(&-chol.solve(&self.damping));
        let mut b = DMatrix::zeros(2 * n, nu);
        b.view_mut((n, 0), (n, nu))
            .copy_from(&chol.solve(&self.input));
        let mut c = DMatrix::zeros(ny, 2 * n);
        for (r, &rate) in self.output_is_rate.iter().enumerate() {
            let col = if rate { n } else { 0 };
            c.view_mut((r, col), (1, n)).copy_from(&self.output.row(r));
        }
        let states = self
            .coordinates
            .iter()
            .cloned()
            .chain(self.coordinates.iter().map(|q| format!("d({q})/dt")))
            .collect();
        Ok(StateSpace {
            states,
            a,
            b,
            c,
            d: DMatrix::zeros(ny, nu),
        })
    }

    /// `M D K B C` with their names.
    pub fn second_order(&self) -> [(&'static str, &DMatrix<f64>); 5] {
        [
            ("M", &self.mass),
            ("D", &self.damping),
            ("K", &self.stiffness),
            ("B", &self.input),
            ("C", &self.output),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A two-mass chain (m1 = 1, m2 = 2, spring k = 6 between them, force on mass 1, encoder
    /// on mass 2 and a tachometer on mass 1), undamped: the first-order form written out by
    /// hand from M⁻¹ = diag(1, 1/2).
    #[test]
    fn state_space_of_a_two_mass_chain() {
        let header = Header {
            technique: "test".into(),
            per_link: 1,
            variant: String::new(),
            skeleton: None,
            joints: "rigid".into(),
            model: "dynamic".into(),
            theta2_deg: None,
            damping: 0.0,
            parameters: vec![],
            spec: "none".into(),
        };
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 2.0]);
        let k = DMatrix::from_row_slice(2, 2, &[6.0, -6.0, -6.0, 6.0]);
        let b = DMatrix::from_row_slice(2, 1, &[1.0, 0.0]);
        let c = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1.0, 0.0]);
        let lm = LinearModel::new(
            header,
            vec!["x1".into(), "x2".into()],
            vec!["f".into()],
            vec!["pos2".into(), "vel1".into()],
            vec![false, true],
            [m, k, b, c],
            &Tolerances::default(),
        )
        .unwrap();
        let ss = lm.state_space().unwrap();
        #[rustfmt::skip]
        let a = DMatrix::from_row_slice(4, 4, &[
            0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
            -6.0, 6.0, 0.0, 0.0,
            3.0, -3.0, 0.0, 0.0,
        ]);
        assert!((&ss.a - a).amax() < 1e-12, "{}", ss.a);
        assert_eq!(ss.b, DMatrix::from_row_slice(4, 1, &[0.0, 0.0, 1.0, 0.0]));
        #[rustfmt::skip]
        let c = DMatrix::from_row_slice(2, 4, &[
            0.0, 1.0, 0.0, 0.0,
            0.0, 0.0, 1.0, 0.0,
        ]);
        assert_eq!(ss.c, c);
        assert_eq!(ss.states[3], "d(x2)/dt");
        assert!(lm.damping.amax() == 0.0);
    }
}
