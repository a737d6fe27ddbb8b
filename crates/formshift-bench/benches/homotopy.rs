//! Criterion benchmarks: the joint tracker's O(n²) sweep, the per-root tracker's O(n)
//! pass, whole plans for small groups, and every path family beside the straight-line
//! planner (grid → circle, fixed points).
//! Run by hand: `cargo bench -p formshift-bench --bench homotopy`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use formshift::homotopy::{plan, HomotopyOptions, PathFamily, PotentialSettings};
use formshift::lines::{self, Assignment};
use formshift_bench::{grid_to_circle, random_to_grid, root_pass_bench, sweep_bench};
use std::hint::black_box;

fn sweep(c: &mut Criterion) {
    let mut group = c.benchmark_group("sweep");
    for n in [100usize, 1000, 4000] {
        let mut bench = sweep_bench(n, 42);
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| b.iter(|| black_box(bench.run())));
    }
    group.finish();
}

/// 64 per-root passes (one root's O(n) evaluation each) against n start and goal points.
fn root_pass(c: &mut Criterion) {
    let mut group = c.benchmark_group("root_pass_x64");
    for n in [100usize, 1000, 4000] {
        let bench = root_pass_bench(n, 42);
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| b.iter(|| black_box(bench.run())));
    }
    group.finish();
}

fn plans(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan_auto");
    group.sample_size(10);
    for n in [10usize, 100] {
        let (start, goal) = grid_to_circle(n);
        group.bench_with_input(BenchmarkId::new("grid_to_circle", n), &n, |b, _| {
            b.iter(|| black_box(plan(&start, &goal, &HomotopyOptions::default()).expect("plans")))
        });
        let (start, goal) = random_to_grid(n, 7);
        group.bench_with_input(BenchmarkId::new("random_to_grid", n), &n, |b, _| {
            b.iter(|| black_box(plan(&start, &goal, &HomotopyOptions::default()).expect("plans")))
        });
    }
    group.finish();
}

/// Planning time of each family on grid → circle: straight lines (up to n = 1000),
/// waypoints (up to 100) and the potential path (n = 9, within its 16-agent limit).
fn families(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan_family");
    group.sample_size(10);
    for n in [10usize, 100, 1000] {
        let (start, goal) = grid_to_circle(n);
        group.bench_with_input(BenchmarkId::new("lines", n), &n, |b, _| {
            b.iter(|| black_box(lines::plan(&start, &goal, 0.0, Assignment::Optimal).expect("plans")))
        });
        // n = 1000 (100 legs) is the planning-time goal's case: under 5 s.
        let options = HomotopyOptions {
            path: PathFamily::Waypoints { legs: None },
            ..Default::default()
        };
        group.bench_with_input(BenchmarkId::new("waypoints", n), &n, |b, _| {
            b.iter(|| black_box(plan(&start, &goal, &options).expect("plans")))
        });
    }
    let (start, goal) = grid_to_circle(9);
    let options = HomotopyOptions {
        path: PathFamily::Potential(PotentialSettings::default()),
        ..Default::default()
    };
    group.bench_function(BenchmarkId::new("potential", 9), |b| {
        b.iter(|| black_box(plan(&start, &goal, &options).expect("plans")))
    });
    group.finish();
}

criterion_group!(benches, sweep, root_pass, plans, families);
criterion_main!(benches);
