//! `secaflex compare`: the assumed-modes technique (both skeletons) beside the paper's
//! reference model (fictitious joints, 2 springs per link) and the converged beam solution of
//! the same skeleton (fictitious joints with many springs, which converge to it at O(1/n²),
//! and the exact dynamic-stiffness model where it applies), at several configurations, with
//! the relative differences.

use std::fmt::Write as _;

use modelgen::{Arm, ParamValues, Skeleton, Technique};

use crate::analysis::datasheet::{Report, RootList};
use crate::model::dynamic::DynamicModel;
use crate::model::exact::{ExactModel, Search};
use crate::{Error, Tolerances};

/// §3.5.4's "naked" arm, as the study defines it.
pub use crate::paper::study::NAKED;

/// How many roots of each set are compared.
pub const ROOTS: usize = 4;

/// The sets compared: free modes and the colocated zeros (as in the convergence study).
pub use crate::paper::convergence::SETS;

/// One model's moduli (rad/s), the `ROOTS` lowest of each of [`SETS`].
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// What the model is.
    pub label: String,
    /// Moduli per set.
    pub sets: [Vec<f64>; 3],
}

impl Row {
    fn of(label: String, r: &Report) -> Row {
        let m = |l: &RootList| l.quoted.iter().take(ROOTS).map(|q| q.modulus()).collect();
        Row {
            label,
            sets: [m(&r.free_modes), m(&r.zeros[0]), m(&r.zeros[2])],
        }
    }
}

/// The comparison at one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// θ2, degrees.
    pub theta2_deg: f64,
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
    /// Configurations, degrees.
    pub theta2_deg: Vec<f64>,
}

fn report(arm: &Arm, t: Technique, p: &ParamValues, tol: &Tolerances) -> Result<Report, Error> {
    let mut m = DynamicModel::new(arm, t)?;
    m.params = p.clone();
    m.report(tol)
}

/// Runs the comparison on `arm` at the parameter values `base` (θ2 replaced by each
/// configuration of `o`).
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
    let total = o.theta2_deg.len();
    let am = |skeleton| Technique::AssumedModes {
        modes: o.modes,
        skeleton,
        shapes: modelgen::Shapes::Free,
    };
    o.theta2_deg
        .iter()
        .enumerate()
        .map(|(i, &deg)| {
            progress(&crate::Progress {
                done: i,
                total,
                note: format!("θ2 = {deg}°"),
            });
            let mut p = base.clone();
            p.set("theta2", deg.to_radians())?;
            let f = |n| report(arm, Technique::Fictitious { springs: n }, &p, &tol);
            let exact = ExactModel::new(arm, &p)
                .and_then(|m| m.report(ROOTS, &Search::default(), &tol))
                .map(|r| Row::of("exact (dynamic stiffness)".into(), &r))
                .map_err(|e| e.to_string());
            Ok(Table {
                theta2_deg: deg,
                reference: Row::of("fictitious 2 (paper's reference)".into(), &f(2)?),
                converged: Row::of(
                    format!("fictitious {} (converged)", o.springs),
                    &f(o.springs)?,
                ),
                exact,
                yokes: Row::of(
                    format!("assumed {}, yokes skeleton", o.modes),
                    &report(arm, am(Skeleton::Yokes), &p, &tol)?,
                ),
                rough: Row::of(
                    format!("assumed {}, rough skeleton", o.modes),
                    &report(arm, am(Skeleton::Rough), &p, &tol)?,
                ),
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

fn cells(sets: &[Vec<f64>; 3], f: impl Fn(f64) -> String) -> String {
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
    let d: [Vec<f64>; 3] = std::array::from_fn(|i| rel(&r.sets[i], &against.sets[i]));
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
        let _ = writeln!(o, "θ2 = {}°", t.theta2_deg);
        let head: String = SETS.iter().map(|s| format!("{s:<CELL$}")).collect();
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
