//! Writes one of the benchmark's cases as a scenario (TOML, under the report's limits),
//! to run through `formshift plan` or `formshift compare` by hand:
//! `cargo run --release -p formshift-bench --example case -- grid-circle 1000 > case.toml`
//! (cases: grid-circle, random-grid, random-random, cube-sphere).

use formshift_bench::{cube_to_sphere, grid_to_circle, random_to_grid, scenario_text, spaced_points};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(case), Some(n)) = (args.first(), args.get(1).and_then(|n| n.parse::<usize>().ok())) else {
        eprintln!("usage: case grid-circle|random-grid|random-random|cube-sphere N");
        std::process::exit(2);
    };
    let limits = Some((2.0, 1.0));
    let text = match case.as_str() {
        "grid-circle" => {
            let (s, g) = grid_to_circle(n);
            scenario_text(&s, &g, 0.0, limits)
        }
        "random-grid" => {
            let (s, g) = random_to_grid(n, 7);
            scenario_text(&s, &g, 0.0, limits)
        }
        "random-random" => {
            let side = (n as f64).sqrt().ceil();
            let (s, g) = (spaced_points(n, 1.6 * side, 0.8, 11), spaced_points(n, 1.6 * side, 0.8, 12));
            scenario_text(&s, &g, 0.0, limits)
        }
        "cube-sphere" => {
            let (s, g) = cube_to_sphere(n);
            scenario_text(&s, &g, 0.0, limits)
        }
        other => {
            eprintln!("no case {other}");
            std::process::exit(2);
        }
    };
    print!("{text}");
}
