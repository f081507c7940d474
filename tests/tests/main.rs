//! The integration tests of this crate, one test binary (each file below is a module: one
//! binary links and instantiates the crate once instead of once per file).

mod assumed_modes;
mod calibration;
mod cantilever;
mod chain_lagrange;
mod degenerate;
mod docs;
mod exact_chain;
mod exact_one_link;
mod exact_secaflex;
mod exact_textbook;
mod frequency_response;
mod fuzz_spec;
mod generated_vs_evaluated;
mod joints;
mod matrices;
mod modal_basis;
mod paper;
mod physical_regression;
mod polynomial;
mod properties;
mod reliability;
mod set_paths;
