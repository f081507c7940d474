//! The `secaflex basis | bode | locus | study` subcommands: their arguments (clap) and what
//! they do, kept out of `src/bin/secaflex.rs` so that the binary only dispatches.

use std::path::{Path, PathBuf};

use crate::analysis::basis::BasisReport;
use crate::analysis::bode::{bode, BodeOptions};
use crate::render::plot::{bode_svg, locus_svg};
use crate::analysis::roots::Tolerances;
use crate::paper::study;
use crate::analysis::transfer::{check_damping, fmt_deg, ModelRequest, Source, Tf};
use crate::Error;

/// Why a command failed: a bad command line (exit 2) or a model problem (exit 1).
#[derive(Debug)]
pub enum CommandError {
    /// A bad command-line value: a one-line message.
    Usage(String),
    /// A spec or analysis error.
    Model(Error),
}

impl From<Error> for CommandError {
    fn from(e: Error) -> Self {
        CommandError::Model(e)
    }
}

type Res<T> = Result<T, CommandError>;

fn usage<T>(m: impl Into<String>) -> Res<T> {
    Err(CommandError::Usage(m.into()))
}

/// Parses `NAME=VALUE` (SI units).
pub fn parse_set(s: &str) -> Result<(String, f64), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=VALUE, got {s:?}"))?;
    let v: f64 = value
        .trim()
        .parse()
        .map_err(|_| format!("{value:?} is not a number"))?;
    if !v.is_finite() {
        return Err(format!("{value:?} is not a finite number"));
    }
    Ok((name.trim().to_string(), v))
}

fn parse_finite(s: &str) -> Result<f64, String> {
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

/// The modelling technique (more land with their issues).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TechniqueArg {
    /// Fictitious joints: lumped springs (paper §2.2.2).
    Fictitious,
    /// Assumed cantilever-free modes (paper §2.2.3): `--springs` is then the modes per link.
    AssumedModes,
    /// One 5th-order polynomial superelement per link (paper §2.2.4): the full model, or with
    /// `--reduce` its 2-per-link reduction; `--springs` does not apply.
    Polynomial,
}

/// How the polynomial model is reduced to 2 shape coordinates per link.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReduceArg {
    /// Modal truncation on the full model's free modes at the spec's defaults.
    Truncate,
    /// Projection of each link's kinematic parameters on its first two cantilever-free modes.
    Project,
}

/// The polynomial technique's options, shared by `datasheet`, `basis`, `bode` and `locus`.
#[derive(clap::Args, Debug, Clone, Copy, Default)]
pub struct PolynomialArgs {
    /// Polynomial technique: reduce the full model (4 shape coordinates per link, 3 on the
    /// last) to 2 per link.
    #[arg(long, value_enum)]
    pub reduce: Option<ReduceArg>,
    /// Polynomial technique: keep the last link's tip curvature (4 coordinates on every link,
    /// 20th order) instead of the paper's moment-free tip. Needs --spec (no generated model).
    #[arg(long)]
    pub tip_curvature: bool,
}

impl PolynomialArgs {
    /// `Err` (a one-line usage message) when an option is given without the polynomial
    /// technique.
    pub fn check(&self, polynomial: bool) -> Result<(), String> {
        if self.reduce.is_some() && !polynomial {
            return Err("--reduce applies to --technique polynomial only".into());
        }
        if self.tip_curvature && !polynomial {
            return Err("--tip-curvature applies to --technique polynomial only".into());
        }
        Ok(())
    }

    /// The polynomial technique these options select.
    pub fn technique(&self) -> modelgen::Technique {
        modelgen::Technique::Polynomial {
            reduce: self.reduce.map(|r| match r {
                ReduceArg::Truncate => modelgen::Reduction::Truncate,
                ReduceArg::Project => modelgen::Reduction::Project,
            }),
            tip_curvature: self.tip_curvature,
        }
    }
}

/// The skeleton of the assumed-modes technique.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SkeletonArg {
    /// The yokes as rigid offsets.
    Yokes,
    /// The paper's rough skeleton (§3.5.3): beams joint to joint.
    Rough,
}

/// The shape family of the assumed-modes technique.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapesArg {
    /// The paper's cantilever-free modes.
    Free,
    /// The exact modes of each beam carrying its tip load (spec values).
    Loaded,
}

/// The joint model.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointsArg {
    /// Rigid gears (paper §3.1).
    Rigid,
    /// Gear and torquemeter stiffnesses in series, one motor coordinate per joint.
    Flexible,
}

/// What selects the model(s): shared by `basis`, `bode` and `locus`.
#[derive(clap::Args, Debug, Clone)]
pub struct ModelArgs {
    /// Modelling technique.
    #[arg(long, value_enum, default_value_t = TechniqueArg::Fictitious)]
    pub technique: TechniqueArg,
    /// Joint model: rigid gears, or gear + torquemeter springs with motor coordinates.
    #[arg(long, value_enum, default_value_t = JointsArg::Rigid)]
    pub joints: JointsArg,
    /// Skeleton of the assumed-modes technique.
    #[arg(long, value_enum, default_value_t = SkeletonArg::Yokes)]
    pub skeleton: SkeletonArg,
    /// Shape family of the assumed-modes technique.
    #[arg(long, value_enum, default_value_t = ShapesArg::Free)]
    pub shapes: ShapesArg,
    /// Evaluate this spec file at runtime instead of using the generated models.
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// Override a runtime parameter, SI units (rad for angles); `secaflex params` lists them.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_set)]
    pub set: Vec<(String, f64)>,
    /// The polynomial technique's options.
    #[command(flatten)]
    pub polynomial: PolynomialArgs,
}

impl ModelArgs {
    fn source(&self) -> Res<Source> {
        let src = match &self.spec {
            Some(p) => Source::spec(p)?,
            None => Source::Generated,
        };
        for (name, _) in &self.set {
            src.check_param(name).map_err(CommandError::Usage)?;
        }
        Ok(src)
    }

    /// The request, checked against what `src` can build.
    fn request(&self, src: &Source, springs: u16, theta2: Option<f64>) -> Res<ModelRequest> {
        self.polynomial
            .check(self.technique == TechniqueArg::Polynomial)
            .map_err(CommandError::Usage)?;
        let technique = match self.technique {
            TechniqueArg::Fictitious => modelgen::Technique::Fictitious {
                springs: usize::from(springs),
            },
            TechniqueArg::AssumedModes => modelgen::Technique::AssumedModes {
                modes: usize::from(springs),
                skeleton: match self.skeleton {
                    SkeletonArg::Yokes => modelgen::Skeleton::Yokes,
                    SkeletonArg::Rough => modelgen::Skeleton::Rough,
                },
                shapes: match self.shapes {
                    ShapesArg::Free => modelgen::Shapes::Free,
                    ShapesArg::Loaded => modelgen::Shapes::Loaded,
                },
            },
            TechniqueArg::Polynomial => self.polynomial.technique(),
        };
        let joints = match self.joints {
            JointsArg::Rigid => modelgen::JointModel::Rigid,
            JointsArg::Flexible => modelgen::JointModel::Flexible,
        };
        src.check_technique(technique, joints)
            .map_err(CommandError::Usage)?;
        Ok(ModelRequest {
            technique,
            joints,
            theta2_deg: theta2,
            sets: self.set.clone(),
        })
    }
}

/// `secaflex basis`.
#[derive(clap::Args, Debug, Clone)]
pub struct BasisArgs {
    /// Model selection.
    #[command(flatten)]
    pub model: ModelArgs,
    /// Springs per link (fictitious joints), or modes per link (`--modes`, assumed modes).
    #[arg(long, visible_alias = "modes", default_value_t = 2, value_parser = clap::value_parser!(u16).range(1..=256))]
    pub springs: u16,
    /// Configuration angle θ2, degrees (default: the spec's).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_finite)]
    pub theta2: Option<f64>,
    /// Print JSON instead of the text data sheet.
    #[arg(long)]
    pub json: bool,
}

/// Runs `secaflex basis`; returns what to print.
pub fn basis(a: &BasisArgs) -> Res<String> {
    let src = a.model.source()?;
    let m = src.model(&a.model.request(&src, a.springs, a.theta2)?)?;
    let r = BasisReport::new(&m, &Tolerances::default())?;
    Ok(if a.json {
        format!("{}\n", r.to_json())
    } else {
        r.text()
    })
}

fn parse_tf(s: &str) -> Result<Tf, String> {
    Tf::parse(s).ok_or_else(|| {
        format!(
            "unknown transfer function {s:?}; one of {}",
            Tf::ALL.map(Tf::name).join(", ")
        )
    })
}

/// `secaflex bode`.
#[derive(clap::Args, Debug, Clone)]
pub struct BodeArgs {
    /// Model selection.
    #[command(flatten)]
    pub model: ModelArgs,
    /// The transfer function: nj11, nj12, nj22, ne1, ne2, nj22-locked1, ne2-locked1,
    /// nj11-locked2, ne1-locked2.
    #[arg(long, value_parser = parse_tf)]
    pub tf: Tf,
    /// Springs (or `--modes`) per link; several (`1,2,3`) put several models on one plot.
    #[arg(long, visible_alias = "modes", value_delimiter = ',', default_value = "2",
          value_parser = clap::value_parser!(u16).range(1..=256))]
    pub springs: Vec<u16>,
    /// Configuration angle(s) θ2, degrees (default: the spec's); several compare.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = parse_finite)]
    pub theta2: Vec<f64>,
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
}

enum OutKind {
    Svg,
    Csv,
}

fn out_kind(p: &Path) -> Res<OutKind> {
    match p.extension().and_then(|e| e.to_str()) {
        Some("svg") => Ok(OutKind::Svg),
        Some("csv") => Ok(OutKind::Csv),
        _ => usage(format!(
            "--out {}: the file name must end in .svg or .csv",
            p.display()
        )),
    }
}

fn write(p: &Path, text: &str) -> Res<()> {
    std::fs::write(p, text).map_err(|e| {
        CommandError::Model(Error::Request(format!("cannot write {}: {e}", p.display())))
    })
}

/// Runs `secaflex bode`; returns what to print.
pub fn bode_cmd(a: &BodeArgs) -> Res<String> {
    let kind = a.out.as_deref().map(out_kind).transpose()?;
    if a.damping.contains(&0.0) {
        return usage("--damping: a frequency response needs ζ > 0 (undamped responses are infinite at the poles)");
    }
    for (flag, v) in [("--wmin", a.wmin), ("--wmax", a.wmax)] {
        if v.is_some_and(|w| w <= 0.0) {
            return usage(format!("{flag} must be > 0 rad/s"));
        }
    }
    let src = a.model.source()?;
    let tol = Tolerances::default();
    let thetas: Vec<Option<f64>> = if a.theta2.is_empty() {
        vec![None]
    } else {
        a.theta2.iter().copied().map(Some).collect()
    };
    if a.model.technique == TechniqueArg::Polynomial && a.springs.len() > 1 {
        return usage("--springs does not apply to --technique polynomial (one model; --reduce selects its size)");
    }
    let mut tfs = Vec::new();
    for &springs in &a.springs {
        for &theta in &thetas {
            let m = src.model(&a.model.request(&src, springs, theta)?)?;
            for &zeta in &a.damping {
                let label = format!("{}, ζ = {zeta}", m.label());
                tfs.push((label, m.transfer(a.tf, zeta, &tol)?));
            }
        }
    }
    let refs: Vec<_> = tfs.iter().map(|(_, t)| t).collect();
    let mut opts = BodeOptions::covering(&refs);
    if let Some(w) = a.wmin {
        opts.omega_min = w;
    }
    if let Some(w) = a.wmax {
        opts.omega_max = w;
    }
    if opts.omega_min >= opts.omega_max {
        return usage("--wmin must be below --wmax");
    }
    let b = bode(tfs, &opts);
    let title = format!("Bode plot of {}", a.tf.describe());
    match (kind, &a.out) {
        (Some(OutKind::Svg), Some(p)) => {
            write(p, &bode_svg(&b, &title)?)?;
            Ok(format!(
                "wrote {} ({} frequencies)\n",
                p.display(),
                b.omega.len()
            ))
        }
        (Some(OutKind::Csv), Some(p)) => {
            write(p, &b.to_csv())?;
            Ok(format!(
                "wrote {} ({} frequencies)\n",
                p.display(),
                b.omega.len()
            ))
        }
        _ => Ok(b.to_csv()),
    }
}

/// `secaflex locus`.
#[derive(clap::Args, Debug, Clone)]
pub struct LocusArgs {
    /// Model selection.
    #[command(flatten)]
    pub model: ModelArgs,
    /// The transfer function whose zeros are followed (poles: its denominator).
    #[arg(long, value_parser = parse_tf, default_value = "ne1")]
    pub tf: Tf,
    /// Springs (or `--modes`) per link.
    #[arg(long, visible_alias = "modes", default_value_t = 2, value_parser = clap::value_parser!(u16).range(1..=256))]
    pub springs: u16,
    /// First configuration angle θ2, degrees.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true, value_parser = parse_finite)]
    pub from: f64,
    /// Last configuration angle θ2, degrees.
    #[arg(long, default_value_t = 90.0, allow_hyphen_values = true, value_parser = parse_finite)]
    pub to: f64,
    /// Number of configurations (≥ 2).
    #[arg(long, default_value_t = 91, value_parser = clap::value_parser!(u16).range(2..=2000))]
    pub steps: u16,
    /// Plot the roots with |s| below this, rad/s (default: the lowest dipole, as Figure A.7).
    #[arg(long, value_parser = parse_finite)]
    pub radius: Option<f64>,
    /// Output file: FILE.svg or FILE.csv; without it, CSV on stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `secaflex locus`; returns what to print.
pub fn locus_cmd(a: &LocusArgs) -> Res<String> {
    let kind = a.out.as_deref().map(out_kind).transpose()?;
    if a.radius.is_some_and(|r| r <= 0.0) {
        return usage("--radius must be > 0 rad/s");
    }
    let src = a.model.source()?;
    let req = a.model.request(&src, a.springs, None)?;
    let loc = study::locus(&src, &req, a.tf, a.from, a.to, usize::from(a.steps))?;
    let radius = a.radius.unwrap_or(loc.default_radius);
    let title = format!(
        "Poles (×) and zeros (○) of {} for θ2 = {}° … {}°",
        a.tf.name(),
        fmt_deg(a.from),
        fmt_deg(a.to)
    );
    match (kind, &a.out) {
        (Some(OutKind::Svg), Some(p)) => {
            write(p, &locus_svg(&loc.points, radius, &title)?)?;
            Ok(format!(
                "wrote {} ({} roots)\n",
                p.display(),
                loc.points.len()
            ))
        }
        (Some(OutKind::Csv), Some(p)) => {
            write(p, &loc.to_csv())?;
            Ok(format!(
                "wrote {} ({} roots)\n",
                p.display(),
                loc.points.len()
            ))
        }
        _ => Ok(loc.to_csv()),
    }
}

/// `secaflex study`.
#[derive(clap::Args, Debug, Clone)]
pub struct StudyArgs {
    /// Output directory (created): report.md and the SVG figures.
    #[arg(long, default_value = "study")]
    pub out: PathBuf,
    /// Evaluate this spec file at runtime instead of using the generated models.
    #[arg(long)]
    pub spec: Option<PathBuf>,
}

/// Runs `secaflex study`; progress on stderr; returns what to print.
pub fn study_cmd(a: &StudyArgs) -> Res<String> {
    let src = match &a.spec {
        Some(p) => Source::spec(p)?,
        None => Source::Generated,
    };
    let out = study::run(&src, &mut |line| eprintln!("{line}"))?;
    std::fs::create_dir_all(&a.out).map_err(|e| {
        CommandError::Model(Error::Request(format!(
            "cannot create {}: {e}",
            a.out.display()
        )))
    })?;
    for (name, text) in out.files() {
        write(&a.out.join(name), text)?;
    }
    Ok(format!(
        "wrote {} and {} figures to {}\n",
        "report.md",
        out.figures.len(),
        a.out.display()
    ))
}
