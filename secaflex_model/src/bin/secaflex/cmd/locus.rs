//! `secaflex locus`.

use secaflex_model::analysis::locus::{Locus, Sweep};
use secaflex_model::analysis::transfer::Tf;
use secaflex_model::model::sweep::{chain_locus, param_sweep, tf_locus};
use secaflex_model::model::{select, ModelRequest, Source};
use secaflex_model::render::plot::locus_svg_over;

use super::{json_line, named_transfer, out_kind, write, OutKind};
use crate::args::LocusArgs;
use crate::model::{note, FLAGS};
use crate::progress::Bar;
use crate::{usage, Failure, Res};

/// Every model flag but `--theta2` (swept by --from, --to, --steps) applies; one count.
pub fn run(a: &LocusArgs) -> Res<String> {
    let kind = a.out.as_deref().map(out_kind).transpose()?;
    if a.radius.is_some_and(|r| r <= 0.0) {
        return usage("--radius must be > 0 rad/s");
    }
    let accepts: Vec<&str> = FLAGS.into_iter().filter(|f| *f != "--theta2").collect();
    a.model.accept_only(
        "locus",
        &accepts,
        "θ2 is swept: give --from, --to, --steps, or sweep another parameter with --param",
    )?;
    let req = a.model.request("locus")?;
    let src = a.model.source()?;
    let sweep = sweep(a, &src, &req)?;
    let served = select(&src, &req)?;
    note(&served);
    let bar = Bar::new("configurations");
    let loc = match (a.tf, &a.transfer.input) {
        (None, Some(_)) => {
            let chain = served.chain_model(&req)?.chain;
            let Some(t) = named_transfer(&a.transfer, &chain)? else {
                return usage("--input needs --output");
            };
            let name = t.name(&chain);
            chain_locus(&src, &req, (&name, &t), sweep, &mut bar.callback())?
        }
        (tf, _) => tf_locus(
            &src,
            &req,
            tf.unwrap_or(Tf::Ne1),
            sweep,
            &mut bar.callback(),
        )?,
    };
    drop(bar);
    let radius = a.radius.unwrap_or(loc.default_radius);
    let s = &loc.sweep;
    let (first, last) = (
        s.values.first().copied().unwrap_or(0.0),
        s.values.last().copied().unwrap_or(0.0),
    );
    let title = format!(
        "Poles (×) and zeros (○) of {} for {} … {}",
        loc.name,
        s.label(first),
        s.value(last)
    );
    let wrote = match (kind, &a.out) {
        (Some(OutKind::Svg), Some(p)) => {
            write(p, &locus_svg_over(&loc.points, radius, &title, s)?)?;
            Some(p)
        }
        (Some(OutKind::Csv), Some(p)) => {
            write(p, &loc.to_csv())?;
            Some(p)
        }
        _ => None,
    };
    Ok(match wrote {
        _ if a.json => json_line(&to_json(&loc, radius)),
        Some(p) => format!("wrote {} ({} roots)\n", p.display(), loc.points.len()),
        None => loc.to_csv(),
    })
}

/// The swept parameter: `--param NAME=LO:HI` (`--log`), or θ2 from `--from` to `--to` on an
/// arm with a joint 2.
fn sweep(a: &LocusArgs, src: &Source, req: &ModelRequest) -> Res<Sweep> {
    let steps = usize::from(a.steps);
    let Some((name, lo, hi)) = &a.param else {
        if src.check_param("theta2").is_err() {
            return usage(
                "--param: this arm has no joint 2 (no θ2 to sweep): give --param NAME=LO:HI (`secaflex params --spec FILE` lists the parameters)",
            );
        }
        return Ok(Sweep::theta2(
            a.from.unwrap_or(0.0),
            a.to.unwrap_or(90.0),
            steps,
        ));
    };
    let flag = format!("--param {name}={lo}:{hi}");
    if req.sets.iter().any(|(n, _)| n == name) {
        return usage(format!(
            "{flag}: --set {name} is given too; sweep it or set it, not both"
        ));
    }
    param_sweep(src, name, (*lo, *hi, steps), a.log)
        .map_err(|e| Failure::Usage(format!("{flag}: {e}")))
}

/// The poles and zeros as JSON: one entry per root and value, as the CSV (the value under
/// the sweep's key: `theta2_deg`, `payload.mass_kg`).
fn to_json(loc: &Locus, radius: f64) -> serde_json::Value {
    let key = loc.sweep.key();
    let points: Vec<serde_json::Value> = loc
        .points
        .iter()
        .map(|p| {
            let mut o = serde_json::Map::new();
            o.insert(key.clone(), serde_json::json!(p.value));
            o.insert(
                "kind".into(),
                serde_json::json!(if p.pole { "pole" } else { "zero" }),
            );
            o.insert("re_rad_s".into(), serde_json::json!(p.s.re));
            o.insert("im_rad_s".into(), serde_json::json!(p.s.im));
            serde_json::Value::Object(o)
        })
        .collect();
    serde_json::json!({
        "tf": loc.name,
        "param": loc.sweep.param,
        "unit": loc.sweep.unit,
        "radius_rad_s": radius,
        "points": points,
    })
}
