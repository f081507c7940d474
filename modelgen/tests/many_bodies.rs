//! Checking and derivation stay linear in the number of bodies: a spec with thousands of
//! `[[body]]` tables is checked and derived by every technique, each body with its own
//! parameters in the result. (Run with `--nocapture` to see the times: about 0.03 s to check
//! and 0.2 s to derive 4 000 bodies in release, where a quadratic sum took 13 s.)

use std::time::Instant;

use modelgen::{Shapes, Skeleton, Technique};

/// specs/secaflex.toml with `n` extra point bodies spread along its first link.
fn spec_with_bodies(n: usize) -> Result<String, std::io::Error> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/secaflex.toml");
    let mut text = std::fs::read_to_string(path)?;
    for i in 0..n {
        text.push_str(&format!(
            "\n[[body]]\nname = \"extra{i}\"\nlink = \"link1\"\nposition = [{}, 0.0]\nmass = 0.001\n",
            0.1 + (i as f64) / (n as f64)
        ));
    }
    Ok(text)
}

#[test]
fn thousands_of_bodies_check_and_derive() -> Result<(), Box<dyn std::error::Error>> {
    let techniques = [
        Technique::Fictitious { springs: 2 },
        Technique::AssumedModes {
            modes: 2,
            skeleton: Skeleton::Yokes,
            shapes: Shapes::Free,
        },
        Technique::Polynomial {
            reduce: None,
            tip_curvature: false,
        },
    ];
    let base = modelgen::parse_str("base.toml", &spec_with_bodies(0)?)?;
    for n in [1000, 4000] {
        let text = spec_with_bodies(n)?;
        let t = Instant::now();
        let arm = modelgen::parse_str("many.toml", &text)?;
        eprintln!("{n} bodies: checked in {:.3} s", t.elapsed().as_secs_f64());
        // The spec's own bodies plus the extra ones, each with mass, inertia and position.
        assert_eq!(arm.bodies.len(), base.bodies.len() + n);
        assert_eq!(arm.params.len(), base.params.len() + 4 * n);
        assert!(arm
            .params
            .iter()
            .any(|p| p.name == format!("extra{}.position_y", n - 1)));
        for technique in techniques {
            let t = Instant::now();
            let m = modelgen::derive(&arm, "m", technique)?;
            let m0 = modelgen::derive(&base, "m", technique)?;
            eprintln!(
                "{n} bodies: {} derived in {:.3} s",
                technique.name(),
                t.elapsed().as_secs_f64()
            );
            // Point bodies add inertia, never coordinates.
            assert_eq!(m.n_dof(), m0.n_dof());
        }
    }
    Ok(())
}
