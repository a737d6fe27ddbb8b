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
    let dir = scratch("obstacles", "through");
    let wall = "[[obstacles]]\ncircle = { center = [20.0, 20.0], radius = 1.0 }\n[[obstacles]]\npolygon = [[5.0, -3.0], [6.0, -3.0], [6.0, 0.5], [5.0, 0.5]]\n";
    let scenario = write(&dir, "wall.toml", &format!("{LINES}{wall}"));
    let out = dir.join("plan.json");
    let (code, stdout, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&out));
    assert_eq!(code, 1, "{stdout}{err}");
    // Agent 0 runs along y = 0 through the wall [5, 6] × [−3, 0.5].
    assert!(
        err.contains("certified obstacle clearance") && err.contains("obstacles[1]") && err.contains("enters the obstacle"),
        "{err}"
    );
    assert!(stdout.contains("obstacle clearance") && stdout.contains("TOO SMALL"), "{stdout}");
    assert!(!out.exists(), "no plan file");
}

#[test]
fn obstacles_beside_the_lines_are_cleared_and_the_verifier_checks_any_trajectory() {
    let dir = scratch("obstacles", "beside");
    // The wall ends at y = −0.5: agent 0 (y = 0, radius 0.2) passes 0.3 above it.
    let wall = "[planning]\nclearance = 0.25\n[[obstacles]]\npolygon = [[5.0, -3.0], [6.0, -3.0], [6.0, -0.5], [5.0, -0.5]]\n";
    let scenario = write(&dir, "beside.toml", &format!("{LINES}{wall}"));
    let (plan, csv) = (dir.join("plan.json"), dir.join("traj.csv"));
    let (code, stdout, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&plan).arg("--csv").arg(&csv));
    assert_eq!(code, 0, "{stdout}{err}");
    assert!(
        stdout.contains("obstacle clearance 0.300000 (certified ≥ 0.300000)") && stdout.contains("agent 0 and obstacles[0]"),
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
        stdout.contains("obstacle clearance 0.300000") && stdout.contains("PASS"),
        "{stdout}"
    );
    // A stricter clearance fails the same file, with the reason.
    let strict = write(&dir, "strict.toml", &format!("{LINES}{}", wall.replace("0.25", "0.35")));
    let (code, stdout, err) = run(bin()
        .arg("verify")
        .arg(&csv)
        .arg("--scenario")
        .arg(&strict)
        .args(["--radius", "0.2"]));
    assert_eq!(code, 1, "{stdout}{err}");
    assert!(err.contains("below planning.clearance = 0.35"), "{err}");
}
