//! Writes a benchmark scenario as TOML on stdout, for timing the whole process:
//! `cargo run --release -p formshift-bench --bin make-scenario -- grid-to-circle 1000 > gc1000.toml`
//! Cases: `grid-to-circle N`, `random-to-grid N` (seed 7, as in the report bench).

use formshift_bench::{grid_to_circle, random_to_grid};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: make-scenario <grid-to-circle|random-to-grid> <n>";
    let (Some(case), Some(n)) = (args.first(), args.get(1).and_then(|n| n.parse::<usize>().ok())) else {
        eprintln!("{usage}");
        std::process::exit(2);
    };
    let (start, goal) = match case.as_str() {
        "grid-to-circle" => grid_to_circle(n),
        "random-to-grid" => random_to_grid(n, 7),
        _ => {
            eprintln!("{usage}");
            std::process::exit(2);
        }
    };
    let list = |points: &[[f64; 2]]| {
        points
            .iter()
            .map(|p| format!("[{:?}, {:?}]", p[0], p[1]))
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!("name = \"{case} {n}\"\nmethod = \"homotopy\"\nduration = 60.0\n");
    println!("[agents]\nstart = [{}]\ngoal = [{}]\n", list(&start), list(&goal));
    println!("[homotopy]\ngamma = \"auto\"");
}
