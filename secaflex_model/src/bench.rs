//! `secaflex bench`: a short in-process measurement of the fixed-size path against the
//! dynamic one, without the criterion harness (the benches in `benches/` measure the same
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

use std::hint::black_box;
use std::time::{Duration, Instant};

use nalgebra::{Const, Dyn};

use crate::analysis::free_modes;
use crate::analysis::roots::Tolerances;
use crate::generated::Params;
use crate::model::condensed;
use crate::model::dynamic::DynamicModel;
use crate::model::fixed::{def_report, fixed_free_modes, owned, report, FixedDef};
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

/// The θ2 values of a sweep of `n` points over [−π, π).
pub fn sweep_angles(n: usize) -> impl Iterator<Item = f64> {
    (0..n).map(move |i| -std::f64::consts::PI + 2.0 * std::f64::consts::PI * i as f64 / n as f64)
}

/// The dynamic model of the generated model `name`, from the spec it was generated from.
pub fn dynamic_model(name: &str, theta2: f64) -> Result<DynamicModel, Error> {
    let arm = modelgen::parse_str(crate::SPEC_NAME, crate::SPEC_TEXT)?;
    let req = arm
        .models
        .iter()
        .find(|m| m.name == name)
        .ok_or_else(|| Error::Request(format!("the spec has no model {name}")))?;
    let mut dm = DynamicModel::new(&arm, req.technique)?;
    dm.params.set("theta2", theta2)?;
    Ok(dm)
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
        let structure = def.structure();
        let s = structure.as_ref();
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
                target_ns: target(op),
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
                || drop(black_box(free_modes(black_box(&mo), black_box(&ko), &tol))),
                budget,
            ),
        );

        push(
            "zeros",
            median_ns(
                || {
                    let sys = black_box(&fsys);
                    let z = s.and_then(|s| condensed::zero_sets::<N, N1, N2, NF>(sys, s, &tol));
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
                let st = if condense { s } else { None };
                drop(black_box(model.datasheet_with::<N1, N2, NF>(st, &tol)));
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
        let mut o = format!(
            "secaflex bench: model {} ({} DOF), θ2 = {}°, sweep of {} points; {cpu}, {threads} hardware threads\n\
             Median {} per call. fixed = generated code + condensed analysis; fixed-generic = generated code + generic \
             analysis on SMatrix; dynamic = evaluator DMatrix + generic analysis.\n\n",
            self.model,
            self.n_dof,
            self.theta2_deg,
            self.sweep_points,
            if cpu_clock() { "thread CPU time" } else { "wall time" }
        );
        o.push_str(&format!(
            "{:<24} {:>12} {:>14} {:>12} {:>9}  {}\n",
            "operation", "fixed", "fixed-generic", "dynamic", "dyn/fixed", "target (6 DOF)"
        ));
        for t in &self.timings {
            let verdict = if self.n_dof == 6 {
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
            "operations": ops,
        })
    }
}

/// Measures the generated model `name` (`Err` naming the generated models if there is no
/// such model).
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
    let mut find = Find {
        name,
        opts,
        out: None,
    };
    crate::generated::visit_models(&mut find);
    find.out.unwrap_or_else(|| {
        let have: Vec<&str> = crate::generated::MODELS.iter().map(|m| m.name).collect();
        Err(Error::Request(format!(
            "no generated model {name:?} (generated: {})",
            have.join(", ")
        )))
    })
}
