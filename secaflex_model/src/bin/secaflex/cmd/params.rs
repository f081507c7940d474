//! `secaflex params`.

use secaflex_model::generated;

use super::json_line;
use crate::args::ParamsArgs;
use crate::Res;

macro_rules! wln {
    ($o:expr, $($t:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($o, $($t)*);
    }};
}

/// The generated models and the runtime parameters (or those of `--spec`), as text or JSON.
pub fn run(a: &ParamsArgs) -> Res<String> {
    if let Some(path) = &a.spec {
        let arm = modelgen::parse_file(path).map_err(secaflex_model::Error::from)?;
        return Ok(if a.json {
            json_line(&spec_json(&arm))
        } else {
            spec_text(&arm)
        });
    }
    Ok(if a.json {
        json_line(&to_json())
    } else {
        text()
    })
}

/// A spec's `[[model]]` list and runtime parameters, in the keys of the generated models'
/// JSON (`build_time` empty: the evaluator keeps every parameter free).
fn spec_json(arm: &modelgen::Arm) -> serde_json::Value {
    let models: Vec<serde_json::Value> = arm
        .models
        .iter()
        .map(|m| {
            serde_json::json!({
                "name": m.name,
                "technique": m.technique.name(),
                "per_link": m.technique.per_link(),
                "variant": m.technique.variant(),
                "joints": m.joints.name(),
                "skeleton": m.technique.skeleton().name(),
            })
        })
        .collect();
    let params: serde_json::Map<String, serde_json::Value> = arm
        .params
        .iter()
        .map(|p| (p.name.clone(), serde_json::json!(p.default)))
        .collect();
    serde_json::json!({
        "spec": arm.file.display().to_string(),
        "models": models,
        "params": params,
        "build_time": {},
    })
}

fn spec_text(arm: &modelgen::Arm) -> String {
    let mut o = String::new();
    wln!(
        o,
        "models of {} (evaluated at runtime with --spec):",
        arm.file.display()
    );
    for m in &arm.models {
        wln!(
            o,
            "  {:<14} {}, {} joints",
            m.name,
            m.technique.option_label(),
            m.joints
        );
    }
    wln!(o, "runtime parameters (SI; --set NAME=VALUE):");
    for p in &arm.params {
        wln!(o, "  {:<34} {:<12} {}", p.name, p.default, p.doc);
    }
    o
}

fn to_json() -> serde_json::Value {
    let models: Vec<serde_json::Value> = generated::MODELS
        .iter()
        .map(|m| {
            serde_json::json!({
                "name": m.name,
                "technique": m.technique.name(),
                "per_link": m.per_link,
                "variant": m.variant(),
                "joints": m.joints.name(),
                "skeleton": m.skeleton.name(),
                "n_dof": m.n_dof,
            })
        })
        .collect();
    let p = generated::Params::default();
    let params: serde_json::Map<String, serde_json::Value> = generated::Params::NAMES
        .iter()
        .map(|n| (n.to_string(), serde_json::json!(p.get(n))))
        .collect();
    let geometry: serde_json::Map<String, serde_json::Value> = generated::BUILD_TIME
        .iter()
        .map(|(n, v)| (n.to_string(), serde_json::json!(v)))
        .collect();
    serde_json::json!({ "models": models, "params": params, "build_time": geometry })
}

fn text() -> String {
    let mut o = String::new();
    wln!(o, "generated models:");
    for m in generated::MODELS {
        wln!(
            o,
            "  {:<14} {} ({} per link{}), {} DOF",
            m.name,
            m.technique,
            m.per_link,
            match m.variant() {
                "" => String::new(),
                v => format!(", {v}"),
            },
            m.n_dof
        );
    }
    wln!(o, "runtime parameters (SI; --set NAME=VALUE):");
    let p = generated::Params::default();
    for name in generated::Params::NAMES {
        wln!(o, "  {:<34} {}", name, p.get(name).unwrap_or(f64::NAN));
    }
    wln!(
        o,
        "geometry, fixed at build time in the generated models (--set evaluates the spec at runtime instead):"
    );
    for (name, v) in generated::BUILD_TIME {
        wln!(o, "  {name:<34} {v}");
    }
    o
}
