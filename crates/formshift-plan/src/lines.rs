//! The plan file of straight lines with an assignment: the two formations and the
//! assignment are the whole plan (every agent's line follows from them).

use crate::sections::RouteReport;
use crate::{bad, bad_data, check_numbers, check_radius, infinite_as_null, PlanError, Summary};
use formshift_motion::path::{HermitePath, Point, MAX_COORDINATE};
use formshift_motion::route::Detour;
use formshift_motion::timing::optimal::TimingReport;
use formshift_motion::timing::TimeLaw;
use serde::{Deserialize, Serialize};

/// How goals are given to agents.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Assignment {
    /// Minimum Σ‖start − goal‖² over all assignments (anonymous goals).
    #[default]
    Optimal,
    /// Agent i goes to goal i.
    Labelled,
}

/// The CAPT condition: start and goal points each more than 2√2·R apart.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaptCondition {
    /// The smaller closest-pair distance of the start and of the goal formation (∞ for
    /// one agent, `null` in JSON).
    #[serde(with = "infinite_as_null")]
    pub spacing: f64,
    /// 2√2·R.
    pub needed: f64,
    /// `spacing > needed` (and the assignment optimal): then no two agents meet.
    pub holds: bool,
}

/// The closest approach of two agents over the whole motion, computed exactly.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinesClosest {
    /// The distance between their centres.
    pub distance: f64,
    /// The two agents.
    pub agents: (usize, usize),
    /// The path parameter s where they are closest.
    pub s: f64,
}

/// What a straight-line plan adds: how goals were assigned, and its figures.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LinesSection {
    /// How goals were assigned; an agent solves the same assignment on board.
    pub assignment: Assignment,
    /// Σ‖start − goal‖² of the assignment.
    pub cost: f64,
    /// Σ‖start − goal‖: the group's total path length.
    pub length: f64,
    /// The CAPT condition for the plan's radius.
    pub capt: CaptCondition,
    /// The planner's exact closest approach (`None` for one agent).
    pub closest: Option<LinesClosest>,
    /// With obstacles in the plane: the disc about the group's centroid that holds every
    /// agent, and its route among them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub route: Option<RouteReport>,
}

/// The parts of a straight-line plan file, unchecked: [`LinesPlanFile::try_new`]
/// checks them.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LinesPlanParts {
    /// Always [`crate::PLAN_FORMAT`].
    pub format: String,
    /// [`crate::PLAN_VERSION`] when written by this version.
    pub version: u32,
    /// Scenario name.
    pub name: String,
    /// Always "lines".
    pub method: String,
    /// 2 or 3.
    pub dimension: usize,
    /// Time law with duration.
    pub time_law: TimeLaw,
    /// Agent radius the plan was checked for.
    pub radius: f64,
    /// Start positions in agent order, `dimension` numbers each.
    pub start: Vec<Vec<f64>>,
    /// Goal set.
    pub goal: Vec<Vec<f64>>,
    /// Goal index reached by each agent.
    pub goal_of: Vec<usize>,
    /// The assignment and the planner's figures.
    pub lines: LinesSection,
    /// The group's route among obstacles (2-D): every agent adds it to its own line
    /// (absent: the lines are straight).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detour: Option<Detour>,
    /// The time-optimal law's figures, when `[limits]` were given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timing: Option<TimingReport>,
    /// The verifier's report at planning time.
    pub summary: Summary,
}

/// A straight-line plan file: a value that exists is consistent (see
/// [`LinesPlanFile::try_new`]); its parts are read through `Deref`.
#[derive(Clone, Debug, PartialEq)]
pub struct LinesPlanFile(LinesPlanParts);

plan_file!(LinesPlanFile, LinesPlanParts);

impl LinesPlanFile {
    /// A plan file, if its parts are consistent: method "lines", dimension 2 or 3, as
    /// many goal points and goal indices as start points (at least one), every point of
    /// the plan's dimension with finite coordinates within ±5e99 (the chords then stay within ±1e100), `goal_of` a
    /// permutation (the identity for a labelled plan), a finite radius ≥ 0.
    pub fn try_new(parts: LinesPlanParts) -> Result<Self, PlanError> {
        check_numbers(&parts)?;
        if parts.method != "lines" {
            return Err(bad("method", format!("\"{}\" is not a straight-line plan's method", parts.method)));
        }
        if !(parts.dimension == 2 || parts.dimension == 3) {
            return Err(bad("dimension", format!("must be 2 or 3, got {}", parts.dimension)));
        }
        check_radius(parts.radius)?;
        let n = parts.start.len();
        if n == 0 {
            return Err(bad("start", "needs at least one agent".into()));
        }
        for (key, len) in [("goal", parts.goal.len()), ("goal_of", parts.goal_of.len())] {
            if len != n {
                return Err(bad(key, format!("has {len} entries but start has {n}")));
            }
        }
        for (key, points) in [("start", &parts.start), ("goal", &parts.goal)] {
            for (j, p) in points.iter().enumerate() {
                if p.len() != parts.dimension {
                    return Err(bad(
                        key,
                        format!("point {j} has {} coordinates, expected {}", p.len(), parts.dimension),
                    ));
                }
                // Half the readers' bound: the chords between points stay within it.
                if p.iter().any(|x| !(x.abs() <= 0.5 * MAX_COORDINATE)) {
                    return Err(bad(
                        key,
                        format!("point {j}: {p:?} is not finite numbers within ±{:e}", 0.5 * MAX_COORDINATE),
                    ));
                }
            }
        }
        let mut taken = vec![false; n];
        for (j, &g) in parts.goal_of.iter().enumerate() {
            if g >= n || taken[g] {
                return Err(bad("goal_of", format!("agent {j}: goal {g} is out of range or taken twice")));
            }
            taken[g] = true;
            if parts.lines.assignment == Assignment::Labelled && g != j {
                return Err(bad(
                    "goal_of",
                    format!("agent {j}: goal {g} in a labelled plan (agent i goes to goal i)"),
                ));
            }
        }
        if let Some(d) = &parts.detour {
            d.check().map_err(bad_data("detour"))?;
            if parts.dimension != 2 || d.path_knots != [0.0, 1.0] {
                return Err(bad("detour", "routes a planar plan whose lines run from s = 0 to s = 1".into()));
            }
        }
        Ok(LinesPlanFile(parts))
    }

    /// The start formation in D dimensions (`None` in another).
    pub fn start_points<const D: usize>(&self) -> Option<Vec<Point<D>>> {
        points_in(&self.start, self.dimension)
    }

    /// The goal set in D dimensions (`None` in another).
    pub fn goal_points<const D: usize>(&self) -> Option<Vec<Point<D>>> {
        points_in(&self.goal, self.dimension)
    }

    /// Every agent's line in D dimensions (`None` in another dimension).
    pub fn path<const D: usize>(&self) -> Option<HermitePath<D>> {
        let start = self.start_points::<D>()?;
        let goal = self.goal_points::<D>()?;
        let ends: Vec<Point<D>> = self.goal_of.iter().map(|&g| goal[g]).collect();
        self.detoured(HermitePath::straight_lines(&start, &ends).ok()?)
    }

    /// Lines moved onto the plan's route, if it has one.
    pub fn detoured<const D: usize>(&self, lines: HermitePath<D>) -> Option<HermitePath<D>> {
        match &self.detour {
            None => Some(lines),
            Some(d) => d.apply_in(&lines),
        }
    }
}

fn points_in<const D: usize>(points: &[Vec<f64>], dimension: usize) -> Option<Vec<Point<D>>> {
    (dimension == D).then(|| points.iter().map(|p| std::array::from_fn(|i| p[i])).collect())
}
