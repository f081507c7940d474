//! `secaflex export`.

use secaflex_model::model::linear::LinearModel;
use secaflex_model::model::select;
use secaflex_model::render::export;
use secaflex_model::Tolerances;

use super::{create_dir, json_line, write};
use crate::args::{ExportArgs, ExportFormat, TechniqueArg};
use crate::model::note;
use crate::{usage, Res};

/// Every model flag applies (one value each), as for `datasheet`, but not `--technique exact`.
/// `--json` prints the JSON on stdout as every command does: alone it is `--format json`; with
/// `--out`, the file of `--format` is written too.
pub fn run(a: &ExportArgs) -> Res<String> {
    if a.model.technique_arg()? == TechniqueArg::Exact {
        return usage(
            "--technique exact has no matrices to export (distributed parameters); choose fictitious, assumed-modes or polynomial",
        );
    }
    let format = a.format.unwrap_or(ExportFormat::Json);
    match (format, &a.out) {
        (ExportFormat::Csv, None) => {
            return usage("--format csv writes a directory of files: give it with --out DIR")
        }
        (ExportFormat::M, None) if a.json => {
            return usage(
                "--json prints the JSON on stdout: give --out FILE for the --format m script",
            )
        }
        _ => {}
    }
    let req = a.model.request("export")?;
    let src = a.model.source()?;
    let served = select(&src, &req)?;
    note(&served);
    let model = LinearModel::of(&served, &req, a.damping, &Tolerances::default())?;
    let said = match (format, &a.out) {
        (ExportFormat::Csv, Some(dir)) => {
            create_dir(dir)?;
            let files = export::csv(&model)?;
            for (name, text) in &files {
                write(&dir.join(name), text)?;
            }
            format!(
                "wrote {} CSV files to {} ({})\n",
                files.len(),
                dir.display(),
                export::title(&model)
            )
        }
        (ExportFormat::M, Some(p)) => {
            write(p, &export::octave(&model)?)?;
            format!("wrote {} ({})\n", p.display(), export::title(&model))
        }
        (ExportFormat::M, None) => return Ok(export::octave(&model)?),
        (ExportFormat::Json, Some(p)) => {
            write(p, &json_line(&export::json(&model)?))?;
            format!("wrote {} ({})\n", p.display(), export::title(&model))
        }
        (ExportFormat::Json, None) | (ExportFormat::Csv, None) => String::new(),
    };
    Ok(if a.json || a.out.is_none() {
        json_line(&export::json(&model)?)
    } else {
        said
    })
}
