//! A joint PD loop on the discrete-time SECAFLEX model, checked against the continuous one.
//!
//! The plant is `fictitious2` (6 DOF) from `secaflex_embedded` (`#![no_std]` code: condensed
//! modes, zero-order hold by matrix exponentials, modal damping ζ = 1 %), sampled at 1 kHz.
//! The controller reads the colocated joint angles and rates and applies
//! `Γ = Kp (θ_ref − θ) − Kd θ̇` on each joint, held over the sample period, for a step of
//! the reference. The same loop is run on the continuous equations `M q̈ + D q̇ + K q = B Γ`
//! (`D` the physical damping matrix of the same modal damping) integrated by RK4 with 20
//! substeps per sample; the two trajectories must agree to round-off plus the RK4 error.
//!
//! `cargo run --release -p secaflex_embedded --example pd_loop`

use nalgebra::{SMatrix, SVector};
use secaflex_embedded::generated::fictitious2 as f;
use secaflex_embedded::{damping_matrix, modes, Params, State, Structure};

/// Sample period, s.
pub const PERIOD: f64 = 1e-3;
/// Modal damping ratio of the flexible modes.
pub const ZETA: f64 = 0.01;

/// The result of one closed-loop run on both models.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Samples simulated.
    pub samples: usize,
    /// Largest `|q_discrete − q_rk4|` over all samples and coordinates, rad.
    pub max_error: f64,
    /// Largest `|q_rk4|`, rad (the scale of `max_error`).
    pub max_q: f64,
    /// Joint angles at the end (discrete model), rad.
    pub final_theta: [f64; 2],
    /// Largest payload angular rate seen by the gyrometer (discrete model), rad/s.
    pub max_omega: f64,
}

/// PD gains per joint: (Kp N m/rad, Kd N m s/rad), about 4 rad/s and 0.7 damping on the rigid
/// inertias.
const GAINS: [(f64, f64); 2] = [(2000.0, 700.0), (300.0, 100.0)];

fn pd(theta: [f64; 2], rate: [f64; 2], reference: [f64; 2]) -> SVector<f64, 2> {
    SVector::<f64, 2>::from_fn(|j, _| GAINS[j].0 * (reference[j] - theta[j]) - GAINS[j].1 * rate[j])
}

/// Runs `samples` periods of the closed loop from rest towards `reference` (rad) on both
/// models, at θ2 = `theta2` (rad).
pub fn run(samples: usize, reference: [f64; 2], theta2: f64) -> Option<Comparison> {
    let p = Params {
        theta2,
        ..Params::default()
    };
    let plant = secaflex_embedded::fictitious2(&p, ZETA, PERIOD)?;
    // The continuous model, from the same generated matrices.
    let (m, k, b) = (f::mass(&p), f::stiffness(&p), f::input(&p));
    let s = Structure {
        rigid: &f::RIGID_COORDINATES,
        flexible: &f::FLEXIBLE_COORDINATES,
    };
    let md = modes(&m, &k, &s, f64::EPSILON)?;
    let d = damping_matrix(&m, &md, ZETA);
    let minv: SMatrix<f64, 6, 6> = m.try_inverse()?;
    let accel = |q: &SVector<f64, 6>, qd: &SVector<f64, 6>, u: &SVector<f64, 2>| {
        minv * (b * u - d * qd - k * q)
    };
    let [j1, j2] = f::JOINT_COORDINATES;

    let mut x = State::<6>::default();
    let (mut q, mut qd) = (SVector::<f64, 6>::zeros(), SVector::<f64, 6>::zeros());
    let mut out = Comparison {
        samples,
        max_error: 0.0,
        max_q: 0.0,
        final_theta: [0.0; 2],
        max_omega: 0.0,
    };
    let substeps = 20;
    let h = PERIOD / substeps as f64;
    for _ in 0..samples {
        // Discrete loop: the controller reads the sensors of the discrete plant.
        let y = plant.outputs(&x);
        let rates = plant.discrete.velocities(&x);
        let u = pd([y[0], y[1]], [rates[j1], rates[j2]], reference);
        plant.step(&mut x, &u);
        out.max_omega = out.max_omega.max(y[2].abs());
        // Continuous loop: the same law on the RK4 state, held over the period.
        let uc = pd([q[j1], q[j2]], [qd[j1], qd[j2]], reference);
        for _ in 0..substeps {
            let k1v = accel(&q, &qd, &uc);
            let k1x = qd;
            let k2v = accel(&(q + k1x * (h / 2.0)), &(qd + k1v * (h / 2.0)), &uc);
            let k2x = qd + k1v * (h / 2.0);
            let k3v = accel(&(q + k2x * (h / 2.0)), &(qd + k2v * (h / 2.0)), &uc);
            let k3x = qd + k2v * (h / 2.0);
            let k4v = accel(&(q + k3x * h), &(qd + k3v * h), &uc);
            let k4x = qd + k3v * h;
            q += (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * (h / 6.0);
            qd += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
        }
        let qdisc = plant.discrete.positions(&x);
        out.max_error = out.max_error.max((qdisc - q).amax());
        out.max_q = out.max_q.max(q.amax());
    }
    let qdisc = plant.discrete.positions(&x);
    out.final_theta = [qdisc[j1], qdisc[j2]];
    Some(out)
}

#[allow(dead_code)]
fn main() {
    let reference = [0.1, -0.05];
    let Some(c) = run(4000, reference, 0.0) else {
        eprintln!("error: the model could not be discretised");
        std::process::exit(1);
    };
    println!(
        "PD loop on fictitious2, T = {} ms, ζ = {ZETA}, step to θ_ref = {reference:?} rad, {} samples ({} s)",
        PERIOD * 1e3,
        c.samples,
        c.samples as f64 * PERIOD
    );
    println!(
        "final joint angles {:.6?} rad; largest payload rate {:.4} rad/s",
        c.final_theta, c.max_omega
    );
    println!(
        "discrete (ZOH, matrix exponential) vs continuous (RK4, 20 substeps): max |Δq| = {:.2e} rad, {:.2e} of max |q|",
        c.max_error,
        c.max_error / c.max_q
    );
}
