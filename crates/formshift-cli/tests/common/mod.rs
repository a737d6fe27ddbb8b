//! Helpers shared by the command-line tests: the binary, the shipped examples and a
//! scratch folder per test.

#![allow(dead_code)] // each test file uses its own share of these

use std::path::{Path, PathBuf};
use std::process::Command;

/// The `formshift` binary under test.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_formshift"))
}

/// The repository's root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A shipped example by its file name.
pub fn example(name: &str) -> PathBuf {
    root().join("examples").join(name)
}

/// An empty folder of its own for a test: `group` names the test file, `tag` the test.
pub fn scratch(group: &str, tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("formshift-{group}-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Runs a command: its exit code, stdout and stderr; a panic fails the test.
pub fn run(cmd: &mut Command) -> (i32, String, String) {
    let out = cmd.output().expect("runs");
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert!(!stderr.contains("panicked"), "no panic: {stderr}");
    (out.status.code().expect("exit code"), stdout, stderr)
}

/// `formshift agent` on `plan` for agent `k`: exit 0, no distance from the centralised
/// plan at the knots, and its CSV rows exactly the agent's rows of the plan's `csv`
/// (written with the default samples).
pub fn assert_agent_rebuilds(plan: &Path, csv: &Path, dir: &Path, k: usize) {
    let own = dir.join(format!("agent{k}.csv"));
    let (code, out, err) = run(bin().arg("agent").arg(plan).args(["--index", &k.to_string(), "--csv"]).arg(&own));
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.contains("largest distance from the centralised plan at the knots: 0.000e0"),
        "{out}"
    );
    let group = std::fs::read_to_string(csv).expect("the plan's CSV");
    let mine: Vec<&str> = group
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(1) == Some(&k.to_string()))
        .collect();
    let own_text = std::fs::read_to_string(&own).expect("the agent's CSV");
    assert_eq!(
        own_text.lines().skip(1).collect::<Vec<_>>(),
        mine,
        "agent {k}: the same samples as the plan's CSV"
    );
}
