//! One module per subcommand: each takes its parsed arguments and returns what to print.

pub mod basis;
pub mod bench;
pub mod bode;
pub mod calibrate;
pub mod compare;
pub mod convergence;
pub mod datasheet;
pub mod export;
pub mod locus;
pub mod params;
pub mod study;

use std::path::Path;

use secaflex_model::analysis::chain::ChainSystem;
use secaflex_model::analysis::transfer::{NameError, Transfer};
use secaflex_model::model::uncertainty::Covariance;
use secaflex_model::model::Source;
use secaflex_model::Error;

use crate::args::TransferArgs;
use crate::{usage, Failure, Res};

/// The transfer `--input`, `--output`, `--lock` name on `chain` (`None` when --input is not
/// given), or a usage error naming the flag and listing the valid names.
pub fn named_transfer(t: &TransferArgs, chain: &ChainSystem) -> Res<Option<Transfer>> {
    let (Some(input), Some(output)) = (&t.input, &t.output) else {
        return Ok(None);
    };
    Transfer::by_name(chain, input, output, &t.lock)
        .map(Some)
        .map_err(|e| {
            let flag = match &e {
                NameError::Joint { name, .. } if name == input => "--input",
                NameError::Output { .. } => "--output",
                _ => "--lock",
            };
            Failure::Usage(format!("{flag}: {e}"))
        })
}

/// The covariance file of `--uncertainty FILE` (read and checked by the library: an error
/// names the file), with a usage error naming the flag when it fits parameters the models of
/// `src` do not have.
pub fn covariance(file: &Path, src: &Source) -> Res<Covariance> {
    let c = Covariance::read(file)?;
    let names = src.param_names();
    if let Some(n) = c.parameters.iter().flatten().find(|n| !names.contains(n)) {
        return usage(format!(
            "--uncertainty {}: the covariance is of {}, whose parameter {n:?} the model of {} \
             does not have",
            file.display(),
            c.spec,
            src.spec_name()
        ));
    }
    Ok(c)
}

/// What `--out FILE` writes, from its extension.
pub enum OutKind {
    /// An SVG plot.
    Svg,
    /// A CSV table.
    Csv,
}

/// The kind of `--out FILE` (`.svg` or `.csv`, in any case).
pub fn out_kind(p: &Path) -> Res<OutKind> {
    let ext = p
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("svg") => Ok(OutKind::Svg),
        Some("csv") => Ok(OutKind::Csv),
        _ => usage(format!(
            "--out {}: the file name must end in .svg or .csv",
            p.display()
        )),
    }
}

/// Writes `text` to `p`.
pub fn write(p: &Path, text: &str) -> Res<()> {
    std::fs::write(p, text)
        .map_err(|e| Failure::Model(Error::Request(format!("cannot write {}: {e}", p.display()))))
}

/// Creates the directory `p`.
pub fn create_dir(p: &Path) -> Res<()> {
    std::fs::create_dir_all(p).map_err(|e| {
        Failure::Model(Error::Request(format!(
            "cannot create {}: {e}",
            p.display()
        )))
    })
}

/// A JSON value as printed: pretty-free, one line, newline-terminated.
pub fn json_line(v: &serde_json::Value) -> String {
    format!("{v}\n")
}
