//! Certified clearance between every agent and every stationary obstacle over
//! continuous time.
//!
//! One agent's motion over a parameter interval is bounded by the chord between its
//! ends and how far it can stray from that chord (for a cubic Bézier piece, the largest
//! distance of a control point from the chord's matching point; for an affine motion,
//! a second-derivative bound). The signed distance over the piece is then at least the
//! obstacle's exact lower bound over the chord minus that deviation: second order in
//! the piece's length, so the branch and bound settles near a minimum quickly.

use super::{Clearance, Segments};
use formshift_motion::affine::AffineMap;
use formshift_motion::geometry::{matrix, norm, Aabb, Obstacle, Point};
use formshift_motion::poly::{bezier_halves, bezier_middle};
use formshift_motion::timing::TimeLaw;
use rayon::prelude::*;

/// The deepest a piece is refined (2⁻⁵⁰ of its segment).
const MAX_DEPTH: u32 = 50;

/// One agent's best so far: (certified lower bound, attained, segment, parameter, obstacle).
#[derive(Clone, Copy)]
struct AgentBest {
    lower: f64,
    attained: f64,
    segment: usize,
    param: f64,
    obstacle: usize,
}

impl AgentBest {
    fn none() -> Self {
        AgentBest {
            lower: f64::INFINITY,
            attained: f64::INFINITY,
            segment: 0,
            param: 0.0,
            obstacle: 0,
        }
    }
}

/// A piece of one agent's motion: what the branch and bound needs of it.
trait Piece<const D: usize>: Sized {
    /// The chord's ends and how far the motion strays from the chord.
    fn chord(&self) -> (Point<D>, Point<D>, f64);
    /// The position in the middle and the parameter there.
    fn middle(&self) -> (Point<D>, f64);
    /// The two halves.
    fn halves(&self) -> (Self, Self);
    /// A box holding the piece.
    fn bounds(&self) -> Aabb<D> {
        let (a, b, dev) = self.chord();
        let mut aabb = Aabb::of_points(&[a, b]);
        for c in 0..D {
            aabb.lo[c] -= dev;
            aabb.hi[c] += dev;
        }
        aabb
    }
}

/// The minimum signed distance of the piece's motion to one obstacle, refined only
/// while it can matter (below `stop_above`); the best found goes into `best`.
fn refine<const D: usize, P: Piece<D>>(
    root: P,
    obstacle: &Obstacle,
    index: usize,
    segment: usize,
    stop_above: f64,
    tol: f64,
    best: &mut AgentBest,
) {
    let mut stack = vec![(root, 0u32)];
    while let Some((piece, depth)) = stack.pop() {
        let (a, b, dev) = piece.chord();
        let lb = obstacle.segment_lower_bound(&a, &b) - dev;
        let (m, param) = piece.middle();
        let at_middle = obstacle.signed_distance(&m);
        if at_middle < best.attained {
            *best = AgentBest {
                attained: at_middle,
                segment,
                param,
                obstacle: index,
                ..*best
            };
        }
        let threshold = stop_above.min(best.attained);
        // Once an agent is inside an obstacle the motion fails whatever the depth:
        // pieces that may be inside too are not refined further (their bound, loose
        // there, stays a valid lower bound).
        let settled = best.attained < 0.0 && lb < 0.0;
        if settled || lb >= threshold || threshold - lb <= tol || depth >= MAX_DEPTH || !lb.is_finite() {
            best.lower = best.lower.min(if lb.is_nan() { f64::NEG_INFINITY } else { lb });
            continue;
        }
        let (l, r) = piece.halves();
        stack.push((l, depth + 1));
        stack.push((r, depth + 1));
    }
}

/// Obstacles whose boxes come within `reach` of `aabb`.
fn near<'a, const D: usize>(
    obstacles: &'a [(Obstacle, Aabb<D>)],
    aabb: &'a Aabb<D>,
    reach: f64,
) -> impl Iterator<Item = (usize, &'a Obstacle)> + 'a {
    obstacles
        .iter()
        .enumerate()
        .filter(move |(_, (_, b))| {
            // Boxes that overlap say nothing (the piece may be inside the obstacle).
            let gap = b.distance_2(aabb).sqrt();
            !(gap > 0.0 && gap >= reach)
        })
        .map(|(k, (o, _))| (k, o))
}

#[derive(Clone, Copy)]
struct BezierPiece<const D: usize, const N: usize> {
    cp: [Point<D>; N],
    u0: f64,
    u1: f64,
}

impl<const D: usize, const N: usize> Piece<D> for BezierPiece<D, N> {
    fn chord(&self) -> (Point<D>, Point<D>, f64) {
        let (a, b) = (self.cp[0], self.cp[N - 1]);
        // B(u) − chord(u) is the Bézier with control points cp_k − chord(k/(N − 1)).
        let dev = (1..N - 1)
            .map(|k| {
                let f = k as f64 / (N - 1) as f64;
                norm(&std::array::from_fn::<f64, D, _>(|c| self.cp[k][c] - (a[c] + f * (b[c] - a[c]))))
            })
            .fold(0.0, f64::max);
        (a, b, dev)
    }
    fn middle(&self) -> (Point<D>, f64) {
        (bezier_middle(&self.cp), 0.5 * (self.u0 + self.u1))
    }
    fn halves(&self) -> (Self, Self) {
        let (l, r) = bezier_halves(&self.cp);
        let um = 0.5 * (self.u0 + self.u1);
        (
            BezierPiece {
                cp: l,
                u0: self.u0,
                u1: um,
            },
            BezierPiece {
                cp: r,
                u0: um,
                u1: self.u1,
            },
        )
    }
}

fn finish(bests: Vec<AgentBest>, time: impl Fn(usize, f64) -> f64, radius: f64) -> Option<Clearance> {
    let (agent, best) = bests.iter().enumerate().min_by(|a, b| a.1.attained.total_cmp(&b.1.attained))?;
    let lower = bests.iter().map(|b| b.lower).fold(f64::INFINITY, f64::min).min(best.attained);
    Some(Clearance {
        min: lower - radius,
        attained: best.attained - radius,
        at_t: time(best.segment, best.param),
        agent,
        obstacle: best.obstacle,
    })
}

/// Certified clearance of piecewise cubic (or sampled straight-line) motions.
pub(crate) fn segments_clearance<const D: usize, const N: usize>(
    src: &dyn Segments<D, N>,
    obstacles: &[Obstacle],
    radius: f64,
    tol: f64,
) -> Option<Clearance> {
    if obstacles.is_empty() || src.agents() == 0 {
        return None;
    }
    let boxed: Vec<(Obstacle, Aabb<D>)> = obstacles.iter().map(|o| (o.clone(), o.aabb::<D>())).collect();
    let (n, segs) = (src.agents(), src.segments());
    // The knots give every agent an attained value first; the smallest is where the
    // search stops refining (a piece whose bound is above it cannot hold the minimum).
    let knot_best = |j: usize| -> AgentBest {
        let mut best = AgentBest::none();
        for knot in 0..=segs {
            let p = src.knot(knot, j);
            for (k, (o, _)) in boxed.iter().enumerate() {
                let d = o.signed_distance(&p);
                if d < best.attained {
                    let (segment, param) = if knot == 0 { (0, 0.0) } else { (knot - 1, 1.0) };
                    best = AgentBest {
                        attained: d,
                        segment,
                        param,
                        obstacle: k,
                        ..best
                    };
                }
            }
        }
        best
    };
    let firsts: Vec<AgentBest> = (0..n).into_par_iter().map(knot_best).collect();
    let stop_above = firsts.iter().map(|b| b.attained).fold(f64::INFINITY, f64::min);
    let bests: Vec<AgentBest> = firsts
        .into_par_iter()
        .enumerate()
        .map(|(j, mut best)| {
            for seg in 0..segs {
                let root = BezierPiece {
                    cp: src.control_points(seg, j),
                    u0: 0.0,
                    u1: 1.0,
                };
                let aabb = root.bounds();
                for (k, o) in near(&boxed, &aabb, stop_above.min(best.attained)) {
                    refine(root, o, k, seg, stop_above, tol, &mut best);
                }
            }
            best
        })
        .collect();
    finish(bests, |seg, u| src.time(seg, u), radius)
}

#[derive(Clone, Copy)]
struct AffinePiece<'a, const D: usize> {
    map: &'a AffineMap<D>,
    x: Point<D>,
    /// Bound on |d²x/ds²| for this agent.
    curvature: f64,
    s0: f64,
    s1: f64,
    p0: Point<D>,
    p1: Point<D>,
}

fn affine_position<const D: usize>(map: &AffineMap<D>, s: f64, x: &Point<D>) -> Point<D> {
    let (q, b) = map.at(s);
    let y = matrix::apply(&q, x);
    std::array::from_fn(|c| y[c] + b[c])
}

impl<const D: usize> Piece<D> for AffinePiece<'_, D> {
    fn chord(&self) -> (Point<D>, Point<D>, f64) {
        // |x(s) − chord(s)| ≤ max|x''| (s1 − s0)² / 8.
        let h = self.s1 - self.s0;
        (self.p0, self.p1, self.curvature * h * h / 8.0)
    }
    fn middle(&self) -> (Point<D>, f64) {
        let sm = 0.5 * (self.s0 + self.s1);
        (affine_position(self.map, sm, &self.x), sm)
    }
    fn halves(&self) -> (Self, Self) {
        let (pm, sm) = self.middle();
        let half = |s0: f64, s1: f64, p0: Point<D>, p1: Point<D>| AffinePiece {
            map: self.map,
            x: self.x,
            curvature: self.curvature,
            s0,
            s1,
            p0,
            p1,
        };
        (half(self.s0, sm, self.p0, pm), half(sm, self.s1, pm, self.p1))
    }
}

/// Certified clearance of an affine motion x(s) = Q(s) X + b(s) of the formation.
pub(crate) fn affine_clearance<const D: usize>(
    map: &AffineMap<D>,
    start: &[Point<D>],
    law: &TimeLaw,
    obstacles: &[Obstacle],
    radius: f64,
    tol: f64,
) -> Option<Clearance> {
    if obstacles.is_empty() || start.is_empty() {
        return None;
    }
    let boxed: Vec<(Obstacle, Aabb<D>)> = obstacles.iter().map(|o| (o.clone(), o.aabb::<D>())).collect();
    let (q2, b2) = (map.q_bounds()[2], map.b_bounds()[2]);
    const PIECES: usize = 64;
    let grid: Vec<f64> = (0..=PIECES).map(|k| k as f64 / PIECES as f64).collect();
    let tracks: Vec<Vec<Point<D>>> = start
        .par_iter()
        .map(|x| grid.iter().map(|&s| affine_position(map, s, x)).collect())
        .collect();
    let knot_best = |j: usize| -> AgentBest {
        let mut best = AgentBest::none();
        for (i, p) in tracks[j].iter().enumerate() {
            for (k, (o, _)) in boxed.iter().enumerate() {
                let d = o.signed_distance(p);
                if d < best.attained {
                    best = AgentBest {
                        attained: d,
                        segment: 0,
                        param: grid[i],
                        obstacle: k,
                        ..best
                    };
                }
            }
        }
        best
    };
    let firsts: Vec<AgentBest> = (0..start.len()).into_par_iter().map(knot_best).collect();
    let stop_above = firsts.iter().map(|b| b.attained).fold(f64::INFINITY, f64::min);
    let bests: Vec<AgentBest> = firsts
        .into_par_iter()
        .enumerate()
        .map(|(j, mut best)| {
            let x = start[j];
            let curvature = (q2 * norm(&x) + b2) * (1.0 + 1e-12);
            for i in 0..PIECES {
                let root = AffinePiece {
                    map,
                    x,
                    curvature,
                    s0: grid[i],
                    s1: grid[i + 1],
                    p0: tracks[j][i],
                    p1: tracks[j][i + 1],
                };
                let aabb = root.bounds();
                for (k, o) in near(&boxed, &aabb, stop_above.min(best.attained)) {
                    refine(root, o, k, i, stop_above, tol, &mut best);
                }
            }
            best
        })
        .collect();
    finish(bests, |_, s| law.t_of_s(s), radius)
}
