//! The covariance of a calibration's fitted parameters, written beside the calibrated spec
//! (`<out without .toml>.covariance.toml`) so that the data sheet can propagate it to every
//! root (`secaflex datasheet --uncertainty FILE`, [`crate::model::uncertainty`]).
//!
//! The file (TOML, read and written by [`Covariance`], which the data sheet reads): `spec` (the calibrated spec it belongs to), `parameters` (one entry per
//! free group: its runtime parameters, sharing one value), `values` (the fitted values, SI),
//! `sigma` (their 1-σ, SI) and `covariance_log` (the covariance matrix of `ln p`, rows and
//! columns in the order of `parameters`: `σ_p = p √C_ii` to first order). A group the targets do
//! not determine makes the calibration's covariance undefined: no file is written for it.

use std::path::{Path, PathBuf};

use nalgebra::DMatrix;

use crate::calibrate::Calibration;
pub use crate::model::uncertainty::Covariance;
use crate::Error;

/// The covariance of `cov_z` (of `z`) from the Jacobian `j = ∂r/∂z` and the residual variance
/// `s2`: `s2 (JᵀJ)⁻¹` on the singular directions above `1e-10 ×` the largest, and which
/// coordinates the others (the undetermined directions) touch.
pub fn of_jacobian(j: &DMatrix<f64>, s2: f64) -> Option<(DMatrix<f64>, Vec<bool>)> {
    let n = j.ncols();
    let svd = j.clone().svd(false, true);
    let vt = svd.v_t?;
    let smax = svd.singular_values.max();
    let mut cov = DMatrix::<f64>::zeros(n, n);
    let mut undetermined = vec![false; n];
    for (k, &s) in svd.singular_values.iter().enumerate() {
        let v = vt.row(k).transpose();
        if s <= 1e-10 * smax {
            for i in 0..n {
                undetermined[i] |= v[i].abs() > 1e-6;
            }
            continue;
        }
        cov += &v * v.transpose() * (s2 / (s * s));
    }
    Some((cov, undetermined))
}

/// The covariance of a calibration written to `spec` (`None` when a group is undetermined).
pub fn of(cal: &Calibration, spec: &Path) -> Option<Covariance> {
    let c = cal.covariance.as_ref()?;
    let n = cal.groups.len();
    Some(Covariance {
        spec: spec.display().to_string(),
        parameters: cal.groups.iter().map(|g| g.names.clone()).collect(),
        values: cal.values.clone(),
        sigma: cal.sigma.iter().map(|s| s.unwrap_or(f64::NAN)).collect(),
        covariance_log: (0..n)
            .map(|i| (0..n).map(|k| c[(i, k)]).collect())
            .collect(),
    })
}

/// Writes the sidecar of the calibrated spec `out`; returns its path (`None`: a group is
/// undetermined, nothing written).
pub fn write_sidecar(out: &Path, cal: &Calibration) -> Result<Option<PathBuf>, Error> {
    let Some(c) = of(cal, out) else {
        return Ok(None);
    };
    let path = Covariance::path_for(out);
    std::fs::write(&path, c.to_text()?)
        .map_err(|e| Error::Request(format!("{}: cannot write: {e}", path.display())))?;
    Ok(Some(path))
}
