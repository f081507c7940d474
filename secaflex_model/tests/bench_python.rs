//! `bench/python_control.py` (docs/performance.md) runs beside `secaflex bench` and reports,
//! for every operation it times, a positive figure for numpy/scipy and python-control next to
//! the bench's own (the figures themselves are not checked: timings belong to benchmarks).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support;

use crate::support::clients;

use std::process::Command;

use support::ROOT;

#[test]
fn the_side_by_side_script_times_every_operation() {
    let Some(py) = clients::python_with("control, slycot, numpy, scipy") else {
        return;
    };
    let out = Command::new(&py)
        .args([
            "bench/python_control.py",
            "--secaflex",
            env!("CARGO_BIN_EXE_secaflex"),
            "--model",
            "fictitious2",
            "--budget-ms",
            "5",
            "--points",
            "10",
            "--json",
        ])
        .current_dir(ROOT)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        (v["model"].as_str(), v["n_dof"].as_u64()),
        (Some("fictitious2"), Some(6))
    );
    let ops = v["operations"].as_array().unwrap();
    let names: Vec<&str> = ops.iter().map(|o| o["op"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        ["assembly", "free_modes", "zeros", "datasheet", "sweep"]
    );
    for o in ops {
        assert!(o["fixed_ns"].as_f64().unwrap() > 0.0, "{o}");
        let timed = ["free_modes", "zeros", "datasheet"].contains(&o["op"].as_str().unwrap());
        for lib in ["numpy_scipy", "python_control"] {
            let ns = o[format!("{lib}_ns")].as_f64();
            if timed {
                assert!(ns.is_some_and(|x| x > 0.0), "{lib}: {o}");
            } else {
                assert!(ns.is_none(), "{lib} does not time {}", o["op"]);
            }
        }
    }
}
