//! Unicycle tracking of the text's examples (Fig. 15 and Fig. 23).

use formshift::continuum::{self, AffineFormation, ContinuumOptions};
use formshift::homotopy::{self, HomotopyOptions};
use formshift::path::GroupPath;
use formshift::scenario::{AnyScenario, ContinuumProblem, Format};
use formshift::timing::TimeLaw;
use formshift::track::{track, Pose, TrackOptions, TrackReport};
use formshift::verify::VerifyOptions;
use proptest::prelude::*;

fn load(name: &str) -> AnyScenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name);
    let text = std::fs::read_to_string(&path).expect("example exists");
    AnyScenario::parse(&text, Format::of_path(name), name).expect("example parses")
}

/// The Fig. 15 plan: its path, law, goal set and certified separation.
fn fig15() -> (formshift::path::HermitePath<2>, TimeLaw, Vec<[f64; 2]>, f64) {
    let AnyScenario::HomotopyPlanar(s) = load("unicycles-square-to-circle.toml") else {
        panic!("a homotopy scenario")
    };
    let options = HomotopyOptions {
        gamma: s.homotopy.gamma,
        frame: s.homotopy.frame,
        ..Default::default()
    };
    let planned = homotopy::plan(&s.start, &s.goal, &options).expect("plans");
    let separation = planned.chosen.separation.expect("certified");
    (planned.path, s.time_law, s.goal, separation)
}

fn run(path: &impl GroupPath<2>, law: &TimeLaw, error: Pose, goal: &[[f64; 2]]) -> TrackReport {
    let options = TrackOptions {
        initial_error: error,
        // Generous goal tolerance: the question is how close, answered by the report.
        check: VerifyOptions {
            radius: 0.0,
            goal: Some(goal.to_vec()),
            goal_tolerance: Some(1.0),
            ..Default::default()
        },
        ..Default::default()
    };
    track(path, law, &options).expect("tracks").report
}

/// The tracking error decays: each quarter of [0, T] ends with a smaller largest
/// error than the first, and the last is a small fraction of the initial offset.
fn assert_decays(report: &TrackReport, initial: f64) {
    let q = report.max_error_by_quarter;
    assert!(q[0] >= initial * 0.99, "the first quarter holds the initial error: {q:?}");
    assert!(q[3] < 0.02 * initial, "recovered by the last quarter: {q:?}");
    assert!(q[2] < q[0] && q[3] < q[1], "decays: {q:?}");
}

#[test]
fn fig15_robots_on_their_reference_stay_on_it() {
    let (path, law, goal, separation) = fig15();
    let report = run(&path, &law, Pose::default(), &goal);
    // Starting on the reference with its heading, the closed loop is the reference
    // (to RK4's accuracy: steps end where the curvature jumps).
    assert!(report.max_error.value < 1e-8, "{:?}", report.max_error);
    let tracked = report.verification.separation.as_ref().expect("pairs").min;
    assert!(
        (tracked - separation).abs() < 1e-3 * separation,
        "tracked separation {tracked} is the plan's {separation}"
    );
}

#[test]
fn fig15_initial_pose_errors_are_recovered_without_collisions() {
    let (path, law, goal, separation) = fig15();
    let error = Pose {
        x: 1.0,
        y: -1.0,
        theta: 0.5,
    };
    let report = run(&path, &law, error, &goal);
    assert_decays(&report, 2f64.sqrt());
    assert!(report.final_position_error.value < 0.01, "{:?}", report.final_position_error);
    assert!(report.final_heading_error.value < 0.01, "{:?}", report.final_heading_error);
    let tracked = report.verification.separation.as_ref().expect("pairs").min;
    assert!(
        tracked - 2.0 * report.chord_allowance > 0.5 * separation,
        "no collision: tracked separation {tracked} (plan {separation}, chords ±{})",
        report.chord_allowance
    );
    assert!(report.verification.goal.as_ref().is_some_and(|g| g.reached), "ends on the goal set");
}

#[test]
fn fig23_continuum_square_to_rectangle_is_tracked() {
    let AnyScenario::Continuum(s) = load("unicycles-square-to-rectangle.toml") else {
        panic!("a continuum scenario")
    };
    let ContinuumProblem::Planar(setup) = &s.problem else {
        panic!("2-D")
    };
    let options = ContinuumOptions {
        map: setup.map,
        ..Default::default()
    };
    let planned = continuum::plan(&setup.start, &setup.goal, s.time_law.clone(), &options).expect("plans");
    let formation = AffineFormation {
        map: &planned.map,
        start: &setup.start,
    };
    let goal = setup.goal_positions().expect("goal");
    let error = Pose {
        x: 0.2,
        y: 0.2,
        theta: -0.3,
    };
    let report = run(&formation, &planned.law, error, &goal);
    assert_decays(&report, 0.2 * 2f64.sqrt());
    assert!(report.final_position_error.value < 0.01, "{:?}", report.final_position_error);
    let tracked = report.verification.separation.as_ref().expect("pairs").min;
    let exact = planned.certificates.min_distance.as_ref().expect("pairs").value;
    assert!(
        tracked - 2.0 * report.chord_allowance > 0.5 * exact,
        "no collision: tracked {tracked}, plan {exact}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]
    /// Random initial pose errors (up to 1.5 units and 1 rad) are recovered, and the
    /// tracked robots keep at least half the plan's separation.
    #[test]
    fn random_initial_errors_are_recovered(dx in -1.5f64..1.5, dy in -1.5f64..1.5, dth in -1.0f64..1.0) {
        prop_assume!(dx.hypot(dy) > 0.1);
        let (path, law, goal, separation) = fig15();
        let report = run(&path, &law, Pose { x: dx, y: dy, theta: dth }, &goal);
        let q = report.max_error_by_quarter;
        prop_assert!(q[3] < 0.05 * dx.hypot(dy).max(0.1), "recovered: {q:?}");
        let tracked = report.verification.separation.as_ref().expect("pairs").min;
        prop_assert!(tracked > 0.5 * separation, "separation {tracked} vs plan {separation}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10, ..ProptestConfig::default() })]
    /// Robots started on their references stay on them through any random plan (its
    /// cusps and curvature jumps included), and keep the plan's separation.
    #[test]
    fn robots_started_on_random_plans_stay_on_them((start, goal) in (2usize..12).prop_flat_map(|n| {
        let points = prop::collection::vec(prop::array::uniform2(0.0f64..10.0), n);
        (points.clone(), points)
    })) {
        let distinct = |p: &[[f64; 2]]| formshift::geometry::closest_pair(p).is_none_or(|c| c.2 > 0.05);
        prop_assume!(distinct(&start) && distinct(&goal));
        let Ok(planned) = homotopy::plan(&start, &goal, &HomotopyOptions { candidates: 4, ..Default::default() }) else {
            return Ok(());
        };
        let law = TimeLaw::new(formshift::timing::LawShape::Smooth, 10.0);
        let report = run(&planned.path, &law, Pose::default(), &goal);
        prop_assert!(report.max_error.value < 1e-6, "{:?}", report.max_error);
        let (tracked, plan) = (report.verification.separation.as_ref().expect("pairs").min, planned.chosen.separation.expect("certified"));
        prop_assert!(tracked >= plan - 2.0 * report.chord_allowance - 1e-6, "tracked {} vs plan {}", tracked, plan);
    }
}
