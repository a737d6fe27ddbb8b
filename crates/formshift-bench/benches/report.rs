//! The quality figures beside the straight-line plan, computed in the same run: one
//! `formshift::compare` per case (fixed seeds), then a soak of random finite-size
//! scenarios counting the plans of each method, then the kernel's sweep time.
//! Run by hand: `cargo bench -p formshift-bench --bench report [-- 10 100 1000] [3d]`
//! (n = 1000 takes about half a minute per case; `3d` runs the cases in space alone:
//! cube grid → sphere and random → random).

use formshift::compare::{compare, Comparison, Figures};
use formshift::scenario::{AnyScenario, Format};
use formshift_bench::{cube_to_sphere, grid_to_circle, random_to_grid, scenario_text, spaced_points, spaced_points_3d, sweep_bench};
use std::time::Instant;

/// A named case: its size, start formation and goal set.
type Case = (String, usize, Vec<[f64; 2]>, Vec<[f64; 2]>);

/// Speed and acceleration limits of every case.
const LIMITS: (f64, f64) = (2.0, 1.0);

fn table<const D: usize>(start: &[[f64; D]], goal: &[[f64; D]], radius: f64, limits: Option<(f64, f64)>) -> Comparison {
    let text = scenario_text(start, goal, radius, limits);
    let scenario = AnyScenario::parse(&text, Format::Toml, "bench.toml").expect("a valid scenario");
    compare(&scenario)
}

fn row<'a>(t: &'a Comparison, method: &str) -> Option<&'a Figures> {
    t.rows.iter().find(|r| r.method == method).and_then(|r| r.figures.as_ref())
}

/// One case's rows: every method beside the straight-line plan.
fn print_rows(name: &str, n: usize, t: &Comparison) {
    let lines = row(t, "lines").cloned();
    for method in ["lines", "homotopy γ", "homotopy waypoints", "homotopy potential", "homotopy auto"] {
        let Some(f) = row(t, method) else {
            let reason = t
                .rows
                .iter()
                .find(|r| r.method == method)
                .and_then(|r| r.refused.clone())
                .unwrap_or_default();
            println!("| {name} | {n} | {method} | refused: {reason} | | | | |");
            continue;
        };
        let rel = |x: f64, base: Option<f64>| match base {
            Some(b) if method != "lines" => format!("{x:.4} ({:.2}×)", x / b),
            _ => format!("{x:.4}"),
        };
        println!(
            "| {name} | {n} | {method} | {:.3} s | {:.3} | {} | {} | {} |",
            f.planning_seconds,
            f.separation_ratio(),
            f.fastest_duration
                .map_or("n/a".into(), |d| rel(d, lines.as_ref().and_then(|l| l.fastest_duration))),
            rel(f.total_length, lines.as_ref().map(|l| l.total_length)),
            rel(f.peak_accel, lines.as_ref().map(|l| l.peak_accel)),
        );
    }
}

fn main() {
    let sizes: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    // `3d`: the cases in space alone.
    let space_only = std::env::args().any(|a| a == "3d");
    let sizes = if sizes.is_empty() { vec![10, 100, 1000] } else { sizes };
    println!(
        "Limits: speed {}, acceleration {}; peaks at the straight-line plan's fastest duration on the smooth law.",
        LIMITS.0, LIMITS.1
    );
    println!();
    println!("| case | n | method | plan | separation / endpoints | fastest under limits | total length | peak accel at common duration |");
    println!("|---|---|---|---|---|---|---|---|");
    let mut cases: Vec<Case> = Vec::new();
    for &n in &sizes {
        let (s, g) = grid_to_circle(n);
        cases.push(("grid → circle".into(), n, s, g));
        let (s, g) = random_to_grid(n, 7);
        cases.push(("random → grid".into(), n, s, g));
        let side = (n as f64).sqrt().ceil();
        let (s, g) = (spaced_points(n, 1.6 * side, 0.8, 11), spaced_points(n, 1.6 * side, 0.8, 12));
        if s.len() == n && g.len() == n {
            cases.push(("random → random".into(), n, s, g));
        }
    }
    for (name, n, start, goal) in cases.iter().filter(|_| !space_only) {
        print_rows(name, *n, &table(start, goal, 0.0, Some(LIMITS)));
    }
    // In space: the homotopy method through its map onto the plane.
    for &n in &sizes {
        let (s, g) = cube_to_sphere(n);
        print_rows("3-D cube grid → sphere", n, &table(&s, &g, 0.0, Some(LIMITS)));
        let span = 1.6 * (n as f64).cbrt().ceil();
        let (s, g) = (spaced_points_3d(n, span, 0.8, 21), spaced_points_3d(n, span, 0.8, 22));
        if s.len() == n && g.len() == n {
            print_rows("3-D random → random", n, &table(&s, &g, 0.0, Some(LIMITS)));
        }
    }

    if space_only {
        return;
    }
    // The soak: random spaced formations, radius 0.05–0.45 of the closer endpoint spacing.
    let cases = 200;
    let started = Instant::now();
    let (mut lines_ok, mut homotopy_ok, mut both, mut homotopy_only) = (0, 0, 0, 0);
    for k in 0..cases {
        let n = 5 + (k * 7) % 36;
        let side = (n as f64).sqrt().ceil();
        let start = spaced_points(n, 1.6 * side, 1.0, 1000 + k as u64);
        let goal = spaced_points(n, 1.6 * side, 1.0, 5000 + k as u64);
        if start.len() < n || goal.len() < n {
            continue;
        }
        let fraction = 0.05 + 0.4 * (k as f64 / (cases - 1) as f64);
        let t = table(&start, &goal, fraction, None);
        let safe = |m: &str| row(&t, m).is_some_and(|f| f.safe_for_radius);
        let (l, h) = (
            safe("lines"),
            safe("homotopy γ") || safe("homotopy waypoints") || safe("homotopy potential"),
        );
        lines_ok += l as usize;
        homotopy_ok += h as usize;
        both += (l && h) as usize;
        homotopy_only += (h && !l) as usize;
    }
    println!();
    println!(
        "Soak: {cases} random spaced scenarios (n = 5–40, spacing ≥ 1, radius 0.05–0.45): straight lines plan {lines_ok}, homotopy {homotopy_ok}; homotopy plans {both} of the straight-line plan's {lines_ok} ({:.0}%) and {homotopy_only} it refuses ({:.1} s).",
        100.0 * both as f64 / lines_ok.max(1) as f64,
        started.elapsed().as_secs_f64()
    );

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
