//! Shared helpers of the integration tests: running the `secaflex` binary as a user does (from
//! the workspace root), and perturbed parameters of the generated models.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

pub mod clients;

use std::process::{Command, Output};

use secaflex_model::generated::Params;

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

/// The generated models' default parameters at `theta2_deg`, every third of the others
/// (offset by `k`) scaled by a different factor: a configuration away from the spec's values.
pub fn perturbed(k: usize, theta2_deg: f64) -> Params {
    let mut p = Params {
        theta2: theta2_deg.to_radians(),
        ..Params::default()
    };
    for (i, name) in Params::NAMES.iter().enumerate() {
        if *name != "theta2" && (i + k) % 3 == 0 {
            let v = p.get(name).unwrap();
            assert!(p.set(name, v * (1.0 + 0.07 * (i as f64 + 1.0))));
        }
    }
    p
}
