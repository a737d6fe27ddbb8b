//! Agent-side computation: one agent tracks its own root from the shared plan.
//!
//! The shared plan is γ, the start and goal point sets, the normalisation and the
//! knots in s. Agent k needs nothing else (in particular nothing about the other
//! agents' current positions). For a plan tracked per root it reruns the planner's
//! tracking of its own root, step for step, O(n) per pass; for a plan tracked jointly
//! it predicts along its own Hermite extrapolation and corrects with Newton's method
//! on the product form of H at every shared knot, O(n) per iteration.

use super::kernel::ScaledComplex;
use super::kernel::{robust_inv, Endpoints, Homotopy};
use super::per_root::{track_root, RootProblem, RootStart};
use super::problem::{end_residue, nearest_of, nearest_other_distance, start_residue, Reduced, RootTrackingOptions};
use super::tracked::hermite;
use super::Normalisation;
use num_complex::Complex64 as C64;
use serde::{Deserialize, Serialize};

/// The small plan every agent receives.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SharedPlan {
    /// γ as [re, im].
    pub gamma: [f64; 2],
    /// Normalisation applied before tracking.
    pub normalisation: Normalisation,
    /// Tracking knots in μ = ln(s/(1-s)) at which every agent evaluates its root.
    pub mu_knots: Vec<f64>,
    /// dμ/dσ at each tracking knot (converts dz/dμ into the path's dz/dσ).
    pub speed_factors: Vec<f64>,
    /// Knots of the group path in σ: 0, one per tracking knot, 1.
    pub sigma_knots: Vec<f64>,
    /// Start points, in agent order.
    pub start: Vec<[f64; 2]>,
    /// Goal points.
    pub goal: Vec<[f64; 2]>,
    /// The group's translation when the roots live in the centroid frame
    /// ([`super::Frame::Centroid`]); `None` when they are world positions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub translation: Option<GroupTranslation>,
    /// How the planner tracked the roots, and so how an agent recomputes its own.
    #[serde(default)]
    pub tracking: Tracking,
}

/// How the roots were tracked (see [`SharedPlan::tracking`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Tracking {
    /// All roots together at shared knots: an agent converges its root by Newton's
    /// method at every μ knot.
    #[default]
    Joint,
    /// Each root on its own, at its own knots: an agent reruns the same tracking of its
    /// own root (the same steps, bit for bit) and samples it at the μ knots.
    PerRoot,
}

/// The shared translation of the centroid frame: agent positions are the roots
/// (positions relative to the centroid) plus `from + σ (to - from)`.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GroupTranslation {
    /// Centroid of the start formation.
    pub from: [f64; 2],
    /// Centroid of the goal formation.
    pub to: [f64; 2],
}

impl GroupTranslation {
    /// The translation's constant rate d/dσ.
    pub fn rate(&self) -> [f64; 2] {
        [self.to[0] - self.from[0], self.to[1] - self.from[1]]
    }

    /// The centroid at σ.
    pub fn at(&self, sigma: f64) -> [f64; 2] {
        let r = self.rate();
        [self.from[0] + sigma * r[0], self.from[1] + sigma * r[1]]
    }

    /// Start and goal points relative to their centroids: the roots' ends.
    pub fn relative(&self, start: &[[f64; 2]], goal: &[[f64; 2]]) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let minus = |points: &[[f64; 2]], c: [f64; 2]| -> Vec<[f64; 2]> { points.iter().map(|p| [p[0] - c[0], p[1] - c[1]]).collect() };
        (minus(start, self.from), minus(goal, self.to))
    }

    /// Adds the translation to positions and d/dσ given at `knots`, `agents` entries
    /// per knot. Hermite cubics reproduce the linear translation exactly, so knots and
    /// derivatives suffice.
    pub fn add_to(&self, knots: &[f64], agents: usize, positions: &mut [[f64; 2]], derivatives: &mut [[f64; 2]]) {
        let rate = self.rate();
        for (i, &sigma) in knots.iter().enumerate() {
            let c = self.at(sigma);
            for j in i * agents..(i + 1) * agents {
                let (p, d) = (&mut positions[j], &mut derivatives[j]);
                *p = [p[0] + c[0], p[1] + c[1]];
                *d = [d[0] + rate[0], d[1] + rate[1]];
            }
        }
    }

    /// Moves a path in the centroid frame to world coordinates.
    pub fn apply(&self, path: crate::path::HermitePath<2>) -> crate::path::HermitePath<2> {
        let (knots, n, mut positions, mut derivatives) = path.into_parts();
        self.add_to(&knots, n, &mut positions, &mut derivatives);
        crate::path::HermitePath::try_new(knots, n, positions, derivatives)
            .expect("a translated path keeps its knots, and the centroids are within the coordinates' range")
    }
}

/// One agent's path: positions and d/ds at the shared knots (real coordinates).
#[derive(Clone, Debug, PartialEq)]
pub struct AgentPath {
    /// The knots (copied from the plan).
    pub knots: Vec<f64>,
    /// Position at each knot.
    pub positions: Vec<[f64; 2]>,
    /// d/ds at each knot.
    pub derivatives: Vec<[f64; 2]>,
    /// The goal index reached.
    pub goal: usize,
    /// Newton iterations used in all.
    pub newton_iterations: usize,
}

/// Why an agent could not compute its path.
#[derive(Clone, Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum AgentError {
    /// No such agent.
    #[error("agent index {index} is out of range: the plan has {count} agents (0 to {})", .count.saturating_sub(1))]
    NoSuchAgent {
        /// Requested index.
        index: usize,
        /// Number of agents.
        count: usize,
    },
    /// Newton's method did not converge at a knot.
    #[error("Newton's method did not converge at s = {s:.9e}")]
    NoConvergence {
        /// The knot.
        s: f64,
    },
    /// The plan is malformed.
    #[error("the shared plan is malformed: {0}")]
    Malformed(String),
}

/// Newton correction H/H' and tangent dz/dμ at z, O(n), from the moving points only.
fn newton_and_tangent(a: &[C64], b: &[C64], hom: Homotopy, z: C64) -> (C64, C64) {
    let mut sa = C64::new(0.0, 0.0);
    let mut sb = C64::new(0.0, 0.0);
    let mut q = ScaledComplex::ONE;
    let mut block = C64::new(1.0, 0.0);
    for (k, (&x, &y)) in a.iter().zip(b).enumerate() {
        let ia = robust_inv(z - x);
        let ib = robust_inv(z - y);
        sa += ia;
        sb += ib;
        block *= (z - y) * ia;
        if k % 8 == 7 {
            q = q.mul_c(block);
            block = C64::new(1.0, 0.0);
        }
    }
    let (newton, tangent, _) = hom.combine(sa, sb, q.mul_c(block));
    (newton, tangent)
}

/// Computes agent `index`'s path from the shared plan alone.
pub fn agent_path(plan: &SharedPlan, index: usize) -> Result<AgentPath, AgentError> {
    let n = plan.start.len();
    if index >= n {
        return Err(AgentError::NoSuchAgent { index, count: n });
    }
    let k = plan.mu_knots.len();
    // Two σ knots only when nobody moves (checked for moving agents below).
    let sigma_ok = plan.sigma_knots.len() == k + 2 || plan.sigma_knots.len() == 2;
    if plan.goal.len() != n || k < 1 || plan.speed_factors.len() != k || !sigma_ok {
        return Err(AgentError::Malformed(format!(
            "needs as many goals as starts ({n}), one speed factor per μ knot ({k}) and two more σ knots"
        )));
    }
    let Some(translation) = plan.translation else {
        return agent_path_in_frame(plan, &plan.start, &plan.goal, index);
    };
    // The agent knows its own start; the plan gives both centroids.
    let (start, goal) = translation.relative(&plan.start, &plan.goal);
    let mut path = agent_path_in_frame(plan, &start, &goal, index)?;
    translation.add_to(&path.knots, 1, &mut path.positions, &mut path.derivatives);
    // The ends exactly as given (the sum above can round in the last bit).
    let last = path.positions.len() - 1;
    path.positions[0] = plan.start[index];
    path.positions[last] = plan.goal[path.goal];
    Ok(path)
}

/// [`agent_path`] with the roots at the given points (no translation).
fn agent_path_in_frame(plan: &SharedPlan, start: &[[f64; 2]], goal: &[[f64; 2]], index: usize) -> Result<AgentPath, AgentError> {
    let k = plan.mu_knots.len();
    let norm = plan.normalisation;
    let gamma = C64::new(plan.gamma[0], plan.gamma[1]);
    let a_all: Vec<C64> = start.iter().map(|&p| norm.to_complex(p)).collect();
    let b_all: Vec<C64> = goal.iter().map(|&p| norm.to_complex(p)).collect();
    let reduced = Reduced::new(&a_all, &b_all);
    if let Some(&(_, goal)) = reduced.fixed.iter().find(|&&(agent, _)| agent == index) {
        // Start equals a goal point: the agent never moves.
        let p = start[index];
        let count = plan.sigma_knots.len();
        return Ok(AgentPath {
            knots: plan.sigma_knots.clone(),
            positions: vec![p; count],
            derivatives: vec![[0.0, 0.0]; count],
            goal,
            newton_iterations: 0,
        });
    }
    if plan.sigma_knots.len() != k + 2 {
        return Err(AgentError::Malformed(format!(
            "a moving agent needs two σ knots more than the {k} μ knots, got {}",
            plan.sigma_knots.len()
        )));
    }
    let a = reduced.moving_start();
    let b = reduced.moving_goal();
    let me = reduced.moving_agents.iter().position(|&j| j == index).expect("a moving agent");
    let (zs, ts, iterations) = match plan.tracking {
        Tracking::Joint => newton_at_knots(plan, gamma, &a, &b, me)?,
        Tracking::PerRoot => own_root_at_knots(plan, gamma, &reduced, &a, &b, me)?,
    };
    // The goal point reached: the nearest one at the end of the window.
    let (reached, _) = nearest_of(&b, zs[k - 1]);
    let vector = |i: usize| {
        let v = norm.to_vector(ts[i]);
        [v[0] * plan.speed_factors[i], v[1] * plan.speed_factors[i]]
    };
    let mut positions = vec![start[index]];
    let mut derivatives = vec![vector(0)];
    for (i, &z) in zs.iter().enumerate() {
        positions.push(norm.to_point(z));
        derivatives.push(vector(i));
    }
    positions.push(goal[reduced.moving_goals[reached]]);
    derivatives.push(vector(k - 1));
    Ok(AgentPath {
        knots: plan.sigma_knots.clone(),
        positions,
        derivatives,
        goal: reduced.moving_goals[reached],
        newton_iterations: iterations,
    })
}

/// Agent `me`'s own root tracked exactly as the planner tracked it (per-root plans),
/// sampled at the plan's μ knots: O(n) per step, with its own steps.
fn own_root_at_knots(
    plan: &SharedPlan,
    gamma: C64,
    reduced: &Reduced,
    a: &[C64],
    b: &[C64],
    me: usize,
) -> Result<(Vec<C64>, Vec<C64>, usize), AgentError> {
    let fixed = reduced.fixed_points();
    let ends = Endpoints::new(a, b);
    let k = plan.mu_knots.len();
    let problem = RootProblem {
        a,
        b,
        fixed: &fixed,
        ends: &ends,
        gamma,
        window: (plan.mu_knots[0], plan.mu_knots[k - 1]),
    };
    // The planner's nearest-neighbour distances, by the same function, for the agent's
    // own start and for the goal points it comes to.
    let nearest_other = |points: &[C64], own: usize| nearest_other_distance(points, &fixed, own);
    let start = RootStart {
        index: me,
        residue: start_residue(a, b, me),
        gap: nearest_other(a, me),
    };
    let goal_gap = |g: usize| nearest_other(b, g);
    let goal_residue = |g: usize| end_residue(a, b, g);
    let path = track_root(&problem, &start, &goal_gap, &goal_residue, &RootTrackingOptions::default(), None)
        .map_err(|f| AgentError::NoConvergence { s: super::s_of_mu(f.mu) })?;
    let (zs, ts) = path.sample(&plan.mu_knots);
    Ok((zs, ts, path.passes))
}

/// Agent `me`'s root by Newton's method at every μ knot of a joint plan, predicting
/// along its own Hermite extrapolation.
fn newton_at_knots(plan: &SharedPlan, gamma: C64, a: &[C64], b: &[C64], me: usize) -> Result<(Vec<C64>, Vec<C64>, usize), AgentError> {
    let k = plan.mu_knots.len();
    let mut zs: Vec<C64> = Vec::with_capacity(k);
    let mut ts: Vec<C64> = Vec::with_capacity(k);
    let mut iterations = 0;
    let c = start_residue(a, b, me);
    // First order near the start: z = a - c λ / γ (exactly a while that does not register).
    let first_order = |mu: f64| a[me] - C64::from_polar((c.ln_abs() + mu).exp() / gamma.norm(), c.mantissa.arg() - gamma.arg());
    for i in 0..k {
        let mu = plan.mu_knots[i];
        let at_start = zs.last().is_none_or(|&z| z == a[me]);
        let mut z = if at_start {
            first_order(mu)
        } else if i == 1 {
            zs[0] + ts[0] * (mu - plan.mu_knots[0])
        } else {
            hermite(
                plan.mu_knots[i - 2],
                zs[i - 2],
                ts[i - 2],
                plan.mu_knots[i - 1],
                zs[i - 1],
                ts[i - 1],
                mu,
            )
        };
        let hom = Homotopy::at_mu(gamma, mu);
        let mut tangent = C64::new(0.0, 0.0);
        let mut converged = z == a[me];
        for _ in 0..40 {
            if converged {
                break;
            }
            let (mut dz, mut t) = newton_and_tangent(a, b, hom, z);
            iterations += 1;
            if !dz.re.is_finite() || !dz.im.is_finite() {
                // Exactly on a start or goal point: evaluate a hair away.
                let nudge = C64::from_polar(1e-13 * (1.0 + z.norm()), 0.7);
                let (d2, t2) = newton_and_tangent(a, b, hom, z + nudge);
                dz = d2 - nudge;
                t = t2;
                if !dz.re.is_finite() || !dz.im.is_finite() {
                    break;
                }
            }
            z -= dz;
            tangent = t;
            if dz.norm() <= 1e-12 {
                converged = true;
            }
        }
        if !converged {
            return Err(AgentError::NoConvergence { s: super::s_of_mu(mu) });
        }
        zs.push(z);
        ts.push(tangent);
    }
    Ok((zs, ts, iterations))
}
