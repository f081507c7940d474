//! What the python-control and Octave tests share: the snippets of docs/export.md, the channels
//! checked, the comparison of a client's poles and zeros with `secaflex datasheet --json`, and
//! what to do when a client is missing.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use crate::support::{json, ROOT};

/// The channels checked: the data sheet's zero set, the output and the input.
pub const CHANNELS: [(&str, &str, &str); 5] = [
    ("nj11", "theta1", "joint1.torque"),
    ("nj12", "theta1", "joint2.torque"),
    ("nj22", "theta2", "joint2.torque"),
    ("ne1", "omega", "joint1.torque"),
    ("ne2", "omega", "joint2.torque"),
];

/// The other arms checked: each spec and its channels `(output, input)`, colocated and not
/// (the tip positions with their non-minimum-phase zeros, a rate output).
pub const ANY_ARMS: [(&str, &[(&str, &str)]); 2] = [
    (
        "specs/one-link.toml",
        &[("hub_angle", "hub.torque"), ("tip", "hub.torque")],
    ),
    (
        "specs/three-link.toml",
        &[
            ("q1", "shoulder.torque"),
            ("q3", "wrist.torque"),
            ("q2", "shoulder.torque"),
            ("tip", "shoulder.torque"),
            ("tip", "elbow.torque"),
            ("tip_rate", "wrist.torque"),
        ],
    ),
];

/// The configurations checked, θ2 in degrees.
pub const THETAS: [&str; 2] = ["0", "90"];

/// The agreement asked of the clients, relative to each root's modulus.
pub const TOLERANCE: f64 = 1e-6;

/// The first fenced code block in `lang` of docs/export.md, without its fences.
pub fn doc_block(lang: &str) -> String {
    let doc = std::fs::read_to_string(format!("{ROOT}/docs/export.md")).unwrap();
    let open = format!("```{lang}\n");
    let start = doc
        .find(&open)
        .unwrap_or_else(|| panic!("docs/export.md has no {open:?} block"))
        + open.len();
    let len = doc[start..].find("```").unwrap();
    doc[start..start + len].to_string()
}

/// The command line of docs/export.md that comes right before the `lang` block: its one
/// ```` ```sh ```` block, `secaflex export …`, as the arguments after `secaflex`.
pub fn doc_command(lang: &str) -> Vec<String> {
    let doc = std::fs::read_to_string(format!("{ROOT}/docs/export.md")).unwrap();
    let end = doc.find(&format!("```{lang}\n")).unwrap();
    let start = doc[..end].rfind("```sh\n").unwrap() + "```sh\n".len();
    let block = doc[start..end].trim_end().trim_end_matches("```").trim();
    let mut words = block.split_whitespace().map(String::from);
    assert_eq!(words.next().as_deref(), Some("secaflex"), "{block:?}");
    let args: Vec<String> = words.collect();
    assert!(
        args.first().is_some_and(|a| a == "export") && !block.contains('\n'),
        "one `secaflex export` line before the {lang} block: {block:?}"
    );
    args
}

/// Runs the doc's `secaflex export …` line before the `lang` block in `dir`, at θ2 = `theta`
/// degrees (its `--out FILE` in `dir`); returns the file written.
pub fn run_doc_command(lang: &str, dir: &std::path::Path, theta: &str) -> PathBuf {
    run_doc_command_with(lang, dir, &["--theta2", theta])
}

/// [`run_doc_command`] with `extra` arguments appended (e.g. `--spec FILE`).
pub fn run_doc_command_with(lang: &str, dir: &std::path::Path, extra: &[&str]) -> PathBuf {
    let mut args = doc_command(lang);
    let at = args.iter().position(|a| a == "--out").unwrap() + 1;
    let file = dir.join(&args[at]);
    args[at] = file.to_str().unwrap().to_string();
    args.extend(extra.iter().map(|a| a.to_string()));
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    crate::support::ok(&refs);
    file
}

/// A fresh directory under the target directory.
pub fn work_dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A client is missing: in CI (`CI=true`) the test fails saying what to install; elsewhere it
/// prints why it is skipped. Returns only outside CI.
pub fn missing(what: &str, install: &str) {
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("{what} is not installed, and CI=true requires it: {install}");
    }
    // Straight to stderr: the test harness captures `eprintln!`, and this line must show.
    use std::io::Write as _;
    let _ = writeln!(
        std::io::stderr(),
        "skipped: {what} not installed ({install})"
    );
}

/// How to install the Python clients (what `.ci/run` does).
pub const PYTHON_INSTALL: &str = "python3 -m venv target/pyenv && target/pyenv/bin/pip install control slycot numpy scipy, or set SECAFLEX_PYTHON to a python that has them";

/// `$SECAFLEX_PYTHON`, or the workspace's `target/pyenv/bin/python`.
pub fn python() -> PathBuf {
    std::env::var_os("SECAFLEX_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(format!("{ROOT}/target/pyenv/bin/python")))
}

/// The Python of [`python`] if it has `modules` (comma-separated, as in `import a, b`);
/// `None` after [`missing`] otherwise (a failure under CI). The modules are found, not imported
/// (importing python-control and scipy costs 3.5 s of CPU, which the test's own run pays once
/// more): a module that is found but fails to import fails the test that runs it.
pub fn python_with(modules: &str) -> Option<PathBuf> {
    let py = python();
    let find = format!(
        "import importlib.util, sys; \
         sys.exit(any(importlib.util.find_spec(m.strip()) is None for m in {modules:?}.split(',')))"
    );
    let has = std::process::Command::new(&py)
        .args(["-c", &find])
        .output()
        .is_ok_and(|o| o.status.success());
    if has {
        return Some(py);
    }
    missing(&format!("{modules} (at {})", py.display()), PYTHON_INSTALL);
    None
}

/// A root `re + j im`.
pub type Root = [f64; 2];

fn modulus(z: Root) -> f64 {
    z[0].hypot(z[1])
}

fn roots(v: &serde_json::Value) -> Vec<Root> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
        .collect()
}

/// What the data sheet says at θ2 = `theta` degrees: the free modes, and the zeros of each
/// channel.
pub struct Expected {
    pub free_modes: Vec<Root>,
    pub zeros: Vec<(&'static str, Vec<Root>)>,
}

pub fn expected(theta: &str) -> Expected {
    let ds = json(&["datasheet", "--json", "--theta2", theta]);
    Expected {
        free_modes: roots(&ds["free_modes"]),
        zeros: CHANNELS
            .iter()
            .map(|(tf, _, _)| (*tf, roots(&ds["zeros"][tf])))
            .collect(),
    }
}

/// Compares a client's roots with the data sheet's and returns the largest relative
/// deviation.
///
/// The client's set is the data sheet's plus roots at the origin: for poles the rigid modes
/// (0 twice each), for zeros the rigid motions the channel does not see (one channel of the
/// state-space model is not minimal) and the factor `s` of a rate output. So: both sets are
/// sorted by modulus; the client's roots below 1e-4 times the smallest expected modulus are
/// set aside as at the origin; what remains must have exactly as many roots as expected, and
/// each expected root is matched to the nearest remaining client root, relative deviation
/// `|client − expected| / |expected|`.
pub fn compare(label: &str, client: &[Root], expected: &[Root]) -> f64 {
    let mut exp: Vec<Root> = expected.to_vec();
    exp.sort_by(|a, b| modulus(*a).total_cmp(&modulus(*b)));
    let smallest = exp.first().map_or(1.0, |z| modulus(*z));
    let mut got: Vec<Root> = client
        .iter()
        .copied()
        .filter(|z| modulus(*z) >= 1e-4 * smallest)
        .collect();
    got.sort_by(|a, b| modulus(*a).total_cmp(&modulus(*b)));
    assert_eq!(
        got.len(),
        exp.len(),
        "{label}: the client's roots away from the origin {got:?}, the data sheet's {exp:?}"
    );
    let mut worst = 0.0_f64;
    for e in &exp {
        let (i, d) = got
            .iter()
            .enumerate()
            .map(|(i, g)| (i, (g[0] - e[0]).hypot(g[1] - e[1]) / modulus(*e)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(
            d <= TOLERANCE,
            "{label}: data sheet root {e:?} vs client {:?}: relative deviation {d:e}",
            got[i]
        );
        worst = worst.max(d);
        got.remove(i);
    }
    worst
}

/// One channel's roots as a client computed them.
pub struct ClientRoots {
    pub poles: Vec<Root>,
    pub zeros: Vec<Root>,
}

/// Checks every channel at one configuration; returns the largest deviations of poles and
/// zeros. `client(output, input)` gives a channel's roots.
pub fn check_all(
    tool: &str,
    theta: &str,
    client: impl FnMut(&str, &str) -> ClientRoots,
) -> (f64, f64) {
    let exp = expected(theta);
    let channels: Vec<(String, &str, &str, Vec<Root>)> = CHANNELS
        .iter()
        .zip(exp.zeros)
        .map(|((tf, y, u), (_, zeros))| (tf.to_string(), *y, *u, zeros))
        .collect();
    let at = format!("θ2 = {theta}°");
    check_channels(tool, &at, &exp.free_modes, &channels, client)
}

/// Checks the `(output, input)` channels of `spec` against `secaflex datasheet --spec SPEC
/// --json` (its free modes, and the zeros of each channel's entry in `transfers`).
pub fn check_spec(
    tool: &str,
    spec: &str,
    channels: &[(&str, &str)],
    client: impl FnMut(&str, &str) -> ClientRoots,
) -> (f64, f64) {
    let ds = json(&["datasheet", "--spec", spec, "--json"]);
    let transfers = ds["transfers"].as_array().unwrap();
    let channels: Vec<(String, &str, &str, Vec<Root>)> = channels
        .iter()
        .map(|&(y, u)| {
            let t = transfers
                .iter()
                .find(|t| t["input"] == u && t["output"] == y)
                .unwrap_or_else(|| panic!("{spec}: no transfer {u} → {y} in the data sheet"));
            (format!("{u} → {y}"), y, u, roots(&t["zeros"]))
        })
        .collect();
    check_channels(tool, spec, &roots(&ds["free_modes"]), &channels, client)
}

/// Compares each channel `(name, output, input, expected zeros)`: its poles with `free_modes`,
/// its zeros with the expected ones.
fn check_channels(
    tool: &str,
    at: &str,
    free_modes: &[Root],
    channels: &[(String, &str, &str, Vec<Root>)],
    mut client: impl FnMut(&str, &str) -> ClientRoots,
) -> (f64, f64) {
    let (mut dp, mut dz) = (0.0_f64, 0.0_f64);
    for (tf, y, u, zeros) in channels {
        let r = client(y, u);
        let label = format!("{tool}, {at}, {tf} ({y}/{u})");
        dp = dp.max(compare(&format!("{label} poles"), &r.poles, free_modes));
        dz = dz.max(compare(&format!("{label} zeros"), &r.zeros, zeros));
    }
    eprintln!("{tool}, {at}: largest relative deviation from the data sheet: poles {dp:.2e}, zeros {dz:.2e}");
    (dp, dz)
}
