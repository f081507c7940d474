//! The data sheet of a large evaluated model, whose transfers' problems and free modes are
//! solved on every core (`analysis::chain::PARALLEL_FROM` coordinates and more), against each
//! of its problems solved on its own on the test's thread: the same roots bit for bit and the
//! same ill-conditioning flags, rigid and flexible joints.
//!
//! Independent reference: the single-problem entry points (`ChainSystem::free_modes`,
//! `ChainSystem::transfer_zeros`, `analysis::zeros` for the transposed solve,
//! `conditioning::unsettled`), which run on the calling thread, one problem each, and share
//! neither the sheet's batches nor its threads nor its cache of solved problems; and the
//! solves counted against `ChainSystem::problem_count`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use nalgebra::Dyn;
use secaflex_model::analysis::chain::{joint_of, ChainSystem, TransferZeros, PARALLEL_FROM};
use secaflex_model::analysis::conditioning::{parallel, unsettled};
use secaflex_model::analysis::datasheet::RootList;
use secaflex_model::analysis::{solves_on_this_thread, zeros};
use secaflex_model::model::{select, ModelRequest, Source};
use secaflex_model::Tolerances;

/// Every transfer of `transfers` (a sheet's, of the system `sys`) against its problem solved
/// alone, and its flags against its transposed problem solved alone.
fn check_transfers(sys: &ChainSystem, transfers: &[TransferZeros], what: &str, tol: &Tolerances) {
    let n = sys.n_dof();
    assert!(!transfers.is_empty(), "{what}: no transfer");
    for t in transfers {
        let at = format!("{what}: {} → {}", t.input, t.output);
        let j = sys.joint(joint_of(&t.input)).unwrap();
        let o = sys.output(&t.output).unwrap();
        assert_eq!(t.zeros, sys.transfer_zeros(j, o, tol).unwrap(), "{at}");
        let (b, c) = (&sys.inputs[j], &sys.outputs[o].row);
        let flags = if parallel(b, c) {
            Vec::new()
        } else {
            let other = zeros(&sys.mass, &sys.stiffness, c, b, Dyn(n - 1), tol).map_or_else(
                |_| RootList {
                    roots: Vec::new(),
                    quoted: Vec::new(),
                    at_infinity: 0,
                },
                |z| RootList::from(&z),
            );
            unsettled(&t.zeros, &other)
        };
        assert_eq!(t.unsettled.as_ref(), Some(&flags), "{at}");
    }
}

fn check(req: ModelRequest) {
    let src = Source::Spec(Box::new(secaflex_model::default_arm().unwrap()));
    let tol = Tolerances::default();
    let served = select(&src, &req).unwrap();
    let chain = served.chain(&req).unwrap();
    let what = format!("{req:?}");
    // The locked systems (one coordinate fewer) solve theirs on every core too.
    assert!(chain.n_dof() > PARALLEL_FROM, "{what}: {}", chain.n_dof());
    // The solves the other threads made are counted on this one: as many as the sheet has.
    let before = solves_on_this_thread();
    let sheet = chain.sheet(&tol).unwrap();
    assert_eq!(
        solves_on_this_thread() - before,
        chain.problem_count(),
        "{what}"
    );
    assert_eq!(sheet.free_modes, chain.free_modes(&tol).unwrap(), "{what}");
    check_transfers(&chain, &sheet.transfers, &what, &tol);
    assert_eq!(sheet.locked.len(), 2, "{what}");
    for (j, l) in sheet.locked.iter().enumerate() {
        let sys = chain.locked(&[j]);
        let at = format!("{what}, {} locked", l.joint);
        assert_eq!(l.free_modes, sys.free_modes(&tol).unwrap(), "{at}");
        check_transfers(&sys, &l.transfers, &at, &tol);
    }
}

#[test]
fn a_large_sheet_solved_on_every_core_equals_its_problems_solved_one_by_one() {
    check(ModelRequest::fictitious(20));
    check(ModelRequest::fictitious(20).flexible_joints().theta2(30.0));
}
