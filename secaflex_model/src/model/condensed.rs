//! The specialised fixed-size analysis: exact condensation of the rigid coordinates.
//!
//! In every generated model with rigid joints `K = diag(0_r, K_f)`, `K_f` symmetric positive
//! definite: diagonal for the fictitious joints and the assumed modes, a full block per link for
//! the polynomial superelements. The
//! generator knows which coordinates are which ([`Structure`]), so every eigenproblem of the
//! data sheet can be brought to one small `NF × NF` problem, `NF` = number of flexible
//! coordinates, with no Cholesky of M:
//!
//! **The reduced pencil.** Every problem is `det(E s² + K') = 0` for an `m × m` matrix `E`
//! built from M and `K'` = K restricted to the same rows and columns: the free modes (`E = M`),
//! a locked case (M without the locked row and column), or the zeros of `cᵀ (M s² + K)⁻¹ b`
//! reduced as in [`crate::analysis::zeros`] — but with the eliminated row `j` (largest `|b|`)
//! and column `k` (largest `|c|`) chosen among the **rigid** coordinates, so that
//! `K'[i, l] = K[i, l]` exactly (the terms `γ_l K[i, k]` and `β_i K[j, l]` vanish).
//!
//! **Condensation.** With `R`, `C` the rigid rows and columns left (`|R| = |C| = p ≤ 3`,
//! [`modelgen_rt::condense::MAX_RIGID`]: the 2-joint data sheet has at most 2, a 3-link
//! chain's sheet, [`crate::model::chain_condensed`], 3) and `f` the flexible ones, `det(E λ + K') = λ^p det(E_RC) det(λ G + K_f)` with the Schur complement
//! `G = E_ff − E_fC E_RC⁻¹ E_Rf`. So `λ = s²` has `p` roots at the origin and the others are
//! `λ = −1/μ`, `μ` the eigenvalues of `A = W G Wᵀ`, `W K_f Wᵀ = I` (`K_f^{-1/2}`, or the inverse
//! Cholesky factor of a non-diagonal `K_f`: [`modelgen_rt::condense::Scaling`]; for the non-colocated
//! problems computed as the eigenvalues of `−A⁻¹`, which keeps the relative accuracy of the
//! high zeros).
//!
//! **Colocated problems** (`b ∥ c`, free modes, locked cases) give a symmetric positive
//! definite `A`: cyclic Jacobi ([`modelgen_rt::small::jacobi`]; a data sheet's four in lockstep,
//! [`modelgen_rt::small::jacobi_values`]). The others a general `A`:
//! Hessenberg + Francis QR ([`modelgen_rt::small::hessenberg_qr`]). A singular `E_RC` or a
//! (nearly) singular `A` — zeros at infinity — are left to the generic algorithm, as is
//! anything that does not have the structure (a stiffness on a rigid coordinate, a
//! non-positive spring, a non-finite entry, an input or output without rigid support).
//!
//! **Flexible joints** have no coordinate without stiffness (the joint's rigid motion turns
//! motor and link together): in the coordinates of the motors and the joint deflections
//! ([`Deflection`], `δk = θk − ψk` in place of `θk`, a constant congruence) the motors are
//! the rigid coordinates and K is diagonal, and the same problems follow
//! ([`datasheet_deflected`]): `N − 2` flexible coordinates, the motors' inputs and encoders
//! unit vectors on them, a locked joint its motor deleted in both forms. The base motor's row
//! of M is its diagonal only ([`isolated_motor`]), so its transfers (nj12, ne1, joint 2
//! locked ne^l) have a pair of zeros at infinity that makes their `A` singular: its torque or
//! encoder is replaced by its link angle, whose transfer is `(J s² + k) / k` times the
//! motor's — the same zeros but one known pair at `s² = −k/J`, dropped — and the pair at
//! infinity is counted. Their zeros spread from a few rad/s to 1e5: the low ones are then
//! taken from the eigenvalues of `A` itself ([`WIDE`]). Against the exact zeros of the
//! matrices (rational arithmetic) this is the more accurate path: the generic algorithm
//! puts that pair at a large spurious finite value where the parameters move the highest
//! zero up (`fictitious2_flexible`, θ2 = 0, `link1.ei` +7 %, …: ne1 ±7472461.92j, the exact
//! one at infinity).
//!
//! **Free modes** with shapes: `ψ` the orthonormal eigenvectors of `A` give
//! `φ_f = Wᵀ ψ / √μ`, `φ_r = −M_rr⁻¹ M_rf φ_f` (mass-normalised, since
//! `φᵀ M φ = φ_fᵀ G φ_f`), and the rigid modes are `(L_rr^{-T}, 0)` with `M_rr = L_rr L_rrᵀ`.

use nalgebra::{Complex, Const, DefaultAllocator, Dim, SMatrix, SVector};

pub use modelgen_rt::condense::Structure;
use modelgen_rt::condense::{
    condensed_matrix, modes, scaling, symmetric_mu, symmetric_mu_batch, Rigid, Scaling,
};
pub use modelgen_rt::deflection::Deflection;
use modelgen_rt::small::{eigenvalues, inverse};

use crate::analysis::datasheet::{DataSheet, Locked, TwoJointSystem, ZeroSets};
use crate::analysis::roots::{Spectrum, Tolerances};
use crate::analysis::FreeModes;

/// Smallest pivot of `A` (non-colocated problems), relative to the largest, that the condensed
/// path accepts; below it some zeros are near infinity and the generic algorithm (which
/// counts them) takes over.
pub const NEAR_INFINITE: f64 = 1e-7;

/// Free modes of `M q̈ + K q = 0` on the condensed path; `None` if `(m, k)` does not have the
/// structure `s` (the caller then uses [`crate::analysis::free_modes`]).
#[inline]
pub fn free_modes<const N: usize, const NF: usize>(
    m: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, N, N>,
    s: &Structure<'_, NF>,
    tol: &Tolerances,
) -> Option<FreeModes<Const<N>>> {
    let md = modes(m, k, s, tol.eps)?;
    // ω² ascending, the rigid ones (exactly 0) first: s² = −ω² by ascending modulus.
    let mut s2 = [0.0; N];
    for (v, w2) in s2.iter_mut().zip(md.omega2.iter().skip(md.rigid)) {
        *v = -w2;
    }
    let spectrum = Spectrum::from_sorted_real(Const::<N>, md.rigid, &s2[..N - md.rigid], tol);
    Some(FreeModes {
        rigid: spectrum.at_origin,
        omega2: md.omega2,
        shapes: md.shapes,
        spectrum,
    })
}

/// The `s²` of a colocated problem, `p` of them at the origin, as a spectrum of dimension `d`.
fn colocated_spectrum<D: Dim, const NF: usize>(
    d: D,
    a: [[f64; NF]; NF],
    p: usize,
    tol: &Tolerances,
) -> Option<Spectrum<D>>
where
    DefaultAllocator: nalgebra::allocator::Allocator<D>,
{
    Some(mu_spectrum(d, symmetric_mu(a, tol.eps)?, p, tol))
}

/// The spectrum of dimension `d` of a colocated problem's eigenvalues `mu` (`λ = −1/μ`), `p`
/// values at the origin.
fn mu_spectrum<D: Dim, const NF: usize>(
    d: D,
    mut mu: [f64; NF],
    p: usize,
    tol: &Tolerances,
) -> Spectrum<D>
where
    DefaultAllocator: nalgebra::allocator::Allocator<D>,
{
    // λ = −1/μ by ascending modulus: μ descending (insertion sort, NF is small).
    for i in 1..NF {
        let mut j = i;
        while j > 0 && mu[j - 1] < mu[j] {
            mu.swap(j - 1, j);
            j -= 1;
        }
    }
    let mut s2 = [0.0; NF];
    for (v, m) in s2.iter_mut().zip(&mu) {
        *v = -1.0 / m;
    }
    Spectrum::from_sorted_real(d, p, &s2, tol)
}

/// The data-sheet problems of one system on the condensed path (of the 2-joint data sheet
/// here, of any chain's in [`crate::model::chain_condensed`]).
pub(crate) struct Problems<'a, const N: usize, const NF: usize> {
    m: &'a SMatrix<f64, N, N>,
    s: &'a Structure<'a, NF>,
    w: Scaling<NF>,
    tol: &'a Tolerances,
    /// Per joint, for an isolated motor ([`isolated_motor`]): the link angle's vector that
    /// replaces the motor's input or encoder in a non-colocated transfer, and the `s²` of the
    /// zero that the replacement adds.
    moved: [Option<(SVector<f64, N>, f64)>; 2],
}

/// If the motor `ψ` of a flexible joint is isolated in `(m, k)` — its row of M only its
/// diagonal `J`, its row of K only the joint's spring `k (ψ − θ)` — the `s²` = `−k / J` of
/// its resonance with the link held. Then, eliminating `ψ`, a transfer from a torque on
/// `ψ` (or to the angle `ψ`) is `k / (J s² + k)` times the same transfer with `θ` in its
/// place: the same zeros, but for the one pair at `s² = −k/J` the replacement adds and one
/// pair at infinity it removes (the base motor: its transfers to the links have one).
pub fn isolated_motor<const N: usize>(
    m: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, N, N>,
    motor: usize,
    angle: usize,
) -> Option<f64> {
    let (jm, km) = (m[(motor, motor)], k[(motor, motor)]);
    let others = (0..N).all(|l| {
        (l == motor || m[(motor, l)] == 0.0) && (l == motor || l == angle || k[(motor, l)] == 0.0)
    });
    (others && jm > 0.0 && km > 0.0 && k[(motor, angle)] == -km).then(|| -km / jm)
}

impl<const N: usize, const NF: usize> Problems<'_, N, NF> {
    /// The rigid coordinates of the structure.
    pub(crate) fn rigid(&self) -> &[usize] {
        self.s.rigid
    }

    /// Free modes of the system with `locked` (up to two coordinates) deleted.
    pub(crate) fn free<D: Dim>(&self, locked: [Option<usize>; 2], d: D) -> Option<Spectrum<D>>
    where
        DefaultAllocator: nalgebra::allocator::Allocator<D>,
    {
        let (a, p) = self.free_matrix(locked)?;
        colocated_spectrum(d, a, p, self.tol)
    }

    /// The condensed matrix of the free modes with `locked` deleted, and its rigid count.
    fn free_matrix(&self, locked: [Option<usize>; 2]) -> Option<([[f64; NF]; NF], usize)> {
        let r = Rigid::without(self.s.rigid, locked);
        let m = self.m;
        let e = |i: usize, l: usize| m[(i, l)];
        let a = condensed_matrix(&e, &r, &r, self.s.flexible, &self.w, self.tol.singular)?;
        Some((a, r.len))
    }

    /// The eigenvalues `μ` and rigid counts of the free modes of `B` systems (each with its
    /// `locked` coordinates deleted), solved together ([`symmetric_mu_batch`], the same values
    /// as one by one).
    fn free_mu<const B: usize>(
        &self,
        locked: [[Option<usize>; 2]; B],
    ) -> Option<[([f64; NF], usize); B]> {
        let mut a = [[[0.0; NF]; NF]; B];
        let mut p = [0; B];
        for ((a, p), l) in a.iter_mut().zip(p.iter_mut()).zip(locked) {
            (*a, *p) = self.free_matrix(l)?;
        }
        let mu = symmetric_mu_batch(a, self.tol.eps);
        let mut out = [([0.0; NF], 0); B];
        for ((o, mu), p) in out.iter_mut().zip(mu).zip(p) {
            *o = (mu?, p);
        }
        Some(out)
    }

    /// Zeros of the non-colocated transfer from joint `bj`'s torque `b` to `c` (joint `cj`'s
    /// encoder, if it is one) with `locked` deleted: an isolated motor's input or encoder
    /// replaced by its link angle (`moved`), the zero that adds dropped.
    fn transfer<D: Dim>(
        &self,
        locked: Option<usize>,
        (b, bj): (&SVector<f64, N>, usize),
        (c, cj): (&SVector<f64, N>, Option<usize>),
        d: D,
    ) -> Option<Spectrum<D>>
    where
        DefaultAllocator: nalgebra::allocator::Allocator<D>,
    {
        // The replacement holds for a transfer whose other end does not touch the motor: in
        // the model's coordinates `w_ψ = 0`, here `w'_ψ − w'_θ` (`w' = Pᵀ w`), the link angle
        // `θ` being the other entry of the replacement `Pᵀ e_θ = e_θ + e_ψ`.
        let moved = |j: usize, other: &SVector<f64, N>| {
            let motor = *self.s.rigid.get(j)?;
            let (v, l) = self.moved[j].as_ref()?;
            let angle = (0..N).find(|&i| i != motor && v[i] != 0.0)?;
            let free = other[motor] - other[angle] == 0.0;
            (free && locked != Some(motor)).then_some((v, Some(*l)))
        };
        let (b, lb) = moved(bj, c).unwrap_or((b, None));
        let (c, lc) = cj.and_then(|j| moved(j, b)).unwrap_or((c, None));
        self.zeros_dropping(locked, b, c, [lb, lc], d)
    }

    /// Zeros of `cᵀ (M s² + K)⁻¹ b` with `locked` deleted (its entries of `b`, `c` ignored).
    pub(crate) fn zeros<D: Dim>(
        &self,
        locked: Option<usize>,
        b: &SVector<f64, N>,
        c: &SVector<f64, N>,
        d: D,
    ) -> Option<Spectrum<D>>
    where
        DefaultAllocator: nalgebra::allocator::Allocator<D>,
    {
        self.zeros_dropping(locked, b, c, [None, None], d)
    }

    /// [`Problems::zeros`], less the zero nearest each `drop` (an `s²` the caller added),
    /// counted at infinity instead.
    fn zeros_dropping<D: Dim>(
        &self,
        locked: Option<usize>,
        b: &SVector<f64, N>,
        c: &SVector<f64, N>,
        drop: [Option<f64>; 2],
        d: D,
    ) -> Option<Spectrum<D>>
    where
        DefaultAllocator: nalgebra::allocator::Allocator<D>,
    {
        // The eliminated row and column: largest |b|, |c| among the rigid coordinates left.
        let pick = |v: &SVector<f64, N>| {
            let mut best: Option<usize> = None;
            for &i in self.s.rigid {
                if Some(i) != locked && best.is_none_or(|bi| v[i].abs() > v[bi].abs()) {
                    best = Some(i);
                }
            }
            best.filter(|&i| v[i] != 0.0)
        };
        let (j, kx) = (pick(b)?, pick(c)?);
        if !b.iter().chain(c.iter()).all(|x| x.is_finite()) {
            return None;
        }
        // β = b / b_j, γ = c / c_k (zero on the locked coordinate).
        let (bj, ck) = (1.0 / b[j], 1.0 / c[kx]);
        let mut beta = [0.0; N];
        let mut gamma = [0.0; N];
        let mut colocated = j == kx;
        for i in 0..N {
            if Some(i) != locked {
                beta[i] = b[i] * bj;
                gamma[i] = c[i] * ck;
                colocated &= (beta[i] - gamma[i]).abs() <= 1e-14;
            }
        }
        // The reduced pencil's mass, E = M − M e_k γᵀ − β e_jᵀ M + β γᵀ M_jk, in one pass.
        let m = self.m;
        let mjk = m[(j, kx)];
        let mut big_e = [[0.0; N]; N];
        for (i, row) in big_e.iter_mut().enumerate() {
            let (bi, mik) = (beta[i], m[(i, kx)]);
            for (l, x) in row.iter_mut().enumerate() {
                let gl = gamma[l];
                *x = m[(i, l)] - gl * mik - bi * m[(j, l)] + bi * gl * mjk;
            }
        }
        let e = |i: usize, l: usize| big_e[i][l];
        let r = Rigid::without(self.s.rigid, [locked, Some(j)]);
        let cc = Rigid::without(self.s.rigid, [locked, Some(kx)]);
        let a = condensed_matrix(&e, &r, &cc, self.s.flexible, &self.w, self.tol.singular)?;
        if colocated {
            return drop
                .iter()
                .all(Option::is_none)
                .then(|| colocated_spectrum(d, a, r.len, self.tol))?;
        }
        let lambda = two_sided(a, self.tol.max_iter.min(100 * NF.max(1)))?;
        let mut keep = [true; NF];
        let mut dropped = 0;
        for l in drop.into_iter().flatten() {
            let near = (0..NF)
                .filter(|&i| keep[i])
                .min_by(|&x, &y| (lambda[x] - l).norm().total_cmp(&(lambda[y] - l).norm()))?;
            keep[near] = false;
            dropped += 1;
        }
        let lambda = lambda
            .into_iter()
            .zip(keep)
            .filter(|(_, k)| *k)
            .map(|(z, _)| z);
        // The r.len zeros at the origin are exact (the condensation factors them out): none
        // of the others is taken for one by a threshold, whatever their spread.
        let mut sp = Spectrum::from_raw_with_origin(d, lambda, dropped, -1.0, self.tol);
        sp.at_origin = r.len;
        Some(sp)
    }
}

/// Spread of a non-colocated problem's `|λ|` above which [`two_sided`] solves it twice.
pub const WIDE: f64 = 1e6;

/// The `λ = s²` of a non-colocated condensed problem (`det(λ A + I) = 0`): the eigenvalues of `−A⁻¹`, whose large ones — the high zeros, small eigenvalues `μ` of `A`
/// — keep their relative accuracy, as in the generic `−(SMT)⁻¹ SKT`; an eigenvalue `λ`'s
/// relative error is then about `ε max|λ| / |λ|`. Where the zeros spread over more than
/// [`WIDE`] (the flexible joints' transfers, from a few rad/s to 1e5), the low ones come
/// from the eigenvalues `μ` of `A` itself (`λ = −1/μ`, relative error about
/// `ε |λ| / min|λ|`): each `λ` from the solve that is the more accurate for it, those below
/// the geometric mean of the extremes from the second. `None` if `A` is nearly singular
/// ([`NEAR_INFINITE`]: zeros near infinity) or a solve does not converge.
fn two_sided<const NF: usize>(a: [[f64; NF]; NF], max_iter: usize) -> Option<[Complex<f64>; NF]> {
    let mut hi = eigenvalues(inverse(a, NEAR_INFINITE)?, max_iter)?.map(|z| -z);
    let (lo_mod, hi_mod) = hi.iter().fold((f64::INFINITY, 0.0f64), |(l, h), z| {
        (l.min(z.norm()), h.max(z.norm()))
    });
    if hi_mod <= WIDE * lo_mod {
        return Some(hi);
    }
    sort_by_modulus(&mut hi);
    let mut lo = eigenvalues(a, max_iter)?.map(|mu| -mu.inv());
    sort_by_modulus(&mut lo);
    let split = lo_mod.sqrt() * hi_mod.sqrt();
    for (h, l) in hi.iter_mut().zip(lo) {
        if h.norm() < split && l.is_finite() {
            *h = l;
        }
    }
    Some(hi)
}

/// Sorts `z` by modulus, then imaginary part (a conjugate pair's members side by side, in the
/// same order in two solves of the same problem); insertion sort, `z` is small.
fn sort_by_modulus<const NF: usize>(z: &mut [Complex<f64>; NF]) {
    let key = |z: &Complex<f64>| (z.norm(), z.im);
    for i in 1..NF {
        let mut j = i;
        while j > 0 && key(&z[j]).partial_cmp(&key(&z[j - 1])) == Some(core::cmp::Ordering::Less) {
            z.swap(j - 1, j);
            j -= 1;
        }
    }
}

/// True if `v` is exactly a multiple of the unit vector on coordinate `i`.
pub(crate) fn unit_on<const N: usize>(v: &SVector<f64, N>, i: usize) -> bool {
    v[i] != 0.0 && v.iter().enumerate().all(|(k, x)| k == i || *x == 0.0)
}

/// The zero sets with the locked cases (everything of the data sheet but the free modes) on
/// the condensed path, each eigenproblem solved once: when the inputs and outputs of the
/// joints are unit vectors on their coordinates (checked), the free modes with joint 1 (2)
/// locked *are* the nj11 (nj22) problem and the colocated zeros of both locked cases are one
/// both-joints-locked problem. `None` if the structure does not apply.
pub fn zero_sets<const N: usize, const N1: usize, const N2: usize, const NF: usize>(
    sys: &TwoJointSystem<Const<N>>,
    s: &Structure<'_, NF>,
    tol: &Tolerances,
) -> Option<ZeroSets<Const<N1>, Const<N2>>> {
    const { assert!(N1 + 1 == N && N2 + 2 == N) };
    let pb = Problems::new(sys, s, [None, None], tol)?;
    Some(zero_sets_with(sys, &pb, false)?.1)
}

impl<'a, const N: usize, const NF: usize> Problems<'a, N, NF> {
    /// The problems of `sys` with structure `s`; `None` if its stiffness lacks it.
    fn new(
        sys: &'a TwoJointSystem<Const<N>>,
        s: &'a Structure<'a, NF>,
        moved: [Option<(SVector<f64, N>, f64)>; 2],
        tol: &'a Tolerances,
    ) -> Option<Self> {
        Some(Problems {
            moved,
            ..Self::of(&sys.mass, &sys.stiffness, s, tol)?
        })
    }

    /// The problems of `(m, k)` with structure `s` (no motor moved); `None` if `k` lacks it.
    pub(crate) fn of(
        m: &'a SMatrix<f64, N, N>,
        k: &SMatrix<f64, N, N>,
        s: &'a Structure<'a, NF>,
        tol: &'a Tolerances,
    ) -> Option<Self> {
        Some(Problems {
            m,
            s,
            w: scaling(m, k, s)?,
            tol,
            moved: [None, None],
        })
    }
}

/// The zero sets with the locked cases, and the free modes if `with_free`.
type Sets<const N: usize, const N1: usize, const N2: usize> =
    (Option<Spectrum<Const<N>>>, ZeroSets<Const<N1>, Const<N2>>);

fn zero_sets_with<const N: usize, const N1: usize, const N2: usize, const NF: usize>(
    sys: &TwoJointSystem<Const<N>>,
    pb: &Problems<'_, N, NF>,
    with_free: bool,
) -> Option<Sets<N, N1, N2>> {
    let [b1, b2] = &sys.inputs;
    let [c1, c2, cw] = &sys.outputs;
    let [j1, j2] = sys.joints;
    let (d, d1, d2) = (Const::<N>, Const::<N1>, Const::<N2>);
    let unit1 = unit_on(b1, j1) && unit_on(c1, j1);
    let unit2 = unit_on(b2, j2) && unit_on(c2, j2);
    let (all, l1, l2, l12) = (
        [None, None],
        [Some(j1), None],
        [Some(j2), None],
        [Some(j1), Some(j2)],
    );
    let free;
    let (nj11, locked1_free, nj22, locked2_free, locked1_col, locked2_col);
    if unit1 && unit2 {
        // Every colocated problem is a free-mode one: solved together.
        let (f, [m1, m2, m12]) = if with_free {
            let [f, m1, m2, m12] = pb.free_mu([all, l1, l2, l12])?;
            (Some(f), [m1, m2, m12])
        } else {
            (None, pb.free_mu([l1, l2, l12])?)
        };
        free = f.map(|(mu, p)| mu_spectrum(d, mu, p, pb.tol));
        let x = mu_spectrum(d1, m1.0, m1.1, pb.tol);
        (nj11, locked1_free) = (x.clone(), x);
        let x = mu_spectrum(d1, m2.0, m2.1, pb.tol);
        (nj22, locked2_free) = (x.clone(), x);
        let x = mu_spectrum(d2, m12.0, m12.1, pb.tol);
        (locked1_col, locked2_col) = (x.clone(), x);
    } else {
        free = if with_free {
            Some(pb.free(all, d)?)
        } else {
            None
        };
        (nj11, locked1_free) = if unit1 {
            let x = pb.free(l1, d1)?;
            (x.clone(), x)
        } else {
            (pb.zeros(None, b1, c1, d1)?, pb.free(l1, d1)?)
        };
        (nj22, locked2_free) = if unit2 {
            let x = pb.free(l2, d1)?;
            (x.clone(), x)
        } else {
            (pb.zeros(None, b2, c2, d1)?, pb.free(l2, d1)?)
        };
        (locked1_col, locked2_col) = (
            pb.zeros(Some(j1), b2, c2, d2)?,
            pb.zeros(Some(j2), b1, c1, d2)?,
        );
    }
    Some((
        free,
        ZeroSets {
            zeros: [
                nj11,
                pb.transfer(None, (b2, 1), (c1, Some(0)), d1)?,
                nj22,
                pb.transfer(None, (b1, 0), (cw, None), d1)?,
                pb.transfer(None, (b2, 1), (cw, None), d1)?,
            ],
            locked1: Locked {
                free_modes: locked1_free,
                colocated: locked1_col,
                tip: pb.transfer(Some(j1), (b2, 1), (cw, None), d2)?,
            },
            locked2: Locked {
                free_modes: locked2_free,
                colocated: locked2_col,
                tip: pb.transfer(Some(j2), (b1, 0), (cw, None), d2)?,
            },
        },
    ))
}

/// The data sheet on the condensed path; `None` if the structure does not apply.
pub fn datasheet<const N: usize, const N1: usize, const N2: usize, const NF: usize>(
    sys: &TwoJointSystem<Const<N>>,
    s: &Structure<'_, NF>,
    tol: &Tolerances,
) -> Option<DataSheet<Const<N>, Const<N1>, Const<N2>>> {
    sheet_of(sys, sys, s, [None, None], tol)
}

/// The data sheet of `model` from the problems of `solved` (the same system in other
/// coordinates, or itself) on the condensed path with structure `s`.
fn sheet_of<const N: usize, const N1: usize, const N2: usize, const NF: usize>(
    solved: &TwoJointSystem<Const<N>>,
    model: &TwoJointSystem<Const<N>>,
    s: &Structure<'_, NF>,
    moved: [Option<(SVector<f64, N>, f64)>; 2],
    tol: &Tolerances,
) -> Option<DataSheet<Const<N>, Const<N1>, Const<N2>>> {
    const { assert!(N1 + 1 == N && N2 + 2 == N) };
    let pb = Problems::new(solved, s, moved, tol)?;
    let (free_modes, z) = zero_sets_with::<N, N1, N2, NF>(solved, &pb, true)?;
    Some(DataSheet::from_parts(free_modes?, z, model))
}

/// The two joints' change of coordinates to their deflections ([`Deflection`]).
pub type JointDeflection<const NF: usize> = Deflection<2, NF>;

/// `sys` in the coordinates of `d` (motors and joint deflections): M and K by congruence, the
/// inputs and outputs transformed, the same coordinate indices.
pub fn deflected<const N: usize, const NF: usize>(
    sys: &TwoJointSystem<Const<N>>,
    d: &JointDeflection<NF>,
) -> TwoJointSystem<Const<N>> {
    let [b1, b2] = &sys.inputs;
    let [c1, c2, c3] = &sys.outputs;
    TwoJointSystem {
        mass: d.matrix(&sys.mass),
        stiffness: d.matrix(&sys.stiffness),
        inputs: [d.vector(b1), d.vector(b2)],
        outputs: [d.vector(c1), d.vector(c2), d.vector(c3)],
        joints: sys.joints,
        angles: sys.angles,
    }
}

/// Free modes of a model with flexible joints on the condensed path, in the coordinates of
/// `d` (the shapes brought back); `None` where [`free_modes`] refuses.
pub fn free_modes_deflected<const N: usize, const NF: usize>(
    m: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, N, N>,
    d: &JointDeflection<NF>,
    tol: &Tolerances,
) -> Option<FreeModes<Const<N>>> {
    let mut fm = free_modes(&d.matrix(m), &d.matrix(k), &d.structure(), tol)?;
    d.back(&mut fm.shapes);
    Some(fm)
}

/// The zero sets with the locked cases of a model with flexible joints, on the condensed path
/// in the coordinates of `d` (locking a joint locks its motor, a coordinate both forms share).
pub fn zero_sets_deflected<const N: usize, const N1: usize, const N2: usize, const NF: usize>(
    sys: &TwoJointSystem<Const<N>>,
    d: &JointDeflection<NF>,
    tol: &Tolerances,
) -> Option<ZeroSets<Const<N1>, Const<N2>>> {
    const { assert!(N1 + 1 == N && N2 + 2 == N) };
    let t = deflected(sys, d);
    let s = d.structure();
    let pb = Problems::new(&t, &s, moved_motors(sys, d), tol)?;
    Some(zero_sets_with(&t, &pb, false)?.1)
}

/// Per joint of `sys` whose motor is isolated ([`isolated_motor`]) and carries its torque
/// and its encoder: the link angle's vector in the coordinates of `d` and the `s²` it adds.
fn moved_motors<const N: usize, const NF: usize>(
    sys: &TwoJointSystem<Const<N>>,
    d: &JointDeflection<NF>,
) -> [Option<(SVector<f64, N>, f64)>; 2] {
    core::array::from_fn(|j| {
        let (motor, angle) = (sys.joints[j], sys.angles[j]);
        if !(unit_on(&sys.inputs[j], motor) && unit_on(&sys.outputs[j], motor)) {
            return None;
        }
        let l = isolated_motor(&sys.mass, &sys.stiffness, motor, angle)?;
        let mut e = SVector::<f64, N>::zeros();
        e[angle] = 1.0;
        Some((d.vector(&e), l))
    })
}

/// The data sheet of a model with flexible joints on the condensed path in the coordinates
/// of `d` (its inertias seen from the joints read on `sys` itself).
pub fn datasheet_deflected<const N: usize, const N1: usize, const N2: usize, const NF: usize>(
    sys: &TwoJointSystem<Const<N>>,
    d: &JointDeflection<NF>,
    tol: &Tolerances,
) -> Option<DataSheet<Const<N>, Const<N1>, Const<N2>>> {
    sheet_of(
        &deflected(sys, d),
        sys,
        &d.structure(),
        moved_motors(sys, d),
        tol,
    )
}
