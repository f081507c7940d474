//! The python-control snippet of docs/export.md, run as written with the real python-control
//! (and slycot) on `secaflex export --format json`: the poles and zeros of five channels agree
//! with `secaflex datasheet --json` (an independent computation: the data sheet's generalized
//! eigenproblems on M and K, against slycot's on the exported A, B, C, D) at θ2 = 0° and 90°.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::clients;

use std::path::{Path, PathBuf};
use std::process::Command;

use clients::{
    check_all, check_spec, doc_block, run_doc_command, run_doc_command_with, work_dir, ClientRoots,
    Root, ANY_ARMS, THETAS,
};

/// What the test appends to the snippet: the poles and zeros of each `(output, input)`
/// channel, as one JSON line (the snippet's `sys` and `signal` are in scope).
fn harness(channels: &[(&str, &str)]) -> String {
    let pairs: Vec<String> = channels
        .iter()
        .map(|(y, u)| format!("({y:?}, {u:?})"))
        .collect();
    format!(
        r#"
# Appended by the test: the poles and zeros of each channel, as one JSON line.
_roots = {{}}
for _y, _u in [{}]:
    _h = sys[signal(_y), signal(_u)]
    _roots[_y + "/" + _u] = {{
        "poles": [[z.real, z.imag] for z in _h.poles()],
        "zeros": [[z.real, z.imag] for z in _h.zeros()],
    }}
print("roots: " + json.dumps(_roots))
"#,
        pairs.join(", ")
    )
}

fn roots(v: &serde_json::Value) -> Vec<Root> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
        .collect()
}

/// Runs the doc's snippet with the harness for its channels in each directory (where the
/// export is), one script per directory as written, all in one interpreter (each start imports
/// python-control and scipy: 3.5 s of CPU); returns each run's roots by `output/input`.
fn run_client(py: &PathBuf, runs: &[(&Path, &[(&str, &str)])]) -> Vec<serde_json::Value> {
    let snippet = doc_block("python");
    for (dir, channels) in runs {
        let script = dir.join("check.py");
        std::fs::write(&script, format!("{snippet}{}", harness(channels))).unwrap();
    }
    let driver = "import os, runpy, sys\n\
                  for d in sys.argv[1:]:\n    \
                  os.chdir(d)\n    \
                  runpy.run_path('check.py', run_name='__main__')\n";
    let out = Command::new(py)
        .args(["-c", driver])
        .args(runs.iter().map(|(dir, _)| dir.as_os_str()))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "check.py in {:?}: {}",
        runs.iter().map(|(dir, _)| dir).collect::<Vec<_>>(),
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    let all: Vec<serde_json::Value> = stdout
        .lines()
        .filter_map(|l| l.strip_prefix("roots: "))
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(
        all.len(),
        runs.len(),
        "one line of roots per run:\n{stdout}"
    );
    all
}

fn client_roots(all: &serde_json::Value, y: &str, u: &str) -> ClientRoots {
    let r = &all[format!("{y}/{u}")];
    ClientRoots {
        poles: roots(&r["poles"]),
        zeros: roots(&r["zeros"]),
    }
}

/// `None` (after saying so, or failing under CI) when python-control is missing.
fn python_with_control() -> Option<PathBuf> {
    clients::python_with("control, slycot")
}

#[test]
fn python_control_reproduces_the_data_sheet() {
    let Some(py) = python_with_control() else {
        return;
    };
    let channels: Vec<(&str, &str)> = clients::CHANNELS.iter().map(|(_, y, u)| (*y, *u)).collect();
    // The command line the doc shows, then its snippet, as written.
    let dirs = THETAS.map(|theta| {
        let dir = work_dir(&format!("python-control-{theta}"));
        run_doc_command("python", &dir, theta);
        dir
    });
    let runs = dirs
        .each_ref()
        .map(|dir| (dir.as_path(), channels.as_slice()));
    for (theta, all) in THETAS.iter().zip(run_client(&py, &runs)) {
        check_all("python-control", theta, |y, u| client_roots(&all, y, u));
    }
}

/// The same snippet on the one-link and the three-link arms (`--spec`): poles and zeros of
/// colocated and non-colocated channels against `datasheet --spec … --json`.
#[test]
fn python_control_reproduces_the_data_sheet_of_any_arm() {
    let Some(py) = python_with_control() else {
        return;
    };
    let dirs = ANY_ARMS.map(|(spec, _)| {
        let name = spec.trim_start_matches("specs/").trim_end_matches(".toml");
        let dir = work_dir(&format!("python-control-{name}"));
        run_doc_command_with("python", &dir, &["--spec", spec]);
        dir
    });
    let runs: Vec<(&Path, &[(&str, &str)])> = dirs
        .iter()
        .zip(ANY_ARMS)
        .map(|(dir, (_, channels))| (dir.as_path(), channels))
        .collect();
    for ((spec, channels), all) in ANY_ARMS.into_iter().zip(run_client(&py, &runs)) {
        check_spec("python-control", spec, channels, |y, u| {
            client_roots(&all, y, u)
        });
    }
}

/// Runs without python: the doc's command line writes the file its snippet opens, and every
/// key the snippet reads (`model["…"]`, `ss["…"]` of `model["state_space"]`) is in it.
#[test]
fn the_doc_snippet_reads_what_the_doc_command_writes() {
    let snippet = doc_block("python");
    let dir = work_dir("python-doc-snippet");
    let file = run_doc_command("python", &dir, "0");
    let name = file.file_name().unwrap().to_str().unwrap();
    assert!(
        snippet.contains(&format!("open({name:?})")),
        "the snippet opens {name}:\n{snippet}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let mut keys = 0;
    for (var, obj) in [("model", &v), ("ss", &v["state_space"])] {
        let open = format!("{var}[\"");
        for (i, _) in snippet.match_indices(&open) {
            let rest = &snippet[i + open.len()..];
            let key = &rest[..rest.find('"').unwrap()];
            assert!(obj.get(key).is_some(), "the snippet reads {var}[{key:?}]");
            keys += 1;
        }
    }
    // state_space, A, B, C, D, inputs, outputs.
    assert!(keys >= 7, "{keys} keys read:\n{snippet}");
}
