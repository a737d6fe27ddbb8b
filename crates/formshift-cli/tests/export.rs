//! `formshift export`: every shipped example's plan (the reference outputs) exported in
//! every format, read back with this test's own reader and evaluator (not the
//! library's) and compared with the plan's sampled trajectories; the rules of the
//! clients' formats checked on the files; and bad input refused with nothing written.

mod common;

use common::{bin, example, run, scratch};
use std::path::{Path, PathBuf};

/// One piece as the files hold it: duration and x, y, z coefficients.
#[derive(Clone, Debug, PartialEq)]
struct Piece {
    duration: f64,
    coefficients: [[f64; 8]; 3],
}

/// Derivative `order` of a piece's axis at local time τ, Horner in f64.
fn derivative(c: &[f64; 8], order: usize, tau: f64) -> f64 {
    let mut value = 0.0;
    for k in (order..8).rev() {
        let falling: f64 = (0..order).map(|i| (k - i) as f64).product();
        value = value * tau + falling * c[k];
    }
    value
}

/// The size of the terms of derivative `order` at τ: Σ |k!/(k − order)! c_k τ^(k−order)|.
fn derivative_size(c: &[f64; 8], order: usize, tau: f64) -> f64 {
    (order..8)
        .map(|k| {
            let falling: f64 = (0..order).map(|i| (k - i) as f64).product();
            (falling * c[k] * tau.powi((k - order) as i32)).abs()
        })
        .sum()
}

/// Position at t by the firmware's rule: the first piece ending at or after t, the last
/// point held after the end.
fn position(pieces: &[Piece], t: f64) -> [f64; 3] {
    let mut start = 0.0;
    for (i, p) in pieces.iter().enumerate() {
        if t <= start + p.duration || i + 1 == pieces.len() {
            let tau = (t - start).clamp(0.0, p.duration);
            return std::array::from_fn(|c| derivative(&p.coefficients[c], 0, tau));
        }
        start += p.duration;
    }
    unreachable!("at least one piece")
}

/// A Crazyswarm CSV: 33 columns, at least 2 rows, yaw 0.
fn read_crazyswarm(path: &Path) -> Vec<Piece> {
    let text = std::fs::read_to_string(path).expect("a CSV");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    assert_eq!(header.len(), 33, "{}", path.display());
    assert_eq!(header[0], "duration", "the header");
    assert_eq!(header[1], "x^0", "the header");
    assert_eq!(header[32], "yaw^7", "the header");
    let pieces: Vec<Piece> = lines
        .map(|line| {
            // At least 9 significant digits (enough for a float32), unless exactly 0.
            for x in line.split(',') {
                let mantissa = x.split(['e', 'E']).next().expect("a mantissa");
                let digits = mantissa.trim_start_matches('-').replace('.', "");
                let significant = digits.trim_start_matches('0').len();
                assert!(
                    significant >= 9 || x.parse::<f64>() == Ok(0.0),
                    "{x}: {significant} significant digits"
                );
            }
            // As the drone gets them: float32.
            let v: Vec<f64> = line.split(',').map(|x| f64::from(x.parse::<f32>().expect("a number"))).collect();
            assert_eq!(v.len(), 33, "{line}");
            assert!(v[25..].iter().all(|&y| y == 0.0), "yaw 0: {line}");
            Piece {
                duration: v[0],
                coefficients: std::array::from_fn(|axis| std::array::from_fn(|k| v[1 + 8 * axis + k])),
            }
        })
        .collect();
    assert!(pieces.len() >= 2, "Crazyswarm's loader needs 2 rows: {}", path.display());
    pieces
}

/// A cflib JSON file: every drone's pieces, in agent order.
fn read_cflib(path: &Path) -> Vec<Vec<Piece>> {
    let value: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).expect("JSON")).expect("JSON");
    value["drones"]
        .as_array()
        .expect("drones")
        .iter()
        .enumerate()
        .map(|(k, d)| {
            assert_eq!(d["id"].as_u64(), Some(k as u64), "drones in agent order");
            let pieces: Vec<Piece> = d["pieces"]
                .as_array()
                .expect("pieces")
                .iter()
                .map(|p| {
                    let axis = |name: &str| -> [f64; 8] {
                        let a = p[name].as_array().expect("coefficients");
                        assert_eq!(a.len(), 8, "8 coefficients");
                        std::array::from_fn(|i| a[i].as_f64().expect("a number"))
                    };
                    assert!(axis("yaw").iter().all(|&y| y == 0.0), "yaw 0");
                    Piece {
                        duration: p["duration"].as_f64().expect("a duration"),
                        coefficients: [axis("x"), axis("y"), axis("z")],
                    }
                })
                .collect();
            let bytes = d["bytes"].as_u64().expect("bytes") as usize;
            assert_eq!(bytes, 132 * pieces.len(), "132 bytes a piece");
            assert!(
                d["offset"].as_u64().expect("offset") as usize + bytes <= 4096,
                "fits the trajectory memory"
            );
            pieces
        })
        .collect()
}

/// One Skybrush segment: start and end times, and its four Bézier points.
#[derive(Clone, Debug)]
struct Segment {
    t0: f64,
    t1: f64,
    points: [[f64; 3]; 4],
}

/// A .skyc show: its `show.json`, and each drone's cubic segments, checked against the
/// rules of Skybrush's show format on the way.
fn read_skyc(path: &Path) -> (serde_json::Value, Vec<Vec<Segment>>) {
    let file = std::fs::File::open(path).expect("the show");
    let mut archive = zip::ZipArchive::new(file).expect("a ZIP");
    let mut text = String::new();
    std::io::Read::read_to_string(&mut archive.by_name("show.json").expect("show.json at the root"), &mut text).expect("text");
    let show: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    assert_eq!(show["version"], 1, "show version 1");
    assert!(show["environment"]["type"].is_string(), "an environment type");
    let point = |v: &serde_json::Value| -> [f64; 3] { std::array::from_fn(|c| v[c].as_f64().expect("a coordinate")) };
    let drones = show["swarm"]["drones"].as_array().expect("drones");
    let segments = drones
        .iter()
        .enumerate()
        .map(|(k, d)| {
            assert_eq!(d["type"], "generic", "drone type");
            assert_eq!(d["settings"]["name"], format!("agent{k}"), "named in agent order");
            let trajectory = &d["settings"]["trajectory"];
            assert_eq!(trajectory["version"], 1, "trajectory version 1");
            assert_eq!(trajectory["takeoffTime"].as_f64(), Some(0.0), "takeoff at 0");
            let keys = trajectory["points"].as_array().expect("points");
            assert!(keys.len() >= 3, "two segments at least");
            assert_eq!(keys[0][0].as_f64(), Some(0.0), "the first keyframe at 0");
            assert_eq!(point(&keys[0][1]), point(&d["settings"]["home"]), "the first keyframe is the home");
            assert_eq!(keys[0][2].as_array().map(Vec::len), Some(0), "no control points first");
            keys.windows(2)
                .map(|w| {
                    let (t0, t1) = (w[0][0].as_f64().expect("a time"), w[1][0].as_f64().expect("a time"));
                    assert!(t1 - t0 >= 1e-3, "agent {k}: keyframes {t0} and {t1} less than 1 ms apart");
                    let control = w[1][2].as_array().expect("control points");
                    assert_eq!(control.len(), 2, "cubic segments: two control points");
                    Segment {
                        t0,
                        t1,
                        points: [point(&w[0][1]), point(&control[0]), point(&control[1]), point(&w[1][1])],
                    }
                })
                .collect()
        })
        .collect();
    (show, segments)
}

/// A show's position at t by the player's rule: segment i covers [t_i, t_{i+1}), the
/// first point held before and the last after.
fn show_position(segments: &[Segment], t: f64) -> [f64; 3] {
    let i = segments.partition_point(|s| s.t1 <= t).min(segments.len() - 1);
    let s = &segments[i];
    let u = ((t - s.t0) / (s.t1 - s.t0)).clamp(0.0, 1.0);
    let v = 1.0 - u;
    let w = [v * v * v, 3.0 * u * v * v, 3.0 * u * u * v, u * u * u];
    std::array::from_fn(|c| (0..4).map(|k| w[k] * s.points[k][c]).sum())
}

/// The plan's sampled trajectories: time, agent, position (z = `altitude` in 2-D).
fn read_samples(path: &Path, altitude: f64) -> Vec<(f64, usize, [f64; 3])> {
    let text = std::fs::read_to_string(path).expect("the plan's CSV");
    text.lines()
        .skip(1)
        .map(|line| {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().expect("a number")).collect();
            (v[0], v[1] as usize, [v[2], v[3], v.get(4).copied().unwrap_or(altitude)])
        })
        .collect()
}

/// The reference examples that planned (their plan and CSV are in tests/reference).
fn planned_examples() -> Vec<(String, PathBuf)> {
    let reference = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference");
    let mut names: Vec<(String, PathBuf)> = std::fs::read_dir(&reference)
        .expect("the reference outputs")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("plan.json").exists())
        .map(|p| (p.file_name().expect("a name").to_string_lossy().into_owned(), p))
        .collect();
    names.sort();
    names
}

/// The example's scenario file (TOML or JSON).
fn scenario_of(name: &str) -> PathBuf {
    let toml = example(&format!("{name}.toml"));
    if toml.exists() {
        toml
    } else {
        example(&format!("{name}.json"))
    }
}

/// The figure after `label` in the export's report, in metres.
fn figure(out: &str, label: &str) -> f64 {
    let rest = &out[out.find(label).unwrap_or_else(|| panic!("{label} in {out}")) + label.len()..];
    rest.split_whitespace().next().expect("a figure").parse().expect("a number")
}

#[test]
fn every_example_exports_flyable_curves_that_follow_its_plan() {
    let dir = scratch("export", "examples");
    let examples = planned_examples();
    assert!(examples.len() >= 20, "the shipped examples");
    let mut refused = Vec::new();
    let total = examples.len();
    for (name, reference) in examples {
        let plan = reference.join("plan.json");
        let scenario = scenario_of(&name);
        let json = dir.join(format!("{name}.cflib.json"));
        let (code, out, err) = run(bin()
            .arg("export")
            .arg(&plan)
            .args(["--format", "cflib", "--scenario"])
            .arg(&scenario)
            .arg("--out")
            .arg(&json));
        if code == 1 && err.contains("is not at rest at its") {
            // A plan whose law is not at rest at an end (the text's linear laws): a
            // drone cannot follow it from rest; said, nothing written.
            assert!(!json.exists(), "{name}: nothing written");
            refused.push(name);
            continue;
        }
        assert_eq!(code, 0, "{name}: {out}{err}");
        assert!(out.contains("result as flown: PASS"), "{name}: {out}");
        let folder = dir.join(format!("{name}-crazyswarm"));
        let (code, out2, err) = run(bin()
            .arg("export")
            .arg(&plan)
            .args(["--format", "crazyswarm", "--scenario"])
            .arg(&scenario)
            .arg("--out")
            .arg(&folder));
        assert_eq!(code, 0, "{name}: {out2}{err}");
        let drones = read_cflib(&json);
        for (k, pieces) in drones.iter().enumerate() {
            assert_eq!(
                &read_crazyswarm(&folder.join(format!("agent{k}.csv"))),
                pieces,
                "{name} agent {k}: the same pieces"
            );
            // C³ at the joints, at rest (velocity 0) at both ends.
            for w in pieces.windows(2) {
                for axis in 0..3 {
                    for order in 0..4 {
                        let (l, r) = (
                            derivative(&w[0].coefficients[axis], order, w[0].duration),
                            derivative(&w[1].coefficients[axis], order, 0.0),
                        );
                        // The coefficients are float32: a jump of a few float32 units of
                        // the terms' size is their rounding, not a break; and the power
                        // form of a short piece holds the derivative of order k to about
                        // a double's unit of the position over h^k.
                        let size = derivative_size(&w[0].coefficients[axis], order, w[0].duration)
                            + derivative_size(&w[1].coefficients[axis], order, 0.0);
                        let h = w[0].duration.min(w[1].duration);
                        let position = 1.0 + w[1].coefficients[axis][0].abs();
                        let power_form = 1e3 * f64::EPSILON * position * 210.0 / h.powi(order as i32);
                        assert!(
                            (l - r).abs() <= 8.0 * f64::from(f32::EPSILON) * size + power_form + 1e-9,
                            "{name} agent {k} order {order}: {l} then {r} (terms of size {size})"
                        );
                    }
                }
            }
            let last = &pieces[pieces.len() - 1];
            for axis in 0..3 {
                for order in 1..2 {
                    let (a, b) = (
                        derivative(&pieces[0].coefficients[axis], order, 0.0),
                        derivative(&last.coefficients[axis], order, last.duration),
                    );
                    // Zero to float32 rounding of the terms.
                    let size_a = derivative_size(&pieces[0].coefficients[axis], order, 0.0);
                    let size_b = derivative_size(&last.coefficients[axis], order, last.duration);
                    let float32 = 8.0 * f64::from(f32::EPSILON);
                    assert!(
                        a.abs() <= float32 * size_a + 1e-9 && b.abs() <= float32 * size_b + 1e-9,
                        "{name} agent {k}: at rest ({order}: {a}, {b})"
                    );
                }
            }
        }
        let show = dir.join(format!("{name}.skyc"));
        let (code, out3, err) = run(bin()
            .arg("export")
            .arg(&plan)
            .args(["--format", "skyc", "--environment", "indoor", "--scenario"])
            .arg(&scenario)
            .arg("--out")
            .arg(&show));
        if code == 1 && err.contains("is not at rest at its") {
            // Cubic segments ramp a moving start more slowly than degree-7 pieces.
            assert!(!show.exists(), "{name}: nothing written");
            refused.push(format!("{name} (skyc)"));
            continue;
        }
        assert_eq!(code, 0, "{name}: {out3}{err}");
        assert!(out3.contains("result as flown: PASS"), "{name}: {out3}");
        let (document, shows) = read_skyc(&show);
        assert_eq!(document["environment"]["type"], "indoor", "the environment asked");
        assert_eq!(shows.len(), drones.len(), "{name}: a drone per agent");
        for (k, segments) in shows.iter().enumerate() {
            // C¹ and C² at every keyframe (Skybrush's continuity conditions on the
            // Bézier points), at rest at both ends.
            for w in segments.windows(2) {
                let (a, b) = (&w[0], &w[1]);
                let (h0, h1) = (a.t1 - a.t0, b.t1 - b.t0);
                for c in 0..3 {
                    let size = 1.0 + a.points[3][c].abs();
                    let (v0, v1) = (
                        3.0 * (a.points[3][c] - a.points[2][c]) / h0,
                        3.0 * (b.points[1][c] - b.points[0][c]) / h1,
                    );
                    assert!(
                        (v0 - v1).abs() <= 1e-9 * size / h0.min(h1),
                        "{name} agent {k}: velocity {v0} then {v1}"
                    );
                    let acc0 = 6.0 * (a.points[3][c] - 2.0 * a.points[2][c] + a.points[1][c]) / (h0 * h0);
                    let acc1 = 6.0 * (b.points[2][c] - 2.0 * b.points[1][c] + b.points[0][c]) / (h1 * h1);
                    assert!(
                        (acc0 - acc1).abs() <= 1e-9 * size / h0.min(h1).powi(2),
                        "{name} agent {k}: acceleration {acc0} then {acc1}"
                    );
                }
                assert_eq!(a.points[3], b.points[0], "continuous");
            }
            let (first, last) = (&segments[0], &segments[segments.len() - 1]);
            assert_eq!(first.points[0], first.points[1], "{name} agent {k}: at rest at the start");
            assert_eq!(last.points[2], last.points[3], "{name} agent {k}: at rest at the end");
        }
        // Every sample of the plan within the printed tolerance (float32 storage adds
        // far less than the 1e-4 allowed here), unless the export was stretched in time.
        if !out3.contains("stretched in time") {
            let tolerance = figure(&out3, "within the tolerance ");
            for (t, agent, p) in read_samples(&reference.join("traj.csv"), 1.0) {
                let q = show_position(&shows[agent], t);
                let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
                assert!(
                    d <= tolerance + 1e-9,
                    "{name} agent {agent} at t = {t}: {d} from the plan in the show"
                );
            }
        }
        if !out.contains("stretched in time") {
            let tolerance = figure(&out, "within the tolerance ");
            let altitude = 1.0;
            for (t, agent, p) in read_samples(&reference.join("traj.csv"), altitude) {
                let q = position(&drones[agent], t);
                let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
                assert!(d <= tolerance + 1e-4, "{name} agent {agent} at t = {t}: {d} from the plan");
            }
        }
    }
    assert!(refused.len() * 4 < total, "most examples are flyable; refused: {refused:?}");
}

#[test]
fn bad_input_is_refused_with_nothing_written() {
    let dir = scratch("export", "bad");
    let plan = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/square-to-line/plan.json");
    let out = dir.join("out.json");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--format", "skyc-unknown"], "--format"),
        (vec!["--format", "cflib", "--tolerance", "0"], "--tolerance"),
        (vec!["--format", "cflib", "--tolerance", "-1"], "--tolerance"),
        (vec!["--format", "cflib", "--pieces", "32"], "--pieces"),
        (vec!["--format", "cflib", "--pieces", "1"], "--pieces"),
        (vec!["--format", "cflib", "--altitude", "inf"], "--altitude"),
    ];
    for (args, key) in cases {
        let (code, stdout, err) = run(bin().arg("export").arg(&plan).args(&args).arg("--out").arg(&out));
        assert_eq!(code, 2, "{args:?}: {stdout}{err}");
        assert!(err.contains(key), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?}: nothing written");
    }
    let broken = dir.join("broken.json");
    std::fs::write(&broken, "{\"format\": \"formshift-plan\", \"version\": 1").expect("written");
    let (code, _, err) = run(bin().arg("export").arg(&broken).args(["--format", "cflib", "--out"]).arg(&out));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("broken.json"), "{err}");
    assert!(!out.exists());
    // A continuum plan holds no start formation: --scenario is needed.
    let continuum = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/continuum-rotate-circle/plan.json");
    let (code, _, err) = run(bin().arg("export").arg(&continuum).args(["--format", "cflib", "--out"]).arg(&out));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--scenario"), "{err}");
    // A folder that holds other files is not replaced.
    let folder = dir.join("mine");
    std::fs::create_dir_all(&folder).expect("a folder");
    std::fs::write(folder.join("notes.txt"), "mine").expect("written");
    let (code, _, err) = run(bin()
        .arg("export")
        .arg(&plan)
        .args(["--format", "crazyswarm", "--out"])
        .arg(&folder));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("notes.txt"), "{err}");
    assert!(folder.join("notes.txt").exists());
}

/// A tolerance no 31 pieces can meet: exit 1 with the figure, nothing written; an
/// earlier export's folder is replaced whole.
#[test]
fn an_unreachable_tolerance_is_refused_with_the_figure() {
    let dir = scratch("export", "tolerance");
    let plan = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/square-to-circle-limits/plan.json");
    let out = dir.join("out.json");
    let (code, stdout, err) = run(bin()
        .arg("export")
        .arg(&plan)
        .args(["--format", "cflib", "--tolerance", "1e-9", "--out"])
        .arg(&out));
    assert_eq!(code, 1, "{stdout}{err}");
    assert!(err.contains("31 pieces") && err.contains("beyond the tolerance 1.000e-9"), "{err}");
    assert!(!out.exists());
    let folder = dir.join("swarm");
    for pieces in ["12", "3"] {
        let (code, stdout, err) = run(bin()
            .arg("export")
            .arg(&plan)
            .args(["--format", "crazyswarm", "--pieces", pieces, "--tolerance", "1", "--out"])
            .arg(&folder));
        assert_eq!(code, 0, "{stdout}{err}");
        let rows = std::fs::read_to_string(folder.join("agent0.csv")).expect("a file").lines().count();
        assert_eq!(rows.to_string(), (pieces.parse::<usize>().expect("a count") + 1).to_string());
    }
    let files = std::fs::read_dir(&folder).expect("the folder").count();
    assert_eq!(files, 8, "one file per agent, the earlier export replaced");
}

/// A compressed cflib file read as the firmware reads the bytes cflib packs: cflib's
/// `int(x * 1000)` for millimetres and milliseconds, each segment's first control point
/// the previous segment's end. Returns each drone's degree-7 Bézier segments.
fn read_compressed(path: &Path) -> Vec<Vec<Segment8>> {
    let value: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).expect("JSON")).expect("JSON");
    let stored = |v: &serde_json::Value| (v.as_f64().expect("a number") * 1000.0).trunc() / 1000.0;
    value["drones"]
        .as_array()
        .expect("drones")
        .iter()
        .map(|d| {
            assert_eq!(d["format"], "compressed", "the compressed format");
            let start = d["start"].as_array().expect("a start");
            let mut previous: [f64; 3] = std::array::from_fn(|c| stored(&start[c]));
            let segments = d["segments"].as_array().expect("segments");
            let last = segments.last().expect("the end marker");
            assert_eq!(last["duration"].as_f64(), Some(0.0), "the end marker last");
            let mut t = 0.0;
            let list: Vec<Segment8> = segments[..segments.len() - 1]
                .iter()
                .map(|s| {
                    let duration = stored(&s["duration"]);
                    let axis = |name: &str| -> Vec<f64> { s[name].as_array().expect("an axis").iter().map(stored).collect() };
                    let (x, y, z) = (axis("x"), axis("y"), axis("z"));
                    assert!(x.len() == 7 && y.len() == 7 && z.len() == 7, "7 control points per axis");
                    let mut points = [[0.0; 3]; 8];
                    points[0] = previous;
                    for k in 0..7 {
                        points[k + 1] = [x[k], y[k], z[k]];
                    }
                    previous = points[7];
                    let segment = Segment8 {
                        t0: t,
                        t1: t + duration,
                        points,
                    };
                    t += duration;
                    segment
                })
                .collect();
            assert!(list.len() <= 90 && 8 + 45 * list.len() + 3 <= 4096, "fits the memory");
            list
        })
        .collect()
}

/// A degree-7 Bézier segment in time.
struct Segment8 {
    t0: f64,
    t1: f64,
    points: [[f64; 3]; 8],
}

/// A compressed trajectory's position at t (de Casteljau; the last point held after).
fn compressed_position(segments: &[Segment8], t: f64) -> [f64; 3] {
    let i = segments.partition_point(|s| s.t1 <= t).min(segments.len() - 1);
    let s = &segments[i];
    let u = ((t - s.t0) / (s.t1 - s.t0)).clamp(0.0, 1.0);
    let mut work = s.points;
    for level in 1..8 {
        for k in 0..8 - level {
            work[k] = std::array::from_fn(|c| work[k][c] + u * (work[k + 1][c] - work[k][c]));
        }
    }
    work[0]
}

/// The compressed format on a few examples: read back as the firmware reads cflib's
/// bytes, it follows the plan within the printed tolerance (millimetre rounding
/// included); a plan beyond ±32.767 m is refused (exit 2), as is --compressed for
/// another format.
#[test]
fn the_compressed_format_follows_the_plan_and_keeps_its_range() {
    let dir = scratch("export", "compressed");
    let reference = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference");
    for name in ["square-to-line", "square-to-circle-limits", "homotopy-octahedron-3d"] {
        let out = dir.join(format!("{name}.json"));
        let (code, stdout, err) = run(bin()
            .arg("export")
            .arg(reference.join(name).join("plan.json"))
            .args(["--format", "cflib", "--compressed", "--scenario"])
            .arg(scenario_of(name))
            .arg("--out")
            .arg(&out));
        assert_eq!(code, 0, "{name}: {stdout}{err}");
        assert!(stdout.contains("result as flown: PASS"), "{name}: {stdout}");
        let tolerance = figure(&stdout, "within the tolerance ");
        let drones = read_compressed(&out);
        for (t, agent, p) in read_samples(&reference.join(name).join("traj.csv"), 1.0) {
            let q = compressed_position(&drones[agent], t);
            let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
            assert!(d <= tolerance + 1e-4, "{name} agent {agent} at t = {t}: {d} from the plan");
        }
    }
    // Its formation reaches beyond 32.767 m from the origin.
    let far = reference.join("unicycles-square-to-circle/plan.json");
    let out = dir.join("far.json");
    let (code, _, err) = run(bin()
        .arg("export")
        .arg(&far)
        .args(["--format", "cflib", "--compressed", "--out"])
        .arg(&out));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("beyond the ±32.767 m") && err.contains("agent "), "{err}");
    assert!(!out.exists(), "nothing written");
    let (code, _, err) = run(bin()
        .arg("export")
        .arg(reference.join("square-to-line/plan.json"))
        .args(["--format", "crazyswarm", "--compressed", "--out"])
        .arg(dir.join("swarm")));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--compressed"), "{err}");
}
