//! The exact distributed-parameter model: every link an Euler–Bernoulli beam, solved in the
//! frequency domain with the closed-form **dynamic stiffness** of uniform beams. It is the
//! truth the discretising techniques (fictitious joints, …) converge to as their count grows.
//!
//! # The linear model
//!
//! About a configuration (θ2 any angle) at rest, gravity-free, the arm is a planar frame in an
//! inertial plane. Each link is **inextensible**: its axial displacement `U` is one number
//! for the whole link, its transverse displacement `w(x, t)` obeys `EI w'''' + μ ẅ = 0` on the
//! flexible length (no rotary inertia, no shear: Euler–Bernoulli). The rigid yokes and the
//! local bodies ride rigidly on the beam end (or the beam point) they are fixed to, with their
//! mass `m` at the offset `(dx, y)` from it and their inertia `I` about their centre of mass:
//! `m [[1, 0, −y], [0, 1, dx], [−y, dx, dx² + y²]] + I e_φ e_φᵀ` on `(U, w, φ)`. Bodies inside
//! the flexible length split the beam into segments with a node under them. Rotor k turns at
//! `r θ̇k` (`r = ±N`) relative to its carrier — the base, or the distal end of link k−1 — so
//! its kinetic energy is `½ J (φ̇_carrier + r θ̇k)²`: `r² J` on θk, `r J` coupling θk to the
//! carrier rotation and `J` on the carrier rotation. This is exactly the rigid-body modelling of
//! `modelgen::technique::chain` (rotor, yokes, bodies), so the fictitious joints converge to
//! these values.
//!
//! **Coordinates** `q`: for each link, the joint angle θk (relative), then the transverse
//! displacement and the rotation (absolute) of every beam node after the root. The root node
//! of link k and `U_k` follow from the joint: the joint point moves with the distal end of
//! link k−1 (its tip yoke is rigid), `U_k` and the root displacement are that motion projected
//! on link k's axis and normal (this is where θ2 ≠ 0 couples bending of link 1 with the
//! axial motion of link 2), and the root rotation is the carrier rotation plus θk. The torque
//! Γk is the generalised force on θk; encoders read θk; the gyrometer of link k reads the
//! rotation of its distal end (the last node). Any serial chain the spec describes is built
//! this way, one link after the other, at any configuration.
//!
//! A `tip_position` sensor reads, as in `modelgen`'s techniques, the linearised displacement of
//! the link's distal end (the end of its tip yoke) normal to the link's undeformed direction:
//! `y = w + b φ` at the last node, `b` the tip yoke length. On a link such a sensor reads, `y`
//! replaces `w` as the last node's coordinate (`w = y − b φ`): a unimodular change of
//! coordinates, so `D(λ)` stays symmetric, its determinant and its inertia (the
//! Wittrick–Williams count) are unchanged, and the transfer to the tip position is a minor of
//! `D` like every other. A torquemeter reads a joint spring: rigid joints have none, and a
//! transfer to one is refused naming the sensor.
//!
//! # Dynamic stiffness
//!
//! With `λ = −s²` (`λ = ω²` on the imaginary axis `s = jω`, `λ = −σ²` on the real axis
//! `s = σ`) and `x = βl`, `x⁴ = μ λ l⁴ / EI`, the uniform beam on `(w₁, φ₁, w₂, φ₂)` has
//!
//! ```text
//!            EI   ⎡ x³(cS + sC)/l³   x² sS/l²       −x³(S + s)/l³   x²(C − c)/l²  ⎤
//! D(λ) =  ─────── ⎢                  x (sC − cS)/l  −x²(C − c)/l²   x (S − s)/l   ⎥
//!         1 − cC  ⎢                                  x³(cS + sC)/l³  −x² sS/l²     ⎥
//!                 ⎣  sym.                                            x (sC − cS)/l ⎦
//! ```
//!
//! (`c, s = cos x, sin x`, `C, S = cosh x, sinh x`). Every entry is an analytic function of
//! `x⁴`, so any fourth root serves; the principal one has `Re x ≥ |Im x|`. Evaluated as
//! written it overflows and cancels for large `|x|`; here every trigonometric factor is divided
//! by `cosh(Im x)` and every hyperbolic one by `cosh(Re x)` (e.g. `cos x / cosh(Im x) =
//! cos a − j sin a tanh b`), which leaves bounded numbers for any `x` and both signs of `λ`
//! (`λ < 0`: `x = α(1 + j)`, the functions `e^{±αξ} cos αξ, e^{±αξ} sin αξ`). For `|x| < 1`
//! the entries are power series in `x⁴` (no cancellation near `λ = 0`); `D(0)` is the static
//! stiffness and `−D'(0)` the consistent mass matrix (tested).
//!
//! The global matrix is `D(λ) = Σ Tₑᵀ Dₑ(λ) Tₑ − λ M_rigid` in the coordinates `q`.
//!
//! # Roots
//!
//! - **Free modes, locked-joint modes, colocated zeros** (θk/Γk: the modes with joint k
//!   locked) are eigenproblems of symmetric `D(λ)`, `λ > 0`. The **Wittrick–Williams**
//!   algorithm counts them exactly: the number of eigenvalues below `λ` is
//!   `J₀(λ) + s{D(λ)}`, `s{}` the number of negative eigenvalues of `D(λ)`, `J₀` the number of
//!   clamped-clamped modes of the segments below `λ` (`i − (1 − (−1)ⁱ sgn(1 − cos x cosh x))/2`,
//!   `i = ⌊x/π⌋`). Each eigenvalue is isolated and refined by bisection on that count (to
//!   `1e-13` relative in ω): no root is missed or duplicated, multiplicities included.
//! - **Non-colocated zeros** (θi/Γj, ω/Γj): `s` is a zero when some `q` has output `q_k = 0`
//!   and `D q = Γ e_j`, i.e. when the minor of `D` without row `j` and column `k` is singular.
//!   `F(λ) = det(minor) · Π dₑ(λ)`, `dₑ = (1 − cos x cosh x)/x⁴` (the segments' clamped-clamped
//!   characteristic functions, which cancel the poles of `Dₑ`), is an **entire** function of
//!   `λ`, real on the real axis. Its sign is scanned on both semi-axes (`λ = ω² > 0`: zeros
//!   `±jω`; `λ = −σ² < 0`: real, non-minimum-phase zeros `±σ`) and every bracket refined by
//!   Brent's method (to `1e-13` relative). The result is checked against an independent count:
//!   the **argument principle**, the winding number of `F` on the circle `|λ| = R` (minus the
//!   one on a tiny circle round the origin), which counts every zero inside, complex ones too.
//!   A scan that found fewer is repeated on finer grids; zeros still missing are off both axes
//!   (complex quadruples `±a ± bj`) and are located by recursive subdivision of the upper half
//!   λ-plane with the same winding count, then refined by the secant method on `F`.
//!   The evaluation divides `F` by a positive real scale (`Π cosh(Re x) cosh(Im x)`), which
//!   changes neither its sign nor its phase.
//!
//! The `K` lowest roots by modulus of each set are reported (the search radius grows until
//! `K` are inside it and then checked as above). Rigid-body roots (`|ω| < 1e-6 ×` the
//! beams' frequency scale) are left out, as in the data sheets of the other techniques.
//!
//! Rigid joints only (the flexible-joint motor coordinates are not modelled here).

use nalgebra::{Complex, DMatrix, SymmetricEigen};

use modelgen::ir::SensorKind;
use modelgen::{Arm, ParamValues};

use crate::analysis::datasheet::{Report, RootList};
use crate::analysis::roots::{Spectrum, Tolerances};
use crate::Error;

type C64 = Complex<f64>;

/// Why an exact root search failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ExactError {
    /// Fewer roots than asked for below the largest search radius.
    #[error("the exact root search found {found} roots of {set} below {radius:.3e} rad/s, {wanted} wanted")]
    TooFewRoots {
        /// The root set.
        set: String,
        /// Found.
        found: usize,
        /// Wanted.
        wanted: usize,
        /// Search radius, rad/s.
        radius: f64,
    },
    /// The real-axis scan and the winding count disagree even on the finest grid.
    #[error("the exact root search of {set} is inconsistent: {found} roots found, the argument principle counts {counted} below {radius:.3e} rad/s")]
    Inconsistent {
        /// The root set.
        set: String,
        /// Found on the axes and off them.
        found: usize,
        /// Counted by the winding number.
        counted: usize,
        /// Search radius, rad/s.
        radius: f64,
    },
    /// The symmetric eigenvalue iteration of a count did not converge.
    #[error("the eigenvalue count at {0:.6e} rad/s did not converge")]
    NoConvergence(f64),
    /// A value is NaN or infinite (a non-physical parameter?).
    #[error("the dynamic stiffness is not finite at {0:.6e} rad/s (check the parameters)")]
    NotFinite(f64),
}

/// One uniform Euler–Bernoulli beam segment.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Link index.
    pub link: usize,
    /// Full-coordinate indices of `(w₁, φ₁, w₂, φ₂)`.
    dofs: [usize; 4],
    /// Length, m.
    pub length: f64,
    /// Bending stiffness EI, N m².
    pub ei: f64,
    /// Mass per unit length, kg/m.
    pub mu: f64,
}

/// Series of the beam functions in `z = x⁴` (`|x| < 1`): `[p1, p2, p3, q1, q2, q3, d]` with
/// `cS + sC = x p1`, `sS = x² p2`, `sC − cS = x³ p3`, `S + s = x q1`, `C − c = x² q2`,
/// `S − s = x³ q3`, `1 − cC = z d`.
fn beam_series(z: C64) -> [C64; 7] {
    // Inverse factorials 1/n!, n = 0 .. 35.
    let mut inv = [0.0f64; 36];
    inv[0] = 1.0;
    for n in 1..36 {
        inv[n] = inv[n - 1] / n as f64;
    }
    let mut out = [C64::new(0.0, 0.0); 7];
    let mut zk = C64::new(1.0, 0.0);
    for k in 0..8usize {
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        let p4 = 4f64.powi(k as i32);
        out[0] += zk * (sign * 2.0 * p4 * inv[4 * k + 1]);
        out[1] += zk * (sign * 2.0 * p4 * inv[4 * k + 2]);
        out[2] += zk * (sign * 4.0 * p4 * inv[4 * k + 3]);
        out[3] += zk * (2.0 * inv[4 * k + 1]);
        out[4] += zk * (2.0 * inv[4 * k + 2]);
        out[5] += zk * (2.0 * inv[4 * k + 3]);
        // d = Σ_{k≥1} (−1)^{k+1} 4^k z^{k−1} / (4k)!
        out[6] += zk * (sign * 4.0 * p4 * inv[4 * k + 4]);
        zk *= z;
    }
    out
}

impl Segment {
    /// `x⁴ = μ λ l⁴ / EI`.
    fn z(&self, lambda: C64) -> C64 {
        lambda * (self.mu * self.length.powi(4) / self.ei)
    }

    /// The 4×4 dynamic stiffness on `(w₁, φ₁, w₂, φ₂)` at `λ = −s²` and the normaliser
    /// `(1 − cos x cosh x) / (x⁴ cosh(Re x) cosh(Im x))` (a positive multiple of the entire
    /// function `dₑ(λ)` that cancels the poles of `D`).
    pub fn dynamic_stiffness(&self, lambda: C64) -> ([[C64; 4]; 4], C64) {
        let (l, ei) = (self.length, self.ei);
        let z = self.z(lambda);
        let x = z.sqrt().sqrt();
        // Entries as e11 = EI/l³ · f11 and so on.
        let (f11, f12, f22, f13, f14, f24, norm);
        if x.norm() < 1.0 {
            let [p1, p2, p3, q1, q2, q3, d] = beam_series(z);
            f11 = p1 / d;
            f12 = p2 / d;
            f22 = p3 / d;
            f13 = -q1 / d;
            f14 = q2 / d;
            f24 = q3 / d;
            let (a, b) = (x.re, x.im);
            norm = d / (a.cosh() * b.cosh());
        } else {
            let (a, b) = (x.re, x.im);
            let (ta, tb) = (a.tanh(), b.tanh());
            let (ha, hb) = (1.0 / a.cosh(), 1.0 / b.cosh());
            let (ca, sa, cb, sb) = (a.cos(), a.sin(), b.cos(), b.sin());
            // cos x / cosh b, sin x / cosh b, cosh x / cosh a, sinh x / cosh a.
            let c = C64::new(ca, -sa * tb);
            let s = C64::new(sa, ca * tb);
            let ch = C64::new(cb, ta * sb);
            let sh = C64::new(ta * cb, sb);
            let delta = C64::new(ha * hb, 0.0) - c * ch;
            let p1 = c * sh + s * ch;
            let p2 = s * sh;
            let p3 = s * ch - c * sh;
            let q1 = sh * hb + s * ha;
            let q2 = ch * hb - c * ha;
            let q3 = sh * hb - s * ha;
            let (x2, x3) = (x * x, x * x * x);
            f11 = x3 * p1 / delta;
            f12 = x2 * p2 / delta;
            f22 = x * p3 / delta;
            f13 = -x3 * q1 / delta;
            f14 = x2 * q2 / delta;
            f24 = x * q3 / delta;
            norm = delta / z;
        }
        let (k3, k2, k1) = (ei / l.powi(3), ei / (l * l), ei / l);
        let e11 = f11 * k3;
        let e12 = f12 * k2;
        let e22 = f22 * k1;
        let e13 = f13 * k3;
        let e14 = f14 * k2;
        let e24 = f24 * k1;
        let d = [
            [e11, e12, e13, e14],
            [e12, e22, -e14, e24],
            [e13, -e14, e11, -e12],
            [e14, e24, -e12, e22],
        ];
        (d, norm)
    }

    /// The consistent mass matrix `−D'(0)` of the segment, `μ l / 420 [...]`.
    pub fn consistent_mass(&self) -> [[f64; 4]; 4] {
        let l = self.length;
        let f = self.mu * l / 420.0;
        [
            [156.0 * f, 22.0 * l * f, 54.0 * f, -13.0 * l * f],
            [
                22.0 * l * f,
                4.0 * l * l * f,
                13.0 * l * f,
                -3.0 * l * l * f,
            ],
            [54.0 * f, 13.0 * l * f, 156.0 * f, -22.0 * l * f],
            [
                -13.0 * l * f,
                -3.0 * l * l * f,
                -22.0 * l * f,
                4.0 * l * l * f,
            ],
        ]
    }

    /// Number of clamped-clamped modes of the segment with `ω² < λ` (`λ > 0`), the `J₀` term of
    /// the Wittrick–Williams count.
    pub fn clamped_count(&self, lambda: f64) -> usize {
        if lambda <= 0.0 {
            return 0;
        }
        let x = (lambda * self.mu * self.length.powi(4) / self.ei)
            .sqrt()
            .sqrt();
        let i = (x / std::f64::consts::PI).floor();
        // sgn(1 − cos x cosh x) = sgn(sech x − cos x).
        let g = 1.0 / x.cosh() - x.cos();
        let sg = if g >= 0.0 { 1.0 } else { -1.0 };
        let parity = if (i as i64) % 2 == 0 { 1.0 } else { -1.0 };
        (i - (1.0 - parity * sg) / 2.0).max(0.0) as usize
    }

    /// Frequency at which `βl = 1`, rad/s.
    pub fn frequency_scale(&self) -> f64 {
        (self.ei / (self.mu * self.length.powi(4))).sqrt()
    }
}

/// Which rows and columns of `D(λ)` a root set needs: rows = columns for the eigenproblems
/// (free and locked modes, colocated zeros), a minor for the non-colocated zeros.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// Name, for messages.
    pub name: String,
    /// Kept rows (coordinate indices, ascending).
    pub rows: Vec<usize>,
    /// Kept columns.
    pub cols: Vec<usize>,
}

impl Problem {
    /// True for an eigenproblem of a symmetric matrix.
    pub fn is_symmetric(&self) -> bool {
        self.rows == self.cols
    }

    /// The column kept that is not a row (the input's coordinate of a transfer problem).
    fn rows_missing(&self, cols: &[usize]) -> Option<usize> {
        cols.iter().copied().find(|c| !self.rows.contains(c))
    }

    /// The row kept that is not a column (the output's coordinate of a transfer problem).
    fn cols_missing(&self, rows: &[usize]) -> Option<usize> {
        rows.iter().copied().find(|r| !self.cols.contains(r))
    }
}

/// The roots of one set: `±jω` pairs, `±σ` pairs, `±a ± bj` quadruples.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ExactRoots {
    /// ω of each imaginary pair, rad/s, ascending (repeated for multiple roots).
    pub imaginary: Vec<f64>,
    /// σ of each real pair, rad/s, ascending.
    pub real: Vec<f64>,
    /// `a + bj` (a, b > 0) of each complex quadruple.
    pub complex: Vec<C64>,
    /// Radius of the search, rad/s: every root of modulus below it was found.
    pub searched_to: f64,
}

impl ExactRoots {
    /// The roots as values of `s²` (`−ω²`, `σ²`, `(a ± bj)²`).
    pub fn s2(&self) -> Vec<C64> {
        let mut v: Vec<C64> = self
            .imaginary
            .iter()
            .map(|w| C64::new(-w * w, 0.0))
            .chain(self.real.iter().map(|s| C64::new(s * s, 0.0)))
            .collect();
        for c in &self.complex {
            let s2 = c * c;
            v.push(s2);
            v.push(s2.conj());
        }
        v
    }

    /// The set as the data sheet's root list (sorted by modulus).
    pub fn root_list(&self, tol: &Tolerances) -> RootList {
        let s2 = self.s2();
        let n = s2.len().max(1);
        // Every value is a root off the origin (the search starts above it): none is dropped.
        let sp = Spectrum::from_raw_with_origin(nalgebra::Dyn(n), s2.into_iter(), 0, -1.0, tol);
        RootList::from(&sp)
    }

    /// Keeps the `k` lowest entries by modulus (a quadruple is one entry).
    fn truncate(&mut self, k: usize) {
        let mut all: Vec<(f64, u8, C64)> = self
            .imaginary
            .iter()
            .map(|&w| (w, 0u8, C64::new(w, 0.0)))
            .chain(self.real.iter().map(|&s| (s, 1u8, C64::new(s, 0.0))))
            .chain(self.complex.iter().map(|&c| (c.norm(), 2u8, c)))
            .collect();
        all.sort_by(|a, b| a.0.total_cmp(&b.0));
        all.truncate(k);
        self.imaginary = all.iter().filter(|e| e.1 == 0).map(|e| e.0).collect();
        self.real = all.iter().filter(|e| e.1 == 1).map(|e| e.0).collect();
        self.complex = all.iter().filter(|e| e.1 == 2).map(|e| e.2).collect();
    }

    fn len(&self) -> usize {
        self.imaginary.len() + self.real.len() + self.complex.len()
    }

    /// Number of roots in the λ-plane (a quadruple is a conjugate pair of λ).
    fn lambda_count(&self) -> usize {
        self.imaginary.len() + self.real.len() + 2 * self.complex.len()
    }
}

/// Settings of the root search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Search {
    /// Relative precision of the roots in frequency.
    pub rel_tol: f64,
    /// Roots below `origin ×` the frequency scale are rigid-body roots (left out).
    pub origin: f64,
    /// Relative step of the real-axis scan at low frequency.
    pub step: f64,
    /// Step in `βl` of the real-axis scan at high frequency.
    pub beta_step: f64,
    /// Grid refinements (×4 each) tried when the scan and the winding count disagree.
    pub refinements: usize,
}

impl Default for Search {
    fn default() -> Self {
        Search {
            rel_tol: 1e-13,
            origin: 1e-6,
            step: 0.02,
            beta_step: 0.05,
            refinements: 3,
        }
    }
}

/// The exact model of an arm at given parameter values.
#[derive(Debug, Clone)]
pub struct ExactModel {
    /// Beam segments.
    pub segments: Vec<Segment>,
    /// For each segment, its four rows of `t` (full = t · q) as sparse `(q index, value)`.
    seg_t: Vec<[Vec<(usize, f64)>; 4]>,
    /// Rigid-body (yokes, bodies, rotors, axial beam) mass in `q`.
    mass_q: DMatrix<f64>,
    /// Consistent + rigid mass in `q` (`−D'(0)`).
    mass0_q: DMatrix<f64>,
    /// Names of the coordinates `q`.
    pub coordinates: Vec<String>,
    /// Index in `q` of each joint angle θk.
    pub theta: Vec<usize>,
    /// Index in `q` of the rotation of each link's distal end.
    pub tip_rotation: Vec<usize>,
    /// Index in `q` of the tip position of each link a `tip_position` sensor reads (the
    /// displacement of its distal end normal to the link), `None` for the others.
    pub tip_position: Vec<Option<usize>>,
    /// Rigid rotation of the arm about each joint (θk = 1, the rest rigid), in `q`.
    rigid_motion: Vec<Vec<f64>>,
    /// Frequency scale (smallest segment frequency at βl = 1), rad/s.
    pub scale: f64,
    /// Outputs: the sensor kinds, in the arm's order.
    pub sensors: Vec<SensorKind>,
    /// The sensors' names, in the arm's order.
    pub sensor_names: Vec<String>,
    /// The joints' names, from the base outwards.
    pub joint_names: Vec<String>,
    /// Configuration angle θ2, rad (0 for a one-link arm).
    pub theta2: f64,
    /// The spec file the arm was read from (for messages).
    source: std::path::PathBuf,
}

/// A linear form over `q`.
type Form = Vec<f64>;

/// The motion of a link's distal end, as linear forms over `q`: axial displacement, tip node
/// displacement and rotation, the link's axis and normal, and the tip yoke length `b` from
/// the tip node to the next joint.
struct DistalEnd {
    u: Form,
    w: Form,
    phi: Form,
    e: [f64; 2],
    n: [f64; 2],
    b: f64,
}

/// A finite, non-zero value (its phase is defined).
fn usable(f: C64) -> bool {
    f.norm() > 0.0 && f.re.is_finite() && f.im.is_finite()
}

fn axpy(y: &mut Form, a: f64, x: &Form) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

/// Where the coordinates sit. `q`, the model's coordinates: per link θk, then the transverse
/// displacement and rotation of every node after the root — except that on a link a
/// `tip_position` sensor reads, the last node's displacement coordinate is the displacement
/// of the link's distal end `y = w + b φ` (`b` the tip yoke length), so that the sensor reads
/// one coordinate. The full coordinates, in which the segments and the rigid masses are
/// written: per link the axial displacement `U`, `(w, φ)` of every node, θk.
struct Layout {
    /// Node abscissae per link (link frame): beam start, interior bodies, beam end.
    nodes: Vec<Vec<f64>>,
    /// Names of `q`.
    coordinates: Vec<String>,
    /// `q` index of each θk.
    theta: Vec<usize>,
    /// `q` index of the displacement of node i ≥ 1 of each link (its rotation is the next
    /// index); `usize::MAX` for the root node, which follows from the joint.
    q_node: Vec<Vec<usize>>,
    /// Per link: its last node's coordinate is the tip position `y`.
    tip_y: Vec<bool>,
    /// Full index of each link's `U`.
    f_u: Vec<usize>,
    /// Full index of `w` at each node (`φ` is the next index).
    f_node: Vec<Vec<usize>>,
    /// Full index of each θk.
    f_theta: Vec<usize>,
    /// Number of full coordinates.
    nf: usize,
}

impl Layout {
    fn new(arm: &Arm) -> Layout {
        let nodes = node_abscissae(arm);
        let tip_y: Vec<bool> = (0..arm.links.len())
            .map(|l| {
                arm.sensors
                    .iter()
                    .any(|s| matches!(s.kind, SensorKind::TipPosition { link } if link == l))
            })
            .collect();
        let mut lay = Layout {
            nodes: Vec::new(),
            coordinates: Vec::new(),
            theta: Vec::new(),
            q_node: Vec::new(),
            tip_y,
            f_u: Vec::new(),
            f_node: Vec::new(),
            f_theta: Vec::new(),
            nf: 0,
        };
        for (l, xs) in nodes.iter().enumerate() {
            lay.theta.push(lay.coordinates.len());
            lay.coordinates.push(format!("theta{}", l + 1));
            let mut qn = vec![usize::MAX];
            let name = &arm.links[l].name;
            for i in 1..xs.len() {
                qn.push(lay.coordinates.len());
                if lay.tip_y[l] && i == xs.len() - 1 {
                    lay.coordinates.push(format!("{name}.tip"));
                } else {
                    lay.coordinates.push(format!("{name}.w{i}"));
                }
                lay.coordinates.push(format!("{name}.phi{i}"));
            }
            lay.q_node.push(qn);
            lay.f_u.push(lay.nf);
            lay.nf += 1;
            let base = lay.nf;
            lay.f_node
                .push((0..xs.len()).map(|i| base + 2 * i).collect());
            lay.nf += 2 * xs.len();
            lay.f_theta.push(lay.nf);
            lay.nf += 1;
        }
        lay.nodes = nodes;
        lay
    }

    fn nq(&self) -> usize {
        self.coordinates.len()
    }

    fn unit(&self, i: usize) -> Form {
        let mut f = vec![0.0; self.nq()];
        f[i] = 1.0;
        f
    }

    /// Index of the last node of link `l`.
    fn last(&self, l: usize) -> usize {
        self.nodes[l].len() - 1
    }
}

/// Node abscissae per link (link frame): beam start, interior bodies, beam end.
fn node_abscissae(arm: &Arm) -> Vec<Vec<f64>> {
    arm.links
        .iter()
        .enumerate()
        .map(|(l, link)| {
            let (a, e) = (link.beam_start(), link.beam_end());
            let mut inner: Vec<f64> = arm
                .bodies
                .iter()
                .filter(|b| b.link == l && b.position[0] > a && b.position[0] < e)
                .map(|b| b.position[0])
                .collect();
            inner.sort_by(f64::total_cmp);
            inner.dedup();
            let mut xs = vec![a];
            xs.extend(inner);
            xs.push(e);
            xs
        })
        .collect()
}

/// The absolute direction of each link at the configuration, rad (the sum of the
/// configuration angles up to it).
fn link_angles(arm: &Arm, v: &[f64]) -> Vec<f64> {
    let mut alpha = 0.0;
    arm.joints
        .iter()
        .map(|j| {
            if let Some(id) = j.angle {
                alpha += v[id.0];
            }
            alpha
        })
        .collect()
}

/// The tip yoke length of a link (0 without one), m.
fn tip_yoke_length(link: &modelgen::ir::Link) -> f64 {
    link.tip_yoke.as_ref().map_or(0.0, |y| y.length)
}

/// The geometry (yoke lengths, body positions) is read from the spec; those runtime
/// parameters exist for the fictitious models (calibration), so a changed one is refused
/// rather than ignored. (`rotary_inertia_factor` is a fictitious-joints knob: the continuous
/// beam has none.)
fn check_geometry(arm: &Arm, v: &[f64]) -> Result<(), Error> {
    if let Some((q, x)) = arm
        .params
        .iter()
        .zip(v)
        .find(|(q, x)| q.kind == modelgen::ir::ParamKind::Length && **x != q.default)
    {
        return Err(Error::Request(format!(
            "the exact technique takes the geometry from the spec: {} = {x} differs from the spec's {} (write it in the spec instead)",
            q.name, q.default
        )));
    }
    Ok(())
}

/// The full coordinates as linear forms over `q` (`full = t · q`), the `q` index of the
/// rotation of each link's distal end, and the position of each joint (and of the arm's end).
struct Kinematics {
    t: DMatrix<f64>,
    tip_rotation: Vec<usize>,
    joint_pos: Vec<[f64; 2]>,
}

/// The kinematics of the chain: the joint point of link k moves with the distal end of link
/// k−1 (its tip yoke rigid); `U_k` and the root displacement are that motion projected on link
/// k's axis and normal, the root rotation is the carrier rotation plus θk.
fn kinematics(arm: &Arm, lay: &Layout, angles: &[f64]) -> Kinematics {
    let nq = lay.nq();
    let zero = vec![0.0; nq];
    let mut rows: Vec<Form> = vec![zero.clone(); lay.nf];
    let mut prev: Option<DistalEnd> = None;
    let mut tip_rotation = Vec::new();
    let mut joint_pos = vec![[0.0f64, 0.0]];
    for (l, link) in arm.links.iter().enumerate() {
        let alpha = angles[l];
        let e = [alpha.cos(), alpha.sin()];
        let n = [-alpha.sin(), alpha.cos()];
        let (carrier, dp) = match &prev {
            None => (zero.clone(), [zero.clone(), zero.clone()]),
            Some(d) => {
                let (mut dx, mut dy) = (zero.clone(), zero.clone());
                let mut wt = d.w.clone();
                axpy(&mut wt, d.b, &d.phi);
                axpy(&mut dx, d.e[0], &d.u);
                axpy(&mut dy, d.e[1], &d.u);
                axpy(&mut dx, d.n[0], &wt);
                axpy(&mut dy, d.n[1], &wt);
                (d.phi.clone(), [dx, dy])
            }
        };
        let mut phi0 = carrier;
        phi0[lay.theta[l]] += 1.0;
        let mut u = zero.clone();
        axpy(&mut u, e[0], &dp[0]);
        axpy(&mut u, e[1], &dp[1]);
        let mut w0 = zero.clone();
        axpy(&mut w0, n[0], &dp[0]);
        axpy(&mut w0, n[1], &dp[1]);
        axpy(&mut w0, link.beam_start(), &phi0);
        rows[lay.f_u[l]] = u.clone();
        rows[lay.f_node[l][0]] = w0;
        rows[lay.f_node[l][0] + 1] = phi0;
        for i in 1..lay.nodes[l].len() {
            rows[lay.f_node[l][i]] = lay.unit(lay.q_node[l][i]);
            rows[lay.f_node[l][i] + 1] = lay.unit(lay.q_node[l][i] + 1);
        }
        rows[lay.f_theta[l]] = lay.unit(lay.theta[l]);
        let last = lay.last(l);
        let b = tip_yoke_length(link);
        if lay.tip_y[l] {
            // w = y − b φ at the last node.
            axpy(
                &mut rows[lay.f_node[l][last]],
                -b,
                &lay.unit(lay.q_node[l][last] + 1),
            );
        }
        tip_rotation.push(lay.q_node[l][last] + 1);
        prev = Some(DistalEnd {
            u,
            w: rows[lay.f_node[l][last]].clone(),
            phi: lay.unit(lay.q_node[l][last] + 1),
            e,
            n,
            b,
        });
        let pl = joint_pos[l];
        let tl = link.total_length();
        joint_pos.push([pl[0] + tl * e[0], pl[1] + tl * e[1]]);
    }
    Kinematics {
        t: DMatrix::from_fn(lay.nf, nq, |i, j| rows[i][j]),
        tip_rotation,
        joint_pos,
    }
}

/// The beam segments: each link's flexible length cut at its nodes.
fn segments(arm: &Arm, v: &[f64], lay: &Layout) -> Vec<Segment> {
    let mut segments = Vec::new();
    for (l, link) in arm.links.iter().enumerate() {
        let (ei, mu) = (v[link.ei.0], v[link.mass.0] / link.length);
        let (xs, f) = (&lay.nodes[l], &lay.f_node[l]);
        for i in 0..xs.len() - 1 {
            segments.push(Segment {
                link: l,
                dofs: [f[i], f[i] + 1, f[i + 1], f[i + 1] + 1],
                length: xs[i + 1] - xs[i],
                ei,
                mu,
            });
        }
    }
    segments
}

/// The rigid mass in the full coordinates: each beam's axial translation (inextensible), the
/// yokes and bodies riding on the beam node they are fixed to, the rotors
/// (`½ J (φ̇_carrier + r θ̇k)²`).
fn rigid_mass(arm: &Arm, v: &[f64], lay: &Layout) -> DMatrix<f64> {
    let val = |id: modelgen::ir::ParamId| v[id.0];
    let mut mf = DMatrix::<f64>::zeros(lay.nf, lay.nf);
    for (l, link) in arm.links.iter().enumerate() {
        mf[(lay.f_u[l], lay.f_u[l])] += val(link.mass);
        let xs = &lay.nodes[l];
        let last = xs.len() - 1;
        let mut attach = |x: f64, y: f64, mass: f64, inertia: f64| {
            let i = if x <= xs[0] {
                0
            } else if x >= xs[last] {
                last
            } else {
                xs.iter().position(|&xn| xn == x).unwrap_or(0)
            };
            let dx = x - xs[i];
            let idx = [lay.f_u[l], lay.f_node[l][i], lay.f_node[l][i] + 1];
            let mb = [
                [mass, 0.0, -mass * y],
                [0.0, mass, mass * dx],
                [-mass * y, mass * dx, mass * (dx * dx + y * y) + inertia],
            ];
            for r in 0..3 {
                for c in 0..3 {
                    mf[(idx[r], idx[c])] += mb[r][c];
                }
            }
        };
        if let Some(y) = &link.root_yoke {
            attach(y.com, 0.0, val(y.mass), val(y.inertia));
        }
        if let Some(y) = &link.tip_yoke {
            attach(link.beam_end() + y.com, 0.0, val(y.mass), val(y.inertia));
        }
        for b in arm.bodies.iter().filter(|b| b.link == l) {
            attach(b.position[0], b.position[1], val(b.mass), val(b.inertia));
        }
        // Rotor of joint l: ½ J (φ̇_carrier + r θ̇)².
        let joint = &arm.joints[l];
        let j = val(joint.motor_inertia);
        let r = joint.rotor_direction * val(joint.gear_ratio);
        let th = lay.f_theta[l];
        mf[(th, th)] += j * r * r;
        if l > 0 {
            let carrier = lay.f_node[l - 1][lay.last(l - 1)] + 1;
            mf[(carrier, carrier)] += j;
            mf[(carrier, th)] += j * r;
            mf[(th, carrier)] += j * r;
        }
    }
    mf
}

/// The rigid mass plus every segment's consistent mass (`−D'(0)` in the full coordinates).
fn consistent_mass(mf: &DMatrix<f64>, segments: &[Segment]) -> DMatrix<f64> {
    let mut mc = mf.clone();
    for s in segments {
        let m = s.consistent_mass();
        for (r, &i) in s.dofs.iter().enumerate() {
            for (c, &k) in s.dofs.iter().enumerate() {
                mc[(i, k)] += m[r][c];
            }
        }
    }
    mc
}

/// The rigid rotation about each joint k (θk = 1, every other joint and the beams rigid) as
/// values of `q`: a node at `r` moves by `ẑ × (r − p_k)`, read along its link's normal.
fn rigid_motions(arm: &Arm, lay: &Layout, angles: &[f64], joint_pos: &[[f64; 2]]) -> Vec<Form> {
    (0..arm.links.len())
        .map(|k| {
            let mut q = vec![0.0; lay.nq()];
            q[lay.theta[k]] = 1.0;
            let pk = joint_pos[k];
            for (l, xs) in lay.nodes.iter().enumerate().skip(k) {
                let (e, n) = (
                    [angles[l].cos(), angles[l].sin()],
                    [-angles[l].sin(), angles[l].cos()],
                );
                for (i, &xn) in xs.iter().enumerate().skip(1) {
                    // The tip position coordinate is the distal end's, beyond the tip yoke.
                    let x = if lay.tip_y[l] && i == xs.len() - 1 {
                        xn + tip_yoke_length(&arm.links[l])
                    } else {
                        xn
                    };
                    let r = [joint_pos[l][0] + x * e[0], joint_pos[l][1] + x * e[1]];
                    let d = [-(r[1] - pk[1]), r[0] - pk[0]];
                    q[lay.q_node[l][i]] = d[0] * n[0] + d[1] * n[1];
                    q[lay.q_node[l][i] + 1] = 1.0;
                }
            }
            q
        })
        .collect()
}

impl ExactModel {
    /// Builds the exact model of `arm` at the parameter values `p` (rigid joints), for any
    /// serial chain the spec describes.
    pub fn new(arm: &Arm, p: &ParamValues) -> Result<Self, Error> {
        let v = p.as_slice();
        check_geometry(arm, v)?;
        let lay = Layout::new(arm);
        let angles = link_angles(arm, v);
        let kin = kinematics(arm, &lay, &angles);
        let segments = segments(arm, v, &lay);
        let mf = rigid_mass(arm, v, &lay);
        let t = &kin.t;
        let mass_q = t.transpose() * &mf * t;
        let mass0_q = t.transpose() * consistent_mass(&mf, &segments) * t;
        let rigid_motion = rigid_motions(arm, &lay, &angles, &kin.joint_pos);
        let scale = segments
            .iter()
            .map(Segment::frequency_scale)
            .fold(f64::INFINITY, f64::min);
        if !scale.is_finite() || mass_q.iter().any(|x| !x.is_finite()) {
            return Err(Error::Request(
                "the exact model needs finite, positive beam parameters".into(),
            ));
        }
        let seg_t = segments
            .iter()
            .map(|s| {
                s.dofs.map(|r| {
                    (0..lay.nq())
                        .filter_map(|j| {
                            let x = t[(r, j)];
                            (x != 0.0).then_some((j, x))
                        })
                        .collect()
                })
            })
            .collect();
        let tip_position = (0..arm.links.len())
            .map(|l| lay.tip_y[l].then(|| lay.q_node[l][lay.last(l)]))
            .collect();
        Ok(ExactModel {
            segments,
            seg_t,
            mass_q,
            mass0_q,
            theta2: arm
                .joints
                .get(1)
                .and_then(|j| j.angle)
                .map_or(0.0, |id| v[id.0]),
            coordinates: lay.coordinates,
            theta: lay.theta,
            tip_rotation: kin.tip_rotation,
            tip_position,
            rigid_motion,
            scale,
            sensors: arm.sensors.iter().map(|s| s.kind).collect(),
            sensor_names: arm.sensors.iter().map(|s| s.name.clone()).collect(),
            joint_names: arm.joints.iter().map(|j| j.name.clone()).collect(),
            source: arm.file.clone(),
        })
    }

    /// Number of coordinates `q`.
    pub fn n_coordinates(&self) -> usize {
        self.coordinates.len()
    }

    /// The dynamic stiffness matrix `D(λ)` in `q` and the product of the segment normalisers.
    pub fn dynamic_stiffness(&self, lambda: C64) -> (DMatrix<C64>, C64) {
        let mut d = self.mass_q.map(|m| C64::new(-m, 0.0) * lambda);
        let mut norm = C64::new(1.0, 0.0);
        for (si, s) in self.segments.iter().enumerate() {
            let (ds, ns) = s.dynamic_stiffness(lambda);
            norm *= ns;
            // Tₛᵀ Dₛ Tₛ with Tₛ the 4 rows of t.
            let ts = &self.seg_t[si];
            for a in 0..4 {
                for b in 0..4 {
                    let e = ds[a][b];
                    for &(i, x) in &ts[a] {
                        for &(j, y) in &ts[b] {
                            d[(i, j)] += e * (x * y);
                        }
                    }
                }
            }
        }
        (d, norm)
    }

    /// `D(λ)` at real `λ` (real symmetric).
    pub fn dynamic_stiffness_real(&self, lambda: f64) -> DMatrix<f64> {
        self.dynamic_stiffness(C64::new(lambda, 0.0))
            .0
            .map(|z| z.re)
    }

    /// The mass matrix at `λ = 0`, `−D'(0)` (consistent beam mass + rigid bodies + rotors).
    pub fn mass_at_zero(&self) -> &DMatrix<f64> {
        &self.mass0_q
    }

    /// The inertia seen from joint k with the rest of the arm rigid, kg m².
    pub fn rigid_inertia(&self, k: usize) -> f64 {
        let q = nalgebra::DVector::from_column_slice(&self.rigid_motion[k]);
        (q.transpose() * &self.mass0_q * &q)[(0, 0)]
    }

    /// The problem of the free modes with the joints `locked` (indices of joints).
    pub fn modes(&self, name: &str, locked: &[usize]) -> Problem {
        let keep: Vec<usize> = (0..self.n_coordinates())
            .filter(|i| !locked.iter().any(|&j| self.theta.get(j) == Some(i)))
            .collect();
        Problem {
            name: name.to_string(),
            rows: keep.clone(),
            cols: keep,
        }
    }

    /// The zeros of `q_output / Γ_input` (coordinate indices) with the joints `locked`.
    pub fn transfer(&self, name: &str, locked: &[usize], input: usize, output: usize) -> Problem {
        let base = self.modes(name, locked);
        Problem {
            name: name.to_string(),
            rows: base.rows.iter().copied().filter(|&i| i != input).collect(),
            cols: base.cols.iter().copied().filter(|&i| i != output).collect(),
        }
    }

    /// Wittrick–Williams: the number of eigenvalues `ω² < λ` of a symmetric problem.
    pub fn count_below(&self, p: &Problem, omega: f64) -> Result<usize, ExactError> {
        let mut lambda = omega * omega;
        for _ in 0..4 {
            let d = self.dynamic_stiffness_real(lambda);
            // Scaled to a unit diagonal (S D S, S diagonal and positive: the same inertia by
            // Sylvester's law), so that a small eigenvalue — a rigid mode's −λ J near λ = 0
            // next to a stiff link's huge entries — keeps its sign under round-off.
            let scale: Vec<f64> = p
                .rows
                .iter()
                .map(|&r| {
                    let v = d[(r, r)].abs();
                    if v > 0.0 && v.is_finite() {
                        1.0 / v.sqrt()
                    } else {
                        1.0
                    }
                })
                .collect();
            let sub = DMatrix::from_fn(p.rows.len(), p.cols.len(), |i, j| {
                d[(p.rows[i], p.cols[j])] * scale[i] * scale[j]
            });
            if sub.iter().all(|x| x.is_finite()) {
                let j0: usize = self.segments.iter().map(|s| s.clamped_count(lambda)).sum();
                let neg = if sub.nrows() == 0 {
                    0
                } else {
                    SymmetricEigen::try_new(sub, f64::EPSILON, 10_000)
                        .ok_or(ExactError::NoConvergence(omega))?
                        .eigenvalues
                        .iter()
                        .filter(|&&e| e < 0.0)
                        .count()
                };
                // Every unlocked joint is a rigid mode at λ = 0, below any ω > 0: the count is
                // at least their number, however round-off signs their tiny −λ J terms.
                let rigid = if omega > 0.0 { self.rigid_modes(p) } else { 0 };
                return Ok((j0 + neg).max(rigid));
            }
            // Exactly on a clamped-clamped pole: move off it.
            lambda *= 1.0 + 1e-14;
        }
        Err(ExactError::NotFinite(omega))
    }

    /// The number of rigid modes of a problem: one per unlocked joint (structural).
    pub fn rigid_modes(&self, p: &Problem) -> usize {
        self.unlocked(p).len()
    }

    /// The joints a problem leaves unlocked (their angle is a row or a column of it).
    fn unlocked(&self, p: &Problem) -> Vec<usize> {
        (0..self.theta.len())
            .filter(|&k| p.rows.contains(&self.theta[k]) || p.cols.contains(&self.theta[k]))
            .collect()
    }

    /// The order of the zero of `F` at `λ = 0` for a transfer problem, from the structure:
    /// `det D` has one zero per rigid mode there (`r`), and the transfer function
    /// `q_out / Γ_in` has a simple pole at `λ = 0` when the rigid residue
    /// `ψ_outᵀ (Ψᵀ M Ψ)⁻¹ ψ_in` (`Ψ` the rigid motions) is non-zero: `r − 1`; `r` when the
    /// residue vanishes (to round-off of its terms).
    pub fn zeros_at_origin(&self, p: &Problem) -> usize {
        let joints = self.unlocked(p);
        let r = joints.len();
        let input = p.rows_missing(&p.cols);
        let output = p.cols_missing(&p.rows);
        let (Some(i), Some(o)) = (input, output) else {
            return r;
        };
        if r == 0 {
            return 0;
        }
        let psi = DMatrix::from_fn(self.n_coordinates(), r, |a, b| {
            self.rigid_motion[joints[b]][a]
        });
        let mr = psi.transpose() * &self.mass0_q * &psi;
        let Some(inv) = mr.try_inverse() else {
            return r;
        };
        let (pi, po) = (psi.row(i).transpose(), psi.row(o).transpose());
        let rho = (po.transpose() * &inv * &pi)[(0, 0)];
        let size = po.norm() * inv.norm() * pi.norm();
        if rho.abs() > 1e-9 * size {
            r - 1
        } else {
            r
        }
    }

    /// `F(λ)` divided by a positive real scale: the determinant of the problem's matrix times
    /// the segment normalisers. Entire in `λ` up to that scale; real for real `λ`.
    pub fn characteristic(&self, p: &Problem, lambda: C64) -> C64 {
        let (d, norm) = self.dynamic_stiffness(lambda);
        let n = p.rows.len();
        if n == 0 {
            return norm;
        }
        let sub = DMatrix::from_fn(n, n, |i, j| d[(p.rows[i], p.cols[j])]);
        sub.determinant() * norm
    }

    /// The positive real scale `Π cosh(Re x) cosh(Im x)` that `characteristic` divides out.
    fn positive_scale(&self, lambda: C64) -> f64 {
        self.segments
            .iter()
            .map(|s| {
                let x = s.z(lambda).sqrt().sqrt();
                x.re.cosh() * x.im.cosh()
            })
            .product()
    }

    /// The entire function `F(λ)` itself (for the secant iteration off the axes).
    fn entire(&self, p: &Problem, lambda: C64) -> C64 {
        self.characteristic(p, lambda) * self.positive_scale(lambda)
    }

    /// The number of zeros of `F` inside `|λ| < radius²` (`radius` in rad/s), by the argument
    /// principle; `None` when the contour passes too close to a zero.
    pub fn winding_count(&self, p: &Problem, radius: f64) -> Option<usize> {
        let r = radius * radius;
        let at = |t: f64| self.characteristic(p, C64::from_polar(r, t));
        // F is real on the real axis and F(λ̄) = conj F(λ): the winding is twice the phase
        // change along the upper half circle, divided by 2π.
        let n0 = 128;
        let mut total = 0.0;
        let mut t0 = 0.0;
        let mut f0 = at(t0);
        if !usable(f0) {
            return None;
        }
        for k in 1..=n0 {
            let t1 = std::f64::consts::PI * k as f64 / n0 as f64;
            let f1 = at(t1);
            total += self.phase_change(&at, t0, f0, t1, f1, 0)?;
            t0 = t1;
            f0 = f1;
        }
        let w = total / std::f64::consts::PI;
        let rounded = w.round();
        ((w - rounded).abs() < 0.05 && rounded >= 0.0).then_some(rounded as usize)
    }

    /// Phase change of `f` from `t0` to `t1`, subdividing until each step is below π/4.
    #[allow(clippy::only_used_in_recursion)]
    fn phase_change(
        &self,
        f: &dyn Fn(f64) -> C64,
        t0: f64,
        f0: C64,
        t1: f64,
        f1: C64,
        depth: usize,
    ) -> Option<f64> {
        if !usable(f1) {
            return None;
        }
        let d = (f1 / f0).arg();
        if d.abs() <= std::f64::consts::FRAC_PI_4 {
            return Some(d);
        }
        if depth > 30 {
            return None;
        }
        let tm = 0.5 * (t0 + t1);
        let fm = f(tm);
        Some(
            self.phase_change(f, t0, f0, tm, fm, depth + 1)?
                + self.phase_change(f, tm, fm, t1, f1, depth + 1)?,
        )
    }

    /// The same winding count on a rectangle of the λ-plane (corners `lo`, `hi`).
    fn rectangle_count(&self, p: &Problem, lo: C64, hi: C64) -> Option<usize> {
        let corners = [lo, C64::new(hi.re, lo.im), hi, C64::new(lo.re, hi.im), lo];
        let mut total = 0.0;
        for w in corners.windows(2) {
            let (a, b) = (w[0], w[1]);
            let at = |t: f64| self.characteristic(p, a + (b - a) * t);
            let n0 = 32;
            let mut t0 = 0.0;
            let mut f0 = at(0.0);
            if !usable(f0) {
                return None;
            }
            for k in 1..=n0 {
                let t1 = k as f64 / n0 as f64;
                let f1 = at(t1);
                total += self.phase_change(&at, t0, f0, t1, f1, 0)?;
                t0 = t1;
                f0 = f1;
            }
        }
        let w = total / (2.0 * std::f64::consts::PI);
        let rounded = w.round();
        ((w - rounded).abs() < 0.05 && rounded >= 0.0).then_some(rounded as usize)
    }

    /// Eigenvalues (as ω, rad/s) of a symmetric problem with `origin < ω ≤ to`.
    fn eigen_roots(
        &self,
        p: &Problem,
        origin: f64,
        to: f64,
        s: &Search,
    ) -> Result<Vec<f64>, ExactError> {
        let n_lo = self.count_below(p, origin)?;
        let n_hi = self.count_below(p, to)?;
        let mut out = Vec::new();
        let mut lo_bound = origin;
        for k in n_lo + 1..=n_hi {
            // Smallest ω with count_below(ω) ≥ k lies in (lo, hi].
            let (mut lo, mut hi) = (lo_bound, to);
            while hi - lo > s.rel_tol * hi {
                let mid = if hi / lo > 4.0 {
                    (lo * hi).sqrt()
                } else {
                    0.5 * (lo + hi)
                };
                if self.count_below(p, mid)? >= k {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let w = 0.5 * (lo + hi);
            out.push(w);
            lo_bound = lo;
        }
        Ok(out)
    }

    /// Real value of `F` at `λ = sign · ν²`.
    fn axis_value(&self, p: &Problem, sign: f64, nu: f64) -> f64 {
        self.characteristic(p, C64::new(sign * nu * nu, 0.0)).re
    }

    /// The scan grid in ν from `from` to `to`.
    fn grid(&self, from: f64, to: f64, refine: f64, s: &Search) -> Vec<f64> {
        // x = βl = κ √ν for the segment with the largest κ.
        let kappa = 1.0 / self.scale.sqrt();
        let mut g = vec![from];
        let mut nu = from;
        while nu < to {
            let by_rel = nu * s.step / refine;
            let by_beta = 2.0 * nu.sqrt() * (s.beta_step / refine) / kappa;
            nu = (nu + by_rel.min(by_beta)).min(to);
            g.push(nu);
        }
        g
    }

    /// Roots of `F(sign · ν²)` for ν on `grid`: sign changes refined by Brent's method.
    fn axis_roots(&self, p: &Problem, sign: f64, grid: &[f64], s: &Search) -> Vec<f64> {
        let mut out = Vec::new();
        let mut prev = (grid[0], self.axis_value(p, sign, grid[0]));
        for &nu in &grid[1..] {
            let f = self.axis_value(p, sign, nu);
            if f == 0.0 {
                out.push(nu);
            } else if prev.1 != 0.0 && f.signum() != prev.1.signum() && f.is_finite() {
                out.push(brent(
                    |x| self.axis_value(p, sign, x),
                    prev.0,
                    nu,
                    prev.1,
                    f,
                    s.rel_tol,
                ));
            }
            prev = (nu, f);
        }
        out
    }

    /// Complex zeros (upper half λ-plane) inside the half disc `|λ| < r`, by recursive
    /// subdivision with the winding count and the secant method on `F`.
    fn complex_roots(&self, p: &Problem, r: f64, wanted: usize) -> Vec<C64> {
        let mut found: Vec<C64> = Vec::new();
        let eps = 1e-7 * r;
        let mut stack = vec![(C64::new(-r, eps), C64::new(r, r), 0usize)];
        while let Some((lo, hi, depth)) = stack.pop() {
            if found.len() >= wanted || depth > 40 {
                continue;
            }
            let Some(n) = self.rectangle_count(p, lo, hi) else {
                // A zero on the boundary: shift the box slightly.
                let dl = (hi - lo) * 1e-3;
                if depth < 40 {
                    stack.push((
                        lo - C64::new(dl.re, 0.0),
                        hi + C64::new(0.0, dl.im),
                        depth + 1,
                    ));
                }
                continue;
            };
            if n == 0 {
                continue;
            }
            let size = (hi - lo).norm();
            if n == 1 || size < 1e-9 * r {
                let mid = 0.5 * (lo + hi);
                if let Some(z) = secant(|l| self.entire(p, l), mid, mid + (hi - lo) * 0.1) {
                    if z.re >= lo.re && z.re <= hi.re && z.im >= lo.im && z.im <= hi.im {
                        if z.norm() < r {
                            found.push(z);
                        }
                        continue;
                    }
                }
                if size < 1e-9 * r {
                    continue;
                }
            }
            let mid = 0.5 * (lo + hi);
            stack.push((lo, mid, depth + 1));
            stack.push((C64::new(mid.re, lo.im), C64::new(hi.re, mid.im), depth + 1));
            stack.push((C64::new(lo.re, mid.im), C64::new(mid.re, hi.im), depth + 1));
            stack.push((mid, hi, depth + 1));
        }
        found
    }

    /// Every root of the problem with modulus below `radius` (rad/s).
    pub fn roots_below(
        &self,
        p: &Problem,
        radius: f64,
        s: &Search,
    ) -> Result<ExactRoots, ExactError> {
        let origin = s.origin * self.scale;
        if p.is_symmetric() {
            return Ok(ExactRoots {
                imaginary: self.eigen_roots(p, origin, radius, s)?,
                searched_to: radius,
                ..Default::default()
            });
        }
        // The zeros at λ = 0 are counted from the structure; the scan starts on the smallest
        // circle round the origin that resolves exactly them (on a tinier one, a stiff link's
        // round-off swamps F and its sign changes are noise).
        let at_origin = self.zeros_at_origin(p);
        let origin = self.inner_radius(p, origin, radius, at_origin)?;
        // Keep the contour away from roots: shift the radius if a root lies near it.
        let mut radius = radius;
        for _ in 0..8 {
            let Some(outer) = self.winding_count(p, radius) else {
                radius *= 1.0137;
                continue;
            };
            let counted = outer.saturating_sub(at_origin);
            let mut best = ExactRoots::default();
            // The axes on the scan grid, then the complex roots the winding count still
            // wants; the grid is refined only if the two together fall short (a close pair on
            // an axis with no sign change between grid points). Refining first, as when the
            // complex search came last, scanned 85 grids' worth whenever complex roots exist
            // (a folded arm, θ2 = 120°: 17 s for one data sheet in the test profile, 1 s now).
            for refine in 0..=s.refinements {
                let grid = self.grid(origin, radius, 4f64.powi(refine as i32), s);
                let mut roots = ExactRoots {
                    imaginary: self.axis_roots(p, 1.0, &grid, s),
                    real: self.axis_roots(p, -1.0, &grid, s),
                    complex: Vec::new(),
                    searched_to: radius,
                };
                let missing = counted.saturating_sub(roots.lambda_count());
                if missing > 0 {
                    let c = self.complex_roots(p, radius * radius, missing.div_ceil(2));
                    roots.complex = c
                        .iter()
                        .map(|l| {
                            let s = crate::analysis::roots::sqrt_s2(-*l);
                            C64::new(s.re.abs(), s.im.abs())
                        })
                        .collect();
                }
                let done = roots.lambda_count() >= counted;
                best = roots;
                if done {
                    break;
                }
            }
            if best.lambda_count() != counted {
                return Err(ExactError::Inconsistent {
                    set: p.name.clone(),
                    found: best.lambda_count(),
                    counted,
                    radius,
                });
            }
            return Ok(best);
        }
        Err(ExactError::Inconsistent {
            set: p.name.clone(),
            found: 0,
            counted: 0,
            radius,
        })
    }

    /// The smallest radius from `from` up (×2 steps, below `to`) on which the winding count of
    /// a transfer problem is exactly its `at_origin` structural zeros at `λ = 0`: no other
    /// zero lies inside it.
    fn inner_radius(
        &self,
        p: &Problem,
        from: f64,
        to: f64,
        at_origin: usize,
    ) -> Result<f64, ExactError> {
        let mut r = from;
        let mut last = None;
        while r < to {
            last = self.winding_count(p, r);
            if last == Some(at_origin) {
                return Ok(r);
            }
            if last.is_some_and(|n| n > at_origin) {
                break;
            }
            r *= 2.0;
        }
        Err(ExactError::Inconsistent {
            set: p.name.clone(),
            found: at_origin,
            counted: last.unwrap_or(0),
            radius: r,
        })
    }

    /// The `k` lowest roots (by modulus) of a problem: the search radius doubles until `k`
    /// are inside it.
    pub fn lowest_roots(
        &self,
        p: &Problem,
        k: usize,
        s: &Search,
    ) -> Result<ExactRoots, ExactError> {
        let mut radius = 4.0 * self.scale;
        for _ in 0..40 {
            let mut r = self.roots_below(p, radius, s)?;
            if r.len() >= k {
                r.truncate(k);
                return Ok(r);
            }
            radius *= 2.0;
        }
        Err(ExactError::TooFewRoots {
            set: p.name.clone(),
            found: 0,
            wanted: k,
            radius,
        })
    }

    /// Index in `q` of the coordinate an output sensor reads (encoders and tachometers: the
    /// joint angle; gyrometers: the rotation of the link's distal end; tip positions: the
    /// displacement of the link's distal end normal to the link, a coordinate of its own on
    /// every link a `tip_position` sensor of the arm reads). `None` for a torquemeter (rigid
    /// joints have no spring) and for a tip position no sensor of the arm reads.
    pub fn output_coordinate(&self, kind: SensorKind) -> Option<usize> {
        match kind {
            SensorKind::Encoder { joint } | SensorKind::Tachometer { joint } => {
                self.theta.get(joint).copied()
            }
            SensorKind::Gyrometer { link } => self.tip_rotation.get(link).copied(),
            SensorKind::TipPosition { link } => self.tip_position.get(link).copied().flatten(),
            SensorKind::Torquemeter { .. } => None,
        }
    }

    /// The coordinate sensor `o` (index in the arm's sensors) reads, or an error naming it.
    fn sensor_coordinate(&self, o: usize) -> Result<usize, Error> {
        let (kind, name) = self
            .sensors
            .get(o)
            .zip(self.sensor_names.get(o))
            .ok_or_else(|| Error::Request(format!("the arm has no sensor {}", o + 1)))?;
        self.output_coordinate(*kind).ok_or_else(|| {
            let why = match kind {
                SensorKind::Torquemeter { .. } => {
                    "a torquemeter reads a joint's spring, and the exact model's joints are rigid (no spring)"
                }
                _ => "the exact model does not read this sensor",
            };
            Error::Request(format!(
                "{}: sensor {name}: {why}",
                self.source.display()
            ))
        })
    }

    /// A joint's name (`joint k` past the arm's joints).
    fn joint_name(&self, j: usize) -> String {
        self.joint_names
            .get(j)
            .cloned()
            .unwrap_or_else(|| format!("joint {}", j + 1))
    }

    /// The data sheet (same sets as the other techniques), `k` roots per set.
    pub fn report(&self, k: usize, s: &Search, tol: &Tolerances) -> Result<Report, Error> {
        if self.theta.len() != 2 {
            return Err(Error::Request(format!(
                "the data sheet is defined for 2-joint arms; this arm has {}",
                self.theta.len()
            )));
        }
        let gyro = self
            .sensors
            .iter()
            .find_map(|&kind| match kind {
                SensorKind::Gyrometer { link: 1 } => self.output_coordinate(kind),
                _ => None,
            })
            .ok_or_else(|| {
                Error::Request(
                    "the data sheet needs an encoder (or tachometer) on each joint and a gyrometer on link 2: add [[sensor]] entries to the spec".into(),
                )
            })?;
        for j in 0..2 {
            if !self.sensors.iter().any(|&kind| {
                matches!(kind, SensorKind::Encoder { joint } | SensorKind::Tachometer { joint } if joint == j)
            }) {
                return Err(Error::Request(
                    "the data sheet needs an encoder (or tachometer) on each joint and a gyrometer on link 2: add [[sensor]] entries to the spec".into(),
                ));
            }
        }
        let (t1, t2) = (self.theta[0], self.theta[1]);
        let run = |p: Problem| -> Result<RootList, Error> {
            Ok(self.lowest_roots(&p, k, s)?.root_list(tol))
        };
        let free = run(self.modes("free modes", &[]))?;
        let nj11 = run(self.modes("nj11", &[0]))?;
        let nj22 = run(self.modes("nj22", &[1]))?;
        let both = run(self.modes("nj^l", &[0, 1]))?;
        let nj12 = run(self.transfer("nj12", &[], t2, t1))?;
        let ne1 = run(self.transfer("ne1", &[], t1, gyro))?;
        let ne2 = run(self.transfer("ne2", &[], t2, gyro))?;
        let ne2l = run(self.transfer("ne2 (joint 1 locked)", &[0], t2, gyro))?;
        let ne1l = run(self.transfer("ne1 (joint 2 locked)", &[1], t1, gyro))?;
        Ok(Report {
            technique: "exact".into(),
            per_link: 0,
            joints: modelgen::JointModel::Rigid,
            shapes: modelgen::Shapes::Free,
            reduction: None,
            tip_curvature: false,
            theta2_deg: crate::degrees(self.theta2),
            n_dof: 0,
            free_modes: free,
            zeros: [nj11.clone(), nj12, nj22.clone(), ne1, ne2],
            locked1: [nj11, both.clone(), ne2l],
            locked2: [nj22, both, ne1l],
            rigid_inertia: [self.rigid_inertia(0), self.rigid_inertia(1)],
            skeleton: None,
        })
    }
}

/// One root set of a chain's data sheet, as the exact model computes it: the free modes or
/// the zeros of one transfer, with some joints locked. Indices are the arm's: joints in spec
/// order, sensors in spec order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RootSet {
    /// Joints held fixed (their angle a constant).
    pub locked: Vec<usize>,
    /// `None`: the free modes; `Some((joint, sensor))`: the zeros of the transfer from the
    /// torque of `joint` to the sensor `sensor`.
    pub transfer: Option<(usize, usize)>,
}

impl ExactModel {
    /// The `k` lowest roots of each set, for any chain. A sensor that the exact model does not
    /// read is an error naming it.
    pub fn root_sets(
        &self,
        sets: &[RootSet],
        k: usize,
        s: &Search,
        tol: &Tolerances,
    ) -> Result<Vec<RootList>, Error> {
        sets.iter()
            .map(|set| {
                let locked: Vec<String> = set.locked.iter().map(|&j| self.joint_name(j)).collect();
                let with = if locked.is_empty() {
                    String::new()
                } else {
                    format!(" ({} locked)", locked.join(", "))
                };
                let problem = match set.transfer {
                    None => self.modes(&format!("free modes{with}"), &set.locked),
                    Some((j, o)) => {
                        let input = *self.theta.get(j).ok_or_else(|| {
                            Error::Request(format!("the arm has no joint {}", j + 1))
                        })?;
                        let output = self.sensor_coordinate(o)?;
                        if let Some(&l) = set.locked.iter().find(|&&l| {
                            self.theta.get(l).is_some_and(|&t| t == input || t == output)
                        }) {
                            return Err(Error::Request(format!(
                                "{}.torque → {}: joint {} is locked (its torque is no input, its angle no output)",
                                self.joint_name(j),
                                self.sensor_names[o],
                                self.joint_name(l)
                            )));
                        }
                        let name = format!(
                            "{}.torque → {}{with}",
                            self.joint_name(j),
                            self.sensor_names[o]
                        );
                        self.transfer(&name, &set.locked, input, output)
                    }
                };
                Ok(self.lowest_roots(&problem, k, s)?.root_list(tol))
            })
            .collect()
    }
}

/// Brent's method on `[a, b]` with `f(a) fa < 0`, to `rel` relative in x.
fn brent(f: impl Fn(f64) -> f64, a: f64, b: f64, fa: f64, fb: f64, rel: f64) -> f64 {
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    if fa.abs() < fb.abs() {
        std::mem::swap(&mut a, &mut b);
        std::mem::swap(&mut fa, &mut fb);
    }
    let (mut c, mut fc) = (a, fa);
    let mut mflag = true;
    let mut d = 0.0;
    for _ in 0..200 {
        if fb == 0.0 || (b - a).abs() <= rel * b.abs().max(a.abs()) {
            return b;
        }
        let mut s = if fa != fc && fb != fc {
            a * fb * fc / ((fa - fb) * (fa - fc))
                + b * fa * fc / ((fb - fa) * (fb - fc))
                + c * fa * fb / ((fc - fa) * (fc - fb))
        } else {
            b - fb * (b - a) / (fb - fa)
        };
        let lo = (3.0 * a + b) / 4.0;
        let between = if lo < b {
            s > lo && s < b
        } else {
            s > b && s < lo
        };
        let tol = rel * b.abs();
        if !between
            || (mflag && (s - b).abs() >= (b - c).abs() / 2.0)
            || (!mflag && (s - b).abs() >= (c - d).abs() / 2.0)
            || (mflag && (b - c).abs() < tol)
            || (!mflag && (c - d).abs() < tol)
        {
            s = 0.5 * (a + b);
            mflag = true;
        } else {
            mflag = false;
        }
        let fs = f(s);
        d = c;
        c = b;
        fc = fb;
        if fa * fs < 0.0 {
            b = s;
            fb = fs;
        } else {
            a = s;
            fa = fs;
        }
        if fa.abs() < fb.abs() {
            std::mem::swap(&mut a, &mut b);
            std::mem::swap(&mut fa, &mut fb);
        }
    }
    b
}

/// The secant method on an analytic function from `x0`, `x1`.
fn secant(f: impl Fn(C64) -> C64, x0: C64, x1: C64) -> Option<C64> {
    let (mut a, mut b) = (x0, x1);
    let (mut fa, mut fb) = (f(a), f(b));
    for _ in 0..100 {
        let den = fb - fa;
        if den.norm() == 0.0 || !den.re.is_finite() {
            return None;
        }
        let c = b - fb * (b - a) / den;
        if (c - b).norm() <= 1e-14 * c.norm() {
            return Some(c);
        }
        a = b;
        fa = fb;
        b = c;
        fb = f(b);
        if fb.norm() == 0.0 {
            return Some(b);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg() -> Segment {
        Segment {
            link: 0,
            dofs: [0, 1, 2, 3],
            length: 1.3,
            ei: 2.0,
            mu: 0.7,
        }
    }

    #[test]
    fn series_and_closed_form_agree_at_the_switch() {
        let s = seg();
        for arg in [0.0f64, 0.3, 0.785, 1.2, 2.0, 3.1] {
            // |x| just below and just above 1.
            for (r1, r2) in [(0.999_999, 1.000_001)] {
                let lam = |r: f64| {
                    let z = C64::from_polar(r.powi(4), arg);
                    z / (s.mu * s.length.powi(4) / s.ei)
                };
                let (d1, n1) = s.dynamic_stiffness(lam(r1));
                let (d2, n2) = s.dynamic_stiffness(lam(r2));
                for i in 0..4 {
                    for j in 0..4 {
                        let (a, b) = (d1[i][j], d2[i][j]);
                        assert!((a - b).norm() < 1e-5 * a.norm().max(1.0), "{i}{j} {a} {b}");
                    }
                }
                assert!((n1 - n2).norm() < 1e-5 * n1.norm());
            }
        }
    }

    #[test]
    fn static_limit_and_consistent_mass() {
        let s = seg();
        let (l, ei) = (s.length, s.ei);
        let k = [
            [12.0, 6.0 * l, -12.0, 6.0 * l],
            [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
            [-12.0, -6.0 * l, 12.0, -6.0 * l],
            [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
        ];
        let m = s.consistent_mass();
        let h = 1e-4;
        for sign in [1.0, -1.0] {
            let (d0, _) = s.dynamic_stiffness(C64::new(0.0, 0.0));
            let (dh, _) = s.dynamic_stiffness(C64::new(sign * h, 0.0));
            for i in 0..4 {
                for j in 0..4 {
                    let kij = k[i][j] * ei / l.powi(3);
                    assert!((d0[i][j].re - kij).abs() < 1e-12 * kij.abs().max(1.0));
                    let slope = -(dh[i][j].re - d0[i][j].re) / (sign * h);
                    assert!(
                        (slope - m[i][j]).abs() < 1e-6,
                        "{i}{j}: {slope} vs {}",
                        m[i][j]
                    );
                    assert!(dh[i][j].im.abs() < 1e-12 * dh[i][j].re.abs().max(1.0));
                }
            }
        }
    }

    #[test]
    fn negative_lambda_entries_are_real_and_bounded() {
        let s = seg();
        for lam in [-1.0, -1e3, -1e6, -1e12, 1e12] {
            let (d, n) = s.dynamic_stiffness(C64::new(lam, 0.0));
            for row in &d {
                for e in row {
                    assert!(e.re.is_finite());
                    assert!(e.im.abs() <= 1e-9 * e.re.abs().max(1e-300) + 1e-200, "{e}");
                }
            }
            assert!(n.re.is_finite() && n.im.abs() <= 1e-12 * n.re.abs());
        }
    }
}
