//! The exact dynamic-stiffness model at stiffness extremes of link 1: every root set has the
//! four asked roots, none spurious near the origin, each within 1 % of an independent method
//! (the fictitious joints with 32 springs per link, evaluated through the runtime path).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;

use support::json;

/// Every root set of the data sheet as moduli, one per ± pair, keyed by name.
fn sets(v: &serde_json::Value) -> Vec<(String, Vec<f64>)> {
    let m = |l: &serde_json::Value| -> Vec<f64> {
        l.as_array()
            .unwrap()
            .iter()
            .map(|r| r[0].as_f64().unwrap().hypot(r[1].as_f64().unwrap()))
            .step_by(2)
            .collect()
    };
    let mut out = vec![("free modes".to_string(), m(&v["free_modes"]))];
    for (k, z) in v["zeros"].as_object().unwrap() {
        out.push((k.clone(), m(z)));
    }
    for (j, z) in v["locked"].as_object().unwrap() {
        // `transfers` (the general sets by name) repeat these sets in another shape.
        for (k, x) in z
            .as_object()
            .unwrap()
            .iter()
            .filter(|(k, _)| *k != "transfers")
        {
            out.push((format!("{j} {k}"), m(x)));
        }
    }
    out
}

/// Once: a spurious ±0.0024j root at EI = 1e11 N m², 3 of 4 roots at 1e9, 1e8 and 2e6 (a
/// spurious tiny root that the list's relative threshold then dropped), and "0 roots found,
/// the argument principle counts 0" at 1e6 (the winding round the origin unresolved). The
/// rigid modes and the zeros at the origin are now counted from the structure. At 1e11 the
/// 32-spring model itself cannot be resolved in double precision (a spread of 1e17 in ω²), so
/// it is compared with the 32 springs at 1e9: link 1 is then already rigid for these roots
/// (its own first frequency is above 3 000 rad/s), the two differ by the springs'
/// discretisation error (0.5 %).
#[test]
fn exact_roots_at_stiffness_extremes_match_the_fictitious_joints() {
    for (ei, reference) in [
        ("1e11", "1e9"),
        ("1e9", "1e9"),
        ("1e8", "1e8"),
        ("2e6", "2e6"),
        ("1e6", "1e6"),
    ] {
        let set = format!("link1.ei={ei}");
        let exact = sets(&json(&[
            "datasheet",
            "--technique",
            "exact",
            "--json",
            "--set",
            &set,
        ]));
        let reference = format!("link1.ei={reference}");
        let fictitious = sets(&json(&[
            "datasheet",
            "--json",
            "--spec",
            "specs/secaflex.toml",
            "--springs",
            "32",
            "--set",
            &reference,
        ]));
        assert_eq!(exact.len(), 12, "{ei}: sets");
        for ((name, e), (fname, f)) in exact.iter().zip(&fictitious) {
            assert_eq!(name, fname);
            assert_eq!(e.len(), 4, "{ei} {name}: {e:?}");
            assert!(e[0] > 1.0, "{ei} {name}: spurious low root {e:?}");
            for (x, y) in e.iter().zip(f) {
                assert!(
                    (x / y - 1.0).abs() < 0.01,
                    "{ei} {name}: exact {e:?} against fictitious {f:?}"
                );
            }
        }
    }
}
