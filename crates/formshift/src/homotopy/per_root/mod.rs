//! Tracking each root on its own, at its own steps, with an isolation certificate
//! per root.
//!
//! Root j of `γ P_a + λ P_b` (λ = e^μ) is a zero of `φ(z) = Log(κ P_b(z)/P_a(z))`
//! modulo 2πi, with κ = -λ/γ. A corrector iteration on φ (Halley's) costs one O(n) pass
//! over the start and goal points and needs no other root, so each root takes the steps
//! its own path needs: in a large group most roots move in a short stretch of μ, and a
//! few close approaches no longer set the step of everyone (for 1000 agents going from
//! a grid to a circle, 8 times fewer root evaluations than tracking all roots together;
//! 45 times for random points going to a grid).
//!
//! Each knot carries an isolating radius ρ: the disc of radius ρ about the root holds
//! exactly one root of the homotopy (Rouché's theorem, from Taylor bounds that the
//! same pass gives) and no agent that never moves. The predictor error may be at most
//! a fifth of ρ. A step is certified in one of two ways:
//! - by a tube ([`Tube`]): a thin rectangle along the root's path that holds exactly
//!   one root for every μ of the step, so the root found at its end is the
//!   continuation of the one at its start. A root's neighbours lie across its path, so
//!   away from the start and goal points a tube lets it move many times its gap in one
//!   step (grid → circle, n = 1000: 100 root steps per agent instead of 381); next to
//!   a point the tube is built in ln(ζ - p);
//! - next to a start or goal point, where the tube is short, as in the joint tracker
//!   with ρ in place of half the nearest-neighbour distance: the root moves at most
//!   0.8 ρ, so it stays inside the isolating discs at both ends of the step.
//!
//! The path between two knots is the cubic through their positions and tangents; the
//! predictor is the quintic that also matches d²z/dμ² at both knots, and a step is
//! refused if the two differ by more than an eighth of the predictor's error limit at
//! the step's midpoint.
//!
//! A root's steps depend on nothing but its own start, γ and the two formations:
//! agent k recomputes exactly the same path on board ([`super::agent_path`]).

mod isolation;

use super::kernel::{Endpoints, ScaledComplex};
use super::problem::{
    abs, agent_goals, assign_goals, mu_window, s_of_mu, Prepared, Reduced, RootTrackingOptions, TrackFailure, END_FRACTION,
};
use super::tracked::{hermite, knot_separation, quintic, EndExpansion, RootPath, TrackStats, Tracked, TrackedRoots};
#[cfg(test)]
use isolation::pair_kappa;
pub(crate) use isolation::{isolating_radius, local, EndPoint, Local, Tube, SAFETY};
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use std::f64::consts::{PI, TAU};
use std::sync::atomic::{AtomicBool, Ordering};

/// Why one root could not be tracked.
#[derive(Clone, Debug)]
pub(crate) struct RootFailure {
    /// μ at the last accepted knot.
    pub mu: f64,
    /// The root there.
    pub z: C64,
    /// What went wrong.
    pub reason: String,
    /// The length of the root's chords, if they passed
    /// [`RootTrackingOptions::longest_root`].
    pub outpaced: Option<f64>,
}

/// What tracking one root needs: the homotopy's data, shared by all roots.
pub(crate) struct RootProblem<'a> {
    /// Moving roots' start points.
    pub a: &'a [C64],
    /// Moving roots' goal points.
    pub b: &'a [C64],
    /// Agents that never move (start equals a goal point).
    pub fixed: &'a [C64],
    /// `a` and `b` as the pass reads them.
    pub ends: &'a Endpoints,
    /// γ.
    pub gamma: C64,
    /// The tracked window in μ.
    pub window: (f64, f64),
}

/// What tracking root j needs of its own.
pub(crate) struct RootStart {
    /// Index in `a`.
    pub index: usize,
    /// Residue of `P_b/P_a` at a_j (the first-order start `z = a_j - c_j λ/γ`).
    pub residue: ScaledComplex,
    /// Nearest-neighbour distance of a_j among the start and fixed points.
    pub gap: f64,
}

/// The root is tracked from where its first-order start offset reaches this fraction
/// of its start point's nearest-neighbour distance (before, the first-order path is
/// exact to this fraction of the offset), until its first-order end offset falls
/// below the same fraction of its goal point's (after, the end expansion takes over).
const ENDS_FRACTION: f64 = 1e-5;

/// The cubic piece of a step may be this fraction of the predictor's error limit from
/// the quintic through the same knots (values, tangents and d²z/dμ²) at its midpoint.
const INTERPOLATION_FRACTION: f64 = 0.125;

/// Largest step in μ while a start or goal point dominates the root's neighbourhood:
/// the root then moves as e^{±μ} about the point, and a cubic over a step of 1 follows
/// an exponential to 0.7% of the distance to the point (h⁴ e^h / 384).
const DOMINATED_MAX_STEP: f64 = 1.0;

/// Tracks root `start.index` over the window. `goal_gap(k)` is the nearest-neighbour
/// distance of goal point k among the goal and fixed points, and `goal_residue(k)`
/// its [`super::problem::end_residue`] (both asked for only on arrival). Tracking
/// stops early once `abort` is set.
///
/// One function on purpose, like the joint tracker: the step loop's state is shared
/// by the predictor, the corrector and the certificate, and the argument that a step
/// is certified reads top to bottom. [`super::agent_path`] calls this same function,
/// so an agent's steps are the planner's.
#[allow(
    clippy::too_many_lines,
    reason = "one root's predictor–corrector loop: the step, its certificate (tube or isolating discs) and the retry state are shared by every branch, and an agent reruns it bit for bit; split, its many mutable locals would pass between functions"
)]
pub(crate) fn track_root(
    problem: &RootProblem,
    start: &RootStart,
    goal_gap: &dyn Fn(usize) -> f64,
    goal_residue: &dyn Fn(usize) -> ScaledComplex,
    options: &RootTrackingOptions,
    abort: Option<&AtomicBool>,
) -> Result<RootPath, RootFailure> {
    let gamma = problem.gamma;
    let (mu_start, mu_end) = problem.window;
    let ln_gamma = gamma.norm().ln();
    let arg_kappa = PI - gamma.arg();
    let a_j = problem.a[start.index];
    let offset_ln = start.residue.ln_abs() - ln_gamma;
    let offset_arg = start.residue.mantissa.arg() - gamma.arg() + PI;
    let mut path = RootPath::new(a_j, offset_ln, C64::from_polar(1.0, offset_arg));
    // The nearest and the second-nearest start or goal point at the last pass: the
    // next pass's hint is the one of them nearer its z. A wrong hint costs the pass
    // again, and on a waypoint leg every root passes from its start point to its goal
    // point, the nearest two for most of the way.
    let hint = std::cell::Cell::new((EndPoint::Start(start.index), EndPoint::Start(start.index)));
    let point = |p: EndPoint| match p {
        EndPoint::Start(k) => problem.a[k],
        EndPoint::Goal(k) => problem.b[k],
    };
    let eval = |mu: f64, z: C64, passes: &mut usize| -> Option<(Local, C64)> {
        *passes += 1;
        let (nearest, second) = hint.get();
        let guess = if (z - point(second)).norm_sqr() < (z - point(nearest)).norm_sqr() {
            second
        } else {
            nearest
        }
        .code();
        let found = match local(problem.ends, mu - ln_gamma, arg_kappa, z, guess) {
            Some(l) => Some((l, C64::new(0.0, 0.0))),
            None => {
                // Exactly on a start or goal point: evaluate a hair away.
                let nudge = C64::from_polar(1e-13 * (1.0 + z.norm()), 0.7);
                local(problem.ends, mu - ln_gamma, arg_kappa, z + nudge, guess).map(|l| (l, nudge))
            }
        };
        if let Some((l, _)) = &found {
            hint.set((l.nearest, l.second));
        }
        found
    };
    let fixed_cap = |z: C64| {
        SAFETY
            * problem
                .fixed
                .iter()
                .map(|&f| (f - z).norm_sqr())
                .fold(f64::INFINITY, f64::min)
                .sqrt()
    };
    // Newton's method at μ from z; the last pass's data certify the result.
    let correct = |mu: f64, mut z: C64, passes: &mut usize, first_limit: f64| -> Result<Knot, Refusal> {
        let mut first_correction = 0.0;
        for iteration in 0..options.max_corrector_sweeps {
            let (l, nudge) = eval(mu, z, passes).ok_or(Refusal::Corrector)?;
            let (correction, cubic) = l.correction();
            let delta = correction - nudge;
            let size = abs(delta);
            if !size.is_finite() {
                return Err(Refusal::Corrector);
            }
            if iteration == 0 {
                if size > first_limit {
                    return Err(Refusal::Predictor(size / first_limit));
                }
                first_correction = size;
            }
            // Relative to the nearest start or goal point's distance (next to it the
            // root's own scale is that distance), down to what z can resolve. After a
            // Newton step of relative size x the error is about x², after Halley's
            // about x³: the same accuracy takes x^{3/2} and x.
            let scale = l.d1.min(1.0);
            let tolerance = if cubic {
                options.root_corrector_tolerance.powf(2.0 / 3.0)
            } else {
                options.root_corrector_tolerance
            };
            if size <= (tolerance * scale).max(1e-15 * (1.0 + abs(z))) {
                // The tangent -1/φ' moved to the corrected point to first order.
                let t = -l.g1.inv() - delta * l.g2 / (l.g1 * l.g1);
                let cap = fixed_cap(z);
                return Ok(Knot {
                    z: z - delta,
                    t,
                    bend: -l.g2 / (l.g1 * l.g1 * l.g1),
                    radius: isolating_radius(&l, cap) - size,
                    pass: l,
                    centre: z + nudge,
                    cap,
                    error: size,
                    first_correction,
                    anchor: (l.d1 < 0.5 * l.d2).then_some(l.nearest),
                    d1: l.d1,
                });
            }
            z -= delta;
        }
        Err(Refusal::Corrector)
    };

    // The first knot: where the first-order offset starts to matter, or the window's start.
    let wake = (ENDS_FRACTION * start.gap).ln() - offset_ln;
    let mu0 = wake.clamp(mu_start, mu_end);
    let z0 = a_j + C64::from_polar((offset_ln + mu0).exp(), offset_arg);
    let first = correct(mu0, z0, &mut path.passes, f64::INFINITY).map_err(|_| RootFailure {
        mu: mu0,
        z: z0,
        reason: "the root next to its start point did not converge".into(),
        outpaced: None,
    })?;
    if !(first.radius > 0.0) {
        return Err(RootFailure {
            mu: mu0,
            z: first.z,
            reason: "no isolating disc next to the start point".into(),
            outpaced: None,
        });
    }
    path.push(mu0, first.z, first.t, first.radius);
    // The chords so far, from the start point, for `longest_root`.
    let mut chords = (first.z - a_j).norm();
    let mut anchors = [None, first.anchor];
    // A tube is used where it reaches further than the discs would let the root move
    // (0.8 ρ, to first order 0.8 ρ |φ'| in μ).
    let disc_reach = |radius: f64, speed: f64| options.move_fraction * radius * speed;
    // The tube must hold the knot's own root (within its error) at the step's start.
    // Only whether the tube reaches the discs' reach (which decides between them) and
    // the next step matters, not how much further it goes.
    let tube_from = |knot: &Knot, next_step: f64| {
        let wanted = disc_reach(knot.radius, abs(knot.pass.g1));
        let enough = next_step.max(wanted);
        // Where only the point reached matters, a start and a goal point next to each
        // other (a root's own two on a waypoint leg) give the tube in their coordinate.
        let pair = match (knot.pass.nearest, knot.pass.second) {
            _ if options.trajectory_from_knots => None,
            (EndPoint::Start(j), EndPoint::Goal(k)) | (EndPoint::Goal(k), EndPoint::Start(j)) => Some((problem.a[j], problem.b[k])),
            _ => None,
        };
        Tube::of(&knot.pass, knot.centre, point(knot.pass.nearest), pair, knot.cap, wanted, enough)
            .filter(|t| t.holds(knot.z, 0.0, knot.error))
    };
    let mut h = options.max_step.min(0.25);
    let mut tube = tube_from(&first, h);
    // Where only the point reached matters, the first step is the first tube's reach
    // (the root sits on its start point's exponential, which the predictor in
    // ln(z - p) follows exactly).
    if let Some(c) = tube.filter(|c| !options.trajectory_from_knots && (c.about_point() || c.pair().is_some())) {
        h = h.max(c.reach.min(options.max_tube_step));
    }
    let mut bends = [C64::new(0.0, 0.0), first.bend];

    let mut mu = mu0;
    let mut steps = 0;
    while mu < mu_end {
        let last = path.knots.len() - 1;
        let (z, t, radius) = (path.z[last], path.t[last], path.radius[last]);
        let fail = |reason: String| RootFailure {
            mu,
            z,
            reason,
            outpaced: None,
        };
        if abort.is_some_and(|a| a.load(Ordering::Relaxed)) {
            return Err(fail("stopped: another root failed".into()));
        }
        if steps >= options.max_steps {
            return Err(fail(format!("no progress after {} steps", options.max_steps)));
        }
        if h < options.min_step {
            return Err(fail(format!(
                "step size fell below {:e}: the root's isolating disc shrank to {radius:.3e} (another agent is next to it)",
                options.min_step
            )));
        }
        steps += 1;
        // The tube certifies the step where it reaches further than the discs allow
        // (a move of 0.8 ρ, to first order 0.8 ρ |φ'| in μ, and at most
        // DOMINATED_MAX_STEP next to a point); elsewhere, next to a start or goal
        // point, the discs at both ends of the step do.
        // Where only the point reached matters, next to a point a tube is taken
        // whenever it reaches forward (the discs there hold the step to
        // DOMINATED_MAX_STEP and are often refused).
        let step_tube = tube.filter(|c| {
            let disc_reach = disc_reach(radius, c.speed);
            c.reach
                >= match anchors[1] {
                    Some(_) if !options.trajectory_from_knots => 0.0,
                    Some(_) => disc_reach.min(DOMINATED_MAX_STEP),
                    None => disc_reach,
                }
        });
        match step_tube {
            // About a point the cubic pieces follow the exponential motion only over
            // short steps; where they are not the trajectory, the tube alone bounds it.
            Some(c) if c.about_point() && !options.trajectory_from_knots => h = h.min(c.reach),
            Some(c) if c.about_point() => h = h.min(c.reach).min(DOMINATED_MAX_STEP),
            Some(c) => h = h.min(c.reach),
            None if anchors[1].is_some() => h = h.min(DOMINATED_MAX_STEP),
            None => {}
        }
        let mu_new = if mu + h >= mu_end - 1e-9 {
            mu_end
        } else {
            // Rounded so that the step is no longer than h (a tube's reach may set h).
            let ahead = mu + h;
            if ahead - mu > h {
                next_below(ahead)
            } else {
                ahead
            }
        };
        let step = mu_new - mu;
        let predicted = match anchors {
            _ if last == 0 => z + t * step + bends[1] * (0.5 * step * step),
            // A step in the tube about a start and a goal point: cubic in
            // ln((z - b)/(z - a)), exact for the two points' own motion.
            _ if step_tube.and_then(|c| c.pair()).is_some() => {
                let (pa, pb) = step_tube.and_then(|c| c.pair()).expect("a pair");
                let xi = |z: C64| ((z - pb) / (z - pa)).ln();
                let dxi = |z: C64, t: C64| t * (pb - pa) / ((z - pa) * (z - pb));
                let (w0, w1) = (xi(path.z[last - 1]), xi(z));
                let w0 = w0 + C64::new(0.0, TAU * ((w1.im - w0.im) / TAU).round());
                let u = hermite(
                    path.knots[last - 1],
                    w0,
                    dxi(path.z[last - 1], path.t[last - 1]),
                    mu,
                    w1,
                    dxi(z, t),
                    mu_new,
                )
                .exp();
                (pb - pa * u) / (1.0 - u)
            }
            // Both knots next to the same point: cubic in ln(z - p), exact for the
            // exponential motion there.
            [Some(p0), Some(p1)] if p0 == p1 => {
                let p = point(p1);
                let (w0, w1) = ((path.z[last - 1] - p).ln(), (z - p).ln());
                // The same branch at both knots.
                let w0 = w0 + C64::new(0.0, TAU * ((w1.im - w0.im) / TAU).round());
                let dw0 = path.t[last - 1] / (path.z[last - 1] - p);
                let dw1 = t / (z - p);
                p + hermite(path.knots[last - 1], w0, dw0, mu, w1, dw1, mu_new).exp()
            }
            _ => quintic(
                path.knots[last - 1],
                path.z[last - 1],
                path.t[last - 1],
                bends[0],
                mu,
                z,
                t,
                bends[1],
                mu_new,
            ),
        };
        match step_tube {
            Some(c) => {
                if !c.holds(predicted, step, 0.0) {
                    path.rejected_move += 1;
                    h *= 0.5;
                    continue;
                }
            }
            None => {
                let predicted_move = abs(predicted - z) / (options.move_fraction * radius);
                if !(predicted_move <= 1.0) {
                    path.rejected_move += 1;
                    h *= (0.8 / predicted_move).clamp(0.1, 0.8);
                    continue;
                }
            }
        }
        let first_limit = (options.predictor_fraction * radius).min(options.path_tolerance);
        let knot = match correct(mu_new, predicted, &mut path.passes, first_limit) {
            Ok(done) => done,
            Err(Refusal::Predictor(ratio)) => {
                path.rejected_predictor += 1;
                h *= (0.8 / ratio.powf(0.25)).clamp(0.1, 0.5);
                continue;
            }
            Err(Refusal::Corrector) => {
                path.rejected_corrector += 1;
                h *= 0.5;
                continue;
            }
        };
        // The path between the knots is the cubic: it must follow the quintic (which
        // also matches d²z/dμ², and is far closer to the root path) at the midpoint.
        // (A tube certifies where the root goes whatever the path between.)
        let mid = 0.5 * (mu + mu_new);
        let cubic_mid = hermite(mu, z, t, mu_new, knot.z, knot.t, mid);
        let quintic_mid = quintic(mu, z, t, bends[1], mu_new, knot.z, knot.t, knot.bend, mid);
        let path_matters = options.trajectory_from_knots || step_tube.is_none();
        if path_matters && !(abs(cubic_mid - quintic_mid) <= INTERPOLATION_FRACTION * first_limit) {
            path.rejected_predictor += 1;
            h *= 0.5;
            continue;
        }
        let moved = abs(knot.z - z);
        let move_ratio = moved / (options.move_fraction * radius.min(knot.radius));
        let certified = knot.radius > 0.0
            && match step_tube {
                Some(c) => c.holds(knot.z, step, knot.error),
                None => move_ratio <= 1.0,
            };
        if !certified {
            path.rejected_isolation += 1;
            h *= if step_tube.is_none() && move_ratio.is_finite() && move_ratio > 1.0 {
                (0.8 / move_ratio).clamp(0.1, 0.8)
            } else {
                0.5
            };
            continue;
        }
        path.accepted += 1;
        if step_tube.is_some() {
            path.tube_steps += 1;
        } else {
            path.worst_disc_ratio = path.worst_disc_ratio.max(move_ratio);
        }
        chords += (knot.z - z).norm();
        if let Some(limit) = options.longest_root.filter(|&limit| chords > limit) {
            return Err(RootFailure {
                mu,
                z,
                reason: format!("the path is longer than {limit:.6} (normalised) at s = {:.6}", s_of_mu(mu_new)),
                outpaced: Some(chords),
            });
        }
        path.push(mu_new, knot.z, knot.t, knot.radius);
        anchors = [anchors[1], knot.anchor];
        bends = [bends[1], knot.bend];
        mu = mu_new;
        // Next to a goal point, where the end expansion is exact enough: the rest of
        // the path is that expansion.
        if let Some(EndPoint::Goal(k)) = knot.anchor {
            if knot.d1 <= ENDS_FRACTION * goal_gap(k) {
                let r = goal_residue(k);
                path.end = Some(EndExpansion {
                    goal: problem.b[k],
                    ln: ln_gamma + r.ln_abs(),
                    dir: C64::from_polar(1.0, gamma.arg() + r.mantissa.arg() + PI),
                });
                break;
            }
        }
        // Predictor errors grow as h⁴ (cubic extrapolation), moves as h.
        let predictor_ratio = knot.first_correction / first_limit;
        let predictor_growth = if predictor_ratio > 0.0 {
            (0.7 / predictor_ratio).powf(0.25)
        } else {
            2.0
        };
        h = if step_tube.is_some() {
            // The next knot's tube bounds the next step; where the cubic pieces are
            // not the trajectory, the predictor's accuracy alone may grow it faster.
            let most = if options.trajectory_from_knots { 2.0 } else { 4.0 };
            (h * predictor_growth.clamp(0.5, most)).min(options.max_tube_step)
        } else {
            let move_growth = if move_ratio > 0.0 { 0.7 / move_ratio } else { 2.0 };
            (h * predictor_growth.min(move_growth).clamp(0.5, 2.0)).min(options.max_step)
        };
        tube = tube_from(&knot, h);
    }
    Ok(path)
}

/// The largest f64 below a finite `x` (`f64::next_down`, which needs Rust 1.86).
fn next_below(x: f64) -> f64 {
    if x > 0.0 {
        f64::from_bits(x.to_bits() - 1)
    } else if x < 0.0 {
        f64::from_bits(x.to_bits() + 1)
    } else {
        -f64::from_bits(1)
    }
}

/// An accepted knot and what the step control needs of it.
struct Knot {
    z: C64,
    t: C64,
    /// d²z/dμ² = -φ''/φ'³ (at the last iterate).
    bend: C64,
    radius: f64,
    /// The last pass, at `centre`: the tube for a step from here is built from it once
    /// the knot is accepted.
    pass: Local,
    centre: C64,
    /// The distance a certificate must keep from agents that never move.
    cap: f64,
    /// The last correction: a bound on the distance of z from the root.
    error: f64,
    /// The first correction (the predictor's error).
    first_correction: f64,
    /// The start or goal point that dominates the neighbourhood (nearer than half
    /// the second-nearest), if one does.
    anchor: Option<EndPoint>,
    /// Distance to the nearest start or goal point.
    d1: f64,
}

/// Why the corrector refused a step.
enum Refusal {
    /// The first correction exceeded its limit by this ratio.
    Predictor(f64),
    /// No convergence.
    Corrector,
}

/// Tracks every moving root on its own (in parallel) and samples all of them at shared
/// knots: the shared knots are chosen so that no piece between two of them spans more
/// than two of any root's own pieces (each root's cubic pieces are then reproduced
/// closely by the shared ones, and exactly at the shared knots).
pub(crate) fn track(reduced: &Reduced, prepared: &Prepared, gamma: C64, options: &RootTrackingOptions) -> Result<Tracked, TrackFailure> {
    let m = prepared.a.len();
    let window = mu_window(gamma, prepared, END_FRACTION);
    let problem = RootProblem {
        a: &prepared.a,
        b: &prepared.b,
        fixed: &prepared.fixed,
        ends: &prepared.ends,
        gamma,
        window,
    };
    let goal_gap = |k: usize| prepared.gap_goal[k];
    let goal_residue = |k: usize| prepared.end_residues[k];
    // One root's failure fails the whole: the others stop at their next step. A root
    // that outpaces the limit is reported as such whichever root's failure comes back.
    let abort = AtomicBool::new(false);
    let outpaced = std::sync::Mutex::new(None::<(usize, RootFailure)>);
    let results: Result<Vec<RootPath>, (usize, RootFailure)> = (0..m)
        .into_par_iter()
        .with_min_len(4)
        .map(|j| {
            let start = RootStart {
                index: j,
                residue: prepared.start_residues[j],
                gap: prepared.gap_start[j],
            };
            track_root(&problem, &start, &goal_gap, &goal_residue, options, Some(&abort)).map_err(|f| {
                abort.store(true, Ordering::Relaxed);
                if f.outpaced.is_some() {
                    let mut first = outpaced.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
                    if first.is_none() {
                        *first = Some((j, f.clone()));
                    }
                }
                (j, f)
            })
        })
        .collect();
    let paths = results.map_err(|(j, f)| {
        if let Some((j, f)) = outpaced.lock().unwrap_or_else(|poisoned| poisoned.into_inner()).take() {
            return TrackFailure {
                s: s_of_mu(f.mu),
                z: f.z,
                agents: (reduced.moving_agents[j], reduced.moving_agents[j]),
                distance: f.outpaced.unwrap_or(f64::INFINITY),
                reason: f.reason,
                outpaced: true,
            };
        }
        let (other, distance) = nearest_other_point(prepared, f.z, j);
        TrackFailure {
            s: s_of_mu(f.mu),
            z: f.z,
            agents: (
                reduced.moving_agents[j],
                other.map_or(reduced.moving_agents[j], |o| agent_of(reduced, o)),
            ),
            distance,
            reason: f.reason,
            outpaced: false,
        }
    })?;
    let goal_of_root = assign_goals(
        &prepared.b,
        paths.iter().map(|p| *p.z.last().expect("a path has a knot")),
        |_, g| 0.25 * prepared.gap_goal[g],
    )
    .map_err(|(j, z, distance)| TrackFailure {
        s: s_of_mu(window.1),
        z,
        agents: (reduced.moving_agents[j], reduced.moving_agents[j]),
        distance,
        reason: format!("an agent did not end next to a free goal point (distance {distance:.3e})"),
        outpaced: false,
    })?;
    let knots = shared_knots(&paths, window);
    let knot_separation = knot_separation(&paths, &knots, &prepared.fixed);
    let goal_of = agent_goals(reduced, &goal_of_root);
    // Each root's own length, in parallel, summed in order.
    let lengths: Vec<f64> = paths
        .par_iter()
        .zip(&goal_of_root)
        .map(|(path, &g)| path.length(prepared.b[g]))
        .collect();
    let length = Some(lengths.iter().sum());
    let mut stats = TrackStats {
        per_root: true,
        ..TrackStats::default()
    };
    for p in &paths {
        stats.accepted += p.accepted;
        stats.rejected_predictor += p.rejected_predictor;
        stats.rejected_corrector += p.rejected_corrector;
        stats.rejected_isolation += p.rejected_isolation + p.rejected_move;
        stats.root_evaluations += p.passes;
        stats.tube_steps += p.tube_steps;
        stats.worst_disc_ratio = stats.worst_disc_ratio.max(p.worst_disc_ratio);
    }
    stats.rejected = stats.rejected_predictor + stats.rejected_corrector + stats.rejected_isolation;
    stats.sweeps = stats.root_evaluations.div_ceil(m.max(1));
    Ok(Tracked {
        knots,
        roots: TrackedRoots::PerRoot(paths),
        goal_of,
        knot_separation,
        length,
        stats,
    })
}

/// The agent index of kernel entry `idx` (moving roots, then fixed ones).
fn agent_of(reduced: &Reduced, idx: usize) -> usize {
    let m = reduced.moving_agents.len();
    if idx < m {
        reduced.moving_agents[idx]
    } else {
        reduced.fixed[idx - m].0
    }
}

/// For a failure report: the kernel entry (start point of another moving root, or a
/// fixed agent) nearest to z, other than root j's, and its distance.
fn nearest_other_point(prepared: &Prepared, z: C64, j: usize) -> (Option<usize>, f64) {
    prepared
        .a
        .iter()
        .chain(&prepared.fixed)
        .enumerate()
        .filter(|&(k, _)| k != j)
        .map(|(k, &p)| (Some(k), (p - z).norm()))
        .fold((None, f64::INFINITY), |acc, x| if x.1 < acc.1 { x } else { acc })
}

/// Shared knots over `window`: every root's own knots in order, thinned so that a
/// shared piece holds at most one own knot of each root inside it.
fn shared_knots(paths: &[RootPath], window: (f64, f64)) -> Vec<f64> {
    let mut own: Vec<(f64, u32)> = paths
        .iter()
        .enumerate()
        .flat_map(|(j, p)| p.knots.iter().map(move |&mu| (mu, j as u32)))
        .filter(|&(mu, _)| mu > window.0 && mu < window.1)
        .collect();
    own.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut inside = vec![0u8; paths.len()];
    let mut touched: Vec<u32> = Vec::new();
    let mut knots = vec![window.0];
    for &(mu, j) in &own {
        if mu <= *knots.last().expect("a first knot") {
            continue;
        }
        let count = &mut inside[j as usize];
        *count += 1;
        if *count == 1 {
            touched.push(j);
        }
        if *count >= 2 {
            knots.push(mu);
            for &k in &touched {
                inside[k as usize] = 0;
            }
            touched.clear();
        }
    }
    if *knots.last().expect("a first knot") < window.1 {
        knots.push(window.1);
    }
    knots
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Roots of γ P_a + λ P_b by the Aberth–Ehrlich iteration on the product form (a
    /// brute-force oracle: slow, plain, independent of the tracker); panics if it does
    /// not converge.
    fn all_roots(a: &[C64], b: &[C64], gamma: C64, lambda: f64) -> Vec<C64> {
        let n = a.len();
        // h'/h of h = γ P_a + λ P_b, by products and sums over the points.
        let newton = |z: C64| -> C64 {
            let pa: C64 = a.iter().map(|&x| z - x).product();
            let pb: C64 = b.iter().map(|&x| z - x).product();
            let sa: C64 = a.iter().map(|&x| (z - x).inv()).sum();
            let sb: C64 = b.iter().map(|&x| (z - x).inv()).sum();
            let (ha, hb) = (gamma * pa, pb * lambda);
            (ha + hb) / (ha * sa + hb * sb)
        };
        // Start on a circle about all roots: when γ + λ is small one root is far out,
        // near (γ Σa + λ Σb)/(γ + λ).
        let far = (gamma * a.iter().sum::<C64>() + b.iter().sum::<C64>() * lambda) / (gamma + lambda);
        let radius = 1.3 + far.norm();
        let mut z: Vec<C64> = (0..n).map(|k| C64::from_polar(radius, 0.4 + TAU * k as f64 / n as f64)).collect();
        let mut worst: f64 = f64::INFINITY;
        for _ in 0..1000 {
            worst = 0.0;
            for i in 0..n {
                let repulsion: C64 = (0..n).filter(|&k| k != i).map(|k| (z[i] - z[k]).inv()).sum();
                let ratio = newton(z[i]);
                let step = ratio / (1.0 - ratio * repulsion);
                if step.re.is_finite() && step.im.is_finite() {
                    z[i] -= step;
                    worst = worst.max(step.norm() / (1.0 + z[i].norm()));
                }
            }
            if worst < 1e-15 {
                return z;
            }
        }
        // Round-off can keep the last corrections of clustered roots just above 1e-15.
        assert!(
            worst < 1e-12,
            "the Aberth iteration did not converge (γ = {gamma}, λ = {lambda:e}, last correction {worst:e})"
        );
        z
    }

    /// The first μ offset τ (of `samples + 1` equally spaced over the tube's reach) at
    /// which the tube does not hold exactly one root of γ P_a + e^{μ+τ} P_b (all roots by
    /// the independent solver), with the count there; `None` if it holds one at all.
    fn tube_miscount(tube: &Tube, a: &[C64], b: &[C64], gamma: C64, mu: f64, samples: usize) -> Option<(f64, usize)> {
        (0..=samples).map(|k| tube.reach * k as f64 / samples as f64).find_map(|tau| {
            let inside = all_roots(a, b, gamma, (mu + tau).exp())
                .into_iter()
                .filter(|&r| tube.holds(r, tube.reach, 0.0))
                .count();
            (inside != 1).then_some((tau, inside))
        })
    }

    /// Start and goal points (2 to 8 of each), γ's angle, μ, which root, and a shift of
    /// the certificate's centre off it.
    #[allow(clippy::type_complexity)]
    fn certificate_case() -> impl Strategy<Value = ((Vec<C64>, Vec<C64>), f64, f64, usize, (f64, f64))> {
        (
            (2usize..9).prop_flat_map(|n| (points(n), points(n))),
            -3.0..3.0f64,
            -6.0..6.0f64,
            0usize..9,
            (-1.0..1.0f64, -1.0..1.0f64),
        )
    }

    fn points(n: usize) -> impl Strategy<Value = Vec<C64>> {
        prop::collection::vec((-1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y)| C64::new(x, y)), n)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        /// Every certified disc holds exactly one root of the homotopy (all roots found
        /// by an independent solver), at points next to a root, next to a start point
        /// and next to a goal point.
        #[test]
        fn certified_discs_hold_exactly_one_root(
            ((a, b), angle, mu, pick, shift) in certificate_case(),
        ) {
            let gamma = C64::from_polar(1.0, angle);
            let lambda = mu.exp();
            let roots = all_roots(&a, &b, gamma, lambda);
            let ends = Endpoints::new(&a, &b);
            let ln_kappa = mu - gamma.norm().ln();
            let arg_kappa = PI - gamma.arg();
            // A point near a root (as the tracker's iterates are).
            let centre = roots[pick % roots.len()] + C64::new(shift.0, shift.1) * 1e-3;
            let Some(l) = local(&ends, ln_kappa, arg_kappa, centre, pick % (2 * a.len())) else { return Ok(()) };
            let radius = isolating_radius(&l, f64::INFINITY);
            if radius > 0.0 {
                let inside = roots.iter().filter(|&&r| (r - centre).norm() < radius).count();
                let boundary = roots.iter().any(|&r| ((r - centre).norm() - radius).abs() < 1e-9);
                prop_assert!(boundary || inside == 1, "radius {radius:.3e} about {centre} holds {inside} roots");
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        /// Every certified tube holds exactly one root of the homotopy at every μ of its
        /// reach (all roots found by an independent solver at 9 values of μ along it),
        /// and at its start that root is the one the tube was built about. So does a tube
        /// not searched beyond a shorter reach (with the widest margin that reaches it).
        #[test]
        fn certified_tubes_hold_exactly_one_root_along_the_step(
            ((a, b), angle, mu, pick, shift) in certificate_case(),
            fraction in 0.05..1.0f64,
        ) {
            let gamma = C64::from_polar(1.0, angle);
            let roots = all_roots(&a, &b, gamma, mu.exp());
            let ends = Endpoints::new(&a, &b);
            let root = roots[pick % roots.len()];
            let centre = root + C64::new(shift.0, shift.1) * 1e-6;
            let Some(l) = local(&ends, mu - gamma.norm().ln(), PI - gamma.arg(), centre, pick % (2 * a.len())) else { return Ok(()) };
            let nearest = match l.nearest {
                EndPoint::Start(k) => a[k],
                EndPoint::Goal(k) => b[k],
            };
            let Some(full) = Tube::of(&l, centre, nearest, None, f64::INFINITY, f64::INFINITY, f64::INFINITY) else { return Ok(()) };
            let enough = fraction * full.reach;
            let short = Tube::of(&l, centre, nearest, None, f64::INFINITY, enough, enough).expect("a shorter tube exists");
            prop_assert_eq!(short.reach, enough, "searched up to the reach wanted");
            for tube in [full, short] {
                prop_assert!(tube.holds(root, tube.reach, 0.0), "the tube misses its own root");
                let miscount = tube_miscount(&tube, &a, &b, gamma, mu, 8);
                prop_assert!(miscount.is_none(), "(τ, roots) {:?} of reach {}", miscount, tube.reach);
            }
        }
    }

    /// The tube about the root's own start point when the root has just left it (μ
    /// from -14 to -9): `None` if the root is not on its own point's exponential there.
    fn tube_next_to_start(a: &[C64], b: &[C64], angle: f64, mu: f64, pick: usize) -> Option<(Tube, C64)> {
        let gamma = C64::from_polar(1.0, angle);
        let j = pick % a.len();
        let root = all_roots(a, b, gamma, mu.exp())
            .into_iter()
            .min_by(|x, y| (x - a[j]).norm().total_cmp(&(y - a[j]).norm()))
            .expect("a root");
        let l = local(&Endpoints::new(a, b), mu - gamma.norm().ln(), PI - gamma.arg(), root, 2 * j)?;
        if l.nearest != EndPoint::Start(j) || !(l.d1 < 1e-3 * l.d2) {
            return None;
        }
        Tube::of(&l, root, a[j], None, f64::INFINITY, f64::INFINITY, f64::INFINITY).map(|t| (t, root))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Next to its start point a root moves as e^μ away from it, and the tube in
        /// ln(ζ - p) is long and narrow: its reach may pass π (its bounding disc then
        /// winds round p; W itself is narrow across the path, which keeps ξ ↦ ζ one to
        /// one). It still holds exactly one root at every μ of its reach (all roots by
        /// the independent solver at 17 values of μ).
        #[test]
        fn tubes_next_to_a_point_hold_one_root_however_long(
            (a, b) in (3usize..8).prop_flat_map(|n| (points(n), points(n))),
            angle in -3.0..3.0f64,
            mu in -14.0..-9.0f64,
            pick in 0usize..8,
        ) {
            let gamma = C64::from_polar(1.0, angle);
            let Some((tube, root)) = tube_next_to_start(&a, &b, angle, mu, pick) else { return Ok(()) };
            prop_assert!(tube.holds(root, tube.reach, 0.0), "the tube misses its own root");
            let miscount = tube_miscount(&tube, &a, &b, gamma, mu, 16);
            prop_assert!(miscount.is_none(), "(τ, roots) {:?} of reach {}", miscount, tube.reach);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// A tube in ln((ζ - b)/(ζ - a)) about a start and a goal point that are the
        /// nearest two (every start point with its goal a short move away, as on a
        /// waypoint leg) holds exactly one root at every μ of its reach (up to 12; all roots by the
        /// independent solver at 17 values of μ), and the root it was built about at
        /// the start; so does one not searched beyond half its reach, and the tube
        /// chosen among it and the others, which reaches at least as far as each.
        #[test]
        fn pair_tubes_hold_exactly_one_root_along_the_step(
            a in (3usize..8).prop_flat_map(points),
            moves in prop::collection::vec((-0.2..0.2f64, -0.2..0.2f64), 8),
            angle in -3.0..3.0f64,
            mu in -6.0..6.0f64,
            pick in 0usize..8,
            shift in (-1.0..1.0f64, -1.0..1.0f64),
        ) {
            let b: Vec<C64> = a.iter().zip(&moves).map(|(&p, &(x, y))| p + C64::new(x, y)).collect();
            let gamma = C64::from_polar(1.0, angle);
            let roots = all_roots(&a, &b, gamma, mu.exp());
            let root = roots[pick % a.len()];
            let centre = root + C64::new(shift.0, shift.1) * 1e-6;
            let Some(l) = local(&Endpoints::new(&a, &b), mu - gamma.norm().ln(), PI - gamma.arg(), centre, 0) else { return Ok(()) };
            let (start, goal) = match (l.nearest, l.second) {
                (EndPoint::Start(j), EndPoint::Goal(k)) | (EndPoint::Goal(k), EndPoint::Start(j)) => (a[j], b[k]),
                _ => return Ok(()),
            };
            // Up to 12 in μ (a leg's window is about ±12): further on the roots sit
            // closer to the goal points than the oracle resolves.
            let Some(full) = Tube::about_pair(&l, centre, start, goal, f64::INFINITY, 12.0, 0.0) else { return Ok(()) };
            let half = Tube::about_pair(&l, centre, start, goal, f64::INFINITY, 0.5 * full.reach, 0.0).expect("a shorter tube");
            // The choice with the pair: the pair's tube first, then the others only where
            // they could pass it; the longest of the three, to within the bisection's
            // last interval (at most 12/2⁷: each search bisects up to its own `enough`).
            let nearest = match l.nearest {
                EndPoint::Start(k) => a[k],
                EndPoint::Goal(k) => b[k],
            };
            let chosen = Tube::of(&l, centre, nearest, Some((start, goal)), f64::INFINITY, f64::INFINITY, 12.0).expect("the pair's tube at least");
            let alone = Tube::of(&l, centre, nearest, None, f64::INFINITY, f64::INFINITY, 12.0).map_or(0.0, |t| t.reach);
            prop_assert!(chosen.reach >= full.reach, "chosen {} against the pair's {}", chosen.reach, full.reach);
            prop_assert!(chosen.reach >= alone - 12.0 / 128.0, "chosen {} against {} without the pair", chosen.reach, alone);
            for tube in [full, half, chosen] {
                prop_assert!(tube.holds(root, tube.reach, 0.0), "the tube misses its own root");
                let miscount = tube_miscount(&tube, &a, &b, gamma, mu, 16);
                prop_assert!(miscount.is_none(), "(τ, roots) {:?} of reach {}", miscount, tube.reach);
            }
        }
    }

    /// A waypoint leg's root between its start point and its goal point, with the
    /// other points far: the tube about the pair reaches further than the one about the
    /// nearest point alone, by several times.
    #[test]
    fn pair_tubes_reach_further_than_point_tubes_between_the_two_points() {
        let a: Vec<C64> = (0..6).map(|k| C64::from_polar(0.8, TAU * k as f64 / 6.0)).collect();
        let b: Vec<C64> = a.iter().map(|&p| p + C64::new(0.02, 0.01)).collect();
        let roots = all_roots(&a, &b, C64::new(1.0, 0.0), 1.0);
        for (j, &root) in roots.iter().enumerate() {
            let l = local(&Endpoints::new(&a, &b), 0.0, PI, root, 2 * j).expect("off the points");
            let k = match l.nearest {
                EndPoint::Start(k) | EndPoint::Goal(k) => k,
            };
            let pair = Tube::about_pair(&l, root, a[k], b[k], f64::INFINITY, f64::INFINITY, 0.0).expect("a pair tube");
            let nearest = if matches!(l.nearest, EndPoint::Start(_)) { a[k] } else { b[k] };
            let single = Tube::of(&l, root, nearest, None, f64::INFINITY, f64::INFINITY, f64::INFINITY).map_or(0.0, |t| t.reach);
            assert!(pair.reach > 3.0 * single, "root {j}: pair {} against {single}", pair.reach);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        /// The bounds of the pair coordinate's map ζ(ξ) = (b - a e^ξ)/(1 - e^ξ) on the
        /// strip: |ζ_ξ| and |ζ_ξξ| at most Lκ and |ζ_ξξξ| at most Lκ(1 + 2κ), with κ
        /// from [`pair_kappa`] for ranges of Re ξ and |Im ξ - π| that hold the point;
        /// the derivatives by central finite differences of the closed form.
        #[test]
        fn pair_coordinate_derivatives_are_within_their_bounds(
            a in (-1.0..1.0f64, -1.0..1.0f64),
            move_by in (-0.5..0.5f64, -0.5..0.5f64),
            x in -4.0..4.0f64,
            (width, y) in (0.0..1.5f64).prop_flat_map(|w| (Just(w), -w..=w)),
            below in 0.0..2.0f64,
            above in 0.0..2.0f64,
        ) {
            let a = C64::new(a.0, a.1);
            let b = a + C64::new(move_by.0, move_by.1) + C64::new(1e-3, 0.0);
            let zeta = |xi: C64| (b - a * xi.exp()) / (1.0 - xi.exp());
            let xi = C64::new(x, PI + y);
            let h = 1e-3;
            let at = |k: f64| zeta(xi + C64::new(k * h, 0.0));
            let d1 = (at(1.0) - at(-1.0)) / (2.0 * h);
            let d2 = (at(1.0) - 2.0 * at(0.0) + at(-1.0)) / (h * h);
            let d3 = (at(2.0) - 2.0 * at(1.0) + 2.0 * at(-1.0) - at(-2.0)) / (2.0 * h * h * h);
            let span = (b - a).norm();
            let kappa = pair_kappa(x - below, x + above, width);
            let bounds = [span * kappa, span * kappa, span * kappa * (1.0 + 2.0 * kappa)];
            // The differences' own error is O(h²) of the next derivatives.
            for (k, (d, bound)) in [d1, d2, d3].iter().zip(bounds).enumerate() {
                prop_assert!(d.norm() <= bound * (1.0 + 1e-3), "derivative {}: {} above {}", k + 1, d.norm(), bound);
            }
        }
    }

    /// A waypoint leg onto a dense ring: every agent moves 0.7 of the ring's spacing
    /// along it, so the neighbours on the ring bound the tube about the pair (where
    /// their terms in ψ' and ψ'' nearly cancel, through ψ's values at the centre).
    /// Each tube, at several points of each root's move, holds exactly one root all
    /// along its reach (all roots by the independent solver at 17 values of μ).
    #[test]
    fn pair_tubes_along_a_dense_ring_hold_exactly_one_root() {
        let n = 40;
        let a: Vec<C64> = (0..n).map(|k| C64::from_polar(0.9, TAU * k as f64 / n as f64)).collect();
        let b: Vec<C64> = (0..n).map(|k| C64::from_polar(0.9, TAU * (k as f64 + 0.7) / n as f64)).collect();
        let gamma = C64::new(1.0, 0.0);
        let ends = Endpoints::new(&a, &b);
        let mut checked = 0;
        for mu in [-2.0, -0.5, 0.0, 0.5, 2.0] {
            for (i, &root) in all_roots(&a, &b, gamma, f64::exp(mu)).iter().enumerate().step_by(7) {
                let l = local(&ends, mu, PI, root, 0).expect("off the points");
                let (start, goal) = match (l.nearest, l.second) {
                    (EndPoint::Start(j), EndPoint::Goal(k)) | (EndPoint::Goal(k), EndPoint::Start(j)) => (a[j], b[k]),
                    _ => continue,
                };
                let tube = Tube::about_pair(&l, root, start, goal, f64::INFINITY, 12.0, 0.0).expect("a pair tube");
                assert!(tube.holds(root, tube.reach, 0.0), "μ = {mu}, root {i}: the tube misses its root");
                let miscount = tube_miscount(&tube, &a, &b, gamma, mu, 16);
                assert!(
                    miscount.is_none(),
                    "μ = {mu}, root {i}: (τ, roots) {miscount:?} of reach {}",
                    tube.reach
                );
                checked += 1;
            }
        }
        assert!(checked >= 20, "only {checked} tubes about a pair");
    }

    /// Well-spaced points: a root that has just left its start point gets a tube in
    /// ln(ζ - p) of more than π in μ (the bound of its bounding disc), so that the
    /// tracker crosses the start point's exponential stretch in a few steps.
    #[test]
    fn tubes_next_to_a_point_reach_beyond_pi() {
        let a: Vec<C64> = (0..6).map(|k| C64::from_polar(0.8, TAU * k as f64 / 6.0)).collect();
        let b: Vec<C64> = (0..6).map(|k| C64::from_polar(0.5, 0.3 + TAU * k as f64 / 6.0)).collect();
        for pick in 0..6 {
            let (tube, _) = tube_next_to_start(&a, &b, 0.4, -12.0, pick).expect("a tube about the start point");
            assert!(tube.about_point() && tube.reach > PI, "root {pick}: reach {}", tube.reach);
        }
    }

    /// In a large group the tubes away from the points are long: in one certified step
    /// a root moves further than the discs about it allow (0.8 of the isolating radius;
    /// the gain grows with the group: 1.4 times in the median here, up to 17 times at
    /// n = 1000), and each tube (in ζ or about a point) still holds exactly one root all
    /// along (144 agents from a grid to a circle,
    /// every ninth root at three values of μ, all roots checked at 9 μ along each tube).
    #[test]
    fn tubes_reach_further_than_the_discs() {
        let side = 12;
        let a: Vec<C64> = (0..side * side)
            .map(|k| {
                C64::new(
                    -0.7 + 1.4 * (k % side) as f64 / (side - 1) as f64,
                    -0.7 + 1.4 * (k / side) as f64 / (side - 1) as f64,
                )
            })
            .collect();
        let n = a.len();
        let b: Vec<C64> = (0..n).map(|k| C64::from_polar(0.9, TAU * k as f64 / n as f64)).collect();
        let gamma = C64::from_polar(1.0, 0.5);
        let ends = Endpoints::new(&a, &b);
        let disc_move = RootTrackingOptions::default().move_fraction;
        let mut ratios = Vec::new();
        for mu in [-30.0, -15.0, -5.0] {
            for (i, &root) in all_roots(&a, &b, gamma, f64::exp(mu)).iter().enumerate().step_by(9) {
                let l = local(&ends, mu - gamma.norm().ln(), PI - gamma.arg(), root, 0).expect("off the points");
                let nearest = match l.nearest {
                    EndPoint::Start(k) => a[k],
                    EndPoint::Goal(k) => b[k],
                };
                let Some(tube) = Tube::of(&l, root, nearest, None, f64::INFINITY, f64::INFINITY, f64::INFINITY) else {
                    continue;
                };
                let mut end = root;
                for k in 0..=8 {
                    let tau = tube.reach * k as f64 / 8.0;
                    let inside: Vec<C64> = all_roots(&a, &b, gamma, (mu + tau).exp())
                        .into_iter()
                        .filter(|&r| tube.holds(r, tube.reach, 0.0))
                        .collect();
                    assert_eq!(
                        inside.len(),
                        1,
                        "μ = {mu}, root {i}: {} roots in the tube at τ = {tau}",
                        inside.len()
                    );
                    end = inside[0];
                }
                if !tube.about_point() {
                    ratios.push((end - root).norm() / (disc_move * isolating_radius(&l, f64::INFINITY)));
                }
            }
        }
        ratios.sort_by(f64::total_cmp);
        assert!(ratios.len() >= 30, "only {} tubes", ratios.len());
        let median = ratios[ratios.len() / 2];
        let quartile = ratios[3 * ratios.len() / 4];
        assert!(
            median > 1.2,
            "the median tube moves its root only {median:.2} times as far as the discs allow"
        );
        assert!(
            quartile > 1.5,
            "the upper quartile of tube moves is only {quartile:.2} times the discs' limit"
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(100))]

        /// Tracked per root: the knot separation is the brute-force smallest distance
        /// between the roots sampled at all shared knots, and each root's length is
        /// that of a fine polyline along its own path (from its start point to its
        /// goal point, 64 chords per piece).
        #[test]
        fn knot_separation_and_length_match_brute_force(
            a in points(24),
            b in points(24),
            angle in -3.0..3.0f64,
        ) {
            let reduced = Reduced::new(&a, &b);
            let prepared = Prepared::new(&reduced);
            let Ok(tracked) = track(&reduced, &prepared, C64::from_polar(1.0, angle), &RootTrackingOptions::default()) else {
                return Ok(());
            };
            let at = tracked.at_knots(&reduced, &prepared);
            let brute = at
                .positions
                .iter()
                .flat_map(|p| (0..p.len()).flat_map(move |i| (i + 1..p.len()).map(move |j| (p[i] - p[j]).norm())))
                .fold(f64::INFINITY, f64::min);
            // Equal up to how the distance is rounded (|d| or √|d|²).
            prop_assert!(
                (tracked.knot_separation - brute).abs() <= 1e-15 * brute,
                "{} against {}", tracked.knot_separation, brute
            );
            let TrackedRoots::PerRoot(paths) = &tracked.roots else { panic!("tracked per root") };
            let mut polyline = 0.0;
            for (path, &agent) in paths.iter().zip(&reduced.moving_agents) {
                let mus: Vec<f64> = path
                    .knots
                    .windows(2)
                    .flat_map(|w| (0..64).map(move |k| w[0] + (w[1] - w[0]) * k as f64 / 64.0))
                    .chain(path.knots.last().copied())
                    .collect();
                let (z, _) = path.sample(&mus);
                let goal = reduced.goal[tracked.goal_of[agent]];
                polyline += (z[0] - path.start).norm() + (goal - z[z.len() - 1]).norm();
                polyline += z.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>();
            }
            // Chords are shorter than the arcs, by about the square of their turning.
            let length = tracked.length.expect("per-root tracking measures its length");
            prop_assert!(
                length >= polyline * (1.0 - 1e-9) && length <= polyline * (1.0 + 1e-5),
                "length {} against polyline {}", length, polyline
            );
        }
    }

    #[test]
    fn next_below_is_the_neighbouring_float() {
        for x in [-300.25, -1e-300, 0.0, 5e-324, 1.0, 1e300] {
            let below = next_below(x);
            assert!(below < x, "{below} < {x}");
            assert!(
                (below + x) * 0.5 == below || (below + x) * 0.5 == x,
                "nothing between {below} and {x}"
            );
        }
    }

    /// The quintic Hermite piece reproduces a quintic exactly, between and beyond its knots.
    #[test]
    fn quintic_reproduces_a_quintic() {
        let c = [
            C64::new(0.3, -1.0),
            C64::new(-2.0, 0.5),
            C64::new(1.5, 0.25),
            C64::new(0.0, -0.75),
            C64::new(0.2, 0.1),
            C64::new(-0.05, 0.3),
        ];
        let f = |s: f64| c.iter().rev().fold(C64::new(0.0, 0.0), |acc, &k| acc * s + k);
        let df = |s: f64| (1..6).rev().fold(C64::new(0.0, 0.0), |acc, k| acc * s + c[k] * k as f64);
        let ddf = |s: f64| {
            (2..6)
                .rev()
                .fold(C64::new(0.0, 0.0), |acc, k| acc * s + c[k] * (k * (k - 1)) as f64)
        };
        let (s0, s1) = (-0.4, 1.1);
        for s in [-0.4, 0.0, 0.35, 1.1, 2.0, 2.6] {
            let q = quintic(s0, f(s0), df(s0), ddf(s0), s1, f(s1), df(s1), ddf(s1), s);
            assert!((q - f(s)).norm() < 1e-12 * (1.0 + f(s).norm()), "at {s}: {q} against {}", f(s));
        }
    }

    /// The certificate is not vacuous: about a converged root well away from the others
    /// it certifies a disc of a good fraction of the distance to the nearest other root.
    #[test]
    fn certified_radius_is_a_fair_share_of_the_gap() {
        let n = 12;
        let a: Vec<C64> = (0..n).map(|k| C64::from_polar(0.8, TAU * k as f64 / n as f64)).collect();
        let b: Vec<C64> = (0..n).map(|k| C64::new(-0.9 + 1.8 * k as f64 / (n - 1) as f64, 0.1)).collect();
        let gamma = C64::from_polar(1.0, 0.5);
        let ends = Endpoints::new(&a, &b);
        let mut ratios = Vec::new();
        for mu in [-3.0, -1.0, 0.0, 1.0, 3.0] {
            let roots = all_roots(&a, &b, gamma, f64::exp(mu));
            for (i, &r) in roots.iter().enumerate() {
                let gap = roots
                    .iter()
                    .enumerate()
                    .filter(|&(k, _)| k != i)
                    .map(|(_, &q)| (q - r).norm())
                    .fold(f64::INFINITY, f64::min);
                let l = local(&ends, mu - gamma.norm().ln(), PI - gamma.arg(), r, 0).expect("off the points");
                ratios.push(isolating_radius(&l, f64::INFINITY) / gap);
            }
        }
        ratios.sort_by(f64::total_cmp);
        let median = ratios[ratios.len() / 2];
        assert!(median > 0.15, "median certified radius is only {median:.3} of the gap");
        assert!(ratios.iter().all(|&r| r < 1.0), "a disc reaching another root was certified");
    }
}
