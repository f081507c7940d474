//! The calibration's fixed-size path: the fictitious-joints models of the spec generated with
//! the geometry at runtime (`secaflex_model/build.rs`, [`models`]), so that a fit that moves a
//! yoke length or a body position still assembles M, K, B, C in generated code and analyses
//! them on the condensed fixed-size path of [`crate::model::condensed`] (no heap until the
//! report), instead of evaluating the symbolic model into `DMatrix` and analysing that.
//!
//! [`FixedPath::serving`] is the one place that decides: a generated calibration model serves
//! a fit when it is the fit's technique and joint model, has the fit's runtime parameters
//! (the same names, every one settable), and gives the runtime evaluator's matrices at the
//! spec's values and at the corners of the free groups' bounds in every configuration the
//! targets use (to 1e-12 of each matrix's largest entry: the same polynomials, as when the
//! calibrated spec is the physical one with other values). Anything else (another spec's
//! arm, flexible joints, another count of springs, a parameter the generated code does not
//! have) keeps the runtime evaluator, which serves any spec.

use std::sync::Arc;

use nalgebra::DMatrix;

use modelgen::{CompiledModel, JointModel, Matrices, ParamValues, Technique};

use crate::analysis::datasheet::Report;
use crate::analysis::roots::Tolerances;
use crate::model::fixed::FixedDef;
use crate::model::generated::{ChainVisitor, GeneratedParams};
use crate::Error;

/// The calibration's generated models (see the module's description): a `Params` with every
/// runtime parameter of the spec, geometry included, and one module per fictitious-joints
/// model with rigid joints, registered as `register_chain_models` does (`MODELS`, `defs`,
/// `visit_models`).
#[allow(clippy::all, clippy::pedantic, missing_docs)]
pub mod models {
    macro_rules! register_calibration_models {
        ($($models:tt)*) => { register_chain_models! { "calibration."; $($models)* } };
    }
    include!(concat!(env!("OUT_DIR"), "/calibration_models.rs"));
}

pub use models::Params;

/// The data sheet of one generated model at a parameter set.
type ReportFn = dyn Fn(&Params, &Tolerances) -> Result<Report, Error> + Send + Sync;
/// The matrices of one generated model at a parameter set, as the evaluator gives them.
type MatricesFn = dyn Fn(&Params) -> Matrices + Send + Sync;

/// A generated calibration model serving a fit: its data sheet and matrices at any values, and
/// the spec's values of every parameter (what a fit's values are set on).
#[derive(Clone)]
pub struct FixedPath {
    /// The model's name (`fictitious2`).
    pub name: &'static str,
    report: Arc<ReportFn>,
    matrices: Arc<MatricesFn>,
    /// Every runtime parameter at the fitted spec's values.
    pub base: Params,
}

impl std::fmt::Debug for FixedPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FixedPath")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}

/// Finds the generated calibration model of a technique and builds its [`FixedPath`].
struct Find {
    technique: Technique,
    joints: JointModel,
    out: Option<FixedPath>,
}

impl ChainVisitor<Params> for Find {
    crate::fixed_size_fn! {
        fn visit[
            const N: usize,
            const N1: usize,
            const N2: usize,
            const NU: usize,
            const NY: usize,
            const NF: usize,
        ](
            &mut self,
            def: &FixedDef<N, NU, NY, NF, Params>,
        ) {
            let t = self.technique;
            let m = &def.meta;
            let same = m.technique == t.kind()
                && m.per_link == t.per_link()
                && m.skeleton == t.skeleton()
                && m.joints == self.joints;
            if self.out.is_some() || !same {
                return;
            }
            let d = *def;
            let report = move |p: &Params, tol: &Tolerances| -> Result<Report, Error> {
                let model = d.model(p);
                let ds = model.datasheet_with::<N1, N2, NF>(d.structure().as_ref(), tol)?;
                let theta2 = crate::degrees(p.param("theta2").unwrap_or(0.0));
                let mut r = ds.report(d.meta.technique.name(), d.meta.per_link, theta2, N);
                r.joints = d.meta.joints;
                r.set_options(d.meta.shapes, d.meta.reduction, d.meta.tip_curvature);
                Ok(r)
            };
            let matrices = move |p: &Params| -> Matrices {
                let model = d.model(p);
                let dyn_of = |r: usize, c: usize, s: &[f64]| DMatrix::from_column_slice(r, c, s);
                Matrices {
                    mass: dyn_of(N, N, model.mass.as_slice()),
                    stiffness: dyn_of(N, N, model.stiffness.as_slice()),
                    input: dyn_of(N, NU, model.input.as_slice()),
                    output: dyn_of(NY, N, model.output.as_slice()),
                }
            };
            self.out = Some(FixedPath {
                name: m.name,
                report: Arc::new(report),
                matrices: Arc::new(matrices),
                base: Params::default(),
            });
        }
    }
}

/// Largest relative difference (to each matrix's largest entry) accepted between the generated
/// model and the evaluator for the generated model to serve a fit.
pub const SAME_MATRICES: f64 = 1e-12;

impl FixedPath {
    /// The generated calibration model of `technique` with `joints` (its spec's values in
    /// `base`), if one was generated.
    pub fn find(technique: Technique, joints: JointModel) -> Option<FixedPath> {
        let mut f = Find {
            technique,
            joints,
            out: None,
        };
        models::visit_models(&mut f);
        f.out
    }

    /// The generated calibration model that serves a fit of `compiled` (the evaluator's
    /// model of `technique` with `joints`, at `spec`), checked at the parameter sets
    /// `samples` (each a full set of that model's values); `Err` says why it does not serve.
    pub fn serving(
        technique: Technique,
        joints: JointModel,
        compiled: &CompiledModel,
        spec: &ParamValues,
        samples: &[ParamValues],
    ) -> Result<FixedPath, String> {
        let mut path = FixedPath::find(technique, joints).ok_or_else(|| {
            format!(
                "no generated calibration model of the {} technique ({} per link) with {joints} joints",
                technique.name(),
                technique.per_link()
            )
        })?;
        if spec.names().len() != Params::NAMES.len() {
            return Err(format!(
                "the model has {} runtime parameters, the generated one {}",
                spec.names().len(),
                Params::NAMES.len()
            ));
        }
        for (name, &v) in spec.names().iter().zip(spec.as_slice()) {
            if !path.base.set_param(name, v) {
                return Err(format!("the generated model has no parameter {name:?}"));
            }
        }
        for values in samples {
            let want = compiled.evaluate(values);
            let got = (path.matrices)(&path.at(values)?);
            let pairs = [
                ("M", &got.mass, &want.mass),
                ("K", &got.stiffness, &want.stiffness),
                ("B", &got.input, &want.input),
                ("C", &got.output, &want.output),
            ];
            for (what, a, b) in pairs {
                let scale = b.amax().max(a.amax());
                let diff = if a.shape() == b.shape() {
                    (a - b).amax()
                } else {
                    f64::INFINITY
                };
                let finite = a.iter().chain(b.iter()).all(|x| x.is_finite());
                if !finite || diff.is_nan() || diff > SAME_MATRICES * scale {
                    return Err(format!(
                        "its {what} differs from the evaluator's by {diff:e} (largest entry {scale:e})"
                    ));
                }
            }
        }
        Ok(path)
    }

    /// The generated model's parameters at `values` (a full set of the evaluator's values).
    fn at(&self, values: &ParamValues) -> Result<Params, String> {
        let mut p = self.base;
        for (name, &v) in values.names().iter().zip(values.as_slice()) {
            if !p.set_param(name, v) {
                return Err(format!("the generated model has no parameter {name:?}"));
            }
        }
        Ok(p)
    }

    /// The data sheet at `p`, on the condensed fixed-size path where the structure applies.
    pub fn report(&self, p: &Params, tol: &Tolerances) -> Result<Report, Error> {
        (self.report)(p, tol)
    }

    /// M, K, B, C at `p`, as dynamic matrices (for the chain's sets).
    pub fn matrices(&self, p: &Params) -> Matrices {
        (self.matrices)(p)
    }
}
