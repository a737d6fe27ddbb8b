//! Fuzzing the readers end to end: real scenario files (`examples/`), plan files and
//! CSVs (the committed reference outputs) are mutated — fields dropped, types
//! swapped, NaN, ±inf, 1e300 and −0.0 injected, lists shortened, rows reordered, text
//! truncated — and fed to the program. Whatever the input:
//! - the exit code is 0, 1 or 2, and nothing panics;
//! - every case ends within [`CASE_SECONDS`];
//! - a plan that `verify` passes moves within the bounds it reports: dense samples of
//!   its motion (from the library's own evaluation of the plan) never come closer than
//!   the certified separation, and their chord speeds and second differences never
//!   exceed the speed and acceleration bounds (mean value theorem).
//!
//! The corpus is the repository's own files; failing cases are kept by proptest in
//! `tests/fuzz.proptest-regressions`.

mod common;
use common::root;
use formshift::path::GroupPath;
use formshift::plan::AnyPlan;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Longest a single case may run (the slowest shipped example plans in about a second).
const CASE_SECONDS: u64 = 60;

fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("formshift-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Runs the program with a time bound: (exit code, stdout, stderr).
fn run(args: &[&Path], extra: &[&str]) -> Result<(i32, String, String), TestCaseError> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_formshift"))
        .args(args)
        .args(extra)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    let deadline = Instant::now() + Duration::from_secs(CASE_SECONDS);
    // Output is read on threads so that a full pipe cannot stall the child.
    let mut out = child.stdout.take().expect("stdout");
    let mut err = child.stderr.take().expect("stderr");
    let out = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut out, &mut s).ok();
        s
    });
    let err = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut err, &mut s).ok();
        s
    });
    let status = loop {
        if let Some(status) = child.try_wait().expect("waits") {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            return Err(TestCaseError::fail(format!(
                "{args:?} {extra:?}: still running after {CASE_SECONDS} s"
            )));
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let (out, err) = (out.join().expect("stdout"), err.join().expect("stderr"));
    let code = status.code().unwrap_or(-1);
    if !(0..=2).contains(&code) || err.contains("panicked") {
        return Err(TestCaseError::fail(format!("{args:?} {extra:?}: exit {code}\n{err}")));
    }
    Ok((code, out, err))
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).expect("corpus file")
}

/// The corpus: files of one kind from the repository.
fn corpus(kind: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = match kind {
        "scenario" => std::fs::read_dir(root().join("examples"))
            .expect("examples")
            .map(|e| e.expect("entry").path())
            .collect(),
        _ => {
            let name = if kind == "plan" { "plan.json" } else { "traj.csv" };
            std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference"))
                .expect("references")
                .map(|e| e.expect("entry").path().join(name))
                // The 100-agent plan is 1.7 MB: its mutations add time, not coverage.
                .filter(|p| p.exists() && std::fs::metadata(p).is_ok_and(|m| m.len() < 200_000))
                .collect()
        }
    };
    files.sort();
    assert!(files.len() >= 8, "a corpus of {kind} files: {files:?}");
    files
}

/// Values that break readers: non-finite, huge, tiny, negative zero, other types.
const INJECTED: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "1e300",
    "-1e300",
    "1e-300",
    "-0.0",
    "0",
    "-1",
    "18446744073709551616",
    "\"x\"",
    "[]",
    "true",
];

/// One mutation of a text, chosen by `pick` (several independent choices).
#[derive(Clone, Debug)]
struct Mutation {
    kind: u8,
    at: usize,
    value: usize,
    length: usize,
}

fn mutation() -> impl Strategy<Value = Mutation> {
    (0u8..6, any::<usize>(), 0..INJECTED.len(), any::<usize>()).prop_map(|(kind, at, value, length)| Mutation { kind, at, value, length })
}

/// Positions of the numbers in a text (runs of digits, signs, dots and exponents).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts = bytes[i].is_ascii_digit() || (bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit));
        // Not inside a word (keys such as `max_speed2` stay keys).
        if starts && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_')) {
            let mut j = i + 1;
            while j < bytes.len() && (bytes[j].is_ascii_digit() || b".eE+-".contains(&bytes[j])) {
                j += 1;
            }
            spans.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    spans
}

/// Applies a textual mutation: replace a number, drop or duplicate or swap lines,
/// truncate, or shorten a list.
fn mutate_text(text: &str, m: &Mutation) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let line = m.at % lines.len().max(1);
    // The same words in every format (JSON has no nan or inf: its readers meet them
    // as bare words, which they must refuse).
    let value = INJECTED[m.value];
    match m.kind {
        0 | 1 => {
            let spans = numbers(text);
            if spans.is_empty() {
                return text.to_string();
            }
            let (a, b) = spans[m.at % spans.len()];
            format!("{}{}{}", &text[..a], value, &text[b..])
        }
        2 => lines
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != line)
            .map(|(_, l)| *l)
            .collect::<Vec<_>>()
            .join("\n"),
        3 => {
            let mut out: Vec<&str> = lines.clone();
            out.insert(line, lines[line]);
            out.join("\n")
        }
        4 => {
            let mut out: Vec<&str> = lines.clone();
            let other = m.length % lines.len().max(1);
            out.swap(line, other);
            out.join("\n")
        }
        _ => {
            let cut = m.length % (text.len() + 1);
            let cut = (0..=cut).rev().find(|&c| text.is_char_boundary(c)).unwrap_or(0);
            text[..cut].to_string()
        }
    }
}

/// Applies a structural mutation to a JSON document: drop a field, change a value's
/// type, or shorten an array, at a node chosen by `m.at`.
fn mutate_json(doc: &mut Value, m: &Mutation) {
    fn count(v: &Value) -> usize {
        1 + match v {
            Value::Array(a) => a.iter().map(count).sum(),
            Value::Object(o) => o.values().map(count).sum(),
            _ => 0,
        }
    }
    fn visit(v: &mut Value, target: &mut usize, m: &Mutation) -> bool {
        if *target == 0 {
            *v = match m.kind % 4 {
                0 => Value::Null,
                1 => serde_json::json!("text"),
                2 => match v {
                    Value::Array(a) => {
                        a.truncate(m.length % (a.len() + 1));
                        return true;
                    }
                    _ => serde_json::json!([]),
                },
                _ => serde_json::json!(1e300),
            };
            return true;
        }
        *target -= 1;
        match v {
            Value::Array(a) => a.iter_mut().any(|x| visit(x, target, m)),
            Value::Object(o) => {
                let keys: Vec<String> = o.keys().cloned().collect();
                for k in keys {
                    if *target == 0 && m.kind % 2 == 1 {
                        o.remove(&k);
                        return true;
                    }
                    if visit(o.get_mut(&k).expect("key"), target, m) {
                        return true;
                    }
                }
                false
            }
            _ => false,
        }
    }
    let mut target = m.at % count(doc);
    visit(doc, &mut target, m);
}

/// Dense samples of a homotopy plan that verified: the report's bounds hold.
fn motion_within_report(plan_text: &str, report_json: &str) -> Result<(), TestCaseError> {
    let Ok(AnyPlan::Homotopy(plan)) = AnyPlan::from_json(plan_text) else {
        return Ok(());
    };
    let report: Value = serde_json::from_str(report_json).map_err(|e| TestCaseError::fail(format!("report: {e}")))?;
    let law = &plan.time_law;
    let samples = 2000;
    let h = law.duration() / samples as f64;
    // In 3-D the motion is the plane's path lifted by the map.
    let frames: Vec<Vec<Vec<f64>>> = match plan.space_path() {
        Some(space) => (0..=samples)
            .map(|i| {
                (0..space.agent_count())
                    .map(|j| space.position(j, law.s(i as f64 * h)).to_vec())
                    .collect()
            })
            .collect(),
        None => (0..=samples)
            .map(|i| {
                (0..plan.path.agent_count())
                    .map(|j| plan.path.position(j, law.s(i as f64 * h)).to_vec())
                    .collect()
            })
            .collect(),
    };
    let n = frames[0].len();
    let dist = |p: &[f64], q: &[f64]| p.iter().zip(q).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
    let number = |v: &Value| v.as_f64().unwrap_or(f64::INFINITY);
    let scale = frames[0]
        .iter()
        .chain(&frames[samples])
        .flat_map(|p| p.iter().map(|x| x.abs()))
        .fold(1e-300, f64::max);
    let slack = |bound: f64| bound * (1.0 + 1e-6) + 1e-9 * scale;
    if let Some(sep) = report.get("separation").filter(|s| !s.is_null()) {
        let min = number(&sep["min"]);
        for (i, frame) in frames.iter().enumerate() {
            for a in 0..n {
                for b in a + 1..n {
                    let d = dist(&frame[a], &frame[b]);
                    prop_assert!(
                        d * (1.0 + 1e-6) + 1e-9 * scale >= min,
                        "sample {i}: agents {a}, {b} at {d} below the certified {min}"
                    );
                }
            }
        }
    }
    let (speed, accel) = (number(&report["speed"]["bound"]), number(&report["acceleration"]["bound"]));
    for (i, pair) in frames.windows(2).enumerate() {
        for (j, (q, p)) in pair[1].iter().zip(&pair[0]).enumerate() {
            let v = dist(q, p) / h;
            prop_assert!(v <= slack(speed), "agent {j}: chord speed {v} above the bound {speed}");
            if let Some(next) = frames.get(i + 2) {
                let r = &next[j];
                let a = (0..p.len()).map(|c| (p[c] - 2.0 * q[c] + r[c]).powi(2)).sum::<f64>().sqrt() / (h * h);
                prop_assert!(
                    a <= slack(accel) + 1e-6 * scale / (h * h),
                    "agent {j}: acceleration {a} above the bound {accel}"
                );
            }
        }
    }
    Ok(())
}

fn case_file(name: &str, text: &str) -> PathBuf {
    let path = scratch().join(name);
    std::fs::write(&path, text).expect("write case");
    path
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// Mutated scenarios: plan them (and verify what comes out).
    #[test]
    fn mutated_scenarios(file in 0usize..64, m in mutation()) {
        let files = corpus("scenario");
        let source = &files[file % files.len()];
        let json = source.extension().is_some_and(|e| e == "json");
        let text = mutate_text(&read(source), &m);
        let stem = format!("s{}-{}", std::process::id(), file);
        let scenario = case_file(&format!("{stem}.{}", if json { "json" } else { "toml" }), &text);
        let plan = scratch().join(format!("{stem}.plan.json"));
        let (code, _, err) = run(&[Path::new("plan"), &scenario, Path::new("--out"), &plan], &[])?;
        if code == 0 {
            prop_assert!(plan.exists(), "a plan was written");
        } else {
            prop_assert!(!plan.exists(), "exit {code} leaves no plan: {err}");
        }
        let _ = std::fs::remove_file(&plan);
    }

    /// Mutated plan files, textually and structurally: verify, agent and track.
    #[test]
    fn mutated_plans(file in 0usize..64, m in mutation(), structural in any::<bool>()) {
        let files = corpus("plan");
        let source = &files[file % files.len()];
        let original = read(source);
        let text = if structural {
            let mut doc: Value = serde_json::from_str(&original).expect("reference JSON");
            mutate_json(&mut doc, &m);
            serde_json::to_string_pretty(&doc).expect("json")
        } else {
            mutate_text(&original, &m)
        };
        let plan = case_file(&format!("p{}-{file}.json", std::process::id()), &text);
        let scenario = root().join("examples").join(format!(
            "{}.toml",
            source.parent().and_then(|p| p.file_name()).map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
        ));
        let mut verify_args: Vec<&Path> = vec![Path::new("verify"), &plan, Path::new("--json")];
        if text.contains("\"continuum\"") && scenario.exists() {
            verify_args.extend([Path::new("--scenario"), scenario.as_path()]);
        }
        let (code, out, _) = run(&verify_args, &[])?;
        if code == 0 {
            motion_within_report(&text, &out)?;
        }
        run(&[Path::new("agent"), &plan], &["--index", "1"])?;
        run(&[Path::new("track"), &plan], &["--steps", "2000"])?;
    }

    /// Mutated trajectory CSVs: verify them.
    #[test]
    fn mutated_csvs(file in 0usize..64, m in mutation()) {
        let files = corpus("csv");
        let source = &files[file % files.len()];
        let text = mutate_text(&read(source), &m);
        let csv = case_file(&format!("c{}-{file}.csv", std::process::id()), &text);
        let (code, out, err) = run(&[Path::new("verify"), &csv], &[])?;
        if code == 2 {
            prop_assert!(err.contains(".csv"), "names the file: {err}");
            prop_assert!(!out.contains("PASS"), "no report for bad input");
        }
    }
}
