//! `secaflex datasheet`.

use secaflex_model::model::{self, exact, select};
use secaflex_model::render::text;
use secaflex_model::Tolerances;
use secaflex_model::{paper, Report};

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
        return exact_datasheet(a);
    }
    let req = m.request("datasheet")?;
    let src = m.source()?;
    let tol = Tolerances::default();
    let served = select(&src, &req)?;
    let report = served.report(&req, &tol)?;
    Ok(if a.json {
        note(&served);
        format!("{}\n", report.to_json())
    } else {
        text::datasheet(&report, &served.describe(), paper_at(&report).as_ref())
    })
}

fn exact_datasheet(a: &DatasheetArgs) -> Res<String> {
    let m = &a.model;
    m.single_values("datasheet")?;
    m.check_technique(TechniqueArg::Exact)?;
    let src = m.source()?;
    let arm = src.arm_for(&m.set)?;
    let p = model::params(&arm, &m.set, m.theta2.first().copied())?;
    let roots = usize::from(a.roots.unwrap_or(4));
    let report = exact::ExactModel::new(&arm, &p)?.report(
        roots,
        &exact::Search::default(),
        &Tolerances::default(),
    )?;
    Ok(if a.json {
        format!("{}\n", report.to_json())
    } else {
        let source = format!(
            "exact model of {}, the {roots} lowest roots of each set",
            src.spec_name()
        );
        text::datasheet(&report, &source, paper_at(&report).as_ref())
    })
}

/// The paper's data sheet, beside which a data sheet at its configuration (θ2 = 0) is printed.
fn paper_at(r: &Report) -> Option<text::Reference> {
    (r.theta2_deg == 0.0).then(paper::datasheet)
}
