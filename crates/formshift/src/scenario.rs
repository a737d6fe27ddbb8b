//! Scenario files (TOML or JSON, same structure): parsing and validation.
//!
//! ```toml
//! name = "square to line"
//! method = "homotopy"
//! duration = 10.0
//! [time_law]            # optional; default "smooth"
//! kind = "power"        # "smooth" | "linear" | "power"
//! exponent = 3
//! [agents]
//! radius = 0.0          # optional
//! start = [[-10.0, -10.0], [10.0, -10.0], [-10.0, 10.0], [10.0, 10.0]]
//! goal  = [[-11.25, -19.49], [-3.75, -6.5], [3.75, 6.5], [11.25, 19.49]]
//! [homotopy]
//! gamma = "auto"        # "auto" | "straight" | [re, im]
//! frame = "centroid"    # optional: "centroid" (deform about the moving centroid) | "fixed"
//! ```
//! Every error names the file, the key and (where there is one) the agent index.

use crate::continuum::{GoalSpec, MapChoice};
use crate::geometry::{closest_pair, diameter, Obstacle, ObstacleError};
use crate::homotopy::spatial::{Projection, ProjectionChoice};
use crate::homotopy::{Frame, GammaChoice, PathFamily};
use crate::lines::Assignment;
use crate::timing::{LawShape, TimeLaw, TimeLawError, MAX_DURATION, MIN_DURATION};
use num_complex::Complex64 as C64;
use serde::Deserialize;

pub use crate::geometry::MAX_PLAN_COORDINATE;

/// Start or goal points closer than this fraction of the formation's diameter are duplicates.
pub const DUPLICATE_TOLERANCE: f64 = 1e-9;

/// A bad scenario: where and what.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{file}: {key}{}: {message}", agent.map(|a| format!("[{a}]")).unwrap_or_default())]
pub struct ScenarioError {
    /// The file name as given.
    pub file: String,
    /// Dotted key, e.g. `agents.start`.
    pub key: String,
    /// Agent index within the key's list, if the problem is one agent's.
    pub agent: Option<usize>,
    /// What is wrong and what to change.
    pub message: String,
}

/// The planning method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Method {
    /// Polynomial homotopy (Chapter III).
    Homotopy,
    /// Homogeneous deformation x = Q(t) X + b(t) (Chapter IV).
    Continuum,
    /// Straight lines with an optimal assignment ([`crate::lines`]).
    Lines,
}

/// Methods accepted in `method`.
pub const METHODS: &[&str] = &["homotopy", "continuum", "lines"];

/// Homotopy planner settings from the scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct HomotopySettings {
    /// The family of paths (`homotopy.path`, `homotopy.legs`).
    pub path: PathFamily,
    /// How γ is chosen.
    pub gamma: GammaChoice,
    /// Frame of the polynomial (`homotopy.frame`).
    pub frame: Frame,
    /// Number of angles tried by `gamma = "auto"`.
    pub candidates: usize,
}

impl HomotopySettings {
    /// The planner's options for these settings (the rest at their defaults).
    pub fn options(&self) -> crate::homotopy::HomotopyOptions {
        crate::homotopy::HomotopyOptions {
            path: self.path,
            gamma: self.gamma,
            frame: self.frame,
            candidates: self.candidates,
            ..Default::default()
        }
    }
}

/// A validated scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct HomotopyScenario {
    /// Display name.
    pub name: String,
    /// Time law with the duration.
    pub time_law: TimeLaw,
    /// Agent radius (0 for points).
    pub radius: f64,
    /// Start positions, in agent order.
    pub start: Vec<[f64; 2]>,
    /// Goal positions (a set: any agent may take any goal point).
    pub goal: Vec<[f64; 2]>,
    /// Homotopy settings.
    pub homotopy: HomotopySettings,
    /// Speed and acceleration limits: the time law is then the time-optimal one.
    pub limits: Option<LimitSettings>,
    /// Stationary obstacles, in the scenario's dimension, clear of every start and goal
    /// agent by more than radius + clearance (`[[obstacles]]`).
    pub obstacles: Vec<Obstacle>,
    /// The gap every agent keeps from every obstacle beyond its radius
    /// (`planning.clearance`, default 0).
    pub clearance: f64,
}

/// A validated homotopy scenario in space (Sec. III.E): the points are mapped onto the
/// plane and planned there ([`crate::homotopy::spatial`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SpatialHomotopyScenario {
    /// Display name.
    pub name: String,
    /// Time law with the duration.
    pub time_law: TimeLaw,
    /// Agent radius (0 for points).
    pub radius: f64,
    /// Start positions, in agent order.
    pub start: Vec<[f64; 3]>,
    /// Goal positions (a set).
    pub goal: Vec<[f64; 3]>,
    /// Homotopy settings, applied in the plane.
    pub homotopy: HomotopySettings,
    /// The map onto the plane (`homotopy.projection`).
    pub projection: ProjectionChoice,
    /// Speed and acceleration limits: the time law is then the time-optimal one.
    pub limits: Option<LimitSettings>,
    /// Stationary obstacles in space, clear of every start and goal agent by more than
    /// radius + clearance (`[[obstacles]]`).
    pub obstacles: Vec<Obstacle>,
    /// The gap every agent keeps from every obstacle beyond its radius.
    pub clearance: f64,
}

impl SpatialHomotopyScenario {
    /// The scenario of the mapped points in the plane (`start`, `goal`), run by `law`,
    /// without the obstacles (they are in space).
    pub fn in_plane(&self, start: Vec<[f64; 2]>, goal: Vec<[f64; 2]>, law: TimeLaw) -> HomotopyScenario {
        HomotopyScenario {
            name: self.name.clone(),
            time_law: law,
            radius: self.radius,
            start,
            goal,
            homotopy: self.homotopy.clone(),
            limits: self.limits,
            obstacles: Vec::new(),
            clearance: self.clearance,
        }
    }
}

/// `[limits]`: the time law becomes the fastest one within them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitSettings {
    /// The limits (a missing one is `f64::INFINITY`).
    pub limits: crate::timing::optimal::Limits,
    /// The duration to meet, if one was given (it must not be below the minimum).
    pub duration: Option<f64>,
}

/// A validated scenario of either method.
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum AnyScenario {
    /// `method = "homotopy"`.
    HomotopyPlanar(HomotopyScenario),
    /// `method = "homotopy"` with points in space.
    HomotopySpatial(SpatialHomotopyScenario),
    /// `method = "continuum"`.
    Continuum(ContinuumScenario),
    /// `method = "lines"`.
    Lines(LinesScenario),
}

/// A validated straight-line scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct LinesScenario {
    /// Display name.
    pub name: String,
    /// Time law with the duration.
    pub time_law: TimeLaw,
    /// Agent radius (0 for points).
    pub radius: f64,
    /// Start and goal formations, in 2-D or 3-D.
    pub formations: Formations,
    /// How goals are assigned (`lines.assignment`).
    pub assignment: Assignment,
    /// Speed and acceleration limits: the time law is then the time-optimal one.
    pub limits: Option<LimitSettings>,
    /// Stationary obstacles, in the scenario's dimension, clear of every start and goal
    /// agent by more than radius + clearance (`[[obstacles]]`).
    pub obstacles: Vec<Obstacle>,
    /// The gap every agent keeps from every obstacle beyond its radius
    /// (`planning.clearance`, default 0).
    pub clearance: f64,
}

/// Start formation and goal set, in their dimension.
#[derive(Clone, Debug, PartialEq)]
pub enum Formations {
    /// In the plane.
    Planar {
        /// Start positions, in agent order.
        start: Vec<[f64; 2]>,
        /// Goal positions.
        goal: Vec<[f64; 2]>,
    },
    /// In space.
    Spatial {
        /// Start positions, in agent order.
        start: Vec<[f64; 3]>,
        /// Goal positions.
        goal: Vec<[f64; 3]>,
    },
}

impl Formations {
    /// Number of agents.
    pub fn agents(&self) -> usize {
        match self {
            Formations::Planar { start, .. } => start.len(),
            Formations::Spatial { start, .. } => start.len(),
        }
    }
}

/// A validated continuum scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuumScenario {
    /// Display name.
    pub name: String,
    /// Time law with the duration.
    pub time_law: TimeLaw,
    /// Agent radius (0 for points).
    pub radius: f64,
    /// The formation and goal, in 2-D or 3-D.
    pub problem: ContinuumProblem,
    /// Speed and acceleration limits (polar path only).
    pub limits: Option<LimitSettings>,
    /// Stationary obstacles, in the scenario's dimension, clear of every start and goal
    /// agent by more than radius + clearance (`[[obstacles]]`).
    pub obstacles: Vec<Obstacle>,
    /// The gap every agent keeps from every obstacle beyond its radius
    /// (`planning.clearance`, default 0).
    pub clearance: f64,
    /// The roadmap's settings among obstacles (`[continuum.roadmap]`).
    pub roadmap: crate::continuum::boxes::RoadmapOptions,
}

/// A continuum problem in its dimension.
#[derive(Clone, Debug, PartialEq)]
pub enum ContinuumProblem {
    /// In the plane.
    Planar(ContinuumSetup<2>),
    /// In space.
    Spatial(ContinuumSetup<3>),
}

/// Start formation, goal and map family of a continuum scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuumSetup<const D: usize> {
    /// Start positions X, in agent order.
    pub start: Vec<[f64; D]>,
    /// Where the formation must end.
    pub goal: GoalSpec<D>,
    /// Map family.
    pub map: MapChoice,
    /// Boxes the group's box passes through, in order (`[[continuum.boxes]]`); none:
    /// among obstacles the direct way or a roadmap.
    pub boxes: Option<Vec<crate::continuum::boxes::PlacedBox<D>>>,
}

impl<const D: usize> ContinuumSetup<D> {
    /// Where each agent must end, computed from the scenario alone (for the
    /// verifier's goal check): the transform or box applied to the start, or the
    /// given positions.
    pub fn goal_positions(&self) -> Option<Vec<[f64; D]>> {
        if let GoalSpec::Positions(p) = &self.goal {
            return Some(p.clone());
        }
        let (q, b, _) = crate::continuum::goal_map(&self.start, &self.goal, f64::INFINITY).ok()?;
        Some(
            self.start
                .iter()
                .map(|x| {
                    let y = crate::geometry::matrix::apply(&q, x);
                    std::array::from_fn(|i| y[i] + b[i])
                })
                .collect(),
        )
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: Option<String>,
    method: String,
    duration: Option<f64>,
    limits: Option<RawLimits>,
    time_law: Option<RawTimeLaw>,
    agents: RawAgents,
    homotopy: Option<RawHomotopy>,
    continuum: Option<RawContinuum>,
    lines: Option<RawLines>,
    obstacles: Option<Vec<RawObstacle>>,
    planning: Option<RawPlanning>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlanning {
    clearance: Option<f64>,
}

/// One `[[obstacles]]` entry: exactly one of its shapes.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObstacle {
    polygon: Option<Vec<Vec<f64>>>,
    circle: Option<RawBall>,
    sphere: Option<RawBall>,
    #[serde(rename = "box")]
    cuboid: Option<RawCuboid>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBall {
    center: Vec<f64>,
    radius: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCuboid {
    min: Vec<f64>,
    max: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLines {
    assignment: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLimits {
    max_speed: Option<f64>,
    max_accel: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawContinuum {
    map: Option<String>,
    family: Option<i64>,
    accel_bound: Option<f64>,
    transform: Option<RawTransform>,
    #[serde(rename = "box")]
    goal_box: Option<RawBox>,
    /// Boxes the group's box passes through among obstacles, in order.
    boxes: Option<Vec<RawBox>>,
    roadmap: Option<RawRoadmap>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRoadmap {
    samples: Option<i64>,
    seed: Option<i64>,
    neighbours: Option<i64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTransform {
    matrix: Vec<Vec<f64>>,
    translation: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBox {
    center: Vec<f64>,
    sides: Vec<f64>,
    /// An angle (2-D) or a rotation vector (3-D): read as any value, so that a wrong
    /// type gets this key's own message.
    rotation: Option<serde_json::Value>,
    quaternion: Option<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTimeLaw {
    kind: String,
    exponent: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAgents {
    radius: Option<f64>,
    margin: Option<f64>,
    start: Vec<Vec<f64>>,
    goal: Option<Vec<Vec<f64>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHomotopy {
    /// "auto", "straight" or [re, im]: read as any value, so that a wrong type gets
    /// this key's own message.
    gamma: Option<serde_json::Value>,
    frame: Option<String>,
    candidates: Option<usize>,
    path: Option<String>,
    legs: Option<usize>,
    xi: Option<f64>,
    eta: Option<f64>,
    influence: Option<f64>,
    repulsion: Option<String>,
    /// "auto" or [a, b] (3-D only): read as any value, so that a wrong type gets this
    /// key's own message.
    projection: Option<serde_json::Value>,
}

/// File format of a scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// TOML.
    Toml,
    /// JSON.
    Json,
}

impl Format {
    /// By file extension: `.json` is JSON, anything else TOML.
    pub fn of_path(path: &str) -> Format {
        if path.to_ascii_lowercase().ends_with(".json") {
            Format::Json
        } else {
            Format::Toml
        }
    }
}

impl HomotopyScenario {
    /// Parses and validates a homotopy scenario; `file` is used in error messages.
    /// A continuum scenario is an error here: use [`AnyScenario::parse`].
    pub fn parse(text: &str, format: Format, file: &str) -> Result<HomotopyScenario, ScenarioError> {
        match AnyScenario::parse(text, format, file)? {
            AnyScenario::HomotopyPlanar(s) => Ok(s),
            other => Err(ScenarioError {
                file: file.to_string(),
                key: "method".into(),
                agent: None,
                message: format!("this is a {} scenario, not a homotopy one", other.method()),
            }),
        }
    }
}

impl AnyScenario {
    /// The `method` it was written for.
    pub fn method(&self) -> &'static str {
        match self {
            AnyScenario::HomotopyPlanar(_) | AnyScenario::HomotopySpatial(_) => "homotopy",
            AnyScenario::Continuum(_) => "continuum",
            AnyScenario::Lines(_) => "lines",
        }
    }

    /// 2 or 3.
    pub fn dimension(&self) -> usize {
        match self {
            AnyScenario::HomotopyPlanar(_) => 2,
            AnyScenario::HomotopySpatial(_) => 3,
            AnyScenario::Continuum(c) => match c.problem {
                ContinuumProblem::Planar(_) => 2,
                ContinuumProblem::Spatial(_) => 3,
            },
            AnyScenario::Lines(l) => match l.formations {
                Formations::Planar { .. } => 2,
                Formations::Spatial { .. } => 3,
            },
        }
    }

    /// The agents' effective radius (the margin included).
    pub fn radius(&self) -> f64 {
        match self {
            AnyScenario::HomotopyPlanar(h) => h.radius,
            AnyScenario::HomotopySpatial(h) => h.radius,
            AnyScenario::Continuum(c) => c.radius,
            AnyScenario::Lines(l) => l.radius,
        }
    }

    /// The speed and acceleration limits of `[limits]`, if given.
    pub fn limits(&self) -> Option<crate::timing::optimal::Limits> {
        let settings = match self {
            AnyScenario::HomotopyPlanar(h) => h.limits,
            AnyScenario::HomotopySpatial(h) => h.limits,
            AnyScenario::Continuum(c) => c.limits,
            AnyScenario::Lines(l) => l.limits,
        };
        settings.map(|s| s.limits)
    }

    /// The stationary obstacles and the clearance kept from them.
    pub fn obstacles(&self) -> (&[Obstacle], f64) {
        match self {
            AnyScenario::HomotopyPlanar(h) => (&h.obstacles, h.clearance),
            AnyScenario::HomotopySpatial(h) => (&h.obstacles, h.clearance),
            AnyScenario::Continuum(c) => (&c.obstacles, c.clearance),
            AnyScenario::Lines(l) => (&l.obstacles, l.clearance),
        }
    }

    /// The start formation in `D` dimensions, in agent order (`None` in another dimension).
    pub fn start_formation<const D: usize>(&self) -> Option<Vec<[f64; D]>> {
        match self {
            AnyScenario::HomotopyPlanar(h) => cast(&h.start),
            AnyScenario::HomotopySpatial(h) => cast(&h.start),
            AnyScenario::Continuum(c) => match &c.problem {
                ContinuumProblem::Planar(p) => cast(&p.start),
                ContinuumProblem::Spatial(p) => cast(&p.start),
            },
            AnyScenario::Lines(l) => match &l.formations {
                Formations::Planar { start, .. } => cast(start),
                Formations::Spatial { start, .. } => cast(start),
            },
        }
    }

    /// Where the agents must end, in `D` dimensions, for the verifier's goal check: the
    /// goal set, or the goal positions the scenario implies (`None` in another
    /// dimension, or when the scenario's goal cannot be computed).
    pub fn goal_formation<const D: usize>(&self) -> Option<Vec<[f64; D]>> {
        match self {
            AnyScenario::HomotopyPlanar(h) => cast(&h.goal),
            AnyScenario::HomotopySpatial(h) => cast(&h.goal),
            AnyScenario::Continuum(c) => match &c.problem {
                ContinuumProblem::Planar(p) => cast(&p.goal_positions()?),
                ContinuumProblem::Spatial(p) => cast(&p.goal_positions()?),
            },
            AnyScenario::Lines(l) => match &l.formations {
                Formations::Planar { goal, .. } => cast(goal),
                Formations::Spatial { goal, .. } => cast(goal),
            },
        }
    }

    /// Parses and validates a scenario of any method; `file` is used in error messages.
    pub fn parse(text: &str, format: Format, file: &str) -> Result<AnyScenario, ScenarioError> {
        let err = |key: &str, agent: Option<usize>, message: String| ScenarioError {
            file: file.to_string(),
            key: key.to_string(),
            agent,
            message,
        };
        let mut raw: RawScenario = read_raw(text, format, &err)?;
        let (raw_obstacles, raw_planning) = (raw.obstacles.take(), raw.planning.take());
        let mut scenario = Self::parse_method(raw, file, &err)?;
        attach_obstacles(&mut scenario, raw_obstacles.as_deref().unwrap_or(&[]), raw_planning, &err)?;
        Ok(scenario)
    }

    /// Everything but the obstacles.
    fn parse_method(raw: RawScenario, file: &str, err: &ErrFn) -> Result<AnyScenario, ScenarioError> {
        let method = match raw.method.as_str() {
            "homotopy" => Method::Homotopy,
            "continuum" => Method::Continuum,
            "lines" => Method::Lines,
            other => {
                return Err(err(
                    "method",
                    None,
                    format!("unknown method \"{other}\"; known methods: {}", METHODS.join(", ")),
                ))
            }
        };
        if let Some(d) = raw.duration {
            if !(d.is_finite() && (MIN_DURATION..=MAX_DURATION).contains(&d)) {
                return Err(err(
                    "duration",
                    None,
                    format!(
                        "must be a number of seconds between {MIN_DURATION:e} and {MAX_DURATION:e}, got {}",
                        number(d)
                    ),
                ));
            }
        }
        let (time_law, limits) = timing_settings(&raw, err)?;
        let radius = raw.agents.radius.unwrap_or(0.0);
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(err("agents.radius", None, format!("must be a finite number ≥ 0, got {radius}")));
        }
        let margin = raw.agents.margin.unwrap_or(0.0);
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(err("agents.margin", None, format!("must be a finite number ≥ 0, got {margin}")));
        }
        // Every pair keeps 2 × radius + margin: the planners and the verifier work with
        // discs of radius + margin / 2.
        let radius = radius + 0.5 * margin;
        if method != Method::Lines && raw.lines.is_some() {
            return Err(err("lines", None, "only applies to method = \"lines\"".into()));
        }
        if method == Method::Continuum {
            return continuum_scenario(raw, time_law, radius, limits, file, &err).map(AnyScenario::Continuum);
        }
        if method == Method::Lines {
            return lines_scenario(raw, time_law, radius, limits, file, &err).map(AnyScenario::Lines);
        }
        if raw.continuum.is_some() {
            return Err(err("continuum", None, "only applies to method = \"continuum\"".into()));
        }
        if raw.agents.goal.is_none() {
            return Err(err(
                "agents.goal",
                None,
                "is required: the goal positions (a set: any agent may take any goal point)".into(),
            ));
        }
        let name = raw.name.clone().unwrap_or_else(|| file.to_string());
        let three = match raw.agents.start.first().map_or(2, |p| p.len()) {
            2 => false,
            3 => true,
            k => {
                return Err(err(
                    "agents.start",
                    Some(0),
                    format!("has {k} coordinates, expected 2 ([x, y]) or 3 ([x, y, z])"),
                ))
            }
        };
        if three {
            let (start, goal) = formations_of::<3>(&raw, radius, err)?;
            let closest = |f: &[[f64; 3]]| crate::geometry::closest_pair(f).map_or(f64::INFINITY, |(_, _, d)| d);
            let (homotopy, projection) = homotopy_settings(raw.homotopy, radius, closest(&start).min(closest(&goal)), err)?;
            let projection = projection_of(projection, &start, &goal, err)?;
            return Ok(AnyScenario::HomotopySpatial(SpatialHomotopyScenario {
                obstacles: Vec::new(),
                clearance: 0.0,
                name,
                time_law,
                radius,
                start,
                goal,
                homotopy,
                projection,
                limits,
            }));
        }
        let (start, goal) = formations_of::<2>(&raw, radius, err)?;
        let closest = |f: &[[f64; 2]]| crate::geometry::closest_pair(f).map_or(f64::INFINITY, |(_, _, d)| d);
        let (homotopy, projection) = homotopy_settings(raw.homotopy, radius, closest(&start).min(closest(&goal)), err)?;
        if projection.is_some() {
            return Err(err(
                "homotopy.projection",
                None,
                "only applies to a 3-D group (points [x, y, z]): the plane needs no map".into(),
            ));
        }
        Ok(AnyScenario::HomotopyPlanar(HomotopyScenario {
            obstacles: Vec::new(),
            clearance: 0.0,
            name,
            time_law,
            radius,
            start,
            goal,
            homotopy,
            limits,
        }))
    }
}

/// The `[homotopy]` table's settings (and its `projection`, read by the caller);
/// `end_closest` is the start's and goal's closest distance, for `influence`.
fn homotopy_settings(
    raw: Option<RawHomotopy>,
    radius: f64,
    end_closest: f64,
    err: &ErrFn,
) -> Result<(HomotopySettings, Option<serde_json::Value>), ScenarioError> {
    let homotopy = raw.unwrap_or(RawHomotopy {
        projection: None,
        gamma: None,
        frame: None,
        candidates: None,
        path: None,
        legs: None,
        xi: None,
        eta: None,
        influence: None,
        repulsion: None,
    });
    let potential_key = [
        ("homotopy.xi", homotopy.xi.is_some()),
        ("homotopy.eta", homotopy.eta.is_some()),
        ("homotopy.influence", homotopy.influence.is_some()),
        ("homotopy.repulsion", homotopy.repulsion.is_some()),
    ]
    .into_iter()
    .find(|(_, given)| *given)
    .map(|(k, _)| k);
    if let (Some(key), false) = (potential_key, homotopy.path.as_deref() == Some("potential")) {
        return Err(err(key, None, "only applies to path = \"potential\"".into()));
    }
    let path = match (homotopy.path.as_deref(), homotopy.legs) {
        // Without γ settings the families are compared; with them, γ's family.
        (None, None) if homotopy.gamma.is_none() && homotopy.candidates.is_none() => PathFamily::Auto,
        (Some("auto"), None) => PathFamily::Auto,
        (None | Some("gamma"), None) => PathFamily::Gamma,
        (Some("waypoints"), legs) => {
            if let Some(k) = legs {
                if k == 0 || k > crate::homotopy::MAX_LEGS {
                    return Err(err(
                        "homotopy.legs",
                        None,
                        format!("must be between 1 and {}, got {k}", crate::homotopy::MAX_LEGS),
                    ));
                }
            }
            if homotopy.gamma.is_some() || homotopy.candidates.is_some() {
                return Err(err(
                    if homotopy.gamma.is_some() { "homotopy.gamma" } else { "homotopy.candidates" },
                    None,
                    "only applies to path = \"gamma\": every leg of a waypoint path is straight".into(),
                ));
            }
            PathFamily::Waypoints { legs }
        }
        (Some("potential"), None) => potential_settings(&homotopy, radius, end_closest, err)?,
        (None | Some("gamma") | Some("auto") | Some("potential"), Some(_)) => {
            return Err(err("homotopy.legs", None, "only applies to path = \"waypoints\"".into()))
        }
        (Some(other), _) => {
            return Err(err(
                "homotopy.path",
                None,
                format!("unknown value \"{other}\"; use \"auto\" (every family compared), \"gamma\" (one homotopy bent by γ), \"waypoints\" (through the straight-line plan's formations) or \"potential\" (the potential-field flow, Sec. III.B.5)"),
            ))
        }
    };
    let frame = match homotopy.frame.as_deref() {
        None | Some("centroid") => Frame::Centroid,
        Some("fixed") => Frame::Fixed,
        Some(other) => {
            return Err(err(
                "homotopy.frame",
                None,
                format!("unknown value \"{other}\"; use \"centroid\" or \"fixed\""),
            ))
        }
    };
    let gamma = match homotopy.gamma {
        None => GammaChoice::Auto,
        Some(serde_json::Value::String(n)) => match n.as_str() {
            "auto" => GammaChoice::Auto,
            "straight" => GammaChoice::Straight,
            other => {
                return Err(err(
                    "homotopy.gamma",
                    None,
                    format!("unknown value \"{other}\"; use \"auto\", \"straight\" or [re, im]"),
                ))
            }
        },
        Some(value) => match numbers(&value) {
            Some(v) if v.len() == 2 && v.iter().all(|x| x.is_finite()) && !(v[0] == 0.0 && v[1] == 0.0) => {
                GammaChoice::Fixed(C64::new(v[0], v[1]))
            }
            _ => {
                return Err(err(
                    "homotopy.gamma",
                    None,
                    format!("must be \"auto\", \"straight\" or [re, im] (two finite numbers, not both zero); got {value}"),
                ))
            }
        },
    };
    let candidates = homotopy.candidates.unwrap_or(12);
    if candidates == 0 || candidates > 360 {
        return Err(err(
            "homotopy.candidates",
            None,
            format!("must be between 1 and 360, got {candidates}"),
        ));
    }
    Ok((
        HomotopySettings {
            path,
            gamma,
            frame,
            candidates,
        },
        homotopy.projection,
    ))
}

/// `homotopy.projection` of a 3-D group: "auto" (the default) or the text's [a, b]
/// (ℓ = a x + b y, m = z), which must keep every start and every goal point apart.
fn projection_of(
    value: Option<serde_json::Value>,
    start: &[[f64; 3]],
    goal: &[[f64; 3]],
    err: &ErrFn,
) -> Result<ProjectionChoice, ScenarioError> {
    let key = "homotopy.projection";
    let (a, b) = match value {
        None => return Ok(ProjectionChoice::Auto),
        Some(serde_json::Value::String(v)) if v == "auto" => return Ok(ProjectionChoice::Auto),
        Some(value) => match numbers(&value) {
            Some(v) if v.len() == 2 && v.iter().all(|x| x.is_finite()) => (v[0], v[1]),
            _ => {
                return Err(err(
                    key,
                    None,
                    format!("must be \"auto\" or [a, b], the text's map ℓ = a x + b y, m = z (two finite numbers); got {value}"),
                ))
            }
        },
    };
    if a == 0.0 {
        return Err(err(
            key,
            None,
            format!(
                "[{}, {}]: a must not be 0, or x = (ℓ − b y)/a cannot be recovered",
                number(a),
                number(b)
            ),
        ));
    }
    let projection = Projection::text(a, b).map_err(|m| err(key, None, m))?;
    for (name, set) in [("agents.start", start), ("agents.goal", goal)] {
        if let Some((i, j)) = projection.coincident(set) {
            return Err(err(
                name,
                Some(j),
                format!(
                    "has the same (ℓ, z) = ({}, {}) as point {i} under homotopy.projection = [{}, {}]: choose another map, or \"auto\"",
                    number(projection.plane(&set[j])[0]),
                    number(projection.plane(&set[j])[1]),
                    number(a),
                    number(b)
                ),
            ));
        }
    }
    Ok(ProjectionChoice::Text { a, b })
}

/// Reads `[[obstacles]]` and `planning.clearance` into the scenario: every obstacle in
/// the scenario's dimension and valid, and every start and goal agent farther than
/// radius + clearance from every obstacle.
fn attach_obstacles(
    scenario: &mut AnyScenario,
    raw: &[RawObstacle],
    planning: Option<RawPlanning>,
    err: &ErrFn,
) -> Result<(), ScenarioError> {
    let clearance = planning.and_then(|p| p.clearance).unwrap_or(0.0);
    if !(clearance.is_finite() && clearance >= 0.0) {
        return Err(err(
            "planning.clearance",
            None,
            format!("must be a finite number ≥ 0, got {clearance}"),
        ));
    }
    let dimension = scenario.dimension();
    let obstacles = raw
        .iter()
        .enumerate()
        .map(|(k, o)| obstacle_of(k, o, dimension, err))
        .collect::<Result<Vec<Obstacle>, ScenarioError>>()?;
    if dimension == 2 {
        agents_clear_of::<2>(scenario, &obstacles, clearance, err)?;
    } else {
        agents_clear_of::<3>(scenario, &obstacles, clearance, err)?;
    }
    if let AnyScenario::Continuum(c) = scenario {
        let quadratic = match &c.problem {
            ContinuumProblem::Planar(p) => matches!(p.map, MapChoice::Quadratic { .. }),
            ContinuumProblem::Spatial(p) => matches!(p.map, MapChoice::Quadratic { .. }),
        };
        if quadratic && !obstacles.is_empty() {
            return Err(err(
                "continuum.map",
                None,
                "among obstacles the group's box moves through a chain of poses (Sec. IV.E), which is its own map: remove map = \"quadratic\"".into(),
            ));
        }
    }
    let (list, gap) = match scenario {
        AnyScenario::HomotopyPlanar(h) => (&mut h.obstacles, &mut h.clearance),
        AnyScenario::HomotopySpatial(h) => (&mut h.obstacles, &mut h.clearance),
        AnyScenario::Continuum(c) => (&mut c.obstacles, &mut c.clearance),
        AnyScenario::Lines(l) => (&mut l.obstacles, &mut l.clearance),
    };
    *list = obstacles;
    *gap = clearance;
    Ok(())
}

/// The shape names an obstacle entry may have, with their dimension.
const OBSTACLE_SHAPES: [(&str, usize); 4] = [("polygon", 2), ("circle", 2), ("sphere", 3), ("box", 3)];

fn obstacle_of(k: usize, raw: &RawObstacle, dimension: usize, err: &ErrFn) -> Result<Obstacle, ScenarioError> {
    let key = format!("obstacles[{k}]");
    let given: Vec<&str> = [
        raw.polygon.is_some(),
        raw.circle.is_some(),
        raw.sphere.is_some(),
        raw.cuboid.is_some(),
    ]
    .iter()
    .zip(OBSTACLE_SHAPES)
    .filter(|(g, _)| **g)
    .map(|(_, (name, _))| name)
    .collect();
    let shape = match given.as_slice() {
        [one] => *one,
        [] => {
            return Err(err(
                &key,
                None,
                "needs one shape: polygon = [[x, y], …], circle = { center, radius } (2-D), sphere = { center, radius } or box = { min, max } (3-D)".into(),
            ))
        }
        many => return Err(err(&key, None, format!("has {} shapes ({}): give one per [[obstacles]] entry", many.len(), many.join(", ")))),
    };
    let shape_dimension = OBSTACLE_SHAPES.iter().find(|(n, _)| *n == shape).map_or(2, |(_, d)| *d);
    let shape_key = format!("{key}.{shape}");
    if shape_dimension != dimension {
        return Err(err(
            &shape_key,
            None,
            format!(
                "is a {shape_dimension}-D obstacle in a {dimension}-D scenario; use {}",
                if dimension == 2 { "polygon or circle" } else { "sphere or box" }
            ),
        ));
    }
    let wrapped = |e: ObstacleError| err(&shape_key, None, e.to_string());
    let fixed = |v: &[f64], name: &str| -> Result<Vec<f64>, ScenarioError> {
        let sub = format!("{shape_key}.{name}");
        if v.len() != dimension {
            return Err(err(&sub, None, format!("must have {dimension} entries, got {}", v.len())));
        }
        finite_values(v, &sub, None, err)?;
        Ok(v.to_vec())
    };
    match shape {
        "polygon" => {
            let vertices = raw.polygon.as_deref().unwrap_or(&[]);
            let mut points = Vec::with_capacity(vertices.len());
            for (i, v) in vertices.iter().enumerate() {
                if v.len() != 2 {
                    return Err(err(
                        &shape_key,
                        None,
                        format!("vertex {i} has {} coordinates, expected 2 ([x, y])", v.len()),
                    ));
                }
                if let Some(c) = v.iter().position(|x| !x.is_finite() || x.abs() > MAX_PLAN_COORDINATE) {
                    return Err(err(
                        &shape_key,
                        None,
                        format!(
                            "vertex {i}: coordinate {c} is {}, must be a finite number up to {MAX_PLAN_COORDINATE:e}",
                            number(v[c])
                        ),
                    ));
                }
                points.push([v[0], v[1]]);
            }
            Obstacle::polygon(&points).map_err(wrapped)
        }
        "circle" | "sphere" => {
            let ball = raw.circle.as_ref().or(raw.sphere.as_ref()).expect("the shape was given");
            let center = fixed(&ball.center, "center")?;
            if !(ball.radius.is_finite() && ball.radius > 0.0 && ball.radius <= MAX_PLAN_COORDINATE) {
                return Err(err(
                    &format!("{shape_key}.radius"),
                    None,
                    format!("must be a positive number, got {}", number(ball.radius)),
                ));
            }
            if shape == "circle" {
                Obstacle::circle([center[0], center[1]], ball.radius).map_err(wrapped)
            } else {
                Obstacle::sphere([center[0], center[1], center[2]], ball.radius).map_err(wrapped)
            }
        }
        _ => {
            let b = raw.cuboid.as_ref().expect("the shape was given");
            let (min, max) = (fixed(&b.min, "min")?, fixed(&b.max, "max")?);
            Obstacle::cuboid([min[0], min[1], min[2]], [max[0], max[1], max[2]]).map_err(wrapped)
        }
    }
}

/// Every start and goal agent farther than radius + clearance from every obstacle.
fn agents_clear_of<const D: usize>(
    scenario: &AnyScenario,
    obstacles: &[Obstacle],
    clearance: f64,
    err: &ErrFn,
) -> Result<(), ScenarioError> {
    if obstacles.is_empty() {
        return Ok(());
    }
    let radius = scenario.radius();
    let need = radius + clearance;
    for (key, points) in [
        ("agents.start", scenario.start_formation::<D>()),
        ("agents.goal", scenario.goal_formation::<D>()),
    ] {
        for (i, p) in points.unwrap_or_default().iter().enumerate() {
            for (k, o) in obstacles.iter().enumerate() {
                let d = o.signed_distance(p);
                if !(d > need) {
                    let place = if d <= 0.0 {
                        "inside".to_string()
                    } else {
                        format!("{} from", number(d))
                    };
                    return Err(err(
                        key,
                        Some(i),
                        format!(
                            "is {place} obstacles[{k}]; every agent must start and end more than radius + planning.clearance = {} from every obstacle",
                            number(need)
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// A parser's message in the user's words: Rust's type names said plainly, and cut
/// short (a value it quotes can be a whole deep array).
fn plain_message(message: &str) -> String {
    const LONGEST: usize = 300;
    let mut text = message.to_string();
    for (jargon, plain) in [
        ("expected usize", "expected a whole number ≥ 0"),
        ("expected u64", "expected a whole number ≥ 0"),
        ("expected u32", "expected a whole number ≥ 0"),
        ("expected u8", "expected a whole number ≥ 0"),
        ("expected i64", "expected a whole number"),
        ("expected f64", "expected a number"),
        ("expected a sequence", "expected a list"),
        ("expected a map", "expected a table"),
        ("expected a boolean", "expected true or false"),
        ("invalid type: floating point", "invalid type: the number"),
        ("invalid type: sequence", "invalid type: a list"),
        ("invalid type: map", "invalid type: a table"),
    ] {
        text = text.replace(jargon, plain);
    }
    // "expected struct RawAgents" names our own type: the key is a table.
    while let Some(at) = text.find("expected struct ") {
        let rest = &text[at + "expected struct ".len()..];
        let end = rest.find(|c: char| !c.is_alphanumeric() && c != '_').unwrap_or(rest.len());
        text = format!("{}expected a table{}", &text[..at], &rest[end..]);
    }
    match text.char_indices().nth(LONGEST) {
        Some((i, _)) => format!("{}…", &text[..i]),
        None => text,
    }
}

/// Reads the document into its raw structure; a type error names the key's full path
/// (`agents.start[1]` becomes key `agents.start`, agent 1).
fn read_raw(text: &str, format: Format, err: &ErrFn) -> Result<RawScenario, ScenarioError> {
    let located = |path: &serde_path_to_error::Path, message: String, what: &str| {
        let path = path.to_string();
        // The path ends at the field at fault (an unknown field's own name included).
        let full = match path.as_str() {
            "." | "" => "(document)".to_string(),
            p => p.to_string(),
        };
        let (key, agent) = split_agent(&full);
        err(&key, agent, format!("{what}: {}", plain_message(&message)))
    };
    match format {
        Format::Toml => {
            let line = |span: Option<std::ops::Range<usize>>| {
                span.map(|s| format!(" at line {}", text[..s.start.min(text.len())].lines().count().max(1)))
                    .unwrap_or_default()
            };
            let de = toml::Deserializer::parse(text)
                .map_err(|e| err("(document)", None, format!("malformed TOML{}: {}", line(e.span()), e.message())))?;
            serde_path_to_error::deserialize(de).map_err(|e| {
                let path = e.path().clone();
                let inner = e.into_inner();
                located(&path, inner.message().to_string(), &format!("malformed TOML{}", line(inner.span())))
            })
        }
        Format::Json => {
            let mut de = serde_json::Deserializer::from_str(text);
            serde_path_to_error::deserialize(&mut de).map_err(|e| {
                let path = e.path().clone();
                let inner = e.into_inner();
                let what = format!("malformed JSON at line {}, column {}", inner.line(), inner.column());
                let message = inner.to_string();
                // serde_json appends the position; it is in `what` already.
                let message = message.split(" at line ").next().unwrap_or(&message).to_string();
                located(&path, message, &what)
            })
        }
    }
}

/// The numbers of an array value (a null, as TOML's nan becomes, is NaN); `None` if
/// it is not an array of numbers.
fn numbers(value: &serde_json::Value) -> Option<Vec<f64>> {
    value
        .as_array()?
        .iter()
        .map(|x| match x {
            serde_json::Value::Null => Some(f64::NAN),
            x => x.as_f64(),
        })
        .collect()
}

/// `agents.start[3][0]` → (`agents.start`, agent 3); other keys keep their indices.
fn split_agent(path: &str) -> (String, Option<usize>) {
    for list in ["agents.start", "agents.goal"] {
        if let Some(rest) = path.strip_prefix(list).and_then(|r| r.strip_prefix('[')) {
            if let Some(index) = rest.split(']').next().and_then(|i| i.parse().ok()) {
                return (list.to_string(), Some(index));
            }
        }
    }
    (path.to_string(), None)
}

/// A number for a message: plain where that is short, in exponent form where it is
/// huge or tiny (a plain 1e300 has 300 digits).
pub fn number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

type ErrFn<'a> = dyn Fn(&str, Option<usize>, String) -> ScenarioError + 'a;

/// No two points within `DUPLICATE_TOLERANCE` of the diameter, or closer than 2 · radius.
fn distinct<const D: usize>(
    key: &str,
    pts: &[[f64; D]],
    diameter: f64,
    radius: f64,
    margin: f64,
    err: &ErrFn,
) -> Result<(), ScenarioError> {
    if let Some((i, j, d)) = closest_pair(pts) {
        if d <= DUPLICATE_TOLERANCE * diameter {
            return Err(err(
                key,
                Some(j),
                format!(
                    "coincides with {key}[{i}] (distance {d:.3e}, below {DUPLICATE_TOLERANCE:e} of the formation's diameter {diameter:.6}): two agents cannot share a point"
                ),
            ));
        }
        if radius > 0.0 && !(d > 2.0 * radius) {
            return Err(err(
                key,
                Some(j),
                format!(
                    "is {} from {key}[{i}], not more than {}: the discs {}",
                    number(d),
                    if margin > 0.0 {
                        format!(
                            "2 × agents.radius + agents.margin = {} (radius {}, margin {})",
                            number(2.0 * radius),
                            number(radius - 0.5 * margin),
                            number(margin)
                        )
                    } else {
                        format!("twice agents.radius = {}", number(radius))
                    },
                    if d == 2.0 * radius { "touch" } else { "overlap" }
                ),
            ));
        }
        // Far from the origin double precision is coarse (a rounding unit of 1/8 at
        // 9·10¹⁴): the gap between the closest agents must hold many of its units, or
        // the positions written and flown differ from those certified by a real part of it.
        let largest = pts.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        let gap = if radius > 0.0 { d - 2.0 * radius } else { d };
        let unit = f64::EPSILON * largest;
        if unit * PRECISION_HEADROOM > gap {
            let far = pts.iter().position(|p| p.iter().any(|x| x.abs() == largest)).unwrap_or(0);
            let within = gap / (f64::EPSILON * PRECISION_HEADROOM);
            return Err(err(
                key,
                Some(far),
                format!(
                    "has a coordinate of {}, where double precision rounds to {unit:.1e}: too coarse for the gap of {gap:.3e} between the closest agents ({key}[{i}] and {key}[{j}]){}; keep coordinates within ±{within:.1e} (move the origin into the formation, or use larger units)",
                    number(largest),
                    if radius > 0.0 { " beyond twice agents.radius" } else { "" },
                ),
            ));
        }
    }
    Ok(())
}

/// `continuum.map`, with `family` and `accel_bound` for the quadratic family.
fn map_choice(c: &RawContinuum, err: &ErrFn) -> Result<MapChoice, ScenarioError> {
    let map = match c.map.as_deref() {
        None | Some("polar") => {
            if c.family.is_some() || c.accel_bound.is_some() {
                return Err(err(
                    if c.family.is_some() {
                        "continuum.family"
                    } else {
                        "continuum.accel_bound"
                    },
                    None,
                    "only applies to map = \"quadratic\"".into(),
                ));
            }
            MapChoice::Polar
        }
        Some("quadratic") => {
            let family = c.family.unwrap_or(1);
            if family != 1 && family != 2 {
                return Err(err(
                    "continuum.family",
                    None,
                    format!("must be 1 or 2 (the text's two solutions), got {family}"),
                ));
            }
            let Some(gamma) = c.accel_bound else {
                return Err(err(
                    "continuum.accel_bound",
                    None,
                    "is required for map = \"quadratic\" (the text's γ)".into(),
                ));
            };
            if !(gamma.is_finite() && gamma > 0.0) {
                return Err(err(
                    "continuum.accel_bound",
                    None,
                    format!("must be a positive number, got {gamma}"),
                ));
            }
            MapChoice::Quadratic {
                family: if family == 1 {
                    crate::continuum::QuadraticFamily::One
                } else {
                    crate::continuum::QuadraticFamily::Two
                },
                accel_bound: gamma,
            }
        }
        Some(other) => {
            return Err(err(
                "continuum.map",
                None,
                format!("unknown map family \"{other}\"; known: polar, quadratic"),
            ))
        }
    };
    Ok(map)
}

/// `path = "potential"`: ξ, η, the influence distance and the repulsion's measure.
fn potential_settings(homotopy: &RawHomotopy, radius: f64, end_closest: f64, err: &ErrFn) -> Result<PathFamily, ScenarioError> {
    if homotopy.gamma.is_some() || homotopy.candidates.is_some() {
        return Err(err(
            if homotopy.gamma.is_some() {
                "homotopy.gamma"
            } else {
                "homotopy.candidates"
            },
            None,
            "only applies to path = \"gamma\": the potential path is a chain of straight legs".into(),
        ));
    }
    let positive = |key: &str, v: Option<f64>, default: f64| match v {
        None => Ok(default),
        Some(x) if x.is_finite() && x > 0.0 && x <= 1e6 => Ok(x),
        Some(x) => Err(err(key, None, format!("must be a positive number up to 1e6, got {x}"))),
    };
    let xi = positive("homotopy.xi", homotopy.xi, 1.0)?;
    let eta = match homotopy.eta {
        Some(0.0) => 0.0,
        v => positive("homotopy.eta", v, 1.0)?,
    };
    if let Some(rho) = homotopy.influence {
        if !(rho.is_finite() && rho > 2.0 * radius && rho < end_closest) {
            return Err(err(
                "homotopy.influence",
                None,
                format!(
                    "must lie above twice the radius ({:.6}) and below the start's and the goal's closest distance ({end_closest:.6}), got {rho}",
                    2.0 * radius
                ),
            ));
        }
    }
    let measure = match homotopy.repulsion.as_deref() {
        None | Some("local") => crate::homotopy::Measure::Local,
        Some("discriminant") => crate::homotopy::Measure::Discriminant,
        Some(other) => {
            return Err(err(
                "homotopy.repulsion",
                None,
                format!("unknown value \"{other}\"; use \"local\" (the pairs within the influence, from contact) or \"discriminant\" (the text's |Δ|)"),
            ))
        }
    };
    Ok(PathFamily::Potential(crate::homotopy::PotentialSettings {
        xi,
        eta,
        influence: homotopy.influence,
        radius,
        measure,
    }))
}

/// `duration`, `time_law` and `[limits]`: the time law (a stand-in of 1 s when the
/// time-optimal law will set the duration) and the limits.
fn timing_settings(raw: &RawScenario, err: &ErrFn) -> Result<(TimeLaw, Option<LimitSettings>), ScenarioError> {
    let limits = match &raw.limits {
        None => None,
        Some(l) => {
            for (key, v) in [("limits.max_speed", l.max_speed), ("limits.max_accel", l.max_accel)] {
                if let Some(v) = v {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(err(key, None, format!("must be a positive number, got {v}")));
                    }
                }
            }
            if l.max_speed.is_none() && l.max_accel.is_none() {
                return Err(err("limits", None, "give max_speed, max_accel or both".into()));
            }
            if raw.time_law.is_some() {
                return Err(err(
                    "time_law",
                    None,
                    "with [limits] the time law is the time-optimal one: remove time_law (a duration is still met if it is feasible)"
                        .into(),
                ));
            }
            Some(LimitSettings {
                limits: crate::timing::optimal::Limits {
                    max_speed: l.max_speed.unwrap_or(f64::INFINITY),
                    max_accel: l.max_accel.unwrap_or(f64::INFINITY),
                },
                duration: raw.duration,
            })
        }
    };
    if raw.duration.is_none() && limits.is_none() {
        return Err(err("duration", None, "is required (seconds), unless [limits] are given".into()));
    }
    // Without a duration the optimal law sets it; 1 s stands in until then.
    let duration = raw.duration.unwrap_or(1.0);
    let shape = match &raw.time_law {
        None => LawShape::Smooth,
        Some(t) => match (t.kind.as_str(), t.exponent) {
            ("smooth", None) => LawShape::Smooth,
            ("linear", None) => LawShape::Linear,
            ("power", Some(m)) => LawShape::Power { exponent: m },
            ("power", None) => return Err(err("time_law.exponent", None, "is required for kind = \"power\"".into())),
            ("smooth" | "linear", Some(_)) => {
                return Err(err(
                    "time_law.exponent",
                    None,
                    format!("only applies to kind = \"power\", not \"{}\"", t.kind),
                ))
            }
            (other, _) => {
                return Err(err(
                    "time_law.kind",
                    None,
                    format!("unknown time law \"{other}\"; known: smooth, linear, power"),
                ))
            }
        },
    };
    // The law's own invariants (the exponent's range) are checked by the law.
    let time_law = TimeLaw::try_new(shape, duration).map_err(|e| match e {
        TimeLawError::Exponent(_) => err("time_law.exponent", None, e.to_string()),
        _ => err("duration", None, e.to_string()),
    })?;
    Ok((time_law, limits))
}

/// Rounding units at the largest coordinate that the gap between the closest agents
/// must exceed (see [`distinct`]): a million keeps the rounding of every position far
/// below the certificates' own accuracy.
pub const PRECISION_HEADROOM: f64 = 1e6;

/// Finite, not huge numbers; `what` names them in the message.
fn finite_values(v: &[f64], key: &str, agent: Option<usize>, err: &ErrFn) -> Result<(), ScenarioError> {
    if let Some(c) = v.iter().position(|x| !x.is_finite()) {
        return Err(err(key, agent, format!("entry {c} is {}, must be a finite number", v[c])));
    }
    if let Some(c) = v.iter().position(|x| x.abs() > MAX_PLAN_COORDINATE) {
        return Err(err(
            key,
            agent,
            format!("entry {c} is {:e}, larger than {MAX_PLAN_COORDINATE:e}: use larger units", v[c]),
        ));
    }
    Ok(())
}

fn points_of<const D: usize>(raw: &[Vec<f64>], key: &str, err: &ErrFn) -> Result<Vec<[f64; D]>, ScenarioError> {
    let names = if D == 2 { "[x, y]" } else { "[x, y, z]" };
    raw.iter()
        .enumerate()
        .map(|(i, p)| {
            if p.len() != D {
                return Err(err(
                    key,
                    Some(i),
                    format!("has {} coordinates, expected {D} ({names}) like agents.start[0]", p.len()),
                ));
            }
            finite_values(p, key, Some(i), err)?;
            Ok(std::array::from_fn(|c| p[c]))
        })
        .collect()
}

fn vector_of<const D: usize>(v: &[f64], key: &str, err: &ErrFn) -> Result<[f64; D], ScenarioError> {
    if v.len() != D {
        return Err(err(
            key,
            None,
            format!("must have {D} entries (the formation is {D}-D), got {}", v.len()),
        ));
    }
    finite_values(v, key, None, err)?;
    Ok(std::array::from_fn(|c| v[c]))
}

fn lines_scenario(
    raw: RawScenario,
    time_law: TimeLaw,
    radius: f64,
    limits: Option<LimitSettings>,
    file: &str,
    err: &ErrFn,
) -> Result<LinesScenario, ScenarioError> {
    for (given, key) in [(raw.homotopy.is_some(), "homotopy"), (raw.continuum.is_some(), "continuum")] {
        if given {
            return Err(err(key, None, format!("only applies to method = \"{key}\"")));
        }
    }
    let assignment = match raw.lines.as_ref().and_then(|l| l.assignment.as_deref()) {
        None | Some("optimal") => Assignment::Optimal,
        Some("labelled") => Assignment::Labelled,
        Some(other) => {
            return Err(err(
                "lines.assignment",
                None,
                format!("unknown value \"{other}\"; use \"optimal\" (least Σ‖start − goal‖²) or \"labelled\" (agent i to goal i)"),
            ))
        }
    };
    let formations = match raw.agents.start.first().map(|p| p.len()).unwrap_or(2) {
        2 => {
            let (start, goal) = formations_of::<2>(&raw, radius, err)?;
            Formations::Planar { start, goal }
        }
        3 => {
            let (start, goal) = formations_of::<3>(&raw, radius, err)?;
            Formations::Spatial { start, goal }
        }
        k => {
            return Err(err(
                "agents.start",
                Some(0),
                format!("has {k} coordinates, expected 2 ([x, y]) or 3 ([x, y, z])"),
            ))
        }
    };
    Ok(LinesScenario {
        obstacles: Vec::new(),
        clearance: 0.0,
        name: raw.name.clone().unwrap_or_else(|| file.to_string()),
        time_law,
        radius,
        formations,
        assignment,
        limits,
    })
}

/// A start formation and a goal set that pair up: at least one agent, one goal point
/// each, and within each formation points distinct and, with a radius, more than 2r apart.
fn check_pair<const D: usize>(start: &[[f64; D]], goal: &[[f64; D]], radius: f64, margin: f64, err: &ErrFn) -> Result<(), ScenarioError> {
    if start.is_empty() {
        return Err(err("agents.start", None, "needs at least one agent".into()));
    }
    if start.len() != goal.len() {
        return Err(err(
            "agents.goal",
            None,
            format!(
                "has {} points but agents.start has {}: every agent needs one goal point",
                goal.len(),
                start.len()
            ),
        ));
    }
    let all: Vec<[f64; D]> = start.iter().chain(goal).copied().collect();
    let diameter = diameter(&all);
    distinct("agents.start", start, diameter, radius, margin, err)?;
    distinct("agents.goal", goal, diameter, radius, margin, err)
}

/// A start formation and a goal set.
type StartAndGoal<const D: usize> = (Vec<[f64; D]>, Vec<[f64; D]>);

/// Start and goal formations in D dimensions: the same number of points, each
/// formation's points distinct and, with a radius, more than 2r apart.
fn formations_of<const D: usize>(raw: &RawScenario, radius: f64, err: &ErrFn) -> Result<StartAndGoal<D>, ScenarioError> {
    let start: Vec<[f64; D]> = points_of(&raw.agents.start, "agents.start", err)?;
    if start.is_empty() {
        return Err(err("agents.start", None, "needs at least one agent".into()));
    }
    let Some(raw_goal) = &raw.agents.goal else {
        return Err(err("agents.goal", None, "is required: the goal positions".into()));
    };
    let goal: Vec<[f64; D]> = points_of(raw_goal, "agents.goal", err)?;
    check_pair(&start, &goal, radius, raw.agents.margin.unwrap_or(0.0), err)?;
    Ok((start, goal))
}

fn continuum_scenario(
    raw: RawScenario,
    time_law: TimeLaw,
    radius: f64,
    limits: Option<LimitSettings>,
    file: &str,
    err: &ErrFn,
) -> Result<ContinuumScenario, ScenarioError> {
    if raw.homotopy.is_some() {
        return Err(err("homotopy", None, "only applies to method = \"homotopy\"".into()));
    }
    let dimension = raw.agents.start.first().map(|p| p.len()).unwrap_or(2);
    let problem = match dimension {
        2 => ContinuumProblem::Planar(continuum_setup::<2>(&raw, radius, err)?),
        3 => ContinuumProblem::Spatial(continuum_setup::<3>(&raw, radius, err)?),
        k => {
            return Err(err(
                "agents.start",
                Some(0),
                format!("has {k} coordinates, expected 2 ([x, y]) or 3 ([x, y, z])"),
            ))
        }
    };
    let quadratic = matches!(
        &problem,
        ContinuumProblem::Planar(ContinuumSetup {
            map: MapChoice::Quadratic { .. },
            ..
        }) | ContinuumProblem::Spatial(ContinuumSetup {
            map: MapChoice::Quadratic { .. },
            ..
        })
    );
    // The quadratic family is defined in time: it runs with the linear law.
    if quadratic && *time_law.shape() != LawShape::Linear && raw.time_law.is_some() {
        return Err(err(
            "time_law.kind",
            None,
            "the quadratic family is defined in time (x = Q(t) X + b(t), t ∈ [0, T]): it runs with the linear law; remove time_law or use map = \"polar\"".into(),
        ));
    }
    let time_law = if quadratic {
        TimeLaw::new(LawShape::Linear, time_law.duration())
    } else {
        time_law
    };
    if quadratic && limits.is_some() {
        return Err(err(
            "limits",
            None,
            "the quadratic family is defined in time with its own γ: use map = \"polar\" with [limits]".into(),
        ));
    }
    let roadmap = roadmap_options(raw.continuum.as_ref().and_then(|c| c.roadmap.as_ref()), err)?;
    Ok(ContinuumScenario {
        obstacles: Vec::new(),
        clearance: 0.0,
        roadmap,
        name: raw.name.clone().unwrap_or_else(|| file.to_string()),
        time_law,
        radius,
        problem,
        limits,
    })
}

fn continuum_setup<const D: usize>(raw: &RawScenario, radius: f64, err: &ErrFn) -> Result<ContinuumSetup<D>, ScenarioError> {
    let start: Vec<[f64; D]> = points_of(&raw.agents.start, "agents.start", err)?;
    if start.is_empty() {
        return Err(err("agents.start", None, "needs at least one agent".into()));
    }
    let none = RawContinuum {
        map: None,
        family: None,
        accel_bound: None,
        transform: None,
        goal_box: None,
        boxes: None,
        roadmap: None,
    };
    let c = raw.continuum.as_ref().unwrap_or(&none);
    let given = [raw.agents.goal.is_some(), c.transform.is_some(), c.goal_box.is_some()];
    let count = given.iter().filter(|&&g| g).count();
    if count != 1 {
        return Err(err(
            "continuum",
            None,
            format!(
                "give exactly one goal: agents.goal (positions, agent i → goal i), [continuum.transform] (matrix, translation) or [continuum.box] (center, sides, rotation); {count} given"
            ),
        ));
    }
    let goal = if let Some(g) = &raw.agents.goal {
        let goal: Vec<[f64; D]> = points_of(g, "agents.goal", err)?;
        if goal.len() != start.len() {
            return Err(err(
                "agents.goal",
                None,
                format!(
                    "has {} points but agents.start has {}: agent i goes to goal i",
                    goal.len(),
                    start.len()
                ),
            ));
        }
        GoalSpec::Positions(goal)
    } else if let Some(t) = &c.transform {
        if t.matrix.len() != D {
            return Err(err(
                "continuum.transform.matrix",
                None,
                format!("must have {D} rows, got {}", t.matrix.len()),
            ));
        }
        let mut m = [[0.0; D]; D];
        for (i, row) in t.matrix.iter().enumerate() {
            m[i] = vector_of(row, &format!("continuum.transform.matrix[{i}]"), err)?;
        }
        GoalSpec::Transform {
            matrix: m,
            translation: vector_of(&t.translation, "continuum.transform.translation", err)?,
        }
    } else {
        let b = c.goal_box.as_ref().expect("counted above");
        let sides: [f64; D] = vector_of(&b.sides, "continuum.box.sides", err)?;
        if let Some(i) = sides.iter().position(|&x| x < 0.0) {
            return Err(err("continuum.box.sides", None, format!("side {i} is {}, must be ≥ 0", sides[i])));
        }
        let rotation = box_rotation::<D>(b, "continuum.box", err)?;
        GoalSpec::Box {
            center: vector_of(&b.center, "continuum.box.center", err)?,
            sides,
            rotation,
        }
    };
    let map = map_choice(c, err)?;
    let mut all = start.clone();
    if let GoalSpec::Positions(g) = &goal {
        all.extend_from_slice(g);
    }
    let diameter = diameter(&all);
    let margin = raw.agents.margin.unwrap_or(0.0);
    distinct("agents.start", &start, diameter, radius, margin, err)?;
    if let GoalSpec::Positions(g) = &goal {
        distinct("agents.goal", g, diameter, radius, margin, err)?;
    }
    let boxes = match &c.boxes {
        None => None,
        Some(list) => Some(
            list.iter()
                .enumerate()
                .map(|(k, b)| {
                    let key = format!("continuum.boxes[{k}]");
                    let sides: [f64; D] = vector_of(&b.sides, &format!("{key}.sides"), err)?;
                    if let Some(i) = sides.iter().position(|&x| !(x > 0.0)) {
                        return Err(err(&format!("{key}.sides"), None, format!("side {i} is {}, must be > 0", sides[i])));
                    }
                    Ok(crate::continuum::boxes::PlacedBox {
                        center: vector_of(&b.center, &format!("{key}.center"), err)?,
                        sides,
                        rotation: box_rotation::<D>(b, &key, err)?,
                    })
                })
                .collect::<Result<Vec<_>, ScenarioError>>()?,
        ),
    };
    if boxes.is_some() && matches!(map, MapChoice::Quadratic { .. }) {
        return Err(err(
            "continuum.boxes",
            None,
            "a chain of boxes is its own map: remove map = \"quadratic\"".into(),
        ));
    }
    Ok(ContinuumSetup { start, goal, map, boxes })
}

/// `[continuum.roadmap]`: samples (default 300, 10 to 100 000), seed (default 0, ≥ 0)
/// and neighbours (default 12, 2 to 100).
fn roadmap_options(raw: Option<&RawRoadmap>, err: &ErrFn) -> Result<crate::continuum::boxes::RoadmapOptions, ScenarioError> {
    let mut options = crate::continuum::boxes::RoadmapOptions::default();
    let Some(r) = raw else {
        return Ok(options);
    };
    if let Some(n) = r.samples {
        if !(10..=100_000).contains(&n) {
            return Err(err(
                "continuum.roadmap.samples",
                None,
                format!("must be from 10 to 100000, got {n}"),
            ));
        }
        options.samples = n as usize;
    }
    if let Some(seed) = r.seed {
        if seed < 0 {
            return Err(err("continuum.roadmap.seed", None, format!("must be ≥ 0, got {seed}")));
        }
        options.seed = seed as u64;
    }
    if let Some(k) = r.neighbours {
        if !(2..=100).contains(&k) {
            return Err(err("continuum.roadmap.neighbours", None, format!("must be from 2 to 100, got {k}")));
        }
        options.neighbours = k as usize;
    }
    Ok(options)
}

/// The goal box's rotation: an angle (2-D), a rotation vector θ · axis or a unit
/// quaternion [w, x, y, z] (3-D); none means no rotation.
fn box_rotation<const D: usize>(b: &RawBox, key: &str, err: &ErrFn) -> Result<[[f64; D]; D], ScenarioError> {
    use crate::geometry::matrix;
    match (&b.rotation, &b.quaternion) {
        (Some(_), Some(_)) => Err(err(key, None, "give rotation or quaternion, not both".into())),
        (None, None) => Ok(matrix::identity()),
        (Some(serde_json::Value::Number(a)), None) if D == 2 => {
            let a = a.as_f64().unwrap_or(f64::NAN);
            finite_values(&[a], &format!("{key}.rotation"), None, err)?;
            let mut g = matrix::zero::<D>();
            g[0][1] = -a;
            g[1][0] = a;
            Ok(matrix::rotation_exp(&g))
        }
        (Some(value @ serde_json::Value::Array(_)), None) if D == 3 && numbers(value).is_some() => {
            let v = numbers(value).unwrap_or_default();
            let w: [f64; 3] = vector_of(&v, &format!("{key}.rotation"), err)?;
            Ok(matrix::rotation_exp(&matrix::skew3::<D>(w)))
        }
        (Some(_), None) => Err(err(
            &format!("{key}.rotation"),
            None,
            if D == 2 {
                "must be an angle in radians in 2-D".into()
            } else {
                "must be a rotation vector [x, y, z] (axis times angle in radians) in 3-D, or give quaternion = [w, x, y, z]".into()
            },
        )),
        (None, Some(q)) => {
            if D != 3 {
                return Err(err(
                    &format!("{key}.quaternion"),
                    None,
                    "only for 3-D formations; in 2-D give rotation as an angle".into(),
                ));
            }
            if q.len() != 4 {
                return Err(err(
                    &format!("{key}.quaternion"),
                    None,
                    format!("must have 4 entries [w, x, y, z], got {}", q.len()),
                ));
            }
            let q: [f64; 4] = vector_of(q, &format!("{key}.quaternion"), err)?;
            let len = q.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !(len > 0.0) || (len - 1.0).abs() > 1e-6 {
                return Err(err(
                    &format!("{key}.quaternion"),
                    None,
                    format!("must be a unit quaternion [w, x, y, z], its norm is {len}"),
                ));
            }
            let [w, x, y, z] = q.map(|c| c / len);
            let r = [
                [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
                [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
                [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
            ];
            Ok(std::array::from_fn(|i| std::array::from_fn(|j| r[i][j])))
        }
    }
}

/// Points of dimension A as dimension B, if A = B.
fn cast<const A: usize, const B: usize>(points: &[[f64; A]]) -> Option<Vec<[f64; B]>> {
    (A == B).then(|| points.iter().map(|p| std::array::from_fn(|i| p[i])).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
name = "square to line"
method = "homotopy"
duration = 10.0
[agents]
start = [[-10.0, -10.0], [10.0, -10.0], [-10.0, 10.0], [10.0, 10.0]]
goal  = [[-11.25, -19.49], [-3.75, -6.5], [3.75, 6.5], [11.25, 19.49]]
[homotopy]
gamma = "straight"
"#;

    fn parse(text: &str) -> Result<HomotopyScenario, ScenarioError> {
        HomotopyScenario::parse(text, Format::Toml, "s.toml")
    }

    #[test]
    fn good_scenario_parses() {
        let s = parse(GOOD).expect("valid");
        assert_eq!(s.start.len(), 4, "four agents");
        assert_eq!(s.homotopy.gamma, GammaChoice::Straight, "straight");
        assert_eq!(*s.time_law.shape(), LawShape::Smooth, "smooth by default");
    }

    #[test]
    fn json_has_the_same_structure() {
        let json = r#"{"method": "homotopy", "duration": 2, "agents": {"start": [[0, 0], [1, 0]], "goal": [[0, 1], [1, 1]]},
            "homotopy": {"gamma": [0.5, 0.5]}, "time_law": {"kind": "power", "exponent": 3}}"#;
        let s = HomotopyScenario::parse(json, Format::Json, "s.json").expect("valid");
        assert_eq!(s.homotopy.gamma, GammaChoice::Fixed(C64::new(0.5, 0.5)), "fixed gamma");
        assert_eq!(*s.time_law.shape(), LawShape::Power { exponent: 3.0 }, "power law");
    }

    fn expect_error(text: &str, key: &str, agent: Option<usize>) -> ScenarioError {
        let e = parse(text).expect_err("must be rejected");
        assert_eq!(e.key, key, "key of {e}");
        assert_eq!(e.agent, agent, "agent of {e}");
        assert!(e.to_string().starts_with("s.toml: "), "names the file: {e}");
        e
    }

    #[test]
    fn bad_inputs_name_key_and_agent() {
        expect_error(&GOOD.replace("[3.75, 6.5], ", ""), "agents.goal", None);
        expect_error(
            &GOOD.replace("[10.0, -10.0], [-10.0, 10.0]", "[10.0, -10.0], [10.0, -10.0]"),
            "agents.start",
            Some(2),
        );
        expect_error(&GOOD.replace("[-3.75, -6.5]", "[-3.75, nan]"), "agents.goal", Some(1));
        expect_error(&GOOD.replace("[-3.75, -6.5]", "[-3.75, inf]"), "agents.goal", Some(1));
        expect_error(&GOOD.replace("[-3.75, -6.5]", "[-3.75, -6e300]"), "agents.goal", Some(1));
        expect_error(&GOOD.replace("[10.0, 10.0]]", "[10.0, 10.0, 1.0]]"), "agents.start", Some(3));
        expect_error(&GOOD.replace("duration = 10.0", "duration = -1.0"), "duration", None);
        expect_error(&GOOD.replace("[agents]", "[agents]\nradius = -2"), "agents.radius", None);
        expect_error(&GOOD.replace("method = \"homotopy\"", "method = \"teleport\""), "method", None);
        expect_error(&GOOD.replace("gamma = \"straight\"", "gamma = \"bent\""), "homotopy.gamma", None);
        expect_error(&GOOD.replace("gamma = \"straight\"", "gamma = [0.0, 0.0]"), "homotopy.gamma", None);
        expect_error(&GOOD.replace("gamma = \"straight\"", "frame = \"local\""), "homotopy.frame", None);
        let e = expect_error(&GOOD.replace("duration = 10.0", "duration = 10.0\nspeed = 3"), "speed", None);
        assert!(e.message.contains("unknown field"), "{e}");
        let e = parse(&GOOD.replace("[agents]", "[agents]\nradius = 7.6")).expect_err("discs overlap in the goal");
        assert!(e.key == "agents.goal" && e.agent.is_some(), "{e}");
        let e = parse("method = ").expect_err("malformed");
        assert!(e.message.contains("malformed TOML"), "{e}");
    }

    #[test]
    fn near_duplicates_are_relative_to_the_diameter() {
        // 1e-12 apart in a formation of diameter ~40: rejected.
        expect_error(&GOOD.replace("[10.0, 10.0]]", "[10.0, -10.000000000001]]"), "agents.start", Some(3));
        // A start point equal to a goal point is fine.
        parse(&GOOD.replace("[11.25, 19.49]", "[10.0, 10.0]")).expect("start on a goal point is valid");
    }

    #[test]
    fn empty_groups_are_rejected() {
        let text = "method = \"homotopy\"\nduration = 1.0\n[agents]\nstart = []\ngoal = []\n";
        expect_error(text, "agents.start", None);
    }
}
