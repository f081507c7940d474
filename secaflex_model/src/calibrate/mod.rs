//! Calibration: a least-squares fit of named runtime parameters to target poles and zeros
//! ([`crate::calibrate::targets`]), the calibrated spec writer.
//!
//! **Matching.** Each root set of the data sheet is ranked by modulus, one entry per ± pair
//! (a complex quadruple `±a±bj` is two entries of the same modulus, both of type `complex`);
//! a target of rank k is matched to the k-th entry of its set.
//!
//! **Residuals.** Per target, two: `ln(|s| / value)` (log frequency: relative errors weigh the
//! same at 2 and at 90 rad/s) and a type residual `φ/π`, where `φ ∈ [0, π]` is the angle of
//! the computed `s²` from the half-axis the target's type asks for (`s² < 0` imaginary,
//! `s² > 0` real). A right type gives 0; a wrong one (`φ = π`) costs as much as a factor
//! `e ≈ 2.7` in frequency, a complex quadruple something in between. A missing root (the set
//! has fewer entries than the rank) costs `ln` residual 2 and type residual 1.
//!
//! **Parameters.** Each free group (one or more runtime parameters sharing one value) is
//! fitted in log space, `z = ln p` (positivity), within bounds `[lo, hi]`, through the
//! bounded map `z = ln lo + (ln hi − ln lo)(1 + sin u)/2` on which Levenberg–Marquardt works
//! unconstrained (the MINUIT transform). Several starts: the spec's values (clamped into the
//! bounds), then log-uniform draws from a fixed-seed generator, so a run is reproducible.
//!
//! **Uncertainty.** At the optimum, `J = ∂r/∂z` by central differences; the covariance of `z`
//! is `s² (JᵀJ)⁻¹` with `s² = ‖r‖² / (m − n)` (m targets, n groups), so the 1-σ of `p` is
//! `p σ_z`. It assumes independent errors of equal relative size on the targets (the paper's
//! values are rounded to 0.01 rad/s, a few 0.01 % to 0.5 %): a statement about how well the
//! targets pin the parameters, not about the physical arm.

pub mod covariance;
pub mod fixed;
pub mod targets;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::atomic::{AtomicUsize, Ordering as AtomicOrdering};
use std::sync::mpsc;

use nalgebra::{Complex, DMatrix, DVector, Dyn, Owned};

use modelgen::ir::{Arm, ParamKind};
use modelgen::{CompiledModel, ParamValues};

use crate::analysis::chain::ChainSystem;
use crate::analysis::datasheet::{Report, RootList};
use crate::analysis::roots::{Quoted, Tolerances};
use crate::calibrate::fixed::FixedPath;
use crate::calibrate::targets::{Entry, PairType, SetRef, Target, TargetFile, Vocabulary};
use crate::model::dynamic::DynamicModel;
use crate::Error;

/// Log residual of a target whose root does not exist.
const MISSING_LOG: f64 = 2.0;
/// Residual returned for every target when the analysis fails (the step is then rejected).
const FAILED: f64 = 10.0;

/// One fitted quantity: runtime parameters sharing one value, within bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeGroup {
    /// Parameter names (dotted).
    pub names: Vec<String>,
    /// Lower bound (> 0), SI.
    pub lower: f64,
    /// Upper bound, SI.
    pub upper: f64,
    /// Value in the spec (of the first name), SI.
    pub spec_value: f64,
}

impl FreeGroup {
    /// The group's label: its names joined by `,`.
    pub fn label(&self) -> String {
        self.names.join(",")
    }
}

/// Options of a fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Number of starts (the first is the spec's values).
    pub starts: usize,
    /// Seed of the start generator.
    pub seed: u64,
    /// Levenberg–Marquardt patience (evaluations ≈ patience × (groups + 1)).
    pub patience: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            starts: 8,
            seed: 1,
            patience: 200,
        }
    }
}

/// What became of one target.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The target.
    pub target: Entry,
    /// The matched computed pair (`None`: the set has no root of that rank).
    pub computed: Option<Quoted>,
    /// `|s| / value − 1`.
    pub rel_error: f64,
    /// True when the computed pair has the target's type.
    pub type_ok: bool,
}

/// The outcome of a calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The free groups.
    pub groups: Vec<FreeGroup>,
    /// The fitted values (rounded to [`SIGNIFICANT`] digits, as written to specs), SI.
    pub values: Vec<f64>,
    /// 1-σ of each value, SI (`None`: not determined by the targets).
    pub sigma: Vec<Option<f64>>,
    /// For each group, the other group it is most correlated with and the correlation.
    pub correlation: Vec<Option<(usize, f64)>>,
    /// Covariance of `ln p` of the groups (`None`: a group is undetermined).
    pub covariance: Option<DMatrix<f64>>,
    /// Per target, at the fitted values.
    pub rows: Vec<Row>,
    /// Cost `Σ r²` of every start (`None`: the start failed), in start order.
    pub start_costs: Vec<Option<f64>>,
    /// Index of the best start.
    pub best_start: usize,
}

/// Significant digits of fitted values.
pub const SIGNIFICANT: usize = 6;

/// Relative margin on the best cost within which a start counts as reaching the optimum.
pub const REACHED: f64 = 1e-3;

/// The Levenberg–Marquardt patience of `secaflex calibrate` ([`run`]): a start ends after
/// `COMMAND_PATIENCE × (groups + 1)` trial steps (240 with 11 groups) if it has not converged
/// before. On the shipped calibration the starts that reach a minimum converge within 70
/// trial steps; the few still going at 240 were going nowhere, and under the library's
/// default of 200 they made 94 % of the residual evaluations.
pub const COMMAND_PATIENCE: usize = 20;

/// Gauss–Newton steps that polish the best start's end point (see [`Problem::polish`]).
const POLISH_STEPS: usize = 6;

impl Calibration {
    /// Root mean square of the relative errors.
    pub fn rms(&self) -> f64 {
        rms(&self.rows)
    }

    /// The largest relative error (absolute value) and its row.
    pub fn max(&self) -> (f64, usize) {
        max_error(&self.rows)
    }

    /// How many starts reached the best optimum: their cost within [`REACHED`] (relative)
    /// of the best. Starts ending in the same minimum differ by the solver's stopping
    /// tolerance (1e-8 to 1e-6 relative), distinct minima by far more, so the count does not
    /// flip with the last digits of the arithmetic.
    pub fn reached_by(&self) -> usize {
        let best = self.start_costs[self.best_start].unwrap_or(f64::NAN);
        self.start_costs
            .iter()
            .flatten()
            .filter(|&&c| c <= best * (1.0 + REACHED) + 1e-14)
            .count()
    }

    /// Number of targets whose computed root has the wrong type or is missing.
    pub fn mismatches(&self) -> usize {
        self.rows.iter().filter(|r| !r.type_ok).count()
    }
}

fn rms(rows: &[Row]) -> f64 {
    (rows.iter().map(|r| r.rel_error * r.rel_error).sum::<f64>() / rows.len().max(1) as f64).sqrt()
}

fn max_error(rows: &[Row]) -> (f64, usize) {
    rows.iter()
        .enumerate()
        .map(|(i, r)| (r.rel_error.abs(), i))
        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a })
}

/// The ± pairs of a root set as values of `s²`, by modulus (a quadruple gives two).
fn pairs_s2(list: &RootList) -> Vec<(Quoted, Complex<f64>)> {
    let mut out = Vec::new();
    for &q in &list.quoted {
        match q {
            Quoted::Imaginary(x) => out.push((q, Complex::new(-x * x, 0.0))),
            Quoted::Real(x) => out.push((q, Complex::new(x * x, 0.0))),
            Quoted::Complex(a, b) => {
                let s = Complex::new(a, b);
                out.push((q, s * s));
                out.push((q, s.conj() * s.conj()));
            }
        }
    }
    out
}

/// Rows and residuals of every target (named by the paper's sets) for a report.
pub fn compare(report: &Report, targets: &[Target]) -> (Vec<Row>, Vec<f64>) {
    let entries: Vec<Entry> = targets.iter().map(Entry::from).collect();
    let lists: Vec<&RootList> = targets.iter().map(|t| t.set.of(report)).collect();
    compare_lists(&lists, &entries)
}

/// Rows and residuals of every target, `lists[i]` the computed set of `targets[i]`.
pub fn compare_lists(lists: &[&RootList], targets: &[Entry]) -> (Vec<Row>, Vec<f64>) {
    let mut rows = Vec::with_capacity(targets.len());
    let mut res = Vec::with_capacity(2 * targets.len());
    for (t, list) in targets.iter().zip(lists) {
        let pairs = pairs_s2(list);
        match pairs.get(t.rank) {
            Some(&(q, s2)) => {
                let modulus = s2.norm().sqrt();
                let arg = s2.im.abs().atan2(s2.re); // [0, π]
                let phi = match t.kind {
                    PairType::Imaginary => std::f64::consts::PI - arg,
                    PairType::Real => arg,
                };
                let type_ok = matches!(
                    (q, t.kind),
                    (Quoted::Imaginary(_), PairType::Imaginary) | (Quoted::Real(_), PairType::Real)
                );
                res.push((modulus / t.value).ln());
                res.push(if type_ok {
                    0.0
                } else {
                    phi / std::f64::consts::PI
                });
                rows.push(Row {
                    target: t.clone(),
                    computed: Some(q),
                    rel_error: modulus / t.value - 1.0,
                    type_ok,
                });
            }
            None => {
                res.push(MISSING_LOG);
                res.push(1.0);
                rows.push(Row {
                    target: t.clone(),
                    computed: None,
                    rel_error: f64::NAN,
                    type_ok: false,
                });
            }
        }
    }
    (rows, res)
}

/// Default bounds of a free parameter of kind `kind` with spec value `v` (README,
/// "Calibration"): one decade each way for masses, inertias, stiffnesses and factors
/// (`[v/10, 10 v]`; for a spec value 0: masses `[1e-3, 100]` kg, inertias `[1e-6, 10]` kg m²,
/// factors `[0.01, 10]`); body positions `v ± 0.1 m`, kept on the rigid piece the body rides
/// on; other kinds need explicit bounds.
pub fn default_bounds(kind: ParamKind, v: f64) -> Option<(f64, f64)> {
    match kind {
        ParamKind::Mass
        | ParamKind::Inertia
        | ParamKind::Factor
        | ParamKind::Stiffness
        | ParamKind::BendingStiffness
            if v > 0.0 =>
        {
            Some((v / 10.0, v * 10.0))
        }
        ParamKind::Mass => Some((1e-3, 100.0)),
        ParamKind::Inertia => Some((1e-6, 10.0)),
        ParamKind::Factor => Some((1e-2, 10.0)),
        ParamKind::Length if v > 0.0 => Some(((v - 0.1).max(v / 2.0), v + 0.1)),
        _ => None,
    }
}

/// A bad free parameter group: the message names it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct Usage(pub String);

/// Parses `NAME[,NAME…][=LO:HI]` into a group, with the spec's values and default bounds.
/// `springs` fixes where the fictitious springs cut the links (body positions stay on their
/// rigid piece).
pub fn parse_free(arm: &Arm, springs: usize, s: &str) -> Result<FreeGroup, Usage> {
    let (names, bounds) = match s.split_once('=') {
        Some((n, b)) => (n, Some(b)),
        None => (s, None),
    };
    let names: Vec<String> = names.split(',').map(|n| n.trim().to_string()).collect();
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(Usage(format!("{s}: {n} is named more than once")));
        }
    }
    let mut kind = None;
    let mut spec_value = 0.0;
    for n in &names {
        let Some(id) = arm.param(n) else {
            return Err(Usage(format!(
                "{s}: unknown parameter {n:?}; parameters are: {}",
                arm.params
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        };
        let p = &arm.params[id.0];
        if p.kind == ParamKind::Angle {
            return Err(Usage(format!(
                "{s}: {n} is a configuration angle, not a model parameter; the targets file sets it"
            )));
        }
        match kind {
            None => {
                kind = Some(p.kind);
                spec_value = p.default;
            }
            Some(k) if k != p.kind => {
                return Err(Usage(format!(
                    "{s}: a group shares one value, and {n} ({}) is not of the same kind as {} ({})",
                    p.kind.unit(),
                    names[0],
                    k.unit()
                )));
            }
            Some(_) => {}
        }
    }
    let kind = kind.ok_or_else(|| Usage(format!("{s}: no parameter name")))?;
    let (mut lower, mut upper) = match bounds {
        Some(b) => {
            let (lo, hi) = b
                .split_once(':')
                .ok_or_else(|| Usage(format!("{s}: bounds must be LO:HI, got {b:?}")))?;
            let num = |x: &str| -> Result<f64, Usage> {
                x.trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| Usage(format!("{s}: {x:?} is not a finite number")))
            };
            let (lo, hi) = (num(lo)?, num(hi)?);
            // A bound is a value the parameters may take: the spec's rule applies to it.
            for n in &names {
                for v in [lo, hi] {
                    arm.check_value(n, v)
                        .map_err(|e| Usage(format!("{s}: {e}")))?;
                }
            }
            (lo, hi)
        }
        None => default_bounds(kind, spec_value).ok_or_else(|| {
            Usage(format!(
                "{s}: no default bounds for a spec value of {spec_value} {}; give them as {}=LO:HI",
                kind.unit(),
                names.join(",")
            ))
        })?,
    };
    if kind == ParamKind::Length {
        // Keep each body on its rigid piece (its attachment is fixed at derivation time).
        for n in &names {
            if let Some((lo, hi)) = piece_of(arm, springs, n) {
                if bounds.is_some() && (lower < lo || upper > hi) {
                    return Err(Usage(format!(
                        "{s}: {n} must stay on its rigid piece, [{lo}, {hi}] m with {springs} springs per link"
                    )));
                }
                lower = lower.max(lo);
                upper = upper.min(hi);
            }
        }
    }
    if !(lower > 0.0 && upper > lower) {
        return Err(Usage(format!(
            "{s}: bounds must satisfy 0 < LO < HI (parameters are fitted in log space), got [{lower}, {upper}]"
        )));
    }
    Ok(FreeGroup {
        names,
        lower,
        upper,
        spec_value,
    })
}

/// The abscissae between which the body whose position parameter is `name` stays on the
/// rigid piece its spec position puts it on (positions along the link only; `None` for other
/// parameters).
fn piece_of(arm: &Arm, springs: usize, name: &str) -> Option<(f64, f64)> {
    let id = arm.param(name)?;
    let body = arm.bodies.iter().find(|b| b.position_params[0] == id)?;
    let link = &arm.links[body.link];
    let cuts: Vec<f64> = modelgen::technique::fictitious::spring_fractions(springs)
        .iter()
        .map(|f| link.beam_start() + f * link.length)
        .collect();
    let x = body.position[0];
    let lo = cuts.iter().copied().filter(|&c| c <= x).fold(0.0, f64::max);
    let hi = cuts
        .iter()
        .copied()
        .filter(|&c| c > x)
        .fold(f64::INFINITY, f64::min);
    // Strictly inside the next cut: a body exactly at a cut rides on the outer piece.
    Some((lo, hi * (1.0 - 1e-9)))
}

/// True when two poses are the same (angles compared bit for bit).
fn same_pose(a: &[(String, f64)], b: &[(String, f64)]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.0 == y.0 && x.1.to_bits() == y.1.to_bits())
}

/// A set named by its joints and sensor, computed on the chain (any number of joints).
fn chain_set(chain: &ChainSystem, set: &SetRef, tol: &Tolerances) -> Result<RootList, Error> {
    let joint = |sys: &ChainSystem, name: &str| {
        sys.joint(name)
            .ok_or_else(|| Error::Request(format!("the model has no free joint {name:?}")))
    };
    let lock = |locked: &[String]| -> Result<ChainSystem, Error> {
        let idx = locked
            .iter()
            .map(|n| joint(chain, n))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(chain.locked(&idx))
    };
    match set {
        SetRef::Paper(s) => Err(Error::Request(format!(
            "set {:?} needs the 2-joint data sheet",
            s.name()
        ))),
        SetRef::FreeModes { locked } => Ok(lock(locked)?.free_modes(tol)?),
        SetRef::Transfer {
            input,
            output,
            locked,
        } => {
            let sys = lock(locked)?;
            let i = joint(&sys, input)?;
            let o = sys.output(output).ok_or_else(|| {
                Error::Request(format!(
                    "the model has no sensor {output:?} with these joints locked"
                ))
            })?;
            Ok(sys.transfer_zeros(i, o, tol)?)
        }
    }
}

/// The names a targets file may use for `model` of `arm`: its joints, its sensors and the
/// joint each reads, its configuration angles, and whether it has the paper's data sheet.
pub fn vocabulary(arm: &Arm, model: &DynamicModel) -> Vocabulary {
    let chain = model.chain_with(&model.params);
    Vocabulary {
        outputs: chain
            .outputs
            .iter()
            .map(|o| (o.name.clone(), o.joint))
            .collect(),
        paper: chain.joint_names.len() == 2 && model.system().is_ok(),
        joints: chain.joint_names,
        angles: arm
            .params
            .iter()
            .filter(|p| p.kind == ParamKind::Angle)
            .map(|p| p.name.clone())
            .collect(),
    }
}

/// The model, targets and free groups of a fit, and how to evaluate them.
#[derive(Debug, Clone)]
pub struct Problem<'a> {
    model: &'a DynamicModel,
    /// The model's matrices compiled once for the many evaluations of a fit.
    compiled: CompiledModel,
    targets: TargetFile,
    groups: &'a [FreeGroup],
    tol: Tolerances,
    /// The generated model the sets are computed on, when one serves the fit (see
    /// [`FixedPath::serving`]); `None`: the evaluator (`compiled`).
    fixed: Option<FixedPath>,
}

/// One configuration of a fit at some values: what its sets are computed from.
enum At {
    /// The evaluator's matrices and values.
    Runtime(modelgen::Matrices, ParamValues),
    /// The generated model's values.
    Fixed(crate::calibrate::fixed::Params),
}

impl<'a> Problem<'a> {
    /// A fit of `groups` of `model` to `targets` (a [`TargetFile`], or [`Targets`] named by
    /// the paper's sets).
    ///
    /// [`Targets`]: crate::calibrate::targets::Targets
    ///
    /// The sets are computed on the runtime evaluator (any spec, any parameter); see
    /// [`Problem::generated`] for the fixed-size path.
    pub fn new(
        model: &'a DynamicModel,
        targets: impl Into<TargetFile>,
        groups: &'a [FreeGroup],
    ) -> Self {
        Problem {
            model,
            compiled: CompiledModel::new(&model.model),
            targets: targets.into(),
            groups,
            tol: Tolerances::default(),
            fixed: None,
        }
    }

    /// [`Problem::new`] with the starts run on a generated fixed-size model when one serves
    /// the fit ([`FixedPath::serving`]: the same matrices as the evaluator's), on the
    /// evaluator otherwise; what `secaflex calibrate` uses. Both give the same roots to
    /// round-off, which moves the starts' end points in their last digits; the best one is
    /// then polished, and the table and the uncertainty computed, on the evaluator
    /// ([`Problem::fit`]), so the written values and 1-σ do not depend on the path.
    pub fn generated(
        model: &'a DynamicModel,
        targets: impl Into<TargetFile>,
        groups: &'a [FreeGroup],
    ) -> Self {
        let mut problem = Problem::new(model, targets, groups);
        problem.fixed = problem.fixed_path().ok();
        problem
    }

    /// This fit with its sets computed on the evaluator.
    fn on_evaluator(&self) -> Problem<'a> {
        Problem {
            fixed: None,
            ..self.clone()
        }
    }

    /// The generated model the sets are computed on (its name), or `None` for the evaluator.
    pub fn fixed_model(&self) -> Option<&'static str> {
        self.fixed.as_ref().map(|f| f.name)
    }

    /// The generated model that serves this fit, checked against the evaluator at the spec's
    /// values and at the corners of the groups' bounds (all low, all high, alternating), in
    /// every configuration of the targets; `Err` says why none serves.
    pub fn fixed_path(&self) -> Result<FixedPath, String> {
        let spec: Vec<f64> = self.groups.iter().map(|g| g.spec_value).collect();
        let corner = |odd: bool| -> Vec<f64> {
            let side = |i: usize, g: &FreeGroup| {
                if (i % 2 == 1) == odd {
                    g.upper
                } else {
                    g.lower
                }
            };
            self.groups
                .iter()
                .enumerate()
                .map(|(i, g)| side(i, g))
                .collect()
        };
        let lower: Vec<f64> = self.groups.iter().map(|g| g.lower).collect();
        let upper: Vec<f64> = self.groups.iter().map(|g| g.upper).collect();
        let mut samples = Vec::new();
        for (k, t) in self.targets.targets.iter().enumerate() {
            let pose = &t.pose;
            if self.targets.targets[..k]
                .iter()
                .any(|u| same_pose(&u.pose, pose))
            {
                continue;
            }
            for values in [&spec, &lower, &upper, &corner(false), &corner(true)] {
                samples.push(self.params_at(values, pose).map_err(|e| e.to_string())?);
            }
        }
        let m = &self.model.model;
        let base = self.params(&spec).map_err(|e| e.to_string())?;
        FixedPath::serving(m.technique, m.joints, &self.compiled, &base, &samples)
    }

    /// The configuration `pose` at `values`, on the path that serves the fit.
    fn at(&self, values: &[f64], pose: &[(String, f64)]) -> Result<At, Error> {
        let Some(f) = &self.fixed else {
            let p = self.params_at(values, pose)?;
            return Ok(At::Runtime(self.compiled.evaluate(&p), p));
        };
        use crate::model::generated::GeneratedParams as _;
        let bad = || Error::Request("calibrate: a parameter value is not finite".into());
        if !values.iter().all(|v| v.is_finite()) {
            return Err(bad());
        }
        let mut p = f.base;
        let mut set = |name: &str, v: f64| {
            p.set_param(name, v)
                .then_some(())
                .ok_or_else(|| Error::Request(format!("calibrate: no parameter {name:?}")))
        };
        if let Some(deg) = self.targets.theta2_deg {
            set("theta2", deg.to_radians())?;
        }
        for (name, deg) in pose {
            set(name, deg.to_radians())?;
        }
        for (g, &v) in self.groups.iter().zip(values) {
            for n in &g.names {
                set(n, v)?;
            }
        }
        Ok(At::Fixed(p))
    }

    /// The data sheet of a configuration.
    fn report_at(&self, at: &At) -> Result<Report, Error> {
        match at {
            At::Runtime(mats, p) => self.model.report_of(mats.clone(), p, &self.tol),
            At::Fixed(p) => self.fixed_ref()?.report(p, &self.tol),
        }
    }

    /// The chain system of a configuration.
    fn chain_at(&self, at: &At) -> Result<ChainSystem, Error> {
        Ok(match at {
            At::Runtime(mats, _) => self.model.chain_of(mats.clone()),
            At::Fixed(p) => self.model.chain_of(self.fixed_ref()?.matrices(p)),
        })
    }

    fn fixed_ref(&self) -> Result<&FixedPath, Error> {
        self.fixed
            .as_ref()
            .ok_or_else(|| Error::Request("calibrate: no generated model serves".into()))
    }

    /// The parameter values with the groups set to `values` (and θ2 from the targets).
    pub fn params(&self, values: &[f64]) -> Result<ParamValues, Error> {
        self.params_at(values, &[])
    }

    /// [`Problem::params`] in the configuration `pose` (angles in degrees, by name).
    pub fn params_at(&self, values: &[f64], pose: &[(String, f64)]) -> Result<ParamValues, Error> {
        let mut p = self.model.params.clone();
        if let Some(deg) = self.targets.theta2_deg {
            p.set("theta2", deg.to_radians())?;
        }
        for (name, deg) in pose {
            p.set(name, deg.to_radians())?;
        }
        for (g, &v) in self.groups.iter().zip(values) {
            for n in &g.names {
                p.set(n, v)?;
            }
        }
        Ok(p)
    }

    /// The data sheet at `values`.
    pub fn report(&self, values: &[f64]) -> Result<Report, Error> {
        self.report_at(&self.at(values, &[])?)
    }

    /// The computed set of every target at `values`: per configuration, the data sheet when
    /// a target names a paper set, the chain's free modes and transfer zeros otherwise (each
    /// set computed once).
    pub fn sets(&self, values: &[f64]) -> Result<Vec<RootList>, Error> {
        let entries = &self.targets.targets;
        let mut out: Vec<Option<RootList>> = vec![None; entries.len()];
        for first in 0..entries.len() {
            if out[first].is_some() {
                continue;
            }
            let pose = &entries[first].pose;
            let here: Vec<usize> = (first..entries.len())
                .filter(|&i| same_pose(&entries[i].pose, pose))
                .collect();
            let at = self.at(values, pose)?;
            let paper = here
                .iter()
                .any(|&i| matches!(entries[i].set, SetRef::Paper(_)));
            let report = if paper {
                Some(self.report_at(&at)?)
            } else {
                None
            };
            // The chain only when a set of this pose needs it.
            let mut chain: Option<ChainSystem> = None;
            for (k, &i) in here.iter().enumerate() {
                let set = &entries[i].set;
                // The same set at an earlier target of this pose: computed there.
                let done = here[..k].iter().find(|&&j| entries[j].set == *set);
                let list = match done.and_then(|&j| out[j].clone()) {
                    Some(list) => list,
                    None => match (set, &report) {
                        (SetRef::Paper(s), Some(r)) => s.of(r).clone(),
                        _ => {
                            if chain.is_none() {
                                chain = Some(self.chain_at(&at)?);
                            }
                            let c = chain.as_ref().ok_or_else(|| {
                                Error::Request("calibrate: no chain system".into())
                            })?;
                            chain_set(c, set, &self.tol)?
                        }
                    },
                };
                out[i] = Some(list);
            }
        }
        out.into_iter()
            .map(|l| {
                l.ok_or_else(|| Error::Request("calibrate: a target's set was not computed".into()))
            })
            .collect()
    }

    /// Rows and residuals at `values`.
    pub fn evaluate(&self, values: &[f64]) -> Result<(Vec<Row>, Vec<f64>), Error> {
        let sets = self.sets(values)?;
        let lists: Vec<&RootList> = sets.iter().collect();
        Ok(compare_lists(&lists, &self.targets.targets))
    }

    fn residuals_z(&self, z: &[f64]) -> DVector<f64> {
        let values: Vec<f64> = z.iter().map(|x| x.exp()).collect();
        match self.evaluate(&values) {
            Ok((_, r)) => DVector::from_vec(r),
            Err(_) => DVector::from_element(2 * self.targets.targets.len(), FAILED),
        }
    }

    fn bounds_z(&self) -> Vec<(f64, f64)> {
        self.groups
            .iter()
            .map(|g| (g.lower.ln(), g.upper.ln()))
            .collect()
    }

    fn z_of_u(&self, u: &[f64]) -> Vec<f64> {
        self.bounds_z()
            .iter()
            .zip(u)
            .map(|(&(a, b), &u)| a + (b - a) * 0.5 * (1.0 + u.sin()))
            .collect()
    }

    fn u_of_z(&self, z: &[f64]) -> Vec<f64> {
        self.bounds_z()
            .iter()
            .zip(z)
            .map(|(&(a, b), &z)| {
                std::f64::consts::PI - (2.0 * (z - a) / (b - a) - 1.0).clamp(-1.0, 1.0).asin()
            })
            .collect()
    }

    /// `∂r/∂z` by central differences of step `h`.
    fn jacobian_z(&self, z: &[f64], h: f64) -> DMatrix<f64> {
        let m = 2 * self.targets.targets.len();
        let mut j = DMatrix::zeros(m, z.len());
        for k in 0..z.len() {
            let mut zp = z.to_vec();
            let mut zm = z.to_vec();
            zp[k] += h;
            zm[k] -= h;
            let d = (self.residuals_z(&zp) - self.residuals_z(&zm)) / (2.0 * h);
            j.set_column(k, &d);
        }
        j
    }

    /// Runs the fit: Levenberg–Marquardt from every start, the best end point polished
    /// ([`Problem::polish`]) and rounded to [`SIGNIFICANT`] digits, the table and the
    /// uncertainty at the rounded values, the last three on the evaluator.
    pub fn fit(&self, opts: &Options) -> Result<Calibration, Error> {
        self.fit_with(opts, &mut crate::no_progress)
    }

    /// [`Problem::fit`], reporting each start done and the best cost so far to `progress`.
    pub fn fit_with(
        &self,
        opts: &Options,
        progress: &mut dyn FnMut(&crate::Progress),
    ) -> Result<Calibration, Error> {
        let n = self.groups.len();
        if n == 0 {
            return Err(Error::Request("calibrate: no free parameter".into()));
        }
        let bz = self.bounds_z();
        let mut rng = Lcg(opts.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0x5EC4_F1E7);
        let total = opts.starts.max(1);
        // Every start's point first, in start order: the generator's sequence is that of one
        // start after the other, whichever core runs which start.
        let z0s: Vec<Vec<f64>> = (0..total)
            .map(|s| {
                if s == 0 {
                    self.groups
                        .iter()
                        .zip(&bz)
                        .map(|(g, &(a, b))| {
                            if g.spec_value > 0.0 {
                                g.spec_value.ln().clamp(a, b)
                            } else {
                                0.5 * (a + b)
                            }
                        })
                        .collect()
                } else {
                    bz.iter().map(|&(a, b)| a + (b - a) * rng.next()).collect()
                }
            })
            .collect();
        let mut best: Option<(f64, Vec<f64>, usize)> = None;
        let mut start_costs = Vec::new();
        self.run_starts(&z0s, opts.patience, &mut |s, z, r| {
            let cost = r.norm_squared();
            if r.iter().all(|&x| x == FAILED) || !cost.is_finite() {
                start_costs.push(None);
            } else {
                start_costs.push(Some(cost));
                if best.as_ref().is_none_or(|(c, ..)| cost < *c) {
                    best = Some((cost, z, s));
                }
            }
            progress(&crate::Progress {
                done: s + 1,
                total,
                note: best
                    .as_ref()
                    .map_or(String::new(), |(c, ..)| format!("best cost {c:.3e}")),
            });
        });
        let (_, z, best_start) = best.ok_or_else(|| {
            Error::Request("calibrate: the analysis failed at every start".into())
        })?;
        // The end point polished, rounded as written to specs, and reported at the rounded
        // values on the evaluator: what the written spec gives, whichever path ran the starts.
        let runtime = self.on_evaluator();
        let z = runtime.polish(z);
        let values: Vec<f64> = z.iter().map(|x| round_sig(x.exp(), SIGNIFICANT)).collect();
        let zr: Vec<f64> = values.iter().map(|v| v.ln()).collect();
        let (rows, res) = runtime.evaluate(&values)?;
        let (sigma_z, correlation, covariance) = runtime.uncertainty(&zr, &res);
        let sigma = sigma_z
            .iter()
            .zip(&values)
            .map(|(s, v)| s.map(|s| s * v))
            .collect();
        Ok(Calibration {
            groups: self.groups.to_vec(),
            values,
            sigma,
            correlation,
            covariance,
            rows,
            start_costs,
            best_start,
        })
    }

    /// The best start's end point `z` refined by Gauss–Newton steps `z ← z − J⁺ r` (`J` by
    /// central differences, directions the targets do not see left alone), each kept only
    /// when it stays within the bounds and does not raise the cost beyond round-off.
    ///
    /// Levenberg–Marquardt stops where its trust region can no longer tell a better cost
    /// from round-off: starts ending in the same minimum agree on their cost to ~1e-11 but on
    /// the parameters only to ~1e-7 relative, enough to flip the 6th significant digit
    /// written to the spec with the path a start took. A Gauss–Newton step solves for the
    /// minimum from the residuals themselves, not from cost comparisons, so the values
    /// written hang neither on which start was best nor on the path it took.
    fn polish(&self, mut z: Vec<f64>) -> Vec<f64> {
        let bz = self.bounds_z();
        let mut r = self.residuals_z(&z);
        let mut cost = r.norm_squared();
        for _ in 0..POLISH_STEPS {
            let j = self.jacobian_z(&z, 1e-5);
            let svd = j.svd(true, true);
            let eps = 1e-10 * svd.singular_values.max();
            let Ok(step) = svd.solve(&r, eps) else {
                break;
            };
            let next: Vec<f64> = z.iter().zip(step.iter()).map(|(a, d)| a - d).collect();
            if !next
                .iter()
                .zip(&bz)
                .all(|(&x, &(a, b))| x.is_finite() && x > a && x < b)
            {
                break;
            }
            let rn = self.residuals_z(&next);
            let cn = rn.norm_squared();
            if cn.is_nan() || cn > cost * (1.0 + 1e-9) {
                break;
            }
            let small = step.amax() < 1e-12;
            (z, r, cost) = (next, rn, cn);
            if small {
                break;
            }
        }
        z
    }

    /// Levenberg–Marquardt from `z0`: the end point and its residuals.
    fn run_start(&self, z0: &[f64], patience: usize) -> (Vec<f64>, DVector<f64>) {
        let lm = LmProblem {
            problem: self,
            u: DVector::from_vec(self.u_of_z(z0)),
        };
        let (done, _report) = levenberg_marquardt::LevenbergMarquardt::new()
            .with_patience(patience)
            .minimize(lm);
        let z = self.z_of_u(done.u.as_slice());
        let r = self.residuals_z(&z);
        (z, r)
    }

    /// Runs [`Problem::run_start`] from each of `z0s`, the starts spread over the available
    /// cores; `done` is called on this thread with each start's index, end point and
    /// residuals, in start order (so that the result does not depend on the threads).
    fn run_starts(
        &self,
        z0s: &[Vec<f64>],
        patience: usize,
        done: &mut dyn FnMut(usize, Vec<f64>, DVector<f64>),
    ) {
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .clamp(1, z0s.len().max(1));
        let next = AtomicUsize::new(0);
        let (tx, rx) = mpsc::channel();
        std::thread::scope(|scope| {
            for _ in 0..threads {
                let (tx, next) = (tx.clone(), &next);
                scope.spawn(move || loop {
                    let s = next.fetch_add(1, AtomicOrdering::Relaxed);
                    if s >= z0s.len() || tx.send((s, self.run_start(&z0s[s], patience))).is_err() {
                        break;
                    }
                });
            }
            drop(tx);
            let mut pending = BTreeMap::new();
            let mut in_order = 0;
            for (s, out) in rx {
                pending.insert(s, out);
                while let Some((z, r)) = pending.remove(&in_order) {
                    done(in_order, z, r);
                    in_order += 1;
                }
            }
        });
    }

    /// 1-σ of each `z = ln p`, the strongest correlation of each group and the covariance of
    /// `z` (`None` when a group is undetermined).
    #[allow(clippy::type_complexity)]
    fn uncertainty(
        &self,
        z: &[f64],
        res: &[f64],
    ) -> (
        Vec<Option<f64>>,
        Vec<Option<(usize, f64)>>,
        Option<DMatrix<f64>>,
    ) {
        let n = z.len();
        let m = self.targets.targets.len();
        if m <= n {
            return (vec![None; n], vec![None; n], None);
        }
        let j = self.jacobian_z(z, 1e-5);
        let s2 = res.iter().map(|r| r * r).sum::<f64>() / (m - n) as f64;
        let Some((cov, undetermined)) = covariance::of_jacobian(&j, s2) else {
            return (vec![None; n], vec![None; n], None);
        };
        let sigma: Vec<Option<f64>> = (0..n)
            .map(|i| (!undetermined[i]).then(|| cov[(i, i)].max(0.0).sqrt()))
            .collect();
        let corr = (0..n)
            .map(|i| {
                (0..n)
                    .filter(|&k| k != i && sigma[i].is_some() && sigma[k].is_some())
                    .map(|k| {
                        (
                            k,
                            cov[(i, k)] / (cov[(i, i)] * cov[(k, k)]).sqrt().max(1e-300),
                        )
                    })
                    .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            })
            .collect();
        let full = (!undetermined.contains(&true)).then_some(cov);
        (sigma, corr, full)
    }
}

/// The Levenberg–Marquardt view of a [`Problem`]: unconstrained `u`.
struct LmProblem<'p, 'a> {
    problem: &'p Problem<'a>,
    u: DVector<f64>,
}

impl levenberg_marquardt::LeastSquaresProblem<f64, Dyn, Dyn> for LmProblem<'_, '_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, u: &DVector<f64>) {
        self.u.copy_from(u);
    }

    fn params(&self) -> DVector<f64> {
        self.u.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        Some(
            self.problem
                .residuals_z(&self.problem.z_of_u(self.u.as_slice())),
        )
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let h = 1e-6;
        let n = self.u.len();
        let m = 2 * self.problem.targets.targets.len();
        let mut j = DMatrix::zeros(m, n);
        for k in 0..n {
            let mut up = self.u.clone();
            let mut um = self.u.clone();
            up[k] += h;
            um[k] -= h;
            let rp = self
                .problem
                .residuals_z(&self.problem.z_of_u(up.as_slice()));
            let rm = self
                .problem
                .residuals_z(&self.problem.z_of_u(um.as_slice()));
            j.set_column(k, &((rp - rm) / (2.0 * h)));
        }
        Some(j)
    }
}

/// Deterministic pseudo-random numbers in [0, 1) (Knuth's MMIX LCG).
#[derive(Debug, Clone)]
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `x` rounded to `digits` significant digits.
pub fn round_sig(x: f64, digits: usize) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    format!("{:.*e}", digits.saturating_sub(1), x)
        .parse()
        .unwrap_or(x)
}

/// A value as written to a spec: plain decimal, exponent form below 1e-3.
pub fn spec_number(x: f64) -> String {
    if x != 0.0 && x.abs() < 1e-3 {
        let s = format!("{x:e}");
        // `1.5e-5` is a valid TOML float; make sure there is a fraction (`1e-5` → `1.0e-5`).
        match s.split_once('e') {
            Some((m, e)) if !m.contains('.') => format!("{m}.0e{e}"),
            _ => s,
        }
    } else {
        let s = format!("{x}");
        if s.contains('.') {
            s
        } else {
            format!("{s}.0")
        }
    }
}

fn quoted_cell(q: Option<Quoted>) -> String {
    match q {
        Some(Quoted::Imaginary(x)) => format!("±{x:.3}j"),
        Some(Quoted::Real(x)) => format!("±{x:.3}"),
        Some(Quoted::Complex(a, b)) => format!("±{a:.2}±{b:.2}j"),
        None => "(none)".to_string(),
    }
}

fn target_cell(t: &Entry) -> String {
    match t.kind {
        PairType::Imaginary => format!("±{:.2}j", t.value),
        PairType::Real => format!("±{:.2}", t.value),
    }
}

/// The residual table of `rows` (one line per target, then rms and max).
pub fn rows_table(rows: &[Row]) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "  {:<26} {:>4} {:>10} {:>14} {:>9}  type",
        "set", "rank", "target", "fitted", "error"
    );
    for r in rows {
        let _ = writeln!(
            o,
            "  {:<26} {:>4} {:>10} {:>14} {:>9}  {}",
            r.target.label(),
            r.target.rank + 1,
            target_cell(&r.target),
            quoted_cell(r.computed),
            if r.rel_error.is_finite() {
                format!("{:+.3} %", 100.0 * r.rel_error)
            } else {
                "—".to_string()
            },
            if r.type_ok {
                "ok".to_string()
            } else {
                format!("MISMATCH (want {})", r.target.kind.name())
            }
        );
    }
    let (mx, i) = max_error(rows);
    let mismatches = rows.iter().filter(|r| !r.type_ok).count();
    let _ = writeln!(
        o,
        "  rms error {:.3} %, max {:.3} % ({} rank {}), type mismatches: {mismatches}",
        100.0 * rms(rows),
        100.0 * mx,
        rows.get(i).map_or(String::new(), |r| r.target.label()),
        rows.get(i).map_or(0, |r| r.target.rank + 1)
    );
    o
}

/// The parameter table: each group with its spec value, fitted value, 1-σ and bounds.
pub fn params_table(c: &Calibration, arm: &Arm) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "  {:<46} {:>11} {:>11} {:>22}  {:<22} unit",
        "parameter", "spec", "fitted", "1-σ", "bounds"
    );
    for (i, g) in c.groups.iter().enumerate() {
        let v = c.values[i];
        let unit = arm
            .param(&g.names[0])
            .map_or("", |id| arm.params[id.0].kind.unit());
        let sigma = match c.sigma[i] {
            Some(s) => format!("±{} ({:.2} %)", fmt_sig(s), 100.0 * s / v),
            None => "undetermined".to_string(),
        };
        let at_bound = if v <= g.lower * (1.0 + 1e-3) || v >= g.upper * (1.0 - 1e-3) {
            " AT BOUND"
        } else {
            ""
        };
        let corr = match c.correlation[i] {
            Some((k, r)) if r.abs() > 0.9 => {
                format!("  (ρ = {r:+.3} with {})", c.groups[k].label())
            }
            _ => String::new(),
        };
        let _ = writeln!(
            o,
            "  {:<46} {:>11} {:>11} {:>22}  {:<22} {unit}{at_bound}{corr}",
            g.label(),
            fmt_sig(g.spec_value),
            fmt_sig(v),
            sigma,
            format!("[{}, {}]", fmt_sig(g.lower), fmt_sig(g.upper)),
        );
    }
    o
}

fn fmt_sig(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if x.abs() >= 1e-3 && x.abs() < 1e5 {
        let s = format!("{}", round_sig(x, 4));
        s
    } else {
        format!("{:.3e}", x)
    }
}

/// Writes the calibrated spec: `text` (the spec `arm` was parsed from) with the value of every
/// fitted parameter replaced in place, each such line's comment marked `FITTED (was …)`, the
/// top-level `description` replaced by `note`, and `header` (comment lines) on top. Every other byte,
/// comments included, is kept.
pub fn write_spec(
    text: &str,
    arm: &Arm,
    fitted: &[(String, f64)],
    header: &str,
    note: &str,
) -> Result<String, Error> {
    // (span, new text, key, old text)
    let mut edits: Vec<(std::ops::Range<usize>, String, String, String)> = Vec::new();
    for (name, v) in fitted {
        let id = arm
            .param(name)
            .ok_or_else(|| Error::Request(format!("no parameter {name:?}")))?;
        let p = &arm.params[id.0];
        let span = p.source.clone().ok_or_else(|| {
            Error::Request(format!(
                "{}: {name} cannot be written back: the spec has no single key holding it (write it explicitly in the spec, e.g. the key with its default)",
                arm.file.display()
            ))
        })?;
        let old = text.get(span.clone()).unwrap_or("").to_string();
        let value = if p.kind == ParamKind::Angle {
            v.to_degrees()
        } else {
            *v
        };
        let key = name.rsplit('.').next().unwrap_or(name).to_string();
        edits.push((span, spec_number(value), key, old));
    }
    edits.sort_by_key(|e| e.0.start);
    let mut out = String::new();
    out.push_str(header);
    let old_header = previous_header(text);
    let mut pos = 0;
    let mut in_tables = false;
    for line in text.split_inclusive('\n') {
        let (start, end) = (pos, pos + line.len());
        pos = end;
        if end <= old_header {
            // The header of an earlier calibration of this file: replaced, not stacked.
            continue;
        }
        let trimmed = line.trim_start();
        if trimmed.starts_with('[') {
            in_tables = true;
        }
        if !in_tables && trimmed.starts_with("description") {
            if let Some((k, rest)) = line.split_once('=') {
                if let (Some(a), Some(b)) = (rest.find('"'), rest.rfind('"')) {
                    if b > a {
                        let _ = write!(out, "{k}= \"{note}\"{}", &rest[b + 1..]);
                        continue;
                    }
                }
            }
        }
        let here: Vec<_> = edits
            .iter()
            .filter(|e| e.0.start >= start && e.0.end <= end)
            .collect();
        if here.is_empty() {
            out.push_str(line);
            continue;
        }
        let mut new = String::new();
        let mut at = start;
        for e in &here {
            new.push_str(&text[at..e.0.start]);
            new.push_str(&e.1);
            at = e.0.end;
        }
        let tail = &text[at..end];
        let mark = format!(
            "FITTED ({})",
            here.iter()
                .map(|e| format!("{} was {}", e.2, e.3))
                .collect::<Vec<_>>()
                .join(", ")
        );
        match tail.find('#') {
            Some(h) => {
                let after = tail[h + 1..].strip_prefix(' ').unwrap_or(&tail[h + 1..]);
                // An earlier calibration's mark is replaced, not stacked.
                let after = match after.strip_prefix("FITTED (") {
                    Some(rest) => rest
                        .split_once(')')
                        .map_or(after, |(_, r)| r.strip_prefix(';').unwrap_or(r))
                        .trim_start(),
                    None => after,
                };
                let _ = write!(new, "{}# {mark}; {after}", &tail[..h]);
            }
            None => {
                let body = tail.trim_end_matches(['\n', '\r']);
                let _ = write!(new, "{body}  # {mark}{}", &tail[body.len()..]);
            }
        }
        out.push_str(&new);
    }
    Ok(out)
}

/// The first line of the header [`run`] writes.
const HEADER_START: &str = "# CALIBRATED by `secaflex calibrate` from ";
/// The start of the header's last line (a blank line follows it).
const HEADER_END: &str = "# Everything else, comments included, is ";

/// The length in bytes of the calibration header `text` starts with (0 when it has none):
/// calibrating a calibrated spec in place replaces its header.
fn previous_header(text: &str) -> usize {
    if !text.starts_with(HEADER_START) {
        return 0;
    }
    let mut pos = 0;
    let mut lines = text.split_inclusive('\n');
    for line in lines.by_ref() {
        pos += line.len();
        if line.starts_with(HEADER_END) {
            if let Some(blank) = lines.next().filter(|l| l.trim().is_empty()) {
                pos += blank.len();
            }
            return pos;
        }
        if !line.starts_with('#') {
            return 0;
        }
    }
    0
}

/// What to calibrate: the spec, the targets, the free parameter groups (`NAME[,NAME...][=LO:HI]`,
/// see [`parse_free`]), where to write the calibrated spec, the starts and their seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// The spec whose parameters are fitted (evaluated at runtime).
    pub spec: std::path::PathBuf,
    /// The targets file.
    pub targets: std::path::PathBuf,
    /// The free parameter groups.
    pub free: Vec<String>,
    /// Where to write the calibrated spec.
    pub out: Option<std::path::PathBuf>,
    /// Number of starts.
    pub starts: usize,
    /// Seed of the start draws.
    pub seed: u64,
    /// How to re-run the calibration, written into the calibrated spec's header.
    pub rerun: String,
}

/// Why a calibration failed: a bad free parameter group (the [`Usage`] message names the
/// group) or a spec, targets or analysis error.
#[derive(Debug)]
pub enum RunError {
    /// A bad free parameter group.
    Free(Usage),
    /// A spec, targets or analysis error.
    Model(Error),
}

impl From<Error> for RunError {
    fn from(e: Error) -> Self {
        RunError::Model(e)
    }
}

impl From<Usage> for RunError {
    fn from(e: Usage) -> Self {
        RunError::Free(e)
    }
}

/// Runs a calibration: the text to print (and the calibrated spec written to `out`).
pub fn run(a: &Request) -> Result<String, RunError> {
    run_with(a, &mut crate::no_progress)
}

/// [`run`], reporting each start done to `progress`.
pub fn run_with(
    a: &Request,
    progress: &mut dyn FnMut(&crate::Progress),
) -> Result<String, RunError> {
    let text = modelgen::spec::read_text(&a.spec).map_err(|e| {
        Error::Spec(modelgen::Error::Io {
            file: a.spec.clone(),
            message: e.to_string(),
        })
    })?;
    let arm = modelgen::parse_str(&a.spec, &text).map_err(Error::from)?;
    // The model the file asks for, then the file again with its names checked against it.
    let choice = crate::calibrate::targets::parse_file(&a.targets).map_err(Error::from)?;
    let springs = match choice.technique {
        modelgen::Technique::Fictitious { springs } => springs,
        _ => 0,
    };
    let groups = a
        .free
        .iter()
        .map(|f| parse_free(&arm, springs, f))
        .collect::<Result<Vec<_>, _>>()?;
    for (i, g) in groups.iter().enumerate() {
        for n in &g.names {
            if let Some(h) = groups[..i].iter().find(|h| h.names.contains(n)) {
                return Err(RunError::Free(Usage(format!(
                    "{}: {n} is already free in {}",
                    g.label(),
                    h.label()
                ))));
            }
        }
    }
    let model = DynamicModel::new_with(&arm, choice.technique, choice.joints)?;
    let vocabulary = vocabulary(&arm, &model);
    let targets =
        crate::calibrate::targets::parse_file_for(&a.targets, &vocabulary).map_err(Error::from)?;
    let problem = Problem::generated(&model, &targets, &groups);
    let opts = Options {
        starts: a.starts,
        seed: a.seed,
        patience: COMMAND_PATIENCE,
    };
    // The spec's own values first: the starting point of the table.
    let spec_values: Vec<f64> = groups.iter().map(|g| g.spec_value).collect();
    let before = problem.evaluate(&spec_values).ok();
    let cal = problem.fit_with(&opts, progress)?;

    let mut o = String::new();
    let mut theta2 = match targets.theta2_deg {
        Some(d) => format!("θ2 = {d}°"),
        None if vocabulary.angles.iter().any(|n| n == "theta2") => "the spec's θ2".to_string(),
        None => "the spec's configuration".to_string(),
    };
    if targets.targets.iter().any(|t| !t.pose.is_empty()) {
        theta2.push_str(" unless a target gives its own");
    }
    let _ = writeln!(
        o,
        "Calibration of {} against {} ({} targets; {}, {springs} springs per link, {} joints, {theta2})",
        a.spec.display(),
        a.targets.display(),
        targets.targets.len(),
        targets.technique.name(),
        targets.joints.name()
    );
    let ok = cal.start_costs.iter().flatten().count();
    let near = cal.reached_by();
    let _ = writeln!(
        o,
        "Least squares on ln|s| (+ a type penalty), {} free, log-parameter space; {} starts ({ok} ran), best: start {}, reached by {near} of them.",
        groups.len(),
        cal.start_costs.len(),
        cal.best_start + 1
    );
    if let Some((rows, _)) = &before {
        let (mx, _) = max_error(rows);
        let _ = writeln!(
            o,
            "At the spec's values: rms error {:.3} %, max {:.3} %, type mismatches {}.",
            100.0 * rms(rows),
            100.0 * mx,
            rows.iter().filter(|r| !r.type_ok).count()
        );
    }
    let _ = writeln!(
        o,
        "\nTargets at the fitted values (error = (fitted − target) / target):"
    );
    o.push_str(&rows_table(&cal.rows));
    let _ = writeln!(
        o,
        "\nFitted parameters (1-σ from the Jacobian at the optimum, scaled by the residual variance, {} dof):",
        targets.targets.len().saturating_sub(groups.len())
    );
    o.push_str(&params_table(&cal, &arm));

    if let Some(out) = &a.out {
        let what = Written {
            text: &text,
            arm: &arm,
            targets: &targets,
            springs,
            theta2: &theta2,
            near,
        };
        write_calibrated(a, out, &cal, &what)?;
        let _ = writeln!(o, "\nWrote {}.", out.display());
        if let Some(c) = covariance::write_sidecar(out, &cal)? {
            let _ = writeln!(
                o,
                "Wrote {} (the fitted parameters' covariance).",
                c.display()
            );
        }
    }
    Ok(o)
}

/// What the calibrated spec is written from.
struct Written<'a> {
    text: &'a str,
    arm: &'a Arm,
    targets: &'a TargetFile,
    springs: usize,
    theta2: &'a str,
    near: usize,
}

/// Writes the calibrated spec to `out`: a header saying how it was made and how well it fits,
/// then the input spec with the fitted values in place (checked to parse).
fn write_calibrated(
    a: &Request,
    out: &std::path::Path,
    cal: &Calibration,
    w: &Written<'_>,
) -> Result<(), Error> {
    let Written {
        text,
        arm,
        targets,
        springs,
        theta2,
        near,
    } = *w;
    let (mx, imax) = cal.max();
    let worst = &cal.rows[imax].target;
    let mut header = String::new();
    let _ = writeln!(
        header,
        "{HEADER_START}{}.\n# Do not edit the fitted values by hand; re-run (from the workspace root):\n#\n#   {}\n#",
        a.spec.display(),
        a.rerun
    );
    let _ = writeln!(
        header,
        "# Targets: {} ({} values; {}, {springs} springs per link, {} joints, {theta2}).",
        a.targets.display(),
        targets.targets.len(),
        targets.technique.name(),
        targets.joints.name()
    );
    let _ = writeln!(
        header,
        "# Result: rms error {:.3} %, max {:.3} % ({} rank {}), type mismatches {}.",
        100.0 * cal.rms(),
        100.0 * mx,
        worst.label(),
        worst.rank + 1,
        cal.mismatches()
    );
    let _ = writeln!(
        header,
        "# Best of {} starts, reached by {near}. Fitted in log space, rounded to {SIGNIFICANT} significant\n# digits; 1-σ from the Jacobian scaled by the residual variance:",
        cal.start_costs.len()
    );
    for (i, g) in cal.groups.iter().enumerate() {
        let unit = arm
            .param(&g.names[0])
            .map_or("", |id| arm.params[id.0].kind.unit());
        let unit = if unit == "1" { "" } else { unit };
        let sigma = cal.sigma[i].map_or("undetermined".to_string(), |s| {
            format!("± {} ({:.2} %)", fmt_sig(s), 100.0 * s / cal.values[i])
        });
        let _ = writeln!(
            header,
            "#   {:<44} {:>10} {unit:<6} {sigma}  (spec {})",
            g.label(),
            fmt_sig(cal.values[i]),
            fmt_sig(g.spec_value)
        );
    }
    let _ = writeln!(
        header,
        "{HEADER_END}{}; the values marked FITTED were replaced.\n",
        a.spec.display()
    );
    let fitted: Vec<(String, f64)> = cal
        .groups
        .iter()
        .zip(&cal.values)
        .flat_map(|(g, &v)| g.names.iter().map(move |n| (n.clone(), v)))
        .collect();
    let note = format!(
        "{} calibrated against {} (see the header)",
        arm.name,
        a.targets.display()
    );
    let spec = write_spec(text, arm, &fitted, &header, &note)?;
    // The written spec must parse and give the table's values.
    modelgen::parse_str(out, &spec).map_err(Error::from)?;
    std::fs::write(out, &spec)
        .map_err(|e| Error::Request(format!("{}: cannot write: {e}", out.display())))?;
    Ok(())
}
