//! The compact travel formation in space: when the group's bounding sphere finds no
//! way among the obstacles (or only a long one), the group gathers about the start's
//! centroid into a flat hexagonal disc across the map's depth axis, the disc travels a
//! route for its own sphere, and the group spreads about the goal's centroid.
//!
//! The disc lies in the map's plane (depth 0 about the centre), so the plane's
//! homotopy sees its full spacing: the mapped disc is a hexagonal lattice of spacing
//! s / factor ([`super::spatial::Projection::separation_factor`]), and its points in
//! space are at least s apart. The plane's chain runs about the centroids
//! ([`crate::homotopy::obstacles::travel_chain`], shared with the plane's travel
//! formation); each agent's depth runs linearly from its start's to 0 while the group
//! gathers and from 0 to its goal's while it spreads
//! ([`super::spatial::TravelFrame`]). Under a rotation the flat disc makes the plane's
//! optimal assignments optimal in space too: a disc point's depth is 0, so
//! |p − q|² = |Δ(ℓ, m)|² + (depth of p)², whose sum over a matching differs from the
//! plane's by a constant.

use super::obstacles::{compact_formation, travel_chain, travel_spacing, TravelChain};
use super::space_route::{plan_route, NoSpaceRoute, SpaceRoute};
use super::spatial::{lift_path, mapped_about, space_closest, ChosenProjection, SpatialPlan, TravelFrame};
use crate::geometry::{matrix, Obstacle};
use serde::{Deserialize, Serialize};

/// What a travel plan in space records.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpaceTravel {
    /// Why: the whole group's sphere found no route, or only a long one.
    pub forced_by: String,
    /// The disc's smallest distance between two agents in space.
    pub spacing: f64,
    /// The certified largest distance of an agent from the centre while the disc
    /// travels (the travelling sphere's radius).
    pub radius: f64,
    /// The certified radius of the gathering about the start's centroid.
    pub start_radius: f64,
    /// The certified radius of the spreading about the goal's centroid.
    pub goal_radius: f64,
    /// σ of the travel: the group rests on the disc from `window[0]` to `window[1]`.
    pub window: [f64; 2],
}

/// A travel plan in space.
#[derive(Clone, Debug)]
pub struct SpaceTravelPlan {
    /// The plan (the plane's chain about the centroids, the paths in space on the route).
    pub planned: SpatialPlan,
    /// The disc's route: at `from` until the window, its corners within it, at `to` after.
    pub route: SpaceRoute,
    /// The figures.
    pub travel: SpaceTravel,
}

/// Plans the travel formation in space for agents of `radius` that keep `clearance`
/// from the obstacles (see the module's account). `forced_by` says why it is needed.
pub fn plan_space_travel(
    start: &[[f64; 3]],
    goal: &[[f64; 3]],
    chosen: &ChosenProjection,
    obstacles: &[Obstacle],
    (radius, clearance): (f64, f64),
    forced_by: String,
) -> Result<SpaceTravelPlan, NoSpaceRoute> {
    let projection = &chosen.projection;
    let n = start.len();
    let (from, to) = (super::centroid(start), super::centroid(goal));
    let keep = radius + clearance;
    let fail = |sphere: f64, need: f64, reason: String| NoSpaceRoute {
        sphere,
        need,
        obstacles: obstacles.len(),
        reason,
    };
    let spacing = travel_spacing(radius, space_closest(start, goal));
    let factor = projection.separation_factor();
    let disc = compact_formation(n, spacing / factor);
    let inverse = projection.inverse();
    let (rel_start, rel_goal) = (mapped_about(projection, start, &from), mapped_about(projection, goal, &to));
    let distance = (0..3).map(|k| (to[k] - from[k]).powi(2)).sum::<f64>().sqrt();
    let TravelChain { chain, window } = travel_chain(&rel_start, &rel_goal, &disc, distance)
        .map_err(|e| fail(0.0, keep, format!("the travel formation's chain failed: {e}")))?;
    let plane = super::chain_into_plan(&rel_start, &rel_goal, chain, None)
        .map_err(|e| fail(0.0, keep, format!("the travel formation's chain failed: {e}")))?;
    let frame = TravelFrame { window, from, to };
    let lift = |route: Option<&SpaceRoute>| {
        lift_path(projection, &plane.path, start, goal, &plane.goal_of, route, Some(&frame))
            .ok_or_else(|| fail(0.0, keep, "the travel formation's path does not lift into space".into()))
    };
    // Before the route, the centre runs on the straight line: the radii about it are
    // those about the resting centre of the final path.
    let straight = lift(None)?;
    let radius_within = |range: [f64; 2]| crate::route::tight_radius_within(&straight, from, to, range).0;
    let (start_radius, goal_radius) = (radius_within([0.0, window[0]]), radius_within([window[1], 1.0]));
    let disc_radius = disc
        .iter()
        .map(|p| matrix::apply(&inverse, &[p[0], p[1], 0.0]))
        .map(|p| p.iter().map(|x| x * x).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    let travel_radius = radius_within(window).max(disc_radius);
    let slack = 1e-4 * (start_radius.max(goal_radius).max(travel_radius) + keep).max(1e-300);
    // The gathering and the spreading happen in place: their spheres must be clear.
    for (end, at, r) in [("start", from, start_radius), ("goal", to, goal_radius)] {
        for (k, o) in obstacles.iter().enumerate() {
            let d = o.signed_distance(&at);
            if !(d >= r + keep + slack) {
                return Err(fail(
                    travel_radius,
                    travel_radius + keep + slack,
                    format!(
                        "gathering into the travel formation about the {end}'s centroid {at:?} needs a sphere of radius {:.6} clear, but obstacle {k} is {d:.6} from it",
                        r + keep + slack
                    ),
                ));
            }
        }
    }
    let need = travel_radius + keep + slack;
    let found = plan_route(from, to, obstacles, need, 0).map_err(|reason| {
        fail(
            travel_radius,
            need,
            format!("the travel formation's sphere (radius {travel_radius:.6}) finds no way either: {reason}"),
        )
    })?;
    // The route runs within the window; the centre rests at its ends before and after.
    let [w0, w1] = window;
    let mut points = vec![from];
    points.extend(&found.points);
    points.push(to);
    let mut knots = vec![0.0];
    knots.extend(found.knots.iter().map(|k| w0 + k * (w1 - w0)));
    knots.push(1.0);
    // Exactly the window's ends (w0 + 1·(w1 − w0) need not round to w1).
    let last = knots.len() - 1;
    (knots[1], knots[last - 1]) = (w0, w1);
    let route = SpaceRoute { points, knots, ..found };
    let path = lift(Some(&route))?;
    let plane_separation = crate::verify::path_separation(&plane.path).map_or(f64::INFINITY, |s| s.min);
    Ok(SpaceTravelPlan {
        planned: SpatialPlan {
            implied_separation: plane_separation * factor,
            plane,
            projection: *chosen,
            path,
            plane_separation,
        },
        route,
        travel: SpaceTravel {
            forced_by,
            spacing,
            radius: travel_radius,
            start_radius,
            goal_radius,
            window,
        },
    })
}

/// The widest sphere that has a route from `from` to `to` (bisection to 0.1% of
/// `up_to`), for a refusal: the narrowest passage on its best way is about twice it.
pub fn widest_sphere(from: [f64; 3], to: [f64; 3], obstacles: &[Obstacle], up_to: f64) -> f64 {
    let passes = |r: f64| plan_route(from, to, obstacles, r, 0).is_ok();
    let floor = 1e-9 * up_to.max(1e-300);
    if !passes(floor) {
        return 0.0;
    }
    let (mut lo, mut hi) = (floor, up_to);
    if passes(hi) {
        return hi;
    }
    while hi - lo > 1e-3 * up_to {
        let mid = 0.5 * (lo + hi);
        if passes(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::GroupPath;

    /// A wall 1 thick at x = 6.5–7.5 with a square window of half-width `half` about the
    /// x axis.
    fn wall(half: f64) -> Vec<Obstacle> {
        [
            ([6.5, -6.0, -6.0], [7.5, 6.0, -half]),
            ([6.5, -6.0, half], [7.5, 6.0, 6.0]),
            ([6.5, -6.0, -half], [7.5, -half, half]),
            ([6.5, half, -half], [7.5, 6.0, half]),
        ]
        .iter()
        .map(|&(lo, hi)| Obstacle::cuboid(lo, hi).expect("a box"))
        .collect()
    }

    fn octahedron(x: f64) -> Vec<[f64; 3]> {
        vec![
            [x, 0.0, 0.0],
            [x + 3.0, 0.0, 0.0],
            [x - 3.0, 0.0, 0.0],
            [x, 3.0, 0.0],
            [x, -3.0, 0.0],
            [x, 0.0, 3.0],
            [x, 0.0, -3.0],
        ]
    }

    #[test]
    fn the_group_gathers_into_a_flat_disc_that_travels_clear_of_the_window_and_spreads() {
        let (start, goal) = (octahedron(0.0), octahedron(14.0));
        let obstacles = wall(1.5);
        let (radius, clearance) = (0.2, 0.1);
        let chosen = super::super::spatial::choose_projection(&start, &goal);
        let plan = plan_space_travel(&start, &goal, &chosen, &obstacles, (radius, clearance), "a test".into()).expect("a travel plan");
        let (route, travel, path) = (&plan.route, &plan.travel, &plan.planned.path);
        let [w0, w1] = travel.window;
        let (from, to) = (super::super::centroid(&start), super::super::centroid(&goal));
        // The centre rests before and after the window.
        for k in 0..=100 {
            let s = k as f64 / 100.0;
            let (c, _) = route.at(s);
            if s <= w0 {
                assert_eq!(c, from, "s {s}");
            }
            if s >= w1 {
                assert_eq!(c, to, "s {s}");
            }
        }
        // Inside the window: flat (depth 0 about the centre) and within the disc's sphere.
        let projection = chosen.projection;
        let n = start.len();
        let mut inside = 0;
        for (i, &s) in path.knots().iter().enumerate().filter(|(_, &s)| s > w0 && s < w1) {
            let (c, _) = route.at(s);
            let points: Vec<[f64; 3]> = (0..n).map(|j| path.positions()[i * n + j]).collect();
            for p in &points {
                let about: [f64; 3] = std::array::from_fn(|k| p[k] - c[k]);
                assert!(projection.depth(&about).abs() < 1e-9, "s {s}: {about:?}");
                assert!(about.iter().map(|x| x * x).sum::<f64>().sqrt() <= travel.radius + 1e-9);
            }
            let closest = crate::geometry::closest_pair(&points).expect("seven points").2;
            assert!(closest >= travel.spacing - 1e-6, "s {s}: {closest} < {}", travel.spacing);
            inside += 1;
        }
        assert!(inside > 10, "{inside} knots in the window");
        // A brute-force oracle: every agent keeps the clearance at dense samples.
        for k in 0..=4000 {
            let s = k as f64 / 4000.0;
            for j in 0..n {
                let p = path.position(j, s);
                for o in &obstacles {
                    assert!(o.signed_distance(&p) >= radius + clearance - 1e-9, "agent {j} at s {s}: {p:?}");
                }
            }
        }
        let separation = crate::verify::path_separation(path).expect("seven agents").min;
        assert!(separation > 2.0 * radius, "{separation}");
        // The ends are the agents' own.
        for j in 0..n {
            assert_eq!(path.position(j, 0.0), start[j]);
            assert_eq!(path.position(j, 1.0), goal[plan.planned.plane.goal_of[j]]);
        }
    }

    #[test]
    fn the_widest_sphere_out_of_a_room_through_its_window_is_the_windows_half_width() {
        // The wall with its window, and a room closed behind it round the start.
        let mut obstacles = wall(0.9);
        for (lo, hi) in [
            ([-6.0, -7.0, -7.0], [6.5, -6.0, 7.0]),
            ([-6.0, 6.0, -7.0], [6.5, 7.0, 7.0]),
            ([-6.0, -7.0, -7.0], [6.5, 7.0, -6.0]),
            ([-6.0, -7.0, 6.0], [6.5, 7.0, 7.0]),
            ([-7.0, -7.0, -7.0], [-6.0, 7.0, 7.0]),
        ] {
            obstacles.push(Obstacle::cuboid(lo, hi).expect("a box"));
        }
        let widest = widest_sphere([0.0; 3], [14.0, 0.0, 0.0], &obstacles, 3.0);
        assert!(widest <= 0.9 && widest > 0.89, "{widest}");
        // Round a wall with no room behind it, any sphere goes.
        assert_eq!(widest_sphere([0.0; 3], [14.0, 0.0, 0.0], &wall(0.9), 3.0), 3.0);
    }
}
