//! `secaflex bode`.

use secaflex_model::analysis::bode::{bode, Bode, BodeOptions};
use secaflex_model::model::select;
use secaflex_model::render::plot::bode_svg;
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
    let tol = Tolerances::default();
    let mut tfs = Vec::new();
    let mut name = a.tf.map(|t| t.name().to_string());
    for req in a.model.requests()? {
        let served = select(&src, &req)?;
        note(&served);
        if let Some(tf) = a.tf {
            let m = served.arm_model(&req)?;
            for &zeta in &a.damping {
                let label = format!("{}, ζ = {zeta}", m.label());
                tfs.push((label, m.transfer(tf, zeta, &tol)?));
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
    let b = bode(tfs, &opts);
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

/// The responses as JSON: the grid and, per curve, its label, damping, flexible poles and
/// zeros (`[re, im]`, rad/s), magnitude (dB) and unwrapped phase (degrees).
fn to_json(b: &Bode, tf: &str) -> serde_json::Value {
    let curves: Vec<serde_json::Value> = b
        .curves
        .iter()
        .map(|c| {
            serde_json::json!({
                "label": c.label,
                "zeta": c.tf.zeta,
                "poles_rad_s": c.tf.poles(),
                "zeros": c.tf.zeros.roots.iter().map(|z| [z.re, z.im]).collect::<Vec<_>>(),
                "mag_db": c.mag_db,
                "phase_deg": c.phase_deg,
            })
        })
        .collect();
    serde_json::json!({ "tf": tf, "omega_rad_s": b.omega, "curves": curves })
}
