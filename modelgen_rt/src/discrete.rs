//! The zero-order-hold discrete-time form of `M q̈ + D q̇ + K q = B u` with modal damping.
//!
//! In the mass-normalised modal coordinates `q = Φ η` of [`crate::condense::modes`]
//! (`Φᵀ M Φ = I`, `Φᵀ K Φ = Ω²`) modal damping means `Φᵀ D Φ = diag(2 ζ ω_i)`, so the
//! first-order system splits into one 2 × 2 block per mode:
//!
//! `d/dt [η_i; η̇_i] = [[0, 1], [−ω_i², −2ζω_i]] [η_i; η̇_i] + [0; 1] v_i`, `v = Φᵀ B u`.
//!
//! With `u` held over the sample period `T`, the exact update is
//! `x_i[k+1] = F_i x_i[k] + G_i v_i[k]` where `[[F_i, G_i], [0, 1]] = exp([[A_i, e_2], [0, 0]] T)`,
//! computed by [`expm`] (scaling and squaring with a (6, 6) Padé approximant) on 3 × 3
//! fixed-size matrices. Rigid modes (`ω = 0`) are undamped double integrators.
//! [`damping_matrix`] gives the physical `D` of the same damping, for a continuous-time
//! reference.

use nalgebra::{SMatrix, SVector};

use crate::condense::Modes;

/// `exp(a)` of a small fixed-size matrix: scaling and squaring with the diagonal (6, 6) Padé
/// approximant (relative error below 4e-16 after scaling to `‖a‖∞ ≤ 1/2`). `None` if `a` is
/// not finite or too large (`‖a‖∞ > 2⁶⁰`).
pub fn expm<const D: usize>(a: &SMatrix<f64, D, D>) -> Option<SMatrix<f64, D, D>> {
    if !a.iter().all(|x| x.is_finite()) {
        return None;
    }
    let mut norm = 0.0f64;
    for i in 0..D {
        norm = norm.max((0..D).map(|j| a[(i, j)].abs()).sum());
    }
    let mut squarings = 0;
    while norm > 0.5 {
        if squarings == 60 {
            return None;
        }
        norm *= 0.5;
        squarings += 1;
    }
    let x = a * libm::ldexp(1.0, -squarings);
    const Q: usize = 6;
    let mut c = 1.0;
    let mut power = SMatrix::<f64, D, D>::identity();
    let mut num = SMatrix::<f64, D, D>::identity();
    let mut den = SMatrix::<f64, D, D>::identity();
    for k in 1..=Q {
        c *= (Q - k + 1) as f64 / ((2 * Q - k + 1) * k) as f64;
        power *= x;
        num += power * c;
        if k % 2 == 0 {
            den += power * c;
        } else {
            den -= power * c;
        }
    }
    let mut e = solve(den, num)?;
    for _ in 0..squarings {
        e = e * e;
    }
    Some(e)
}

/// `a⁻¹ b` by Gaussian elimination with partial pivoting; `None` if `a` is singular.
fn solve<const D: usize>(
    mut a: SMatrix<f64, D, D>,
    mut b: SMatrix<f64, D, D>,
) -> Option<SMatrix<f64, D, D>> {
    for col in 0..D {
        let piv = (col..D).max_by(|&i, &j| a[(i, col)].abs().total_cmp(&a[(j, col)].abs()))?;
        if a[(piv, col)] == 0.0 {
            return None;
        }
        a.swap_rows(piv, col);
        b.swap_rows(piv, col);
        let inv = 1.0 / a[(col, col)];
        for i in col + 1..D {
            let f = a[(i, col)] * inv;
            if f != 0.0 {
                for j in col..D {
                    a[(i, j)] -= f * a[(col, j)];
                }
                for j in 0..D {
                    b[(i, j)] -= f * b[(col, j)];
                }
            }
        }
    }
    for col in (0..D).rev() {
        let inv = 1.0 / a[(col, col)];
        for j in 0..D {
            b[(col, j)] *= inv;
        }
        for i in 0..col {
            let f = a[(i, col)];
            for j in 0..D {
                b[(i, j)] -= f * b[(col, j)];
            }
        }
    }
    Some(b)
}

/// The state of a [`Discrete`] model: modal displacements and rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State<const N: usize> {
    /// `η`.
    pub eta: SVector<f64, N>,
    /// `η̇`.
    pub eta_dot: SVector<f64, N>,
}

impl<const N: usize> Default for State<N> {
    fn default() -> Self {
        State {
            eta: SVector::zeros(),
            eta_dot: SVector::zeros(),
        }
    }
}

/// The discrete-time model for a sample period `T` (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Discrete<const N: usize, const NU: usize> {
    /// `F_i`, the transition of mode `i`.
    pub transition: [SMatrix<f64, 2, 2>; N],
    /// `G_i`, the gain of mode `i` from its modal force `v_i`.
    pub gain: [SVector<f64, 2>; N],
    /// `Φᵀ B`.
    pub modal_input: SMatrix<f64, N, NU>,
    /// `Φ`.
    pub shapes: SMatrix<f64, N, N>,
    /// Sample period, s.
    pub period: f64,
}

impl<const N: usize, const NU: usize> Discrete<N, NU> {
    /// The ZOH model of the modes `modes` with input matrix `b`, modal damping ratio `zeta`
    /// on every flexible mode and sample period `period` (s). `None` if a matrix exponential
    /// fails (non-finite or absurd `ω T`).
    pub fn new(modes: &Modes<N>, b: &SMatrix<f64, N, NU>, zeta: f64, period: f64) -> Option<Self> {
        let mut transition = [SMatrix::<f64, 2, 2>::zeros(); N];
        let mut gain = [SVector::<f64, 2>::zeros(); N];
        for i in 0..N {
            let w2 = modes.omega2[i].max(0.0);
            let w = libm::sqrt(w2);
            let aug = SMatrix::<f64, 3, 3>::new(
                0.0,
                period,
                0.0,
                -w2 * period,
                -2.0 * zeta * w * period,
                period,
                0.0,
                0.0,
                0.0,
            );
            let e = expm(&aug)?;
            transition[i] = e.fixed_view::<2, 2>(0, 0).into_owned();
            gain[i] = e.fixed_view::<2, 1>(0, 2).into_owned();
        }
        Some(Discrete {
            transition,
            gain,
            modal_input: modes.shapes.transpose() * b,
            shapes: modes.shapes,
            period,
        })
    }

    /// One sample: `x ← F x + G Φᵀ B u`, with `u` held over the period.
    pub fn step(&self, x: &mut State<N>, u: &SVector<f64, NU>) {
        let v = self.modal_input * u;
        for i in 0..N {
            let (f, g) = (&self.transition[i], &self.gain[i]);
            let (e, ed) = (x.eta[i], x.eta_dot[i]);
            x.eta[i] = f[(0, 0)] * e + f[(0, 1)] * ed + g[0] * v[i];
            x.eta_dot[i] = f[(1, 0)] * e + f[(1, 1)] * ed + g[1] * v[i];
        }
    }

    /// Generalised coordinates `q = Φ η`.
    pub fn positions(&self, x: &State<N>) -> SVector<f64, N> {
        self.shapes * x.eta
    }

    /// Generalised rates `q̇ = Φ η̇`.
    pub fn velocities(&self, x: &State<N>) -> SVector<f64, N> {
        self.shapes * x.eta_dot
    }
}

/// The physical damping matrix of modal damping `zeta`: `D = M Φ diag(2ζω) Φᵀ M`
/// (so that `Φᵀ D Φ = diag(2ζω)`).
pub fn damping_matrix<const N: usize>(
    m: &SMatrix<f64, N, N>,
    modes: &Modes<N>,
    zeta: f64,
) -> SMatrix<f64, N, N> {
    let mphi = m * modes.shapes;
    let mut scaled = mphi;
    for j in 0..N {
        let c = 2.0 * zeta * libm::sqrt(modes.omega2[j].max(0.0));
        for i in 0..N {
            scaled[(i, j)] *= c;
        }
    }
    scaled * mphi.transpose()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expm_of_a_rotation_and_of_a_nilpotent() {
        let t = 2.5f64;
        let a = SMatrix::<f64, 2, 2>::new(0.0, t, -t, 0.0);
        let e = expm(&a).unwrap();
        let want = SMatrix::<f64, 2, 2>::new(t.cos(), t.sin(), -t.sin(), t.cos());
        assert!((e - want).amax() < 1e-14, "{e} vs {want}");
        // Double integrator with ZOH: [[1, T, T²/2], [0, 1, T], [0, 0, 1]].
        let n = SMatrix::<f64, 3, 3>::new(0.0, 0.3, 0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0);
        let e = expm(&n).unwrap();
        let want = SMatrix::<f64, 3, 3>::new(1.0, 0.3, 0.045, 0.0, 1.0, 0.3, 0.0, 0.0, 1.0);
        assert!((e - want).amax() < 1e-15);
        assert!(expm(&SMatrix::<f64, 1, 1>::new(f64::NAN)).is_none());
    }

    #[test]
    fn one_damped_mode_matches_the_closed_form() {
        // Free response of η̈ + 2ζω η̇ + ω² η = 0 from η = 1: the classic formula.
        let (w, zeta, period) = (7.0f64, 0.05, 0.01);
        let modes = Modes::<1> {
            omega2: SVector::<f64, 1>::new(w * w),
            shapes: SMatrix::<f64, 1, 1>::identity(),
            rigid: 0,
        };
        let d = Discrete::new(&modes, &SMatrix::<f64, 1, 1>::identity(), zeta, period).unwrap();
        let mut x = State::<1>::default();
        x.eta[0] = 1.0;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        for k in 1..=300 {
            d.step(&mut x, &SVector::<f64, 1>::zeros());
            let t = k as f64 * period;
            let want = (-zeta * w * t).exp() * ((wd * t).cos() + zeta * w / wd * (wd * t).sin());
            assert!(
                (x.eta[0] - want).abs() < 1e-12,
                "t = {t}: {} vs {want}",
                x.eta[0]
            );
        }
    }
}
