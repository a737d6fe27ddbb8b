//! Reading the inputs: scenarios and plan files, with their file named in every error.

use crate::{bad_input, Failure};
use formshift::path::Point;
use formshift::plan::AnyPlan;
use formshift::scenario::{AnyScenario, Format};
use std::path::Path;

pub(crate) fn read(path: &Path) -> Result<String, Failure> {
    std::fs::read_to_string(path).map_err(|e| bad_input(format!("{}: cannot read: {e}", path.display())))
}

pub(crate) fn load_scenario(path: &Path) -> Result<AnyScenario, Failure> {
    let text = read(path)?;
    let name = path.display().to_string();
    AnyScenario::parse(&text, Format::of_path(&name), &name).map_err(|e| bad_input(e.to_string()))
}

pub(crate) fn load_plan(path: &Path) -> Result<AnyPlan, Failure> {
    let text = read(path)?;
    AnyPlan::from_json(&text).map_err(|e| bad_input(format!("{}: {e}", path.display())))
}

/// The start formation of a scenario in `D` dimensions (for plans that hold none).
pub(crate) fn scenario_start<const D: usize>(path: &Path) -> Result<Vec<Point<D>>, Failure> {
    load_scenario(path)?.start_formation::<D>().ok_or_else(|| {
        bad_input(format!(
            "{}: agents.start: the formation is not {D}-D like the plan",
            path.display()
        ))
    })
}
