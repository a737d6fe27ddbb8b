//! # formshift
//!
//! Collision-free motion of a group of mobile agents from one formation to another.
//!
//! The data flow is: a [`scenario`] file is parsed and validated; a planner
//! ([`homotopy`] or [`continuum`]) produces a group path in a shared parameter s ∈ [0, 1]
//! ([`path::HermitePath`]); a [`timing::TimeLaw`] runs it in time; the
//! independent [`verify`] module certifies separation, goal and motion; the
//! [`plan`] file and [`trajectory`] CSV carry the result to agents and other tools.
//! [`pipeline::run`] does all of it in one call (see its example).
//!
//! The layers, each using only those below it:
//! 1. [`geometry`] (crate `formshift-motion`): points, boxes, grids, hulls, small matrices;
//! 2. motion (crate `formshift-motion`): [`path`], [`affine`], [`timing`], [`trajectory`];
//! 3. the planners ([`homotopy`], [`continuum`]) and, beside them, the verifier
//!    ([`verify`], crate `formshift-verify`, which depends on no planner);
//! 4. the pipeline ([`scenario`], [`pipeline`], [`plan`]) and unicycle tracking ([`track`]);
//! 5. the command-line program (crate `formshift-cli`), a shell over the pipeline.
//!
//! ```
//! use formshift::homotopy::{plan, HomotopyOptions};
//! use formshift::timing::{LawShape, TimeLaw};
//! use formshift::verify::{verify, Trajectories, VerifyOptions};
//!
//! let start = [[-10.0, -10.0], [10.0, -10.0], [-10.0, 10.0], [10.0, 10.0]];
//! let goal = [[-11.25, -19.49], [-3.75, -6.5], [3.75, 6.5], [11.25, 19.49]];
//! let planned = plan(&start, &goal, &HomotopyOptions::default()).unwrap();
//! let law = TimeLaw::new(LawShape::Smooth, 10.0);
//! let report = verify(
//!     &Trajectories::Planned { path: planned.path.clone(), law },
//!     &VerifyOptions { goal: Some(goal.to_vec()), ..Default::default() },
//! );
//! assert!(report.passed());
//! assert!(report.separation.unwrap().min > 1.0);
//! ```

// `!(x <= limit)` is deliberate throughout: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod assignment;
pub mod compare;
pub mod continuum;
pub mod homotopy;
mod into_plan;
pub mod lines;
pub mod onboard;
pub mod pipeline;
pub mod route;
pub mod scenario;
pub mod track;

// The layers below the planners, and the verifier beside them, are crates of their own
// (Cargo then enforces that the verifier uses no planner code); their modules are
// re-exported here under the names they have always had.
pub use formshift_motion::{affine, data, geometry, path, timing, trajectory};
pub use formshift_plan as plan;
pub use formshift_verify as verify;

// The main types, by the names a user reaches for first.
pub use continuum::{ContinuumError, ContinuumOptions, ContinuumPlan};
pub use homotopy::{GammaChoice, HomotopyError, HomotopyOptions, HomotopyPlan, PathFamily};
pub use path::{GroupPath, HermitePath, Point};
pub use pipeline::{run, Outcome, PipelineError, Stage};
pub use plan::{AnyPlan, ContinuumPlanFile, HomotopyPlanFile, PlanError};
pub use scenario::{AnyScenario, ContinuumScenario, Format, HomotopyScenario, ScenarioError};
pub use timing::{LawShape, TimeLaw, TimeLawError};
pub use trajectory::Sampled;
pub use verify::{Report, Trajectories, VerifyOptions};
