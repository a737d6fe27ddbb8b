//! The continuum plan file: the map's coefficients are the whole plan; it holds no
//! per-agent data, so its size does not grow with the group.

use crate::{bad, bad_data, check_numbers, check_radius, PlanError, Summary};
use formshift_motion::affine::{AffineMap, MapSpec};
use formshift_motion::timing::optimal::TimingReport;
use formshift_motion::timing::TimeLaw;
use serde::{Deserialize, Serialize};

/// A value attained at a time.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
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
#[serde(deny_unknown_fields)]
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
#[serde(deny_unknown_fields)]
pub struct Certificates {
    /// min over t of det Q(t) (> 0: the map stays one-to-one).
    pub det_min: Attained,
    /// min over t of σ_min(Q(t)): a certified lower bound.
    pub sigma_min: Attained,
    /// Smallest distance between two agents at the start (D_min).
    pub start_min_distance: Option<f64>,
    /// The exact smallest distance between any two agents over the motion.
    pub min_distance: Option<ClosestApproach>,
    /// Largest agent radius admitted by the σ_min bound: D_min · min σ_min / 2.
    pub radius_bound: Option<f64>,
    /// Largest agent radius admitted, exactly: min distance / 2.
    pub radius_exact: Option<f64>,
    /// Number of agents on the formation's convex hull.
    pub hull_vertices: usize,
    /// Pairs whose closest approach was computed exactly.
    pub candidate_pairs: usize,
}

/// The quadratic family's window of admissible final times, computed exactly.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct QuadraticReport {
    /// Solution family (1 or 2).
    pub family: u8,
    /// The text's γ.
    pub accel_bound: f64,
    /// The t² coefficient of every entry of Q: γ/(4√2).
    pub coefficient: f64,
    /// The final time T used.
    pub duration: f64,
    /// Open intervals of T for which det Q(t) > 0 on [0, T] (`null`: the last is unbounded).
    pub admissible: Vec<(f64, Option<f64>)>,
    /// The largest admissible T of the interval starting at 0 (`null`: unbounded).
    pub largest_duration: Option<f64>,
    /// Real roots of det Q(t) in [0, T], counted exactly.
    pub det_roots: usize,
    /// The acceleration every agent has, at its maximum over the formation.
    pub max_accel: f64,
}

/// One pose of the group's box among obstacles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseReport {
    /// Group parameter s at the pose.
    pub s: f64,
    /// Centre.
    pub center: Vec<f64>,
    /// In 2-D the angle of the box's first axis, in degrees; in 3-D the rotation angle
    /// from the world axes, in degrees.
    pub angle_deg: f64,
    /// Sides of the group's box (agent centres).
    pub sides: Vec<f64>,
    /// Its area (2-D) or volume (3-D).
    pub measure: f64,
}

/// Settings of the probabilistic roadmap.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadmapSettings {
    /// Collision-free poses sampled per round.
    pub samples: usize,
    /// Seed of the sampler.
    pub seed: u64,
    /// Each pose is joined to this many nearest poses.
    pub neighbours: usize,
}

/// What the roadmap did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadmapReport {
    /// Its settings.
    pub options: RoadmapSettings,
    /// Collision-free poses in the roadmap (start and goal included).
    pub poses: usize,
    /// Legs checked for the swept box.
    pub legs_checked: usize,
    /// Legs found blocked.
    pub legs_blocked: usize,
    /// Poses on the route before shortcuts.
    pub route_poses: usize,
}

/// How the chain of box poses was found and what it keeps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxReport {
    /// "direct", "placed" or "roadmap".
    pub source: String,
    /// The reference box's sides.
    pub reference_sides: Vec<f64>,
    /// The poses, start and goal included.
    pub poses: Vec<PoseReport>,
    /// Certified lower bound on the gap between the swept box and every obstacle,
    /// beyond the agents' radius (`null`: no obstacle comes near the swept box).
    pub box_clearance: Option<f64>,
    /// Roadmap figures, when one was built.
    pub roadmap: Option<RoadmapReport>,
    /// The smallest side the group's box can take while every pair keeps 2 × radius.
    pub smallest_width: f64,
}

/// The parts of a continuum plan file, unchecked: [`ContinuumPlanFile::try_new`]
/// checks them.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ContinuumPlanParts {
    /// Always [`crate::PLAN_FORMAT`].
    pub format: String,
    /// [`crate::PLAN_VERSION`] when written by this version.
    pub version: u32,
    /// Scenario name.
    pub name: String,
    /// Always "continuum".
    pub method: String,
    /// 2 or 3.
    pub dimension: usize,
    /// Time law with duration.
    pub time_law: TimeLaw,
    /// Agent radius the plan was checked for.
    pub radius: f64,
    /// Number of agents it was planned and verified for (any formation can use the map).
    pub agents: usize,
    /// x(s) = Q(s) X + b(s).
    pub map: MapSpec,
    /// Q_T.
    pub final_matrix: Vec<Vec<f64>>,
    /// b_T.
    pub final_translation: Vec<f64>,
    /// Least-squares residual when the goal was given as positions.
    pub fit_residual: Option<f64>,
    /// The planner's certificates.
    pub certificates: Certificates,
    /// The quadratic family's exact window of final times, when used.
    pub quadratic: Option<QuadraticReport>,
    /// Among obstacles: how the chain of box poses was found, and its poses.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boxes: Option<BoxReport>,
    /// The time-optimal law's figures, when `[limits]` were given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timing: Option<TimingReport>,
    /// The verifier's report at planning time.
    pub summary: Summary,
}

/// A continuum plan: each agent applies the map to its own start. A value that exists
/// is consistent (see [`ContinuumPlanFile::try_new`]); its parts are read through
/// `Deref`.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuumPlanFile(ContinuumPlanParts);

plan_file!(ContinuumPlanFile, ContinuumPlanParts);

impl ContinuumPlanFile {
    /// A continuum plan file, if its parts are consistent: method "continuum", dimension
    /// 2 or 3, a finite radius ≥ 0, at least one agent, and a map that is valid in its
    /// dimension (see [`AffineMap::from_spec`]); the time law checks itself.
    pub fn try_new(parts: ContinuumPlanParts) -> Result<Self, PlanError> {
        check_numbers(&parts)?;
        if parts.method != "continuum" {
            return Err(bad("method", format!("\"{}\" is not a continuum plan's method", parts.method)));
        }
        check_radius(parts.radius)?;
        if parts.agents == 0 {
            return Err(bad("agents", "must be at least 1".into()));
        }
        let plan = ContinuumPlanFile(parts);
        match plan.dimension {
            2 => plan.affine_map::<2>().map(|_| ()),
            3 => plan.affine_map::<3>().map(|_| ()),
            d => Err(bad("dimension", format!("must be 2 or 3, got {d}"))),
        }?;
        Ok(plan)
    }
}

impl ContinuumPlanParts {
    /// The map in `D` dimensions; an error if the file's dimension differs or the map is malformed.
    pub fn affine_map<const D: usize>(&self) -> Result<AffineMap<D>, PlanError> {
        if self.dimension != D {
            return Err(bad("dimension", format!("is {}, expected {D}", self.dimension)));
        }
        AffineMap::from_spec(&self.map).map_err(bad_data("map"))
    }
}
