//! From a parsed [`Spec`] to a checked [`Arm`]: physical validity, references, parameters.

use std::collections::BTreeMap;
use std::ops::Range;

use toml::Spanned;

use crate::error::{Error, Source};
use crate::ir::*;
use crate::spec::*;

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

/// Reads, parses and checks a spec file.
pub fn parse_file(path: impl AsRef<std::path::Path>) -> Result<Arm, Error> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    parse_str(path, &text)
}

/// Turns toml's errors into one-line messages with a precise key path: missing keys name the
/// key (at the table that lacks it), unknown keys suggest the closest known one, type errors
/// say what was expected in spec terms.
fn syntax_error(src: &Source, e: &toml::de::Error) -> Error {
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

/// The techniques a `[[model]]` may name.
const TECHNIQUES: &str = "available: \"fictitious\", \"assumed-modes\", \"polynomial\"";

/// Largest number of assumed modes per link a spec may ask.
const MAX_MODES: i64 = 32;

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

struct Checker<'a> {
    src: &'a Source,
    params: Vec<Param>,
}

/// Names become Rust identifiers (module names, parameter fields): lower-case, not a keyword.
/// Largest magnitude accepted for a spec value (SI units). Far beyond any arm (a gear stiffness
/// of 1e12 N m/rad is rigid for every purpose), and small enough that the products in the
/// mass matrix (N² J, m x²) stay finite.
const MAX_MAGNITUDE: f64 = 1e12;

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
    fn err(&self, span: Range<usize>, key: &str, msg: String, hint: Option<&str>) -> Error {
        self.src
            .invalid(span, key, msg, hint.map(|h| h.to_string()))
    }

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

    /// A finite number satisfying `ok`, described by `what` in the message.
    fn number(
        &self,
        v: &Spanned<f64>,
        key: &str,
        unit: &str,
        ok: fn(f64) -> bool,
        what: &str,
    ) -> Result<f64, Error> {
        let x = *v.get_ref();
        let field = key.rsplit('.').next().unwrap_or(key);
        if !x.is_finite() {
            return Err(self.err(
                v.span(),
                key,
                format!("{field} must be a finite number, got {x}"),
                None,
            ));
        }
        if x.abs() > MAX_MAGNITUDE {
            return Err(self.err(
                v.span(),
                key,
                format!("{field} must be at most {MAX_MAGNITUDE:e} in magnitude, got {x:e}"),
                Some("values are in SI units (m, kg, kg m², N m², N m/rad); an absent stiffness is a rigid joint"),
            ));
        }
        if !ok(x) {
            return Err(self.err(
                v.span(),
                key,
                format!(
                    "{field} must be {what}{}, got {x}",
                    if unit.is_empty() {
                        String::new()
                    } else {
                        format!(" {unit}")
                    }
                ),
                None,
            ));
        }
        Ok(x)
    }

    /// The options of an `assumed-modes` model: `modes = N` (1 ..= 32), `skeleton`.
    fn assumed_modes(&self, m: &ModelSpec, key: &str) -> Result<Technique, Error> {
        let s = m.modes.as_ref().ok_or_else(|| {
            self.err(
                m.technique.span(),
                &format!("{key}.modes"),
                "the assumed-modes technique needs `modes = N`".into(),
                Some("the number of cantilever-free modes per link, e.g. modes = 2"),
            )
        })?;
        let n = *s.get_ref();
        if !(1..=MAX_MODES).contains(&n) {
            return Err(self.err(
                s.span(),
                &format!("{key}.modes"),
                format!("modes must be between 1 and {MAX_MODES} per link, got {n}"),
                None,
            ));
        }
        let skeleton = match m.skeleton.as_ref().map(|k| (k, k.get_ref().as_str())) {
            None | Some((_, "yokes")) => Skeleton::Yokes,
            Some((_, "rough")) => Skeleton::Rough,
            Some((k, other)) => {
                return Err(self.err(
                    k.span(),
                    &format!("{key}.skeleton"),
                    format!("unknown skeleton {other:?}"),
                    Some("one of \"yokes\" (yokes as rigid offsets), \"rough\" (beams joint to joint, paper §3.5.3)"),
                ))
            }
        };
        let shapes = match m.shapes.as_ref().map(|k| (k, k.get_ref().as_str())) {
            None | Some((_, "free")) => Shapes::Free,
            Some((_, "loaded")) => Shapes::Loaded,
            Some((k, other)) => {
                return Err(self.err(
                    k.span(),
                    &format!("{key}.shapes"),
                    format!("unknown shapes {other:?}"),
                    Some("one of \"free\" (cantilever-free modes, the paper's), \"loaded\" (modes of the beam carrying its tip load)"),
                ))
            }
        };
        Ok(Technique::AssumedModes {
            modes: n as usize,
            skeleton,
            shapes,
        })
    }

    /// Refuses a technique option given to a technique that does not use it.
    fn options_belong(&self, m: &ModelSpec, key: &str, t: Technique) -> Result<(), Error> {
        let assumed = matches!(t, Technique::AssumedModes { .. });
        let stray = [
            (
                "springs",
                m.springs.as_ref().map(|s| s.span()),
                !matches!(t, Technique::Fictitious { .. }),
            ),
            ("modes", m.modes.as_ref().map(|s| s.span()), !assumed),
            ("skeleton", m.skeleton.as_ref().map(|s| s.span()), !assumed),
            ("shapes", m.shapes.as_ref().map(|s| s.span()), !assumed),
        ];
        // (`reduce` and `tip_curvature` off the polynomial technique are refused before, with
        // their own message.)
        for (field, span, foreign) in stray {
            if let (Some(span), true) = (span, foreign) {
                return Err(self.err(
                    span,
                    &format!("{key}.{field}"),
                    format!("`{field}` is not an option of the {} technique", t.name()),
                    Some("springs: fictitious; modes, skeleton, shapes: assumed-modes; reduce, tip_curvature: polynomial"),
                ));
            }
        }
        Ok(())
    }

    fn positive(&self, v: &Spanned<f64>, key: &str, unit: &str) -> Result<f64, Error> {
        self.number(v, key, unit, |x| x > 0.0, "> 0")
    }

    fn non_negative(&self, v: &Spanned<f64>, key: &str, unit: &str) -> Result<f64, Error> {
        self.number(v, key, unit, |x| x >= 0.0, ">= 0")
    }

    fn param(
        &mut self,
        name: String,
        default: f64,
        kind: ParamKind,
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
        });
        ParamId(self.params.len() - 1)
    }

    fn yoke(&mut self, y: &YokeSpec, key: &str, pname: &str) -> Result<Yoke, Error> {
        let length = self.non_negative(&y.length, &format!("{key}.length"), "m")?;
        let mass = self.non_negative(&y.mass, &format!("{key}.mass"), "kg")?;
        let inertia = match &y.inertia {
            Some(v) => self.non_negative(v, &format!("{key}.inertia"), "kg m²")?,
            None => 0.0,
        };
        let com = match &y.com {
            Some(v) => {
                let c = self.non_negative(v, &format!("{key}.com"), "m")?;
                if c > length {
                    return Err(self.err(
                        v.span(),
                        &format!("{key}.com"),
                        format!("com must lie within the yoke (0 ..= {length} m), got {c}"),
                        None,
                    ));
                }
                c
            }
            None => length / 2.0,
        };
        let length_param = self.param(
            format!("{pname}.length"),
            length,
            ParamKind::Length,
            format!("length of {pname} along the link axis"),
            Some(y.length.span()),
        );
        Ok(Yoke {
            length,
            length_param,
            com,
            com_given: y.com.is_some(),
            mass: self.param(
                format!("{pname}.mass"),
                mass,
                ParamKind::Mass,
                format!("mass of {pname}"),
                Some(y.mass.span()),
            ),
            inertia: self.param(
                format!("{pname}.inertia"),
                inertia,
                ParamKind::Inertia,
                format!("inertia of {pname} about its centre of mass"),
                y.inertia.as_ref().map(|v| v.span()),
            ),
        })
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

    fn arm(mut self, spec: &Spec) -> Result<Arm, Error> {
        let mut names = BTreeMap::new();
        let arm_name = self.name(&spec.name, "name", &mut BTreeMap::new())?;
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

        let mut links = Vec::new();
        for (i, l) in spec.links.get_ref().iter().enumerate() {
            let key = format!("link[{i}]");
            let name = self.name(&l.name, &format!("{key}.name"), &mut names)?;
            let length = self.positive(&l.length, &format!("{key}.length"), "m")?;
            let ei = self.positive(&l.ei, &format!("{key}.ei"), "N m²")?;
            let mass = match (&l.mass, &l.mass_per_length) {
                (Some(m), None) => self.positive(m, &format!("{key}.mass"), "kg")?,
                (None, Some(mpl)) => {
                    self.positive(mpl, &format!("{key}.mass_per_length"), "kg/m")? * length
                }
                (Some(m), Some(_)) => {
                    return Err(self.err(
                        m.span(),
                        &format!("{key}.mass"),
                        "give either mass or mass_per_length, not both".into(),
                        None,
                    ))
                }
                (None, None) => {
                    // At the `[[link]]` header, like toml's own missing-key errors.
                    let at = self
                        .src
                        .array_table_header("link", i)
                        .unwrap_or(l.name.span().start);
                    return Err(self.err(
                        at..at,
                        &format!("{key}.mass"),
                        "missing key `mass` (or `mass_per_length`)".into(),
                        Some("the flexible part's mass in kg, e.g. mass = 6.5"),
                    ));
                }
            };
            let ei = self.param(
                format!("{name}.ei"),
                ei,
                ParamKind::BendingStiffness,
                format!("bending stiffness EI of {name}"),
                Some(l.ei.span()),
            );
            let mass = self.param(
                format!("{name}.mass"),
                mass,
                ParamKind::Mass,
                format!("mass of the flexible part of {name}"),
                l.mass.as_ref().map(|m| m.span()),
            );
            let root_yoke = match &l.root_yoke {
                Some(y) => {
                    Some(self.yoke(y, &format!("{key}.root_yoke"), &format!("{name}.root_yoke"))?)
                }
                None => None,
            };
            let tip_yoke = match &l.tip_yoke {
                Some(y) => {
                    Some(self.yoke(y, &format!("{key}.tip_yoke"), &format!("{name}.tip_yoke"))?)
                }
                None => None,
            };
            let factor = match &l.rotary_inertia_factor {
                Some(v) => self.non_negative(v, &format!("{key}.rotary_inertia_factor"), "")?,
                None => 1.0,
            };
            let rotary_inertia_factor = self.param(
                format!("{name}.rotary_inertia_factor"),
                factor,
                ParamKind::Factor,
                format!(
                    "factor on the rotary inertia of the beam pieces of {name} (1: uniform bars)"
                ),
                l.rotary_inertia_factor.as_ref().map(|v| v.span()),
            );
            links.push(Link {
                name,
                length,
                ei,
                mass,
                root_yoke,
                tip_yoke,
                rotary_inertia_factor,
            });
        }

        let mut joints = Vec::new();
        for (i, j) in spec.joints.get_ref().iter().enumerate() {
            let key = format!("joint[{i}]");
            let name = self.name(&j.name, &format!("{key}.name"), &mut names)?;
            let n = self.number(
                &j.gear_ratio,
                &format!("{key}.gear_ratio"),
                "",
                |x| x != 0.0,
                "non-zero",
            )?;
            let mut motor = 0.0;
            for (v, field) in [
                (&j.rotor_inertia, "rotor_inertia"),
                (&j.tachometer_inertia, "tachometer_inertia"),
                (&j.wave_generator_inertia, "wave_generator_inertia"),
            ] {
                if let Some(v) = v {
                    motor += self.non_negative(v, &format!("{key}.{field}"), "kg m²")?;
                }
            }
            let direction = match &j.rotor_direction {
                None => 1.0,
                Some(d) if *d.get_ref() == 1 || *d.get_ref() == -1 => *d.get_ref() as f64,
                Some(d) => {
                    return Err(self.err(
                        d.span(),
                        &format!("{key}.rotor_direction"),
                        format!("rotor_direction must be 1 or -1, got {}", d.get_ref()),
                        None,
                    ))
                }
            };
            let gear_ratio = self.param(
                format!("{name}.gear_ratio"),
                n,
                ParamKind::GearRatio,
                format!("gear ratio of {name}"),
                Some(j.gear_ratio.span()),
            );
            let motor_inertia = self.param(
                format!("{name}.motor_inertia"),
                motor,
                ParamKind::Inertia,
                format!("motor-side inertia of {name} (rotor + tachometer + wave generator)"),
                None,
            );
            let gear_stiffness = match &j.gear_stiffness {
                Some(v) => {
                    let k = self.positive(v, &format!("{key}.gear_stiffness"), "N m/rad")?;
                    Some(self.param(
                        format!("{name}.gear_stiffness"),
                        k,
                        ParamKind::Stiffness,
                        format!("gear stiffness of {name}"),
                        Some(v.span()),
                    ))
                }
                None => None,
            };
            let torquemeter_stiffness = match &j.torquemeter_stiffness {
                Some(v) => {
                    let k = self.positive(v, &format!("{key}.torquemeter_stiffness"), "N m/rad")?;
                    Some(self.param(
                        format!("{name}.torquemeter_stiffness"),
                        k,
                        ParamKind::Stiffness,
                        format!("torquemeter stiffness of {name}"),
                        Some(v.span()),
                    ))
                }
                None => None,
            };
            let angle = if i == 0 {
                if let Some(c) = &j.configuration_deg {
                    return Err(self.err(
                        c.span(),
                        &format!("{key}.configuration_deg"),
                        "the base joint's angle does not enter the linear model".into(),
                        Some("remove it; configuration angles start at joint 2"),
                    ));
                }
                None
            } else {
                let deg = match &j.configuration_deg {
                    Some(c) => self.number(
                        c,
                        &format!("{key}.configuration_deg"),
                        "deg",
                        |_| true,
                        "finite",
                    )?,
                    None => 0.0,
                };
                Some(self.param(
                    format!("theta{}", i + 1),
                    deg.to_radians(),
                    ParamKind::Angle,
                    format!(
                        "configuration angle of {name} (link {} relative to link {i})",
                        i + 1
                    ),
                    j.configuration_deg.as_ref().map(|c| c.span()),
                ))
            };
            joints.push(Joint {
                name,
                gear_ratio,
                motor_inertia,
                gear_stiffness,
                torquemeter_stiffness,
                rotor_direction: direction,
                angle,
            });
        }

        let link_index = |s: &Spanned<String>| links.iter().position(|l| &l.name == s.get_ref());
        // A reference to a link by name, or an error listing the links.
        let link_ref = |this: &Self, r: &Spanned<String>, key: &str| -> Result<usize, Error> {
            link_index(r).ok_or_else(|| {
                let names: Vec<&str> = links.iter().map(|l| l.name.as_str()).collect();
                this.err(
                    r.span(),
                    key,
                    format!("no link named {:?}", r.get_ref()),
                    Some(&format!("links are: {}", names.join(", "))),
                )
            })
        };
        let mut bodies = Vec::new();
        for (i, b) in spec.bodies.iter().enumerate() {
            let key = format!("body[{i}]");
            let name = self.name(&b.name, &format!("{key}.name"), &mut names)?;
            let link = link_ref(&self, &b.link, &format!("{key}.link"))?;
            let spans: Vec<Range<usize>> = b.position.get_ref().iter().map(|x| x.span()).collect();
            let pos: Vec<f64> = b.position.get_ref().iter().map(|x| *x.get_ref()).collect();
            if pos.len() != 2 || pos.iter().any(|x| !x.is_finite()) {
                return Err(self.err(
                    b.position.span(),
                    &format!("{key}.position"),
                    format!("position must be two finite numbers [x, y] in m, got {pos:?}"),
                    None,
                ));
            }
            let mass = self.non_negative(&b.mass, &format!("{key}.mass"), "kg")?;
            let inertia = match &b.inertia {
                Some(v) => self.non_negative(v, &format!("{key}.inertia"), "kg m²")?,
                None => 0.0,
            };
            let mass = self.param(
                format!("{name}.mass"),
                mass,
                ParamKind::Mass,
                format!("mass of {name}"),
                Some(b.mass.span()),
            );
            let inertia = self.param(
                format!("{name}.inertia"),
                inertia,
                ParamKind::Inertia,
                format!("inertia of {name} about its centre of mass"),
                b.inertia.as_ref().map(|v| v.span()),
            );
            let link_name = &links[link].name;
            let position_params = [0, 1].map(|k| {
                self.param(
                    format!("{name}.position_{}", ["x", "y"][k]),
                    pos[k],
                    ParamKind::Length,
                    format!(
                        "{} of the centre of mass of {name} in {link_name}'s frame (valid on the rigid piece its spec position puts it on)",
                        ["abscissa", "ordinate"][k]
                    ),
                    Some(spans[k].clone()),
                )
            });
            bodies.push(Body {
                name,
                link,
                position: [pos[0], pos[1]],
                position_params,
                mass,
                inertia,
            });
        }

        let mut sensors = Vec::new();
        let mut sensor_names = BTreeMap::new();
        for (i, s) in spec.sensors.iter().enumerate() {
            let key = format!("sensor[{i}]");
            let name = self.name(&s.name, &format!("{key}.name"), &mut sensor_names)?;
            let joint = |this: &Self, article: &str| -> Result<usize, Error> {
                let kind = s.kind.get_ref();
                if let Some(l) = &s.link {
                    return Err(this.err(
                        l.span(),
                        &format!("{key}.link"),
                        format!("{article} {kind} reads a joint, `link` does not apply"),
                        Some("remove it, or use kind = \"gyrometer\" for a link's angular rate"),
                    ));
                }
                let j = s.joint.as_ref().ok_or_else(|| {
                    this.err(
                        s.kind.span(),
                        &format!("{key}.joint"),
                        format!("{article} {kind} needs `joint = \"…\"`"),
                        None,
                    )
                })?;
                joints
                    .iter()
                    .position(|x| &x.name == j.get_ref())
                    .ok_or_else(|| {
                        this.err(
                            j.span(),
                            &format!("{key}.joint"),
                            format!("no joint named {:?}", j.get_ref()),
                            Some(&format!(
                                "joints are: {}",
                                joints
                                    .iter()
                                    .map(|j| j.name.as_str())
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            )),
                        )
                    })
            };
            let kind = match s.kind.get_ref().as_str() {
                "encoder" => SensorKind::Encoder {
                    joint: joint(&self, "an")?,
                },
                "tachometer" => SensorKind::Tachometer {
                    joint: joint(&self, "a")?,
                },
                "torquemeter" => SensorKind::Torquemeter {
                    joint: joint(&self, "a")?,
                },
                kind @ ("gyrometer" | "tip_position") => {
                    if let Some(j) = &s.joint {
                        return Err(self.err(
                            j.span(),
                            &format!("{key}.joint"),
                            format!("a {kind} reads a link, `joint` does not apply"),
                            Some("remove it, or use kind = \"encoder\" or \"tachometer\" for a joint"),
                        ));
                    }
                    let l = s.link.as_ref().ok_or_else(|| {
                        self.err(
                            s.kind.span(),
                            &format!("{key}.link"),
                            format!("a {kind} needs `link = \"…\"`"),
                            None,
                        )
                    })?;
                    let link = link_ref(&self, l, &format!("{key}.link"))?;
                    if kind == "gyrometer" {
                        SensorKind::Gyrometer { link }
                    } else {
                        SensorKind::TipPosition { link }
                    }
                }
                other => {
                    return Err(self.err(
                        s.kind.span(),
                        &format!("{key}.kind"),
                        format!("unknown sensor kind {other:?}"),
                        Some("one of \"encoder\", \"tachometer\", \"gyrometer\", \"torquemeter\", \"tip_position\""),
                    ))
                }
            };
            sensors.push(Sensor { name, kind });
        }

        let mut models = Vec::new();
        let mut model_names = BTreeMap::new();
        for (i, m) in spec.models.iter().enumerate() {
            let key = format!("model[{i}]");
            let name = self.name(&m.name, &format!("{key}.name"), &mut model_names)?;
            let technique = match m.technique.get_ref().as_str() {
                "fictitious" => {
                    let s = m.springs.as_ref().ok_or_else(|| {
                        self.err(
                            m.technique.span(),
                            &format!("{key}.springs"),
                            "the fictitious technique needs `springs = N`".into(),
                            Some("the number of fictitious springs per link, e.g. springs = 2"),
                        )
                    })?;
                    let n = *s.get_ref();
                    if !(1..=256).contains(&n) {
                        return Err(self.err(
                            s.span(),
                            &format!("{key}.springs"),
                            format!("springs must be between 1 and 256 per link, got {n}"),
                            None,
                        ));
                    }
                    Technique::Fictitious {
                        springs: n as usize,
                    }
                }
                "assumed-modes" => self.assumed_modes(m, &key)?,
                "polynomial" => {
                    if let Some(s) = &m.springs {
                        return Err(self.err(
                            s.span(),
                            &format!("{key}.springs"),
                            "the polynomial technique has one superelement per link, `springs` does not apply".into(),
                            Some("remove it, or use reduce = \"truncate\" or \"project\" for 2 shape coordinates per link"),
                        ));
                    }
                    let reduce = match m.reduce.as_ref().map(|r| (r, r.get_ref().as_str())) {
                        None => None,
                        Some((_, "truncate")) => Some(Reduction::Truncate),
                        Some((_, "project")) => Some(Reduction::Project),
                        Some((r, other)) => {
                            return Err(self.err(
                                r.span(),
                                &format!("{key}.reduce"),
                                format!("unknown reduction {other:?}"),
                                Some("one of \"truncate\", \"project\" (or no `reduce` for the full model)"),
                            ))
                        }
                    };
                    Technique::Polynomial {
                        reduce,
                        tip_curvature: m.tip_curvature.as_ref().is_some_and(|t| *t.get_ref()),
                    }
                }
                other => {
                    return Err(self.err(
                        m.technique.span(),
                        &format!("{key}.technique"),
                        format!("unknown technique {other:?}"),
                        Some(TECHNIQUES),
                    ))
                }
            };
            if let (false, Some(r)) = (matches!(technique, Technique::Polynomial { .. }), &m.reduce)
            {
                return Err(self.err(
                    r.span(),
                    &format!("{key}.reduce"),
                    "`reduce` applies to the polynomial technique only".into(),
                    Some("remove it, or use technique = \"polynomial\""),
                ));
            }
            if let (false, Some(t)) = (
                matches!(technique, Technique::Polynomial { .. }),
                &m.tip_curvature,
            ) {
                return Err(self.err(
                    t.span(),
                    &format!("{key}.tip_curvature"),
                    "`tip_curvature` applies to the polynomial technique only".into(),
                    Some("remove it, or use technique = \"polynomial\""),
                ));
            }
            self.options_belong(m, &key, technique)?;
            let joint_model = match m.joints.as_ref().map(|j| (j, j.get_ref().as_str())) {
                None | Some((_, "rigid")) => JointModel::Rigid,
                Some((j, "flexible")) => {
                    if let Some(bad) = joints
                        .iter()
                        .find(|x| x.gear_stiffness.is_none() && x.torquemeter_stiffness.is_none())
                    {
                        return Err(self.err(
                            j.span(),
                            &format!("{key}.joints"),
                            format!("flexible joints need a stiffness, and {} has none", bad.name),
                            Some("give the joint gear_stiffness and/or torquemeter_stiffness (N m/rad)"),
                        ));
                    }
                    JointModel::Flexible
                }
                Some((j, other)) => {
                    return Err(self.err(
                        j.span(),
                        &format!("{key}.joints"),
                        format!("unknown joint model {other:?}"),
                        Some("one of \"rigid\", \"flexible\""),
                    ))
                }
            };
            models.push(ModelRequest {
                name,
                technique,
                joints: joint_model,
            });
        }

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
}
