//! `[[obstacles]]` and `planning.clearance`: the shapes, and the agents clear of them.

use super::*;

/// One `[[obstacles]]` entry: exactly one of its shapes.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawObstacle {
    pub(super) polygon: Option<Vec<Vec<f64>>>,
    pub(super) circle: Option<RawBall>,
    pub(super) sphere: Option<RawBall>,
    #[serde(rename = "box")]
    pub(super) cuboid: Option<RawCuboid>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBall {
    pub(super) center: Vec<f64>,
    pub(super) radius: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCuboid {
    pub(super) min: Vec<f64>,
    pub(super) max: Vec<f64>,
}

/// Reads `[[obstacles]]` and `planning.clearance` into the scenario: every obstacle in
/// the scenario's dimension and valid, and every start and goal agent farther than
/// radius + clearance from every obstacle.
pub(super) fn attach_obstacles(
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
pub(super) const OBSTACLE_SHAPES: [(&str, usize); 4] = [("polygon", 2), ("circle", 2), ("sphere", 3), ("box", 3)];

pub(super) fn obstacle_of(k: usize, raw: &RawObstacle, dimension: usize, err: &ErrFn) -> Result<Obstacle, ScenarioError> {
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
pub(super) fn agents_clear_of<const D: usize>(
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
