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
pub use crate::route::tight_radius;
use crate::route::{plan_route, route_group, tight_radius_within, Detour, NoGroupRoute, RouteError, RouteReport};
use num_complex::Complex64 as C64;
use serde::{Deserialize, Serialize};

/// Fujiwara's bound is computed up to this many agents (its coefficients, expanded
/// from roots scaled to the unit disc, stay below 2ⁿ).
pub const FUJIWARA_MAX_AGENTS: usize = 1000;

/// The disc about the group's frame that holds every agent throughout the deformation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundingDisc {
    /// The text's Fujiwara radius 2 max |a_{n−k}|^{1/k} over the start and goal
    /// polynomials in the frame (`None` beyond [`FUJIWARA_MAX_AGENTS`]).
    pub fujiwara_radius: Option<f64>,
    /// Certified largest distance of an agent from the frame's origin over the whole
    /// deformation.
    pub tight_radius: f64,
    /// A distance actually attained (a lower bound on the largest).
    pub tight_radius_attained: f64,
    /// With obstacles: the disc that travels and its route.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub route: Option<RouteReport>,
    /// When the group's disc had no route: the compact formation it travels in.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub travel: Option<TravelReport>,
}

/// A compact travel formation: the group gathers at the start, travels, and spreads
/// into the goal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TravelReport {
    /// Why: the whole deformation's disc found no route.
    pub forced_by: String,
    /// Spacing of the travel formation's hexagonal lattice.
    pub spacing: f64,
    /// Its largest distance from its centre (the travelling disc's tight radius).
    pub radius: f64,
    /// Tight radius of the gathering at the start (about the start's centroid).
    pub start_radius: f64,
    /// Tight radius of the spreading at the goal (about the goal's centroid).
    pub goal_radius: f64,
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

/// The plan's bounding disc about its frame ([`frame_ends`]): the tight radius and the
/// text's Fujiwara bound.
pub fn bounding_disc(planned: &HomotopyPlan, start: &[[f64; 2]], goal: &[[f64; 2]], frame: Frame) -> BoundingDisc {
    let (from, to) = frame_ends(start, goal, frame);
    let (tight, attained) = tight_radius(&planned.path, from, to);
    let relative = |points: &[[f64; 2]], c: [f64; 2]| -> Vec<[f64; 2]> { points.iter().map(|p| [p[0] - c[0], p[1] - c[1]]).collect() };
    let fujiwara = match (fujiwara_radius(&relative(start, from)), fujiwara_radius(&relative(goal, to))) {
        (Some(a), Some(b)) => Some(a.max(b)),
        _ => None,
    };
    BoundingDisc {
        fujiwara_radius: fujiwara,
        tight_radius: tight,
        tight_radius_attained: attained,
        route: None,
        travel: None,
    }
}

/// Moves a plan onto the route of its bounding disc among the obstacles (left as it is
/// where the straight line is clear; the report says so), and records the disc.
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
    let mut disc = bounding_disc(planned, start, goal, frame);
    if obstacles.is_empty() {
        planned.disc = Some(disc);
        return Ok(());
    }
    let routed = route_group(
        &planned.path,
        from,
        to,
        obstacles,
        radius + clearance,
        disc.tight_radius,
        disc.fujiwara_radius,
    )?;
    disc.route = Some(routed.report);
    planned.disc = Some(disc);
    if let Some(detour) = routed.detour {
        planned.path = detour.apply_to_path(&planned.path);
        planned.detour = Some(detour);
    }
    Ok(())
}

/// The n points of a hexagonal lattice of spacing `spacing` nearest its centre, moved so
/// that their centroid is the origin.
pub fn compact_formation(n: usize, spacing: f64) -> Vec<[f64; 2]> {
    let reach = (n as f64).sqrt().ceil() as i64 + 2;
    let mut points: Vec<[f64; 2]> = Vec::new();
    for row in -reach..=reach {
        for col in -reach..=reach {
            let x = spacing * (col as f64 + 0.5 * row as f64);
            let y = spacing * (row as f64 * 3f64.sqrt() / 2.0);
            points.push([x, y]);
        }
    }
    points.sort_by(|a, b| {
        a[0].hypot(a[1])
            .total_cmp(&b[0].hypot(b[1]))
            .then(a[1].total_cmp(&b[1]))
            .then(a[0].total_cmp(&b[0]))
    });
    points.truncate(n);
    let c = super::centroid(&points);
    points.iter().map(|p| [p[0] - c[0], p[1] - c[1]]).collect()
}

/// The travel formation's spacing: closer than the ends' closest pair `ends`, still
/// clear of contact (a quarter of the way from 2r).
pub(crate) fn travel_spacing(radius: f64, ends: f64) -> f64 {
    if ends.is_finite() {
        2.0 * radius + 0.25 * (ends - 2.0 * radius)
    } else {
        1.0
    }
}

/// A travel plan's chain in the group's frame, and the σ window of its travel.
pub(crate) struct TravelChain {
    /// Gathering legs, stationary legs on the compact formation, spreading legs.
    pub chain: super::ChainPlan,
    /// The stationary legs' σ: the travel happens there.
    pub window: [f64; 2],
}

/// The chain from `rel_start` into `compact`, resting there, and on into `rel_goal`
/// (all about their centroids; the gathering and the spreading eased, so that the
/// group comes to rest on the compact formation and starts from it smoothly). The rest takes as many legs as a travel of `distance`
/// needs at the gathering's and the spreading's pace per leg, so that σ runs at a like
/// speed throughout; beyond [`super::MAX_LEGS`] every phase is scaled down alike.
pub(crate) fn travel_chain(
    rel_start: &[[f64; 2]],
    rel_goal: &[[f64; 2]],
    compact: &[[f64; 2]],
    distance: f64,
) -> Result<TravelChain, HomotopyError> {
    let chain_to =
        |a: &[[f64; 2]], b: &[[f64; 2]], legs: Option<usize>| super::chain::plan_chain_eased(a, b, legs, true).map(|c| c.shared.formations);
    let step = |f: &[Vec<[f64; 2]>]| -> f64 {
        f.windows(2)
            .take(f.len().saturating_sub(2))
            .flat_map(|w| w[0].iter().zip(&w[1]).map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1])))
            .fold(0.0, f64::max)
    };
    let travel_for = |pace: f64| {
        if pace > 0.0 {
            (distance / pace).ceil().min(1e9) as usize
        } else {
            1
        }
        .max(1)
    };
    let mut gather = chain_to(rel_start, compact, None)?;
    let mut spread = chain_to(compact, rel_goal, None)?;
    let legs = |f: &[Vec<[f64; 2]>]| f.len() - 1;
    let mut travel_legs = travel_for(step(&gather).max(step(&spread)));
    let wanted = legs(&gather) + travel_legs + legs(&spread);
    if wanted > super::MAX_LEGS {
        // Every phase scaled down alike, so that σ still runs at one pace throughout.
        let share = super::MAX_LEGS as f64 / wanted as f64;
        let scaled = |f: &[Vec<[f64; 2]>]| ((legs(f) as f64 * share).floor() as usize).max(1);
        let (g, p) = (scaled(&gather), scaled(&spread));
        gather = chain_to(rel_start, compact, Some(g))?;
        spread = chain_to(compact, rel_goal, Some(p))?;
        travel_legs = travel_for(step(&gather).max(step(&spread))).clamp(1, super::MAX_LEGS.saturating_sub(g + p).max(1));
    }
    let stationary = gather.len() - 1;
    let mut formations = gather;
    formations.extend(std::iter::repeat_n(compact.to_vec(), travel_legs));
    formations.extend(spread.into_iter().skip(1));
    let k = formations.len() - 1;
    let chain = super::plan_chain_through(formations)?;
    Ok(TravelChain {
        chain,
        window: [stationary as f64 / k as f64, (stationary + travel_legs) as f64 / k as f64],
    })
}

/// The travel-formation plan for a group whose whole deformation's disc has no route:
/// at the start the group gathers into a compact formation (a chain of certified legs
/// about the start's centroid), the compact formation travels the route for its own
/// disc (the frame at rest at both ends of the travel), and spreads into the goal about
/// the goal's centroid. `forced_by` says why.
pub fn plan_travel(
    start: &[[f64; 2]],
    goal: &[[f64; 2]],
    obstacles: &[Obstacle],
    radius: f64,
    clearance: f64,
    forced_by: &NoGroupRoute,
) -> Result<HomotopyPlan, HomotopyError> {
    let n = start.len();
    let (from, to) = (super::centroid(start), super::centroid(goal));
    let relative = |points: &[[f64; 2]], c: [f64; 2]| -> Vec<[f64; 2]> { points.iter().map(|p| [p[0] - c[0], p[1] - c[1]]).collect() };
    let (rel_start, rel_goal) = (relative(start, from), relative(goal, to));
    let closest = |f: &[[f64; 2]]| crate::geometry::closest_pair(f).map_or(f64::INFINITY, |(_, _, d)| d);
    let spacing = travel_spacing(radius, closest(start).min(closest(goal)));
    let compact = compact_formation(n, spacing);
    let TravelChain { chain, window } = travel_chain(&rel_start, &rel_goal, &compact, (to[0] - from[0]).hypot(to[1] - from[1]))?;
    let (start_radius, _) = tight_radius_within(&chain.path, [0.0; 2], [0.0; 2], [0.0, window[0]]);
    let (goal_radius, _) = tight_radius_within(&chain.path, [0.0; 2], [0.0; 2], [window[1], 1.0]);
    // Certified over the travel's legs (the Hermite pieces next to the gathering and the
    // spreading may bulge past the formation's points).
    let travel_radius = compact
        .iter()
        .map(|p| p[0].hypot(p[1]))
        .fold(tight_radius_within(&chain.path, [0.0; 2], [0.0; 2], window).0, f64::max);
    let keep = radius + clearance;
    let slack = 1e-4 * (start_radius.max(goal_radius).max(travel_radius) + keep).max(1e-300);
    // The gathering and the spreading happen in place: their discs must be clear.
    for (end, at, r) in [("start", from, start_radius), ("goal", to, goal_radius)] {
        for (k, o) in obstacles.iter().enumerate() {
            let d = o.signed_distance(&at);
            if !(d >= r + keep + slack) {
                return Err(NoGroupRoute {
                    reason: RouteError::EndBlocked {
                        end,
                        at,
                        radius: r + keep + slack,
                        obstacle: k,
                        distance: d,
                    },
                    disc: r + keep + slack,
                    tight: r,
                    fujiwara: None,
                    widest: forced_by.widest,
                    compact: None,
                }
                .into());
            }
        }
    }
    let disc = travel_radius + keep + slack;
    let route = plan_route(from, to, obstacles, disc, 0.5 * slack).map_err(|reason| NoGroupRoute {
        reason,
        disc,
        tight: travel_radius,
        fujiwara: None,
        widest: forced_by.widest,
        compact: None,
    })?;
    let mut planned = super::chain_into_plan(start, goal, chain, None)?;
    let detour = Detour {
        route: route.clone(),
        path_knots: planned.path.knots().to_vec(),
        window: Some(window),
        relative: true,
    };
    let finals: Vec<[f64; 2]> = planned.goal_of.iter().map(|&g| goal[g]).collect();
    planned.path = detour.apply_to_path_ending(&planned.path, Some((start, &finals)));
    planned.detour = Some(detour);
    planned.disc = Some(BoundingDisc {
        fujiwara_radius: forced_by.fujiwara,
        tight_radius: forced_by.tight,
        tight_radius_attained: forced_by.tight,
        route: Some(RouteReport {
            disc_radius: disc,
            route_length: route.length(),
            straight_length: crate::route::Route::straight(from, to).length(),
            waypoints: route.waypoints(),
        }),
        travel: Some(TravelReport {
            forced_by: forced_by.to_string(),
            spacing,
            radius: travel_radius,
            start_radius,
            goal_radius,
        }),
    });
    Ok(planned)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::HermitePath;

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
