//! The evaluator's matrices compiled once for many parameter sets (a fit, a locus): the
//! distinct monomials of M, K, B, C listed once, each entry a list of (coefficient,
//! monomial) pairs in the order of its polynomial's terms. An evaluation computes each
//! variable (cos θ, sin θ, …) and each monomial once, then every entry as
//! [`crate::symbolic::Poly::eval`] sums it, term by term in the same order: the matrices are
//! the same numbers, bit for bit, as [`SymbolicModel::evaluate`]'s.

use std::collections::HashMap;

use nalgebra::DMatrix;

use crate::eval::{Matrices, ParamValues};
use crate::symbolic::{Monomial, PolyMatrix, Trig};
use crate::technique::SymbolicModel;

/// One matrix: its non-zero entries and their terms.
#[derive(Debug, Clone, PartialEq)]
struct Entries {
    rows: usize,
    cols: usize,
    /// `(row, column, end of its terms in `terms`)`, entries in row-major order.
    entries: Vec<(u32, u32, u32)>,
    /// `(coefficient, monomial index)`.
    terms: Vec<(f64, u32)>,
}

impl Entries {
    fn new(m: &PolyMatrix, index: &mut HashMap<Monomial, u32>, list: &mut Vec<Monomial>) -> Self {
        let mut entries = Vec::new();
        let mut terms = Vec::new();
        for i in 0..m.rows {
            for j in 0..m.cols {
                let p = m.get(i, j);
                if p.is_zero() {
                    continue;
                }
                for (mono, c) in p.terms() {
                    let k = *index.entry(mono.clone()).or_insert_with(|| {
                        list.push(mono.clone());
                        (list.len() - 1) as u32
                    });
                    terms.push((c, k));
                }
                entries.push((i as u32, j as u32, terms.len() as u32));
            }
        }
        Entries {
            rows: m.rows,
            cols: m.cols,
            entries,
            terms,
        }
    }

    fn eval(&self, mono: &[f64]) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(self.rows, self.cols);
        let mut start = 0;
        for &(i, j, end) in &self.entries {
            let end = end as usize;
            out[(i as usize, j as usize)] = self.terms[start..end]
                .iter()
                .fold(0.0, |acc, &(c, k)| acc + c * mono[k as usize]);
            start = end;
        }
        out
    }
}

/// M, K, B, C of a [`SymbolicModel`] compiled for repeated evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct CompiledModel {
    monomials: Vec<Monomial>,
    /// Whether any monomial has a cosine or a sine (else no trigonometric value is computed).
    trig: bool,
    mass: Entries,
    stiffness: Entries,
    input: Entries,
    output: Entries,
}

impl CompiledModel {
    /// Compiles the four matrices of `model`.
    pub fn new(model: &SymbolicModel) -> Self {
        let mut index = HashMap::new();
        let mut monomials = Vec::new();
        let mut compile = |m: &PolyMatrix| Entries::new(m, &mut index, &mut monomials);
        let (mass, stiffness) = (compile(&model.mass), compile(&model.stiffness));
        let (input, output) = (compile(&model.input), compile(&model.output));
        let trig = monomials.iter().any(|m| {
            m.0.iter().any(|(v, _)| {
                matches!(
                    v,
                    crate::symbolic::Var::Cos(_) | crate::symbolic::Var::Sin(_)
                )
            })
        });
        CompiledModel {
            monomials,
            trig,
            mass,
            stiffness,
            input,
            output,
        }
    }

    /// The number of distinct monomials of the four matrices.
    pub fn monomial_count(&self) -> usize {
        self.monomials.len()
    }

    /// M, K, B, C at `p`: the same numbers as [`SymbolicModel::evaluate`].
    pub fn evaluate(&self, p: &ParamValues) -> Matrices {
        self.evaluate_slice(p.as_slice())
    }

    /// M, K, B, C at the parameter values `x` (declaration order).
    pub fn evaluate_slice(&self, x: &[f64]) -> Matrices {
        let trig = self.trig.then(|| Trig::new(x));
        let mono: Vec<f64> = self
            .monomials
            .iter()
            .map(|m| m.eval_with(x, trig.as_ref()))
            .collect();
        Matrices {
            mass: self.mass.eval(&mono),
            stiffness: self.stiffness.eval(&mono),
            input: self.input.eval(&mono),
            output: self.output.eval(&mono),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::{JointModel, Shapes, Skeleton, Technique};

    #[test]
    fn compiled_matrices_equal_the_polynomials_bit_for_bit() {
        // The reference is the term-by-term evaluation of each polynomial
        // (`SymbolicModel::evaluate`), away from the defaults and at θ2 = 40°.
        let arm = crate::parse_file(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../specs/secaflex.toml"
        ))
        .unwrap();
        let techniques = [
            (Technique::Fictitious { springs: 3 }, JointModel::Rigid),
            (Technique::Fictitious { springs: 2 }, JointModel::Flexible),
            (
                Technique::AssumedModes {
                    modes: 2,
                    skeleton: Skeleton::Yokes,
                    shapes: Shapes::Loaded,
                },
                JointModel::Rigid,
            ),
        ];
        for (t, joints) in techniques {
            let model = crate::derive_with(&arm, "m", t, joints).unwrap();
            let compiled = CompiledModel::new(&model);
            assert!(compiled.monomial_count() > 0);
            let mut p = model.default_params();
            p.set("theta2", 40f64.to_radians()).unwrap();
            let x: Vec<f64> = p.as_slice().iter().map(|v| v * 1.1).collect();
            for values in [p.as_slice().to_vec(), x] {
                let got = compiled.evaluate_slice(&values);
                let reference = |m: &PolyMatrix| {
                    DMatrix::from_fn(m.rows, m.cols, |i, j| m.get(i, j).eval(&values))
                };
                for (a, b) in [
                    (&got.mass, &model.mass),
                    (&got.stiffness, &model.stiffness),
                    (&got.input, &model.input),
                    (&got.output, &model.output),
                ] {
                    let r = reference(b);
                    assert!(a
                        .iter()
                        .zip(r.iter())
                        .all(|(x, y)| x.to_bits() == y.to_bits()));
                }
            }
        }
    }
}
