//! `secaflex datasheet`.

use secaflex_model::analysis::datasheet::Sheet;
use secaflex_model::model::sheet::exact_sheet;
use secaflex_model::model::{self, error_bars, exact, select, uncertainty, Source};
use secaflex_model::render::text;
use secaflex_model::{paper, Tolerances};

use crate::args::{DatasheetArgs, TechniqueArg};
use crate::model::note;
use crate::{usage, Res};

/// Every model flag applies (subject to the technique).
pub fn run(a: &DatasheetArgs) -> Res<String> {
    let m = &a.model;
    let t = m.technique_arg()?;
    if a.roots.is_some() && t != TechniqueArg::Exact {
        return usage(format!(
            "--roots applies to --technique exact only (not {})",
            t.name()
        ));
    }
    if t == TechniqueArg::Exact {
        if a.uncertainty.is_some() {
            return usage(
                "--uncertainty applies to the discretising techniques, not to --technique exact"
                    .to_string(),
            );
        }
        if a.error_bars {
            return usage(
                "--error-bars applies to the discretising techniques, not to --technique exact \
                 (the exact model is the reference)"
                    .to_string(),
            );
        }
        return exact_datasheet(a);
    }
    let req = m.request("datasheet")?;
    if a.error_bars {
        if let Err(why) = error_bars::applicable(&req) {
            return usage(format!("--error-bars: {why}"));
        }
    }
    let src = m.source()?;
    let locks = locks(&src, &a.lock)?;
    let tol = Tolerances::default();
    let served = select(&src, &req)?;
    let sheet = served.sheet(&req, &locks, &tol)?;
    let mut json = sheet.to_json();
    let bars = if a.error_bars {
        Some(error_bars::error_bars(&src, &req, &locks, &json, &tol)?)
    } else {
        None
    };
    let spread = match &a.uncertainty {
        Some(file) => {
            let c = super::covariance(file, &src)?;
            let name = file.display().to_string();
            let samples = a.samples.map(|n| (n as usize, MC_SEED));
            Some(uncertainty::propagate(
                &src,
                &req,
                &locks,
                &json,
                (&c, &name),
                samples,
                &tol,
            )?)
        }
        None => None,
    };
    Ok(if a.json {
        note(&served);
        if let Some(b) = &bars {
            b.insert_into(&mut json);
        }
        if let Some(s) = &spread {
            s.insert_into(&mut json);
        }
        format!("{json}\n")
    } else {
        let mut rows: Vec<text::Annotation> = bars
            .iter()
            .map(|b| text::Annotation {
                label: match b.kind {
                    error_bars::ErrorKind::Exact => "vs exact",
                    error_bars::ErrorKind::Richardson => "est. err",
                },
                values: &b.error,
                percent: true,
            })
            .collect();
        if let Some(s) = &spread {
            rows.push(text::Annotation {
                label: "1σ lin",
                values: &s.sigma,
                percent: false,
            });
            if let Some((mc, _)) = &s.samples {
                rows.push(text::Annotation {
                    label: "1σ MC",
                    values: mc,
                    percent: false,
                });
            }
        }
        let mut o =
            text::sheet_annotated(&sheet, &served.describe(), paper_at(&sheet).as_ref(), &rows);
        if let Some(s) = &spread {
            o.push_str(&uncertainty_caption(s));
        }
        if let Some(b) = &bars {
            let largest: Vec<(&str, nalgebra::Complex<f64>, f64)> = b
                .largest
                .iter()
                .map(|l| (l.name.as_str(), l.root, l.error))
                .collect();
            o.push_str(&text::largest_errors(&error_caption(b), &largest));
        }
        o
    })
}

/// The seed of `--samples`' Monte-Carlo run.
pub const MC_SEED: u64 = 1;

/// What the σ rows are, in words.
fn uncertainty_caption(s: &uncertainty::Propagation) -> String {
    let mut o = format!(
        "\n1σ lin: ±1-σ of each root's modulus (rad/s) from the calibration's covariance, to \
         first order (central differences in ln p, step {} checked against {}; — where they disagree)\n",
        uncertainty::STEP,
        uncertainty::STEP / 2.0
    );
    if let Some((_, n)) = &s.samples {
        o.push_str(&format!(
            "1σ MC: the sample σ of {n} seeded draws of the fitted parameters (seed {MC_SEED})\n"
        ));
    }
    o
}

/// What the error rows are, in words.
fn error_caption(b: &error_bars::ErrorBars) -> String {
    match (b.kind, b.counts) {
        (error_bars::ErrorKind::Richardson, Some([n, n2, n4])) => format!(
            "est. err: (|computed| − |limit|)/|limit|, the limit by Richardson extrapolation over \
             {n}, {n2}, {n4} per link with each root's observed order (— where it does not converge monotonically)"
        ),
        _ => "vs exact: (|computed| − |exact|)/|exact|, the matching root (type and rank) of the \
              exact model of the same arm and configuration (— where it has none)"
            .to_string(),
    }
}

/// The joints `--lock` names, as indices (a usage error listing the joints for an unknown or
/// repeated one).
fn locks(src: &Source, names: &[String]) -> Res<Vec<usize>> {
    let arm = src.arm()?;
    let joints: Vec<&str> = arm.joints.iter().map(|j| j.name.as_str()).collect();
    let mut out = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let Some(j) = joints.iter().position(|n| n == name) else {
            return usage(format!(
                "--lock {name}: no such joint; joints are: {}",
                joints.join(", ")
            ));
        };
        if names[..i].contains(name) {
            return usage(format!("--lock {name} is given more than once"));
        }
        out.push(j);
    }
    Ok(out)
}

fn exact_datasheet(a: &DatasheetArgs) -> Res<String> {
    let m = &a.model;
    m.single_values("datasheet")?;
    m.check_technique(TechniqueArg::Exact)?;
    let src = m.source()?;
    let locks = locks(&src, &a.lock)?;
    let arm = src.arm_for(&m.set)?;
    let p = model::params(&arm, &m.set, m.theta2.first().copied())?;
    let roots = a.roots.map(usize::from);
    let sheet = exact_sheet(
        &arm,
        &p,
        roots,
        &locks,
        &exact::Search::default(),
        &Tolerances::default(),
    )?;
    Ok(if a.json {
        format!("{}\n", sheet.to_json())
    } else {
        let k = roots.unwrap_or(2 * arm.links.len());
        let source = format!(
            "exact model of {}, the {k} lowest roots of each set",
            src.spec_name()
        );
        text::sheet(&sheet, &source, paper_at(&sheet).as_ref())
    })
}

/// The paper's data sheet, beside which a data sheet at its configuration (θ2 = 0) of the
/// paper's arm is printed.
fn paper_at(s: &Sheet) -> Option<text::Reference> {
    s.paper
        .as_ref()
        .is_some_and(|r| r.theta2_deg == 0.0)
        .then(paper::datasheet)
}
