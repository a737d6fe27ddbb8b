//! The straight-line pipeline: the assignment's lines, routed round obstacles in the
//! plane, timed, verified, filed.

use super::*;

/// A straight-line scenario in `D` dimensions planned, timed and verified.
#[derive(Clone, Debug)]
pub struct LinesOutcome<const D: usize> {
    /// The planner's output: the lines, the assignment and its figures.
    pub planned: LinesPlan<D>,
    /// The time law the plan runs with.
    pub law: TimeLaw,
    /// The time-optimal law's figures, under `[limits]`.
    pub timing: Option<TimingReport>,
    /// The verifier's report.
    pub report: Report,
    /// The planner's exact closest approach against the verifier's (none for one agent).
    pub agreement: Option<Agreement>,
    /// The plan file.
    pub file: LinesPlanFile,
    /// Seconds the planner took (without the time law and the verification).
    pub planning_seconds: f64,
}

/// [`run`] for a straight-line scenario in `D` dimensions.
pub fn plan_lines<const D: usize>(
    scenario: &LinesScenario,
    start: &[Point<D>],
    goal: &[Point<D>],
    progress: &dyn Fn(Stage),
) -> Result<LinesOutcome<D>, PipelineError> {
    progress(Stage::Planning);
    let started = std::time::Instant::now();
    let mut planned = lines::plan(start, goal, scenario.radius, scenario.assignment)?;
    // In the plane the group's lines can travel round obstacles as one disc: a common
    // translation moves no agent closer to another, so the lines' guarantees stand.
    let mut detour = None;
    let mut route = None;
    if D == 2 && !scenario.obstacles.is_empty() {
        let centroid = |p: &[Point<D>]| -> [f64; 2] {
            let c = homotopy::centroid(p);
            [c[0], c[1]]
        };
        let ends: Vec<Point<D>> = planned.goal_of.iter().map(|&g| goal[g]).collect();
        let (from, to) = (centroid(start), centroid(&ends));
        let planar = crate::path::HermitePath::<2>::try_new(
            planned.path.knots().to_vec(),
            planned.path.agents(),
            planned.path.positions().iter().map(|p| [p[0], p[1]]).collect(),
            planned.path.derivatives().iter().map(|p| [p[0], p[1]]).collect(),
        )
        .expect("the same path in the plane");
        let (tight, _) = crate::route::tight_radius(&planar, from, to);
        let routed = crate::route::route_group(
            &planar,
            from,
            to,
            &scenario.obstacles,
            scenario.radius + scenario.clearance,
            tight,
            None,
        )?;
        if let Some(d) = &routed.detour {
            planned.path = d.apply_in(&planned.path).expect("a planar path");
        }
        detour = routed.detour;
        route = Some(routed.report);
    }
    let planning_seconds = started.elapsed().as_secs_f64();
    let judged = Judged::new(
        (&scenario.time_law, scenario.limits.as_ref()),
        scenario.radius,
        Some(goal.to_vec()),
        (&scenario.obstacles, scenario.clearance),
    );
    let (law, timing, report) = time_and_verify_path(&planned.path, None, judged, progress)?;
    let agreement = planned.closest.and_then(|c| agreement_with(c.distance, &report));
    let file = LinesPlanFile::try_new(LinesPlanParts {
        format: PLAN_FORMAT.into(),
        version: PLAN_VERSION,
        name: scenario.name.clone(),
        method: "lines".into(),
        dimension: D,
        time_law: law.clone(),
        radius: scenario.radius,
        start: start.iter().map(|p| p.to_vec()).collect(),
        goal: goal.iter().map(|p| p.to_vec()).collect(),
        goal_of: planned.goal_of.clone(),
        lines: LinesSection {
            assignment: planned.assignment.into(),
            cost: planned.cost,
            length: planned.length,
            capt: planned.capt.into(),
            closest: planned.closest.map(Into::into),
            route: route.as_ref().map(Into::into),
        },
        detour,
        timing: timing.clone(),
        summary: (&report).into(),
    })?;
    Ok(LinesOutcome {
        planned,
        law,
        timing,
        report,
        agreement,
        file,
        planning_seconds,
    })
}
