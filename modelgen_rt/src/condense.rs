//! Exact condensation of the rigid coordinates.
//!
//! When `K = diag(0_r, K_f)` with `K_f` symmetric positive definite (the fictitious-joints
//! model and the assumed modes: `K_f` diagonal; the polynomial superelements: a full block per
//! link; in every case the real joints carry no stiffness), a pencil `det(E λ + K') = 0` whose
//! stiffness `K'` is `K` restricted to the same rows and columns has, with `R`, `C` the rigid
//! rows and columns (`|R| = |C| = p ≤` [`MAX_RIGID`]) and `f` the flexible ones,
//!
//! `det(E λ + K') = λ^p det(E_RC) det(λ G + K_f)`, `G = E_ff − E_fC E_RC⁻¹ E_Rf`,
//!
//! so its roots are `p` at `λ = 0` and `λ = −1/μ` for the eigenvalues `μ` of the `NF × NF`
//! matrix `A = W G Wᵀ`, `W K_f Wᵀ = I` ([`Scaling`]: `K_f^{-1/2}` for a diagonal `K_f`, the
//! inverse Cholesky factor otherwise), symmetric when `E` is. For the free modes (`E = M`)
//! `μ = 1/ω²` and the orthonormal eigenvectors `ψ` of `A` give the mass-normalised shapes
//! `φ_f = Wᵀ ψ / √μ`, `φ_r = −M_rr⁻¹ M_rf φ_f` (`φᵀ M φ = φ_fᵀ G φ_f = 1`); the rigid
//! modes are `(L⁻ᵀ, 0)` with `M_rr = L Lᵀ` (M-orthogonal to the others since `(Mφ)_r = 0`).
//! No Cholesky factorisation of M, no `N × N` eigenproblem.

use nalgebra::{SMatrix, SVector};

use crate::small::{jacobi, jacobi_values};

/// Which coordinates carry stiffness, as the generator knows it: `K` is zero on the rows and
/// columns of `rigid`; on `flexible` it is diagonal (the fictitious joints, the assumed modes)
/// or any symmetric positive definite block (the polynomial superelements), see [`Scaling`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Structure<'a, const NF: usize> {
    /// Coordinates without stiffness (the real joints of the fictitious-joints model).
    pub rigid: &'a [usize],
    /// Coordinates with stiffness, in order.
    pub flexible: &'a [usize; NF],
}

/// `W` with `W K_f Wᵀ = I` on the flexible coordinates: `K_f^{-1/2}` when `K_f` is diagonal,
/// else `L⁻¹` for the Cholesky factor `K_f = L Lᵀ` (lower triangular). The condensed
/// problems are `A = W G Wᵀ` and the free-mode shapes `φ_f = Wᵀ ψ / √μ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scaling<const NF: usize> {
    /// `K_f^{-1/2}`, one entry per flexible coordinate.
    Diagonal([f64; NF]),
    /// `L⁻¹`, row-major, zero above the diagonal.
    Lower([[f64; NF]; NF]),
}

impl<const NF: usize> Scaling<NF> {
    /// `W G Wᵀ`.
    #[inline]
    pub fn apply(&self, g: &[[f64; NF]; NF]) -> [[f64; NF]; NF] {
        let mut out = [[0.0; NF]; NF];
        match self {
            Scaling::Diagonal(d) => {
                for (i, row) in out.iter_mut().enumerate() {
                    for (l, v) in row.iter_mut().enumerate() {
                        *v = d[i] * g[i][l] * d[l];
                    }
                }
            }
            Scaling::Lower(w) => {
                // T = W G, then W G Wᵀ = T Wᵀ (W lower triangular: the sums stop at the diagonal).
                let mut t = [[0.0; NF]; NF];
                for (i, row) in t.iter_mut().enumerate() {
                    for (l, v) in row.iter_mut().enumerate() {
                        *v = (0..=i).map(|k| w[i][k] * g[k][l]).sum();
                    }
                }
                for (i, row) in out.iter_mut().enumerate() {
                    for (l, v) in row.iter_mut().enumerate() {
                        *v = (0..=l).map(|k| t[i][k] * w[l][k]).sum();
                    }
                }
            }
        }
        out
    }

    /// `(Wᵀ ψ)_k` for the column `o` of `v` (`ψ`).
    #[inline]
    pub fn back(&self, v: &[[f64; NF]; NF], o: usize, k: usize) -> f64 {
        match self {
            Scaling::Diagonal(d) => d[k] * v[k][o],
            Scaling::Lower(w) => (k..NF).map(|i| w[i][k] * v[i][o]).sum(),
        }
    }
}

/// Smallest Cholesky pivot of a non-diagonal `K_f`, relative to its diagonal entry, that
/// [`scaling`] accepts.
pub const STIFFNESS_PIVOT: f64 = 1e-12;

/// `W` of [`Scaling`] if `k` has the structure `s` — every entry on a rigid row or column
/// exactly zero, the flexible block exactly symmetric and positive definite (diagonal, or with
/// Cholesky pivots above [`STIFFNESS_PIVOT`] of their diagonal entries), finite — and every
/// entry of `m` is finite; at most [`MAX_RIGID`] rigid coordinates.
pub fn scaling<const N: usize, const NF: usize>(
    m: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, N, N>,
    s: &Structure<'_, NF>,
) -> Option<Scaling<NF>> {
    // (A sum is finite only if every term is: one pass, no branch per entry; the columns
    // added together first, so that the chain of additions is N + N long rather than N².)
    if s.rigid.len() + NF != N || s.rigid.len() > MAX_RIGID || !m.column_sum().sum().is_finite() {
        return None;
    }
    let mut flexible = [false; N];
    for &f in s.flexible {
        if f >= N || flexible[f] {
            return None;
        }
        flexible[f] = true;
    }
    // Every entry on a rigid row or column is zero: the sum of their absolute values is; and
    // the flexible block's off-diagonal part.
    let (mut rigid_part, mut off) = (0.0, 0.0);
    for j in 0..N {
        for i in 0..N {
            let x = k[(i, j)].abs();
            if !(flexible[i] && flexible[j]) {
                rigid_part += x;
            } else if i != j {
                off += x;
            }
        }
    }
    if rigid_part != 0.0 {
        return None;
    }
    let kf = |a: usize, b: usize| k[(s.flexible[a], s.flexible[b])];
    if off == 0.0 {
        let mut dinv = [0.0; NF];
        for (i, d) in dinv.iter_mut().enumerate() {
            let x = kf(i, i);
            if !(x > 0.0 && x.is_finite()) {
                return None;
            }
            *d = 1.0 / libm::sqrt(x);
        }
        return Some(Scaling::Diagonal(dinv));
    }
    // Cholesky K_f = L Lᵀ, then W = L⁻¹ (forward substitution on the identity).
    let mut l = [[0.0; NF]; NF];
    for i in 0..NF {
        for j in 0..=i {
            if kf(i, j) != kf(j, i) {
                return None;
            }
            let sum = kf(i, j) - (0..j).map(|q| l[i][q] * l[j][q]).sum::<f64>();
            if i == j {
                if !(sum > STIFFNESS_PIVOT * kf(i, i) && sum.is_finite()) {
                    return None;
                }
                l[i][i] = libm::sqrt(sum);
            } else {
                l[i][j] = sum / l[j][j];
            }
        }
    }
    let mut w = [[0.0; NF]; NF];
    for i in 0..NF {
        w[i][i] = 1.0 / l[i][i];
        for j in 0..i {
            let sum: f64 = (j..i).map(|q| l[i][q] * w[q][j]).sum();
            w[i][j] = -sum * w[i][i];
        }
    }
    Some(Scaling::Lower(w))
}

/// The most rigid coordinates a condensed problem keeps (the real joints of a chain of up
/// to three links; [`block_inverse`] has a closed form for each size).
pub const MAX_RIGID: usize = 3;

/// Up to [`MAX_RIGID`] rigid coordinates left in a problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rigid {
    /// The coordinates, the first `len` meaningful.
    pub idx: [usize; MAX_RIGID],
    /// How many.
    pub len: usize,
}

impl Rigid {
    /// The coordinates of `all` except `drop` (at most the first [`MAX_RIGID`] kept).
    pub fn without(all: &[usize], drop: [Option<usize>; 2]) -> Rigid {
        let mut r = Rigid {
            idx: [0; MAX_RIGID],
            len: 0,
        };
        for &i in all {
            if Some(i) != drop[0] && Some(i) != drop[1] && r.len < MAX_RIGID {
                r.idx[r.len] = i;
                r.len += 1;
            }
        }
        r
    }

    /// The coordinates.
    pub fn as_slice(&self) -> &[usize] {
        &self.idx[..self.len]
    }
}

/// A `MAX_RIGID × MAX_RIGID` block, zero-padded beyond its size.
pub type Block = [[f64; MAX_RIGID]; MAX_RIGID];

/// `E_RC⁻¹` (`p ≤` [`MAX_RIGID`]; zero-padded to [`Block`]); `None` if it is singular
/// relative to `singular`: for `p = 1` the pivot against the largest entry of its rows and
/// columns, for `p ≥ 2` the determinant against the sum of the moduli of its terms (the
/// products of the Leibniz formula), by the adjugate.
pub fn block_inverse(
    e: &impl Fn(usize, usize) -> f64,
    r: &Rigid,
    c: &Rigid,
    flex: &[usize],
    singular: f64,
) -> Option<Block> {
    let mut out = [[0.0; MAX_RIGID]; MAX_RIGID];
    match r.len {
        0 => {}
        1 => {
            let (r0, c0) = (r.idx[0], c.idx[0]);
            let piv = e(r0, c0);
            let scale = flex
                .iter()
                .fold(piv.abs(), |a, &f| a.max(e(r0, f).abs()).max(e(f, c0).abs()));
            if !(piv.abs() > singular * scale) {
                return None;
            }
            out[0][0] = 1.0 / piv;
        }
        2 => {
            let (a, b) = (e(r.idx[0], c.idx[0]), e(r.idx[0], c.idx[1]));
            let (cc, d) = (e(r.idx[1], c.idx[0]), e(r.idx[1], c.idx[1]));
            let det = a * d - b * cc;
            let size = (a * d).abs() + (b * cc).abs();
            if !(det.abs() > singular * size) {
                return None;
            }
            let inv = 1.0 / det;
            out[0] = [d * inv, -b * inv, 0.0];
            out[1] = [-cc * inv, a * inv, 0.0];
        }
        _ => {
            let x: [[f64; 3]; 3] =
                core::array::from_fn(|i| core::array::from_fn(|l| e(r.idx[i], c.idx[l])));
            // Cofactors of the first row, the determinant by its expansion, and the six
            // Leibniz terms' moduli.
            let cof = |i: usize, l: usize| {
                let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
                let (l1, l2) = ((l + 1) % 3, (l + 2) % 3);
                x[i1][l1] * x[i2][l2] - x[i1][l2] * x[i2][l1]
            };
            let det = x[0][0] * cof(0, 0) + x[0][1] * cof(0, 1) + x[0][2] * cof(0, 2);
            let size: f64 = (0..3)
                .map(|l| {
                    let (l1, l2) = ((l + 1) % 3, (l + 2) % 3);
                    (x[0][l] * x[1][l1] * x[2][l2]).abs() + (x[0][l] * x[1][l2] * x[2][l1]).abs()
                })
                .sum();
            if !(det.abs() > singular * size) {
                return None;
            }
            let inv = 1.0 / det;
            // (E_RC⁻¹)[l][i] = cofactor(i, l) / det.
            for (l, row) in out.iter_mut().enumerate() {
                for (i, v) in row.iter_mut().enumerate() {
                    *v = cof(i, l) * inv;
                }
            }
        }
    }
    Some(out)
}

/// `A = W (E_ff − E_fC E_RC⁻¹ E_Rf) Wᵀ` for the entries `e(row, column)` of the reduced
/// pencil (`W` of [`Scaling`], `K_f^{-1/2}` for a diagonal `K_f`); `None` if `E_RC` is
/// singular.
#[inline]
pub fn condensed_matrix<const NF: usize>(
    e: &impl Fn(usize, usize) -> f64,
    r: &Rigid,
    c: &Rigid,
    flex: &[usize; NF],
    w: &Scaling<NF>,
    singular: f64,
) -> Option<[[f64; NF]; NF]> {
    condensed_with_inverse(e, r, c, flex, w, singular).map(|(a, _)| a)
}

/// [`condensed_matrix`] and the `E_RC⁻¹` it used ([`block_inverse`]).
#[inline]
fn condensed_with_inverse<const NF: usize>(
    e: &impl Fn(usize, usize) -> f64,
    r: &Rigid,
    c: &Rigid,
    flex: &[usize; NF],
    w: &Scaling<NF>,
    singular: f64,
) -> Option<([[f64; NF]; NF], Block)> {
    let x = block_inverse(e, r, c, flex, singular)?;
    // The number of rigid rows as a constant, so that the loops over them unroll.
    let g = match r.len {
        0 => schur_complement::<NF, 0>(e, r, c, flex, &x),
        1 => schur_complement::<NF, 1>(e, r, c, flex, &x),
        2 => schur_complement::<NF, 2>(e, r, c, flex, &x),
        _ => schur_complement::<NF, MAX_RIGID>(e, r, c, flex, &x),
    };
    Some((w.apply(&g), x))
}

/// `G = E_ff − E_fC X E_Rf` for `X = E_RC⁻¹` of `P` rigid rows and columns.
#[inline(always)]
fn schur_complement<const NF: usize, const P: usize>(
    e: &impl Fn(usize, usize) -> f64,
    r: &Rigid,
    c: &Rigid,
    flex: &[usize; NF],
    x: &Block,
) -> [[f64; NF]; NF] {
    // Y = E_RC⁻¹ E_Rf (P × NF).
    let erf: [[f64; NF]; P] =
        core::array::from_fn(|a| core::array::from_fn(|l| e(r.idx[a], flex[l])));
    let y: [[f64; NF]; P] = core::array::from_fn(|a| {
        core::array::from_fn(|l| (0..P).map(|bb| x[a][bb] * erf[bb][l]).sum())
    });
    core::array::from_fn(|i| {
        let fi = flex[i];
        let efc: [f64; P] = core::array::from_fn(|a| e(fi, c.idx[a]));
        core::array::from_fn(|l| {
            let mut g = e(fi, flex[l]);
            for a in 0..P {
                g -= efc[a] * y[a][l];
            }
            g
        })
    })
}

/// Makes `a` exactly symmetric (the condensation of a symmetric `E` is, up to round-off).
pub fn symmetrise<const NF: usize>(a: &mut [[f64; NF]; NF]) {
    for i in 0..NF {
        for j in i + 1..NF {
            let v = 0.5 * (a[i][j] + a[j][i]);
            a[i][j] = v;
            a[j][i] = v;
        }
    }
}

/// Jacobi sweeps allowed (a 4 × 4 problem converges in 3–5).
pub const SWEEPS: usize = 60;

/// Eigenvalues `μ` of a colocated (symmetric positive definite) condensed problem; `None` if
/// Jacobi does not converge or `A` is not positive definite.
pub fn symmetric_mu<const NF: usize>(a: [[f64; NF]; NF], eps: f64) -> Option<[f64; NF]> {
    let [mu] = symmetric_mu_batch([a], eps);
    mu
}

/// [`symmetric_mu`] of `B` problems at once ([`jacobi_values`]: the same values bit for bit,
/// the independent problems' rotations overlapping).
pub fn symmetric_mu_batch<const NF: usize, const B: usize>(
    mut a: [[[f64; NF]; NF]; B],
    eps: f64,
) -> [Option<[f64; NF]>; B] {
    for m in a.iter_mut() {
        symmetrise(m);
    }
    jacobi_values(a, eps, SWEEPS).map(|mu| mu.filter(|mu| mu.iter().all(|&m| m > 0.0)))
}

/// The modes of `M q̈ + K q = 0`: `ω²` ascending (the rigid ones, exactly 0, first) and the
/// mass-normalised shapes, one per column (`Φᵀ M Φ = I`, `Φᵀ K Φ = diag ω²`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Modes<const N: usize> {
    /// `ω²`, rad²/s², ascending.
    pub omega2: SVector<f64, N>,
    /// Shapes, one per column, in the order of `omega2`.
    pub shapes: SMatrix<f64, N, N>,
    /// Number of rigid modes (the first columns).
    pub rigid: usize,
}

/// The modes by condensation; `None` if `(m, k)` lacks the structure `s`, `M_rr` is not
/// positive definite or Jacobi does not converge (`eps`: its relative threshold, e.g.
/// `f64::EPSILON`). The models without that structure (assumed modes, polynomial
/// superelements, flexible joints) have theirs by [`symmetric_modes`].
#[inline]
pub fn modes<const N: usize, const NF: usize>(
    m: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, N, N>,
    s: &Structure<'_, NF>,
    eps: f64,
) -> Option<Modes<N>> {
    let w = scaling(m, k, s)?;
    let r = Rigid::without(s.rigid, [None, None]);
    let e = |i: usize, l: usize| m[(i, l)];
    let (mut a, x) = condensed_with_inverse(&e, &r, &r, s.flexible, &w, 1e-11)?;
    symmetrise(&mut a);
    let (mu, v) = jacobi(a, true, eps, SWEEPS)?;
    if !mu.iter().all(|&x| x > 0.0) {
        return None;
    }
    // Flexible modes by ascending ω² = 1/μ: descending μ (insertion sort, NF is small).
    let mut order = [0usize; NF];
    for (i, o) in order.iter_mut().enumerate() {
        *o = i;
    }
    for i in 1..NF {
        let mut j = i;
        while j > 0 && mu[order[j - 1]] < mu[order[j]] {
            order.swap(j - 1, j);
            j -= 1;
        }
    }
    let p = r.len;
    let mut omega2 = SVector::<f64, N>::zeros();
    let mut shapes = SMatrix::<f64, N, N>::zeros();
    match p {
        1 => {
            let m00 = m[(r.idx[0], r.idx[0])];
            if !(m00 > 0.0) {
                return None;
            }
            shapes[(r.idx[0], 0)] = 1.0 / libm::sqrt(m00);
        }
        2 => {
            let (i0, i1) = (r.idx[0], r.idx[1]);
            let m00 = m[(i0, i0)];
            if !(m00 > 0.0) {
                return None;
            }
            let l00 = libm::sqrt(m00);
            let l10 = m[(i1, i0)] / l00;
            let d = m[(i1, i1)] - l10 * l10;
            if !(d > 0.0) {
                return None;
            }
            let l11 = libm::sqrt(d);
            shapes[(i0, 0)] = 1.0 / l00;
            shapes[(i0, 1)] = -l10 / (l00 * l11);
            shapes[(i1, 1)] = 1.0 / l11;
        }
        0 => {}
        _ => {
            // M_rr = L Lᵀ, the rigid modes the columns of L⁻ᵀ: column `a` is row `a` of
            // W = L⁻¹ (forward substitution on the identity).
            let mrr = |a: usize, b: usize| m[(r.idx[a], r.idx[b])];
            let mut l = [[0.0; MAX_RIGID]; MAX_RIGID];
            for i in 0..p {
                for j in 0..=i {
                    let sum = mrr(i, j) - (0..j).map(|q| l[i][q] * l[j][q]).sum::<f64>();
                    if i == j {
                        if !(sum > 0.0) {
                            return None;
                        }
                        l[i][i] = libm::sqrt(sum);
                    } else {
                        l[i][j] = sum / l[j][j];
                    }
                }
            }
            let mut w = [[0.0; MAX_RIGID]; MAX_RIGID];
            for a in 0..p {
                w[a][a] = 1.0 / l[a][a];
                for j in 0..a {
                    let sum: f64 = (j..a).map(|q| l[a][q] * w[q][j]).sum();
                    w[a][j] = -sum * w[a][a];
                }
                for (j, &v) in w[a].iter().enumerate().take(a + 1) {
                    shapes[(r.idx[j], a)] = v;
                }
            }
        }
    }
    for (col, &o) in order.iter().enumerate() {
        let c = p + col;
        let wo = 1.0 / libm::sqrt(mu[o]);
        omega2[c] = 1.0 / mu[o];
        for (i, &f) in s.flexible.iter().enumerate() {
            shapes[(f, c)] = w.back(&v, o, i) * wo;
        }
        // φ_r = −M_rr⁻¹ M_rf φ_f.
        let mut mrf = [0.0; MAX_RIGID];
        for (a, t) in mrf.iter_mut().enumerate().take(p) {
            *t = s
                .flexible
                .iter()
                .map(|&f| m[(r.idx[a], f)] * shapes[(f, c)])
                .sum();
        }
        for a in 0..p {
            shapes[(r.idx[a], c)] = -(0..p).map(|bb| x[a][bb] * mrf[bb]).sum::<f64>();
        }
    }
    Some(Modes {
        omega2,
        shapes,
        rigid: p,
    })
}

/// Relative size below which an `ω²` of [`symmetric_modes`] counts as a rigid mode (set to 0):
/// `|ω²| ≤ RIGID_RATIO · max ω²`.
pub const RIGID_RATIO: f64 = 1e-9;

/// The modes of `M q̈ + K q = 0` for any symmetric `K ≥ 0` and `M > 0` (every technique:
/// the assumed-modes and polynomial models, whose `K` is not diagonal, included): with
/// `M = L Lᵀ` (Cholesky), the symmetric `A = L⁻¹ K L⁻ᵀ` has eigenvalues `ω²` and
/// orthonormal eigenvectors `V` (cyclic Jacobi, `eps` its relative threshold, e.g.
/// `f64::EPSILON`), and `Φ = L⁻ᵀ V` is mass-normalised. The `ω²` below
/// [`RIGID_RATIO`] times the largest are the rigid modes (set to exactly 0, listed first).
/// `None` if `M` is not positive definite, an entry is not finite, Jacobi does not converge
/// or `K` has a clearly negative eigenvalue. Where the structure of [`modes`] applies, that
/// function gives the same modes for less work.
pub fn symmetric_modes<const N: usize>(
    m: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, N, N>,
    eps: f64,
) -> Option<Modes<N>> {
    if !(m.iter().sum::<f64>() + k.iter().sum::<f64>()).is_finite() {
        return None;
    }
    let l = m.cholesky()?.unpack();
    // A = L⁻¹ K L⁻ᵀ: X = L⁻¹ K, then A = (L⁻¹ Xᵀ)ᵀ = L⁻¹ K L⁻ᵀ (K symmetric).
    let x = l.solve_lower_triangular(k)?;
    let a = l.solve_lower_triangular(&x.transpose())?;
    let mut arr = [[0.0; N]; N];
    for (i, row) in arr.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = 0.5 * (a[(i, j)] + a[(j, i)]);
        }
    }
    let (w2, v) = jacobi(arr, true, eps, SWEEPS)?;
    let mut order = [0usize; N];
    for (i, o) in order.iter_mut().enumerate() {
        *o = i;
    }
    for i in 1..N {
        let mut j = i;
        while j > 0 && w2[order[j - 1]] > w2[order[j]] {
            order.swap(j - 1, j);
            j -= 1;
        }
    }
    let largest = w2.iter().fold(0.0f64, |a, &b| a.max(libm::fabs(b)));
    let mut omega2 = SVector::<f64, N>::zeros();
    let mut vs = SMatrix::<f64, N, N>::zeros();
    let mut rigid = 0;
    for (c, &o) in order.iter().enumerate() {
        let w = w2[o];
        if libm::fabs(w) <= RIGID_RATIO * largest {
            rigid += 1;
        } else if w < 0.0 {
            return None;
        } else {
            omega2[c] = w;
        }
        for r in 0..N {
            vs[(r, c)] = v[r][o];
        }
    }
    let shapes = l.transpose().solve_upper_triangular(&vs)?;
    Some(Modes {
        omega2,
        shapes,
        rigid,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symmetric_modes_of_two_chains() {
        // Closed form: M = diag(1, 2), K = k [[1, −1], [−1, 1]] (two masses, one spring):
        // a rigid mode and ω² = k (1/m1 + 1/m2) = 1.5 k.
        let k = 3.0;
        let m = SMatrix::<f64, 2, 2>::new(1.0, 0.0, 0.0, 2.0);
        let kk = SMatrix::<f64, 2, 2>::new(k, -k, -k, k);
        let md = symmetric_modes(&m, &kk, f64::EPSILON).unwrap();
        assert_eq!((md.rigid, md.omega2[0]), (1, 0.0));
        assert!((md.omega2[1] - 1.5 * k).abs() < 1e-13 * k);
        // Mass-normalised and diagonalising: Φᵀ M Φ = I, Φᵀ K Φ = diag ω².
        let p = md.shapes;
        assert!((p.transpose() * m * p - SMatrix::<f64, 2, 2>::identity()).amax() < 1e-14);
        let kd = p.transpose() * kk * p;
        assert!((kd - SMatrix::from_diagonal(&md.omega2)).amax() < 1e-12 * k);
        // A non-diagonal K without rigid mode: M = I, K = [[2, −1], [−1, 2]] has ω² = 1, 3.
        let id = SMatrix::<f64, 2, 2>::identity();
        let k2 = SMatrix::<f64, 2, 2>::new(2.0, -1.0, -1.0, 2.0);
        let md = symmetric_modes(&id, &k2, f64::EPSILON).unwrap();
        assert_eq!(md.rigid, 0);
        assert!((md.omega2[0] - 1.0).abs() < 1e-14 && (md.omega2[1] - 3.0).abs() < 1e-14);
        // Not definite: refused.
        assert!(symmetric_modes(&-id, &k2, f64::EPSILON).is_none());
        assert!(symmetric_modes(&id, &-k2, f64::EPSILON).is_none());
    }

    #[test]
    fn modes_diagonalise_the_pencil() {
        // A 4-coordinate chain: two rigid coordinates (0, 2), two springs (1, 3).
        let m = SMatrix::<f64, 4, 4>::new(
            5.0, 1.0, 0.5, 0.2, 1.0, 3.0, 0.3, 0.1, 0.5, 0.3, 2.0, 0.4, 0.2, 0.1, 0.4, 1.0,
        );
        let mut k = SMatrix::<f64, 4, 4>::zeros();
        k[(1, 1)] = 40.0;
        k[(3, 3)] = 9.0;
        let s = Structure {
            rigid: &[0, 2],
            flexible: &[1, 3],
        };
        let md = modes(&m, &k, &s, f64::EPSILON).unwrap();
        assert_eq!(md.rigid, 2);
        assert_eq!((md.omega2[0], md.omega2[1]), (0.0, 0.0));
        assert!(md.omega2[2] < md.omega2[3]);
        let phi = md.shapes;
        let gram = phi.transpose() * m * phi;
        let kk = phi.transpose() * k * phi;
        for i in 0..4 {
            for j in 0..4 {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((gram[(i, j)] - want).abs() < 1e-13, "{gram}");
                let want = if i == j { md.omega2[i] } else { 0.0 };
                assert!((kk[(i, j)] - want).abs() < 1e-12 * md.omega2[3], "{kk}");
            }
        }
        // Not the structure: a stiffness on a rigid coordinate, or a non-positive spring.
        let mut k2 = k;
        k2[(0, 0)] = 1.0;
        assert!(modes(&m, &k2, &s, f64::EPSILON).is_none());
        k2 = k;
        k2[(3, 3)] = 0.0;
        assert!(modes(&m, &k2, &s, f64::EPSILON).is_none());
    }

    #[test]
    fn a_full_flexible_block_condenses_with_its_cholesky_factor() {
        // Two rigid coordinates (0, 2) and a full 3 × 3 stiffness on (1, 3, 4), as a
        // polynomial superelement has. Independent reference: `symmetric_modes` (Cholesky of
        // M and Jacobi on the whole 5 × 5 problem).
        let m = SMatrix::<f64, 5, 5>::from_fn(|i, j| {
            if i == j {
                6.0 - i as f64
            } else {
                0.3 / (1.0 + (i + j) as f64)
            }
        });
        let mut k = SMatrix::<f64, 5, 5>::zeros();
        let f = [1usize, 3, 4];
        let kf = [[40.0, -12.0, 3.0], [-12.0, 25.0, -6.0], [3.0, -6.0, 9.0]];
        for a in 0..3 {
            for b in 0..3 {
                k[(f[a], f[b])] = kf[a][b];
            }
        }
        let s = Structure {
            rigid: &[0, 2],
            flexible: &f,
        };
        assert!(matches!(scaling(&m, &k, &s), Some(Scaling::Lower(_))));
        let md = modes(&m, &k, &s, f64::EPSILON).unwrap();
        let reference = symmetric_modes(&m, &k, f64::EPSILON).unwrap();
        assert_eq!((md.rigid, reference.rigid), (2, 2));
        for i in 2..5 {
            let (a, b) = (md.omega2[i], reference.omega2[i]);
            assert!((a - b).abs() < 1e-12 * b, "ω² {a} vs {b}");
        }
        let phi = md.shapes;
        let gram = phi.transpose() * m * phi;
        let kk = phi.transpose() * k * phi;
        for i in 0..5 {
            for j in 0..5 {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((gram[(i, j)] - want).abs() < 1e-13, "{gram}");
                let want = if i == j { md.omega2[i] } else { 0.0 };
                assert!((kk[(i, j)] - want).abs() < 1e-12 * md.omega2[4], "{kk}");
            }
        }
        // Not the structure: an asymmetric block, an indefinite one, a stiffness on a rigid
        // coordinate.
        let mut k2 = k;
        k2[(1, 3)] += 1e-9;
        assert!(scaling(&m, &k2, &s).is_none());
        k2 = k;
        k2[(4, 4)] = -9.0;
        assert!(scaling(&m, &k2, &s).is_none());
        k2 = k;
        k2[(0, 1)] = 1.0;
        k2[(1, 0)] = 1.0;
        assert!(scaling(&m, &k2, &s).is_none());
    }

    #[test]
    fn block_inverse_of_three_rigid_coordinates() {
        // Independent reference: nalgebra's LU inverse of the same 3 × 3 block, E_RC with
        // R = (4, 0, 2), C = (2, 4, 0) of a non-symmetric 5 × 5 E.
        let e5 = SMatrix::<f64, 5, 5>::from_fn(|i, j| {
            if i == j {
                3.0 + i as f64
            } else {
                0.7 / (1.0 + i as f64 + 2.0 * j as f64) - 0.2 * (i as f64 - j as f64)
            }
        });
        let e = |i: usize, l: usize| e5[(i, l)];
        let r = Rigid::without(&[4, 0, 2], [None, None]);
        let c = Rigid::without(&[2, 4, 0], [None, None]);
        assert_eq!((r.len, c.len), (3, 3));
        let x = block_inverse(&e, &r, &c, &[1, 3], 1e-11).unwrap();
        let block = SMatrix::<f64, 3, 3>::from_fn(|a, b| e(r.idx[a], c.idx[b]));
        let want = block.try_inverse().unwrap();
        for a in 0..3 {
            for b in 0..3 {
                let d = (x[a][b] - want[(a, b)]).abs();
                assert!(
                    d < 1e-14 * want.amax(),
                    "{a},{b}: {} vs {}",
                    x[a][b],
                    want[(a, b)]
                );
            }
        }
        // Singular (a row the sum of the other two, to round-off): refused.
        let mut s5 = e5;
        for l in 0..5 {
            s5[(2, l)] = s5[(4, l)] + s5[(0, l)];
        }
        let es = |i: usize, l: usize| s5[(i, l)];
        assert!(block_inverse(&es, &r, &c, &[1, 3], 1e-11).is_none());
        // Two coordinates left: the 2 × 2 closed form, zero-padded.
        let r2 = Rigid::without(&[4, 0, 2], [Some(0), None]);
        let c2 = Rigid::without(&[2, 4, 0], [Some(0), None]);
        let x2 = block_inverse(&e, &r2, &c2, &[1, 3], 1e-11).unwrap();
        let want2 = SMatrix::<f64, 2, 2>::from_fn(|a, b| e(r2.idx[a], c2.idx[b]))
            .try_inverse()
            .unwrap();
        for a in 0..3 {
            for b in 0..3 {
                let w = if a < 2 && b < 2 { want2[(a, b)] } else { 0.0 };
                assert!((x2[a][b] - w).abs() < 1e-14 * want2.amax());
            }
        }
    }

    #[test]
    fn modes_of_three_rigid_coordinates() {
        // A 7-coordinate chain: three rigid coordinates (0, 3, 5) and a full 4 × 4 stiffness
        // on (1, 2, 4, 6). Independent reference: nalgebra's Cholesky M = L Lᵀ and its
        // SymmetricEigen of L⁻¹ K L⁻ᵀ on the whole 7 × 7 problem.
        let m = SMatrix::<f64, 7, 7>::from_fn(|i, j| {
            if i == j {
                4.0 + 0.5 * i as f64
            } else {
                0.6 / (1.0 + (i + j) as f64) + 0.1 * ((i * j) % 3) as f64
            }
        });
        let f = [1usize, 2, 4, 6];
        let kf = [
            [50.0, -10.0, 2.0, 0.5],
            [-10.0, 30.0, -5.0, 1.0],
            [2.0, -5.0, 20.0, -4.0],
            [0.5, 1.0, -4.0, 9.0],
        ];
        let mut k = SMatrix::<f64, 7, 7>::zeros();
        for a in 0..4 {
            for b in 0..4 {
                k[(f[a], f[b])] = kf[a][b];
            }
        }
        let s = Structure {
            rigid: &[0, 3, 5],
            flexible: &f,
        };
        let md = modes(&m, &k, &s, f64::EPSILON).unwrap();
        assert_eq!(md.rigid, 3);
        let l = m.cholesky().unwrap().unpack();
        let x = l.solve_lower_triangular(&k).unwrap();
        let a = l.solve_lower_triangular(&x.transpose()).unwrap();
        let a = (a + a.transpose()) * 0.5;
        let mut want: std::vec::Vec<f64> =
            a.symmetric_eigen().eigenvalues.iter().copied().collect();
        want.sort_by(f64::total_cmp);
        let top = want[6];
        for i in 0..7 {
            // The three rigid ω² are exactly 0 here, round-off (~ε top) in the reference.
            assert!(
                (md.omega2[i] - want[i]).abs() < 1e-12 * top,
                "ω² {i}: {} vs {}",
                md.omega2[i],
                want[i]
            );
        }
        let phi = md.shapes;
        let gram = phi.transpose() * m * phi;
        let kk = phi.transpose() * k * phi;
        for i in 0..7 {
            for j in 0..7 {
                let w = if i == j { 1.0 } else { 0.0 };
                assert!((gram[(i, j)] - w).abs() < 1e-13, "{gram}");
                let w = if i == j { md.omega2[i] } else { 0.0 };
                assert!((kk[(i, j)] - w).abs() < 1e-12 * top, "{kk}");
            }
        }
        // The rigid shapes are zero on the flexible coordinates.
        for c in 0..3 {
            assert!(f.iter().all(|&i| phi[(i, c)] == 0.0));
        }
        // Four rigid coordinates: more than the condensation keeps.
        let s4 = Structure {
            rigid: &[0, 3, 5, 1],
            flexible: &[2, 4, 6],
        };
        let mut k4 = k;
        for i in 0..7 {
            k4[(1, i)] = 0.0;
            k4[(i, 1)] = 0.0;
        }
        assert!(scaling(&m, &k4, &s4).is_none());
    }
}
