//! The example's closed loop: the discrete-time no_std model against RK4 on the continuous
//! equations, at two configurations. Measured: max |Δq| / max |q| = 9.4e-13 over the example's 4 s at θ2 = 0 — the
//! RK4 error with 20 substeps per millisecond and round-off.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[allow(dead_code)]
#[path = "../examples/pd_loop.rs"]
mod pd_loop;

#[test]
fn discrete_model_follows_the_continuous_response() {
    for theta2 in [0.0f64, 1.0] {
        let c = pd_loop::run(3000, [0.1, -0.05], theta2).unwrap();
        let rel = c.max_error / c.max_q;
        eprintln!(
            "θ2 = {theta2} rad: max |Δq| {:.2e} rad, relative {rel:.2e}",
            c.max_error
        );
        assert!(rel < 1e-8, "relative disagreement {rel:e}");
        // The loop tracks the step: both joints near their references after 3 s (the lightly
        // damped flexible modes still ring around it).
        assert!(
            (c.final_theta[0] - 0.1).abs() < 0.025,
            "{:?}",
            c.final_theta
        );
        assert!(
            (c.final_theta[1] + 0.05).abs() < 0.025,
            "{:?}",
            c.final_theta
        );
        // The flexible arm moves its payload: the gyrometer sees it.
        assert!(c.max_omega > 0.01);
    }
}
