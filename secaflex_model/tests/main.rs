//! The integration tests of this crate, one test binary (each file below is a module: one
//! binary links and instantiates the crate once instead of once per file).

mod bench_cli;
mod bench_python;
mod calibrate_chain;
mod calibrate_cli;
mod calibrate_fixed;
mod calibrate_reproduce;
mod chain_cli;
mod chain_sheet;
mod cli;
mod cli_any_arm;
mod cli_assumed;
mod cli_exact;
mod cli_flags;
mod cli_polynomial;
mod cli_study;
mod condensed;
mod doc_commands;
mod error_bars;
mod exact_extremes;
mod export_cli;
mod flexible_condensed;
mod independent_zeros;
mod nested_build;
mod octave;
mod parallel_sheet;
mod python_control;
mod reliability_cli;
mod set_checks;
mod support;
mod uncertainty;
