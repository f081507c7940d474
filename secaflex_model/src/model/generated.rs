//! What the generated models are: their metadata ([`GeneratedModel`], [`ModelLayout`]), the
//! `register_models!` macro the generated code calls to register them, and the one place
//! where a request is matched against that metadata ([`find`]).
//!
//! The metadata are the generated modules' `META` constants ([`modelgen_rt::meta::ModelMeta`]):
//! every comparison is on its enums.

/// The first of `names` that the generated models fix at build time (the geometry, see
/// `crate::generated::BUILD_TIME`), if any: a request that varies it is served by the runtime
/// evaluator on the same spec ([`crate::default_arm`]), which gives the same matrices at the spec's
/// values and keeps every parameter free.
pub fn build_time_param<'a>(names: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    names
        .into_iter()
        .find(|n| crate::generated::BUILD_TIME.iter().any(|(b, _)| b == n))
}

/// A model generated at build time: its module's `META` constant (module name, technique and
/// options, joint model, sizes).
pub type GeneratedModel = modelgen_rt::meta::ModelMeta;

/// The names and layout of a generated model (its module's constants).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelLayout {
    /// Generalised coordinates, in order.
    pub coordinates: &'static [&'static str],
    /// Sensor kind and joint/link index of each output row.
    pub sensors: &'static [(&'static str, usize)],
    /// The input names (`<joint>.torque`), one per column of B.
    pub inputs: &'static [&'static str],
    /// The output (sensor) names, one per row of C.
    pub outputs: &'static [&'static str],
    /// Drive coordinate of each actuated joint.
    pub joints: &'static [usize],
    /// Link-side angle of each joint (the drive coordinate for rigid joints).
    pub angles: &'static [usize],
    /// For each output, true if it reads a rate.
    pub rates: &'static [bool],
}

/// Something done with each generated model, at its sizes (see
/// [`crate::generated::visit_models`]): `N` DOF, `N1 = N − 1`, `N2 = N − 2`, `NU` inputs, `NY`
/// outputs, `NF` coordinates with stiffness.
pub trait ModelVisitor {
    crate::fixed_size_fn! {
        /// Called once per model.
        fn visit[
            const N: usize,
            const N1: usize,
            const N2: usize,
            const NU: usize,
            const NY: usize,
            const NF: usize,
        ](
            &mut self,
            def: &crate::model::fixed::FixedDef<N, NU, NY, NF>,
        );
    }
}

/// The [`crate::model::fixed::FixedDef`] constant of the generated module `$name`, named
/// after it (in the module the generated code is included in: its `Params` is the one).
macro_rules! fixed_def {
    ($name:ident, $n:literal, $nu:literal, $ny:literal, $nf:literal) => {
        #[doc = concat!("The definition of [`", stringify!($name), "`](super::", stringify!($name), ").")]
        pub const $name: crate::model::fixed::FixedDef<$n, $nu, $ny, $nf, Params> = crate::model::fixed::FixedDef {
            meta: $name::META,
            mass: $name::mass,
            stiffness: $name::stiffness,
            input: $name::input,
            output: $name::output,
            sensors: &$name::OUTPUT_SENSORS,
            joints: &$name::JOINT_COORDINATES,
            angles: &$name::JOINT_ANGLES,
            rigid: &$name::RIGID_COORDINATES,
            flexible: &$name::FLEXIBLE_COORDINATES,
            stiffness_diagonal: $name::STIFFNESS_DIAGONAL,
            layout: crate::model::ModelLayout {
                coordinates: &$name::COORDINATES,
                sensors: &$name::OUTPUT_SENSORS,
                inputs: &$name::INPUTS,
                outputs: &$name::OUTPUTS,
                joints: &$name::JOINT_COORDINATES,
                angles: &$name::JOINT_ANGLES,
                rates: &$name::OUTPUT_IS_RATE,
            },
        };
    };
}

/// The runtime parameters of a generated `Params` struct by name (its `get` and `set`), for
/// code generic over the spec the models come from.
pub trait GeneratedParams: Copy + Default + 'static {
    /// The value of parameter `name` (SI, angles in radians), if there is one.
    fn param(&self, name: &str) -> Option<f64>;
    /// Sets parameter `name`; false if there is none.
    fn set_param(&mut self, name: &str, value: f64) -> bool;
}

/// Implements [`GeneratedParams`] for the generated `Params` in scope.
macro_rules! generated_params {
    () => {
        impl crate::model::generated::GeneratedParams for Params {
            fn param(&self, name: &str) -> Option<f64> {
                Params::get(self, name)
            }
            fn set_param(&mut self, name: &str, value: f64) -> bool {
                Params::set(self, name, value)
            }
        }
    };
}

/// Something done with each generated model of another spec than SECAFLEX's (see
/// [`register_chain_models`]), whose runtime parameters are `P`: at its sizes, as
/// [`ModelVisitor`].
pub trait ChainVisitor<P: GeneratedParams> {
    crate::fixed_size_fn! {
        /// Called once per model.
        fn visit[
            const N: usize,
            const N1: usize,
            const N2: usize,
            const NU: usize,
            const NY: usize,
            const NF: usize,
        ](
            &mut self,
            def: &crate::model::fixed::FixedDef<N, NU, NY, NF, P>,
        );
    }
}

/// The registry of the models generated from a spec other than SECAFLEX's (any chain: they
/// have the general data sheet, not the paper's), called as the generated code's callback
/// macro by a macro that puts the registry's `$prefix` (`"three_link."`) first: the table
/// `MODELS`, one [`crate::model::fixed::FixedDef`] per model in `defs`, `NAMES` (the prefixed
/// names, as `secaflex bench --model` takes them) and `visit_models`.
macro_rules! register_chain_models {
    ($prefix:literal; $( ($name:ident, $n:literal, $n1:literal, $n2:literal, $nu:literal, $ny:literal, $nf:literal) )*) => {
        /// Every model generated from the spec.
        pub const MODELS: &[crate::model::GeneratedModel] = &[$($name::META),*];

        /// The models' names with the registry's prefix, in the order of `MODELS`.
        pub const NAMES: &[&str] = &[$(concat!($prefix, stringify!($name))),*];

        /// One [`crate::model::fixed::FixedDef`] per generated model, named after its module.
        #[allow(non_upper_case_globals)]
        pub mod defs {
            use super::*;
            $( fixed_def!($name, $n, $nu, $ny, $nf); )*
        }

        generated_params!();

        /// Calls `v` with every generated model's [`crate::model::fixed::FixedDef`] and sizes.
        pub fn visit_models(v: &mut impl crate::model::generated::ChainVisitor<Params>) {
            $( v.visit::<$n, $n1, $n2, $nu, $ny, $nf>(&defs::$name); )*
        }
    };
}

/// Called by the generated code with every model and its sizes `(module, n, n − 1, n − 2,
/// inputs, outputs, flexible coordinates)`: registers them for dispatch by name.
macro_rules! register_models {
    ($( ($name:ident, $n:literal, $n1:literal, $n2:literal, $nu:literal, $ny:literal, $nf:literal) )*) => {
        /// Every model generated from the spec.
        pub const MODELS: &[crate::model::GeneratedModel] = &[$($name::META),*];

        /// One [`crate::model::fixed::FixedDef`] per generated model, named after its module.
        #[allow(non_upper_case_globals)]
        pub mod defs {
            use super::*;
            $( fixed_def!($name, $n, $nu, $ny, $nf); )*
        }

        generated_params!();

        /// M, K, B, C of the generated model `name`, copied into dynamic matrices (for
        /// comparisons with the evaluator); `None` if there is no such model.
        pub fn matrices_dyn(name: &str, p: &Params) -> Option<[nalgebra::DMatrix<f64>; 4]> {
            $(
                if name == stringify!($name) {
                    return Some([
                        nalgebra::DMatrix::from_column_slice($n, $n, $name::mass(p).as_slice()),
                        nalgebra::DMatrix::from_column_slice($n, $n, $name::stiffness(p).as_slice()),
                        nalgebra::DMatrix::from_column_slice($n, $nu, $name::input(p).as_slice()),
                        nalgebra::DMatrix::from_column_slice($ny, $n, $name::output(p).as_slice()),
                    ]);
                }
            )*
            None
        }

        /// Coordinates, sensors and joint coordinates of the generated model `name`.
        pub fn layout(name: &str) -> Option<crate::model::ModelLayout> {
            $(
                if name == stringify!($name) {
                    return Some(crate::model::ModelLayout {
                        coordinates: &$name::COORDINATES,
                        sensors: &$name::OUTPUT_SENSORS,
                        inputs: &$name::INPUTS,
                        outputs: &$name::OUTPUTS,
                        joints: &$name::JOINT_COORDINATES,
                        angles: &$name::JOINT_ANGLES,
                        rates: &$name::OUTPUT_IS_RATE,
                    });
                }
            )*
            None
        }

        /// The data sheet of the generated model `name`, computed on fixed-size matrices
        /// (condensed where the structure applies); `None` if there is no such model.
        pub fn datasheet(
            name: &str,
            p: &Params,
            tol: &crate::Tolerances,
        ) -> Option<Result<crate::Report, crate::Error>> {
            $(
                if name == stringify!($name) {
                    return Some(crate::model::fixed::def_report::<$n, $n1, $n2, $nu, $ny, $nf>(
                        &defs::$name, p, tol,
                    ));
                }
            )*
            None
        }

        /// The data sheet of the generated model `name` by the generic algorithm on
        /// fixed-size matrices (no condensation); `None` if there is no such model.
        pub fn datasheet_generic(
            name: &str,
            p: &Params,
            tol: &crate::Tolerances,
        ) -> Option<Result<crate::Report, crate::Error>> {
            $(
                if name == stringify!($name) {
                    return Some(crate::model::fixed::report::<$n, $n1, $n2, $nu, $ny>(
                        &defs::$name.model(p), crate::degrees(p.theta2), tol,
                    ));
                }
            )*
            None
        }

        /// Calls `v` with every generated model's [`crate::model::fixed::FixedDef`] and sizes.
        pub fn visit_models(v: &mut impl crate::model::ModelVisitor) {
            $( v.visit::<$n, $n1, $n2, $nu, $ny, $nf>(&defs::$name); )*
        }
    };
}

/// The generated model of `technique` (its size, skeleton and variant) with `joints`, if
/// the spec's `[[model]]` list has one.
pub fn find(
    technique: modelgen::Technique,
    joints: modelgen::JointModel,
) -> Option<&'static GeneratedModel> {
    crate::generated::MODELS.iter().find(|m| {
        m.technique == technique.kind()
            && m.per_link == technique.per_link()
            && m.skeleton == technique.skeleton()
            && m.shapes == technique.shapes()
            && m.reduction == technique.reduction()
            && m.tip_curvature == technique.tip_curvature()
            && m.joints == joints
    })
}

/// The generated model named `name`, if any.
pub fn by_name(name: &str) -> Option<&'static GeneratedModel> {
    crate::generated::MODELS.iter().find(|m| m.name == name)
}

/// Why `technique` with `joints` is not among the generated models, naming those of the
/// same technique and joint model: `no generated fictitious model with 64 per link, the
/// yokes skeleton and rigid joints (generated: fictitious1 (1 per link, yokes skeleton), …)`.
pub fn not_generated(technique: modelgen::Technique, joints: modelgen::JointModel) -> String {
    let have: Vec<String> = crate::generated::MODELS
        .iter()
        .filter(|m| m.technique == technique.kind() && m.joints == joints)
        .map(|m| {
            let variant = match m.variant() {
                "" => String::new(),
                v => format!(", {v}"),
            };
            format!(
                "{} ({} per link, {} skeleton{variant})",
                m.name, m.per_link, m.skeleton
            )
        })
        .collect();
    let variant = match technique.variant() {
        "" => String::new(),
        v => format!(" ({v})"),
    };
    format!(
        "no generated {} model{variant} with {} per link, the {} skeleton and {joints} joints (generated: {})",
        technique.name(),
        technique.per_link(),
        technique.skeleton(),
        if have.is_empty() {
            "none".to_string()
        } else {
            have.join(", ")
        }
    )
}

/// True for an assumed-modes model (its data sheet names the skeleton and shapes).
pub fn is_assumed_modes(m: &GeneratedModel) -> bool {
    m.technique == modelgen_rt::meta::Technique::AssumedModes
}

/// Which output rows are θ1, θ2 and the tip angle: an encoder or tachometer on joints 1 and 2,
/// a gyrometer on the last link (`n_links − 1`).
pub fn datasheet_rows(
    sensors: &[(&str, usize)],
    n_links: usize,
) -> Result<[usize; 3], crate::Error> {
    let joint_row = |j: usize| {
        sensors
            .iter()
            .position(|&(k, i)| (k == "encoder" || k == "tachometer") && i == j)
    };
    let gyro = sensors
        .iter()
        .position(|&(k, i)| k == "gyrometer" && i + 1 == n_links);
    match (n_links, joint_row(0), joint_row(1), gyro) {
        (2, Some(a), Some(b), Some(c)) => Ok([a, b, c]),
        (2, ..) => Err(crate::Error::Request(
            "the data sheet needs an encoder (or tachometer) on each joint and a gyrometer on link 2: add [[sensor]] entries to the spec"
                .into(),
        )),
        (n, ..) => Err(crate::Error::Request(format!(
            "the data sheet is defined for 2-joint arms; this arm has {n}"
        ))),
    }
}
