//! Eigenvalues of a real symmetric matrix by Householder reduction to tridiagonal form and
//! the implicit QL iteration with Wilkinson's shift (EISPACK `tred1` + `tql1`; Numerical
//! Recipes' `tred2` without vectors and `tqli`): about `4/3 N³` operations for the reduction
//! and `~30 N²` for the iteration, a fraction of cyclic Jacobi's (`~3 N³` per sweep, 5–7
//! sweeps). What [`crate::small::jacobi`] runs from 5 × 5 on, so the condensed fixed-size
//! path's symmetric `NF × NF` problems for `NF ≥ 5` (free modes with their shapes, colocated
//! zeros, locked cases). The values have the absolute accuracy of a
//! backward-stable method, `ε ‖A‖`, where Jacobi's relative threshold gives the small
//! eigenvalues of a scaled definite matrix to high relative accuracy; on the condensed
//! problems (eigenvalues `μ = 1/ω²` spread over four to five decades) both agree to
//! `1e-12` relative.

/// Eigenvalues (unsorted) of the symmetric matrix `a` (its lower triangle is read). `None`
/// if an entry or a result is not finite, or if the QL iteration needs more than `max_iter`
/// iterations in all.
pub fn symmetric_values<const N: usize>(mut a: [[f64; N]; N], max_iter: usize) -> Option<[f64; N]> {
    let mut d = [0.0; N];
    let mut e = [0.0; N];
    if N == 0 {
        return Some(d);
    }
    if !a.iter().flatten().sum::<f64>().is_finite() {
        return None;
    }
    // (A power of two, exact: see `small::normalise`.)
    let back = crate::small::normalise(&mut a);
    tridiagonalise::<N, false>(&mut a, &mut d, &mut e);
    ql::<N, false>(&mut d, &mut e, &mut a, max_iter)?;
    let d = d.map(|x| x * back);
    d.iter().all(|x| x.is_finite()).then_some(d)
}

/// Eigenvalues (unsorted) of the symmetric matrix `a` (its lower triangle is read) and its
/// orthonormal eigenvectors, the columns of the returned matrix in the values' order
/// (Householder's transformations accumulated, then the QL rotations). `None` as for
/// [`symmetric_values`].
pub fn symmetric_eigen<const N: usize>(
    mut a: [[f64; N]; N],
    max_iter: usize,
) -> Option<([f64; N], [[f64; N]; N])> {
    let mut d = [0.0; N];
    let mut e = [0.0; N];
    if N == 0 {
        return Some((d, a));
    }
    if !a.iter().flatten().sum::<f64>().is_finite() {
        return None;
    }
    let back = crate::small::normalise(&mut a);
    tridiagonalise::<N, true>(&mut a, &mut d, &mut e);
    ql::<N, true>(&mut d, &mut e, &mut a, max_iter)?;
    let d = d.map(|x| x * back);
    (d.iter().chain(a.iter().flatten()).sum::<f64>().is_finite()).then_some((d, a))
}

/// Householder reduction of the lower triangle of `a` to tridiagonal form: the diagonal in
/// `d`, the subdiagonal in `e` (`e[i]` couples `d[i]` and `d[i + 1]`, `e[N − 1] = 0`); with
/// `VECTORS`, `a` becomes the orthogonal matrix of the transformation (else it is left with
/// the reflectors).
#[inline(always)]
fn tridiagonalise<const N: usize, const VECTORS: bool>(
    a: &mut [[f64; N]; N],
    d: &mut [f64; N],
    e: &mut [f64; N],
) {
    // `d[i]` holds `h` of step `i` until the accumulation (0: no reflector).
    for i in (1..N).rev() {
        let l = i - 1;
        d[i] = 0.0;
        if l == 0 {
            e[i] = a[i][0];
            continue;
        }
        let scale: f64 = a[i][..=l].iter().map(|x| x.abs()).sum();
        if scale == 0.0 {
            e[i] = a[i][l];
            continue;
        }
        let inv = 1.0 / scale;
        let mut h = 0.0;
        for x in a[i][..=l].iter_mut() {
            *x *= inv;
            h += *x * *x;
        }
        let f = a[i][l];
        let g = -libm::sqrt(h).copysign(f);
        e[i] = scale * g;
        h -= f * g;
        a[i][l] = f - g;
        // p = A u / h (in e[..=l]), K = uᵀ p / 2h.
        let ih = 1.0 / h;
        let mut f = 0.0;
        for j in 0..=l {
            if VECTORS {
                a[j][i] = a[i][j] * ih;
            }
            let mut g = 0.0;
            for k in 0..=j {
                g += a[j][k] * a[i][k];
            }
            for k in j + 1..=l {
                g += a[k][j] * a[i][k];
            }
            e[j] = g * ih;
            f += e[j] * a[i][j];
        }
        let hh = f * 0.5 * ih;
        // A ← A − u qᵀ − q uᵀ, q = p − K u (lower triangle).
        for j in 0..=l {
            let f = a[i][j];
            let g = e[j] - hh * f;
            e[j] = g;
            for k in 0..=j {
                a[j][k] -= f * e[k] + g * a[i][k];
            }
        }
        d[i] = h;
    }
    d[0] = 0.0;
    for i in 0..N {
        if VECTORS {
            if d[i] != 0.0 {
                for j in 0..i {
                    let mut g = 0.0;
                    for k in 0..i {
                        g += a[i][k] * a[k][j];
                    }
                    for k in 0..i {
                        a[k][j] -= g * a[k][i];
                    }
                }
            }
            d[i] = a[i][i];
            a[i][i] = 1.0;
            for j in 0..i {
                a[j][i] = 0.0;
                a[i][j] = 0.0;
            }
        } else {
            d[i] = a[i][i];
        }
    }
    for i in 1..N {
        e[i - 1] = e[i];
    }
    e[N - 1] = 0.0;
}

/// The implicit QL iteration on the tridiagonal matrix `(d, e)` (`e[i]` couples `d[i]` and
/// `d[i + 1]`, `e[N − 1] = 0`): `d` becomes the eigenvalues; with `VECTORS` the rotations are
/// applied to the columns of `z`. `None` after `max_iter` iterations.
#[inline(always)]
fn ql<const N: usize, const VECTORS: bool>(
    d: &mut [f64; N],
    e: &mut [f64; N],
    z: &mut [[f64; N]; N],
    max_iter: usize,
) -> Option<()> {
    let mut total = 0;
    for l in 0..N {
        loop {
            // The first negligible e[m], m ≥ l: the block l..=m is unreduced.
            let mut m = l;
            while m + 1 < N {
                let dd = d[m].abs() + d[m + 1].abs();
                if e[m].abs() + dd == dd {
                    break;
                }
                m += 1;
            }
            if m == l {
                break;
            }
            if total >= max_iter {
                return None;
            }
            total += 1;
            // Wilkinson's shift from the leading 2 × 2 block.
            let mut g = (d[l + 1] - d[l]) / (2.0 * e[l]);
            let mut r = libm::sqrt(g * g + 1.0);
            g = d[m] - d[l] + e[l] / (g + r.copysign(g));
            let (mut s, mut c, mut p) = (1.0, 1.0, 0.0);
            let mut i = m;
            let mut underflow = false;
            while i > l {
                i -= 1;
                let f = s * e[i];
                let b = c * e[i];
                r = libm::sqrt(f * f + g * g);
                e[i + 1] = r;
                if r == 0.0 {
                    // Recover from underflow.
                    d[i + 1] -= p;
                    e[m] = 0.0;
                    underflow = true;
                    break;
                }
                let ir = 1.0 / r;
                s = f * ir;
                c = g * ir;
                g = d[i + 1] - p;
                r = (d[i] - g) * s + 2.0 * c * b;
                p = s * r;
                d[i + 1] = g + p;
                g = c * r - b;
                if VECTORS {
                    for row in z.iter_mut() {
                        let f = row[i + 1];
                        row[i + 1] = s * row[i] + c * f;
                        row[i] = c * row[i] - s * f;
                    }
                }
            }
            if underflow {
                continue;
            }
            d[l] -= p;
            e[l] = g;
            e[m] = 0.0;
        }
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::small::tests::lcg;
    use nalgebra::SMatrix;
    use std::vec::Vec;

    fn sorted(mut v: Vec<f64>) -> Vec<f64> {
        v.sort_by(f64::total_cmp);
        v
    }

    /// `Q diag(λ) Qᵀ` for a random orthogonal `Q` (the QR factor of a random matrix) of size
    /// `$n`: a symmetric matrix with known eigenvalues.
    macro_rules! with_eigenvalues {
        ($n:literal, $lam:expr, $seed:expr) => {{
            let seed: &mut u64 = $seed;
            let lam: [f64; $n] = $lam;
            let q = SMatrix::<f64, $n, $n>::from_fn(|_, _| lcg(seed)).qr().q();
            let a = q * SMatrix::<f64, $n, $n>::from_diagonal(&lam.into()) * q.transpose();
            let out: [[f64; $n]; $n] =
                core::array::from_fn(|i| core::array::from_fn(|j| 0.5 * (a[(i, j)] + a[(j, i)])));
            out
        }};
    }

    /// Random eigenvalues in `[1, spread]`, the matrix built around them.
    macro_rules! check {
        ($n:literal, $seed:expr, $spread:expr) => {{
            let seed: &mut u64 = $seed;
            let lam: [f64; $n] =
                core::array::from_fn(|_| libm::pow($spread, 0.5 * (lcg(seed) + 1.0)));
            let a = with_eigenvalues!($n, lam, seed);
            let got = sorted(symmetric_values(a, 30 * $n).unwrap().to_vec());
            let want = sorted(lam.to_vec());
            // Independent references: the eigenvalues the matrix was built with (to the
            // rounding of the construction, ε times the largest), and nalgebra's symmetric
            // eigensolver.
            let m = SMatrix::<f64, $n, $n>::from_fn(|i, j| a[i][j]);
            let other = sorted(m.symmetric_eigenvalues().iter().copied().collect());
            let scale = want[$n - 1];
            for ((g, w), o) in got.iter().zip(&want).zip(&other) {
                assert!(
                    (g - w).abs() <= 1e-14 * $n as f64 * scale,
                    "{got:?} vs {want:?}"
                );
                assert!(
                    (g - o).abs() <= 1e-14 * $n as f64 * scale,
                    "{got:?} vs {other:?}"
                );
            }
        }};
    }

    #[test]
    fn values_are_the_eigenvalues_the_matrix_was_built_with() {
        let mut seed = 23;
        for _ in 0..200 {
            check!(5, &mut seed, 10.0);
            check!(6, &mut seed, 1e4);
            check!(7, &mut seed, 1e5);
            check!(8, &mut seed, 1e2);
            check!(2, &mut seed, 3.0);
        }
    }

    /// `symmetric_eigen` of a matrix built around random eigenvalues in `[1, spread]`: the
    /// same values as `symmetric_values` (bit for bit: the same operations), orthonormal
    /// vectors, and `A V = V diag(d)` to rounding (the independent check).
    macro_rules! check_vectors {
        ($n:literal, $seed:expr, $spread:expr) => {{
            let seed: &mut u64 = $seed;
            let lam: [f64; $n] =
                core::array::from_fn(|_| libm::pow($spread, 0.5 * (lcg(seed) + 1.0)));
            let a = with_eigenvalues!($n, lam, seed);
            let (d, v) = symmetric_eigen(a, 30 * $n).unwrap();
            assert_eq!(Some(d), symmetric_values(a, 30 * $n));
            let m = SMatrix::<f64, $n, $n>::from_fn(|i, j| a[i][j]);
            let vm = SMatrix::<f64, $n, $n>::from_fn(|i, j| v[i][j]);
            let id = vm.transpose() * vm - SMatrix::<f64, $n, $n>::identity();
            assert!(id.amax() <= 1e-14 * $n as f64, "VᵀV − I {}", id.amax());
            let r = m * vm - vm * SMatrix::<f64, $n, $n>::from_diagonal(&d.into());
            assert!(
                r.amax() <= 1e-14 * $n as f64 * $spread,
                "AV − VD {}",
                r.amax()
            );
        }};
    }

    #[test]
    fn values_and_vectors_scale_with_the_matrix() {
        // Independent reference: the eigenvalues of `σA` are `σ` times those of `A` (its
        // eigenvectors the same), for scales where the squares of the entries leave the
        // normal range.
        let mut seed = 5;
        for _ in 0..30 {
            let lam: [f64; 6] =
                core::array::from_fn(|_| libm::pow(1e4, 0.5 * (lcg(&mut seed) + 1.0)));
            let a = with_eigenvalues!(6, lam, &mut seed);
            let want = sorted(symmetric_values(a, 180).unwrap().to_vec());
            let scale = want[5];
            for sigma in [1e-160, 1e160, 1e-300, 1e300] {
                let sa = a.map(|row| row.map(|x| x * sigma));
                let got = sorted(symmetric_values(sa, 180).unwrap().to_vec());
                let (gv, v) = symmetric_eigen(sa, 180).unwrap();
                let gv = sorted(gv.to_vec());
                for ((g, h), w) in got.iter().zip(&gv).zip(&want) {
                    assert!(
                        (g / sigma - w).abs() <= 1e-12 * scale,
                        "{sigma}: {got:?} {want:?}"
                    );
                    assert!(
                        (h / sigma - w).abs() <= 1e-12 * scale,
                        "{sigma}: {gv:?} {want:?}"
                    );
                }
                // The vectors stay orthonormal.
                for i in 0..6 {
                    for j in 0..6 {
                        let dot: f64 = (0..6).map(|k| v[k][i] * v[k][j]).sum();
                        let want = if i == j { 1.0 } else { 0.0 };
                        assert!((dot - want).abs() <= 1e-12, "{sigma}: {i} {j} {dot}");
                    }
                }
            }
        }
    }

    #[test]
    fn vectors_are_orthonormal_and_diagonalise() {
        let mut seed = 41;
        for _ in 0..200 {
            check_vectors!(5, &mut seed, 10.0);
            check_vectors!(6, &mut seed, 1e4);
            check_vectors!(8, &mut seed, 1e3);
            check_vectors!(3, &mut seed, 2.0);
        }
    }

    #[test]
    fn diagonal_multiple_and_degenerate_matrices() {
        // Already diagonal (no iteration), a multiple eigenvalue (2 I + rank one: 2, 2, 2, 2 +
        // 5 = 7: closed form), a 1 × 1, and non-finite input.
        let mut diag = [[0.0; 5]; 5];
        for (i, row) in diag.iter_mut().enumerate() {
            row[i] = i as f64 - 1.5;
        }
        let got = sorted(symmetric_values(diag, 1).unwrap().to_vec());
        assert_eq!(got, [-1.5, -0.5, 0.5, 1.5, 2.5]);
        let mut rank1 = [[0.0; 4]; 4];
        let u = [1.0, 2.0, 0.0, 0.0];
        for i in 0..4 {
            for j in 0..4 {
                rank1[i][j] = u[i] * u[j] + if i == j { 2.0 } else { 0.0 };
            }
        }
        let got = sorted(symmetric_values(rank1, 120).unwrap().to_vec());
        for (g, w) in got.iter().zip([2.0, 2.0, 2.0, 7.0]) {
            assert!((g - w).abs() <= 1e-14 * 7.0, "{got:?}");
        }
        assert_eq!(symmetric_values([[3.0]], 1), Some([3.0]));
        let mut bad = diag;
        bad[3][1] = f64::NAN;
        assert_eq!(symmetric_values(bad, 100), None);
        // A full matrix does not converge in one iteration: the cap is reported.
        let mut seed = 1;
        let full = with_eigenvalues!(6, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0], &mut seed);
        assert_eq!(symmetric_values(full, 1), None);
    }
}
