use modelgen_rt::condense::{condensed_matrix, scaling, Rigid};
use secaflex_model::generated::{defs, Params};
fn main() {
    let p = Params::default();
    let def = defs::fictitious2;
    let s = def.structure().unwrap();
    let m = (def.mass)(&p);
    let k = (def.stiffness)(&p);
    let dinv = scaling(&m, &k, &s).unwrap();
    for locked in [
        [None, None],
        [Some(0), None],
        [Some(1), None],
        [Some(0), Some(1)],
    ] {
        let r = Rigid::without(s.rigid, locked);
        let e = |i: usize, l: usize| m[(i, l)];
        let mut a = condensed_matrix(&e, &r, &r, s.flexible, &dinv, 1e-11).unwrap();
        // count rotations
        let n = 4;
        let pairs = [(0, 3), (1, 2), (1, 3), (0, 2), (2, 3), (0, 1)];
        let mut rots = 0;
        let mut sweeps = 0;
        loop {
            sweeps += 1;
            let mut rotated = false;
            let mut maxrel: f64 = 0.0;
            for &(p, q) in &pairs {
                let apq: f64 = a[p][q];
                let (app, aqq): (f64, f64) = (a[p][p], a[q][q]);
                maxrel = maxrel.max(apq.abs() / (app * aqq).abs().sqrt());
                if apq * apq <= f64::EPSILON * f64::EPSILON * (app * aqq).abs() {
                    a[p][q] = 0.0;
                    a[q][p] = 0.0;
                    continue;
                }
                rotated = true;
                rots += 1;
                let d = aqq - app;
                let rr = (d * d + 4.0 * apq * apq).sqrt();
                let t = 2.0 * apq / (d.abs() + rr) * if d < 0.0 { -1.0 } else { 1.0 };
                let h = (t * t + 1.0).sqrt();
                let (c, s) = (1.0 / h, t / h);
                a[p][p] = app - t * apq;
                a[q][q] = aqq + t * apq;
                a[p][q] = 0.0;
                a[q][p] = 0.0;
                for kk in 0..n {
                    if kk != p && kk != q {
                        let (g, h) = (a[kk][p], a[kk][q]);
                        let gp = c * g - s * h;
                        let hq = s * g + c * h;
                        a[kk][p] = gp;
                        a[p][kk] = gp;
                        a[kk][q] = hq;
                        a[q][kk] = hq;
                    }
                }
            }
            println!("  sweep {sweeps}: max rel off-diagonal before {maxrel:.1e}");
            if !rotated {
                break;
            }
        }
        println!("{locked:?}: {rots} rotations, {sweeps} sweeps");
    }
    let sys = def.model(&p).system().unwrap();
    let tol = secaflex_model::Tolerances::default();
    let before = modelgen_rt::small::ITERS.load(std::sync::atomic::Ordering::Relaxed);
    let _ = secaflex_model::condensed::zero_sets::<6, 5, 4, 4>(&sys, &s, &tol).unwrap();
    println!(
        "hqr iterations for the 5 problems: {}",
        modelgen_rt::small::ITERS.load(std::sync::atomic::Ordering::Relaxed) - before
    );
}
#[allow(dead_code)]
fn x() {}
