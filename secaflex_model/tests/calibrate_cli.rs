//! `secaflex calibrate` as a user runs it: a small fit that recovers known parameters from
//! targets the model computed at those values, the printed residual table, the written spec,
//! and bad command lines and targets files.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;
use support::{secaflex, ROOT};

use std::fmt::Write as _;
use std::path::PathBuf;

use modelgen::Technique;
use secaflex_model::analysis::roots::Quoted;
use secaflex_model::calibrate::targets::RootSet;
use secaflex_model::model::dynamic::DynamicModel;
use secaflex_model::Tolerances;

fn scratch(name: &str) -> PathBuf {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("secaflex-calibrate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A targets file with every imaginary or real pair of the paper's seven sets, computed from
/// the physical spec with `changes` applied.
fn synthetic_targets(changes: &[(&str, f64)]) -> String {
    let arm = modelgen::parse_file(format!("{ROOT}/specs/secaflex-physical.toml")).unwrap();
    let mut m = DynamicModel::new(&arm, Technique::Fictitious { springs: 2 }).unwrap();
    for (n, v) in changes {
        m.params.set(n, *v).unwrap();
    }
    let r = m.report(&Tolerances::default()).unwrap();
    let mut t = String::from("# synthetic: the physical spec's own roots at known parameters\n");
    for set in [
        RootSet::FreeModes,
        RootSet::Nj11,
        RootSet::Nj22,
        RootSet::Ne1,
        RootSet::Ne2,
        RootSet::Locked2Nj11,
        RootSet::Locked2Ne1,
    ] {
        for q in &set.of(&r).quoted {
            let kind = match q {
                Quoted::Imaginary(_) => "imaginary",
                Quoted::Real(_) => "real",
                Quoted::Complex(..) => continue,
            };
            let _ = writeln!(
                t,
                "[[target]]\nset = \"{}\"\nvalue = {:?}\ntype = \"{kind}\"",
                set.name(),
                q.modulus()
            );
        }
    }
    t.push_str("[model]\nsprings = 2\ntheta2_deg = 0.0\n");
    t
}

#[test]
fn recovers_known_parameters_and_prints_the_table() {
    let truth = [("payload.mass", 4.2), ("elbow.inertia", 0.12)];
    let targets = scratch("synthetic.toml");
    std::fs::write(&targets, synthetic_targets(&truth)).unwrap();
    let out_spec = scratch("calibrated.toml");
    let out = secaflex(&[
        "calibrate",
        "--spec",
        "specs/secaflex-physical.toml",
        "--targets",
        targets.to_str().unwrap(),
        "--free",
        "payload.mass",
        "--free",
        "elbow.inertia",
        "--starts",
        "2",
        "--out",
        out_spec.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "{}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The residual table: a header, one row per target with the type check, the summary.
    assert!(
        stdout
            .contains("set                        rank     target         fitted     error  type"),
        "{stdout}"
    );
    let rows = stdout
        .lines()
        .filter(|l| l.trim_end().ends_with("  ok"))
        .count();
    assert_eq!(rows, 28, "{stdout}");
    assert!(stdout.contains("type mismatches: 0"), "{stdout}");
    assert!(stdout.contains("rms error 0.000 %"), "{stdout}");
    // The parameter table with 1-σ.
    let line = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("payload.mass"))
        .unwrap();
    assert!(line.contains('±'), "{line}");
    // The written spec: parses, holds the recovered values, says where it comes from.
    let written = std::fs::read_to_string(&out_spec).unwrap();
    assert!(written
        .starts_with("# CALIBRATED by `secaflex calibrate` from specs/secaflex-physical.toml"));
    assert!(
        written.contains("--free payload.mass"),
        "the command to reproduce it"
    );
    assert!(
        written.contains("# FITTED (mass was 6.29); kg, CHOSEN"),
        "{written}"
    );
    let arm = modelgen::parse_file(&out_spec).unwrap();
    for (n, v) in truth {
        let got = arm.params[arm.param(n).unwrap().0].default;
        assert!((got - v).abs() <= 1e-5 * v, "{n}: {got} vs {v}");
    }
    // Everything not fitted is the physical spec's, byte for byte below the header.
    let physical = std::fs::read_to_string(format!("{ROOT}/specs/secaflex-physical.toml")).unwrap();
    let kept = physical
        .lines()
        .filter(|l| {
            !l.contains("mass = 6.29")
                && !l.contains("inertia = 0.05")
                && !l.starts_with("description")
        })
        .filter(|l| !written.lines().any(|w| w == *l))
        .collect::<Vec<_>>();
    assert!(kept.is_empty(), "lines lost: {kept:?}");
}

#[test]
fn bad_command_lines_exit_2_with_one_line() {
    for args in [
        &[
            "calibrate",
            "--spec",
            "specs/secaflex-physical.toml",
            "--targets",
            "specs/targets/secaflex-paper.toml",
            "--free",
            "nope.mass",
        ][..],
        &[
            "calibrate",
            "--spec",
            "specs/secaflex-physical.toml",
            "--targets",
            "specs/targets/secaflex-paper.toml",
            "--free",
            "elbow.mass=3",
        ],
        &[
            "calibrate",
            "--spec",
            "specs/secaflex-physical.toml",
            "--targets",
            "specs/targets/secaflex-paper.toml",
            "--free",
            "elbow.mass=-1:4",
        ],
        &[
            "calibrate",
            "--spec",
            "specs/secaflex-physical.toml",
            "--targets",
            "specs/targets/secaflex-paper.toml",
            "--free",
            "elbow.mass,link1.ei",
        ],
        &[
            "calibrate",
            "--spec",
            "specs/secaflex-physical.toml",
            "--targets",
            "specs/targets/secaflex-paper.toml",
            "--free",
            "theta2",
        ],
        &[
            "calibrate",
            "--spec",
            "specs/secaflex-physical.toml",
            "--targets",
            "specs/targets/secaflex-paper.toml",
            "--free",
            "elbow.mass",
            "--free",
            "elbow.mass",
        ],
        &[
            "calibrate",
            "--spec",
            "specs/secaflex-physical.toml",
            "--targets",
            "specs/targets/secaflex-paper.toml",
        ],
        &[
            "calibrate",
            "--spec",
            "specs/secaflex-physical.toml",
            "--targets",
            "specs/targets/secaflex-paper.toml",
            "--free",
            "elbow.mass",
            "--starts",
            "0",
        ],
    ] {
        let out = secaflex(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.starts_with("error:"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        if !args.contains(&"--starts") && args.len() > 5 {
            assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        }
    }
}

#[test]
fn bad_targets_files_name_file_line_and_key() {
    let cases = [
        (
            "[[target]]\nset = \"ne3\"\nvalue = 1.0\ntype = \"real\"\n",
            ":2:7: target[0].set: unknown set \"ne3\"",
        ),
        (
            "[[target]]\nset = \"ne1\"\nvalue = 0.0\ntype = \"real\"\n",
            ":3:9: target[0].value: value must be a finite modulus > 0 rad/s, got 0",
        ),
        (
            "[[target]]\nset = \"ne1\"\nvalue = 1.0\ntype = \"complex\"\n",
            ":4:8: target[0].type: unknown type \"complex\"",
        ),
        (
            "[[target]]\nset = \"ne1\"\nvalue = 1.0\ntype = \"real\"\n[model]\nsprings = 0\n",
            ":6:11: model.springs: springs must be between 1 and 256",
        ),
        (
            "[[target]]\nset = \"ne1\"\nvalue = 1.0\nkind = \"real\"\n",
            ":4:1: target[0]",
        ),
    ];
    for (i, (text, expected)) in cases.iter().enumerate() {
        let path = scratch(&format!("bad{i}.toml"));
        std::fs::write(&path, text).unwrap();
        let out = secaflex(&[
            "calibrate",
            "--spec",
            "specs/secaflex-physical.toml",
            "--targets",
            path.to_str().unwrap(),
            "--free",
            "elbow.mass",
        ]);
        assert_eq!(out.status.code(), Some(1), "{text}");
        let err = String::from_utf8(out.stderr).unwrap();
        let want = format!("error: {}{expected}", path.display());
        assert!(err.starts_with(&want), "{err}\nwanted {want}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
    // A missing file names it.
    let out = secaflex(&[
        "calibrate",
        "--spec",
        "specs/secaflex-physical.toml",
        "--targets",
        "specs/targets/none.toml",
        "--free",
        "elbow.mass",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8(out.stderr)
        .unwrap()
        .starts_with("error: specs/targets/none.toml: cannot read"));
}
