//! What every reader of a plan needs, whatever planner made it: the group's motion in
//! D dimensions (for the verifier, CSV, pictures and unicycle tracking) and one agent's
//! own motion computed from the shared plan (for `formshift agent`).
//!
//! It reads the file's data and the motion crate alone. An agent's own motion needs the
//! planner's on-board half (a homotopy agent tracks its own root), so it is computed in
//! the `formshift` crate and handed back as an [`AgentMotion`].

use crate::{AnyPlan, PlanError};
use formshift_motion::affine::{AffineFormation, AffineMap};
use formshift_motion::path::{GroupPath, HermitePath, Point};
use formshift_motion::timing::TimeLaw;
use formshift_verify::{Extremum, Trajectories};

/// Why a plan cannot be used as asked.
#[derive(Clone, Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum UseError {
    /// The plan is in another dimension than the one asked for.
    #[error("dimension: the plan is {plan}-D, not {asked}-D")]
    Dimension {
        /// The plan's dimension.
        plan: usize,
        /// The dimension asked for.
        asked: usize,
    },
    /// The plan holds no start formation (a continuum map fits any) and none was given.
    #[error("a {method} plan holds no agent positions (it is the map alone)")]
    StartNeeded {
        /// The plan's method.
        method: String,
    },
    /// The plan holds every start position, and another was given.
    #[error("a {method} plan holds every start position: no start formation is needed")]
    StartNotNeeded {
        /// The plan's method.
        method: String,
    },
    /// No such agent.
    #[error("--index: agent {index} is out of range: the plan has {agents} agents (0 to {})", .agents.saturating_sub(1))]
    NoSuchAgent {
        /// The index asked for.
        index: usize,
        /// The number of agents.
        agents: usize,
    },
    /// The plan's own data is inconsistent.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The agent could not compute its own path from the shared plan.
    #[error("agent {index}: {message}")]
    Agent {
        /// The agent.
        index: usize,
        /// What went wrong.
        message: String,
    },
}

/// A plan's group motion in s, and the time law that runs it.
#[derive(Clone, Debug)]
pub enum PlanMotion<const D: usize> {
    /// Every agent's path, as the plan file holds it (homotopy plans).
    Path {
        /// The paths in s.
        path: HermitePath<D>,
        /// The time law.
        law: TimeLaw,
    },
    /// A map applied to a formation (continuum plans).
    Affine {
        /// x(s) = Q(s) X + b(s).
        map: AffineMap<D>,
        /// The formation X.
        start: Vec<Point<D>>,
        /// The time law.
        law: TimeLaw,
    },
}

impl<const D: usize> PlanMotion<D> {
    /// The time law.
    pub fn law(&self) -> &TimeLaw {
        match self {
            PlanMotion::Path { law, .. } | PlanMotion::Affine { law, .. } => law,
        }
    }

    /// The positions at s = 1, in agent order.
    pub fn final_positions(&self) -> Vec<Point<D>> {
        (0..self.agent_count()).map(|j| self.position(j, 1.0)).collect()
    }

    /// The verifier's certified bounds on speed and acceleration under `law` (this
    /// motion's own law is not used).
    pub fn motion_bounds(&self, law: &TimeLaw) -> (Extremum, Extremum) {
        match self {
            PlanMotion::Path { path, .. } => formshift_verify::motion_bounds(path, law),
            PlanMotion::Affine { map, start, .. } => formshift_verify::affine_motion_bounds(map, start, law),
        }
    }

    /// The same motion run by another time law.
    pub fn with_law(self, law: TimeLaw) -> Self {
        match self {
            PlanMotion::Path { path, .. } => PlanMotion::Path { path, law },
            PlanMotion::Affine { map, start, .. } => PlanMotion::Affine { map, start, law },
        }
    }

    /// The motion as the verifier takes it.
    pub fn into_trajectories(self) -> Trajectories<D> {
        match self {
            PlanMotion::Path { path, law } => Trajectories::Planned { path, law },
            PlanMotion::Affine { map, start, law } => Trajectories::Affine { map, start, law },
        }
    }

    fn with<R>(&self, f: impl FnOnce(&dyn GroupPath<D>) -> R) -> R {
        match self {
            PlanMotion::Path { path, .. } => f(path),
            PlanMotion::Affine { map, start, .. } => f(&AffineFormation { map, start }),
        }
    }
}

impl<const D: usize> GroupPath<D> for PlanMotion<D> {
    fn agent_count(&self) -> usize {
        match self {
            PlanMotion::Path { path, .. } => path.agents(),
            PlanMotion::Affine { start, .. } => start.len(),
        }
    }

    fn position(&self, agent: usize, s: f64) -> Point<D> {
        self.with(|p| p.position(agent, s))
    }

    fn velocity(&self, agent: usize, s: f64) -> Point<D> {
        self.with(|p| p.velocity(agent, s))
    }

    fn acceleration(&self, agent: usize, s: f64) -> Point<D> {
        self.with(|p| p.acceleration(agent, s))
    }

    fn breakpoints(&self) -> Vec<f64> {
        self.with(|p| p.breakpoints())
    }

    fn derivatives_into(&self, s: f64, out: &mut Vec<(Point<D>, Point<D>)>) {
        self.with(|p| p.derivatives_into(s, out))
    }
}

/// Which agent computes its own motion.
#[derive(Clone, Debug, PartialEq)]
pub enum AgentSpec<const D: usize> {
    /// Agent `index` of the plan's own start formation (plans that hold one).
    Index(usize),
    /// An agent at this start point (plans that hold no formation: the map applies to
    /// any start), with its index in the user's formation if it has one.
    At {
        /// Its start.
        start: Point<D>,
        /// Its index, if known.
        index: Option<usize>,
    },
}

/// One agent's motion, computed from the shared plan and its own start alone.
#[derive(Clone, Debug)]
pub struct AgentMotion<const D: usize> {
    /// The agent's index, if known.
    pub index: Option<usize>,
    /// Its start.
    pub start: Point<D>,
    /// Where it ends (s = 1).
    pub end: Point<D>,
    /// The goal point it reaches, when the plan has a goal set.
    pub goal: Option<usize>,
    /// Its own motion: a group of one agent.
    pub motion: PlanMotion<D>,
    /// How the motion was computed, in a few words.
    pub how: String,
    /// The largest distance from the centralised plan's path at the plan's knots, when
    /// the plan holds every agent's path.
    pub deviation: Option<f64>,
    /// The goal point the centralised plan gives the agent, when the plan holds an
    /// assignment: the agent's own `goal` must equal it.
    pub planned_goal: Option<usize>,
}

impl AnyPlan {
    /// The planner that made it.
    pub fn method(&self) -> &str {
        match self {
            AnyPlan::Homotopy(p) => &p.method,
            AnyPlan::Continuum(p) => &p.method,
            AnyPlan::Lines(p) => &p.method,
        }
    }

    /// The scenario's name.
    pub fn name(&self) -> &str {
        match self {
            AnyPlan::Homotopy(p) => &p.name,
            AnyPlan::Continuum(p) => &p.name,
            AnyPlan::Lines(p) => &p.name,
        }
    }

    /// 2 or 3.
    pub fn dimension(&self) -> usize {
        match self {
            AnyPlan::Homotopy(p) => p.dimension,
            AnyPlan::Continuum(p) => p.dimension,
            AnyPlan::Lines(p) => p.dimension,
        }
    }

    /// The agent radius the plan was made and checked for.
    pub fn radius(&self) -> f64 {
        match self {
            AnyPlan::Homotopy(p) => p.radius,
            AnyPlan::Continuum(p) => p.radius,
            AnyPlan::Lines(p) => p.radius,
        }
    }

    /// The time law.
    pub fn time_law(&self) -> &TimeLaw {
        match self {
            AnyPlan::Homotopy(p) => &p.time_law,
            AnyPlan::Continuum(p) => &p.time_law,
            AnyPlan::Lines(p) => &p.time_law,
        }
    }

    /// The time-optimal law's figures (its limits among them), when the plan was timed
    /// under `[limits]`.
    pub fn timing(&self) -> Option<&formshift_motion::timing::optimal::TimingReport> {
        match self {
            AnyPlan::Homotopy(p) => p.timing.as_ref(),
            AnyPlan::Continuum(p) => p.timing.as_ref(),
            AnyPlan::Lines(p) => p.timing.as_ref(),
        }
    }

    /// Whether the plan holds its start formation (else the user gives it: a map fits any).
    pub fn holds_start(&self) -> bool {
        matches!(self, AnyPlan::Homotopy(_) | AnyPlan::Lines(_))
    }

    /// The number of agents it was made and verified for.
    pub fn agents(&self) -> usize {
        match self {
            AnyPlan::Homotopy(p) => p.start.len(),
            AnyPlan::Continuum(p) => p.agents,
            AnyPlan::Lines(p) => p.start.len(),
        }
    }

    /// The goal set the plan reaches, if it holds one, in D dimensions.
    pub fn goal_set<const D: usize>(&self) -> Option<Vec<Point<D>>> {
        match self {
            AnyPlan::Homotopy(p) => match &p.spatial {
                Some(space) => cast_points(&space.goal),
                None => cast_points(&p.goal),
            },
            AnyPlan::Continuum(_) => None,
            AnyPlan::Lines(p) => p.goal_points::<D>(),
        }
    }

    /// The group's motion in D dimensions. `start` is the start formation for a plan
    /// that holds none ([`AnyPlan::holds_start`]), `None` for one that does.
    pub fn motion<const D: usize>(&self, start: Option<Vec<Point<D>>>) -> Result<PlanMotion<D>, UseError> {
        self.check_dimension(D)?;
        match (self, start) {
            (AnyPlan::Homotopy(p), None) => {
                let path = match p.space_path() {
                    Some(space) => cast_path(&space),
                    None if p.spatial.is_some() => {
                        return Err(UseError::Plan(PlanError::Inconsistent {
                            key: "spatial".into(),
                            message: "the plane's path does not lift to a valid path in space".into(),
                        }))
                    }
                    None => cast_path(&p.path),
                };
                Ok(PlanMotion::Path {
                    path: path.ok_or(UseError::Dimension {
                        plan: p.dimension,
                        asked: D,
                    })?,
                    law: p.time_law.clone(),
                })
            }
            (AnyPlan::Lines(p), None) => Ok(PlanMotion::Path {
                path: p.path::<D>().ok_or(UseError::Dimension {
                    plan: p.dimension,
                    asked: D,
                })?,
                law: p.time_law.clone(),
            }),
            // Any formation can use a map: the verifier checks the one given.
            (AnyPlan::Continuum(p), Some(start)) => Ok(PlanMotion::Affine {
                map: p.affine_map::<D>()?,
                start,
                law: p.time_law.clone(),
            }),
            (_, Some(_)) => Err(UseError::StartNotNeeded {
                method: self.method().to_string(),
            }),
            (_, None) => Err(UseError::StartNeeded {
                method: self.method().to_string(),
            }),
        }
    }

    /// An error unless the plan is `asked`-D.
    pub fn check_dimension(&self, asked: usize) -> Result<(), UseError> {
        if self.dimension() == asked {
            Ok(())
        } else {
            Err(UseError::Dimension {
                plan: self.dimension(),
                asked,
            })
        }
    }
}

/// Points of dimension A as dimension B, if A = B.
pub fn cast_points<const A: usize, const B: usize>(points: &[Point<A>]) -> Option<Vec<Point<B>>> {
    (A == B).then(|| points.iter().map(|p| std::array::from_fn(|i| p[i])).collect())
}

/// A path of dimension A as dimension B, if A = B.
pub fn cast_path<const A: usize, const B: usize>(path: &HermitePath<A>) -> Option<HermitePath<B>> {
    let positions = cast_points(path.positions())?;
    let derivatives = cast_points(path.derivatives())?;
    HermitePath::try_new(path.knots().to_vec(), path.agents(), positions, derivatives).ok()
}
