//! The colocated sets of any chain: its free modes and, for each joint, the free modes with
//! that joint locked — the zeros of the joint's colocated transfer (its torque to its own
//! angle), the paper's nj11 and nj22 on a 2-joint arm. What `secaflex convergence` and
//! `secaflex compare` follow, from a technique (the evaluator on the arm) or from the exact
//! model (its [`ExactModel::modes`] problems).

use modelgen::{Arm, ParamValues, Technique};

use crate::analysis::roots::Tolerances;
use crate::model::dynamic::DynamicModel;
use crate::model::exact::{ExactModel, Search};
use crate::model::sheet::check_chain;
use crate::Error;

/// The first set's name.
pub const FREE_MODES: &str = "free modes";

/// The sets of `arm`, in order: [`FREE_MODES`], then one per joint, base outwards: `nj11`,
/// `nj22` on a 2-joint arm (the paper's names), `<joint> locked` on any other.
pub fn names(arm: &Arm) -> Vec<String> {
    let n = arm.joints.len();
    std::iter::once(FREE_MODES.to_string())
        .chain(arm.joints.iter().enumerate().map(|(j, joint)| {
            if n == 2 {
                format!("nj{0}{0}", j + 1)
            } else {
                format!("{} locked", joint.name)
            }
        }))
        .collect()
}

/// The key of set `name` in JSON: `free_modes`, `nj11`, …, `<joint>_locked`.
pub fn json_key(name: &str) -> String {
    name.replace(' ', "_")
}

/// The lowest `k` moduli (rad/s) of each set of [`names`], technique `t` on the evaluator at
/// `p`. On a 2-joint arm through the paper's data sheet ([`DynamicModel::report`]: nj11, nj22
/// as the colocated zeros); on any other through the chain system's locked free modes.
pub fn of_technique(
    arm: &Arm,
    t: Technique,
    p: &ParamValues,
    k: usize,
    tol: &Tolerances,
) -> Result<Vec<Vec<f64>>, Error> {
    check_chain(arm)?;
    let m = DynamicModel::at(arm, t, modelgen::JointModel::Rigid, p)?;
    let first = |l: &crate::analysis::datasheet::RootList| -> Vec<f64> {
        l.quoted.iter().take(k).map(|q| q.modulus()).collect()
    };
    if arm.joints.len() == 2 {
        let r = m.report(tol)?;
        return Ok(vec![
            first(&r.free_modes),
            first(&r.zeros[0]),
            first(&r.zeros[2]),
        ]);
    }
    let chain = m.chain_with(p);
    let mut sets = vec![first(&chain.free_modes(tol)?)];
    for j in 0..arm.joints.len() {
        sets.push(first(&chain.locked(&[j]).free_modes(tol)?));
    }
    Ok(sets)
}

/// The lowest `k` moduli (rad/s) of each set of [`names`] from the exact model.
pub fn of_exact(
    model: &ExactModel,
    arm: &Arm,
    k: usize,
    s: &Search,
    tol: &Tolerances,
) -> Result<Vec<Vec<f64>>, Error> {
    let names = names(arm);
    let mut sets = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let locked: Vec<usize> = i.checked_sub(1).into_iter().collect();
        let r = model.lowest_roots(&model.modes(name, &locked), k, s)?;
        sets.push(
            r.root_list(tol)
                .quoted
                .iter()
                .map(|q| q.modulus())
                .collect(),
        );
    }
    Ok(sets)
}
