//! The general data sheet of a generated chain ([`ChainSheet`]: free modes, every input →
//! output transfer with its transposed check, each joint locked in turn) on the condensed
//! problems of [`crate::model::condensed`], for chains whose joints are rigid coordinates
//! (up to [`modelgen_rt::condense::MAX_RIGID`]: the 3-link arm's three).
//!
//! Every eigenproblem of the sheet is brought to an `NF × NF` one as for the 2-joint data
//! sheet: the free modes with up to two joints locked (a system's free modes, and a
//! colocated transfer on a joint's torque and encoder, the free modes with that joint locked
//! too) by cyclic Jacobi or the tridiagonal QL on the symmetric condensed matrix; any other
//! transfer by the reduced pencil whose eliminated row and column are rigid coordinates, its
//! condensed matrix's eigenvalues by [`modelgen_rt::small::eigenvalues`]. A transfer's
//! transposed check (`bᵀ (M s² + K)⁻¹ c`) is another transfer's zeros when one has `c` as
//! its input and `b` as its output (the encoders' transfers between joints), else the
//! transposed problem solved on its own pivots. Each colocated problem is solved once.
//!
//! Where the condensed path refuses a problem (a singular `E_RC`, zeros near infinity:
//! [`crate::model::condensed::NEAR_INFINITE`], a non-convergence), that problem alone is
//! solved by the generic algorithm of [`crate::analysis`], on the same system; where the
//! structure does not hold at all (a stiffness on a joint, a non-positive spring, a joint
//! that is not a rigid coordinate), the whole sheet is [`ChainSystem::sheet_in`]'s.

use nalgebra::{Const, DefaultAllocator, SMatrix, SVector};

use crate::analysis::chain::{ChainSheet, ChainSystem, LockedSheet, TransferZeros};
use crate::analysis::conditioning::{parallel, unsettled};
use crate::analysis::datasheet::RootList;
use crate::analysis::roots::Tolerances;
use crate::analysis::{zeros, AnalysisError, EigAlloc, SquareDim};
use crate::model::condensed::{unit_on, Problems, Structure};

/// The free-mode problems a sheet has solved: their locked coordinates (in order) and roots.
type Solved = Vec<([Option<usize>; 2], RootList)>;

/// Everything of the sheet but the system's free modes, and those if asked.
type Sets = (Vec<TransferZeros>, Vec<LockedSheet>, Option<RootList>);

/// `v` with its entry on `locked` (if any) zero: what a locked system's vector is.
fn masked<const N: usize>(v: &SVector<f64, N>, locked: Option<usize>) -> SVector<f64, N> {
    let mut w = *v;
    if let Some(l) = locked {
        w[l] = 0.0;
    }
    w
}

/// `a` and `b` equal to the bit.
fn bits_equal<const N: usize>(a: &SVector<f64, N>, b: &SVector<f64, N>) -> bool {
    a.iter()
        .zip(b.iter())
        .all(|(x, y)| x.to_bits() == y.to_bits())
}

/// The free modes with the coordinates `locked` deleted (from `solved`, or solved now and
/// added there), of dimension `d`; `generic` where the condensed path refuses.
fn free_once<D: SquareDim, const N: usize, const NF: usize>(
    pb: &Problems<'_, N, NF>,
    solved: &mut Solved,
    locked: [Option<usize>; 2],
    d: D,
    generic: impl FnOnce() -> Result<RootList, AnalysisError>,
) -> Result<RootList, AnalysisError>
where
    DefaultAllocator: EigAlloc<D>,
{
    let key = match locked {
        [None, b] => [b, None],
        [Some(a), Some(b)] if b < a => [Some(b), Some(a)],
        k => k,
    };
    if let Some((_, z)) = solved.iter().find(|(k, _)| *k == key) {
        return Ok(z.clone());
    }
    let z = match pb.free(key, d) {
        Some(sp) => RootList::from(&sp),
        None => generic()?,
    };
    solved.push((key, z.clone()));
    Ok(z)
}

/// What checks a transfer's zeros (as the generic sheet's).
enum Check {
    /// Nothing: colocated.
    Colocated,
    /// The zeros of the transfer in this slot.
    Transfer(usize),
    /// Its own transposed solve (empty where it failed: it confirms nothing).
    Solved(RootList),
}

/// One system of the sheet: the chain, or it with joint `locked` held; `ds`, `dt` the
/// dimensions of its free modes and of its transfers; `generic` builds the system itself
/// for the problems the condensed path refuses.
struct View<DS, DT, G> {
    locked: Option<usize>,
    ds: DS,
    dt: DT,
    generic: G,
}

/// The free modes (if `with_free`) and every transfer of `view`, each transfer checked.
fn view_sets<DS, DT, G, const N: usize, const NF: usize>(
    sys: &ChainSystem<Const<N>>,
    input_names: &[String],
    pb: &Problems<'_, N, NF>,
    view: View<DS, DT, G>,
    with_free: bool,
    solved: &mut Solved,
    tol: &Tolerances,
) -> Result<(Option<RootList>, Vec<TransferZeros>), AnalysisError>
where
    DS: SquareDim,
    DT: SquareDim,
    G: Fn() -> ChainSystem<DS>,
    DefaultAllocator: EigAlloc<DS> + EigAlloc<DT>,
{
    let View {
        locked,
        ds,
        dt,
        generic,
    } = view;
    let lc = locked.map(|j| sys.joints[j]);
    let mut fallback: Option<ChainSystem<DS>> = None;
    let free = if with_free {
        Some(free_once(pb, solved, [lc, None], ds, || {
            fallback.get_or_insert_with(&generic).free_modes(tol)
        })?)
    } else {
        None
    };
    // The view's inputs and outputs (the locked system's, in its order), their vectors with
    // the locked coordinate's entry zero.
    let ins: Vec<usize> = (0..sys.inputs.len())
        .filter(|&j| Some(j) != locked)
        .collect();
    let outs: Vec<usize> = (0..sys.outputs.len())
        .filter(|&o| sys.outputs[o].joint.is_none_or(|j| Some(j) != locked))
        .collect();
    let bs: Vec<SVector<f64, N>> = ins.iter().map(|&j| masked(&sys.inputs[j], lc)).collect();
    let cs: Vec<SVector<f64, N>> = outs
        .iter()
        .map(|&o| masked(&sys.outputs[o].row, lc))
        .collect();
    let mut found = Vec::with_capacity(bs.len() * cs.len());
    let mut checks = Vec::with_capacity(found.capacity());
    for (vi, b) in bs.iter().enumerate() {
        for (vo, c) in cs.iter().enumerate() {
            let mut generic_zeros = || {
                fallback
                    .get_or_insert_with(&generic)
                    .transfer_zeros_in(vi, vo, dt, tol)
            };
            if parallel(b, c) {
                let x = b.iamax();
                let z = if unit_on(b, x) && unit_on(c, x) && pb_rigid(pb, x) {
                    free_once(pb, solved, [lc, Some(x)], dt, generic_zeros)?
                } else {
                    match pb.zeros(lc, b, c, dt) {
                        Some(sp) => RootList::from(&sp),
                        None => generic_zeros()?,
                    }
                };
                found.push(z);
                checks.push(Check::Colocated);
                continue;
            }
            found.push(match pb.zeros(lc, b, c, dt) {
                Some(sp) => RootList::from(&sp),
                None => generic_zeros()?,
            });
            let twin = (0..bs.len())
                .flat_map(|i2| (0..cs.len()).map(move |o2| (i2, o2)))
                .find(|&(i2, o2)| bits_equal(&bs[i2], c) && bits_equal(&cs[o2], b));
            checks.push(match twin {
                Some((i2, o2)) => Check::Transfer(i2 * cs.len() + o2),
                None => Check::Solved(match pb.zeros(lc, c, b, dt) {
                    Some(sp) => RootList::from(&sp),
                    None => {
                        let g = fallback.get_or_insert_with(&generic);
                        let (gb, gc) = (&g.inputs[vi], &g.outputs[vo].row);
                        zeros(&g.mass, &g.stiffness, gc, gb, dt, tol)
                            .map_or_else(|_| nothing(), |sp| RootList::from(&sp))
                    }
                }),
            });
        }
    }
    let transfers = checks
        .into_iter()
        .enumerate()
        .map(|(slot, check)| {
            let (vi, vo) = (slot / cs.len(), slot % cs.len());
            let z = &found[slot];
            TransferZeros {
                input: input_names[ins[vi]].clone(),
                output: sys.outputs[outs[vo]].name.clone(),
                unsettled: Some(match check {
                    Check::Colocated => Vec::new(),
                    Check::Transfer(t) => unsettled(z, &found[t]),
                    Check::Solved(other) => unsettled(z, &other),
                }),
                zeros: z.clone(),
            }
        })
        .collect();
    Ok((free, transfers))
}

/// M and K of `sys` as `SMatrix` (a function without the solvers' allocator bounds, under
/// which `OMatrix` of `Const` dimensions is a different type, sees them as such).
fn matrices<const N: usize>(
    sys: &ChainSystem<Const<N>>,
) -> (&SMatrix<f64, N, N>, &SMatrix<f64, N, N>) {
    (&sys.mass, &sys.stiffness)
}

/// True if `x` is one of the rigid coordinates of `pb`'s structure.
fn pb_rigid<const N: usize, const NF: usize>(pb: &Problems<'_, N, NF>, x: usize) -> bool {
    pb.rigid().contains(&x)
}

/// No root: a transposed check that failed (it confirms nothing: every zero is listed).
fn nothing() -> RootList {
    RootList {
        roots: Vec::new(),
        quoted: Vec::new(),
        at_infinity: 0,
    }
}

crate::fixed_size_fn! {
    /// The transfers, the locked systems and (`with_free`) the free modes of `sys` on the
    /// condensed problems; `None` if the structure `s` does not hold (no structure, a joint
    /// that is not one of its rigid coordinates, or values that break it).
    fn condensed_sets[const N: usize, const N1: usize, const N2: usize, const NF: usize](
        sys: &ChainSystem<Const<N>>,
        s: Option<&Structure<'_, NF>>,
        with_free: bool,
        tol: &Tolerances,
    ) -> Option<Result<Sets, AnalysisError>> {
        let s = s?;
        if !sys.joints.iter().all(|j| s.rigid.contains(j)) {
            return None;
        }
        let (m, k) = matrices(sys);
        let pb = Problems::of(m, k, s, tol)?;
        let names: Vec<String> = (0..sys.inputs.len()).map(|j| sys.input_name(j)).collect();
        let mut solved = Solved::new();
        let mut sets = || -> Result<Sets, AnalysisError> {
            // The locked systems first, as the generic sheet (their errors come first).
            let mut locked = Vec::with_capacity(sys.joints.len());
            for j in 0..sys.joints.len() {
                let view = View {
                    locked: Some(j),
                    ds: Const::<N1>,
                    dt: Const::<N2>,
                    generic: || sys.locked_in(&[j], Const::<N1>),
                };
                let (free, transfers) = view_sets(sys, &names, &pb, view, true, &mut solved, tol)?;
                locked.push(LockedSheet {
                    joint: sys.joint_names[j].clone(),
                    free_modes: free.ok_or(AnalysisError::DimensionMismatch)?,
                    transfers,
                });
            }
            let view = View {
                locked: None,
                ds: Const::<N>,
                dt: Const::<N1>,
                generic: || sys.clone(),
            };
            let (free, transfers) = view_sets(sys, &names, &pb, view, with_free, &mut solved, tol)?;
            Ok((transfers, locked, free))
        };
        Some(sets())
    }
}

crate::fixed_size_fn! {
    /// Everything of the data sheet of `sys` but its free modes (as
    /// [`ChainSystem::zero_sets_in`]) on the condensed problems where the structure `s`
    /// holds, the generic algorithm otherwise.
    pub fn zero_sets[const N: usize, const N1: usize, const N2: usize, const NF: usize](
        sys: &ChainSystem<Const<N>>,
        s: Option<&Structure<'_, NF>>,
        tol: &Tolerances,
    ) -> Result<(Vec<TransferZeros>, Vec<LockedSheet>), AnalysisError> {
        match condensed_sets::<N, N1, N2, NF>(sys, s, false, tol) {
            Some(sets) => sets.map(|(t, l, _)| (t, l)),
            None => sys.zero_sets_in(Const::<N1>, Const::<N2>, tol),
        }
    }
}

crate::fixed_size_fn! {
    /// The data sheet of `sys` (as [`ChainSystem::sheet_in`]) on the condensed problems where
    /// the structure `s` holds, the generic algorithm otherwise.
    pub fn sheet[const N: usize, const N1: usize, const N2: usize, const NF: usize](
        sys: &ChainSystem<Const<N>>,
        s: Option<&Structure<'_, NF>>,
        tol: &Tolerances,
    ) -> Result<ChainSheet, AnalysisError> {
        let Some(sets) = condensed_sets::<N, N1, N2, NF>(sys, s, true, tol) else {
            return sys.sheet_in(Const::<N1>, Const::<N2>, tol);
        };
        let (transfers, locked, free_modes) = sets?;
        Ok(ChainSheet {
            inputs: (0..sys.inputs.len()).map(|j| sys.input_name(j)).collect(),
            outputs: sys.outputs.iter().map(|o| o.name.clone()).collect(),
            n_dof: N,
            free_modes: free_modes.ok_or(AnalysisError::DimensionMismatch)?,
            transfers,
            locked,
            rigid_inertia: (0..sys.joints.len())
                .map(|j| (sys.joint_names[j].clone(), sys.rigid_inertia(j)))
                .collect(),
        })
    }
}
