//! From a parsed [`Spec`] to a checked [`Arm`]: physical validity, references, parameters.
//! One file per spec section (`links`, `joints`, `bodies`, `sensors`, `models`); the error
//! building in `diagnostics`. Every check is linear in the number of tables: names and
//! parameter fields are looked up in maps (links and joints, a handful, by scanning).

mod bodies;
mod diagnostics;
mod joints;
mod links;
mod models;
mod overrides;
mod sensors;

use std::collections::BTreeMap;
use std::ops::Range;

use toml::Spanned;

use crate::error::{Error, Source};
use crate::ir::*;
use crate::spec::*;

use diagnostics::syntax_error;

/// Parses and checks a spec text. `file` is used in messages.
pub fn parse_str(file: impl AsRef<std::path::Path>, text: &str) -> Result<Arm, Error> {
    let src = Source::new(file, text);
    let spec: Spec = toml::from_str(text).map_err(|e| syntax_error(&src, &e))?;
    Checker {
        src: &src,
        params: Vec::new(),
    }
    .arm(&spec)
}

/// Reads, parses and checks a spec file (a regular file of at most [`crate::spec::MAX_FILE_BYTES`], read by [`crate::spec::read_text`]).
pub fn parse_file(path: impl AsRef<std::path::Path>) -> Result<Arm, Error> {
    let path = path.as_ref();
    let text = crate::spec::read_text(path).map_err(|e| Error::Io {
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    parse_str(path, &text)
}

/// The techniques a `[[model]]` may name.
const TECHNIQUES: &str = "available: \"fictitious\", \"assumed-modes\", \"polynomial\"";

/// The checker of one spec: its source (for messages) and the parameters declared so far.
struct Checker<'a> {
    src: &'a Source,
    params: Vec<Param>,
}

/// Names become Rust identifiers (module names, parameter fields): lower-case, not a keyword.
fn is_ident(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_lowercase() || c == '_')
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && s != "_"
        && !RUST_KEYWORDS.contains(&s)
}

/// Strict and reserved keywords of all editions (a name must work as a module name).
const RUST_KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern",
    "false", "fn", "for", "gen", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut",
    "pub", "ref", "return", "self", "static", "struct", "super", "trait", "true", "try", "type",
    "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield",
];

impl Checker<'_> {
    fn name(
        &self,
        v: &Spanned<String>,
        key: &str,
        seen: &mut BTreeMap<String, String>,
    ) -> Result<String, Error> {
        let s = v.get_ref();
        if RUST_KEYWORDS.contains(&s.as_str()) {
            return Err(self.err(
                v.span(),
                key,
                format!("name {s:?} is a Rust keyword"),
                Some(&format!(
                    "names become Rust identifiers; add a suffix, e.g. \"{s}1\""
                )),
            ));
        }
        if !is_ident(s) {
            return Err(self.err(
                v.span(),
                key,
                format!("name must be a lower-case identifier, got {s:?}"),
                Some("use letters a-z, digits and '_', starting with a letter, e.g. \"link1\""),
            ));
        }
        let owner = key.strip_suffix(".name").unwrap_or(key);
        if let Some(first) = seen.get(s) {
            return Err(self.err(
                v.span(),
                key,
                format!("name {s:?} is already used by {first}"),
                None,
            ));
        }
        seen.insert(s.clone(), owner.to_string());
        Ok(s.clone())
    }
    /// A finite number within `bound` (the rule of [`Bound::check`], in the spec's words).
    fn number(&self, v: &Spanned<f64>, key: &str, unit: &str, bound: Bound) -> Result<f64, Error> {
        let x = *v.get_ref();
        let field = key.rsplit('.').next().unwrap_or(key);
        bound
            .check(field, unit, x)
            .map_err(|(m, help)| self.err(v.span(), key, m, help))?;
        Ok(x)
    }
    fn positive(&self, v: &Spanned<f64>, key: &str, unit: &str) -> Result<f64, Error> {
        self.number(v, key, unit, Bound::Positive)
    }

    fn non_negative(&self, v: &Spanned<f64>, key: &str, unit: &str) -> Result<f64, Error> {
        self.number(v, key, unit, Bound::NonNegative)
    }

    fn param(
        &mut self,
        name: String,
        default: f64,
        (kind, bound): (ParamKind, Bound),
        doc: String,
        source: Option<Range<usize>>,
    ) -> ParamId {
        let ident = name.replace('.', "_");
        self.params.push(Param {
            name,
            ident,
            default,
            kind,
            doc,
            source,
            bound,
        });
        ParamId(self.params.len() - 1)
    }
    /// Parameter names become Rust fields with `.` replaced by `_`: `link1.root_yoke.mass` and
    /// the mass of a body named `link1_root_yoke` would be the same field.
    fn distinct_idents(&self, spec: &Spec) -> Result<(), Error> {
        let mut idents: BTreeMap<&str, &str> = BTreeMap::new();
        for p in &self.params {
            let Some(first) = idents.insert(&p.ident, &p.name) else {
                continue;
            };
            let owner = p.name.split('.').next().unwrap_or(&p.name);
            let links = spec.links.get_ref().iter().map(|l| &l.name);
            let joints = spec.joints.get_ref().iter().map(|j| &j.name);
            let bodies = spec.bodies.iter().map(|b| &b.name);
            let named = links
                .enumerate()
                .map(|(i, n)| (format!("link[{i}].name"), n))
                .chain(
                    joints
                        .enumerate()
                        .map(|(i, n)| (format!("joint[{i}].name"), n)),
                )
                .chain(
                    bodies
                        .enumerate()
                        .map(|(i, n)| (format!("body[{i}].name"), n)),
                )
                .find(|(_, n)| n.get_ref() == owner);
            let (key, span) = match named {
                Some((key, n)) => (key, n.span()),
                None => ("name".to_string(), spec.name.span()),
            };
            return Err(self.err(
                span,
                &key,
                format!(
                    "parameter {} would clash with {first}: both become the Rust field `{}`",
                    p.name, p.ident
                ),
                Some("rename it"),
            ));
        }
        Ok(())
    }

    /// Checks the whole spec, section by section (in this order: the first error is reported).
    fn arm(mut self, spec: &Spec) -> Result<Arm, Error> {
        let mut names = BTreeMap::new();
        let arm_name = self.name(&spec.name, "name", &mut BTreeMap::new())?;
        self.link_and_joint_counts(spec)?;
        let links = self.links(spec, &mut names)?;
        let joints = self.joints(spec, &mut names)?;
        let bodies = self.bodies(spec, &links, &mut names)?;
        let sensors = self.sensors(spec, &links, &joints)?;
        let models = self.models(spec, &joints)?;
        self.distinct_idents(spec)?;
        Ok(Arm {
            name: arm_name,
            file: self.src.file.clone(),
            links,
            joints,
            bodies,
            sensors,
            models,
            params: self.params,
        })
    }

    /// At least one link, and one joint per link.
    fn link_and_joint_counts(&self, spec: &Spec) -> Result<(), Error> {
        if spec.links.get_ref().is_empty() {
            return Err(self.err(
                spec.links.span(),
                "link",
                "an arm needs at least one [[link]]".into(),
                None,
            ));
        }
        if spec.links.get_ref().len() != spec.joints.get_ref().len() {
            return Err(self.err(
                spec.joints.span(),
                "joint",
                format!(
                    "{} links need {} joints (joint k drives link k), got {}",
                    spec.links.get_ref().len(),
                    spec.links.get_ref().len(),
                    spec.joints.get_ref().len()
                ),
                None,
            ));
        }
        Ok(())
    }
}
