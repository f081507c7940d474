//! Hostile and extreme command lines: each finishes quickly with a bounded result or a
//! one-line error that says why, never a panic, a hang or a silently short answer.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;

use std::time::{Duration, Instant};

/// A run still going after this long is taken for a hang (or a runaway computation) and
/// killed. A guard, far above what any case takes (the figures per case are measured, not
/// asserted: timing belongs to benchmarks), so a loaded machine does not make it fail.
const HANG: Duration = Duration::from_secs(300);

/// Runs `secaflex ARGS`, which must end (within [`HANG`]) without a panic; (exit code, stdout,
/// stderr).
fn bounded(args: &[&str]) -> (i32, String, String) {
    use std::io::Read;
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_secaflex"))
        .args(args)
        .current_dir(support::ROOT)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Drained while the command runs, so a long output cannot block it.
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut s = String::new();
            r.read_to_string(&mut s).unwrap();
            s
        })
    };
    let out = drain(Box::new(child.stdout.take().unwrap()));
    let err = drain(Box::new(child.stderr.take().unwrap()));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > HANG {
            let _ = child.kill();
            panic!("{args:?} still running after {HANG:?}: a hang");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let code = status.code().expect("exited, not killed");
    let (o, e) = (out.join().unwrap(), err.join().unwrap());
    assert!(!e.contains("panicked"), "{args:?}: {e}");
    assert_ne!(code, 101, "{args:?}: {e}");
    (code, o, e)
}

/// The one-line error of a failing command.
fn one_line_error(args: &[&str]) -> String {
    let (code, _, e) = bounded(args);
    assert_ne!(code, 0, "{args:?} must fail");
    assert_eq!(e.trim().lines().count(), 1, "{args:?}: {e}");
    e
}

/// Once "capacity overflow" (1e±160) and 60 s / 13.6 GB (1e±100): now bounded, no
/// non-finite number in the output.
#[test]
fn bode_over_huge_spans_is_bounded() {
    for (lo, hi) in [("1e-160", "1e160"), ("1e-100", "1e100")] {
        let (code, out, _) = bounded(&["bode", "--tf", "nj11", "--wmin", lo, "--wmax", hi]);
        if code == 0 {
            // The grid's bound (analysis::bode::MAX_POINTS): what keeps time and memory finite.
            let lines = out.lines().count();
            assert!(lines > 10 && lines <= secaflex_model::analysis::bode::MAX_POINTS + 10);
            let low = out.to_lowercase();
            assert!(
                !low.contains("inf") && !low.contains("nan"),
                "non-finite output"
            );
        }
    }
}

/// `/dev/zero` (once read until the memory ran out), a directory and a file over 16 MiB are
/// refused before reading, as specs and as targets files, naming the file and the reason.
#[test]
fn non_regular_and_huge_input_files_are_refused_before_reading() {
    let big = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("huge-spec.toml");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(17 << 20).unwrap();
    drop(f);
    let big = big.to_str().unwrap();
    for (path, reason) in [
        ("/dev/zero", "not a regular file"),
        ("specs", "not a regular file"),
        (big, "16 MiB"),
    ] {
        let e = one_line_error(&["datasheet", "--spec", path]);
        assert!(e.contains(path) && e.contains(reason), "{e}");
        let e = one_line_error(&[
            "calibrate",
            "--spec",
            "specs/secaflex-physical.toml",
            "--targets",
            path,
            "--free",
            "payload.mass",
        ]);
        assert!(e.contains(path) && e.contains(reason), "{e}");
    }
    std::fs::remove_file(big).unwrap();
}

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, e) = bounded(args);
    assert_eq!(code, 0, "{args:?}: {e}");
    serde_json::from_str(&out).unwrap()
}

/// The moduli of a root list `[[re, im], …]` (both members of each pair).
fn moduli(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| r[0].as_f64().unwrap().hypot(r[1].as_f64().unwrap()))
        .collect()
}

/// Every root set of the data sheet with rigid joints has n − 2 pairs (2 n roots minus the
/// two rigid modes): none silently dropped when the stiffness spread is large.
fn assert_full_counts(v: &serde_json::Value, pairs: usize, what: &str) {
    let free = moduli(&v["free_modes"]).len();
    assert_eq!(free, 2 * pairs, "{what}: free modes");
    for set in ["nj11", "nj22"] {
        assert_eq!(moduli(&v["zeros"][set]).len(), 2 * pairs, "{what}: {set}");
    }
    for j in ["joint1", "joint2"] {
        assert_eq!(
            moduli(&v["locked"][j]["free_modes"]).len(),
            2 * pairs,
            "{what}: locked {j}"
        );
    }
}

/// With link1 stiffened to EI = 1e8 N m² the fundamental (14.81 rad/s by the exact model)
/// was taken for a rigid mode with 32 springs (63 of 64 modes) and 64 (3 lost). The rigid
/// count now comes from the structure: every mode is there, and the fundamental agrees with
/// the exact distributed-parameter model (an independent method) to the fictitious joints'
/// discretisation error (under 1 % at 32 springs on the default spec).
#[test]
fn a_stiff_link_keeps_every_mode() {
    let exact = json(&[
        "datasheet",
        "--technique",
        "exact",
        "--json",
        "--set",
        "link1.ei=1e8",
    ]);
    let fundamental = moduli(&exact["free_modes"])[0];
    for springs in ["32", "64"] {
        let v = json(&[
            "datasheet",
            "--json",
            "--spec",
            "specs/secaflex.toml",
            "--springs",
            springs,
            "--set",
            "link1.ei=1e8",
        ]);
        let n: usize = springs.parse().unwrap();
        assert_full_counts(&v, 2 * n, &format!("{springs} springs"));
        let got = moduli(&v["free_modes"])[0];
        assert!(
            (got / fundamental - 1.0).abs() < 0.01,
            "{springs} springs: fundamental {got} against the exact {fundamental}"
        );
    }
}

/// A stiffness spread of 1e12 (link1.ei = 1e12, link2.ei = 2): every mode, or an error that
/// says the rigid and flexible modes cannot be told apart (once 3 of 4 modes, silently).
#[test]
fn an_extreme_stiffness_spread_gives_every_mode_or_says_why() {
    let args = [
        "datasheet",
        "--json",
        "--spec",
        "specs/secaflex.toml",
        "--set",
        "link1.ei=1e12",
        "--set",
        "link2.ei=2",
    ];
    let (code, out, e) = bounded(&args);
    if code == 0 {
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_full_counts(&v, 4, "EI spread 1e12");
    } else {
        assert!(e.contains("cannot be told"), "{e}");
    }
}

/// The exact model with a very stiff link 1 (EI = 1e10 N m², once a spurious ±0.0005j root:
/// a rigid mode whose sign the inertia count lost under the stiff link's round-off) tends to
/// the arm with a rigid link 1. Checked against the fictitious joints on the same stiff link 1
/// (8 springs: link 1's springs then only add modes far above, the low modes are those of
/// link 2 on a rigid link 1, to the springs' discretisation error, under 1 %).
#[test]
fn exact_model_with_a_very_stiff_link_tends_to_the_rigid_link() {
    let v = json(&[
        "datasheet",
        "--technique",
        "exact",
        "--json",
        "--set",
        "link1.ei=1e10",
    ]);
    assert_full_counts(&v, 4, "exact, link1.ei = 1e10");
    let b = moduli(&v["free_modes"]);
    assert!(b[0] > 1.0, "no spurious low root: {b:?}");
    let f = json(&[
        "datasheet",
        "--json",
        "--spec",
        "specs/secaflex.toml",
        "--springs",
        "8",
        "--set",
        "link1.ei=1e10",
    ]);
    let f = moduli(&f["free_modes"]);
    for (x, y) in b.iter().zip(&f).step_by(2).take(2) {
        assert!(
            (x / y - 1.0).abs() < 0.01,
            "exact {b:?} against fictitious {f:?}"
        );
    }
}

/// Every zero set of the free arm with rigid joints has `n − 2` values of s² besides the
/// origin, finite or at infinity: the reduced pencil is (n − 1)-square, and the rigid-body
/// residue `cᵀΦᵣΦᵣᵀb` of every transfer from a joint torque is non-zero (the torque turns the
/// arm, every sensor sees it), so exactly `r − 1 = 1` of its values is at the origin (from the
/// modal expansion, `G(s) ≈ cᵀΦᵣΦᵣᵀb / s²` near the origin; for the colocated sets the joint's own rigid mode is locked away and the other one is at the
/// origin). With link 1 stiffened to EI = 1e8 the lowest non-colocated zeros were once
/// taken for zeros at the origin (a threshold relative to the shift); they must all be there.
fn assert_every_zero(v: &serde_json::Value, what: &str) {
    let n = v["n_dof"].as_u64().unwrap() as usize;
    for set in ["nj11", "nj12", "nj22", "ne1", "ne2"] {
        let finite = moduli(&v["zeros"][set]).len() / 2;
        let inf = v["zeros_at_infinity"][set].as_u64().unwrap() as usize;
        assert_eq!(
            finite + inf,
            n - 2,
            "{what}: {set} ({finite} + {inf} at infinity)"
        );
    }
}

#[test]
fn a_stiff_link_keeps_every_non_colocated_zero() {
    for springs in ["32", "64"] {
        let v = json(&[
            "datasheet",
            "--json",
            "--spec",
            "specs/secaflex.toml",
            "--springs",
            springs,
            "--set",
            "link1.ei=1e8",
        ]);
        assert_every_zero(&v, &format!("{springs} springs, link1.ei = 1e8"));
    }
}

/// With link1.ei = 1e12 and link2.ei = 2 (a stiffness spread of 1e12) the shift-invert
/// threshold at the origin once took ne1's lowest zero for one at the origin. The number at
/// the origin now comes from the structure (`r − 1` when the rigid residue is not zero, see
/// `assert_every_zero`): every zero is kept (the generated path), or the command says that the
/// zero at the origin cannot be told from the lowest finite one (the evaluator: |s²| = 2.2e-3
/// against 7.9 — the lowest zero would carry that round-off).
#[test]
fn an_extreme_stiffness_spread_keeps_every_non_colocated_zero() {
    for spec in [&["--spec", "specs/secaflex.toml"][..], &[]] {
        let mut args = vec!["datasheet", "--json"];
        args.extend_from_slice(spec);
        args.extend_from_slice(&["--set", "link1.ei=1e12", "--set", "link2.ei=2"]);
        let (code, out, e) = bounded(&args);
        // The condensed fixed-size path factors the zeros at the origin out exactly.
        if spec.is_empty() {
            assert_eq!(code, 0, "{args:?}: {e}");
        }
        if code == 0 {
            let v: serde_json::Value = serde_json::from_str(&out).unwrap();
            assert_every_zero(&v, &format!("{args:?}"));
        } else {
            assert!(e.contains("cannot be told"), "{e}");
        }
    }
}

/// A body far beyond its link's end (x = 50 m on link 2, 1.53 m from joint to tip yoke end)
/// is refused by `--set` and by calibration bounds with the spec's rule, naming the parameter.
#[test]
fn a_body_off_its_link_is_refused_everywhere() {
    let e = one_line_error(&["datasheet", "--set", "payload.position_x=50"]);
    assert!(
        e.contains("payload.position_x") && e.contains("off link2"),
        "{e}"
    );
    let e = one_line_error(&[
        "calibrate",
        "--spec",
        "specs/secaflex-physical.toml",
        "--targets",
        "specs/targets/secaflex-paper.toml",
        "--free",
        "payload.position_x=1.2:60",
    ]);
    assert!(
        e.contains("payload.position_x") && e.contains("off link2"),
        "{e}"
    );
}

/// The transfers of a `datasheet --json`, free and with each joint locked: (locked joint,
/// input, output) → the transfer's JSON.
fn all_transfers(v: &serde_json::Value) -> Vec<(String, serde_json::Value)> {
    let name = |l: &str, t: &serde_json::Value| format!("{l}{} → {}", t["input"], t["output"]);
    let mut out: Vec<(String, serde_json::Value)> = v["transfers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| (name("", t), t.clone()))
        .collect();
    for (joint, l) in v["locked"].as_object().unwrap() {
        for t in l["transfers"].as_array().unwrap() {
            out.push((name(&format!("{joint} locked: "), t), t.clone()));
        }
    }
    out
}

/// The first-quadrant roots of a transfer's `zeros` (one per ± pair or quadruple).
fn first_quadrant(t: &serde_json::Value) -> Vec<(f64, f64)> {
    let mut r: Vec<(f64, f64)> = t["zeros"]
        .as_array()
        .unwrap()
        .iter()
        .map(|z| (z[0].as_f64().unwrap(), z[1].as_f64().unwrap()))
        .filter(|&(re, im)| re >= 0.0 && im >= 0.0)
        .collect();
    r.dedup();
    r
}

/// Once printed as if exact: the far zeros of a flexible-joint model that the generated and
/// the runtime paths (matrices equal to round-off) put in different places — here, with link
/// 1 made 2.7e5 times stiffer at θ2 = 90°, the ±7e8j pair of Γ1 → ω (free and with joint 2
/// locked). (The case this test used first, nj12's ±5.21e6j with
/// `joint2.motor_inertia=1e-6`, was a pair at infinity that round-off made finite on one
/// path: both paths now count it at infinity, from the pencil's exactly zero column.) The
/// independent reference is
/// the other path: every zero that moves by more than 1e-4 between the two paths (whose
/// matrices differ by ~1e-12, about 1e4 times the round-off between the check's two solves
/// flagged from 1e-8), or exists on one only, must be listed in `ill_conditioned` on the path
/// that prints it; and the shipped 2-spring model, whose zeros both paths agree on to ~1e-12,
/// lists none.
#[test]
fn zeros_that_move_between_the_two_paths_are_flagged_ill_conditioned() {
    let run = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["datasheet", "--json"];
        args.extend_from_slice(extra);
        let (code, out, e) = bounded(&args);
        assert_eq!(code, 0, "{args:?}: {e}");
        serde_json::from_str(&out).unwrap()
    };
    let set = [
        "--joints",
        "flexible",
        "--theta2",
        "90",
        "--set",
        "link1.ei=1e8",
    ];
    let generated = run(&set);
    let runtime = run(&[&set[..], &["--spec", "specs/secaflex.toml"]].concat());
    let close =
        |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1) <= 1e-4 * a.0.hypot(a.1);
    let mut moved = 0;
    for ((name, a), (_, b)) in all_transfers(&generated)
        .iter()
        .zip(all_transfers(&runtime))
    {
        let (za, zb) = (first_quadrant(a), first_quadrant(&b));
        for (t, z, other) in [(a, &za, &zb), (&b, &zb, &za)] {
            let flagged = first_quadrant(&serde_json::json!({
                "zeros": t["ill_conditioned"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|u| u["root"].clone())
                    .collect::<Vec<_>>()
            }));
            for &r in z {
                if !other.iter().any(|&o| close(r, o)) {
                    moved += 1;
                    assert!(
                        flagged.iter().any(|&f| close(r, f)),
                        "{name}: {r:?} moves between the paths but is not flagged: {}",
                        t["ill_conditioned"]
                    );
                }
            }
        }
    }
    assert!(
        moved >= 1,
        "the case no longer shows moving zeros ({moved})"
    );
    for (name, t) in all_transfers(&run(&[])) {
        assert_eq!(t["ill_conditioned"], serde_json::json!([]), "{name}");
    }
}

/// `basis --springs 256` (514 DOF) once said "joint 1 is at a node" of a ~8e5 rad/s mode after
/// 45 s and 1.7 GB. Now (numeric derivation at that size: 1.5 s, 146 MB in the test profile)
/// it either normalises every mode or says, in one line, that rounding cannot tell — never
/// that there is a node.
#[test]
fn the_modal_basis_at_256_springs_says_what_rounding_cannot_tell() {
    let args = ["basis", "--spec", "specs/secaflex.toml", "--springs", "256"];
    let (code, _, e) = bounded(&args);
    if code != 0 {
        assert_eq!(e.trim().lines().count(), 1, "{e}");
        assert!(e.contains("as far as rounding can tell"), "{e}");
    }
}

/// Once "flexible mode k … is not excited by Γ1 (joint 1 is at a node)" on very stiff links
/// (a numerical artefact: the high modes barely move joint 1 or its motor, and do). The node
/// test is now relative to the mode's own shape and the input, so every mode is normalised:
/// `B[k, Γ1] = 1` for each flexible mode, and the residues `C[θ1, k] B[k, Γ1]`, which the
/// §3.3 scaling leaves unchanged, equal the mass-normalised basis's.
#[test]
fn very_stiff_links_keep_every_mode_of_the_modal_basis() {
    let stiff = ["--set", "link1.ei=1e12", "--set", "link2.ei=1e12"];
    for extra in [&["--joints", "flexible"][..], &["--springs", "16"][..]] {
        let mut args = vec!["basis", "--json"];
        args.extend(extra);
        args.extend(stiff);
        let (code, out, err) = bounded(&args);
        assert_eq!(code, 0, "{args:?}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let (n, rigid) = (
            v["n_dof"].as_u64().unwrap() as usize,
            v["rigid"].as_u64().unwrap() as usize,
        );
        assert_eq!(v["omega"].as_array().unwrap().len(), n, "{args:?}");
        let at = |basis: &str, m: &str, i: usize, j: usize| v[basis][m][i][j].as_f64().unwrap();
        for k in rigid..n {
            assert_eq!(at("normalised", "b", k, 0), 1.0, "{args:?}: mode {k}");
            let r0 = at("mass_normalised", "c", 0, k) * at("mass_normalised", "b", k, 0);
            let r1 = at("normalised", "c", 0, k) * at("normalised", "b", k, 0);
            assert!(
                (r0 - r1).abs() <= 1e-9 * r0.abs(),
                "{args:?}: mode {k}: {r0} vs {r1}"
            );
        }
    }
}
