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
        if !self.add_constant_mass_matrix(m) {
            self.add_polynomial_mass_matrix(m);
        }
        for r in &self.rotors {
            // The carrier turns at the sum of the axis rates up to `carried_by`.
            let carrier: Vec<(usize, Poly)> = (0..r.carried_by)
                .map(|a| (self.coordinate[a], Poly::constant(1.0)))
                .collect();
            add_rotor(m, &r.inertia, &r.ratio, r.spin, &carrier);
        }
    }

    /// The bodies' part of the mass matrix when every mass, inertia, centre of mass and axis
    /// is a constant (a derivation at given values, [`crate::symbolic::NumericScope`]): the
    /// same sums as [`Chain::add_polynomial_mass_matrix`] in the same order on `f64` (each
    /// operation of a constant polynomial is that of its coefficient, so the entries are the
    /// same bits), without a polynomial per intermediate sum. `false`, and nothing added,
    /// when some of them is not a constant.
    fn add_constant_mass_matrix(&self, m: &mut PolyMatrix) -> bool {
        let v2 = |v: &Vec2| Some([v[0].as_constant()?, v[1].as_constant()?]);
        let Some(axes) = self.axes.iter().map(v2).collect::<Option<Vec<_>>>() else {
            return false;
        };
        let bodies = self.bodies.iter().map(|b| {
            let com = v2(&b.com)?;
            Some((
                b.mass.as_constant()?,
                b.inertia.as_constant()?,
                com,
                b.moved_by,
            ))
        });
        let Some(bodies) = bodies.collect::<Option<Vec<_>>>() else {
            return false;
        };
        let n = axes.len();
        let (mut s_m, mut s_r, mut s_rr) =
            (vec![0.0; n + 1], vec![[0.0; 2]; n + 1], vec![0.0; n + 1]);
        for &(mass, inertia, com, moved_by) in &bodies {
            let k = moved_by.min(n);
            if k == 0 {
                continue;
            }
            s_m[k - 1] += mass;
            let mr = [mass * com[0], mass * com[1]];
            s_r[k - 1][0] += mr[0];
            s_r[k - 1][1] += mr[1];
            s_rr[k - 1] += (mr[0] * com[0] + mr[1] * com[1]) + inertia;
        }
        for k in (0..n).rev() {
            s_m[k] += s_m[k + 1];
            s_r[k] = [s_r[k][0] + s_r[k + 1][0], s_r[k][1] + s_r[k + 1][1]];
            s_rr[k] += s_rr[k + 1];
        }
        for a in 0..n {
            for b in a..n {
                let (pa, pb) = (axes[a], axes[b]);
                let sum = [pa[0] + pb[0], pa[1] + pb[1]];
                let term = (s_rr[b] - (s_r[b][0] * sum[0] + s_r[b][1] * sum[1]))
                    + s_m[b] * (pa[0] * pb[0] + pa[1] * pb[1]);
                let term = Poly::constant(term);
                let (i, j) = (self.coordinate[a], self.coordinate[b]);
                m.add_to(i, j, &term);
                if i != j {
                    m.add_to(j, i, &term);
                }
            }
        }
        true
    }

    /// The bodies' part of the mass matrix, polynomial entries.
    fn add_polynomial_mass_matrix(&self, m: &mut PolyMatrix) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::vec2;

    /// A chain of constant bodies and axes with pseudo-random values (a linear congruential
    /// generator) over several decades, some bodies moved by no axis.
    fn chain(n: usize, bodies: usize) -> Chain {
        let mut s = 7u64;
        let mut next = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.3
        };
        Chain {
            axes: (0..n).map(|_| vec2(next(), next() * 1e-3)).collect(),
            coordinate: (0..n).rev().collect(),
            bodies: (0..bodies)
                .map(|b| ChainBody {
                    mass: Poly::constant(next().abs() * 10f64.powi(b as i32 % 4)),
                    inertia: Poly::constant(next().abs() * 1e-4),
                    com: vec2(next() * 2.0, next()),
                    moved_by: b % (n + 1),
                })
                .collect(),
            rotors: Vec::new(),
        }
    }

    /// The `f64` sums of a chain of constants are the polynomial ones (the reference: the
    /// same sums on constant polynomials, each operation that of its coefficient) to the
    /// bit; a chain with a variable takes the polynomial path.
    #[test]
    fn the_constant_mass_matrix_is_the_polynomial_one_bit_for_bit() {
        for (n, bodies) in [(1, 3), (4, 9), (12, 30)] {
            let c = chain(n, bodies);
            let (mut fast, mut slow) = (PolyMatrix::zeros(n, n), PolyMatrix::zeros(n, n));
            assert!(c.add_constant_mass_matrix(&mut fast));
            c.add_polynomial_mass_matrix(&mut slow);
            assert_eq!(fast, slow, "{n} axes");
            assert!(fast.data.iter().any(|p| !p.is_zero()));
        }
        let mut c = chain(3, 5);
        c.bodies[2].mass = Poly::param(crate::ir::ParamId(0));
        assert!(!c.add_constant_mass_matrix(&mut PolyMatrix::zeros(3, 3)));
    }
}
