//! `secaflex locus`.

use secaflex_model::analysis::transfer::fmt_deg;
use secaflex_model::model::select;
use secaflex_model::paper::study::{self, Locus};
use secaflex_model::render::plot::locus_svg;

use super::{json_line, out_kind, write, OutKind};
use crate::args::LocusArgs;
use crate::model::{note, FLAGS};
use crate::progress::Bar;
use crate::{usage, Res};

/// Every model flag but `--theta2` (swept by --from, --to, --steps) applies; one count.
pub fn run(a: &LocusArgs) -> Res<String> {
    let kind = a.out.as_deref().map(out_kind).transpose()?;
    if a.radius.is_some_and(|r| r <= 0.0) {
        return usage("--radius must be > 0 rad/s");
    }
    let accepts: Vec<&str> = FLAGS.into_iter().filter(|f| *f != "--theta2").collect();
    a.model
        .accept_only("locus", &accepts, "θ2 is swept: give --from, --to, --steps")?;
    let req = a.model.request("locus")?;
    let src = a.model.source()?;
    note(&select(&src, &req)?);
    let bar = Bar::new("configurations");
    let loc = study::locus_with(
        &src,
        &req,
        a.tf,
        (a.from, a.to, usize::from(a.steps)),
        &mut bar.callback(),
    )?;
    drop(bar);
    let radius = a.radius.unwrap_or(loc.default_radius);
    let title = format!(
        "Poles (×) and zeros (○) of {} for θ2 = {}° … {}°",
        a.tf.name(),
        fmt_deg(a.from),
        fmt_deg(a.to)
    );
    let wrote = match (kind, &a.out) {
        (Some(OutKind::Svg), Some(p)) => {
            write(p, &locus_svg(&loc.points, radius, &title)?)?;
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

/// The poles and zeros as JSON: one entry per root and configuration, as the CSV.
fn to_json(loc: &Locus, radius: f64) -> serde_json::Value {
    let points: Vec<serde_json::Value> = loc
        .points
        .iter()
        .map(|p| {
            serde_json::json!({
                "theta2_deg": p.theta2_deg,
                "kind": if p.pole { "pole" } else { "zero" },
                "re_rad_s": p.s.re,
                "im_rad_s": p.s.im,
            })
        })
        .collect();
    serde_json::json!({ "tf": loc.tf.name(), "radius_rad_s": radius, "points": points })
}
