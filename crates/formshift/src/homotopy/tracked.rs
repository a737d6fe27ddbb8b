//! What tracking gives: the roots at shared knots (joint tracking) or each on its
//! own path (per-root tracking), and how both are sampled.

use super::problem::{Prepared, Reduced};
use num_complex::Complex64 as C64;
use rayon::prelude::*;

/// The tracked root paths, in normalised coordinates.
#[derive(Clone, Debug)]
pub struct Tracked {
    /// Knots in μ = ln(s / (1 - s)), increasing: the accepted steps of joint tracking,
    /// the shared knots of per-root tracking.
    pub knots: Vec<f64>,
    /// The roots: at the knots, or each on its own path ([`Tracked::at_knots`]).
    pub roots: TrackedRoots,
    /// Goal index reached by each agent.
    pub goal_of: Vec<usize>,
    /// The smallest distance between two roots at the knots (per-root tracking), or an
    /// upper bound on it (joint tracking: each nearest-neighbour distance of the last
    /// sweep plus both roots' final corrections); either way an upper bound on the
    /// path's separation. Normalised; ∞ if no root moved.
    pub knot_separation: f64,
    /// Per-root tracking: the sum over agents of the tracked paths' lengths, each
    /// agent's cubic pieces between its own steps and the straight pieces from its
    /// start point and to its goal point. Normalised. (Joint steps are long in μ for
    /// most roots, and the path in σ follows them more closely than the cubics in μ.)
    pub length: Option<f64>,
    /// Counters for the summary and benchmarks.
    pub stats: TrackStats,
}

/// Every agent at the knots, in start order.
#[derive(Clone, Debug)]
pub struct AtKnots {
    /// `positions[i][j]`: agent j at knot i.
    pub positions: Vec<Vec<C64>>,
    /// `tangents[i][j]`: dz/dμ of agent j at knot i.
    pub tangents: Vec<Vec<C64>>,
}

/// How [`Tracked`] holds the roots.
#[derive(Clone, Debug)]
pub enum TrackedRoots {
    /// Joint tracking: every agent at every knot.
    AtKnots(AtKnots),
    /// Per-root tracking: each moving root at its own knots (in kernel order). Far
    /// smaller than the roots at all shared knots, which only the candidates that
    /// are certified or win need.
    PerRoot(Vec<RootPath>),
}

impl Tracked {
    /// Every agent at the knots: as tracked, or sampled from each root's own path.
    pub(crate) fn at_knots(&self, reduced: &Reduced, prepared: &Prepared) -> std::borrow::Cow<'_, AtKnots> {
        match &self.roots {
            TrackedRoots::AtKnots(at) => std::borrow::Cow::Borrowed(at),
            TrackedRoots::PerRoot(paths) => std::borrow::Cow::Owned(sample_at_knots(paths, &self.knots, reduced, prepared)),
        }
    }
}

/// Work counters of one tracking run.
#[derive(Clone, Debug, Default)]
pub struct TrackStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Rejections because the predictor was too far from the corrected roots.
    pub rejected_predictor: usize,
    /// Rejections because the corrector did not converge.
    pub rejected_corrector: usize,
    /// Rejections because inclusion discs overlapped or a root moved too far.
    pub rejected_isolation: usize,
    /// Corrector sweeps (each evaluates the active roots against all n).
    pub sweeps: usize,
    /// Root evaluations in all sweeps (a full sweep is n of them, each O(n)).
    pub root_evaluations: usize,
    /// Whether each root was tracked on its own, at its own steps ([`RootTrackingOptions::per_root_from`]);
    /// then `accepted` and the rejections count root steps, `sweeps` is the passes over
    /// all start and goal points divided by the number of moving roots, and
    /// `worst_disc_ratio` is the largest move of a disc-certified step over its limit
    /// (0.8 of the isolating radius).
    pub per_root: bool,
    /// Root steps certified by a tube over the whole step (per-root tracking only).
    pub tube_steps: usize,
    /// Smallest ratio of a Smith disc radius to half the nearest-neighbour distance
    /// margin seen at an accepted knot (`< 1` always; small is comfortable).
    pub worst_disc_ratio: f64,
}

/// Cubic Hermite extrapolation (or interpolation) through two knots.
pub(crate) fn hermite(s0: f64, z0: C64, t0: C64, s1: f64, z1: C64, t1: C64, s: f64) -> C64 {
    let h = s1 - s0;
    let u = (s - s0) / h;
    let u2 = u * u;
    let u3 = u2 * u;
    let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
    let h10 = u3 - 2.0 * u2 + u;
    let h01 = -2.0 * u3 + 3.0 * u2;
    let h11 = u3 - u2;
    z0 * h00 + t0 * (h10 * h) + z1 * h01 + t1 * (h11 * h)
}

/// One root's path at its own knots, in normalised coordinates.
#[derive(Clone, Debug)]
pub(crate) struct RootPath {
    /// The root's start point.
    pub start: C64,
    /// `ln |c|` and `c/|c|` of the first-order start offset `z - a = c e^μ` (the
    /// direction once, not a sine and cosine per sample).
    offset_ln: f64,
    offset_dir: C64,
    /// Knots in μ, increasing; before the first the root is at its first-order start.
    pub knots: Vec<f64>,
    /// The root at each knot.
    pub z: Vec<C64>,
    /// dz/dμ at each knot.
    pub t: Vec<C64>,
    /// Certified isolating radius at each knot.
    pub radius: Vec<f64>,
    /// The end expansion after the last knot, once the root is next to its goal point.
    pub end: Option<EndExpansion>,
    /// Accepted steps.
    pub accepted: usize,
    /// Steps refused before any pass (the predicted move was too large).
    pub rejected_move: usize,
    /// Steps refused because the predictor was too far off.
    pub rejected_predictor: usize,
    /// Steps refused because the corrector did not converge.
    pub rejected_corrector: usize,
    /// Steps refused by the certificate (no isolating disc, or the move left it).
    pub rejected_isolation: usize,
    /// O(n) passes.
    pub passes: usize,
    /// Accepted steps certified by a tube (tube (`per_root::Tube`)); the others by the discs at both ends.
    pub tube_steps: usize,
    /// The largest move of a disc-certified step over its limit (0.8 of the smaller
    /// isolating radius).
    pub worst_disc_ratio: f64,
}

impl RootPath {
    /// Position and dz/dμ outside the tracked stretch: the first-order start before the
    /// first knot, the last knot (or the end expansion) from the last knot on.
    fn outside(&self, mu: f64) -> (C64, C64) {
        let last = self.knots.len() - 1;
        if mu < self.knots[0] {
            let offset = self.offset_dir * (self.offset_ln + mu).exp();
            return (self.start + offset, offset);
        }
        match self.end {
            Some(end) if mu > self.knots[last] => end.at(mu),
            _ => (self.z[last], self.t[last]),
        }
    }

    /// Position and dz/dμ on piece i (`knots[i] <= mu < knots[i + 1]`): the knot's own
    /// values on it, the cubic between.
    fn on_piece(&self, i: usize, mu: f64) -> (C64, C64) {
        if mu == self.knots[i] {
            return (self.z[i], self.t[i]);
        }
        let (s0, s1) = (self.knots[i], self.knots[i + 1]);
        (
            hermite(s0, self.z[i], self.t[i], s1, self.z[i + 1], self.t[i + 1], mu),
            hermite_derivative(s0, self.z[i], self.t[i], s1, self.z[i + 1], self.t[i + 1], mu),
        )
    }

    /// A path with no knot yet, from start point `start` with first-order start offset
    /// `z - start = dir e^(ln + μ)`.
    pub(crate) fn new(start: C64, offset_ln: f64, offset_dir: C64) -> Self {
        RootPath {
            start,
            offset_ln,
            offset_dir,
            knots: Vec::new(),
            z: Vec::new(),
            t: Vec::new(),
            radius: Vec::new(),
            end: None,
            accepted: 0,
            rejected_move: 0,
            rejected_predictor: 0,
            rejected_corrector: 0,
            rejected_isolation: 0,
            passes: 0,
            tube_steps: 0,
            worst_disc_ratio: 0.0,
        }
    }

    /// Appends an accepted knot: μ, the root, dz/dμ and its isolating radius.
    pub(crate) fn push(&mut self, mu: f64, z: C64, t: C64, radius: f64) {
        self.knots.push(mu);
        self.z.push(z);
        self.t.push(t);
        self.radius.push(radius);
    }

    /// The path's length from its start point to `goal`: the cubic pieces
    /// between its knots, and straight pieces from the start point to the first knot
    /// and from the last knot to the goal point (to first order the path is straight
    /// there: `z - a ∝ e^μ` before the first knot, `z - b ∝ e^{-μ}` after the last).
    pub(crate) fn length(&self, goal: C64) -> f64 {
        let point = |z: C64| [z.re, z.im];
        let last = self.knots.len() - 1;
        let pieces: f64 = (0..last)
            .map(|i| {
                let h = self.knots[i + 1] - self.knots[i];
                crate::path::hermite_length(h, point(self.z[i]), point(self.t[i]), point(self.z[i + 1]), point(self.t[i + 1]))
            })
            .sum();
        (self.z[0] - self.start).norm() + pieces + (goal - self.z[last]).norm()
    }

    /// Positions and dz/dμ at increasing μ values.
    pub fn sample(&self, mus: &[f64]) -> (Vec<C64>, Vec<C64>) {
        let mut cursor = Cursor::default();
        mus.iter().map(|&mu| cursor.at(self, mu)).unzip()
    }
}

/// The quintic through z, dz/ds and d²z/ds² at s0 and at s1, at s.
#[allow(clippy::too_many_arguments)]
pub(crate) fn quintic(s0: f64, z0: C64, t0: C64, b0: C64, s1: f64, z1: C64, t1: C64, b1: C64, s: f64) -> C64 {
    let h = s1 - s0;
    let u = (s - s0) / h;
    let (u2, u3) = (u * u, u * u * u);
    let (u4, u5) = (u3 * u, u3 * u2);
    let value1 = 10.0 * u3 - 15.0 * u4 + 6.0 * u5;
    let slope0 = u - 6.0 * u3 + 8.0 * u4 - 3.0 * u5;
    let slope1 = -4.0 * u3 + 7.0 * u4 - 3.0 * u5;
    let bend0 = 0.5 * (u2 - 3.0 * u3 + 3.0 * u4 - u5);
    let bend1 = 0.5 * (u3 - 2.0 * u4 + u5);
    z0 * (1.0 - value1) + z1 * value1 + (t0 * slope0 + t1 * slope1) * h + (b0 * bend0 + b1 * bend1) * (h * h)
}

/// d/dμ of [`hermite`].
pub(crate) fn hermite_derivative(s0: f64, z0: C64, t0: C64, s1: f64, z1: C64, t1: C64, s: f64) -> C64 {
    let h = s1 - s0;
    let u = (s - s0) / h;
    let u2 = u * u;
    let d00 = 6.0 * u2 - 6.0 * u;
    let d10 = 3.0 * u2 - 4.0 * u + 1.0;
    let d11 = 3.0 * u2 - 2.0 * u;
    (z0 - z1) * (d00 / h) + t0 * d10 + t1 * d11
}

/// The first-order path after a root's last knot: `z = goal + dir exp(ln - μ)`,
/// as `z - b_k ≈ -γ / (λ e_k)` next to goal point b_k.
#[derive(Clone, Copy, Debug)]
pub(crate) struct EndExpansion {
    /// The goal point.
    pub goal: C64,
    /// `ln` of the offset's length at μ = 0.
    pub ln: f64,
    /// The unit direction of the offset from the goal point.
    pub dir: C64,
}

impl EndExpansion {
    fn at(&self, mu: f64) -> (C64, C64) {
        let offset = self.dir * (self.ln - mu).exp();
        (self.goal + offset, -offset)
    }
}

/// Every agent at the shared knots, in start order (agents that never move keep their
/// place, with no tangent).
pub(crate) fn sample_at_knots(paths: &[RootPath], knots: &[f64], reduced: &Reduced, prepared: &Prepared) -> AtKnots {
    // In blocks of knots: the rows written for one root are still in cache for the next.
    const BLOCK: usize = 128;
    let n = reduced.start.len();
    let mut positions = vec![vec![C64::new(0.0, 0.0); n]; knots.len()];
    let mut tangents = positions.clone();
    positions
        .par_chunks_mut(BLOCK)
        .zip(tangents.par_chunks_mut(BLOCK))
        .enumerate()
        .for_each(|(b, (p, t))| {
            let mus = &knots[b * BLOCK..b * BLOCK + p.len()];
            for (path, &agent) in paths.iter().zip(&reduced.moving_agents) {
                let mut cursor = Cursor::from(path, mus[0]);
                for ((p, t), &mu) in p.iter_mut().zip(t.iter_mut()).zip(mus) {
                    (p[agent], t[agent]) = cursor.at(path, mu);
                }
            }
            for p in p.iter_mut() {
                for (&(agent, _), &z) in reduced.fixed.iter().zip(&prepared.fixed) {
                    p[agent] = z;
                }
            }
        });
    AtKnots { positions, tangents }
}

/// The smallest distance between two roots (moving or fixed) at any of the knots (an
/// upper bound on the separation along the path), by the verifier's sweep over
/// successive knots.
pub(crate) fn knot_separation(paths: &[RootPath], knots: &[f64], fixed: &[C64]) -> f64 {
    let mut cursors: Vec<Cursor> = paths.iter().map(|p| Cursor::from(p, knots[0])).collect();
    let points = |k: usize| -> Vec<[f64; 2]> {
        let moving = paths.iter().zip(&mut cursors).map(|(p, c)| c.at(p, knots[k]).0);
        moving.chain(fixed.iter().copied()).map(|z| [z.re, z.im]).collect()
    };
    crate::geometry::closest_pair_over(knots.len(), points).map_or(f64::INFINITY, |c| c.3)
}

/// Evaluates a root's path at increasing μ in amortised O(1).
#[derive(Default)]
struct Cursor {
    piece: usize,
}

impl Cursor {
    /// A cursor for increasing μ from `mu` on.
    fn from(p: &RootPath, mu: f64) -> Cursor {
        let last = p.knots.len() - 1;
        Cursor {
            piece: p.knots.partition_point(|&k| k <= mu).saturating_sub(1).min(last.saturating_sub(1)),
        }
    }

    fn at(&mut self, p: &RootPath, mu: f64) -> (C64, C64) {
        let last = p.knots.len() - 1;
        if mu < p.knots[0] || mu >= p.knots[last] {
            return p.outside(mu);
        }
        while p.knots[self.piece + 1] <= mu {
            self.piece += 1;
        }
        p.on_piece(self.piece, mu)
    }
}
