//! Error building: toml's syntax and shape errors in spec words, and the checker's errors at a
//! value's file:line:col and key.

use std::ops::Range;

use crate::error::{Error, Source};

use super::{Checker, TECHNIQUES};

/// Turns toml's errors into one-line messages with a precise key path: missing keys name the
/// key (at the table that lacks it), unknown keys suggest the closest known one, type errors
/// say what was expected in spec terms.
pub(super) fn syntax_error(src: &Source, e: &toml::de::Error) -> Error {
    let span = e.span().unwrap_or(0..0);
    let first = e.message().trim().lines().next().unwrap_or("").trim();
    let located = |key: String, message: String, hint: Option<String>| Error::Syntax {
        location: src.location(span.start),
        key,
        message,
        hint,
    };
    // `missing field `x``, `unknown field `x`, expected one of `a`, `b``: names in backticks.
    let ticked: Vec<&str> = first.split('`').skip(1).step_by(2).collect();
    if let (Some(rest), Some(&field)) = (first.strip_prefix("missing field "), ticked.first()) {
        if rest.starts_with('`') {
            // The document itself has an empty span at 0; tables have their header's span,
            // inline tables their braces.
            let table = if span.is_empty() && span.start == 0 {
                String::new()
            } else {
                src.key_path_at(span.start)
            };
            return located(
                join_key(&table, field),
                format!("missing key `{field}`"),
                missing_hint(&table, field).map(str::to_string),
            );
        }
    }
    if let (Some(rest), Some(&field)) = (first.strip_prefix("unknown field "), ticked.first()) {
        if rest.starts_with('`') {
            let known = &ticked[1..];
            let hint = match closest(field, known) {
                Some(k) => Some(format!("did you mean `{k}`?")),
                None if known.is_empty() => None,
                None => Some(format!(
                    "expected one of {}",
                    known
                        .iter()
                        .map(|k| format!("`{k}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )),
            };
            return located(
                src.key_path_at(span.start),
                format!("unknown key `{field}`"),
                hint,
            );
        }
    }
    if let Some((got, expected)) = first
        .strip_prefix("invalid type: ")
        .and_then(|r| r.rsplit_once(", expected "))
    {
        let got = match got {
            "map" => "a table",
            "sequence" => "an array",
            other => other,
        };
        return located(
            src.key_path_at(span.start),
            format!("expected {}, got {got}", describe_type(expected)),
            None,
        );
    }
    let rest_of_line = src.text[span.start.min(src.text.len())..]
        .lines()
        .next()
        .unwrap_or("");
    let message = if first.starts_with("string values must be quoted")
        && rest_of_line
            .split('#')
            .next()
            .unwrap_or("")
            .trim()
            .is_empty()
    {
        "missing value after `=`".to_string()
    } else {
        first.to_string()
    };
    located(src.key_path_at(span.start), message, None)
}

fn join_key(table: &str, field: &str) -> String {
    if table.is_empty() || table == "<document>" {
        field.to_string()
    } else {
        format!("{table}.{field}")
    }
}

/// Serde's name of an expected type, in the words of a spec.
fn describe_type(expected: &str) -> &str {
    match expected {
        "f64" => "a number",
        "i64" => "an integer",
        "a sequence" => "an array",
        s if s.starts_with("struct ") => "a table",
        s => s,
    }
}

/// What a missing required key holds, by table (`link[1].root_yoke` counts as `yoke`).
fn missing_hint(table: &str, field: &str) -> Option<&'static str> {
    let mut kind = String::new();
    let mut depth = 0;
    for c in table.chars() {
        match c {
            '[' => depth += 1,
            ']' => depth -= 1,
            _ if depth == 0 => kind.push(c),
            _ => {}
        }
    }
    let kind = match kind.as_str() {
        "link.root_yoke" | "link.tip_yoke" => "yoke",
        "<document>" => "",
        k => k,
    };
    Some(match (kind, field) {
        ("", "name") => "the arm's name, a lower-case identifier, e.g. name = \"secaflex\"",
        ("", "link") => "an arm needs at least one [[link]] table",
        ("", "joint") => "add one [[joint]] table per link (joint k drives link k)",
        ("link", "name") => "a lower-case identifier, e.g. name = \"link1\"",
        ("link", "length") => "the flexible length in m, e.g. length = 1.39",
        ("link", "ei") => "the bending stiffness EI in N m², e.g. ei = 371.0",
        ("yoke", "length") => "the yoke's length along the link in m, e.g. length = 0.08",
        ("yoke", "mass") => "the yoke's mass in kg, e.g. mass = 1.0",
        ("joint", "name") => "a lower-case identifier, e.g. name = \"joint1\"",
        ("joint", "gear_ratio") => "motor turns per joint turn, e.g. gear_ratio = 80.0",
        ("body", "name") => "a lower-case identifier, e.g. name = \"payload\"",
        ("body", "link") => "the name of the link the body is fixed to, e.g. link = \"link2\"",
        ("body", "position") => {
            "the centre of mass [x, y] in m in the link frame, e.g. position = [1.5, 0.0]"
        }
        ("body", "mass") => "the body's mass in kg, e.g. mass = 5.0",
        ("sensor", "name") => "a lower-case identifier, e.g. name = \"theta1\"",
        ("sensor", "kind") => {
            "one of \"encoder\", \"tachometer\", \"gyrometer\", \"torquemeter\", \"tip_position\""
        }
        ("model", "name") => "a Rust module name, e.g. name = \"fictitious2\"",
        ("model", "technique") => TECHNIQUES,
        _ => return None,
    })
}

/// The known key nearest to a misspelt one (at most 2 edits, and fewer than its length).
fn closest<'k>(field: &str, known: &[&'k str]) -> Option<&'k str> {
    fn distance(a: &str, b: &str) -> usize {
        let b: Vec<char> = b.chars().collect();
        let mut row: Vec<usize> = (0..=b.len()).collect();
        for (i, ca) in a.chars().enumerate() {
            let mut prev = row[0];
            row[0] = i + 1;
            for (j, &cb) in b.iter().enumerate() {
                let cur = row[j + 1];
                row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
                prev = cur;
            }
        }
        row[b.len()]
    }
    known
        .iter()
        .map(|&k| (distance(field, k), k))
        .filter(|&(d, _)| d <= 2 && d < field.chars().count())
        .min_by_key(|&(d, _)| d)
        .map(|(_, k)| k)
}

impl Checker<'_> {
    /// An invalid value at `span`, named by its `key`.
    pub(super) fn err(
        &self,
        span: Range<usize>,
        key: &str,
        msg: String,
        hint: Option<&str>,
    ) -> Error {
        self.src
            .invalid(span, key, msg, hint.map(|h| h.to_string()))
    }
}
