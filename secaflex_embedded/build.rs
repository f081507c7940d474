//! Generates the SECAFLEX models for `#![no_std]` use: the same spec and emitter as
//! `secaflex_model`, with `libm::sin` / `libm::cos` instead of the `f64` methods; and the
//! one-link arm's models, to check that generated code builds without warnings.

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-env-changed=SECAFLEX_SPEC");
    println!("cargo:rerun-if-changed=build.rs");
    let root = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default()).join("..");
    let shown =
        std::env::var("SECAFLEX_SPEC").unwrap_or_else(|_| "specs/secaflex.toml".to_string());
    let config = modelgen::Config::new(root.join(&shown))
        .display_name(shown)
        .libm(true)
        .out_file_name("models.rs");
    if let Err(e) = config.write_to_out_dir() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
    // The one-link arm's models, included in a private module under `#[deny(warnings)]`: the
    // check that generated code compiles warning-free in a user crate, used or not.
    let one_link = modelgen::Config::new(root.join("specs/one-link.toml"))
        .display_name("specs/one-link.toml")
        .libm(true)
        .out_file_name("one_link.rs");
    if let Err(e) = one_link.write_to_out_dir() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
