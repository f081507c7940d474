//! The data sheet of any arm (1 to [`MAX_LINKS`] links): the request's [`ChainSystem`],
//! whichever path serves it (a generated model's matrices and layout, or the evaluator), its
//! free modes and the zeros of every input → output transfer with each joint locked in turn
//! ([`Served::sheet`]), and the same sets from the exact model ([`exact_sheet`]). On the arms
//! that have the paper's sets the paper's [`crate::Report`] is kept beside them, computed as
//! before (on the fixed-size path for a generated model).

use modelgen::ir::SensorKind;
use modelgen::{Arm, ParamValues, Technique};
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix};

use crate::analysis::chain::{
    joint_of, ChainOutput, ChainSheet, ChainSystem, LockedSheet, TransferZeros,
};
use crate::analysis::datasheet::Sheet;
use crate::analysis::roots::Tolerances;
use crate::model::dynamic::{sensor_index, sensor_joint};
use crate::model::exact::{ExactModel, RootSet, Search};
use crate::model::{
    datasheet_rows, generated_model, Generated, ModelLayout, ModelRequest, Path, Served,
};
use crate::Error;

/// The longest chain the analysis covers.
pub const MAX_LINKS: usize = 6;

/// `Err` naming the spec if the arm is not a chain of 1 to [`MAX_LINKS`] links.
pub fn check_chain(arm: &Arm) -> Result<(), Error> {
    let n = arm.links.len();
    if (1..=MAX_LINKS).contains(&n) {
        Ok(())
    } else {
        Err(Error::Request(format!(
            "{}: the analysis covers chains of 1 to {MAX_LINKS} links; this arm has {n}",
            arm.file.display()
        )))
    }
}

/// The configuration angle of each joint but the first (runtime parameter `thetaK` of joint
/// K ≥ 2, read by `get` in radians), in degrees, by joint name.
fn configuration(joint_names: &[String], get: impl Fn(&str) -> Option<f64>) -> Vec<(String, f64)> {
    joint_names
        .iter()
        .enumerate()
        .skip(1)
        .filter_map(|(k, n)| {
            get(&format!("theta{}", k + 1)).map(|r| (n.clone(), crate::degrees(r)))
        })
        .collect()
}

/// The chain system of a generated model from its matrices and layout (dynamic or
/// fixed-size matrices: `D` coordinates, `U` inputs, `Y` outputs).
pub fn chain_from_layout<D: Dim, U: Dim, Y: Dim>(
    mass: OMatrix<f64, D, D>,
    stiffness: OMatrix<f64, D, D>,
    input: &OMatrix<f64, D, U>,
    output: &OMatrix<f64, Y, D>,
    l: &ModelLayout,
) -> ChainSystem<D>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D> + Allocator<D, U> + Allocator<Y, D>,
{
    let outputs = l
        .outputs
        .iter()
        .zip(l.sensors)
        .zip(l.rates)
        .enumerate()
        .map(|(r, ((name, &(kind, i)), &rate))| ChainOutput {
            name: name.to_string(),
            row: output.row(r).transpose(),
            rate,
            joint: matches!(kind, "encoder" | "tachometer" | "torquemeter").then_some(i),
        })
        .collect();
    ChainSystem {
        joint_names: l.inputs.iter().map(|i| joint_of(i).to_string()).collect(),
        inputs: (0..input.ncols())
            .map(|j| input.column(j).into_owned())
            .collect(),
        joints: l.joints.to_vec(),
        angles: l.angles.to_vec(),
        outputs,
        mass,
        stiffness,
    }
}

/// A served request as a chain: the system, its configuration angles (degrees, by joint)
/// and whether the arm has the paper's sets.
struct ChainParts {
    system: ChainSystem,
    configuration_deg: Vec<(String, f64)>,
    /// The paper's outputs (θ1, θ2, tip rate) if the arm has its sets.
    paper: Option<[String; 3]>,
}

/// The names of the outputs the paper's sets read, if the arm has them.
fn paper_outputs(
    sensors: &[(&str, usize)],
    n_joints: usize,
    names: &[String],
) -> Option<[String; 3]> {
    let rows = datasheet_rows(sensors, n_joints).ok()?;
    Some(rows.map(|r| names[r].clone()))
}

impl ChainParts {
    /// The parts of `system`, whose arm has the sensors `sensors` and `n_joints` joints, at
    /// the parameters `param` gives.
    fn new(
        system: ChainSystem,
        sensors: &[(&str, usize)],
        n_joints: usize,
        param: impl Fn(&str) -> Option<f64>,
    ) -> Self {
        let names: Vec<String> = system.outputs.iter().map(|o| o.name.clone()).collect();
        ChainParts {
            configuration_deg: configuration(&system.joint_names, param),
            paper: paper_outputs(sensors, n_joints, &names),
            system,
        }
    }
}

impl Served<'_> {
    fn chain_parts(&self, req: &ModelRequest) -> Result<ChainParts, Error> {
        match &self.path {
            Path::Generated(m) => {
                let Generated {
                    p,
                    matrices: [mm, k, b, c],
                    layout,
                } = generated_model(m, req)?;
                let system = chain_from_layout(mm, k, &b, &c, &layout);
                Ok(ChainParts::new(
                    system,
                    layout.sensors,
                    layout.joints.len(),
                    |n| p.get(n),
                ))
            }
            Path::Evaluated(arm) => {
                check_chain(arm)?;
                Self::with_dynamic(arm, req, |model| {
                    let system = model.chain_with(&model.params);
                    let n = model.model.joint_coordinates.len();
                    Ok(ChainParts::new(system, &model.sensors(), n, |n| {
                        model.params.get(n)
                    }))
                })
            }
        }
    }

    /// The chain system of the request (any arm), at the request's parameters.
    pub fn chain(&self, req: &ModelRequest) -> Result<ChainSystem, Error> {
        Ok(self.chain_parts(req)?.system)
    }

    /// The data sheet of the request with the joints `locks` (indices) held fixed: the general
    /// sets, and the paper's [`crate::Report`] (computed by [`Served::report`]) beside them
    /// when the arm has its sets and nothing is locked.
    pub fn sheet(
        &self,
        req: &ModelRequest,
        locks: &[usize],
        tol: &Tolerances,
    ) -> Result<Sheet, Error> {
        let parts = self.chain_parts(req)?;
        let lock_names = locks
            .iter()
            .map(|&j| parts.system.joint_names[j].clone())
            .collect();
        let chain = parts.system.locked(locks).sheet(tol)?;
        if let (Some(outputs), true) = (parts.paper, locks.is_empty()) {
            // The evaluator's report reads the chain's sets (each problem solved once); a
            // generated model's is its own fixed-size computation.
            let r = match &self.path {
                Path::Evaluated(arm) => {
                    Self::with_dynamic(arm, req, |model| model.report_from_chain(&chain, &outputs))?
                }
                Path::Generated(_) => self.report(req, tol)?,
            };
            return Ok(Sheet::with_report(
                r,
                chain,
                parts.configuration_deg,
                outputs,
            ));
        }
        Ok(header(
            Some(req.technique),
            req.joints,
            parts.configuration_deg,
            lock_names,
            chain,
        ))
    }
}

/// A sheet without the paper's sets, of the technique `t` (`None`: the exact model).
fn header(
    t: Option<Technique>,
    joints: modelgen::JointModel,
    configuration_deg: Vec<(String, f64)>,
    locks: Vec<String>,
    chain: ChainSheet,
) -> Sheet {
    Sheet {
        technique: t.map_or("exact", |t| t.name()).to_string(),
        per_link: t.map_or(0, |t| t.per_link()),
        joints,
        shapes: t.map_or(modelgen::Shapes::Free, |t| t.shapes()),
        reduction: t.and_then(|t| t.reduction()),
        tip_curvature: t.is_some_and(|t| t.tip_curvature()),
        skeleton: t
            .filter(|t| matches!(t, Technique::AssumedModes { .. }))
            .map(|t| t.skeleton()),
        configuration_deg,
        locks,
        chain,
        paper: None,
        paper_outputs: None,
    }
}

/// The data sheet of the exact model of `arm` at `p` with the joints `locks` held fixed:
/// `k` roots per set (default: two per link, as many as the free modes of two fictitious
/// springs per link), the paper's sets beside on the arms that have them.
pub fn exact_sheet(
    arm: &Arm,
    p: &ParamValues,
    k: Option<usize>,
    locks: &[usize],
    s: &Search,
    tol: &Tolerances,
) -> Result<Sheet, Error> {
    check_chain(arm)?;
    let model = ExactModel::new(arm, p)?;
    let k = k.unwrap_or(2 * arm.links.len());
    let n = arm.joints.len();
    let free: Vec<usize> = (0..n).filter(|j| !locks.contains(j)).collect();
    // Each group: the free modes with `locked` held, then every transfer of what remains.
    // The outputs with `locked` held: torquemeters are left out as in every rigid-joint model
    // (the exact model's joints are rigid), and so are the sensors of a locked joint.
    let reads = |kind: SensorKind, locked: &[usize]| {
        !matches!(kind, SensorKind::Torquemeter { .. })
            && sensor_joint(kind).is_none_or(|j| !locked.contains(&j))
    };
    let pairs = |locked: &[usize]| -> Vec<(usize, usize)> {
        let outs: Vec<usize> = (0..arm.sensors.len())
            .filter(|&o| reads(arm.sensors[o].kind, locked))
            .collect();
        (0..n)
            .filter(|j| !locked.contains(j))
            .flat_map(|j| outs.iter().map(move |&o| (j, o)))
            .collect()
    };
    let mut groups = vec![locks.to_vec()];
    groups.extend(free.iter().map(|&j| [locks, &[j][..]].concat()));
    let sets: Vec<RootSet> = groups
        .iter()
        .flat_map(|g| {
            std::iter::once(None)
                .chain(pairs(g).into_iter().map(Some))
                .map(move |transfer| RootSet {
                    locked: g.clone(),
                    transfer,
                })
        })
        .collect();
    let mut roots = model.root_sets(&sets, k, s, tol)?.into_iter();
    let mut next = || {
        roots
            .next()
            .ok_or_else(|| Error::Request("the exact model returned too few root sets".into()))
    };
    let input = |j: usize| format!("{}.torque", arm.joints[j].name);
    let mut group = |g: &[usize]| -> Result<_, Error> {
        let free_modes = next()?;
        let transfers = pairs(g)
            .into_iter()
            .map(|(j, o)| {
                Ok(TransferZeros {
                    input: input(j),
                    output: arm.sensors[o].name.clone(),
                    zeros: next()?,
                    unsettled: None,
                })
            })
            .collect::<Result<Vec<_>, Error>>()?;
        Ok((free_modes, transfers))
    };
    let (free_modes, transfers) = group(locks)?;
    let locked = free
        .iter()
        .zip(&groups[1..])
        .map(|(&j, g)| {
            let (free_modes, transfers) = group(g)?;
            Ok(LockedSheet {
                joint: arm.joints[j].name.clone(),
                free_modes,
                transfers,
            })
        })
        .collect::<Result<_, Error>>()?;
    let chain = ChainSheet {
        inputs: free.iter().map(|&j| input(j)).collect(),
        outputs: arm
            .sensors
            .iter()
            .filter(|o| reads(o.kind, locks))
            .map(|o| o.name.clone())
            .collect(),
        n_dof: 0,
        free_modes,
        transfers,
        locked,
        rigid_inertia: free
            .iter()
            .map(|&j| (arm.joints[j].name.clone(), model.rigid_inertia(j)))
            .collect(),
    };
    let names: Vec<String> = arm.joints.iter().map(|j| j.name.clone()).collect();
    let configuration_deg = configuration(&names, |n| p.get(n));
    let kinds: Vec<(&str, usize)> = arm.sensors.iter().map(|o| sensor_index(o.kind)).collect();
    let sensor_names: Vec<String> = arm.sensors.iter().map(|o| o.name.clone()).collect();
    if let (Some(outputs), true) = (paper_outputs(&kinds, n, &sensor_names), locks.is_empty()) {
        let r = model.report(k, s, tol)?;
        return Ok(Sheet::with_report(r, chain, configuration_deg, outputs));
    }
    Ok(header(
        None,
        modelgen::JointModel::Rigid,
        configuration_deg,
        locks.iter().map(|&j| names[j].clone()).collect(),
        chain,
    ))
}
