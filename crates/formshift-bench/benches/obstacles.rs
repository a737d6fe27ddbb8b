//! Planning through obstacle fields (fixed seeds): 10, 100 and 1000 obstacle vertices,
//! the whole pipeline (plan, route, time law, verification with certified clearance).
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

criterion_group!(benches, obstacle_fields);
criterion_main!(benches);
