//! Free modes and transmission zeros of second-order systems `M q̈ + K q = b u`, `y = cᵀ q`,
//! written once over nalgebra dimensions: `Const<N>` gives the stack-allocated fixed-size
//! path (no heap), `Dyn` the dynamic one.
//!
//! **Free modes**: `K φ = ω² M φ`, solved as the symmetric problem `L⁻¹ K L⁻ᵀ` with the
//! Cholesky factor `M = L Lᵀ`; shapes are mass-normalised (`Φᵀ M Φ = I`). The number of
//! rigid modes is that of the rigid-body motions of `K` ([`rigid_count`], from the structure
//! of `K`, never from a threshold on `ω²`); the rigid modes are the smallest `ω²` in
//! modulus, and an error says so when round-off does not leave them near zero relative to
//! the flexible ones ([`RIGID_SEPARATION`]), or when the lowest flexible one is within the
//! eigen-solver's round-off (`ε` times the largest). Likewise for the colocated zeros.
//!
//! **Zeros** of `cᵀ (M s² + K)⁻¹ b`: `s` is a zero when some `q ≠ 0` has `cᵀ q = 0` and
//! `(M s² + K) q ∥ b`. With `T` a basis of `ker cᵀ` (eliminate the coordinate where `|c|` is
//! largest) and `S` a basis of the rows orthogonal to `b` (eliminate the row where `|b|` is
//! largest), the zeros are the roots of the (n−1)-square pencil `det(S K T + s² S M T) = 0`.
//! Colocated (`b ∥ c`): `S = Tᵀ`, a symmetric definite pencil, and the zeros are the free
//! modes of the system with that coordinate locked. Otherwise `s² = eig(−(SMT)⁻¹ SKT)` by a
//! capped real Schur iteration; when `SMT` is singular (relative degree above 2) a shift
//! `σ` moves the infinite zeros to the origin of `(SKT + σ SMT)⁻¹ SMT` and they are counted.

pub mod basis;
pub mod bode;
pub mod chain;
pub mod conditioning;
pub mod datasheet;
pub mod eigen;
pub mod locus;
pub mod roots;
pub mod transfer;

use nalgebra::allocator::Allocator;
use nalgebra::{
    Complex, DefaultAllocator, Dim, DimDiff, DimMin, DimSub, OMatrix, OVector, SymmetricEigen, U1,
};

use crate::analysis::roots::{Spectrum, Tolerances};

/// A square dimension the solvers work on: `Const<N>` (N ≤ 127) or `Dyn`.
pub trait SquareDim: Dim + DimSub<U1> + DimMin<Self, Output = Self> {}

impl<D: Dim + DimSub<U1> + DimMin<D, Output = D>> SquareDim for D {}

/// The allocations the eigen-solvers need for dimension `D` (all on the stack for `Const`).
pub trait EigAlloc<D: Dim + DimSub<U1>>:
    Allocator<D, D> + Allocator<D> + Allocator<DimDiff<D, U1>> + Allocator<D, DimDiff<D, U1>>
{
}

impl<D: Dim + DimSub<U1>, A> EigAlloc<D> for A where
    A: Allocator<D, D> + Allocator<D> + Allocator<DimDiff<D, U1>> + Allocator<D, DimDiff<D, U1>>
{
}

/// Why an analysis could not be done.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AnalysisError {
    /// The mass matrix is singular: a coordinate carries no inertia.
    #[error(
        "the mass matrix is not positive definite: a coordinate carries no inertia (e.g. a flexible joint whose motor inertia is 0 — give it one, or use rigid joints)"
    )]
    MassNotPositiveDefinite,
    /// A diagonal entry of the mass matrix is negative: a negative mass or inertia.
    #[error(
        "the mass matrix is not positive definite: coordinate {coordinate} has the inertia {value:e} < 0 (a negative mass or inertia)"
    )]
    MassNegative {
        /// The coordinate (0-based, in the model's order).
        coordinate: usize,
        /// Its diagonal entry.
        value: f64,
    },
    /// Every coordinate carries inertia but the mass matrix cannot be factored.
    #[error(
        "the mass matrix is not positive definite although every coordinate carries inertia (diagonal from {smallest:e} to {largest:e}): a negative mass or inertia somewhere, or values too far apart for double precision"
    )]
    MassIndefinite {
        /// The smallest diagonal entry.
        smallest: f64,
        /// The largest diagonal entry.
        largest: f64,
    },
    /// An eigenvalue iteration did not converge within its cap.
    #[error("the {0} eigenvalue iteration did not converge")]
    NoConvergence(&'static str),
    /// `det(K' + s² M')` vanishes for every `s`: no finite set of zeros.
    #[error(
        "the zero pencil is singular (det(K' + s² M') vanishes for every s): some motion of the locked system has neither stiffness nor inertia (e.g. a joint spring of stiffness 0)"
    )]
    SingularPencil,
    /// The rigid modes (their number known from the stiffness structure) do not come out near
    /// zero relative to the flexible ones.
    #[error(
        "the {rigid} rigid mode(s) cannot be told from the flexible ones in double precision: their ω² come out at up to {largest:.3e} (rad/s)² against {lowest:.3e} for the lowest flexible one (the stiffness or inertia ratios of the model are too extreme)"
    )]
    RigidNotSeparable {
        /// The number of rigid modes.
        rigid: usize,
        /// The largest |ω²| computed for them.
        largest: f64,
        /// The smallest |ω²| of the flexible modes.
        lowest: f64,
    },
    /// The zeros at the origin (their number known from the structure) do not come out near
    /// zero relative to the finite ones.
    #[error(
        "the {count} zero(s) at the origin cannot be told from the finite zeros in double precision: they come out at up to |s²| = {largest:.3e} (rad/s)² against {lowest:.3e} for the lowest finite one (the stiffness or inertia ratios of the model are too extreme)"
    )]
    OriginNotSeparable {
        /// The number of zeros at the origin.
        count: usize,
        /// The largest |s²| computed for them.
        largest: f64,
        /// The smallest |s²| of the finite zeros.
        lowest: f64,
    },
    /// The lowest flexible `ω²` is within the round-off of the eigenvalue computation.
    #[error(
        "the lowest of the {count} flexible roots cannot be resolved in double precision: |s²| = {lowest:.3e} (rad/s)² is within the round-off {roundoff:.3e} of a problem whose largest is {largest:.3e} (the stiffness or inertia ratios of the model are too extreme)"
    )]
    Unresolved {
        /// The number of flexible roots.
        count: usize,
        /// The smallest |s²|.
        lowest: f64,
        /// `ε` times the largest.
        roundoff: f64,
        /// The largest |s²|.
        largest: f64,
    },
    /// The input vector is zero.
    #[error("the input vector is zero")]
    ZeroInput,
    /// The output vector is zero.
    #[error("the output vector is zero")]
    ZeroOutput,
    /// The matrices and vectors do not have the sizes the computation needs.
    #[error("matrix dimensions do not match (internal: reduced dimension must be n − 1)")]
    DimensionMismatch,
    /// A value is NaN or infinite.
    #[error(
        "a model matrix entry is not a finite number (a parameter or the configuration angle is NaN or infinite, or overflows)"
    )]
    NotFinite,
}

thread_local! {
    /// The eigenproblems of the data sheets' sets solved on this thread.
    static SOLVED: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// How many eigenproblems of data sheets this thread has solved so far: the symmetric
/// value-only ones and the non-colocated zero solves (what [`chain::ChainSystem::problem_count`]
/// predicts; its tests compare the two). A counter, a few nanoseconds per solve.
pub fn solves_on_this_thread() -> usize {
    SOLVED.with(|c| c.get())
}

/// Counts one solve (see [`solves_on_this_thread`]).
fn count_solve() {
    add_solves(1);
}

/// Counts `n` solves (see [`solves_on_this_thread`]): those another thread made for this one
/// (a large sheet's problems solved on every core, [`chain::PARALLEL_FROM`]).
pub(crate) fn add_solves(n: usize) {
    SOLVED.with(|c| c.set(c.get() + n));
}

/// A scaled eigenvalue of the stiffness matrix at most this is a rigid-body motion (see
/// [`rigid_count`]; the scaled matrix has a unit diagonal, its eigenvalues lie in [0, n]).
pub const NULL_STIFFNESS: f64 = 1e-9;

/// The rigid modes are told from the flexible ones when their computed |ω²| (round-off:
/// exactly 0 in exact arithmetic) stays below this fraction of the lowest flexible |ω²|; the
/// round-off of that lowest value is of the same order, so it is then known to ~1e-4.
pub const RIGID_SEPARATION: f64 = 1e-4;

/// Why `m` has no Cholesky factor: a zero, a negative diagonal entry, or neither.
fn mass_error<D: Dim>(m: &OMatrix<f64, D, D>) -> AnalysisError
where
    DefaultAllocator: Allocator<D, D>,
{
    let d = (0..m.nrows().min(m.ncols())).map(|i| m[(i, i)]);
    if let Some((i, v)) = d.clone().enumerate().find(|(_, v)| *v < 0.0) {
        return AnalysisError::MassNegative {
            coordinate: i,
            value: v,
        };
    }
    if d.clone().any(|v| v == 0.0) || m.nrows() == 0 {
        return AnalysisError::MassNotPositiveDefinite;
    }
    AnalysisError::MassIndefinite {
        smallest: d.clone().fold(f64::INFINITY, f64::min),
        largest: d.fold(0.0, f64::max),
    }
}

/// The number of rigid-body motions of a structure whose stiffness matrix is `k`: the
/// dimension of its null space, from `k` alone (see [`rigid_motions`]).
pub fn rigid_count<D>(k: &OMatrix<f64, D, D>, tol: &Tolerances) -> Result<usize, AnalysisError>
where
    D: SquareDim,
    DefaultAllocator: EigAlloc<D>,
{
    Ok(rigid_motions(k, tol)?.0)
}

/// The rigid-body motions of a stiffness matrix ([`rigid_motions`]): their number and a basis
/// of them in that many first columns. One per system: the zero solver and the transposed
/// check of every transfer of that system take it ([`zeros_with`]).
pub type RigidMotions<D> = (usize, OMatrix<f64, D, D>);

/// The rigid-body motions of a structure whose stiffness matrix is `k`: their number and, in
/// the first that many columns of the matrix, a basis of the null space of `k`. A coordinate
/// without stiffness (a row and column of zeros: a rigid joint's angle) is one exactly, its
/// unit vector; a null combination (a gear spring between motor and link angle) is found on
/// `k` scaled to a unit diagonal, whose eigenvalues do not depend on the magnitudes of the
/// stiffnesses, below [`NULL_STIFFNESS`].
pub fn rigid_motions<D>(
    k: &OMatrix<f64, D, D>,
    tol: &Tolerances,
) -> Result<RigidMotions<D>, AnalysisError>
where
    D: SquareDim,
    DefaultAllocator: EigAlloc<D>,
{
    finite(k)?;
    let n = k.nrows();
    let (dim, _) = k.shape_generic();
    let mut basis = OMatrix::<f64, D, D>::zeros_generic(dim, dim);
    let diagonal = (0..n).all(|i| (0..n).all(|j| i == j || k[(i, j)] == 0.0));
    if diagonal {
        let mut r = 0;
        for i in (0..n).filter(|&i| k[(i, i)] == 0.0) {
            basis[(i, r)] = 1.0;
            r += 1;
        }
        return Ok((r, basis));
    }
    // A zero diagonal entry of a positive semi-definite k has its row and column zero: scale
    // it by 1, so that its unit vector stays a null vector of the scaled matrix.
    let s = OVector::<f64, D>::from_fn_generic(dim, U1, |i, _| {
        let d = k[(i, i)].abs();
        if d > 0.0 {
            1.0 / d.sqrt()
        } else {
            1.0
        }
    });
    let a = OMatrix::<f64, D, D>::from_fn_generic(dim, dim, |i, j| {
        0.5 * (k[(i, j)] + k[(j, i)]) * s[i] * s[j]
    });
    let eig = SymmetricEigen::try_new(a, tol.eps, tol.max_iter)
        .ok_or(AnalysisError::NoConvergence("symmetric"))?;
    let mut r = 0;
    for (col, l) in eig.eigenvalues.iter().enumerate() {
        if l.abs() <= NULL_STIFFNESS {
            for i in 0..n {
                basis[(i, r)] = s[i] * eig.eigenvectors[(i, col)];
            }
            r += 1;
        }
    }
    Ok((r, basis))
}

/// The most rigid motions [`origin_zeros`] handles on the stack (one per unlocked joint of a
/// chain of up to 6 links, and room for more); beyond, the origin zeros are found by threshold.
const MAX_RIGID: usize = 8;

/// A rigid residue `|cᵀ P b|` (P the rigid part of the compliance, see [`origin_zeros`]) at
/// most this fraction of its bound `‖P‖ |c| |b|` vanishes: the transfer has no `1/s²` term.
/// Structural zeros (a torquemeter, which reads no rigid motion) come out at ~1e-16.
pub const RIGID_RESIDUE: f64 = 1e-9;

/// How many zeros a transfer has at the origin (in `s²`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum AtOrigin {
    /// Exactly this many, from the structure.
    Exactly(usize),
    /// At least this many; more only where the solver puts them within its round-off.
    AtLeast(usize),
}

/// The zeros at the origin of `cᵀ (M s² + K)⁻¹ b`, from the structure. With `r` rigid
/// motions `Φ` of `K` (the null space) and `P = Φ (Φᵀ M Φ)⁻¹ Φᵀ`, the transfer is
/// `cᵀ P b / s² + G₁(s²)` with `G₁` finite at the origin, and its denominator has `r`
/// factors `s²`: the numerator keeps exactly `r − 1` of them when the rigid residue
/// `cᵀ P b` is not zero (the torque turns the arm and the sensor sees it), and at least `r`
/// when it is (the sensor reads no rigid motion, or the input excites none it reads).
fn origin_zeros<D>(
    m: &OMatrix<f64, D, D>,
    (r, phi): &RigidMotions<D>,
    b: &OVector<f64, D>,
    c: &OVector<f64, D>,
) -> Result<AtOrigin, AnalysisError>
where
    D: SquareDim,
    DefaultAllocator: EigAlloc<D>,
{
    let r = *r;
    if r == 0 || r > MAX_RIGID {
        return Ok(AtOrigin::AtLeast(0));
    }
    let n = m.nrows();
    // G = Φᵀ M Φ and H = Φᵀ Φ, padded with the identity to MAX_RIGID (on the stack).
    let mut g = nalgebra::SMatrix::<f64, MAX_RIGID, MAX_RIGID>::identity();
    let mut h = nalgebra::SMatrix::<f64, MAX_RIGID, MAX_RIGID>::zeros();
    let mut u = nalgebra::SVector::<f64, MAX_RIGID>::zeros();
    let mut w = nalgebra::SVector::<f64, MAX_RIGID>::zeros();
    for a in 0..r {
        u[a] = phi.column(a).dot(c);
        w[a] = phi.column(a).dot(b);
        for bb in 0..r {
            let mut gab = 0.0;
            for i in 0..n {
                for j in 0..n {
                    gab += phi[(i, a)] * m[(i, j)] * phi[(j, bb)];
                }
            }
            g[(a, bb)] = gab;
            h[(a, bb)] = phi.column(a).dot(&phi.column(bb));
        }
    }
    let Some(chol) = g.cholesky() else {
        return Err(AnalysisError::MassNotPositiveDefinite);
    };
    let residue = u.dot(&chol.solve(&w));
    // ‖P‖₂ ≤ trace P = trace(G⁻¹ H).
    let bound = chol.solve(&h).trace() * c.norm() * b.norm();
    Ok(if residue.abs() > RIGID_RESIDUE * bound {
        AtOrigin::Exactly(r - 1)
    } else {
        AtOrigin::AtLeast(r)
    })
}

/// The spectrum of the `ω²` of a symmetric pencil whose stiffness has `rigid` rigid motions:
/// the `rigid` smallest are at the origin, provided they are apart from the others.
fn counted<D: Dim>(
    dim: D,
    w2: &OVector<f64, D>,
    rigid: usize,
    tol: &Tolerances,
) -> Result<Spectrum<D>, AnalysisError>
where
    DefaultAllocator: Allocator<D>,
{
    let raw = w2.iter().map(|&w| Complex::new(-w, 0.0));
    let sp = Spectrum::from_raw_counted(dim, raw, rigid, 0, RIGID_SEPARATION, tol).map_err(
        |(largest, lowest)| AnalysisError::RigidNotSeparable {
            rigid,
            largest,
            lowest,
        },
    )?;
    // A symmetric eigen-solver's absolute error is ε times the largest eigenvalue times a
    // modest factor (the low values of these graded problems are seen to be better than the
    // n ε bound): a flexible value below ε times the largest is round-off, not a root.
    let v = sp.values();
    if let (Some(lo), Some(hi)) = (v.first(), v.last()) {
        let (lowest, largest) = (lo.norm(), hi.norm());
        let roundoff = f64::EPSILON * largest;
        if lowest <= roundoff {
            return Err(AnalysisError::Unresolved {
                count: v.len(),
                lowest,
                roundoff,
                largest,
            });
        }
    }
    Ok(sp)
}

/// Free modes of `(M, K)`.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeModes<D: Dim>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    /// `ω²` of every mode, ascending (rigid modes first, ≈ 0).
    pub omega2: OVector<f64, D>,
    /// Mass-normalised shapes, one per column, in the order of `omega2`.
    pub shapes: OMatrix<f64, D, D>,
    /// Number of rigid modes (ω² at the origin).
    pub rigid: usize,
    /// The flexible modes as `s² = −ω²`.
    pub spectrum: Spectrum<D>,
}

fn finite<R: Dim, C: Dim>(m: &OMatrix<f64, R, C>) -> Result<(), AnalysisError>
where
    DefaultAllocator: Allocator<R, C>,
{
    if m.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(AnalysisError::NotFinite)
    }
}

/// `ω²` (ascending) and mass-normalised shapes.
type Pencil<D> = (OVector<f64, D>, OMatrix<f64, D, D>);

/// The Cholesky factor `L` of `m` and the symmetric `L⁻¹ K L⁻ᵀ` of the definite pencil.
type Reduced<D> = (OMatrix<f64, D, D>, OMatrix<f64, D, D>);

/// The definite pencil `(m, k)` as the symmetric standard problem `L⁻¹ K L⁻ᵀ` (`m = L Lᵀ`).
fn reduce_definite<D>(
    m: &OMatrix<f64, D, D>,
    k: &OMatrix<f64, D, D>,
) -> Result<Reduced<D>, AnalysisError>
where
    D: SquareDim,
    DefaultAllocator: EigAlloc<D>,
{
    finite(m)?;
    finite(k)?;
    let chol = m.clone().cholesky().ok_or_else(|| mass_error(m))?;
    let l = chol.l();
    let y = l
        .solve_lower_triangular(k)
        .ok_or(AnalysisError::MassNotPositiveDefinite)?;
    let a = l
        .solve_lower_triangular(&y.transpose())
        .ok_or(AnalysisError::MassNotPositiveDefinite)?;
    let a = (&a + a.transpose()) * 0.5;
    Ok((l, a))
}

/// The order that sorts `values` ascending (selection sort on indices: no allocation).
fn ascending<D: Dim>(values: &OVector<f64, D>) -> OVector<usize, D>
where
    DefaultAllocator: Allocator<D>,
{
    let n = values.len();
    let (dim, _) = values.shape_generic();
    let mut order = OVector::<usize, D>::from_fn_generic(dim, U1, |i, _| i);
    for i in 0..n {
        let mut best = i;
        for j in i + 1..n {
            if values[order[j]] < values[order[best]] {
                best = j;
            }
        }
        order.swap_rows(i, best);
    }
    order
}

/// Eigenvalues (ascending) and mass-normalised vectors of the symmetric definite pencil.
fn symmetric_pencil<D>(
    m: &OMatrix<f64, D, D>,
    k: &OMatrix<f64, D, D>,
    tol: &Tolerances,
) -> Result<Pencil<D>, AnalysisError>
where
    D: SquareDim,
    DefaultAllocator: EigAlloc<D>,
{
    let (l, a) = reduce_definite(m, k)?;
    let eig = SymmetricEigen::try_new(a, tol.eps, tol.max_iter)
        .ok_or(AnalysisError::NoConvergence("symmetric"))?;
    let order = ascending(&eig.eigenvalues);
    let (dim, _) = m.shape_generic();
    let w2 = OVector::<f64, D>::from_fn_generic(dim, U1, |i, _| eig.eigenvalues[order[i]]);
    let v = OMatrix::<f64, D, D>::from_fn_generic(dim, dim, |i, j| eig.eigenvectors[(i, order[j])]);
    let shapes = l
        .transpose()
        .solve_upper_triangular(&v)
        .ok_or(AnalysisError::MassNotPositiveDefinite)?;
    Ok((w2, shapes))
}

/// The eigenvalues (ascending) of the symmetric definite pencil, without its vectors: the
/// values [`symmetric_pencil`] gives, bit for bit.
fn symmetric_values<D>(
    m: &OMatrix<f64, D, D>,
    k: &OMatrix<f64, D, D>,
    tol: &Tolerances,
) -> Result<OVector<f64, D>, AnalysisError>
where
    D: SquareDim,
    DefaultAllocator: EigAlloc<D>,
{
    let (_, a) = reduce_definite(m, k)?;
    count_solve();
    let values = eigen::symmetric_eigenvalues(a, tol.eps, tol.max_iter)
        .ok_or(AnalysisError::NoConvergence("symmetric"))?;
    let order = ascending(&values);
    let (dim, _) = m.shape_generic();
    Ok(OVector::<f64, D>::from_fn_generic(dim, U1, |i, _| {
        values[order[i]]
    }))
}

/// The flexible free modes of `M q̈ + K q = 0` as `s² = −ω²` (the spectrum of
/// [`free_modes`], without the shapes).
pub fn free_spectrum<D>(
    m: &OMatrix<f64, D, D>,
    k: &OMatrix<f64, D, D>,
    tol: &Tolerances,
) -> Result<Spectrum<D>, AnalysisError>
where
    D: SquareDim,
    DefaultAllocator: EigAlloc<D>,
{
    free_spectrum_with(m, k, rigid_count(k, tol)?, tol)
}

/// [`free_spectrum`] with the number of rigid motions of `k` known ([`rigid_motions`]).
pub fn free_spectrum_with<D>(
    m: &OMatrix<f64, D, D>,
    k: &OMatrix<f64, D, D>,
    rigid: usize,
    tol: &Tolerances,
) -> Result<Spectrum<D>, AnalysisError>
where
    D: SquareDim,
    DefaultAllocator: EigAlloc<D>,
{
    let omega2 = symmetric_values(m, k, tol)?;
    let (dim, _) = m.shape_generic();
    counted(dim, &omega2, rigid, tol)
}

/// The `ω²` of the free modes of `M q̈ + K q = 0` (ascending) and the number of rigid ones:
/// [`free_modes`]' `omega2` and `rigid` (the same values, bit for bit), without the shapes.
pub fn free_values<D>(
    m: &OMatrix<f64, D, D>,
    k: &OMatrix<f64, D, D>,
    tol: &Tolerances,
) -> Result<(OVector<f64, D>, usize), AnalysisError>
where
    D: SquareDim,
    DefaultAllocator: EigAlloc<D>,
{
    let omega2 = symmetric_values(m, k, tol)?;
    let (dim, _) = m.shape_generic();
    let rigid = counted(dim, &omega2, rigid_count(k, tol)?, tol)?.at_origin;
    Ok((omega2, rigid))
}

/// Free modes of `M q̈ + K q = 0`.
pub fn free_modes<D>(
    m: &OMatrix<f64, D, D>,
    k: &OMatrix<f64, D, D>,
    tol: &Tolerances,
) -> Result<FreeModes<D>, AnalysisError>
where
    D: SquareDim,
    DefaultAllocator: EigAlloc<D>,
{
    let (omega2, shapes) = symmetric_pencil(m, k, tol)?;
    let (dim, _) = m.shape_generic();
    let spectrum = counted(dim, &omega2, rigid_count(k, tol)?, tol)?;
    let rigid = spectrum.at_origin;
    Ok(FreeModes {
        omega2,
        shapes,
        rigid,
        spectrum,
    })
}

fn argmax_abs<D: Dim>(v: &OVector<f64, D>) -> usize
where
    DefaultAllocator: Allocator<D>,
{
    let mut best = 0;
    for i in 1..v.len() {
        if v[i].abs() > v[best].abs() {
            best = i;
        }
    }
    best
}

/// The reduced pencil of the zeros of `cᵀ (M s² + K)⁻¹ b` (see the module doc), of order
/// `n − 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct ZeroPencil<D1: Dim>
where
    DefaultAllocator: Allocator<D1, D1>,
{
    /// `S M T`.
    pub mass: OMatrix<f64, D1, D1>,
    /// `S K T`.
    pub stiffness: OMatrix<f64, D1, D1>,
    /// `b ∥ c`: the symmetric definite pencil, whose roots are the free modes of
    /// `(mass, stiffness)`.
    pub colocated: bool,
}

/// How [`zero_pencil`] reduces `(b, c)`: the row `j` (largest `|b|`) and column `kx` (largest
/// `|c|`) it eliminates, `β = b / b_j`, `γ = c / c_kx`, and whether the pencil is the colocated
/// (symmetric definite) one.
struct Reduction<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    j: usize,
    kx: usize,
    beta: OVector<f64, D>,
    gamma: OVector<f64, D>,
    colocated: bool,
}

/// The [`Reduction`] of `(b, c)` for an `n`-square system, or why there is none.
fn reduction<D: Dim>(
    n: usize,
    kn: usize,
    b: &OVector<f64, D>,
    c: &OVector<f64, D>,
    d1: usize,
) -> Result<Reduction<D>, AnalysisError>
where
    DefaultAllocator: Allocator<D>,
{
    finite(b)?;
    finite(c)?;
    if d1 + 1 != n || kn != n || b.len() != n || c.len() != n {
        return Err(AnalysisError::DimensionMismatch);
    }
    let j = argmax_abs(b);
    let kx = argmax_abs(c);
    if b[j] == 0.0 {
        return Err(AnalysisError::ZeroInput);
    }
    if c[kx] == 0.0 {
        return Err(AnalysisError::ZeroOutput);
    }
    let beta = b / b[j];
    let gamma = c / c[kx];
    let colocated = j == kx && (&beta - &gamma).amax() <= 1e-14;
    Ok(Reduction {
        j,
        kx,
        beta,
        gamma,
        colocated,
    })
}

/// Whether the reduced pencil of `(b, c)` is the colocated one ([`ZeroPencil::colocated`]),
/// without forming it; the error [`zero_pencil`] gives otherwise.
pub(crate) fn pencil_is_colocated<D, D1>(
    m: &OMatrix<f64, D, D>,
    k: &OMatrix<f64, D, D>,
    b: &OVector<f64, D>,
    c: &OVector<f64, D>,
    d1: D1,
) -> Result<bool, AnalysisError>
where
    D: SquareDim,
    D1: SquareDim,
    DefaultAllocator: EigAlloc<D>,
{
    Ok(reduction(m.nrows(), k.nrows(), b, c, d1.value())?.colocated)
}

/// The reduced pencil [`zeros`] solves for `(b, c)`; `d1` is the dimension `n − 1`.
pub fn zero_pencil<D, D1>(
    m: &OMatrix<f64, D, D>,
    k: &OMatrix<f64, D, D>,
    b: &OVector<f64, D>,
    c: &OVector<f64, D>,
    d1: D1,
) -> Result<ZeroPencil<D1>, AnalysisError>
where
    D: SquareDim,
    D1: SquareDim,
    DefaultAllocator: EigAlloc<D> + EigAlloc<D1>,
{
    let Reduction {
        j,
        kx,
        beta,
        gamma,
        colocated,
    } = reduction(m.nrows(), k.nrows(), b, c, d1.value())?;
    let skip = |a: usize, s: usize| if a >= s { a + 1 } else { a };
    // Column by column, each entry `x_il − γ_l x_ik − β_i x_jl + β_i γ_l x_jk` (i, l the rows
    // and columns kept) evaluated in that order.
    let reduce = |x: &OMatrix<f64, D, D>| {
        let mut out = OMatrix::<f64, D1, D1>::zeros_generic(d1, d1);
        let xjk = x[(j, kx)];
        for bb in 0..d1.value() {
            let l = skip(bb, kx);
            let (g, xjl) = (gamma[l], x[(j, l)]);
            let (col_l, col_k) = (x.column(l), x.column(kx));
            let mut to = out.column_mut(bb);
            for a in 0..d1.value() {
                let i = skip(a, j);
                to[a] = col_l[i] - g * col_k[i] - beta[i] * xjl + beta[i] * g * xjk;
            }
        }
        out
    };
    Ok(ZeroPencil {
        mass: reduce(m),
        stiffness: reduce(k),
        colocated,
    })
}

/// Zeros of `cᵀ (M s² + K)⁻¹ b` (see the module doc). `d1` is the dimension `n − 1`.
pub fn zeros<D, D1>(
    m: &OMatrix<f64, D, D>,
    k: &OMatrix<f64, D, D>,
    b: &OVector<f64, D>,
    c: &OVector<f64, D>,
    d1: D1,
    tol: &Tolerances,
) -> Result<Spectrum<D1>, AnalysisError>
where
    D: SquareDim,
    D1: SquareDim,
    DefaultAllocator: EigAlloc<D> + EigAlloc<D1>,
{
    zeros_with(m, k, None, b, c, d1, tol)
}

/// [`zeros`] with the rigid motions of `k` ([`rigid_motions`]) computed once for the
/// system (`None`: computed here when the transfer is not colocated, which is when they are
/// used).
pub fn zeros_with<D, D1>(
    m: &OMatrix<f64, D, D>,
    k: &OMatrix<f64, D, D>,
    rigid: Option<&RigidMotions<D>>,
    b: &OVector<f64, D>,
    c: &OVector<f64, D>,
    d1: D1,
    tol: &Tolerances,
) -> Result<Spectrum<D1>, AnalysisError>
where
    D: SquareDim,
    D1: SquareDim,
    DefaultAllocator: EigAlloc<D> + EigAlloc<D1>,
{
    let pencil = zero_pencil(m, k, b, c, d1)?;
    pencil_zeros(m, k, rigid, b, c, &pencil, tol)
}

/// [`zeros_with`] of the reduced pencil `pencil` of `(b, c)` ([`zero_pencil`]), computed
/// once by a caller that needs it too.
pub fn pencil_zeros<D, D1>(
    m: &OMatrix<f64, D, D>,
    k: &OMatrix<f64, D, D>,
    rigid: Option<&RigidMotions<D>>,
    b: &OVector<f64, D>,
    c: &OVector<f64, D>,
    pencil: &ZeroPencil<D1>,
    tol: &Tolerances,
) -> Result<Spectrum<D1>, AnalysisError>
where
    D: SquareDim,
    D1: SquareDim,
    DefaultAllocator: EigAlloc<D> + EigAlloc<D1>,
{
    let (mr, kr) = (&pencil.mass, &pencil.stiffness);
    let (d1, _) = mr.shape_generic();
    if pencil.colocated {
        let w2 = symmetric_values(mr, kr, tol)?;
        return counted(d1, &w2, rigid_count(kr, tol)?, tol);
    }
    let origin = match rigid {
        Some(r) => origin_zeros(m, r, b, c)?,
        None => origin_zeros(m, &rigid_motions(k, tol)?, b, c)?,
    };
    // Shift and invert: with ν = eig((K' + σM')⁻¹ M'), s² = σ − 1/ν. The low zeros (large
    // |ν|) come out to relative accuracy even when M' is nearly singular (a nearly infinite
    // zero), zeros at infinity (relative degree above 2) are exactly ν = 0, and the zeros at
    // the origin are s² ≈ 0 to ~eps·|σ|. σ is real, negative, of the order of ‖K'‖/‖M'‖.
    count_solve();
    // A column of M' that is exactly zero (the input reaches the sensor through stiffness
    // only: a base motor whose row of M is its diagonal, read at the links) is a pair of
    // zeros at infinity, exactly: that column of `a = (K' + σM')⁻¹ M'` is zero, and its row
    // then plays no part in the eigenvalues (expand the determinant along the column), so it
    // is set to zero too: ν = 0 is then an eigenvalue with the coordinate vector as both its
    // left and right eigenvector, perfectly conditioned, and the Schur iteration returns it
    // within round-off of ‖a‖ instead of a value that passed for finite (seen: pairs near 10⁶
    // and 10⁷ rad/s on flexible joints). A zero row (the transposed check of such a transfer)
    // is the same with `M' (K' + σM')⁻¹`, similar to `a`, whose row is then zero: formed from
    // this pencil's own factorisation, so that the check's arithmetic stays its own.
    let zero_rows_only = zero_columns(mr).next().is_none() && zero_rows(mr).next().is_some();
    let scale = kr.norm() / mr.norm().max(f64::MIN_POSITIVE);
    let mut sigma = -0.618_034 * if scale > 0.0 { scale } else { 1.0 };
    for _ in 0..8 {
        let shifted = kr + mr * sigma;
        let lu = shifted.lu();
        if pivot_ratio(&lu.u()) > 1e-10 {
            let a = if zero_rows_only {
                let inverse = lu
                    .try_inverse()
                    .ok_or(AnalysisError::MassNotPositiveDefinite)?;
                let mut a = mr * inverse;
                for r in zero_rows(mr) {
                    a.row_mut(r).fill(0.0);
                    a.column_mut(r).fill(0.0);
                }
                a
            } else {
                let mut a = lu.solve(mr).ok_or(AnalysisError::MassNotPositiveDefinite)?;
                for l in zero_columns(mr) {
                    a.row_mut(l).fill(0.0);
                    a.column_mut(l).fill(0.0);
                }
                a
            };
            let nu = eigen::complex_eigenvalues(a, tol.eps, tol.max_iter)
                .ok_or(AnalysisError::NoConvergence("Schur"))?;
            let numax = nu.iter().fold(0.0f64, |a, v| a.max(v.norm()));
            let infinite = |v: &Complex<f64>| v.norm() <= tol.infinite * numax;
            let inf = nu.iter().filter(|v| infinite(v)).count();
            let s = sigma;
            let finite_s2 = nu
                .iter()
                .filter(move |v| !infinite(v))
                .map(move |v| Complex::new(s, 0.0) - Complex::new(1.0, 0.0) / v);
            let by_threshold = |least: usize| {
                let sp = Spectrum::from_raw_with_origin(
                    d1,
                    finite_s2.clone(),
                    inf,
                    tol.origin_shifted * sigma.abs(),
                    tol,
                );
                if sp.at_origin >= least {
                    return Ok(sp);
                }
                Spectrum::from_raw_counted(d1, finite_s2.clone(), least, inf, RIGID_SEPARATION, tol)
            };
            let sp = match origin {
                AtOrigin::Exactly(count) => {
                    Spectrum::from_raw_counted(d1, finite_s2, count, inf, RIGID_SEPARATION, tol)
                }
                AtOrigin::AtLeast(least) => by_threshold(least),
            };
            return sp.map_err(|(largest, lowest)| AnalysisError::OriginNotSeparable {
                count: match origin {
                    AtOrigin::Exactly(c) | AtOrigin::AtLeast(c) => c,
                },
                largest,
                lowest,
            });
        }
        sigma *= 1.7;
    }
    Err(AnalysisError::SingularPencil)
}

/// The columns of `m` whose entries are all exactly zero.
fn zero_columns<D: Dim>(m: &OMatrix<f64, D, D>) -> impl Iterator<Item = usize> + '_
where
    DefaultAllocator: Allocator<D, D>,
{
    (0..m.ncols()).filter(|&l| m.column(l).iter().all(|x| *x == 0.0))
}

/// The rows of `m` whose entries are all exactly zero.
fn zero_rows<D: Dim>(m: &OMatrix<f64, D, D>) -> impl Iterator<Item = usize> + '_
where
    DefaultAllocator: Allocator<D, D>,
{
    (0..m.nrows()).filter(|&i| m.row(i).iter().all(|x| *x == 0.0))
}

/// Smallest over largest |pivot| of an LU factor `U`: a cheap singularity test.
fn pivot_ratio<D: Dim>(u: &OMatrix<f64, D, D>) -> f64
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    let (lo, hi) = u
        .diagonal()
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), x| {
            (lo.min(x.abs()), hi.max(x.abs()))
        });
    if hi > 0.0 {
        lo / hi
    } else {
        0.0
    }
}

/// `m` with row and column `i` removed (`d1 = n − 1`): the system with coordinate `i` locked.
pub fn delete<D: Dim, D1: Dim>(m: &OMatrix<f64, D, D>, i: usize, d1: D1) -> OMatrix<f64, D1, D1>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D1, D1>,
{
    let s = |a: usize| if a >= i { a + 1 } else { a };
    OMatrix::<f64, D1, D1>::from_fn_generic(d1, d1, |a, b| m[(s(a), s(b))])
}

/// `v` with entry `i` removed.
pub fn delete_vec<D: Dim, D1: Dim>(v: &OVector<f64, D>, i: usize, d1: D1) -> OVector<f64, D1>
where
    DefaultAllocator: Allocator<D> + Allocator<D1>,
{
    let s = |a: usize| if a >= i { a + 1 } else { a };
    OVector::<f64, D1>::from_fn_generic(d1, U1, |a, _| v[s(a)])
}
