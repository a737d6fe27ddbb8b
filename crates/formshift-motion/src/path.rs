//! Group paths: every agent's position as a function of one shared parameter s ∈ [0, 1].

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

pub use crate::geometry::{norm, Point};

/// All agents' positions as functions of one shared path parameter s ∈ [0, 1].
///
/// Planners produce one; time laws turn it into trajectories in t.
pub trait GroupPath<const D: usize> {
    /// Number of agents.
    fn agent_count(&self) -> usize;
    /// Position of agent `agent` at parameter `s`.
    fn position(&self, agent: usize, s: f64) -> Point<D>;
    /// d/ds of the position.
    fn velocity(&self, agent: usize, s: f64) -> Point<D>;
    /// d²/ds² of the position.
    fn acceleration(&self, agent: usize, s: f64) -> Point<D>;
    /// Values of s in (0, 1) where the derivatives may jump (piece boundaries); none
    /// for a smooth path.
    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }
    /// d/ds and d²/ds² of every agent at `s`, into `out` (cleared first): one pair per
    /// agent. Paths that can share work across agents (one knot lookup) override it.
    fn derivatives_into(&self, s: f64, out: &mut Vec<(Point<D>, Point<D>)>) {
        out.clear();
        out.extend((0..self.agent_count()).map(|k| (self.velocity(k, s), self.acceleration(k, s))));
    }
}

/// Largest coordinate (or derivative component) accepted anywhere: squares of
/// distances between such points stay finite in f64.
pub const MAX_COORDINATE: f64 = 1e100;

/// Smallest gap between two knots of a path in s, or two sample times in seconds:
/// with coordinates within [`MAX_COORDINATE`], second derivatives (and their squares)
/// stay finite. It is below the spacing of f64 near 1 (1.1e-16), so any strictly
/// increasing knots there pass.
pub const MIN_KNOT_GAP: f64 = 1e-18;

/// Why a path or a set of samples is not valid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{key}: {message}")]
pub struct PathError {
    /// The field at fault (`knots`, `positions`, …).
    pub key: &'static str,
    /// The agent, where the fault is one agent's.
    pub agent: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl PathError {
    fn new(key: &'static str, agent: Option<usize>, message: String) -> Self {
        PathError { key, agent, message }
    }
}

/// The first entry of `points` (laid out as `[knot * agents + agent]`) that is not
/// finite or is larger than [`MAX_COORDINATE`], as an error naming `key`, the agent
/// and the knot (`what` names a knot: "knot" or "sample").
pub(crate) fn check_points<const D: usize>(points: &[Point<D>], agents: usize, key: &'static str, what: &str) -> Result<(), PathError> {
    match points.iter().position(|p| p.iter().any(|x| !(x.abs() <= MAX_COORDINATE))) {
        None => Ok(()),
        Some(i) => Err(PathError::new(
            key,
            Some(i % agents.max(1)),
            format!(
                "{what} {}: {:?} is not a finite number within ±{MAX_COORDINATE:e}",
                i / agents.max(1),
                points[i]
            ),
        )),
    }
}

/// Piecewise cubic Hermite curves for all agents with shared knots in s.
///
/// Between knots each agent's curve is the cubic with the given positions and
/// derivatives d/ds at both ends (C¹ across knots). A value that exists is valid
/// (see [`HermitePath::try_new`]).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(try_from = "UncheckedHermitePath<D>")]
pub struct HermitePath<const D: usize> {
    /// Increasing knots, from 0 to 1.
    pub(crate) knots: Vec<f64>,
    /// Number of agents.
    pub(crate) agents: usize,
    /// `positions[i * agents + j]`: agent j at knot i.
    #[serde(with = "point_vec")]
    pub(crate) positions: Vec<Point<D>>,
    /// `derivatives[i * agents + j]`: d/ds of agent j at knot i.
    #[serde(with = "point_vec")]
    pub(crate) derivatives: Vec<Point<D>>,
}

/// A path as read, before its invariants are checked.
#[derive(Deserialize)]
struct UncheckedHermitePath<const D: usize> {
    knots: Vec<f64>,
    agents: usize,
    #[serde(with = "point_vec")]
    positions: Vec<Point<D>>,
    #[serde(with = "point_vec")]
    derivatives: Vec<Point<D>>,
}

impl<const D: usize> TryFrom<UncheckedHermitePath<D>> for HermitePath<D> {
    type Error = PathError;
    fn try_from(raw: UncheckedHermitePath<D>) -> Result<Self, PathError> {
        HermitePath::try_new(raw.knots, raw.agents, raw.positions, raw.derivatives)
    }
}

impl<const D: usize> HermitePath<D> {
    /// The group path of agents moving on straight lines from `start` to `ends` (agent
    /// j to `ends[j]`), linear in s: a cubic Hermite piece whose tangents both equal the
    /// chord is the chord itself. An error if the counts differ, there is no agent, or
    /// a point or chord is out of range.
    pub fn straight_lines(start: &[Point<D>], ends: &[Point<D>]) -> Result<Self, PathError> {
        if start.len() != ends.len() {
            return Err(PathError::new(
                "ends",
                None,
                format!("{} end points for {} start points", ends.len(), start.len()),
            ));
        }
        let n = start.len();
        let chords: Vec<Point<D>> = start.iter().zip(ends).map(|(a, b)| std::array::from_fn(|i| b[i] - a[i])).collect();
        let positions = start.iter().chain(ends).copied().collect();
        let derivatives = chords.iter().chain(&chords).copied().collect();
        HermitePath::try_new(vec![0.0, 1.0], n, positions, derivatives)
    }

    /// A path, if it is valid: one agent or more; two knots or more, from 0 to 1,
    /// each at least [`MIN_KNOT_GAP`] after the one before; one position and one
    /// derivative per knot per agent (`[knot * agents + agent]`), all finite and
    /// within [`MAX_COORDINATE`].
    pub fn try_new(knots: Vec<f64>, agents: usize, positions: Vec<Point<D>>, derivatives: Vec<Point<D>>) -> Result<Self, PathError> {
        if agents == 0 {
            return Err(PathError::new("agents", None, "must be at least 1".into()));
        }
        if knots.len() < 2 {
            return Err(PathError::new(
                "knots",
                None,
                format!("needs two knots or more, has {}", knots.len()),
            ));
        }
        if knots[0] != 0.0 || knots[knots.len() - 1] != 1.0 {
            return Err(PathError::new("knots", None, "must run from 0 to 1".into()));
        }
        if let Some(i) = knots.windows(2).position(|w| !(w[1] - w[0] >= MIN_KNOT_GAP)) {
            return Err(PathError::new(
                "knots",
                None,
                format!(
                    "must increase by at least {MIN_KNOT_GAP:e}: knot {} is {} after {}",
                    i + 1,
                    knots[i + 1],
                    knots[i]
                ),
            ));
        }
        let expected = knots.len().checked_mul(agents);
        for (key, values) in [("positions", &positions), ("derivatives", &derivatives)] {
            if Some(values.len()) != expected {
                return Err(PathError::new(
                    key,
                    None,
                    format!(
                        "has {} entries; needs one per knot per agent: {} knots × {agents} agents",
                        values.len(),
                        knots.len()
                    ),
                ));
            }
        }
        check_points(&positions, agents, "positions", "knot")?;
        check_points(&derivatives, agents, "derivatives", "knot")?;
        Ok(HermitePath {
            knots,
            agents,
            positions,
            derivatives,
        })
    }

    /// Increasing knots, from 0 to 1.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Number of agents.
    pub fn agents(&self) -> usize {
        self.agents
    }

    /// `positions()[i * agents + j]`: agent j at knot i.
    pub fn positions(&self) -> &[Point<D>] {
        &self.positions
    }

    /// `derivatives()[i * agents + j]`: d/ds of agent j at knot i.
    pub fn derivatives(&self) -> &[Point<D>] {
        &self.derivatives
    }

    /// The knots, the agent count, the positions and the derivatives, to change and
    /// build again with [`HermitePath::try_new`].
    pub fn into_parts(self) -> (Vec<f64>, usize, Vec<Point<D>>, Vec<Point<D>>) {
        (self.knots, self.agents, self.positions, self.derivatives)
    }
}

/// Serde helper: a list of points as nested arrays.
mod point_vec {
    use serde::de::Error;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer, const D: usize>(points: &[[f64; D]], serializer: S) -> Result<S::Ok, S::Error> {
        let rows: Vec<Vec<f64>> = points.iter().map(|p| p.to_vec()).collect();
        rows.serialize(serializer)
    }

    pub fn deserialize<'de, De: Deserializer<'de>, const D: usize>(deserializer: De) -> Result<Vec<[f64; D]>, De::Error> {
        let rows: Vec<Vec<f64>> = Vec::deserialize(deserializer)?;
        rows.into_iter()
            .enumerate()
            .map(|(i, r)| {
                <[f64; D]>::try_from(r.as_slice())
                    .map_err(|_| De::Error::custom(format!("point {i} has {} coordinates, expected {D}", r.len())))
            })
            .collect()
    }
}

impl<const D: usize> HermitePath<D> {
    /// Number of segments (knots - 1).
    pub fn segment_count(&self) -> usize {
        self.knots.len().saturating_sub(1)
    }

    /// Segment index containing s (clamped to the last segment at s = 1).
    pub fn segment_of(&self, s: f64) -> usize {
        let last = self.segment_count().saturating_sub(1);
        match self
            .knots
            .binary_search_by(|k| k.partial_cmp(&s).unwrap_or(std::cmp::Ordering::Less))
        {
            Ok(i) => i.min(last),
            Err(i) => i.saturating_sub(1).min(last),
        }
    }

    /// Bézier control points of agent `agent` on segment `seg`, in the segment's
    /// local parameter u ∈ [0, 1].
    pub fn control_points(&self, seg: usize, agent: usize) -> [Point<D>; 4] {
        let (now, next) = (seg * self.agents + agent, (seg + 1) * self.agents + agent);
        hermite_control_points(
            self.knots[seg + 1] - self.knots[seg],
            self.positions[now],
            self.derivatives[now],
            self.positions[next],
            self.derivatives[next],
        )
    }

    fn local(&self, s: f64) -> (usize, f64, f64) {
        let seg = self.segment_of(s);
        let h = self.knots[seg + 1] - self.knots[seg];
        (seg, ((s - self.knots[seg]) / h).clamp(0.0, 1.0), h)
    }

    /// Arc length of one agent's curve (Gauss–Legendre, 5 points per segment).
    pub fn arc_length(&self, agent: usize) -> f64 {
        (0..self.segment_count())
            .map(|seg| cubic_length(&self.control_points(seg, agent)))
            .sum()
    }

    /// The sum of all agents' arc lengths, segment by segment (memory in order).
    pub fn total_arc_length(&self) -> f64 {
        let n = self.agents;
        // Segments in parallel, summed in order (the same sum whatever the threads).
        let lengths: Vec<f64> = (0..self.segment_count())
            .into_par_iter()
            .map(|seg| {
                let (now, next) = (seg * n..(seg + 1) * n, (seg + 1) * n..(seg + 2) * n);
                group_segment_length(
                    self.knots[seg + 1] - self.knots[seg],
                    &self.positions[now.clone()],
                    &self.derivatives[now],
                    &self.positions[next.clone()],
                    &self.derivatives[next],
                )
            })
            .collect();
        lengths.iter().sum()
    }
}

/// The sum over agents of the lengths of the cubic Hermite pieces of parameter length
/// `h` from positions `p0` and derivatives `d0` to `p1` and `d1`.
pub fn group_segment_length<const D: usize>(h: f64, p0: &[Point<D>], d0: &[Point<D>], p1: &[Point<D>], d1: &[Point<D>]) -> f64 {
    (0..p0.len()).map(|j| hermite_length(h, p0[j], d0[j], p1[j], d1[j])).sum()
}

/// The length of the cubic Hermite piece of parameter length `h` from position `p0`
/// and derivative `d0` to `p1` and `d1` (Gauss–Legendre, 5 points).
pub fn hermite_length<const D: usize>(h: f64, p0: Point<D>, d0: Point<D>, p1: Point<D>, d1: Point<D>) -> f64 {
    cubic_length(&hermite_control_points(h, p0, d0, p1, d1))
}

/// Bézier control points of the cubic Hermite piece of parameter length `h` from
/// position `p0` and derivative `d0` to `p1` and `d1`.
fn hermite_control_points<const D: usize>(h: f64, p0: Point<D>, d0: Point<D>, p1: Point<D>, d1: Point<D>) -> [Point<D>; 4] {
    let mut cp = [p0, p0, p1, p1];
    for c in 0..D {
        cp[1][c] += d0[c] * h / 3.0;
        cp[2][c] -= d1[c] * h / 3.0;
    }
    cp
}

/// Length of a cubic Bézier curve (Gauss–Legendre, 5 points).
fn cubic_length<const D: usize>(cp: &[Point<D>; 4]) -> f64 {
    const X: [f64; 5] = [
        -0.906_179_845_938_664,
        -0.538_469_310_105_683,
        0.0,
        0.538_469_310_105_683,
        0.906_179_845_938_664,
    ];
    const W: [f64; 5] = [
        0.236_926_885_056_189,
        0.478_628_670_499_366,
        0.568_888_888_888_889,
        0.478_628_670_499_366,
        0.236_926_885_056_189,
    ];
    let len: f64 = X
        .iter()
        .zip(W)
        .map(|(x, w)| w * norm(&bezier_derivative(cp, 0.5 * (x + 1.0))))
        .sum();
    0.5 * len
}

impl<const D: usize> GroupPath<D> for HermitePath<D> {
    fn agent_count(&self) -> usize {
        self.agents
    }

    fn breakpoints(&self) -> Vec<f64> {
        // Knots, and a few points inside each piece so short pieces are resolved.
        self.knots
            .windows(2)
            .flat_map(|w| (0..4).map(move |k| w[0] + (w[1] - w[0]) * k as f64 / 4.0))
            .collect()
    }

    fn position(&self, agent: usize, s: f64) -> Point<D> {
        let (seg, u, _) = self.local(s);
        bezier_point(&self.control_points(seg, agent), u)
    }

    fn derivatives_into(&self, s: f64, out: &mut Vec<(Point<D>, Point<D>)>) {
        // One knot lookup for all agents, then the Hermite basis derivatives.
        let (seg, u, h) = self.local(s);
        let n = self.agents;
        let (u2, inv_h, inv_h2) = (u * u, 1.0 / h, 1.0 / (h * h));
        // d/ds: (6u² − 6u)(p0 − p1)/h + (3u² − 4u + 1) d0 + (3u² − 2u) d1.
        let (w_p, w_d0, w_d1) = ((6.0 * u2 - 6.0 * u) * inv_h, 3.0 * u2 - 4.0 * u + 1.0, 3.0 * u2 - 2.0 * u);
        // d²/ds²: (12u − 6)(p0 − p1)/h² + ((6u − 4) d0 + (6u − 2) d1)/h.
        let (a_p, a_d0, a_d1) = ((12.0 * u - 6.0) * inv_h2, (6.0 * u - 4.0) * inv_h, (6.0 * u - 2.0) * inv_h);
        let (p0, p1) = (
            &self.positions[seg * n..(seg + 1) * n],
            &self.positions[(seg + 1) * n..(seg + 2) * n],
        );
        let (d0, d1) = (
            &self.derivatives[seg * n..(seg + 1) * n],
            &self.derivatives[(seg + 1) * n..(seg + 2) * n],
        );
        out.clear();
        out.extend((0..n).map(|k| {
            let dp: Point<D> = std::array::from_fn(|c| p0[k][c] - p1[k][c]);
            (
                std::array::from_fn(|c| w_p * dp[c] + w_d0 * d0[k][c] + w_d1 * d1[k][c]),
                std::array::from_fn(|c| a_p * dp[c] + a_d0 * d0[k][c] + a_d1 * d1[k][c]),
            )
        }));
    }

    fn velocity(&self, agent: usize, s: f64) -> Point<D> {
        let (seg, u, h) = self.local(s);
        let d = bezier_derivative(&self.control_points(seg, agent), u);
        d.map(|x| x / h)
    }

    fn acceleration(&self, agent: usize, s: f64) -> Point<D> {
        let (seg, u, h) = self.local(s);
        let d = bezier_second_derivative(&self.control_points(seg, agent), u);
        d.map(|x| x / (h * h))
    }
}

/// A cubic Bézier curve split at u = 1/2 (de Casteljau): the two halves' control points.
pub fn bezier_split<const D: usize>(cp: &[Point<D>; 4]) -> ([Point<D>; 4], [Point<D>; 4]) {
    let mid = |p: Point<D>, q: Point<D>| -> Point<D> { std::array::from_fn(|c| 0.5 * (p[c] + q[c])) };
    let p01 = mid(cp[0], cp[1]);
    let p12 = mid(cp[1], cp[2]);
    let p23 = mid(cp[2], cp[3]);
    let p012 = mid(p01, p12);
    let p123 = mid(p12, p23);
    let m = mid(p012, p123);
    ([cp[0], p01, p012, m], [m, p123, p23, cp[3]])
}

/// Point of a cubic Bézier curve at u.
pub fn bezier_point<const D: usize>(cp: &[Point<D>; 4], u: f64) -> Point<D> {
    let v = 1.0 - u;
    let (b0, b1, b2, b3) = (v * v * v, 3.0 * u * v * v, 3.0 * u * u * v, u * u * u);
    std::array::from_fn(|c| b0 * cp[0][c] + b1 * cp[1][c] + b2 * cp[2][c] + b3 * cp[3][c])
}

/// d/du of a cubic Bézier curve.
pub fn bezier_derivative<const D: usize>(cp: &[Point<D>; 4], u: f64) -> Point<D> {
    let v = 1.0 - u;
    std::array::from_fn(|c| 3.0 * (v * v * (cp[1][c] - cp[0][c]) + 2.0 * u * v * (cp[2][c] - cp[1][c]) + u * u * (cp[3][c] - cp[2][c])))
}

/// d²/du² of a cubic Bézier curve.
pub fn bezier_second_derivative<const D: usize>(cp: &[Point<D>; 4], u: f64) -> Point<D> {
    std::array::from_fn(|c| 6.0 * ((1.0 - u) * (cp[2][c] - 2.0 * cp[1][c] + cp[0][c]) + u * (cp[3][c] - 2.0 * cp[2][c] + cp[1][c])))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cubic Hermite piece reproduces a parabola exactly; its length against the
    /// closed form ∫₀¹ √(1 + 4u²) du = (2√5 + asinh 2)/4, over parameter lengths that
    /// scale the derivatives.
    #[test]
    fn hermite_length_of_a_parabola_is_the_closed_form() {
        let exact = (2.0 * 5f64.sqrt() + 2f64.asinh()) / 4.0;
        for h in [1.0, 0.01, 250.0] {
            let length = hermite_length(h, [0.0, 0.0], [1.0 / h, 0.0], [1.0, 1.0], [1.0 / h, 2.0 / h]);
            assert!((length - exact).abs() < 1e-5 * exact, "h = {h}: {length} against {exact}");
        }
        let straight = hermite_length(2.0, [1.0, 2.0], [1.5, -2.0], [4.0, -2.0], [1.5, -2.0]);
        assert!((straight - 5.0).abs() < 1e-13, "a straight piece is its chord: {straight}");
    }

    fn sample_path() -> HermitePath<2> {
        // One agent on x = s³, y = sin(s), knots 0, 0.4, 1 with exact derivatives.
        let knots = vec![0.0, 0.4, 1.0];
        let positions = knots.iter().map(|&s: &f64| [s * s * s, s.sin()]).collect();
        let derivatives = knots.iter().map(|&s: &f64| [3.0 * s * s, s.cos()]).collect();
        HermitePath::try_new(knots, 1, positions, derivatives).expect("a valid test path")
    }

    #[test]
    fn hermite_interpolates_knots_and_derivatives() {
        let p = sample_path();
        for (i, &s) in p.knots.iter().enumerate() {
            let x = p.position(0, s);
            assert!((x[0] - p.positions[i][0]).abs() < 1e-15, "position at knot {i}");
            let v = p.velocity(0, s);
            let expected = p.derivatives[i];
            assert!(
                (v[0] - expected[0]).abs() < 1e-12 && (v[1] - expected[1]).abs() < 1e-12,
                "derivative at knot {i}"
            );
        }
        // A cubic in x is reproduced exactly.
        for k in 0..=20 {
            let s = k as f64 / 20.0;
            assert!((p.position(0, s)[0] - s * s * s).abs() < 1e-14, "cubic reproduced at {s}");
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let p = sample_path();
        let h = 1e-6;
        for &s in &[0.1, 0.3, 0.55, 0.9] {
            let v = p.velocity(0, s);
            let fd: Vec<f64> = (0..2)
                .map(|c| (p.position(0, s + h)[c] - p.position(0, s - h)[c]) / (2.0 * h))
                .collect();
            assert!((v[0] - fd[0]).abs() < 1e-7 && (v[1] - fd[1]).abs() < 1e-7, "velocity at {s}");
            let a = p.acceleration(0, s);
            let fd2: Vec<f64> = (0..2)
                .map(|c| (p.velocity(0, s + h)[c] - p.velocity(0, s - h)[c]) / (2.0 * h))
                .collect();
            assert!((a[0] - fd2[0]).abs() < 1e-5 && (a[1] - fd2[1]).abs() < 1e-5, "acceleration at {s}");
        }
    }

    #[test]
    fn batched_derivatives_equal_the_per_agent_ones() {
        // Three agents on two pieces: the Hermite basis form against the Bézier form.
        let p = HermitePath::<2>::try_new(
            vec![0.0, 0.3, 1.0],
            3,
            vec![
                [0.0, 0.0],
                [1.0, 2.0],
                [-1.0, 0.5],
                [2.0, 1.0],
                [0.0, 3.0],
                [1.0, -1.0],
                [4.0, 0.0],
                [2.0, 2.0],
                [0.0, 0.0],
            ],
            vec![
                [1.0, 0.0],
                [0.5, -2.0],
                [3.0, 1.0],
                [0.0, 2.0],
                [-1.0, 1.0],
                [2.0, 2.0],
                [1.0, 1.0],
                [0.0, -3.0],
                [-2.0, 0.5],
            ],
        )
        .expect("a valid test path");
        let mut out = Vec::new();
        for &s in &[0.0, 0.1, 0.3, 0.31, 0.7, 1.0] {
            p.derivatives_into(s, &mut out);
            assert_eq!(out.len(), 3, "one pair per agent");
            for (k, (d, c)) in out.iter().enumerate() {
                let (dv, cv) = (p.velocity(k, s), p.acceleration(k, s));
                for i in 0..2 {
                    assert!((d[i] - dv[i]).abs() < 1e-12 * (1.0 + dv[i].abs()), "velocity of {k} at {s}");
                    assert!((c[i] - cv[i]).abs() < 1e-10 * (1.0 + cv[i].abs()), "acceleration of {k} at {s}");
                }
            }
        }
    }

    #[test]
    fn arc_length_of_a_straight_segment() {
        let p = HermitePath::<2>::try_new(vec![0.0, 1.0], 1, vec![[0.0, 0.0], [3.0, 4.0]], vec![[3.0, 4.0], [3.0, 4.0]])
            .expect("a valid test path");
        assert!((p.arc_length(0) - 5.0).abs() < 1e-12, "length 5");
    }

    #[test]
    fn invalid_paths_are_refused_naming_the_field() {
        let key = |r: Result<HermitePath<2>, PathError>| r.expect_err("invalid").key;
        let two = vec![[0.0, 0.0]; 2];
        assert_eq!(key(HermitePath::try_new(vec![0.0, 1.0], 0, vec![], vec![])), "agents", "no agent");
        assert_eq!(
            key(HermitePath::try_new(vec![0.0], 1, vec![[0.0; 2]], vec![[0.0; 2]])),
            "knots",
            "one knot"
        );
        assert_eq!(
            key(HermitePath::try_new(vec![0.0, 0.5], 1, two.clone(), two.clone())),
            "knots",
            "not to 1"
        );
        assert_eq!(
            key(HermitePath::try_new(
                vec![0.0, 1e-20, 0.5, 1.0],
                1,
                vec![[0.0; 2]; 4],
                vec![[0.0; 2]; 4]
            )),
            "knots",
            "knots closer than the gap"
        );
        assert_eq!(
            key(HermitePath::try_new(vec![0.0, 1.0], 1, two.clone(), vec![[0.0; 2]])),
            "derivatives",
            "length"
        );
        let e = HermitePath::try_new(
            vec![0.0, 1.0],
            2,
            vec![[0.0; 2], [1.0, 0.0], [0.0, 1.0], [1.0, f64::NAN]],
            vec![[0.0; 2]; 4],
        )
        .expect_err("NaN");
        assert_eq!((e.key, e.agent), ("positions", Some(1)), "{e}");
        let e = HermitePath::try_new(vec![0.0, 1.0], 1, two.clone(), vec![[0.0; 2], [1e101, 0.0]]).expect_err("huge");
        assert_eq!(e.key, "derivatives", "{e}");
        assert!(HermitePath::try_new(vec![0.0, 1.0], 1, two.clone(), two).is_ok(), "valid");
        let text = r#"{"knots": [0, 0.5], "agents": 1, "positions": [[0, 0], [1, 1]], "derivatives": [[0, 0], [1, 1]]}"#;
        let e = serde_json::from_str::<HermitePath<2>>(text).expect_err("read through try_new");
        assert!(e.to_string().contains("knots"), "{e}");
    }
}
