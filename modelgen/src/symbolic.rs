//! Polynomials in the runtime parameters and in the cosines and sines of the configuration
//! angles: the common currency of the derivation, read by both the emitter and the evaluator.
//!
//! Kinetic energy is linear in masses and inertias and potential energy linear in stiffnesses,
//! so every entry of M, K, B, C is a short sum `coefficient × monomial`; the trigonometric
//! factors are kept reduced with `sin² = 1 − cos²`.

use std::cell::RefCell;
use std::cmp::Ordering;
use std::collections::btree_map::Entry;
use std::collections::BTreeMap;

use crate::ir::ParamId;

/// The flexible length of a link: not a parameter (a technique's structure depends on it),
/// kept as a factor so that the generated code names it (`LINK1_LENGTH`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct LinkLength {
    /// Index of the link.
    pub link: usize,
    /// The length in m, as its bits (so that the variable is `Eq` and `Ord`).
    bits: u64,
}

impl LinkLength {
    /// The flexible length `value` (m) of link `link`.
    pub fn new(link: usize, value: f64) -> Self {
        LinkLength {
            link,
            bits: value.to_bits(),
        }
    }

    /// The length, m.
    pub fn value(self) -> f64 {
        f64::from_bits(self.bits)
    }
}

/// A variable of a monomial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Var {
    /// A runtime parameter itself.
    Param(ParamId),
    /// The cosine of an angle parameter.
    Cos(ParamId),
    /// The sine of an angle parameter.
    Sin(ParamId),
    /// Two stiffness parameters in series: `a b / (a + b)` (gear and torquemeter).
    Series(ParamId, ParamId),
    /// The flexible length of a link, a constant.
    Length(LinkLength),
    /// The inverse of the flexible length of a link.
    PerLength(LinkLength),
}

/// A product of variables with positive integer powers, sorted by variable.
#[derive(Debug, Clone, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Monomial(pub Vec<(Var, u32)>);

impl Monomial {
    /// The empty product, 1.
    pub fn one() -> Self {
        Monomial(Vec::new())
    }

    fn mul(&self, other: &Monomial) -> Monomial {
        // Both factors are sorted by variable with positive powers: merge them.
        let (a, b) = (&self.0, &other.0);
        let mut out: Vec<(Var, u32)> = Vec::with_capacity(a.len() + b.len());
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            match a[i].0.cmp(&b[j].0) {
                Ordering::Less => {
                    out.push(a[i]);
                    i += 1;
                }
                Ordering::Greater => {
                    out.push(b[j]);
                    j += 1;
                }
                Ordering::Equal => {
                    out.push((a[i].0, a[i].1 + b[j].1));
                    i += 1;
                    j += 1;
                }
            }
        }
        out.extend_from_slice(&a[i..]);
        out.extend_from_slice(&b[j..]);
        // A length times its inverse is 1.
        let mut cancelled = false;
        for k in 0..out.len() {
            if let Var::Length(l) = out[k].0 {
                if let Some(q) = out.iter().position(|&(v, _)| v == Var::PerLength(l)) {
                    let common = out[k].1.min(out[q].1);
                    out[k].1 -= common;
                    out[q].1 -= common;
                    cancelled = true;
                }
            }
        }
        if cancelled {
            out.retain(|&(_, p)| p > 0);
        }
        Monomial(out)
    }

    /// Value of the variable `v` for parameter values `x`, with `cos` and `sin` (of each
    /// parameter, or computed here when `None`).
    pub fn var_value(v: Var, x: &[f64], trig: Option<&Trig>) -> f64 {
        match v {
            Var::Param(id) => x[id.0],
            Var::Cos(id) => trig.map_or_else(|| x[id.0].cos(), |t| t.cos[id.0]),
            Var::Sin(id) => trig.map_or_else(|| x[id.0].sin(), |t| t.sin[id.0]),
            Var::Series(a, b) => x[a.0] * x[b.0] / (x[a.0] + x[b.0]),
            Var::Length(l) => l.value(),
            Var::PerLength(l) => 1.0 / l.value(),
        }
    }

    /// Value of the monomial for parameter values `x` (angles in rad).
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.eval_with(x, None)
    }

    /// [`Monomial::eval`] with the trigonometric values of `trig` (the same numbers).
    pub fn eval_with(&self, x: &[f64], trig: Option<&Trig>) -> f64 {
        self.0
            .iter()
            .map(|&(v, p)| Self::var_value(v, x, trig).powi(p as i32))
            .product()
    }
}

/// The cosine and sine of every parameter value, computed once for many evaluations.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trig {
    /// `cos x[i]`.
    pub cos: Vec<f64>,
    /// `sin x[i]`.
    pub sin: Vec<f64>,
}

impl Trig {
    /// `cos` and `sin` of each of `x`.
    pub fn new(x: &[f64]) -> Self {
        Trig {
            cos: x.iter().map(|v| v.cos()).collect(),
            sin: x.iter().map(|v| v.sin()).collect(),
        }
    }
}

thread_local! {
    /// The values every variable takes while a [`NumericScope`] is alive on this thread.
    static NUMERIC: RefCell<Option<(Vec<f64>, Trig)>> = const { RefCell::new(None) };
}

/// While alive, every variable made on this thread ([`Poly::var`], and so [`Poly::param`],
/// [`rot_angle`], the link lengths) is the constant it takes at the parameter values given:
/// a derivation run inside the scope produces the same matrices as the symbolic one evaluated
/// at those values, with every entry a single constant term (no expansion into monomials), up
/// to the rounding of the order of operations. The previous scope, if any, is restored on drop.
#[derive(Debug)]
pub struct NumericScope {
    previous: Option<(Vec<f64>, Trig)>,
}

impl NumericScope {
    /// Substitutes the parameter values `x` (angles in rad) until the scope is dropped.
    pub fn new(x: &[f64]) -> Self {
        let values = (x.to_vec(), Trig::new(x));
        NumericScope {
            previous: NUMERIC.with(|n| n.replace(Some(values))),
        }
    }

    /// The value of `v` in the current scope, if one is alive.
    fn value(v: Var) -> Option<f64> {
        NUMERIC.with(|n| {
            n.borrow()
                .as_ref()
                .map(|(x, trig)| Monomial::var_value(v, x, Some(trig)))
        })
    }
}

impl Drop for NumericScope {
    fn drop(&mut self) {
        let previous = self.previous.take();
        NUMERIC.with(|n| *n.borrow_mut() = previous);
    }
}

/// A polynomial: monomials with real coefficients.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Poly(pub BTreeMap<Monomial, f64>);

impl Poly {
    /// The zero polynomial.
    pub fn zero() -> Self {
        Poly::default()
    }

    /// A constant.
    pub fn constant(c: f64) -> Self {
        let mut p = Poly::zero();
        if c != 0.0 {
            p.0.insert(Monomial::one(), c);
        }
        p
    }

    /// A single variable (its value, a constant, inside a [`NumericScope`]).
    pub fn var(v: Var) -> Self {
        if let Some(x) = NumericScope::value(v) {
            return Poly::constant(x);
        }
        Poly(BTreeMap::from([(Monomial(vec![(v, 1)]), 1.0)]))
    }

    /// A parameter.
    pub fn param(id: ParamId) -> Self {
        Poly::var(Var::Param(id))
    }

    /// The flexible length of a link.
    pub fn length(l: LinkLength) -> Self {
        Poly::var(Var::Length(l))
    }

    /// The inverse of the flexible length of a link.
    pub fn per_length(l: LinkLength) -> Self {
        Poly::var(Var::PerLength(l))
    }

    /// True if no term is left.
    pub fn is_zero(&self) -> bool {
        self.0.is_empty()
    }

    /// The polynomial's value if it is a constant (no variable in any term; `0` when empty),
    /// as every entry is inside a [`NumericScope`].
    pub fn as_constant(&self) -> Option<f64> {
        match self.0.len() {
            0 => Some(0.0),
            1 => self.0.get(&Monomial::one()).copied(),
            _ => None,
        }
    }

    /// `self + other`.
    pub fn add(&self, other: &Poly) -> Poly {
        let mut out = self.clone();
        out.add_assign(other);
        out
    }

    /// `self += other`.
    pub fn add_assign(&mut self, other: &Poly) {
        // Only the terms of `other` can cancel: touching just those keeps a sum of n
        // polynomials linear in their total size (no zero coefficient is ever stored).
        for (m, c) in &other.0 {
            self.add_plain(m, *c);
        }
    }

    /// Adds `c m` with no trigonometric reduction; a coefficient that cancels is removed.
    fn add_plain(&mut self, m: &Monomial, c: f64) {
        match self.0.get_mut(m) {
            Some(e) => {
                *e += c;
                if *e == 0.0 {
                    self.0.remove(m);
                }
            }
            None if c != 0.0 => {
                self.0.insert(m.clone(), c);
            }
            None => {}
        }
    }

    /// `self - other`.
    pub fn sub(&self, other: &Poly) -> Poly {
        self.add(&other.scale(-1.0))
    }

    /// `c · self`.
    pub fn scale(&self, c: f64) -> Poly {
        if c == 0.0 {
            return Poly::zero();
        }
        Poly(
            self.0
                .iter()
                .map(|(m, k)| (m.clone(), k * c))
                .filter(|(_, k)| *k != 0.0)
                .collect(),
        )
    }

    /// `self · other`, with `sin² θ` reduced to `1 − cos² θ`.
    pub fn mul(&self, other: &Poly) -> Poly {
        let mut out = Poly::zero();
        for (ma, ca) in &self.0 {
            for (mb, cb) in &other.0 {
                out.add_term(ma.mul(mb), ca * cb);
            }
        }
        out
    }

    fn add_term(&mut self, m: Monomial, c: f64) {
        // Reduce sin^p with p >= 2: sin^p = sin^(p-2) (1 - cos^2).
        let high_sine = m.0.iter().enumerate().find_map(|(pos, &(v, p))| match v {
            Var::Sin(id) if p >= 2 => Some((pos, id, p)),
            _ => None,
        });
        if let Some((pos, id, p)) = high_sine {
            let mut lower = m.0.clone();
            if p == 2 {
                lower.remove(pos);
            } else {
                lower[pos].1 = p - 2;
            }
            let lower = Monomial(lower);
            let cos2 = Monomial(vec![(Var::Cos(id), 2)]);
            self.add_term(lower.clone(), c);
            self.add_term(lower.mul(&cos2), -c);
            return;
        }
        // As `add_plain`, the monomial moved in rather than cloned.
        match self.0.entry(m) {
            Entry::Occupied(mut e) => {
                *e.get_mut() += c;
                if *e.get() == 0.0 {
                    e.remove();
                }
            }
            Entry::Vacant(e) => {
                if c != 0.0 {
                    e.insert(c);
                }
            }
        }
    }

    /// Drops the terms whose coefficient is below `rel` times the largest one: the round-off
    /// left when trigonometric terms cancel exactly in theory.
    pub fn prune(&mut self, rel: f64) {
        let max = self.0.values().fold(0.0f64, |a, c| a.max(c.abs()));
        self.0.retain(|_, c| c.abs() > rel * max);
    }

    /// Value for parameter values `x`.
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.eval_with(x, None)
    }

    /// [`Poly::eval`] with the trigonometric values of `trig` (the same numbers).
    pub fn eval_with(&self, x: &[f64], trig: Option<&Trig>) -> f64 {
        self.0
            .iter()
            .fold(0.0, |acc, (m, c)| acc + c * m.eval_with(x, trig))
    }

    /// The polynomial with the parameters for which `value` returns a number replaced by it
    /// (their powers folded into the coefficients, equal monomials merged).
    pub fn substitute(&self, value: impl Fn(ParamId) -> Option<f64>) -> Poly {
        let mut out = Poly::zero();
        for (m, c) in &self.0 {
            let mut coef = *c;
            let mut kept = Vec::new();
            for &(v, pow) in &m.0 {
                match v {
                    Var::Param(id) => match value(id) {
                        Some(x) => coef *= x.powi(pow as i32),
                        None => kept.push((v, pow)),
                    },
                    _ => kept.push((v, pow)),
                }
            }
            if coef != 0.0 {
                out.add_term(Monomial(kept), coef);
            }
        }
        out
    }

    /// Terms in a deterministic order.
    pub fn terms(&self) -> impl Iterator<Item = (&Monomial, f64)> {
        self.0.iter().map(|(m, c)| (m, *c))
    }
}

/// A planar vector of polynomials.
pub type Vec2 = [Poly; 2];

/// A planar rotation matrix of polynomials.
pub type Rot2 = [[Poly; 2]; 2];

/// Constant vector.
pub fn vec2(x: f64, y: f64) -> Vec2 {
    [Poly::constant(x), Poly::constant(y)]
}

/// Identity rotation.
pub fn rot_identity() -> Rot2 {
    [
        [Poly::constant(1.0), Poly::zero()],
        [Poly::zero(), Poly::constant(1.0)],
    ]
}

/// Rotation by the angle parameter `id`.
pub fn rot_angle(id: ParamId) -> Rot2 {
    let c = Poly::var(Var::Cos(id));
    let s = Poly::var(Var::Sin(id));
    [[c.clone(), s.scale(-1.0)], [s, c]]
}

/// `a · b` for rotations.
pub fn rot_mul(a: &Rot2, b: &Rot2) -> Rot2 {
    let e = |i: usize, j: usize| a[i][0].mul(&b[0][j]).add(&a[i][1].mul(&b[1][j]));
    [[e(0, 0), e(0, 1)], [e(1, 0), e(1, 1)]]
}

/// `r · v`.
pub fn rot_apply(r: &Rot2, v: &Vec2) -> Vec2 {
    [
        r[0][0].mul(&v[0]).add(&r[0][1].mul(&v[1])),
        r[1][0].mul(&v[0]).add(&r[1][1].mul(&v[1])),
    ]
}

/// `a + b`.
pub fn vadd(a: &Vec2, b: &Vec2) -> Vec2 {
    [a[0].add(&b[0]), a[1].add(&b[1])]
}

/// `a − b`.
pub fn vsub(a: &Vec2, b: &Vec2) -> Vec2 {
    [a[0].sub(&b[0]), a[1].sub(&b[1])]
}

/// `a · b` (dot product).
pub fn vdot(a: &Vec2, b: &Vec2) -> Poly {
    a[0].mul(&b[0]).add(&a[1].mul(&b[1]))
}

/// A dense matrix of polynomials, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct PolyMatrix {
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    /// Entries, row-major.
    pub data: Vec<Poly>,
}

impl PolyMatrix {
    /// All zeros.
    pub fn zeros(rows: usize, cols: usize) -> Self {
        PolyMatrix {
            rows,
            cols,
            data: vec![Poly::zero(); rows * cols],
        }
    }

    /// Entry `(i, j)`.
    pub fn get(&self, i: usize, j: usize) -> &Poly {
        &self.data[i * self.cols + j]
    }

    /// Mutable entry `(i, j)`.
    pub fn get_mut(&mut self, i: usize, j: usize) -> &mut Poly {
        &mut self.data[i * self.cols + j]
    }

    /// Adds `p` to entry `(i, j)`.
    pub fn add_to(&mut self, i: usize, j: usize, p: &Poly) {
        self.get_mut(i, j).add_assign(p);
    }

    /// True if the matrix equals its transpose term by term.
    pub fn is_symmetric(&self) -> bool {
        self.rows == self.cols
            && (0..self.rows).all(|i| (0..i).all(|j| self.get(i, j) == self.get(j, i)))
    }

    /// Every entry substituted (see [`Poly::substitute`]).
    pub fn substitute(&self, value: impl Fn(ParamId) -> Option<f64> + Copy) -> PolyMatrix {
        PolyMatrix {
            rows: self.rows,
            cols: self.cols,
            data: self.data.iter().map(|p| p.substitute(value)).collect(),
        }
    }

    /// Prunes every entry (see [`Poly::prune`]).
    pub fn prune(&mut self, rel: f64) {
        for p in &mut self.data {
            p.prune(rel);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_norm_is_exactly_one() {
        // |R v|² must reduce to |v|² with no trigonometric term left.
        let id = ParamId(0);
        let r = rot_mul(&rot_angle(id), &rot_identity());
        let v = rot_apply(&r, &vec2(0.3, -1.7));
        let mut n = vdot(&v, &v);
        n.prune(1e-12);
        assert_eq!(n.0.len(), 1, "{n:?}");
        assert!((n.eval(&[0.7]) - (0.09 + 2.89)).abs() < 1e-14);
    }

    #[test]
    fn substitution_folds_powers_and_merges_terms() {
        // (1 + a x)² with x = 2 substituted: 1 + 4a + 4a², by hand.
        let (a, x) = (ParamId(0), ParamId(1));
        let t = Poly::constant(1.0).add(&Poly::param(a).mul(&Poly::param(x)));
        let folded = t.mul(&t).substitute(|id| (id == x).then_some(2.0));
        let expected = Poly::constant(1.0)
            .add(&Poly::param(a).scale(4.0))
            .add(&Poly::param(a).mul(&Poly::param(a)).scale(4.0));
        assert_eq!(folded, expected);
    }

    #[test]
    fn a_length_times_its_inverse_is_one() {
        // L² · (EI / L) = EI L, by hand; the other link's length stays.
        let (l1, l2) = (LinkLength::new(0, 1.39), LinkLength::new(1, 0.7));
        let ei = Poly::param(ParamId(0));
        let l1sq = Poly::length(l1).mul(&Poly::length(l1));
        let got = l1sq
            .mul(&ei.mul(&Poly::per_length(l1)))
            .mul(&Poly::length(l2));
        let want = ei.mul(&Poly::length(l1)).mul(&Poly::length(l2));
        assert_eq!(got, want);
        assert!((got.eval(&[2.0]) - 2.0 * 1.39 * 0.7).abs() < 1e-15);
        let one = Poly::length(l2).mul(&Poly::per_length(l2));
        assert_eq!(one, Poly::constant(1.0));
    }

    #[test]
    fn eval_matches_direct_formula() {
        let a = ParamId(0);
        let m = ParamId(1);
        let p = Poly::param(m)
            .mul(&Poly::var(Var::Cos(a)))
            .add(&Poly::constant(2.0));
        let x = [0.4, 3.0];
        assert!((p.eval(&x) - (3.0 * 0.4f64.cos() + 2.0)).abs() < 1e-15);
    }
}
