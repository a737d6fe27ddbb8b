//! The bottom layer: points, norms, boxes, the closest-pair grid, convex hulls,
//! diameters, small matrices and stationary obstacles. It knows nothing of paths, time or planners.

pub mod grid;
pub mod hull;
pub mod matrix;
pub mod obstacle;

pub use grid::{closest_pair, closest_pair_over, Aabb, Grid};
pub use hull::hull_vertices;
pub use obstacle::{Obstacle, ObstacleError, OrientedBox, Shape};

/// Largest start or goal coordinate a planner accepts (scenarios are checked against
/// it). A planner's paths stay within a few extents of the formations, and their
/// derivatives in s grow with the group's total path length (n times the extent at
/// most, a few times over); from 1e15 they stay far inside
/// [`crate::path::MAX_COORDINATE`], the bound every reader checks.
pub const MAX_PLAN_COORDINATE: f64 = 1e15;

/// Whether every coordinate is finite and within [`MAX_PLAN_COORDINATE`]; else the
/// first point that is not, by index.
pub fn first_out_of_plan_range<const D: usize>(points: &[Point<D>]) -> Option<usize> {
    points.iter().position(|p| p.iter().any(|x| !(x.abs() <= MAX_PLAN_COORDINATE)))
}

/// A point or vector in D dimensions.
pub type Point<const D: usize> = [f64; D];

/// Euclidean norm.
pub fn norm<const D: usize>(v: &Point<D>) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The points' mean (the origin for no point).
pub fn centroid<const D: usize>(points: &[Point<D>]) -> Point<D> {
    let n = points.len().max(1) as f64;
    let sum = points.iter().fold([0.0; D], |acc, p| std::array::from_fn(|c| acc[c] + p[c]));
    sum.map(|x| x / n)
}

/// Length of the diagonal of the points' bounding box (0 for no point or one).
pub fn diameter<const D: usize>(points: &[Point<D>]) -> f64 {
    if points.is_empty() {
        return 0.0;
    }
    let b = Aabb::of_points(points);
    norm(&std::array::from_fn::<f64, D, _>(|c| b.hi[c] - b.lo[c]))
}
