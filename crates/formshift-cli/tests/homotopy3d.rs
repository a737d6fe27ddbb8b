//! The homotopy method in 3-D (Sec. III.E) through every command: the text's example,
//! the map's refusals, finite-size agents, and plan files that must not be trusted.

mod common;
use common::{bin, example, run, scratch};

/// A figure printed after `label` (the first number that follows it).
fn figure_after(text: &str, label: &str) -> f64 {
    let rest = &text[text.find(label).unwrap_or_else(|| panic!("{label} in {text}")) + label.len()..];
    let number: String = rest
        .trim_start()
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '.' || *c == '-' || *c == 'e')
        .collect();
    number.parse().unwrap_or_else(|_| panic!("a number after {label}: {rest}"))
}

#[test]
fn the_texts_example_plans_in_space_and_says_where_its_straight_path_fails() {
    let dir = scratch("homotopy3d", "text");
    let (plan, csv, svg) = (dir.join("plan.json"), dir.join("traj.csv"), dir.join("paths.svg"));
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(example("homotopy-octahedron-3d.toml"))
        .arg("--out")
        .arg(&plan)
        .arg("--csv")
        .arg(&csv)
        .arg("--svg")
        .arg(&svg));
    assert_eq!(code, 0, "{out}{err}");
    // The text's straight path meets the discriminant variety twice.
    assert!(out.contains("s* = 0.1182") && out.contains("s* = 0.9909"), "{out}");
    assert!(out.contains("l = 3 x +2 y"), "{out}");
    // The bound the plane implies holds in space and is below the verifier's figure.
    let implied = figure_after(&out, "so in space at least");
    let verified = figure_after(&out, "the verifier's in space");
    assert!(implied > 0.0 && verified >= implied, "{implied} vs {verified}");
    assert!((figure_after(&out, "separation factor") - 1.0 / 13f64.sqrt()).abs() < 1e-6, "{out}");
    let header = std::fs::read_to_string(&csv).unwrap();
    assert!(header.starts_with("t,agent,x,y,z\n"), "{}", &header[..40]);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("seen from above"));
    let (code, out, err) = run(bin().arg("verify").arg(&plan));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("PASS"), "{out}");
    // Every agent rebuilds its path in space on board, to rounding, and ends at a goal.
    let text = std::fs::read_to_string(&plan).unwrap();
    let file: serde_json::Value = serde_json::from_str(&text).unwrap();
    let goals = file["spatial"]["goal"].as_array().unwrap().clone();
    for k in 0..6 {
        let own = dir.join(format!("agent{k}.csv"));
        let (code, out, err) = run(bin().arg("agent").arg(&plan).args(["--index", &k.to_string(), "--csv"]).arg(&own));
        assert_eq!(code, 0, "{out}{err}");
        assert!(
            figure_after(&out, "largest distance from the centralised plan at the knots:") < 1e-12,
            "{out}"
        );
        let g = file["goal_of"][k].as_u64().unwrap() as usize;
        let last = std::fs::read_to_string(&own).unwrap().lines().last().unwrap().to_string();
        let end: Vec<f64> = last.split(',').skip(2).map(|x| x.parse().unwrap()).collect();
        let goal: Vec<f64> = goals[g].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        assert!(
            end.iter().zip(&goal).all(|(a, b)| (a - b).abs() < 1e-12),
            "agent {k}: {end:?} vs {goal:?}"
        );
    }
    // Unicycles live in the plane.
    let (code, _, err) = run(bin().arg("track").arg(&plan));
    assert_eq!(code, 2, "{err}");
}

/// A change made to a plan file.
type Tamper = Box<dyn Fn(&mut serde_json::Value)>;

/// Each change to `original` makes `verify` and `agent` exit 2 naming its key.
fn refused_when_tampered(dir: &std::path::Path, original: &serde_json::Value, cases: Vec<(&str, Tamper)>) {
    for (key, tamper) in cases {
        let mut v = original.clone();
        tamper(&mut v);
        let bad = dir.join("bad.json");
        std::fs::write(&bad, serde_json::to_string(&v).unwrap()).unwrap();
        for command in ["verify", "agent"] {
            let mut cmd = bin();
            cmd.arg(command).arg(&bad);
            if command == "agent" {
                cmd.args(["--index", "1"]);
            }
            let (code, out, err) = run(&mut cmd);
            assert_eq!(code, 2, "{command} {key}: {out}{err}");
            assert!(err.contains(key), "{command} {key}: {err}");
        }
    }
}

#[test]
fn a_tampered_3d_plan_file_is_refused_by_verify_and_agent() {
    let dir = scratch("homotopy3d", "tampered");
    let plan = dir.join("plan.json");
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(example("homotopy-octahedron-3d.toml"))
        .arg("--out")
        .arg(&plan));
    assert_eq!(code, 0, "{out}{err}");
    let original: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let cases: Vec<(&str, Tamper)> = vec![
        // An agent moved in space off its mapped point.
        (
            "spatial.start[2]",
            Box::new(|v| v["spatial"]["start"][2][0] = serde_json::json!(0.25)),
        ),
        // A map that cannot be inverted.
        (
            "spatial.projection",
            Box::new(|v| v["spatial"]["projection"]["rows"][2] = serde_json::json!([3.0, 2.0, 0.0])),
        ),
        // A 3-D plan without its map.
        (
            "spatial",
            Box::new(|v| v.as_object_mut().unwrap().remove("spatial").map(|_| ()).unwrap()),
        ),
        // A goal in space missing.
        (
            "spatial.goal",
            Box::new(|v| v["spatial"]["goal"].as_array_mut().unwrap().truncate(5)),
        ),
    ];
    refused_when_tampered(&dir, &original, cases);
}

#[test]
fn bad_maps_are_refused_naming_the_key_and_the_agent() {
    let dir = scratch("homotopy3d", "bad");
    let out_file = dir.join("plan.json");
    let three = "method = \"homotopy\"\nduration = 5.0\n[agents]\nstart = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\ngoal = [[3, 0, 0], [0, 3, 0], [0, 0, 3]]\n";
    let cases = [
        ("zero.toml", format!("{three}[homotopy]\nprojection = [0.0, 1.0]\n"), "homotopy.projection", "a must not be 0"),
        ("merge.toml", format!("{three}[homotopy]\nprojection = [1.0, 1.0]\n"), "agents.start[1]", "same (ℓ, z)"),
        ("word.toml", format!("{three}[homotopy]\nprojection = \"sideways\"\n"), "homotopy.projection", "\"auto\" or [a, b]"),
        (
            "plane.toml",
            "method = \"homotopy\"\nduration = 5.0\n[agents]\nstart = [[1, 0], [0, 1]]\ngoal = [[3, 0], [0, 3]]\n[homotopy]\nprojection = [1.0, 2.0]\n"
                .to_string(),
            "homotopy.projection",
            "3-D",
        ),
        (
            "mixed.toml",
            "method = \"homotopy\"\nduration = 5.0\n[agents]\nstart = [[1, 0, 0], [0, 1]]\ngoal = [[3, 0, 0], [0, 3, 0]]\n".to_string(),
            "agents.start[1]",
            "",
        ),
    ];
    for (name, text, key, words) in cases {
        let file = dir.join(name);
        std::fs::write(&file, text).unwrap();
        let (code, out, err) = run(bin().arg("plan").arg(&file).arg("--out").arg(&out_file));
        assert_eq!(code, 2, "{name}: {out}{err}");
        assert!(err.contains(name) && err.contains(key) && err.contains(words), "{name}: {err}");
        assert!(!out_file.exists(), "{name}: no plan written");
    }
}

/// A 3 × 3 × 3 block (spacing 1) onto a sphere of radius 3, with agents of `radius`.
fn block_to_sphere(radius: f64) -> String {
    let block: Vec<String> = (0..27).map(|k| format!("[{}, {}, {}]", k / 9, (k / 3) % 3, k % 3)).collect();
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let sphere: Vec<String> = (0..27)
        .map(|i| {
            let z = 1.0 - (i as f64 + 0.5) / 27.0 * 2.0;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * i as f64;
            format!("[{}, {}, {}]", 3.0 * r * phi.cos() + 8.0, 3.0 * r * phi.sin(), 3.0 * z)
        })
        .collect();
    format!(
        "method = \"homotopy\"\nduration = 20.0\n[agents]\nradius = {radius}\nstart = [{}]\ngoal = [{}]\n",
        block.join(", "),
        sphere.join(", ")
    )
}

#[test]
fn finite_size_agents_get_a_plan_certified_in_space_or_a_refusal_with_the_best_figure() {
    let dir = scratch("homotopy3d", "radius");
    let out_file = dir.join("plan.json");
    let fits = dir.join("fits.toml");
    std::fs::write(&fits, block_to_sphere(0.15)).unwrap();
    let (code, out, err) = run(bin().arg("plan").arg(&fits).arg("--out").arg(&out_file));
    assert_eq!(code, 0, "{out}{err}");
    let certified = figure_after(&out, "(certified ≥");
    assert!(certified > 0.3, "{out}");
    assert!(out.contains("← chosen"), "{out}");
    std::fs::remove_file(&out_file).unwrap();
    let too_big = dir.join("too-big.toml");
    std::fs::write(&too_big, block_to_sphere(0.49)).unwrap();
    let (code, out, err) = run(bin().arg("plan").arg(&too_big).arg("--out").arg(&out_file));
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        err.contains("too-big.toml") && err.contains("best path family") && err.contains("separation in space"),
        "{err}"
    );
    assert!(!out_file.exists(), "no plan written");
}

#[test]
fn the_bounding_sphere_travels_round_obstacles_in_space_or_is_refused_with_its_figures() {
    let dir = scratch("homotopy3d", "obstacles");
    let out_file = dir.join("plan.json");
    let cube = "method = \"homotopy\"\nduration = 20.0\n[agents]\nradius = 0.1\nstart = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0, 0, 1], [1, 0, 1], [0, 1, 1], [1, 1, 1]]\ngoal = [[10, 0, 0], [11, 0, 0], [10, 1, 0], [11, 1, 0], [10, 0, 1], [11, 0, 1], [10, 1, 1], [11, 1, 1]]\n";
    let aside = dir.join("aside.toml");
    std::fs::write(
        &aside,
        format!("{cube}[[obstacles]]\nsphere = {{ center = [5.5, 4.5, 0.5], radius = 0.8 }}\n"),
    )
    .unwrap();
    let (code, out, err) = run(bin().arg("plan").arg(&aside).arg("--out").arg(&out_file));
    assert_eq!(code, 0, "{out}{err}");
    // The cube's corners are √3/2 from its centre.
    assert!(
        (figure_after(&out, "bounding sphere about the line between the centroids: radius") - 0.866025).abs() < 1e-6,
        "{out}"
    );
    assert!(out.contains("it clears obstacles[0] by at least 2.23"), "{out}");
    std::fs::remove_file(&out_file).unwrap();
    // A ball on the straight way: the sphere travels round it, and every agent follows.
    let across = dir.join("across.toml");
    std::fs::write(
        &across,
        format!("{cube}[[obstacles]]\nsphere = {{ center = [5.5, 0.5, 0.5], radius = 0.8 }}\n"),
    )
    .unwrap();
    let (code, out, err) = run(bin().arg("plan").arg(&across).arg("--out").arg(&out_file));
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.contains("may touch obstacles[0]") && out.contains("so it travels round them"),
        "{out}"
    );
    let clearance = figure_after(&out, "obstacle clearance");
    assert!(clearance > 0.0, "{out}");
    let (code, out, err) = run(bin().arg("verify").arg(&out_file));
    assert_eq!(code, 0, "{out}{err}");
    let (code, out, err) = run(bin().arg("agent").arg(&out_file).args(["--index", "5"]));
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        figure_after(&out, "largest distance from the centralised plan at the knots:") < 1e-12,
        "{out}"
    );
    // A route that does not start at the start's centroid is refused.
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out_file).unwrap()).unwrap();
    v["spatial"]["route"]["points"][0][1] = serde_json::json!(3.0);
    let bad = dir.join("bad.json");
    std::fs::write(&bad, serde_json::to_string(&v).unwrap()).unwrap();
    let (code, _, err) = run(bin().arg("verify").arg(&bad));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("spatial.route"), "{err}");
    std::fs::remove_file(&out_file).unwrap();
    // A closed room round the start: refused with the sphere's figures.
    let boxed = dir.join("boxed.toml");
    let walls: String = [
        ([-3.0, -3.0, -3.0], [4.0, 4.0, -2.0]),
        ([-3.0, -3.0, 3.0], [4.0, 4.0, 4.0]),
        ([-3.0, -3.0, -3.0], [-2.0, 4.0, 4.0]),
        ([3.0, -3.0, -3.0], [4.0, 4.0, 4.0]),
        ([-3.0, -3.0, -3.0], [4.0, -2.0, 4.0]),
        ([-3.0, 3.0, -3.0], [4.0, 4.0, 4.0]),
    ]
    .iter()
    .map(|(lo, hi)| format!("[[obstacles]]\nbox = {{ min = {lo:?}, max = {hi:?} }}\n"))
    .collect();
    std::fs::write(&boxed, format!("{cube}{walls}")).unwrap();
    let (code, out, err) = run(bin().arg("plan").arg(&boxed).arg("--out").arg(&out_file));
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        err.contains("boxed.toml") && err.contains("no route in space") && err.contains("radius 0.866025") && err.contains("continuum"),
        "{err}"
    );
    assert!(!out_file.exists(), "no plan written");
}

#[test]
fn a_plan_in_space_is_drawn_from_the_front_or_the_side_and_a_planar_one_only_from_above() {
    let dir = scratch("homotopy3d", "view");
    for (view, words) in [
        ("front", "seen from the front: x, z"),
        ("side", "seen from the side: y, z"),
        ("top", "seen from above: x, y"),
    ] {
        let svg = dir.join(format!("{view}.svg"));
        let (code, out, err) = run(bin()
            .arg("plan")
            .arg(example("homotopy-drones-round-a-ball-3d.toml"))
            .arg("--svg")
            .arg(&svg)
            .args(["--view", view]));
        assert_eq!(code, 0, "{out}{err}");
        let picture = std::fs::read_to_string(&svg).unwrap();
        assert!(picture.contains(words), "{view}");
        // The ball is drawn in every view; the travelling sphere only from above.
        assert!(picture.contains("<circle"), "{view}");
        assert_eq!(picture.contains("the group's sphere"), view == "top", "{view}");
    }
    let svg = dir.join("plane.svg");
    let (code, _, err) = run(bin()
        .arg("plan")
        .arg(example("square-to-line.toml"))
        .arg("--svg")
        .arg(&svg)
        .args(["--view", "side"]));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--view") && err.contains("2-D"), "{err}");
    assert!(!svg.exists());
}

#[test]
fn a_group_too_wide_for_a_window_gathers_into_a_flat_disc_flies_through_and_every_agent_rebuilds_its_path() {
    let dir = scratch("homotopy3d", "travel");
    let plan = dir.join("plan.json");
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(example("homotopy-drones-through-a-window-3d.toml"))
        .arg("--out")
        .arg(&plan));
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.contains("goes") && out.contains("round where the straight way is 14.000000"),
        "{out}"
    );
    assert!(out.contains("into a flat hexagonal disc across the depth axis"), "{out}");
    // The disc's sphere is smaller than the window's half-width less the clearance kept.
    let window_half = 1.5;
    let disc_sphere = figure_after(&out, "agents 1.050000 apart, sphere");
    assert!(disc_sphere + 0.2 + 0.1 < window_half, "{out}");
    assert!(figure_after(&out, "obstacle clearance") >= 0.1, "{out}");
    assert!(figure_after(&out, "min separation") > 0.4, "{out}");
    let file: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let window = file["spatial"]["travel"]["window"].as_array().unwrap().clone();
    assert!(window[0].as_f64().unwrap() > 0.0 && window[1].as_f64().unwrap() < 1.0, "{window:?}");
    let (code, out, err) = run(bin().arg("verify").arg(&plan));
    assert_eq!(code, 0, "{out}{err}");
    for k in 0..7 {
        let (code, out, err) = run(bin().arg("agent").arg(&plan).args(["--index", &k.to_string()]));
        assert_eq!(code, 0, "{out}{err}");
        assert!(out.contains("gathered into the flat travel formation"), "{out}");
        assert!(
            figure_after(&out, "largest distance from the centralised plan at the knots:") < 1e-12,
            "agent {k}: {out}"
        );
    }
    // A travel plan read back must hold together: its window, its resting route, its
    // points about their centroids.
    let cases: Vec<(&str, Tamper)> = vec![
        (
            "spatial.travel",
            Box::new(|v| v["spatial"]["travel"]["window"] = serde_json::json!([0.5, 0.4])),
        ),
        (
            "spatial.route",
            Box::new(|v| v["spatial"]["route"]["points"][1][2] = serde_json::json!(0.5)),
        ),
        (
            "spatial.route",
            Box::new(|v| {
                v.as_object_mut().unwrap()["spatial"]
                    .as_object_mut()
                    .unwrap()
                    .remove("route")
                    .map(|_| ())
                    .unwrap()
            }),
        ),
        // One agent moved moves the centroid: every point about it is off.
        ("spatial.start[", Box::new(|v| v["spatial"]["start"][3][1] = serde_json::json!(2.5))),
    ];
    refused_when_tampered(&dir, &file, cases);
}

#[test]
fn a_window_too_small_for_the_travel_formation_is_refused_with_the_narrowest_passage() {
    let dir = scratch("homotopy3d", "narrow");
    let out_file = dir.join("plan.json");
    // The example's window shrunk to 1.8 × 1.8, and a room closed round the start.
    let text = std::fs::read_to_string(example("homotopy-drones-through-a-window-3d.toml"))
        .unwrap()
        .replace("1.5", "0.9")
        .replace("[limits]\nmax_speed = 1.0\nmax_accel = 0.5\n", "");
    let room: String = [
        ([-6.0, -7.0, -7.0], [6.5, -6.0, 7.0]),
        ([-6.0, 6.0, -7.0], [6.5, 7.0, 7.0]),
        ([-6.0, -7.0, -7.0], [6.5, 7.0, -6.0]),
        ([-6.0, -7.0, 6.0], [6.5, 7.0, 7.0]),
        ([-7.0, -7.0, -7.0], [-6.0, 7.0, 7.0]),
    ]
    .iter()
    .map(|(lo, hi)| format!("[[obstacles]]\nbox = {{ min = {lo:?}, max = {hi:?} }}\n"))
    .collect();
    let scenario = dir.join("room.toml");
    std::fs::write(&scenario, format!("{text}{room}")).unwrap();
    let (code, out, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&out_file));
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        err.contains("room.toml") && err.contains("gathered into a flat travel formation"),
        "{err}"
    );
    let passage = figure_after(&err, "the narrowest passage on the best way is about");
    assert!(passage <= 1.8 + 1e-9 && passage > 1.7, "{err}");
    assert!(!out_file.exists(), "no plan written");
}
