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
mod candidates;
mod chain;
pub mod choice;
mod discriminant;
mod joint;
mod kernel;
pub mod obstacles;
mod per_root;
mod potential;
mod problem;
mod reparam;
pub mod space_route;
pub mod space_travel;
pub mod spatial;
mod tracked;

pub use agent::{agent_path, AgentError, AgentPath, GroupTranslation, SharedPlan, Tracking};
pub use chain::{chain_agent_path, plan_chain, plan_chain_through, ChainLeg, ChainPlan, SharedChain, MAX_LEGS, SAMPLES_PER_LEG};
pub use discriminant::{Crossing, EXACT_CHECK_MAX_AGENTS};
pub use potential::{
    coefficients, flow, log_delta0_for, log_discriminant, plan_potential, Flow, FlowFailure, FlowParameters, FlowState, Measure,
    PotentialChain, PotentialReport, PotentialSettings, Repulsion, COEFFICIENT_CURVES_MAX_AGENTS, POTENTIAL_MAX_AGENTS,
};
pub use problem::{s_of_mu, RootTrackingOptions, TrackFailure};
pub use tracked::TrackStats;

use crate::path::HermitePath;
use candidates::{choose, try_gamma, BuiltPath, Problem, Trial};
use num_complex::Complex64 as C64;
use serde::{Deserialize, Serialize};

/// `Auto` runs the exact check (of every candidate) only up to this many agents;
/// beyond, each candidate's tracking certificates and the verifier stand alone.
pub const EXACT_CHECK_AUTO_MAX_AGENTS: usize = 32;

/// How the message of a γ candidate that stopped early begins
/// ([`CandidateFailure::Outpaced`]).
const OUTPACED: &str = "outpaced";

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

/// The family of paths in polynomial space.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum PathFamily {
    /// One homotopy from the start to the goal polynomial, bent by γ (the text's).
    #[default]
    Gamma,
    /// A chain of straight homotopies through the straight-line plan's formations
    /// ([`plan_chain`]); `legs` overrides the automatic number of legs.
    Waypoints {
        /// The number of legs, if not automatic.
        legs: Option<usize>,
    },
    /// The potential-field path (Sec. III.B.5, [`plan_potential`]), as a chain through
    /// the flow's formations.
    Potential(PotentialSettings),
    /// Every family, the best taken: here the larger certified separation, then the
    /// shorter path ([`crate::pipeline`] chooses by the scenario's radius and limits).
    Auto,
}

/// Options of the homotopy planner.
#[derive(Clone, Debug)]
pub struct HomotopyOptions {
    /// The family of paths.
    pub path: PathFamily,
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
    /// A γ candidate tracked per root stops early, and fails as outpaced, once one of
    /// its agents' paths is certainly longer than this (world units): `path = "auto"`
    /// sets it where so long a path cannot beat the waypoint plan
    /// ([`crate::pipeline`]). In the centroid frame the root's own path is compared
    /// with this plus the centroid's move (the agent's path is at least the root's
    /// less that move). `None`: every candidate is tracked to the end.
    pub outpace_length: Option<f64>,
}

impl Default for HomotopyOptions {
    fn default() -> Self {
        HomotopyOptions {
            path: PathFamily::Gamma,
            gamma: GammaChoice::Auto,
            frame: Frame::Centroid,
            track: RootTrackingOptions::default(),
            candidates: 12,
            length_slack: 0.25,
            exact_check_max_agents: EXACT_CHECK_MAX_AGENTS,
            keep_paths_below: KEEP_PATHS_BELOW,
            outpace_length: None,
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

/// The path families `path = "auto"` compares, in the order of the choice and the
/// summary (a tie keeps the earlier): one homotopy bent by γ, a chain through waypoint
/// formations, the potential flow.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FamilyName {
    /// `path = "gamma"`.
    Gamma,
    /// `path = "waypoints"`.
    Waypoints,
    /// `path = "potential"`.
    Potential,
}

impl std::fmt::Display for FamilyName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // `{:<10}` and the like pad the name.
        f.pad(match self {
            FamilyName::Gamma => "gamma",
            FamilyName::Waypoints => "waypoints",
            FamilyName::Potential => "potential",
        })
    }
}

/// Why a γ candidate failed.
#[derive(Clone, Debug, PartialEq)]
pub enum CandidateFailure {
    /// It stopped early: an agent's root path was already too long for the candidate to
    /// win ([`HomotopyOptions::outpace_length`]).
    Outpaced {
        /// The agent.
        agent: usize,
        /// Its root path's length so far (world units).
        length: f64,
        /// Where tracking stopped.
        s: f64,
    },
    /// Two roots met, the tracker gave up, or the certificate is zero: the reason.
    Failed(String),
}

impl CandidateFailure {
    /// Whether the candidate stopped early as too long to win (not a collision).
    pub fn is_outpaced(&self) -> bool {
        matches!(self, CandidateFailure::Outpaced { .. })
    }
}

impl std::fmt::Display for CandidateFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CandidateFailure::Outpaced { agent, length, s } => write!(
                f,
                "{OUTPACED}: agent {agent}'s root path is already {length:.4} long at s = {s:.6}, too long to win (tracking stopped)"
            ),
            CandidateFailure::Failed(reason) => f.write_str(reason),
        }
    }
}

/// The outcome of one γ candidate.
#[derive(Clone, Debug, PartialEq)]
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
    /// at the knots while tracking (0 if it failed; ∞ for a single agent).
    pub knot_separation: f64,
    /// Sum of all agents' path lengths in the polynomial's frame (∞ if it failed).
    pub length: f64,
    /// Number of knots of the path.
    pub knots: usize,
    /// Why it failed, if it did.
    pub failure: Option<CandidateFailure>,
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
    /// The shared formations of a path through intermediate formations
    /// ([`PathFamily::Waypoints`], [`PathFamily::Potential`]); then `shared` only
    /// names the start and goal.
    pub chain: Option<SharedChain>,
    /// The potential flow's figures ([`PathFamily::Potential`]).
    pub potential: Option<PotentialReport>,
    /// The group's route among obstacles, when it is not the straight line
    /// ([`obstacles::route_around`]); `path` follows it.
    pub detour: Option<crate::route::Detour>,
    /// The bounding disc about the group's frame (and, with obstacles, its route).
    pub disc: Option<obstacles::BoundingDisc>,
}

/// Why no plan came out.
#[derive(Clone, Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HomotopyError {
    /// The group's bounding disc has no route among the obstacles.
    #[error(transparent)]
    Obstacles(#[from] crate::route::NoGroupRoute),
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
    /// A chain of homotopies through intermediate formations failed.
    #[error("the path through intermediate formations failed: {0}")]
    Chain(String),
    /// The potential-field path failed (a local minimum, a stall, or a leg of its chain).
    #[error("the potential-field path failed: {0}")]
    Potential(String),
    /// The map of a 3-D group onto the plane is unusable ([`spatial`]).
    #[error("the map onto the plane: {0}")]
    Projection(String),
    /// The map onto the plane asked for breaks a rule of maps (not finite, or not
    /// invertible reliably).
    #[error("the map onto the plane: {0}")]
    BadProjection(crate::data::DataError),
    /// A start or goal point is not finite or beyond [`crate::geometry::MAX_PLAN_COORDINATE`].
    #[error(
        "{formation} point {index} is {point:?}: coordinates must be finite and within ±{:e}",
        crate::geometry::MAX_PLAN_COORDINATE
    )]
    OutOfRange {
        /// "start" or "goal".
        formation: &'static str,
        /// The point's index.
        index: usize,
        /// The point.
        point: [f64; 2],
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
        .map(|c| match &c.failure {
            Some(f) => format!("φ = {:.3}: {f}", c.angle),
            None => format!("φ = {:.3}: ok", c.angle),
        })
        .collect::<Vec<_>>()
        .join("; ")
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
    for (formation, points) in [("start", start), ("goal", goal)] {
        if let Some(index) = crate::geometry::first_out_of_plan_range(points) {
            return Err(HomotopyError::OutOfRange {
                formation,
                index,
                point: points[index],
            });
        }
    }
    match options.path {
        PathFamily::Waypoints { legs } => return chain_into_plan(start, goal, plan_chain(start, goal, legs)?, None),
        PathFamily::Potential(settings) => {
            let p = plan_potential(start, goal, &settings, options.frame)?;
            return chain_into_plan(start, goal, p.chain, Some(p.report));
        }
        PathFamily::Auto => {
            let gamma = plan(
                start,
                goal,
                &HomotopyOptions {
                    path: PathFamily::Gamma,
                    ..options.clone()
                },
            );
            let chain = plan_chain(start, goal, None).and_then(|c| chain_into_plan(start, goal, c, None));
            let potential = (start.len() <= POTENTIAL_MAX_AGENTS).then(|| {
                plan_potential(start, goal, &PotentialSettings::default(), options.frame)
                    .and_then(|p| chain_into_plan(start, goal, p.chain, Some(p.report)))
            });
            let key = |p: &HomotopyPlan| (p.chosen.separation.unwrap_or(0.0), -p.chosen.length);
            let mut best = gamma;
            for other in [Some(chain), potential].into_iter().flatten() {
                best = match (best, other) {
                    (Ok(b), Ok(o)) => Ok(if key(&o) > key(&b) { o } else { b }),
                    (Ok(b), Err(_)) => Ok(b),
                    (Err(_), Ok(o)) => Ok(o),
                    (Err(e), Err(_)) => Err(e),
                };
            }
            return best;
        }
        PathFamily::Gamma => {}
    }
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
    let centroid_move = (translation.to[0] - translation.from[0]).hypot(translation.to[1] - translation.from[1]);
    let local_options = HomotopyOptions {
        outpace_length: options.outpace_length.map(|l| l + centroid_move),
        ..options.clone()
    };
    let mut planned = plan_in_frame(&local_start, &local_goal, &local_options)?;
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

/// A plan through intermediate formations (a chain), certified as one candidate.
pub(crate) fn chain_into_plan(
    start: &[[f64; 2]],
    goal: &[[f64; 2]],
    chain: ChainPlan,
    potential: Option<PotentialReport>,
) -> Result<HomotopyPlan, HomotopyError> {
    let separation = crate::verify::path_separation(&chain.path).map_or(f64::INFINITY, |s| s.min);
    if !(separation > 0.0) {
        return Err(HomotopyError::Chain("the certified separation is zero".into()));
    }
    let chosen = Candidate {
        angle: 0.0,
        gamma: [1.0, 0.0],
        separation: Some(separation),
        knot_separation: separation,
        length: chain.path.total_arc_length(),
        knots: chain.path.knots().len(),
        failure: None,
    };
    let stats = TrackStats {
        per_root: true,
        root_evaluations: chain.passes,
        ..TrackStats::default()
    };
    Ok(HomotopyPlan {
        shared: SharedPlan {
            gamma: [1.0, 0.0],
            normalisation: Normalisation::of(start.iter().chain(goal).copied()),
            mu_knots: Vec::new(),
            speed_factors: Vec::new(),
            sigma_knots: chain.path.knots().to_vec(),
            start: start.to_vec(),
            goal: goal.to_vec(),
            translation: None,
            tracking: Tracking::PerRoot,
        },
        path: chain.path,
        goal_of: chain.goal_of,
        candidates: vec![chosen.clone()],
        chosen,
        straight: None,
        straight_crossings: None,
        stats,
        retracked: 0,
        chain: Some(chain.shared),
        potential,
        detour: None,
        disc: None,
    })
}

/// A one-agent path at rest, to stand in while a plan's path is rebuilt.
fn placeholder_path() -> HermitePath<2> {
    HermitePath::try_new(vec![0.0, 1.0], 1, vec![[0.0; 2]; 2], vec![[0.0; 2]; 2]).expect("a path at rest at the origin")
}

pub use crate::geometry::centroid;

/// [`plan`] with the polynomial's roots at the given points (no translation split).
fn plan_in_frame(start: &[[f64; 2]], goal: &[[f64; 2]], options: &HomotopyOptions) -> Result<HomotopyPlan, HomotopyError> {
    let problem = Problem::new(start, goal);
    let norm = problem.norm;
    let track = RootTrackingOptions {
        longest_root: options.outpace_length.map(|l| l / norm.scale),
        ..options.track.clone()
    };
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

    // One γ: refused if the exact check finds a crossing on its path, else tracked.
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
        Ok(try_gamma(&problem, gamma, gamma.arg(), &track))
    };

    let (mut trials, straight_index) = match options.gamma {
        GammaChoice::Straight => (vec![single(C64::new(1.0, 0.0))?], Some(0)),
        GammaChoice::Fixed(g) => (vec![single(g)?], None),
        GammaChoice::Auto => candidates::sweep_circle(&problem, options, &single),
    };

    let retracked = std::cell::Cell::new(0);
    let retrack = |c: &Candidate| {
        retracked.set(retracked.get() + 1);
        try_gamma(&problem, C64::new(c.gamma[0], c.gamma[1]), c.angle, &track).result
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
    // Tracked per root, a candidate's length is that of its roots' own cubic pieces
    // (the search builds no path in σ); the chosen one reports its path's own.
    let (mut chosen, mut candidates) = (chosen, candidates);
    if tracked.length.is_some() {
        chosen.length = path.total_arc_length();
        for c in candidates.iter_mut().filter(|c| c.angle == chosen.angle) {
            c.length = chosen.length;
        }
    }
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
        chain: None,
        potential: None,
        detour: None,
        disc: None,
    })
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
