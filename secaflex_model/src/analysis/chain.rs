//! Any serial chain of links: the torque of each joint an input (`<joint>.torque`), each
//! sensor of the spec an output (by its name), the free modes and the zeros of every
//! input → output transfer, with any set of joints locked.
//!
//! A locked joint has its drive coordinate held fixed: the locked system is again a
//! [`ChainSystem`], of the remaining joints, with the outputs that do not read the locked
//! joint. The rigid modes are known from the structure: one per unlocked joint.
//!
//! Written once over the dimension, as the rest of the analysis: `ChainSystem` (`Dyn`, the
//! default) for the evaluator and any arm, `ChainSystem<Const<N>>` for a generated model's
//! fixed-size matrices, whose data sheet is [`ChainSystem::sheet_in`] with the dimensions
//! `N − 1` and `N − 2` of the transfers and of the locked systems' transfers.

use nalgebra::allocator::Allocator;
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{DMatrix, DefaultAllocator, Dim, Dyn, OMatrix, OVector, U1};

use crate::analysis::conditioning::{parallel, unsettled, Unsettled};
use crate::analysis::datasheet::{joint_inertia, RootList};
use crate::analysis::roots::Tolerances;
use crate::analysis::{
    add_solves, free_spectrum_with, pencil_is_colocated, pencil_zeros, rigid_motions,
    solves_on_this_thread, zero_pencil, zeros_with, AnalysisError, EigAlloc, RigidMotions,
    SquareDim, ZeroPencil,
};

/// The joint of an input name `<joint>.torque`.
pub fn joint_of(input: &str) -> &str {
    input.strip_suffix(".torque").unwrap_or(input)
}

/// A colocated problem `(M, K)` of a sheet, as [`ChainSystem::problem_count`] counts them.
type Pencil = (DMatrix<f64>, DMatrix<f64>);

/// `a` and `b` equal to the bit: the same problem for the solvers.
fn same<D: Dim>(a: &OVector<f64, D>, b: &OVector<f64, D>) -> bool
where
    DefaultAllocator: Allocator<D>,
{
    a.len() == b.len()
        && a.iter()
            .zip(b.iter())
            .all(|(x, y)| x.to_bits() == y.to_bits())
}

/// Systems of at least this many coordinates solve the independent problems of their sheet
/// (free modes, transfers and transposed checks, of the system and of each locked one) on
/// every core the machine has ([`Pool`]); a `Dyn` system only: the fixed-size path stays on
/// its thread and off the heap, and small systems do not pay for the threads.
pub const PARALLEL_FROM: usize = 40;

/// What a sheet's problems are for: the transfers alone, with each joint locked in turn
/// ([`ChainSystem::zero_sets_in`]), and the free modes too ([`ChainSystem::sheet_in`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Sheet {
    Transfers,
    ZeroSets,
    All,
}

/// A problem of a sheet: `(system, task)`, system 0 the chain itself and `1 + j` the chain with
/// joint `j` locked, `task` its index in that system's [`Plan`].
type Ref = (usize, usize);

/// One eigenproblem of a system's part of a sheet, planned before any is solved.
enum Task<D1: Dim>
where
    DefaultAllocator: Allocator<D1, D1>,
{
    /// The system's free modes.
    Free,
    /// The zeros of `input → output` from its colocated pencil (formed when planned, to be
    /// compared with the colocated problems planned before it).
    Colocated {
        input: usize,
        output: usize,
        pencil: ZeroPencil<D1>,
    },
    /// The zeros of `input → output`, or (`transposed`) its transposed check
    /// `bᵀ (M s² + K)⁻¹ c`: a non-colocated problem, its pencil formed where it is solved.
    Transfer {
        input: usize,
        output: usize,
        transposed: bool,
    },
}

impl<D1: Dim> Task<D1>
where
    DefaultAllocator: Allocator<D1, D1>,
{
    /// Its cost relative to the others of its dimension (the instructions measured at 130
    /// coordinates: a non-colocated solve about 2.5 times a symmetric one), for the order in
    /// which [`Pool`] hands the problems out (the longest first).
    fn weight(&self) -> usize {
        match self {
            Task::Free | Task::Colocated { .. } => 2,
            Task::Transfer { .. } => 5,
        }
    }
}

/// Where a transfer's zeros come from.
enum Slot {
    /// Its pencil cannot be formed.
    Failed(AnalysisError),
    /// A problem of the sheet: its own, or the same problem that another solves.
    Solved(Ref),
}

/// What checks a transfer's zeros: nothing (colocated), another transfer's zeros (the same
/// problem), or its own transposed solve.
enum Twin {
    Colocated,
    Transfer(usize),
    Solved(Ref),
}

/// A system's part of a sheet: its problems, and where each transfer's zeros (inputs outer,
/// as [`ChainSystem::transfers_in`] lists them) and their check come from.
struct Plan<D1: Dim>
where
    DefaultAllocator: Allocator<D1, D1>,
{
    tasks: Vec<Task<D1>>,
    slots: Vec<Slot>,
    twins: Vec<Twin>,
}

impl<D1: Dim> Plan<D1>
where
    DefaultAllocator: Allocator<D1, D1>,
{
    /// Nothing to solve: a system whose rigid motions failed (the sheet reports that error).
    fn empty() -> Self {
        Plan {
            tasks: Vec::new(),
            slots: Vec::new(),
            twins: Vec::new(),
        }
    }
}

/// The colocated problems of one dimension planned so far, `(M, K)` and the problem that
/// solves them: a joint's colocated zeros are the free modes of the system with that joint
/// locked, and with two joints locked the colocated zeros of either are the same problem;
/// each is solved once.
type Planned<D> = Vec<(OMatrix<f64, D, D>, OMatrix<f64, D, D>, Ref)>;

/// One system of a sheet as its solver sees it: the system, its rigid motions (if computed),
/// its plan and the dimension of its problems.
struct Part<'a, D: Dim, D1: Dim>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D> + Allocator<D1, D1>,
{
    sys: &'a ChainSystem<D>,
    rigid: Option<&'a RigidMotions<D>>,
    plan: &'a Plan<D1>,
    dim: D1,
}

impl<D: SquareDim, D1: SquareDim> Part<'_, D, D1>
where
    DefaultAllocator: EigAlloc<D> + EigAlloc<D1>,
{
    /// The roots of task `t`.
    fn solve(&self, t: usize, tol: &Tolerances) -> Result<RootList, AnalysisError> {
        self.sys
            .solve(&self.plan.tasks[t], self.rigid, self.dim, tol)
    }

    /// The roots of every task, in order.
    fn solve_all(&self, tol: &Tolerances) -> Vec<Result<RootList, AnalysisError>> {
        (0..self.plan.tasks.len())
            .map(|t| self.solve(t, tol))
            .collect()
    }
}

/// The rigid motions of a sheet's systems: the chain's (if needed) and each locked one's.
type SheetRigid<D, D1> = (
    Option<Result<RigidMotions<D>, AnalysisError>>,
    Vec<Result<RigidMotions<D1>, AnalysisError>>,
);

/// How a sheet's independent problems are solved, once all are planned: in order on this
/// thread ([`InOrder`]), or on every core ([`Pool`]).
trait Solver<D: Dim, D1: Dim, D2: Dim>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D> + Allocator<D1, D1> + Allocator<D1>,
    DefaultAllocator: Allocator<D2, D2>,
{
    /// The rigid motions of `main` (`None`: not needed) and of each of `locked`.
    fn rigid(
        &self,
        main: Option<&ChainSystem<D>>,
        locked: &[ChainSystem<D1>],
        tol: &Tolerances,
    ) -> SheetRigid<D, D1>;

    /// The roots of every task of `main` (system 0) and of each of `locked` (systems 1, …).
    fn solve(
        &self,
        main: Part<'_, D, D1>,
        locked: &[Part<'_, D1, D2>],
        tol: &Tolerances,
    ) -> Vec<Vec<Result<RootList, AnalysisError>>>;
}

/// Every problem solved in order on this thread (a fixed-size system stays on its thread and
/// off the heap, a small one does not pay for threads).
struct InOrder;

impl<D: SquareDim, D1: SquareDim, D2: SquareDim> Solver<D, D1, D2> for InOrder
where
    DefaultAllocator: EigAlloc<D> + EigAlloc<D1> + EigAlloc<D2>,
{
    fn rigid(
        &self,
        main: Option<&ChainSystem<D>>,
        locked: &[ChainSystem<D1>],
        tol: &Tolerances,
    ) -> SheetRigid<D, D1> {
        (
            main.map(|m| rigid_motions(&m.stiffness, tol)),
            locked
                .iter()
                .map(|l| rigid_motions(&l.stiffness, tol))
                .collect(),
        )
    }

    fn solve(
        &self,
        main: Part<'_, D, D1>,
        locked: &[Part<'_, D1, D2>],
        tol: &Tolerances,
    ) -> Vec<Vec<Result<RootList, AnalysisError>>> {
        std::iter::once(main.solve_all(tol))
            .chain(locked.iter().map(|p| p.solve_all(tol)))
            .collect()
    }
}

/// Every problem of the sheet, of every system, taken in turn by this many threads (this one
/// and the others), the longest first; each problem's result does not depend on which thread
/// solves it. A `Dyn` system only (its matrices are shared between the threads).
struct Pool(usize);

impl Solver<Dyn, Dyn, Dyn> for Pool {
    fn rigid(
        &self,
        main: Option<&ChainSystem>,
        locked: &[ChainSystem],
        tol: &Tolerances,
    ) -> SheetRigid<Dyn, Dyn> {
        let stiffness: Vec<&DMatrix<f64>> = main
            .into_iter()
            .chain(locked)
            .map(|s| &s.stiffness)
            .collect();
        let mut all = pooled(&stiffness, self.0, |k| rigid_motions(k, tol)).into_iter();
        let main = main.and_then(|_| all.next());
        (main, all.collect())
    }

    fn solve(
        &self,
        main: Part<'_, Dyn, Dyn>,
        locked: &[Part<'_, Dyn, Dyn>],
        tol: &Tolerances,
    ) -> Vec<Vec<Result<RootList, AnalysisError>>> {
        let parts: Vec<&Part<'_, Dyn, Dyn>> = std::iter::once(&main).chain(locked).collect();
        // Every task of every system, in the sheet's order, and the order they are handed out
        // in: the longest first (a stable sort: equal ones in the sheet's order).
        let all: Vec<Ref> = parts
            .iter()
            .enumerate()
            .flat_map(|(s, p)| (0..p.plan.tasks.len()).map(move |t| (s, t)))
            .collect();
        let cost = |&(s, t): &Ref| {
            let n = parts[s].dim.value();
            parts[s].plan.tasks[t].weight() * n * n * n
        };
        let mut order: Vec<usize> = (0..all.len()).collect();
        order.sort_by_key(|&i| std::cmp::Reverse(cost(&all[i])));
        let solved = pooled(&order, self.0, |&i| {
            let (s, t) = all[i];
            parts[s].solve(t, tol)
        });
        let mut by_task: Vec<(usize, Result<RootList, AnalysisError>)> =
            order.into_iter().zip(solved).collect();
        by_task.sort_by_key(|(i, _)| *i);
        let mut results = by_task.into_iter().map(|(_, r)| r);
        parts
            .iter()
            .map(|p| results.by_ref().take(p.plan.tasks.len()).collect())
            .collect()
    }
}

/// `f` of each item, in order, the items taken in turn by `threads` threads (this one and
/// `threads − 1` more); the solves the others make are counted on this thread.
fn pooled<W: Sync, T: Send>(items: &[W], threads: usize, f: impl Fn(&W) -> T + Sync) -> Vec<T> {
    let next = AtomicUsize::new(0);
    let work = || {
        let mut mine = Vec::new();
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            let Some(item) = items.get(i) else {
                return mine;
            };
            mine.push((i, f(item)));
        }
    };
    let mut done = std::thread::scope(|scope| {
        let helpers: Vec<_> = (1..threads.min(items.len()))
            .map(|_| {
                scope.spawn(|| {
                    let before = solves_on_this_thread();
                    let mine = work();
                    (mine, solves_on_this_thread() - before)
                })
            })
            .collect();
        let mut done = work();
        for h in helpers {
            let (mine, counted) = h.join().unwrap_or_else(|p| std::panic::resume_unwind(p));
            add_solves(counted);
            done.extend(mine);
        }
        done
    });
    // Every item was taken once, by one thread: back in the items' order.
    done.sort_by_key(|(i, _)| *i);
    done.into_iter().map(|(_, r)| r).collect()
}
/// The flexible free modes of `(m, k)`, whose stiffness has `rigid` rigid motions.
fn free_roots<D: SquareDim>(
    m: &OMatrix<f64, D, D>,
    k: &OMatrix<f64, D, D>,
    rigid: usize,
    tol: &Tolerances,
) -> Result<RootList, AnalysisError>
where
    DefaultAllocator: EigAlloc<D>,
{
    Ok(RootList::from(&free_spectrum_with(m, k, rigid, tol)?))
}

/// One output of a chain: a sensor of the spec.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainOutput<D: Dim = Dyn>
where
    DefaultAllocator: Allocator<D>,
{
    /// The sensor's name in the spec.
    pub name: String,
    /// Its row of C (applied to q̇ for a rate sensor).
    pub row: OVector<f64, D>,
    /// A rate sensor (tachometer, gyrometer): `y = row · q̇`.
    pub rate: bool,
    /// The joint whose coordinates it reads (encoders, tachometers, torquemeters): with that
    /// joint locked the output is left out.
    pub joint: Option<usize>,
}

/// The second-order system of a chain: `M q̈ + K q = Σ inputs[j] Γj`, `y = row · q` (or `q̇`).
#[derive(Debug, Clone, PartialEq)]
pub struct ChainSystem<D: Dim = Dyn>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    /// Mass matrix.
    pub mass: OMatrix<f64, D, D>,
    /// Stiffness matrix.
    pub stiffness: OMatrix<f64, D, D>,
    /// The joints' names, from the base outwards.
    pub joint_names: Vec<String>,
    /// Input column of each joint's torque.
    pub inputs: Vec<OVector<f64, D>>,
    /// Drive coordinate of each joint (the one a locked joint holds fixed).
    pub joints: Vec<usize>,
    /// Link-side angle of each joint (the drive coordinate for rigid joints).
    pub angles: Vec<usize>,
    /// The outputs, in the spec's sensor order.
    pub outputs: Vec<ChainOutput<D>>,
}

impl<D: SquareDim> ChainSystem<D>
where
    DefaultAllocator: EigAlloc<D>,
{
    /// Degrees of freedom.
    pub fn n_dof(&self) -> usize {
        self.mass.nrows()
    }

    /// The name of joint `j`'s input: `<joint>.torque`.
    pub fn input_name(&self, j: usize) -> String {
        format!("{}.torque", self.joint_names[j])
    }

    /// The index of a joint by name.
    pub fn joint(&self, name: &str) -> Option<usize> {
        self.joint_names.iter().position(|n| n == name)
    }

    /// The index of an output by name.
    pub fn output(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|o| o.name == name)
    }

    /// The system with the joints `locked` (indices, distinct) held fixed, of dimension `dl`
    /// (`n` less the number locked): their drive coordinates removed, their inputs and the
    /// outputs that read them left out.
    pub fn locked_in<L: Dim>(&self, locked: &[usize], dl: L) -> ChainSystem<L>
    where
        DefaultAllocator: Allocator<L, L> + Allocator<L>,
    {
        let gone: Vec<usize> = locked.iter().map(|&j| self.joints[j]).collect();
        let keep: Vec<usize> = (0..self.n_dof()).filter(|i| !gone.contains(i)).collect();
        let new_index = |i: usize| keep.iter().position(|&k| k == i);
        let sub = |m: &OMatrix<f64, D, D>| {
            OMatrix::<f64, L, L>::from_fn_generic(dl, dl, |a, b| m[(keep[a], keep[b])])
        };
        let vec =
            |v: &OVector<f64, D>| OVector::<f64, L>::from_fn_generic(dl, U1, |a, _| v[keep[a]]);
        let free: Vec<usize> = (0..self.joints.len())
            .filter(|j| !locked.contains(j))
            .collect();
        // A joint index of the original system → its index among the free joints.
        let renumber = |j: usize| free.iter().position(|&f| f == j);
        ChainSystem::<L> {
            mass: sub(&self.mass),
            stiffness: sub(&self.stiffness),
            joint_names: free.iter().map(|&j| self.joint_names[j].clone()).collect(),
            inputs: free.iter().map(|&j| vec(&self.inputs[j])).collect(),
            // A flexible joint's link-side angle stays when its motor is locked.
            joints: free
                .iter()
                .filter_map(|&j| new_index(self.joints[j]))
                .collect(),
            angles: free
                .iter()
                .filter_map(|&j| new_index(self.angles[j]))
                .collect(),
            outputs: self
                .outputs
                .iter()
                .filter(|o| o.joint.is_none_or(|j| !locked.contains(&j)))
                .map(|o| ChainOutput {
                    name: o.name.clone(),
                    row: vec(&o.row),
                    rate: o.rate,
                    joint: o.joint.and_then(renumber),
                })
                .collect(),
        }
    }

    /// The free modes (flexible roots, `s²`-sorted as every data sheet's sets).
    pub fn free_modes(&self, tol: &Tolerances) -> Result<RootList, AnalysisError> {
        let rigid = rigid_motions(&self.stiffness, tol)?;
        self.free_modes_with(&rigid, tol)
    }

    /// [`ChainSystem::free_modes`] with the system's rigid motions known.
    fn free_modes_with(
        &self,
        rigid: &RigidMotions<D>,
        tol: &Tolerances,
    ) -> Result<RootList, AnalysisError> {
        free_roots(&self.mass, &self.stiffness, rigid.0, tol)
    }

    /// The zeros of the transfer from joint `input`'s torque to output `output` (a rate
    /// sensor has the zeros of the position it differentiates, the extra `s` left out as the
    /// paper's ne sets do); `d1` is the dimension `n − 1`.
    pub fn transfer_zeros_in<D1: SquareDim>(
        &self,
        input: usize,
        output: usize,
        d1: D1,
        tol: &Tolerances,
    ) -> Result<RootList, AnalysisError>
    where
        DefaultAllocator: EigAlloc<D1>,
    {
        if self.n_dof() < 2 {
            return Err(AnalysisError::DimensionMismatch);
        }
        let (b, c) = (&self.inputs[input], &self.outputs[output].row);
        let z = zeros_with(&self.mass, &self.stiffness, None, b, c, d1, tol)?;
        Ok(RootList::from(&z))
    }

    /// This system's problems as system `system` of a sheet: its free modes (`free`, task 0),
    /// every transfer's zeros (a colocated problem of `planned` is not planned again; the
    /// others are added there), and the transposed checks that are not another transfer's
    /// problem (on rigid joints, the transposed solve of Γ2 → θ1 is Γ1 → θ2).
    fn plan<D1: SquareDim>(
        &self,
        system: usize,
        free: bool,
        d1: D1,
        planned: &mut Planned<D1>,
    ) -> Plan<D1>
    where
        DefaultAllocator: EigAlloc<D1>,
    {
        let mut tasks = Vec::new();
        if free {
            tasks.push(Task::Free);
        }
        let (m, k) = (&self.mass, &self.stiffness);
        let n_out = self.outputs.len();
        let mut slots = Vec::new();
        for input in 0..self.inputs.len() {
            for output in 0..n_out {
                let (b, c) = (&self.inputs[input], &self.outputs[output].row);
                let kind = if self.n_dof() < 2 {
                    Err(AnalysisError::DimensionMismatch)
                } else {
                    pencil_is_colocated(m, k, b, c, d1)
                };
                let next = (system, tasks.len());
                slots.push(
                    match kind.and_then(|colocated| {
                        colocated.then(|| zero_pencil(m, k, b, c, d1)).transpose()
                    }) {
                        Err(e) => Slot::Failed(e),
                        Ok(None) => {
                            tasks.push(Task::Transfer {
                                input,
                                output,
                                transposed: false,
                            });
                            Slot::Solved(next)
                        }
                        Ok(Some(p)) => {
                            let same = planned
                                .iter()
                                .find(|(pm, pk, _)| *pm == p.mass && *pk == p.stiffness);
                            if let Some(&(.., r)) = same {
                                Slot::Solved(r)
                            } else {
                                planned.push((p.mass.clone(), p.stiffness.clone(), next));
                                tasks.push(Task::Colocated {
                                    input,
                                    output,
                                    pencil: p,
                                });
                                Slot::Solved(next)
                            }
                        }
                    },
                );
            }
        }
        let mut twins = Vec::new();
        for j in 0..self.inputs.len() {
            for o in 0..n_out {
                let (b, c) = (&self.inputs[j], &self.outputs[o].row);
                if parallel(b, c) {
                    twins.push(Twin::Colocated);
                    continue;
                }
                let twin = (0..self.inputs.len())
                    .flat_map(|j2| (0..n_out).map(move |o2| (j2, o2)))
                    .find(|&(j2, o2)| same(&self.inputs[j2], c) && same(&self.outputs[o2].row, b));
                twins.push(match twin {
                    Some((j2, o2)) => Twin::Transfer(j2 * n_out + o2),
                    None => {
                        tasks.push(Task::Transfer {
                            input: j,
                            output: o,
                            transposed: true,
                        });
                        Twin::Solved((system, tasks.len() - 1))
                    }
                });
            }
        }
        Plan {
            tasks,
            slots,
            twins,
        }
    }

    /// The roots of `task` of this system, with its rigid motions if known.
    fn solve<D1: SquareDim>(
        &self,
        task: &Task<D1>,
        rigid: Option<&RigidMotions<D>>,
        d1: D1,
        tol: &Tolerances,
    ) -> Result<RootList, AnalysisError>
    where
        DefaultAllocator: EigAlloc<D1>,
    {
        let (m, k) = (&self.mass, &self.stiffness);
        let s = match *task {
            Task::Free => {
                let r = match rigid {
                    Some(r) => r.0,
                    None => rigid_motions(k, tol)?.0,
                };
                return free_roots(m, k, r, tol);
            }
            Task::Colocated {
                input,
                output,
                ref pencil,
            } => {
                let (b, c) = (&self.inputs[input], &self.outputs[output].row);
                pencil_zeros(m, k, rigid, b, c, pencil, tol)?
            }
            Task::Transfer {
                input,
                output,
                transposed,
            } => {
                let (b, c) = (&self.inputs[input], &self.outputs[output].row);
                let (b, c) = if transposed { (c, b) } else { (b, c) };
                zeros_with(m, k, rigid, b, c, d1, tol)?
            }
        };
        Ok(RootList::from(&s))
    }

    /// This system's transfers from its `plan` and the sheet's `results` (by [`Ref`]): the
    /// first transfer that failed is the error. A transposed solve that fails confirms
    /// nothing: every zero is then listed.
    fn assemble<D1: Dim>(
        &self,
        plan: &Plan<D1>,
        results: &[Vec<Result<RootList, AnalysisError>>],
    ) -> Result<Vec<TransferZeros>, AnalysisError>
    where
        DefaultAllocator: Allocator<D1, D1>,
    {
        let result = |(s, t): Ref| results[s][t].clone();
        let zeros = plan
            .slots
            .iter()
            .map(|slot| match slot {
                Slot::Failed(e) => Err(e.clone()),
                Slot::Solved(r) => result(*r),
            })
            .collect::<Result<Vec<RootList>, AnalysisError>>()?;
        let n_out = self.outputs.len();
        let none = || RootList {
            roots: Vec::new(),
            quoted: Vec::new(),
            at_infinity: 0,
        };
        Ok(plan
            .twins
            .iter()
            .enumerate()
            .map(|(slot, twin)| {
                let (j, o) = (slot / n_out, slot % n_out);
                let other = match twin {
                    Twin::Colocated => None,
                    Twin::Transfer(t) => Some(zeros[*t].clone()),
                    Twin::Solved(r) => Some(result(*r).unwrap_or_else(|_| none())),
                };
                TransferZeros {
                    input: self.input_name(j),
                    output: self.outputs[o].name.clone(),
                    unsettled: Some(other.map_or_else(Vec::new, |z| unsettled(&zeros[slot], &z))),
                    zeros: zeros[slot].clone(),
                }
            })
            .collect())
    }

    /// Inertia seen from joint `j` with the rest of the chain rigid (see
    /// [`crate::analysis::datasheet::joint_inertia`]).
    pub fn rigid_inertia(&self, j: usize) -> f64 {
        joint_inertia(&self.mass, self.angles[j], self.joints[j])
    }

    /// The zeros of every input → output transfer, inputs outer, both in spec order, each
    /// checked against the transposed solve ([`crate::analysis::conditioning`]); `d1` is the
    /// dimension `n − 1`.
    pub fn transfers_in<D1: SquareDim>(
        &self,
        d1: D1,
        tol: &Tolerances,
    ) -> Result<Vec<TransferZeros>, AnalysisError>
    where
        DefaultAllocator: EigAlloc<D1>,
    {
        // (No locked system: the second dimension is not used.)
        let (transfers, ..) = self.zero_sets_free(d1, d1, Sheet::Transfers, tol)?;
        Ok(transfers)
    }

    /// The threads that `tasks` independent problems of this system are solved on: every
    /// core, up to `tasks`, for a `Dyn` system of [`PARALLEL_FROM`] coordinates or more; 1
    /// otherwise (a fixed-size system stays on its thread and off the heap, a small one does
    /// not pay for threads).
    fn threads(&self, tasks: usize) -> usize {
        if D::try_to_usize().is_some() || self.n_dof() < PARALLEL_FROM {
            return 1;
        }
        std::thread::available_parallelism()
            .map_or(1, |t| t.get())
            .min(tasks)
    }

    /// Everything of the data sheet but the free modes: every transfer's zeros, and each joint
    /// locked in turn (free modes and the transfers of what remains); `d1` and `d2` are the
    /// dimensions `n − 1` (the transfers, a locked system) and `n − 2` (a locked system's
    /// transfers).
    pub fn zero_sets_in<D1: SquareDim, D2: SquareDim>(
        &self,
        d1: D1,
        d2: D2,
        tol: &Tolerances,
    ) -> Result<(Vec<TransferZeros>, Vec<LockedSheet>), AnalysisError>
    where
        DefaultAllocator: EigAlloc<D1> + EigAlloc<D2>,
    {
        let (transfers, locked, _) = self.zero_sets_free(d1, d2, Sheet::ZeroSets, tol)?;
        Ok((transfers, locked))
    }

    /// What `sheet` asks for (see [`Sheet`]): every problem planned first (the rigid motions
    /// of each system computed once for all its problems), then solved — a `Dyn` system of
    /// [`PARALLEL_FROM`] coordinates or more on every core ([`Pool`], on a `Dyn` copy: the same
    /// values, the same bits), otherwise in order ([`InOrder`]).
    #[allow(clippy::type_complexity)]
    fn zero_sets_free<D1: SquareDim, D2: SquareDim>(
        &self,
        d1: D1,
        d2: D2,
        sheet: Sheet,
        tol: &Tolerances,
    ) -> Result<(Vec<TransferZeros>, Vec<LockedSheet>, Option<RootList>), AnalysisError>
    where
        DefaultAllocator: EigAlloc<D1> + EigAlloc<D2>,
    {
        // (A chain of fewer than 2 coordinates has no transfer to solve: both dimensions 0.)
        let n = self.n_dof();
        let d2_used = sheet == Sheet::Transfers || d2.value() + 2 == n.max(2);
        if d1.value() + 1 != n.max(1) || !d2_used {
            return Err(AnalysisError::DimensionMismatch);
        }
        let threads = self.threads(usize::MAX);
        if threads < 2 {
            return self.zero_sets_by(d1, d2, sheet, tol, &InOrder);
        }
        let copy: ChainSystem = self.locked_in(&[], Dyn(n));
        let (e1, e2) = (Dyn(n - 1), Dyn(n.saturating_sub(2)));
        copy.zero_sets_by(e1, e2, sheet, tol, &Pool(threads))
    }

    /// [`ChainSystem::zero_sets_free`] solved by `solver`. Errors come in the order of the
    /// sheet: each locked system's (its rigid motions, its free modes, its transfers), then
    /// the system's rigid motions, its transfers, its free modes.
    #[allow(clippy::type_complexity)]
    fn zero_sets_by<D1: SquareDim, D2: SquareDim, S: Solver<D, D1, D2>>(
        &self,
        d1: D1,
        d2: D2,
        sheet: Sheet,
        tol: &Tolerances,
        solver: &S,
    ) -> Result<(Vec<TransferZeros>, Vec<LockedSheet>, Option<RootList>), AnalysisError>
    where
        DefaultAllocator: EigAlloc<D1> + EigAlloc<D2>,
    {
        let locked: Vec<ChainSystem<D1>> = match sheet {
            Sheet::Transfers => Vec::new(),
            _ => (0..self.joints.len())
                .map(|j| self.locked_in(&[j], d1))
                .collect(),
        };
        // The transfers alone use the rigid motions only for a non-colocated transfer.
        let needed = sheet != Sheet::Transfers
            || (self.n_dof() >= 2
                && !self
                    .inputs
                    .iter()
                    .all(|b| self.outputs.iter().all(|y| parallel(b, &y.row))));
        let (rigid, locked_rigid) = solver.rigid(needed.then_some(self), &locked, tol);
        let mut planned_locked: Planned<D2> = Vec::new();
        let mut planned: Planned<D1> = Vec::new();
        let mut locked_plans = Vec::new();
        for (i, (l, r)) in locked.iter().zip(&locked_rigid).enumerate() {
            locked_plans.push(match r {
                Ok(_) => {
                    // Its free modes (task 0) are the colocated zeros of the joint it locks.
                    planned.push((l.mass.clone(), l.stiffness.clone(), (1 + i, 0)));
                    l.plan(1 + i, true, d2, &mut planned_locked)
                }
                Err(_) => Plan::empty(),
            });
        }
        let free = sheet == Sheet::All && matches!(rigid, Some(Ok(_)));
        let plan = match rigid {
            Some(Err(_)) => Plan::empty(),
            _ => self.plan(0, free, d1, &mut planned),
        };
        let main_rigid = rigid.as_ref().and_then(|r| r.as_ref().ok());
        let main = Part {
            sys: self,
            rigid: main_rigid,
            plan: &plan,
            dim: d1,
        };
        let parts: Vec<Part<'_, D1, D2>> = locked
            .iter()
            .zip(&locked_rigid)
            .zip(&locked_plans)
            .map(|((sys, r), plan)| Part {
                sys,
                rigid: r.as_ref().ok(),
                plan,
                dim: d2,
            })
            .collect();
        let results = solver.solve(main, &parts, tol);
        let mut sheets = Vec::new();
        for (i, l) in locked.iter().enumerate() {
            if let Err(e) = &locked_rigid[i] {
                return Err(e.clone());
            }
            let free_modes = results[1 + i][0].clone()?;
            let transfers = l.assemble(&locked_plans[i], &results)?;
            sheets.push(LockedSheet {
                joint: self.joint_names[i].clone(),
                free_modes,
                transfers,
            });
        }
        if let Some(Err(e)) = &rigid {
            return Err(e.clone());
        }
        let transfers = self.assemble(&plan, &results)?;
        let free_modes = if free {
            Some(results[0][0].clone()?)
        } else {
            None
        };
        Ok((transfers, sheets, free_modes))
    }

    /// The number of eigenproblems [`ChainSystem::sheet_in`] solves: the free modes, each
    /// transfer's zeros and its transposed check, and for each joint locked its free modes
    /// and transfers likewise — each problem counted once, as the sheet shares them (a
    /// colocated transfer whose pencil is a locked system's free modes or another colocated
    /// transfer's, the check of a colocated transfer, a check that is another transfer's
    /// problem).
    pub fn problem_count(&self) -> usize
    where
        DefaultAllocator: EigAlloc<Dyn>,
    {
        let n = self.n_dof();
        let mut colocated: Vec<Pencil> = Vec::new();
        let mut colocated_locked: Vec<Pencil> = Vec::new();
        let mut count = 1;
        for j in 0..self.joints.len() {
            let l = self.locked_in(&[j], Dyn(n.saturating_sub(1)));
            count += 1 + l.transfer_count(&mut colocated_locked);
            colocated.push((l.mass, l.stiffness));
        }
        count + self.transfer_count(&mut colocated)
    }

    /// The eigenproblems the system's transfers add to a sheet's plan (a transfer's zeros and
    /// transposed check each one, a colocated problem once), given the colocated problems
    /// `solved` already planned (the ones it plans added).
    fn transfer_count(&self, solved: &mut Vec<Pencil>) -> usize
    where
        DefaultAllocator: EigAlloc<Dyn>,
    {
        if self.n_dof() < 2 {
            return 0;
        }
        let d1 = Dyn(self.n_dof() - 1);
        let mut count = 0;
        for b in &self.inputs {
            for y in &self.outputs {
                match zero_pencil(&self.mass, &self.stiffness, b, &y.row, d1) {
                    Ok(p) if p.colocated => {
                        if !solved
                            .iter()
                            .any(|(m, k)| *m == p.mass && *k == p.stiffness)
                        {
                            solved.push((p.mass, p.stiffness));
                            count += 1;
                        }
                    }
                    _ => count += 1,
                }
            }
        }
        for b in &self.inputs {
            for y in &self.outputs {
                let c = &y.row;
                let twin = self.inputs.iter().any(|b2| same(b2, c))
                    && self.outputs.iter().any(|y2| same(&y2.row, b));
                if !parallel(b, c) && !twin {
                    count += 1;
                }
            }
        }
        count
    }

    /// The data sheet of the chain: its free modes, every transfer's zeros, and each joint
    /// locked in turn (free modes and the transfers of what remains); `d1` and `d2` are the
    /// dimensions `n − 1` and `n − 2` (see [`ChainSystem::zero_sets_in`]).
    pub fn sheet_in<D1: SquareDim, D2: SquareDim>(
        &self,
        d1: D1,
        d2: D2,
        tol: &Tolerances,
    ) -> Result<ChainSheet, AnalysisError>
    where
        DefaultAllocator: EigAlloc<D1> + EigAlloc<D2>,
    {
        let (transfers, locked, free_modes) = self.zero_sets_free(d1, d2, Sheet::All, tol)?;
        Ok(ChainSheet {
            inputs: (0..self.inputs.len()).map(|j| self.input_name(j)).collect(),
            outputs: self.outputs.iter().map(|o| o.name.clone()).collect(),
            n_dof: self.n_dof(),
            // (`zero_sets_free` with `with_free` gives them whenever it succeeds.)
            free_modes: free_modes.ok_or(AnalysisError::DimensionMismatch)?,
            transfers,
            locked,
            rigid_inertia: (0..self.joints.len())
                .map(|j| (self.joint_names[j].clone(), self.rigid_inertia(j)))
                .collect(),
        })
    }
}

impl ChainSystem {
    /// The system with the joints `locked` (indices, distinct) held fixed (see
    /// [`ChainSystem::locked_in`]).
    pub fn locked(&self, locked: &[usize]) -> ChainSystem {
        self.locked_in(locked, Dyn(self.n_dof() - locked.len()))
    }

    /// The zeros of the transfer from joint `input`'s torque to output `output` (see
    /// [`ChainSystem::transfer_zeros_in`]).
    pub fn transfer_zeros(
        &self,
        input: usize,
        output: usize,
        tol: &Tolerances,
    ) -> Result<RootList, AnalysisError> {
        self.transfer_zeros_in(input, output, Dyn(self.n_dof().saturating_sub(1)), tol)
    }

    /// The zeros of every input → output transfer (see [`ChainSystem::transfers_in`]).
    pub fn transfers(&self, tol: &Tolerances) -> Result<Vec<TransferZeros>, AnalysisError> {
        self.transfers_in(Dyn(self.n_dof().saturating_sub(1)), tol)
    }

    /// Everything of the data sheet but the free modes (see [`ChainSystem::zero_sets_in`]).
    pub fn zero_sets(
        &self,
        tol: &Tolerances,
    ) -> Result<(Vec<TransferZeros>, Vec<LockedSheet>), AnalysisError> {
        let n = self.n_dof();
        self.zero_sets_in(Dyn(n.saturating_sub(1)), Dyn(n.saturating_sub(2)), tol)
    }

    /// The data sheet of the chain (see [`ChainSystem::sheet_in`]).
    pub fn sheet(&self, tol: &Tolerances) -> Result<ChainSheet, AnalysisError> {
        let n = self.n_dof();
        self.sheet_in(Dyn(n.saturating_sub(1)), Dyn(n.saturating_sub(2)), tol)
    }
}

/// The zeros of one transfer, by input and output name.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferZeros {
    /// `<joint>.torque`.
    pub input: String,
    /// The sensor's name.
    pub output: String,
    /// Its zeros.
    pub zeros: RootList,
    /// The zeros the transposed solve does not confirm (ill-conditioned: printed as
    /// computed, not to be trusted to their digits); `None` where no such check applies (the
    /// exact model).
    pub unsettled: Option<Vec<Unsettled>>,
}

/// One joint locked: the free modes and transfers of the rest of the chain.
#[derive(Debug, Clone, PartialEq)]
pub struct LockedSheet {
    /// The locked joint's name.
    pub joint: String,
    /// Free modes with the joint locked.
    pub free_modes: RootList,
    /// From the other joints' torques to the outputs that do not read the locked joint.
    pub transfers: Vec<TransferZeros>,
}

/// The data sheet of any chain.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainSheet {
    /// The inputs' names, `<joint>.torque`, base outwards.
    pub inputs: Vec<String>,
    /// The outputs' names, in the spec's sensor order.
    pub outputs: Vec<String>,
    /// Degrees of freedom (0 for the exact model).
    pub n_dof: usize,
    /// Free modes.
    pub free_modes: RootList,
    /// Every input × output pair, inputs outer.
    pub transfers: Vec<TransferZeros>,
    /// Each joint locked in turn, base outwards.
    pub locked: Vec<LockedSheet>,
    /// Rigid inertia seen from each joint, kg m², by joint name.
    pub rigid_inertia: Vec<(String, f64)>,
}
