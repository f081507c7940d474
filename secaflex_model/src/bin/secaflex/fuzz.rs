//! A fuzz round over command lines, in-process: random argument vectors built from the real
//! subcommand and flag names (read from the clap definition) and from valid, extreme and junk
//! values go through the parser, the model-flag checks and [`model::select`], and none may
//! panic. The analyses themselves are not run (they are tested elsewhere).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::Instant;

use clap::{CommandFactory, Parser};
use secaflex_model::model;

use crate::args::{Cli, Command, ModelArgs};

/// A seeded generator, so that a failing vector can be replayed.
struct Rng(rand::rngs::StdRng);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(rand::SeedableRng::seed_from_u64(seed))
    }
    fn below(&mut self, n: usize) -> usize {
        rand::RngExt::random_range(&mut self.0, 0..n)
    }
    fn pick<'a>(&mut self, v: &'a [String]) -> &'a str {
        &v[self.below(v.len())]
    }
}

/// Values: numbers valid and not, names of the spec's parameters with good and bad values,
/// paths, lists, bounds and junk.
fn values() -> Vec<String> {
    let mut v: Vec<String> = [
        "0",
        "1",
        "2",
        "8",
        "64",
        "256",
        "257",
        "65536",
        "-1",
        "0.5",
        "-0.1",
        "1e-160",
        "1e160",
        "1e300",
        "-1e300",
        "nan",
        "NaN",
        "inf",
        "-inf",
        "",
        " ",
        "=",
        "x=",
        "=1",
        "1:2",
        "2:1",
        "-1:2",
        "0:0",
        "a,a",
        ",",
        "1,2,3",
        "0,45,90",
        "nj11",
        "nj12",
        "ne2",
        "xx",
        "é",
        "\u{0}",
        "../specs/secaflex.toml",
        "/dev/zero",
        "/",
        "/nonexistent.toml",
        "x.SVG",
        "x.csv",
        "fictitious",
        "assumed-modes",
        "polynomial",
        "exact",
        "rigid",
        "flexible",
        "yokes",
        "rough",
        "free",
        "loaded",
        "truncate",
        "project",
        "fictitious2",
        "theta2=0.1",
        "theta2=nan",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    if let Ok(arm) = secaflex_model::default_arm() {
        for p in &arm.params {
            for f in ["-1", "0", "0.5", "1e13", "nan"] {
                v.push(format!("{}={f}", p.name));
            }
            v.push(format!("{}={}", p.name, p.default * 1.3));
            v.push(format!("{}=1e-3:{}", p.name, p.default.abs() * 2.0 + 1.0));
            v.push(p.name.clone());
        }
    }
    v
}

/// The model flags of a parsed command, if it has them.
fn model_args(c: &Command) -> Option<&ModelArgs> {
    match c {
        Command::Datasheet(a) => Some(&a.model),
        Command::Convergence(a) => Some(&a.model),
        Command::Basis(a) => Some(&a.model),
        Command::Bode(a) => Some(&a.model),
        Command::Locus(a) => Some(&a.model),
        Command::Study(a) => Some(&a.model),
        Command::Compare(a) => Some(&a.model),
        Command::Bench(a) => Some(&a.model),
        Command::Export(a) => Some(&a.model),
        Command::Params(_) | Command::Calibrate(_) | Command::Generate { .. } => None,
    }
}

/// Parsing, the model-flag checks and the selection of every request (at most four).
fn exercise(args: &[String]) -> bool {
    let Ok(cli) = Cli::try_parse_from(args) else {
        return false;
    };
    if let Command::Calibrate(a) = &cli.command {
        if let Ok(src) = model::Source::spec(&a.spec) {
            if let Ok(arm) = src.arm() {
                for f in &a.free {
                    let _ = secaflex_model::calibrate::parse_free(&arm, 8, f);
                }
            }
        }
    }
    let Some(m) = model_args(&cli.command) else {
        return true;
    };
    let _ = m.technique_arg();
    if let Ok(src) = m.source() {
        if let Ok(requests) = m.requests() {
            for r in requests.iter().take(4) {
                if let Ok(served) = model::select(&src, r) {
                    let _ = served.describe();
                }
            }
        }
    }
    true
}

/// `rounds` random command lines from the generator seeded with `seed`: none may panic, and
/// enough of them must parse for the round to reach the checks behind the parser.
fn fuzz_round(seed: u64, rounds: usize) {
    let cmd = Cli::command();
    let subcommands: Vec<(String, Vec<String>)> = cmd
        .get_subcommands()
        .map(|s| {
            let flags = s
                .get_arguments()
                .filter_map(|a| a.get_long().map(|l| format!("--{l}")))
                .collect();
            (s.get_name().to_string(), flags)
        })
        .collect();
    assert!(
        subcommands.len() >= 10,
        "the subcommands are read from clap"
    );
    let values = values();
    let junk: Vec<String> = ["--", "-x", "--nope", "--help=1", "-"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut rng = Rng::new(seed);
    let start = Instant::now();
    let (mut parsed, mut panics) = (0, Vec::new());
    for _ in 0..rounds {
        let (name, flags) = &subcommands[rng.below(subcommands.len())];
        let mut args = vec!["secaflex".to_string(), name.clone()];
        for _ in 0..rng.below(7) {
            match rng.below(10) {
                0 => args.push(rng.pick(&junk).to_string()),
                1 => args.push(rng.pick(&values).to_string()),
                _ if !flags.is_empty() => {
                    let flag = rng.pick(flags).to_string();
                    if rng.below(4) == 0 {
                        args.push(format!("{flag}={}", rng.pick(&values)));
                    } else {
                        args.push(flag);
                        args.push(rng.pick(&values).to_string());
                    }
                }
                _ => {}
            }
        }
        // `--help` and `--version` only print; leave them to clap.
        if args
            .iter()
            .any(|a| a.starts_with("--help") || a == "-h" || a == "-V")
        {
            continue;
        }
        match catch_unwind(AssertUnwindSafe(|| exercise(&args))) {
            Ok(true) => parsed += 1,
            Ok(false) => {}
            Err(_) => panics.push(args),
        }
    }
    eprintln!(
        "seed {seed:#x}: {rounds} command lines ({parsed} parsed) in {:.1} s, {} panics",
        start.elapsed().as_secs_f64(),
        panics.len()
    );
    assert!(parsed > rounds / 10, "too few vectors parse: {parsed}");
    assert!(
        panics.is_empty(),
        "panics on: {:?}",
        &panics[..panics.len().min(5)]
    );
}

// 100 000 command lines in all, as two rounds of 50 000 with their own seeds: the test harness
// runs them on two threads.
#[test]
fn random_command_lines_never_panic() {
    fuzz_round(0x5eca_f1e7, 50_000);
}

#[test]
fn random_command_lines_never_panic_second_seed() {
    fuzz_round(0x0dd_5eed, 50_000);
}
