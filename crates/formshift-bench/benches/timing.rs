//! The time-optimal law (TOPP-RA over a grid in s) for a large group, fixed seed.
//! Run by hand: `cargo bench -p formshift-bench --bench timing`.

use criterion::{criterion_group, criterion_main, Criterion};
use formshift::timing::optimal::{grid_optimal_law, Limits};
use formshift_bench::random_hermite_path;
use std::hint::black_box;

fn optimal_law(c: &mut Criterion) {
    let path = random_hermite_path(1000, 12, 5);
    let limits = Limits {
        max_speed: 2.0,
        max_accel: 1.0,
    };
    let mut group = c.benchmark_group("time_optimal_law");
    group.sample_size(10);
    group.bench_function("1000 agents, 1000-point grid", |b| {
        b.iter(|| black_box(grid_optimal_law(&path, &limits, 1000).expect("feasible")))
    });
    group.finish();
}

criterion_group!(benches, optimal_law);
criterion_main!(benches);
