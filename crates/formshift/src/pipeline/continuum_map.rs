//! The continuum pipeline: the map, timed, verified against its own certificates, filed.

use super::*;

/// A continuum scenario in `D` dimensions planned, timed and verified.
#[derive(Clone, Debug)]
pub struct ContinuumOutcome<const D: usize> {
    /// The planner's output: the map, its law and its certificates.
    pub planned: ContinuumPlan<D>,
    /// The time-optimal law's figures, under `[limits]`.
    pub timing: Option<TimingReport>,
    /// The verifier's report.
    pub report: Report,
    /// The planner's closest approach against the verifier's (none for one agent).
    pub agreement: Option<Agreement>,
    /// The plan file.
    pub file: ContinuumPlanFile,
    /// Seconds the planner took, the time law included, without the verification.
    pub planning_seconds: f64,
    /// Among obstacles: the chain of box poses and how it was found.
    pub boxes: Option<continuum::boxes::BoxReport>,
}

/// [`run`] for a continuum scenario in `D` dimensions.
pub fn plan_continuum<const D: usize>(
    scenario: &ContinuumScenario,
    setup: &ContinuumSetup<D>,
    progress: &dyn Fn(Stage),
) -> Result<ContinuumOutcome<D>, PipelineError> {
    progress(Stage::Planning);
    let started = std::time::Instant::now();
    let options = ContinuumOptions {
        map: setup.map,
        radius: scenario.radius,
        ..Default::default()
    };
    let among = !scenario.obstacles.is_empty() || setup.boxes.is_some();
    let (mut planned, boxes) = if among {
        let source = match &setup.boxes {
            Some(placed) => continuum::boxes::BoxSource::Placed(placed.clone()),
            None => continuum::boxes::BoxSource::Roadmap(scenario.roadmap),
        };
        let (p, report) = continuum::plan_among(
            &setup.start,
            &setup.goal,
            scenario.time_law.clone(),
            &options,
            &scenario.obstacles,
            scenario.clearance,
            &source,
        )?;
        (p, Some(report))
    } else {
        (
            continuum::plan(&setup.start, &setup.goal, scenario.time_law.clone(), &options)?,
            None,
        )
    };
    let planning_seconds = started.elapsed().as_secs_f64();
    let formation = AffineFormation {
        map: &planned.map,
        start: &setup.start,
    };
    // Without limits the law is the planner's (the scenario's).
    let planned_law = planned.law.clone();
    let judged = Judged::new(
        (&planned_law, scenario.limits.as_ref()),
        scenario.radius,
        setup.goal_positions(),
        (&scenario.obstacles, scenario.clearance),
    );
    let (law, timing, report) = time_and_verify(
        &formation,
        |law| {
            let (v, a) = affine_motion_bounds(&planned.map, &setup.start, law);
            (v.bound, a.bound)
        },
        |law| Trajectories::Affine {
            map: planned.map.clone(),
            start: setup.start.clone(),
            law: law.clone(),
        },
        None,
        judged,
        progress,
    )?;
    if timing.is_some() {
        // The same map; the certificates' times follow the time-optimal law.
        planned.certificates = continuum::certify(&planned.map, &setup.start, &law);
        planned.law = law;
    }
    let agreement = agreement(&planned, &report);
    let mut parts = continuum_plan_parts(scenario, setup.start.len(), &planned, &report);
    parts.timing = timing.clone();
    parts.boxes = boxes.as_ref().map(Into::into);
    let file = ContinuumPlanFile::try_new(parts)?;
    Ok(ContinuumOutcome {
        planned,
        timing,
        report,
        agreement,
        file,
        planning_seconds,
        boxes,
    })
}

/// The planner's exact closest approach must lie within the verifier's bracket.
pub(super) fn agreement<const D: usize>(planned: &ContinuumPlan<D>, report: &Report) -> Option<Agreement> {
    agreement_with(planned.certificates.min_distance.as_ref()?.value, report)
}

pub(super) fn continuum_plan_parts<const D: usize>(
    scenario: &ContinuumScenario,
    agents: usize,
    planned: &ContinuumPlan<D>,
    summary: &Report,
) -> ContinuumPlanParts {
    ContinuumPlanParts {
        format: PLAN_FORMAT.into(),
        version: PLAN_VERSION,
        name: scenario.name.clone(),
        method: "continuum".into(),
        dimension: D,
        time_law: planned.law.clone(),
        radius: scenario.radius,
        agents,
        map: planned.map.spec(),
        final_matrix: planned.final_matrix.iter().map(|r| r.to_vec()).collect(),
        final_translation: planned.final_translation.to_vec(),
        fit_residual: planned.fit_residual,
        certificates: (&planned.certificates).into(),
        quadratic: planned.quadratic.as_ref().map(Into::into),
        boxes: None,
        timing: None,
        summary: summary.into(),
    }
}
