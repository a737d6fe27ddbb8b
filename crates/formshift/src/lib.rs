//! # formshift
//!
//! Collision-free motion of a group of mobile agents from one formation to another.
//!
//! The data flow is: a [`scenario`] file is parsed and validated; a planner
//! ([`homotopy`] or [`continuum`]) produces a group path in a shared parameter s ∈ [0, 1]
//! ([`path::HermitePath`]); a [`timing::TimeLaw`] runs it in time; the
//! independent [`verify`] module certifies separation, goal and motion; the
//! [`plan`] file and [`trajectory`] CSV carry the result to agents and other tools.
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

pub mod continuum;
pub mod homotopy;
pub mod pipeline;
pub mod plan;
pub mod scenario;
pub mod track;

// The layers below the planners, and the verifier beside them, are crates of their own
// (Cargo then enforces that the verifier uses no planner code); their modules are
// re-exported here under the names they have always had.
pub use formshift_motion::{affine, geometry, path, timing, trajectory};
pub use formshift_verify as verify;
