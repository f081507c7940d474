//! The fixed-size path: data sheets of the generated models on `SMatrix`, no heap until the
//! owned [`Report`] is built.

use nalgebra::{Const, DefaultAllocator, SMatrix, SVector};

use crate::analysis::{EigAlloc, SquareDim};
use crate::datasheet::{DataSheet, Report, TwoJointSystem};
use crate::roots::Tolerances;
use crate::Error;

/// The matrices of a generated model with its metadata.
#[derive(Debug, Clone)]
pub struct FixedModel<'a, const N: usize, const NU: usize, const NY: usize> {
    /// Technique name.
    pub technique: &'static str,
    /// Springs / modes / elements per link.
    pub per_link: usize,
    /// Joint model: `rigid` or `flexible`.
    pub joint_model: &'static str,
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

/// Which output rows are θ1, θ2 and the tip angle: an encoder or tachometer on joints 1 and 2,
/// a gyrometer on the last link (`n_links − 1`).
pub fn datasheet_rows(sensors: &[(&str, usize)], n_links: usize) -> Result<[usize; 3], Error> {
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
        (2, ..) => Err(Error::Request(
            "the data sheet needs an encoder (or tachometer) on each joint and a gyrometer on link 2: add [[sensor]] entries to the spec"
                .into(),
        )),
        (n, ..) => Err(Error::Request(format!(
            "the data sheet is defined for 2-joint arms; this arm has {n}"
        ))),
    }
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

    /// The data sheet on fixed-size matrices (`N1 = N − 1`, `N2 = N − 2`).
    pub fn datasheet<const N1: usize, const N2: usize>(
        &self,
        tol: &Tolerances,
    ) -> Result<DataSheet<Const<N>, Const<N1>, Const<N2>>, Error>
    where
        Const<N>: SquareDim,
        Const<N1>: SquareDim,
        Const<N2>: SquareDim,
        DefaultAllocator: EigAlloc<Const<N>> + EigAlloc<Const<N1>> + EigAlloc<Const<N2>>,
    {
        const { assert!(N1 + 1 == N && N2 + 2 == N) };
        Ok(self.system()?.datasheet(Const::<N1>, Const::<N2>, tol)?)
    }
}

/// The owned data-sheet report of a fixed-size model.
pub fn report<const N: usize, const N1: usize, const N2: usize, const NU: usize, const NY: usize>(
    model: &FixedModel<'_, N, NU, NY>,
    theta2_deg: f64,
    tol: &Tolerances,
) -> Result<Report, Error>
where
    Const<N>: SquareDim,
    Const<N1>: SquareDim,
    Const<N2>: SquareDim,
    DefaultAllocator: EigAlloc<Const<N>> + EigAlloc<Const<N1>> + EigAlloc<Const<N2>>,
{
    let ds = model.datasheet::<N1, N2>(tol)?;
    let mut r = ds.report(model.technique, model.per_link, theta2_deg, N);
    r.joints = model.joint_model.to_string();
    Ok(r)
}
