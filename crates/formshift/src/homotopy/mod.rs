//! The polynomial homotopy planner (Chapter III of the dissertation).
//!
//! Agent k sits at the root `z_k = x_k + i y_k` of a polynomial. The path
//! `H(s, z) = (1 - s) γ P_a(z) + s P_b(z)` from the start polynomial to the goal
//! polynomial moves the roots; as long as it avoids the discriminant variety (a
//! double root), no two agents meet. γ = 1 is the text's straight line; other γ on
//! the unit circle give other braids (and other agent → goal assignments).
//!
//! ```
//! use formshift::homotopy::{plan, GammaChoice, HomotopyOptions};
//! let start = [[-1.0, 0.0], [1.0, 0.0]];
//! let goal = [[0.0, -1.0], [0.0, 1.0]];
//! // The straight path makes the two agents meet at the origin at s = 1/2 ...
//! let straight = HomotopyOptions { gamma: GammaChoice::Straight, ..Default::default() };
//! assert!(plan(&start, &goal, &straight).is_err());
//! // ... a rotated γ does not.
//! let planned = plan(&start, &goal, &HomotopyOptions::default()).unwrap();
//! assert!(planned.chosen.separation.is_some_and(|s| s > 0.5));
//! ```

mod agent;
mod discriminant;
mod kernel;
mod per_root;
mod tracker;

pub use agent::{agent_path, AgentError, AgentPath, GroupTranslation, SharedPlan, Tracking};
pub use discriminant::{Crossing, EXACT_CHECK_MAX_AGENTS};
pub use tracker::{s_of_mu, RootTrackingOptions, TrackFailure, TrackStats};

use crate::geometry::closest_pair;
use crate::path::HermitePath;
use crate::verify::path_separation;
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tracker::{Prepared, Reduced};

/// `Auto` runs the exact check (of every candidate) only up to this many agents;
/// beyond, each candidate's tracking certificates and the verifier stand alone.
pub const EXACT_CHECK_AUTO_MAX_AGENTS: usize = 32;

/// Default of [`HomotopyOptions::keep_paths_below`].
pub const KEEP_PATHS_BELOW: usize = 400;

/// How γ is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GammaChoice {
    /// Search the unit circle (see [`HomotopyOptions`]).
    Auto,
    /// γ = 1: the text's straight line in polynomial space.
    Straight,
    /// A given γ (nonzero).
    Fixed(C64),
}

/// The frame in which the polynomial deforms.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Frame {
    /// The text's split into deformation and translation (Sec. III.A): the roots are
    /// positions relative to the group's centroid, which moves on the straight line
    /// from the start centroid to the goal centroid at the same rate σ. A shared
    /// translation moves no agent closer to another, so the certificates carry over.
    #[default]
    Centroid,
    /// One polynomial in world coordinates: its roots carry the translation too. For
    /// formations far apart the roots sweep wide arcs between them (the text's Fig. 15
    /// goal, 141 units away, gives three times the length of the centroid frame).
    Fixed,
}

/// Options of the homotopy planner.
#[derive(Clone, Debug)]
pub struct HomotopyOptions {
    /// How γ is chosen.
    pub gamma: GammaChoice,
    /// The frame of the polynomial.
    pub frame: Frame,
    /// Root tracker settings.
    pub track: RootTrackingOptions,
    /// Number of equally spaced angles tried by `Auto` (φ = 2πk/count, φ = π skipped).
    pub candidates: usize,
    /// `Auto` considers candidates whose total path length is within this fraction
    /// of the shortest candidate's, and among them takes the largest certified
    /// minimum separation.
    pub length_slack: f64,
    /// Run the exact discriminant check for groups up to this size.
    pub exact_check_max_agents: usize,
    /// Below this many agents `Auto` keeps every candidate's path; from here on it
    /// keeps the group paths of only the two likeliest winners (bounded memory). A
    /// candidate tracked per root keeps its roots' own paths and builds its group path
    /// again from them; one tracked jointly is tracked again if it must be certified or
    /// wins.
    pub keep_paths_below: usize,
}

impl Default for HomotopyOptions {
    fn default() -> Self {
        HomotopyOptions {
            gamma: GammaChoice::Auto,
            frame: Frame::Centroid,
            track: RootTrackingOptions::default(),
            candidates: 12,
            length_slack: 0.25,
            exact_check_max_agents: EXACT_CHECK_MAX_AGENTS,
            keep_paths_below: KEEP_PATHS_BELOW,
        }
    }
}

/// Translation and scale that map the formations into the unit disc.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct Normalisation {
    /// Centre (subtracted first).
    pub center: [f64; 2],
    /// Scale (divided by next).
    pub scale: f64,
}

impl Normalisation {
    /// Centre of the bounding box, radius of the enclosing disc about it.
    pub fn of(points: impl Iterator<Item = [f64; 2]> + Clone) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in points.clone() {
            for c in 0..2 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
        }
        let center = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        let radius = points
            .map(|p| ((p[0] - center[0]).powi(2) + (p[1] - center[1]).powi(2)).sqrt())
            .fold(0.0, f64::max);
        Normalisation {
            center,
            scale: if radius > 0.0 { radius } else { 1.0 },
        }
    }

    /// Real point to normalised complex number.
    pub fn to_complex(&self, p: [f64; 2]) -> C64 {
        C64::new((p[0] - self.center[0]) / self.scale, (p[1] - self.center[1]) / self.scale)
    }

    /// Normalised complex number back to a real point.
    pub fn to_point(&self, z: C64) -> [f64; 2] {
        [self.center[0] + self.scale * z.re, self.center[1] + self.scale * z.im]
    }

    /// Normalised derivative back to real units.
    pub fn to_vector(&self, dz: C64) -> [f64; 2] {
        [self.scale * dz.re, self.scale * dz.im]
    }
}

/// The outcome of one γ candidate.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Candidate {
    /// γ = e^{iφ}: the angle φ in radians (or arg γ for a fixed γ).
    pub angle: f64,
    /// γ as [re, im].
    pub gamma: [f64; 2],
    /// Certified minimum separation along the path (0 if it failed). `None` when it
    /// was not certified: its separation at the knots (an upper bound) already showed
    /// that it could not beat the chosen candidate.
    pub separation: Option<f64>,
    /// An upper bound on the separation along the path from the distances measured
    /// at the knots while tracking (0 if it failed; ∞ for a single agent, `null` in
    /// JSON).
    #[serde(default, with = "infinite_as_null")]
    pub knot_separation: f64,
    /// Sum of all agents' path lengths in the polynomial's frame (∞ if it failed;
    /// `null` in JSON, which has no infinity).
    #[serde(with = "infinite_as_null")]
    pub length: f64,
    /// Number of knots of the path.
    pub knots: usize,
    /// Why it failed, if it did.
    pub failure: Option<String>,
}

/// Serde helper: JSON has no infinity, so +∞ is written as `null` and read back.
mod infinite_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(x: &f64, serializer: S) -> Result<S::Ok, S::Error> {
        if x.is_finite() {
            serializer.serialize_f64(*x)
        } else {
            serializer.serialize_none()
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(deserializer)?.unwrap_or(f64::INFINITY))
    }
}

/// A crossing of the path with the discriminant variety, in real coordinates.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct CrossingReport {
    /// s* as [re, im].
    pub s: [f64; 2],
    /// Where the double root sits.
    pub at: [f64; 2],
    /// Real and in [0, 1]: a collision on the path.
    pub on_path: bool,
    /// ln |s*/(1 - s*)|: locates s* when it is within e^-700 of 0 or 1.
    pub mu: f64,
}

/// A planned homotopy: the shared plan, the agents' paths, and how γ was chosen.
#[derive(Clone, Debug)]
pub struct HomotopyPlan {
    /// What every agent needs to compute its own path.
    pub shared: SharedPlan,
    /// All agents' paths in s (real coordinates).
    pub path: HermitePath<2>,
    /// Goal index reached by each agent.
    pub goal_of: Vec<usize>,
    /// The chosen candidate.
    pub chosen: Candidate,
    /// The straight path (γ = 1) for comparison, if it was tried.
    pub straight: Option<Candidate>,
    /// Every candidate tried, in the order tried.
    pub candidates: Vec<Candidate>,
    /// Crossing parameters of the straight path (Sec. III.B.2), if the exact check ran.
    pub straight_crossings: Option<Vec<CrossingReport>>,
    /// Tracker counters of the chosen path.
    pub stats: TrackStats,
    /// Candidates tracked a second time because their paths had been dropped to bound
    /// memory (see [`HomotopyOptions::keep_paths_below`]).
    pub retracked: usize,
}

/// Why no plan came out.
#[derive(Clone, Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HomotopyError {
    /// The requested path meets the discriminant variety.
    #[error("the path with γ = {gamma:?} meets the discriminant variety: {}", describe_crossings(.crossings))]
    Crosses {
        /// γ as [re, im].
        gamma: [f64; 2],
        /// The crossings on the path.
        crossings: Vec<CrossingReport>,
    },
    /// The leading coefficient vanishes on the path (γ real negative): agents escape to infinity.
    #[error(
        "γ = {gamma:?} is real and negative: the leading coefficient (1-s)γ + s vanishes at s = {s:.6} and the agents escape to infinity"
    )]
    Escapes {
        /// γ as [re, im].
        gamma: [f64; 2],
        /// Where the degree drops.
        s: f64,
    },
    /// Tracking failed for every γ tried.
    #[error("no γ gave a collision-free path; {}", describe_failures(.candidates))]
    NoPath {
        /// What happened to each.
        candidates: Vec<Candidate>,
    },
}

fn describe_crossings(c: &[CrossingReport]) -> String {
    c.iter()
        .filter(|c| c.on_path)
        .map(|c| {
            format!(
                "two agents meet at s = {:.6} (s/(1-s) = e^{:.4}) at ({:.6}, {:.6})",
                c.s[0], c.mu, c.at[0], c.at[1]
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn describe_failures(c: &[Candidate]) -> String {
    c.iter()
        .map(|c| format!("φ = {:.3}: {}", c.angle, c.failure.as_deref().unwrap_or("ok")))
        .collect::<Vec<_>>()
        .join("; ")
}

struct Trial {
    candidate: Candidate,
    result: Option<TrialPath>,
}

/// A tracked candidate, and its path once it is needed.
struct TrialPath {
    tracked: tracker::Tracked,
    /// Built when the candidate is certified or wins ([`to_path`]).
    built: Option<BuiltPath>,
}

/// A candidate's group path in σ, its μ knots and dμ/dσ at each of them.
struct BuiltPath {
    path: HermitePath<2>,
    mu_knots: Vec<f64>,
    speed_factors: Vec<f64>,
}

impl TrialPath {
    /// The tracking and the group path (built if it was not).
    fn into_built(mut self, problem: &Problem) -> (tracker::Tracked, BuiltPath) {
        self.path(problem);
        let built = self.built.expect("the path was just built");
        (self.tracked, built)
    }

    /// The group path, built once.
    fn path(&mut self, problem: &Problem) -> &BuiltPath {
        let tracked = &self.tracked;
        self.built.get_or_insert_with(|| {
            let at = tracked.at_knots(&problem.reduced, &problem.prepared);
            let (path, mu_knots, speed_factors) = to_path(problem.start, problem.goal, tracked, &at, &problem.norm);
            BuiltPath {
                path,
                mu_knots,
                speed_factors,
            }
        })
    }
}

/// Share of σ spread uniformly over the tracked window in μ (see [`to_path`]).
const IDLE_SHARE: f64 = 0.05;

/// Group path in σ from roots tracked in μ.
///
/// σ is the fraction of the group's total path length (summed over agents): the
/// text's s crowds the motion of a large group into a sliver of [0, 1] (for 1000
/// agents of a grid going to a circle, into s < 1e-80), so time laws run σ instead.
/// The first and last segments join the exact start and goal points to the ends of
/// the tracked window; there the true paths are straight to first order.
/// Returns the path, the μ knots, and dμ/dσ at each tracked knot.
fn to_path(
    start: &[[f64; 2]],
    goal: &[[f64; 2]],
    tracked: &tracker::Tracked,
    at: &tracker::AtKnots,
    norm: &Normalisation,
) -> (HermitePath<2>, Vec<f64>, Vec<f64>) {
    let n = tracked.goal_of.len();
    let k_count = tracked.knots.len();
    // Blocks of n, one per knot of the path: the start formation, the tracked knots,
    // the goal points reached. The derivatives are the tangents in μ (the first and
    // last repeated for the end pieces) until they are scaled to σ below.
    let mut positions: Vec<[f64; 2]> = Vec::with_capacity((k_count + 2) * n);
    positions.extend_from_slice(start);
    for knot in &at.positions {
        positions.extend(knot.iter().map(|&z| norm.to_point(z)));
    }
    positions.extend(tracked.goal_of.iter().map(|&k| goal[k]));
    let mut derivatives: Vec<[f64; 2]> = Vec::with_capacity((k_count + 2) * n);
    for i in std::iter::once(0).chain(0..k_count).chain(std::iter::once(k_count - 1)) {
        derivatives.extend(at.tangents[i].iter().map(|&z| norm.to_vector(z)));
    }
    let block = |b: usize| b * n..(b + 1) * n;
    let dist = |p: [f64; 2], q: [f64; 2]| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
    let chord = |b: usize| -> f64 { (0..n).map(|j| dist(positions[b * n + j], positions[(b + 1) * n + j])).sum() };
    // Group length of each piece: start chord, tracked segments (in μ), goal chord.
    let mut lengths = vec![chord(0)];
    lengths.par_extend((0..k_count - 1).into_par_iter().map(|i| {
        let h = tracked.knots[i + 1] - tracked.knots[i];
        let (now, next) = (block(i + 1), block(i + 2));
        crate::path::group_segment_length(
            h,
            &positions[now.clone()],
            &derivatives[now],
            &positions[next.clone()],
            &derivatives[next],
        )
    }));
    lengths.push(chord(k_count));
    // A floor on dσ/dμ, so that stretches where the group barely moves (and the
    // direction of the few moving agents turns) still take a share of σ: without it
    // those turns would happen in no time, with enormous accelerations.
    let window = tracked.knots[k_count - 1] - tracked.knots[0];
    let inner: f64 = lengths[1..lengths.len() - 1].iter().sum();
    let floor = if window > 0.0 { IDLE_SHARE * inner / window } else { 0.0 };
    for i in 0..k_count - 1 {
        lengths[i + 1] += floor * (tracked.knots[i + 1] - tracked.knots[i]);
    }
    // The group speed in μ at tracked knot i.
    let group_speed = |i: usize| -> f64 { derivatives[block(i + 1)].iter().map(|v| (v[0] * v[0] + v[1] * v[1]).sqrt()).sum() };
    // The end pieces are straight to first order (z - a ∝ λ, z - b ∝ 1/λ), and their
    // chord equals the group speed S in μ at the window's ends. Give them the σ-length
    // that makes the chord's speed match the tangent's: chord (S + floor) / S.
    let last_piece = lengths.len() - 1;
    for (piece, knot) in [(0, 0), (last_piece, k_count - 1)] {
        let speed = group_speed(knot);
        if speed > 0.0 {
            lengths[piece] *= (speed + floor) / speed;
        }
    }
    let total: f64 = lengths.iter().sum();
    if !(total > 0.0) {
        let still: Vec<[f64; 2]> = start.to_vec();
        return (
            HermitePath::try_new(
                vec![0.0, 1.0],
                n,
                still.iter().chain(&still).copied().collect(),
                vec![[0.0, 0.0]; 2 * n],
            )
            .expect("a group at rest at its (valid) start points"),
            tracked.knots.clone(),
            vec![0.0; k_count],
        );
    }
    let mut knots = vec![0.0];
    let mut acc = 0.0;
    for l in &lengths[..lengths.len() - 1] {
        acc += l;
        knots.push(acc / total);
    }
    knots.push(1.0);
    let factors: Vec<f64> = (0..k_count)
        .map(|i| {
            let speed = group_speed(i) + floor;
            if speed > 0.0 {
                total / speed
            } else {
                0.0
            }
        })
        .collect();
    // dz/dσ = dz/dμ · dμ/dσ; the end blocks take the first and last knots' factors.
    for (b, derivatives) in derivatives.chunks_mut(n.max(1)).enumerate() {
        let factor = factors[b.saturating_sub(1).min(k_count - 1)];
        for v in derivatives {
            *v = [v[0] * factor, v[1] * factor];
        }
    }
    // Knots must increase strictly even if a piece is too short to register in f64.
    for i in 1..knots.len() - 1 {
        if knots[i] <= knots[i - 1] {
            knots[i] = knots[i - 1] + f64::EPSILON * 0.5;
        }
    }
    let path = HermitePath::try_new(knots, n, positions, derivatives)
        .expect("tracked knots increase from 0 to 1, and the tracked roots and tangents are finite");
    (path, tracked.knots.clone(), factors)
}

struct Problem<'a> {
    start: &'a [[f64; 2]],
    goal: &'a [[f64; 2]],
    reduced: Reduced,
    prepared: Prepared,
    norm: Normalisation,
    /// The smaller closest-pair distance of the start and of the goal formation:
    /// every path's separation is at most this.
    ends_separation: f64,
}

impl<'a> Problem<'a> {
    /// The normalised problem and everything about it that does not depend on γ.
    fn new(start: &'a [[f64; 2]], goal: &'a [[f64; 2]]) -> Self {
        let norm = Normalisation::of(start.iter().chain(goal).copied());
        let a: Vec<C64> = start.iter().map(|&p| norm.to_complex(p)).collect();
        let b: Vec<C64> = goal.iter().map(|&p| norm.to_complex(p)).collect();
        let reduced = Reduced::new(&a, &b);
        let closest = |points: &[[f64; 2]]| closest_pair(points).map_or(f64::INFINITY, |(_, _, d)| d);
        Problem {
            start,
            goal,
            prepared: Prepared::new(&reduced),
            reduced,
            norm,
            ends_separation: closest(start).min(closest(goal)),
        }
    }
}

impl Trial {
    /// Drops the candidate's path to bound memory. The own paths of per-root tracking
    /// stay: far smaller than the path (a few kilobytes per agent), they spare a second
    /// tracking if the path is needed after all.
    fn drop_path(&mut self) {
        if let Some(result) = &mut self.result {
            result.built = None;
            if !matches!(result.tracked.roots, tracker::TrackedRoots::PerRoot(_)) {
                self.result = None;
            }
        }
    }

    /// Certifies the separation along the path (once); a zero separation fails it.
    fn certify(&mut self, problem: &Problem) {
        if self.candidate.separation.is_some() {
            return;
        }
        let Some(result) = &mut self.result else { return };
        let separation = path_separation(&result.path(problem).path).map(|s| s.min).unwrap_or(f64::INFINITY);
        self.candidate.separation = Some(separation);
        if !(separation > 0.0) {
            self.candidate.failure = Some("certified separation is zero".into());
        }
    }
}

fn try_gamma(problem: &Problem, gamma: C64, angle: f64, options: &RootTrackingOptions) -> Trial {
    let (reduced, norm) = (&problem.reduced, &problem.norm);
    match track(reduced, &problem.prepared, gamma, options) {
        Ok(tracked) => {
            let knot_separation = (tracked.knot_separation * norm.scale).min(problem.ends_separation);
            let mut result = TrialPath { tracked, built: None };
            let (length, knots) = match result.tracked.length {
                // The start and goal formations at both ends (see `to_path`).
                Some(length) => (length * norm.scale, result.tracked.knots.len() + 2),
                // Tracked jointly (a small group): the path in σ, built now.
                None => {
                    let path = &result.path(problem).path;
                    (path.total_arc_length(), path.knots().len())
                }
            };
            Trial {
                candidate: Candidate {
                    angle,
                    gamma: [gamma.re, gamma.im],
                    separation: None,
                    knot_separation,
                    length,
                    knots,
                    failure: None,
                },
                result: Some(result),
            }
        }
        Err(f) => {
            let at = norm.to_point(f.z);
            Trial {
                candidate: Candidate {
                    angle,
                    gamma: [gamma.re, gamma.im],
                    separation: Some(0.0),
                    knot_separation: 0.0,
                    length: f64::INFINITY,
                    knots: 0,
                    failure: Some(format!(
                        "{} (agents {} and {} at distance {:.3e} near ({:.4}, {:.4}), s = {:.6})",
                        f.reason,
                        f.agents.0,
                        f.agents.1,
                        f.distance * norm.scale,
                        at[0],
                        at[1],
                        f.s
                    )),
                },
                result: None,
            }
        }
    }
}

/// Tracks per root for large enough groups ([`RootTrackingOptions::per_root_from`]), falling
/// back to tracking all roots together if any root fails (the joint tracker's failure
/// report names the two agents that meet).
fn track(reduced: &Reduced, prepared: &Prepared, gamma: C64, options: &RootTrackingOptions) -> Result<tracker::Tracked, TrackFailure> {
    if prepared.moving() >= options.per_root_from.max(1) {
        if let Ok(tracked) = per_root::track(reduced, prepared, gamma, options) {
            return Ok(tracked);
        }
    }
    tracker::track(reduced, prepared, gamma, options)
}

/// Whether a normalised point set equals its complex conjugate (mirror image in
/// the real axis), to 1e-12: then P has real coefficients.
fn mirror_symmetric(points: &[C64]) -> bool {
    let key = |z: C64| ((z.re * 1e12).round() as i64, (z.im * 1e12).round() as i64);
    let set: std::collections::HashSet<(i64, i64)> = points.iter().map(|&z| key(z)).collect();
    points.iter().all(|&z| set.contains(&key(z.conj())))
}

/// Plans a collision-free formation change with the homotopy method.
///
/// `start[k]` and `goal` are points in the plane; the goal set is reached as a set
/// (the path decides which agent takes which goal point). Inputs must be finite and
/// distinct within each formation (see [`crate::scenario`] for validation).
///
/// In the [`Frame::Centroid`] frame (the default) crossing and failure locations in
/// errors are relative to the group's centroid.
pub fn plan(start: &[[f64; 2]], goal: &[[f64; 2]], options: &HomotopyOptions) -> Result<HomotopyPlan, HomotopyError> {
    let translation = match options.frame {
        Frame::Fixed => None,
        Frame::Centroid => Some(GroupTranslation {
            from: centroid(start),
            to: centroid(goal),
        }),
    };
    let Some(translation) = translation.filter(|t| t.from != [0.0; 2] || t.to != [0.0; 2]) else {
        return plan_in_frame(start, goal, options);
    };
    let (local_start, local_goal) = translation.relative(start, goal);
    let mut planned = plan_in_frame(&local_start, &local_goal, options)?;
    let path = std::mem::replace(&mut planned.path, placeholder_path());
    // To world coordinates, with the ends exactly as given (adding the centroids back
    // can round the last bit), checked once.
    let (knots, n, mut positions, mut derivatives) = path.into_parts();
    translation.add_to(&knots, n, &mut positions, &mut derivatives);
    let last = (knots.len() - 1) * n;
    positions[..n].copy_from_slice(start);
    for (j, &g) in planned.goal_of.iter().enumerate() {
        positions[last + j] = goal[g];
    }
    planned.path = HermitePath::try_new(knots, n, positions, derivatives)
        .expect("the tracked path moved by the centroids, within the coordinates' range");
    planned.shared.start = start.to_vec();
    planned.shared.goal = goal.to_vec();
    planned.shared.translation = Some(translation);
    Ok(planned)
}

/// A one-agent path at rest, to stand in while a plan's path is rebuilt.
fn placeholder_path() -> HermitePath<2> {
    HermitePath::try_new(vec![0.0, 1.0], 1, vec![[0.0; 2]; 2], vec![[0.0; 2]; 2]).expect("a path at rest at the origin")
}

/// Mean of a non-empty point set (the origin for an empty one).
fn centroid(points: &[[f64; 2]]) -> [f64; 2] {
    let n = points.len().max(1) as f64;
    let sum = points.iter().fold([0.0; 2], |acc, p| [acc[0] + p[0], acc[1] + p[1]]);
    [sum[0] / n, sum[1] / n]
}

/// [`plan`] with the polynomial's roots at the given points (no translation split).
fn plan_in_frame(start: &[[f64; 2]], goal: &[[f64; 2]], options: &HomotopyOptions) -> Result<HomotopyPlan, HomotopyError> {
    let problem = Problem::new(start, goal);
    let (norm, a, b) = (problem.norm, &problem.reduced.start, &problem.reduced.goal);
    // The exact check stands only if every zero of the Wronskian converged.
    let exact_limit = match options.gamma {
        GammaChoice::Auto => options.exact_check_max_agents.min(EXACT_CHECK_AUTO_MAX_AGENTS),
        _ => options.exact_check_max_agents,
    };
    let exact = (start.len() <= exact_limit)
        .then(|| discriminant::critical_points(&problem.reduced))
        .filter(|cp| cp.converged);
    let report = |gamma: C64| -> Option<Vec<CrossingReport>> {
        exact.as_ref().map(|cp| {
            cp.crossings(gamma)
                .into_iter()
                .map(|c| CrossingReport {
                    s: [c.s.re, c.s.im],
                    at: norm.to_point(c.z),
                    on_path: c.on_path,
                    mu: c.mu,
                })
                .collect()
        })
    };
    let straight_crossings = report(C64::new(1.0, 0.0));

    let single = |gamma: C64| -> Result<Trial, HomotopyError> {
        if let Some(s) = discriminant::CriticalPoints::leading_vanishes(gamma) {
            return Err(HomotopyError::Escapes {
                gamma: [gamma.re, gamma.im],
                s,
            });
        }
        if let Some(c) = report(gamma) {
            if c.iter().any(|c| c.on_path) {
                return Err(HomotopyError::Crosses {
                    gamma: [gamma.re, gamma.im],
                    crossings: c.into_iter().filter(|c| c.on_path).collect(),
                });
            }
        }
        Ok(try_gamma(&problem, gamma, gamma.arg(), &options.track))
    };

    let (trials, straight_index) = match options.gamma {
        GammaChoice::Straight => (vec![single(C64::new(1.0, 0.0))?], Some(0)),
        GammaChoice::Fixed(g) => (vec![single(g)?], None),
        GammaChoice::Auto => {
            let count = options.candidates.max(1);
            let mut angles: Vec<f64> = (0..count)
                .map(|k| {
                    let phi = 2.0 * std::f64::consts::PI * k as f64 / count as f64;
                    if phi > std::f64::consts::PI {
                        phi - 2.0 * std::f64::consts::PI
                    } else {
                        phi
                    }
                })
                .filter(|phi| (phi.abs() - std::f64::consts::PI).abs() > 1e-9)
                .collect();
            angles.sort_by(|x, y| x.abs().total_cmp(&y.abs()).then(y.total_cmp(x)));
            // Mirror-symmetric formations: γ̄ gives the mirror image of γ's path (same
            // separation and length), so only φ ≥ 0 needs tracking.
            let mirrored = mirror_symmetric(a) && mirror_symmetric(b);
            if mirrored {
                angles.retain(|&phi| phi >= 0.0);
            }
            let run = |&phi: &f64| {
                let gamma = C64::from_polar(1.0, phi);
                match single(gamma) {
                    Ok(t) => t,
                    Err(e) => Trial {
                        candidate: Candidate {
                            angle: phi,
                            gamma: [gamma.re, gamma.im],
                            separation: Some(0.0),
                            knot_separation: 0.0,
                            length: f64::INFINITY,
                            knots: 0,
                            failure: Some(e.to_string()),
                        },
                        result: None,
                    },
                }
            };
            // Candidates in parallel: better than splitting each sweep (measured for
            // n = 1000: 105 s instead of 138 s for grid → circle).
            let trials: Vec<Trial> = if start.len() < options.keep_paths_below {
                angles.par_iter().map(run).collect()
            } else {
                // Each thread takes the next candidate as soon as it is free (no batches:
                // it does not wait for another thread's candidate), and only the group
                // paths of the few likeliest to win are kept: a candidate whose path was
                // dropped builds it again from its roots' own paths, or if it was tracked
                // jointly is tracked again, should it be certified or win (the same path:
                // tracking is deterministic). Memory holds the candidates in flight, those
                // few and the roots' own paths.
                let done = std::sync::Mutex::new(Vec::<Trial>::with_capacity(angles.len()));
                angles.par_iter().with_max_len(1).for_each(|phi| {
                    let mut trial = run(phi);
                    // The straight path is certified for the summary anyway.
                    if trial.candidate.angle == 0.0 {
                        trial.certify(&problem);
                    }
                    let mut done = done.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
                    done.push(trial);
                    keep_likeliest_paths(&mut done, options.length_slack);
                });
                let mut trials = done.into_inner().unwrap_or_else(|poisoned| poisoned.into_inner());
                // In the candidates' own order, whichever finished first.
                let order = |t: &Trial| angles.iter().position(|&phi| phi == t.candidate.angle);
                trials.sort_by_key(order);
                trials
            };
            let straight = angles.iter().position(|&phi| phi == 0.0);
            (trials, straight)
        }
    };

    let mut trials = trials;
    let retracked = std::cell::Cell::new(0);
    let retrack = |c: &Candidate| {
        retracked.set(retracked.get() + 1);
        try_gamma(&problem, C64::new(c.gamma[0], c.gamma[1]), c.angle, &options.track).result
    };
    let best = choose(
        &mut trials,
        &problem,
        options.length_slack,
        crate::verify::separation_accuracy(start, goal),
        &retrack,
    );
    if let Some(i) = straight_index {
        trials[i].certify(&problem);
    }
    let candidates: Vec<Candidate> = trials.iter().map(|t| t.candidate.clone()).collect();
    let Some(best) = best else {
        return Err(HomotopyError::NoPath { candidates });
    };
    let straight = straight_index.map(|i| trials[i].candidate.clone());
    let chosen = trials[best].candidate.clone();
    let winner = trials.into_iter().nth(best).expect("chosen candidate exists");
    let result = match winner.result {
        Some(r) => r,
        None => retrack(&chosen).expect("a candidate that tracked once tracks again"),
    };
    let (tracked, built) = result.into_built(&problem);
    let BuiltPath {
        path,
        mu_knots,
        speed_factors,
    } = built;
    let (goal_of, stats) = (tracked.goal_of, tracked.stats);
    Ok(HomotopyPlan {
        shared: SharedPlan {
            gamma: chosen.gamma,
            normalisation: norm,
            mu_knots,
            speed_factors,
            sigma_knots: path.knots().to_vec(),
            start: start.to_vec(),
            goal: goal.to_vec(),
            translation: None,
            tracking: if stats.per_root { Tracking::PerRoot } else { Tracking::Joint },
        },
        path,
        goal_of,
        chosen,
        straight,
        candidates,
        straight_crossings,
        stats,
        retracked: retracked.get(),
    })
}

/// How many candidates keep their paths while `auto` tracks in bounded memory.
const KEPT_PATHS: usize = 2;

/// Drops the paths of all but the [`KEPT_PATHS`] candidates with the largest
/// separation at the knots among those within `1 + slack` of the shortest so far. The
/// shortest can only fall as more candidates are tracked, so a candidate outside that
/// window now is never eligible again.
fn keep_likeliest_paths(trials: &mut [Trial], slack: f64) {
    let shortest = trials
        .iter()
        .filter(|t| t.candidate.failure.is_none())
        .map(|t| t.candidate.length)
        .fold(f64::INFINITY, f64::min);
    let mut likeliest: Vec<usize> = (0..trials.len())
        .filter(|&i| trials[i].result.is_some() && trials[i].candidate.length <= (1.0 + slack) * shortest)
        .collect();
    likeliest.sort_by(|&i, &j| trials[j].candidate.knot_separation.total_cmp(&trials[i].candidate.knot_separation));
    likeliest.truncate(KEPT_PATHS);
    for (i, t) in trials.iter_mut().enumerate() {
        if !likeliest.contains(&i) {
            t.drop_path();
        }
    }
}

/// The candidate with the largest certified separation among those whose length is
/// within `1 + slack` of the shortest; `None` if every candidate failed.
///
/// Candidates are certified in decreasing order of their knot separation (an upper
/// bound on the certified one) and the search stops once no remaining upper bound
/// exceeds the best certified separation, so most candidates are never certified.
/// Separations within `tie` of each other are ties (the verifier's accuracy: when every
/// path's closest approach is the same pair of the start formation, their certified
/// separations differ only by its error), and ties go to the candidate certified
/// first. A candidate that fails certification is dropped, and the selection restarts
/// if it was the shortest.
///
/// A candidate whose tracking was dropped to bound memory (joint tracking only) is
/// tracked again by `retrack` before it is certified; a certified candidate that
/// cannot win any more drops its path again.
fn choose(
    trials: &mut [Trial],
    problem: &Problem,
    slack: f64,
    tie: f64,
    retrack: &dyn Fn(&Candidate) -> Option<TrialPath>,
) -> Option<usize> {
    'select: loop {
        let ok: Vec<usize> = (0..trials.len()).filter(|&i| trials[i].candidate.failure.is_none()).collect();
        let shortest = ok.iter().map(|&i| trials[i].candidate.length).fold(f64::INFINITY, f64::min);
        let mut eligible: Vec<usize> = ok
            .into_iter()
            .filter(|&i| trials[i].candidate.length <= (1.0 + slack) * shortest)
            .collect();
        eligible.sort_by(|&i, &j| trials[j].candidate.knot_separation.total_cmp(&trials[i].candidate.knot_separation));
        let mut best: Option<(usize, f64)> = None;
        for i in eligible {
            if best.is_some_and(|(_, s)| trials[i].candidate.knot_separation <= s + tie) {
                break;
            }
            if trials[i].result.is_none() && trials[i].candidate.separation.is_none() {
                trials[i].result = retrack(&trials[i].candidate);
            }
            trials[i].certify(problem);
            let candidate = &trials[i].candidate;
            if candidate.failure.is_some() {
                if candidate.length == shortest {
                    continue 'select;
                }
                continue;
            }
            let separation = candidate.separation.unwrap_or(0.0);
            if best.is_none_or(|(_, s)| separation > s + tie) {
                if let Some((previous, _)) = best {
                    trials[previous].drop_path();
                }
                best = Some((i, separation));
            } else {
                trials[i].drop_path();
            }
        }
        return best.map(|(i, _)| i);
    }
}

/// One O(n²) sweep of the tracker's kernel over fixed data, for benchmarks: every
/// root evaluated against all start points, goal points and other roots. Only with the
/// `bench-hooks` feature (the benchmark crate's): not part of the API.
#[cfg(feature = "bench-hooks")]
pub struct SweepBench {
    ends: kernel::Endpoints,
    roots: kernel::Roots,
    out: Vec<kernel::RootEval>,
}

#[cfg(feature = "bench-hooks")]
impl SweepBench {
    /// A sweep of the roots `roots` against start points `start` and goal points `goal`
    /// (all three of the same length).
    pub fn new(start: &[[f64; 2]], goal: &[[f64; 2]], roots: &[[f64; 2]]) -> Self {
        let complex = |p: &[[f64; 2]]| -> Vec<C64> { p.iter().map(|q| C64::new(q[0], q[1])).collect() };
        let n = roots.len();
        SweepBench {
            ends: kernel::Endpoints::new(&complex(start), &complex(goal)),
            roots: kernel::Roots::from_points(&complex(roots)),
            out: Vec::with_capacity(n),
        }
    }

    /// Runs one sweep; returns a checksum so the work cannot be optimised away.
    pub fn run(&mut self) -> f64 {
        let hom = kernel::Homotopy::at_mu(C64::from_polar(1.0, 0.5), 0.3);
        let all: Vec<usize> = (0..self.roots.len()).collect();
        hom.sweep(&self.ends, &self.roots, self.roots.len(), &all, &mut self.out);
        self.out.iter().map(|e| e.aberth.re).sum()
    }
}

/// The per-root tracker's O(n) pass over fixed data, for benchmarks: one root's
/// evaluation against all start and goal points (a step costs about two). Only with
/// the `bench-hooks` feature (the benchmark crate's): not part of the API.
#[cfg(feature = "bench-hooks")]
pub struct RootPassBench {
    ends: kernel::Endpoints,
    points: Vec<C64>,
    /// The nearest start or goal point of each, as tracking knows it from the last pass.
    hints: Vec<usize>,
}

#[cfg(feature = "bench-hooks")]
impl RootPassBench {
    /// Passes at each of `points` against start points `start` and goal points `goal`
    /// (of the same length).
    pub fn new(start: &[[f64; 2]], goal: &[[f64; 2]], points: &[[f64; 2]]) -> Self {
        let complex = |p: &[[f64; 2]]| -> Vec<C64> { p.iter().map(|q| C64::new(q[0], q[1])).collect() };
        let ends = kernel::Endpoints::new(&complex(start), &complex(goal));
        let points = complex(points);
        let hints = points.iter().map(|&z| kernel::root_pass(&ends, z, 0).nearest).collect();
        RootPassBench { ends, points, hints }
    }

    /// Runs one pass at every point (each against all start and goal points); returns
    /// a checksum so the work cannot be optimised away.
    pub fn run(&self) -> f64 {
        self.points
            .iter()
            .zip(&self.hints)
            .map(|(&z, &hint)| {
                let pass = kernel::root_pass(&self.ends, z, hint);
                pass.sa.re + pass.s3_rest
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn re_tracking_the_winner_gives_the_same_plan() {
        let start = [[0.0, 0.0], [3.0, 0.5], [1.0, 2.0], [-1.0, 2.5], [2.0, -2.0]];
        let goal = [[5.0, 5.0], [7.0, 5.5], [6.0, 7.5], [4.0, 6.0], [8.0, 7.0]];
        let kept = plan(&start, &goal, &HomotopyOptions::default()).expect("plans");
        let lean = HomotopyOptions {
            keep_paths_below: 0,
            ..Default::default()
        };
        let again = plan(&start, &goal, &lean).expect("plans");
        assert_eq!(kept.chosen, again.chosen, "same winner");
        assert_eq!(kept.path, again.path, "same path, bit for bit");
        // Candidates finish in any order in bounded memory; the report lists them in theirs.
        assert_eq!(kept.candidates, again.candidates, "same candidates, in the same order");
    }

    /// With every path dropped, `choose` tracks again exactly the candidates it must
    /// certify and picks the same one as with every path kept.
    #[test]
    fn choose_re_tracks_dropped_paths_it_needs() {
        let start = [[0.0, 0.0], [3.0, 0.5], [1.0, 2.0], [-1.0, 2.5], [2.0, -2.0], [4.0, 1.0]];
        let goal = [[5.0, 5.0], [7.0, 5.5], [6.0, 7.5], [4.0, 6.0], [8.0, 7.0], [5.5, 3.0]];
        let problem = Problem::new(&start, &goal);
        let options = RootTrackingOptions::default();
        let angles: Vec<f64> = (0..8).map(|k| -2.5 + 0.7 * k as f64).collect();
        let track_all = || -> Vec<Trial> {
            angles
                .iter()
                .map(|&phi| try_gamma(&problem, C64::from_polar(1.0, phi), phi, &options))
                .collect()
        };
        let retracks = std::cell::Cell::new(0);
        let retrack = |c: &Candidate| {
            retracks.set(retracks.get() + 1);
            try_gamma(&problem, C64::new(c.gamma[0], c.gamma[1]), c.angle, &options).result
        };
        let never = |_: &Candidate| -> Option<TrialPath> { panic!("every path is kept") };
        let tie = crate::verify::separation_accuracy(&start, &goal);
        let mut kept = track_all();
        let kept_best = choose(&mut kept, &problem, 0.25, tie, &never).expect("a candidate wins");
        let mut lean = track_all();
        for t in &mut lean {
            t.result = None;
        }
        let lean_best = choose(&mut lean, &problem, 0.25, tie, &retrack).expect("a candidate wins");
        assert_eq!(kept_best, lean_best, "same winner");
        let certified = lean.iter().filter(|t| t.candidate.separation.is_some()).count();
        assert_eq!(retracks.get(), certified, "one re-tracking per certified candidate");
        assert!(
            certified >= 1 && certified < angles.len(),
            "some certified, some skipped: {certified}"
        );
        let built = |t: &Trial| t.result.as_ref().and_then(|r| r.built.as_ref()).map(|b| b.path.clone());
        let kept_path = built(&kept[kept_best]).expect("the winner keeps its path");
        let lean_path = built(&lean[lean_best]).expect("the winner's path was tracked again");
        assert_eq!(kept_path, lean_path, "the same path, bit for bit");
        let losers_with_paths = (0..lean.len()).filter(|&i| i != lean_best && built(&lean[i]).is_some()).count();
        assert_eq!(losers_with_paths, 0, "certified losers drop their paths again");
    }

    #[test]
    fn mirror_symmetry_is_detected_exactly() {
        let symmetric = [C64::new(0.5, 0.25), C64::new(0.5, -0.25), C64::new(-0.3, 0.0)];
        assert!(mirror_symmetric(&symmetric), "closed under conjugation");
        let skewed = [C64::new(0.5, 0.25), C64::new(0.5, -0.2), C64::new(-0.3, 0.0)];
        assert!(!mirror_symmetric(&skewed), "not closed under conjugation");
    }

    #[test]
    fn conjugate_gamma_gives_the_mirror_image_path() {
        // Both formations symmetric about the x-axis: γ̄'s path is γ's reflected.
        let start = [[-2.0, 1.0], [-2.0, -1.0], [1.0, 0.0]];
        let goal = [[2.0, 1.5], [2.0, -1.5], [0.5, 0.0]];
        let track = |phi: f64| {
            let options = HomotopyOptions {
                gamma: GammaChoice::Fixed(C64::from_polar(1.0, phi)),
                ..Default::default()
            };
            plan(&start, &goal, &options).expect("plans")
        };
        let (up, down) = (track(0.7), track(-0.7));
        assert!(
            (up.chosen.separation.expect("certified") - down.chosen.separation.expect("certified")).abs() < 1e-9,
            "same separation"
        );
        assert!((up.chosen.length - down.chosen.length).abs() < 1e-9, "same length");
        let n = start.len();
        let mid = up.path.knots().len() / 2;
        let p = up.path.positions()[mid * n];
        // Agent 0's reflection is agent 1 (the mirror of its start).
        let q = down.path.positions()[mid * n + 1];
        assert!(
            (p[0] - q[0]).abs() < 1e-9 && (p[1] + q[1]).abs() < 1e-9,
            "mirror image: {p:?} vs {q:?}"
        );
    }
}
