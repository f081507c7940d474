//! The two properties that need a cargo of their own, in one nested build (the expensive part,
//! compiling the generator for the build script, is done once and serves both):
//! 1. `cargo build` with a bad spec fails, showing the same message as the CLI: the build
//!    script of `secaflex_embedded` (as `secaflex_model`'s, a `modelgen::Config` reading the
//!    spec named by `SECAFLEX_SPEC`, relative to the workspace root) is run with a bad spec;
//! 2. `secaflex_embedded` builds on its own with nalgebra without its `std` feature (`cargo
//!    check` of that package alone resolves features for it only; in the workspace build other
//!    members switch nalgebra's `std` on).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::{Command, Output};

/// The target directory of the nested cargo: the subdirectory `nested-build` of the target
/// directory this test was built in (the test binary is `<target>/<profile>/deps/<exe>`, so
/// `CARGO_TARGET_DIR` is honoured; a nested cargo on the outer build's own directory would
/// wait for its lock). Never the source tree.
fn nested_target_dir() -> std::path::PathBuf {
    let exe = std::env::current_exe().unwrap();
    let target = exe
        .ancestors()
        .nth(3)
        .expect("the test binary lives in <target>/<profile>/deps");
    target.join("nested-build")
}

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// `cargo ARGS` in the workspace, offline (the outer build fetched every package), with the
/// cheapest profile for a check: no optimisation and no debug information for the generator
/// and its dependencies (what the build script runs).
fn cargo(args: &[&str], spec: Option<&str>) -> Output {
    let mut cmd = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    cmd.args(args)
        .args([
            "--offline",
            "--config",
            "profile.dev.package.\"*\".opt-level=0",
        ])
        .env("CARGO_PROFILE_DEV_DEBUG", "false")
        .env("CARGO_TARGET_DIR", nested_target_dir())
        .env_remove("SECAFLEX_SPEC")
        .current_dir(ROOT);
    if let Some(spec) = spec {
        cmd.env("SECAFLEX_SPEC", spec);
    }
    cmd.output().unwrap()
}

#[test]
fn a_bad_spec_fails_the_build_with_the_cli_message_and_the_no_std_crate_builds_alone() {
    let spec = "modelgen/tests/invalid/negative_mass.toml";
    let cli = Command::new(env!("CARGO_BIN_EXE_secaflex"))
        .args(["datasheet", "--spec", spec])
        .current_dir(ROOT)
        .output()
        .unwrap();
    let cli_message = String::from_utf8(cli.stderr).unwrap().trim().to_string();
    assert!(cli_message
        .starts_with("error: modelgen/tests/invalid/negative_mass.toml:16:8: link[1].mass"));

    let check = ["check", "-p", "secaflex_embedded", "--lib", "--quiet"];
    let bad = cargo(&check, Some(spec));
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success(), "the build must fail with a bad spec");
    assert!(
        stderr.contains(&cli_message),
        "the build shows the CLI's message:\n{stderr}"
    );

    let good = cargo(&check, None);
    assert!(
        good.status.success(),
        "{}",
        String::from_utf8_lossy(&good.stderr)
    );
    // nalgebra was resolved without `std` for this package alone.
    let tree = cargo(
        &[
            "tree",
            "-p",
            "secaflex_embedded",
            "-e",
            "features",
            "-i",
            "nalgebra",
            "--edges",
            "normal",
        ],
        None,
    );
    let text = String::from_utf8_lossy(&tree.stdout);
    assert!(
        tree.status.success(),
        "{}",
        String::from_utf8_lossy(&tree.stderr)
    );
    assert!(!text.contains("nalgebra feature \"std\""), "{text}");
    assert!(text.contains("nalgebra feature \"libm\""), "{text}");
}
