//! A calibration's uncertainty carried to a frequency response: the band of a Bode curve
//! ([`Band`]) from the covariance of the fitted `ln p` ([`Covariance`]), either ±1-σ to first
//! order (central differences of the response in `ln p`, the steps of
//! [`uncertainty`](crate::model::uncertainty)) or the 5–95 % quantiles of the responses at the
//! seeded draws `ln p ~ N(ln p₀, C)` the data sheet's Monte-Carlo check uses.
//!
//! Every perturbed model is the request with the fitted groups set to the perturbed values
//! (served as any request is, by [`select`]); its response is computed on the nominal curve's
//! grid, the same frequencies for every draw.

use crate::analysis::bode::{Band, Curve};
use crate::analysis::transfer::ModalTf;
use crate::model::uncertainty::{check_values, draws, perturbations, request_at, Covariance, STEP};
use crate::model::{select, ModelRequest, Served, Source};
use crate::Error;

/// The transfer a curve shows, on a served model of a request (the same transfer, damping and
/// tolerances as the nominal curve's).
pub type TransferOf<'a> = dyn Fn(&Served, &ModelRequest) -> Result<ModalTf, Error> + 'a;

/// The band of `curve` (the transfer `transfer` of `req` on `src`, on the grid `omega`) from
/// the covariance `c` read from `file`: ±1-σ to first order, or with `samples = Some((n,
/// seed))` the quantiles of `n` seeded draws. The request must be at the file's fitted values
/// (refused naming the file and the parameter otherwise, as for a data sheet).
pub fn bode_band(
    src: &Source,
    req: &ModelRequest,
    (c, file): (&Covariance, &str),
    samples: Option<(usize, u64)>,
    (omega, curve): (&[f64], &Curve),
    transfer: &TransferOf,
) -> Result<Band, Error> {
    check_values(src, req, c, file)?;
    let z0 = c.log_values();
    let at = |z: &Vec<f64>| {
        let r = request_at(req, c, z);
        transfer(&select(src, &r)?, &r)
    };
    let points = match samples {
        Some((n, seed)) => draws(&z0, &c.matrix(), n, seed),
        None => perturbations(&z0),
    };
    let tfs = points.iter().map(at).collect::<Result<Vec<_>, Error>>()?;
    Ok(match samples {
        Some(_) => Band::sampled(omega, curve, &tfs),
        None => Band::linear(omega, curve, &tfs, &c.matrix(), STEP),
    })
}
