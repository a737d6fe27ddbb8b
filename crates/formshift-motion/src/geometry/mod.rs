//! The bottom layer: points, norms, boxes, the closest-pair grid, convex hulls,
//! diameters and small matrices. It knows nothing of paths, time or planners.

pub mod grid;
pub mod hull;
pub mod matrix;

pub use grid::{closest_pair, closest_pair_over, Aabb, Grid};
pub use hull::hull_vertices;

/// A point or vector in D dimensions.
pub type Point<const D: usize> = [f64; D];

/// Euclidean norm.
pub fn norm<const D: usize>(v: &Point<D>) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Length of the diagonal of the points' bounding box (0 for no point or one).
pub fn diameter<const D: usize>(points: &[Point<D>]) -> f64 {
    if points.is_empty() {
        return 0.0;
    }
    let b = Aabb::of_points(points);
    norm(&std::array::from_fn::<f64, D, _>(|c| b.hi[c] - b.lo[c]))
}
