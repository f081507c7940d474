//! The embedded models against independent references: the generated matrices against the
//! runtime evaluator (`modelgen`'s second back-end on the same spec), the free modes against
//! nalgebra's symmetric QR eigensolver on the evaluator's matrices, one step of the
//! discrete-time model against a Taylor-series matrix exponential of the continuous system
//! written here, and the example binary run as a user runs it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use embedding_example::{free_modes, one_link, three_link};
use modelgen_rt::discrete::{Discrete, State};
use nalgebra::{DMatrix, DVector, SMatrix};

const ONE_LINK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/specs/one-link.toml");
const THREE_LINK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../specs/three-link.toml");

/// M, K, B, C of the model `name` of `spec` by the runtime evaluator, at the parameter values
/// `get` returns (the build-time geometry at its spec value).
fn evaluated(spec: &str, name: &str, get: impl Fn(&str) -> Option<f64>) -> [DMatrix<f64>; 4] {
    let arm = modelgen::parse_file(spec).unwrap();
    let req = arm.models.iter().find(|m| m.name == name).unwrap();
    let model = modelgen::derive_with(&arm, name, req.technique, req.joints).unwrap();
    let mut values = model.default_params();
    for n in values.names().to_vec() {
        if let Some(v) = get(&n) {
            values.set(&n, v).unwrap();
        }
    }
    let m = model.evaluate(&values);
    [m.mass, m.stiffness, m.input, m.output]
}

fn dyn_of<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, a.as_slice())
}

fn column<'a>(values: impl ExactSizeIterator<Item = &'a f64>) -> DMatrix<f64> {
    DMatrix::from_iterator(values.len(), 1, values.copied())
}

fn assert_close(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64, what: &str) {
    assert_eq!(a.shape(), b.shape(), "{what}: shapes");
    let scale = a.amax().max(b.amax()).max(1e-300);
    let diff = (a - b).amax();
    assert!(
        diff <= tol * scale,
        "{what}: differ by {diff:e} (scale {scale:e})"
    );
}

/// Every parameter moved off its spec value (angles by an offset, the others by a factor),
/// within the spec's bounds: each polynomial coefficient of the generated code is exercised.
macro_rules! perturbed {
    ($arm:ident) => {{
        let mut p = $arm::Params::default();
        for (i, name) in $arm::Params::NAMES.iter().enumerate() {
            let v = p.get(name).unwrap();
            let moved = if name.starts_with("theta") {
                v + 0.2 * (i + 1) as f64
            } else if name.ends_with("rotary_inertia_factor") {
                0.5
            } else {
                v * (1.0 + 0.03 * (i + 1) as f64)
            };
            assert!(p.set(name, moved), "{name}");
        }
        p
    }};
}

macro_rules! generated_vs_evaluated {
    ($test:ident, $arm:ident :: $model:ident, $spec:expr) => {
        #[test]
        fn $test() {
            use $arm::$model as m;
            for p in [$arm::Params::default(), perturbed!($arm)] {
                let e = evaluated($spec, stringify!($model), |n| p.get(n));
                let g = [
                    dyn_of(&m::mass(&p)),
                    dyn_of(&m::stiffness(&p)),
                    dyn_of(&m::input(&p)),
                    dyn_of(&m::output(&p)),
                ];
                for ((a, b), what) in g.iter().zip(&e).zip(["M", "K", "B", "C"]) {
                    assert_close(
                        a,
                        b,
                        1e-12,
                        concat!(stringify!($arm), "::", stringify!($model)),
                    );
                    assert!(a.amax() > 0.0 || what == "B", "{what} is not all zero");
                }
            }
        }
    };
}

generated_vs_evaluated!(
    one_link_fictitious2_equals_the_evaluator,
    one_link::fictitious2,
    ONE_LINK
);
generated_vs_evaluated!(
    one_link_polynomial_equals_the_evaluator,
    one_link::polynomial,
    ONE_LINK
);
generated_vs_evaluated!(
    three_link_fictitious2_equals_the_evaluator,
    three_link::fictitious2,
    THREE_LINK
);
generated_vs_evaluated!(
    three_link_polynomial_equals_the_evaluator,
    three_link::polynomial,
    THREE_LINK
);

/// The generalised eigenproblem `K φ = ω² M φ` by nalgebra (Cholesky `M = L Lᵀ`, then the
/// symmetric QR algorithm on `L⁻¹ K L⁻ᵀ`, a different eigensolver from modelgen_rt's Jacobi):
/// `ω²` ascending and the mass-normalised shapes in the same order.
fn reference_modes(m: &DMatrix<f64>, k: &DMatrix<f64>) -> (DVector<f64>, DMatrix<f64>) {
    let l = m.clone().cholesky().unwrap().unpack();
    let x = l.solve_lower_triangular(k).unwrap();
    let a = l.solve_lower_triangular(&x.transpose()).unwrap();
    let eig = (0.5 * (&a + a.transpose())).symmetric_eigen();
    let mut order: Vec<usize> = (0..m.nrows()).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let w2 = DVector::from_iterator(order.len(), order.iter().map(|&i| eig.eigenvalues[i]));
    let v = DMatrix::from_fn(m.nrows(), m.nrows(), |r, c| eig.eigenvectors[(r, order[c])]);
    (w2, l.transpose().solve_upper_triangular(&v).unwrap())
}

macro_rules! free_modes_match {
    ($test:ident, $arm:ident :: $model:ident, $spec:expr, $rigid:expr) => {
        #[test]
        fn $test() {
            use $arm::$model as m;
            let p = perturbed!($arm);
            let [me, ke, _, _] = evaluated($spec, stringify!($model), |n| p.get(n));
            let (w2, _) = reference_modes(&me, &ke);
            let modes = free_modes(&m::mass(&p), &m::stiffness(&p)).unwrap();
            // The free joints are the rigid modes (ω² = 0 exactly, listed first).
            assert_eq!(modes.rigid, $rigid);
            let top = w2.amax();
            for i in 0..m::N_DOF {
                let expected = if i < $rigid { 0.0 } else { w2[i] };
                let got = modes.omega2[i];
                assert!(
                    (got - expected).abs() <= 1e-10 * top,
                    "ω²[{i}]: {got} vs {expected}"
                );
            }
            assert!(
                w2[$rigid] > 1e-6 * top,
                "the first flexible mode is not rigid"
            );
            // The shapes, mass-normalised on the evaluator's M and K: Φᵀ M Φ = I, Φᵀ K Φ = Ω².
            let phi = dyn_of(&modes.shapes);
            let n = m::N_DOF;
            assert_close(
                &(phi.transpose() * &me * &phi),
                &DMatrix::identity(n, n),
                1e-10,
                "ΦᵀMΦ",
            );
            let omega2 = DMatrix::from_diagonal(&dyn_of(&modes.omega2).column(0).into_owned());
            assert_close(&(phi.transpose() * &ke * &phi), &omega2, 1e-9, "ΦᵀKΦ");
        }
    };
}

free_modes_match!(
    one_link_fictitious2_free_modes,
    one_link::fictitious2,
    ONE_LINK,
    1
);
free_modes_match!(
    one_link_polynomial_free_modes,
    one_link::polynomial,
    ONE_LINK,
    1
);
free_modes_match!(
    three_link_fictitious2_free_modes,
    three_link::fictitious2,
    THREE_LINK,
    3
);
free_modes_match!(
    three_link_polynomial_free_modes,
    three_link::polynomial,
    THREE_LINK,
    3
);

/// `exp(a)` by its Taylor series after scaling `a` to `‖a‖₁ ≤ 1/8` (terms to round-off), then
/// squaring: not the Padé approximant of modelgen_rt.
fn taylor_expm(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let mut s = 0;
    while a.column_iter().map(|c| c.lp_norm(1)).fold(0.0, f64::max) / f64::powi(2.0, s) > 0.125 {
        s += 1;
    }
    let x = a / f64::powi(2.0, s);
    let (mut term, mut sum) = (DMatrix::identity(n, n), DMatrix::identity(n, n));
    for k in 1..30 {
        term = &term * &x / k as f64;
        sum += &term;
    }
    for _ in 0..s {
        sum = &sum * &sum;
    }
    sum
}

macro_rules! discrete_step_matches {
    ($test:ident, $arm:ident :: $model:ident, $spec:expr) => {
        #[test]
        fn $test() {
            use $arm::$model as m;
            const N: usize = m::N_DOF;
            const NU: usize = m::N_INPUTS;
            let (zeta, period) = (0.02, 2e-3);
            let p = perturbed!($arm);
            let [me, ke, be, _] = evaluated($spec, stringify!($model), |n| p.get(n));
            // Modal damping from the reference modes: D = M Φ diag(2ζω) Φᵀ M.
            let (w2, phi) = reference_modes(&me, &ke);
            let c = DMatrix::from_diagonal(&w2.map(|x| 2.0 * zeta * x.max(0.0).sqrt()));
            let d = &me * &phi * c * phi.transpose() * &me;
            // x = [q, q̇], ẋ = A x + B u; [[F, G], [0, I]] = exp([[A, B], [0, 0]] T).
            let minv = me.clone().try_inverse().unwrap();
            let mut z = DMatrix::zeros(2 * N + NU, 2 * N + NU);
            z.view_mut((0, N), (N, N))
                .copy_from(&DMatrix::identity(N, N));
            z.view_mut((N, 0), (N, N)).copy_from(&(-&minv * &ke));
            z.view_mut((N, N), (N, N)).copy_from(&(-&minv * &d));
            z.view_mut((N, 2 * N), (N, NU)).copy_from(&(&minv * &be));
            let e = taylor_expm(&(z * period));
            // From a state off rest, with a torque held over the period.
            let q0 = DVector::from_fn(N, |i, _| 0.01 * (i as f64 + 1.0));
            let v0 = DVector::from_fn(N, |i, _| -0.02 * (i as f64 + 1.0));
            let u = DVector::from_fn(NU, |i, _| 0.3 - 0.1 * i as f64);
            let mut x0 = DVector::zeros(2 * N + NU);
            x0.rows_mut(0, N).copy_from(&q0);
            x0.rows_mut(N, N).copy_from(&v0);
            x0.rows_mut(2 * N, NU).copy_from(&u);
            let x1 = e * x0;

            let modes = free_modes(&m::mass(&p), &m::stiffness(&p)).unwrap();
            let plant = Discrete::new(&modes, &m::input(&p), zeta, period).unwrap();
            // Modal coordinates of the initial state: η = Φᵀ M q (Φ mass-normalised).
            let phit_m = modes.shapes.transpose() * m::mass(&p);
            let mut x = State {
                eta: phit_m * nalgebra::SVector::<f64, N>::from_column_slice(q0.as_slice()),
                eta_dot: phit_m * nalgebra::SVector::<f64, N>::from_column_slice(v0.as_slice()),
            };
            plant.step(
                &mut x,
                &nalgebra::SVector::<f64, NU>::from_column_slice(u.as_slice()),
            );
            // Both exponentials lose digits in proportion to ‖A T‖ (≈ ω² T ≈ 1e4 for the
            // three-link polynomial model's stiffest mode, 370 Hz): 1e-8, against the O(1) error
            // of a wrong hold formula.
            let q1 = dyn_of(&plant.positions(&x));
            let v1 = dyn_of(&plant.velocities(&x));
            assert_close(&q1, &column(x1.rows(0, N).iter()), 1e-8, "q after a step");
            assert_close(&v1, &column(x1.rows(N, N).iter()), 1e-8, "q̇ after a step");
        }
    };
}

discrete_step_matches!(one_link_fictitious2_step, one_link::fictitious2, ONE_LINK);
discrete_step_matches!(one_link_polynomial_step, one_link::polynomial, ONE_LINK);
discrete_step_matches!(
    three_link_polynomial_step,
    three_link::polynomial,
    THREE_LINK
);

/// The example runs as the README prints it and reports every model.
#[test]
fn the_example_runs() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_embedding_example"))
        .output()
        .unwrap();
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for model in [
        "one_link::fictitious2",
        "one_link::polynomial",
        "three_link::fictitious2",
        "three_link::polynomial",
    ] {
        assert!(
            stdout.contains(&format!("{model}: ")),
            "{model} missing:\n{stdout}"
        );
    }
    assert_eq!(stdout.matches("free modes, Hz: ").count(), 4, "{stdout}");
}
