//! Any serial chain of links: the torque of each joint an input (`<joint>.torque`), each
//! sensor of the spec an output (by its name), the free modes and the zeros of every
//! input → output transfer, with any set of joints locked.
//!
//! A locked joint has its drive coordinate held fixed: the locked system is again a
//! [`ChainSystem`], of the remaining joints, with the outputs that do not read the locked
//! joint. The rigid modes are known from the structure: one per unlocked joint.

use nalgebra::{DMatrix, DVector, Dyn};

use crate::analysis::conditioning::{parallel, unsettled, Unsettled};
use crate::analysis::datasheet::{joint_inertia, RootList};
use crate::analysis::roots::Tolerances;
use crate::analysis::{free_modes, zeros, AnalysisError};

/// The joint of an input name `<joint>.torque`.
pub fn joint_of(input: &str) -> &str {
    input.strip_suffix(".torque").unwrap_or(input)
}

/// One output of a chain: a sensor of the spec.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainOutput {
    /// The sensor's name in the spec.
    pub name: String,
    /// Its row of C (applied to q̇ for a rate sensor).
    pub row: DVector<f64>,
    /// A rate sensor (tachometer, gyrometer): `y = row · q̇`.
    pub rate: bool,
    /// The joint whose coordinates it reads (encoders, tachometers, torquemeters): with that
    /// joint locked the output is left out.
    pub joint: Option<usize>,
}

/// The second-order system of a chain: `M q̈ + K q = Σ inputs[j] Γj`, `y = row · q` (or `q̇`).
#[derive(Debug, Clone, PartialEq)]
pub struct ChainSystem {
    /// Mass matrix.
    pub mass: DMatrix<f64>,
    /// Stiffness matrix.
    pub stiffness: DMatrix<f64>,
    /// The joints' names, from the base outwards.
    pub joint_names: Vec<String>,
    /// Input column of each joint's torque.
    pub inputs: Vec<DVector<f64>>,
    /// Drive coordinate of each joint (the one a locked joint holds fixed).
    pub joints: Vec<usize>,
    /// Link-side angle of each joint (the drive coordinate for rigid joints).
    pub angles: Vec<usize>,
    /// The outputs, in the spec's sensor order.
    pub outputs: Vec<ChainOutput>,
}

impl ChainSystem {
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

    /// The system with the joints `locked` (indices) held fixed: their drive coordinates
    /// removed, their inputs and the outputs that read them left out.
    pub fn locked(&self, locked: &[usize]) -> ChainSystem {
        let gone: Vec<usize> = locked.iter().map(|&j| self.joints[j]).collect();
        let keep: Vec<usize> = (0..self.n_dof()).filter(|i| !gone.contains(i)).collect();
        let new_index = |i: usize| keep.iter().position(|&k| k == i);
        let sub = |m: &DMatrix<f64>| {
            DMatrix::from_fn(keep.len(), keep.len(), |a, b| m[(keep[a], keep[b])])
        };
        let vec = |v: &DVector<f64>| DVector::from_fn(keep.len(), |a, _| v[keep[a]]);
        let free: Vec<usize> = (0..self.joints.len())
            .filter(|j| !locked.contains(j))
            .collect();
        // A joint index of the original system → its index among the free joints.
        let renumber = |j: usize| free.iter().position(|&f| f == j);
        ChainSystem {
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
        Ok(RootList::from(
            &free_modes(&self.mass, &self.stiffness, tol)?.spectrum,
        ))
    }

    /// The zeros of the transfer from joint `input`'s torque to output `output` (a rate
    /// sensor has the zeros of the position it differentiates, the extra `s` left out as the
    /// paper's ne sets do).
    pub fn transfer_zeros(
        &self,
        input: usize,
        output: usize,
        tol: &Tolerances,
    ) -> Result<RootList, AnalysisError> {
        let n = self.n_dof();
        if n < 2 {
            return Err(AnalysisError::DimensionMismatch);
        }
        let z = zeros(
            &self.mass,
            &self.stiffness,
            &self.inputs[input],
            &self.outputs[output].row,
            Dyn(n - 1),
            tol,
        )?;
        Ok(RootList::from(&z))
    }

    /// Inertia seen from joint `j` with the rest of the chain rigid (see
    /// [`crate::analysis::datasheet::joint_inertia`]).
    pub fn rigid_inertia(&self, j: usize) -> f64 {
        joint_inertia(&self.mass, self.angles[j], self.joints[j])
    }

    /// The zeros of every input → output transfer, inputs outer, both in spec order, each
    /// checked against the transposed solve ([`crate::analysis::conditioning`]).
    pub fn transfers(&self, tol: &Tolerances) -> Result<Vec<TransferZeros>, AnalysisError> {
        let mut out = Vec::new();
        for j in 0..self.inputs.len() {
            for (o, y) in self.outputs.iter().enumerate() {
                let zeros = self.transfer_zeros(j, o, tol)?;
                out.push(TransferZeros {
                    input: self.input_name(j),
                    output: y.name.clone(),
                    unsettled: Some(self.unsettled(j, o, &zeros, tol)),
                    zeros,
                });
            }
        }
        Ok(out)
    }

    /// The zeros of transfer `input → output` that the transposed solve (`bᵀ (M s² + K)⁻¹ c`,
    /// the same transfer) does not confirm. A transposed solve that fails confirms nothing:
    /// every zero is listed.
    fn unsettled(
        &self,
        input: usize,
        output: usize,
        zeros: &RootList,
        tol: &Tolerances,
    ) -> Vec<Unsettled> {
        let (b, c) = (&self.inputs[input], &self.outputs[output].row);
        if parallel(b, c) {
            return Vec::new();
        }
        let none = RootList {
            roots: Vec::new(),
            quoted: Vec::new(),
            at_infinity: 0,
        };
        let other = crate::analysis::zeros(
            &self.mass,
            &self.stiffness,
            c,
            b,
            Dyn(self.n_dof() - 1),
            tol,
        )
        .map_or(none, |z| RootList::from(&z));
        unsettled(zeros, &other)
    }

    /// The data sheet of the chain: its free modes, every transfer's zeros, and each joint
    /// locked in turn (free modes and the transfers of what remains).
    pub fn sheet(&self, tol: &Tolerances) -> Result<ChainSheet, AnalysisError> {
        let locked = (0..self.joints.len())
            .map(|j| {
                let l = self.locked(&[j]);
                Ok(LockedSheet {
                    joint: self.joint_names[j].clone(),
                    free_modes: l.free_modes(tol)?,
                    transfers: l.transfers(tol)?,
                })
            })
            .collect::<Result<_, AnalysisError>>()?;
        Ok(ChainSheet {
            inputs: (0..self.inputs.len()).map(|j| self.input_name(j)).collect(),
            outputs: self.outputs.iter().map(|o| o.name.clone()).collect(),
            n_dof: self.n_dof(),
            free_modes: self.free_modes(tol)?,
            transfers: self.transfers(tol)?,
            locked,
            rigid_inertia: (0..self.joints.len())
                .map(|j| (self.joint_names[j].clone(), self.rigid_inertia(j)))
                .collect(),
        })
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
