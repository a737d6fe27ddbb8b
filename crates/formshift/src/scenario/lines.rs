//! The straight-line method's scenario: the formations and the assignment (`[lines]`).

use super::*;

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

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLines {
    pub(super) assignment: Option<String>,
}

pub(super) fn lines_scenario(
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
