//! The free modes of the flexible-joint models in the coordinates of the joint deflections
//! (motors rigid, `modelgen_rt::deflection`) against the generic algorithm on the model as
//! generated (a second algorithm: nalgebra's Cholesky and symmetric eigen-decomposition of
//! the full `N × N` pencil), at several configurations and perturbed parameters.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::perturbed;

use secaflex_model::analysis::free_modes;
use secaflex_model::generated::defs;
use secaflex_model::model::fixed::{free_modes_in, owned, Condensation, FixedDef};
use secaflex_model::Tolerances;

fn check<const N: usize, const NU: usize, const NY: usize, const NF: usize, const NC: usize>(
    def: &FixedDef<N, NU, NY, NF>,
) where
    nalgebra::Const<N>: secaflex_model::analysis::SquareDim,
    nalgebra::DefaultAllocator: secaflex_model::analysis::EigAlloc<nalgebra::Const<N>>,
{
    let tol = Tolerances::default();
    let c = def.condensation::<NC>();
    assert!(
        matches!(c, Some(Condensation::Deflected(_))),
        "{}: the joint deflections",
        def.meta.name
    );
    for (k, th) in [0.0, 30.0, 90.0, -135.0, 180.0].into_iter().enumerate() {
        let p = perturbed(k, th);
        let (m, kk) = ((def.mass)(&p), (def.stiffness)(&p));
        let a = free_modes_in(&m, &kk, c.as_ref(), &tol).unwrap();
        let g = free_modes(&owned(&m), &owned(&kk), &tol).unwrap();
        assert_eq!((a.rigid, g.rigid), (2, 2), "{} θ2 = {th}", def.meta.name);
        let top = g.omega2[N - 1];
        for i in 0..N {
            let d = (a.omega2[i] - g.omega2[i]).abs();
            // Measured below 1e-12 of the largest ω² on every model.
            assert!(
                d <= 1e-10 * top,
                "{} θ2 = {th}: ω²[{i}] {} vs {}",
                def.meta.name,
                a.omega2[i],
                g.omega2[i]
            );
        }
        // The shapes, brought back to the generated coordinates, diagonalise the pencil.
        let phi = a.shapes;
        let (mo, ko) = (owned(&m), owned(&kk));
        let gram = phi.transpose() * &mo * &phi;
        let stiff = phi.transpose() * &ko * &phi;
        for i in 0..N {
            for j in 0..N {
                let id = if i == j { 1.0 } else { 0.0 };
                assert!(
                    (gram[(i, j)] - id).abs() < 1e-11,
                    "{} ΦᵀMΦ\n{gram}",
                    def.meta.name
                );
                let w = if i == j { a.omega2[i] } else { 0.0 };
                assert!(
                    (stiff[(i, j)] - w).abs() < 1e-9 * top,
                    "{} ΦᵀKΦ\n{stiff}",
                    def.meta.name
                );
            }
        }
    }
}

#[test]
fn flexible_joint_free_modes_condense_in_the_deflection_coordinates() {
    check::<6, 2, 5, 6, 4>(&defs::fictitious1_flexible);
    check::<8, 2, 5, 8, 6>(&defs::fictitious2_flexible);
    check::<10, 2, 5, 10, 8>(&defs::fictitious3_flexible);
}
