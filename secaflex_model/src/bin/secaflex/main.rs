//! `secaflex`: data sheets and analyses of the SECAFLEX models (generated fixed-size by
//! default, or any spec file evaluated at runtime). Run `secaflex --help`.
//!
//! This file parses the command line, dispatches to `cmd/`, and maps failures to exit codes:
//! usage errors 2, model errors 1, each one line on stderr.

use std::process::ExitCode;

use clap::Parser;

mod args;
mod cmd;
#[cfg(test)]
mod fuzz;
mod model;
mod progress;

use args::{Cli, Command};

/// Why a command failed: a bad command line (exit 2) or a model problem (exit 1).
#[derive(Debug)]
pub enum Failure {
    /// A bad command-line value: a one-line message naming the flag.
    Usage(String),
    /// A spec, file or analysis error.
    Model(secaflex_model::Error),
}

impl From<secaflex_model::Error> for Failure {
    fn from(e: secaflex_model::Error) -> Self {
        Failure::Model(e)
    }
}

/// A command's result: what to print.
pub type Res<T> = Result<T, Failure>;

/// A usage error.
pub fn usage<T>(m: impl Into<String>) -> Res<T> {
    Err(Failure::Usage(m.into()))
}

/// clap's error as one line: its first line, with the names that follow "the following
/// required arguments were not provided:" or "cannot be used with:" and the "[possible
/// values: …]" line kept.
fn one_line(text: &str) -> String {
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let mut out = lines
        .next()
        .unwrap_or("error: bad command line")
        .to_string();
    let mut extra = Vec::new();
    if out.ends_with("were not provided:") || out.ends_with("cannot be used with:") {
        extra.extend(
            lines
                .clone()
                .take_while(|l| l.starts_with('-') || l.starts_with('<')),
        );
    }
    if let Some(values) = lines.find(|l| l.starts_with("[possible values:")) {
        extra.push(values);
    }
    if !extra.is_empty() {
        out.push(' ');
        out.push_str(&extra.join(" "));
    }
    out
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if e.use_stderr() => {
            // One line, exit code 2: scripts read the first line of stderr.
            eprintln!("{} (see secaflex --help)", one_line(&e.to_string()));
            return ExitCode::from(2);
        }
        Err(e) => {
            // --help, --version: not errors.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
    };
    let result = match cli.command {
        Command::Datasheet(a) => cmd::datasheet::run(&a),
        Command::Convergence(a) => cmd::convergence::run(&a),
        Command::Params(a) => cmd::params::run(&a),
        Command::Calibrate(a) => cmd::calibrate::run(&a),
        Command::Generate { spec } => generate(spec.as_deref()),
        Command::Basis(a) => cmd::basis::run(&a),
        Command::Bode(a) => cmd::bode::run(&a),
        Command::Locus(a) => cmd::locus::run(&a),
        Command::Study(a) => cmd::study::run(&a),
        Command::Compare(a) => cmd::compare::run(&a),
        Command::Bench(a) => cmd::bench::run(&a),
        Command::Export(a) => cmd::export::run(&a),
    };
    match result {
        Ok(text) => {
            emit(&text);
            ExitCode::SUCCESS
        }
        Err(Failure::Usage(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
        Err(Failure::Model(e)) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// `secaflex generate`: the code of `spec`, or of `specs/secaflex.toml` in the current
/// directory (a usage error saying so when there is none).
fn generate(spec: Option<&std::path::Path>) -> Res<String> {
    const DEFAULT: &str = "specs/secaflex.toml";
    let path = match spec {
        Some(p) => p,
        None if std::path::Path::new(DEFAULT).is_file() => std::path::Path::new(DEFAULT),
        None => {
            let here = std::env::current_dir()
                .map_or_else(|_| ".".to_string(), |d| d.display().to_string());
            return usage(format!(
                "no --spec given and the default {DEFAULT} is not in {here}; pass a spec with --spec FILE"
            ));
        }
    };
    modelgen::Config::new(path)
        .generate()
        .map_err(|e| Failure::Model(e.into()))
}

/// Writes to stdout; a closed pipe (`secaflex … | head`) is not an error.
fn emit(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|()| out.flush());
}
