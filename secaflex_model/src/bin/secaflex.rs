//! `secaflex`: data sheets of the SECAFLEX models (generated fixed-size by default, or any spec
//! file evaluated at runtime). Run `secaflex --help`.

use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use secaflex_model::convergence::{default_counts, Convergence};
use secaflex_model::datasheet::{Report, RootList, ZERO_NAMES};
use secaflex_model::dynamic::DynamicModel;
use secaflex_model::roots::Quoted;
use secaflex_model::{
    build_time_param, commands, default_arm, generated, paper, Error, Tolerances,
};

#[derive(Parser, Debug)]
#[command(
    name = "secaflex",
    version,
    about = "Linear models of flexible manipulators: data sheets, from generated fixed-size models or any spec"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Free modes, the zeros of nj11, nj12, nj22, ne1, ne2 and the locked-joint cases (paper §3.4).
    Datasheet(DatasheetArgs),
    /// Each technique's first four free modes and colocated zeros against the exact model, as
    /// the count per link goes from 1 to 8: a table, and with --out an SVG plot and JSON.
    Convergence(ConvergenceArgs),
    /// Lists the generated models and the runtime parameters with their defaults.
    Params,
    /// Fits runtime parameters of a spec to target poles and zeros; writes the calibrated spec.
    Calibrate(secaflex_model::calibrate::CalibrateArgs),
    /// Prints the Rust code modelgen generates for a spec (what build.rs writes to OUT_DIR).
    Generate {
        /// The spec file.
        #[arg(long, default_value = "specs/secaflex.toml")]
        spec: std::path::PathBuf,
    },
    /// The common modal basis (paper §3.3): frequencies, normalised B and C, residues.
    Basis(commands::BasisArgs),
    /// Frequency response (magnitude, unwrapped phase) of a transfer function, as SVG or CSV.
    Bode(commands::BodeArgs),
    /// Poles and zeros of a transfer function as θ2 varies (paper Figure A.7), SVG or CSV.
    Locus(commands::LocusArgs),
    /// The paper's whole parametric study (§3.5): DIR/report.md and SVG figures.
    Study(commands::StudyArgs),
    /// Measures the fixed-size path against the dynamic one (a few seconds; medians, ratios).
    Bench(secaflex_model::bench::BenchArgs),
    /// Assumed modes (both skeletons) beside the paper's 2-spring model and the converged beam
    /// solution, at θ2 = 0, 45, 90° (issue 10).
    Compare(secaflex_model::compare::CompareArgs),
    /// Writes a model's matrices for control design tools: M, D, K, B, C with names and the
    /// state-space A, B, C, D (x = [q, dq/dt]), as JSON, an Octave/MATLAB script or CSV files.
    Export(ExportArgs),
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum TechniqueArg {
    /// Fictitious joints: lumped springs (paper §2.2.2).
    Fictitious,
    /// The exact distributed-parameter Euler–Bernoulli model (dynamic stiffness; rigid joints).
    Exact,
    /// Assumed Euler–Bernoulli cantilever-free modes (paper §2.2.3), `--modes` per link.
    AssumedModes,
    /// One 5th-order polynomial superelement per link (paper §2.2.4): the full model, or with
    /// --reduce its 2-per-link reduction.
    Polynomial,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum SkeletonArg {
    /// The spec's yokes as rigid offsets, the shapes on the flexible length.
    Yokes,
    /// The paper's rough skeleton (§3.5.3): beams joint to joint, yokes riding on them.
    Rough,
}

impl SkeletonArg {
    fn skeleton(self) -> modelgen::Skeleton {
        match self {
            SkeletonArg::Yokes => modelgen::Skeleton::Yokes,
            SkeletonArg::Rough => modelgen::Skeleton::Rough,
        }
    }
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum ShapesArg {
    /// The paper's cantilever-free modes (zero moment and shear at the beam tip).
    Free,
    /// The exact modes of each beam clamped at its root and carrying its tip load (spec
    /// values: tip yoke, bodies beyond the beam end, the links beyond as a point mass).
    Loaded,
}

impl ShapesArg {
    fn shapes(self) -> modelgen::Shapes {
        match self {
            ShapesArg::Free => modelgen::Shapes::Free,
            ShapesArg::Loaded => modelgen::Shapes::Loaded,
        }
    }
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum JointsArg {
    /// Rigid gears (paper §3.1).
    Rigid,
    /// Gear and torquemeter stiffnesses in series, one motor coordinate per joint.
    Flexible,
}

impl JointsArg {
    fn model(self) -> modelgen::JointModel {
        match self {
            JointsArg::Rigid => modelgen::JointModel::Rigid,
            JointsArg::Flexible => modelgen::JointModel::Flexible,
        }
    }
}

#[derive(clap::Args, Debug)]
struct DatasheetArgs {
    /// Modelling technique.
    #[arg(long, value_enum, default_value_t = TechniqueArg::Fictitious)]
    technique: TechniqueArg,
    /// Springs per link (fictitious joints). Generated models exist for the counts the spec's
    /// [[model]] entries list (1, 2, 3 for SECAFLEX); `--spec` takes any count ≥ 1.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u16).range(1..=256))]
    springs: u16,
    /// Modes per link (assumed modes). Generated models exist for the [[model]] entries of the
    /// spec (2 per link, both skeletons, for SECAFLEX); `--spec` takes any count 1 ..= 32.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u16).range(1..=32))]
    modes: u16,
    /// Skeleton (assumed modes): the yokes as rigid offsets, or the paper's rough one.
    #[arg(long, value_enum, default_value_t = SkeletonArg::Yokes)]
    skeleton: SkeletonArg,
    /// Shape family (assumed modes): the paper's cantilever-free modes, or the modes of each
    /// beam carrying its tip load.
    #[arg(long, value_enum, default_value_t = ShapesArg::Free)]
    shapes: ShapesArg,
    /// Joint model: rigid gears, or gear + torquemeter springs with motor coordinates (the
    /// encoders then read the motor side, the locked cases lock the motor).
    #[arg(long, value_enum, default_value_t = JointsArg::Rigid)]
    joints: JointsArg,
    /// Configuration angle θ2, degrees (default: the spec's).
    #[arg(long, allow_hyphen_values = true)]
    theta2: Option<f64>,
    /// Evaluate this spec file at runtime instead of using the generated model.
    #[arg(long)]
    spec: Option<std::path::PathBuf>,
    /// Override a runtime parameter, SI units (rad for angles): `--set joint1.motor_inertia=0`.
    /// `secaflex params` lists them.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = commands::parse_set)]
    set: Vec<(String, f64)>,
    /// Print the JSON contract instead of the text data sheet.
    #[arg(long)]
    json: bool,
    /// The polynomial technique's options (--reduce, --tip-curvature).
    #[command(flatten)]
    polynomial: commands::PolynomialArgs,
    /// Exact technique: roots reported per set (the lowest by modulus).
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u16).range(1..=64))]
    roots: u16,
}

#[derive(clap::Args, Debug)]
struct ConvergenceArgs {
    /// Also write convergence.txt, convergence.svg and convergence.json into this directory.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// The spec file (default: the one the generated models come from).
    #[arg(long)]
    spec: Option<std::path::PathBuf>,
    /// Override a runtime parameter, SI units (rad for angles).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = commands::parse_set)]
    set: Vec<(String, f64)>,
    /// Configuration angle θ2, degrees (default: the spec's).
    #[arg(long, allow_hyphen_values = true)]
    theta2: Option<f64>,
}

/// Failures: usage errors exit with 2, model errors with 1.
enum Failure {
    Usage(String),
    Model(Error),
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Failure::Model(e)
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if e.use_stderr() => {
            // One line, exit code 2: scripts read the first line of stderr.
            let text = e.to_string();
            let first = text.lines().next().unwrap_or("error: bad command line");
            eprintln!("{} (see secaflex --help)", first.trim_end());
            return ExitCode::from(2);
        }
        Err(e) => {
            // --help, --version: not errors.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
    };
    let result = match cli.command {
        Command::Datasheet(a) if a.technique == TechniqueArg::Exact => exact_datasheet(&a),
        Command::Datasheet(a) => datasheet(&a),
        Command::Convergence(a) => convergence(&a),
        Command::Params => {
            emit(&print_params());
            Ok(())
        }
        Command::Calibrate(a) => secaflex_model::calibrate::run(&a)
            .map(|text| emit(&text))
            .map_err(|e| match e {
                secaflex_model::calibrate::CliError::Usage(m) => Failure::Usage(m),
                secaflex_model::calibrate::CliError::Model(e) => Failure::Model(e),
            }),
        Command::Generate { spec } => modelgen::Config::new(&spec)
            .generate()
            .map(|code| emit(&code))
            .map_err(|e| Failure::Model(e.into())),
        Command::Basis(a) => run(commands::basis(&a)),
        Command::Bode(a) => run(commands::bode_cmd(&a)),
        Command::Locus(a) => run(commands::locus_cmd(&a)),
        Command::Study(a) => run(commands::study_cmd(&a)),
        Command::Compare(a) => run(secaflex_model::compare::compare_cmd(&a)),
        Command::Export(a) => export(&a),
        Command::Bench(a) => secaflex_model::bench::command(&a)
            .map(|text| emit(&text))
            .map_err(Failure::Model),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Usage(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
        Err(Failure::Model(e)) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// Prints a command's output, or maps its error to the exit code.
fn run(r: Result<String, commands::CommandError>) -> Result<(), Failure> {
    match r {
        Ok(text) => {
            emit(&text);
            Ok(())
        }
        Err(commands::CommandError::Usage(m)) => Err(Failure::Usage(m)),
        Err(commands::CommandError::Model(e)) => Err(Failure::Model(e)),
    }
}

/// Writes to stdout; a closed pipe (`secaflex … | head`) is not an error.
fn emit(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|()| out.flush());
}

macro_rules! wln {
    ($o:expr) => {
        $o.push('\n')
    };
    ($o:expr, $($t:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($o, $($t)*);
    }};
}

fn print_params() -> String {
    let mut o = String::new();
    wln!(o, "generated models:");
    for m in generated::MODELS {
        wln!(
            o,
            "  {:<14} {} ({} per link{}), {} DOF",
            m.name,
            m.technique,
            m.per_link,
            if m.variant.is_empty() {
                String::new()
            } else {
                format!(", {}", m.variant)
            },
            m.n_dof
        );
    }
    wln!(o, "runtime parameters (SI; --set NAME=VALUE):");
    let p = generated::Params::default();
    for name in generated::Params::NAMES {
        wln!(o, "  {:<34} {}", name, p.get(name).unwrap_or(f64::NAN));
    }
    wln!(
        o,
        "geometry, fixed at build time in the generated models (--set evaluates the spec at runtime instead):"
    );
    for (name, v) in generated::BUILD_TIME {
        wln!(o, "  {name:<34} {v}");
    }
    o
}

impl DatasheetArgs {
    /// The technique asked for (`exact` is handled apart).
    fn technique(&self) -> modelgen::Technique {
        match self.technique {
            TechniqueArg::Fictitious | TechniqueArg::Exact => modelgen::Technique::Fictitious {
                springs: usize::from(self.springs),
            },
            TechniqueArg::AssumedModes => modelgen::Technique::AssumedModes {
                modes: usize::from(self.modes),
                skeleton: self.skeleton.skeleton(),
                shapes: self.shapes.shapes(),
            },
            TechniqueArg::Polynomial => self.polynomial.technique(),
        }
    }
}

fn datasheet(a: &DatasheetArgs) -> Result<(), Failure> {
    let tol = Tolerances::default();
    a.polynomial
        .check(a.technique == TechniqueArg::Polynomial)
        .map_err(Failure::Usage)?;
    let technique = a.technique();
    let per_link = technique.per_link();
    // The generated models fix the geometry at build time: a --set of a length is evaluated
    // at runtime on the spec they were generated from.
    let geometry = build_time_param(a.set.iter().map(|(n, _)| n.as_str()));
    let built_from = std::path::PathBuf::from(secaflex_model::SPEC_NAME);
    let spec = match (&a.spec, geometry) {
        (Some(path), _) => Some((path, modelgen::parse_file(path).map_err(Error::from)?)),
        (None, Some(_)) => Some((&built_from, default_arm()?)),
        (None, None) => None,
    };
    let (report, source) = match spec {
        Some((path, arm)) => {
            let mut model = DynamicModel::new_with(&arm, technique, a.joints.model())?;
            for (name, v) in &a.set {
                model
                    .params
                    .set(name, *v)
                    .map_err(|e| Failure::Usage(e.to_string()))?;
            }
            if let Some(deg) = a.theta2 {
                model
                    .params
                    .set("theta2", deg.to_radians())
                    .map_err(|_| Failure::Usage("--theta2: this arm has no joint 2".into()))?;
            }
            let why = match (&a.spec, geometry) {
                (None, Some(g)) => {
                    format!(": {g} is fixed at build time in the generated models")
                }
                _ => String::new(),
            };
            (
                model.report(&tol)?,
                format!("dynamic model evaluated from {}{why}", path.display()),
            )
        }
        None => {
            let tech = technique.name();
            let variant = technique.variant();
            let skeleton = technique.skeleton().name();
            let entry = secaflex_model::transfer::generated_entry(technique, a.joints.model())
                .ok_or_else(|| {
                    if tech == "polynomial" {
                        return Failure::Usage(format!(
                            "no generated polynomial model{} with {} joints; use --spec specs/secaflex.toml to evaluate it",
                            if variant.is_empty() { String::new() } else { format!(" ({variant})") },
                            a.joints.model().name()
                        ));
                    }
                    let have: Vec<String> = generated::MODELS
                        .iter()
                        .filter(|m| m.technique == tech && m.joints == a.joints.model().name())
                        .map(|m| format!("{} ({} per link, {} skeleton)", m.name, m.per_link, m.skeleton))
                        .collect();
                    Failure::Usage(format!(
                        "no generated {tech} model with {per_link} per link, the {skeleton} skeleton and {} joints (generated: {}); use --spec specs/secaflex.toml to evaluate any count",
                        a.joints.model().name(),
                        if have.is_empty() { "none".to_string() } else { have.join(", ") }
                    ))
                })?;
            let mut p = generated::Params::default();
            for (name, v) in &a.set {
                if !p.set(name, *v) {
                    return Err(Failure::Usage(format!(
                        "unknown parameter {name:?}; parameters are: {}",
                        generated::Params::NAMES.join(", ")
                    )));
                }
            }
            if let Some(deg) = a.theta2 {
                p.theta2 = deg.to_radians();
            }
            let mut r = generated::datasheet(entry.name, &p, &tol).ok_or_else(|| {
                Failure::Usage(format!("model {} is not registered", entry.name))
            })??;
            if matches!(technique, modelgen::Technique::AssumedModes { .. }) {
                r.skeleton = Some(entry.skeleton.to_string());
                r.variant = entry.variant.to_string();
            }
            (r, format!("generated fixed-size model `{}`", entry.name))
        }
    };
    if a.json {
        emit(&format!("{}\n", report.to_json()));
    } else {
        emit(&print_text(&report, &source));
    }
    Ok(())
}

/// The arm of `--spec`, or of the spec the generated models come from.
fn arm_for(spec: Option<&std::path::Path>) -> Result<(modelgen::Arm, String), Failure> {
    match spec {
        Some(path) => Ok((
            modelgen::parse_file(path).map_err(Error::from)?,
            path.display().to_string(),
        )),
        None => Ok((
            secaflex_model::default_arm()?,
            secaflex_model::SPEC_NAME.to_string(),
        )),
    }
}

/// The spec's parameter values with `--set` and `--theta2` applied (bad names: usage errors).
fn params_for(
    arm: &modelgen::Arm,
    set: &[(String, f64)],
    theta2: Option<f64>,
) -> Result<modelgen::ParamValues, Failure> {
    let mut p = modelgen::ParamValues::defaults(&arm.params);
    for (name, v) in set {
        p.set(name, *v).map_err(|e| Failure::Usage(e.to_string()))?;
    }
    if let Some(deg) = theta2 {
        p.set("theta2", deg.to_radians())
            .map_err(|_| Failure::Usage("--theta2: this arm has no joint 2".into()))?;
    }
    Ok(p)
}

fn exact_datasheet(a: &DatasheetArgs) -> Result<(), Failure> {
    a.polynomial.check(false).map_err(Failure::Usage)?;
    if a.joints == JointsArg::Flexible {
        return Err(Failure::Usage(
            "--technique exact models rigid joints only; drop --joints flexible".into(),
        ));
    }
    let (arm, source) = arm_for(a.spec.as_deref())?;
    let p = params_for(&arm, &a.set, a.theta2)?;
    let model = secaflex_model::exact::ExactModel::new(&arm, &p)?;
    let search = secaflex_model::exact::Search::default();
    let report = model.report(usize::from(a.roots), &search, &Tolerances::default())?;
    if a.json {
        emit(&format!("{}\n", report.to_json()));
    } else {
        let source = format!(
            "exact model of {source}, the {} lowest roots of each set",
            a.roots
        );
        emit(&print_text(&report, &source));
    }
    Ok(())
}

fn convergence(a: &ConvergenceArgs) -> Result<(), Failure> {
    let (arm, _) = arm_for(a.spec.as_deref())?;
    let p = params_for(&arm, &a.set, a.theta2)?;
    let c = Convergence::run(&arm, &p, &default_counts())?;
    let mut table = c.table();
    if let Some(dir) = &a.out {
        let io =
            |e: std::io::Error| Failure::Model(Error::Request(format!("{}: {e}", dir.display())));
        std::fs::create_dir_all(dir).map_err(io)?;
        std::fs::write(dir.join("convergence.txt"), &table).map_err(io)?;
        std::fs::write(dir.join("convergence.svg"), c.svg()?).map_err(io)?;
        std::fs::write(dir.join("convergence.json"), format!("{}\n", c.to_json())).map_err(io)?;
        table.push_str(&format!(
            "wrote {0}/convergence.txt, {0}/convergence.svg, {0}/convergence.json\n",
            dir.display()
        ));
    }
    emit(&table);
    Ok(())
}

fn rel(x: f64, r: f64) -> f64 {
    (x - r) / r
}

fn print_text(r: &Report, source: &str) -> String {
    let mut o = String::new();
    let exact = r.technique == "exact";
    let size = if exact {
        "distributed parameters".to_string()
    } else if r.technique == "polynomial" {
        let mut v = r.variant.split('+').filter(|s| !s.is_empty()).peekable();
        let reduce = match v.peek() {
            Some(&s) if s != "tip_curvature" => format!("reduced by {s} to 2 per link"),
            _ => "full".to_string(),
        };
        let tip = if r.variant.contains("tip_curvature") {
            ", last tip curvature kept"
        } else {
            ""
        };
        format!("one quintic per link, {reduce}{tip}")
    } else if let Some(s) = &r.skeleton {
        let shapes = if r.variant == "loaded" { " loaded" } else { "" };
        format!("{}{shapes} per link, {s} skeleton", r.per_link)
    } else {
        format!("{} per link", r.per_link)
    };
    let dof = if exact {
        String::new()
    } else {
        format!(", {} DOF", r.n_dof)
    };
    wln!(
        o,
        "Data sheet: technique {}, {size}, {} joints, θ2 = {}°{dof} ({source})",
        r.technique,
        r.joints,
        r.theta2_deg
    );
    wln!(o, "Frequencies in rad/s, damping 0; ±x j imaginary pair, ±x real pair, ±a±b j complex quadruple.");
    let reference = r.theta2_deg == 0.0;
    if reference {
        wln!(o, "Paper: §3.4 data sheet (fictitious joints, 2 springs per link, θ2 = 0); error = (computed − paper) / paper.");
    }
    wln!(
        o,
        "Rigid inertia: joint 1 {:.2} kg m²{}, joint 2 {:.2} kg m²{}",
        r.rigid_inertia[0],
        if reference {
            format!(
                " (paper {}, {:+.1} %)",
                paper::M11,
                100.0 * rel(r.rigid_inertia[0], paper::M11)
            )
        } else {
            String::new()
        },
        r.rigid_inertia[1],
        if reference {
            format!(
                " (paper {}, {:+.1} %)",
                paper::M22,
                100.0 * rel(r.rigid_inertia[1], paper::M22)
            )
        } else {
            String::new()
        },
    );
    let sets: [&RootList; 12] = [
        &r.free_modes,
        &r.zeros[0],
        &r.zeros[1],
        &r.zeros[2],
        &r.zeros[3],
        &r.zeros[4],
        &r.locked1[0],
        &r.locked1[1],
        &r.locked1[2],
        &r.locked2[0],
        &r.locked2[1],
        &r.locked2[2],
    ];
    let titles = [
        "Free modes (non-zero roots of Δ)".to_string(),
        format!("Joint 1 zeros ({})", ZERO_NAMES[0]),
        format!("Joint 2 to joint 1 zeros ({})", ZERO_NAMES[1]),
        format!("Joint 2 zeros ({})", ZERO_NAMES[2]),
        format!("Joint 1 to tip zeros ({})", ZERO_NAMES[3]),
        format!("Joint 2 to tip zeros ({})", ZERO_NAMES[4]),
        "Joint 1 locked: free modes (= nj11)".into(),
        "Joint 1 locked: joint 2 zeros (nj^l)".into(),
        "Joint 1 locked: joint 2 to tip zeros (ne^l)".into(),
        "Joint 2 locked: free modes (= nj22)".into(),
        "Joint 2 locked: joint 1 zeros (nj^l)".into(),
        "Joint 2 locked: joint 1 to tip zeros (ne^l)".into(),
    ];
    for ((set, title), (_, pref)) in sets.iter().zip(&titles).zip(paper::reference_sets()) {
        wln!(o);
        let inf = if set.at_infinity > 0 {
            format!("  [{} pair(s) at infinity]", set.at_infinity)
        } else {
            String::new()
        };
        wln!(o, "{title}{inf}");
        let cell = |q: &Quoted| format!("{:>14}", q.to_string());
        let computed: String = set.quoted.iter().map(cell).collect();
        wln!(o, "  computed {computed}");
        if let (true, Some(p)) = (reference, pref) {
            let paper_row: String = p.iter().map(cell).collect();
            wln!(o, "  paper    {paper_row}");
            let errs: String = set
                .quoted
                .iter()
                .zip(p.iter())
                .map(|(c, p)| {
                    let mark = if c.kind() == p.kind() { "" } else { " type≠" };
                    format!(
                        "{:>14}",
                        format!("{:+.1} %{mark}", 100.0 * rel(c.modulus(), p.modulus()))
                    )
                })
                .collect();
            wln!(o, "  error    {errs}");
        }
    }
    o
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum ExportFormat {
    /// One JSON object (python: `json.load`, then `control.ss`).
    Json,
    /// An Octave/MATLAB script defining the matrices and `sys = ss(A, B, C, D)`.
    M,
    /// A directory of CSV files, one per matrix, names in the header row and first column.
    Csv,
}

#[derive(clap::Args, Debug)]
struct ExportArgs {
    /// Output format.
    #[arg(long, value_enum)]
    format: ExportFormat,
    /// Output file (json, m; default: standard output) or directory (csv, required; created).
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Modal damping ratio ζ of the flexible modes (rigid modes undamped), 0 <= ζ < 1.
    #[arg(long, default_value_t = 0.0, value_parser = parse_damping)]
    damping: f64,
    /// Modelling technique (not `exact`: it has no matrices).
    #[arg(long, value_enum, default_value_t = TechniqueArg::Fictitious)]
    technique: TechniqueArg,
    /// Springs per link (fictitious joints).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u16).range(1..=256))]
    springs: u16,
    /// Modes per link (assumed modes).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u16).range(1..=32))]
    modes: u16,
    /// Skeleton (assumed modes).
    #[arg(long, value_enum, default_value_t = SkeletonArg::Yokes)]
    skeleton: SkeletonArg,
    /// Shape family (assumed modes).
    #[arg(long, value_enum, default_value_t = ShapesArg::Free)]
    shapes: ShapesArg,
    /// Joint model.
    #[arg(long, value_enum, default_value_t = JointsArg::Rigid)]
    joints: JointsArg,
    /// Configuration angle θ2, degrees (default: the spec's).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_finite)]
    theta2: Option<f64>,
    /// Evaluate this spec file at runtime instead of using the generated model.
    #[arg(long)]
    spec: Option<std::path::PathBuf>,
    /// Override a runtime parameter, SI units (rad for angles).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = commands::parse_set)]
    set: Vec<(String, f64)>,
    /// The polynomial technique's options (--reduce, --tip-curvature).
    #[command(flatten)]
    polynomial: commands::PolynomialArgs,
}

fn parse_finite(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("{s:?} is not a finite number")),
    }
}

fn parse_damping(s: &str) -> Result<f64, String> {
    secaflex_model::transfer::check_damping(parse_finite(s)?)
}

fn export(a: &ExportArgs) -> Result<(), Failure> {
    use secaflex_model::export::LinearModel;
    use secaflex_model::transfer::{ModelRequest, Source};
    if a.technique == TechniqueArg::Exact {
        return Err(Failure::Usage(
            "--technique exact has no matrices to export (distributed parameters); choose fictitious, assumed-modes or polynomial".into(),
        ));
    }
    if a.format == ExportFormat::Csv && a.out.is_none() {
        return Err(Failure::Usage(
            "--format csv writes a directory of files: give it with --out DIR".into(),
        ));
    }
    // The model flags mean what they mean for `datasheet`.
    let ds = DatasheetArgs {
        technique: a.technique,
        springs: a.springs,
        modes: a.modes,
        skeleton: a.skeleton,
        shapes: a.shapes,
        joints: a.joints,
        theta2: a.theta2,
        spec: a.spec.clone(),
        set: a.set.clone(),
        json: true,
        polynomial: a.polynomial,
        roots: 4,
    };
    ds.polynomial
        .check(a.technique == TechniqueArg::Polynomial)
        .map_err(Failure::Usage)?;
    let src = match &a.spec {
        Some(p) => Source::spec(p)?,
        None => Source::Generated,
    };
    for (name, _) in &a.set {
        src.check_param(name).map_err(Failure::Usage)?;
    }
    let technique = ds.technique();
    src.check_technique(technique, a.joints.model())
        .map_err(Failure::Usage)?;
    if a.theta2.is_some() && !src.param_names().iter().any(|n| n == "theta2") {
        return Err(Failure::Usage("--theta2: this arm has no joint 2".into()));
    }
    let req = ModelRequest {
        technique,
        joints: a.joints.model(),
        theta2_deg: a.theta2,
        sets: a.set.clone(),
    };
    let model = LinearModel::from_request(&src, &req, a.damping, &Tolerances::default())?;
    let io = |p: &std::path::Path, e: std::io::Error| {
        Failure::Model(Error::Request(format!("cannot write {}: {e}", p.display())))
    };
    let text = match a.format {
        ExportFormat::Json => {
            let v = model.to_json()?;
            format!("{v}\n")
        }
        ExportFormat::M => model.to_m()?,
        ExportFormat::Csv => {
            let dir = a.out.as_deref().unwrap_or(std::path::Path::new("."));
            std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
            let files = model.to_csv()?;
            for (name, text) in &files {
                let p = dir.join(name);
                std::fs::write(&p, text).map_err(|e| io(&p, e))?;
            }
            emit(&format!(
                "wrote {} CSV files to {} ({})\n",
                files.len(),
                dir.display(),
                model.title()
            ));
            return Ok(());
        }
    };
    match &a.out {
        Some(p) => {
            std::fs::write(p, text).map_err(|e| io(p, e))?;
            emit(&format!("wrote {} ({})\n", p.display(), model.title()));
        }
        None => emit(&text),
    }
    Ok(())
}
