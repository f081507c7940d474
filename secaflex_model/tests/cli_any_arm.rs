//! `secaflex datasheet` on arms other than SECAFLEX: specs/one-link.toml and
//! specs/three-link.toml with every technique, `--lock`, the refusals, `params --spec`.
//!
//! References: the pairs are the specs' own joints × sensors (written out here from the spec
//! files); the colocated zeros of a rigid joint equal the free modes with that joint locked
//! (the zeros of θk/Γk are the roots of the determinant with row and column k removed, i.e.
//! the locked system's characteristic equation: the paper's "nj11 = free modes, joint 1
//! locked"), an identity the code computes by two different pencils.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;

use serde_json::Value;
use support::{json, secaflex};

const ONE: &str = "specs/one-link.toml";
const THREE: &str = "specs/three-link.toml";

/// The technique flags tried on each spec (the assumed modes with both shape families: their
/// tip-position rows). The exact model's sets are checked in `lock_gives_the_locked_entry` and
/// against independent references in tests/tests/exact_one_link.rs and exact_chain.rs.
const TECHNIQUES: [&[&str]; 7] = [
    &[],
    &["--springs", "4"],
    &["--technique", "polynomial"],
    &["--technique", "polynomial", "--reduce", "project"],
    &["--technique", "assumed-modes"],
    &[
        "--technique",
        "assumed-modes",
        "--shapes",
        "loaded",
        "--modes",
        "3",
    ],
    &["--joints", "flexible"],
];

fn sheet(spec: &str, extra: &[&str]) -> Value {
    let mut args = vec!["datasheet", "--spec", spec, "--json"];
    args.extend_from_slice(extra);
    json(&args)
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap().to_string())
        .collect()
}

fn moduli(v: &Value) -> Vec<f64> {
    let mut m: Vec<f64> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|z| z[0].as_f64().unwrap().hypot(z[1].as_f64().unwrap()))
        .collect();
    m.sort_by(f64::total_cmp);
    m
}

/// Every input × output pair in spec order (inputs outer), and in each locked entry the
/// other joints × the outputs that do not read the locked joint.
fn check_pairs(v: &Value, joints: &[&str], outputs: &[&str], reads: &[Option<&str>], what: &str) {
    let inputs: Vec<String> = joints.iter().map(|j| format!("{j}.torque")).collect();
    assert_eq!(strings(&v["inputs"]), inputs, "{what}");
    assert_eq!(strings(&v["outputs"]), outputs, "{what}");
    let pairs = |t: &Value| -> Vec<(String, String)> {
        t.as_array()
            .unwrap()
            .iter()
            .map(|t| {
                assert!(
                    t["zeros"].is_array() && t["zeros_at_infinity"].is_u64(),
                    "{what}"
                );
                (
                    t["input"].as_str().unwrap().into(),
                    t["output"].as_str().unwrap().into(),
                )
            })
            .collect()
    };
    let expect = |skip: Option<&str>| -> Vec<(String, String)> {
        let mut e = Vec::new();
        for j in joints.iter().filter(|j| Some(**j) != skip) {
            for (o, r) in outputs.iter().zip(reads) {
                if skip.is_none() || *r != skip {
                    e.push((format!("{j}.torque"), o.to_string()));
                }
            }
        }
        e
    };
    assert_eq!(pairs(&v["transfers"]), expect(None), "{what}");
    for j in joints {
        let l = &v["locked"][j];
        assert!(l["free_modes"].is_array(), "{what}: locked.{j}");
        assert_eq!(
            pairs(&l["transfers"]),
            expect(Some(j)),
            "{what}: locked.{j}"
        );
    }
}

/// The colocated zeros of each joint equal its locked free modes (rigid joints).
fn check_colocated(v: &Value, joints: &[&str], encoders: &[&str], what: &str) {
    for (j, e) in joints.iter().zip(encoders) {
        let t = v["transfers"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["input"] == format!("{j}.torque").as_str() && t["output"] == *e)
            .unwrap();
        let (z, f) = (moduli(&t["zeros"]), moduli(&v["locked"][j]["free_modes"]));
        assert!(!z.is_empty(), "{what}: {j} → {e} has no zeros");
        assert_eq!(z.len(), f.len(), "{what}: {j}");
        for (a, b) in z.iter().zip(&f) {
            assert!(
                (a - b).abs() <= 1e-6 * b,
                "{what}: {j} → {e} zero {a} vs locked mode {b}"
            );
        }
    }
}

#[test]
fn one_link_datasheet_lists_every_pair_with_every_technique() {
    // The hub has no gear or torquemeter stiffness: flexible joints are refused for it.
    for t in TECHNIQUES.iter().filter(|t| !t.contains(&"flexible")) {
        let v = sheet(ONE, t);
        let what = format!("one-link {t:?}");
        check_pairs(
            &v,
            &["hub"],
            &["hub_angle", "tip"],
            &[Some("hub"), None],
            &what,
        );
        assert!(v.get("theta2_deg").is_none(), "{what}: no joint 2");
        assert!(v["rigid_inertia"]["hub"].as_f64().unwrap() > 0.05, "{what}");
        if !t.contains(&"flexible") {
            check_colocated(&v, &["hub"], &["hub_angle"], &what);
        }
    }
}

#[test]
fn three_link_datasheet_lists_every_pair_with_every_technique() {
    let joints = ["shoulder", "elbow", "wrist"];
    for t in TECHNIQUES {
        let v = sheet(THREE, t);
        let what = format!("three-link {t:?}");
        // Rigid-joint models leave the torquemeters out; the spec has none.
        check_pairs(
            &v,
            &joints,
            &["q1", "q2", "q3", "tip", "tip_rate"],
            &[Some("shoulder"), Some("elbow"), Some("wrist"), None, None],
            &what,
        );
        assert_eq!(v["theta2_deg"], 30.0, "{what}");
        assert_eq!(v["configuration_deg"]["elbow"], 30.0, "{what}");
        assert_eq!(v["configuration_deg"]["wrist"], -45.0, "{what}");
        if !t.contains(&"flexible") {
            check_colocated(&v, &joints, &["q1", "q2", "q3"], &what);
        }
    }
}

#[test]
fn lock_gives_the_locked_entry() {
    let exact = &["--technique", "exact"][..];
    for (spec, joint, t) in [
        (ONE, "hub", &[][..]),
        (THREE, "elbow", &[][..]),
        (THREE, "wrist", &["--technique", "polynomial"][..]),
        ("specs/secaflex.toml", "joint1", &[][..]),
        ("specs/secaflex.toml", "joint2", exact),
    ] {
        {
            let full = sheet(spec, t);
            let mut args = t.to_vec();
            args.extend(["--lock", joint]);
            let locked = sheet(spec, &args);
            let what = format!("{spec} {t:?} --lock {joint}");
            assert_eq!(
                locked["free_modes"], full["locked"][joint]["free_modes"],
                "{what}"
            );
            assert_eq!(
                locked["transfers"], full["locked"][joint]["transfers"],
                "{what}"
            );
            assert_eq!(locked["locks"][0], joint, "{what}");
        }
    }
}

fn fails(args: &[&str], code: i32) -> String {
    let out = secaflex(args);
    assert_eq!(out.status.code(), Some(code), "{args:?}");
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    err
}

#[test]
fn bad_lock_is_refused_listing_the_joints() {
    let err = fails(&["datasheet", "--spec", THREE, "--lock", "knee"], 2);
    assert!(
        err.contains("--lock knee") && err.contains("shoulder, elbow, wrist"),
        "{err}"
    );
    let err = fails(&["datasheet", "--lock", "hub"], 2);
    assert!(err.contains("joint1, joint2"), "{err}");
}

#[test]
fn more_than_six_links_is_refused_naming_the_spec() {
    // A chain of 7 uniform links, each joint at the end of the previous link.
    let mut spec = String::from("name = \"seven\"\n");
    for k in 1..=7 {
        spec += &format!("[[link]]\nname = \"l{k}\"\nlength = 0.3\nei = 10.0\nmass = 0.1\n");
    }
    for k in 1..=7 {
        spec += &format!("[[joint]]\nname = \"j{k}\"\ngear_ratio = 1.0\nrotor_inertia = 0.001\n");
    }
    spec += "[[sensor]]\nname = \"q1\"\nkind = \"encoder\"\njoint = \"j1\"\n";
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("seven-links.toml");
    std::fs::write(&path, spec).unwrap();
    let p = path.to_str().unwrap();
    for t in [&[][..], &["--technique", "exact"][..]] {
        let mut args = vec!["datasheet", "--spec", p];
        args.extend_from_slice(t);
        let err = fails(&args, 1);
        assert!(
            err.contains("seven-links.toml") && err.contains("1 to 6 links") && err.contains("7"),
            "{err}"
        );
    }
}

#[test]
fn params_lists_a_specs_runtime_parameters() {
    let v = json(&["params", "--spec", THREE, "--json"]);
    // The spec's configuration angles, in radians (30° and −45°).
    let p = &v["params"];
    assert!((p["theta2"].as_f64().unwrap() - 30f64.to_radians()).abs() < 1e-15);
    assert!((p["theta3"].as_f64().unwrap() + 45f64.to_radians()).abs() < 1e-15);
    assert_eq!(p["payload.mass"], 0.5);
    let names: Vec<&str> = v["models"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert!(names.contains(&"fictitious2"), "{names:?}");
    let text = support::ok(&["params", "--spec", ONE]);
    assert!(
        text.contains("hub.rotor_inertia") || text.contains("hub."),
        "{text}"
    );
}

#[test]
fn text_sheet_has_a_section_per_transfer() {
    let text = support::ok(&["datasheet", "--spec", ONE]);
    for title in [
        "hub.torque → hub_angle",
        "hub.torque → tip",
        "hub locked: free modes",
    ] {
        assert!(text.contains(title), "{title}: {text}");
    }
    // SECAFLEX: the paper's sections stay, the transfers carry the paper's names.
    let text = support::ok(&["datasheet"]);
    for title in [
        "Joint 1 zeros (nj11)",
        "joint1.torque → theta1 (nj11)",
        "joint2.torque → omega (ne2)",
        "joint1 locked: joint2.torque → omega (ne^l)",
    ] {
        assert!(text.contains(title), "{title}: {text}");
    }
}

/// One modulus per ± pair (the root lists hold both members).
fn pair_moduli(v: &Value) -> Vec<f64> {
    let mut m = moduli(v);
    m.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs());
    m
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn close(a: &[f64], b: &[f64], rel: f64, what: &str) {
    let n = a.len().min(b.len());
    assert!(n > 0, "{what}: {a:?} vs {b:?}");
    for (x, y) in a[..n].iter().zip(&b[..n]) {
        assert!((x - y).abs() <= rel * y, "{what}: {a:?} vs {b:?}");
    }
}

/// The zeros of `input → output` in a data sheet's `transfers`.
fn transfer<'a>(v: &'a Value, input: &str, output: &str) -> &'a Value {
    let t = v["transfers"].as_array().unwrap();
    &t.iter()
        .find(|t| t["input"] == input && t["output"] == output)
        .unwrap()["zeros"]
}

/// `convergence` on the one-link arm. References: the exact values equal the exact data
/// sheet's (`datasheet --technique exact`, the exact model's root sets: another entry point,
/// which counts roots by Wittrick–Williams); each count's fictitious values equal `datasheet
/// --springs N` (free modes; the hub locked = the zeros of hub → hub_angle, the colocated
/// transfer, computed there by another pencil); the error falls as the springs are added.
#[test]
fn convergence_runs_on_any_chain() {
    let c = json(&["convergence", "--spec", ONE, "--json"]);
    assert_eq!(strings(&c["sets"]), ["free modes", "hub locked"]);
    assert!(c.get("theta2_deg").is_none(), "one joint: no θ2");
    let exact = sheet(ONE, &["--technique", "exact"]);
    close(
        &floats(&c["exact"]["free_modes"]),
        &pair_moduli(&exact["free_modes"]),
        1e-9,
        "exact free modes",
    );
    close(
        &floats(&c["exact"]["hub_locked"]),
        &pair_moduli(&exact["locked"]["hub"]["free_modes"]),
        1e-9,
        "exact, hub locked",
    );
    let runs = c["techniques"][0]["runs"].as_array().unwrap();
    for n in [2, 4] {
        let run = runs.iter().find(|r| r["count"] == n).unwrap();
        let ds = sheet(ONE, &["--springs", &n.to_string()]);
        let what = format!("{n} springs");
        close(
            &floats(&run["free_modes"]),
            &pair_moduli(&ds["free_modes"]),
            1e-9,
            &what,
        );
        close(
            &floats(&run["hub_locked"]),
            &pair_moduli(transfer(&ds, "hub.torque", "hub_angle")),
            1e-8,
            &what,
        );
    }
    let first = |r: &Value| floats(&r["free_modes"])[0];
    let e0 = floats(&c["exact"]["free_modes"])[0];
    let err: Vec<f64> = runs.iter().map(|r| (first(r) - e0).abs() / e0).collect();
    assert!(err.windows(2).all(|w| w[1] < w[0]), "{err:?}");
}

/// `compare` on the three-link arm at its own pose: the four sets, the pose, the paper's
/// reference row equal to `datasheet --spec` (fictitious 2: free modes, and each joint
/// locked = that joint's colocated zeros, 1e-8), the converged row nearer the exact one.
/// `--theta2` on a one-joint arm and `study` on any arm but a 2-joint one are refused.
#[test]
fn compare_runs_on_any_chain_and_study_refuses_it() {
    let c = json(&["compare", "--spec", THREE, "--springs", "8", "--json"]);
    let t = &c["tables"][0];
    assert_eq!(c["tables"].as_array().unwrap().len(), 1);
    assert_eq!(t["configuration_deg"]["theta3"], -45.0);
    let ds = sheet(THREE, &[]);
    let reference = &t["reference"]["moduli_rad_s"];
    close(
        &floats(&reference["free modes"]),
        &pair_moduli(&ds["free_modes"]),
        1e-9,
        "free modes",
    );
    for (joint, encoder) in [("shoulder", "q1"), ("elbow", "q2"), ("wrist", "q3")] {
        close(
            &floats(&reference[format!("{joint} locked")]),
            &pair_moduli(transfer(&ds, &format!("{joint}.torque"), encoder)),
            1e-8,
            joint,
        );
    }
    let first = |row: &str| floats(&t[row]["moduli_rad_s"]["free modes"])[0];
    let e = first("exact");
    assert!((first("converged") - e).abs() < (first("reference") - e).abs());
    let err = fails(&["compare", "--spec", ONE, "--theta2", "10"], 2);
    assert!(err.contains("--theta2") && err.contains(ONE), "{err}");
    let out = format!("{}/study-one-link", env!("CARGO_TARGET_TMPDIR"));
    let err = fails(&["study", "--spec", ONE, "--out", &out], 1);
    assert!(err.contains(ONE) && err.contains("2-joint"), "{err}");
    assert!(
        !std::path::Path::new(&out).exists(),
        "refused before writing"
    );
}
