//! Pole/zero loci: the undamped poles and zeros of one transfer function as one parameter of
//! the model is swept — the configuration angle θ2 (the paper's Figure A.7), or any runtime
//! parameter (a mass, an EI, a stiffness, another configuration angle).
//!
//! The analysis takes the transfer at each value from a function (the model layer builds
//! it); a [`Sweep`] says which parameter, in which unit, and at which values.

use std::fmt::Write as _;

use nalgebra::Complex;

use crate::analysis::roots::Quoted;
use crate::analysis::transfer::{angle_symbol, fmt_deg, PolesZeros};
use crate::Error;

/// A point of a pole/zero locus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocusPoint {
    /// The swept parameter's value (in the sweep's unit: degrees for an angle).
    pub value: f64,
    /// True for a pole, false for a zero.
    pub pole: bool,
    /// The root, rad/s.
    pub s: Complex<f64>,
}

/// The swept parameter: its name, its unit as printed, and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The runtime parameter (`theta2`, `payload.mass`).
    pub param: String,
    /// True for a configuration angle: the values are degrees.
    pub degrees: bool,
    /// The SI unit of the values (`kg`, `N m²`; `deg` for an angle).
    pub unit: String,
    /// The values, in order.
    pub values: Vec<f64>,
    /// True for geometric steps (plots colour the values on a log scale).
    pub log: bool,
}

impl Sweep {
    /// `steps` values from `lo` to `hi` (at least 2), evenly spaced, or geometrically when
    /// `log` (then `lo` and `hi` must be of one sign and not 0).
    pub fn new(
        param: &str,
        unit: &str,
        degrees: bool,
        (lo, hi, steps): (f64, f64, usize),
        log: bool,
    ) -> Result<Sweep, Error> {
        let steps = steps.max(2);
        let t = |i: usize| i as f64 / (steps - 1) as f64;
        let values = if log {
            if lo * hi <= 0.0 {
                return Err(Error::Request(format!(
                    "a geometric sweep of {param} needs both ends of one sign, not 0: got {lo} to {hi}"
                )));
            }
            (0..steps).map(|i| lo * (hi / lo).powf(t(i))).collect()
        } else {
            (0..steps).map(|i| lo + (hi - lo) * t(i)).collect()
        };
        Ok(Sweep {
            param: param.to_string(),
            degrees,
            unit: if degrees { "deg".into() } else { unit.into() },
            values,
            log,
        })
    }

    /// The θ2 sweep from `from` to `to` degrees in `steps` points (the default locus).
    pub fn theta2(from: f64, to: f64, steps: usize) -> Sweep {
        let steps = steps.max(2);
        Sweep {
            param: "theta2".into(),
            degrees: true,
            unit: "deg".into(),
            values: (0..steps)
                .map(|i| from + (to - from) * i as f64 / (steps - 1) as f64)
                .collect(),
            log: false,
        }
    }

    /// The CSV column and JSON key of the values: `theta2_deg`, `payload.mass_kg`
    /// (the unit's spaces and powers spelled out: `link1.ei_N_m2`; none when dimensionless).
    pub fn key(&self) -> String {
        let unit: String = self
            .unit
            .replace(' ', "_")
            .replace('²', "2")
            .replace('/', "_per_");
        if unit == "1" || unit.is_empty() {
            self.param.clone()
        } else {
            format!("{}_{unit}", self.param)
        }
    }

    /// The symbol shown: `θ2` for an angle, the parameter's name otherwise.
    pub fn symbol(&self) -> String {
        if self.degrees {
            angle_symbol(&self.param)
        } else {
            self.param.clone()
        }
    }

    /// A value with its unit: `θ2 = 45°`, `payload.mass = 2.5 kg`.
    pub fn label(&self, v: f64) -> String {
        format!("{} = {}", self.symbol(), self.value(v))
    }

    /// A value with its unit, without the name: `45°`, `2.5 kg`.
    pub fn value(&self, v: f64) -> String {
        if self.degrees {
            format!("{}°", fmt_deg(v))
        } else if self.unit == "1" {
            fmt_value(v)
        } else {
            format!("{} {}", fmt_value(v), self.unit)
        }
    }

    /// Where `v` lies in the range from `lo` of width `span`, 0 to 1 (on a log scale for a
    /// geometric sweep).
    pub fn fraction(&self, v: f64, (lo, span): (f64, f64)) -> f64 {
        let hi = lo + span;
        if self.log && lo * hi > 0.0 && v * lo > 0.0 && span != 0.0 {
            (v / lo).ln() / (hi / lo).ln()
        } else {
            (v - lo) / span
        }
    }

    /// The value at fraction `t` of the range from `lo` of width `span` (the inverse of
    /// [`Sweep::fraction`]).
    pub fn at_fraction(&self, t: f64, (lo, span): (f64, f64)) -> f64 {
        let hi = lo + span;
        if self.log && lo * hi > 0.0 {
            lo * (hi / lo).powf(t)
        } else {
            lo + t * span
        }
    }

    /// The axis description: `θ2 (deg)`, `payload.mass (kg)`.
    pub fn axis(&self) -> String {
        format!("{} ({})", self.symbol(), self.unit)
    }
}

/// A number with at most 4 significant digits, trailing zeros dropped.
pub fn fmt_value(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    if (1e-3..1e6).contains(&v.abs()) {
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        return s;
    }
    format!("{v:.3e}")
}

/// A pole/zero locus over the values of a sweep.
#[derive(Debug, Clone)]
pub struct Locus {
    /// The transfer function's name (`ne1`, `joint1.torque → omega`).
    pub name: String,
    /// The swept parameter.
    pub sweep: Sweep,
    /// Every pole and zero at every value.
    pub points: Vec<LocusPoint>,
    /// The zeros at each value (value, quoted zeros).
    pub zeros: Vec<(f64, Vec<Quoted>)>,
    /// The poles (flexible ω) at each value.
    pub poles: Vec<(f64, Vec<f64>)>,
    /// A radius showing the lowest dipole (Figure A.7): 1.3 × the larger of the lowest pole
    /// and the lowest zero at the first value.
    pub default_radius: f64,
}

impl Locus {
    /// The poles and zeros of `transfer(v)` (undamped) at each value `v` of `sweep`,
    /// reporting each step to `progress`.
    pub fn sweep(
        name: &str,
        sweep: Sweep,
        transfer: &mut dyn FnMut(f64) -> Result<PolesZeros, Error>,
        progress: &mut dyn FnMut(&crate::Progress),
    ) -> Result<Locus, Error> {
        let mut points = Vec::new();
        let mut zeros = Vec::new();
        let mut poles = Vec::new();
        let total = sweep.values.len();
        for (i, &v) in sweep.values.iter().enumerate() {
            let t = transfer(v)?;
            for &w in &t.poles {
                for sign in [1.0, -1.0] {
                    points.push(LocusPoint {
                        value: v,
                        pole: true,
                        s: Complex::new(0.0, sign * w),
                    });
                }
            }
            for &z in &t.zeros.roots {
                points.push(LocusPoint {
                    value: v,
                    pole: false,
                    s: z,
                });
            }
            zeros.push((v, t.zeros.quoted.clone()));
            progress(&crate::Progress {
                done: i + 1,
                total,
                note: sweep.label(v),
            });
            poles.push((v, t.poles));
        }
        let first_pole = poles
            .first()
            .and_then(|(_, p)| p.first().copied())
            .unwrap_or(10.0);
        let first_zero = zeros
            .first()
            .and_then(|(_, z)| z.first().map(|q| q.modulus()))
            .unwrap_or(first_pole);
        Ok(Locus {
            name: name.to_string(),
            sweep,
            points,
            zeros,
            poles,
            default_radius: 1.3 * first_pole.max(first_zero),
        })
    }

    /// CSV: `theta2_deg,kind,re,im` (rad/s; the first column named by [`Sweep::key`]).
    pub fn to_csv(&self) -> String {
        let mut o = format!("{},kind,re_rad_s,im_rad_s\n", self.sweep.key());
        for p in &self.points {
            let _ = writeln!(
                o,
                "{},{},{:.9e},{:.9e}",
                p.value,
                if p.pole { "pole" } else { "zero" },
                p.s.re,
                p.s.im
            );
        }
        o
    }

    /// The first value at which the lowest zero is no longer imaginary, if any.
    pub fn first_non_imaginary(&self) -> Option<(f64, Quoted)> {
        self.zeros.iter().find_map(|(th, z)| {
            z.first()
                .filter(|q| q.kind() != "imaginary")
                .map(|q| (*th, *q))
        })
    }
}
