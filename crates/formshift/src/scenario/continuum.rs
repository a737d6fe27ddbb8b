//! The continuum method's scenario: the goal (positions, a transform or a box), the map
//! family, the placed boxes and the roadmap (`[continuum]`), and their checks.

use super::*;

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
pub(super) struct RawContinuum {
    pub(super) map: Option<String>,
    pub(super) family: Option<i64>,
    pub(super) accel_bound: Option<f64>,
    pub(super) transform: Option<RawTransform>,
    #[serde(rename = "box")]
    pub(super) goal_box: Option<RawBox>,
    /// Boxes the group's box passes through among obstacles, in order.
    pub(super) boxes: Option<Vec<RawBox>>,
    pub(super) roadmap: Option<RawRoadmap>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRoadmap {
    pub(super) samples: Option<i64>,
    pub(super) seed: Option<i64>,
    pub(super) neighbours: Option<i64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawTransform {
    pub(super) matrix: Vec<Vec<f64>>,
    pub(super) translation: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBox {
    pub(super) center: Vec<f64>,
    pub(super) sides: Vec<f64>,
    /// An angle (2-D) or a rotation vector (3-D): read as any value, so that a wrong
    /// type gets this key's own message.
    pub(super) rotation: Option<serde_json::Value>,
    pub(super) quaternion: Option<Vec<f64>>,
}

/// `continuum.map`, with `family` and `accel_bound` for the quadratic family.
pub(super) fn map_choice(c: &RawContinuum, err: &ErrFn) -> Result<MapChoice, ScenarioError> {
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

pub(super) fn continuum_scenario(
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

pub(super) fn continuum_setup<const D: usize>(raw: &RawScenario, radius: f64, err: &ErrFn) -> Result<ContinuumSetup<D>, ScenarioError> {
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
pub(super) fn roadmap_options(raw: Option<&RawRoadmap>, err: &ErrFn) -> Result<crate::continuum::boxes::RoadmapOptions, ScenarioError> {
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
pub(super) fn box_rotation<const D: usize>(b: &RawBox, key: &str, err: &ErrFn) -> Result<[[f64; D]; D], ScenarioError> {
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
