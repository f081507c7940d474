use secaflex_model::fixed::fixed_free_modes;
use secaflex_model::generated::{defs, Params};
use secaflex_model::{condensed, Tolerances};
use std::hint::black_box;

fn main() {
    let what = std::env::args().nth(1).unwrap_or_default();
    let iters: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10000);
    let p = Params::default();
    let tol = Tolerances::default();
    let def = defs::fictitious2;
    let s = def.structure().unwrap();
    let model = def.model(&p);
    let sys = model.system().unwrap();
    let dm = secaflex_model::bench::dynamic_model("fictitious2", 0.0).unwrap();
    let dmats = dm.matrices();
    let dsys = dm.system().unwrap();
    use nalgebra::Dyn;
    for _ in 0..iters {
        match what.as_str() {
            "asm" => drop(black_box(def.model(black_box(&p)))),
            "free" => drop(black_box(fixed_free_modes(
                black_box(&model.mass),
                &model.stiffness,
                Some(&s),
                &tol,
            ))),
            "zeros" => drop(black_box(condensed::zero_sets::<6, 5, 4, 4>(
                black_box(&sys),
                &s,
                &tol,
            ))),
            "ds" => drop(black_box(condensed::datasheet::<6, 5, 4, 4>(
                black_box(&sys),
                &s,
                &tol,
            ))),
            "report" => drop(black_box(secaflex_model::generated::datasheet(
                "fictitious2",
                black_box(&p),
                &tol,
            ))),
            "dasm" => drop(black_box(black_box(&dm).matrices())),
            "dfree" => drop(black_box(secaflex_model::analysis::free_modes(
                black_box(&dmats.mass),
                &dmats.stiffness,
                &tol,
            ))),
            "dzeros" => drop(black_box(black_box(&dsys).zero_sets(Dyn(5), Dyn(4), &tol))),
            "dds" => drop(black_box(black_box(&dsys).datasheet(Dyn(5), Dyn(4), &tol))),
            "dreport" => drop(black_box(black_box(&dm).report(&tol))),
            _ => {}
        }
    }
}
