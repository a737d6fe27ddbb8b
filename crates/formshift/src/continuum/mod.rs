//! The continuum (homogeneous deformation) planner (Chapter IV of the dissertation).
//!
//! The whole group moves as one deformable body: x(s) = Q(s) X + b(s), X the
//! agent's start. While det Q(s) ≠ 0 the map is one-to-one, so no two agents
//! ever meet; the smallest singular value σ_min(Q(s)) bounds how much any
//! distance can shrink. The plan is the coefficients of Q and b alone: every
//! agent evaluates its own trajectory from them and its own start, however large
//! the group.
//!
//! ```
//! use formshift::continuum::{plan, ContinuumOptions, GoalSpec, MapChoice};
//! use formshift::timing::{LawShape, TimeLaw};
//! // A square of side 4 stretched into an 8 × 2 rectangle and moved by (10, −20).
//! let start = [[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]];
//! let goal = GoalSpec::Transform { matrix: [[2.0, 0.0], [0.0, 0.5]], translation: [10.0, -20.0] };
//! let law = TimeLaw::new(LawShape::Smooth, 10.0);
//! let planned = plan(&start, &goal, law, &ContinuumOptions::default()).unwrap();
//! // The square's side 4 shrinks to at most 2 (the rectangle's short side).
//! assert!((planned.certificates.min_distance.unwrap().value - 2.0).abs() < 1e-9);
//! ```

pub mod boxes;
pub mod poly;

pub use crate::affine::{AffineFormation, AffineMap, Jet, MapSpec, PolarMap, PolynomialMap};
pub use crate::geometry::matrix::{self, Mat};

use crate::geometry::{closest_pair, hull_vertices, Aabb, Grid};
use crate::path::{norm, Point};
use crate::timing::{LawShape, TimeLaw};
use poly::Poly;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Where the formation must end.
#[derive(Clone, Debug, PartialEq)]
pub enum GoalSpec<const D: usize> {
    /// x(T) = matrix · X + translation.
    Transform {
        /// Q_T.
        matrix: Mat<D>,
        /// b_T.
        translation: Point<D>,
    },
    /// The start formation's bounding box is mapped onto this box: its centre
    /// goes to `center`, its side along axis i is scaled to `sides[i]`, then the
    /// box is rotated by `rotation` about its centre.
    Box {
        /// Centre of the goal box.
        center: Point<D>,
        /// Side lengths of the goal box (before rotation).
        sides: Point<D>,
        /// Rotation of the goal box (a rotation matrix).
        rotation: Mat<D>,
    },
    /// Goal positions, agent i to goal i, which must be an affine image of the start.
    Positions(Vec<Point<D>>),
}

/// The text's two solutions of the quadratic family (Sec. IV.B.2): they differ in the
/// translation b(t).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuadraticFamily {
    /// Solution 1: b has no t² term.
    One,
    /// Solution 2: b's t² coefficients are −γ/(4√2).
    Two,
}

impl QuadraticFamily {
    /// 1 or 2, as the text numbers them (and reports print them).
    pub fn number(self) -> u8 {
        match self {
            QuadraticFamily::One => 1,
            QuadraticFamily::Two => 2,
        }
    }
}

/// Which family of maps interpolates from I to Q_T.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MapChoice {
    /// The polar path (det > 0 by construction; any time law).
    Polar,
    /// The text's quadratic-in-time entries (Sec. IV.B.2), with its acceleration
    /// parameter γ: the entries' t² coefficients are all γ/(4√2). Runs with the
    /// linear time law: it is defined in t.
    Quadratic {
        /// The text's solution 1 (b has no t² term) or 2 (b's t² coefficients are −γ/(4√2)).
        family: QuadraticFamily,
        /// γ.
        accel_bound: f64,
    },
}

/// Planner settings.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuumOptions {
    /// Map family.
    pub map: MapChoice,
    /// Agent radius: the certified separation must exceed twice this.
    pub radius: f64,
    /// Goal positions are an affine image if the least-squares residual is below
    /// this fraction of the goal formation's diameter.
    pub fit_tolerance: f64,
}

impl Default for ContinuumOptions {
    fn default() -> Self {
        ContinuumOptions {
            map: MapChoice::Polar,
            radius: 0.0,
            fit_tolerance: 1e-9,
        }
    }
}

/// A value attained at a time.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct Attained {
    /// The value (exact up to rounding, or a certified lower bound where said).
    pub value: f64,
    /// Path parameter s where it is attained.
    pub at_s: f64,
    /// Time where it is attained.
    pub at_t: f64,
}

/// The closest approach of two agents.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct ClosestApproach {
    /// Their smallest distance over the whole motion.
    pub value: f64,
    /// Time of it.
    pub at_t: f64,
    /// The two agents (start order).
    pub agents: (usize, usize),
}

/// What the planner proves about its map, independently of the verifier.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Certificates {
    /// min over t of det Q(t) (> 0: the map stays one-to-one).
    pub det_min: Attained,
    /// min over t of σ_min(Q(t)): a certified lower bound (closed form for the
    /// polar path; branch and bound otherwise).
    pub sigma_min: Attained,
    /// Smallest distance between two agents at the start (D_min).
    pub start_min_distance: Option<f64>,
    /// The exact smallest distance between any two agents over the motion.
    pub min_distance: Option<ClosestApproach>,
    /// Largest agent radius admitted by the σ_min bound: D_min · min σ_min / 2.
    pub radius_bound: Option<f64>,
    /// Largest agent radius admitted, exactly: min distance / 2.
    pub radius_exact: Option<f64>,
    /// Number of agents on the formation's convex hull (speed and acceleration
    /// maxima are attained there).
    pub hull_vertices: usize,
    /// Pairs whose closest approach was computed exactly (those that the σ_min
    /// bound could not rule out).
    pub candidate_pairs: usize,
}

/// The quadratic family's window of admissible final times, computed exactly.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct QuadraticReport {
    /// Solution family (1 or 2).
    pub family: u8,
    /// The text's γ.
    pub accel_bound: f64,
    /// The t² coefficient of every entry of Q: γ/(4√2).
    pub coefficient: f64,
    /// The final time T used.
    pub duration: f64,
    /// Open intervals of T for which det Q(t) > 0 on [0, T] (the last may end at ∞).
    pub admissible: Vec<(f64, Option<f64>)>,
    /// The largest admissible T of the interval starting at 0 (`None`: unbounded).
    pub largest_duration: Option<f64>,
    /// Real roots of det Q(t) in [0, T] (0 for an accepted plan), counted exactly
    /// by a Sturm sequence on the stored coefficients.
    pub det_roots: usize,
    /// The acceleration every agent has (constant in time), at its maximum over the
    /// formation; the text claims it is at most γ.
    pub max_accel: f64,
}

/// A continuum plan.
#[derive(Clone, Debug)]
pub struct ContinuumPlan<const D: usize> {
    /// The map.
    pub map: AffineMap<D>,
    /// The time law running s.
    pub law: TimeLaw,
    /// Q_T.
    pub final_matrix: Mat<D>,
    /// b_T.
    pub final_translation: Point<D>,
    /// Largest distance of a goal position from the fitted affine image (for goal positions).
    pub fit_residual: Option<f64>,
    /// Proven figures.
    pub certificates: Certificates,
    /// The quadratic family's analysis, when it is used.
    pub quadratic: Option<QuadraticReport>,
}

/// Why no continuum plan.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ContinuumError {
    /// A start or goal point is not finite or beyond [`crate::geometry::MAX_PLAN_COORDINATE`].
    #[error(
        "{formation} point {index}: coordinates must be finite and within ±{:e}",
        crate::geometry::MAX_PLAN_COORDINATE
    )]
    OutOfRange {
        /// "start" or "goal".
        formation: &'static str,
        /// The point's index.
        index: usize,
    },
    /// det Q_T < 0.
    #[error(
        "the goal is a mirror image of the start (det Q_T = {det:.6} < 0): no continuous motion through invertible linear maps reaches it, since det Q(t) would have to pass through 0 (two agents would meet); use the homotopy method, which can reach any arrangement"
    )]
    Mirror {
        /// det Q_T.
        det: f64,
    },
    /// det Q_T = 0.
    #[error("the goal map is singular (det Q_T = {det:.3e}): it collapses the formation, so agents would coincide at the goal")]
    Singular {
        /// det Q_T.
        det: f64,
    },
    /// The goal positions are not an affine image of the start.
    #[error(
        "the goal positions are not an affine image of the start: the best affine fit misses agent {agent} by {residual:.6} ({relative:.3e} of the goal's diameter, tolerance {tolerance:.1e}); a linear map cannot reach them: use the homotopy method"
    )]
    NotAffine {
        /// Largest miss.
        residual: f64,
        /// Relative to the goal's diameter.
        relative: f64,
        /// Agent with the largest miss.
        agent: usize,
        /// Relative tolerance.
        tolerance: f64,
    },
    /// The start does not determine an affine map.
    #[error(
        "the start formation is degenerate ({reason}): goal positions do not determine an affine map; give the goal as a transform or a box instead"
    )]
    Underdetermined {
        /// What is degenerate.
        reason: String,
    },
    /// The quadratic family has det Q(t) = 0 inside [0, T].
    #[error(
        "the quadratic family with γ = {accel_bound} and T = {duration} makes det Q(t) vanish at t = {root_t:.6} (two agents meet); admissible T: {window}"
    )]
    QuadraticSingular {
        /// γ.
        accel_bound: f64,
        /// T.
        duration: f64,
        /// First root of det Q in [0, T].
        root_t: f64,
        /// The admissible window, in words.
        window: String,
    },
    /// Agents of the given radius would touch.
    #[error(
        "agents of radius {radius} would touch: the closest approach is {distance:.6} (agents {} and {} at t = {at_t:.4} s), below 2 × radius = {:.6}; the largest radius this plan admits is {:.6}",
        agents.0,
        agents.1,
        2.0 * radius,
        distance / 2.0
    )]
    TooClose {
        /// Agent radius.
        radius: f64,
        /// Closest approach.
        distance: f64,
        /// Its agents.
        agents: (usize, usize),
        /// Its time.
        at_t: f64,
    },
    /// A box side that cannot be reached.
    #[error("{0}")]
    BadBox(String),
    /// A chain of box poses that breaks a rule of chains.
    #[error("the chain of box poses: {0}")]
    BoxChain(crate::data::DataError),
    /// The group's box finds no way among the obstacles.
    #[error(transparent)]
    Boxes(#[from] boxes::BoxError),
}

/// The final map (Q_T, b_T) of a goal specification, and the fit residual for goal positions.
pub fn goal_map<const D: usize>(
    start: &[Point<D>],
    goal: &GoalSpec<D>,
    fit_tolerance: f64,
) -> Result<(Mat<D>, Point<D>, Option<f64>), ContinuumError> {
    match goal {
        GoalSpec::Transform { matrix, translation } => Ok((*matrix, *translation, None)),
        GoalSpec::Box { center, sides, rotation } => {
            let b = Aabb::of_points(start);
            let scale: Result<Vec<f64>, ContinuumError> = (0..D)
                .map(|i| {
                    let extent = b.hi[i] - b.lo[i];
                    if extent > 0.0 {
                        Ok(sides[i] / extent)
                    } else if sides[i] == 0.0 {
                        Ok(1.0)
                    } else {
                        Err(ContinuumError::BadBox(format!(
                            "the start formation has no extent along axis {i}, so its bounding box cannot be stretched to side {} there: give side 0 for that axis, or the goal as a transform",
                            sides[i]
                        )))
                    }
                })
                .collect();
            let scale = scale?;
            let q: Mat<D> = std::array::from_fn(|i| std::array::from_fn(|j| rotation[i][j] * scale[j]));
            let c0: Point<D> = std::array::from_fn(|i| 0.5 * (b.lo[i] + b.hi[i]));
            let qc = matrix::apply(&q, &c0);
            Ok((q, std::array::from_fn(|i| center[i] - qc[i]), None))
        }
        GoalSpec::Positions(y) => fit_affine(start, y, fit_tolerance),
    }
}

/// Least-squares affine fit y ≈ Q x + b (centred normal equations, O(n)).
fn fit_affine<const D: usize>(x: &[Point<D>], y: &[Point<D>], tolerance: f64) -> Result<(Mat<D>, Point<D>, Option<f64>), ContinuumError> {
    let n = x.len() as f64;
    let mean = |p: &[Point<D>]| -> Point<D> { std::array::from_fn(|i| p.iter().map(|q| q[i]).sum::<f64>() / n) };
    let (xm, ym) = (mean(x), mean(y));
    let mut cxx = matrix::zero::<D>();
    let mut cyx = matrix::zero::<D>();
    for (p, q) in x.iter().zip(y) {
        for i in 0..D {
            for j in 0..D {
                cxx[i][j] += (p[i] - xm[i]) * (p[j] - xm[j]);
                cyx[i][j] += (q[i] - ym[i]) * (p[j] - xm[j]);
            }
        }
    }
    let (values, vectors) = matrix::symmetric_eigen(&cxx);
    let largest = values.iter().fold(0.0f64, |a, &v| a.max(v));
    if x.len() < D + 1 || values.iter().any(|&v| !(v > 1e-20 * largest)) || !(largest > 0.0) {
        let reason = if x.len() < D + 1 {
            format!(
                "{} agents; an affine map in {D}-D needs at least {} not on one {}",
                x.len(),
                D + 1,
                if D == 2 { "line" } else { "plane" }
            )
        } else {
            format!("all agents lie on one {}", if D == 2 { "line" } else { "plane" })
        };
        return Err(ContinuumError::Underdetermined { reason });
    }
    // Q = C_yx C_xx⁻¹.
    let inv: Mat<D> = std::array::from_fn(|i| std::array::from_fn(|j| (0..D).map(|k| vectors[i][k] * vectors[j][k] / values[k]).sum()));
    let q = matrix::mul(&cyx, &inv);
    let qx = matrix::apply(&q, &xm);
    let b: Point<D> = std::array::from_fn(|i| ym[i] - qx[i]);
    let (agent, residual) = x
        .iter()
        .zip(y)
        .map(|(p, t)| {
            let image = matrix::apply(&q, p);
            norm(&std::array::from_fn::<f64, D, _>(|i| image[i] + b[i] - t[i]))
        })
        .enumerate()
        .fold((0, 0.0f64), |acc, (i, r)| if r > acc.1 { (i, r) } else { acc });
    let bounds = Aabb::of_points(y);
    let diameter = norm(&std::array::from_fn::<f64, D, _>(|i| bounds.hi[i] - bounds.lo[i])).max(1e-300);
    let relative = residual / diameter;
    if !(relative <= tolerance) {
        return Err(ContinuumError::NotAffine {
            residual,
            relative,
            agent,
            tolerance,
        });
    }
    Ok((q, b, Some(residual)))
}

/// The quadratic family's coefficients in τ = t/T: Q(τ) = I + τ(Q_T − I) − u τ(1 − τ) J,
/// u = γT²/(4√2), and b(τ) from the text's solution 1 or 2.
pub fn quadratic_map<const D: usize>(
    q_t: &Mat<D>,
    b_t: &Point<D>,
    family: QuadraticFamily,
    accel_bound: f64,
    duration: f64,
) -> PolynomialMap<D> {
    let u = accel_bound / (4.0 * std::f64::consts::SQRT_2) * duration * duration;
    let j = matrix::ones::<D>();
    let q1 = matrix::add_scaled(&matrix::add_scaled(q_t, -1.0, &matrix::identity()), -u, &j);
    let q2 = matrix::scaled(u, &j);
    let b = if family == QuadraticFamily::Two {
        vec![[0.0; D], std::array::from_fn(|i| b_t[i] + u), [-u; D]]
    } else {
        vec![[0.0; D], *b_t]
    };
    PolynomialMap {
        q: vec![matrix::identity(), q1, q2],
        b,
    }
}

/// Open intervals of T > 0 on which the quadratic family keeps det Q > 0 on [0, T].
///
/// With M(τ) = I + τ(Q_T − I) and J = 11ᵀ of rank one, the matrix determinant
/// lemma gives det Q(τ) = p(τ) − u τ(1 − τ) r(τ), p = det M, r = 1ᵀ adj(M) 1: for
/// each τ the condition is linear in u = cT². The admissible set of u changes only
/// at critical values of p / (τ(1 − τ) r) (where det Q gains a double root), found
/// exactly; each piece between them is then tested exactly by a Sturm count.
pub fn quadratic_window<const D: usize>(q_t: &Mat<D>, coefficient: f64) -> Vec<(f64, Option<f64>)> {
    let m: Vec<Vec<poly::ExactPoly>> = (0..D)
        .map(|i| {
            (0..D)
                .map(|j| poly::exact(&[if i == j { 1.0 } else { 0.0 }, q_t[i][j] - if i == j { 1.0 } else { 0.0 }]))
                .collect()
        })
        .collect();
    let p = poly::rounded(&poly::exact_det(&m));
    let r = poly::rounded(&poly::exact_adjugate_sum(&m));
    let w = Poly(vec![0.0, 1.0, -1.0]);
    let wr = w.mul(&r);
    // Critical points of f = p / (w r): p' (w r) − p (w r)' = 0.
    let numerator = p.derivative().mul(&wr).add_scaled(-1.0, &p.mul(&wr.derivative()));
    let mut cuts: Vec<f64> = poly::real_roots(&numerator.0, 0.0, 1.0)
        .into_iter()
        .filter(|&t| t > 0.0 && t < 1.0)
        .filter_map(|t| {
            let d = wr.eval(t);
            (d != 0.0).then(|| p.eval(t) / d)
        })
        .filter(|&u| u > 0.0 && u.is_finite())
        .collect();
    cuts.push(0.0);
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let admissible_u = |u: f64| -> bool {
        let det = p.add_scaled(-u, &wr);
        det.eval(0.0) > 0.0 && poly::root_count(&det.0, 0.0, 1.0) == 0
    };
    let mut intervals: Vec<(f64, Option<f64>)> = Vec::new();
    for (k, &lo) in cuts.iter().enumerate() {
        let hi = cuts.get(k + 1).copied();
        let probe = match hi {
            Some(h) if lo > 0.0 => (lo * h).sqrt(),
            Some(h) => 0.5 * h,
            None => 2.0 * lo.max(1.0),
        };
        if admissible_u(probe) {
            let to_t = |u: f64| (u / coefficient).sqrt();
            match intervals.last_mut() {
                Some(last) if last.1 == Some(to_t(lo)) => last.1 = hi.map(to_t),
                _ => intervals.push((to_t(lo), hi.map(to_t))),
            }
        }
    }
    intervals
}

fn describe_window(window: &[(f64, Option<f64>)]) -> String {
    if window.is_empty() {
        return "none (det Q vanishes inside [0, T] for every T: this goal needs the polar path)".into();
    }
    window
        .iter()
        .map(|(a, b)| match b {
            Some(b) => format!("{a:.6} < T < {b:.6}"),
            None => format!("T > {a:.6}"),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The polar path from I to (Q_T, b_T), turning about the start's centroid.
pub fn polar_map<const D: usize>(start: &[Point<D>], q_t: &Mat<D>, b_t: &Point<D>) -> Result<PolarMap<D>, ContinuumError> {
    let d = matrix::det(q_t);
    let scale = matrix::frobenius(q_t).powi(D as i32).max(1e-300);
    if !(d.abs() > 1e-12 * scale) {
        return Err(ContinuumError::Singular { det: d });
    }
    if d < 0.0 {
        return Err(ContinuumError::Mirror { det: d });
    }
    let (r, log_s) = matrix::polar_log(q_t).ok_or(ContinuumError::Singular { det: d })?;
    let n = start.len().max(1) as f64;
    let center: Point<D> = std::array::from_fn(|i| start.iter().map(|p| p[i]).sum::<f64>() / n);
    let qc = matrix::apply(q_t, &center);
    let shift = std::array::from_fn(|i| qc[i] + b_t[i] - center[i]);
    Ok(PolarMap::new(center, shift, matrix::rotation_generator(&r), log_s))
}

/// Agents of `radius` stay apart: the exact closest approach exceeds 2 × radius.
fn keeps_apart(certificates: &Certificates, radius: f64) -> Result<(), ContinuumError> {
    match &certificates.min_distance {
        Some(c) if !(c.value > 2.0 * radius) => Err(ContinuumError::TooClose {
            radius,
            distance: c.value,
            agents: c.agents,
            at_t: c.at_t,
        }),
        _ => Ok(()),
    }
}

/// The goal map, checked: finite ends, det Q_T > 0.
fn checked_goal_map<const D: usize>(
    start: &[Point<D>],
    goal: &GoalSpec<D>,
    options: &ContinuumOptions,
) -> Result<(Mat<D>, Point<D>, Option<f64>), ContinuumError> {
    if let Some(index) = crate::geometry::first_out_of_plan_range(start) {
        return Err(ContinuumError::OutOfRange { formation: "start", index });
    }
    if let GoalSpec::Positions(p) = goal {
        if let Some(index) = crate::geometry::first_out_of_plan_range(p) {
            return Err(ContinuumError::OutOfRange { formation: "goal", index });
        }
    }
    let (q_t, b_t, fit_residual) = goal_map(start, goal, options.fit_tolerance)?;
    let d = matrix::det(&q_t);
    let scale = matrix::frobenius(&q_t).powi(D as i32).max(1e-300);
    if !(d.abs() > 1e-12 * scale) {
        return Err(ContinuumError::Singular { det: d });
    }
    if d < 0.0 {
        return Err(ContinuumError::Mirror { det: d });
    }
    Ok((q_t, b_t, fit_residual))
}

/// Plans the motion of the group's box among `obstacles` (Sec. IV.E): a chain of
/// box poses from `source` (see [`boxes`]), certified like every continuum plan.
#[allow(clippy::too_many_arguments)]
pub fn plan_among<const D: usize>(
    start: &[Point<D>],
    goal: &GoalSpec<D>,
    law: TimeLaw,
    options: &ContinuumOptions,
    obstacles: &[crate::geometry::Obstacle],
    clearance: f64,
    source: &boxes::BoxSource<D>,
) -> Result<(ContinuumPlan<D>, boxes::BoxReport), ContinuumError> {
    let (q_t, b_t, fit_residual) = checked_goal_map(start, goal, options)?;
    let (chain, report) = boxes::plan_chain(start, &q_t, &b_t, obstacles, options.radius, clearance, source)?;
    let map = AffineMap::Boxes(chain);
    let certificates = certify(&map, start, &law);
    keeps_apart(&certificates, options.radius)?;
    Ok((
        ContinuumPlan {
            map,
            law,
            final_matrix: q_t,
            final_translation: b_t,
            fit_residual,
            certificates,
            quadratic: None,
        },
        report,
    ))
}

/// Plans the motion from `start` to `goal` with the time law `law` (the quadratic
/// family uses the linear law of the same duration).
pub fn plan<const D: usize>(
    start: &[Point<D>],
    goal: &GoalSpec<D>,
    law: TimeLaw,
    options: &ContinuumOptions,
) -> Result<ContinuumPlan<D>, ContinuumError> {
    let (q_t, b_t, fit_residual) = checked_goal_map(start, goal, options)?;
    let (map, law, quadratic) = match options.map {
        MapChoice::Polar => (AffineMap::Polar(polar_map(start, &q_t, &b_t)?), law, None),
        MapChoice::Quadratic { family, accel_bound } => {
            let duration = law.duration();
            let coefficient = accel_bound / (4.0 * std::f64::consts::SQRT_2);
            let pm = quadratic_map(&q_t, &b_t, family, accel_bound, duration);
            let window = quadratic_window(&q_t, coefficient);
            let det = exact_det_poly(&pm);
            let roots = poly::exact_root_count(&det, 0.0, 1.0);
            if roots > 0 {
                let first = poly::real_roots(&poly::rounded(&det).0, 0.0, 1.0)
                    .first()
                    .copied()
                    .unwrap_or(f64::NAN);
                return Err(ContinuumError::QuadraticSingular {
                    accel_bound,
                    duration,
                    root_t: first * duration,
                    window: describe_window(&window),
                });
            }
            // Acceleration d²x/dt² = (Q₂ X + b₂) · 2 / T², the same at every t.
            let accel = |x: &Point<D>| -> f64 {
                let a = matrix::apply(&pm.q[2], x);
                let b2 = pm.b.get(2).copied().unwrap_or([0.0; D]);
                norm(&std::array::from_fn::<f64, D, _>(|i| 2.0 * (a[i] + b2[i]) / (duration * duration)))
            };
            let max_accel = hull_vertices(start).iter().map(|&i| accel(&start[i])).fold(0.0, f64::max);
            let largest_duration = window.first().filter(|w| w.0 == 0.0).and_then(|w| w.1);
            let report = QuadraticReport {
                family: family.number(),
                accel_bound,
                coefficient,
                duration,
                admissible: window,
                largest_duration,
                det_roots: roots,
                max_accel,
            };
            (AffineMap::Polynomial(pm), TimeLaw::new(LawShape::Linear, duration), Some(report))
        }
    };
    let certificates = certify(&map, start, &law);
    keeps_apart(&certificates, options.radius)?;
    Ok(ContinuumPlan {
        map,
        law,
        final_matrix: q_t,
        final_translation: b_t,
        fit_residual,
        certificates,
        quadratic,
    })
}

/// det Q(s) of a polynomial map as an exact polynomial in s.
pub fn exact_det_poly<const D: usize>(m: &PolynomialMap<D>) -> poly::ExactPoly {
    let entries: Vec<Vec<poly::ExactPoly>> = (0..D)
        .map(|i| {
            (0..D)
                .map(|j| poly::exact(&m.q.iter().map(|c| c[i][j]).collect::<Vec<_>>()))
                .collect()
        })
        .collect();
    poly::exact_det(&entries)
}

/// The planner's certificates for a map over the formation `start`.
pub fn certify<const D: usize>(map: &AffineMap<D>, start: &[Point<D>], law: &TimeLaw) -> Certificates {
    let at = |value: f64, s: f64| Attained {
        value,
        at_s: s,
        at_t: law.t_of_s(s),
    };
    let (det_min, sigma_min) = match map {
        AffineMap::Polar(p) => {
            // det Q(s) = exp(s tr L), σ_min(Q(s)) = exp(s λ_min(L)): monotone in s.
            let trace: f64 = (0..D).map(|i| p.log_stretch[i][i]).sum();
            let lmin = p.stretch_logs().iter().copied().fold(f64::INFINITY, f64::min);
            let det = if trace < 0.0 { at(trace.exp(), 1.0) } else { at(1.0, 0.0) };
            let sigma = if lmin < 0.0 { at(lmin.exp(), 1.0) } else { at(1.0, 0.0) };
            (det, sigma)
        }
        AffineMap::Polynomial(m) => {
            let det = poly::rounded(&exact_det_poly(m));
            let (v, s) = det.min_on(0.0, 1.0);
            let (lower, s_sigma) = sigma_min_lower_bound(map);
            (at(v, s), at(lower, s_sigma))
        }
        AffineMap::Boxes(c) => {
            // det Q = e^{Σ l}, σ_min(Q) = e^{min l}: exact, least at a pose.
            let (det, s_det) = c.det_min();
            let (sigma, s_sigma) = c.sigma_min();
            (at(det, s_det), at(sigma, s_sigma))
        }
    };
    let start_min_distance = closest_pair(start).map(|(_, _, d)| d);
    let hull_vertices = hull_vertices(start).len();
    let (min_distance, candidate_pairs) = match start_min_distance {
        Some(_) => {
            let (c, pairs) = exact_min_distance(map, start, sigma_min.value, law);
            (Some(c), pairs)
        }
        None => (None, 0),
    };
    Certificates {
        det_min,
        sigma_min,
        start_min_distance,
        radius_bound: start_min_distance.map(|d| 0.5 * d * sigma_min.value),
        radius_exact: min_distance.map(|c| 0.5 * c.value),
        min_distance,
        hull_vertices,
        candidate_pairs,
    }
}

/// A certified lower bound on min over s ∈ [0, 1] of σ_min(Q(s)), by branch and
/// bound, and where the smallest value seen is: σ_min is 1-Lipschitz in the
/// spectral norm and ‖Q(s) − Q(m)‖ ≤ h ‖Q'(m)‖ + h²/2 · max ‖Q''‖ for |s − m| ≤ h,
/// so on an interval of half width h, σ_min ≥ σ_min(Q(m)) − h ‖Q'(m)‖ − h² M₂ / 2.
/// Refined until the bound is within 1e-6 of the smallest value seen (relative),
/// or a node budget is spent (the bound stays valid, only less tight).
fn sigma_min_lower_bound<const D: usize>(map: &AffineMap<D>) -> (f64, f64) {
    const RELATIVE: f64 = 1e-6;
    const BUDGET: usize = 1 << 20;
    let m2 = map.q_bounds()[2];
    // (σ_min, ‖Q'‖₂) at s.
    let probe = |s: f64| {
        let j = map.jet(s);
        (matrix::sigma_min(&j.q[0]), matrix::spectral_norm(&j.q[1]))
    };
    let pieces = 64;
    let mut best = (f64::INFINITY, 0.0);
    let mut stack: Vec<(f64, f64, (f64, f64))> = Vec::with_capacity(1024);
    for k in 0..pieces {
        let (a, b) = (k as f64 / pieces as f64, (k + 1) as f64 / pieces as f64);
        let v = probe(0.5 * (a + b));
        stack.push((a, b, v));
        for (s, value) in [(0.5 * (a + b), v.0), (a, probe(a).0)] {
            if value < best.0 {
                best = (value, s);
            }
        }
    }
    let end = probe(1.0).0;
    if end < best.0 {
        best = (end, 1.0);
    }
    let mut lower = f64::INFINITY;
    let mut nodes = 0;
    while let Some((a, b, (v, slope))) = stack.pop() {
        let h = 0.5 * (b - a);
        let lb = v - h * slope - 0.5 * h * h * m2;
        nodes += 1;
        if lb >= best.0 * (1.0 - RELATIVE) || nodes >= BUDGET || h < 1e-15 {
            lower = lower.min(lb.max(0.0));
            continue;
        }
        let m = 0.5 * (a + b);
        for (x, y) in [(a, m), (m, b)] {
            let mid = 0.5 * (x + y);
            let value = probe(mid);
            if value.0 < best.0 {
                best = (value.0, mid);
            }
            stack.push((x, y, value));
        }
    }
    (lower.min(best.0), best.1)
}

/// The exact closest approach over the motion, and how many pairs were examined.
///
/// An upper bound U comes from the closest pair at a few values of s; a pair whose
/// start distance exceeds U / σ_lo can never come closer than U, so only pairs
/// within that radius at the start are examined (a uniform grid finds them), each
/// by minimising its squared distance in s exactly: a convex sum of exponentials
/// for the polar path, a quartic for the quadratic family.
pub fn exact_min_distance<const D: usize>(
    map: &AffineMap<D>,
    start: &[Point<D>],
    sigma_lo: f64,
    law: &TimeLaw,
) -> (ClosestApproach, usize) {
    let n = start.len();
    let mut image = vec![[0.0; D]; n];
    let mut upper = (f64::INFINITY, 0.0, (0, 1));
    for k in 0..=8 {
        let s = k as f64 / 8.0;
        map.positions_into(s, start, &mut image);
        if let Some((i, j, d)) = closest_pair(&image) {
            if d < upper.0 {
                upper = (d, s, (i, j));
            }
        }
    }
    let radius = if sigma_lo > 0.0 {
        upper.0 / sigma_lo * (1.0 + 1e-9)
    } else {
        f64::INFINITY
    };
    let pair_min = PairMinimiser::new(map);
    let boxes: Vec<Aabb<D>> = start.iter().map(|&p| Aabb::point(p)).collect();
    let grid = Grid::new(boxes, radius.min(Aabb::of_points(start).extent().max(1e-300)));
    let (best, pairs) = (0..n)
        .into_par_iter()
        .fold(
            || (vec![0u32; n], (upper.0, upper.1, upper.2), 0usize),
            |(mut marks, mut best, mut count), i| {
                grid.neighbours(i, radius, true, &mut marks, |j, _| {
                    count += 1;
                    let d: Point<D> = std::array::from_fn(|c| start[j][c] - start[i][c]);
                    let (v, s) = pair_min.min(&d);
                    if v < best.0 {
                        best = (v, s, (i, j));
                    }
                });
                (marks, best, count)
            },
        )
        .map(|(_, best, count)| (best, count))
        .reduce(
            || ((f64::INFINITY, 0.0, (0, 1)), 0),
            |a, b| (if b.0 .0 < a.0 .0 { b.0 } else { a.0 }, a.1 + b.1),
        );
    (
        ClosestApproach {
            value: best.0,
            at_t: law.t_of_s(best.1),
            agents: best.2,
        },
        pairs,
    )
}

/// Exact minimiser of |Q(s) d| over s ∈ [0, 1] for one difference vector d.
struct PairMinimiser<'a, const D: usize> {
    map: &'a AffineMap<D>,
}

impl<'a, const D: usize> PairMinimiser<'a, D> {
    fn new(map: &'a AffineMap<D>) -> Self {
        PairMinimiser { map }
    }

    /// (min distance, s).
    fn min(&self, d: &Point<D>) -> (f64, f64) {
        match self.map {
            AffineMap::Polar(p) => {
                // |R E(s) d|² = Σ_k a_k e^{2 s λ_k}, a_k = (v_k · d)²: convex in s.
                let (lam, v) = (p.stretch_logs(), p.stretch_axes());
                let a: [f64; D] = std::array::from_fn(|k| {
                    let c: f64 = (0..D).map(|i| v[i][k] * d[i]).sum();
                    c * c
                });
                let h = |s: f64| (0..D).map(|k| a[k] * (2.0 * s * lam[k]).exp()).sum::<f64>();
                let dh = |s: f64| (0..D).map(|k| 2.0 * lam[k] * a[k] * (2.0 * s * lam[k]).exp()).sum::<f64>();
                let s = crate::affine::convex_argmin(dh);
                (h(s).max(0.0).sqrt(), s)
            }
            AffineMap::Polynomial(m) => {
                // |Σ_k (Q_k d) s^k|²: a polynomial of degree 2K − 2.
                let rows: Vec<Point<D>> = m.q.iter().map(|q| matrix::apply(q, d)).collect();
                let mut g = Poly(vec![0.0; 2 * rows.len() - 1]);
                for (a, ra) in rows.iter().enumerate() {
                    for (b, rb) in rows.iter().enumerate() {
                        g.0[a + b] += (0..D).map(|i| ra[i] * rb[i]).sum::<f64>();
                    }
                }
                let (v, s) = poly::fast_min_on(&g, 0.0, 1.0);
                (v.max(0.0).sqrt(), s)
            }
            // |R E(h) Vᵀ d|: convex along each leg.
            AffineMap::Boxes(c) => c.min_stretched(d),
        }
    }
}

/// Position of one agent at time t from the map alone (the agent side: no other
/// agent's data is needed).
pub fn agent_position<const D: usize>(map: &AffineMap<D>, law: &TimeLaw, start: &Point<D>, t: f64) -> Point<D> {
    let (q, b) = map.at(law.s(t));
    let x = matrix::apply(&q, start);
    std::array::from_fn(|i| x[i] + b[i])
}

/// Velocity of one agent at time t.
pub fn agent_velocity<const D: usize>(map: &AffineMap<D>, law: &TimeLaw, start: &Point<D>, t: f64) -> Point<D> {
    let j = map.jet(law.s(t));
    let x = matrix::apply(&j.q[1], start);
    let rate = law.rate(t);
    std::array::from_fn(|i| (x[i] + j.b[1][i]) * rate)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The text's example: square of side 4 → rectangle 8 × 2, translated by (10, −20).
    fn text_square() -> Vec<Point<2>> {
        vec![[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]]
    }

    const TEXT_Q: Mat<2> = [[2.0, 0.0], [0.0, 0.5]];

    #[test]
    fn quadratic_family_matches_the_texts_coefficients() {
        for (family, gamma, t) in [(QuadraticFamily::One, 1.0, 3.0), (QuadraticFamily::Two, 2.0, 2.0)] {
            let m = quadratic_map(&TEXT_Q, &[10.0, -20.0], family, gamma, t);
            let c = gamma / (4.0 * 2f64.sqrt());
            // In t: α_ij2 = Q1_ij / T, α_ij3 = Q2_ij / T², b_i2 = b1_i / T, b_i3 = b2_i / T².
            let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
            assert!(close(m.q[1][0][0] / t, 1.0 / t - c * t), "α112");
            assert!(close(m.q[1][1][1] / t, -1.0 / (2.0 * t) - c * t), "α222");
            assert!(close(m.q[1][0][1] / t, -c * t) && close(m.q[1][1][0] / t, -c * t), "α122, α212");
            assert!(m.q[2].iter().flatten().all(|&x| close(x / (t * t), c)), "α_ij3 = γ/(4√2)");
            let b3 = if family == QuadraticFamily::Two { -c } else { 0.0 };
            assert!(
                close(m.b[1][0] / t, 10.0 / t - b3 * t) && close(m.b[1][1] / t, -20.0 / t - b3 * t),
                "b_i2"
            );
            if family == QuadraticFamily::Two {
                assert!(close(m.b[2][0] / (t * t), -c) && close(m.b[2][1] / (t * t), -c), "b_i3");
            }
            let map = AffineMap::Polynomial(m);
            let (q1, b1) = map.at(1.0);
            assert!(
                close(q1[0][0], 2.0) && close(q1[1][1], 0.5) && close(q1[0][1], 0.0) && close(q1[1][0], 0.0),
                "Q(T) = Q_T (q21(T) = 0, not 2)"
            );
            assert!(close(b1[0], 10.0) && close(b1[1], -20.0), "b(T) = b_T");
        }
    }

    #[test]
    fn quadratic_window_is_exact_and_the_texts_ranges_are_wrong() {
        // det Q(τ) = (1 + τ)(1 − τ/2) − u τ(1 − τ)(2 + τ/2): T* = sqrt(min g / c).
        let g = |t: f64| (1.0 + t) * (1.0 - t / 2.0) / (t * (1.0 - t) * (2.0 + t / 2.0));
        let brute = (1..200_000).map(|k| g(k as f64 / 200_000.0)).fold(f64::INFINITY, f64::min);
        for gamma in [1.0, 2.0] {
            let c = gamma / (4.0 * 2f64.sqrt());
            let window = quadratic_window(&TEXT_Q, c);
            assert_eq!(window.len(), 1, "one interval from 0: {window:?}");
            let t_star = window[0].1.expect("bounded");
            assert!(
                (t_star - (brute / c).sqrt()).abs() < 1e-6,
                "T* = {t_star} vs brute force {}",
                (brute / c).sqrt()
            );
            let start = text_square();
            let goal = GoalSpec::Transform {
                matrix: TEXT_Q,
                translation: [10.0, -20.0],
            };
            let options = ContinuumOptions {
                map: MapChoice::Quadratic {
                    family: QuadraticFamily::One,
                    accel_bound: gamma,
                },
                ..Default::default()
            };
            let ok = plan(&start, &goal, TimeLaw::new(LawShape::Linear, t_star * (1.0 - 1e-6)), &options).expect("just inside T*");
            assert_eq!(ok.quadratic.as_ref().map(|q| q.det_roots), Some(0), "no root inside");
            assert!(ok.certificates.det_min.value > 0.0, "det stays positive");
            let refused = plan(&start, &goal, TimeLaw::new(LawShape::Linear, t_star * (1.0 + 1e-6)), &options);
            assert!(
                matches!(refused, Err(ContinuumError::QuadraticSingular { .. })),
                "just beyond T* is refused: {refused:?}"
            );
        }
        // The text: "γ = 1 … T < 5", "γ = 2 … T < 2". T = 4 with γ = 1 is refused.
        let w1 = quadratic_window(&TEXT_Q, 1.0 / (4.0 * 2f64.sqrt()));
        assert!(w1[0].1.expect("bounded") < 3.4, "γ = 1: T* ≈ 3.36, not 5");
    }

    #[test]
    fn a_mirror_goal_is_refused() {
        let goal = GoalSpec::Transform {
            matrix: [[-1.0, 0.0], [0.0, 1.0]],
            translation: [0.0, 0.0],
        };
        let r = plan(
            &text_square(),
            &goal,
            TimeLaw::new(LawShape::Smooth, 1.0),
            &ContinuumOptions::default(),
        );
        assert!(matches!(r, Err(ContinuumError::Mirror { .. })), "{r:?}");
    }

    #[test]
    fn rotation_by_pi_swaps_antipodes_at_constant_separation() {
        let n = 12;
        let start: Vec<Point<2>> = (0..n)
            .map(|k| {
                let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                [5.0 * a.cos(), 5.0 * a.sin()]
            })
            .collect();
        let goal = GoalSpec::Transform {
            matrix: [[-1.0, 0.0], [0.0, -1.0]],
            translation: [0.0, 0.0],
        };
        let law = TimeLaw::new(LawShape::Smooth, 4.0);
        let planned = plan(&start, &goal, law, &ContinuumOptions::default()).expect("a rotation is reachable");
        let d0 = closest_pair(&start).expect("pairs").2;
        let c = &planned.certificates;
        assert!(
            (c.min_distance.expect("pairs").value - d0).abs() < 1e-12 * d0,
            "rigid: separation preserved"
        );
        assert!(
            (c.sigma_min.value - 1.0).abs() < 1e-12 && (c.det_min.value - 1.0).abs() < 1e-12,
            "rotation: σ = det = 1"
        );
        for (k, p) in start.iter().enumerate() {
            let end = agent_position(&planned.map, &planned.law, p, 4.0);
            let antipode = start[(k + n / 2) % n];
            assert!(
                (end[0] - antipode[0]).abs() < 1e-12 && (end[1] - antipode[1]).abs() < 1e-12,
                "agent {k} ends on its antipode"
            );
        }
        // The quadratic family cannot do it: M(τ) = (1 − 2τ) I is singular at τ = 1/2.
        let window = quadratic_window(&[[-1.0, 0.0], [0.0, -1.0]], 1.0);
        assert!(window.is_empty(), "no admissible T: {window:?}");
    }

    #[test]
    fn goal_positions_are_fitted_or_refused() {
        let start = vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [0.3, 0.6]];
        let q: Mat<2> = [[1.5, 0.4], [-0.2, 0.8]];
        let goal: Vec<Point<2>> = start
            .iter()
            .map(|p| {
                let y = matrix::apply(&q, p);
                [y[0] + 3.0, y[1] - 1.0]
            })
            .collect();
        let (fq, fb, residual) = goal_map(&start, &GoalSpec::Positions(goal.clone()), 1e-9).expect("affine");
        assert!(
            fq.iter().flatten().zip(q.iter().flatten()).all(|(a, b)| (a - b).abs() < 1e-12),
            "Q recovered"
        );
        assert!((fb[0] - 3.0).abs() < 1e-12 && (fb[1] + 1.0).abs() < 1e-12, "b recovered");
        assert!(residual.expect("fitted") < 1e-12, "negligible residual");
        let mut bent = goal;
        bent[4][0] += 0.01;
        let e = goal_map(&start, &GoalSpec::Positions(bent), 1e-9).expect_err("not affine");
        // The moved agent is an interior point of low leverage: the least-squares fit
        // leaves most of its 0.01 as its own miss, the largest of all.
        let ContinuumError::NotAffine { agent, residual, .. } = &e else {
            panic!("not affine: {e}")
        };
        assert_eq!(*agent, 4, "names the agent that was moved: {e}");
        assert!(*residual > 0.005 && *residual < 0.01, "most of the 0.01 move: {e}");
        assert!(e.to_string().contains("homotopy"), "points to the homotopy method: {e}");
    }

    #[test]
    fn box_goal_maps_the_bounding_box() {
        let start = vec![[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [0.0, 2.0], [1.0, 1.0]];
        let angle: f64 = 0.5;
        let rotation = [[angle.cos(), -angle.sin()], [angle.sin(), angle.cos()]];
        let goal = GoalSpec::Box {
            center: [10.0, 5.0],
            sides: [2.0, 6.0],
            rotation,
        };
        let (q, b, _) = goal_map(&start, &goal, 1e-9).expect("box");
        let image = |p: &Point<2>| {
            let y = matrix::apply(&q, p);
            [y[0] + b[0], y[1] + b[1]]
        };
        let c = image(&[2.0, 1.0]);
        assert!((c[0] - 10.0).abs() < 1e-12 && (c[1] - 5.0).abs() < 1e-12, "centre to centre");
        let e = image(&[4.0, 1.0]);
        let half = norm(&[e[0] - c[0], e[1] - c[1]]);
        assert!((half - 1.0).abs() < 1e-12, "x side 4 → 2");
    }
}
