//! The homotopy method in 3-D (Sec. III.E): the agents' positions are mapped onto the
//! plane by a linear map, the 2-D planner moves the mapped points as the roots of a
//! polynomial, and the third coordinate is interpolated between each agent's start and
//! the goal its root reaches.
//!
//! The map is a 3 × 3 matrix M with rows (ℓ, m, w): the root of agent k is
//! ℓ·p_k + i m·p_k, its depth w·p_k runs linearly in s, and p = M⁻¹ (ℓ, m, w).
//! - The text's map is ℓ = a x + b y, m = z, w = y, so x = (ℓ − b y)/a
//!   ([`Projection::text`]); its x is amplified by 1/|a| as |a| → 0.
//! - The automatic map ([`choose_projection`]) is a rotation: ℓ, m, w orthonormal, so
//!   M⁻¹ = Mᵀ is perfectly conditioned. Its depth axis w is chosen on the sphere to
//!   maximise the smallest distance between mapped points at the start and at the goal
//!   (the text fixes m = z; any axis is allowed here).
//!
//! Distinct roots mean distinct agents, and more: |M_top Δp| ≤ σ_max(M_top) |Δp| for
//! the top two rows M_top, so the 3-D distance of two agents is at least
//! |Δ(ℓ + i m)| / σ_max(M_top) ([`Projection::separation_factor`]: 1 for a rotation,
//! min(1, 1/√(a² + b²)) for the text's map). The 2-D certificates therefore carry over
//! to 3-D; the verifier's own 3-D minimum is reported beside the bound.
//!
//! ```
//! use formshift::homotopy::spatial::{choose_projection, Projection};
//! let start = [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
//! let goal = [[0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]];
//! let chosen = choose_projection(&start, &goal);
//! assert!(chosen.closest > 0.5);
//! let text = Projection::text(3.0, 2.0).unwrap();
//! assert_eq!(text.plane(&[1.0, 2.0, 5.0]), [7.0, 5.0]);
//! ```

use super::{HomotopyError, HomotopyOptions, HomotopyPlan};
use crate::geometry::closest_pair;
use crate::path::HermitePath;
use serde::{Deserialize, Serialize};

// The map and the lift are motion data (plan files store the map; every reader lifts
// the plane's paths with it): they live in the motion crate.
use formshift_motion::lift::normalised;
pub use formshift_motion::lift::{lift_agent, lift_path, mapped, mapped_about, Projection, TravelFrame, MAX_CONDITION};

/// Directions tried on the hemisphere before refining ([`choose_projection`]).
pub const PROJECTION_DIRECTIONS: usize = 96;

/// Steps of the pattern search from each of the best directions.
const MAX_PATTERN_MOVES: usize = 60;

/// How the map is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum ProjectionChoice {
    /// The rotation that keeps mapped points farthest apart ([`choose_projection`]).
    #[default]
    Auto,
    /// The text's ℓ = a x + b y, m = z, w = y.
    Text {
        /// a (not zero).
        a: f64,
        /// b.
        b: f64,
    },
}

/// A chosen map and how far apart it keeps the mapped points.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChosenProjection {
    /// The map.
    pub projection: Projection,
    /// The smallest distance between two mapped points, at the start or at the goal.
    pub closest: f64,
    /// The smallest distance between two points in space, at the start or at the goal
    /// (the mapped distance can be no more than this over the separation factor).
    pub closest_in_space: f64,
    /// Maps evaluated.
    pub evaluated: usize,
}

/// The smallest distance between mapped points of `start` and of `goal` (∞ for one agent).
pub fn mapped_closest(projection: &Projection, start: &[[f64; 3]], goal: &[[f64; 3]]) -> f64 {
    [start, goal]
        .iter()
        .map(|set| {
            let mapped: Vec<[f64; 2]> = set.iter().map(|p| projection.plane(p)).collect();
            closest_pair(&mapped).map_or(f64::INFINITY, |(_, _, d)| d)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The rotation that maximises the smallest distance between mapped points at the
/// start and at the goal: [`PROJECTION_DIRECTIONS`] depth axes spread evenly over the
/// hemisphere (a Fibonacci lattice) and the three coordinate axes, then a pattern search
/// on the sphere from the best three. Deterministic.
pub fn choose_projection(start: &[[f64; 3]], goal: &[[f64; 3]]) -> ChosenProjection {
    choose_projection_by(start, goal, |p| mapped_closest(p, start, goal))
}

/// The rotation that maximises the exact closest approach of the mapped straight lines
/// from `start` to `ends` (agent j's goal `ends[j]`, all on one time law): the waypoint
/// family follows the lines' images, and keeping them apart keeps its roots on them
/// (two images that pass close bend the roots round each other within a leg).
pub fn choose_projection_for_lines(start: &[[f64; 3]], ends: &[[f64; 3]], goal: &[[f64; 3]]) -> ChosenProjection {
    let mut chosen = choose_projection_by(start, goal, |p| {
        crate::lines::closest_approach(&mapped(p, start), &mapped(p, ends)).map_or(f64::INFINITY, |c| c.distance)
    });
    // Its figure is the ends', as for any map.
    chosen.closest = mapped_closest(&chosen.projection, start, goal);
    chosen
}

/// The rotation whose depth axis maximises `objective` (see [`choose_projection`]).
fn choose_projection_by(start: &[[f64; 3]], goal: &[[f64; 3]], objective: impl Fn(&Projection) -> f64) -> ChosenProjection {
    let closest_in_space = space_closest(start, goal);
    let mut evaluated = 0;
    let mut score = |axis: [f64; 3]| {
        evaluated += 1;
        objective(&Projection::along(axis))
    };
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let k = PROJECTION_DIRECTIONS;
    let mut axes: Vec<[f64; 3]> = vec![[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]];
    axes.extend((0..k).map(|i| {
        let z = 1.0 - (i as f64 + 0.5) / k as f64;
        let r = (1.0 - z * z).sqrt();
        let phi = golden * i as f64;
        [r * phi.cos(), r * phi.sin(), z]
    }));
    let mut scored: Vec<([f64; 3], f64)> = axes.into_iter().map(|a| (a, score(a))).collect();
    scored.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut best = scored[0];
    if best.1.is_finite() {
        // The lattice's spacing, about √(2π / k) radians.
        let spacing = (2.0 * std::f64::consts::PI / k as f64).sqrt();
        for &(axis, value) in scored.iter().take(3) {
            let mut current = (normalised(axis), value);
            let mut step = 0.5 * spacing;
            let mut moves = 0;
            while step > 1e-4 && moves < MAX_PATTERN_MOVES {
                moves += 1;
                let p = Projection::along(current.0);
                let (u, v) = (p.rows[0], p.rows[1]);
                let mut moved = false;
                for (du, dv) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
                    let trial = normalised(std::array::from_fn(|c| current.0[c] + step * (du * u[c] + dv * v[c])));
                    let value = score(trial);
                    if value > current.1 {
                        current = (trial, value);
                        moved = true;
                        break;
                    }
                }
                if !moved {
                    step *= 0.5;
                }
            }
            if current.1 > best.1 {
                best = current;
            }
        }
    }
    ChosenProjection {
        projection: Projection::along(best.0),
        closest: best.1,
        closest_in_space,
        evaluated,
    }
}

/// The smallest distance between two points of `start` or of `goal` (∞ for one agent).
pub fn space_closest(start: &[[f64; 3]], goal: &[[f64; 3]]) -> f64 {
    [start, goal]
        .iter()
        .map(|s| closest_pair(s).map_or(f64::INFINITY, |(_, _, d)| d))
        .fold(f64::INFINITY, f64::min)
}

/// The map for a path family: the given one, or the rotation chosen for it (for
/// waypoints, along the straight-line plan in space, [`choose_projection_for_lines`];
/// else at the ends, [`choose_projection`]).
pub fn projection_for_family(
    choice: ProjectionChoice,
    start: &[[f64; 3]],
    goal: &[[f64; 3]],
    family: super::PathFamily,
) -> Result<ChosenProjection, HomotopyError> {
    match (choice, family) {
        (ProjectionChoice::Auto, super::PathFamily::Waypoints { .. }) => {
            let lines =
                crate::lines::plan(start, goal, 0.0, crate::lines::Assignment::Optimal).map_err(|e| HomotopyError::Chain(e.to_string()))?;
            let ends: Vec<[f64; 3]> = lines.goal_of.iter().map(|&g| goal[g]).collect();
            Ok(choose_projection_for_lines(start, &ends, goal))
        }
        _ => projection_for(choice, start, goal),
    }
}

/// The map `choice` asks for, with its figures on `start` and `goal`.
pub fn projection_for(choice: ProjectionChoice, start: &[[f64; 3]], goal: &[[f64; 3]]) -> Result<ChosenProjection, HomotopyError> {
    match choice {
        ProjectionChoice::Auto => Ok(choose_projection(start, goal)),
        ProjectionChoice::Text { a, b } => {
            let projection = Projection::text(a, b).map_err(HomotopyError::BadProjection)?;
            Ok(ChosenProjection {
                closest: mapped_closest(&projection, start, goal),
                closest_in_space: space_closest(start, goal),
                projection,
                evaluated: 1,
            })
        }
    }
}

/// The group's bounding sphere in space (the text's "bounding the group by a sphere",
/// Sec. III.E): about the straight line between the start's and the goal's centroids,
/// the certified largest distance of an agent's centre from it over the whole motion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoundingSphere {
    /// Certified radius about the moving centre (agents' centres; add their radius).
    pub tight_radius: f64,
    /// A distance actually attained (≤ the true largest ≤ `tight_radius`).
    pub tight_radius_attained: f64,
    /// The centre at the start (the start's centroid).
    pub from: [f64; 3],
    /// The centre at the goal (the goal's centroid).
    pub to: [f64; 3],
    /// Among obstacles: a lower bound on the gap between the sphere grown by the agents'
    /// radius and the clearance and the nearest obstacle along the straight way
    /// (negative: the sphere may touch it), and that obstacle's index.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub straight_gap: Option<(f64, usize)>,
}

/// The bounding sphere of a path in space about its centroids' line, and its gap to the
/// obstacles along that line (see [`BoundingSphere`]).
pub fn bounding_sphere(
    path: &HermitePath<3>,
    start: &[[f64; 3]],
    goal: &[[f64; 3]],
    obstacles: &[crate::geometry::Obstacle],
    grown_by: f64,
) -> BoundingSphere {
    let (from, to) = (super::centroid(start), super::centroid(goal));
    let (tight_radius, tight_radius_attained) = crate::route::tight_radius(path, from, to);
    let straight_gap = obstacles
        .iter()
        .enumerate()
        .map(|(k, o)| (o.segment_lower_bound(&from, &to) - tight_radius - grown_by, k))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    BoundingSphere {
        tight_radius,
        tight_radius_attained,
        from,
        to,
        straight_gap,
    }
}

/// A 3-D homotopy plan: the plane's plan and the agents' paths in space.
#[derive(Clone, Debug)]
pub struct SpatialPlan {
    /// The plan of the mapped points in the plane.
    pub plane: HomotopyPlan,
    /// The map, and how far apart it keeps the mapped points at the ends.
    pub projection: ChosenProjection,
    /// Every agent's path in space.
    pub path: HermitePath<3>,
    /// The plane's certified separation along its path.
    pub plane_separation: f64,
    /// The 3-D separation it implies: plane separation × separation factor.
    pub implied_separation: f64,
}

/// Plans a formation change in space: the map chosen (or given), the 2-D planner on the
/// mapped points with `options`, the paths lifted back. A map that sends two start or two
/// goal points to one root is refused ([`HomotopyError::Projection`]).
pub fn plan_spatial(
    start: &[[f64; 3]],
    goal: &[[f64; 3]],
    choice: ProjectionChoice,
    options: &HomotopyOptions,
) -> Result<SpatialPlan, HomotopyError> {
    let chosen = projection_for_family(choice, start, goal, options.path)?;
    plan_with(start, goal, chosen, options)
}

/// The waypoint family in space: a chain of straight homotopies through the mapped
/// formations of the straight-line plan in space (the optimal assignment in 3-D, not in
/// the plane), so that each root follows its line's image and, with the depth run
/// linearly, each agent nearly its line in space. `legs` overrides the automatic count
/// (each leg moves a root at most 1/16 of the mapped lines' smallest spacing).
pub fn plan_space_chain(
    start: &[[f64; 3]],
    goal: &[[f64; 3]],
    projection: &Projection,
    legs: Option<usize>,
) -> Result<HomotopyPlan, HomotopyError> {
    let n = start.len();
    let lines = crate::lines::plan(start, goal, 0.0, crate::lines::Assignment::Optimal).map_err(|e| HomotopyError::Chain(e.to_string()))?;
    let (a, b): (Vec<[f64; 2]>, Vec<[f64; 2]>) = (
        mapped(projection, start),
        lines.goal_of.iter().map(|&g| projection.plane(&goal[g])).collect(),
    );
    let at = |s: f64| -> Vec<[f64; 2]> {
        a.iter()
            .zip(&b)
            .map(|(p, q)| [p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])])
            .collect()
    };
    let longest = a.iter().zip(&b).map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1])).fold(0.0, f64::max);
    // The mapped lines' exact closest approach (and the goal set's own spacing).
    let reference = crate::lines::closest_approach(&a, &b)
        .map_or(f64::INFINITY, |c| c.distance)
        .min(closest_pair(&mapped(projection, goal)).map_or(f64::INFINITY, |c| c.2));
    let k = legs
        .unwrap_or_else(|| super::chain::automatic_legs(n, longest, reference))
        .clamp(1, super::MAX_LEGS);
    let plane_goal = mapped(projection, goal);
    let mut formations = vec![a.clone()];
    formations.extend((1..k).map(|i| at(i as f64 / k as f64)));
    formations.push(plane_goal.clone());
    let chain = super::plan_chain_through(formations)?;
    super::chain_into_plan(&a, &plane_goal, chain, None)
}

/// [`plan_spatial`] with the map chosen.
pub fn plan_with(
    start: &[[f64; 3]],
    goal: &[[f64; 3]],
    chosen: ChosenProjection,
    options: &HomotopyOptions,
) -> Result<SpatialPlan, HomotopyError> {
    let projection = chosen.projection;
    for (name, set) in [("start", start), ("goal", goal)] {
        if let Some((i, j)) = projection.coincident(set) {
            return Err(HomotopyError::Projection(format!(
                "the map sends {name} points {i} and {j} to one root {:?}: choose another map",
                projection.plane(&set[i])
            )));
        }
    }
    let plane = match options.path {
        super::PathFamily::Waypoints { legs } => plan_space_chain(start, goal, &projection, legs)?,
        _ => super::plan(&mapped(&projection, start), &mapped(&projection, goal), options)?,
    };
    let path = lift_path(&projection, &plane.path, start, goal, &plane.goal_of, None, None)
        .ok_or_else(|| HomotopyError::Projection("the lifted path is not valid".into()))?;
    let plane_separation = crate::verify::path_separation(&plane.path).map_or(f64::INFINITY, |s| s.min);
    Ok(SpatialPlan {
        implied_separation: plane_separation * projection.separation_factor(),
        plane,
        projection: chosen,
        path,
        plane_separation,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::matrix;

    fn example() -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
        let s3 = 3f64.sqrt();
        let start = vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ];
        let goal = vec![
            [0.0, 1.0 / s3, 0.0],
            [0.5, -0.5 / s3, 0.0],
            [-0.5, -0.5 / s3, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 3.0],
            [0.0, 0.0, -3.0],
        ];
        (start, goal)
    }

    #[test]
    fn the_texts_map_gives_its_polynomials_roots() {
        // P_i = (x − 3)(x + 3)(x − 2)(x + 2)(x − i)(x + i), P_g's roots 2/√3, 3/2 − 1/√3, …
        let (start, goal) = example();
        let p = Projection::text(3.0, 2.0).unwrap();
        let roots: Vec<[f64; 2]> = mapped(&p, &start);
        assert_eq!(
            roots,
            vec![[3.0, 0.0], [-3.0, 0.0], [2.0, 0.0], [-2.0, 0.0], [0.0, 1.0], [0.0, -1.0]]
        );
        let s3 = 3f64.sqrt();
        let expected = [
            [2.0 / s3, 0.0],
            [1.5 - 1.0 / s3, 0.0],
            [-1.5 - 1.0 / s3, 0.0],
            [0.0, 0.0],
            [0.0, 3.0],
            [0.0, -3.0],
        ];
        for (r, e) in mapped(&p, &goal).iter().zip(expected) {
            assert!((r[0] - e[0]).abs() < 1e-15 && (r[1] - e[1]).abs() < 1e-15, "{r:?} vs {e:?}");
        }
        // x = (ℓ − 2y)/3 is what the inverse does.
        let q = p.inverse();
        let back = matrix::apply(&q, &[7.0, 5.0, 2.0]);
        assert!((back[0] - 1.0).abs() < 1e-15 && (back[1] - 2.0).abs() < 1e-15 && (back[2] - 5.0).abs() < 1e-15);
        assert!((p.separation_factor() - 1.0 / 13f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn a_rotation_is_orthonormal_and_keeps_distances_in_the_plane_below_those_in_space() {
        for axis in [[0.0, 0.0, 1.0], [1.0, 2.0, 3.0], [-0.3, 0.0, 0.0], [1e-9, 1.0, 0.0]] {
            let p = Projection::along(axis);
            let q = p.inverse();
            let product = matrix::mul(&q, &p.rows);
            for (i, row) in product.iter().enumerate() {
                for (j, x) in row.iter().enumerate() {
                    assert!((x - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14);
                }
            }
            assert!(matrix::det(&p.rows) > 0.0, "right-handed");
            assert!((p.separation_factor() - 1.0).abs() < 1e-14);
            assert!(p.condition() < 1.0 + 1e-12);
        }
    }

    #[test]
    fn the_separation_factor_is_the_worst_ratio_of_mapped_to_spatial_distance() {
        // Brute force over many directions: |Δp| / |Δ(ℓ, m)| ≥ factor, attained nearly.
        let p = Projection {
            rows: [[3.0, 2.0, 0.5], [0.1, -1.0, 1.0], [0.0, 1.0, 0.0]],
        };
        let f = p.separation_factor();
        let mut worst = f64::INFINITY;
        for i in 0..200 {
            for j in 0..100 {
                let (t, u) = (i as f64 * std::f64::consts::TAU / 200.0, j as f64 * std::f64::consts::PI / 100.0);
                let d = [u.sin() * t.cos(), u.sin() * t.sin(), u.cos()];
                let m = p.plane(&d);
                worst = worst.min(1.0 / m[0].hypot(m[1]));
            }
        }
        assert!(worst >= f * (1.0 - 1e-12), "bound {f} above the brute force {worst}");
        assert!(worst <= f * 1.01, "bound {f} far below the brute force {worst}");
    }

    #[test]
    fn the_chosen_rotation_beats_every_coordinate_axis_and_the_texts_map() {
        let (start, goal) = example();
        let chosen = choose_projection(&start, &goal);
        for axis in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
            assert!(chosen.closest >= mapped_closest(&Projection::along(axis), &start, &goal));
        }
        let text = Projection::text(3.0, 2.0).unwrap();
        assert!(chosen.closest >= mapped_closest(&text, &start, &goal) * text.separation_factor());
        assert!(chosen.closest <= chosen.closest_in_space + 1e-12);
        // No pair of a set mapped to one root.
        assert!(chosen.closest > 0.1, "{}", chosen.closest);
    }

    #[test]
    fn the_texts_straight_path_meets_the_discriminant_variety() {
        // The text says the straight path avoids it; two real roots meet twice:
        // at s ≈ 0.1182 near ℓ = 2.344 and at s ≈ 0.9909 near ℓ = 1.0485 (checked
        // independently by the roots of (1 − s) P_i + s P_g on each side).
        let (start, goal) = example();
        let options = HomotopyOptions {
            gamma: super::super::GammaChoice::Straight,
            ..Default::default()
        };
        let e = plan_spatial(&start, &goal, ProjectionChoice::Text { a: 3.0, b: 2.0 }, &options).unwrap_err();
        let HomotopyError::Crosses { crossings, .. } = e else {
            panic!("expected crossings, got {e}")
        };
        let mut found: Vec<(f64, f64)> = crossings.iter().map(|c| (c.s[0], c.at[0])).collect();
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert_eq!(found.len(), 2, "{found:?}");
        assert!((found[0].0 - 0.1182).abs() < 2e-4 && (found[0].1 - 2.344).abs() < 2e-3, "{found:?}");
        assert!(
            (found[1].0 - 0.9909).abs() < 2e-4 && (found[1].1 - 1.0485).abs() < 2e-3,
            "{found:?}"
        );
    }

    #[test]
    fn the_texts_example_plans_with_a_bent_path_and_every_agent_reaches_a_goal_in_space() {
        let (start, goal) = example();
        let plan = plan_spatial(
            &start,
            &goal,
            ProjectionChoice::Text { a: 3.0, b: 2.0 },
            &HomotopyOptions::default(),
        )
        .expect("γ plans");
        let n = start.len();
        let last = (plan.path.knots().len() - 1) * n;
        for j in 0..n {
            assert_eq!(plan.path.positions()[j], start[j]);
            assert_eq!(plan.path.positions()[last + j], goal[plan.plane.goal_of[j]]);
        }
        let space = crate::verify::path_separation(&plan.path).expect("six agents").min;
        assert!(plan.implied_separation > 0.0);
        assert!(
            space >= plan.implied_separation * (1.0 - 1e-9),
            "{space} below the bound {}",
            plan.implied_separation
        );
        // At every knot, every position maps to its root and its depth y runs linearly.
        let p = Projection::text(3.0, 2.0).unwrap();
        for (i, &s) in plan.path.knots().iter().enumerate() {
            for j in 0..n {
                let x = plan.path.positions()[i * n + j];
                let root = plan.plane.path.positions()[i * n + j];
                let m = p.plane(&x);
                assert!((m[0] - root[0]).abs() < 1e-12 && (m[1] - root[1]).abs() < 1e-12);
                let w = (1.0 - s) * start[j][1] + s * goal[plan.plane.goal_of[j]][1];
                assert!((x[1] - w).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn the_lifted_path_has_the_derivative_of_its_positions() {
        // Finite differences of the lifted group path against its own derivative.
        let (start, goal) = example();
        let plan = plan_spatial(&start, &goal, ProjectionChoice::Auto, &HomotopyOptions::default()).expect("plans");
        use crate::path::GroupPath;
        for &s in &[0.1, 0.37, 0.5, 0.81] {
            for j in 0..start.len() {
                let h = 1e-6;
                let (a, b) = (plan.path.position(j, s - h), plan.path.position(j, s + h));
                let d = plan.path.velocity(j, s);
                for c in 0..3 {
                    let fd = (b[c] - a[c]) / (2.0 * h);
                    assert!((fd - d[c]).abs() < 1e-5 * (1.0 + d[c].abs()), "agent {j} s {s}: {fd} vs {}", d[c]);
                }
            }
        }
    }

    #[test]
    fn a_map_that_merges_two_agents_is_refused() {
        // l = x + y sends (1, 0, 0) and (0, 1, 0) to one root.
        let start = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let goal = [[3.0, 0.0, 0.0], [0.0, 0.0, 3.0]];
        let e = plan_spatial(
            &start,
            &goal,
            ProjectionChoice::Text { a: 1.0, b: 1.0 },
            &HomotopyOptions::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("start points 0 and 1"), "{e}");
        assert!(Projection::text(0.0, 1.0).is_err(), "a = 0 cannot recover x");
    }
}
