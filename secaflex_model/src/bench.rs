//! `secaflex bench`: a short in-process measurement of the fixed-size path against the
//! dynamic one, without the criterion harness (the criterion benches of `secaflex_criterion` measure the same
//! operations with it).
//!
//! Operations, at the spec's parameters and a given θ2:
//! - `assembly`: M, K, B, C (generated code vs the evaluator's `DMatrix`);
//! - `free_modes`: ω² and mass-normalised shapes;
//! - `zeros`: the five zero sets nj11, nj12, nj22, ne1, ne2 and both locked-joint cases
//!   (free modes, colocated and tip zeros);
//! - `datasheet`: assembly, all poles and zeros and the owned [`Report`](crate::Report);
//! - `sweep`: `points` values of θ2 over [−180°, 180°), assembly and all poles and zeros.
//!
//! Three paths: `fixed` (generated code, condensed analysis where the generator's structure
//! applies), `fixed_generic` (generated code, the generic algorithm on `SMatrix`) and
//! `dynamic` (modelgen's evaluator, the generic algorithm on `DMatrix`). Each figure is the
//! median over samples of the time per call; a sample repeats the call enough times to last
//! about `budget / 25`.
//!
//! The models of the 3-link arm (`three_link.fictitious2`, …: [`crate::three_link::NAMES`])
//! are measured on the general data sheet of any chain ([`ChainSystem`]): `zeros` is every
//! input → output transfer (with its transposed check) and each joint locked in turn (free
//! modes and transfers), `datasheet` assembly and the owned [`ChainSheet`], `sweep` the same
//! over θ2 (the other angles at the spec's values). Their fixed path condenses the rigid joints
//! out ([`crate::model::chain_condensed`], up to three: every problem an `NF × NF` one), their
//! `fixed_generic` path is the generic algorithm on `SMatrix`; the targets are the 6-DOF
//! model's scaled to the size ([`scaled_target`]).

use std::hint::black_box;
use std::time::{Duration, Instant};

use nalgebra::{Const, Dyn};

use crate::analysis::chain::ChainSystem;
use crate::analysis::free_modes;
use crate::analysis::roots::Tolerances;
use crate::generated::Params;
use crate::model::chain_condensed::zero_sets as chain_zero_sets;
use crate::model::dynamic::DynamicModel;
use crate::model::fixed::{
    chain_sheet, chain_sheet_generic, condensed_zero_sets, def_report, fixed_free_modes,
    free_modes_in, owned, report, FixedDef,
};
use crate::model::generated::{ChainVisitor, GeneratedParams};
use crate::Error;

/// What to measure and for how long.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Configuration angle, rad.
    pub theta2: f64,
    /// Time spent measuring each operation on each path.
    pub budget: Duration,
    /// Points of the θ2 sweep.
    pub sweep_points: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            theta2: 0.0,
            budget: Duration::from_millis(120),
            sweep_points: 1000,
        }
    }
}

/// One operation measured on the three paths (median time per call, ns).
#[derive(Debug, Clone, PartialEq)]
pub struct Timing {
    /// Operation name (`assembly`, `free_modes`, `zeros`, `datasheet`, `sweep`).
    pub op: &'static str,
    /// Fixed-size path, condensed where possible.
    pub fixed_ns: f64,
    /// Fixed-size matrices, generic algorithm.
    pub fixed_generic_ns: f64,
    /// Dynamic path.
    pub dynamic_ns: f64,
    /// The target for the 6-DOF model, ns.
    pub target_ns: f64,
}

impl Timing {
    /// `dynamic / fixed`.
    pub fn ratio(&self) -> f64 {
        self.dynamic_ns / self.fixed_ns
    }
}

/// The measurements of one model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelBench {
    /// Model name.
    pub model: &'static str,
    /// Degrees of freedom.
    pub n_dof: usize,
    /// θ2, degrees.
    pub theta2_deg: f64,
    /// Points of the sweep.
    pub sweep_points: usize,
    /// The other configuration angles (runtime parameter, degrees) at the spec's values:
    /// `theta3` … of a chain model, none for SECAFLEX's.
    pub other_angles_deg: Vec<(String, f64)>,
    /// True for a chain model (the general data sheet; targets scaled to its size).
    pub chain: bool,
    /// One entry per operation.
    pub timings: Vec<Timing>,
}

/// The clock of the measurements: this thread's CPU time where the system gives it (so that
/// time slices lost to other processes on a loaded machine do not count), else wall time.
#[derive(Debug, Clone, Copy)]
enum Clock {
    Cpu(cpu_time::ThreadTime),
    Wall(Instant),
}

impl Clock {
    fn now() -> Self {
        match cpu_time::ThreadTime::try_now() {
            Ok(t) => Clock::Cpu(t),
            Err(_) => Clock::Wall(Instant::now()),
        }
    }

    fn elapsed(&self) -> Duration {
        match self {
            Clock::Cpu(t) => t.elapsed(),
            Clock::Wall(t) => t.elapsed(),
        }
    }
}

/// True if the measurements use the thread's CPU time.
pub fn cpu_clock() -> bool {
    matches!(Clock::now(), Clock::Cpu(_))
}

/// Median time per call of `f`, ns, measured for about `budget` (thread CPU time where
/// available).
pub fn median_ns(mut f: impl FnMut(), budget: Duration) -> f64 {
    // Calibrate: grow the batch until it lasts budget / 25 (at least one call).
    let target = budget / 25;
    let mut batch = 1u64;
    loop {
        let t = Clock::now();
        for _ in 0..batch {
            f();
        }
        let e = t.elapsed();
        if e >= target || batch >= 1 << 30 {
            break;
        }
        batch = if e.is_zero() {
            batch * 16
        } else {
            // Aim a little past the target.
            let scale = target.as_secs_f64() / e.as_secs_f64();
            (batch as f64 * scale.clamp(1.5, 16.0)).ceil() as u64
        };
    }
    let mut samples = Vec::new();
    let start = Clock::now();
    while samples.len() < 5 || (start.elapsed() < budget && samples.len() < 1000) {
        let t = Clock::now();
        for _ in 0..batch {
            f();
        }
        samples.push(t.elapsed().as_secs_f64() * 1e9 / batch as f64);
    }
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// The targets for the 6-DOF model (ns): assembly, free modes, zeros, data sheet,
/// sweep of 1000 points.
pub const TARGETS_NS: [(&str, f64); 5] = [
    ("assembly", 50.0),
    ("free_modes", 1_500.0),
    ("zeros", 20_000.0),
    ("datasheet", 30_000.0),
    ("sweep", 30_000_000.0),
];

/// Required `dynamic / fixed` ratio.
pub const TARGET_RATIO: f64 = 5.0;

fn target(op: &str) -> f64 {
    TARGETS_NS
        .iter()
        .find(|(n, _)| *n == op)
        .map_or(f64::NAN, |(_, t)| *t)
}

/// The 6-DOF target of `op` for a sweep of `points` points: the sweep's 1000-point target
/// in proportion (a run with `--points 100` is held to a tenth of it), the others as they are.
fn target_at(op: &str, points: usize) -> f64 {
    match op {
        "sweep" => target(op) * points as f64 / 1000.0,
        _ => target(op),
    }
}

/// The θ2 values of a sweep of `n` points over [−π, π).
pub fn sweep_angles(n: usize) -> impl Iterator<Item = f64> {
    (0..n).map(move |i| -std::f64::consts::PI + 2.0 * std::f64::consts::PI * i as f64 / n as f64)
}

/// The dynamic model of the generated model `name`, from the spec it was generated from.
pub fn dynamic_model(name: &str, theta2: f64) -> Result<DynamicModel, Error> {
    dynamic_model_of((crate::SPEC_NAME, crate::SPEC_TEXT), name, theta2)
}

/// The dynamic model of the `[[model]]` `name` of the spec `(file name, text)`, at θ2.
fn dynamic_model_of(spec: (&str, &str), name: &str, theta2: f64) -> Result<DynamicModel, Error> {
    let arm = modelgen::parse_str(spec.0, spec.1)?;
    let req = arm
        .models
        .iter()
        .find(|m| m.name == name)
        .ok_or_else(|| Error::Request(format!("the spec has no model {name}")))?;
    let mut dm = DynamicModel::new(&arm, req.technique)?;
    dm.params.set("theta2", theta2)?;
    Ok(dm)
}

/// The 6-DOF target of `op` scaled to a chain model of `n` coordinates whose data sheet
/// solves `problems` eigenproblems (ns): the assembly by the entries (`(n/6)²`), the free
/// modes by the cost of one dense eigenproblem (`(n/6)³`), the zeros, the data sheet and the
/// sweep by that and the number of problems against the 2-joint data sheet's 12 (free modes,
/// five zero sets, two locked cases of three sets); the sweep's for `points` points.
pub fn scaled_target(op: &str, n: usize, problems: usize, points: usize) -> f64 {
    let r = n as f64 / 6.0;
    target_at(op, points)
        * match op {
            "assembly" => r * r,
            "free_modes" => r * r * r,
            _ => r * r * r * problems as f64 / 12.0,
        }
}

/// The dynamic path's time per call of each operation (ns), in the order of
/// [`TARGETS_NS`]: assembly, free modes, zeros, data sheet, sweep.
fn dynamic_ns(dm: &mut DynamicModel, opts: &Options, tol: &Tolerances) -> Result<[f64; 5], Error> {
    let budget = opts.budget;
    let dmats = dm.matrices();
    let n = dmats.mass.nrows();
    let dsys = dm.system()?;
    dm.report(tol)?;
    let asm = median_ns(|| drop(black_box(black_box(&*dm).matrices())), budget);
    let modes = median_ns(
        || {
            drop(black_box(free_modes(
                black_box(&dmats.mass),
                black_box(&dmats.stiffness),
                tol,
            )))
        },
        budget,
    );
    let zeros = median_ns(
        || {
            drop(black_box(black_box(&dsys).zero_sets(
                Dyn(n - 1),
                Dyn(n - 2),
                tol,
            )))
        },
        budget,
    );
    let sheet = median_ns(|| drop(black_box(black_box(&*dm).report(tol))), budget);
    let sweep = median_ns(
        || {
            for th in sweep_angles(opts.sweep_points) {
                if dm.params.set("theta2", th).is_ok() {
                    if let Ok(sys) = dm.system() {
                        drop(black_box(sys.datasheet(Dyn(n - 1), Dyn(n - 2), tol)));
                    }
                }
            }
        },
        budget,
    );
    Ok([asm, modes, zeros, sheet, sweep])
}

crate::fixed_size_fn! {
    /// Measures one generated model (see [`measure`]).
    pub fn run[
        const N: usize,
        const N1: usize,
        const N2: usize,
        const NU: usize,
        const NY: usize,
        const NF: usize,
    ](
        def: &FixedDef<N, NU, NY, NF>,
        opts: &Options,
    ) -> Result<ModelBench, Error> {
        let tol = Tolerances::default();
        let budget = opts.budget;
        let p = Params {
            theta2: opts.theta2,
            ..Params::default()
        };
        let condensation = def.condensation::<N2>();
        let c = condensation.as_ref();
        let mut dm = dynamic_model(def.meta.name, opts.theta2)?;
        // Inputs of the analysis operations, built once.
        let fixed = def.model(&p);
        let fsys = fixed.system()?;
        // Check once that the path works (so the timed closures can ignore their results).
        def_report::<N, N1, N2, NU, NY, NF>(def, &p, &tol)?;
        let dynamic = dynamic_ns(&mut dm, opts, &tol)?;

        let mut timings = Vec::new();
        let mut push = |op: &'static str, f: f64, g: f64| {
            let d = dynamic[timings.len()];
            timings.push(Timing {
                op,
                fixed_ns: f,
                fixed_generic_ns: g,
                dynamic_ns: d,
                target_ns: target_at(op, opts.sweep_points),
            });
        };

        let asm = median_ns(
            || {
                black_box(def.model(black_box(&p)));
            },
            budget,
        );
        push("assembly", asm, asm);

        let (m, k) = (&fixed.mass, &fixed.stiffness);
        let (mo, ko) = (owned(m), owned(k));
        push(
            "free_modes",
            median_ns(
                || {
                    drop(black_box(free_modes_in(
                        black_box(m),
                        black_box(k),
                        c,
                        &tol,
                    )))
                },
                budget,
            ),
            median_ns(
                || drop(black_box(free_modes(black_box(&mo), black_box(&ko), &tol))),
                budget,
            ),
        );

        push(
            "zeros",
            median_ns(
                || {
                    let sys = black_box(&fsys);
                    let z = c.and_then(|c| condensed_zero_sets::<N, N1, N2, NF>(sys, c, &tol));
                    match z {
                        Some(z) => drop(black_box(z)),
                        None => drop(black_box(sys.zero_sets(Const::<N1>, Const::<N2>, &tol))),
                    }
                },
                budget,
            ),
            median_ns(
                || {
                    drop(black_box(black_box(&fsys).zero_sets(
                        Const::<N1>,
                        Const::<N2>,
                        &tol,
                    )))
                },
                budget,
            ),
        );

        push(
            "datasheet",
            median_ns(
                || {
                    drop(black_box(def_report::<N, N1, N2, NU, NY, NF>(
                        def,
                        black_box(&p),
                        &tol,
                    )))
                },
                budget,
            ),
            median_ns(
                || {
                    drop(black_box(report::<N, N1, N2, NU, NY>(
                        &def.model(black_box(&p)),
                        crate::degrees(p.theta2),
                        &tol,
                    )))
                },
                budget,
            ),
        );

        let points = opts.sweep_points;
        let sweep_fixed = |condense: bool| {
            let mut q = p;
            for th in sweep_angles(points) {
                q.theta2 = th;
                let model = def.model(black_box(&q));
                let st = if condense { c } else { None };
                drop(black_box(model.datasheet_in::<N1, N2, NF>(st, &tol)));
            }
        };
        let sf = median_ns(|| sweep_fixed(true), budget);
        let sg = median_ns(|| sweep_fixed(false), budget);
        push("sweep", sf, sg);

        Ok(ModelBench {
            model: def.meta.name,
            n_dof: N,
            theta2_deg: crate::degrees(opts.theta2),
            sweep_points: points,
            other_angles_deg: Vec::new(),
            chain: false,
            timings,
        })
    }
}

/// The dynamic path's time per call of each operation of a chain model (ns), in the order of
/// [`TARGETS_NS`].
fn chain_dynamic_ns(
    dm: &mut DynamicModel,
    opts: &Options,
    tol: &Tolerances,
) -> Result<[f64; 5], Error> {
    let budget = opts.budget;
    let chain = dm.chain_with(&dm.params);
    chain.sheet(tol)?;
    let asm = median_ns(|| drop(black_box(black_box(&*dm).matrices())), budget);
    let (m, k) = (&chain.mass, &chain.stiffness);
    let modes = median_ns(
        || drop(black_box(free_modes(black_box(m), black_box(k), tol))),
        budget,
    );
    let zeros = median_ns(|| drop(black_box(black_box(&chain).zero_sets(tol))), budget);
    let sheet = median_ns(
        || {
            let dm = black_box(&*dm);
            drop(black_box(dm.chain_with(&dm.params).sheet(tol)));
        },
        budget,
    );
    let sweep = median_ns(
        || {
            for th in sweep_angles(opts.sweep_points) {
                if dm.params.set("theta2", th).is_ok() {
                    drop(black_box(dm.chain_with(&dm.params).sheet(tol)));
                }
            }
        },
        budget,
    );
    Ok([asm, modes, zeros, sheet, sweep])
}

crate::fixed_size_fn! {
    /// Measures one generated chain model, `name` its prefixed name and `spec` the `(file
    /// name, text)` it was generated from (see [`measure`]).
    pub fn run_chain[
        const N: usize,
        const N1: usize,
        const N2: usize,
        const NU: usize,
        const NY: usize,
        const NF: usize,
        P: GeneratedParams,
    ](
        def: &FixedDef<N, NU, NY, NF, P>,
        name: &'static str,
        spec: (&str, &str),
        opts: &Options,
    ) -> Result<ModelBench, Error> {
        let tol = Tolerances::default();
        let budget = opts.budget;
        let mut p = P::default();
        if !p.set_param("theta2", opts.theta2) {
            return Err(Error::Request(format!("the model {name} has no angle theta2")));
        }
        let mut dm = dynamic_model_of(spec, def.meta.name, opts.theta2)?;
        let chain: ChainSystem<Const<N>> = def.chain(&p);
        let s = def.structure();
        let s = s.as_ref();
        // Check once that the path works (so the timed closures can ignore their results).
        chain_sheet::<N, N1, N2, NU, NY, NF, P>(def, &p, &tol)?;
        let dynamic = chain_dynamic_ns(&mut dm, opts, &tol)?;
        let problems = chain.problem_count();
        let fm = def.model(&p);
        let (m, k) = (&fm.mass, &fm.stiffness);
        let (mo, ko) = (owned(m), owned(k));
        let points = opts.sweep_points;
        let sweep = |condense: bool| {
            let mut q = p;
            for th in sweep_angles(points) {
                q.set_param("theta2", th);
                let q = black_box(&q);
                if condense {
                    drop(black_box(chain_sheet::<N, N1, N2, NU, NY, NF, P>(def, q, &tol)));
                } else {
                    drop(black_box(chain_sheet_generic::<N, N1, N2, NU, NY, NF, P>(
                        def, q, &tol,
                    )));
                }
            }
        };
        let asm = median_ns(
            || {
                black_box(def.model(black_box(&p)));
            },
            budget,
        );
        let fixed = [
            asm,
            median_ns(
                || {
                    drop(black_box(fixed_free_modes(
                        black_box(m),
                        black_box(k),
                        s,
                        &tol,
                    )))
                },
                budget,
            ),
            median_ns(
                || {
                    drop(black_box(chain_zero_sets::<N, N1, N2, NF>(
                        black_box(&chain),
                        s,
                        &tol,
                    )))
                },
                budget,
            ),
            median_ns(
                || {
                    drop(black_box(chain_sheet::<N, N1, N2, NU, NY, NF, P>(
                        def,
                        black_box(&p),
                        &tol,
                    )))
                },
                budget,
            ),
            median_ns(|| sweep(true), budget),
        ];
        let generic = [
            asm,
            median_ns(
                || drop(black_box(free_modes(black_box(&mo), black_box(&ko), &tol))),
                budget,
            ),
            median_ns(
                || {
                    drop(black_box(black_box(&chain).zero_sets_in(
                        Const::<N1>,
                        Const::<N2>,
                        &tol,
                    )))
                },
                budget,
            ),
            median_ns(
                || {
                    drop(black_box(chain_sheet_generic::<N, N1, N2, NU, NY, NF, P>(
                        def,
                        black_box(&p),
                        &tol,
                    )))
                },
                budget,
            ),
            median_ns(|| sweep(false), budget),
        ];
        let timings = TARGETS_NS
            .iter()
            .zip(fixed.iter().zip(generic).zip(dynamic))
            .map(|(&(op, _), ((&f, g), d))| Timing {
                op,
                fixed_ns: f,
                fixed_generic_ns: g,
                dynamic_ns: d,
                target_ns: scaled_target(op, N, problems, points),
            })
            .collect();
        let other_angles_deg = (3..=def.joints.len())
            .filter_map(|k| {
                let a = format!("theta{k}");
                p.param(&a).map(|v| (a, crate::degrees(v)))
            })
            .collect();
        Ok(ModelBench {
            model: name,
            n_dof: N,
            theta2_deg: crate::degrees(opts.theta2),
            sweep_points: points,
            other_angles_deg,
            chain: true,
            timings,
        })
    }
}

/// `12.3 ns`, `4.56 µs`, `7.89 ms`.
pub fn human(ns: f64) -> String {
    if ns < 1e3 {
        format!("{ns:.1} ns")
    } else if ns < 1e6 {
        format!("{:.2} µs", ns / 1e3)
    } else if ns < 1e9 {
        format!("{:.2} ms", ns / 1e6)
    } else {
        format!("{:.2} s", ns / 1e9)
    }
}

/// The processor model and the number of hardware threads, as far as the system tells.
pub fn machine() -> (String, usize) {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    (cpu, threads)
}

impl ModelBench {
    /// The criterion bench name of an operation on a path (`assembly/fixed/6dof`).
    pub fn bench_name(&self, op: &str, path: &str) -> String {
        let op = if op == "sweep" {
            format!("sweep{}", self.sweep_points)
        } else {
            op.to_string()
        };
        format!("{op}/{path}/{}dof", self.n_dof)
    }

    /// The text table of `secaflex bench`.
    pub fn text(&self) -> String {
        let (cpu, threads) = machine();
        let others: String = self
            .other_angles_deg
            .iter()
            .map(|(a, v)| format!(", {a} = {v}°"))
            .collect();
        let mut o = format!(
            "secaflex bench: model {} ({} DOF), θ2 = {}°{others}, sweep of {} points; {cpu}, {threads} hardware threads\n\
             Median {} per call. fixed = generated code + condensed analysis; fixed-generic = generated code + generic \
             analysis on SMatrix; dynamic = evaluator DMatrix + generic analysis.\n",
            self.model,
            self.n_dof,
            self.theta2_deg,
            self.sweep_points,
            if cpu_clock() { "thread CPU time" } else { "wall time" }
        );
        if self.chain {
            o.push_str(
                "The general data sheet of the chain (every transfer, each joint locked); its fixed path condenses \
                 the rigid joints out where the structure applies; targets scaled from the 6-DOF ones.\n",
            );
        }
        o.push('\n');
        let target_head = if self.chain {
            "target (scaled)"
        } else {
            "target (6 DOF)"
        };
        o.push_str(&format!(
            "{:<24} {:>12} {:>14} {:>12} {:>9}  {target_head}\n",
            "operation", "fixed", "fixed-generic", "dynamic", "dyn/fixed"
        ));
        for t in &self.timings {
            let verdict = if self.n_dof == 6 || self.chain {
                let time_ok = t.fixed_ns <= t.target_ns;
                let ratio_ok = t.ratio() >= TARGET_RATIO;
                format!(
                    "≤ {} {}, ≥ {TARGET_RATIO}× {}",
                    human(t.target_ns),
                    if time_ok { "met" } else { "MISSED" },
                    if ratio_ok { "met" } else { "MISSED" }
                )
            } else {
                "-".to_string()
            };
            o.push_str(&format!(
                "{:<24} {:>12} {:>14} {:>12} {:>8.1}×  {verdict}\n",
                self.bench_name(t.op, "*"),
                human(t.fixed_ns),
                human(t.fixed_generic_ns),
                human(t.dynamic_ns),
                t.ratio()
            ));
        }
        o
    }

    /// The JSON form of `secaflex bench --json`.
    pub fn to_json(&self) -> serde_json::Value {
        let (cpu, threads) = machine();
        let ops: Vec<serde_json::Value> = self
            .timings
            .iter()
            .map(|t| {
                serde_json::json!({
                    "op": t.op,
                    "bench": self.bench_name(t.op, "fixed"),
                    "fixed_ns": t.fixed_ns,
                    "fixed_generic_ns": t.fixed_generic_ns,
                    "dynamic_ns": t.dynamic_ns,
                    "ratio": t.ratio(),
                    "target_ns": t.target_ns,
                })
            })
            .collect();
        serde_json::json!({
            "model": self.model,
            "n_dof": self.n_dof,
            "theta2_deg": self.theta2_deg,
            "sweep_points": self.sweep_points,
            "machine": {"cpu": cpu, "threads": threads},
            "clock": if cpu_clock() { "thread_cpu" } else { "wall" },
            "target_ratio": TARGET_RATIO,
            "sweep_param": "theta2",
            "configuration_deg": self
                .other_angles_deg
                .iter()
                .map(|(a, v)| (a.clone(), serde_json::json!(v)))
                .collect::<serde_json::Map<_, _>>(),
            "sheet": if self.chain { "chain" } else { "paper" },
            "operations": ops,
        })
    }
}

/// Every model `secaflex bench --model` takes: SECAFLEX's generated models, then the chain
/// models (`three_link.fictitious2`, …: [`crate::three_link::NAMES`]), each with its degrees
/// of freedom.
pub fn model_names() -> Vec<(&'static str, usize)> {
    let secaflex = crate::generated::MODELS.iter().map(|m| (m.name, m.n_dof));
    let chains = crate::three_link::MODELS
        .iter()
        .zip(crate::three_link::NAMES)
        .map(|(m, &n)| (n, m.n_dof));
    secaflex.chain(chains).collect()
}

/// Measures the generated model `name` (`Err` naming the generated models if there is no
/// such model): one of SECAFLEX's, or a chain model by its prefixed name
/// (`three_link.fictitious2`).
pub fn measure(name: &str, opts: &Options) -> Result<ModelBench, Error> {
    struct Find<'a> {
        name: &'a str,
        opts: &'a Options,
        out: Option<Result<ModelBench, Error>>,
    }
    impl crate::model::ModelVisitor for Find<'_> {
        crate::fixed_size_fn! {
            fn visit[
                const N: usize,
                const N1: usize,
                const N2: usize,
                const NU: usize,
                const NY: usize,
                const NF: usize,
            ](
                &mut self,
                def: &FixedDef<N, NU, NY, NF>,
            ) {
                if self.out.is_none() && def.meta.name == self.name {
                    self.out = Some(run::<N, N1, N2, NU, NY, NF>(def, self.opts));
                }
            }
        }
    }
    /// The chain model whose prefixed name is `name`, of the spec `spec` (file name, text).
    struct FindChain<'a> {
        name: &'static str,
        spec: (&'static str, &'static str),
        opts: &'a Options,
        out: Option<Result<ModelBench, Error>>,
    }
    impl<P: GeneratedParams> ChainVisitor<P> for FindChain<'_> {
        crate::fixed_size_fn! {
            fn visit[
                const N: usize,
                const N1: usize,
                const N2: usize,
                const NU: usize,
                const NY: usize,
                const NF: usize,
            ](
                &mut self,
                def: &FixedDef<N, NU, NY, NF, P>,
            ) {
                let mine = self.name.rsplit('.').next() == Some(def.meta.name);
                if self.out.is_none() && mine {
                    self.out = Some(run_chain::<N, N1, N2, NU, NY, NF, P>(
                        def, self.name, self.spec, self.opts,
                    ));
                }
            }
        }
    }
    if let Some(&full) = crate::three_link::NAMES.iter().find(|&&n| n == name) {
        let mut find = FindChain {
            name: full,
            spec: (crate::three_link::SPEC_NAME, crate::three_link::SPEC_TEXT),
            opts,
            out: None,
        };
        crate::three_link::visit_models(&mut find);
        if let Some(out) = find.out {
            return out;
        }
    }
    let mut find = Find {
        name,
        opts,
        out: None,
    };
    crate::generated::visit_models(&mut find);
    find.out.unwrap_or_else(|| {
        let have: Vec<&str> = model_names().into_iter().map(|(n, _)| n).collect();
        Err(Error::Request(format!(
            "no generated model {name:?} (generated: {})",
            have.join(", ")
        )))
    })
}
