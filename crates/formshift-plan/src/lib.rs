//! formshift's plan file: what a planner hands to agents, the verifier and the exporters
//! (JSON, versioned).
//!
//! This crate owns the file's format. Its section types are plain data of its own,
//! not the planners' types: a planner is free to change, and the pipeline converts its
//! output into these sections. What a reader needs to rebuild the motion it certifies
//! (paths, routes, detours, the 3-D lift, the continuum map) comes from the file's data
//! and `formshift-motion` alone, so `verify`, `agent`, `track` and every export read a
//! plan without any planner. A change of the format is a change of this crate and of
//! [`PLAN_VERSION`]; the golden plan file of each plan kind in `tests/golden/` guards it.
//!
//! ```
//! use formshift_plan::{AnyPlan, PlanError, PLAN_VERSION};
//!
//! let text = r#"{"format": "formshift-plan", "version": 0, "method": "lines"}"#;
//! let e = AnyPlan::from_json(text).unwrap_err();
//! assert_eq!(e, PlanError::Version { found: 0 });
//! assert!(e.to_string().contains(&format!("reads version {PLAN_VERSION}")));
//! ```

#![allow(clippy::neg_cmp_op_on_partial_ord)]

/// The wrapper of a plan kind's checked parts: read through `Deref`, written as the
/// parts, taken apart to change and check again with `try_new`.
macro_rules! plan_file {
    ($file:ident, $parts:ident) => {
        impl std::ops::Deref for $file {
            type Target = $parts;
            fn deref(&self) -> &$parts {
                &self.0
            }
        }

        impl serde::Serialize for $file {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                self.0.serialize(serializer)
            }
        }

        impl $file {
            #[doc = concat!("The parts, to change and check again with [`", stringify!($file), "::try_new`].")]
            pub fn into_parts(self) -> $parts {
                self.0
            }
        }
    };
}

mod continuum;
mod homotopy;
mod lines;
mod motion;
pub mod sections;
mod summary;

pub use continuum::{
    Attained, BoxReport, Certificates, ClosestApproach, ContinuumPlanFile, ContinuumPlanParts, PoseReport, QuadraticReport, RoadmapReport,
    RoadmapSettings,
};
pub use homotopy::{HomotopyPlanFile, HomotopyPlanParts};
pub use lines::{Assignment, CaptCondition, LinesClosest, LinesPlanFile, LinesPlanParts, LinesSection};
pub use motion::{cast_path, cast_points, AgentMotion, AgentSpec, PlanMotion, UseError};
pub use summary::{Clearance, Extremum, GoalCheck, MotionBasis, Separation, Summary};

use formshift_motion::data::DataError;
use serde::Deserialize;

/// Value of the `format` field.
pub const PLAN_FORMAT: &str = "formshift-plan";
/// Current plan format version.
pub const PLAN_VERSION: u32 = 1;

/// Longest message quoted from the JSON parser: its error can echo a whole input.
const MAX_MESSAGE: usize = 300;

/// A plan file of any method.
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum AnyPlan {
    /// `method = "homotopy"`.
    Homotopy(HomotopyPlanFile),
    /// `method = "continuum"`.
    Continuum(ContinuumPlanFile),
    /// `method = "lines"`.
    Lines(LinesPlanFile),
}

impl AnyPlan {
    /// Parses and checks a plan file of any method.
    pub fn from_json(text: &str) -> Result<AnyPlan, PlanError> {
        let header = Header::of(text)?;
        header.check()?;
        match header.method.as_ref().and_then(|m| m.as_str()) {
            Some("homotopy") => parse(text).and_then(HomotopyPlanFile::try_new).map(AnyPlan::Homotopy),
            Some("lines") => parse(text).and_then(LinesPlanFile::try_new).map(AnyPlan::Lines),
            Some("continuum") => parse(text).and_then(ContinuumPlanFile::try_new).map(AnyPlan::Continuum),
            _ => Err(PlanError::Inconsistent {
                key: "method".into(),
                message: format!(
                    "must be \"homotopy\", \"continuum\" or \"lines\", got {}",
                    header.method.as_ref().map_or("nothing".to_string(), |m| shortened(&m.to_string()))
                ),
            }),
        }
    }

    /// The plan as pretty-printed JSON, as `formshift plan` writes it.
    pub fn to_json_pretty(&self) -> String {
        let text = match self {
            AnyPlan::Homotopy(p) => serde_json::to_string_pretty(p),
            AnyPlan::Continuum(p) => serde_json::to_string_pretty(p),
            AnyPlan::Lines(p) => serde_json::to_string_pretty(p),
        };
        // A checked plan holds finite numbers and plain fields: it always serialises.
        text.expect("a plan serialises")
    }
}

/// The parts of a plan of one kind, read from JSON once its header is checked.
fn parse<'a, T: Deserialize<'a>>(text: &'a str) -> Result<T, PlanError> {
    serde_json::from_str(text).map_err(malformed)
}

/// The JSON parser's complaint, kept short.
fn malformed(e: serde_json::Error) -> PlanError {
    PlanError::Malformed(shortened(&e.to_string()))
}

/// `text` cut to [`MAX_MESSAGE`] characters.
fn shortened(text: &str) -> String {
    match text.char_indices().nth(MAX_MESSAGE) {
        Some((i, _)) => format!("{}…", &text[..i]),
        None => text.to_string(),
    }
}

/// Every number of a plan's parts is one JSON holds: serde_json would write NaN or ±∞
/// as `null` without a word (and +∞ is `null` only where a field says so), so the first
/// such number is refused by its path.
fn check_numbers(parts: &impl serde::Serialize) -> Result<(), PlanError> {
    let value = serde_value::to_value(parts).map_err(|e| PlanError::Inconsistent {
        key: "plan".into(),
        message: e.to_string(),
    })?;
    let mut path = String::new();
    match first_non_finite(&value, &mut path) {
        Some(x) => Err(PlanError::Inconsistent {
            key: path,
            message: format!("is {x}: a plan file holds finite numbers only"),
        }),
        None => Ok(()),
    }
}

/// The first NaN or infinite number in `value`; `path` is left at its field.
fn first_non_finite(value: &serde_value::Value, path: &mut String) -> Option<f64> {
    use serde_value::Value;
    let here = path.len();
    let found = match value {
        Value::F64(x) if !x.is_finite() => return Some(*x),
        Value::F32(x) if !x.is_finite() => return Some(f64::from(*x)),
        Value::Option(Some(inner)) | Value::Newtype(inner) => first_non_finite(inner, path),
        Value::Seq(items) => items.iter().enumerate().find_map(|(i, item)| {
            path.truncate(here);
            path.push_str(&format!("[{i}]"));
            first_non_finite(item, path)
        }),
        Value::Map(fields) => fields.iter().find_map(|(key, item)| {
            path.truncate(here);
            match key {
                Value::String(name) if here == 0 => path.push_str(name),
                Value::String(name) => {
                    path.push('.');
                    path.push_str(name);
                }
                _ => {}
            }
            first_non_finite(item, path)
        }),
        _ => None,
    };
    if found.is_none() {
        path.truncate(here);
    }
    found
}

/// A plan's agent radius: finite and ≥ 0.
fn check_radius(radius: f64) -> Result<(), PlanError> {
    if radius.is_finite() && radius >= 0.0 {
        Ok(())
    } else {
        Err(PlanError::Inconsistent {
            key: "radius".into(),
            message: format!("must be a finite number ≥ 0, got {radius}"),
        })
    }
}

/// An inconsistency at `key`.
fn bad(key: &str, message: String) -> PlanError {
    PlanError::Inconsistent { key: key.into(), message }
}

/// `error` in the motion data of the section `key`.
fn bad_data(key: &str) -> impl FnOnce(DataError) -> PlanError + '_ {
    move |error| PlanError::Data { key: key.into(), error }
}

/// The fields that say what a plan file is. Read first, on their own, so that the
/// rest is parsed once, straight into its structure (a plan of 1000 agents is tens of
/// megabytes of JSON: a `serde_json::Value` of it costs more than verifying it).
#[derive(Deserialize)]
struct Header {
    format: Option<serde_json::Value>,
    version: Option<serde_json::Value>,
    method: Option<serde_json::Value>,
}

impl Header {
    fn of(text: &str) -> Result<Header, PlanError> {
        serde_json::from_str(text).map_err(malformed)
    }

    fn check(&self) -> Result<(), PlanError> {
        if self.format.as_ref().and_then(|f| f.as_str()) != Some(PLAN_FORMAT) {
            return Err(PlanError::Malformed(format!("field \"format\" must be \"{PLAN_FORMAT}\"")));
        }
        if let Some(v) = self.version.as_ref().and_then(|v| v.as_u64()) {
            if v != PLAN_VERSION as u64 {
                return Err(PlanError::Version {
                    found: u32::try_from(v).unwrap_or(u32::MAX),
                });
            }
        }
        Ok(())
    }
}

/// Why a plan file cannot be used.
#[derive(Clone, Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum PlanError {
    /// Not JSON of the plan structure.
    #[error("not a formshift plan: {0}")]
    Malformed(String),
    /// Another version.
    #[error("plan format version {found} is not supported (this program reads version {PLAN_VERSION})")]
    Version {
        /// Version in the file.
        found: u32,
    },
    /// Motion data that breaks a rule of the motion crate.
    #[error("{key}.{}: {}", error.field, error.rule)]
    Data {
        /// The section holding the data.
        key: String,
        /// The field and the rule it breaks.
        #[source]
        error: DataError,
    },
    /// Inconsistent content.
    #[error("{key}: {message}")]
    Inconsistent {
        /// Field.
        key: String,
        /// What is wrong.
        message: String,
    },
}

/// Numbers that may be infinite, written as `null` (JSON has no infinity) and read back
/// as +∞.
pub mod infinite_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes `x`, or `null` if it is +∞ (NaN and −∞ stay numbers, which a plan's
    /// check refuses: read back they would be +∞).
    pub fn serialize<S: Serializer>(x: &f64, serializer: S) -> Result<S::Ok, S::Error> {
        if *x == f64::INFINITY {
            serializer.serialize_none()
        } else {
            serializer.serialize_f64(*x)
        }
    }

    /// Reads a number, or `null` as +∞.
    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(deserializer)?.unwrap_or(f64::INFINITY))
    }
}
