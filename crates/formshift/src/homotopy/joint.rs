//! Predictor–corrector tracking of all roots of the homotopy together (groups of fewer
//! than [`RootTrackingOptions::per_root_from`] moving roots, and the fallback of
//! [`super::per_root`]).
//!
//! Each step predicts every root by cubic Hermite extrapolation from the last two
//! accepted knots, corrects all roots simultaneously with Aberth–Ehrlich sweeps,
//! and accepts the step only if
//! - the predictor error is small against the distance to the nearest other root
//!   (so the corrector converges to this root's continuation, not a neighbour's),
//! - the Smith inclusion discs `|z - z_j| ≤ m |W_j|` are pairwise disjoint (each
//!   then holds exactly one root of the reduced homotopy), and
//! - each root's move lies well inside the disc of radius half its nearest-neighbour
//!   distance, at both ends of the step: no agent can jump to another's path.

use super::kernel::{Homotopy, RootEval, Roots};
use super::problem::{
    abs, agent_goals, assign_goals, mu_window, nearest_other_distance, s_of_mu, Prepared, Reduced, RootTrackingOptions, TrackFailure,
    END_FRACTION,
};
use super::tracked::{hermite, AtKnots, TrackStats, Tracked, TrackedRoots};
use num_complex::Complex64 as C64;

/// A root is frozen (not evaluated) while it is within this fraction of its
/// nearest-neighbour distance of its start point by the first-order expansion, or
/// once it moves slower than this (per unit of μ) next to a goal point. Roots in a
/// large group move one wave at a time, so most are frozen at any step: a step
/// costs O(active · n), not O(n²).
pub(crate) const FREEZE_FRACTION: f64 = 1e-10;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum RootState {
    /// At z = a_j - c_j λ / γ to first order, not evaluated.
    AtStart,
    /// Tracked.
    Active,
    /// Next to a goal point and no longer moving; not evaluated.
    Arrived,
}

/// Tracks all roots of `γ P_a + λ P_b` for μ = ln λ over the window where they move.
///
/// Knots are in μ; positions at the two ends of the window are within
/// [`END_FRACTION`] of a nearest-neighbour distance of the start and goal points.
/// `prepared` must be [`Prepared::new`] of `reduced`.
///
/// One function on purpose: the step loop's state (the roots, their states, the gaps
/// at two knots, the step size) is read and updated by every stage of a step, and
/// the certificate's argument is easier to check when it reads top to bottom.
#[allow(
    clippy::too_many_lines,
    reason = "all roots' predictor–corrector loop: the step, the shared certificates and the retry state are shared by every branch; split, its many mutable locals would pass between functions"
)]
pub(crate) fn track(reduced: &Reduced, prepared: &Prepared, gamma: C64, options: &RootTrackingOptions) -> Result<Tracked, TrackFailure> {
    let Prepared {
        a,
        b,
        fixed,
        ends,
        gap_start,
        gap_goal,
        start_residues: residues,
        ..
    } = prepared;
    let (a, b) = (a.as_slice(), b.as_slice());
    let m = a.len();
    let n = reduced.start.len();
    let (mu_start, mu_end) = if m > 0 {
        mu_window(gamma, prepared, END_FRACTION)
    } else {
        (0.0, 1.0)
    };

    // First-order start: z_j = a_j - c_j λ / γ.
    let offset_size = |j: usize, mu: f64| (residues[j].ln_abs() + mu).exp() / gamma.norm();
    let offset =
        |j: usize, mu: f64| -> C64 { C64::from_polar(offset_size(j, mu), residues[j].mantissa.arg() - gamma.arg() + std::f64::consts::PI) };
    let frozen_at_start = |j: usize, mu: f64| offset_size(j, mu) <= FREEZE_FRACTION * gap_start[j];
    // An iterate exactly on a start or goal point cannot be evaluated (a zero
    // factor): evaluate a hair away instead, folding the nudge into the correction.
    let eval_nudged = |hom: &Homotopy, roots: &Roots, j: usize, e: &mut RootEval| {
        if !e.is_finite() {
            let z = roots.get(j);
            let nudge = C64::from_polar(1e-13 * (1.0 + z.norm()), 0.7);
            let mut again = hom.eval(ends, roots, m, j, z + nudge);
            again.aberth -= nudge;
            *e = again;
        }
    };
    let mut state: Vec<RootState> = (0..m)
        .map(|j| {
            if frozen_at_start(j, mu_start) {
                RootState::AtStart
            } else {
                RootState::Active
            }
        })
        .collect();
    let mut all: Vec<C64> = (0..m).map(|j| a[j] + offset(j, mu_start)).collect();
    all.extend_from_slice(fixed);
    let mut roots = Roots::from_points(&all);
    let mut near_now = nearest_distances(&all);
    // The gaps at the knot before, to extrapolate each gap to the next knot.
    let mut near_before = near_now.clone();
    let mut stats = TrackStats::default();
    let mut evals: Vec<RootEval> = Vec::with_capacity(m);
    let active: Vec<usize> = (0..m).filter(|&j| state[j] == RootState::Active).collect();
    let fail = |mu: f64, roots: &Roots, reason: String| -> TrackFailure {
        let (i, k, d) = closest_pair(roots);
        let agent_of = |idx: usize| {
            if idx < m {
                reduced.moving_agents[idx]
            } else {
                reduced.fixed[idx - m].0
            }
        };
        TrackFailure {
            s: s_of_mu(mu),
            z: (roots.get(i) + roots.get(k)) * 0.5,
            agents: (agent_of(i), agent_of(k)),
            distance: d,
            reason,
            outpaced: false,
        }
    };

    // Converge the first knot.
    let mut tangents = vec![C64::new(0.0, 0.0); m];
    for j in 0..m {
        if state[j] == RootState::AtStart {
            tangents[j] = offset(j, mu_start);
        }
    }
    if !active.is_empty() {
        let hom = Homotopy::at_mu(gamma, mu_start);
        let mut converged = false;
        for _ in 0..options.max_corrector_sweeps {
            hom.sweep(ends, &roots, m, &active, &mut evals);
            stats.sweeps += 1;
            stats.root_evaluations += active.len();
            let mut max_corr: f64 = 0.0;
            for (idx, &j) in active.iter().enumerate() {
                let e = &mut evals[idx];
                eval_nudged(&hom, &roots, j, e);
                max_corr = max_corr.max(if e.is_finite() { e.aberth.norm() } else { f64::INFINITY });
            }
            for (idx, &j) in active.iter().enumerate() {
                let e = evals[idx];
                if e.is_finite() {
                    roots.set(j, roots.get(j) - e.aberth);
                    tangents[j] = e.tangent;
                }
            }
            if max_corr <= options.corrector_tolerance {
                converged = true;
                break;
            }
        }
        if !converged {
            return Err(fail(mu_start, &roots, "the roots near the start points did not converge".into()));
        }
    }

    let mut knots = vec![mu_start];
    let mut kernel_positions = vec![(0..n).map(|j| roots.get(j)).collect::<Vec<_>>()];
    let mut kernel_tangents = vec![tangents.clone()];
    let mut mu = mu_start;
    let mut h = options.max_step.min(0.25);
    let mut trial = roots.clone();
    let mut knot_separation = f64::INFINITY;

    while mu < mu_end && m > 0 {
        if stats.accepted + stats.rejected >= options.max_steps {
            return Err(fail(mu, &roots, format!("no progress after {} steps", options.max_steps)));
        }
        if h < options.min_step {
            return Err(fail(
                mu,
                &roots,
                format!(
                    "step size fell below {:e}: the path runs into the discriminant variety (two agents meet)",
                    options.min_step
                ),
            ));
        }
        let mu_new = if mu + h >= mu_end - 1e-9 { mu_end } else { mu + h };
        let hom = Homotopy::at_mu(gamma, mu_new);
        // Wake the roots whose first-order offset now matters.
        let mut step_state = state.clone();
        for (j, st) in step_state.iter_mut().enumerate() {
            if *st == RootState::AtStart && !frozen_at_start(j, mu_new) {
                *st = RootState::Active;
            }
        }
        let step_active: Vec<usize> = (0..m).filter(|&j| step_state[j] == RootState::Active).collect();
        // Predict.
        let last = knots.len() - 1;
        for j in 0..m {
            let p = match step_state[j] {
                RootState::Arrived => roots.get(j),
                _ if state[j] == RootState::AtStart => a[j] + offset(j, mu_new),
                _ if last == 0 => roots.get(j) + tangents[j] * (mu_new - mu),
                _ => hermite(
                    knots[last - 1],
                    kernel_positions[last - 1][j],
                    kernel_tangents[last - 1][j],
                    mu,
                    roots.get(j),
                    tangents[j],
                    mu_new,
                ),
            };
            trial.set(j, p);
        }
        // A step whose predicted move already breaks the move limit is refused
        // before any sweep (the corrected move differs from the predicted one by
        // the predictor error, a fifth of the same gap at most).
        // The limit is taken at the smaller of the gap now and the gap extrapolated
        // linearly to the new knot (at most halved): a closing pair would otherwise
        // pass this test and fail the one after the sweeps.
        let last_h = if last > 0 { mu - knots[last - 1] } else { 0.0 };
        let predicted_move_ratio = step_active
            .iter()
            .map(|&j| {
                let closing = if last_h > 0.0 {
                    (near_before[j] - near_now[j]).max(0.0) * ((mu_new - mu) / last_h)
                } else {
                    0.0
                };
                let gap = (near_now[j] - closing).max(0.5 * near_now[j]);
                abs(trial.get(j) - roots.get(j)) / (options.move_fraction * 0.5 * gap)
            })
            .fold(0.0, f64::max);
        if predicted_move_ratio > 1.0 {
            stats.rejected += 1;
            stats.rejected_isolation += 1;
            h *= (0.8 / predicted_move_ratio).clamp(0.1, 0.8);
            trial = roots.clone();
            continue;
        }
        // Correct.
        let mut ok = true;
        let mut predictor_ratio: f64 = 0.0;
        let mut sweeps = 0;
        let mut last_max = f64::INFINITY;
        let mut converged = step_active.is_empty();
        let mut final_correction: f64 = 0.0;
        while !converged && sweeps < options.max_corrector_sweeps {
            hom.sweep(ends, &trial, m, &step_active, &mut evals);
            sweeps += 1;
            stats.sweeps += 1;
            stats.root_evaluations += step_active.len();
            let mut max_corr: f64 = 0.0;
            for (idx, &j) in step_active.iter().enumerate() {
                let e = &mut evals[idx];
                eval_nudged(&hom, &trial, j, e);
                let c = if e.is_finite() { e.aberth.norm_sqr().sqrt() } else { f64::INFINITY };
                if sweeps == 1 {
                    let half_gap = 0.5 * near_now[j];
                    predictor_ratio = predictor_ratio
                        .max(c / (options.predictor_fraction * half_gap))
                        .max(c / options.path_tolerance);
                }
                max_corr = max_corr.max(c);
            }
            if !max_corr.is_finite() || (sweeps == 1 && predictor_ratio > 1.0) {
                stats.rejected_predictor += 1;
                ok = false;
                break;
            }
            for (idx, &j) in step_active.iter().enumerate() {
                trial.set(j, trial.get(j) - evals[idx].aberth);
            }
            final_correction = max_corr;
            if max_corr <= options.corrector_tolerance {
                converged = true;
                break;
            }
            if sweeps > 2 && max_corr > 0.5 * last_max {
                break;
            }
            last_max = max_corr;
        }
        if ok && !converged {
            stats.rejected_corrector += 1;
            ok = false;
        }
        let mut new_near = near_now.clone();
        let mut worst_disc: f64 = 0.0;
        let mut move_ratio: f64 = 0.0;
        let mut step_separation = f64::INFINITY;
        if ok && !step_active.is_empty() {
            // Certificates at the new knot, from the last sweep (evaluated at the
            // pre-update points, which differ from the accepted ones by < tolerance).
            let shift = final_correction;
            let deg = m as f64;
            for (idx, &j) in step_active.iter().enumerate() {
                let e = &evals[idx];
                let measured = e.nearest2.sqrt();
                let d = measured - 2.0 * shift;
                new_near[j] = d;
                step_separation = step_separation.min(measured + 2.0 * shift);
                let radius = if e.ln_weierstrass.is_finite() {
                    deg * e.ln_weierstrass.exp() * (1.0 + 1e-9) + shift + 1e-15
                } else {
                    shift + 1e-15
                };
                let ratio = radius / (0.5 * d);
                worst_disc = worst_disc.max(ratio);
                let moved = (trial.get(j) - roots.get(j)).norm_sqr().sqrt();
                let move_limit = options.move_fraction * 0.5 * d.min(near_now[j]);
                move_ratio = move_ratio.max(moved / move_limit);
                if !(ratio < 1.0) {
                    ok = false;
                }
            }
            if !ok || !(move_ratio <= 1.0) {
                stats.rejected_isolation += 1;
                ok = false;
            }
        }
        if !ok {
            stats.rejected += 1;
            h *= if predictor_ratio > 1.0 {
                (0.8 / predictor_ratio.powf(0.25)).clamp(0.1, 0.5)
            } else if move_ratio > 1.0 && move_ratio.is_finite() {
                // Moves grow linearly with the step.
                (0.8 / move_ratio).clamp(0.1, 0.8)
            } else {
                0.5
            };
            trial = roots.clone();
            continue;
        }
        // Accept.
        stats.accepted += 1;
        knot_separation = knot_separation.min(step_separation);
        stats.worst_disc_ratio = stats.worst_disc_ratio.max(worst_disc);
        for (idx, &j) in step_active.iter().enumerate() {
            let e = &evals[idx];
            tangents[j] = if e.is_finite() { e.tangent } else { C64::new(0.0, 0.0) };
        }
        for j in 0..m {
            if step_state[j] == RootState::AtStart {
                tangents[j] = offset(j, mu_new);
            }
        }
        if m < n {
            let fixed_near = fixed_nearest(&trial, m);
            new_near[m..].copy_from_slice(&fixed_near);
        }
        roots = trial.clone();
        mu = mu_new;
        knots.push(mu);
        kernel_positions.push((0..n).map(|j| roots.get(j)).collect());
        kernel_tangents.push(tangents.clone());
        near_before = std::mem::replace(&mut near_now, new_near);
        // Freeze the roots that have come to rest next to a goal point.
        for &j in &step_active {
            let z = roots.get(j);
            if abs(tangents[j]) <= FREEZE_FRACTION * near_now[j] {
                let near_goal = b.iter().zip(gap_goal).any(|(&g, &gap)| abs(g - z) <= 1e-3 * gap);
                if near_goal {
                    step_state[j] = RootState::Arrived;
                    tangents[j] = C64::new(0.0, 0.0);
                }
            }
        }
        state = step_state;
        let predictor_growth = if predictor_ratio > 0.0 {
            (0.7 / predictor_ratio).powf(0.25)
        } else {
            2.0
        };
        let move_growth = if move_ratio > 0.0 { 0.8 / move_ratio } else { 2.0 };
        let growth = predictor_growth.min(move_growth).clamp(0.5, 2.0);
        h = (h * growth).min(options.max_step);
    }
    let goal_of_root =
        assign_goals(b, (0..m).map(|j| roots.get(j)), |j, g| 0.25 * near_now[j].min(gap_goal[g])).map_err(|(_, _, dist)| {
            fail(
                mu,
                &roots,
                format!("an agent did not end next to a free goal point (distance {dist:.3e})"),
            )
        })?;

    Ok(in_agent_order(
        reduced,
        knots,
        &kernel_positions,
        &kernel_tangents,
        &goal_of_root,
        knot_separation,
        stats,
    ))
}

/// Assembles [`Tracked`] from knots and per-knot roots in kernel order (moving roots,
/// then fixed ones; tangents of the moving roots only).
pub(crate) fn in_agent_order(
    reduced: &Reduced,
    knots: Vec<f64>,
    kernel_positions: &[Vec<C64>],
    kernel_tangents: &[Vec<C64>],
    goal_of_root: &[usize],
    knot_separation: f64,
    stats: TrackStats,
) -> Tracked {
    let n = reduced.start.len();
    let mut positions = Vec::with_capacity(knots.len());
    let mut tangents_out = Vec::with_capacity(knots.len());
    for (kp, kt) in kernel_positions.iter().zip(kernel_tangents) {
        let mut p = vec![C64::new(0.0, 0.0); n];
        let mut t = vec![C64::new(0.0, 0.0); n];
        for (idx, &agent) in reduced.moving_agents.iter().enumerate() {
            p[agent] = kp[idx];
            t[agent] = kt[idx];
        }
        for (f, &(agent, _)) in reduced.fixed.iter().enumerate() {
            p[agent] = kp[reduced.moving_agents.len() + f];
        }
        positions.push(p);
        tangents_out.push(t);
    }
    let at = AtKnots {
        positions,
        tangents: tangents_out,
    };
    Tracked {
        knots,
        roots: TrackedRoots::AtKnots(at),
        goal_of: agent_goals(reduced, goal_of_root),
        length: None,
        knot_separation,
        stats,
    }
}

/// Nearest-other distance of each point (O(n²): used once at the start). A lone
/// point gets 1, the normalised formation radius: nothing is near it.
fn nearest_distances(points: &[C64]) -> Vec<f64> {
    (0..points.len()).map(|j| nearest_other_distance(points, &[], j)).collect()
}

/// Nearest distance of each fixed root (index ≥ m) to any other root.
fn fixed_nearest(roots: &Roots, m: usize) -> Vec<f64> {
    (m..roots.len())
        .map(|j| {
            let z = roots.get(j);
            (0..roots.len())
                .filter(|&k| k != j)
                .map(|k| abs(roots.get(k) - z))
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// The two closest roots and their distance (for failure reports only).
fn closest_pair(roots: &Roots) -> (usize, usize, f64) {
    let points: Vec<[f64; 2]> = (0..roots.len()).map(|j| roots.get(j)).map(|z| [z.re, z.im]).collect();
    crate::geometry::closest_pair(&points).unwrap_or((0, 0, f64::INFINITY))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Largest distance, over the fine run's knots, between the coarse run's cubic
    /// Hermite path and the fine run's root, as a fraction of half the distance from
    /// that root to its nearest other root. Below 1, the coarse path of each agent is
    /// nearer its own root than any other root's half-way line: it never switched.
    fn deviation_from_fine(reduced: &Reduced, prepared: &Prepared, coarse: &Tracked, fine: &Tracked) -> f64 {
        let (coarse_at, fine_at) = (coarse.at_knots(reduced, prepared), joint(fine));
        let n = fine_at.positions[0].len();
        let mut worst: f64 = 0.0;
        for (i, &mu) in fine.knots.iter().enumerate() {
            let Some(seg) = coarse.knots.windows(2).position(|w| w[0] <= mu && mu <= w[1]) else {
                continue;
            };
            let roots = &fine_at.positions[i];
            for j in 0..n {
                let (p, t) = (&coarse_at.positions, &coarse_at.tangents);
                let z = hermite(
                    coarse.knots[seg],
                    p[seg][j],
                    t[seg][j],
                    coarse.knots[seg + 1],
                    p[seg + 1][j],
                    t[seg + 1][j],
                    mu,
                );
                let gap = (0..n)
                    .filter(|&k| k != j)
                    .map(|k| (roots[k] - roots[j]).norm())
                    .fold(f64::INFINITY, f64::min);
                worst = worst.max((z - roots[j]).norm() / (0.5 * gap));
            }
        }
        worst
    }

    /// The roots of joint tracking at its knots.
    fn joint(tracked: &Tracked) -> &AtKnots {
        match &tracked.roots {
            TrackedRoots::AtKnots(at) => at,
            TrackedRoots::PerRoot(_) => panic!("joint tracking gives the roots at its knots"),
        }
    }

    /// The reference paths: joint tracking with eight times smaller moves.
    fn fine(reduced: &Reduced, prepared: &Prepared, gamma: C64) -> Result<Tracked, TrackFailure> {
        let options = RootTrackingOptions {
            move_fraction: 0.1,
            predictor_fraction: 0.05,
            ..RootTrackingOptions::default()
        };
        track(reduced, prepared, gamma, &options)
    }

    fn points(n: usize) -> impl Strategy<Value = Vec<C64>> {
        prop::collection::vec((-1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y)| C64::new(x, y)), n)
    }

    fn well_separated(p: &[C64]) -> bool {
        nearest_distances(p).iter().all(|&d| d > 1e-3)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// The default steps follow the same root paths as steps with eight times
        /// smaller moves: the same goal for every agent, and the coarse cubic pieces
        /// stay well inside each root's isolating disc at every fine knot (at most 4% of
        /// its radius in 200 cases when this was written; a quarter is asserted).
        #[test]
        fn default_steps_follow_the_fine_root_paths(
            (a, b) in (4usize..40).prop_flat_map(|n| (points(n), points(n))),
            angle in -3.0..3.0f64,
        ) {
            prop_assume!(well_separated(&a) && well_separated(&b));
            let (reduced, prepared, gamma) = (Reduced::new(&a, &b), Prepared::new(&Reduced::new(&a, &b)), C64::from_polar(1.0, angle));
            let coarse = track(&reduced, &prepared, gamma, &RootTrackingOptions::default());
            let (Ok(coarse), Ok(fine)) = (coarse, fine(&reduced, &prepared, gamma)) else {
                // A path next to the discriminant variety may fail either way; a
                // failure is reported, never a silent collision.
                return Ok(());
            };
            prop_assert_eq!(&coarse.goal_of, &fine.goal_of, "same goal for every agent");
            let deviation = deviation_from_fine(&reduced, &prepared, &coarse, &fine);
            prop_assert!(deviation < 0.25, "coarse path strays {deviation:.3} of the half gap from the fine root");
        }

        /// Per-root tracking follows the same root paths as joint tracking with eight
        /// times smaller moves: the same goal for every agent, and its cubic pieces at
        /// the shared knots stay well inside each root's isolating disc at every fine knot.
        #[test]
        fn per_root_steps_follow_the_fine_root_paths(
            (a, b) in (4usize..40).prop_flat_map(|n| (points(n), points(n))),
            angle in -3.0..3.0f64,
        ) {
            prop_assume!(well_separated(&a) && well_separated(&b));
            let (reduced, prepared, gamma) = (Reduced::new(&a, &b), Prepared::new(&Reduced::new(&a, &b)), C64::from_polar(1.0, angle));
            let coarse = super::super::per_root::track(&reduced, &prepared, gamma, &RootTrackingOptions::default());
            let (Ok(coarse), Ok(fine)) = (coarse, fine(&reduced, &prepared, gamma)) else {
                return Ok(());
            };
            prop_assert!(coarse.stats.per_root, "tracked per root");
            prop_assert_eq!(&coarse.goal_of, &fine.goal_of, "same goal for every agent");
            let deviation = deviation_from_fine(&reduced, &prepared, &coarse, &fine);
            prop_assert!(deviation < 0.25, "per-root path strays {deviation:.3} of the half gap from the fine root");
        }
    }
}
