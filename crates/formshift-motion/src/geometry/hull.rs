//! Convex hulls: which points of a formation are vertices (the maxima of a convex
//! function over the formation are there).

use super::{Aabb, Point};

/// Indices of the points that are vertices of their convex hull (all points when
/// the hull is degenerate in a way the hull code does not handle: a superset of the
/// vertices is always correct for maximising a convex function).
pub fn hull_vertices<const D: usize>(points: &[Point<D>]) -> Vec<usize> {
    let all = || (0..points.len()).collect::<Vec<_>>();
    if points.len() <= D + 1 || points.iter().any(|p| !p.iter().all(|x| x.is_finite())) {
        return all();
    }
    match D {
        2 => {
            let pts: Vec<parry2d_f64::math::Vector2> = points.iter().map(|p| parry2d_f64::math::Vector2::new(p[0], p[1])).collect();
            let b = Aabb::of_points(points);
            if b.hi[0] == b.lo[0] && b.hi[1] == b.lo[1] {
                return all();
            }
            let mut idx = parry2d_f64::transformation::convex_hull_idx(&pts);
            idx.sort_unstable();
            idx.dedup();
            if idx.is_empty() {
                all()
            } else {
                idx
            }
        }
        3 => {
            let pts: Vec<parry3d_f64::math::Vector3> = points.iter().map(|p| parry3d_f64::math::Vector3::new(p[0], p[1], p[2])).collect();
            match parry3d_f64::transformation::try_convex_hull(&pts) {
                Ok((vertices, _)) if !vertices.is_empty() => {
                    let key = |x: f64, y: f64, z: f64| (x.to_bits(), y.to_bits(), z.to_bits());
                    let wanted: std::collections::HashSet<(u64, u64, u64)> = vertices.iter().map(|v| key(v.x, v.y, v.z)).collect();
                    let idx: Vec<usize> = (0..points.len())
                        .filter(|&i| wanted.contains(&key(points[i][0], points[i][1], points[i][2])))
                        .collect();
                    // Every hull vertex must be one of the input points; otherwise use all.
                    if idx.len() >= vertices.len() {
                        idx
                    } else {
                        all()
                    }
                }
                _ => all(),
            }
        }
        _ => all(),
    }
}
