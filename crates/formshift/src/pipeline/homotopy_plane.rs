//! The homotopy pipeline in the plane: the family (or γ) chosen, timed, verified, filed.

use super::*;

/// A homotopy scenario planned, timed and verified.
#[derive(Clone, Debug)]
pub struct HomotopyOutcome {
    /// The planner's output: paths, shared plan, candidates, statistics.
    pub planned: HomotopyPlan,
    /// The time law the plan runs with.
    pub law: TimeLaw,
    /// The time-optimal law's figures, under `[limits]`.
    pub timing: Option<TimingReport>,
    /// The verifier's report.
    pub report: Report,
    /// The plan file.
    pub file: HomotopyPlanFile,
    /// Seconds the planner took (without the time law and the verification).
    pub planning_seconds: f64,
    /// With `path = "auto"`: each family's figures, and which was chosen.
    pub families: Vec<FamilyFigures>,
}

/// `path = "auto"` in the plane ([`choice::choose_family`]), timed under the scenario's
/// limits by the pipeline's law.
pub(super) fn choose_in_plane(
    scenario: &HomotopyScenario,
    options: &HomotopyOptions,
    progress: &dyn Fn(Stage),
) -> Result<(HomotopyPlan, Vec<FamilyFigures>, Option<TimedLaw>), HomotopyError> {
    choice::choose_family(
        &family_choice(scenario.start.len(), scenario.radius, &scenario.time_law, scenario.limits.as_ref()),
        |path, outpace_length| {
            homotopy::plan(
                &scenario.start,
                &scenario.goal,
                &HomotopyOptions {
                    path,
                    outpace_length,
                    ..options.clone()
                },
            )
        },
        |p: &HomotopyPlan| {
            (
                &p.path,
                p.chosen.separation.unwrap_or(0.0),
                p.chosen.length,
                (choice::stopped_early(&p.candidates), p.candidates.len()),
            )
        },
        |group| timed(group, &scenario.time_law, scenario.limits.as_ref(), progress).ok(),
    )
}

/// [`run`] for a homotopy scenario.
pub fn plan_homotopy(scenario: &HomotopyScenario, progress: &dyn Fn(Stage)) -> Result<HomotopyOutcome, PipelineError> {
    progress(Stage::Planning);
    let started = std::time::Instant::now();
    let options = scenario.homotopy.options();
    let (mut planned, families, mut law) = match options.path {
        PathFamily::Auto => choose_in_plane(scenario, &options, progress)?,
        _ => (homotopy::plan(&scenario.start, &scenario.goal, &options)?, Vec::new(), None),
    };
    // The deformation is planned apart from the obstacles; its bounding disc then
    // travels among them and the group follows (its law is found again).
    let had_obstacles = !scenario.obstacles.is_empty();
    let travel = |forced_by: &crate::route::NoGroupRoute| {
        homotopy::obstacles::plan_travel(
            &scenario.start,
            &scenario.goal,
            &scenario.obstacles,
            scenario.radius,
            scenario.clearance,
            forced_by,
        )
    };
    match homotopy::obstacles::route_around(
        &mut planned,
        &scenario.start,
        &scenario.goal,
        scenario.homotopy.frame,
        &scenario.obstacles,
        scenario.radius,
        scenario.clearance,
    ) {
        Ok(()) => {
            // A long way round for the whole deformation's disc: a compact formation
            // through the straighter passage may be shorter; the shorter route is kept.
            let route = planned.disc.as_ref().and_then(|d| d.route.clone());
            if let Some(r) = route.filter(|r| r.route_length > TRAVEL_DETOUR_RATIO * r.straight_length) {
                let forced_by = crate::route::NoGroupRoute {
                    reason: crate::route::RouteError::Longer {
                        length: r.route_length,
                        straight: r.straight_length,
                    },
                    disc: r.disc_radius,
                    tight: planned.disc.as_ref().map_or(0.0, |d| d.tight_radius),
                    fujiwara: planned.disc.as_ref().and_then(|d| d.fujiwara_radius),
                    widest: r.disc_radius,
                    compact: None,
                };
                if let Ok(travel) = travel(&forced_by) {
                    let length = |p: &HomotopyPlan| {
                        p.disc
                            .as_ref()
                            .and_then(|d| d.route.as_ref())
                            .map_or(f64::INFINITY, |r| r.route_length)
                    };
                    // Only a much shorter way is worth gathering the group for.
                    if length(&travel) * TRAVEL_DETOUR_RATIO < length(&planned) {
                        planned = travel;
                    }
                }
            }
        }
        // The whole deformation's disc is too wide for every passage: the group
        // gathers into a compact formation, travels, and spreads into the goal.
        Err(HomotopyError::Obstacles(forced_by)) => {
            planned = travel(&forced_by).map_err(|e| match e {
                HomotopyError::Obstacles(travel) => HomotopyError::Obstacles(crate::route::NoGroupRoute {
                    reason: travel.reason,
                    compact: Some(travel.disc),
                    ..forced_by
                }),
                other => other,
            })?;
        }
        Err(e) => return Err(e.into()),
    }
    if had_obstacles {
        law = None;
    }
    let planning_seconds = started.elapsed().as_secs_f64();
    let judged = Judged::new(
        (&scenario.time_law, scenario.limits.as_ref()),
        scenario.radius,
        Some(scenario.goal.clone()),
        (&scenario.obstacles, scenario.clearance),
    );
    let (law, timing, report) = time_and_verify_path(&planned.path, law, judged, progress)?;
    let file = HomotopyPlanFile::try_new(homotopy_plan_parts(scenario, &planned, &law, timing.clone(), &report))?;
    Ok(HomotopyOutcome {
        planned,
        law,
        timing,
        report,
        file,
        planning_seconds,
        families,
    })
}

pub(super) fn homotopy_plan_parts(
    scenario: &HomotopyScenario,
    planned: &HomotopyPlan,
    law: &TimeLaw,
    timing: Option<TimingReport>,
    summary: &Report,
) -> HomotopyPlanParts {
    HomotopyPlanParts {
        format: PLAN_FORMAT.into(),
        version: PLAN_VERSION,
        name: scenario.name.clone(),
        method: "homotopy".into(),
        dimension: 2,
        time_law: law.clone(),
        radius: scenario.radius,
        start: scenario.start.clone(),
        goal: scenario.goal.clone(),
        goal_of: planned.goal_of.clone(),
        homotopy: planned.chain.is_none().then(|| crate::into_plan::homotopy_section(planned)),
        waypoints: planned.chain.as_ref().map(Into::into),
        spatial: None,
        detour: planned.detour.clone(),
        disc: planned.disc.as_ref().map(Into::into),
        path: planned.path.clone(),
        timing,
        summary: summary.into(),
    }
}
