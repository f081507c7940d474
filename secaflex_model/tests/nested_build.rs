//! `cargo build` with a bad spec fails, showing the same message as the CLI. The build
//! script reads the spec named by `SECAFLEX_SPEC` (relative to the workspace root); this test
//! runs `cargo check` of this crate with it, in a target directory of its own (inside the
//! running build's target directory).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

/// The target directory of the nested `cargo check`: the subdirectory `nested-build` of the
/// target directory this test was built in (the test binary is `<target>/<profile>/deps/<exe>`;
/// a nested cargo on the outer build's own directory would wait for its lock), shared with
/// `secaflex_embedded/tests/no_std_build.rs` (they build the same dependencies). Never the source tree.
fn nested_target_dir() -> std::path::PathBuf {
    let exe = std::env::current_exe().unwrap();
    let target = exe
        .ancestors()
        .nth(3)
        .expect("the test binary lives in <target>/<profile>/deps");
    target.join("nested-build")
}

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
        .env("CARGO_TARGET_DIR", nested_target_dir())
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
