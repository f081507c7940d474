//! Generates the SECAFLEX models for `#![no_std]` use: the same spec and emitter as
//! `secaflex_model`, with `libm::sin` / `libm::cos` instead of the `f64` methods; and the
//! one-link arm's models, to check that generated code builds without warnings.

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-env-changed=SECAFLEX_SPEC");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=../specs/secaflex.toml");
    println!("cargo:rerun-if-changed=../specs/one-link.toml");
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
    awkward_names(&root);
}

/// The SECAFLEX spec with very long names and names close to Rust keywords (the renames of
/// modelgen's `tests/names.rs`), generated into a module that is compiled with warnings
/// denied: formatting never breaks the generated code, whatever the names.
fn awkward_names(root: &std::path::Path) {
    const RENAMES: &[(&str, &str)] = &[
        (
            "link2",
            "forearm_link_with_a_very_long_name_that_no_line_can_hold_whole",
        ),
        ("link1", "type_"),
        ("joint1", "self_"),
        ("joint2", "r"),
        ("payload", "crate_"),
        ("elbow", "fn_"),
        ("fictitious2", "match_"),
    ];
    let out = PathBuf::from(std::env::var_os("OUT_DIR").unwrap_or_default());
    let mut text = std::fs::read_to_string(root.join("specs/secaflex.toml")).unwrap_or_default();
    for (from, to) in RENAMES {
        text = text.replace(&format!("\"{from}\""), &format!("\"{to}\""));
    }
    let spec = out.join("awkward_names.toml");
    if std::fs::read_to_string(&spec).ok().as_deref() != Some(text.as_str()) {
        // The copy carries its source's modification time: the generator asks cargo to re-run
        // this script when the spec it reads changes, and a file written during the run would
        // otherwise look changed to the next build (which re-ran the script and recompiled the
        // crate once more after every fresh build).
        let written = std::fs::write(&spec, &text).and_then(|()| {
            let source = std::fs::metadata(root.join("specs/secaflex.toml"))?.modified()?;
            std::fs::File::options()
                .write(true)
                .open(&spec)?
                .set_modified(source)
        });
        if let Err(e) = written {
            eprintln!("error: {}: {e}", spec.display());
            std::process::exit(1);
        }
    }
    let config = modelgen::Config::new(&spec)
        .display_name("specs/secaflex.toml, renamed")
        .libm(true)
        .out_file_name("awkward_names.rs");
    if let Err(e) = config.write_to_out_dir() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
