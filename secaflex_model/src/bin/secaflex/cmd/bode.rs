//! `secaflex bode`.

use secaflex_model::analysis::bode::{bode, Band, BandKind, Bode, BodeOptions, BAND_QUANTILES};
use secaflex_model::analysis::transfer::{ModalTf, Tf, Transfer};
use secaflex_model::model::band::bode_band;
use secaflex_model::model::{select, ModelRequest, Served};
use secaflex_model::render::plot::bode_svg;
use secaflex_model::Error;
use secaflex_model::Tolerances;

use super::{json_line, named_transfer, out_kind, write, OutKind};
use crate::args::BodeArgs;
use crate::model::note;
use crate::{usage, Res};

/// Every model flag applies; `--springs`/`--modes` and `--theta2` take lists.
pub fn run(a: &BodeArgs) -> Res<String> {
    let kind = a.out.as_deref().map(out_kind).transpose()?;
    if a.damping.contains(&0.0) {
        return usage("--damping: a frequency response needs ζ > 0 (undamped responses are infinite at the poles)");
    }
    for (flag, v) in [("--wmin", a.wmin), ("--wmax", a.wmax)] {
        if v.is_some_and(|w| w <= 0.0) {
            return usage(format!("{flag} must be > 0 rad/s"));
        }
    }
    let src = a.model.source()?;
    let requests = a.model.requests()?;
    let covariance = match &a.uncertainty {
        Some(file) => Some(super::covariance(file, &src)?),
        None => None,
    };
    let tol = Tolerances::default();
    let mut tfs = Vec::new();
    let mut origins = Vec::new();
    let mut name = a.tf.map(|t| t.name().to_string());
    for req in requests {
        let served = select(&src, &req)?;
        note(&served);
        if let Some(tf) = a.tf {
            let m = served.arm_model(&req)?;
            for &zeta in &a.damping {
                let label = format!("{}, ζ = {zeta}", m.label());
                tfs.push((label, m.transfer(tf, zeta, &tol)?));
                origins.push((req.clone(), Which::Paper(tf), zeta));
            }
            continue;
        }
        let m = served.chain_model(&req)?;
        let Some(t) = named_transfer(&a.transfer, &m.chain)? else {
            return usage("give --tf, or --input and --output");
        };
        name = Some(t.name(&m.chain));
        for &zeta in &a.damping {
            let label = format!("{}, ζ = {zeta}", m.label());
            tfs.push((label, m.transfer(&t, zeta, &tol)?));
            origins.push((req.clone(), Which::Named(t.clone()), zeta));
        }
    }
    let name = name.unwrap_or_default();
    let refs: Vec<_> = tfs.iter().map(|(_, t)| t).collect();
    let mut opts = BodeOptions::covering(&refs);
    if let Some(w) = a.wmin {
        opts.omega_min = w;
    }
    if let Some(w) = a.wmax {
        opts.omega_max = w;
    }
    if opts.omega_min >= opts.omega_max {
        return usage("--wmin must be below --wmax");
    }
    let mut b = bode(tfs, &opts);
    if let (Some(c), Some(file)) = (&covariance, &a.uncertainty) {
        let file = file.display().to_string();
        let samples = a.samples.map(|n| (n as usize, super::datasheet::MC_SEED));
        for (curve, (req, which, zeta)) in b.curves.iter_mut().zip(&origins) {
            let transfer = |s: &Served, r: &ModelRequest| which.of(s, r, *zeta, &tol);
            let band = bode_band(&src, req, (c, &file), samples, (&b.omega, curve), &transfer)?;
            curve.band = Some(band);
        }
    }
    let title = match a.tf {
        Some(tf) => format!("Bode plot of {}", tf.describe()),
        None => format!("Bode plot of {name}"),
    };
    let wrote = match (kind, &a.out) {
        (Some(OutKind::Svg), Some(p)) => {
            write(p, &bode_svg(&b, &title)?)?;
            Some(p)
        }
        (Some(OutKind::Csv), Some(p)) => {
            write(p, &b.to_csv())?;
            Some(p)
        }
        _ => None,
    };
    Ok(match wrote {
        _ if a.json => json_line(&to_json(&b, &name)),
        Some(p) => format!("wrote {} ({} frequencies)\n", p.display(), b.omega.len()),
        None => b.to_csv(),
    })
}

/// The transfer of a curve: by the paper's name, or named on any arm.
enum Which {
    Paper(Tf),
    Named(Transfer),
}

impl Which {
    /// The transfer on the served model of `req`, with damping `zeta` (a perturbed model of
    /// the band).
    fn of(
        &self,
        s: &Served,
        req: &ModelRequest,
        zeta: f64,
        tol: &Tolerances,
    ) -> Result<ModalTf, Error> {
        match self {
            Which::Paper(tf) => s.arm_model(req)?.transfer(*tf, zeta, tol),
            Which::Named(t) => s.chain_model(req)?.transfer(t, zeta, tol),
        }
    }
}

/// The responses as JSON: the grid and, per curve, its label, damping, flexible poles and
/// zeros (`[re, im]`, rad/s), magnitude (dB), unwrapped phase (degrees) and, with
/// `--uncertainty`, its band (`kind` `sigma` or `samples`, with `samples` the number of draws
/// and `quantiles`; `null` where not given).
fn to_json(b: &Bode, tf: &str) -> serde_json::Value {
    let curves: Vec<serde_json::Value> = b
        .curves
        .iter()
        .map(|c| {
            let mut v = serde_json::json!({
                "label": c.label,
                "zeta": c.tf.zeta,
                "poles_rad_s": c.tf.poles(),
                "zeros": c.tf.zeros.roots.iter().map(|z| [z.re, z.im]).collect::<Vec<_>>(),
                "mag_db": c.mag_db,
                "phase_deg": c.phase_deg,
            });
            if let (Some(band), Some(o)) = (&c.band, v.as_object_mut()) {
                o.insert("band".into(), band_json(band));
            }
            v
        })
        .collect();
    serde_json::json!({ "tf": tf, "omega_rad_s": b.omega, "curves": curves })
}

/// A band as JSON (NaN, where the band is not given, as `null`).
fn band_json(b: &Band) -> serde_json::Value {
    let mut v = serde_json::json!({
        "kind": b.kind.name(),
        "lower_db": b.lower_db,
        "upper_db": b.upper_db,
        "lower_deg": b.lower_deg,
        "upper_deg": b.upper_deg,
    });
    if let (BandKind::Samples(n), Some(o)) = (b.kind, v.as_object_mut()) {
        o.insert("samples".into(), n.into());
        o.insert(
            "quantiles".into(),
            serde_json::json!([BAND_QUANTILES.0, BAND_QUANTILES.1]),
        );
    }
    v
}
