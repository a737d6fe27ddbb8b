//! `formshift verify`: the independent verifier on a plan file or a trajectory CSV.

use crate::input::*;
use crate::summary::*;
use crate::{bad_input, infeasible, Failure};
use formshift::plan::{AnyPlan, UseError};
use formshift::scenario::AnyScenario;
use formshift::trajectory::{read_csv, AnySampled};
use formshift::verify::{verify, Report, Trajectories, VerifyOptions};
use std::path::{Path, PathBuf};

/// The arguments of `formshift verify`.
#[derive(clap::Args)]
pub(crate) struct VerifyArgs {
    /// Plan (JSON) or trajectory CSV (t,agent,x,y), straight lines between samples.
    pub input: PathBuf,
    /// Agent radius: separation must exceed twice this.
    #[arg(long)]
    pub radius: Option<f64>,
    /// Scenario whose goal set the final positions must equal (CSV input); for a
    /// continuum plan, the scenario holding the start formation.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Largest distance from a final position to its goal point (default 1e-9 of the goal diameter).
    #[arg(long)]
    pub goal_tolerance: Option<f64>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// What a plan file is checked against, in D dimensions: its motion (a plan that holds
/// no start formation takes the scenario's), the scenario's goal if one is given, else
/// the plan's own goal set (if it holds one), the scenario's obstacles, and the
/// scenario's limits, else those the plan was timed for.
pub(crate) struct PlanCheck<const D: usize> {
    /// The plan's motion.
    pub motion: formshift::plan::PlanMotion<D>,
    /// What the verifier checks.
    pub options: VerifyOptions<D>,
    /// Speed and acceleration limits, if any.
    pub limits: Option<(Option<f64>, Option<f64>)>,
}

/// The [`PlanCheck`] of a plan read from `input`.
pub(crate) fn plan_check<const D: usize>(
    input: &Path,
    plan: &AnyPlan,
    scenario: Option<&(&Path, AnyScenario)>,
    radius: Option<f64>,
    goal_tolerance: Option<f64>,
) -> Result<PlanCheck<D>, Failure> {
    if let Some((_, s)) = scenario {
        if s.dimension() != D {
            return Err(bad_input(format!(
                "{}: a {D}-D plan cannot be checked against a {}-D scenario",
                input.display(),
                s.dimension()
            )));
        }
    }
    let start = if plan.holds_start() {
        None
    } else {
        let Some((scenario_path, s)) = scenario else {
            let e = UseError::StartNeeded {
                method: plan.method().to_string(),
            };
            return Err(bad_input(format!(
                "{}: {e}: give --scenario with the start formation",
                input.display()
            )));
        };
        Some(s.start_formation::<D>().ok_or_else(|| {
            bad_input(format!(
                "{}: agents.start: the formation is not {D}-D like the plan",
                scenario_path.display()
            ))
        })?)
    };
    let motion = plan
        .motion::<D>(start)
        .map_err(|e| bad_input(format!("{}: {e}", input.display())))?;
    let options = VerifyOptions {
        radius: radius.unwrap_or(plan.radius()),
        goal: scenario.and_then(|(_, s)| s.goal_formation::<D>()).or_else(|| plan.goal_set::<D>()),
        goal_tolerance,
        obstacles: scenario.map(|(_, s)| s.obstacles().0.to_vec()).unwrap_or_default(),
        clearance: scenario.map_or(0.0, |(_, s)| s.obstacles().1),
    };
    let limits = match scenario {
        Some((_, s)) => s.limits().map(|l| (Some(l.max_speed), Some(l.max_accel))),
        None => plan.timing().map(|t| (t.max_speed, t.max_accel)),
    };
    Ok(PlanCheck { motion, options, limits })
}

/// The verifier on a plan's [`PlanCheck`], the limits checked.
pub(crate) fn verify_check<const D: usize>(check: &PlanCheck<D>) -> Report {
    let mut report = verify(&check.motion.clone().into_trajectories(), &check.options);
    if let Some((speed, accel)) = check.limits {
        report.check_limits(speed, accel);
    }
    report
}

/// Verifies a plan file in D dimensions (see [`PlanCheck`]).
fn verify_plan<const D: usize>(
    input: &Path,
    plan: &AnyPlan,
    scenario: Option<&(&Path, AnyScenario)>,
    radius: Option<f64>,
    goal_tolerance: Option<f64>,
) -> Result<Report, Failure> {
    Ok(verify_check(&plan_check::<D>(input, plan, scenario, radius, goal_tolerance)?))
}

/// Verifies sampled trajectories in D dimensions against the scenario, if one is given:
/// its goal set, obstacles and clearance, limits, and its agents' radius (unless
/// `radius` says otherwise).
pub(crate) fn verify_sampled<const D: usize>(
    input: &Path,
    sampled: formshift::verify::Sampled<D>,
    scenario: Option<&AnyScenario>,
    radius: Option<f64>,
    goal_tolerance: Option<f64>,
) -> Result<Report, Failure> {
    if let Some(s) = scenario.filter(|s| s.dimension() != D) {
        return Err(bad_input(format!(
            "{}: {D}-D trajectories cannot be checked against a {}-D scenario's goal",
            input.display(),
            s.dimension()
        )));
    }
    let goal = scenario.and_then(|s| s.goal_formation::<D>());
    if let Some(g) = &goal {
        if sampled.agents() != g.len() {
            return Err(bad_input(format!(
                "{}: has {} agents but the scenario's goal has {}",
                input.display(),
                sampled.agents(),
                g.len()
            )));
        }
    }
    let options = VerifyOptions {
        radius: radius.or_else(|| scenario.map(|s| s.radius())).unwrap_or(0.0),
        goal,
        goal_tolerance,
        obstacles: scenario.map(|s| s.obstacles().0.to_vec()).unwrap_or_default(),
        clearance: scenario.map_or(0.0, |s| s.obstacles().1),
    };
    let mut report = verify(&Trajectories::Sampled(sampled), &options);
    if let Some(l) = scenario.and_then(|s| s.limits()) {
        report.check_limits(Some(l.max_speed), Some(l.max_accel));
    }
    Ok(report)
}

/// Runs `formshift verify`.
pub(crate) fn run(a: VerifyArgs) -> Result<(), Failure> {
    run_verify(&a.input, a.radius, a.scenario.as_deref(), a.goal_tolerance, a.json)
}

fn run_verify(input: &Path, radius: Option<f64>, scenario: Option<&Path>, goal_tolerance: Option<f64>, json: bool) -> Result<(), Failure> {
    if let Some(r) = radius {
        if !(r.is_finite() && r >= 0.0) {
            return Err(bad_input(format!("--radius must be a finite number ≥ 0, got {r}")));
        }
    }
    if let Some(t) = goal_tolerance {
        if !(t.is_finite() && t > 0.0) {
            return Err(bad_input(format!("--goal-tolerance must be positive, got {t}")));
        }
    }
    let loaded = scenario.map(|p| load_scenario(p).map(|s| (p, s))).transpose()?;
    let text = read(input)?;
    let is_plan = text.trim_start().starts_with('{');
    let report = if is_plan {
        let plan = load_plan(input)?;
        match plan.dimension() {
            2 => verify_plan::<2>(input, &plan, loaded.as_ref(), radius, goal_tolerance)?,
            _ => verify_plan::<3>(input, &plan, loaded.as_ref(), radius, goal_tolerance)?,
        }
    } else {
        let sampled = read_csv(&text).map_err(|e| bad_input(format!("{}: {e}", input.display())))?;
        let scenario = loaded.as_ref().map(|(_, s)| s);
        match sampled {
            AnySampled::Planar(s) => verify_sampled(input, s, scenario, radius, goal_tolerance)?,
            AnySampled::Spatial(s) => verify_sampled(input, s, scenario, radius, goal_tolerance)?,
        }
    };
    if json {
        println!("{}", serde_json::to_string_pretty(&report).expect("serialisable"));
    } else {
        print_report(&report, &format!("formshift verify {}", input.display()));
    }
    if report.passed() {
        Ok(())
    } else {
        Err(infeasible(failure_reason(input, &report)))
    }
}
