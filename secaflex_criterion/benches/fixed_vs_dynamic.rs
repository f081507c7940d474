//! Criterion benchmarks: the generated fixed-size path (condensed analysis where the
//! generator's structure applies: [`FixedDef::condensation`], the flexible joints' in the
//! coordinates of the joint deflections, as `secaflex bench` measures it), the same generated matrices with the generic algorithm,
//! and the dynamic path (modelgen's evaluator, `DMatrix`, the generic algorithm), side by side,
//! for every generated model. Names: `<operation>/<path>/<n>dof`, path `fixed`,
//! `fixed_generic` or `dynamic`.
//!
//! `cargo bench -p secaflex_criterion --bench fixed_vs_dynamic` (all), or with a filter, e.g.
//! `-- /6dof`. `secaflex bench` measures the same operations without criterion.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Const, Dyn};

use secaflex_model::analysis::free_modes;
use secaflex_model::bench::{dynamic_model, sweep_angles};
use secaflex_model::generated::{self, Params};
use secaflex_model::model::fixed::{
    condensed_zero_sets, def_report, free_modes_in, owned, report, FixedDef,
};
use secaflex_model::model::ModelVisitor;
use secaflex_model::Tolerances;

const SWEEP: usize = 1000;

struct Benches<'a> {
    c: &'a mut Criterion,
}

impl ModelVisitor for Benches<'_> {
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
            let c = &mut *self.c;
            let tol = Tolerances::default();
            let p = Params::default();
            let Ok(mut dm) = dynamic_model(def.meta.name, p.theta2) else {
                return;
            };
            // What `secaflex bench` measures: the condensation of the rigid joints, or of the
            // flexible ones in the coordinates of their deflections.
            let condensation = def.condensation::<N2>();
            let s = condensation.as_ref();
            let fixed = def.model(&p);
            let Ok(fsys) = fixed.system() else { return };
            let dmats = dm.matrices();
            let Ok(dsys) = dm.system() else { return };
            let (m, k) = (fixed.mass, fixed.stiffness);
            let (mo, ko) = (owned(&m), owned(&k));
            let name = |op: &str, path: &str| format!("{op}/{path}/{N}dof");

            c.bench_function(&name("assembly", "fixed"), |b| {
                b.iter(|| def.model(black_box(&p)))
            });
            c.bench_function(&name("assembly", "dynamic"), |b| {
                b.iter(|| black_box(&dm).matrices())
            });

            c.bench_function(&name("free_modes", "fixed"), |b| {
                b.iter(|| free_modes_in(black_box(&m), black_box(&k), s, &tol))
            });
            c.bench_function(&name("free_modes", "fixed_generic"), |b| {
                b.iter(|| free_modes(black_box(&mo), black_box(&ko), &tol))
            });
            c.bench_function(&name("free_modes", "dynamic"), |b| {
                b.iter(|| free_modes(black_box(&dmats.mass), black_box(&dmats.stiffness), &tol))
            });

            c.bench_function(&name("zeros", "fixed"), |b| {
                b.iter(|| {
                    let sys = black_box(&fsys);
                    match s.and_then(|s| condensed_zero_sets::<N, N1, N2, NF>(sys, s, &tol)) {
                        Some(z) => Ok(z),
                        None => sys.zero_sets(Const::<N1>, Const::<N2>, &tol),
                    }
                })
            });
            c.bench_function(&name("zeros", "fixed_generic"), |b| {
                b.iter(|| black_box(&fsys).zero_sets(Const::<N1>, Const::<N2>, &tol))
            });
            c.bench_function(&name("zeros", "dynamic"), |b| {
                b.iter(|| black_box(&dsys).zero_sets(Dyn(N - 1), Dyn(N - 2), &tol))
            });

            c.bench_function(&name("datasheet", "fixed"), |b| {
                b.iter(|| def_report::<N, N1, N2, NU, NY, NF>(def, black_box(&p), &tol))
            });
            c.bench_function(&name("datasheet", "fixed_generic"), |b| {
                b.iter(|| report::<N, N1, N2, NU, NY>(&def.model(black_box(&p)), 0.0, &tol))
            });
            c.bench_function(&name("datasheet", "dynamic"), |b| {
                b.iter(|| black_box(&dm).report(&tol))
            });

            let sweep = |condense: bool| {
                let mut q = p;
                let mut count = 0;
                for th in sweep_angles(SWEEP) {
                    q.theta2 = th;
                    let st = if condense { s } else { None };
                    count += usize::from(
                        def.model(black_box(&q))
                            .datasheet_in::<N1, N2, NF>(st, &tol)
                            .is_ok(),
                    );
                }
                count
            };
            let sweep_name = format!("sweep{SWEEP}");
            c.bench_function(&name(&sweep_name, "fixed"), |b| b.iter(|| sweep(true)));
            c.bench_function(&name(&sweep_name, "fixed_generic"), |b| {
                b.iter(|| sweep(false))
            });
            c.bench_function(&name(&sweep_name, "dynamic"), |b| {
                b.iter(|| {
                    let mut count = 0;
                    for th in sweep_angles(SWEEP) {
                        if dm.params.set("theta2", th).is_ok() {
                            if let Ok(sys) = dm.system() {
                                count +=
                                    usize::from(sys.datasheet(Dyn(N - 1), Dyn(N - 2), &tol).is_ok());
                            }
                        }
                    }
                    count
                })
            });
        }
    }
}

fn all(c: &mut Criterion) {
    generated::visit_models(&mut Benches { c });
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(20);
    targets = all
}
criterion_main!(benches);
