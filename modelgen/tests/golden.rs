//! Golden file of the generated code (in the manner of prost's checked-in output): the code
//! generated for `specs/one-link.toml` must equal `tests/fixtures/one_link.rs` byte for byte, so
//! that every change to the emitter shows up as a reviewed diff of that file.
//!
//! After an intended change, re-bless the fixture with
//! `MODELGEN_BLESS=1 cargo test -p modelgen --test golden` and review `git diff`. The fixture is
//! not trusted blindly: `secaflex_embedded` compiles the same generated code under
//! `#[deny(warnings)]`, and the numbers are checked against the evaluator elsewhere.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

#[test]
fn one_link_matches_the_golden_file() {
    let code = modelgen::Config::new("../specs/one-link.toml")
        .display_name("specs/one-link.toml")
        .generate()
        .unwrap();
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/one_link.rs");
    if std::env::var_os("MODELGEN_BLESS").is_some_and(|v| v == "1") {
        std::fs::write(&fixture, &code).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&fixture).unwrap_or_default();
    if code != expected {
        let first = code
            .lines()
            .zip(expected.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| code.lines().count().min(expected.lines().count()));
        panic!(
            "the generated code differs from {} from line {}:\n  generated: {:?}\n  fixture:   {:?}\n\
             if the change is intended, re-bless with MODELGEN_BLESS=1 cargo test -p modelgen --test golden",
            fixture.display(),
            first + 1,
            code.lines().nth(first).unwrap_or("<end>"),
            expected.lines().nth(first).unwrap_or("<end>"),
        );
    }
}
