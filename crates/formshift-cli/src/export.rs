//! `formshift export`: a plan made flyable for a Crazyflie stack or a Skybrush show,
//! certified as flown.

use crate::input::*;
use crate::summary::*;
use crate::verify::{plan_check, verify_check};
use crate::{bad_input, infeasible, Failure};
use formshift::plan::AnyPlan;
use formshift::scenario::AnyScenario;
use formshift::verify::Report;
use formshift_flight::{
    cflib, crazyswarm, fly, skyc, Flight, FlightError, FlightOptions, SpeedAndAcceleration, Target, ToleranceBasis,
    CRAZYFLIE_CUBIC_SEGMENTS, MAX_PIECES, MAX_SEGMENTS, TRAJECTORY_MEMORY,
};
use std::path::{Path, PathBuf};

/// The formats `formshift export` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum ExportFormat {
    /// A folder of `agent<k>.csv`, one per agent, in Crazyswarm's trajectory CSV format.
    Crazyswarm,
    /// One JSON file of every drone's `Poly4D` pieces, for cflib's trajectory memory.
    Cflib,
    /// A Skybrush compiled show (.skyc) of cubic Bézier segments.
    Skyc,
}

impl ExportFormat {
    /// The name `--format` takes.
    fn name(self) -> &'static str {
        match self {
            ExportFormat::Crazyswarm => "crazyswarm",
            ExportFormat::Cflib => "cflib",
            ExportFormat::Skyc => "skyc",
        }
    }
}

/// The arguments of `formshift export`.
#[derive(clap::Args)]
pub(crate) struct ExportArgs {
    /// Plan file (JSON), as `formshift plan --out` writes it.
    pub plan: PathBuf,
    /// The format to write.
    #[arg(long, value_enum)]
    pub format: ExportFormat,
    /// Where to write: a folder for crazyswarm, a file for cflib and skyc.
    #[arg(long)]
    pub out: PathBuf,
    /// Scenario holding the start formation (continuum plans), the obstacles and the
    /// limits the flown curves must keep (else the plan's own).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Height a 2-D plan flies at (m).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub altitude: f64,
    /// Largest deviation from the plan (m); default: a tenth of the plan's margin, at most 1 cm.
    #[arg(long, allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
    /// Exactly this many pieces per drone (2 to 31; skyc: 2 to 400); default: the fewest that meet the tolerance.
    #[arg(long)]
    pub pieces: Option<usize>,
    /// cflib: the Crazyflie's compressed format (degree-7 Bézier segments in int16 mm
    /// and uint16 ms, up to 90) instead of Poly4D pieces.
    #[arg(long)]
    pub compressed: bool,
    /// The show's environment (skyc).
    #[arg(long, value_enum, default_value = "outdoor")]
    pub environment: ShowEnvironment,
}

/// A Skybrush show's environment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum ShowEnvironment {
    /// Outdoors.
    Outdoor,
    /// Indoors.
    Indoor,
}

/// Runs `formshift export`.
pub(crate) fn run(a: ExportArgs) -> Result<(), Failure> {
    crate::output::distinct_outputs(&[a.plan.as_path()], &[("--out", &Some(a.out.clone()))])?;
    if a.format == ExportFormat::Crazyswarm {
        check_folder(&a.out)?;
    }
    let loaded = a.scenario.as_deref().map(|p| load_scenario(p).map(|s| (p, s))).transpose()?;
    let plan = load_plan(&a.plan)?;
    if a.compressed && a.format != ExportFormat::Cflib {
        return Err(bad_input(format!(
            "--compressed: only --format cflib has the compressed format, not {}",
            a.format.name()
        )));
    }
    let options = FlightOptions {
        target: match a.format {
            ExportFormat::Skyc => Target::Skybrush,
            _ if a.compressed => Target::CrazyflieCompressed,
            _ => Target::Crazyflie,
        },
        altitude: a.altitude,
        tolerance: a.tolerance,
        pieces: a.pieces,
        limits: None,
    };
    let (plan_report, flight, limits) = match plan.dimension() {
        2 => export::<2>(&a.plan, &plan, loaded.as_ref(), options)?,
        _ => export::<3>(&a.plan, &plan, loaded.as_ref(), options)?,
    };
    print_flight(&a, &plan, &plan_report, &flight);
    if !flight.report.passed() {
        return Err(infeasible(format!(
            "as flown, {}; nothing written",
            failure_reason(&a.plan, &flight.report)
        )));
    }
    match a.format {
        ExportFormat::Cflib => crate::output::write_all(vec![(a.out.clone(), cflib::json(&flight).into_bytes())]),
        ExportFormat::Skyc => {
            let environment = match a.environment {
                ShowEnvironment::Outdoor => skyc::Environment::Outdoor,
                ShowEnvironment::Indoor => skyc::Environment::Indoor,
            };
            let show = skyc::show_json(&flight, plan.name(), plan.radius(), environment, limits)
                .map_err(|e| infeasible(format!("{}: {e}; nothing written", a.plan.display())))?;
            crate::output::write_all(vec![(a.out.clone(), skyc::skyc(&show))])
        }
        ExportFormat::Crazyswarm => write_folder(
            &a.out,
            flight
                .agents
                .iter()
                .enumerate()
                .map(|(k, traj)| (crazyswarm::file_name(k), crazyswarm::csv(traj).into_bytes()))
                .collect(),
        ),
    }
}

/// The plan verified as `verify` does, then fitted and certified as flown.
fn export<const D: usize>(
    input: &Path,
    plan: &AnyPlan,
    scenario: Option<&(&Path, AnyScenario)>,
    mut options: FlightOptions,
) -> Result<(Report, Flight, Option<SpeedAndAcceleration>), Failure> {
    let check = plan_check::<D>(input, plan, scenario, None, None)?;
    let plan_report = verify_check(&check);
    options.limits = check.limits;
    let flight = fly(&check.motion, &check.options, &plan_report, &options).map_err(|e| match e {
        FlightError::Option { .. } => bad_input(e.to_string()),
        FlightError::OutOfRange { .. } => bad_input(format!("{}: {e}", input.display())),
        _ => infeasible(format!("{}: {e}", input.display())),
    })?;
    Ok((plan_report, flight, check.limits))
}

/// The flight's figures beside the plan's.
fn print_flight(a: &ExportArgs, plan: &AnyPlan, plan_report: &Report, flight: &Flight) {
    println!(
        "formshift export {} ({}, {}-D plan{}): {} → {}",
        a.plan.display(),
        count(flight.agents.len(), "agent"),
        plan.dimension(),
        if plan.dimension() == 2 {
            format!(" flown at z = {}", a.altitude)
        } else {
            String::new()
        },
        a.format.name(),
        a.out.display()
    );
    match flight.target {
        Target::Crazyflie => println!(
            "  fit: {} pieces of degree 7 per drone, {} bytes of the {TRAJECTORY_MEMORY}-byte trajectory memory (at most {MAX_PIECES} pieces); C³ at the joints, at rest at both ends",
            flight.pieces,
            flight.bytes_per_drone()
        ),
        Target::CrazyflieCompressed => println!(
            "  fit: {} compressed degree-7 segments per drone (whole milliseconds, millimetre control points), {} bytes of the {TRAJECTORY_MEMORY}-byte trajectory memory at most (up to {} segments); C³ at the joints before rounding to millimetres, at rest at both ends",
            flight.pieces,
            flight.bytes_per_drone(),
            formshift_flight::compressed::MAX_SEGMENTS
        ),
        Target::Skybrush => println!(
            "  fit: {} cubic Bézier segments per drone (at most {MAX_SEGMENTS}); C² at the keyframes, at rest at both ends{}",
            flight.pieces,
            if flight.pieces > CRAZYFLIE_CUBIC_SEGMENTS {
                format!("; more than the {CRAZYFLIE_CUBIC_SEGMENTS} a Crazyflie's compressed memory holds")
            } else {
                String::new()
            }
        ),
    }
    let basis = match flight.tolerance_basis {
        ToleranceBasis::Given => "--tolerance".to_string(),
        ToleranceBasis::Margin { margin } => format!("a tenth of the plan's margin {margin:.4e} m"),
        ToleranceBasis::Cap => "the 1 cm cap on a tenth of the plan's margin".to_string(),
    };
    println!(
        "  largest deviation from the plan {:.3e} m (agent {} at t = {:.4} s), within the tolerance {:.3e} m ({basis})",
        flight.deviation, flight.worst.0, flight.worst.1, flight.tolerance
    );
    if flight.stretch > 1.0 {
        println!(
            "  stretched in time by {:.6} to keep within the limits: duration {:.4} s (the plan's {:.4} s)",
            flight.stretch, flight.report.duration, plan_report.duration
        );
    }
    let f = &flight.report;
    let flown = if flight.target.float32() { "as flown (f32)" } else { "as flown" };
    println!("  {:<28} {:>14} {:>14}", "", "plan", flown);
    let sep = |r: &Report| r.separation.as_ref().map_or("n/a".to_string(), |s| format!("{:.6}", s.min));
    println!("  {:<28} {:>14} {:>14}", "separation (certified ≥)", sep(plan_report), sep(f));
    if let Some(s) = &f.separation {
        println!(
            "  {:<28} {:>14} {:>14}",
            "  attained",
            plan_report
                .separation
                .as_ref()
                .map_or("n/a".to_string(), |p| format!("{:.6}", p.attained)),
            format!("{:.6}", s.attained)
        );
    }
    if f.radius > 0.0 {
        println!("  {:<28} {:>14} {:>14}", "2 × radius", format!("{:.6}", 2.0 * f.radius), "");
    }
    if let (Some(p), Some(c)) = (&plan_report.clearance, &f.clearance) {
        println!(
            "  {:<28} {:>14} {:>14}",
            "obstacle clearance (≥)",
            format!("{:.6}", p.min),
            format!("{:.6}", c.min)
        );
    }
    println!(
        "  {:<28} {:>14} {:>14}",
        "max speed (≤)",
        format!("{:.6}", plan_report.speed.bound),
        format!("{:.6}", f.speed.bound)
    );
    println!(
        "  {:<28} {:>14} {:>14}",
        "max acceleration (≤)",
        format!("{:.6}", plan_report.acceleration.bound),
        format!("{:.6}", f.acceleration.bound)
    );
    println!(
        "  {:<28} {:>14} {:>14}",
        "duration (s)",
        format!("{:.4}", plan_report.duration),
        format!("{:.4}", f.duration)
    );
    if let Some(l) = &f.limits {
        let verdict = |limit: Option<f64>, ok: bool| match limit {
            Some(v) => format!("{v} {}", if ok { "ok" } else { "EXCEEDED" }),
            None => "none".to_string(),
        };
        println!(
            "  limits as flown: speed {}, acceleration {}",
            verdict(l.max_speed, l.speed_ok),
            verdict(l.max_accel, l.accel_ok)
        );
    }
    if let Some(g) = &f.goal {
        println!(
            "  goal set reached as flown {} (largest error {:.3e} m, tolerance {:.3e} m)",
            if g.reached { "yes" } else { "NO" },
            g.max_error,
            g.tolerance
        );
    }
    println!("  result as flown: {}", if f.passed() { "PASS" } else { "FAIL" });
}

/// Whether `name` is one an export writes into its folder.
fn is_export_file(name: &str) -> bool {
    name.strip_prefix("agent")
        .and_then(|rest| rest.strip_suffix(".csv"))
        .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
}

/// A Crazyswarm folder may be new, or one an export wrote (only `agent<k>.csv` files,
/// replaced whole); anything else is refused before any work.
fn check_folder(out: &Path) -> Result<(), Failure> {
    let Ok(meta) = std::fs::symlink_metadata(out) else {
        return Ok(());
    };
    if !meta.is_dir() {
        return Err(bad_input(format!(
            "--out {}: exists and is not a folder (crazyswarm writes a folder of agent<k>.csv)",
            out.display()
        )));
    }
    let entries = std::fs::read_dir(out).map_err(|e| bad_input(format!("--out {}: cannot read: {e}", out.display())))?;
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if !is_export_file(&name) {
            return Err(bad_input(format!(
                "--out {}: holds {name}, which no export wrote: give a new or an export's folder",
                out.display()
            )));
        }
    }
    Ok(())
}

/// Writes the folder whole or not at all: the files into a fresh folder beside it,
/// then an earlier export's folder removed and the new one renamed into place.
fn write_folder(out: &Path, files: Vec<(String, Vec<u8>)>) -> Result<(), Failure> {
    let name = out
        .file_name()
        .ok_or_else(|| bad_input(format!("--out {}: not a folder name", out.display())))?
        .to_string_lossy()
        .into_owned();
    let staging = out.with_file_name(format!(".{name}.{}.formshift-tmp", std::process::id()));
    let cannot = |e: std::io::Error, path: &Path| bad_input(format!("{}: cannot write: {e}", path.display()));
    let written = std::fs::create_dir(&staging).and_then(|()| {
        for (file, bytes) in &files {
            std::fs::write(staging.join(file), bytes)?;
        }
        Ok(())
    });
    if let Err(e) = written {
        let _ = std::fs::remove_dir_all(&staging);
        return Err(cannot(e, out));
    }
    if out.exists() {
        check_folder(out)?;
        if let Err(e) = std::fs::remove_dir_all(out) {
            let _ = std::fs::remove_dir_all(&staging);
            return Err(cannot(e, out));
        }
    }
    std::fs::rename(&staging, out).map_err(|e| {
        let _ = std::fs::remove_dir_all(&staging);
        cannot(e, out)
    })
}
