//! The paper's parametric study (§3.5) in one run: every case is one row of [`CASES`], every
//! technique one row of [`TECHNIQUES`]; a case whose technique or modelling feature does not
//! exist yet is reported as "not available yet", never approximated. Each claim of §3.5 and
//! §4 is checked against numbers computed here, with the criterion stated next to the
//! verdict (see [`claims`]).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use nalgebra::Dyn;

use crate::analysis::basis::{modal_basis, ModalBasis};
use crate::analysis::bode::{bode, BodeOptions};
use crate::analysis::datasheet::Report;
pub use crate::analysis::locus::Locus;
use crate::analysis::roots::{Quoted, Tolerances};
use crate::analysis::transfer::{fmt_deg, ArmModel, ModalTf, Tf};
pub use crate::model::sweep::{locus, locus_with};
use crate::model::{ModelRequest, Source};
use crate::paper::{self, fictitious, rel, TechniqueEntry};
use crate::render::plot::{bode_svg, locus_svg};
use crate::Error;

fn assumed_modes(modes: usize) -> modelgen::Technique {
    modelgen::Technique::AssumedModes {
        modes,
        skeleton: modelgen::Skeleton::Yokes,
        shapes: modelgen::Shapes::Free,
    }
}

fn assumed_modes_rough(modes: usize) -> modelgen::Technique {
    modelgen::Technique::AssumedModes {
        modes,
        skeleton: modelgen::Skeleton::Rough,
        shapes: modelgen::Shapes::Free,
    }
}

/// The polynomial technique: 2 per link is the paper's 12th-order model (modal truncation of
/// the full one at the spec's defaults), any other count the full 18th-order model (4 shape
/// coordinates per link, 3 on the last).
fn polynomial(per_link: usize) -> modelgen::Technique {
    modelgen::Technique::Polynomial {
        reduce: (per_link == 2).then_some(modelgen::Reduction::Truncate),
        tip_curvature: false,
    }
}

/// The paper's three techniques.
pub const TECHNIQUES: &[TechniqueEntry] = &[
    paper::FICTITIOUS,
    TechniqueEntry {
        name: "assumed_modes",
        count: "modes per link",
        paper: "§2.2.3 assumed Euler–Bernoulli cantilever-free modes (yoke skeleton)",
        build: Some(assumed_modes),
    },
    TechniqueEntry {
        name: "assumed_modes_rough",
        count: "modes per link",
        paper: "§2.2.3 assumed cantilever-free modes on the paper's rough skeleton (§3.5.3: beams joint to joint)",
        build: Some(assumed_modes_rough),
    },
    TechniqueEntry {
        name: "polynomial",
        count: "superelements per link",
        paper: "§2.2.4 5th-order polynomial superelements: 2 per link the 12th-order modal truncation the paper uses, 4 per link the full 18th-order model",
        build: Some(polynomial),
    },
];

/// One case of the study.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaseDef {
    /// Short identifier.
    pub id: &'static str,
    /// What is varied, in words.
    pub what: &'static str,
    /// Technique name (a [`TECHNIQUES`] row).
    pub technique: &'static str,
    /// Springs / modes per link.
    pub per_link: usize,
    /// Configuration angle θ2, degrees.
    pub theta2_deg: f64,
    /// Parameter overrides, SI.
    pub sets: &'static [(&'static str, f64)],
    /// Joint model.
    pub joints: modelgen::JointModel,
    /// A modelling feature this case needs that does not exist yet.
    pub needs: Option<&'static str>,
}

const fn case(
    id: &'static str,
    what: &'static str,
    per_link: usize,
    theta2_deg: f64,
    sets: &'static [(&'static str, f64)],
) -> CaseDef {
    CaseDef {
        id,
        what,
        technique: "fictitious",
        per_link,
        theta2_deg,
        sets,
        joints: modelgen::JointModel::Rigid,
        needs: None,
    }
}

const NO_ROTORS: &[(&str, f64)] = &[("joint1.motor_inertia", 0.0), ("joint2.motor_inertia", 0.0)];
const MASSES_1KG: &[(&str, f64)] = &[("elbow.mass", 1.0), ("payload.mass", 1.0)];
/// §3.5.4's "naked" arm: rotor inertias 0, local (elbow, payload) masses 1 kg.
pub const NAKED: &[(&str, f64)] = &[
    ("joint1.motor_inertia", 0.0),
    ("joint2.motor_inertia", 0.0),
    ("elbow.mass", 1.0),
    ("payload.mass", 1.0),
];
/// Beams at 1 % of their mass (Table 1: 6.50 kg and 1.89 kg).
const LIGHT_BEAMS: &[(&str, f64)] = &[("link1.mass", 0.065), ("link2.mass", 0.0189)];

/// The cases, reference first. Damping (ζ = 0.001, 0.01) applies to the frequency
/// responses of every case and is studied on the reference (poles and zeros are quoted
/// undamped, as in the paper's data sheets).
pub const CASES: &[CaseDef] = &[
    case(
        "reference",
        "fictitious joints, 2 springs per link, θ2 = 0° (paper's reference)",
        2,
        0.0,
        &[],
    ),
    case("theta45", "configuration θ2 = 45°", 2, 45.0, &[]),
    case("theta90", "configuration θ2 = 90°", 2, 90.0, &[]),
    case("springs1", "1 spring per link", 1, 0.0, &[]),
    case("springs3", "3 springs per link", 3, 0.0, &[]),
    case(
        "no_rotors",
        "rotor inertias → 0 (joint1/2.motor_inertia = 0)",
        2,
        0.0,
        NO_ROTORS,
    ),
    case(
        "elbow_1kg",
        "elbow mass → 1 kg",
        2,
        0.0,
        &[("elbow.mass", 1.0)],
    ),
    case(
        "payload_1kg",
        "payload (tip) mass → 1 kg",
        2,
        0.0,
        &[("payload.mass", 1.0)],
    ),
    case(
        "masses_1kg",
        "elbow and payload masses → 1 kg",
        2,
        0.0,
        MASSES_1KG,
    ),
    case(
        "naked",
        "\"naked\" arm: rotors → 0 and local masses → 1 kg",
        2,
        0.0,
        NAKED,
    ),
    case(
        "light_beams",
        "beams at 1 % of their mass (massless-spring check, §4)",
        2,
        0.0,
        LIGHT_BEAMS,
    ),
    CaseDef {
        joints: modelgen::JointModel::Flexible,
        ..case(
            "joint_stiffness",
            "in-joint stiffness nominal (Table 1 gear and torquemeter in series) instead of infinite",
            2,
            0.0,
            &[],
        )
    },
    CaseDef {
        technique: "assumed_modes",
        ..case(
            "assumed_modes",
            "assumed cantilever-free modes, 2 per link",
            2,
            0.0,
            &[],
        )
    },
    CaseDef {
        technique: "assumed_modes_rough",
        ..case(
            "assumed_modes_rough",
            "assumed cantilever-free modes, 2 per link, the paper's rough skeleton",
            2,
            0.0,
            &[],
        )
    },
    CaseDef {
        technique: "polynomial",
        ..case(
            "polynomial",
            "polynomial superelements reduced to 12th order (modal truncation)",
            2,
            0.0,
            &[],
        )
    },
    CaseDef {
        technique: "polynomial",
        ..case(
            "polynomial_full",
            "polynomial superelements, the full 18th-order model",
            4,
            0.0,
            &[],
        )
    },
    CaseDef {
        technique: "assumed_modes",
        ..case(
            "naked_assumed_modes",
            "\"naked\" arm with assumed modes",
            2,
            0.0,
            NAKED,
        )
    },
    CaseDef {
        technique: "assumed_modes_rough",
        ..case(
            "naked_assumed_modes_rough",
            "\"naked\" arm with assumed modes, the paper's rough skeleton",
            2,
            0.0,
            NAKED,
        )
    },
    CaseDef {
        technique: "polynomial",
        ..case(
            "naked_polynomial",
            "\"naked\" arm with polynomial shapes, 12th order (truncated on the nominal arm's modes)",
            2,
            0.0,
            NAKED,
        )
    },
    CaseDef {
        technique: "polynomial",
        ..case(
            "naked_polynomial_full",
            "\"naked\" arm with polynomial shapes, the full 18th-order model",
            4,
            0.0,
            NAKED,
        )
    },
];

/// The results of one available case.
#[derive(Debug, Clone)]
pub struct CaseResult {
    /// Its definition.
    pub def: CaseDef,
    /// The model.
    pub model: ArmModel,
    /// The data sheet (undamped poles and zeros).
    pub sheet: Report,
    /// The common modal basis (normalised, §3.3).
    pub basis: ModalBasis,
    /// Every transfer function in modal form (ζ = 0; damping is applied when evaluating).
    pub tfs: BTreeMap<&'static str, ModalTf>,
}

impl CaseResult {
    fn tf(&self, tf: Tf) -> &ModalTf {
        // Every Tf is computed in `compute`.
        &self.tfs[tf.name()]
    }

    fn free(&self) -> &[Quoted] {
        &self.sheet.free_modes.quoted
    }

    fn zeros(&self, tf: Tf) -> &[Quoted] {
        &self.tf(tf).zeros.quoted
    }
}

/// The overrides of a case on top of the study's `sets`: the case's own values win (they
/// are what the case varies).
fn case_sets(sets: &[(String, f64)], def: &CaseDef) -> Vec<(String, f64)> {
    let mut out: Vec<(String, f64)> = sets
        .iter()
        .filter(|(n, _)| !def.sets.iter().any(|(m, _)| m == n))
        .cloned()
        .collect();
    out.extend(def.sets.iter().map(|(n, v)| (n.to_string(), *v)));
    out
}

fn compute(
    src: &Source,
    sets: &[(String, f64)],
    def: &CaseDef,
    build: fn(usize) -> modelgen::Technique,
) -> Result<CaseResult, Error> {
    let tol = Tolerances::default();
    let req = ModelRequest {
        technique: build(def.per_link),
        joints: def.joints,
        theta2_deg: Some(def.theta2_deg),
        sets: case_sets(sets, def),
    };
    let model = src.model(&req)?;
    let n = model.system.mass.nrows();
    let sheet = model
        .system
        .datasheet(Dyn(n - 1), Dyn(n - 2), &tol)?
        .report(&model.technique, model.per_link, model.theta2_deg, n);
    let basis = modal_basis(&model.system, &tol)?.normalised()?;
    let mut tfs = BTreeMap::new();
    for tf in Tf::ALL {
        tfs.insert(tf.name(), model.transfer(tf, 0.0, &tol)?);
    }
    Ok(CaseResult {
        def: *def,
        model,
        sheet,
        basis,
        tfs,
    })
}

/// What `study` produces: the report and the figures.
#[derive(Debug, Clone)]
pub struct StudyOutput {
    /// `report.md`.
    pub report: String,
    /// SVG figures: (file name, SVG text).
    pub figures: Vec<(String, String)>,
    /// The claims as checked.
    pub claims: Vec<Claim>,
}

impl StudyOutput {
    /// Every file to write: `report.md` and the figures.
    pub fn files(&self) -> impl Iterator<Item = (&str, &str)> {
        std::iter::once(("report.md", self.report.as_str()))
            .chain(self.figures.iter().map(|(n, t)| (n.as_str(), t.as_str())))
    }
}

/// Whether the model agrees with a claim of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Every part of the criterion holds.
    Agrees,
    /// Some parts hold.
    Partly,
    /// The criterion fails.
    Disagrees,
    /// Needs a technique or feature that does not exist yet.
    NotAvailable,
}

impl Verdict {
    /// As printed in the report.
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::Partly => "partly",
            Verdict::Disagrees => "does not agree",
            Verdict::NotAvailable => "not available yet",
        }
    }

    fn of(parts: &[bool]) -> Verdict {
        match parts.iter().filter(|&&b| b).count() {
            n if n == parts.len() => Verdict::Agrees,
            0 => Verdict::Disagrees,
            _ => Verdict::Partly,
        }
    }
}

/// One claim of the paper, its measurable criterion, the numbers, the verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// Where in the paper.
    pub section: &'static str,
    /// The claim, in the paper's words (abridged).
    pub claim: &'static str,
    /// The criterion applied.
    pub criterion: String,
    /// The numbers.
    pub measured: String,
    /// The verdict.
    pub verdict: Verdict,
}

/// Damping ratios of the study.
pub const DAMPINGS: [f64; 2] = [0.001, 0.01];
/// A dipole is visible when its background-removed swing is at least this, dB.
pub const VISIBLE_DB: f64 = 6.0;
/// A dipole has (almost completely) disappeared below this swing, dB.
pub const GONE_DB: f64 = 3.0;
/// "Almost the same" / "does not change much": relative changes below this.
pub const SMALL: f64 = 0.05;
/// "Almost the same" (one spring against two): relative changes below this. The paper calls
/// its own one-spring first mode, 8.90 against 8.47 rad/s (+5.1 %), "almost the same".
pub const CLOSE: f64 = 0.10;

fn pct(x: f64) -> String {
    format!("{:+.1} %", 100.0 * x)
}

/// A size (a positive relative change or threshold) as `5.0 %`.
fn mag(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

fn list(q: &[Quoted]) -> String {
    if q.is_empty() {
        return "—".into();
    }
    q.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

fn imaginary(q: &[Quoted]) -> Vec<f64> {
    q.iter()
        .filter(|x| x.kind() == "imaginary")
        .map(|x| x.modulus())
        .collect()
}

/// Right-half-plane zeros: one per real pair, two per complex quadruple.
fn rhp_zeros(q: &[Quoted]) -> usize {
    q.iter()
        .map(|x| match x {
            Quoted::Imaginary(_) => 0,
            Quoted::Real(_) => 1,
            Quoted::Complex(..) => 2,
        })
        .sum()
}

/// One colocated dipole: its zero and pole and its measured size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dipole {
    /// Zero, rad/s.
    pub zero: f64,
    /// Pole, rad/s.
    pub pole: f64,
    /// Relative residue `rₖ / r_rigid` (≈ 2 (ω_p − ω_z)/ω_p for an isolated dipole).
    pub rho: f64,
    /// Background-removed swing `20 log10(max/min)` of `|H(jω)| ω²` over the dipole's window
    /// at each damping of [`DAMPINGS`], dB.
    pub swing_db: [f64; 2],
    /// Frequency of the maximum of `|H| ω²` in the window at each damping, rad/s.
    pub peak: [f64; 2],
    /// Frequency of the minimum, rad/s.
    pub notch: [f64; 2],
}

/// The dipoles of a colocated transfer (imaginary zeros interlaced with the poles), measured
/// on its frequency response: in the window from `√(p_{k−1} z_k)` to `√(p_k z_{k+1})` the
/// rigid-body background `1/ω²` is removed (`|H| ω²`) and the swing between the highest and
/// lowest value is read on a fine log grid (plus the exact pole and zero frequencies).
pub fn dipoles(tf: &ModalTf) -> Vec<Dipole> {
    let z = imaginary(&tf.zeros.quoted);
    let p = tf.poles();
    let n = z.len().min(p.len());
    let rigid = tf.rigid_residue();
    let mut out = Vec::new();
    for k in 0..n {
        let lo = if k == 0 {
            z[0] / 2.0
        } else {
            (p[k - 1] * z[k]).sqrt()
        };
        let hi = if k + 1 < z.len() {
            (p[k] * z[k + 1]).sqrt()
        } else {
            2.0 * p[k]
        };
        let mut swing = [0.0; 2];
        let mut peak = [0.0; 2];
        let mut notch = [0.0; 2];
        for (d, &zeta) in DAMPINGS.iter().enumerate() {
            let mut t = tf.clone();
            t.zeta = zeta;
            let npts = 6000;
            let mut ws: Vec<f64> = (0..=npts)
                .map(|i| lo * (hi / lo).powf(i as f64 / npts as f64))
                .collect();
            ws.extend([z[k], p[k]]);
            let (mut best, mut worst) = ((f64::NEG_INFINITY, 0.0), (f64::INFINITY, 0.0));
            for w in ws {
                let v = t.at(w).norm() * w * w;
                if v > best.0 {
                    best = (v, w);
                }
                if v < worst.0 {
                    worst = (v, w);
                }
            }
            swing[d] = 20.0 * (best.0 / worst.0).log10();
            peak[d] = best.1;
            notch[d] = worst.1;
        }
        out.push(Dipole {
            zero: z[k],
            pole: p[k],
            rho: tf.flexible_residues().get(k).copied().unwrap_or(0.0) / rigid,
            swing_db: swing,
            peak,
            notch,
        });
    }
    out
}

/// The fraction of each flexible mode's strain energy stored in each link's springs
/// (coordinates named `<link>.…`), from the mass-normalised shapes: `φ_Lᵀ K_LL φ_L / φᵀKφ`.
pub fn strain_energy_by_link(model: &ArmModel, basis: &ModalBasis) -> Vec<(String, Vec<f64>)> {
    let k = &model.system.stiffness;
    let mut links: Vec<String> = Vec::new();
    for c in &model.coordinates {
        if let Some((l, _)) = c.split_once('.') {
            if !links.iter().any(|x| x == l) {
                links.push(l.to_string());
            }
        }
    }
    links
        .into_iter()
        .map(|l| {
            let idx: Vec<usize> = model
                .coordinates
                .iter()
                .enumerate()
                .filter(|(_, c)| c.split_once('.').is_some_and(|(x, _)| x == l))
                .map(|(i, _)| i)
                .collect();
            let fr = (basis.rigid..basis.omega.len())
                .map(|m| {
                    let phi = basis.shapes.column(m);
                    let total = phi.dot(&(k * phi));
                    let mut part = 0.0;
                    for &i in &idx {
                        for &j in &idx {
                            part += phi[i] * k[(i, j)] * phi[j];
                        }
                    }
                    part / total
                })
                .collect();
            (l, fr)
        })
        .collect()
}

/// Peak magnitude error (dB) of a plain log grid of `per_decade` points against the exact
/// peak at each pole, and the largest phase step between its neighbours (degrees).
fn resolution_errors(tf: &ModalTf, zeta: f64, per_decade: usize) -> (f64, f64) {
    let mut t = tf.clone();
    t.zeta = zeta;
    let (lo, hi) = (1.0f64, 1000.0f64);
    let n = 3 * per_decade;
    let ws: Vec<f64> = (0..=n)
        .map(|i| lo * (hi / lo).powf(i as f64 / n as f64))
        .collect();
    let mags: Vec<f64> = ws.iter().map(|&w| t.at(w).norm()).collect();
    let mut worst_db = 0.0f64;
    for &p in t.poles() {
        if p < lo || p > hi {
            continue;
        }
        // The exact peak is at the pole within O(ζ²); the grid's reading is its largest
        // value within ±5 % of the pole.
        let exact = t
            .at(p)
            .norm()
            .max(t.at(p * (1.0 - zeta * zeta).sqrt()).norm());
        let read = ws
            .iter()
            .zip(&mags)
            .filter(|(w, _)| (**w / p - 1.0).abs() <= 0.05)
            .map(|(_, m)| *m)
            .fold(0.0f64, f64::max);
        if read > 0.0 {
            worst_db = worst_db.max(20.0 * (exact / read).log10());
        }
    }
    let phases: Vec<f64> = ws.iter().map(|&w| t.at(w).arg().to_degrees()).collect();
    let step = phases
        .windows(2)
        .map(|w| {
            let mut d = (w[1] - w[0]) % 360.0;
            if d > 180.0 {
                d -= 360.0;
            } else if d <= -180.0 {
                d += 360.0;
            }
            d.abs()
        })
        .fold(0.0f64, f64::max);
    (worst_db, step)
}

/// Runs the study; `progress` gets a report per step, its note the line [`run`] gives.
pub fn run_with(
    src: &Source,
    sets: &[(String, f64)],
    progress: &mut dyn FnMut(&crate::Progress),
) -> Result<StudyOutput, Error> {
    // One report per line of `run`: a line per case, the converged solution, the figures,
    // the claims and the end.
    let total = CASES.len() + 4;
    let mut done = 0;
    run(src, sets, &mut |line: &str| {
        done = (done + 1).min(total);
        progress(&crate::Progress {
            done,
            total,
            note: line.to_string(),
        });
    })
}

/// `Err` naming the spec unless the arm has two joints: the study is the SECAFLEX paper's
/// (its cases set θ2, the elbow and the payload).
pub fn check_arm(src: &Source) -> Result<(), Error> {
    let joints = src.arm()?.joints.len();
    if joints == 2 {
        return Ok(());
    }
    Err(Error::Request(format!(
        "{}: the study is the SECAFLEX paper's, defined for 2-joint arms; this arm has {joints} (datasheet, bode, locus, convergence and compare take any arm)",
        src.spec_name()
    )))
}

/// Runs the study on `src` with the parameter overrides `sets` (SI) applied to every case
/// (a case's own overrides take precedence; the configuration angle is the cases' own);
/// `progress` gets one line per case.
pub fn run(
    src: &Source,
    sets: &[(String, f64)],
    progress: &mut dyn FnMut(&str),
) -> Result<StudyOutput, Error> {
    if sets.iter().any(|(n, _)| n == "theta2") {
        return Err(Error::Request(
            "parameter theta2: the study sets the configuration angle of each case itself".into(),
        ));
    }
    check_arm(src)?;
    let t0 = std::time::Instant::now();
    let mut results: Vec<CaseResult> = Vec::new();
    let mut missing: Vec<(CaseDef, String)> = Vec::new();
    let total = CASES.len();
    for (i, def) in CASES.iter().enumerate() {
        let tech = TECHNIQUES.iter().find(|t| t.name == def.technique);
        let why = match (tech.and_then(|t| t.build), def.needs) {
            (_, Some(need)) => Some(format!("needs {need}")),
            (None, _) => Some(format!("needs the {} technique", def.technique)),
            (Some(_), None) => None,
        };
        if let Some(why) = why {
            progress(&format!(
                "[{:>2}/{total}] {:<20} not available yet ({why})",
                i + 1,
                def.id
            ));
            missing.push((*def, why));
            continue;
        }
        let build = tech.and_then(|t| t.build).unwrap_or(fictitious);
        let r = compute(src, sets, def, build)?;
        progress(&format!(
            "[{:>2}/{total}] {:<20} {} DOF, free modes {}",
            i + 1,
            def.id,
            r.model.system.mass.nrows(),
            list(r.free())
        ));
        results.push(r);
    }
    let cases = Cases::new(&results)?;
    let converged = converged_modes(src, sets)?;
    progress(&format!(
        "converged beam solution ({CONVERGED_SPRINGS} springs per link, free modes only): {}",
        converged
            .iter()
            .take(4)
            .map(|w| format!("±{w:.2}j"))
            .collect::<Vec<_>>()
            .join(" ")
    ));

    let (figures, loc) = figures(src, sets, &cases, progress)?;

    progress("claims");
    let claims = claims(&results, &loc, &converged)?;
    let spec = src.spec_name();
    let run = RunInfo {
        spec: &spec,
        sets,
        seconds: t0.elapsed().as_secs_f64(),
    };
    let report = report_md(&run, &results, &missing, &claims, &loc, &figures);
    progress(&format!("done in {:.2} s", t0.elapsed().as_secs_f64()));
    Ok(StudyOutput {
        report,
        figures,
        claims,
    })
}

/// The study's figures (name, SVG) and the θ2 locus of ne1 (Figure A.7) they include.
fn figures(
    src: &Source,
    sets: &[(String, f64)],
    cases: &Cases,
    progress: &mut dyn FnMut(&str),
) -> Result<(Vec<(String, String)>, Locus), Error> {
    let reference = cases.reference;
    progress("figures: A.5 (nj22), A.6 (ne2), A.7 (ne1 locus), comparisons");
    let mut figures = Vec::new();
    let bode_fig = |curves: Vec<(String, ModalTf)>, title: &str| -> Result<String, Error> {
        let refs: Vec<&ModalTf> = curves.iter().map(|(_, t)| t).collect();
        let o = BodeOptions::covering(&refs);
        bode_svg(&bode(curves, &o), title)
    };
    let damped = |r: &CaseResult, tf: Tf, zeta: f64| {
        let mut t = r.tf(tf).clone();
        t.zeta = zeta;
        (format!("{}, ζ = {zeta}", r.model.label()), t)
    };
    figures.push((
        "fig_a5_nj22_bode.svg".to_string(),
        bode_fig(
            vec![damped(reference, Tf::Nj22, 0.001)],
            "Figure A.5: colocated θ2/Γ2 = nj22/Δ, reference case, ζ = 0.001",
        )?,
    ));
    figures.push((
        "fig_a6_ne2_bode.svg".to_string(),
        bode_fig(
            vec![damped(reference, Tf::Ne2, 0.001)],
            "Figure A.6: non-colocated ω/Γ2 = ne2/Δ, reference case, ζ = 0.001",
        )?,
    ));
    let req = ModelRequest {
        technique: fictitious(2),
        joints: modelgen::JointModel::Rigid,
        theta2_deg: None,
        sets: sets.to_vec(),
    };
    let loc = locus(src, &req, Tf::Ne1, 0.0, 90.0, 91)?;
    figures.push((
        "fig_a7_ne1_locus.svg".to_string(),
        locus_svg(
            &loc.points,
            loc.default_radius,
            "Figure A.7: lowest poles (×) and zeros (○) of ne1, θ2 = 0° → 90°",
        )?,
    ));
    figures.push((
        "fig_damping_nj22.svg".to_string(),
        bode_fig(
            vec![
                damped(reference, Tf::Nj22, 0.001),
                damped(reference, Tf::Nj22, 0.01),
            ],
            "Damping: nj22/Δ at ζ = 0.001 and 0.01",
        )?,
    ));
    figures.push((
        "fig_damping_nj11.svg".to_string(),
        bode_fig(
            vec![
                damped(reference, Tf::Nj11, 0.001),
                damped(reference, Tf::Nj11, 0.01),
            ],
            "Damping: nj11/Δ at ζ = 0.001 and 0.01",
        )?,
    ));
    figures.push((
        "fig_springs_ne1.svg".to_string(),
        bode_fig(
            [cases.springs1, cases.reference, cases.springs3]
                .into_iter()
                .map(|r| damped(r, Tf::Ne1, 0.001))
                .collect(),
            "Springs per link 1, 2, 3: ne1/Δ, ζ = 0.001",
        )?,
    ));
    figures.push((
        "fig_theta2_ne1.svg".to_string(),
        bode_fig(
            [cases.reference, cases.theta45, cases.theta90]
                .into_iter()
                .map(|r| damped(r, Tf::Ne1, 0.001))
                .collect(),
            "Configuration θ2 = 0°, 45°, 90°: ne1/Δ, ζ = 0.001",
        )?,
    ));
    figures.push((
        "fig_rotors_nj11.svg".to_string(),
        bode_fig(
            vec![damped(reference, Tf::Nj11, 0.001), {
                let (_, t) = damped(cases.no_rotors, Tf::Nj11, 0.001);
                ("rotor inertias 0, ζ = 0.001".to_string(), t)
            }],
            "Rotor inertias nominal vs 0: nj11/Δ, ζ = 0.001",
        )?,
    ));
    figures.push((
        "fig_locked_nj11.svg".to_string(),
        bode_fig(
            vec![damped(reference, Tf::Nj11, 0.001), {
                let (_, t) = damped(reference, Tf::Nj11Locked2, 0.001);
                ("joint 2 locked, ζ = 0.001".to_string(), t)
            }],
            "Joint locking: θ1/Γ1 free and with joint 2 locked, ζ = 0.001",
        )?,
    ));
    Ok((figures, loc))
}

/// Springs per link of the converged beam solution (README: 64 is converged to 0.01 %).
pub const CONVERGED_SPRINGS: usize = 64;

/// The flexible free modes (rad/s, ascending) of the converged beam solution at θ2 = 0°:
/// fictitious joints with [`CONVERGED_SPRINGS`] per link, evaluated at runtime on the spec of
/// `src` (the generated models' spec for [`Source::Generated`]) with the overrides `sets`.
pub fn converged_modes(src: &Source, sets: &[(String, f64)]) -> Result<Vec<f64>, Error> {
    let spec;
    let src = match src {
        Source::Generated => {
            spec = Source::Spec(Box::new(crate::default_arm()?));
            &spec
        }
        Source::Spec(_) => src,
    };
    let mut req = ModelRequest::fictitious(CONVERGED_SPRINGS).theta2(0.0);
    req.sets = sets.to_vec();
    let m = src.model(&req)?;
    let modes =
        crate::analysis::free_modes(&m.system.mass, &m.system.stiffness, &Tolerances::default())?;
    Ok(crate::analysis::transfer::frequencies(&modes)[modes.rigid..].to_vec())
}

/// The cases the claims and figures read: one field per [`CASES`] row, named by its id
/// (`joint_stiffness` is only reported, not judged).
macro_rules! cases {
    ($($id:ident),* $(,)?) => {
        struct Cases<'a> {
            $($id: &'a CaseResult,)*
        }

        impl<'a> Cases<'a> {
            /// Each case of `results` by its id; an error names the first one missing.
            fn new(results: &'a [CaseResult]) -> Result<Self, Error> {
                let get = |id: &str| -> Result<&'a CaseResult, Error> {
                    results
                        .iter()
                        .find(|r| r.def.id == id)
                        .ok_or_else(|| Error::Request(format!("study: case {id} missing")))
                };
                Ok(Cases {
                    $($id: get(stringify!($id))?,)*
                })
            }
        }
    };
}

cases!(
    reference,
    theta45,
    theta90,
    springs1,
    springs3,
    no_rotors,
    elbow_1kg,
    payload_1kg,
    masses_1kg,
    naked,
    light_beams,
    assumed_modes,
    assumed_modes_rough,
    polynomial,
    polynomial_full,
    naked_assumed_modes,
    naked_assumed_modes_rough,
    naked_polynomial,
    naked_polynomial_full,
);

/// What every claim is checked on: the cases, the θ2 locus of ne1, the converged beam
/// solution's free modes and the reference's colocated dipoles.
struct Evidence<'a> {
    cases: Cases<'a>,
    loc: &'a Locus,
    converged: &'a [f64],
    /// Dipoles of nj11 on the reference.
    d11: Vec<Dipole>,
    /// Dipoles of nj22 on the reference.
    d22: Vec<Dipole>,
}

/// The `k`-th free mode of `r`, rad/s (NaN when it has fewer).
fn free(r: &CaseResult, k: usize) -> f64 {
    r.free().get(k).map_or(f64::NAN, |q| q.modulus())
}

/// The largest relative difference of the 2 lowest free modes of `a` against `b` (∞ when one
/// is missing).
fn low2(a: &CaseResult, b: &CaseResult) -> f64 {
    (0..2)
        .map(|k| rel(free(a, k), free(b, k)).abs())
        .fold(
            0.0f64,
            |w, x| if x.is_nan() { f64::INFINITY } else { w.max(x) },
        )
}

/// Every claim of §3.5 and §4, in the report's order.
const CLAIMS: &[fn(&Evidence) -> Claim] = &[
    colocated_interlacing,
    ne2_non_minimum_phase,
    residues_nj22_nj11,
    joint_locking,
    locked2_no_imaginary_zero,
    locked1_exotic_zeros,
    assumed_modes_lower,
    polynomial_close,
    damping_small_change,
    damping_regularises,
    small_dipoles_disappear,
    one_spring_enough,
    inverted_dipole,
    three_springs_add_dipoles,
    configuration_moves_zeros,
    ne1_zero_turns_real,
    rotors_change_modes,
    rotors_keep_colocated_zero,
    local_masses,
    naked_arm,
    visible_from_elbow,
    techniques_equivalent,
    massless_springs,
    two_modes_sufficient,
    configuration_phase,
];

/// Checks every claim of §3.5 and §4 on the computed cases; `converged` is the converged beam
/// solution's free modes ([`converged_modes`]).
pub fn claims(results: &[CaseResult], loc: &Locus, converged: &[f64]) -> Result<Vec<Claim>, Error> {
    let cases = Cases::new(results)?;
    let e = Evidence {
        d11: dipoles(cases.reference.tf(Tf::Nj11)),
        d22: dipoles(cases.reference.tf(Tf::Nj22)),
        cases,
        loc,
        converged,
    };
    Ok(CLAIMS.iter().map(|claim| claim(&e)).collect())
}

/// §3.5.2: the colocated transfers alternate imaginary zeros and poles.
fn colocated_interlacing(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let mut parts = Vec::new();
    let mut m = String::new();
    for tf in [Tf::Nj22, Tf::Nj11] {
        let z = r0.zeros(tf);
        let p = r0.tf(tf).poles();
        let all_imag = z.iter().all(|q| q.kind() == "imaginary");
        let inter = z.len() == p.len()
            && z.iter()
                .zip(p)
                .enumerate()
                .all(|(k, (zk, pk))| zk.modulus() < *pk && (k == 0 || p[k - 1] < zk.modulus()));
        parts.push(all_imag && inter);
        let _ = write!(
            m,
            "{}: zeros {} / poles {}; ",
            tf.name(),
            list(z),
            p.iter()
                .map(|w| format!("±{w:.2}j"))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    Claim {
        section: "§3.5.2",
        claim: "the colocated nj22/Δ alternates pairs of imaginary zeros and pairs of imaginary poles (dipoles)",
        criterion: "all zeros of nj22 (and nj11) imaginary and z1 < p1 < z2 < p2 < …".into(),
        measured: m.trim_end_matches("; ").to_string(),
        verdict: Verdict::of(&parts),
    }
}

/// §3.5.2: ne2 has right-half-plane zeros.
fn ne2_non_minimum_phase(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let z = r0.zeros(Tf::Ne2);
    let n = rhp_zeros(z);
    Claim {
        section: "§3.5.2",
        claim: "the non-colocated ne2/Δ includes non-minimum-phase zeros",
        criterion: "at least one right-half-plane zero of ne2".into(),
        measured: format!("ne2 zeros {}: {n} in the right half plane", list(z)),
        verdict: Verdict::of(&[n > 0]),
    }
}

/// §3.5.2: the residues of nj22 decrease slower than those of nj11.
fn residues_nj22_nj11(e: &Evidence) -> Claim {
    let d11 = &e.d11;
    let d22 = &e.d22;
    let rho = |d: &[Dipole]| {
        d.iter()
            .map(|x| format!("{:.3}", x.rho))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let slower = d22.iter().zip(d11).skip(1).all(|(a, b)| a.rho > b.rho);
    let only_first = d11.len() > 1 && d11.iter().skip(1).all(|x| x.rho * 10.0 <= d11[0].rho);
    Claim {
        section: "§3.5.2",
        claim: "the residues of the higher-frequency dipoles decrease slower for nj22 than for nj11, for which only the first dipole has a significant residue",
        criterion: "relative residue ρ_k = r_k / r_rigid: ρ_k(nj22) > ρ_k(nj11) for k ≥ 2, and ρ_k(nj11) ≤ ρ_1(nj11)/10 for k ≥ 2".into(),
        measured: format!("ρ(nj22) = {}; ρ(nj11) = {}", rho(d22), rho(d11)),
        verdict: Verdict::of(&[slower, only_first]),
    }
}

/// §3.5.2: locking a joint lowers the frequencies and raises the residues.
fn joint_locking(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let mut parts = Vec::new();
    let mut m = String::new();
    for (free_tf, locked_tf) in [(Tf::Nj11, Tf::Nj11Locked2), (Tf::Nj22, Tf::Nj22Locked1)] {
        let (f, l) = (r0.tf(free_tf), r0.tf(locked_tf));
        let pf = f.poles();
        let pl = l.poles();
        let lower_p = pl.iter().zip(pf).filter(|(a, b)| a < b).count();
        let zf = imaginary(r0.zeros(free_tf));
        let zl = imaginary(r0.zeros(locked_tf));
        let lower_z = zl.iter().zip(&zf).filter(|(a, b)| a < b).count();
        let (df, dl) = (dipoles(f), dipoles(l));
        let more_rho = dl.iter().zip(&df).filter(|(a, b)| a.rho > b.rho).count();
        let nd = dl.len().min(df.len());
        parts.push(lower_p == pl.len().min(pf.len()));
        parts.push(lower_z == zl.len().min(zf.len()));
        parts.push(more_rho == nd);
        let _ = write!(
            m,
            "{} vs {}: {lower_p}/{} poles lower, {lower_z}/{} zeros lower, {more_rho}/{nd} residues larger (ρ {} vs {}); ",
            locked_tf.name(),
            free_tf.name(),
            pl.len().min(pf.len()),
            zl.len().min(zf.len()),
            dl.iter().map(|x| format!("{:.3}", x.rho)).collect::<Vec<_>>().join(", "),
            df.iter().map(|x| format!("{:.3}", x.rho)).collect::<Vec<_>>().join(", "),
        );
    }
    Claim {
        section: "§3.5.2",
        claim: "joint locking: a general decrease of the frequencies and an increase of the residues of each dipole",
        criterion: "for θ1/Γ1 (joint 2 locked) and θ2/Γ2 (joint 1 locked): every k-th pole and imaginary zero below the free one, every relative residue ρ_k above".into(),
        measured: m.trim_end_matches("; ").to_string(),
        verdict: Verdict::of(&parts),
    }
}

/// §3.5.2: with joint 2 locked, ω/Γ1 has no imaginary zero.
fn locked2_no_imaginary_zero(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let z = r0.zeros(Tf::Ne1Locked2);
    let ni = imaginary(z).len();
    Claim {
        section: "§3.5.2",
        claim: "joint 2 locked (one arm twice as long): ω/Γ1 has no imaginary zeros at all",
        criterion: "no imaginary zero of ω/Γ1 with joint 2 locked".into(),
        measured: format!("zeros {}", list(z)),
        verdict: Verdict::of(&[ni == 0]),
    }
}

/// §3.5.2: with joint 1 locked, ω/Γ2 has imaginary and right-half-plane zeros.
fn locked1_exotic_zeros(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let z = r0.zeros(Tf::Ne2Locked1);
    let (ni, nr) = (imaginary(z).len(), rhp_zeros(z));
    Claim {
        section: "§3.5.2",
        claim: "joint 1 locked (arm on a flexible mount): ω/Γ2 still has exotic sequences of imaginary and non-minimum-phase zeros",
        criterion: "ω/Γ2 with joint 1 locked has both imaginary and right-half-plane zeros".into(),
        measured: format!("zeros {}: {ni} imaginary pairs, {nr} right-half-plane", list(z)),
        verdict: Verdict::of(&[ni > 0, nr > 0]),
    }
}

/// §3.5.3: the assumed modes (rough skeleton) resemble the reference, generally lower.
fn assumed_modes_lower(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    // The paper's implementation ignores the yokes (§3.5.3): the rough skeleton.
    let r = e.cases.assumed_modes_rough;
    let sets = [
        ("free modes", r0.free().to_vec(), r.free().to_vec()),
        (
            "nj11",
            r0.zeros(Tf::Nj11).to_vec(),
            r.zeros(Tf::Nj11).to_vec(),
        ),
        (
            "nj22",
            r0.zeros(Tf::Nj22).to_vec(),
            r.zeros(Tf::Nj22).to_vec(),
        ),
    ];
    let (mut lower, mut total, mut worst, mut same_type) = (0, 0, 0.0f64, true);
    let mut m = String::new();
    for (name, a, b) in &sets {
        let d: Vec<f64> = b
            .iter()
            .zip(a)
            .take(4)
            .map(|(x, y)| x.modulus() / y.modulus() - 1.0)
            .collect();
        lower += d.iter().filter(|x| **x < 0.0).count();
        total += d.len();
        worst = d.iter().fold(worst, |w, x| w.max(x.abs()));
        same_type &= b.iter().zip(a).take(4).all(|(x, y)| x.kind() == y.kind());
        let _ = write!(
            m,
            "{name} {} ({}); ",
            list(&b[..b.len().min(4)]),
            d.iter().map(|x| pct(*x)).collect::<Vec<_>>().join(", ")
        );
    }
    Claim {
        section: "§3.5.3",
        claim: "assumed cantilever-free modes resemble the reference with generally lower frequencies (the rough skeleton, yokes ignored)",
        criterion: "rough skeleton, 2 modes per link, against the reference: at least 3/4 of the lowest four free modes, nj11 and nj22 zeros lower; each within 20 % and of the same type (resembles: a loose bar of ours)".into(),
        measured: format!("{}{lower}/{total} lower, worst |Δ| {:.1} %", m, 100.0 * worst),
        verdict: Verdict::of(&[4 * lower >= 3 * total, worst < 0.2 && same_type]),
    }
}

/// §3.5.3: the 12th-order polynomial shapes differ very slightly from the fictitious joints.
fn polynomial_close(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let converged = e.converged;
    let p12 = e.cases.polynomial;
    let p18 = e.cases.polynomial_full;
    let mut worst_low = 0.0f64;
    let mut m = String::new();
    for (name, a, b) in [
        ("free modes", r0.free(), p12.free()),
        ("nj11", r0.zeros(Tf::Nj11), p12.zeros(Tf::Nj11)),
        ("nj22", r0.zeros(Tf::Nj22), p12.zeros(Tf::Nj22)),
    ] {
        let d: Vec<f64> = (0..4)
            .map(|k| match (b.get(k), a.get(k)) {
                (Some(x), Some(y)) if x.kind() == y.kind() => rel(x.modulus(), y.modulus()),
                _ => f64::INFINITY,
            })
            .collect();
        worst_low = d.iter().take(2).fold(worst_low, |w, x| w.max(x.abs()));
        let _ = write!(
            m,
            "{name} {} ({}); ",
            list(&b[..b.len().min(4)]),
            d.iter().map(|x| pct(*x)).collect::<Vec<_>>().join(", ")
        );
    }
    let conv = |k: usize| converged.get(k).copied().unwrap_or(f64::NAN);
    let d18: Vec<String> = (2..4)
        .map(|k| {
            format!(
                "mode {}: converged {}, 18th {}",
                k + 1,
                pct(rel(conv(k), free(r0, k))),
                pct(rel(free(p18, k), free(r0, k)))
            )
        })
        .collect();
    let d18c = (0..4)
        .map(|k| rel(free(p18, k), conv(k)).abs())
        .fold(0.0f64, f64::max);
    let count = |q: &[Quoted], kind: &str| q.iter().filter(|x| x.kind() == kind).count();
    let (z0, z12, z18) = (r0.zeros(Tf::Ne1), p12.zeros(Tf::Ne1), p18.zeros(Tf::Ne1));
    let quadruple =
        count(z0, "complex") == 0 && count(z0, "real") >= 2 && count(z12, "complex") >= 1;
    Claim {
        section: "§3.5.3",
        claim: "polynomial shapes (12th order) differ very slightly from the fictitious joints; 4 complex symmetric zeros instead of a double pair of non-minimum-phase zeros (ne1)",
        criterion: format!(
            "12th-order polynomial (modal truncation) against the 2-spring reference: the 2 lowest free modes, nj11 and nj22 zeros of the same type and within {} (modes 3–4 reported, not judged); ne1: the reference has no complex quadruple and ≥ 2 real pairs, the 12th-order model a complex quadruple",
            mag(SMALL)
        ),
        measured: format!(
            "{m}worst of the 2 lowest {}; against the reference, {}: the converged beam solution (64 springs/link) itself is that far below the 2-spring model, whose discretisation error it is (the 18th-order model is within {} of the converged one on the 4 lowest modes); ne1 reference {}, 12th {}, 18th {} ({} complex quadruple(s) in the full model's ne1)",
            mag(worst_low),
            d18.join("; "),
            mag(d18c),
            list(z0),
            list(z12),
            list(z18),
            count(z18, "complex")
        ),
        verdict: Verdict::of(&[worst_low <= SMALL, quadruple]),
    }
}

/// §3.5.4: modal damping hardly moves the peaks and notches.
fn damping_small_change(e: &Evidence) -> Claim {
    let d11 = &e.d11;
    let d22 = &e.d22;
    // Peaks and notches are only defined for the dipoles still visible at ζ = 0.01.
    let mut shift: f64 = 0.0;
    let mut counted = 0;
    for d in d11
        .iter()
        .chain(d22)
        .filter(|d| d.swing_db[1] >= VISIBLE_DB)
    {
        shift = shift.max((d.peak[1] / d.pole - 1.0).abs());
        shift = shift.max((d.notch[1] / d.zero - 1.0).abs());
        counted += 1;
    }
    Claim {
        section: "§3.5.4",
        claim: "modal damping does not change much the numerical results",
        criterion: format!(
            "poles keep |p| = ω exactly (modal damping); the peaks and notches of |H|ω² of the nj11, nj22 dipoles still visible at ζ = {} lie within {} of the undamped poles and zeros",
            DAMPINGS[1],
            mag(SMALL)
        ),
        measured: format!(
            "largest peak/notch shift {:.2} % over {counted} dipoles",
            100.0 * shift
        ),
        verdict: Verdict::of(&[counted > 0 && shift <= SMALL]),
    }
}

/// §3.5.4: damping makes the Bode plots less sensitive to the frequency grid.
fn damping_regularises(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let (e1, s1) = resolution_errors(r0.tf(Tf::Nj22), DAMPINGS[0], 100);
    let (e2, s2) = resolution_errors(r0.tf(Tf::Nj22), DAMPINGS[1], 100);
    Claim {
        section: "§3.5.4",
        claim: "damping regularises the Bode plots: phase and amplitude depend less on the frequency resolution",
        criterion: "on a plain grid of 100 points/decade (1–1000 rad/s), nj22: peak magnitude error and largest phase step between neighbours smaller at ζ = 0.01 than at 0.001".into(),
        measured: format!(
            "ζ = 0.001: peak error {e1:.1} dB, phase step {s1:.0}°; ζ = 0.01: {e2:.1} dB, {s2:.0}°"
        ),
        verdict: Verdict::of(&[e2 < e1, s2 < s1]),
    }
}

/// §3.5.4: dipoles with small residues disappear at ζ = 0.01.
fn small_dipoles_disappear(e: &Evidence) -> Claim {
    let d11 = &e.d11;
    let d22 = &e.d22;
    let mut rows = Vec::new();
    let mut gone = Vec::new();
    let mut stays = Vec::new();
    for (name, ds) in [("nj11", d11), ("nj22", d22)] {
        for (k, d) in ds.iter().enumerate() {
            rows.push(format!(
                "{name} #{} (ρ {:.3}): {:.1} → {:.1} dB",
                k + 1,
                d.rho,
                d.swing_db[0],
                d.swing_db[1]
            ));
            if d.swing_db[0] >= VISIBLE_DB && d.swing_db[1] < GONE_DB {
                gone.push(d.rho);
            } else if d.swing_db[1] >= VISIBLE_DB {
                stays.push(d.rho);
            }
        }
    }
    let max_gone = gone.iter().copied().fold(0.0f64, f64::max);
    let min_stay = stays.iter().copied().fold(f64::INFINITY, f64::min);
    Claim {
        section: "§3.5.4",
        claim: "dipoles with small residues disappear almost completely for a 0.01 relative damping",
        criterion: format!(
            "dipole swing of |H|ω² (ζ = 0.001 → 0.01): some dipole visible (≥ {VISIBLE_DB} dB) at 0.001 falls below {GONE_DB} dB at 0.01, and every such dipole has a smaller ρ than every dipole still visible"
        ),
        measured: format!("{}; {} disappear", rows.join("; "), gone.len()),
        verdict: Verdict::of(&[!gone.is_empty(), gone.is_empty() || max_gone < min_stay]),
    }
}

/// §3.5.4: one spring per link gives almost the same low modes as two.
fn one_spring_enough(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let s1 = e.cases.springs1;
    let d1 = rel(free(s1, 0), free(r0, 0));
    let d2 = rel(free(s1, 1), free(r0, 1));
    let energy = strain_energy_by_link(&r0.model, &r0.basis);
    let mut m = format!(
        "1 spring: {} vs 2 springs: {} ({}, {}); strain energy in ",
        list(&s1.free()[..2.min(s1.free().len())]),
        list(&r0.free()[..2]),
        pct(d1),
        pct(d2)
    );
    let mut related = true;
    for (l, fr) in &energy {
        let _ = write!(
            m,
            "{l}: {} ",
            fr.iter()
                .map(|x| format!("{:.0} %", 100.0 * x))
                .collect::<Vec<_>>()
                .join(" / ")
        );
    }
    for k in 0..2 {
        let dominant = energy
            .iter()
            .map(|(_, f)| f.get(k).copied().unwrap_or(0.0))
            .fold(0.0f64, f64::max);
        related &= dominant >= 0.8;
    }
    Claim {
        section: "§3.5.4",
        claim: "one mode per link gives almost the same low-frequency modes as two, the global modes being clearly related to each link",
        criterion: format!(
            "the 2 free modes with 1 spring/link within {} of the 2-spring ones (\"almost the same\": the paper's own 8.90 vs 8.47 is +5.1 %); each of the 2 lowest modes keeps ≥ 80 % of its strain energy in one link",
            mag(CLOSE)
        ),
        measured: m.trim_end().to_string(),
        verdict: Verdict::of(&[d1.abs() <= CLOSE && d2.abs() <= CLOSE, related]),
    }
}

/// §3.5.4: the inverted ne1 dipole becomes regular with one spring per link.
fn inverted_dipole(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let s1 = e.cases.springs1;
    let z2 = imaginary(r0.zeros(Tf::Ne1))
        .first()
        .copied()
        .unwrap_or(f64::NAN);
    let z1 = imaginary(s1.zeros(Tf::Ne1))
        .first()
        .copied()
        .unwrap_or(f64::NAN);
    let (p2, p1) = (free(r0, 0), free(s1, 0));
    let inverted2 = z2 > p2;
    let regular1 = z1 < p1;
    let cw = |r: &CaseResult| {
        let mins = r.basis.minimal();
        let mx = mins.iter().map(|m| m.c_omega.abs()).fold(0.0f64, f64::max);
        mins.first().map_or(f64::NAN, |m| m.c_omega.abs() / mx)
    };
    let rho = |r: &CaseResult| {
        let t = r.tf(Tf::Ne1);
        t.flexible_residues().first().copied().unwrap_or(f64::NAN) / t.rigid_residue()
    };
    Claim {
        section: "§3.5.4",
        claim: "in ne1 the \"inverted\" dipole ±8.57j/±8.47j (zero above pole) becomes a \"regular\" one ±8.07j/±8.90j with one fictitious joint per link, because the related C coefficient is near zero",
        criterion: "2 springs: lowest imaginary zero of ne1 above the lowest pole; 1 spring: below it; in the normalised basis of the 2-spring model the ω-row coefficient of mode 1 is near zero: |C_ω,1| < 0.1 × max_k |C_ω,k|".into(),
        measured: format!(
            "2 springs: ±{z2:.2}j / ±{p2:.2}j; 1 spring: ±{z1:.2}j / ±{p1:.2}j; ne1 ρ₁ = {:.4} (2 springs), {:.4} (1 spring); |C_ω,1|/max_k |C_ω,k| = {:.3}, {:.3}",
            rho(r0), rho(s1), cw(r0), cw(s1)
        ),
        verdict: Verdict::of(&[inverted2, regular1, cw(r0) < 0.1]),
    }
}

/// §3.5.4: three springs per link add higher dipoles only.
fn three_springs_add_dipoles(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let s3 = e.cases.springs3;
    let mut worst: f64 = 0.0;
    let mut m = format!(
        "free modes {} → {}",
        list(&r0.free()[..2]),
        list(&s3.free()[..2.min(s3.free().len())])
    );
    for k in 0..2 {
        worst = worst.max(rel(free(s3, k), free(r0, k)).abs());
    }
    for tf in [Tf::Nj11, Tf::Nj22, Tf::Ne1, Tf::Ne2] {
        for k in 0..2 {
            let (a, b) = (s3.zeros(tf).get(k), r0.zeros(tf).get(k));
            if let (Some(a), Some(b)) = (a, b) {
                if a.kind() == b.kind() {
                    worst = worst.max(rel(a.modulus(), b.modulus()).abs());
                } else {
                    worst = f64::INFINITY;
                }
            }
        }
        let _ = write!(
            m,
            "; {} {} → {}",
            tf.name(),
            list(&r0.zeros(tf)[..2]),
            list(&s3.zeros(tf)[..2])
        );
    }
    let added = s3.free().len() as i64 - r0.free().len() as i64;
    Claim {
        section: "§3.5.4",
        claim: "three modes per link simply add higher-frequency dipoles without changing much the low-frequency properties",
        criterion: format!(
            "3 springs/link: 2 more flexible modes, all above the 2-spring ones; the 2 lowest poles and zeros of every transfer keep their type and move less than {}",
            mag(SMALL)
        ),
        measured: format!("{m}; largest change {}; {added} more modes", mag(worst)),
        verdict: Verdict::of(&[added == 2, worst <= SMALL]),
    }
}

/// §3.5.4: θ2 moves the zeros (ne1 most) more than the free modes.
fn configuration_moves_zeros(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let cases = [r0, e.cases.theta45, e.cases.theta90];
    let spread = |f: &dyn Fn(&CaseResult) -> Vec<Quoted>| -> f64 {
        let base = f(r0);
        let mut w: f64 = 0.0;
        for c in &cases[1..] {
            for (a, b) in f(c).iter().zip(&base) {
                w = w.max(if a.kind() == b.kind() {
                    rel(a.modulus(), b.modulus()).abs()
                } else {
                    1.0
                });
            }
        }
        w
    };
    let fm = spread(&|c: &CaseResult| c.free().to_vec());
    let mut zs = Vec::new();
    for tf in [Tf::Nj11, Tf::Nj22, Tf::Ne1, Tf::Ne2] {
        zs.push((tf.name(), spread(&|c: &CaseResult| c.zeros(tf).to_vec())));
    }
    let ne1 = zs.iter().find(|(n, _)| *n == "ne1").map_or(0.0, |x| x.1);
    let max_other = zs
        .iter()
        .filter(|(n, _)| *n != "ne1")
        .map(|x| x.1)
        .fold(0.0f64, f64::max);
    let m11: Vec<String> = cases
        .iter()
        .map(|c| format!("{:.1}", c.sheet.rigid_inertia[0]))
        .collect();
    Claim {
        section: "§3.5.4",
        claim: "the angular configuration changes the rigid-mode coefficients a lot but the free flexible modes little; the numerator roots change more, ne1 most",
        criterion: format!(
            "over θ2 = 0, 45, 90°: free modes move less than {}; the zeros of every transfer move more than the free modes, ne1's the most (a type change counts as 100 %); M[θ1,θ1] changes",
            mag(SMALL)
        ),
        measured: format!(
            "free modes {}; zeros: {}; M[θ1,θ1] = {} kg m²",
            mag(fm),
            zs.iter().map(|(n, x)| format!("{n} {}", mag(*x))).collect::<Vec<_>>().join(", "),
            m11.join(" / ")
        ),
        verdict: Verdict::of(&[fm <= SMALL, zs.iter().all(|x| x.1 > fm), ne1 >= max_other]),
    }
}

/// §3.5.4, Fig. A.7: the lowest ne1 zero pair turns real from 0 to 90°.
fn ne1_zero_turns_real(e: &Evidence) -> Claim {
    let loc = e.loc;
    let first = loc.zeros.first().and_then(|(_, z)| z.first().copied());
    let last = loc.zeros.last().and_then(|(_, z)| z.first().copied());
    let turn = loc.first_non_imaginary();
    Claim {
        section: "§3.5.4, Fig. A.7",
        claim: "from 0 to 90° the pair of imaginary zeros of the lowest ne1 dipole becomes real symmetric",
        criterion: "lowest ne1 zero imaginary at θ2 = 0° and real at 90° (91 configurations)".into(),
        measured: format!(
            "θ2 = 0°: {}; 90°: {}; first non-imaginary at {}",
            first.map_or("—".into(), |q| q.to_string()),
            last.map_or("—".into(), |q| q.to_string()),
            turn.map_or("never".into(), |(t, q)| format!("θ2 = {t:.0}° ({q})"))
        ),
        verdict: Verdict::of(&[
            first.is_some_and(|q| q.kind() == "imaginary"),
            last.is_some_and(|q| q.kind() == "real"),
        ]),
    }
}

/// §3.5.4, §4: the rotor inertias change the mass matrix slightly, the free modes a lot.
fn rotors_change_modes(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let nr = e.cases.no_rotors;
    let f1 = free(nr, 0) / free(r0, 0);
    let f2 = free(nr, 1) / free(r0, 1);
    let dm1 = r0.sheet.rigid_inertia[0] - nr.sheet.rigid_inertia[0];
    let dm2 = r0.sheet.rigid_inertia[1] - nr.sheet.rigid_inertia[1];
    let near = |x: f64, target: f64| (x / target - 1.0).abs() <= 0.25;
    Claim {
        section: "§3.5.4, §4",
        claim: "removing the rotor inertias changes the mass matrix slightly (15 over 132 kg m², 0.6 over 17.5) but the free modes a lot: ×3 for the first, ×2 for the second",
        criterion: "ΔM[θ1,θ1]/M and ΔM[θ2,θ2]/M below 15 %; free-mode ratios f1, f2 within ±25 % of 3 and 2".into(),
        measured: format!(
            "ΔM11 = {dm1:.2} of {:.1} ({:.1} %), ΔM22 = {dm2:.3} of {:.2} ({:.1} %); free modes {} → {}: ×{f1:.2}, ×{f2:.2}",
            r0.sheet.rigid_inertia[0],
            100.0 * dm1 / r0.sheet.rigid_inertia[0],
            r0.sheet.rigid_inertia[1],
            100.0 * dm2 / r0.sheet.rigid_inertia[1],
            list(&r0.free()[..2]),
            list(&nr.free()[..2])
        ),
        verdict: Verdict::of(&[
            dm1 / r0.sheet.rigid_inertia[0] < 0.15 && dm2 / r0.sheet.rigid_inertia[1] < 0.15,
            near(f1, 3.0),
            near(f2, 2.0),
        ]),
    }
}

/// §3.5.4: without rotors the lowest colocated zeros hardly move.
fn rotors_keep_colocated_zero(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let nr = e.cases.no_rotors;
    let c1 = rel(
        imaginary(nr.zeros(Tf::Nj11))
            .first()
            .copied()
            .unwrap_or(f64::NAN),
        imaginary(r0.zeros(Tf::Nj11))
            .first()
            .copied()
            .unwrap_or(f64::NAN),
    );
    let c2 = rel(
        imaginary(nr.zeros(Tf::Nj22))
            .first()
            .copied()
            .unwrap_or(f64::NAN),
        imaginary(r0.zeros(Tf::Nj22))
            .first()
            .copied()
            .unwrap_or(f64::NAN),
    );
    Claim {
        section: "§3.5.4",
        claim:
            "without rotor inertias the lowest zero of the colocated transfers varies very little",
        criterion: format!(
            "lowest zero of nj11 and of nj22 moves less than {}",
            mag(SMALL)
        ),
        measured: format!("nj11 {}, nj22 {}", pct(c1), pct(c2)),
        verdict: Verdict::of(&[c1.abs() <= SMALL, c2.abs() <= SMALL]),
    }
}

/// §3.5.4: the local masses matter less than the rotors, the elbow more than the tip.
fn local_masses(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let nr = e.cases.no_rotors;
    let el = e.cases.elbow_1kg;
    let pl = e.cases.payload_1kg;
    let both = e.cases.masses_1kg;
    let dl = |r: &CaseResult| -> Vec<f64> {
        (0..r0.free().len())
            .map(|k| free(r, k) - free(r0, k))
            .collect()
    };
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:+.2}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let (de, dp, db) = (dl(el), dl(pl), dl(both));
    let sum = |v: &[f64]| v.iter().map(|x| x.abs()).sum::<f64>();
    let rotor_effect = sum(&dl(nr));
    // "the tip mass, which only affects slightly the lowest frequency mode" reads two ways:
    // (a) it affects only the lowest mode, (b) it affects the lowest mode only slightly.
    // The verdict uses (b), the measured text says whether (a) holds too.
    let slight = rel(free(pl, 0), free(r0, 0)).abs() <= SMALL;
    let only_lowest = dp
        .first()
        .is_some_and(|d0| dp.iter().skip(1).all(|d| d.abs() < d0.abs()));
    let few = db.iter().take(2).all(|d| *d > 0.0 && *d < 10.0);
    Claim {
        section: "§3.5.4",
        claim: "local masses → 1 kg have less effect than the rotors: the frequencies increase by a few rad/s; the elbow mass matters more than the tip mass, which only affects slightly the lowest mode",
        criterion: format!(
            "both masses → 1 kg: the 2 lowest free modes rise by 0–10 rad/s and Σ|Δf| stays below the rotors' Σ|Δf|; Σ|Δf| of elbow > of payload; payload → 1 kg moves the lowest mode less than {} (the reading \"affects only the lowest mode\" is reported, not judged)",
            mag(SMALL)
        ),
        measured: format!(
            "Δf (rad/s) elbow {}; payload {}; both {}; Σ|Δf| elbow {:.2}, payload {:.2}, both {:.2}, rotors {:.2}; the payload's largest change {} the lowest mode",
            fmt(&de), fmt(&dp), fmt(&db), sum(&de), sum(&dp), sum(&db), rotor_effect,
            if only_lowest { "is on" } else { "is not on" }
        ),
        verdict: Verdict::of(&[few && sum(&db) < rotor_effect, sum(&de) > sum(&dp), slight]),
    }
}

/// §3.5.4: on the naked arm fictitious joints and polynomials agree, assumed modes differ.
fn naked_arm(e: &Evidence) -> Claim {
    let naked = e.cases.naked;
    let naked_p12 = e.cases.naked_polynomial;
    let naked_p18 = e.cases.naked_polynomial_full;
    let naked_am = e.cases.naked_assumed_modes;
    let naked_amr = e.cases.naked_assumed_modes_rough;
    let (dp, dpf, da, dar) = (
        low2(naked_p12, naked),
        low2(naked_p18, naked),
        low2(naked_am, naked),
        low2(naked_amr, naked),
    );
    let f2 = |r: &CaseResult| list(&r.free()[..r.free().len().min(2)]);
    Claim {
        section: "§3.5.4",
        claim: "\"naked\" arm: fictitious joints and polynomial shapes stay coherent, analytical assumed modes differ",
        criterion: format!(
            "naked arm, the 2 lowest free modes against the 2-spring fictitious joints: the 12th-order polynomial within {} (coherent), the assumed modes on the paper's rough skeleton more than {} away (differ); the 18th-order polynomial and the yoke-skeleton assumed modes reported",
            mag(CLOSE),
            mag(CLOSE)
        ),
        measured: format!(
            "fictitious {}; polynomial 12th {} ({}), 18th {} ({}); assumed modes rough {} ({}), yokes {} ({})",
            f2(naked),
            f2(naked_p12),
            mag(dp),
            f2(naked_p18),
            mag(dpf),
            f2(naked_amr),
            mag(dar),
            f2(naked_am),
            mag(da),
        ),
        verdict: Verdict::of(&[dp <= CLOSE, dar > CLOSE]),
    }
}

/// §4: the flexible modes are more visible from the elbow than from the shoulder.
fn visible_from_elbow(e: &Evidence) -> Claim {
    let d11 = &e.d11;
    let d22 = &e.d22;
    let mut per_mode = 0;
    let n = d11.len().min(d22.len());
    for (a, b) in d22.iter().zip(d11) {
        if a.rho > b.rho && a.swing_db[0] > b.swing_db[0] {
            per_mode += 1;
        }
    }
    let s11: f64 = d11.iter().map(|d| d.rho.abs()).sum();
    let s22: f64 = d22.iter().map(|d| d.rho.abs()).sum();
    Claim {
        section: "§4",
        claim: "flexible modes are more \"visible\" from the elbow than from the shoulder",
        criterion: "Σρ_k of nj22 (elbow) > Σρ_k of nj11 (shoulder), and dipole by dipole a larger ρ and a larger swing at ζ = 0.001 for most dipoles".into(),
        measured: format!(
            "Σρ nj22 {s22:.3} vs nj11 {s11:.3}; swings nj22 {} dB vs nj11 {} dB; {per_mode}/{n} dipoles larger at the elbow",
            d22.iter().map(|d| format!("{:.1}", d.swing_db[0])).collect::<Vec<_>>().join(", "),
            d11.iter().map(|d| format!("{:.1}", d.swing_db[0])).collect::<Vec<_>>().join(", "),
        ),
        verdict: Verdict::of(&[s22 > s11, 2 * per_mode > n]),
    }
}

/// §4: the three techniques agree with the local masses and inertias.
fn techniques_equivalent(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let naked = e.cases.naked;
    let naked_p12 = e.cases.naked_polynomial;
    let naked_am = e.cases.naked_assumed_modes;
    let naked_amr = e.cases.naked_assumed_modes_rough;
    let nominal = [r0, e.cases.assumed_modes_rough, e.cases.polynomial];
    let bare = [naked, naked_amr, naked_p12];
    let spread = |cs: &[&CaseResult; 3]| {
        let mut w = 0.0f64;
        for a in cs {
            for b in cs {
                w = w.max(low2(a, b));
            }
        }
        w
    };
    let (s_nom, s_bare) = (spread(&nominal), spread(&bare));
    // Reported, not judged: the same with the assumed modes on the yoke skeleton.
    let (y_nom, y_bare) = (
        spread(&[r0, e.cases.assumed_modes, nominal[2]]),
        spread(&[naked, naked_am, naked_p12]),
    );
    Claim {
        section: "§4",
        claim: "the three techniques give equivalent results with the local masses and inertias; the concentrated inertias regularise the model",
        criterion: format!(
            "fictitious 2/link, assumed modes (rough skeleton) and 12th-order polynomial: on the nominal arm their 2 lowest free modes pairwise within {}; the spread between them is larger on the naked arm (rotors → 0, local masses → 1 kg)",
            mag(CLOSE)
        ),
        measured: format!(
            "largest pairwise difference of the 2 lowest free modes: nominal {}, naked {} (assumed modes on the yoke skeleton instead: nominal {}, naked {})",
            mag(s_nom),
            mag(s_bare),
            mag(y_nom),
            mag(y_bare)
        ),
        verdict: Verdict::of(&[s_nom <= CLOSE, s_bare > s_nom]),
    }
}

/// §4: the beams behave almost as massless springs.
fn massless_springs(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let lb = e.cases.light_beams;
    let d1 = rel(free(lb, 0), free(r0, 0));
    let d2 = rel(free(lb, 1), free(r0, 1));
    Claim {
        section: "§4",
        claim: "the flexible beams of SECAFLEX behave almost as massless springs",
        criterion: "beam masses at 1 %: the 2 lowest free modes move less than 10 %".into(),
        measured: format!(
            "{} → {} ({}, {})",
            list(&r0.free()[..2]),
            list(&lb.free()[..2]),
            pct(d1),
            pct(d2)
        ),
        verdict: Verdict::of(&[d1.abs() < 0.10, d2.abs() < 0.10]),
    }
}

/// §4: two modes per link suffice, one is satisfactory for control.
fn two_modes_sufficient(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let s1 = e.cases.springs1;
    let s3 = e.cases.springs3;
    let c12 = (0..2)
        .map(|k| rel(free(s1, k), free(r0, k)).abs())
        .fold(0.0f64, f64::max);
    let c23 = (0..2)
        .map(|k| rel(free(s3, k), free(r0, k)).abs())
        .fold(0.0f64, f64::max);
    let c23_all = (0..r0.free().len())
        .map(|k| rel(free(s3, k), free(r0, k)).abs())
        .fold(0.0f64, f64::max);
    Claim {
        section: "§4",
        claim: "2 modes per link are quite sufficient, 1 mode per link gives a satisfactory reduced model for control",
        criterion: format!(
            "2 → 3 springs: the 2 lowest free modes move less than {}; 1 → 2 springs: less than 10 %",
            mag(SMALL)
        ),
        measured: format!(
            "2 lowest modes: 1 vs 2 springs {}, 3 vs 2 springs {}; all 4 modes 3 vs 2 springs {}",
            mag(c12),
            mag(c23),
            mag(c23_all)
        ),
        verdict: Verdict::of(&[c23 <= SMALL, c12 <= 0.10]),
    }
}

/// §4: θ2 changes the phase properties of the non-colocated transfers.
fn configuration_phase(e: &Evidence) -> Claim {
    let r0 = e.cases.reference;
    let cases = [r0, e.cases.theta45, e.cases.theta90];
    let n1: Vec<usize> = cases.iter().map(|c| rhp_zeros(c.zeros(Tf::Ne1))).collect();
    let n2: Vec<usize> = cases.iter().map(|c| rhp_zeros(c.zeros(Tf::Ne2))).collect();
    let changes = n1.windows(2).any(|w| w[0] != w[1]) || n2.windows(2).any(|w| w[0] != w[1]);
    Claim {
        section: "§4",
        claim: "for the non-colocated transfers the angular configuration changes the phase properties (a risk of instability)",
        criterion: "the number of right-half-plane zeros of ne1 or ne2 changes between θ2 = 0, 45, 90°".into(),
        measured: format!("right-half-plane zeros at 0/45/90°: ne1 {n1:?}, ne2 {n2:?}"),
        verdict: Verdict::of(&[changes]),
    }
}

fn md_escape(s: &str) -> String {
    s.replace('|', "\\|")
}

/// What the report's introduction says of the run: the spec, the overrides, the time taken.
struct RunInfo<'a> {
    spec: &'a str,
    sets: &'a [(String, f64)],
    seconds: f64,
}

fn report_md(
    run: &RunInfo,
    results: &[CaseResult],
    missing: &[(CaseDef, String)],
    claims: &[Claim],
    loc: &Locus,
    figures: &[(String, String)],
) -> String {
    let mut o = String::new();
    let w = &mut o;
    report_intro(w, run.spec, run.sets, run.seconds);
    report_reference_sheet(w, &results[0]);
    report_basis(w, results);
    report_cases(w, results, missing);
    report_dipoles(w, &results[0]);
    report_figures(w, loc, figures);
    report_claims(w, claims);
    o
}

/// The title, how to read the numbers, what is missing and the run time.
fn report_intro(w: &mut String, spec: &str, sets: &[(String, f64)], seconds: f64) {
    let _ = writeln!(
        w,
        "# SECAFLEX parametric study (paper §3.5), generated by `secaflex study`\n"
    );
    let _ = writeln!(w, "SECAFLEX is a two-joint planar arm with flexible links, driven by geared DC motors. Its linear model is `M q̈ + D q̇ + K q = B Γ`, outputs `y = C q`: the inputs are the joint torques Γ1 (shoulder) and Γ2 (elbow), the outputs the joint angles θ1, θ2 (encoders, *colocated* with the torques) and the payload's absolute angular rate ω (a gyrometer at the tip, *non-colocated*). The reference model replaces each flexible link by rigid pieces joined by 2 torsion springs (\"fictitious joints\"), the arm is stretched out (θ2 = 0°) and undamped; each case below changes one thing.\n");
    let _ = writeln!(w, "How to read the numbers (rad/s): a transfer function's **poles** are the free vibration modes (both joints torque-free); its **zeros** are the frequencies the output cannot see. `±8.45j` is an imaginary pair (a lightly damped resonance or notch), `±14.25` a real pair (one zero in the right half plane: *non-minimum phase*, it inverts the phase), `±a±bj` a complex quadruple. In a colocated transfer every pole follows a zero: a **dipole**, whose size is its **relative residue** ρ = r_k / r_rigid (the mode's weight against the rigid-body term; ρ ≈ 2 × the relative zero–pole spacing). Transfer names: nj11 = θ1/Γ1, nj12 = θ1/Γ2, nj22 = θ2/Γ2, ne1 = ω/Γ1, ne2 = ω/Γ2 (paper eq. 3.5); \"locked\" cases hold the other joint fixed (eq. 3.6). Damping is modal: ratio ζ on every flexible mode (ζ = 0 for poles and zeros, 0.001 and 0.01 for the plots).\n");
    let _ = writeln!(w, "{} Computed in {seconds:.2} s.\n", spec_used(spec));
    if !sets.is_empty() {
        let list: Vec<String> = sets.iter().map(|(n, v)| format!("`{n}` = {v}")).collect();
        let _ = writeln!(
            w,
            "Parameters set for every case (SI; a case's own values take precedence): {}.\n",
            list.join(", ")
        );
    }
}

/// Which spec the study used, against the two the repository ships.
fn spec_used(spec: &str) -> String {
    let missing = "The paper's Figure A.1 (the skeleton's local masses) is missing: `specs/secaflex-physical.toml` is the chosen physical skeleton, and `specs/secaflex.toml`";
    let calibrated =
        "that skeleton calibrated on the paper's data sheet (README, \"The SECAFLEX specs\")";
    let file = std::path::Path::new(spec)
        .file_name()
        .and_then(|f| f.to_str());
    match file {
        Some("secaflex.toml") => {
            let at = if spec == "specs/secaflex.toml" { String::new() } else { format!(" (`{spec}`)") };
            format!("{missing}, used here{at}, is {calibrated}; the comparison with the paper's own numbers below says how close that is.")
        }
        Some("secaflex-physical.toml") => format!("{missing} is {calibrated}. Used here: the physical skeleton itself (`{spec}`), not calibrated; the comparison with the paper's own numbers below says how far it is from the paper's data sheet."),
        _ => format!("Used here: the spec `{spec}`. {missing} is {calibrated}; the comparison with the paper's own numbers below says how close the spec used is to the paper."),
    }
}

/// Section 1: the reference data sheet against the paper.
fn report_reference_sheet(w: &mut String, r0: &CaseResult) {
    let _ = writeln!(w, "## 1. Reference data sheet against the paper (§3.4)\n");
    let _ = writeln!(
        w,
        "| set | computed | paper | worst error |\n|---|---|---|---|"
    );
    let sheet = &r0.sheet;
    let rows = crate::render::text::sheet_rows(sheet, Some(&paper::datasheet()));
    for (row, (name, _)) in rows.iter().zip(paper::reference_sets()) {
        let (p, e) = match row.reference {
            Some(p) => {
                let errors = row.errors();
                let worst = errors.iter().map(|&(x, _)| x).fold(0.0f64, |a, x| {
                    if x.abs() > a.abs() {
                        x
                    } else {
                        a
                    }
                });
                let types = errors.iter().all(|&(_, same)| same);
                (
                    list(p),
                    format!(
                        "{}{}",
                        pct(worst),
                        if types { "" } else { ", type differs" }
                    ),
                )
            }
            None => ("not given".into(), "—".into()),
        };
        let set = row.computed;
        let _ = writeln!(w, "| {name} | {} | {p} | {e} |", list(&set.quoted));
    }
    let _ = writeln!(
        w,
        "\nRigid inertias: {:.2} kg m² from joint 1 (paper {}), {:.2} from joint 2 (paper {}).\n",
        sheet.rigid_inertia[0],
        paper::M11,
        sheet.rigid_inertia[1],
        paper::M22
    );
}

/// Section 2: the common modal basis of a few cases.
fn report_basis(w: &mut String, results: &[CaseResult]) {
    let _ = writeln!(w, "## 2. Common modal basis of the reference (§3.3)\n");
    let _ = writeln!(w, "Mass-normalised modes (M = I, K = diag ω²); rigid modes: M-orthonormal Gram–Schmidt of the motions reading (θ1, θ2) = (1, 0) and (0, 1); flexible modes scaled so that B[k, Γ1] = 1. What is left per flexible mode is the minimum parameter set: ω, B[k, Γ2], C[θ1, k], C[ω, k] (`secaflex basis` prints the whole basis).\n");
    let _ = writeln!(
        w,
        "| case | mode | ω (rad/s) | B[k,Γ2] | C[θ1,k] | C[ω,k] |\n|---|---|---|---|---|---|"
    );
    for r in results
        .iter()
        .filter(|r| ["reference", "springs1", "theta90", "no_rotors"].contains(&r.def.id))
    {
        for (k, m) in r.basis.minimal().iter().enumerate() {
            let _ = writeln!(
                w,
                "| {} | {} | {:.3} | {:.4} | {:.5} | {:.5} |",
                r.def.id,
                k + 1,
                m.omega,
                m.b2,
                m.c_theta1,
                m.c_omega
            );
        }
    }
}

/// Section 3: every case against the reference, the in-joint stiffness, the zeros of every transfer.
fn report_cases(w: &mut String, results: &[CaseResult], missing: &[(CaseDef, String)]) {
    let r0 = &results[0];
    let _ = writeln!(w, "\n## 3. Cases\n");
    let _ = writeln!(w, "Each case against the reference (fictitious joints, 2 springs per link, θ2 = 0°). Techniques: {}.\n",
        TECHNIQUES.iter().map(|t| format!("{} ({}{})", t.name, t.paper, if t.build.is_some() { "" } else { ", not available yet" })).collect::<Vec<_>>().join("; "));
    let _ = writeln!(w, "| case | what | DOF | M[θ1,θ1] kg m² | free modes | Δ first two |\n|---|---|---|---|---|---|");
    for r in results {
        let d: Vec<String> = (0..2)
            .map(|k| {
                let a = r.free().get(k).map_or(f64::NAN, |q| q.modulus());
                let b = r0.free().get(k).map_or(f64::NAN, |q| q.modulus());
                pct(rel(a, b))
            })
            .collect();
        let _ = writeln!(
            w,
            "| {} | {} | {} | {:.2} | {} | {} |",
            r.def.id,
            md_escape(r.def.what),
            r.model.system.mass.nrows(),
            r.sheet.rigid_inertia[0],
            list(r.free()),
            d.join(", ")
        );
    }
    for (d, why) in missing {
        let _ = writeln!(
            w,
            "| {} | {} | — | — | not available yet ({why}) | — |",
            d.id,
            md_escape(d.what)
        );
    }
    if let Some(j) = results.iter().find(|r| r.def.id == "joint_stiffness") {
        let d: Vec<String> = r0
            .free()
            .iter()
            .zip(j.free())
            .map(|(a, b)| pct(rel(b.modulus(), a.modulus())))
            .collect();
        let _ = writeln!(
            w,
            "\nIn-joint stiffness: the paper lists this variation (§3.5.1) but states no result to check. Measured: with the Table 1 gear and torquemeter stiffnesses in series (one motor coordinate per joint, encoders on the motor side) the model has {} DOF; its {} lowest free modes move by {} against rigid joints, and the joint modes add {}.",
            j.model.system.mass.nrows(),
            d.len(),
            d.join(", "),
            list(&j.free()[d.len()..])
        );
    }
    for tf in [
        Tf::Nj11,
        Tf::Nj22,
        Tf::Ne1,
        Tf::Ne2,
        Tf::Nj11Locked2,
        Tf::Ne1Locked2,
        Tf::Nj22Locked1,
        Tf::Ne2Locked1,
    ] {
        let _ = writeln!(w, "\n**Zeros of {}** — {}\n", tf.name(), tf.describe());
        let _ = writeln!(w, "| case | zeros | Δ lowest |\n|---|---|---|");
        for r in results {
            let z = r.zeros(tf);
            let d = match (z.first(), r0.zeros(tf).first()) {
                (Some(a), Some(b)) if a.kind() == b.kind() => pct(rel(a.modulus(), b.modulus())),
                (Some(a), Some(b)) => format!("{} → {}", b.kind(), a.kind()),
                _ => "—".into(),
            };
            let _ = writeln!(w, "| {} | {} | {d} |", r.def.id, list(z));
        }
    }
}

/// Section 4: damping and the dipoles of the colocated transfers.
fn report_dipoles(w: &mut String, r0: &CaseResult) {
    let _ = writeln!(
        w,
        "\n## 4. Damping and dipoles (reference, colocated transfers)\n"
    );
    let _ = writeln!(w, "Swing = 20 log10(max/min) of |H(jω)| ω² (rigid-body background removed) over the dipole's window; visible ≥ {VISIBLE_DB} dB, gone < {GONE_DB} dB.\n");
    let _ = writeln!(w, "| transfer | dipole | zero | pole | ρ | swing ζ = 0.001 | swing ζ = 0.01 |\n|---|---|---|---|---|---|---|");
    for tf in [Tf::Nj11, Tf::Nj22, Tf::Nj11Locked2, Tf::Nj22Locked1] {
        for (k, d) in dipoles(r0.tf(tf)).iter().enumerate() {
            let _ = writeln!(
                w,
                "| {} | {} | ±{:.2}j | ±{:.2}j | {:.4} | {:.1} dB | {:.1} dB |",
                tf.name(),
                k + 1,
                d.zero,
                d.pole,
                d.rho,
                d.swing_db[0],
                d.swing_db[1]
            );
        }
    }
}

/// Section 5: the figures with their captions, Figure A.7 in numbers.
fn report_figures(w: &mut String, loc: &Locus, figures: &[(String, String)]) {
    let _ = writeln!(w, "\n## 5. Figures\n");
    let captions: BTreeMap<&str, &str> = [
        ("fig_a5_nj22_bode.svg", "Figure A.5 reproduced: colocated nj22/Δ, reference, ζ = 0.001 — zeros (○) and poles (×) alternate."),
        ("fig_a6_ne2_bode.svg", "Figure A.6 reproduced: non-colocated ne2/Δ, reference, ζ = 0.001 — real (non-minimum-phase) zeros (△) mixed with imaginary ones."),
        ("fig_a7_ne1_locus.svg", "Figure A.7 reproduced: the lowest poles and zeros of ne1 as θ2 goes from 0° (blue) to 90° (red)."),
        ("fig_damping_nj22.svg", "Damping 0.001 vs 0.01 on nj22/Δ."),
        ("fig_damping_nj11.svg", "Damping 0.001 vs 0.01 on nj11/Δ."),
        ("fig_springs_ne1.svg", "1, 2, 3 springs per link: ne1/Δ."),
        ("fig_theta2_ne1.svg", "θ2 = 0°, 45°, 90°: ne1/Δ."),
        ("fig_rotors_nj11.svg", "Rotor inertias nominal vs 0: nj11/Δ."),
        ("fig_locked_nj11.svg", "θ1/Γ1 free and with joint 2 locked."),
    ]
    .into_iter()
    .collect();
    for (name, _) in figures {
        let _ = writeln!(
            w,
            "![{name}]({name})\n\n{}\n",
            captions.get(name.as_str()).copied().unwrap_or("")
        );
    }
    let _ = writeln!(w, "Figure A.7 in numbers (lowest zero of ne1):\n");
    let _ = writeln!(w, "| θ2 | lowest pole | lowest zero |\n|---|---|---|");
    for ((th, z), (_, p)) in loc.zeros.iter().zip(&loc.poles) {
        if (th.round() as i64) % 10 == 0 {
            let _ = writeln!(
                w,
                "| {}° | ±{:.2}j | {} |",
                fmt_deg(*th),
                p.first().copied().unwrap_or(f64::NAN),
                z.first().map_or("—".into(), |q| q.to_string())
            );
        }
    }
}

/// Section 6: the claims, one by one, and the verdicts counted.
fn report_claims(w: &mut String, claims: &[Claim]) {
    let _ = writeln!(w, "\n## 6. The paper's claims, one by one\n");
    let _ = writeln!(w, "Every verdict is computed from the numbers shown, by the criterion shown (thresholds: \"small\" = {}, dipole visible ≥ {VISIBLE_DB} dB, gone < {GONE_DB} dB).\n", mag(SMALL));
    let _ = writeln!(
        w,
        "| # | where | claim | criterion | measured | verdict |\n|---|---|---|---|---|---|"
    );
    for (i, c) in claims.iter().enumerate() {
        let _ = writeln!(
            w,
            "| {} | {} | {} | {} | {} | **{}** |",
            i + 1,
            c.section,
            md_escape(c.claim),
            md_escape(&c.criterion),
            md_escape(&c.measured),
            c.verdict.text()
        );
    }
    let count = |v: Verdict| claims.iter().filter(|c| c.verdict == v).count();
    let _ = writeln!(
        w,
        "\nSummary: {} agree, {} partly, {} do not agree, {} not available yet.",
        count(Verdict::Agrees),
        count(Verdict::Partly),
        count(Verdict::Disagrees),
        count(Verdict::NotAvailable)
    );
}

#[cfg(test)]
mod tests {
    use super::{case_sets, report_intro, spec_used, CASES};

    #[test]
    fn a_case_keeps_its_own_values_over_the_study_overrides() {
        // The rotor case zeroes both rotor inertias (its definition); a study-wide override
        // of one of them must not undo it, one of another parameter must reach the case.
        let def = CASES.iter().find(|c| c.id == "no_rotors").unwrap();
        let sets = vec![
            ("joint1.motor_inertia".to_string(), 5.0),
            ("link1.ei".to_string(), 400.0),
        ];
        let got = case_sets(&sets, def);
        assert_eq!(
            got,
            vec![
                ("link1.ei".to_string(), 400.0),
                ("joint1.motor_inertia".to_string(), 0.0),
                ("joint2.motor_inertia".to_string(), 0.0),
            ]
        );
    }

    #[test]
    fn the_report_says_which_values_were_set() {
        let mut none = String::new();
        report_intro(&mut none, "specs/secaflex.toml", &[], 1.0);
        assert!(!none.contains("Parameters set"), "{none}");
        let mut some = String::new();
        report_intro(
            &mut some,
            "specs/secaflex.toml",
            &[("link1.ei".into(), 400.0)],
            1.0,
        );
        assert!(some.contains("Parameters set for every case"), "{some}");
        assert!(some.contains("`link1.ei` = 400"), "{some}");
    }

    #[test]
    fn the_report_names_the_spec_it_used() {
        let physical = spec_used("specs/secaflex-physical.toml");
        assert!(
            physical.contains(
                "Used here: the physical skeleton itself (`specs/secaflex-physical.toml`)"
            ),
            "{physical}"
        );
        assert!(!physical.contains("used here,"), "{physical}");
        let calibrated = spec_used("specs/secaflex.toml");
        assert!(
            calibrated.contains("`specs/secaflex.toml`, used here, is"),
            "{calibrated}"
        );
        let other = spec_used("/tmp/my-arm.toml");
        assert!(
            other.starts_with("Used here: the spec `/tmp/my-arm.toml`."),
            "{other}"
        );
        assert!(!other.contains("used here,"), "{other}");
    }
}
