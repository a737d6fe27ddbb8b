//! The straight-line planner (`method = "lines"`) through every command: plan, verify,
//! agent and track work with it as with the other methods, in 2-D and 3-D.

mod common;
use common::{assert_agent_rebuilds, bin, example, run, scratch};

#[test]
fn a_lines_plan_serves_verify_agent_and_track() {
    let dir = scratch("lines", "serve");
    let (plan, csv) = (dir.join("plan.json"), dir.join("traj.csv"));
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(example("lines-grid-to-circle.toml"))
        .arg("--out")
        .arg(&plan)
        .arg("--csv")
        .arg(&csv));
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.contains("CAPT condition") && out.contains("holds") && out.contains("planner and verifier agree"),
        "{out}"
    );
    let (code, out, err) = run(bin().arg("verify").arg(&plan));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("PASS"), "{out}");
    // Every agent rebuilds exactly its own line, and the same goal, on board.
    for k in [0, 7, 15] {
        assert_agent_rebuilds(&plan, &csv, &dir, k);
    }
    let (code, _, err) = run(bin().arg("agent").arg(&plan).args(["--index", "16"]));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--index") && err.contains("out of range"), "{err}");
    let (code, out, err) = run(bin().arg("track").arg(&plan));
    assert_eq!(code, 0, "{out}{err}");
}

#[test]
fn lines_plan_in_3d_and_unicycles_refuse_it() {
    let dir = scratch("lines", "3d");
    let plan = dir.join("plan.json");
    let (code, out, err) = run(bin().arg("plan").arg(example("lines-cube-3d.toml")).arg("--out").arg(&plan));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("3-D"), "{out}");
    let (code, out, err) = run(bin().arg("agent").arg(&plan).args(["--index", "3"]));
    assert_eq!(code, 0, "{out}{err}");
    let (code, _, err) = run(bin().arg("track").arg(&plan));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("plane"), "{err}");
}

#[test]
fn crossing_labelled_lines_and_too_large_radii_are_refused_with_the_figure() {
    let dir = scratch("lines", "refused");
    let out_file = dir.join("plan.json");
    // Agent i to goal i: the two agents swap places through the same point.
    let swap = dir.join("swap.toml");
    std::fs::write(
        &swap,
        "method = \"lines\"\nduration = 2.0\n[agents]\nstart = [[-1, 0], [1, 0]]\ngoal = [[1, 0], [-1, 0]]\n[lines]\nassignment = \"labelled\"\n",
    )
    .unwrap();
    let (code, _, err) = run(bin().arg("plan").arg(&swap).arg("--out").arg(&out_file));
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("swap.toml") && err.contains("agents 0 and 1") && err.contains("s = 0.5000"),
        "{err}"
    );
    assert!(!out_file.exists(), "no plan written");
    // Optimal, with the points 1 apart but 2√2·R = 1.13: the lines pass within 1/√2 < 2R.
    let tight = dir.join("tight.toml");
    std::fs::write(
        &tight,
        "method = \"lines\"\nduration = 2.0\n[agents]\nradius = 0.4\nstart = [[0, 0], [1, 0]]\ngoal = [[0.5, 0.5], [0.5, -0.5]]\n",
    )
    .unwrap();
    let (code, _, err) = run(bin().arg("plan").arg(&tight).arg("--out").arg(&out_file));
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("tight.toml") && err.contains("come within") && err.contains("0.707107") && err.contains("twice the radius 0.4"),
        "{err}"
    );
    assert!(!out_file.exists(), "no plan written");
}

#[test]
fn bad_lines_input_names_the_file_and_key() {
    let dir = scratch("lines", "bad");
    for (body, key) in [
        ("[lines]\nassignment = \"greedy\"\n", "lines.assignment"),
        ("[homotopy]\ngamma = \"auto\"\n", "homotopy"),
    ] {
        let file = dir.join("bad.toml");
        std::fs::write(
            &file,
            format!("method = \"lines\"\nduration = 2.0\n[agents]\nstart = [[0, 0], [1, 0]]\ngoal = [[0, 3], [1, 3]]\n{body}"),
        )
        .unwrap();
        let (code, _, err) = run(bin().arg("plan").arg(&file));
        assert_eq!(code, 2, "{key}: {err}");
        assert!(err.contains("bad.toml") && err.contains(key), "{key}: {err}");
    }
    let file = dir.join("mixed.toml");
    std::fs::write(
        &file,
        "method = \"lines\"\nduration = 2.0\n[agents]\nstart = [[0, 0, 0], [1, 0]]\ngoal = [[0, 3, 0], [1, 3, 0]]\n",
    )
    .unwrap();
    let (code, _, err) = run(bin().arg("plan").arg(&file));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("agents.start[1]"), "{err}");
    let file = dir.join("other.toml");
    std::fs::write(&file, "method = \"homotopy\"\nduration = 2.0\n[agents]\nstart = [[0, 0], [1, 0]]\ngoal = [[0, 3], [1, 3]]\n[lines]\nassignment = \"optimal\"\n").unwrap();
    let (code, _, err) = run(bin().arg("plan").arg(&file));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("lines"), "{err}");
}

#[test]
fn compare_prints_every_method_beside_the_straight_line_plan() {
    let (code, out, err) = run(bin().arg("compare").arg(example("lines-grid-to-circle.toml")));
    assert_eq!(code, 0, "{out}{err}");
    for method in ["lines", "homotopy γ", "homotopy waypoints", "continuum"] {
        assert!(out.lines().any(|l| l.trim_start().starts_with(method)), "{method}: {out}");
    }
    assert!(out.contains("limits: speed 2, acceleration 1"), "{out}");
    let (code, json, err) = run(bin().arg("compare").arg(example("lines-grid-to-circle.toml")).arg("--json"));
    assert_eq!(code, 0, "{err}");
    let table: serde_json::Value = serde_json::from_str(&json).expect("JSON");
    assert_eq!(table["agents"], 16);
    assert_eq!(table["radius"], 0.3);
    let rows = table["rows"].as_array().unwrap();
    let lines = rows.iter().find(|r| r["method"] == "lines").unwrap();
    let f = &lines["figures"];
    // Without a duration in the scenario, the common duration is the straight-line
    // plan's fastest under the limits.
    assert_eq!(f["fastest_duration"], table["duration"]);
    assert_eq!(f["safe_for_radius"], true);
    let continuum = rows.iter().find(|r| r["method"] == "continuum").unwrap();
    assert!(continuum["refused"].as_str().unwrap().contains("affine"), "{continuum}");
    // A 3-D scenario has homotopy rows too (through the map onto the plane), and its
    // waypoint family follows the straight lines in space: the same separation.
    let (code, json, err) = run(bin().arg("compare").arg(example("lines-cube-3d.toml")).arg("--json"));
    assert_eq!(code, 0, "{json}{err}");
    let table: serde_json::Value = serde_json::from_str(&json).expect("JSON");
    assert_eq!(table["dimension"], 3);
    let rows = table["rows"].as_array().unwrap();
    let separation = |m: &str| {
        rows.iter().find(|r| r["method"] == m).unwrap()["figures"]["certified_separation"]
            .as_f64()
            .unwrap()
    };
    assert!(separation("homotopy γ") > 0.5, "{json}");
    assert!(
        (separation("homotopy waypoints") - separation("lines")).abs() < 1e-3 * separation("lines"),
        "{json}"
    );
    // Bad input is bad input here too.
    let (code, _, err) = run(bin().arg("compare").arg("no-such-file.toml"));
    assert_eq!(code, 2, "{err}");
}

/// With an acceleration limit and no speed limit, two agents moving 6 m take the
/// bang-bang time 2√(L/a) = 2√6 s (the law once took 77 s here), and the verifier
/// certifies the limit over continuous time.
#[test]
fn an_acceleration_limit_alone_gives_the_bang_bang_duration() {
    let dir = scratch("lines", "acceleration-only");
    let scenario = dir.join("acc.toml");
    std::fs::write(
        &scenario,
        "name = \"acceleration only\"\nmethod = \"lines\"\n[agents]\nradius = 0.1\n\
         start = [[0.0, 0.0], [0.0, 2.0]]\ngoal = [[6.0, 0.0], [6.0, 2.0]]\n[limits]\nmax_accel = 1.0\n",
    )
    .expect("write");
    let (code, out, err) = run(bin().arg("plan").arg(&scenario).arg("--json"));
    assert_eq!(code, 0, "{out}{err}");
    let summary: serde_json::Value = serde_json::from_str(&out).expect("the summary");
    let report = &summary["verification"];
    let duration = report["duration"].as_f64().expect("duration");
    let want = 2.0 * 6f64.sqrt();
    assert!(
        duration >= want * (1.0 - 1e-9) && duration <= want * 1.001,
        "{duration} s, closed form {want} s"
    );
    let accel = report["acceleration"]["bound"].as_f64().expect("accel");
    assert!(accel <= 1.0 && accel > 0.99, "certified acceleration {accel}");
    assert_eq!(report["limits"]["accel_ok"], true, "within the limit");
}
