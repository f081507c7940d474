//! Kinetic energy of a planar serial chain of rigid bodies joined by revolute joints, in
//! relative coordinates, linearised about a configuration. Shared by the techniques whose
//! kinematics is a chain of rigid pieces (fictitious joints; rotor terms for all).
//!
//! With axis `a` at position `p_a` and bodies of mass `m`, inertia `I` (about their centre of
//! mass) at `r`, moved by the axes `0 .. moved_by`, the mass matrix is
//!
//! `M_ab = Σ_{bodies moved by a and b} m (r − p_a)·(r − p_b) + I`
//!
//! evaluated with suffix sums over bodies (`Σ m`, `Σ m r`, `Σ m r·r + I`) so that it costs
//! O(n²) polynomial operations for n axes.

use crate::ir::Yoke;
use crate::symbolic::{vadd, vdot, Poly, PolyMatrix, Vec2};

/// A rigid body of the chain.
#[derive(Debug, Clone)]
pub struct ChainBody {
    /// Mass, kg.
    pub mass: Poly,
    /// Inertia about the centre of mass, kg m².
    pub inertia: Poly,
    /// Centre of mass, in the base frame at the linearisation configuration.
    pub com: Vec2,
    /// Number of axes (in kinematic order) that move this body: axes `0 .. moved_by`.
    pub moved_by: usize,
}

/// A geared rotor: inertia `J` spinning at `direction · N · q̇_spin` relative to a carrier
/// moved by the axes `0 .. carried_by`. `q_spin` is the joint angle itself (rigid joint) or a
/// motor coordinate of its own (flexible joint: the motor angle divided by N).
#[derive(Debug, Clone)]
pub struct ChainRotor {
    /// Motor-side inertia J.
    pub inertia: Poly,
    /// Signed gear ratio `direction · N`.
    pub ratio: Poly,
    /// Model coordinate of the spin variable.
    pub spin: usize,
    /// Axes moving the carrier.
    pub carried_by: usize,
}

/// A chain: axes in kinematic order, each mapped to a model coordinate.
#[derive(Debug, Clone, Default)]
pub struct Chain {
    /// Position of each axis (kinematic order).
    pub axes: Vec<Vec2>,
    /// Model coordinate index of each axis.
    pub coordinate: Vec<usize>,
    /// Bodies.
    pub bodies: Vec<ChainBody>,
    /// Rotors.
    pub rotors: Vec<ChainRotor>,
}

impl Chain {
    /// Adds the mass matrix of the chain to `m` (indexed by model coordinates).
    pub fn add_mass_matrix(&self, m: &mut PolyMatrix) {
        let n = self.axes.len();
        // Suffix sums over bodies moved by axis k (moved_by > k).
        let mut s_m = vec![Poly::zero(); n + 1];
        let mut s_r: Vec<Vec2> = vec![[Poly::zero(), Poly::zero()]; n + 1];
        let mut s_rr = vec![Poly::zero(); n + 1];
        for b in &self.bodies {
            let k = b.moved_by.min(n);
            if k == 0 {
                continue;
            }
            s_m[k - 1].add_assign(&b.mass);
            let mr = [b.mass.mul(&b.com[0]), b.mass.mul(&b.com[1])];
            // In place: a new sum per body would copy the growing sums (quadratic in bodies).
            s_r[k - 1][0].add_assign(&mr[0]);
            s_r[k - 1][1].add_assign(&mr[1]);
            s_rr[k - 1].add_assign(&vdot(&mr, &b.com).add(&b.inertia));
        }
        for k in (0..n).rev() {
            let (m_next, r_next, rr_next) =
                (s_m[k + 1].clone(), s_r[k + 1].clone(), s_rr[k + 1].clone());
            s_m[k].add_assign(&m_next);
            s_r[k] = vadd(&s_r[k], &r_next);
            s_rr[k].add_assign(&rr_next);
        }
        for a in 0..n {
            for b in a..n {
                // Bodies moved by both a and b are those with moved_by > b.
                let pa = &self.axes[a];
                let pb = &self.axes[b];
                let term = s_rr[b]
                    .sub(&vdot(&s_r[b], &vadd(pa, pb)))
                    .add(&s_m[b].mul(&vdot(pa, pb)));
                let (i, j) = (self.coordinate[a], self.coordinate[b]);
                m.add_to(i, j, &term);
                if i != j {
                    m.add_to(j, i, &term);
                }
            }
        }
        for r in &self.rotors {
            // The carrier turns at the sum of the axis rates up to `carried_by`.
            let carrier: Vec<(usize, Poly)> = (0..r.carried_by)
                .map(|a| (self.coordinate[a], Poly::constant(1.0)))
                .collect();
            add_rotor(m, &r.inertia, &r.ratio, r.spin, &carrier);
        }
    }
}

/// Adds a geared rotor's kinetic energy `½ J (ω_c + ratio · q̇_spin)²` to the mass matrix `m`
/// (model coordinates), with the carrier's angular rate `ω_c = Σ c_a q̇_a` given as
/// `(coordinate, c_a)` terms. Shared by every technique (rotor 1 on the base,
/// `carrier` empty; rotor k + 1 on the distal end of link k).
pub fn add_rotor(
    m: &mut PolyMatrix,
    inertia: &Poly,
    ratio: &Poly,
    spin: usize,
    carrier: &[(usize, Poly)],
) {
    for (a, ca) in carrier {
        for (b, cb) in carrier {
            m.add_to(*a, *b, &inertia.mul(&ca.mul(cb)));
        }
        let c = inertia.mul(ratio).mul(ca);
        m.add_to(*a, spin, &c);
        m.add_to(spin, *a, &c);
    }
    m.add_to(spin, spin, &inertia.mul(ratio).mul(ratio));
}

/// A yoke's centre of mass from its inner end, m: as the spec gives it, or the middle of its
/// (runtime) length.
pub fn yoke_com(y: &Yoke) -> Poly {
    if y.com_given {
        Poly::constant(y.com)
    } else {
        Poly::param(y.length_param).scale(0.5)
    }
}
