//! Flexible joints in the coordinates of their rigid motions.
//!
//! A flexible joint `k` has a drive coordinate `ψk` (the motor angle divided by the gear
//! ratio) and a link-side angle `θk`, the joint's spring `k_eq (ψk − θk)² / 2` between them:
//! neither coordinate is free of stiffness (the joint's rigid motion turns both together), so
//! the condensation of [`crate::condense`] does not apply as the model is written. With the
//! deflection `δk = θk − ψk` in place of `θk` (`q = P q'`, `P = I + Σk e_θk e_ψkᵀ`:
//! `θk = ψk + δk`), the rigid motion of joint `k` is `ψk` alone: `K' = Pᵀ K P` is zero on
//! `ψk`'s row and column and `k_eq` on `δk`'s diagonal. `P` is a constant (the gear ratio
//! is in the scaling of `ψk`), and the pencils are congruent: the same eigenvalues, the same
//! transfers `cᵀ (M s² + K)⁻¹ b = c'ᵀ (M' s² + K')⁻¹ b'` with `b' = Pᵀ b`, `c' = Pᵀ c`, and
//! locking a motor (`ψk = 0`) deletes the same coordinate in both. Shapes go back as
//! `φ = P φ'`.

use nalgebra::{SMatrix, SVector};

use crate::condense::{modes, Modes, Structure};

/// The change of coordinates of `J` flexible joints: `δk = θk − ψk` replaces `θk` (the same
/// index), `ψk` stays; `NF` = the other coordinates, those with stiffness after it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Deflection<const J: usize, const NF: usize> {
    /// `ψk`: the drive (motor) coordinate of each joint, without stiffness after the change.
    motors: [usize; J],
    /// `θk`: the link-side angle of each joint, `δk` after the change.
    angles: [usize; J],
    /// Every coordinate but the motors, ascending.
    flexible: [usize; NF],
}

impl<const J: usize, const NF: usize> Deflection<J, NF> {
    /// The change of coordinates of a model with `n` coordinates, the joints' drive
    /// coordinates `motors` and link-side angles `angles`; `None` unless `NF + J == n` and
    /// the `2 J` indices are distinct and below `n`.
    pub fn new(n: usize, motors: [usize; J], angles: [usize; J]) -> Option<Self> {
        if NF + J != n {
            return None;
        }
        let mut seen = [false; 64];
        for &i in motors.iter().chain(angles.iter()) {
            if i >= n || i >= seen.len() || seen[i] {
                return None;
            }
            seen[i] = true;
        }
        let mut flexible = [0; NF];
        for (f, i) in flexible
            .iter_mut()
            .zip((0..n).filter(|i| !motors.contains(i)))
        {
            *f = i;
        }
        Some(Deflection {
            motors,
            angles,
            flexible,
        })
    }

    /// The structure in the new coordinates: the motors rigid, the rest flexible.
    pub fn structure(&self) -> Structure<'_, NF> {
        Structure {
            rigid: &self.motors,
            flexible: &self.flexible,
        }
    }

    /// `Pᵀ X P` (`X` = M or K), exactly symmetric: column `ψk` += column `θk`, then row `ψk` +=
    /// row `θk`, the upper triangle mirrored.
    pub fn matrix<const N: usize>(&self, x: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        let mut t = *x;
        for (&d, &a) in self.motors.iter().zip(&self.angles) {
            for i in 0..N {
                t[(i, d)] += t[(i, a)];
            }
        }
        for (&d, &a) in self.motors.iter().zip(&self.angles) {
            for l in 0..N {
                t[(d, l)] += t[(a, l)];
            }
        }
        for j in 0..N {
            for i in 0..j {
                t[(j, i)] = t[(i, j)];
            }
        }
        t
    }

    /// `Pᵀ v` (an input column or an output row): entry `ψk` += entry `θk`.
    pub fn vector<const N: usize>(&self, v: &SVector<f64, N>) -> SVector<f64, N> {
        let mut t = *v;
        for (&d, &a) in self.motors.iter().zip(&self.angles) {
            t[d] += v[a];
        }
        t
    }

    /// Shapes back to the model's coordinates, `φ = P φ'`: row `θk` += row `ψk`.
    pub fn back<const N: usize, const C: usize>(&self, shapes: &mut SMatrix<f64, N, C>) {
        for (&d, &a) in self.motors.iter().zip(&self.angles) {
            for c in 0..C {
                shapes[(a, c)] += shapes[(d, c)];
            }
        }
    }

    /// The modes of `M q̈ + K q = 0` ([`modes`] in the new coordinates, the shapes brought
    /// back): `ω²` ascending, the `J` rigid ones first, `Φᵀ M Φ = I`; `None` where [`modes`]
    /// refuses (the stiffness not of the structure after the change, …).
    pub fn modes<const N: usize>(
        &self,
        m: &SMatrix<f64, N, N>,
        k: &SMatrix<f64, N, N>,
        eps: f64,
    ) -> Option<Modes<N>> {
        let mut md = modes(&self.matrix(m), &self.matrix(k), &self.structure(), eps)?;
        self.back(&mut md.shapes);
        Some(md)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Motor and link of one joint, two link springs: coordinates (θ, ψ, s1, s2).
    fn arm() -> (SMatrix<f64, 4, 4>, SMatrix<f64, 4, 4>) {
        let m = SMatrix::<f64, 4, 4>::new(
            3.0, 0.0, 1.0, 0.4, //
            0.0, 7.0, 0.0, 0.0, //
            1.0, 0.0, 2.0, 0.3, //
            0.4, 0.0, 0.3, 1.0,
        );
        let (kj, k1, k2) = (500.0, 80.0, 30.0);
        let mut k = SMatrix::<f64, 4, 4>::zeros();
        k[(0, 0)] = kj;
        k[(1, 1)] = kj;
        k[(0, 1)] = -kj;
        k[(1, 0)] = -kj;
        k[(2, 2)] = k1;
        k[(3, 3)] = k2;
        (m, k)
    }

    #[test]
    fn two_inertias_and_a_joint_spring_have_the_closed_form_modes() {
        // Closed form: link J_l, motor J_m, spring k between them: a rigid mode turning both
        // by the same angle, mass-normalised (1, 1)/√(J_l + J_m), and ω² = k (1/J_l + 1/J_m).
        let (jl, jm, k) = (2.0, 5.0, 300.0);
        let m = SMatrix::<f64, 2, 2>::new(jl, 0.0, 0.0, jm);
        let kk = SMatrix::<f64, 2, 2>::new(k, -k, -k, k);
        let d = Deflection::<1, 1>::new(2, [1], [0]).unwrap();
        let md = d.modes(&m, &kk, f64::EPSILON).unwrap();
        assert_eq!((md.rigid, md.omega2[0]), (1, 0.0));
        let w2 = k * (1.0 / jl + 1.0 / jm);
        assert!((md.omega2[1] - w2).abs() < 1e-13 * w2);
        let r = 1.0 / libm::sqrt(jl + jm);
        let s = md.shapes;
        assert!((libm::fabs(s[(0, 0)]) - r).abs() < 1e-15 && (s[(0, 0)] - s[(1, 0)]).abs() < 1e-15);
        // The flexible mode: motor and link in opposition, J_l φ_l = −J_m φ_m.
        assert!((jl * s[(0, 1)] + jm * s[(1, 1)]).abs() < 1e-14);
    }

    #[test]
    fn the_change_of_coordinates_keeps_modes_and_transfers() {
        let (m, k) = arm();
        let d = Deflection::<1, 3>::new(4, [1], [0]).unwrap();
        assert_eq!(d.structure().flexible, &[0, 2, 3]);
        let (mp, kp) = (d.matrix(&m), d.matrix(&k));
        // K' is zero on the motor's row and column, k_eq on the deflection: exactly.
        assert!((0..4).all(|i| kp[(1, i)] == 0.0 && kp[(i, 1)] == 0.0));
        assert_eq!((kp[(0, 0)], kp[(0, 2)]), (500.0, 0.0));
        // The modes by the change of coordinates diagonalise the original pencil.
        let md = d.modes(&m, &k, f64::EPSILON).unwrap();
        assert_eq!(md.rigid, 1);
        let phi = md.shapes;
        let gram = phi.transpose() * m * phi;
        let kk = phi.transpose() * k * phi;
        assert!((gram - SMatrix::<f64, 4, 4>::identity()).amax() < 1e-13);
        assert!((kk - SMatrix::from_diagonal(&md.omega2)).amax() < 1e-11 * md.omega2[3]);
        // A transfer from a torque on the motor to the link's tip angle, at s² = −3 (a point
        // off the spectrum): cᵀ (M s² + K)⁻¹ b by LU on both forms.
        let b = SVector::<f64, 4>::new(0.0, 1.0, 0.0, 0.0);
        let c = SVector::<f64, 4>::new(1.0, 0.0, 1.0, 1.0);
        let g = |m: SMatrix<f64, 4, 4>, k: SMatrix<f64, 4, 4>, b, c: SVector<f64, 4>| {
            c.dot(&(m * -3.0 + k).lu().solve(&b).unwrap())
        };
        let (g0, g1) = (g(m, k, b, c), g(mp, kp, d.vector(&b), d.vector(&c)));
        assert!((g0 - g1).abs() < 1e-14 * g0.abs(), "{g0} vs {g1}");
        assert_eq!(d.vector(&b), b, "a torque on the motor stays on it");
    }

    #[test]
    fn bad_layouts_are_refused() {
        assert!(Deflection::<1, 2>::new(4, [1], [0]).is_none());
        assert!(Deflection::<1, 3>::new(4, [1], [1]).is_none());
        assert!(Deflection::<1, 3>::new(4, [4], [0]).is_none());
        assert!(Deflection::<2, 2>::new(4, [2, 3], [0, 1]).is_some());
        assert!(Deflection::<2, 2>::new(4, [2, 3], [0, 2]).is_none());
    }
}
