//! Fictitious joints (paper §2.2.2): each flexible length `l` is cut into rigid pieces by `n`
//! torsion springs at `(2k − 1)/(2n) · l`, `k = 1 … n`, each of stiffness `n · EI / l`. The
//! pieces carry the beam's mass as uniform slender bars (mass `μ·len`, inertia `μ·len³/12`
//! about their centre, times the link's runtime `rotary_inertia_factor`, 1 by default); yokes
//! and local bodies ride on the piece they sit on (a body's position is a runtime parameter,
//! the piece it rides on is fixed by its spec position; yoke lengths are runtime parameters
//! too, so the geometry along each link is polynomial in them); rotor k turns at
//! `N θ̇k` relative to the body carrying it (the base for rotor 1, the last piece of link k−1
//! otherwise).
//!
//! Coordinates: the real joint angles θ1 … θL first, the motor coordinates ψ1 … ψL when the
//! joints are flexible ([`super::joints`]), then the spring angles of link 1, link 2 … (all
//! relative). Inputs: joint torques on θk (ψk). Outputs: encoders read θk (ψk), gyrometers the
//! sum of all angles up to the distal end of their link, torquemeters the joint spring torque,
//! tip-position sensors `Σ_a (P − p_a)·e q_a` over the axes up to the link's end P (e its
//! undeformed direction).

use super::chain::{yoke_com, Chain, ChainBody, ChainRotor};
use super::joints::JointLayout;
use super::SymbolicModel;
use crate::error::Error;
use crate::ir::{Arm, JointModel, Technique};
use crate::symbolic::{
    rot_angle, rot_apply, rot_identity, rot_mul, vadd, vdot, vec2, vsub, LinkLength, Poly,
    PolyMatrix, Rot2, Vec2,
};

/// Relative threshold below which a coefficient left by an exact trigonometric cancellation is
/// dropped (see [`Poly::prune`]).
pub const PRUNE: f64 = 1e-12;

/// Spring abscissae along the flexible length, as fractions of it.
pub fn spring_fractions(n: usize) -> Vec<f64> {
    (1..=n)
        .map(|k| (2 * k - 1) as f64 / (2 * n) as f64)
        .collect()
}

/// The chain of rigid pieces along the links, as the walk from the base builds it.
struct Walk {
    chain: Chain,
    /// The spring stiffnesses (the joints' are added by the layout).
    stiffness: PolyMatrix,
    coordinates: Vec<String>,
    /// Kinematic prefix length at the distal end of each link (for gyrometers).
    tip_prefix: Vec<usize>,
    /// Distal end and undeformed direction of each link (for tip-position sensors).
    ends: Vec<(Vec2, Vec2)>,
}

/// Derives the fictitious-joints model with `springs` springs per link.
pub fn derive(
    arm: &Arm,
    name: &str,
    springs: usize,
    joints: JointModel,
) -> Result<SymbolicModel, Error> {
    if springs == 0 {
        return Err(Error::Request(
            "the fictitious technique needs at least 1 spring per link".into(),
        ));
    }
    let n_links = arm.links.len();
    let layout = JointLayout::new(arm, joints);
    let n_dof = layout.first_free() + n_links * springs;
    let joint_coord = |l: usize| layout.theta(l);
    let Walk {
        chain,
        mut stiffness,
        coordinates,
        tip_prefix,
        ends,
    } = walk(arm, springs, &layout, n_dof);

    let mut mass = PolyMatrix::zeros(n_dof, n_dof);
    chain.add_mass_matrix(&mut mass);
    mass.prune(PRUNE);

    layout.add_stiffness(arm, &mut stiffness);
    let (inputs, input) = layout.inputs(arm, n_dof);
    // The absolute angle of link l's distal end: the sum of every angle up to it.
    // Its displacement normal to the link: a rotation q̇ about axis a moves the end point P by
    // q̇ ẑ × (P − p_a), whose component on n = ẑ × e is (P − p_a)·e.
    let (output, outputs) = layout.outputs_with_position(
        arm,
        n_dof,
        |link| {
            (0..tip_prefix[link])
                .map(|a| (chain.coordinate[a], Poly::constant(1.0)))
                .collect()
        },
        |link| {
            let (end, e) = &ends[link];
            (0..tip_prefix[link])
                .map(|a| {
                    let mut p = vdot(&vsub(end, &chain.axes[a]), e);
                    p.prune(PRUNE);
                    (chain.coordinate[a], p)
                })
                .collect()
        },
    );

    Ok(SymbolicModel {
        name: name.to_string(),
        arm: arm.name.clone(),
        source: arm.file.clone(),
        technique: Technique::Fictitious { springs },
        joints,
        coordinates,
        joint_coordinates: (0..n_links).map(|l| layout.drive(l)).collect(),
        joint_angles: (0..n_links).map(joint_coord).collect(),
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

/// Walks the links from the base: per link the rotor of its joint, the joint axis, the
/// springs with the pieces between them, its yokes and local bodies.
fn walk(arm: &Arm, springs: usize, layout: &JointLayout, n_dof: usize) -> Walk {
    let spring_coord = |l: usize, k: usize| layout.first_free() + l * springs + k;
    let mut coordinates = vec![String::new(); n_dof];
    for (i, c) in layout.names().into_iter().enumerate() {
        coordinates[i] = c;
    }
    let mut chain = Chain::default();
    let mut stiffness = PolyMatrix::zeros(n_dof, n_dof);
    let mut tip_prefix = Vec::new();
    let mut ends: Vec<(Vec2, Vec2)> = Vec::new();

    let mut origin: Vec2 = vec2(0.0, 0.0);
    let mut rot: Rot2 = rot_identity();
    for (l, link) in arm.links.iter().enumerate() {
        let joint = &arm.joints[l];
        if let Some(angle) = joint.angle {
            rot = rot_mul(&rot, &rot_angle(angle));
        }
        // Abscissae along the link are polynomials: the yoke lengths are runtime parameters.
        let at = |x: &Poly| vadd(&origin, &rot_apply(&rot, &[x.clone(), Poly::zero()]));

        // Rotor of joint l, carried by whatever moves the joint's stator.
        let axis = chain.axes.len();
        chain.rotors.push(ChainRotor {
            inertia: Poly::param(joint.motor_inertia),
            ratio: Poly::param(joint.gear_ratio).scale(joint.rotor_direction),
            spin: layout.drive(l),
            carried_by: axis,
        });
        chain.axes.push(at(&Poly::zero()));
        chain.coordinate.push(layout.theta(l));
        let root_prefix = chain.axes.len();

        let len = link.length;
        // Beam root: the root yoke's length (runtime), its spec value for the structure.
        let a = link
            .root_yoke
            .as_ref()
            .map_or(Poly::zero(), |y| Poly::param(y.length_param));
        let cuts_spec: Vec<f64> = spring_fractions(springs)
            .iter()
            .map(|f| link.beam_start() + f * len)
            .collect();
        // Prefix after the springs at abscissae <= x (spec geometry: which piece x is on).
        let prefix_at = |x: f64| root_prefix + cuts_spec.iter().filter(|&&c| c <= x).count();

        // The flexible length stays a named factor L of the geometry (`LINK1_LENGTH` in the
        // generated code); the piece boundaries are fractions of it from the beam root.
        let length = Poly::length(LinkLength::new(l, len));
        let along = |f: f64| a.add(&length.scale(f));
        let mut fractions = vec![0.0];
        fractions.extend(spring_fractions(springs));
        fractions.push(1.0);
        for p in 0..=springs {
            if p > 0 {
                let k = p - 1;
                coordinates[spring_coord(l, k)] = format!("{}.spring{}", link.name, k + 1);
                chain.axes.push(at(&along(fractions[p])));
                chain.coordinate.push(spring_coord(l, k));
                // n EI / L.
                let kc = Poly::param(link.ei)
                    .mul(&Poly::per_length(LinkLength::new(l, len)))
                    .scale(springs as f64);
                stiffness.add_to(spring_coord(l, k), spring_coord(l, k), &kc);
            }
            // A piece of a fraction `frac` of the beam: mass frac μ L, inertia frac³ μ L³ / 12.
            let (f0, f1) = (fractions[p], fractions[p + 1]);
            let frac = f1 - f0;
            chain.bodies.push(ChainBody {
                mass: Poly::param(link.mass).scale(frac),
                inertia: Poly::param(link.mass)
                    .mul(&Poly::param(link.rotary_inertia_factor))
                    .mul(&length.mul(&length))
                    .scale(frac * frac * frac / 12.0),
                com: at(&along(0.5 * (f0 + f1))),
                moved_by: chain.axes.len(),
            });
        }
        let beam_end = along(1.0);
        let end = add_riders(
            arm,
            l,
            &mut chain,
            (&origin, &rot),
            root_prefix,
            prefix_at,
            &beam_end,
        );
        tip_prefix.push(chain.axes.len());
        origin = at(&end);
        ends.push((
            origin.clone(),
            rot_apply(&rot, &[Poly::constant(1.0), Poly::zero()]),
        ));
    }
    Walk {
        chain,
        stiffness,
        coordinates,
        tip_prefix,
        ends,
    }
}

/// Adds what rides on the pieces of link `l` (its yokes and local bodies) to the chain, the
/// link's frame being `(origin, rot)`; returns the link's distal end abscissa.
fn add_riders(
    arm: &Arm,
    l: usize,
    chain: &mut Chain,
    (origin, rot): (&Vec2, &Rot2),
    root_prefix: usize,
    prefix_at: impl Fn(f64) -> usize,
    beam_end: &Poly,
) -> Poly {
    let link = &arm.links[l];
    let at = |x: &Poly| vadd(origin, &rot_apply(rot, &[x.clone(), Poly::zero()]));
    if let Some(y) = &link.root_yoke {
        chain.bodies.push(ChainBody {
            mass: Poly::param(y.mass),
            inertia: Poly::param(y.inertia),
            com: at(&yoke_com(y)),
            moved_by: root_prefix,
        });
    }
    if let Some(y) = &link.tip_yoke {
        chain.bodies.push(ChainBody {
            mass: Poly::param(y.mass),
            inertia: Poly::param(y.inertia),
            com: at(&beam_end.add(&yoke_com(y))),
            moved_by: chain.axes.len(),
        });
    }
    for b in arm.bodies.iter().filter(|b| b.link == l) {
        let position = [
            Poly::param(b.position_params[0]),
            Poly::param(b.position_params[1]),
        ];
        chain.bodies.push(ChainBody {
            mass: Poly::param(b.mass),
            inertia: Poly::param(b.inertia),
            com: vadd(origin, &rot_apply(rot, &position)),
            moved_by: prefix_at(b.position[0]),
        });
    }
    link.tip_yoke.as_ref().map_or(beam_end.clone(), |y| {
        beam_end.add(&Poly::param(y.length_param))
    })
}
