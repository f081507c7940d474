//! `cargo build` with a bad spec fails, showing the same message as the CLI. The build
//! script reads the spec named by `SECAFLEX_SPEC` (relative to the workspace root); this test
//! runs `cargo check` of this crate with it, in a target directory of its own.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

#[test]
fn build_with_a_bad_spec_fails_with_the_cli_message() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let spec = "modelgen/tests/invalid/negative_mass.toml";
    let cli = Command::new(env!("CARGO_BIN_EXE_secaflex"))
        .args(["datasheet", "--spec", spec])
        .current_dir(root)
        .output()
        .unwrap();
    let cli_message = String::from_utf8(cli.stderr).unwrap().trim().to_string();
    assert!(cli_message
        .starts_with("error: modelgen/tests/invalid/negative_mass.toml:16:8: link[1].mass"));

    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["check", "-p", "secaflex_model", "--lib", "--quiet"])
        .env("SECAFLEX_SPEC", spec)
        .env("CARGO_TARGET_DIR", format!("{root}/target/bad-spec-build"))
        .current_dir(root)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "the build must fail with a bad spec");
    assert!(
        stderr.contains(&cli_message),
        "the build shows the CLI's message:\n{stderr}"
    );
}
