//! Convergence of the discretising techniques to the exact model ([`crate::model::exact`]): the first
//! four free modes and the first four zeros of each joint's colocated transfer (nj11, nj22 on
//! a 2-joint arm; the sets of [`crate::model::colocated`], any chain) of each technique,
//! against the exact values, as the count per link (springs, modes, elements) goes from 1 to
//! 8 — a table and an SVG plot (`secaflex convergence`).
//!
//! Techniques are entries of [`TECHNIQUES`]: a name, what their count counts, and a function
//! giving the data sheet for a count. A technique added to the workspace adds one entry.

use modelgen::{Arm, ParamValues};

use crate::analysis::roots::Tolerances;
use crate::model::colocated;
use crate::model::exact::{ExactModel, Search};
use crate::paper::TechniqueEntry;
use crate::Error;

/// The first [`MODES`] moduli of each set of [`colocated::names`], technique `t` with `count`
/// per link at the parameters `p`.
fn sets_of(
    t: &TechniqueEntry,
    arm: &Arm,
    p: &ParamValues,
    count: usize,
) -> Result<Vec<Vec<f64>>, Error> {
    let build = t
        .build
        .ok_or_else(|| Error::Request(format!("the {} technique is not available", t.name)))?;
    colocated::of_technique(arm, build(count), p, MODES, &Tolerances::default())
}

/// The techniques compared with the exact model.
pub const TECHNIQUES: &[TechniqueEntry] = &[crate::paper::FICTITIOUS];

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
    /// each set of [`Convergence::sets`].
    pub values: Vec<Vec<Vec<f64>>>,
    /// The smallest count whose first four free modes are all within 1 % of the exact ones
    /// (`None`: not reached by [`MAX_COUNT_FOR_1PCT`]).
    pub count_for_1pct: Option<usize>,
}

/// The comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Convergence {
    /// Configuration angle θ2, degrees (0 on a one-joint arm, which has none).
    pub theta2_deg: f64,
    /// The configuration angles `thetaK` of the joints after the first, degrees.
    pub configuration_deg: Vec<(String, f64)>,
    /// The compared sets ([`colocated::names`]).
    pub sets: Vec<String>,
    /// The exact values (rad/s) of each set.
    pub exact: Vec<Vec<f64>>,
    /// The counts per link compared.
    pub counts: Vec<usize>,
    /// One entry per technique.
    pub runs: Vec<TechniqueRun>,
}

fn worst_free_error(values: &[Vec<f64>], exact: &[Vec<f64>]) -> Option<f64> {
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
        crate::model::sheet::check_chain(arm)?;
        let exact_model = ExactModel::new(arm, p)?;
        let tol = Tolerances::default();
        let exact = colocated::of_exact(&exact_model, arm, MODES, &Search::default(), &tol)?;
        step("exact model".into());
        let mut runs = Vec::new();
        for t in TECHNIQUES {
            let mut values = Vec::new();
            let mut count_for_1pct = None;
            for &n in counts {
                let v = sets_of(t, arm, p, n)?;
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
                let v = sets_of(t, arm, p, n)?;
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
        let configuration_deg = (2..=arm.joints.len())
            .filter_map(|k| {
                let name = format!("theta{k}");
                p.get(&name).map(|r| (name, crate::degrees(r)))
            })
            .collect();
        Ok(Convergence {
            theta2_deg: crate::degrees(exact_model.theta2),
            configuration_deg,
            sets: colocated::names(arm),
            exact,
            counts: counts.to_vec(),
            runs,
        })
    }

    /// The configuration, `θ2 = 0°` (`θ2 = 30°, θ3 = -45°` on a 3-joint arm), after `lead`;
    /// empty on a one-joint arm.
    fn pose(&self, lead: &str) -> String {
        let angles: Vec<String> = if self.sets.len() == 3 {
            vec![format!("θ2 = {}°", self.theta2_deg)]
        } else {
            self.configuration_deg
                .iter()
                .map(|(n, d)| format!("θ{} = {d}°", n.trim_start_matches("theta")))
                .collect()
        };
        if angles.is_empty() {
            String::new()
        } else {
            format!("{lead}{}", angles.join(", "))
        }
    }

    fn pose_in_parentheses(&self) -> String {
        let p = self.pose("");
        if p.is_empty() {
            p
        } else {
            format!(" ({p})")
        }
    }

    /// Each set's values under its JSON key ([`colocated::json_key`]).
    fn by_set(&self, values: &[Vec<f64>]) -> serde_json::Map<String, serde_json::Value> {
        self.sets
            .iter()
            .zip(values)
            .map(|(n, v)| (colocated::json_key(n), serde_json::json!(v)))
            .collect()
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
            "Convergence to the exact Euler–Bernoulli model{}: relative error (technique − exact)/exact, %",
            self.pose(", ")
        );
        for (set, e) in self.sets.iter().zip(&self.exact) {
            let vals: Vec<String> = e.iter().map(|w| format!("±{w:.4}j")).collect();
            let _ = writeln!(o, "  exact {:<11} {}", set, vals.join(" "));
        }
        for (ri, run) in self.runs.iter().enumerate() {
            let _ = writeln!(o);
            let _ = writeln!(o, "{} ({})", run.technique, run.count_label);
            let mut head = format!("{:>4}", "n");
            for set in &self.sets {
                for m in 1..=MODES {
                    head.push_str(&format!(" {:>9}", format!("{}:{m}", short(set))));
                }
            }
            let _ = writeln!(o, "{head}");
            for (i, n) in self.counts.iter().enumerate() {
                let mut line = format!("{n:>4}");
                for set in 0..self.sets.len() {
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
                        let mut o = serde_json::Map::new();
                        o.insert("count".into(), serde_json::json!(n));
                        o.extend(self.by_set(v));
                        serde_json::Value::Object(o)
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
        let mut o = serde_json::Map::new();
        if self.configuration_deg.iter().any(|(n, _)| n == "theta2") {
            o.insert("theta2_deg".into(), serde_json::json!(self.theta2_deg));
        }
        if self.sets.len() != 3 {
            let c: serde_json::Map<String, serde_json::Value> = self
                .configuration_deg
                .iter()
                .map(|(n, d)| (n.clone(), serde_json::json!(d)))
                .collect();
            o.insert("configuration_deg".into(), c.into());
            o.insert("sets".into(), serde_json::json!(self.sets));
        }
        o.insert("exact".into(), self.by_set(&self.exact).into());
        o.insert("techniques".into(), runs.into());
        serde_json::Value::Object(o)
    }

    /// The SVG plot: one panel per set, |relative error| (log scale) against the count, one
    /// line per mode and technique.
    pub fn svg(&self) -> Result<String, Error> {
        use plotters::prelude::*;
        let fail = |e: String| Error::Request(format!("plot: {e}"));
        let mut errs = Vec::new();
        for ri in 0..self.runs.len() {
            for i in 0..self.counts.len() {
                for set in 0..self.sets.len() {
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
                    "Convergence to the exact Euler–Bernoulli model{}: |relative error| (technique − exact)/exact, %",
                    self.pose(", ")
                ),
            )?;
            let panels = rest.split_evenly((1, self.sets.len()));
            for (set, area) in panels.iter().enumerate() {
                let mut chart = ChartBuilder::on(area)
                    .caption(
                        format!("{} vs exact{}", self.sets[set], self.pose_in_parentheses()),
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
        s => s.trim_end_matches(" locked"),
    }
}

/// The default counts of the comparison: 1 to 8 per link.
pub fn default_counts() -> Vec<usize> {
    (1..=8).collect()
}
