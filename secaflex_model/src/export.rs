//! Export of a linear model for control design tools: the second-order matrices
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
//! [`crate::transfer::modal_damping`]: ratio ζ on every flexible mode, rigid modes undamped.
//!
//! Three writers: JSON ([`LinearModel::to_json`]), an Octave/MATLAB script
//! ([`LinearModel::to_m`]) and CSV tables ([`LinearModel::to_csv`]).

use std::fmt::Write as _;

use nalgebra::DMatrix;
use serde_json::{json, Value};

use modelgen::ir::SensorKind;

use crate::analysis::free_modes;
use crate::dynamic::DynamicModel;
use crate::roots::Tolerances;
use crate::transfer::{check_damping, generated_entry, modal_damping, ModelRequest, Source};
use crate::{build_time_param, default_arm, generated, Error, GeneratedModel, SPEC_NAME};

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
    /// The model `req` asks for from `src`, with modal damping ratio `zeta` (`0 ≤ ζ < 1`).
    /// A generated model serves the request unless it varies the geometry fixed at build time:
    /// the runtime evaluator on the same spec serves it then (the same matrices at the spec's
    /// values).
    pub fn from_request(
        src: &Source,
        req: &ModelRequest,
        zeta: f64,
        tol: &Tolerances,
    ) -> Result<LinearModel, Error> {
        let geometry = build_time_param(req.sets.iter().map(|(n, _)| n.as_str()));
        match src {
            Source::Generated if geometry.is_none() => {
                let entry = generated_entry(req.technique, req.joints).ok_or_else(|| {
                    Error::Request(
                        src.check_technique(req.technique, req.joints)
                            .err()
                            .unwrap_or_default(),
                    )
                })?;
                let mut p = generated::Params::default();
                for (name, v) in &req.sets {
                    if !p.set(name, *v) {
                        return Err(Error::Request(
                            src.check_param(name).err().unwrap_or_default(),
                        ));
                    }
                }
                if let Some(deg) = req.theta2_deg {
                    p.theta2 = deg.to_radians();
                }
                let mut m = Self::from_generated(entry, &p, zeta, tol)?;
                m.header.theta2_deg = req.theta2_deg.or(m.header.theta2_deg);
                Ok(m)
            }
            Source::Generated => Self::from_arm(&default_arm()?, SPEC_NAME, req, zeta, tol),
            Source::Spec(arm) => {
                Self::from_arm(arm, &arm.file.display().to_string(), req, zeta, tol)
            }
        }
    }

    fn from_arm(
        arm: &modelgen::Arm,
        spec: &str,
        req: &ModelRequest,
        zeta: f64,
        tol: &Tolerances,
    ) -> Result<LinearModel, Error> {
        let mut model = DynamicModel::new_with(arm, req.technique, req.joints)?;
        for (name, v) in &req.sets {
            model.params.set(name, *v)?;
        }
        if let Some(deg) = req.theta2_deg {
            model.params.set("theta2", deg.to_radians())?;
        }
        let mut m = Self::from_dynamic(&model, spec, zeta, tol)?;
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
            theta2_deg: model.params.get("theta2").map(f64::to_degrees),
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
            technique: entry.technique.to_string(),
            per_link: entry.per_link,
            variant: entry.variant.to_string(),
            skeleton: (entry.technique == "assumed-modes").then(|| entry.skeleton.to_string()),
            joints: entry.joints.to_string(),
            model: entry.name.to_string(),
            theta2_deg: Some(p.theta2.to_degrees()),
            damping: zeta,
            parameters,
            spec: SPEC_NAME.to_string(),
        };
        let coords = layout.coordinates.iter().map(|s| s.to_string()).collect();
        Self::new(header, coords, inputs, outputs, rates, mats, tol)
    }

    /// Checks the sizes and values of `[M, K, B, C]` and adds the modal damping of ratio
    /// `header.damping`.
    fn new(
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

    fn header_json(&self) -> Value {
        let h = &self.header;
        let params: serde_json::Map<String, Value> = h
            .parameters
            .iter()
            .map(|(n, v)| (n.clone(), json!(v)))
            .collect();
        json!({
            "technique": h.technique,
            "per_link": h.per_link,
            "variant": h.variant,
            "skeleton": h.skeleton,
            "joints": h.joints,
            "model": h.model,
            "theta2_deg": h.theta2_deg,
            "damping_ratio": h.damping,
            "spec": h.spec,
            "parameters": params,
        })
    }

    /// The JSON form: names, `M D K B C`, `state_space: {states, A, B, C, D}`, `header`;
    /// matrices as lists of rows.
    pub fn to_json(&self) -> Result<Value, Error> {
        let ss = self.state_space()?;
        Ok(json!({
            "coordinates": self.coordinates,
            "inputs": self.inputs,
            "outputs": self.outputs,
            "output_is_rate": self.output_is_rate,
            "M": rows(&self.mass),
            "D": rows(&self.damping),
            "K": rows(&self.stiffness),
            "B": rows(&self.input),
            "C": rows(&self.output),
            "state_space": {
                "states": ss.states,
                "A": rows(&ss.a),
                "B": rows(&ss.b),
                "C": rows(&ss.c),
                "D": rows(&ss.d),
            },
            "header": self.header_json(),
        }))
    }

    /// An Octave/MATLAB script: the names, the second-order matrices in the struct
    /// `second_order` (fields `M D K B C`), `A B C D`, and `sys = ss(A, B, C, D)` with the input,
    /// output and state names. Octave needs its `control` package (`pkg load control`, which
    /// MATLAB skips).
    pub fn to_m(&self) -> Result<String, Error> {
        let ss = self.state_space()?;
        let h = &self.header;
        let mut o = String::new();
        let _ = writeln!(o, "% {}", self.title());
        let _ = writeln!(o, "% Written by `secaflex export`. State x = [q; dq/dt]; outputs with output_is_rate true");
        let _ = writeln!(
            o,
            "% read dq/dt (second_order.C applies to dq/dt for them). Run it: `run file.m`."
        );
        o.push_str("if exist('OCTAVE_VERSION', 'builtin')\n  pkg load control\nend\n");
        let _ = writeln!(
            o,
            "header = struct('technique', {}, 'per_link', {}, 'variant', {}, 'skeleton', {}, ...",
            m_str(&h.technique),
            h.per_link,
            m_str(&h.variant),
            m_str(h.skeleton.as_deref().unwrap_or(""))
        );
        let _ = writeln!(
            o,
            "  'joints', {}, 'model', {}, 'theta2_deg', {}, 'damping_ratio', {}, 'spec', {});",
            m_str(&h.joints),
            m_str(&h.model),
            h.theta2_deg.map_or("[]".to_string(), num),
            num(h.damping),
            m_str(&h.spec)
        );
        o.push_str("parameters = {\n");
        for (n, v) in &h.parameters {
            let _ = writeln!(o, "  {}, {}", m_str(n), num(*v));
        }
        o.push_str("};\n");
        let _ = writeln!(o, "coordinates = {};", m_cell(&self.coordinates));
        let _ = writeln!(o, "inputs = {};", m_cell(&self.inputs));
        let _ = writeln!(o, "outputs = {};", m_cell(&self.outputs));
        let _ = writeln!(o, "states = {};", m_cell(&ss.states));
        let rate: Vec<&str> = self
            .output_is_rate
            .iter()
            .map(|&r| if r { "true" } else { "false" })
            .collect();
        let _ = writeln!(o, "output_is_rate = [{}];", rate.join(", "));
        for (name, m) in self.second_order() {
            o.push_str(&m_matrix(&format!("second_order.{name}"), m));
        }
        for (name, m) in [("A", &ss.a), ("B", &ss.b), ("C", &ss.c)] {
            o.push_str(&m_matrix(name, m));
        }
        let _ = writeln!(o, "D = zeros({}, {});", ss.d.nrows(), ss.d.ncols());
        o.push_str("sys = ss(A, B, C, D, 'InputName', inputs, 'OutputName', outputs, 'StateName', states);\n");
        Ok(o)
    }

    /// CSV tables, `(file name, contents)`: `M D K B C` and `A B C D` of the first-order form
    /// (`ss_A.csv` …), names in the header row and the first column; `header.csv` (key, value:
    /// the header, then the parameters).
    pub fn to_csv(&self) -> Result<Vec<(String, String)>, Error> {
        let ss = self.state_space()?;
        let q = &self.coordinates;
        let mut files = Vec::new();
        let so = [q, q, q, q, &self.outputs];
        let cols = [q, q, q, &self.inputs, q];
        for ((name, m), (r, c)) in self.second_order().into_iter().zip(so.iter().zip(cols)) {
            files.push((format!("{name}.csv"), csv_table(name, m, r, c)));
        }
        let (x, u, y) = (&ss.states, &self.inputs, &self.outputs);
        for (name, m, r, c) in [
            ("A", &ss.a, x, x),
            ("B", &ss.b, x, u),
            ("C", &ss.c, y, x),
            ("D", &ss.d, y, u),
        ] {
            files.push((format!("ss_{name}.csv"), csv_table(name, m, r, c)));
        }
        let h = &self.header;
        let mut t = String::from("key,value\n");
        let fields = [
            ("technique", h.technique.clone()),
            ("per_link", h.per_link.to_string()),
            ("variant", h.variant.clone()),
            ("skeleton", h.skeleton.clone().unwrap_or_default()),
            ("joints", h.joints.clone()),
            ("model", h.model.clone()),
            ("theta2_deg", h.theta2_deg.map(num).unwrap_or_default()),
            ("damping_ratio", num(h.damping)),
            ("spec", h.spec.clone()),
        ];
        for (k, v) in fields {
            let _ = writeln!(t, "{},{}", csv_cell(k), csv_cell(&v));
        }
        for (n, v) in &h.parameters {
            let _ = writeln!(t, "{},{}", csv_cell(n), num(*v));
        }
        let rate: Vec<String> = self
            .outputs
            .iter()
            .zip(&self.output_is_rate)
            .filter(|(_, &r)| r)
            .map(|(n, _)| n.clone())
            .collect();
        let _ = writeln!(t, "rate_outputs,{}", csv_cell(&rate.join(" ")));
        files.push(("header.csv".to_string(), t));
        Ok(files)
    }

    fn second_order(&self) -> [(&'static str, &DMatrix<f64>); 5] {
        [
            ("M", &self.mass),
            ("D", &self.damping),
            ("K", &self.stiffness),
            ("B", &self.input),
            ("C", &self.output),
        ]
    }

    /// One line: technique, size, joints, configuration, damping, spec.
    pub fn title(&self) -> String {
        let h = &self.header;
        let theta = h
            .theta2_deg
            .map(|d| format!(", theta2 = {} deg", num(d)))
            .unwrap_or_default();
        format!(
            "{} model ({} per link{}), {} joints{theta}, damping ratio {}, {} DOF, from {}",
            h.technique,
            h.per_link,
            if h.variant.is_empty() {
                String::new()
            } else {
                format!(", {}", h.variant)
            },
            h.joints,
            num(h.damping),
            self.coordinates.len(),
            h.spec
        )
    }
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// The shortest decimal that reads back as `v` (exponent form for very small or large values).
fn num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".to_string()
    } else if (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn m_str(s: &str) -> String {
    format!("'{}'", s.replace('\'', "''"))
}

fn m_cell(names: &[String]) -> String {
    let items: Vec<String> = names.iter().map(|n| m_str(n)).collect();
    format!("{{{}}}", items.join(", "))
}

fn m_matrix(name: &str, m: &DMatrix<f64>) -> String {
    if m.is_empty() {
        return format!("{name} = zeros({}, {});\n", m.nrows(), m.ncols());
    }
    let mut o = format!("{name} = [\n");
    for r in m.row_iter() {
        let cells: Vec<String> = r.iter().map(|&v| num(v)).collect();
        let _ = writeln!(o, "  {}", cells.join(" "));
    }
    o.push_str("];\n");
    o
}

fn csv_cell(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn csv_table(name: &str, m: &DMatrix<f64>, rows: &[String], cols: &[String]) -> String {
    let mut o = csv_cell(name);
    for c in cols {
        o.push(',');
        o.push_str(&csv_cell(c));
    }
    o.push('\n');
    for (r, label) in m.row_iter().zip(rows) {
        o.push_str(&csv_cell(label));
        for &v in r.iter() {
            o.push(',');
            o.push_str(&num(v));
        }
        o.push('\n');
    }
    o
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
        // Round trip of the numbers the writers print.
        for v in [1.0 / 3.0, -2.5e-7, 6.02e23, 0.0, 1e-4, 123.456] {
            assert_eq!(num(v).parse::<f64>().unwrap(), v);
        }
    }
}
