//! A calibrated spec is reproduced byte for byte by the command its header prints, and
//! calibrating in place replaces the header instead of stacking a second one.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;
use support::{secaflex, ROOT};

use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("secaflex-reproduce-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// The arguments of the `secaflex calibrate …` command in a calibrated spec's header (its
/// continuation lines joined), without the program name.
fn header_command(spec: &str) -> Vec<String> {
    let mut cmd = String::new();
    let mut on = false;
    for line in spec.lines() {
        let l = line.trim_start_matches('#').trim();
        if l.starts_with("secaflex calibrate ") {
            on = true;
        }
        if on {
            let (body, more) = match l.strip_suffix('\\') {
                Some(b) => (b, true),
                None => (l, false),
            };
            cmd.push_str(body);
            cmd.push(' ');
            if !more {
                break;
            }
        }
    }
    assert!(on, "no command in the header");
    cmd.split_whitespace().skip(1).map(String::from).collect()
}

/// Runs the header's command of the committed file `rel` (relative to the workspace root),
/// writing to a scratch file instead of `rel`, and compares the output with `rel` byte for
/// byte (the scratch path put back in the header's `--out`).
fn reproduces(rel: &str, scratch_name: &str) {
    let expected = std::fs::read_to_string(format!("{ROOT}/{rel}")).unwrap();
    let mut args = header_command(&expected);
    let out = scratch(scratch_name);
    let at = args
        .iter()
        .position(|a| a == "--out")
        .expect("--out in the command");
    assert_eq!(args[at + 1], rel, "the header writes the file it is in");
    args[at + 1] = out.to_str().unwrap().to_string();
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let run = secaflex(&refs);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let written = std::fs::read_to_string(&out)
        .unwrap()
        .replace(out.to_str().unwrap(), rel);
    if written != expected {
        let first = written
            .lines()
            .zip(expected.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(written.lines().count().min(expected.lines().count()));
        panic!(
            "{rel} is not reproduced: first difference at line {}:\n  got      {:?}\n  expected {:?}",
            first + 1,
            written.lines().nth(first),
            expected.lines().nth(first)
        );
    }
}

#[test]
fn the_header_command_reproduces_the_reduced_calibration() {
    // A reduced run of the shipped spec's calibration (3 free groups, 3 starts), committed
    // after two runs in separate processes gave the same bytes.
    reproduces(
        "secaflex_model/tests/fixtures/secaflex-reduced.toml",
        "reduced.toml",
    );
}

#[test]
#[ignore = "the full 32-start calibration, a few seconds of CPU: run with -- --ignored"]
fn the_header_command_reproduces_specs_secaflex_toml() {
    reproduces("specs/secaflex.toml", "secaflex.toml");
}

#[test]
fn calibrating_in_place_keeps_one_header() {
    let fixture = std::fs::read_to_string(format!(
        "{ROOT}/secaflex_model/tests/fixtures/secaflex-reduced.toml"
    ))
    .unwrap();
    let spec = scratch("in-place.toml");
    std::fs::write(&spec, &fixture).unwrap();
    let p = spec.to_str().unwrap();
    let run = secaflex(&[
        "calibrate",
        "--spec",
        p,
        "--targets",
        "specs/targets/secaflex-paper.toml",
        "--free",
        "payload.mass",
        "--starts",
        "1",
        "--out",
        p,
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let again = std::fs::read_to_string(&spec).unwrap();
    assert_eq!(again.matches("# CALIBRATED by").count(), 1, "{again}");
    assert_eq!(
        again
            .matches("# Everything else, comments included")
            .count(),
        1,
        "{again}"
    );
    assert!(
        again.contains("--free payload.mass \\\n#     --starts 1"),
        "the new command"
    );
    assert!(
        !again.contains("FITTED (mass was 6.29); FITTED"),
        "marks not stacked"
    );
    let line = again
        .lines()
        .find(|l| l.contains("FITTED (mass was"))
        .unwrap();
    assert_eq!(line.matches("FITTED").count(), 1, "{line}");
    // Everything below the header is the input's, but for the fitted line.
    let body = |s: &str| -> Vec<String> {
        s.lines()
            .skip_while(|l| l.starts_with('#') || l.is_empty())
            .filter(|l| !l.contains("FITTED (mass was"))
            .filter(|l| !l.starts_with("description"))
            .map(String::from)
            .collect()
    };
    assert_eq!(body(&again), body(&fixture));
}
