//! How far each root of a data sheet is from the beam it discretises: for each root of the
//! request's data sheet, its signed relative distance `(|computed| − |exact|) / |exact|` to the
//! matching root of the exact model ([`crate::model::exact`]) of the same arm, parameters,
//! configuration and locked joints (rigid joints), or, where the exact model does not apply
//! (flexible joints), an estimate of the same quantity by Richardson extrapolation over the
//! counts per link `n`, `2n`, `4n` with the order each root shows.
//!
//! Roots are matched by type and rank: the `k`-th imaginary (real, complex) root of a computed
//! set against the `k`-th of the same type of the reference set; a root without such a
//! counterpart has no error (`null`). A Richardson estimate matches each root to the nearest
//! root of its type of the finer models instead ([`nearest`]): they have more roots. The result mirrors the data sheet's JSON
//! ([`crate::analysis::datasheet::Sheet::to_json`]): the same keys, one value per root in the
//! same order ([`mirror`], also used by [`crate::model::uncertainty`]).

use modelgen::{JointModel, Technique};
use nalgebra::Complex;
use serde_json::{Map, Value};

use crate::analysis::roots::Tolerances;
use crate::model::exact::Search;
use crate::model::sheet::exact_sheet;
use crate::model::{params, select, ModelRequest, Source};
use crate::Error;

/// A complex root.
pub type C64 = Complex<f64>;

/// How the errors were obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// Computed against the exact model.
    Exact,
    /// Estimated by Richardson extrapolation over `n`, `2n`, `4n` per link.
    Richardson,
}

impl ErrorKind {
    /// `exact` or `richardson` (the JSON's `error_kind`).
    pub fn name(self) -> &'static str {
        match self {
            ErrorKind::Exact => "exact",
            ErrorKind::Richardson => "richardson",
        }
    }
}

/// One of the largest errors of a sheet.
#[derive(Debug, Clone, PartialEq)]
pub struct Largest {
    /// The set, as a JSON pointer into the data sheet (`/zeros/ne1`, `/transfers/3/zeros`).
    pub set: String,
    /// The set in words (`zeros ne1`, `joint1.torque → tip`).
    pub name: String,
    /// The root (the member with re, im ≥ 0 of its pair or quadruple).
    pub root: C64,
    /// Its relative error.
    pub error: f64,
}

/// The error bars of a data sheet.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorBars {
    /// How they were obtained.
    pub kind: ErrorKind,
    /// The mirror of the sheet's JSON: one relative error (or `null`) per root.
    pub error: Value,
    /// The largest errors, by modulus, each root once (the same set may appear under its
    /// paper name and as a transfer: it is listed once).
    pub largest: Vec<Largest>,
    /// The counts per link behind a Richardson estimate (`n`, `2n`, `4n`).
    pub counts: Option<[usize; 3]>,
}

/// A function of the root lists found at one place of each sheet (`None`: that sheet has
/// none there), giving one value per root of the first.
pub type ListFn<'a> = dyn FnMut(&[Option<Vec<C64>>]) -> Vec<Value> + 'a;

/// How many of the largest errors [`ErrorBars::largest`] keeps.
pub const LARGEST: usize = 5;

impl ErrorBars {
    /// Adds `error_kind`, `error` and `error_largest` (and `error_counts` for an estimate)
    /// to a data sheet's JSON (a compatible extension: no existing field changes).
    pub fn insert_into(&self, sheet: &mut Value) {
        let Some(o) = sheet.as_object_mut() else {
            return;
        };
        o.insert("error_kind".into(), Value::from(self.kind.name()));
        o.insert("error".into(), self.error.clone());
        let largest: Vec<Value> = self
            .largest
            .iter()
            .map(|l| serde_json::json!({"set": l.set, "name": l.name, "root": [l.root.re, l.root.im], "error": l.error}))
            .collect();
        o.insert("error_largest".into(), Value::from(largest));
        if let Some(c) = self.counts {
            o.insert("error_counts".into(), serde_json::json!(c));
        }
    }
}

/// The technique `t` with `n` per link, if its count can be changed.
pub fn with_count(t: Technique, n: usize) -> Option<Technique> {
    match t {
        Technique::Fictitious { .. } => Some(Technique::Fictitious { springs: n }),
        Technique::AssumedModes {
            skeleton, shapes, ..
        } => Some(Technique::AssumedModes {
            modes: n,
            skeleton,
            shapes,
        }),
        _ => None,
    }
}

/// `Ok(kind)` if error bars apply to the request, else why not (in the library's terms).
pub fn applicable(req: &ModelRequest) -> Result<ErrorKind, String> {
    if req.joints == JointModel::Rigid {
        return Ok(ErrorKind::Exact);
    }
    if with_count(req.technique, 1).is_none() {
        return Err(format!(
            "error bars of the {} technique with flexible joints: the exact model has rigid \
             joints only, and the technique has no count per link to extrapolate over",
            req.technique.name()
        ));
    }
    Ok(ErrorKind::Richardson)
}

/// The error bars of `sheet` (the JSON of the data sheet the request `req` on `src` gives with
/// the joints `locks` held fixed).
pub fn error_bars(
    src: &Source,
    req: &ModelRequest,
    locks: &[usize],
    sheet: &Value,
    tol: &Tolerances,
) -> Result<ErrorBars, Error> {
    let kind = applicable(req).map_err(Error::Request)?;
    let (error, counts) = match kind {
        ErrorKind::Exact => {
            let arm = src.arm_for(&req.sets)?;
            let p = params(&arm, &req.sets, req.theta2_deg)?;
            // Enough exact roots per set that every computed root may find its type's match.
            let k = sheet.get("n_dof").and_then(Value::as_u64).unwrap_or(8) as usize + 2;
            let exact = exact_sheet(&arm, &p, Some(k), locks, &Search::default(), tol)?;
            let reference = exact.to_json();
            let e = mirror(&[sheet, &reference], &mut |lists| {
                relative_to(&lists[0], lists[1].as_deref())
            });
            (e, None)
        }
        ErrorKind::Richardson => {
            let n = req.technique.per_link();
            let finer = |m: usize| -> Result<Value, Error> {
                let t = with_count(req.technique, m).ok_or_else(|| {
                    Error::Request(format!("{}: no count per link", req.technique.name()))
                })?;
                let r = ModelRequest {
                    technique: t,
                    ..req.clone()
                };
                Ok(select(src, &r)?.sheet(&r, locks, tol)?.to_json())
            };
            let (s2, s4) = (finer(2 * n)?, finer(4 * n)?);
            let e = mirror(&[sheet, &s2, &s4], &mut |lists| {
                richardson(&lists[0], lists[1].as_deref(), lists[2].as_deref())
            });
            (e, Some([n, 2 * n, 4 * n]))
        }
    };
    let error = error.unwrap_or_else(|| Value::Object(Map::new()));
    let largest = largest(&error, sheet, LARGEST);
    Ok(ErrorBars {
        kind,
        error,
        largest,
        counts,
    })
}

/// The roots of a JSON root list (an array of `[re, im]`), `None` if `v` is not one.
pub fn roots_of(v: &Value) -> Option<Vec<C64>> {
    v.as_array()?
        .iter()
        .map(|z| match z.as_array().map(Vec::as_slice) {
            Some([re, im]) => Some(C64::new(re.as_f64()?, im.as_f64()?)),
            _ => None,
        })
        .collect()
}

/// The mirror of `sheets[0]` (a data sheet's JSON): every root list replaced by
/// `f(lists)` (`lists[i]` the list at the same place in `sheets[i]`, `None` where it has
/// none), transfers matched by input and output (their names kept), everything else left
/// out. `None` where nothing remains.
pub fn mirror(sheets: &[&Value], f: &mut ListFn) -> Option<Value> {
    let others: Vec<Option<&Value>> = sheets[1..].iter().map(|s| Some(*s)).collect();
    mirror_at(sheets[0], &others, f)
}

fn mirror_at(v: &Value, others: &[Option<&Value>], f: &mut ListFn) -> Option<Value> {
    if let Some(roots) = roots_of(v) {
        let mut lists = vec![Some(roots)];
        lists.extend(others.iter().map(|o| o.and_then(roots_of)));
        return Some(Value::Array(f(&lists)));
    }
    match v {
        Value::Object(o) => {
            let mut out = Map::new();
            for (k, x) in o {
                let sub: Vec<Option<&Value>> = others.iter().map(|s| (*s)?.get(k)).collect();
                if let Some(m) = mirror_at(x, &sub, f) {
                    out.insert(k.clone(), m);
                }
            }
            (!out.is_empty()).then_some(Value::Object(out))
        }
        Value::Array(items) => {
            let key = |t: &Value| Some((t.get("input")?.clone(), t.get("output")?.clone()));
            let mut out = Vec::new();
            for t in items {
                let k = key(t)?;
                let sub: Vec<Option<&Value>> = others
                    .iter()
                    .map(|s| {
                        (*s)?
                            .as_array()?
                            .iter()
                            .find(|u| key(u).as_ref() == Some(&k))
                    })
                    .collect();
                let mut m = match mirror_at(t, &sub, f) {
                    Some(Value::Object(m)) => m,
                    _ => Map::new(),
                };
                m.insert("input".into(), k.0);
                m.insert("output".into(), k.1);
                out.push(Value::Object(m));
            }
            Some(Value::Array(out))
        }
        _ => None,
    }
}

/// A root's type: 0 imaginary, 1 real, 2 complex (the data sheets write an imaginary root
/// with a zero real part and a real one with a zero imaginary part).
fn kind(z: C64) -> u8 {
    if z.re == 0.0 {
        0
    } else if z.im == 0.0 {
        1
    } else {
        2
    }
}

/// For each root of `roots`, the root of `other` of the same type and the same rank among the
/// roots of its type (both sorted by modulus), if `other` has one.
pub fn matched(roots: &[C64], other: &[C64]) -> Vec<Option<C64>> {
    let mut seen = [0usize; 3];
    roots
        .iter()
        .map(|&z| {
            let k = kind(z);
            let rank = seen[k as usize];
            seen[k as usize] += 1;
            other.iter().filter(|&&w| kind(w) == k).nth(rank).copied()
        })
        .collect()
}

/// For each root of `roots`, the root of `other` of the same type nearest to it in log
/// modulus (a finer model of the same technique has more roots, interleaved with these: the
/// rank does not match them).
pub fn nearest(roots: &[C64], other: &[C64]) -> Vec<Option<C64>> {
    roots
        .iter()
        .map(|&z| {
            other
                .iter()
                .filter(|&&w| kind(w) == kind(z))
                .min_by(|a, b| {
                    let d = |w: &C64| (w.norm().ln() - z.norm().ln()).abs();
                    d(a).total_cmp(&d(b))
                })
                .copied()
        })
        .collect()
}

fn number(x: Option<f64>) -> Value {
    x.filter(|v| v.is_finite()).map_or(Value::Null, Value::from)
}

/// `(|z| − |r|) / |r|` for each root against its match in `reference`.
fn relative_to(roots: &Option<Vec<C64>>, reference: Option<&[C64]>) -> Vec<Value> {
    let roots = roots.as_deref().unwrap_or(&[]);
    let m = matched(roots, reference.unwrap_or(&[]));
    roots
        .iter()
        .zip(m)
        .map(|(z, r)| number(r.map(|r| (z.norm() - r.norm()) / r.norm())))
        .collect()
}

/// The Richardson estimate of `(|z| − |z∞|) / |z∞|` for each root `z` of the count-`n` list,
/// from its matches at `2n` and `4n` (the nearest of its type, [`nearest`]): with `d1 = |z_n| − |z_2n|`, `d2 = |z_2n| − |z_4n|` of one
/// sign and `|d2| < |d1|` (the order `p = log2(d1/d2)` observed), `|z∞| = |z_4n| − d2 /
/// (d1/d2 − 1)`; `null` where the three do not converge monotonically.
fn richardson(roots: &Option<Vec<C64>>, r2: Option<&[C64]>, r4: Option<&[C64]>) -> Vec<Value> {
    let roots = roots.as_deref().unwrap_or(&[]);
    let m2 = nearest(roots, r2.unwrap_or(&[]));
    let m4 = nearest(roots, r4.unwrap_or(&[]));
    roots
        .iter()
        .zip(m2.into_iter().zip(m4))
        .map(|(z, pair)| {
            let (Some(b), Some(c)) = pair else {
                return Value::Null;
            };
            number(richardson_error(z.norm(), b.norm(), c.norm()))
        })
        .collect()
}

/// The Richardson estimate of `(a − limit)/limit` from the values `a`, `b`, `c` at counts
/// `n`, `2n`, `4n` (see [`richardson`]).
pub fn richardson_error(a: f64, b: f64, c: f64) -> Option<f64> {
    let (d1, d2) = (a - b, b - c);
    if d1 == 0.0 && d2 == 0.0 {
        return Some(0.0);
    }
    if d1 * d2 <= 0.0 || d2.abs() >= d1.abs() {
        return None;
    }
    let limit = c - d2 / (d1 / d2 - 1.0);
    Some((a - limit) / limit)
}

/// The `k` largest errors by modulus in `error` (a mirror of `sheet`), each root once (the
/// paper's sets and the general ones, computed on two paths, agree to round-off).
fn largest(error: &Value, sheet: &Value, k: usize) -> Vec<Largest> {
    let mut all = Vec::new();
    collect(error, sheet, String::new(), &mut all);
    all.sort_by(|a, b| b.error.abs().total_cmp(&a.error.abs()));
    let mut out: Vec<Largest> = Vec::new();
    for l in all {
        if out.len() == k {
            break;
        }
        // The same set under its paper name and as a transfer: keep the paper name.
        match out.iter_mut().find(|o| {
            (o.root - l.root).norm() <= 1e-9 * l.root.norm() && (o.error - l.error).abs() <= 1e-9
        }) {
            Some(o) => {
                if o.set.contains("/transfers/") && !l.set.contains("/transfers/") {
                    *o = l;
                }
            }
            None => out.push(l),
        }
    }
    for l in &mut out {
        l.name = set_name(sheet, &l.set);
    }
    out
}

/// A readable name of the set at the JSON pointer `at` of `sheet`: its keys joined by spaces,
/// a transfer named `input → output` (`zeros ne1`, `locked joint2 joint1.torque → tip`).
fn set_name(sheet: &Value, at: &str) -> String {
    let mut v = sheet;
    let mut words = Vec::new();
    for seg in at.split('/').skip(1) {
        let seg = seg.replace("~1", "/").replace("~0", "~");
        let next = match (v, seg.parse::<usize>()) {
            (Value::Array(a), Ok(i)) => a.get(i),
            _ => v.get(&seg),
        };
        let Some(next) = next else { break };
        match (next.get("input"), next.get("output")) {
            (Some(i), Some(o)) => {
                // "transfers" then the transfer's name; its "zeros" key is implied.
                words.pop();
                words.push(format!(
                    "{} → {}",
                    i.as_str().unwrap_or("?"),
                    o.as_str().unwrap_or("?")
                ));
            }
            _ if seg == "zeros" && words.last().is_some_and(|w| w.contains('→')) => {}
            _ => words.push(seg),
        }
        v = next;
    }
    words.join(" ")
}

/// JSON-pointer escaping of one key.
pub fn pointer_key(k: &str) -> String {
    k.replace('~', "~0").replace('/', "~1")
}

fn collect(error: &Value, sheet: &Value, at: String, out: &mut Vec<Largest>) {
    match error {
        Value::Object(o) => {
            for (k, e) in o {
                if let Some(s) = sheet.get(k) {
                    collect(e, s, format!("{at}/{}", pointer_key(k)), out);
                }
            }
        }
        Value::Array(items) => {
            let roots = roots_of(sheet);
            for (i, e) in items.iter().enumerate() {
                match (&roots, e) {
                    (Some(r), Value::Number(x)) => {
                        let (Some(z), Some(x)) = (r.get(i), x.as_f64()) else {
                            continue;
                        };
                        if z.re >= 0.0 && z.im >= 0.0 {
                            out.push(Largest {
                                set: at.clone(),
                                name: String::new(),
                                root: *z,
                                error: x,
                            });
                        }
                    }
                    (None, _) => {
                        if let Some(s) = sheet.get(i) {
                            collect(e, s, format!("{at}/{i}"), out);
                        }
                    }
                    _ => {}
                }
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matching_by_type_and_rank() {
        // Computed: ±1j, ±2 (real), ±3j; reference: ±1.1j, ±2.5j, ±2.2 (real).
        let c = |re: f64, im: f64| C64::new(re, im);
        let computed = [
            c(0.0, -1.0),
            c(0.0, 1.0),
            c(-2.0, 0.0),
            c(2.0, 0.0),
            c(0.0, 3.0),
        ];
        let reference = [c(0.0, 1.1), c(0.0, 2.5), c(2.2, 0.0), c(-2.2, 0.0)];
        let m = matched(&computed, &reference);
        assert_eq!(m[0], Some(c(0.0, 1.1)));
        assert_eq!(m[1], Some(c(0.0, 2.5)));
        assert_eq!(m[2], Some(c(2.2, 0.0)));
        assert_eq!(m[4], None, "a third imaginary root has no counterpart");
        // A finer model's extra roots do not shift the nearest match.
        let finer = [c(0.0, 0.9), c(0.0, 1.6), c(0.0, 2.95), c(2.1, 0.0)];
        let n = nearest(&computed, &finer);
        assert_eq!(n[1], Some(c(0.0, 0.9)));
        assert_eq!(n[3], Some(c(2.1, 0.0)));
        assert_eq!(n[4], Some(c(0.0, 2.95)));
    }

    #[test]
    fn richardson_recovers_a_second_order_limit() {
        // f(n) = 10 (1 + 3/n²): the limit 10 and the error at n = 2 of +75 % (closed form).
        let f = |n: f64| 10.0 * (1.0 + 3.0 / (n * n));
        let e = richardson_error(f(2.0), f(4.0), f(8.0)).unwrap();
        assert!((e - 0.75).abs() < 1e-12, "{e}");
        assert_eq!(richardson_error(1.0, 2.0, 1.5), None, "not monotone");
    }

    #[test]
    fn mirror_keeps_keys_and_transfer_names() {
        let a = serde_json::json!({"technique": "x", "free_modes": [[0.0, 1.0], [0.0, -1.0]],
            "transfers": [{"input": "j.torque", "output": "y", "zeros": [[2.0, 0.0]], "zeros_at_infinity": 0}]});
        let b = serde_json::json!({"free_modes": [[0.0, -2.0], [0.0, 2.0]],
            "transfers": [{"input": "j.torque", "output": "y", "zeros": [[4.0, 0.0]]}]});
        let m = mirror(&[&a, &b], &mut |l| relative_to(&l[0], l[1].as_deref())).unwrap();
        assert_eq!(
            m,
            serde_json::json!({"free_modes": [-0.5, -0.5],
                "transfers": [{"input": "j.torque", "output": "y", "zeros": [-0.5]}]})
        );
    }
}
