//! The TOML spec format, as written by users. Every numeric value keeps its span so that the
//! checker can point at it; unknown keys are errors.
//!
//! The layout (see `specs/secaflex.toml` for a commented example):
//!
//! ```toml
//! name = "secaflex"
//! [[link]]            # link k is driven by joint k; joint 1 sits at the base,
//! name = "link1"      # joint k+1 at the distal end of link k
//! length = 1.39       # flexible length, m
//! ei = 371.0          # bending stiffness, N m²
//! mass = 6.5          # flexible part, kg (or mass_per_length, kg/m)
//! root_yoke = { length = 0.1, mass = 1.0, inertia = 0.001 }
//! tip_yoke  = { length = 0.1, mass = 1.0, inertia = 0.001 }
//! rotary_inertia_factor = 1.0        # optional: beam pieces' own inertia × this
//! [[joint]]
//! name = "joint1"
//! gear_ratio = 80.0
//! rotor_inertia = 0.79e-3            # motor side, kg m²
//! tachometer_inertia = 0.15e-3
//! wave_generator_inertia = 1.5e-3
//! [[body]]            # local mass: position in the frame of `link` (origin at its joint)
//! name = "payload"
//! link = "link2"
//! position = [1.6, 0.0]
//! mass = 5.0
//! inertia = 0.05
//! [[sensor]]
//! name = "theta1"
//! kind = "encoder"
//! joint = "joint1"
//! [[model]]
//! name = "fictitious2"
//! technique = "fictitious"
//! springs = 2
//! [[model]]           # one quintic superelement per link (paper §2.2.4)
//! name = "polynomial12_truncate"
//! technique = "polynomial"
//! reduce = "truncate" # optional: "truncate" or "project" (2 per link); absent: full
//! ```
//!
//! A `[[sensor]]` of `kind = "tip_position"` with `link = "…"` reads the linearised
//! displacement (m) of that link's distal end normal to the link.

use serde::Deserialize;
use toml::Spanned;

/// A whole spec file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Arm name; also the name of the generated module (`secaflex`).
    pub name: Spanned<String>,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// Links, from the base outwards.
    #[serde(rename = "link")]
    pub links: Spanned<Vec<LinkSpec>>,
    /// Joints: joint k drives link k.
    #[serde(rename = "joint")]
    pub joints: Spanned<Vec<JointSpec>>,
    /// Local bodies (housings, hubs, payload).
    #[serde(default, rename = "body")]
    pub bodies: Vec<BodySpec>,
    /// Sensors: they define the rows of the output matrix C.
    #[serde(default, rename = "sensor")]
    pub sensors: Vec<SensorSpec>,
    /// Models to generate at build time.
    #[serde(default, rename = "model")]
    pub models: Vec<ModelSpec>,
}

/// One flexible link: root yoke, flexible beam, tip yoke, along the link's x axis.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// Name (used in parameter names: `link1.ei`).
    pub name: Spanned<String>,
    /// Flexible length, m.
    pub length: Spanned<f64>,
    /// Bending stiffness EI, N m².
    pub ei: Spanned<f64>,
    /// Mass of the flexible part, kg (give this or `mass_per_length`).
    #[serde(default)]
    pub mass: Option<Spanned<f64>>,
    /// Mass per unit length of the flexible part, kg/m.
    #[serde(default)]
    pub mass_per_length: Option<Spanned<f64>>,
    /// Rigid yoke between the link's joint and the beam root.
    #[serde(default)]
    pub root_yoke: Option<YokeSpec>,
    /// Rigid yoke between the beam tip and the next joint (or the end).
    #[serde(default)]
    pub tip_yoke: Option<YokeSpec>,
    /// Factor on the rotary inertia of the rigid pieces that carry the beam's mass in the
    /// fictitious-joints model: a piece of length `len` has mass `μ len` and inertia
    /// `factor × μ len³ / 12` about its centre (default 1: uniform slender bars).
    #[serde(default)]
    pub rotary_inertia_factor: Option<Spanned<f64>>,
}

/// A rigid piece along the link axis.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct YokeSpec {
    /// Length along the link axis, m (≥ 0).
    pub length: Spanned<f64>,
    /// Mass, kg (≥ 0).
    pub mass: Spanned<f64>,
    /// Inertia about its own centre of mass, kg m² (≥ 0).
    #[serde(default)]
    pub inertia: Option<Spanned<f64>>,
    /// Centre of mass, as a distance from the yoke's inner end along the axis, m.
    /// Default: the middle.
    #[serde(default)]
    pub com: Option<Spanned<f64>>,
}

/// One actuated joint with its geared drive.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Name (used in parameter names: `joint1.gear_ratio`).
    pub name: Spanned<String>,
    /// Gear ratio N (motor turns per joint turn), ≠ 0.
    pub gear_ratio: Spanned<f64>,
    /// Drive rotor inertia, motor side, kg m².
    #[serde(default)]
    pub rotor_inertia: Option<Spanned<f64>>,
    /// Tachometer inertia, motor side, kg m².
    #[serde(default)]
    pub tachometer_inertia: Option<Spanned<f64>>,
    /// Harmonic-drive wave generator inertia, motor side, kg m².
    #[serde(default)]
    pub wave_generator_inertia: Option<Spanned<f64>>,
    /// Gear stiffness, N m/rad, joint side (absent: rigid).
    #[serde(default)]
    pub gear_stiffness: Option<Spanned<f64>>,
    /// Torquemeter stiffness, N m/rad, joint side (absent: rigid).
    #[serde(default)]
    pub torquemeter_stiffness: Option<Spanned<f64>>,
    /// +1 if the rotor turns the same way as the joint, -1 otherwise.
    #[serde(default)]
    pub rotor_direction: Option<Spanned<i64>>,
    /// Configuration angle about which the model is linearised, degrees (joints 2…; the
    /// base joint's angle does not enter a planar gravity-free model). Default 0.
    #[serde(default)]
    pub configuration_deg: Option<Spanned<f64>>,
}

/// A local rigid body fixed to a link.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Name (used in parameter names: `payload.mass`).
    pub name: Spanned<String>,
    /// The link it is fixed to.
    pub link: Spanned<String>,
    /// Centre of mass in the link frame (origin at the link's joint, x along the link), m.
    /// It fixes the rigid piece the body rides on; the coordinates are runtime parameters
    /// (`NAME.position_x`, `NAME.position_y`) valid within that piece.
    pub position: Spanned<Vec<Spanned<f64>>>,
    /// Mass, kg.
    pub mass: Spanned<f64>,
    /// Inertia about its centre of mass, kg m².
    #[serde(default)]
    pub inertia: Option<Spanned<f64>>,
}

/// One sensor: a row of the output matrix.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Name of the output.
    pub name: Spanned<String>,
    /// `encoder` (joint angle), `tachometer` (joint rate), `gyrometer` (absolute angular rate of
    /// a link's distal end), `torquemeter` (joint spring torque; flexible-joint models only),
    /// `tip_position` (linearised displacement of a link's distal end normal to the link, m).
    /// With flexible joints, encoders and tachometers read the motor side (÷ N).
    pub kind: Spanned<String>,
    /// For encoders and tachometers.
    #[serde(default)]
    pub joint: Option<Spanned<String>>,
    /// For gyrometers and tip-position sensors.
    #[serde(default)]
    pub link: Option<Spanned<String>>,
}

/// A model to generate.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Module name in the generated code (a Rust identifier).
    pub name: Spanned<String>,
    /// `fictitious`, `assumed-modes` or `polynomial`.
    pub technique: Spanned<String>,
    /// Fictitious joints: springs per link (≥ 1).
    #[serde(default)]
    pub springs: Option<Spanned<i64>>,
    /// Assumed modes: cantilever-free modes per link (≥ 1).
    #[serde(default)]
    pub modes: Option<Spanned<i64>>,
    /// Assumed modes: `yokes` (default, yokes as rigid offsets) or `rough` (the paper's
    /// skeleton, beams joint to joint).
    #[serde(default)]
    pub skeleton: Option<Spanned<String>>,
    /// Assumed modes: `free` (default, the paper's cantilever-free modes) or `loaded` (the
    /// modes of the segment carrying its tip load).
    #[serde(default)]
    pub shapes: Option<Spanned<String>>,
    /// Polynomial superelements: `truncate` (modal truncation) or `project` (projection on the
    /// cantilever-free modes) reduces to 2 shape coordinates per link; absent: the full model.
    #[serde(default)]
    pub reduce: Option<Spanned<String>>,
    /// Polynomial superelements: `true` keeps the last link's tip curvature (4 coordinates on
    /// every link) instead of the paper's moment-free tip.
    #[serde(default)]
    pub tip_curvature: Option<Spanned<bool>>,
    /// `rigid` (default) or `flexible`: gear and torquemeter stiffnesses in series between a
    /// motor coordinate and the link.
    #[serde(default)]
    pub joints: Option<Spanned<String>>,
}

/// The largest spec (or other text input file) read: 16 MiB, a thousand times the size of
/// the largest real spec, so that a wrong path (a device, a disk image) is refused before it
/// fills the memory.
pub const MAX_FILE_BYTES: u64 = 16 * 1024 * 1024;

/// The text of the input file `path`, refusing before reading anything what is not a regular
/// file (a directory, a device such as `/dev/zero`, a pipe) and what is larger than
/// [`MAX_FILE_BYTES`]. The error's message says which (the caller names the file).
pub fn read_text(path: &std::path::Path) -> std::io::Result<String> {
    use std::io::{Error, ErrorKind, Read};
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        let what = if meta.is_dir() {
            "a directory"
        } else {
            "a device, pipe or socket"
        };
        return Err(Error::new(
            ErrorKind::InvalidInput,
            format!("not a regular file ({what})"),
        ));
    }
    let too_big = |n: u64| {
        Error::new(
            ErrorKind::InvalidInput,
            format!(
                "{n} bytes, over the {} MiB an input file may have",
                MAX_FILE_BYTES >> 20
            ),
        )
    };
    if meta.len() > MAX_FILE_BYTES {
        return Err(too_big(meta.len()));
    }
    // The file may grow after the check: read at most one byte past the limit.
    let mut text = String::new();
    std::fs::File::open(path)?
        .take(MAX_FILE_BYTES + 1)
        .read_to_string(&mut text)?;
    if text.len() as u64 > MAX_FILE_BYTES {
        return Err(too_big(text.len() as u64));
    }
    Ok(text)
}
