//! Technique 3: one 5th-order polynomial superelement per link (paper §2.2.4, eq. 2.2–2.3,
//! eq. 3.4, §3.5.3).
//!
//! # Shape functions
//!
//! Each link's flexible segment (length `L`, from the end of its root yoke to the start of its
//! tip yoke) deflects as a quintic in `s = ξ/L`, measured in the frame clamped to the segment
//! root tangent (so `w(0) = w'(0) = 0`: the beam is clamped into its root yoke, the yoke
//! turns with the joint). The quintic's four remaining coefficients are traded for four
//! *kinematic parameters*, the paper's "translation, rotation and curvature" of the ends:
//!
//! | coordinate              | meaning    | scaling | cardinal function `N(s)`        |
//! |-------------------------|------------|---------|---------------------------------|
//! | `LINK.root_curvature` κ0 | `w''(0)`, 1/m | `L²`  | `s²/2 − 3s³/2 + 3s⁴/2 − s⁵/2`   |
//! | `LINK.tip_deflection` y  | `w(L)`, m    | `1`   | `10s³ − 15s⁴ + 6s⁵`             |
//! | `LINK.tip_slope` α       | `w'(L)`, rad | `L`   | `−4s³ + 7s⁴ − 3s⁵`              |
//! | `LINK.tip_curvature` κL  | `w''(L)`, 1/m | `L²` | `s³/2 − s⁴ + s⁵/2`              |
//!
//! `w(ξ) = κ0 L² N_κ0(s) + y N_y(s) + α L N_α(s) + κL L² N_κL(s)`: each `N` is 1 (in its own
//! derivative) at its own end condition and 0 at the three others, found by solving the 4 × 4
//! rational system exactly ([`cardinals`]). The bending moment at both ends is then
//! `EI κ0` and `EI κL`: the coordinates the interface conditions need.
//!
//! # Element integrals (exact, [`integrals`])
//!
//! With `φ_j(ξ) = L^{p_j} N_j(ξ/L)`, `p = (2, 0, 1, 2)`:
//! `∫₀ᴸ φ_i φ_j dξ = L^{1+p_i+p_j} ∫₀¹ N_i N_j ds`, `∫₀ᴸ φ_i'' φ_j'' dξ = L^{p_i+p_j−3} ∫₀¹ N_i'' N_j'' ds`,
//! `∫₀ᴸ φ_j = L^{1+p_j} ∫ N_j`, `∫₀ᴸ ξ φ_j = L^{2+p_j} ∫ s N_j`. The dimensionless integrals,
//! computed in rational arithmetic at build time (order κ0, y, α, κL):
//!
//! ```text
//! ∫ N_i N_j    =  [   1/9240   181/55440   −13/13860     1/11088 ]
//!                 [ 181/55440    181/462    −311/4620   281/55440 ]
//!                 [ −13/13860  −311/4620      52/3465   −23/18480 ]
//!                 [   1/11088  281/55440   −23/18480      1/9240  ]
//! ∫ N_i'' N_j'' = [  3/35   −3/7     4/35    1/70 ]
//!                 [ −3/7   120/7   −60/7     3/7  ]
//!                 [  4/35  −60/7   192/35  −11/35 ]
//!                 [  1/70    3/7   −11/35    3/35 ]
//! ∫ N_j   = [1/120, 1/2, −1/10, 1/120]     ∫ s N_j = [1/280, 5/14, −13/210, 1/210]
//! ```
//!
//! μ ∫ φ_i φ_j (μ = m/L) is the beam's own mass block and EI ∫ φ_i'' φ_j'' its stiffness
//! block; both stay linear in the runtime parameters `LINK.mass` and `LINK.ei`. Everything
//! else (the rigid motion of the segment, the yokes, bodies on or beyond the beam, rotors,
//! joint springs, inputs and the encoder / gyrometer / torquemeter outputs) is the shared
//! deformable-chain derivation of [`super::deformable`], which takes these numbers.
//!
//! # The paper's skeleton (eq. 2.3)
//!
//! The coordinates are, in order, `θ1 θ2 | κ0¹ y¹ α¹ κL¹ | κ0² y² α²`, the paper's
//! `X = [θ1 θ2 q1H yE αE q1E q2E yT αT]` term by term: `q1H` the curvature of link 1 at the
//! hub, `yE`, `αE` the deflection and slope of link 1 at the elbow, `q1E`, `q2E` the curvatures
//! of link 1 and link 2 on either side of the elbow, `yT`, `αT` the deflection and slope of
//! link 2 at the tip. θ2 is measured from the *deformed* tip of link 1 (the paper's moving frame
//! of rate `θ̇1 + α̇E + θ̇2`). As in the paper, the last link keeps no tip curvature: its
//! tip is taken moment-free (`κL = 0`, exact for a free end, an approximation when a payload's
//! inertia loads it), which gives 9 coordinates and the 18th-order model for SECAFLEX;
//! `tip_curvature = true` (CLI `--tip-curvature`) keeps it (10 coordinates, 20th order): with
//! SECAFLEX's 5.6 kg payload at link 2's tip that is what closes the last few per cent to the
//! converged beam solution (README, "Polynomial superelements").
//! **Deviation:** the paper's rough skeleton (Figure A.4) spans each beam joint to joint; here
//! the beam spans the spec's flexible length between rigid yokes (the skeleton of the other
//! techniques and of the exact model), so `q1H`, `q1E`, `q2E` are curvatures at the yoke faces,
//! not at the joint axes; yH, αH of link 1's root are zero, the beam being clamped into its
//! root yoke.
//!
//! # Interface with a hub (eq. 2.2)
//!
//! No condition is imposed at the hub: the root curvature κ0 is a free coordinate, and the
//! energy formulation (Lagrange's equations of `T − V`) makes the moment balance at the root a
//! *natural* boundary condition. For a hub of inertia `J_h` turning with θ and the beam
//! clamped on it, the exact equations give `J_h θ̈ = Γ + EI w''(0)`: in a free motion
//! (Γ = 0) `EI q3 = J_h q̈2` with `q3 = κ0`, `q2 = θ`. Lagrange's equation of θ is the weak
//! form of that balance, so the Ritz solution satisfies it to the accuracy of the modes, and
//! the quintic makes both sides readable: the root moment is `EI` times a coordinate
//! (`tests/tests/polynomial.rs` checks it on the free modes of the 1-dof arm: 0.7 % on mode 1).
//! Imposing it instead (eliminating κ0 through `J_h`) would make the shapes depend on a
//! runtime parameter; leaving it natural keeps the element constants.
//!
//! # Interface with the yokes
//!
//! The root yoke is rigid and turns with the joint: the beam is clamped into it, which is the
//! frame condition `w(0) = w'(0) = 0` (the kinematic parameters `yH`, `αH` are identically
//! zero). The tip yoke, and everything beyond it, follows the beam tip through `y` and `α`
//! (translation `y n`, rotation `α` about the beam tip). The moments at the yoke faces are
//! `EI κ0` and `EI κL`; like the hub's they balance the yokes' inertia as natural conditions:
//! at the tip, `EI κL` against the rotational inertia of all that is carried beyond the beam
//! (why link 1 keeps κL: the elbow is there), at a free tip with no payload `κL = 0`.
//!
//! # Reductions to 2 shape coordinates per link (12th order for SECAFLEX)
//!
//! Both are constant changes of coordinates `q = T q_r` ([`super::deformable::transformed`]),
//! so the reduced matrices stay polynomial in the runtime parameters:
//!
//! * **truncate**: the joint coordinates stay (identity), the shape coordinates become the
//!   first `2 × links` flexible free modes of the full rigid-joint model *evaluated at the
//!   spec's default parameters* (θ2 included). At the defaults this is exact modal truncation
//!   (the span of the rigid modes and of the retained flexible modes); when parameters move
//!   away from the defaults (`--set`, `--theta2`) the same constant basis is a Ritz basis
//!   that no longer diagonalises the model: still a consistent model, whose error grows with
//!   the distance from the defaults (check against the full model, e.g. at θ2 = 90°).
//! * **project**: each link's kinematic parameters are expressed on its first two
//!   cantilever-free Euler–Bernoulli modes (paper's wording): `(κ0, y, α, κL) = Σ_m η_m
//!   (φ_m''(0), φ_m(L), φ_m'(L), φ_m''(L))`, the modes normalised to a unit tip deflection
//!   (so `η_m` is mode m's tip deflection, m). T depends on L only (βL roots of
//!   `cos βL cosh βL = −1`), so it is valid for every runtime parameter value; `φ''(L) = 0`
//!   for these modes, so link 1 loses its tip curvature.

use nalgebra::{DMatrix, SymmetricEigen};

use super::deformable::{self, BeamLink, BeamPoint, ShapeSet};
use super::joints::JointLayout;
use super::SymbolicModel;
use crate::error::Error;
use crate::ir::{Arm, JointModel, Reduction, Technique};
use crate::rational::{q, solve, to_f64, QPoly, Q};

/// Names of the four kinematic parameters of a link, in coordinate order.
pub const NAMES: [&str; 4] = [
    "root_curvature",
    "tip_deflection",
    "tip_slope",
    "tip_curvature",
];

/// Power of `L` scaling each cardinal function: `φ_j(ξ) = L^{p_j} N_j(ξ/L)`.
pub const POWERS: [i32; 4] = [2, 0, 1, 2];

/// The four cardinal quintics `N_j(s)` on `[0, 1]`, exact: `N(0) = N'(0) = 0` and, in the
/// order of [`NAMES`], `N''(0)`, `N(1)`, `N'(1)`, `N''(1)` equal to 1 for their own function
/// and 0 for the others.
pub fn cardinals() -> [QPoly; 4] {
    // Unknowns c2..c5 of c2 s² + c3 s³ + c4 s⁴ + c5 s⁵; rows: N''(0), N(1), N'(1), N''(1).
    let a: Vec<Vec<Q>> = [[2, 0, 0, 0], [1, 1, 1, 1], [2, 3, 4, 5], [2, 6, 12, 20]]
        .iter()
        .map(|r| r.iter().map(|&x| q(x, 1)).collect())
        .collect();
    std::array::from_fn(|j| {
        let rhs: Vec<Q> = (0..4).map(|i| q(i128::from(i == j), 1)).collect();
        // The matrix is invertible (det = 2 · 2 = 4), so the solve cannot fail; the zero
        // polynomial keeps this function total.
        let c = solve(&a, &rhs).unwrap_or_else(|| vec![q(0, 1); 4]);
        let mut coeffs = vec![q(0, 1), q(0, 1)];
        coeffs.extend(c);
        QPoly(coeffs)
    })
}

/// The exact dimensionless integrals of the cardinal functions on `[0, 1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Integrals {
    /// `∫ N_i N_j ds`.
    pub mass: [[Q; 4]; 4],
    /// `∫ N_i'' N_j'' ds`.
    pub curv: [[Q; 4]; 4],
    /// `∫ N_j ds`.
    pub int: [Q; 4],
    /// `∫ s N_j ds`.
    pub int_s: [Q; 4],
    /// `N_j(1)`, `N_j'(1)`.
    pub tip: [(Q, Q); 4],
}

/// Computes [`Integrals`] in rational arithmetic.
pub fn integrals() -> Integrals {
    let n = cardinals();
    let d2: Vec<QPoly> = n.iter().map(|p| p.derivative().derivative()).collect();
    Integrals {
        mass: std::array::from_fn(|i| std::array::from_fn(|j| n[i].mul(&n[j]).integral01())),
        curv: std::array::from_fn(|i| std::array::from_fn(|j| d2[i].mul(&d2[j]).integral01())),
        int: std::array::from_fn(|j| n[j].integral01()),
        int_s: std::array::from_fn(|j| n[j].times_s().integral01()),
        tip: std::array::from_fn(|j| (n[j].at(q(1, 1)), n[j].derivative().at(q(1, 1)))),
    }
}

/// The shape set of a segment of length `length` with the first `count` kinematic parameters
/// (4, or 3 on the last link: no tip curvature), and values / slopes at `abscissae` (ξ from
/// the segment root).
pub fn shape_set(length: f64, count: usize, abscissae: &[f64]) -> ShapeSet {
    let ig = integrals();
    let n = cardinals();
    let l = length;
    let sc = |j: usize| l.powi(POWERS[j]);
    let r = 0..count.min(4);
    ShapeSet {
        names: r.clone().map(|j| NAMES[j].to_string()).collect(),
        length: l,
        root_value: r
            .clone()
            .map(|j| sc(j) * to_f64(n[j].at(q(0, 1))))
            .collect(),
        root_slope: r
            .clone()
            .map(|j| sc(j) / l * to_f64(n[j].derivative().at(q(0, 1))))
            .collect(),
        int_phi: r.clone().map(|j| l * sc(j) * to_f64(ig.int[j])).collect(),
        int_xi_phi: r
            .clone()
            .map(|j| l * l * sc(j) * to_f64(ig.int_s[j]))
            .collect(),
        int_phi_phi: r
            .clone()
            .map(|i| {
                r.clone()
                    .map(|j| l * sc(i) * sc(j) * to_f64(ig.mass[i][j]))
                    .collect()
            })
            .collect(),
        int_curv: r
            .clone()
            .map(|i| {
                r.clone()
                    .map(|j| sc(i) * sc(j) / (l * l * l) * to_f64(ig.curv[i][j]))
                    .collect()
            })
            .collect(),
        tip_value: r.clone().map(|j| sc(j) * to_f64(ig.tip[j].0)).collect(),
        tip_slope: r.clone().map(|j| sc(j) / l * to_f64(ig.tip[j].1)).collect(),
        at: abscissae
            .iter()
            .map(|&x| {
                let s = x / l;
                BeamPoint {
                    xi: x,
                    value: r.clone().map(|j| sc(j) * n[j].eval(s)).collect(),
                    slope: r
                        .clone()
                        .map(|j| sc(j) / l * n[j].derivative().eval(s))
                        .collect(),
                }
            })
            .collect(),
    }
}

/// βL of the first `count` cantilever-free (clamped-free) Euler–Bernoulli modes: the roots of
/// `1 + cos x cosh x = 0` (Newton from the asymptotic `(2m − 1) π / 2`).
pub fn cantilever_roots(count: usize) -> Vec<f64> {
    (1..=count)
        .map(|m| {
            let mut x = (2 * m - 1) as f64 * std::f64::consts::FRAC_PI_2;
            if m == 1 {
                x = 1.875;
            }
            for _ in 0..50 {
                let f = 1.0 + x.cos() * x.cosh();
                let df = -x.sin() * x.cosh() + x.cos() * x.sinh();
                let dx = f / df;
                x -= dx;
                if dx.abs() < 1e-15 * x {
                    break;
                }
            }
            x
        })
        .collect()
}

/// The end values `(φ''(0), φ(L), φ'(L), φ''(L))` of the first two cantilever-free modes of a
/// segment of length `l`, each normalised to `φ(L) = 1`.
pub fn cantilever_end_values(l: f64) -> Vec<[f64; 4]> {
    cantilever_roots(2)
        .into_iter()
        .map(|bl| {
            let b = bl / l;
            let sigma = (bl.cosh() + bl.cos()) / (bl.sinh() + bl.sin());
            // φ = cosh βξ − cos βξ − σ (sinh βξ − sin βξ)
            let tip = bl.cosh() - bl.cos() - sigma * (bl.sinh() - bl.sin());
            let slope = b * (bl.sinh() + bl.sin() - sigma * (bl.cosh() - bl.cos()));
            let curv_tip = b * b * (bl.cosh() + bl.cos() - sigma * (bl.sinh() + bl.sin()));
            let curv_root = 2.0 * b * b;
            [curv_root / tip, 1.0, slope / tip, curv_tip / tip]
        })
        .collect()
}

/// Number of kinematic parameters of link `l` of `n` links: 4, 3 on the last (moment-free tip)
/// unless `tip_curvature`.
pub fn shape_count(l: usize, n: usize, tip_curvature: bool) -> usize {
    if l + 1 == n && !tip_curvature {
        3
    } else {
        4
    }
}

/// Derives the polynomial-superelement model, full or reduced.
pub fn derive(
    arm: &Arm,
    name: &str,
    reduce: Option<Reduction>,
    tip_curvature: bool,
    joints: JointModel,
) -> Result<SymbolicModel, Error> {
    let full = derive_full(arm, name, tip_curvature, joints)?;
    let Some(r) = reduce else {
        return Ok(full);
    };
    let layout = JointLayout::new(arm, joints);
    let nj = layout.first_free();
    let n_links = arm.links.len();
    let counts: Vec<usize> = (0..n_links)
        .map(|l| shape_count(l, n_links, tip_curvature))
        .collect();
    let n_shapes: usize = counts.iter().sum();
    let n_red = 2 * n_links;
    // Shape block of T (n_shapes × n_red).
    let (block, names) = match r {
        Reduction::Project => {
            let mut t = vec![vec![0.0; n_red]; n_shapes];
            let mut names = Vec::new();
            let mut row = 0;
            for (l, link) in arm.links.iter().enumerate() {
                let ends = cantilever_end_values(link.length);
                for (m, e) in ends.iter().enumerate() {
                    for (k, v) in e.iter().take(counts[l]).enumerate() {
                        t[row + k][2 * l + m] = *v;
                    }
                    names.push(format!("{}.mode{}", link.name, m + 1));
                }
                row += counts[l];
            }
            (t, names)
        }
        Reduction::Truncate => {
            let rigid = if joints == JointModel::Rigid {
                full.clone()
            } else {
                derive_full(arm, name, tip_curvature, JointModel::Rigid)?
            };
            let t = truncation_basis(&rigid, arm.joints.len(), n_red)?;
            (t, (1..=n_red).map(|m| format!("mode{m}")).collect())
        }
    };
    let n = nj + n_shapes;
    let mut t = vec![vec![0.0; nj + n_red]; n];
    for (i, row) in t.iter_mut().enumerate().take(nj) {
        row[i] = 1.0;
    }
    for (i, row) in block.iter().enumerate() {
        t[nj + i][nj..].copy_from_slice(row);
    }
    let mut coordinates: Vec<String> = full.coordinates[..nj].to_vec();
    coordinates.extend(names);
    let mut reduced = deformable::transformed(&full, &t, coordinates);
    reduced.technique = Technique::Polynomial {
        reduce,
        tip_curvature,
    };
    Ok(reduced)
}

/// The shape rows of the first `count` flexible free modes of the rigid-joint model `model`
/// (`n_joints` rigid coordinates first) at its default parameters, each scaled to a unit
/// largest shape entry.
fn truncation_basis(
    model: &SymbolicModel,
    n_joints: usize,
    count: usize,
) -> Result<Vec<Vec<f64>>, Error> {
    let m = model.evaluate(&model.default_params());
    let n = m.mass.nrows();
    let chol = m.mass.clone().cholesky().ok_or_else(|| {
        Error::Request(format!(
            "{}: the polynomial model's mass matrix is not positive definite at the defaults",
            model.source.display()
        ))
    })?;
    let l_inv = chol
        .l()
        .try_inverse()
        .ok_or_else(|| Error::Request("singular mass matrix".into()))?;
    let a: DMatrix<f64> = &l_inv * &m.stiffness * l_inv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = SymmetricEigen::new(a);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    // The first n_joints are the rigid modes (K vanishes on the joint angles).
    let modes: Vec<Vec<f64>> = order
        .iter()
        .skip(n_joints)
        .take(count)
        .map(|&k| {
            let v = l_inv.transpose() * eig.eigenvectors.column(k);
            let shape: Vec<f64> = v.iter().skip(n_joints).copied().collect();
            let big = shape
                .iter()
                .copied()
                .fold(0.0f64, |a, x| if x.abs() > a.abs() { x } else { a });
            shape.iter().map(|x| x / big).collect()
        })
        .collect();
    if modes.len() < count {
        return Err(Error::Request(format!(
            "the polynomial model has fewer than {count} flexible modes"
        )));
    }
    Ok((0..n - n_joints)
        .map(|i| modes.iter().map(|v| v[i]).collect())
        .collect())
}

/// The full model: `θ` (and motor) coordinates, then each link's kinematic parameters.
fn derive_full(
    arm: &Arm,
    name: &str,
    tip_curvature: bool,
    joints: JointModel,
) -> Result<SymbolicModel, Error> {
    let n_links = arm.links.len();
    let mut links = Vec::new();
    for (l, link) in arm.links.iter().enumerate() {
        let abscissae = deformable::beam_abscissae(arm, l, true);
        links.push(BeamLink {
            shapes: shape_set(
                link.length,
                shape_count(l, n_links, tip_curvature),
                &abscissae,
            ),
            yokes: true,
        });
    }
    let technique = Technique::Polynomial {
        reduce: None,
        tip_curvature,
    };
    deformable::derive(arm, name, technique, joints, &links)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cardinal_conditions_hold_exactly() {
        // Each N_j: N(0) = N'(0) = 0, and (N''(0), N(1), N'(1), N''(1)) is the unit vector e_j.
        for (j, n) in cardinals().iter().enumerate() {
            let d1 = n.derivative();
            let d2 = d1.derivative();
            assert_eq!(n.at(q(0, 1)), q(0, 1));
            assert_eq!(d1.at(q(0, 1)), q(0, 1));
            let ends = [
                d2.at(q(0, 1)),
                n.at(q(1, 1)),
                d1.at(q(1, 1)),
                d2.at(q(1, 1)),
            ];
            for (i, e) in ends.iter().enumerate() {
                assert_eq!(*e, q(i128::from(i == j), 1), "N_{j}, condition {i}");
            }
        }
    }

    #[test]
    fn integrals_are_the_documented_rationals() {
        // The table in the module docs, worked independently in Python's `fractions`.
        let ig = integrals();
        assert_eq!(
            ig.mass[0],
            [q(1, 9240), q(181, 55440), q(-13, 13860), q(1, 11088)]
        );
        assert_eq!(ig.mass[1][1], q(181, 462));
        assert_eq!(ig.mass[2][2], q(52, 3465));
        assert_eq!(ig.curv[1], [q(-3, 7), q(120, 7), q(-60, 7), q(3, 7)]);
        assert_eq!(ig.curv[2][3], q(-11, 35));
        assert_eq!(ig.int, [q(1, 120), q(1, 2), q(-1, 10), q(1, 120)]);
        assert_eq!(ig.int_s, [q(1, 280), q(5, 14), q(-13, 210), q(1, 210)]);
    }

    #[test]
    fn cantilever_roots_solve_the_frequency_equation() {
        // Closed form: βL = 1.875104068711961, 4.694091132974175 (1 + cos x cosh x = 0).
        let r = cantilever_roots(2);
        assert!((r[0] - 1.875_104_068_711_961).abs() < 1e-12);
        assert!((r[1] - 4.694_091_132_974_175).abs() < 1e-12);
    }
}
