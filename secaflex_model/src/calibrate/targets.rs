//! Calibration targets: reference poles and zeros in a TOML file, each with the set it belongs
//! to, its value (modulus, rad/s) and its type (`imaginary` pair `±x j` or `real` pair `±x`).
//!
//! ```toml
//! description = "SECAFLEX, paper §3.4"     # optional
//! [model]                                  # optional: the model the values refer to
//! technique = "fictitious"                 # default
//! springs = 2                              # default 2
//! joints = "rigid"                         # default
//! theta2_deg = 0.0                         # default: the spec's configuration
//! [[target]]
//! set = "free_modes"                       # see [`RootSet`] for the names
//! value = 8.47                             # rad/s, > 0
//! type = "imaginary"                       # or "real"
//! rank = 1                                 # optional, 1-based: the k-th root of the set by modulus
//! ```
//!
//! Without `rank`, the targets of a set are its lowest roots, in the order of their values.
//! Every problem is reported with the file, line, column and key (`target[3].value`).

use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;

use modelgen::error::Source;
use modelgen::{JointModel, Technique};
use modelgen_rt::meta;

use crate::analysis::datasheet::{Report, RootList};

/// One root set of the data sheet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum RootSet {
    /// Non-zero roots of Δ.
    FreeModes,
    /// Zeros of θ1/Γ1.
    Nj11,
    /// Zeros of θ1/Γ2.
    Nj12,
    /// Zeros of θ2/Γ2.
    Nj22,
    /// Zeros of ω/Γ1.
    Ne1,
    /// Zeros of ω/Γ2.
    Ne2,
    /// Joint 1 locked: free modes.
    Locked1FreeModes,
    /// Joint 1 locked: zeros of θ2/Γ2.
    Locked1Nj22,
    /// Joint 1 locked: zeros of ω/Γ2.
    Locked1Ne2,
    /// Joint 2 locked: free modes.
    Locked2FreeModes,
    /// Joint 2 locked: zeros of θ1/Γ1 (the paper's nj^l).
    Locked2Nj11,
    /// Joint 2 locked: zeros of ω/Γ1 (the paper's ne^l).
    Locked2Ne1,
}

impl RootSet {
    /// Every set, in data-sheet order.
    pub const ALL: [RootSet; 12] = [
        RootSet::FreeModes,
        RootSet::Nj11,
        RootSet::Nj12,
        RootSet::Nj22,
        RootSet::Ne1,
        RootSet::Ne2,
        RootSet::Locked1FreeModes,
        RootSet::Locked1Nj22,
        RootSet::Locked1Ne2,
        RootSet::Locked2FreeModes,
        RootSet::Locked2Nj11,
        RootSet::Locked2Ne1,
    ];

    /// The name used in targets files: the JSON contract's path without `zeros.`.
    pub fn name(self) -> &'static str {
        match self {
            RootSet::FreeModes => "free_modes",
            RootSet::Nj11 => "nj11",
            RootSet::Nj12 => "nj12",
            RootSet::Nj22 => "nj22",
            RootSet::Ne1 => "ne1",
            RootSet::Ne2 => "ne2",
            RootSet::Locked1FreeModes => "locked.joint1.free_modes",
            RootSet::Locked1Nj22 => "locked.joint1.nj22",
            RootSet::Locked1Ne2 => "locked.joint1.ne2",
            RootSet::Locked2FreeModes => "locked.joint2.free_modes",
            RootSet::Locked2Nj11 => "locked.joint2.nj11",
            RootSet::Locked2Ne1 => "locked.joint2.ne1",
        }
    }

    /// The set named `name`.
    pub fn from_name(name: &str) -> Option<RootSet> {
        RootSet::ALL.into_iter().find(|s| s.name() == name)
    }

    /// This set in a data-sheet report.
    pub fn of(self, r: &Report) -> &RootList {
        match self {
            RootSet::FreeModes => &r.free_modes,
            RootSet::Nj11 => &r.zeros[0],
            RootSet::Nj12 => &r.zeros[1],
            RootSet::Nj22 => &r.zeros[2],
            RootSet::Ne1 => &r.zeros[3],
            RootSet::Ne2 => &r.zeros[4],
            RootSet::Locked1FreeModes => &r.locked1[0],
            RootSet::Locked1Nj22 => &r.locked1[1],
            RootSet::Locked1Ne2 => &r.locked1[2],
            RootSet::Locked2FreeModes => &r.locked2[0],
            RootSet::Locked2Nj11 => &r.locked2[1],
            RootSet::Locked2Ne1 => &r.locked2[2],
        }
    }
}

/// The type of a ± pair of roots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PairType {
    /// `±x j`: `s² < 0`.
    Imaginary,
    /// `±x`: `s² > 0`.
    Real,
}

impl PairType {
    /// `imaginary` or `real`.
    pub fn name(self) -> &'static str {
        match self {
            PairType::Imaginary => "imaginary",
            PairType::Real => "real",
        }
    }
}

/// One target.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// The set.
    pub set: RootSet,
    /// 0-based rank of the root in its set, sorted by modulus.
    pub rank: usize,
    /// Modulus, rad/s.
    pub value: f64,
    /// Expected type.
    pub kind: PairType,
    /// 1-based line of the target in its file.
    pub line: usize,
}

/// A parsed targets file.
#[derive(Debug, Clone, PartialEq)]
pub struct Targets {
    /// The file.
    pub file: PathBuf,
    /// Its description, if any.
    pub description: Option<String>,
    /// Technique of the model the values refer to.
    pub technique: Technique,
    /// Joint model.
    pub joints: JointModel,
    /// Configuration angle θ2, degrees (`None`: the spec's).
    pub theta2_deg: Option<f64>,
    /// The targets, in file order.
    pub targets: Vec<Target>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TargetsFile {
    #[serde(default)]
    description: Option<String>,
    #[serde(default)]
    model: Option<ModelSection>,
    #[serde(default)]
    target: Option<Spanned<Vec<TargetEntry>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelSection {
    #[serde(default)]
    technique: Option<Spanned<String>>,
    #[serde(default)]
    springs: Option<Spanned<i64>>,
    #[serde(default)]
    joints: Option<Spanned<String>>,
    #[serde(default)]
    theta2_deg: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TargetEntry {
    set: Spanned<String>,
    value: Spanned<f64>,
    #[serde(rename = "type")]
    kind: Spanned<String>,
    #[serde(default)]
    rank: Option<Spanned<i64>>,
}

/// Reads and checks a targets file.
pub fn parse_file(path: impl AsRef<Path>) -> Result<Targets, modelgen::Error> {
    let path = path.as_ref();
    let text = modelgen::spec::read_text(path).map_err(|e| {
        modelgen::Error::Request(format!("{}: cannot read targets file: {e}", path.display()))
    })?;
    parse_str(path, &text)
}

/// Parses and checks a targets text; `file` is used in messages.
pub fn parse_str(file: impl AsRef<Path>, text: &str) -> Result<Targets, modelgen::Error> {
    let src = Source::new(file, text);
    let raw: TargetsFile = toml::from_str(text).map_err(|e| syntax_error(&src, &e))?;
    let model = match &raw.model {
        Some(m) => parse_model(&src, m)?,
        None => ModelChoice::default(),
    };
    let entries = match &raw.target {
        Some(t) if !t.get_ref().is_empty() => t.get_ref(),
        _ => {
            return Err(src.invalid(
                0..0,
                "target",
                "no targets: add [[target]] tables with set, value and type",
                None,
            ))
        }
    };
    let mut targets = Vec::new();
    // Explicit ranks, per set: (target index, rank, span).
    let mut explicit: Vec<(RootSet, Option<usize>, usize)> = Vec::new();
    for (i, t) in entries.iter().enumerate() {
        targets.push(parse_target(&src, i, t, &mut explicit)?);
    }
    rank_targets(&src, entries, &mut targets)?;
    Ok(Targets {
        file: src.file.clone(),
        description: raw.description,
        technique: Technique::Fictitious {
            springs: model.springs,
        },
        joints: model.joints,
        theta2_deg: model.theta2_deg,
        targets,
    })
}

/// A TOML syntax or shape error at its file:line:col and key.
fn syntax_error(src: &Source, e: &toml::de::Error) -> modelgen::Error {
    let span = e.span().unwrap_or(0..0);
    let message = e.message().trim().lines().next().unwrap_or("").trim();
    modelgen::Error::Syntax {
        location: src.location(span.start),
        key: src.key_path_at(span.start),
        message: message.replace("`type`", "`type` (\"imaginary\" or \"real\")"),
        hint: None,
    }
}

/// The `[model]` table, checked.
struct ModelChoice {
    springs: usize,
    joints: JointModel,
    theta2_deg: Option<f64>,
}

impl Default for ModelChoice {
    fn default() -> Self {
        ModelChoice {
            springs: 2,
            joints: JointModel::Rigid,
            theta2_deg: None,
        }
    }
}

/// Checks the `[model]` table: technique, springs, joints, theta2_deg.
fn parse_model(src: &Source, m: &ModelSection) -> Result<ModelChoice, modelgen::Error> {
    let bad =
        |span: Range<usize>, key: &str, message: String| src.invalid(span, key, message, None);
    let mut out = ModelChoice::default();
    if let Some(t) = &m.technique {
        if meta::Technique::from_name(t.get_ref()) != Some(meta::Technique::Fictitious) {
            return Err(bad(
                t.span(),
                "model.technique",
                format!(
                    "unknown technique {:?} (available: \"{}\")",
                    t.get_ref(),
                    meta::Technique::Fictitious
                ),
            ));
        }
    }
    if let Some(s) = &m.springs {
        let n = *s.get_ref();
        if !(1..=256).contains(&n) {
            return Err(bad(
                s.span(),
                "model.springs",
                format!("springs must be between 1 and 256 per link, got {n}"),
            ));
        }
        out.springs = n as usize;
    }
    if let Some(j) = &m.joints {
        out.joints = match JointModel::from_name(j.get_ref()) {
            Some(jm) => jm,
            None => {
                let other = j.get_ref();
                return Err(bad(
                    j.span(),
                    "model.joints",
                    format!(
                        "unknown joint model {other:?} (one of {})",
                        JointModel::ALL
                            .iter()
                            .map(|j| format!("{:?}", j.name()))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
        };
    }
    if let Some(t) = &m.theta2_deg {
        if !t.get_ref().is_finite() {
            return Err(bad(
                t.span(),
                "model.theta2_deg",
                format!("theta2_deg must be a finite number, got {}", t.get_ref()),
            ));
        }
        out.theta2_deg = Some(*t.get_ref());
    }
    Ok(out)
}

/// Checks `[[target]]` number `i` (set, value, type, rank); `explicit` collects the sets'
/// ranks so far (set, rank, target index) to refuse a set mixing explicit and implicit ranks.
fn parse_target(
    src: &Source,
    i: usize,
    t: &TargetEntry,
    explicit: &mut Vec<(RootSet, Option<usize>, usize)>,
) -> Result<Target, modelgen::Error> {
    let bad =
        |span: Range<usize>, key: &str, message: String| src.invalid(span, key, message, None);
    let key = |k: &str| format!("target[{i}].{k}");
    let set = RootSet::from_name(t.set.get_ref()).ok_or_else(|| {
        bad(
            t.set.span(),
            &key("set"),
            format!(
                "unknown set {:?} (one of {})",
                t.set.get_ref(),
                RootSet::ALL
                    .iter()
                    .map(|s| format!("\"{}\"", s.name()))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )
    })?;
    let value = *t.value.get_ref();
    if !(value.is_finite() && value > 0.0) {
        return Err(bad(
            t.value.span(),
            &key("value"),
            format!("value must be a finite modulus > 0 rad/s, got {value}"),
        ));
    }
    let kind = match t.kind.get_ref().as_str() {
        "imaginary" => PairType::Imaginary,
        "real" => PairType::Real,
        other => {
            return Err(bad(
                t.kind.span(),
                &key("type"),
                format!("unknown type {other:?} (one of \"imaginary\", \"real\")"),
            ))
        }
    };
    let rank = match &t.rank {
        Some(r) if *r.get_ref() >= 1 && *r.get_ref() <= 10_000 => Some(*r.get_ref() as usize - 1),
        Some(r) => {
            return Err(bad(
                r.span(),
                &key("rank"),
                format!("rank must be between 1 and 10000, got {}", r.get_ref()),
            ))
        }
        None => None,
    };
    if let Some((_, _, first)) = explicit
        .iter()
        .find(|(s, r, _)| *s == set && r.is_some() != rank.is_some())
    {
        return Err(bad(
            t.set.span(),
            &key(if rank.is_some() { "rank" } else { "set" }),
            format!(
                "set {:?}: give `rank` to every target of the set or to none (target[{first}] differs)",
                set.name()
            ),
        ));
    }
    explicit.push((set, rank, i));
    Ok(Target {
        set,
        rank: rank.unwrap_or(usize::MAX),
        value,
        kind,
        line: src.location(t.set.span().start).line,
    })
}

/// Gives the targets of a set without `rank` theirs by value, then checks, per set, that the
/// ranks are unique and increase with the value (roots are ranked by modulus).
fn rank_targets(
    src: &Source,
    entries: &[TargetEntry],
    targets: &mut [Target],
) -> Result<(), modelgen::Error> {
    for set in RootSet::ALL {
        let mut idx: Vec<usize> = (0..targets.len())
            .filter(|&i| targets[i].set == set)
            .collect();
        if idx.is_empty() {
            continue;
        }
        if targets[idx[0]].rank == usize::MAX {
            idx.sort_by(|&a, &b| targets[a].value.total_cmp(&targets[b].value));
            for (r, &i) in idx.iter().enumerate() {
                targets[i].rank = r;
            }
        }
        idx.sort_by_key(|&i| targets[i].rank);
        for w in idx.windows(2) {
            let (a, b) = (&targets[w[0]], &targets[w[1]]);
            let entry = &entries[w[1]];
            if a.rank == b.rank {
                return Err(src.invalid(
                    entry.rank.as_ref().map_or(entry.set.span(), |r| r.span()),
                    format!("target[{}].rank", w[1]),
                    format!(
                        "set {:?} has two targets of rank {}",
                        set.name(),
                        b.rank + 1
                    ),
                    None,
                ));
            }
            if a.value > b.value {
                return Err(src.invalid(
                    entry.value.span(),
                    format!("target[{}].value", w[1]),
                    format!(
                        "set {:?}: rank {} has value {} below rank {}'s {} (roots are ranked by modulus)",
                        set.name(),
                        b.rank + 1,
                        b.value,
                        a.rank + 1,
                        a.value
                    ),
                    None,
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranks_follow_values_and_errors_name_line_and_key() {
        let t = parse_str(
            "t.toml",
            "[[target]]\nset = \"nj11\"\nvalue = 9.0\ntype = \"imaginary\"\n\
             [[target]]\nset = \"nj11\"\nvalue = 4.0\ntype = \"real\"\n",
        )
        .unwrap();
        assert_eq!(t.targets[0].rank, 1);
        assert_eq!(t.targets[1].rank, 0);
        assert_eq!(t.targets[1].line, 6);
        let e = parse_str(
            "t.toml",
            "[[target]]\nset = \"nj11\"\nvalue = -1.0\ntype = \"imaginary\"\n",
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.toml:3:9: target[0].value: value must be a finite modulus > 0 rad/s, got -1"
        );
        let e = parse_str(
            "t.toml",
            "[[target]]\nset = \"nj13\"\nvalue = 1.0\ntype = \"real\"\n",
        )
        .unwrap_err();
        assert!(e
            .to_string()
            .starts_with("t.toml:2:7: target[0].set: unknown set \"nj13\""));
        let e = parse_str("t.toml", "[[target]]\nset = \"nj11\"\nvalue = 1.0\n").unwrap_err();
        assert!(e.to_string().contains("missing field `type`"), "{e}");
        let e = parse_str(
            "t.toml",
            "[[target]]\nset = \"nj11\"\nvalue = 1.0\ntype = \"real\"\nrnak = 1\n",
        )
        .unwrap_err();
        assert!(e.to_string().starts_with("t.toml:5:1: target[0]"), "{e}");
    }
}
