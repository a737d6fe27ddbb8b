//! `formshift verify`: the independent verifier on a plan file or a trajectory CSV.

use crate::input::*;
use crate::summary::*;
use crate::{bad_input, infeasible, Failure};
use formshift::path::Point;
use formshift::plan::{AnyPlan, ContinuumPlanFile};
use formshift::scenario::{AnyScenario, ContinuumProblem};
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

pub(crate) fn verify_continuum<const D: usize>(
    input: &Path,
    plan: &ContinuumPlanFile,
    start: Vec<Point<D>>,
    goal: Option<Vec<Point<D>>>,
    radius: f64,
    goal_tolerance: Option<f64>,
) -> Result<Report, Failure> {
    let map = plan.affine_map::<D>().map_err(|e| bad_input(format!("{}: {e}", input.display())))?;
    Ok(verify(
        &Trajectories::Affine {
            map,
            start,
            law: plan.time_law.clone(),
        },
        &VerifyOptions {
            radius,
            goal,
            goal_tolerance,
        },
    ))
}

/// Verifies sampled trajectories in D dimensions against the scenario's goal, if any;
/// `other_dimension_goal` says the scenario was of the other dimension.
pub(crate) fn verify_sampled<const D: usize>(
    input: &Path,
    sampled: formshift::verify::Sampled<D>,
    goal: Option<Vec<Point<D>>>,
    other_dimension_goal: bool,
    radius: Option<f64>,
    goal_tolerance: Option<f64>,
) -> Result<Report, Failure> {
    if other_dimension_goal {
        return Err(bad_input(format!(
            "{}: {D}-D trajectories cannot be checked against a {}-D scenario's goal",
            input.display(),
            5 - D
        )));
    }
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
        radius: radius.unwrap_or(0.0),
        goal,
        goal_tolerance,
    };
    Ok(verify(&Trajectories::Sampled(sampled), &options))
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
    // The goal the final positions must reach, by dimension.
    let (goal2, goal3): (Option<Vec<Point<2>>>, Option<Vec<Point<3>>>) = match &loaded {
        None => (None, None),
        Some((_, AnyScenario::Homotopy(h))) => (Some(h.goal.clone()), None),
        Some((_, AnyScenario::Continuum(c))) => match &c.problem {
            ContinuumProblem::Planar(p) => (p.goal_positions(), None),
            ContinuumProblem::Spatial(p) => (None, p.goal_positions()),
        },
    };
    let text = read(input)?;
    let is_plan = text.trim_start().starts_with('{');
    let report = if is_plan {
        match load_plan(input)? {
            AnyPlan::Homotopy(plan) => {
                if goal3.is_some() {
                    return Err(bad_input(format!(
                        "{}: a 2-D plan cannot be checked against a 3-D scenario",
                        input.display()
                    )));
                }
                let plan = plan.into_parts();
                let options = VerifyOptions {
                    radius: radius.unwrap_or(plan.radius),
                    goal: Some(goal2.unwrap_or_else(|| plan.goal.clone())),
                    goal_tolerance,
                };
                verify(
                    &Trajectories::Planned {
                        path: plan.path,
                        law: plan.time_law,
                    },
                    &options,
                )
            }
            AnyPlan::Continuum(plan) => {
                let Some((scenario_path, _)) = &loaded else {
                    return Err(bad_input(format!(
                        "{}: a continuum plan holds no agent positions (it is the map alone): give --scenario with the start formation",
                        input.display()
                    )));
                };
                let r = radius.unwrap_or(plan.radius);
                if plan.dimension == 2 {
                    let start = continuum_start::<2>(scenario_path)?;
                    verify_continuum(input, &plan, start, goal2, r, goal_tolerance)?
                } else {
                    let start = continuum_start::<3>(scenario_path)?;
                    verify_continuum(input, &plan, start, goal3, r, goal_tolerance)?
                }
            }
        }
    } else {
        let sampled = read_csv(&text).map_err(|e| bad_input(format!("{}: {e}", input.display())))?;
        match sampled {
            AnySampled::Planar(s) => verify_sampled(input, s, goal2, goal3.is_some(), radius, goal_tolerance)?,
            AnySampled::Spatial(s) => verify_sampled(input, s, goal3, goal2.is_some(), radius, goal_tolerance)?,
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
