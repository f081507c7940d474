//! The dynamic back-end: the same matrices as the generated code, as `DMatrix`, for any spec
//! file at runtime.

use std::sync::Arc;

use nalgebra::DMatrix;

use crate::error::Error;
use crate::ir::{Bound, Param, ParamKind};
use crate::symbolic::{PolyMatrix, Trig};
use crate::technique::SymbolicModel;

/// Values of the runtime parameters of a model, by name.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamValues {
    /// Shared between copies: a fit copies the values once per residual.
    names: Arc<[String]>,
    values: Vec<f64>,
    /// The rule and kind of each parameter, as the checker recorded them.
    rules: Arc<[(Bound, ParamKind)]>,
}

impl ParamValues {
    /// The spec's defaults.
    pub fn defaults(params: &[Param]) -> Self {
        ParamValues {
            names: params.iter().map(|p| p.name.clone()).collect(),
            values: params.iter().map(|p| p.default).collect(),
            rules: params.iter().map(|p| (p.bound, p.kind)).collect(),
        }
    }

    /// Sets a parameter by its dotted name; a value outside the parameter's bound (the rule
    /// its spec value passed) is refused with the spec's wording.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), Error> {
        match self.names.iter().position(|n| n == name) {
            Some(i) => {
                let (bound, kind) = self.rules[i];
                let field = name.rsplit('.').next().unwrap_or(name);
                bound
                    .check(field, kind.unit(), value)
                    .map_err(|(m, _)| Error::Request(format!("parameter {name}: {m}")))?;
                self.values[i] = value;
                Ok(())
            }
            None => Err(Error::Request(format!(
                "unknown parameter {name:?}; parameters are: {}",
                self.names.join(", ")
            ))),
        }
    }

    /// The value of a parameter by its dotted name.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.values[i])
    }

    /// Values in declaration order.
    pub fn as_slice(&self) -> &[f64] {
        &self.values
    }

    /// Names in declaration order.
    pub fn names(&self) -> &[String] {
        &self.names
    }
}

/// M, K, B, C evaluated at given parameter values.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrices {
    /// Mass matrix.
    pub mass: DMatrix<f64>,
    /// Stiffness matrix.
    pub stiffness: DMatrix<f64>,
    /// Input matrix.
    pub input: DMatrix<f64>,
    /// Output matrix.
    pub output: DMatrix<f64>,
}

/// Evaluates a polynomial matrix.
pub fn eval_matrix(m: &PolyMatrix, x: &[f64]) -> DMatrix<f64> {
    eval_matrix_with(m, x, &Trig::new(x))
}

/// [`eval_matrix`] with the trigonometric values of `x` computed once (the same numbers).
fn eval_matrix_with(m: &PolyMatrix, x: &[f64], trig: &Trig) -> DMatrix<f64> {
    DMatrix::from_fn(m.rows, m.cols, |i, j| m.get(i, j).eval_with(x, Some(trig)))
}

impl SymbolicModel {
    /// Evaluates M, K, B, C. A model derived at other values ([`crate::derive_at`]) gives
    /// matrices of NaN, which every analysis refuses, rather than the values it holds.
    pub fn evaluate(&self, p: &ParamValues) -> Matrices {
        let x = p.as_slice();
        let trig = Trig::new(x);
        let mut m = Matrices {
            mass: eval_matrix_with(&self.mass, x, &trig),
            stiffness: eval_matrix_with(&self.stiffness, x, &trig),
            input: eval_matrix_with(&self.input, x, &trig),
            output: eval_matrix_with(&self.output, x, &trig),
        };
        if !self.serves(x) {
            for a in [&mut m.mass, &mut m.stiffness, &mut m.input, &mut m.output] {
                a.fill(f64::NAN);
            }
        }
        m
    }

    /// True if the model holds at the parameter values `x`: any values for the symbolic
    /// model, only those it was derived at for one of [`crate::derive_at`].
    pub fn serves(&self, x: &[f64]) -> bool {
        self.at.as_ref().is_none_or(|at| at.as_slice() == x)
    }

    /// The spec's default parameter values.
    pub fn default_params(&self) -> ParamValues {
        ParamValues::defaults(&self.params)
    }
}
