//! `secaflex compare`: the assumed-modes technique (both skeletons) beside the paper's
//! reference model (fictitious joints, 2 springs per link) and the converged beam solution of
//! the same skeleton (fictitious joints with many springs, which converge to it at O(1/n²),
//! and the exact dynamic-stiffness model where it applies), at several configurations, with
//! the relative differences. Any chain: the sets are those of [`crate::model::colocated`]
//! (free modes and each joint's colocated zeros: nj11, nj22 on a 2-joint arm).

use std::fmt::Write as _;

use modelgen::{Arm, ParamValues, Skeleton, Technique};

use crate::model::colocated;
use crate::model::exact::{ExactModel, Search};
use crate::{Error, Tolerances};

/// §3.5.4's "naked" arm, as the study defines it.
pub use crate::paper::study::NAKED;

/// How many roots of each set are compared.
pub const ROOTS: usize = 4;

/// One model's moduli (rad/s), the `ROOTS` lowest of each of [`Table::sets`].
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// What the model is.
    pub label: String,
    /// Moduli per set.
    pub sets: Vec<Vec<f64>>,
}

/// The comparison at one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// θ2, degrees (`None`: the spec's configuration, when compared without `theta2_deg`).
    pub theta2_deg: Option<f64>,
    /// Every configuration angle `thetaK`, degrees.
    pub configuration_deg: Vec<(String, f64)>,
    /// The compared sets ([`colocated::names`]).
    pub sets: Vec<String>,
    /// Paper's reference model (fictitious, 2 springs per link).
    pub reference: Row,
    /// Converged beam solution (fictitious, many springs per link).
    pub converged: Row,
    /// The exact model, or why it does not apply.
    pub exact: Result<Row, String>,
    /// Assumed modes, yoke skeleton.
    pub yokes: Row,
    /// Assumed modes, rough skeleton.
    pub rough: Row,
}

/// What to compare.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Assumed modes per link.
    pub modes: usize,
    /// Springs per link of the converged solution.
    pub springs: usize,
    /// Configurations θ2, degrees (empty: one table at the spec's configuration).
    pub theta2_deg: Vec<f64>,
}

/// Runs the comparison on `arm` at the parameter values `base` (θ2 replaced by each
/// configuration of `o`, if any).
pub fn compare(arm: &Arm, base: &ParamValues, o: &Options) -> Result<Vec<Table>, Error> {
    compare_with(arm, base, o, &mut crate::no_progress)
}

/// [`compare`], reporting each configuration done to `progress`.
pub fn compare_with(
    arm: &Arm,
    base: &ParamValues,
    o: &Options,
    progress: &mut dyn FnMut(&crate::Progress),
) -> Result<Vec<Table>, Error> {
    let tol = Tolerances::default();
    let poses: Vec<Option<f64>> = if o.theta2_deg.is_empty() {
        vec![None]
    } else {
        o.theta2_deg.iter().copied().map(Some).collect()
    };
    let total = poses.len();
    let am = |skeleton| Technique::AssumedModes {
        modes: o.modes,
        skeleton,
        shapes: modelgen::Shapes::Free,
    };
    poses
        .iter()
        .enumerate()
        .map(|(i, &deg)| {
            progress(&crate::Progress {
                done: i,
                total,
                note: deg.map_or("the spec's configuration".into(), |d| format!("θ2 = {d}°")),
            });
            let mut p = base.clone();
            if let Some(deg) = deg {
                p.set("theta2", deg.to_radians())?;
            }
            let row = |label: String, t: Technique| -> Result<Row, Error> {
                Ok(Row {
                    label,
                    sets: colocated::of_technique(arm, t, &p, ROOTS, &tol)?,
                })
            };
            let fictitious = |n| Technique::Fictitious { springs: n };
            let exact = ExactModel::new(arm, &p)
                .and_then(|m| colocated::of_exact(&m, arm, ROOTS, &Search::default(), &tol))
                .map(|sets| Row {
                    label: "exact (dynamic stiffness)".into(),
                    sets,
                })
                .map_err(|e| e.to_string());
            let configuration_deg = (2..=arm.joints.len())
                .filter_map(|k| {
                    let name = format!("theta{k}");
                    p.get(&name).map(|r| (name, crate::degrees(r)))
                })
                .collect();
            Ok(Table {
                theta2_deg: deg,
                configuration_deg,
                sets: colocated::names(arm),
                reference: row("fictitious 2 (paper's reference)".into(), fictitious(2))?,
                converged: row(
                    format!("fictitious {} (converged)", o.springs),
                    fictitious(o.springs),
                )?,
                exact,
                yokes: row(
                    format!("assumed {}, yokes skeleton", o.modes),
                    am(Skeleton::Yokes),
                )?,
                rough: row(
                    format!("assumed {}, rough skeleton", o.modes),
                    am(Skeleton::Rough),
                )?,
            })
        })
        .collect()
}

/// Relative differences `(a − b) / b`, element by element.
pub fn rel(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(&x, &y)| super::rel(x, y)).collect()
}

/// The bar for the yoke skeleton against the converged solution: free modes 1–2
/// within 2 %, 3–4 within 6 %. Returns (max |Δ| of modes 1–2, of modes 3–4).
pub fn yoke_bar(t: &Table) -> (f64, f64) {
    let d = rel(&t.yokes.sets[0], &t.converged.sets[0]);
    let max = |s: &[f64]| s.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    (max(&d[..d.len().min(2)]), max(d.get(2..).unwrap_or(&[])))
}

const LABEL: usize = 34;
const CELL: usize = 30;

fn cells(sets: &[Vec<f64>], f: impl Fn(f64) -> String) -> String {
    sets.iter()
        .map(|s| {
            let c: Vec<String> = s.iter().map(|&x| f(x)).collect();
            format!("{:<CELL$}", c.join(" "))
        })
        .collect()
}

fn values(o: &mut String, r: &Row) {
    let _ = writeln!(
        o,
        "{:<LABEL$}{}",
        r.label,
        cells(&r.sets, |x| format!("{x:.2}"))
    );
}

fn diffs(o: &mut String, what: &str, r: &Row, against: &Row) {
    let d: Vec<Vec<f64>> = r
        .sets
        .iter()
        .zip(&against.sets)
        .map(|(a, b)| rel(a, b))
        .collect();
    let _ = writeln!(
        o,
        "{:<LABEL$}{}",
        format!("  Δ vs {what}, %"),
        cells(&d, |x| format!("{:+.1}", 100.0 * x))
    );
}

/// The tables as text.
pub fn text(tables: &[Table], source: &str) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "Assumed modes beside the paper's reference model and the converged beam solution ({source})"
    );
    let _ = writeln!(
        o,
        "Moduli in rad/s, the {ROOTS} lowest of each set; Δ = (model − reference) / reference."
    );
    for t in tables {
        let _ = writeln!(o);
        let _ = writeln!(o, "{}", pose(t));
        let head: String = t.sets.iter().map(|s| format!("{s:<CELL$}")).collect();
        let _ = writeln!(o, "{:<LABEL$}{head}", "model");
        values(&mut o, &t.reference);
        diffs(&mut o, "converged", &t.reference, &t.converged);
        values(&mut o, &t.converged);
        match &t.exact {
            Ok(r) => {
                values(&mut o, r);
                diffs(&mut o, "converged", r, &t.converged);
            }
            Err(e) => {
                let _ = writeln!(
                    o,
                    "{:<LABEL$}not available: {e}",
                    "exact (dynamic stiffness)"
                );
            }
        }
        for r in [&t.yokes, &t.rough] {
            values(&mut o, r);
            diffs(&mut o, "converged", r, &t.converged);
            diffs(&mut o, "fictitious 2", r, &t.reference);
        }
        let (lo, hi) = yoke_bar(t);
        let yn = |ok: bool| if ok { "met" } else { "NOT met" };
        let _ = writeln!(
            o,
            "yoke skeleton vs converged: free modes 1–2 max |Δ| {:.1} % (bar 2 %: {}), 3–4 max |Δ| {:.1} % (bar 6 %: {})",
            100.0 * lo,
            yn(lo <= 0.02),
            100.0 * hi,
            yn(hi <= 0.06)
        );
    }
    o
}

/// A table's configuration: `θ2 = 45°` as compared on a 2-joint arm, every angle otherwise.
fn pose(t: &Table) -> String {
    match (t.theta2_deg, t.configuration_deg.len()) {
        (Some(d), 1) => format!("θ2 = {d}°"),
        (_, 0) => "one joint: no configuration angle".to_string(),
        _ => t
            .configuration_deg
            .iter()
            .map(|(n, d)| format!("θ{} = {d}°", n.trim_start_matches("theta")))
            .collect::<Vec<_>>()
            .join(", "),
    }
}
