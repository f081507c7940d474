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
use crate::symbolic::{NumericScope, PolyMatrix};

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
    /// `None` for the symbolic model (any parameter values); the parameter values it was
    /// derived at for a model of [`derive_at`], whose entries are constants that hold only
    /// there.
    pub at: Option<Vec<f64>>,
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

/// [`derive_with`] at the parameter values `x` (declaration order, angles in rad): the same
/// derivation with every variable replaced by its value ([`NumericScope`]), so that each entry
/// of M, K, B, C is one constant and the mass matrix costs O(n²) floating-point operations
/// instead of the expansion of its entries into monomials (hundreds of thousands of terms at
/// 100 degrees of freedom). Its evaluation at `x` equals the symbolic model's up to rounding
/// (the order of the operations differs); at any other values it is meaningless. The reduced
/// polynomial superelements, whose basis is fixed at the spec's defaults, are derived
/// symbolically (valid at any values).
pub fn derive_at(
    arm: &Arm,
    name: &str,
    technique: Technique,
    joints: JointModel,
    x: &[f64],
) -> Result<SymbolicModel, Error> {
    if x.len() != arm.params.len() {
        return Err(Error::Request(format!(
            "{}: {} parameter values given, the arm has {} runtime parameters",
            arm.file.display(),
            x.len(),
            arm.params.len()
        )));
    }
    if let Technique::Polynomial {
        reduce: Some(_), ..
    } = technique
    {
        // Its reduction basis is computed from the model evaluated at the spec's defaults,
        // which inside the scope would be the values `x`: a different model. Symbolic, it
        // holds at `x` too.
        return derive_with(arm, name, technique, joints);
    }
    let mut model = {
        let _scope = NumericScope::new(x);
        derive_with(arm, name, technique, joints)?
    };
    model.at = Some(x.to_vec());
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::{ParamKind, Reduction, Shapes, Skeleton};
    use crate::symbolic::PolyMatrix;
    use crate::ParamValues;

    /// `|a_ij − b_ij| ≤ tol · √(r_i c_j)` with `r_i`, `c_j` the largest magnitude in `b`'s row
    /// `i` and column `j`: round-off relative to the entries an entry is combined with.
    fn assert_close(what: &str, a: &PolyMatrix, b: &PolyMatrix, x: &[f64], tol: f64) {
        let (a, b) = (
            crate::eval::eval_matrix(a, x),
            crate::eval::eval_matrix(b, x),
        );
        assert_eq!(a.shape(), b.shape(), "{what}: shape");
        let row = |i: usize| b.row(i).amax();
        let col = |j: usize| b.column(j).amax();
        for i in 0..b.nrows() {
            for j in 0..b.ncols() {
                let scale = (row(i) * col(j)).sqrt();
                let d = (a[(i, j)] - b[(i, j)]).abs();
                assert!(
                    d <= tol * scale,
                    "{what} ({i}, {j}): numeric {} symbolic {} (scale {scale:e})",
                    a[(i, j)],
                    b[(i, j)]
                );
            }
        }
    }

    fn techniques(springs: &[usize]) -> Vec<Technique> {
        let mut t: Vec<Technique> = springs
            .iter()
            .map(|&springs| Technique::Fictitious { springs })
            .collect();
        for (modes, skeleton, shapes) in [
            (2, Skeleton::Yokes, Shapes::Free),
            (3, Skeleton::Rough, Shapes::Free),
            (2, Skeleton::Yokes, Shapes::Loaded),
        ] {
            t.push(Technique::AssumedModes {
                modes,
                skeleton,
                shapes,
            });
        }
        for reduce in [None, Some(Reduction::Truncate), Some(Reduction::Project)] {
            for tip_curvature in [false, true] {
                t.push(Technique::Polynomial {
                    reduce,
                    tip_curvature,
                });
            }
        }
        t
    }

    /// The model derived at given values ([`derive_at`]) against the symbolic derivation
    /// evaluated at them (the expanded polynomials summed term by term: a second order of
    /// the same arithmetic), every technique and joint model, at configuration angles away
    /// from 0 so that every trigonometric term counts.
    #[test]
    fn derived_at_values_equals_the_symbolic_model_evaluated() {
        let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/");
        for (spec, springs) in [
            ("secaflex.toml", &[2, 16, 64][..]),
            ("one-link.toml", &[2, 16][..]),
            ("three-link.toml", &[2, 16][..]),
        ] {
            let arm = crate::parse_file(format!("{root}{spec}"))
                .unwrap_or_else(|e| panic!("{spec}: {e}"));
            let mut p = ParamValues::defaults(&arm.params);
            for (i, q) in arm.params.iter().enumerate() {
                if q.kind == ParamKind::Angle {
                    p.set(&q.name, 0.3 + 0.4 * i as f64)
                        .unwrap_or_else(|e| panic!("{e}"));
                }
            }
            let x = p.as_slice();
            let mut compared = 0;
            for t in techniques(springs) {
                for joints in [JointModel::Rigid, JointModel::Flexible] {
                    let (sym, num) = match (
                        derive_with(&arm, "m", t, joints),
                        derive_at(&arm, "m", t, joints, x),
                    ) {
                        (Ok(sym), Ok(num)) => (sym, num),
                        // Both refuse the same request (flexible joints with no stiffness).
                        (Err(_), Err(_)) if joints == JointModel::Flexible => continue,
                        (a, b) => panic!("{spec} {t:?} {joints:?}: {:?} {:?}", a.err(), b.err()),
                    };
                    assert_eq!(num.coordinates, sym.coordinates);
                    let what = |m: &str| format!("{spec} {t:?} {joints:?} {m}");
                    assert_close(&what("M"), &num.mass, &sym.mass, x, 1e-13);
                    assert_close(&what("K"), &num.stiffness, &sym.stiffness, x, 1e-13);
                    assert_close(&what("B"), &num.input, &sym.input, x, 1e-13);
                    assert_close(&what("C"), &num.output, &sym.output, x, 1e-13);
                    // Every entry one constant term, but for the reduced polynomial models
                    // (derived symbolically, see `derive_at`).
                    let reduced = matches!(
                        t,
                        Technique::Polynomial {
                            reduce: Some(_),
                            ..
                        }
                    );
                    assert_eq!(num.at.is_none(), reduced, "{t:?}");
                    if !reduced {
                        assert!(num.mass.data.iter().all(|e| e.0.len() <= 1), "{t:?}");
                    }
                    compared += 1;
                }
            }
            // Every technique derives on every shipped spec (rigid joints at least).
            assert!(compared >= techniques(springs).len(), "{spec}: {compared}");
        }
    }

    #[test]
    fn values_of_another_arm_are_refused() {
        let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/one-link.toml");
        let arm = crate::parse_file(root).unwrap_or_else(|e| panic!("{e}"));
        let e = derive_at(
            &arm,
            "m",
            Technique::Fictitious { springs: 2 },
            JointModel::Rigid,
            &[1.0],
        );
        assert!(e.is_err());
    }
}
