//! The problem every tracker shares: the normalised, reduced homotopy (agents that
//! never move set apart), its γ-independent data, the μ window, and the goal
//! assignment at the end of a path.

use super::kernel::{ratio_product, Endpoints, ScaledComplex};
use num_complex::Complex64 as C64;
use rayon::prelude::*;

/// Tuning of the tracker. All lengths are in normalised units (formation radius 1).
#[derive(Clone, Debug)]
pub struct RootTrackingOptions {
    /// Largest step in μ = ln(s / (1 - s)).
    pub max_step: f64,
    /// Largest step in μ of a root tracked on its own under a tube certificate (see
    /// `per_root`): there the step is bounded by the certificate and the
    /// predictor's accuracy, and a root far from every start and goal point moves
    /// through many units of μ in one step.
    pub max_tube_step: f64,
    /// A step below this fails the path (it is at or next to the discriminant variety).
    pub min_step: f64,
    /// Largest predictor error as a fraction of half the nearest-neighbour distance.
    pub predictor_fraction: f64,
    /// Largest predictor error, absolute: bounds how far the cubic Hermite trajectory
    /// between two knots can be from the true root path.
    pub path_tolerance: f64,
    /// Largest move in one step as a fraction of half the nearest-neighbour distance.
    pub move_fraction: f64,
    /// Corrector stops when every Aberth correction is below this.
    pub corrector_tolerance: f64,
    /// The per-root corrector (`per_root`) stops at a Newton correction below
    /// this fraction of the root's scale (its distance to the nearest start or goal
    /// point, at most 1), or a Halley correction below its 2/3 power: the root is then
    /// accurate to about its square, 1e-4 of its scale for 1e-2. The cubic pieces
    /// between knots follow the root path only to 1/8 of the predictor's limit (about
    /// 1e-2 of the scale), so more accuracy at the knots buys nothing; the certificates
    /// charge the whole last correction.
    pub root_corrector_tolerance: f64,
    /// Corrector sweeps allowed per step.
    pub max_corrector_sweeps: usize,
    /// Give up after this many steps (accepted and rejected).
    pub max_steps: usize,
    /// Track each root on its own, at its own steps, with its own isolation certificate,
    /// from this many moving roots up (0: always; `usize::MAX`: never); below, or if any
    /// root fails, all roots are tracked together. Per root, a step costs one O(n) pass
    /// and a few logarithms and exponentials whatever n: for a hundred agents the joint
    /// sweep is cheaper (grid → circle, n = 100: 0.035 s to plan against 0.065 s), from
    /// two hundred up per-root tracking wins (n = 1000: 3 to 4 times faster).
    pub per_root_from: usize,
    /// Whether the agents' trajectories are the cubic pieces between the knots (a γ
    /// path), or only the point each root reaches matters (the legs of a waypoint
    /// chain, whose agents run splines through the formations). In the second case a
    /// per-root step next to a start or goal point that a tube certifies is bounded by
    /// the tube alone, not by how closely a cubic follows the root's exponential
    /// motion there: about half the passes next to the points.
    pub trajectory_from_knots: bool,
    /// Per-root tracking stops, with a failure marked [`TrackFailure::outpaced`], once
    /// one root's path is longer than this (normalised): the sum of the chords between
    /// its accepted knots, which its cubic pieces are at least as long as. `path =
    /// "auto"` sets it where a path with an agent that long cannot win (see
    /// [`super::HomotopyOptions::outpace_length`]).
    pub longest_root: Option<f64>,
}

impl Default for RootTrackingOptions {
    fn default() -> Self {
        RootTrackingOptions {
            max_step: 4.0,
            max_tube_step: 64.0,
            min_step: 1e-9,
            predictor_fraction: 0.2,
            path_tolerance: 2e-2,
            // A move of up to 0.4 of the gap keeps the root a fifth of the way inside its
            // isolating disc (radius half the gap) at both ends of the step. Checked
            // against tracking with eight times smaller moves: the cubic pieces stay
            // within 4% of the half gap of the fine root paths (tracker tests).
            move_fraction: 0.8,
            // Aberth converges cubically: once a correction is this small, the updated
            // root is accurate to about its cube (over the squared gap to its neighbour).
            corrector_tolerance: 1e-6,
            // One Halley pass after most steps (a first correction of up to 5% of the
            // scale): 1e-6 took a second pass after four steps in five (grid → circle,
            // n = 1000: 196 sweeps' worth of passes; 133 for 1e-3, 113 for 1e-2).
            root_corrector_tolerance: 1e-2,
            max_corrector_sweeps: 8,
            max_steps: 200_000,
            per_root_from: 128,
            trajectory_from_knots: true,
            longest_root: None,
        }
    }
}

/// Why tracking stopped short of s = 1.
#[derive(Clone, Debug)]
pub struct TrackFailure {
    /// The text's path parameter s at the last accepted knot.
    pub s: f64,
    /// Normalised position where the two closest roots were at that knot.
    pub z: C64,
    /// Indices (start order) of the two closest agents there.
    pub agents: (usize, usize),
    /// Their distance, normalised.
    pub distance: f64,
    /// What went wrong.
    pub reason: String,
    /// Whether tracking stopped because a root's path grew longer than
    /// [`RootTrackingOptions::longest_root`] (`agents` names that agent twice and
    /// `distance` is the length reached): not a failure of the path.
    pub outpaced: bool,
}

/// Normalised homotopy problem: agents whose start is also a goal point are
/// fixed; the rest are "moving" and are the roots of the reduced homotopy.
#[derive(Clone, Debug)]
pub(crate) struct Reduced {
    /// Start positions in agent order.
    pub start: Vec<C64>,
    /// Goal positions in goal order.
    pub goal: Vec<C64>,
    /// Agent indices of the moving roots, in kernel order.
    pub moving_agents: Vec<usize>,
    /// Goal indices paired with the moving roots (any order: the path decides).
    pub moving_goals: Vec<usize>,
    /// (agent, goal) pairs whose start equals the goal point.
    pub fixed: Vec<(usize, usize)>,
}

impl Reduced {
    pub fn new(start: &[C64], goal: &[C64]) -> Self {
        let mut goal_used = vec![false; goal.len()];
        let mut fixed = Vec::new();
        let mut moving_agents = Vec::new();
        // Exact coincidences only: the input file names the same point twice.
        let mut by_bits: std::collections::HashMap<(u64, u64), usize> = std::collections::HashMap::new();
        for (k, g) in goal.iter().enumerate() {
            by_bits.insert((g.re.to_bits(), g.im.to_bits()), k);
        }
        for (j, a) in start.iter().enumerate() {
            match by_bits.get(&(a.re.to_bits(), a.im.to_bits())) {
                Some(&k) if !goal_used[k] => {
                    goal_used[k] = true;
                    fixed.push((j, k));
                }
                _ => moving_agents.push(j),
            }
        }
        let moving_goals = (0..goal.len()).filter(|&k| !goal_used[k]).collect();
        Reduced {
            start: start.to_vec(),
            goal: goal.to_vec(),
            moving_agents,
            moving_goals,
            fixed,
        }
    }

    pub fn moving_start(&self) -> Vec<C64> {
        self.moving_agents.iter().map(|&j| self.start[j]).collect()
    }

    pub fn moving_goal(&self) -> Vec<C64> {
        self.moving_goals.iter().map(|&k| self.goal[k]).collect()
    }

    pub fn fixed_points(&self) -> Vec<C64> {
        self.fixed.iter().map(|&(j, _)| self.start[j]).collect()
    }
}

/// The γ-independent data of a reduced problem, computed once and shared by every
/// candidate γ (each piece is O(n²)).
pub(crate) struct Prepared {
    /// Moving roots' start points, in kernel order.
    pub(crate) a: Vec<C64>,
    /// Moving roots' goal points.
    pub(crate) b: Vec<C64>,
    /// Fixed roots (start equals a goal point).
    pub(crate) fixed: Vec<C64>,
    /// `a` and `b` as the kernel reads them.
    pub(crate) ends: Endpoints,
    /// Nearest-neighbour distance of each moving root's start point among all start
    /// points (moving and fixed).
    pub(crate) gap_start: Vec<f64>,
    /// The same within the goal points.
    pub(crate) gap_goal: Vec<f64>,
    /// [`start_residue`] of each moving root.
    pub(crate) start_residues: Vec<ScaledComplex>,
    /// [`end_residue`] of each goal point of a moving root.
    pub(crate) end_residues: Vec<ScaledComplex>,
}

impl Prepared {
    /// Number of moving roots.
    pub fn moving(&self) -> usize {
        self.a.len()
    }

    /// Computes everything [`track`] needs of `reduced` that does not depend on γ (the
    /// O(n²) tables on every thread: each entry is an O(n) pass of its own).
    pub fn new(reduced: &Reduced) -> Self {
        let mut prepared = Self::without_tables(reduced);
        let (a, b, fixed) = (&prepared.a, &prepared.b, &prepared.fixed);
        let with_fixed = |points: &[C64]| -> Vec<f64> {
            (0..points.len())
                .into_par_iter()
                .map(|j| nearest_other_distance(points, fixed, j))
                .collect()
        };
        prepared.gap_start = with_fixed(a);
        prepared.gap_goal = with_fixed(b);
        prepared.start_residues = (0..a.len()).into_par_iter().map(|j| start_residue(a, b, j)).collect();
        prepared.end_residues = (0..b.len()).into_par_iter().map(|k| end_residue(a, b, k)).collect();
        prepared
    }

    /// The points alone, with empty tables: for one agent on board, which needs the
    /// figures of the few points it meets ([`Self::start_gap`] and the others compute
    /// them), not all of them.
    pub fn without_tables(reduced: &Reduced) -> Self {
        let a = reduced.moving_start();
        let b = reduced.moving_goal();
        Prepared {
            ends: Endpoints::new(&a, &b),
            gap_start: Vec::new(),
            gap_goal: Vec::new(),
            start_residues: Vec::new(),
            end_residues: Vec::new(),
            a,
            b,
            fixed: reduced.fixed_points(),
        }
    }

    /// `gap_start[j]`, computed if the table is empty.
    pub fn start_gap(&self, j: usize) -> f64 {
        self.gap_start
            .get(j)
            .copied()
            .unwrap_or_else(|| nearest_other_distance(&self.a, &self.fixed, j))
    }

    /// `gap_goal[k]`, computed if the table is empty.
    pub fn goal_gap(&self, k: usize) -> f64 {
        self.gap_goal
            .get(k)
            .copied()
            .unwrap_or_else(|| nearest_other_distance(&self.b, &self.fixed, k))
    }

    /// `start_residues[j]`, computed if the table is empty.
    pub fn start_residue(&self, j: usize) -> ScaledComplex {
        self.start_residues
            .get(j)
            .copied()
            .unwrap_or_else(|| start_residue(&self.a, &self.b, j))
    }

    /// `end_residues[k]`, computed if the table is empty.
    pub fn end_residue(&self, k: usize) -> ScaledComplex {
        self.end_residues
            .get(k)
            .copied()
            .unwrap_or_else(|| end_residue(&self.a, &self.b, k))
    }
}

/// Residue of `P_b/P_a` at a_j: near s = 0, `z_j ≈ a_j - c_j λ / γ` with `c_j = P_b(a_j) / P_a'(a_j)`.
pub(crate) fn start_residue(a: &[C64], b: &[C64], j: usize) -> ScaledComplex {
    ratio_product(a[j], b, a, j)
}

/// Near s = 1, `z ≈ b_k - γ / (λ e_k)` with `e_k = P_b'(b_k) / P_a(b_k)`; returns `1/e_k`.
pub(crate) fn end_residue(a: &[C64], b: &[C64], k: usize) -> ScaledComplex {
    ratio_product(b[k], a, b, k)
}

/// The text's s from μ = ln(s / (1 - s)).
pub fn s_of_mu(mu: f64) -> f64 {
    if mu > 0.0 {
        1.0 / (1.0 + (-mu).exp())
    } else {
        let e = mu.exp();
        e / (1.0 + e)
    }
}

/// Window [μ₀, μ₁] outside which every root is within `fraction` of its nearest-neighbour
/// distance of its start (below μ₀) or goal (above μ₁) point, by the first-order expansions.
pub(crate) fn mu_window(gamma: C64, prepared: &Prepared, fraction: f64) -> (f64, f64) {
    let mut mu0 = f64::INFINITY;
    let mut mu1 = f64::NEG_INFINITY;
    let ln_gamma = gamma.norm().ln();
    for j in 0..prepared.a.len() {
        let c = prepared.start_residues[j].ln_abs() - ln_gamma;
        mu0 = mu0.min((fraction * prepared.gap_start[j]).ln() - c);
        let e_inv = prepared.end_residues[j].ln_abs() + ln_gamma;
        mu1 = mu1.max(e_inv - (fraction * prepared.gap_goal[j]).ln());
    }
    if mu1 <= mu0 {
        let mid = 0.5 * (mu0 + mu1);
        (mid - 1.0, mid + 1.0)
    } else {
        (mu0, mu1)
    }
}

/// Fraction of the nearest-neighbour distance a root may be from its endpoint at the
/// ends of the tracked window (the first-order expansion error is its square).
pub(crate) const END_FRACTION: f64 = 1e-6;

/// The goal point of each agent (start order) from the goal of each moving root.
pub(crate) fn agent_goals(reduced: &Reduced, goal_of_root: &[usize]) -> Vec<usize> {
    let mut goal_of = vec![0; reduced.start.len()];
    for (idx, &agent) in reduced.moving_agents.iter().enumerate() {
        goal_of[agent] = reduced.moving_goals[goal_of_root[idx]];
    }
    for &(agent, goal) in &reduced.fixed {
        goal_of[agent] = goal;
    }
    goal_of
}

/// |z| by a plain square root: hypot's care for overflow costs several times as much
/// and is not needed in normalised coordinates (formation radius 1).
pub(crate) fn abs(z: C64) -> f64 {
    z.norm_sqr().sqrt()
}

/// Which goal point each root ends on: the nearest to its end `ends[j]`, which must be
/// free and within `limit(j, goal)` of it. On failure: the root, its end and the
/// distance to that goal point.
pub(crate) fn assign_goals(
    goals: &[C64],
    ends: impl Iterator<Item = C64>,
    limit: impl Fn(usize, usize) -> f64,
) -> Result<Vec<usize>, (usize, C64, f64)> {
    let mut taken = vec![false; goals.len()];
    ends.enumerate()
        .map(|(j, z)| {
            let (best, distance) = nearest_of(goals, z);
            if taken[best] || !(distance <= limit(j, best)) {
                return Err((j, z, distance));
            }
            taken[best] = true;
            Ok(best)
        })
        .collect()
}

/// The nearest of `points` (non-empty) to z and its distance.
pub(crate) fn nearest_of(points: &[C64], z: C64) -> (usize, f64) {
    // Squared distances: the square root is monotone, so taking it once gives the same.
    let (best, squared) = points
        .iter()
        .enumerate()
        .map(|(k, &p)| (k, (p - z).norm_sqr()))
        .fold((0, f64::INFINITY), |acc, x| if x.1 < acc.1 { x } else { acc });
    (best, squared.sqrt())
}

/// Distance from `points[own]` to the nearest other of `points` and `extra` (1, the
/// normalised formation radius, if there is none). The planner and each agent take
/// their gaps from this one function, so that an agent's steps are the planner's.
pub(crate) fn nearest_other_distance(points: &[C64], extra: &[C64], own: usize) -> f64 {
    let p = points[own];
    // Squared distances, slice by slice (a loop each, which vectorises), and one
    // square root (monotone: the same minimum).
    let nearest2 = |q: &[C64]| q.iter().map(|&q| (q - p).norm_sqr()).fold(f64::INFINITY, f64::min);
    let d = nearest2(&points[..own])
        .min(nearest2(&points[own + 1..]))
        .min(nearest2(extra))
        .sqrt();
    if d.is_finite() {
        d
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn points(n: usize) -> impl Strategy<Value = Vec<C64>> {
        prop::collection::vec((-1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y)| C64::new(x, y)), n)
    }

    proptest! {
        /// The planner's tables and an agent's figures computed one at a time agree to
        /// the bit (an agent's steps are the planner's), and the gaps are the brute-force
        /// nearest distances; some start points double as goal points (fixed agents).
        #[test]
        fn tables_match_the_figures_computed_one_at_a_time(
            (a, b) in (2usize..20).prop_flat_map(|n| (points(n), points(n))),
            shared in 0usize..3,
        ) {
            let mut b = b;
            let shared = shared.min(b.len() - 1);
            b[..shared].copy_from_slice(&a[..shared]);
            let reduced = Reduced::new(&a, &b);
            let (full, light) = (Prepared::new(&reduced), Prepared::without_tables(&reduced));
            prop_assert!(light.gap_start.is_empty() && light.start_residues.is_empty());
            for j in 0..full.moving() {
                prop_assert_eq!(full.start_gap(j).to_bits(), light.start_gap(j).to_bits());
                prop_assert_eq!(full.goal_gap(j).to_bits(), light.goal_gap(j).to_bits());
                let (s, t) = (full.start_residue(j), light.start_residue(j));
                prop_assert!(s.mantissa == t.mantissa && s.exp == t.exp);
                let (s, t) = (full.end_residue(j), light.end_residue(j));
                prop_assert!(s.mantissa == t.mantissa && s.exp == t.exp);
                let brute = full.a.iter().enumerate().filter(|&(k, _)| k != j).map(|(_, &q)| q).chain(full.fixed.iter().copied())
                    .map(|q| (q - full.a[j]).norm())
                    .fold(f64::INFINITY, f64::min);
                let brute = if brute.is_finite() { brute } else { 1.0 };
                prop_assert!((full.start_gap(j) - brute).abs() <= 1e-15 * brute);
                let (k, d) = nearest_of(&full.b, full.a[j]);
                let best = full.b.iter().map(|&q| (q - full.a[j]).norm()).fold(f64::INFINITY, f64::min);
                prop_assert!((d - best).abs() <= 1e-15 * best && (full.b[k] - full.a[j]).norm() <= best * (1.0 + 1e-15));
            }
        }
    }
}
