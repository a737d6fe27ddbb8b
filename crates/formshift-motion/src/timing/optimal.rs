//! The fastest rest-to-rest time law under speed and acceleration limits shared by
//! every agent (reachability analysis over a grid in s, TOPP-RA style).
//!
//! All agents follow one parameter s. With x = ṡ² and u = s̈, agent k's speed is
//! |x_k'(s)| √x and its acceleration x_k''(s) x + x_k'(s) u: at each grid point s_i the
//! limits are |x_k'|² x ≤ v² and |c_k x + d_k u| ≤ a (c = x'', d = x'), solved exactly
//! per stage (for fixed x the second is an interval of u per agent, no polygon needed).
//! The backward pass computes the largest x_i from which rest at s = 1 is reachable;
//! the forward pass accelerates as hard as that allows. Between grid points the
//! constraints are checked by the verifier over continuous time, and the law is slowed
//! uniformly (speed by 1/k, acceleration by 1/k²) until it passes: the result is
//! admissible, and its duration is reported beside the grid optimum.

use super::{LawShape, TimeLaw};
use crate::path::{GroupPath, Point};
use rayon::prelude::*;

/// Per-agent limits (Euclidean norms); `f64::INFINITY` for none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Largest speed of any agent.
    pub max_speed: f64,
    /// Largest acceleration of any agent.
    pub max_accel: f64,
}

/// Why no time law.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OptimalError {
    /// Neither limit is finite and positive.
    #[error("give at least one finite, positive limit (max_speed or max_accel)")]
    NoLimits,
    /// The path cannot be run at all under the limits.
    #[error("the path cannot be run under these limits: at s = {s:.6} no positive speed is admissible")]
    Stuck {
        /// Where.
        s: f64,
    },
    /// The law found is not a valid time law (its duration out of range, say).
    #[error("the fastest law under these limits is not usable: {0}")]
    Unusable(#[from] super::TimeLawError),
}

/// The grid solution.
#[derive(Clone, Debug, PartialEq)]
pub struct GridLaw {
    /// The law (tabulated).
    pub law: TimeLaw,
    /// Grid points s_i = i / N: N + 1 of them.
    pub grid: usize,
}

/// Per-stage data. Each acceleration term |c x + d u| ≤ a is kept as |d|², c·d,
/// |c × d|² (= |c|²|d|² − (c·d)²) and |c|². A stage (interval [s_i, s_{i+1}] with u
/// constant) holds the terms at s_i and, with x_{i+1} = x + 2hu, those at s_{i+1}:
/// |c' x + (d' + 2h c') u| ≤ a, and the speed limit there as a bound on u.
struct Stage {
    dd: Vec<f64>,
    cd: Vec<f64>,
    cross: Vec<f64>,
    cc: Vec<f64>,
    /// 1/|d|², NaN where d = 0 (`f64::max`/`min` ignore NaN: such a term bounds no u).
    inv_dd: Vec<f64>,
    x_max: f64,
    /// Speed at s_{i+1}: |d'|² (x + 2hu) ≤ v², as u ≤ (x_cap − x) / (2h).
    next_x_cap: f64,
    h: f64,
}

/// Every agent's (x', x'') at one s.
type Jets<const D: usize> = Vec<(Point<D>, Point<D>)>;

impl Stage {
    /// The stage on [s, next] (or the last point), evaluating the path just inside the
    /// interval at both ends (derivatives may jump at breakpoints).
    #[cfg(test)]
    fn new<const D: usize, P: GroupPath<D>>(path: &P, s: f64, next: Option<f64>, limits: &Limits) -> Stage {
        let n = path.agent_count();
        let h = next.map_or(0.0, |e| e - s);
        let inside = 1e-9 * h;
        let mut own = Vec::with_capacity(n);
        path.derivatives_into(s + inside, &mut own);
        let next = next.map(|e| {
            let mut jets = Vec::with_capacity(n);
            path.derivatives_into(e - inside, &mut jets);
            (e, jets)
        });
        Stage::from_jets(&own, next.as_ref().map(|(e, j)| (*e, j.as_slice())), s, limits)
    }

    /// The stage from the jets at its left end and, unless it is the last point, at
    /// its right end `e`.
    fn from_jets<const D: usize>(
        own: &[(Point<D>, Point<D>)],
        next: Option<(f64, &[(Point<D>, Point<D>)])>,
        s: f64,
        limits: &Limits,
    ) -> Stage {
        let n = own.len();
        let (mut dd, mut cd, mut cross, mut cc) = (
            Vec::with_capacity(2 * n),
            Vec::with_capacity(2 * n),
            Vec::with_capacity(2 * n),
            Vec::with_capacity(2 * n),
        );
        let dot = |a: &Point<D>, b: &Point<D>| (0..D).map(|i| a[i] * b[i]).sum::<f64>();
        let mut speed2: f64 = 0.0;
        let mut push = |c: &Point<D>, d: &Point<D>| {
            let (a, b, e) = (dot(d, d), dot(c, d), dot(c, c));
            dd.push(a);
            cd.push(b);
            cross.push((e * a - b * b).max(0.0));
            cc.push(e);
            a
        };
        let h = next.map_or(0.0, |(e, _)| e - s);
        for (d, c) in own {
            speed2 = speed2.max(push(c, d));
        }
        let mut next_speed2: f64 = 0.0;
        if let Some((_, jets)) = next {
            for (d, c) in jets {
                next_speed2 = next_speed2.max(dot(d, d));
                let shifted: Point<D> = std::array::from_fn(|i| d[i] + 2.0 * h * c[i]);
                push(c, &shifted);
            }
        }
        let v = limits.max_speed;
        let next_x_cap = if v.is_finite() && next_speed2 > 0.0 {
            v * v / next_speed2
        } else {
            f64::INFINITY
        };
        let v = limits.max_speed;
        let mut x_max = if v.is_finite() && speed2 > 0.0 {
            v * v / speed2
        } else {
            f64::INFINITY
        };
        // With u free, |c x + d u| ≤ a needs |c × d| x ≤ a |d| (and |c| x ≤ a where d = 0).
        let a = limits.max_accel;
        if a.is_finite() {
            // Past these x some term admits no u at all (the next point's terms too:
            // then the margin below is defined on all of [0, x_max]).
            for k in 0..dd.len() {
                let bound = if dd[k] > 0.0 {
                    if cross[k] > 0.0 {
                        a * dd[k].sqrt() / cross[k].sqrt()
                    } else {
                        f64::INFINITY
                    }
                } else if cc[k] > 0.0 {
                    a / cc[k].sqrt()
                } else {
                    f64::INFINITY
                };
                x_max = x_max.min(bound);
            }
        }
        let inv_dd = dd.iter().map(|&v| if v > 0.0 { 1.0 / v } else { f64::NAN }).collect();
        Stage {
            inv_dd,
            dd,
            cd,
            cross,
            cc,
            x_max,
            next_x_cap,
            h,
        }
    }

    /// The feasibility margin at x with `next` the controllable bound at s_{i+1}:
    /// g(x) = min(u_hi, (next − x)/2h) − max(u_lo, −x/2h) and g'(x), where
    /// [u_lo, u_hi] is [`Self::u_range`]. x is controllable iff g(x) ≥ 0. Each upper
    /// bound on u is concave in x (√(A − Bx²) is) and each lower bound convex, so g is
    /// concave: a chord between two points lies below it, a tangent above. `None` where
    /// some term admits no u (beyond x_max).
    fn margin(&self, x: f64, a: f64, next: f64) -> Option<(f64, f64)> {
        // The same arithmetic as `u_range` and the backward test, so that both agree
        // on which side of the boundary a point lies.
        let two_h = 2.0 * self.h;
        let (mut hi, mut dhi) = ((next - x) / two_h, -1.0 / two_h);
        if self.next_x_cap.is_finite() {
            let cap = (self.next_x_cap - x) / two_h;
            if cap < hi {
                hi = cap;
            }
        }
        let (mut lo, mut dlo) = (-x / two_h, -1.0 / two_h);
        if a.is_finite() {
            let (a2, x2) = (a * a, x * x);
            for k in 0..self.dd.len() {
                let dd = self.dd[k];
                if dd == 0.0 {
                    if self.cc[k] * x2 > a2 {
                        return None;
                    }
                    continue;
                }
                let cross = self.cross[k];
                let disc = dd * a2 - x2 * cross;
                if disc < 0.0 {
                    return None;
                }
                let root = disc.sqrt();
                let inv = self.inv_dd[k];
                let centre = -self.cd[k] * x;
                // d root / dx = −x cross / root (−∞ at the ellipse's end).
                let slope = if root > 0.0 {
                    x * cross / root
                } else if x * cross > 0.0 {
                    f64::INFINITY
                } else {
                    0.0
                };
                let up = (centre + root) * inv;
                if up < hi {
                    hi = up;
                    dhi = (-self.cd[k] - slope) * inv;
                }
                let down = (centre - root) * inv;
                if down > lo {
                    lo = down;
                    dlo = (-self.cd[k] + slope) * inv;
                }
            }
        }
        Some((hi - lo, dhi - dlo))
    }

    /// The largest controllable x ≤ top given `next`, to 1e-10 relative, on the safe
    /// side. Newton's method from the infeasible end (a tangent of the concave margin
    /// lies above it, so its root is still infeasible) and the chord from the feasible
    /// end (below it, so its root is feasible) close in from both sides.
    fn largest_controllable(&self, top: f64, a: f64, next: f64) -> f64 {
        let feasible = |m: Option<(f64, f64)>| m.is_some_and(|(g, _)| g >= 0.0);
        let at_top = self.margin(top, a, next);
        if feasible(at_top) {
            return top;
        }
        let (mut lo, mut g_lo) = (0.0f64, self.margin(0.0, a, next).map_or(0.0, |m| m.0.max(0.0)));
        let (mut hi, mut at_hi) = (top, at_top);
        // Start near the next stage's bound: the sets vary smoothly along the grid.
        let guess = next.min(top);
        for probe in [0.97 * guess, 1.03 * guess] {
            if probe > lo && probe < hi {
                let m = self.margin(probe, a, next);
                if feasible(m) {
                    (lo, g_lo) = (probe, m.map_or(0.0, |m| m.0));
                } else {
                    (hi, at_hi) = (probe, m);
                    break;
                }
            }
        }
        for _ in 0..100 {
            if hi - lo <= 1e-10 * hi {
                break;
            }
            // Far apart (the top of an unbounded x, say 1e150, above a bound near 1),
            // a Newton step from `hi` cancels to nothing: halve the range's logarithm.
            let newton = if hi > 1e6 * lo.max(f64::MIN_POSITIVE) {
                (lo.max(hi * 1e-300) * hi).sqrt()
            } else {
                match at_hi {
                    Some((g, dg)) if dg < 0.0 && dg.is_finite() => hi - g / dg,
                    _ => 0.5 * (lo + hi),
                }
            };
            let c = if newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
            let m = self.margin(c, a, next);
            if feasible(m) {
                (lo, g_lo) = (c, m.map_or(0.0, |m| m.0));
            } else {
                (hi, at_hi) = (c, m);
            }
            if let Some((g_hi, _)) = at_hi {
                let chord = lo + (hi - lo) * g_lo / (g_lo - g_hi);
                if chord > lo && chord < hi && hi - lo > 1e-10 * hi {
                    let m = self.margin(chord, a, next);
                    if feasible(m) {
                        (lo, g_lo) = (chord, m.map_or(0.0, |m| m.0));
                    } else {
                        (hi, at_hi) = (chord, m);
                    }
                }
            }
        }
        lo
    }

    /// The interval of u admissible at x (empty when lo > hi).
    fn u_range(&self, x: f64, a: f64) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        if self.next_x_cap.is_finite() && self.h > 0.0 {
            hi = (self.next_x_cap - x) / (2.0 * self.h);
        }
        if !a.is_finite() {
            return (lo, hi);
        }
        let a2 = a * a;
        let x2 = x * x;
        // One pass without early exits (it vectorises): a negative discriminant or an
        // excess where d = 0 marks the interval empty.
        let mut empty = false;
        for k in 0..self.dd.len() {
            let dd = self.dd[k];
            let disc = dd * a2 - x2 * self.cross[k];
            empty |= disc < 0.0 || (dd == 0.0 && self.cc[k] * x2 > a2);
            let root = disc.max(0.0).sqrt();
            let inv = self.inv_dd[k];
            let centre = -self.cd[k] * x;
            lo = lo.max((centre - root) * inv);
            hi = hi.min((centre + root) * inv);
        }
        if empty {
            (1.0, -1.0)
        } else {
            (lo, hi)
        }
    }
}

/// The time-optimal law of `path` on a grid of `grid` intervals in s, for the limits
/// at the grid points (before the continuous-time check; see [`admissible_law`]).
pub fn grid_optimal_law<const D: usize, P: GroupPath<D> + Sync>(path: &P, limits: &Limits, grid: usize) -> Result<GridLaw, OptimalError> {
    let (v, a) = (limits.max_speed, limits.max_accel);
    let valid = |x: f64| x.is_finite() && x > 0.0;
    if !valid(v) && !valid(a) {
        return Err(OptimalError::NoLimits);
    }
    let limits = Limits {
        max_speed: if valid(v) { v } else { f64::INFINITY },
        max_accel: if valid(a) { a } else { f64::INFINITY },
    };
    // Uniform points plus the path's own breakpoints (where its derivatives jump).
    let mut points: Vec<f64> = (0..=grid.max(2)).map(|i| i as f64 / grid.max(2) as f64).collect();
    points.extend(path.breakpoints().into_iter().filter(|&b| b > 0.0 && b < 1.0));
    points.sort_by(f64::total_cmp);
    points.dedup_by(|a, b| (*a - *b).abs() <= 1e-12);
    let points = refine(path, points, grid.max(2));
    let n_grid = points.len() - 1;
    let stages = build_stages(path, &points, &limits);
    let a = limits.max_accel;
    // With no speed limit, x along a straight stretch is bounded by the backward pass
    // alone; keep it finite, and its square too (the margin squares x: at 1e300 that
    // overflows, ∞ × 0 is NaN, and the acceleration terms silently bound nothing).
    let cap = 1e150;
    // Backward: b[i] = largest x_i from which x_N = 0 is reachable.
    let mut b = vec![0.0; n_grid + 1];
    for i in (0..n_grid).rev() {
        let st = &stages[i];
        b[i] = st.largest_controllable(st.x_max.min(cap), a, b[i + 1]);
    }
    // Forward: as fast as the controllable sets allow.
    let mut x = vec![0.0; n_grid + 1];
    for i in 0..n_grid {
        let h = stages[i].h;
        let (lo, hi) = stages[i].u_range(x[i], a);
        let reach = (b[i + 1] - x[i]) / (2.0 * h);
        let u = hi.min(reach).max(lo.min(reach));
        x[i + 1] = (x[i] + 2.0 * h * u).clamp(0.0, b[i + 1]);
    }
    x[n_grid] = 0.0;
    let mut t = vec![0.0; n_grid + 1];
    for i in 0..n_grid {
        let speed = x[i].sqrt() + x[i + 1].sqrt();
        if !(speed > 0.0) {
            return Err(OptimalError::Stuck { s: points[i] });
        }
        t[i + 1] = t[i] + 2.0 * stages[i].h / speed;
    }
    let duration = t[n_grid];
    Ok(GridLaw {
        law: TimeLaw::try_new(
            LawShape::Tabulated {
                s: points,
                t,
                rate: x.iter().map(|v| v.sqrt()).collect(),
            },
            duration,
        )?,
        grid: n_grid,
    })
}

/// The stages of the grid, in parallel chunks. Derivatives may jump at the path's
/// breakpoints: there each stage reads the path just inside its own interval (one
/// evaluation per side); elsewhere a point's jets serve both stages that share it.
fn build_stages<const D: usize, P: GroupPath<D> + Sync>(path: &P, points: &[f64], limits: &Limits) -> Vec<Stage> {
    let n = path.agent_count();
    let mut breaks = path.breakpoints();
    breaks.sort_by(f64::total_cmp);
    let is_break = |p: f64| {
        let i = breaks.partition_point(|&b| b < p - 1e-9);
        breaks.get(i).is_some_and(|&b| (b - p).abs() <= 1e-9)
    };
    let count = points.len();
    let chunk = count.div_ceil(4 * rayon::current_num_threads().max(1)).max(1);
    let starts: Vec<usize> = (0..count).step_by(chunk).collect();
    let chunks: Vec<Vec<Stage>> = starts
        .par_iter()
        .map(|&first| {
            let last = (first + chunk).min(count);
            let jets_at = |s: f64| -> Jets<D> {
                let mut out = Vec::with_capacity(n);
                path.derivatives_into(s, &mut out);
                out
            };
            let mut stages = Vec::with_capacity(last - first);
            let mut carried: Option<Jets<D>> = None;
            for i in first..last {
                let s = points[i];
                let next = points.get(i + 1).copied();
                let inside = 1e-9 * next.map_or(0.0, |e| e - s);
                let own = match carried.take() {
                    Some(jets) => jets,
                    None => jets_at(if is_break(s) { s + inside } else { s }),
                };
                let stage = match next {
                    Some(e) if is_break(e) => Stage::from_jets(&own, Some((e, &jets_at(e - inside))), s, limits),
                    Some(e) => {
                        let shared = jets_at(e);
                        let stage = Stage::from_jets(&own, Some((e, &shared)), s, limits);
                        carried = Some(shared);
                        stage
                    }
                    None => Stage::from_jets(&own, None, s, limits),
                };
                stages.push(stage);
            }
            stages
        })
        .collect();
    chunks.into_iter().flatten().collect()
}

/// Splits grid intervals over which some agent's x' or x'' changes by more than a
/// small share of its largest value on the path (where the path turns sharply, the
/// limits between grid points would otherwise be far from those at them).
fn refine<const D: usize, P: GroupPath<D> + Sync>(path: &P, points: Vec<f64>, grid: usize) -> Vec<f64> {
    const SHARE: f64 = 0.02;
    const MAX_DEPTH: usize = 10;
    let n = path.agent_count();
    let jets = |s: f64| -> Vec<(Point<D>, Point<D>)> {
        let mut out = Vec::with_capacity(n);
        path.derivatives_into(s, &mut out);
        out
    };
    let norm = |p: &Point<D>| p.iter().map(|x| x * x).sum::<f64>().sqrt();
    let scales = points
        .par_iter()
        .map(|&s| {
            jets(s)
                .iter()
                .fold((0.0f64, 0.0f64), |acc, (d, c)| (acc.0.max(norm(d)), acc.1.max(norm(c))))
        })
        .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
    // x'' is measured against x' where it is (nearly) zero: on a straight path the
    // rounding in x'' is no reason to split.
    let d_scale = scales.0.max(1e-300);
    let c_scale = scales.1.max(1e-9 * d_scale).max(1e-300);
    let change = |a: f64, b: f64| -> f64 {
        let w = 1e-9 * (b - a);
        let (left, right) = (jets(a + w), jets(b - w));
        let mut worst: f64 = 0.0;
        for ((d0, c0), (d1, c1)) in left.iter().zip(&right) {
            let dd: Point<D> = std::array::from_fn(|i| d1[i] - d0[i]);
            let dc: Point<D> = std::array::from_fn(|i| c1[i] - c0[i]);
            worst = worst.max((norm(&dd) / d_scale).max(norm(&dc) / c_scale));
        }
        worst
    };
    let budget = 20 * grid;
    let mut out: Vec<f64> = points
        .windows(2)
        .collect::<Vec<_>>()
        .par_iter()
        .flat_map_iter(|w| {
            let mut pieces = vec![(w[0], w[1], 0usize)];
            let mut kept = Vec::new();
            while let Some((a, b, depth)) = pieces.pop() {
                if depth < MAX_DEPTH && change(a, b) > SHARE {
                    let m = 0.5 * (a + b);
                    pieces.push((m, b, depth + 1));
                    pieces.push((a, m, depth + 1));
                } else {
                    kept.push(a);
                }
            }
            kept
        })
        .collect();
    out.push(1.0);
    out.sort_by(f64::total_cmp);
    out.dedup();
    if out.len() > budget {
        // Keep the grid affordable: thin evenly (the ends stay).
        let stride = out.len().div_ceil(budget);
        let last = *out.last().expect("non-empty");
        out = out.into_iter().step_by(stride).collect();
        if out.last() != Some(&last) {
            out.push(last);
        }
    }
    out
}

/// An admissible law and how it compares with the grid optimum.
#[derive(Clone, Debug, PartialEq)]
pub struct OptimalLaw {
    /// The law: the grid optimum slowed by `slowdown`.
    pub law: TimeLaw,
    /// Duration of the grid optimum (the limits enforced at the grid points only): a
    /// lower bound up to the grid's resolution.
    pub grid_duration: f64,
    /// Time factor k ≥ 1 applied so that the limits hold over continuous time
    /// (speeds scale by 1/k, accelerations by 1/k²).
    pub slowdown: f64,
    /// Grid intervals.
    pub grid: usize,
}

impl OptimalLaw {
    /// Relative gap to the grid optimum: duration / grid duration − 1.
    pub fn gap(&self) -> f64 {
        self.law.duration / self.grid_duration - 1.0
    }
}

/// The grid optimum made admissible over continuous time: `measure(law)` must return
/// certified upper bounds on the maximum speed and acceleration of the path run by
/// `law` (the verifier's); the law is slowed uniformly until both are within the limits.
pub fn admissible_law<const D: usize, P: GroupPath<D> + Sync>(
    path: &P,
    limits: &Limits,
    grid: usize,
    measure: impl Fn(&TimeLaw) -> (f64, f64),
) -> Result<OptimalLaw, OptimalError> {
    let g = grid_optimal_law(path, limits, grid)?;
    let (speed, accel) = measure(&g.law);
    let ratio = |m: f64, limit: f64| if limit.is_finite() && limit > 0.0 { m / limit } else { 0.0 };
    // A margin above rounding so the slowed law's certified figures land inside.
    let k = 1.0f64
        .max(ratio(speed, limits.max_speed))
        .max(ratio(accel, limits.max_accel).sqrt())
        * (1.0 + 1e-9);
    Ok(OptimalLaw {
        law: slowed(&g.law, k)?,
        grid_duration: g.law.duration,
        slowdown: k,
        grid: g.grid,
    })
}

/// What the time-optimal law did, for plan files and summaries.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TimingReport {
    /// Speed limit (`None`: none).
    pub max_speed: Option<f64>,
    /// Acceleration limit (`None`: none).
    pub max_accel: Option<f64>,
    /// Grid intervals in s.
    pub grid: usize,
    /// The grid optimum's duration (limits at the grid points only).
    pub grid_duration: f64,
    /// Uniform slow-down applied for continuous-time admissibility.
    pub slowdown: f64,
    /// The fastest admissible duration found.
    pub minimum_duration: f64,
    /// The duration asked for, if any (the law is slowed to meet it).
    pub requested_duration: Option<f64>,
    /// The law's duration.
    pub duration: f64,
}

/// Default grid intervals of the time-optimal law.
pub const DEFAULT_GRID: usize = 1000;

/// The time-optimal law for `path` under `limits`, slowed to `requested` if given
/// (an error if `requested` is shorter than the minimum): the law and its report.
pub fn plan_law<const D: usize, P: GroupPath<D> + Sync>(
    path: &P,
    limits: &Limits,
    requested: Option<f64>,
    grid: usize,
    measure: impl Fn(&TimeLaw) -> (f64, f64),
) -> Result<(TimeLaw, TimingReport), LawError> {
    let opt = admissible_law(path, limits, grid, measure)?;
    let minimum = opt.law.duration;
    let law = match requested {
        Some(d) if d < minimum => return Err(LawError::TooShort { requested: d, minimum }),
        Some(d) => slowed(&opt.law, d / minimum).map_err(OptimalError::from)?,
        None => opt.law.clone(),
    };
    let finite = |x: f64| (x.is_finite() && x > 0.0).then_some(x);
    let report = TimingReport {
        max_speed: finite(limits.max_speed),
        max_accel: finite(limits.max_accel),
        grid: opt.grid,
        grid_duration: opt.grid_duration,
        slowdown: opt.slowdown,
        minimum_duration: minimum,
        requested_duration: requested,
        duration: law.duration,
    };
    Ok((law, report))
}

/// Why no law within the limits.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LawError {
    /// See [`OptimalError`].
    #[error(transparent)]
    Optimal(#[from] OptimalError),
    /// The requested duration is below the minimum.
    #[error("duration {requested} s is infeasible under the limits: the fastest admissible law takes {minimum:.6} s")]
    TooShort {
        /// Asked for.
        requested: f64,
        /// The minimum feasible duration.
        minimum: f64,
    },
}

/// The same law run k times slower, if that is still a valid law (its duration in range).
pub fn slowed(law: &TimeLaw, k: f64) -> Result<TimeLaw, super::TimeLawError> {
    TimeLaw::try_new(law.shape.clone(), law.duration * k)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::HermitePath;

    /// One agent on a straight line of length `len`, parametrised unevenly in s.
    fn line(len: f64) -> HermitePath<2> {
        HermitePath::try_new(
            vec![0.0, 0.3, 1.0],
            1,
            vec![[0.0, 0.0], [0.2 * len, 0.0], [len, 0.0]],
            vec![[0.5 * len, 0.0], [1.2 * len, 0.0], [0.9 * len, 0.0]],
        )
        .expect("a valid test path")
    }

    fn bang_bang(len: f64, v: f64, a: f64) -> f64 {
        if len >= v * v / a {
            len / v + v / a
        } else {
            2.0 * (len / a).sqrt()
        }
    }

    /// Random agents on random cubic pieces (a deterministic generator).
    fn random_path(n: usize, seed: u64) -> HermitePath<2> {
        let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407) | 1;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let knots = 5;
        HermitePath::try_new(
            (0..knots).map(|i| i as f64 / (knots - 1) as f64).collect(),
            n,
            (0..n * knots).map(|_| [10.0 * next(), 10.0 * next()]).collect(),
            (0..n * knots).map(|_| [20.0 * next(), 20.0 * next()]).collect(),
        )
        .expect("a valid test path")
    }

    #[test]
    fn newton_and_chord_find_what_bisection_finds() {
        // Oracle: plain bisection on the feasibility test (u_range), 200 halvings.
        for seed in 0..6u64 {
            let path = random_path(25, seed);
            let limits = Limits {
                max_speed: 3.0,
                max_accel: 0.5 + seed as f64,
            };
            for i in 0..40 {
                let (s0, s1) = (i as f64 / 40.0, (i + 1) as f64 / 40.0);
                let st = Stage::new(&path, s0, Some(s1), &limits);
                let a = limits.max_accel;
                for next in [0.0, 0.3 * st.x_max, st.x_max] {
                    let top = st.x_max;
                    let feasible = |x: f64| {
                        let (lo, hi) = st.u_range(x, a);
                        lo <= hi && lo <= (next - x) / (2.0 * st.h) && hi >= -x / (2.0 * st.h)
                    };
                    let oracle = if feasible(top) {
                        top
                    } else {
                        let (mut lo, mut hi) = (0.0, top);
                        for _ in 0..200 {
                            let m = 0.5 * (lo + hi);
                            if feasible(m) {
                                lo = m;
                            } else {
                                hi = m;
                            }
                        }
                        lo
                    };
                    let found = st.largest_controllable(top, a, next);
                    assert!(
                        (found - oracle).abs() <= 1e-9 * oracle.max(1e-300),
                        "seed {seed} stage {i} next {next}: {found} vs bisection {oracle}"
                    );
                    assert!(feasible(found), "seed {seed} stage {i}: the result is controllable");
                }
            }
        }
    }

    #[test]
    fn a_straight_line_matches_the_bang_bang_optimum() {
        for (len, v, a) in [(10.0, 2.0, 1.0), (1.0, 5.0, 0.5), (3.0, 1.0, 100.0)] {
            let g = grid_optimal_law(
                &line(len),
                &Limits {
                    max_speed: v,
                    max_accel: a,
                },
                1000,
            )
            .expect("feasible");
            let want = bang_bang(len, v, a);
            assert!(
                (g.law.duration - want).abs() <= 0.01 * want,
                "L = {len}: {} vs closed form {want}",
                g.law.duration
            );
            // The tabulated law is consistent: s(t_of_s(s)) = s, rest at both ends.
            for s in [0.1, 0.5, 0.93] {
                assert!((g.law.s(g.law.t_of_s(s)) - s).abs() < 1e-12, "inverse at {s}");
            }
            assert!(g.law.rate(0.0) == 0.0 && g.law.rate(g.law.duration) == 0.0, "rest to rest");
        }
    }

    /// With an acceleration limit alone, a straight line's fastest law is bang-bang:
    /// 2√(L/a). (The grid once took x up to 1e300 where the path is straight, x² was
    /// infinite, and the acceleration terms bounded nothing: 3.5 s where 4.9 s is the
    /// least, slowed 22-fold by the continuous-time check.)
    #[test]
    fn an_acceleration_limit_alone_gives_the_bang_bang_optimum() {
        for (len, a) in [(6.0, 1.0), (1.0, 0.5), (250.0, 3.0)] {
            let limits = Limits {
                max_speed: f64::INFINITY,
                max_accel: a,
            };
            let want = 2.0 * (len / a).sqrt();
            for path in [
                line(len),
                HermitePath::straight_lines(&[[0.0, 0.0]], &[[len, 0.0]]).expect("a line"),
            ] {
                let g = grid_optimal_law(&path, &limits, 1000).expect("feasible");
                assert!(
                    g.law.duration >= want * (1.0 - 1e-9) && g.law.duration <= 1.01 * want,
                    "L = {len}, a = {a}: {} vs closed form {want}",
                    g.law.duration
                );
                // The peak speed of bang-bang, √(aL), at the middle.
                let mid = g.law.t_of_s(path_midpoint_s(&path, len));
                let speed = (0..1).map(|k| path.velocity(k, g.law.s(mid))[0] * g.law.rate(mid)).sum::<f64>();
                assert!((speed - (a * len).sqrt()).abs() <= 0.02 * (a * len).sqrt(), "peak {speed}");
            }
        }
    }

    /// The s at which a one-agent straight path along x is halfway.
    fn path_midpoint_s(path: &HermitePath<2>, len: f64) -> f64 {
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let m = 0.5 * (lo + hi);
            if path.position(0, m)[0] < 0.5 * len {
                lo = m;
            } else {
                hi = m;
            }
        }
        0.5 * (lo + hi)
    }

    /// The time-optimal law along a straight line of length 4 under speed 1.5 and
    /// acceleration 0.7, slowed by 1.3: a tabulated law with 200 grid steps.
    fn slowed_line_law() -> TimeLaw {
        let g = grid_optimal_law(
            &line(4.0),
            &Limits {
                max_speed: 1.5,
                max_accel: 0.7,
            },
            200,
        )
        .expect("feasible");
        slowed(&g.law, 1.3).expect("a valid duration")
    }

    #[test]
    fn tabulated_law_derivatives_match_finite_differences() {
        let law = slowed_line_law();
        let h = 1e-6;
        for k in 1..50 {
            let t = law.duration * k as f64 / 50.0 + 0.0123;
            let rate = (law.s(t + h) - law.s(t - h)) / (2.0 * h);
            assert!((rate - law.rate(t)).abs() < 1e-5, "rate at {t}: {rate} vs {}", law.rate(t));
            let (r, acc) = law.ranges(t - 0.05, t + 0.05);
            assert!(
                law.rate(t) >= r[0] && law.rate(t) <= r[1] && law.accel(t) >= acc[0] && law.accel(t) <= acc[1],
                "ranges hold at {t}"
            );
        }
    }

    /// A tabulated law's ranges over an interval, which find the knots inside it by
    /// bisection, equal those from a scan of every knot (the rate at the ends and the
    /// knots inside, the acceleration between them), over intervals that hold many
    /// knots, one, none, or are a single instant.
    #[test]
    fn tabulated_ranges_match_a_scan_of_every_knot() {
        let law = slowed_line_law();
        let LawShape::Tabulated { t: knots, .. } = &law.shape else {
            panic!("tabulated")
        };
        let k = knots.last().copied().expect("knots") / law.duration;
        let scan = |t0: f64, t1: f64| {
            let (a, b) = (t0.min(t1), t0.max(t1));
            let mut times = vec![a, b];
            times.extend(knots.iter().map(|&x| x / k).filter(|&x| x > a && x < b));
            times.sort_by(f64::total_cmp);
            let rates = times.iter().map(|&x| law.rate(x));
            let rate = [rates.clone().fold(f64::INFINITY, f64::min), rates.fold(f64::NEG_INFINITY, f64::max)];
            let mids: Vec<f64> = if b > a {
                times.windows(2).filter(|w| w[1] > w[0]).map(|w| 0.5 * (w[0] + w[1])).collect()
            } else {
                vec![a]
            };
            let accels = mids.iter().map(|&x| law.accel(x));
            (
                rate,
                [
                    accels.clone().fold(f64::INFINITY, f64::min),
                    accels.fold(f64::NEG_INFINITY, f64::max),
                ],
            )
        };
        let d = law.duration;
        let knot = |i: usize| knots[i] / k;
        let intervals = [
            (0.0, d),
            (d, 0.0),
            (0.3 * d, 0.3 * d),
            (knot(10), knot(11)),
            (knot(10), knot(10)),
            (0.5 * (knot(40) + knot(41)), 0.6 * knot(40) + 0.4 * knot(41)),
            (knot(3) - 1e-9, knot(3) + 1e-9),
            (-1.0, 0.1 * d),
            (0.9 * d, d + 1.0),
        ];
        for (t0, t1) in intervals
            .into_iter()
            .chain((0..200).map(|i| (d * (i as f64 * 0.37).fract(), d * (i as f64 * 0.61).fract())))
        {
            assert_eq!(law.ranges(t0, t1), scan(t0, t1), "ranges over [{t0}, {t1}]");
        }
    }

    #[test]
    fn no_limit_is_an_error() {
        let r = grid_optimal_law(
            &line(1.0),
            &Limits {
                max_speed: f64::INFINITY,
                max_accel: 0.0,
            },
            10,
        );
        assert_eq!(r, Err(OptimalError::NoLimits), "needs a limit");
    }
}
