#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Hostile and extreme inputs of the analysis library: each finishes quickly with a bounded
//! result or a one-line error that says why, never a panic, a hang or a silently short answer.

use std::time::{Duration, Instant};

use secaflex_model::analysis::bode::{bode, try_bode, BodeOptions, MAX_POINTS, OMEGA_RANGE};
use secaflex_model::analysis::transfer::Tf;
use secaflex_model::model::{ModelRequest, Source};
use secaflex_model::Tolerances;

fn nj11() -> secaflex_model::analysis::transfer::ModalTf {
    Source::Generated
        .model(&ModelRequest::fictitious(2))
        .unwrap()
        .transfer(Tf::Nj11, 0.01, &Tolerances::default())
        .unwrap()
}

/// Spans far beyond the supported frequencies (1e-160 .. 1e160 once overflowed the grid size,
/// 1e-100 .. 1e100 drove the bisection to its depth everywhere on infinite dB values): refused
/// with the supported range in the message, and the clamping `bode` stays bounded and finite.
#[test]
fn bode_refuses_and_bounds_huge_spans() {
    let (lo, hi) = OMEGA_RANGE;
    for (a, b) in [
        (1e-160, 1e160),
        (1e-100, 1e100),
        (0.0, f64::INFINITY),
        (f64::NAN, 1.0),
    ] {
        let o = BodeOptions::over(a, b);
        let err = try_bode(vec![("nj11".into(), nj11())], &o).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("1e-6") && msg.contains("1e9") || msg.contains("finite"),
            "[{a}, {b}]: {msg}"
        );
        assert!(!msg.contains('\n'), "{msg}");
        let start = Instant::now();
        let r = bode(vec![("nj11".into(), nj11())], &o);
        assert!(
            start.elapsed() < Duration::from_secs(5),
            "[{a}, {b}]: {:?}",
            start.elapsed()
        );
        assert!(
            r.omega.len() <= MAX_POINTS + 16 * 10_000,
            "{} points",
            r.omega.len()
        );
        assert!(r.omega.iter().all(|w| (lo..=hi).contains(w)));
        let c = &r.curves[0];
        assert!(c.mag_db.iter().chain(&c.phase_deg).all(|v| v.is_finite()));
        assert_eq!(c.mag_db.len(), r.omega.len());
    }
    // Within the range: accepted, and the grid spans exactly what was asked.
    let o = BodeOptions::over(1e-6, 1e9);
    let r = try_bode(vec![("nj11".into(), nj11())], &o).unwrap();
    assert_eq!((r.omega[0], *r.omega.last().unwrap()), (1e-6, 1e9));
}

/// Refinement options beyond their bounds are refused by name.
#[test]
fn bode_refuses_unbounded_refinement_options() {
    let mut o = BodeOptions::over(1.0, 10.0);
    o.per_decade = usize::MAX;
    assert!(o
        .check()
        .unwrap_err()
        .to_string()
        .contains("points per decade"));
    let mut o = BodeOptions::over(1.0, 10.0);
    o.max_depth = 1000;
    assert!(o.check().unwrap_err().to_string().contains("depth"));
    let mut o = BodeOptions::over(1.0, 10.0);
    o.max_db_step = f64::NAN;
    assert!(o
        .check()
        .unwrap_err()
        .to_string()
        .contains("magnitude step"));
    let o = BodeOptions::over(10.0, 1.0);
    assert!(o.check().unwrap_err().to_string().contains("below"));
}

/// With link1 at EI = 1e12 N m² and link2 at 2 N m², 32 springs per link spread ω² over
/// 1e18: the lowest flexible values come out as round-off (one was negative, −161, for a
/// positive semi-definite K). That is an error saying so, not a list of wrong roots; with 2
/// springs the spread is resolvable and all four modes are there.
#[test]
fn unresolvable_stiffness_spread_is_an_error() {
    let src = Source::spec(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/secaflex.toml"
    )))
    .unwrap();
    let free = |springs: usize| {
        let r = ModelRequest::fictitious(springs)
            .set("link1.ei", 1e12)
            .set("link2.ei", 2.0);
        let m = src.model(&r).unwrap();
        secaflex_model::analysis::free_modes(
            &m.system.mass,
            &m.system.stiffness,
            &Tolerances::default(),
        )
    };
    let e = free(32).unwrap_err().to_string();
    assert!(e.contains("cannot be resolved in double precision"), "{e}");
    let ok = free(2).unwrap();
    assert_eq!((ok.rigid, ok.spectrum.len), (2, 4));
}
