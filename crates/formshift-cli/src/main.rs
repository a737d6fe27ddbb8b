//! The formshift command-line program.
//!
//! Exit codes: 0 planned (or verified) and certified, 1 no collision-free plan (or a
//! check failed), 2 bad input. No output file is written unless the run succeeds.

mod render;

use clap::{Parser, Subcommand};
use formshift::homotopy::{self, agent_path, HomotopyOptions, HomotopyPlan};
use formshift::path::{GroupPath, HermitePath};
use formshift::plan::{HomotopySection, Plan, PLAN_FORMAT, PLAN_VERSION};
use formshift::scenario::{Format, Scenario};
use formshift::timing::TimeLaw;
use formshift::trajectory::{read_csv, write_csv, write_csv_with_ids, AnySampled};
use formshift::verify::{verify, Report, Trajectories, VerifyOptions};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "formshift", version, about = "Collision-free formation change for groups of mobile agents")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Plan a formation change from a scenario file (TOML or JSON) and verify it.
    Plan {
        /// Scenario file.
        scenario: PathBuf,
        /// Write the plan (JSON) here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write sampled trajectories (t,agent,x,y) here.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Number of samples over [0, T] for --csv, both ends included.
        #[arg(long, default_value_t = 201)]
        samples: usize,
        /// Draw the trajectories (SVG) here.
        #[arg(long)]
        svg: Option<PathBuf>,
        /// Print the summary as JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Compute one agent's trajectory from the shared plan and its own start alone.
    Agent {
        /// Plan file written by `formshift plan --out`.
        plan: PathBuf,
        /// Agent index (0-based, order of agents.start).
        #[arg(long)]
        index: usize,
        /// Write the agent's sampled trajectory (t,agent,x,y) here.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Number of samples for --csv.
        #[arg(long, default_value_t = 201)]
        samples: usize,
    },
    /// Verify a plan file or a trajectory CSV from any tool.
    Verify {
        /// Plan (JSON) or trajectory CSV (t,agent,x,y), straight lines between samples.
        input: PathBuf,
        /// Agent radius: separation must exceed twice this.
        #[arg(long)]
        radius: Option<f64>,
        /// Scenario whose goal set the final positions must equal (CSV input).
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// Largest distance from a final position to its goal point (default 1e-9 of the goal diameter).
        #[arg(long)]
        goal_tolerance: Option<f64>,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// An error with its exit code.
struct Failure {
    code: u8,
    message: String,
}

fn bad_input(message: impl Into<String>) -> Failure {
    Failure {
        code: 2,
        message: message.into(),
    }
}

fn infeasible(message: impl Into<String>) -> Failure {
    Failure {
        code: 1,
        message: message.into(),
    }
}

fn read(path: &Path) -> Result<String, Failure> {
    std::fs::read_to_string(path).map_err(|e| bad_input(format!("{}: cannot read: {e}", path.display())))
}

/// Writes every output only after all of them are rendered, each through a
/// temporary file renamed into place, so a failure leaves no partial file.
fn write_all(outputs: Vec<(PathBuf, Vec<u8>)>) -> Result<(), Failure> {
    let mut staged = Vec::new();
    for (path, bytes) in &outputs {
        let tmp = path.with_file_name(format!(
            ".{}.formshift-tmp",
            path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
        ));
        if let Err(e) = std::fs::write(&tmp, bytes) {
            let _ = std::fs::remove_file(&tmp);
            for (t, _) in &staged {
                let _ = std::fs::remove_file(t);
            }
            return Err(bad_input(format!("{}: cannot write: {e}", path.display())));
        }
        staged.push((tmp, path.clone()));
    }
    for (tmp, path) in &staged {
        if let Err(e) = std::fs::rename(tmp, path) {
            for (t, _) in &staged {
                let _ = std::fs::remove_file(t);
            }
            return Err(bad_input(format!("{}: cannot write: {e}", path.display())));
        }
    }
    Ok(())
}

fn csv_bytes<P: GroupPath<2>>(path: &P, law: &TimeLaw, samples: usize) -> Vec<u8> {
    let mut buf = Vec::new();
    write_csv(&mut buf, path, law, samples).expect("writing to memory cannot fail");
    buf
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Plan {
            scenario,
            out,
            csv,
            samples,
            svg,
            json,
        } => run_plan(&scenario, out, csv, samples, svg, json),
        Command::Agent { plan, index, csv, samples } => run_agent(&plan, index, csv, samples),
        Command::Verify {
            input,
            radius,
            scenario,
            goal_tolerance,
            json,
        } => run_verify(&input, radius, scenario.as_deref(), goal_tolerance, json),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("formshift: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

fn load_scenario(path: &Path) -> Result<Scenario, Failure> {
    let text = read(path)?;
    let name = path.display().to_string();
    Scenario::parse(&text, Format::of_path(&name), &name).map_err(|e| bad_input(e.to_string()))
}

fn run_plan(
    scenario_path: &Path,
    out: Option<PathBuf>,
    csv: Option<PathBuf>,
    samples: usize,
    svg: Option<PathBuf>,
    json: bool,
) -> Result<(), Failure> {
    if samples < 2 {
        return Err(bad_input(format!("--samples must be at least 2 (both ends), got {samples}")));
    }
    let scenario = load_scenario(scenario_path)?;
    let started = std::time::Instant::now();
    let options = HomotopyOptions {
        gamma: scenario.homotopy.gamma,
        candidates: scenario.homotopy.candidates,
        ..Default::default()
    };
    let planned =
        homotopy::plan(&scenario.start, &scenario.goal, &options).map_err(|e| infeasible(format!("{}: {e}", scenario_path.display())))?;
    let planning_seconds = started.elapsed().as_secs_f64();
    let law = scenario.time_law;
    let report = verify(
        &Trajectories::Planned {
            path: planned.path.clone(),
            law,
        },
        &VerifyOptions {
            radius: scenario.radius,
            goal: Some(scenario.goal.clone()),
            goal_tolerance: None,
        },
    );
    let plan = to_plan(&scenario, &planned, report.clone());
    if json {
        let summary = serde_json::json!({
            "name": scenario.name,
            "agents": scenario.start.len(),
            "planning_seconds": planning_seconds,
            "homotopy": plan.homotopy,
            "verification": report,
        });
        println!("{}", serde_json::to_string_pretty(&summary).expect("serialisable"));
    } else {
        print_plan_summary(&scenario, &planned, planning_seconds);
        print_report(&report, "verification (independent of the planner)");
    }
    if !report.passed() {
        return Err(infeasible(failure_reason(&report)));
    }
    let mut outputs = Vec::new();
    if let Some(path) = out {
        outputs.push((path, serde_json::to_vec_pretty(&plan).expect("serialisable")));
    }
    if let Some(path) = csv {
        outputs.push((path, csv_bytes(&planned.path, &law, samples)));
    }
    if let Some(path) = svg {
        outputs.push((
            path,
            render::svg(&scenario.name, &planned.path, &scenario.goal, scenario.radius).into_bytes(),
        ));
    }
    write_all(outputs)
}

fn failure_reason(report: &Report) -> String {
    let mut reasons = Vec::new();
    if !report.separation_ok() {
        if let Some(s) = &report.separation {
            reasons.push(format!(
                "certified separation {:.6} is not above 2 × radius = {:.6} (agents {} and {} at t = {:.4} s)",
                s.min,
                2.0 * report.radius,
                s.agents.0,
                s.agents.1,
                s.at_t
            ));
        }
    }
    if let Some(g) = &report.goal {
        if !g.reached {
            reasons.push(format!(
                "the goal set is not reached: {} agent(s) end farther than {:.3e} from a free goal point (largest error {:.3e}); first: agent {}",
                g.unmatched.len(),
                g.tolerance,
                g.max_error,
                g.unmatched.first().copied().unwrap_or(0)
            ));
        }
    }
    reasons.join("; ")
}

fn to_plan(scenario: &Scenario, planned: &HomotopyPlan, summary: Report) -> Plan {
    Plan {
        format: PLAN_FORMAT.into(),
        version: PLAN_VERSION,
        name: scenario.name.clone(),
        method: "homotopy".into(),
        dimension: 2,
        time_law: scenario.time_law,
        radius: scenario.radius,
        start: scenario.start.clone(),
        goal: scenario.goal.clone(),
        goal_of: planned.goal_of.clone(),
        homotopy: Some(HomotopySection {
            gamma: planned.shared.gamma,
            normalisation: planned.shared.normalisation,
            mu_knots: planned.shared.mu_knots.clone(),
            speed_factors: planned.shared.speed_factors.clone(),
            chosen: planned.chosen.clone(),
            straight: planned.straight.clone(),
            candidates: planned.candidates.clone(),
            straight_crossings: planned.straight_crossings.clone(),
        }),
        path: planned.path.clone(),
        summary,
    }
}

/// s* for display: plain in the middle, by ln λ* (λ* = s*/(1 - s*)) where s* is within 1e-4 of 0 or 1.
fn fmt_s(s: [f64; 2], mu: f64) -> String {
    if mu.abs() > 9.2 && s[1].abs() < 1e-6 {
        format!("s*/(1-s*) = e^{mu:.3}")
    } else {
        fmt_c(s)
    }
}

fn fmt_c(z: [f64; 2]) -> String {
    if z[1] >= 0.0 {
        format!("{:.4}+{:.4}i", z[0], z[1])
    } else {
        format!("{:.4}{:.4}i", z[0], z[1])
    }
}

fn print_plan_summary(scenario: &Scenario, planned: &HomotopyPlan, seconds: f64) {
    let n = scenario.start.len();
    println!("formshift plan: {} ({n} agents, homotopy, {:.3} s to plan)", scenario.name, seconds);
    let c = &planned.chosen;
    println!("  γ = {} (angle {:.4} rad)", fmt_c(c.gamma), c.angle);
    match scenario.homotopy.gamma {
        homotopy::GammaChoice::Auto => {
            println!(
                "  auto: {} candidates on the unit circle; chosen: largest certified separation among paths within 25% of the shortest",
                planned.candidates.len()
            );
            let certified = planned
                .candidates
                .iter()
                .filter(|c| c.failure.is_none() && c.separation.is_some())
                .count();
            let failed = planned.candidates.iter().filter(|c| c.failure.is_some()).count();
            println!(
                "    {certified} certified, {failed} failed, {} skipped (their separation at the knots was already no better)",
                planned.candidates.len() - certified - failed
            );
        }
        homotopy::GammaChoice::Straight => println!("  straight line in polynomial space (the text's γ = 1)"),
        homotopy::GammaChoice::Fixed(_) => println!("  γ as given"),
    }
    println!(
        "  chosen path:   separation {:.6}, total length {:.4}, {} knots",
        c.separation.unwrap_or(0.0),
        c.length,
        c.knots
    );
    match &planned.straight {
        Some(s) if s.failure.is_none() => println!(
            "  straight path: separation {:.6}, total length {:.4}",
            s.separation.unwrap_or(0.0),
            s.length
        ),
        Some(s) => println!("  straight path: failed: {}", s.failure.as_deref().unwrap_or("")),
        None => {}
    }
    if let Some(cross) = &planned.straight_crossings {
        let on: Vec<_> = cross.iter().filter(|c| c.on_path).collect();
        if cross.len() <= 12 {
            let list: Vec<String> = cross.iter().map(|c| fmt_s(c.s, c.mu)).collect();
            println!(
                "  straight-path crossing parameters s* (Sec. III.B.2, by Wronskian roots): {}",
                list.join(", ")
            );
        } else {
            println!("  straight-path crossing parameters: {} computed (by Wronskian roots)", cross.len());
        }
        if on.is_empty() {
            println!("    none is real in [0, 1]: the straight path avoids the discriminant variety");
        } else {
            for c in on {
                println!(
                    "    real in [0, 1]: s* = {} at ({:.4}, {:.4}): the straight path makes two agents meet",
                    fmt_s(c.s, c.mu),
                    c.at[0],
                    c.at[1]
                );
            }
        }
    }
    let st = &planned.stats;
    println!(
        "  tracking: {} steps accepted, {} rejected ({} predictor, {} corrector, {} isolation), {} sweeps",
        st.accepted, st.rejected, st.rejected_predictor, st.rejected_corrector, st.rejected_isolation, st.sweeps
    );
    println!(
        "    {:.1}% of roots active per sweep on average (the rest frozen at a start or goal point); worst inclusion-disc ratio {:.2e}",
        100.0 * st.root_evaluations as f64 / (st.sweeps.max(1) * n) as f64,
        st.worst_disc_ratio
    );
}

fn print_report(r: &Report, title: &str) {
    println!("{title}:");
    println!("  agents {}, duration {:.4} s", r.agents, r.duration);
    match &r.separation {
        Some(s) => {
            println!(
                "  min separation   {:.6} (certified ≥ {:.6}) at t = {:.4} s, agents {} and {}",
                s.attained, s.min, s.at_t, s.agents.0, s.agents.1
            );
            if let (Some(a), Some(b), Some(ratio)) = (r.start_separation, r.end_separation, r.separation_ratio()) {
                println!("  at the endpoints {a:.6} (start), {b:.6} (goal); along the path / endpoints = {ratio:.4}");
            }
            if r.radius > 0.0 {
                println!(
                    "  agent radius {}: clearance {:.6} {}",
                    r.radius,
                    s.min - 2.0 * r.radius,
                    if r.separation_ok() { "ok" } else { "TOO SMALL" }
                );
            }
        }
        None => println!("  min separation   n/a (one agent)"),
    }
    if let Some(g) = &r.goal {
        println!(
            "  goal set reached {} (largest error {:.3e}, tolerance {:.3e})",
            if g.reached { "yes" } else { "NO" },
            g.max_error,
            g.tolerance
        );
    }
    let basis = match r.motion_basis {
        formshift::verify::MotionBasis::Certified => "certified over continuous time",
        formshift::verify::MotionBasis::PiecewiseLinear => "straight lines between samples; acceleration by finite differences",
    };
    println!(
        "  max speed        {:.6} (≤ {:.6}) agent {} at t = {:.4} s",
        r.speed.attained, r.speed.bound, r.speed.agent, r.speed.at_t
    );
    println!(
        "  max acceleration {:.6} (≤ {:.6}) agent {} at t = {:.4} s ({basis})",
        r.acceleration.attained, r.acceleration.bound, r.acceleration.agent, r.acceleration.at_t
    );
    println!("  result: {}", if r.passed() { "PASS" } else { "FAIL" });
}

fn load_plan(path: &Path) -> Result<Plan, Failure> {
    let text = read(path)?;
    Plan::from_json(&text).map_err(|e| bad_input(format!("{}: {e}", path.display())))
}

fn run_agent(plan_path: &Path, index: usize, csv: Option<PathBuf>, samples: usize) -> Result<(), Failure> {
    if samples < 2 {
        return Err(bad_input(format!("--samples must be at least 2, got {samples}")));
    }
    let plan = load_plan(plan_path)?;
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
    let n = plan.path.agents;
    let mut deviation: f64 = 0.0;
    for (i, p) in mine.positions.iter().enumerate() {
        let q = plan.path.positions[i * n + index];
        deviation = deviation.max(((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt());
    }
    println!("formshift agent {index} of {n}: computed from the shared plan and its own start alone");
    println!(
        "  start ({:.6}, {:.6}) → goal {} at ({:.6}, {:.6})",
        plan.start[index][0], plan.start[index][1], mine.goal, plan.goal[mine.goal][0], plan.goal[mine.goal][1]
    );
    println!(
        "  {} knots, {} Newton iterations of O(n) each, {:.3} ms",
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
        let single = HermitePath {
            knots: mine.knots.clone(),
            agents: 1,
            positions: mine.positions.clone(),
            derivatives: mine.derivatives.clone(),
        };
        let mut bytes = Vec::new();
        write_csv_with_ids(&mut bytes, &single, &plan.time_law, samples, &[index]).expect("writing to memory cannot fail");
        write_all(vec![(path, bytes)])?;
    }
    Ok(())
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
    let goal_from_scenario = scenario.map(load_scenario).transpose()?.map(|s| s.goal);
    let text = read(input)?;
    let is_plan = text.trim_start().starts_with('{');
    let report = if is_plan {
        let plan = load_plan(input)?;
        let options = VerifyOptions {
            radius: radius.unwrap_or(plan.radius),
            goal: Some(goal_from_scenario.unwrap_or_else(|| plan.goal.clone())),
            goal_tolerance,
        };
        verify(
            &Trajectories::Planned {
                path: plan.path,
                law: plan.time_law,
            },
            &options,
        )
    } else {
        let sampled = read_csv(&text).map_err(|e| bad_input(format!("{}: {e}", input.display())))?;
        match sampled {
            AnySampled::Planar(s) => {
                if let Some(g) = &goal_from_scenario {
                    if g.len() != s.agents {
                        return Err(bad_input(format!(
                            "{}: has {} agents but the scenario's agents.goal has {}",
                            input.display(),
                            s.agents,
                            g.len()
                        )));
                    }
                }
                let options = VerifyOptions {
                    radius: radius.unwrap_or(0.0),
                    goal: goal_from_scenario,
                    goal_tolerance,
                };
                verify(&Trajectories::Sampled(s), &options)
            }
            AnySampled::Spatial(s) => {
                if goal_from_scenario.is_some() {
                    return Err(bad_input(format!(
                        "{}: 3-D trajectories cannot be checked against a 2-D scenario's goal",
                        input.display()
                    )));
                }
                let options = VerifyOptions {
                    radius: radius.unwrap_or(0.0),
                    goal: None,
                    goal_tolerance,
                };
                verify(&Trajectories::Sampled(s), &options)
            }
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
        Err(infeasible(failure_reason(&report)))
    }
}
