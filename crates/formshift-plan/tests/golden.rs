//! One golden plan file per plan kind (`tests/golden/<kind>.json`, written by `formshift
//! plan` from the scenario beside it): each reads, passes the readers' checks and
//! serialises back byte for byte, so any change of the format fails here first. Files
//! of another version are refused with a message naming it.

use formshift_plan::{AnyPlan, HomotopyPlanFile, PlanError, PLAN_VERSION};
use std::path::{Path, PathBuf};

/// Every kind the format has, and a feature of its file that must be present.
const KINDS: &[(&str, &str)] = &[
    ("homotopy-gamma-2d", "\"homotopy\": {"),
    ("homotopy-obstacles-2d", "\"detour\": {"),
    ("homotopy-waypoints-2d", "\"waypoints\": {"),
    ("homotopy-route-3d", "\"route\": {"),
    ("homotopy-travel-3d", "\"travel\": {"),
    ("continuum-quadratic-2d", "\"quadratic\": {"),
    ("continuum-boxes-2d", "\"boxes\": {"),
    ("continuum-3d", "\"dimension\": 3"),
    ("lines-3d", "\"dimension\": 3"),
    ("lines-obstacles-2d", "\"timing\": {"),
    ("lines-one-agent-2d", "\"spacing\": null"),
];

fn golden(kind: &str) -> (PathBuf, String) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{kind}.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (path, text)
}

#[test]
fn every_golden_plan_reads_and_serialises_back_byte_for_byte() {
    for (kind, feature) in KINDS {
        let (path, text) = golden(kind);
        assert!(text.contains(feature), "{}: the golden file lacks {feature}", path.display());
        let plan = AnyPlan::from_json(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let method = kind.split('-').next().expect("a method");
        assert_eq!(plan.method(), method, "{}", path.display());
        let dimension = if kind.ends_with("3d") { 3 } else { 2 };
        assert_eq!(plan.dimension(), dimension, "{}", path.display());
        let again = plan.to_json_pretty();
        assert!(
            again == text.trim_end(),
            "{}: serialised back it differs (first difference at byte {})",
            path.display(),
            again
                .bytes()
                .zip(text.bytes())
                .position(|(a, b)| a != b)
                .unwrap_or(again.len().min(text.len()))
        );
    }
}

#[test]
fn every_golden_plan_gives_its_motion_from_the_file_alone() {
    for (kind, _) in KINDS {
        let (path, text) = golden(kind);
        let plan = AnyPlan::from_json(&text).expect("reads");
        // A continuum map fits any formation: try it on a small one.
        let count = match plan.dimension() {
            2 => motion_agents::<2>(&plan),
            _ => motion_agents::<3>(&plan),
        };
        if plan.holds_start() {
            assert_eq!(count, plan.agents(), "{}", path.display());
        } else {
            assert_eq!(count, 3, "{}", path.display());
        }
    }
}

fn motion_agents<const D: usize>(plan: &AnyPlan) -> usize {
    use formshift_motion::path::GroupPath;
    let start = (!plan.holds_start()).then(|| (0..3).map(|k| std::array::from_fn(|i| (k * (i + 1)) as f64)).collect());
    let motion = plan.motion::<D>(start).expect("a motion");
    let ends = motion.final_positions();
    if let Some(goal) = plan.goal_set::<D>() {
        // Every agent ends on a goal point.
        for e in &ends {
            let nearest = goal
                .iter()
                .map(|g| e.iter().zip(g).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-6, "an agent ends {nearest} from the goal set");
        }
    }
    motion.agent_count()
}

#[test]
fn a_plan_of_another_version_is_refused_naming_the_version() {
    for (kind, _) in KINDS {
        let (_, text) = golden(kind);
        for found in [0, PLAN_VERSION + 1, 7] {
            let other = text.replacen(&format!("\"version\": {PLAN_VERSION}"), &format!("\"version\": {found}"), 1);
            let e = AnyPlan::from_json(&other).unwrap_err();
            assert_eq!(e, PlanError::Version { found }, "{kind}");
            let message = e.to_string();
            assert!(
                message.contains(&format!("version {found} is not supported"))
                    && message.contains(&format!("reads version {PLAN_VERSION}")),
                "{kind}: {message}"
            );
        }
    }
}

#[test]
fn a_field_the_format_does_not_have_is_refused() {
    for (kind, _) in KINDS {
        let (_, text) = golden(kind);
        let other = text.replacen("\"radius\":", "\"radiuss\": 1.0,\n  \"radius\":", 1);
        let e = AnyPlan::from_json(&other).unwrap_err();
        assert!(e.to_string().contains("radiuss"), "{kind}: {e}");
    }
}

#[test]
fn a_homotopy_plan_reads_on_its_own_and_another_method_is_refused_there() {
    let (_, text) = golden("homotopy-gamma-2d");
    assert!(HomotopyPlanFile::from_json(&text).is_ok(), "reads");
    let (_, lines) = golden("lines-3d");
    assert!(
        HomotopyPlanFile::from_json(&lines).is_err(),
        "a straight-line plan is no homotopy plan"
    );
}

#[test]
fn a_long_method_is_not_echoed_whole() {
    let deep = format!("{}{}", "[".repeat(100), "]".repeat(100));
    let text = format!("{{\"format\": \"formshift-plan\", \"version\": 1, \"method\": {deep}}}");
    let message = AnyPlan::from_json(&text).unwrap_err().to_string();
    assert!(message.len() < 500, "{} characters", message.len());
    let wide = format!("[{}]", vec!["1"; 5000].join(","));
    let text = format!("{{\"format\": \"formshift-plan\", \"version\": 1, \"method\": {wide}}}");
    let message = AnyPlan::from_json(&text).unwrap_err().to_string();
    assert!(message.len() < 500, "{} characters", message.len());
}

/// JSON has no NaN or infinity (serde_json writes them as `null`): a plan holding one is
/// refused by the number's path, and in a field that writes +∞ as `null` a NaN is
/// refused too (read back, it would be +∞).
#[test]
fn a_plan_holding_a_number_json_cannot_is_refused_by_its_path() {
    let (_, text) = golden("homotopy-gamma-2d");
    let AnyPlan::Homotopy(plan) = AnyPlan::from_json(&text).expect("reads") else {
        panic!("a homotopy plan");
    };
    let parts = plan.into_parts();
    let refused = |parts: formshift_plan::HomotopyPlanParts| match HomotopyPlanFile::try_new(parts) {
        Err(PlanError::Inconsistent { key, message }) => (key, message),
        other => panic!("refused as inconsistent, got {other:?}"),
    };
    let mut nan_figure = parts.clone();
    nan_figure.homotopy.as_mut().expect("a γ section").candidates[0].angle = f64::NAN;
    let (key, message) = refused(nan_figure);
    assert_eq!(key, "homotopy.candidates[0].angle");
    assert!(message.contains("NaN"), "{message}");
    let mut nan_in_infinite = parts.clone();
    nan_in_infinite.homotopy.as_mut().expect("a γ section").chosen.knot_separation = f64::NAN;
    assert_eq!(refused(nan_in_infinite).0, "homotopy.chosen.knot_separation");
    let mut below = parts.clone();
    below.homotopy.as_mut().expect("a γ section").candidates[0].knot_separation = f64::NEG_INFINITY;
    assert_eq!(refused(below).0, "homotopy.candidates[0].knot_separation");
    let mut infinite = parts;
    infinite.homotopy.as_mut().expect("a γ section").candidates[0].knot_separation = f64::INFINITY;
    assert!(
        HomotopyPlanFile::try_new(infinite).is_ok(),
        "+∞ is written as null there, and read back"
    );
}
