//! Eigenvalues of a general real 4 × 4 matrix from its characteristic polynomial, each root
//! polished on the matrix: what the condensed fixed-size path runs its non-symmetric 4 × 4
//! problems on (four times fewer operations than the Francis QR iteration of
//! [`crate::small::hessenberg_qr`], which stays the fallback).
//!
//! 1. Reduction to upper Hessenberg form `H` (the elementary similarity transformations of
//!    `hessenberg_qr`).
//! 2. Hyman's method: with `x₃ = 1`, rows 3, 2, 1 of `(ν I − H) x = q e₀` give `x₂, x₁, x₀`
//!    by back substitution through the subdiagonal, and row 0 gives `q(ν)`, the characteristic
//!    polynomial divided by the product of the subdiagonal entries. Run on polynomials it gives
//!    the coefficients; run on a number (with the derivative alongside) it evaluates `q` and
//!    `q'` on the matrix itself, a backward-stable evaluation (Wilkinson, *The Algebraic
//!    Eigenvalue Problem*, §7.11; Higham, *Accuracy and Stability of Numerical Algorithms*,
//!    §14.6).
//! 3. The quartic's roots in closed form (Ferrari: the largest real root of the resolvent cubic
//!    splits it into two real quadratics), as starting values only: with roots spread over many
//!    decades the closed form loses the small ones' relative accuracy.
//! 4. Newton's method on `q(ν)` evaluated on the matrix (step 2) from each starting value (in
//!    complex arithmetic for a complex pair, the conjugate taken for the other), until the step
//!    is below `1e-12` of the root: each root to the accuracy the matrix determines, whatever
//!    the spread.
//!
//! `None` — and the caller runs the QR iteration — unless four distinct roots converge and
//! their sum is the trace: a (nearly) zero subdiagonal entry, a multiple or clustered root
//! (Newton converges slowly there), a starting value that led to another root.

use core::ops::{Add, Div, Mul, Sub};

use nalgebra::Complex;

/// The arithmetic Newton's method runs in: `f64` for a real root, `Complex<f64>` for a
/// complex one (shared with [`crate::charpoly`]).
pub(crate) trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Mul<f64, Output = Self>
    + Sub<f64, Output = Self>
{
    fn real(x: f64) -> Self;
    fn modulus(self) -> f64;
}

impl Scalar for f64 {
    #[inline(always)]
    fn real(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn modulus(self) -> f64 {
        libm::fabs(self)
    }
}

impl Scalar for Complex<f64> {
    #[inline(always)]
    fn real(x: f64) -> Self {
        Complex::new(x, 0.0)
    }
    #[inline(always)]
    fn modulus(self) -> f64 {
        libm::hypot(self.re, self.im)
    }
}

/// Relative Newton step below which a root counts as converged (the step is still taken)...
pub(crate) const CONVERGED: f64 = 1e-12;
/// ... or a step below this many units in the last place of the sum of `|h_ij|`: the rounding
/// noise of evaluating `q` on the matrix, where a small root among much larger ones is
/// determined only to that absolute accuracy (as by the QR iteration).
pub(crate) const NOISE_ULPS: f64 = 4.0;
/// Newton iterations allowed per root.
pub(crate) const NEWTON_ITER: usize = 8;
/// Smallest subdiagonal entry of `H`, relative to its largest entry, that Hyman's method
/// accepts.
pub(crate) const SUBDIAGONAL: f64 = 1e-10;
/// Smallest distance between two roots, relative to the larger one.
pub(crate) const DISTINCT: f64 = 1e-6;
/// Largest difference between the roots' sum and the trace, relative to the sum of their
/// moduli.
pub(crate) const TRACE: f64 = 1e-9;

/// The Hessenberg matrix and the reciprocals of its subdiagonal entries.
struct Hyman {
    h: [[f64; 4]; 4],
    r: [f64; 3],
    /// The absolute step of [`NOISE_ULPS`].
    noise: f64,
}

impl Hyman {
    /// `(q(ν), q'(ν))`, `q` the characteristic polynomial `det(ν I − H)` divided by the
    /// product of the subdiagonal entries.
    #[inline(always)]
    fn eval<T: Scalar>(&self, nu: T) -> (T, T) {
        let h = &self.h;
        let [r1, r2, r3] = self.r;
        // x₃ = 1, x₃' = 0.
        let (x2, d2) = ((nu - h[3][3]) * r3, r3);
        let u = nu - h[2][2];
        let x1 = (u * x2 - h[2][3]) * r2;
        let d1 = (x2 + u * d2) * r2;
        let u = nu - h[1][1];
        let x0 = (u * x1 - x2 * h[1][2] - h[1][3]) * r1;
        let d0 = (x1 + u * d1 - d2 * h[1][2]) * r1;
        let u = nu - h[0][0];
        let q = u * x0 - x1 * h[0][1] - x2 * h[0][2] - h[0][3];
        let dq = x0 + u * d0 - d1 * h[0][1] - d2 * h[0][2];
        (q, dq)
    }

    /// The monic characteristic polynomial's coefficients `[c₀, c₁, c₂, c₃]`
    /// (`ν⁴ + c₃ ν³ + c₂ ν² + c₁ ν + c₀`): [`Hyman::eval`]'s recurrence on polynomials.
    fn coefficients(&self) -> [f64; 4] {
        let h = &self.h;
        let [r1, r2, r3] = self.r;
        // (ν − c) p for a polynomial p of degree ≤ 3.
        let lin = |p: [f64; 5], c: f64| -> [f64; 5] {
            [
                -c * p[0],
                p[0] - c * p[1],
                p[1] - c * p[2],
                p[2] - c * p[3],
                p[3] - c * p[4],
            ]
        };
        let comb = |p: [f64; 5], terms: &[(f64, [f64; 5])], scale: f64| -> [f64; 5] {
            core::array::from_fn(|i| {
                let mut v = p[i];
                for (c, t) in terms {
                    v -= c * t[i];
                }
                v * scale
            })
        };
        let x3 = [1.0, 0.0, 0.0, 0.0, 0.0];
        let x2 = comb(lin(x3, h[3][3]), &[], r3);
        let x1 = comb(lin(x2, h[2][2]), &[(h[2][3], x3)], r2);
        let x0 = comb(lin(x1, h[1][1]), &[(h[1][2], x2), (h[1][3], x3)], r1);
        let q = comb(
            lin(x0, h[0][0]),
            &[(h[0][1], x1), (h[0][2], x2), (h[0][3], x3)],
            1.0,
        );
        let lead = 1.0 / q[4];
        [q[0] * lead, q[1] * lead, q[2] * lead, q[3] * lead]
    }

    /// Newton's method on `q` from `z`; `None` if it does not converge.
    #[inline]
    fn polish<T: Scalar>(&self, z: T) -> Option<T> {
        newton(|nu| self.eval(nu), self.noise, z)
    }
}

/// Newton's method on `(q, q') = eval(ν)` from `z` until the step is below [`CONVERGED`] of
/// the root or `noise`; `None` if it does not converge within [`NEWTON_ITER`] steps.
#[inline]
pub(crate) fn newton<T: Scalar>(eval: impl Fn(T) -> (T, T), noise: f64, mut z: T) -> Option<T> {
    for _ in 0..NEWTON_ITER {
        let (q, dq) = eval(z);
        let step = q / dq;
        z = z - step;
        let (s, m) = (step.modulus(), z.modulus());
        if !(s.is_finite() && m.is_finite()) {
            return None;
        }
        if s <= CONVERGED * m + noise {
            return Some(z);
        }
    }
    None
}

/// The reciprocals of the subdiagonal entries of the Hessenberg matrix `h` and the absolute
/// Newton step of [`NOISE_ULPS`]; `None` if a subdiagonal entry is (nearly) zero.
pub(crate) fn subdiagonal<const N: usize>(h: &[[f64; N]; N]) -> Option<([f64; N], f64)> {
    let largest = h
        .iter()
        .flatten()
        .fold(0.0f64, |m, x| m.max(libm::fabs(*x)));
    let mut r = [0.0; N];
    for i in 0..N.saturating_sub(1) {
        let s = h[i + 1][i];
        if !(libm::fabs(s) > SUBDIAGONAL * largest) {
            return None;
        }
        r[i] = 1.0 / s;
    }
    let sum_abs: f64 = h.iter().flatten().map(|x| libm::fabs(*x)).sum();
    Some((r, NOISE_ULPS * f64::EPSILON * sum_abs))
}

/// `roots` if they are distinct and sum to `trace`: every root found once.
pub(crate) fn accepted<const N: usize>(
    roots: [Complex<f64>; N],
    trace: f64,
) -> Option<[Complex<f64>; N]> {
    let (mut sum, mut size) = (0.0, 0.0);
    for (i, zi) in roots.iter().enumerate() {
        sum += zi.re;
        size += zi.modulus();
        for zj in &roots[i + 1..] {
            if !((*zi - *zj).modulus() > DISTINCT * zi.modulus().max(zj.modulus())) {
                return None;
            }
        }
    }
    (libm::fabs(sum - trace) <= TRACE * size).then_some(roots)
}

/// The roots of `x² + p x + q`: two real ones, or a complex pair `(re, im)`, `im > 0`.
enum Quadratic {
    Real(f64, f64),
    Complex(f64, f64),
}

fn quadratic(p: f64, q: f64) -> Quadratic {
    let h = -0.5 * p;
    let disc = h * h - q;
    if disc >= 0.0 {
        let r = h + libm::sqrt(disc).copysign(h);
        let other = if r != 0.0 { q / r } else { 0.0 };
        Quadratic::Real(r, other)
    } else {
        Quadratic::Complex(h, libm::sqrt(-disc))
    }
}

/// The largest real root of `y³ + a y² + b y + c` (Cardano, or the trigonometric form for
/// three real roots), refined by two Newton steps.
fn largest_cubic_root(a: f64, b: f64, c: f64) -> f64 {
    let third = a / 3.0;
    let p = b - a * third;
    let q = 2.0 * third * third * third - third * b + c;
    let disc = 0.25 * q * q + p * p * p / 27.0;
    let t = if p == 0.0 {
        libm::cbrt(-q)
    } else if disc > 0.0 {
        let u = libm::cbrt(-0.5 * q - libm::sqrt(disc).copysign(q));
        if u != 0.0 {
            u - p / (3.0 * u)
        } else {
            0.0
        }
    } else {
        let m = libm::sqrt(-p / 3.0);
        let cos3 = (1.5 * q / (p * m)).clamp(-1.0, 1.0);
        2.0 * m * libm::cos(libm::acos(cos3) / 3.0)
    };
    let mut y = t - third;
    for _ in 0..2 {
        let f = ((y + a) * y + b) * y + c;
        let df = (3.0 * y + 2.0 * a) * y + b;
        if df != 0.0 {
            y -= f / df;
        }
    }
    y
}

/// Starting values for the roots of the monic quartic `c` (Ferrari): the two quadratic
/// factors `x² + (a/2 ∓ e) x + (y/2 ∓ f)`, `y` the resolvent cubic's largest real root.
fn quartic_factors([c0, c1, c2, c3]: [f64; 4]) -> Option<[Quadratic; 2]> {
    // Scaled to roots of order one: x = σ z.
    let sigma = libm::fabs(c3)
        .max(libm::sqrt(libm::fabs(c2)))
        .max(libm::cbrt(libm::fabs(c1)))
        .max(libm::sqrt(libm::sqrt(libm::fabs(c0))));
    if !(sigma > 0.0 && sigma.is_finite()) {
        return None;
    }
    let (a, b, c, d) = (
        c3 / sigma,
        c2 / (sigma * sigma),
        c1 / (sigma * sigma * sigma),
        c0 / (sigma * sigma * sigma * sigma),
    );
    let y = largest_cubic_root(-b, a * c - 4.0 * d, 4.0 * b * d - a * a * d - c * c);
    let e2 = (0.25 * a * a - b + y).max(0.0);
    let e = libm::sqrt(e2);
    let f = if e > 1e-6 {
        (0.5 * a * y - c) / (2.0 * e)
    } else {
        libm::sqrt((0.25 * y * y - d).max(0.0))
    };
    let scaled = |p: f64, q: f64| match quadratic(p, q) {
        Quadratic::Real(x, z) => Quadratic::Real(x * sigma, z * sigma),
        Quadratic::Complex(x, z) => Quadratic::Complex(x * sigma, z * sigma),
    };
    Some([
        scaled(0.5 * a - e, 0.5 * y - f),
        scaled(0.5 * a + e, 0.5 * y + f),
    ])
}

/// Eigenvalues (unsorted, conjugate pairs adjacent, the negative imaginary part first) of the
/// real 4 × 4 matrix `a`; `None` where the method does not apply (see the module's text).
pub fn eigenvalues4(mut a: [[f64; 4]; 4]) -> Option<[Complex<f64>; 4]> {
    if !a.iter().flatten().sum::<f64>().is_finite() {
        return None;
    }
    crate::small::elmhes(&mut a);
    let (r, noise) = subdiagonal(&a)?;
    let hy = Hyman {
        h: a,
        r: [r[0], r[1], r[2]],
        noise,
    };
    let mut out = [Complex::new(0.0, 0.0); 4];
    for (pair, quad) in out
        .chunks_exact_mut(2)
        .zip(quartic_factors(hy.coefficients())?)
    {
        match quad {
            Quadratic::Real(x, z) => {
                pair[0] = Complex::new(hy.polish(x)?, 0.0);
                pair[1] = Complex::new(hy.polish(z)?, 0.0);
            }
            Quadratic::Complex(re, im) => {
                let z = hy.polish(Complex::new(re, im))?;
                pair[0] = Complex::new(z.re, -libm::fabs(z.im));
                pair[1] = Complex::new(z.re, libm::fabs(z.im));
            }
        }
    }
    accepted(out, a[0][0] + a[1][1] + a[2][2] + a[3][3])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::small::tests::{lcg, sorted};
    use nalgebra::SMatrix;
    use std::vec::Vec;

    /// `T diag(λ) T⁻¹` (or with 2 × 2 rotation blocks for complex pairs) for a random `T`:
    /// a matrix with known eigenvalues.
    fn with_eigenvalues(blocks: &[[f64; 4]; 4], seed: &mut u64) -> [[f64; 4]; 4] {
        let t = SMatrix::<f64, 4, 4>::from_fn(|_, _| lcg(seed)) + SMatrix::identity() * 2.0;
        let d = SMatrix::<f64, 4, 4>::from_fn(|i, j| blocks[i][j]);
        let a = t * d * t.try_inverse().unwrap();
        core::array::from_fn(|i| core::array::from_fn(|j| a[(i, j)]))
    }

    #[test]
    fn random_matrices_match_nalgebra() {
        // Independent reference: nalgebra's Schur decomposition. Where the method refuses, the
        // caller's QR iteration runs: count that it is rare on random matrices.
        let mut seed = 5;
        let mut refused = 0;
        for _ in 0..1000 {
            let a: [[f64; 4]; 4] =
                core::array::from_fn(|_| core::array::from_fn(|_| lcg(&mut seed)));
            let Some(got) = eigenvalues4(a) else {
                refused += 1;
                continue;
            };
            let m = SMatrix::<f64, 4, 4>::from_fn(|i, j| a[i][j]);
            let want = sorted(m.complex_eigenvalues().iter().copied().collect());
            for (g, w) in sorted(got.to_vec()).iter().zip(&want) {
                assert!(
                    (g - w).modulus() <= 1e-10 * w.modulus().max(1.0),
                    "{got:?} vs {want:?}"
                );
            }
        }
        assert!(refused <= 20, "refused {refused} of 1000");
    }

    #[test]
    fn roots_spread_over_decades_have_the_backward_error_of_rounding() {
        // Eigenvalues chosen, the matrix built around them. Independent check: each root `ν`
        // is an exact eigenvalue of a matrix within `σ_min(A − ν I)` of `A` (nalgebra's SVD),
        // which must be rounding-sized; and the roots are the chosen ones to the accuracy the
        // construction `T D T⁻¹` leaves (rounding of order ε · spread, relative to the
        // smallest).
        let mut seed = 17;
        for spread in [1e2, 1e5, 1e8] {
            let lam = [1.0, -3.0 * libm::sqrt(spread), 0.7 * spread, -spread];
            let d: [[f64; 4]; 4] = core::array::from_fn(|i| {
                core::array::from_fn(|j| if i == j { lam[i] } else { 0.0 })
            });
            let a = with_eigenvalues(&d, &mut seed);
            let got = eigenvalues4(a).expect("distinct real roots");
            let m = SMatrix::<f64, 4, 4>::from_fn(|i, j| a[i][j]);
            for z in &got {
                assert_eq!(z.im, 0.0);
                let shifted = m - SMatrix::<f64, 4, 4>::identity() * z.re;
                let smin = shifted.svd(false, false).singular_values.min();
                assert!(smin <= 1e-14 * m.norm(), "spread {spread}: σ_min {smin:e}");
            }
            let mut re: Vec<f64> = got.iter().map(|z| z.re).collect();
            re.sort_by(f64::total_cmp);
            let mut want = lam.to_vec();
            want.sort_by(f64::total_cmp);
            for (g, w) in re.iter().zip(&want) {
                assert!(
                    (g - w).abs() <= 1e-13 * spread * 100.0,
                    "{re:?} vs {want:?}"
                );
            }
        }
        // A complex pair beside two real roots: 2 ± 5j, 1e4, −0.5.
        let d = [
            [2.0, 5.0, 0.0, 0.0],
            [-5.0, 2.0, 0.0, 0.0],
            [0.0, 0.0, 1e4, 0.0],
            [0.0, 0.0, 0.0, -0.5],
        ];
        let got = sorted(
            eigenvalues4(with_eigenvalues(&d, &mut seed))
                .unwrap()
                .to_vec(),
        );
        let want = [
            Complex::new(-0.5, 0.0),
            Complex::new(2.0, -5.0),
            Complex::new(2.0, 5.0),
            Complex::new(1e4, 0.0),
        ];
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).modulus() <= 1e-9 * w.modulus(), "{got:?}");
        }
    }

    #[test]
    fn multiple_roots_and_decoupled_matrices_are_refused() {
        // A double root (a Jordan block: Newton converges slowly, the roots are not distinct)
        // and a triangular matrix (zero subdiagonal): left to the QR iteration.
        let mut seed = 3;
        let jordan = [
            [3.0, 1.0, 0.0, 0.0],
            [0.0, 3.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, -2.0],
        ];
        assert!(eigenvalues4(with_eigenvalues(&jordan, &mut seed)).is_none());
        let mut tri = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in i..4 {
                tri[i][j] = 1.0 + (i + 2 * j) as f64;
            }
        }
        assert!(eigenvalues4(tri).is_none());
        assert!(eigenvalues4([[f64::NAN; 4]; 4]).is_none());
    }
}
