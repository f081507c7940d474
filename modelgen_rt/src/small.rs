//! Eigenvalue solvers for small fixed-size matrices held in plain arrays (`[[f64; N]; N]`,
//! row-major, on the stack): what the condensed fixed-size path runs its `NF × NF` problems
//! on. Each has an iteration cap and reports non-convergence as `None`; none allocates.
//!
//! - [`jacobi`]: cyclic Jacobi for symmetric matrices up to 4 × 4, with or without
//!   eigenvectors. Each rotation zeroes `a_pq` (Rutishauser's formulation); an off-diagonal
//!   entry counts as zero once `a_pq² ≤ ε² |a_pp a_qq|`, the relative criterion that gives
//!   small eigenvalues of scaled definite matrices to high relative accuracy (Demmel &
//!   Veselić). From 5 × 5 on, where the sweeps cost three times the operations, the same
//!   contract by Householder tridiagonalisation and the implicit QL iteration
//!   ([`crate::tridiagonal`]).
//! - [`jacobi_values`]: the values of several symmetric problems (Jacobi in lockstep for
//!   4 × 4);
//! - [`hessenberg_qr`]: eigenvalues of a general real matrix by stabilised elementary
//!   reduction to Hessenberg form and the Francis double-shift QR iteration (EISPACK `elmhes`
//!   + `hqr`), with the exceptional shifts at iterations 10 and 20.

use nalgebra::Complex;

/// Eigenvalues (unsorted) of the symmetric matrix `a` and, if `vectors`, its orthonormal
/// eigenvectors as the columns of the returned matrix (identity otherwise). Only the full
/// matrix is read (it should be symmetric). `None` if `max_sweeps` sweeps do not converge.
/// From 5 × 5 on, the same by Householder tridiagonalisation and the implicit QL iteration
/// ([`crate::tridiagonal`]: 2.4 times fewer instructions than the sweeps at 6 × 6 with
/// vectors, 3 times without; `eps` and `max_sweeps` unused, the QL's cap of 30 iterations per
/// eigenvalue applies).
pub fn jacobi<const N: usize>(
    mut a: [[f64; N]; N],
    vectors: bool,
    eps: f64,
    max_sweeps: usize,
) -> Option<([f64; N], [[f64; N]; N])> {
    if N > 4 {
        return if vectors {
            crate::tridiagonal::symmetric_eigen(a, 30 * N)
        } else {
            let d = crate::tridiagonal::symmetric_values(a, 30 * N)?;
            Some((
                d,
                core::array::from_fn(|i| core::array::from_fn(|j| f64::from(u8::from(i == j)))),
            ))
        };
    }
    let back = normalise(&mut a);
    if N == 4 {
        // The common case (two springs per link), unrolled with constant indices.
        let a4: [[f64; 4]; 4] = core::array::from_fn(|i| core::array::from_fn(|j| a[i][j]));
        let (d4, v4) = jacobi4(a4, vectors, eps, max_sweeps)?;
        let d = core::array::from_fn(|i| d4[i] * back);
        let v = core::array::from_fn(|i| core::array::from_fn(|j| v4[i][j]));
        return Some((d, v));
    }
    let mut v = [[0.0; N]; N];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    let eps2 = eps * eps;
    let order = &RoundRobin::<N>::TABLE;
    for _ in 0..max_sweeps {
        let mut rotated = false;
        for &(p, q) in order.pairs() {
            let apq = a[p][q];
            let (app, aqq) = (a[p][p], a[q][q]);
            if apq * apq <= eps2 * (app * aqq).abs() {
                a[p][q] = 0.0;
                a[q][p] = 0.0;
                continue;
            }
            rotated = true;
            let (t, c, s) = rotation(app, aqq, apq);
            a[p][p] = app - t * apq;
            a[q][q] = aqq + t * apq;
            a[p][q] = 0.0;
            a[q][p] = 0.0;
            for k in 0..N {
                if k != p && k != q {
                    let (g, h) = (a[k][p], a[k][q]);
                    let gp = c * g - s * h;
                    let hq = s * g + c * h;
                    a[k][p] = gp;
                    a[p][k] = gp;
                    a[k][q] = hq;
                    a[q][k] = hq;
                }
            }
            if vectors {
                for row in v.iter_mut() {
                    let (g, h) = (row[p], row[q]);
                    row[p] = c * g - s * h;
                    row[q] = s * g + c * h;
                }
            }
        }
        if !rotated {
            let mut d = [0.0; N];
            for (i, x) in d.iter_mut().enumerate() {
                *x = a[i][i] * back;
            }
            return Some((d, v));
        }
    }
    None
}

/// Scales `a`, if its largest entry is beyond 2^±300, by the power of two that brings that
/// entry to `[½, 1)` and returns the factor that brings the eigenvalues back (1, and `a` left
/// alone, for a zero, non-finite or moderate matrix); for the Jacobi sweeps here and the QL
/// of [`crate::tridiagonal`]. Exact: the iterations then run the same arithmetic bit for bit
/// as on the matrix itself wherever that stays in the normal range, but their products (the
/// pivot test's `a_pq²`, `a_pp a_qq`, the rotations' `f² + g²`) can no longer under- or
/// overflow on the matrix's own scale, e.g. for entries near 1e-160, where `a_pq²` underflows
/// to zero and the test would stop the sweeps at a few per cent of the diagonal.
pub(crate) fn normalise<const N: usize>(a: &mut [[f64; N]; N]) -> f64 {
    // The largest |entry| by its bits (a float without its sign orders as its bits do), and
    // its exponent `e` as `frexp` gives it: `|entry| = f 2^e`, `f` in [½, 1).
    // (On the lower triangle, the one every caller reads; of a symmetric matrix, the whole.)
    let mut big = 0u64;
    for (i, row) in a.iter().enumerate() {
        for x in &row[..=i] {
            let b = x.to_bits() & !(1 << 63);
            if b > big {
                big = b;
            }
        }
    }
    let e = (big >> 52) as i32 - 1022;
    // Within 2^±300 the products stay normal (`ε² a_pp a_qq` ≥ 2^-704 on the matrix's scale):
    // left as it is, which is what scaling it would compute anyway. Zero and subnormal
    // (e = −1022), infinite or NaN (e = 1025) and the largest binade left alone too, so that
    // both powers of two below are normal numbers.
    if (-300..=300).contains(&e) || !(-1021..=1022).contains(&e) {
        return 1.0;
    }
    let pow2 = |k: i32| f64::from_bits(((k + 1023) as u64) << 52);
    let down = pow2(-e);
    for row in a.iter_mut() {
        for x in row.iter_mut() {
            *x *= down;
        }
    }
    pow2(e)
}

/// Below this `|2 a_pq / (a_qq − a_pp)|` (= |tan 2φ|), [`rotation`] takes `t` and `c` from
/// their series: the first neglected terms, `5x⁷/128` of `t` and `5t⁶/16` of `c`, are below
/// 1e-19 relative, far under the rounding of the closed form.
const SMALL_ANGLE: f64 = 1e-3;

/// The Jacobi rotation that zeroes `a_pq`: `(t, c, s)`, `t = tan φ` the smaller root of
/// `t² + 2θt − 1 = 0` with `θ = (a_qq − a_pp)/(2 a_pq)`, `c = cos φ`, `s = sin φ`.
///
/// Written for a short dependency chain, since a sweep's rotations wait on each other: with
/// `d = a_qq − a_pp`, `r = √(d² + 4a_pq²)` and `u = |d| + r`, `t = ±2a_pq/u` and, since
/// `1 + t² = 2r/u`, `c = √(2ur)/(2r)` (one square root, the division beside it, against two
/// square roots and two divisions in a row for `c = 1/√(1 + t²)`). Once the sweeps converge
/// (`|x| = |2a_pq/d| ≤` [`SMALL_ANGLE`], about a third of the rotations of a 4 × 4 problem),
/// `t = x/2 − x³/8 + x⁵/16` and `c = 1 − t²/2 + 3t⁴/8`: one division and no square root.
#[inline(always)]
fn rotation(app: f64, aqq: f64, apq: f64) -> (f64, f64, f64) {
    let d = aqq - app;
    let (t, c) = if (2.0 * apq).abs() <= SMALL_ANGLE * d.abs() {
        let x = 2.0 * apq / d;
        let y = x * x;
        let t = 0.5 * x * (1.0 - y * (0.25 - 0.125 * y));
        let t2 = t * t;
        (t, 1.0 - t2 * (0.5 - 0.375 * t2))
    } else {
        let r = libm::sqrt(d * d + 4.0 * apq * apq);
        if r > 1e-150 && r < 1e150 {
            let u = d.abs() + r;
            let t = 2.0 * apq / u * if d < 0.0 { -1.0 } else { 1.0 };
            // (`2ur` is between `2r²` and `4r²`: in the normal range for these `r`.)
            (t, libm::sqrt(2.0 * u * r) * (0.5 / r))
        } else {
            // The same on `d/m` and `2a_pq/m`, whose squares stay in range (a pivot far
            // below the matrix's scale: `jacobi` brings the largest entry to [½, 1)).
            let m = d.abs().max((2.0 * apq).abs());
            let (dn, an) = (d / m, 2.0 * apq / m);
            let rn = libm::sqrt(dn * dn + an * an);
            let un = dn.abs() + rn;
            let t = an / un * if d < 0.0 { -1.0 } else { 1.0 };
            (t, libm::sqrt(un / (2.0 * rn)))
        }
    };
    (t, c, t * c)
}

/// `(i, j)` ordered so that `i ≤ j`: the upper-triangle position of an entry.
#[inline(always)]
const fn upper(i: usize, j: usize) -> (usize, usize) {
    if i < j {
        (i, j)
    } else {
        (j, i)
    }
}

/// One rotation of [`jacobi4`] on the pair `(p, q)` (constant indices, `o1`, `o2` the other
/// two rows); only the upper triangle of `a` is kept.
macro_rules! rot4 {
    ($a:ident, $v:ident, $vectors:ident, $eps2:ident, $rotated:ident, $p:literal, $q:literal, $o1:literal, $o2:literal) => {{
        let apq = $a[$p][$q];
        let (app, aqq) = ($a[$p][$p], $a[$q][$q]);
        if apq * apq <= $eps2 * (app * aqq).abs() {
            $a[$p][$q] = 0.0;
        } else {
            $rotated = true;
            let (t, c, s) = rotation(app, aqq, apq);
            $a[$p][$p] = app - t * apq;
            $a[$q][$q] = aqq + t * apq;
            $a[$p][$q] = 0.0;
            for o in [$o1, $o2] {
                // Upper-triangle positions of (o, p) and (o, q), constant-folded.
                let (op0, op1) = upper(o, $p);
                let (oq0, oq1) = upper(o, $q);
                let (g, hh) = ($a[op0][op1], $a[oq0][oq1]);
                $a[op0][op1] = c * g - s * hh;
                $a[oq0][oq1] = s * g + c * hh;
            }
            if $vectors {
                for row in $v.iter_mut() {
                    let (g, hh) = (row[$p], row[$q]);
                    row[$p] = c * g - s * hh;
                    row[$q] = s * g + c * hh;
                }
            }
        }
    }};
}

/// [`jacobi`] for 4 × 4 matrices: the round-robin order (0,3)(1,2) · (1,3)(0,2) · (2,3)(0,1)
/// written out, so that every index is a constant.
fn jacobi4(
    mut a: [[f64; 4]; 4],
    vectors: bool,
    eps: f64,
    max_sweeps: usize,
) -> Option<([f64; 4], [[f64; 4]; 4])> {
    let mut v = [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ];
    let eps2 = eps * eps;
    for _ in 0..max_sweeps {
        let mut rotated = false;
        rot4!(a, v, vectors, eps2, rotated, 0, 3, 1, 2);
        rot4!(a, v, vectors, eps2, rotated, 1, 2, 0, 3);
        rot4!(a, v, vectors, eps2, rotated, 1, 3, 0, 2);
        rot4!(a, v, vectors, eps2, rotated, 0, 2, 1, 3);
        rot4!(a, v, vectors, eps2, rotated, 2, 3, 0, 1);
        rot4!(a, v, vectors, eps2, rotated, 0, 1, 2, 3);
        if !rotated {
            return Some(([a[0][0], a[1][1], a[2][2], a[3][3]], v));
        }
    }
    None
}

/// The eigenvalues (unsorted) of `B` symmetric matrices. For `N = 4`, each exactly as
/// [`jacobi`] without vectors gives them (the same rotations in the same order on each matrix,
/// bit for bit), the sweeps run in lockstep: the rotations of different matrices are
/// independent, so their latency chains (each rotation's square roots and divisions) overlap. A
/// matrix leaves the lockstep at the end of its first sweep without rotation; `None` for one
/// whose `max_sweeps` sweeps do not converge. For any other `N`, by [`jacobi`] one by one
/// (from 5 × 5 on, the tridiagonal QL).
pub fn jacobi_values<const N: usize, const B: usize>(
    a: [[[f64; N]; N]; B],
    eps: f64,
    max_sweeps: usize,
) -> [Option<[f64; N]>; B] {
    if N != 4 {
        // (From 5 × 5 on, `jacobi` runs the tridiagonal QL.)
        return core::array::from_fn(|b| jacobi(a[b], false, eps, max_sweeps).map(|r| r.0));
    }
    let mut m: [[[f64; 4]; 4]; B] =
        core::array::from_fn(|b| core::array::from_fn(|i| core::array::from_fn(|j| a[b][i][j])));
    let back: [f64; B] = core::array::from_fn(|b| normalise(&mut m[b]));
    let mut out = [None; B];
    let mut done = [false; B];
    // (No vectors: the macro's `v` is never touched.)
    let mut v = [[0.0f64; 4]; 4];
    let vectors = false;
    let eps2 = eps * eps;
    for _ in 0..max_sweeps {
        let mut rotated = [false; B];
        macro_rules! all {
            ($p:literal, $q:literal, $o1:literal, $o2:literal) => {
                for b in 0..B {
                    if !done[b] {
                        let x = &mut m[b];
                        let mut r = rotated[b];
                        rot4!(x, v, vectors, eps2, r, $p, $q, $o1, $o2);
                        rotated[b] = r;
                    }
                }
            };
        }
        all!(0, 3, 1, 2);
        all!(1, 2, 0, 3);
        all!(1, 3, 0, 2);
        all!(0, 2, 1, 3);
        all!(2, 3, 0, 1);
        all!(0, 1, 2, 3);
        for b in 0..B {
            if !done[b] && !rotated[b] {
                done[b] = true;
                let x = &m[b];
                let d = [x[0][0], x[1][1], x[2][2], x[3][3]].map(|v| v * back[b]);
                out[b] = Some(core::array::from_fn(|i| d[i]));
            }
        }
        if done.iter().all(|&d| d) {
            break;
        }
    }
    out
}

/// The pairs `(p, q)`, `p < q`, of an `N × N` matrix in round-robin (tournament) order: the
/// `N/2` rotations of a round touch disjoint rows, so their latency chains overlap.
struct RoundRobin<const N: usize> {
    pairs: [(usize, usize); 120],
    len: usize,
}

impl<const N: usize> RoundRobin<N> {
    /// The table, built at compile time.
    const TABLE: Self = Self::new();

    const fn new() -> Self {
        assert!(N <= 16, "jacobi: N ≤ 16");
        let mut pairs = [(0, 0); 120];
        let mut len = 0;
        // Circle method on M = N rounded up to even players; player M − 1 is a bye if N is odd.
        let m = N + N % 2;
        let mut round = 0;
        while round + 1 < m {
            let mut k = 0;
            while k < m / 2 {
                let x = if k == 0 { m - 1 } else { (round + k) % (m - 1) };
                let y = (round + m - 1 - k) % (m - 1);
                let (p, q) = if x < y { (x, y) } else { (y, x) };
                if q < N {
                    pairs[len] = (p, q);
                    len += 1;
                }
                k += 1;
            }
            round += 1;
        }
        RoundRobin { pairs, len }
    }

    fn pairs(&self) -> &[(usize, usize)] {
        &self.pairs[..self.len]
    }
}

/// Eigenvalues (unsorted, conjugate pairs adjacent) of the general real matrix `a`: for
/// `N = 4` from the characteristic polynomial polished on the matrix
/// ([`crate::quartic::eigenvalues4`]), for `5 ≤ N ≤ 8` the same from Aberth–Ehrlich starting
/// values ([`crate::charpoly::eigenvalues`]), where that applies; else (and for any other `N`)
/// by [`hessenberg_qr`]. `None` as for [`hessenberg_qr`].
pub fn eigenvalues<const N: usize>(a: [[f64; N]; N], max_iter: usize) -> Option<[Complex<f64>; N]> {
    if N == 4 {
        let a4: [[f64; 4]; 4] = core::array::from_fn(|i| core::array::from_fn(|j| a[i][j]));
        if let Some(e) = crate::quartic::eigenvalues4(a4) {
            return Some(core::array::from_fn(|i| e[i]));
        }
    } else if (5..=crate::charpoly::MAX).contains(&N) {
        if let Some(e) = crate::charpoly::eigenvalues(a) {
            return Some(e);
        }
    }
    hessenberg_qr(a, max_iter)
}

/// Eigenvalues (unsorted, conjugate pairs adjacent) of the general real matrix `a`. `None`
/// if an entry is not finite or the QR iteration needs more than `max_iter` iterations.
pub fn hessenberg_qr<const N: usize>(
    mut a: [[f64; N]; N],
    max_iter: usize,
) -> Option<[Complex<f64>; N]> {
    if a.iter().flatten().any(|x| !x.is_finite()) {
        return None;
    }
    elmhes(&mut a);
    let mut wr = [0.0; N];
    let mut wi = [0.0; N];
    if N == 0 {
        return Some([Complex::new(0.0, 0.0); N]);
    }
    let mut anorm = 0.0;
    for (i, row) in a.iter().enumerate() {
        for x in &row[i.saturating_sub(1)..] {
            anorm += x.abs();
        }
    }
    let mut total = 0usize;
    // Index of the last row of the active block (as isize: it goes below 0 at the end).
    let mut nn = N as isize - 1;
    let mut t = 0.0;
    while nn >= 0 {
        let mut its = 0;
        loop {
            let n = nn as usize;
            if n >= N {
                // (Never: tells the optimiser that every index below is in bounds.)
                return None;
            }
            let l = if N == 4 {
                // Constant rows: the search unrolled (see `qr_iteration`).
                match n {
                    3 => small_subdiagonal(&mut a, 3, anorm),
                    2 => small_subdiagonal(&mut a, 2, anorm),
                    _ => small_subdiagonal(&mut a, n, anorm),
                }
            } else {
                small_subdiagonal(&mut a, n, anorm)
            };
            let mut x = a[n][n];
            if l == n {
                // One root found.
                wr[n] = x + t;
                wi[n] = 0.0;
                nn -= 1;
                break;
            }
            let mut y = a[n - 1][n - 1];
            let mut w = a[n][n - 1] * a[n - 1][n];
            if l == n - 1 {
                // Two roots found.
                let (r0, r1) = two_roots(x, y, w, t);
                (wr[n - 1], wi[n - 1], wr[n], wi[n]) = (r0.re, r0.im, r1.re, r1.im);
                nn -= 2;
                break;
            }
            if total >= max_iter {
                return None;
            }
            if its == 10 || its == 20 {
                // Exceptional shift.
                t += x;
                for (i, row) in a.iter_mut().enumerate().take(n + 1) {
                    row[i] -= x;
                }
                let s = a[n][n - 1].abs() + a[n - 1][n - 2].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            total += 1;
            qr_iteration(&mut a, l, n, (x, y, w));
        }
    }
    let mut out = [Complex::new(0.0, 0.0); N];
    for (o, (re, im)) in out.iter_mut().zip(wr.iter().zip(&wi)) {
        *o = Complex::new(*re, *im);
    }
    Some(out)
}

/// One Francis double step on the active block `l..=n` for the shifts of `(x, y, w)`. For
/// `N = 4` the blocks that iterate (rows 0–3, 1–3, 0–2) and the start row `m` are matched to
/// constants, so that each step is compiled with every index known: no loop bounds, no bounds
/// checks (the same operations in the same order as the general step).
#[inline(always)]
fn qr_iteration<const N: usize>(
    a: &mut [[f64; N]; N],
    l: usize,
    n: usize,
    shifts: (f64, f64, f64),
) {
    if N == 4 {
        match (l, n) {
            (0, 3) => {
                let (m, pqr) = francis_start(a, 0, 3, shifts);
                if m == 0 {
                    double_qr_step(a, 0, 0, 3, pqr);
                } else {
                    double_qr_step(a, 0, 1, 3, pqr);
                }
                return;
            }
            (1, 3) => {
                let (_, pqr) = francis_start(a, 1, 3, shifts);
                double_qr_step(a, 1, 1, 3, pqr);
                return;
            }
            (0, 2) => {
                let (_, pqr) = francis_start(a, 0, 2, shifts);
                double_qr_step(a, 0, 0, 2, pqr);
                return;
            }
            _ => {}
        }
    }
    let (m, pqr) = francis_start(a, l, n, shifts);
    double_qr_step(a, l, m, n, pqr);
}

/// The first row `l ≤ n` of the active block: the row below the last negligible subdiagonal
/// element above row `n` (set to 0), or 0.
#[inline(always)]
fn small_subdiagonal<const N: usize>(a: &mut [[f64; N]; N], n: usize, anorm: f64) -> usize {
    let mut l = n;
    while l >= 1 {
        let mut s = a[l - 1][l - 1].abs() + a[l][l].abs();
        if s == 0.0 {
            s = anorm;
        }
        if a[l][l - 1].abs() + s == s {
            a[l][l - 1] = 0.0;
            break;
        }
        l -= 1;
    }
    l
}

/// The two eigenvalues of a deflated 2 × 2 block with diagonal `(y, x)` (upper, lower), `w`
/// the product of its off-diagonal entries and `t` the shift accumulated so far: the upper
/// row's first.
#[inline(always)]
fn two_roots(x: f64, y: f64, w: f64, t: f64) -> (Complex<f64>, Complex<f64>) {
    let p = 0.5 * (y - x);
    let q = p * p + w;
    let z = libm::sqrt(q.abs());
    let x = x + t;
    if q >= 0.0 {
        let z = p + z.copysign(p);
        let lower = if z != 0.0 { x - w / z } else { x + z };
        (Complex::new(x + z, 0.0), Complex::new(lower, 0.0))
    } else {
        (Complex::new(x + p, -z), Complex::new(x + p, z))
    }
}

/// Looks for two consecutive small subdiagonal elements between rows `l` and `n`: the row
/// `m` where the Francis double step starts and its first Householder vector `(p, q, r)`
/// for the shifts of `(x, y, w)`; clears the entries below the subdiagonal it will fill.
#[inline(always)]
fn francis_start<const N: usize>(
    a: &mut [[f64; N]; N],
    l: usize,
    n: usize,
    (x, y, w): (f64, f64, f64),
) -> (usize, [f64; 3]) {
    let mut m = n - 2;
    let (mut p, mut q, mut r);
    loop {
        let z = a[m][m];
        let rr = x - z;
        let ss = y - z;
        p = (rr * ss - w) / a[m + 1][m] + a[m][m + 1];
        q = a[m + 1][m + 1] - z - rr - ss;
        r = a[m + 2][m + 1];
        let inv = 1.0 / (p.abs() + q.abs() + r.abs());
        p *= inv;
        q *= inv;
        r *= inv;
        if m == l {
            break;
        }
        let u = a[m][m - 1].abs() * (q.abs() + r.abs());
        let v = p.abs() * (a[m - 1][m - 1].abs() + z.abs() + a[m + 1][m + 1].abs());
        if u + v == v {
            break;
        }
        m -= 1;
    }
    for i in m + 2..=n {
        a[i][i - 2] = 0.0;
        if i != m + 2 {
            a[i][i - 3] = 0.0;
        }
    }
    (m, [p, q, r])
}

/// One Francis double QR step on rows `l..=n` and columns `m..=n`, starting from the
/// Householder vector `(p, q, r)` of [`francis_start`].
#[inline(always)]
fn double_qr_step<const N: usize>(
    a: &mut [[f64; N]; N],
    l: usize,
    m: usize,
    n: usize,
    [mut p, mut q, mut r]: [f64; 3],
) {
    let mut x = 0.0;
    for k in m..n {
        if k != m {
            p = a[k][k - 1];
            q = a[k + 1][k - 1];
            r = if k != n - 1 { a[k + 2][k - 1] } else { 0.0 };
            x = p.abs() + q.abs() + r.abs();
            if x != 0.0 {
                let inv = 1.0 / x;
                p *= inv;
                q *= inv;
                r *= inv;
            }
        }
        let s = libm::sqrt(p * p + q * q + r * r).copysign(p);
        if s == 0.0 {
            continue;
        }
        if k == m {
            if l != m {
                a[k][k - 1] = -a[k][k - 1];
            }
        } else {
            a[k][k - 1] = -s * x;
        }
        p += s;
        let is = 1.0 / s;
        x = p * is;
        let y = q * is;
        let z = r * is;
        let ip = 1.0 / p;
        q *= ip;
        r *= ip;
        for j in k..=n {
            let mut pp = a[k][j] + q * a[k + 1][j];
            if k != n - 1 {
                pp += r * a[k + 2][j];
                a[k + 2][j] -= pp * z;
            }
            a[k + 1][j] -= pp * y;
            a[k][j] -= pp * x;
        }
        let mmin = if n < k + 3 { n } else { k + 3 };
        for row in a.iter_mut().take(mmin + 1).skip(l) {
            let mut pp = x * row[k] + y * row[k + 1];
            if k != n - 1 {
                pp += z * row[k + 2];
                row[k + 2] -= pp * r;
            }
            row[k + 1] -= pp * q;
            row[k] -= pp;
        }
    }
}

/// `a⁻¹` by Gauss–Jordan elimination with partial pivoting; `None` if the smallest pivot is
/// below `singular` times the largest (or not finite).
pub fn inverse<const N: usize>(mut a: [[f64; N]; N], singular: f64) -> Option<[[f64; N]; N]> {
    let mut inv = [[0.0; N]; N];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for col in 0..N {
        let mut piv = col;
        for i in col + 1..N {
            if a[i][col].abs() > a[piv][col].abs() {
                piv = i;
            }
        }
        a.swap(piv, col);
        inv.swap(piv, col);
        let d = a[col][col];
        if !(d != 0.0 && d.is_finite()) {
            return None;
        }
        lo = lo.min(d.abs());
        hi = hi.max(d.abs());
        let r = 1.0 / d;
        for j in 0..N {
            a[col][j] *= r;
            inv[col][j] *= r;
        }
        for i in 0..N {
            if i != col {
                let f = a[i][col];
                if f != 0.0 {
                    for j in 0..N {
                        a[i][j] -= f * a[col][j];
                        inv[i][j] -= f * inv[col][j];
                    }
                }
            }
        }
    }
    (lo > singular * hi).then_some(inv)
}

/// Reduction to upper Hessenberg form by stabilised elementary similarity transformations
/// (row and column interchanges for pivoting); the entries below the subdiagonal are zeroed.
pub(crate) fn elmhes<const N: usize>(a: &mut [[f64; N]; N]) {
    for m in 1..N.saturating_sub(1) {
        let mut x: f64 = 0.0;
        let mut i = m;
        for (j, row) in a.iter().enumerate().skip(m) {
            if row[m - 1].abs() > x.abs() {
                x = row[m - 1];
                i = j;
            }
        }
        if i != m {
            a.swap(i, m);
            for row in a.iter_mut() {
                row.swap(i, m);
            }
        }
        if x != 0.0 {
            for i in m + 1..N {
                let mut y = a[i][m - 1];
                if y != 0.0 {
                    y /= x;
                    a[i][m - 1] = 0.0;
                    for j in m..N {
                        a[i][j] -= y * a[m][j];
                    }
                    for row in a.iter_mut() {
                        row[m] += y * row[i];
                    }
                }
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use nalgebra::SMatrix;
    use std::vec::Vec;

    /// A seeded generator of values in [−1, 1) (also for the quartic path's tests).
    pub(crate) fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// Sorted by real part, then imaginary part.
    pub(crate) fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
        v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        v
    }

    fn check_jacobi<const N: usize>(seed: &mut u64) {
        let a = random_symmetric::<N>(seed);
        let (d, v) = jacobi(a, true, f64::EPSILON, 50).unwrap();
        let (d2, _) = jacobi(a, false, f64::EPSILON, 50).unwrap();
        assert_eq!(d, d2, "values do not depend on computing the vectors");
        // V orthonormal and Vᵀ A V = diag(d): d are the eigenvalues.
        let m = SMatrix::<f64, N, N>::from_fn(|i, j| a[i][j]);
        let scale = m.norm();
        let vm = SMatrix::<f64, N, N>::from_fn(|i, j| v[i][j]);
        let id = vm.transpose() * vm;
        let r = vm.transpose() * m * vm;
        for i in 0..N {
            for j in 0..N {
                assert!((id[(i, j)] - if i == j { 1.0 } else { 0.0 }).abs() <= 1e-14);
            }
            assert!((r[(i, i)] - d[i]).abs() <= 1e-13 * scale);
            for j in 0..N {
                if i != j {
                    assert!(r[(i, j)].abs() <= 1e-13 * scale);
                }
            }
        }
    }

    #[test]
    fn jacobi_matches_nalgebra_and_vectors_diagonalise() {
        let mut seed = 7;
        for _ in 0..200 {
            // 4 × 4 has its own unrolled code.
            check_jacobi::<4>(&mut seed);
            check_jacobi::<5>(&mut seed);
            check_jacobi::<2>(&mut seed);
            check_jacobi::<7>(&mut seed);
        }
    }

    #[test]
    fn jacobi_scales_with_its_matrix() {
        // Independent reference: the eigenvalues of `σA` are `σ` times those of `A`, so a
        // matrix scaled far from 1 (where the squares of its entries leave the normal range:
        // before `normalise`, 1e±160 gave wrong values) gives the same
        // values scaled.
        let mut seed = 11;
        for _ in 0..50 {
            let a = random_symmetric::<4>(&mut seed);
            let b = random_symmetric::<3>(&mut seed);
            let mut want4 = jacobi(a, false, f64::EPSILON, 60).unwrap().0;
            let mut want3 = jacobi(b, false, f64::EPSILON, 60).unwrap().0;
            want4.sort_by(f64::total_cmp);
            want3.sort_by(f64::total_cmp);
            for sigma in [1e-140, 1e140, 1e-160, 1e160, 1e-300, 1e300] {
                let sa = a.map(|row| row.map(|x| x * sigma));
                let sb = b.map(|row| row.map(|x| x * sigma));
                let mut got4 = jacobi(sa, false, f64::EPSILON, 60).unwrap().0;
                let mut got3 = jacobi(sb, false, f64::EPSILON, 60).unwrap().0;
                got4.sort_by(f64::total_cmp);
                got3.sort_by(f64::total_cmp);
                let close = |g: &[f64], w: &[f64]| {
                    let scale = w.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                    g.iter()
                        .zip(w)
                        .all(|(g, w)| (g / sigma - w).abs() <= 1e-13 * scale)
                };
                assert!(close(&got4, &want4), "{sigma}: {got4:?} {want4:?}");
                assert!(close(&got3, &want3), "{sigma}: {got3:?} {want3:?}");
            }
        }
    }

    fn random_symmetric<const N: usize>(seed: &mut u64) -> [[f64; N]; N] {
        let mut a = [[0.0; N]; N];
        for i in 0..N {
            for j in 0..=i {
                let x = lcg(seed) * libm::pow(10.0, lcg(seed) * 2.0);
                a[i][j] = x;
                a[j][i] = x;
            }
        }
        a
    }

    #[test]
    fn jacobi_values_in_lockstep_are_jacobi_bit_for_bit() {
        // The reference is `jacobi` on each matrix alone (itself checked above against the
        // diagonalisation it produces); a diagonal matrix leaves the lockstep after one sweep.
        let mut seed = 3;
        for _ in 0..100 {
            let mut a: [[[f64; 4]; 4]; 3] = core::array::from_fn(|_| random_symmetric(&mut seed));
            a[2] = [
                [2.0, 0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, 5.0, 0.0],
                [0.0; 4],
            ];
            let got = jacobi_values(a, f64::EPSILON, 50);
            for (g, m) in got.iter().zip(a) {
                assert_eq!(*g, Some(jacobi(m, false, f64::EPSILON, 50).unwrap().0));
            }
            let b: [[[f64; 5]; 5]; 2] = core::array::from_fn(|_| random_symmetric(&mut seed));
            let got = jacobi_values(b, f64::EPSILON, 50);
            for (g, m) in got.iter().zip(b) {
                assert_eq!(*g, Some(jacobi(m, false, f64::EPSILON, 50).unwrap().0));
            }
        }
        // One sweep is not enough for a full matrix, but is for a diagonal one.
        let full = random_symmetric::<4>(&mut seed);
        let diag = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 2.0, 0.0, 0.0],
            [0.0, 0.0, 3.0, 0.0],
            [0.0, 0.0, 0.0, 4.0],
        ];
        assert_eq!(jacobi(full, false, f64::EPSILON, 1), None);
        assert_eq!(
            jacobi_values([full, diag], f64::EPSILON, 1),
            [None, Some([1.0, 2.0, 3.0, 4.0])]
        );
    }

    #[test]
    fn inverse_inverts() {
        let a = [[4.0, 1.0, 0.5], [2.0, 0.1, 3.0], [0.3, 5.0, 1.0]];
        let inv = inverse(a, 1e-12).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                let v: f64 = (0..3).map(|k| a[i][k] * inv[k][j]).sum();
                assert!((v - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
        assert!(inverse([[1.0, 2.0], [2.0, 4.0]], 1e-12).is_none());
    }

    #[test]
    fn hessenberg_qr_matches_nalgebra() {
        let mut seed = 11;
        for _ in 0..300 {
            let mut a = [[0.0; 4]; 4];
            for row in a.iter_mut() {
                for x in row.iter_mut() {
                    *x = lcg(&mut seed);
                }
            }
            let got = sorted(hessenberg_qr(a, 200).unwrap().to_vec());
            let m = SMatrix::<f64, 4, 4>::from_fn(|i, j| a[i][j]);
            let want = sorted(m.complex_eigenvalues().iter().copied().collect());
            for (g, w) in got.iter().zip(&want) {
                assert!(
                    libm::hypot((g - w).re, (g - w).im) <= 1e-10,
                    "{got:?} vs {want:?}"
                );
            }
        }
        // Sizes 1, 2, 3 and 6, and a matrix that is already triangular.
        let tri = [[1.0, 2.0, 3.0], [0.0, 4.0, 5.0], [0.0, 0.0, 6.0]];
        let e = sorted(hessenberg_qr(tri, 100).unwrap().to_vec());
        assert_eq!(e.iter().map(|z| z.re).collect::<Vec<_>>(), [1.0, 4.0, 6.0]);
        assert_eq!(
            hessenberg_qr([[3.0]], 10).unwrap()[0],
            Complex::new(3.0, 0.0)
        );
        let rot = sorted(
            hessenberg_qr([[0.0, -1.0], [1.0, 0.0]], 10)
                .unwrap()
                .to_vec(),
        );
        assert_eq!(rot, [Complex::new(0.0, -1.0), Complex::new(0.0, 1.0)]);
        let mut b = [[0.0; 6]; 6];
        for row in b.iter_mut() {
            for x in row.iter_mut() {
                *x = lcg(&mut seed);
            }
        }
        let got = sorted(hessenberg_qr(b, 200).unwrap().to_vec());
        let want = sorted(
            SMatrix::<f64, 6, 6>::from_fn(|i, j| b[i][j])
                .complex_eigenvalues()
                .iter()
                .copied()
                .collect(),
        );
        for (g, w) in got.iter().zip(&want) {
            assert!(libm::hypot((g - w).re, (g - w).im) <= 1e-10);
        }
        assert!(hessenberg_qr([[f64::NAN, 0.0], [0.0, 1.0]], 10).is_none());
    }
}
