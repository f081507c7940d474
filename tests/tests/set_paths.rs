//! Any accepted combination of overrides gives the same data sheet through the generated
//! fixed-size model and through the runtime evaluator of the same spec: two independent
//! evaluations (emitted code and `DMatrix` evaluation, fixed-size and dynamic eigen-solvers)
//! of one derivation, so they agree to round-off.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use secaflex_model::generated::Params;
use secaflex_model::model::{select, ModelRequest, Source};
use secaflex_model::Tolerances;

/// Every number of two JSON values within `rel` of the larger magnitude (with an absolute
/// floor of `rel` for the rigid roots at 0).
fn close(a: &serde_json::Value, b: &serde_json::Value, rel: f64, at: &str) -> Result<(), String> {
    use serde_json::Value::*;
    match (a, b) {
        (Number(x), Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            if (x - y).abs() <= rel * x.abs().max(y.abs()).max(1.0) {
                Ok(())
            } else {
                Err(format!("{at}: {x} vs {y}"))
            }
        }
        (Array(x), Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .try_for_each(|(k, (u, v))| close(u, v, rel, &format!("{at}[{k}]"))),
        (Object(x), Object(y)) if x.len() == y.len() => x.iter().try_for_each(|(k, u)| {
            y.get(k)
                .ok_or_else(|| format!("{at}: no {k}"))
                .and_then(|v| close(u, v, rel, &format!("{at}.{k}")))
        }),
        _ if a == b => Ok(()),
        _ => Err(format!("{at}: {a} vs {b}")),
    }
}

/// Overrides: a few runtime parameters of the generated models (θ2 apart) at 50 % to 150 %
/// of their spec values.
fn overrides() -> impl Strategy<Value = Vec<(usize, f64)>> {
    let n = Params::NAMES.len();
    proptest::collection::vec((0..n, 0.5f64..1.5), 1..5)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20, ..ProptestConfig::default() })]

    #[test]
    fn generated_and_runtime_paths_give_one_data_sheet(picks in overrides()) {
        let defaults = Params::default();
        let mut req = ModelRequest::fictitious(2);
        for (i, f) in picks {
            let name = Params::NAMES[i];
            if name == "theta2" || req.sets.iter().any(|(n, _)| n == name) {
                continue;
            }
            let v = defaults.get(name).unwrap() * f;
            req = req.set(name, v);
        }
        let generated = Source::Generated;
        let served = select(&generated, &req).unwrap();
        prop_assert!(served.generated().is_some(), "{}", served.describe());
        let tol = Tolerances::default();
        let a = served.report(&req, &tol).unwrap().to_json();
        let spec = Source::Spec(Box::new(secaflex_model::default_arm().unwrap()));
        let served = select(&spec, &req).unwrap();
        prop_assert!(served.generated().is_none());
        let b = served.report(&req, &tol).unwrap().to_json();
        let r = close(&a, &b, 1e-9, "report");
        prop_assert!(r.is_ok(), "{:?} with {:?}", r, req.sets);
    }
}
