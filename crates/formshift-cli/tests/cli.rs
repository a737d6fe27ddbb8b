//! The command-line program end to end: exit codes, messages, output files.

mod common;
use common::{bin, example, run, scratch};

#[test]
fn plan_writes_plan_csv_and_svg_and_they_verify() {
    let dir = scratch("cli", "plan");
    let (plan, csv, svg) = (dir.join("plan.json"), dir.join("traj.csv"), dir.join("pic.svg"));
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(example("square-to-line.toml"))
        .args([
            "--out",
            plan.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
            "--svg",
            svg.to_str().unwrap(),
        ])
        .args(["--samples", "11"]));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("none is real in [0, 1]"), "straight-path check reported: {out}");
    assert!(out.contains("result: PASS"), "{out}");
    let text = std::fs::read_to_string(&csv).expect("csv written");
    assert!(text.starts_with("t,agent,x,y\n"), "header");
    assert_eq!(text.lines().count(), 1 + 11 * 4, "11 samples of 4 agents");
    assert!(
        text.lines().nth(1).unwrap().starts_with("0,0,-10,-10"),
        "starts at agent 0's start: {text}"
    );
    let last = text.lines().last().unwrap();
    assert!(last.starts_with("10,3,"), "ends at t = T: {last}");
    assert!(std::fs::read_to_string(&svg).expect("svg written").contains("<svg"), "an SVG");

    let (code, out, err) = run(bin().arg("verify").arg(&plan));
    assert_eq!(code, 0, "plan verifies: {out}{err}");
    // The CSV has 11 samples: straight lines between them cut corners but still avoid collisions.
    let (code, out, err) = run(bin().arg("verify").arg(&csv).args([
        "--scenario",
        example("square-to-line.toml").to_str().unwrap(),
        "--goal-tolerance",
        "1e-6",
    ]));
    assert_eq!(code, 0, "csv verifies: {out}{err}");
    assert!(out.contains("straight lines between samples"), "{out}");

    let (code, out, err) = run(bin().arg("agent").arg(&plan).args(["--index", "2"]));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("largest distance from the centralised plan"), "{out}");
    let (code, _, err) = run(bin().arg("agent").arg(&plan).args(["--index", "9"]));
    assert_eq!(code, 2, "bad index is bad input");
    assert!(err.contains("--index") && err.contains("out of range"), "{err}");
}

#[test]
fn straight_path_through_the_discriminant_is_refused_without_output() {
    let dir = scratch("cli", "refuse");
    let plan = dir.join("plan.json");
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(example("axis-swap-straight.toml"))
        .args(["--out", plan.to_str().unwrap()]));
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        err.contains("s = 0.500000") && err.contains("(0.000000, 0.000000)"),
        "says where: {err}"
    );
    assert!(!plan.exists(), "no output file");
}

#[test]
fn bad_input_names_file_key_and_agent_and_writes_nothing() {
    let dir = scratch("cli", "bad");
    let cases = [
        (
            "dup.toml",
            "method = \"homotopy\"\nduration = 1.0\n[agents]\nstart = [[0, 0], [1, 0], [0, 0]]\ngoal = [[5, 5], [6, 5], [7, 5]]\n",
            "agents.start[2]",
        ),
        (
            "count.toml",
            "method = \"homotopy\"\nduration = 1.0\n[agents]\nstart = [[0, 0], [1, 0]]\ngoal = [[5, 5]]\n",
            "agents.goal",
        ),
        (
            "nan.toml",
            "method = \"homotopy\"\nduration = 1.0\n[agents]\nstart = [[0, 0], [1, nan]]\ngoal = [[5, 5], [6, 6]]\n",
            "agents.start[1]",
        ),
        (
            "dim.toml",
            "method = \"homotopy\"\nduration = 1.0\n[agents]\nstart = [[0, 0, 1, 2], [1, 0, 1, 2]]\ngoal = [[5, 5, 1, 2], [6, 6, 1, 2]]\n",
            "agents.start[0]",
        ),
        (
            "neg.toml",
            "method = \"homotopy\"\nduration = -1.0\n[agents]\nstart = [[0, 0]]\ngoal = [[5, 5]]\n",
            "duration",
        ),
        (
            "key.toml",
            "method = \"homotopy\"\nduration = 1.0\nspeed = 2\n[agents]\nstart = [[0, 0]]\ngoal = [[5, 5]]\n",
            "speed",
        ),
        (
            "method.toml",
            "method = \"magic\"\nduration = 1.0\n[agents]\nstart = [[0, 0]]\ngoal = [[5, 5]]\n",
            "method",
        ),
        ("broken.toml", "method = \"homotopy\nduration = 1.0\n", "malformed TOML"),
        ("broken.json", "{\"method\": \"homotopy\", ", "malformed JSON"),
    ];
    for (file, text, key) in cases {
        let path = dir.join(file);
        std::fs::write(&path, text).expect("write case");
        let out_file = dir.join(format!("{file}.plan.json"));
        let (code, out, err) = run(bin().arg("plan").arg(&path).args(["--out", out_file.to_str().unwrap()]));
        assert_eq!(code, 2, "{file}: {out}{err}");
        assert!(err.contains(file) && err.contains(key), "{file}: names file and {key}: {err}");
        assert!(!out_file.exists(), "{file}: no output");
        assert!(!err.contains("panicked"), "{file}: no panic");
    }
    let (code, _, err) = run(bin().arg("plan").arg(dir.join("missing.toml")));
    assert_eq!(code, 2, "unreadable file");
    assert!(err.contains("missing.toml") && err.contains("cannot read"), "{err}");
    let (code, _, err) = run(bin().arg("verify").arg(dir.join("dup.toml")));
    assert_eq!(code, 2, "a scenario is not a trajectory CSV: {err}");
}

#[test]
fn verify_catches_a_collision_between_samples_in_a_foreign_csv() {
    let dir = scratch("cli", "foreign");
    let csv = dir.join("swap.csv");
    // Two agents swap places through the same point between t = 0 and t = 2.
    std::fs::write(&csv, "t,agent,x,y\n0,0,-1,0\n0,1,1,0\n2,0,1,0\n2,1,-1,0\n").expect("write");
    let (code, out, err) = run(bin().arg("verify").arg(&csv));
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("FAIL") && err.contains("separation"), "{out}{err}");
}

#[test]
fn json_summary_is_machine_readable() {
    let (code, out, err) = run(bin().arg("plan").arg(example("arbitrary-to-circle.toml")).arg("--json"));
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("valid JSON");
    assert_eq!(v["agents"], 8, "agent count");
    assert!(v["verification"]["separation"]["min"].as_f64().expect("number") > 0.0, "separation");
    assert!(v["homotopy"]["chosen"]["length"].as_f64().expect("number") > 0.0, "length");
}

#[test]
fn agent_csv_uses_the_agents_own_index() {
    let dir = scratch("cli", "agentcsv");
    let plan = dir.join("plan.json");
    let (code, _, err) = run(bin()
        .arg("plan")
        .arg(example("square-to-line.toml"))
        .args(["--out", plan.to_str().unwrap()]));
    assert_eq!(code, 0, "{err}");
    let csv = dir.join("agent.csv");
    let (code, out, err) = run(bin()
        .arg("agent")
        .arg(&plan)
        .args(["--index", "3", "--samples", "5", "--csv", csv.to_str().unwrap()]));
    assert_eq!(code, 0, "{out}{err}");
    let text = std::fs::read_to_string(&csv).expect("written");
    assert_eq!(text.lines().count(), 6, "header and five samples");
    assert!(
        text.lines().skip(1).all(|l| l.split(',').nth(1) == Some("3")),
        "agent column is 3: {text}"
    );
    assert!(
        text.lines().nth(1).unwrap().ends_with(",10,10"),
        "starts at agent 3's start: {text}"
    );
}

#[test]
fn continuum_3d_plan_is_small_verifies_and_serves_agents() {
    let dir = scratch("cli", "continuum");
    let (plan, csv, svg) = (dir.join("plan.json"), dir.join("traj.csv"), dir.join("pic.svg"));
    let scenario = example("continuum-block-3d.toml");
    let (code, out, err) = run(bin().arg("plan").arg(&scenario).args([
        "--out",
        plan.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
        "--samples",
        "5",
    ]));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("planner and verifier agree"), "{out}");
    let text = std::fs::read_to_string(&csv).expect("csv");
    assert!(text.starts_with("t,agent,x,y,z\n"), "3-D header");
    assert_eq!(text.lines().count(), 1 + 5 * 27, "5 samples of 27 agents");
    let plan_text = std::fs::read_to_string(&plan).expect("plan");
    assert!(!plan_text.contains("\"start\""), "no per-agent data in a continuum plan");
    assert!(plan_text.len() < 12_000, "small: {} bytes", plan_text.len());
    // The verifier needs the formation: without it, a clear bad-input error.
    let (code, _, err) = run(bin().arg("verify").arg(&plan));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--scenario"), "{err}");
    let (code, out, err) = run(bin().arg("verify").arg(&plan).arg("--scenario").arg(&scenario));
    assert_eq!(code, 0, "{out}{err}");
    // An agent from its own start alone, and by index from the scenario: same last row.
    let last = text.lines().last().unwrap().to_string();
    let mine = dir.join("mine.csv");
    let (code, out, err) = run(bin()
        .arg("agent")
        .arg(&plan)
        .args(["--index", "26", "--scenario"])
        .arg(&scenario)
        .args(["--csv", mine.to_str().unwrap(), "--samples", "5"]));
    assert_eq!(code, 0, "{out}{err}");
    assert_eq!(
        std::fs::read_to_string(&mine).unwrap().lines().last().unwrap(),
        last,
        "same end as the plan's CSV"
    );
    let (code, out, err) = run(bin().arg("agent").arg(&plan).args(["--start", "4,4,4"]));
    assert_eq!(code, 0, "{out}{err}");
    let (code, _, err) = run(bin().arg("agent").arg(&plan).args(["--start", "4,4"]));
    assert_eq!(code, 2, "wrong dimension: {err}");
}

#[test]
fn continuum_refusals_exit_1_with_the_reason_and_no_output() {
    let dir = scratch("cli", "continuum-refusals");
    let out_file = dir.join("plan.json");
    let (code, _, err) = run(bin()
        .arg("plan")
        .arg(example("continuum-quadratic-too-long.toml"))
        .args(["--out", out_file.to_str().unwrap()]));
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("3.357"), "names the exact largest T: {err}");
    assert!(!out_file.exists(), "no output");
    let mirror = dir.join("mirror.toml");
    std::fs::write(
        &mirror,
        "method = \"continuum\"\nduration = 2.0\n[agents]\nstart = [[0,0],[1,0],[0,1]]\n[continuum.transform]\nmatrix = [[-1,0],[0,1]]\ntranslation = [0,0]\n",
    )
    .unwrap();
    let (code, _, err) = run(bin().arg("plan").arg(&mirror).args(["--out", out_file.to_str().unwrap()]));
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("mirror image") && err.contains("homotopy"), "{err}");
    assert!(!out_file.exists(), "no output");
    // Discs that the plan would make touch: exit 1 with the largest admissible radius.
    let text = std::fs::read_to_string(example("continuum-square-to-rectangle.toml")).unwrap();
    let fat = dir.join("fat.toml");
    std::fs::write(&fat, text.replace("[agents]", "[agents]\nradius = 0.45")).unwrap();
    let (code, _, err) = run(bin().arg("plan").arg(&fat).args(["--out", out_file.to_str().unwrap()]));
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("would touch") && err.contains("0.423840"), "{err}");
    assert!(!out_file.exists(), "no output");
    let bent = dir.join("bent.toml");
    std::fs::write(
        &bent,
        "method = \"continuum\"\nduration = 2.0\n[agents]\nstart = [[0,0],[1,0],[0,1],[1,1]]\ngoal = [[0,0],[2,0],[0,2],[2,2.5]]\n",
    )
    .unwrap();
    let (code, _, err) = run(bin().arg("plan").arg(&bent));
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("not an affine image") && err.contains("misses agent") && err.contains("homotopy"),
        "{err}"
    );
}

#[test]
fn continuum_bad_input_names_file_key_and_agent() {
    let dir = scratch("cli", "continuum-bad");
    let cases = [
        ("start = [[0,0,0],[1,0,0],[0,1]]", "agents.start[2]"),
        ("start = [[0,0],[1,0],[0,1]]\ngoal = [[0,0],[1,0]]", "agents.goal"),
        ("start = [[0,0],[1,0],[0,1]]\n[continuum]\nmap = \"bent\"", "continuum"),
        ("start = [[0,0],[1,0],[0,1]]\n[continuum]\nmap = \"quadratic\"\n[continuum.transform]\nmatrix = [[1,0],[0,1]]\ntranslation = [1,1]", "continuum.accel_bound"),
        ("start = [[0,0],[1,0],[0,1]]\n[continuum.transform]\nmatrix = [[1,0],[0,1]]\ntranslation = [1,1,1]", "continuum.transform.translation"),
        ("start = [[0,0],[1,0],[0,1]]\n[continuum.box]\ncenter = [0,0]\nsides = [1,-1]", "continuum.box.sides"),
    ];
    for (i, (agents, key)) in cases.iter().enumerate() {
        let file = dir.join(format!("bad{i}.toml"));
        std::fs::write(&file, format!("method = \"continuum\"\nduration = 2.0\n[agents]\n{agents}\n")).unwrap();
        let (code, _, err) = run(bin().arg("plan").arg(&file));
        assert_eq!(code, 2, "case {i}: {err}");
        assert!(err.contains(&format!("bad{i}.toml: {key}")), "case {i} names {key}: {err}");
    }
}

#[test]
fn limits_give_the_time_optimal_law_or_the_minimum_duration() {
    let dir = scratch("cli", "limits");
    let (code, out, err) = run(bin().arg("plan").arg(example("square-to-circle-limits.toml")).arg("--json"));
    assert_eq!(code, 0, "{out}{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    let report = &v["verification"];
    assert!(
        report["speed"]["bound"].as_f64().unwrap() <= 2.0 * (1.0 + 1e-6),
        "speed within the limit: {report}"
    );
    assert!(
        report["acceleration"]["bound"].as_f64().unwrap() <= 1.0 * (1.0 + 1e-6),
        "accel within the limit"
    );
    let minimum = report["duration"].as_f64().unwrap();
    // A duration below the minimum: exit 1 naming the minimum, no output.
    let text = std::fs::read_to_string(example("square-to-circle-limits.toml")).unwrap();
    let short = dir.join("short.toml");
    std::fs::write(
        &short,
        text.replace("[limits]", &format!("duration = {}\n\n[limits]", 0.5 * minimum)),
    )
    .unwrap();
    let out_file = dir.join("plan.json");
    let (code, _, err) = run(bin().arg("plan").arg(&short).args(["--out", out_file.to_str().unwrap()]));
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("fastest admissible law takes"), "{err}");
    assert!(!out_file.exists(), "no output");
    // A longer duration is met.
    let long = dir.join("long.toml");
    std::fs::write(
        &long,
        text.replace("[limits]", &format!("duration = {}\n\n[limits]", 2.0 * minimum)),
    )
    .unwrap();
    let (code, out, err) = run(bin().arg("plan").arg(&long));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("slowed to the requested duration"), "{out}");
    // Bad limits: exit 2 naming the key.
    for (from, to, key) in [
        ("max_speed = 2.0", "max_speed = -1.0", "limits.max_speed"),
        ("max_accel = 1.0", "max_accel = 0.0", "limits.max_accel"),
    ] {
        let file = dir.join("bad.toml");
        std::fs::write(&file, text.replace(from, to)).unwrap();
        let (code, _, err) = run(bin().arg("plan").arg(&file));
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(key), "{key}: {err}");
    }
}

#[test]
fn track_recovers_initial_errors_and_writes_csv_and_svg() {
    let dir = scratch("cli", "track");
    let plan = dir.join("plan.json");
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(example("unicycles-square-to-circle.toml"))
        .args(["--out", plan.to_str().unwrap()]));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("frame: centroid"), "the translation is split off: {out}");
    let (csv, svg) = (dir.join("tracked.csv"), dir.join("tracked.svg"));
    let (code, out, err) = run(bin().arg("track").arg(&plan).args([
        "--initial-error",
        "1,-1,0.5",
        "--csv",
        csv.to_str().unwrap(),
        "--samples",
        "51",
        "--svg",
        svg.to_str().unwrap(),
        "--json",
    ]));
    assert_eq!(code, 0, "{out}{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    let t = &v["tracking"];
    let quarters: Vec<f64> = t["max_error_by_quarter"]
        .as_array()
        .expect("quarters")
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!((quarters[0] - 2f64.sqrt()).abs() < 1e-9, "starts 1.414 off: {quarters:?}");
    assert!(
        quarters[3] < 1e-3 && quarters[3] < quarters[2] && quarters[2] < quarters[1],
        "decays: {quarters:?}"
    );
    assert!(t["final_position_error"]["value"].as_f64().unwrap() < 1e-3, "{t}");
    let tracked = t["verification"]["separation"]["min"].as_f64().unwrap();
    let planned = v["plan_separation"].as_f64().unwrap();
    assert!(tracked > 0.9 * planned, "no collision: {tracked} vs the plan's {planned}");
    let text = std::fs::read_to_string(&csv).expect("csv written");
    assert!(text.starts_with("t,agent,x,y\n"), "header");
    assert_eq!(text.lines().count(), 1 + 51 * 8, "51 samples of 8 robots");
    assert!(
        text.lines().nth(1).unwrap().starts_with("0,0,-9,-11"),
        "starts off by (1, -1): {}",
        text.lines().nth(1).unwrap()
    );
    let picture = std::fs::read_to_string(&svg).expect("svg written");
    assert!(
        picture.contains("stroke-dasharray") && picture.contains("<polygon"),
        "plan dashed, robots drawn"
    );
    // The tracked CSV is held to the verifier's standard like any other tool's.
    let (code, out, err) = run(bin().arg("verify").arg(&csv).args([
        "--scenario",
        example("unicycles-square-to-circle.toml").to_str().unwrap(),
        "--goal-tolerance",
        "1e-3",
    ]));
    assert_eq!(code, 0, "tracked csv verifies: {out}{err}");
}

#[test]
fn track_continuum_plans_need_their_scenario_and_collisions_exit_1() {
    let dir = scratch("cli", "track-continuum");
    let scenario = example("unicycles-square-to-rectangle.toml");
    let plan = dir.join("plan.json");
    let (code, out, err) = run(bin().arg("plan").arg(&scenario).args(["--out", plan.to_str().unwrap()]));
    assert_eq!(code, 0, "{out}{err}");
    let (code, _, err) = run(bin().arg("track").arg(&plan));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--scenario"), "{err}");
    let (code, out, err) = run(bin()
        .arg("track")
        .arg(&plan)
        .arg("--scenario")
        .arg(&scenario)
        .args(["--initial-error", "0.3,0.3,-0.4"]));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("final pose error"), "{out}");
    // Discs that barely fit the plan, and robots that hardly correct a heading error:
    // they collide, exit 1 with the figures and write nothing.
    let text = std::fs::read_to_string(&scenario).unwrap();
    let tight = dir.join("tight.toml");
    std::fs::write(&tight, text.replace("start = ", "radius = 0.84\nstart = ")).unwrap();
    let tight_plan = dir.join("tight.json");
    let (code, out, err) = run(bin().arg("plan").arg(&tight).args(["--out", tight_plan.to_str().unwrap()]));
    assert_eq!(code, 0, "{out}{err}");
    let csv = dir.join("tracked.csv");
    let (code, _, err) = run(bin().arg("track").arg(&tight_plan).arg("--scenario").arg(&tight).args([
        "--gains",
        "0.001,0.0001,0.001",
        "--initial-error",
        "0,0,0.5",
        "--csv",
        csv.to_str().unwrap(),
    ]));
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("come within") && err.contains("radius 0.84"), "{err}");
    assert!(!csv.exists(), "no output");
}

#[test]
fn track_bad_input_exits_2_and_writes_nothing() {
    let dir = scratch("cli", "track-bad");
    let plan = dir.join("plan.json");
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(example("square-to-line.toml"))
        .args(["--out", plan.to_str().unwrap()]));
    assert_eq!(code, 0, "{out}{err}");
    let csv = dir.join("tracked.csv");
    for (args, needle) in [
        (vec!["--gains", "1,0,1"], "--gains: K_y must be positive"),
        (vec!["--gains", "-1,1,1"], "--gains: K_x must be positive"),
        (vec!["--gains", "1,2"], "--gains: expected three finite numbers"),
        (vec!["--initial-error", "1,nan,0"], "--initial-error"),
        (vec!["--max-speed", "0"], "--max-speed"),
        (vec!["--max-turn-rate", "-2"], "--max-turn-rate"),
        (vec!["--samples", "1"], "--samples"),
        (vec!["--steps", "0"], "--steps"),
        (vec!["--gains", "1e300,1e300,1e300"], "too fast for a fixed step"),
        (vec!["--initial-error", "1e300,0,0"], "--initial-error: the initial position error"),
    ] {
        let (code, _, err) = run(bin().arg("track").arg(&plan).args(&args).args(["--csv", csv.to_str().unwrap()]));
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?} names {needle}: {err}");
        assert!(!csv.exists(), "{args:?}: no output");
    }
    // Stiff gains with too few steps: the simulation diverges, exit 1, no output.
    let (code, _, err) =
        run(bin()
            .arg("track")
            .arg(&plan)
            .args(["--gains", "1e3,1e3,1e3", "--steps", "100", "--csv", csv.to_str().unwrap()]));
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("diverged") && err.contains("--steps"), "{err}");
    assert!(!csv.exists(), "no output");
    let missing = dir.join("missing.json");
    let (code, _, err) = run(bin().arg("track").arg(&missing));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("missing.json: cannot read"), "{err}");
    let not_a_plan = dir.join("scenario.json");
    std::fs::write(&not_a_plan, "{\"format\": \"something else\"}").unwrap();
    let (code, _, err) = run(bin().arg("track").arg(&not_a_plan));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("scenario.json"), "{err}");
    // A 3-D plan: unicycles drive in the plane.
    let plan3 = dir.join("plan3.json");
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(example("continuum-block-3d.toml"))
        .args(["--out", plan3.to_str().unwrap()]));
    assert_eq!(code, 0, "{out}{err}");
    let (code, _, err) = run(bin()
        .arg("track")
        .arg(&plan3)
        .arg("--scenario")
        .arg(example("continuum-block-3d.toml")));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("dimension") && err.contains("3-D"), "{err}");
}

/// A reader that goes away (`formshift plan … | head -1`) ends the program quietly with
/// the status of SIGPIPE, not with a panic and a backtrace.
#[test]
fn a_closed_stdout_ends_quietly() {
    let mut child = bin()
        .arg("plan")
        .arg(example("square-to-line.toml"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("starts");
    drop(child.stdout.take());
    let output = child.wait_with_output().expect("ends");
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(141), "SIGPIPE's status; stderr: {err}");
    assert!(!err.contains("panicked"), "no panic: {err}");
}

/// 150 agents (tracked one root at a time): an agent that reads the plan file and
/// reruns its own root's tracking lands exactly on the plan's knots (the file's numbers
/// are read back exactly).
#[test]
fn a_per_root_agent_reproduces_the_plan_file_exactly() {
    let dir = scratch("cli", "perroot");
    let (scenario, plan) = (dir.join("s.toml"), dir.join("plan.json"));
    let mut state = 99u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let start: Vec<String> = (0..150).map(|_| format!("[{}, {}]", 12.0 * next(), 12.0 * next())).collect();
    let goal: Vec<String> = (0..150).map(|k| format!("[{}, {}]", k % 15, k / 15)).collect();
    let text = format!(
        "name = \"random to grid 150\"\nmethod = \"homotopy\"\nduration = 30.0\n[agents]\nstart = [{}]\ngoal = [{}]\n[homotopy]\ngamma = [0.0, 1.0]\n",
        start.join(", "),
        goal.join(", ")
    );
    std::fs::write(&scenario, text).expect("scenario written");
    let (code, out, err) = run(bin().arg("plan").arg(&scenario).args(["--out", plan.to_str().unwrap()]));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("each root on its own"), "150 agents are tracked per root: {out}");
    for index in ["0", "77", "149"] {
        let (code, out, err) = run(bin().arg("agent").arg(&plan).args(["--index", index]));
        assert_eq!(code, 0, "{out}{err}");
        assert!(out.contains("tracked again step by step"), "{out}");
        assert!(
            out.contains("largest distance from the centralised plan at the knots: 0.000e0"),
            "agent {index} lands exactly on the plan: {out}"
        );
    }
}
