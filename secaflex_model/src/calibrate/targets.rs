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
//! [[target]]                               # a set named by its transfer, on any chain
//! set = "transfer"
//! input = "hub"                            # a joint (its torque; `hub.torque` also reads)
//! output = "tip"                           # a sensor of the spec
//! locked = ["elbow"]                       # optional: joints held fixed (also for "free_modes")
//! theta2 = 45                              # optional: this target's configuration, degrees
//! value = 41.3
//! type = "real"
//! ```
//!
//! Without `rank`, the targets of a set are its lowest roots, in the order of their values; a
//! set is its name, locked joints and configuration (the same transfer in two poses is two
//! sets). Every problem is reported with the file, line, column and key (`target[3].value`);
//! [`parse_file_for`] also checks the joint, sensor and configuration names against an arm.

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

/// One target named by the paper's sets (the form code builds by hand; a targets file is
/// read into [`Entry`], which also names sets by transfer).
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

/// Targets named by the paper's sets, at one configuration (see [`TargetFile`] for the
/// general form).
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

/// The set a target belongs to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SetRef {
    /// A set of the paper's 2-joint data sheet.
    Paper(RootSet),
    /// The free modes with the joints `locked` held fixed (any chain).
    FreeModes {
        /// Locked joints, by name.
        locked: Vec<String>,
    },
    /// The zeros of the transfer from joint `input`'s torque to sensor `output`, with the
    /// joints `locked` held fixed (any chain).
    Transfer {
        /// The joint whose torque drives (its name, without `.torque`).
        input: String,
        /// The sensor.
        output: String,
        /// Locked joints, by name.
        locked: Vec<String>,
    },
}

impl SetRef {
    /// The set as the residual table names it: the paper's name, `free_modes`, or
    /// `input → output`, with ` [J locked]` when joints are locked.
    pub fn label(&self) -> String {
        let with_locked = |s: String, locked: &[String]| {
            if locked.is_empty() {
                s
            } else {
                format!("{s} [{} locked]", locked.join(", "))
            }
        };
        match self {
            SetRef::Paper(s) => s.name().to_string(),
            SetRef::FreeModes { locked } => with_locked("free_modes".into(), locked),
            SetRef::Transfer {
                input,
                output,
                locked,
            } => with_locked(format!("{input} → {output}"), locked),
        }
    }
}

/// One target of a targets file.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// The set.
    pub set: SetRef,
    /// The configuration angles this target was measured at, degrees, by runtime parameter
    /// name (`theta2`, …), sorted by name; the others are the file's or the spec's.
    pub pose: Vec<(String, f64)>,
    /// 0-based rank of the root in its set, sorted by modulus.
    pub rank: usize,
    /// Modulus, rad/s.
    pub value: f64,
    /// Expected type.
    pub kind: PairType,
    /// 1-based line of the target in its file.
    pub line: usize,
}

impl Entry {
    /// The set and pose as the residual table names them (`hub → tip @ θ2 = 45°`).
    pub fn label(&self) -> String {
        let mut s = self.set.label();
        for (i, (name, deg)) in self.pose.iter().enumerate() {
            let angle = name
                .strip_prefix("theta")
                .map_or(name.clone(), |k| format!("θ{k}"));
            s.push_str(if i == 0 { " @ " } else { ", " });
            s.push_str(&format!("{angle} = {deg}°"));
        }
        s
    }

    /// True when `other` belongs to the same set: same name, locked joints and pose.
    pub fn same_set(&self, other: &Entry) -> bool {
        self.set == other.set
            && self.pose.len() == other.pose.len()
            && self
                .pose
                .iter()
                .zip(&other.pose)
                .all(|(a, b)| a.0 == b.0 && a.1.to_bits() == b.1.to_bits())
    }
}

impl From<&Target> for Entry {
    fn from(t: &Target) -> Self {
        Entry {
            set: SetRef::Paper(t.set),
            pose: Vec::new(),
            rank: t.rank,
            value: t.value,
            kind: t.kind,
            line: t.line,
        }
    }
}

/// A parsed targets file.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetFile {
    /// The file.
    pub file: PathBuf,
    /// Its description, if any.
    pub description: Option<String>,
    /// Technique of the model the values refer to.
    pub technique: Technique,
    /// Joint model.
    pub joints: JointModel,
    /// Configuration angle θ2 of every target without its own, degrees (`None`: the spec's).
    pub theta2_deg: Option<f64>,
    /// The targets, in file order.
    pub targets: Vec<Entry>,
}

impl From<&Targets> for TargetFile {
    fn from(t: &Targets) -> Self {
        TargetFile {
            file: t.file.clone(),
            description: t.description.clone(),
            technique: t.technique,
            joints: t.joints,
            theta2_deg: t.theta2_deg,
            targets: t.targets.iter().map(Entry::from).collect(),
        }
    }
}

impl From<&TargetFile> for TargetFile {
    fn from(t: &TargetFile) -> Self {
        t.clone()
    }
}

/// The names a targets file may use for one arm (its model's joints and sensors).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Vocabulary {
    /// The joints, from the base outwards.
    pub joints: Vec<String>,
    /// Each sensor, with the joint (index) whose coordinates it reads, if one.
    pub outputs: Vec<(String, Option<usize>)>,
    /// The configuration angles (`theta2`, …): runtime parameter names.
    pub angles: Vec<String>,
    /// True when the arm has the paper's 2-joint data sheet (the names `nj11` … apply).
    pub paper: bool,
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

type Angle = Option<Spanned<toml::Value>>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TargetEntry {
    set: Spanned<String>,
    value: Spanned<f64>,
    #[serde(rename = "type")]
    kind: Spanned<String>,
    #[serde(default)]
    rank: Option<Spanned<i64>>,
    #[serde(default)]
    input: Option<Spanned<String>>,
    #[serde(default)]
    output: Option<Spanned<String>>,
    #[serde(default)]
    locked: Option<Spanned<Vec<Spanned<String>>>>,
    #[serde(default)]
    theta2: Angle,
    #[serde(default)]
    theta3: Angle,
    #[serde(default)]
    theta4: Angle,
    #[serde(default)]
    theta5: Angle,
    #[serde(default)]
    theta6: Angle,
}

impl TargetEntry {
    /// The configuration keys given, `(k, value)` for `thetaK`.
    fn angles(&self) -> impl Iterator<Item = (usize, &Spanned<toml::Value>)> {
        [
            &self.theta2,
            &self.theta3,
            &self.theta4,
            &self.theta5,
            &self.theta6,
        ]
        .into_iter()
        .enumerate()
        .filter_map(|(i, a)| a.as_ref().map(|a| (i + 2, a)))
    }

    /// The span a set-level error points at: the rank if given, else the set.
    fn rank_span(&self) -> Range<usize> {
        self.rank.as_ref().map_or(self.set.span(), |r| r.span())
    }
}

/// Reads and checks a targets file (names of joints and sensors are not checked: see
/// [`parse_file_for`]).
pub fn parse_file(path: impl AsRef<Path>) -> Result<TargetFile, modelgen::Error> {
    read_and_parse(path.as_ref(), None)
}

/// Reads and checks a targets file for an arm: every joint, sensor and configuration angle
/// it names must be the arm's, and the paper's set names need its 2-joint data sheet.
pub fn parse_file_for(
    path: impl AsRef<Path>,
    arm: &Vocabulary,
) -> Result<TargetFile, modelgen::Error> {
    read_and_parse(path.as_ref(), Some(arm))
}

fn read_and_parse(path: &Path, arm: Option<&Vocabulary>) -> Result<TargetFile, modelgen::Error> {
    let text = modelgen::spec::read_text(path).map_err(|e| {
        modelgen::Error::Request(format!("{}: cannot read targets file: {e}", path.display()))
    })?;
    parse_str_for(path, &text, arm)
}

/// Parses and checks a targets text; `file` is used in messages.
pub fn parse_str(file: impl AsRef<Path>, text: &str) -> Result<TargetFile, modelgen::Error> {
    parse_str_for(file, text, None)
}

/// [`parse_str`], checking the names against `arm` when given.
pub fn parse_str_for(
    file: impl AsRef<Path>,
    text: &str,
    arm: Option<&Vocabulary>,
) -> Result<TargetFile, modelgen::Error> {
    let src = Source::new(file, text);
    let raw: TargetsFile = toml::from_str(text).map_err(|e| syntax_error(&src, &e))?;
    let model = match &raw.model {
        Some(m) => parse_model(&src, m, arm)?,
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
    let mut targets: Vec<Entry> = Vec::new();
    for (i, t) in entries.iter().enumerate() {
        let entry = parse_target(&src, i, t, arm)?;
        // A set gives `rank` to every target or to none.
        if let Some(first) = (0..i)
            .find(|&k| targets[k].same_set(&entry) && entries[k].rank.is_some() != t.rank.is_some())
        {
            return Err(src.invalid(
                t.set.span(),
                format!("target[{i}].{}", if t.rank.is_some() { "rank" } else { "set" }),
                format!(
                    "set {:?}: give `rank` to every target of the set or to none (target[{first}] differs)",
                    entry.label()
                ),
                None,
            ));
        }
        targets.push(entry);
    }
    rank_targets(&src, entries, &mut targets)?;
    Ok(TargetFile {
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
fn parse_model(
    src: &Source,
    m: &ModelSection,
    arm: Option<&Vocabulary>,
) -> Result<ModelChoice, modelgen::Error> {
    let bad =
        |span: Range<usize>, key: &str, message: String| src.invalid(span, key, message, None);
    let mut out = ModelChoice::default();
    if let Some(t) = &m.technique {
        let message = match meta::Technique::from_name(t.get_ref()) {
            Some(meta::Technique::Fictitious) => None,
            // Known, but the fit moves body positions and lengths on the rigid pieces of the
            // fictitious joints (`--free` bounds): calibration stays on that technique.
            Some(other) => Some(format!(
                "calibration fits the fictitious-joints model only (technique = \"{}\", its count with `springs`); \"{other}\" is a data-sheet technique: compare its sets with `secaflex datasheet --technique {other}` after the fit",
                meta::Technique::Fictitious
            )),
            None => Some(format!(
                "unknown technique {:?} (available: \"{}\")",
                t.get_ref(),
                meta::Technique::Fictitious
            )),
        };
        if let Some(message) = message {
            return Err(bad(t.span(), "model.technique", message));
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
        if let Some(message) = arm.and_then(|a| no_angle(a, "theta2")) {
            return Err(bad(t.span(), "model.theta2_deg", message));
        }
        out.theta2_deg = Some(*t.get_ref());
    }
    Ok(out)
}

/// Why `arm` has no configuration angle `name` (`None`: it has).
fn no_angle(arm: &Vocabulary, name: &str) -> Option<String> {
    if arm.angles.iter().any(|a| a == name) {
        return None;
    }
    Some(if arm.angles.is_empty() {
        format!("this arm has no configuration angle {name} (it has none: one joint)")
    } else {
        format!(
            "this arm has no configuration angle {name} (it has {})",
            arm.angles.join(", ")
        )
    })
}

/// `"a", "b"` for messages.
fn quoted_list<S: AsRef<str>>(names: &[S]) -> String {
    names
        .iter()
        .map(|s| format!("{:?}", s.as_ref()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Checks `[[target]]` number `i` (set, value, type, rank, the transfer's joints and sensor,
/// the configuration); with `arm`, the names against the arm.
fn parse_target(
    src: &Source,
    i: usize,
    t: &TargetEntry,
    arm: Option<&Vocabulary>,
) -> Result<Entry, modelgen::Error> {
    let bad =
        |span: Range<usize>, key: &str, message: String| src.invalid(span, key, message, None);
    let key = |k: &str| format!("target[{i}].{k}");
    let set = parse_set(src, i, t, arm)?;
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
        Some(r) if *r.get_ref() >= 1 && *r.get_ref() <= 10_000 => *r.get_ref() as usize - 1,
        Some(r) => {
            return Err(bad(
                r.span(),
                &key("rank"),
                format!("rank must be between 1 and 10000, got {}", r.get_ref()),
            ))
        }
        None => usize::MAX,
    };
    let mut pose = Vec::new();
    for (k, a) in t.angles() {
        let name = format!("theta{k}");
        let deg = match a.get_ref() {
            toml::Value::Integer(n) => *n as f64,
            toml::Value::Float(x) if x.is_finite() => *x,
            other => {
                return Err(bad(
                    a.span(),
                    &key(&name),
                    format!("{name} must be a finite angle in degrees, got {other}"),
                ))
            }
        };
        if let Some(message) = arm.and_then(|arm| no_angle(arm, &name)) {
            return Err(bad(a.span(), &key(&name), message));
        }
        pose.push((name, deg));
    }
    Ok(Entry {
        set,
        pose,
        rank,
        value,
        kind,
        line: src.location(t.set.span().start).line,
    })
}

/// The set of `[[target]]` number `i`: a paper name, `free_modes` (with `locked`) or
/// `transfer` (with `input`, `output`, `locked`), its names checked against `arm`.
fn parse_set(
    src: &Source,
    i: usize,
    t: &TargetEntry,
    arm: Option<&Vocabulary>,
) -> Result<SetRef, modelgen::Error> {
    let bad =
        |span: Range<usize>, key: &str, message: String| src.invalid(span, key, message, None);
    let key = |k: &str| format!("target[{i}].{k}");
    let name = t.set.get_ref().as_str();
    let transfer = name == "transfer";
    for (field, given) in [("input", &t.input), ("output", &t.output)] {
        match given {
            Some(v) if !transfer => {
                return Err(bad(
                    v.span(),
                    &key(field),
                    format!("{field} applies to set = \"transfer\", not to {name:?}"),
                ))
            }
            None if transfer => {
                return Err(bad(
                    t.set.span(),
                    &key(field),
                    format!("set = \"transfer\" needs `input` (a joint) and `output` (a sensor); {field} is missing"),
                ))
            }
            _ => {}
        }
    }
    let locked = parse_locked(src, i, t, arm)?;
    if let (Some(l), false) = (&t.locked, transfer || name == "free_modes") {
        return Err(bad(
            l.span(),
            &key("locked"),
            format!(
                "locked applies to \"free_modes\" and \"transfer\", not to {name:?} (the paper's locked sets name their joint: \"locked.joint2.nj11\")"
            ),
        ));
    }
    if let (true, Some(input), Some(output)) = (transfer, &t.input, &t.output) {
        let joint = input
            .get_ref()
            .strip_suffix(".torque")
            .unwrap_or(input.get_ref());
        if let Some(arm) = arm {
            check_transfer(src, i, (input, joint), output, &locked, arm)?;
        }
        return Ok(SetRef::Transfer {
            input: joint.to_string(),
            output: output.get_ref().clone(),
            locked,
        });
    }
    if name == "free_modes" && (t.locked.is_some() || arm.is_some_and(|a| !a.paper)) {
        return Ok(SetRef::FreeModes { locked });
    }
    let set = RootSet::from_name(name).ok_or_else(|| {
        bad(
            t.set.span(),
            &key("set"),
            format!(
                "unknown set {name:?} (one of \"transfer\", {})",
                quoted_list(&RootSet::ALL.map(RootSet::name))
            ),
        )
    })?;
    if let Some(arm) = arm.filter(|a| !a.paper) {
        return Err(bad(
            t.set.span(),
            &key("set"),
            format!(
                "set {name:?} is a name of the paper's 2-joint data sheet (two encoders and a gyrometer), which this arm has not; name the transfer: set = \"transfer\", input = a joint ({}), output = a sensor ({})",
                quoted_list(&arm.joints),
                quoted_list(&arm.outputs.iter().map(|o| &o.0).collect::<Vec<_>>())
            ),
        ));
    }
    Ok(SetRef::Paper(set))
}

/// The `locked` joints of `[[target]]` number `i`, each once and, with `arm`, the arm's.
fn parse_locked(
    src: &Source,
    i: usize,
    t: &TargetEntry,
    arm: Option<&Vocabulary>,
) -> Result<Vec<String>, modelgen::Error> {
    let mut out: Vec<String> = Vec::new();
    for (k, j) in t.locked.iter().flat_map(|l| l.get_ref().iter()).enumerate() {
        let name = j.get_ref();
        let key = format!("target[{i}].locked[{k}]");
        if out.contains(name) {
            return Err(src.invalid(
                j.span(),
                key,
                format!("joint {name:?} is locked twice"),
                None,
            ));
        }
        if let Some(arm) = arm.filter(|a| !a.joints.contains(name)) {
            return Err(src.invalid(
                j.span(),
                key,
                format!(
                    "unknown joint {name:?} (joints: {})",
                    quoted_list(&arm.joints)
                ),
                None,
            ));
        }
        out.push(name.clone());
    }
    Ok(out)
}

/// Checks a transfer's input joint and output sensor against the arm and its locked joints.
fn check_transfer(
    src: &Source,
    i: usize,
    (input, joint): (&Spanned<String>, &str),
    output: &Spanned<String>,
    locked: &[String],
    arm: &Vocabulary,
) -> Result<(), modelgen::Error> {
    let key = |k: &str| format!("target[{i}].{k}");
    if !arm.joints.iter().any(|j| j == joint) {
        return Err(src.invalid(
            input.span(),
            key("input"),
            format!(
                "unknown joint {:?} (joints: {}; the input is the joint's torque)",
                input.get_ref(),
                quoted_list(&arm.joints)
            ),
            None,
        ));
    }
    if locked.iter().any(|l| l == joint) {
        return Err(src.invalid(
            input.span(),
            key("input"),
            format!("joint {joint:?} is locked in this target: its torque drives nothing"),
            None,
        ));
    }
    let Some((_, reads)) = arm.outputs.iter().find(|o| &o.0 == output.get_ref()) else {
        return Err(src.invalid(
            output.span(),
            key("output"),
            format!(
                "unknown sensor {:?} (sensors: {})",
                output.get_ref(),
                quoted_list(&arm.outputs.iter().map(|o| &o.0).collect::<Vec<_>>())
            ),
            None,
        ));
    };
    if let Some(j) = reads
        .and_then(|j| arm.joints.get(j))
        .filter(|j| locked.contains(j))
    {
        return Err(src.invalid(
            output.span(),
            key("output"),
            format!(
                "sensor {:?} reads joint {j:?}, which is locked in this target",
                output.get_ref()
            ),
            None,
        ));
    }
    Ok(())
}

/// Gives the targets of a set without `rank` theirs by value, then checks, per set, that the
/// ranks are unique and increase with the value (roots are ranked by modulus).
fn rank_targets(
    src: &Source,
    entries: &[TargetEntry],
    targets: &mut [Entry],
) -> Result<(), modelgen::Error> {
    for first in 0..targets.len() {
        if (0..first).any(|k| targets[k].same_set(&targets[first])) {
            continue; // the set was done at its first target
        }
        let mut idx: Vec<usize> = (first..targets.len())
            .filter(|&i| targets[i].same_set(&targets[first]))
            .collect();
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
                    entry.rank_span(),
                    format!("target[{}].rank", w[1]),
                    format!("set {:?} has two targets of rank {}", b.label(), b.rank + 1),
                    None,
                ));
            }
            if a.value > b.value {
                return Err(src.invalid(
                    entry.value.span(),
                    format!("target[{}].value", w[1]),
                    format!(
                        "set {:?}: rank {} has value {} below rank {}'s {} (roots are ranked by modulus)",
                        b.label(),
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
    fn a_technique_other_than_the_fictitious_joints_is_refused_at_its_key() {
        let file = |t: &str| {
            format!("[model]\ntechnique = \"{t}\"\n[[target]]\nset = \"nj11\"\nvalue = 9.0\ntype = \"imaginary\"\n")
        };
        for t in ["assumed-modes", "polynomial"] {
            let e = parse_str("t.toml", &file(t)).unwrap_err().to_string();
            assert!(
                e.starts_with("t.toml:2:13: model.technique: calibration fits the fictitious-joints model only")
                    && e.contains(&format!("--technique {t}")),
                "{e}"
            );
        }
        let e = parse_str("t.toml", &file("exact")).unwrap_err().to_string();
        assert!(e.contains("unknown technique \"exact\""), "{e}");
        assert!(parse_str("t.toml", &file("fictitious")).is_ok());
    }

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

    fn one_link() -> Vocabulary {
        Vocabulary {
            joints: vec!["hub".into()],
            outputs: vec![("hub_angle".into(), Some(0)), ("tip".into(), None)],
            angles: vec![],
            paper: false,
        }
    }

    #[test]
    fn transfer_named_sets_rank_per_set_and_pose() {
        let text = "[[target]]\nset = \"transfer\"\ninput = \"hub.torque\"\noutput = \"tip\"\n\
                    value = 9.0\ntype = \"real\"\n\
                    [[target]]\nset = \"transfer\"\ninput = \"hub\"\noutput = \"tip\"\n\
                    value = 4.0\ntype = \"real\"\n\
                    [[target]]\nset = \"transfer\"\ninput = \"hub\"\noutput = \"tip\"\ntheta2 = 45\n\
                    value = 5.0\ntype = \"real\"\n\
                    [[target]]\nset = \"free_modes\"\nvalue = 3.0\ntype = \"imaginary\"\n";
        let t = parse_str("t.toml", text).unwrap();
        let tip = SetRef::Transfer {
            input: "hub".into(),
            output: "tip".into(),
            locked: vec![],
        };
        assert_eq!(t.targets[0].set, tip);
        // Same transfer, same pose: one set, ranked by value; another pose: its own set.
        assert_eq!(
            t.targets.iter().map(|e| e.rank).collect::<Vec<_>>(),
            [1, 0, 0, 0]
        );
        assert_eq!(t.targets[2].pose, [("theta2".to_string(), 45.0)]);
        assert_eq!(t.targets[2].label(), "hub → tip @ θ2 = 45°");
        // Without an arm, `free_modes` is the paper's set; on a one-link arm, the chain's.
        assert_eq!(t.targets[3].set, SetRef::Paper(RootSet::FreeModes));
        let e = parse_str_for("t.toml", text, Some(&one_link())).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.toml:17:10: target[2].theta2: this arm has no configuration angle theta2 (it has none: one joint)"
        );
        let text = text.replace("theta2 = 45\n", "");
        let t = parse_str_for("t.toml", &text, Some(&one_link())).unwrap();
        assert_eq!(t.targets[3].set, SetRef::FreeModes { locked: vec![] });
    }

    #[test]
    fn transfer_keys_are_checked() {
        let err = |body: &str| {
            let text = format!("[[target]]\nvalue = 1.0\ntype = \"real\"\n{body}");
            parse_str_for("t.toml", &text, Some(&one_link()))
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            err("set = \"transfer\"\ninput = \"hub\"\n"),
            "t.toml:4:7: target[0].output: set = \"transfer\" needs `input` (a joint) and `output` (a sensor); output is missing"
        );
        assert_eq!(
            err("set = \"free_modes\"\noutput = \"tip\"\n"),
            "t.toml:5:10: target[0].output: output applies to set = \"transfer\", not to \"free_modes\""
        );
        assert_eq!(
            err("set = \"free_modes\"\nlocked = [\"hub\", \"hub\"]\n"),
            "t.toml:5:18: target[0].locked[1]: joint \"hub\" is locked twice"
        );
        assert_eq!(
            err("set = \"free_modes\"\nlocked = [\"wrist\"]\n"),
            "t.toml:5:11: target[0].locked[0]: unknown joint \"wrist\" (joints: \"hub\")"
        );
        assert_eq!(
            err("set = \"transfer\"\ninput = \"hub\"\noutput = \"hub_angle\"\nlocked = [\"hub\"]\n"),
            "t.toml:5:9: target[0].input: joint \"hub\" is locked in this target: its torque drives nothing"
        );
        assert!(err("set = \"ne1\"\nlocked = [\"hub\"]\n").starts_with(
            "t.toml:5:10: target[0].locked: locked applies to \"free_modes\" and \"transfer\""
        ));
        assert!(err("set = \"free_modes\"\ntheta2 = \"x\"\n").starts_with(
            "t.toml:5:10: target[0].theta2: theta2 must be a finite angle in degrees"
        ));
    }
}
