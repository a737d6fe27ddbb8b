//! Routes of a group's frame among obstacles, as plan files store them, and the
//! detour that moves a group path onto one (the planner that finds a route lives with
//! the planners; agents and readers only apply it).
//!
//! A [`Detour`] moves a group path onto a route: every agent adds route(σ) minus the
//! straight line between the route's ends, at the path's knots and at knots the route
//! adds (its junctions and its arcs cut into short pieces). Hermite cubics reproduce
//! the group path at added knots exactly, and agents compute the same detour on board
//! from the route alone. In space, a [`SpaceRoute`] of straight pieces does the same
//! for the group's bounding sphere.

use crate::data::{DataError, DataRule};
use crate::path::{GroupPath, HermitePath, MAX_COORDINATE};
use serde::{Deserialize, Serialize};

/// Largest angle of an arc between two knots of a detour (a Hermite cubic departs from
/// an arc of angle θ by about 4·10⁻⁴ θ⁴ of its radius: 2·10⁻⁷ here).
pub const MAX_ARC_STEP: f64 = std::f64::consts::PI / 16.0;

/// One piece of a route.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RoutePiece {
    /// A segment.
    Line {
        /// Start.
        from: [f64; 2],
        /// End.
        to: [f64; 2],
    },
    /// An arc of a circle, from angle `start` through the signed angle `sweep`
    /// (positive: counter-clockwise).
    Arc {
        /// Centre.
        center: [f64; 2],
        /// Radius.
        radius: f64,
        /// Angle of the arc's first point.
        start: f64,
        /// Signed angle swept.
        sweep: f64,
    },
}

impl RoutePiece {
    /// Length.
    pub fn length(&self) -> f64 {
        match *self {
            RoutePiece::Line { from, to } => (to[0] - from[0]).hypot(to[1] - from[1]),
            RoutePiece::Arc { radius, sweep, .. } => radius * sweep.abs(),
        }
    }

    /// Point and unit tangent at the fraction `u` of the piece.
    fn at(&self, u: f64) -> ([f64; 2], [f64; 2]) {
        match *self {
            RoutePiece::Line { from, to } => {
                let l = self.length().max(f64::MIN_POSITIVE);
                let t = [(to[0] - from[0]) / l, (to[1] - from[1]) / l];
                ([from[0] + u * (to[0] - from[0]), from[1] + u * (to[1] - from[1])], t)
            }
            RoutePiece::Arc {
                center,
                radius,
                start,
                sweep,
            } => {
                let a = start + u * sweep;
                let (s, c) = a.sin_cos();
                let turn = sweep.signum();
                ([center[0] + radius * c, center[1] + radius * s], [-turn * s, turn * c])
            }
        }
    }
}

/// A C¹ route from one point to another, parameterised by σ ∈ [0, 1] in proportion
/// to its length.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Route {
    /// The pieces in order.
    pub pieces: Vec<RoutePiece>,
}

impl Route {
    /// The straight route.
    pub fn straight(from: [f64; 2], to: [f64; 2]) -> Route {
        Route {
            pieces: vec![RoutePiece::Line { from, to }],
        }
    }

    /// Total length.
    pub fn length(&self) -> f64 {
        self.pieces.iter().map(RoutePiece::length).sum()
    }

    /// The first point.
    pub fn from(&self) -> [f64; 2] {
        self.pieces.first().map_or([0.0; 2], |p| p.at(0.0).0)
    }

    /// The last point.
    pub fn to(&self) -> [f64; 2] {
        self.pieces.last().map_or([0.0; 2], |p| p.at(1.0).0)
    }

    /// Position and d/dσ at σ.
    pub fn at(&self, sigma: f64) -> ([f64; 2], [f64; 2]) {
        let total = self.length();
        let mut left = sigma.clamp(0.0, 1.0) * total;
        for (i, p) in self.pieces.iter().enumerate() {
            let l = p.length();
            if left <= l || i + 1 == self.pieces.len() {
                let (x, t) = p.at(if l > 0.0 { (left / l).clamp(0.0, 1.0) } else { 0.0 });
                return (x, [t[0] * total, t[1] * total]);
            }
            left -= l;
        }
        (self.from(), [0.0; 2])
    }

    /// The σ at which pieces meet and arcs are cut into steps of at most
    /// [`MAX_ARC_STEP`], the ends excluded.
    pub fn knots(&self) -> Vec<f64> {
        let total = self.length();
        if !(total > 0.0) {
            return Vec::new();
        }
        let mut knots = Vec::new();
        let mut at = 0.0;
        for p in &self.pieces {
            let l = p.length();
            let steps = match p {
                RoutePiece::Arc { sweep, .. } => (sweep.abs() / MAX_ARC_STEP).ceil().max(1.0) as usize,
                RoutePiece::Line { .. } => 1,
            };
            for k in 1..=steps {
                knots.push((at + l * k as f64 / steps as f64) / total);
            }
            at += l;
        }
        knots.pop();
        knots.retain(|&s| s > 0.0 && s < 1.0);
        knots
    }

    /// The turning points (arc centres are not on the route; their arcs' ends are).
    pub fn waypoints(&self) -> Vec<[f64; 2]> {
        let mut points = vec![self.from()];
        for p in &self.pieces {
            points.push(p.at(1.0).0);
        }
        points
    }
}

/// Every agent's first and last position, in agent order.
pub type Ends<'a> = (&'a [[f64; 2]], &'a [[f64; 2]]);

/// One agent's path: knots, positions and d/dσ at them.
pub type AgentRows = (Vec<f64>, Vec<[f64; 2]>, Vec<[f64; 2]>);

/// A group path moved onto a route: see the module's documentation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Detour {
    /// The route of the disc's centre.
    pub route: Route,
    /// The group path's own knots, before the route's were added.
    pub path_knots: Vec<f64>,
    /// The σ interval in which the frame travels the route, at rest at both ends (a
    /// smoothstep in σ); absent: all of [0, 1], in proportion to length.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<[f64; 2]>,
    /// The group path is relative to the frame's origin (a travel formation's chain):
    /// every agent adds the frame's position, not its departure from the straight line.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub relative: bool,
}

/// u with 3u² − 2u³ = v on [0, 1] (bisection: the same bits on board).
fn inverse_smoothstep(v: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if mid * mid * (3.0 - 2.0 * mid) < v {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Knots a travel window adds besides the route's: this many equal steps.
const WINDOW_STEPS: usize = 16;

/// Cubic Hermite value and d/ds on [s0, s1] at s.
fn hermite_at(s0: f64, s1: f64, p0: [f64; 2], d0: [f64; 2], p1: [f64; 2], d1: [f64; 2], s: f64) -> ([f64; 2], [f64; 2]) {
    let h = s1 - s0;
    let u = (s - s0) / h;
    let (u2, u3) = (u * u, u * u * u);
    let (h00, h10, h01, h11) = (2.0 * u3 - 3.0 * u2 + 1.0, u3 - 2.0 * u2 + u, -2.0 * u3 + 3.0 * u2, u3 - u2);
    let (g00, g10, g01, g11) = (
        6.0 * u2 - 6.0 * u,
        3.0 * u2 - 4.0 * u + 1.0,
        -6.0 * u2 + 6.0 * u,
        3.0 * u2 - 2.0 * u,
    );
    (
        std::array::from_fn(|c| h00 * p0[c] + h10 * h * d0[c] + h01 * p1[c] + h11 * h * d1[c]),
        std::array::from_fn(|c| (g00 * p0[c] + g01 * p1[c]) / h + g10 * d0[c] + g11 * d1[c]),
    )
}

impl Detour {
    /// What a reader checks: knots from 0 to 1, increasing; a route of finite pieces
    /// with positive length.
    pub fn check(&self) -> Result<(), DataError> {
        let k = &self.path_knots;
        if k.len() < 2 || k[0] != 0.0 || k[k.len() - 1] != 1.0 || k.windows(2).any(|w| !(w[1] > w[0])) {
            return Err(DataError::new("path_knots", DataRule::Knots));
        }
        let finite = |p: &[f64; 2]| p.iter().all(|x| x.is_finite() && x.abs() <= MAX_COORDINATE);
        for (i, piece) in self.route.pieces.iter().enumerate() {
            let ok = match piece {
                RoutePiece::Line { from, to } => finite(from) && finite(to),
                RoutePiece::Arc {
                    center,
                    radius,
                    start,
                    sweep,
                } => {
                    finite(center)
                        && radius.is_finite()
                        && *radius > 0.0
                        && start.is_finite()
                        && sweep.is_finite()
                        && sweep.abs() <= 2.0 * std::f64::consts::PI
                }
            };
            if !ok {
                return Err(DataError::new(format!("route.pieces[{i}]"), DataRule::BadPiece));
            }
        }
        if let Some([a, b]) = self.window {
            if !(0.0 <= a && a < b && b <= 1.0) {
                return Err(DataError::new("window", DataRule::Window { a, b, closed: true }));
            }
        }
        let length = self.route.length();
        if self.route.pieces.is_empty() || !(length > 0.0 && length.is_finite()) {
            return Err(DataError::new("route", DataRule::NoLength));
        }
        Ok(())
    }

    /// The knots of a detoured path: the path's and the route's, merged (a route knot
    /// within 1e-9 of a path knot is dropped).
    pub fn knots(&self) -> Vec<f64> {
        let mut knots = self.path_knots.clone();
        let added: Vec<f64> = match self.window {
            None => self.route.knots(),
            Some([a, b]) => {
                let mut v: Vec<f64> = self
                    .route
                    .knots()
                    .into_iter()
                    .map(|r| a + (b - a) * inverse_smoothstep(r))
                    .collect();
                v.extend((0..=WINDOW_STEPS).map(|k| a + (b - a) * k as f64 / WINDOW_STEPS as f64));
                v.sort_by(f64::total_cmp);
                v.retain(|&x| x > 0.0 && x < 1.0);
                v
            }
        };
        for s in added {
            let i = knots.partition_point(|&k| k < s);
            let near = |j: usize| knots.get(j).is_some_and(|&k| (k - s).abs() < 1e-9);
            if !(near(i) || (i > 0 && near(i - 1))) {
                knots.insert(i, s);
            }
        }
        knots
    }

    /// The frame's position and d/dσ at σ.
    pub fn frame_at(&self, sigma: f64) -> ([f64; 2], [f64; 2]) {
        match self.window {
            None => self.route.at(sigma),
            Some([a, b]) => {
                let u = ((sigma - a) / (b - a)).clamp(0.0, 1.0);
                let (r, dr) = self.route.at(u * u * (3.0 - 2.0 * u));
                let rate = 6.0 * u * (1.0 - u) / (b - a);
                (r, [dr[0] * rate, dr[1] * rate])
            }
        }
    }

    /// One agent's path (positions and d/dσ at [`Detour::path_knots`]) moved onto the
    /// route, at [`Detour::knots`]: the same arithmetic on board as in the planner.
    ///
    /// # Panics
    /// If `positions` and `derivatives` are not one per path knot ([`Detour::apply_at`]
    /// checks the knots).
    pub fn apply(&self, positions: &[[f64; 2]], derivatives: &[[f64; 2]]) -> AgentRows {
        assert!(
            positions.len() == self.path_knots.len() && derivatives.len() == self.path_knots.len(),
            "one position and one derivative per path knot"
        );
        let knots = self.knots();
        let (from, to) = (self.route.from(), self.route.to());
        let rate = [to[0] - from[0], to[1] - from[1]];
        let own = &self.path_knots;
        let mut out_p = Vec::with_capacity(knots.len());
        let mut out_d = Vec::with_capacity(knots.len());
        for &s in &knots {
            let i = own.partition_point(|&k| k < s);
            let (p, d) = if own.get(i) == Some(&s) {
                (positions[i], derivatives[i])
            } else {
                let j = i.clamp(1, own.len() - 1);
                hermite_at(
                    own[j - 1],
                    own[j],
                    positions[j - 1],
                    derivatives[j - 1],
                    positions[j],
                    derivatives[j],
                    s,
                )
            };
            let (r, dr) = self.frame_at(s);
            if self.relative {
                out_p.push([p[0] + r[0], p[1] + r[1]]);
                out_d.push([d[0] + dr[0], d[1] + dr[1]]);
                continue;
            }
            let line = [from[0] + s * rate[0], from[1] + s * rate[1]];
            // The route and the line share their ends: there the offset is exactly 0,
            // and the path keeps its start and goal to the last bit.
            let offset = if s == 0.0 || s == 1.0 {
                [0.0; 2]
            } else {
                [r[0] - line[0], r[1] - line[1]]
            };
            out_p.push([p[0] + offset[0], p[1] + offset[1]]);
            out_d.push([d[0] + dr[0] - rate[0], d[1] + dr[1] - rate[1]]);
        }
        (knots, out_p, out_d)
    }

    /// [`Detour::apply`], then the first and last positions set to `start` and `end`
    /// (a relative path plus the frame rounds the ends; the agent knows them exactly).
    pub fn apply_snapped(&self, positions: &[[f64; 2]], derivatives: &[[f64; 2]], start: [f64; 2], end: [f64; 2]) -> AgentRows {
        let (knots, mut p, d) = self.apply(positions, derivatives);
        let last = p.len() - 1;
        (p[0], p[last]) = (start, end);
        (knots, p, d)
    }

    /// [`Detour::apply`] to an agent's path at `knots`, which must be the path knots.
    pub fn apply_at(&self, knots: &[f64], positions: &[[f64; 2]], derivatives: &[[f64; 2]]) -> Option<AgentRows> {
        (knots == self.path_knots.as_slice() && positions.len() == knots.len() && derivatives.len() == knots.len())
            .then(|| self.apply(positions, derivatives))
    }

    /// The whole group path moved onto the route.
    pub fn apply_to_path(&self, path: &HermitePath<2>) -> HermitePath<2> {
        self.apply_to_path_ending(path, None)
    }

    /// [`Detour::apply_to_path`] with every agent's ends set as given (start, end).
    pub fn apply_to_path_ending(&self, path: &HermitePath<2>, ends: Option<Ends>) -> HermitePath<2> {
        let n = path.agents();
        let k = path.knots().len();
        let rows: Vec<AgentRows> = (0..n)
            .map(|j| {
                let p: Vec<[f64; 2]> = (0..k).map(|i| path.positions()[i * n + j]).collect();
                let d: Vec<[f64; 2]> = (0..k).map(|i| path.derivatives()[i * n + j]).collect();
                match ends {
                    Some((starts, finals)) => self.apply_snapped(&p, &d, starts[j], finals[j]),
                    None => self.apply(&p, &d),
                }
            })
            .collect();
        let knots = self.knots();
        let mut positions = Vec::with_capacity(knots.len() * n);
        let mut derivatives = Vec::with_capacity(knots.len() * n);
        for i in 0..knots.len() {
            for row in &rows {
                positions.push(row.1[i]);
                derivatives.push(row.2[i]);
            }
        }
        HermitePath::try_new(knots, n, positions, derivatives).expect("a detoured path keeps increasing knots and finite values")
    }

    /// [`Detour::apply_to_path`] for a path in D dimensions: `None` unless D is 2.
    pub fn apply_in<const D: usize>(&self, path: &HermitePath<D>) -> Option<HermitePath<D>> {
        if D != 2 {
            return None;
        }
        let (knots, n, p, d) = path.clone().into_parts();
        let two = |v: Vec<[f64; D]>| -> Vec<[f64; 2]> { v.into_iter().map(|x| [x[0], x[1]]).collect() };
        let planar = HermitePath::<2>::try_new(knots, n, two(p), two(d)).ok()?;
        let (knots, n, p, d) = self.apply_to_path(&planar).into_parts();
        let back = |v: Vec<[f64; 2]>| -> Vec<[f64; D]> { v.into_iter().map(|x| std::array::from_fn(|i| x[i])).collect() };
        HermitePath::try_new(knots, n, back(p), back(d)).ok()
    }
}

/// A route of straight pieces for the group's centre, with the σ of every corner.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpaceRoute {
    /// Corners, from the start's centroid to the goal's.
    pub points: Vec<[f64; 3]>,
    /// σ at each corner: 0 to 1, strictly increasing.
    pub knots: Vec<f64>,
    /// The sphere's radius grown by the agents' radius and the clearance: no obstacle is
    /// closer than this to any piece.
    pub clear_by: f64,
    /// The route's length, and the straight line's.
    pub length: f64,
    /// The straight line's length.
    pub straight_length: f64,
}

impl SpaceRoute {
    /// Checks a route read from a file: two points at least, as many knots, from 0 to 1
    /// strictly increasing, finite points starting at `from` and ending at `to`.
    pub fn check(&self, from: &[f64; 3], to: &[f64; 3]) -> Result<(), DataError> {
        let (p, k) = (&self.points, &self.knots);
        if p.len() < 2 {
            return Err(DataError::new(
                "points",
                DataRule::Count {
                    min: 2,
                    max: usize::MAX,
                    got: p.len(),
                },
            ));
        }
        if p.len() != k.len() {
            return Err(DataError::new(
                "knots",
                DataRule::Unmatched {
                    points: p.len(),
                    entries: k.len(),
                },
            ));
        }
        if p.iter().flatten().any(|x| !x.is_finite()) {
            return Err(DataError::new("points", DataRule::NotFinite));
        }
        if k[0] != 0.0 || k[k.len() - 1] != 1.0 || k.windows(2).any(|w| !(w[1] > w[0] + 1e-12)) {
            return Err(DataError::new("knots", DataRule::Knots));
        }
        if p[0] != *from || p[p.len() - 1] != *to {
            return Err(DataError::new("points", DataRule::Ends));
        }
        Ok(())
    }

    /// The centre and its d/dσ at σ.
    pub fn at(&self, s: f64) -> ([f64; 3], [f64; 3]) {
        let k = &self.knots;
        let i = k.partition_point(|&x| x <= s).clamp(1, k.len() - 1) - 1;
        let h = k[i + 1] - k[i];
        let u = ((s - k[i]) / h).clamp(0.0, 1.0);
        let (a, b) = (self.points[i], self.points[i + 1]);
        let (f, df) = (u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u) / h);
        (
            std::array::from_fn(|c| a[c] + f * (b[c] - a[c])),
            std::array::from_fn(|c| df * (b[c] - a[c])),
        )
    }

    /// One agent's path (knots, positions, d/dσ) moved onto the route: the route's knots
    /// inserted (the agent's cubic evaluated there, exactly), and at every knot the
    /// route's offset from the straight line `from` → `to` added; the ends stay the
    /// agent's own.
    pub fn apply(&self, knots: &[f64], positions: &[[f64; 3]], derivatives: &[[f64; 3]]) -> (Vec<f64>, Vec<[f64; 3]>, Vec<[f64; 3]>) {
        let (from, to) = (self.points[0], self.points[self.points.len() - 1]);
        let own = HermitePath::try_new(knots.to_vec(), 1, positions.to_vec(), derivatives.to_vec());
        let mut all: Vec<f64> = knots.iter().chain(&self.knots).copied().collect();
        all.sort_by(f64::total_cmp);
        all.dedup();
        let (mut p, mut d) = (Vec::with_capacity(all.len()), Vec::with_capacity(all.len()));
        for &s in &all {
            let (x, v) = match knots.iter().position(|&k| k == s) {
                Some(i) => (positions[i], derivatives[i]),
                None => match &own {
                    Ok(path) => (path.position(0, s), path.velocity(0, s)),
                    Err(_) => (positions[0], [0.0; 3]),
                },
            };
            let (c, dc) = self.at(s);
            p.push(std::array::from_fn(|k| x[k] + (c[k] - (from[k] + s * (to[k] - from[k])))));
            d.push(std::array::from_fn(|k| v[k] + (dc[k] - (to[k] - from[k]))));
        }
        let last = p.len() - 1;
        p[0] = positions[0];
        p[last] = positions[positions.len() - 1];
        (all, p, d)
    }
}
