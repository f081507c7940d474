//! The one error type of modelgen: every spec problem names the file, the line and column,
//! and the key path, with a hint where one helps.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Where in a spec file a problem is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The spec file as given by the caller.
    pub file: PathBuf,
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in characters).
    pub column: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file.display(), self.line, self.column)
    }
}

/// Errors of modelgen.
#[derive(Debug, Clone, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The spec file could not be read.
    #[error("{file}: cannot read spec: {message}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The OS message.
        message: String,
    },
    /// The spec is not valid TOML, or does not have the expected shape (unknown key, missing
    /// key, wrong type).
    #[error("{location}: {key}: {message}")]
    Syntax {
        /// Where.
        location: Location,
        /// Key path (e.g. `link[1].mass`), or `<document>`.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// The spec is well-formed but physically meaningless or inconsistent.
    #[error("{location}: {key}: {message}{}", hint_suffix(.hint))]
    Invalid {
        /// Where.
        location: Location,
        /// Key path (e.g. `link[1].mass`).
        key: String,
        /// What is wrong.
        message: String,
        /// How to fix it, if there is an obvious way.
        hint: Option<String>,
    },
    /// A request that the spec cannot satisfy (e.g. an unknown runtime parameter).
    #[error("{0}")]
    Request(String),
}

fn hint_suffix(hint: &Option<String>) -> String {
    match hint {
        Some(h) => format!(" (hint: {h})"),
        None => String::new(),
    }
}

/// A source text with its file name, able to turn byte offsets into locations.
#[derive(Debug, Clone)]
pub struct Source {
    /// The file name used in messages.
    pub file: PathBuf,
    /// The full text.
    pub text: String,
}

impl Source {
    /// Wraps a text.
    pub fn new(file: impl AsRef<Path>, text: impl Into<String>) -> Self {
        Source {
            file: file.as_ref().to_path_buf(),
            text: text.into(),
        }
    }

    /// The 1-based line and column of a byte offset.
    pub fn location(&self, offset: usize) -> Location {
        let offset = offset.min(self.text.len());
        let before = &self.text[..floor_char_boundary(&self.text, offset)];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before[line_start..].chars().count() + 1;
        Location {
            file: self.file.clone(),
            line,
            column,
        }
    }

    /// A best-effort key path for a byte offset, from the table headers above it and the key
    /// on its line: `link[1].root_yoke.mass`. Used for errors that toml reports with a span only.
    pub fn key_path_at(&self, offset: usize) -> String {
        let offset = floor_char_boundary(&self.text, offset.min(self.text.len()));
        let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
        let mut table = String::new();
        let mut pos = 0;
        let mut key_on_line = None;
        for raw in self.text.split_inclusive('\n') {
            let start = pos;
            pos += raw.len();
            let line = strip_comment(raw).trim();
            let in_this_line = offset >= start && offset < pos.max(start + 1);
            if let Some(h) = line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
                let h = h.trim().to_string();
                let n = counts.entry(h.clone()).or_insert(0);
                table = format!("{h}[{n}]");
                *n += 1;
            } else if let Some(h) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                let h = h.trim();
                // A sub-table of the last array element: `[link.root_yoke]` after `[[link]]`.
                let parent = counts
                    .iter()
                    .filter(|(name, _)| h.starts_with(&format!("{name}.")))
                    .max_by_key(|(name, _)| name.len());
                table = match parent {
                    Some((name, n)) => format!("{name}[{}]{}", n - 1, &h[name.len()..]),
                    None => h.to_string(),
                };
            } else if in_this_line {
                if let Some((k, _)) = line.split_once('=') {
                    key_on_line = Some(k.trim().trim_matches('"').to_string());
                }
            }
            if in_this_line {
                break;
            }
        }
        match (table.is_empty(), key_on_line) {
            (true, None) => "<document>".to_string(),
            (true, Some(k)) => k,
            (false, None) => table,
            (false, Some(k)) => format!("{table}.{k}"),
        }
    }

    /// An error at a span, with a key path given by the checker.
    pub fn invalid(
        &self,
        span: Range<usize>,
        key: impl Into<String>,
        message: impl Into<String>,
        hint: Option<String>,
    ) -> Error {
        Error::Invalid {
            location: self.location(span.start),
            key: key.into(),
            message: message.into(),
            hint,
        }
    }
}

fn strip_comment(line: &str) -> &str {
    // Good enough for key-path recovery: a `#` outside a string starts a comment.
    let mut in_str = false;
    for (i, ch) in line.char_indices() {
        match ch {
            '"' => in_str = !in_str,
            '#' if !in_str => return &line[..i],
            _ => {}
        }
    }
    line
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn location_and_key_path() {
        let text = "name = \"x\"\n[[link]]\nlength = 1\n[[link]]\nmass = -1 # c\n[link.tip_yoke]\nmass = 2\n";
        let src = Source::new("a.toml", text);
        let off = text.find("mass = -1").unwrap_or(0);
        let loc = src.location(off + 7);
        assert_eq!((loc.line, loc.column), (5, 8));
        assert_eq!(src.key_path_at(off + 7), "link[1].mass");
        let off2 = text.rfind("mass = 2").unwrap_or(0);
        assert_eq!(src.key_path_at(off2), "link[1].tip_yoke.mass");
        assert_eq!(src.key_path_at(2), "name");
    }
}
