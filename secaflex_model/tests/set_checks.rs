//! A value given with `--set` passes the rules the same value passes in a spec file, and a
//! geometry value given with `--set` gives the model of the spec edited to hold it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;

use std::path::PathBuf;

use support::{secaflex, ROOT};

/// The spec the generated models come from.
fn spec_text() -> String {
    std::fs::read_to_string(format!("{ROOT}/specs/secaflex.toml")).unwrap()
}

/// `specs/secaflex.toml` with `from` replaced by `to` (exactly once), written under the
/// target directory as `name`.
fn edited_spec(name: &str, from: &str, to: &str) -> PathBuf {
    let text = spec_text();
    assert_eq!(text.matches(from).count(), 1, "{from:?} must occur once");
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path
}

/// (exit code, stderr) of `secaflex ARGS`.
fn run(args: &[&str]) -> (i32, String) {
    let out = secaflex(args);
    let e = String::from_utf8(out.stderr).unwrap();
    assert!(!e.contains("panicked"), "{args:?}: {e}");
    (out.status.code().unwrap(), e)
}

/// (extra flags, NAME=VALUE, spec text, edited text, spec key, shared wording).
type Case = (
    &'static [&'static str],
    &'static str,
    &'static str,
    &'static str,
    &'static str,
    &'static str,
);

/// Each override the spec would refuse, refused up front with exit 2 naming the flag and the
/// parameter; the same value written in the spec refused with file:line:col and the key; both
/// in the same words (the rule the checker applies to spec values).
#[test]
fn set_values_pass_the_spec_rules() {
    // (extra flags, NAME=VALUE, spec text, edited text, spec key, shared wording)
    let cases: [Case; 7] = [
        (
            &[],
            "link1.ei=-5",
            "ei = 371.0",
            "ei = -5.0",
            "link[0].ei",
            "ei must be > 0 N m², got -5",
        ),
        (
            &[],
            "link1.ei=0",
            "ei = 371.0",
            "ei = 0.0",
            "link[0].ei",
            "ei must be > 0 N m², got 0",
        ),
        (
            // The motor-side inertia is the sum of three spec values, each >= 0.
            &[],
            "joint1.motor_inertia=-1",
            "rotor_inertia = 0.79e-3",
            "rotor_inertia = -1.0",
            "joint[0].rotor_inertia",
            "must be >= 0 kg m², got -1",
        ),
        (
            &[],
            "link1.rotary_inertia_factor=-1",
            "rotary_inertia_factor = 0.309038  #",
            "rotary_inertia_factor = -1.0  #",
            "link[0].rotary_inertia_factor",
            "rotary_inertia_factor must be >= 0, got -1",
        ),
        (
            &[],
            "joint1.gear_ratio=0",
            "gear_ratio = 80.0                 # Table 1\nrotor_inertia = 0.79e-3",
            "gear_ratio = 0.0\nrotor_inertia = 0.79e-3",
            "joint[0].gear_ratio",
            "gear_ratio must be non-zero, got 0",
        ),
        (
            &[],
            "link1.tip_yoke.length=-0.1",
            "tip_yoke = { length = 0.136897,",
            "tip_yoke = { length = -0.1,",
            "link[0].tip_yoke.length",
            "length must be >= 0 m, got -0.1",
        ),
        (
            &["--joints", "flexible"],
            "joint1.torquemeter_stiffness=-1",
            "torquemeter_stiffness = 180000.0",
            "torquemeter_stiffness = -1.0",
            "joint[0].torquemeter_stiffness",
            "torquemeter_stiffness must be > 0 N m/rad, got -1",
        ),
    ];
    for (i, (extra, set, from, to, key, words)) in cases.into_iter().enumerate() {
        let mut args = vec!["datasheet", "--set", set];
        args.extend_from_slice(extra);
        let (code, e) = run(&args);
        let name = set.split('=').next().unwrap();
        assert_eq!(code, 2, "{args:?}: {e}");
        assert_eq!(e.trim().lines().count(), 1, "{e}");
        assert!(e.contains(&format!("--set {set}")), "flag: {e}");
        assert!(e.contains(&format!("parameter {name}")), "parameter: {e}");
        assert!(e.contains(words), "wording {words:?}: {e}");

        let spec = edited_spec(&format!("set-rule-{i}.toml"), from, to);
        let spec_arg = spec.to_str().unwrap();
        let mut args = vec!["datasheet", "--spec", spec_arg];
        args.extend_from_slice(extra);
        let (code, e) = run(&args);
        assert_eq!(code, 1, "{args:?}: {e}");
        assert!(e.contains(&format!("{spec_arg}:")), "file: {e}");
        let after = &e[e.find(&format!("{spec_arg}:")).unwrap() + spec_arg.len() + 1..];
        let mut pos = after.split(':');
        let (line, col) = (pos.next().unwrap(), pos.next().unwrap());
        assert!(
            line.parse::<usize>().is_ok() && col.trim().parse::<usize>().is_ok(),
            "{e}"
        );
        assert!(e.contains(key), "key {key}: {e}");
        assert!(e.contains(words), "wording {words:?}: {e}");
    }
}

/// `convergence` refuses a bad override up front (it once printed a table of garbage).
#[test]
fn convergence_refuses_a_bad_override_up_front() {
    let (code, e) = run(&["convergence", "--set", "link1.ei=-1"]);
    assert_eq!(code, 2, "{e}");
    assert!(
        e.contains("--set link1.ei=-1") && e.contains("ei must be > 0"),
        "{e}"
    );
}

/// The data sheet's JSON without the fields that name where it comes from.
fn datasheet(args: &[&str]) -> serde_json::Value {
    let out = secaflex(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Every number of two JSON values equal within `rel` (relative, 1e-300 floor).
fn assert_close(a: &serde_json::Value, b: &serde_json::Value, rel: f64, at: &str) {
    use serde_json::Value::*;
    match (a, b) {
        (Number(x), Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= rel * x.abs().max(y.abs()).max(1e-300),
                "{at}: {x} vs {y}"
            );
        }
        (Array(x), Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}: lengths");
            for (k, (u, v)) in x.iter().zip(y).enumerate() {
                assert_close(u, v, rel, &format!("{at}[{k}]"));
            }
        }
        (Object(x), Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{at}: keys"
            );
            for (k, u) in x {
                assert_close(u, &y[k], rel, &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

/// A geometry override gives the data sheet of the spec edited to hold it (the body moved off
/// the tip-yoke piece onto the beam, a yoke made longer), for the fictitious joints and the
/// assumed modes. The reference is the runtime derivation of the edited file, an independent
/// derivation of the same physics; the paper's Table 2 pattern does not cover these arms.
#[test]
fn geometry_overrides_give_the_edited_spec() {
    let edits = [
        (
            "payload.position_x=0.5",
            "position = [1.62326, 0.0]",
            "position = [0.5, 0.0]",
        ),
        (
            "link2.tip_yoke.length=0.2",
            "tip_yoke = { length = 0.05,",
            "tip_yoke = { length = 0.2,",
        ),
    ];
    for (i, (set, from, to)) in edits.into_iter().enumerate() {
        let spec = edited_spec(&format!("set-geometry-{i}.toml"), from, to);
        for technique in ["fictitious", "assumed-modes"] {
            let by_set = datasheet(&[
                "datasheet",
                "--json",
                "--technique",
                technique,
                "--set",
                set,
            ]);
            let by_spec = datasheet(&[
                "datasheet",
                "--json",
                "--technique",
                technique,
                "--spec",
                spec.to_str().unwrap(),
            ]);
            assert_close(&by_set, &by_spec, 1e-9, &format!("{set} {technique}"));
        }
    }
    // The body moved onto the beam: the fundamental of the edited spec, not the one of a body
    // left riding on the tip piece (7.16 rad/s before; 8.39 in the edited spec).
    let by_set = datasheet(&["datasheet", "--json", "--set", "payload.position_x=0.5"]);
    let w1 = by_set["free_modes"][1][1].as_f64().unwrap();
    assert!((w1 - 8.39).abs() < 0.01, "{w1}");
}

/// A yoke shortened below its given centre of mass is refused, as the spec refuses it.
#[test]
fn a_yoke_shorter_than_its_centre_of_mass_is_refused() {
    let text = spec_text();
    assert!(text.contains("tip_yoke = { length = 0.05, mass = 0.3,"));
    let spec = edited_spec(
        "set-yoke-com.toml",
        "tip_yoke = { length = 0.05, mass = 0.3,",
        "tip_yoke = { length = 0.05, com = 0.04, mass = 0.3,",
    );
    let (code, e) = run(&[
        "datasheet",
        "--spec",
        spec.to_str().unwrap(),
        "--set",
        "link2.tip_yoke.length=0.03",
    ]);
    assert_eq!(code, 2, "{e}");
    assert!(
        e.contains("--set link2.tip_yoke.length=0.03")
            && e.contains("com must lie within the yoke"),
        "{e}"
    );
}

/// One name given twice, and θ2 given by both flags, are refused naming them.
#[test]
fn ambiguous_overrides_are_refused() {
    let (code, e) = run(&[
        "datasheet",
        "--set",
        "link1.ei=300",
        "--set",
        "link1.ei=400",
    ]);
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("--set link1.ei is given more than once"), "{e}");
    let (code, e) = run(&["datasheet", "--theta2", "10", "--set", "theta2=0.2"]);
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("--theta2") && e.contains("--set theta2"), "{e}");
}

/// A non-finite number is refused with one wording, naming the flag, by every command.
#[test]
fn non_finite_numbers_have_one_message() {
    for args in [
        &["datasheet", "--theta2", "nan"][..],
        &["bode", "--tf", "nj11", "--theta2", "nan"],
        &["basis", "--theta2", "nan"],
        &["compare", "--theta2", "nan"],
        &["convergence", "--theta2", "nan"],
        &["datasheet", "--set", "link1.ei=nan"],
        &["datasheet", "--set", "link1.ei=inf"],
    ] {
        let (code, e) = run(args);
        assert_eq!(code, 2, "{args:?}: {e}");
        assert!(e.contains("is not a finite number"), "{args:?}: {e}");
        assert!(
            e.contains(if args.contains(&"--set") {
                "--set"
            } else {
                "--theta2"
            }),
            "{e}"
        );
    }
}

/// Calibration bounds pass the spec's rules, and a group names each parameter once.
#[test]
fn calibration_bounds_pass_the_spec_rules() {
    let base = [
        "calibrate",
        "--spec",
        "specs/secaflex.toml",
        "--targets",
        "specs/targets/secaflex-paper.toml",
        "--free",
    ];
    let mut args = base.to_vec();
    args.push("link1.ei,link1.ei");
    let (code, e) = run(&args);
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("link1.ei is named more than once"), "{e}");
    let mut args = base.to_vec();
    args.push("link1.rotary_inertia_factor=-1:2");
    let (code, e) = run(&args);
    assert_eq!(code, 2, "{e}");
    assert!(
        e.contains("--free link1.rotary_inertia_factor=-1:2")
            && e.contains("rotary_inertia_factor must be >= 0, got -1"),
        "{e}"
    );
}

/// `generate` with no `--spec` outside the repository says which spec it looked for and how
/// to give one.
#[test]
fn generate_without_a_spec_says_what_it_looked_for() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("no-spec-here");
    std::fs::create_dir_all(&dir).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_secaflex"))
        .arg("generate")
        .current_dir(&dir)
        .output()
        .unwrap();
    let e = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{e}");
    assert!(
        e.contains("specs/secaflex.toml") && e.contains("--spec FILE"),
        "{e}"
    );
}

/// Output extensions are matched in any case.
#[test]
fn output_extensions_in_any_case() {
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("bode-upper.SVG");
    let _ = std::fs::remove_file(&path);
    let (code, e) = run(&["bode", "--tf", "nj11", "--out", path.to_str().unwrap()]);
    assert_eq!(code, 0, "{e}");
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.contains("<svg"), "an SVG file");
}

/// `study --out` somewhere it cannot write fails at once, before the study runs (a regular
/// file stands where the directory should be).
#[test]
fn study_checks_its_output_before_computing() {
    let file = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("study-out-is-a-file");
    std::fs::write(&file, "not a directory").unwrap();
    let out = file.join("report");
    let start = std::time::Instant::now();
    let (code, e) = run(&["study", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 1, "{e}");
    assert!(
        e.contains("cannot create") && e.contains("study-out-is-a-file"),
        "{e}"
    );
    assert!(
        start.elapsed() < std::time::Duration::from_secs(5),
        "it ran the study first"
    );
}
