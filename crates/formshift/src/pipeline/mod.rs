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

mod continuum_map;
mod homotopy_plane;
mod homotopy_space;
mod straight_lines;

pub use crate::homotopy::choice::{FamilyFigures, StoppedEarly};
pub use continuum_map::*;
pub use homotopy_plane::*;
pub use homotopy_space::*;
pub use straight_lines::*;

use crate::continuum::{self, AffineFormation, ContinuumError, ContinuumOptions, ContinuumPlan};
use crate::geometry::{Obstacle, Point};
use crate::homotopy::choice::{self, FamilyChoice, TimedLaw};
use crate::homotopy::spatial::{self, SpatialPlan};
use crate::homotopy::{self, HomotopyError, HomotopyOptions, HomotopyPlan, PathFamily};
use crate::lines::{self, LinesError, LinesPlan};
use crate::path::GroupPath;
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

/// What every plan is timed and verified against: the scenario's law and limits, the
/// agents' radius, the goal set (if the scenario names one), the obstacles and the
/// clearance.
struct Judged<'a, const D: usize> {
    /// The scenario's law (the plan's, without limits).
    time_law: &'a TimeLaw,
    /// The scenario's limits.
    limits: Option<&'a LimitSettings>,
    /// The agents' radius.
    radius: f64,
    /// The goal set the final positions must equal.
    goal: Option<Vec<Point<D>>>,
    /// The obstacles.
    obstacles: &'a [Obstacle],
    /// Their required clearance.
    clearance: f64,
}

impl<'a, const D: usize> Judged<'a, D> {
    /// What a plan is judged against: the scenario's law and limits, the radius, the
    /// goal set, the obstacles and their clearance.
    fn new(
        (time_law, limits): (&'a TimeLaw, Option<&'a LimitSettings>),
        radius: f64,
        goal: Option<Vec<Point<D>>>,
        (obstacles, clearance): (&'a [Obstacle], f64),
    ) -> Self {
        Judged {
            time_law,
            limits,
            radius,
            goal,
            obstacles,
            clearance,
        }
    }
}

/// The step every pipeline ends with: the law (`given`, when the planner already timed
/// the motion; else the scenario's, or under `[limits]` the time-optimal one), then the
/// independent verifier on `trajectories` run by it, with the limits checked.
/// `bounds` are the certified peak speed and acceleration of the motion under a law.
fn time_and_verify<const D: usize, P: GroupPath<D> + Sync>(
    motion: &P,
    bounds: impl Fn(&TimeLaw) -> (f64, f64),
    trajectories: impl Fn(&TimeLaw) -> Trajectories<D>,
    given: Option<TimedLaw>,
    judged: Judged<D>,
    progress: &dyn Fn(Stage),
) -> Result<(TimeLaw, Option<TimingReport>, Report), PipelineError> {
    let (law, timing) = match given {
        Some(timed_law) => timed_law,
        None => timed_with(motion, bounds, judged.time_law, judged.limits, progress)?,
    };
    progress(Stage::Verifying);
    let mut report = verify(
        &trajectories(&law),
        &VerifyOptions {
            radius: judged.radius,
            goal: judged.goal,
            goal_tolerance: None,
            obstacles: judged.obstacles.to_vec(),
            clearance: judged.clearance,
        },
    );
    if let Some(t) = &timing {
        report.check_limits(t.max_speed, t.max_accel);
    }
    Ok((law, timing, report))
}

/// [`time_and_verify`] for a group path.
fn time_and_verify_path<const D: usize>(
    path: &HermitePath<D>,
    given: Option<TimedLaw>,
    judged: Judged<D>,
    progress: &dyn Fn(Stage),
) -> Result<(TimeLaw, Option<TimingReport>, Report), PipelineError> {
    time_and_verify(
        path,
        |law| {
            let (v, a) = motion_bounds(path, law);
            (v.bound, a.bound)
        },
        |law| Trajectories::Planned {
            path: path.clone(),
            law: law.clone(),
        },
        given,
        judged,
        progress,
    )
}

/// What the family choice judges by: the group's size and radius, the scenario's law
/// and limits.
fn family_choice<'a>(agents: usize, radius: f64, time_law: &'a TimeLaw, limits: Option<&'a LimitSettings>) -> FamilyChoice<'a> {
    FamilyChoice {
        agents,
        radius,
        time_law,
        limits: limits.map(|l| &l.limits),
    }
}

/// The law a path runs with: the scenario's, or under `[limits]` the time-optimal one.
fn timed<const D: usize>(
    path: &HermitePath<D>,
    law: &TimeLaw,
    limits: Option<&LimitSettings>,
    progress: &dyn Fn(Stage),
) -> Result<TimedLaw, PipelineError> {
    let bounds = |law: &TimeLaw| {
        let (v, a) = motion_bounds(path, law);
        (v.bound, a.bound)
    };
    timed_with(path, bounds, law, limits, progress)
}

/// The law a motion runs with: `law`, or under `[limits]` the time-optimal one for the
/// motion's certified peak speed and acceleration (`bounds`).
fn timed_with<const D: usize, P: GroupPath<D> + Sync>(
    motion: &P,
    bounds: impl Fn(&TimeLaw) -> (f64, f64),
    law: &TimeLaw,
    limits: Option<&LimitSettings>,
    progress: &dyn Fn(Stage),
) -> Result<TimedLaw, PipelineError> {
    let Some(settings) = limits else {
        return Ok((law.clone(), None));
    };
    progress(Stage::TimeLaw);
    let (law, report) = optimal::plan_law(motion, &settings.limits, settings.duration, optimal::DEFAULT_GRID, bounds)?;
    Ok((law, Some(report)))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::homotopy::choice::{choose_family, outpace_length, OUTPACE_MARGIN};
    use crate::homotopy::FamilyName;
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
            let choice = family_choice(1, 0.0, &smooth, Some(&settings));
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
        let choice = family_choice(scenario.start.len(), scenario.radius, &scenario.time_law, scenario.limits.as_ref());
        let run = |early: bool| {
            choose_family(
                &choice,
                |path, outpace| plan_in_space(&scenario, &options, path, outpace.filter(|_| early)),
                measure_in_space,
                |group| timed(group, &scenario.time_law, scenario.limits.as_ref(), &|_| {}).ok(),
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
        let (stopping, figures, _) = choose_in_plane(&scenario, &options, &|_| {}).expect("a plan");
        let gamma = figures.iter().find(|f| f.family == FamilyName::Gamma).expect("the γ row");
        let stopped = gamma.stopped_early.as_ref().expect("some γ candidates stopped early");
        assert!(stopped.stopped >= 1 && stopped.stopped <= stopped.tried, "{stopped:?}");
        let choice = family_choice(scenario.start.len(), scenario.radius, &scenario.time_law, scenario.limits.as_ref());
        let (full, full_figures, _) = choose_family(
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
            |group| timed(group, &scenario.time_law, scenario.limits.as_ref(), &|_| {}).ok(),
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
