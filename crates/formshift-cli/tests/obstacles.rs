//! Stationary obstacles (`[[obstacles]]`, `planning.clearance`): bad input is refused
//! with the file, the key and the index; a plan that would touch an obstacle is refused
//! with the figures; the verifier certifies the clearance of any trajectory file.

mod common;
use common::{bin, run, scratch};
use std::path::Path;

const LINES: &str = r#"name = "lines past a wall"
method = "lines"
duration = 10.0
[agents]
radius = 0.2
start = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]
goal = [[10.0, 0.0], [11.0, 0.0], [10.0, 1.0], [11.0, 1.0]]
"#;

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("scratch file");
    path
}

#[test]
fn bad_obstacles_name_the_file_key_and_index_and_write_nothing() {
    let dir = scratch("obstacles", "bad");
    let cases: &[(&str, &str)] = &[
        (
            "polygon = [[0.0, 3.0], [2.0, 5.0], [2.0, 3.0], [0.0, 5.0]]",
            "obstacles[0].polygon: edges 0 and 2 intersect",
        ),
        (
            "polygon = [[0.0, 3.0], [nan, 5.0], [2.0, 3.0]]",
            "obstacles[0].polygon: vertex 1: coordinate 0 is NaN",
        ),
        ("polygon = [[0.0, 3.0], [2.0, 5.0], [0.0, 3.0]]", "at least 3 distinct vertices"),
        (
            "sphere = { center = [1.0, 2.0, 3.0], radius = 1.0 }",
            "obstacles[0].sphere: is a 3-D obstacle in a 2-D scenario",
        ),
        (
            "box = { min = [1.0, 2.0, 3.0], max = [2.0, 3.0, 4.0] }",
            "obstacles[0].box: is a 3-D obstacle in a 2-D scenario",
        ),
        (
            "circle = { center = [1.0, 9.0], radius = -1.0 }",
            "obstacles[0].circle.radius: must be a positive number",
        ),
        (
            "circle = { center = [10.0, 0.0], radius = 3.0 }",
            "agents.goal[0]: is inside obstacles[0]",
        ),
        ("circle = { center = [0.5, -0.5], radius = 0.3 }", "agents.start[0]: is 0.40710678"),
        (
            "polygon = [[0.0, 3.0], [2.0, 3.0], [1.0, 4.0]]\ncircle = { center = [1.0, 9.0], radius = 1.0 }",
            "obstacles[0]: has 2 shapes",
        ),
        ("", "obstacles[0]: needs one shape"),
    ];
    for (k, (obstacle, expected)) in cases.iter().enumerate() {
        let scenario = write(
            &dir,
            &format!("bad{k}.toml"),
            &format!("{LINES}[planning]\nclearance = 0.3\n[[obstacles]]\n{obstacle}\n"),
        );
        let out = dir.join(format!("plan{k}.json"));
        let (code, stdout, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&out));
        assert_eq!(code, 2, "case {k}: {stdout}{err}");
        assert!(err.contains(&format!("bad{k}.toml")) && err.contains(expected), "case {k}: {err}");
        assert!(!out.exists(), "case {k}: no plan file");
    }
    let scenario = write(&dir, "clearance.toml", &format!("{LINES}[planning]\nclearance = -1.0\n"));
    let (code, _, err) = run(bin().arg("plan").arg(&scenario));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("planning.clearance: must be a finite number ≥ 0"), "{err}");
    // A planar obstacle in a 3-D scenario.
    let spatial = r#"method = "lines"
duration = 5.0
[agents]
start = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
goal = [[0.0, 0.0, 5.0], [1.0, 0.0, 5.0]]
[[obstacles]]
circle = { center = [5.0, 5.0], radius = 1.0 }
"#;
    let scenario = write(&dir, "planar-in-3d.toml", spatial);
    let (code, _, err) = run(bin().arg("plan").arg(&scenario));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("obstacles[0].circle: is a 2-D obstacle in a 3-D scenario"), "{err}");
}

#[test]
fn a_plan_through_an_obstacle_is_refused_with_the_figures() {
    // In 3-D the lines are not routed: a ball in the way refuses them.
    let dir = scratch("obstacles", "through");
    let spatial = r#"method = "lines"
duration = 5.0
[agents]
radius = 0.2
start = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
goal = [[0.0, 0.0, 10.0], [1.0, 0.0, 10.0]]
[[obstacles]]
box = { min = [20.0, 20.0, 20.0], max = [21.0, 21.0, 21.0] }
[[obstacles]]
sphere = { center = [0.0, 0.0, 5.0], radius = 1.0 }
"#;
    let scenario = write(&dir, "ball.toml", spatial);
    let out = dir.join("plan.json");
    let (code, stdout, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&out));
    assert_eq!(code, 1, "{stdout}{err}");
    assert!(
        err.contains("certified obstacle clearance") && err.contains("obstacles[1]") && err.contains("enters the obstacle"),
        "{err}"
    );
    assert!(stdout.contains("obstacle clearance") && stdout.contains("TOO SMALL"), "{stdout}");
    assert!(!out.exists(), "no plan file");
}

#[test]
fn straight_lines_travel_round_a_wall_and_every_agent_rebuilds_its_line() {
    let dir = scratch("obstacles", "lines-round");
    // Agents 0 and 1 would run along y = 0 through the wall [5, 6] × [−3, 0.5].
    let wall = "[planning]\nclearance = 0.1\n[[obstacles]]\npolygon = [[5.0, -3.0], [6.0, -3.0], [6.0, 0.5], [5.0, 0.5]]\n";
    let scenario = write(&dir, "wall.toml", &format!("{LINES}{wall}"));
    let (plan, csv) = (dir.join("plan.json"), dir.join("traj.csv"));
    let (code, stdout, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&plan).arg("--csv").arg(&csv));
    assert_eq!(code, 0, "{stdout}{err}");
    assert!(
        stdout.contains("travels round them") && stdout.contains("required 0.1: ok"),
        "{stdout}"
    );
    // The lines' guarantee stands: the shared translation moves no agent closer to another.
    assert!(stdout.contains("min separation   1.000000"), "{stdout}");
    for k in 0..4 {
        common::assert_agent_rebuilds(&plan, &csv, &dir, k);
    }
    let (code, stdout, err) = run(bin().arg("verify").arg(&plan).arg("--scenario").arg(&scenario));
    assert_eq!(code, 0, "{stdout}{err}");
}

#[test]
fn obstacles_beside_the_lines_are_cleared_and_the_verifier_checks_any_trajectory() {
    let dir = scratch("obstacles", "beside");
    // The wall ends at y = −1: agent 0 (y = 0, radius 0.2) passes 0.8 above it, and the
    // group's disc (radius 0.707 + 0.2 + 0.25 about y = 0.5) passes it too.
    let wall = "[planning]\nclearance = 0.25\n[[obstacles]]\npolygon = [[5.0, -3.0], [6.0, -3.0], [6.0, -1.0], [5.0, -1.0]]\n";
    let scenario = write(&dir, "beside.toml", &format!("{LINES}{wall}"));
    let (plan, csv) = (dir.join("plan.json"), dir.join("traj.csv"));
    let (code, stdout, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&plan).arg("--csv").arg(&csv));
    assert_eq!(code, 0, "{stdout}{err}");
    assert!(
        stdout.contains("passes them on the straight line")
            && stdout.contains("obstacle clearance 0.800000 (certified ≥ 0.800000)")
            && stdout.contains("agent 0 and obstacles[0]"),
        "{stdout}"
    );
    // The trajectory file against the same scenario: the same clearance, from samples.
    let (code, stdout, err) = run(bin()
        .arg("verify")
        .arg(&csv)
        .arg("--scenario")
        .arg(&scenario)
        .args(["--radius", "0.2"]));
    assert_eq!(code, 0, "{stdout}{err}");
    assert!(
        stdout.contains("obstacle clearance 0.800000") && stdout.contains("PASS"),
        "{stdout}"
    );
    // A stricter clearance fails the same file, with the reason.
    let strict = write(&dir, "strict.toml", &format!("{LINES}{}", wall.replace("0.25", "0.85")));
    let (code, stdout, err) = run(bin()
        .arg("verify")
        .arg(&csv)
        .arg("--scenario")
        .arg(&strict)
        .args(["--radius", "0.2"]));
    assert_eq!(code, 1, "{stdout}{err}");
    assert!(err.contains("below planning.clearance = 0.85"), "{err}");
}

#[test]
fn the_homotopy_group_travels_round_the_obstacles_and_every_agent_rebuilds_its_path() {
    let dir = scratch("obstacles", "homotopy");
    let (plan, csv, svg) = (dir.join("plan.json"), dir.join("traj.csv"), dir.join("fig.svg"));
    let scenario = common::example("obstacles-square-to-triangle.toml");
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(&scenario)
        .arg("--out")
        .arg(&plan)
        .arg("--csv")
        .arg(&csv)
        .arg("--svg")
        .arg(&svg));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("travels round them") && out.contains("Fujiwara bound"), "{out}");
    assert!(
        out.contains("obstacle clearance") && out.contains("required 0.5: ok") && out.contains("PASS"),
        "{out}"
    );
    let picture = std::fs::read_to_string(&svg).expect("the picture");
    assert_eq!(picture.matches("fill=\"#9aa0a6\"").count(), 3, "the three obstacles are drawn");
    // The verifier on the plan file and on the samples, against the scenario's obstacles.
    let (code, out, err) = run(bin().arg("verify").arg(&plan).arg("--scenario").arg(&scenario));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("required 0.5: ok"), "{out}");
    let (code, out, err) = run(bin()
        .arg("verify")
        .arg(&csv)
        .arg("--scenario")
        .arg(&scenario)
        .args(["--radius", "0.5"]));
    assert_eq!(code, 0, "{out}{err}");
    // Every agent adds the shared route to its own root's path, on board.
    for k in 0..4 {
        let (code, out, err) = run(bin().arg("agent").arg(&plan).args(["--index", &k.to_string()]));
        assert_eq!(code, 0, "{out}{err}");
        let deviation: f64 = out
            .lines()
            .find_map(|l| l.split("largest distance from the centralised plan at the knots: ").nth(1))
            .and_then(|v| v.trim().parse().ok())
            .expect("the deviation is printed");
        assert!(deviation < 1e-6, "agent {k}: {deviation}");
    }
}

#[test]
fn a_group_too_wide_for_every_door_is_refused_with_the_widest_disc_that_passes() {
    let dir = scratch("obstacles", "room");
    // The group starts in a closed room whose only door is 2 wide; its disc is wider.
    let room = r#"method = "homotopy"
duration = 20.0
[agents]
radius = 0.3
start = [[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]]
goal = [[28.0, -2.0], [32.0, -2.0], [32.0, 2.0], [28.0, 2.0]]
[[obstacles]]
polygon = [[-11.0, -11.0], [11.0, -11.0], [11.0, -10.0], [-11.0, -10.0]]
[[obstacles]]
polygon = [[-11.0, 10.0], [11.0, 10.0], [11.0, 11.0], [-11.0, 11.0]]
[[obstacles]]
polygon = [[-11.0, -10.0], [-10.0, -10.0], [-10.0, 10.0], [-11.0, 10.0]]
[[obstacles]]
polygon = [[10.0, 1.0], [11.0, 1.0], [11.0, 10.0], [10.0, 10.0]]
[[obstacles]]
polygon = [[10.0, -10.0], [11.0, -10.0], [11.0, -1.0], [10.0, -1.0]]
"#;
    let scenario = write(&dir, "room.toml", room);
    let out = dir.join("plan.json");
    let (code, stdout, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&out));
    assert_eq!(code, 1, "{stdout}{err}");
    // Neither the whole deformation's disc nor the compact travel formation's passes.
    assert!(
        err.contains("The group's disc has radius 3.12")
            && err.contains("gathered into a compact travel formation it needs a disc of radius"),
        "{err}"
    );
    // The door is 2 wide: the widest disc through it has radius 1 (to the bisection's 0.1%).
    let widest: f64 = err
        .split("the widest disc with a route has radius ")
        .nth(1)
        .and_then(|v| v.trim().parse().ok())
        .expect("the widest disc is given");
    assert!((0.995..=1.0).contains(&widest), "{widest}");
    assert!(!out.exists(), "no plan file");
}

#[test]
fn the_texts_eight_agents_report_the_fujiwara_bound_beside_the_tight_disc() {
    // Sec. III.C.1: Fujiwara's bound gives 26.32; the roots never leave a disc of about 14
    // (the goal square's corners are 10√2 = 14.142 from its centre).
    let (code, out, err) = run(bin().arg("plan").arg(common::example("eight-agents-bounding-disc.toml")));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("the text's Fujiwara bound 26.32148"), "{out}");
    let tight: f64 = out
        .split("tight radius ")
        .nth(1)
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .expect("the tight radius is printed");
    assert!((tight - 200f64.sqrt()).abs() < 1e-5, "{tight}");
}

#[test]
fn a_group_too_wide_for_the_door_gathers_passes_and_spreads() {
    let dir = scratch("obstacles", "door");
    let (plan, csv) = (dir.join("plan.json"), dir.join("traj.csv"));
    let scenario = common::example("obstacles-through-a-door.toml");
    let (code, out, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&plan).arg("--csv").arg(&csv));
    assert_eq!(code, 0, "{out}{err}");
    // The whole deformation's disc (radius 4.87) would go 800 units round the wall; the
    // compact formation's (1.82) passes the door, 4 wide, on the straight line.
    assert!(
        out.contains("goes the long way round") && out.contains("gathers into a compact travel formation"),
        "{out}"
    );
    assert!(
        out.contains("route 34.000000 long") && out.contains("required 0.2: ok") && out.contains("PASS"),
        "{out}"
    );
    // Every agent rebuilds its own path exactly: its root through the legs, then the route.
    for k in [0, 2, 5] {
        common::assert_agent_rebuilds(&plan, &csv, &dir, k);
    }
    let (code, out, err) = run(bin().arg("verify").arg(&plan).arg("--scenario").arg(&scenario));
    assert_eq!(code, 0, "{out}{err}");
}

#[test]
fn a_tampered_route_in_a_plan_file_is_refused_by_every_reader() {
    let dir = scratch("obstacles", "tampered");
    let plan = dir.join("plan.json");
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(common::example("obstacles-through-a-door.toml"))
        .arg("--out")
        .arg(&plan));
    assert_eq!(code, 0, "{out}{err}");
    let good: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&plan).expect("the plan")).expect("JSON");
    type Tamper = fn(&mut serde_json::Value);
    let cases: [(&str, Tamper, &str); 4] = [
        (
            "knots",
            |v| {
                v["detour"]["path_knots"].as_array_mut().expect("knots").remove(3);
            },
            "detour.path_knots",
        ),
        (
            "window",
            |v| v["detour"]["window"] = serde_json::json!([0.9, 0.1]),
            "detour.window: must be [a, b] with 0 ≤ a < b ≤ 1, got [0.9, 0.1]",
        ),
        (
            "relative",
            |v| v["detour"]["relative"] = serde_json::json!(false),
            "waypoints.formations",
        ),
        (
            "pieces",
            |v| v["detour"]["route"]["pieces"] = serde_json::json!([]),
            "positive, finite length",
        ),
    ];
    for (name, tamper, expected) in cases {
        let mut bad = good.clone();
        tamper(&mut bad);
        let path = write(&dir, &format!("{name}.json"), &bad.to_string());
        for args in [vec!["verify"], vec!["agent", "--index", "1"], vec!["track"]] {
            let (code, _, err) = run(bin().args(&args).arg(&path));
            assert_eq!(code, 2, "{name} {args:?}: {err}");
            assert!(err.contains(expected), "{name} {args:?}: {err}");
        }
    }
}

/// The continuum example of Fig. 24 with its slot, from the shipped file.
fn slot_scenario() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/obstacles-square-to-rectangle.toml"))
        .expect("the example")
}

#[test]
fn continuum_boxes_bad_input_names_the_key() {
    let dir = scratch("obstacles", "boxes-bad");
    let base = slot_scenario();
    let cases: &[(&str, &str, &str)] = &[
        (
            "[[continuum.boxes]]\ncenter = [6.0, 0.0]\nsides = [8.0, 2.0]\n[[continuum.boxes]]\ncenter = [24.0, 0.0]\nsides = [-8.0, 2.0]\n",
            "",
            "continuum.boxes[1].sides: side 0 is -8, must be > 0",
        ),
        (
            "[[continuum.boxes]]\ncenter = [6.0, 0.0, 1.0]\nsides = [8.0, 2.0]\n",
            "",
            "continuum.boxes[0].center",
        ),
        (
            "[[continuum.boxes]]\ncenter = [6.0, 0.0]\nsides = [8.0, 2.0]\nrotation = [1.0, 2.0, 3.0]\n",
            "",
            "continuum.boxes[0].rotation: must be an angle in radians in 2-D",
        ),
        ("", "samples = 300", "samples = 3"),
        ("", "seed = 0", "seed = -4"),
    ];
    for (k, (extra, from, to)) in cases.iter().enumerate() {
        let text = if from.is_empty() {
            format!("{base}\n{extra}")
        } else {
            base.replace(from, to)
        };
        let scenario = write(&dir, &format!("bad{k}.toml"), &text);
        let out = dir.join(format!("plan{k}.json"));
        let (code, stdout, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&out));
        assert_eq!(code, 2, "case {k}: {stdout}{err}");
        let expected = match k {
            3 => "continuum.roadmap.samples: must be from 10 to 100000, got 3",
            4 => "continuum.roadmap.seed: must be ≥ 0, got -4",
            _ => to,
        };
        assert!(err.contains(&format!("bad{k}.toml")) && err.contains(expected), "case {k}: {err}");
        assert!(!out.exists(), "case {k}: no plan file");
    }
    let quadratic = base.replace(
        "[continuum.transform]",
        "[continuum]\nmap = \"quadratic\"\nfamily = 1\naccel_bound = 1.0\n[continuum.transform]",
    );
    let scenario = write(&dir, "quadratic.toml", &quadratic);
    let (code, _, err) = run(bin().arg("plan").arg(&scenario));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("continuum.map: among obstacles"), "{err}");
}

#[test]
fn continuum_through_a_slot_serves_agents_and_refuses_tampering() {
    let dir = scratch("obstacles", "boxes-plan");
    let scenario = write(&dir, "slot.toml", &slot_scenario());
    let plan = dir.join("plan.json");
    let svg = dir.join("slot.svg");
    let (code, out, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&plan).arg("--svg").arg(&svg));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("box chain (Sec. IV.E)") && out.contains("found by a roadmap"), "{out}");
    assert!(out.contains("obstacle clearance") && out.contains("result: PASS"), "{out}");
    // Agent 8 starts at (2, 2) and ends at Q_T (2, 2) + b_T = (64, 1), from the map alone.
    let (code, out, err) = run(bin().arg("agent").arg(&plan).args(["--start", "2,2"]));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("→ end (64.000000, 1.000000)"), "{out}");
    let (code, out, err) = run(bin().arg("verify").arg(&plan).arg("--scenario").arg(&scenario));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("obstacle clearance"), "the verifier certifies the clearance: {out}");
    let picture = std::fs::read_to_string(&svg).expect("a picture");
    assert!(picture.contains("class=\"group-box\""), "the group's box is drawn at its poses");
    assert!(
        picture.contains("class=\"grown\"") && picture.contains("grown by 0.300"),
        "the obstacles grown by radius + clearance"
    );
    // A chain whose first pose is not the start, or whose s does not increase: exit 2.
    let text = std::fs::read_to_string(&plan).expect("plan");
    let mut value: serde_json::Value = serde_json::from_str(&text).expect("json");
    value["map"]["knots"][0]["log_scale"][0] = serde_json::json!(0.5);
    let bad = write(&dir, "tampered.json", &serde_json::to_string(&value).expect("json"));
    for args in [
        vec!["verify", "--scenario", scenario.to_str().unwrap()],
        vec!["agent", "--start", "2,2"],
    ] {
        let (code, _, err) = run(bin().arg(args[0]).arg(&bad).args(&args[1..]));
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("map.knots[0]: must be the reference box"), "{args:?}: {err}");
    }
    let mut value: serde_json::Value = serde_json::from_str(&text).expect("json");
    value["map"]["knots"][1]["s"] = serde_json::json!(1.5);
    let bad = write(&dir, "order.json", &serde_json::to_string(&value).expect("json"));
    let (code, _, err) = run(bin().arg("verify").arg(&bad).arg("--scenario").arg(&scenario));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("map.knots[2].s: must increase strictly"), "{err}");
}

#[test]
fn placed_boxes_without_obstacles_give_a_readable_plan() {
    let dir = scratch("obstacles", "boxes-free");
    let mut text = slot_scenario();
    text.truncate(text.find("[[obstacles]]").expect("obstacles in the example"));
    text += "[[continuum.boxes]]\ncenter = [30.0, 5.0]\nsides = [8.0, 2.0]\n";
    let scenario = write(&dir, "free.toml", &text);
    let plan = dir.join("plan.json");
    let (code, out, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&plan));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("no obstacle comes near the swept box"), "{out}");
    let (code, out, err) = run(bin().arg("verify").arg(&plan).arg("--scenario").arg(&scenario));
    assert_eq!(code, 0, "the plan file reads back: {out}{err}");
}

#[test]
fn continuum_door_narrower_than_the_group_is_refused_with_figures() {
    let dir = scratch("obstacles", "boxes-narrow");
    // The group starts in a closed room whose door is 1.2 wide: narrower than the
    // flattest the group can become (1.4 with its agents).
    let mut text = slot_scenario();
    text.truncate(text.find("[[obstacles]]").expect("obstacles in the example"));
    text = text.replace("samples = 300", "samples = 60");
    for wall in [
        "[[-8.0, 8.0], [9.0, 8.0], [9.0, 9.0], [-8.0, 9.0]]",
        "[[-8.0, -9.0], [9.0, -9.0], [9.0, -8.0], [-8.0, -8.0]]",
        "[[-9.0, -9.0], [-8.0, -9.0], [-8.0, 9.0], [-9.0, 9.0]]",
        "[[8.0, 0.6], [9.0, 0.6], [9.0, 8.0], [8.0, 8.0]]",
        "[[8.0, -8.0], [9.0, -8.0], [9.0, -0.6], [8.0, -0.6]]",
    ] {
        text += &format!("[[obstacles]]\npolygon = {wall}\n");
    }
    let scenario = write(&dir, "narrow.toml", &text);
    let out = dir.join("plan.json");
    let (code, stdout, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&out));
    assert_eq!(code, 1, "{stdout}{err}");
    assert!(
        err.contains("no chain of boxes") && err.contains("the narrowest it can become is 1.4"),
        "{err}"
    );
    // The door is 1.2 wide: the widest disc through it has radius 0.6 (bisection to
    // 0.1% of the box's reach).
    let passage: f64 = err
        .split("narrowest passage on its best way is about ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|x| x.parse().ok())
        .expect("the narrowest passage in figures");
    assert!((passage - 1.2).abs() < 0.05, "{err}");
    assert!(!out.exists(), "no plan file");
}

/// Obstacles that once hung or were refused wrongly plan: a convex polygon of 1000
/// vertices on the way (its distance queries skip all but a few runs of edges), a
/// triangle 10⁻⁹ across (its orientation decided exactly), and a roadmap of 30 000
/// samples (its neighbours found by a sweep). How long they take is the benchmarks' job.
#[test]
fn large_and_tiny_obstacles_plan() {
    let dir = scratch("obstacles", "large-and-tiny");
    let circle: Vec<String> = (0..1000)
        .map(|k| {
            let (s, c) = (std::f64::consts::TAU * k as f64 / 1000.0).sin_cos();
            format!("[{}, {}]", 10.0 + c, s)
        })
        .collect();
    let square = "[agents]\nstart = [[0,0],[2,0],[0,2],[2,2]]\ngoal = [[20,0],[22,0],[20,2],[22,2]]\n";
    for (name, method, obstacle) in [
        ("polygon-1000", "homotopy", format!("polygon = [{}]", circle.join(", "))),
        (
            "tiny-homotopy",
            "homotopy",
            "polygon = [[10, 1], [10.000000001, 1], [10, 1.000000001]]".to_string(),
        ),
        (
            "tiny-lines",
            "lines",
            "polygon = [[10, 1], [10.000000001, 1], [10, 1.000000001]]".to_string(),
        ),
    ] {
        let scenario = write(
            &dir,
            &format!("{name}.toml"),
            &format!("method = \"{method}\"\nduration = 10.0\n{square}[[obstacles]]\n{obstacle}\n"),
        );
        let (code, out, err) = run(bin().arg("plan").arg(&scenario));
        assert_eq!(code, 0, "{name}: {out}{err}");
        assert!(out.contains("result: PASS"), "{name}: {out}");
    }
    let example = std::fs::read_to_string(common::example("obstacles-square-to-rectangle.toml")).expect("example");
    assert!(example.contains("samples = 300"), "the example's roadmap");
    let scenario = write(&dir, "roadmap.toml", &example.replace("samples = 300", "samples = 30000"));
    let (code, out, err) = run(bin().arg("plan").arg(&scenario));
    assert_eq!(code, 0, "{out}{err}");
}
