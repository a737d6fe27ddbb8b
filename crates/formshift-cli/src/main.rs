//! The formshift command-line program.
//!
//! Exit codes: 0 planned (or verified) and certified, 1 no collision-free plan (or a
//! check failed), 2 bad input, 141 stdout closed by its reader. No output file is
//! written unless the run succeeds.

/// `println!` that ends the program quietly when stdout is closed (`formshift plan … |
/// head`) instead of panicking, with the status a shell gives a process ended by
/// SIGPIPE (128 + 13). Defined before the modules, so it is theirs too.
macro_rules! println {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if writeln!(std::io::stdout(), $($arg)*).is_err() {
            std::process::exit(141);
        }
    }};
}

mod progress;
mod render;
mod track;

use clap::{Parser, Subcommand};
use formshift::continuum::{self, AffineFormation, ContinuumPlan};
use formshift::homotopy::{self, agent_path, HomotopyPlan};
use formshift::path::{GroupPath, HermitePath, Point};
use formshift::pipeline;
use formshift::plan::{AnyPlan, ContinuumPlanFile, Plan};
use formshift::scenario::{AnyScenario, ContinuumProblem, ContinuumScenario, ContinuumSetup, Format, Scenario};
use formshift::timing::{optimal, TimeLaw};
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
        /// Agent index (0-based, order of agents.start). Continuum plans hold no
        /// agent positions: give --start, or --index with --scenario.
        #[arg(long)]
        index: Option<usize>,
        /// The agent's own start position, "x,y" or "x,y,z" (continuum plans).
        #[arg(long, allow_hyphen_values = true)]
        start: Option<String>,
        /// Scenario holding the start formation (continuum plans, with --index).
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// Write the agent's sampled trajectory (t,agent,x,y) here.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Number of samples for --csv.
        #[arg(long, default_value_t = 201)]
        samples: usize,
    },
    /// Simulate unicycle robots following a plan with Kanayama's tracking law.
    Track {
        /// Plan file written by `formshift plan --out` (2-D).
        plan: PathBuf,
        /// Scenario holding the start formation (continuum plans).
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// Controller gains "K_x,K_y,K_θ" (default: scaled to the plan, see docs/tracking.md).
        #[arg(long, allow_hyphen_values = true)]
        gains: Option<String>,
        /// Every robot's initial pose minus its reference pose, "dx,dy,dθ" (world frame, radians).
        #[arg(long, allow_hyphen_values = true)]
        initial_error: Option<String>,
        /// Largest forward speed |v| of a robot.
        #[arg(long, allow_hyphen_values = true)]
        max_speed: Option<f64>,
        /// Largest turn rate |ω| of a robot, rad/s.
        #[arg(long, allow_hyphen_values = true)]
        max_turn_rate: Option<f64>,
        /// Number of RK4 steps over [0, T] (default: from the closed loop's fastest rate; rounded up to a multiple of samples − 1).
        #[arg(long)]
        steps: Option<usize>,
        /// Write the tracked trajectories (t,agent,x,y) here.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Number of samples over [0, T] for --csv, both ends included.
        #[arg(long, default_value_t = 201)]
        samples: usize,
        /// Draw reference and tracked paths (SVG) here.
        #[arg(long)]
        svg: Option<PathBuf>,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Verify a plan file or a trajectory CSV from any tool.
    Verify {
        /// Plan (JSON) or trajectory CSV (t,agent,x,y), straight lines between samples.
        input: PathBuf,
        /// Agent radius: separation must exceed twice this.
        #[arg(long)]
        radius: Option<f64>,
        /// Scenario whose goal set the final positions must equal (CSV input); for a
        /// continuum plan, the scenario holding the start formation.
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

/// Where a file is, for comparing two names of it: its directory resolved (links,
/// `..`), and its own name. An output's directory must exist.
fn identity(path: &Path, role: &str) -> Result<PathBuf, Failure> {
    if let Ok(full) = path.canonicalize() {
        return Ok(full);
    }
    let name = path
        .file_name()
        .ok_or_else(|| bad_input(format!("{role} {}: not a file name", path.display())))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let dir = dir
        .canonicalize()
        .map_err(|e| bad_input(format!("{role} {}: cannot write there: {}: {e}", path.display(), dir.display())))?;
    Ok(dir.join(name))
}

/// Refuses, before any work, outputs that name the same file as each other or as an
/// input (`plan s.toml --out s.toml` would overwrite the scenario). `outputs` pairs
/// each option with its file.
fn distinct_outputs(inputs: &[&Path], outputs: &[(&str, &Option<PathBuf>)]) -> Result<(), Failure> {
    let mut seen: Vec<(String, PathBuf)> = Vec::new();
    for input in inputs {
        if let Ok(full) = input.canonicalize() {
            seen.push((format!("the input {}", input.display()), full));
        }
    }
    for (option, path) in outputs {
        let Some(path) = path else { continue };
        let full = identity(path, option)?;
        if let Some((other, _)) = seen.iter().find(|(_, p)| *p == full) {
            return Err(bad_input(format!("{option} {}: is the same file as {other}", path.display())));
        }
        seen.push((format!("{option} {}", path.display()), full));
    }
    Ok(())
}

/// Writes every output only after all of them are rendered, each through a
/// temporary file beside it renamed into place, so a failure leaves no partial file.
fn write_all(outputs: Vec<(PathBuf, Vec<u8>)>) -> Result<(), Failure> {
    let mut staged: Vec<(PathBuf, PathBuf)> = Vec::new();
    let discard = |staged: &[(PathBuf, PathBuf)]| {
        for (tmp, _) in staged {
            let _ = std::fs::remove_file(tmp);
        }
    };
    for (path, bytes) in &outputs {
        // The process id keeps two runs writing the same target apart.
        let tmp = path.with_file_name(format!(
            ".{}.{}.formshift-tmp",
            path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
            std::process::id()
        ));
        if let Err(e) = std::fs::write(&tmp, bytes) {
            let _ = std::fs::remove_file(&tmp);
            discard(&staged);
            return Err(bad_input(format!("{}: cannot write: {e}", path.display())));
        }
        staged.push((tmp, path.clone()));
    }
    for (i, (tmp, path)) in staged.iter().enumerate() {
        if let Err(e) = std::fs::rename(tmp, path) {
            discard(&staged[i..]);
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
        Command::Agent {
            plan,
            index,
            start,
            scenario,
            csv,
            samples,
        } => run_agent(&plan, index, start.as_deref(), scenario.as_deref(), csv, samples),
        Command::Track {
            plan,
            scenario,
            gains,
            initial_error,
            max_speed,
            max_turn_rate,
            steps,
            csv,
            samples,
            svg,
            json,
        } => track::run_track(track::TrackArgs {
            plan,
            scenario,
            gains,
            initial_error,
            max_speed,
            max_turn_rate,
            steps,
            csv,
            samples,
            svg,
            json,
        }),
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

/// Most samples a CSV may have: 10 million sample times (with the agents, the rows
/// are bounded again by [`MAX_CSV_ROWS`]).
const MAX_SAMPLES: usize = 10_000_000;

/// Most rows a CSV may have (about 5 GB of text).
const MAX_CSV_ROWS: u64 = 100_000_000;

/// `--samples`: at least both ends, at most [`MAX_SAMPLES`].
fn check_samples(samples: usize) -> Result<(), Failure> {
    if samples < 2 {
        return Err(bad_input(format!("--samples must be at least 2 (both ends), got {samples}")));
    }
    if samples > MAX_SAMPLES {
        return Err(bad_input(format!(
            "--samples {samples} is more than {MAX_SAMPLES}: the CSV would take about {} of memory and disk",
            bytes(samples as f64 * 60.0)
        )));
    }
    Ok(())
}

/// `--samples` for `agents` agents: the rows within [`MAX_CSV_ROWS`].
fn check_rows(samples: usize, agents: usize) -> Result<(), Failure> {
    let rows = samples as u64 * agents as u64;
    if rows > MAX_CSV_ROWS {
        return Err(bad_input(format!(
            "--samples {samples} for {agents} agents is {rows} rows, more than {MAX_CSV_ROWS}: the CSV would take about {}; give fewer samples",
            bytes(rows as f64 * 60.0)
        )));
    }
    Ok(())
}

/// A byte count for a message.
fn bytes(b: f64) -> String {
    if b >= 1e9 {
        format!("{:.0} GB", b / 1e9)
    } else {
        format!("{:.0} MB", (b / 1e6).max(1.0))
    }
}

fn load_scenario(path: &Path) -> Result<AnyScenario, Failure> {
    let text = read(path)?;
    let name = path.display().to_string();
    AnyScenario::parse(&text, Format::of_path(&name), &name).map_err(|e| bad_input(e.to_string()))
}

fn run_plan(
    scenario_path: &Path,
    out: Option<PathBuf>,
    csv: Option<PathBuf>,
    samples: usize,
    svg: Option<PathBuf>,
    json: bool,
) -> Result<(), Failure> {
    check_samples(samples)?;
    distinct_outputs(&[scenario_path], &[("--out", &out), ("--csv", &csv), ("--svg", &svg)])?;
    let scenario = match load_scenario(scenario_path)? {
        AnyScenario::Homotopy(s) => s,
        AnyScenario::Continuum(c) => {
            let outputs = Outputs {
                out,
                csv,
                samples,
                svg,
                json,
            };
            return match &c.problem {
                ContinuumProblem::Planar(setup) => {
                    check_rows(outputs.csv.as_ref().map_or(0, |_| samples), setup.start.len())?;
                    run_plan_continuum(scenario_path, &c, setup, outputs)
                }
                ContinuumProblem::Spatial(setup) => {
                    check_rows(outputs.csv.as_ref().map_or(0, |_| samples), setup.start.len())?;
                    run_plan_continuum(scenario_path, &c, setup, outputs)
                }
            };
        }
    };
    check_rows(csv.as_ref().map_or(0, |_| samples), scenario.start.len())?;
    let progress = progress::Spinner::start(format!(
        "planning {} (homotopy{})",
        count(scenario.start.len(), "agent"),
        match scenario.homotopy.gamma {
            homotopy::GammaChoice::Auto => ", choosing γ".to_string(),
            _ => String::new(),
        }
    ));
    let outcome = pipeline::plan_homotopy(&scenario, &|stage| progress.on(stage))
        .map_err(|e| infeasible(format!("{}: {e}", scenario_path.display())))?;
    progress.finish();
    let pipeline::HomotopyOutcome {
        planned,
        law,
        timing,
        report,
        file: plan,
        planning_seconds,
    } = outcome;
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
        if let Some(t) = &timing {
            print_timing(t);
        }
        print_report(&report, "verification (independent of the planner)");
    }
    if !report.passed() {
        return Err(infeasible(failure_reason(scenario_path, &report)));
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
            render::svg(&scenario.name, &planned.path, &scenario.goal, scenario.radius, Some(&law)).into_bytes(),
        ));
    }
    write_all(outputs)
}

/// Output options of `plan`.
struct Outputs {
    out: Option<PathBuf>,
    csv: Option<PathBuf>,
    samples: usize,
    svg: Option<PathBuf>,
    json: bool,
}

fn fmt_vec(v: &[f64]) -> String {
    format!("({})", v.iter().map(|x| format!("{x:.6}")).collect::<Vec<_>>().join(", "))
}

fn run_plan_continuum<const D: usize>(
    scenario_path: &Path,
    scenario: &ContinuumScenario,
    setup: &ContinuumSetup<D>,
    outputs: Outputs,
) -> Result<(), Failure> {
    let progress = progress::Spinner::start(format!("planning {} (continuum, {D}-D)", count(setup.start.len(), "agent")));
    let outcome = pipeline::plan_continuum(scenario, setup, &|stage| progress.on(stage))
        .map_err(|e| infeasible(format!("{}: {e}", scenario_path.display())))?;
    progress.finish();
    let pipeline::ContinuumOutcome {
        planned,
        timing,
        report,
        agreement,
        file,
        planning_seconds,
    } = outcome;
    let agreement = agreement.map(|a| agreement_text(&a));
    if outputs.json {
        let summary = serde_json::json!({
            "name": scenario.name,
            "agents": setup.start.len(),
            "planning_seconds": planning_seconds,
            "continuum": {
                "map": file.map,
                "certificates": file.certificates,
                "quadratic": file.quadratic,
                "fit_residual": file.fit_residual,
            },
            "verification": report,
        });
        println!("{}", serde_json::to_string_pretty(&summary).expect("serialisable"));
    } else {
        print_continuum_summary(scenario, setup, &planned, planning_seconds);
        if let Some(t) = &timing {
            print_timing(t);
        }
        print_report(&report, "verification (independent of the planner)");
        if let Some(a) = &agreement {
            println!("  {a}");
        }
    }
    if !report.passed() {
        return Err(infeasible(failure_reason(scenario_path, &report)));
    }
    if let Some(a) = agreement.as_ref().filter(|a| !a.starts_with("planner and verifier agree")) {
        return Err(infeasible(a.clone()));
    }
    let formation = AffineFormation {
        map: &planned.map,
        start: &setup.start,
    };
    let mut files = Vec::new();
    if let Some(path) = outputs.out {
        files.push((path, serde_json::to_vec_pretty(&file).expect("serialisable")));
    }
    if let Some(path) = outputs.csv {
        let mut buf = Vec::new();
        write_csv(&mut buf, &formation, &planned.law, outputs.samples).expect("writing to memory cannot fail");
        files.push((path, buf));
    }
    if let Some(path) = outputs.svg {
        let goal: Vec<[f64; 2]> = setup.goal_positions().unwrap_or_default().iter().map(|p| [p[0], p[1]]).collect();
        let title = if D == 3 {
            format!("{} (seen from above: x, y)", scenario.name)
        } else {
            scenario.name.clone()
        };
        files.push((
            path,
            render::svg(&title, &render::TopView(&formation), &goal, scenario.radius, Some(&planned.law)).into_bytes(),
        ));
    }
    write_all(files)
}

/// The planner's exact closest approach against the verifier's bracket, in words.
fn agreement_text(a: &pipeline::Agreement) -> String {
    let [lo, hi] = a.bracket;
    if a.agrees {
        format!(
            "planner and verifier agree: exact closest approach {:.9} lies in the verifier's bracket [{lo:.9}, {hi:.9}]",
            a.exact
        )
    } else {
        format!(
            "planner and verifier DISAGREE: exact closest approach {:.9} outside the verifier's bracket [{lo:.9}, {hi:.9}]",
            a.exact
        )
    }
}

fn print_continuum_summary<const D: usize>(
    scenario: &ContinuumScenario,
    setup: &ContinuumSetup<D>,
    planned: &ContinuumPlan<D>,
    seconds: f64,
) {
    let n = setup.start.len();
    println!(
        "formshift plan: {} ({}, continuum, {D}-D, {:.3} s to plan)",
        scenario.name,
        count(n, "agent"),
        seconds
    );
    let rows: Vec<String> = planned.final_matrix.iter().map(|r| fmt_vec(r)).collect();
    println!(
        "  goal map Q_T = [{}], b_T = {}",
        rows.join(", "),
        fmt_vec(&planned.final_translation)
    );
    if let Some(r) = planned.fit_residual {
        println!("  fitted to the goal positions by least squares: largest residual {r:.3e}");
    }
    match &planned.map {
        continuum::AffineMap::Polar(p) => {
            let angle = formshift::geometry::matrix::frobenius(&p.generator) / std::f64::consts::SQRT_2;
            println!(
                "  polar path Q(s) = R(sθ) exp(s log S): rotation {:.6} rad, log-stretches {}, about the centroid {}",
                angle,
                fmt_vec(&p.stretch_logs()),
                fmt_vec(&p.center)
            );
        }
        continuum::AffineMap::Polynomial(_) => {
            if let Some(q) = &planned.quadratic {
                println!(
                    "  quadratic family (Sec. IV.B.2, solution {}): γ = {}, every t² coefficient of Q = γ/(4√2) = {:.6}, T = {}",
                    q.family, q.accel_bound, q.coefficient, q.duration
                );
                let window: Vec<String> = q
                    .admissible
                    .iter()
                    .map(|(a, b)| match b {
                        Some(b) => format!("{a:.6} < T < {b:.6}"),
                        None => format!("T > {a:.6}"),
                    })
                    .collect();
                println!(
                    "    admissible T (det Q(t) > 0 on [0, T], exact): {}; det Q(t) has {} real roots in [0, T] (Sturm)",
                    window.join(", "),
                    q.det_roots
                );
                println!(
                    "    acceleration (constant in time) at most {:.6} over the formation: {} the text's claim |a| ≤ γ = {}",
                    q.max_accel,
                    if q.max_accel <= q.accel_bound * (1.0 + 1e-12) {
                        "meets"
                    } else {
                        "BREAKS"
                    },
                    q.accel_bound
                );
            }
        }
    }
    let c = &planned.certificates;
    println!("certificates (planner, exact):");
    println!("  min det Q(t)     {:.6} at t = {:.4} s", c.det_min.value, c.det_min.at_t);
    println!(
        "  min σ_min(Q(t))  {:.6} at t = {:.4} s (smallest singular value; the text's \"minimum eigenvalue\" is no bound for non-normal Q)",
        c.sigma_min.value, c.sigma_min.at_t
    );
    if let (Some(d), Some(m)) = (c.start_min_distance, &c.min_distance) {
        println!(
            "  closest approach {:.6} (agents {} and {} at t = {:.4} s; {} candidate pairs examined); at the start D_min = {d:.6}",
            m.value, m.agents.0, m.agents.1, m.at_t, c.candidate_pairs
        );
        println!(
            "  largest agent radius: {:.6} exactly, {:.6} by D_min · min σ_min / 2",
            c.radius_exact.unwrap_or(0.0),
            c.radius_bound.unwrap_or(0.0)
        );
    }
    println!(
        "  speed and acceleration maxima at the {} vertices of the formation's convex hull",
        c.hull_vertices
    );
}

/// Why a verified plan fails, naming the file it came from.
fn failure_reason(file: &Path, report: &Report) -> String {
    let mut reasons = Vec::new();
    if !report.separation_ok() {
        if let Some(s) = &report.separation {
            reasons.push(format!(
                "certified separation {:.6} is not above 2 × radius = {:.6} (agents {} and {} at t = {:.4} s)",
                Num(s.min),
                Num(2.0 * report.radius),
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
    format!("{}: {}", file.display(), reasons.join("; "))
}

fn print_timing(t: &optimal::TimingReport) {
    let fmt = |x: Option<f64>| x.map_or("none".to_string(), |v| format!("{v}"));
    println!(
        "  time-optimal law (limits: speed {}, acceleration {}; grid of {} intervals in s):",
        fmt(t.max_speed),
        fmt(t.max_accel),
        t.grid
    );
    println!(
        "    fastest admissible duration {:.6} s; grid optimum {:.6} s (limits at the grid points only); gap {:.3}% (slow-down for continuous time)",
        t.minimum_duration,
        t.grid_duration,
        100.0 * (t.minimum_duration / t.grid_duration - 1.0)
    );
    if let Some(d) = t.requested_duration {
        println!("    slowed to the requested duration {d} s");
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
    if !(z[0].is_finite() && z[1].is_finite()) {
        return "(not a finite number)".into();
    }
    if z[1] >= 0.0 {
        format!("{:.4}+{:.4}i", z[0], z[1])
    } else {
        format!("{:.4}{:.4}i", z[0], z[1])
    }
}

/// A candidate's certified separation: n/a for a single agent (no pair; ∞).
fn separation_text(separation: Option<f64>) -> String {
    match separation.unwrap_or(0.0) {
        s if s.is_finite() => format!("{:.6}", Num(s)),
        _ => "n/a (one agent)".into(),
    }
}

fn print_plan_summary(scenario: &Scenario, planned: &HomotopyPlan, seconds: f64) {
    let n = scenario.start.len();
    println!(
        "formshift plan: {} ({}, homotopy, {:.3} s to plan)",
        scenario.name,
        count(n, "agent"),
        seconds
    );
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
                "    {certified} certified, {failed} failed, {} skipped (their separation at the knots was already no better, to the verifier's accuracy)",
                planned.candidates.len() - certified - failed
            );
            if planned.retracked > 0 {
                println!("    {} tracked twice (their paths were dropped to bound memory)", planned.retracked);
            }
        }
        homotopy::GammaChoice::Straight => println!("  straight line in polynomial space (the text's γ = 1)"),
        homotopy::GammaChoice::Fixed(_) => println!("  γ as given"),
    }
    if let Some(t) = planned.shared.translation {
        let world = planned.path.total_arc_length();
        println!(
            "  frame: centroid; the group translates from ({:.4}, {:.4}) to ({:.4}, {:.4}) while it deforms; lengths below are of the deformation (with the translation: {world:.4})",
            t.from[0], t.from[1], t.to[0], t.to[1]
        );
    }
    println!(
        "  chosen path:   separation {}, total length {:.4}, {} knots",
        separation_text(c.separation),
        c.length,
        c.knots
    );
    match &planned.straight {
        Some(s) if s.failure.is_none() => println!(
            "  straight path: separation {}, total length {:.4}",
            separation_text(s.separation),
            s.length
        ),
        Some(s) => println!("  straight path: failed: {}", s.failure.as_deref().unwrap_or("")),
        None => {}
    }
    if let Some(cross) = &planned.straight_crossings {
        let on: Vec<_> = cross.iter().filter(|c| c.on_path).collect();
        if cross.is_empty() {
            println!(
                "  straight-path crossing parameters s*: none (the Wronskian has no isolated zeros: no point where two agents could meet)"
            );
        } else if cross.len() <= 12 {
            // A symmetric pair of formations gives the same s* at two points (two
            // double roots at once): shown once, with its count, in first-seen order.
            let mut list: Vec<(String, usize)> = Vec::new();
            for text in cross.iter().map(|c| fmt_s(c.s, c.mu)) {
                match list.iter_mut().find(|(t, _)| *t == text) {
                    Some(entry) => entry.1 += 1,
                    None => list.push((text, 1)),
                }
            }
            let shown: Vec<String> = list
                .iter()
                .map(|(t, k)| if *k > 1 { format!("{t} (×{k})") } else { t.clone() })
                .collect();
            println!(
                "  straight-path crossing parameters s* (Sec. III.B.2, by Wronskian roots): {}",
                shown.join(", ")
            );
            if list.iter().any(|(_, k)| *k > 1) {
                println!("    (×k: k points where two roots would meet at the same s, as in symmetric formations)");
            }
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
    if st.per_root {
        println!(
            "  tracking: each root on its own: {} root steps accepted ({:.1} per agent), {} rejected ({} predictor, {} corrector, {} isolation)",
            st.accepted,
            st.accepted as f64 / n.max(1) as f64,
            st.rejected,
            st.rejected_predictor,
            st.rejected_corrector,
            st.rejected_isolation
        );
        println!(
            "    {} steps certified by a tube over the whole step, {} by discs at both ends (largest move {:.2} of its limit, 0.8 of the isolating radius)",
            st.tube_steps,
            st.accepted - st.tube_steps,
            st.worst_disc_ratio
        );
        println!(
            "    {} passes of O(n) over the start and goal points (the work of {} full sweeps)",
            st.root_evaluations, st.sweeps
        );
        return;
    }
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

/// A figure for a report: fixed-point at the format's precision, but in exponent
/// form from 10¹⁵ up (a plain 1e300 has 300 digits).
struct Num(f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let digits = f.precision().unwrap_or(6);
        if self.0.is_finite() && self.0.abs() >= 1e15 {
            write!(f, "{:.*e}", digits, self.0)
        } else {
            write!(f, "{:.*}", digits, self.0)
        }
    }
}

/// "1 agent", "3 agents".
fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

fn print_report(r: &Report, title: &str) {
    println!("{title}:");
    println!("  agents {}, duration {:.4} s", r.agents, Num(r.duration));
    match &r.separation {
        Some(s) => {
            println!(
                "  min separation   {:.6} (certified ≥ {:.6}) at t = {:.4} s, agents {} and {}",
                Num(s.attained),
                Num(s.min),
                s.at_t,
                s.agents.0,
                s.agents.1
            );
            if let (Some(a), Some(b), Some(ratio)) = (r.start_separation, r.end_separation, r.separation_ratio()) {
                println!(
                    "  at the endpoints {:.6} (start), {:.6} (goal); along the path / endpoints = {ratio:.4}",
                    Num(a),
                    Num(b)
                );
            }
            if r.radius > 0.0 {
                println!(
                    "  agent radius {}: clearance {:.6} {}",
                    r.radius,
                    Num(s.min - 2.0 * r.radius),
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
        Num(r.speed.attained),
        Num(r.speed.bound),
        r.speed.agent,
        r.speed.at_t
    );
    println!(
        "  max acceleration {:.6} (≤ {:.6}) agent {} at t = {:.4} s ({basis})",
        Num(r.acceleration.attained),
        Num(r.acceleration.bound),
        r.acceleration.agent,
        r.acceleration.at_t
    );
    println!("  result: {}", if r.passed() { "PASS" } else { "FAIL" });
}

fn load_plan(path: &Path) -> Result<AnyPlan, Failure> {
    let text = read(path)?;
    AnyPlan::from_json(&text).map_err(|e| bad_input(format!("{}: {e}", path.display())))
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

/// The start formation of a continuum scenario in `D` dimensions.
fn continuum_start<const D: usize>(path: &Path) -> Result<Vec<Point<D>>, Failure> {
    let name = path.display();
    match load_scenario(path)? {
        AnyScenario::Continuum(c) => {
            let start: Option<Vec<Point<D>>> = match &c.problem {
                ContinuumProblem::Planar(s) => convert(&s.start),
                ContinuumProblem::Spatial(s) => convert(&s.start),
            };
            start.ok_or_else(|| bad_input(format!("{name}: agents.start: the formation is not {D}-D like the plan")))
        }
        AnyScenario::Homotopy(_) => Err(bad_input(format!("{name}: method: a continuum plan needs a continuum scenario"))),
    }
}

fn convert<const A: usize, const B: usize>(points: &[Point<A>]) -> Option<Vec<Point<B>>> {
    (A == B).then(|| points.iter().map(|p| std::array::from_fn(|i| p[i])).collect())
}

fn run_agent_continuum<const D: usize>(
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

fn map_size(spec: &formshift::continuum::MapSpec) -> usize {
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

fn run_agent_homotopy(plan_path: &Path, plan: &Plan, index: usize, csv: Option<PathBuf>, samples: usize) -> Result<(), Failure> {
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

fn verify_continuum<const D: usize>(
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
fn verify_sampled<const D: usize>(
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
                let options = VerifyOptions {
                    radius: radius.unwrap_or(plan.radius),
                    goal: Some(goal2.unwrap_or_else(|| plan.goal.clone())),
                    goal_tolerance,
                };
                verify(
                    &Trajectories::Planned {
                        path: plan.path,
                        law: plan.time_law.clone(),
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
