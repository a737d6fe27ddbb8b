//! The potential-field path (`homotopy.path = "potential"`, Sec. III.B.5): the text's
//! example with its coefficient curves, a flow the repulsion bends, every agent
//! rebuilding its path, a local minimum refused, and bad settings.

mod common;
use common::{assert_agent_rebuilds, bin, example, run, scratch};

const SQUARE_TO_CIRCLE: &str = "method = \"homotopy\"\nduration = 10.0\n[agents]\n\
start = [[-10.0, -10.0], [0.0, -10.0], [10.0, -10.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0], [-10.0, 10.0], [-10.0, 0.0]]\n\
goal = [[-14.782072520181, -6.122934917841], [-6.122934917841, -14.782072520181], [6.122934917841, -14.782072520181], [14.782072520181, -6.122934917841], [14.782072520181, 6.122934917841], [6.122934917841, 14.782072520181], [-6.122934917841, 14.782072520181], [-14.782072520181, 6.122934917841]]\n";

#[test]
fn the_texts_quartic_plans_and_draws_its_coefficient_curves() {
    let dir = scratch("potential", "quartic");
    let (plan, svg) = (dir.join("plan.json"), dir.join("fig7.svg"));
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(example("potential-quartic.toml"))
        .arg("--out")
        .arg(&plan)
        .arg("--coefficients")
        .arg(&svg));
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.contains("potential flow (Sec. III.B.5)") && out.contains("the discriminant |Δ|"),
        "{out}"
    );
    assert!(out.contains("result: PASS"), "{out}");
    let picture = std::fs::read_to_string(&svg).unwrap();
    // One curve per coefficient a0 … a3 (all real: the coefficients stay real).
    assert_eq!(picture.matches("stroke-width=\"2\"").count(), 4, "{picture}");
    for label in ["a0", "a1", "a2", "a3"] {
        assert!(picture.contains(&format!(">{label}<")), "{label}");
    }
    let (code, out, err) = run(bin().arg("verify").arg(&plan));
    assert_eq!(code, 0, "{out}{err}");
}

#[test]
fn the_repulsion_bends_the_flow_and_every_agent_rebuilds_its_path() {
    let dir = scratch("potential", "bend");
    let scenario = dir.join("square.toml");
    // Robots of radius 2 (a fifth of the square's spacing): the local barrier sits at
    // contact, 4 apart.
    let body = SQUARE_TO_CIRCLE.replace("[agents]\n", "[agents]\nradius = 2.0\n");
    std::fs::write(&scenario, format!("{body}[homotopy]\npath = \"potential\"\n")).unwrap();
    let (plan, csv) = (dir.join("plan.json"), dir.join("traj.csv"));
    let (code, out, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&plan).arg("--csv").arg(&csv));
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("the repulsion acted"), "{out}");
    assert!(out.contains("agent radius 2: clearance") && out.contains("result: PASS"), "{out}");
    let (code, report, err) = run(bin().arg("verify").arg(&plan).arg("--json"));
    assert_eq!(code, 0, "{err}");
    let report: serde_json::Value = serde_json::from_str(&report).unwrap();
    let certified = report["separation"]["min"].as_f64().unwrap();
    assert!(certified > 4.0, "certified separation {certified} for robots of radius 2");
    for k in [0, 3, 7] {
        assert_agent_rebuilds(&plan, &csv, &dir, k);
    }
}

#[test]
fn a_local_minimum_is_refused_with_its_figures_and_no_plan() {
    // Two agents swapping across the middle: the coefficients stay real, and a real
    // path cannot go round the discriminant variety, so the flow comes to rest.
    let dir = scratch("potential", "minimum");
    let scenario = dir.join("swap.toml");
    std::fs::write(
        &scenario,
        "method = \"homotopy\"\nduration = 2.0\n[agents]\nstart = [[-1, 0], [1, 0]]\ngoal = [[0, -1], [0, 1]]\n[homotopy]\npath = \"potential\"\n",
    )
    .unwrap();
    let plan = dir.join("plan.json");
    let (code, out, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&plan));
    assert_eq!(code, 1, "{out}{err}");
    assert!(err.contains("local minimum") && err.contains("from its goal point"), "{err}");
    assert!(!plan.exists());
}

#[test]
fn bad_potential_settings_name_their_key_and_write_nothing() {
    let dir = scratch("potential", "bad");
    for (body, key) in [
        ("path = \"potential\"\ninfluence = 30.0\n", "homotopy.influence"),
        ("path = \"potential\"\ninfluence = -1.0\n", "homotopy.influence"),
        ("path = \"potential\"\nxi = 0.0\n", "homotopy.xi"),
        ("path = \"potential\"\neta = nan\n", "homotopy.eta"),
        ("path = \"potential\"\nrepulsion = \"magnetic\"\n", "homotopy.repulsion"),
        ("path = \"gamma\"\nxi = 2.0\n", "homotopy.xi"),
        ("path = \"potential\"\ngamma = \"auto\"\n", "homotopy.gamma"),
        ("path = \"potential\"\nlegs = 3\n", "homotopy.legs"),
    ] {
        let file = dir.join("bad.toml");
        std::fs::write(&file, format!("{SQUARE_TO_CIRCLE}[homotopy]\n{body}")).unwrap();
        let out_file = dir.join("plan.json");
        let (code, _, err) = run(bin().arg("plan").arg(&file).arg("--out").arg(&out_file));
        assert_eq!(code, 2, "{key}: {err}");
        assert!(err.contains("bad.toml") && err.contains(key), "{key}: {err}");
        assert!(!out_file.exists());
    }
    // --coefficients needs a potential scenario of at most 12 agents.
    let svg = dir.join("c.svg");
    let (code, _, err) = run(bin()
        .arg("plan")
        .arg(example("square-to-line.toml"))
        .arg("--coefficients")
        .arg(&svg));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--coefficients") && !svg.exists(), "{err}");
}
