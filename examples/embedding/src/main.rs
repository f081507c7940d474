//! Prints, for every embedded model, its free-mode frequencies and the response of its
//! discrete-time model (1 kHz, 1 % modal damping) to a short pulse of the first joint torque.
//! Run with `cargo run -p embedding_example`.

#![deny(warnings, missing_docs)]

use embedding_example::{free_modes, frequencies_hz, one_link, pulse_response, three_link};
use modelgen_rt::discrete::Discrete;
use nalgebra::SVector;

/// Sample period, s.
const PERIOD: f64 = 1e-3;
/// Modal damping ratio of every flexible mode.
const ZETA: f64 = 0.01;

/// Prints one model's modes and pulse response; an error names the model.
macro_rules! report {
    ($arm:ident :: $model:ident) => {{
        use $arm::$model as m;
        let p = $arm::Params::default();
        let name = concat!(stringify!($arm), "::", stringify!($model));
        let modes =
            free_modes(&m::mass(&p), &m::stiffness(&p)).ok_or(format!("{name}: no free modes"))?;
        let hz: Vec<String> = frequencies_hz(&modes).map(|f| format!("{f:.3}")).collect();
        println!(
            "{name}: {} coordinates, {} rigid mode(s)",
            m::N_DOF,
            modes.rigid
        );
        println!("  free modes, Hz: {}", hz.join(" "));
        let plant = Discrete::new(&modes, &m::input(&p), ZETA, PERIOD)
            .ok_or(format!("{name}: no discrete model"))?;
        // 0.1 N m on the first joint for 20 ms, then nothing; the outputs every 100 ms.
        let mut torque = SVector::<f64, { m::N_INPUTS }>::zeros();
        torque[0] = 0.1;
        let y = pulse_response(&plant, &m::output(&p), &torque, 20, 500);
        println!(
            "  {} after a 20 ms pulse of {}:",
            m::OUTPUTS.join(", "),
            m::INPUTS[0]
        );
        for (k, yk) in y.iter().enumerate().skip(99).step_by(100) {
            let values: Vec<String> = yk.iter().map(|v| format!("{v:+.6}")).collect();
            println!(
                "    t = {:.1} s: {}",
                (k + 1) as f64 * PERIOD,
                values.join(" ")
            );
        }
    }};
}

fn main() -> Result<(), String> {
    report!(one_link::fictitious2);
    report!(one_link::polynomial);
    report!(three_link::fictitious2);
    report!(three_link::polynomial);
    Ok(())
}
