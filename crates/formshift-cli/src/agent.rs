//! `formshift agent`: one agent's trajectory from the shared plan and its own start alone.

use crate::input::*;
use crate::output::*;
use crate::summary::*;
use crate::{bad_input, infeasible, Failure};
use formshift::plan::{AgentSpec, AnyPlan, UseError};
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
    let plan = load_plan(plan_path)?;
    let who = Who { index, start, scenario };
    match plan.dimension() {
        2 => run_agent_in::<2>(plan_path, &plan, who, csv, samples),
        _ => run_agent_in::<3>(plan_path, &plan, who, csv, samples),
    }
}

/// How the user named the agent: by index, by its own start, or by index in a scenario.
struct Who<'a> {
    index: Option<usize>,
    start: Option<&'a str>,
    scenario: Option<&'a Path>,
}

impl Who<'_> {
    /// The agent, as the plan needs it named.
    fn spec<const D: usize>(&self, plan_path: &Path, plan: &AnyPlan) -> Result<AgentSpec<D>, Failure> {
        let method = plan.method();
        if plan.holds_start() {
            if self.start.is_some() || self.scenario.is_some() {
                return Err(bad_input(format!(
                    "{}: a {method} plan holds every start position: give --index only",
                    plan_path.display()
                )));
            }
            let Some(index) = self.index else {
                return Err(bad_input(format!("{}: a {method} plan needs --index", plan_path.display())));
            };
            return Ok(AgentSpec::Index(index));
        }
        match (self.start, self.index, self.scenario) {
            (Some(text), None, None) => {
                let values: Result<Vec<f64>, _> = text.split(',').map(|x| x.trim().parse::<f64>()).collect();
                match values {
                    Ok(v) if v.len() == D && v.iter().all(|x| x.is_finite()) => Ok(AgentSpec::At {
                        start: std::array::from_fn(|i| v[i]),
                        index: None,
                    }),
                    _ => Err(bad_input(format!(
                        "--start: expected {D} finite numbers separated by commas (the plan is {D}-D), got \"{text}\""
                    ))),
                }
            }
            (None, Some(k), Some(path)) => {
                let formation = scenario_start::<D>(path)?;
                let Some(&p) = formation.get(k) else {
                    return Err(bad_input(format!(
                        "{}: --index: agent {k} does not exist (the scenario has {})",
                        path.display(),
                        count(formation.len(), "agent")
                    )));
                };
                Ok(AgentSpec::At { start: p, index: Some(k) })
            }
            _ => {
                let e = UseError::StartNeeded {
                    method: method.to_string(),
                };
                Err(bad_input(format!(
                    "{}: {e}: give --start x,y[,z], or --index with --scenario",
                    plan_path.display()
                )))
            }
        }
    }
}

/// Largest distance, relative to the coordinates' size (at least 1), of an agent's own
/// path from the plan's at the knots: the planner's own rounding is below 1e-9.
const DEVIATION_TOLERANCE: f64 = 1e-6;

/// One agent's motion from the shared plan and its own start, printed and written.
fn run_agent_in<const D: usize>(plan_path: &Path, plan: &AnyPlan, who: Who, csv: Option<PathBuf>, samples: usize) -> Result<(), Failure> {
    let spec = who.spec::<D>(plan_path, plan)?;
    let name = plan_path.display();
    let started = std::time::Instant::now();
    let mine = formshift::onboard::agent_motion::<D>(plan, spec).map_err(|e| match e {
        UseError::Agent { .. } => infeasible(format!("{name}: {e}")),
        _ => bad_input(format!("{name}: {e}")),
    })?;
    let seconds = started.elapsed().as_secs_f64();
    let law = mine.motion.law();
    match mine.index {
        Some(k) if plan.holds_start() => println!(
            "formshift agent {k} of {}: computed from the shared plan and its own start alone",
            plan.agents()
        ),
        Some(k) => println!("formshift agent {k}: computed from the shared plan and its own start alone"),
        None => println!("formshift agent: computed from the shared plan and its own start alone"),
    }
    println!("  {}, {}", mine.how, time_text(seconds));
    let goal = mine.goal.map_or(String::new(), |g| format!(" (goal point {g})"));
    println!(
        "  start {} → end {}{goal} at t = {:.4} s",
        fmt_vec(&mine.start),
        fmt_vec(&mine.end),
        law.duration()
    );
    if let Some(d) = mine.deviation {
        println!("  largest distance from the centralised plan at the knots: {d:.3e}");
        // An agent's own path is the plan's to rounding: more means the shared data and
        // the path in the file disagree (one was edited), and neither can be trusted.
        let scale = mine.start.iter().chain(&mine.end).fold(1.0f64, |m, x| m.max(x.abs()));
        let tolerance = DEVIATION_TOLERANCE * scale;
        if d.is_nan() || d > tolerance {
            let key = match plan {
                AnyPlan::Homotopy(p) if p.waypoints.is_some() => "waypoints",
                AnyPlan::Homotopy(_) => "homotopy",
                _ => "lines",
            };
            return Err(bad_input(format!(
                "{name}: {key}: agent {}'s own path from the shared data is {d:.3e} from the plan's path (at most {tolerance:.1e}): the file's shared data and path disagree",
                mine.index.unwrap_or(0)
            )));
        }
    }
    if let (Some(own), Some(planned)) = (mine.goal, mine.planned_goal) {
        if own != planned {
            return Err(infeasible(format!(
                "{name}: agent {} reached goal {own} but the centralised plan has goal {planned}",
                mine.index.unwrap_or(0)
            )));
        }
    }
    if let Some(path) = csv {
        let mut bytes = Vec::new();
        write_csv_with_ids(&mut bytes, &mine.motion, law, samples, &[mine.index.unwrap_or(0)]).expect("writing to memory cannot fail");
        write_all(vec![(path, bytes)])?;
    }
    Ok(())
}

/// A short duration in the unit that reads best.
fn time_text(seconds: f64) -> String {
    if seconds < 1e-3 {
        format!("{:.3} µs", seconds * 1e6)
    } else {
        format!("{:.3} ms", seconds * 1e3)
    }
}
