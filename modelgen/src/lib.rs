//! # modelgen
//!
//! Reads a declarative spec of a planar flexible manipulator (`specs/*.toml`), checks it,
//! derives the linear model `M q̈ + D q̇ + K q = B u`, `y = C q` of each requested technique
//! symbolically (entries are polynomials in the runtime parameters and in cos θ, sin θ of the
//! configuration angles), and hands that one derivation to two back-ends:
//!
//! - [`emit`]: Rust source with fixed-size `nalgebra` matrices (called from a `build.rs`);
//! - [`eval`]: the same matrices as `DMatrix` at runtime, from any spec file.
//!
//! ```text
//! spec.toml ─parse─▶ Spec ─check─▶ Arm ─derive─▶ SymbolicModel ─┬─emit─▶ Rust source
//!                                                                └─eval─▶ DMatrix
//! ```

#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

pub mod check;
pub mod compiled;
pub mod config;
pub mod emit;
pub mod error;
pub mod eval;
pub mod ir;
pub mod numeric;
pub mod rational;
pub mod spec;
pub mod symbolic;
pub mod technique;

pub use check::{parse_file, parse_str};
pub use compiled::CompiledModel;
pub use config::Config;
pub use config::{generate_arm, generate_arm_with, geometry_params};
pub use error::Error;
pub use eval::{Matrices, ParamValues};
pub use ir::JointModel;
pub use ir::{Arm, Reduction, Shapes, Skeleton, Technique};
pub use technique::{derive, derive_at, derive_with, SymbolicModel};
