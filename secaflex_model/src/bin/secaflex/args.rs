//! Every command-line type of `secaflex` (clap). [`ModelArgs`], the model selection, is
//! flattened into every analysis command with the same meaning; each command then refuses
//! the flags that do not apply to it or to the chosen technique (see `model.rs`).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

use secaflex_model::analysis::transfer::{check_damping, Tf};

/// The command line.
#[derive(Parser, Debug)]
#[command(
    name = "secaflex",
    version,
    about = "Linear models of flexible manipulators: data sheets, from generated fixed-size models or any spec"
)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Free modes, the zeros of every joint torque → sensor transfer and the locked-joint cases
    /// (paper §3.4: nj11, nj12, nj22, ne1, ne2), for any arm.
    Datasheet(DatasheetArgs),
    /// Each technique's first four free modes and colocated zeros against the exact model, as
    /// the count per link goes from 1 to 8: a table, and with --out an SVG plot and JSON.
    Convergence(ConvergenceArgs),
    /// Lists the generated models and the runtime parameters with their defaults.
    Params(ParamsArgs),
    /// Fits runtime parameters of a spec to target poles and zeros; writes the calibrated spec.
    Calibrate(CalibrateArgs),
    /// Prints the Rust code modelgen generates for a spec (what build.rs writes to OUT_DIR).
    Generate {
        /// The spec file [default: specs/secaflex.toml, from the current directory].
        #[arg(long)]
        spec: Option<PathBuf>,
    },
    /// The common modal basis (paper §3.3): frequencies, normalised B and C, residues.
    Basis(BasisArgs),
    /// Frequency response (magnitude, unwrapped phase) of a transfer function, as SVG, CSV or JSON.
    Bode(BodeArgs),
    /// Poles and zeros of a transfer function as θ2 varies (paper Figure A.7), SVG, CSV or JSON.
    Locus(LocusArgs),
    /// The paper's whole parametric study (§3.5): DIR/report.md and SVG figures.
    Study(StudyArgs),
    /// Measures the fixed-size path against the dynamic one (a few seconds; medians, ratios).
    Bench(BenchArgs),
    /// Assumed modes (both skeletons) beside the paper's 2-spring model and the converged beam
    /// solution, at θ2 = 0, 45, 90°.
    Compare(CompareArgs),
    /// Writes a model's matrices for control design tools: M, D, K, B, C with names and the
    /// state-space A, B, C, D (x = [q, dq/dt]), as JSON, an Octave/MATLAB script or CSV files.
    Export(ExportArgs),
}

/// The modelling technique.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TechniqueArg {
    /// Fictitious joints: lumped springs (paper §2.2.2), `--springs` per link.
    Fictitious,
    /// The exact distributed-parameter Euler–Bernoulli model (dynamic stiffness; rigid joints).
    Exact,
    /// Assumed Euler–Bernoulli cantilever-free modes (paper §2.2.3), `--modes` per link.
    AssumedModes,
    /// One 5th-order polynomial superelement per link (paper §2.2.4): the full model, or with
    /// --reduce its 2-per-link reduction.
    Polynomial,
}

impl TechniqueArg {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            TechniqueArg::Fictitious => "fictitious",
            TechniqueArg::Exact => "exact",
            TechniqueArg::AssumedModes => "assumed-modes",
            TechniqueArg::Polynomial => "polynomial",
        }
    }
}

/// The skeleton of the assumed-modes technique.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SkeletonArg {
    /// The spec's yokes as rigid offsets, the shapes on the flexible length.
    Yokes,
    /// The paper's rough skeleton (§3.5.3): beams joint to joint, yokes riding on them.
    Rough,
}

/// The shape family of the assumed-modes technique.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapesArg {
    /// The paper's cantilever-free modes (zero moment and shear at the beam tip).
    Free,
    /// The exact modes of each beam clamped at its root and carrying its tip load (spec
    /// values: tip yoke, bodies beyond the beam end, the links beyond as a point mass).
    Loaded,
}

/// How the polynomial model is reduced to 2 shape coordinates per link.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReduceArg {
    /// Modal truncation on the full model's free modes at the spec's defaults.
    Truncate,
    /// Projection of each link's kinematic parameters on its first two cantilever-free modes.
    Project,
}

/// The joint model.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointsArg {
    /// Rigid gears (paper §3.1).
    Rigid,
    /// Gear and torquemeter stiffnesses in series, one motor coordinate per joint (the
    /// encoders then read the motor side, the locked cases lock the motor).
    Flexible,
}

/// Parses `NAME=VALUE` (SI units).
pub fn parse_set(s: &str) -> Result<(String, f64), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=VALUE, got {s:?}"))?;
    let v = parse_finite(value)?;
    Ok((name.trim().to_string(), v))
}

/// Parses `NAME=LO:HI` (finite numbers, LO ≠ HI).
pub fn parse_range(s: &str) -> Result<(String, f64, f64), String> {
    let (name, range) = s
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=LO:HI, got {s:?}"))?;
    let (lo, hi) = range
        .split_once(':')
        .ok_or_else(|| format!("expected NAME=LO:HI, got {s:?}"))?;
    let (lo, hi) = (parse_finite(lo)?, parse_finite(hi)?);
    if lo == hi {
        return Err(format!("{s:?}: LO and HI must differ"));
    }
    Ok((name.trim().to_string(), lo, hi))
}

/// Parses a finite number.
pub fn parse_finite(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{s:?} is not a finite number"))
    }
}

fn parse_damping(s: &str) -> Result<f64, String> {
    check_damping(parse_finite(s)?)
}

fn parse_tf(s: &str) -> Result<Tf, String> {
    Tf::parse(s).ok_or_else(|| {
        format!(
            "unknown transfer function {s:?}; one of {}",
            Tf::ALL.map(Tf::name).join(", ")
        )
    })
}

/// The model selection, the same in every analysis command. A flag that does not apply to
/// the chosen technique or to the command is refused.
#[derive(Args, Debug, Clone, Default)]
pub struct ModelArgs {
    /// Evaluate this spec file at runtime instead of using the generated models.
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// A generated model by name (`secaflex params` lists them), instead of --technique and
    /// its options.
    #[arg(long, value_name = "NAME", conflicts_with_all = ["technique", "springs", "modes", "skeleton", "shapes", "reduce", "tip_curvature", "joints"])]
    pub model: Option<String>,
    /// Modelling technique [default: fictitious].
    #[arg(long, value_enum)]
    pub technique: Option<TechniqueArg>,
    /// Springs per link (fictitious joints; also accepted as the modes per link of assumed
    /// modes) [default: 2]. A count the spec's [[model]] list does not generate is evaluated
    /// at runtime. `bode` takes a list (`1,2,3`: several models on one plot), the others one.
    #[arg(long, value_delimiter = ',', value_parser = clap::value_parser!(u16).range(1..=256))]
    pub springs: Vec<u16>,
    /// Modes per link (assumed modes) [default: 2], 1 ..= 32. `bode` takes a list.
    #[arg(long, value_delimiter = ',', value_parser = clap::value_parser!(u16).range(1..=32))]
    pub modes: Vec<u16>,
    /// Skeleton (assumed modes) [default: yokes].
    #[arg(long, value_enum)]
    pub skeleton: Option<SkeletonArg>,
    /// Shape family (assumed modes) [default: free].
    #[arg(long, value_enum)]
    pub shapes: Option<ShapesArg>,
    /// Polynomial technique: reduce the full model (4 shape coordinates per link, 3 on the
    /// last) to 2 per link.
    #[arg(long, value_enum)]
    pub reduce: Option<ReduceArg>,
    /// Polynomial technique: keep the last link's tip curvature (4 coordinates on every link,
    /// 20th order) instead of the paper's moment-free tip.
    #[arg(long)]
    pub tip_curvature: bool,
    /// Joint model [default: rigid].
    #[arg(long, value_enum)]
    pub joints: Option<JointsArg>,
    /// Override a runtime parameter, SI units (rad for angles): `--set joint1.motor_inertia=0`.
    /// `secaflex params` lists them; varying the geometry evaluates the spec at runtime.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_set)]
    pub set: Vec<(String, f64)>,
    /// Configuration angle θ2, degrees (default: the spec's). `bode` and `compare` take a list
    /// (`0,45,90`), the others one value.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = parse_finite)]
    pub theta2: Vec<f64>,
}

/// `secaflex datasheet`.
#[derive(Args, Debug)]
pub struct DatasheetArgs {
    /// Model selection.
    #[command(flatten)]
    pub model: ModelArgs,
    /// Exact technique: roots reported per set (the lowest by modulus) [default: two per
    /// link].
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=64))]
    pub roots: Option<u16>,
    /// Hold this joint fixed (by name; repeatable): the data sheet of the rest of the arm.
    #[arg(long, value_name = "JOINT")]
    pub lock: Vec<String>,
    /// Print the JSON contract instead of the text data sheet.
    #[arg(long)]
    pub json: bool,
    /// Each root's relative distance (|computed| − |exact|)/|exact| to the matching root of
    /// the exact model (rigid joints), or its Richardson estimate over n, 2n, 4n per link
    /// (flexible joints): an error row per set, `error` in the JSON.
    #[arg(long)]
    pub error_bars: bool,
    /// A calibration's covariance (the `*.covariance.toml` that `calibrate --out` writes):
    /// ±1-σ of every root to first order (finite differences, step checked), `sigma` in the
    /// JSON.
    #[arg(long, value_name = "FILE")]
    pub uncertainty: Option<PathBuf>,
    /// With --uncertainty: also a seeded Monte-Carlo run of N draws of the fitted parameters,
    /// its sample σ beside (`sigma_samples` in the JSON).
    #[arg(long, value_name = "N", requires = "uncertainty",
          value_parser = clap::value_parser!(u32).range(2..=100_000))]
    pub samples: Option<u32>,
}

/// `secaflex basis`.
#[derive(Args, Debug)]
pub struct BasisArgs {
    /// Model selection.
    #[command(flatten)]
    pub model: ModelArgs,
    /// Print JSON instead of the text.
    #[arg(long)]
    pub json: bool,
}

/// The transfer of an arm by name: the torque of a joint to a sensor, joints locked.
#[derive(Args, Debug, Clone, Default)]
pub struct TransferArgs {
    /// The joint whose torque drives (a `[[joint]]` name of the spec, or `JOINT.torque`).
    #[arg(long, value_name = "JOINT", requires = "output")]
    pub input: Option<String>,
    /// The sensor read (a `[[sensor]]` name of the spec).
    #[arg(long, value_name = "SENSOR", requires = "input")]
    pub output: Option<String>,
    /// A joint held fixed (repeatable).
    #[arg(long, value_name = "JOINT", requires = "input")]
    pub lock: Vec<String>,
}

/// `secaflex bode`.
#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("transfer").required(true).args(["tf", "input"])))]
pub struct BodeArgs {
    /// Model selection.
    #[command(flatten)]
    pub model: ModelArgs,
    /// The transfer function by the paper's name (2-joint arms with two encoders and a
    /// gyrometer): nj11, nj12, nj22, ne1, ne2, nj22-locked1, ne2-locked1, nj11-locked2,
    /// ne1-locked2. Or name it with --input, --output, --lock.
    #[arg(long, value_parser = parse_tf, conflicts_with_all = ["input", "output", "lock"])]
    pub tf: Option<Tf>,
    /// The transfer by name, on any arm.
    #[command(flatten)]
    pub transfer: TransferArgs,
    /// Modal damping ratio(s) ζ of the flexible modes, 0 < ζ < 1; several compare.
    #[arg(long, value_delimiter = ',', default_value = "0.001", value_parser = parse_damping)]
    pub damping: Vec<f64>,
    /// Lowest frequency, rad/s (default: a decade below the lowest pole or zero).
    #[arg(long, value_parser = parse_finite)]
    pub wmin: Option<f64>,
    /// Highest frequency, rad/s (default: a decade above the highest pole or zero).
    #[arg(long, value_parser = parse_finite)]
    pub wmax: Option<f64>,
    /// Output file: FILE.svg (plot) or FILE.csv (table); without it, CSV on stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the responses as JSON on stdout (with --out, the file is written too).
    #[arg(long)]
    pub json: bool,
    /// A calibration's covariance (the `*.covariance.toml` that `calibrate --out` writes):
    /// shade the ±1-σ band of magnitude and phase to first order (`band` in the JSON, four
    /// more CSV columns per curve).
    #[arg(long, value_name = "FILE")]
    pub uncertainty: Option<PathBuf>,
    /// With --uncertainty: the 5–95 % band of N seeded draws of the fitted parameters instead.
    #[arg(long, value_name = "N", requires = "uncertainty",
          value_parser = clap::value_parser!(u32).range(2..=100_000))]
    pub samples: Option<u32>,
}

/// `secaflex locus`.
#[derive(Args, Debug)]
pub struct LocusArgs {
    /// Model selection (θ2 is swept: --from, --to, --steps; or the parameter of --param).
    #[command(flatten)]
    pub model: ModelArgs,
    /// The transfer function whose zeros are followed (poles: its denominator), by the
    /// paper's name [default: ne1]; or name it with --input, --output, --lock.
    #[arg(long, value_parser = parse_tf, conflicts_with_all = ["input", "output", "lock"])]
    pub tf: Option<Tf>,
    /// The transfer by name, on any arm.
    #[command(flatten)]
    pub transfer: TransferArgs,
    /// Sweep this runtime parameter from LO to HI instead of θ2 (`secaflex params --spec`
    /// lists them; SI units, but a configuration angle thetaK in degrees): `payload.mass=1:10`.
    #[arg(long, value_name = "NAME=LO:HI", value_parser = parse_range, allow_hyphen_values = true, conflicts_with_all = ["from", "to"])]
    pub param: Option<(String, f64, f64)>,
    /// With --param: geometric steps from LO to HI (both of one sign, not 0).
    #[arg(long, requires = "param")]
    pub log: bool,
    /// First configuration angle θ2, degrees [default: 0].
    #[arg(long, allow_hyphen_values = true, value_parser = parse_finite)]
    pub from: Option<f64>,
    /// Last configuration angle θ2, degrees [default: 90].
    #[arg(long, allow_hyphen_values = true, value_parser = parse_finite)]
    pub to: Option<f64>,
    /// Number of configurations (≥ 2).
    #[arg(long, default_value_t = 91, value_parser = clap::value_parser!(u16).range(2..=2000))]
    pub steps: u16,
    /// Plot the roots with |s| below this, rad/s (default: the lowest dipole, as Figure A.7).
    #[arg(long, value_parser = parse_finite)]
    pub radius: Option<f64>,
    /// Output file: FILE.svg or FILE.csv; without it, CSV on stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the poles and zeros as JSON on stdout (with --out, the file is written too).
    #[arg(long)]
    pub json: bool,
}

/// `secaflex study`.
#[derive(Args, Debug)]
pub struct StudyArgs {
    /// Model selection (the study runs its own cases: only --spec applies).
    #[command(flatten)]
    pub model: ModelArgs,
    /// Output directory (created): report.md and the SVG figures.
    #[arg(long, default_value = "study")]
    pub out: PathBuf,
    /// Print a JSON summary (files written, claims and verdicts) instead of the line.
    #[arg(long)]
    pub json: bool,
}

/// `secaflex convergence`.
#[derive(Args, Debug)]
pub struct ConvergenceArgs {
    /// Model selection (every technique runs at counts 1 to 8: --spec, --set, --theta2 apply).
    #[command(flatten)]
    pub model: ModelArgs,
    /// Also write convergence.txt, convergence.svg and convergence.json into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the JSON (as convergence.json) instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// `secaflex compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Model selection: --spec (default: the calibrated SECAFLEX the generated models come
    /// from; `specs/secaflex-physical.toml` is the physical skeleton), --set (after --naked),
    /// --theta2 (a list) [default: 0,45,90], --modes (assumed modes per link) [default: 2],
    /// --springs (springs per link of the converged fictitious-joints solution) [default: 64].
    #[command(flatten)]
    pub model: ModelArgs,
    /// The "naked" arm of §3.5.4: rotor inertias 0, elbow and payload masses 1 kg.
    #[arg(long)]
    pub naked: bool,
    /// Print JSON instead of the tables.
    #[arg(long)]
    pub json: bool,
}

/// `secaflex bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Model selection: a generated model, by --model NAME [default: fictitious2] (--list
    /// names them: SECAFLEX's and the 3-link arm's three_link.*) or by --technique and its
    /// options; --theta2 one value [default: 0].
    #[command(flatten)]
    pub model: ModelArgs,
    /// List the models bench measures (name and DOF) instead of measuring.
    #[arg(long)]
    pub list: bool,
    /// Time spent on each operation and path, ms (15 of them).
    #[arg(long, default_value_t = 120, value_parser = clap::value_parser!(u64).range(1..=60_000))]
    pub budget_ms: u64,
    /// Points of the θ2 sweep.
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub points: u64,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// `secaflex params`.
#[derive(Args, Debug)]
pub struct ParamsArgs {
    /// List this spec's runtime parameters (with their defaults) and `[[model]]` list
    /// instead of the generated models'.
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// Print JSON instead of the lists.
    #[arg(long)]
    pub json: bool,
}

/// `secaflex calibrate`.
#[derive(Args, Debug, Clone)]
pub struct CalibrateArgs {
    /// The spec whose parameters are fitted (evaluated at runtime).
    #[arg(long)]
    pub spec: PathBuf,
    /// The targets file (TOML: [[target]] set, value, type; see specs/targets/).
    #[arg(long)]
    pub targets: PathBuf,
    /// A free parameter, or several sharing one value, with optional bounds (SI):
    /// `elbow.mass`, `link1.rotary_inertia_factor,link2.rotary_inertia_factor=0.05:2`.
    /// Repeat for each; `secaflex params` lists the names.
    #[arg(long = "free", value_name = "NAME[,NAME...][=LO:HI]", required = true)]
    pub free: Vec<String>,
    /// Write the calibrated spec here (the input spec with the fitted values in place).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Number of starts (the spec's values first, then log-uniform draws within the bounds).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u16).range(1..=10000))]
    pub starts: u16,
    /// Seed of the start draws.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// What `secaflex export` writes.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportFormat {
    /// One JSON object (python: `json.load`, then `control.ss`).
    Json,
    /// An Octave/MATLAB script defining the matrices and `sys = ss(A, B, C, D)`.
    M,
    /// A directory of CSV files, one per matrix, names in the header row and first column.
    Csv,
}

/// `secaflex export`.
#[derive(Args, Debug)]
pub struct ExportArgs {
    /// Model selection (every technique but exact, which has no matrices).
    #[command(flatten)]
    pub model: ModelArgs,
    /// Output format (required unless --json).
    #[arg(long, value_enum, required_unless_present = "json")]
    pub format: Option<ExportFormat>,
    /// Output file (json, m; default: standard output) or directory (csv, required; created).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Modal damping ratio ζ of the flexible modes (rigid modes undamped), 0 <= ζ < 1.
    #[arg(long, default_value_t = 0.0, value_parser = parse_damping)]
    pub damping: f64,
    /// Print the JSON on stdout, as every command does (alone: --format json; with --out, the
    /// file of --format is written too).
    #[arg(long)]
    pub json: bool,
}
