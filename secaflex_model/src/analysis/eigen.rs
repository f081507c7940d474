//! Eigenvalues without eigenvectors, iteration-capped, over nalgebra dimensions (`Const<N>`
//! and `Dyn`): what the zero sets and the free-mode sets of a data sheet need, since they use
//! only the values.
//!
//! nalgebra's value-only routines (`Matrix::complex_eigenvalues`,
//! `Matrix::symmetric_eigenvalues`) have no iteration cap, and its capped ones
//! (`Schur::try_new`, `SymmetricEigen::try_new`) accumulate the vectors. The two functions
//! here run the same iterations as the capped ones — the same reductions (nalgebra's
//! `Hessenberg`, `SymmetricTridiagonal`), the same shifts, deflation tests and reflections,
//! each entry updated by the same arithmetic — without the vectors, and for the Schur form
//! only on the active window: the rows above and the columns to the right of the
//! unreduced block being iterated on never feed back into its eigenvalues, so they are left
//! as they are. The values are those of the capped routines bit for bit (the tests below
//! compare them), and a capped non-convergence is `None` as there.

use nalgebra::allocator::Allocator;
use nalgebra::linalg::givens::GivensRotation;
use nalgebra::linalg::{householder, wilkinson_shift, Hessenberg, Schur, SymmetricTridiagonal};
use nalgebra::{
    Complex, ComplexField, Const, DefaultAllocator, Dim, DimDiff, DimSub, Dyn, Matrix2, OMatrix,
    OVector, Reflection, Unit, Vector2, Vector3, U1,
};

use crate::analysis::{EigAlloc, SquareDim};

/// The eigenvalues of the real matrix `a`, as nalgebra's
/// `Schur::try_new(a, eps, max_niter)?.complex_eigenvalues()` gives them (bit for bit), with
/// neither the Schur vectors nor the part of the Schur form outside the active window
/// computed, except for a real pair that the iteration leaves in a 2 × 2 block (a double
/// root): nalgebra gives it as `NaN`, this function as its two real values. `None` when the implicit double-shift QR does not converge within `max_niter`
/// iterations (`0`: no cap).
pub fn complex_eigenvalues<D>(
    a: OMatrix<f64, D, D>,
    eps: f64,
    max_niter: usize,
) -> Option<OVector<Complex<f64>, D>>
where
    D: SquareDim,
    DefaultAllocator: EigAlloc<D>,
{
    let n = a.nrows();
    if n <= 1 {
        return Schur::try_new(a, eps, max_niter).map(|s| s.complex_eigenvalues());
    }
    let mut a = a;
    let amax = a.camax();
    if amax != 0.0 {
        a.unscale_mut(amax);
    }
    let (dim, _) = a.shape_generic();
    let mut work = OVector::<f64, D>::zeros_generic(dim, U1);
    let mut t = Hessenberg::new_with_workspace(a, &mut work).unpack_h();
    let mut niter = 0;
    let (mut start, mut end) = delimit_hessenberg(&mut t, eps, n - 1);
    while end != start {
        if end - start + 1 > 2 {
            francis_step(&mut t, &mut work, start, end);
        } else {
            decouple_2x2(&mut t, start, end);
            if end > 2 {
                end -= 2;
            } else {
                break;
            }
        }
        (start, end) = delimit_hessenberg(&mut t, eps, end);
        niter += 1;
        if niter == max_niter {
            return None;
        }
    }
    t.scale_mut(amax);
    Some(quasi_triangular_eigenvalues(&t))
}

/// One implicit double-shift (Francis) step on the unreduced block `start..=end` of the
/// Hessenberg matrix `t`, its reflections applied to that block only.
fn francis_step<D: Dim>(
    t: &mut OMatrix<f64, D, D>,
    work: &mut OVector<f64, D>,
    start: usize,
    end: usize,
) where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    let (m, n) = (end - 1, end);
    let (h11, h12, h21) = (
        t[(start, start)],
        t[(start, start + 1)],
        t[(start + 1, start)],
    );
    let (h22, h32) = (t[(start + 1, start + 1)], t[(start + 2, start + 1)]);
    let (hnn, hmm, hnm, hmn) = (t[(n, n)], t[(m, m)], t[(n, m)], t[(m, n)]);
    let tra = hnn + hmm;
    let det = hnn * hmm - hnm * hmn;
    let mut axis = Vector3::new(
        h11 * h11 + h12 * h21 - tra * h11 + det,
        h21 * (h11 + h22 - tra),
        h21 * h32,
    );
    for k in start..n - 1 {
        let (norm, not_zero) = householder::reflection_axis_mut(&mut axis);
        if not_zero {
            if k > start {
                t[(k, k - 1)] = norm;
                t[(k + 1, k - 1)] = 0.0;
                t[(k + 2, k - 1)] = 0.0;
            }
            let refl = Reflection::new(Unit::new_unchecked(axis), 0.0);
            let krows = (k + 4).min(end + 1);
            refl.reflect(&mut t.generic_view_mut((k, k), (Const::<3>, Dyn(end + 1 - k))));
            let mut w = work.rows_mut(0, krows - start);
            refl.reflect_rows(
                &mut t.generic_view_mut((start, k), (Dyn(krows - start), Const::<3>)),
                &mut w,
            );
        }
        axis.x = t[(k + 1, k)];
        axis.y = t[(k + 2, k)];
        if k < n - 2 {
            axis.z = t[(k + 3, k)];
        }
    }
    let mut axis = Vector2::new(axis.x, axis.y);
    let (norm, not_zero) = householder::reflection_axis_mut(&mut axis);
    if not_zero {
        let refl = Reflection::new(Unit::new_unchecked(axis), 0.0);
        t[(m, m - 1)] = norm;
        t[(n, m - 1)] = 0.0;
        refl.reflect(&mut t.generic_view_mut((m, m), (Const::<2>, Dyn(end + 1 - m))));
        let mut w = work.rows_mut(0, end + 1 - start);
        refl.reflect_rows(
            &mut t.generic_view_mut((start, m), (Dyn(end + 1 - start), Const::<2>)),
            &mut w,
        );
    }
}

/// Decouples the 2 × 2 block `start..=end` of `t` (`end = start + 1`) when its eigenvalues are
/// real, rotating that block only.
fn decouple_2x2<D: Dim>(t: &mut OMatrix<f64, D, D>, start: usize, end: usize)
where
    DefaultAllocator: Allocator<D, D>,
{
    let (h00, h01, h10, h11) = (
        t[(start, start)],
        t[(start, start + 1)],
        t[(start + 1, start)],
        t[(start + 1, start + 1)],
    );
    if h10 == 0.0 {
        return;
    }
    // nalgebra's `compute_2x2_basis`: the eigenvalues by the discriminant that stays
    // non-negative for symmetric blocks, then the rotation from the larger component.
    let val = (h00 - h11) * 0.5;
    let discr = h10 * h01 + val * val;
    let Some(sqrt_discr) = discr.try_sqrt() else {
        return;
    };
    let half_tra = (h00 + h11) * 0.5;
    let (x1, x2) = (half_tra + sqrt_discr - h11, half_tra - sqrt_discr - h11);
    let x = if x1.abs() > x2.abs() { x1 } else { x2 };
    let rot = GivensRotation::new(x, h10).0;
    let width = end + 1 - start;
    rot.inverse()
        .rotate(&mut t.generic_view_mut((start, start), (Const::<2>, Dyn(width))));
    rot.rotate_rows(&mut t.generic_view_mut((start, start), (Dyn(width), Const::<2>)));
    t[(end, start)] = 0.0;
}

/// nalgebra's `Schur::delimit_subproblem`: the unreduced block ending at or above `end`, the
/// negligible subdiagonal entries set to zero.
fn delimit_hessenberg<D: Dim>(t: &mut OMatrix<f64, D, D>, eps: f64, end: usize) -> (usize, usize)
where
    DefaultAllocator: Allocator<D, D>,
{
    let absolute = eps * eps;
    let mut n = end;
    while n > 0 {
        let m = n - 1;
        let off = t[(n, m)].abs();
        if off <= absolute || off <= eps * (t[(n, n)].abs() + t[(m, m)].abs()) {
            t[(n, m)] = 0.0;
        } else {
            break;
        }
        n -= 1;
    }
    if n == 0 {
        return (0, 0);
    }
    let mut start = n - 1;
    while start > 0 {
        let m = start - 1;
        let off = t[(start, m)];
        let off_norm = off.abs();
        if off == 0.0
            || off_norm <= absolute
            || off_norm <= eps * (t[(start, start)].abs() + t[(m, m)].abs())
        {
            t[(start, m)] = 0.0;
            break;
        }
        start -= 1;
    }
    (start, n)
}

/// The eigenvalues of an upper quasi-triangular matrix (nalgebra's
/// `Schur::complex_eigenvalues`: its 1 × 1 and 2 × 2 diagonal blocks).
fn quasi_triangular_eigenvalues<D: Dim>(t: &OMatrix<f64, D, D>) -> OVector<Complex<f64>, D>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    let (dim, _) = t.shape_generic();
    let n = t.nrows();
    let mut out = OVector::<Complex<f64>, D>::from_element_generic(dim, U1, Complex::new(0.0, 0.0));
    let mut m = 0;
    while m + 1 < n {
        let k = m + 1;
        if t[(k, m)] == 0.0 {
            out[m] = Complex::new(t[(m, m)], 0.0);
            m += 1;
        } else {
            let (hmm, hnm, hmn, hnn) = (t[(m, m)], t[(k, m)], t[(m, k)], t[(k, k)]);
            let val = (hmm - hnn) * 0.5;
            let discr = hnm * hmn + val * val;
            let half_tra = (hnn + hmm) * 0.5;
            if discr > 0.0 {
                // A real pair left coupled. nalgebra takes every block left to be complex and
                // gives `NaN` here (`√−discr`); it happens to a double root: the decoupling saw
                // a discriminant of round-off size below zero, and the rescaling by `amax`
                // rounded it to above zero.
                let r = discr.sqrt();
                out[m] = Complex::new(half_tra + r, 0.0);
                out[k] = Complex::new(half_tra - r, 0.0);
            } else {
                let sqrt_discr = Complex::new(0.0, (-discr).sqrt());
                out[m] = Complex::new(half_tra, 0.0) + sqrt_discr;
                out[k] = Complex::new(half_tra, 0.0) - sqrt_discr;
            }
            m += 2;
        }
    }
    if m + 1 == n {
        out[m] = Complex::new(t[(m, m)], 0.0);
    }
    out
}

/// The eigenvalues of the symmetric matrix `a` (its lower triangle read), in the order and
/// to the bits of nalgebra's `SymmetricEigen::try_new(a, eps, max_niter)?.eigenvalues`,
/// without the eigenvectors. `None` when the implicit QR does not converge within
/// `max_niter` iterations (`0`: no cap).
pub fn symmetric_eigenvalues<D>(
    a: OMatrix<f64, D, D>,
    eps: f64,
    max_niter: usize,
) -> Option<OVector<f64, D>>
where
    D: SquareDim,
    DefaultAllocator: EigAlloc<D>,
{
    let n = a.nrows();
    if n == 0 {
        return Some(OVector::<f64, D>::zeros_generic(a.shape_generic().0, U1));
    }
    let mut a = a;
    let amax = a.camax();
    if amax != 0.0 {
        a.unscale_mut(amax);
    }
    let (mut diag, mut off) = SymmetricTridiagonal::new(a).unpack_tridiagonal();
    if n == 1 {
        diag.scale_mut(amax);
        return Some(diag);
    }
    let mut niter = 0;
    let (mut start, mut end) = delimit_tridiagonal(&diag, &mut off, n - 1, eps);
    while end != start {
        if end - start + 1 > 2 {
            implicit_qr_sweep(&mut diag, &mut off, start, end);
            let m = end - 1;
            if off[m].abs() <= eps * (diag[m].abs() + diag[end].abs()) {
                end -= 1;
            }
        } else {
            let block = Matrix2::new(diag[start], off[start], off[start], diag[start + 1]);
            let values = block.eigenvalues()?;
            diag[start] = values[0];
            diag[start + 1] = values[1];
            end -= 1;
        }
        (start, end) = delimit_tridiagonal(&diag, &mut off, end, eps);
        niter += 1;
        if niter == max_niter {
            return None;
        }
    }
    diag.scale_mut(amax);
    Some(diag)
}

/// One implicit QR sweep with Wilkinson's shift on the block `start..=end` of the symmetric
/// tridiagonal matrix (`diag`, `off`), as nalgebra's `SymmetricEigen` runs it.
fn implicit_qr_sweep<D>(
    diag: &mut OVector<f64, D>,
    off: &mut OVector<f64, DimDiff<D, U1>>,
    start: usize,
    end: usize,
) where
    D: DimSub<U1>,
    DefaultAllocator: Allocator<D> + Allocator<DimDiff<D, U1>>,
{
    let (m, n) = (end - 1, end);
    let mut vec = Vector2::new(
        diag[start] - wilkinson_shift(diag[m], diag[n], off[m]),
        off[start],
    );
    for i in start..n {
        let j = i + 1;
        let Some((rot, norm)) = GivensRotation::cancel_y(&vec) else {
            break;
        };
        if i > start {
            off[i - 1] = norm;
        }
        let (mii, mjj, mij) = (diag[i], diag[j], off[i]);
        let (c, s) = (rot.c(), rot.s());
        let (cc, ss, cs) = (c * c, s * s, c * s);
        let b = cs * 2.0 * mij;
        diag[i] = (cc * mii + ss * mjj) - b;
        diag[j] = (ss * mii + cc * mjj) + b;
        off[i] = cs * (mii - mjj) + mij * (cc - ss);
        if i != n - 1 {
            vec.x = off[i];
            vec.y = -s * off[i + 1];
            off[i + 1] *= c;
        }
    }
}

/// nalgebra's `SymmetricEigen::delimit_subproblem`.
fn delimit_tridiagonal<D>(
    diag: &OVector<f64, D>,
    off: &mut OVector<f64, DimDiff<D, U1>>,
    end: usize,
    eps: f64,
) -> (usize, usize)
where
    D: DimSub<U1>,
    DefaultAllocator: Allocator<D> + Allocator<DimDiff<D, U1>>,
{
    let mut n = end;
    while n > 0 {
        let m = n - 1;
        if off[m].abs() > eps * (diag[n].abs() + diag[m].abs()) {
            break;
        }
        n -= 1;
    }
    if n == 0 {
        return (0, 0);
    }
    let mut start = n - 1;
    while start > 0 {
        let m = start - 1;
        if off[m] == 0.0 || off[m].abs() <= eps * (diag[start].abs() + diag[m].abs()) {
            off[m] = 0.0;
            break;
        }
        start -= 1;
    }
    (start, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, SymmetricEigen};

    /// A deterministic pseudo-random matrix (a linear congruential generator), entries
    /// spread over `spread` decades like a graded stiffness matrix.
    fn matrix(n: usize, seed: u64, spread: f64) -> DMatrix<f64> {
        let mut s = seed;
        let mut next = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        DMatrix::from_fn(n, n, |i, _| {
            (next() - 0.5) * 10f64.powf(spread * i as f64 / n.max(1) as f64)
        })
    }

    /// The reference is nalgebra's own capped Schur form with its vectors (an independent
    /// implementation of the same iteration on the whole matrix): the values must be the
    /// same bits, since only entries that never reach the active block are skipped.
    #[test]
    fn complex_eigenvalues_are_those_of_the_full_schur_form_bit_for_bit() {
        for (n, seed, spread) in [
            (3, 1, 0.0),
            (5, 2, 3.0),
            (12, 3, 6.0),
            (40, 4, 8.0),
            (77, 5, 2.0),
        ] {
            let a = matrix(n, seed, spread);
            let full =
                Schur::try_new(a.clone(), f64::EPSILON, 10_000).map(|s| s.complex_eigenvalues());
            let ours = complex_eigenvalues(a, f64::EPSILON, 10_000);
            assert_eq!(ours, full, "n = {n}");
            assert!(ours.is_some());
        }
        // On the stack too, and a matrix with real and complex pairs known in closed form:
        // the companion-like block diag([[0, -1], [1, 0]], 2, 3) has ±j, 2, 3.
        let mut a = nalgebra::SMatrix::<f64, 4, 4>::zeros();
        a[(0, 1)] = -1.0;
        a[(1, 0)] = 1.0;
        a[(2, 2)] = 2.0;
        a[(3, 3)] = 3.0;
        let q = nalgebra::SMatrix::<f64, 4, 4>::from_fn(|i, j| ((i * 4 + j) as f64).sin());
        let qr = q.qr().q();
        let b = qr * a * qr.transpose();
        let mut v: Vec<Complex<f64>> = complex_eigenvalues(b, f64::EPSILON, 10_000)
            .map_or(Vec::new(), |v| v.iter().copied().collect());
        v.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
        let expected = [
            Complex::new(0.0, -1.0),
            Complex::new(0.0, 1.0),
            Complex::new(2.0, 0.0),
            Complex::new(3.0, 0.0),
        ];
        assert_eq!(v.len(), 4);
        for (x, e) in v.iter().zip(expected) {
            assert!((x - e).norm() < 1e-12, "{x} vs {e}");
        }
    }

    /// A double real root that nalgebra's `Schur::complex_eigenvalues` gives as `NaN`: the
    /// shift-inverted zero pencil of SECAFLEX with flexible joints at θ2 = 30° (joint 2's
    /// torque to joint 1's torquemeter, from the evaluator), whose two zeros at the origin are
    /// this double root. The reference is `modelgen_rt`'s Hessenberg QR, a second
    /// implementation (its own deflation and 2 × 2 blocks), to 1e-12 of the largest.
    #[test]
    fn a_double_real_root_left_in_a_2x2_block_is_real_not_nan() {
        let rows: [[f64; 7]; 7] = [
            [
                -0.04008189915635102,
                0.0,
                1.071601780114174e-05,
                0.007383352057022211,
                -0.02258467469605888,
                -0.030319476368869294,
                -0.013015496457003187,
            ],
            [
                2.4428484234950245e-18,
                -0.04007118313854986,
                -5.9639854089234e-22,
                4.885696846990049e-18,
                4.885696846990049e-18,
                -0.0,
                6.107121058737561e-19,
            ],
            [
                -0.04008266091431406,
                -0.0,
                1.1477775764178609e-05,
                0.009220205925028554,
                -0.02185820614093094,
                -0.030337015471593003,
                -0.01303269005751901,
            ],
            [
                -1.2057833506484161e-06,
                0.0,
                1.2057833506434106e-06,
                -0.007038280359471458,
                -0.0025227205202853023,
                5.7394601837444043e-05,
                5.7857962361107225e-05,
            ],
            [
                -3.000167288158407e-06,
                0.0,
                3.0001672881595785e-06,
                -0.016852819737681244,
                -0.006276901715461773,
                0.00014280625690991992,
                0.00014395916641471215,
            ],
            [
                3.368170047552389e-05,
                0.0,
                -3.368170047548551e-05,
                -0.08220996264777355,
                -0.0325642385400158,
                0.0016362479620878297,
                0.0015986986260357059,
            ],
            [
                1.4113600946040153e-05,
                0.0,
                -1.4113600946042376e-05,
                -0.03502374028307517,
                -0.013902221704794363,
                0.001163429390971544,
                0.0015493624471467988,
            ],
        ];
        let a = nalgebra::SMatrix::<f64, 7, 7>::from_fn(|i, j| rows[i][j]);
        let ours = complex_eigenvalues(a, f64::EPSILON, 10_000).expect("converges");
        assert!(
            ours.iter().all(|v| v.re.is_finite() && v.im.is_finite()),
            "{ours}"
        );
        let mut want: Vec<Complex<f64>> = modelgen_rt::small::hessenberg_qr(rows, 10_000)
            .expect("converges")
            .to_vec();
        let mut got: Vec<Complex<f64>> = ours.iter().copied().collect();
        let key =
            |x: &Complex<f64>, y: &Complex<f64>| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im));
        want.sort_by(key);
        got.sort_by(key);
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.norm()));
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).norm() <= 1e-12 * scale, "{g} vs {w}");
        }
        // The double root, about -0.0400712 (row 1 is all but decoupled from the others).
        let near = got
            .iter()
            .filter(|v| (*v - Complex::new(rows[1][1], 0.0)).norm() < 1e-6)
            .count();
        assert_eq!(near, 2, "{got:?}");
    }

    /// The reference is nalgebra's capped `SymmetricEigen` with its vectors.
    #[test]
    fn symmetric_eigenvalues_are_those_of_symmetric_eigen_bit_for_bit() {
        for (n, seed, spread) in [
            (1, 9, 0.0),
            (2, 8, 0.0),
            (3, 7, 1.0),
            (17, 6, 5.0),
            (64, 5, 9.0),
        ] {
            let a = matrix(n, seed, spread);
            let s = &a + a.transpose();
            let full =
                SymmetricEigen::try_new(s.clone(), f64::EPSILON, 10_000).map(|e| e.eigenvalues);
            let ours = symmetric_eigenvalues(s, f64::EPSILON, 10_000);
            assert_eq!(ours, full, "n = {n}");
            assert!(ours.is_some());
        }
    }

    /// A cap of one iteration cannot converge on a matrix that needs several: `None`, never
    /// a partial answer.
    #[test]
    fn a_capped_non_convergence_is_none() {
        let a = matrix(30, 11, 2.0);
        assert_eq!(complex_eigenvalues(a.clone(), f64::EPSILON, 1), None);
        assert_eq!(
            symmetric_eigenvalues(&a + a.transpose(), f64::EPSILON, 1),
            None
        );
    }
}
