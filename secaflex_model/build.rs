//! Generates the fixed-size models from `specs/secaflex.toml` (or the spec named by
//! `SECAFLEX_SPEC`, relative to the workspace root) into `$OUT_DIR/generated_models.rs`, and
//! those of `specs/three-link.toml` (a 3-link arm, measured by `secaflex bench`) into
//! `$OUT_DIR/three_link_models.rs`.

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
        .display_name(shown)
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
}

fn write(config: &modelgen::Config) {
    if let Err(e) = config.write_to_out_dir() {
        // Cargo shows this when the build fails: the same message as the CLI gives.
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
