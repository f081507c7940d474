//! Names that stress the generated code: very long ones (the formatter wraps the lines that
//! hold them), ones close to Rust keywords, and ones that would become the same Rust field.
//! The generated code must parse with every accepted name, with every entry comment in
//! place; a name that is a keyword, or two names that become one field, are refused naming
//! the file and the key. (`secaflex_embedded` also compiles the long/near-keyword variant, with
//! warnings denied.)
#![allow(clippy::unwrap_used, clippy::expect_used)]

const SECAFLEX: &str = include_str!("../../specs/secaflex.toml");

/// The SECAFLEX spec with quoted names replaced (`"link2"` → `"forearm…"`, everywhere it is
/// named or referred to).
fn renamed(pairs: &[(&str, &str)]) -> String {
    let mut text = SECAFLEX.to_string();
    for (from, to) in pairs {
        text = text.replace(&format!("\"{from}\""), &format!("\"{to}\""));
    }
    text
}

/// The renames `secaflex_embedded`'s build script compiles too.
const AWKWARD: &[(&str, &str)] = &[
    (
        "link2",
        "forearm_link_with_a_very_long_name_that_no_line_can_hold_whole",
    ),
    ("link1", "type_"),
    ("joint1", "self_"),
    ("joint2", "r"),
    ("payload", "crate_"),
    ("elbow", "fn_"),
    ("fictitious2", "match_"),
];

#[test]
fn long_and_near_keyword_names_give_code_that_parses_with_its_comments() {
    let text = renamed(AWKWARD);
    let arm = modelgen::parse_str("awkward.toml", &text).unwrap();
    let code = modelgen::generate_arm(&arm, "awkward.toml", None).unwrap();
    syn::parse_file(&code).unwrap();
    assert!(!code.contains("__modelgen_comment"));
    let long = AWKWARD[0].1;
    // Every entry keeps its `// row × column` line, whole, however long the names are.
    let comment = format!("// {long}.spring1 × {long}.spring1");
    assert!(code.contains(&comment), "{comment} missing");
    assert!(code.contains("pub mod match_ {"));
    assert!(code.contains("pub type__ei: f64,"));
    // As many entry comments as computed entries (`m[(i, j)] = …` not copied from another).
    let entries = code
        .lines()
        .filter(|l| l.trim_start().starts_with("m[(") && !l.contains("] = m[("))
        .count();
    let comments = code
        .lines()
        .filter(|l| l.trim_start().starts_with("// ") && l.contains(" × "))
        .count();
    assert_eq!(comments, entries);
}

#[test]
fn keywords_and_names_that_become_one_field_are_refused_with_file_and_key() {
    let cases: [(&[(&str, &str)], &str); 3] = [
        (&[("link1", "type")], "is a Rust keyword"),
        (&[("link1", "r#type")], "lower-case identifier"),
        // `link1.root_yoke.mass` and the mass of a body `link1_root_yoke` are both the field
        // `link1_root_yoke_mass`.
        (&[("elbow", "link1_root_yoke")], "link1_root_yoke_mass"),
    ];
    for (pairs, needle) in cases {
        let err = modelgen::parse_str("names.toml", &renamed(pairs))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("names.toml:"), "{err}");
        assert!(err.contains(needle), "{pairs:?}: {err}");
        assert!(err.contains(".name"), "names the key: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}
