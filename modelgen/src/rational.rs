//! Exact polynomial arithmetic on `[0, 1]` with rational coefficients (`num-rational`'s
//! `Ratio<i128>`): what the polynomial superelements integrate at build time, so that their
//! element matrices carry no quadrature error (see [`crate::technique::polynomial`]).

use num_rational::Ratio;

/// An exact rational number.
pub type Q = Ratio<i128>;

/// The rational `n / d`.
pub fn q(n: i128, d: i128) -> Q {
    Ratio::new(n, d)
}

/// `x` as the nearest `f64`.
pub fn to_f64(x: Q) -> f64 {
    // Numerators and denominators here are far below 2^53: the division rounds once.
    *x.numer() as f64 / *x.denom() as f64
}

/// A polynomial `Σ c[k] s^k` with exact rational coefficients.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct QPoly(pub Vec<Q>);

impl QPoly {
    /// The derivative d/ds.
    pub fn derivative(&self) -> QPoly {
        QPoly(
            self.0
                .iter()
                .enumerate()
                .skip(1)
                .map(|(k, c)| c * q(k as i128, 1))
                .collect(),
        )
    }

    /// The product.
    pub fn mul(&self, other: &QPoly) -> QPoly {
        if self.0.is_empty() || other.0.is_empty() {
            return QPoly(Vec::new());
        }
        let mut out = vec![q(0, 1); self.0.len() + other.0.len() - 1];
        for (i, a) in self.0.iter().enumerate() {
            for (j, b) in other.0.iter().enumerate() {
                out[i + j] += a * b;
            }
        }
        QPoly(out)
    }

    /// `s · self`.
    pub fn times_s(&self) -> QPoly {
        let mut c = vec![q(0, 1)];
        c.extend(self.0.iter().copied());
        QPoly(c)
    }

    /// `∫₀¹ self ds`, exactly.
    pub fn integral01(&self) -> Q {
        self.0
            .iter()
            .enumerate()
            .fold(q(0, 1), |acc, (k, c)| acc + c / q(k as i128 + 1, 1))
    }

    /// Value at a rational `s`, exactly.
    pub fn at(&self, s: Q) -> Q {
        self.0.iter().rev().fold(q(0, 1), |acc, c| acc * s + c)
    }

    /// Value at a real `s` (Horner, f64).
    pub fn eval(&self, s: f64) -> f64 {
        self.0.iter().rev().fold(0.0, |acc, &c| acc * s + to_f64(c))
    }
}

/// Solves `a x = b` exactly (Gauss–Jordan with the first non-zero pivot); `None` if `a` is
/// singular.
pub fn solve(a: &[Vec<Q>], b: &[Q]) -> Option<Vec<Q>> {
    let n = b.len();
    let mut m: Vec<Vec<Q>> = a
        .iter()
        .zip(b)
        .map(|(row, &r)| {
            let mut v = row.clone();
            v.push(r);
            v
        })
        .collect();
    for c in 0..n {
        let p = (c..n).find(|&r| m[r][c] != q(0, 1))?;
        m.swap(c, p);
        let d = m[c][c];
        for x in m[c].iter_mut() {
            *x /= d;
        }
        let pivot = m[c].clone();
        for (r, row) in m.iter_mut().enumerate() {
            if r != c && row[c] != q(0, 1) {
                let f = row[c];
                for (x, &y) in row.iter_mut().zip(&pivot) {
                    *x -= f * y;
                }
            }
        }
    }
    Some(m.into_iter().map(|row| row[n]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integral_of_monomials() {
        // ∫₀¹ s^k ds = 1/(k+1), and (1 + s)² = 1 + 2s + s² integrates to 7/3.
        let p = QPoly(vec![q(1, 1), q(1, 1)]);
        assert_eq!(p.mul(&p).integral01(), q(7, 3));
        assert_eq!(QPoly(vec![q(0, 1); 5]).times_s().integral01(), q(0, 1));
        assert_eq!(p.derivative(), QPoly(vec![q(1, 1)]));
    }

    #[test]
    fn solve_small_system() {
        // x + y = 3, x − y = 1 → x = 2, y = 1; a singular matrix gives None.
        let a = vec![vec![q(1, 1), q(1, 1)], vec![q(1, 1), q(-1, 1)]];
        assert_eq!(solve(&a, &[q(3, 1), q(1, 1)]), Some(vec![q(2, 1), q(1, 1)]));
        let s = vec![vec![q(1, 1), q(2, 1)], vec![q(2, 1), q(4, 1)]];
        assert_eq!(solve(&s, &[q(1, 1), q(1, 1)]), None);
    }
}
