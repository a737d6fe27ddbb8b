//! Time laws s(t): how fast the shared path parameter runs. They know nothing about planners.

use serde::{Deserialize, Serialize};

pub mod optimal;

/// Shape of a time law on [0, T]; `u = t / T`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum LawShape {
    /// `s = u`: the text's λ = t/T. Starts and stops with a velocity jump.
    Linear,
    /// `s = u^m`, m ≥ 1: the text's "other polynomial paths" (Sec. III.B.6).
    Power {
        /// The exponent m.
        exponent: f64,
    },
    /// `s = 10u³ - 15u⁴ + 6u⁵`: rest to rest with zero velocity and acceleration at both ends.
    Smooth,
    /// A profile tabulated at knots (the time-optimal law): constant d²s/dt² between
    /// knots, so s is piecewise quadratic in t. Knot times are for the profile's own
    /// duration `t[last]`; a longer law duration runs it slower by the ratio.
    Tabulated {
        /// Knots in s, increasing from 0 to 1.
        s: Vec<f64>,
        /// Knot times, increasing from 0.
        t: Vec<f64>,
        /// ds/dt at the knots.
        rate: Vec<f64>,
    },
}

/// Shortest duration a time law accepts, in seconds: below it the accelerations of
/// any formation within [`crate::path::MAX_COORDINATE`] overflow.
pub const MIN_DURATION: f64 = 1e-6;
/// Longest duration a time law accepts, in seconds (about 30 000 years).
pub const MAX_DURATION: f64 = 1e12;
/// Largest exponent of a power law (beyond it s̈ = m(m − 1)u^{m−2}/T² loses all meaning).
pub const MAX_EXPONENT: f64 = 1000.0;
/// Relative accuracy to which a tabulated profile's knots must agree with its rates
/// (each piece's advance in s is the mean rate times its time).
pub const PROFILE_TOLERANCE: f64 = 1e-9;

/// Why a time law is not valid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TimeLawError {
    /// The duration is out of range.
    #[error("duration must be a number of seconds between {MIN_DURATION:e} and {MAX_DURATION:e}, got {0:e}")]
    Duration(f64),
    /// The power law's exponent is out of range.
    #[error("exponent must be 1 or a number from 2 to {MAX_EXPONENT} (for 1 < m < 2 the acceleration m(m − 1)u^(m−2)/T² is unbounded at the start), got {0}")]
    Exponent(f64),
    /// A tabulated profile breaks one of its invariants.
    #[error("tabulated profile: {key}: {message}")]
    Profile {
        /// The array at fault (`s`, `t` or `rate`).
        key: &'static str,
        /// What is wrong.
        message: String,
    },
}

/// A time law: shape and duration. A value that exists is valid (see [`TimeLaw::try_new`]).
/// (No `deny_unknown_fields`: serde cannot combine it with `flatten`.)
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "UncheckedTimeLaw")]
pub struct TimeLaw {
    /// The shape.
    #[serde(flatten)]
    pub(crate) shape: LawShape,
    /// Duration T in seconds.
    pub(crate) duration: f64,
}

/// A time law as read, before its invariants are checked.
#[derive(Deserialize)]
struct UncheckedTimeLaw {
    #[serde(flatten)]
    shape: LawShape,
    duration: f64,
}

impl TryFrom<UncheckedTimeLaw> for TimeLaw {
    type Error = TimeLawError;
    fn try_from(raw: UncheckedTimeLaw) -> Result<Self, TimeLawError> {
        TimeLaw::try_new(raw.shape, raw.duration)
    }
}

impl TimeLaw {
    /// A law of the given shape and duration.
    ///
    /// # Panics
    /// If the law is not valid (see [`TimeLaw::try_new`]): use that for input that
    /// has not been checked.
    pub fn new(shape: LawShape, duration: f64) -> Self {
        match TimeLaw::try_new(shape, duration) {
            Ok(law) => law,
            Err(e) => panic!("invalid time law: {e}"),
        }
    }

    /// A law of the given shape and duration, if it is valid: the duration is within
    /// [[`MIN_DURATION`], [`MAX_DURATION`]]; a power law's exponent is 1 or in
    /// [2, [`MAX_EXPONENT`]]; a tabulated profile has at least two knots, the same
    /// number of s, t and rate values, s increasing strictly from 0 to 1, t increasing
    /// strictly from 0, finite rates ≥ 0, and every piece's advance in s equal to its
    /// mean rate times its time (to [`PROFILE_TOLERANCE`]), so that s(t) is continuous.
    pub fn try_new(shape: LawShape, duration: f64) -> Result<Self, TimeLawError> {
        if !(duration.is_finite() && (MIN_DURATION..=MAX_DURATION).contains(&duration)) {
            return Err(TimeLawError::Duration(duration));
        }
        match &shape {
            LawShape::Linear | LawShape::Smooth => {}
            LawShape::Power { exponent } => {
                let m = *exponent;
                if !(m == 1.0 || (2.0..=MAX_EXPONENT).contains(&m)) {
                    return Err(TimeLawError::Exponent(m));
                }
            }
            LawShape::Tabulated { s, t, rate } => check_profile(s, t, rate)?,
        }
        Ok(TimeLaw { shape, duration })
    }

    /// The shape.
    pub fn shape(&self) -> &LawShape {
        &self.shape
    }

    /// Duration T in seconds.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    fn u(&self, t: f64) -> f64 {
        (t / self.duration).clamp(0.0, 1.0)
    }

    /// s(t).
    pub fn s(&self, t: f64) -> f64 {
        if let LawShape::Tabulated { .. } = self.shape {
            return self.tabulated(t).0;
        }
        let u = self.u(t);
        match self.shape {
            LawShape::Linear => u,
            LawShape::Power { exponent } => u.powf(exponent),
            LawShape::Smooth => u * u * u * (10.0 - 15.0 * u + 6.0 * u * u),
            LawShape::Tabulated { .. } => unreachable!("handled above"),
        }
    }

    /// Speed-up of a tabulated profile: its own duration over the law's (≤ 1).
    fn profile_scale(&self) -> f64 {
        match &self.shape {
            LawShape::Tabulated { t, .. } => t.last().copied().unwrap_or(1.0) / self.duration,
            _ => 1.0,
        }
    }

    /// (s, ds/dt, d²s/dt²) of a tabulated profile at law time t.
    fn tabulated(&self, t: f64) -> (f64, f64, f64) {
        let LawShape::Tabulated { s, t: knots, rate } = &self.shape else {
            return (0.0, 0.0, 0.0);
        };
        let k = self.profile_scale();
        let tp = (t * k).clamp(0.0, knots.last().copied().unwrap_or(0.0));
        let i = knots
            .partition_point(|&x| x <= tp)
            .saturating_sub(1)
            .min(knots.len().saturating_sub(2));
        let dt = knots[i + 1] - knots[i];
        let acc = if dt > 0.0 { (rate[i + 1] - rate[i]) / dt } else { 0.0 };
        let tau = tp - knots[i];
        let value = (s[i] + rate[i] * tau + 0.5 * acc * tau * tau).clamp(s[i], s[i + 1]);
        (value, (rate[i] + acc * tau) * k, acc * k * k)
    }

    /// ds/dt.
    pub fn rate(&self, t: f64) -> f64 {
        if let LawShape::Tabulated { .. } = self.shape {
            return self.tabulated(t).1;
        }
        self.rate_u(self.u(t))
    }

    fn rate_u(&self, u: f64) -> f64 {
        let t = self.duration;
        match self.shape {
            LawShape::Linear => 1.0 / t,
            LawShape::Power { exponent } => exponent * u.powf(exponent - 1.0) / t,
            LawShape::Smooth => 30.0 * u * u * (1.0 - u) * (1.0 - u) / t,
            LawShape::Tabulated { .. } => self.tabulated(u * t).1,
        }
    }

    /// d²s/dt².
    pub fn accel(&self, t: f64) -> f64 {
        if let LawShape::Tabulated { .. } = self.shape {
            return self.tabulated(t).2;
        }
        self.accel_u(self.u(t))
    }

    fn accel_u(&self, u: f64) -> f64 {
        let t2 = self.duration * self.duration;
        match self.shape {
            LawShape::Linear => 0.0,
            LawShape::Power { exponent } => {
                if exponent == 1.0 {
                    0.0
                } else {
                    exponent * (exponent - 1.0) * u.powf(exponent - 2.0) / t2
                }
            }
            LawShape::Smooth => 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / t2,
            LawShape::Tabulated { .. } => self.tabulated(u * self.duration).2,
        }
    }

    /// The time at which s is reached (inverse of the law).
    pub fn t_of_s(&self, s: f64) -> f64 {
        let s = s.clamp(0.0, 1.0);
        if s == 0.0 || s == 1.0 {
            return s * self.duration;
        }
        match &self.shape {
            LawShape::Linear => s * self.duration,
            LawShape::Power { exponent } => s.powf(1.0 / exponent) * self.duration,
            LawShape::Tabulated { s: knots, t, rate } => {
                // Invert the quadratic piece holding s.
                let i = knots
                    .partition_point(|&x| x <= s)
                    .saturating_sub(1)
                    .min(knots.len().saturating_sub(2));
                let dt = t[i + 1] - t[i];
                let acc = if dt > 0.0 { (rate[i + 1] - rate[i]) / dt } else { 0.0 };
                let ds = s - knots[i];
                // ½ acc τ² + rate τ − ds = 0, the root in [0, dt], without cancellation.
                let disc = (rate[i] * rate[i] + 2.0 * acc * ds).max(0.0);
                let denom = rate[i] + disc.sqrt();
                let tau = if denom > 0.0 { (2.0 * ds / denom).clamp(0.0, dt) } else { 0.0 };
                (t[i] + tau) / self.profile_scale()
            }
            LawShape::Smooth => {
                // Newton on the monotone quintic, safeguarded by bisection. The law is
                // odd about (½, ½), s(1 - v) = 1 - s(v): solve on the nearer half,
                // where s(v) ≈ 10v³ is accurate to its last bits and gives the start.
                let unit = TimeLaw {
                    shape: LawShape::Smooth,
                    duration: 1.0,
                };
                let (target, upper) = if s <= 0.5 { (s, false) } else { (1.0 - s, true) };
                let (mut lo, mut hi) = (0.0f64, 0.5f64);
                let mut v = (0.1 * target).cbrt().clamp(lo, hi);
                let mut best = (f64::INFINITY, v);
                for _ in 0..100 {
                    let f = unit.s(v) - target;
                    if f.abs() < best.0 {
                        best = (f.abs(), v);
                    }
                    // Within a few ulps of the target: the quintic's own rounding.
                    if f.abs() <= 4.0 * f64::EPSILON * target {
                        break;
                    }
                    if f < 0.0 {
                        lo = v;
                    } else {
                        hi = v;
                    }
                    let d = unit.rate_u(v);
                    let next = v - f / d;
                    let step = if d > 0.0 && next > lo && next < hi { next } else { 0.5 * (lo + hi) };
                    if (step - v).abs() <= 2.0 * f64::EPSILON * v || hi - lo <= 2.0 * f64::EPSILON * v {
                        break;
                    }
                    v = step;
                }
                let u = if upper { 1.0 - best.1 } else { best.1 };
                u * self.duration
            }
        }
    }

    /// Ranges of ds/dt and d²s/dt² over t ∈ [t0, t1] (exact): `([min, max], [min, max])`.
    pub fn ranges(&self, t0: f64, t1: f64) -> ([f64; 2], [f64; 2]) {
        if let LawShape::Tabulated { t, .. } = &self.shape {
            // Rate is piecewise linear, acceleration piecewise constant: the ends and
            // every knot inside (with the acceleration on both sides) bound them.
            let k = self.profile_scale();
            let (a, b) = (t0.min(t1), t0.max(t1));
            // The knots strictly inside (a, b), found by bisection: a law has thousands of
            // knots, and the verifier asks for every piece it bounds.
            let first = t.partition_point(|&x| x / k <= a);
            let end = t.partition_point(|&x| x / k < b).max(first);
            let mut times = Vec::with_capacity(end - first + 2);
            times.push(a);
            times.extend(t[first..end].iter().map(|&x| x / k));
            times.push(b);
            let mut rate = [f64::INFINITY, f64::NEG_INFINITY];
            let mut accel = [f64::INFINITY, f64::NEG_INFINITY];
            for &x in &times {
                let r = self.rate(x);
                rate = [rate[0].min(r), rate[1].max(r)];
            }
            // s̈ is constant between knots: sample each piece inside, never across a knot.
            let mids: Vec<f64> = if b > a {
                times.windows(2).filter(|w| w[1] > w[0]).map(|w| 0.5 * (w[0] + w[1])).collect()
            } else {
                vec![a]
            };
            for x in mids {
                let acc = self.accel(x);
                accel = [accel[0].min(acc), accel[1].max(acc)];
            }
            return (rate, accel);
        }
        let (u0, u1) = (self.u(t0), self.u(t1));
        // The ends, and for the smooth law its extrema of ṡ and s̈ inside (no
        // allocation: the verifier asks once per piece and agent).
        let c = 0.5 / 3f64.sqrt();
        let inner = [0.5, 0.5 - c, 0.5 + c];
        let smooth = self.shape == LawShape::Smooth;
        let us = [u0, u1]
            .into_iter()
            .chain(inner.into_iter().filter(|&u| smooth && u > u0 && u < u1));
        let mut rate = [f64::INFINITY, f64::NEG_INFINITY];
        let mut accel = [f64::INFINITY, f64::NEG_INFINITY];
        for u in us {
            let (r, a) = (self.rate_u(u), self.accel_u(u));
            rate = [rate[0].min(r), rate[1].max(r)];
            accel = [accel[0].min(a), accel[1].max(a)];
        }
        (rate, accel)
    }

    /// Largest ds/dt and largest |d²s/dt²| over t ∈ [t0, t1] (exact).
    pub fn bounds(&self, t0: f64, t1: f64) -> (f64, f64) {
        if let LawShape::Tabulated { .. } = self.shape {
            let (r, a) = self.ranges(t0, t1);
            return (r[0].abs().max(r[1].abs()), a[0].abs().max(a[1].abs()));
        }
        let (u0, u1) = (self.u(t0), self.u(t1));
        let mut us = vec![u0, u1];
        match self.shape {
            LawShape::Smooth => {
                // ṡ peaks at 1/2; |s̈| at 1/2 ± 1/(2√3).
                let c = 0.5 / 3f64.sqrt();
                us.extend([0.5, 0.5 - c, 0.5 + c].into_iter().filter(|&u| u > u0 && u < u1));
            }
            LawShape::Linear | LawShape::Power { .. } | LawShape::Tabulated { .. } => {}
        }
        let rate = us.iter().map(|&u| self.rate_u(u)).fold(0.0, f64::max);
        let accel = us.iter().map(|&u| self.accel_u(u).abs()).fold(0.0, f64::max);
        (rate, accel)
    }
}

/// The invariants of a tabulated profile (see [`TimeLaw::try_new`]).
fn check_profile(s: &[f64], t: &[f64], rate: &[f64]) -> Result<(), TimeLawError> {
    let bad = |key: &'static str, message: String| Err(TimeLawError::Profile { key, message });
    if s.len() < 2 {
        return bad("s", format!("needs at least two knots, has {}", s.len()));
    }
    if t.len() != s.len() || rate.len() != s.len() {
        return bad(
            if t.len() != s.len() { "t" } else { "rate" },
            format!("{} s, {} t and {} rate values: one of each per knot", s.len(), t.len(), rate.len()),
        );
    }
    if s[0] != 0.0 || s[s.len() - 1] != 1.0 {
        return bad("s", "must run from 0 to 1".into());
    }
    if let Some(i) = s.windows(2).position(|w| !(w[1] > w[0])) {
        return bad(
            "s",
            format!("must increase strictly: knot {} is {} after {}", i + 1, s[i + 1], s[i]),
        );
    }
    if t[0] != 0.0 {
        return bad("t", format!("must start at 0, starts at {}", t[0]));
    }
    if let Some(i) = t.windows(2).position(|w| !(w[1] > w[0] && w[1].is_finite())) {
        return bad(
            "t",
            format!(
                "must increase strictly and stay finite: knot {} is {} after {}",
                i + 1,
                t[i + 1],
                t[i]
            ),
        );
    }
    if let Some(i) = rate.iter().position(|r| !(r.is_finite() && *r >= 0.0)) {
        return bad("rate", format!("knot {i}: must be a finite number ≥ 0, got {}", rate[i]));
    }
    for i in 0..s.len() - 1 {
        let advance = s[i + 1] - s[i];
        let mean_rate = 0.5 * (rate[i] + rate[i + 1]);
        let by_rates = mean_rate * (t[i + 1] - t[i]);
        // Knot times are absolute: a short piece late in a long law carries the rounding
        // of t itself (a few ulps of t[i + 1], times the rate), besides the tolerance.
        let rounding = 4.0 * f64::EPSILON * t[i + 1] * mean_rate;
        if !((advance - by_rates).abs() <= PROFILE_TOLERANCE * advance.max(by_rates) + rounding + 1e-15) {
            return bad(
                "rate",
                format!("piece {i}: s advances by {advance:e} but the mean rate times the time gives {by_rates:e}: s(t) would jump"),
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn laws() -> Vec<TimeLaw> {
        vec![
            TimeLaw::new(LawShape::Linear, 4.0),
            TimeLaw::new(LawShape::Power { exponent: 3.0 }, 2.5),
            TimeLaw::new(LawShape::Smooth, 7.0),
        ]
    }

    #[test]
    fn laws_round_trip_through_json() {
        for law in laws() {
            let text = serde_json::to_string(&law).expect("serialises");
            let back: TimeLaw = serde_json::from_str(&text).expect("deserialises");
            assert_eq!(back, law, "{text}");
        }
    }

    #[test]
    fn laws_run_from_zero_to_one() {
        for law in laws() {
            assert_eq!(law.s(0.0), 0.0, "{law:?} starts at 0");
            assert!((law.s(law.duration) - 1.0).abs() < 1e-15, "{law:?} ends at 1");
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for law in laws() {
            let h = 1e-5;
            for k in 1..20 {
                let t = law.duration * k as f64 / 20.0;
                let fd = (law.s(t + h) - law.s(t - h)) / (2.0 * h);
                assert!((law.rate(t) - fd).abs() < 1e-7, "{law:?} rate at {t}");
                let fd2 = (law.rate(t + h) - law.rate(t - h)) / (2.0 * h);
                assert!((law.accel(t) - fd2).abs() < 1e-6, "{law:?} accel at {t}");
            }
        }
    }

    #[test]
    fn smooth_inverse_is_accurate_everywhere() {
        // Dense in s, both halves and both ends: the time found reproduces s to the
        // round-off of evaluating the quintic, and is monotone in s.
        let law = TimeLaw {
            shape: LawShape::Smooth,
            duration: 3.0,
        };
        let mut last_t = 0.0;
        for k in 1..20_000 {
            let s = k as f64 / 20_000.0;
            let t = law.t_of_s(s);
            assert!((law.s(t) - s).abs() < 2e-15, "s({t}) = {} vs {s}", law.s(t));
            assert!(t >= last_t, "monotone at s = {s}");
            last_t = t;
        }
        // Near rest s is flat in t: relative accuracy at the start (s(t) ≈ 10(t/T)³ is
        // evaluated exactly there); at the end the quintic itself rounds to ~1e-15.
        for s in [1e-300, 1e-30, 1e-12] {
            let t = law.t_of_s(s);
            assert!(((law.s(t) - s) / s).abs() < 1e-12, "start tail at {s}: {}", law.s(t));
        }
        for s in [1.0 - 1e-12, 1.0 - 1e-16] {
            let t = law.t_of_s(s);
            assert!((law.s(t) - s).abs() < 2e-15, "end tail at {s}: {}", law.s(t));
        }
    }

    #[test]
    fn inverse_inverts() {
        for law in laws() {
            for k in 0..=10 {
                let t = law.duration * k as f64 / 10.0;
                let s = law.s(t);
                // At rest (smooth law ends) s is flat in t: compare in s, and t loosely.
                assert!(
                    (law.s(law.t_of_s(s)) - s).abs() < 1e-15,
                    "{law:?} inverse at {t}: {} vs {s}",
                    law.s(law.t_of_s(s))
                );
                assert!((law.t_of_s(s) - t).abs() < 1e-4 * law.duration, "{law:?} inverse at {t}");
            }
        }
    }

    #[test]
    fn smooth_law_is_rest_to_rest_with_known_peaks() {
        let law = TimeLaw::new(LawShape::Smooth, 2.0);
        assert_eq!(law.rate(0.0), 0.0, "starts at rest");
        assert_eq!(law.rate(2.0), 0.0, "ends at rest");
        let (rate, accel) = law.bounds(0.0, 2.0);
        assert!((rate - 1.875 / 2.0).abs() < 1e-15, "peak rate 15/8 / T");
        assert!((accel - 10.0 / 3f64.sqrt() / 4.0).abs() < 1e-12, "peak accel 10/√3 / T²");
    }

    #[test]
    fn bounds_dominate_samples() {
        for law in laws() {
            let (t0, t1) = (0.3 * law.duration, 0.8 * law.duration);
            let (rate, accel) = law.bounds(t0, t1);
            for k in 0..=100 {
                let t = t0 + (t1 - t0) * k as f64 / 100.0;
                assert!(law.rate(t) <= rate + 1e-12, "{law:?} rate bound");
                assert!(law.accel(t).abs() <= accel + 1e-12, "{law:?} accel bound");
            }
        }
    }

    #[test]
    fn invalid_laws_are_refused_with_their_reason() {
        use TimeLawError as E;
        let ok = |shape: LawShape, d: f64| TimeLaw::try_new(shape, d);
        assert!(matches!(ok(LawShape::Smooth, 0.0), Err(E::Duration(_))), "zero duration");
        assert!(matches!(ok(LawShape::Smooth, f64::NAN), Err(E::Duration(_))), "NaN duration");
        assert!(matches!(ok(LawShape::Smooth, 1e-300), Err(E::Duration(_))), "tiny duration");
        assert!(ok(LawShape::Linear, MIN_DURATION).is_ok(), "the shortest duration");
        for m in [0.0, -2.0, 1.5, 1e300, f64::NAN] {
            assert!(
                matches!(ok(LawShape::Power { exponent: m }, 1.0), Err(E::Exponent(_))),
                "exponent {m}"
            );
        }
        for m in [1.0, 2.0, 3.5] {
            assert!(ok(LawShape::Power { exponent: m }, 1.0).is_ok(), "exponent {m}");
        }
        let table = |s: Vec<f64>, t: Vec<f64>, rate: Vec<f64>| ok(LawShape::Tabulated { s, t, rate }, 2.0);
        // A consistent profile: constant rate 1 over one unit of time.
        assert!(
            table(vec![0.0, 0.5, 1.0], vec![0.0, 0.5, 1.0], vec![1.0, 1.0, 1.0]).is_ok(),
            "consistent"
        );
        let profile = |r: Result<TimeLaw, TimeLawError>| match r {
            Err(E::Profile { key, .. }) => key,
            other => panic!("a profile error, got {other:?}"),
        };
        assert_eq!(profile(table(vec![], vec![], vec![])), "s", "empty");
        assert_eq!(profile(table(vec![0.0, 1.0], vec![0.0], vec![1.0, 1.0])), "t", "lengths");
        assert_eq!(
            profile(table(vec![0.0, 0.7, 0.5, 1.0], vec![0.0, 1.0, 2.0, 3.0], vec![0.0; 4])),
            "s",
            "order"
        );
        assert_eq!(
            profile(table(vec![0.0, 1.0], vec![0.0, 1.0], vec![-1.0, 3.0])),
            "rate",
            "negative rate"
        );
        // The knots say s advances by 0.5 per piece, the rates say by 0.05: a jump.
        assert_eq!(
            profile(table(vec![0.0, 0.5, 1.0], vec![0.0, 1.0, 2.0], vec![0.0, 0.1, 0.0])),
            "rate",
            "jump"
        );
    }

    #[test]
    fn laws_are_read_through_their_checks() {
        let bad = r#"{"kind": "power", "exponent": 0, "duration": 1.0}"#;
        let e = serde_json::from_str::<TimeLaw>(bad).expect_err("exponent 0");
        assert!(e.to_string().contains("exponent"), "{e}");
        let good = r#"{"kind": "tabulated", "s": [0, 1], "t": [0, 2], "rate": [0, 1], "duration": 2.0}"#;
        let law: TimeLaw = serde_json::from_str(good).expect("valid profile");
        assert!((law.s(2.0) - 1.0).abs() < 1e-15, "ends at 1");
    }
}
