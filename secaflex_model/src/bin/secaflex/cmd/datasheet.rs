//! `secaflex datasheet`.

use secaflex_model::analysis::datasheet::Sheet;
use secaflex_model::model::sheet::exact_sheet;
use secaflex_model::model::{self, exact, select, Source};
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
        return exact_datasheet(a);
    }
    let req = m.request("datasheet")?;
    let src = m.source()?;
    let locks = locks(&src, &a.lock)?;
    let tol = Tolerances::default();
    let served = select(&src, &req)?;
    let sheet = served.sheet(&req, &locks, &tol)?;
    Ok(if a.json {
        note(&served);
        format!("{}\n", sheet.to_json())
    } else {
        text::sheet(&sheet, &served.describe(), paper_at(&sheet).as_ref())
    })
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
