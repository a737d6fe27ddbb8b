//! `formshift agent`: one agent's trajectory from the shared plan and its own start alone.

use crate::input::*;
use crate::output::*;
use crate::summary::*;
use crate::{bad_input, infeasible, Failure};
use formshift::continuum::{self, AffineFormation};
use formshift::homotopy::{self, agent_path};
use formshift::path::{HermitePath, Point};
use formshift::plan::{AnyPlan, ContinuumPlanFile, HomotopyPlanFile};
use formshift::trajectory::write_csv_with_ids;
use std::path::{Path, PathBuf};

/// The arguments of `formshift agent`.
#[derive(clap::Args)]
pub(crate) struct AgentArgs {
    /// Plan file written by `formshift plan --out`.
    pub plan: PathBuf,
    /// Agent index (0-based, order of agents.start). Continuum plans hold no
    /// agent positions: give --start, or --index with --scenario.
    #[arg(long)]
    pub index: Option<usize>,
    /// The agent's own start position, "x,y" or "x,y,z" (continuum plans).
    #[arg(long, allow_hyphen_values = true)]
    pub start: Option<String>,
    /// Scenario holding the start formation (continuum plans, with --index).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Write the agent's sampled trajectory (t,agent,x,y) here.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Number of samples for --csv.
    #[arg(long, default_value_t = 201)]
    pub samples: usize,
}

/// Runs `formshift agent`.
pub(crate) fn run(a: AgentArgs) -> Result<(), Failure> {
    run_agent(&a.plan, a.index, a.start.as_deref(), a.scenario.as_deref(), a.csv, a.samples)
}

fn run_agent(
    plan_path: &Path,
    index: Option<usize>,
    start: Option<&str>,
    scenario: Option<&Path>,
    csv: Option<PathBuf>,
    samples: usize,
) -> Result<(), Failure> {
    check_samples(samples)?;
    let inputs: Vec<&Path> = std::iter::once(plan_path).chain(scenario).collect();
    distinct_outputs(&inputs, &[("--csv", &csv)])?;
    match load_plan(plan_path)? {
        AnyPlan::Homotopy(plan) => {
            let Some(index) = index else {
                return Err(bad_input(format!("{}: a homotopy plan needs --index", plan_path.display())));
            };
            if start.is_some() || scenario.is_some() {
                return Err(bad_input(format!(
                    "{}: a homotopy plan holds every start position: give --index only",
                    plan_path.display()
                )));
            }
            run_agent_homotopy(plan_path, &plan, index, csv, samples)
        }
        AnyPlan::Continuum(plan) => match plan.dimension {
            2 => run_agent_continuum::<2>(plan_path, &plan, index, start, scenario, csv, samples),
            _ => run_agent_continuum::<3>(plan_path, &plan, index, start, scenario, csv, samples),
        },
    }
}

pub(crate) fn run_agent_continuum<const D: usize>(
    plan_path: &Path,
    plan: &ContinuumPlanFile,
    index: Option<usize>,
    start: Option<&str>,
    scenario: Option<&Path>,
    csv: Option<PathBuf>,
    samples: usize,
) -> Result<(), Failure> {
    let map = plan
        .affine_map::<D>()
        .map_err(|e| bad_input(format!("{}: {e}", plan_path.display())))?;
    let (me, id): (Point<D>, usize) = match (start, index, scenario) {
        (Some(text), None, None) => {
            let values: Result<Vec<f64>, _> = text.split(',').map(|x| x.trim().parse::<f64>()).collect();
            match values {
                Ok(v) if v.len() == D && v.iter().all(|x| x.is_finite()) => (std::array::from_fn(|i| v[i]), 0),
                _ => {
                    return Err(bad_input(format!(
                        "--start: expected {D} finite numbers separated by commas (the plan is {D}-D), got \"{text}\""
                    )))
                }
            }
        }
        (None, Some(k), Some(path)) => {
            let formation = continuum_start::<D>(path)?;
            let Some(&p) = formation.get(k) else {
                return Err(bad_input(format!(
                    "{}: --index: agent {k} does not exist (the scenario has {})",
                    path.display(),
                    count(formation.len(), "agent")
                )));
            };
            (p, k)
        }
        _ => {
            return Err(bad_input(format!(
                "{}: a continuum plan holds no agent positions (it is the map alone): give --start x,y[,z], or --index with --scenario",
                plan_path.display()
            )))
        }
    };
    let started = std::time::Instant::now();
    let law = plan.time_law.clone();
    let end = continuum::agent_position(&map, &law, &me, law.duration());
    let seconds = started.elapsed().as_secs_f64();
    println!(
        "formshift agent: computed from the shared map ({} numbers) and its own start alone",
        map_size(&plan.map)
    );
    println!(
        "  start {} → end {} at t = {:.4} s ({:.3} µs)",
        fmt_vec(&me),
        fmt_vec(&end),
        law.duration(),
        seconds * 1e6
    );
    if let Some(path) = csv {
        let single = [me];
        let formation = AffineFormation { map: &map, start: &single };
        let mut bytes = Vec::new();
        write_csv_with_ids(&mut bytes, &formation, &law, samples, &[id]).expect("writing to memory cannot fail");
        write_all(vec![(path, bytes)])?;
    }
    Ok(())
}

pub(crate) fn map_size(spec: &formshift::continuum::MapSpec) -> usize {
    match spec {
        formshift::continuum::MapSpec::Polar {
            center,
            shift,
            generator,
            log_stretch,
        } => center.len() + shift.len() + generator.iter().map(Vec::len).sum::<usize>() + log_stretch.iter().map(Vec::len).sum::<usize>(),
        formshift::continuum::MapSpec::Polynomial { q, b } => {
            q.iter().flatten().map(Vec::len).sum::<usize>() + b.iter().map(Vec::len).sum::<usize>()
        }
    }
}

pub(crate) fn run_agent_homotopy(
    plan_path: &Path,
    plan: &HomotopyPlanFile,
    index: usize,
    csv: Option<PathBuf>,
    samples: usize,
) -> Result<(), Failure> {
    let shared = plan.shared().ok_or_else(|| {
        bad_input(format!(
            "{}: the plan has no homotopy section (method \"{}\")",
            plan_path.display(),
            plan.method
        ))
    })?;
    let started = std::time::Instant::now();
    let mine = agent_path(&shared, index).map_err(|e| match e {
        homotopy::AgentError::NoSuchAgent { .. } => bad_input(format!("{}: --index: {e}", plan_path.display())),
        _ => infeasible(format!("{}: agent {index}: {e}", plan_path.display())),
    })?;
    let seconds = started.elapsed().as_secs_f64();
    let n = plan.path.agents();
    let mut deviation: f64 = 0.0;
    for (i, p) in mine.positions.iter().enumerate() {
        let q = plan.path.positions()[i * n + index];
        deviation = deviation.max(((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt());
    }
    println!("formshift agent {index} of {n}: computed from the shared plan and its own start alone");
    println!(
        "  start ({:.6}, {:.6}) → goal {} at ({:.6}, {:.6})",
        plan.start[index][0], plan.start[index][1], mine.goal, plan.goal[mine.goal][0], plan.goal[mine.goal][1]
    );
    let how = match shared.tracking {
        homotopy::Tracking::PerRoot => "its own root tracked again step by step, as the planner did",
        homotopy::Tracking::Joint => "its root converged at each knot",
    };
    println!(
        "  {} knots, {} O(n) corrector iterations ({how}), {:.3} ms",
        mine.knots.len(),
        mine.newton_iterations,
        seconds * 1e3
    );
    println!("  largest distance from the centralised plan at the knots: {deviation:.3e}");
    if mine.goal != plan.goal_of[index] {
        return Err(infeasible(format!(
            "agent {index} reached goal {} but the centralised plan has goal {}",
            mine.goal, plan.goal_of[index]
        )));
    }
    if let Some(path) = csv {
        let single = HermitePath::try_new(mine.knots.clone(), 1, mine.positions.clone(), mine.derivatives.clone())
            .map_err(|e| infeasible(format!("{}: agent {index}: its own path is not valid: {e}", plan_path.display())))?;
        let mut bytes = Vec::new();
        write_csv_with_ids(&mut bytes, &single, &plan.time_law, samples, &[index]).expect("writing to memory cannot fail");
        write_all(vec![(path, bytes)])?;
    }
    Ok(())
}
