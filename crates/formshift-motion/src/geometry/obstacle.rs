//! Stationary obstacles: simple polygons and discs in the plane, balls and axis-aligned
//! boxes in space. Each answers the signed distance of a point (negative inside) and a
//! lower bound on it over a segment, exact when the segment stays outside: what a
//! certified clearance search needs.
//!
//! An obstacle is valid once it exists ([`Obstacle::polygon`] checks that a polygon is
//! simple). A planar obstacle seen in space is its infinite prism along z; a spatial one
//! seen in the plane is its slice at z = 0 (scenarios never mix them: they are checked).

use super::{Aabb, Point};

/// What is wrong with an obstacle's description.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ObstacleError {
    /// A coordinate or a radius is NaN or infinite.
    #[error("vertex {0} is not finite")]
    VertexNotFinite(usize),
    /// A polygon with fewer than three distinct vertices.
    #[error("a polygon needs at least 3 distinct vertices; this one has {0}")]
    TooFewVertices(usize),
    /// All vertices on one line.
    #[error("the vertices lie on one line: the polygon has no area")]
    NoArea,
    /// Two edges cross or overlap (edge k joins vertex k to vertex k + 1).
    #[error("edges {0} and {1} intersect: a polygon must be simple (edge k joins vertex k to vertex k + 1)")]
    SelfIntersecting(usize, usize),
    /// A disc or ball radius that is not positive and finite.
    #[error("the radius must be positive and finite, not {0}")]
    Radius(f64),
    /// A centre that is not finite.
    #[error("the center is not finite")]
    CenterNotFinite,
    /// A box whose `min` is not below its `max` in some coordinate, or not finite.
    #[error("min must be finite and below max in every coordinate (coordinate {0} is not)")]
    EmptyBox(usize),
}

/// The shape of an obstacle.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A simple polygon in the plane.
    Polygon(Polygon),
    /// A disc in the plane.
    Circle {
        /// Centre.
        center: [f64; 2],
        /// Radius (positive).
        radius: f64,
    },
    /// A ball in space.
    Sphere {
        /// Centre.
        center: [f64; 3],
        /// Radius (positive).
        radius: f64,
    },
    /// An axis-aligned box in space.
    Box {
        /// Smallest corner.
        min: [f64; 3],
        /// Largest corner.
        max: [f64; 3],
    },
}

/// A simple polygon (no two edges cross), either orientation, convex or not.
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    vertices: Vec<[f64; 2]>,
    lo: [f64; 2],
    hi: [f64; 2],
    /// The edges in runs with their boxes (see [`EDGE_RUN`]).
    runs: Vec<EdgeRun>,
    /// Whether the vertices run counter-clockwise ([`counter_clockwise`]).
    ccw: bool,
}

/// Edges are kept in runs of this many consecutive ones, each with its bounding box: a
/// query skips every run whose box is farther than the nearest edge found so far (or
/// that a ray or segment cannot meet), so a polygon of a thousand vertices costs a few
/// runs' edges, not a thousand.
const EDGE_RUN: usize = 16;

/// Edges `first..end` (edge k joins vertex k to vertex k + 1) and their bounding box.
#[derive(Clone, Debug, PartialEq)]
struct EdgeRun {
    first: usize,
    end: usize,
    lo: [f64; 2],
    hi: [f64; 2],
}

/// Whether `vertices` (a simple polygon) run counter-clockwise, decided exactly: the
/// turn at the lowest vertex (the leftmost of the lowest), which is convex in a simple
/// polygon. (The sign of a summed area can be rounding for a polygon 10⁻⁹ across.)
fn counter_clockwise(vertices: &[[f64; 2]]) -> bool {
    let n = vertices.len();
    let k = (0..n)
        .min_by(|&i, &j| {
            let (p, q) = (vertices[i], vertices[j]);
            p[1].total_cmp(&q[1]).then(p[0].total_cmp(&q[0]))
        })
        .unwrap_or(0);
    let (a, b, c) = (vertices[(k + n - 1) % n], vertices[k], vertices[(k + 1) % n]);
    robust::orient2d(coord(a), coord(b), coord(c)) > 0.0
}

/// The runs of a polygon's edges.
fn edge_runs(vertices: &[[f64; 2]]) -> Vec<EdgeRun> {
    let n = vertices.len();
    (0..n)
        .step_by(EDGE_RUN)
        .map(|first| {
            let end = (first + EDGE_RUN).min(n);
            let points = (first..=end).map(|k| vertices[k % n]);
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for v in points {
                for c in 0..2 {
                    lo[c] = lo[c].min(v[c]);
                    hi[c] = hi[c].max(v[c]);
                }
            }
            EdgeRun { first, end, lo, hi }
        })
        .collect()
}

/// Squared distance between two boxes (0 when they meet).
fn box_box_distance_squared(lo: [f64; 2], hi: [f64; 2], other_lo: [f64; 2], other_hi: [f64; 2]) -> f64 {
    (0..2)
        .map(|c| {
            let gap = (lo[c] - other_hi[c]).max(other_lo[c] - hi[c]).max(0.0);
            gap * gap
        })
        .sum()
}

impl Polygon {
    /// The vertices in the given order (a repeated closing vertex and repeated
    /// neighbours removed).
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    /// Twice the signed area (positive when counter-clockwise), about the first vertex:
    /// a small polygon far from the origin keeps its digits.
    pub fn doubled_area(&self) -> f64 {
        let n = self.vertices.len();
        let o = self.vertices[0];
        (0..n)
            .map(|i| {
                let (p, q) = (self.vertices[i], self.vertices[(i + 1) % n]);
                (p[0] - o[0]) * (q[1] - o[1]) - (q[0] - o[0]) * (p[1] - o[1])
            })
            .sum()
    }

    /// Whether the vertex is convex (the interior angle is below π).
    pub fn is_convex_vertex(&self, k: usize) -> bool {
        let n = self.vertices.len();
        let (a, b, c) = (self.vertices[(k + n - 1) % n], self.vertices[k], self.vertices[(k + 1) % n]);
        let turn = robust::orient2d(coord(a), coord(b), coord(c));
        // orient2d is positive for a counter-clockwise (left) turn.
        (turn > 0.0) == self.ccw
    }

    fn edges(&self) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
        let n = self.vertices.len();
        (0..n).map(move |i| (self.vertices[i], self.vertices[(i + 1) % n]))
    }

    /// The edges of a run.
    fn run_edges(&self, run: &EdgeRun) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
        let n = self.vertices.len();
        (run.first..run.end).map(move |i| (self.vertices[i], self.vertices[(i + 1) % n]))
    }

    /// Even–odd test (a point on the boundary may go either way: its distance is 0).
    fn contains(&self, p: [f64; 2]) -> bool {
        let mut inside = false;
        // A run entirely above, below or left of the rightward ray cannot cross it.
        for run in self.runs.iter().filter(|r| r.lo[1] <= p[1] && p[1] < r.hi[1] && p[0] < r.hi[0]) {
            for (a, b) in self.run_edges(run) {
                if (a[1] > p[1]) != (b[1] > p[1]) {
                    let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                    if p[0] < x {
                        inside = !inside;
                    }
                }
            }
        }
        inside
    }

    /// The smallest of `measure` over the edges, where `measure` is a squared distance
    /// from a query of bounding box `lo`–`hi`: runs nearest by box first, and none whose
    /// box is farther than the best found.
    fn nearest_edge_squared(&self, lo: [f64; 2], hi: [f64; 2], measure: impl Fn([f64; 2], [f64; 2]) -> f64) -> f64 {
        if self.runs.len() == 1 {
            return self.edges().map(|(a, b)| measure(a, b)).fold(f64::INFINITY, f64::min);
        }
        let bounds: Vec<f64> = self.runs.iter().map(|r| box_box_distance_squared(lo, hi, r.lo, r.hi)).collect();
        // The nearest run by box first, for a good bound; then every run its box allows.
        let nearest = (0..bounds.len()).min_by(|&i, &j| bounds[i].total_cmp(&bounds[j])).unwrap_or(0);
        let mut best = self
            .run_edges(&self.runs[nearest])
            .map(|(a, b)| measure(a, b))
            .fold(f64::INFINITY, f64::min);
        for (k, run) in self.runs.iter().enumerate() {
            if k != nearest && bounds[k] < best {
                for (a, b) in self.run_edges(run) {
                    best = best.min(measure(a, b));
                }
            }
        }
        best
    }

    fn boundary_distance(&self, p: [f64; 2]) -> f64 {
        self.nearest_edge_squared(p, p, |a, b| point_segment_distance_squared(p, a, b))
            .sqrt()
    }

    /// Whether the segment from `a` to `b` meets an edge.
    fn meets_edge(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        let (lo, hi) = ([a[0].min(b[0]), a[1].min(b[1])], [a[0].max(b[0]), a[1].max(b[1])]);
        self.runs
            .iter()
            .filter(|r| box_box_distance_squared(lo, hi, r.lo, r.hi) == 0.0)
            .any(|r| self.run_edges(r).any(|(p, q)| segments_intersect(a, b, p, q)))
    }

    /// Half the smaller side of the bounding box: no point is deeper inside than this.
    fn depth_bound(&self) -> f64 {
        0.5 * (self.hi[0] - self.lo[0]).min(self.hi[1] - self.lo[1])
    }
}

fn coord(p: [f64; 2]) -> robust::Coord<f64> {
    robust::Coord { x: p[0], y: p[1] }
}

/// A stationary obstacle.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    shape: Shape,
}

impl Obstacle {
    /// A simple polygon from its vertices, in either orientation. A closing vertex equal
    /// to the first and repeated neighbours are dropped.
    pub fn polygon(vertices: &[[f64; 2]]) -> Result<Obstacle, ObstacleError> {
        if let Some(k) = vertices.iter().position(|v| !v.iter().all(|x| x.is_finite())) {
            return Err(ObstacleError::VertexNotFinite(k));
        }
        let mut kept: Vec<[f64; 2]> = Vec::with_capacity(vertices.len());
        for &v in vertices {
            if kept.last() != Some(&v) {
                kept.push(v);
            }
        }
        while kept.len() > 1 && kept.first() == kept.last() {
            kept.pop();
        }
        let n = kept.len();
        if n < 3 {
            return Err(ObstacleError::TooFewVertices(n));
        }
        if (0..n).all(|k| robust::orient2d(coord(kept[0]), coord(kept[1.max(k)]), coord(kept[(k + 1) % n])) == 0.0) {
            return Err(ObstacleError::NoArea);
        }
        if let Some((i, j)) = first_crossing(&kept) {
            return Err(ObstacleError::SelfIntersecting(i, j));
        }
        let lo = [0, 1].map(|c| kept.iter().map(|v| v[c]).fold(f64::INFINITY, f64::min));
        let hi = [0, 1].map(|c| kept.iter().map(|v| v[c]).fold(f64::NEG_INFINITY, f64::max));
        Ok(Obstacle {
            shape: Shape::Polygon(Polygon {
                runs: edge_runs(&kept),
                ccw: counter_clockwise(&kept),
                vertices: kept,
                lo,
                hi,
            }),
        })
    }

    /// A disc in the plane.
    pub fn circle(center: [f64; 2], radius: f64) -> Result<Obstacle, ObstacleError> {
        check_ball(&center, radius)?;
        Ok(Obstacle {
            shape: Shape::Circle { center, radius },
        })
    }

    /// A ball in space.
    pub fn sphere(center: [f64; 3], radius: f64) -> Result<Obstacle, ObstacleError> {
        check_ball(&center, radius)?;
        Ok(Obstacle {
            shape: Shape::Sphere { center, radius },
        })
    }

    /// An axis-aligned box in space.
    pub fn cuboid(min: [f64; 3], max: [f64; 3]) -> Result<Obstacle, ObstacleError> {
        if let Some(c) = (0..3).find(|&c| !(min[c].is_finite() && max[c].is_finite() && min[c] < max[c])) {
            return Err(ObstacleError::EmptyBox(c));
        }
        Ok(Obstacle {
            shape: Shape::Box { min, max },
        })
    }

    /// The shape.
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// 2 for polygons and discs, 3 for balls and boxes.
    pub fn dimension(&self) -> usize {
        match self.shape {
            Shape::Polygon(_) | Shape::Circle { .. } => 2,
            Shape::Sphere { .. } | Shape::Box { .. } => 3,
        }
    }

    /// Bounding box in D dimensions (a planar obstacle is unbounded along z in space).
    pub fn aabb<const D: usize>(&self) -> Aabb<D> {
        let (lo, hi): ([f64; 3], [f64; 3]) = match &self.shape {
            Shape::Polygon(p) => ([p.lo[0], p.lo[1], f64::NEG_INFINITY], [p.hi[0], p.hi[1], f64::INFINITY]),
            Shape::Circle { center, radius } => (
                [center[0] - radius, center[1] - radius, f64::NEG_INFINITY],
                [center[0] + radius, center[1] + radius, f64::INFINITY],
            ),
            Shape::Sphere { center, radius } => (center.map(|x| x - radius), center.map(|x| x + radius)),
            Shape::Box { min, max } => (*min, *max),
        };
        Aabb {
            lo: std::array::from_fn(|c| lo[c.min(2)]),
            hi: std::array::from_fn(|c| hi[c.min(2)]),
        }
    }

    /// Signed distance from `p` to the obstacle: positive outside, negative inside.
    pub fn signed_distance<const D: usize>(&self, p: &Point<D>) -> f64 {
        let p3 = lift(p);
        match &self.shape {
            Shape::Polygon(poly) => {
                let q = [p3[0], p3[1]];
                let d = poly.boundary_distance(q);
                if poly.contains(q) {
                    -d
                } else {
                    d
                }
            }
            Shape::Circle { center, radius } => ((p3[0] - center[0]).hypot(p3[1] - center[1])) - radius,
            Shape::Sphere { center, radius } => norm3(sub3(p3, *center)) - radius,
            Shape::Box { min, max } => box_signed_distance(p3, min, max),
        }
    }

    /// A lower bound on the signed distance over the segment from `a` to `b`, exact
    /// when the segment stays outside the obstacle (and for discs and balls always).
    pub fn segment_lower_bound<const D: usize>(&self, a: &Point<D>, b: &Point<D>) -> f64 {
        let (a3, b3) = (lift(a), lift(b));
        match &self.shape {
            Shape::Polygon(poly) => {
                let (a2, b2) = ([a3[0], a3[1]], [b3[0], b3[1]]);
                let crosses = poly.contains(a2) || poly.contains(b2) || poly.meets_edge(a2, b2);
                if crosses {
                    -poly.depth_bound()
                } else {
                    // No edge meets the segment: the nearest points include an end of one.
                    let (lo, hi) = ([a2[0].min(b2[0]), a2[1].min(b2[1])], [a2[0].max(b2[0]), a2[1].max(b2[1])]);
                    poly.nearest_edge_squared(lo, hi, |p, q| {
                        point_segment_distance_squared(a2, p, q)
                            .min(point_segment_distance_squared(b2, p, q))
                            .min(point_segment_distance_squared(p, a2, b2))
                            .min(point_segment_distance_squared(q, a2, b2))
                    })
                    .sqrt()
                }
            }
            Shape::Circle { center, radius } => point_segment_distance(*center, [a3[0], a3[1]], [b3[0], b3[1]]) - radius,
            Shape::Sphere { center, radius } => point_segment_distance3(*center, a3, b3) - radius,
            Shape::Box { min, max } => {
                // Whether the segment meets the box is decided on the box grown by a few
                // rounding units: the squared distance of a segment through the box can
                // round to 1e-32 instead of 0, and a tiny positive bound would then stand
                // for a segment that goes deep inside.
                if segment_meets_box(a3, b3, min, max) {
                    -0.5 * (0..3).map(|c| max[c] - min[c]).fold(f64::INFINITY, f64::min)
                } else {
                    segment_box_distance_2(a3, b3, min, max).sqrt()
                }
            }
        }
    }
}

/// An oriented box: `center`, its axes as the columns of `axes` (orthonormal), and
/// its half extent along each axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrientedBox<const D: usize> {
    /// The centre.
    pub center: Point<D>,
    /// The axes, as columns.
    pub axes: crate::geometry::matrix::Mat<D>,
    /// Half the side along each axis (≥ 0).
    pub half: [f64; D],
}

impl<const D: usize> OrientedBox<D> {
    /// `p` in the box's own coordinates.
    fn local(&self, p: &Point<D>) -> Point<D> {
        std::array::from_fn(|k| (0..D).map(|i| self.axes[i][k] * (p[i] - self.center[i])).sum())
    }

    /// Distance from `p` to the box (0 inside).
    pub fn point_distance(&self, p: &Point<D>) -> f64 {
        let q = self.local(p);
        (0..D).map(|k| (q[k].abs() - self.half[k]).max(0.0).powi(2)).sum::<f64>().sqrt()
    }

    /// Whether `p` is inside the box or on its boundary.
    pub fn contains(&self, p: &Point<D>) -> bool {
        let q = self.local(p);
        (0..D).all(|k| q[k].abs() <= self.half[k])
    }

    /// The corners (2^D of them); in 2-D in counter-clockwise order when det axes > 0.
    pub fn corners(&self) -> Vec<Point<D>> {
        let signs: Vec<[f64; D]> = if D == 2 {
            [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
                .iter()
                .map(|s| std::array::from_fn(|k| s[k]))
                .collect()
        } else {
            (0..1usize << D)
                .map(|m| std::array::from_fn(|k| if m >> k & 1 == 1 { 1.0 } else { -1.0 }))
                .collect()
        };
        signs
            .iter()
            .map(|sg| std::array::from_fn(|i| self.center[i] + (0..D).map(|k| self.axes[i][k] * sg[k] * self.half[k]).sum::<f64>()))
            .collect()
    }

    /// Radius of the box's projection onto the unit direction `n`.
    fn projected_radius(&self, n: &[f64; 3]) -> f64 {
        (0..D)
            .map(|k| self.half[k] * (0..D).map(|i| self.axes[i][k] * n[i]).sum::<f64>().abs())
            .sum()
    }
}

impl Obstacle {
    /// A lower bound on the distance between the oriented box and the obstacle, 0
    /// when they may touch or overlap. Exact for every 2-D shape and for balls; for a
    /// 3-D box it is the widest gap between the two boxes' projections on the
    /// 15 separating axes (any such gap is at most the distance).
    pub fn box_distance_lower_bound<const D: usize>(&self, b: &OrientedBox<D>) -> f64 {
        match &self.shape {
            Shape::Circle { center, radius } => {
                let c: Point<D> = std::array::from_fn(|i| if i < 2 { center[i] } else { 0.0 });
                (b.point_distance(&c) - radius).max(0.0)
            }
            Shape::Sphere { center, radius } => {
                let c: Point<D> = std::array::from_fn(|i| center[i.min(2)]);
                (b.point_distance(&c) - radius).max(0.0)
            }
            Shape::Polygon(poly) => {
                let corners: Vec<[f64; 2]> = b.corners().iter().map(|c| [c[0], c[1.min(D - 1)]]).collect();
                let box_edges = || (0..4).map(|i| (corners[i], corners[(i + 1) % 4]));
                let overlap = poly.vertices().iter().any(|v| b.contains(&std::array::from_fn(|i| v[i.min(1)])))
                    || corners.iter().any(|&c| poly.contains(c))
                    || poly.edges().any(|(p, q)| box_edges().any(|(a, c)| segments_intersect(p, q, a, c)));
                if overlap {
                    return 0.0;
                }
                poly.edges()
                    .flat_map(|(p, q)| box_edges().map(move |(a, c)| segment_segment_distance(p, q, a, c)))
                    .fold(f64::INFINITY, f64::min)
            }
            Shape::Box { min, max } => {
                let lift3 = |v: &Point<D>| -> [f64; 3] { std::array::from_fn(|i| if i < D { v[i] } else { 0.0 }) };
                let axis = |k: usize| -> [f64; 3] { std::array::from_fn(|i| if i < D { b.axes[i][k] } else { 0.0 }) };
                let unit = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
                let mut axes: Vec<[f64; 3]> = unit.to_vec();
                for k in 0..D {
                    axes.push(axis(k));
                    for e in &unit {
                        let a = axis(k);
                        let c = [a[1] * e[2] - a[2] * e[1], a[2] * e[0] - a[0] * e[2], a[0] * e[1] - a[1] * e[0]];
                        let n = norm3(c);
                        if n > 1e-9 {
                            axes.push([c[0] / n, c[1] / n, c[2] / n]);
                        }
                    }
                }
                let centre: [f64; 3] = std::array::from_fn(|i| 0.5 * (min[i] + max[i]));
                let half: [f64; 3] = std::array::from_fn(|i| 0.5 * (max[i] - min[i]));
                let d = sub3(centre, lift3(&b.center));
                axes.iter()
                    .map(|n| {
                        let gap = (d[0] * n[0] + d[1] * n[1] + d[2] * n[2]).abs();
                        let other = half[0] * n[0].abs() + half[1] * n[1].abs() + half[2] * n[2].abs();
                        gap - b.projected_radius(n) - other
                    })
                    .fold(0.0, f64::max)
            }
        }
    }
}

fn check_ball<const D: usize>(center: &[f64; D], radius: f64) -> Result<(), ObstacleError> {
    if !center.iter().all(|x| x.is_finite()) {
        return Err(ObstacleError::CenterNotFinite);
    }
    if !(radius.is_finite() && radius > 0.0) {
        return Err(ObstacleError::Radius(radius));
    }
    Ok(())
}

fn lift<const D: usize>(p: &Point<D>) -> [f64; 3] {
    std::array::from_fn(|c| if c < D { p[c] } else { 0.0 })
}

fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm3(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn box_signed_distance(p: [f64; 3], min: &[f64; 3], max: &[f64; 3]) -> f64 {
    let outside: [f64; 3] = std::array::from_fn(|c| (min[c] - p[c]).max(p[c] - max[c]).max(0.0));
    let o = norm3(outside);
    if o > 0.0 {
        return o;
    }
    -(0..3).map(|c| (p[c] - min[c]).min(max[c] - p[c])).fold(f64::INFINITY, f64::min)
}

/// The offset from the point of the segment a–b nearest to `p` to `p`.
fn segment_offset(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> (f64, f64) {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * dx, p[1] - a[1] - t * dy)
}

/// Squared distance from `p` to the segment from `a` to `b`.
pub fn point_segment_distance_squared(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (ex, ey) = segment_offset(p, a, b);
    ex * ex + ey * ey
}

/// Distance from `p` to the segment from `a` to `b`.
pub fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (ex, ey) = segment_offset(p, a, b);
    ex.hypot(ey)
}

fn point_segment_distance3(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = sub3(b, a);
    let len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let w = sub3(p, a);
    let t = if len2 > 0.0 {
        ((w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    norm3([w[0] - t * d[0], w[1] - t * d[1], w[2] - t * d[2]])
}

/// Whether two closed segments share a point (exact orientation predicates).
pub fn segments_intersect(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let o1 = robust::orient2d(coord(a), coord(b), coord(c));
    let o2 = robust::orient2d(coord(a), coord(b), coord(d));
    let o3 = robust::orient2d(coord(c), coord(d), coord(a));
    let o4 = robust::orient2d(coord(c), coord(d), coord(b));
    if ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0)) && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0)) {
        return true;
    }
    let on = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        r[0] >= p[0].min(q[0]) && r[0] <= p[0].max(q[0]) && r[1] >= p[1].min(q[1]) && r[1] <= p[1].max(q[1])
    };
    (o1 == 0.0 && on(a, b, c)) || (o2 == 0.0 && on(a, b, d)) || (o3 == 0.0 && on(c, d, a)) || (o4 == 0.0 && on(c, d, b))
}

/// Distance between two segments in the plane (0 when they meet).
pub fn segment_segment_distance(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    if segments_intersect(a, b, c, d) {
        return 0.0;
    }
    point_segment_distance(a, c, d)
        .min(point_segment_distance(b, c, d))
        .min(point_segment_distance(c, a, b))
        .min(point_segment_distance(d, a, b))
}

/// Squared distance from the segment a–b to the box: the squared distance from a point
/// to a box is a convex piecewise quadratic along the segment, with breaks where a
/// coordinate crosses a face plane; its minimum on each piece is in closed form.
/// Whether the segment from `a` to `b` meets the box grown by 1e-12 of the largest
/// coordinate involved (slab clipping of t ∈ [0, 1]): true for every segment that
/// meets the box itself, whatever the rounding.
fn segment_meets_box(a: [f64; 3], b: [f64; 3], min: &[f64; 3], max: &[f64; 3]) -> bool {
    let largest = a.iter().chain(&b).chain(min).chain(max).fold(1.0f64, |m, x| m.max(x.abs()));
    let grow = 1e-12 * largest;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for c in 0..3 {
        let (lo, hi) = (min[c] - grow, max[c] + grow);
        let d = b[c] - a[c];
        if d == 0.0 {
            if a[c] < lo || a[c] > hi {
                return false;
            }
            continue;
        }
        let (ta, tb) = ((lo - a[c]) / d, (hi - a[c]) / d);
        t0 = t0.max(ta.min(tb));
        t1 = t1.min(ta.max(tb));
        if t0 > t1 {
            return false;
        }
    }
    true
}

fn segment_box_distance_2(a: [f64; 3], b: [f64; 3], min: &[f64; 3], max: &[f64; 3]) -> f64 {
    let d = sub3(b, a);
    let mut breaks = vec![0.0, 1.0];
    for c in 0..3 {
        if d[c] != 0.0 {
            for plane in [min[c], max[c]] {
                let t = (plane - a[c]) / d[c];
                if t > 0.0 && t < 1.0 {
                    breaks.push(t);
                }
            }
        }
    }
    breaks.sort_by(f64::total_cmp);
    let at = |t: f64| -> f64 {
        (0..3)
            .map(|c| {
                let x = a[c] + t * d[c];
                let e = (min[c] - x).max(x - max[c]).max(0.0);
                e * e
            })
            .sum()
    };
    let mut best = breaks.iter().map(|&t| at(t)).fold(f64::INFINITY, f64::min);
    for w in breaks.windows(2) {
        let mid = 0.5 * (w[0] + w[1]);
        // On this piece each coordinate is below min, inside, or above max throughout:
        // the squared distance is Σ (a_c + t d_c − face_c)² over the outside coordinates.
        let (mut quad, mut lin) = (0.0, 0.0);
        for c in 0..3 {
            let x = a[c] + mid * d[c];
            let face = if x < min[c] {
                min[c]
            } else if x > max[c] {
                max[c]
            } else {
                continue;
            };
            quad += d[c] * d[c];
            lin += d[c] * (a[c] - face);
        }
        if quad > 0.0 {
            let t = (-lin / quad).clamp(w[0], w[1]);
            best = best.min(at(t));
        }
    }
    best
}

/// The first pair of edges (i < j) that intersect other than at a shared vertex of
/// neighbours; edges are swept in x so that far-apart edges are never compared.
fn first_crossing(v: &[[f64; 2]]) -> Option<(usize, usize)> {
    let n = v.len();
    let edge = |k: usize| (v[k], v[(k + 1) % n]);
    let mut order: Vec<usize> = (0..n).collect();
    let x_lo = |k: usize| edge(k).0[0].min(edge(k).1[0]);
    let x_hi = |k: usize| edge(k).0[0].max(edge(k).1[0]);
    order.sort_by(|&i, &j| x_lo(i).total_cmp(&x_lo(j)));
    let mut found: Option<(usize, usize)> = None;
    for (pos, &i) in order.iter().enumerate() {
        for &j in &order[pos + 1..] {
            if x_lo(j) > x_hi(i) {
                break;
            }
            let (a, b) = (i.min(j), i.max(j));
            let neighbours = b == a + 1 || (a == 0 && b == n - 1);
            let (p, q) = edge(a);
            let (r, s) = edge(b);
            let meet = if neighbours {
                // Neighbours share a vertex; they fail only by folding back along each other.
                let (shared, other_a, other_b) = if b == a + 1 { (q, p, s) } else { (p, q, r) };
                robust::orient2d(coord(other_a), coord(shared), coord(other_b)) == 0.0
                    && (other_a[0] - shared[0]) * (other_b[0] - shared[0]) + (other_a[1] - shared[1]) * (other_b[1] - shared[1]) > 0.0
            } else {
                segments_intersect(p, q, r, s)
            };
            if meet && found.is_none_or(|f| (a, b) < f) {
                found = Some((a, b));
            }
        }
    }
    found
}

#[cfg(test)]
mod tests {

    /// A segment straight through a box whose squared distance rounds to 4.9e-32
    /// (a random verifier test found it): the bound is the inside one, below the
    /// signed distance everywhere along the segment.
    #[test]
    fn a_segment_through_a_box_gets_the_inside_bound_despite_rounding() {
        let (min, max) = (
            [-2.3557813962591316, -0.20482567648871863, -1.5351264721276328],
            [-0.8557813962591316, 0.4951743235112813, -0.3351264721276328],
        );
        let cube = Obstacle::cuboid(min, max).expect("a box");
        let (a, b) = (
            [2.6300137397790095, 3.8887459170413265, -0.23289813998840714],
            [-2.8851065144295704, -1.508881315346322, -1.856196821346745],
        );
        let bound = cube.segment_lower_bound(&a, &b);
        let deepest = (0..=10_000)
            .map(|k| {
                let t = k as f64 / 10_000.0;
                cube.signed_distance(&std::array::from_fn::<f64, 3, _>(|c| a[c] + t * (b[c] - a[c])))
            })
            .fold(f64::INFINITY, f64::min);
        assert!(deepest < -0.2, "the segment goes inside: {deepest}");
        assert!(bound <= deepest, "bound {bound} above the deepest {deepest}");
        // A segment beside the box keeps its exact distance.
        let beside = cube.segment_lower_bound(&[0.0, 0.0, 0.0], &[0.0, 1.0, 0.0]);
        assert!(
            (beside - (0.8557813962591316f64.powi(2) + 0.3351264721276328f64.powi(2)).sqrt()).abs() < 1e-12,
            "{beside}"
        );
    }

    use super::*;
    use proptest::prelude::*;

    fn square() -> Obstacle {
        Obstacle::polygon(&[[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]]).expect("a valid square")
    }

    /// Dense points on the box's boundary (2-D) or surface (3-D).
    fn box_surface<const D: usize>(b: &OrientedBox<D>, per_side: usize) -> Vec<Point<D>> {
        let mut out = Vec::new();
        for face in 0..D {
            for sign in [-1.0, 1.0] {
                let others: Vec<usize> = (0..D).filter(|&k| k != face).collect();
                let m = per_side + 1;
                for idx in 0..m.pow(others.len() as u32) {
                    let mut local = [0.0; D];
                    local[face] = sign * b.half[face];
                    let mut rest = idx;
                    for &k in &others {
                        local[k] = b.half[k] * (2.0 * (rest % m) as f64 / per_side as f64 - 1.0);
                        rest /= m;
                    }
                    out.push(std::array::from_fn(|i| {
                        b.center[i] + (0..D).map(|k| b.axes[i][k] * local[k]).sum::<f64>()
                    }));
                }
            }
        }
        out
    }

    fn brute_box_distance<const D: usize>(o: &Obstacle, b: &OrientedBox<D>, per_side: usize) -> f64 {
        // An obstacle wholly inside the box keeps the box's boundary off it.
        let inside = match o.shape() {
            Shape::Polygon(p) => b.contains(&std::array::from_fn(|i| p.vertices()[0][i.min(1)])),
            Shape::Circle { center, .. } => b.contains(&std::array::from_fn(|i| center[i.min(1)])),
            Shape::Sphere { center, .. } => b.contains(&std::array::from_fn(|i| center[i.min(2)])),
            Shape::Box { min, .. } => b.contains(&std::array::from_fn(|i| min[i.min(2)])),
        };
        if inside {
            return 0.0;
        }
        box_surface(b, per_side)
            .iter()
            .map(|p| o.signed_distance(p))
            .fold(f64::INFINITY, f64::min)
            .max(0.0)
    }

    proptest! {
        #[test]
        fn planar_box_distance_is_exact(x in -8.0f64..8.0, y in -8.0f64..8.0, angle in -3.2f64..3.2, w in 0.0f64..3.0, h in 0.1f64..2.0) {
            let (sn, cs) = angle.sin_cos();
            let b = OrientedBox { center: [x, y], axes: [[cs, -sn], [sn, cs]], half: [w, h] };
            let l = Obstacle::polygon(&[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]]).expect("an L");
            for o in [l, Obstacle::circle([-3.0, 2.5], 1.0).expect("a disc")] {
                let exact = o.box_distance_lower_bound(&b);
                let brute = brute_box_distance(&o, &b, 4000);
                // The brute force misses a box corner poking into the obstacle between samples
                // only by the sample spacing.
                prop_assert!(exact <= brute + 1e-9, "bound {exact} above brute {brute}");
                prop_assert!(brute - exact <= 2e-3 * (w + h) + 1e-9, "bound {exact} far below brute {brute}");
            }
        }

        #[test]
        fn spatial_box_distance_is_a_lower_bound(x in -6.0f64..6.0, y in -6.0f64..6.0, z in -6.0f64..6.0, w in prop::array::uniform3(-1.5f64..1.5), half in prop::array::uniform3(0.1f64..1.5)) {
            use crate::geometry::matrix;
            let b = OrientedBox { center: [x, y, z], axes: matrix::rotation_exp(&matrix::skew3(w)), half };
            let cube = Obstacle::cuboid([0.0, 0.0, 0.0], [1.0, 2.0, 1.5]).expect("a box");
            let ball = Obstacle::sphere([-2.0, 1.0, 0.5], 1.0).expect("a ball");
            let bound = cube.box_distance_lower_bound(&b);
            prop_assert!(bound <= brute_box_distance(&cube, &b, 40) + 1e-9, "a lower bound for a box");
            let exact = ball.box_distance_lower_bound(&b);
            let brute = brute_box_distance(&ball, &b, 60);
            prop_assert!(exact <= brute + 1e-9 && brute - exact <= 0.05 * (half[0] + half[1] + half[2]) + 1e-9, "exact for a ball: {exact} vs {brute}");
        }
    }

    #[test]
    fn spatial_box_distance_is_exact_across_a_face() {
        let cube = Obstacle::cuboid([0.0, 0.0, 0.0], [1.0, 1.0, 1.0]).expect("a box");
        let b = OrientedBox {
            center: [0.5, 0.5, 3.0],
            axes: crate::geometry::matrix::identity(),
            half: [0.2, 0.2, 0.5],
        };
        assert!((cube.box_distance_lower_bound(&b) - 1.5).abs() < 1e-12, "1.5 above the top face");
        let inside = OrientedBox {
            center: [0.5, 0.5, 0.5],
            ..b
        };
        assert_eq!(cube.box_distance_lower_bound(&inside), 0.0, "overlapping boxes");
    }

    #[test]
    fn polygon_distances_are_the_closed_forms() {
        let s = square();
        assert!((s.signed_distance(&[6.0, 1.0]) - 2.0).abs() < 1e-15, "beside an edge");
        assert!((s.signed_distance(&[7.0, 7.0]) - 5.0).abs() < 1e-15, "off a corner (3-4-5)");
        assert!((s.signed_distance(&[1.0, 1.5]) + 1.0).abs() < 1e-15, "inside: minus the depth");
        let clockwise = Obstacle::polygon(&[[0.0, 3.0], [4.0, 3.0], [4.0, 0.0], [0.0, 0.0], [0.0, 3.0]]).expect("closed ring");
        assert_eq!(
            clockwise.signed_distance(&[1.0, 1.5]),
            s.signed_distance(&[1.0, 1.5]),
            "orientation does not matter"
        );
        // A segment passing beside the square: exact.
        assert!(
            (s.segment_lower_bound(&[-1.0, 5.0], &[5.0, 5.0]) - 2.0).abs() < 1e-15,
            "a segment above the square"
        );
        assert!(s.segment_lower_bound(&[-1.0, 1.0], &[5.0, 1.0]) < 0.0, "a segment through it");
    }

    #[test]
    fn bad_polygons_are_refused() {
        assert_eq!(Obstacle::polygon(&[[0.0, 0.0], [1.0, 0.0]]), Err(ObstacleError::TooFewVertices(2)));
        assert_eq!(
            Obstacle::polygon(&[[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]),
            Err(ObstacleError::TooFewVertices(2))
        );
        assert_eq!(Obstacle::polygon(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]), Err(ObstacleError::NoArea));
        assert_eq!(
            Obstacle::polygon(&[[0.0, 0.0], [f64::NAN, 0.0], [2.0, 1.0]]),
            Err(ObstacleError::VertexNotFinite(1))
        );
        // A bow tie: edges 0 (v0 → v1) and 2 (v2 → v3) cross.
        let bow = Obstacle::polygon(&[[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]]);
        assert_eq!(bow, Err(ObstacleError::SelfIntersecting(0, 2)));
        // A spike folding back on itself.
        let spike = Obstacle::polygon(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]]);
        assert!(matches!(spike, Err(ObstacleError::SelfIntersecting(..))), "{spike:?}");
        // A non-convex (L-shaped) polygon is fine, and its reflex vertex is found.
        let l = Obstacle::polygon(&[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]]).expect("an L");
        let Shape::Polygon(p) = l.shape() else { panic!("a polygon") };
        let convex: Vec<bool> = (0..6).map(|k| p.is_convex_vertex(k)).collect();
        assert_eq!(convex, vec![true, true, true, false, true, true], "vertex 3 is reflex");
        assert!(Obstacle::circle([0.0, 0.0], 0.0).is_err(), "zero radius");
        assert!(Obstacle::cuboid([0.0, 0.0, 0.0], [1.0, 0.0, 1.0]).is_err(), "flat box");
    }

    #[test]
    fn box_and_ball_distances() {
        let b = Obstacle::cuboid([0.0, 0.0, 0.0], [1.0, 2.0, 3.0]).expect("a box");
        assert!((b.signed_distance(&[2.0, 3.0, 1.0]) - 2f64.sqrt()).abs() < 1e-15, "off an edge");
        assert!((b.signed_distance(&[0.5, 1.0, 1.0]) + 0.5).abs() < 1e-15, "inside");
        // A segment skew to the box: from (2, −1, 4) to (2, 3, 4) passes at (1, y, 3) distance √2.
        let lb = b.segment_lower_bound(&[2.0, -1.0, 4.0], &[2.0, 3.0, 4.0]);
        assert!((lb - 2f64.sqrt()).abs() < 1e-12, "{lb}");
        let ball = Obstacle::sphere([0.0, 0.0, 5.0], 1.5).expect("a ball");
        assert!(
            (ball.segment_lower_bound(&[-3.0, 0.0, 7.0], &[3.0, 0.0, 7.0]) - 0.5).abs() < 1e-15,
            "a chord above"
        );
        let disc = Obstacle::circle([10.0, 5.0], 2.0).expect("a disc");
        assert!((disc.signed_distance(&[13.0, 9.0]) - 3.0).abs() < 1e-15, "3-4-5 again");
    }

    fn brute_segment_min(o: &Obstacle, a: [f64; 3], b: [f64; 3]) -> f64 {
        (0..=4000)
            .map(|k| {
                let t = k as f64 / 4000.0;
                o.signed_distance(&std::array::from_fn::<f64, 3, _>(|c| a[c] + t * (b[c] - a[c])))
            })
            .fold(f64::INFINITY, f64::min)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn segment_bounds_are_below_every_point_and_tight_outside(
            a in prop::array::uniform3(-6.0f64..6.0), b in prop::array::uniform3(-6.0f64..6.0), which in 0usize..4,
        ) {
            let o = match which {
                0 => Obstacle::polygon(&[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]]).expect("an L"),
                1 => Obstacle::circle([1.0, -1.0], 1.5).expect("a disc"),
                2 => Obstacle::sphere([0.5, 0.0, 1.0], 2.0).expect("a ball"),
                _ => Obstacle::cuboid([-1.0, 0.0, -2.0], [1.0, 3.0, 0.5]).expect("a box"),
            };
            let (a, b) = if o.dimension() == 2 { ([a[0], a[1], 0.0], [b[0], b[1], 0.0]) } else { (a, b) };
            let lb = o.segment_lower_bound(&a, &b);
            let brute = brute_segment_min(&o, a, b);
            prop_assert!(lb <= brute + 1e-12, "bound {lb} above sampled minimum {brute}");
            if brute > 0.0 {
                // Outside: exact up to the sampling (points 1/4000 of the segment apart).
                let step = norm3(sub3(b, a)) / 4000.0;
                prop_assert!(brute - lb <= step + 1e-12, "bound {lb} loose against {brute}");
            }
        }
    }

    /// A star-shaped polygon of `n` vertices about (1, 2), radii from `radii`.
    fn star(n: usize, radii: &[f64]) -> Obstacle {
        let vertices: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let (sn, cs) = (std::f64::consts::TAU * k as f64 / n as f64).sin_cos();
                let r = radii[k % radii.len()];
                [1.0 + r * cs, 2.0 + r * sn]
            })
            .collect();
        Obstacle::polygon(&vertices).expect("a star is simple")
    }

    /// The distances of every edge, without the runs' pruning.
    fn every_edge(o: &Obstacle, a: [f64; 2], b: [f64; 2]) -> (f64, f64) {
        let Shape::Polygon(poly) = o.shape() else { panic!("a polygon") };
        let point = poly
            .edges()
            .map(|(p, q)| point_segment_distance(a, p, q))
            .fold(f64::INFINITY, f64::min);
        let segment = poly
            .edges()
            .map(|(p, q)| segment_segment_distance(a, b, p, q))
            .fold(f64::INFINITY, f64::min);
        (if poly.contains(a) { -point } else { point }, segment)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn the_edge_runs_give_the_distances_of_every_edge(
            n in 3usize..200, radii in prop::collection::vec(0.5f64..3.0, 1..7),
            a in prop::array::uniform2(-6.0f64..8.0), b in prop::array::uniform2(-6.0f64..8.0),
        ) {
            let o = star(n, &radii);
            let (point, segment) = every_edge(&o, a, b);
            let d = o.signed_distance(&a);
            prop_assert!((d - point).abs() <= 1e-12 * (1.0 + point.abs()), "point: {d} vs every edge {point}");
            let lb = o.segment_lower_bound(&a, &b);
            let outside = segment > 0.0 && o.signed_distance(&a) > 0.0 && o.signed_distance(&b) > 0.0;
            if outside {
                prop_assert!((lb - segment).abs() <= 1e-12 * (1.0 + segment), "segment: {lb} vs every edge {segment}");
            } else {
                // It meets the boundary (maybe across a spike thinner than any sampling) or lies inside.
                prop_assert!(lb <= 0.0, "a segment into the polygon: {lb}");
            }
        }
    }

    #[test]
    fn a_tiny_polygon_far_from_the_origin_has_its_orientation_and_convex_vertices() {
        // 10⁻⁹ across at x = 10: a summed area about the origin is rounding there.
        for scale in [1e-9, 1e-6, 1.0] {
            let ccw = [[10.0, 1.0], [10.0 + scale, 1.0], [10.0, 1.0 + scale]];
            let cw = [ccw[0], ccw[2], ccw[1]];
            for vertices in [ccw, cw] {
                let o = Obstacle::polygon(&vertices).expect("a triangle");
                let Shape::Polygon(p) = o.shape() else { panic!("a polygon") };
                assert!(
                    (0..3).all(|k| p.is_convex_vertex(k)),
                    "every vertex of a triangle is convex at {scale}"
                );
                let area = p.doubled_area();
                assert!((area.abs() - scale * scale).abs() <= 1e-6 * scale * scale, "area {area} at {scale}");
            }
        }
    }
}
