//! Running the `secaflex` binary from the CLI tests, as a user does: from the workspace root.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

pub mod clients;

use std::process::{Command, Output};

/// The workspace root (where the README's commands run).
pub const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// Runs `secaflex ARGS` from the workspace root.
pub fn secaflex(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_secaflex"))
        .args(args)
        .current_dir(ROOT)
        .output()
        .unwrap()
}

/// Runs `secaflex ARGS`, which must succeed, and returns its standard output.
pub fn ok(args: &[&str]) -> String {
    let out = secaflex(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Runs `secaflex ARGS`, which must succeed, and parses its standard output as JSON.
pub fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&ok(args)).unwrap()
}
