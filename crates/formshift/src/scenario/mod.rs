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

mod continuum;
mod homotopy;
mod lines;
mod obstacles;

pub use continuum::*;
pub use homotopy::*;
pub use lines::*;
use obstacles::*;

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

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLimits {
    max_speed: Option<f64>,
    max_accel: Option<f64>,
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

pub use formshift_motion::number;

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
