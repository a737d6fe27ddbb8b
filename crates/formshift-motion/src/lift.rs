//! The 3-D homotopy plan's map onto the plane (Sec. III.E) and the lift back: what a
//! plan file stores (the map, the points in space) and what every reader computes from
//! it (each agent's path in space from its root's path in the plane). The planner that
//! chooses the map lives with the planners.
//!
//! The map is a 3 × 3 matrix M with rows (ℓ, m, w): the root of agent k is
//! ℓ·p_k + i m·p_k, its depth w·p_k runs linearly in s, and p = M⁻¹ (ℓ, m, w).
//! |M_top Δp| ≤ σ_max(M_top) |Δp| for the top two rows M_top, so the 3-D distance of two
//! agents is at least |Δ(ℓ + i m)| / σ_max(M_top) ([`Projection::separation_factor`]).
//!
//! ```
//! use formshift_motion::lift::Projection;
//! let text = Projection::text(3.0, 2.0).unwrap();
//! assert_eq!(text.plane(&[1.0, 2.0, 5.0]), [7.0, 5.0]);
//! assert_eq!(text.depth(&[1.0, 2.0, 5.0]), 2.0);
//! ```

use crate::data::{DataError, DataRule};
use crate::geometry::{closest_pair, matrix};
use crate::path::HermitePath;
use crate::route::SpaceRoute;
use serde::{Deserialize, Serialize};

/// The cubic smoothstep 3u² − 2u³ on [0, 1]: at rest at both ends.
pub fn smoothstep(u: f64) -> f64 {
    u * u * (3.0 - 2.0 * u)
}

/// A map's inverse may amplify errors at most this much ([`Projection::check`]).
pub const MAX_CONDITION: f64 = 1e8;

/// The linear map of the three coordinates: rows ℓ, m (the root ℓ + i m) and w (the
/// interpolated depth).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Projection {
    /// The rows ℓ, m, w.
    pub rows: [[f64; 3]; 3],
}

impl Projection {
    /// The text's map ℓ = a x + b y, m = z, w = y (x is recovered as (ℓ − b y)/a).
    pub fn text(a: f64, b: f64) -> Result<Projection, DataError> {
        let p = Projection {
            rows: [[a, b, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]],
        };
        p.check()?;
        Ok(p)
    }

    /// The rotation whose depth axis is `axis` (normalised; not zero): ℓ and m span the
    /// plane perpendicular to it, right-handed.
    pub fn along(axis: [f64; 3]) -> Projection {
        let d = normalised(axis);
        // The coordinate axis least aligned with d, crossed with it.
        let k = (0..3).min_by(|&i, &j| d[i].abs().total_cmp(&d[j].abs())).unwrap_or(0);
        let mut e = [0.0; 3];
        e[k] = 1.0;
        let u = normalised(cross(d, e));
        let v = cross(d, u);
        Projection { rows: [u, v, d] }
    }

    /// Checks that the map is finite and invertible with a condition number up to
    /// [`MAX_CONDITION`].
    pub fn check(&self) -> Result<(), DataError> {
        if self.rows.iter().flatten().any(|x| !x.is_finite()) {
            return Err(DataError::new("rows", DataRule::NotFinite));
        }
        let c = self.condition();
        if !(c <= MAX_CONDITION) {
            return Err(DataError::new(
                "rows",
                DataRule::IllConditioned {
                    condition: c,
                    max: MAX_CONDITION,
                },
            ));
        }
        Ok(())
    }

    /// ‖M‖ ‖M⁻¹‖ (∞ if M is singular): how much recovering a position from (ℓ, m, w)
    /// may amplify an error.
    pub fn condition(&self) -> f64 {
        let det = matrix::det(&self.rows);
        if !(det.abs() > 0.0) {
            return f64::INFINITY;
        }
        matrix::spectral_norm(&self.rows) * matrix::spectral_norm(&self.inverse())
    }

    /// M⁻¹ (the transpose for a rotation, exactly).
    pub fn inverse(&self) -> [[f64; 3]; 3] {
        let m = &self.rows;
        let orthonormal = (0..3).all(|i| {
            (0..3).all(|j| {
                let dot: f64 = (0..3).map(|k| m[i][k] * m[j][k]).sum();
                (dot - if i == j { 1.0 } else { 0.0 }).abs() <= 1e-15
            })
        });
        if orthonormal {
            return matrix::transpose(m);
        }
        let det = matrix::det(m);
        matrix::scaled(1.0 / det, &matrix::adjugate(m))
    }

    /// The root's coordinates (ℓ, m) of a position.
    pub fn plane(&self, p: &[f64; 3]) -> [f64; 2] {
        [dot(self.rows[0], *p), dot(self.rows[1], *p)]
    }

    /// The depth w of a position.
    pub fn depth(&self, p: &[f64; 3]) -> f64 {
        dot(self.rows[2], *p)
    }

    /// The factor f with |Δp| ≥ f |Δ(ℓ, m)| for any two positions: 1/σ_max of the top
    /// two rows.
    pub fn separation_factor(&self) -> f64 {
        let [a, b] = [self.rows[0], self.rows[1]];
        let (g11, g22, g12) = (dot(a, a), dot(b, b), dot(a, b));
        let half = 0.5 * (g11 + g22);
        let largest = half + ((0.5 * (g11 - g22)).powi(2) + g12 * g12).sqrt();
        1.0 / largest.sqrt()
    }

    /// The first pair of points of `points` that the map sends to one root, if any.
    pub fn coincident(&self, points: &[[f64; 3]]) -> Option<(usize, usize)> {
        let mapped: Vec<[f64; 2]> = points.iter().map(|p| self.plane(p)).collect();
        closest_pair(&mapped).filter(|&(_, _, d)| !(d > 0.0)).map(|(i, j, _)| (i, j))
    }
}
/// a · b.
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// a × b.
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
/// a / |a| (the z axis for a = 0).
pub fn normalised(a: [f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt();
    if n > 0.0 {
        a.map(|x| x / n)
    } else {
        [0.0, 0.0, 1.0]
    }
}

/// A travel plan's frame (a travel formation's): the plane's roots and the depth are
/// about the group's centre, which rests at `from` (the start's centroid) until σ =
/// `window[0]`, travels, and rests at `to` (the goal's centroid) from σ = `window[1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TravelFrame {
    /// σ of the travel.
    pub window: [f64; 2],
    /// The start's centroid.
    pub from: [f64; 3],
    /// The goal's centroid.
    pub to: [f64; 3],
}

/// A knot within this of a window's end is at it.
const AT_WINDOW: f64 = 1e-12;

impl TravelFrame {
    /// The relative depth and its d/dσ at σ for an agent whose relative depth is `d0`
    /// at the start and `d1` at the goal: from `d0` to 0 while the group gathers, 0 on
    /// the flat travel formation, from 0 to `d1` while it spreads, each on the
    /// smoothstep the gathering's and the spreading's formations are placed on.
    fn depth(&self, s: f64, d0: f64, d1: f64) -> (f64, f64) {
        let [w0, w1] = self.window;
        let slope = |u: f64| 6.0 * u * (1.0 - u);
        if s < w0 - AT_WINDOW {
            let u = s / w0;
            (d0 * (1.0 - smoothstep(u)), -d0 * slope(u) / w0)
        } else if s > w1 + AT_WINDOW {
            let u = (s - w1) / (1.0 - w1);
            (d1 * smoothstep(u), d1 * slope(u) / (1.0 - w1))
        } else {
            (0.0, 0.0)
        }
    }
}

/// One agent's path in space from its root's path: (ℓ, m) at every knot with its
/// derivative, the depth run linearly in s from its start's to its goal's, mapped back
/// by M⁻¹; the ends are its start and goal exactly. In a travel plan (`travel`) the
/// root and the depth are about the group's centre ([`TravelFrame::depth`]), and the
/// straight line between the centroids is added, which the route's offset then turns
/// into the route ([`SpaceRoute::apply`]).
pub fn lift_agent(
    projection: &Projection,
    inverse: &[[f64; 3]; 3],
    knots: &[f64],
    plane: (&[[f64; 2]], &[[f64; 2]]),
    ends: (&[f64; 3], &[f64; 3]),
    travel: Option<&TravelFrame>,
) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let (start, goal) = ends;
    let (w0, w1) = (projection.depth(start), projection.depth(goal));
    let (s0, s1) = (knots[0], knots[knots.len() - 1]);
    let span = s1 - s0;
    let rate = (w1 - w0) / span;
    let mut positions = Vec::with_capacity(knots.len());
    let mut derivatives = Vec::with_capacity(knots.len());
    for (i, &s) in knots.iter().enumerate() {
        let (p, d) = (plane.0[i], plane.1[i]);
        match travel {
            None => {
                let w = w0 + (w1 - w0) * ((s - s0) / span);
                positions.push(matrix::apply(inverse, &[p[0], p[1], w]));
                derivatives.push(matrix::apply(inverse, &[d[0], d[1], rate]));
            }
            Some(frame) => {
                let relative = |q: &[f64; 3], c: &[f64; 3]| -> [f64; 3] { std::array::from_fn(|k| q[k] - c[k]) };
                let (d0, d1) = (
                    projection.depth(&relative(start, &frame.from)),
                    projection.depth(&relative(goal, &frame.to)),
                );
                let (w, dw) = frame.depth(s, d0, d1);
                let (x, v) = (matrix::apply(inverse, &[p[0], p[1], w]), matrix::apply(inverse, &[d[0], d[1], dw]));
                let (a, b) = (frame.from, frame.to);
                positions.push(std::array::from_fn(|k| x[k] + a[k] + s * (b[k] - a[k])));
                derivatives.push(std::array::from_fn(|k| v[k] + (b[k] - a[k])));
            }
        }
    }
    positions[0] = *start;
    *positions.last_mut().expect("a path has two knots at least") = *goal;
    (positions, derivatives)
}

/// Every agent's path in space from the plane's group path (see [`lift_agent`]).
pub fn lift_path(
    projection: &Projection,
    plane: &HermitePath<2>,
    start: &[[f64; 3]],
    goal: &[[f64; 3]],
    goal_of: &[usize],
    route: Option<&SpaceRoute>,
    travel: Option<&TravelFrame>,
) -> Option<HermitePath<3>> {
    let (knots, n) = (plane.knots(), plane.agents());
    if start.len() != n || goal_of.len() != n || goal_of.iter().any(|&g| g >= goal.len()) {
        return None;
    }
    let inverse = projection.inverse();
    let m = knots.len();
    let mut all_knots = knots.to_vec();
    let mut positions = Vec::new();
    let mut derivatives = Vec::new();
    let (mut own_p, mut own_d) = (Vec::with_capacity(m), Vec::with_capacity(m));
    for j in 0..n {
        own_p.clear();
        own_d.clear();
        for i in 0..m {
            own_p.push(plane.positions()[i * n + j]);
            own_d.push(plane.derivatives()[i * n + j]);
        }
        let (mut p, mut d) = lift_agent(
            projection,
            &inverse,
            knots,
            (&own_p, &own_d),
            (&start[j], &goal[goal_of[j]]),
            travel,
        );
        if let Some(r) = route {
            (all_knots, p, d) = r.apply(knots, &p, &d);
        }
        if j == 0 {
            positions = vec![[0.0; 3]; all_knots.len() * n];
            derivatives = vec![[0.0; 3]; all_knots.len() * n];
        }
        for i in 0..all_knots.len() {
            positions[i * n + j] = p[i];
            derivatives[i * n + j] = d[i];
        }
    }
    HermitePath::try_new(all_knots, n, positions, derivatives).ok()
}

/// The mapped points.
pub fn mapped(projection: &Projection, points: &[[f64; 3]]) -> Vec<[f64; 2]> {
    points.iter().map(|p| projection.plane(p)).collect()
}

/// The mapped points of `points` about `centre`: what a travel plan's plane holds.
pub fn mapped_about(projection: &Projection, points: &[[f64; 3]], centre: &[f64; 3]) -> Vec<[f64; 2]> {
    points
        .iter()
        .map(|p| projection.plane(&std::array::from_fn(|k| p[k] - centre[k])))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_travel_depth_runs_from_the_start_to_zero_and_on_to_the_goal_smoothly() {
        let frame = TravelFrame {
            window: [0.2, 0.7],
            from: [0.0; 3],
            to: [0.0; 3],
        };
        let (d0, d1) = (1.5, -0.8);
        assert_eq!(frame.depth(0.0, d0, d1).0, d0);
        assert!((frame.depth(1.0, d0, d1).0 - d1).abs() < 1e-15);
        // Finite differences away from the window's ends (where the second derivative
        // jumps, and the rest is checked below).
        for k in 1..200 {
            let s = k as f64 / 200.0;
            if frame.window.iter().any(|w| (s - w).abs() < 1e-3) {
                continue;
            }
            let h = 1e-6;
            let fd = (frame.depth(s + h, d0, d1).0 - frame.depth(s - h, d0, d1).0) / (2.0 * h);
            assert!((fd - frame.depth(s, d0, d1).1).abs() < 1e-5, "s {s}: {fd}");
        }
        // At rest and flat on both sides of each end of the window.
        for w in frame.window {
            for s in [w - 1e-9, w, w + 1e-9] {
                let (x, v) = frame.depth(s, d0, d1);
                assert!(x.abs() < 1e-12 && v.abs() < 1e-6, "s {s}: {x} {v}");
            }
        }
    }
}
