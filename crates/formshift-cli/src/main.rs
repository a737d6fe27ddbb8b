//! The formshift command-line program.
//!
//! Exit codes: 0 planned (or verified) and certified, 1 no collision-free plan (or a
//! check failed), 2 bad input, 141 stdout closed by its reader. No output file is
//! written unless the run succeeds.

/// `println!` that ends the program quietly when stdout is closed (`formshift plan … |
/// head`) instead of panicking, with the status a shell gives a process ended by
/// SIGPIPE (128 + 13). Defined before the modules, so it is theirs too.
macro_rules! println {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if writeln!(std::io::stdout(), $($arg)*).is_err() {
            std::process::exit(141);
        }
    }};
}

mod agent;
mod compare;
mod export;
mod input;
mod output;
mod plan;
mod progress;
mod render;
mod summary;
mod track;
mod verify;
mod view;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "formshift", version, about = "Collision-free formation change for groups of mobile agents")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Plan a formation change from a scenario file (TOML or JSON) and verify it.
    Plan(plan::PlanArgs),
    /// Compute one agent's trajectory from the shared plan and its own start alone.
    Agent(agent::AgentArgs),
    /// Simulate unicycle robots following a plan with Kanayama's tracking law.
    Track(track::TrackArgs),
    /// Verify a plan file or a trajectory CSV from any tool.
    Verify(verify::VerifyArgs),
    /// Run every method on one scenario and print their figures side by side.
    Compare(compare::CompareArgs),
    /// Make a plan flyable (Crazyswarm CSV, cflib JSON, Skybrush .skyc), certified as the drone flies it.
    Export(export::ExportArgs),
    /// Watch a plan or a trajectory CSV: one self-contained HTML player with charts of the certified figures.
    View(view::ViewArgs),
}

/// An error with its exit code.
pub(crate) struct Failure {
    pub(crate) code: u8,
    pub(crate) message: String,
}

pub(crate) fn bad_input(message: impl Into<String>) -> Failure {
    Failure {
        code: 2,
        message: message.into(),
    }
}

pub(crate) fn infeasible(message: impl Into<String>) -> Failure {
    Failure {
        code: 1,
        message: message.into(),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Plan(args) => plan::run(args),
        Command::Agent(args) => agent::run(args),
        Command::Track(args) => track::run(args),
        Command::Verify(args) => verify::run(args),
        Command::Compare(args) => compare::run(args),
        Command::Export(args) => export::run(args),
        Command::View(args) => view::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("formshift: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
