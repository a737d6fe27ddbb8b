//! The verifier's report at planning time, as the plan file keeps it: the file's own
//! copy of `formshift_verify::Report`, so that a change in the verifier is not a silent
//! change of the format.

use formshift_verify as verify;
use serde::{Deserialize, Serialize};

/// Certified minimum clearance between the agents and the obstacles.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Clearance {
    /// Certified lower bound.
    pub min: f64,
    /// A gap actually attained (an upper bound on the minimum).
    pub attained: f64,
    /// Time at which `attained` occurs.
    pub at_t: f64,
    /// The agent.
    pub agent: usize,
    /// The obstacle, by its index in the scenario.
    pub obstacle: usize,
}

/// Certified minimum pairwise distance over continuous time.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Separation {
    /// Certified lower bound.
    pub min: f64,
    /// A distance actually attained (an upper bound on the minimum).
    pub attained: f64,
    /// Time at which `attained` occurs.
    pub at_t: f64,
    /// The two agents.
    pub agents: (usize, usize),
}

/// A maximum over agents and continuous time.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Extremum {
    /// Upper bound (certified for planned trajectories).
    pub bound: f64,
    /// A value actually attained.
    pub attained: f64,
    /// Agent attaining it.
    pub agent: usize,
    /// Time at which it is attained.
    pub at_t: f64,
}

/// How speed and acceleration were obtained.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum MotionBasis {
    /// Certified bounds over continuous time on the piecewise cubic path.
    Certified,
    /// Straight lines between samples.
    PiecewiseLinear,
}

/// Whether the final positions are the goal set.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GoalCheck {
    /// Largest distance from a final position to its matched goal point.
    pub max_error: f64,
    /// The tolerance used.
    pub tolerance: f64,
    /// Every goal point is matched by exactly one agent within tolerance.
    pub reached: bool,
    /// Agents not matched to a free goal point within tolerance.
    pub unmatched: Vec<usize>,
}

/// What the verifier certified when the plan was made.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Summary {
    /// Number of agents.
    pub agents: usize,
    /// Duration in seconds.
    pub duration: f64,
    /// Minimum separation over [0, T]; `null` for a single agent.
    pub separation: Option<Separation>,
    /// Closest pair distance at t = 0.
    pub start_separation: Option<f64>,
    /// Closest pair distance at t = T.
    pub end_separation: Option<f64>,
    /// Maximum speed.
    pub speed: Extremum,
    /// Maximum acceleration.
    pub acceleration: Extremum,
    /// How speed and acceleration were computed.
    pub motion_basis: MotionBasis,
    /// Goal check, if a goal set was given.
    pub goal: Option<GoalCheck>,
    /// Agent radius checked against.
    pub radius: f64,
    /// Clearance from the obstacles; absent without obstacles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance: Option<Clearance>,
    /// The gap required between an agent and an obstacle (absent: 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub required_clearance: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl From<&verify::Extremum> for Extremum {
    fn from(e: &verify::Extremum) -> Self {
        Extremum {
            bound: e.bound,
            attained: e.attained,
            agent: e.agent,
            at_t: e.at_t,
        }
    }
}

impl From<&verify::Report> for Summary {
    fn from(r: &verify::Report) -> Self {
        Summary {
            agents: r.agents,
            duration: r.duration,
            separation: r.separation.as_ref().map(|s| Separation {
                min: s.min,
                attained: s.attained,
                at_t: s.at_t,
                agents: s.agents,
            }),
            start_separation: r.start_separation,
            end_separation: r.end_separation,
            speed: (&r.speed).into(),
            acceleration: (&r.acceleration).into(),
            motion_basis: match r.motion_basis {
                verify::MotionBasis::Certified => MotionBasis::Certified,
                verify::MotionBasis::PiecewiseLinear => MotionBasis::PiecewiseLinear,
            },
            goal: r.goal.as_ref().map(|g| GoalCheck {
                max_error: g.max_error,
                tolerance: g.tolerance,
                reached: g.reached,
                unmatched: g.unmatched.clone(),
            }),
            radius: r.radius,
            clearance: r.clearance.as_ref().map(|c| Clearance {
                min: c.min,
                attained: c.attained,
                at_t: c.at_t,
                agent: c.agent,
                obstacle: c.obstacle,
            }),
            required_clearance: r.required_clearance,
        }
    }
}
