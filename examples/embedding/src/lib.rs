//! # embedding_example
//!
//! What a user crate that embeds generated models looks like: `build.rs` calls
//! `modelgen::Config::new(spec).write_to_out_dir()` for each spec, this file includes the
//! generated modules (under `#![deny(warnings, missing_docs)]`: the generated code documents
//! every item and gives no warning, used or not), and [`modelgen_rt`] computes the free modes
//! and the zero-order-hold discrete-time model of any of them, whatever its technique.
//! `src/main.rs` prints both for every model; `tests/embedding.rs` checks them against the
//! runtime evaluator and an independent matrix exponential.

#![deny(warnings, missing_docs)]

use modelgen_rt::condense::{symmetric_modes, Modes};
use modelgen_rt::discrete::{Discrete, State};
use nalgebra::{SMatrix, SVector};

/// The one-link arm of this crate's `specs/one-link.toml`: `Params` and one module per
/// model (`fictitious2`, `polynomial`) with `mass`, `stiffness`, `input`, `output`
/// and the model's names and sizes.
pub mod one_link {
    include!(concat!(env!("OUT_DIR"), "/one_link.rs"));
}

/// The three-link arm of the workspace's `specs/three-link.toml` (models `fictitious2` and
/// `polynomial`).
// The spec's default θ3 = −45° is written as its f64 value, which clippy's `approx_constant`
// (an error by default) takes for a mistyped `-FRAC_PI_4`: the one lint the generated code
// needs allowed (rustc itself gives no warning, denied above).
#[allow(clippy::approx_constant)]
pub mod three_link {
    include!(concat!(env!("OUT_DIR"), "/three_link.rs"));
}

/// The free modes of `M q̈ + K q = 0`, mass-normalised, rigid modes first: `modelgen_rt`'s
/// symmetric eigensolver, which serves every technique and joint model (the condensed solver
/// of `modelgen_rt::condense` needs coordinates without stiffness, which flexible-joint
/// models do not have). `None` if `M` is not positive definite or the eigensolver does not
/// converge.
pub fn free_modes<const N: usize>(
    mass: &SMatrix<f64, N, N>,
    stiffness: &SMatrix<f64, N, N>,
) -> Option<Modes<N>> {
    symmetric_modes(mass, stiffness, f64::EPSILON)
}

/// The natural frequencies of the flexible modes, Hz, ascending.
pub fn frequencies_hz<const N: usize>(modes: &Modes<N>) -> impl Iterator<Item = f64> + '_ {
    modes
        .omega2
        .iter()
        .skip(modes.rigid)
        .map(|w2| w2.sqrt() / std::f64::consts::TAU)
}

/// The outputs `y = C q` after each of `steps` samples of `plant`, starting at rest, with the
/// input `torque` held during the first `pulse` samples and zero after.
pub fn pulse_response<const N: usize, const NU: usize, const NY: usize>(
    plant: &Discrete<N, NU>,
    output: &SMatrix<f64, NY, N>,
    torque: &SVector<f64, NU>,
    pulse: usize,
    steps: usize,
) -> Vec<SVector<f64, NY>> {
    let mut x = State::default();
    let zero = SVector::<f64, NU>::zeros();
    (0..steps)
        .map(|k| {
            plant.step(&mut x, if k < pulse { torque } else { &zero });
            output * plant.positions(&x)
        })
        .collect()
}
