//! SVG figures with `plotters` (SVG backend only: text is written as SVG `<text>` elements,
//! no font files or system font libraries are read): Bode plots with poles and zeros marked,
//! and pole/zero loci in the s-plane.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::analysis::bode::{Band, BandKind, Bode};
pub use crate::analysis::locus::LocusPoint;
use crate::analysis::locus::Sweep;
use crate::analysis::roots::Quoted;
use crate::Error;

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 90, 180),
    RGBColor(200, 40, 40),
    RGBColor(20, 140, 60),
    RGBColor(150, 60, 170),
    RGBColor(220, 130, 0),
    RGBColor(60, 60, 60),
];

/// Tick label size as given to plotters (its SVG writes 0.806 of it: 16 → 12.9 px).
pub const TICK_PX: u32 = 16;
/// Axis description size (px).
pub const DESC_PX: u32 = 17;

fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn perr<E: std::fmt::Display>(e: E) -> Error {
    Error::Request(format!("plot: {e}"))
}

/// Fills `root` white and writes `title` in a 40-pixel strip at its top: the setup every chart
/// shares. Returns the area below the strip.
pub(crate) fn titled<'a>(
    root: &DrawingArea<SVGBackend<'a>, Shift>,
    title: &str,
) -> Result<DrawingArea<SVGBackend<'a>, Shift>, Error> {
    root.fill(&WHITE).map_err(perr)?;
    let (top, rest) = root.split_vertically(40);
    top.draw(&Text::new(
        title.to_string(),
        (20, 12),
        ("sans-serif", 20).into_font(),
    ))
    .map_err(perr)?;
    Ok(rest)
}

/// Marker kinds: × pole, ○ imaginary zero, △ real or complex zero.
fn zero_is_imaginary(q: &Quoted) -> bool {
    matches!(q, Quoted::Imaginary(_))
}

fn log_label(v: &f64) -> String {
    let e = v.log10();
    if (e - e.round()).abs() < 1e-6 {
        let p = 10f64.powi(e.round() as i32);
        if p >= 1.0 {
            format!("{p:.0}")
        } else {
            format!("{p}")
        }
    } else {
        String::new()
    }
}

/// A Bode plot (magnitude above, phase below) of every curve of `bode`, poles (×) and
/// zeros (○ imaginary, △ real or complex) of the undamped model marked on the magnitude
/// curve at their modulus. Returns the SVG text.
pub fn bode_svg(bode: &Bode, title: &str) -> Result<String, Error> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 820)).into_drawing_area();
        let rest = titled(&root, title)?;
        let (mag_area, phase_area) = rest.split_vertically(430);
        draw_magnitude(bode, &mag_area)?;
        draw_phase(bode, &phase_area)?;
        root.present().map_err(perr)?;
    }
    Ok(svg)
}

fn x_range(bode: &Bode) -> (f64, f64) {
    let lo = bode.omega.first().copied().unwrap_or(0.1);
    let hi = bode.omega.last().copied().unwrap_or(1000.0);
    (lo, hi.max(lo * 1.0001))
}

/// A chart over `area` with a caption and linear axes `x`, `y` described by `x_desc`, `y_desc`,
/// and its mesh drawn: the setup of both locus panels.
fn linear_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    x: (f64, f64),
    y: (f64, f64),
    (x_desc, y_desc): (&str, &str),
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, Error> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 16))
        .margin(14)
        .x_label_area_size(42)
        .y_label_area_size(60)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(perr)?;
    chart
        .configure_mesh()
        .label_style(("sans-serif", TICK_PX))
        .axis_desc_style(("sans-serif", DESC_PX))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()
        .map_err(perr)?;
    Ok(chart)
}

/// A chart over `area` with a logarithmic frequency axis `x` (rad/s), the linear axis `y`
/// described by `y_desc`, and its mesh drawn: the setup of both Bode panels.
fn frequency_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    x: (f64, f64),
    y: (f64, f64),
    y_desc: &str,
) -> Result<ChartContext<'a, DB, Cartesian2d<LogCoord<f64>, RangedCoordf64>>, Error> {
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d((x.0..x.1).log_scale(), y.0..y.1)
        .map_err(perr)?;
    chart
        .configure_mesh()
        .label_style(("sans-serif", TICK_PX))
        .axis_desc_style(("sans-serif", DESC_PX))
        .x_desc("ω (rad/s)")
        .y_desc(y_desc)
        .x_label_formatter(&log_label)
        .y_label_formatter(&|v| format!("{v:.0}"))
        .draw()
        .map_err(perr)?;
    Ok(chart)
}

fn draw_magnitude<DB: DrawingBackend>(
    bode: &Bode,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), Error> {
    let (lo, hi) = x_range(bode);
    let all = bode.curves.iter().flat_map(|c| c.mag_db.iter().copied());
    let (mut ymin, ymax) = all
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !ymin.is_finite() || !ymax.is_finite() {
        return Err(Error::Request("plot: no finite magnitude".into()));
    }
    ymin = ymin.max(ymax - 200.0);
    let (y0, y1) = (
        (ymin / 10.0).floor() * 10.0 - 5.0,
        (ymax / 10.0).ceil() * 10.0 + 5.0,
    );
    let mut chart = frequency_chart(area, (lo, hi), (y0, y1), "magnitude (dB)")?;
    shade_bands(&mut chart, bode, (y0, y1), |b| (&b.lower_db, &b.upper_db))?;
    for (i, c) in bode.curves.iter().enumerate() {
        let col = colour(i);
        chart
            .draw_series(LineSeries::new(
                bode.omega
                    .iter()
                    .zip(&c.mag_db)
                    .map(|(&w, &m)| (w, m.clamp(y0, y1))),
                col.stroke_width(2),
            ))
            .map_err(perr)?
            .label(c.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
        let at = |w: f64| (20.0 * c.tf.at(w).norm().log10()).clamp(y0, y1);
        let in_range = |w: &f64| *w >= lo && *w <= hi;
        chart
            .draw_series(
                c.tf.poles()
                    .iter()
                    .copied()
                    .filter(in_range)
                    .map(|w| Cross::new((w, at(w)), 6, col.stroke_width(2))),
            )
            .map_err(perr)?;
        chart
            .draw_series(
                c.tf.zeros
                    .quoted
                    .iter()
                    .filter(|q| zero_is_imaginary(q) && in_range(&q.modulus()))
                    .map(|q| Circle::new((q.modulus(), at(q.modulus())), 6, col.stroke_width(2))),
            )
            .map_err(perr)?;
        chart
            .draw_series(
                c.tf.zeros
                    .quoted
                    .iter()
                    .filter(|q| !zero_is_imaginary(q) && in_range(&q.modulus()))
                    .map(|q| {
                        TriangleMarker::new((q.modulus(), at(q.modulus())), 7, col.stroke_width(2))
                    }),
            )
            .map_err(perr)?;
    }
    // Marker legend entries (no data).
    for (name, kind) in [
        ("pole (undamped ω)", 0),
        ("imaginary zero", 1),
        ("real / complex zero (at |z|)", 2),
    ] {
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(perr)?
            .label(name)
            .legend(move |(x, y)| -> DynElement<'static, DB, (i32, i32)> {
                match kind {
                    0 => Cross::new((x + 10, y), 5, BLACK.stroke_width(2)).into_dyn(),
                    1 => Circle::new((x + 10, y), 5, BLACK.stroke_width(2)).into_dyn(),
                    _ => TriangleMarker::new((x + 10, y), 6, BLACK.stroke_width(2)).into_dyn(),
                }
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", TICK_PX))
        .draw()
        .map_err(perr)?;
    Ok(())
}

/// Each curve's band (`sides` picks its lower and upper values), shaded in the curve's
/// colour and clipped to `[y0, y1]`: one polygon per run of frequencies where it is given.
/// The first band shaded gets a legend entry saying what it is.
fn shade_bands<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<LogCoord<f64>, RangedCoordf64>>,
    bode: &Bode,
    (y0, y1): (f64, f64),
    sides: impl Fn(&Band) -> (&Vec<f64>, &Vec<f64>),
) -> Result<(), Error> {
    let mut legend = true;
    for (i, c) in bode.curves.iter().enumerate() {
        let Some(band) = &c.band else {
            continue;
        };
        let (lower, upper) = sides(band);
        let style = colour(i).mix(0.25).filled();
        let mut runs: Vec<Vec<(f64, f64, f64)>> = vec![Vec::new()];
        for ((&w, &l), &u) in bode.omega.iter().zip(lower).zip(upper) {
            match runs.last_mut() {
                Some(run) if l.is_finite() && u.is_finite() => {
                    run.push((w, l.clamp(y0, y1), u.clamp(y0, y1)))
                }
                Some(run) if !run.is_empty() => runs.push(Vec::new()),
                _ => {}
            }
        }
        let polygons = runs.into_iter().filter(|r| r.len() > 1).map(|r| {
            let mut points: Vec<(f64, f64)> = r.iter().map(|&(w, _, u)| (w, u)).collect();
            points.extend(r.iter().rev().map(|&(w, l, _)| (w, l)));
            Polygon::new(points, style)
        });
        let drawn = chart.draw_series(polygons).map_err(perr)?;
        if std::mem::take(&mut legend) {
            let what = match band.kind {
                BandKind::Sigma => "±1-σ band (calibration)".to_string(),
                BandKind::Samples(n) => format!("5–95 % band ({n} draws)"),
            };
            drawn
                .label(what)
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], style));
        }
    }
    Ok(())
}

fn draw_phase<DB: DrawingBackend>(bode: &Bode, area: &DrawingArea<DB, Shift>) -> Result<(), Error> {
    let (lo, hi) = x_range(bode);
    let (pmin, pmax) = bode
        .curves
        .iter()
        .flat_map(|c| c.phase_deg.iter().copied())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !pmin.is_finite() {
        return Err(Error::Request("plot: no finite phase".into()));
    }
    let (y0, y1) = (
        (pmin / 90.0).floor() * 90.0 - 10.0,
        (pmax / 90.0).ceil() * 90.0 + 10.0,
    );
    let mut chart = frequency_chart(area, (lo, hi), (y0, y1), "phase (deg, unwrapped)")?;
    shade_bands(&mut chart, bode, (y0, y1), |b| (&b.lower_deg, &b.upper_deg))?;
    for (i, c) in bode.curves.iter().enumerate() {
        chart
            .draw_series(LineSeries::new(
                bode.omega.iter().copied().zip(c.phase_deg.iter().copied()),
                colour(i).stroke_width(2),
            ))
            .map_err(perr)?;
    }
    Ok(())
}

fn ramp(t: f64) -> RGBColor {
    // Blue (θ2 = first) to red (θ2 = last).
    let t = t.clamp(0.0, 1.0);
    RGBColor(
        (30.0 + 200.0 * t) as u8,
        (80.0 * (1.0 - t) + 30.0) as u8,
        (200.0 * (1.0 - t) + 30.0) as u8,
    )
}

/// The θ2 locus of `points` (values in degrees), as [`locus_svg_over`] draws it.
pub fn locus_svg(points: &[LocusPoint], radius: f64, title: &str) -> Result<String, Error> {
    locus_svg_over(points, radius, title, &Sweep::theta2(0.0, 1.0, 2))
}

/// The locus of `points` within `|s| ≤ radius`, in two panels: the s-plane (poles ×, zeros
/// ○, coloured from blue at the first value of the swept parameter to red at the last, the
/// legend naming the parameter and its unit), and each root against the parameter —
/// `Im s` for imaginary pairs (upper half), `−|s|` for real pairs and complex quadruples
/// (lower half), so that an imaginary pair turning real crosses the parameter axis. Only the
/// parameter's name and unit are read from `sweep`. Returns the SVG text.
pub fn locus_svg_over(
    points: &[LocusPoint],
    radius: f64,
    title: &str,
    sweep: &Sweep,
) -> Result<String, Error> {
    let (t0, t1) = points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.value), b.max(p.value))
        });
    let (t0, t1) = if t0.is_finite() { (t0, t1) } else { (0.0, 1.0) };
    let span = if t1 > t0 { t1 - t0 } else { 1.0 };
    let visible: Vec<&LocusPoint> = points.iter().filter(|p| p.s.norm() <= radius).collect();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1400, 720)).into_drawing_area();
        let rest = titled(&root, title)?;
        let (left, right) = rest.split_horizontally(700);
        let r = radius * 1.05;
        let mut chart = linear_chart(
            &left,
            "s-plane",
            (-r, r),
            (-r, r),
            ("Re s (rad/s)", "Im s (rad/s)"),
        )?;
        for line in [vec![(-r, 0.0), (r, 0.0)], vec![(0.0, -r), (0.0, r)]] {
            chart
                .draw_series(LineSeries::new(line, BLACK.mix(0.5)))
                .map_err(perr)?;
        }
        // Zeros first (hollow circles), then the poles above them (crosses, larger, thicker),
        // so that a pole sitting on stacked zeros stays visible.
        chart
            .draw_series(visible.iter().filter(|p| !p.pole).map(|p| {
                let col = ramp(sweep.fraction(p.value, (t0, span)));
                Circle::new((p.s.re, p.s.im), 5, col.stroke_width(1))
            }))
            .map_err(perr)?;
        chart
            .draw_series(visible.iter().filter(|p| p.pole).map(|p| {
                let col = ramp(sweep.fraction(p.value, (t0, span)));
                Cross::new((p.s.re, p.s.im), 7, col.stroke_width(3))
            }))
            .map_err(perr)?;
        // The colour scale in labelled steps.
        let steps: Vec<(String, f64)> = (0..=4)
            .map(|k| {
                let t = f64::from(k) / 4.0;
                (sweep.label(sweep.at_fraction(t, (t0, span))), t)
            })
            .collect();
        for (text, t) in steps {
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(perr)?
                .label(text)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], ramp(t).filled())
                });
        }
        for (name, pole) in [("pole", true), ("zero", false)] {
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(perr)?
                .label(name)
                .legend(
                    move |(x, y)| -> DynElement<'static, SVGBackend, (i32, i32)> {
                        if pole {
                            Cross::new((x + 7, y), 6, BLACK.stroke_width(3)).into_dyn()
                        } else {
                            Circle::new((x + 7, y), 5, BLACK.stroke_width(1)).into_dyn()
                        }
                    },
                );
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", TICK_PX))
            .draw()
            .map_err(perr)?;

        // Right: each root against θ2, one point per ± pair.
        let signed = |p: &LocusPoint| {
            if p.s.re.abs() <= 1e-12 * p.s.norm() {
                p.s.im
            } else {
                -p.s.norm()
            }
        };
        let pairs: Vec<&&LocusPoint> = visible
            .iter()
            .filter(|p| p.s.re > 0.0 || (p.s.re.abs() <= 1e-12 * p.s.norm() && p.s.im > 0.0))
            .filter(|p| p.s.re <= 0.0 || p.s.im >= 0.0)
            .collect();
        let mut chart = linear_chart(
            &right,
            &format!(
                "against {}: Im s of imaginary pairs (> 0), −|s| of real pairs (< 0)",
                sweep.symbol()
            ),
            (t0, t0 + span),
            (-r, r),
            (sweep.axis().as_str(), "root (rad/s)"),
        )?;
        chart
            .draw_series(LineSeries::new(
                vec![(t0, 0.0), (t0 + span, 0.0)],
                BLACK.mix(0.5),
            ))
            .map_err(perr)?;
        chart
            .draw_series(pairs.iter().filter(|p| !p.pole).map(|p| {
                let col = ramp(sweep.fraction(p.value, (t0, span)));
                Circle::new((p.value, signed(p)), 4, col.stroke_width(1))
            }))
            .map_err(perr)?;
        chart
            .draw_series(pairs.iter().filter(|p| p.pole).map(|p| {
                let col = ramp(sweep.fraction(p.value, (t0, span)));
                Cross::new((p.value, signed(p)), 5, col.stroke_width(3))
            }))
            .map_err(perr)?;
        root.present().map_err(perr)?;
    }
    Ok(svg)
}
