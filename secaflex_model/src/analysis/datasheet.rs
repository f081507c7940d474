//! The paper's data sheet (§3.4): free modes, the zeros of the five transfer functions of
//! eq. 3.5, and the two locked-joint cases built directly on the second-order equations.

use modelgen_rt::meta::{JointModel, Reduction, Shapes, Skeleton};
use nalgebra::allocator::Allocator;
use nalgebra::{Complex, DefaultAllocator, Dim, OMatrix, OVector};
use serde::Serialize;

use crate::analysis::chain::{ChainSheet, TransferZeros};
use crate::analysis::roots::{Quoted, Spectrum, Tolerances};
use crate::analysis::{
    delete, delete_vec, free_spectrum_with, rigid_motions, zeros_with, AnalysisError, EigAlloc,
    SquareDim,
};

/// The second-order system a data sheet is computed from: M, K, the two torque inputs, the
/// two joint-angle outputs and the tip-angle output, and the coordinates of the two joints.
#[derive(Debug, Clone)]
pub struct TwoJointSystem<D: Dim>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    /// Mass matrix.
    pub mass: OMatrix<f64, D, D>,
    /// Stiffness matrix.
    pub stiffness: OMatrix<f64, D, D>,
    /// Input columns of Γ1, Γ2.
    pub inputs: [OVector<f64, D>; 2],
    /// Output rows of θ1, θ2 and of the tip angle (ω = its rate).
    pub outputs: [OVector<f64, D>; 3],
    /// Drive coordinates of joint 1 and joint 2 (locked in the locked cases).
    pub joints: [usize; 2],
    /// Link-side angles of joint 1 and joint 2 (the same as `joints` for rigid joints).
    pub angles: [usize; 2],
}

/// One locked-joint case: free modes of the remaining system, the zeros of the free joint's
/// colocated transfer and of its joint-to-tip transfer.
#[derive(Debug, Clone, PartialEq)]
pub struct Locked<D1: Dim, D2: Dim>
where
    DefaultAllocator: Allocator<D1> + Allocator<D2>,
{
    /// Free modes with the joint locked.
    pub free_modes: Spectrum<D1>,
    /// Zeros of the other joint's colocated transfer.
    pub colocated: Spectrum<D2>,
    /// Zeros of the other joint's torque to tip rate.
    pub tip: Spectrum<D2>,
}

/// A data sheet on dimensions `D`, `D − 1`, `D − 2`.
#[derive(Debug, Clone, PartialEq)]
pub struct DataSheet<D: Dim, D1: Dim, D2: Dim>
where
    DefaultAllocator: Allocator<D> + Allocator<D1> + Allocator<D2>,
{
    /// Non-zero roots of Δ.
    pub free_modes: Spectrum<D>,
    /// Zeros of θ1/Γ1.
    pub nj11: Spectrum<D1>,
    /// Zeros of θ1/Γ2 (= θ2/Γ1).
    pub nj12: Spectrum<D1>,
    /// Zeros of θ2/Γ2.
    pub nj22: Spectrum<D1>,
    /// Zeros of ω/Γ1.
    pub ne1: Spectrum<D1>,
    /// Zeros of ω/Γ2.
    pub ne2: Spectrum<D1>,
    /// Joint 1 locked.
    pub locked1: Locked<D1, D2>,
    /// Joint 2 locked.
    pub locked2: Locked<D1, D2>,
    /// Rigid inertia seen from joint 1 (`M[θ1, θ1]`), kg m².
    pub m11: f64,
    /// Rigid inertia seen from joint 2 (`M[θ2, θ2]`), kg m².
    pub m22: f64,
}

/// Everything of a data sheet but the free modes: the zeros of the five transfers and the two
/// locked-joint cases.
#[derive(Debug, Clone, PartialEq)]
pub struct ZeroSets<D1: Dim, D2: Dim>
where
    DefaultAllocator: Allocator<D1> + Allocator<D2>,
{
    /// nj11, nj12, nj22, ne1, ne2.
    pub zeros: [Spectrum<D1>; 5],
    /// Joint 1 locked.
    pub locked1: Locked<D1, D2>,
    /// Joint 2 locked.
    pub locked2: Locked<D1, D2>,
}

impl<D: Dim> TwoJointSystem<D>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    /// Inertia seen from joint k with the rest of the arm rigid: `eᵀ M e` for the motion `e`
    /// that turns joint k (its angle, and its motor with it when the joint is flexible).
    pub fn rigid_inertia(&self, k: usize) -> f64 {
        joint_inertia(&self.mass, self.angles[k], self.joints[k])
    }
}

/// Inertia seen from a joint with the rest of the arm rigid: `eᵀ M e` for the motion `e` that
/// turns the joint's angle `a` and its drive coordinate `d` with it (`a == d` for a rigid
/// joint).
pub fn joint_inertia<D: Dim>(m: &OMatrix<f64, D, D>, a: usize, d: usize) -> f64
where
    DefaultAllocator: Allocator<D, D>,
{
    if a == d {
        m[(a, a)]
    } else {
        m[(a, a)] + m[(d, d)] + 2.0 * m[(a, d)]
    }
}

impl<D> TwoJointSystem<D>
where
    D: SquareDim,
    DefaultAllocator: EigAlloc<D>,
{
    /// The zero sets with the locked cases; `d1`, `d2` are the dimensions `n − 1` and `n − 2`.
    /// The general algorithm: every set its own pencil ([`zeros`], [`free_modes`]).
    pub fn zero_sets<D1, D2>(
        &self,
        d1: D1,
        d2: D2,
        tol: &Tolerances,
    ) -> Result<ZeroSets<D1, D2>, AnalysisError>
    where
        D1: SquareDim,
        D2: SquareDim,
        DefaultAllocator: EigAlloc<D1> + EigAlloc<D2>,
    {
        let (m, k) = (&self.mass, &self.stiffness);
        let [b1, b2] = &self.inputs;
        let [c1, c2, cw] = &self.outputs;
        // The rigid motions of each system, once for all its sets.
        let rigid = rigid_motions(k, tol)?;
        let z = |b: &OVector<f64, D>, c: &OVector<f64, D>| {
            zeros_with(m, k, Some(&rigid), b, c, d1, tol)
        };
        let locked = |j: usize,
                      b: &OVector<f64, D>,
                      c: &OVector<f64, D>|
         -> Result<Locked<D1, D2>, AnalysisError> {
            let ml = delete(m, j, d1);
            let kl = delete(k, j, d1);
            let bl = delete_vec(b, j, d1);
            let cl = delete_vec(c, j, d1);
            let wl = delete_vec(cw, j, d1);
            let rl = rigid_motions(&kl, tol)?;
            Ok(Locked {
                free_modes: free_spectrum_with(&ml, &kl, rl.0, tol)?,
                colocated: zeros_with(&ml, &kl, Some(&rl), &bl, &cl, d2, tol)?,
                tip: zeros_with(&ml, &kl, Some(&rl), &bl, &wl, d2, tol)?,
            })
        };
        Ok(ZeroSets {
            zeros: [z(b1, c1)?, z(b2, c1)?, z(b2, c2)?, z(b1, cw)?, z(b2, cw)?],
            locked1: locked(self.joints[0], b2, c2)?,
            locked2: locked(self.joints[1], b1, c1)?,
        })
    }

    /// Computes the data sheet; `d1`, `d2` are the dimensions `n − 1` and `n − 2`.
    pub fn datasheet<D1, D2>(
        &self,
        d1: D1,
        d2: D2,
        tol: &Tolerances,
    ) -> Result<DataSheet<D, D1, D2>, AnalysisError>
    where
        D1: SquareDim,
        D2: SquareDim,
        DefaultAllocator: EigAlloc<D1> + EigAlloc<D2>,
    {
        let rigid = rigid_motions(&self.stiffness, tol)?.0;
        let free = free_spectrum_with(&self.mass, &self.stiffness, rigid, tol)?;
        Ok(DataSheet::from_parts(
            free,
            self.zero_sets(d1, d2, tol)?,
            self,
        ))
    }
}

impl<D: Dim, D1: Dim, D2: Dim> DataSheet<D, D1, D2>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D> + Allocator<D1> + Allocator<D2>,
{
    /// The data sheet of `sys` from its free modes and zero sets.
    pub fn from_parts(
        free_modes: Spectrum<D>,
        z: ZeroSets<D1, D2>,
        sys: &TwoJointSystem<D>,
    ) -> Self {
        let [nj11, nj12, nj22, ne1, ne2] = z.zeros;
        DataSheet {
            free_modes,
            nj11,
            nj12,
            nj22,
            ne1,
            ne2,
            locked1: z.locked1,
            locked2: z.locked2,
            m11: sys.rigid_inertia(0),
            m22: sys.rigid_inertia(1),
        }
    }
}

/// A root set in owned form, for reports: every root `[re, im]` and the quoted pairs.
#[derive(Debug, Clone, PartialEq)]
pub struct RootList {
    /// All finite non-zero roots, both members of each ± pair, sorted by modulus.
    pub roots: Vec<Complex<f64>>,
    /// One entry per ± pair (or conjugate quadruple), sorted by modulus.
    pub quoted: Vec<Quoted>,
    /// Pairs of roots at infinity.
    pub at_infinity: usize,
}

impl<D: Dim> From<&Spectrum<D>> for RootList
where
    DefaultAllocator: Allocator<D>,
{
    fn from(s: &Spectrum<D>) -> Self {
        let (roots, quoted) = s.roots_and_quoted();
        RootList {
            roots,
            quoted,
            at_infinity: s.at_infinity,
        }
    }
}

/// A data sheet in owned form: what the CLI prints.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Technique name.
    pub technique: String,
    /// Springs / modes / elements per link.
    pub per_link: usize,
    /// Joint model.
    pub joints: JointModel,
    /// Shape family (assumed modes; [`Shapes::Free`] for the other techniques).
    pub shapes: Shapes,
    /// Reduction of a polynomial model, if any.
    pub reduction: Option<Reduction>,
    /// Polynomial model keeping the last link's tip curvature.
    pub tip_curvature: bool,
    /// Configuration angle, degrees.
    pub theta2_deg: f64,
    /// Degrees of freedom.
    pub n_dof: usize,
    /// Free modes.
    pub free_modes: RootList,
    /// nj11, nj12, nj22, ne1, ne2, in that order.
    pub zeros: [RootList; 5],
    /// Joint 1 locked: free modes, nj22, ne2.
    pub locked1: [RootList; 3],
    /// Joint 2 locked: free modes, nj11, ne1.
    pub locked2: [RootList; 3],
    /// Rigid inertias seen from joint 1 and joint 2, kg m².
    pub rigid_inertia: [f64; 2],
    /// Skeleton of a shape-function technique; `None` for the others.
    pub skeleton: Option<Skeleton>,
}

/// Names of the five transfer-function zero sets, in [`Report::zeros`] order.
pub const ZERO_NAMES: [&str; 5] = ["nj11", "nj12", "nj22", "ne1", "ne2"];

impl<D: Dim, D1: Dim, D2: Dim> DataSheet<D, D1, D2>
where
    DefaultAllocator: Allocator<D> + Allocator<D1> + Allocator<D2>,
{
    /// The owned report.
    pub fn report(
        &self,
        technique: &str,
        per_link: usize,
        theta2_deg: f64,
        n_dof: usize,
    ) -> Report {
        let l = |x: &Locked<D1, D2>| {
            [
                RootList::from(&x.free_modes),
                RootList::from(&x.colocated),
                RootList::from(&x.tip),
            ]
        };
        Report {
            technique: technique.to_string(),
            per_link,
            joints: JointModel::Rigid,
            shapes: Shapes::Free,
            reduction: None,
            tip_curvature: false,
            theta2_deg,
            n_dof,
            free_modes: (&self.free_modes).into(),
            zeros: [
                (&self.nj11).into(),
                (&self.nj12).into(),
                (&self.nj22).into(),
                (&self.ne1).into(),
                (&self.ne2).into(),
            ],
            locked1: l(&self.locked1),
            locked2: l(&self.locked2),
            rigid_inertia: [self.m11, self.m22],
            skeleton: None,
        }
    }
}

impl Report {
    /// The paper's report from the general sheet `c` of the same system, which solves every
    /// problem of the paper's sets (the same matrices, the same solver): `outputs` are the
    /// outputs they read (θ1, θ2, the tip rate), the first two inputs the two joints' torques.
    /// `None` when `c` lacks one of those transfers or locked cases.
    pub fn from_chain(
        c: &ChainSheet,
        outputs: &[String; 3],
        technique: &str,
        per_link: usize,
        theta2_deg: f64,
    ) -> Option<Report> {
        let find = |t: &[TransferZeros], input: usize, output: usize| {
            let i = c.inputs.get(input)?;
            t.iter()
                .find(|t| &t.input == i && t.output == outputs[output])
                .map(|t| t.zeros.clone())
        };
        let t = &c.transfers;
        let locked = |j: usize, other: usize| -> Option<[RootList; 3]> {
            let l = c.locked.get(j)?;
            Some([
                l.free_modes.clone(),
                find(&l.transfers, other, other)?,
                find(&l.transfers, other, 2)?,
            ])
        };
        Some(Report {
            technique: technique.to_string(),
            per_link,
            joints: JointModel::Rigid,
            shapes: Shapes::Free,
            reduction: None,
            tip_curvature: false,
            theta2_deg,
            n_dof: c.n_dof,
            free_modes: c.free_modes.clone(),
            zeros: [
                find(t, 0, 0)?,
                find(t, 1, 0)?,
                find(t, 1, 1)?,
                find(t, 0, 2)?,
                find(t, 1, 2)?,
            ],
            locked1: locked(0, 1)?,
            locked2: locked(1, 0)?,
            rigid_inertia: [c.rigid_inertia.first()?.1, c.rigid_inertia.get(1)?.1],
            skeleton: None,
        })
    }
}

#[derive(Serialize)]
struct JsonLocked1 {
    free_modes: Vec<[f64; 2]>,
    nj22: Vec<[f64; 2]>,
    ne2: Vec<[f64; 2]>,
}

#[derive(Serialize)]
struct JsonLocked2 {
    free_modes: Vec<[f64; 2]>,
    nj11: Vec<[f64; 2]>,
    ne1: Vec<[f64; 2]>,
}

fn pairs(r: &RootList) -> Vec<[f64; 2]> {
    r.roots.iter().map(|z| [z.re, z.im]).collect()
}

impl Report {
    /// Sets the technique's options: shape family, polynomial reduction, tip curvature.
    pub fn set_options(&mut self, shapes: Shapes, reduction: Option<Reduction>, tip: bool) {
        (self.shapes, self.reduction, self.tip_curvature) = (shapes, reduction, tip);
    }

    /// The JSON contract of `secaflex datasheet --json` (README, "JSON output").
    pub fn to_json(&self) -> serde_json::Value {
        let z: serde_json::Map<String, serde_json::Value> = ZERO_NAMES
            .iter()
            .zip(&self.zeros)
            .map(|(n, r)| (n.to_string(), serde_json::json!(pairs(r))))
            .collect();
        let inf: serde_json::Map<String, serde_json::Value> = ZERO_NAMES
            .iter()
            .zip(&self.zeros)
            .map(|(n, r)| (n.to_string(), serde_json::json!(r.at_infinity)))
            .collect();
        let mut v = serde_json::json!({
            "technique": self.technique,
            "per_link": self.per_link,
            "joints": self.joints.name(),
            "theta2_deg": self.theta2_deg,
            "n_dof": self.n_dof,
            "free_modes": pairs(&self.free_modes),
            "zeros": z,
            "zeros_at_infinity": inf,
            "locked": {
                "joint1": JsonLocked1 {
                    free_modes: pairs(&self.locked1[0]),
                    nj22: pairs(&self.locked1[1]),
                    ne2: pairs(&self.locked1[2]),
                },
                "joint2": JsonLocked2 {
                    free_modes: pairs(&self.locked2[0]),
                    nj11: pairs(&self.locked2[1]),
                    ne1: pairs(&self.locked2[2]),
                },
            },
            "rigid_inertia": {"joint1": self.rigid_inertia[0], "joint2": self.rigid_inertia[1]},
        });
        if let Some(o) = v.as_object_mut() {
            insert_options(
                o,
                self.skeleton,
                self.shapes,
                self.reduction,
                self.tip_curvature,
            );
        }
        v
    }
}

/// The technique's options in a data sheet's JSON, each added compatibly.
fn insert_options(
    o: &mut serde_json::Map<String, serde_json::Value>,
    skeleton: Option<Skeleton>,
    shapes: Shapes,
    reduction: Option<Reduction>,
    tip_curvature: bool,
) {
    // Present for the shape-function techniques only.
    // With it (assumed modes), "shapes": "free" | "loaded".
    if let Some(s) = skeleton {
        o.insert("skeleton".into(), serde_json::json!(s.name()));
        o.insert("shapes".into(), serde_json::json!(shapes.name()));
    } else {
        // Polynomial variants only (other outputs are unchanged):
        // "reduce": "truncate" | "project", "tip_curvature": true.
        if let Some(r) = reduction {
            o.insert("reduce".into(), serde_json::json!(r.name()));
        }
        if tip_curvature {
            o.insert("tip_curvature".into(), serde_json::json!(true));
        }
    }
}

/// The data sheet of any arm: the sets of [`ChainSheet`] by input and output name, with the
/// paper's [`Report`] beside them on the arms that have its sets (two joints, an encoder or
/// tachometer on each, a gyrometer on link 2) and no joint locked by the request.
#[derive(Debug, Clone, PartialEq)]
pub struct Sheet {
    /// Technique name.
    pub technique: String,
    /// Springs / modes / elements per link (0 for the exact model).
    pub per_link: usize,
    /// Joint model.
    pub joints: JointModel,
    /// Shape family (assumed modes; [`Shapes::Free`] for the other techniques).
    pub shapes: Shapes,
    /// Reduction of a polynomial model, if any.
    pub reduction: Option<Reduction>,
    /// Polynomial model keeping the last link's tip curvature.
    pub tip_curvature: bool,
    /// Skeleton of a shape-function technique; `None` for the others.
    pub skeleton: Option<Skeleton>,
    /// Configuration angle of each joint but the first (θ2, θ3, …), degrees, by joint name.
    pub configuration_deg: Vec<(String, f64)>,
    /// The joints the request holds locked (the sheet is that of the rest of the arm).
    pub locks: Vec<String>,
    /// The general sets.
    pub chain: ChainSheet,
    /// The paper's sets, on the arms that have them.
    pub paper: Option<Report>,
    /// The outputs the paper's sets read (θ1, θ2, the tip rate), on the arms that have them.
    pub paper_outputs: Option<[String; 3]>,
}

impl Sheet {
    /// The sheet with the header of `r` (technique and options) and its sets kept as the
    /// paper's.
    /// `outputs` are the outputs the paper's sets read (θ1, θ2, the tip rate).
    pub fn with_report(
        r: Report,
        chain: ChainSheet,
        configuration_deg: Vec<(String, f64)>,
        outputs: [String; 3],
    ) -> Self {
        Sheet {
            technique: r.technique.clone(),
            per_link: r.per_link,
            joints: r.joints,
            shapes: r.shapes,
            reduction: r.reduction,
            tip_curvature: r.tip_curvature,
            skeleton: r.skeleton,
            configuration_deg,
            locks: Vec::new(),
            chain,
            paper: Some(r),
            paper_outputs: Some(outputs),
        }
    }

    /// The paper's name of the transfer `input → output` (with joint `locked` locked), on the
    /// paper's arms: nj11 … ne2, and nj^l, ne^l with a joint locked.
    pub fn paper_alias(
        &self,
        locked: Option<&str>,
        input: &str,
        output: &str,
    ) -> Option<&'static str> {
        let outs = self.paper_outputs.as_ref()?;
        let j = self.chain.inputs.iter().position(|i| i == input)?;
        let y = outs.iter().position(|o| o == output)?;
        Some(match (locked.is_some(), j, y) {
            (false, 0, 0) => "nj11",
            (false, 0, 1) | (false, 1, 0) => "nj12",
            (false, 1, 1) => "nj22",
            (false, 0, 2) => "ne1",
            (false, 1, 2) => "ne2",
            (true, _, 2) => "ne^l",
            (true, _, _) => "nj^l",
            _ => return None,
        })
    }

    /// θ2 in degrees, if the arm has a second joint.
    pub fn theta2_deg(&self) -> Option<f64> {
        self.configuration_deg.first().map(|(_, d)| *d)
    }

    /// The JSON of `secaflex datasheet --json`: on the paper's arms every field of
    /// [`Report::to_json`], and for any arm `inputs`, `outputs`, `transfers`, `locked.<joint>`
    /// (`free_modes`, `transfers`), `rigid_inertia.<joint>`, `configuration_deg.<joint>`.
    pub fn to_json(&self) -> serde_json::Value {
        let mut v = match &self.paper {
            Some(r) => r.to_json(),
            None => self.header_json(),
        };
        let Some(o) = v.as_object_mut() else {
            return v;
        };
        let c = &self.chain;
        o.insert("inputs".into(), serde_json::json!(c.inputs));
        o.insert("outputs".into(), serde_json::json!(c.outputs));
        o.insert("transfers".into(), transfers_json(&c.transfers));
        if !self.configuration_deg.is_empty() {
            o.insert(
                "configuration_deg".into(),
                name_map(
                    self.configuration_deg
                        .iter()
                        .map(|(n, d)| (n, serde_json::json!(d))),
                ),
            );
        }
        if !self.locks.is_empty() {
            o.insert("locks".into(), serde_json::json!(self.locks));
        }
        let locked = o.entry("locked").or_insert_with(|| serde_json::json!({}));
        if let Some(locked) = locked.as_object_mut() {
            for l in &c.locked {
                let e = locked
                    .entry(l.joint.clone())
                    .or_insert_with(|| serde_json::json!({}));
                if let Some(e) = e.as_object_mut() {
                    e.entry("free_modes")
                        .or_insert_with(|| serde_json::json!(pairs(&l.free_modes)));
                    e.insert("transfers".into(), transfers_json(&l.transfers));
                }
            }
        }
        let inertia = o
            .entry("rigid_inertia")
            .or_insert_with(|| serde_json::json!({}));
        if let Some(inertia) = inertia.as_object_mut() {
            for (n, m) in &c.rigid_inertia {
                inertia.entry(n.clone()).or_insert(serde_json::json!(m));
            }
        }
        v
    }

    /// The header of an arm without the paper's sets: the keys of [`Report::to_json`] that
    /// every arm has.
    fn header_json(&self) -> serde_json::Value {
        let mut o = serde_json::Map::new();
        o.insert("technique".into(), serde_json::json!(self.technique));
        o.insert("per_link".into(), serde_json::json!(self.per_link));
        o.insert("joints".into(), serde_json::json!(self.joints.name()));
        if let Some(t) = self.theta2_deg() {
            o.insert("theta2_deg".into(), serde_json::json!(t));
        }
        o.insert("n_dof".into(), serde_json::json!(self.chain.n_dof));
        o.insert(
            "free_modes".into(),
            serde_json::json!(pairs(&self.chain.free_modes)),
        );
        insert_options(
            &mut o,
            self.skeleton,
            self.shapes,
            self.reduction,
            self.tip_curvature,
        );
        serde_json::Value::Object(o)
    }
}

fn name_map<'a>(
    entries: impl Iterator<Item = (&'a String, serde_json::Value)>,
) -> serde_json::Value {
    serde_json::Value::Object(entries.map(|(n, v)| (n.clone(), v)).collect())
}

/// Each transfer's JSON; `ill_conditioned` (where the check applies) lists the zeros the
/// transposed solve does not confirm: `{"root": [re, im], "kind", "spread"}`, the root in the
/// first quadrant, `spread` `null` when one solve puts it at infinity.
fn transfers_json(t: &[TransferZeros]) -> serde_json::Value {
    t.iter()
        .map(|t| {
            let mut v = serde_json::json!({
                "input": t.input,
                "output": t.output,
                "zeros": pairs(&t.zeros),
                "zeros_at_infinity": t.zeros.at_infinity,
            });
            if let (Some(u), Some(o)) = (&t.unsettled, v.as_object_mut()) {
                let flagged: Vec<serde_json::Value> = u
                    .iter()
                    .map(|u| {
                        let z = crate::analysis::conditioning::representative(u.root);
                        serde_json::json!({
                            "root": [z.re, z.im],
                            "kind": u.root.kind(),
                            "spread": u.spread,
                        })
                    })
                    .collect();
                o.insert("ill_conditioned".into(), flagged.into());
            }
            v
        })
        .collect()
}
