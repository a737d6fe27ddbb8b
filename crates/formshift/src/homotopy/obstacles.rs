//! Obstacles for the homotopy method (Sec. III.C): the deformation in the group's frame
//! and the frame's travel, planned apart. The disc about the frame's origin that holds
//! every agent at every σ travels as one agent ([`crate::route`]) and the group path
//! follows it ([`crate::route::Detour`]).
//!
//! The text bounds the roots by Fujiwara's r = 2 max |a_{n−k}|^{1/k} over the ends of
//! the straight path: about twice the group (26.32 for its 8-agent example, whose roots
//! never leave a disc of about 14). The disc planned here is the tight one: the
//! largest distance of an agent from the frame's origin over the whole deformation,
//! certified between knots by the Bézier control points (a cubic piece lies in their
//! convex hull), plus the agent radius and the clearance.

use super::{Frame, HomotopyError, HomotopyPlan};
use crate::geometry::Obstacle;
use crate::path::HermitePath;
use crate::route::{plan_route, Detour, Route, RouteError};
use num_complex::Complex64 as C64;
use serde::{Deserialize, Serialize};

/// Fujiwara's bound is computed up to this many agents (its coefficients, expanded
/// from roots scaled to the unit disc, stay below 2ⁿ).
pub const FUJIWARA_MAX_AGENTS: usize = 1000;

/// How the homotopy plan passes the obstacles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObstacleReport {
    /// The text's Fujiwara radius 2 max |a_{n−k}|^{1/k} over the start and goal
    /// polynomials in the frame (`None` beyond [`FUJIWARA_MAX_AGENTS`]).
    pub fujiwara_radius: Option<f64>,
    /// Certified largest distance of an agent from the frame's origin over the whole
    /// deformation.
    pub tight_radius: f64,
    /// A distance actually attained (a lower bound on the largest).
    pub tight_radius_attained: f64,
    /// The disc that travels: the tight radius plus the agent radius, the clearance
    /// and a small slack for the Hermite cubics on the route's arcs.
    pub disc_radius: f64,
    /// Length of the frame's route.
    pub route_length: f64,
    /// Length of the straight line between the frame's ends.
    pub straight_length: f64,
    /// The route's turning points.
    pub waypoints: Vec<[f64; 2]>,
}

/// The frame's origin at the start and at the goal.
pub fn frame_ends(start: &[[f64; 2]], goal: &[[f64; 2]], frame: Frame) -> ([f64; 2], [f64; 2]) {
    match frame {
        Frame::Centroid => (super::centroid(start), super::centroid(goal)),
        Frame::Fixed => ([0.0; 2], [0.0; 2]),
    }
}

/// Fujiwara's root bound of the monic polynomial with these roots:
/// 2 max_k |a_{n−k}|^{1/k}.
pub fn fujiwara_radius(roots: &[[f64; 2]]) -> Option<f64> {
    let n = roots.len();
    if n == 0 || n > FUJIWARA_MAX_AGENTS {
        return None;
    }
    let scale = roots.iter().map(|r| r[0].hypot(r[1])).fold(0.0, f64::max);
    if !(scale > 0.0) {
        return Some(0.0);
    }
    // Coefficients of Π (z − r_k / scale), highest first; a_{n−k} = coefficient k.
    let mut c = vec![C64::new(1.0, 0.0)];
    for r in roots {
        let z = C64::new(r[0], r[1]) / scale;
        let mut next = vec![C64::new(0.0, 0.0); c.len() + 1];
        for (k, &a) in c.iter().enumerate() {
            next[k] += a;
            next[k + 1] -= a * z;
        }
        c = next;
    }
    let best = (1..=n).map(|k| c[k].norm().powf(1.0 / k as f64)).fold(0.0, f64::max);
    Some(2.0 * scale * best)
}

/// Certified largest distance of an agent from the line from `from` to `to` (in σ)
/// over the path, and the largest distance actually attained.
pub fn tight_radius(path: &HermitePath<2>, from: [f64; 2], to: [f64; 2]) -> (f64, f64) {
    let n = path.agents();
    let knots = path.knots();
    let line = |s: f64| [from[0] + s * (to[0] - from[0]), from[1] + s * (to[1] - from[1])];
    let mut attained: f64 = 0.0;
    for (i, &s) in knots.iter().enumerate() {
        let c = line(s);
        for j in 0..n {
            let p = path.positions()[i * n + j];
            attained = attained.max((p[0] - c[0]).hypot(p[1] - c[1]));
        }
    }
    let tol = 1e-9 * attained.max(1e-300);
    let mut bound = attained;
    for seg in 0..path.segment_count() {
        let (s0, s1) = (knots[seg], knots[seg + 1]);
        let (c0, c1) = (line(s0), line(s1));
        for j in 0..n {
            let cp = path.control_points(seg, j);
            // The line is a cubic too: its control points are at thirds.
            let rel: [[f64; 2]; 4] = std::array::from_fn(|k| {
                let f = k as f64 / 3.0;
                [cp[k][0] - (c0[0] + f * (c1[0] - c0[0])), cp[k][1] - (c0[1] + f * (c1[1] - c0[1]))]
            });
            let mut stack = vec![(rel, 0u32)];
            while let Some((piece, depth)) = stack.pop() {
                let upper = piece.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max);
                let mid = crate::path::bezier_point(&piece, 0.5);
                attained = attained.max(mid[0].hypot(mid[1]));
                if upper <= attained + tol || depth >= 40 {
                    bound = bound.max(upper);
                    continue;
                }
                let (l, r) = split(&piece);
                stack.push((l, depth + 1));
                stack.push((r, depth + 1));
            }
        }
    }
    (bound.max(attained), attained)
}

fn split(cp: &[[f64; 2]; 4]) -> ([[f64; 2]; 4], [[f64; 2]; 4]) {
    let mid = |p: [f64; 2], q: [f64; 2]| [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
    let (p01, p12, p23) = (mid(cp[0], cp[1]), mid(cp[1], cp[2]), mid(cp[2], cp[3]));
    let (p012, p123) = (mid(p01, p12), mid(p12, p23));
    let m = mid(p012, p123);
    ([cp[0], p01, p012, m], [m, p123, p23, cp[3]])
}

/// Moves a plan onto the route of its bounding disc among the obstacles. Without
/// obstacles in the way of the straight line it is left as it is (the report still
/// says so).
pub fn route_around(
    planned: &mut HomotopyPlan,
    start: &[[f64; 2]],
    goal: &[[f64; 2]],
    frame: Frame,
    obstacles: &[Obstacle],
    radius: f64,
    clearance: f64,
) -> Result<(), HomotopyError> {
    let (from, to) = frame_ends(start, goal, frame);
    let (tight, attained) = tight_radius(&planned.path, from, to);
    let relative = |points: &[[f64; 2]], c: [f64; 2]| -> Vec<[f64; 2]> { points.iter().map(|p| [p[0] - c[0], p[1] - c[1]]).collect() };
    let fujiwara = match (fujiwara_radius(&relative(start, from)), fujiwara_radius(&relative(goal, to))) {
        (Some(a), Some(b)) => Some(a.max(b)),
        _ => None,
    };
    let base = tight + radius + clearance;
    // Room for the Hermite cubics on the arcs (2·10⁻⁷ of the radius) and the
    // verifier's accuracy, many times over.
    let slack = 1e-4 * base.max(1e-300);
    let disc = base + slack;
    let route = match plan_route(from, to, obstacles, disc, 0.5 * slack) {
        Ok(route) => route,
        Err(e) => {
            let widest = widest_passing(from, to, obstacles, slack, disc);
            return Err(HomotopyError::Obstacles {
                reason: e,
                disc,
                tight,
                fujiwara,
                widest,
            });
        }
    };
    let straight = Route::straight(from, to);
    planned.obstacles = Some(ObstacleReport {
        fujiwara_radius: fujiwara,
        tight_radius: tight,
        tight_radius_attained: attained,
        disc_radius: disc,
        route_length: route.length(),
        straight_length: straight.length(),
        waypoints: route.waypoints(),
    });
    if route != straight {
        let detour = Detour {
            route,
            path_knots: planned.path.knots().to_vec(),
        };
        planned.path = detour.apply_to_path(&planned.path);
        planned.detour = Some(detour);
    }
    Ok(())
}

/// The widest disc that has a route (bisection to 0.1% of `disc`), for the refusal.
fn widest_passing(from: [f64; 2], to: [f64; 2], obstacles: &[Obstacle], slack: f64, disc: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, disc);
    if plan_route(from, to, obstacles, slack, 0.5 * slack).is_err() {
        return 0.0;
    }
    while hi - lo > 1e-3 * disc {
        let mid = 0.5 * (lo + hi);
        if plan_route(from, to, obstacles, mid.max(slack), 0.5 * slack).is_ok() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Why the group has no route, in words (for [`HomotopyError::Obstacles`]).
pub(super) fn describe(reason: &RouteError, disc: f64, tight: f64, fujiwara: Option<f64>, widest: f64) -> String {
    format!(
        "{reason}. The group's disc has radius {disc:.6} (its deformation's tight radius {tight:.6} plus the agent radius and the clearance{}); the widest disc with a route has radius {widest:.6}",
        fujiwara.map_or(String::new(), |f| format!("; the text's Fujiwara bound would be {f:.6}"))
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fujiwara_radius_of_the_texts_eight_agents_is_26_32() {
        // Sec. III.C.1: the goal polynomial x⁸ + 30000 x⁴ − 4·10⁸ gives 2 · 30000^{1/4}.
        let goal = [
            [-10.0, -10.0],
            [0.0, -10.0],
            [10.0, -10.0],
            [-10.0, 0.0],
            [10.0, 0.0],
            [-10.0, 10.0],
            [0.0, 10.0],
            [10.0, 10.0],
        ];
        let start = [
            [-9.0, -7.0],
            [-2.0, -3.0],
            [10.0, -8.0],
            [10.0, 0.0],
            [5.0, 4.0],
            [9.0, 7.0],
            [-8.0, 7.0],
            [-5.0, 2.0],
        ];
        let r = fujiwara_radius(&goal)
            .expect("eight roots")
            .max(fujiwara_radius(&start).expect("eight roots"));
        assert!((r - 2.0 * 30000f64.powf(0.25)).abs() < 1e-9, "{r}");
        assert!((r - 26.32).abs() < 0.005, "the text's figure: {r}");
    }

    #[test]
    fn tight_radius_brackets_dense_samples() {
        use crate::path::GroupPath;
        let path = HermitePath::try_new(
            vec![0.0, 0.4, 1.0],
            2,
            vec![[0.0, 0.0], [1.0, 0.0], [2.0, 3.0], [1.0, -1.0], [4.0, 0.0], [5.0, 0.0]],
            vec![[3.0, 9.0], [0.0, -4.0], [4.0, -7.0], [8.0, 2.0], [1.0, 1.0], [2.0, 0.0]],
        )
        .expect("a valid path");
        let (from, to) = ([0.5, 0.0], [4.5, 0.0]);
        let (bound, attained) = tight_radius(&path, from, to);
        let mut brute: f64 = 0.0;
        for k in 0..=100000 {
            let s = k as f64 / 100000.0;
            let c = [from[0] + s * (to[0] - from[0]), from[1] + s * (to[1] - from[1])];
            for j in 0..2 {
                let p = path.position(j, s);
                brute = brute.max((p[0] - c[0]).hypot(p[1] - c[1]));
            }
        }
        assert!(bound >= brute - 1e-12 && bound - brute < 1e-6, "bound {bound} against {brute}");
        // An attained distance is at most the true largest, which the samples (1e-5
        // apart, speeds below 12) miss by less than 1e-8.
        assert!(
            attained <= brute + 1e-8 && attained >= brute - 1e-6,
            "attained {attained} against {brute}"
        );
    }
}
