//! The σ re-parameterisation: the group path in σ, the fraction of the group's total
//! path length, from the roots tracked in μ.

use super::tracked::{AtKnots, Tracked};
use super::Normalisation;
use crate::path::HermitePath;
use rayon::prelude::*;

/// Share of σ spread uniformly over the tracked window in μ (see [`to_path`]).
pub(super) const IDLE_SHARE: f64 = 0.05;

/// Group path in σ from roots tracked in μ.
///
/// σ is the fraction of the group's total path length (summed over agents): the
/// text's s crowds the motion of a large group into a sliver of [0, 1] (for 1000
/// agents of a grid going to a circle, into s < 1e-80), so time laws run σ instead.
/// The first and last segments join the exact start and goal points to the ends of
/// the tracked window; there the true paths are straight to first order.
/// Returns the path, the μ knots, and dμ/dσ at each tracked knot.
pub(super) fn to_path(
    start: &[[f64; 2]],
    goal: &[[f64; 2]],
    tracked: &Tracked,
    at: &AtKnots,
    norm: &Normalisation,
) -> (HermitePath<2>, Vec<f64>, Vec<f64>) {
    let n = tracked.goal_of.len();
    let k_count = tracked.knots.len();
    // Blocks of n, one per knot of the path: the start formation, the tracked knots,
    // the goal points reached. The derivatives are the tangents in μ (the first and
    // last repeated for the end pieces) until they are scaled to σ below.
    let mut positions: Vec<[f64; 2]> = Vec::with_capacity((k_count + 2) * n);
    positions.extend_from_slice(start);
    for knot in &at.positions {
        positions.extend(knot.iter().map(|&z| norm.to_point(z)));
    }
    positions.extend(tracked.goal_of.iter().map(|&k| goal[k]));
    let mut derivatives: Vec<[f64; 2]> = Vec::with_capacity((k_count + 2) * n);
    for i in std::iter::once(0).chain(0..k_count).chain(std::iter::once(k_count - 1)) {
        derivatives.extend(at.tangents[i].iter().map(|&z| norm.to_vector(z)));
    }
    let (lengths, floor) = piece_lengths(&tracked.knots, n, &positions, &derivatives);
    let group_speed = |i: usize| group_speed(&derivatives, n, i);
    let total: f64 = lengths.iter().sum();
    if !(total > 0.0) {
        let still: Vec<[f64; 2]> = start.to_vec();
        return (
            HermitePath::try_new(
                vec![0.0, 1.0],
                n,
                still.iter().chain(&still).copied().collect(),
                vec![[0.0, 0.0]; 2 * n],
            )
            .expect("a group at rest at its (valid) start points"),
            tracked.knots.clone(),
            vec![0.0; k_count],
        );
    }
    let mut knots = vec![0.0];
    let mut acc = 0.0;
    for l in &lengths[..lengths.len() - 1] {
        acc += l;
        knots.push(acc / total);
    }
    knots.push(1.0);
    let factors: Vec<f64> = (0..k_count)
        .map(|i| {
            let speed = group_speed(i) + floor;
            if speed > 0.0 {
                total / speed
            } else {
                0.0
            }
        })
        .collect();
    // dz/dσ = dz/dμ · dμ/dσ; the end blocks take the first and last knots' factors.
    for (b, derivatives) in derivatives.chunks_mut(n.max(1)).enumerate() {
        let factor = factors[b.saturating_sub(1).min(k_count - 1)];
        for v in derivatives {
            *v = [v[0] * factor, v[1] * factor];
        }
    }
    // Knots must increase strictly even if a piece is too short to register in f64.
    for i in 1..knots.len() - 1 {
        if knots[i] <= knots[i - 1] {
            knots[i] = knots[i - 1] + f64::EPSILON * 0.5;
        }
    }
    let path = HermitePath::try_new(knots, n, positions, derivatives)
        .expect("tracked knots increase from 0 to 1, and the tracked roots and tangents are finite");
    (path, tracked.knots.clone(), factors)
}

/// dσ-length of each piece of the group path (the start chord, the tracked segments in
/// μ, the goal chord) and the floor on dσ/dμ added over the tracked window. `positions`
/// and `derivatives` hold blocks of n: the start formation, the tracked knots (tangents
/// in μ), the goal points.
fn piece_lengths(knots: &[f64], n: usize, positions: &[[f64; 2]], derivatives: &[[f64; 2]]) -> (Vec<f64>, f64) {
    let k_count = knots.len();
    let block = |b: usize| b * n..(b + 1) * n;
    let dist = |p: [f64; 2], q: [f64; 2]| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
    let chord = |b: usize| -> f64 { (0..n).map(|j| dist(positions[b * n + j], positions[(b + 1) * n + j])).sum() };
    let mut lengths = vec![chord(0)];
    lengths.par_extend((0..k_count - 1).into_par_iter().map(|i| {
        let h = knots[i + 1] - knots[i];
        let (now, next) = (block(i + 1), block(i + 2));
        crate::path::group_segment_length(
            h,
            &positions[now.clone()],
            &derivatives[now],
            &positions[next.clone()],
            &derivatives[next],
        )
    }));
    lengths.push(chord(k_count));
    // A floor on dσ/dμ, so that stretches where the group barely moves (and the
    // direction of the few moving agents turns) still take a share of σ: without it
    // those turns would happen in no time, with enormous accelerations.
    let window = knots[k_count - 1] - knots[0];
    let inner: f64 = lengths[1..lengths.len() - 1].iter().sum();
    let floor = if window > 0.0 { IDLE_SHARE * inner / window } else { 0.0 };
    for i in 0..k_count - 1 {
        lengths[i + 1] += floor * (knots[i + 1] - knots[i]);
    }
    // The end pieces are straight to first order (z - a ∝ λ, z - b ∝ 1/λ), and their
    // chord equals the group speed S in μ at the window's ends. Give them the σ-length
    // that makes the chord's speed match the tangent's: chord (S + floor) / S.
    let last_piece = lengths.len() - 1;
    for (piece, knot) in [(0, 0), (last_piece, k_count - 1)] {
        let speed = group_speed(derivatives, n, knot);
        if speed > 0.0 {
            lengths[piece] *= (speed + floor) / speed;
        }
    }
    (lengths, floor)
}

/// The group speed in μ at tracked knot i: the sum of the agents' |dz/dμ|.
fn group_speed(derivatives: &[[f64; 2]], n: usize, i: usize) -> f64 {
    derivatives[(i + 1) * n..(i + 2) * n]
        .iter()
        .map(|v| (v[0] * v[0] + v[1] * v[1]).sqrt())
        .sum()
}
