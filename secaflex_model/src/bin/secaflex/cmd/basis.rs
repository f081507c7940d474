//! `secaflex basis`.

use secaflex_model::analysis::basis::BasisReport;
use secaflex_model::model::select;
use secaflex_model::Tolerances;

use crate::args::BasisArgs;
use crate::model::note;
use crate::Res;

/// Every model flag applies (a finite-dimensional technique).
pub fn run(a: &BasisArgs) -> Res<String> {
    let req = a.model.request("basis")?;
    let src = a.model.source()?;
    let served = select(&src, &req)?;
    note(&served);
    let r = BasisReport::new(&served.arm_model(&req)?, &Tolerances::default())?;
    Ok(if a.json {
        format!("{}\n", r.to_json())
    } else {
        r.text()
    })
}
