//! `formshift view`: the HTML player and the charts for a plan file or a trajectory
//! CSV, and those `formshift plan --html/--plots` writes.

use crate::input::*;
use crate::output::*;
use crate::verify::{plan_check, verify_check, verify_sampled};
use crate::{bad_input, render, Failure};
use formshift::geometry::Obstacle;
use formshift::path::GroupPath;
use formshift::plan::AnyPlan;
use formshift::timing::TimeLaw;
use formshift::trajectory::{read_csv, AnySampled};
use formshift::verify::Report;
use formshift_view::scene::{scene, Context, Linear, Motion, Samples, Timed};
use std::path::{Path, PathBuf};

/// The arguments of `formshift view`.
#[derive(clap::Args)]
pub(crate) struct ViewArgs {
    /// Plan (JSON), trajectory CSV (t,agent,x,y and z in 3-D; straight lines between
    /// samples), or a flyable file: a folder of Crazyswarm CSVs, a cflib JSON file or a
    /// Skybrush .skyc.
    pub input: PathBuf,
    /// Write the player here: one self-contained HTML file (no network access; opens from disk).
    #[arg(long)]
    pub html: Option<PathBuf>,
    /// Write the player's charts here as one SVG: separation, speed, acceleration and
    /// clearance against time, with the thresholds and the certified figures.
    #[arg(long)]
    pub plots: Option<PathBuf>,
    /// Scenario with the obstacles, limits and radius to show (for a continuum plan, the
    /// start formation too).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Agent radius (default: the plan's, else the scenario's, else 0).
    #[arg(long)]
    pub radius: Option<f64>,
    /// Sample instants the page holds, both ends included (default 600, fewer for many
    /// agents so that the file stays near 10 MB; the page says so).
    #[arg(long)]
    pub samples: Option<usize>,
}

/// Page samples asked for, checked.
fn samples_of(samples: Option<usize>) -> Result<Samples, Failure> {
    match samples {
        None => Ok(Samples::Auto),
        Some(m) if (2..=100_000).contains(&m) => Ok(Samples::Exactly(m)),
        Some(m) => Err(bad_input(format!("--samples must be between 2 and 100000, got {m}"))),
    }
}

/// What the page shows besides the motion, from the verifier's report (radius,
/// clearance, limits) and the obstacles and outlines.
fn context<'a>(
    name: String,
    source: String,
    report: &'a Report,
    obstacles: &'a [Obstacle],
    decorations: &render::Decorations,
) -> Context<'a> {
    Context {
        name,
        source,
        radius: report.radius,
        obstacles,
        clearance: report.required_clearance,
        max_speed: report.limits.as_ref().and_then(|l| l.max_speed),
        max_accel: report.limits.as_ref().and_then(|l| l.max_accel),
        report: Some(report),
        rings: decorations.rings.clone(),
        discs: decorations.discs.clone(),
    }
}

/// The pictures asked for: the player page and the charts.
#[derive(Clone, Debug, Default)]
pub(crate) struct Pictures {
    /// The player page.
    pub html: Option<PathBuf>,
    /// The charts (SVG).
    pub plots: Option<PathBuf>,
}

impl Pictures {
    /// The files of a motion, from one scene.
    fn files<const D: usize>(&self, motion: &impl Motion<D>, context: &Context, samples: Samples) -> Vec<(PathBuf, Vec<u8>)> {
        if self.html.is_none() && self.plots.is_none() {
            return Vec::new();
        }
        let scene = scene(motion, context, samples);
        let mut files = Vec::new();
        if let Some(path) = &self.html {
            files.push((path.clone(), formshift_view::player::html(&scene).into_bytes()));
        }
        if let Some(path) = &self.plots {
            files.push((path.clone(), formshift_view::plots::svg(&scene).into_bytes()));
        }
        files
    }
}

/// The pictures `formshift plan --html/--plots` writes: the planned motion, the
/// verifier's report, the scenario's obstacles and the group's outlines.
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan_pictures<const D: usize, P: GroupPath<D> + Sync>(
    pictures: &Pictures,
    name: &str,
    scenario: &Path,
    path: &P,
    law: &TimeLaw,
    report: &Report,
    obstacles: &[Obstacle],
    decorations: &render::Decorations,
) -> Vec<(PathBuf, Vec<u8>)> {
    let source = format!("formshift plan {}", scenario.display());
    let context = context(name.to_string(), source, report, obstacles, decorations);
    pictures.files(&Timed { path, law }, &context, Samples::Auto)
}

/// The group's outlines a plan file holds: a homotopy or lines plan's travelling disc
/// (in space, sphere) along its route, a continuum plan's box at its poses.
fn outlines_of<const D: usize>(plan: &AnyPlan) -> render::Decorations {
    use crate::plan::{box_outlines, travelling_disc, travelling_sphere};
    match plan {
        AnyPlan::Homotopy(h) => match &h.spatial {
            Some(space) => travelling_sphere(space.route.as_ref(), space.travel.as_ref().map(|t| t.window)),
            None => travelling_disc(
                h.detour.as_ref(),
                h.disc.as_ref().and_then(|d| d.route.as_ref()).map(|r| r.disc_radius),
            ),
        },
        AnyPlan::Lines(l) => travelling_disc(l.detour.as_ref(), l.lines.route.as_ref().map(|r| r.disc_radius)),
        AnyPlan::Continuum(c) => render::Decorations {
            rings: c
                .affine_map::<D>()
                .map(|map| box_outlines(&map, c.boxes.as_ref().map(|b| b.reference_sides.as_slice())))
                .unwrap_or_default(),
            ..Default::default()
        },
    }
}

/// The pictures of a plan file in D dimensions, checked as `formshift verify` checks it.
fn plan_file_pictures<const D: usize>(
    pictures: &Pictures,
    input: &Path,
    plan: &AnyPlan,
    scenario: Option<&(&Path, formshift::scenario::AnyScenario)>,
    radius: Option<f64>,
    samples: Samples,
) -> Result<Vec<(PathBuf, Vec<u8>)>, Failure> {
    let check = plan_check::<D>(input, plan, scenario, radius, None)?;
    let report = verify_check(&check);
    let source = format!("{} ({} plan)", input.display(), plan.method());
    let context = context(
        plan.name().to_string(),
        source,
        &report,
        &check.options.obstacles,
        &outlines_of::<D>(plan),
    );
    let law = check.motion.law().clone();
    Ok(pictures.files(
        &Timed {
            path: &check.motion,
            law: &law,
        },
        &context,
        samples,
    ))
}

/// Runs `formshift view`.
pub(crate) fn run(a: ViewArgs) -> Result<(), Failure> {
    if a.html.is_none() && a.plots.is_none() {
        return Err(bad_input(
            "view: give --html PATH for the player page, --plots PATH for the charts, or both",
        ));
    }
    distinct_outputs(&[&a.input], &[("--html", &a.html), ("--plots", &a.plots)])?;
    let pictures = Pictures {
        html: a.html,
        plots: a.plots,
    };
    let samples = samples_of(a.samples)?;
    if let Some(r) = a.radius {
        if !(r.is_finite() && r >= 0.0) {
            return Err(bad_input(format!("--radius must be a finite number ≥ 0, got {r}")));
        }
    }
    let loaded = a.scenario.as_deref().map(|p| load_scenario(p).map(|s| (p, s))).transpose()?;
    let input = &a.input;
    let scenario = loaded.as_ref().map(|(_, s)| s);
    let shown = |show: Result<formshift_flight::read::Show, formshift_flight::read::ReadError>| {
        show.map(|show| show_pictures(&pictures, input, &show, scenario, a.radius, samples))
            .map_err(|e| bad_input(e.to_string()))
    };
    if input.is_dir() {
        return write_all(shown(formshift_flight::read::read_crazyswarm(input))?);
    }
    // The file is read once: a ZIP is a Skybrush show, JSON with a `drones` list and no
    // plan `format` a cflib file, other JSON a plan, anything else a trajectory CSV.
    let bytes = std::fs::read(input).map_err(|e| bad_input(format!("{}: cannot read: {e}", input.display())))?;
    let name = input.display().to_string();
    if bytes.starts_with(b"PK") {
        return write_all(shown(formshift_flight::read::read_skyc(&bytes, &name))?);
    }
    let text = String::from_utf8(bytes).map_err(|e| bad_input(format!("{name}: cannot read: {e}")))?;
    let files = if text.trim_start().starts_with('{') {
        let is_cflib =
            serde_json::from_str::<serde_json::Value>(&text).is_ok_and(|v| v.get("drones").is_some() && v.get("format").is_none());
        if is_cflib {
            return write_all(shown(formshift_flight::read::read_cflib(&text, &name))?);
        }
        let plan = AnyPlan::from_json(&text).map_err(|e| bad_input(format!("{name}: {e}")))?;
        match plan.dimension() {
            2 => plan_file_pictures::<2>(&pictures, input, &plan, loaded.as_ref(), a.radius, samples)?,
            _ => plan_file_pictures::<3>(&pictures, input, &plan, loaded.as_ref(), a.radius, samples)?,
        }
    } else {
        let sampled = read_csv(&text).map_err(|e| bad_input(format!("{name}: {e}")))?;
        match sampled {
            AnySampled::Planar(s) => sampled_pictures(&pictures, input, &s, scenario, a.radius, samples)?,
            AnySampled::Spatial(s) => sampled_pictures(&pictures, input, &s, scenario, a.radius, samples)?,
        }
    };
    write_all(files)
}

/// The pictures of sampled trajectories, checked as `formshift verify` checks a CSV.
fn sampled_pictures<const D: usize>(
    pictures: &Pictures,
    input: &Path,
    sampled: &formshift::verify::Sampled<D>,
    scenario: Option<&formshift::scenario::AnyScenario>,
    radius: Option<f64>,
    samples: Samples,
) -> Result<Vec<(PathBuf, Vec<u8>)>, Failure> {
    let report = verify_sampled(input, sampled.clone(), scenario, radius, None)?;
    let obstacles = scenario.map(|s| s.obstacles().0.to_vec()).unwrap_or_default();
    let name = input
        .file_stem()
        .map_or("trajectories".to_string(), |s| s.to_string_lossy().into_owned());
    let source = format!("{} (samples, straight lines between them)", input.display());
    let context = context(name, source, &report, &obstacles, &Default::default());
    Ok(pictures.files(&Linear(sampled), &context, samples))
}

/// The pictures of a flyable file: its drones' pieces as they fly them, checked by the
/// verifier (in float32 for the Crazyflie's formats) for the radius given, else the
/// scenario's, else half a Skybrush show's `minDistance`, with the scenario's obstacles
/// and limits.
fn show_pictures(
    pictures: &Pictures,
    input: &Path,
    show: &formshift_flight::read::Show,
    scenario: Option<&formshift::scenario::AnyScenario>,
    radius: Option<f64>,
    samples: Samples,
) -> Vec<(PathBuf, Vec<u8>)> {
    let show_radius = show
        .validation
        .as_ref()
        .and_then(|v| v.get("minDistance"))
        .and_then(serde_json::Value::as_f64)
        .filter(|d| d.is_finite() && *d >= 0.0)
        .map(|d| d / 2.0);
    let options = formshift::verify::VerifyOptions::<3> {
        radius: radius.or_else(|| scenario.map(|s| s.radius())).or(show_radius).unwrap_or(0.0),
        obstacles: scenario.map(|s| s.obstacles().0.to_vec()).unwrap_or_default(),
        clearance: scenario.map_or(0.0, |s| s.obstacles().1),
        ..Default::default()
    };
    let trajectories = formshift::verify::Trajectories::Pieces {
        agents: if show.float32 {
            show.drones.iter().map(|d| d.rounded_to_f32()).collect()
        } else {
            show.drones.clone()
        },
        float32: show.float32,
    };
    let mut report = formshift::verify::verify(&trajectories, &options);
    if let Some(l) = scenario.and_then(|s| s.limits()) {
        report.check_limits(Some(l.max_speed), Some(l.max_accel));
    }
    let name = show
        .title
        .clone()
        .unwrap_or_else(|| input.file_stem().map_or("show".to_string(), |s| s.to_string_lossy().into_owned()));
    let source = format!("{} ({}, {} drones)", input.display(), show.format.words(), show.drones.len());
    let context = context(name, source, &report, &options.obstacles, &Default::default());
    pictures.files(&formshift_view::scene::Flown(&show.drones), &context, samples)
}
