//! Frequency responses: magnitude (dB) and unwrapped phase (degrees) of one or more transfer
//! functions against ω (rad/s) on one common, log-spaced, adaptively refined grid.
//!
//! The grid is `per_decade` log-spaced points, plus every pole frequency and every imaginary
//! zero of every curve (so that a dipole narrower than a grid step is never skipped), then
//! each interval is bisected geometrically while any curve's phase moves by more than
//! `max_phase_step_deg` or its magnitude by more than `max_db_step` across it. With damping
//! ζ > 0 every response is smooth, so the refinement resolves each resonance and the phase
//! unwrapping below is unambiguous: the result does not depend on the starting resolution
//! (the paper's §3.5.4 remark about damping and frequency resolution).
//!
//! Phase unwrapping: the first value is taken in (−270°, 90°] (a double integrator θ/Γ
//! starts at −180°, ω/Γ at −90°), then each step adds the wrapped difference in (−180°, 180°].
//!
//! Bounds: frequencies lie in [`OMEGA_RANGE`] (1e-6 ..= 1e9 rad/s), the base grid has at most
//! [`MAX_PER_DECADE`] points per decade, each base interval is bisected at most
//! [`MAX_DEPTH`] times and the whole grid holds at most [`MAX_POINTS`] frequencies, so time
//! and memory are bounded whatever the options. [`try_bode`] refuses options outside these
//! bounds; [`bode`] clamps them. A response that is not finite (an overflow of the modal sum)
//! never drives the refinement, and grid points where any curve is not finite, or has no
//! finite dB value (|H| = 0), are left out of the result.

use nalgebra::{Complex, DMatrix, DVector};

use crate::analysis::transfer::ModalTf;
use crate::Error;

/// The frequencies a response is computed at, rad/s. The modal sums are evaluated in `f64`:
/// at 1e-6 rad/s a rigid mode's `1/s²` term is already 1e12 times its value at 1 rad/s, and
/// the highest roots of the SECAFLEX models (the far zeros of flexible-joint models, ~1e7
/// rad/s) lie a hundred times below 1e9. Fifteen decades at most keep the base grid within
/// 15 × [`MAX_PER_DECADE`] points.
pub const OMEGA_RANGE: (f64, f64) = (1e-6, 1e9);

/// The largest base density, points per decade.
pub const MAX_PER_DECADE: usize = 10_000;

/// The largest bisection depth of a base interval (a base step of one decade bisected 40 times
/// is a ratio of 1 + 2e-12, below the 1e-9 at which bisection stops anyway).
pub const MAX_DEPTH: usize = 40;

/// The most frequencies on one grid (refinement stops there; ~16 bytes per curve each).
pub const MAX_POINTS: usize = 200_000;

/// Grid and refinement options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodeOptions {
    /// Lowest frequency, rad/s.
    pub omega_min: f64,
    /// Highest frequency, rad/s.
    pub omega_max: f64,
    /// Base log-spaced points per decade.
    pub per_decade: usize,
    /// Refine an interval while a curve's phase changes more than this across it, degrees.
    pub max_phase_step_deg: f64,
    /// Refine an interval while a curve's magnitude changes more than this across it, dB.
    pub max_db_step: f64,
    /// Bisection depth cap per base interval.
    pub max_depth: usize,
}

impl BodeOptions {
    /// Defaults over `[omega_min, omega_max]`.
    pub fn over(omega_min: f64, omega_max: f64) -> Self {
        BodeOptions {
            omega_min,
            omega_max,
            per_decade: 200,
            max_phase_step_deg: 10.0,
            max_db_step: 1.0,
            max_depth: 24,
        }
    }

    /// A range covering every pole and zero of `tfs`: from a decade boundary below a third of
    /// the lowest to a decade boundary above 1.5 × the highest, within [`OMEGA_RANGE`].
    pub fn covering(tfs: &[&ModalTf]) -> Self {
        let mut lo = f64::INFINITY;
        let mut hi = 0.0f64;
        for tf in tfs {
            for &w in tf.poles() {
                lo = lo.min(w);
                hi = hi.max(w);
            }
            for q in &tf.zeros.quoted {
                lo = lo.min(q.modulus());
                hi = hi.max(q.modulus());
            }
        }
        if !lo.is_finite() || hi <= 0.0 {
            return BodeOptions::over(0.1, 1000.0);
        }
        let lo = 10f64.powf((lo / 3.0).log10().floor());
        let hi = 10f64.powf((hi * 1.5).log10().ceil());
        let (lo, hi) = clamp_range(lo, hi);
        BodeOptions::over(lo, hi)
    }

    /// Whether the options are within the documented bounds: both frequencies finite, in
    /// [`OMEGA_RANGE`] and in ascending order, a base density of 1 ..= [`MAX_PER_DECADE`],
    /// a depth of at most [`MAX_DEPTH`], finite positive refinement steps.
    pub fn check(&self) -> Result<(), Error> {
        let (lo, hi) = OMEGA_RANGE;
        let (a, b) = (self.omega_min, self.omega_max);
        let bad = |m: String| Err(Error::Request(m));
        if !(a.is_finite() && b.is_finite()) {
            return bad(format!(
                "frequency range [{a}, {b}] rad/s: the bounds must be finite numbers"
            ));
        }
        if !(lo..=hi).contains(&a) || !(lo..=hi).contains(&b) {
            return bad(format!(
                "frequency range [{a:e}, {b:e}] rad/s is outside the supported range [{lo:e}, {hi:e}] rad/s"
            ));
        }
        if a >= b {
            return bad(format!(
                "frequency range [{a:e}, {b:e}] rad/s: the lower bound must be below the upper one"
            ));
        }
        if !(1..=MAX_PER_DECADE).contains(&self.per_decade) {
            return bad(format!(
                "{} points per decade: the grid takes 1 ..= {MAX_PER_DECADE}",
                self.per_decade
            ));
        }
        if self.max_depth > MAX_DEPTH {
            return bad(format!(
                "bisection depth {}: at most {MAX_DEPTH}",
                self.max_depth
            ));
        }
        for (what, v) in [
            ("phase step", self.max_phase_step_deg),
            ("magnitude step", self.max_db_step),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(format!(
                    "refinement {what} {v}: must be a finite number > 0"
                ));
            }
        }
        Ok(())
    }

    /// The options brought within the bounds [`BodeOptions::check`] states (a non-finite or
    /// out-of-range frequency is moved to the nearest end of [`OMEGA_RANGE`]).
    fn clamped(&self) -> BodeOptions {
        let (a, b) = clamp_range(self.omega_min, self.omega_max);
        let step = |v: f64, default: f64| if v.is_finite() && v > 0.0 { v } else { default };
        BodeOptions {
            omega_min: a,
            omega_max: b,
            per_decade: self.per_decade.clamp(1, MAX_PER_DECADE),
            max_phase_step_deg: step(self.max_phase_step_deg, 10.0),
            max_db_step: step(self.max_db_step, 1.0),
            max_depth: self.max_depth.min(MAX_DEPTH),
        }
    }
}

/// `[a, b]` ordered and within [`OMEGA_RANGE`] (NaN goes to the ends; an empty range is
/// widened to one decade).
fn clamp_range(a: f64, b: f64) -> (f64, f64) {
    let (lo, hi) = OMEGA_RANGE;
    let c = |v: f64, nan: f64| if v.is_nan() { nan } else { v.clamp(lo, hi) };
    let (a, b) = (c(a, lo), c(b, hi));
    let (a, b) = (a.min(b), a.max(b));
    if a < b {
        (a, b)
    } else if b < hi {
        (a, (a * 10.0).min(hi))
    } else {
        (hi / 10.0, hi)
    }
}

/// One frequency response on the common grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// The transfer function.
    pub tf: ModalTf,
    /// `H(jω)` at each grid frequency.
    pub response: Vec<Complex<f64>>,
    /// `20 log10 |H|`, dB.
    pub mag_db: Vec<f64>,
    /// Unwrapped phase, degrees.
    pub phase_deg: Vec<f64>,
    /// An uncertainty band around the curve, on the same grid ([`Band`]), when one was asked.
    pub band: Option<Band>,
}

/// What a [`Band`] is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BandKind {
    /// ±1-σ of the magnitude (dB) and the phase (degrees), to first order.
    Sigma,
    /// The [`BAND_QUANTILES`] of this many responses at drawn parameter values.
    Samples(usize),
}

impl BandKind {
    /// Its name in the JSON output: `sigma` or `samples`.
    pub fn name(self) -> &'static str {
        match self {
            BandKind::Sigma => "sigma",
            BandKind::Samples(_) => "samples",
        }
    }
}

/// The quantiles a sampled band spans (5 % and 95 %).
pub const BAND_QUANTILES: (f64, f64) = (0.05, 0.95);

/// The relative disagreement of the σ of steps `h` and `h/2` above which the linear band is
/// not given at a frequency (as for the roots of a data sheet), with an absolute floor
/// ([`BAND_FLOOR`]) below which two σ agree whatever their ratio.
pub const BAND_AGREEMENT: f64 = 0.01;

/// σ (dB or degrees) below which the two steps of the linear band agree whatever their ratio:
/// the level of the rounding in a difference of two responses divided by the step.
pub const BAND_FLOOR: f64 = 1e-6;

/// An uncertainty band around a curve, on the curve's grid: lower and upper magnitude (dB) and
/// unwrapped phase (degrees) at each frequency, NaN where it is not given (the linear
/// propagation's two steps disagree, or fewer than half the draws have a finite response).
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// ±1-σ or sampled quantiles.
    pub kind: BandKind,
    /// Lower magnitude, dB.
    pub lower_db: Vec<f64>,
    /// Upper magnitude, dB.
    pub upper_db: Vec<f64>,
    /// Lower phase, degrees (on the curve's unwrapping).
    pub lower_deg: Vec<f64>,
    /// Upper phase, degrees.
    pub upper_deg: Vec<f64>,
}

impl Band {
    /// The ±1-σ band of `curve` on `omega` to first order: with the responses of `perturbed`,
    /// four per parameter `i` at `ln p₀ + h eᵢ`, `− h eᵢ`, `+ (h/2) eᵢ`, `− (h/2) eᵢ` (`h` =
    /// `step`), the gradient of the magnitude (dB) and of the phase (the wrapped difference,
    /// degrees) by central differences, `σ² = gᵀ C g` with `C` = `cov` (of `ln p`), given
    /// where the two steps agree ([`BAND_AGREEMENT`], [`BAND_FLOOR`]).
    pub fn linear(
        omega: &[f64],
        curve: &Curve,
        perturbed: &[ModalTf],
        cov: &DMatrix<f64>,
        step: f64,
    ) -> Band {
        let n = cov.nrows();
        let mut sd = Vec::with_capacity(omega.len());
        let mut sp = Vec::with_capacity(omega.len());
        for &w in omega {
            let h: Vec<Complex<f64>> = perturbed.iter().map(|t| t.at(w)).collect();
            let sigma =
                |offset: usize, h_step: f64, of: &dyn Fn(Complex<f64>, Complex<f64>) -> f64| {
                    let g = DVector::from_fn(n, |i, _| {
                        of(h[4 * i + offset], h[4 * i + offset + 1]) / (2.0 * h_step)
                    });
                    (g.transpose() * cov * &g)[(0, 0)].max(0.0).sqrt()
                };
            let checked = |of: &dyn Fn(Complex<f64>, Complex<f64>) -> f64| {
                let (a, b) = (sigma(0, step, of), sigma(2, step / 2.0, of));
                if (a - b).abs() <= BAND_AGREEMENT * b + BAND_FLOOR {
                    b
                } else {
                    f64::NAN
                }
            };
            sd.push(checked(&|p, m| db(p) - db(m)));
            sp.push(checked(&|p, m| wrap180((p.arg() - m.arg()).to_degrees())));
        }
        let around = |x: &[f64], s: &[f64], sign: f64| -> Vec<f64> {
            x.iter().zip(s).map(|(x, s)| x + sign * s).collect()
        };
        Band {
            kind: BandKind::Sigma,
            lower_db: around(&curve.mag_db, &sd, -1.0),
            upper_db: around(&curve.mag_db, &sd, 1.0),
            lower_deg: around(&curve.phase_deg, &sp, -1.0),
            upper_deg: around(&curve.phase_deg, &sp, 1.0),
        }
    }

    /// The band of `curve` on `omega` spanned by the [`BAND_QUANTILES`] of the responses of
    /// `draws` at each frequency (linear interpolation between order statistics); a draw's
    /// phase is taken on the curve's unwrapping (the curve's phase plus the wrapped
    /// difference), and a draw without a finite response at a frequency is left out there.
    pub fn sampled(omega: &[f64], curve: &Curve, draws: &[ModalTf]) -> Band {
        let mut b = Band {
            kind: BandKind::Samples(draws.len()),
            lower_db: Vec::with_capacity(omega.len()),
            upper_db: Vec::with_capacity(omega.len()),
            lower_deg: Vec::with_capacity(omega.len()),
            upper_deg: Vec::with_capacity(omega.len()),
        };
        for (i, &w) in omega.iter().enumerate() {
            let h0 = curve.response[i];
            let h: Vec<Complex<f64>> = draws.iter().map(|t| t.at(w)).filter(usable).collect();
            let given = !h.is_empty() && 2 * h.len() >= draws.len();
            let mut mag: Vec<f64> = h.iter().map(|&x| db(x)).collect();
            let mut ph: Vec<f64> = h
                .iter()
                .map(|x| curve.phase_deg[i] + wrap180((x.arg() - h0.arg()).to_degrees()))
                .collect();
            let (lo, hi) = BAND_QUANTILES;
            let q = |v: &mut Vec<f64>, p: f64| if given { quantile(v, p) } else { f64::NAN };
            b.lower_db.push(q(&mut mag, lo));
            b.upper_db.push(q(&mut mag, hi));
            b.lower_deg.push(q(&mut ph, lo));
            b.upper_deg.push(q(&mut ph, hi));
        }
        b
    }
}

/// The `p`-quantile of `v` (sorted in place), by linear interpolation between the order
/// statistics at `p (n − 1)`.
fn quantile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    let x = p * (v.len() - 1) as f64;
    let (i, t) = (x.floor() as usize, x - x.floor());
    match v.get(i + 1) {
        Some(next) => v[i] + t * (next - v[i]),
        None => v[i],
    }
}

/// Frequency responses of several transfer functions on one grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Bode {
    /// Grid frequencies, rad/s, ascending.
    pub omega: Vec<f64>,
    /// One curve per transfer function.
    pub curves: Vec<Curve>,
}

fn wrap180(d: f64) -> f64 {
    let mut x = d % 360.0;
    if x > 180.0 {
        x -= 360.0;
    } else if x <= -180.0 {
        x += 360.0;
    }
    x
}

/// Unwraps a phase sequence in degrees (see the module documentation).
pub fn unwrap_deg(wrapped: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(wrapped.len());
    let Some(&first) = wrapped.first() else {
        return out;
    };
    let mut p = first;
    while p > 90.0 {
        p -= 360.0;
    }
    while p <= -270.0 {
        p += 360.0;
    }
    out.push(p);
    for w in wrapped.windows(2) {
        p += wrap180(w[1] - w[0]);
        out.push(p);
    }
    out
}

fn db(h: Complex<f64>) -> f64 {
    20.0 * h.norm().log10()
}

/// Whether a response has a finite value in dB and degrees.
fn usable(h: &Complex<f64>) -> bool {
    db(*h).is_finite() && h.arg().is_finite()
}

/// Whether some curve moves by more than a step across the interval; curves without finite
/// values at either end (an overflow, |H| = 0) never ask for a split.
fn needs_split(a: &[Complex<f64>], b: &[Complex<f64>], o: &BodeOptions) -> bool {
    a.iter().zip(b).any(|(x, y)| {
        if !(usable(x) && usable(y)) {
            return false;
        }
        let dphi = wrap180((y.arg() - x.arg()).to_degrees()).abs();
        let ddb = (db(*y) - db(*x)).abs();
        dphi > o.max_phase_step_deg || ddb > o.max_db_step
    })
}

/// [`bode`] on options within the documented bounds ([`BodeOptions::check`]), or the error
/// that says which bound is exceeded.
pub fn try_bode(tfs: Vec<(String, ModalTf)>, o: &BodeOptions) -> Result<Bode, Error> {
    o.check()?;
    Ok(bode(tfs, o))
}

/// The frequency responses of `tfs` (label, transfer) on one adaptive grid; options beyond
/// the documented bounds are clamped to them (see the module documentation; [`try_bode`]
/// refuses them instead).
pub fn bode(tfs: Vec<(String, ModalTf)>, o: &BodeOptions) -> Bode {
    let o = &o.clamped();
    let (lo, hi) = (o.omega_min, o.omega_max);
    let decades = (hi / lo).log10();
    let n = ((decades * o.per_decade as f64).ceil() as usize).max(2);
    let mut base: Vec<f64> = (0..=n)
        .map(|i| lo * 10f64.powf(decades * i as f64 / n as f64))
        .collect();
    for (_, tf) in &tfs {
        base.extend(tf.poles().iter().copied());
        base.extend(
            tf.zeros
                .quoted
                .iter()
                .filter(|q| q.kind() == "imaginary")
                .map(|q| q.modulus()),
        );
    }
    base.retain(|w| w.is_finite() && *w >= lo && *w <= hi);
    base.sort_by(f64::total_cmp);
    base.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs());
    let eval = |w: f64| -> Vec<Complex<f64>> { tfs.iter().map(|(_, t)| t.at(w)).collect() };

    let mut omega = Vec::new();
    let mut values: Vec<Vec<Complex<f64>>> = Vec::new();
    let mut prev = (base[0], eval(base[0]));
    omega.push(prev.0);
    values.push(prev.1.clone());
    for &w in &base[1..] {
        let next = (w, eval(w));
        // Depth-first bisection of [prev, next], emitting points in ascending order.
        let mut stack = vec![(next.clone(), 0usize)];
        let mut left = prev.clone();
        while let Some(((wr, hr), depth)) = stack.pop() {
            let (wl, hl) = (&left.0, &left.1);
            let room = omega.len() + stack.len() < MAX_POINTS;
            if room && depth < o.max_depth && wr / wl - 1.0 > 1e-9 && needs_split(hl, &hr, o) {
                let wm = (wl * wr).sqrt();
                let hm = eval(wm);
                stack.push(((wr, hr), depth + 1));
                stack.push(((wm, hm), depth + 1));
            } else {
                omega.push(wr);
                values.push(hr.clone());
                left = (wr, hr);
            }
        }
        prev = next;
    }
    // Leave out the frequencies where some curve has no finite dB or phase value.
    let keep: Vec<bool> = values.iter().map(|v| v.iter().all(usable)).collect();
    let mut flags = keep.iter();
    omega.retain(|_| flags.next().copied().unwrap_or(false));
    let mut flags = keep.iter();
    values.retain(|_| flags.next().copied().unwrap_or(false));

    let curves = tfs
        .into_iter()
        .enumerate()
        .map(|(c, (label, tf))| {
            let response: Vec<Complex<f64>> = values.iter().map(|v| v[c]).collect();
            let mag_db = response.iter().map(|h| db(*h)).collect();
            let wrapped: Vec<f64> = response.iter().map(|h| h.arg().to_degrees()).collect();
            Curve {
                label,
                tf,
                response,
                mag_db,
                phase_deg: unwrap_deg(&wrapped),
                band: None,
            }
        })
        .collect();
    Bode { omega, curves }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

impl Bode {
    /// CSV: `omega_rad_s`, then `mag_db <label>` and `phase_deg <label>` for each curve,
    /// followed, for a curve with a [`Band`], by `mag_db_lower <label>`, `mag_db_upper
    /// <label>`, `phase_deg_lower <label>`, `phase_deg_upper <label>` (empty where the band
    /// is not given).
    pub fn to_csv(&self) -> String {
        use std::fmt::Write as _;
        let mut o = String::from("omega_rad_s");
        for c in &self.curves {
            let mut names = vec!["mag_db", "phase_deg"];
            if c.band.is_some() {
                names.extend([
                    "mag_db_lower",
                    "mag_db_upper",
                    "phase_deg_lower",
                    "phase_deg_upper",
                ]);
            }
            for n in names {
                let _ = write!(o, ",{}", csv_field(&format!("{n} {}", c.label)));
            }
        }
        o.push('\n');
        for (i, w) in self.omega.iter().enumerate() {
            let _ = write!(o, "{w:.9e}");
            for c in &self.curves {
                let _ = write!(o, ",{:.9e},{:.9e}", c.mag_db[i], c.phase_deg[i]);
                if let Some(b) = &c.band {
                    for v in [b.lower_db[i], b.upper_db[i], b.lower_deg[i], b.upper_deg[i]] {
                        o.push(',');
                        if v.is_finite() {
                            let _ = write!(o, "{v:.9e}");
                        }
                    }
                }
            }
            o.push('\n');
        }
        o
    }

    /// The unwrapped phase of curve `c` interpolated (log-linear) at `w`.
    pub fn phase_at(&self, c: usize, w: f64) -> Option<f64> {
        interp(&self.omega, &self.curves.get(c)?.phase_deg, w)
    }
}

/// Linear interpolation of `ys` on `ln(xs)`; `None` outside the grid.
pub fn interp(xs: &[f64], ys: &[f64], x: f64) -> Option<f64> {
    let i = xs.partition_point(|&v| v < x);
    if i == 0 {
        return (xs.first() == Some(&x)).then(|| ys[0]);
    }
    if i >= xs.len() {
        return None;
    }
    let (x0, x1) = (xs[i - 1].ln(), xs[i].ln());
    let t = if x1 > x0 {
        (x.ln() - x0) / (x1 - x0)
    } else {
        0.0
    };
    Some(ys[i - 1] + t * (ys[i] - ys[i - 1]))
}
