//! Paths through intermediate formations: a chain of homotopies P_0 → P_1 → … → P_K,
//! each leg the straight path (γ = 1) between exact polynomials whose roots are the
//! formations (Chapter I's A C₁ C₂ … B).
//!
//! The intermediate formations are the straight-line plan's positions at s = i/K
//! (minimum Σ‖start − goal‖² assignment, [`crate::lines`]), each line bent apart by
//! 4s(1 − s) u where it comes closer to another than the endpoints' spacing
//! ([`bend_apart`]). Between two formations
//! whose agents move a small fraction of their spacing, the homotopy's roots move
//! almost on the chords and almost linearly in the text's s (to first order
//! z_j(s) = a_j + s δ_j), so the chain keeps nearly the straight-line plan's
//! separation and speed while every leg is certified by per-root tracking and the
//! agents stay anonymous: each agent tracks its own root through every leg from the
//! shared formations and its own start ([`chain_agent_path`]), and the planner builds
//! the group path from exactly those per-agent computations.
//!
//! Each leg runs in s over an equal share of the group parameter σ. The leg's own root
//! path is sampled at `samples_per_leg` equal steps of s; at a formation the path
//! takes the formation's exact point. With one sample per leg (the planner's), the
//! path is the C² cubic spline through the agent's own formation points
//! ([`clamped_spline_slopes`]), clamped to its root's tangents at the start and the
//! goal: the tracking certifies which point the agent reaches at every formation, the
//! verifier certifies the spline, and the spline has no corner at any formation (the
//! arriving and the leaving roots' tangents differ at second order, and the mean of the
//! two, used before, left a corner the time law had to slow down for). With more
//! samples, dz/ds at a formation is the mean of the arriving leg's γ/e_k and the
//! leaving leg's −c_j/γ (the first-order end expansions).

use super::per_root::{track_root, RootProblem, RootStart};
use super::problem::{mu_window, nearest_of, Prepared, Reduced, RootTrackingOptions, END_FRACTION};
use super::tracked::RootPath;
use super::{AgentError, AgentPath, HomotopyError, Normalisation};
use crate::lines::{self, Assignment};
use crate::path::HermitePath;
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Largest number of legs (and so of shared formations) a chain takes.
pub const MAX_LEGS: usize = 256;

/// Samples of each leg's root path (equal steps of s).
pub const SAMPLES_PER_LEG: usize = 1;

/// One leg's data that every agent needs besides the two formations.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ChainLeg {
    /// The leg's normalisation (of both formations together).
    pub normalisation: Normalisation,
    /// The tracked window in μ = ln(s/(1-s)) (the planner's, from all roots).
    pub window: [f64; 2],
}

/// The shared plan of a chain: the formations and each leg's data.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SharedChain {
    /// K + 1 formations: the start (agent order), K − 1 intermediate ones, the goal set.
    pub formations: Vec<Vec<[f64; 2]>>,
    /// K legs.
    pub legs: Vec<ChainLeg>,
    /// Samples of each leg's root path.
    pub samples_per_leg: usize,
}

/// A planned chain.
#[derive(Clone, Debug)]
pub struct ChainPlan {
    /// What every agent needs.
    pub shared: SharedChain,
    /// The group path in σ.
    pub path: HermitePath<2>,
    /// Goal index reached by each agent.
    pub goal_of: Vec<usize>,
    /// O(n) passes over all agents' legs.
    pub passes: usize,
}

/// One agent's root on one leg, in world coordinates.
#[derive(Clone)]
struct LegTrack {
    /// Index of the point reached in the next formation.
    reached: usize,
    /// Positions at the interior samples.
    positions: Vec<[f64; 2]>,
    /// dz/ds at the interior samples.
    tangents: Vec<[f64; 2]>,
    /// dz/ds at s = 0 and at s = 1.
    ends: [[f64; 2]; 2],
    passes: usize,
}

impl LegTrack {
    /// A placeholder for a point no agent occupies (never read).
    fn unused() -> LegTrack {
        LegTrack {
            reached: 0,
            positions: Vec::new(),
            tangents: Vec::new(),
            ends: [[0.0; 2]; 2],
            passes: 0,
        }
    }
}

/// The number of legs for a straight-line plan whose longest chord is `longest`: each
/// agent moves at most [`LEG_FRACTION`] of `reference` (the smaller of the endpoint
/// spacing and the lines' closest approach) per leg, within [`MAX_LEGS`].
fn legs_for(longest: f64, reference: f64) -> usize {
    if !(reference > 0.0) || !longest.is_finite() {
        return MAX_LEGS;
    }
    ((longest / (LEG_FRACTION * reference)).ceil() as usize).clamp(1, MAX_LEGS)
}

/// Legs × n² the automatic count stays within: a leg tracks n roots at O(n) a pass,
/// about 20 passes each (grid → circle, n = 1000, 256 legs: 36 s on 2 cores), so this
/// bounds the planning time near 15 s. More legs are given with `legs`.
const LEG_BUDGET: f64 = 1e8;

/// The automatic number of legs a group of n agents affords.
fn affordable_legs(n: usize) -> usize {
    ((LEG_BUDGET / (n.max(1) as f64).powi(2)) as usize).max(1)
}

/// The largest move of an agent in one leg, as a fraction of the straight-line plan's
/// smallest distance. The formations' corners (where the arriving and the leaving
/// root's directions differ, by an angle proportional to the move) cost an
/// acceleration that falls as 1/K: grid → circle, n = 100, 65 legs gave 4.8 times the
/// straight-line plan's peak acceleration, 256 legs 1.3 times.
pub(crate) const LEG_FRACTION: f64 = 1.0 / 16.0;

/// The automatic number of legs for n agents whose longest move is `longest`, each leg
/// moving an agent at most [`LEG_FRACTION`] of `reference`, within the planning budget.
pub(crate) fn automatic_legs(n: usize, longest: f64, reference: f64) -> usize {
    legs_for(longest, reference).min(affordable_legs(n)).clamp(1, MAX_LEGS)
}

/// Plans a chain through the straight-line plan's formations; `legs` overrides the
/// automatic count.
pub fn plan_chain(start: &[[f64; 2]], goal: &[[f64; 2]], legs: Option<usize>) -> Result<ChainPlan, HomotopyError> {
    plan_chain_eased(start, goal, legs, false)
}

/// The cubic smoothstep 3u² − 2u³: from rest to rest.
pub(crate) fn smoothstep(u: f64) -> f64 {
    u * u * (3.0 - 2.0 * u)
}

/// [`plan_chain`], with `eased` the formations at the smoothstep of i/K along the lines
/// instead of at i/K, so that the group starts and stops at rest (for a chain that
/// another follows: the travel formation's gathering and spreading). The automatic
/// count takes 1.5 times the legs, the smoothstep's steepest slope, so that no leg moves
/// an agent farther.
pub(crate) fn plan_chain_eased(
    start: &[[f64; 2]],
    goal: &[[f64; 2]],
    legs: Option<usize>,
    eased: bool,
) -> Result<ChainPlan, HomotopyError> {
    let n = start.len();
    let lines = lines::plan(start, goal, 0.0, Assignment::Optimal).map_err(|e| HomotopyError::Chain(e.to_string()))?;
    let ends: Vec<[f64; 2]> = lines.goal_of.iter().map(|&g| goal[g]).collect();
    let longest = start
        .iter()
        .zip(&ends)
        .map(|(a, b)| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt())
        .fold(0.0, f64::max);
    let reference = lines.capt.spacing.min(lines.closest.map_or(f64::INFINITY, |c| c.distance));
    let steepest = if eased { 1.5 } else { 1.0 };
    let k = legs
        .unwrap_or_else(|| legs_for(steepest * longest, reference).min(affordable_legs(n)))
        .clamp(1, MAX_LEGS);
    let bend = bend_apart(start, &ends, lines.capt.spacing);
    let mut formations: Vec<Vec<[f64; 2]>> = vec![start.to_vec()];
    for i in 1..k {
        let u = i as f64 / k as f64;
        let s = if eased { smoothstep(u) } else { u };
        formations.push(bent_formation(start, &ends, &bend, s));
    }
    formations.push(goal.to_vec());
    plan_chain_through(formations)
}

/// The point at s of each agent's bent line: (1 − s) a + s b + 4 s (1 − s) u.
fn bent_formation(start: &[[f64; 2]], ends: &[[f64; 2]], bend: &[[f64; 2]], s: f64) -> Vec<[f64; 2]> {
    let w = 4.0 * s * (1.0 - s);
    start
        .iter()
        .zip(ends)
        .zip(bend)
        .map(|((a, b), u)| [a[0] + s * (b[0] - a[0]) + w * u[0], a[1] + s * (b[1] - a[1]) + w * u[1]])
        .collect()
}

/// Rounds of the bending descent, and the s samples it checks.
const BEND_ROUNDS: usize = 300;
const BEND_SAMPLES: usize = 64;

/// Offsets u that bend the straight lines apart where they come closer than `target`
/// (the endpoints' spacing): gradient descent on Σ over samples s and close pairs of
/// (target − d)², each offset entering with the weight 4s(1 − s), which vanishes at both
/// ends. The offsets are kept only if the sampled closest distance grows, and each is at
/// most a quarter of `target` (the paths stay near the lines, and so does their length).
/// Grid → circle: separation / endpoints 0.708 → 0.980 with 25 agents and 0.905 →
/// 0.980 with 100, path length +0.3% and +0.04%.
fn bend_apart(start: &[[f64; 2]], ends: &[[f64; 2]], target: f64) -> Vec<[f64; 2]> {
    let n = start.len();
    let zero = vec![[0.0; 2]; n];
    if n < 2 || !(target > 0.0 && target.is_finite()) {
        return zero;
    }
    let samples: Vec<f64> = (1..BEND_SAMPLES).map(|i| i as f64 / BEND_SAMPLES as f64).collect();
    let closest = |u: &[[f64; 2]]| -> f64 {
        samples
            .iter()
            .map(|&s| crate::geometry::closest_pair(&bent_formation(start, ends, u, s)).map_or(f64::INFINITY, |c| c.2))
            .fold(f64::INFINITY, f64::min)
    };
    let before = closest(&zero);
    if before >= target {
        return zero;
    }
    let cap = 0.25 * target;
    // Offsets of at most `cap` per coordinate change a distance by at most 2√2 cap:
    // only pairs this close on the lines can come within `target`.
    let reach = target + 2.0 * std::f64::consts::SQRT_2 * cap;
    let mut candidates: Vec<(f64, usize, usize)> = Vec::new();
    for &s in &samples {
        for_close_pairs(&bent_formation(start, ends, &zero, s), reach, |j, k, _, _| {
            candidates.push((s, j, k))
        });
    }
    let at = |u: &[[f64; 2]], j: usize, s: f64| -> [f64; 2] {
        let w = 4.0 * s * (1.0 - s);
        let (a, b) = (start[j], ends[j]);
        [a[0] + s * (b[0] - a[0]) + w * u[j][0], a[1] + s * (b[1] - a[1]) + w * u[j][1]]
    };
    let mut u = zero.clone();
    let mut grad = vec![[0.0; 2]; n];
    for _ in 0..BEND_ROUNDS {
        grad.iter_mut().for_each(|g| *g = [0.0; 2]);
        let mut any = false;
        for &(s, j, k) in &candidates {
            let (xj, xk) = (at(&u, j, s), at(&u, k, s));
            let diff = [xj[0] - xk[0], xj[1] - xk[1]];
            let d = (diff[0] * diff[0] + diff[1] * diff[1]).sqrt();
            if d >= target {
                continue;
            }
            any = true;
            // d/dx_j of (target − d)² is −2 (target − d) (x_j − x_k)/d.
            let f = 2.0 * (target - d) / d.max(1e-12) * 4.0 * s * (1.0 - s);
            grad[j][0] -= f * diff[0];
            grad[j][1] -= f * diff[1];
            grad[k][0] += f * diff[0];
            grad[k][1] += f * diff[1];
        }
        if !any {
            break;
        }
        let step = 0.05 * 64.0 / BEND_SAMPLES as f64;
        for (u, g) in u.iter_mut().zip(&grad) {
            for c in 0..2 {
                u[c] = (u[c] - step * g[c]).clamp(-cap, cap);
            }
        }
    }
    if closest(&u) > before {
        u
    } else {
        zero
    }
}

/// Calls `f(j, k, d, x_j − x_k)` for every pair closer than `reach` (a grid of cells of
/// that size: O(n) for spaced points).
fn for_close_pairs(x: &[[f64; 2]], reach: f64, mut f: impl FnMut(usize, usize, f64, [f64; 2])) {
    let cell = |p: [f64; 2]| ((p[0] / reach).floor() as i64, (p[1] / reach).floor() as i64);
    let mut cells: std::collections::HashMap<(i64, i64), Vec<usize>> = std::collections::HashMap::new();
    for (j, &p) in x.iter().enumerate() {
        cells.entry(cell(p)).or_default().push(j);
    }
    for (j, &p) in x.iter().enumerate() {
        let (cx, cy) = cell(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                let Some(others) = cells.get(&(cx + dx, cy + dy)) else {
                    continue;
                };
                for &k in others.iter().filter(|&&k| k > j) {
                    let diff = [p[0] - x[k][0], p[1] - x[k][1]];
                    let d = (diff[0] * diff[0] + diff[1] * diff[1]).sqrt();
                    if d < reach {
                        f(j, k, d, diff);
                    }
                }
            }
        }
    }
}

/// Plans a chain through the given formations: the first is the start (agent order),
/// the last the goal set, each a set of the same number of distinct points. Every leg
/// is tracked root by root and the group path is assembled as the agents assemble it.
pub fn plan_chain_through(formations: Vec<Vec<[f64; 2]>>) -> Result<ChainPlan, HomotopyError> {
    let n = formations.first().map_or(0, Vec::len);
    let k = formations.len().saturating_sub(1);
    if k == 0 || k > MAX_LEGS || formations.iter().any(|f| f.len() != n) {
        return Err(HomotopyError::Chain(format!(
            "a chain needs 2 to {} formations of the same size, got {}",
            MAX_LEGS + 1,
            formations.len()
        )));
    }
    // Leg by leg, every root tracked once, by the functions an agent runs on board.
    let mut legs: Vec<ChainLeg> = Vec::with_capacity(k);
    let mut tracks: Vec<Vec<LegTrack>> = Vec::with_capacity(k);
    let mut at: Vec<usize> = (0..n).collect();
    for w in formations.windows(2) {
        let normalisation = Normalisation::of(w[0].iter().chain(&w[1]).copied());
        let data = leg_data(
            &w[0],
            &w[1],
            &ChainLeg {
                normalisation,
                window: [0.0, 0.0],
            },
            true,
        );
        let (mu0, mu1) = mu_window(C64::new(1.0, 0.0), &data.prepared, END_FRACTION);
        // A leg on which nobody moves has no window (none is tracked): any will do.
        let (mu0, mu1) = if mu0.is_finite() && mu1.is_finite() {
            (mu0, mu1)
        } else {
            (-1.0, 1.0)
        };
        let leg = ChainLeg {
            normalisation,
            window: [mu0, mu1],
        };
        // Tracks by point of this leg's first formation (agent j is at point at[j]).
        let mut by_point: Vec<Option<LegTrack>> = (0..n).map(|_| None).collect();
        // Every root, then the first failure in agent order: a parallel collect into
        // Result would report whichever failing root a thread reached first, and the
        // message would change from run to run.
        let computed: Vec<Result<(usize, LegTrack), AgentError>> = at
            .par_iter()
            .map(|&p| leg_root(&data, &leg, p).map(|r| (p, leg_track(r, &leg, SAMPLES_PER_LEG))))
            .collect();
        let computed: Vec<(usize, LegTrack)> = computed
            .into_iter()
            .collect::<Result<_, _>>()
            .map_err(|e| HomotopyError::Chain(e.to_string()))?;
        let mut reached = vec![false; n];
        for (p, t) in computed {
            if std::mem::replace(&mut reached[t.reached], true) {
                return Err(HomotopyError::Chain(format!(
                    "two agents reached point {} of formation {} (leg {})",
                    t.reached,
                    legs.len() + 1,
                    legs.len()
                )));
            }
            by_point[p] = Some(t);
        }
        at = at.iter().map(|&p| by_point[p].as_ref().expect("tracked").reached).collect();
        tracks.push(by_point.into_iter().map(|t| t.unwrap_or_else(LegTrack::unused)).collect());
        legs.push(leg);
    }
    let shared = SharedChain {
        formations,
        legs,
        samples_per_leg: SAMPLES_PER_LEG,
    };
    // Every agent's path from its own tracks, as the agent assembles it on board.
    let paths: Vec<AgentPath> = (0..n)
        .into_par_iter()
        .map(|j| {
            let mut point = j;
            let own: Vec<&LegTrack> = tracks
                .iter()
                .map(|leg| {
                    let t = &leg[point];
                    point = t.reached;
                    t
                })
                .collect();
            assemble(&shared, j, &own)
        })
        .collect();
    let knots = paths[0].knots.clone();
    let count = knots.len();
    let mut positions = vec![[0.0; 2]; count * n];
    let mut derivatives = vec![[0.0; 2]; count * n];
    for (j, p) in paths.iter().enumerate() {
        for i in 0..count {
            positions[i * n + j] = p.positions[i];
            derivatives[i * n + j] = p.derivatives[i];
        }
    }
    let path = HermitePath::try_new(knots, n, positions, derivatives).map_err(|e| HomotopyError::Chain(e.to_string()))?;
    Ok(ChainPlan {
        goal_of: paths.iter().map(|p| p.goal).collect(),
        passes: paths.iter().map(|p| p.newton_iterations).sum(),
        shared,
        path,
    })
}

/// Agent `index`'s path through the chain, from the shared formations and its own start
/// alone: its root tracked through every leg (the planner's per-root tracking, step for
/// step), sampled, and joined at the formations.
pub fn chain_agent_path(shared: &SharedChain, index: usize) -> Result<AgentPath, AgentError> {
    let k = shared.legs.len();
    let m = shared.samples_per_leg.max(1);
    let n = shared.formations.first().map_or(0, Vec::len);
    if index >= n {
        return Err(AgentError::NoSuchAgent { index, count: n });
    }
    if shared.formations.len() != k + 1 || k == 0 || shared.formations.iter().any(|f| f.len() != n) {
        return Err(AgentError::Malformed(format!(
            "a chain of {k} legs needs {} formations of {n} points",
            k + 1
        )));
    }
    let mut point = index;
    let mut tracks = Vec::with_capacity(k);
    for (i, leg) in shared.legs.iter().enumerate() {
        let data = leg_data(&shared.formations[i], &shared.formations[i + 1], leg, false);
        let track = leg_track(leg_root(&data, leg, point)?, leg, m);
        point = track.reached;
        tracks.push(track);
    }
    let tracks: Vec<&LegTrack> = tracks.iter().collect();
    Ok(assemble(shared, index, &tracks))
}

/// An agent's path from its tracks of every leg (the planner's and the agent's own).
fn assemble(shared: &SharedChain, index: usize, tracks: &[&LegTrack]) -> AgentPath {
    let k = shared.legs.len();
    let m = shared.samples_per_leg.max(1);
    let scale = k as f64;
    let times = |v: [f64; 2]| [v[0] * scale, v[1] * scale];
    let mut knots = Vec::with_capacity(k * m + 1);
    let mut positions = Vec::with_capacity(k * m + 1);
    let mut derivatives = Vec::with_capacity(k * m + 1);
    let mut at = index;
    for (i, track) in tracks.iter().enumerate() {
        knots.push(i as f64 / scale);
        positions.push(shared.formations[i][at]);
        // At a formation between two legs: the mean of the arriving and the leaving
        // velocity (the same direction to first order, each the leg's own steady speed).
        let joint = if i == 0 {
            times(track.ends[0])
        } else {
            let (arriving, leaving) = (tracks[i - 1].ends[1], track.ends[0]);
            times([0.5 * (arriving[0] + leaving[0]), 0.5 * (arriving[1] + leaving[1])])
        };
        derivatives.push(joint);
        for q in 1..m {
            knots.push((i as f64 + q as f64 / m as f64) / scale);
            positions.push(track.positions[q - 1]);
            derivatives.push(times(track.tangents[q - 1]));
        }
        at = track.reached;
    }
    knots.push(1.0);
    positions.push(shared.formations[k][at]);
    derivatives.push(times(tracks[k - 1].ends[1]));
    // With one sample per leg the path is the C² spline through the agent's own
    // formation points, clamped to its root's tangents at the ends: no corner at any
    // formation, so the time law need not slow down for one.
    if m == 1 {
        derivatives = clamped_spline_slopes(&positions, derivatives[0], derivatives[k], 1.0 / scale);
    }
    AgentPath {
        knots,
        positions,
        derivatives,
        goal: at,
        newton_iterations: tracks.iter().map(|t| t.passes).sum(),
    }
}

/// The slopes at equally spaced knots (step `h`) of the C² cubic spline through
/// `points` with the end slopes given (a tridiagonal solve, Thomas's algorithm).
pub(crate) fn clamped_spline_slopes(points: &[[f64; 2]], first: [f64; 2], last: [f64; 2], h: f64) -> Vec<[f64; 2]> {
    let k = points.len() - 1;
    let mut slopes = vec![[0.0; 2]; k + 1];
    slopes[0] = first;
    slopes[k] = last;
    if k < 2 {
        return slopes;
    }
    // Interior rows: d_{i−1} + 4 d_i + d_{i+1} = 3 (p_{i+1} − p_{i−1}) / h.
    let mut upper = vec![0.0; k + 1];
    let mut rhs = vec![[0.0; 2]; k + 1];
    for i in 1..k {
        let mut r: [f64; 2] = std::array::from_fn(|c| 3.0 * (points[i + 1][c] - points[i - 1][c]) / h);
        if i == 1 {
            r = std::array::from_fn(|c| r[c] - first[c]);
        }
        if i == k - 1 {
            r = std::array::from_fn(|c| r[c] - last[c]);
        }
        let below = if i == 1 { 0.0 } else { 1.0 };
        let pivot = 4.0 - below * upper[i - 1];
        upper[i] = 1.0 / pivot;
        rhs[i] = std::array::from_fn(|c| (r[c] - below * rhs[i - 1][c]) / pivot);
    }
    slopes[k - 1] = rhs[k - 1];
    for i in (1..k - 1).rev() {
        slopes[i] = std::array::from_fn(|c| rhs[i][c] - upper[i] * slopes[i + 1][c]);
    }
    slopes
}

/// What tracking any root of one leg needs, computed from the two formations (O(n);
/// the planner computes it once per leg, an agent once for itself).
struct LegData {
    a_all: Vec<C64>,
    reduced: Reduced,
    /// The moving points; with every root's residues and gaps for the planner, which
    /// tracks all roots, and without for an agent, which computes its own.
    prepared: Prepared,
}

fn leg_data(from: &[[f64; 2]], to: &[[f64; 2]], leg: &ChainLeg, tables: bool) -> LegData {
    let norm = leg.normalisation;
    let a_all: Vec<C64> = from.iter().map(|&p| norm.to_complex(p)).collect();
    let b_all: Vec<C64> = to.iter().map(|&p| norm.to_complex(p)).collect();
    let reduced = Reduced::new(&a_all, &b_all);
    let prepared = if tables {
        Prepared::new(&reduced)
    } else {
        Prepared::without_tables(&reduced)
    };
    LegData { a_all, reduced, prepared }
}

/// One agent's root on one leg, tracked, in the leg's normalised coordinates.
struct LegRoot {
    /// Index of the point reached in the next formation.
    reached: usize,
    /// The root's own path (`None` for an agent that does not move on this leg).
    path: Option<RootPath>,
    /// dz/ds at s = 0 (−c/γ) and at s = 1 (γ/e), normalised.
    velocities: [C64; 2],
    /// The agent's start point and the point it reaches (normalised).
    start: C64,
    end: C64,
}

/// Tracks the root of the agent at point `me` of the leg's first formation.
fn leg_root(data: &LegData, leg: &ChainLeg, me: usize) -> Result<LegRoot, AgentError> {
    let reduced = &data.reduced;
    if let Some(&(_, goal)) = reduced.fixed.iter().find(|&&(agent, _)| agent == me) {
        return Ok(LegRoot {
            reached: goal,
            path: None,
            velocities: [C64::new(0.0, 0.0); 2],
            start: data.a_all[me],
            end: data.a_all[me],
        });
    }
    let prepared = &data.prepared;
    let (a, b) = (&prepared.a, &prepared.b);
    let own = reduced.moving_agents.iter().position(|&j| j == me).expect("a moving agent");
    let gamma = C64::new(1.0, 0.0);
    let problem = RootProblem {
        a,
        b,
        fixed: &prepared.fixed,
        ends: &prepared.ends,
        gamma,
        window: (leg.window[0], leg.window[1]),
    };
    let residue = prepared.start_residue(own);
    let start = RootStart {
        index: own,
        residue,
        gap: prepared.start_gap(own),
    };
    let goal_gap = |g: usize| prepared.goal_gap(g);
    let goal_residue = |g: usize| prepared.end_residue(g);
    // Only the point reached matters: the agent's trajectory is its spline through the
    // formations ([`SAMPLES_PER_LEG`] is 1).
    let options = RootTrackingOptions {
        trajectory_from_knots: SAMPLES_PER_LEG > 1,
        ..RootTrackingOptions::default()
    };
    let path = track_root(&problem, &start, &goal_gap, &goal_residue, &options, None)
        .map_err(|f| AgentError::NoConvergence { s: super::s_of_mu(f.mu) })?;
    let last = *path.z.last().expect("a path has a knot");
    let (reached, _) = nearest_of(b, last);
    Ok(LegRoot {
        reached: reduced.moving_goals[reached],
        velocities: [-residue.value() / gamma, gamma * prepared.end_residue(reached).value()],
        path: Some(path),
        start: data.a_all[me],
        end: b[reached],
    })
}

/// Grid points in μ over the window on which an agent sums its own arc length.
const ARC_GRID: usize = 256;

/// Agent at point `me` of `from` on the leg to `to`: its root's path (the curve the
/// homotopy draws), traversed at the agent's own uniform rate over the leg. The samples
/// are at equal steps of its own arc length, with dz/du = the unit tangent times the
/// curve's length. (The roots of one leg move at different values of s, one group
/// after another; in the shared s an agent would speed up and slow down once per leg.
/// Retimed along its own curve, each agent moves at a steady speed, and the verifier
/// certifies the retimed paths.)
fn leg_track(root: LegRoot, leg: &ChainLeg, samples: usize) -> LegTrack {
    let norm = leg.normalisation;
    let still = |root: &LegRoot| LegTrack {
        reached: root.reached,
        positions: vec![norm.to_point(root.start); samples - 1],
        tangents: vec![[0.0; 2]; samples - 1],
        ends: [[0.0; 2]; 2],
        passes: 0,
    };
    let Some(path) = &root.path else {
        return still(&root);
    };
    let along_length = |t: C64, length: f64| {
        if t.norm() > 0.0 {
            t / t.norm() * length
        } else {
            C64::new(0.0, 0.0)
        }
    };
    if samples == 1 {
        // No interior samples: the leg's length is its chord (the cubic between the
        // formations has the end tangents' directions and the chord's length).
        let chord = (root.end - root.start).norm();
        return LegTrack {
            reached: root.reached,
            positions: Vec::new(),
            tangents: Vec::new(),
            ends: [
                norm.to_vector(along_length(root.velocities[0], chord)),
                norm.to_vector(along_length(root.velocities[1], chord)),
            ],
            passes: path.passes,
        };
    }
    let (mu0, mu1) = (leg.window[0], leg.window[1]);
    let grid: Vec<f64> = (0..=ARC_GRID).map(|g| mu0 + (mu1 - mu0) * g as f64 / ARC_GRID as f64).collect();
    let (_, ts) = path.sample(&grid);
    let mut arc = vec![0.0; grid.len()];
    for g in 1..grid.len() {
        arc[g] = arc[g - 1] + 0.5 * (ts[g].norm() + ts[g - 1].norm()) * (grid[g] - grid[g - 1]);
    }
    let length = arc[ARC_GRID];
    if !(length > 0.0) {
        return still(&root);
    }
    let mus: Vec<f64> = (1..samples)
        .map(|q| {
            let target = length * q as f64 / samples as f64;
            let g = arc.partition_point(|&x| x < target).clamp(1, ARC_GRID);
            let within = ((target - arc[g - 1]) / (arc[g] - arc[g - 1]).max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
            grid[g - 1] + within * (grid[g] - grid[g - 1])
        })
        .collect();
    let (zs, ts) = path.sample(&mus);
    let along = |t: C64| {
        if t.norm() > 0.0 {
            t / t.norm() * length
        } else {
            C64::new(0.0, 0.0)
        }
    };
    LegTrack {
        reached: root.reached,
        positions: zs.iter().map(|&z| norm.to_point(z)).collect(),
        tangents: ts.iter().map(|&t| norm.to_vector(along(t))).collect(),
        ends: [norm.to_vector(along(root.velocities[0])), norm.to_vector(along(root.velocities[1]))],
        passes: path.passes,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::GroupPath;
    use crate::verify::{verify, Trajectories, VerifyOptions};

    #[test]
    fn the_clamped_spline_reproduces_cubics_and_has_no_corner() {
        // A clamped cubic spline reproduces any cubic exactly: p(σ) = (σ³ − 2σ, 1 + σ − σ²).
        let k = 9;
        let h = 1.0 / k as f64;
        let p = |x: f64| [x * x * x - 2.0 * x, 1.0 + x - x * x];
        let dp = |x: f64| [3.0 * x * x - 2.0, 1.0 - 2.0 * x];
        let points: Vec<[f64; 2]> = (0..=k).map(|i| p(i as f64 * h)).collect();
        let slopes = clamped_spline_slopes(&points, dp(0.0), dp(1.0), h);
        for (i, d) in slopes.iter().enumerate() {
            let want = dp(i as f64 * h);
            assert!(
                (d[0] - want[0]).abs() < 1e-12 && (d[1] - want[1]).abs() < 1e-12,
                "knot {i}: {d:?} vs {want:?}"
            );
        }
        // Any data: the second derivative of the Hermite pieces agrees on both sides of
        // every interior knot (6(p₁ − p₀)/h² − (4d₀ + 2d₁)/h at a piece's start, and
        // −6(p₁ − p₀)/h² + (2d₀ + 4d₁)/h at its end).
        let mut state = 7u64;
        let mut next = move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let points: Vec<[f64; 2]> = (0..=k).map(|_| [next(), next()]).collect();
        let slopes = clamped_spline_slopes(&points, [next(), next()], [next(), next()], h);
        for i in 1..k {
            for c in 0..2 {
                let end = -6.0 * (points[i][c] - points[i - 1][c]) / (h * h) + (2.0 * slopes[i - 1][c] + 4.0 * slopes[i][c]) / h;
                let start = 6.0 * (points[i + 1][c] - points[i][c]) / (h * h) - (4.0 * slopes[i][c] + 2.0 * slopes[i + 1][c]) / h;
                assert!((end - start).abs() < 1e-9 * (1.0 + end.abs()), "knot {i}: {end} vs {start}");
            }
        }
        // Two or three points: the ends are kept.
        assert_eq!(
            clamped_spline_slopes(&points[..2], [1.0, 2.0], [3.0, 4.0], h),
            vec![[1.0, 2.0], [3.0, 4.0]]
        );
    }

    fn grid_to_circle(n: usize) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let side = (n as f64).sqrt().ceil() as usize;
        let start = (0..n).map(|k| [(k % side) as f64, (k / side) as f64]).collect();
        let c = (side as f64 - 1.0) / 2.0;
        let r = side as f64 * 0.8;
        let goal = (0..n)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / n as f64;
                [c + r * t.cos(), c + r * t.sin()]
            })
            .collect();
        (start, goal)
    }

    #[test]
    fn a_chain_keeps_nearly_the_straight_line_separation_and_agents_rebuild_it() {
        let (start, goal) = grid_to_circle(25);
        let chain = plan_chain(&start, &goal, None).expect("a chain");
        let law = crate::timing::TimeLaw::new(crate::timing::LawShape::Smooth, 10.0);
        let report = verify(
            &Trajectories::Planned {
                path: chain.path.clone(),
                law: law.clone(),
            },
            &VerifyOptions {
                goal: Some(goal.clone()),
                ..Default::default()
            },
        );
        assert!(report.passed(), "{report:?}");
        let lines = crate::lines::plan(&start, &goal, 0.0, Assignment::Optimal).unwrap();
        let ends = report.start_separation.unwrap().min(report.end_separation.unwrap());
        let ratio = report.separation.as_ref().unwrap().min / ends;
        let lines_ratio = lines.closest.unwrap().distance / ends;
        // The lines bent apart: more than the straight-line plan keeps.
        assert!(ratio > lines_ratio + 0.2, "chain {ratio} vs lines {lines_ratio}");
        // Every agent rebuilds its own path, bit for bit, and reaches the goal it is given.
        for j in [0, 7, 24] {
            let own = chain_agent_path(&chain.shared, j).unwrap();
            assert_eq!(own.goal, chain.goal_of[j]);
            for s in [0.0, 0.13, 0.5, 0.99, 1.0] {
                let q = chain.path.position(j, s);
                let own_path = HermitePath::try_new(own.knots.clone(), 1, own.positions.clone(), own.derivatives.clone()).unwrap();
                assert_eq!(own_path.position(0, s), q, "agent {j} at σ = {s}");
            }
        }
    }

    /// The closest distance over the bending's samples (a brute-force oracle).
    fn sampled_closest(start: &[[f64; 2]], ends: &[[f64; 2]], bend: &[[f64; 2]]) -> f64 {
        let mut best = f64::INFINITY;
        for i in 1..BEND_SAMPLES {
            let x = bent_formation(start, ends, bend, i as f64 / BEND_SAMPLES as f64);
            for j in 0..x.len() {
                for k in j + 1..x.len() {
                    best = best.min(((x[j][0] - x[k][0]).powi(2) + (x[j][1] - x[k][1]).powi(2)).sqrt());
                }
            }
        }
        best
    }

    #[test]
    fn close_pairs_are_every_pair_within_reach() {
        let x: Vec<[f64; 2]> = (0..60)
            .map(|k| [((k * 37) % 17) as f64 * 0.31, ((k * 11) % 13) as f64 * 0.27 - 2.0])
            .collect();
        let mut found = Vec::new();
        for_close_pairs(&x, 0.5, |j, k, d, _| found.push((j, k, d)));
        let mut want = Vec::new();
        for j in 0..x.len() {
            for k in j + 1..x.len() {
                let d = ((x[j][0] - x[k][0]).powi(2) + (x[j][1] - x[k][1]).powi(2)).sqrt();
                if d < 0.5 {
                    want.push((j, k, d));
                }
            }
        }
        found.sort_by_key(|a| (a.0, a.1));
        assert_eq!(found, want);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig { cases: 24, ..Default::default() })]
        /// Bending never brings the sampled paths closer, keeps the ends, and stays
        /// within a quarter of the target.
        #[test]
        fn bending_never_brings_agents_closer(seed in 0u64..1_000_000, n in 3usize..24) {
            let mut state = seed | 1;
            let mut next = || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 53) as f64 * 6.0
            };
            let start: Vec<[f64; 2]> = (0..n).map(|_| [next(), next()]).collect();
            let goal: Vec<[f64; 2]> = (0..n).map(|_| [next(), next()]).collect();
            let lines = crate::lines::plan(&start, &goal, 0.0, Assignment::Optimal).unwrap();
            let ends: Vec<[f64; 2]> = lines.goal_of.iter().map(|&g| goal[g]).collect();
            let target = lines.capt.spacing;
            let bend = bend_apart(&start, &ends, target);
            let zero = vec![[0.0; 2]; n];
            proptest::prop_assert!(sampled_closest(&start, &ends, &bend) >= sampled_closest(&start, &ends, &zero));
            proptest::prop_assert!(bend.iter().all(|u| u[0].abs() <= 0.25 * target && u[1].abs() <= 0.25 * target));
            proptest::prop_assert_eq!(bent_formation(&start, &ends, &bend, 0.0), start.clone());
            // At s = 1 to rounding (the chain takes the goal points themselves).
            let last = bent_formation(&start, &ends, &bend, 1.0);
            proptest::prop_assert!(last.iter().zip(&ends).all(|(p, q)| (p[0] - q[0]).abs() < 1e-12 && (p[1] - q[1]).abs() < 1e-12));
        }
    }
}
