//! The deformable chain shared by the shape-function techniques (assumed modes, polynomial
//! superelements): a planar serial chain whose links each carry one flexible Euler–Bernoulli
//! segment with transverse deflection `w(ξ, t) = Σ_j φ_j(ξ) q_j(t)`, `ξ ∈ [0, L]` from the
//! segment root, in a frame clamped to the root tangent (`φ_j(0) = φ_j'(0) = 0`, checked).
//!
//! # Kinematics (linearised about `w = 0` at the configuration)
//!
//! Every coordinate gives each point a velocity field, a *twist* `v(r) = u + ω ẑ × r`:
//!
//! - joint angle `θk`: rotation at rate 1 about joint k of everything from link k outwards;
//! - shape coordinate `q_j` of link k: the beam point at `ξ` moves by `φ_j(ξ) n_k`
//!   (`n_k = ẑ × e_k`, `e_k` the undeformed link direction); a body riding on the beam at
//!   `ξ_b` moves by `φ_j(ξ_b) n_k` and turns by `φ_j'(ξ_b)` about that beam point; everything
//!   distal to the beam tip (tip yoke, bodies beyond the tip, the next links, the rotor carried
//!   there) follows the rigid twist "translation `φ_j(L) n_k`, rotation `φ_j'(L)` about the
//!   beam tip point".
//!
//! Coordinates are **relative**: `θ_{k+1}` is measured from the *deformed* tip frame of link k.
//! The paper's parametrisation (θ2 from the *undeformed* link 1, §3.1) is the constant change of
//! coordinates [`undeformed_joint_angles`]; any other is [`transformed`].
//!
//! # Matrices
//!
//! ```text
//! M_ij = Σ_rigid bodies (m v_i(c)·v_j(c) + I ω_i ω_j) + Σ_beams ∫ μ v_i·v_j dξ + rotor terms
//! K_ij = Σ_beams EI ∫ φ_i'' φ_j'' dξ + joint springs (JointLayout::add_stiffness)
//! ```
//!
//! On a beam, the rigid twists of the root frame give the uniform bar (mass `m`, centre in the
//! middle, inertia `m L²/12`: exactly `∫ μ v_i·v_j dξ` for velocity fields linear in ξ; the
//! fictitious technique's `rotary_inertia_factor` is not used, the continuum needs no fudge);
//! a root twist `i` against a shape `j` gives `μ [(v_i(p0)·n) ∫φ_j + ω_i ∫ξφ_j]` (`p0` the
//! beam root point); two shapes give `μ ∫φ_iφ_j`. The rotational inertia of the beam's cross
//! sections is neglected (Euler–Bernoulli). `μ = m / L` and `EI` stay runtime parameters; the
//! shape integrals are constants supplied per link in a [`ShapeSet`].
//!
//! Rotors ("by modifying the mass matrix, as the paper does", §2.2.3): rotor 1
//! on the base, rotor k + 1 carried by link k's distal part, whose angular rate is the sum of
//! the rotations up to there including the beam tip slopes ([`super::chain::add_rotor`]).
//!
//! # Skeletons ([`BeamLink::yokes`])
//!
//! - `yokes = true`: the spec's yokes are rigid offsets; the beam spans
//!   `[root-yoke length, root-yoke length + link.length]` of the link frame (the yoke lengths
//!   stay runtime parameters, the beam length is the spec's flexible length); the next joint
//!   is at the end of the tip yoke.
//! - `yokes = false`, the paper's rough skeleton (§3.5.3): the beam spans joint to joint, length
//!   `link.total_length()` (spec values; the yoke-length parameters then have no effect), it
//!   carries the link's flexible mass spread over that length, and each yoke becomes a rigid
//!   body riding on the beam at its centre of mass (its mass and inertia kept).
//!
//! A `[[body]]` of link k at abscissa x (link frame, spec value) is on the root side when
//! `x ≤` beam start (it moves with the link's root frame), on the beam when strictly inside
//! (at `ξ_b = x −` beam start), distal when `x ≥` beam end. Its centre of mass is its runtime
//! position; the shape values at `ξ_b` are taken at the spec position.
//!
//! # Inputs and outputs
//!
//! As the fictitious technique ([`JointLayout`]): torque k on the drive coordinate (θk, or ψk
//! with flexible joints); encoders and tachometers on the drive coordinate; torquemeters the
//! joint spring torque; a gyrometer on link k reads the absolute rate of its distal part:
//! `Σ θ̇ + Σ φ_j'(L) q̇_j` over every coordinate up to there; a tip position on link m the
//! displacement of its distal end normal to the link, a linear combination of the joint angles
//! and the shape coordinates up to link m (`tip_positions`), for every shape family.
//!
//! # API
//!
//! - [`ShapeSet`] (one link's shape constants), [`BeamPoint`] (φ, φ' at a body's abscissa),
//!   [`BeamLink`] (shapes + skeleton);
//! - [`beam_span`] (where the segment lies for a skeleton) and [`beam_abscissae`] (the `ξ`
//!   values at which [`derive`] needs a [`BeamPoint`]);
//! - [`shape_coordinate`] (index of shape j of link l);
//! - [`derive`] (the model), [`transformed`] (constant change of coordinates),
//!   [`undeformed_joint_angles`] (the paper's parametrisation).

use super::chain::{add_rotor, yoke_com};
use super::fictitious::PRUNE;
use super::joints::JointLayout;
use super::SymbolicModel;
use crate::error::Error;
use crate::ir::{Arm, JointModel, Link, Technique};
use crate::symbolic::{
    rot_angle, rot_apply, rot_identity, rot_mul, vadd, vdot, vec2, vsub, Poly, PolyMatrix, Rot2,
    Vec2,
};

/// φ_j and φ_j' of every shape at one abscissa of the segment (a body riding on the beam).
#[derive(Debug, Clone, PartialEq)]
pub struct BeamPoint {
    /// Abscissa ξ from the segment root, m.
    pub xi: f64,
    /// φ_j(ξ), one per shape.
    pub value: Vec<f64>,
    /// φ_j'(ξ), one per shape.
    pub slope: Vec<f64>,
}

/// Shape functions of one link's flexible segment (ξ from the segment root, length L): the
/// constants the derivation needs.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeSet {
    /// Coordinate name suffixes, e.g. `["mode1", "mode2"]` → coordinates `link1.mode1`, …
    pub names: Vec<String>,
    /// Segment length L, m (must equal [`beam_span`]'s length for the link's skeleton).
    pub length: f64,
    /// φ_j(0) and φ_j'(0): must be 0 (clamped in the root-tangent frame); checked.
    pub root_value: Vec<f64>,
    /// φ_j'(0).
    pub root_slope: Vec<f64>,
    /// ∫₀ᴸ φ_j dξ.
    pub int_phi: Vec<f64>,
    /// ∫₀ᴸ ξ φ_j dξ.
    pub int_xi_phi: Vec<f64>,
    /// ∫₀ᴸ φ_i φ_j dξ (times μ = m/L: the beam's own mass block).
    pub int_phi_phi: Vec<Vec<f64>>,
    /// ∫₀ᴸ φ_i'' φ_j'' dξ (times EI: the stiffness block).
    pub int_curv: Vec<Vec<f64>>,
    /// φ_j(L).
    pub tip_value: Vec<f64>,
    /// φ_j'(L).
    pub tip_slope: Vec<f64>,
    /// φ, φ' at the abscissae of [`beam_abscissae`] (any order; extra points are ignored).
    pub at: Vec<BeamPoint>,
}

impl ShapeSet {
    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// True when there is no shape.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The point at abscissa `xi` (within 1e-9 L).
    pub fn point(&self, xi: f64) -> Option<&BeamPoint> {
        let tol = 1e-9 * self.length.max(1e-300);
        self.at.iter().find(|p| (p.xi - xi).abs() <= tol)
    }

    /// Sizes, finiteness and the clamped root, for link `link`.
    fn check(&self, link: &str) -> Result<(), Error> {
        let n = self.len();
        let bad = |what: &str| {
            Err(Error::Request(format!(
                "{link}: shape set: {what} (internal error of the technique)"
            )))
        };
        let vectors = [
            &self.root_value,
            &self.root_slope,
            &self.int_phi,
            &self.int_xi_phi,
            &self.tip_value,
            &self.tip_slope,
        ];
        if vectors.iter().any(|v| v.len() != n)
            || [&self.int_phi_phi, &self.int_curv]
                .iter()
                .any(|m| m.len() != n || m.iter().any(|r| r.len() != n))
            || self
                .at
                .iter()
                .any(|p| p.value.len() != n || p.slope.len() != n)
        {
            return bad("the constants do not all have one entry per shape");
        }
        let all_finite = vectors.iter().all(|v| v.iter().all(|x| x.is_finite()))
            && [&self.int_phi_phi, &self.int_curv]
                .iter()
                .all(|m| m.iter().flatten().all(|x| x.is_finite()))
            && self.length.is_finite()
            && self.length > 0.0;
        if !all_finite {
            return bad("a constant is not finite, or the length is not > 0");
        }
        for j in 0..n {
            // Scale of the shape: its tip value and its tip slope times L.
            let scale = self.tip_value[j]
                .abs()
                .max((self.tip_slope[j] * self.length).abs())
                .max(f64::MIN_POSITIVE);
            if self.root_value[j].abs() > 1e-9 * scale
                || (self.root_slope[j] * self.length).abs() > 1e-9 * scale
            {
                return bad(&format!(
                    "shape {} is not clamped at the segment root (φ(0) = {}, φ'(0) = {})",
                    self.names[j], self.root_value[j], self.root_slope[j]
                ));
            }
        }
        Ok(())
    }
}

/// How one link is laid out for the deformable chain.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamLink {
    /// The segment's shape constants.
    pub shapes: ShapeSet,
    /// `true`: the spec's yokes are rigid offsets; `false`: the paper's rough skeleton
    /// (§3.5.3), the beam spans joint to joint and the yokes ride on it (module docs).
    pub yokes: bool,
}

/// Start abscissa (link frame) and length of link `link`'s flexible segment for a skeleton,
/// spec values, m.
pub fn beam_span(link: &Link, yokes: bool) -> (f64, f64) {
    if yokes {
        (link.beam_start(), link.length)
    } else {
        (0.0, link.total_length())
    }
}

/// Where a rigid body rides on its link.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Place {
    /// Moves with the link's root frame.
    Root,
    /// On the beam at ξ (spec value).
    Beam(f64),
    /// Moves with the beam tip's rigid twist.
    Distal,
}

/// Classifies a spec abscissa `x` (link frame).
fn place(x: f64, start: f64, length: f64) -> Place {
    if x <= start {
        Place::Root
    } else if x >= start + length {
        Place::Distal
    } else {
        Place::Beam(x - start)
    }
}

/// A rigid body of link `l` as the derivation sees it: mass, inertia, centre of mass in the
/// link frame (runtime), and where it rides.
struct LinkBody {
    mass: Poly,
    inertia: Poly,
    /// Centre of mass in the link frame (x, y), polynomials in the runtime parameters.
    local: Vec2,
    place: Place,
}

/// The rigid bodies of link `l` (yokes and `[[body]]`s) for a skeleton.
fn link_bodies(arm: &Arm, l: usize, yokes: bool) -> Vec<LinkBody> {
    let link = &arm.links[l];
    let (start, length) = beam_span(link, yokes);
    let mut out = Vec::new();
    if let Some(y) = &link.root_yoke {
        let (local, place) = if yokes {
            (yoke_com(y), Place::Root)
        } else {
            (Poly::constant(y.com), place(y.com, start, length))
        };
        out.push(LinkBody {
            mass: Poly::param(y.mass),
            inertia: Poly::param(y.inertia),
            local: [local, Poly::zero()],
            place,
        });
    }
    if let Some(y) = &link.tip_yoke {
        let (local, place) = if yokes {
            let beam_end = link
                .root_yoke
                .as_ref()
                .map_or(Poly::zero(), |r| Poly::param(r.length_param))
                .add(&Poly::constant(link.length));
            (beam_end.add(&yoke_com(y)), Place::Distal)
        } else {
            let x = link.beam_end() + y.com;
            (Poly::constant(x), place(x, start, length))
        };
        out.push(LinkBody {
            mass: Poly::param(y.mass),
            inertia: Poly::param(y.inertia),
            local: [local, Poly::zero()],
            place,
        });
    }
    for b in arm.bodies.iter().filter(|b| b.link == l) {
        out.push(LinkBody {
            mass: Poly::param(b.mass),
            inertia: Poly::param(b.inertia),
            local: [
                Poly::param(b.position_params[0]),
                Poly::param(b.position_params[1]),
            ],
            place: place(b.position[0], start, length),
        });
    }
    out
}

/// The abscissae ξ (from the segment root, spec values, sorted, deduplicated) at which
/// [`derive`] needs φ and φ' of link `l`'s shapes: the bodies riding on its beam.
pub fn beam_abscissae(arm: &Arm, l: usize, yokes: bool) -> Vec<f64> {
    let mut xs: Vec<f64> = link_bodies(arm, l, yokes)
        .iter()
        .filter_map(|b| match b.place {
            Place::Beam(xi) => Some(xi),
            _ => None,
        })
        .collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    xs
}

/// Index of shape `j` of link `l` among the coordinates (after the joint-related ones).
pub fn shape_coordinate(layout: &JointLayout, links: &[BeamLink], l: usize, j: usize) -> usize {
    layout.first_free() + links[..l].iter().map(|b| b.shapes.len()).sum::<usize>() + j
}

/// A velocity field `v(r) = u + ω ẑ × r` (and angular rate ω) given by one coordinate.
#[derive(Debug, Clone)]
struct Twist {
    omega: Poly,
    u: Vec2,
}

/// `ẑ × v`.
fn zcross(v: &Vec2) -> Vec2 {
    [v[1].scale(-1.0), v[0].clone()]
}

impl Twist {
    /// Rotation at rate `omega` about `pivot` plus a translation.
    fn new(omega: Poly, pivot: &Vec2, translation: &Vec2) -> Twist {
        let zp = zcross(pivot);
        let u = [
            translation[0].sub(&omega.mul(&zp[0])),
            translation[1].sub(&omega.mul(&zp[1])),
        ];
        Twist { omega, u }
    }

    /// Velocity of the point `r`.
    fn velocity(&self, r: &Vec2) -> Vec2 {
        let zr = zcross(r);
        [
            self.u[0].add(&self.omega.mul(&zr[0])),
            self.u[1].add(&self.omega.mul(&zr[1])),
        ]
    }
}

/// Adds a rigid body (mass, inertia about its centre `com`) moved by `moving` to M.
fn add_rigid(
    m: &mut PolyMatrix,
    mass: &Poly,
    inertia: &Poly,
    com: &Vec2,
    moving: &[(usize, Twist)],
) {
    let v: Vec<Vec2> = moving.iter().map(|(_, t)| t.velocity(com)).collect();
    for (a, (i, ta)) in moving.iter().enumerate() {
        for (b, (j, tb)) in moving.iter().enumerate().skip(a) {
            let term = mass
                .mul(&vdot(&v[a], &v[b]))
                .add(&inertia.mul(&ta.omega.mul(&tb.omega)));
            m.add_to(*i, *j, &term);
            if a != b {
                m.add_to(*j, *i, &term);
            }
        }
    }
}

/// Derives M, K, B, C of the deformable chain. Coordinates: [`JointLayout`]'s θ (and ψ) first,
/// then link 1's shapes, link 2's … (named `<link>.<shape name>`); inputs and outputs as the
/// fictitious technique (module docs). `technique` is recorded in the model as given.
pub fn derive(
    arm: &Arm,
    name: &str,
    technique: Technique,
    joints: JointModel,
    links: &[BeamLink],
) -> Result<SymbolicModel, Error> {
    check_links(arm, links)?;
    let layout = JointLayout::new(arm, joints);
    let n_dof = layout.first_free() + links.iter().map(|b| b.shapes.len()).sum::<usize>();
    let mut coordinates = layout.names();
    for (link, bl) in arm.links.iter().zip(links) {
        coordinates.extend(bl.shapes.names.iter().map(|s| format!("{}.{s}", link.name)));
    }
    let mut mass = PolyMatrix::zeros(n_dof, n_dof);
    let mut stiffness = PolyMatrix::zeros(n_dof, n_dof);
    // Absolute angular rate of each link's distal part, as (coordinate, coefficient) terms.
    let mut tip_rates: Vec<Vec<(usize, Poly)>> = Vec::new();
    // Twists of the coordinates moving the current joint's stator (the base for joint 1).
    let mut moving: Vec<(usize, Twist)> = Vec::new();
    let mut origin: Vec2 = vec2(0.0, 0.0);
    let mut rot: Rot2 = rot_identity();
    let one = Poly::constant(1.0);

    for (l, (link, bl)) in arm.links.iter().zip(links).enumerate() {
        let joint = &arm.joints[l];
        if let Some(angle) = joint.angle {
            rot = rot_mul(&rot, &rot_angle(angle));
        }
        let to_base = |local: &Vec2| vadd(&origin, &rot_apply(&rot, local));
        let n = rot_apply(&rot, &vec2(0.0, 1.0));

        // Rotor of joint l, carried by whatever carries the joint's stator.
        let carrier: Vec<(usize, Poly)> =
            moving.iter().map(|(i, t)| (*i, t.omega.clone())).collect();
        add_rotor(
            &mut mass,
            &Poly::param(joint.motor_inertia),
            &Poly::param(joint.gear_ratio).scale(joint.rotor_direction),
            layout.drive(l),
            &carrier,
        );
        moving.push((
            layout.theta(l),
            Twist::new(one.clone(), &origin, &vec2(0.0, 0.0)),
        ));
        let root = moving.clone();

        // The segment: start abscissa (runtime with yokes), constant length.
        let shapes = &bl.shapes;
        let len = shapes.length;
        let start = match (&link.root_yoke, bl.yokes) {
            (Some(y), true) => Poly::param(y.length_param),
            _ => Poly::zero(),
        };
        let beam_point = |xi: f64| to_base(&[start.add(&Poly::constant(xi)), Poly::zero()]);
        let p0 = beam_point(0.0);
        let q = |j: usize| shape_coordinate(&layout, links, l, j);
        let beam = Beam {
            link,
            shapes,
            root: &root,
            root_point: &p0,
            middle: &beam_point(0.5 * len),
            normal: &n,
        };
        beam.add_to(&mut mass, &mut stiffness, &q);
        // The twists of the shapes at an abscissa (the tip for the distal part).
        let shape_twists = |xi: f64, value: &[f64], slope: &[f64]| -> Vec<(usize, Twist)> {
            let pivot = beam_point(xi);
            (0..shapes.len())
                .map(|j| {
                    let tr = [n[0].scale(value[j]), n[1].scale(value[j])];
                    (q(j), Twist::new(Poly::constant(slope[j]), &pivot, &tr))
                })
                .collect()
        };
        let mut distal = root.clone();
        distal.extend(shape_twists(len, &shapes.tip_value, &shapes.tip_slope));

        for b in link_bodies(arm, l, bl.yokes) {
            let com = to_base(&b.local);
            match b.place {
                Place::Root => add_rigid(&mut mass, &b.mass, &b.inertia, &com, &root),
                Place::Distal => add_rigid(&mut mass, &b.mass, &b.inertia, &com, &distal),
                Place::Beam(xi) => {
                    let p = shapes.point(xi).ok_or_else(|| {
                        Error::Request(format!(
                            "{}: no shape values at ξ = {xi} m, where a body rides on the beam (internal error of the technique: see beam_abscissae)",
                            link.name
                        ))
                    })?;
                    let mut on_beam = root.clone();
                    on_beam.extend(shape_twists(xi, &p.value, &p.slope));
                    add_rigid(&mut mass, &b.mass, &b.inertia, &com, &on_beam);
                }
            }
        }

        tip_rates.push(distal.iter().map(|(i, t)| (*i, t.omega.clone())).collect());
        // The next joint: after the tip yoke (runtime length) or at the segment's end.
        let end = match (&link.tip_yoke, bl.yokes) {
            (Some(y), true) => start
                .add(&Poly::constant(len))
                .add(&Poly::param(y.length_param)),
            _ => start.add(&Poly::constant(len)),
        };
        origin = to_base(&[end, Poly::zero()]);
        moving = distal;
    }
    mass.prune(PRUNE);
    stiffness.prune(PRUNE);

    layout.add_stiffness(arm, &mut stiffness);
    let (inputs, input) = layout.inputs(arm, n_dof);
    let positions = tip_positions(arm, &layout, links);
    let (output, outputs) = layout.outputs_with_position(
        arm,
        n_dof,
        |link| tip_rates[link].clone(),
        |link| positions[link].clone(),
    );

    Ok(SymbolicModel {
        name: name.to_string(),
        arm: arm.name.clone(),
        source: arm.file.clone(),
        technique,
        joints,
        coordinates,
        joint_coordinates: (0..arm.links.len()).map(|l| layout.drive(l)).collect(),
        joint_angles: (0..arm.links.len()).map(|l| layout.theta(l)).collect(),
        inputs,
        outputs,
        params: arm.params.clone(),
        link_names: arm.links.iter().map(|l| l.name.clone()).collect(),
        mass,
        stiffness,
        input,
        output,
        at: None,
    })
}

/// The tip position of every link, as `(coordinate, coefficient)` terms: the displacement of
/// link m's distal end P normal to the link, `Σ_{k ≤ m} (P − J_k)·e_m θ_k + Σ_{k < m} Σ_j
/// (φ_j(L_k) e_k·e_m + φ_j'(L_k) (P − T_k)·e_m) q_kj + Σ_j (φ_j(L_m) + φ_j'(L_m) (P − T_m)·e_m)
/// q_mj` (J_k joint k, T_k the beam tip of link k, e_k its undeformed direction): a linear
/// combination of the coordinates, for any shape family. The geometry is the one [`derive`]
/// builds for each link's skeleton (yokes: the beam after the root yoke, the next joint after
/// the tip yoke, runtime lengths; rough: the beam joint to joint).
fn tip_positions(arm: &Arm, layout: &JointLayout, links: &[BeamLink]) -> Vec<Vec<(usize, Poly)>> {
    // Geometry as polynomials (yoke lengths and the configuration angles are runtime parameters).
    let mut origin: Vec2 = vec2(0.0, 0.0);
    let mut rot: Rot2 = rot_identity();
    let (mut joint_pos, mut beam_tip, mut dirs, mut ends) = (vec![], vec![], vec![], vec![]);
    for (l, (link, bl)) in arm.links.iter().zip(links).enumerate() {
        if let Some(a) = arm.joints[l].angle {
            rot = rot_mul(&rot, &rot_angle(a));
        }
        let root = match (&link.root_yoke, bl.yokes) {
            (Some(y), true) => Poly::param(y.length_param),
            _ => Poly::zero(),
        };
        let tip_x = root.add(&Poly::constant(bl.shapes.length));
        let end_x = match (&link.tip_yoke, bl.yokes) {
            (Some(y), true) => tip_x.add(&Poly::param(y.length_param)),
            _ => tip_x.clone(),
        };
        let at = |x: &Poly| vadd(&origin, &rot_apply(&rot, &[x.clone(), Poly::zero()]));
        joint_pos.push(origin.clone());
        beam_tip.push(at(&tip_x));
        let end = at(&end_x);
        dirs.push(rot_apply(&rot, &[Poly::constant(1.0), Poly::zero()]));
        ends.push(end.clone());
        origin = end;
    }
    (0..arm.links.len())
        .map(|m| {
            let (p, em) = (&ends[m], &dirs[m]);
            let mut terms = Vec::new();
            for k in 0..=m {
                let mut c = vdot(&vsub(p, &joint_pos[k]), em);
                c.prune(PRUNE);
                terms.push((layout.theta(k), c));
                let lever = vdot(&vsub(p, &beam_tip[k]), em);
                let cos = vdot(&dirs[k], em);
                let sh = &links[k].shapes;
                for j in 0..sh.len() {
                    let mut c = cos
                        .scale(sh.tip_value[j])
                        .add(&lever.scale(sh.tip_slope[j]));
                    c.prune(PRUNE);
                    terms.push((shape_coordinate(layout, links, k, j), c));
                }
            }
            terms
        })
        .collect()
}

/// `Err` unless there is one shape set per link, each valid and as long as its segment.
fn check_links(arm: &Arm, links: &[BeamLink]) -> Result<(), Error> {
    if links.len() != arm.links.len() {
        return Err(Error::Request(format!(
            "{}: the deformable chain needs one shape set per link ({} links, {} given)",
            arm.file.display(),
            arm.links.len(),
            links.len()
        )));
    }
    for (link, bl) in arm.links.iter().zip(links) {
        bl.shapes.check(&link.name)?;
        let (_, span) = beam_span(link, bl.yokes);
        if (bl.shapes.length - span).abs() > 1e-9 * span {
            return Err(Error::Request(format!(
                "{}: shapes of length {} m for a segment of {} m",
                link.name, bl.shapes.length, span
            )));
        }
    }
    Ok(())
}

/// A beam segment in the base frame, as [`derive`] places it.
struct Beam<'a> {
    link: &'a Link,
    shapes: &'a ShapeSet,
    /// The twists moving the segment's root.
    root: &'a [(usize, Twist)],
    /// The segment's root point and middle point.
    root_point: &'a Vec2,
    middle: &'a Vec2,
    /// The unit normal to the undeformed segment.
    normal: &'a Vec2,
}

impl Beam<'_> {
    /// Adds the segment's own terms to M and K: its rigid motion as a uniform bar, the root
    /// twists against its shapes, the shapes against each other and the bending stiffness;
    /// `q(j)` is the coordinate of shape `j`.
    fn add_to(
        &self,
        mass: &mut PolyMatrix,
        stiffness: &mut PolyMatrix,
        q: &dyn Fn(usize) -> usize,
    ) {
        let (link, shapes) = (self.link, self.shapes);
        let len = shapes.length;
        let mu = Poly::param(link.mass).scale(1.0 / len);
        // Beam, rigid part: a uniform bar.
        add_rigid(
            mass,
            &Poly::param(link.mass),
            &Poly::param(link.mass).scale(len * len / 12.0),
            self.middle,
            self.root,
        );
        // Beam, root twists against its own shapes.
        for (i, t) in self.root {
            let along = vdot(&t.velocity(self.root_point), self.normal);
            for j in 0..shapes.len() {
                let term = mu.mul(
                    &along
                        .scale(shapes.int_phi[j])
                        .add(&t.omega.scale(shapes.int_xi_phi[j])),
                );
                mass.add_to(*i, q(j), &term);
                mass.add_to(q(j), *i, &term);
            }
        }
        // Beam, shapes against shapes; bending stiffness.
        for i in 0..shapes.len() {
            for j in 0..shapes.len() {
                mass.add_to(q(i), q(j), &mu.scale(shapes.int_phi_phi[i][j]));
                stiffness.add_to(
                    q(i),
                    q(j),
                    &Poly::param(link.ei).scale(shapes.int_curv[i][j]),
                );
            }
        }
    }
}

/// `Σ_k c_k p_k` for constant coefficients.
fn combine(terms: impl Iterator<Item = (f64, Poly)>) -> Poly {
    let mut out = Poly::zero();
    for (c, p) in terms {
        if c != 0.0 {
            out.add_assign(&p.scale(c));
        }
    }
    out
}

/// The model in new coordinates `q_new` with `q_old = T q_new` (`t`: n_old rows × n_new
/// columns, constants): `M → Tᵀ M T`, `K → Tᵀ K T`, `B → Tᵀ B`, `C → C T`. `coordinates` names
/// the new ones (length n_new; T may be rectangular, e.g. a projection on fewer shapes). The
/// joint and drive coordinates are looked up by name among the new ones (keep their names);
/// where a name is gone the old index is kept. Panics only if `t`'s sizes do not match the
/// model (a programming error of the technique, not an input error).
pub fn transformed(
    model: &SymbolicModel,
    t: &[Vec<f64>],
    coordinates: Vec<String>,
) -> SymbolicModel {
    let n_old = model.n_dof();
    let n_new = coordinates.len();
    assert!(
        t.len() == n_old && t.iter().all(|r| r.len() == n_new),
        "transformed: T must be {n_old} × {n_new}"
    );
    // (A T)[r][c] = Σ_i A[r][i] T[i][c]
    let right = |a: &PolyMatrix| {
        let mut out = PolyMatrix::zeros(a.rows, n_new);
        for r in 0..a.rows {
            for c in 0..n_new {
                *out.get_mut(r, c) = combine(
                    t.iter()
                        .enumerate()
                        .map(|(i, row)| (row[c], a.get(r, i).clone())),
                );
            }
        }
        out
    };
    // (Tᵀ A)[r][c] = Σ_i T[i][r] A[i][c]
    let left = |a: &PolyMatrix| {
        let mut out = PolyMatrix::zeros(n_new, a.cols);
        for r in 0..n_new {
            for c in 0..a.cols {
                *out.get_mut(r, c) = combine(
                    t.iter()
                        .enumerate()
                        .map(|(i, row)| (row[r], a.get(i, c).clone())),
                );
            }
        }
        out
    };
    let congruent = |a: &PolyMatrix| {
        let mut out = left(&right(a));
        // Exactly symmetric: mirror the upper triangle.
        for r in 0..n_new {
            for c in 0..r {
                *out.get_mut(r, c) = out.get(c, r).clone();
            }
        }
        out.prune(PRUNE);
        out
    };
    let find = |old: usize| {
        coordinates
            .iter()
            .position(|c| *c == model.coordinates[old])
            .unwrap_or(old)
    };
    let mut output = right(&model.output);
    output.prune(PRUNE);
    let mut input = left(&model.input);
    input.prune(PRUNE);
    SymbolicModel {
        mass: congruent(&model.mass),
        stiffness: congruent(&model.stiffness),
        input,
        output,
        joint_coordinates: model.joint_coordinates.iter().map(|&i| find(i)).collect(),
        joint_angles: model.joint_angles.iter().map(|&i| find(i)).collect(),
        coordinates,
        ..model.clone()
    }
}

/// The paper's parametrisation (§3.1, after [11]): each joint angle `θ_{k+1}` measured from
/// the *undeformed* link k instead of its deformed tip, `θ_{k+1}^rel = θ_{k+1}^und −
/// Σ_j φ_kj'(L) q_kj`. The torque of joint k + 1 then enters link k's shape equations through
/// its tip slopes (`B[q_kj, Γ_{k+1}] = −φ_kj'(L)`), as the paper says. Motor coordinates ψ
/// (flexible joints) stay relative to their carrier. Coordinate names are kept.
pub fn undeformed_joint_angles(model: &SymbolicModel, links: &[BeamLink]) -> SymbolicModel {
    let n = model.n_dof();
    let mut t: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect();
    let layout = JointLayout {
        model: model.joints,
        n: model.joint_angles.len(),
    };
    for k in 0..links
        .len()
        .saturating_sub(1)
        .min(layout.n.saturating_sub(1))
    {
        let row = model.joint_angles[k + 1];
        for (j, s) in links[k].shapes.tip_slope.iter().enumerate() {
            t[row][shape_coordinate(&layout, links, k, j)] = -s;
        }
    }
    transformed(model, &t, model.coordinates.clone())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::ParamValues;
    use crate::technique::fictitious;

    /// Monomial shapes φ1 = ξ², φ2 = ξ³ on a segment of length `l`, with the closed-form
    /// integrals worked by hand: ∫ξ^a dξ = L^{a+1}/(a+1), φ1'' = 2, φ2'' = 6ξ.
    fn monomials(l: f64, points: &[f64]) -> ShapeSet {
        let p = |a: i32| l.powi(a);
        ShapeSet {
            names: vec!["s2".into(), "s3".into()],
            length: l,
            root_value: vec![0.0, 0.0],
            root_slope: vec![0.0, 0.0],
            int_phi: vec![p(3) / 3.0, p(4) / 4.0],
            int_xi_phi: vec![p(4) / 4.0, p(5) / 5.0],
            int_phi_phi: vec![vec![p(5) / 5.0, p(6) / 6.0], vec![p(6) / 6.0, p(7) / 7.0]],
            int_curv: vec![vec![4.0 * l, 6.0 * p(2)], vec![6.0 * p(2), 12.0 * p(3)]],
            tip_value: vec![p(2), p(3)],
            tip_slope: vec![2.0 * l, 3.0 * p(2)],
            at: points
                .iter()
                .map(|&x| BeamPoint {
                    xi: x,
                    value: vec![x * x, x * x * x],
                    slope: vec![2.0 * x, 3.0 * x * x],
                })
                .collect(),
        }
    }

    const ONE_LINK: &str = r#"
name = "one"
[[link]]
name = "beam"
length = 2.0
ei = 5.0
mass = 3.0
[[joint]]
name = "root"
gear_ratio = 10.0
rotor_inertia = 0.01
[[body]]
name = "middle"
link = "beam"
position = [1.0, 0.0]
mass = 0.4
inertia = 0.03
[[body]]
name = "tip"
link = "beam"
position = [2.0, 0.0]
mass = 0.7
inertia = 0.2
[[sensor]]
name = "angle"
kind = "encoder"
joint = "root"
[[sensor]]
name = "omega"
kind = "gyrometer"
link = "beam"
"#;

    fn values(m: &PolyMatrix, x: &[f64]) -> Vec<Vec<f64>> {
        (0..m.rows)
            .map(|i| (0..m.cols).map(|j| m.get(i, j).eval(x)).collect())
            .collect()
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * a.abs().max(b.abs()).max(1e-300)
    }

    #[test]
    fn one_link_monomial_shapes_match_hand_integrals() {
        let arm = crate::parse_str("one.toml", ONE_LINK).unwrap();
        let link = BeamLink {
            shapes: monomials(2.0, &beam_abscissae(&arm, 0, true)),
            yokes: true,
        };
        assert_eq!(beam_abscissae(&arm, 0, true), vec![1.0]);
        let model = derive(
            &arm,
            "one",
            Technique::Fictitious { springs: 1 },
            JointModel::Rigid,
            &[link],
        )
        .unwrap();
        assert_eq!(model.coordinates, ["theta1", "beam.s2", "beam.s3"]);
        let x = arm.defaults();
        let m = values(&model.mass, &x);
        let k = values(&model.stiffness, &x);
        // By hand: L = 2, m = 3 (μ = 1.5), EI = 5, rotor J N² = 0.01·100 = 1; body "middle"
        // (0.4 kg, 0.03 kg m²) on the beam at ξ = 1, body "tip" (0.7, 0.2) at ξ = L (distal).
        // Velocities: θ gives ξ n, ω 1; q_j gives φ_j(ξ) n, ω φ_j'(ξ).
        let (l, mu, ei) = (2.0f64, 1.5, 5.0);
        let (mb, jb, xb) = (0.4, 0.03, 1.0f64);
        let (mt, jt) = (0.7, 0.2);
        let phi = [|x: f64| x * x, |x: f64| x * x * x];
        let dphi = [|x: f64| 2.0 * x, |x: f64| 3.0 * x * x];
        let int_xa = |a: i32| l.powi(a + 1) / (a + 1) as f64;
        let m_tt = mu * int_xa(2) + mb * xb * xb + jb + mt * l * l + jt + 1.0;
        assert!(close(m[0][0], m_tt, 1e-14), "{} vs {m_tt}", m[0][0]);
        for j in 0..2 {
            let a = j as i32 + 2;
            let m_tq = mu * int_xa(a + 1)
                + mb * xb * phi[j](xb)
                + jb * dphi[j](xb)
                + mt * l * phi[j](l)
                + jt * dphi[j](l);
            assert!(close(m[0][j + 1], m_tq, 1e-14), "M[θ,q{j}]");
            assert_eq!(m[0][j + 1], m[j + 1][0]);
            for i in 0..2 {
                let b = i as i32 + 2;
                let m_qq = mu * int_xa(a + b)
                    + mb * phi[i](xb) * phi[j](xb)
                    + jb * dphi[i](xb) * dphi[j](xb)
                    + mt * phi[i](l) * phi[j](l)
                    + jt * dphi[i](l) * dphi[j](l);
                assert!(close(m[i + 1][j + 1], m_qq, 1e-14), "M[q{i},q{j}]");
            }
        }
        // K: EI ∫φi''φj'' = EI [[4L, 6L²], [6L², 12L³]]; the joint has no spring.
        let k_hand = [
            [0.0, 0.0, 0.0],
            [0.0, 4.0 * l, 6.0 * l * l],
            [0.0, 6.0 * l * l, 12.0 * l.powi(3)],
        ];
        for i in 0..3 {
            for j in 0..3 {
                assert!(
                    close(k[i][j], ei * k_hand[i][j], 1e-14)
                        || k_hand[i][j] == 0.0 && k[i][j] == 0.0
                );
            }
        }
        // B: the torque on θ; C: encoder θ, gyrometer θ̇ + φ1'(L) q̇1 + φ2'(L) q̇2.
        assert_eq!(
            values(&model.input, &x),
            vec![vec![1.0], vec![0.0], vec![0.0]]
        );
        assert_eq!(
            values(&model.output, &x),
            vec![vec![1.0, 0.0, 0.0], vec![1.0, 2.0 * l, 3.0 * l * l]]
        );
    }

    #[test]
    fn rough_skeleton_puts_the_yokes_on_a_joint_to_joint_beam() {
        // One link, 0.1 m root yoke (0.5 kg, com in the middle) + 1 m beam + 0.2 m tip yoke
        // (0.25 kg): the rough beam spans 1.3 m, the yokes ride on it at 0.05 and 1.2 m.
        let text = ONE_LINK
            .replace("length = 2.0", "length = 1.0\nroot_yoke = { length = 0.1, mass = 0.5, inertia = 0.0 }\ntip_yoke = { length = 0.2, mass = 0.25, inertia = 0.0 }")
            .replace("position = [2.0, 0.0]", "position = [1.3, 0.0]");
        let arm = crate::parse_str("one.toml", &text).unwrap();
        let xs = beam_abscissae(&arm, 0, false);
        assert_eq!(xs.len(), 3);
        assert!(close(xs[0], 0.05, 1e-15) && close(xs[1], 1.0, 1e-15) && close(xs[2], 1.2, 1e-15));
        let model = derive(
            &arm,
            "one",
            Technique::Fictitious { springs: 1 },
            JointModel::Rigid,
            &[BeamLink {
                shapes: monomials(1.3, &xs),
                yokes: false,
            }],
        )
        .unwrap();
        let m = values(&model.mass, &arm.defaults());
        // Rigid inertia about the joint: bar of 3 kg over 1.3 m, yokes and bodies as points.
        let l = 1.3f64;
        let m_tt = 3.0 * l * l / 3.0
            + 0.5 * 0.05f64.powi(2)
            + 0.25 * 1.2f64.powi(2)
            + 0.4
            + 0.03
            + 0.7 * l * l
            + 0.2
            + 1.0;
        assert!(close(m[0][0], m_tt, 1e-14), "{} vs {m_tt}", m[0][0]);
        // The tip yoke on the beam at ξ = 1.2 adds 0.25 φ1(1.2)² to M[q1, q1].
        let m11 = 3.0 / l * l.powi(5) / 5.0
            + 0.5 * 0.05f64.powi(4)
            + 0.25 * 1.2f64.powi(4)
            + 0.4
            + 0.03 * 4.0
            + 0.7 * l.powi(4)
            + 0.2 * 4.0 * l * l;
        assert!(close(m[1][1], m11, 1e-14), "{} vs {m11}", m[1][1]);
    }

    fn physical() -> Arm {
        crate::parse_file(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../specs/secaflex-physical.toml"
        ))
        .unwrap()
    }

    #[test]
    fn rigid_block_equals_the_fictitious_one_on_the_physical_spec() {
        // With rotary_inertia_factor = 1 the fictitious pieces are uniform bars, whose
        // parallel-axis sum is the whole bar's ∫ μ x² exactly: both techniques must give the
        // same θ (and ψ) block, at any configuration.
        let arm = physical();
        for joints in [JointModel::Rigid, JointModel::Flexible] {
            let links: Vec<BeamLink> = arm
                .links
                .iter()
                .enumerate()
                .map(|(l, link)| BeamLink {
                    shapes: monomials(link.length, &beam_abscissae(&arm, l, true)),
                    yokes: true,
                })
                .collect();
            let t = Technique::Fictitious { springs: 2 };
            let def = derive(&arm, "d", t, joints, &links).unwrap();
            let fic = fictitious::derive(&arm, "f", 2, joints).unwrap();
            let nj = JointLayout::new(&arm, joints).first_free();
            for deg in [0.0f64, 45.0, 90.0] {
                let mut p = ParamValues::defaults(&arm.params);
                p.set("theta2", deg.to_radians()).unwrap();
                let (md, mf) = (
                    values(&def.mass, p.as_slice()),
                    values(&fic.mass, p.as_slice()),
                );
                let (kd, kf) = (
                    values(&def.stiffness, p.as_slice()),
                    values(&fic.stiffness, p.as_slice()),
                );
                for i in 0..nj {
                    for j in 0..nj {
                        assert!(
                            (md[i][j] - mf[i][j]).abs() <= 1e-12 * md[0][0],
                            "{joints:?} θ2 = {deg}°: M[{i},{j}] {} vs {}",
                            md[i][j],
                            mf[i][j]
                        );
                        assert!((kd[i][j] - kf[i][j]).abs() <= 1e-12 * kf[i][j].abs().max(1.0));
                    }
                }
                assert_eq!(
                    values(&def.input, p.as_slice())[..nj],
                    values(&fic.input, p.as_slice())[..nj]
                );
            }
        }
    }

    #[test]
    fn undeformed_parametrisation_injects_torque_2_through_the_tip_slopes() {
        let arm = physical();
        let links: Vec<BeamLink> = arm
            .links
            .iter()
            .map(|link| BeamLink {
                shapes: monomials(link.length, &[]),
                yokes: true,
            })
            .collect();
        let rel = derive(
            &arm,
            "d",
            Technique::Fictitious { springs: 2 },
            JointModel::Rigid,
            &links,
        )
        .unwrap();
        let und = undeformed_joint_angles(&rel, &links);
        let x = arm.defaults();
        let b = values(&und.input, &x);
        // Γ2 column: 1 on θ2, −φ1j'(L) on link 1's shapes (coordinates 2, 3), 0 elsewhere.
        let l1 = arm.links[0].length;
        assert_eq!(b[1][1], 1.0);
        assert!(close(b[2][1], -2.0 * l1, 1e-15) && close(b[3][1], -3.0 * l1 * l1, 1e-15));
        assert_eq!((b[4][1], b[5][1], b[2][0]), (0.0, 0.0, 0.0));
        // Transforming back (T⁻¹: +φ') returns the relative model to round-off.
        let n = rel.n_dof();
        let mut t: Vec<Vec<f64>> = (0..n)
            .map(|i| (0..n).map(|j| f64::from(u8::from(i == j))).collect())
            .collect();
        t[1][2] = 2.0 * l1;
        t[1][3] = 3.0 * l1 * l1;
        let back = transformed(&und, &t, und.coordinates.clone());
        let (mr, mb) = (values(&rel.mass, &x), values(&back.mass, &x));
        for i in 0..n {
            for j in 0..n {
                assert!(
                    (mr[i][j] - mb[i][j]).abs() <= 1e-12 * mr[0][0],
                    "M[{i},{j}]"
                );
            }
        }
        assert_eq!(
            values(&back.output, &x).len(),
            values(&rel.output, &x).len()
        );
        // The encoder of joint 2 reads the relative angle: θ2 − Σ φ1j'(L) q1j in the new ones.
        let c = values(&und.output, &x);
        assert!(close(c[1][2], -2.0 * l1, 1e-15));
    }

    #[test]
    fn unclamped_or_mismatched_shapes_are_refused() {
        let arm = crate::parse_str("one.toml", ONE_LINK).unwrap();
        let mut s = monomials(2.0, &[1.0]);
        s.root_slope[1] = 0.5;
        let t = Technique::Fictitious { springs: 1 };
        let e = derive(
            &arm,
            "x",
            t,
            JointModel::Rigid,
            &[BeamLink {
                shapes: s,
                yokes: true,
            }],
        );
        assert!(e.unwrap_err().to_string().contains("not clamped"));
        let e = derive(
            &arm,
            "x",
            t,
            JointModel::Rigid,
            &[BeamLink {
                shapes: monomials(1.5, &[1.0]),
                yokes: true,
            }],
        );
        assert!(e.unwrap_err().to_string().contains("segment of 2 m"));
        let e = derive(
            &arm,
            "x",
            t,
            JointModel::Rigid,
            &[BeamLink {
                shapes: monomials(2.0, &[]),
                yokes: true,
            }],
        );
        assert!(e.unwrap_err().to_string().contains("no shape values"));
    }
}
