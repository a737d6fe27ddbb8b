//! The homotopy method's scenario: its settings (`[homotopy]`: γ, the path family, the
//! frame, the 3-D map) and their checks.

use super::*;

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

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawHomotopy {
    /// "auto", "straight" or [re, im]: read as any value, so that a wrong type gets
    /// this key's own message.
    pub(super) gamma: Option<serde_json::Value>,
    pub(super) frame: Option<String>,
    pub(super) candidates: Option<usize>,
    pub(super) path: Option<String>,
    pub(super) legs: Option<usize>,
    pub(super) xi: Option<f64>,
    pub(super) eta: Option<f64>,
    pub(super) influence: Option<f64>,
    pub(super) repulsion: Option<String>,
    /// "auto" or [a, b] (3-D only): read as any value, so that a wrong type gets this
    /// key's own message.
    pub(super) projection: Option<serde_json::Value>,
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

/// The `[homotopy]` table's settings (and its `projection`, read by the caller);
/// `end_closest` is the start's and goal's closest distance, for `influence`.
pub(super) fn homotopy_settings(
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
pub(super) fn projection_of(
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
    let projection = Projection::text(a, b).map_err(|e| err(key, None, e.rule.to_string()))?;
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

/// `path = "potential"`: ξ, η, the influence distance and the repulsion's measure.
pub(super) fn potential_settings(homotopy: &RawHomotopy, radius: f64, end_closest: f64, err: &ErrFn) -> Result<PathFamily, ScenarioError> {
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
