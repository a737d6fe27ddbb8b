//! What an agent computes on board from the shared plan and its own start alone: the
//! planner's half that a reader of the plan file needs when it rebuilds one agent's
//! motion as the agent would (a homotopy agent tracks its own root again; a
//! straight-line agent solves the assignment again; a continuum agent applies the map).

use crate::homotopy::{self, ChainLeg, SharedChain, SharedPlan};
use crate::plan::sections::WaypointsSection;
use crate::plan::{
    cast_path, cast_points, AgentMotion, AgentSpec, AnyPlan, Assignment, ContinuumPlanFile, HomotopyPlanFile, HomotopyPlanParts,
    LinesPlanFile, PlanError, PlanMotion, UseError,
};
use formshift_motion::lift::lift_agent;
use formshift_motion::path::{GroupPath, HermitePath, Point};

/// The data an agent needs from a homotopy plan bent by γ (`None` for a waypoint plan).
pub fn shared_plan(plan: &HomotopyPlanParts) -> Option<SharedPlan> {
    plan.homotopy.as_ref().map(|h| SharedPlan {
        gamma: h.gamma,
        normalisation: h.normalisation.into(),
        mu_knots: h.mu_knots.clone(),
        speed_factors: h.speed_factors.clone(),
        sigma_knots: plan.deformation_knots().to_vec(),
        start: plan.start.clone(),
        goal: plan.goal.clone(),
        translation: h.translation.map(Into::into),
        tracking: h.tracking.into(),
    })
}

/// The data an agent needs from a waypoint plan.
pub fn shared_chain(chain: &WaypointsSection) -> SharedChain {
    SharedChain {
        formations: chain.formations.clone(),
        legs: chain
            .legs
            .iter()
            .map(|leg| ChainLeg {
                normalisation: leg.normalisation.into(),
                window: leg.window,
            })
            .collect(),
        samples_per_leg: chain.samples_per_leg,
    }
}

/// One agent's motion, computed as the agent would on board: from the shared part of
/// the plan and its own start alone (a homotopy agent tracks its own root again; a
/// continuum agent applies the map to its start).
pub fn agent_motion<const D: usize>(plan_file: &AnyPlan, who: AgentSpec<D>) -> Result<AgentMotion<D>, UseError> {
    plan_file.check_dimension(D)?;
    match (plan_file, who) {
        (AnyPlan::Homotopy(plan), AgentSpec::Index(index)) => homotopy_agent(plan, index),
        (AnyPlan::Lines(plan), AgentSpec::Index(index)) => lines_agent(plan, index),
        (AnyPlan::Continuum(plan), AgentSpec::At { start, index }) => continuum_agent(plan, start, index),
        (_, AgentSpec::Index(_)) => Err(UseError::StartNeeded {
            method: plan_file.method().to_string(),
        }),
        (_, AgentSpec::At { .. }) => Err(UseError::StartNotNeeded {
            method: plan_file.method().to_string(),
        }),
    }
}

/// A homotopy agent: its own root tracked again (or through the waypoint chain's legs),
/// moved onto the group's route, and lifted into space by the map in 3-D.
fn homotopy_agent<const D: usize>(plan: &HomotopyPlanFile, index: usize) -> Result<AgentMotion<D>, UseError> {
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
            let mine = homotopy::chain_agent_path(&shared_chain(chain), index).map_err(own_error)?;
            let how = format!(
                "its own root tracked through {} legs between the {} shared formations, {} O(n) passes",
                chain.legs.len(),
                chain.formations.len(),
                mine.newton_iterations
            );
            (mine, how)
        }
        None => {
            let shared = shared_plan(plan).ok_or_else(|| {
                UseError::Plan(PlanError::Inconsistent {
                    key: "homotopy".into(),
                    message: format!("missing: a \"{}\" plan needs its homotopy section", plan.method),
                })
            })?;
            let mine = homotopy::agent_path(&shared, index).map_err(own_error)?;
            let how = match shared.tracking {
                homotopy::Tracking::PerRoot => "its own root tracked again step by step, as the planner did",
                homotopy::Tracking::Joint => "its root converged at each knot",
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
            let (mut p, mut d) = lift_agent(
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

/// A straight-line agent: the assignment solved again on board, then its own line on
/// the group's route.
fn lines_agent<const D: usize>(plan: &LinesPlanFile, index: usize) -> Result<AgentMotion<D>, UseError> {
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
    let (own_goal, path) = crate::lines::agent_line(&start, &goal, assignment.into(), index).map_err(|e| UseError::Agent {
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
        Assignment::Optimal => {
            format!("the optimal assignment of {n} agents solved again on board, then its own straight line")
        }
        Assignment::Labelled => "its own goal by its index, then its own straight line".to_string(),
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

/// A continuum agent: the shared map applied to its own start.
fn continuum_agent<const D: usize>(plan: &ContinuumPlanFile, start: Point<D>, index: Option<usize>) -> Result<AgentMotion<D>, UseError> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::run;
    use crate::plan::UseError;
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
            let mine = agent_motion::<2>(&plan, AgentSpec::Index(k)).expect("the agent's own path");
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
            agent_motion::<2>(&plan, AgentSpec::Index(4)),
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
        let mine = agent_motion::<2>(
            &plan,
            AgentSpec::At {
                start: [0.5, 0.5],
                index: None,
            },
        )
        .expect("any start");
        assert!(
            (mine.end[0] - 2.0).abs() < 1e-9 && (mine.end[1] - 3.5).abs() < 1e-9,
            "{:?}",
            mine.end
        );
        assert!(matches!(
            agent_motion::<2>(&plan, AgentSpec::Index(0)),
            Err(UseError::StartNeeded { .. })
        ));
    }
}
