//! Verification of affine (continuum) motions x(s) = Q(s) X + b(s), by branch and
//! bound over s with derivative bounds: independent of the planner's closed forms.

use super::{goal_check, Extremum, MotionBasis, Report, Separation, VerifyOptions};
use formshift_motion::affine::AffineMap;
use formshift_motion::geometry::{closest_pair, hull_vertices, matrix, norm, Aabb, Grid, Point};
use formshift_motion::timing::TimeLaw;
use rayon::prelude::*;

/// Verifies an affine motion of the formation `start` run by `law`.
pub fn verify_affine<const D: usize>(
    map: &AffineMap<D>,
    start: &[Point<D>],
    law: &TimeLaw,
    options: &VerifyOptions<D>,
    accuracy: f64,
) -> Report {
    let n = start.len();
    let mut end = vec![[0.0; D]; n];
    map.positions_into(1.0, start, &mut end);
    // The largest coordinate over the motion, from the map's norm and translation at
    // 65 values of s (rounding units only need its size).
    let farthest = start.iter().fold(0.0f64, |m, p| m.max(norm(p)));
    let largest = (0..=64)
        .map(|k| {
            let (q, b) = map.at(k as f64 / 64.0);
            let q_norm = q.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
            q_norm * farthest + norm(&b)
        })
        .fold(0.0, f64::max);
    let allowance = super::rounding_allowance(largest);
    let separation = affine_separation(map, start, law, accuracy).map(|s| s.less(allowance));
    let (speed, acceleration) = affine_motion(map, start, law, 1e-5);
    let tol = accuracy * (formshift_motion::geometry::diameter(start).max(formshift_motion::geometry::diameter(&end))).max(options.radius);
    let clearance = super::clearance::affine_clearance(map, start, law, &options.obstacles, options.radius, tol).map(|c| c.less(allowance));
    Report {
        agents: n,
        duration: law.duration(),
        separation,
        start_separation: closest_pair(start).map(|c| c.2),
        end_separation: closest_pair(&end).map(|c| c.2),
        speed,
        acceleration,
        motion_basis: MotionBasis::Certified,
        goal: options.goal.as_ref().map(|g| goal_check(&end, g, options.goal_tolerance)),
        radius: options.radius,
        clearance,
        required_clearance: options.clearance,
        limits: None,
    }
}

/// Certified minimum pairwise distance over s ∈ [0, 1].
///
/// Relative to the moving centroid the agents are at Q(s)(X − c), which moves by at
/// most h · ‖Q'‖ · |X − c| over an interval of half width h: candidate pairs per
/// interval come from a grid of those motion boxes, and each pair's distance
/// |Q(s) d| is bounded below on a sub-interval by its midpoint value minus
/// h · ‖Q'‖ · |d|, refined until the bound meets the best distance found.
fn affine_separation<const D: usize>(map: &AffineMap<D>, start: &[Point<D>], law: &TimeLaw, accuracy: f64) -> Option<Separation> {
    let n = start.len();
    if n < 2 {
        return None;
    }
    let q_bounds = map.q_bounds();
    let lipschitz = q_bounds[1];
    let centroid: Point<D> = std::array::from_fn(|i| start.iter().map(|p| p[i]).sum::<f64>() / n as f64);
    let rel: Vec<Point<D>> = start.iter().map(|p| std::array::from_fn(|i| p[i] - centroid[i])).collect();
    let reach: Vec<f64> = rel.iter().map(norm).collect();
    let max_reach = reach.iter().copied().fold(0.0, f64::max);
    // Upper bound from samples.
    let mut image = vec![[0.0; D]; n];
    let mut best = (f64::INFINITY, 0.0, (0, 1));
    for k in 0..=16 {
        let s = k as f64 / 16.0;
        map.positions_into(s, start, &mut image);
        if let Some((i, j, d)) = closest_pair(&image) {
            if d < best.0 {
                best = (d, s, (i, j));
            }
        }
    }
    let upper = best.0;
    let scale = 2.0 * max_reach * q_bounds[0];
    let tol = accuracy * scale.max(upper);
    // Intervals short enough that every agent moves less than U/2 in each.
    let pieces = ((lipschitz * max_reach / upper.max(1e-300)).ceil() as usize).clamp(16, 1 << 14);
    let results: Vec<(f64, f64, f64, (usize, usize))> = (0..pieces)
        .into_par_iter()
        .map(|k| {
            let (a, b) = (k as f64 / pieces as f64, (k + 1) as f64 / pieces as f64);
            let mid = 0.5 * (a + b);
            let half = 0.5 * (b - a);
            let q_mid = map.at(mid).0;
            let boxes: Vec<Aabb<D>> = rel
                .iter()
                .zip(&reach)
                .map(|(x, &r)| {
                    let y = matrix::apply(&q_mid, x);
                    let m = half * lipschitz * r;
                    Aabb {
                        lo: std::array::from_fn(|i| y[i] - m),
                        hi: std::array::from_fn(|i| y[i] + m),
                    }
                })
                .collect();
            let cell = upper + 2.0 * half * lipschitz * max_reach;
            let grid = Grid::new(boxes, cell);
            let mut marks = vec![0u32; n];
            let mut lower = f64::INFINITY;
            let mut found = (f64::INFINITY, 0.0, (0, 1));
            let mut bound = upper;
            for i in 0..n {
                grid.neighbours(i, bound, true, &mut marks, |j, _| {
                    let d: Point<D> = std::array::from_fn(|c| rel[j][c] - rel[i][c]);
                    let dn2 = d.iter().map(|x| x * x).sum::<f64>();
                    // g(s) = |Q(s) d|² with |g''| ≤ 2 |d|² (M1² + M0 M2) = G2; on an interval
                    // of half width h: g ≥ g(m) − h |g'(m)| − h² G2 / 2 (second order, so
                    // flat stretches, as in a rigid rotation, are settled quickly).
                    let g2 = 2.0 * dn2 * (q_bounds[1] * q_bounds[1] + q_bounds[0] * q_bounds[2]);
                    let probe = |s: f64| {
                        let jet = map.jet(s);
                        let (u, v) = (matrix::apply(&jet.q[0], &d), matrix::apply(&jet.q[1], &d));
                        let g = u.iter().map(|x| x * x).sum::<f64>();
                        let slope = 2.0 * u.iter().zip(&v).map(|(x, y)| x * y).sum::<f64>();
                        (g, slope)
                    };
                    let mut stack = vec![(a, b, probe(mid))];
                    while let Some((x, y, (g, slope))) = stack.pop() {
                        if !(g.is_finite() && slope.is_finite()) {
                            // The map overflows here: nothing can be certified (and no
                            // bisection would ever settle it).
                            lower = 0.0;
                            continue;
                        }
                        let m = 0.5 * (x + y);
                        let v = g.max(0.0).sqrt();
                        if v < found.0 {
                            found = (v, m, (i, j));
                            bound = bound.min(v);
                        }
                        let h = 0.5 * (y - x);
                        let lb = (g - h * slope.abs() - 0.5 * h * h * g2).max(0.0).sqrt();
                        if lb >= bound - tol || y - x < 1e-14 {
                            lower = lower.min(lb);
                            continue;
                        }
                        for (p, q) in [(x, m), (m, y)] {
                            stack.push((p, q, probe(0.5 * (p + q))));
                        }
                    }
                });
            }
            (lower, found.0, found.1, found.2)
        })
        .collect();
    let mut sep = Separation {
        min: upper,
        attained: upper,
        at_t: law.t_of_s(best.1),
        agents: best.2,
    };
    for (lower, value, s, agents) in results {
        sep.min = sep.min.min(lower).min(value);
        if value < sep.attained {
            sep.attained = value;
            sep.at_t = law.t_of_s(s);
            sep.agents = agents;
        }
    }
    Some(sep)
}

/// Certified maximum speed and acceleration over continuous time, at the convex
/// hull's vertices (both are convex functions of X for an affine map).
pub(super) fn affine_motion<const D: usize>(map: &AffineMap<D>, start: &[Point<D>], law: &TimeLaw, accuracy: f64) -> (Extremum, Extremum) {
    let q = map.q_bounds();
    let bb = map.b_bounds();
    let vertices = hull_vertices(start);
    let per_vertex: Vec<(Extremum, Extremum)> = vertices
        .par_iter()
        .map(|&agent| {
            let x = start[agent];
            let r = norm(&x);
            let m3 = q[3] * r + bb[3];
            let derivs = |s: f64| -> (Point<D>, Point<D>) {
                let j = map.jet(s);
                let v = matrix::apply(&j.q[1], &x);
                let a = matrix::apply(&j.q[2], &x);
                (std::array::from_fn(|i| v[i] + j.b[1][i]), std::array::from_fn(|i| a[i] + j.b[2][i]))
            };
            let value = |s: f64| -> (f64, f64, f64) {
                let t = law.t_of_s(s);
                let (v, a) = derivs(s);
                let (rate, accel) = (law.rate(t), law.accel(t));
                let acc: Point<D> = std::array::from_fn(|i| a[i] * rate * rate + v[i] * accel);
                (norm(&v) * rate, norm(&acc), t)
            };
            let mut speed = Extremum {
                bound: 0.0,
                attained: 0.0,
                agent,
                at_t: 0.0,
            };
            let mut accel = speed.clone();
            let pieces = 64;
            let mut stack: Vec<(f64, f64, usize)> = (0..pieces)
                .map(|k| (k as f64 / pieces as f64, (k + 1) as f64 / pieces as f64, 0))
                .collect();
            while let Some((s0, s1, depth)) = stack.pop() {
                let sm = 0.5 * (s0 + s1);
                let (vs, acs, tm) = value(sm);
                if vs > speed.attained {
                    speed.attained = vs;
                    speed.at_t = tm;
                }
                if acs > accel.attained {
                    accel.attained = acs;
                    accel.at_t = tm;
                }
                let (v, a) = derivs(sm);
                let h = 0.5 * (s1 - s0);
                // x'(s) = x'(m) + (s − m) x''(m) + r, |r| ≤ h² M3 / 2: the norm of the
                // affine part peaks at an end, so the bound is second order in h.
                let ends = [-h, h].map(|e| norm(&std::array::from_fn::<f64, D, _>(|i| v[i] + e * a[i])));
                let v_up = ends[0].max(ends[1]) + 0.5 * h * h * m3;
                let (rate, acc_range) = law.ranges(law.t_of_s(s0), law.t_of_s(s1));
                let rate_max = rate[1].abs().max(rate[0].abs());
                let acc_max = acc_range[1].abs().max(acc_range[0].abs());
                // a = x'' ṡ² + x' s̈: the norm of x''(m) ρ + x'(m) α over the box of
                // (ρ = ṡ², α = s̈) peaks at a corner; the rest is the change of x'' and x'
                // over the leaf. Tight as the leaf shrinks (a sum of norms would not be).
                let rho = [rate[0] * rate[0], rate[1] * rate[1]];
                let corners = rho
                    .iter()
                    .flat_map(|&r| acc_range.iter().map(move |&al| (r, al)))
                    .map(|(r, al)| norm(&std::array::from_fn::<f64, D, _>(|i| a[i] * r + v[i] * al)))
                    .fold(0.0, f64::max);
                let a_up = corners + h * m3 * rate_max * rate_max + (h * norm(&a) + 0.5 * h * h * m3) * acc_max;
                let bounds = [v_up * rate_max, a_up];
                let done_v = bounds[0] <= speed.attained * (1.0 + accuracy) + 1e-300;
                let done_a = bounds[1] <= accel.attained * (1.0 + accuracy) + 1e-300;
                if (done_v && done_a) || depth >= 40 {
                    // The leaf's bounds hold over the whole leaf.
                    speed.bound = speed.bound.max(bounds[0]);
                    accel.bound = accel.bound.max(bounds[1]);
                    continue;
                }
                stack.push((s0, sm, depth + 1));
                stack.push((sm, s1, depth + 1));
            }
            speed.bound = speed.bound.max(speed.attained);
            accel.bound = accel.bound.max(accel.attained);
            (speed, accel)
        })
        .collect();
    let pick = |k: usize| -> Extremum {
        per_vertex.iter().map(|p| if k == 0 { p.0.clone() } else { p.1.clone() }).fold(
            Extremum {
                bound: 0.0,
                attained: 0.0,
                agent: 0,
                at_t: 0.0,
            },
            |best, e| Extremum {
                bound: best.bound.max(e.bound),
                ..if e.attained > best.attained { e.clone() } else { best }
            },
        )
    };
    (pick(0), pick(1))
}
