//! The per-root certificate: one O(n) pass gives φ and its Taylor bounds at a point,
//! from which an isolating disc (Rouché) and a tube along the path are built.

use super::super::kernel::{root_pass, Endpoints};
use super::super::problem::abs;
use num_complex::Complex64 as C64;
use std::f64::consts::{PI, TAU};

/// Inequalities of the certificate must hold with this factor to spare (the sums
/// behind them are computed in floating point).
pub(crate) const SAFETY: f64 = 0.99;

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
    /// The second-nearest start or goal point (the nearest if there is none).
    pub second: EndPoint,
    /// Its distance.
    pub d1: f64,
    /// Distance of the second-nearest start or goal point.
    pub d2: f64,
    /// Σ 1/|z - p|² over all start and goal points but the nearest.
    pub s2_rest: f64,
    /// An upper bound on Σ 1/|z - p|³ over all start and goal points but the nearest.
    pub s3_rest: f64,
    /// Σ 1/|z - p|⁴ over the same points.
    pub s4_rest: f64,
}

impl EndPoint {
    /// The point's code for [`root_pass`]: 2k for a_k, 2k + 1 for b_k.
    pub(crate) fn code(self) -> usize {
        match self {
            EndPoint::Start(k) => 2 * k,
            EndPoint::Goal(k) => 2 * k + 1,
        }
    }
}

impl Local {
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
        if abs(half) <= 0.5 {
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
    let second = if pass.second % 2 == 0 {
        EndPoint::Start(pass.second / 2)
    } else {
        EndPoint::Goal(pass.second / 2)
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
        second,
        d1: pass.nearest_q.sqrt(),
        d2: pass.second_q.sqrt(),
        s2_rest: pass.s2_rest,
        s3_rest: pass.s3_rest,
        s4_rest: pass.s4_rest,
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
    let g1 = abs(l.g1);
    let g2 = abs(l.g2);
    let r = abs(l.residual);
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
    let e1 = abs(e1);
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
    /// The coordinate ξ.
    coordinate: Coordinate,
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

/// The conformal coordinate ξ of a [`Tube`].
#[derive(Clone, Copy, Debug)]
enum Coordinate {
    /// ζ itself.
    Plane,
    /// `ln(ζ - p)` about a start or goal point p.
    Point(C64),
    /// `ln((ζ - b)/(ζ - a))` about a start point a and a goal point b next to each
    /// other: the root going from a to b moves nearly linearly in ξ (the two points'
    /// factors of the homotopy are exactly `e^ξ`), along Im ξ = π, where ζ lies
    /// between them.
    Pair { start: C64, goal: C64 },
}

impl Coordinate {
    /// ξ at z, on the branch nearest `near` (imaginary part within π of `near`'s), and
    /// a bound on |ξ(z') - ξ(z)| for |z' - z| ≤ `error` (∞ if the disc reaches a point).
    fn at(&self, z: C64, near: C64, error: f64) -> (C64, f64) {
        let branch = |xi: C64| xi - C64::new(0.0, TAU * ((xi.im - near.im) / TAU).round());
        match *self {
            Coordinate::Plane => (z, error),
            Coordinate::Point(p) => {
                let q = z - p;
                (branch(q.ln()), error / (abs(q) - error).max(0.0))
            }
            Coordinate::Pair { start, goal } => {
                let (qa, qb) = (z - start, z - goal);
                // |dξ/dz| = |b - a| / (|z - a| |z - b|), bounded over the disc.
                let bound = abs(goal - start) * error / ((abs(qa) - error).max(0.0) * (abs(qb) - error).max(0.0));
                (branch((qb / qa).ln()), bound)
            }
        }
    }
}

/// How far in ξ from ξ_c a tube about a pair of points is searched: W has no other
/// bound along the path (the two points are at Re ξ = ±∞).
const PAIR_CLEAR: f64 = 64.0;

/// Margins tried for a tube: a wide one where the Taylor remainder limits the length,
/// narrower ones where the nearest start or goal point does (each needs `m < π`).
const TUBE_MARGINS: [f64; 4] = [0.98 * PI, 0.5 * PI, 0.25 * PI, 0.125 * PI];

/// The best (margin, reach) over [`TUBE_MARGINS`] with a reach beyond `floor` (the
/// reach of a tube already at hand; `None` if no margin passes it): `clear` is the
/// largest distance in w from φ(c) that W's bounding disc may reach, `r = |φ(c)|`, and
/// `ok(step, margin)` is the remainder condition (which only fails more as the step
/// grows). A reach of `enough` is not searched beyond: the widest margin that reaches
/// it is taken.
fn longest_tube(clear: f64, r: f64, enough: f64, floor: f64, ok: impl Fn(f64, f64) -> bool) -> Option<(f64, f64)> {
    let mut best: Option<(f64, f64)> = None;
    for margin in TUBE_MARGINS {
        // The step at which W's farthest corner (-Δ - m, ±m), |w| ≤ corner + r from
        // φ(c), reaches `clear`.
        let corner = clear - r;
        let cleared = (corner * corner - margin * margin).max(0.0).sqrt() - margin;
        // A margin that cannot reach past the best so far is not searched.
        let best_reach = best.map_or(floor, |b| b.1);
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
            let (mut lo, mut hi) = (best_reach, far);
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

/// The bound κ of a tube about a pair, `|ζ_ξ| ≤ Lκ` (see [`Tube::about_pair`]), for
/// ξ with Re ξ in `[lo, hi]` and `|Im ξ - π| ≤ width ≤ π/2`: `1/(2 (cosh x + cos w))`
/// is largest where x comes closest to 0 and w is widest (cos w ≥ 1 - w²/2, and
/// cos w ≥ 0 on the strip).
pub(super) fn pair_kappa(lo: f64, hi: f64, width: f64) -> f64 {
    let cosh_x = if lo <= 0.0 && hi >= 0.0 {
        1.0
    } else {
        lo.abs().min(hi.abs()).cosh()
    };
    0.5 / (cosh_x + (1.0 - 0.5 * width * width).max(0.0))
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
    ///
    /// `pair`, the start and the goal point when the nearest two are one of each, adds
    /// the tube in `ln((ζ - b)/(ζ - a))` ([`Self::about_pair`]), and the longest of
    /// the three is taken. The pair's tube is built first: it is the longest at most
    /// knots of a waypoint leg, and the others then search only the margins that could
    /// pass it.
    pub(crate) fn of(l: &Local, centre: C64, nearest: C64, pair: Option<(C64, C64)>, cap: f64, wanted: f64, enough: f64) -> Option<Tube> {
        // Each search after the first returns only a tube longer than the best so far
        // (its floor), so `or` keeps the longest.
        let reach = |t: Option<Tube>| t.map_or(0.0, |t| t.reach);
        let Some((start, goal)) = pair else {
            let plain = Self::plain(l, centre, nearest, cap, enough, 0.0);
            if reach(plain) >= wanted {
                return plain;
            }
            return Self::about_nearest(l, centre, nearest, cap, enough, reach(plain)).or(plain);
        };
        let mut best = Self::about_pair(l, centre, start, goal, cap, enough, 0.0);
        if reach(best) < enough {
            best = Self::about_nearest(l, centre, nearest, cap, enough, reach(best)).or(best);
        }
        if reach(best) < enough {
            best = Self::plain(l, centre, nearest, cap, enough, reach(best)).or(best);
        }
        best
    }

    /// The tube in ζ. |φ'''| on W is bounded by `2/dist(p, W)³` for the nearest point p
    /// (its exact distance from the rectangle, which may pass it by) and by
    /// `2 Σ 1/(|q - c| - δ)³` for the others (all at least the second-nearest distance
    /// from c): W is long where φ is nearly linear along it.
    fn plain(l: &Local, centre: C64, nearest: C64, cap: f64, enough: f64, floor: f64) -> Option<Tube> {
        let (g1, g2, r, d2) = (abs(l.g1), abs(l.g2), abs(l.residual), l.d2);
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
        let (margin, reach) = longest_tube(SAFETY * d2.min(cap) * g1, r, enough, floor, ok)?;
        Some(Tube {
            coordinate: Coordinate::Plane,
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
    /// W must keep clear of the other points, and |Im(ξ - ξ_c)| < π on W makes ξ ↦ ζ
    /// one-to-one on it (W is long along the root's path, the real axis of w, and
    /// narrow across it: its bounding disc may be far wider than π).
    fn about_nearest(l: &Local, centre: C64, nearest: C64, cap: f64, enough: f64, floor: f64) -> Option<Tube> {
        let q = centre - nearest;
        let q_abs = abs(q);
        let slope = q * l.g1;
        let (s1, s2, r, d2) = (abs(slope), abs(slope + q * q * l.g2), abs(l.residual), l.d2);
        if !(s1 > 0.0 && s1.is_finite() && q_abs > 0.0 && cap > 0.0) {
            return None;
        }
        // φ = σ ln(ζ - p) + ψ: σ = -1 for a start point, +1 for a goal point.
        let rest_slope = match l.nearest {
            EndPoint::Start(_) => l.g1 + l.nearest_inv,
            EndPoint::Goal(_) => l.g1 - l.nearest_inv,
        };
        let rest_slope = abs(rest_slope);
        // W's largest |Im(ξ - ξ_c)|, at a corner (ξ - ξ_c = (w - φ(c))/Φ'(ξ_c)).
        let turn = slope.inv();
        let across = |step: f64, margin: f64| {
            [
                C64::new(-step - margin, margin),
                C64::new(-step - margin, -margin),
                C64::new(margin, margin),
                C64::new(margin, -margin),
            ]
            .iter()
            .map(|&w| ((w - l.residual) * turn).im.abs())
            .fold(0.0, f64::max)
        };
        let ok = |step: f64, margin: f64| {
            let delta = (corner(step, margin) + r) / s1;
            let grown = delta.exp();
            let reach = q_abs * (grown - 1.0);
            let rest = 1.0 - reach / d2;
            if !(across(step, margin) < SAFETY * PI && reach < SAFETY * cap && rest > 0.0 && r < margin) {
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
        // the other points).
        let clear = (SAFETY * d2.min(cap) / q_abs).ln_1p() * s1;
        let (margin, reach) = longest_tube(clear, r, enough, floor, ok)?;
        Some(Tube {
            coordinate: Coordinate::Point(nearest),
            centre: q.ln(),
            residual: l.residual,
            slope,
            margin,
            reach,
            speed: abs(l.g1),
        })
    }

    /// The tube in ξ = ln((ζ - b)/(ζ - a)) for a start point a and a goal point b, the
    /// nearest two: φ = ξ + ψ(ζ) with ψ the other points' terms, and, with u = e^ξ,
    /// `ζ(ξ) = (b - a u)/(1 - u)`, `ζ_ξ = (b - a) u/(1 - u)²`,
    /// `ζ_ξξ = ζ_ξ (1 + u)/(1 - u)` and `ζ_ξξξ = ζ_ξ ((1 + u)² + 2u)/(1 - u)²`. On
    /// |Im ξ - π| ≤ w ≤ π/2, Re u ≤ 0, so |1 + u| ≤ |1 - u|, |1 - u| ≥ 1 and
    /// `|1 - u|² ≥ 1 + 2 e^x cos w + e^{2x}` (x = Re ξ): ζ lies within L = |b - a| of
    /// both points and, with `κ = |u|/|1 - u|² ≤ 1/(2 (cosh x + cos w))`, the first three
    /// derivatives of ζ are at most Lκ, Lκ and Lκ(1 + 2κ): small next to either
    /// point (|x| large); the strip holds no pole of ζ and ξ ↦ ζ is one to one on it. So
    /// `Φ''' = ψ''' ζ_ξ³ + 3 ψ'' ζ_ξ ζ_ξξ + ψ' ζ_ξξξ` is bounded on W through the other
    /// points' sums (the nearest two's terms taken out, every other point at least
    /// `(s4_rest - 1/d2⁴)^{-1/4}` from c, as one term is at most the sum; ζ on W
    /// within the lens and within |ξ - ξ_c| Lκ of c; ψ' and ψ'' also through their
    /// values at c and |ψ'''|, where that is smaller), and W may
    /// be as long in Re ξ as the remainder allows: a and b themselves are at
    /// Re ξ = ±∞. For a root going from its start point to a goal point next to it (a
    /// waypoint leg) the tube spans much of the move in one step.
    pub(super) fn about_pair(l: &Local, centre: C64, start: C64, goal: C64, cap: f64, enough: f64, floor: f64) -> Option<Tube> {
        let (qa, qb) = (centre - start, centre - goal);
        let span = abs(goal - start);
        // dζ/dξ and d²ζ/dξ² at c.
        let zeta1 = qa * qb / (goal - start);
        let zeta2 = zeta1 * (qa + qb) / (goal - start);
        let slope = l.g1 * zeta1;
        let (s1, s2, r) = (abs(slope), abs(l.g2 * zeta1 * zeta1 + l.g1 * zeta2), abs(l.residual));
        if !(s1 > 0.0 && s1.is_finite() && s2.is_finite() && span > 0.0 && cap > 0.0) {
            return None;
        }
        let xi_c = {
            let xi = (qb / qa).ln();
            if xi.im < 0.0 {
                xi + C64::new(0.0, TAU)
            } else {
                xi
            }
        };
        // The other points' sums: the second-nearest's term taken out of each, plus a
        // rounding allowance (the sum's terms may dwarf what is left), so that each
        // stays an upper bound.
        let d2 = l.d2;
        let others = |sum: f64, own: f64| (sum - own).max(0.0) + 1e-10 * sum;
        let s2_others = others(l.s2_rest, d2.powi(-2));
        let s3_others = others(l.s3_rest, d2.powi(-3));
        let s4_others = others(l.s4_rest, d2.powi(-4));
        // Every other point's term is at most their sum: in the fourth powers (dominated
        // by the nearest few) and in the squares, a bound on the third-nearest distance.
        let beyond = |sum: f64, power: f64| if sum > 0.0 { sum.powf(-1.0 / power) } else { f64::INFINITY };
        let d3 = d2.max(beyond(s4_others, 4.0).max(beyond(s2_others, 2.0)));
        // ζ on the lens is within this of c.
        let lens = abs(qa).min(abs(qb)) + span;
        // ψ'(c) is φ'(c) less the two points' terms 1/(c - b) - 1/(c - a), and ψ''(c)
        // is φ''(c) less 1/(c - a)² - 1/(c - b)²; each with a rounding allowance (the
        // two points' terms may dwarf what is left).
        let all_squares = l.s2_rest + 1.0 / (l.d1 * l.d1);
        let (ia, ib) = (qa.inv(), qb.inv());
        let psi1 = abs(l.g1 - ib + ia);
        let psi2 = abs(l.g2 - ia * ia + ib * ib) + 1e-10 * all_squares;
        // The bound on |Φ'''| over W, with κ bounding |ζ_ξ|/L on W (at most 1/2) and ζ
        // on W within `spread` of c; `None` if W may reach another point.
        let m3 = |kappa: f64, spread: f64| {
            let rest = 1.0 - spread / d3;
            if !(spread < SAFETY * cap && rest > 0.0) {
                return None;
            }
            let inv_rest = 1.0 / rest;
            // |ψ'''| ≤ 2 Σ 1/|ζ - p|³, with |ζ - p| ≥ rest |c - p|.
            let b3 = 2.0 * s3_others * inv_rest * inv_rest * inv_rest;
            // |ψ''| term by term, or from ψ''(c) and |ψ'''| (the other points' terms
            // cancel in part: a row of points on one side of c nearly sums to zero).
            let b2 = (s2_others * inv_rest * inv_rest).min(psi2 + spread * b3);
            // |ψ'(ζ) - ψ'(c)| ≤ Σ |ζ - c| / (|ζ - p| |c - p|), or to second order.
            let b1 = (psi1 + spread * s2_others * inv_rest).min(psi1 + spread * psi2 + 0.5 * spread * spread * b3);
            // |ζ_ξ| and |ζ_ξξ| are at most Lκ, |ζ_ξξξ| at most Lκ(1 + 2κ).
            let d1 = span * kappa;
            Some(b3 * d1 * d1 * d1 + 3.0 * b2 * d1 * d1 + b1 * d1 * (1.0 + 2.0 * kappa))
        };
        let turn = slope.inv();
        // ξ at w = x + iy of W is base + x turn + y i turn: the corners (-Δ - m, ±m) and
        // (m, ±m) span Re ξ and Im ξ by |m Im turn| and |m Re turn| about the ends of
        // the centre line.
        let base = xi_c - l.residual * turn;
        let ok = |step: f64, margin: f64| {
            if !(r < margin) {
                return false;
            }
            let (back, ahead) = (base + turn * (-step - margin), base + turn * margin);
            let (across_re, across_im) = (margin * turn.im.abs(), margin * turn.re.abs());
            // W's widest departure from Im ξ = π.
            let width = (back.im - PI).abs().max((ahead.im - PI).abs()) + across_im;
            let (lo, hi) = (back.re.min(ahead.re) - across_re, back.re.max(ahead.re) + across_re);
            if !(width < SAFETY * 0.5 * PI && lo <= hi) {
                return false;
            }
            let kappa = pair_kappa(lo, hi, width);
            let delta = (corner(step, margin) + r) / s1;
            // |ζ(ξ) - c| ≤ |ξ - ξ_c| sup |dζ/dξ| along the segment, which W holds.
            let spread = lens.min(delta * span * kappa);
            m3(kappa, spread).is_some_and(|m3| 0.5 * delta * delta * s2 + delta * delta * delta * m3 / 6.0 < SAFETY * margin)
        };
        // Searched within PAIR_CLEAR of ξ_c (far longer than any step the tracker takes).
        let (margin, reach) = longest_tube(PAIR_CLEAR * s1, r, enough, floor, ok)?;
        Some(Tube {
            coordinate: Coordinate::Pair { start, goal },
            centre: xi_c,
            residual: l.residual,
            slope,
            margin,
            reach,
            speed: abs(l.g1),
        })
    }

    /// Whether the tube is in ln(ζ - p): the root then moves as e^{±μ} about p.
    pub(crate) fn about_point(&self) -> bool {
        matches!(self.coordinate, Coordinate::Point(_))
    }

    /// The start and the goal point of a tube in `ln((ζ - b)/(ζ - a))`.
    pub(crate) fn pair(&self) -> Option<(C64, C64)> {
        match self.coordinate {
            Coordinate::Pair { start, goal } => Some((start, goal)),
            _ => None,
        }
    }

    /// Whether a point within `error` of z is inside the tube of a step `step ≤ reach`.
    pub(crate) fn holds(&self, z: C64, step: f64, error: f64) -> bool {
        // On the branch next to the centre's.
        let (xi, error) = self.coordinate.at(z, self.centre, error);
        let w = self.residual + self.slope * (xi - self.centre);
        let inner = self.margin - abs(self.slope) * error;
        step <= self.reach && w.re > -step - inner && w.re < inner && w.im.abs() < inner
    }
}
