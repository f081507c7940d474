//! The integration tests of this crate, one test binary (each file below is a module: one
//! binary links and instantiates the crate once instead of once per file).

mod emit;
mod golden;
mod invalid_specs;
mod many_bodies;
mod names;
