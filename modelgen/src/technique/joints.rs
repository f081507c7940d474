//! The joint model shared by every technique (paper Table 1, §3.1, §3.5.1).
//!
//! **Rigid**: rotor k turns at `N θ̇k` relative to its carrier; the torque Γk acts on θk;
//! encoders and tachometers read θk.
//!
//! **Flexible**: each joint gets a motor coordinate `ψk` = motor angle ÷ N, relative to the
//! carrier. The rotor (with tachometer and wave generator) turns at `N ψ̇k`; the gear and the
//! torquemeter are springs in series between `ψk` and the link, `k_eq = k_g k_t / (k_g + k_t)`
//! (a missing one is infinitely stiff), potential `½ k_eq (ψk − θk)²`. The torque Γk (motor
//! torque × N, the joint-side torque) acts on `ψk`; the encoder and tachometer read `ψk`; a
//! torquemeter reads `k_eq (ψk − θk)`. As `k_eq → ∞`, `ψk → θk` and the rigid model returns.

use super::Output;
use crate::ir::{Arm, JointModel, SensorKind};
use crate::symbolic::{Poly, PolyMatrix, Var};

/// Where the joint-related coordinates sit: the joint angles θ1…θL at `0..L`, then (flexible)
/// the motor coordinates ψ1…ψL at `L..2L`; a technique's own coordinates come after
/// [`JointLayout::first_free`].
#[derive(Debug, Clone, Copy)]
pub struct JointLayout {
    /// Rigid or flexible.
    pub model: JointModel,
    /// Number of joints.
    pub n: usize,
}

impl JointLayout {
    /// The layout for an arm.
    pub fn new(arm: &Arm, model: JointModel) -> Self {
        JointLayout {
            model,
            n: arm.joints.len(),
        }
    }

    /// Coordinate of joint angle θk (link side).
    pub fn theta(&self, k: usize) -> usize {
        k
    }

    /// Coordinate the rotor spins with, the torque acts on and the encoder reads: θk (rigid)
    /// or ψk (flexible).
    pub fn drive(&self, k: usize) -> usize {
        match self.model {
            JointModel::Rigid => k,
            JointModel::Flexible => self.n + k,
        }
    }

    /// First coordinate after the joint-related ones.
    pub fn first_free(&self) -> usize {
        match self.model {
            JointModel::Rigid => self.n,
            JointModel::Flexible => 2 * self.n,
        }
    }

    /// Names of the joint-related coordinates, in order.
    pub fn names(&self) -> Vec<String> {
        let mut v: Vec<String> = (1..=self.n).map(|k| format!("theta{k}")).collect();
        if self.model == JointModel::Flexible {
            v.extend((1..=self.n).map(|k| format!("motor{k}")));
        }
        v
    }

    /// The series stiffness of joint k as a polynomial (a single parameter when only one of the
    /// two springs is given), `None` for rigid joints.
    pub fn stiffness(&self, arm: &Arm, k: usize) -> Option<Poly> {
        if self.model == JointModel::Rigid {
            return None;
        }
        let j = &arm.joints[k];
        match (j.gear_stiffness, j.torquemeter_stiffness) {
            (Some(g), Some(t)) => Some(Poly::var(Var::Series(g, t))),
            (Some(s), None) | (None, Some(s)) => Some(Poly::param(s)),
            (None, None) => None,
        }
    }

    /// Adds the joint springs `½ k_eq (ψk − θk)²` to K.
    pub fn add_stiffness(&self, arm: &Arm, k_matrix: &mut PolyMatrix) {
        for k in 0..self.n {
            if let Some(s) = self.stiffness(arm, k) {
                let (t, m) = (self.theta(k), self.drive(k));
                k_matrix.add_to(t, t, &s);
                k_matrix.add_to(m, m, &s);
                k_matrix.add_to(t, m, &s.scale(-1.0));
                k_matrix.add_to(m, t, &s.scale(-1.0));
            }
        }
    }

    /// The inputs: their names (`<joint>.torque`) and B (`n_dof × joints`), torque k on its
    /// drive coordinate.
    pub fn inputs(&self, arm: &Arm, n_dof: usize) -> (Vec<String>, PolyMatrix) {
        let names = arm
            .joints
            .iter()
            .map(|j| format!("{}.torque", j.name))
            .collect();
        let mut b = PolyMatrix::zeros(n_dof, self.n);
        for k in 0..self.n {
            b.add_to(self.drive(k), k, &Poly::constant(1.0));
        }
        (names, b)
    }

    /// The output matrix C and its outputs for the arm's sensors: encoders and tachometers on
    /// the drive coordinates, gyrometers on `tip(link)` (the technique's expression of the
    /// absolute angle of the link's distal end, as `(coordinate, coefficient)` terms),
    /// torquemeters `k_eq (ψk − θk)` (left out of rigid-joint models, which have no spring).
    ///
    /// A [`SensorKind::TipPosition`] row is left zero here: every technique fills it with
    /// [`JointLayout::outputs_with_position`] (the fictitious joints from their chain of
    /// rigid pieces, the shape-function techniques from `deformable`'s tip positions).
    pub fn outputs(
        &self,
        arm: &Arm,
        n_dof: usize,
        tip: impl Fn(usize) -> Vec<(usize, Poly)>,
    ) -> (PolyMatrix, Vec<Output>) {
        self.outputs_with_position(arm, n_dof, tip, |_| Vec::new())
    }

    /// [`JointLayout::outputs`], with `position(link)` the technique's expression of the
    /// linearised displacement of the link's distal end normal to its undeformed direction
    /// (for [`SensorKind::TipPosition`]).
    pub fn outputs_with_position(
        &self,
        arm: &Arm,
        n_dof: usize,
        tip: impl Fn(usize) -> Vec<(usize, Poly)>,
        position: impl Fn(usize) -> Vec<(usize, Poly)>,
    ) -> (PolyMatrix, Vec<Output>) {
        let kept: Vec<_> = arm
            .sensors
            .iter()
            .filter(|s| {
                !matches!(s.kind, SensorKind::Torquemeter { .. })
                    || self.model == JointModel::Flexible
            })
            .collect();
        let mut c = PolyMatrix::zeros(kept.len(), n_dof);
        let mut outputs = Vec::new();
        for (r, s) in kept.into_iter().enumerate() {
            match s.kind {
                SensorKind::Encoder { joint } | SensorKind::Tachometer { joint } => {
                    c.add_to(r, self.drive(joint), &Poly::constant(1.0));
                }
                SensorKind::Gyrometer { link } => {
                    for (i, p) in tip(link) {
                        c.add_to(r, i, &p);
                    }
                }
                SensorKind::TipPosition { link } => {
                    for (i, p) in position(link) {
                        c.add_to(r, i, &p);
                    }
                }
                SensorKind::Torquemeter { joint } => {
                    if let Some(k) = self.stiffness(arm, joint) {
                        c.add_to(r, self.drive(joint), &k);
                        c.add_to(r, self.theta(joint), &k.scale(-1.0));
                    }
                }
            }
            outputs.push(Output {
                name: s.name.clone(),
                kind: s.kind,
            });
        }
        (c, outputs)
    }
}
