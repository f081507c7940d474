//! Generates the models this crate embeds, as a user crate's build script would: the one-link
//! arm of this crate's own spec, and the three-link arm of the workspace's specs/three-link.toml.
//! Each spec becomes one Rust file in `OUT_DIR`, included by `src/lib.rs`.

use std::path::PathBuf;

fn main() {
    let root = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let specs = [
        (
            root.join("specs/one-link.toml"),
            "specs/one-link.toml",
            "one_link.rs",
        ),
        (
            root.join("../../specs/three-link.toml"),
            "specs/three-link.toml",
            "three_link.rs",
        ),
    ];
    for (spec, shown, file) in specs {
        let config = modelgen::Config::new(spec)
            .display_name(shown) // in error messages and the @generated header
            .out_file_name(file); // default: <the spec's name>.rs
                                  // Writes the file only if its content changed; prints cargo:rerun-if-changed for the spec.
        if let Err(e) = config.write_to_out_dir() {
            eprintln!("error: {e}"); // file:line:col: key: message
            std::process::exit(1);
        }
    }
}
