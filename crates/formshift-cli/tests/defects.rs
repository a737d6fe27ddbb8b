//! One regression test for each defect a hostile tester found: malformed plan files,
//! CSVs and scenarios, outputs that collide, and sizes that would run for days. Each
//! must end with exit 2 and a message naming the file and the key, never a panic,
//! never `PASS`, never a file left behind.

mod common;
use common::{bin, example, run, scratch};

use serde_json::{json, Value};
use std::path::Path;

/// A plan of the text's square → line example, as JSON.
fn square_plan(dir: &Path) -> Value {
    let plan = dir.join("square.json");
    let (code, out, err) = run(bin().arg("plan").arg(example("square-to-line.toml")).arg("--out").arg(&plan));
    assert_eq!(code, 0, "{out}{err}");
    serde_json::from_str(&std::fs::read_to_string(plan).expect("plan")).expect("json")
}

/// Writes `plan` and checks that verify, agent and track all refuse it with exit 2,
/// naming the file and `key`.
fn refused_by_every_reader(dir: &Path, name: &str, plan: &Value, key: &str) {
    let file = dir.join(name);
    std::fs::write(&file, serde_json::to_string(plan).expect("json")).expect("write");
    for args in [vec!["verify"], vec!["agent", "--index", "0"], vec!["track"]] {
        let (code, out, err) = run(bin().args(&args[..1]).arg(&file).args(&args[1..]));
        assert_eq!(code, 2, "{name}, {}: {out}{err}", args[0]);
        assert!(
            err.contains(name) && err.contains(key),
            "{name}, {}: names the file and {key}: {err}",
            args[0]
        );
        assert!(!out.contains("PASS"), "{name}: never PASS: {out}");
    }
}

#[test]
fn huge_csv_coordinates_are_bad_input_not_a_panic() {
    let dir = scratch("defects", "huge");
    for (x, key) in [("1e160", "x = 1e160"), ("1e308", "x = 1e308"), ("-1e200", "x = -1e200")] {
        let csv = dir.join("huge.csv");
        std::fs::write(&csv, format!("t,agent,x,y\n0,0,{x},0\n0,1,0,0\n1,0,{x},1\n1,1,0,1\n")).expect("write");
        let (code, out, err) = run(bin().arg("verify").arg(&csv));
        assert_eq!(code, 2, "{x}: {out}{err}");
        assert!(err.contains("huge.csv") && err.contains("line 2") && err.contains(key), "{err}");
    }
    // A huge agent index neither overflows nor loops over every index below it.
    let csv = dir.join("index.csv");
    std::fs::write(&csv, "t,agent,x,y\n0,0,0,0\n0,18446744073709551615,1,0\n1,0,0,1\n1,1,1,1\n").expect("write");
    let (code, _, err) = run(bin().arg("verify").arg(&csv));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("line 3") && err.contains("agent 18446744073709551615"), "{err}");
}

#[test]
fn malformed_time_laws_are_refused_by_every_reader() {
    let dir = scratch("defects", "laws");
    let plan = square_plan(&dir);
    let mut empty = plan.clone();
    empty["time_law"] = json!({"kind": "tabulated", "s": [], "t": [], "rate": [], "duration": 10.0});
    refused_by_every_reader(&dir, "empty.json", &empty, "tabulated profile");
    // Knots that do not agree with the rates: s(t) would jump, unseen by the bounds.
    let mut jump = plan.clone();
    jump["time_law"] = json!({"kind": "tabulated", "s": [0.0, 0.5, 1.0], "t": [0.0, 1.0, 2.0], "rate": [0.0, 0.1, 0.0], "duration": 10.0});
    refused_by_every_reader(&dir, "jump.json", &jump, "s(t) would jump");
    for exponent in [0.0, -2.0, 1.5, 1e300] {
        let mut power = plan.clone();
        power["time_law"] = json!({"kind": "power", "exponent": exponent, "duration": 10.0});
        refused_by_every_reader(&dir, "power.json", &power, "exponent");
    }
    for duration in [0.0, -1.0, 1e-300, 1e300] {
        let mut short = plan.clone();
        short["time_law"]["duration"] = json!(duration);
        refused_by_every_reader(&dir, "duration.json", &short, "duration");
    }
}

#[test]
fn malformed_plan_sections_are_refused_by_every_reader() {
    let dir = scratch("defects", "sections");
    let plan = square_plan(&dir);
    let mut method = plan.clone();
    method["method"] = json!("teleport");
    refused_by_every_reader(&dir, "method.json", &method, "method");
    let mut knots = plan.clone();
    knots["path"]["knots"][3] = json!(0.0);
    refused_by_every_reader(&dir, "knots.json", &knots, "knots");
    let mut short = plan.clone();
    short["path"]["positions"].as_array_mut().expect("array").pop();
    refused_by_every_reader(&dir, "positions.json", &short, "positions");
    let mut goal_of = plan.clone();
    goal_of["goal_of"] = json!([0, 0, 1, 2]);
    refused_by_every_reader(&dir, "assignment.json", &goal_of, "goal_of[1]");
    let mut factors = plan.clone();
    factors["homotopy"]["speed_factors"].as_array_mut().expect("array").pop();
    refused_by_every_reader(&dir, "factors.json", &factors, "homotopy.speed_factors");
    let mut moved = plan.clone();
    moved["path"]["positions"][0] = json!([1e5, 0.0]);
    refused_by_every_reader(&dir, "moved.json", &moved, "path.positions");
}

#[test]
fn degenerate_scenarios_plan_with_finite_figures_that_every_reader_takes() {
    let dir = scratch("defects", "degenerate");
    let cases = [
        ("one.toml", "[[0.0, 0.0]]", "[[5.0, 5.0]]"),
        (
            "same.toml",
            "[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]",
            "[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]",
        ),
        (
            "swap.toml",
            "[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]",
            "[[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]]",
        ),
        ("shift.toml", "[[0.0, 0.0], [1.0, 0.0]]", "[[0.0, 3.0], [1.0, 3.0]]"),
    ];
    for (name, start, goal) in cases {
        let scenario = dir.join(name);
        std::fs::write(
            &scenario,
            format!("method = \"homotopy\"\nduration = 10.0\n[agents]\nstart = {start}\ngoal = {goal}\n"),
        )
        .expect("write");
        let plan = dir.join(format!("{name}.json"));
        let (code, out, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&plan));
        assert_eq!(code, 0, "{name}: {out}{err}");
        assert!(!out.contains("NaN") && !out.contains("inf"), "{name}: finite figures: {out}");
        let text = std::fs::read_to_string(&plan).expect("plan");
        assert!(!text.contains("NaN"), "{name}: no NaN in the plan");
        for args in [vec!["verify"], vec!["agent", "--index", "0"], vec!["track"]] {
            let (code, out, err) = run(bin().args(&args[..1]).arg(&plan).args(&args[1..]));
            assert_eq!(code, 0, "{name}, {}: {out}{err}", args[0]);
        }
    }
    let tiny = dir.join("tiny.toml");
    std::fs::write(
        &tiny,
        "method = \"homotopy\"\nduration = 1e-300\n[agents]\nstart = [[0.0, 0.0], [1.0, 0.0]]\ngoal = [[0.0, 3.0], [2.0, 3.0]]\n",
    )
    .expect("write");
    let (code, _, err) = run(bin().arg("plan").arg(&tiny).arg("--out").arg(dir.join("tiny.json")));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("tiny.toml: duration") && err.contains("1e-300"), "{err}");
    assert!(!dir.join("tiny.json").exists(), "no plan written");
}

#[test]
fn outputs_on_one_file_or_on_an_input_are_refused_before_any_work() {
    let dir = scratch("defects", "outputs");
    let x = dir.join("x.out");
    let scenario = example("square-to-line.toml");
    let x_arg = x.to_str().expect("utf-8");
    for pair in [["--out", "--csv"], ["--csv", "--svg"], ["--out", "--svg"]] {
        let (code, _, err) = run(bin().arg("plan").arg(&scenario).args([pair[0], x_arg, pair[1], x_arg]));
        assert_eq!(code, 2, "{pair:?}: {err}");
        assert!(err.contains("same file") && err.contains(pair[1]), "{pair:?}: {err}");
        assert!(!x.exists(), "{pair:?}: nothing written");
    }
    // The same file by another name.
    let other = dir.join(".").join("x.out");
    let (code, _, err) = run(bin().arg("plan").arg(&scenario).args(["--out", x_arg, "--csv"]).arg(&other));
    assert_eq!(code, 2, "{err}");
    let copy = dir.join("s.toml");
    std::fs::copy(&scenario, &copy).expect("copy");
    let before = std::fs::read(&copy).expect("read");
    let (code, _, err) = run(bin().arg("plan").arg(&copy).arg("--out").arg(&copy));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("same file as the input"), "{err}");
    assert_eq!(std::fs::read(&copy).expect("read"), before, "the scenario is untouched");
    let plan = dir.join("plan.json");
    let (code, _, err) = run(bin()
        .arg("plan")
        .arg(example("unicycles-square-to-circle.toml"))
        .arg("--out")
        .arg(&plan));
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run(bin().arg("track").arg(&plan).args(["--csv", x_arg, "--svg", x_arg]));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("same file") && !x.exists(), "{err}");
    let (code, _, err) = run(bin().arg("agent").arg(&plan).args(["--index", "0", "--csv"]).arg(&plan));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("same file as the input"), "{err}");
    let (code, _, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(dir.join("missing/plan.json")));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cannot write there"), "{err}");
    // No temporary file is left behind by any of these.
    let left: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".formshift-tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

#[test]
fn sizes_that_would_run_for_days_are_refused_up_front_with_an_estimate() {
    let dir = scratch("defects", "sizes");
    let scenario = example("square-to-line.toml");
    let (code, _, err) = run(bin()
        .arg("plan")
        .arg(&scenario)
        .args(["--samples", "4000000000", "--csv"])
        .arg(dir.join("t.csv")));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--samples") && err.contains("GB"), "{err}");
    let plan = dir.join("plan.json");
    let (code, _, err) = run(bin()
        .arg("plan")
        .arg(example("unicycles-square-to-circle.toml"))
        .arg("--out")
        .arg(&plan));
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run(bin().arg("track").arg(&plan).args(["--steps", "100000000000"]));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--steps") && err.contains("hours"), "{err}");
    let big = dir.join("big.json");
    let (code, _, err) = run(bin().arg("plan").arg(example("grid-to-circle-100.toml")).arg("--out").arg(&big));
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run(bin().arg("track").arg(&big).args(["--steps", "9000000"]));
    assert_eq!(code, 2, "100 robots × 9e6 steps is too much work: {err}");
    assert!(err.contains("robot-steps") && err.contains("minutes"), "{err}");
}

#[test]
fn start_discs_exactly_touching_are_bad_input() {
    let dir = scratch("defects", "touch");
    let scenario = dir.join("touch.toml");
    std::fs::write(
        &scenario,
        "method = \"homotopy\"\nduration = 10.0\n[agents]\nradius = 0.5\nstart = [[0.0, 0.0], [1.0, 0.0]]\ngoal = [[0.0, 3.0], [3.0, 3.0]]\n",
    )
    .expect("write");
    let (code, _, err) = run(bin().arg("plan").arg(&scenario));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("touch.toml: agents.start[1]") && err.contains("touch"), "{err}");
}

#[test]
fn type_errors_name_their_key() {
    let dir = scratch("defects", "keys");
    let base = std::fs::read_to_string(example("square-to-line.toml")).expect("example");
    let cases = [
        (base.replace("duration = 10.0", "duration = \"10\""), "duration", "invalid type"),
        (
            base.replace("[homotopy]", "[homotopy]\ncandidates = -3"),
            "homotopy.candidates",
            "-3",
        ),
        (base.replace("gamma = \"straight\"", "gamma = 2.0"), "homotopy.gamma", "got 2.0"),
        (base.replace("duration = 10.0", "duration = 1e300"), "duration", "1e300"),
        (base.replace("[agents]", "[agents]\nradius = 1e300"), "agents.start[1]", "1e300"),
        (base.replace("[-10.0, -10.0]", "[-10.0, \"a\"]"), "agents.start[0]", "invalid type"),
    ];
    for (i, (text, key, detail)) in cases.iter().enumerate() {
        assert_ne!(text, &base, "case {i} changes the example");
        let scenario = dir.join(format!("case{i}.toml"));
        std::fs::write(&scenario, text).expect("write");
        let (code, _, err) = run(bin().arg("plan").arg(&scenario));
        assert_eq!(code, 2, "case {i}: {err}");
        assert!(err.contains(&format!("case{i}.toml: {key}")), "case {i}: names {key}: {err}");
        assert!(err.contains(detail), "case {i}: says {detail}: {err}");
        assert!(!err.contains("untagged") && err.len() < 400, "case {i}: a short message: {err}");
    }
}

#[test]
fn exit_1_refusals_name_the_file() {
    let dir = scratch("defects", "exit1");
    let plan = dir.join("plan.json");
    let (code, _, err) = run(bin().arg("plan").arg(example("square-to-line.toml")).arg("--out").arg(&plan));
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = run(bin().arg("verify").arg(&plan).args(["--radius", "50"]));
    assert_eq!(code, 1, "{out}{err}");
    assert!(err.contains("plan.json: certified separation"), "{err}");
}

/// Scenario coordinates near ±1e100 used to pass the reader and then panic the homotopy
/// planner (its path's derivatives in s exceeded the bound every reader checks). Now
/// the scenario's bound is the planners' (1e15), and the planners check it themselves.
#[test]
fn huge_scenario_coordinates_are_bad_input_not_a_panic() {
    let dir = scratch("defects", "huge-scenario");
    for method in ["homotopy", "continuum"] {
        let scenario = dir.join(format!("{method}.toml"));
        std::fs::write(
            &scenario,
            format!("method = \"{method}\"\nduration = 1.0\n[agents]\nstart = [[0, 0], [9e99, 0], [0, 9e99]]\ngoal = [[-9e99, -9e99], [9e99, 9e99], [-9e99, 9e99]]\n"),
        )
        .expect("write");
        let out_file = dir.join(format!("{method}.json"));
        let (code, out, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&out_file));
        assert_eq!(code, 2, "{method}: {out}{err}");
        assert!(
            err.contains(&format!("{method}.toml")) && err.contains("agents.start[1]") && err.contains("1e15"),
            "{err}"
        );
        assert!(!out_file.exists(), "{method}: no plan written");
    }
    let huge = [[0.0, 0.0], [9e99, 0.0], [0.0, 9e99]];
    let small = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    let refused = formshift::homotopy::plan(&small, &huge, &Default::default());
    assert!(
        matches!(
            refused,
            Err(formshift::homotopy::HomotopyError::OutOfRange {
                formation: "goal",
                index: 1,
                ..
            })
        ),
        "{refused:?}"
    );
}

/// `verify` checks the speed and acceleration limits: the plan's own (its `timing`),
/// or the scenario's for a plan or a CSV; a plan run twice as fast, or a CSV at speed
/// 10, fails against limits of 2 (exit 1, the bound and the limit named).
#[test]
fn verify_checks_speed_and_acceleration_limits() {
    let dir = scratch("defects", "limits");
    let scenario = example("square-to-circle-limits.toml");
    let plan = dir.join("plan.json");
    let (code, out, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&plan));
    assert_eq!(code, 0, "{out}{err}");
    for with_scenario in [false, true] {
        let mut cmd = bin();
        cmd.arg("verify").arg(&plan);
        if with_scenario {
            cmd.arg("--scenario").arg(&scenario);
        }
        let (code, out, err) = run(&mut cmd);
        assert_eq!(code, 0, "the plan as written keeps its limits: {out}{err}");
        assert!(out.contains("limits: speed 2 ok, acceleration 1 ok"), "{out}");
    }
    let mut fast: Value = serde_json::from_str(&std::fs::read_to_string(&plan).expect("plan")).expect("json");
    let duration = fast["time_law"]["duration"].as_f64().expect("a duration");
    fast["time_law"]["duration"] = json!(duration / 2.0);
    let fast_plan = dir.join("fast.json");
    std::fs::write(&fast_plan, serde_json::to_string(&fast).expect("json")).expect("write");
    for with_scenario in [false, true] {
        let mut cmd = bin();
        cmd.arg("verify").arg(&fast_plan);
        if with_scenario {
            cmd.arg("--scenario").arg(&scenario);
        }
        let (code, out, err) = run(&mut cmd);
        assert_eq!(code, 1, "twice as fast breaks the limits: {out}{err}");
        assert!(out.contains("EXCEEDED") && out.contains("result: FAIL"), "{out}");
        assert!(
            err.contains("fast.json") && err.contains("speed bound") && err.contains("above the limit 2"),
            "{err}"
        );
    }
    // Two agents 10 apart per second, against a scenario's limit of speed 2.
    let limited = dir.join("limited.toml");
    std::fs::write(
        &limited,
        "method = \"lines\"\nduration = 1.0\n[limits]\nmax_speed = 2.0\n[agents]\nstart = [[0, 0], [0, 5]]\ngoal = [[10, 0], [10, 5]]\n",
    )
    .expect("write");
    let csv = dir.join("fast.csv");
    std::fs::write(&csv, "t,agent,x,y\n0,0,0,0\n0,1,0,5\n1,0,10,0\n1,1,10,5\n").expect("write");
    let (code, out, err) = run(bin().arg("verify").arg(&csv).arg("--scenario").arg(&limited));
    assert_eq!(code, 1, "{out}{err}");
    assert!(err.contains("speed bound 10") && err.contains("above the limit 2"), "{err}");
}

/// `verify traj.csv --scenario s.toml` checks the scenario's agents at its radius
/// (unless --radius says otherwise), as it takes its obstacles and clearance.
#[test]
fn verify_of_a_csv_takes_the_scenarios_radius() {
    let dir = scratch("defects", "csv-radius");
    let scenario = dir.join("wide.toml");
    std::fs::write(
        &scenario,
        "method = \"lines\"\nduration = 1.0\n[agents]\nradius = 0.6\nstart = [[0, 0], [0, 2]]\ngoal = [[10, 0], [10, 2]]\n",
    )
    .expect("write");
    let csv = dir.join("close.csv");
    // They come within 1 of each other half-way.
    std::fs::write(&csv, "t,agent,x,y\n0,0,0,0\n0,1,0,2\n0.5,0,5,0\n0.5,1,5,1\n1,0,10,0\n1,1,10,2\n").expect("write");
    let (code, out, err) = run(bin().arg("verify").arg(&csv).arg("--scenario").arg(&scenario));
    assert_eq!(code, 1, "1 apart is too close for radius 0.6: {out}{err}");
    assert!(err.contains("2 × radius = 1.2"), "{err}");
    let (code, out, err) = run(bin()
        .arg("verify")
        .arg(&csv)
        .arg("--scenario")
        .arg(&scenario)
        .args(["--radius", "0.4"]));
    assert_eq!(code, 0, "--radius overrides the scenario's: {out}{err}");
}

/// `agent` refuses a plan whose shared data no longer gives its path (γ edited): its
/// own path is far from the plan's, so the file cannot be trusted (exit 2, no CSV).
#[test]
fn agent_refuses_a_plan_whose_shared_data_disagrees_with_its_path() {
    let dir = scratch("defects", "edited-gamma");
    let mut plan = square_plan(&dir);
    let gamma = plan["homotopy"]["gamma"].clone();
    plan["homotopy"]["gamma"] = json!([gamma[1].as_f64().expect("im") - 1.0, gamma[0].as_f64().expect("re") + 0.7]);
    let file = dir.join("edited.json");
    std::fs::write(&file, serde_json::to_string(&plan).expect("json")).expect("write");
    let csv = dir.join("agent.csv");
    let (code, out, err) = run(bin().arg("agent").arg(&file).args(["--index", "1", "--csv"]).arg(&csv));
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("edited.json: homotopy: agent 1") && err.contains("disagree"), "{err}");
    assert!(!csv.exists(), "no CSV from a plan that cannot be trusted");
}

/// A straight-line plan of one agent (CAPT spacing infinite, written `null`) reads back.
#[test]
fn a_straight_line_plan_of_one_agent_reads_back() {
    let dir = scratch("defects", "one-agent-lines");
    for (name, points) in [("plane", "[[0, 0]]\ngoal = [[3, 4]]"), ("space", "[[0, 0, 0]]\ngoal = [[3, 4, 5]]")] {
        let scenario = dir.join(format!("{name}.toml"));
        std::fs::write(
            &scenario,
            format!("method = \"lines\"\nduration = 2.0\n[agents]\nstart = {points}\n"),
        )
        .expect("write");
        let plan = dir.join(format!("{name}.json"));
        let (code, out, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&plan));
        assert_eq!(code, 0, "{out}{err}");
        assert!(std::fs::read_to_string(&plan).expect("plan").contains("\"spacing\": null"));
        for args in [vec!["verify"], vec!["agent", "--index", "0"]] {
            let (code, out, err) = run(bin().args(&args[..1]).arg(&plan).args(&args[1..]));
            assert_eq!(code, 0, "{name}, {}: {out}{err}", args[0]);
        }
    }
}

/// Outputs on a device are written through, never replaced by a regular file; a full
/// device is bad input (exit 2) and leaves the other outputs unwritten. The devices are
/// made in a scratch folder (as root; skipped where mknod is not allowed).
#[test]
fn outputs_on_devices_are_written_through() {
    use std::os::unix::fs::FileTypeExt;
    let dir = scratch("defects", "devices");
    let (null, full) = (dir.join("null"), dir.join("full"));
    let made = [(&null, "3"), (&full, "7")].iter().all(|(path, minor)| {
        std::process::Command::new("mknod")
            .arg(path)
            .args(["c", "1", minor])
            .status()
            .is_ok_and(|s| s.success())
    });
    if !made {
        eprintln!("mknod is not allowed here: skipped");
        return;
    }
    let scenario = example("square-to-line.toml");
    let csv = dir.join("traj.csv");
    let (code, out, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&null).arg("--csv").arg(&csv));
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        std::fs::metadata(&null).expect("there").file_type().is_char_device(),
        "still a device"
    );
    assert!(csv.exists(), "the regular output is written");
    let (code, out, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&null).arg("--csv").arg(&null));
    assert_eq!(code, 0, "a device takes several outputs: {out}{err}");
    let other = dir.join("other.csv");
    let (code, out, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&full).arg("--csv").arg(&other));
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("full: cannot write"), "{err}");
    assert!(
        std::fs::metadata(&full).expect("there").file_type().is_char_device(),
        "still a device"
    );
    assert!(!other.exists(), "nothing else written after the failure");
}

/// Far from the origin double precision is coarse (1/8 at 9·10¹⁴): a formation whose
/// gap between discs holds too few rounding units there is bad input naming the agent,
/// in every method and in 3-D, instead of a certificate that the written positions break;
/// and the verifier's bounds allow for the rounding of what it checks.
#[test]
fn coordinates_too_far_for_the_gap_are_refused_and_the_verifier_allows_for_rounding() {
    let dir = scratch("defects", "far");
    let far = 9e14;
    let square = |x: f64| format!("[[{x}, 0], [{}, 0], [{x}, 2], [{}, 2]]", x + 2.0, x + 2.0);
    let cube = |x: f64| format!("[[{x}, 0, 0], [{}, 0, 0], [{x}, 2, 0], [{x}, 0, 2]]", x + 2.0);
    for (name, method, start, goal) in [
        ("homotopy", "homotopy", square(far), square(far + 10.0)),
        ("lines", "lines", square(far), square(far + 10.0)),
        ("homotopy-3d", "homotopy", cube(1e14), cube(1e14 + 10.0)),
        ("lines-3d", "lines", cube(1e14), cube(1e14 + 10.0)),
    ] {
        let scenario = dir.join(format!("{name}.toml"));
        std::fs::write(
            &scenario,
            format!("method = \"{method}\"\nduration = 10.0\n[agents]\nradius = 0.9\nstart = {start}\ngoal = {goal}\n"),
        )
        .expect("write");
        let plan = dir.join(format!("{name}.json"));
        let (code, out, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&plan));
        assert_eq!(code, 2, "{name}: {out}{err}");
        assert!(
            err.contains(&format!("{name}.toml")) && err.contains("agents.start[") && err.contains("double precision rounds to"),
            "{name}: {err}"
        );
        assert!(!plan.exists(), "{name}: nothing written");
    }
    // The same square near the origin plans.
    let near = dir.join("near.toml");
    std::fs::write(
        &near,
        format!(
            "method = \"lines\"\nduration = 10.0\n[agents]\nradius = 0.9\nstart = {}\ngoal = {}\n",
            square(0.0),
            square(10.0)
        ),
    )
    .expect("write");
    let (code, out, err) = run(bin().arg("plan").arg(&near));
    assert_eq!(code, 0, "{out}{err}");
    // Two agents 2 apart at 9·10¹⁴ with radius 0.9: the rounding there (16 units of
    // 0.2) eats the gap, so no separation above 1.8 is certified.
    let csv = dir.join("far.csv");
    std::fs::write(
        &csv,
        format!("t,agent,x,y\n0,0,{far},0\n0,1,{},0\n1,0,{far},5\n1,1,{},5\n", far + 2.0, far + 2.0),
    )
    .expect("write");
    let (code, out, err) = run(bin().arg("verify").arg(&csv).args(["--radius", "0.9"]));
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("result: FAIL"), "{out}");
    let (code, out, err) = run(bin().arg("verify").arg(&csv).args(["--radius", "0.5"]));
    assert_eq!(code, 1, "still within the rounding allowance of 3.2: {out}{err}");
    let near_csv = dir.join("near.csv");
    std::fs::write(&near_csv, "t,agent,x,y\n0,0,0,0\n0,1,2,0\n1,0,0,5\n1,1,2,5\n").expect("write");
    let (code, out, err) = run(bin().arg("verify").arg(&near_csv).args(["--radius", "0.9"]));
    assert_eq!(code, 0, "{out}{err}");
}

/// Messages a new user met: huge numbers printed in full, a quaternion called a 4-D
/// formation, the margin reported as the radius, Rust's type names, and `track`
/// repeating the file's own (edited) separation as the plan's.
#[test]
fn messages_say_what_is_wrong_in_the_users_words() {
    let dir = scratch("defects", "messages");
    let longest = |text: &str| text.lines().map(|l| l.chars().count()).max().unwrap_or(0);
    // γ = [1e300, 1e300] plans (γ's size does not matter) and prints in exponent form.
    let huge = dir.join("huge-gamma.toml");
    std::fs::write(
        &huge,
        "method = \"homotopy\"\nduration = 10.0\n[agents]\nstart = [[0, 0], [2, 0], [0, 2]]\ngoal = [[5, 0], [7, 0], [5, 2]]\n[homotopy]\ngamma = [1e300, 1e300]\n",
    )
    .expect("write");
    let (code, out, err) = run(bin().arg("plan").arg(&huge));
    assert_eq!(code, 0, "{out}{err}");
    assert!(longest(&out) < 200 && out.contains("e300"), "{out}");
    // An agent far away on a continuum map.
    let map = dir.join("map.json");
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(example("continuum-rotate-circle.toml"))
        .arg("--out")
        .arg(&map));
    assert_eq!(code, 0, "{out}{err}");
    let (code, out, err) = run(bin().arg("agent").arg(&map).args(["--start", "1e200,0"]));
    assert!(longest(&out) < 200 && longest(&err) < 300, "exit {code}: {out}{err}");
    // Samples 1e-300 s apart: the time in exponent form.
    let tiny = dir.join("tiny-step.csv");
    std::fs::write(&tiny, "t,agent,x,y\n0,0,0,0\n0,1,1,0\n1e-300,0,0,0\n1e-300,1,1,0\n").expect("write");
    let (code, _, err) = run(bin().arg("verify").arg(&tiny));
    assert_eq!(code, 2, "{err}");
    assert!(longest(&err) < 200 && err.contains("time 1e-300 is less than"), "{err}");
    // A 3-number quaternion in 3-D.
    let quaternion = dir.join("quaternion.toml");
    std::fs::write(
        &quaternion,
        "method = \"continuum\"\nduration = 2.0\n[agents]\nstart = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]\n[continuum.box]\ncenter = [5, 5, 5]\nsides = [2, 2, 2]\nquaternion = [1, 0, 0]\n",
    )
    .expect("write");
    let (code, _, err) = run(bin().arg("plan").arg(&quaternion));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("quaternion: must have 4 entries [w, x, y, z], got 3") && !err.contains("4-D"),
        "{err}"
    );
    // A margin that the pair's distance does not hold, with the radius that alone would.
    let margin = dir.join("margin.toml");
    std::fs::write(
        &margin,
        "method = \"lines\"\nduration = 2.0\n[agents]\nradius = 0.4\nmargin = 0.5\nstart = [[0, 0], [1, 0]]\ngoal = [[0, 5], [1, 5]]\n",
    )
    .expect("write");
    let (code, _, err) = run(bin().arg("plan").arg(&margin));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("agents.margin") && err.contains("radius 0.4, margin 0.5"), "{err}");
    // A fraction where a count belongs.
    let samples = dir.join("samples.toml");
    std::fs::write(
        &samples,
        "method = \"continuum\"\nduration = 2.0\n[agents]\nstart = [[0, 0], [1, 0], [0, 1]]\n[continuum.roadmap]\nsamples = 1.5\n",
    )
    .expect("write");
    let (code, _, err) = run(bin().arg("plan").arg(&samples));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("continuum.roadmap.samples") && err.contains("whole number") && !err.contains("usize"),
        "{err}"
    );
    // `track` certifies the plan's separation itself: an edited summary is not repeated.
    let plan = dir.join("unicycles.json");
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(example("unicycles-square-to-circle.toml"))
        .arg("--out")
        .arg(&plan));
    assert_eq!(code, 0, "{out}{err}");
    let mut edited: Value = serde_json::from_str(&std::fs::read_to_string(&plan).expect("plan")).expect("json");
    edited["summary"]["separation"]["min"] = json!(123.456789);
    let edited_plan = dir.join("edited.json");
    std::fs::write(&edited_plan, serde_json::to_string(&edited).expect("json")).expect("write");
    let (code, out, err) = run(bin().arg("track").arg(&edited_plan));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("the plan's: ") && !out.contains("123.456789"), "{out}");
}
