//! One timed run per case, with the separation ratio beside the time (n = 1000
//! takes minutes, too long for criterion's repetitions).
//! Run by hand: `cargo bench -p formshift-bench --bench report [-- 10 100 1000]`.

use formshift::homotopy::{plan, HomotopyOptions};
use formshift::timing::{LawShape, TimeLaw};
use formshift::verify::{verify, Trajectories, VerifyOptions};
use formshift_bench::{grid_to_circle, random_to_grid, sweep_bench};
use std::time::Instant;

fn main() {
    let sizes: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let sizes = if sizes.is_empty() { vec![10, 100, 1000] } else { sizes };
    println!("| case | n | plan (auto γ) | verify | knots | sweeps | min separation along / at endpoints |");
    println!("|---|---|---|---|---|---|---|");
    for &n in &sizes {
        for (name, (start, goal)) in [("grid → circle", grid_to_circle(n)), ("random → grid", random_to_grid(n, 7))] {
            let t0 = Instant::now();
            let planned = match plan(&start, &goal, &HomotopyOptions::default()) {
                Ok(p) => p,
                Err(e) => {
                    println!("| {name} | {n} | failed: {e} | | | | |");
                    continue;
                }
            };
            let planning = t0.elapsed().as_secs_f64();
            let t1 = Instant::now();
            let report = verify(
                &Trajectories::Planned {
                    path: planned.path.clone(),
                    law: TimeLaw::new(LawShape::Smooth, 10.0),
                },
                &VerifyOptions {
                    goal: Some(goal.clone()),
                    ..Default::default()
                },
            );
            let verifying = t1.elapsed().as_secs_f64();
            println!(
                "| {name} | {n} | {:.3} s | {:.3} s | {} | {} | {:.4} |",
                planning,
                verifying,
                planned.path.knots().len(),
                planned.stats.sweeps,
                report.separation_ratio().unwrap_or(f64::NAN)
            );
        }
    }
    for n in [100usize, 1000] {
        let mut bench = sweep_bench(n, 42);
        let reps = 200_000 / n;
        let t0 = Instant::now();
        let mut checksum = 0.0;
        for _ in 0..reps {
            checksum += bench.run();
        }
        let per = t0.elapsed().as_secs_f64() / reps as f64;
        println!(
            "sweep n = {n}: {:.3} ms per sweep, {:.2} ns per root pair (checksum {checksum:.3})",
            per * 1e3,
            per * 1e9 / (n * n) as f64
        );
    }
}
