//! Every `secaflex …` command printed in a fenced code block of README.md or docs/*.md runs as
//! printed with the real binary.
//!
//! - A command is run for real, from a scratch directory under the target directory: paths
//!   that exist in the repository are made absolute, `--out PATH` is redirected into the
//!   scratch directory. It must exit 0. When the printed `--out PATH` is a file or directory
//!   under `docs/` (a figure embedded in the docs), what the command writes must equal it
//!   byte for byte: the figure is the one the printed command produces.
//! - A synopsis (`secaflex bench [--model NAME] …`, with `[`, `|` or an upper-case
//!   placeholder) cannot be run: each of its `--flag`s must appear in `secaflex CMD --help`.
//! - The slow commands of [`SLOW`] and [`SLOW_ARGS`] (tens of seconds each: the whole study,
//!   the comparison on 64-spring models, the timing loops, the calibration fits, a 64-spring
//!   data sheet) are checked as a synopsis is; the paths they use are run by the other
//!   commands here and by `tests/cli*.rs`. [`FAST_ARGS`] make one of them fast enough to
//!   run (a one-link calibration).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Commands only checked for their flag names, and why.
const SLOW: &[(&str, &str)] = &[
    (
        "study",
        "the whole parametric study, 20 cases and nine figures",
    ),
    (
        "compare",
        "assumed modes beside 64-spring models and the exact model",
    ),
    ("bench", "timing loops, seconds by design"),
    (
        "calibrate",
        "multi-start fits of up to ten parameters (tests/calibrate_cli.rs runs small ones)",
    ),
];

/// A count per link that makes any command slow (a 130-DOF evaluated model).
const SLOW_ARGS: &[&str] = &["--springs 64"];

/// Arguments that make a [`SLOW`] command fast enough to run: a fit of the one-link arm
/// (3 degrees of freedom, two parameters, a second or less).
const FAST_ARGS: &[&str] = &["--spec specs/one-link.toml"];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("secaflex_model/ has a parent")
        .to_path_buf()
}

/// The Markdown files searched: README.md and docs/*.md.
fn markdown_files() -> Vec<PathBuf> {
    let mut files = vec![root().join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .expect("docs/ exists")
        .map(|e| e.expect("readable docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

/// A `secaflex` command found in a file: where, and its arguments after `secaflex`.
struct DocCommand {
    at: String,
    args: Vec<String>,
}

/// The arguments of a `secaflex …` line (or `cargo run … --bin secaflex -- …`), without a
/// trailing `# comment` or what follows a pipe.
fn secaflex_args(line: &str) -> Option<Vec<String>> {
    let line = line.trim().trim_start_matches("$ ");
    let rest = if let Some(r) = line.strip_prefix("secaflex ") {
        r
    } else if line.starts_with("cargo run") {
        line.split_once("--bin secaflex -- ")?.1
    } else {
        return None;
    };
    let rest = rest.split(" # ").next().unwrap_or("");
    let rest = rest.split(" | ").next().unwrap_or("");
    let args: Vec<String> = rest.split_whitespace().map(str::to_string).collect();
    (!args.is_empty()).then_some(args)
}

/// Every command of the fenced code blocks of `text` (continuation lines joined).
fn commands(file: &str, text: &str) -> Vec<DocCommand> {
    let mut out = Vec::new();
    let mut fenced = false;
    let mut pending: Option<(usize, String)> = None;
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if !fenced {
            continue;
        }
        let (n, joined) = match pending.take() {
            Some((n, head)) => (n, format!("{head} {}", line.trim())),
            None => (i + 1, line.to_string()),
        };
        if let Some(head) = joined.trim_end().strip_suffix('\\') {
            pending = Some((n, head.to_string()));
            continue;
        }
        if let Some(args) = secaflex_args(&joined) {
            out.push(DocCommand {
                at: format!("{file}:{n}"),
                args,
            });
        }
    }
    out
}

/// A synopsis rather than a command: optional parts, alternatives or placeholders.
fn is_synopsis(args: &[String]) -> bool {
    args.iter().any(|a| {
        a.contains('[')
            || a.contains('|')
            || (a.len() >= 2 && a.chars().all(|c| c.is_ascii_uppercase() || c == '_'))
    })
}

fn is_slow(args: &[String]) -> bool {
    let joined = args.join(" ");
    if FAST_ARGS.iter().any(|s| joined.contains(s)) && !SLOW_ARGS.iter().any(|s| joined.contains(s))
    {
        return false;
    }
    SLOW.iter().any(|(c, _)| args[0] == *c) || SLOW_ARGS.iter().any(|s| joined.contains(s))
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_secaflex"))
}

/// Each `--flag` of `args` must be one `secaflex CMD --help` lists.
fn check_flags(c: &DocCommand, helps: &mut HashMap<String, String>) {
    let sub = c.args[0].clone();
    let help = helps.entry(sub.clone()).or_insert_with(|| {
        let out = bin()
            .args([&sub, "--help"])
            .output()
            .expect("secaflex runs");
        assert!(
            out.status.success(),
            "{}: `secaflex {sub} --help` fails: {}",
            c.at,
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    });
    for a in &c.args {
        let flag = a.trim_start_matches('[').trim_end_matches([']', ',']);
        let flag = flag.split('=').next().unwrap_or(flag);
        if !flag.starts_with("--") {
            continue;
        }
        let listed = help.match_indices(flag).any(|(i, _)| {
            !help[i + flag.len()..].starts_with(|ch: char| ch.is_ascii_alphanumeric() || ch == '-')
        });
        assert!(listed, "{}: `secaflex {sub} --help` has no {flag}", c.at);
    }
}

/// Runs `c` for real from `scratch`; compares each `--out` with the repository's copy.
fn run(c: &DocCommand, k: usize, scratch: &Path) {
    let dir = scratch.join(format!("cmd{k}"));
    std::fs::create_dir_all(&dir).unwrap();
    let mut args = Vec::new();
    let mut outs = Vec::new();
    let mut it = c.args.iter();
    while let Some(a) = it.next() {
        if a == "--out" {
            let printed = it
                .next()
                .unwrap_or_else(|| panic!("{}: --out without a path", c.at));
            let name = Path::new(printed).file_name().expect("--out names a file");
            let to = dir.join(name);
            if printed.starts_with("docs/") {
                outs.push((root().join(printed), to.clone()));
            }
            args.push(a.clone());
            args.push(to.display().to_string());
        } else if !a.starts_with('-') && root().join(a).exists() {
            args.push(root().join(a).display().to_string());
        } else {
            args.push(a.clone());
        }
    }
    let out = bin()
        .args(&args)
        .current_dir(&dir)
        .output()
        .expect("secaflex runs");
    assert!(
        out.status.success(),
        "{}: `secaflex {}` exits {:?}: {}",
        c.at,
        c.args.join(" "),
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    for (repo, written) in outs {
        compare_output(&c.at, &repo, &written);
    }
}

/// `written` equals `repo` (file, or every file of a directory) when `repo` exists.
fn compare_output(at: &str, repo: &Path, written: &Path) {
    if repo.is_file() {
        let (a, b) = (
            std::fs::read(repo).unwrap(),
            std::fs::read(written).unwrap(),
        );
        assert!(
            a == b,
            "{at}: {} differs from what its command writes",
            repo.display()
        );
    } else if repo.is_dir() {
        for e in std::fs::read_dir(repo).unwrap() {
            let p = e.unwrap().path();
            compare_output(at, &p, &written.join(p.file_name().unwrap()));
        }
    }
}

#[test]
fn every_documented_command_runs_as_printed() {
    let scratch = Path::new(env!("CARGO_TARGET_TMPDIR")).join("doc_commands");
    let _ = std::fs::remove_dir_all(&scratch);
    let mut helps = HashMap::new();
    let (mut ran, mut checked) = (0, 0);
    for path in markdown_files() {
        let file = path.strip_prefix(root()).unwrap().display().to_string();
        let text = std::fs::read_to_string(&path).unwrap();
        for c in commands(&file, &text) {
            check_flags(&c, &mut helps);
            if is_synopsis(&c.args) || is_slow(&c.args) {
                checked += 1;
            } else {
                run(&c, ran + checked, &scratch);
                ran += 1;
            }
        }
    }
    // README and docs/cli.md alone print more than ten runnable commands: fewer means the
    // extraction broke.
    assert!(
        ran >= 10,
        "only {ran} documented commands run ({checked} checked)"
    );
}

#[test]
fn extraction_reads_continuations_comments_and_cargo_run() {
    let text = "```sh\nsecaflex a --x 1 \\\n  --y 2   # note\ncargo run --release -p secaflex_model --bin secaflex -- b | sed -n 1p\nsecaflex_model/ not a command\n```\nsecaflex outside\n";
    let found: Vec<String> = commands("f", text)
        .iter()
        .map(|c| format!("{} {}", c.at, c.args.join(" ")))
        .collect();
    assert_eq!(found, ["f:2 a --x 1 --y 2", "f:4 b"]);
    let synopsis: Vec<String> = ["bench", "[--model", "NAME]"].map(String::from).to_vec();
    assert!(is_synopsis(&synopsis));
    let plain: Vec<String> = ["bode", "--tf", "nj22"].map(String::from).to_vec();
    assert!(!is_synopsis(&plain));
}
