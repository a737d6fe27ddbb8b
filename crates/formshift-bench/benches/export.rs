//! Criterion benchmark: a plan of n = 1000 agents made flyable and certified as flown
//! (the plan verified for its margin, the fit, float32 rounding, the verifier on the
//! flown curves), as `formshift export` does it without the file writing. Plans:
//! grid → circle by the default homotopy choice, and by straight lines under limits;
//! for the Crazyflie (degree 7, float32) and for a Skybrush show (cubic).
//! Run by hand: `cargo bench -p formshift-bench --bench export`.

use criterion::{criterion_group, criterion_main, Criterion};
use formshift::pipeline::{run, Outcome};
use formshift::plan::AnyPlan;
use formshift::scenario::{AnyScenario, Format};
use formshift::verify::{verify, VerifyOptions};
use formshift_bench::{grid_to_circle, scenario_text};
use formshift_flight::{fly, FlightOptions, Target};
use std::hint::black_box;

/// The plan file of a scenario's text, read back as every export reads it.
fn planned(text: &str) -> AnyPlan {
    let scenario = AnyScenario::parse(text, Format::Toml, "bench.toml").expect("a scenario");
    let outcome: Outcome = run(&scenario, &|_| {}).expect("a plan");
    AnyPlan::from_json(&outcome.plan_json()).expect("reads")
}

/// Verify the plan, then fly it: the work of `formshift export`.
fn export(plan: &AnyPlan, target: Target) -> usize {
    let motion = plan.motion::<2>(None).expect("a 2-D plan");
    let check = VerifyOptions {
        radius: plan.radius(),
        goal: plan.goal_set::<2>(),
        ..Default::default()
    };
    let report = verify(&motion.clone().into_trajectories(), &check);
    let options = FlightOptions {
        target,
        limits: plan.timing().map(|t| (t.max_speed, t.max_accel)),
        ..Default::default()
    };
    let flight = fly(&motion, &check, &report, &options).expect("flyable");
    assert!(flight.report.passed(), "certified as flown");
    flight.pieces
}

fn export_1000(c: &mut Criterion) {
    let mut group = c.benchmark_group("export_1000");
    group.sample_size(10);
    let (start, goal) = grid_to_circle(1000);
    let homotopy = planned(&scenario_text(&start, &goal, 0.0, None).replace("method = \"lines\"", "method = \"homotopy\""));
    group.bench_function("homotopy_grid_to_circle", |b| {
        b.iter(|| black_box(export(&homotopy, Target::Crazyflie)))
    });
    group.bench_function("homotopy_grid_to_circle_skyc", |b| {
        b.iter(|| black_box(export(&homotopy, Target::Skybrush)))
    });
    let lines = planned(&scenario_text(&start, &goal, 0.0, Some((2.0, 1.0))));
    group.bench_function("lines_under_limits", |b| b.iter(|| black_box(export(&lines, Target::Crazyflie))));
    group.bench_function("lines_under_limits_skyc", |b| {
        b.iter(|| black_box(export(&lines, Target::Skybrush)))
    });
    group.finish();
}

criterion_group!(benches, export_1000);
criterion_main!(benches);
