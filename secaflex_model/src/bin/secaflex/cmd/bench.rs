//! `secaflex bench`.

use std::time::Duration;

use secaflex_model::bench::{measure, model_names, Options};
use secaflex_model::model::{select, Source};
use secaflex_model::Error;

use super::json_line;
use crate::args::BenchArgs;
use crate::{Failure, Res};

/// A generated model, by `--model NAME` or by the technique flags; one `--theta2`.
pub fn run(a: &BenchArgs) -> Res<String> {
    let m = &a.model;
    if a.list {
        m.accept_only("bench --list", &[], "it lists the models bench measures")?;
        return Ok(list(a.json));
    }
    m.accept_only(
        "bench",
        &[
            "--model",
            "--technique",
            "--springs",
            "--modes",
            "--skeleton",
            "--shapes",
            "--reduce",
            "--tip-curvature",
            "--joints",
            "--theta2",
        ],
        "it measures a generated model at the spec's values against the evaluator",
    )?;
    let theta2 = m.theta2.first().copied().unwrap_or(0.0);
    let name = match &m.model {
        Some(name) => name.clone(),
        None if m.given().is_empty() || m.given() == ["--theta2"] => "fictitious2".to_string(),
        None => {
            let mut req = m.request("bench")?;
            req.theta2_deg = None;
            let src = Source::Generated;
            let served = select(&src, &req)?;
            let g = served.generated().ok_or_else(|| {
                Failure::Model(Error::Request(format!(
                    "bench measures a generated model: {}",
                    served.why.clone().unwrap_or_default()
                )))
            })?;
            g.name.to_string()
        }
    };
    m.single_values("bench")?;
    let opts = Options {
        theta2: theta2.to_radians(),
        budget: Duration::from_millis(a.budget_ms),
        sweep_points: usize::try_from(a.points).unwrap_or(1000),
    };
    let b = measure(&name, &opts)?;
    Ok(if a.json {
        json_line(&b.to_json())
    } else {
        b.text()
    })
}

/// `bench --list`: one model a line (`name  DOF`), or a JSON array of `{"model", "n_dof"}`.
fn list(json: bool) -> String {
    let names = model_names();
    if json {
        let v: Vec<serde_json::Value> = names
            .iter()
            .map(|(n, d)| serde_json::json!({"model": n, "n_dof": d}))
            .collect();
        return json_line(&serde_json::Value::Array(v));
    }
    names
        .iter()
        .map(|(n, d)| format!("{n:<24} {d} DOF\n"))
        .collect()
}
