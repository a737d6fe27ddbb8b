//! Continuum planner benchmarks (fixed seeds): evaluating every agent's position from
//! the map, and planning with certification, near-linear in n.
//! Run by hand: `cargo bench -p formshift-bench --bench continuum`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use formshift::continuum::{goal_map, plan, polar_map, AffineMap, ContinuumOptions};
use formshift::timing::{LawShape, TimeLaw};
use formshift_bench::{block_goal, random_block};
use std::hint::black_box;

/// 10⁶ agents × 100 time samples, on one thread and on all.
fn evaluate(c: &mut Criterion) {
    let n = 1_000_000;
    let start = random_block(n, 100.0, 11);
    let (q, b, _) = goal_map(&start, &block_goal(), 1e-9).expect("goal");
    let map = AffineMap::Polar(polar_map(&start, &q, &b).expect("det > 0"));
    let mut out = vec![[0.0; 3]; n];
    let mut group = c.benchmark_group("evaluate_1e6_agents_x_100_samples");
    group.sample_size(10);
    group.throughput(Throughput::Elements((n * 100) as u64));
    for threads in [1usize, 0] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        let label = if threads == 1 {
            "1 thread".to_string()
        } else {
            format!("{} threads", pool.current_num_threads())
        };
        group.bench_function(BenchmarkId::from_parameter(label), |bench| {
            bench.iter(|| {
                pool.install(|| {
                    for k in 0..100 {
                        map.positions_into(k as f64 / 99.0, &start, &mut out);
                        black_box(&out);
                    }
                })
            })
        });
    }
    // Streamed: blocks of 4096 agents stay in cache over all 100 samples; the
    // consumer reduces each block (a bounding box), as a monitor or exporter would.
    let s_values: Vec<f64> = (0..100).map(|k| k as f64 / 99.0).collect();
    for threads in [1usize, 0] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        let label = if threads == 1 {
            "streamed, 1 thread".to_string()
        } else {
            format!("streamed, {} threads", pool.current_num_threads())
        };
        group.bench_function(BenchmarkId::from_parameter(label), |bench| {
            bench.iter(|| {
                pool.install(|| {
                    map.stream_positions(&s_values, &start, 4096, |sample, first, block| {
                        let top = block.iter().fold(f64::NEG_INFINITY, |m, p| m.max(p[2]));
                        black_box((sample, first, top));
                    })
                })
            })
        });
    }
    group.finish();
}

fn planning(c: &mut Criterion) {
    let mut group = c.benchmark_group("continuum_plan_certified");
    group.sample_size(10);
    for n in [10_000usize, 100_000] {
        let start = random_block(n, 100.0, 11);
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |bench, _| {
            bench.iter(|| {
                black_box(
                    plan(
                        &start,
                        &block_goal(),
                        TimeLaw::new(LawShape::Smooth, 60.0),
                        &ContinuumOptions::default(),
                    )
                    .expect("plans"),
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, evaluate, planning);
criterion_main!(benches);
