//! Real polynomials and exact root isolation by Sturm sequences.
//!
//! Coefficients are f64 (ascending powers), and every f64 is an exact rational:
//! the Sturm sequence is computed in exact rational arithmetic, so "no root in
//! [a, b]" is a proof about the polynomial with exactly these coefficients, not
//! a floating-point opinion. Roots are then refined by exact bisection to f64
//! precision.

use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};

/// Polynomial with f64 coefficients, `c[k]` multiplying `x^k`.
#[derive(Clone, Debug, PartialEq)]
pub struct Poly(pub Vec<f64>);

impl Poly {
    /// The constant `c`.
    pub fn constant(c: f64) -> Poly {
        Poly(vec![c])
    }

    /// Value at x (Horner).
    pub fn eval(&self, x: f64) -> f64 {
        self.0.iter().rev().fold(0.0, |acc, &c| acc * x + c)
    }

    /// The derivative.
    pub fn derivative(&self) -> Poly {
        Poly(self.0.iter().enumerate().skip(1).map(|(k, &c)| k as f64 * c).collect())
    }

    /// Product.
    pub fn mul(&self, other: &Poly) -> Poly {
        if self.0.is_empty() || other.0.is_empty() {
            return Poly(vec![]);
        }
        let mut c = vec![0.0; self.0.len() + other.0.len() - 1];
        for (i, a) in self.0.iter().enumerate() {
            for (j, b) in other.0.iter().enumerate() {
                c[i + j] += a * b;
            }
        }
        Poly(c)
    }

    /// self + f · other.
    pub fn add_scaled(&self, f: f64, other: &Poly) -> Poly {
        let n = self.0.len().max(other.0.len());
        Poly(
            (0..n)
                .map(|k| self.0.get(k).copied().unwrap_or(0.0) + f * other.0.get(k).copied().unwrap_or(0.0))
                .collect(),
        )
    }

    /// Minimum of the polynomial over [lo, hi] and where: at an end or at a real root
    /// of the derivative (isolated exactly).
    pub fn min_on(&self, lo: f64, hi: f64) -> (f64, f64) {
        let mut best = (self.eval(lo), lo);
        for x in std::iter::once(hi).chain(real_roots(&self.derivative().0, lo, hi)) {
            let v = self.eval(x);
            if v < best.0 {
                best = (v, x);
            }
        }
        best
    }
}

fn rational(x: f64) -> BigRational {
    BigRational::from_float(x).unwrap_or_else(BigRational::zero)
}

fn trim(mut p: Vec<BigRational>) -> Vec<BigRational> {
    while p.last().is_some_and(|c| c.is_zero()) {
        p.pop();
    }
    p
}

fn eval_exact(p: &[BigRational], x: &BigRational) -> BigRational {
    p.iter().rev().fold(BigRational::zero(), |acc, c| acc * x + c)
}

fn derivative_exact(p: &[BigRational]) -> Vec<BigRational> {
    trim(
        p.iter()
            .enumerate()
            .skip(1)
            .map(|(k, c)| c * BigRational::from_integer(BigInt::from(k)))
            .collect(),
    )
}

/// Remainder of a / b (b non-zero).
fn remainder(a: &[BigRational], b: &[BigRational]) -> Vec<BigRational> {
    let mut r = a.to_vec();
    let lead = b.last().expect("non-zero divisor").clone();
    while r.len() >= b.len() && !r.is_empty() {
        let shift = r.len() - b.len();
        let f = r.last().expect("non-empty").clone() / &lead;
        for (k, c) in b.iter().enumerate() {
            r[shift + k] -= &f * c;
        }
        r.pop();
        r = trim(r);
    }
    r
}

/// Sturm sequence of an exact polynomial.
struct Sturm {
    chain: Vec<Vec<BigRational>>,
}

impl Sturm {
    fn new(p: Vec<BigRational>) -> Sturm {
        let p = trim(p);
        let mut chain = vec![p.clone()];
        let d = derivative_exact(&p);
        if !d.is_empty() {
            chain.push(d);
            loop {
                let n = chain.len();
                let r = remainder(&chain[n - 2], &chain[n - 1]);
                if r.is_empty() {
                    break;
                }
                // −r scaled by 1/|lead|: a positive factor keeps the signs (and so
                // the Sturm property) and keeps the rationals small.
                let lead = r.last().expect("non-empty").abs();
                chain.push(r.into_iter().map(|c| -c / &lead).collect());
            }
        }
        Sturm { chain }
    }

    fn sign_changes(&self, x: &BigRational) -> usize {
        let mut last = 0i8;
        let mut changes = 0;
        for p in &self.chain {
            let v = eval_exact(p, x);
            let s = if v.is_positive() {
                1
            } else if v.is_negative() {
                -1
            } else {
                0
            };
            if s != 0 {
                if last != 0 && s != last {
                    changes += 1;
                }
                last = s;
            }
        }
        changes
    }

    /// Distinct real roots in (a, b].
    fn count(&self, a: &BigRational, b: &BigRational) -> usize {
        self.sign_changes(a).saturating_sub(self.sign_changes(b))
    }
}

/// Number of distinct real roots in the closed interval [lo, hi], exactly, of the
/// polynomial with exactly the coefficients `coeffs`. The zero polynomial has no
/// isolated roots and counts as `usize::MAX`.
pub fn root_count(coeffs: &[f64], lo: f64, hi: f64) -> usize {
    let p = trim(coeffs.iter().map(|&c| rational(c)).collect());
    if p.is_empty() {
        return usize::MAX;
    }
    let (a, b) = (rational(lo), rational(hi));
    let sturm = Sturm::new(p.clone());
    let at_lo = usize::from(eval_exact(&p, &a).is_zero());
    sturm.count(&a, &b) + at_lo
}

/// The distinct real roots in [lo, hi] of the polynomial with exactly these
/// coefficients, increasing, each to within one f64 ulp or so.
pub fn real_roots(coeffs: &[f64], lo: f64, hi: f64) -> Vec<f64> {
    let p = trim(coeffs.iter().map(|&c| rational(c)).collect());
    if p.len() < 2 || !(lo <= hi) {
        return vec![];
    }
    let sturm = Sturm::new(p.clone());
    let (a, b) = (rational(lo), rational(hi));
    let mut roots = Vec::new();
    if eval_exact(&p, &a).is_zero() {
        roots.push(lo);
    }
    let mut stack = vec![(a, b)];
    while let Some((a, b)) = stack.pop() {
        let n = sturm.count(&a, &b);
        if n == 0 {
            continue;
        }
        let width = (&b - &a).to_f64().unwrap_or(0.0);
        let scale = a.to_f64().unwrap_or(0.0).abs().max(b.to_f64().unwrap_or(0.0).abs()).max(1e-300);
        if width <= 4.0 * f64::EPSILON * scale {
            // Converged: report the interval's upper end (the roots are in (a, b]).
            roots.push(b.to_f64().unwrap_or(f64::NAN));
            continue;
        }
        if n == 1 {
            // One simple root with a sign change: finish in f64 (exact endpoints' signs).
            let (fa, fb) = (eval_exact(&p, &a), eval_exact(&p, &b));
            if (fa.is_positive() && fb.is_negative()) || (fa.is_negative() && fb.is_positive()) {
                let (mut x, mut y) = (a.to_f64().unwrap_or(lo), b.to_f64().unwrap_or(hi));
                let negative_at_x = fa.is_negative();
                for _ in 0..200 {
                    let m = 0.5 * (x + y);
                    if m <= x || m >= y {
                        break;
                    }
                    let v = eval_exact(&p, &rational(m));
                    if v.is_zero() {
                        y = m;
                        break;
                    }
                    if v.is_negative() == negative_at_x {
                        x = m;
                    } else {
                        y = m;
                    }
                }
                roots.push(y);
                continue;
            }
        }
        let two = BigRational::one() + BigRational::one();
        let m = (&a + &b) / two;
        // Keep the stack ordered so roots come out increasing.
        stack.push((m.clone(), b));
        stack.push((a, m));
    }
    roots.sort_by(f64::total_cmp);
    roots.dedup();
    roots
}

/// An exact polynomial (ascending coefficients).
pub type ExactPoly = Vec<BigRational>;

/// The f64 coefficients as an exact polynomial.
pub fn exact(coeffs: &[f64]) -> ExactPoly {
    trim(coeffs.iter().map(|&c| rational(c)).collect())
}

/// Exact product.
pub fn exact_mul(a: &[BigRational], b: &[BigRational]) -> ExactPoly {
    if a.is_empty() || b.is_empty() {
        return vec![];
    }
    let mut c = vec![BigRational::zero(); a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            c[i + j] += x * y;
        }
    }
    trim(c)
}

/// Exact a + f · b for f = ±1.
pub fn exact_add(a: &[BigRational], b: &[BigRational], negate: bool) -> ExactPoly {
    let n = a.len().max(b.len());
    trim(
        (0..n)
            .map(|k| {
                let x = a.get(k).cloned().unwrap_or_else(BigRational::zero);
                let y = b.get(k).cloned().unwrap_or_else(BigRational::zero);
                if negate {
                    x - y
                } else {
                    x + y
                }
            })
            .collect(),
    )
}

/// Rounds an exact polynomial's coefficients to f64.
pub fn rounded(p: &[BigRational]) -> Poly {
    Poly(p.iter().map(|c| c.to_f64().unwrap_or(f64::NAN)).collect())
}

/// Determinant of a D × D matrix of exact polynomials (D ≤ 3, cofactor expansion).
pub fn exact_det(m: &[Vec<ExactPoly>]) -> ExactPoly {
    match m.len() {
        0 => vec![BigRational::one()],
        1 => m[0][0].clone(),
        2 => exact_add(&exact_mul(&m[0][0], &m[1][1]), &exact_mul(&m[0][1], &m[1][0]), true),
        _ => {
            let mut acc: ExactPoly = vec![];
            for j in 0..m.len() {
                let minor: Vec<Vec<ExactPoly>> = m[1..]
                    .iter()
                    .map(|row| row.iter().enumerate().filter(|&(c, _)| c != j).map(|(_, e)| e.clone()).collect())
                    .collect();
                let term = exact_mul(&m[0][j], &exact_det(&minor));
                acc = exact_add(&acc, &term, j % 2 == 1);
            }
            acc
        }
    }
}

/// Sum of all entries of the adjugate of a D × D matrix of exact polynomials
/// (1ᵀ adj(M) 1, the matrix determinant lemma's term for a rank-one all-ones update).
pub fn exact_adjugate_sum(m: &[Vec<ExactPoly>]) -> ExactPoly {
    let d = m.len();
    if d == 1 {
        return vec![BigRational::one()];
    }
    let mut acc: ExactPoly = vec![];
    for i in 0..d {
        for j in 0..d {
            let minor: Vec<Vec<ExactPoly>> = (0..d)
                .filter(|&r| r != i)
                .map(|r| (0..d).filter(|&c| c != j).map(|c| m[r][c].clone()).collect())
                .collect();
            acc = exact_add(&acc, &exact_det(&minor), (i + j) % 2 == 1);
        }
    }
    acc
}

/// Number of distinct real roots of an exact polynomial in [lo, hi]
/// (`usize::MAX` for the zero polynomial).
pub fn exact_root_count(p: &[BigRational], lo: f64, hi: f64) -> usize {
    let p = trim(p.to_vec());
    if p.is_empty() {
        return usize::MAX;
    }
    let (a, b) = (rational(lo), rational(hi));
    let sturm = Sturm::new(p.clone());
    sturm.count(&a, &b) + usize::from(eval_exact(&p, &a).is_zero())
}

/// Real roots in [lo, hi] of a low-degree f64 polynomial, fast (no exact
/// arithmetic): the derivative's roots split [lo, hi] into monotone pieces, each
/// searched by bisection. A root of even multiplicity may be missed; minimisation
/// only needs the sign changes of the derivative, which are found.
pub fn fast_roots(p: &Poly, lo: f64, hi: f64) -> Vec<f64> {
    let mut c = p.0.clone();
    while c.last().is_some_and(|&x| x == 0.0) {
        c.pop();
    }
    match c.len() {
        0 | 1 => vec![],
        2 => {
            let x = -c[0] / c[1];
            if x >= lo && x <= hi {
                vec![x]
            } else {
                vec![]
            }
        }
        _ => {
            let poly = Poly(c);
            let mut cuts = vec![lo];
            cuts.extend(fast_roots(&poly.derivative(), lo, hi));
            cuts.push(hi);
            let mut roots = Vec::new();
            for w in cuts.windows(2) {
                let (mut a, mut b) = (w[0], w[1]);
                let (fa, fb) = (poly.eval(a), poly.eval(b));
                if fa == 0.0 {
                    roots.push(a);
                    continue;
                }
                if fa.signum() == fb.signum() {
                    continue;
                }
                for _ in 0..200 {
                    let m = 0.5 * (a + b);
                    if m <= a || m >= b {
                        break;
                    }
                    if poly.eval(m).signum() == fa.signum() {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                roots.push(0.5 * (a + b));
            }
            if poly.eval(hi) == 0.0 {
                roots.push(hi);
            }
            roots.sort_by(f64::total_cmp);
            roots.dedup();
            roots
        }
    }
}

/// Minimum over [lo, hi] of a low-degree polynomial and where, by [`fast_roots`].
pub fn fast_min_on(p: &Poly, lo: f64, hi: f64) -> (f64, f64) {
    let mut best = (p.eval(lo), lo);
    for x in std::iter::once(hi).chain(fast_roots(&p.derivative(), lo, hi)) {
        let v = p.eval(x);
        if v < best.0 {
            best = (v, x);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_isolates_known_roots() {
        // (x − 0.25)(x − 0.5)²(x − 2) = roots 0.25, 0.5 (double), 2.
        let p = Poly(vec![-0.25, 1.0])
            .mul(&Poly(vec![-0.5, 1.0]))
            .mul(&Poly(vec![-0.5, 1.0]))
            .mul(&Poly(vec![-2.0, 1.0]));
        assert_eq!(root_count(&p.0, 0.0, 1.0), 2, "0.25 and the double root 0.5");
        assert_eq!(root_count(&p.0, 0.0, 3.0), 3, "and 2");
        assert_eq!(root_count(&p.0, 0.6, 1.9), 0, "none between");
        let r = real_roots(&p.0, 0.0, 3.0);
        assert_eq!(r.len(), 3, "{r:?}");
        for (x, want) in r.iter().zip([0.25, 0.5, 2.0]) {
            assert!((x - want).abs() < 1e-14, "{x} vs {want}");
        }
    }

    #[test]
    fn a_near_double_root_is_not_lost() {
        // (x − 1/4)² ∓ 2^-56, exactly representable: two roots 2^-28 apart, or none.
        let d = 2f64.powi(-56);
        let two = Poly(vec![0.0625 - d, -0.5, 1.0]);
        assert_eq!(root_count(&two.0, 0.0, 1.0), 2, "two close roots");
        let r = real_roots(&two.0, 0.0, 1.0);
        assert!(r.len() == 2 && (r[1] - r[0] - 2.0 * 2f64.powi(-28)).abs() < 1e-15, "{r:?}");
        let none = Poly(vec![0.0625 + d, -0.5, 1.0]);
        assert_eq!(root_count(&none.0, 0.0, 1.0), 0, "a near miss is not a root");
        let double = Poly(vec![0.0625, -0.5, 1.0]);
        assert_eq!(root_count(&double.0, 0.0, 1.0), 1, "an exact double root is one root");
    }

    #[test]
    fn exact_determinant_and_adjugate_of_polynomial_matrices() {
        // M(τ) = [[1 + τ, τ], [2τ, 1 − τ]]: det = 1 − 3τ², adj sum = (1 − τ) + (1 + τ) − τ − 2τ = 2 − 3τ.
        let m = vec![
            vec![exact(&[1.0, 1.0]), exact(&[0.0, 1.0])],
            vec![exact(&[0.0, 2.0]), exact(&[1.0, -1.0])],
        ];
        assert_eq!(rounded(&exact_det(&m)), Poly(vec![1.0, 0.0, -3.0]), "det");
        assert_eq!(rounded(&exact_adjugate_sum(&m)), Poly(vec![2.0, -3.0]), "adjugate sum");
        assert_eq!(exact_root_count(&exact_det(&m), 0.0, 1.0), 1, "τ = 1/√3");
    }

    #[test]
    fn fast_roots_agree_with_sturm() {
        let p = Poly(vec![-0.25, 1.0])
            .mul(&Poly(vec![-0.6, 1.0]))
            .mul(&Poly(vec![-0.9, 1.0]))
            .mul(&Poly(vec![2.0, 1.0]));
        let fast = fast_roots(&p, 0.0, 1.0);
        let exact = real_roots(&p.0, 0.0, 1.0);
        assert_eq!(fast.len(), 3, "{fast:?}");
        for (a, b) in fast.iter().zip(&exact) {
            assert!((a - b).abs() < 1e-14, "{a} vs {b}");
        }
        let (v, at) = fast_min_on(&Poly(vec![1.0, -3.0, 0.0, 1.0]), 0.0, 1.5);
        assert!((v + 1.0).abs() < 1e-15 && (at - 1.0).abs() < 1e-7, "{v} at {at}");
    }

    #[test]
    fn minimum_on_an_interval() {
        let p = Poly(vec![1.0, -3.0, 0.0, 1.0]); // x³ − 3x + 1: local min at x = 1, value −1
        let (v, at) = p.min_on(0.0, 1.5);
        assert!((v + 1.0).abs() < 1e-15 && (at - 1.0).abs() < 1e-12, "{v} at {at}");
    }
}
