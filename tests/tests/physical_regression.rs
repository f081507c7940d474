//! The physical SECAFLEX spec's matrices are pinned: `fixtures/physical_matrices.json` holds
//! M, K, B, C of the physical spec as derived before the calibration knobs were added (per-link
//! `rotary_inertia_factor`, body positions as runtime parameters, the zero-mass elbow output
//! body). At their defaults (factor 1, the spec's positions, mass 0) those knobs must leave
//! the matrices unchanged. Re-bless only on request: `BLESS=1 cargo test -p secaflex_tests
//! --test physical_regression`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use modelgen::Technique;
use secaflex_model::model::dynamic::DynamicModel;

const SPEC: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../specs/secaflex-physical.toml"
);
const FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/fixtures/physical_matrices.json"
);

const CASES: [(usize, f64); 4] = [(1, 0.0), (2, 0.0), (2, 37.0), (3, 90.0)];

fn matrices() -> serde_json::Value {
    let arm = modelgen::parse_file(SPEC).unwrap();
    let mut out = serde_json::Map::new();
    for (springs, theta2) in CASES {
        let mut m = DynamicModel::new(&arm, Technique::Fictitious { springs }).unwrap();
        m.params.set("theta2", theta2.to_radians()).unwrap();
        let mats = m.matrices();
        let rows = |a: &nalgebra::DMatrix<f64>| -> Vec<Vec<f64>> {
            (0..a.nrows())
                .map(|i| a.row(i).iter().copied().collect())
                .collect()
        };
        out.insert(
            format!("springs={springs},theta2={theta2}"),
            serde_json::json!({
                "M": rows(&mats.mass),
                "K": rows(&mats.stiffness),
                "B": rows(&mats.input),
                "C": rows(&mats.output),
            }),
        );
    }
    serde_json::Value::Object(out)
}

#[test]
fn physical_spec_matrices_are_unchanged() {
    let now = matrices();
    if std::env::var_os("BLESS").is_some() {
        std::fs::create_dir_all(concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures")).unwrap();
        std::fs::write(FIXTURE, serde_json::to_string_pretty(&now).unwrap()).unwrap();
        return;
    }
    let pinned: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(FIXTURE).unwrap()).unwrap();
    for (case, mats) in pinned.as_object().unwrap() {
        for key in ["M", "K", "B", "C"] {
            let a = mats[key].as_array().unwrap();
            let b = now[case][key].as_array().unwrap();
            assert_eq!(a.len(), b.len(), "{case} {key}: rows");
            let scale = a
                .iter()
                .flat_map(|r| r.as_array().unwrap())
                .fold(0.0f64, |s, x| s.max(x.as_f64().unwrap().abs()));
            for (i, (ra, rb)) in a.iter().zip(b).enumerate() {
                let (ra, rb) = (ra.as_array().unwrap(), rb.as_array().unwrap());
                assert_eq!(ra.len(), rb.len(), "{case} {key}: columns");
                for (j, (x, y)) in ra.iter().zip(rb).enumerate() {
                    let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
                    // Round-off only: the new monomials (mass × factor, mass × x²) sum the
                    // same products in another order.
                    assert!(
                        (x - y).abs() <= 4.0 * f64::EPSILON * scale,
                        "{case} {key}[{i},{j}]: pinned {x:e}, now {y:e}"
                    );
                }
            }
        }
    }
}
