//! The fixed-size path: data sheets of the generated models on `SMatrix`, no heap until the
//! owned [`Report`] is built. When the generator says that K is zero on one to three rigid
//! coordinates (the real joints, [`FixedDef::structure`]), or the joints are flexible (their
//! motors rigid in the coordinates of the joint deflections), the analysis runs on the
//! condensed problems of [`crate::model::condensed`] ([`FixedDef::condensation`]); otherwise
//! (or when the values at run time break the structure, e.g. a zero spring) it runs the
//! generic algorithm of [`crate::analysis`].

use modelgen_rt::meta::ModelMeta;
use nalgebra::{Const, DefaultAllocator, SMatrix, SVector};

use crate::analysis::chain::{ChainSheet, ChainSystem};
use crate::analysis::datasheet::{DataSheet, Report, TwoJointSystem, ZeroSets};
use crate::analysis::roots::Tolerances;
use crate::analysis::{free_modes, EigAlloc, FreeModes, SquareDim};
use crate::generated::Params;
use crate::model::chain_condensed;
use crate::model::condensed::{self, Structure};
use crate::model::sheet::chain_from_layout;
use crate::model::{datasheet_rows, ModelLayout};
use crate::{AnalysisError, Error};

/// A function generic over the fixed sizes `N`, `N1 = N − 1` and `N2 = N − 2` of the
/// fixed-size path, with the bounds its solvers need (square dimensions, stack allocations
/// for the eigen-solvers at each size): the one spelling of that `where` clause, which a
/// trait cannot carry. The generic parameters are written in brackets (`fn f[const N: usize,
/// …](…) -> R { … }`, or `;` for a trait method's declaration); `N`, `N1` and `N2` must be
/// among them or the enclosing impl's.
#[macro_export]
macro_rules! fixed_size_fn {
    (@emit [$($sig:tt)*] $($tail:tt)*) => {
        $($sig)*
        where
            ::nalgebra::Const<N>: $crate::analysis::SquareDim,
            ::nalgebra::Const<N1>: $crate::analysis::SquareDim,
            ::nalgebra::Const<N2>: $crate::analysis::SquareDim,
            ::nalgebra::DefaultAllocator: $crate::analysis::EigAlloc<::nalgebra::Const<N>>
                + $crate::analysis::EigAlloc<::nalgebra::Const<N1>>
                + $crate::analysis::EigAlloc<::nalgebra::Const<N2>>,
        $($tail)*
    };
    ($(#[$attr:meta])* $vis:vis fn $name:ident [$($gen:tt)*] ($($args:tt)*) $(-> $ret:ty)? $body:block) => {
        $crate::fixed_size_fn!(@emit [$(#[$attr])* $vis fn $name<$($gen)*>($($args)*) $(-> $ret)?] $body);
    };
    ($(#[$attr:meta])* $vis:vis fn $name:ident [$($gen:tt)*] ($($args:tt)*) $(-> $ret:ty)?;) => {
        $crate::fixed_size_fn!(@emit [$(#[$attr])* $vis fn $name<$($gen)*>($($args)*) $(-> $ret)?] ;);
    };
}

/// A generated model: its functions and what the generator knows of its structure. One
/// constant per model in [`crate::generated::defs`] (`P`: the SECAFLEX [`Params`]), and in
/// the `defs` of the other generated specs ([`crate::three_link::defs`], their own `P`).
#[derive(Debug, Clone, Copy)]
pub struct FixedDef<
    const N: usize,
    const NU: usize,
    const NY: usize,
    const NF: usize,
    P: 'static = Params,
> {
    /// What the model is (its module's `META`: name, technique and options, joint model).
    pub meta: ModelMeta,
    /// M.
    pub mass: fn(&P) -> SMatrix<f64, N, N>,
    /// K.
    pub stiffness: fn(&P) -> SMatrix<f64, N, N>,
    /// B.
    pub input: fn(&P) -> SMatrix<f64, N, NU>,
    /// C.
    pub output: fn(&P) -> SMatrix<f64, NY, N>,
    /// Sensor kind and joint/link index of each output row.
    pub sensors: &'static [(&'static str, usize); NY],
    /// Drive coordinate of each joint.
    pub joints: &'static [usize],
    /// Link-side angle of each joint.
    pub angles: &'static [usize],
    /// Coordinates without stiffness.
    pub rigid: &'static [usize],
    /// Coordinates with stiffness.
    pub flexible: &'static [usize; NF],
    /// K structurally diagonal on `flexible`.
    pub stiffness_diagonal: bool,
    /// The names and layout (coordinates, inputs, outputs, joints).
    pub layout: ModelLayout,
}

impl<const N: usize, const NU: usize, const NY: usize, const NF: usize, P: 'static>
    FixedDef<N, NU, NY, NF, P>
{
    /// M, K, B, C at `p`.
    #[inline]
    pub fn model(&self, p: &P) -> FixedModel<'static, N, NU, NY> {
        FixedModel {
            meta: self.meta,
            mass: (self.mass)(p),
            stiffness: (self.stiffness)(p),
            input: (self.input)(p),
            output: (self.output)(p),
            sensors: self.sensors,
            joints: self.joints,
            angles: self.angles,
        }
    }

    /// The structure that lets the rigid coordinates condense out, if the model has it: one to
    /// [`modelgen_rt::condense::MAX_RIGID`] coordinates without stiffness (the real joints; K's
    /// flexible block diagonal or not, see [`modelgen_rt::condense::Scaling`]). Flexible joints
    /// have none (their rigid mode turns motor and link together): [`FixedDef::condensation`]
    /// changes their coordinates.
    pub fn structure(&self) -> Option<Structure<'static, NF>> {
        (!self.rigid.is_empty() && self.rigid.len() <= modelgen_rt::condense::MAX_RIGID).then_some(
            Structure {
                rigid: self.rigid,
                flexible: self.flexible,
            },
        )
    }

    /// How the data sheet condenses: the structure of [`FixedDef::structure`] (rigid joints),
    /// or for flexible joints the change to the motor angles and the joint deflections
    /// ([`condensed::Deflection`]), which leaves the two motors without stiffness. `None` for
    /// the other models, which take the generic algorithm. `NC = N − 2`: the size of the
    /// problems of two flexible joints.
    pub fn condensation<const NC: usize>(&self) -> Option<Condensation<'static, NF, NC>> {
        if let Some(s) = self.structure() {
            return Some(Condensation::Rigid(s));
        }
        let (&[j1, j2], &[a1, a2]) = (self.joints, self.angles) else {
            return None;
        };
        if self.meta.joints != modelgen_rt::meta::JointModel::Flexible {
            return None;
        }
        condensed::Deflection::new(N, [j1, j2], [a1, a2]).map(Condensation::Deflected)
    }

    /// The chain system at `p` on fixed-size matrices: every joint's torque an input, every
    /// sensor an output (the general data sheet's system, as the evaluator's
    /// [`crate::model::dynamic::DynamicModel::chain_with`] on the same spec).
    pub fn chain(&self, p: &P) -> ChainSystem<Const<N>> {
        let m = self.model(p);
        chain_from_layout(m.mass, m.stiffness, &m.input, &m.output, &self.layout)
    }
}

crate::fixed_size_fn! {
    /// The general data sheet of a generated model at `p` on fixed-size matrices (`N1 = N − 1`,
    /// `N2 = N − 2`): assembly, the chain system, its free modes, every transfer and each joint
    /// locked in turn, on the condensed problems of [`crate::model::chain_condensed`] where the
    /// structure applies ([`FixedDef::structure`]: rigid joints), the generic algorithm
    /// otherwise.
    pub fn chain_sheet[
        const N: usize,
        const N1: usize,
        const N2: usize,
        const NU: usize,
        const NY: usize,
        const NF: usize,
        P: 'static,
    ](
        def: &FixedDef<N, NU, NY, NF, P>,
        p: &P,
        tol: &Tolerances,
    ) -> Result<ChainSheet, Error> {
        let s = def.structure();
        Ok(chain_condensed::sheet::<N, N1, N2, NF>(&def.chain(p), s.as_ref(), tol)?)
    }
}

crate::fixed_size_fn! {
    /// [`chain_sheet`] on the generic algorithm alone (what the condensed path is measured
    /// and tested against).
    pub fn chain_sheet_generic[
        const N: usize,
        const N1: usize,
        const N2: usize,
        const NU: usize,
        const NY: usize,
        const NF: usize,
        P: 'static,
    ](
        def: &FixedDef<N, NU, NY, NF, P>,
        p: &P,
        tol: &Tolerances,
    ) -> Result<ChainSheet, Error> {
        Ok(def.chain(p).sheet_in(Const::<N1>, Const::<N2>, tol)?)
    }
}

/// `m` as an `OMatrix`: the same type, but a function with the allocator bounds of the generic
/// solvers sees `SMatrix` and `OMatrix` of `Const` dimensions as different types; this one,
/// without them, converts.
pub fn owned<const R: usize, const C: usize>(
    m: &SMatrix<f64, R, C>,
) -> nalgebra::OMatrix<f64, Const<R>, Const<C>> {
    *m
}

/// Free modes on the fixed-size path: condensed when `s` applies, generic otherwise.
pub fn fixed_free_modes<const N: usize, const NF: usize>(
    m: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, N, N>,
    s: Option<&Structure<'_, NF>>,
    tol: &Tolerances,
) -> Result<FreeModes<Const<N>>, AnalysisError>
where
    Const<N>: SquareDim,
    DefaultAllocator: EigAlloc<Const<N>>,
{
    if let Some(fm) = s.and_then(|s| condensed::free_modes(m, k, s, tol)) {
        return Ok(fm);
    }
    free_modes(&owned(m), &owned(k), tol)
}

/// How a generated model's data sheet condenses ([`FixedDef::condensation`]).
#[derive(Debug, Clone, Copy)]
pub enum Condensation<'a, const NF: usize, const NC: usize> {
    /// The rigid coordinates of the model, as the generator knows them (problems of size
    /// `NF`).
    Rigid(Structure<'a, NF>),
    /// Flexible joints: the motors rigid once the link angles are replaced by the joint
    /// deflections (problems of size `NC`).
    Deflected(condensed::JointDeflection<NC>),
}

/// The data sheet of `sys` condensed as `c` says; `None` where the values break the
/// structure (the caller then runs the generic algorithm).
pub fn condensed_datasheet<const N: usize, const N1: usize, const N2: usize, const NF: usize>(
    sys: &TwoJointSystem<Const<N>>,
    c: &Condensation<'_, NF, N2>,
    tol: &Tolerances,
) -> Option<DataSheet<Const<N>, Const<N1>, Const<N2>>> {
    match c {
        Condensation::Rigid(s) => condensed::datasheet::<N, N1, N2, NF>(sys, s, tol),
        Condensation::Deflected(d) => condensed::datasheet_deflected::<N, N1, N2, N2>(sys, d, tol),
    }
}

/// The zero sets with the locked cases of `sys` condensed as `c` says; `None` where the
/// values break the structure.
pub fn condensed_zero_sets<const N: usize, const N1: usize, const N2: usize, const NF: usize>(
    sys: &TwoJointSystem<Const<N>>,
    c: &Condensation<'_, NF, N2>,
    tol: &Tolerances,
) -> Option<ZeroSets<Const<N1>, Const<N2>>> {
    match c {
        Condensation::Rigid(s) => condensed::zero_sets::<N, N1, N2, NF>(sys, s, tol),
        Condensation::Deflected(d) => condensed::zero_sets_deflected::<N, N1, N2, N2>(sys, d, tol),
    }
}

/// Free modes on the fixed-size path: condensed as `c` says, generic without it (or where the
/// values break the structure).
pub fn free_modes_in<const N: usize, const NF: usize, const NC: usize>(
    m: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, N, N>,
    c: Option<&Condensation<'_, NF, NC>>,
    tol: &Tolerances,
) -> Result<FreeModes<Const<N>>, AnalysisError>
where
    Const<N>: SquareDim,
    DefaultAllocator: EigAlloc<Const<N>>,
{
    match c {
        Some(Condensation::Rigid(s)) => fixed_free_modes(m, k, Some(s), tol),
        Some(Condensation::Deflected(d)) => match condensed::free_modes_deflected(m, k, d, tol) {
            Some(fm) => Ok(fm),
            None => free_modes(&owned(m), &owned(k), tol),
        },
        None => free_modes(&owned(m), &owned(k), tol),
    }
}

/// The matrices of a generated model with its metadata.
#[derive(Debug, Clone)]
pub struct FixedModel<'a, const N: usize, const NU: usize, const NY: usize> {
    /// What the model is (technique and options, joint model).
    pub meta: ModelMeta,
    /// M.
    pub mass: SMatrix<f64, N, N>,
    /// K.
    pub stiffness: SMatrix<f64, N, N>,
    /// B.
    pub input: SMatrix<f64, N, NU>,
    /// C.
    pub output: SMatrix<f64, NY, N>,
    /// Sensor kind and joint/link index of each output row.
    pub sensors: &'a [(&'static str, usize); NY],
    /// Drive coordinate of each joint.
    pub joints: &'a [usize],
    /// Link-side angle of each joint.
    pub angles: &'a [usize],
}

impl<const N: usize, const NU: usize, const NY: usize> FixedModel<'_, N, NU, NY> {
    /// The two-joint system of the data sheet.
    pub fn system(&self) -> Result<TwoJointSystem<Const<N>>, Error> {
        let rows = datasheet_rows(self.sensors, self.joints.len())?;
        let col = |j: usize| -> SVector<f64, N> { self.input.column(j).into_owned() };
        let row = |r: usize| -> SVector<f64, N> { self.output.row(r).transpose() };
        Ok(TwoJointSystem {
            mass: self.mass,
            stiffness: self.stiffness,
            inputs: [col(0), col(1)],
            outputs: [row(rows[0]), row(rows[1]), row(rows[2])],
            joints: [self.joints[0], self.joints[1]],
            angles: [self.angles[0], self.angles[1]],
        })
    }

    crate::fixed_size_fn! {
        /// The data sheet on fixed-size matrices (`N1 = N − 1`, `N2 = N − 2`).
        pub fn datasheet[const N1: usize, const N2: usize](
            &self,
            tol: &Tolerances,
        ) -> Result<DataSheet<Const<N>, Const<N1>, Const<N2>>, Error> {
            const { assert!(N1 + 1 == N && N2 + 2 == N) };
            Ok(self.system()?.datasheet(Const::<N1>, Const::<N2>, tol)?)
        }
    }

    crate::fixed_size_fn! {
        /// The data sheet, condensed when `s` applies (generic otherwise, with the same results
        /// to round-off).
        pub fn datasheet_with[const N1: usize, const N2: usize, const NF: usize](
            &self,
            s: Option<&Structure<'_, NF>>,
            tol: &Tolerances,
        ) -> Result<DataSheet<Const<N>, Const<N1>, Const<N2>>, Error> {
            self.datasheet_in::<N1, N2, NF>(s.map(|s| Condensation::Rigid(*s)).as_ref(), tol)
        }
    }

    crate::fixed_size_fn! {
        /// The data sheet, condensed as `c` says (generic without it, or where the values
        /// break the structure: the same results to round-off).
        pub fn datasheet_in[const N1: usize, const N2: usize, const NF: usize](
            &self,
            c: Option<&Condensation<'_, NF, N2>>,
            tol: &Tolerances,
        ) -> Result<DataSheet<Const<N>, Const<N1>, Const<N2>>, Error> {
            let sys = self.system()?;
            match c.and_then(|c| condensed_datasheet::<N, N1, N2, NF>(&sys, c, tol)) {
                Some(ds) => Ok(ds),
                None => Ok(sys.datasheet(Const::<N1>, Const::<N2>, tol)?),
            }
        }
    }

    crate::fixed_size_fn! {
        /// The zero sets with the locked cases, condensed as `c` says.
        pub fn zero_sets_in[const N1: usize, const N2: usize, const NF: usize](
            &self,
            c: Option<&Condensation<'_, NF, N2>>,
            tol: &Tolerances,
        ) -> Result<ZeroSets<Const<N1>, Const<N2>>, Error> {
            let sys = self.system()?;
            match c.and_then(|c| condensed_zero_sets::<N, N1, N2, NF>(&sys, c, tol)) {
                Some(z) => Ok(z),
                None => Ok(sys.zero_sets(Const::<N1>, Const::<N2>, tol)?),
            }
        }
    }

    crate::fixed_size_fn! {
        /// The zero sets with the locked cases, condensed when `s` applies.
        pub fn zero_sets[const N1: usize, const N2: usize, const NF: usize](
            &self,
            s: Option<&Structure<'_, NF>>,
            tol: &Tolerances,
        ) -> Result<ZeroSets<Const<N1>, Const<N2>>, Error> {
            self.zero_sets_in::<N1, N2, NF>(s.map(|s| Condensation::Rigid(*s)).as_ref(), tol)
        }
    }
}

crate::fixed_size_fn! {
    /// The owned data-sheet report of a fixed-size model (generic algorithm).
    pub fn report[const N: usize, const N1: usize, const N2: usize, const NU: usize, const NY: usize](
        model: &FixedModel<'_, N, NU, NY>,
        theta2_deg: f64,
        tol: &Tolerances,
    ) -> Result<Report, Error> {
        let ds = model.datasheet::<N1, N2>(tol)?;
        let mut r = ds.report(model.meta.technique.name(), model.meta.per_link, theta2_deg, N);
        r.joints = model.meta.joints;
        Ok(r)
    }
}

crate::fixed_size_fn! {
    /// The owned data-sheet report of a generated model at `p`: assembly, the condensed analysis
    /// where the structure applies, the report.
    pub fn def_report[
        const N: usize,
        const N1: usize,
        const N2: usize,
        const NU: usize,
        const NY: usize,
        const NF: usize,
    ](
        def: &FixedDef<N, NU, NY, NF>,
        p: &Params,
        tol: &Tolerances,
    ) -> Result<Report, Error> {
        let model = def.model(p);
        let ds = model.datasheet_in::<N1, N2, NF>(def.condensation::<N2>().as_ref(), tol)?;
        let m = &def.meta;
        let mut r = ds.report(m.technique.name(), m.per_link, crate::degrees(p.theta2), N);
        r.joints = m.joints;
        r.set_options(m.shapes, m.reduction, m.tip_curvature);
        Ok(r)
    }
}
