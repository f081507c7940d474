//! Which zeros of a transfer the arithmetic does not settle.
//!
//! The transfer `cᵀ (M s² + K)⁻¹ b` of a symmetric `M`, `K` equals `bᵀ (M s² + K)⁻¹ c`: the
//! same zeros, but [`crate::analysis::zeros`] reduces the second problem on other pivots
//! (the coordinate where `|b|` is largest and the row where `|c|` is largest, swapped), so the
//! two solves round differently. A well-conditioned zero comes out of both to ~1e-12; a zero
//! the data cannot fix — above all the far zeros of flexible-joint models, near the boundary
//! between a finite zero and one at infinity — moves between them, or is finite in one and
//! at infinity in the other. Such a zero is also what moves between the generated and the
//! runtime paths, whose matrices differ by round-off. [`unsettled`] compares the two solves
//! and lists every zero that moved by more than [`SPREAD`] relative.

use nalgebra::allocator::Allocator;
use nalgebra::{Complex, DefaultAllocator, Dim, OVector};

use crate::analysis::datasheet::RootList;
use crate::analysis::roots::Quoted;

/// The relative spread between the two solves above which a zero is listed. The two solves
/// differ by backward errors of a few ε; the generated and runtime paths' matrices differ by
/// ~1e-12 relative, about 1e4 ε: a zero listed nowhere moves by at most ~1e-4 between the
/// paths, and well-conditioned zeros (the shipped models' agree to ~1e-12 between the solves)
/// are never listed.
pub const SPREAD: f64 = 1e-8;

/// A zero the two equivalent solves do not agree on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unsettled {
    /// The zero as the data sheet quotes it (from the data sheet's solve, or from the other
    /// one when only that one finds it finite).
    pub root: Quoted,
    /// `|z − z'| / |z|` between the two solves' values (first-quadrant representatives);
    /// `None` when only one of the solves finds the zero finite (or the other one failed).
    pub spread: Option<f64>,
}

/// `b` and `c` parallel: the colocated problem, which both orientations solve identically.
pub fn parallel<D: Dim>(b: &OVector<f64, D>, c: &OVector<f64, D>) -> bool
where
    DefaultAllocator: Allocator<D>,
{
    let (bn, cn) = (b.amax(), c.amax());
    if bn == 0.0 || cn == 0.0 {
        return false;
    }
    let (ib, ic) = (b.iamax(), c.iamax());
    ib == ic && (b / b[ib] - c / c[ic]).amax() <= 1e-14
}

/// The first-quadrant representative of a quoted root.
pub fn representative(q: Quoted) -> Complex<f64> {
    match q {
        Quoted::Imaginary(x) => Complex::new(0.0, x),
        Quoted::Real(x) => Complex::new(x, 0.0),
        Quoted::Complex(a, b) => Complex::new(a, b),
    }
}

/// The zeros of `computed` (and of `other`, the same transfer solved the other way) that the
/// two solves do not agree on, compared in order of modulus.
pub fn unsettled(computed: &RootList, other: &RootList) -> Vec<Unsettled> {
    let (a, b) = (&computed.quoted, &other.quoted);
    (0..a.len().max(b.len()))
        .filter_map(|i| match (a.get(i), b.get(i)) {
            (Some(&x), Some(&y)) => {
                let (zx, zy) = (representative(x), representative(y));
                let spread = (zx - zy).norm() / zx.norm().max(f64::MIN_POSITIVE);
                (spread > SPREAD).then_some(Unsettled {
                    root: x,
                    spread: Some(spread),
                })
            }
            (Some(&root), None) | (None, Some(&root)) => Some(Unsettled { root, spread: None }),
            (None, None) => None,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn list(q: &[Quoted]) -> RootList {
        RootList {
            roots: Vec::new(),
            quoted: q.to_vec(),
            at_infinity: 0,
        }
    }

    #[test]
    fn agreeing_solves_list_nothing_and_disagreeing_ones_list_the_root() {
        let a = list(&[Quoted::Imaginary(10.0), Quoted::Real(1.4e7)]);
        let same = list(&[Quoted::Imaginary(10.0 * (1.0 + 1e-12)), Quoted::Real(1.4e7)]);
        assert!(unsettled(&a, &same).is_empty());
        // A real pair in one solve, an imaginary pair of another modulus in the other:
        // |(1.4e7, 0) − (0, 9.8e6)| / 1.4e7 = 1.22.
        let flipped = list(&[Quoted::Imaginary(10.0), Quoted::Imaginary(9.8e6)]);
        let u = unsettled(&a, &flipped);
        assert_eq!(u.len(), 1);
        assert_eq!(u[0].root, Quoted::Real(1.4e7));
        let s = u[0].spread.unwrap_or(0.0);
        assert!((s - (1.4e7f64.hypot(9.8e6) / 1.4e7)).abs() < 1e-12, "{s}");
        // Finite in one solve only: listed with no spread, whichever solve has it.
        let shorter = list(&[Quoted::Imaginary(10.0)]);
        assert_eq!(
            unsettled(&shorter, &a),
            vec![Unsettled {
                root: Quoted::Real(1.4e7),
                spread: None
            }]
        );
    }

    #[test]
    fn parallel_detects_colocation_up_to_scale() {
        use nalgebra::DVector;
        let b = DVector::from_vec(vec![0.0, 2.0, 1.0]);
        assert!(parallel(&b, &(&b * -3.0)));
        assert!(!parallel(&b, &DVector::from_vec(vec![0.0, 2.0, 1.1])));
        assert!(!parallel(&b, &DVector::zeros(3)));
    }
}
