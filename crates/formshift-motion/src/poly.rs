//! Piecewise polynomials of degree 7 in time, as flight controllers fly them (the
//! Crazyflie's `poly4d`, `src/modules/interface/pptraj.h` in bitcraze/crazyflie-firmware):
//! per piece a duration and, per axis, 8 coefficients in ascending powers of the time
//! local to the piece.
//!
//! [`PiecewisePoly::evaluate`] follows the firmware's `piecewise_eval` (pptraj.c): the
//! first piece whose end is at or after `t` (a joint belongs to the earlier piece), and
//! after the end the last point held at rest. [`PiecewisePoly::rounded_to_f32`] gives the
//! coefficients and durations as the drone stores them, and
//! [`PiecewisePoly::evaluation_allowance`] bounds what float32 Horner evaluation adds.

use crate::path::Point;

/// Coefficients per axis (degree 7).
pub const COEFFICIENTS: usize = 8;

/// The unit round-off of float32.
pub const F32_UNIT: f64 = 1.0 / 16_777_216.0;

/// Binomial coefficients C(7, k).
const BINOMIAL_7: [f64; 8] = [1.0, 7.0, 21.0, 35.0, 35.0, 21.0, 7.0, 1.0];

/// One piece: its duration and, per axis, the coefficients of ascending powers of the
/// time since the piece began.
#[derive(Clone, Debug, PartialEq)]
pub struct Piece<const D: usize> {
    /// Seconds (> 0).
    pub duration: f64,
    /// Per axis: c₀ … c₇ of c₀ + c₁ τ + … + c₇ τ⁷.
    pub coefficients: [[f64; COEFFICIENTS]; D],
}

impl<const D: usize> Piece<D> {
    /// The piece whose Bézier control points over its own duration are `control`.
    pub fn from_bezier(duration: f64, control: &[Point<D>; COEFFICIENTS]) -> Piece<D> {
        let coefficients = std::array::from_fn(|axis| {
            let b: [f64; COEFFICIENTS] = std::array::from_fn(|i| control[i][axis]);
            let mut c = [0.0; COEFFICIENTS];
            let mut scale = 1.0;
            for k in 0..COEFFICIENTS {
                // a_k = C(7, k) Σ_{i ≤ k} (−1)^{k−i} C(k, i) b_i, the power form in u = τ/h.
                let mut binomial = 1.0;
                let mut sum = 0.0;
                for (i, bi) in b.iter().enumerate().take(k + 1) {
                    let sign = if (k - i) % 2 == 0 { 1.0 } else { -1.0 };
                    sum += sign * binomial * bi;
                    binomial = binomial * (k - i) as f64 / (i + 1) as f64;
                }
                c[k] = BINOMIAL_7[k] * sum / scale;
                scale *= duration;
            }
            c
        });
        Piece { duration, coefficients }
    }

    /// The Bézier control points of the piece over its whole duration (u = τ/h).
    pub fn bezier(&self) -> [Point<D>; COEFFICIENTS] {
        let h = self.duration;
        let mut out = [[0.0; D]; COEFFICIENTS];
        for axis in 0..D {
            // a_k = c_k h^k, then b_i = Σ_{k ≤ i} C(i, k)/C(7, k) a_k.
            let mut a = [0.0; COEFFICIENTS];
            let mut power = 1.0;
            for (k, ak) in a.iter_mut().enumerate() {
                *ak = self.coefficients[axis][k] * power;
                power *= h;
            }
            for (i, point) in out.iter_mut().enumerate() {
                let mut binomial = 1.0;
                let mut sum = 0.0;
                for (k, ak) in a.iter().enumerate().take(i + 1) {
                    sum += binomial / BINOMIAL_7[k] * ak;
                    binomial = binomial * (i - k) as f64 / (k + 1) as f64;
                }
                point[axis] = sum;
            }
        }
        out
    }

    /// Position, velocity and acceleration at local time τ (double precision Horner).
    pub fn at(&self, tau: f64) -> [Point<D>; 3] {
        let mut out = [[0.0; D]; 3];
        for (axis, c) in self.coefficients.iter().enumerate() {
            let (mut p, mut v, mut a) = (0.0, 0.0, 0.0);
            for k in (0..COEFFICIENTS).rev() {
                a = a * tau + v * 2.0;
                v = v * tau + p;
                p = p * tau + c[k];
            }
            out[0][axis] = p;
            out[1][axis] = v;
            out[2][axis] = a;
        }
        out
    }

    /// Position at local time τ as the firmware computes it: float32 coefficients and
    /// time, float32 Horner.
    pub fn position_f32(&self, tau: f64) -> Point<D> {
        let t = tau as f32;
        std::array::from_fn(|axis| {
            let mut p = 0.0f32;
            for k in (0..COEFFICIENTS).rev() {
                p = p * t + self.coefficients[axis][k] as f32;
            }
            f64::from(p)
        })
    }

    /// A bound on how far float32 Horner evaluation of the piece (its coefficients
    /// already float32) lies from the exact value anywhere on it, per position:
    /// γ₁₄ Σ |c_k| h^k per axis (Higham, *Accuracy and Stability*, eq. 5.3), plus the
    /// rounding of the local time to float32 times the largest speed bound
    /// Σ k |c_k| h^(k−1), over the axes' Euclidean norm.
    pub fn evaluation_allowance(&self) -> f64 {
        let gamma = 14.0 * F32_UNIT / (1.0 - 14.0 * F32_UNIT);
        let h = self.duration;
        let per_axis: f64 = self
            .coefficients
            .iter()
            .map(|c| {
                let (mut size, mut slope, mut power) = (0.0, 0.0, 1.0);
                for (k, ck) in c.iter().enumerate() {
                    size += ck.abs() * power;
                    if k + 1 < COEFFICIENTS {
                        slope += (k + 1) as f64 * c[k + 1].abs() * power;
                    }
                    power *= h;
                }
                let e = gamma * size + F32_UNIT * h * slope;
                e * e
            })
            .sum();
        per_axis.sqrt()
    }
}

impl<const D: usize> Piece<D> {
    /// A bound on the double-precision rounding between the piece's power form and its
    /// Bézier form (either made from the other, or evaluated): 64 units of Σ |c_k| h^k,
    /// over the axes' Euclidean norm.
    pub fn conversion_allowance(&self) -> f64 {
        let h = self.duration;
        let per_axis: f64 = self
            .coefficients
            .iter()
            .map(|c| {
                let mut power = 1.0;
                let mut size = 0.0;
                for ck in c {
                    size += ck.abs() * power;
                    power *= h;
                }
                (64.0 * f64::EPSILON * size).powi(2)
            })
            .sum();
        per_axis.sqrt()
    }
}

/// Control points of the part u ∈ [u0, u1] of a Bézier curve of any degree (de Casteljau
/// twice).
pub fn bezier_part<const D: usize, const N: usize>(control: &[Point<D>; N], u0: f64, u1: f64) -> [Point<D>; N] {
    let right = split_at(control, u0).1;
    if u1 >= 1.0 {
        return right;
    }
    let v = if u0 < 1.0 { (u1 - u0) / (1.0 - u0) } else { 1.0 };
    split_at(&right, v).0
}

/// The two halves of a Bézier curve at u (de Casteljau).
pub fn split_at<const D: usize, const N: usize>(control: &[Point<D>; N], u: f64) -> ([Point<D>; N], [Point<D>; N]) {
    let mut work = *control;
    let mut left = [[0.0; D]; N];
    let mut right = [[0.0; D]; N];
    for level in 0..N {
        left[level] = work[0];
        right[N - 1 - level] = work[N - 1 - level];
        for i in 0..N - 1 - level {
            work[i] = std::array::from_fn(|c| work[i][c] + u * (work[i + 1][c] - work[i][c]));
        }
    }
    (left, right)
}

/// The point of a Bézier curve of any degree at u (de Casteljau).
pub fn bezier_at<const D: usize, const N: usize>(control: &[Point<D>; N], u: f64) -> Point<D> {
    let mut work = *control;
    for level in 1..N {
        for i in 0..N - level {
            work[i] = std::array::from_fn(|c| work[i][c] + u * (work[i + 1][c] - work[i][c]));
        }
    }
    work[0]
}

/// The middle point (u = 1/2) of a Bézier curve of any degree; a cubic by its own
/// formula ([`crate::path::bezier_point`]), as the cubic segments of group paths are.
pub fn bezier_middle<const D: usize, const N: usize>(control: &[Point<D>; N]) -> Point<D> {
    match <&[Point<D>; 4]>::try_from(&control[..]) {
        Ok(cubic) => crate::path::bezier_point(cubic, 0.5),
        Err(_) => bezier_at(control, 0.5),
    }
}

/// The two halves of a Bézier curve of any degree; a cubic by its own formula
/// ([`crate::path::bezier_split`]).
pub fn bezier_halves<const D: usize, const N: usize>(control: &[Point<D>; N]) -> ([Point<D>; N], [Point<D>; N]) {
    match <&[Point<D>; 4]>::try_from(&control[..]) {
        Ok(cubic) => {
            let (l, r) = crate::path::bezier_split(cubic);
            (std::array::from_fn(|i| l[i]), std::array::from_fn(|i| r[i]))
        }
        Err(_) => split_at(control, 0.5),
    }
}

/// One agent's trajectory from t = 0: pieces in order.
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewisePoly<const D: usize> {
    pieces: Vec<Piece<D>>,
    /// Each piece's start time.
    starts: Vec<f64>,
}

impl<const D: usize> PiecewisePoly<D> {
    /// A trajectory of these pieces (at least one, each of positive finite duration).
    pub fn new(pieces: Vec<Piece<D>>) -> Option<PiecewisePoly<D>> {
        if pieces.is_empty() || pieces.iter().any(|p| !(p.duration > 0.0 && p.duration.is_finite())) {
            return None;
        }
        let mut starts = Vec::with_capacity(pieces.len());
        let mut t = 0.0;
        for p in &pieces {
            starts.push(t);
            t += p.duration;
        }
        Some(PiecewisePoly { pieces, starts })
    }

    /// The pieces.
    pub fn pieces(&self) -> &[Piece<D>] {
        &self.pieces
    }

    /// Each piece's start time.
    pub fn starts(&self) -> &[f64] {
        &self.starts
    }

    /// The total duration.
    pub fn duration(&self) -> f64 {
        let last = self.pieces.len() - 1;
        self.starts[last] + self.pieces[last].duration
    }

    /// The piece that flies time `t` and the time local to it, by the firmware's rule:
    /// the first piece that ends at or after `t`; before 0 the first at 0, after the end
    /// the last at its end.
    pub fn piece_at(&self, t: f64) -> (usize, f64) {
        let last = self.pieces.len() - 1;
        let i = self
            .starts
            .iter()
            .zip(&self.pieces)
            .position(|(s, p)| t <= s + p.duration)
            .unwrap_or(last);
        let tau = (t - self.starts[i]).clamp(0.0, self.pieces[i].duration);
        (i, tau)
    }

    /// Position, velocity and acceleration at `t`; at rest (velocity and acceleration
    /// zero) before 0 and after the end, as the firmware holds the last point.
    pub fn evaluate(&self, t: f64) -> [Point<D>; 3] {
        let (i, tau) = self.piece_at(t);
        let mut out = self.pieces[i].at(tau);
        if t > self.duration() || t < 0.0 {
            out[1] = [0.0; D];
            out[2] = [0.0; D];
        }
        out
    }

    /// Position at `t` as the firmware computes it (its piece rule, float32 Horner;
    /// see [`Piece::position_f32`]).
    pub fn position_f32(&self, t: f64) -> Point<D> {
        let (i, tau) = self.piece_at(t);
        self.pieces[i].position_f32(tau)
    }

    /// The trajectory as a drone stores it: coefficients and durations rounded to
    /// float32 (held here as the doubles they are exactly).
    pub fn rounded_to_f32(&self) -> PiecewisePoly<D> {
        let pieces = self
            .pieces
            .iter()
            .map(|p| Piece {
                duration: f64::from(p.duration as f32),
                coefficients: p.coefficients.map(|c| c.map(|x| f64::from(x as f32))),
            })
            .collect();
        PiecewisePoly::new(pieces).expect("float32 durations of positive pieces stay positive")
    }

    /// The largest [`Piece::conversion_allowance`] over the pieces.
    pub fn conversion_allowance(&self) -> f64 {
        self.pieces.iter().map(Piece::conversion_allowance).fold(0.0, f64::max)
    }

    /// The largest [`Piece::evaluation_allowance`] over the pieces.
    pub fn evaluation_allowance(&self) -> f64 {
        self.pieces.iter().map(Piece::evaluation_allowance).fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn piece() -> Piece<2> {
        Piece {
            duration: 2.5,
            coefficients: [
                [1.0, -0.5, 0.25, 0.125, -0.0625, 0.03, -0.01, 0.002],
                [-2.0, 0.0, 1.0, -0.3, 0.05, 0.0, 0.001, -0.0003],
            ],
        }
    }

    /// Power form → Bézier → power form is the identity (to rounding), and the Bézier
    /// curve evaluated by de Casteljau is the polynomial.
    #[test]
    fn bezier_and_power_forms_agree() {
        let p = piece();
        let b = p.bezier();
        let back = Piece::from_bezier(p.duration, &b);
        for axis in 0..2 {
            for k in 0..COEFFICIENTS {
                let (x, y) = (p.coefficients[axis][k], back.coefficients[axis][k]);
                assert!((x - y).abs() <= 1e-12 * (1.0 + x.abs()), "axis {axis} k {k}: {x} {y}");
            }
        }
        for u in [0.0, 0.3, 0.77, 1.0] {
            let exact = p.at(u * p.duration)[0];
            let (left, _) = split_at(&b, u);
            let point = left[COEFFICIENTS - 1];
            for c in 0..2 {
                assert!((exact[c] - point[c]).abs() < 1e-12, "u {u}: {exact:?} {point:?}");
            }
        }
    }

    /// Velocity and acceleration against central finite differences.
    #[test]
    fn derivatives_match_finite_differences() {
        let p = piece();
        let h = 1e-4;
        for tau in [0.2, 1.1, 2.3] {
            let [x, v, a] = p.at(tau);
            let [xp, vp, _] = p.at(tau + h);
            let [xm, vm, _] = p.at(tau - h);
            for c in 0..2 {
                assert!((v[c] - (xp[c] - xm[c]) / (2.0 * h)).abs() < 1e-6, "v at {tau}");
                assert!((a[c] - (vp[c] - vm[c]) / (2.0 * h)).abs() < 1e-6, "a at {tau}");
                assert!(x[c].is_finite());
            }
        }
    }

    /// A sub-curve of a Bézier curve is the curve on that interval.
    #[test]
    fn bezier_part_is_the_curve_on_its_interval() {
        let p = piece();
        let b = p.bezier();
        let part = bezier_part(&b, 0.2, 0.7);
        for v in [0.0, 0.4, 1.0] {
            let u = 0.2 + v * 0.5;
            let exact = p.at(u * p.duration)[0];
            let point = split_at(&part, v).0[COEFFICIENTS - 1];
            for c in 0..2 {
                assert!((exact[c] - point[c]).abs() < 1e-12, "v {v}: {exact:?} {point:?}");
            }
        }
    }

    /// The joint belongs to the earlier piece, the end is held at rest, and float32
    /// Horner stays within the allowance on random points of the piece.
    #[test]
    fn evaluation_follows_the_firmware() {
        let a = piece();
        let mut b = piece();
        b.coefficients[0][0] = 100.0;
        let traj = PiecewisePoly::new(vec![a.clone(), b]).expect("two pieces");
        assert_eq!(traj.piece_at(2.5), (0, 2.5), "a joint belongs to the earlier piece");
        assert_eq!(traj.piece_at(2.5000001).0, 1);
        let [end, v, acc] = traj.evaluate(10.0);
        assert_eq!(end, traj.pieces()[1].at(2.5)[0]);
        assert_eq!((v, acc), ([0.0; 2], [0.0; 2]));
        let stored = traj.rounded_to_f32();
        let allowance = stored.evaluation_allowance();
        assert!(allowance > 0.0 && allowance < 1e-4, "{allowance}");
        for k in 0..200 {
            let tau = 2.5 * f64::from(k) / 199.0;
            let p = &stored.pieces()[0];
            let (exact, flown) = (p.at(tau)[0], p.position_f32(tau));
            let d = ((exact[0] - flown[0]).powi(2) + (exact[1] - flown[1]).powi(2)).sqrt();
            assert!(d <= allowance, "τ {tau}: {d} > {allowance}");
        }
    }
}
