//! Degree-7 pieces per agent, as a flight controller flies them (see
//! [`formshift_motion::poly`]): cut at every agent's joints into segments shared by the
//! group, each agent's part of a segment a Bézier curve of 8 control points; an agent
//! whose trajectory has ended holds its last point.

use super::{Extremum, Segments};
use formshift_motion::geometry::norm;
use formshift_motion::path::Point;
use formshift_motion::poly::{bezier_at, bezier_part, split_at, PiecewisePoly, COEFFICIENTS};
use rayon::prelude::*;

/// Every agent's pieces on the group's common segments.
pub(crate) struct PieceSegments<'a, const D: usize> {
    agents: &'a [PiecewisePoly<D>],
    /// Segment boundaries: 0, every agent's joints, the last end.
    grid: Vec<f64>,
}

impl<'a, const D: usize> PieceSegments<'a, D> {
    /// The group's common segments (at least one agent).
    pub(crate) fn new(agents: &'a [PiecewisePoly<D>]) -> Self {
        let mut grid: Vec<f64> = agents
            .iter()
            .flat_map(|a| a.starts().iter().copied().chain(std::iter::once(a.duration())))
            .collect();
        grid.sort_by(f64::total_cmp);
        grid.dedup();
        // No agent: one empty segment.
        grid.resize(grid.len().max(2), 0.0);
        PieceSegments { agents, grid }
    }

    /// The common end.
    pub(crate) fn duration(&self) -> f64 {
        self.grid.last().copied().unwrap_or(0.0)
    }
}

impl<const D: usize> Segments<D, COEFFICIENTS> for PieceSegments<'_, D> {
    fn agents(&self) -> usize {
        self.agents.len()
    }
    fn segments(&self) -> usize {
        self.grid.len() - 1
    }
    fn control_points(&self, seg: usize, agent: usize) -> [Point<D>; COEFFICIENTS] {
        let traj = &self.agents[agent];
        let (t0, t1) = (self.grid[seg], self.grid[seg + 1]);
        if t0 >= traj.duration() {
            // Ended: the last point, held.
            return [traj.evaluate(traj.duration())[0]; COEFFICIENTS];
        }
        // The piece flying the segment's middle; the segment lies inside it.
        let (i, _) = traj.piece_at(0.5 * (t0 + t1));
        let piece = &traj.pieces()[i];
        let start = traj.starts()[i];
        let h = piece.duration;
        let u0 = ((t0 - start) / h).clamp(0.0, 1.0);
        let u1 = ((t1 - start) / h).clamp(0.0, 1.0);
        bezier_part(&piece.bezier(), u0, u1)
    }
    fn time(&self, seg: usize, u: f64) -> f64 {
        self.grid[seg] + u * (self.grid[seg + 1] - self.grid[seg])
    }
    fn knot(&self, knot: usize, agent: usize) -> Point<D> {
        let traj = &self.agents[agent];
        let t = self.grid[knot];
        if knot + 1 == self.grid.len() || t >= traj.duration() {
            return traj.evaluate(traj.duration())[0];
        }
        // The piece that starts here (the segment's own curve begins at its value).
        let (i, _) = traj.piece_at(0.5 * (t + self.grid[knot + 1]));
        traj.pieces()[i].at(t - traj.starts()[i])[0]
    }
}

/// Certified maximum of |B(u)| over u ∈ [0, 1] for a Bézier curve B: the largest
/// control point bounds it (convex hull), refined by halving until the bound is within
/// `tol` of a value attained. Returns (bound, attained, u).
fn max_norm<const D: usize, const N: usize>(cp: [Point<D>; N], tol: f64) -> (f64, f64, f64) {
    let (mut attained, mut at) = (norm(&cp[0]), 0.0);
    if norm(&cp[N - 1]) > attained {
        attained = norm(&cp[N - 1]);
        at = 1.0;
    }
    let mut bound = 0.0f64;
    let mut stack = vec![(cp, 0.0, 1.0, 0u32)];
    while let Some((piece, u0, u1, depth)) = stack.pop() {
        let hull = piece.iter().map(norm).fold(0.0, f64::max);
        let um = 0.5 * (u0 + u1);
        let mid = norm(&bezier_at(&piece, 0.5));
        if mid > attained {
            attained = mid;
            at = um;
        }
        if hull <= attained + tol || depth >= 40 {
            bound = bound.max(hull);
            continue;
        }
        let (l, r) = split_at(&piece, 0.5);
        stack.push((l, u0, um, depth + 1));
        stack.push((r, um, u1, depth + 1));
    }
    (bound.max(attained), attained, at)
}

/// Certified maximum speed and acceleration of the pieces over continuous time (the
/// firmware's hold after the end is at rest), to `relative` of the attained values.
pub(crate) fn pieces_motion<const D: usize>(agents: &[PiecewisePoly<D>], relative: f64) -> (Extremum, Extremum) {
    let per_agent: Vec<[(f64, f64, f64); 2]> = agents
        .par_iter()
        .map(|traj| {
            let mut best = [(0.0f64, 0.0f64, 0.0f64); 2];
            for (piece, start) in traj.pieces().iter().zip(traj.starts()) {
                let h = piece.duration;
                let b = piece.bezier();
                let degree = (COEFFICIENTS - 1) as f64;
                let velocity: [Point<D>; COEFFICIENTS - 1] =
                    std::array::from_fn(|i| std::array::from_fn(|c| degree * (b[i + 1][c] - b[i][c]) / h));
                let acceleration: [Point<D>; COEFFICIENTS - 2] = std::array::from_fn(|i| {
                    std::array::from_fn(|c| degree * (degree - 1.0) * (b[i + 2][c] - 2.0 * b[i + 1][c] + b[i][c]) / (h * h))
                });
                let scale_v = velocity.iter().map(norm).fold(0.0, f64::max);
                let scale_a = acceleration.iter().map(norm).fold(0.0, f64::max);
                // The Bézier form is computed from the power form: a few rounding units
                // of the control points' size are added to each bound.
                let rounding = 64.0 * f64::EPSILON;
                let (vb, va, vu) = max_norm(velocity, relative * scale_v);
                let (ab, aa, au) = max_norm(acceleration, relative * scale_a);
                let (vb, ab) = (vb + rounding * scale_v, ab + rounding * scale_a);
                if vb > best[0].0 {
                    best[0] = (vb, va, start + vu * h);
                }
                if ab > best[1].0 {
                    best[1] = (ab, aa, start + au * h);
                }
            }
            best
        })
        .collect();
    let make = |q: usize| {
        let (agent, best) = per_agent
            .iter()
            .enumerate()
            .max_by(|a, b| a.1[q].0.total_cmp(&b.1[q].0))
            .map_or((0, (0.0, 0.0, 0.0)), |(k, b)| (k, b[q]));
        let attained = per_agent.iter().map(|b| b[q].1).fold(0.0, f64::max);
        Extremum {
            bound: best.0,
            attained,
            agent,
            at_t: best.2,
        }
    };
    (make(0), make(1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use formshift_motion::poly::Piece;

    /// The certified peak speed and acceleration of one piece against dense sampling:
    /// never below, and close above.
    #[test]
    fn peak_speed_and_acceleration_bracket_dense_samples() {
        let piece = Piece {
            duration: 3.0,
            coefficients: [
                [0.0, 0.0, 0.0, 0.4, -0.2, 0.03, 0.001, -0.0004],
                [1.0, 0.0, 0.0, -0.1, 0.05, -0.002, 0.0003, 0.00001],
            ],
        };
        let traj = PiecewisePoly::new(vec![piece.clone()]).expect("a piece");
        let (speed, accel) = pieces_motion(std::slice::from_ref(&traj), 1e-9);
        let (mut v, mut a) = (0.0f64, 0.0f64);
        for k in 0..=30000 {
            let [_, vel, acc] = piece.at(3.0 * f64::from(k) / 30000.0);
            v = v.max(norm(&vel));
            a = a.max(norm(&acc));
        }
        assert!(speed.bound >= v && speed.bound <= v * (1.0 + 1e-6), "{speed:?} against {v}");
        assert!(accel.bound >= a && accel.bound <= a * (1.0 + 1e-6), "{accel:?} against {a}");
    }
}
