//! A group's motion fitted by degree-7 pieces, as a flight controller flies it: the
//! same joints for every agent, continuous in position, velocity, acceleration and jerk
//! (C³: the Crazyflie feeds velocity, acceleration and jerk forward), at rest at both
//! ends ([`RestAtEnds`]: zero velocity, and zero acceleration if asked), starting and
//! ending exactly at the motion's own end points.
//!
//! Per agent and axis the fit is the least-squares spline of degree 7 over the motion's
//! samples, with knots of multiplicity 4 at the joints (so exactly C³ there) and its
//! first and last two (or three) control points fixed at the end points (so exactly
//! there, at rest). Every agent shares the knots, so one Cholesky factorisation serves the group.

use crate::path::Point;
use crate::poly::{Piece, PiecewisePoly, COEFFICIENTS};
use nalgebra::DMatrix;

/// What "at rest" asks of a fit at both ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RestAtEnds {
    /// Zero velocity; the acceleration follows the motion (a time-optimal motion starts
    /// at full acceleration, and forcing it to 0 would overshoot the limit just after).
    Velocity,
    /// Zero velocity and acceleration.
    VelocityAndAcceleration,
}

impl RestAtEnds {
    /// Control points fixed at each end.
    fn fixed(self) -> usize {
        match self {
            RestAtEnds::Velocity => 2,
            RestAtEnds::VelocityAndAcceleration => 3,
        }
    }
}

/// The samples of a group's motion a fit is made from.
#[derive(Clone, Debug)]
pub struct Samples<const D: usize> {
    /// Sample times, increasing, from 0 to the duration.
    pub times: Vec<f64>,
    /// Positions, agent-major: `positions[agent][sample]`.
    pub positions: Vec<Vec<Point<D>>>,
}

impl<const D: usize> Samples<D> {
    /// `count` (at least 2) evenly spaced samples over [0, `duration`] of `position`
    /// (agent, t).
    pub fn even(agents: usize, duration: f64, count: usize, position: impl Fn(usize, f64) -> Point<D> + Sync) -> Samples<D> {
        use rayon::prelude::*;
        let times = crate::trajectory::even_times(duration, count);
        let positions = (0..agents)
            .into_par_iter()
            .map(|a| times.iter().map(|&t| position(a, t)).collect())
            .collect();
        Samples { times, positions }
    }

    /// The duration.
    pub fn duration(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }
}

/// A group fitted by pieces shared in time.
#[derive(Clone, Debug)]
pub struct GroupFit<const D: usize> {
    /// Each agent's trajectory, in agent order (a cubic fit raised to degree 7).
    pub agents: Vec<PiecewisePoly<D>>,
    /// Each agent's pieces as Bézier control points of the fit's own degree.
    pub bezier: Vec<Vec<Vec<Point<D>>>>,
    /// The interior joints (shared by every agent).
    pub joints: Vec<f64>,
    /// The largest distance from the motion at the sample times.
    pub deviation: f64,
    /// The agent and time of that distance.
    pub worst: (usize, f64),
    /// The largest distance on each piece.
    pub piece_deviation: Vec<f64>,
}

/// Why no fit could be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// Too few samples for the pieces asked.
    #[error("{pieces} pieces need at least {needed} samples, got {got}")]
    TooFewSamples {
        /// Pieces asked.
        pieces: usize,
        /// Samples needed.
        needed: usize,
        /// Samples given.
        got: usize,
    },
    /// A duration that is not positive and finite, or no pieces.
    #[error("a fit needs a positive, finite duration and at least one piece (duration {duration}, {pieces} pieces)")]
    Degenerate {
        /// The duration.
        duration: f64,
        /// The pieces asked.
        pieces: usize,
    },
    /// The least-squares system could not be solved (samples not spread over the pieces).
    #[error("the least-squares system is singular: the samples do not cover every piece")]
    Singular,
}

/// The spline a fit is made of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spline {
    /// Degree 7, C³ at the joints (knots of multiplicity 4): the Crazyflie's `poly4d`.
    SepticC3,
    /// Degree 3, C² at the joints (simple knots): cubic Bézier segments, as Skybrush's
    /// shows hold them.
    CubicC2,
}

impl Spline {
    /// The degree.
    pub fn degree(self) -> usize {
        match self {
            Spline::SepticC3 => 7,
            Spline::CubicC2 => 3,
        }
    }

    /// How many times each joint appears in the knot vector: degree − continuity.
    fn multiplicity(self) -> usize {
        match self {
            Spline::SepticC3 => 4,
            Spline::CubicC2 => 1,
        }
    }
}

/// What a fit is made of and asked to keep.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FitKind {
    /// The spline.
    pub spline: Spline,
    /// What "at rest" asks at both ends.
    pub rest: RestAtEnds,
}

impl FitKind {
    /// The Crazyflie's: degree 7, C³, zero velocity at both ends.
    pub const CRAZYFLIE: FitKind = FitKind {
        spline: Spline::SepticC3,
        rest: RestAtEnds::Velocity,
    };
}

/// The knot vector of pieces joined at `joints` (increasing, inside (0, `duration`)):
/// the ends degree + 1 times, every joint the spline's multiplicity.
fn knot_vector(spline: Spline, joints: &[f64], duration: f64) -> Vec<f64> {
    let ends = spline.degree() + 1;
    let mut u = vec![0.0; ends];
    for &t in joints {
        u.extend(std::iter::repeat_n(t, spline.multiplicity()));
    }
    u.extend(std::iter::repeat_n(duration, ends));
    u
}

/// The interior joints of `pieces` equal pieces over [0, `duration`].
pub fn even_joints(pieces: usize, duration: f64) -> Vec<f64> {
    (1..pieces).map(|j| duration * j as f64 / pieces as f64).collect()
}

/// The piece holding t (the last for t = duration): the number of joints at or before t.
fn piece_of(t: f64, joints: &[f64]) -> usize {
    joints.partition_point(|&j| j <= t)
}

/// The knot span of piece j: `u[span] ≤ t < u[span + 1]`.
fn span_of(spline: Spline, piece: usize) -> usize {
    spline.multiplicity() * piece + spline.degree()
}

/// The degree + 1 B-spline basis functions that do not vanish at `t` in `span`, for
/// control points span − degree … span (Piegl & Tiller, *The NURBS Book*, A2.2); the
/// rest of the array is 0.
fn basis(u: &[f64], degree: usize, span: usize, t: f64) -> [f64; COEFFICIENTS] {
    let mut n = [0.0; COEFFICIENTS];
    let (mut left, mut right) = ([0.0; COEFFICIENTS], [0.0; COEFFICIENTS]);
    n[0] = 1.0;
    for j in 1..=degree {
        left[j] = t - u[span + 1 - j];
        right[j] = u[span + j] - t;
        let mut saved = 0.0;
        for r in 0..j {
            let temp = n[r] / (right[r + 1] + left[j - r]);
            n[r] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        n[j] = saved;
    }
    n
}

/// The blossom of the spline's span `span` at the `degree` arguments `args` (de Boor's
/// algorithm with one argument per level): the Bézier control points of a piece are
/// its blossoms at (a, …, a, b, …, b).
fn blossom<const D: usize>(u: &[f64], degree: usize, span: usize, control: &[Point<D>], args: &[f64]) -> Point<D> {
    let mut d: [Point<D>; COEFFICIENTS] = [[0.0; D]; COEFFICIENTS];
    for (i, di) in d.iter_mut().enumerate().take(degree + 1) {
        *di = control[span - degree + i];
    }
    for (r, &x) in (1..=degree).zip(args) {
        for i in (r..=degree).rev() {
            let lo = u[span - degree + i];
            let hi = u[span + 1 + i - r];
            let alpha = if hi > lo { (x - lo) / (hi - lo) } else { 0.0 };
            // Equal points stay exactly themselves (a constant axis stays constant).
            d[i] = std::array::from_fn(|c| {
                if d[i - 1][c] == d[i][c] {
                    d[i][c]
                } else {
                    (1.0 - alpha) * d[i - 1][c] + alpha * d[i][c]
                }
            });
        }
    }
    d[degree]
}

/// Bézier control points raised to degree 7 (exactly the same curve).
pub fn elevated<const D: usize>(control: &[Point<D>]) -> [Point<D>; COEFFICIENTS] {
    let mut points = control.to_vec();
    while points.len() < COEFFICIENTS {
        let n = points.len();
        let mut next = Vec::with_capacity(n + 1);
        next.push(points[0]);
        for i in 1..n {
            let f = i as f64 / n as f64;
            next.push(std::array::from_fn(|c| f * points[i - 1][c] + (1.0 - f) * points[i][c]));
        }
        next.push(points[n - 1]);
        points = next;
    }
    std::array::from_fn(|i| points[i])
}

/// The group's fit by `pieces` equal pieces in time (see the module's notes).
pub fn fit_group<const D: usize>(samples: &Samples<D>, pieces: usize, kind: FitKind) -> Result<GroupFit<D>, FitError> {
    fit_group_at(samples, &even_joints(pieces, samples.duration()), kind)
}

/// The fewest pieces (from `min_pieces`, at most `max_pieces`) that keep the fit within
/// `tolerance` of the samples (`None`: exactly `max_pieces`), found by splitting: from
/// `min_pieces` equal pieces, every piece farther from the samples than the tolerance
/// is halved (without one, the farthest), while it holds enough samples for its
/// halves, until the fit is within the tolerance.
/// Deviations gather where the motion turns sharply (round an obstacle, where the time
/// law switches), so the pieces gather there too.
pub fn fit_adaptive<const D: usize>(
    samples: &Samples<D>,
    min_pieces: usize,
    max_pieces: usize,
    tolerance: Option<f64>,
    kind: FitKind,
) -> Result<GroupFit<D>, FitError> {
    // A half must hold this many samples (the system stays well posed).
    let min_samples = 2 * (kind.spline.degree() + 1);
    let duration = samples.duration();
    let mut fit = fit_group(samples, min_pieces.max(1), kind)?;
    while fit.agents[0].pieces().len() < max_pieces && tolerance.is_none_or(|t| fit.deviation > t) {
        let ends: Vec<f64> = std::iter::once(0.0)
            .chain(fit.joints.iter().copied())
            .chain(std::iter::once(duration))
            .collect();
        let splittable = |j: usize| {
            let (a, b) = (ends[j], ends[j + 1]);
            let inside = |lo: f64, hi: f64| {
                let first = samples.times.partition_point(|&t| t < lo);
                samples.times.partition_point(|&t| t <= hi) - first
            };
            let m = 0.5 * (a + b);
            inside(a, m) >= min_samples && inside(m, b) >= min_samples
        };
        // The pieces beyond both the tolerance and a quarter of the worst deviation are
        // halved at once (the worst first, as many as the most pieces allow): few
        // refits, and few pieces split that the others' refinement would bring within;
        // without a tolerance, the worst alone.
        let bar = tolerance.map(|t| t.max(0.25 * fit.deviation));
        let mut worst: Vec<usize> = (0..fit.piece_deviation.len())
            .filter(|&j| splittable(j) && bar.is_none_or(|b| fit.piece_deviation[j] > b))
            .collect();
        worst.sort_by(|&i, &j| fit.piece_deviation[j].total_cmp(&fit.piece_deviation[i]));
        let room = max_pieces - fit.agents[0].pieces().len();
        worst.truncate(if tolerance.is_some() { room } else { 1 });
        if worst.is_empty() {
            break;
        }
        let mut joints = fit.joints.clone();
        joints.extend(worst.iter().map(|&j| 0.5 * (ends[j] + ends[j + 1])));
        joints.sort_by(f64::total_cmp);
        fit = fit_group_at(samples, &joints, kind)?;
    }
    Ok(fit)
}

/// The group's fit by pieces joined at `joints` (increasing, inside the duration).
pub fn fit_group_at<const D: usize>(samples: &Samples<D>, joints: &[f64], kind: FitKind) -> Result<GroupFit<D>, FitError> {
    let duration = samples.duration();
    let pieces = joints.len() + 1;
    if !(duration > 0.0 && duration.is_finite())
        || joints.windows(2).any(|w| !(w[1] > w[0]))
        || joints.iter().any(|&j| !(j > 0.0 && j < duration))
    {
        return Err(FitError::Degenerate { duration, pieces });
    }
    let (spline, degree) = (kind.spline, kind.spline.degree());
    let u = knot_vector(spline, joints, duration);
    let control_count = u.len() - degree - 1;
    // Fixed: the first and last two or three control points (position, and zero
    // velocity, and acceleration if asked, at the ends). Free: the rest.
    let fixed = kind.rest.fixed().min(control_count / 2);
    let free = control_count - 2 * fixed;
    let needed = free + 1;
    if samples.times.len() < needed {
        return Err(FitError::TooFewSamples {
            pieces,
            needed,
            got: samples.times.len(),
        });
    }
    let agents = samples.positions.len();
    let columns = agents * D;
    let mut normal = DMatrix::<f64>::zeros(free, free);
    let mut rhs = DMatrix::<f64>::zeros(free, columns);
    let ends: Vec<(Point<D>, Point<D>)> = samples.positions.iter().map(|p| (p[0], p[p.len() - 1])).collect();
    let mut residual = vec![0.0; columns];
    for (m, &t) in samples.times.iter().enumerate() {
        let span = span_of(spline, piece_of(t, joints));
        let b = basis(&u, degree, span, t);
        let b = &b[..=degree];
        let first = span - degree;
        // Each sample less what the fixed control points give, once per sample.
        for (a, (start, goal)) in ends.iter().enumerate() {
            let x = samples.positions[a][m];
            for c in 0..D {
                let mut r = x[c];
                for (k, bk) in b.iter().enumerate() {
                    let index = first + k;
                    if index < fixed {
                        r -= bk * start[c];
                    } else if index >= control_count - fixed {
                        r -= bk * goal[c];
                    }
                }
                residual[a * D + c] = r;
            }
        }
        for (i, bi) in b.iter().enumerate() {
            let Some(row) = (first + i).checked_sub(fixed).filter(|&r| r < free) else {
                continue;
            };
            for (k, bk) in b.iter().enumerate() {
                if let Some(col) = (first + k).checked_sub(fixed).filter(|&c| c < free) {
                    normal[(row, col)] += bi * bk;
                }
            }
            for (column, r) in residual.iter().enumerate() {
                rhs[(row, column)] += bi * r;
            }
        }
    }
    let solved = if free == 0 {
        DMatrix::zeros(0, columns)
    } else {
        let cholesky = normal.cholesky().ok_or(FitError::Singular)?;
        cholesky.solve(&rhs)
    };
    let control: Vec<Vec<Vec<Point<D>>>> = (0..agents)
        .map(|a| {
            let (start, goal) = ends[a];
            // An axis the agent never moves along (a 2-D plan's height) stays exact.
            let constant: [bool; D] = std::array::from_fn(|c| samples.positions[a].iter().all(|x| x[c] == start[c]));
            let points: Vec<Point<D>> = (0..control_count)
                .map(|i| {
                    if i < fixed {
                        start
                    } else if i >= control_count - fixed {
                        goal
                    } else {
                        std::array::from_fn(|c| if constant[c] { start[c] } else { solved[(i - fixed, a * D + c)] })
                    }
                })
                .collect();
            agent_bezier(&u, spline, &points, pieces, (start, goal))
        })
        .collect();
    let fitted: Vec<PiecewisePoly<D>> = control.iter().map(|c| power_form(&u, spline, c, duration)).collect();
    let (deviation, worst, piece_deviation) = deviation(samples, &fitted);
    Ok(GroupFit {
        agents: fitted,
        bezier: control,
        joints: joints.to_vec(),
        deviation,
        worst,
        piece_deviation,
    })
}

/// One agent's spline as Bézier control points per piece (degree + 1 each), its ends
/// set exactly.
fn agent_bezier<const D: usize>(
    u: &[f64],
    spline: Spline,
    control: &[Point<D>],
    pieces: usize,
    (start, goal): (Point<D>, Point<D>),
) -> Vec<Vec<Point<D>>> {
    let degree = spline.degree();
    (0..pieces)
        .map(|j| {
            let span = span_of(spline, j);
            let (a, b) = (u[span], u[span + 1]);
            let mut bezier: Vec<Point<D>> = (0..=degree)
                .map(|k| {
                    let args: Vec<f64> = (0..degree).map(|r| if r < degree - k { a } else { b }).collect();
                    blossom(u, degree, span, control, &args)
                })
                .collect();
            if j == 0 {
                bezier[0] = start;
            }
            if j + 1 == pieces {
                bezier[degree] = goal;
            }
            bezier
        })
        .collect()
}

/// Bézier pieces in power form (raised to degree 7).
fn power_form<const D: usize>(u: &[f64], spline: Spline, bezier: &[Vec<Point<D>>], duration: f64) -> PiecewisePoly<D> {
    let pieces = bezier.len();
    let list = bezier
        .iter()
        .enumerate()
        .map(|(j, points)| {
            let span = span_of(spline, j);
            let a = u[span];
            let h = if j + 1 == pieces { duration - a } else { u[span + 1] - a };
            Piece::from_bezier(h, &elevated(points))
        })
        .collect();
    PiecewisePoly::new(list).expect("pieces of positive duration")
}

/// The largest distance between the samples and the fitted trajectories, with its agent
/// and time, and the largest on each piece.
fn deviation<const D: usize>(samples: &Samples<D>, fitted: &[PiecewisePoly<D>]) -> (f64, (usize, f64), Vec<f64>) {
    let mut worst = (0.0, (0, 0.0));
    let mut per_piece = vec![0.0f64; fitted.first().map_or(0, |f| f.pieces().len())];
    for (a, traj) in fitted.iter().enumerate() {
        for (m, &t) in samples.times.iter().enumerate() {
            let (piece, _) = traj.piece_at(t);
            let p = traj.evaluate(t)[0];
            let x = samples.positions[a][m];
            let d = (0..D).map(|c| (p[c] - x[c]).powi(2)).sum::<f64>().sqrt();
            per_piece[piece] = per_piece[piece].max(d);
            if d > worst.0 {
                worst = (d, (a, t));
            }
        }
    }
    (worst.0, worst.1, per_piece)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    /// Degree 7, at rest in velocity and acceleration.
    const AT_REST: FitKind = FitKind {
        spline: Spline::SepticC3,
        rest: RestAtEnds::VelocityAndAcceleration,
    };

    fn norm<const D: usize>(p: Point<D>) -> f64 {
        p.iter().map(|x| x * x).sum::<f64>().sqrt()
    }

    /// A motion that is itself a rest-to-rest degree-7 polynomial (the minimum-jerk-like
    /// s = 35u⁴ − 84u⁵ + 70u⁶ − 20u⁷, at rest to the third derivative) is fitted
    /// exactly by one piece and by many.
    #[test]
    fn a_degree_7_rest_to_rest_motion_is_fitted_exactly() {
        let duration = 4.0;
        let s = |t: f64| {
            let u = t / duration;
            u.powi(4) * (35.0 - 84.0 * u + 70.0 * u * u - 20.0 * u.powi(3))
        };
        let from = [[0.0, 1.0, 2.0], [3.0, -1.0, 0.5]];
        let to = [[5.0, 1.0, -2.0], [-3.0, 2.0, 0.5]];
        let samples: Samples<3> = Samples::even(2, duration, 400, |a, t| {
            std::array::from_fn(|c| from[a][c] + s(t) * (to[a][c] - from[a][c]))
        });
        for pieces in [1, 3, 31] {
            let fit = fit_group(&samples, pieces, AT_REST).expect("a fit");
            assert!(fit.deviation < 1e-9, "{pieces} pieces: {}", fit.deviation);
            assert_eq!(fit.agents[0].pieces().len(), pieces);
            assert!((fit.agents[1].duration() - duration).abs() < 1e-12);
        }
    }

    /// The fit is C³ at every joint, at rest with exactly the end points at both ends,
    /// on a motion it cannot follow exactly (a quarter circle at constant speed).
    #[test]
    fn joints_are_c3_and_the_ends_exact_at_rest() {
        let duration = 6.0;
        let samples = Samples::even(1, duration, 900, |_, t| {
            let angle = std::f64::consts::FRAC_PI_2 * t / duration;
            [3.0 * angle.cos(), 3.0 * angle.sin()]
        });
        let fit = fit_group(&samples, 6, AT_REST).expect("a fit");
        let traj = &fit.agents[0];
        let pieces = traj.pieces();
        assert_eq!(pieces[0].coefficients[0][0], 3.0);
        assert_eq!(pieces[0].coefficients[1][0], 0.0);
        let [_, v0, a0] = pieces[0].at(0.0);
        assert!(norm(v0) < 1e-12 && norm(a0) < 1e-12, "rest at the start: {v0:?} {a0:?}");
        let last = &pieces[pieces.len() - 1];
        let [end, v1, a1] = last.at(last.duration);
        assert!(norm([end[0], end[1] - 3.0]) < 1e-12, "{end:?}");
        assert!(norm(v1) < 1e-9 && norm(a1) < 1e-9, "rest at the end: {v1:?} {a1:?}");
        for w in pieces.windows(2) {
            // Derivatives 0 to 3 of the left piece at its end and the right at 0.
            let derivative = |p: &Piece<2>, order: usize, tau: f64| -> [f64; 2] {
                std::array::from_fn(|c| {
                    (order..COEFFICIENTS)
                        .map(|k| {
                            let falling: f64 = (0..order).map(|i| (k - i) as f64).product();
                            falling * p.coefficients[c][k] * tau.powi((k - order) as i32)
                        })
                        .sum()
                })
            };
            for order in 0..4 {
                let (l, r) = (derivative(&w[0], order, w[0].duration), derivative(&w[1], order, 0.0));
                let scale = 1.0 + norm(l);
                assert!(norm([l[0] - r[0], l[1] - r[1]]) < 1e-8 * scale, "order {order}: {l:?} {r:?}");
            }
            // And the fourth may jump (the spline is only C³ there): not asserted.
        }
        // A quarter circle at constant speed cannot start at rest: the deviation is the
        // price, and it shrinks with more pieces.
        let finer = fit_group(&samples, 24, AT_REST).expect("a fit");
        assert!(finer.deviation < fit.deviation, "{} then {}", fit.deviation, finer.deviation);
        // At rest in velocity alone, the acceleration at the ends is free: the circle's
        // centripetal acceleration is followed, and the fit is closer.
        let free = fit_group(&samples, 6, FitKind::CRAZYFLIE).expect("a fit");
        let [_, v0, a0] = free.agents[0].pieces()[0].at(0.0);
        assert!(norm(v0) < 1e-12, "rest at the start: {v0:?}");
        assert!(norm(a0) > 1e-3, "the acceleration is free: {a0:?}");
        assert!(free.deviation < fit.deviation, "{} against {}", free.deviation, fit.deviation);
    }

    /// A cubic fit (Skybrush's segments) is C² at its joints, its Bézier points are its
    /// degree-7 form's, and at rest it starts and ends on the motion's points.
    #[test]
    fn a_cubic_fit_is_c2_at_its_joints() {
        let duration = 6.0;
        let samples = Samples::even(1, duration, 900, |_, t| {
            let s = t / duration;
            let s = s * s * (3.0 - 2.0 * s);
            [3.0 * (1.5 * s).cos(), 3.0 * (1.5 * s).sin()]
        });
        let kind = FitKind {
            spline: Spline::CubicC2,
            rest: RestAtEnds::Velocity,
        };
        let fit = fit_group(&samples, 8, kind).expect("a fit");
        let (pieces, bezier) = (fit.agents[0].pieces(), &fit.bezier[0]);
        assert!(bezier.iter().all(|b| b.len() == 4), "cubic Bézier points");
        assert_eq!(bezier[0][0], [3.0, 0.0]);
        assert_eq!(bezier[0][1], [3.0, 0.0], "at rest: the first two points coincide");
        for (piece, points) in pieces.iter().zip(bezier) {
            let raised = piece.bezier();
            for u in [0.0, 0.3, 1.0] {
                let (a, b) = (crate::poly::bezier_at(&raised, u), {
                    let p: [Point<2>; 4] = std::array::from_fn(|i| points[i]);
                    crate::poly::bezier_at(&p, u)
                });
                assert!(norm([a[0] - b[0], a[1] - b[1]]) < 1e-12, "u {u}: {a:?} {b:?}");
            }
        }
        for w in pieces.windows(2) {
            let (l, r) = (w[0].at(w[0].duration), w[1].at(0.0));
            for order in 0..3 {
                let (x, y) = (l[order], r[order]);
                assert!(
                    norm([x[0] - y[0], x[1] - y[1]]) < 1e-9 * (1.0 + norm(x)),
                    "order {order}: {x:?} {y:?}"
                );
            }
        }
        assert!(fit.deviation < 0.05, "{}", fit.deviation);
    }

    /// A motion that turns sharply once (along x, then along y: a corner at t = 5):
    /// splitting the worst piece gathers the joints at the corner and meets a tolerance
    /// with fewer pieces than equal pieces do.
    #[test]
    fn adaptive_joints_gather_where_the_motion_turns() {
        let duration = 10.0;
        let samples: Samples<2> = Samples::even(1, duration, 2000, |_, t| {
            let s = t / duration;
            let smooth = s * s * (3.0 - 2.0 * s);
            [smooth.min(0.5), (smooth - 0.5).max(0.0)]
        });
        let tolerance = 2e-3;
        let rest = FitKind::CRAZYFLIE;
        let adaptive = fit_adaptive(&samples, 2, 31, Some(tolerance), rest).expect("a fit");
        assert!(adaptive.deviation <= tolerance, "{}", adaptive.deviation);
        let pieces = adaptive.agents[0].pieces().len();
        let even = fit_group(&samples, pieces, rest).expect("a fit");
        assert!(even.deviation > tolerance, "equal pieces miss it: {} with {pieces}", even.deviation);
        // The shortest pieces are at the corner (t = 5).
        let shortest = adaptive.agents[0]
            .pieces()
            .iter()
            .zip(adaptive.agents[0].starts())
            .min_by(|a, b| a.0.duration.total_cmp(&b.0.duration))
            .map(|(p, s)| s + 0.5 * p.duration)
            .expect("pieces");
        assert!((shortest - 5.0).abs() < 1.0, "the shortest piece is at t = {shortest}");
        // Exactly a number of pieces when no tolerance is given.
        assert_eq!(fit_adaptive(&samples, 2, 7, None, rest).expect("a fit").agents[0].pieces().len(), 7);
    }

    /// Against an oracle built another way: the design matrix from the spline's pieces
    /// themselves (one unit control point at a time, evaluated in power form) solved by
    /// SVD gives the same least-squares residual as the fit.
    #[test]
    fn the_fit_is_the_least_squares_optimum() {
        let duration = 3.0;
        let samples = Samples::even(1, duration, 300, |_, t| [t.sin() * t, (2.0 * t).cos()]);
        let kinds = [Spline::SepticC3, Spline::CubicC2]
            .into_iter()
            .flat_map(|spline| [RestAtEnds::Velocity, RestAtEnds::VelocityAndAcceleration].map(|rest| FitKind { spline, rest }));
        for (pieces, kind) in [1, 2, 5].into_iter().flat_map(|p| kinds.clone().map(move |k| (p, k))) {
            let fit = fit_group(&samples, pieces, kind).expect("a fit");
            let u = knot_vector(kind.spline, &even_joints(pieces, duration), duration);
            let count = u.len() - kind.spline.degree() - 1;
            let held = kind.rest.fixed().min(count / 2);
            let (start, goal) = (samples.positions[0][0], samples.positions[0][samples.times.len() - 1]);
            let spline = |control: &[Point<2>]| {
                let bezier = agent_bezier(&u, kind.spline, control, pieces, (control[0], control[count - 1]));
                power_form(&u, kind.spline, &bezier, duration)
            };
            let mut fixed = vec![[0.0; 2]; count];
            for (i, c) in fixed.iter_mut().enumerate() {
                if i < held {
                    *c = start;
                } else if i >= count - held {
                    *c = goal;
                }
            }
            let fixed_part = spline(&fixed);
            let m = samples.times.len();
            let free = count - 2 * held;
            if free == 0 {
                // Nothing to fit (one cubic held at rest at both ends): the fixed part.
                for &t in &samples.times {
                    assert_eq!(fit.agents[0].evaluate(t)[0], fixed_part.evaluate(t)[0], "{kind:?}");
                }
                continue;
            }
            for axis in 0..2 {
                let mut design = DMatrix::<f64>::zeros(m, free);
                for i in 0..free {
                    let mut unit = vec![[0.0; 2]; count];
                    unit[i + held][axis] = 1.0;
                    let column = spline(&unit);
                    for (row, &t) in samples.times.iter().enumerate() {
                        design[(row, i)] = column.evaluate(t)[0][axis];
                    }
                }
                let target = DVector::from_iterator(
                    m,
                    samples
                        .times
                        .iter()
                        .zip(&samples.positions[0])
                        .map(|(&t, x)| x[axis] - fixed_part.evaluate(t)[0][axis]),
                );
                let solution = design.clone().svd(true, true).solve(&target, 1e-14).expect("an SVD solution");
                let oracle = (&design * solution - &target).norm_squared();
                let ours: f64 = samples
                    .times
                    .iter()
                    .zip(&samples.positions[0])
                    .map(|(&t, x)| (fit.agents[0].evaluate(t)[0][axis] - x[axis]).powi(2))
                    .sum();
                assert!(
                    (ours - oracle).abs() <= 1e-9 * (1.0 + oracle),
                    "{kind:?}, {pieces} pieces, axis {axis}: {ours} against {oracle}"
                );
            }
        }
    }
}
