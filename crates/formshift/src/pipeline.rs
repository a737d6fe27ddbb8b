//! The whole job behind one call: a validated scenario → its planner → the time law
//! (the time-optimal one under `[limits]`) → the independent verifier → the plan file.
//!
//! The command-line program is a thin shell over [`run`]: a program embedding formshift
//! gets the same plans, reports and plan files without copying it.
//!
//! ```
//! use formshift::pipeline::{run, Outcome, Stage};
//! use formshift::scenario::{AnyScenario, Format};
//!
//! let text = r#"
//! method = "homotopy"
//! duration = 10.0
//! [agents]
//! start = [[-10.0, -10.0], [10.0, -10.0], [-10.0, 10.0], [10.0, 10.0]]
//! goal  = [[-11.25, -19.49], [-3.75, -6.5], [3.75, 6.5], [11.25, 19.49]]
//! "#;
//! let scenario = AnyScenario::parse(text, Format::Toml, "square.toml").unwrap();
//! let outcome = run(&scenario, &|_: Stage| {}).unwrap();
//! assert!(outcome.passed());
//! let Outcome::HomotopyPlanar(h) = outcome else { panic!("a homotopy scenario") };
//! assert!(h.report.separation.unwrap().min > 1.0);
//! let json = serde_json::to_string(&h.file).unwrap();
//! assert!(formshift::plan::AnyPlan::from_json(&json).is_ok());
//! ```

use crate::continuum::{self, AffineFormation, ContinuumError, ContinuumOptions, ContinuumPlan};
use crate::geometry::{Obstacle, Point};
use crate::homotopy::spatial::{self, SpatialPlan};
use crate::homotopy::{self, FamilyName, HomotopyError, HomotopyOptions, HomotopyPlan, PathFamily};
use crate::lines::{self, LinesError, LinesPlan};
use crate::path::HermitePath;
use crate::plan::{ContinuumPlanFile, ContinuumPlanParts, HomotopyPlanFile, HomotopyPlanParts, PlanError, PLAN_FORMAT, PLAN_VERSION};
use crate::plan::{LinesPlanFile, LinesPlanParts, LinesSection};
use crate::scenario::{
    AnyScenario, ContinuumProblem, ContinuumScenario, ContinuumSetup, Formations, HomotopyScenario, LimitSettings, LinesScenario,
    SpatialHomotopyScenario,
};
use crate::timing::optimal::{self, LawError, TimingReport};
use crate::timing::TimeLaw;
use crate::verify::{affine_motion_bounds, motion_bounds, verify, Report, Trajectories, VerifyOptions};

/// A homotopy group whose disc's route is more than this times the straight line tries
/// a compact travel formation through a straighter passage too, and takes it if its
/// route is shorter by this factor again.
pub const TRAVEL_DETOUR_RATIO: f64 = 1.25;

/// What the pipeline is doing, for progress displays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// The planner runs.
    Planning,
    /// The time-optimal law under the limits is being found.
    TimeLaw,
    /// The independent verifier runs.
    Verifying,
}

/// Why no plan came out (verification failures are in the [`Outcome`] instead).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// The homotopy planner refused (e.g. the straight path meets the discriminant variety).
    #[error(transparent)]
    Homotopy(#[from] HomotopyError),
    /// The continuum planner refused (e.g. det Q(t) vanishes).
    #[error(transparent)]
    Continuum(#[from] ContinuumError),
    /// No law runs the path within the limits (or not in the requested duration).
    #[error("limits: {0}")]
    Limits(#[from] LawError),
    /// The straight-line planner refused (two agents would come too close).
    #[error(transparent)]
    Lines(#[from] LinesError),
    /// The group has no route among the obstacles.
    #[error(transparent)]
    Route(#[from] crate::route::NoGroupRoute),
    /// The plan file would not pass its own checks (a planner's figures out of range).
    #[error("the plan file would not be consistent: {0}")]
    PlanFile(#[from] PlanError),
}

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

/// A law and, under `[limits]`, the time-optimal law's report.
type TimedLaw = (TimeLaw, Option<TimingReport>);

/// The chosen family's plan, every family's figures, and the chosen plan's law if it was
/// computed for the choice.
type ChosenFamily = (HomotopyPlan, Vec<FamilyFigures>, Option<TimedLaw>);

/// One path family's figures in the choice of `path = "auto"`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FamilyFigures {
    /// The family.
    pub family: homotopy::FamilyName,
    /// The certified separation (`None` if the family gave no path).
    pub separation: Option<f64>,
    /// Whether it exceeds twice the radius.
    pub safe: bool,
    /// Under `[limits]`: the fastest duration; else the certified peak acceleration
    /// under the scenario's law.
    pub speed_figure: Option<f64>,
    /// Total path length.
    pub length: Option<f64>,
    /// Why the family gave no path.
    pub failure: Option<String>,
    /// Whether it was chosen.
    pub chosen: bool,
    /// The γ family's candidates stopped early as too long to win, if any were.
    pub stopped_early: Option<StoppedEarly>,
}

/// The γ candidates of `path = "auto"` that stopped early: each had an agent path
/// longer than `length`, which cannot beat the waypoint plan's speed figure.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StoppedEarly {
    /// The agent path length (world units) beyond which a candidate stopped.
    pub length: f64,
    /// How many candidates stopped.
    pub stopped: usize,
    /// How many were tried.
    pub tried: usize,
}

/// The planner's exact closest approach against the verifier's certified bracket.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Agreement {
    /// The planner's exact closest approach.
    pub exact: f64,
    /// The verifier's [certified lower bound, attained distance].
    pub bracket: [f64; 2],
    /// Whether the exact value lies in the bracket (to 1e-6 relative).
    pub agrees: bool,
}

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

/// A scenario of any method, planned, timed and verified.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)]
pub enum Outcome {
    /// A homotopy plan in the plane.
    HomotopyPlanar(HomotopyOutcome),
    /// A homotopy plan in space.
    HomotopySpatial(SpatialHomotopyOutcome),
    /// A continuum plan in the plane.
    ContinuumPlanar(ContinuumOutcome<2>),
    /// A continuum plan in space.
    ContinuumSpatial(ContinuumOutcome<3>),
    /// Straight lines in the plane.
    LinesPlanar(LinesOutcome<2>),
    /// Straight lines in space.
    LinesSpatial(LinesOutcome<3>),
}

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

impl Outcome {
    /// The verifier's report.
    pub fn report(&self) -> &Report {
        match self {
            Outcome::HomotopyPlanar(h) => &h.report,
            Outcome::HomotopySpatial(h) => &h.report,
            Outcome::ContinuumPlanar(c) => &c.report,
            Outcome::ContinuumSpatial(c) => &c.report,
            Outcome::LinesPlanar(l) => &l.report,
            Outcome::LinesSpatial(l) => &l.report,
        }
    }

    /// The plan file as JSON, whatever the method.
    pub fn plan_json(&self) -> String {
        let json = match self {
            Outcome::HomotopyPlanar(h) => serde_json::to_string_pretty(&h.file),
            Outcome::HomotopySpatial(h) => serde_json::to_string_pretty(&h.file),
            Outcome::ContinuumPlanar(c) => serde_json::to_string_pretty(&c.file),
            Outcome::ContinuumSpatial(c) => serde_json::to_string_pretty(&c.file),
            Outcome::LinesPlanar(l) => serde_json::to_string_pretty(&l.file),
            Outcome::LinesSpatial(l) => serde_json::to_string_pretty(&l.file),
        };
        json.expect("plan files serialise")
    }

    /// Verified: the report passes and, for a continuum plan, the planner's exact
    /// closest approach lies in the verifier's bracket.
    pub fn passed(&self) -> bool {
        let agreement = match self {
            Outcome::HomotopyPlanar(_) | Outcome::HomotopySpatial(_) => None,
            Outcome::ContinuumPlanar(c) => c.agreement,
            Outcome::ContinuumSpatial(c) => c.agreement,
            Outcome::LinesPlanar(l) => l.agreement,
            Outcome::LinesSpatial(l) => l.agreement,
        };
        self.report().passed() && agreement.is_none_or(|a| a.agrees)
    }
}

/// Plans, times and verifies a scenario; `progress` hears each stage as it starts.
pub fn run(scenario: &AnyScenario, progress: &dyn Fn(Stage)) -> Result<Outcome, PipelineError> {
    Ok(match scenario {
        AnyScenario::HomotopyPlanar(s) => Outcome::HomotopyPlanar(plan_homotopy(s, progress)?),
        AnyScenario::HomotopySpatial(s) => Outcome::HomotopySpatial(plan_homotopy3(s, progress)?),
        AnyScenario::Continuum(c) => match &c.problem {
            ContinuumProblem::Planar(setup) => Outcome::ContinuumPlanar(plan_continuum(c, setup, progress)?),
            ContinuumProblem::Spatial(setup) => Outcome::ContinuumSpatial(plan_continuum(c, setup, progress)?),
        },
        AnyScenario::Lines(l) => match &l.formations {
            Formations::Planar { start, goal } => Outcome::LinesPlanar(plan_lines(l, start, goal, progress)?),
            Formations::Spatial { start, goal } => Outcome::LinesSpatial(plan_lines(l, start, goal, progress)?),
        },
    })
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
    let (law, timing) = timed(&planned.path, &scenario.time_law, scenario.limits.as_ref(), progress)?;
    progress(Stage::Verifying);
    let mut report = verify_planned(
        &planned.path,
        &law,
        scenario.radius,
        goal,
        (&scenario.obstacles, scenario.clearance),
    );
    check_limits(&mut report, timing.as_ref());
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

/// The independent verifier on a planned path run by `law`, against its goal set.
fn verify_planned<const D: usize>(
    path: &HermitePath<D>,
    law: &TimeLaw,
    radius: f64,
    goal: &[Point<D>],
    world: (&[Obstacle], f64),
) -> Report {
    verify(
        &Trajectories::Planned {
            path: path.clone(),
            law: law.clone(),
        },
        &VerifyOptions {
            radius,
            goal: Some(goal.to_vec()),
            goal_tolerance: None,
            obstacles: world.0.to_vec(),
            clearance: world.1,
        },
    )
}

/// The verifier's check of the limits a law was timed for, when it was.
fn check_limits(report: &mut Report, timing: Option<&TimingReport>) {
    if let Some(t) = timing {
        report.check_limits(t.max_speed, t.max_accel);
    }
}

/// The law a path runs with: the scenario's, or under `[limits]` the time-optimal one.
fn timed<const D: usize>(
    path: &HermitePath<D>,
    law: &TimeLaw,
    limits: Option<&LimitSettings>,
    progress: &dyn Fn(Stage),
) -> Result<(TimeLaw, Option<TimingReport>), PipelineError> {
    let Some(settings) = limits else {
        return Ok((law.clone(), None));
    };
    progress(Stage::TimeLaw);
    let (law, report) = optimal::plan_law(path, &settings.limits, settings.duration, optimal::DEFAULT_GRID, |law| {
        let (v, a) = motion_bounds(path, law);
        (v.bound, a.bound)
    })?;
    Ok((law, Some(report)))
}

/// [`run`] for a homotopy scenario.
pub fn plan_homotopy(scenario: &HomotopyScenario, progress: &dyn Fn(Stage)) -> Result<HomotopyOutcome, PipelineError> {
    progress(Stage::Planning);
    let started = std::time::Instant::now();
    let options = scenario.homotopy.options();
    let (mut planned, families, mut law) = match options.path {
        PathFamily::Auto => choose_family(scenario, &options, progress)?,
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
    let (law, timing) = match law {
        Some(timed_law) => timed_law,
        None => timed(&planned.path, &scenario.time_law, scenario.limits.as_ref(), progress)?,
    };
    progress(Stage::Verifying);
    let mut report = verify_planned(
        &planned.path,
        &law,
        scenario.radius,
        &scenario.goal,
        (&scenario.obstacles, scenario.clearance),
    );
    check_limits(&mut report, timing.as_ref());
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

/// `path = "auto"`: every family planned (the potential path up to its size limit),
/// the choice by safety first (certified separation more than twice the radius, the
/// margin included), then speed (the fastest duration under
/// `[limits]`, else the lowest certified peak acceleration under the scenario's law,
/// ties within 1%), then the shorter path. With no safe family, the larger separation
/// (the verification then refuses it with the figure). Under `[limits]` the chosen
/// family's law comes back too (it was computed for the choice).
fn choose_family(scenario: &HomotopyScenario, options: &HomotopyOptions, progress: &dyn Fn(Stage)) -> Result<ChosenFamily, PipelineError> {
    let choice = FamilyChoice {
        agents: scenario.start.len(),
        radius: scenario.radius,
        time_law: &scenario.time_law,
        limits: scenario.limits.as_ref(),
    };
    choose_family_with(
        &choice,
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
                (stopped_early(&p.candidates), p.candidates.len()),
            )
        },
        progress,
    )
}

/// How many γ candidates stopped early as too long to win.
fn stopped_early(candidates: &[homotopy::Candidate]) -> usize {
    candidates
        .iter()
        .filter(|c| c.failure.as_ref().is_some_and(homotopy::CandidateFailure::is_outpaced))
        .count()
}

/// How much slower than the best other family a family must certainly be before it is
/// dropped: the choice's tie (1%), with room for the gap between a root's chords and
/// its agent's path in σ (far below this).
const OUTPACE_MARGIN: f64 = 1.05;

/// The agent path length beyond which a plan cannot beat a safe plan whose speed figure
/// is `figure` (the choice's [`FamilyChoice`] figure: duration under the limits, else
/// peak acceleration under the law), by more than the choice's 1% tie: `None` where no
/// such length exists (a law that leaves or reaches s = 1 at speed bounds no
/// acceleration by length).
///
/// One agent's speed v(t) is Lipschitz with constant its peak acceleration A (|d|ẋ|/dt|
/// ≤ |ẍ|), so from rest to rest over T it covers at most A T²/4 (A T²/2 when only the
/// start is at rest): a path of length L needs A ≥ 4L/T². Under limits on speed v and
/// acceleration a, from rest to rest, it needs at least L/v + v/a (L ≥ v²/a) or
/// 2√(L/a). Any law shared by the group is such a law for each agent.
fn outpace_length(choice: &FamilyChoice, figure: f64) -> Option<f64> {
    if !(figure.is_finite() && figure > 0.0) {
        return None;
    }
    let bar = 1.01 * figure;
    let length = match choice.limits {
        Some(settings) => {
            let (v, a) = (settings.limits.max_speed, settings.limits.max_accel);
            match (v.is_finite(), a.is_finite()) {
                // The shortest time over L: L/v + v/a once the top speed is reached.
                (true, true) if bar >= 2.0 * v / a => v * (bar - v / a),
                (_, true) => 0.25 * a * bar * bar,
                (true, false) => v * bar,
                (false, false) => return None,
            }
        }
        None => {
            let law = choice.time_law;
            let t = law.duration();
            let at_rest = [law.rate(0.0) == 0.0, law.rate(t) == 0.0];
            let per_square = match at_rest {
                [true, true] => 4.0,
                [true, false] | [false, true] => 2.0,
                [false, false] => return None,
            };
            bar * t * t / per_square
        }
    };
    Some(OUTPACE_MARGIN * length)
}

/// What [`choose_family_with`] judges the families by.
struct FamilyChoice<'a> {
    agents: usize,
    radius: f64,
    time_law: &'a TimeLaw,
    limits: Option<&'a LimitSettings>,
}

/// The choice of `path = "auto"` for plans of any kind: `plan_one` plans a family,
/// `measure` gives a plan's group path, certified separation, length, and how many of
/// its γ candidates stopped early of how many were tried.
///
/// The γ family is planned last: once the waypoint plan is safe, a γ candidate stops
/// as soon as one of its agents' paths is long enough that its speed figure must lose
/// to the waypoints' by more than the tie ([`outpace_length`]); it could not be chosen.
/// `plan_one` takes that length (`None`: track every candidate to the end).
fn choose_family_with<T, const D: usize>(
    choice: &FamilyChoice,
    plan_one: impl Fn(PathFamily, Option<f64>) -> Result<T, HomotopyError>,
    measure: impl Fn(&T) -> (&HermitePath<D>, f64, f64, (usize, usize)),
    progress: &dyn Fn(Stage),
) -> Result<(T, Vec<FamilyFigures>, Option<TimedLaw>), PipelineError> {
    let potential = PathFamily::Potential(homotopy::PotentialSettings {
        radius: choice.radius,
        ..Default::default()
    });
    let mut families = vec![(FamilyName::Waypoints, PathFamily::Waypoints { legs: None })];
    // The potential flow is tried where it works (see homotopy::POTENTIAL_MAX_AGENTS).
    if choice.agents <= homotopy::POTENTIAL_MAX_AGENTS {
        families.push((FamilyName::Potential, potential));
    }
    families.push((FamilyName::Gamma, PathFamily::Gamma));
    let mut planned: Vec<(T, FamilyFigures, Option<TimedLaw>)> = Vec::new();
    let mut figures: Vec<FamilyFigures> = Vec::new();
    let mut errors = Vec::new();
    for (name, path) in families {
        let outpace = match path {
            PathFamily::Gamma => planned
                .iter()
                .find(|(_, f, _)| f.family == FamilyName::Waypoints && f.safe)
                .and_then(|(_, f, _)| f.speed_figure)
                .and_then(|figure| outpace_length(choice, figure)),
            _ => None,
        };
        match plan_one(path, outpace) {
            Ok(p) => {
                let (group, separation, length, (stopped, tried)) = measure(&p);
                let law = match choice.limits {
                    Some(_) => timed(group, choice.time_law, choice.limits, progress).ok(),
                    None => None,
                };
                let speed_figure = match &law {
                    Some((law, _)) => Some(law.duration()),
                    None if choice.limits.is_some() => None,
                    None => Some(motion_bounds(group, choice.time_law).1.bound),
                };
                let f = FamilyFigures {
                    family: name,
                    separation: Some(separation),
                    safe: separation > 2.0 * choice.radius && separation > 0.0,
                    speed_figure,
                    length: Some(length),
                    failure: None,
                    chosen: false,
                    stopped_early: outpace
                        .filter(|_| stopped > 0)
                        .map(|length| StoppedEarly { length, stopped, tried }),
                };
                planned.push((p, f, law));
            }
            Err(e) => {
                let stopped = match (&e, outpace) {
                    (HomotopyError::NoPath { candidates }, Some(length)) if stopped_early(candidates) > 0 => Some(StoppedEarly {
                        length,
                        stopped: stopped_early(candidates),
                        tried: candidates.len(),
                    }),
                    _ => None,
                };
                let failure = match &stopped {
                    Some(s) if s.stopped == s.tried => format!(
                        "every one of the {} candidates stopped early: each had an agent path longer than {:.4}, too long to beat the waypoints",
                        s.tried, s.length
                    ),
                    _ => e.to_string(),
                };
                figures.push(FamilyFigures {
                    family: name,
                    separation: None,
                    safe: false,
                    speed_figure: None,
                    length: None,
                    failure: Some(failure),
                    chosen: false,
                    stopped_early: stopped,
                });
                errors.push((name, e));
            }
        }
    }
    let better = |a: &FamilyFigures, b: &FamilyFigures| -> bool {
        // Safety, then speed, then length.
        if a.safe != b.safe {
            return a.safe;
        }
        if !a.safe {
            return a.separation > b.separation;
        }
        let (x, y) = (a.speed_figure.unwrap_or(f64::INFINITY), b.speed_figure.unwrap_or(f64::INFINITY));
        if (x - y).abs() > 0.01 * x.min(y) {
            return x < y;
        }
        a.length < b.length
    };
    // Compared in the order γ, waypoints, potential (γ is planned last, for its early
    // stop): a tie keeps the earlier.
    planned.sort_by_key(|(_, f, _)| f.family);
    let Some(best) = (0..planned.len()).reduce(|i, j| if better(&planned[j].1, &planned[i].1) { j } else { i }) else {
        // Every family failed: the first in the families' order speaks.
        errors.sort_by_key(|&(name, _)| name);
        return Err(errors.into_iter().next().expect("a family failed").1.into());
    };
    let mut chosen = None;
    for (i, (p, mut f, law)) in planned.into_iter().enumerate() {
        f.chosen = i == best;
        if i == best {
            chosen = Some((p, law));
        }
        figures.push(f);
    }
    figures.sort_by_key(|f| f.family);
    let (plan, law) = chosen.expect("the best exists");
    Ok((plan, figures, law))
}

/// A 3-D homotopy scenario planned, timed and verified.
#[derive(Clone, Debug)]
pub struct SpatialHomotopyOutcome {
    /// The planner's output: the map, the plane's plan and the paths in space.
    pub planned: SpatialPlan,
    /// The verifier's certified 3-D separation of the planned path (before timing: the
    /// same for any time law).
    pub space_separation: f64,
    /// The time law the plan runs with.
    pub law: TimeLaw,
    /// The time-optimal law's figures, under `[limits]`.
    pub timing: Option<TimingReport>,
    /// The verifier's report, in space.
    pub report: Report,
    /// The plan file.
    pub file: HomotopyPlanFile,
    /// Seconds the planner took (without the time law and the verification).
    pub planning_seconds: f64,
    /// With `path = "auto"`: each family's figures (separations in space), and which
    /// was chosen.
    pub families: Vec<FamilyFigures>,
    /// The group's bounding sphere, and among obstacles its gap along the straight way.
    pub sphere: spatial::BoundingSphere,
    /// The sphere's route among obstacles, when the straight way may touch one.
    pub route: Option<homotopy::space_route::SpaceRoute>,
    /// Why no route was found, when one was needed (the straight plan was verified).
    pub route_failure: Option<homotopy::space_route::NoSpaceRoute>,
    /// The compact travel formation, when the group's sphere had no route or a long one
    /// (`route` is then the travelling disc's).
    pub travel: Option<homotopy::space_travel::SpaceTravel>,
}

/// One family of a homotopy scenario in space: its map chosen, planned in the plane
/// and lifted, with the certified separation in space. `outpace` is the early stop's
/// length in space ([`outpace_length`]): an agent's path in space is at least its
/// root's over σ_max of the map's top rows (the root is z = M_top x, so
/// |z′| ≤ σ_max |x′|), so in the plane the length is the one in space over the map's
/// separation factor, 1/σ_max.
fn plan_in_space(
    scenario: &SpatialHomotopyScenario,
    options: &HomotopyOptions,
    path: PathFamily,
    outpace: Option<f64>,
) -> Result<(SpatialPlan, f64), HomotopyError> {
    let chosen = spatial::projection_for_family(scenario.projection, &scenario.start, &scenario.goal, path)?;
    let outpace_length = outpace.map(|l| l / chosen.projection.separation_factor());
    let p = spatial::plan_with(
        &scenario.start,
        &scenario.goal,
        chosen,
        &HomotopyOptions {
            path,
            outpace_length,
            ..options.clone()
        },
    )?;
    let separation = crate::verify::path_separation(&p.path).map_or(f64::INFINITY, |s| s.min);
    Ok((p, separation))
}

/// What the choice judges a family in space by (see [`choose_family_with`]).
fn measure_in_space((p, separation): &(SpatialPlan, f64)) -> (&HermitePath<3>, f64, f64, (usize, usize)) {
    let candidates = &p.plane.candidates;
    (
        &p.path,
        *separation,
        p.path.total_arc_length(),
        (stopped_early(candidates), candidates.len()),
    )
}

/// [`run`] for a homotopy scenario in space: the map chosen, every family (with
/// `path = "auto"`) planned in the plane, lifted, and judged by its certified separation
/// in space; then timed and verified in space like any plan.
pub fn plan_homotopy3(scenario: &SpatialHomotopyScenario, progress: &dyn Fn(Stage)) -> Result<SpatialHomotopyOutcome, PipelineError> {
    progress(Stage::Planning);
    let started = std::time::Instant::now();
    let options = scenario.homotopy.options();
    let plan_one = |path: PathFamily, outpace: Option<f64>| plan_in_space(scenario, &options, path, outpace);
    let ((mut planned, mut space_separation), families, mut law) = match options.path {
        PathFamily::Auto => {
            let choice = FamilyChoice {
                agents: scenario.start.len(),
                radius: scenario.radius,
                time_law: &scenario.time_law,
                limits: scenario.limits.as_ref(),
            };
            choose_family_with(&choice, plan_one, measure_in_space, progress)?
        }
        family => (plan_one(family, None)?, Vec::new(), None),
    };
    let sphere = spatial::bounding_sphere(
        &planned.path,
        &scenario.start,
        &scenario.goal,
        &scenario.obstacles,
        scenario.radius + scenario.clearance,
    );
    let among = among_obstacles_in_space(scenario, &mut planned, &sphere);
    if among.replanned {
        // Routed or gathered: the law is found again, and a travel plan is a new plan.
        law = None;
        if among.travel.is_some() {
            space_separation = crate::verify::path_separation(&planned.path).map_or(f64::INFINITY, |s| s.min);
        }
    }
    let SpaceObstacles {
        route,
        route_failure,
        travel,
        ..
    } = among;
    let planning_seconds = started.elapsed().as_secs_f64();
    let (law, timing) = match law {
        Some(timed_law) => timed_law,
        None => timed(&planned.path, &scenario.time_law, scenario.limits.as_ref(), progress)?,
    };
    progress(Stage::Verifying);
    let mut report = verify_planned(
        &planned.path,
        &law,
        scenario.radius,
        &scenario.goal,
        (&scenario.obstacles, scenario.clearance),
    );
    check_limits(&mut report, timing.as_ref());
    // A travel plan's plane holds the points about their centroids.
    let projection = &planned.projection.projection;
    let (plane_start, plane_goal) = match &travel {
        Some(_) => (
            homotopy::spatial::mapped_about(projection, &scenario.start, &sphere.from),
            homotopy::spatial::mapped_about(projection, &scenario.goal, &sphere.to),
        ),
        None => (
            spatial::mapped(projection, &scenario.start),
            spatial::mapped(projection, &scenario.goal),
        ),
    };
    let plane_scenario = scenario.in_plane(plane_start, plane_goal, law.clone());
    let mut parts = homotopy_plan_parts(&plane_scenario, &planned.plane, &law, timing.clone(), &report);
    parts.dimension = 3;
    parts.spatial = Some(crate::plan::sections::SpatialSection {
        projection: planned.projection.projection,
        start: scenario.start.clone(),
        goal: scenario.goal.clone(),
        separation_factor: planned.projection.projection.separation_factor(),
        mapped_closest: planned.projection.closest,
        plane_separation: planned.plane_separation,
        implied_separation: planned.implied_separation,
        space_separation,
        sphere: Some((&sphere).into()),
        route: route.clone(),
        travel: travel.as_ref().map(Into::into),
    });
    let file = HomotopyPlanFile::try_new(parts)?;
    Ok(SpatialHomotopyOutcome {
        planned,
        space_separation,
        law,
        timing,
        report,
        file,
        planning_seconds,
        families,
        sphere,
        route,
        route_failure,
        travel,
    })
}

/// What the obstacles in space did to a 3-D homotopy plan.
#[derive(Default)]
struct SpaceObstacles {
    /// The plan changed (routed or gathered): its law must be found again.
    replanned: bool,
    /// The sphere's route (or, with `travel`, the travelling disc's).
    route: Option<homotopy::space_route::SpaceRoute>,
    /// Why no route was found, when one was needed.
    route_failure: Option<homotopy::space_route::NoSpaceRoute>,
    /// The flat travel formation, when the group gathered.
    travel: Option<homotopy::space_travel::SpaceTravel>,
}

/// The obstacles in space: the plan as it is where the sphere (or else every agent)
/// clears them on the straight way; else moved onto the sphere's route, or replaced by
/// the flat travel formation; with neither, the reason.
fn among_obstacles_in_space(
    scenario: &SpatialHomotopyScenario,
    planned: &mut SpatialPlan,
    sphere: &spatial::BoundingSphere,
) -> SpaceObstacles {
    // A sphere that may touch an obstacle on the straight way travels round them; the
    // group follows (its law is found again). With no way for it (or only a long one)
    // the group gathers into a flat travel formation whose smaller sphere travels. With
    // neither, the straight plan goes to the verifier, which checks every agent.
    let mut out = SpaceObstacles::default();
    // The sphere is a sufficient test: agents that clear every obstacle on the straight
    // way themselves (the verifier's certified clearance) take it.
    let agents_clear = |path: &HermitePath<3>| {
        crate::verify::path_clearance(path, &scenario.obstacles, scenario.radius)
            .is_some_and(|c| c.min >= scenario.clearance && c.min > 0.0)
    };
    let straight_gap = sphere.straight_gap.filter(|(gap, _)| *gap <= 0.0 && !agents_clear(&planned.path));
    let Some((gap, _)) = straight_gap else {
        return out;
    };
    let need = sphere.tight_radius + scenario.radius + scenario.clearance;
    let chosen = planned.projection;
    let gather = |forced_by: String| {
        homotopy::space_travel::plan_space_travel(
            &scenario.start,
            &scenario.goal,
            &chosen,
            &scenario.obstacles,
            (scenario.radius, scenario.clearance),
            forced_by,
        )
    };
    let gathered = match homotopy::space_route::plan_route(sphere.from, sphere.to, &scenario.obstacles, need, 0) {
        Ok(r) => {
            // A long way round for the whole group: the travel formation's sphere may
            // take a much straighter one; only a much shorter way is worth it.
            let shorter = if r.length > TRAVEL_DETOUR_RATIO * r.straight_length {
                gather(format!(
                    "the whole group's sphere (radius {:.6}) goes {:.6} round where the straight way is {:.6}",
                    sphere.tight_radius, r.length, r.straight_length
                ))
                .ok()
                .filter(|t| t.route.length * TRAVEL_DETOUR_RATIO < r.length)
            } else {
                None
            };
            if shorter.is_none() {
                let path = spatial::lift_path(
                    &planned.projection.projection,
                    &planned.plane.path,
                    &scenario.start,
                    &scenario.goal,
                    &planned.plane.goal_of,
                    Some(&r),
                    None,
                );
                if let Some(path) = path {
                    planned.path = path;
                    out.route = Some(r);
                    out.replanned = true;
                }
            }
            shorter
        }
        Err(reason) => {
            let why = format!("{reason} (the straight way's gap bound is {gap:.6})");
            match gather(format!(
                "the whole group's sphere (radius {:.6}) has no route: {why}",
                sphere.tight_radius
            )) {
                Ok(t) => Some(t),
                Err(failed) => {
                    let widest = homotopy::space_travel::widest_sphere(sphere.from, sphere.to, &scenario.obstacles, need);
                    out.route_failure = Some(homotopy::space_route::NoSpaceRoute {
                            sphere: sphere.tight_radius,
                            need,
                            obstacles: scenario.obstacles.len(),
                            reason: format!(
                                "{why}; gathered into a flat travel formation: {}; a centre keeping {widest:.6} from every obstacle has a route, so the narrowest passage on the best way is about {:.6} wide",
                                failed.reason,
                                2.0 * widest
                            ),
                        });
                    None
                }
            }
        }
    };
    if let Some(t) = gathered {
        *planned = t.planned;
        out.route = Some(t.route);
        out.travel = Some(t.travel);
        out.replanned = true;
    }
    out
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
    let mut timing = None;
    if let Some(settings) = &scenario.limits {
        progress(Stage::TimeLaw);
        let formation = AffineFormation {
            map: &planned.map,
            start: &setup.start,
        };
        let (law, report) = optimal::plan_law(&formation, &settings.limits, settings.duration, optimal::DEFAULT_GRID, |law| {
            let (v, a) = affine_motion_bounds(&planned.map, &setup.start, law);
            (v.bound, a.bound)
        })?;
        // The same map; the certificates' times follow the new law.
        planned.certificates = continuum::certify(&planned.map, &setup.start, &law);
        planned.law = law;
        timing = Some(report);
    }
    let planning_seconds = started.elapsed().as_secs_f64();
    progress(Stage::Verifying);
    let mut report = verify(
        &Trajectories::Affine {
            map: planned.map.clone(),
            start: setup.start.clone(),
            law: planned.law.clone(),
        },
        &VerifyOptions {
            radius: scenario.radius,
            goal: setup.goal_positions(),
            goal_tolerance: None,
            obstacles: scenario.obstacles.clone(),
            clearance: scenario.clearance,
        },
    );
    check_limits(&mut report, timing.as_ref());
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
fn agreement<const D: usize>(planned: &ContinuumPlan<D>, report: &Report) -> Option<Agreement> {
    agreement_with(planned.certificates.min_distance.as_ref()?.value, report)
}

/// `exact` against the verifier's bracket of the separation.
fn agreement_with(exact: f64, report: &Report) -> Option<Agreement> {
    let s = report.separation.as_ref()?;
    let tol = 1e-6 * exact.max(1e-300);
    Some(Agreement {
        exact,
        bracket: [s.min, s.attained],
        agrees: s.min <= exact + tol && exact <= s.attained + tol,
    })
}

fn homotopy_plan_parts(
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

fn continuum_plan_parts<const D: usize>(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Format;
    use crate::timing::optimal::Limits;
    use crate::timing::LawShape;

    /// A homotopy scenario of these formations under speed 2 and acceleration 1.
    fn under_limits<const D: usize>(start: &[[f64; D]], goal: &[[f64; D]]) -> AnyScenario {
        let text =
            format!("method = \"homotopy\"\n[limits]\nmax_speed = 2.0\nmax_accel = 1.0\n[agents]\nstart = {start:?}\ngoal = {goal:?}\n");
        AnyScenario::parse(&text, Format::Toml, "t.toml").expect("a scenario")
    }

    /// One agent on a straight line of length `length`.
    fn straight(length: f64) -> HermitePath<2> {
        HermitePath::try_new(vec![0.0, 1.0], 1, vec![[0.0, 0.0], [length, 0.0]], vec![[length, 0.0]; 2]).expect("a straight path")
    }

    /// The length beyond which a plan is dropped, against the time laws themselves: a
    /// straight path of that length (the margin taken off) needs exactly the figure's
    /// 1% more under the limits (the time-optimal law of one straight agent is the
    /// bound's), at least that under the smooth law, and exactly that under s = u²
    /// (its acceleration 2L/T² is constant); a linear law bounds nothing.
    #[test]
    fn outpace_length_is_where_a_straight_agent_needs_the_figure() {
        let smooth = TimeLaw::new(LawShape::Smooth, 10.0);
        for (v, a, figure) in [
            (2.0, 1.0, 3.0),
            (2.0, 1.0, 9.0),
            (0.5, 4.0, 2.0),
            (100.0, 1.0, 5.0),
            (3.0, f64::INFINITY, 2.0),
        ] {
            let settings = LimitSettings {
                limits: Limits {
                    max_speed: v,
                    max_accel: a,
                },
                duration: None,
            };
            let choice = FamilyChoice {
                agents: 1,
                radius: 0.0,
                time_law: &smooth,
                limits: Some(&settings),
            };
            let length = outpace_length(&choice, figure).expect("a length") / OUTPACE_MARGIN;
            let (law, _) = timed(&straight(length), &smooth, Some(&settings), &|_| {}).expect("a law");
            let wanted = 1.01 * figure;
            // Never below the bound; above it by the grid's resolution (1000 intervals in
            // s, the jumps to full speed spread over the first and last).
            assert!(
                (law.duration() - wanted).abs() <= 5e-3 * wanted && law.duration() >= wanted * (1.0 - 1e-9),
                "v {v}, a {a}: {} against {wanted}",
                law.duration()
            );
        }
        let choice = |law: &TimeLaw| {
            let law = law.clone();
            move |figure: f64| {
                let c = FamilyChoice {
                    agents: 1,
                    radius: 0.0,
                    time_law: &law,
                    limits: None,
                };
                outpace_length(&c, figure).map(|l| (l / OUTPACE_MARGIN, motion_bounds(&straight(l / OUTPACE_MARGIN), &law).1.bound))
            }
        };
        let (_, peak) = choice(&smooth)(0.3).expect("the smooth law is at rest at both ends");
        assert!(peak >= 1.01 * 0.3, "smooth: {peak}");
        let square = TimeLaw::new(LawShape::Power { exponent: 2.0 }, 4.0);
        let (_, peak) = choice(&square)(0.3).expect("s = u² starts at rest");
        // The certified bound is the exact 2L/T² plus its rounding allowance.
        assert!(
            (1.01 * 0.3 * (1.0 - 1e-12)..=1.01 * 0.3 * (1.0 + 1e-5)).contains(&peak),
            "s = u²: {peak}"
        );
        assert!(
            choice(&TimeLaw::new(LawShape::Linear, 4.0))(0.3).is_none(),
            "a linear law bounds nothing"
        );
    }

    /// In space too: the same plan with the γ candidates stopped early (through the
    /// map's separation factor) as with every candidate tracked to the end.
    #[test]
    fn auto_in_space_chooses_the_same_with_early_stops() {
        // 150 agents from a 6 × 5 × 5 block to a ring in the plane z = 2, under limits.
        let start: Vec<[f64; 3]> = (0..150).map(|k| [(k % 6) as f64, ((k / 6) % 5) as f64, (k / 30) as f64]).collect();
        let goal: Vec<[f64; 3]> = (0..150)
            .map(|k| {
                let angle = std::f64::consts::TAU * k as f64 / 150.0;
                [2.5 + 14.0 * angle.cos(), 2.0 + 14.0 * angle.sin(), 2.0]
            })
            .collect();
        let AnyScenario::HomotopySpatial(scenario) = under_limits(&start, &goal) else {
            panic!("a homotopy scenario in space");
        };
        let options = scenario.homotopy.options();
        let choice = FamilyChoice {
            agents: scenario.start.len(),
            radius: scenario.radius,
            time_law: &scenario.time_law,
            limits: scenario.limits.as_ref(),
        };
        let run = |early: bool| {
            choose_family_with(
                &choice,
                |path, outpace| plan_in_space(&scenario, &options, path, outpace.filter(|_| early)),
                measure_in_space,
                &|_| {},
            )
            .expect("a plan")
        };
        let ((stopping, _), figures, _) = run(true);
        let ((full, _), full_figures, _) = run(false);
        let gamma = figures.iter().find(|f| f.family == FamilyName::Gamma).expect("the γ row");
        assert!(gamma.stopped_early.as_ref().is_some_and(|s| s.stopped >= 1), "{gamma:?}");
        let chosen = |f: &[FamilyFigures]| f.iter().find(|f| f.chosen).map(|f| f.family);
        assert_eq!(chosen(&figures), chosen(&full_figures));
        assert_eq!(stopping.path, full.path, "the same plan, bit for bit");
    }

    /// `path = "auto"` with the γ candidates stopped early chooses the same plan as
    /// with every candidate tracked to the end, and some did stop.
    #[test]
    fn auto_chooses_the_same_with_early_stops() {
        // 150 agents (tracked per root): a 15 × 10 grid to a circle, under limits.
        let start: Vec<[f64; 2]> = (0..150).map(|k| [(k % 15) as f64, (k / 15) as f64]).collect();
        let goal: Vec<[f64; 2]> = (0..150)
            .map(|k| {
                let angle = std::f64::consts::TAU * k as f64 / 150.0;
                [7.0 + 14.0 * angle.cos(), 4.5 + 14.0 * angle.sin()]
            })
            .collect();
        let AnyScenario::HomotopyPlanar(scenario) = under_limits(&start, &goal) else {
            panic!("a homotopy scenario");
        };
        let options = scenario.homotopy.options();
        let (stopping, figures, _) = choose_family(&scenario, &options, &|_| {}).expect("a plan");
        let gamma = figures.iter().find(|f| f.family == FamilyName::Gamma).expect("the γ row");
        let stopped = gamma.stopped_early.as_ref().expect("some γ candidates stopped early");
        assert!(stopped.stopped >= 1 && stopped.stopped <= stopped.tried, "{stopped:?}");
        let choice = FamilyChoice {
            agents: scenario.start.len(),
            radius: scenario.radius,
            time_law: &scenario.time_law,
            limits: scenario.limits.as_ref(),
        };
        let (full, full_figures, _) = choose_family_with(
            &choice,
            |path, _| homotopy::plan(&scenario.start, &scenario.goal, &HomotopyOptions { path, ..options.clone() }),
            |p: &HomotopyPlan| {
                (
                    &p.path,
                    p.chosen.separation.unwrap_or(0.0),
                    p.chosen.length,
                    (0, p.candidates.len()),
                )
            },
            &|_| {},
        )
        .expect("a plan");
        let chosen = |f: &[FamilyFigures]| f.iter().find(|f| f.chosen).map(|f| f.family);
        assert_eq!(chosen(&figures), chosen(&full_figures));
        assert_eq!(stopping.path, full.path, "the same plan, bit for bit");
        let waypoints = |f: &[FamilyFigures]| f.iter().find(|f| f.family == FamilyName::Waypoints).cloned();
        assert_eq!(waypoints(&figures), waypoints(&full_figures));
        // The full γ family loses to the waypoints by more than the tie.
        let full_gamma = full_figures.iter().find(|f| f.family == FamilyName::Gamma).expect("the γ row");
        let bar = waypoints(&full_figures).and_then(|f| f.speed_figure).expect("a duration");
        assert!(
            full_gamma.speed_figure.is_none_or(|d| d > 1.01 * bar),
            "{full_gamma:?} against {bar}"
        );
    }
}
