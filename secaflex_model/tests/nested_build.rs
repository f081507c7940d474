//! The two properties that need a cargo of their own, in one nested build (the expensive part,
//! compiling the generator for the build script, is reused from the outer build, see `seed`, and
//! serves both):
//! 1. `cargo build` with a bad spec fails, showing the same message as the CLI: the build
//!    script of `secaflex_embedded` (as `secaflex_model`'s, a `modelgen::Config` reading the
//!    spec named by `SECAFLEX_SPEC`, relative to the workspace root) is run with a bad spec;
//! 2. `secaflex_embedded` builds on its own with nalgebra without its `std` feature (`cargo
//!    check` of that package alone resolves features for it only; in the workspace build other
//!    members switch nalgebra's `std` on).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The outer build's profile directory and the nested cargo's target directory, the
/// subdirectory `nested-build` of the target directory this test was built in (the test binary
/// is `<target>/<profile>/deps/<exe>`, so `CARGO_TARGET_DIR` is honoured; a nested cargo on the
/// outer build's own directory would wait for its lock). Never the source tree.
fn target_dirs() -> (PathBuf, PathBuf) {
    let exe = std::env::current_exe().unwrap();
    let profile = exe
        .ancestors()
        .nth(2)
        .expect("the test binary lives in <target>/<profile>/deps");
    let target = profile.parent().unwrap();
    (profile.to_path_buf(), target.join("nested-build"))
}

/// Gives the nested cargo the outer build's compiled units, `<profile>/{deps,build,.fingerprint}`
/// into `<nested>/debug`, so that it compiles only what the outer build has not: the crate
/// checked alone (nalgebra without `std`), not again the generator that its build script runs
/// and that generator's dependencies (70 s of the 2-core machine). Cargo names a unit by a hash
/// of its package, features, profile and flags, so a unit is reused only where the two builds
/// agree (with the same `RUSTFLAGS` and wrapper, as in CI); elsewhere it is compiled again.
/// Files that rustc replaces when it writes them (the compiled crates in `deps`) are hard links,
/// costing no disk; the rest (fingerprints, dep-info, build scripts' outputs, which cargo may
/// rewrite in place) are copies, so the nested cargo never changes a file of the outer build.
fn seed(outer_profile: &Path, nested: &Path) -> io::Result<()> {
    for dir in ["deps", "build", ".fingerprint"] {
        mirror(
            &outer_profile.join(dir),
            &nested.join("debug").join(dir),
            dir == "deps",
        )?;
    }
    Ok(())
}

/// Mirrors the tree `from` into `to`, each file replacing the one of the same name: hard-linked
/// when `link` (except dep-info files), copied with its modification time otherwise.
fn mirror(from: &Path, to: &Path, link: bool) -> io::Result<()> {
    fs::create_dir_all(to)?;
    for entry in fs::read_dir(from)? {
        let entry = entry?;
        let (source, dest) = (entry.path(), to.join(entry.file_name()));
        if entry.file_type()?.is_dir() {
            mirror(&source, &dest, link)?;
            continue;
        }
        match fs::remove_file(&dest) {
            Err(e) if e.kind() != io::ErrorKind::NotFound => return Err(e),
            _ => {}
        }
        let dep_info = source.extension().is_some_and(|e| e == "d");
        if link && !dep_info && fs::hard_link(&source, &dest).is_ok() {
            continue;
        }
        // A copy keeps its source's modification time: cargo compares the times of a unit's
        // outputs with those of its dependencies', and a newer copy would make them stale.
        fs::copy(&source, &dest)?;
        let modified = entry.metadata()?.modified()?;
        fs::File::options()
            .write(true)
            .open(&dest)?
            .set_modified(modified)?;
    }
    Ok(())
}

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// `cargo ARGS` in the workspace, offline (the outer build fetched every package), in the
/// nested target directory, with the outer build's profile settings (which `seed` relies on).
fn cargo(args: &[&str], spec: Option<&str>) -> Output {
    let mut cmd = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    cmd.args(args)
        .arg("--offline")
        .env("CARGO_TARGET_DIR", target_dirs().1)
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

    let (outer, nested) = target_dirs();
    seed(&outer, &nested).unwrap();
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
