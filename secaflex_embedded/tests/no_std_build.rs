//! The crate builds on its own, with nalgebra without its `std` feature: `cargo check` of
//! this package alone (feature resolution for it only), in the target directory that
//! `secaflex_model/tests/bad_spec_build.rs` uses, inside the running build's own (they share
//! the build script's dependencies).
//! (In the workspace build other members switch nalgebra's `std` on.)
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

/// The target directory of the nested `cargo check`: the subdirectory `nested-build` of the
/// target directory this test was built in (the test binary is `<target>/<profile>/deps/<exe>`;
/// a nested cargo on the outer build's own directory would wait for its lock), shared with
/// `secaflex_model/tests/bad_spec_build.rs` (they build the same dependencies). Never the source tree.
fn nested_target_dir() -> std::path::PathBuf {
    let exe = std::env::current_exe().unwrap();
    let target = exe
        .ancestors()
        .nth(3)
        .expect("the test binary lives in <target>/<profile>/deps");
    target.join("nested-build")
}

#[test]
fn builds_without_std() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["check", "-p", "secaflex_embedded", "--lib", "--quiet"])
        .env("CARGO_TARGET_DIR", nested_target_dir())
        .current_dir(root)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // nalgebra was resolved without `std` for this package alone.
    let tree = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args([
            "tree",
            "-p",
            "secaflex_embedded",
            "-e",
            "features",
            "-i",
            "nalgebra",
            "--edges",
            "normal",
        ])
        .current_dir(root)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&tree.stdout);
    assert!(
        tree.status.success(),
        "{}",
        String::from_utf8_lossy(&tree.stderr)
    );
    assert!(!text.contains("nalgebra feature \"std\""), "{text}");
    assert!(text.contains("nalgebra feature \"libm\""), "{text}");
}
