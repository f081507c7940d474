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
    #[error("{location}: {key}: {message}{}", hint_suffix(.hint))]
    Syntax {
        /// Where.
        location: Location,
        /// Key path (e.g. `link[1].mass`), or `<document>`.
        key: String,
        /// What is wrong (one line).
        message: String,
        /// How to fix it, if there is an obvious way.
        hint: Option<String>,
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

    /// A best-effort key path for a byte offset, from the table headers above it and the keys
    /// on its line (inline tables included): `link[1].root_yoke.mass`. Used for errors that
    /// toml reports with a span only.
    pub fn key_path_at(&self, offset: usize) -> String {
        let offset = floor_char_boundary(&self.text, offset.min(self.text.len()));
        let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
        let mut table = String::new();
        let mut inline = Vec::new();
        let mut pos = 0;
        for raw in self.text.split_inclusive('\n') {
            let start = pos;
            pos += raw.len();
            let code = strip_comment(raw);
            let in_this_line = offset >= start && offset < pos.max(start + 1);
            match header(code) {
                Some((true, h)) => {
                    let n = counts.entry(h.to_string()).or_insert(0);
                    table = format!("{h}[{n}]");
                    *n += 1;
                }
                Some((false, h)) => {
                    // A sub-table of the last array element: `[link.root_yoke]` after `[[link]]`.
                    let parent = counts
                        .iter()
                        .filter(|(name, _)| h.starts_with(&format!("{name}.")))
                        .max_by_key(|(name, _)| name.len());
                    table = match parent {
                        Some((name, n)) => format!("{name}[{}]{}", n - 1, &h[name.len()..]),
                        None => h.to_string(),
                    };
                }
                None if in_this_line => inline = inline_key_path(code, offset - start),
                None => {}
            }
            if in_this_line {
                break;
            }
        }
        let parts: Vec<String> = std::iter::once(table)
            .filter(|t| !t.is_empty())
            .chain(inline)
            .collect();
        if parts.is_empty() {
            "<document>".to_string()
        } else {
            parts.join(".")
        }
    }

    /// The byte offset of the `index`-th (0-based) `[[name]]` header, if the array is written
    /// with headers (not inline).
    pub fn array_table_header(&self, name: &str, index: usize) -> Option<usize> {
        let mut pos = 0;
        let mut seen = 0;
        for raw in self.text.split_inclusive('\n') {
            let start = pos;
            pos += raw.len();
            if header(strip_comment(raw)) == Some((true, name)) {
                if seen == index {
                    return Some(start + (raw.len() - raw.trim_start().len()));
                }
                seen += 1;
            }
        }
        None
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

/// A table header line: `(is_array, name)` for `[[link]]` or `[link.root_yoke]` (also when the
/// closing brackets are missing, so that a malformed header still names its table).
fn header(line: &str) -> Option<(bool, &str)> {
    let line = line.trim();
    let (array, rest) = match line.strip_prefix("[[") {
        Some(rest) => (true, rest),
        None => (false, line.strip_prefix('[')?),
    };
    let name = rest.trim_end_matches(']').trim();
    let key_like = name
        .chars()
        .all(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | '.' | '"' | '\'' | ' '));
    (!name.is_empty() && key_like).then_some((array, name))
}

/// The keys leading to byte `rel` of a key/value line: `["root_yoke", "mass"]` anywhere in
/// `mass = 1.0` of `root_yoke = { length = 0.1, mass = 1.0 }`.
fn inline_key_path(code: &str, rel: usize) -> Vec<String> {
    enum Frame {
        Table(Option<String>),
        Array(Option<String>),
    }
    fn clean(k: &str) -> String {
        k.trim().trim_matches('"').trim_matches('\'').to_string()
    }
    let mut frames: Vec<Frame> = Vec::new();
    // The key whose value we are in (`None`: we are in key position).
    let mut current: Option<String> = None;
    let mut key = String::new();
    let mut quote: Option<char> = None;
    let mut escaped = false;
    let mut stop = code.len();
    for (i, ch) in code.char_indices() {
        if i >= rel {
            stop = i;
            break;
        }
        let in_array = matches!(frames.last(), Some(Frame::Array(_)));
        let key_position = current.is_none() && !in_array;
        if let Some(q) = quote {
            if escaped {
                escaped = false;
            } else if ch == '\\' && q == '"' {
                escaped = true;
            } else if ch == q {
                quote = None;
            }
            if key_position {
                key.push(ch);
            }
            continue;
        }
        match ch {
            '"' | '\'' => {
                quote = Some(ch);
                if key_position {
                    key.push(ch);
                }
            }
            '=' if key_position => {
                current = Some(clean(&key));
                key.clear();
            }
            '{' => {
                frames.push(Frame::Table(if in_array { None } else { current.take() }));
                current = None;
                key.clear();
            }
            '[' => {
                frames.push(Frame::Array(if in_array { None } else { current.take() }));
                current = None;
            }
            '}' | ']' => {
                let k = match frames.pop() {
                    Some(Frame::Table(k)) | Some(Frame::Array(k)) => k,
                    None => None,
                };
                current = if matches!(frames.last(), Some(Frame::Array(_))) {
                    None
                } else {
                    k
                };
                key.clear();
            }
            ',' if !in_array => {
                current = None;
                key.clear();
            }
            _ if key_position => key.push(ch),
            _ => {}
        }
    }
    let mut path: Vec<String> = frames
        .iter()
        .filter_map(|f| match f {
            Frame::Table(k) | Frame::Array(k) => k.clone(),
        })
        .collect();
    if matches!(frames.last(), Some(Frame::Array(_))) {
        return path;
    }
    match current {
        Some(k) => path.push(k),
        None => {
            // In key position: the key that starts (or continues) at `rel`.
            for ch in code[stop..].chars() {
                if matches!(ch, '=' | ',' | '}' | '{' | '[' | ']') {
                    break;
                }
                key.push(ch);
            }
            let k = clean(&key);
            if !k.is_empty() {
                path.push(k);
            }
        }
    }
    path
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

    #[test]
    fn key_path_inside_inline_tables_and_arrays() {
        let text = "[[link]]\nroot_yoke = { length = 0.1, \"mass\" = 1.0, offset = 2 } # {x = 1}\nposition = [1.0, \"a\"]\nei\n";
        let src = Source::new("a.toml", text);
        let at = |needle: &str| text.find(needle).unwrap();
        assert_eq!(src.key_path_at(at("{ length")), "link[0].root_yoke");
        assert_eq!(src.key_path_at(at("0.1")), "link[0].root_yoke.length");
        assert_eq!(src.key_path_at(at("1.0,")), "link[0].root_yoke.mass");
        assert_eq!(src.key_path_at(at("offset")), "link[0].root_yoke.offset");
        assert_eq!(src.key_path_at(at("ffset")), "link[0].root_yoke.offset");
        assert_eq!(src.key_path_at(at("# {")), "link[0].root_yoke");
        assert_eq!(src.key_path_at(at("\"a\"")), "link[0].position");
        assert_eq!(src.key_path_at(at("ei\n") + 2), "link[0].ei");
    }

    #[test]
    fn key_path_of_malformed_headers_and_array_headers() {
        let text = "name = 1\n[[link]]\n[[link]]\n  [[ link ]] # third\n[link.tip_yoke\n[[joint]\n";
        let src = Source::new("a.toml", text);
        assert_eq!(
            src.key_path_at(text.find("[link.tip").unwrap()),
            "link[2].tip_yoke"
        );
        assert_eq!(
            src.key_path_at(text.find("[[joint]").unwrap() + 7),
            "joint[0]"
        );
        assert_eq!(src.array_table_header("link", 0), Some(9));
        assert_eq!(src.array_table_header("link", 2), text.find("[[ link"));
        assert_eq!(src.array_table_header("link", 3), None);
        assert_eq!(src.array_table_header("joint", 0), text.find("[[joint]"));
    }
}
