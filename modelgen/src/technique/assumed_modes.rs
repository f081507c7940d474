//! Technique 2, assumed modes (paper §2.2.3, §3.1 second bullet): each link's flexible segment
//! deflects as `w(ξ, t) = Σ_j φ_j(ξ) q_j(t)`, the `φ_j` the cantilever-free (clamped at the
//! segment root, free at its tip) modes of an ideal uniform Euler–Bernoulli beam of the
//! segment's length `L`:
//!
//! ```text
//! φ_j(ξ) = cosh β_j ξ − cos β_j ξ − σ_j (sinh β_j ξ − sin β_j ξ),
//! σ_j = (cosh β_j L + cos β_j L) / (sinh β_j L + sin β_j L),   cos β_j L cosh β_j L = −1
//! ```
//!
//! (`β_j L` = 1.8751…, 4.6941…, 7.8548…, solved by bracketed bisection to the last bit,
//! [`beta_l`]). This normalisation gives `φ_j(L) = ±2`. The hyperbolic terms are evaluated in
//! the form `cosh x − σ sinh x = ½ [(1 − σ) eˣ + (1 + σ) e⁻ˣ]` with `1 − σ` from its own
//! closed form, so nothing cancels catastrophically and any number of modes stays accurate.
//!
//! **Shape integrals, closed form** (from `φ'''' = β⁴ φ`, the clamped root and the free tip
//! `φ''(L) = φ'''(L) = 0`, integrating by parts): `∫φ_j = 2σ_j/β_j`, `∫ξφ_j = 2/β_j²`,
//! `∫φ_iφ_j = L δ_ij`, `∫φ_i''φ_j'' = β_j⁴ L δ_ij` (orthogonality: the stiffness block is
//! diagonal, as the paper says). `tests/tests/assumed_modes.rs` checks them against Gauss–Legendre
//! quadrature converged to round-off.
//!
//! The model itself is the deformable chain of [`super::deformable`] (relative coordinates:
//! `θ2` from the deformed tip of link 1; the paper's parametrisation, `θ2` from the undeformed
//! link 1 with the torque entering through link 1's tip slopes, is
//! [`paper_parametrisation`], the constant change of coordinates the paper applies). Rotor
//! inertias enter as extra mass-matrix terms (the paper's "modifying the mass matrix").
//!
//! Skeletons ([`Skeleton`]): `yokes`, the spec's yokes as rigid offsets and the shapes on the
//! flexible length; `rough`, the paper's (§3.5.3): the beam spans joint to joint (shapes of
//! that longer length, the link's flexible mass spread over it, EI unchanged), the yokes ride
//! on it as rigid bodies at their centres of mass.
//!
//! Shape families ([`Shapes`]): `free`, the cantilever-free modes above (the paper's); `loaded`,
//! the exact modes of the segment clamped at its root and carrying its tip load ([`TipLoad`],
//! [`LoadedMode`]: boundary conditions derived there), roots by [`loaded_beta_l`], integrals by
//! converged composite Gauss–Legendre. The links beyond the distal joint enter as a point mass
//! at the joint ([`LOADED_BEYOND`]).

use super::deformable::{self, beam_abscissae, beam_span, BeamLink, BeamPoint, ShapeSet};
use super::SymbolicModel;
use crate::error::Error;
use crate::ir::{Arm, JointModel, Shapes, Skeleton, Technique};
use crate::numeric::{bisect, gauss_legendre};

/// `β_k L`, the k-th (1-based) positive root of `cos x cosh x = −1` (clamped-free beam),
/// written `cos x + 1/cosh x = 0`; the root lies in `((k − 1)π, kπ)`, where that function
/// changes sign once. Bisection until the bracket stops shrinking: full precision.
pub fn beta_l(k: usize) -> f64 {
    let f = |x: f64| x.cos() + 2.0 * (-x).exp() / (1.0 + (-2.0 * x).exp());
    let k = k.max(1) as f64;
    bisect(
        f,
        (k - 1.0) * std::f64::consts::PI,
        k * std::f64::consts::PI,
    )
}

/// One cantilever-free mode of a uniform beam of length `L`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CantileverMode {
    /// β, 1/m.
    pub beta: f64,
    /// Beam length L, m.
    pub length: f64,
    /// σ.
    pub sigma: f64,
    /// `(1 − σ) e^{βL}`, kept separately so that `(1 − σ) e^{βξ}` does not overflow or cancel.
    d_scaled: f64,
}

impl CantileverMode {
    /// Mode `k` (1-based) of a beam of length `length`.
    pub fn new(k: usize, length: f64) -> Self {
        let b = beta_l(k);
        let eb = (-b).exp();
        // 1 − σ = (sinh b + sin b − cosh b − cos b)/(sinh b + sin b)
        //       = (sin b − cos b − e^{−b}) / (sinh b + sin b); times e^{b}:
        let d_scaled = 2.0 * (b.sin() - b.cos() - eb) / (1.0 - eb * eb + 2.0 * b.sin() * eb);
        CantileverMode {
            beta: b / length,
            length,
            sigma: 1.0 - d_scaled * eb,
            d_scaled,
        }
    }

    /// `(cosh x − σ sinh x, sinh x − σ cosh x)` at `x = βξ`, without cancellation.
    fn hyperbolic(&self, xi: f64) -> (f64, f64) {
        let x = self.beta * xi;
        let grow = 0.5 * self.d_scaled * (x - self.beta * self.length).exp(); // ½(1−σ)eˣ
        let decay = 0.5 * (1.0 + self.sigma) * (-x).exp(); // ½(1+σ)e⁻ˣ
        (grow + decay, grow - decay)
    }

    /// φ(ξ) and its first three derivatives.
    pub fn derivatives(&self, xi: f64) -> [f64; 4] {
        let (a, h) = self.hyperbolic(xi);
        let x = self.beta * xi;
        let (s, c) = x.sin_cos();
        let b = self.beta;
        [
            a - c + self.sigma * s,
            b * (h + s + self.sigma * c),
            b * b * (a + c - self.sigma * s),
            b * b * b * (h - s - self.sigma * c),
        ]
    }

    /// ∫₀ᴸ φ dξ = 2σ/β.
    pub fn int_phi(&self) -> f64 {
        2.0 * self.sigma / self.beta
    }

    /// ∫₀ᴸ ξ φ dξ = 2/β².
    pub fn int_xi_phi(&self) -> f64 {
        2.0 / (self.beta * self.beta)
    }

    /// ∫₀ᴸ φ² dξ = L.
    pub fn int_phi2(&self) -> f64 {
        self.length
    }

    /// ∫₀ᴸ φ''² dξ = β⁴ L.
    pub fn int_curv2(&self) -> f64 {
        self.beta.powi(4) * self.length
    }
}

/// The first `modes` cantilever-free shapes of a segment of length `length`, with their values
/// at the abscissae `points`.
pub fn shape_set(modes: usize, length: f64, points: &[f64]) -> ShapeSet {
    let m: Vec<CantileverMode> = (1..=modes)
        .map(|k| CantileverMode::new(k, length))
        .collect();
    let diag = |f: &dyn Fn(&CantileverMode) -> f64| -> Vec<Vec<f64>> {
        (0..modes)
            .map(|i| {
                (0..modes)
                    .map(|j| if i == j { f(&m[i]) } else { 0.0 })
                    .collect()
            })
            .collect()
    };
    let at = |xi: f64| beam_point(xi, m.iter().map(|s| s.derivatives(xi)));
    let (root, tip) = (at(0.0), at(length));
    ShapeSet {
        names: (1..=modes).map(|k| format!("mode{k}")).collect(),
        length,
        root_value: root.value,
        root_slope: root.slope,
        int_phi: m.iter().map(CantileverMode::int_phi).collect(),
        int_xi_phi: m.iter().map(CantileverMode::int_xi_phi).collect(),
        int_phi_phi: diag(&CantileverMode::int_phi2),
        int_curv: diag(&CantileverMode::int_curv2),
        tip_value: tip.value,
        tip_slope: tip.slope,
        at: points.iter().map(|&xi| at(xi)).collect(),
    }
}

/// Values and slopes of every shape at `xi`, from each shape's derivatives `[φ, φ′, φ″, φ‴]`.
fn beam_point(xi: f64, derivatives: impl Iterator<Item = [f64; 4]>) -> BeamPoint {
    let (value, slope) = derivatives.map(|d| (d[0], d[1])).unzip();
    BeamPoint { xi, value, slope }
}

/// The beam links of `arm` for `modes` cantilever-free modes per link on `skeleton`.
pub fn beam_links(arm: &Arm, modes: usize, skeleton: Skeleton) -> Vec<BeamLink> {
    let yokes = skeleton == Skeleton::Yokes;
    arm.links
        .iter()
        .enumerate()
        .map(|(l, link)| BeamLink {
            shapes: shape_set(
                modes,
                beam_span(link, yokes).1,
                &beam_abscissae(arm, l, yokes),
            ),
            yokes,
        })
        .collect()
}

/// The beam links of `arm` for `modes` modes per link of the family `shapes` on `skeleton`
/// (loaded shapes: the tip load of [`tip_load`] with `beyond`, spec values).
pub fn shaped_beam_links(
    arm: &Arm,
    modes: usize,
    skeleton: Skeleton,
    shapes: Shapes,
    beyond: Beyond,
) -> Result<Vec<BeamLink>, Error> {
    if shapes == Shapes::Free {
        return Ok(beam_links(arm, modes, skeleton));
    }
    let yokes = skeleton == Skeleton::Yokes;
    arm.links
        .iter()
        .enumerate()
        .map(|(l, link)| {
            let beam_mass = arm.params.get(link.mass.0).map_or(0.0, |p| p.default);
            let shapes = loaded_shape_set(
                modes,
                beam_span(link, yokes).1,
                beam_mass,
                tip_load(arm, l, skeleton, beyond),
                &beam_abscissae(arm, l, yokes),
            )
            .map_err(|e| Error::Request(format!("{}: {}: {e}", arm.file.display(), link.name)))?;
            Ok(BeamLink { shapes, yokes })
        })
        .collect()
}

/// Derives the assumed-modes model with cantilever-free shapes (relative coordinates: θ1, θ2
/// (ψ1, ψ2), then `link1.mode1 …`, `link2.mode1 …`).
pub fn derive(
    arm: &Arm,
    name: &str,
    modes: usize,
    skeleton: Skeleton,
    joints: JointModel,
) -> Result<SymbolicModel, Error> {
    derive_shapes(arm, name, modes, skeleton, Shapes::Free, joints)
}

/// Derives the assumed-modes model with the shape family `shapes` (loaded shapes: the links
/// beyond as [`LOADED_BEYOND`]).
pub fn derive_shapes(
    arm: &Arm,
    name: &str,
    modes: usize,
    skeleton: Skeleton,
    shapes: Shapes,
    joints: JointModel,
) -> Result<SymbolicModel, Error> {
    derive_beyond(arm, name, modes, skeleton, shapes, LOADED_BEYOND, joints)
}

/// [`derive_shapes`] with the links beyond each distal joint seen as `beyond` by the loaded
/// shapes (to measure the variants).
pub fn derive_beyond(
    arm: &Arm,
    name: &str,
    modes: usize,
    skeleton: Skeleton,
    shapes: Shapes,
    beyond: Beyond,
    joints: JointModel,
) -> Result<SymbolicModel, Error> {
    if modes == 0 {
        return Err(Error::Request(
            "the assumed-modes technique needs at least 1 mode per link".into(),
        ));
    }
    let links = shaped_beam_links(arm, modes, skeleton, shapes, beyond)?;
    deformable::derive(
        arm,
        name,
        Technique::AssumedModes {
            modes,
            skeleton,
            shapes,
        },
        joints,
        &links,
    )
}

/// The same model in the paper's parametrisation (§3.1, after its ref. [11]): `θ_{k+1}`
/// measured from the *undeformed* link k, so that joint k + 1's torque enters link k's modal
/// equations through the tip slopes `−φ_kj'(L)`. [`derive`]'s model is this one after the
/// paper's "linear transformation to the relative angle".
pub fn paper_parametrisation(
    arm: &Arm,
    name: &str,
    modes: usize,
    skeleton: Skeleton,
    joints: JointModel,
) -> Result<SymbolicModel, Error> {
    let relative = derive(arm, name, modes, skeleton, joints)?;
    Ok(deformable::undeformed_joint_angles(
        &relative,
        &beam_links(arm, modes, skeleton),
    ))
}

/// The rigid load a link's flexible segment carries at its tip, referred to the beam tip point
/// (spec values): `mass` m, first moment `offset_moment` S = Σ m e (e the centre of mass's
/// abscissa beyond the beam tip along the link), rotary inertia `inertia` J = Σ (I + m (e² + y²))
/// about the beam tip (y the lateral offset, whose axial motion −y θ the inextensible beam
/// transmits).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TipLoad {
    /// m, kg.
    pub mass: f64,
    /// S, kg m.
    pub offset_moment: f64,
    /// J about the beam tip, kg m².
    pub inertia: f64,
}

impl TipLoad {
    fn add(&mut self, mass: f64, inertia: f64, e: f64, y: f64) {
        self.mass += mass;
        self.offset_moment += mass * e;
        self.inertia += inertia + mass * (e * e + y * y);
    }
}

/// What of the links beyond link k's distal joint its loaded shapes see.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Beyond {
    /// Nothing (the distal joint's side is cut off).
    Ignored,
    /// Everything beyond the joint as one point mass at the joint (no rotary inertia: the
    /// joint is free).
    PointMass,
}

/// What [`Shapes::Loaded`] uses for the links beyond the distal joint (measured in
/// `tests/tests/assumed_modes.rs`, README "Assumed modes").
pub const LOADED_BEYOND: Beyond = Beyond::PointMass;

/// The tip load of link `l`'s segment on `skeleton`: the link's rigid bodies distal to the beam
/// tip (its tip yoke on the yoke skeleton, the `[[body]]`s at or beyond the beam end), and with
/// [`Beyond::PointMass`] the mass of everything beyond its distal joint at that joint.
pub fn tip_load(arm: &Arm, l: usize, skeleton: Skeleton, beyond: Beyond) -> TipLoad {
    let value = |p: crate::ir::ParamId| arm.params.get(p.0).map_or(0.0, |p| p.default);
    let mut load = TipLoad::default();
    let Some(link) = arm.links.get(l) else {
        return load;
    };
    let yokes = skeleton == Skeleton::Yokes;
    let (start, length) = beam_span(link, yokes);
    let end = start + length;
    if let Some(y) = &link.tip_yoke {
        let x = link.beam_end() + y.com;
        if x >= end {
            load.add(value(y.mass), value(y.inertia), x - end, 0.0);
        }
    }
    for b in arm.bodies.iter().filter(|b| b.link == l) {
        if b.position[0] >= end {
            load.add(
                value(b.mass),
                value(b.inertia),
                b.position[0] - end,
                b.position[1],
            );
        }
    }
    if beyond == Beyond::PointMass && l + 1 < arm.links.len() {
        let mut m = 0.0;
        for (k, next) in arm.links.iter().enumerate().skip(l + 1) {
            m += value(next.mass);
            m += [&next.root_yoke, &next.tip_yoke]
                .iter()
                .filter_map(|y| y.as_ref().map(|y| value(y.mass)))
                .sum::<f64>();
            m += arm
                .bodies
                .iter()
                .filter(|b| b.link == k)
                .map(|b| value(b.mass))
                .sum::<f64>();
        }
        load.add(m, 0.0, link.total_length() - end, 0.0);
    }
    load
}

/// The tip-load parameters of the loaded characteristic equation, made dimensionless with the
/// beam's mass `M = μL` and length: `α = m/M`, `s = S/(M L)`, `j = J/(M L²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadRatios {
    /// α = m / (μL).
    pub mass: f64,
    /// s = S / (μL²).
    pub moment: f64,
    /// j = J / (μL³).
    pub inertia: f64,
}

impl LoadRatios {
    /// The ratios of `load` on a beam of mass `beam_mass` and length `length`.
    pub fn new(load: TipLoad, beam_mass: f64, length: f64) -> Self {
        LoadRatios {
            mass: load.mass / beam_mass,
            moment: load.offset_moment / (beam_mass * length),
            inertia: load.inertia / (beam_mass * length * length),
        }
    }
}

/// Values at the tip (s = 1) of the n-th s-derivative divided by xⁿ (n = 0 ..= 3) of the two
/// root-clamped solutions of `φ_ssss = x⁴ φ` on s ∈ [0, 1] that [`LoadedMode`] combines:
/// `A = e^{x(s−1)} − e^{−x} e^{−xs} − 2e^{−x} sin xs` and `C = cos xs − e^{−xs} − sin xs`.
fn tip_derivatives(x: f64) -> ([f64; 4], [f64; 4]) {
    let e = (-x).exp();
    let (sn, cs) = x.sin_cos();
    let g2 = [e, -e, e, -e];
    let g3 = [cs, -sn, -cs, sn];
    let g4 = [sn, cs, -sn, -cs];
    let mut a = [0.0; 4];
    let mut c = [0.0; 4];
    for n in 0..4 {
        a[n] = 1.0 - e * g2[n] - 2.0 * e * g4[n];
        c[n] = g3[n] - g2[n] - g4[n];
    }
    (a, c)
}

/// The 2 × 2 tip matrix `N(x)` acting on the (A, C) coefficients: rows the moment condition
/// `D2 − x² s D0 − x³ j D1 = 0` and the shear condition `D3 + x α D0 + x² s D1 = 0`
/// (`Dn` the n-th s-derivative over xⁿ at s = 1).
fn tip_matrix(x: f64, r: LoadRatios) -> [[f64; 2]; 2] {
    let (a, c) = tip_derivatives(x);
    let moment = |d: &[f64; 4]| d[2] - x * x * r.moment * d[0] - x.powi(3) * r.inertia * d[1];
    let shear = |d: &[f64; 4]| d[3] + x * r.mass * d[0] + x * x * r.moment * d[1];
    [[moment(&a), moment(&c)], [shear(&a), shear(&c)]]
}

/// The loaded characteristic function `det N(x)`, bounded (no exponential cancellation): its
/// positive roots are the `βL` of [`LoadedMode`].
pub fn loaded_characteristic(x: f64, r: LoadRatios) -> f64 {
    let n = tip_matrix(x, r);
    n[0][0] * n[1][1] - n[0][1] * n[1][0]
}

/// The first `count` roots `βL` of the loaded characteristic equation. Adding tip mass lowers
/// every eigenvalue (Rayleigh), so root k is at most the clamped-free [`beta_l`]`(k)`: the
/// roots are bracketed by a scan of `(0, beta_l(count)]` in steps of 1/200 and bisected to the
/// last bit; fewer than `count` sign changes there (two roots closer than the step) is an
/// error, as is a load that is not a rigid body (`S² > m J`).
pub fn loaded_beta_l(count: usize, r: LoadRatios) -> Result<Vec<f64>, Error> {
    if ![r.mass, r.moment, r.inertia].iter().all(|v| v.is_finite())
        || r.mass < 0.0
        || r.inertia < 0.0
        || r.moment * r.moment > r.mass * r.inertia * (1.0 + 1e-12)
    {
        return Err(Error::Request(format!(
            "loaded shapes: the tip load is not a rigid body (ratios {r:?})"
        )));
    }
    let f = |x: f64| loaded_characteristic(x, r);
    let top = beta_l(count) * (1.0 + 1e-12);
    let step = 5e-3;
    let mut roots = Vec::with_capacity(count);
    let mut lo = step;
    let mut f_lo = f(lo);
    while roots.len() < count && lo < top {
        let hi = (lo + step).min(top);
        let f_hi = f(hi);
        if f_hi == 0.0 {
            roots.push(hi);
            lo = hi + 0.5 * step;
            f_lo = f(lo);
            continue;
        }
        if (f_hi < 0.0) != (f_lo < 0.0) {
            roots.push(bisect(f, lo, hi));
        }
        lo = hi;
        f_lo = f_hi;
    }
    if roots.len() < count {
        return Err(Error::Request(format!(
            "loaded shapes: found {} of {count} roots of the characteristic equation below the clamped-free bound {top} (ratios {r:?})",
            roots.len()
        )));
    }
    Ok(roots)
}

/// One exact mode of a uniform Euler–Bernoulli segment of length `L`, clamped at its root,
/// carrying at its tip a rigid load ([`TipLoad`]: m, S = m e, J about the tip). With
/// `s = ξ/L`, `x = βL`:
///
/// ```text
/// φ(s) = a e^{x(s−1)} + b e^{−xs} + c cos xs + d sin xs
/// root (clamped):  φ(0) = φ'(0) = 0  ⇒  b = −a e^{−x} − c,  d = −2a e^{−x} − c
/// tip, from δ[ω² T̂ − Û] = 0 with T̂_tip = ½(m φ(L)² + 2S φ(L) φ'(L) + J φ'(L)²)
/// (the load's centre of mass moves by w + e w', it turns by w'):
///   EI φ''(L)  =  ω² (S φ(L) + J φ'(L))        (moment)
///   EI φ'''(L) = −ω² (m φ(L) + S φ'(L))        (shear)
/// with ω² = β⁴ EI/μ, α = m/(μL), s = S/(μL²), j = J/(μL³):
///   φ_ss = x⁴ (s φ + j φ_s),   φ_sss = −x⁴ (α φ + s φ_s)   at s = 1.
/// ```
///
/// With no load these are the cantilever-free modes; with a point mass, the textbook
/// `1 + cos x cosh x + α x (cos x sinh x − sin x cosh x) = 0`. The bounded basis keeps every
/// term O(1), so the roots and shapes stay accurate for any number of modes. Normalised to
/// `∫₀ᴸ φ² dξ = L` (the cantilever-free modes' normalisation), sign `φ(L) ≥ 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadedMode {
    /// βL.
    pub beta_l: f64,
    /// Segment length L, m.
    pub length: f64,
    /// Coefficients (a, b, c, d) of the normalised shape.
    coef: [f64; 4],
}

impl LoadedMode {
    /// The mode of root `x = βL` (a root of [`loaded_characteristic`]) for the ratios `r`.
    pub fn new(x: f64, r: LoadRatios, length: f64) -> Self {
        let n = tip_matrix(x, r);
        // Null vector of N from its larger row.
        let row = if n[0][0].hypot(n[0][1]) >= n[1][0].hypot(n[1][1]) {
            n[0]
        } else {
            n[1]
        };
        let (a, c) = if row[0] == 0.0 && row[1] == 0.0 {
            (1.0, 0.0)
        } else {
            (row[1], -row[0])
        };
        let e = (-x).exp();
        let mut mode = LoadedMode {
            beta_l: x,
            length,
            coef: [a, -a * e - c, c, -2.0 * a * e - c],
        };
        let norm = gauss(|xi| mode.derivatives(xi)[0].powi(2), length, x, QUAD_ORDER) / length;
        let sign = if mode.derivatives(length)[0] < 0.0 {
            -1.0
        } else {
            1.0
        };
        let scale = sign / norm.sqrt();
        for k in &mut mode.coef {
            *k *= scale;
        }
        mode
    }

    /// φ(ξ) and its first three derivatives.
    pub fn derivatives(&self, xi: f64) -> [f64; 4] {
        let x = self.beta_l;
        let s = xi / self.length;
        let [a, b, c, d] = self.coef;
        let g1 = (x * (s - 1.0)).exp();
        let g2 = (-x * s).exp();
        let (sn, cs) = (x * s).sin_cos();
        let k = x / self.length;
        [
            a * g1 + b * g2 + c * cs + d * sn,
            k * (a * g1 - b * g2 - c * sn + d * cs),
            k * k * (a * g1 + b * g2 - c * cs - d * sn),
            k * k * k * (a * g1 - b * g2 + c * sn - d * cs),
        ]
    }
}

/// Gauss–Legendre points per panel of the loaded shapes' integrals.
pub const QUAD_ORDER: usize = 20;

/// ∫₀ᴸ f by composite Gauss–Legendre of `order` points on panels of at most a quarter wave of
/// the highest shape (`x = βL`): the smooth integrands are integrated to round-off.
fn gauss(f: impl Fn(f64) -> f64, length: f64, x: f64, order: usize) -> f64 {
    let panels = ((x / std::f64::consts::FRAC_PI_2).ceil() as usize).max(2);
    let gl = gauss_legendre(order);
    let h = length / panels as f64;
    (0..panels)
        .map(|p| {
            let a = p as f64 * h;
            gl.iter()
                .map(|(t, w)| w * f(a + 0.5 * h * (t + 1.0)))
                .sum::<f64>()
                * 0.5
                * h
        })
        .sum()
}

/// The first `modes` loaded shapes of a segment of length `length` and mass `beam_mass` with
/// tip load `load`, their integrals by `order`-point composite Gauss–Legendre (the shapes are
/// not orthogonal in the beam's own mass: full matrices), their values at `points`.
pub fn loaded_shape_set_with(
    modes: usize,
    length: f64,
    beam_mass: f64,
    load: TipLoad,
    points: &[f64],
    order: usize,
) -> Result<ShapeSet, Error> {
    if !(length > 0.0 && beam_mass > 0.0 && length.is_finite() && beam_mass.is_finite()) {
        return Err(Error::Request(format!(
            "loaded shapes need a beam of positive length and mass (L = {length} m, m = {beam_mass} kg)"
        )));
    }
    let r = LoadRatios::new(load, beam_mass, length);
    let roots = loaded_beta_l(modes, r)?;
    let m: Vec<LoadedMode> = roots
        .iter()
        .map(|&x| LoadedMode::new(x, r, length))
        .collect();
    let top = roots.last().copied().unwrap_or(1.0);
    let q = |f: &dyn Fn(f64) -> f64| gauss(f, length, top, order);
    let pair = |d: usize| -> Vec<Vec<f64>> {
        (0..modes)
            .map(|i| {
                (0..modes)
                    .map(|j| q(&|xi| m[i].derivatives(xi)[d] * m[j].derivatives(xi)[d]))
                    .collect()
            })
            .collect()
    };
    let at = |xi: f64| beam_point(xi, m.iter().map(|s| s.derivatives(xi)));
    let (root, tip) = (at(0.0), at(length));
    Ok(ShapeSet {
        names: (1..=modes).map(|k| format!("mode{k}")).collect(),
        length,
        root_value: root.value,
        root_slope: root.slope,
        int_phi: m.iter().map(|s| q(&|xi| s.derivatives(xi)[0])).collect(),
        int_xi_phi: m
            .iter()
            .map(|s| q(&|xi| xi * s.derivatives(xi)[0]))
            .collect(),
        int_phi_phi: pair(0),
        int_curv: pair(2),
        tip_value: tip.value,
        tip_slope: tip.slope,
        at: points.iter().map(|&xi| at(xi)).collect(),
    })
}

/// The loaded shapes' [`ShapeSet`] at the default quadrature order.
pub fn loaded_shape_set(
    modes: usize,
    length: f64,
    beam_mass: f64,
    load: TipLoad,
    points: &[f64],
) -> Result<ShapeSet, Error> {
    loaded_shape_set_with(modes, length, beam_mass, load, points, QUAD_ORDER)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_are_the_textbook_constants() {
        // Textbook values (e.g. Blevins, Formulas for natural frequency and mode shape, table 8-1).
        let book = [
            1.875_104_068_711_961,
            4.694_091_132_974_175,
            7.854_757_438_237_613,
        ];
        for (k, b) in book.iter().enumerate() {
            assert!((beta_l(k + 1) - b).abs() < 1e-14, "{k}: {}", beta_l(k + 1));
        }
        // Asymptotically (2k − 1)π/2.
        assert!((beta_l(20) - 39.0 * std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn shapes_satisfy_the_boundary_conditions() {
        for k in 1..=12 {
            let m = CantileverMode::new(k, 1.3);
            let r = m.derivatives(0.0);
            let t = m.derivatives(1.3);
            let b = m.beta;
            assert!(
                r[0].abs() < 1e-12 && r[1].abs() < 1e-12 * b,
                "{k} root {r:?}"
            );
            assert!(
                t[2].abs() < 1e-10 * b * b && t[3].abs() < 1e-10 * b.powi(3),
                "{k} tip {t:?}"
            );
            // |φ(L)| = 2 for this normalisation.
            assert!((t[0].abs() - 2.0).abs() < 1e-12, "{k}: φ(L) = {}", t[0]);
        }
    }
}
