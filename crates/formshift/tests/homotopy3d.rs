//! The homotopy method in 3-D against the independent verifier: random formations in
//! space, the bound the plane implies, and every agent rebuilding its own path.

use formshift::homotopy::spatial::{choose_projection, plan_spatial, ProjectionChoice};
use formshift::homotopy::{HomotopyOptions, PathFamily};
use formshift::pipeline::{run, Outcome};
use formshift::plan::{AgentSpec, AnyPlan};
use formshift::scenario::{AnyScenario, Format};
use formshift::timing::{LawShape, TimeLaw};
use formshift::verify::{verify, Trajectories, VerifyOptions};
use proptest::prelude::*;

/// `n` points in a cube of side `span`, at least `spacing` apart (from a fixed seed).
fn spaced(n: usize, span: f64, spacing: f64, seed: u64) -> Vec<[f64; 3]> {
    let mut state = seed | 1;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut kept: Vec<[f64; 3]> = Vec::new();
    for _ in 0..100_000 {
        if kept.len() == n {
            break;
        }
        let p = [span * next(), span * next(), span * next()];
        if kept
            .iter()
            .all(|q| (0..3).map(|c| (p[c] - q[c]).powi(2)).sum::<f64>() >= spacing * spacing)
        {
            kept.push(p);
        }
    }
    kept
}

fn list(p: &[[f64; 3]]) -> String {
    p.iter()
        .map(|x| format!("[{:?}, {:?}, {:?}]", x[0], x[1], x[2]))
        .collect::<Vec<_>>()
        .join(", ")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// Every family's plan of random formations in space: the verifier certifies it in
    /// space, its separation is at least the bound the plane implies, every agent ends at
    /// a distinct goal point, and the agents' own paths are the group's.
    #[test]
    fn random_formations_in_space_are_verified_in_space(n in 2usize..24, seed in 0u64..1000, family in 0usize..3) {
        let start = spaced(n, 6.0, 0.7, 2 * seed + 1);
        let goal: Vec<[f64; 3]> = spaced(n, 6.0, 0.7, 2 * seed + 2).into_iter().map(|p| [p[0] + 4.0, p[1], p[2] - 2.0]).collect();
        prop_assume!(start.len() == n && goal.len() == n);
        let path = ["gamma", "waypoints", "auto"][family];
        let text = format!(
            "method = \"homotopy\"\nduration = 10.0\n[homotopy]\npath = \"{path}\"\n[agents]\nstart = [{}]\ngoal = [{}]\n",
            list(&start),
            list(&goal)
        );
        let scenario = AnyScenario::parse(&text, Format::Toml, "random.toml").expect("valid");
        let outcome = run(&scenario, &|_| {}).expect("plans");
        let Outcome::HomotopySpatial(h) = &outcome else { panic!("a 3-D homotopy outcome") };
        prop_assert!(outcome.passed(), "{:?}", h.report);
        let space = h.report.separation.as_ref().map_or(f64::INFINITY, |s| s.min);
        // Both are certified lower bounds, each within the verifier's accuracy of its minimum.
        let slack = 2.0 * formshift::verify::separation_accuracy(&start, &goal);
        prop_assert!(space >= h.planned.implied_separation - slack, "{space} below the bound {}", h.planned.implied_separation);
        prop_assert!(h.planned.implied_separation > 0.0);
        // Read back from its file, as any reader would, and every agent on board.
        let plan = AnyPlan::from_json(&outcome.plan_json()).expect("the file reads back");
        let group = plan.motion::<3>(None).expect("a motion in space");
        for k in [0, n / 2, n - 1] {
            let own = formshift::onboard::agent_motion::<3>(&plan, AgentSpec::Index(k)).expect("the agent's own path");
            prop_assert!(own.deviation.expect("measured") < 1e-9, "agent {k}: {:?}", own.deviation);
            let end = group.final_positions()[k];
            prop_assert!((0..3).all(|c| (own.end[c] - end[c]).abs() < 1e-9));
            prop_assert!(goal.contains(&own.end), "agent {k} ends at a goal point");
        }
    }
}

#[test]
fn three_hundred_drones_from_a_random_cloud_to_another_are_verified_in_space() {
    let start = spaced(300, 12.0, 0.8, 7);
    let goal: Vec<[f64; 3]> = spaced(300, 12.0, 0.8, 8).into_iter().map(|p| [p[0] + 20.0, p[1], p[2]]).collect();
    assert_eq!((start.len(), goal.len()), (300, 300));
    let options = HomotopyOptions {
        path: PathFamily::Waypoints { legs: None },
        ..Default::default()
    };
    let plan = plan_spatial(&start, &goal, ProjectionChoice::Auto, &options).expect("plans");
    let report = verify(
        &Trajectories::Planned {
            path: plan.path.clone(),
            law: TimeLaw::new(LawShape::Smooth, 30.0),
        },
        &VerifyOptions {
            goal: Some(goal.clone()),
            ..Default::default()
        },
    );
    assert!(report.passed(), "{report:?}");
    let space = report.separation.as_ref().expect("pairs").min;
    assert!(space >= plan.implied_separation - 2.0 * formshift::verify::separation_accuracy(&start, &goal));
}

#[test]
fn a_small_group_s_waypoints_follow_the_straight_lines_in_space() {
    // A 3 × 3 × 3 block onto a sphere: the chain through the lines' images keeps the
    // straight-line plan's separation (its exact closest approach) and length.
    let start: Vec<[f64; 3]> = (0..27).map(|k| [(k / 9) as f64, ((k / 3) % 3) as f64, (k % 3) as f64]).collect();
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let goal: Vec<[f64; 3]> = (0..27)
        .map(|i| {
            let z = 1.0 - (i as f64 + 0.5) / 27.0 * 2.0;
            let r = (1.0 - z * z).sqrt();
            [
                3.0 * r * (golden * i as f64).cos() + 8.0,
                3.0 * r * (golden * i as f64).sin(),
                3.0 * z,
            ]
        })
        .collect();
    let options = HomotopyOptions {
        path: PathFamily::Waypoints { legs: None },
        ..Default::default()
    };
    let plan = plan_spatial(&start, &goal, ProjectionChoice::Auto, &options).expect("plans");
    let space = formshift::verify::path_separation(&plan.path).expect("pairs").min;
    let lines = formshift::lines::plan(&start, &goal, 0.0, formshift::lines::Assignment::Optimal).expect("lines");
    let exact = lines.closest.expect("pairs").distance;
    assert!(space >= 0.99 * exact, "waypoints {space} against the lines' {exact}");
    let length = plan.path.total_arc_length();
    assert!(
        (length - lines.length).abs() < 1e-3 * lines.length,
        "length {length} against {}",
        lines.length
    );
}

#[test]
fn the_chosen_map_keeps_random_points_apart_better_than_every_coordinate_plane() {
    for seed in 0..5u64 {
        let (start, goal) = (spaced(60, 8.0, 0.8, 100 + seed), spaced(60, 8.0, 0.8, 200 + seed));
        let chosen = choose_projection(&start, &goal);
        for drop in 0..3 {
            // The plane of the other two coordinates.
            let keep: Vec<usize> = (0..3).filter(|&c| c != drop).collect();
            let closest = [&start, &goal]
                .iter()
                .map(|set| {
                    let mapped: Vec<[f64; 2]> = set.iter().map(|p| [p[keep[0]], p[keep[1]]]).collect();
                    formshift::geometry::closest_pair(&mapped).map_or(f64::INFINITY, |c| c.2)
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                chosen.closest >= closest,
                "seed {seed}: {} below the plane without axis {drop}: {closest}",
                chosen.closest
            );
        }
    }
}
