//! A bounded mutation fuzzer for the spec parser, checker, derivation and analysis (stable
//! Rust, no libFuzzer needed): 100 000 inputs made by mutating the project's specs (valid and
//! invalid), each run under `catch_unwind`. Nothing may panic; every error must name the file
//! and a line; every valid arm is derived and, for a sample, analysed.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::panic::{catch_unwind, AssertUnwindSafe};

use modelgen::{JointModel, Technique};
use secaflex_model::model::dynamic::DynamicModel;
use secaflex_model::Tolerances;

/// A seeded generator, so that a failing vector can be replayed.
struct Rng(rand::rngs::StdRng);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(rand::SeedableRng::seed_from_u64(seed))
    }
    fn below(&mut self, n: usize) -> usize {
        rand::RngExt::random_range(&mut self.0, 0..n)
    }
}

const VALUES: &[&str] = &[
    "0",
    "-1",
    "-0.0",
    "1e300",
    "-1e-300",
    "nan",
    "inf",
    "-inf",
    "1e-12",
    "3",
    "0.5",
    "\"x\"",
    "true",
    "[]",
    "{}",
    "[1.0]",
    "[1.0, 2.0, 3.0]",
    "999999999999999999999",
    "2",
    "256",
    "257",
    "-2",
    "\"flexible\"",
    "\"rigid\"",
    "\"link1\"",
    "\"joint3\"",
    "\"gyrometer\"",
    "\"torquemeter\"",
];
const BYTES: &[u8] = b"[]{}=\"#\n.,-+0123456789eE abcxyz_\t\\'";

fn corpus() -> Vec<String> {
    let mut texts = vec![std::fs::read_to_string("../specs/secaflex.toml").unwrap()];
    for dir in ["specs", "../modelgen/tests/invalid"] {
        let mut paths: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        paths.sort();
        texts.extend(paths.iter().map(|p| std::fs::read_to_string(p).unwrap()));
    }
    texts
}

fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if lines.is_empty() {
        lines.push(String::new());
    }
    let rounds = 1 + rng.below(3);
    for _ in 0..rounds {
        let i = rng.below(lines.len());
        match rng.below(7) {
            0 => {
                // Replace a value.
                if let Some((k, _)) = lines[i].split_once('=') {
                    lines[i] = format!("{k}= {}", VALUES[rng.below(VALUES.len())]);
                }
            }
            1 => {
                lines.remove(i);
                if lines.is_empty() {
                    lines.push(String::new());
                }
            }
            2 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            3 => {
                let mut b = lines[i].clone().into_bytes();
                let at = rng.below(b.len() + 1);
                b.insert(at, BYTES[rng.below(BYTES.len())]);
                lines[i] = String::from_utf8_lossy(&b).into_owned();
            }
            4 => {
                let mut b = lines[i].clone().into_bytes();
                if !b.is_empty() {
                    b.remove(rng.below(b.len()));
                }
                lines[i] = String::from_utf8_lossy(&b).into_owned();
            }
            5 => {
                let j = rng.below(lines.len());
                lines.swap(i, j);
            }
            _ => {
                let keep = rng.below(lines.len() + 1);
                lines.truncate(keep.max(1));
            }
        }
    }
    lines.join("\n")
}

/// `rounds` mutated specs from the generator seeded with `seed` through parse, check,
/// derivation and (one valid arm in twenty) the analysis: none may panic.
fn fuzz_round(seed: u64, rounds: usize) {
    let corpus = corpus();
    let mut rng = Rng::new(seed);
    let (mut inputs, mut valid, mut analysed) = (0usize, 0usize, 0usize);
    while inputs < rounds {
        let base = &corpus[rng.below(corpus.len())];
        let text = mutate(base, &mut rng);
        inputs += 1;
        let parsed = catch_unwind(AssertUnwindSafe(|| modelgen::parse_str("fuzz.toml", &text)));
        let Ok(result) = parsed else {
            panic!("parser panicked on:\n{text}");
        };
        match result {
            Err(e) => {
                let msg = e.to_string();
                assert!(
                    msg.starts_with("fuzz.toml:"),
                    "error must name the file: {msg}"
                );
                assert!(!msg.contains('\n'), "one-line error: {msg}");
            }
            Ok(arm) => {
                valid += 1;
                // Derive every valid arm; analyse a sample (the analysis is the slow part).
                let deep = valid % 20 == 0;
                let run = catch_unwind(AssertUnwindSafe(|| {
                    for joints in [JointModel::Rigid, JointModel::Flexible] {
                        let springs = 1 + valid % 3;
                        if let Ok(m) =
                            DynamicModel::new_with(&arm, Technique::Fictitious { springs }, joints)
                        {
                            let mats = m.matrices();
                            assert!(
                                mats.mass.iter().all(|x| x.is_finite())
                                    || arm.params.iter().any(|p| !p.default.is_finite())
                            );
                            if deep {
                                // Ok or a clear error, never a panic or a hang.
                                let _ = m.report(&Tolerances::default());
                            }
                        }
                    }
                }));
                assert!(run.is_ok(), "derivation/analysis panicked on:\n{text}");
                if deep {
                    analysed += 1;
                }
            }
        }
    }
    assert!(inputs >= rounds);
    // The mutations must leave enough valid arms for the deep path to mean something.
    assert!(valid > rounds / 100, "only {valid} valid arms");
    assert!(analysed > rounds / 2_000, "only {analysed} analysed");
    eprintln!("fuzz {seed:#x}: {inputs} inputs, {valid} valid arms, {analysed} analysed");
}

// 100 000 mutated specs in all, as two rounds of 50 000 with their own seeds: the test harness
// runs them on two threads.
#[test]
fn fuzz_parse_check_derive_analyse() {
    fuzz_round(0x9E37_79B9_7F4A_7C15, 50_000);
}

#[test]
fn fuzz_parse_check_derive_analyse_second_seed() {
    fuzz_round(0x5EED_F00D_2026_1217, 50_000);
}
