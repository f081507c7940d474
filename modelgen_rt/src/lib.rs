//! # modelgen_rt
//!
//! The `#![no_std]` runtime of the models that `modelgen` generates: everything here works on
//! fixed-size, stack-allocated matrices and allocates nothing, so that it can run inside
//! control code (embedded targets included: nalgebra without default features, `libm` for the
//! square roots and the transcendental functions).
//!
//! - [`small`]: eigenvalues of small matrices in plain arrays (cyclic Jacobi, Hessenberg QR);
//! - [`quartic`]: eigenvalues of a general 4 × 4 matrix from its characteristic polynomial,
//!   each root polished by Newton's method on the matrix (the QR iteration's fast path);
//! - [`charpoly`]: the same for 5 × 5 to 8 × 8, the starting values from the Newton polygon
//!   and the Aberth–Ehrlich iteration;
//! - [`tridiagonal`]: eigenvalues of a symmetric matrix by Householder tridiagonalisation and
//!   the implicit QL iteration (the symmetric problems from 5 × 5 on);
//! - [`condense`]: exact condensation of the rigid coordinates of a model whose stiffness is
//!   diagonal on its flexible coordinates and zero on the others, and the modal decomposition
//!   it gives;
//! - [`deflection`]: flexible joints in the coordinates of their rigid motions (motor angle and
//!   joint deflection), where the condensation applies;
//! - [`meta`]: what a generated model is (technique, joints, skeleton, shapes, reduction) as
//!   types with one canonical spelling each;
//! - [`discrete`]: the zero-order-hold discrete-time form of the modal model with modal
//!   damping, from the matrix exponential of each mode's first-order system.

#![no_std]
// Matrix code indexes rows and columns by number; `!(x > 0.0)` is meant: it is true for NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

#[cfg(test)]
extern crate std;

pub mod charpoly;
pub mod condense;
pub mod deflection;
pub mod discrete;
pub mod meta;
pub mod quartic;
pub mod small;
pub mod tridiagonal;
