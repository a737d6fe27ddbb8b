//! Why stored motion data (a map onto the plane, a route, a detour, an affine map, a
//! chain of box poses) is not valid: the field at fault and the rule it breaks, as
//! types, so that readers name the field and callers never parse a message.

use crate::path::MAX_COORDINATE;

/// A field of stored motion data and the rule it breaks.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {rule}")]
pub struct DataError {
    /// The field, as the stored form names it (`knots[3].s`, `route`, `rows`).
    pub field: String,
    /// The rule it breaks.
    pub rule: DataRule,
}

impl DataError {
    /// `field` breaks `rule`.
    pub fn new(field: impl Into<String>, rule: DataRule) -> DataError {
        DataError { field: field.into(), rule }
    }
}

/// The rules stored motion data must keep.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DataRule {
    /// Numbers that must be finite (and within the coordinate bound).
    #[error("must be finite and within ±{MAX_COORDINATE:e}")]
    NotFinite,
    /// A vector of the wrong length, or with numbers out of range.
    #[error("must be {expected} finite numbers within ±{MAX_COORDINATE:e}, got {got:?}")]
    Vector {
        /// The dimension.
        expected: usize,
        /// What was stored.
        got: Vec<f64>,
    },
    /// A matrix with the wrong number of rows.
    #[error("must have {expected} rows, got {got}")]
    Rows {
        /// The dimension.
        expected: usize,
        /// How many rows were stored.
        got: usize,
    },
    /// Figures that must be finite and not negative.
    #[error("figures must be finite and not negative")]
    Negative,
    /// A count out of its range.
    #[error("needs {min} to {max}, got {got}")]
    Count {
        /// The fewest allowed.
        min: usize,
        /// The most allowed.
        max: usize,
        /// How many were stored.
        got: usize,
    },
    /// Two lists that must have the same length.
    #[error("needs one entry per point: {points} points, {entries} entries")]
    Unmatched {
        /// The points.
        points: usize,
        /// The entries.
        entries: usize,
    },
    /// Knots that must run from 0 to 1, strictly increasing.
    #[error("must increase strictly from 0 to 1")]
    Knots,
    /// A value that must be above the one before it.
    #[error("must increase strictly ({value} after {previous})")]
    NotIncreasing {
        /// The value.
        value: f64,
        /// The one before.
        previous: f64,
    },
    /// A value that must be 1.
    #[error("must be 1, got {got}")]
    NotOne {
        /// The value.
        got: f64,
    },
    /// σ bounds that must satisfy 0 < a < b < 1 (or 0 ≤ a < b ≤ 1 where the ends may
    /// touch).
    #[error("must be [a, b] with {lower} a < b {upper} 1, got [{a}, {b}]", lower = if *closed { "0 ≤" } else { "0 <" }, upper = if *closed { "≤" } else { "<" })]
    Window {
        /// The lower bound.
        a: f64,
        /// The upper bound.
        b: f64,
        /// Whether the window may reach 0 and 1.
        closed: bool,
    },
    /// A map that cannot be inverted reliably.
    #[error(
        "cannot be inverted reliably (condition number {condition:.3e} > {max:e}): the coordinates could not be recovered from the roots"
    )]
    IllConditioned {
        /// Its condition number.
        condition: f64,
        /// The largest accepted.
        max: f64,
    },
    /// Axes that must be a rotation.
    #[error("must be orthonormal columns with det +1 (a rotation)")]
    NotRotation,
    /// A matrix that must be skew-symmetric (the generator of a rotation).
    #[error("must be a finite skew-symmetric matrix")]
    NotSkew,
    /// A matrix that must be symmetric (the logarithm of a symmetric stretch).
    #[error("must be symmetric (the logarithm of a symmetric stretch)")]
    NotSymmetric,
    /// A rotation by more than the bound.
    #[error("a rotation of more than {max:e} rad")]
    TurnTooLarge {
        /// The bound.
        max: f64,
    },
    /// A stretch beyond the bound.
    #[error("{size} is more than {max} (a stretch by more than e^{max})")]
    StretchTooLarge {
        /// The log-stretch's size.
        size: f64,
        /// The bound.
        max: f64,
    },
    /// The first pose of a box chain must be the reference box.
    #[error("must be the reference box: s = 0, the reference centre, no turn, no stretch")]
    NotReference,
    /// A route piece that is not finite, an arc of no radius, or one that turns more
    /// than once.
    #[error("is not finite (or an arc's radius is not positive, or it turns more than once)")]
    BadPiece,
    /// A route of no pieces, or of no length.
    #[error("needs pieces of positive, finite length")]
    NoLength,
    /// A route that must start and end at the formations' centroids.
    #[error("must start at the start's centroid and end at the goal's")]
    Ends,
}
