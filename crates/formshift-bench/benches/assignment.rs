//! The optimal assignment at show sizes against the dense solver in the same run:
//! `formshift::assignment::optimal` (nearest-goal candidates, shortest augmenting
//! paths, every pair checked against the duals) and `lsap` (scipy's dense algorithm,
//! the n² cost matrix), random → grid in the plane (seed 7) and cube → sphere in space;
//! the same optimum is asserted. Then the whole straight-line plan (assignment,
//! lines, exact closest approach, the verifier) at n = 10⁴. Medians of three runs
//! (the dense solver once).
//! Run by hand: `cargo bench -p formshift-bench --bench assignment`.

use formshift::path::Point;
use formshift::pipeline::run;
use formshift::scenario::{AnyScenario, Format};
use formshift_bench::{cube_to_sphere, random_to_grid, scenario_text};
use std::time::Instant;

fn squared<const D: usize>(a: &Point<D>, b: &Point<D>) -> f64 {
    (0..D).map(|c| (a[c] - b[c]).powi(2)).sum()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn compare<const D: usize>(label: &str, start: &[Point<D>], goal: &[Point<D>], dense: bool) {
    let mut times = Vec::new();
    let mut ours = (Vec::new(), Default::default());
    for _ in 0..3 {
        let t = Instant::now();
        ours = formshift::assignment::optimal(start, goal);
        times.push(t.elapsed().as_secs_f64());
    }
    let cost: f64 = start.iter().zip(&ours.0).map(|(s, &g)| squared(s, &goal[g])).sum();
    let mut line = format!("{label}: sparse {:.3} s ({:?}), Σ = {cost:.6}", median(times), ours.1);
    if dense {
        let n = start.len();
        let t = Instant::now();
        let matrix: Vec<f64> = start.iter().flat_map(|a| goal.iter().map(move |b| squared(a, b))).collect();
        let (rows, cols) = lsap::solve(n, n, &matrix, false).expect("solves");
        let elapsed = t.elapsed().as_secs_f64();
        let dense_cost: f64 = rows.iter().zip(&cols).map(|(&r, &c)| matrix[r * n + c]).sum();
        assert!((dense_cost - cost).abs() <= 1e-9 * cost, "the same optimum: {dense_cost} vs {cost}");
        line.push_str(&format!("; dense lsap {elapsed:.3} s (the same optimum)"));
    }
    println!("{line}");
}

fn main() {
    for n in [1000, 5000, 10_000] {
        let (start, goal) = random_to_grid(n, 7);
        compare(&format!("plane, random → grid, n = {n}"), &start, &goal, true);
    }
    for n in [1000, 5000] {
        let (start, goal) = cube_to_sphere(n);
        compare(&format!("space, cube → sphere, n = {n}"), &start, &goal, n <= 5000);
    }
    let (start, goal) = random_to_grid(10_000, 7);
    let text = scenario_text(&start, &goal, 0.0, None);
    let scenario = AnyScenario::parse(&text, Format::Toml, "bench.toml").expect("a scenario");
    let t = Instant::now();
    let outcome = run(&scenario, &|_| {}).expect("a plan");
    println!(
        "lines plan, random → grid, n = 10000: {:.2} s in all (assignment, lines, closest approach, verifier); certified {}",
        t.elapsed().as_secs_f64(),
        outcome.report().passed()
    );
}
