//! The common modal basis of the paper's §3.3: the representation with the minimum number
//! of parameters, in which models from different techniques can be compared number by number.
//!
//! **Step 1, mass normalisation.** `q = Φ η` with the free modes `K φ = ω² M φ`,
//! `ΦᵀMΦ = I`, `ΦᵀKΦ = diag ω²`; then `η̈ + diag(2ζω) η̇ + diag(ω²) η = B* Γ` with
//! `B* = ΦᵀB` (n × 2) and `y = C* η` with `C* = CΦ` (3 × n: rows θ1, θ2 and the tip angle,
//! whose rate is the gyrometer's ω, so that row applies to `η̇`).
//!
//! **Rigid modes.** ω = 0 is a double eigenvalue: any M-orthonormal basis of the rigid
//! subspace will do, and the solver's is arbitrary. We fix it deterministically:
//! `r₁`, `r₂` are the rigid motions that read `(θ1, θ2) = (1, 0)` and `(0, 1)` on the joint
//! encoders (the arm turning about joint 1 with the elbow fixed, and the elbow turning), and
//! the rigid modes are their Gram–Schmidt orthonormalisation in the M inner product:
//! `φ₁ = r₁/‖r₁‖_M`, `φ₂ ∝ r₂ − (φ₁ᵀMr₂) φ₁`. Equivalently, with the rigid mass matrix
//! `M_r = [r₁ r₂]ᵀ M [r₁ r₂] = L Lᵀ` (Cholesky), the rigid block of `C*` for (θ1, θ2) is
//! `L⁻ᵀ`: upper triangular with a positive diagonal (for the fictitious joints,
//! `C*[θ1, rigid 1] = 1/√M[θ1,θ1]`). The flexible subspaces do not depend on this choice
//! (§3.3: they are M-orthogonal to the whole rigid subspace).
//!
//! **Signs.** Each flexible mode is signed so that `B*[k, Γ1] > 0`.
//!
//! **Step 2, input/output normalisation.** The residue of mode k from input i to output j is
//! `C*[j,k] B*[k,i]`: only products matter. Scaling the flexible coordinate `ηₖ = αₖ ξₖ` with
//! `αₖ = B*[k, Γ1]` (the first actuator is not at a node of mode k) sets the first column of
//! B to 1 for the flexible modes, keeps `M = I`, `K = diag ω²`, and multiplies column k of C
//! by `αₖ`. For colocated joint sensors (`C_θ = Bᵀ`) the θ rows of C are then in the same
//! ratio as the columns of B, so the independent parameters per flexible mode are: ω, the
//! second column of B (`B[k, Γ2]`), the first row of C (`C[θ1, k]`) and the ω row of C.

use nalgebra::{Complex, DMatrix, DVector, Dyn};
use serde_json::json;

use crate::analysis::chain::ChainSystem;
use crate::analysis::datasheet::TwoJointSystem;
use crate::analysis::free_modes;
use crate::analysis::roots::Tolerances;
use crate::analysis::transfer::{frequencies, ArmModel, ChainModel};
use crate::Error;

/// Names of the outputs (rows of C) and inputs (columns of B).
pub const OUTPUT_NAMES: [&str; 3] = ["theta1", "theta2", "tip"];
/// Input names.
pub const INPUT_NAMES: [&str; 2] = ["gamma1", "gamma2"];

/// A modal representation: frequencies, input matrix (n × 2), output matrix (3 × n).
#[derive(Debug, Clone, PartialEq)]
pub struct ModalBasis {
    /// Natural frequency of each modal coordinate, rad/s (rigid modes first, exactly 0).
    pub omega: Vec<f64>,
    /// Number of rigid modes (2).
    pub rigid: usize,
    /// The modal shapes Φ (columns), M-orthonormal (step 1) or scaled (step 2).
    pub shapes: DMatrix<f64>,
    /// B (n × 2): columns Γ1, Γ2.
    pub b: DMatrix<f64>,
    /// C (3 × n): rows θ1, θ2, tip angle (ω = its rate).
    pub c: DMatrix<f64>,
    /// The Euclidean norm of each input column (of the generalised forces, before the modal
    /// transformation): with the modes' norms, the scale of the rounding in `B`.
    pub input_norms: Vec<f64>,
}

/// How many rounding units of `‖φₖ‖ ‖b‖` per coordinate a computed `B*[k, i] = φₖᵀ b` may be
/// off: below `NODE_ROUNDING · n · ε · ‖φₖ‖ ‖b‖` a mode cannot be told from one with a node at
/// the input (a symmetric arm's exact node computes to a few `ε ‖φₖ‖ ‖b‖`).
pub const NODE_ROUNDING: f64 = 16.0;

/// One flexible mode's independent parameters in the normalised basis (§3.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinimalMode {
    /// Natural frequency, rad/s.
    pub omega: f64,
    /// `B[k, Γ2]` (`B[k, Γ1]` is 1).
    pub b2: f64,
    /// `C[θ1, k]`.
    pub c_theta1: f64,
    /// `C[θ2, k]` (equal to `C[θ1, k] · b2` for colocated joint sensors).
    pub c_theta2: f64,
    /// `C[ω, k]` (applies to the modal rate).
    pub c_omega: f64,
}

/// Step 1: the mass-normalised modal basis with the deterministic rigid subspace basis and
/// signs described in the module documentation.
pub fn modal_basis(sys: &TwoJointSystem<Dyn>, tol: &Tolerances) -> Result<ModalBasis, Error> {
    modal_basis_of(
        (&sys.mass, &sys.stiffness),
        &sys.inputs,
        &sys.outputs,
        &sys.outputs[..2],
        tol,
    )
}

/// Step 1 for any chain (see [`crate::analysis::basis`]): one rigid mode per joint, from the
/// motions that read 1 on one joint's drive coordinate and 0 on the others' (what the joint
/// encoders read); C's rows are the chain's outputs in order.
pub fn chain_basis(chain: &ChainSystem, tol: &Tolerances) -> Result<ModalBasis, Error> {
    let n = chain.n_dof();
    let reading: Vec<DVector<f64>> = chain
        .joints
        .iter()
        .map(|&j| DVector::from_fn(n, |i, _| if i == j { 1.0 } else { 0.0 }))
        .collect();
    let rows: Vec<DVector<f64>> = chain.outputs.iter().map(|o| o.row.clone()).collect();
    modal_basis_of(
        (&chain.mass, &chain.stiffness),
        &chain.inputs,
        &rows,
        &reading,
        tol,
    )
}

/// Step 1 on M, K with the input columns `inputs`, the output rows `outputs` and the rows
/// `reading` that fix the rigid subspace's basis (one per rigid mode: motion j reads 1 on row
/// j and 0 on the others).
fn modal_basis_of(
    (m, k): (&DMatrix<f64>, &DMatrix<f64>),
    inputs: &[DVector<f64>],
    outputs: &[DVector<f64>],
    reading: &[DVector<f64>],
    tol: &Tolerances,
) -> Result<ModalBasis, Error> {
    let nr = reading.len();
    let modes = free_modes(m, k, tol)?;
    if modes.rigid != nr {
        return Err(Error::Request(format!(
            "the common modal basis expects the {nr} rigid modes of a free {nr}-joint arm, found {}",
            modes.rigid
        )));
    }
    let omega = frequencies(&modes);
    let n = m.nrows();
    let mut phi = modes.shapes.clone();
    // Rigid block: r_j = rigid motion reading e_j on the rows of `reading`.
    let phi_r = phi.columns(0, nr).into_owned();
    let ct = DMatrix::from_fn(nr, n, |i, j| reading[i][j]);
    let a = &ct * &phi_r;
    let a_inv = a.try_inverse().ok_or_else(|| {
        Error::Request("the rigid modes are not observable from the joint encoders".into())
    })?;
    let r = &phi_r * a_inv;
    let m_norm = |v: &DVector<f64>| v.dot(&(m * v)).sqrt();
    // Gram–Schmidt in the M inner product, in joint order.
    let mut rigid: Vec<DVector<f64>> = Vec::with_capacity(nr);
    for j in 0..nr {
        let rj: DVector<f64> = r.column(j).into_owned();
        let mut v = rj.clone();
        for p in &rigid {
            v = &v - p * p.dot(&(m * &rj));
        }
        let p = &v / m_norm(&v);
        phi.set_column(j, &p);
        rigid.push(p);
    }
    // Signs of the flexible modes: B*[k, Γ1] > 0 (or the first non-negligible of the next
    // inputs, then of the shape, when the mode is at a node of joint 1).
    for k in nr..n {
        let col: DVector<f64> = phi.column(k).into_owned();
        let big = col.amax();
        let key = inputs
            .iter()
            .map(|b| col.dot(b))
            .chain(col.iter().copied())
            .find(|x| x.abs() > 1e-9 * big)
            .unwrap_or(1.0);
        if key < 0.0 {
            phi.set_column(k, &(-col));
        }
    }
    let bmat = DMatrix::from_fn(n, inputs.len(), |i, j| inputs[j][i]);
    let cmat = DMatrix::from_fn(outputs.len(), n, |i, j| outputs[i][j]);
    Ok(ModalBasis {
        omega,
        rigid: nr,
        b: phi.transpose() * bmat,
        c: cmat * &phi,
        shapes: phi,
        input_norms: inputs.iter().map(|b| b.norm()).collect(),
    })
}

impl ModalBasis {
    /// The level below which `B*[k, Γ1]` of mode `k` is rounding: [`NODE_ROUNDING`] `· n · ε
    /// · ‖φₖ‖ ‖b₁‖`, relative to the mode's own shape and the input (not to the other modes:
    /// the high modes of a finely discretised arm barely move joint 1, and do move it).
    pub fn node_level(&self, k: usize) -> f64 {
        let n = self.omega.len() as f64;
        let b1 = self.input_norms.first().copied().unwrap_or(0.0);
        NODE_ROUNDING * n * f64::EPSILON * self.shapes.column(k).norm() * b1
    }

    /// Step 2: the flexible coordinates scaled so that `B[k, Γ1] = 1` (§3.3). Fails when the
    /// first actuator sits at a node of a flexible mode, or so close to one that rounding
    /// cannot tell ([`ModalBasis::node_level`]).
    pub fn normalised(&self) -> Result<ModalBasis, Error> {
        let n = self.omega.len();
        let mut out = self.clone();
        for k in self.rigid..n {
            let alpha = self.b[(k, 0)];
            let level = self.node_level(k);
            if alpha.abs() <= level {
                return Err(Error::Request(format!(
                    "flexible mode {} ({:.2} rad/s) is not excited by Γ1 as far as rounding can tell: \
                     |B*[k, Γ1]| = {:.2e} is within the rounding level {level:.2e} of the mode's \
                     shape and input (joint 1 at a node of the mode, or too near one to tell); the \
                     §3.3 normalisation needs B*[k, Γ1] ≠ 0",
                    k - self.rigid + 1,
                    self.omega[k],
                    alpha.abs()
                )));
            }
            for j in 0..self.b.ncols() {
                out.b[(k, j)] /= alpha;
            }
            for i in 0..self.c.nrows() {
                out.c[(i, k)] *= alpha;
            }
            for i in 0..n {
                out.shapes[(i, k)] *= alpha;
            }
        }
        Ok(out)
    }

    /// Residue of mode `k` from input `i` (0, 1) to output `j` (0 θ1, 1 θ2, 2 tip angle).
    pub fn residue(&self, i: usize, j: usize, k: usize) -> f64 {
        self.c[(j, k)] * self.b[(k, i)]
    }

    /// The transfer from input `i` to output `j` at `s`, modal damping `zeta` on the
    /// flexible modes; output 2 is the tip rate ω (a factor `s`).
    pub fn eval(&self, i: usize, j: usize, s: Complex<f64>, zeta: f64) -> Complex<f64> {
        let s2 = s * s;
        let mut h = Complex::new(0.0, 0.0);
        for (k, &w) in self.omega.iter().enumerate() {
            let den = if k < self.rigid {
                s2
            } else {
                s2 + s * (2.0 * zeta * w) + w * w
            };
            h += Complex::new(self.residue(i, j, k), 0.0) / den;
        }
        if j == 2 {
            h * s
        } else {
            h
        }
    }

    /// The independent parameters of each flexible mode (meaningful on the normalised basis).
    pub fn minimal(&self) -> Vec<MinimalMode> {
        (self.rigid..self.omega.len())
            .map(|k| MinimalMode {
                omega: self.omega[k],
                b2: self.b[(k, 1)],
                c_theta1: self.c[(0, k)],
                c_theta2: self.c[(1, k)],
                c_omega: self.c[(2, k)],
            })
            .collect()
    }
}

/// Both steps for a model, for printing.
#[derive(Debug, Clone)]
pub struct BasisReport {
    /// Model label.
    pub label: String,
    /// Technique, per link, θ2 (degrees), DOF.
    pub technique: String,
    /// Springs / modes per link.
    pub per_link: usize,
    /// Configuration, degrees.
    pub theta2_deg: f64,
    /// Step 1.
    pub mass_normalised: ModalBasis,
    /// Step 2.
    pub normalised: ModalBasis,
    /// The names of a chain's inputs and outputs; `None` for the paper's layout (inputs Γ1,
    /// Γ2; outputs θ1, θ2 and the tip angle).
    pub names: Option<ChainNames>,
}

/// The inputs and outputs of a chain's basis, by name.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainNames {
    /// `<joint>.torque`, one per column of B.
    pub inputs: Vec<String>,
    /// The sensors, one per row of C.
    pub outputs: Vec<String>,
    /// Whether each output is a rate (its row of C applies to `η̇`).
    pub rate: Vec<bool>,
    /// The configuration angles (`theta2`, degrees), ….
    pub angles_deg: Vec<(String, f64)>,
}

impl BasisReport {
    /// Both steps for `model`.
    pub fn new(model: &ArmModel, tol: &Tolerances) -> Result<BasisReport, Error> {
        let mass_normalised = modal_basis(&model.system, tol)?;
        let normalised = mass_normalised.normalised()?;
        Ok(BasisReport {
            label: model.label(),
            technique: model.technique.clone(),
            per_link: model.per_link,
            theta2_deg: model.theta2_deg,
            mass_normalised,
            normalised,
            names: None,
        })
    }

    /// Both steps for any chain model: one rigid mode per joint, B's columns the joints'
    /// torques, C's rows the sensors.
    pub fn of_chain(model: &ChainModel, tol: &Tolerances) -> Result<BasisReport, Error> {
        let chain = &model.chain;
        let mass_normalised = chain_basis(chain, tol)?;
        let normalised = mass_normalised.normalised()?;
        let angle = |n: &str| model.angles_deg.iter().find(|(a, _)| a == n).map(|a| a.1);
        Ok(BasisReport {
            label: model.label(),
            technique: model.technique.clone(),
            per_link: model.per_link,
            theta2_deg: angle("theta2").unwrap_or(0.0),
            mass_normalised,
            normalised,
            names: Some(ChainNames {
                inputs: (0..chain.joint_names.len())
                    .map(|j| chain.input_name(j))
                    .collect(),
                outputs: chain.outputs.iter().map(|o| o.name.clone()).collect(),
                rate: chain.outputs.iter().map(|o| o.rate).collect(),
                angles_deg: model.angles_deg.clone(),
            }),
        })
    }

    /// The text of a chain's basis: B and C of step 2, the residues of every input → output.
    fn chain_text(&self, names: &ChainNames) -> String {
        use std::fmt::Write as _;
        let mut o = String::new();
        let b = &self.normalised;
        let n = b.omega.len();
        let _ = writeln!(o, "Common modal basis: {}, {} DOF", self.label, n);
        let _ = writeln!(
            o,
            "η̈ + diag(2ζω) η̇ + diag(ω²) η = B u,  y = C η (C η̇ for the rate sensors: {})   (SI)",
            rate_list(names)
        );
        let _ = writeln!(
            o,
            "Rigid modes: M-orthonormal Gram–Schmidt of the motions turning one joint at a time, from the base outwards."
        );
        let _ = writeln!(
            o,
            "Flexible modes: M-orthonormal, then scaled so that B[k, {}] = 1.",
            names.inputs[0]
        );
        let _ = writeln!(o);
        let width = |v: &[String]| v.iter().map(|n| n.chars().count() + 2).fold(11, usize::max);
        let (wb, wc) = (width(&names.inputs), width(&names.outputs));
        let mut head = format!("  {:<8} {:>10}", "mode", "ω rad/s");
        for i in &names.inputs {
            let _ = write!(head, " {:>wb$}", format!("B {i}"));
        }
        let _ = write!(head, "  ");
        for y in &names.outputs {
            let _ = write!(head, " {:>wc$}", format!("C {y}"));
        }
        let _ = writeln!(o, "{}", head.trim_end());
        for k in 0..n {
            let name = if k >= b.rigid {
                format!("flex {}", k - b.rigid + 1)
            } else {
                format!("rigid {}", k + 1)
            };
            let _ = write!(o, "  {:<8} {:>10.3}", name, b.omega[k]);
            for i in 0..b.b.ncols() {
                let _ = write!(o, " {:>wb$.5}", b.b[(k, i)]);
            }
            let _ = write!(o, "  ");
            for j in 0..b.c.nrows() {
                let _ = write!(o, " {:>wc$.5}", b.c[(j, k)]);
            }
            let _ = writeln!(o);
        }
        let _ = writeln!(o);
        let _ = writeln!(
            o,
            "Residues C[j,k]·B[k,i] of the flexible modes (the same in both steps):"
        );
        for (name, i, j) in pairs(names) {
            let r: Vec<String> = (b.rigid..n)
                .map(|k| format!("{:.3e}", b.residue(i, j, k)))
                .collect();
            let _ = writeln!(o, "  {name}: {}", r.join("  "));
        }
        o
    }

    /// The JSON of a chain's basis (see docs/study.md).
    fn chain_json(&self, names: &ChainNames) -> serde_json::Value {
        let step = |b: &ModalBasis| json!({"b": rows(&b.b), "c": rows(&b.c)});
        let b = &self.normalised;
        let residues: serde_json::Map<String, serde_json::Value> = pairs(names)
            .into_iter()
            .map(|(name, i, j)| {
                let r: Vec<f64> = (b.rigid..b.omega.len())
                    .map(|k| b.residue(i, j, k))
                    .collect();
                (name, json!(r))
            })
            .collect();
        let angles: serde_json::Map<String, serde_json::Value> = names
            .angles_deg
            .iter()
            .map(|(n, d)| (format!("{n}_deg"), json!(d)))
            .collect();
        let mut v = json!({
            "technique": self.technique,
            "per_link": self.per_link,
            "n_dof": b.omega.len(),
            "rigid": b.rigid,
            "omega": b.omega,
            "inputs": names.inputs,
            "outputs": names.outputs,
            "rate": names.rate,
            "mass_normalised": step(&self.mass_normalised),
            "normalised": step(&self.normalised),
            "residues": residues,
        });
        if let Some(o) = v.as_object_mut() {
            o.extend(angles);
        }
        v
    }

    /// The data-sheet text.
    pub fn text(&self) -> String {
        if let Some(names) = &self.names {
            return self.chain_text(names);
        }
        use std::fmt::Write as _;
        let mut o = String::new();
        let b = &self.normalised;
        let n = b.omega.len();
        let _ = writeln!(
            o,
            "Common modal basis (paper §3.3): {}, {} DOF",
            self.label, n
        );
        let _ = writeln!(
            o,
            "η̈ + diag(2ζω) η̇ + diag(ω²) η = B Γ,  [θ1; θ2] = C_θ η,  ω_tip = C_ω η̇   (SI: rad, N m, s)"
        );
        let _ = writeln!(
            o,
            "Rigid modes: M-orthonormal Gram–Schmidt of the motions reading (θ1, θ2) = (1, 0) then (0, 1)."
        );
        let _ = writeln!(
            o,
            "Flexible modes: M-orthonormal, then scaled so that B[k, Γ1] = 1; independent parameters in [brackets]."
        );
        let _ = writeln!(o);
        let _ = writeln!(
            o,
            "  {:<8} {:>10} {:>11} {:>11}   {:>11} {:>11} {:>11}",
            "mode", "ω rad/s", "B Γ1", "B Γ2", "C θ1", "C θ2", "C ω"
        );
        let cell = |x: f64, free: bool| {
            let s = format!("{x:.5}");
            if free {
                format!("{:>11}", format!("[{s}]"))
            } else {
                format!("{s:>11}")
            }
        };
        for k in 0..n {
            let flex = k >= b.rigid;
            let name = if flex {
                format!("flex {}", k - b.rigid + 1)
            } else {
                format!("rigid {}", k + 1)
            };
            let w = if flex {
                format!("{:>10}", format!("[{:.3}]", b.omega[k]))
            } else {
                format!("{:>10}", "0")
            };
            let _ = writeln!(
                o,
                "  {:<8} {} {} {}   {} {} {}",
                name,
                w,
                cell(b.b[(k, 0)], false),
                cell(b.b[(k, 1)], flex),
                cell(b.c[(0, k)], flex),
                cell(b.c[(1, k)], false),
                cell(b.c[(2, k)], flex),
            );
        }
        let _ = writeln!(o);
        let _ = writeln!(
            o,
            "Residues C[j,k]·B[k,i] of the flexible modes (the same in both steps):"
        );
        let _ = writeln!(
            o,
            "  {:<8} {:>11} {:>11} {:>11} {:>11} {:>11}",
            "mode", "nj11", "nj12", "nj22", "ne1", "ne2"
        );
        for k in b.rigid..n {
            let r = |i, j| format!("{:>11.3e}", b.residue(i, j, k));
            let _ = writeln!(
                o,
                "  {:<8} {} {} {} {} {}",
                format!("flex {}", k - b.rigid + 1),
                r(0, 0),
                r(1, 0),
                r(1, 1),
                r(0, 2),
                r(1, 2)
            );
        }
        o
    }

    /// The JSON shape of `secaflex basis --json` (README; a chain's in docs/study.md).
    pub fn to_json(&self) -> serde_json::Value {
        if let Some(names) = &self.names {
            return self.chain_json(names);
        }
        let step = |b: &ModalBasis| json!({"b": rows(&b.b), "c": rows(&b.c)});
        let b = &self.normalised;
        let minimal: Vec<_> = b
            .minimal()
            .iter()
            .map(|m| {
                json!({"omega": m.omega, "b_gamma2": m.b2, "c_theta1": m.c_theta1,
                       "c_theta2": m.c_theta2, "c_omega": m.c_omega})
            })
            .collect();
        let residues: serde_json::Map<String, serde_json::Value> = [
            ("nj11", 0, 0),
            ("nj12", 1, 0),
            ("nj22", 1, 1),
            ("ne1", 0, 2),
            ("ne2", 1, 2),
        ]
        .iter()
        .map(|&(name, i, j)| {
            let r: Vec<f64> = (b.rigid..b.omega.len())
                .map(|k| b.residue(i, j, k))
                .collect();
            (name.to_string(), json!(r))
        })
        .collect();
        json!({
            "technique": self.technique,
            "per_link": self.per_link,
            "theta2_deg": self.theta2_deg,
            "n_dof": b.omega.len(),
            "rigid": b.rigid,
            "omega": b.omega,
            "inputs": INPUT_NAMES,
            "outputs": OUTPUT_NAMES,
            "mass_normalised": step(&self.mass_normalised),
            "normalised": step(&self.normalised),
            "minimal": minimal,
            "residues": residues,
        })
    }
}

/// A matrix as its rows.
fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

/// Every input → output pair, inputs outer: (`hub.torque → tip`, input, output).
fn pairs(names: &ChainNames) -> Vec<(String, usize, usize)> {
    let mut out = Vec::new();
    for (i, u) in names.inputs.iter().enumerate() {
        for (j, y) in names.outputs.iter().enumerate() {
            out.push((format!("{u} → {y}"), i, j));
        }
    }
    out
}

/// The rate sensors, comma-separated (`none` when there are none).
fn rate_list(names: &ChainNames) -> String {
    let r: Vec<&str> = names
        .outputs
        .iter()
        .zip(&names.rate)
        .filter(|(_, &r)| r)
        .map(|(n, _)| n.as_str())
        .collect();
    if r.is_empty() {
        "none".into()
    } else {
        r.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three inertias in a row, `J₀ — k — J₁ — k — J₂`, joint 1 the middle one: with equal
    /// ends the antisymmetric mode `(1, 0, −1)` (ω² = k/J₀, closed form) has an exact node at
    /// the middle, so a torque there does not excite it; with unequal ends it does.
    fn three_inertias(ends: (f64, f64), input: usize) -> ModalBasis {
        let m = DMatrix::from_diagonal(&DVector::from_vec(vec![ends.0, 3.0, ends.1]));
        let k = DMatrix::from_row_slice(3, 3, &[1.0, -1.0, 0.0, -1.0, 2.0, -1.0, 0.0, -1.0, 1.0])
            * 250.0;
        let e = |i: usize| DVector::from_fn(3, |j, _| if j == i { 1.0 } else { 0.0 });
        modal_basis_of(
            (&m, &k),
            &[e(input)],
            &[e(0), e(2)],
            &[e(1)],
            &Tolerances::default(),
        )
        .unwrap()
    }

    #[test]
    fn a_joint_at_an_exact_node_is_reported() {
        let b = three_inertias((1.0, 1.0), 1);
        // The antisymmetric mode at ω = √(k/J₀) = √250.
        assert!(b.omega.iter().any(|w| (w - 250f64.sqrt()).abs() < 1e-9 * w));
        let err = b.normalised().unwrap_err().to_string();
        assert!(
            err.contains("not excited by Γ1") && err.contains("node"),
            "{err}"
        );
    }

    #[test]
    fn a_joint_off_the_nodes_normalises() {
        assert!(three_inertias((1.0, 1.5), 1).normalised().is_ok());
        assert!(three_inertias((1.0, 1.0), 0).normalised().is_ok());
    }
}
