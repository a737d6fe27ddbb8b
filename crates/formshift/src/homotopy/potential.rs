//! The potential-field path (Sec. III.B.5): the monic polynomial's coefficient vector a
//! moves down U = ½ξ‖a − a_goal‖² + ½η(1/|Δ| − 1/Δ₀)² (the second term only where
//! |Δ| < Δ₀), so it heads for the goal polynomial and is pushed away from the
//! discriminant variety Δ = 0 (two agents at one point).
//!
//! What the text leaves out or prints wrongly, and what this module does instead:
//! - The flow is ȧ = −∇U = −ξ(a − a_goal) + η(1/|Δ| − 1/Δ₀)|Δ|⁻² ∇|Δ| (the text prints
//!   +ξρ, a scalar with the wrong sign, where the vector −ξ(a − a_goal) belongs). Δ is
//!   complex for complex roots: the potential uses |Δ|. a_n = 1 stays fixed (a free
//!   leading coefficient lets it pass through 0 and the agents escape to infinity).
//! - Δ itself under- or overflows for moderate n, and its coefficient formula (the
//!   text's quartic one) has no practical general form. Here log|Δ| = 2 Σ_{i<j}
//!   log|z_i − z_j| and its gradient in coefficient space come from the roots: with
//!   c_k = 2 Σ_{i≠k} 1/(z_k − z_i) and P′(z_k) = Π_{i≠k}(z_k − z_i),
//!   ∂ ln Δ/∂a_j = −Σ_k c_k z_k^j / P′(z_k), and the gradient of the real function
//!   log|Δ| is its conjugate.
//! - The coefficients of a polynomial with many roots are hopelessly ill-conditioned,
//!   so the state integrated is the roots, never the coefficients: a coefficient
//!   velocity ȧ moves root k at ż_k = −Σ_j ȧ_j z_k^j / P′(z_k). The attraction becomes
//!   ż_k = −ξ P_goal(z_k)/P′(z_k) (a ratio of two products of n factors, computed
//!   factor by factor), the repulsion ż_k = F/P′(z_k) Σ_m conj(c_m/P′(z_m))
//!   K_n(z_k z̄_m) with K_n(x) = 1 + x + … + x^{n−1} and F = η(1/|Δ| − 1/Δ₀)/|Δ|.
//!   With only the attraction the roots follow the straight homotopy, at
//!   s = 1 − e^{−ξτ}.
//! - No step size, stopping rule or completion time is given. Here: a Dormand–Prince
//!   5(4) integrator with error control in the pseudo-time τ, stopped when every root
//!   is within [`FlowParameters::tolerance`] of its goal point (the Newton step
//!   |P_goal(z_k)/P′(z_k)|); a flow that stops moving short of the goal is a local
//!   minimum, one that runs out of steps or of τ a stall, and both are errors with
//!   the figures. The physical timing is not τ: the flow's root sets become the
//!   formations of a chain of certified legs ([`super::chain`]), timed like any path.
//! - Δ₀ has no rule. It is given here by a distance, the influence ρ₀: Δ₀ is the
//!   smaller of the start's and the goal's discriminants with their closest pair
//!   brought to ρ₀ apart (ρ₀ below both closest distances: the goal is then the
//!   potential's minimum, and the repulsion acts only where the path is more
//!   collapsed than either end).
//! - η is scaled by Δ₀²: the constant given is η/Δ₀², dimensionless against the
//!   attraction (see [`FlowParameters::eta`]).
//!
//! The attraction moves root k at P_goal(z_k)/P′(z_k), a ratio of products over the
//! whole formation that spreads over e^{O(n)} across it: for more than
//! [`POTENTIAL_MAX_AGENTS`] agents the flow throws some roots far out (grid → circle,
//! 25 agents: to 10⁷ within τ = 10⁻⁴) while others barely move, so it is refused there.

use num_complex::Complex64 as C64;

/// Most agents the potential path plans for (see the module notes).
pub const POTENTIAL_MAX_AGENTS: usize = 16;

/// Most accepted integration steps of one flow (converging flows of up to 16 agents
/// take 100 to 2000; a stiff one, two agents deep in the band, is refused as a stall).
pub const MAX_FLOW_STEPS: usize = 20_000;

/// Constants of the potential.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowParameters {
    /// ξ, the attraction's constant (the flow's rate towards the goal).
    pub xi: f64,
    /// The repulsion's constant, dimensionless. For [`Repulsion::Discriminant`] it is
    /// η/Δ₀² scaled so that 1 makes the repulsive speed at |Δ| = Δ₀/2 and the start's
    /// roots equal the start's attractive speed, whatever the formation's size and n;
    /// for [`Repulsion::Local`] see there.
    pub eta: f64,
    /// What pushes the polynomial away from collisions.
    pub repulsion: Repulsion,
    /// Convergence: every root within this distance of its goal point (the flow's
    /// units).
    pub tolerance: f64,
    /// Largest root move in one step, as a fraction of the closest pair's distance:
    /// the flow's samples then resolve it (and the chain's legs follow them).
    pub step_fraction: f64,
}

/// The repulsive term's measure of nearness to a collision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Repulsion {
    /// The text's: the discriminant |Δ| = Π_{i<j}|z_i − z_j|² against Δ₀ (its
    /// logarithm given). A product over all pairs: one close pair is hidden by the
    /// others growing (grid → circle, 25 agents: |Δ| never fell below Δ₀/1.02 while two
    /// agents came within 0.3% of the formation's size).
    Discriminant {
        /// ln Δ₀.
        log_delta0: f64,
    },
    /// The discriminant's factors of the pairs within the influence ρ₀, each measured
    /// from contact: Δ_ρ = Π_{d_ij < ρ₀} ((d_ij − c)/(ρ₀ − c))², against Δ₀ = 1. Then
    /// Δ_ρ = 1 exactly when every pair is ρ₀ apart or more, Δ_ρ ≤ ((d_min − c)/(ρ₀ −
    /// c))² (the exact link between the discriminant and the closest distance the
    /// text's future work asks for), and the potential is infinite at d_min = c: the
    /// exact flow keeps every pair more than c apart.
    ///
    /// Its gradient is taken in the agents' plane, not in coefficient space: there it
    /// pushes the two close agents apart along the line between them, where the
    /// coefficient metric would spread the push over every root (weights
    /// z_k^j/P′(z_k)). The repulsive velocity of root k is η ξ (ρ₀ − c)² (1/Δ_ρ − 1)/Δ_ρ ∇_{z_k} ln Δ_ρ:
    /// for one pair halfway into the band (Δ_ρ = 1/2) that is 4√2 η ξ (ρ₀ − c), the
    /// attraction's speed at a distance of 4√2 (ρ₀ − c) from the goal.
    Local {
        /// The contact distance c (twice the agent radius).
        contact: f64,
        /// The influence ρ₀ > c.
        influence: f64,
    },
}

impl FlowParameters {
    /// ξ = 1, η = 1, the given repulsion, tolerance 1e-12, steps of at most 1/32 of the
    /// closest distance.
    pub fn new(repulsion: Repulsion) -> Self {
        FlowParameters {
            xi: 1.0,
            eta: 1.0,
            repulsion,
            tolerance: 1e-12,
            step_fraction: 1.0 / 32.0,
        }
    }
}

/// ln Δ₀ for an influence distance ρ₀: the smaller of the start's and the goal's
/// discriminants with the closest pair's factor |z_i − z_j|² replaced by ρ₀². Both
/// ends then lie outside the influence (for ρ₀ below both closest distances) and the
/// repulsion acts only where the path is more collapsed than either end.
pub fn log_delta0_for(start: &[C64], goal: &[C64], influence: f64) -> f64 {
    [start, goal]
        .iter()
        .map(|f| {
            let (log_delta, closest) = log_discriminant(f);
            log_delta + 2.0 * (influence.ln() - closest.ln())
        })
        .fold(f64::INFINITY, f64::min)
}

/// ln|Δ| = 2 Σ_{i<j} ln|z_i − z_j| of a monic polynomial's roots, and the closest
/// distance between two roots.
pub fn log_discriminant(roots: &[C64]) -> (f64, f64) {
    let mut sum = 0.0;
    let mut closest = f64::INFINITY;
    for (i, a) in roots.iter().enumerate() {
        for b in &roots[i + 1..] {
            let d = (a - b).norm();
            sum += 2.0 * d.ln();
            closest = closest.min(d);
        }
    }
    (sum, closest)
}

/// One accepted state of the flow.
#[derive(Clone, Debug)]
pub struct FlowState {
    /// Pseudo-time τ.
    pub tau: f64,
    /// The roots, in the start's order (continuous in τ).
    pub roots: Vec<C64>,
}

/// A converged flow.
#[derive(Clone, Debug)]
pub struct Flow {
    /// Every accepted state, from τ = 0 to convergence.
    pub states: Vec<FlowState>,
    /// Rejected steps (error control).
    pub rejected: usize,
    /// The last state's largest distance to the goal (Newton step).
    pub goal_distance: f64,
    /// The closest two roots came at any accepted state.
    pub closest: f64,
    /// The smallest ln(|Δ|/Δ₀) at any accepted state (negative: the repulsion acted).
    pub least_log_ratio: f64,
    /// Most and least repulsive-to-attractive speed ratio seen (0 where it was off).
    pub peak_repulsion: f64,
}

/// Why a flow gave no path.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FlowFailure {
    /// The flow came to rest away from the goal.
    #[error(
        "the potential flow stopped in a local minimum at τ = {tau:.4}: the farthest agent is {distance:.3e} from its goal point, the closest pair {closest:.3e} apart (|Δ|/Δ₀ = e^{log_ratio:.3})"
    )]
    LocalMinimum {
        /// Pseudo-time.
        tau: f64,
        /// Largest distance to the goal.
        distance: f64,
        /// Closest pair.
        closest: f64,
        /// ln(|Δ|/Δ₀).
        log_ratio: f64,
    },
    /// The flow ran out of steps or of τ before converging.
    #[error(
        "the potential flow stalled at τ = {tau:.4} after {steps} steps: the farthest agent is {distance:.3e} from its goal point, the closest pair {closest:.3e} apart"
    )]
    Stall {
        /// Pseudo-time.
        tau: f64,
        /// Accepted steps.
        steps: usize,
        /// Largest distance to the goal.
        distance: f64,
        /// Closest pair.
        closest: f64,
    },
    /// The start or goal has a double point, or the sets differ in size, or a figure is
    /// not finite.
    #[error("the potential flow cannot start: {0}")]
    Degenerate(String),
}

/// The flow's right-hand side: the roots' velocities and the figures of the state.
struct Velocity {
    dz: Vec<C64>,
    /// max_k |P_goal(z_k)/P′(z_k)|.
    goal_distance: f64,
    closest: f64,
    log_ratio: f64,
    /// max_k |ż_rep| / max_k |ż_att| (0 with no repulsion).
    repulsion_ratio: f64,
}

/// ln of the repulsion's measure over its threshold (ln(|Δ|/Δ₀) or ln Δ_ρ; −∞ at
/// contact), and the conjugate gradient of the measure's logarithm at every root
/// (for the discriminant 2 Σ_{i≠k} 1/(z_k − z_i), holomorphic).
fn nearness(z: &[C64], repulsion: &Repulsion) -> (f64, Vec<C64>) {
    let n = z.len();
    match *repulsion {
        Repulsion::Discriminant { log_delta0 } => {
            let c = (0..n)
                .map(|k| 2.0 * (0..n).filter(|&i| i != k).map(|i| 1.0 / (z[k] - z[i])).sum::<C64>())
                .collect();
            (log_discriminant(z).0 - log_delta0, c)
        }
        Repulsion::Local { contact, influence } => {
            let mut log = 0.0;
            let mut c = vec![C64::new(0.0, 0.0); n];
            for k in 0..n {
                for l in k + 1..n {
                    let w = z[k] - z[l];
                    let d = w.norm();
                    if d >= influence {
                        continue;
                    }
                    if d <= contact {
                        return (f64::NEG_INFINITY, c);
                    }
                    log += 2.0 * ((d - contact) / (influence - contact)).ln();
                    // ∇_{z_k} 2 ln(d − c) = 2 (z_k − z_l)/(d (d − c)); its conjugate.
                    let g = 2.0 * w.conj() / (d * (d - contact));
                    c[k] += g;
                    c[l] -= g;
                }
            }
            (log, c)
        }
    }
}

/// Root velocities of the gradient flow at `z` (module notes), with the repulsion's
/// constant `eta_abs` = η/Δ₀² already scaled to the start.
fn velocity(z: &[C64], goal: &[C64], xi: f64, eta_abs: f64, repulsion: &Repulsion) -> Velocity {
    let n = z.len();
    let mut dz = vec![C64::new(0.0, 0.0); n];
    let mut inv_derivative = vec![C64::new(0.0, 0.0); n];
    let mut goal_distance: f64 = 0.0;
    let mut attraction: f64 = 0.0;
    for k in 0..n {
        // P_goal(z_k)/P′(z_k), factor by factor so that neither product overflows.
        let mut ratio = z[k] - goal[k];
        let mut inv = C64::new(1.0, 0.0);
        for i in (0..n).filter(|&i| i != k) {
            let r = 1.0 / (z[k] - z[i]);
            ratio *= (z[k] - goal[i]) * r;
            inv *= r;
        }
        inv_derivative[k] = inv;
        goal_distance = goal_distance.max(ratio.norm());
        dz[k] = -xi * ratio;
        attraction = attraction.max(dz[k].norm());
    }
    let closest = log_discriminant(z).1;
    let (log_ratio, c) = nearness(z, repulsion);
    let mut repulsion_ratio = 0.0;
    if log_ratio < 0.0 && eta_abs > 0.0 {
        let repulsive = match repulsion {
            // The text's: the gradient in coefficient space, carried to the roots.
            Repulsion::Discriminant { .. } => repulsive_velocity(z, &c, &inv_derivative),
            // In the agents' own plane: the gradient of ln Δ_ρ at root k, conj(c_k).
            Repulsion::Local { .. } => c.iter().map(|c| c.conj()).collect(),
        };
        // F = η(1/|Δ| − 1/Δ₀)/|Δ| = (η/Δ₀²)(1/u − 1)/u. A barrier this steep (∝ d⁻⁵
        // near contact for the local measure) is what outweighs the attraction, whose
        // root speed P_goal(z_k)/P′(z_k) grows as 1/d where two roots meet; ½η (ln u)²
        // was tried and let the straight homotopy's near-collisions through.
        let inv_u = (-log_ratio).exp();
        let factor = eta_abs * (inv_u - 1.0) * inv_u;
        let mut peak: f64 = 0.0;
        for (d, r) in dz.iter_mut().zip(&repulsive) {
            *d += factor * r;
            peak = peak.max((factor * r).norm());
        }
        repulsion_ratio = if attraction > 0.0 { peak / attraction } else { f64::INFINITY };
    }
    Velocity {
        dz,
        goal_distance,
        closest,
        log_ratio,
        repulsion_ratio,
    }
}

/// The roots' velocity under the coefficient velocity ∇_a log of the measure, from
/// the conjugate root gradients `c` (module notes).
fn repulsive_velocity(z: &[C64], c: &[C64], inv_derivative: &[C64]) -> Vec<C64> {
    let n = z.len();
    let weights: Vec<C64> = c.iter().zip(inv_derivative).map(|(c, p)| (c * p).conj()).collect();
    (0..n)
        .map(|k| {
            let sum: C64 = (0..n).map(|m| weights[m] * geometric_sum(z[k] * z[m].conj(), n)).sum();
            inv_derivative[k] * sum
        })
        .collect()
}

/// 1 + x + … + x^{n−1}.
fn geometric_sum(x: C64, n: usize) -> C64 {
    let one = C64::new(1.0, 0.0);
    if (one - x).norm() > 1e-3 {
        (one - x.powu(n as u32)) / (one - x)
    } else {
        (0..n).fold(C64::new(0.0, 0.0), |acc, _| acc * x + one)
    }
}

/// The repulsion's constant η/Δ₀² for a dimensionless `eta` (see
/// [`FlowParameters::eta`]): the start's attractive speed over its unscaled repulsive
/// speed.
fn absolute_eta(start: &[C64], goal: &[C64], parameters: &FlowParameters) -> f64 {
    let off = Repulsion::Discriminant {
        log_delta0: f64::NEG_INFINITY,
    };
    let attraction = velocity(start, goal, parameters.xi, 0.0, &off);
    let peak_attraction = attraction.dz.iter().map(|d| d.norm()).fold(0.0, f64::max);
    let n = start.len();
    let inv: Vec<C64> = (0..n)
        .map(|k| (0..n).filter(|&i| i != k).map(|i| 1.0 / (start[k] - start[i])).product())
        .collect();
    // The discriminant's gradient sets the scale for either measure (a close pair's
    // local term is its discriminant term).
    let (_, c) = nearness(start, &Repulsion::Discriminant { log_delta0: 0.0 });
    let peak_repulsion = repulsive_velocity(start, &c, &inv).iter().map(|d| d.norm()).fold(0.0, f64::max);
    // At u = 1/2 the factor (1/u − 1)/u is 2: `eta` = 1 balances the attraction there.
    if peak_repulsion > 0.0 && peak_attraction > 0.0 {
        parameters.eta * peak_attraction / (2.0 * peak_repulsion)
    } else {
        parameters.eta
    }
}

// Dormand–Prince 5(4) tableau.
const A: [[f64; 6]; 6] = [
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
/// Fifth-order weights minus the embedded fourth-order ones (the error estimate).
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// Relative and absolute error per step (against the flow's unit-size frame).
const RELATIVE_ERROR: f64 = 1e-9;
const ABSOLUTE_ERROR: f64 = 1e-11;

/// The largest τ a flow runs to: the attraction alone converges as e^{−ξτ}, so
/// 1e-12 is reached near ξτ = 28.
const MAX_XI_TAU: f64 = 400.0;

/// Integrates the flow from the roots `start` (agent order) towards the goal set
/// `goal`, paired index by index for the attraction's products (the pairing does not
/// change P_goal).
pub fn flow(start: &[C64], goal: &[C64], parameters: &FlowParameters) -> Result<Flow, FlowFailure> {
    let n = start.len();
    if n != goal.len() || n == 0 {
        return Err(FlowFailure::Degenerate(format!("{n} start and {} goal points", goal.len())));
    }
    let (start_log_delta, start_closest) = log_discriminant(start);
    let (_, goal_closest) = log_discriminant(goal);
    if !(start_closest > 0.0) || !(goal_closest > 0.0) || !start_log_delta.is_finite() && n > 1 {
        return Err(FlowFailure::Degenerate("a formation has two agents at one point".into()));
    }
    let bad = |x: f64| !x.is_finite() || x <= 0.0;
    if bad(parameters.xi)
        || !(parameters.eta >= 0.0)
        || !parameters.eta.is_finite()
        || bad(parameters.tolerance)
        || bad(parameters.step_fraction)
    {
        return Err(FlowFailure::Degenerate(format!("bad constants {parameters:?}")));
    }
    if let Repulsion::Local { contact, influence } = parameters.repulsion {
        if !(contact >= 0.0 && influence > contact && influence.is_finite()) || start_closest <= contact || goal_closest <= contact {
            return Err(FlowFailure::Degenerate(format!(
                "the contact distance {contact} must lie below the influence {influence} and both formations' closest distances ({start_closest}, {goal_closest})"
            )));
        }
    }
    let xi = parameters.xi;
    let eta_abs = match parameters.repulsion {
        Repulsion::Discriminant { .. } => absolute_eta(start, goal, parameters),
        Repulsion::Local { contact, influence } => parameters.eta * xi * (influence - contact).powi(2),
    };
    let rhs = |z: &[C64]| velocity(z, goal, xi, eta_abs, &parameters.repulsion);
    let mut z = start.to_vec();
    let mut tau = 0.0;
    let mut here = rhs(&z);
    let mut states = vec![FlowState { tau, roots: z.clone() }];
    let mut closest = here.closest;
    let mut least_log_ratio = here.log_ratio;
    let mut peak_repulsion: f64 = here.repulsion_ratio;
    let mut rejected = 0;
    let mut h = 0.01 / xi;
    let mut stage = vec![vec![C64::new(0.0, 0.0); n]; 7];
    let mut trial = vec![C64::new(0.0, 0.0); n];
    loop {
        if here.goal_distance <= parameters.tolerance {
            return Ok(Flow {
                states,
                rejected,
                goal_distance: here.goal_distance,
                closest,
                least_log_ratio,
                peak_repulsion,
            });
        }
        let speed = here.dz.iter().map(|d| d.norm()).fold(0.0, f64::max);
        // At rest away from the goal: near the goal (the repulsion off) the speed is
        // ξ times the distance, at a local minimum the forces cancel.
        if !(speed > 1e-6 * xi * here.goal_distance) || !speed.is_finite() {
            return Err(if speed.is_finite() {
                FlowFailure::LocalMinimum {
                    tau,
                    distance: here.goal_distance,
                    closest: here.closest,
                    log_ratio: here.log_ratio,
                }
            } else {
                FlowFailure::Degenerate(format!("the flow's velocity is not finite at τ = {tau:.4}"))
            });
        }
        if states.len() > MAX_FLOW_STEPS || xi * tau > MAX_XI_TAU || !(h > 1e-14 * (1.0 + tau)) {
            return Err(FlowFailure::Stall {
                tau,
                steps: states.len() - 1,
                distance: here.goal_distance,
                closest: here.closest,
            });
        }
        // No root moves more than a fraction of the closest distance in one step.
        // And ξh ≤ 1: near the goal the flow is ż ≈ −ξ(z − goal), and steps at the
        // integrator's stability limit would neither converge nor be rejected.
        h = h.min(parameters.step_fraction * here.closest.min(1.0) / speed).min(1.0 / xi);
        stage[0].clone_from(&here.dz);
        for s in 1..7 {
            for k in 0..n {
                let mut y = z[k];
                for (q, a) in A[s - 1].iter().enumerate().take(s) {
                    y += h * a * stage[q][k];
                }
                trial[k] = y;
            }
            stage[s] = rhs(&trial).dz;
        }
        // trial now holds the fifth-order solution (the last stage is FSAL).
        let mut error: f64 = 0.0;
        for k in 0..n {
            let e: C64 = (0..7).map(|q| E[q] * stage[q][k]).sum::<C64>() * h;
            let scale = ABSOLUTE_ERROR + RELATIVE_ERROR * z[k].norm().max(trial[k].norm());
            error = error.max(e.norm() / scale);
        }
        let finite = trial.iter().all(|t| t.re.is_finite() && t.im.is_finite());
        if !finite || !(error <= 1.0) {
            rejected += 1;
            h *= if finite { (0.9 * error.powf(-0.2)).clamp(0.1, 0.5) } else { 0.1 };
            continue;
        }
        let next = rhs(&trial);
        if next.closest <= 0.0 || !next.closest.is_finite() || next.log_ratio == f64::NEG_INFINITY {
            rejected += 1;
            h *= 0.1;
            continue;
        }
        tau += h;
        z.clone_from(&trial);
        here = next;
        closest = closest.min(here.closest);
        least_log_ratio = least_log_ratio.min(here.log_ratio);
        peak_repulsion = peak_repulsion.max(here.repulsion_ratio);
        states.push(FlowState { tau, roots: z.clone() });
        h *= (0.9 * error.max(1e-10).powf(-0.2)).clamp(0.2, 5.0);
    }
}

/// The coefficients a_0 … a_{n−1} of the monic polynomial with these roots (for
/// pictures and checks at small n; ill-conditioned for large n).
pub fn coefficients(roots: &[C64]) -> Vec<C64> {
    // Π (x − z_k), lowest degree first; the leading 1 is dropped.
    let mut a = vec![C64::new(1.0, 0.0)];
    for &r in roots {
        let mut next = vec![C64::new(0.0, 0.0); a.len() + 1];
        for (j, &c) in a.iter().enumerate() {
            next[j + 1] += c;
            next[j] -= r * c;
        }
        a = next;
    }
    a.pop();
    a
}

/// The user's settings of the potential path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PotentialSettings {
    /// ξ (see [`FlowParameters::xi`]).
    pub xi: f64,
    /// η/Δ₀², dimensionless (see [`FlowParameters::eta`]).
    pub eta: f64,
    /// The influence distance ρ₀ (world units) that sets Δ₀; `None`: chosen from the
    /// radius (see [`plan_potential`]).
    pub influence: Option<f64>,
    /// The agents' radius: the plan is accepted when its certified separation
    /// exceeds twice it.
    pub radius: f64,
    /// The repulsion's measure.
    pub measure: Measure,
}

impl Default for PotentialSettings {
    fn default() -> Self {
        PotentialSettings {
            xi: 1.0,
            eta: 1.0,
            influence: None,
            radius: 0.0,
            measure: Measure::Local,
        }
    }
}

/// Which measure of nearness the potential path's repulsion uses ([`Repulsion`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Measure {
    /// [`Repulsion::Local`] with the contact at twice the radius (the default).
    #[default]
    Local,
    /// [`Repulsion::Discriminant`], the text's.
    Discriminant,
}

/// The potential path's figures.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PotentialReport {
    /// ξ.
    pub xi: f64,
    /// η/Δ₀².
    pub eta: f64,
    /// The influence distance ρ₀ used (world units).
    pub influence: f64,
    /// The repulsion's measure.
    pub measure: Measure,
    /// ln Δ₀ of the discriminant measure, in the flow's frame (centroid-relative and
    /// scaled into the unit disc, or the world's in the fixed frame).
    pub log_delta0: Option<f64>,
    /// Influence distances tried (the automatic choice tries three and keeps the best).
    pub attempts: usize,
    /// The pseudo-time at convergence.
    pub tau: f64,
    /// Accepted and rejected integration steps.
    pub steps: [usize; 2],
    /// The flow's closest pair at any step (world units).
    pub flow_closest: f64,
    /// The smallest ln(|Δ|/Δ₀), or ln Δ_ρ, along the flow (negative: the repulsion
    /// acted).
    pub least_log_ratio: f64,
    /// The largest ratio of repulsive to attractive speed along the flow.
    pub peak_repulsion: f64,
    /// The coefficient curves a_0 … a_{n−1} at the accepted steps (τ, coefficients in
    /// the flow's frame), for n ≤ [`COEFFICIENT_CURVES_MAX_AGENTS`].
    #[serde(skip)]
    pub coefficient_curves: Vec<(f64, Vec<C64>)>,
}

/// Most agents whose coefficient curves a potential plan keeps (they are
/// ill-conditioned beyond, and a picture of more is unreadable).
pub const COEFFICIENT_CURVES_MAX_AGENTS: usize = 12;

/// A potential path as a chain of certified straight legs.
pub struct PotentialChain {
    /// The chain through the flow's formations.
    pub chain: super::ChainPlan,
    /// The flow's figures.
    pub report: PotentialReport,
    /// The certified separation of the chain.
    pub separation: f64,
}

/// Mean of a point set.
fn mean(points: &[[f64; 2]]) -> [f64; 2] {
    let n = points.len().max(1) as f64;
    let s = points.iter().fold([0.0; 2], |a, p| [a[0] + p[0], a[1] + p[1]]);
    [s[0] / n, s[1] / n]
}

/// Plans the potential path: the flow in the group's frame (positions relative to the
/// centroid, scaled into the unit disc: the coefficient metric depends on the frame),
/// its root sets resampled at equal steps of the largest distance travelled into the
/// formations of a chain whose every leg is certified, the centroid carried along at
/// the same fraction. With no influence given, ρ₀ = 2r + f (d − 2r) for f = 1/2, 3/4,
/// 7/8 (d the smaller closest distance of the start and the goal) are all tried and
/// the largest certified separation kept.
///
/// In [`super::Frame::Fixed`] the flow runs in world coordinates as given (the text's
/// example is posed so: its coefficients are the world's).
pub fn plan_potential(
    start: &[[f64; 2]],
    goal: &[[f64; 2]],
    settings: &PotentialSettings,
    frame: super::Frame,
) -> Result<PotentialChain, super::HomotopyError> {
    use super::HomotopyError::Potential as Chain;
    let n = start.len();
    if n > POTENTIAL_MAX_AGENTS {
        return Err(Chain(format!(
            "the potential path plans for at most {POTENTIAL_MAX_AGENTS} agents, got {n} (its attraction moves agent k at P_goal(z_k)/P′(z_k), which spreads exponentially with n across a formation)"
        )));
    }
    let (c_start, c_goal, norm) = match frame {
        super::Frame::Centroid => {
            let (c_start, c_goal) = (mean(start), mean(goal));
            let rel_start = start.iter().map(move |q| [q[0] - c_start[0], q[1] - c_start[1]]);
            let rel_goal = goal.iter().map(move |q| [q[0] - c_goal[0], q[1] - c_goal[1]]);
            (c_start, c_goal, super::Normalisation::of(rel_start.chain(rel_goal)))
        }
        super::Frame::Fixed => (
            [0.0; 2],
            [0.0; 2],
            super::Normalisation {
                center: [0.0; 2],
                scale: 1.0,
            },
        ),
    };
    let relative = |p: &[[f64; 2]], c: [f64; 2]| -> Vec<[f64; 2]> { p.iter().map(|q| [q[0] - c[0], q[1] - c[1]]).collect() };
    let (rel_start, rel_goal) = (relative(start, c_start), relative(goal, c_goal));
    let z_start: Vec<C64> = rel_start.iter().map(|&p| norm.to_complex(p)).collect();
    let z_goal: Vec<C64> = rel_goal.iter().map(|&p| norm.to_complex(p)).collect();
    // The influence stays below both ends' closest distances (then both lie outside it).
    let end_closest = log_discriminant(&z_goal).1.min(log_discriminant(&z_start).1) * norm.scale;
    let contact = 2.0 * settings.radius;
    let influences: Vec<f64> = match settings.influence {
        Some(rho) => vec![rho],
        None if n < 2 => vec![1.0],
        None => [0.5, 0.75, 0.875].iter().map(|f| contact + f * (end_closest - contact)).collect(),
    };
    if n >= 2 && settings.influence.is_none() && !(contact < end_closest) {
        return Err(Chain(format!(
            "no influence distance fits: the contact distance {contact:.6} (twice the radius) is not below the formations' closest distance {end_closest:.6}"
        )));
    }
    if n >= 2 && influences.iter().any(|&rho| !(rho > 0.0 && rho < end_closest)) {
        return Err(Chain(format!(
            "the influence distance must lie between 0 and the formations' closest distance {end_closest:.6} (the goal is then the potential's minimum), got {:.6}",
            influences[0]
        )));
    }
    let mut best: Option<PotentialChain> = None;
    let mut last_failure = None;
    for &rho in &influences {
        let repulsion = match settings.measure {
            _ if n < 2 => Repulsion::Discriminant {
                log_delta0: f64::NEG_INFINITY,
            },
            Measure::Discriminant => Repulsion::Discriminant {
                log_delta0: log_delta0_for(&z_start, &z_goal, rho / norm.scale),
            },
            Measure::Local => Repulsion::Local {
                contact: contact / norm.scale,
                influence: rho / norm.scale,
            },
        };
        let log_delta0 = match repulsion {
            Repulsion::Discriminant { log_delta0 } => Some(log_delta0),
            Repulsion::Local { .. } => None,
        };
        let parameters = FlowParameters {
            xi: settings.xi,
            eta: settings.eta,
            ..FlowParameters::new(repulsion)
        };
        let f = match flow(&z_start, &z_goal, &parameters) {
            Ok(f) => f,
            Err(e) => {
                last_failure = Some(e.to_string());
                continue;
            }
        };
        let formations = resample(&f, start, goal, &norm, c_start, c_goal);
        let chain = match super::chain::plan_chain_through(formations) {
            Ok(c) => c,
            Err(super::HomotopyError::Chain(reason)) => {
                last_failure = Some(reason);
                continue;
            }
            Err(e) => {
                last_failure = Some(e.to_string());
                continue;
            }
        };
        let separation = crate::verify::path_separation(&chain.path).map_or(f64::INFINITY, |s| s.min);
        let report = PotentialReport {
            xi: settings.xi,
            eta: settings.eta,
            influence: rho,
            measure: settings.measure,
            log_delta0,
            attempts: 1,
            tau: f.states.last().map_or(0.0, |s| s.tau),
            steps: [f.states.len() - 1, f.rejected],
            flow_closest: f.closest * norm.scale,
            least_log_ratio: f.least_log_ratio,
            peak_repulsion: f.peak_repulsion,
            coefficient_curves: if n <= COEFFICIENT_CURVES_MAX_AGENTS {
                f.states.iter().map(|s| (s.tau, coefficients(&s.roots))).collect()
            } else {
                Vec::new()
            },
        };
        if best.as_ref().is_none_or(|b| separation > b.separation) {
            best = Some(PotentialChain { chain, report, separation });
        }
    }
    if let Some(b) = best.as_mut() {
        b.report.attempts = influences.len();
    }
    best.ok_or_else(|| Chain(last_failure.unwrap_or_else(|| "no influence distance was tried".into())))
}

/// The flow's root sets at equal steps of the largest distance travelled (the sum
/// over steps of the largest move), in world coordinates, as a chain's formations: the
/// start and the goal set exactly, the number of legs such that no agent moves more
/// than the chain's leg fraction of the flow's closest distance in one leg.
fn resample(
    f: &Flow,
    start: &[[f64; 2]],
    goal: &[[f64; 2]],
    norm: &super::Normalisation,
    c_start: [f64; 2],
    c_goal: [f64; 2],
) -> Vec<Vec<[f64; 2]>> {
    let n = start.len();
    // Σ over steps of the largest root move: no agent moves more than a leg's share.
    let mut travelled = vec![0.0; f.states.len()];
    for i in 1..f.states.len() {
        let (a, b) = (&f.states[i - 1].roots, &f.states[i].roots);
        let mut step: f64 = 0.0;
        for k in 0..n {
            step = step.max((b[k] - a[k]).norm());
        }
        travelled[i] = travelled[i - 1] + step;
    }
    let total = *travelled.last().unwrap_or(&0.0);
    let legs = if total > 0.0 && f.closest > 0.0 {
        ((total / (super::chain::LEG_FRACTION * f.closest)).ceil() as usize).clamp(1, super::MAX_LEGS)
    } else {
        1
    };
    let mut formations = vec![start.to_vec()];
    let mut at = 0;
    for i in 1..legs {
        let target = total * i as f64 / legs as f64;
        while at + 1 < travelled.len() - 1 && travelled[at + 1] < target {
            at += 1;
        }
        let span = travelled[at + 1] - travelled[at];
        let w = if span > 0.0 {
            ((target - travelled[at]) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = target / total;
        let centre = [c_start[0] + q * (c_goal[0] - c_start[0]), c_start[1] + q * (c_goal[1] - c_start[1])];
        formations.push(
            (0..n)
                .map(|k| {
                    let z = f.states[at].roots[k] * (1.0 - w) + f.states[at + 1].roots[k] * w;
                    let p = norm.to_point(z);
                    [p[0] + centre[0], p[1] + centre[1]]
                })
                .collect(),
        );
    }
    formations.push(goal.to_vec());
    formations
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(re: f64, im: f64) -> C64 {
        C64::new(re, im)
    }

    /// Roots of a monic polynomial (lowest coefficient first, leading 1 implied) by
    /// Durand–Kerner, polished: an oracle for the tests.
    fn roots_of(a: &[C64]) -> Vec<C64> {
        let n = a.len();
        let eval = |x: C64| a.iter().rev().fold(C64::new(1.0, 0.0), |acc, &c| acc * x + c);
        let mut z: Vec<C64> = (0..n).map(|k| c(0.4, 0.9).powu(k as u32)).collect();
        for _ in 0..500 {
            for k in 0..n {
                let d: C64 = (0..n).filter(|&i| i != k).map(|i| z[k] - z[i]).product();
                let step = eval(z[k]) / d;
                z[k] -= step;
            }
        }
        z
    }

    fn text_example() -> (Vec<C64>, Vec<C64>) {
        // P_i = x⁴ + 4x³ + x² + x + 2 and P_g = x⁴ + 5x³ + x² + 4 (lowest first).
        let start = roots_of(&[c(2.0, 0.0), c(1.0, 0.0), c(1.0, 0.0), c(4.0, 0.0)]);
        let goal = roots_of(&[c(4.0, 0.0), c(0.0, 0.0), c(1.0, 0.0), c(5.0, 0.0)]);
        (start, goal)
    }

    #[test]
    fn coefficients_expand_the_roots() {
        let a = coefficients(&[c(1.0, 0.0), c(2.0, 0.0), c(0.0, 1.0)]);
        // (x − 1)(x − 2)(x − i) = x³ − (3 + i)x² + (2 + 3i)x − 2i.
        let want = [c(0.0, -2.0), c(2.0, 3.0), c(-3.0, -1.0)];
        for (x, y) in a.iter().zip(&want) {
            assert!((x - y).norm() < 1e-14, "{a:?}");
        }
    }

    /// The quartic's discriminant as the text prints it (Sec. III.B.5.a) with its one
    /// error mended: the text's −4a₀a₂³a₃³ is −4a₀a₂³a₃² (degree 6 like every other
    /// term; as printed the example's Δ is −18887, the roots' product −18503).
    fn quartic_discriminant(a0: f64, a1: f64, a2: f64, a3: f64, a4: f64) -> f64 {
        (a1 * a1 * a2 * a2 * a3 * a3 - 4.0 * a1.powi(3) * a3.powi(3) - 4.0 * a1 * a1 * a2.powi(3) * a4 + 18.0 * a1.powi(3) * a2 * a3 * a4
            - 27.0 * a1.powi(4) * a4 * a4
            + 256.0 * a0.powi(3) * a4.powi(3))
            + a0 * (-4.0 * a2.powi(3) * a3.powi(2) + 18.0 * a1 * a2 * a3.powi(3) + 16.0 * a2.powi(4) * a4
                - 80.0 * a1 * a2 * a2 * a3 * a4
                - 6.0 * a1 * a1 * a3 * a3 * a4
                + 144.0 * a1 * a1 * a2 * a4 * a4)
            + a0 * a0 * (-27.0 * a3.powi(4) + 144.0 * a2 * a3 * a3 * a4 - 128.0 * a2 * a2 * a4 * a4 - 192.0 * a1 * a3 * a4 * a4)
    }

    #[test]
    fn log_discriminant_matches_the_quartic_formula() {
        let (start, goal) = text_example();
        for (roots, a) in [(&start, [2.0, 1.0, 1.0, 4.0]), (&goal, [4.0, 0.0, 1.0, 5.0])] {
            let delta = quartic_discriminant(a[0], a[1], a[2], a[3], 1.0);
            let (log_delta, _) = log_discriminant(roots);
            assert!((log_delta - delta.abs().ln()).abs() < 1e-10, "{log_delta} vs ln {delta}");
        }
        // Random quartics with complex roots: |Δ| from the roots against the formula.
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
        };
        for _ in 0..50 {
            let a: Vec<f64> = (0..4).map(|_| next()).collect();
            let roots = roots_of(&a.iter().map(|&x| c(x, 0.0)).collect::<Vec<_>>());
            let delta = quartic_discriminant(a[0], a[1], a[2], a[3], 1.0);
            let (log_delta, _) = log_discriminant(&roots);
            assert!((log_delta - delta.abs().ln()).abs() < 1e-6, "{a:?}: {log_delta} vs ln |{delta}|");
        }
    }

    /// The root velocities are the coefficient flow's: expanding the moved roots
    /// moves the coefficients by h ȧ, ȧ = −ξ(a − a_goal) + F ∇_a ln|Δ|, with the
    /// gradient by central finite differences of ln|Δ| over the coefficients.
    #[test]
    fn root_velocities_are_the_coefficient_gradient_flow() {
        let (start, goal) = text_example();
        let z: Vec<C64> = start.iter().map(|r| r + c(0.05, -0.03)).collect();
        let (xi, eta_abs) = (0.7, 0.3);
        let log_delta0 = log_discriminant(&z).0 + 0.5;
        let v = velocity(&z, &goal, xi, eta_abs, &Repulsion::Discriminant { log_delta0 });
        let a = coefficients(&z);
        let a_goal = coefficients(&goal);
        let log_abs_delta = |a: &[C64]| log_discriminant(&roots_of(a)).0;
        let u = (log_discriminant(&z).0 - log_delta0).exp();
        let factor = eta_abs * (1.0 / u - 1.0) / u;
        let eps = 1e-6;
        let mut want = Vec::new();
        for j in 0..a.len() {
            let mut grad = c(0.0, 0.0);
            for (dir, unit) in [(0, c(1.0, 0.0)), (1, c(0.0, 1.0))] {
                let (mut up, mut down) = (a.clone(), a.clone());
                up[j] += eps * unit;
                down[j] -= eps * unit;
                let d = (log_abs_delta(&up) - log_abs_delta(&down)) / (2.0 * eps);
                if dir == 0 {
                    grad.re = d;
                } else {
                    grad.im = d;
                }
            }
            want.push(-xi * (a[j] - a_goal[j]) + factor * grad);
        }
        let h = 1e-7;
        let moved: Vec<C64> = z.iter().zip(&v.dz).map(|(z, d)| z + h * d).collect();
        let got: Vec<C64> = coefficients(&moved).iter().zip(&a).map(|(x, y)| (x - y) / h).collect();
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).norm() < 1e-4 * (1.0 + w.norm()), "{got:?} vs {want:?}");
        }
    }

    /// The local measure's root gradients against central differences of ln Δ_ρ.
    #[test]
    fn the_local_measure_gradient_matches_finite_differences() {
        let z = [c(0.0, 0.0), c(0.9, 0.2), c(0.3, 1.1), c(-0.7, 0.6), c(2.5, -1.0)];
        let measure = Repulsion::Local {
            contact: 0.2,
            influence: 1.4,
        };
        let (log, grads) = nearness(&z, &measure);
        assert!(log < 0.0, "pairs lie within the influence");
        let h = 1e-6;
        for k in 0..z.len() {
            for e in [c(1.0, 0.0), c(0.0, 1.0)] {
                let (mut up, mut down) = (z, z);
                up[k] += h * e;
                down[k] -= h * e;
                let numeric = (nearness(&up, &measure).0 - nearness(&down, &measure).0) / (2.0 * h);
                let analytic = (grads[k] * e).re;
                assert!(
                    (numeric - analytic).abs() < 1e-6 * (1.0 + analytic.abs()),
                    "root {k}, {e}: {numeric} vs {analytic}"
                );
            }
        }
        // At contact the measure is −∞; beyond the influence every factor is 1.
        assert_eq!(nearness(&[c(0.0, 0.0), c(0.1, 0.0)], &measure).0, f64::NEG_INFINITY);
        assert_eq!(nearness(&[c(0.0, 0.0), c(2.0, 0.0)], &measure).0, 0.0);
    }

    /// With no repulsion the coefficients follow a_goal + (a_0 − a_goal) e^{−ξτ}.
    #[test]
    fn attraction_alone_is_the_straight_homotopy() {
        let (start, goal) = text_example();
        let mut p = FlowParameters::new(Repulsion::Discriminant {
            log_delta0: f64::NEG_INFINITY,
        });
        p.xi = 0.5;
        let f = flow(&start, &goal, &p).unwrap();
        let (a0, ag) = (coefficients(&start), coefficients(&goal));
        for s in f.states.iter().step_by(7) {
            let e = (-p.xi * s.tau).exp();
            for (j, x) in coefficients(&s.roots).iter().enumerate() {
                let want = ag[j] + (a0[j] - ag[j]) * e;
                assert!((x - want).norm() < 1e-7, "τ = {}: a_{j} = {x} vs {want}", s.tau);
            }
        }
    }

    /// The text's example (Fig. 7): converges to P_g within 1e-9 with no double root
    /// on the way, the repulsion acting.
    #[test]
    fn the_texts_quartic_converges_to_the_goal_polynomial() {
        let (start, goal) = text_example();
        // Δ₀ between the start's |Δ| (e^9.83) and the goal's (e^11.6), as the text
        // may set it: the start lies inside the influence, the goal outside.
        let (start_log, goal_log) = (log_discriminant(&start).0, log_discriminant(&goal).0);
        assert!(start_log < goal_log - 1.0);
        let f = flow(
            &start,
            &goal,
            &FlowParameters::new(Repulsion::Discriminant {
                log_delta0: goal_log - 0.5,
            }),
        )
        .unwrap();
        let last = coefficients(&f.states.last().unwrap().roots);
        let want = [4.0, 0.0, 1.0, 5.0];
        let distance = last.iter().zip(want).map(|(x, w)| (x - w).norm_sqr()).sum::<f64>().sqrt();
        assert!(distance < 1e-9, "‖a − a_goal‖ = {distance:e}");
        assert!(f.least_log_ratio < 0.0, "the repulsion never acted");
        assert!(f.closest > 0.5, "closest pair {}", f.closest);
        // No double root between accepted states either: steps move roots by at most
        // 1/32 of the closest distance, so pairs cannot pass through each other.
        for w in f.states.windows(2) {
            let moved = w[0].roots.iter().zip(&w[1].roots).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
            let (_, closest) = log_discriminant(&w[0].roots);
            assert!(
                moved <= closest / 30.0,
                "a step moved {moved} with the closest pair {closest} apart"
            );
        }
    }

    /// A straight homotopy through a double root (±1 → ±i meets at 0 for γ = 1) is
    /// bent away by the repulsion, or refused as a local minimum: never a collision.
    #[test]
    fn the_repulsion_bends_the_straight_path_or_refuses() {
        let start = [c(-1.0, 0.0), c(1.0, 0.0)];
        let goal = [c(0.0, -1.0), c(0.0, 1.0)];
        let p = FlowParameters::new(Repulsion::Discriminant {
            log_delta0: log_delta0_for(&start, &goal, 1.0),
        });
        match flow(&start, &goal, &p) {
            Ok(f) => assert!(f.closest > 0.1, "closest {}", f.closest),
            Err(FlowFailure::LocalMinimum { closest, distance, .. }) => {
                assert!(closest > 0.1 && distance > 0.1, "{closest} {distance}")
            }
            Err(e) => panic!("{e}"),
        }
    }

    #[test]
    fn degenerate_inputs_are_refused() {
        let p = FlowParameters::new(Repulsion::Discriminant { log_delta0: 0.0 });
        assert!(matches!(flow(&[c(0.0, 0.0)], &[], &p), Err(FlowFailure::Degenerate(_))));
        let double = [c(0.0, 0.0), c(0.0, 0.0)];
        assert!(matches!(
            flow(&double, &[c(1.0, 0.0), c(2.0, 0.0)], &p),
            Err(FlowFailure::Degenerate(_))
        ));
        let mut bad = p;
        bad.xi = f64::NAN;
        assert!(matches!(
            flow(&[c(0.0, 0.0)], &[c(1.0, 0.0)], &bad),
            Err(FlowFailure::Degenerate(_))
        ));
    }
}
