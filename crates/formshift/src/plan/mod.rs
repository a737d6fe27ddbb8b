//! The plan file: what a planner hands to agents, the verifier and exporters (JSON, versioned).

use crate::continuum::{AffineMap, Certificates, MapSpec, QuadraticReport};
use crate::homotopy::{Candidate, CrossingReport, GroupTranslation, Normalisation, SharedChain, SharedPlan, Tracking};
use crate::path::{HermitePath, MAX_COORDINATE};
use crate::timing::TimeLaw;
use crate::verify::Report;
use serde::{Deserialize, Serialize};

/// Value of the `format` field.
pub const PLAN_FORMAT: &str = "formshift-plan";
/// Current plan format version.
pub const PLAN_VERSION: u32 = 1;

/// Homotopy-specific part of a plan: the shared data every agent needs, and how γ was chosen.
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
    pub straight_crossings: Option<Vec<CrossingReport>>,
}

/// What a 3-D homotopy plan adds (Sec. III.E, [`crate::homotopy::spatial`]): the map onto
/// the plane and the points in space. The plan's `start`, `goal` and `path` are then the
/// mapped points and their paths in the plane; every agent's path in space is the plane's
/// lifted by the map ([`HomotopyPlanFile::space_path`]), so it is never stored.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpatialSection {
    /// The map: rows ℓ, m (the root ℓ + i m) and w (the depth, run linearly).
    pub projection: crate::homotopy::spatial::Projection,
    /// Start positions in space, in agent order.
    pub start: Vec<[f64; 3]>,
    /// Goal set in space.
    pub goal: Vec<[f64; 3]>,
    /// |Δp| ≥ factor × |Δ(ℓ + i m)| for any two positions.
    pub separation_factor: f64,
    /// The smallest distance between two mapped start or goal points.
    #[serde(with = "crate::homotopy::infinite_as_null")]
    pub mapped_closest: f64,
    /// The plane's certified separation along its path.
    #[serde(with = "crate::homotopy::infinite_as_null")]
    pub plane_separation: f64,
    /// The 3-D separation it implies (plane separation × factor).
    #[serde(with = "crate::homotopy::infinite_as_null")]
    pub implied_separation: f64,
    /// The verifier's certified separation of the path in space.
    #[serde(with = "crate::homotopy::infinite_as_null")]
    pub space_separation: f64,
    /// The group's bounding sphere about its centroids' line.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sphere: Option<crate::homotopy::spatial::BoundingSphere>,
    /// The sphere's route among obstacles, when it is not the straight line: every agent
    /// adds its offset from the line to its own path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub route: Option<crate::homotopy::space_route::SpaceRoute>,
    /// The compact travel formation, when the group's sphere had no route (or a long
    /// one): the plan's points and path in the plane are then about the start's and the
    /// goal's centroids, and `route` is the travelling disc's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub travel: Option<crate::homotopy::space_travel::SpaceTravel>,
}

impl SpatialSection {
    /// The frame the paths are lifted in, for a travel plan.
    pub fn travel_frame(&self) -> Option<crate::homotopy::spatial::TravelFrame> {
        self.travel.as_ref().map(|t| t.frame(&self.start, &self.goal))
    }
}

/// The parts of a homotopy plan file as a planner fills them in or a reader finds them,
/// unchecked: [`HomotopyPlanFile::try_new`] checks them.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HomotopyPlanParts {
    /// Always [`PLAN_FORMAT`].
    pub format: String,
    /// [`PLAN_VERSION`] when written by this version.
    pub version: u32,
    /// Scenario name.
    pub name: String,
    /// Planner that produced it.
    pub method: String,
    /// 2 (the plane) or 3 (space, with a `spatial` section).
    pub dimension: usize,
    /// Time law with duration.
    pub time_law: TimeLaw,
    /// Agent radius the plan was checked for.
    pub radius: f64,
    /// Start positions in agent order (in 3-D: the mapped points ℓ + i m).
    pub start: Vec<[f64; 2]>,
    /// Goal set (in 3-D: the mapped points).
    pub goal: Vec<[f64; 2]>,
    /// Goal index reached by each agent.
    pub goal_of: Vec<usize>,
    /// Homotopy data of a path bent by γ (method = "homotopy").
    pub homotopy: Option<HomotopySection>,
    /// The shared formations of a path through intermediate formations (instead of
    /// `homotopy`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<SharedChain>,
    /// The map onto the plane and the points in space (3-D plans only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spatial: Option<SpatialSection>,
    /// The group's route among obstacles: every agent adds it to its own path (absent:
    /// the straight line between the frame's ends).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detour: Option<crate::route::Detour>,
    /// The bounding disc about the group's frame (and, with obstacles, its route).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disc: Option<crate::homotopy::obstacles::BoundingDisc>,
    /// Every agent's path in s (in 3-D: in the plane of the map).
    pub path: HermitePath<2>,
    /// The time-optimal law's figures, when `[limits]` were given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timing: Option<crate::timing::optimal::TimingReport>,
    /// The verifier's report at planning time.
    pub summary: Report,
}

/// The parts of a continuum plan file, unchecked: [`ContinuumPlanFile::try_new`]
/// checks them.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ContinuumPlanParts {
    /// Always [`PLAN_FORMAT`].
    pub format: String,
    /// [`PLAN_VERSION`] when written by this version.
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
    pub boxes: Option<crate::continuum::boxes::BoxReport>,
    /// The time-optimal law's figures, when `[limits]` were given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timing: Option<crate::timing::optimal::TimingReport>,
    /// The verifier's report at planning time.
    pub summary: Report,
}

/// A homotopy plan file: a value that exists is consistent (see
/// [`HomotopyPlanFile::try_new`]). Its parts are read through `Deref`; it cannot be
/// changed in place.
#[derive(Clone, Debug, PartialEq)]
pub struct HomotopyPlanFile(HomotopyPlanParts);

/// A continuum plan: the map's coefficients are the whole plan; it holds no per-agent
/// data, so its size does not grow with the group. Each agent applies the map to its
/// own start. A value that exists is consistent (see [`ContinuumPlanFile::try_new`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuumPlanFile(ContinuumPlanParts);

impl std::ops::Deref for HomotopyPlanFile {
    type Target = HomotopyPlanParts;
    fn deref(&self) -> &HomotopyPlanParts {
        &self.0
    }
}

impl std::ops::Deref for ContinuumPlanFile {
    type Target = ContinuumPlanParts;
    fn deref(&self) -> &ContinuumPlanParts {
        &self.0
    }
}

impl Serialize for HomotopyPlanFile {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(serializer)
    }
}

impl Serialize for ContinuumPlanFile {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(serializer)
    }
}

impl ContinuumPlanFile {
    /// A continuum plan file, if its parts are consistent: method "continuum", dimension
    /// 2 or 3, a finite radius ≥ 0, at least one agent, and a map that is valid in its
    /// dimension (see [`AffineMap::from_spec`]); the time law checks itself.
    pub fn try_new(parts: ContinuumPlanParts) -> Result<Self, PlanError> {
        let bad = |key: &str, message: String| PlanError::Inconsistent { key: key.into(), message };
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

    /// The parts, to change and check again with [`ContinuumPlanFile::try_new`].
    pub fn into_parts(self) -> ContinuumPlanParts {
        self.0
    }
}

impl ContinuumPlanParts {
    /// The map in `D` dimensions; an error if the file's dimension differs or the map is malformed.
    pub fn affine_map<const D: usize>(&self) -> Result<AffineMap<D>, PlanError> {
        if self.dimension != D {
            return Err(PlanError::Inconsistent {
                key: "dimension".into(),
                message: format!("is {}, expected {D}", self.dimension),
            });
        }
        AffineMap::from_spec(&self.map).map_err(|message| PlanError::Inconsistent {
            key: "map".into(),
            message,
        })
    }
}

/// A plan file of either method.
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum AnyPlan {
    /// `method = "homotopy"`.
    Homotopy(HomotopyPlanFile),
    /// `method = "continuum"`.
    Continuum(ContinuumPlanFile),
    /// `method = "lines"`.
    Lines(LinesPlanFile),
}

impl AnyPlan {
    /// Parses and checks a plan file of either method.
    pub fn from_json(text: &str) -> Result<AnyPlan, PlanError> {
        let header = Header::of(text)?;
        header.check()?;
        match header.method.as_ref().and_then(|m| m.as_str()) {
            Some("homotopy") => return HomotopyPlanFile::from_checked_header(text).map(AnyPlan::Homotopy),
            Some("lines") => {
                let parts: LinesPlanParts = serde_json::from_str(text).map_err(|e| PlanError::Malformed(e.to_string()))?;
                return LinesPlanFile::try_new(parts).map(AnyPlan::Lines);
            }
            Some("continuum") => {}
            _ => {
                return Err(PlanError::Inconsistent {
                    key: "method".into(),
                    message: format!(
                        "must be \"homotopy\", \"continuum\" or \"lines\", got {}",
                        header.method.as_ref().map_or("nothing".to_string(), |m| m.to_string())
                    ),
                })
            }
        }
        let parts: ContinuumPlanParts = serde_json::from_str(text).map_err(|e| PlanError::Malformed(e.to_string()))?;
        let plan = ContinuumPlanFile::try_new(parts)?;
        Ok(AnyPlan::Continuum(plan))
    }
}

/// A plan's agent radius: finite and ≥ 0.
fn check_radius(radius: f64) -> Result<(), PlanError> {
    if radius.is_finite() && radius >= 0.0 {
        Ok(())
    } else {
        Err(PlanError::Inconsistent {
            key: "radius".into(),
            message: format!("must be a finite number ≥ 0, got {radius}"),
        })
    }
}

/// The fields that say what a plan file is. Read first, on their own, so that the
/// rest is parsed once, straight into its structure (a plan of 1000 agents is tens of
/// megabytes of JSON: a `serde_json::Value` of it costs more than verifying it).
#[derive(Deserialize)]
struct Header {
    format: Option<serde_json::Value>,
    version: Option<serde_json::Value>,
    method: Option<serde_json::Value>,
}

impl Header {
    fn of(text: &str) -> Result<Header, PlanError> {
        serde_json::from_str(text).map_err(|e| PlanError::Malformed(e.to_string()))
    }

    fn check(&self) -> Result<(), PlanError> {
        if self.format.as_ref().and_then(|f| f.as_str()) != Some(PLAN_FORMAT) {
            return Err(PlanError::Malformed(format!("field \"format\" must be \"{PLAN_FORMAT}\"")));
        }
        if let Some(v) = self.version.as_ref().and_then(|v| v.as_u64()) {
            if v != PLAN_VERSION as u64 {
                return Err(PlanError::Version { found: v as u32 });
            }
        }
        Ok(())
    }
}

/// Why a plan file cannot be used.
#[derive(Clone, Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum PlanError {
    /// Not JSON of the plan structure.
    #[error("not a formshift plan: {0}")]
    Malformed(String),
    /// Another version.
    #[error("plan format version {found} is not supported (this program reads version {PLAN_VERSION})")]
    Version {
        /// Version in the file.
        found: u32,
    },
    /// Inconsistent content.
    #[error("{key}: {message}")]
    Inconsistent {
        /// Field.
        key: String,
        /// What is wrong.
        message: String,
    },
}

impl HomotopyPlanFile {
    /// Parses and checks a plan file.
    pub fn from_json(text: &str) -> Result<HomotopyPlanFile, PlanError> {
        Header::of(text)?.check()?;
        HomotopyPlanFile::from_checked_header(text)
    }

    /// [`HomotopyPlanFile::from_json`] once the header has been checked.
    fn from_checked_header(text: &str) -> Result<HomotopyPlanFile, PlanError> {
        let parts: HomotopyPlanParts = serde_json::from_str(text).map_err(|e| PlanError::Malformed(e.to_string()))?;
        HomotopyPlanFile::try_new(parts)
    }

    /// A homotopy plan file, if its parts are consistent: method "homotopy" in 2-D, a
    /// finite radius ≥ 0, finite start and goal points within the coordinates' range, an
    /// assignment that is a permutation, a path of as many agents that starts at the
    /// start points and ends at each agent's goal point, and a homotopy section that
    /// matches the path's knots (the path and the time law check themselves).
    pub fn try_new(parts: HomotopyPlanParts) -> Result<Self, PlanError> {
        parts.check()?;
        Ok(HomotopyPlanFile(parts))
    }

    /// The parts, to change and check again with [`HomotopyPlanFile::try_new`].
    pub fn into_parts(self) -> HomotopyPlanParts {
        self.0
    }
}

impl HomotopyPlanParts {
    /// Checks what the path and the time law do not check themselves: the method, the
    /// point sets, the assignment and the homotopy section against the path.
    fn check(&self) -> Result<(), PlanError> {
        let bad = |key: &str, message: String| PlanError::Inconsistent { key: key.into(), message };
        if self.method != "homotopy" {
            return Err(bad("method", format!("\"{}\" is not a homotopy plan's method", self.method)));
        }
        match (self.dimension, &self.spatial) {
            (2, None) | (3, Some(_)) => {}
            (2 | 3, _) => {
                return Err(bad(
                    "spatial",
                    format!(
                        "a {}-D homotopy plan {}",
                        self.dimension,
                        if self.dimension == 3 {
                            "needs its spatial section"
                        } else {
                            "has no spatial section"
                        }
                    ),
                ))
            }
            (d, _) => return Err(bad("dimension", format!("must be 2 or 3 for a homotopy plan, got {d}"))),
        }
        check_radius(self.radius)?;
        let n = self.start.len();
        if let Some(space) = &self.spatial {
            space.projection.check().map_err(|m| bad("spatial.projection", m))?;
            // A travel plan's plane holds the points about their centroids.
            let frame = space.travel_frame();
            let centres = frame.map_or(([0.0; 3], [0.0; 3]), |f| (f.from, f.to));
            for (key, points, mapped, centre) in [
                ("spatial.start", &space.start, &self.start, centres.0),
                ("spatial.goal", &space.goal, &self.goal, centres.1),
            ] {
                if points.len() != mapped.len() {
                    return Err(bad(key, format!("has {} points for {} mapped ones", points.len(), mapped.len())));
                }
                for (i, p) in points.iter().enumerate() {
                    if p.iter().any(|x| !(x.abs() <= MAX_COORDINATE)) {
                        return Err(bad(
                            &format!("{key}[{i}]"),
                            format!("{p:?} is not a finite number within ±{MAX_COORDINATE:e}"),
                        ));
                    }
                }
                let sent = match frame {
                    Some(_) => crate::homotopy::spatial::mapped_about(&space.projection, points, &centre),
                    None => crate::homotopy::spatial::mapped(&space.projection, points),
                };
                for (i, (p, q)) in sent.iter().zip(mapped.iter()).enumerate() {
                    if p != q {
                        let about = if frame.is_some() { " about its centroid" } else { "" };
                        return Err(bad(
                            &format!("{key}[{i}]"),
                            format!("the map sends it{about} to {p:?}, but the plan's point is {q:?}"),
                        ));
                    }
                }
            }
            if let Some(travel) = &space.travel {
                travel.check().map_err(|m| bad("spatial.travel", m))?;
                let Some(route) = &space.route else {
                    return Err(bad("spatial.route", "a travel plan needs the travelling disc's route".into()));
                };
                let (p, k, last) = (&route.points, &route.knots, route.points.len().saturating_sub(1));
                let rests = last >= 3
                    && k.len() == p.len()
                    && p[0] == p[1]
                    && p[last] == p[last - 1]
                    && k[1] == travel.window[0]
                    && k[last - 1] == travel.window[1];
                if !rests {
                    return Err(bad(
                        "spatial.route",
                        "a travel plan's route must rest at the start's centroid until the travel window and at the goal's after it".into(),
                    ));
                }
            }
            if self.detour.is_some() {
                return Err(bad("detour", "a 3-D homotopy plan has no route in the plane".into()));
            }
            if let Some(route) = &space.route {
                let ends = (crate::homotopy::centroid(&space.start), crate::homotopy::centroid(&space.goal));
                route.check(&ends.0, &ends.1).map_err(|m| bad("spatial.route", m))?;
                if route.points.len() > crate::homotopy::space_route::MAX_CORNERS {
                    return Err(bad(
                        "spatial.route",
                        format!(
                            "has {} corners, at most {}",
                            route.points.len(),
                            crate::homotopy::space_route::MAX_CORNERS
                        ),
                    ));
                }
            }
        }
        if n == 0 {
            return Err(bad("start", "needs at least one agent".into()));
        }
        for (key, points) in [("start", &self.start), ("goal", &self.goal)] {
            if let Some(i) = points.iter().position(|p| p.iter().any(|x| !(x.abs() <= MAX_COORDINATE))) {
                return Err(bad(
                    &format!("{key}[{i}]"),
                    format!("{:?} is not a finite number within ±{MAX_COORDINATE:e}", points[i]),
                ));
            }
        }
        if self.goal.len() != n || self.goal_of.len() != n {
            return Err(bad(
                "goal",
                format!(
                    "{} goal points and {} assignments for {n} agents",
                    self.goal.len(),
                    self.goal_of.len()
                ),
            ));
        }
        let mut taken = vec![false; n];
        for (agent, &g) in self.goal_of.iter().enumerate() {
            if g >= n || std::mem::replace(&mut taken[g], true) {
                return Err(bad(
                    &format!("goal_of[{agent}]"),
                    format!("is {g}: every agent needs its own goal point among the {n}"),
                ));
            }
        }
        let p = &self.path;
        if p.agents() != n {
            return Err(bad("path.agents", format!("is {}, but the plan has {n} agents", p.agents())));
        }
        let last = (p.knots().len() - 1) * n;
        for j in 0..n {
            let (from, to) = (p.positions()[j], p.positions()[last + j]);
            if from != self.start[j] || to != self.goal[self.goal_of[j]] {
                return Err(bad(
                    "path.positions",
                    format!(
                        "agent {j}: the path must start at start[{j}] and end at its goal goal[{}]",
                        self.goal_of[j]
                    ),
                ));
            }
        }
        if let Some(d) = &self.detour {
            d.check().map_err(|m| bad("detour", m))?;
            if d.knots() != p.knots() {
                return Err(bad(
                    "detour.path_knots",
                    "with the route's knots they must give the path's knots".into(),
                ));
            }
        }
        if let Some(c) = &self.waypoints {
            if self.homotopy.is_some() {
                return Err(bad(
                    "waypoints",
                    "a plan has either a homotopy section or waypoints, not both".into(),
                ));
            }
            let k = c.legs.len();
            if k == 0 || k > crate::homotopy::MAX_LEGS || c.formations.len() != k + 1 {
                return Err(bad(
                    "waypoints.formations",
                    format!(
                        "{} formations for {k} legs: needs one more than the legs, 1 to {} legs",
                        c.formations.len(),
                        crate::homotopy::MAX_LEGS
                    ),
                ));
            }
            let own = self.deformation_knots().len();
            if c.samples_per_leg == 0 || c.samples_per_leg > 64 || own != k * c.samples_per_leg + 1 {
                return Err(bad(
                    "waypoints.samples_per_leg",
                    format!(
                        "is {}: 1 to 64, and the path's {own} knots must be legs × samples + 1",
                        c.samples_per_leg
                    ),
                ));
            }
            // A travel formation's chain is relative to the frame, which starts and
            // ends at the route's ends.
            let (from, to) = match &self.detour {
                Some(d) if d.relative => (d.route.from(), d.route.to()),
                _ => ([0.0; 2], [0.0; 2]),
            };
            let scale = crate::geometry::diameter(&self.start)
                .max(crate::geometry::diameter(&self.goal))
                .max(1.0);
            let same = |f: &[[f64; 2]], world: &[[f64; 2]], c: [f64; 2]| {
                f.len() == world.len()
                    && f.iter().zip(world).all(|(p, q)| {
                        let e = (p[0] + c[0] - q[0]).hypot(p[1] + c[1] - q[1]);
                        if c == [0.0; 2] {
                            e == 0.0
                        } else {
                            e <= 1e-9 * (scale + c[0].hypot(c[1]))
                        }
                    })
            };
            if !(same(&c.formations[0], &self.start, from) && same(&c.formations[k], &self.goal, to)) {
                return Err(bad(
                    "waypoints.formations",
                    "must begin with the start formation and end with the goal set".into(),
                ));
            }
            for (i, f) in c.formations.iter().enumerate() {
                if f.len() != n || f.iter().any(|p| p.iter().any(|x| !(x.abs() <= MAX_COORDINATE))) {
                    return Err(bad(
                        &format!("waypoints.formations[{i}]"),
                        format!("needs {n} points of finite coordinates within ±{MAX_COORDINATE:e}"),
                    ));
                }
            }
            for (i, leg) in c.legs.iter().enumerate() {
                let finite = leg.window.iter().all(|x| x.is_finite()) && leg.window[1] > leg.window[0];
                let norm = leg.normalisation;
                if !(finite && norm.scale > 0.0 && norm.scale.is_finite()) || norm.center.iter().any(|x| !x.is_finite()) {
                    return Err(bad(
                        &format!("waypoints.legs[{i}]"),
                        "needs a finite increasing window and a finite positive scale".into(),
                    ));
                }
            }
        }
        if let Some(h) = &self.homotopy {
            let k = h.mu_knots.len();
            if h.speed_factors.len() != k {
                return Err(bad(
                    "homotopy.speed_factors",
                    format!("has {} entries; needs one per μ knot ({k})", h.speed_factors.len()),
                ));
            }
            let own = self.deformation_knots().len();
            if k < 1 || (own != k + 2 && own != 2) {
                return Err(bad(
                    "homotopy.mu_knots",
                    format!("has {k} knots; the path's {own} σ knots are 0, one per μ knot, 1"),
                ));
            }
            let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
            if !finite(&h.mu_knots) || h.mu_knots.windows(2).any(|w| !(w[1] > w[0])) {
                return Err(bad("homotopy.mu_knots", "must be finite and increase strictly".into()));
            }
            if !finite(&h.speed_factors) || h.speed_factors.iter().any(|&x| !(x >= 0.0)) {
                return Err(bad("homotopy.speed_factors", "must be finite numbers ≥ 0".into()));
            }
            let g = h.gamma;
            if !(finite(&g) && g[0].hypot(g[1]) > 0.0) {
                return Err(bad(
                    "homotopy.gamma",
                    format!("must be two finite numbers, not both zero; got {g:?}"),
                ));
            }
            let norm = h.normalisation;
            if !(finite(&norm.center) && norm.scale.is_finite() && norm.scale > 0.0) {
                return Err(bad(
                    "homotopy.normalisation",
                    "needs a finite centre and a positive finite scale".into(),
                ));
            }
            if let Some(t) = h.translation {
                if !(finite(&t.from) && finite(&t.to)) {
                    return Err(bad("homotopy.translation", "must be finite".into()));
                }
            }
        }
        Ok(())
    }

    /// Every agent's path in space for a 3-D plan: the plane's path lifted by the map
    /// (`None` for a plan in the plane).
    pub fn space_path(&self) -> Option<HermitePath<3>> {
        let space = self.spatial.as_ref()?;
        crate::homotopy::spatial::lift_path(
            &space.projection,
            &self.path,
            &space.start,
            &space.goal,
            &self.goal_of,
            space.route.as_ref(),
            space.travel_frame().as_ref(),
        )
    }

    /// The knots of the deformation: the path's, without those a detour added.
    pub fn deformation_knots(&self) -> &[f64] {
        self.detour.as_ref().map_or(self.path.knots(), |d| &d.path_knots)
    }

    /// The data an agent needs (homotopy plans).
    pub fn shared(&self) -> Option<SharedPlan> {
        self.homotopy.as_ref().map(|h| SharedPlan {
            gamma: h.gamma,
            normalisation: h.normalisation,
            mu_knots: h.mu_knots.clone(),
            speed_factors: h.speed_factors.clone(),
            sigma_knots: self.deformation_knots().to_vec(),
            start: self.start.clone(),
            goal: self.goal.clone(),
            translation: h.translation,
            tracking: h.tracking,
        })
    }
}

mod lines;
mod motion;
pub use lines::{LinesPlanFile, LinesPlanParts, LinesSection};

pub use motion::{AgentMotion, AgentSpec, PlanMotion, UseError};
