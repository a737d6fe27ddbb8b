//! Scenario files (TOML or JSON, same structure): parsing and validation.
//!
//! ```toml
//! name = "square to line"
//! method = "homotopy"
//! duration = 10.0
//! [time_law]            # optional; default "smooth"
//! kind = "power"        # "smooth" | "linear" | "power"
//! exponent = 3
//! [agents]
//! radius = 0.0          # optional
//! start = [[-10.0, -10.0], [10.0, -10.0], [-10.0, 10.0], [10.0, 10.0]]
//! goal  = [[-11.25, -19.49], [-3.75, -6.5], [3.75, 6.5], [11.25, 19.49]]
//! [homotopy]
//! gamma = "auto"        # "auto" | "straight" | [re, im]
//! ```
//! Every error names the file, the key and (where there is one) the agent index.

use crate::homotopy::GammaChoice;
use crate::timing::{LawShape, TimeLaw};
use crate::verify::closest_pair;
use num_complex::Complex64 as C64;
use serde::Deserialize;

/// Largest coordinate accepted (distances between points must stay finite in f64).
pub const MAX_COORDINATE: f64 = 1e100;

/// Start or goal points closer than this fraction of the formation's diameter are duplicates.
pub const DUPLICATE_TOLERANCE: f64 = 1e-9;

/// A bad scenario: where and what.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{file}: {key}{}: {message}", agent.map(|a| format!("[{a}]")).unwrap_or_default())]
pub struct ScenarioError {
    /// The file name as given.
    pub file: String,
    /// Dotted key, e.g. `agents.start`.
    pub key: String,
    /// Agent index within the key's list, if the problem is one agent's.
    pub agent: Option<usize>,
    /// What is wrong and what to change.
    pub message: String,
}

/// The planning method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Method {
    /// Polynomial homotopy (Chapter III).
    Homotopy,
}

/// Methods accepted in `method`.
pub const METHODS: &[&str] = &["homotopy"];

/// Homotopy planner settings from the scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct HomotopySettings {
    /// How γ is chosen.
    pub gamma: GammaChoice,
    /// Number of angles tried by `gamma = "auto"`.
    pub candidates: usize,
}

/// A validated scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Display name.
    pub name: String,
    /// Planner.
    pub method: Method,
    /// Time law with the duration.
    pub time_law: TimeLaw,
    /// Agent radius (0 for points).
    pub radius: f64,
    /// Start positions, in agent order.
    pub start: Vec<[f64; 2]>,
    /// Goal positions (a set: any agent may take any goal point).
    pub goal: Vec<[f64; 2]>,
    /// Homotopy settings.
    pub homotopy: HomotopySettings,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: Option<String>,
    method: String,
    duration: f64,
    time_law: Option<RawTimeLaw>,
    agents: RawAgents,
    homotopy: Option<RawHomotopy>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTimeLaw {
    kind: String,
    exponent: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAgents {
    radius: Option<f64>,
    start: Vec<Vec<f64>>,
    goal: Vec<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHomotopy {
    gamma: Option<RawGamma>,
    candidates: Option<usize>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum RawGamma {
    Name(String),
    Value(Vec<f64>),
}

/// File format of a scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// TOML.
    Toml,
    /// JSON.
    Json,
}

impl Format {
    /// By file extension: `.json` is JSON, anything else TOML.
    pub fn of_path(path: &str) -> Format {
        if path.to_ascii_lowercase().ends_with(".json") {
            Format::Json
        } else {
            Format::Toml
        }
    }
}

impl Scenario {
    /// Parses and validates a scenario; `file` is used in error messages.
    pub fn parse(text: &str, format: Format, file: &str) -> Result<Scenario, ScenarioError> {
        let err = |key: &str, agent: Option<usize>, message: String| ScenarioError {
            file: file.to_string(),
            key: key.to_string(),
            agent,
            message,
        };
        let raw: RawScenario = match format {
            Format::Toml => toml::from_str(text).map_err(|e| {
                let key = e.message().split('`').nth(1).unwrap_or("(document)").to_string();
                let line = e.span().map(|s| text[..s.start.min(text.len())].lines().count().max(1));
                err(
                    &key,
                    None,
                    format!(
                        "malformed TOML{}: {}",
                        line.map(|l| format!(" at line {l}")).unwrap_or_default(),
                        e.message()
                    ),
                )
            })?,
            Format::Json => serde_json::from_str(text).map_err(|e| {
                let key = e.to_string().split('`').nth(1).unwrap_or("(document)").to_string();
                err(
                    &key,
                    None,
                    format!("malformed JSON at line {}, column {}: {e}", e.line(), e.column()),
                )
            })?,
        };

        let method = match raw.method.as_str() {
            "homotopy" => Method::Homotopy,
            other => {
                return Err(err(
                    "method",
                    None,
                    format!("unknown method \"{other}\"; known methods: {}", METHODS.join(", ")),
                ))
            }
        };
        if !(raw.duration.is_finite() && raw.duration > 0.0) {
            return Err(err(
                "duration",
                None,
                format!("must be a positive number of seconds, got {}", raw.duration),
            ));
        }
        let shape = match &raw.time_law {
            None => LawShape::Smooth,
            Some(t) => match (t.kind.as_str(), t.exponent) {
                ("smooth", None) => LawShape::Smooth,
                ("linear", None) => LawShape::Linear,
                ("power", Some(m)) if m.is_finite() && m >= 1.0 => LawShape::Power { exponent: m },
                ("power", Some(m)) => {
                    return Err(err("time_law.exponent", None, format!("must be a number ≥ 1, got {m}")));
                }
                ("power", None) => return Err(err("time_law.exponent", None, "is required for kind = \"power\"".into())),
                ("smooth" | "linear", Some(_)) => {
                    return Err(err(
                        "time_law.exponent",
                        None,
                        format!("only applies to kind = \"power\", not \"{}\"", t.kind),
                    ))
                }
                (other, _) => {
                    return Err(err(
                        "time_law.kind",
                        None,
                        format!("unknown time law \"{other}\"; known: smooth, linear, power"),
                    ))
                }
            },
        };
        let radius = raw.agents.radius.unwrap_or(0.0);
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(err("agents.radius", None, format!("must be a finite number ≥ 0, got {radius}")));
        }
        let start = points(&raw.agents.start, "agents.start", &err)?;
        let goal = points(&raw.agents.goal, "agents.goal", &err)?;
        if start.is_empty() {
            return Err(err("agents.start", None, "needs at least one agent".into()));
        }
        if start.len() != goal.len() {
            return Err(err(
                "agents.goal",
                None,
                format!(
                    "has {} points but agents.start has {}: every agent needs one goal point",
                    goal.len(),
                    start.len()
                ),
            ));
        }
        let all: Vec<[f64; 2]> = start.iter().chain(&goal).copied().collect();
        let b = crate::verify::Aabb::of_points(&all);
        let diameter = ((b.hi[0] - b.lo[0]).powi(2) + (b.hi[1] - b.lo[1]).powi(2)).sqrt();
        for (key, pts) in [("agents.start", &start), ("agents.goal", &goal)] {
            if let Some((i, j, d)) = closest_pair(pts) {
                if d <= DUPLICATE_TOLERANCE * diameter {
                    return Err(err(
                        key,
                        Some(j),
                        format!(
                            "coincides with {key}[{i}] (distance {d:.3e}, below {DUPLICATE_TOLERANCE:e} of the formation's diameter {diameter:.6}): two agents cannot share a point"
                        ),
                    ));
                }
                if radius > 0.0 && d < 2.0 * radius {
                    return Err(err(
                        key,
                        Some(j),
                        format!("is {d:.6} from {key}[{i}], less than twice agents.radius = {radius}: the discs overlap"),
                    ));
                }
            }
        }
        let homotopy = raw.homotopy.unwrap_or(RawHomotopy {
            gamma: None,
            candidates: None,
        });
        let gamma = match homotopy.gamma {
            None => GammaChoice::Auto,
            Some(RawGamma::Name(n)) => match n.as_str() {
                "auto" => GammaChoice::Auto,
                "straight" => GammaChoice::Straight,
                other => {
                    return Err(err(
                        "homotopy.gamma",
                        None,
                        format!("unknown value \"{other}\"; use \"auto\", \"straight\" or [re, im]"),
                    ))
                }
            },
            Some(RawGamma::Value(v)) => {
                if v.len() != 2 || !v.iter().all(|x| x.is_finite()) || v[0] == 0.0 && v[1] == 0.0 {
                    return Err(err(
                        "homotopy.gamma",
                        None,
                        format!("must be [re, im], two finite numbers not both zero; got {v:?}"),
                    ));
                }
                GammaChoice::Fixed(C64::new(v[0], v[1]))
            }
        };
        let candidates = homotopy.candidates.unwrap_or(12);
        if candidates == 0 || candidates > 360 {
            return Err(err(
                "homotopy.candidates",
                None,
                format!("must be between 1 and 360, got {candidates}"),
            ));
        }
        Ok(Scenario {
            name: raw.name.unwrap_or_else(|| file.to_string()),
            method,
            time_law: TimeLaw::new(shape, raw.duration),
            radius,
            start,
            goal,
            homotopy: HomotopySettings { gamma, candidates },
        })
    }
}

fn points(raw: &[Vec<f64>], key: &str, err: &dyn Fn(&str, Option<usize>, String) -> ScenarioError) -> Result<Vec<[f64; 2]>, ScenarioError> {
    raw.iter()
        .enumerate()
        .map(|(i, p)| {
            if p.len() != 2 {
                let hint = if p.len() == 3 {
                    "; the homotopy planner works in the plane: give [x, y]"
                } else {
                    ""
                };
                return Err(err(key, Some(i), format!("has {} coordinates, expected 2 ([x, y]){hint}", p.len())));
            }
            if let Some(c) = p.iter().position(|x| !x.is_finite()) {
                return Err(err(key, Some(i), format!("coordinate {c} is {}, must be a finite number", p[c])));
            }
            if let Some(c) = p.iter().position(|x| x.abs() > MAX_COORDINATE) {
                return Err(err(
                    key,
                    Some(i),
                    format!("coordinate {c} is {:e}, larger than {MAX_COORDINATE:e}: use larger units", p[c]),
                ));
            }
            Ok([p[0], p[1]])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
name = "square to line"
method = "homotopy"
duration = 10.0
[agents]
start = [[-10.0, -10.0], [10.0, -10.0], [-10.0, 10.0], [10.0, 10.0]]
goal  = [[-11.25, -19.49], [-3.75, -6.5], [3.75, 6.5], [11.25, 19.49]]
[homotopy]
gamma = "straight"
"#;

    fn parse(text: &str) -> Result<Scenario, ScenarioError> {
        Scenario::parse(text, Format::Toml, "s.toml")
    }

    #[test]
    fn good_scenario_parses() {
        let s = parse(GOOD).expect("valid");
        assert_eq!(s.start.len(), 4, "four agents");
        assert_eq!(s.homotopy.gamma, GammaChoice::Straight, "straight");
        assert_eq!(s.time_law.shape, LawShape::Smooth, "smooth by default");
    }

    #[test]
    fn json_has_the_same_structure() {
        let json = r#"{"method": "homotopy", "duration": 2, "agents": {"start": [[0, 0], [1, 0]], "goal": [[0, 1], [1, 1]]},
            "homotopy": {"gamma": [0.5, 0.5]}, "time_law": {"kind": "power", "exponent": 3}}"#;
        let s = Scenario::parse(json, Format::Json, "s.json").expect("valid");
        assert_eq!(s.homotopy.gamma, GammaChoice::Fixed(C64::new(0.5, 0.5)), "fixed gamma");
        assert_eq!(s.time_law.shape, LawShape::Power { exponent: 3.0 }, "power law");
    }

    fn expect_error(text: &str, key: &str, agent: Option<usize>) -> ScenarioError {
        let e = parse(text).expect_err("must be rejected");
        assert_eq!(e.key, key, "key of {e}");
        assert_eq!(e.agent, agent, "agent of {e}");
        assert!(e.to_string().starts_with("s.toml: "), "names the file: {e}");
        e
    }

    #[test]
    fn bad_inputs_name_key_and_agent() {
        expect_error(&GOOD.replace("[3.75, 6.5], ", ""), "agents.goal", None);
        expect_error(
            &GOOD.replace("[10.0, -10.0], [-10.0, 10.0]", "[10.0, -10.0], [10.0, -10.0]"),
            "agents.start",
            Some(2),
        );
        expect_error(&GOOD.replace("[-3.75, -6.5]", "[-3.75, nan]"), "agents.goal", Some(1));
        expect_error(&GOOD.replace("[-3.75, -6.5]", "[-3.75, inf]"), "agents.goal", Some(1));
        expect_error(&GOOD.replace("[-3.75, -6.5]", "[-3.75, -6e300]"), "agents.goal", Some(1));
        expect_error(&GOOD.replace("[10.0, 10.0]]", "[10.0, 10.0, 1.0]]"), "agents.start", Some(3));
        expect_error(&GOOD.replace("duration = 10.0", "duration = -1.0"), "duration", None);
        expect_error(&GOOD.replace("[agents]", "[agents]\nradius = -2"), "agents.radius", None);
        expect_error(&GOOD.replace("method = \"homotopy\"", "method = \"teleport\""), "method", None);
        expect_error(&GOOD.replace("gamma = \"straight\"", "gamma = \"bent\""), "homotopy.gamma", None);
        expect_error(&GOOD.replace("gamma = \"straight\"", "gamma = [0.0, 0.0]"), "homotopy.gamma", None);
        let e = expect_error(&GOOD.replace("duration = 10.0", "duration = 10.0\nspeed = 3"), "speed", None);
        assert!(e.message.contains("unknown field"), "{e}");
        let e = parse(&GOOD.replace("[agents]", "[agents]\nradius = 7.6")).expect_err("discs overlap in the goal");
        assert!(e.key == "agents.goal" && e.agent.is_some(), "{e}");
        let e = parse("method = ").expect_err("malformed");
        assert!(e.message.contains("malformed TOML"), "{e}");
    }

    #[test]
    fn near_duplicates_are_relative_to_the_diameter() {
        // 1e-12 apart in a formation of diameter ~40: rejected.
        expect_error(&GOOD.replace("[10.0, 10.0]]", "[10.0, -10.000000000001]]"), "agents.start", Some(3));
        // A start point equal to a goal point is fine.
        parse(&GOOD.replace("[11.25, 19.49]", "[10.0, 10.0]")).expect("start on a goal point is valid");
    }

    #[test]
    fn empty_groups_are_rejected() {
        let text = "method = \"homotopy\"\nduration = 1.0\n[agents]\nstart = []\ngoal = []\n";
        expect_error(text, "agents.start", None);
    }
}
