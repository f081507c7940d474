//! Eigenvalues of a general real `N × N` matrix (`2 ≤ N ≤ 8`) from its characteristic
//! polynomial, each root polished on the matrix: [`crate::quartic`]'s method for the sizes
//! without a closed form, what the condensed fixed-size path runs its non-symmetric problems
//! on for `NF ≥ 5` (the Francis QR of [`crate::small::hessenberg_qr`] stays the fallback).
//!
//! 1. Reduction to upper Hessenberg form `H` (the elementary similarity transformations of
//!    `hessenberg_qr`).
//! 2. Hyman's method (see [`crate::quartic`]): back substitution through the subdiagonal of
//!    `(ν I − H) x = q e₀` gives the characteristic polynomial's coefficients (run on
//!    polynomials) and, on a number, `q(ν)` and `q'(ν)` evaluated on the matrix itself, a
//!    backward-stable evaluation.
//! 3. Starting values from the Newton polygon of the coefficients (the upper convex hull of
//!    `(i, log |cᵢ|)`: each edge gives as many roots as it is wide on a circle of the radius
//!    its slope gives; Bini, *Numer. Algorithms* 13, 1996), refined by the Aberth–Ehrlich
//!    simultaneous iteration on the polynomial (Gauss–Seidel form) to a step of `1e-5`
//!    relative (the iteration converges cubically: the root is then much closer).
//! 4. Newton's method on `q(ν)` evaluated on the matrix from each of them (in real arithmetic
//!    for a real root, in complex arithmetic for one of each conjugate pair), until the step is
//!    below `1e-12` of the root or within the rounding noise of the evaluation: each root to
//!    the accuracy the matrix determines, whatever the spread of the roots (the coefficients
//!    alone lose the small ones' relative accuracy).
//!
//! `None` — and the caller runs the QR iteration — unless `N` distinct roots converge, the
//! complex ones in conjugate pairs, and their sum is the trace: a (nearly) zero subdiagonal
//! entry, a multiple or clustered root, an iteration that did not converge within its cap.

use core::f64::consts::FRAC_1_SQRT_2;
use nalgebra::Complex;

use crate::quartic::{accepted, newton, subdiagonal, Scalar};

/// Largest size: the polynomials are held in arrays of `MAX + 1` coefficients.
pub const MAX: usize = 8;
/// Relative Aberth correction below which a root of the polynomial counts as found.
const ABERTH_CONVERGED: f64 = 1e-5;
/// Aberth sweeps allowed.
const ABERTH_ITER: usize = 40;
/// Imaginary part, relative to the modulus, below which a root of the polynomial is taken as
/// real (and polished in real arithmetic).
const REAL: f64 = 1e-6;
/// The Hessenberg matrix and the reciprocals of its subdiagonal entries.
struct Hyman<const N: usize> {
    h: [[f64; N]; N],
    /// `1 / h[i + 1][i]`.
    r: [f64; N],
    /// The absolute Newton step below which a root counts as converged ([`subdiagonal`]).
    noise: f64,
}

impl<const N: usize> Hyman<N> {
    /// `(q(ν), q'(ν))`, `q` the characteristic polynomial `det(ν I − H)` divided by the
    /// product of the subdiagonal entries.
    #[inline(always)]
    fn eval<T: Scalar>(&self, nu: T) -> (T, T) {
        let h = &self.h;
        let zero = T::real(0.0);
        let mut x = [zero; N];
        let mut d = [zero; N];
        x[N - 1] = T::real(1.0);
        for i in (1..N).rev() {
            let u = nu - h[i][i];
            let mut sx = u * x[i];
            let mut sd = x[i] + u * d[i];
            for j in i + 1..N {
                sx = sx - x[j] * h[i][j];
                sd = sd - d[j] * h[i][j];
            }
            x[i - 1] = sx * self.r[i - 1];
            d[i - 1] = sd * self.r[i - 1];
        }
        let u = nu - h[0][0];
        let mut q = u * x[0];
        let mut dq = x[0] + u * d[0];
        for j in 1..N {
            q = q - x[j] * h[0][j];
            dq = dq - d[j] * h[0][j];
        }
        (q, dq)
    }

    /// The monic characteristic polynomial's coefficients `c₀ … c_N` (`c_N = 1`):
    /// [`Hyman::eval`]'s recurrence on polynomials.
    fn coefficients(&self) -> [f64; MAX + 1] {
        let h = &self.h;
        // x[i] has degree N − 1 − i.
        let mut x = [[0.0; MAX + 1]; N];
        x[N - 1][0] = 1.0;
        // (ν − c) p − Σ h_ij x_j for row i.
        let row = |x: &[[f64; MAX + 1]; N], i: usize| -> [f64; MAX + 1] {
            let p = &x[i];
            let c = h[i][i];
            let mut out = [0.0; MAX + 1];
            out[0] = -c * p[0];
            for k in 1..=MAX {
                out[k] = p[k - 1] - c * p[k];
            }
            for j in i + 1..N {
                for k in 0..N - j {
                    out[k] -= h[i][j] * x[j][k];
                }
            }
            out
        };
        for i in (1..N).rev() {
            let mut p = row(&x, i);
            for v in p.iter_mut() {
                *v *= self.r[i - 1];
            }
            x[i - 1] = p;
        }
        let mut q = row(&x, 0);
        let lead = 1.0 / q[N];
        for v in q.iter_mut() {
            *v *= lead;
        }
        q[N] = 1.0;
        q
    }

    /// Newton's method on `q` from `z`; `None` if it does not converge.
    #[inline]
    fn polish<T: Scalar>(&self, z: T) -> Option<T> {
        newton(|nu| self.eval(nu), self.noise, z)
    }
}

/// `log₂ |x|` to within 0.09 (the exponent and the mantissa's linear interpolation): enough
/// for the Newton polygon, at a fraction of `log`'s cost. `x` finite and non-zero.
#[inline(always)]
fn rough_log2(x: f64) -> f64 {
    let bits = x.to_bits() & !(1 << 63);
    let exponent = (bits >> 52) as f64 - 1023.0;
    let mantissa = f64::from_bits((bits & ((1 << 52) - 1)) | (1023 << 52));
    exponent + mantissa - 1.0
}

/// `2^y` to within 6 % ([`rough_log2`]'s inverse), for `|y| < 1000`.
#[inline(always)]
fn rough_exp2(y: f64) -> f64 {
    let e = libm::floor(y);
    let m = 1.0 + (y - e);
    f64::from_bits(((e + 1023.0) as u64) << 52) * m
}

/// `(cos, sin)` of `2π / N` for `N = 0 ..= MAX` (the unused entries 1).
const ROTATION: [(f64, f64); MAX + 1] = [
    (1.0, 0.0),
    (1.0, 0.0),
    (-1.0, 0.0),
    (-0.5, 0.866_025_403_784_438_6),
    (0.0, 1.0),
    (0.309_016_994_374_947_45, 0.951_056_516_295_153_5),
    (0.5, 0.866_025_403_784_438_6),
    (0.623_489_801_858_733_5, 0.781_831_482_468_029_8),
    (FRAC_1_SQRT_2, FRAC_1_SQRT_2),
];

/// `(cos, sin)` of Bini's offset angle 0.7 for the starting values on a circle (no root on
/// the real axis, where the iteration could not leave it, and no conjugate symmetry).
const OFFSET: (f64, f64) = (0.764_842_187_284_488_4, 0.644_217_687_237_691);

/// `e^{0.1 j}`: the start of an isolated root leaves the real axis by this angle, so that the
/// iteration can still reach a complex root whose partner the polygon placed elsewhere (the
/// real and imaginary parts of a set of starts all on the axis stay there).
const TILT: Complex<f64> = Complex::new(0.995_004_165_278_025_8, 0.099_833_416_646_828_15);

/// Starting values for the roots of the monic polynomial `c` of degree `N` from its Newton
/// polygon (the upper convex hull of `(i, log |cᵢ|)`): an edge from `k₁` to `k₂` stands for
/// `k₂ − k₁` roots of about the modulus its slope gives, the roots of the terms
/// `c_{k₁} … c_{k₂}` alone. One root there (a real one: the others, complex or not, are far
/// in modulus) starts at `−c_{k₁} / c_{k₂}`, two at the roots of that quadratic, more on a
/// circle of that radius. `None` if `c₀ = 0`.
fn starting_values<const N: usize>(c: &[f64; MAX + 1]) -> Option<[Complex<f64>; N]> {
    if c[0] == 0.0 {
        return None;
    }
    let mut lg = [0.0; MAX + 1];
    for (l, x) in lg.iter_mut().zip(c).take(N + 1) {
        if *x != 0.0 {
            *l = rough_log2(*x);
        }
    }
    // Upper convex hull of (i, lg[i]) over the non-zero coefficients (monotone chain).
    let mut hull = [0usize; MAX + 1];
    let mut len = 0;
    for i in 0..=N {
        if c[i] == 0.0 {
            continue;
        }
        while len >= 2 {
            let (a, b) = (hull[len - 2], hull[len - 1]);
            let cross = (b - a) as f64 * (lg[i] - lg[a]) - (lg[b] - lg[a]) * (i - a) as f64;
            if cross >= 0.0 {
                len -= 1;
            } else {
                break;
            }
        }
        hull[len] = i;
        len += 1;
    }
    let mut z = [Complex::new(0.0, 0.0); N];
    let mut n = 0;
    let mut turn = Complex::new(OFFSET.0, OFFSET.1);
    let step = Complex::new(ROTATION[N].0, ROTATION[N].1);
    for w in hull[..len].windows(2) {
        let (k1, k2) = (w[0], w[1]);
        match k2 - k1 {
            1 => {
                z[n] = TILT * (-c[k1] / c[k2]);
                n += 1;
            }
            2 => {
                // c_{k2} x² + c_{k1+1} x + c_{k1}.
                let (a, b, cc) = (c[k2], c[k1 + 1], c[k1]);
                let h = -0.5 * b / a;
                let disc = h * h - cc / a;
                if disc >= 0.0 {
                    let r = h + libm::sqrt(disc).copysign(h);
                    let other = if r != 0.0 { cc / (a * r) } else { 0.0 };
                    z[n] = Complex::new(r, 0.0);
                    z[n + 1] = Complex::new(other, 0.0);
                } else {
                    let im = libm::sqrt(-disc);
                    z[n] = Complex::new(h, im);
                    z[n + 1] = Complex::new(h, -im);
                }
                n += 2;
            }
            m => {
                let radius = rough_exp2((lg[k1] - lg[k2]) / m as f64);
                for _ in 0..m {
                    z[n] = turn * radius;
                    turn *= step;
                    n += 1;
                }
            }
        }
    }
    (n == N).then_some(z)
}

/// The Aberth–Ehrlich iteration on the monic polynomial `c` of degree `N` from `z`;
/// `None` if it does not converge in [`ABERTH_ITER`] sweeps.
fn aberth<const N: usize>(c: &[f64; MAX + 1], z: &mut [Complex<f64>; N]) -> Option<()> {
    let mut done = [false; N];
    for _ in 0..ABERTH_ITER {
        let mut all = true;
        for i in 0..N {
            if done[i] {
                continue;
            }
            let zi = z[i];
            let (mut p, mut dp) = (Complex::new(1.0, 0.0), Complex::new(0.0, 0.0));
            for k in (0..N).rev() {
                dp = dp * zi + p;
                p = p * zi + c[k];
            }
            let ratio = p / dp;
            let mut s = Complex::new(0.0, 0.0);
            for (j, zj) in z.iter().enumerate() {
                if j != i {
                    let d = zi - zj;
                    let inv = 1.0 / (d.re * d.re + d.im * d.im);
                    s += Complex::new(d.re * inv, -d.im * inv);
                }
            }
            let w = ratio / (Complex::new(1.0, 0.0) - ratio * s);
            let zn = zi - w;
            if !(zn.re.is_finite() && zn.im.is_finite()) {
                return None;
            }
            z[i] = zn;
            if w.norm_sqr() <= ABERTH_CONVERGED * ABERTH_CONVERGED * zn.norm_sqr() {
                done[i] = true;
            } else {
                all = false;
            }
        }
        if all {
            return Some(());
        }
    }
    None
}

/// Eigenvalues (unsorted, conjugate pairs adjacent, the negative imaginary part first) of the
/// real `N × N` matrix `a`, `2 ≤ N ≤` [`MAX`]; `None` where the method does not apply (see the
/// module's text) or for another `N`.
pub fn eigenvalues<const N: usize>(mut a: [[f64; N]; N]) -> Option<[Complex<f64>; N]> {
    if !(2..=MAX).contains(&N) || !a.iter().flatten().sum::<f64>().is_finite() {
        return None;
    }
    crate::small::elmhes(&mut a);
    let (r, noise) = subdiagonal(&a)?;
    let hy = Hyman { h: a, r, noise };
    let c = hy.coefficients();
    let mut z = starting_values::<N>(&c)?;
    aberth(&c, &mut z)?;
    // Polish: the real roots in real arithmetic, one of each conjugate pair in complex.
    let mut out = [Complex::new(0.0, 0.0); N];
    let (mut n, mut upper, mut lower) = (0, 0, 0);
    for zi in &z {
        if libm::fabs(zi.im) <= REAL * zi.modulus() {
            if n >= N {
                return None;
            }
            out[n] = Complex::new(hy.polish(zi.re)?, 0.0);
            n += 1;
        } else if zi.im > 0.0 {
            if n + 2 > N {
                return None;
            }
            let w = hy.polish(*zi)?;
            out[n] = Complex::new(w.re, -libm::fabs(w.im));
            out[n + 1] = Complex::new(w.re, libm::fabs(w.im));
            n += 2;
            upper += 1;
        } else {
            lower += 1;
        }
    }
    if upper != lower || n != N {
        return None;
    }
    accepted(out, (0..N).map(|i| a[i][i]).sum())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::small::tests::{lcg, sorted};
    use nalgebra::SMatrix;
    use std::vec::Vec;

    /// `T D T⁻¹` for a random well-conditioned `T` and a block-diagonal `D` of size `$n`
    /// (real roots on the diagonal, `[[a, b], [−b, a]]` blocks for `a ± b j`): a matrix with
    /// known eigenvalues.
    macro_rules! similar {
        ($n:literal, $d:expr, $seed:expr) => {{
            let seed: &mut u64 = $seed;
            let t = SMatrix::<f64, $n, $n>::from_fn(|_, _| lcg(seed))
                + SMatrix::<f64, $n, $n>::identity() * 3.0;
            let a = t * $d * t.try_inverse().unwrap();
            let out: [[f64; $n]; $n] =
                core::array::from_fn(|i| core::array::from_fn(|j| a[(i, j)]));
            out
        }};
    }

    /// Random matrices of size `$n` against nalgebra's Schur decomposition (the independent
    /// reference): the number refused (the caller's QR iteration runs there).
    macro_rules! random_against_nalgebra {
        ($n:literal, $seed:expr) => {{
            let seed: &mut u64 = $seed;
            let mut refused = 0;
            for _ in 0..300 {
                let a: [[f64; $n]; $n] =
                    core::array::from_fn(|_| core::array::from_fn(|_| lcg(seed)));
                let Some(got) = eigenvalues(a) else {
                    refused += 1;
                    continue;
                };
                let complex: Vec<_> = got.iter().filter(|z| z.im != 0.0).collect();
                for pair in complex.chunks(2) {
                    assert_eq!(
                        pair[0].conj(),
                        *pair[1],
                        "conjugate pairs adjacent: {got:?}"
                    );
                    assert!(pair[0].im < 0.0);
                }
                let m = SMatrix::<f64, $n, $n>::from_fn(|i, j| a[i][j]);
                let want = sorted(m.complex_eigenvalues().iter().copied().collect());
                for (g, w) in sorted(got.to_vec()).iter().zip(&want) {
                    assert!(
                        (g - w).modulus() <= 1e-10 * w.modulus().max(1.0),
                        "{got:?} vs {want:?}"
                    );
                }
            }
            refused
        }};
    }

    #[test]
    fn random_matrices_match_nalgebra() {
        let mut seed = 29;
        for refused in [
            random_against_nalgebra!(5, &mut seed),
            random_against_nalgebra!(6, &mut seed),
            random_against_nalgebra!(7, &mut seed),
            random_against_nalgebra!(8, &mut seed),
            random_against_nalgebra!(3, &mut seed),
        ] {
            assert!(refused <= 15, "refused {refused} of 300");
        }
    }

    #[test]
    fn roots_spread_over_decades_have_the_backward_error_of_rounding() {
        // Chosen eigenvalues over up to eight decades, real and complex, the matrix built
        // around them. Independent checks: each root `ν` is an exact eigenvalue of a matrix
        // within `σ_min(A − ν I)` of `A` (nalgebra's SVD), which must be rounding-sized; and
        // the roots are the chosen ones to the accuracy the construction leaves.
        let mut seed = 31;
        for spread in [1e2, 1e5, 1e8] {
            let r = libm::sqrt(spread);
            let mut d = SMatrix::<f64, 7, 7>::zeros();
            let real = [1.0, -3.0 * libm::sqrt(r), 0.7 * spread, -spread, 2.5 * r];
            for (i, x) in real.iter().enumerate() {
                d[(i, i)] = *x;
            }
            // 0.3 r ± 0.8 r j.
            d[(5, 5)] = 0.3 * r;
            d[(6, 6)] = 0.3 * r;
            d[(5, 6)] = 0.8 * r;
            d[(6, 5)] = -0.8 * r;
            let a = similar!(7, d, &mut seed);
            let got = eigenvalues(a).expect("distinct roots");
            let m = SMatrix::<f64, 7, 7>::from_fn(|i, j| a[i][j]);
            for z in &got {
                let shifted = m.map(|x| Complex::new(x, 0.0))
                    - SMatrix::<Complex<f64>, 7, 7>::identity() * *z;
                let smin = shifted.svd(false, false).singular_values.min();
                assert!(smin <= 1e-14 * m.norm(), "spread {spread}: σ_min {smin:e}");
            }
            let mut want: Vec<Complex<f64>> = real.iter().map(|x| Complex::new(*x, 0.0)).collect();
            want.push(Complex::new(0.3 * r, 0.8 * r));
            want.push(Complex::new(0.3 * r, -0.8 * r));
            for (g, w) in sorted(got.to_vec()).iter().zip(&sorted(want)) {
                assert!(
                    (g - w).modulus() <= 1e-13 * spread * 100.0,
                    "{got:?} vs {w}"
                );
            }
        }
    }

    #[test]
    fn multiple_roots_decoupled_matrices_and_other_sizes_are_refused() {
        // A double root (a Jordan block: the roots are not distinct), a triangular matrix
        // (zero subdiagonal), a non-finite entry, and sizes outside 2..=8: left to the QR
        // iteration.
        let mut seed = 37;
        let mut jordan =
            SMatrix::<f64, 6, 6>::from_diagonal(&[3.0, 3.0, 1.0, -2.0, 5.0, 8.0].into());
        jordan[(0, 1)] = 1.0;
        assert!(eigenvalues(similar!(6, jordan, &mut seed)).is_none());
        let mut tri = [[0.0; 5]; 5];
        for i in 0..5 {
            for j in i..5 {
                tri[i][j] = 1.0 + (i + 2 * j) as f64;
            }
        }
        assert!(eigenvalues(tri).is_none());
        assert!(eigenvalues([[f64::NAN; 6]; 6]).is_none());
        assert!(eigenvalues([[1.0]]).is_none());
        assert!(eigenvalues([[1.0; 9]; 9]).is_none());
    }
}
