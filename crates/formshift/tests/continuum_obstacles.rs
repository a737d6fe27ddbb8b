//! The continuum method among obstacles (Sec. IV.E): the group's box through a chain
//! of poses, placed by the user or found by a seeded roadmap; every plan verified.

use formshift::continuum::boxes::{BoxError, BoxSource, PlacedBox, RoadmapOptions};
use formshift::continuum::{plan_among, ContinuumError, ContinuumOptions, GoalSpec};
use formshift::geometry::{matrix, Obstacle};
use formshift::timing::{LawShape, TimeLaw};
use formshift::verify::{verify, Trajectories, VerifyOptions};

/// The text's square of side 4 (a 3 × 3 grid of agents) ...
fn square() -> Vec<[f64; 2]> {
    (0..9).map(|k| [-2.0 + 2.0 * (k % 3) as f64, -2.0 + 2.0 * (k / 3) as f64]).collect()
}

/// ... to the 8 × 2 rectangle at (30, 0), through a slot 3 high between two blocks
/// (Fig. 24): the square box cannot pass it, the flattened one can.
fn slot() -> Vec<Obstacle> {
    vec![
        Obstacle::polygon(&[[12.0, 2.0], [18.0, 2.0], [18.0, 40.0], [12.0, 40.0]]).expect("upper block"),
        Obstacle::polygon(&[[12.0, -40.0], [18.0, -40.0], [18.0, -2.0], [12.0, -2.0]]).expect("lower block"),
    ]
}

fn goal() -> GoalSpec<2> {
    GoalSpec::Transform {
        matrix: [[2.0, 0.0], [0.0, 0.5]],
        translation: [60.0, 0.0],
    }
}

const RADIUS: f64 = 0.2;
const CLEARANCE: f64 = 0.1;

fn options() -> ContinuumOptions {
    ContinuumOptions {
        radius: RADIUS,
        ..Default::default()
    }
}

fn law() -> TimeLaw {
    TimeLaw::new(LawShape::Smooth, 20.0)
}

fn verified(plan: &formshift::ContinuumPlan<2>, obstacles: &[Obstacle]) -> formshift::Report {
    let report = verify(
        &Trajectories::Affine {
            map: plan.map.clone(),
            start: square(),
            law: plan.law.clone(),
        },
        &VerifyOptions {
            radius: RADIUS,
            obstacles: obstacles.to_vec(),
            clearance: CLEARANCE,
            goal: Some(square().iter().map(|x| [2.0 * x[0] + 60.0, 0.5 * x[1]]).collect()),
            ..Default::default()
        },
    );
    assert!(report.passed(), "the verifier passes the plan: {report:?}");
    report
}

#[test]
fn the_roadmap_flattens_the_group_through_the_slot() {
    let obstacles = slot();
    let source = BoxSource::Roadmap(RoadmapOptions::default());
    let (plan, report) = plan_among(&square(), &goal(), law(), &options(), &obstacles, CLEARANCE, &source).expect("a chain");
    assert_eq!(report.source, "roadmap", "the direct way is blocked");
    let v = verified(&plan, &obstacles);
    let c = v.clearance.expect("obstacles given");
    assert!(c.min >= CLEARANCE, "certified clearance {} ≥ {CLEARANCE}", c.min);
    assert!(
        report.box_clearance.expect("obstacles near") >= CLEARANCE,
        "the swept box keeps the clearance: {report:?}"
    );
    // Inside the slot (x from 12 to 18) the box is flat enough: 2.4 + 2 × 0.1 < 4.
    let narrow = report.poses.iter().any(|p| p.sides[1] <= 3.6 - 2.0 * RADIUS);
    assert!(narrow, "the group flattens to pass: {report:?}");
    for pose in &report.poses {
        assert!((pose.measure - 16.0).abs() < 1e-9, "constant area as in the text: {pose:?}");
    }
    let again = plan_among(&square(), &goal(), law(), &options(), &obstacles, CLEARANCE, &source).expect("a chain");
    assert_eq!(again.0.map.spec(), plan.map.spec(), "the same seed, the same plan");
}

#[test]
fn placed_boxes_are_followed_and_a_blocked_leg_is_named() {
    let obstacles = slot();
    let flat = |x: f64| PlacedBox {
        center: [x, 0.0],
        sides: [8.0, 2.0],
        rotation: matrix::identity(),
    };
    let source = BoxSource::Placed(vec![flat(6.0), flat(24.0)]);
    let (plan, report) = plan_among(&square(), &goal(), law(), &options(), &obstacles, CLEARANCE, &source).expect("a chain");
    assert_eq!(report.source, "placed", "the user's boxes");
    assert_eq!(report.poses.len(), 4, "start, two boxes, goal");
    assert_eq!(report.poses[1].center, vec![6.0, 0.0], "the first placed box");
    verified(&plan, &obstacles);
    // A square box just before the slot flattens too late on its way to the goal.
    let square_box = PlacedBox {
        center: [6.0, 0.0],
        sides: [4.0, 4.0],
        rotation: matrix::identity(),
    };
    let err = plan_among(
        &square(),
        &goal(),
        law(),
        &options(),
        &obstacles,
        CLEARANCE,
        &BoxSource::Placed(vec![square_box]),
    )
    .expect_err("the square cannot pass the slot");
    match err {
        ContinuumError::Boxes(BoxError::LegBlocked { from, to, obstacle, .. }) => {
            assert_eq!(
                (from.as_str(), to.as_str()),
                ("continuum.boxes[0]", "the goal box"),
                "the leg is named"
            );
            assert!(obstacle < 2, "a wall block: {obstacle}");
        }
        other => panic!("a blocked leg, not {other:?}"),
    }
    // A box placed on an obstacle.
    let on_wall = PlacedBox {
        center: [15.0, 6.0],
        ..flat(0.0)
    };
    let err = plan_among(
        &square(),
        &goal(),
        law(),
        &options(),
        &obstacles,
        CLEARANCE,
        &BoxSource::Placed(vec![on_wall]),
    )
    .expect_err("inside the wall");
    assert!(
        matches!(&err, ContinuumError::Boxes(BoxError::PoseBlocked { pose, obstacle: 0, .. }) if pose == "continuum.boxes[0]"),
        "{err:?}"
    );
}

#[test]
fn a_door_narrower_than_the_flattest_group_is_refused() {
    // A closed room round the start with a door 1.2 wide: the flattest box (agents 2r
    // apart, sides at most ×4) is 1.4 wide.
    let obstacles: Vec<Obstacle> = [
        [[-8.0, 8.0], [9.0, 8.0], [9.0, 9.0], [-8.0, 9.0]],
        [[-8.0, -9.0], [9.0, -9.0], [9.0, -8.0], [-8.0, -8.0]],
        [[-9.0, -9.0], [-8.0, -9.0], [-8.0, 9.0], [-9.0, 9.0]],
        [[8.0, 0.6], [9.0, 0.6], [9.0, 8.0], [8.0, 8.0]],
        [[8.0, -8.0], [9.0, -8.0], [9.0, -0.6], [8.0, -0.6]],
    ]
    .iter()
    .map(|wall| Obstacle::polygon(wall).expect("a wall"))
    .collect();
    let source = BoxSource::Roadmap(RoadmapOptions {
        samples: 100,
        ..Default::default()
    });
    let err = plan_among(&square(), &goal(), law(), &options(), &obstacles, CLEARANCE, &source).expect_err("too narrow");
    match &err {
        ContinuumError::Boxes(BoxError::NoChain { smallest_width, .. }) => {
            assert!(
                *smallest_width > 1.2,
                "the group cannot become narrower than the slot: {smallest_width}"
            );
            assert!(err.to_string().contains("narrowest it can become"), "{err}");
        }
        other => panic!("no chain, not {other:?}"),
    }
}

#[test]
fn random_fields_give_verified_plans_or_reasons() {
    // Seeded fields of discs between start and goal: every plan returned passes the
    // verifier; the same seed gives the same plan.
    let mut next = {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    };
    let mut planned = 0;
    for field in 0..8 {
        let mut obstacles = Vec::new();
        while obstacles.len() < 6 {
            let c = [8.0 + 44.0 * next(), -15.0 + 30.0 * next()];
            let r = 1.0 + 2.0 * next();
            // Keep the start and goal boxes (with the agents' radius) clear.
            if c[0] - r > 6.0 && c[0] + r < 54.0 {
                obstacles.push(Obstacle::circle(c, r).expect("a disc"));
            }
        }
        let source = BoxSource::Roadmap(RoadmapOptions {
            seed: field,
            ..Default::default()
        });
        match plan_among(&square(), &goal(), law(), &options(), &obstacles, CLEARANCE, &source) {
            Ok((plan, _)) => {
                verified(&plan, &obstacles);
                let again = plan_among(&square(), &goal(), law(), &options(), &obstacles, CLEARANCE, &source).expect("the same");
                assert_eq!(again.0.map.spec(), plan.map.spec(), "field {field}: the same seed, the same plan");
                planned += 1;
            }
            Err(ContinuumError::Boxes(BoxError::NoChain { .. })) => {}
            Err(other) => panic!("field {field}: {other}"),
        }
    }
    assert!(planned >= 6, "most fields are passable: {planned} of 8");
}

#[test]
fn a_block_of_drones_passes_spheres_and_boxes_in_space() {
    // A 2 × 2 × 2 block (side 2) flies 30 along x, flattening to 4 × 4 × 0.5 to pass
    // between a ball and a slab; placed boxes take it there.
    let start: Vec<[f64; 3]> = (0..8)
        .map(|k| [2.0 * (k & 1) as f64, 2.0 * (k >> 1 & 1) as f64, 2.0 * (k >> 2) as f64])
        .collect();
    let goal = GoalSpec::Transform {
        matrix: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [30.0, 0.0, 0.0],
    };
    let obstacles = vec![
        Obstacle::sphere([15.0, 1.0, 5.0], 3.0).expect("a ball above"),
        Obstacle::cuboid([12.0, -10.0, -10.0], [18.0, 10.0, 0.0]).expect("a slab below"),
    ];
    let thin = |x: f64| PlacedBox {
        center: [x, 1.0, 1.0],
        sides: [2.0, 4.0, 0.5],
        rotation: matrix::identity(),
    };
    let options = ContinuumOptions {
        radius: 0.1,
        ..Default::default()
    };
    let source = BoxSource::Placed(vec![thin(8.0), thin(22.0)]);
    let (plan, report) = plan_among(&start, &goal, law(), &options, &obstacles, 0.05, &source).expect("a chain");
    assert_eq!(report.poses.len(), 4, "start, two boxes, goal");
    let report = verified_in_space(&plan, &start, &obstacles);
    assert!(report.passed(), "verified in 3-D: {report:?}");
    // The direct way hits the ball: the roadmap samples 3-D poses (centre, orientation,
    // shape at constant volume) and finds a way, verified like every plan.
    let source = BoxSource::Roadmap(RoadmapOptions::default());
    let (plan, report) = plan_among(&start, &goal, law(), &options, &obstacles, 0.05, &source).expect("a chain in space");
    assert_eq!(report.source, "roadmap", "the direct way is blocked");
    for pose in &report.poses {
        assert!((pose.measure - 8.0).abs() < 1e-9, "constant volume: {pose:?}");
    }
    let verified = verified_in_space(&plan, &start, &obstacles);
    assert!(verified.passed(), "verified in 3-D: {verified:?}");
    let again = plan_among(&start, &goal, law(), &options, &obstacles, 0.05, &source).expect("the same");
    assert_eq!(again.0.map.spec(), plan.map.spec(), "the same seed, the same plan");
}

#[test]
fn a_block_of_drones_squeezes_through_a_low_gap() {
    // A 2 × 2 × 2 block flies 30 along x through a gap 2 high between a slab and a
    // ceiling that span far in y and up: its box (2.3 with the drones) must flatten.
    let start: Vec<[f64; 3]> = (0..8)
        .map(|k| [2.0 * (k & 1) as f64, 2.0 * (k >> 1 & 1) as f64, 0.2 + 2.0 * (k >> 2) as f64])
        .collect();
    let goal = GoalSpec::Transform {
        matrix: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [30.0, 0.0, 0.0],
    };
    let obstacles = vec![
        Obstacle::cuboid([12.0, -100.0, -100.0], [18.0, 100.0, 0.0]).expect("a slab"),
        Obstacle::cuboid([12.0, -100.0, 2.0], [18.0, 100.0, 100.0]).expect("a ceiling"),
    ];
    let options = ContinuumOptions {
        radius: 0.1,
        ..Default::default()
    };
    let source = BoxSource::Roadmap(RoadmapOptions::default());
    let (plan, report) = plan_among(&start, &goal, law(), &options, &obstacles, 0.05, &source).expect("a chain in space");
    assert_eq!(report.source, "roadmap", "the direct way is blocked");
    let flattest = report
        .poses
        .iter()
        .map(|p| p.sides.iter().copied().fold(f64::INFINITY, f64::min))
        .fold(f64::INFINITY, f64::min);
    assert!(flattest < 2.0 - 0.3, "the box flattens to pass: {report:?}");
    let verified = verified_in_space(&plan, &start, &obstacles);
    assert!(verified.passed(), "verified in 3-D: {verified:?}");
}

/// The verifier's report on a 3-D plan of the tests above: drones of radius 0.1 keeping
/// 0.05 from the obstacles, ending 30 along x.
fn verified_in_space(plan: &formshift::ContinuumPlan<3>, start: &[[f64; 3]], obstacles: &[Obstacle]) -> formshift::Report {
    verify(
        &Trajectories::Affine {
            map: plan.map.clone(),
            start: start.to_vec(),
            law: plan.law.clone(),
        },
        &VerifyOptions {
            radius: 0.1,
            obstacles: obstacles.to_vec(),
            clearance: 0.05,
            goal: Some(start.iter().map(|x| [x[0] + 30.0, x[1], x[2]]).collect()),
            ..Default::default()
        },
    )
}
