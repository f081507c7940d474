//! `secaflex compare`.

use secaflex_model::paper::compare::{compare_with, text, Options, Row, Table, NAKED};

use super::json_line;
use crate::args::CompareArgs;
use crate::progress::Bar;
use crate::Res;

/// `--spec`, `--set`, `--theta2` (a list), `--modes` and `--springs` apply: the techniques
/// compared are fixed.
pub fn run(a: &CompareArgs) -> Res<String> {
    let m = &a.model;
    m.accept_only(
        "compare",
        &["--spec", "--set", "--theta2", "--modes", "--springs"],
        "it compares fixed techniques: assumed modes on both skeletons, fictitious joints, the exact model",
    )?;
    for (flag, n) in [("--modes", m.modes.len()), ("--springs", m.springs.len())] {
        if n > 1 {
            return crate::usage(format!("{flag} takes one value in `secaflex compare`"));
        }
    }
    let mut sets: Vec<(String, f64)> = if a.naked {
        NAKED.iter().map(|(n, v)| (n.to_string(), *v)).collect()
    } else {
        Vec::new()
    };
    sets.extend(m.set.iter().cloned());
    let src = m.source()?;
    let arm = src.arm_for(&sets)?;
    let p = secaflex_model::model::params(&arm, &sets, None)
        .map_err(|e| crate::Failure::Usage(e.to_string()))?;
    if arm.joints.len() < 2 && !m.theta2.is_empty() {
        return crate::usage(format!(
            "--theta2: {} has one joint, no configuration angle",
            src.spec_name()
        ));
    }
    let o = Options {
        modes: m.modes.first().map_or(2, |&n| usize::from(n)),
        springs: m.springs.first().map_or(64, |&n| usize::from(n)),
        // Default: three configurations on a 2-joint arm, the spec's on any other.
        theta2_deg: if m.theta2.is_empty() && arm.joints.len() == 2 {
            vec![0.0, 45.0, 90.0]
        } else {
            m.theta2.clone()
        },
    };
    let bar = Bar::new("configurations");
    let tables = compare_with(&arm, &p, &o, &mut bar.callback())?;
    drop(bar);
    if a.json {
        return Ok(json_line(&to_json(&tables, a.naked)));
    }
    let name = src.spec_name();
    let source = if a.naked {
        format!("{name}, \"naked\" arm: rotors 0, elbow and payload 1 kg")
    } else {
        name
    };
    Ok(text(&tables, &source))
}

fn row(names: &[String], r: &Row) -> serde_json::Value {
    let sets: serde_json::Map<String, serde_json::Value> = names
        .iter()
        .zip(&r.sets)
        .map(|(n, s)| (n.to_string(), serde_json::json!(s)))
        .collect();
    serde_json::json!({ "label": r.label, "moduli_rad_s": sets })
}

/// The tables as JSON: per configuration, each model's lowest moduli per set.
fn to_json(tables: &[Table], naked: bool) -> serde_json::Value {
    let t: Vec<serde_json::Value> = tables
        .iter()
        .map(|t| {
            let row = |r| row(&t.sets, r);
            let exact = match &t.exact {
                Ok(r) => row(r),
                Err(e) => serde_json::json!({ "label": "exact (dynamic stiffness)", "error": e }),
            };
            let mut o = serde_json::Map::new();
            if let Some(d) = t.theta2_deg {
                o.insert("theta2_deg".into(), d.into());
            }
            if t.sets.len() != 3 {
                let c: serde_json::Map<String, serde_json::Value> = t
                    .configuration_deg
                    .iter()
                    .map(|(n, d)| (n.clone(), (*d).into()))
                    .collect();
                o.insert("configuration_deg".into(), c.into());
            }
            for (k, v) in [
                ("reference", row(&t.reference)),
                ("converged", row(&t.converged)),
                ("exact", exact),
                ("yokes", row(&t.yokes)),
                ("rough", row(&t.rough)),
            ] {
                o.insert(k.into(), v);
            }
            serde_json::Value::Object(o)
        })
        .collect();
    serde_json::json!({ "naked": naked, "tables": t })
}
