//! `formshift track`: unicycles follow a plan with Kanayama's law.

use crate::input::{load_plan, scenario_start};
use crate::output::{check_rows, check_samples, distinct_outputs, write_all};
use crate::{bad_input, infeasible, render, Failure};
use formshift::path::GroupPath;
use formshift::plan::UseError;
use formshift::timing::TimeLaw;
use formshift::track::{self, Gains, Pose, TrackError, TrackOptions, TrackReport, Tracking, UnicycleLimits};
use formshift::trajectory::write_sampled_csv;
use formshift::verify::VerifyOptions;
use std::path::{Path, PathBuf};

/// The arguments of `formshift track`.
#[derive(clap::Args)]
pub(crate) struct TrackArgs {
    /// Plan file written by `formshift plan --out` (2-D).
    pub plan: PathBuf,
    /// Scenario holding the start formation (continuum plans).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Controller gains "K_x,K_y,K_θ" (default: scaled to the plan, see docs/tracking.md).
    #[arg(long, allow_hyphen_values = true)]
    pub gains: Option<String>,
    /// Every robot's initial pose minus its reference pose, "dx,dy,dθ" (world frame, radians).
    #[arg(long, allow_hyphen_values = true)]
    pub initial_error: Option<String>,
    /// Largest forward speed |v| of a robot.
    #[arg(long, allow_hyphen_values = true)]
    pub max_speed: Option<f64>,
    /// Largest turn rate |ω| of a robot, rad/s.
    #[arg(long, allow_hyphen_values = true)]
    pub max_turn_rate: Option<f64>,
    /// Number of RK4 steps over [0, T] (default: from the closed loop's fastest rate; rounded up to a multiple of samples − 1).
    #[arg(long)]
    pub steps: Option<usize>,
    /// Write the tracked trajectories (t,agent,x,y) here.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Number of samples over [0, T] for --csv, both ends included.
    #[arg(long, default_value_t = 201)]
    pub samples: usize,
    /// Draw reference and tracked paths (SVG) here.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Three comma-separated finite numbers, or a message naming the option.
fn triple(option: &str, text: &str, what: &str) -> Result<[f64; 3], Failure> {
    let values: Result<Vec<f64>, _> = text.split(',').map(|x| x.trim().parse::<f64>()).collect();
    match values {
        Ok(v) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => Ok([v[0], v[1], v[2]]),
        _ => Err(bad_input(format!(
            "{option}: expected three finite numbers {what} separated by commas, got \"{text}\""
        ))),
    }
}

/// The printed and JSON report: the library's, with the plan's figures beside it.
struct Summary<'a> {
    name: &'a str,
    agents: usize,
    duration: f64,
    initial_error: Pose,
    limits: UnicycleLimits,
    plan_separation: Option<f64>,
    radius: f64,
    tracking: &'a TrackReport,
}

/// Robot-steps (RK4 steps times robots) a run may take: about ten minutes at
/// [`ROBOT_STEPS_PER_SECOND`].
const MAX_ROBOT_STEPS: f64 = 6e8;

/// RK4 robot-steps a second, with the reference evaluation and the separation check
/// (measured: 8 robots, 10⁶ steps in 6.8 s), for the estimates in messages.
const ROBOT_STEPS_PER_SECOND: f64 = 1.2e6;

/// A duration for a message.
fn duration_text(seconds: f64) -> String {
    if seconds >= 7200.0 {
        format!("{:.0} hours", seconds / 3600.0)
    } else if seconds >= 120.0 {
        format!("{:.0} minutes", seconds / 60.0)
    } else {
        format!("{seconds:.0} s")
    }
}

/// Recorded poses per robot at least (for the picture's curves).
const PICTURE_POINTS: usize = 800;

/// Runs `formshift track`.
pub(crate) fn run(args: TrackArgs) -> Result<(), Failure> {
    let plan_name = args.plan.display().to_string();
    check_samples(args.samples)?;
    let inputs: Vec<&Path> = std::iter::once(args.plan.as_path()).chain(args.scenario.as_deref()).collect();
    distinct_outputs(&inputs, &[("--csv", &args.csv), ("--svg", &args.svg)])?;
    let gains = args
        .gains
        .as_deref()
        .map(|g| triple("--gains", g, "K_x,K_y,K_θ"))
        .transpose()?
        .map(|[kx, ky, ktheta]| Gains { kx, ky, ktheta });
    if let Some(g) = gains {
        for (name, v) in [("K_x", g.kx), ("K_y", g.ky), ("K_θ", g.ktheta)] {
            if v <= 0.0 {
                return Err(bad_input(format!("--gains: {name} must be positive, got {v}")));
            }
        }
    }
    let initial_error = args
        .initial_error
        .as_deref()
        .map(|e| triple("--initial-error", e, "dx,dy,dθ"))
        .transpose()?
        .map_or(Pose::default(), |[x, y, theta]| Pose { x, y, theta });
    for (option, value) in [("--max-speed", args.max_speed), ("--max-turn-rate", args.max_turn_rate)] {
        if let Some(v) = value.filter(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(bad_input(format!("{option} must be a positive number, got {v}")));
        }
    }
    match args.steps {
        Some(0) => return Err(bad_input("--steps must be at least 1")),
        Some(steps) if steps > track::MAX_STEPS => {
            return Err(bad_input(format!(
                "--steps {steps} is more than {}: that is about {} of work for every robot; give fewer steps",
                track::MAX_STEPS,
                duration_text(steps as f64 / ROBOT_STEPS_PER_SECOND)
            )))
        }
        _ => {}
    }
    let limits = UnicycleLimits {
        max_speed: args.max_speed,
        max_turn_rate: args.max_turn_rate,
    };
    let setup = Setup {
        plan_name: &plan_name,
        gains,
        initial_error,
        limits,
        args: &args,
    };
    let plan = load_plan(&args.plan)?;
    if plan.dimension() != 2 {
        return Err(bad_input(format!(
            "{plan_name}: dimension: unicycles drive in the plane, and this plan is {}-D",
            plan.dimension()
        )));
    }
    let start = match (&args.scenario, plan.holds_start()) {
        (Some(_), true) => {
            return Err(bad_input(format!(
                "{plan_name}: a {} plan holds every start position: --scenario is not needed",
                plan.method()
            )))
        }
        (None, true) => None,
        (None, false) => {
            let e = UseError::StartNeeded {
                method: plan.method().to_string(),
            };
            return Err(bad_input(format!("{plan_name}: {e}: give --scenario with the start formation")));
        }
        (Some(scenario), false) => {
            let start = scenario_start::<2>(scenario)?;
            if start.len() != plan.agents() {
                return Err(bad_input(format!(
                    "{}: agents.start: has {} agents but the plan {plan_name} was made for {}",
                    scenario.display(),
                    start.len(),
                    plan.agents()
                )));
            }
            Some(start)
        }
    };
    let motion = plan.motion::<2>(start).map_err(|e| bad_input(format!("{plan_name}: {e}")))?;
    let goal = motion.final_positions();
    // The plan's separation as the verifier certifies it from the motion read, not the
    // figure the file claims (which an edit could have changed).
    let options = formshift::verify::VerifyOptions {
        radius: plan.radius(),
        ..Default::default()
    };
    let plan_separation = formshift::verify::verify(&motion.clone().into_trajectories(), &options)
        .separation
        .map(|s| s.min);
    setup.run(plan.name(), &motion, motion.law(), goal, plan.radius(), plan_separation)
}

struct Setup<'a> {
    plan_name: &'a str,
    gains: Option<Gains>,
    initial_error: Pose,
    limits: UnicycleLimits,
    args: &'a TrackArgs,
}

impl Setup<'_> {
    fn run(
        &self,
        name: &str,
        path: &impl GroupPath<2>,
        law: &TimeLaw,
        goal: Vec<[f64; 2]>,
        radius: f64,
        plan_separation: Option<f64>,
    ) -> Result<(), Failure> {
        let gains = self.gains.unwrap_or_else(|| Gains::for_plan(path, law));
        // Steps land on every CSV sample time, and `per_sample` recorded poses lie
        // between two samples, so the picture has at least PICTURE_POINTS per path.
        let intervals = self.args.samples - 1;
        let per_sample = PICTURE_POINTS.div_ceil(intervals);
        let recorded = intervals * per_sample;
        let steps = match self.args.steps {
            Some(steps) => steps,
            None => {
                track::auto_steps(path, law, &gains, &self.limits).map_err(|e| bad_input(format!("{}: --gains: {e}", self.plan_name)))?
            }
        };
        let steps = steps.div_ceil(recorded) * recorded;
        check_rows(self.args.samples, path.agent_count())?;
        let work = steps as f64 * path.agent_count() as f64;
        if work > MAX_ROBOT_STEPS {
            return Err(bad_input(format!(
                "{}: {steps} steps for {} robots is {work:.2e} robot-steps, about {} of work; give fewer --steps (at most {:.0} for this plan)",
                self.plan_name,
                path.agent_count(),
                duration_text(work / ROBOT_STEPS_PER_SECOND),
                MAX_ROBOT_STEPS / path.agent_count().max(1) as f64
            )));
        }
        let options = TrackOptions {
            gains: Some(gains),
            initial_error: self.initial_error,
            limits: self.limits,
            steps: Some(steps),
            record_every: steps / recorded,
            check: VerifyOptions {
                radius,
                ..Default::default()
            },
        };
        let tracked = track::track(path, law, &options).map_err(|e| match e {
            TrackError::Diverged { .. } => infeasible(format!("{}: {e}", self.plan_name)),
            TrackError::InitialErrorTooLarge { .. } => bad_input(format!("{}: --initial-error: {e}", self.plan_name)),
            _ => bad_input(format!("{}: {e}", self.plan_name)),
        })?;
        let report = &tracked.report;
        let summary = Summary {
            name,
            agents: tracked.agents,
            duration: law.duration(),
            initial_error: self.initial_error,
            limits: self.limits,
            plan_separation,
            radius,
            tracking: report,
        };
        if self.args.json {
            let value = serde_json::json!({
                "name": summary.name,
                "agents": summary.agents,
                "duration": summary.duration,
                "initial_error": summary.initial_error,
                "limits": summary.limits,
                "plan_separation": summary.plan_separation,
                "radius": summary.radius,
                "tracking": summary.tracking,
            });
            println!("{}", serde_json::to_string_pretty(&value).expect("serialisable"));
        } else {
            print_summary(&summary);
        }
        if let Some(sep) = &report.verification.separation {
            let worst = sep.min - 2.0 * report.chord_allowance;
            let certified_apart = worst.partial_cmp(&(2.0 * radius)) == Some(std::cmp::Ordering::Greater);
            if !certified_apart && sep.min > 2.0 * radius {
                // Apart at every step, but the motion between steps is not bounded tightly
                // enough to prove it (a large initial error makes the robots fast).
                return Err(infeasible(format!(
                    "{}: the tracked robots {} and {} are {:.6} apart at their closest step (t = {:.4} s), but between steps each robot may stray up to {:.3e} from the chord, which is too much to certify that discs of radius {radius} never touch: give more --steps, or lower the initial error",
                    self.plan_name,
                    sep.agents.0,
                    sep.agents.1,
                    sep.min,
                    sep.at_t,
                    report.chord_allowance,
                )));
            }
            if !certified_apart {
                return Err(infeasible(format!(
                    "{}: the tracked robots {} and {} come within {:.6} of each other at t = {:.4} s (discs of radius {radius} need {:.6}); the plan keeps {}: raise the gains, lower the initial error or relax the limits",
                    self.plan_name,
                    sep.agents.0,
                    sep.agents.1,
                    sep.min,
                    sep.at_t,
                    2.0 * radius,
                    plan_separation.map_or("no pairs".to_string(), |s| format!("{s:.6}"))
                )));
            }
        }
        let mut outputs = Vec::new();
        if let Some(csv) = &self.args.csv {
            outputs.push((csv.clone(), csv_of(&tracked, per_sample)));
        }
        if let Some(svg) = &self.args.svg {
            let title = format!("{name}: tracked by unicycles");
            outputs.push((svg.clone(), render::track_svg(&title, path, law, &tracked, &goal).into_bytes()));
        }
        write_all(outputs)
    }
}

fn print_summary(s: &Summary) {
    let r = s.tracking;
    println!(
        "formshift track: {} ({}, Kanayama's law, RK4 with {} steps of {:.4e} s)",
        s.name,
        crate::summary::count(s.agents, "unicycle"),
        r.steps,
        r.step
    );
    println!(
        "  gains K_x = {:.6}, K_y = {:.6}, K_θ = {:.6} (sideways recovery length 1/√K_y = {:.4}, damping K_θ/(2√K_y) = {:.3})",
        r.gains.kx,
        r.gains.ky,
        r.gains.ktheta,
        1.0 / r.gains.ky.sqrt(),
        r.gains.ktheta / (2.0 * r.gains.ky.sqrt())
    );
    let e = s.initial_error;
    println!("  initial pose error ({}, {}, {} rad), every robot", e.x, e.y, e.theta);
    println!(
        "  position error: max {:.6} (robot {} at t = {:.4} s), RMS {:.6}",
        r.max_error.value, r.max_error.agent, r.max_error.at_t, r.rms_error
    );
    let q = r.max_error_by_quarter;
    println!(
        "    largest in each quarter of [0, T]: {:.3e}, {:.3e}, {:.3e}, {:.3e}",
        q[0], q[1], q[2], q[3]
    );
    println!(
        "  final pose error: position {:.3e} (robot {}), heading {:.3e} rad (robot {})",
        r.final_position_error.value, r.final_position_error.agent, r.final_heading_error.value, r.final_heading_error.agent
    );
    match &r.verification.separation {
        Some(sep) => println!(
            "  separation of the tracked robots: {:.6} at t = {:.4} s, robots {} and {} (between steps within ±{:.1e}); the plan's: {}",
            sep.min,
            sep.at_t,
            sep.agents.0,
            sep.agents.1,
            r.chord_allowance,
            s.plan_separation.map_or("none".to_string(), |p| format!("{p:.6}"))
        ),
        None => println!("  separation: one robot"),
    }
    println!(
        "  robots' max speed {:.6} (robot {} at t = {:.4} s)",
        r.verification.speed.attained, r.verification.speed.agent, r.verification.speed.at_t
    );
    if s.limits.max_speed.is_some() || s.limits.max_turn_rate.is_some() {
        let fmt = |x: Option<f64>| x.map_or("none".to_string(), |v| format!("{v}"));
        println!(
            "  limits |v| ≤ {}, |ω| ≤ {}: saturated at {:.2}% of robot-steps",
            fmt(s.limits.max_speed),
            fmt(s.limits.max_turn_rate),
            100.0 * r.saturated_fraction
        );
    }
    println!("  at rest (start and end) the reference heading is the path's tangent; see docs/tracking.md");
}

/// The tracked positions at every `stride`-th step, as `t,agent,x,y`.
fn csv_of(tracked: &Tracking, stride: usize) -> Vec<u8> {
    let mut bytes = Vec::new();
    write_sampled_csv(&mut bytes, &tracked.sampled(), stride).expect("writing to memory cannot fail");
    bytes
}
