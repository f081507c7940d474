//! A request swept over one runtime parameter, for the pole/zero loci of
//! [`crate::analysis::locus`]: each value becomes a request (θ2 through
//! [`ModelRequest::theta2`], every other parameter as an override, a configuration angle
//! converted from degrees), served by [`super::select`] as any request is (a parameter the
//! generated models fold in at build time is served by the evaluator).

use modelgen::ir::ParamKind;

use crate::analysis::locus::{Locus, Sweep};
use crate::analysis::roots::Tolerances;
use crate::analysis::transfer::{PolesZeros, Tf, Transfer};
use crate::model::{ModelRequest, Source};
use crate::Error;

/// The sweep of the runtime parameter `name` of `src` from `lo` to `hi` in `steps` values
/// (geometric when `log`): a configuration angle in degrees, anything else in SI units.
/// Both ends are checked against the parameter's bound.
pub fn param_sweep(
    src: &Source,
    name: &str,
    (lo, hi, steps): (f64, f64, usize),
    log: bool,
) -> Result<Sweep, Error> {
    src.check_param(name).map_err(Error::Request)?;
    let arm = src.arm()?;
    let param = arm.params.iter().find(|p| p.name == name);
    let kind = param.map_or(ParamKind::Length, |p| p.kind);
    let degrees = kind == ParamKind::Angle;
    let sweep = Sweep::new(name, kind.unit(), degrees, (lo, hi, steps), log)?;
    for v in [lo, hi] {
        let si = if degrees { v.to_radians() } else { v };
        super::overridden(&arm, &[(name.to_string(), si)])?;
    }
    Ok(sweep)
}

/// `req` at the value `v` of `sweep` (degrees for an angle).
pub fn request_at(req: &ModelRequest, sweep: &Sweep, v: f64) -> ModelRequest {
    if sweep.param == "theta2" && sweep.degrees {
        return req.clone().theta2(v);
    }
    let si = if sweep.degrees { v.to_radians() } else { v };
    let mut r = req.clone();
    r.sets.retain(|(n, _)| n != &sweep.param);
    r.set(&sweep.param, si)
}

/// The locus of the transfer `t` of the chain model of `req` over `sweep`, each step reported
/// to `progress`; `name` is the transfer's name.
pub fn chain_locus(
    src: &Source,
    req: &ModelRequest,
    (name, t): (&str, &Transfer),
    sweep: Sweep,
    progress: &mut dyn FnMut(&crate::Progress),
) -> Result<Locus, Error> {
    let tol = Tolerances::default();
    let sw = sweep.clone();
    let mut at = |v: f64| -> Result<PolesZeros, Error> {
        src.chain_model(&request_at(req, &sw, v))?
            .poles_zeros(t, &tol)
    };
    Locus::sweep(name, sweep, &mut at, progress)
}

/// The locus of the paper's transfer `tf` over `sweep` (any parameter), each step reported to
/// `progress`.
pub fn tf_locus(
    src: &Source,
    req: &ModelRequest,
    tf: Tf,
    sweep: Sweep,
    progress: &mut dyn FnMut(&crate::Progress),
) -> Result<Locus, Error> {
    let tol = Tolerances::default();
    let sw = sweep.clone();
    let mut at = |v: f64| -> Result<PolesZeros, Error> {
        src.model(&request_at(req, &sw, v))?.poles_zeros(tf, &tol)
    };
    Locus::sweep(tf.name(), sweep, &mut at, progress)
}

/// Poles and zeros of `tf` (undamped) for θ2 from `from` to `to` degrees in `steps` points.
pub fn locus(
    src: &Source,
    req: &ModelRequest,
    tf: Tf,
    from: f64,
    to: f64,
    steps: usize,
) -> Result<Locus, Error> {
    locus_with(src, req, tf, (from, to, steps), &mut crate::no_progress)
}

/// [`locus`] over `(from, to, steps)`, reporting each configuration done to `progress`.
pub fn locus_with(
    src: &Source,
    req: &ModelRequest,
    tf: Tf,
    (from, to, steps): (f64, f64, usize),
    progress: &mut dyn FnMut(&crate::Progress),
) -> Result<Locus, Error> {
    tf_locus(src, req, tf, Sweep::theta2(from, to, steps), progress)
}
