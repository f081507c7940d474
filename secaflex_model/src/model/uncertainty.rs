//! A calibration's uncertainty carried to every root of a data sheet: the covariance `C` of
//! the fitted `ln p` ([`Covariance`], the sidecar `calibrate` writes beside the calibrated
//! spec: `crate::calibrate::covariance`) propagated to first order, `σ² = gᵀ C g` with `g = ∂|s|/∂ln p` of each root by
//! central differences (step `h`, checked against `h/2`), and, on request, a seeded
//! Monte-Carlo run (`ln p ~ N(ln p₀, C)`) whose sample σ is given beside.
//!
//! Roots are matched to the nominal sheet's by type and rank ([`error_bars::matched`]); the
//! results mirror the data sheet's JSON ([`error_bars::mirror`]): one σ (rad/s) per root,
//! `null` where a perturbed sheet has no matching root or the two steps disagree.

use std::path::{Path, PathBuf};

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::analysis::roots::Tolerances;
use crate::model::error_bars::{matched, mirror, C64};
use crate::model::{params, select, ModelRequest, Source};
use crate::Error;

/// The sidecar file's contents.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Covariance {
    /// The calibrated spec the values belong to.
    pub spec: String,
    /// One entry per free group: the runtime parameters sharing its value.
    pub parameters: Vec<Vec<String>>,
    /// Fitted values, SI.
    pub values: Vec<f64>,
    /// 1-σ of each value, SI.
    pub sigma: Vec<f64>,
    /// Covariance of `ln p`, row by row.
    pub covariance_log: Vec<Vec<f64>>,
}

impl Covariance {
    /// The sidecar path of a calibrated spec: `specs/secaflex.toml` →
    /// `specs/secaflex.covariance.toml`.
    pub fn path_for(spec: &Path) -> PathBuf {
        spec.with_extension("covariance.toml")
    }

    /// The file's text (a comment saying what it is, then the TOML).
    pub fn to_text(&self) -> Result<String, Error> {
        let body = toml::to_string(self)
            .map_err(|e| Error::Request(format!("covariance: cannot write TOML: {e}")))?;
        Ok(format!(
            "# Covariance of the parameters fitted by `secaflex calibrate` into {} (written with it;\n\
             # see docs/trust.md). covariance_log: of ln p, in the order of `parameters`.\n{body}",
            self.spec
        ))
    }

    /// Reads and checks a sidecar file: the matrix square, of the parameters' size, symmetric
    /// and with a non-negative diagonal; an error names the file.
    pub fn read(path: &Path) -> Result<Self, Error> {
        let bad = |m: String| Error::Request(format!("{}: {m}", path.display()));
        let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
        let c: Covariance = toml::from_str(&text).map_err(|e| bad(e.to_string()))?;
        let n = c.parameters.len();
        if c.values.len() != n || c.sigma.len() != n {
            return Err(bad(format!(
                "values and sigma must have one entry per parameter group ({n})"
            )));
        }
        if c.covariance_log.len() != n || c.covariance_log.iter().any(|r| r.len() != n) {
            return Err(bad(format!("covariance_log must be {n}×{n}")));
        }
        let m = c.matrix();
        for i in 0..n {
            if m[(i, i)].is_nan() || m[(i, i)] < 0.0 {
                return Err(bad(format!(
                    "covariance_log[{i}][{i}] must be a variance ≥ 0, got {}",
                    m[(i, i)]
                )));
            }
            for k in 0..i {
                let scale = (m[(i, i)] * m[(k, k)]).sqrt().max(1e-300);
                if (m[(i, k)] - m[(k, i)]).abs() > 1e-9 * scale {
                    return Err(bad(format!(
                        "covariance_log is not symmetric at [{i}][{k}]"
                    )));
                }
            }
        }
        Ok(c)
    }

    /// The fitted values' logarithms, `ln p₀`.
    pub fn log_values(&self) -> Vec<f64> {
        self.values.iter().map(|v| v.ln()).collect()
    }

    /// The covariance of `ln p` as a matrix.
    pub fn matrix(&self) -> DMatrix<f64> {
        let n = self.parameters.len();
        DMatrix::from_fn(n, n, |i, k| self.covariance_log[i][k])
    }
}

/// The step in `ln p` of the finite differences (and its half, the check).
pub const STEP: f64 = 1e-3;

/// The relative disagreement of the σ of steps `h` and `h/2` above which a root's σ is not
/// given.
pub const STEP_AGREEMENT: f64 = 0.01;

/// The propagated uncertainty of a data sheet.
#[derive(Debug, Clone, PartialEq)]
pub struct Propagation {
    /// Linear σ of each root's modulus (rad/s), mirroring the sheet's JSON.
    pub sigma: Value,
    /// Monte-Carlo σ, mirroring the sheet's JSON, and the number of samples.
    pub samples: Option<(Value, usize)>,
}

impl Propagation {
    /// Adds `sigma` (and `sigma_samples`, `samples`) to a data sheet's JSON.
    pub fn insert_into(&self, sheet: &mut Value) {
        let Some(o) = sheet.as_object_mut() else {
            return;
        };
        o.insert("sigma".into(), self.sigma.clone());
        o.insert("sigma_step".into(), serde_json::json!([STEP, STEP / 2.0]));
        if let Some((s, n)) = &self.samples {
            o.insert("sigma_samples".into(), s.clone());
            o.insert("samples".into(), Value::from(*n));
        }
    }
}

/// `req` with the groups of `c` at `ln p = z` (every other override kept).
pub(crate) fn request_at(req: &ModelRequest, c: &Covariance, z: &[f64]) -> ModelRequest {
    let mut r = req.clone();
    r.sets
        .retain(|(n, _)| !c.parameters.iter().flatten().any(|m| m == n));
    for (names, zi) in c.parameters.iter().zip(z) {
        r.sets.extend(names.iter().map(|n| (n.clone(), zi.exp())));
    }
    r
}

/// The JSON of the data sheet of `req` with the groups of `c` at `ln p = z`.
fn sheet_at(
    src: &Source,
    req: &ModelRequest,
    locks: &[usize],
    c: &Covariance,
    z: &[f64],
    tol: &Tolerances,
) -> Result<Value, Error> {
    let r = request_at(req, c, z);
    Ok(select(src, &r)?.sheet(&r, locks, tol)?.to_json())
}

/// `Err` naming the file if the request's parameter values are not the file's fitted ones
/// (the covariance belongs to another spec or the request overrides a fitted value).
pub(crate) fn check_values(
    src: &Source,
    req: &ModelRequest,
    c: &Covariance,
    file: &str,
) -> Result<(), Error> {
    let arm = src.arm_for(&req.sets)?;
    let p = params(&arm, &req.sets, req.theta2_deg)?;
    for (names, &v) in c.parameters.iter().zip(&c.values) {
        for n in names {
            let have = p.get(n).ok_or_else(|| {
                Error::Request(format!("{file}: the model has no parameter {n:?}"))
            })?;
            if (have - v).abs() > 1e-9 * v.abs() {
                return Err(Error::Request(format!(
                    "{file}: {n} = {v} in the calibration, {have} in the model (the covariance is \
                     of {}'s fitted values)",
                    c.spec
                )));
            }
        }
    }
    Ok(())
}

/// The points `z₀ ± h eᵢ`, `z₀ ± (h/2) eᵢ` of the central differences, in that order per
/// group (`h` = [`STEP`]).
pub(crate) fn perturbations(z0: &[f64]) -> Vec<Vec<f64>> {
    (0..z0.len())
        .flat_map(|i| {
            [STEP, -STEP, STEP / 2.0, -STEP / 2.0].map(|h| {
                let mut z = z0.to_vec();
                z[i] += h;
                z
            })
        })
        .collect()
}

/// The moduli of the roots of `others` matched to each root of `nominal` (`None` where one
/// has no match).
fn matched_moduli(nominal: &[C64], others: &[Option<Vec<C64>>]) -> Vec<Vec<Option<f64>>> {
    let per: Vec<Vec<Option<C64>>> = others
        .iter()
        .map(|o| matched(nominal, o.as_deref().unwrap_or(&[])))
        .collect();
    (0..nominal.len())
        .map(|i| per.iter().map(|m| m[i].map(|z| z.norm())).collect())
        .collect()
}

/// The linear σ of each root from the sheets at `z₀ ± h eᵢ` and `z₀ ± (h/2) eᵢ` (in that
/// order per group, `lists[1..]`).
fn linear_sigma(lists: &[Option<Vec<C64>>], cov: &DMatrix<f64>) -> Vec<Value> {
    let nominal = lists[0].as_deref().unwrap_or(&[]);
    let n = cov.nrows();
    matched_moduli(nominal, &lists[1..])
        .into_iter()
        .map(|m| {
            let sigma = |step: f64, offset: usize| -> Option<f64> {
                let g = nalgebra::DVector::from_iterator(
                    n,
                    (0..n)
                        .map(|i| {
                            let (plus, minus) = (m[4 * i + offset], m[4 * i + offset + 1]);
                            Some((plus? - minus?) / (2.0 * step))
                        })
                        .collect::<Option<Vec<f64>>>()?,
                );
                Some((g.transpose() * cov * &g)[(0, 0)].max(0.0).sqrt())
            };
            match (sigma(STEP, 0), sigma(STEP / 2.0, 2)) {
                (Some(a), Some(b)) if (a - b).abs() <= STEP_AGREEMENT * b.max(1e-300) => {
                    Value::from(b)
                }
                (Some(a), Some(b)) if a == 0.0 && b == 0.0 => Value::from(0.0),
                _ => Value::Null,
            }
        })
        .collect()
}

/// The sample σ of each root's modulus over the sheets `lists[1..]` (`null` where fewer than
/// half the samples have a matching root).
fn sample_sigma(lists: &[Option<Vec<C64>>]) -> Vec<Value> {
    let nominal = lists[0].as_deref().unwrap_or(&[]);
    let total = lists.len() - 1;
    matched_moduli(nominal, &lists[1..])
        .into_iter()
        .map(|m| {
            let x: Vec<f64> = m.into_iter().flatten().collect();
            if x.len() < 2 || 2 * x.len() < total {
                return Value::Null;
            }
            let mean = x.iter().sum::<f64>() / x.len() as f64;
            let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (x.len() - 1) as f64;
            Value::from(var.sqrt())
        })
        .collect()
}

/// Draws of `N(z₀, C)`: `z₀ + V √Λ ξ`, `C = V Λ Vᵀ`, `ξ` standard normal (Box–Muller on a
/// seeded generator).
pub(crate) fn draws(z0: &[f64], cov: &DMatrix<f64>, count: usize, seed: u64) -> Vec<Vec<f64>> {
    use rand::SeedableRng;
    let n = z0.len();
    let e = cov.clone().symmetric_eigen();
    let l = &e.eigenvectors * DMatrix::from_diagonal(&e.eigenvalues.map(|v| v.max(0.0).sqrt()));
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut uniform = || loop {
        let u: f64 = rand::RngExt::random(&mut rng);
        if u > 0.0 {
            return u;
        }
    };
    (0..count)
        .map(|_| {
            let xi = nalgebra::DVector::from_iterator(
                n,
                (0..n).map(|_| {
                    let (u1, u2) = (uniform(), uniform());
                    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
                }),
            );
            let d = &l * xi;
            z0.iter().zip(d.iter()).map(|(a, b)| a + b).collect()
        })
        .collect()
}

/// Propagates the covariance `c` (read from `file`) to every root of `sheet` (the JSON of the
/// data sheet of `req` on `src` with the joints `locks` held), and with `samples =
/// Some((n, seed))` runs the Monte-Carlo check.
pub fn propagate(
    src: &Source,
    req: &ModelRequest,
    locks: &[usize],
    sheet: &Value,
    (c, file): (&Covariance, &str),
    samples: Option<(usize, u64)>,
    tol: &Tolerances,
) -> Result<Propagation, Error> {
    check_values(src, req, c, file)?;
    let cov = c.matrix();
    let z0 = c.log_values();
    let perturbed = perturbations(&z0)
        .iter()
        .map(|z| sheet_at(src, req, locks, c, z, tol))
        .collect::<Result<Vec<_>, Error>>()?;
    let mut all: Vec<&Value> = vec![sheet];
    all.extend(perturbed.iter());
    let empty = || Value::Object(Map::new());
    let sigma = mirror(&all, &mut |lists| linear_sigma(lists, &cov)).unwrap_or_else(empty);
    let samples = match samples {
        Some((n, seed)) => {
            let sheets = draws(&z0, &cov, n, seed)
                .iter()
                .map(|z| sheet_at(src, req, locks, c, z, tol))
                .collect::<Result<Vec<_>, Error>>()?;
            let mut all: Vec<&Value> = vec![sheet];
            all.extend(sheets.iter());
            Some((mirror(&all, &mut sample_sigma).unwrap_or_else(empty), n))
        }
        None => None,
    };
    Ok(Propagation { sigma, samples })
}
