#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The fictitious-joints models of N-link chains (modelgen's evaluator, as
//! `ChainSystem`) against an independent assembly written here: the arm as a chain of rigid
//! uniform bars, point bodies and geared rotors joined by revolute axes, torsion springs on the
//! fictitious axes, and Lagrange's equations linearised by hand at rest in the configuration:
//! `M = Σ_bodies m J_vᵀ J_v + I J_ωᵀ J_ω` with `J_v` the columns `ẑ × (p − p_a)` of every axis
//! `a` before the body, `J_ω` ones on those axes (a rotor: its carrier's plus `N` on its joint);
//! `K` the spring stiffnesses; the tip-position row `n · ∂P/∂q` of the link's end point `P`.
//!
//! The discretisation is the one the paper defines (§2.2.2): `n` springs of stiffness
//! `n EI / l` at `(2k − 1) l / (2n)`, the pieces between them uniform bars. Checked: M, K and
//! the output rows to 1e-10 (relative to their largest entry), the free modes to 1e-9, on the
//! 3-link arm `specs/three-link.toml` at its bent configuration and at another one, and on
//! the one-link arm.

use modelgen::{Arm, ParamValues, Technique};
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use secaflex_model::analysis::roots::{Quoted, Tolerances};
use secaflex_model::model::dynamic::DynamicModel;

const THREE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/three-link.toml");
const ONE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/one-link.toml");

/// A rigid body of the assembly: mass, inertia about its centre, centre, and the axes
/// (indices into the axis list) that move it.
struct Piece {
    mass: f64,
    inertia: f64,
    at: [f64; 2],
    axes: usize,
}

/// The independent model: M, K and the tip-position rows (by link), coordinates θ1 … θL then
/// each link's springs from the root.
struct Assembly {
    mass: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    tip_rows: Vec<DVector<f64>>,
}

fn assemble(arm: &Arm, p: &ParamValues, n: usize) -> Assembly {
    let get = |name: String| p.get(&name).unwrap();
    let links = arm.links.len();
    let dof = links * (1 + n);
    // Axes in chain order: (position, coordinate).
    let mut axes: Vec<([f64; 2], usize)> = Vec::new();
    let mut pieces: Vec<Piece> = Vec::new();
    // Rotors: (inertia, ratio, joint coordinate, axes moving the stator).
    let mut rotors: Vec<(f64, f64, usize, usize)> = Vec::new();
    let mut stiffness = DMatrix::zeros(dof, dof);
    let mut ends: Vec<([f64; 2], [f64; 2], usize)> = Vec::new();
    let (mut origin, mut angle) = ([0.0f64, 0.0], 0.0f64);
    for (l, link) in arm.links.iter().enumerate() {
        assert!(
            link.root_yoke.is_none() && link.tip_yoke.is_none(),
            "no yokes here"
        );
        let joint = &arm.joints[l];
        if l > 0 {
            angle += get(format!("theta{}", l + 1));
        }
        let e = [angle.cos(), angle.sin()];
        let at = |x: f64, y: f64| {
            [
                origin[0] + x * e[0] - y * e[1],
                origin[1] + x * e[1] + y * e[0],
            ]
        };
        let name = &link.name;
        let (len, m, ei) = (
            link.length,
            get(format!("{name}.mass")),
            get(format!("{name}.ei")),
        );
        let ratio = get(format!("{}.gear_ratio", joint.name)) * joint.rotor_direction;
        rotors.push((
            get(format!("{}.motor_inertia", joint.name)),
            ratio,
            l,
            axes.len(),
        ));
        axes.push((origin, l));
        // Cuts at (2k − 1) l / 2n, the pieces between them.
        let mut cuts = vec![0.0];
        cuts.extend((1..=n).map(|k| (2 * k - 1) as f64 * len / (2 * n) as f64));
        cuts.push(len);
        for k in 0..=n {
            if k > 0 {
                let c = links + l * n + (k - 1);
                axes.push((at(cuts[k], 0.0), c));
                stiffness[(c, c)] = n as f64 * ei / len;
            }
            let piece = cuts[k + 1] - cuts[k];
            pieces.push(Piece {
                mass: m * piece / len,
                inertia: m * piece / len * piece * piece / 12.0,
                at: at(0.5 * (cuts[k] + cuts[k + 1]), 0.0),
                axes: axes.len(),
            });
        }
        for b in arm.bodies.iter().filter(|b| b.link == l) {
            let bn = &b.name;
            let (x, y) = (
                get(format!("{bn}.position_x")),
                get(format!("{bn}.position_y")),
            );
            // On the piece its abscissa falls on (the last one at the beam's end).
            let on = axes.len() - n + cuts[1..=n].iter().filter(|&&c| c <= b.position[0]).count();
            pieces.push(Piece {
                mass: get(format!("{bn}.mass")),
                inertia: get(format!("{bn}.inertia")),
                at: at(x, y),
                axes: on,
            });
        }
        origin = at(len, 0.0);
        ends.push((origin, [-e[1], e[0]], axes.len()));
    }
    // Jacobians, column by coordinate.
    let velocity = |point: [f64; 2], upto: usize| {
        let mut jv = DMatrix::zeros(2, dof);
        for &(pa, c) in &axes[..upto] {
            jv[(0, c)] += -(point[1] - pa[1]);
            jv[(1, c)] += point[0] - pa[0];
        }
        jv
    };
    let rotation = |upto: usize| {
        let mut jw = DMatrix::zeros(1, dof);
        for &(_, c) in &axes[..upto] {
            jw[(0, c)] += 1.0;
        }
        jw
    };
    let mut mass = DMatrix::zeros(dof, dof);
    for b in &pieces {
        let (jv, jw) = (velocity(b.at, b.axes), rotation(b.axes));
        mass += b.mass * jv.transpose() * &jv + b.inertia * jw.transpose() * &jw;
    }
    for &(j, r, coord, stator) in &rotors {
        let mut jw = rotation(stator);
        jw[(0, coord)] += r;
        mass += j * jw.transpose() * &jw;
    }
    let tip_rows = ends
        .iter()
        .map(|&(point, normal, upto)| {
            let jv = velocity(point, upto);
            DVector::from_fn(dof, |c, _| normal[0] * jv[(0, c)] + normal[1] * jv[(1, c)])
        })
        .collect();
    Assembly {
        mass,
        stiffness,
        tip_rows,
    }
}

fn close_matrix(a: &DMatrix<f64>, b: &DMatrix<f64>, what: &str) {
    assert_eq!(a.shape(), b.shape(), "{what}");
    let size = b.amax();
    let err = (a - b).amax();
    eprintln!("{what}: largest difference {err:.2e} of {size:.3e}");
    assert!(err <= 1e-10 * size, "{what}: {err:e} of {size:e}");
}

/// Free modes of `(M, K)` by Cholesky and a symmetric eigensolver (rad/s, rigid ones left
/// out: below 1e-6 of the largest).
fn modes(m: &DMatrix<f64>, k: &DMatrix<f64>) -> Vec<f64> {
    let l = m.clone().cholesky().unwrap().l();
    let li = l.clone().try_inverse().unwrap();
    let a = &li * k * li.transpose();
    let a = 0.5 * (&a + a.transpose());
    let mut w: Vec<f64> = SymmetricEigen::new(a)
        .eigenvalues
        .iter()
        .map(|&x| x.max(0.0).sqrt())
        .collect();
    w.sort_by(f64::total_cmp);
    let top = w[w.len() - 1];
    w.into_iter().filter(|&x| x > 1e-6 * top).collect()
}

fn check(spec: &str, set: &[(&str, f64)], n: usize) {
    let arm = modelgen::parse_file(spec).unwrap();
    let model = DynamicModel::new(&arm, Technique::Fictitious { springs: n }).unwrap();
    let mut p = model.params.clone();
    for (name, v) in set {
        p.set(name, *v).unwrap();
    }
    let chain = model.chain_with(&p);
    let reference = assemble(&arm, &p, n);
    let what = format!("{} ({n} springs per link, {set:?})", arm.name);
    close_matrix(&chain.mass, &reference.mass, &format!("M of {what}"));
    close_matrix(
        &chain.stiffness,
        &reference.stiffness,
        &format!("K of {what}"),
    );
    for (s, out) in arm.sensors.iter().zip(&chain.outputs) {
        if let modelgen::ir::SensorKind::TipPosition { link } = s.kind {
            let a = DMatrix::from_column_slice(out.row.len(), 1, out.row.as_slice());
            let b =
                DMatrix::from_column_slice(out.row.len(), 1, reference.tip_rows[link].as_slice());
            close_matrix(&a, &b, &format!("tip row {} of {what}", s.name));
        }
    }
    let expected = modes(&reference.mass, &reference.stiffness);
    let got = chain.free_modes(&Tolerances::default()).unwrap().quoted;
    assert_eq!(got.len(), expected.len(), "{what}: {got:?} vs {expected:?}");
    for (g, e) in got.iter().zip(&expected) {
        let Quoted::Imaginary(w) = *g else {
            panic!("{what}: a free mode off the imaginary axis: {g:?}");
        };
        assert!((w - e).abs() <= 1e-9 * e, "{what}: {w} vs {e}");
    }
}

#[test]
fn three_link_fictitious_matches_an_independent_lagrange_assembly() {
    // The spec's bent pose (30°, −45°).
    check(THREE, &[], 3);
    // Another pose, another count.
    check(
        THREE,
        &[
            ("theta2", 100f64.to_radians()),
            ("theta3", 70f64.to_radians()),
        ],
        2,
    );
}

#[test]
fn one_link_fictitious_matches_an_independent_lagrange_assembly() {
    check(ONE, &[], 4);
}
