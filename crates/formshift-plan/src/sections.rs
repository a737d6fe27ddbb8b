//! The homotopy plan's sections: plain data of the file's own, filled in by the pipeline
//! from the planner's output and read by every reader.

use crate::infinite_as_null;
use formshift_motion::data::{DataError, DataRule};
use formshift_motion::lift::{Projection, TravelFrame};
use formshift_motion::route::SpaceRoute;
use serde::{Deserialize, Serialize};

/// Largest number of legs (and so of shared formations) a waypoint chain holds.
pub const MAX_LEGS: usize = 256;

/// Largest number of samples of each leg's root path.
pub const MAX_SAMPLES_PER_LEG: usize = 64;

/// Largest number of points of a route in space (its ends included).
pub const MAX_CORNERS: usize = 802;

/// Translation and scale that map the formations into the unit disc.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Normalisation {
    /// Centre (subtracted first).
    pub center: [f64; 2],
    /// Scale (divided by next).
    pub scale: f64,
}

/// The shared translation of the centroid frame: agent positions are the roots
/// (positions relative to the centroid) plus `from + σ (to - from)`.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GroupTranslation {
    /// Centroid of the start formation.
    pub from: [f64; 2],
    /// Centroid of the goal formation.
    pub to: [f64; 2],
}

/// How the roots were tracked, and so how an agent recomputes its own.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Tracking {
    /// All roots together at shared knots: an agent converges its root by Newton's
    /// method at every μ knot.
    #[default]
    Joint,
    /// Each root on its own, at its own knots: an agent reruns the same tracking of its
    /// own root (the same steps, bit for bit) and samples it at the μ knots.
    PerRoot,
}

/// The outcome of one γ candidate.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Candidate {
    /// γ = e^{iφ}: the angle φ in radians (or arg γ for a fixed γ).
    pub angle: f64,
    /// γ as [re, im].
    pub gamma: [f64; 2],
    /// Certified minimum separation along the path (0 if it failed); `null` when it was
    /// not certified because its separation at the knots could not beat the chosen one,
    /// and for a single agent (no pair).
    pub separation: Option<f64>,
    /// An upper bound on the separation from the distances at the knots (0 if it
    /// failed; ∞ for a single agent, `null` in JSON).
    #[serde(default, with = "infinite_as_null")]
    pub knot_separation: f64,
    /// Sum of all agents' path lengths in the polynomial's frame (∞ if it failed,
    /// `null` in JSON).
    #[serde(with = "infinite_as_null")]
    pub length: f64,
    /// Number of knots of the path.
    pub knots: usize,
    /// Why it failed, if it did.
    pub failure: Option<String>,
}

/// A crossing of the path with the discriminant variety, in real coordinates.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Crossing {
    /// s* as [re, im].
    pub s: [f64; 2],
    /// Where the double root sits.
    pub at: [f64; 2],
    /// Real and in [0, 1]: a collision on the path.
    pub on_path: bool,
    /// ln |s*/(1 - s*)|: locates s* when it is within e^-700 of 0 or 1.
    pub mu: f64,
}

/// The homotopy data of a path bent by γ: the shared data every agent needs, and how γ
/// was chosen.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HomotopySection {
    /// γ as [re, im].
    pub gamma: [f64; 2],
    /// Normalisation used when tracking.
    pub normalisation: Normalisation,
    /// Tracking knots in μ = ln(s/(1-s)); the path's σ knots are 0, one per μ knot, 1.
    pub mu_knots: Vec<f64>,
    /// dμ/dσ at each tracking knot.
    pub speed_factors: Vec<f64>,
    /// The group's translation in the centroid frame (absent: roots are world positions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub translation: Option<GroupTranslation>,
    /// How the roots were tracked: `"per-root"` or `"joint"` (absent: joint, as files
    /// written before per-root tracking).
    #[serde(default)]
    pub tracking: Tracking,
    /// The chosen candidate.
    pub chosen: Candidate,
    /// The straight path (γ = 1), if tried.
    pub straight: Option<Candidate>,
    /// All candidates tried.
    pub candidates: Vec<Candidate>,
    /// Crossing parameters of the straight path, if the exact check ran.
    pub straight_crossings: Option<Vec<Crossing>>,
}

/// One leg of a waypoint chain: what every agent needs besides its two formations.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WaypointLeg {
    /// The leg's normalisation (of both formations together).
    pub normalisation: Normalisation,
    /// The tracked window in μ = ln(s/(1-s)) (the planner's, from all roots).
    pub window: [f64; 2],
}

/// The shared formations of a path through intermediate formations.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WaypointsSection {
    /// K + 1 formations: the start (agent order), K − 1 intermediate ones, the goal set.
    pub formations: Vec<Vec<[f64; 2]>>,
    /// K legs.
    pub legs: Vec<WaypointLeg>,
    /// Samples of each leg's root path.
    pub samples_per_leg: usize,
}

/// The disc about the group's frame that holds every agent throughout the deformation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundingDisc {
    /// The text's Fujiwara radius over the start and goal polynomials in the frame
    /// (`null` for groups too large to expand the polynomials).
    pub fujiwara_radius: Option<f64>,
    /// Certified largest distance of an agent from the frame's origin over the whole
    /// deformation.
    pub tight_radius: f64,
    /// A distance actually attained (a lower bound on the largest).
    pub tight_radius_attained: f64,
    /// With obstacles: the disc that travels and its route.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub route: Option<RouteReport>,
    /// When the group's disc had no route: the compact formation it travels in.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub travel: Option<DiscTravel>,
}

/// The travelling disc's route among the obstacles in the plane.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RouteReport {
    /// The disc that travels: the tight radius plus the agent radius, the clearance
    /// and a small slack for the Hermite cubics on the route's arcs.
    pub disc_radius: f64,
    /// Length of the frame's route.
    pub route_length: f64,
    /// Length of the straight line between the frame's ends.
    pub straight_length: f64,
    /// The route's turning points, its ends included.
    pub waypoints: Vec<[f64; 2]>,
}

/// A compact travel formation in the plane: the group gathers at the start, travels,
/// and spreads into the goal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiscTravel {
    /// Why: the whole deformation's disc found no route.
    pub forced_by: String,
    /// Spacing of the travel formation's hexagonal lattice.
    pub spacing: f64,
    /// Its largest distance from its centre (the travelling disc's tight radius).
    pub radius: f64,
    /// Tight radius of the gathering at the start (about the start's centroid).
    pub start_radius: f64,
    /// Tight radius of the spreading at the goal (about the goal's centroid).
    pub goal_radius: f64,
}

/// The group's bounding sphere in space about the straight line between the start's
/// and the goal's centroids.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundingSphere {
    /// Certified radius about the moving centre (agents' centres; add their radius).
    pub tight_radius: f64,
    /// A distance actually attained (≤ the true largest ≤ `tight_radius`).
    pub tight_radius_attained: f64,
    /// The centre at the start (the start's centroid).
    pub from: [f64; 3],
    /// The centre at the goal (the goal's centroid).
    pub to: [f64; 3],
    /// Among obstacles: a lower bound on the gap between the grown sphere and the
    /// nearest obstacle along the straight way (negative: it may touch it), and that
    /// obstacle's index.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub straight_gap: Option<(f64, usize)>,
}

/// The compact travel formation of a plan in space.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpaceTravel {
    /// Why: the whole group's sphere found no route, or only a long one.
    pub forced_by: String,
    /// The disc's smallest distance between two agents in space.
    pub spacing: f64,
    /// The certified largest distance of an agent from the centre while the disc
    /// travels (the travelling sphere's radius).
    pub radius: f64,
    /// The certified radius of the gathering about the start's centroid.
    pub start_radius: f64,
    /// The certified radius of the spreading about the goal's centroid.
    pub goal_radius: f64,
    /// σ of the travel: the group rests on the disc from `window[0]` to `window[1]`.
    pub window: [f64; 2],
}

impl SpaceTravel {
    /// Checks a record read from a file: finite figures, 0 < window[0] < window[1] < 1.
    pub fn check(&self) -> Result<(), DataError> {
        let [a, b] = self.window;
        if !(a > 0.0 && b > a && b < 1.0) {
            return Err(DataError::new("window", DataRule::Window { a, b, closed: false }));
        }
        if [self.spacing, self.radius, self.start_radius, self.goal_radius]
            .iter()
            .any(|x| !(x.is_finite() && *x >= 0.0))
        {
            return Err(DataError::new("spacing, radius, start_radius, goal_radius", DataRule::Negative));
        }
        Ok(())
    }

    /// The frame the agents' paths are lifted in, about the start's and the goal's
    /// centroids.
    pub fn frame(&self, start: &[[f64; 3]], goal: &[[f64; 3]]) -> TravelFrame {
        TravelFrame {
            window: self.window,
            from: formshift_motion::geometry::centroid(start),
            to: formshift_motion::geometry::centroid(goal),
        }
    }
}

/// What a 3-D homotopy plan adds (the text's Sec. III.E): the map onto the plane and
/// the points in space. The plan's `start`, `goal` and `path` are then the mapped points
/// and their paths in the plane; every agent's path in space is the plane's lifted by
/// the map, so it is never stored.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpatialSection {
    /// The map: rows ℓ, m (the root ℓ + i m) and w (the depth, run linearly).
    pub projection: Projection,
    /// Start positions in space, in agent order.
    pub start: Vec<[f64; 3]>,
    /// Goal set in space.
    pub goal: Vec<[f64; 3]>,
    /// |Δp| ≥ factor × |Δ(ℓ + i m)| for any two positions.
    pub separation_factor: f64,
    /// The smallest distance between two mapped start or goal points.
    #[serde(with = "infinite_as_null")]
    pub mapped_closest: f64,
    /// The plane's certified separation along its path.
    #[serde(with = "infinite_as_null")]
    pub plane_separation: f64,
    /// The 3-D separation it implies (plane separation × factor).
    #[serde(with = "infinite_as_null")]
    pub implied_separation: f64,
    /// The verifier's certified separation of the path in space.
    #[serde(with = "infinite_as_null")]
    pub space_separation: f64,
    /// The group's bounding sphere about its centroids' line.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sphere: Option<BoundingSphere>,
    /// The sphere's route among obstacles, when it is not the straight line: every agent
    /// adds its offset from the line to its own path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub route: Option<SpaceRoute>,
    /// The compact travel formation, when the group's sphere had no route (or a long
    /// one): the plan's points and path in the plane are then about the start's and the
    /// goal's centroids, and `route` is the travelling disc's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub travel: Option<SpaceTravel>,
}

impl SpatialSection {
    /// The frame the paths are lifted in, for a travel plan: about the start's and the
    /// goal's centroids.
    pub fn travel_frame(&self) -> Option<TravelFrame> {
        self.travel.as_ref().map(|t| t.frame(&self.start, &self.goal))
    }
}
