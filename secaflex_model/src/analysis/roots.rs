//! Root sets: the values of `s²` at which a determinant vanishes, and their `±s` roots as the
//! paper quotes them (`±x j` imaginary pair, `±x` real pair, `±a ± b j` complex quadruple).

use nalgebra::allocator::Allocator;
use nalgebra::{Complex, DefaultAllocator, Dim, OVector};

/// Tolerances of the analysis (relative unless said otherwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// An `s²` whose modulus is below `origin × scale` is a root at the origin (a rigid mode,
    /// left out of the root lists). `scale` is the largest |s²| of the problem.
    pub origin: f64,
    /// An `s²` whose imaginary part is below `real × |s²|` is real.
    pub real: f64,
    /// A reduced mass matrix whose smallest LU pivot is below `singular ×` its largest is
    /// singular (used by the condensed fixed-size zero solver).
    pub singular: f64,
    /// In the shift-and-invert zero solver, an `s²` below `origin_shifted × |σ|` is at the
    /// origin (its round-off is ~eps·|σ| there, whatever the spread of the other zeros).
    pub origin_shifted: f64,
    /// In the shift-and-invert zero solver, a `ν = 1/(s² − σ)` below `infinite ×` the largest
    /// |ν| is a zero at infinity (relative degree above 2).
    pub infinite: f64,
    /// Convergence threshold of the eigenvalue iterations.
    pub eps: f64,
    /// Iteration cap of the eigenvalue iterations (they never hang).
    pub max_iter: usize,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            origin: 1e-12,
            real: 1e-9,
            singular: 1e-11,
            origin_shifted: 1e-9,
            infinite: 1e-12,
            eps: f64::EPSILON,
            max_iter: 10_000,
        }
    }
}

/// The finite, non-zero values of `s²` of a root set (each gives the pair `±√(s²)`), with the
/// counts of the roots left out.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// Values of `s²`, the first `len` are meaningful, sorted by modulus.
    pub s2: OVector<Complex<f64>, D>,
    /// Number of meaningful values.
    pub len: usize,
    /// Number of `s²` values at the origin (each a double root `s = 0`).
    pub at_origin: usize,
    /// Number of `s²` values at infinity (the relative degree above 2, in pairs).
    pub at_infinity: usize,
}

impl<D: Dim> Spectrum<D>
where
    DefaultAllocator: Allocator<D>,
{
    /// Builds a spectrum from raw `s²` values (at most `dim` of them), classifying them;
    /// values below `tol.origin ×` the largest |s²| are at the origin.
    pub fn from_raw(
        dim: D,
        raw: impl Iterator<Item = Complex<f64>> + Clone,
        at_infinity: usize,
        tol: &Tolerances,
    ) -> Self {
        let scale = raw.clone().fold(0.0f64, |a, v| a.max(modulus(v)));
        Self::from_raw_with_origin(dim, raw, at_infinity, tol.origin * scale.max(1.0), tol)
    }

    /// Builds a spectrum from raw `s²` values, those of modulus at most `origin` being at the
    /// origin.
    pub fn from_raw_with_origin(
        dim: D,
        raw: impl Iterator<Item = Complex<f64>>,
        at_infinity: usize,
        origin: f64,
        tol: &Tolerances,
    ) -> Self {
        let mut s2 = OVector::<Complex<f64>, D>::from_element_generic(
            dim,
            nalgebra::U1,
            Complex::new(0.0, 0.0),
        );
        let mut n = 0;
        for v in raw {
            if n < s2.len() {
                s2[n] = v;
                n += 1;
            }
        }
        // Moduli, computed once (on the stack for up to 64 values).
        let mut small = [0.0f64; 64];
        let mut big = Vec::new();
        let moduli: &mut [f64] = if n <= small.len() {
            &mut small[..n]
        } else {
            big.resize(n, 0.0);
            &mut big
        };
        for (r, v) in moduli.iter_mut().zip(s2.iter()) {
            *r = modulus(*v);
        }
        let mut len = 0;
        let mut at_origin = 0;
        for i in 0..n {
            let (v, r) = (s2[i], moduli[i]);
            if r <= origin || !v.re.is_finite() {
                if v.re.is_finite() {
                    at_origin += 1;
                }
                continue;
            }
            let (v, r) = if v.im.abs() <= tol.real * r {
                (Complex::new(v.re, 0.0), v.re.abs())
            } else {
                (v, r)
            };
            s2[len] = v;
            moduli[len] = r;
            len += 1;
        }
        for v in s2.iter_mut().skip(len) {
            *v = Complex::new(0.0, 0.0);
        }
        sort_keyed(&mut s2.as_mut_slice()[..len], &mut moduli[..len]);
        Spectrum {
            s2,
            len,
            at_origin,
            at_infinity,
        }
    }

    /// A spectrum from raw `s²` values with the number at the origin known: the `at_origin`
    /// smallest in modulus (non-finite values are left out, uncounted). `Err((largest,
    /// next))`, the largest modulus among them and the smallest of the others, when the
    /// former exceeds `separation ×` the latter (they cannot be told apart).
    pub fn from_raw_counted(
        dim: D,
        raw: impl Iterator<Item = Complex<f64>>,
        at_origin: usize,
        at_infinity: usize,
        separation: f64,
        tol: &Tolerances,
    ) -> Result<Self, (f64, f64)> {
        // Nothing at the origin by threshold: every finite value, sorted by modulus.
        let mut s = Self::from_raw_with_origin(dim, raw, at_infinity, -1.0, tol);
        let k = at_origin.min(s.len);
        if k == 0 {
            return Ok(s);
        }
        let largest = modulus(s.s2[k - 1]);
        if k < s.len {
            let next = modulus(s.s2[k]);
            if largest > separation * next {
                return Err((largest, next));
            }
        }
        for i in k..s.len {
            s.s2[i - k] = s.s2[i];
        }
        for i in s.len - k..s.len {
            s.s2[i] = Complex::new(0.0, 0.0);
        }
        s.len -= k;
        s.at_origin = k;
        Ok(s)
    }

    /// A spectrum of `zeros` values at the origin (their number known from the structure)
    /// followed by the real values `sorted`, already in ascending modulus, none of which is at
    /// the origin (no threshold: a low root is never taken for a rigid one, whatever the
    /// spread of the others); non-finite values are left out.
    pub fn from_sorted_real(dim: D, zeros: usize, sorted: &[f64], _tol: &Tolerances) -> Self {
        let mut s2 = OVector::<Complex<f64>, D>::from_element_generic(
            dim,
            nalgebra::U1,
            Complex::new(0.0, 0.0),
        );
        let n = (zeros + sorted.len()).min(s2.len());
        let vals = &sorted[..n - zeros.min(n)];
        let mut len = 0;
        for &v in vals {
            if v.is_finite() {
                s2[len] = Complex::new(v, 0.0);
                len += 1;
            }
        }
        Spectrum {
            s2,
            len,
            at_origin: zeros.min(n),
            at_infinity: 0,
        }
    }

    /// The meaningful `s²` values.
    pub fn values(&self) -> &[Complex<f64>] {
        &self.s2.as_slice()[..self.len]
    }

    /// Every root `s` (both members of each ± pair), sorted by modulus then by (re, im).
    pub fn roots(&self) -> Vec<Complex<f64>> {
        self.roots_and_quoted().0
    }

    /// The roots as the paper quotes them: one entry per ± pair, e.g. `±8.47j`, `±14.21`,
    /// `±3.1±2.0j` (one entry per conjugate pair of `s²`), sorted by modulus.
    pub fn quoted(&self) -> Vec<Quoted> {
        self.roots_and_quoted().1
    }

    /// [`Spectrum::roots`] and [`Spectrum::quoted`] together, each `√(s²)` computed once. The
    /// values are sorted by modulus already, so the roots come out in order (each ± pair
    /// written in (re, im) order) unless two neighbouring pairs tie or swap by round-off,
    /// which one comparison per pair detects and a sort then settles.
    pub fn roots_and_quoted(&self) -> (Vec<Complex<f64>>, Vec<Quoted>) {
        let vals = self.values();
        let n = vals.len();
        let mut roots = Vec::with_capacity(2 * n);
        let mut quoted = Vec::with_capacity(n);
        // Which values were paired already (on the stack for up to 32 values).
        let mut small = [false; 32];
        let mut big = Vec::new();
        let used: &mut [bool] = if n <= small.len() {
            &mut small[..n]
        } else {
            big.resize(n, false);
            &mut big
        };
        let (mut sorted, mut previous) = (true, f64::NEG_INFINITY);
        for (i, v) in vals.iter().enumerate() {
            let r = sqrt_s2(*v);
            // `+ 0.0` turns the −0.0 of a negated zero component into 0.0.
            let neg = Complex::new(-r.re + 0.0, -r.im + 0.0);
            // Both members have the same modulus (the same squares): the pair in (re, im)
            // order, the pairs in strictly ascending modulus or sorted below.
            let key = modulus(r);
            sorted &= previous < key;
            previous = key;
            let lower = neg
                .re
                .total_cmp(&r.re)
                .then_with(|| neg.im.total_cmp(&r.im))
                .is_lt();
            let (a, b) = if lower { (neg, r) } else { (r, neg) };
            roots.push(a);
            roots.push(b);
            if used[i] {
                continue;
            }
            used[i] = true;
            let q = if v.im == 0.0 && v.re < 0.0 {
                Quoted::Imaginary(r.im.abs())
            } else if v.im == 0.0 {
                Quoted::Real(r.re.abs())
            } else {
                // Its conjugate is the partner of the quadruple.
                if let Some(j) = (i + 1..n)
                    .find(|&j| !used[j] && modulus(vals[j] - v.conj()) <= 1e-6 * modulus(*v))
                {
                    used[j] = true;
                }
                Quoted::Complex(r.re.abs(), r.im.abs())
            };
            quoted.push(q);
        }
        if !sorted {
            sort_by_modulus(&mut roots);
        }
        (roots, quoted)
    }
}

/// Sorts by modulus, then by real and imaginary part; each modulus computed once.
fn sort_by_modulus(v: &mut [Complex<f64>]) {
    let mut small = [0.0f64; 64];
    let mut big = Vec::new();
    let keys: &mut [f64] = if v.len() <= small.len() {
        &mut small[..v.len()]
    } else {
        big.resize(v.len(), 0.0);
        &mut big
    };
    for (k, x) in keys.iter_mut().zip(v.iter()) {
        *k = modulus(*x);
    }
    sort_keyed(v, keys);
}

/// A root as the paper writes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quoted {
    /// `±x j`.
    Imaginary(f64),
    /// `±x`.
    Real(f64),
    /// `±a ± b j` (four roots).
    Complex(f64, f64),
}

impl Quoted {
    /// Modulus of the roots, rad/s.
    pub fn modulus(self) -> f64 {
        match self {
            Quoted::Imaginary(x) | Quoted::Real(x) => x,
            Quoted::Complex(a, b) => a.hypot(b),
        }
    }

    /// `imaginary`, `real` or `complex`.
    pub fn kind(self) -> &'static str {
        match self {
            Quoted::Imaginary(_) => "imaginary",
            Quoted::Real(_) => "real",
            Quoted::Complex(..) => "complex",
        }
    }
}

impl std::fmt::Display for Quoted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Quoted::Imaginary(x) => write!(f, "±{x:.2}j"),
            Quoted::Real(x) => write!(f, "±{x:.2}"),
            Quoted::Complex(a, b) => write!(f, "±{a:.2}±{b:.2}j"),
        }
    }
}

/// The root `s` of `s²` with non-negative real part (non-negative imaginary part when real
/// part is zero), computed so that a negative real `s²` gives an exactly imaginary root.
pub fn sqrt_s2(v: Complex<f64>) -> Complex<f64> {
    if v.im == 0.0 {
        if v.re < 0.0 {
            Complex::new(0.0, (-v.re).sqrt())
        } else {
            Complex::new(v.re.sqrt(), 0.0)
        }
    } else {
        let r = v.sqrt();
        if r.re < 0.0 {
            -r
        } else {
            r
        }
    }
}

/// `|v|`: `√(re² + im²)`, falling back to `hypot` where the squares would overflow or
/// underflow.
fn modulus(v: Complex<f64>) -> f64 {
    let n2 = v.re * v.re + v.im * v.im;
    if n2.is_finite() && n2 > 1e-290 {
        n2.sqrt()
    } else {
        v.norm()
    }
}

/// Insertion sort of `v` by `(keys, re, im)` (`keys[i]` the modulus of `v[i]`), moving the keys
/// along; for the short lists of a spectrum.
fn sort_keyed(v: &mut [Complex<f64>], keys: &mut [f64]) {
    let before = |ka: f64, a: &Complex<f64>, kb: f64, b: &Complex<f64>| {
        ka.total_cmp(&kb)
            .then_with(|| a.re.total_cmp(&b.re))
            .then_with(|| a.im.total_cmp(&b.im))
            .is_lt()
    };
    for i in 1..v.len().min(keys.len()) {
        let (ki, xi) = (keys[i], v[i]);
        let mut j = i;
        while j > 0 && before(ki, &xi, keys[j - 1], &v[j - 1]) {
            keys[j] = keys[j - 1];
            v[j] = v[j - 1];
            j -= 1;
        }
        keys[j] = ki;
        v[j] = xi;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Const;

    #[test]
    fn classification() {
        let tol = Tolerances::default();
        let raw = [
            Complex::new(-4.0, 0.0),
            Complex::new(1e-14, 0.0),
            Complex::new(9.0, 1e-13),
            Complex::new(3.0, 4.0),
            Complex::new(3.0, -4.0),
        ];
        let s = Spectrum::from_raw(Const::<6>, raw.into_iter(), 1, &tol);
        assert_eq!((s.len, s.at_origin, s.at_infinity), (4, 1, 1));
        let q = s.quoted();
        // Sorted by modulus: 2 < √5 (the quadruple ±2±1j) < 3.
        assert_eq!(q[0], Quoted::Imaginary(2.0));
        assert!(
            matches!(q[1], Quoted::Complex(a, b) if (a - 2.0).abs() < 1e-12 && (b - 1.0).abs() < 1e-12)
        );
        assert_eq!(q[2], Quoted::Real(3.0));
        assert_eq!(q.len(), 3);
        assert_eq!(s.roots().len(), 8);
    }

    #[test]
    fn roots_in_the_order_of_a_full_sort() {
        // Independent reference: every ± root pushed unordered and sorted by the documented
        // key (modulus, then re, then im) with the standard library's sort.
        let reference = |s: &Spectrum<Const<12>>| {
            let mut all: Vec<Complex<f64>> = Vec::new();
            for v in s.values() {
                let r = sqrt_s2(*v);
                all.push(Complex::new(-r.re + 0.0, -r.im + 0.0));
                all.push(r);
            }
            all.sort_by(|a, b| {
                modulus(*a)
                    .total_cmp(&modulus(*b))
                    .then(a.re.total_cmp(&b.re))
                    .then(a.im.total_cmp(&b.im))
            });
            all
        };
        let tol = Tolerances::default();
        // Imaginary, real and complex values, equal moduli of different kinds, conjugates,
        // and neighbours whose roots' moduli round to ties.
        let x = 2.0f64.sqrt();
        let raw = [
            Complex::new(-4.0, 0.0),
            Complex::new(4.0, 0.0),
            Complex::new(0.0, 4.0),
            Complex::new(0.0, -4.0),
            Complex::new(-x * x, 0.0),
            Complex::new(-2.0, 0.0),
            Complex::new(3.0, 4.0),
            Complex::new(3.0, -4.0),
            Complex::new(-5.0, 0.0),
            Complex::new(-1e6, 0.0),
            Complex::new(-1e6 * (1.0 + f64::EPSILON), 0.0),
            Complex::new(7.0, 0.0),
        ];
        let s = Spectrum::from_raw(Const::<12>, raw.into_iter(), 0, &tol);
        assert_eq!(s.len, 12);
        let (roots, quoted) = s.roots_and_quoted();
        assert_eq!(roots, reference(&s));
        // One quoted entry per value, a conjugate pair of s² counting once.
        assert_eq!(quoted.len(), 10);
        assert!(quoted
            .windows(2)
            .all(|w| w[0].modulus() <= w[1].modulus() * (1.0 + 1e-15)));
    }
}
