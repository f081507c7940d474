//! Convergence of the discretising techniques to the exact model ([`crate::model::exact`]): the first
//! four free modes and the first four zeros of the colocated transfers nj11, nj22 of each
//! technique, against the exact values, as the count per link (springs, modes, elements)
//! goes from 1 to 8 — a table and an SVG plot (`secaflex convergence`).
//!
//! Techniques are entries of [`TECHNIQUES`]: a name, what their count counts, and a function
//! giving the data sheet for a count. A technique added to the workspace adds one entry.

use modelgen::{Arm, ParamValues};

use crate::analysis::datasheet::Report;
use crate::analysis::roots::Tolerances;
use crate::model::dynamic::DynamicModel;
use crate::model::exact::{ExactModel, Search};
use crate::paper::TechniqueEntry;
use crate::Error;

/// The data sheet of technique `t` with `count` per link at the parameters `p`.
fn report(t: &TechniqueEntry, arm: &Arm, p: &ParamValues, count: usize) -> Result<Report, Error> {
    let build = t
        .build
        .ok_or_else(|| Error::Request(format!("the {} technique is not available", t.name)))?;
    let mut m = DynamicModel::new(arm, build(count))?;
    m.params = p.clone();
    m.report(&Tolerances::default())
}

/// The techniques compared with the exact model.
pub const TECHNIQUES: &[TechniqueEntry] = &[crate::paper::FICTITIOUS];

/// The compared sets, in order.
pub const SETS: [&str; 3] = ["free modes", "nj11", "nj22"];

/// Modes compared per set.
pub const MODES: usize = 4;

/// Largest count tried when looking for the count that reaches 1 %.
pub const MAX_COUNT_FOR_1PCT: usize = 64;

/// The results of one technique.
#[derive(Debug, Clone, PartialEq)]
pub struct TechniqueRun {
    /// Technique name.
    pub technique: &'static str,
    /// What the count counts.
    pub count_label: &'static str,
    /// For each count of [`Convergence::counts`]: the first (up to) four roots (rad/s) of
    /// each set of [`SETS`].
    pub values: Vec<[Vec<f64>; 3]>,
    /// The smallest count whose first four free modes are all within 1 % of the exact ones
    /// (`None`: not reached by [`MAX_COUNT_FOR_1PCT`]).
    pub count_for_1pct: Option<usize>,
}

/// The comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Convergence {
    /// Configuration angle θ2, degrees.
    pub theta2_deg: f64,
    /// The exact values (rad/s) of each set.
    pub exact: [Vec<f64>; 3],
    /// The counts per link compared.
    pub counts: Vec<usize>,
    /// One entry per technique.
    pub runs: Vec<TechniqueRun>,
}

/// The first `MODES` moduli of the free modes, nj11 and nj22 of a report.
fn sets_of(r: &Report) -> [Vec<f64>; 3] {
    let first = |l: &crate::analysis::datasheet::RootList| -> Vec<f64> {
        l.quoted.iter().take(MODES).map(|q| q.modulus()).collect()
    };
    [first(&r.free_modes), first(&r.zeros[0]), first(&r.zeros[2])]
}

fn worst_free_error(values: &[Vec<f64>; 3], exact: &[Vec<f64>; 3]) -> Option<f64> {
    if values[0].len() < MODES {
        return None;
    }
    Some(
        values[0]
            .iter()
            .zip(&exact[0])
            .map(|(v, e)| ((v - e) / e).abs())
            .fold(0.0, f64::max),
    )
}

impl Convergence {
    /// Runs every technique of [`TECHNIQUES`] for the counts `counts` at the parameters `p`.
    pub fn run(arm: &Arm, p: &ParamValues, counts: &[usize]) -> Result<Self, Error> {
        Self::run_with(arm, p, counts, &mut crate::no_progress)
    }

    /// [`Convergence::run`], reporting each technique and count done to `progress`.
    pub fn run_with(
        arm: &Arm,
        p: &ParamValues,
        counts: &[usize],
        progress: &mut dyn FnMut(&crate::Progress),
    ) -> Result<Self, Error> {
        let total = 1 + TECHNIQUES.len() * counts.len();
        let mut done = 0;
        let mut step = |note: String| {
            done += 1;
            progress(&crate::Progress { done, total, note });
        };
        if arm.joints.len() != 2 {
            return Err(Error::Request(format!(
                "the convergence study is defined for 2-joint arms; this arm has {}",
                arm.joints.len()
            )));
        }
        let exact_model = ExactModel::new(arm, p)?;
        let s = Search::default();
        let tol = Tolerances::default();
        let mut exact: [Vec<f64>; 3] = Default::default();
        let problems = [
            exact_model.modes("free modes", &[]),
            exact_model.modes("nj11", &[0]),
            exact_model.modes("nj22", &[1]),
        ];
        for (e, prob) in exact.iter_mut().zip(&problems) {
            let r = exact_model.lowest_roots(prob, MODES, &s)?;
            *e = r
                .root_list(&tol)
                .quoted
                .iter()
                .map(|q| q.modulus())
                .collect();
        }
        step("exact model".into());
        let mut runs = Vec::new();
        for t in TECHNIQUES {
            let mut values = Vec::new();
            let mut count_for_1pct = None;
            for &n in counts {
                let v = sets_of(&report(t, arm, p, n)?);
                if count_for_1pct.is_none()
                    && worst_free_error(&v, &exact).is_some_and(|e| e < 0.01)
                {
                    count_for_1pct = Some(n);
                }
                values.push(v);
                step(format!("{} {n}", t.name));
            }
            let mut n = counts.iter().max().copied().unwrap_or(0) + 1;
            while count_for_1pct.is_none() && n <= MAX_COUNT_FOR_1PCT {
                let v = sets_of(&report(t, arm, p, n)?);
                if worst_free_error(&v, &exact).is_some_and(|e| e < 0.01) {
                    count_for_1pct = Some(n);
                }
                n += 1;
            }
            runs.push(TechniqueRun {
                technique: t.name,
                count_label: t.count,
                values,
                count_for_1pct,
            });
        }
        Ok(Convergence {
            theta2_deg: crate::degrees(exact_model.theta2),
            exact,
            counts: counts.to_vec(),
            runs,
        })
    }

    /// Relative error `(technique − exact)/exact` of mode `mode` of set `set` at the `i`-th
    /// count of run `run` (`None` when the technique has fewer modes at that count).
    pub fn error(&self, run: usize, i: usize, set: usize, mode: usize) -> Option<f64> {
        let v = self.runs[run].values[i][set].get(mode)?;
        let e = self.exact[set].get(mode)?;
        Some((v - e) / e)
    }

    /// The text table.
    pub fn table(&self) -> String {
        use std::fmt::Write as _;
        let mut o = String::new();
        let _ = writeln!(
            o,
            "Convergence to the exact Euler–Bernoulli model, θ2 = {}°: relative error (technique − exact)/exact, %",
            self.theta2_deg
        );
        for (set, e) in SETS.iter().zip(&self.exact) {
            let vals: Vec<String> = e.iter().map(|w| format!("±{w:.4}j")).collect();
            let _ = writeln!(o, "  exact {:<11} {}", set, vals.join(" "));
        }
        for (ri, run) in self.runs.iter().enumerate() {
            let _ = writeln!(o);
            let _ = writeln!(o, "{} ({})", run.technique, run.count_label);
            let mut head = format!("{:>4}", "n");
            for set in SETS {
                for m in 1..=MODES {
                    head.push_str(&format!(" {:>9}", format!("{}:{m}", short(set))));
                }
            }
            let _ = writeln!(o, "{head}");
            for (i, n) in self.counts.iter().enumerate() {
                let mut line = format!("{n:>4}");
                for set in 0..SETS.len() {
                    for m in 0..MODES {
                        match self.error(ri, i, set, m) {
                            Some(e) => line.push_str(&format!(" {:>9.3}", 100.0 * e)),
                            None => line.push_str(&format!(" {:>9}", "—")),
                        }
                    }
                }
                let _ = writeln!(o, "{line}");
            }
        }
        let _ = writeln!(o);
        let needed: Vec<String> = self
            .runs
            .iter()
            .map(|r| match r.count_for_1pct {
                Some(n) => format!("{} {n} {}", r.technique, r.count_label),
                None => format!("{} > {MAX_COUNT_FOR_1PCT}", r.technique),
            })
            .collect();
        let _ = writeln!(
            o,
            "Count needed for 1 % on the first four free modes: {}",
            needed.join("; ")
        );
        o
    }

    /// The results as JSON.
    pub fn to_json(&self) -> serde_json::Value {
        let runs: Vec<serde_json::Value> = self
            .runs
            .iter()
            .map(|r| {
                let by_count: Vec<serde_json::Value> = self
                    .counts
                    .iter()
                    .zip(&r.values)
                    .map(|(n, v)| {
                        serde_json::json!({
                            "count": n,
                            "free_modes": v[0], "nj11": v[1], "nj22": v[2],
                        })
                    })
                    .collect();
                serde_json::json!({
                    "technique": r.technique,
                    "count": r.count_label,
                    "runs": by_count,
                    "count_for_1pct_free_modes": r.count_for_1pct,
                })
            })
            .collect();
        serde_json::json!({
            "theta2_deg": self.theta2_deg,
            "exact": {"free_modes": self.exact[0], "nj11": self.exact[1], "nj22": self.exact[2]},
            "techniques": runs,
        })
    }

    /// The SVG plot: one panel per set, |relative error| (log scale) against the count, one
    /// line per mode and technique.
    pub fn svg(&self) -> Result<String, Error> {
        use plotters::prelude::*;
        let fail = |e: String| Error::Request(format!("plot: {e}"));
        let mut errs = Vec::new();
        for ri in 0..self.runs.len() {
            for i in 0..self.counts.len() {
                for set in 0..SETS.len() {
                    for m in 0..MODES {
                        if let Some(e) = self.error(ri, i, set, m) {
                            if e != 0.0 {
                                errs.push(100.0 * e.abs());
                            }
                        }
                    }
                }
            }
        }
        let lo = errs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = errs.iter().copied().fold(0.0, f64::max);
        let (lo, hi) = if lo.is_finite() && hi > 0.0 {
            (
                10f64.powf(lo.log10().floor()),
                10f64.powf(hi.log10().ceil()),
            )
        } else {
            (1e-4, 100.0)
        };
        let cmax = self.counts.iter().max().copied().unwrap_or(1) as f64;
        let colours = [
            RGBColor(31, 119, 180),
            RGBColor(214, 39, 40),
            RGBColor(44, 160, 44),
            RGBColor(148, 103, 189),
        ];
        let mut buf = String::new();
        {
            let root = SVGBackend::with_string(&mut buf, (1260, 480)).into_drawing_area();
            let rest = crate::render::plot::titled(
                &root,
                &format!(
                    "Convergence to the exact Euler–Bernoulli model, θ2 = {}°: |relative error| (technique − exact)/exact, %",
                    self.theta2_deg
                ),
            )?;
            let panels = rest.split_evenly((1, SETS.len()));
            for (set, area) in panels.iter().enumerate() {
                let mut chart = ChartBuilder::on(area)
                    .caption(
                        format!("{} vs exact (θ2 = {}°)", SETS[set], self.theta2_deg),
                        ("sans-serif", 18),
                    )
                    .margin(12)
                    .x_label_area_size(40)
                    .y_label_area_size(60)
                    .build_cartesian_2d(0.5f64..cmax + 0.5, (lo..hi).log_scale())
                    .map_err(|e| fail(e.to_string()))?;
                let label = self
                    .runs
                    .first()
                    .map_or("count per link", |r| r.count_label);
                chart
                    .configure_mesh()
                    .label_style(("sans-serif", crate::render::plot::TICK_PX))
                    .axis_desc_style(("sans-serif", crate::render::plot::DESC_PX))
                    .x_desc(label)
                    .y_desc("|relative error| (%)")
                    .x_labels(self.counts.len())
                    .x_label_formatter(&|x| format!("{x:.0}"))
                    .y_label_formatter(&percent_label)
                    .draw()
                    .map_err(|e| fail(e.to_string()))?;
                for (ri, run) in self.runs.iter().enumerate() {
                    for (m, colour) in colours.iter().enumerate() {
                        let pts: Vec<(f64, f64)> = (0..self.counts.len())
                            .filter_map(|i| {
                                let e = 100.0 * self.error(ri, i, set, m)?.abs();
                                (e > 0.0).then_some((self.counts[i] as f64, e))
                            })
                            .collect();
                        let style = ShapeStyle::from(colour).stroke_width(2);
                        chart
                            .draw_series(LineSeries::new(pts.clone(), style))
                            .map_err(|e| fail(e.to_string()))?
                            .label(format!("{} mode {}", run.technique, m + 1))
                            .legend(move |(x, y)| {
                                PathElement::new(vec![(x, y), (x + 18, y)], style)
                            });
                        chart
                            .draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                            .map_err(|e| fail(e.to_string()))?;
                    }
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .position(SeriesLabelPosition::UpperRight)
                    .label_font(("sans-serif", crate::render::plot::TICK_PX))
                    .draw()
                    .map_err(|e| fail(e.to_string()))?;
            }
            root.present().map_err(|e| fail(e.to_string()))?;
        }
        Ok(buf)
    }
}

/// A tick of the log-scale % axis: `10`, `1`, `0.01`, and `1e-5` below a thousandth.
fn percent_label(y: &f64) -> String {
    if *y >= 1e-3 {
        format!("{}", crate::calibrate::round_sig(*y, 2))
    } else {
        format!("{y:.0e}")
    }
}

fn short(set: &str) -> &str {
    match set {
        "free modes" => "free",
        s => s,
    }
}

/// The default counts of the comparison: 1 to 8 per link.
pub fn default_counts() -> Vec<usize> {
    (1..=8).collect()
}
