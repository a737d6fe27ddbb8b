//! The homotopy method through intermediate formations (`homotopy.path = "waypoints"`):
//! planned, verified, rebuilt by every agent on its own, and refused when malformed.

mod common;
use common::{assert_agent_rebuilds, bin, example, run, scratch};

use serde_json::Value;

#[test]
fn a_waypoint_plan_keeps_the_straight_line_separation_and_every_agent_rebuilds_it() {
    let dir = scratch("waypoints", "plan");
    let (plan, csv) = (dir.join("plan.json"), dir.join("traj.csv"));
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(example("waypoints-grid-to-circle.toml"))
        .arg("--out")
        .arg(&plan)
        .arg("--csv")
        .arg(&csv));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("intermediate formations") && out.contains("PASS"), "{out}");
    // The straight-line plan of the same formations, in the same run of the comparison.
    let (code, table, err) = run(bin().arg("compare").arg(example("waypoints-grid-to-circle.toml")).arg("--json"));
    assert_eq!(code, 0, "{err}");
    let table: Value = serde_json::from_str(&table).unwrap();
    let figure = |method: &str, key: &str| -> f64 {
        let rows = table["rows"].as_array().unwrap();
        let row = rows.iter().find(|r| r["method"] == method).unwrap();
        row["figures"][key].as_f64().unwrap()
    };
    let (lines, chain) = (
        figure("lines", "certified_separation"),
        figure("homotopy waypoints", "certified_separation"),
    );
    assert!(chain > 0.95 * lines, "waypoints {chain} vs straight lines {lines}");
    assert!(chain > 0.4, "more than twice the radius 0.2: {chain}");
    assert!(figure("homotopy waypoints", "total_length") < 1.01 * figure("lines", "total_length"));
    // Each agent tracks its own root through every leg: the plan's samples exactly.
    for k in [0, 12, 24] {
        assert_agent_rebuilds(&plan, &csv, &dir, k);
    }
    let (code, out, err) = run(bin().arg("verify").arg(&plan));
    assert_eq!(code, 0, "{out}{err}");
}

#[test]
fn malformed_waypoints_are_refused_by_every_reader() {
    let dir = scratch("waypoints", "malformed");
    let plan = dir.join("plan.json");
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(example("waypoints-grid-to-circle.toml"))
        .arg("--out")
        .arg(&plan));
    assert_eq!(code, 0, "{out}{err}");
    let good: Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let mut cases: Vec<(&str, Value)> = Vec::new();
    let mut v = good.clone();
    v["waypoints"]["formations"].as_array_mut().unwrap().pop();
    cases.push(("waypoints.formations", v));
    let mut v = good.clone();
    v["waypoints"]["legs"][0]["window"] = serde_json::json!([3.0, -3.0]);
    cases.push(("waypoints.legs[0]", v));
    let mut v = good.clone();
    v["waypoints"]["formations"][1][3] = serde_json::json!([1e300, 0.0]);
    cases.push(("waypoints.formations[1]", v));
    let mut v = good.clone();
    v["waypoints"]["samples_per_leg"] = serde_json::json!(7);
    cases.push(("waypoints.samples_per_leg", v));
    for (key, value) in cases {
        let file = dir.join("bad.json");
        std::fs::write(&file, serde_json::to_string(&value).unwrap()).unwrap();
        for args in [vec!["verify"], vec!["agent", "--index", "0"]] {
            let (code, out, err) = run(bin().args(&args[..1]).arg(&file).args(&args[1..]));
            assert_eq!(code, 2, "{key}, {}: {out}{err}", args[0]);
            assert!(err.contains("bad.json") && err.contains(key), "{key}: {err}");
        }
    }
}

#[test]
fn bad_waypoint_settings_name_their_key() {
    let dir = scratch("waypoints", "bad");
    for (body, key) in [
        ("path = \"zigzag\"\n", "homotopy.path"),
        ("path = \"waypoints\"\nlegs = 0\n", "homotopy.legs"),
        ("legs = 4\n", "homotopy.legs"),
        ("path = \"waypoints\"\ngamma = \"auto\"\n", "homotopy.gamma"),
    ] {
        let file = dir.join("bad.toml");
        std::fs::write(
            &file,
            format!(
                "method = \"homotopy\"\nduration = 2.0\n[agents]\nstart = [[0, 0], [1, 0]]\ngoal = [[0, 3], [1, 3]]\n[homotopy]\n{body}"
            ),
        )
        .unwrap();
        let (code, _, err) = run(bin().arg("plan").arg(&file));
        assert_eq!(code, 2, "{key}: {err}");
        assert!(err.contains("bad.toml") && err.contains(key), "{key}: {err}");
    }
}

#[test]
fn auto_takes_the_safe_family_and_a_radius_no_family_reaches_is_refused_with_the_best_figure() {
    let dir = scratch("waypoints", "auto");
    // The shipped example leaves the family to `auto`: one homotopy bent by γ comes
    // within 0.18 of another agent, too close for radius 0.2; the waypoints do not.
    let (code, out, err) = run(bin().arg("plan").arg(example("waypoints-grid-to-circle.toml")));
    assert_eq!(code, 0, "{out}{err}");
    let chosen = out.lines().find(|l| l.contains("← chosen")).unwrap_or_default();
    assert!(chosen.trim_start().starts_with("waypoints"), "{out}");
    assert!(
        out.lines()
            .any(|l| l.trim_start().starts_with("gamma") && l.contains("not safe for the radius")),
        "{out}"
    );
    // Radius 0.495: more than any family's separation (0.980 at best) allows.
    let text = std::fs::read_to_string(example("waypoints-grid-to-circle.toml"))
        .unwrap()
        .replace("radius = 0.2", "radius = 0.495");
    let tight = dir.join("tight.toml");
    std::fs::write(&tight, text).unwrap();
    let out_file = dir.join("plan.json");
    let (code, _, err) = run(bin().arg("plan").arg(&tight).arg("--out").arg(&out_file));
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("tight.toml") && err.contains("the best path family was waypoints (separation 0.979"),
        "{err}"
    );
    assert!(!out_file.exists(), "no plan written");
}

#[test]
fn a_margin_is_kept_beyond_twice_the_radius() {
    let dir = scratch("waypoints", "margin");
    let with_margin = |margin: &str| {
        let text = std::fs::read_to_string(example("waypoints-grid-to-circle.toml"))
            .unwrap()
            .replace("radius = 0.2", &format!("radius = 0.2\nmargin = {margin}"));
        let file = dir.join("margin.toml");
        std::fs::write(&file, text).unwrap();
        let out_file = dir.join("plan.json");
        let _ = std::fs::remove_file(&out_file);
        let (code, out, err) = run(bin().arg("plan").arg(&file).arg("--out").arg(&out_file));
        (code, out, err, out_file.exists())
    };
    // 2 × 0.2 + 0.5 = 0.9 < 0.9796: planned, checked for discs of radius 0.45.
    let (code, out, err, written) = with_margin("0.5");
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("agent radius 0.45: clearance 0.079") && written, "{out}");
    // 2 × 0.2 + 0.58 = 0.98 > 0.9796: refused with the best figure, nothing written.
    let (code, _, err, written) = with_margin("0.58");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("separation 0.979") && !written, "{err}");
    for bad in ["-0.1", "nan", "inf"] {
        let (code, _, err, written) = with_margin(bad);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(err.contains("margin.toml") && err.contains("agents.margin") && !written, "{err}");
    }
}
