//! Generates the fixed-size models from `specs/secaflex.toml` (or the spec named by
//! `SECAFLEX_SPEC`, relative to the workspace root) into `$OUT_DIR/generated_models.rs`, and
//! those of `specs/three-link.toml` (a 3-link arm, measured by `secaflex bench`) into
//! `$OUT_DIR/three_link_models.rs`, and the calibration's models (below).

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-env-changed=SECAFLEX_SPEC");
    println!("cargo:rerun-if-changed=build.rs");
    let root = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default()).join("..");
    let shown =
        std::env::var("SECAFLEX_SPEC").unwrap_or_else(|_| "specs/secaflex.toml".to_string());
    // The spec text, for the models built at runtime from it (the exact model).
    println!(
        "cargo:rustc-env=SECAFLEX_SPEC_FILE={}",
        root.join(&shown).display()
    );
    println!("cargo:rustc-env=SECAFLEX_SPEC_NAME={shown}");
    let config = modelgen::Config::new(root.join(&shown))
        .display_name(shown.clone())
        .callback_macro("register_models")
        .out_file_name("generated_models.rs");
    write(&config);
    let three = "specs/three-link.toml";
    println!(
        "cargo:rustc-env=SECAFLEX_THREE_LINK_SPEC_FILE={}",
        root.join(three).display()
    );
    write(
        &modelgen::Config::new(root.join(three))
            .display_name(three)
            .callback_macro("register_three_link")
            .out_file_name("three_link_models.rs"),
    );
    calibration_models(&root.join(&shown), &shown);
}

/// The count of springs per link of the calibration's generated model: the model the shipped
/// targets file fits (`specs/targets/secaflex-paper.toml`, `[model] springs = 2`).
const CALIBRATION_SPRINGS: usize = 2;

/// The calibration's model: the spec's fictitious-joints model with rigid joints and
/// [`CALIBRATION_SPRINGS`] springs per link, the geometry (yoke lengths, body positions) kept
/// at runtime so that a fit may move it, into `$OUT_DIR/calibration_models.rs`
/// (`crate::calibrate::fixed` includes it). Only this one: each generated model costs build
/// time, and a fit of any other model runs on the evaluator.
fn calibration_models(spec: &std::path::Path, shown: &str) {
    let config = modelgen::Config::new(spec).display_name(shown);
    let written = config.arm().and_then(|mut arm| {
        arm.models.retain(|m| {
            m.technique
                == (modelgen::Technique::Fictitious {
                    springs: CALIBRATION_SPRINGS,
                })
                && m.joints == modelgen::JointModel::Rigid
        });
        let options = modelgen::emit::EmitOptions {
            source_name: shown.to_string(),
            callback_macro: Some("register_calibration_models".into()),
            libm: false,
            build_time: Vec::new(),
        };
        modelgen::generate_arm_with(&arm, &options)
    });
    let code = written.unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(1);
    });
    let out = PathBuf::from(std::env::var_os("OUT_DIR").unwrap_or_default())
        .join("calibration_models.rs");
    if std::fs::read_to_string(&out).ok().as_deref() != Some(code.as_str()) {
        if let Err(e) = std::fs::write(&out, code) {
            eprintln!("error: {}: {e}", out.display());
            std::process::exit(1);
        }
    }
}

fn write(config: &modelgen::Config) {
    if let Err(e) = config.write_to_out_dir() {
        // Cargo shows this when the build fails: the same message as the CLI gives.
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
