//! `secaflex basis`.

use secaflex_model::analysis::basis::BasisReport;
use secaflex_model::model::select;
use secaflex_model::Tolerances;

use crate::args::BasisArgs;
use crate::model::note;
use crate::Res;

/// Every model flag applies (a finite-dimensional technique). A 2-joint arm gets the paper's
/// layout (inputs Γ1, Γ2; outputs θ1, θ2, tip), any other arm its joints and sensors.
pub fn run(a: &BasisArgs) -> Res<String> {
    let req = a.model.request("basis")?;
    let src = a.model.source()?;
    let served = select(&src, &req)?;
    note(&served);
    let tol = Tolerances::default();
    let chain = served.chain_model(&req)?;
    let r = if chain.chain.joint_names.len() == 2 {
        BasisReport::new(&served.arm_model(&req)?, &tol)?
    } else {
        BasisReport::of_chain(&chain, &tol)?
    };
    Ok(if a.json {
        format!("{}\n", r.to_json())
    } else {
        r.text()
    })
}
