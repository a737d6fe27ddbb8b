//! The group's route among stationary obstacles (Sec. III.C): the disc that holds the
//! group at every instant travels as one agent, on the shortest path for its centre
//! among the obstacles grown by the disc's radius.
//!
//! The obstacles are grown exactly: a polygon grown by ρ is bounded by its edges moved
//! out by ρ and arcs of radius ρ about its convex vertices, a disc by a disc ρ larger.
//! The shortest path is then made of segments tangent to those circles and arcs along
//! them (a tangent visibility graph: the convex vertices' circles, the grown discs, and
//! the two ends), found by Dijkstra's algorithm. The route is C¹ (segments meet arcs
//! tangentially), so the group's speed along it is continuous.
//!
//! A [`Detour`] moves a group path onto a route: every agent adds route(σ) minus the
//! straight line between the route's ends, at the path's knots and at knots the route
//! adds (its junctions and its arcs cut into short pieces). Hermite cubics reproduce
//! the group path at added knots exactly, and agents compute the same detour on board
//! from the route alone.

use crate::geometry::obstacle::point_segment_distance;
use crate::geometry::{Obstacle, Shape};
use crate::path::HermitePath;
use serde::{Deserialize, Serialize};

// The route and the detour are motion data (plan files store them, agents apply them):
// they live in the motion crate.
pub use formshift_motion::route::{AgentRows, Detour, Ends, Route, RoutePiece, MAX_ARC_STEP};

/// Why no route was found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RouteError {
    /// The disc about one end already overlaps an obstacle.
    #[error("the disc of radius {radius:.6} about the {end} ({at:?}) comes within {distance:.6} of obstacles[{obstacle}]: there is no room for it there")]
    EndBlocked {
        /// "start" or "goal".
        end: &'static str,
        /// The end point.
        at: [f64; 2],
        /// The disc's radius.
        radius: f64,
        /// The obstacle.
        obstacle: usize,
        /// Its distance from the end point.
        distance: f64,
    },
    /// A route exists but goes a long way round (a reason to try a smaller disc).
    #[error("the group's disc goes the long way round: {length:.6} against the straight line's {straight:.6}")]
    Longer {
        /// The route's length.
        length: f64,
        /// The straight line's.
        straight: f64,
    },
    /// The ends are not connected for a disc of this radius.
    #[error("no route for a disc of radius {radius:.6}: the obstacles close every passage")]
    NoRoute {
        /// The disc's radius.
        radius: f64,
    },
}

/// A circle of the tangent graph.
#[derive(Clone, Copy, Debug)]
struct Circle {
    center: [f64; 2],
    radius: f64,
    /// Polygon vertex circles: (obstacle, vertex), for the cheap tangency test.
    vertex: Option<(usize, usize)>,
}

/// The shortest route for the centre of a disc of radius `rho` from `from` to `to` among
/// the obstacles, keeping at least `rho − slack` from every one.
#[allow(
    clippy::too_many_lines,
    reason = "the tangent graph's circles, nodes and edges are built with the same tangency tests and searched at once"
)]
pub fn plan_route(from: [f64; 2], to: [f64; 2], obstacles: &[Obstacle], rho: f64, slack: f64) -> Result<Route, RouteError> {
    let keep = rho - slack;
    for (end, at) in [("start", from), ("goal", to)] {
        for (k, o) in obstacles.iter().enumerate() {
            let d = o.signed_distance(&at);
            if !(d >= keep) {
                return Err(RouteError::EndBlocked {
                    end,
                    at,
                    radius: rho,
                    obstacle: k,
                    distance: d,
                });
            }
        }
    }
    let boxes: Vec<crate::geometry::Aabb<2>> = obstacles.iter().map(|o| o.aabb::<2>()).collect();
    let segment_free = |a: [f64; 2], b: [f64; 2]| -> bool {
        let seg = crate::geometry::Aabb::of_points(&[a, b]);
        obstacles
            .iter()
            .zip(&boxes)
            .all(|(o, bx)| bx.distance_2(&seg).sqrt() >= keep || o.segment_lower_bound(&a, &b) >= keep)
    };
    if segment_free(from, to) {
        return Ok(Route::straight(from, to));
    }
    let mut circles = vec![
        Circle {
            center: from,
            radius: 0.0,
            vertex: None,
        },
        Circle {
            center: to,
            radius: 0.0,
            vertex: None,
        },
    ];
    for (k, o) in obstacles.iter().enumerate() {
        match o.shape() {
            Shape::Polygon(p) => {
                for (v, &c) in p.vertices().iter().enumerate() {
                    if p.is_convex_vertex(v) {
                        circles.push(Circle {
                            center: c,
                            radius: rho,
                            vertex: Some((k, v)),
                        });
                    }
                }
            }
            Shape::Circle { center, radius } => circles.push(Circle {
                center: *center,
                radius: radius + rho,
                vertex: None,
            }),
            _ => {}
        }
    }
    // A tangent point on a vertex circle must lie outside the polygon's grown edges
    // next to that vertex (else the route would cut into the grown polygon).
    let tangent_ok = |c: &Circle, p: [f64; 2]| -> bool {
        let Some((k, v)) = c.vertex else { return true };
        let Shape::Polygon(poly) = obstacles[k].shape() else { return true };
        let vs = poly.vertices();
        let n = vs.len();
        let (prev, next) = (vs[(v + n - 1) % n], vs[(v + 1) % n]);
        point_segment_distance(p, prev, vs[v]) >= keep && point_segment_distance(p, vs[v], next) >= keep
    };
    // Nodes: (circle, angle, orientation ±1); start and goal are nodes 0 and 1.
    let mut nodes: Vec<(usize, f64, f64)> = vec![(0, 0.0, 0.0), (1, 0.0, 0.0)];
    let mut edges: Vec<Vec<(usize, f64)>> = vec![Vec::new(), Vec::new()];
    let add_node = |nodes: &mut Vec<(usize, f64, f64)>, edges: &mut Vec<Vec<(usize, f64)>>, c: usize, angle: f64, o: f64| -> usize {
        if c < 2 {
            return c;
        }
        nodes.push((c, angle, o));
        edges.push(Vec::new());
        nodes.len() - 1
    };
    let angle_of = |c: &Circle, p: [f64; 2]| (p[1] - c.center[1]).atan2(p[0] - c.center[0]);
    let orientation = |c: &Circle, p: [f64; 2], dir: [f64; 2]| -> f64 {
        // +1 when the centre lies to the left of the direction of travel (turning left).
        let to_center = [c.center[0] - p[0], c.center[1] - p[1]];
        (dir[0] * to_center[1] - dir[1] * to_center[0]).signum()
    };
    for i in 0..circles.len() {
        for j in i + 1..circles.len() {
            let (a, b) = (circles[i], circles[j]);
            let d = [b.center[0] - a.center[0], b.center[1] - a.center[1]];
            let dist = d[0].hypot(d[1]);
            if !(dist > 0.0) {
                continue;
            }
            let u = [d[0] / dist, d[1] / dist];
            let perp = [-u[1], u[0]];
            for s in [1.0, -1.0] {
                let k = (a.radius - s * b.radius) / dist;
                if !(k.abs() < 1.0) {
                    continue;
                }
                let h = (1.0 - k * k).sqrt();
                let sides: &[f64] = if a.radius == 0.0 && b.radius == 0.0 { &[1.0] } else { &[1.0, -1.0] };
                for &e in sides {
                    let nrm = [k * u[0] + e * h * perp[0], k * u[1] + e * h * perp[1]];
                    let p = [a.center[0] + a.radius * nrm[0], a.center[1] + a.radius * nrm[1]];
                    let q = [b.center[0] + s * b.radius * nrm[0], b.center[1] + s * b.radius * nrm[1]];
                    if !(tangent_ok(&a, p) && tangent_ok(&b, q) && segment_free(p, q)) {
                        continue;
                    }
                    let len = (q[0] - p[0]).hypot(q[1] - p[1]);
                    let dir = [
                        (q[0] - p[0]) / len.max(f64::MIN_POSITIVE),
                        (q[1] - p[1]) / len.max(f64::MIN_POSITIVE),
                    ];
                    let (oa, ob) = (orientation(&a, p, dir), orientation(&b, q, dir));
                    let na = add_node(&mut nodes, &mut edges, i, angle_of(&a, p), oa);
                    let nb = add_node(&mut nodes, &mut edges, j, angle_of(&b, q), ob);
                    edges[na].push((nb, len));
                    // The reverse traversal turns the other way round both circles.
                    let ra = add_node(&mut nodes, &mut edges, i, angle_of(&a, p), -oa);
                    let rb = add_node(&mut nodes, &mut edges, j, angle_of(&b, q), -ob);
                    edges[rb].push((ra, len));
                }
            }
        }
    }
    // Arcs: along each circle, in each orientation, from a tangent point to the next.
    let mut by_circle: std::collections::HashMap<(usize, i8), Vec<usize>> = std::collections::HashMap::new();
    for (id, &(c, _, o)) in nodes.iter().enumerate().skip(2) {
        by_circle.entry((c, o as i8)).or_default().push(id);
    }
    let arc_free = |c: &Circle, a0: f64, sweep: f64| -> bool {
        let steps = ((sweep.abs() * c.radius / (0.25 * slack).max(1e-300)).ceil() as usize).clamp(8, 4096);
        (0..=steps).all(|k| {
            let a = a0 + sweep * k as f64 / steps as f64;
            let p = [c.center[0] + c.radius * a.cos(), c.center[1] + c.radius * a.sin()];
            obstacles.iter().zip(&boxes).all(|(o, bx)| {
                bx.distance_2(&crate::geometry::Aabb::point(p)).sqrt() >= keep || o.signed_distance(&p) >= keep - 0.25 * slack
            })
        })
    };
    let mut arc_edges: Vec<(usize, usize, f64)> = Vec::new();
    for ((c, o), mut ids) in by_circle {
        let circle = circles[c];
        ids.sort_by(|&x, &y| nodes[x].1.total_cmp(&nodes[y].1));
        let m = ids.len();
        for (pos, &id) in ids.iter().enumerate() {
            // Counter-clockwise (o = +1) to the next angle up, clockwise to the next down.
            let next = if o > 0 { ids[(pos + 1) % m] } else { ids[(pos + m - 1) % m] };
            if next == id {
                continue;
            }
            let (a0, a1) = (nodes[id].1, nodes[next].1);
            let mut sweep = if o > 0 { a1 - a0 } else { a0 - a1 };
            if sweep <= 0.0 {
                sweep += 2.0 * std::f64::consts::PI;
            }
            let signed = if o > 0 { sweep } else { -sweep };
            if arc_free(&circle, a0, signed) {
                arc_edges.push((id, next, circle.radius * sweep));
            }
        }
    }
    for (a, b, w) in arc_edges {
        edges[a].push((b, w));
    }
    let Some(chain) = dijkstra(&edges, 0, 1, |_, _| true) else {
        return Err(RouteError::NoRoute { radius: rho });
    };
    let point_of = |id: usize| -> [f64; 2] {
        let (c, a, _) = nodes[id];
        let circle = circles[c];
        [
            circle.center[0] + circle.radius * a.cos(),
            circle.center[1] + circle.radius * a.sin(),
        ]
    };
    let mut pieces = Vec::new();
    for w in chain.windows(2) {
        let (x, y) = (w[0], w[1]);
        let same_circle = x >= 2 && y >= 2 && nodes[x].0 == nodes[y].0;
        if same_circle {
            let (c, a0, o) = nodes[x];
            let a1 = nodes[y].1;
            let mut sweep = if o > 0.0 { a1 - a0 } else { a0 - a1 };
            if sweep <= 0.0 {
                sweep += 2.0 * std::f64::consts::PI;
            }
            let circle = circles[c];
            // Consecutive arcs on one circle merge.
            if let Some(RoutePiece::Arc { center, sweep: s, .. }) = pieces.last_mut() {
                if *center == circle.center && s.signum() == o {
                    *s += o * sweep;
                    continue;
                }
            }
            pieces.push(RoutePiece::Arc {
                center: circle.center,
                radius: circle.radius,
                start: a0,
                sweep: o * sweep,
            });
        } else {
            let (p, q) = (point_of(x), point_of(y));
            if p != q {
                pieces.push(RoutePiece::Line { from: p, to: q });
            }
        }
    }
    Ok(Route { pieces })
}

/// The travelling disc's route among the obstacles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RouteReport {
    /// The disc that travels: the tight radius plus the agent radius, the clearance
    /// and a small slack for the Hermite cubics on the route's arcs.
    pub disc_radius: f64,
    /// Length of the frame's route.
    pub route_length: f64,
    /// Length of the straight line between the frame's ends.
    pub straight_length: f64,
    /// The route's turning points, its ends included.
    pub waypoints: Vec<[f64; 2]>,
}

/// A group's route: the report, and the detour when the route is not the straight line.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupRoute {
    /// Figures.
    pub report: RouteReport,
    /// The detour of the group path (`None`: the straight line is clear).
    pub detour: Option<Detour>,
}

/// The group has no route among the obstacles.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", self.describe())]
pub struct NoGroupRoute {
    /// Why the route planner found none.
    pub reason: RouteError,
    /// The disc's radius.
    pub disc: f64,
    /// The group's tight radius about its frame.
    pub tight: f64,
    /// The text's Fujiwara radius, for the homotopy method.
    pub fujiwara: Option<f64>,
    /// The widest disc that has a route.
    pub widest: f64,
    /// The compact travel formation's disc, when it was tried too.
    pub compact: Option<f64>,
}

impl NoGroupRoute {
    fn describe(&self) -> String {
        let fujiwara = self
            .fujiwara
            .map_or(String::new(), |f| format!("; the text's Fujiwara bound would be {f:.6}"));
        let disc = format!(
            "the group's disc has radius {:.6} (its tight radius {:.6} plus the agent radius and the clearance{fujiwara})",
            self.disc, self.tight
        );
        if let RouteError::Longer { length, straight } = self.reason {
            return format!("{disc}: its route goes the long way round, {length:.6} against the straight line's {straight:.6}");
        }
        let compact = self.compact.map_or(String::new(), |c| {
            format!("; gathered into a compact travel formation it needs a disc of radius {c:.6}, which finds no way either")
        });
        format!(
            "{}. {}{compact}; the widest disc with a route has radius {:.6}",
            self.reason,
            capitalised(&disc),
            self.widest
        )
    }
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map_or(String::new(), |f| f.to_uppercase().collect::<String>() + c.as_str())
}

/// Routes a planar group path whose frame moves straight from `from` to `to` (in σ),
/// holding every agent within `tight` of it: the disc of radius tight + `keep` (the
/// agents' radius and clearance) plus a small slack travels among the obstacles.
pub fn route_group(
    path: &crate::path::HermitePath<2>,
    from: [f64; 2],
    to: [f64; 2],
    obstacles: &[Obstacle],
    keep: f64,
    tight: f64,
    fujiwara: Option<f64>,
) -> Result<GroupRoute, NoGroupRoute> {
    let base = tight + keep;
    // Room for the Hermite cubics on the arcs (2·10⁻⁷ of the radius) and the
    // verifier's accuracy, many times over.
    let slack = 1e-4 * base.max(1e-300);
    let disc = base + slack;
    let route = plan_route(from, to, obstacles, disc, 0.5 * slack).map_err(|reason| NoGroupRoute {
        reason,
        disc,
        tight,
        fujiwara,
        widest: widest_passing(from, to, obstacles, slack, disc),
        compact: None,
    })?;
    let straight = Route::straight(from, to);
    let report = RouteReport {
        disc_radius: disc,
        route_length: route.length(),
        straight_length: straight.length(),
        waypoints: route.waypoints(),
    };
    let detour = (route != straight).then(|| Detour {
        route,
        path_knots: path.knots().to_vec(),
        window: None,
        relative: false,
    });
    Ok(GroupRoute { report, detour })
}

/// The widest disc that has a route (bisection to 0.1% of `disc`), for the refusal.
pub(crate) fn widest_passing(from: [f64; 2], to: [f64; 2], obstacles: &[Obstacle], slack: f64, disc: f64) -> f64 {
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

/// Certified largest distance of an agent from the line from `from` to `to` (in σ)
/// over the path, and the largest distance actually attained.
pub fn tight_radius<const D: usize>(path: &HermitePath<D>, from: [f64; D], to: [f64; D]) -> (f64, f64) {
    tight_radius_within(path, from, to, [0.0, 1.0])
}

/// [`tight_radius`] over the segments within `range` of σ only.
pub fn tight_radius_within<const D: usize>(path: &HermitePath<D>, from: [f64; D], to: [f64; D], range: [f64; 2]) -> (f64, f64) {
    let n = path.agents();
    let knots = path.knots();
    let inside = |s: f64| s >= range[0] && s <= range[1];
    let line = |s: f64| -> [f64; D] { std::array::from_fn(|c| from[c] + s * (to[c] - from[c])) };
    let norm = |p: &[f64; D]| p.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut attained: f64 = 0.0;
    for (i, &s) in knots.iter().enumerate().filter(|(_, &s)| inside(s)) {
        let c = line(s);
        for j in 0..n {
            let p = path.positions()[i * n + j];
            attained = attained.max(norm(&std::array::from_fn(|k| p[k] - c[k])));
        }
    }
    let tol = 1e-9 * attained.max(1e-300);
    let mut bound = attained;
    for seg in 0..path.segment_count() {
        let (s0, s1) = (knots[seg], knots[seg + 1]);
        if !(inside(s0) && inside(s1)) {
            continue;
        }
        let (c0, c1) = (line(s0), line(s1));
        for j in 0..n {
            let cp = path.control_points(seg, j);
            // The line is a cubic too: its control points are at thirds.
            let rel: [[f64; D]; 4] = std::array::from_fn(|k| {
                let f = k as f64 / 3.0;
                std::array::from_fn(|c| cp[k][c] - (c0[c] + f * (c1[c] - c0[c])))
            });
            let mut stack = vec![(rel, 0u32)];
            while let Some((piece, depth)) = stack.pop() {
                let upper = piece.iter().map(norm).fold(0.0, f64::max);
                let mid = crate::path::bezier_point(&piece, 0.5);
                attained = attained.max(norm(&mid));
                if upper <= attained + tol || depth >= 40 {
                    bound = bound.max(upper);
                    continue;
                }
                let (l, r) = crate::path::bezier_split(&piece);
                stack.push((l, depth + 1));
                stack.push((r, depth + 1));
            }
        }
    }
    (bound.max(attained), attained)
}

/// Cheapest route from `from` to `to` over the edges `usable` allows (ties broken by index).
pub(crate) fn dijkstra(
    adjacency: &[Vec<(usize, f64)>],
    from: usize,
    to: usize,
    usable: impl Fn(usize, usize) -> bool,
) -> Option<Vec<usize>> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    #[derive(PartialEq)]
    struct Key(f64);
    impl Eq for Key {}
    impl PartialOrd for Key {
        fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
            Some(self.cmp(other))
        }
    }
    impl Ord for Key {
        fn cmp(&self, other: &Self) -> std::cmp::Ordering {
            self.0.total_cmp(&other.0)
        }
    }
    let n = adjacency.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut previous = vec![usize::MAX; n];
    let mut heap = BinaryHeap::new();
    dist[from] = 0.0;
    heap.push(Reverse((Key(0.0), from)));
    while let Some(Reverse((Key(d), i))) = heap.pop() {
        if d > dist[i] {
            continue;
        }
        if i == to {
            break;
        }
        for &(j, c) in &adjacency[i] {
            if !usable(i, j) {
                continue;
            }
            let nd = d + c;
            if nd < dist[j] {
                dist[j] = nd;
                previous[j] = i;
                heap.push(Reverse((Key(nd), j)));
            }
        }
    }
    if !dist[to].is_finite() {
        return None;
    }
    let mut route = vec![to];
    while route[route.len() - 1] != from {
        route.push(previous[route[route.len() - 1]]);
    }
    route.reverse();
    Some(route)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> Obstacle {
        Obstacle::polygon(&[[x0, y0], [x1, y0], [x1, y1], [x0, y1]]).expect("a square")
    }

    #[test]
    fn around_a_disc_the_route_is_the_closed_form() {
        // From (−5, 0) to (5, 0) round a disc of radius 1 at the origin, for a disc of
        // radius 1: the grown disc has radius 2; the shortest path is two tangents of
        // length √(25 − 4) and the arc between them.
        let o = [Obstacle::circle([0.0, 0.0], 1.0).expect("a disc")];
        let route = plan_route([-5.0, 0.0], [5.0, 0.0], &o, 1.0, 1e-6).expect("a route");
        let tangent = (25.0f64 - 4.0).sqrt();
        let half_arc = std::f64::consts::FRAC_PI_2 - (2.0f64 / 5.0).acos();
        let expected = 2.0 * tangent + 2.0 * 2.0 * half_arc;
        assert!((route.length() - expected).abs() < 1e-9, "{} against {expected}", route.length());
        // C¹: d/dσ is continuous across the pieces.
        for &s in &route.knots() {
            let (a, b) = (route.at(s - 1e-9).1, route.at(s + 1e-9).1);
            assert!((a[0] - b[0]).hypot(a[1] - b[1]) < 1e-5 * route.length(), "a kink at σ = {s}");
        }
        // Every point keeps the disc's radius from the obstacle.
        for k in 0..=1000 {
            let (p, _) = route.at(k as f64 / 1000.0);
            assert!(o[0].signed_distance(&p) >= 1.0 - 1e-9, "too close at {p:?}");
        }
    }

    #[test]
    fn a_free_straight_line_is_kept_and_blocked_passages_are_refused() {
        let wall = [square(4.0, -10.0, 5.0, 10.0)];
        let route = plan_route([0.0, 0.0], [3.0, 0.0], &wall, 0.5, 1e-6).expect("a route");
        assert_eq!(route, Route::straight([0.0, 0.0], [3.0, 0.0]), "nothing in the way");
        // A room with a door of width 2 in its right wall: a disc of radius 0.9 leaves
        // through it, one of 1.1 cannot leave at all.
        let room = [
            square(-11.0, -11.0, 11.0, -10.0),
            square(-11.0, 10.0, 11.0, 11.0),
            square(-11.0, -10.0, -10.0, 10.0),
            square(10.0, 1.0, 11.0, 10.0),
            square(10.0, -10.0, 11.0, -1.0),
        ];
        let route = plan_route([0.0, 3.0], [15.0, 3.0], &room, 0.9, 1e-6).expect("through the door");
        assert!(
            route.length() > 15.0 && route.length() < 16.5,
            "it dips to the door: {}",
            route.length()
        );
        for k in 0..=2000 {
            let (p, _) = route.at(k as f64 / 2000.0);
            for o in &room {
                assert!(o.signed_distance(&p) >= 0.9 - 1e-6, "too close at {p:?}");
            }
        }
        assert_eq!(
            plan_route([0.0, 3.0], [15.0, 3.0], &room, 1.1, 1e-6),
            Err(RouteError::NoRoute { radius: 1.1 }),
            "too wide for the door"
        );
        assert!(matches!(
            plan_route([0.0, 0.0], [9.0, 0.0], &wall, 4.5, 1e-6),
            Err(RouteError::EndBlocked { end: "start", .. })
        ));
    }

    #[test]
    fn a_detour_keeps_the_path_at_its_knots_and_adds_the_route() {
        // Two agents side by side, a straight group path from x = 0 to x = 10.
        let path = crate::path::HermitePath::try_new(
            vec![0.0, 0.5, 1.0],
            2,
            vec![[0.0, 0.0], [0.0, 1.0], [5.0, 0.0], [5.0, 1.0], [10.0, 0.0], [10.0, 1.0]],
            vec![[10.0, 0.0]; 6],
        )
        .expect("a valid path");
        let o = [Obstacle::circle([5.0, 0.5], 1.0).expect("a disc")];
        let route = plan_route([0.0, 0.5], [10.0, 0.5], &o, 1.0, 1e-6).expect("a route");
        let detour = Detour {
            route: route.clone(),
            path_knots: path.knots().to_vec(),
            window: None,
            relative: false,
        };
        let moved = detour.apply_to_path(&path);
        use crate::path::GroupPath;
        for k in 0..=100 {
            let s = k as f64 / 100.0;
            let (c, _) = route.at(s);
            // The two agents stay 0.5 either side of the route's point (to the Hermite
            // cubics' accuracy on the arcs).
            for (j, dy) in [(0, -0.5), (1, 0.5)] {
                let p = moved.position(j, s);
                assert!(
                    (p[0] - c[0]).abs() < 1e-4 && (p[1] - (c[1] + dy)).abs() < 1e-4,
                    "agent {j} at σ = {s}: {p:?} against {c:?}"
                );
            }
        }
        assert_eq!(moved.positions()[0], [0.0, 0.0], "the start is kept");
    }
}
