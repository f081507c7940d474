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

use nalgebra::{DMatrix, DVector, DefaultAllocator, Dim, Dyn, OMatrix, OVector, U1};

use crate::analysis::conditioning::{parallel, unsettled, Unsettled};
use crate::analysis::datasheet::{joint_inertia, RootList};
use crate::analysis::roots::Tolerances;
use crate::analysis::{
    add_solves, free_spectrum_with, pencil_zeros, rigid_motions, solves_on_this_thread,
    zero_pencil, zeros_with, AnalysisError, EigAlloc, RigidMotions, SquareDim, ZeroPencil,
};

/// The joint of an input name `<joint>.torque`.
pub fn joint_of(input: &str) -> &str {
    input.strip_suffix(".torque").unwrap_or(input)
}

/// The symmetric problems a sheet has solved, `(M, K)` and their roots: a joint's colocated
/// zeros are the free modes of the system with that joint locked, and with two joints locked
/// the colocated zeros of either are the same problem; each is solved once.
type Solved<D> = Vec<(OMatrix<f64, D, D>, OMatrix<f64, D, D>, RootList)>;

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

/// Systems of at least this many coordinates solve the independent problems of their
/// transfers on every core the machine has ([`solve_jobs`]); a `Dyn` system only: the
/// fixed-size path stays on its thread and off the heap, and small systems do not pay for
/// the threads.
pub const PARALLEL_FROM: usize = 40;

/// One non-colocated problem of a system's transfers: the zeros of `input → output`, its
/// pencil formed, or (`transposed`) that transfer's transposed check, `bᵀ (M s² + K)⁻¹ c`,
/// whose pencil is formed where it is solved.
struct Job<D1: Dim>
where
    DefaultAllocator: Allocator<D1, D1>,
{
    input: usize,
    output: usize,
    transposed: bool,
    pencil: Option<ZeroPencil<D1>>,
}

/// A transfer's zeros: known (a colocated problem) or a problem to solve.
enum Zeros<D1: Dim>
where
    DefaultAllocator: Allocator<D1, D1>,
{
    Known(Result<RootList, AnalysisError>),
    Queued(Job<D1>),
}

/// What checks a transfer's zeros: nothing (colocated), another transfer's zeros (the same
/// problem), or its own transposed solve.
enum Twin {
    Colocated,
    Transfer(usize),
    Solved,
}

/// The zeros of `(b, c)`: of its pencil when formed, else formed here.
#[allow(clippy::too_many_arguments)]
fn solve_job<D: SquareDim, D1: SquareDim>(
    m: &OMatrix<f64, D, D>,
    k: &OMatrix<f64, D, D>,
    rigid: Option<&RigidMotions<D>>,
    b: &OVector<f64, D>,
    c: &OVector<f64, D>,
    pencil: Option<&ZeroPencil<D1>>,
    d1: D1,
    tol: &Tolerances,
) -> Result<RootList, AnalysisError>
where
    DefaultAllocator: EigAlloc<D> + EigAlloc<D1>,
{
    let s = match pencil {
        Some(p) => pencil_zeros(m, k, rigid, b, c, p, tol)?,
        None => zeros_with(m, k, rigid, b, c, d1, tol)?,
    };
    Ok(RootList::from(&s))
}

/// The zeros of each job of `sys`, in order. A `Dyn` system of [`PARALLEL_FROM`] coordinates
/// or more solves them on every core (its matrices copied to `DMatrix`, the same values: each
/// job's arithmetic, and so its bits, are those of the sequential solve); otherwise one
/// after the other on this thread.
fn solve_jobs<D: SquareDim, D1: SquareDim>(
    sys: &ChainSystem<D>,
    rigid: Option<&RigidMotions<D>>,
    jobs: Vec<Job<D1>>,
    d1: D1,
    tol: &Tolerances,
) -> Vec<Result<RootList, AnalysisError>>
where
    DefaultAllocator: EigAlloc<D> + EigAlloc<D1>,
{
    let vectors = |job: &Job<D1>| {
        let (b, c) = (&sys.inputs[job.input], &sys.outputs[job.output].row);
        if job.transposed {
            (c, b)
        } else {
            (b, c)
        }
    };
    let threads = sys.threads(jobs.len());
    let (m, k) = (&sys.mass, &sys.stiffness);
    if threads < 2 {
        return jobs
            .iter()
            .map(|job| {
                let (b, c) = vectors(job);
                solve_job(m, k, rigid, b, c, job.pencil.as_ref(), d1, tol)
            })
            .collect();
    }
    let dv = |v: &OVector<f64, D>| DVector::from_fn(v.len(), |i, _| v[i]);
    // Each pencil dropped once copied: one copy of the pencils at a time.
    let dyn_jobs: Vec<DynJob> = jobs
        .into_iter()
        .map(|job| {
            let (b, c) = vectors(&job);
            let pencil = job.pencil.map(|p| ZeroPencil {
                mass: dmatrix(&p.mass),
                stiffness: dmatrix(&p.stiffness),
                colocated: p.colocated,
            });
            (dv(b), dv(c), pencil)
        })
        .collect();
    let rigid = rigid.map(|(r, phi)| (*r, dmatrix(phi)));
    solve_parallel(
        &dmatrix(m),
        &dmatrix(k),
        rigid.as_ref(),
        &dyn_jobs,
        threads,
        tol,
    )
}

/// `x` as a `DMatrix`, the same values.
fn dmatrix<D: Dim>(x: &OMatrix<f64, D, D>) -> DMatrix<f64>
where
    DefaultAllocator: Allocator<D, D>,
{
    DMatrix::from_fn(x.nrows(), x.ncols(), |i, j| x[(i, j)])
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

/// A job of [`solve_parallel`]: `b`, `c` and the pencil of `(b, c)` if formed.
type DynJob = (DVector<f64>, DVector<f64>, Option<ZeroPencil<Dyn>>);

/// The zeros of each job, in order, the jobs taken in turn by `threads` threads (this one
/// and `threads − 1` more); each job's result does not depend on which thread solves it.
fn solve_parallel(
    m: &DMatrix<f64>,
    k: &DMatrix<f64>,
    rigid: Option<&RigidMotions<Dyn>>,
    jobs: &[DynJob],
    threads: usize,
    tol: &Tolerances,
) -> Vec<Result<RootList, AnalysisError>> {
    let next = AtomicUsize::new(0);
    let d1 = Dyn(m.nrows().saturating_sub(1));
    let work = || {
        let mut mine = Vec::new();
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            let Some((b, c, pencil)) = jobs.get(i) else {
                return mine;
            };
            mine.push((i, solve_job(m, k, rigid, b, c, pencil.as_ref(), d1, tol)));
        }
    };
    let mut done = std::thread::scope(|scope| {
        let helpers: Vec<_> = (1..threads)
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
    // Every job was taken once, by one thread: back in the jobs' order.
    done.sort_by_key(|(i, _)| *i);
    done.into_iter().map(|(_, r)| r).collect()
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
        self.transfer_zeros_with(input, output, None, d1, tol, &mut Vec::new())
    }

    /// [`ChainSystem::transfer_zeros_in`] with the system's rigid motions, if known.
    fn transfer_zeros_with<D1: SquareDim>(
        &self,
        input: usize,
        output: usize,
        rigid: Option<&RigidMotions<D>>,
        d1: D1,
        tol: &Tolerances,
        solved: &mut Solved<D1>,
    ) -> Result<RootList, AnalysisError>
    where
        DefaultAllocator: EigAlloc<D1>,
    {
        match self.transfer_pencil(input, output, rigid, d1, tol, solved)? {
            Zeros::Known(z) => z,
            Zeros::Queued(job) => {
                let (b, c) = (&self.inputs[job.input], &self.outputs[job.output].row);
                solve_job(
                    &self.mass,
                    &self.stiffness,
                    rigid,
                    b,
                    c,
                    job.pencil.as_ref(),
                    d1,
                    tol,
                )
            }
        }
    }

    /// The zeros of transfer `input → output` when they are a colocated problem (from
    /// `solved`, or solved now and added there), or its non-colocated pencil, to solve.
    fn transfer_pencil<D1: SquareDim>(
        &self,
        input: usize,
        output: usize,
        rigid: Option<&RigidMotions<D>>,
        d1: D1,
        tol: &Tolerances,
        solved: &mut Solved<D1>,
    ) -> Result<Zeros<D1>, AnalysisError>
    where
        DefaultAllocator: EigAlloc<D1>,
    {
        if self.n_dof() < 2 {
            return Err(AnalysisError::DimensionMismatch);
        }
        let (b, c) = (&self.inputs[input], &self.outputs[output].row);
        let (m, k) = (&self.mass, &self.stiffness);
        let p = zero_pencil(m, k, b, c, d1)?;
        if !p.colocated {
            return Ok(Zeros::Queued(Job {
                input,
                output,
                transposed: false,
                pencil: Some(p),
            }));
        }
        if let Some((.., z)) = solved
            .iter()
            .find(|(m, k, _)| *m == p.mass && *k == p.stiffness)
        {
            return Ok(Zeros::Known(Ok(z.clone())));
        }
        let z = pencil_zeros(m, k, rigid, b, c, &p, tol).map(|s| RootList::from(&s));
        if let Ok(z) = &z {
            solved.push((p.mass, p.stiffness, z.clone()));
        }
        Ok(Zeros::Known(z))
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
        let colocated = self
            .inputs
            .iter()
            .all(|b| self.outputs.iter().all(|y| parallel(b, &y.row)));
        if colocated || self.n_dof() < 2 {
            return self.transfers_with(None, d1, tol, &mut Vec::new());
        }
        let rigid = rigid_motions(&self.stiffness, tol)?;
        self.transfers_with(Some(&rigid), d1, tol, &mut Vec::new())
    }

    /// [`ChainSystem::transfers_in`] with the system's rigid motions (`None`: computed by
    /// each transfer that needs them). The colocated problems are solved (or taken from
    /// `solved`) in order; the non-colocated ones and the transposed checks are independent
    /// problems, solved together ([`solve_jobs`]: on every core for a large `Dyn` system).
    fn transfers_with<D1: SquareDim>(
        &self,
        rigid: Option<&RigidMotions<D>>,
        d1: D1,
        tol: &Tolerances,
        solved: &mut Solved<D1>,
    ) -> Result<Vec<TransferZeros>, AnalysisError>
    where
        DefaultAllocator: EigAlloc<D1>,
    {
        let n_out = self.outputs.len();
        // Each transfer's zeros; a queued one's slot is filled from its job's result below.
        let mut zeros = Vec::new();
        let mut jobs = Vec::new();
        for j in 0..self.inputs.len() {
            for o in 0..n_out {
                zeros.push(match self.transfer_pencil(j, o, rigid, d1, tol, solved) {
                    Ok(Zeros::Known(z)) => z,
                    Ok(Zeros::Queued(job)) => {
                        jobs.push(job);
                        Err(AnalysisError::DimensionMismatch)
                    }
                    Err(e) => Err(e),
                });
            }
        }
        // The transposed solve of `j → o` is the same problem as the transfer `j' → o'` whose
        // input column is `o`'s row and output row `j`'s column, when there is one (on rigid
        // joints, Γ2 → θ1 and Γ1 → θ2): its zeros are taken from there, solved once.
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
                        jobs.push(Job {
                            input: j,
                            output: o,
                            transposed: true,
                            pencil: None,
                        });
                        Twin::Solved
                    }
                });
            }
        }
        // A transposed solve that fails confirms nothing: every zero is listed.
        let none = RootList {
            roots: Vec::new(),
            quoted: Vec::new(),
            at_infinity: 0,
        };
        let mut checks = vec![none.clone(); zeros.len()];
        let slots: Vec<(usize, bool)> = jobs
            .iter()
            .map(|job| (job.input * n_out + job.output, job.transposed))
            .collect();
        let results = solve_jobs(self, rigid, jobs, d1, tol);
        for ((slot, transposed), z) in slots.into_iter().zip(results) {
            if transposed {
                checks[slot] = z.unwrap_or_else(|_| none.clone());
            } else {
                zeros[slot] = z;
            }
        }
        let zeros = zeros
            .into_iter()
            .collect::<Result<Vec<RootList>, AnalysisError>>()?;
        let mut out = Vec::new();
        for (slot, (twin, check)) in twins.into_iter().zip(checks).enumerate() {
            let (j, o) = (slot / n_out, slot % n_out);
            let other = match twin {
                Twin::Colocated => None,
                Twin::Transfer(t) => Some(zeros[t].clone()),
                Twin::Solved => Some(check),
            };
            out.push(TransferZeros {
                input: self.input_name(j),
                output: self.outputs[o].name.clone(),
                unsettled: Some(other.map_or_else(Vec::new, |z| unsettled(&zeros[slot], &z))),
                zeros: zeros[slot].clone(),
            });
        }
        Ok(out)
    }

    /// The free modes and every transfer of the system, its rigid motions computed once.
    fn sets_in<D1: SquareDim>(
        &self,
        d1: D1,
        tol: &Tolerances,
        solved: &mut Solved<D1>,
    ) -> Result<(RootList, Vec<TransferZeros>), AnalysisError>
    where
        DefaultAllocator: EigAlloc<D1>,
    {
        let rigid = rigid_motions(&self.stiffness, tol)?;
        let with = (self.n_dof() >= 2).then_some(&rigid);
        let (free, transfers) =
            self.free_modes_beside(rigid.0, tol, || self.transfers_with(with, d1, tol, solved));
        Ok((free?, transfers?))
    }

    /// The free modes of the system with `r` rigid motions and
    /// `then()`: for a large `Dyn` system ([`PARALLEL_FROM`]) the free modes on another
    /// thread meanwhile (on a `DMatrix` copy: the same values, the same bits), otherwise
    /// one after the other.
    fn free_modes_beside<T>(
        &self,
        r: usize,
        tol: &Tolerances,
        then: impl FnOnce() -> T,
    ) -> (Result<RootList, AnalysisError>, T) {
        if self.threads(2) < 2 {
            let free = free_roots(&self.mass, &self.stiffness, r, tol);
            return (free, then());
        }
        let (m, k) = (dmatrix(&self.mass), dmatrix(&self.stiffness));
        std::thread::scope(|scope| {
            let helper = scope.spawn(|| {
                let before = solves_on_this_thread();
                let free = free_roots::<Dyn>(&m, &k, r, tol);
                (free, solves_on_this_thread() - before)
            });
            let t = then();
            let (free, counted) = helper
                .join()
                .unwrap_or_else(|p| std::panic::resume_unwind(p));
            add_solves(counted);
            (free, t)
        })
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
        let (transfers, locked, _) = self.zero_sets_free(d1, d2, false, tol)?;
        Ok((transfers, locked))
    }

    /// [`ChainSystem::zero_sets_in`], and (`with_free`) the system's free modes, the
    /// system's rigid motions computed once for all its transfers and its free modes.
    #[allow(clippy::type_complexity)]
    fn zero_sets_free<D1: SquareDim, D2: SquareDim>(
        &self,
        d1: D1,
        d2: D2,
        with_free: bool,
        tol: &Tolerances,
    ) -> Result<(Vec<TransferZeros>, Vec<LockedSheet>, Option<RootList>), AnalysisError>
    where
        DefaultAllocator: EigAlloc<D1> + EigAlloc<D2>,
    {
        // (A chain of fewer than 2 coordinates has no transfer to solve: both dimensions 0.)
        let n = self.n_dof();
        if d1.value() + 1 != n.max(1) || d2.value() + 2 != n.max(2) {
            return Err(AnalysisError::DimensionMismatch);
        }
        // The system's free modes beside the rest (its rigid motions' error, if any, comes
        // after the locked systems' errors, as they are computed first).
        let rigid = rigid_motions(&self.stiffness, tol);
        let sets = || {
            // The locked systems' free modes are the colocated zeros of the joints they lock.
            let mut solved: Solved<D1> = Vec::new();
            let mut solved_locked: Solved<D2> = Vec::new();
            let mut locked = Vec::new();
            for j in 0..self.joints.len() {
                let l = self.locked_in(&[j], d1);
                let (free_modes, transfers) = l.sets_in(d2, tol, &mut solved_locked)?;
                solved.push((l.mass, l.stiffness, free_modes.clone()));
                locked.push(LockedSheet {
                    joint: self.joint_names[j].clone(),
                    free_modes,
                    transfers,
                });
            }
            let rigid = rigid.as_ref().map_err(Clone::clone)?;
            let transfers = self.transfers_with((n >= 2).then_some(rigid), d1, tol, &mut solved)?;
            Ok((transfers, locked))
        };
        let (free, sets) = match (&rigid, with_free) {
            (Ok(r), true) => {
                let (free, sets) = self.free_modes_beside(r.0, tol, sets);
                (Some(free), sets)
            }
            _ => (None, sets()),
        };
        let (transfers, locked) = sets?;
        Ok((transfers, locked, free.transpose()?))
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

    /// The eigenproblems [`ChainSystem::transfers_with`] solves, given the colocated problems
    /// `solved` already solved (the ones it solves added).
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
        let (transfers, locked, free_modes) = self.zero_sets_free(d1, d2, true, tol)?;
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
