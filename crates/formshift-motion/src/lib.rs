//! # formshift-motion
//!
//! The bottom layers of formshift, below the planners and the verifier:
//! - [`geometry`]: points, norms, boxes, the closest-pair grid, convex hulls, diameters
//!   and small matrices;
//! - motion: [`path`] (the [`path::GroupPath`] trait and cubic Hermite group paths),
//!   [`affine`] (affine maps x = Q(s) X + b(s)), [`timing`] (time laws s(t), the
//!   time-optimal one included) and [`trajectory`] (sampled trajectories and their CSV);
//! - the motion data plan files store besides paths: [`route`] (a group frame's route
//!   among obstacles and the detour onto it) and [`lift`] (the 3-D homotopy plan's map
//!   onto the plane and the lift back), and [`data`], why such data is invalid;
//! - flight: [`poly`] (degree-7 pieces in time as flight controllers fly them, with
//!   float32 evaluation) and [`fit`] (a group's motion fitted by such pieces, C³, at rest
//!   at both ends).
//!
//! Values that carry invariants are built by checked constructors (`try_new`): a value
//! that exists is valid, whoever built it.

// `!(x <= limit)` is deliberate throughout: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod affine;
pub mod data;
pub mod fit;
pub mod geometry;
pub mod lift;
pub mod path;
pub mod poly;
pub mod route;
pub mod timing;
pub mod trajectory;

/// A number for a message: plain where that is short, in exponent form where it is
/// huge or tiny (a plain 1e300 has 300 digits).
pub fn number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}
