//! The group's route among obstacles in space (Sec. III.E: "bounding the group by a
//! sphere"): the certified bounding sphere's centre travels from the start's centroid
//! to the goal's on a route of straight pieces clear of every obstacle grown by the
//! sphere's radius, the agents' radius and the clearance, and every agent adds the
//! route's offset from the straight line to its own path. A shared translation brings no
//! two agents closer, so the separation certificates carry over unchanged.
//!
//! Each piece of the route runs on the cubic smoothstep 3u² − 2u³ over its share of σ
//! (shares by length), so the centre rests at every corner and the offset is a cubic on
//! every knot interval: the agents' paths stay exact cubic Hermite paths.

use crate::geometry::Obstacle;
pub use formshift_motion::route::SpaceRoute;
use rand_chacha::rand_core::{Rng, SeedableRng};

/// Samples of the roadmap.
pub const ROUTE_SAMPLES: usize = 800;

/// A route read from a plan file has at most this many corners.
pub const MAX_CORNERS: usize = ROUTE_SAMPLES + 2;

/// Neighbours each sample is joined to.
const NEIGHBOURS: usize = 12;

fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (0..3).map(|c| (a[c] - b[c]).powi(2)).sum::<f64>().sqrt()
}

/// Why no route.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("no route in space for the group's bounding sphere (radius {sphere:.6}, {need:.6} with the agents' radius and the clearance) among the {obstacles} obstacles: {reason}")]
pub struct NoSpaceRoute {
    /// The sphere's radius.
    pub sphere: f64,
    /// The clearance every piece needs.
    pub need: f64,
    /// The number of obstacles.
    pub obstacles: usize,
    /// What failed.
    pub reason: String,
}

/// Why a centre finds no route in space.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpaceRouteFailure {
    /// An end is already too near an obstacle.
    #[error("the sphere about the {end}'s centroid is within {clearance:.6} of an obstacle")]
    EndBlocked {
        /// `"start"` or `"goal"`.
        end: &'static str,
        /// Its clearance (0 when inside).
        clearance: f64,
    },
    /// The roadmap joins no way between the ends.
    #[error("the roadmap ({free} free samples of {ROUTE_SAMPLES}) joins no way from the start's centroid to the goal's")]
    NoWay {
        /// The samples clear of every obstacle.
        free: usize,
    },
}

/// The clearance of the segment from `a` to `b`: the least lower bound over obstacles.
fn clearance(obstacles: &[Obstacle], a: &[f64; 3], b: &[f64; 3]) -> f64 {
    obstacles.iter().map(|o| o.segment_lower_bound(a, b)).fold(f64::INFINITY, f64::min)
}

/// A route for a centre that must keep `need` from every obstacle, from `from` to `to`:
/// the straight line if it is clear, else a seeded roadmap ([`ROUTE_SAMPLES`] uniform
/// samples in the scene's box grown by `need`, each joined to its nearest), Dijkstra's
/// shortest way over the clear pieces, shortcut greedily.
pub fn plan_route(from: [f64; 3], to: [f64; 3], obstacles: &[Obstacle], need: f64, seed: u64) -> Result<SpaceRoute, SpaceRouteFailure> {
    let straight_length = distance(&from, &to);
    let finish = |points: Vec<[f64; 3]>| {
        let mut lengths = vec![0.0];
        for w in points.windows(2) {
            lengths.push(lengths[lengths.len() - 1] + distance(&w[0], &w[1]));
        }
        let total = lengths[lengths.len() - 1];
        let n = points.len();
        let knots: Vec<f64> = (0..n)
            .map(|i| match i {
                0 => 0.0,
                _ if i == n - 1 => 1.0,
                _ if total > 0.0 => lengths[i] / total,
                _ => i as f64 / (n - 1) as f64,
            })
            .collect();
        SpaceRoute {
            points,
            knots,
            clear_by: need,
            length: total,
            straight_length,
        }
    };
    let clear = |a: &[f64; 3], b: &[f64; 3]| clearance(obstacles, a, b) > need;
    for (end, p) in [("start", &from), ("goal", &to)] {
        if !clear(p, p) {
            return Err(SpaceRouteFailure::EndBlocked {
                end,
                clearance: clearance(obstacles, p, p).max(0.0),
            });
        }
    }
    if clear(&from, &to) {
        return Ok(finish(vec![from, to]));
    }
    // The scene's box, grown by the clearance needed and a margin.
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for o in obstacles {
        let b = o.aabb::<3>();
        for c in 0..3 {
            lo[c] = lo[c].min(b.lo[c]);
            hi[c] = hi[c].max(b.hi[c]);
        }
    }
    for p in [from, to] {
        for c in 0..3 {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    let grow = 2.0 * need + 1e-3 * straight_length.max(1.0);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut nodes = vec![from, to];
    for _ in 0..ROUTE_SAMPLES {
        let p: [f64; 3] = std::array::from_fn(|c| {
            let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            lo[c] - grow + u * (hi[c] - lo[c] + 2.0 * grow)
        });
        if clear(&p, &p) {
            nodes.push(p);
        }
    }
    let m = nodes.len();
    let adjacency: Vec<Vec<(usize, f64)>> = (0..m)
        .map(|i| {
            let mut near: Vec<(usize, f64)> = (0..m).filter(|&j| j != i).map(|j| (j, distance(&nodes[i], &nodes[j]))).collect();
            near.sort_by(|a, b| a.1.total_cmp(&b.1));
            near.truncate(NEIGHBOURS);
            near
        })
        .collect();
    // Neighbourhoods made symmetric, so that a way found one way round exists both ways.
    let mut symmetric = adjacency.clone();
    for (i, list) in adjacency.iter().enumerate() {
        for &(j, c) in list {
            if !symmetric[j].iter().any(|&(k, _)| k == i) {
                symmetric[j].push((i, c));
            }
        }
    }
    let cache = std::cell::RefCell::new(std::collections::HashMap::new());
    let usable = |i: usize, j: usize| {
        *cache
            .borrow_mut()
            .entry((i.min(j), i.max(j)))
            .or_insert_with(|| clear(&nodes[i], &nodes[j]))
    };
    let Some(way) = crate::route::dijkstra(&symmetric, 0, 1, usable) else {
        return Err(SpaceRouteFailure::NoWay { free: m - 2 });
    };
    // Greedy shortcuts: from each corner, the farthest later one in plain sight.
    let mut points = vec![nodes[way[0]]];
    let mut i = 0;
    while i < way.len() - 1 {
        let j = (i + 1..way.len())
            .rev()
            .find(|&j| clear(&nodes[way[i]], &nodes[way[j]]))
            .unwrap_or(i + 1);
        points.push(nodes[way[j]]);
        i = j;
    }
    Ok(finish(points))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_route_round_a_ball_keeps_its_clearance_and_is_shorter_than_a_wide_detour() {
        let ball = Obstacle::sphere([5.0, 0.0, 0.0], 2.0).unwrap();
        let route = plan_route([0.0, 0.0, 0.0], [10.0, 0.0, 0.0], std::slice::from_ref(&ball), 1.0, 1).expect("a way round");
        assert!(route.points.len() >= 3, "{route:?}");
        for w in route.points.windows(2) {
            assert!(ball.segment_lower_bound(&w[0], &w[1]) > 1.0);
        }
        // Dense samples of the centre keep the clearance too.
        for k in 0..=1000 {
            let (c, _) = route.at(k as f64 / 1000.0);
            assert!(ball.signed_distance(&c) > 1.0 - 1e-9);
        }
        assert!(
            route.length > route.straight_length && route.length < 2.0 * route.straight_length,
            "{route:?}"
        );
        route.check(&[0.0; 3], &[10.0, 0.0, 0.0]).expect("a valid route");
    }

    #[test]
    fn applying_a_route_moves_a_path_by_the_offset_exactly_and_keeps_its_ends() {
        use crate::path::GroupPath;
        let route = SpaceRoute {
            points: vec![[0.0; 3], [2.0, 3.0, 1.0], [4.0, 0.0, 0.0]],
            knots: vec![0.0, 0.4, 1.0],
            clear_by: 0.0,
            length: 0.0,
            straight_length: 4.0,
        };
        let knots = vec![0.0, 0.25, 0.7, 1.0];
        let positions = vec![[0.5, 0.0, 0.0], [1.0, 1.0, 0.0], [3.0, 0.5, 0.2], [4.5, 0.0, 0.0]];
        let derivatives = vec![[1.0, 2.0, 0.0], [2.0, 0.0, 1.0], [3.0, -1.0, 0.0], [1.0, 0.0, 0.0]];
        let (k, p, d) = route.apply(&knots, &positions, &derivatives);
        assert_eq!(k, vec![0.0, 0.25, 0.4, 0.7, 1.0]);
        assert_eq!((p[0], p[4]), (positions[0], positions[3]));
        let before = crate::path::HermitePath::try_new(knots, 1, positions, derivatives).unwrap();
        let after = crate::path::HermitePath::try_new(k, 1, p, d).unwrap();
        for i in 1..100 {
            let s = i as f64 / 100.0;
            let (c, _) = route.at(s);
            let want: [f64; 3] = std::array::from_fn(|j| before.position(0, s)[j] + c[j] - s * 4.0 * f64::from(j == 0));
            let got = after.position(0, s);
            for j in 0..3 {
                assert!((want[j] - got[j]).abs() < 1e-12, "s {s}: {want:?} vs {got:?}");
            }
        }
    }

    #[test]
    fn a_closed_room_has_no_route() {
        let walls = [
            Obstacle::cuboid([-5.0, -5.0, -5.0], [5.0, 5.0, -4.0]).unwrap(),
            Obstacle::cuboid([-5.0, -5.0, 4.0], [5.0, 5.0, 5.0]).unwrap(),
            Obstacle::cuboid([-5.0, -5.0, -5.0], [-4.0, 5.0, 5.0]).unwrap(),
            Obstacle::cuboid([4.0, -5.0, -5.0], [5.0, 5.0, 5.0]).unwrap(),
            Obstacle::cuboid([-5.0, -5.0, -5.0], [5.0, -4.0, 5.0]).unwrap(),
            Obstacle::cuboid([-5.0, 4.0, -5.0], [5.0, 5.0, 5.0]).unwrap(),
        ];
        let e = plan_route([0.0; 3], [10.0, 0.0, 0.0], &walls, 0.5, 1).unwrap_err().to_string();
        assert!(e.contains("joins no way") || e.contains("within"), "{e}");
    }
}
