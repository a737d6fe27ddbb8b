//! Planning through obstacle fields (fixed seeds): 10, 100 and 1000 obstacle vertices,
//! the whole pipeline (plan, route, time law, verification with certified clearance);
//! one polygon of 100 and 1000 vertices; a roadmap of 3000 and 30 000 samples.
//! Run by hand: `cargo bench -p formshift-bench --bench obstacles`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use formshift::pipeline::run;
use formshift::scenario::{AnyScenario, Format};
use formshift_bench::obstacle_field_scenario;
use std::hint::black_box;

fn obstacle_fields(c: &mut Criterion) {
    let mut group = c.benchmark_group("obstacle_field_9_agents");
    group.sample_size(10);
    for method in ["homotopy", "lines", "continuum"] {
        for (polygons, vertices) in [(2, 5), (10, 10), (50, 20)] {
            let text = obstacle_field_scenario(method, polygons, vertices, 7);
            let scenario = AnyScenario::parse(&text, Format::Toml, "field.toml").expect("a valid field");
            assert!(run(&scenario, &|_| {}).expect("plans").passed(), "verified");
            group.bench_function(BenchmarkId::new(method, polygons * vertices), |b| {
                b.iter(|| black_box(run(&scenario, &|_| {}).expect("plans")))
            });
        }
    }
    group.finish();
}

/// Four agents past one convex polygon of many vertices (a circle of radius 1 on the
/// way): distance queries skip all but a few runs of its edges.
fn one_polygon_of_many_vertices(c: &mut Criterion) {
    let mut group = c.benchmark_group("one_polygon_4_agents");
    group.sample_size(10);
    for method in ["homotopy", "lines"] {
        for vertices in [100usize, 1000] {
            let polygon: Vec<String> = (0..vertices)
                .map(|k| {
                    let (s, c) = (std::f64::consts::TAU * k as f64 / vertices as f64).sin_cos();
                    format!("[{}, {}]", 10.0 + c, s)
                })
                .collect();
            let text = format!(
                "method = \"{method}\"\nduration = 10.0\n[agents]\nstart = [[0,0],[2,0],[0,2],[2,2]]\ngoal = [[20,0],[22,0],[20,2],[22,2]]\n[[obstacles]]\npolygon = [{}]\n",
                polygon.join(", ")
            );
            let scenario = AnyScenario::parse(&text, Format::Toml, "polygon.toml").expect("a valid scenario");
            assert!(run(&scenario, &|_| {}).expect("plans").passed(), "verified");
            group.bench_function(BenchmarkId::new(method, vertices), |b| {
                b.iter(|| black_box(run(&scenario, &|_| {}).expect("plans")))
            });
        }
    }
    group.finish();
}

/// The continuum box chain through a slot (examples/obstacles-square-to-rectangle.toml)
/// with a roadmap of many samples: its neighbours found by a sweep, not by sorting.
fn roadmap_samples(c: &mut Criterion) {
    let example = include_str!("../../../examples/obstacles-square-to-rectangle.toml");
    let mut group = c.benchmark_group("roadmap_slot");
    group.sample_size(10);
    for samples in [3000usize, 30000] {
        let text = example.replace("samples = 300", &format!("samples = {samples}"));
        let scenario = AnyScenario::parse(&text, Format::Toml, "slot.toml").expect("a valid scenario");
        assert!(run(&scenario, &|_| {}).expect("plans").passed(), "verified");
        group.bench_function(BenchmarkId::from_parameter(samples), |b| {
            b.iter(|| black_box(run(&scenario, &|_| {}).expect("plans")))
        });
    }
    group.finish();
}

criterion_group!(benches, obstacle_fields, one_polygon_of_many_vertices, roadmap_samples);
criterion_main!(benches);
