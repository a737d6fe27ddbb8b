//! Every method on the same formations, side by side: the figures a user weighs when
//! choosing a plan, each computed in the same run by the same verifier.
//!
//! The scenario's formations, radius, duration and limits are given to every method
//! that applies (the homotopy method, in space through its map onto the plane; straight lines with the optimal
//! assignment; the continuum method with the goal points in the assignment's order).
//! Each method plans for points; its row then says whether its certified separation
//! exceeds twice the radius. Motion is measured twice: at one common duration (the
//! scenario's, or else the straight-line plan's fastest under the limits), and as the
//! fastest duration under the scenario's limits.
//!
//! ```
//! use formshift::compare::compare;
//! use formshift::scenario::{AnyScenario, Format};
//! let text = "method = \"lines\"\nduration = 4.0\n[agents]\nstart = [[0, 0], [2, 0], [0, 2], [2, 2]]\ngoal = [[5, 5], [7, 5], [5, 7], [7, 7]]\n";
//! let scenario = AnyScenario::parse(text, Format::Toml, "four.toml").unwrap();
//! let table = compare(&scenario);
//! let lines = table.rows.iter().find(|r| r.method == "lines").unwrap();
//! assert!(lines.figures.as_ref().unwrap().certified_separation > 1.99);
//! ```

use crate::continuum::{GoalSpec, MapChoice};
use crate::geometry::{Obstacle, Point};
use crate::homotopy::{Frame, GammaChoice, PathFamily};
use crate::lines::Assignment;
use crate::path::GroupPath;
use crate::pipeline::{run, Outcome};
use crate::plan::{AnyPlan, PlanMotion};
use crate::scenario::{
    AnyScenario, ContinuumProblem, ContinuumScenario, ContinuumSetup, Formations, HomotopyScenario, HomotopySettings, LimitSettings,
    LinesScenario, SpatialHomotopyScenario,
};
use crate::timing::optimal::{self, Limits};
use crate::timing::{LawShape, TimeLaw};
use crate::verify::{verify, VerifyOptions};
use serde::Serialize;

/// Samples per agent for the path lengths (chords: exact for lines, below the true
/// length by O(1/samples²) for curves).
const LENGTH_SAMPLES: usize = 2048;

/// A method's outcome and its plan file read back, or why it gave none.
type Planned = Result<(Outcome, AnyPlan), CompareError>;

/// Why a row of the comparison has no figures.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// The planner refused the scenario (boxed: the pipeline's error is large).
    #[error(transparent)]
    Planning(#[from] Box<crate::pipeline::PipelineError>),
    /// Its plan file did not read back.
    #[error(transparent)]
    PlanFile(#[from] crate::plan::PlanError),
    /// Its motion could not be rebuilt from the file.
    #[error(transparent)]
    Motion(#[from] crate::plan::UseError),
}

/// One method's figures.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Figures {
    /// The verifier's certified lower bound on the distance between two agents' centres.
    pub certified_separation: f64,
    /// The smaller closest-pair distance of the start and the goal formation.
    pub endpoint_separation: f64,
    /// Whether the certified separation exceeds twice the radius (and, with obstacles,
    /// the certified clearance is at least the required one).
    pub safe_for_radius: bool,
    /// With obstacles: the certified smallest gap between an agent's disc and an obstacle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub obstacle_clearance: Option<f64>,
    /// Σ over agents of each path's length.
    pub total_length: f64,
    /// The longest agent's path.
    pub longest_length: f64,
    /// Certified peak speed at the common duration.
    pub peak_speed: f64,
    /// Certified peak acceleration at the common duration.
    pub peak_accel: f64,
    /// Fastest duration under the scenario's limits, if it has limits.
    pub fastest_duration: Option<f64>,
    /// Seconds the planner took.
    pub planning_seconds: f64,
    /// Bytes of the plan file (JSON).
    pub plan_bytes: usize,
}

impl Figures {
    /// Separation along the path over the endpoint separation.
    pub fn separation_ratio(&self) -> f64 {
        self.certified_separation / self.endpoint_separation
    }
}

/// One method's row: its figures, or why it gave none.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Row {
    /// The method (and for the homotopy method its path family).
    pub method: String,
    /// How it was run, in a few words.
    pub variant: String,
    /// Its figures.
    pub figures: Option<Figures>,
    /// Why it gave no plan.
    pub refused: Option<String>,
}

/// Every method on one scenario.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Comparison {
    /// Agents.
    pub agents: usize,
    /// 2 or 3.
    pub dimension: usize,
    /// The agent radius every row is judged for.
    pub radius: f64,
    /// The common duration of the speed and acceleration figures.
    pub duration: f64,
    /// The scenario's speed limit, if any.
    pub max_speed: Option<f64>,
    /// The scenario's acceleration limit, if any.
    pub max_accel: Option<f64>,
    /// One row per method.
    pub rows: Vec<Row>,
}

/// Runs every method that applies on the scenario's formations.
pub fn compare(scenario: &AnyScenario) -> Comparison {
    match formations(scenario) {
        Formations::Planar { start, goal } => compare_in(scenario, &start, &goal),
        Formations::Spatial { start, goal } => compare_in(scenario, &start, &goal),
    }
}

fn compare_in<const D: usize>(scenario: &AnyScenario, start: &[Point<D>], goal: &[Point<D>]) -> Comparison {
    let (radius, limits, given_duration) = settings(scenario);
    let shape = law_shape(scenario);
    // Each method plans for points, at the scenario's duration (or 1 s until the common
    // one is known), without limits: the figures below measure it.
    let law = TimeLaw::new(shape.clone(), given_duration.unwrap_or(1.0));
    let world = scenario.obstacles();
    let lines = lines_scenario(start, goal, &law, world);
    let mut runs: Vec<(String, String, Planned)> = Vec::new();
    runs.push(("lines".into(), "straight lines, optimal assignment (CAPT)".into(), planned(&lines)));
    {
        let homotopy = homotopy_scenario(start, goal, &law, PathFamily::Gamma, world);
        runs.push((
            "homotopy γ".into(),
            "one homotopy, γ chosen from 12 on the circle".into(),
            planned(&homotopy),
        ));
        let chain = homotopy_scenario(start, goal, &law, PathFamily::Waypoints { legs: None }, world);
        runs.push((
            "homotopy waypoints".into(),
            "straight homotopies through the straight-line plan's formations".into(),
            planned(&chain),
        ));
        // The potential's barrier sits at contact: it needs the radius it is judged for.
        let settings = crate::homotopy::PotentialSettings {
            radius,
            ..Default::default()
        };
        let potential = homotopy_scenario(start, goal, &law, PathFamily::Potential(settings), world);
        runs.push((
            "homotopy potential".into(),
            "the potential-field flow (Sec. III.B.5) as straight homotopies".into(),
            planned(&potential),
        ));
        // The default, as a user's scenario runs it: every family, chosen for the
        // radius and under the limits (so its planning time is the default's).
        let mut auto = homotopy_scenario(start, goal, &law, PathFamily::Auto, world);
        let limit_settings = limits.map(|limits| LimitSettings {
            limits,
            duration: given_duration,
        });
        match &mut auto {
            AnyScenario::HomotopyPlanar(h) => (h.radius, h.limits) = (radius, limit_settings),
            AnyScenario::HomotopySpatial(h) => (h.radius, h.limits) = (radius, limit_settings),
            _ => {}
        }
        runs.push((
            "homotopy auto".into(),
            "the default: each family planned, the safe and faster one taken".into(),
            planned(&auto),
        ));
    }
    // The continuum method needs labelled goals: give it the assignment's order.
    let ordered: Option<Vec<Point<D>>> = match &runs[0].2 {
        Ok((_, AnyPlan::Lines(p))) => Some(p.goal_of.iter().map(|&g| goal[g]).collect()),
        _ => None,
    };
    if let Some(ordered) = ordered {
        let continuum = continuum_scenario(start, &ordered, &law, world);
        runs.push((
            "continuum".into(),
            "polar path, goals in the assignment's order".into(),
            planned(&continuum),
        ));
    }
    // The common duration: the scenario's, or the straight-line plan's fastest.
    let fastest = |plan: &AnyPlan| -> Option<f64> {
        let limits = limits?;
        let motion = motion_of::<D>(plan, start).ok()?;
        let (fast, _) = optimal::plan_law(&motion, &limits, None, optimal::DEFAULT_GRID, |law| {
            let (v, a) = motion.motion_bounds(law);
            (v.bound, a.bound)
        })
        .ok()?;
        Some(fast.duration())
    };
    let duration = given_duration
        .or_else(|| runs[0].2.as_ref().ok().and_then(|(_, plan)| fastest(plan)))
        .unwrap_or(1.0);
    let common = TimeLaw::new(shape, duration);
    let rows = runs
        .into_iter()
        .map(|(method, variant, result)| match result {
            Err(reason) => Row {
                method,
                variant,
                figures: None,
                refused: Some(reason.to_string()),
            },
            Ok((outcome, plan)) => match figures(&outcome, &plan, start, &common, radius, world, fastest(&plan)) {
                Ok(figures) => Row {
                    method,
                    variant,
                    figures: Some(figures),
                    refused: None,
                },
                Err(reason) => Row {
                    method,
                    variant,
                    figures: None,
                    refused: Some(reason.to_string()),
                },
            },
        })
        .collect();
    Comparison {
        agents: start.len(),
        dimension: D,
        radius,
        duration,
        max_speed: limits.map(|l| l.max_speed).filter(|v| v.is_finite()),
        max_accel: limits.map(|l| l.max_accel).filter(|v| v.is_finite()),
        rows,
    }
}

/// The figures of one plan, its motion run by `common` and judged for `radius`.
fn figures<const D: usize>(
    outcome: &Outcome,
    plan: &AnyPlan,
    start: &[Point<D>],
    common: &TimeLaw,
    radius: f64,
    world: World,
    fastest_duration: Option<f64>,
) -> Result<Figures, CompareError> {
    let motion = motion_of::<D>(plan, start)?.with_law(common.clone());
    let (speed, accel) = motion.motion_bounds(common);
    let options = VerifyOptions {
        radius,
        obstacles: world.0.to_vec(),
        clearance: world.1,
        ..Default::default()
    };
    let report = verify(&motion.clone().into_trajectories(), &options);
    let obstacle_clearance = report.clearance.as_ref().map(|c| c.min);
    let certified_separation = report.separation.as_ref().map_or(f64::INFINITY, |s| s.min);
    let endpoint_separation = report
        .start_separation
        .zip(report.end_separation)
        .map_or(f64::INFINITY, |(a, b)| a.min(b));
    let (total_length, longest_length) = lengths(&motion);
    let planning_seconds = match outcome {
        Outcome::HomotopyPlanar(h) => h.planning_seconds,
        Outcome::HomotopySpatial(h) => h.planning_seconds,
        Outcome::ContinuumPlanar(c) => c.planning_seconds,
        Outcome::ContinuumSpatial(c) => c.planning_seconds,
        Outcome::LinesPlanar(l) => l.planning_seconds,
        Outcome::LinesSpatial(l) => l.planning_seconds,
    };
    Ok(Figures {
        certified_separation,
        endpoint_separation,
        safe_for_radius: certified_separation > 2.0 * radius && certified_separation > 0.0 && report.clearance_ok(),
        obstacle_clearance,
        total_length,
        longest_length,
        peak_speed: speed.bound,
        peak_accel: accel.bound,
        fastest_duration,
        planning_seconds,
        plan_bytes: outcome.plan_json().len(),
    })
}

fn motion_of<const D: usize>(plan: &AnyPlan, start: &[Point<D>]) -> Result<PlanMotion<D>, CompareError> {
    let start = (!plan.holds_start()).then(|| start.to_vec());
    Ok(plan.motion::<D>(start)?)
}

/// Σ and max over agents of the path length, by chords at [`LENGTH_SAMPLES`] values of s.
fn lengths<const D: usize>(motion: &impl GroupPath<D>) -> (f64, f64) {
    let per_agent: Vec<f64> = (0..motion.agent_count())
        .map(|j| {
            let mut last = motion.position(j, 0.0);
            (1..=LENGTH_SAMPLES)
                .map(|k| {
                    let p = motion.position(j, k as f64 / LENGTH_SAMPLES as f64);
                    let d = p.iter().zip(&last).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
                    last = p;
                    d
                })
                .sum()
        })
        .collect();
    (per_agent.iter().sum(), per_agent.iter().copied().fold(0.0, f64::max))
}

/// The plan and its file read back (every row is measured from its plan file, as any
/// reader would), or the refusal.
fn planned(scenario: &AnyScenario) -> Planned {
    let outcome = run(scenario, &|_| {}).map_err(Box::new)?;
    let plan = AnyPlan::from_json(&outcome.plan_json())?;
    Ok((outcome, plan))
}

fn formations(scenario: &AnyScenario) -> Formations {
    match scenario {
        AnyScenario::HomotopyPlanar(h) => Formations::Planar {
            start: h.start.clone(),
            goal: h.goal.clone(),
        },
        AnyScenario::HomotopySpatial(h) => Formations::Spatial {
            start: h.start.clone(),
            goal: h.goal.clone(),
        },
        AnyScenario::Lines(l) => l.formations.clone(),
        AnyScenario::Continuum(c) => match &c.problem {
            ContinuumProblem::Planar(p) => Formations::Planar {
                start: p.start.clone(),
                goal: p.goal_positions().unwrap_or_else(|| p.start.clone()),
            },
            ContinuumProblem::Spatial(p) => Formations::Spatial {
                start: p.start.clone(),
                goal: p.goal_positions().unwrap_or_else(|| p.start.clone()),
            },
        },
    }
}

/// Radius, limits and duration of any scenario.
fn settings(scenario: &AnyScenario) -> (f64, Option<Limits>, Option<f64>) {
    let (radius, limits, law): (f64, Option<LimitSettings>, &TimeLaw) = match scenario {
        AnyScenario::HomotopyPlanar(h) => (h.radius, h.limits, &h.time_law),
        AnyScenario::HomotopySpatial(h) => (h.radius, h.limits, &h.time_law),
        AnyScenario::Continuum(c) => (c.radius, c.limits, &c.time_law),
        AnyScenario::Lines(l) => (l.radius, l.limits, &l.time_law),
    };
    // Under limits without a duration the scenario's law is a 1 s stand-in.
    let duration = match limits {
        Some(LimitSettings { duration, .. }) => duration,
        None => Some(law.duration()),
    };
    (radius, limits.map(|l| l.limits), duration)
}

fn law_shape(scenario: &AnyScenario) -> LawShape {
    let law = match scenario {
        AnyScenario::HomotopyPlanar(h) => &h.time_law,
        AnyScenario::HomotopySpatial(h) => &h.time_law,
        AnyScenario::Continuum(c) => &c.time_law,
        AnyScenario::Lines(l) => &l.time_law,
    };
    match law.shape() {
        LawShape::Power { exponent } => LawShape::Power { exponent: *exponent },
        LawShape::Linear => LawShape::Linear,
        _ => LawShape::Smooth,
    }
}

fn lines_scenario<const D: usize>(start: &[Point<D>], goal: &[Point<D>], law: &TimeLaw, world: World) -> AnyScenario {
    AnyScenario::Lines(LinesScenario {
        obstacles: world.0.to_vec(),
        clearance: world.1,
        name: "compare".into(),
        time_law: law.clone(),
        radius: 0.0,
        formations: formations_of(start, goal),
        assignment: Assignment::Optimal,
        limits: None,
    })
}

fn homotopy_scenario<const D: usize>(start: &[Point<D>], goal: &[Point<D>], law: &TimeLaw, path: PathFamily, world: World) -> AnyScenario {
    let homotopy = HomotopySettings {
        path,
        gamma: GammaChoice::Auto,
        frame: Frame::Centroid,
        candidates: 12,
    };
    match formations_of(start, goal) {
        Formations::Planar { start, goal } => AnyScenario::HomotopyPlanar(HomotopyScenario {
            obstacles: world.0.to_vec(),
            clearance: world.1,
            name: "compare".into(),
            time_law: law.clone(),
            radius: 0.0,
            start,
            goal,
            homotopy,
            limits: None,
        }),
        Formations::Spatial { start, goal } => AnyScenario::HomotopySpatial(SpatialHomotopyScenario {
            obstacles: world.0.to_vec(),
            clearance: world.1,
            name: "compare".into(),
            time_law: law.clone(),
            radius: 0.0,
            start,
            goal,
            homotopy,
            projection: Default::default(),
            limits: None,
        }),
    }
}

fn continuum_scenario<const D: usize>(start: &[Point<D>], goal: &[Point<D>], law: &TimeLaw, world: World) -> AnyScenario {
    let problem = match formations_of(start, goal) {
        Formations::Planar { start, goal } => ContinuumProblem::Planar(ContinuumSetup {
            start,
            goal: GoalSpec::Positions(goal),
            map: MapChoice::Polar,
            boxes: None,
        }),
        Formations::Spatial { start, goal } => ContinuumProblem::Spatial(ContinuumSetup {
            start,
            goal: GoalSpec::Positions(goal),
            map: MapChoice::Polar,
            boxes: None,
        }),
    };
    AnyScenario::Continuum(ContinuumScenario {
        obstacles: world.0.to_vec(),
        clearance: world.1,
        roadmap: Default::default(),
        name: "compare".into(),
        time_law: law.clone(),
        radius: 0.0,
        problem,
        limits: None,
    })
}

/// The obstacles and the clearance kept from them.
type World<'a> = (&'a [Obstacle], f64);

fn formations_of<const D: usize>(start: &[Point<D>], goal: &[Point<D>]) -> Formations {
    let cast2 = |p: &[Point<D>]| p.iter().map(|x| [x[0], x[1]]).collect();
    let cast3 = |p: &[Point<D>]| p.iter().map(|x| [x[0], x[1], x[2]]).collect();
    if D == 2 {
        Formations::Planar {
            start: cast2(start),
            goal: cast2(goal),
        }
    } else {
        Formations::Spatial {
            start: cast3(start),
            goal: cast3(goal),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Format;

    #[test]
    fn every_method_is_measured_on_the_same_formations_and_lines_are_exact() {
        let text = "method = \"homotopy\"\n[limits]\nmax_speed = 2.0\nmax_accel = 1.0\n[agents]\nradius = 0.2\nstart = [[0, 0], [2, 0], [0, 2], [2, 2]]\ngoal = [[6, 1], [7, 3], [9, 1], [8, -1]]\n";
        let scenario = AnyScenario::parse(text, Format::Toml, "t.toml").unwrap();
        let table = compare(&scenario);
        assert_eq!(table.rows[0].method, "lines");
        assert_eq!(table.rows[1].method, "homotopy γ");
        assert_eq!(table.rows[2].method, "homotopy waypoints");
        assert_eq!(table.rows[4].method, "homotopy auto");
        let lines = table.rows[0].figures.as_ref().expect("lines plan");
        // Without a duration the common one is the straight-line plan's fastest.
        assert_eq!(Some(table.duration), lines.fastest_duration);
        // Straight lines on the smooth law: peak speed 15/8 and peak acceleration
        // 10/√3 of the longest chord over T and T² (the quintic's closed forms).
        let t = table.duration;
        let speed = 1.875 * lines.longest_length / t;
        let accel = 10.0 / 3f64.sqrt() * lines.longest_length / (t * t);
        assert!((lines.peak_speed - speed).abs() < 1e-5 * speed, "{} vs {speed}", lines.peak_speed);
        assert!((lines.peak_accel - accel).abs() < 1e-5 * accel, "{} vs {accel}", lines.peak_accel);
        // The time-optimal law is faster than the smooth one within the same limits.
        assert!(t < lines.longest_length * 1.875 / 2.0 || t < (10.0 / 3f64.sqrt() * lines.longest_length).sqrt());
        // Straight lines: the length is the sum of the chords.
        let planned = crate::lines::plan(
            &[[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [2.0, 2.0]],
            &[[6.0, 1.0], [7.0, 3.0], [9.0, 1.0], [8.0, -1.0]],
            0.0,
            Assignment::Optimal,
        )
        .unwrap();
        assert!((lines.total_length - planned.length).abs() < 1e-9 * planned.length);
        assert!(lines.safe_for_radius);
        for row in &table.rows {
            if let Some(f) = &row.figures {
                assert!(
                    f.certified_separation <= f.endpoint_separation * (1.0 + 1e-9),
                    "{}: {f:?}",
                    row.method
                );
                assert!(f.longest_length <= f.total_length);
            }
        }
    }
}
