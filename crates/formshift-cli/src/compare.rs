//! `formshift compare`: every method on one scenario, one row each, measured in the
//! same run by the same verifier.

use crate::input::load_scenario;
use crate::progress;
use crate::summary::count;
use crate::{infeasible, Failure};
use formshift::compare::{compare, Comparison};
use std::path::PathBuf;

/// The arguments of `formshift compare`.
#[derive(clap::Args)]
pub(crate) struct CompareArgs {
    /// Scenario file (any method: its formations, radius, duration and limits are used).
    pub scenario: PathBuf,
    /// Print the table as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `formshift compare`: exit 0 when some method plans safely for the radius, 1
/// when none does.
pub(crate) fn run(a: CompareArgs) -> Result<(), Failure> {
    let scenario = load_scenario(&a.scenario)?;
    let spinner = progress::Spinner::start("comparing the methods".to_string());
    let table = compare(&scenario);
    spinner.finish();
    if a.json {
        println!("{}", serde_json::to_string_pretty(&table).expect("serialisable"));
    } else {
        print_table(&a.scenario.display().to_string(), &table);
    }
    let safe = table.rows.iter().any(|r| r.figures.as_ref().is_some_and(|f| f.safe_for_radius));
    if safe {
        Ok(())
    } else {
        Err(infeasible(format!(
            "{}: no method keeps the agents more than 2R = {} apart",
            a.scenario.display(),
            2.0 * table.radius
        )))
    }
}

fn print_table(name: &str, t: &Comparison) {
    let limits = match (t.max_speed, t.max_accel) {
        (None, None) => "no limits".to_string(),
        (v, a) => format!(
            "limits: speed {}, acceleration {}",
            v.map_or("none".into(), |v| format!("{v}")),
            a.map_or("none".into(), |a| format!("{a}"))
        ),
    };
    println!(
        "formshift compare: {name} ({}, {}-D, radius {}; peaks at a common duration of {:.4} s on the smooth law; {limits})",
        count(t.agents, "agent"),
        t.dimension,
        t.radius,
        t.duration
    );
    println!(
        "  {:<18} {:>12} {:>9} {:>5} {:>12} {:>10} {:>11} {:>11} {:>10} {:>9} {:>10}",
        "method", "separation", "sep/ends", "safe", "total len", "longest", "peak speed", "peak accel", "fastest", "plan (s)", "plan size"
    );
    for row in &t.rows {
        match (&row.figures, &row.refused) {
            (Some(f), _) => println!(
                "  {:<18} {:>12.6} {:>9.4} {:>5} {:>12.4} {:>10.4} {:>11.4} {:>11.4} {:>10} {:>9.3} {:>10}",
                row.method,
                f.certified_separation,
                f.separation_ratio(),
                if f.safe_for_radius { "yes" } else { "no" },
                f.total_length,
                f.longest_length,
                f.peak_speed,
                f.peak_accel,
                f.fastest_duration.map_or("n/a".into(), |d| format!("{d:.4} s")),
                f.planning_seconds,
                bytes(f.plan_bytes)
            ),
            (None, reason) => println!("  {:<18} refused: {}", row.method, reason.as_deref().unwrap_or("no plan")),
        }
    }
    for row in &t.rows {
        println!("  {}: {}", row.method, row.variant);
    }
    println!("  separation: certified lower bound on the distance between two agents' centres; sep/ends: over the closer of the start and goal formations' closest pairs; safe: separation > 2R");
}

fn bytes(n: usize) -> String {
    if n < 10_000 {
        format!("{n} B")
    } else if n < 10_000_000 {
        format!("{:.0} kB", n as f64 / 1e3)
    } else {
        format!("{:.0} MB", n as f64 / 1e6)
    }
}
