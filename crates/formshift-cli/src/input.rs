//! Reading the inputs: scenarios and plan files, with their file named in every error.

use crate::{bad_input, Failure};
use formshift::path::Point;
use formshift::plan::AnyPlan;
use formshift::scenario::{AnyScenario, ContinuumProblem, Format};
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

/// The start formation of a continuum scenario in `D` dimensions.
pub(crate) fn continuum_start<const D: usize>(path: &Path) -> Result<Vec<Point<D>>, Failure> {
    let name = path.display();
    match load_scenario(path)? {
        AnyScenario::Continuum(c) => {
            let start: Option<Vec<Point<D>>> = match &c.problem {
                ContinuumProblem::Planar(s) => convert(&s.start),
                ContinuumProblem::Spatial(s) => convert(&s.start),
            };
            start.ok_or_else(|| bad_input(format!("{name}: agents.start: the formation is not {D}-D like the plan")))
        }
        AnyScenario::Homotopy(_) => Err(bad_input(format!("{name}: method: a continuum plan needs a continuum scenario"))),
    }
}

pub(crate) fn convert<const A: usize, const B: usize>(points: &[Point<A>]) -> Option<Vec<Point<B>>> {
    (A == B).then(|| points.iter().map(|p| std::array::from_fn(|i| p[i])).collect())
}
