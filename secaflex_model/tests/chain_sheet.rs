//! The general data sheet (every input → output transfer of a [`ChainSystem`], each joint
//! locked in turn) against the paper's sets of SECAFLEX.
//!
//! Independent reference: the paper's sets (nj11 … ne2 and the locked cases) computed by the
//! existing two-joint code path (`TwoJointSystem`, on the fixed-size and condensed problems
//! for a generated model, the evaluator's for the others): the general path must give the
//! same roots to 1e-12 relative, for every technique and the flexible joints.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use modelgen::{JointModel, Reduction, Shapes, Skeleton, Technique};
use secaflex_model::analysis::chain::{ChainSystem, TransferZeros};
use secaflex_model::analysis::datasheet::{Report, RootList};
use secaflex_model::analysis::solves_on_this_thread;
use secaflex_model::model::{select, ModelRequest, Source};
use secaflex_model::Tolerances;

/// Asserts two root sets equal to `rel` relative (of the set's largest modulus), matching
/// each root to its nearest (the ± members of a pair may come in either order).
fn same(a: &RootList, b: &RootList, rel: f64, what: &str) {
    assert_eq!(a.roots.len(), b.roots.len(), "{what}: counts {a:?} {b:?}");
    assert_eq!(a.at_infinity, b.at_infinity, "{what}: at infinity");
    assert_eq!(a.quoted.len(), b.quoted.len(), "{what}: pairs");
    for (x, y) in a.quoted.iter().zip(&b.quoted) {
        assert_eq!(x.kind(), y.kind(), "{what}: {x} vs {y}");
    }
    let scale = b.roots.iter().map(|z| z.norm()).fold(1.0, f64::max);
    for x in &a.roots {
        let d = b
            .roots
            .iter()
            .map(|y| (x - y).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            d <= rel * scale,
            "{what}: {x} is {d:e} from the reference ({b:?})"
        );
    }
}

/// The transfer `t` of `sys` solved the other way (`bᵀ (M s² + K)⁻¹ c`, which rounds
/// differently: [`secaflex_model::analysis::conditioning`]).
fn transposed(sys: &ChainSystem, t: &TransferZeros, tol: &Tolerances) -> RootList {
    let j = sys.joint(t.input.trim_end_matches(".torque")).unwrap();
    let o = sys.output(&t.output).unwrap();
    let n = sys.n_dof();
    let z = secaflex_model::analysis::zeros(
        &sys.mass,
        &sys.stiffness,
        &sys.outputs[o].row,
        &sys.inputs[j],
        nalgebra::Dyn(n - 1),
        tol,
    )
    .unwrap();
    RootList::from(&z)
}

fn transfer<'a>(t: &'a [TransferZeros], input: &str, output: &str) -> &'a RootList {
    &t.iter()
        .find(|t| t.input == input && t.output == output)
        .unwrap_or_else(|| panic!("no transfer {input} → {output}"))
        .zeros
}

fn check(req: ModelRequest) {
    let src = Source::Generated;
    let tol = Tolerances::default();
    let served = select(&src, &req).unwrap();
    let sheet = served.sheet(&req, &[], &tol).unwrap();
    // The reference: the two-joint path (what `Served::report` computes).
    let r: Report = served.report(&req, &tol).unwrap();
    let what = format!("{} ({})", served.describe(), req.joints);
    let c = &sheet.chain;
    assert_eq!(c.inputs, ["joint1.torque", "joint2.torque"], "{what}");
    // The polynomial superelements' two-joint sets come from the condensed problems (a full
    // 7 × 7 stiffness block) and the general path's from the generic pencil: polynomial18's
    // ne1 zeros 153.006 and 131.958 differ by 3.8e-9 and 1.9e-9 (1.3e-11 and 6.5e-12 of the
    // set), the general path being the less accurate (against the 40-digit zeros of the
    // exported matrices, mpmath, 153.005957700823 and 131.957725373487, it is off by 3.4e-9
    // and 1.5e-9, the condensed by 4.6e-10 and 3.8e-10): 3e-11 for them.
    let rel = if matches!(req.technique, Technique::Polynomial { .. }) {
        3e-11
    } else {
        1e-12
    };
    // The generated flexible-joint models' two-joint sets come from the condensed problems in
    // the coordinates of the joint deflections, and the general path's from the generic
    // pencil, the less accurate for their high non-colocated zeros: against the exact zeros
    // of the exported matrices (every float an exact rational, the numerator
    // `det [[M λ + K, b], [cᵀ, 0]]` interpolated exactly, its roots Newton-refined in rational
    // arithmetic) at θ2 = 0, nj12's 989.3013536479162 is 989.301353634999 on the general path
    // (1.3e-11 off) and 989.3013536475606 on the condensed one (3.6e-13), ne1's
    // 8869.834859385848 is 8869.834903948533 (5.0e-9) and 8869.8348601051 (8.1e-11). Their
    // non-colocated sets are compared within the general path's own conditioning (10 times
    // the distance between its two solves, as `same_within`).
    let generated_flexible = matches!(src, Source::Generated) && req.joints == JointModel::Flexible;
    let chain = served.chain(&req).unwrap();
    // A non-colocated transfer `input → output` of `sys` (the chain, or it with a joint
    // locked) against the two-joint set `b`.
    let noncolocated = |t: &[TransferZeros], sys: &ChainSystem, io: (&str, &str), b, what: &str| {
        let t = t
            .iter()
            .find(|t| (t.input.as_str(), t.output.as_str()) == io)
            .unwrap();
        if generated_flexible {
            same_within(&t.zeros, b, &transposed(sys, t, &tol), rel, what);
        } else {
            same(&t.zeros, b, rel, what);
        }
    };

    same(
        &c.free_modes,
        &r.free_modes,
        rel,
        &format!("{what} free modes"),
    );
    let t = &c.transfers;
    same(
        transfer(t, "joint1.torque", "theta1"),
        &r.zeros[0],
        rel,
        &format!("{what} nj11"),
    );
    noncolocated(
        t,
        &chain,
        ("joint2.torque", "theta1"),
        &r.zeros[1],
        &format!("{what} nj12"),
    );
    // θ2/Γ1 is not among the paper's sets: it equals nj12 = θ1/Γ2 by reciprocity (M, K
    // symmetric, colocated inputs and encoders), through another (non-symmetric) pencil,
    // whose complex roots are conditioned to ~1e-10 only.
    same(
        transfer(t, "joint1.torque", "theta2"),
        &r.zeros[1],
        1e-8,
        &format!("{what} nj21"),
    );
    same(
        transfer(t, "joint2.torque", "theta2"),
        &r.zeros[2],
        rel,
        &format!("{what} nj22"),
    );
    noncolocated(
        t,
        &chain,
        ("joint1.torque", "omega"),
        &r.zeros[3],
        &format!("{what} ne1"),
    );
    noncolocated(
        t,
        &chain,
        ("joint2.torque", "omega"),
        &r.zeros[4],
        &format!("{what} ne2"),
    );
    let [l1, l2] = [&c.locked[0], &c.locked[1]];
    assert_eq!((l1.joint.as_str(), l2.joint.as_str()), ("joint1", "joint2"));
    same(
        &l1.free_modes,
        &r.locked1[0],
        rel,
        &format!("{what} locked1 free"),
    );
    same(
        transfer(&l1.transfers, "joint2.torque", "theta2"),
        &r.locked1[1],
        rel,
        &format!("{what} locked1 nj22"),
    );
    noncolocated(
        &l1.transfers,
        &chain.locked(&[0]),
        ("joint2.torque", "omega"),
        &r.locked1[2],
        &format!("{what} locked1 ne2"),
    );
    same(
        &l2.free_modes,
        &r.locked2[0],
        rel,
        &format!("{what} locked2 free"),
    );
    same(
        transfer(&l2.transfers, "joint1.torque", "theta1"),
        &r.locked2[1],
        rel,
        &format!("{what} locked2 nj11"),
    );
    noncolocated(
        &l2.transfers,
        &chain.locked(&[1]),
        ("joint1.torque", "omega"),
        &r.locked2[2],
        &format!("{what} locked2 ne1"),
    );
    // A locked joint's own sensors are left out of its transfers.
    assert!(l1
        .transfers
        .iter()
        .all(|t| t.output != "theta1" && t.input != "joint1.torque"));
    for (k, (name, m)) in c.rigid_inertia.iter().enumerate() {
        assert_eq!(name, ["joint1", "joint2"][k]);
        assert!(
            (m - r.rigid_inertia[k]).abs() <= 1e-12 * m.abs(),
            "{what} inertia {k}"
        );
    }
    assert_eq!(sheet.paper.as_ref(), Some(&r));
}

#[test]
fn fictitious2_general_path_equals_the_paper_sets() {
    check(ModelRequest::fictitious(2));
    check(ModelRequest::fictitious(2).theta2(45.0));
}

#[test]
fn assumed2_general_path_equals_the_paper_sets() {
    check(ModelRequest::new(Technique::AssumedModes {
        modes: 2,
        skeleton: Skeleton::Yokes,
        shapes: Shapes::Free,
    }));
}

#[test]
fn polynomial_general_path_equals_the_paper_sets() {
    check(ModelRequest::new(Technique::Polynomial {
        reduce: None,
        tip_curvature: false,
    }));
    check(ModelRequest::new(Technique::Polynomial {
        reduce: Some(Reduction::Project),
        tip_curvature: false,
    }));
}

#[test]
fn flexible_joints_general_path_equals_the_paper_sets() {
    let mut req = ModelRequest::fictitious(2).flexible_joints();
    assert_eq!(req.joints, JointModel::Flexible);
    check(req.clone());
    // Not generated: the evaluator's path, against its own two-joint sets.
    req.technique = Technique::Fictitious { springs: 4 };
    check(req);
}

/// Asserts `a` equal to the reference `b` root by root: each root of `a` within `rel` of the
/// set's largest modulus of its nearest in `b`, or within 10 times its own conditioning — its
/// distance, or that of its nearest in `b`, to the nearest root of `other`, the same transfer
/// solved the other way (`bᵀ (M s² + K)⁻¹ c`, which rounds differently:
/// [`secaflex_model::analysis::conditioning`]): the reference known to no better than its two
/// solves agree. (The generic solve is the less accurate one where they disagree: the 3-link
/// polynomial model's wrist → q2 zero 1742.6347548367 + 568.7245036927i at the spec's angles —
/// 50-digit eigenvalues of the generated matrices' reduced pencil, mpmath — comes out
/// 5.2e-7 off on the generic pencil, its transposed solve 5.6e-8 off, the condensed one
/// 4.5e-8; with the shoulder locked, 1742.6354089157 + 568.7241131875i, the evaluator's generic
/// solve is 2.5e-6 off, the condensed one on the generated matrices 9e-9.)
fn same_within(a: &RootList, b: &RootList, other: &RootList, rel: f64, what: &str) {
    assert_eq!(a.roots.len(), b.roots.len(), "{what}: counts {a:?} {b:?}");
    assert_eq!(a.at_infinity, b.at_infinity, "{what}: at infinity");
    let scale = b.roots.iter().map(|z| z.norm()).fold(1.0, f64::max);
    let nearest = |x: &nalgebra::Complex<f64>, l: &RootList| {
        l.roots
            .iter()
            .map(|y| (x - y).norm())
            .fold(f64::INFINITY, f64::min)
    };
    for x in &a.roots {
        let y = b
            .roots
            .iter()
            .min_by(|y, z| (x - *y).norm().total_cmp(&(x - *z).norm()))
            .unwrap();
        let (d, spread) = (nearest(x, b), nearest(x, other).max(nearest(y, other)));
        assert!(
            d <= (rel * scale).max(10.0 * spread),
            "{what}: {x} is {d:e} from the reference, its two solves {spread:e} apart ({b:?})"
        );
    }
}

/// The general data sheet of each generated 3-link model (`secaflex_model::three_link`, on
/// fixed-size matrices: `ChainSystem<Const<N>>`) at θ2, θ3 (radians; `None`: the spec's).
/// Independent reference: the runtime evaluator on specs/three-link.toml (`ChainSystem<Dyn>`
/// from the symbolic model evaluated at run time, not the generated code): the same roots to
/// 1e-10 of each set's largest modulus (the polynomial model's transfers: 1e-9), or for an
/// ill-conditioned zero to 10 times the
/// distance between its two equivalent solves (the polynomial model's high non-colocated
/// zeros: shoulder → tip 1539.87 moves by 4.0e-6 between the paths, shoulder → q3's
/// quadruple 1330 ± 421i by 1.0e-6).
fn three_link_generated_equals_evaluated(angles: Option<(f64, f64)>) {
    use secaflex_model::analysis::chain::ChainSheet;
    use secaflex_model::model::dynamic::DynamicModel;
    use secaflex_model::model::fixed::{chain_sheet, FixedDef};
    use secaflex_model::model::generated::ChainVisitor;
    use secaflex_model::three_link::{self, Params};

    struct Sheets {
        angles: Option<(f64, f64)>,
        out: Vec<(&'static str, ChainSheet)>,
    }
    impl ChainVisitor<Params> for Sheets {
        secaflex_model::fixed_size_fn! {
            fn visit[
                const N: usize,
                const N1: usize,
                const N2: usize,
                const NU: usize,
                const NY: usize,
                const NF: usize,
            ](
                &mut self,
                def: &FixedDef<N, NU, NY, NF, Params>,
            ) {
                let p = three_link_params(self.angles);
                let tol = Tolerances::default();
                let s = chain_sheet::<N, N1, N2, NU, NY, NF, Params>(def, &p, &tol).unwrap();
                self.out.push((def.meta.name, s));
            }
        }
    }
    let mut sheets = Sheets {
        angles,
        out: Vec::new(),
    };
    three_link::visit_models(&mut sheets);
    assert_eq!(sheets.out.len(), three_link::MODELS.len());
    assert!(
        sheets.out.len() >= 2,
        "the 3-link spec generates two models"
    );
    let arm = modelgen::parse_str(three_link::SPEC_NAME, three_link::SPEC_TEXT).unwrap();
    let tol = Tolerances::default();
    for (name, fixed) in &sheets.out {
        let spec = arm.models.iter().find(|m| m.name == *name).unwrap();
        let mut dm = DynamicModel::new(&arm, spec.technique).unwrap();
        if let Some((t2, t3)) = angles {
            dm.params.set("theta2", t2).unwrap();
            dm.params.set("theta3", t3).unwrap();
        }
        let system = dm.chain_with(&dm.params);
        let dynamic = system.sheet(&tol).unwrap();
        let what = format!("three_link.{name} at {angles:?}");
        assert_eq!(fixed.inputs, dynamic.inputs, "{what}");
        assert_eq!(fixed.inputs.len(), 3, "{what}");
        assert_eq!(fixed.outputs, dynamic.outputs, "{what}");
        assert_eq!(fixed.n_dof, dynamic.n_dof, "{what}");
        same(
            &fixed.free_modes,
            &dynamic.free_modes,
            1e-10,
            &format!("{what} free modes"),
        );
        // The polynomial model's high zeros with a joint locked move more than their two
        // solves (wrist → q2 with the shoulder locked: 2467.49i by 2.9e-7, 1.0e-10 of the set,
        // its solves 2.0e-8 apart): 1e-9 of the set for it.
        let rel = if name.starts_with("polynomial") {
            1e-9
        } else {
            1e-10
        };
        let pairs = |sys: &ChainSystem, a: &[TransferZeros], b: &[TransferZeros], what: &str| {
            assert_eq!(a.len(), b.len(), "{what}: transfers");
            for (x, y) in a.iter().zip(b) {
                assert_eq!((&x.input, &x.output), (&y.input, &y.output), "{what}");
                same_within(
                    &x.zeros,
                    &y.zeros,
                    &transposed(sys, y, &tol),
                    rel,
                    &format!("{what} {} → {}", x.input, x.output),
                );
            }
        };
        assert_eq!(fixed.transfers.len(), 15, "{what}: 3 inputs × 5 outputs");
        pairs(&system, &fixed.transfers, &dynamic.transfers, &what);
        assert_eq!(fixed.locked.len(), 3, "{what}");
        for (j, (x, y)) in fixed.locked.iter().zip(&dynamic.locked).enumerate() {
            assert_eq!(x.joint, y.joint, "{what}");
            let w = format!("{what}, {} locked", x.joint);
            same(
                &x.free_modes,
                &y.free_modes,
                1e-10,
                &format!("{w} free modes"),
            );
            pairs(&system.locked(&[j]), &x.transfers, &y.transfers, &w);
        }
        for ((j, a), (k, b)) in fixed.rigid_inertia.iter().zip(&dynamic.rigid_inertia) {
            assert_eq!(j, k);
            assert!(
                (a - b).abs() <= 1e-12 * b.abs(),
                "{what} inertia {j}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn three_link_generated_sheet_equals_the_evaluated_one() {
    three_link_generated_equals_evaluated(None);
    three_link_generated_equals_evaluated(Some((75f64.to_radians(), 10f64.to_radians())));
}

/// The evaluator's paper report read from the chain sheet (each problem solved once) is
/// the report solved on its own by the paper's two-joint computation (an independent
/// walk through the same problems: its own deletions of the locked coordinates, its own
/// pencils): equal to the last bit, rigid and flexible joints, fictitious joints and
/// assumed modes.
#[test]
fn the_evaluators_report_from_the_chain_sheet_is_the_report_solved_on_its_own() {
    let src = Source::Spec(Box::new(secaflex_model::default_arm().unwrap()));
    let tol = Tolerances::default();
    let assumed = Technique::AssumedModes {
        modes: 2,
        skeleton: Skeleton::Yokes,
        shapes: Shapes::Free,
    };
    for req in [
        ModelRequest::fictitious(2),
        ModelRequest::fictitious(3).flexible_joints().theta2(30.0),
        ModelRequest::new(assumed).theta2(-60.0),
    ] {
        let served = select(&src, &req).unwrap();
        let sheet = served.sheet(&req, &[], &tol).unwrap();
        let own = served.report(&req, &tol).unwrap();
        assert_eq!(sheet.paper, Some(own), "{req:?}");
    }
}

/// `problem_count` against the solves the sheet makes, counted where the solvers run
/// (`analysis::solves_on_this_thread`: every symmetric value-only problem and every non-colocated zero
/// solve): the two-joint arm with rigid and flexible joints, and the 3-link arm. And by
/// hand for the two-joint arm's rigid joints (2 inputs; the outputs θ1, θ2 and ω, the
/// torquemeters reading nothing on rigid joints): the free modes; 4 non-colocated
/// transfers and the checks of the 2 to ω (Γ2 → θ1 and Γ1 → θ2 are each other's check),
/// the 2 colocated ones being the locked systems' free modes: 6; joint 1 locked: its free
/// modes, Γ2 → θ2 (the both-locked problem), Γ2 → ω and its check: 4; joint 2 locked:
/// the same but Γ1 → θ1, the both-locked problem again: 3. 14 in all. The 3-link arm (3
/// encoders, a tip position, a gyrometer): the free modes; 12 non-colocated transfers
/// and the 6 checks of those to the tip sensors: 18; each joint locked: its free modes,
/// 4 transfers to the tip sensors and their checks, 2 between encoders: 11, and each of
/// the 3 both-locked problems once: 1 + 18 + 33 + 3 = 55.
#[test]
fn problem_count_is_the_number_of_problems_the_sheet_solves() {
    let tol = Tolerances::default();
    let three = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/three-link.toml");
    let cases = [
        (Source::spec(&three).unwrap(), ModelRequest::fictitious(2)),
        (
            Source::Spec(Box::new(secaflex_model::default_arm().unwrap())),
            ModelRequest::fictitious(2),
        ),
        (
            Source::Spec(Box::new(secaflex_model::default_arm().unwrap())),
            ModelRequest::fictitious(3).flexible_joints().theta2(30.0),
        ),
    ];
    for (i, (src, req)) in cases.iter().enumerate() {
        let served = select(src, req).unwrap();
        let before = solves_on_this_thread();
        served.sheet(req, &[], &tol).unwrap();
        let chain = served.chain(req).unwrap();
        let solved = solves_on_this_thread() - before;
        assert_eq!(chain.problem_count(), solved, "{req:?}");
        if i != 2 {
            assert_eq!(solved, [55, 14][i], "{req:?}");
        }
    }
}

/// The 3-link spec's parameters with (θ2, θ3) set where `angles` gives them.
fn three_link_params(angles: Option<(f64, f64)>) -> secaflex_model::three_link::Params {
    use secaflex_model::model::generated::GeneratedParams;
    let mut p = secaflex_model::three_link::Params::default();
    if let Some((t2, t3)) = angles {
        assert!(p.set_param("theta2", t2) && p.set_param("theta3", t3));
    }
    p
}

/// The configurations the condensed 3-link sheet is checked at: the spec's angles, extended,
/// folded back, bent both ways.
fn three_link_configurations() -> [Option<(f64, f64)>; 5] {
    let deg = f64::to_radians;
    [
        None,
        Some((0.0, 0.0)),
        Some((deg(75.0), deg(10.0))),
        Some((deg(-150.0), deg(120.0))),
        Some((deg(100.0), deg(-170.0))),
    ]
}

/// `sys` on `DMatrix`: the same values.
fn to_dyn<D: nalgebra::Dim>(sys: &ChainSystem<D>) -> ChainSystem
where
    nalgebra::DefaultAllocator:
        nalgebra::allocator::Allocator<D, D> + nalgebra::allocator::Allocator<D>,
{
    use secaflex_model::analysis::chain::ChainOutput;
    let n = sys.mass.nrows();
    let v = |x: &nalgebra::OVector<f64, D>| nalgebra::DVector::from_fn(n, |i, _| x[i]);
    ChainSystem::<nalgebra::Dyn> {
        mass: nalgebra::DMatrix::from_fn(n, n, |i, j| sys.mass[(i, j)]),
        stiffness: nalgebra::DMatrix::from_fn(n, n, |i, j| sys.stiffness[(i, j)]),
        joint_names: sys.joint_names.clone(),
        inputs: sys.inputs.iter().map(v).collect(),
        joints: sys.joints.clone(),
        angles: sys.angles.clone(),
        outputs: sys
            .outputs
            .iter()
            .map(|o| ChainOutput::<nalgebra::Dyn> {
                name: o.name.clone(),
                row: v(&o.row),
                rate: o.rate,
                joint: o.joint,
            })
            .collect(),
    }
}

/// The condensed general data sheet of each generated 3-link model (three rigid joints
/// condensed out: `model::chain_condensed`, every problem an NF × NF one) against the
/// generic algorithm on the same fixed-size matrices (`ChainSystem<Const<N>>::sheet_in`: the
/// Cholesky of M and the full symmetric problems, the (N − 1)- and (N − 2)-square pencils
/// shifted and inverted — an independent algorithm), at the spec's angles and at four other
/// configurations (extended, folded back, bent both ways). The same number of finite zeros
/// and of zeros at infinity in every set (the sizes are fixed, so the same number at the
/// origin too), each root within 1e-10 of its set's largest modulus of the generic one —
/// both are backward stable on matrices whose entries spread over ~1e5 (the rotor inertias
/// against the links'), so a well-conditioned root agrees to ~1e5 ε — or, for an
/// ill-conditioned zero, within 10 times the distance between the generic's two equivalent
/// solves (`bᵀ (M s² + K)⁻¹ c`, its own pivots), the measure of what the data settle.
#[test]
fn three_link_condensed_sheet_equals_the_generic_one() {
    use secaflex_model::analysis::chain::ChainSheet;
    use secaflex_model::model::fixed::{chain_sheet, chain_sheet_generic, FixedDef};
    use secaflex_model::model::generated::ChainVisitor;
    use secaflex_model::three_link::{self, Params};

    struct Sheets {
        angles: Option<(f64, f64)>,
        out: Vec<(&'static str, ChainSheet, ChainSheet, ChainSystem, bool)>,
    }
    impl ChainVisitor<Params> for Sheets {
        secaflex_model::fixed_size_fn! {
            fn visit[
                const N: usize,
                const N1: usize,
                const N2: usize,
                const NU: usize,
                const NY: usize,
                const NF: usize,
            ](
                &mut self,
                def: &FixedDef<N, NU, NY, NF, Params>,
            ) {
                let p = three_link_params(self.angles);
                let tol = Tolerances::default();
                let c = chain_sheet::<N, N1, N2, NU, NY, NF, Params>(def, &p, &tol).unwrap();
                let g = chain_sheet_generic::<N, N1, N2, NU, NY, NF, Params>(def, &p, &tol).unwrap();
                let structured = def.structure().is_some();
                self.out.push((def.meta.name, c, g, to_dyn(&def.chain(&p)), structured));
            }
        }
    }
    let tol = Tolerances::default();
    for angles in three_link_configurations() {
        let mut sheets = Sheets {
            angles,
            out: Vec::new(),
        };
        three_link::visit_models(&mut sheets);
        assert!(
            sheets.out.len() >= 2,
            "the 3-link spec generates two models"
        );
        for (name, cond, generic, sys, structured) in &sheets.out {
            let what = format!("three_link.{name} at {angles:?}");
            assert!(structured, "{what}: three rigid joints condense");
            assert_eq!(cond.inputs, generic.inputs, "{what}");
            assert_eq!(cond.outputs, generic.outputs, "{what}");
            assert_eq!(cond.n_dof, generic.n_dof, "{what}");
            same(
                &cond.free_modes,
                &generic.free_modes,
                1e-10,
                &format!("{what} free modes"),
            );
            let pairs =
                |sys: &ChainSystem, a: &[TransferZeros], b: &[TransferZeros], what: &str| {
                    assert_eq!(a.len(), b.len(), "{what}: transfers");
                    for (x, y) in a.iter().zip(b) {
                        assert_eq!((&x.input, &x.output), (&y.input, &y.output), "{what}");
                        assert!(x.unsettled.is_some(), "{what}: every transfer is checked");
                        same_within(
                            &x.zeros,
                            &y.zeros,
                            &transposed(sys, y, &tol),
                            1e-10,
                            &format!("{what} {} → {}", x.input, x.output),
                        );
                    }
                };
            assert_eq!(cond.transfers.len(), 15, "{what}");
            pairs(sys, &cond.transfers, &generic.transfers, &what);
            assert_eq!(cond.locked.len(), 3, "{what}");
            for (j, (x, y)) in cond.locked.iter().zip(&generic.locked).enumerate() {
                assert_eq!(x.joint, y.joint, "{what}");
                let w = format!("{what}, {} locked", x.joint);
                same(
                    &x.free_modes,
                    &y.free_modes,
                    1e-10,
                    &format!("{w} free modes"),
                );
                pairs(&sys.locked(&[j]), &x.transfers, &y.transfers, &w);
            }
            assert_eq!(cond.rigid_inertia, generic.rigid_inertia, "{what}");
        }
    }
}

/// The condensed 3-link sheet runs on the condensed problems, not on its fallback: at the
/// configurations of [`three_link_condensed_sheet_equals_the_generic_one`] the solves of
/// the generic algorithm it makes (`analysis::solves_on_this_thread`, counted where the
/// generic solvers run) are at most a fifth of its problems per sheet and a twentieth over
/// all, while the generic sheet of the same model makes its `problem_count` (so the counter
/// sees this path). Without this the comparison above could pass with every problem refused
/// and solved by the generic algorithm on both sides. (Measured when written: 1, 0 | 0, 1 |
/// 0, 0 | 0, 0 | 0, 7 of 55 for fictitious2, polynomial at the five configurations, 9 of
/// 550; each of them, traced by hand, a transposed check to the tip position or rate whose
/// own reduced pencil the condensed path refuses, never a transfer's zeros or free modes.)
#[test]
fn three_link_condensed_sheet_runs_on_the_condensed_problems() {
    use secaflex_model::model::fixed::{chain_sheet, chain_sheet_generic, FixedDef};
    use secaflex_model::model::generated::ChainVisitor;
    use secaflex_model::three_link::{self, Params};

    struct Count {
        angles: Option<(f64, f64)>,
        /// Model, generic solves of the condensed sheet, of the generic sheet, problem count.
        out: Vec<(&'static str, usize, usize, usize)>,
    }
    impl ChainVisitor<Params> for Count {
        secaflex_model::fixed_size_fn! {
            fn visit[
                const N: usize,
                const N1: usize,
                const N2: usize,
                const NU: usize,
                const NY: usize,
                const NF: usize,
            ](
                &mut self,
                def: &FixedDef<N, NU, NY, NF, Params>,
            ) {
                let p = three_link_params(self.angles);
                let tol = Tolerances::default();
                let before = solves_on_this_thread();
                chain_sheet::<N, N1, N2, NU, NY, NF, Params>(def, &p, &tol).unwrap();
                let condensed = solves_on_this_thread() - before;
                let before = solves_on_this_thread();
                chain_sheet_generic::<N, N1, N2, NU, NY, NF, Params>(def, &p, &tol).unwrap();
                let generic = solves_on_this_thread() - before;
                let problems = def.chain(&p).problem_count();
                self.out.push((def.meta.name, condensed, generic, problems));
            }
        }
    }
    let (mut fallbacks, mut total) = (0, 0);
    for angles in three_link_configurations() {
        let mut count = Count {
            angles,
            out: Vec::new(),
        };
        three_link::visit_models(&mut count);
        assert_eq!(count.out.len(), three_link::MODELS.len());
        for (name, condensed, generic, problems) in count.out {
            let what = format!("three_link.{name} at {angles:?}");
            assert!(problems > 0, "{what}");
            assert_eq!(generic, problems, "{what}: the generic sheet's solves");
            assert!(
                5 * condensed <= problems,
                "{what}: {condensed} of {problems} problems on the generic fallback"
            );
            fallbacks += condensed;
            total += problems;
        }
    }
    assert!(
        20 * fallbacks <= total,
        "{fallbacks} of {total} problems on the generic fallback"
    );
}
