//! What every reader of a plan needs, whatever planner made it: the group's motion in
//! D dimensions (for the verifier, CSV, pictures and unicycle tracking) and one agent's
//! own motion computed from the shared plan (for `formshift agent`).
//!
//! This is the one place that knows which plan kinds exist: a new planner adds its
//! variant to [`AnyPlan`] and its arms here, and every command works with it.

use super::{AnyPlan, PlanError};
use crate::affine::AffineMap;
use crate::continuum::AffineFormation;
use crate::geometry::Point;
use crate::homotopy::{self, Tracking};
use crate::path::{GroupPath, HermitePath};
use crate::timing::TimeLaw;
use crate::verify::{Extremum, Trajectories};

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
            PlanMotion::Path { path, .. } => crate::verify::motion_bounds(path, law),
            PlanMotion::Affine { map, start, .. } => crate::verify::affine_motion_bounds(map, start, law),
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

    /// The smallest distance between two agents' centres over the motion, as certified
    /// at planning time, if it was.
    pub fn certified_separation(&self) -> Option<f64> {
        match self {
            AnyPlan::Homotopy(p) => p.summary.separation.as_ref().map(|s| s.min),
            AnyPlan::Continuum(p) => p.certificates.min_distance.as_ref().map(|d| d.value),
            AnyPlan::Lines(p) => p.summary.separation.as_ref().map(|s| s.min),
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

    /// One agent's motion, computed as the agent would on board: from the shared part
    /// of the plan and its own start alone (a homotopy agent tracks its own root again;
    /// a continuum agent applies the map to its start).
    pub fn agent_motion<const D: usize>(&self, who: AgentSpec<D>) -> Result<AgentMotion<D>, UseError> {
        self.check_dimension(D)?;
        match (self, who) {
            (AnyPlan::Homotopy(plan), AgentSpec::Index(index)) => {
                let n = plan.path.agents();
                let own_error = |e: homotopy::AgentError| match e {
                    homotopy::AgentError::NoSuchAgent { .. } => UseError::NoSuchAgent { index, agents: n },
                    _ => UseError::Agent {
                        index,
                        message: e.to_string(),
                    },
                };
                let (mine, mut how) = match &plan.waypoints {
                    Some(chain) => {
                        let mine = homotopy::chain_agent_path(chain, index).map_err(own_error)?;
                        let how = format!(
                            "its own root tracked through {} legs between the {} shared formations, {} O(n) passes",
                            chain.legs.len(),
                            chain.formations.len(),
                            mine.newton_iterations
                        );
                        (mine, how)
                    }
                    None => {
                        let shared = plan.shared().ok_or_else(|| {
                            UseError::Plan(PlanError::Inconsistent {
                                key: "homotopy".into(),
                                message: format!("missing: a \"{}\" plan needs its homotopy section", plan.method),
                            })
                        })?;
                        let mine = homotopy::agent_path(&shared, index).map_err(own_error)?;
                        let how = match shared.tracking {
                            Tracking::PerRoot => "its own root tracked again step by step, as the planner did",
                            Tracking::Joint => "its root converged at each knot",
                        };
                        let how = format!(
                            "{} knots, {} O(n) corrector iterations ({how})",
                            mine.knots.len(),
                            mine.newton_iterations
                        );
                        (mine, how)
                    }
                };
                let mut mine = mine;
                if let Some(detour) = &plan.detour {
                    let (knots, positions, derivatives) =
                        detour
                            .apply_at(&mine.knots, &mine.positions, &mine.derivatives)
                            .ok_or_else(|| UseError::Agent {
                                index,
                                message: "its own path's knots are not the detour's path_knots".into(),
                            })?;
                    (mine.knots, mine.positions, mine.derivatives) = (knots, positions, derivatives);
                    if detour.relative {
                        // Its own start and goal, exactly (the frame's sum rounds them).
                        let last = mine.positions.len() - 1;
                        mine.positions[0] = plan.start[index];
                        mine.positions[last] = plan.goal.get(mine.goal).copied().ok_or(UseError::Agent {
                            index,
                            message: "its goal index is out of range".into(),
                        })?;
                    }
                }
                let goal = mine.goal;
                let dimension = UseError::Dimension {
                    plan: plan.dimension,
                    asked: D,
                };
                // In space: its own root's path lifted by the map, with its own depth.
                let (positions, derivatives, group): (Vec<Point<D>>, Vec<Point<D>>, HermitePath<D>) = match &plan.spatial {
                    Some(space) => {
                        let goal_point = space.goal.get(goal).ok_or(UseError::Agent {
                            index,
                            message: "its goal index is out of range".into(),
                        })?;
                        let (mut p, mut d) = homotopy::spatial::lift_agent(
                            &space.projection,
                            &space.projection.inverse(),
                            &mine.knots,
                            (&mine.positions, &mine.derivatives),
                            (&space.start[index], goal_point),
                            space.travel_frame().as_ref(),
                        );
                        how.push_str("; lifted into space by the map with its own depth");
                        if space.travel.is_some() {
                            how.push_str(", gathered into the flat travel formation and spread from it about the centroids");
                        }
                        // Its own path moved onto the sphere's route, as the group's.
                        if let Some(route) = &space.route {
                            how.push_str(&format!(
                                ", then moved onto the group's route ({} corners)",
                                route.points.len().saturating_sub(2)
                            ));
                            let knots;
                            (knots, p, d) = route.apply(&mine.knots, &p, &d);
                            mine.knots = knots;
                        }
                        let group = plan.space_path().ok_or(UseError::Plan(PlanError::Inconsistent {
                            key: "spatial".into(),
                            message: "the plane's path does not lift to a valid path in space".into(),
                        }))?;
                        (
                            cast_points(&p).ok_or(dimension.clone())?,
                            cast_points(&d).ok_or(dimension.clone())?,
                            cast_path(&group).ok_or(dimension.clone())?,
                        )
                    }
                    None => (
                        cast_points(&mine.positions).ok_or(dimension.clone())?,
                        cast_points(&mine.derivatives).ok_or(dimension.clone())?,
                        cast_path(&plan.path).ok_or(dimension.clone())?,
                    ),
                };
                let deviation = positions
                    .iter()
                    .enumerate()
                    .map(|(i, p)| {
                        let q = group.positions()[i * n + index];
                        p.iter().zip(&q).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt()
                    })
                    .fold(0.0, f64::max);
                let path = HermitePath::try_new(mine.knots, 1, positions, derivatives).map_err(|e| UseError::Agent {
                    index,
                    message: format!("its own path is not valid: {e}"),
                })?;
                let motion = PlanMotion::Path {
                    path,
                    law: plan.time_law.clone(),
                };
                Ok(AgentMotion {
                    index: Some(index),
                    start: motion.position(0, 0.0),
                    end: motion.position(0, 1.0),
                    goal: Some(goal),
                    motion,
                    how,
                    deviation: Some(deviation),
                    planned_goal: Some(plan.goal_of[index]),
                })
            }
            (AnyPlan::Lines(plan), AgentSpec::Index(index)) => {
                let n = plan.start.len();
                if index >= n {
                    return Err(UseError::NoSuchAgent { index, agents: n });
                }
                let dimension = UseError::Dimension {
                    plan: plan.dimension,
                    asked: D,
                };
                let (start, goal) = (
                    plan.start_points::<D>().ok_or(dimension.clone())?,
                    plan.goal_points::<D>().ok_or(dimension.clone())?,
                );
                let assignment = plan.lines.assignment;
                let (own_goal, path) = crate::lines::agent_line(&start, &goal, assignment, index).map_err(|e| UseError::Agent {
                    index,
                    message: e.to_string(),
                })?;
                // Its own line moved onto the shared route, as the group's.
                let path = plan.detoured(path).ok_or(dimension.clone())?;
                let group = plan.path::<D>().ok_or(dimension)?;
                let deviation = path
                    .knots()
                    .iter()
                    .map(|&s| {
                        let (p, q) = (path.position(0, s), group.position(index, s));
                        p.iter().zip(&q).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt()
                    })
                    .fold(0.0, f64::max);
                let how = match assignment {
                    crate::lines::Assignment::Optimal => {
                        format!("the optimal assignment of {n} agents solved again on board, then its own straight line")
                    }
                    crate::lines::Assignment::Labelled => "its own goal by its index, then its own straight line".to_string(),
                };
                let motion = PlanMotion::Path {
                    path,
                    law: plan.time_law.clone(),
                };
                Ok(AgentMotion {
                    index: Some(index),
                    start: start[index],
                    end: motion.position(0, 1.0),
                    goal: Some(own_goal),
                    motion,
                    how,
                    deviation: Some(deviation),
                    planned_goal: Some(plan.goal_of[index]),
                })
            }
            (AnyPlan::Continuum(plan), AgentSpec::At { start, index }) => {
                let motion = PlanMotion::Affine {
                    map: plan.affine_map::<D>()?,
                    start: vec![start],
                    law: plan.time_law.clone(),
                };
                Ok(AgentMotion {
                    index,
                    start,
                    end: motion.position(0, 1.0),
                    goal: None,
                    how: format!("the shared map ({} numbers) applied to its own start", plan.map.size()),
                    motion,
                    deviation: None,
                    planned_goal: None,
                })
            }
            (_, AgentSpec::Index(_)) => Err(UseError::StartNeeded {
                method: self.method().to_string(),
            }),
            (_, AgentSpec::At { .. }) => Err(UseError::StartNotNeeded {
                method: self.method().to_string(),
            }),
        }
    }

    fn check_dimension(&self, asked: usize) -> Result<(), UseError> {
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
fn cast_points<const A: usize, const B: usize>(points: &[Point<A>]) -> Option<Vec<Point<B>>> {
    (A == B).then(|| points.iter().map(|p| std::array::from_fn(|i| p[i])).collect())
}

/// A path of dimension A as dimension B, if A = B.
fn cast_path<const A: usize, const B: usize>(path: &HermitePath<A>) -> Option<HermitePath<B>> {
    let positions = cast_points(path.positions())?;
    let derivatives = cast_points(path.derivatives())?;
    HermitePath::try_new(path.knots().to_vec(), path.agents(), positions, derivatives).ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::run;
    use crate::scenario::{AnyScenario, Format};

    fn planned(text: &str) -> AnyPlan {
        let scenario = AnyScenario::parse(text, Format::Toml, "test.toml").expect("a valid scenario");
        let json = run(&scenario, &|_| {}).expect("plans").plan_json();
        AnyPlan::from_json(&json).expect("reads back")
    }

    const SQUARE: &str = "method = \"homotopy\"\nduration = 4.0\n[agents]\nstart = [[0, 0], [2, 0], [0, 2], [2, 2]]\ngoal = [[5, 5], [7, 5], [5, 7], [8, 8]]\n";
    const MIRROR: &str = "method = \"continuum\"\nduration = 2.0\n[agents]\nstart = [[0,0],[1,0],[0,1]]\n[continuum.transform]\nmatrix = [[2,0],[0,1]]\ntranslation = [1,3]\n";

    #[test]
    fn a_homotopy_agent_rebuilds_its_own_path_and_reaches_its_planned_goal() {
        let plan = planned(SQUARE);
        assert!(plan.holds_start());
        let group = plan.motion::<2>(None).expect("a 2-D motion");
        for k in 0..4 {
            let mine = plan.agent_motion::<2>(AgentSpec::Index(k)).expect("the agent's own path");
            assert_eq!(mine.goal, mine.planned_goal, "agent {k} reaches the goal the plan gives it");
            assert!(mine.deviation.expect("compared with the plan") < 1e-9, "agent {k}");
            for s in [0.0, 0.3, 0.77, 1.0] {
                let (p, q) = (mine.motion.position(0, s), group.position(k, s));
                assert!(
                    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt() < 1e-6,
                    "agent {k} at s = {s}: {p:?} vs {q:?}"
                );
            }
        }
        assert!(matches!(
            plan.agent_motion::<2>(AgentSpec::Index(4)),
            Err(UseError::NoSuchAgent { index: 4, agents: 4 })
        ));
        assert!(matches!(plan.motion::<3>(None), Err(UseError::Dimension { plan: 2, asked: 3 })));
        assert!(matches!(
            plan.motion::<2>(Some(vec![[0.0; 2]; 4])),
            Err(UseError::StartNotNeeded { .. })
        ));
    }

    #[test]
    fn a_continuum_agent_applies_the_map_to_its_own_start() {
        let plan = planned(MIRROR);
        assert!(!plan.holds_start());
        assert!(matches!(plan.motion::<2>(None), Err(UseError::StartNeeded { .. })));
        let group = plan.motion::<2>(Some(vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])).expect("a motion");
        let ends = group.final_positions();
        let expected = [[1.0, 3.0], [3.0, 3.0], [1.0, 4.0]];
        for (e, x) in ends.iter().zip(expected) {
            assert!((e[0] - x[0]).abs() < 1e-9 && (e[1] - x[1]).abs() < 1e-9, "{e:?} vs {x:?}");
        }
        let mine = plan
            .agent_motion::<2>(AgentSpec::At {
                start: [0.5, 0.5],
                index: None,
            })
            .expect("any start");
        assert!(
            (mine.end[0] - 2.0).abs() < 1e-9 && (mine.end[1] - 3.5).abs() < 1e-9,
            "{:?}",
            mine.end
        );
        assert!(matches!(
            plan.agent_motion::<2>(AgentSpec::Index(0)),
            Err(UseError::StartNeeded { .. })
        ));
    }
}
