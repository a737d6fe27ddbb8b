//! Every shipped example gives the same plan, trajectories, verifier report and exit
//! code as the committed reference outputs in `tests/reference/<example>/`.
//!
//! Numbers are compared to 1e-9 relative (1e-12 absolute), text exactly; the plan
//! summary's planning time is masked. After a deliberate change of outputs, rewrite the
//! references with `FORMSHIFT_BLESS=1 cargo test -p formshift-cli --test reference` and
//! review the diff.

mod common;
use common::{bin, root};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn blessing() -> bool {
    std::env::var_os("FORMSHIFT_BLESS").is_some_and(|v| v == "1")
}

/// Masks what changes from run to run: the planning time in the summary.
fn mask(stdout: &str) -> String {
    stdout
        .lines()
        .map(|line| match line.find(" s to plan)") {
            Some(end) => {
                let start = line[..end].rfind(", ").map_or(0, |i| i + 2);
                format!("{}<seconds>{}", &line[..start], &line[end..])
            }
            None => line.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-12 + 1e-9 * a.abs().max(b.abs())
}

/// Differences between two JSON values, numbers within tolerance, by path.
fn json_diff(path: &str, a: &Value, b: &Value, out: &mut Vec<String>) {
    if out.len() > 10 {
        return;
    }
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap_or(f64::NAN), y.as_f64().unwrap_or(f64::NAN));
            if !close(x, y) {
                out.push(format!("{path}: {x} now, {y} in the reference"));
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                json_diff(&format!("{path}[{i}]"), p, q, out);
            }
        }
        (Value::Object(x), Value::Object(y)) if x.len() == y.len() => {
            for (k, p) in x {
                match y.get(k) {
                    Some(q) => json_diff(&format!("{path}.{k}"), p, q, out),
                    None => out.push(format!("{path}.{k}: not in the reference")),
                }
            }
        }
        _ if a == b => {}
        _ => out.push(format!("{path}: {a} now, {b} in the reference")),
    }
}

/// Differences between two CSV texts, numeric fields within tolerance.
fn csv_diff(a: &str, b: &str, out: &mut Vec<String>) {
    let (la, lb): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
    if la.len() != lb.len() {
        out.push(format!("{} lines now, {} in the reference", la.len(), lb.len()));
        return;
    }
    for (i, (x, y)) in la.iter().zip(&lb).enumerate() {
        let same = x.split(',').count() == y.split(',').count()
            && x.split(',')
                .zip(y.split(','))
                .all(|(p, q)| match (p.parse::<f64>(), q.parse::<f64>()) {
                    (Ok(p), Ok(q)) => close(p, q),
                    _ => p == q,
                });
        if !same {
            out.push(format!("line {}: \"{x}\" now, \"{y}\" in the reference", i + 1));
            if out.len() > 10 {
                return;
            }
        }
    }
}

/// Compares `now` with the reference file (or writes it when blessing).
fn check(reference: &Path, now: &str, kind: &str, failures: &mut Vec<String>) {
    if blessing() {
        std::fs::write(reference, now).expect("write reference");
        return;
    }
    let Ok(expected) = std::fs::read_to_string(reference) else {
        failures.push(format!("{}: missing (FORMSHIFT_BLESS=1 writes it)", reference.display()));
        return;
    };
    let mut diffs = Vec::new();
    match kind {
        "json" => match (serde_json::from_str::<Value>(now), serde_json::from_str::<Value>(&expected)) {
            (Ok(a), Ok(b)) => json_diff("", &a, &b, &mut diffs),
            _ => diffs.push("not JSON".into()),
        },
        "csv" => csv_diff(now, &expected, &mut diffs),
        _ => {
            if now != expected {
                diffs.push(format!("now:\n{now}\nreference:\n{expected}"));
            }
        }
    }
    if !diffs.is_empty() {
        failures.push(format!("{}:\n  {}", reference.display(), diffs.join("\n  ")));
    }
}

fn is_continuum(scenario: &Path) -> bool {
    let text = std::fs::read_to_string(scenario).expect("example");
    text.contains("method = \"continuum\"") || text.contains("\"method\": \"continuum\"")
}

#[test]
fn every_example_gives_its_reference_outputs() {
    let examples = root().join("examples");
    let references = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference");
    let scratch = std::env::temp_dir().join(format!("formshift-reference-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&scratch);
    std::fs::create_dir_all(&scratch).expect("scratch");
    let mut names: Vec<PathBuf> = std::fs::read_dir(&examples)
        .expect("examples")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml" || e == "json"))
        .collect();
    names.sort();
    assert!(names.len() >= 16, "the shipped examples: {names:?}");
    let mut failures = Vec::new();
    for scenario in &names {
        let stem = scenario.file_stem().expect("name").to_string_lossy().into_owned();
        let dir = references.join(&stem);
        if blessing() {
            std::fs::create_dir_all(&dir).expect("reference dir");
        }
        let (plan, csv) = (scratch.join(format!("{stem}.json")), scratch.join(format!("{stem}.csv")));
        let output = bin()
            .arg("plan")
            .arg(scenario)
            .arg("--out")
            .arg(&plan)
            .arg("--csv")
            .arg(&csv)
            .args(["--samples", "21"])
            .output()
            .expect("runs");
        let code = output.status.code().unwrap_or(-1);
        let stderr = String::from_utf8_lossy(&output.stderr).replace(&*root().to_string_lossy(), "<root>");
        let outcome = format!("exit {code}\n{stderr}");
        check(&dir.join("outcome.txt"), &outcome, "text", &mut failures);
        check(
            &dir.join("stdout.txt"),
            &mask(&String::from_utf8_lossy(&output.stdout)),
            "text",
            &mut failures,
        );
        if code != 0 {
            assert!(!plan.exists() && !csv.exists(), "{stem}: a refused plan writes nothing");
            continue;
        }
        check(
            &dir.join("plan.json"),
            &std::fs::read_to_string(&plan).expect("plan"),
            "json",
            &mut failures,
        );
        check(
            &dir.join("traj.csv"),
            &std::fs::read_to_string(&csv).expect("csv"),
            "csv",
            &mut failures,
        );
        let mut verify = bin();
        verify.arg("verify").arg(&plan).arg("--json");
        if is_continuum(scenario) {
            verify.arg("--scenario").arg(scenario);
        }
        let report = verify.output().expect("runs");
        assert_eq!(report.status.code(), Some(0), "{stem}: the plan verifies");
        check(
            &dir.join("verify.json"),
            &String::from_utf8_lossy(&report.stdout),
            "json",
            &mut failures,
        );
    }
    let _ = std::fs::remove_dir_all(&scratch);
    assert!(failures.is_empty(), "outputs differ from the references:\n{}", failures.join("\n"));
}

/// The plan crate's golden files are what `formshift plan` writes for the scenario
/// beside each (numbers to 1e-9): the writer and the reader's golden file stay one format.
#[test]
fn every_golden_scenario_gives_its_golden_plan() {
    let golden = root().join("crates/formshift-plan/tests/golden");
    let scratch = std::env::temp_dir().join(format!("formshift-golden-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&scratch);
    std::fs::create_dir_all(&scratch).expect("scratch");
    let mut names: Vec<PathBuf> = std::fs::read_dir(&golden)
        .expect("golden")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 11, "the golden scenarios: {names:?}");
    let mut failures = Vec::new();
    for scenario in &names {
        let stem = scenario.file_stem().expect("name").to_string_lossy().into_owned();
        let plan = scratch.join(format!("{stem}.json"));
        let output = bin().arg("plan").arg(scenario).arg("--out").arg(&plan).output().expect("runs");
        assert_eq!(output.status.code(), Some(0), "{stem}: {}", String::from_utf8_lossy(&output.stderr));
        check(
            &golden.join(format!("{stem}.json")),
            &std::fs::read_to_string(&plan).expect("plan"),
            "json",
            &mut failures,
        );
    }
    let _ = std::fs::remove_dir_all(&scratch);
    assert!(failures.is_empty(), "plans differ from the golden files:\n{}", failures.join("\n"));
}
