//! Code-generation configuration, in the manner of `prost-build`, and the functions that
//! derive and emit every model a spec lists.

use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::ir::{self, Arm};
use crate::technique::derive_with;
use crate::{emit, parse_str};

/// Code-generation configuration, in the manner of `prost-build`: build it, then
/// [`Config::generate`] to a `String` or [`Config::write_to_out_dir`] from a build script.
#[derive(Debug, Clone)]
pub struct Config {
    spec: PathBuf,
    display: Option<String>,
    callback: Option<String>,
    out_name: Option<String>,
    libm: bool,
    runtime_geometry: bool,
}

impl Config {
    /// Generates the models listed in the spec file `spec`.
    pub fn new(spec: impl AsRef<Path>) -> Self {
        Config {
            spec: spec.as_ref().to_path_buf(),
            display: None,
            callback: None,
            out_name: None,
            libm: false,
            runtime_geometry: false,
        }
    }

    /// The file name written by [`Config::write_to_out_dir`] (default `<arm>.rs`).
    pub fn out_file_name(mut self, name: impl Into<String>) -> Self {
        self.out_name = Some(name.into());
        self
    }

    /// The name shown for the spec in messages and in the `@generated` header (default: the
    /// path as given). Build scripts pass the path relative to the workspace root so that the
    /// output does not depend on where the checkout lives.
    pub fn display_name(mut self, name: impl Into<String>) -> Self {
        self.display = Some(name.into());
        self
    }

    /// Calls `libm::sin` / `libm::cos` in the generated code instead of the `f64` methods, so
    /// that it builds in a `#![no_std]` crate (which depends on `libm`).
    pub fn libm(mut self, yes: bool) -> Self {
        self.libm = yes;
        self
    }

    /// Keeps the geometry (yoke lengths, body positions: the length parameters) as runtime
    /// fields of `Params` instead of folding their spec values into the code (the default,
    /// geometry is fixed at build time). Runtime geometry lets a generated model
    /// be recalibrated without a rebuild, at the price of a mass matrix several times longer
    /// to assemble (the positions enter it quadratically).
    pub fn runtime_geometry(mut self, yes: bool) -> Self {
        self.runtime_geometry = yes;
        self
    }

    /// Ends the output with `name! { (module, n, n − 1, n − 2, inputs, outputs, flexible) … }`
    /// (`flexible`: the number of coordinates with stiffness).
    pub fn callback_macro(mut self, name: impl Into<String>) -> Self {
        self.callback = Some(name.into());
        self
    }

    fn shown(&self) -> String {
        self.display
            .clone()
            .unwrap_or_else(|| self.spec.display().to_string())
    }

    /// Reads and checks the spec.
    pub fn arm(&self) -> Result<Arm, Error> {
        let text = crate::spec::read_text(&self.spec).map_err(|e| Error::Io {
            file: PathBuf::from(self.shown()),
            message: e.to_string(),
        })?;
        parse_str(self.shown(), &text)
    }

    /// Generates the source of all models listed in the spec.
    pub fn generate(&self) -> Result<String, Error> {
        let arm = self.arm()?;
        self.generate_checked(&arm)
    }

    fn generate_checked(&self, arm: &Arm) -> Result<String, Error> {
        generate_arm_with(
            arm,
            &emit::EmitOptions {
                source_name: self.shown(),
                callback_macro: self.callback.clone(),
                libm: self.libm,
                build_time: if self.runtime_geometry {
                    Vec::new()
                } else {
                    geometry_params(arm)
                },
            },
        )
    }

    /// From a build script: writes `$OUT_DIR/<arm>.rs` (or [`Config::out_file_name`]; only if its content changed), prints
    /// `cargo:rerun-if-changed` for the spec, and returns the path written.
    pub fn write_to_out_dir(&self) -> Result<PathBuf, Error> {
        println!("cargo:rerun-if-changed={}", self.spec.display());
        let arm = self.arm()?;
        let code = self.generate_checked(&arm)?;
        let out = std::env::var_os("OUT_DIR")
            .map(PathBuf::from)
            .ok_or_else(|| {
                Error::Request(
                    "OUT_DIR is not set: call write_to_out_dir from a build script".into(),
                )
            })?;
        let name = self
            .out_name
            .clone()
            .unwrap_or_else(|| format!("{}.rs", arm.name));
        let path = out.join(name);
        let same = std::fs::read_to_string(&path).is_ok_and(|old| old == code);
        if !same {
            std::fs::write(&path, code).map_err(|e| Error::Io {
                file: path.clone(),
                message: e.to_string(),
            })?;
        }
        Ok(path)
    }
}

/// Derives and emits every model the arm's spec asks for.
pub fn generate_arm(
    arm: &Arm,
    source_name: &str,
    callback: Option<String>,
) -> Result<String, Error> {
    generate_arm_with(
        arm,
        &emit::EmitOptions {
            source_name: source_name.to_string(),
            callback_macro: callback,
            libm: false,
            build_time: geometry_params(arm),
        },
    )
}

/// Indices of the arm's geometry parameters (yoke lengths, body positions): the ones the
/// generated code folds in at build time unless asked otherwise.
pub fn geometry_params(arm: &Arm) -> Vec<usize> {
    arm.params
        .iter()
        .enumerate()
        .filter(|(_, p)| p.kind == ir::ParamKind::Length)
        .map(|(i, _)| i)
        .collect()
}

/// [`generate_arm`] with every emitter option.
pub fn generate_arm_with(arm: &Arm, opts: &emit::EmitOptions) -> Result<String, Error> {
    let models = arm
        .models
        .iter()
        .map(|m| derive_with(arm, &m.name, m.technique, m.joints))
        .collect::<Result<Vec<_>, _>>()?;
    emit::emit(&models, &arm.params, &arm.name, opts)
}
