//! The fixed-size path allocates nothing: assembly, free modes, the zero sets, the whole
//! data-sheet computation (before the owned `Report` is built, which does allocate), on the
//! condensed path (flexible joints: in the coordinates of the joint deflections) and on the
//! generic fallback, for every generated model, and the discrete model of `modelgen_rt`. A counting global allocator (`stats_alloc`, which keeps the
//! `unsafe` of `GlobalAlloc` out of this workspace) counts every allocation in the region.
//!
//! Its own test binary without the libtest harness (`harness = false`), so that no other
//! thread allocates while the region is open.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::alloc::System;
use std::hint::black_box;

use nalgebra::Const;
use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};

use modelgen_rt::condense::modes;
use modelgen_rt::deflection::Deflection;
use modelgen_rt::discrete::{Discrete, State};
use secaflex_model::bench::sweep_angles;
use secaflex_model::generated::{self, Params};
use secaflex_model::model::condensed;
use secaflex_model::model::fixed::{
    condensed_zero_sets, fixed_free_modes, free_modes_in, Condensation, FixedDef,
};
use secaflex_model::model::ModelVisitor;
use secaflex_model::Tolerances;

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

struct Check {
    checked: Vec<String>,
}

/// Runs `f` once to warm up, then again inside a counting region; panics on any allocation.
fn no_alloc<T>(what: &str, mut f: impl FnMut() -> T) {
    drop(black_box(f()));
    let region = Region::new(GLOBAL);
    let out = black_box(f());
    let stats = region.change();
    drop(out);
    assert_eq!(
        (
            stats.allocations,
            stats.reallocations,
            stats.bytes_allocated
        ),
        (0, 0, 0),
        "{what} allocated: {stats:?}"
    );
}

impl ModelVisitor for Check {
    secaflex_model::fixed_size_fn! {
        fn visit[
            const N: usize,
            const N1: usize,
            const N2: usize,
            const NU: usize,
            const NY: usize,
            const NF: usize,
        ](
            &mut self,
            def: &FixedDef<N, NU, NY, NF>,
        ) {
            let tol = Tolerances::default();
            // Every generated model condenses: the rigid joints as generated, the flexible
            // ones in the coordinates of the joint deflections.
            let condensation = def.condensation::<N2>();
            let c = condensation.as_ref();
            assert!(c.is_some(), "{} condenses", def.meta.name);
            let name = def.meta.name;
            for th in [0.0f64, 37.0, -120.0] {
                let p = Params {
                    theta2: th.to_radians(),
                    ..Params::default()
                };
                no_alloc(&format!("{name}: assembly"), || def.model(black_box(&p)));
                let model = def.model(&p);
                let (m, k) = (model.mass, model.stiffness);
                no_alloc(&format!("{name}: free modes"), || {
                    free_modes_in(&m, &k, c, &tol).unwrap()
                });
                no_alloc(&format!("{name}: free modes, generic"), || {
                    fixed_free_modes(&m, &k, None::<&condensed::Structure<'_, NF>>, &tol).unwrap()
                });
                let sys = model.system().unwrap();
                if let Some(c) = c {
                    no_alloc(&format!("{name}: zero sets"), || {
                        condensed_zero_sets::<N, N1, N2, NF>(&sys, c, &tol).unwrap()
                    });
                }
                no_alloc(&format!("{name}: zero sets, generic"), || {
                    sys.zero_sets(Const::<N1>, Const::<N2>, &tol).unwrap()
                });
                no_alloc(&format!("{name}: data sheet"), || {
                    def.model(&p).datasheet_in::<N1, N2, NF>(c, &tol).unwrap()
                });
                no_alloc(&format!("{name}: data sheet, generic"), || {
                    def.model(&p)
                        .datasheet_with::<N1, N2, NF>(None, &tol)
                        .unwrap()
                });
                // The discrete model: modes, ZOH, a few steps.
                let Some(c) = c else { continue };
                no_alloc(&format!("{name}: discrete model and steps"), || {
                    let md = match c {
                        Condensation::Rigid(s) => modes(&m, &k, s, f64::EPSILON),
                        Condensation::Deflected(d) => {
                            Deflection::modes(d, &m, &k, f64::EPSILON)
                        }
                    };
                    let md = md.unwrap();
                    let d = Discrete::new(&md, &model.input, 0.01, 1e-3).unwrap();
                    let mut x = State::<N>::default();
                    for _ in 0..10 {
                        d.step(&mut x, &nalgebra::SVector::<f64, NU>::from_element(1.0));
                    }
                    d.positions(&x)
                });
            }
            no_alloc(&format!("{name}: θ2 sweep of 100 points"), || {
                let mut q = Params::default();
                let mut n = 0;
                for th in sweep_angles(100) {
                    q.theta2 = th;
                    n += usize::from(def.model(&q).datasheet_in::<N1, N2, NF>(c, &tol).is_ok());
                }
                n
            });
            self.checked.push(format!("{name} ({N} DOF)"));
        }
    }
}

fn main() {
    let mut c = Check {
        checked: Vec::new(),
    };
    generated::visit_models(&mut c);
    assert!(!c.checked.is_empty());
    // The owned report does allocate: the counter sees allocations.
    let region = Region::new(GLOBAL);
    let r = generated::datasheet("fictitious2", &Params::default(), &Tolerances::default());
    assert!(region.change().allocations > 0, "the counter counts");
    drop(r);
    println!(
        "no_alloc: the fixed-size path allocated nothing for {}",
        c.checked.join(", ")
    );
    println!("test result: ok. 1 passed; 0 failed");
}
