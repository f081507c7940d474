//! Every spec in `tests/invalid/` has exactly one defect (described in its first line); the
//! checker must reject it with exactly the one-line message in the `.expected` file next to it:
//! `FILE:LINE:COL: KEY.PATH: message (hint: ...)`, pointing at the offending key or value.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

const DIR: &str = "tests/invalid";

/// The cases, as paths relative to the crate directory (cargo's cwd for integration tests),
/// written with `/` as in the expected messages: `tests/invalid/negative_mass.toml`.
fn cases() -> Vec<String> {
    let mut cases: Vec<String> = std::fs::read_dir(DIR)
        .expect("tests/invalid exists")
        .map(|e| e.expect("readable entry").file_name())
        .filter_map(|name| {
            let name = name.to_str()?.to_string();
            name.ends_with(".toml").then(|| format!("{DIR}/{name}"))
        })
        .collect();
    cases.sort();
    cases
}

/// `FILE:LINE:COL: ...` → `(FILE, LINE, COL)`.
fn location(message: &str) -> Option<(&str, usize, usize)> {
    let mut parts = message.splitn(4, ':');
    let file = parts.next()?;
    let line = parts.next()?.parse().ok()?;
    let column = parts.next()?.parse().ok()?;
    parts.next()?;
    Some((file, line, column))
}

#[test]
fn every_invalid_spec_is_rejected_with_its_expected_message() {
    let cases = cases();
    assert!(cases.len() >= 24, "only {} cases", cases.len());
    let mut failures = Vec::new();
    for shown in &cases {
        let shown = shown.as_str();
        let expected_path = Path::new(shown).with_extension("expected");
        let expected = std::fs::read_to_string(&expected_path)
            .unwrap_or_else(|e| panic!("{}: {e}", expected_path.display()));
        let expected = expected.trim_end_matches(['\n', '\r']);
        assert!(
            !expected.contains('\n'),
            "{}: expected message must be one line",
            expected_path.display()
        );
        let result = std::panic::catch_unwind(|| modelgen::parse_file(shown));
        let message = match result {
            Err(_) => {
                failures.push(format!("{shown}: the checker panicked"));
                continue;
            }
            Ok(Ok(_)) => {
                failures.push(format!("{shown}: accepted, expected `{expected}`"));
                continue;
            }
            Ok(Err(e)) => e.to_string(),
        };
        match location(&message) {
            Some((file, line, column)) if file == shown && line >= 1 && column >= 1 => {}
            _ => failures.push(format!(
                "{shown}: message does not start with `{shown}:LINE:COL:`: {message}"
            )),
        }
        if message.contains('\n') {
            failures.push(format!("{shown}: message has several lines: {message:?}"));
        }
        if message != expected {
            failures.push(format!("{shown}:\n   got: {message}\n  want: {expected}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_case_has_an_expected_message_and_a_described_defect() {
    for path in cases() {
        let path = Path::new(&path);
        assert!(
            path.with_extension("expected").is_file(),
            "{}: no .expected file",
            path.display()
        );
        let text = std::fs::read_to_string(path).unwrap();
        assert!(
            text.starts_with("# Defect: "),
            "{}: first line should describe the defect",
            path.display()
        );
    }
    for entry in std::fs::read_dir(DIR).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "expected") {
            assert!(
                path.with_extension("toml").is_file(),
                "{}: no .toml next to it",
                path.display()
            );
        }
    }
}

#[test]
fn the_secaflex_specs_are_valid() {
    for spec in ["../specs/secaflex.toml", "../specs/secaflex-physical.toml"] {
        let arm = modelgen::parse_file(spec).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(arm.name, "secaflex");
        assert_eq!(arm.links.len(), 2);
        assert_eq!(arm.joints.len(), 2);
    }
}

#[test]
fn a_missing_file_names_the_file() {
    let err = modelgen::parse_file("tests/invalid/no_such_file.toml").unwrap_err();
    assert!(
        err.to_string()
            .starts_with("tests/invalid/no_such_file.toml: cannot read spec: "),
        "{err}"
    );
}
