//! `formshift plan`: a shell over the library's pipeline, with its summary and outputs.

use crate::input::*;
use crate::output::*;
use crate::summary::*;
use crate::{bad_input, infeasible, progress, render, Failure};
use formshift::continuum::AffineFormation;
use formshift::homotopy;
use formshift::path::Point;
use formshift::pipeline;
use formshift::scenario::{AnyScenario, ContinuumProblem, ContinuumScenario, ContinuumSetup, Formations, LinesScenario};
use formshift::trajectory::write_csv;
use std::path::{Path, PathBuf};

/// The arguments of `formshift plan`.
#[derive(clap::Args)]
pub(crate) struct PlanArgs {
    /// Scenario file.
    pub scenario: PathBuf,
    /// Write the plan (JSON) here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write sampled trajectories (t,agent,x,y, and z in 3-D) here.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Number of samples over [0, T] for --csv, both ends included.
    #[arg(long, default_value_t = 201)]
    pub samples: usize,
    /// Draw the trajectories (SVG) here.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Draw the potential flow's coefficient curves a_j(τ) here (SVG, the text's Fig. 7):
    /// homotopy scenarios with path = "potential" and at most 12 agents.
    #[arg(long)]
    pub coefficients: Option<PathBuf>,
    /// Write the player here: one self-contained HTML file that plays the plan with
    /// charts of separation, speed, acceleration and clearance against time.
    #[arg(long)]
    pub html: Option<PathBuf>,
    /// Write the player's charts here as one SVG.
    #[arg(long)]
    pub plots: Option<PathBuf>,
    /// Print the summary as JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// For 3-D plans, which two coordinates --svg shows: top (x, y), front (x, z) or
    /// side (y, z).
    #[arg(long, value_enum, default_value_t = render::View::Top)]
    pub view: render::View,
}

/// Runs `formshift plan`.
pub(crate) fn run(a: PlanArgs) -> Result<(), Failure> {
    check_samples(a.samples)?;
    distinct_outputs(
        &[&a.scenario],
        &[
            ("--out", &a.out),
            ("--csv", &a.csv),
            ("--svg", &a.svg),
            ("--coefficients", &a.coefficients),
            ("--html", &a.html),
            ("--plots", &a.plots),
        ],
    )?;
    let coefficients = a.coefficients;
    let scenario = load_scenario(&a.scenario)?;
    if a.view != render::View::Top && scenario.dimension() == 2 {
        return Err(bad_input(format!(
            "--view draws a 3-D plan from the front or the side: {} is a 2-D scenario",
            a.scenario.display()
        )));
    }
    if coefficients.is_some() {
        match &scenario {
            AnyScenario::HomotopyPlanar(h) if matches!(h.homotopy.path, homotopy::PathFamily::Potential(_)) => {
                let n = h.start.len();
                if n > homotopy::COEFFICIENT_CURVES_MAX_AGENTS {
                    return Err(bad_input(format!(
                        "--coefficients draws at most {} agents' coefficient curves; {} has {n}",
                        homotopy::COEFFICIENT_CURVES_MAX_AGENTS,
                        a.scenario.display()
                    )));
                }
            }
            _ => {
                return Err(bad_input(format!(
                    "--coefficients draws the potential flow: {} is not a homotopy scenario with [homotopy] path = \"potential\"",
                    a.scenario.display()
                )))
            }
        }
    }
    let outputs = Outputs {
        out: a.out,
        csv: a.csv,
        samples: a.samples,
        svg: a.svg,
        pictures: crate::view::Pictures {
            html: a.html,
            plots: a.plots,
        },
        json: a.json,
        view: a.view,
    };
    run_plan(&a.scenario, scenario, coefficients, outputs)
}

fn run_plan(scenario_path: &Path, scenario: AnyScenario, coefficients: Option<PathBuf>, outputs: Outputs) -> Result<(), Failure> {
    let samples = outputs.samples;
    let rows = outputs.csv.as_ref().map_or(0, |_| samples);
    let scenario = match scenario {
        AnyScenario::HomotopyPlanar(s) => s,
        AnyScenario::HomotopySpatial(h) => {
            check_rows(rows, h.start.len())?;
            return run_plan_homotopy3(scenario_path, &h, outputs);
        }
        AnyScenario::Lines(l) => {
            check_rows(rows, l.formations.agents())?;
            return match &l.formations {
                Formations::Planar { start, goal } => run_plan_lines(scenario_path, &l, start, goal, outputs),
                Formations::Spatial { start, goal } => run_plan_lines(scenario_path, &l, start, goal, outputs),
            };
        }
        AnyScenario::Continuum(c) => {
            return match &c.problem {
                ContinuumProblem::Planar(setup) => {
                    check_rows(rows, setup.start.len())?;
                    run_plan_continuum(scenario_path, &c, setup, outputs)
                }
                ContinuumProblem::Spatial(setup) => {
                    check_rows(rows, setup.start.len())?;
                    run_plan_continuum(scenario_path, &c, setup, outputs)
                }
            };
        }
    };
    let Outputs {
        out,
        csv,
        svg,
        pictures,
        json,
        ..
    } = outputs;
    check_rows(rows, scenario.start.len())?;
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
        families,
    } = outcome;
    if json {
        let summary = serde_json::json!({
            "name": scenario.name,
            "agents": scenario.start.len(),
            "planning_seconds": planning_seconds,
            "homotopy": plan.homotopy,
            "waypoints": plan.waypoints.as_ref().map(|w| serde_json::json!({"legs": w.legs.len()})),
            "potential": planned.potential,
            "families": families,
            "verification": report,
        });
        println!("{}", serde_json::to_string_pretty(&summary).expect("serialisable"));
    } else {
        print_plan_summary(&scenario, &planned, planning_seconds);
        print_families(&families, scenario.limits.is_some());
        if let Some(t) = &timing {
            print_timing(t);
        }
        print_report(&report, "verification (independent of the planner)");
    }
    if !report.passed() {
        let best = families.iter().find(|f| f.chosen).map_or(String::new(), |f| {
            format!(
                "; the best path family was {} (separation {})",
                f.family,
                separation_text(f.separation)
            )
        });
        return Err(infeasible(format!("{}{best}", failure_reason(scenario_path, &report))));
    }
    let mut outputs = Vec::new();
    if let Some(path) = out {
        outputs.push((path, serde_json::to_vec_pretty(&plan).expect("serialisable")));
    }
    if let Some(path) = csv {
        outputs.push((path, csv_bytes(&planned.path, &law, samples)));
    }
    let decorations = travelling_disc(
        planned.detour.as_ref(),
        planned.disc.as_ref().and_then(|d| d.route.as_ref()).map(|r| r.disc_radius),
    );
    if let Some(path) = svg {
        outputs.push((
            path,
            render::svg_among(
                &scenario.name,
                &planned.path,
                &scenario.goal,
                scenario.radius,
                Some(&law),
                &scenario.obstacles,
                &decorations,
                &render::Marks {
                    closest: report.separation.as_ref(),
                    axes: ["x", "y"],
                },
            )
            .into_bytes(),
        ));
    }
    outputs.extend(crate::view::plan_pictures(
        &pictures,
        &scenario.name,
        scenario_path,
        &planned.path,
        &law,
        &report,
        &scenario.obstacles,
        &decorations,
    ));
    if let (Some(path), Some(p)) = (coefficients, &planned.potential) {
        outputs.push((path, render::coefficients_svg(&scenario.name, &p.coefficient_curves).into_bytes()));
    }
    write_all(outputs)
}

/// Output options of `plan`.
pub(crate) struct Outputs {
    out: Option<PathBuf>,
    csv: Option<PathBuf>,
    samples: usize,
    svg: Option<PathBuf>,
    pictures: crate::view::Pictures,
    json: bool,
    view: render::View,
}

pub(crate) fn run_plan_continuum<const D: usize>(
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
        boxes,
    } = outcome;
    let summary = serde_json::json!({
        "name": scenario.name,
        "agents": setup.start.len(),
        "planning_seconds": planning_seconds,
        "continuum": {
            "map": file.map,
            "certificates": file.certificates,
            "quadratic": file.quadratic,
            "fit_residual": file.fit_residual,
            "boxes": file.boxes,
        },
        "verification": report,
    });
    let formation = AffineFormation {
        map: &planned.map,
        start: &setup.start,
    };
    let goal = setup.goal_positions().unwrap_or_default();
    let finished = Finished {
        scenario_path,
        name: &scenario.name,
        summary,
        timing: timing.as_ref(),
        report: &report,
        agreement,
        plan: serde_json::to_vec_pretty(&file).expect("serialisable"),
        obstacles: &scenario.obstacles,
        decorations: render::Decorations {
            rings: box_outlines(&planned.map, boxes.as_ref().map(|b| b.reference_sides.as_slice())),
            discs: Vec::new(),
            // Where no agent's centre may go.
            grown: (!scenario.obstacles.is_empty()).then_some(scenario.radius + scenario.clearance),
            spheres: false,
        },
    };
    finished.finish(
        || print_continuum_summary(scenario, setup, &planned, boxes.as_ref(), planning_seconds),
        &formation,
        &planned.law,
        &goal,
        scenario.radius,
        outputs,
    )
}

/// `formshift plan` for a homotopy scenario in space.
fn run_plan_homotopy3(
    scenario_path: &Path,
    scenario: &formshift::scenario::SpatialHomotopyScenario,
    outputs: Outputs,
) -> Result<(), Failure> {
    let progress = progress::Spinner::start(format!(
        "planning {} (homotopy, 3-D through a map onto the plane)",
        count(scenario.start.len(), "agent")
    ));
    let outcome = pipeline::plan_homotopy3(scenario, &|stage| progress.on(stage))
        .map_err(|e| infeasible(format!("{}: {e}", scenario_path.display())))?;
    progress.finish();
    let planned = &outcome.planned;
    let summary = serde_json::json!({
        "name": scenario.name,
        "agents": scenario.start.len(),
        "planning_seconds": outcome.planning_seconds,
        "spatial": outcome.file.spatial,
        "homotopy": outcome.file.homotopy,
        "waypoints": outcome.file.waypoints.as_ref().map(|w| serde_json::json!({"legs": w.legs.len()})),
        "potential": planned.plane.potential,
        "families": outcome.families,
        "verification": outcome.report,
    });
    let plane = scenario.in_plane(outcome.file.start.clone(), outcome.file.goal.clone(), outcome.law.clone());
    let best = outcome.families.iter().find(|f| f.chosen).map(|f| (f.family, f.separation));
    let sphere_hint = outcome
        .route_failure
        .as_ref()
        .map(|f| format!("; {f}: method = \"continuum\" plans round obstacles in 3-D too"));
    let finished = Finished {
        scenario_path,
        name: &scenario.name,
        summary,
        timing: outcome.timing.as_ref(),
        report: &outcome.report,
        agreement: None,
        plan: serde_json::to_vec_pretty(&outcome.file).expect("serialisable"),
        obstacles: &scenario.obstacles,
        // The travelling sphere at five instants (seen from above), and the obstacles
        // grown by the clearance its centre keeps.
        decorations: travelling_sphere(outcome.route.as_ref(), outcome.travel.as_ref().map(|t| t.window)),
    };
    let result = finished.finish(
        || {
            print_spatial_summary(scenario, &plane, &outcome);
            print_families(&outcome.families, scenario.limits.is_some());
            if outcome.travel.is_some() && !outcome.families.is_empty() {
                println!("    (the chosen family's sphere travelled badly: the travel formation above replaced it)");
            }
        },
        &outcome.planned.path,
        &outcome.law,
        &scenario.goal,
        scenario.radius,
        outputs,
    );
    // A refusal names the best family, as in the plane, and the sphere's way.
    match result {
        Err(f) if f.code == 1 => {
            let family = best.map_or(String::new(), |(family, separation)| {
                format!(
                    "; the best path family was {family} (separation in space {})",
                    separation_text(separation)
                )
            });
            Err(infeasible(format!("{}{family}{}", f.message, sphere_hint.unwrap_or_default())))
        }
        r => r,
    }
}

/// The travelling disc at five instants of its route, and the obstacles grown by its
/// radius (where its centre may not go), for a plan that travels round obstacles.
pub(crate) fn travelling_disc(detour: Option<&formshift::route::Detour>, disc_radius: Option<f64>) -> render::Decorations {
    let (Some(d), Some(radius)) = (detour, disc_radius) else {
        return render::Decorations::default();
    };
    let [a, b] = d.window.unwrap_or([0.0, 1.0]);
    render::Decorations {
        rings: Vec::new(),
        discs: (0..5).map(|k| (d.frame_at(a + (b - a) * k as f64 / 4.0).0, radius)).collect(),
        grown: Some(radius),
        spheres: false,
    }
}

/// The travelling sphere at five instants of its route (of a travel formation: while
/// it travels, within `window`), seen from above, and the obstacles grown by the
/// clearance its centre keeps.
pub(crate) fn travelling_sphere(
    route: Option<&formshift::homotopy::space_route::SpaceRoute>,
    window: Option<[f64; 2]>,
) -> render::Decorations {
    let Some(r) = route else {
        return render::Decorations::default();
    };
    let [w0, w1] = window.unwrap_or([0.0, 1.0]);
    render::Decorations {
        rings: Vec::new(),
        discs: (0..5)
            .map(|k| {
                let (c, _) = r.at(w0 + (w1 - w0) * k as f64 / 4.0);
                ([c[0], c[1]], r.clear_by)
            })
            .collect(),
        grown: Some(r.clear_by),
        spheres: true,
    }
}

/// The group's box at every pose of a box chain (whose reference box has
/// `reference_sides`), as rings in the plane (seen from above in 3-D: the box's
/// corners' outline there).
pub(crate) fn box_outlines<const D: usize>(
    map: &formshift::continuum::AffineMap<D>,
    reference_sides: Option<&[f64]>,
) -> Vec<Vec<[f64; 2]>> {
    let (formshift::continuum::AffineMap::Boxes(chain), Some(sides)) = (map, reference_sides) else {
        return Vec::new();
    };
    if sides.len() != D {
        return Vec::new();
    }
    // The reference box's corners, mapped by the motion to each pose.
    let (c0, v) = (chain.reference(), chain.axes());
    let corners: Vec<[f64; D]> = (0..1usize << D)
        .map(|m| {
            let sign = |k: usize| if m >> k & 1 == 1 { 0.5 } else { -0.5 };
            std::array::from_fn(|i| c0[i] + (0..D).map(|k| v[i][k] * sign(k) * sides[k]).sum::<f64>())
        })
        .collect();
    chain
        .knots()
        .iter()
        .map(|knot| {
            let (q, b) = map.at(knot.s);
            let mut ring: Vec<[f64; 2]> = corners
                .iter()
                .map(|x| {
                    let y = formshift::geometry::matrix::apply(&q, x);
                    [y[0] + b[0], y[1] + b[1]]
                })
                .collect();
            // Corners in angular order about their centre: a ring (the outline from above in 3-D).
            let c = ring
                .iter()
                .fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]])
                .map(|x| x / ring.len() as f64);
            ring.sort_by(|a, b| (a[1] - c[1]).atan2(a[0] - c[0]).total_cmp(&(b[1] - c[1]).atan2(b[0] - c[0])));
            if D == 3 {
                let idx = formshift::geometry::hull_vertices(&ring);
                ring = idx.iter().map(|&i| ring[i]).collect();
                ring.sort_by(|a, b| (a[1] - c[1]).atan2(a[0] - c[0]).total_cmp(&(b[1] - c[1]).atan2(b[0] - c[0])));
            }
            ring
        })
        .collect()
}

pub(crate) fn run_plan_lines<const D: usize>(
    scenario_path: &Path,
    scenario: &LinesScenario,
    start: &[Point<D>],
    goal: &[Point<D>],
    outputs: Outputs,
) -> Result<(), Failure> {
    let progress = progress::Spinner::start(format!("planning {} (straight lines, {D}-D)", count(start.len(), "agent")));
    let outcome = pipeline::plan_lines(scenario, start, goal, &|stage| progress.on(stage))
        .map_err(|e| infeasible(format!("{}: {e}", scenario_path.display())))?;
    progress.finish();
    let pipeline::LinesOutcome {
        planned,
        law,
        timing,
        report,
        agreement,
        file,
        planning_seconds,
    } = outcome;
    let summary = serde_json::json!({
        "name": scenario.name,
        "agents": start.len(),
        "planning_seconds": planning_seconds,
        "lines": file.lines,
        "verification": report,
    });
    let finished = Finished {
        scenario_path,
        name: &scenario.name,
        summary,
        timing: timing.as_ref(),
        report: &report,
        agreement,
        plan: serde_json::to_vec_pretty(&file).expect("serialisable"),
        obstacles: &scenario.obstacles,
        decorations: travelling_disc(file.detour.as_ref(), file.lines.route.as_ref().map(|r| r.disc_radius)),
    };
    finished.finish(
        || print_lines_summary(scenario, &planned, D, planning_seconds, file.lines.route.as_ref()),
        &planned.path,
        &law,
        goal,
        scenario.radius,
        outputs,
    )
}

/// What a planner's run ends with: its summary (text or JSON), the verdict, the outputs.
struct Finished<'a> {
    scenario_path: &'a Path,
    name: &'a str,
    summary: serde_json::Value,
    timing: Option<&'a formshift::timing::optimal::TimingReport>,
    report: &'a formshift::verify::Report,
    agreement: Option<pipeline::Agreement>,
    plan: Vec<u8>,
    obstacles: &'a [formshift::geometry::Obstacle],
    /// What the picture shows besides the paths.
    decorations: render::Decorations,
}

impl Finished<'_> {
    /// Prints the summary (`print_summary` for text), refuses a failed verification or a
    /// disagreement (exit 1, nothing written), and writes the plan, the CSV of `motion`
    /// and its picture (seen from above in 3-D).
    fn finish<const D: usize>(
        self,
        print_summary: impl FnOnce(),
        motion: &(impl formshift::path::GroupPath<D> + Sync),
        law: &formshift::timing::TimeLaw,
        goal: &[Point<D>],
        radius: f64,
        outputs: Outputs,
    ) -> Result<(), Failure> {
        if outputs.json {
            println!("{}", serde_json::to_string_pretty(&self.summary).expect("serialisable"));
        } else {
            print_summary();
            if let Some(t) = self.timing {
                print_timing(t);
            }
            print_report(self.report, "verification (independent of the planner)");
            if let Some(a) = self.agreement.as_ref().map(agreement_text) {
                println!("  {a}");
            }
        }
        if !self.report.passed() {
            return Err(infeasible(failure_reason(self.scenario_path, self.report)));
        }
        if let Some(a) = self.agreement.as_ref().filter(|a| !a.agrees) {
            return Err(infeasible(agreement_text(a)));
        }
        let mut files = Vec::new();
        if let Some(path) = outputs.out {
            files.push((path, self.plan));
        }
        if let Some(path) = outputs.csv {
            let mut buf = Vec::new();
            write_csv(&mut buf, motion, law, outputs.samples).expect("writing to memory cannot fail");
            files.push((path, buf));
        }
        files.extend(crate::view::plan_pictures(
            &outputs.pictures,
            self.name,
            self.scenario_path,
            motion,
            law,
            self.report,
            self.obstacles,
            &self.decorations,
        ));
        if let Some(path) = outputs.svg {
            let view = outputs.view;
            let title = if D == 3 {
                format!("{} ({})", self.name, view.words())
            } else {
                self.name.to_string()
            };
            let goal: Vec<[f64; 2]> = goal.iter().map(|p| view.of(p)).collect();
            // Another view than from above shows the obstacles in its coordinates; the
            // decorations are drawn from above only.
            let (obstacles, decorations) = if D == 3 && view != render::View::Top {
                (
                    self.obstacles.iter().map(|o| view.obstacle(o)).collect(),
                    render::Decorations::default(),
                )
            } else {
                (self.obstacles.to_vec(), self.decorations)
            };
            let axes = if D == 3 { view.axes() } else { [0, 1] };
            files.push((
                path,
                render::svg_among(
                    &title,
                    &render::Projected(motion, axes),
                    &goal,
                    radius,
                    Some(law),
                    &obstacles,
                    &decorations,
                    &render::Marks {
                        closest: self.report.separation.as_ref(),
                        axes: axes.map(|c| ["x", "y", "z"][c]),
                    },
                )
                .into_bytes(),
            ));
        }
        write_all(files)
    }
}

/// The planner's exact closest approach against the verifier's bracket, in words.
pub(crate) fn agreement_text(a: &pipeline::Agreement) -> String {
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
