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

use super::deformable::{self, beam_abscissae, beam_span, BeamLink, BeamPoint, ShapeSet};
use super::SymbolicModel;
use crate::error::Error;
use crate::ir::{Arm, JointModel, Skeleton, Technique};

/// `β_k L`, the k-th (1-based) positive root of `cos x cosh x = −1` (clamped-free beam),
/// written `cos x + 1/cosh x = 0`; the root lies in `((k − 1)π, kπ)`, where that function
/// changes sign once. Bisection until the bracket stops shrinking: full precision.
pub fn beta_l(k: usize) -> f64 {
    let f = |x: f64| x.cos() + 2.0 * (-x).exp() / (1.0 + (-2.0 * x).exp());
    let k = k.max(1) as f64;
    let (mut lo, mut hi) = ((k - 1.0) * std::f64::consts::PI, k * std::f64::consts::PI);
    let f_lo = f(lo);
    loop {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let fm = f(mid);
        if fm == 0.0 {
            return mid;
        }
        if (fm < 0.0) == (f_lo < 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    if f(lo).abs() <= f(hi).abs() {
        lo
    } else {
        hi
    }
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
    let root: Vec<[f64; 4]> = m.iter().map(|s| s.derivatives(0.0)).collect();
    let tip: Vec<[f64; 4]> = m.iter().map(|s| s.derivatives(length)).collect();
    ShapeSet {
        names: (1..=modes).map(|k| format!("mode{k}")).collect(),
        length,
        root_value: root.iter().map(|d| d[0]).collect(),
        root_slope: root.iter().map(|d| d[1]).collect(),
        int_phi: m.iter().map(CantileverMode::int_phi).collect(),
        int_xi_phi: m.iter().map(CantileverMode::int_xi_phi).collect(),
        int_phi_phi: diag(&CantileverMode::int_phi2),
        int_curv: diag(&CantileverMode::int_curv2),
        tip_value: tip.iter().map(|d| d[0]).collect(),
        tip_slope: tip.iter().map(|d| d[1]).collect(),
        at: points
            .iter()
            .map(|&xi| {
                let d: Vec<[f64; 4]> = m.iter().map(|s| s.derivatives(xi)).collect();
                BeamPoint {
                    xi,
                    value: d.iter().map(|d| d[0]).collect(),
                    slope: d.iter().map(|d| d[1]).collect(),
                }
            })
            .collect(),
    }
}

/// The beam links of `arm` for `modes` modes per link on `skeleton`.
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

/// Derives the assumed-modes model (relative coordinates: θ1, θ2 (ψ1, ψ2), then
/// `link1.mode1 …`, `link2.mode1 …`).
pub fn derive(
    arm: &Arm,
    name: &str,
    modes: usize,
    skeleton: Skeleton,
    joints: JointModel,
) -> Result<SymbolicModel, Error> {
    if modes == 0 {
        return Err(Error::Request(
            "the assumed-modes technique needs at least 1 mode per link".into(),
        ));
    }
    let links = beam_links(arm, modes, skeleton);
    deformable::derive(
        arm,
        name,
        Technique::AssumedModes { modes, skeleton },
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
