//! The independent verifier: certifies a set of trajectories over continuous time.
//!
//! It knows nothing about planners. It takes trajectories either as a planned group
//! path (piecewise cubic in s) with a time law, or as samples in time joined by
//! straight lines (a CSV from any tool), and certifies
//! - the minimum pairwise separation over all t, between samples too (branch and
//!   bound on Bézier control-point boxes; candidate pairs from a uniform grid, so
//!   the cost is near-linear in the number of agents),
//! - that the final positions are the goal set (agents are anonymous),
//! - the maximum speed and acceleration,
//! - the minimum clearance between every agent and every stationary obstacle.
//!
//! It is a crate of its own so that Cargo enforces the independence: it depends on
//! `formshift-motion` (geometry, paths, time laws, affine maps) and on no planner.

// `!(x <= limit)` is deliberate throughout: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod affine;
mod clearance;
mod pieces;

use formshift_motion::geometry::{closest_pair, closest_pair_over, diameter, norm, Aabb, Grid, Obstacle, Point};
use formshift_motion::path::HermitePath;
use formshift_motion::poly::{bezier_halves, bezier_middle, PiecewisePoly};
use formshift_motion::timing::TimeLaw;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Trajectories to verify.
#[derive(Clone, Debug)]
pub enum Trajectories<const D: usize> {
    /// A group path in s and the time law that runs it.
    Planned {
        /// Geometry.
        path: HermitePath<D>,
        /// Timing.
        law: TimeLaw,
    },
    /// Positions at sample times, straight lines in between.
    Sampled(Sampled<D>),
    /// Degree-7 pieces per agent in time, as a flight controller flies them (the
    /// firmware's rule at joints, the last point held after the end).
    Pieces {
        /// Each agent's trajectory, in agent order.
        agents: Vec<PiecewisePoly<D>>,
        /// Whether the drone evaluates them in float32 (coefficients already rounded to
        /// float32): every certified distance then allows for float32 Horner
        /// ([`formshift_motion::poly::Piece::evaluation_allowance`]).
        float32: bool,
    },
    /// An affine motion of a formation (the continuum planner's output).
    Affine {
        /// x(s) = Q(s) X + b(s).
        map: formshift_motion::affine::AffineMap<D>,
        /// The formation X, in agent order.
        start: Vec<Point<D>>,
        /// Timing.
        law: TimeLaw,
    },
}

pub use formshift_motion::trajectory::Sampled;

/// What to check besides separation.
#[derive(Clone, Debug, Default)]
pub struct VerifyOptions<const D: usize> {
    /// Agent radius: separation must be at least twice this.
    pub radius: f64,
    /// Goal set the final positions must equal (any order).
    pub goal: Option<Vec<Point<D>>>,
    /// Largest distance of a final position from its goal point; `None` picks 1e-9
    /// of the goal set's diameter.
    pub goal_tolerance: Option<f64>,
    /// Stationary obstacles no agent may touch.
    pub obstacles: Vec<Obstacle>,
    /// Gap every agent must keep from every obstacle beyond its radius.
    pub clearance: f64,
}

/// Certified minimum clearance between the agents and the obstacles over continuous
/// time: the gap between an agent's disc (or ball) and the nearest obstacle, that is
/// the distance from its centre minus the radius (negative when they overlap).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Clearance {
    /// Certified lower bound.
    pub min: f64,
    /// A gap actually attained (an upper bound on the minimum).
    pub attained: f64,
    /// Time at which `attained` occurs.
    pub at_t: f64,
    /// The agent.
    pub agent: usize,
    /// The obstacle, by its index in the scenario.
    pub obstacle: usize,
}

/// Certified minimum pairwise distance over continuous time.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Separation {
    /// Certified lower bound.
    pub min: f64,
    /// A distance actually attained (an upper bound on the minimum).
    pub attained: f64,
    /// Time at which `attained` occurs.
    pub at_t: f64,
    /// The two agents.
    pub agents: (usize, usize),
}

/// A maximum over agents and continuous time.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Extremum {
    /// Upper bound (certified for planned trajectories).
    pub bound: f64,
    /// A value actually attained.
    pub attained: f64,
    /// Agent attaining it.
    pub agent: usize,
    /// Time at which it is attained.
    pub at_t: f64,
}

/// How speed and acceleration were obtained.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum MotionBasis {
    /// Certified bounds over continuous time (a piecewise cubic path, an affine motion,
    /// or degree-7 pieces).
    Certified,
    /// Straight lines between samples: exact speeds; acceleration by finite differences
    /// at the samples (a piecewise linear motion has impulsive acceleration).
    PiecewiseLinear,
}

/// Whether the final positions are the goal set.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct GoalCheck {
    /// Largest distance from a final position to its matched goal point.
    pub max_error: f64,
    /// The tolerance used.
    pub tolerance: f64,
    /// Every goal point is matched by exactly one agent within tolerance.
    pub reached: bool,
    /// Agents not matched to a free goal point within tolerance.
    pub unmatched: Vec<usize>,
}

/// Everything the verifier certifies.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Report {
    /// Number of agents.
    pub agents: usize,
    /// Duration in seconds.
    pub duration: f64,
    /// Minimum separation over [0, T]; `None` for a single agent.
    pub separation: Option<Separation>,
    /// Closest pair distance at t = 0.
    pub start_separation: Option<f64>,
    /// Closest pair distance at t = T.
    pub end_separation: Option<f64>,
    /// Maximum speed.
    pub speed: Extremum,
    /// Maximum acceleration.
    pub acceleration: Extremum,
    /// How speed and acceleration were computed.
    pub motion_basis: MotionBasis,
    /// Goal check, if a goal set was given.
    pub goal: Option<GoalCheck>,
    /// Agent radius checked against.
    pub radius: f64,
    /// Clearance from the obstacles; `None` without obstacles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance: Option<Clearance>,
    /// The gap required between an agent and an obstacle.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub required_clearance: f64,
    /// The speed and acceleration limits checked, when given ([`Report::check_limits`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<LimitCheck>,
}

/// Speed and acceleration limits against the motion's bounds.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct LimitCheck {
    /// Largest speed allowed (`None`: no limit).
    pub max_speed: Option<f64>,
    /// Largest acceleration allowed (`None`: no limit).
    pub max_accel: Option<f64>,
    /// The speed bound is within `max_speed`.
    pub speed_ok: bool,
    /// The acceleration bound is within `max_accel`.
    pub accel_ok: bool,
}

impl Report {
    /// Certified: no two agents (discs of `radius`) ever touch, no agent comes closer to
    /// an obstacle than the required clearance (nor touches one), the goal (if given) is
    /// reached, and the limits (if checked) hold.
    pub fn passed(&self) -> bool {
        self.separation_ok()
            && self.clearance_ok()
            && self.goal.as_ref().is_none_or(|g| g.reached)
            && self.limits.as_ref().is_none_or(|l| l.speed_ok && l.accel_ok)
    }

    /// Checks the motion's speed and acceleration bounds (certified for planned
    /// motions; for samples, exact speeds and finite-difference accelerations) against
    /// the limits given; a limit that is `None` or infinite is no limit.
    pub fn check_limits(&mut self, max_speed: Option<f64>, max_accel: Option<f64>) {
        let limit = |x: Option<f64>| x.filter(|v| v.is_finite());
        let (max_speed, max_accel) = (limit(max_speed), limit(max_accel));
        if max_speed.is_none() && max_accel.is_none() {
            return;
        }
        let within = |bound: f64, limit: Option<f64>| limit.is_none_or(|l| bound <= l);
        self.limits = Some(LimitCheck {
            max_speed,
            max_accel,
            speed_ok: within(self.speed.bound, max_speed),
            accel_ok: within(self.acceleration.bound, max_accel),
        });
    }

    /// The certified clearance is at least the required one, and positive.
    pub fn clearance_ok(&self) -> bool {
        self.clearance
            .as_ref()
            .is_none_or(|c| c.min >= self.required_clearance && c.min > 0.0)
    }

    /// The certified separation exceeds twice the radius (and is positive).
    pub fn separation_ok(&self) -> bool {
        self.separation.as_ref().is_none_or(|s| s.min > 2.0 * self.radius && s.min > 0.0)
    }

    /// Separation along the path over the smaller endpoint separation.
    pub fn separation_ratio(&self) -> Option<f64> {
        let s = self.separation.as_ref()?;
        let ends = self.start_separation?.min(self.end_separation?);
        Some(s.min / ends)
    }
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// Rounding units, at the largest coordinate of a motion, taken off every certified
/// distance: a position evaluated anywhere on the path (by an agent, in a CSV) in double
/// precision lies within a few units of the exact one, so the bound holds for what is
/// written and flown, not only for the exact path. Far from the origin a unit is large
/// (1/8 at 9·10¹⁴), and the allowance says so.
pub const ROUNDING_UNITS: f64 = 16.0;

/// [`ROUNDING_UNITS`] rounding units at coordinates up to `largest` in magnitude.
pub fn rounding_allowance(largest: f64) -> f64 {
    ROUNDING_UNITS * f64::EPSILON * largest
}

/// The largest coordinate magnitude at the knots of a motion.
fn largest_knot_coordinate<const D: usize, const N: usize>(src: &dyn Segments<D, N>) -> f64 {
    (0..=src.segments())
        .flat_map(|k| (0..src.agents()).map(move |j| (k, j)))
        .map(|(k, j)| src.knot(k, j).iter().fold(0.0f64, |m, x| m.max(x.abs())))
        .fold(0.0, f64::max)
}

impl Separation {
    /// The bound lowered by `allowance` (the attained distance is what was measured).
    pub(crate) fn less(mut self, allowance: f64) -> Separation {
        self.min -= allowance;
        self
    }
}

impl Clearance {
    /// The bound lowered by `allowance`.
    pub(crate) fn less(mut self, allowance: f64) -> Clearance {
        self.min -= allowance;
        self
    }
}

/// Relative accuracy of the branch-and-bound searches.
pub const DEFAULT_RELATIVE_ACCURACY: f64 = 1e-9;

/// A motion cut into segments shared by every agent, each agent's part of a segment a
/// Bézier curve of N control points (cubic: 4).
trait Segments<const D: usize, const N: usize>: Sync {
    fn agents(&self) -> usize;
    fn segments(&self) -> usize;
    fn control_points(&self, seg: usize, agent: usize) -> [Point<D>; N];
    fn time(&self, seg: usize, u: f64) -> f64;
    fn knot(&self, knot: usize, agent: usize) -> Point<D>;
}

struct PlannedSegments<'a, const D: usize> {
    path: &'a HermitePath<D>,
    law: &'a TimeLaw,
}

impl<const D: usize> Segments<D, 4> for PlannedSegments<'_, D> {
    fn agents(&self) -> usize {
        self.path.agents()
    }
    fn segments(&self) -> usize {
        self.path.segment_count()
    }
    fn control_points(&self, seg: usize, agent: usize) -> [Point<D>; 4] {
        self.path.control_points(seg, agent)
    }
    fn time(&self, seg: usize, u: f64) -> f64 {
        let k = &self.path.knots();
        self.law.t_of_s(k[seg] + u * (k[seg + 1] - k[seg]))
    }
    fn knot(&self, knot: usize, agent: usize) -> Point<D> {
        self.path.positions()[knot * self.path.agents() + agent]
    }
}

impl<const D: usize> Segments<D, 4> for Sampled<D> {
    fn agents(&self) -> usize {
        self.agents()
    }
    fn segments(&self) -> usize {
        self.times().len().saturating_sub(1)
    }
    fn control_points(&self, seg: usize, agent: usize) -> [Point<D>; 4] {
        let p0 = self.positions()[seg * self.agents() + agent];
        let p3 = self.positions()[(seg + 1) * self.agents() + agent];
        // Degree elevation: the straight line as a cubic Bézier.
        let p1 = std::array::from_fn(|c| (2.0 * p0[c] + p3[c]) / 3.0);
        let p2 = std::array::from_fn(|c| (p0[c] + 2.0 * p3[c]) / 3.0);
        [p0, p1, p2, p3]
    }
    fn time(&self, seg: usize, u: f64) -> f64 {
        self.times()[seg] + u * (self.times()[seg + 1] - self.times()[seg])
    }
    fn knot(&self, knot: usize, agent: usize) -> Point<D> {
        self.positions()[knot * self.agents() + agent]
    }
}

/// Certified minimum of |B(u)| over u ∈ [0, 1] for a Bézier curve B, refined only
/// while it can matter (below `stop_above`). Returns (lower bound, attained, u).
fn min_norm<const D: usize, const N: usize>(cp: [Point<D>; N], stop_above: f64, tol: f64) -> (f64, f64, f64) {
    let mut upper = norm(&cp[0]);
    let mut at = 0.0;
    let end = norm(&cp[N - 1]);
    if end < upper {
        upper = end;
        at = 1.0;
    }
    let mut lower = f64::INFINITY;
    let mut stack = vec![(cp, 0.0, 1.0, 0u32)];
    while let Some((piece, u0, u1, depth)) = stack.pop() {
        let lb = Aabb::of_points(&piece).origin_distance_2().sqrt();
        let um = 0.5 * (u0 + u1);
        let mid = norm(&bezier_middle(&piece));
        if mid < upper {
            upper = mid;
            at = um;
        }
        if lb >= stop_above || lb >= upper || upper - lb <= tol || depth >= 52 {
            lower = lower.min(lb);
            continue;
        }
        let (l, r) = bezier_halves(&piece);
        stack.push((l, u0, um, depth + 1));
        stack.push((r, um, u1, depth + 1));
    }
    (lower.min(upper), upper, at)
}

/// The length the separation search's accuracy is relative to: the larger diameter
/// of the first and the last formation.
fn separation_scale<const D: usize>(first: &[Point<D>], last: &[Point<D>]) -> f64 {
    diameter(first).max(diameter(last)).max(1e-300)
}

fn separation<const D: usize, const N: usize>(src: &dyn Segments<D, N>, accuracy: f64) -> Option<(Separation, f64, f64)> {
    let n = src.agents();
    if n < 2 {
        return None;
    }
    let knots = src.segments() + 1;
    let knot_points = |i: usize| -> Vec<Point<D>> { (0..n).map(|j| src.knot(i, j)).collect() };
    // Upper bound from the knots.
    let (first_points, last_points) = (knot_points(0), knot_points(knots - 1));
    let first = closest_pair(&first_points).expect("two agents or more").2;
    let last = closest_pair(&last_points).expect("two agents or more").2;
    let (knot_best, i0, j0, d0) = closest_pair_over(knots, &knot_points).expect("two agents or more");
    let tol = accuracy * separation_scale(&first_points, &last_points);
    let u0 = d0;
    let best_knot = Separation {
        min: d0,
        attained: d0,
        at_t: if knot_best == 0 {
            src.time(0, 0.0)
        } else {
            src.time(knot_best - 1, 1.0)
        },
        agents: (i0, j0),
    };
    let per_segment: Vec<Separation> = (0..src.segments())
        .into_par_iter()
        .map(|seg| {
            let cps: Vec<[Point<D>; N]> = (0..n).map(|j| src.control_points(seg, j)).collect();
            let boxes: Vec<Aabb<D>> = cps.iter().map(|cp| Aabb::of_points(cp)).collect();
            let mut extents: Vec<f64> = boxes.iter().map(|b| b.extent()).collect();
            let mid = extents.len() / 2;
            let median = *extents.select_nth_unstable_by(mid, f64::total_cmp).1;
            let grid = Grid::new(boxes, u0.max(2.0 * median));
            let mut marks = vec![0u32; n];
            let mut best = Separation {
                min: u0,
                attained: f64::INFINITY,
                at_t: 0.0,
                agents: (0, 0),
            };
            let mut attained = u0;
            for i in 0..n {
                grid.neighbours(i, u0, true, &mut marks, |j, _| {
                    let diff: [Point<D>; N] = std::array::from_fn(|k| std::array::from_fn(|c| cps[i][k][c] - cps[j][k][c]));
                    let (lo, up, u) = min_norm(diff, attained.min(u0), tol);
                    best.min = best.min.min(lo);
                    if up < best.attained {
                        best.attained = up;
                        best.at_t = src.time(seg, u);
                        best.agents = (i, j);
                    }
                    attained = attained.min(up);
                });
            }
            best
        })
        .collect();
    let mut result = best_knot;
    for s in per_segment {
        result.min = result.min.min(s.min);
        if s.attained < result.attained {
            result.attained = s.attained;
            result.at_t = s.at_t;
            result.agents = s.agents;
        }
    }
    result.min = result.min.min(result.attained);
    Some((result, first, last))
}

/// Speed and acceleration of one piece of a segment, from the segment's velocity
/// (a quadratic Bézier in s-units) and acceleration (linear) restricted to the piece.
/// Subdividing these directly, not the positions, keeps round-off from growing as
/// the pieces shrink.
#[derive(Clone, Copy)]
struct MotionPiece<const D: usize> {
    velocity: [Point<D>; 3],
    acceleration: [Point<D>; 2],
    s0: f64,
    s1: f64,
    /// Times at s0 and s1 (the law's inverse is a Newton solve: computed once).
    t0: f64,
    t1: f64,
}

impl<const D: usize> MotionPiece<D> {
    fn of_segment(cp: &[Point<D>; 4], s0: f64, s1: f64, t0: f64, t1: f64) -> Self {
        let h = s1 - s0;
        MotionPiece {
            velocity: std::array::from_fn(|k| std::array::from_fn(|c| 3.0 * (cp[k + 1][c] - cp[k][c]) / h)),
            acceleration: std::array::from_fn(|k| std::array::from_fn(|c| 6.0 * (cp[k + 2][c] - 2.0 * cp[k + 1][c] + cp[k][c]) / (h * h))),
            s0,
            s1,
            t0,
            t1,
        }
    }

    /// Splits in the middle of s, reached at time `tm`.
    fn split(&self, tm: f64) -> (Self, Self) {
        self.split_at(0.5, tm)
    }

    /// Splits at the fraction `r` of the piece (de Casteljau), reached at time `tm`.
    fn split_at(&self, r: f64, tm: f64) -> (Self, Self) {
        let mid = |p: Point<D>, q: Point<D>| -> Point<D> { std::array::from_fn(|c| p[c] + r * (q[c] - p[c])) };
        let v = &self.velocity;
        let (v01, v12) = (mid(v[0], v[1]), mid(v[1], v[2]));
        let vm = mid(v01, v12);
        let am = mid(self.acceleration[0], self.acceleration[1]);
        let sm = self.s0 + r * (self.s1 - self.s0);
        (
            MotionPiece {
                velocity: [v[0], v01, vm],
                acceleration: [self.acceleration[0], am],
                s0: self.s0,
                s1: sm,
                t0: self.t0,
                t1: tm,
            },
            MotionPiece {
                velocity: [vm, v12, v[2]],
                acceleration: [am, self.acceleration[1]],
                s0: sm,
                s1: self.s1,
                t0: tm,
                t1: self.t1,
            },
        )
    }

    /// ([speed bound, accel bound], [speed, accel] at the middle), where the middle of
    /// s is reached at time `tm`.
    ///
    /// The acceleration `x'' ṡ² + x' s̈` is bounded componentwise by interval
    /// arithmetic, so the bound tends to the value as the piece shrinks.
    fn evaluate(&self, at: &LawOnPiece) -> ([f64; 2], [f64; 2]) {
        let v_max = self.velocity.iter().map(norm).fold(0.0, f64::max);
        let (rate_range, accel_range) = (at.rate_range, at.accel_range);
        let rate = rate_range[1];
        let rate2 = [rate_range[0] * rate_range[0], rate_range[1] * rate_range[1]];
        let product = |x: [f64; 2], y: [f64; 2]| -> [f64; 2] {
            let c = [x[0] * y[0], x[0] * y[1], x[1] * y[0], x[1] * y[1]];
            [
                c.iter().copied().fold(f64::INFINITY, f64::min),
                c.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ]
        };
        let mut corner2 = 0.0;
        for c in 0..D {
            let xa = [
                self.acceleration[0][c].min(self.acceleration[1][c]),
                self.acceleration[0][c].max(self.acceleration[1][c]),
            ];
            let xv = [
                self.velocity.iter().map(|p| p[c]).fold(f64::INFINITY, f64::min),
                self.velocity.iter().map(|p| p[c]).fold(f64::NEG_INFINITY, f64::max),
            ];
            let (p1, p2) = (product(xa, rate2), product(xv, accel_range));
            let lo = p1[0] + p2[0];
            let hi = p1[1] + p2[1];
            let m = lo.abs().max(hi.abs());
            corner2 += m * m;
        }
        let (rm, am) = (at.rate, at.accel);
        let v = &self.velocity;
        let vm: Point<D> = std::array::from_fn(|c| 0.25 * (v[0][c] + 2.0 * v[1][c] + v[2][c]));
        let acc: Point<D> = std::array::from_fn(|c| 0.5 * (self.acceleration[0][c] + self.acceleration[1][c]) * rm * rm + vm[c] * am);
        ([v_max * rate, corner2.sqrt()], [norm(&vm) * rm, norm(&acc)])
    }

    /// Time at the middle of the piece's s.
    fn middle_time(&self, law: &TimeLaw) -> f64 {
        law.t_of_s(0.5 * (self.s0 + self.s1))
    }

    /// What [`Self::evaluate`] needs of the time law on this piece.
    fn law_on(&self, law: &TimeLaw) -> LawOnPiece {
        LawOnPiece::of(law, self.t0, self.t1, self.middle_time(law))
    }
}

/// The time law on one piece of a segment: ranges of ds/dt and d²s/dt² over its times,
/// and both at its middle time `tm`. The same for every agent on each piece that a
/// segment is cut into, so computed once per segment (refined pieces take their own).
#[derive(Clone, Copy)]
struct LawOnPiece {
    rate_range: [f64; 2],
    accel_range: [f64; 2],
    tm: f64,
    rate: f64,
    accel: f64,
}

impl LawOnPiece {
    fn of(law: &TimeLaw, t0: f64, t1: f64, tm: f64) -> Self {
        let (rate_range, accel_range) = law.ranges(t0, t1);
        LawOnPiece {
            rate_range,
            accel_range,
            tm,
            rate: law.rate(tm),
            accel: law.accel(tm),
        }
    }
}

fn planned_motion<const D: usize>(path: &HermitePath<D>, law: &TimeLaw, accuracy: f64) -> (Extremum, Extremum) {
    let n = path.agents();
    let seg_count = path.segment_count();
    // A tabulated law's s̈ jumps at its knots: pieces are cut there, so that no piece
    // mixes two accelerations (interval bounds across a jump would never tighten).
    let law_knots: Vec<f64> = match &law.shape() {
        formshift_motion::timing::LawShape::Tabulated { s, .. } => s.clone(),
        _ => Vec::new(),
    };
    // Times of the path's and the law's knots, once for all agents.
    let knot_times: Vec<f64> = path.knots().iter().map(|&s| law.t_of_s(s)).collect();
    let law_knot_times: Vec<f64> = law_knots.iter().map(|&s| law.t_of_s(s)).collect();
    // A segment's pieces, each with the law on it, into `pieces` (cleared first; one
    // buffer per agent rather than an allocation per segment). The law on each piece
    // is taken from `laws` when given.
    let split_segment = |seg: usize, j: usize, pieces: &mut Vec<(MotionPiece<D>, LawOnPiece, u32)>, laws: Option<&[LawOnPiece]>| {
        pieces.clear();
        let law_on = |piece: &MotionPiece<D>, i: usize| laws.map_or_else(|| piece.law_on(law), |l| l[i]);
        let (s0, s1) = (path.knots()[seg], path.knots()[seg + 1]);
        let mut rest = MotionPiece::of_segment(&path.control_points(seg, j), s0, s1, knot_times[seg], knot_times[seg + 1]);
        let lo = law_knots.partition_point(|&k| k <= s0);
        for (&k, &tk) in law_knots[lo..].iter().zip(&law_knot_times[lo..]).take_while(|&(&k, _)| k < s1) {
            let r = (k - rest.s0) / (rest.s1 - rest.s0);
            if r > 1e-12 && r < 1.0 - 1e-12 {
                let (left, right) = rest.split_at(r, tk);
                pieces.push((left, law_on(&left, pieces.len()), 0));
                rest = right;
            }
        }
        pieces.push((rest, law_on(&rest, pieces.len()), 0));
    };
    // The pieces' ends in s and t are the same for every agent, and so is the law on
    // them: once per segment (from agent 0's pieces), not once per agent.
    let piece_laws: Vec<Vec<LawOnPiece>> = (0..if n > 0 { seg_count } else { 0 })
        .into_par_iter()
        .map(|seg| {
            let mut pieces = Vec::new();
            split_segment(seg, 0, &mut pieces, None);
            pieces.iter().map(|p| p.1).collect()
        })
        .collect();
    let segment_pieces =
        |seg: usize, j: usize, pieces: &mut Vec<(MotionPiece<D>, LawOnPiece, u32)>| split_segment(seg, j, pieces, Some(&piece_laws[seg]));
    type Best = [(f64, usize, f64); 2];
    let better = |mut x: Best, y: Best| -> Best {
        for q in 0..2 {
            if y[q].0 > x[q].0 {
                x[q] = y[q];
            }
        }
        x
    };
    // Values at piece middles give the thresholds (per agent, in parallel), and each
    // segment's largest upper bound is kept ...
    let first: Vec<(Best, Vec<[f64; 2]>)> = (0..n)
        .into_par_iter()
        .map(|j| {
            let mut best = [(0.0f64, j, 0.0f64); 2];
            let mut pieces = Vec::new();
            let bounds = (0..seg_count)
                .map(|seg| {
                    segment_pieces(seg, j, &mut pieces);
                    let mut segment_bound = [0.0f64; 2];
                    for (piece, at, _) in &pieces {
                        let (ub, val) = piece.evaluate(at);
                        for q in 0..2 {
                            if val[q] > best[q].0 {
                                best[q] = (val[q], j, at.tm);
                            }
                            segment_bound[q] = segment_bound[q].max(ub[q]);
                        }
                    }
                    segment_bound
                })
                .collect();
            (best, bounds)
        })
        .collect();
    let best: Best = first.iter().map(|f| f.0).fold([(0.0, 0, 0.0); 2], better);
    // ... then branch and bound refines only the pieces whose bound exceeds them (a
    // segment whose bounds are all below is skipped: its middles are in `best` already).
    let (best, bound) = first
        .par_iter()
        .enumerate()
        .map(|(j, (_, bounds))| {
            let mut local = best;
            let mut bound = [0.0f64; 2];
            let mut stack = Vec::new();
            for (seg, segment_bound) in bounds.iter().enumerate() {
                if (0..2).all(|q| segment_bound[q] <= local[q].0 * (1.0 + accuracy)) {
                    continue;
                }
                segment_pieces(seg, j, &mut stack);
                while let Some((piece, at, depth)) = stack.pop() {
                    let tm = at.tm;
                    let (ub, val) = piece.evaluate(&at);
                    let mut split_needed = false;
                    for q in 0..2 {
                        if val[q] > local[q].0 {
                            local[q] = (val[q], j, tm);
                        }
                        if ub[q] > local[q].0 * (1.0 + accuracy) {
                            if depth >= 30 {
                                bound[q] = bound[q].max(ub[q]);
                            } else {
                                split_needed = true;
                            }
                        }
                    }
                    if split_needed {
                        let (l, r) = piece.split(tm);
                        stack.push((l, l.law_on(law), depth + 1));
                        stack.push((r, r.law_on(law), depth + 1));
                    }
                }
            }
            (local, bound)
        })
        .reduce(
            || (best, [0.0; 2]),
            |x, y| (better(x.0, y.0), [x.1[0].max(y.1[0]), x.1[1].max(y.1[1])]),
        );
    let make = |q: usize| Extremum {
        bound: bound[q].max(best[q].0 * (1.0 + accuracy)),
        attained: best[q].0,
        agent: best[q].1,
        at_t: best[q].2,
    };
    (make(0), make(1))
}

fn sampled_motion<const D: usize>(s: &Sampled<D>) -> (Extremum, Extremum) {
    let n = s.agents();
    let mut speed = Extremum {
        bound: 0.0,
        attained: 0.0,
        agent: 0,
        at_t: 0.0,
    };
    let mut accel = speed.clone();
    let vel = |i: usize, j: usize| -> Point<D> {
        let dt = s.times()[i + 1] - s.times()[i];
        let p0 = s.positions()[i * n + j];
        let p1 = s.positions()[(i + 1) * n + j];
        std::array::from_fn(|c| (p1[c] - p0[c]) / dt)
    };
    for i in 0..s.times().len().saturating_sub(1) {
        for j in 0..n {
            let v = norm(&vel(i, j));
            if v > speed.attained {
                speed = Extremum {
                    bound: v,
                    attained: v,
                    agent: j,
                    at_t: 0.5 * (s.times()[i] + s.times()[i + 1]),
                };
            }
            if i + 2 < s.times().len() {
                let (va, vb) = (vel(i, j), vel(i + 1, j));
                let dt = 0.5 * (s.times()[i + 2] - s.times()[i]);
                let a = norm(&std::array::from_fn::<f64, D, _>(|c| (vb[c] - va[c]) / dt));
                if a > accel.attained {
                    accel = Extremum {
                        bound: a,
                        attained: a,
                        agent: j,
                        at_t: s.times()[i + 1],
                    };
                }
            }
        }
    }
    (speed, accel)
}

fn goal_check<const D: usize>(finals: &[Point<D>], goal: &[Point<D>], tolerance: Option<f64>) -> GoalCheck {
    let tol = tolerance.unwrap_or(1e-9 * diameter(goal).max(1e-300));
    let mut boxes: Vec<Aabb<D>> = goal.iter().map(|&p| Aabb::point(p)).collect();
    let goal_count = boxes.len();
    boxes.extend(finals.iter().map(|&p| Aabb::point(p)));
    let grid = Grid::new(boxes, tol.max(diameter(goal) / (goal.len() as f64).sqrt().max(1.0)));
    let mut marks = vec![0u32; grid.len()];
    let mut used = vec![false; goal_count];
    let mut unmatched = Vec::new();
    let mut max_error: f64 = 0.0;
    for (j, _) in finals.iter().enumerate() {
        let mut nearest: Option<(usize, f64)> = None;
        grid.neighbours(goal_count + j, tol, false, &mut marks, |k, d2| {
            if k < goal_count && !used[k] && nearest.is_none_or(|(_, b)| d2 < b) {
                nearest = Some((k, d2));
            }
        });
        match nearest {
            Some((k, d2)) => {
                used[k] = true;
                max_error = max_error.max(d2.sqrt());
            }
            None => unmatched.push(j),
        }
    }
    if !unmatched.is_empty() {
        // Report how far off the unmatched agents are.
        for &j in &unmatched {
            let d = goal
                .iter()
                .map(|g| norm(&std::array::from_fn::<f64, D, _>(|c| g[c] - finals[j][c])))
                .fold(f64::INFINITY, f64::min);
            max_error = max_error.max(d);
        }
    }
    GoalCheck {
        max_error,
        tolerance: tol,
        reached: unmatched.is_empty() && finals.len() == goal.len(),
        unmatched,
    }
}

/// Certified maximum speed and acceleration (upper bounds) of a planned path run by a
/// law, over continuous time: what the time-optimal law is checked against.
pub fn motion_bounds<const D: usize>(path: &HermitePath<D>, law: &TimeLaw) -> (Extremum, Extremum) {
    planned_motion(path, law, 1e-6)
}

/// The same for an affine motion of a formation (maxima at the hull's vertices).
pub fn affine_motion_bounds<const D: usize>(
    map: &formshift_motion::affine::AffineMap<D>,
    start: &[Point<D>],
    law: &TimeLaw,
) -> (Extremum, Extremum) {
    affine::affine_motion(map, start, law, 1e-5)
}

/// Certified minimum separation of a group path over s ∈ [0, 1] (`at_t` is then s).
///
/// All agents share s, so any monotone time law has the same minimum.
pub fn path_separation<const D: usize>(path: &HermitePath<D>) -> Option<Separation> {
    let law = TimeLaw::new(formshift_motion::timing::LawShape::Linear, 1.0);
    separation(&PlannedSegments { path, law: &law }, DEFAULT_RELATIVE_ACCURACY).map(|s| s.0)
}

/// Certified minimum clearance between a group path's agents of `radius` and the
/// obstacles over s ∈ [0, 1] (`at_t` is then s; `None` without obstacles). Like the
/// separation, it is the same for any monotone time law.
pub fn path_clearance<const D: usize>(path: &HermitePath<D>, obstacles: &[Obstacle], radius: f64) -> Option<Clearance> {
    let law = TimeLaw::new(formshift_motion::timing::LawShape::Linear, 1.0);
    let src = PlannedSegments { path, law: &law };
    let n = path.agents();
    let (first, last): (Vec<Point<D>>, Vec<Point<D>>) = (0..n).map(|j| (src.knot(0, j), src.knot(src.segments(), j))).unzip();
    let tol = DEFAULT_RELATIVE_ACCURACY * separation_scale(&first, &last).max(radius);
    clearance::segments_clearance(&src, obstacles, radius, tol)
}

/// How far below the true minimum [`path_separation`] may report, for a path that
/// starts at `start` and ends at `goal`: two certified separations closer than this
/// are indistinguishable.
pub fn separation_accuracy<const D: usize>(start: &[Point<D>], goal: &[Point<D>]) -> f64 {
    DEFAULT_RELATIVE_ACCURACY * separation_scale(start, goal)
}

/// Verifies trajectories. Never panics on finite input.
pub fn verify<const D: usize>(traj: &Trajectories<D>, options: &VerifyOptions<D>) -> Report {
    let accuracy = DEFAULT_RELATIVE_ACCURACY;
    if let Trajectories::Affine { map, start, law } = traj {
        return affine::verify_affine(map, start, law, options, accuracy);
    }
    match traj {
        Trajectories::Planned { path, law } => {
            let motion = (planned_motion(path, law, 1e-6), MotionBasis::Certified);
            verify_segments(&PlannedSegments { path, law }, law.duration(), motion, options, 0.0)
        }
        Trajectories::Sampled(s) => {
            let duration = s.times().last().copied().unwrap_or(0.0) - s.times().first().copied().unwrap_or(0.0);
            verify_segments(s, duration, (sampled_motion(s), MotionBasis::PiecewiseLinear), options, 0.0)
        }
        Trajectories::Pieces { agents, float32 } => {
            let src = pieces::PieceSegments::new(agents);
            // The Bézier forms are made from the power forms (a few rounding units of
            // their size); in float32 the drone's own evaluation adds its bound.
            let evaluation = agents
                .iter()
                .map(|a| a.conversion_allowance() + if *float32 { a.evaluation_allowance() } else { 0.0 })
                .fold(0.0, f64::max);
            let motion = (pieces::pieces_motion(agents, 1e-6), MotionBasis::Certified);
            verify_segments(&src, src.duration(), motion, options, evaluation)
        }
        Trajectories::Affine { .. } => unreachable!("handled above"),
    }
}

/// The verifier on a motion cut into shared segments: separation, clearance, the goal
/// check, and the motion's speed and acceleration as given. `evaluation` is how far an
/// evaluated position may lie from the exact one (beyond double rounding): twice it is
/// taken off every separation, once off every clearance.
fn verify_segments<const D: usize, const N: usize>(
    src: &dyn Segments<D, N>,
    duration: f64,
    ((speed, acceleration), motion_basis): ((Extremum, Extremum), MotionBasis),
    options: &VerifyOptions<D>,
    evaluation: f64,
) -> Report {
    let accuracy = DEFAULT_RELATIVE_ACCURACY;
    let allowance = rounding_allowance(largest_knot_coordinate(src));
    let sep = separation(src, accuracy).map(|(s, first, last)| (s.less(allowance + 2.0 * evaluation), first, last));
    let clearance = {
        let (first, last): (Vec<Point<D>>, Vec<Point<D>>) =
            (0..src.agents()).map(|j| (src.knot(0, j), src.knot(src.segments(), j))).unzip();
        let tol = accuracy * separation_scale(&first, &last).max(options.radius);
        clearance::segments_clearance(src, &options.obstacles, options.radius, tol).map(|c| c.less(allowance + evaluation))
    };
    let n = src.agents();
    let last = src.segments();
    let finals: Vec<Point<D>> = (0..n).map(|j| src.knot(last, j)).collect();
    let goal = options.goal.as_ref().map(|g| goal_check(&finals, g, options.goal_tolerance));
    Report {
        agents: n,
        duration,
        start_separation: sep.as_ref().map(|s| s.1),
        end_separation: sep.as_ref().map(|s| s.2),
        separation: sep.map(|s| s.0),
        speed,
        acceleration,
        motion_basis,
        goal,
        radius: options.radius,
        clearance,
        required_clearance: options.clearance,
        limits: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formshift_motion::timing::LawShape;
    use proptest::prelude::*;

    /// Brute force: every pair, dense sampling, then every sampled local minimum
    /// refined by golden-section search (the distance is smooth between knots).
    fn brute_min_separation<const D: usize>(path: &HermitePath<D>) -> f64 {
        use formshift_motion::path::GroupPath;
        let n = path.agents();
        let dist = |i: usize, j: usize, s: f64| {
            let (p, q) = (path.position(i, s), path.position(j, s));
            norm(&std::array::from_fn::<f64, D, _>(|c| p[c] - q[c]))
        };
        let mut best = f64::INFINITY;
        let steps = 4000;
        for i in 0..n {
            for j in i + 1..n {
                let d: Vec<f64> = (0..=steps).map(|k| dist(i, j, k as f64 / steps as f64)).collect();
                for k in 0..=steps {
                    best = best.min(d[k]);
                    let left = if k == 0 { f64::INFINITY } else { d[k - 1] };
                    let right = if k == steps { f64::INFINITY } else { d[k + 1] };
                    if d[k] <= left && d[k] <= right {
                        let (mut lo, mut hi) = (k.saturating_sub(1) as f64 / steps as f64, (k + 1).min(steps) as f64 / steps as f64);
                        let g = 0.5 * (5f64.sqrt() - 1.0);
                        for _ in 0..80 {
                            let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
                            if dist(i, j, x1) < dist(i, j, x2) {
                                hi = x2;
                            } else {
                                lo = x1;
                            }
                        }
                        best = best.min(dist(i, j, 0.5 * (lo + hi)));
                    }
                }
            }
        }
        best
    }

    fn random_path(seed: u64, agents: usize, knots: usize) -> HermitePath<2> {
        let mut state = seed.wrapping_add(0x9e3779b97f4a7c15);
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let knot_list: Vec<f64> = (0..knots).map(|i| i as f64 / (knots - 1) as f64).collect();
        let positions = (0..knots * agents).map(|_| [4.0 * next(), 4.0 * next()]).collect();
        let derivatives = (0..knots * agents).map(|_| [3.0 * next(), 3.0 * next()]).collect();
        HermitePath::try_new(knot_list, agents, positions, derivatives).expect("a valid test path")
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn certified_separation_brackets_brute_force(seed in any::<u64>(), agents in 2usize..9, knots in 2usize..5) {
            let path = random_path(seed, agents, knots);
            let law = TimeLaw::new(LawShape::Smooth, 3.0);
            let report = verify(&Trajectories::Planned { path: path.clone(), law }, &VerifyOptions::default());
            let sep = report.separation.expect("several agents");
            let brute = brute_min_separation(&path);
            prop_assert!(sep.min <= brute + 1e-12, "lower bound {} above brute {}", sep.min, brute);
            prop_assert!(sep.attained >= sep.min, "attained below bound");
            // The search stops once bound and attained value are within its accuracy,
            // 1e-9 of the formation's diameter (≤ 12 here): the attained value may sit
            // that far above the true minimum, and so above the dense samples.
            prop_assert!(sep.attained <= brute + 2e-8, "attained {} worse than brute {}", sep.attained, brute);
            prop_assert!(brute - sep.min <= 2e-8, "bound {} far below brute {}", sep.min, brute);
        }
    }

    fn obstacle_field() -> Vec<Obstacle> {
        vec![
            Obstacle::polygon(&[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]]).expect("an L"),
            Obstacle::circle([-3.0, 2.5], 1.0).expect("a disc"),
        ]
    }

    /// Brute force: the smallest signed distance over dense samples of s.
    fn brute_clearance(path: &HermitePath<2>, obstacles: &[Obstacle]) -> f64 {
        use formshift_motion::path::GroupPath;
        let mut best = f64::INFINITY;
        for j in 0..path.agents() {
            for k in 0..=20000 {
                let p = path.position(j, k as f64 / 20000.0);
                for o in obstacles {
                    best = best.min(o.signed_distance(&p));
                }
            }
        }
        best
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn certified_clearance_brackets_brute_force(seed in any::<u64>(), agents in 1usize..5, knots in 2usize..5) {
            let path = random_path(seed, agents, knots);
            let obstacles = obstacle_field();
            let options = VerifyOptions { obstacles: obstacles.clone(), radius: 0.1, ..Default::default() };
            let report = verify(&Trajectories::Planned { path: path.clone(), law: TimeLaw::new(LawShape::Smooth, 3.0) }, &options);
            let c = report.clearance.clone().expect("obstacles given");
            let brute = brute_clearance(&path, &obstacles) - 0.1;
            prop_assert!(c.min <= brute + 1e-12, "lower bound {} above brute {}", c.min, brute);
            prop_assert!(c.attained >= c.min, "attained below bound");
            // Outside the obstacles the search is tight; once an agent is found inside one
            // the motion fails, and how deep it goes is not searched further.
            if brute > 0.0 {
                // As for separation: the attained value is within the search's accuracy
                // (1e-9 of the scale, ≤ 12 here) of the true minimum.
                prop_assert!(c.attained <= brute + 2e-8, "attained {} worse than brute {}", c.attained, brute);
                prop_assert!(brute - c.min <= 1e-6, "bound {} far below brute {}", c.min, brute);
            } else {
                prop_assert!(c.attained <= 0.0, "a touch or an overlap is found: {c:?}");
                prop_assert!(!report.clearance_ok() && !report.passed(), "an agent inside an obstacle fails");
            }
        }
    }

    #[test]
    fn clearance_of_a_line_beside_a_square_is_exact() {
        // One agent along y = 3 past the square [0, 4] × [0, 2]: the gap is 1 − radius at x ∈ [0, 4].
        let s = Sampled::try_new(vec![0.0, 2.0], 1, vec![[-5.0, 3.0], [9.0, 3.0]]).expect("a valid test path");
        let square = Obstacle::polygon(&[[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [0.0, 2.0]]).expect("a square");
        let options = VerifyOptions {
            obstacles: vec![Obstacle::circle([20.0, 0.0], 1.0).expect("a far disc"), square],
            radius: 0.25,
            clearance: 0.5,
            ..Default::default()
        };
        let report = verify(&Trajectories::Sampled(s.clone()), &options);
        let c = report.clearance.clone().expect("obstacles given");
        assert!((c.min - 0.75).abs() < 1e-12 && (c.attained - 0.75).abs() < 1e-12, "{c:?}");
        assert_eq!((c.agent, c.obstacle), (0, 1), "{c:?}");
        assert!((0.0..=2.0).contains(&c.at_t), "{c:?}");
        assert!(report.passed(), "0.75 ≥ 0.5 required");
        let strict = VerifyOptions { clearance: 0.8, ..options };
        assert!(!verify(&Trajectories::Sampled(s), &strict).passed(), "0.75 < 0.8 required");
    }

    #[test]
    fn affine_clearance_brackets_brute_force() {
        use formshift_motion::affine::{AffineMap, PolarMap};
        // A square turning a quarter turn and sliding past a disc.
        let map = AffineMap::Polar(PolarMap::new(
            [0.0, 0.0],
            [6.0, 0.0],
            [[0.0, -1.5], [1.5, 0.0]],
            [[0.2, 0.0], [0.0, -0.1]],
        ));
        let start = vec![[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];
        let disc = Obstacle::circle([3.0, 2.6], 0.7).expect("a disc");
        let law = TimeLaw::new(LawShape::Smooth, 4.0);
        let options = VerifyOptions {
            obstacles: vec![disc.clone()],
            ..Default::default()
        };
        let report = verify(
            &Trajectories::Affine {
                map: map.clone(),
                start: start.clone(),
                law,
            },
            &options,
        );
        let c = report.clearance.expect("an obstacle given");
        let mut brute = f64::INFINITY;
        let mut out = vec![[0.0; 2]; 4];
        for k in 0..=200000 {
            map.positions_into(k as f64 / 200000.0, &start, &mut out);
            for p in &out {
                brute = brute.min(disc.signed_distance(p));
            }
        }
        assert!(
            c.min <= brute + 1e-12 && brute - c.min < 1e-6,
            "bound {} against brute {brute}",
            c.min
        );
        assert!(c.attained <= brute + 1e-9, "attained {} against {brute}", c.attained);
    }

    #[test]
    fn crossing_lines_between_samples_are_caught() {
        // Two agents swap through the same point between samples: a sampled check would miss it.
        let s = Sampled::try_new(vec![0.0, 1.0], 2, vec![[-1.0, 0.0], [1.0, 0.0], [1.0, 0.0], [-1.0, 0.0]]).expect("a valid test path");
        let report = verify(&Trajectories::Sampled(s), &VerifyOptions::default());
        let sep = report.separation.clone().expect("two agents");
        assert!(sep.min <= 1e-9, "they meet at t = 0.5: {sep:?}");
        assert!((sep.at_t - 0.5).abs() < 1e-6, "at the middle: {sep:?}");
        assert!(!report.passed(), "a collision fails");
    }

    #[test]
    fn straight_line_speeds_are_exact() {
        let path = HermitePath::<2>::try_new(vec![0.0, 1.0], 1, vec![[0.0, 0.0], [3.0, 4.0]], vec![[3.0, 4.0], [3.0, 4.0]])
            .expect("a valid test path");
        let law = TimeLaw::new(LawShape::Smooth, 2.0);
        let report = verify(&Trajectories::Planned { path, law }, &VerifyOptions::default());
        // Peak speed 5 · 15/8 / 2; peak accel 5 · 10/√3 / 4.
        let v = 5.0 * 1.875 / 2.0;
        assert!((report.speed.attained - v).abs() < 1e-6 * v, "speed {:?}", report.speed);
        assert!(
            report.speed.bound >= v && report.speed.bound <= v * (1.0 + 1e-5),
            "bound {:?}",
            report.speed
        );
        let a = 5.0 * 10.0 / 3f64.sqrt() / 4.0;
        assert!(
            report.acceleration.bound >= a * (1.0 - 1e-12),
            "accel bound {:?} vs {a}",
            report.acceleration
        );
        assert!(
            (report.acceleration.attained - a).abs() < 1e-3 * a,
            "accel {:?} vs {a}",
            report.acceleration
        );
    }

    #[test]
    fn goal_set_is_checked_without_order() {
        let s = Sampled::try_new(vec![0.0, 1.0], 2, vec![[0.0, 0.0], [1.0, 0.0], [5.0, 5.0], [6.0, 5.0]]).expect("a valid test path");
        let goal = vec![[6.0, 5.0], [5.0, 5.0]];
        let options = VerifyOptions {
            goal: Some(goal),
            ..Default::default()
        };
        let report = verify(&Trajectories::Sampled(s.clone()), &options);
        assert!(report.goal.as_ref().expect("goal given").reached, "{:?}", report.goal);
        let wrong = VerifyOptions {
            goal: Some(vec![[6.0, 5.0], [5.0, 5.1]]),
            ..Default::default()
        };
        let report = verify(&Trajectories::Sampled(s), &wrong);
        let g = report.goal.expect("goal given");
        assert!(!g.reached && g.unmatched == vec![0], "{g:?}");
        assert!((g.max_error - 0.1).abs() < 1e-12, "error 0.1: {g:?}");
    }
}
