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
use nalgebra::{DMatrix, DefaultAllocator, Dim, Dyn, OMatrix, OVector, U1};

use crate::analysis::conditioning::{parallel, unsettled, Unsettled};
use crate::analysis::datasheet::{joint_inertia, RootList};
use crate::analysis::roots::Tolerances;
use crate::analysis::{
    free_spectrum_with, pencil_zeros, rigid_motions, zero_pencil, zeros_with, AnalysisError,
    EigAlloc, RigidMotions, SquareDim,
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
        let s = free_spectrum_with(&self.mass, &self.stiffness, rigid.0, tol)?;
        Ok(RootList::from(&s))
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
        if self.n_dof() < 2 {
            return Err(AnalysisError::DimensionMismatch);
        }
        let (b, c) = (&self.inputs[input], &self.outputs[output].row);
        let (m, k) = (&self.mass, &self.stiffness);
        let p = zero_pencil(m, k, b, c, d1)?;
        if p.colocated {
            if let Some((.., z)) = solved
                .iter()
                .find(|(m, k, _)| *m == p.mass && *k == p.stiffness)
            {
                return Ok(z.clone());
            }
            let z = RootList::from(&pencil_zeros(m, k, rigid, b, c, &p, tol)?);
            solved.push((p.mass, p.stiffness, z.clone()));
            return Ok(z);
        }
        Ok(RootList::from(&pencil_zeros(m, k, rigid, b, c, &p, tol)?))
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
    /// each transfer that needs them).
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
        let mut out = Vec::new();
        for j in 0..self.inputs.len() {
            for (o, y) in self.outputs.iter().enumerate() {
                out.push(TransferZeros {
                    input: self.input_name(j),
                    output: y.name.clone(),
                    zeros: self.transfer_zeros_with(j, o, rigid, d1, tol, solved)?,
                    unsettled: None,
                });
            }
        }
        // The transposed solve of `j → o` is the same problem as the transfer `j' → o'` whose
        // input column is `o`'s row and output row `j`'s column, when there is one (on rigid
        // joints, Γ2 → θ1 and Γ1 → θ2): its zeros are taken from there, solved once.
        let n_out = self.outputs.len();
        for j in 0..self.inputs.len() {
            for o in 0..n_out {
                let (b, c) = (&self.inputs[j], &self.outputs[o].row);
                let twin = (0..self.inputs.len())
                    .flat_map(|j2| (0..n_out).map(move |o2| (j2, o2)))
                    .find(|&(j2, o2)| same(&self.inputs[j2], c) && same(&self.outputs[o2].row, b))
                    .map(|(j2, o2)| out[j2 * n_out + o2].zeros.clone());
                let u = self.unsettled(j, o, &out[j * n_out + o].zeros, twin, rigid, d1, tol);
                out[j * n_out + o].unsettled = Some(u);
            }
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
        let free = self.free_modes_with(&rigid, tol)?;
        let rigid = (self.n_dof() >= 2).then_some(&rigid);
        Ok((free, self.transfers_with(rigid, d1, tol, solved)?))
    }

    /// The zeros of transfer `input → output` that the transposed solve (`bᵀ (M s² + K)⁻¹ c`,
    /// the same transfer) does not confirm; `solved`, that solve's zeros when another transfer
    /// of the system is the same problem. A transposed solve that fails confirms nothing:
    /// every zero is listed.
    #[allow(clippy::too_many_arguments)]
    fn unsettled<D1: SquareDim>(
        &self,
        input: usize,
        output: usize,
        zeros: &RootList,
        solved: Option<RootList>,
        rigid: Option<&RigidMotions<D>>,
        d1: D1,
        tol: &Tolerances,
    ) -> Vec<Unsettled>
    where
        DefaultAllocator: EigAlloc<D1>,
    {
        let (b, c) = (&self.inputs[input], &self.outputs[output].row);
        if parallel(b, c) {
            return Vec::new();
        }
        let none = RootList {
            roots: Vec::new(),
            quoted: Vec::new(),
            at_infinity: 0,
        };
        let other = match solved {
            Some(z) => z,
            None => zeros_with(&self.mass, &self.stiffness, rigid, c, b, d1, tol)
                .map_or(none, |z| RootList::from(&z)),
        };
        unsettled(zeros, &other)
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
        let (transfers, locked, _) = self.zero_sets_rigid(d1, d2, tol)?;
        Ok((transfers, locked))
    }

    /// [`ChainSystem::zero_sets_in`], and the system's rigid motions, computed once for all
    /// its transfers and its free modes.
    #[allow(clippy::type_complexity)]
    fn zero_sets_rigid<D1: SquareDim, D2: SquareDim>(
        &self,
        d1: D1,
        d2: D2,
        tol: &Tolerances,
    ) -> Result<(Vec<TransferZeros>, Vec<LockedSheet>, RigidMotions<D>), AnalysisError>
    where
        DefaultAllocator: EigAlloc<D1> + EigAlloc<D2>,
    {
        // (A chain of fewer than 2 coordinates has no transfer to solve: both dimensions 0.)
        let n = self.n_dof();
        if d1.value() + 1 != n.max(1) || d2.value() + 2 != n.max(2) {
            return Err(AnalysisError::DimensionMismatch);
        }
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
        let rigid = rigid_motions(&self.stiffness, tol)?;
        let transfers = self.transfers_with((n >= 2).then_some(&rigid), d1, tol, &mut solved)?;
        Ok((transfers, locked, rigid))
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
        let (transfers, locked, rigid) = self.zero_sets_rigid(d1, d2, tol)?;
        Ok(ChainSheet {
            inputs: (0..self.inputs.len()).map(|j| self.input_name(j)).collect(),
            outputs: self.outputs.iter().map(|o| o.name.clone()).collect(),
            n_dof: self.n_dof(),
            free_modes: self.free_modes_with(&rigid, tol)?,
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
