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

use super::kernel::{root_pass, Endpoints, ScaledComplex};
use super::tracker::{
    agent_goals, assign_goals, hermite, mu_window, s_of_mu, AtKnots, Prepared, Reduced, RootTrackingOptions, TrackFailure, TrackStats,
    Tracked, TrackedRoots, END_FRACTION,
};
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use std::f64::consts::{PI, TAU};
use std::sync::atomic::{AtomicBool, Ordering};

/// Inequalities of the certificate must hold with this factor to spare (the sums
/// behind them are computed in floating point).
const SAFETY: f64 = 0.99;

/// Which start or goal point is nearest to an evaluation point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum EndPoint {
    /// Start point `a[k]`.
    Start(usize),
    /// Goal point `b[k]`.
    Goal(usize),
}

/// What one O(n) pass over the start and goal points gives at z.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Local {
    /// φ(z) = Log(κ P_b/P_a), principal branch: zero at a root.
    pub residual: C64,
    /// φ'(z) = Σ 1/(z - b) - Σ 1/(z - a).
    pub g1: C64,
    /// φ''(z) = Σ 1/(z - a)² - Σ 1/(z - b)².
    pub g2: C64,
    /// The nearest start or goal point.
    pub nearest: EndPoint,
    /// Its term 1/(z - p) (as it enters Σ 1/(z - ·), without φ's sign).
    pub nearest_inv: C64,
    /// Its distance.
    pub d1: f64,
    /// Distance of the second-nearest start or goal point.
    pub d2: f64,
    /// Σ 1/|z - p|² over all start and goal points but the nearest.
    pub s2_rest: f64,
    /// An upper bound on Σ 1/|z - p|³ over all start and goal points but the nearest.
    pub s3_rest: f64,
}

impl Local {
    /// The nearest point's code for [`root_pass`]: 2k for a_k, 2k + 1 for b_k.
    pub fn code(&self) -> usize {
        match self.nearest {
            EndPoint::Start(k) => 2 * k,
            EndPoint::Goal(k) => 2 * k + 1,
        }
    }

    /// Halley's correction at z (cubic convergence: the pass gives φ'' anyway, and
    /// from a predictor error of a tenth of the gap two passes reach 1e-12 where
    /// Newton's method needs four). It is applied to φ itself away from the start and
    /// goal points, and next to one of them (κ P_b/P_a = e^φ then grows like
    /// 1/(z - a) or falls like z - b) to the function that is linear there, `e^{-φ} - 1`
    /// or `e^φ - 1`, so that an iterate many times too far from, or too close to, the
    /// point is corrected in one step instead of overshooting. Far from a root, where
    /// Halley's denominator is not near 1, Newton's step is taken.
    /// Returns the correction and whether it is Halley's (cubic) step.
    pub fn correction(&self) -> (C64, bool) {
        let dominated = self.d1 < 0.5 * self.d2;
        let phi = C64::new(self.residual.re.clamp(-700.0, 700.0), self.residual.im);
        let curvature = self.g2 / self.g1;
        // Newton's step F/F' and F''/F' for the chosen F(φ).
        let (newton, bend) = match self.nearest {
            // F = e^{-φ} - 1: F/F' = (e^φ - 1)/φ', F''/F' = φ''/φ' - φ'.
            EndPoint::Start(_) if dominated => ((phi.exp() - 1.0) / self.g1, curvature - self.g1),
            // F = e^φ - 1: F/F' = (1 - e^{-φ})/φ', F''/F' = φ''/φ' + φ'.
            EndPoint::Goal(_) if dominated => ((1.0 - (-phi).exp()) / self.g1, curvature + self.g1),
            _ => (self.residual / self.g1, curvature),
        };
        let half = 0.5 * newton * bend;
        if half.norm() <= 0.5 {
            (newton / (1.0 - half), true)
        } else {
            (newton, false)
        }
    }
}

/// The O(n) pass at z for `κ = exp(ln_kappa + i arg_kappa)`; `None` if z is exactly
/// on a start or goal point. `hint` is the code of the point expected nearest
/// ([`Local::code`] of the last pass).
pub(crate) fn local(ends: &Endpoints, ln_kappa: f64, arg_kappa: f64, z: C64, hint: usize) -> Option<Local> {
    let pass = root_pass(ends, z, hint);
    let arg = pass.ratio.mantissa.arg() + arg_kappa;
    let residual = C64::new(pass.ratio.ln_abs() + ln_kappa, arg - TAU * (arg / TAU).round());
    let g1 = pass.sb - pass.sa;
    let k = pass.nearest / 2;
    let (nearest, p) = if pass.nearest % 2 == 0 {
        (EndPoint::Start(k), C64::new(ends.a_re[k], ends.a_im[k]))
    } else {
        (EndPoint::Goal(k), C64::new(ends.b_re[k], ends.b_im[k]))
    };
    let finite = |c: C64| c.re.is_finite() && c.im.is_finite();
    if !(finite(residual) && finite(g1) && finite(pass.g2) && pass.nearest_q > 0.0 && pass.s3_rest.is_finite()) {
        return None;
    }
    Some(Local {
        residual,
        g1,
        g2: pass.g2,
        nearest,
        nearest_inv: (z - p).inv(),
        d1: pass.nearest_q.sqrt(),
        d2: pass.second_q.sqrt(),
        s2_rest: pass.s2_rest,
        s3_rest: pass.s3_rest,
    })
}

/// The largest radius found (at most `cap`) of a disc about the evaluation point that
/// holds exactly one root of the homotopy; 0 if none is found.
///
/// Two certificates, both by Rouché's theorem:
/// - a disc free of start and goal points, where φ is analytic: with
///   `ε = |φ(z)| + ρ²|φ''(z)|/2 + ρ³ M₃/6` (M₃ bounds |φ'''| on the disc by
///   `2 Σ 1/(|z - p| - ρ)³`), `ε < ρ|φ'(z)|` gives φ exactly one zero in the disc, and
///   `ρ|φ'(z)| + ε < 2π` keeps φ off every other multiple of 2πi;
/// - a disc holding only the nearest point p, where the homotopy is, up to a factor
///   without zeros there, `(ζ - p) - c E(ζ)` with E free of zeros and poles; it has
///   exactly one zero if `|c E(ζ)| < |ζ - p|` on the circle, bounded through
///   `|E(ζ)/E(z)| ≤ exp(ρ|(ln E)'(z)| + ρ² M₂/2)`.
pub(crate) fn isolating_radius(l: &Local, cap: f64) -> f64 {
    radius_off_points(l, cap).max(radius_around_nearest(l, cap))
}

/// The largest `ρ` in `(0, hi]` with `ok(ρ)` found by halving then bisection; 0 if none.
fn largest_where(ok: impl Fn(f64) -> bool, hi: f64, lowest: f64) -> f64 {
    if !(hi > 0.0) {
        return 0.0;
    }
    if ok(hi) {
        return hi;
    }
    let mut lo = hi;
    loop {
        lo *= 0.5;
        if lo < lowest {
            return 0.0;
        }
        if ok(lo) {
            break;
        }
    }
    let mut up = 2.0 * lo;
    for _ in 0..8 {
        let mid = (lo * up).sqrt();
        if ok(mid) {
            lo = mid;
        } else {
            up = mid;
        }
    }
    lo
}

fn radius_off_points(l: &Local, cap: f64) -> f64 {
    let g1 = l.g1.norm();
    let g2 = l.g2.norm();
    let r = l.residual.norm();
    let d1 = l.d1;
    let s3 = l.s3_rest + 1.0 / (d1 * d1 * d1);
    let ok = |rho: f64| {
        let m3 = 2.0 * s3 / (1.0 - rho / d1).powi(3);
        let eps = r + 0.5 * rho * rho * g2 + rho * rho * rho * m3 / 6.0;
        eps < SAFETY * rho * g1 && rho * g1 + eps < SAFETY * TAU
    };
    let hi = cap.min(SAFETY * d1).min(PI / g1);
    largest_where(ok, hi, 1e-6 * hi)
}

fn radius_around_nearest(l: &Local, cap: f64) -> f64 {
    let (d1, d2) = (l.d1, l.d2);
    if !(d1 < 0.5 * d2) {
        return 0.0;
    }
    // ln E without the nearest point's factor; c E(z) = (z - p) ω^{±1}, |ω| = e^{Re φ}.
    let (e1, c) = match l.nearest {
        EndPoint::Start(_) => (l.g1 + l.nearest_inv, d1 * l.residual.re.exp()),
        EndPoint::Goal(_) => (l.nearest_inv - l.g1, d1 * (-l.residual.re).exp()),
    };
    let e1 = e1.norm();
    let ok = |rho: f64| {
        let m2 = l.s2_rest / (1.0 - rho / d2).powi(2);
        let bound = c * (rho * e1 + 0.5 * rho * rho * m2).exp();
        rho > d1 && bound < SAFETY * (rho - d1)
    };
    largest_where(ok, cap.min(SAFETY * d2), 2.0 * d1)
}

/// A certificate for a whole step: the rectangle
/// `W = [-Δ - m, m] × [-m, m]` in the coordinate `w(ξ) = φ(c) + Φ'(ξ_c)(ξ - ξ_c)` of a
/// pass at c (at the knot's μ₀) holds exactly one root of the homotopy for every μ in
/// `[μ₀, μ₀ + Δ]`, for every `Δ ≤ reach`. Here ξ is a conformal coordinate and
/// `Φ(ξ) = φ(ζ(ξ))`: ζ itself away from the start and goal points, or `ln(ζ - p)` next
/// to the nearest of them, p, where the root moves as e^{±μ} about p and Φ is nearly
/// linear in ξ.
///
/// Why: at μ = μ₀ + τ the homotopy's zeros are the zeros of `Φ + τ` (mod 2πi). On the
/// boundary of W, `|w + τ| ≥ m` for τ in `[0, Δ]`, while `|Φ - w| ≤ E(δ) < m`, with
/// `E(δ) = δ²|Φ''(ξ_c)|/2 + δ³ M₃/6` over the disc of radius δ about ξ_c that holds W
/// (M₃ bounds |Φ'''| there; W keeps clear of every start and goal point): by Rouché's
/// theorem `Φ + τ` has exactly one zero in W, none on its boundary, and
/// `|Im(Φ + τ)| < m + E < 2π` keeps out the other multiples of 2πi. So the root inside
/// W moves continuously with μ and never leaves W: the root found in W at μ₀ + Δ is the
/// continuation of the one at μ₀, however far it moved. The neighbours of a root lie
/// across its path (along the level curve of |P_b/P_a|, 2π/|φ'| away), the path runs
/// along the real axis of w: W is long where the disc of [`isolating_radius`] is held
/// to π/|φ'| by the neighbours, and a step can move the root many gaps along its path.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tube {
    /// The coordinate ξ: `None` for ζ itself, `Some(p)` for `ln(ζ - p)`.
    pivot: Option<C64>,
    /// ξ at the pass point c.
    centre: C64,
    /// φ(c) at μ₀.
    residual: C64,
    /// dΦ/dξ at c.
    slope: C64,
    /// The margin m.
    margin: f64,
    /// The longest certified step Δ in μ.
    pub reach: f64,
    /// |φ'(c)|: the root moves about 1/|φ'| per unit of μ.
    pub speed: f64,
}

/// Margins tried for a tube: a wide one where the Taylor remainder limits the length,
/// narrower ones where the nearest start or goal point does (each needs `m < π`).
const TUBE_MARGINS: [f64; 4] = [0.98 * PI, 0.5 * PI, 0.25 * PI, 0.125 * PI];

/// The best (margin, reach) over [`TUBE_MARGINS`]: `clear` is the largest distance in w
/// from φ(c) that W's bounding disc may reach, `r = |φ(c)|`, and `ok(step, margin)` is
/// the remainder condition (which only fails more as the step grows). A reach of
/// `enough` is not searched beyond: the widest margin that reaches it is taken.
fn longest_tube(clear: f64, r: f64, enough: f64, ok: impl Fn(f64, f64) -> bool) -> Option<(f64, f64)> {
    let mut best: Option<(f64, f64)> = None;
    for margin in TUBE_MARGINS {
        // The step at which W's farthest corner (-Δ - m, ±m), |w| ≤ corner + r from
        // φ(c), reaches `clear`.
        let corner = clear - r;
        let cleared = (corner * corner - margin * margin).max(0.0).sqrt() - margin;
        // A margin that cannot reach past the best so far is not searched.
        let best_reach = best.map_or(0.0, |b| b.1);
        if !(cleared > best_reach) || !ok(best_reach, margin) {
            continue;
        }
        let far = cleared.min(enough);
        let reach = if ok(far, margin) {
            if far == enough {
                return Some((margin, far));
            }
            far
        } else {
            let (mut lo, mut hi) = (0.0, far);
            for _ in 0..7 {
                let mid = 0.5 * (lo + hi);
                if ok(mid, margin) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        if reach > best_reach {
            best = Some((margin, reach));
        }
    }
    best
}

/// Distance in w from φ(c) to the farthest corner of W for a step Δ.
fn corner(step: f64, margin: f64) -> f64 {
    ((step + margin) * (step + margin) + margin * margin).sqrt()
}

impl Tube {
    /// A tube from the pass `l` at `centre`, keeping a distance `cap` from agents that
    /// never move; `nearest` is the nearest start or goal point, p. The tube in ζ if it
    /// reaches `wanted`, else the longer of it and the tube in ln(ζ - p) (which costs
    /// exponentials to build); `None` if neither reaches forward at all. A reach of
    /// `enough` (at least `wanted`) is not searched beyond.
    pub(crate) fn of(l: &Local, centre: C64, nearest: C64, cap: f64, wanted: f64, enough: f64) -> Option<Tube> {
        let plain = Self::plain(l, centre, nearest, cap, enough);
        if plain.is_some_and(|t| t.reach >= wanted) {
            return plain;
        }
        let log = Self::about_nearest(l, centre, nearest, cap, enough);
        match (plain, log) {
            (Some(a), Some(b)) => Some(if b.reach > a.reach { b } else { a }),
            (a, b) => a.or(b),
        }
    }

    /// The tube in ζ. |φ'''| on W is bounded by `2/dist(p, W)³` for the nearest point p
    /// (its exact distance from the rectangle, which may pass it by) and by
    /// `2 Σ 1/(|q - c| - δ)³` for the others (all at least the second-nearest distance
    /// from c): W is long where φ is nearly linear along it.
    fn plain(l: &Local, centre: C64, nearest: C64, cap: f64, enough: f64) -> Option<Tube> {
        let (g1, g2, r, d2) = (l.g1.norm(), l.g2.norm(), l.residual.norm(), l.d2);
        if !(g1 > 0.0 && g1.is_finite() && cap > 0.0) {
            return None;
        }
        // The nearest point in the coordinate w.
        let wp = l.residual + l.g1 * (nearest - centre);
        let ok = |step: f64, margin: f64| {
            let delta = (corner(step, margin) + r) / g1;
            let dx = (-step - margin - wp.re).max(wp.re - margin).max(0.0);
            let dy = (wp.im.abs() - margin).max(0.0);
            let to_nearest2 = (dx * dx + dy * dy) / (g1 * g1);
            let rest = 1.0 - delta / d2;
            // |φ(c)| < m puts c inside W, so the Taylor remainder's segments from c stay in W.
            if !(to_nearest2 > 0.0 && rest > 0.0 && r < margin) {
                return false;
            }
            let m3 = 2.0 / (to_nearest2 * to_nearest2.sqrt()) + 2.0 * l.s3_rest / (rest * rest * rest);
            0.5 * delta * delta * g2 + delta * delta * delta * m3 / 6.0 < SAFETY * margin
        };
        let (margin, reach) = longest_tube(SAFETY * d2.min(cap) * g1, r, enough, ok)?;
        Some(Tube {
            pivot: None,
            centre,
            residual: l.residual,
            slope: l.g1,
            margin,
            reach,
            speed: g1,
        })
    }

    /// The tube in ξ = ln(ζ - p). With φ = ±ln(ζ - p) + ψ(ζ), `Φ''' = qψ' + 3q²ψ'' + q³ψ'''`
    /// (q = ζ - p), bounded on W through `|q| ≤ |c - p| e^δ`, `|ζ - c| ≤ |c - p|(e^δ - 1)`
    /// and the other points' sums (ψ'(c) is exact: φ'(c) less the nearest point's term).
    /// W must keep clear of the other points, and δ < π makes ξ ↦ ζ one-to-one on it.
    fn about_nearest(l: &Local, centre: C64, nearest: C64, cap: f64, enough: f64) -> Option<Tube> {
        let q = centre - nearest;
        let q_abs = q.norm();
        let slope = q * l.g1;
        let (s1, s2, r, d2) = (slope.norm(), (slope + q * q * l.g2).norm(), l.residual.norm(), l.d2);
        if !(s1 > 0.0 && s1.is_finite() && q_abs > 0.0 && cap > 0.0) {
            return None;
        }
        // φ = σ ln(ζ - p) + ψ: σ = -1 for a start point, +1 for a goal point.
        let rest_slope = match l.nearest {
            EndPoint::Start(_) => l.g1 + l.nearest_inv,
            EndPoint::Goal(_) => l.g1 - l.nearest_inv,
        }
        .norm();
        let ok = |step: f64, margin: f64| {
            let delta = (corner(step, margin) + r) / s1;
            let grown = delta.exp();
            let reach = q_abs * (grown - 1.0);
            let rest = 1.0 - reach / d2;
            if !(delta < SAFETY * PI && reach < SAFETY * cap && rest > 0.0 && r < margin) {
                return false;
            }
            let q_max = q_abs * grown;
            let b2 = l.s2_rest / (rest * rest);
            let b3 = 2.0 * l.s3_rest / (rest * rest * rest);
            let b1 = rest_slope + reach * b2;
            let m3 = q_max * (b1 + q_max * (3.0 * b2 + q_max * b3));
            0.5 * delta * delta * s2 + delta * delta * delta * m3 / 6.0 < SAFETY * margin
        };
        // The bounding disc in ξ may reach ln(1 + min(d2, cap)/|q|) (there ζ reaches
        // the other points) and π.
        let clear = (SAFETY * d2.min(cap) / q_abs).ln_1p().min(SAFETY * PI) * s1;
        let (margin, reach) = longest_tube(clear, r, enough, ok)?;
        Some(Tube {
            pivot: Some(nearest),
            centre: q.ln(),
            residual: l.residual,
            slope,
            margin,
            reach,
            speed: l.g1.norm(),
        })
    }

    /// Whether the tube is in ln(ζ - p): the root then moves as e^{±μ} about p.
    pub(crate) fn about_point(&self) -> bool {
        self.pivot.is_some()
    }

    /// Whether a point within `error` of z is inside the tube of a step `step ≤ reach`.
    pub(crate) fn holds(&self, z: C64, step: f64, error: f64) -> bool {
        let (xi, error) = match self.pivot {
            None => (z, error),
            Some(p) => {
                let q = z - p;
                let xi = q.ln();
                // The branch next to the centre's.
                let turns = ((xi.im - self.centre.im) / TAU).round();
                (xi - C64::new(0.0, TAU * turns), error / (q.norm() - error).max(0.0))
            }
        };
        let w = self.residual + self.slope * (xi - self.centre);
        let inner = self.margin - self.slope.norm() * error;
        step <= self.reach && w.re > -step - inner && w.re < inner && w.im.abs() < inner
    }
}

/// One root's path at its own knots, in normalised coordinates.
#[derive(Clone, Debug)]
pub(crate) struct RootPath {
    /// The root's start point.
    start: C64,
    /// `ln |c|` and `c/|c|` of the first-order start offset `z - a = c e^μ` (the
    /// direction once, not a sine and cosine per sample).
    offset_ln: f64,
    offset_dir: C64,
    /// Knots in μ, increasing; before the first the root is at its first-order start.
    pub knots: Vec<f64>,
    /// The root at each knot.
    pub z: Vec<C64>,
    /// dz/dμ at each knot.
    pub t: Vec<C64>,
    /// Certified isolating radius at each knot.
    pub radius: Vec<f64>,
    /// The end expansion after the last knot, once the root is next to its goal point.
    pub end: Option<EndExpansion>,
    /// Accepted steps.
    pub accepted: usize,
    /// Steps refused before any pass (the predicted move was too large).
    pub rejected_move: usize,
    /// Steps refused because the predictor was too far off.
    pub rejected_predictor: usize,
    /// Steps refused because the corrector did not converge.
    pub rejected_corrector: usize,
    /// Steps refused by the certificate (no isolating disc, or the move left it).
    pub rejected_isolation: usize,
    /// O(n) passes.
    pub passes: usize,
    /// Accepted steps certified by a tube ([`Tube`]); the others by the discs at both ends.
    pub tube_steps: usize,
    /// The largest move of a disc-certified step over its limit (0.8 of the smaller
    /// isolating radius).
    pub worst_disc_ratio: f64,
}

impl RootPath {
    /// Position and dz/dμ outside the tracked stretch: the first-order start before the
    /// first knot, the last knot (or the end expansion) from the last knot on.
    fn outside(&self, mu: f64) -> (C64, C64) {
        let last = self.knots.len() - 1;
        if mu < self.knots[0] {
            let offset = self.offset_dir * (self.offset_ln + mu).exp();
            return (self.start + offset, offset);
        }
        match self.end {
            Some(end) if mu > self.knots[last] => end.at(mu),
            _ => (self.z[last], self.t[last]),
        }
    }

    /// Position and dz/dμ on piece i (`knots[i] <= mu < knots[i + 1]`): the knot's own
    /// values on it, the cubic between.
    fn on_piece(&self, i: usize, mu: f64) -> (C64, C64) {
        if mu == self.knots[i] {
            return (self.z[i], self.t[i]);
        }
        let (s0, s1) = (self.knots[i], self.knots[i + 1]);
        (
            hermite(s0, self.z[i], self.t[i], s1, self.z[i + 1], self.t[i + 1], mu),
            hermite_derivative(s0, self.z[i], self.t[i], s1, self.z[i + 1], self.t[i + 1], mu),
        )
    }

    fn push(&mut self, mu: f64, knot: &Knot) {
        self.knots.push(mu);
        self.z.push(knot.z);
        self.t.push(knot.t);
        self.radius.push(knot.radius);
    }

    /// The path's length from its start point to `goal`: the cubic pieces
    /// between its knots, and straight pieces from the start point to the first knot
    /// and from the last knot to the goal point (to first order the path is straight
    /// there: `z - a ∝ e^μ` before the first knot, `z - b ∝ e^{-μ}` after the last).
    fn length(&self, goal: C64) -> f64 {
        let point = |z: C64| [z.re, z.im];
        let last = self.knots.len() - 1;
        let pieces: f64 = (0..last)
            .map(|i| {
                let h = self.knots[i + 1] - self.knots[i];
                crate::path::hermite_length(h, point(self.z[i]), point(self.t[i]), point(self.z[i + 1]), point(self.t[i + 1]))
            })
            .sum();
        (self.z[0] - self.start).norm() + pieces + (goal - self.z[last]).norm()
    }

    /// Positions and dz/dμ at increasing μ values.
    pub fn sample(&self, mus: &[f64]) -> (Vec<C64>, Vec<C64>) {
        let mut cursor = Cursor::default();
        mus.iter().map(|&mu| cursor.at(self, mu)).unzip()
    }
}

/// The quintic through z, dz/ds and d²z/ds² at s0 and at s1, at s.
#[allow(clippy::too_many_arguments)]
pub(crate) fn quintic(s0: f64, z0: C64, t0: C64, b0: C64, s1: f64, z1: C64, t1: C64, b1: C64, s: f64) -> C64 {
    let h = s1 - s0;
    let u = (s - s0) / h;
    let (u2, u3) = (u * u, u * u * u);
    let (u4, u5) = (u3 * u, u3 * u2);
    let value1 = 10.0 * u3 - 15.0 * u4 + 6.0 * u5;
    let slope0 = u - 6.0 * u3 + 8.0 * u4 - 3.0 * u5;
    let slope1 = -4.0 * u3 + 7.0 * u4 - 3.0 * u5;
    let bend0 = 0.5 * (u2 - 3.0 * u3 + 3.0 * u4 - u5);
    let bend1 = 0.5 * (u3 - 2.0 * u4 + u5);
    z0 * (1.0 - value1) + z1 * value1 + (t0 * slope0 + t1 * slope1) * h + (b0 * bend0 + b1 * bend1) * (h * h)
}

/// d/dμ of [`hermite`].
pub(crate) fn hermite_derivative(s0: f64, z0: C64, t0: C64, s1: f64, z1: C64, t1: C64, s: f64) -> C64 {
    let h = s1 - s0;
    let u = (s - s0) / h;
    let u2 = u * u;
    let d00 = 6.0 * u2 - 6.0 * u;
    let d10 = 3.0 * u2 - 4.0 * u + 1.0;
    let d11 = 3.0 * u2 - 2.0 * u;
    (z0 - z1) * (d00 / h) + t0 * d10 + t1 * d11
}

/// Why one root could not be tracked.
#[derive(Clone, Debug)]
pub(crate) struct RootFailure {
    /// μ at the last accepted knot.
    pub mu: f64,
    /// The root there.
    pub z: C64,
    /// What went wrong.
    pub reason: String,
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
/// its [`super::tracker::end_residue`] (both asked for only on arrival). Tracking
/// stops early once `abort` is set.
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
    let mut path = RootPath {
        start: a_j,
        offset_ln,
        offset_dir: C64::from_polar(1.0, offset_arg),
        knots: Vec::new(),
        z: Vec::new(),
        t: Vec::new(),
        radius: Vec::new(),
        end: None,
        accepted: 0,
        rejected_move: 0,
        rejected_predictor: 0,
        rejected_corrector: 0,
        rejected_isolation: 0,
        passes: 0,
        tube_steps: 0,
        worst_disc_ratio: 0.0,
    };
    // The nearest start or goal point at the last pass: the next pass's hint.
    let hint = std::cell::Cell::new(2 * start.index);
    let eval = |mu: f64, z: C64, passes: &mut usize| -> Option<(Local, C64)> {
        *passes += 1;
        let found = match local(problem.ends, mu - ln_gamma, arg_kappa, z, hint.get()) {
            Some(l) => Some((l, C64::new(0.0, 0.0))),
            None => {
                // Exactly on a start or goal point: evaluate a hair away.
                let nudge = C64::from_polar(1e-13 * (1.0 + z.norm()), 0.7);
                local(problem.ends, mu - ln_gamma, arg_kappa, z + nudge, hint.get()).map(|l| (l, nudge))
            }
        };
        if let Some((l, _)) = &found {
            hint.set(l.code());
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
    let point = |p: EndPoint| match p {
        EndPoint::Start(k) => problem.a[k],
        EndPoint::Goal(k) => problem.b[k],
    };
    // Newton's method at μ from z; the last pass's data certify the result.
    let correct = |mu: f64, mut z: C64, passes: &mut usize, first_limit: f64| -> Result<Knot, Refusal> {
        let mut first_correction = 0.0;
        for iteration in 0..options.max_corrector_sweeps {
            let (l, nudge) = eval(mu, z, passes).ok_or(Refusal::Corrector)?;
            let (correction, cubic) = l.correction();
            let delta = correction - nudge;
            let size = delta.norm();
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
            if size <= (tolerance * scale).max(1e-15 * (1.0 + z.norm())) {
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
    })?;
    if !(first.radius > 0.0) {
        return Err(RootFailure {
            mu: mu0,
            z: first.z,
            reason: "no isolating disc next to the start point".into(),
        });
    }
    path.push(mu0, &first);
    let mut anchors = [None, first.anchor];
    // A tube is used where it reaches further than the discs would let the root move
    // (0.8 ρ, to first order 0.8 ρ |φ'| in μ).
    let disc_reach = |radius: f64, speed: f64| options.move_fraction * radius * speed;
    // The tube must hold the knot's own root (within its error) at the step's start.
    // Only whether the tube reaches the discs' reach (which decides between them) and
    // the next step matters, not how much further it goes.
    let tube_from = |knot: &Knot, next_step: f64| {
        let wanted = disc_reach(knot.radius, knot.pass.g1.norm());
        let enough = next_step.max(wanted);
        Tube::of(&knot.pass, knot.centre, point(knot.pass.nearest), knot.cap, wanted, enough).filter(|t| t.holds(knot.z, 0.0, knot.error))
    };
    let mut h = options.max_step.min(0.25);
    let mut tube = tube_from(&first, h);
    let mut bends = [C64::new(0.0, 0.0), first.bend];

    let mut mu = mu0;
    let mut steps = 0;
    while mu < mu_end {
        let last = path.knots.len() - 1;
        let (z, t, radius) = (path.z[last], path.t[last], path.radius[last]);
        let fail = |reason: String| RootFailure { mu, z, reason };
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
        let step_tube = tube.filter(|c| {
            let disc_reach = disc_reach(radius, c.speed);
            c.reach
                >= if anchors[1].is_some() {
                    disc_reach.min(DOMINATED_MAX_STEP)
                } else {
                    disc_reach
                }
        });
        match step_tube {
            // About a point the cubic pieces follow the exponential motion only over
            // short steps.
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
                let predicted_move = (predicted - z).norm() / (options.move_fraction * radius);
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
        let mid = 0.5 * (mu + mu_new);
        let cubic_mid = hermite(mu, z, t, mu_new, knot.z, knot.t, mid);
        let quintic_mid = quintic(mu, z, t, bends[1], mu_new, knot.z, knot.t, knot.bend, mid);
        if !((cubic_mid - quintic_mid).norm() <= INTERPOLATION_FRACTION * first_limit) {
            path.rejected_predictor += 1;
            h *= 0.5;
            continue;
        }
        let moved = (knot.z - z).norm();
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
        path.push(mu_new, &knot);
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
            // The next knot's tube bounds the next step.
            (h * predictor_growth.clamp(0.5, 2.0)).min(options.max_tube_step)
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

/// The first-order path after a root's last knot: `z = goal + dir exp(ln - μ)`,
/// as `z - b_k ≈ -γ / (λ e_k)` next to goal point b_k.
#[derive(Clone, Copy, Debug)]
pub(crate) struct EndExpansion {
    goal: C64,
    ln: f64,
    /// The unit direction of the offset from the goal point.
    dir: C64,
}

impl EndExpansion {
    fn at(&self, mu: f64) -> (C64, C64) {
        let offset = self.dir * (self.ln - mu).exp();
        (self.goal + offset, -offset)
    }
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
    // One root's failure fails the whole: the others stop at their next step.
    let abort = AtomicBool::new(false);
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
                (j, f)
            })
        })
        .collect();
    let paths = results.map_err(|(j, f)| {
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

/// Every agent at the shared knots, in start order (agents that never move keep their
/// place, with no tangent).
pub(crate) fn sample_at_knots(paths: &[RootPath], knots: &[f64], reduced: &Reduced, prepared: &Prepared) -> AtKnots {
    // In blocks of knots: the rows written for one root are still in cache for the next.
    const BLOCK: usize = 128;
    let n = reduced.start.len();
    let mut positions = vec![vec![C64::new(0.0, 0.0); n]; knots.len()];
    let mut tangents = positions.clone();
    positions
        .par_chunks_mut(BLOCK)
        .zip(tangents.par_chunks_mut(BLOCK))
        .enumerate()
        .for_each(|(b, (p, t))| {
            let mus = &knots[b * BLOCK..b * BLOCK + p.len()];
            for (path, &agent) in paths.iter().zip(&reduced.moving_agents) {
                let mut cursor = Cursor::from(path, mus[0]);
                for ((p, t), &mu) in p.iter_mut().zip(t.iter_mut()).zip(mus) {
                    (p[agent], t[agent]) = cursor.at(path, mu);
                }
            }
            for p in p.iter_mut() {
                for (&(agent, _), &z) in reduced.fixed.iter().zip(&prepared.fixed) {
                    p[agent] = z;
                }
            }
        });
    AtKnots { positions, tangents }
}

/// The smallest distance between two roots (moving or fixed) at any of the knots (an
/// upper bound on the separation along the path), by the verifier's sweep over
/// successive knots.
fn knot_separation(paths: &[RootPath], knots: &[f64], fixed: &[C64]) -> f64 {
    let mut cursors: Vec<Cursor> = paths.iter().map(|p| Cursor::from(p, knots[0])).collect();
    let points = |k: usize| -> Vec<[f64; 2]> {
        let moving = paths.iter().zip(&mut cursors).map(|(p, c)| c.at(p, knots[k]).0);
        moving.chain(fixed.iter().copied()).map(|z| [z.re, z.im]).collect()
    };
    crate::geometry::closest_pair_over(knots.len(), points).map_or(f64::INFINITY, |c| c.3)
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

/// Evaluates a root's path at increasing μ in amortised O(1).
#[derive(Default)]
struct Cursor {
    piece: usize,
}

impl Cursor {
    /// A cursor for increasing μ from `mu` on.
    fn from(p: &RootPath, mu: f64) -> Cursor {
        let last = p.knots.len() - 1;
        Cursor {
            piece: p.knots.partition_point(|&k| k <= mu).saturating_sub(1).min(last.saturating_sub(1)),
        }
    }

    fn at(&mut self, p: &RootPath, mu: f64) -> (C64, C64) {
        let last = p.knots.len() - 1;
        if mu < p.knots[0] || mu >= p.knots[last] {
            return p.outside(mu);
        }
        while p.knots[self.piece + 1] <= mu {
            self.piece += 1;
        }
        p.on_piece(self.piece, mu)
    }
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
            let Some(full) = Tube::of(&l, centre, nearest, f64::INFINITY, f64::INFINITY, f64::INFINITY) else { return Ok(()) };
            let enough = fraction * full.reach;
            let short = Tube::of(&l, centre, nearest, f64::INFINITY, enough, enough).expect("a shorter tube exists");
            prop_assert_eq!(short.reach, enough, "searched up to the reach wanted");
            for tube in [full, short] {
                prop_assert!(tube.holds(root, tube.reach, 0.0), "the tube misses its own root");
                for k in 0..=8 {
                    let tau = tube.reach * k as f64 / 8.0;
                    let inside = all_roots(&a, &b, gamma, (mu + tau).exp())
                        .into_iter()
                        .filter(|&r| tube.holds(r, tube.reach, 0.0))
                        .count();
                    prop_assert_eq!(inside, 1, "at τ = {} of reach {}", tau, tube.reach);
                }
            }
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
                let Some(tube) = Tube::of(&l, root, nearest, f64::INFINITY, f64::INFINITY, f64::INFINITY) else {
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
