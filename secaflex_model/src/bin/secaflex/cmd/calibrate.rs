//! `secaflex calibrate`.

use std::fmt::Write as _;

use secaflex_model::calibrate::{run_with as calibrate, Request, RunError};

use crate::args::CalibrateArgs;
use crate::progress::Bar;
use crate::{Failure, Res};

/// The command as it can be re-run (written into the calibrated spec's header).
fn command_line(a: &CalibrateArgs) -> String {
    let mut s = format!(
        "secaflex calibrate --spec {} --targets {}",
        a.spec.display(),
        a.targets.display()
    );
    for f in &a.free {
        let _ = write!(s, " \\\n#     --free {f}");
    }
    let _ = write!(s, " \\\n#     --starts {} --seed {}", a.starts, a.seed);
    if let Some(o) = &a.out {
        let _ = write!(s, " --out {}", o.display());
    }
    s
}

/// Fits the free parameters; a bad `--free` group is a usage error.
pub fn run(a: &CalibrateArgs) -> Res<String> {
    let req = Request {
        spec: a.spec.clone(),
        targets: a.targets.clone(),
        free: a.free.clone(),
        out: a.out.clone(),
        starts: usize::from(a.starts),
        seed: a.seed,
        rerun: command_line(a),
    };
    let bar = Bar::new("starts");
    let result = calibrate(&req, &mut bar.callback());
    drop(bar);
    result.map_err(|e| match e {
        RunError::Free(u) => Failure::Usage(format!("--free {}", u.0)),
        RunError::Model(e) => Failure::Model(e),
    })
}
