//! Writing the outputs: distinct files, written atomically, of bounded size.

use crate::{bad_input, Failure};
use formshift::path::GroupPath;
use formshift::timing::TimeLaw;
use formshift::trajectory::write_csv;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Where a file is, for comparing two names of it: its directory resolved (links,
/// `..`), and its own name. An output's directory must exist.
pub(crate) fn identity(path: &Path, role: &str) -> Result<PathBuf, Failure> {
    if let Ok(full) = path.canonicalize() {
        return Ok(full);
    }
    let name = path
        .file_name()
        .ok_or_else(|| bad_input(format!("{role} {}: not a file name", path.display())))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let dir = dir
        .canonicalize()
        .map_err(|e| bad_input(format!("{role} {}: cannot write there: {}: {e}", path.display(), dir.display())))?;
    Ok(dir.join(name))
}

/// Refuses, before any work, outputs that name the same file as each other or as an
/// input (`plan s.toml --out s.toml` would overwrite the scenario). `outputs` pairs
/// each option with its file.
pub(crate) fn distinct_outputs(inputs: &[&Path], outputs: &[(&str, &Option<PathBuf>)]) -> Result<(), Failure> {
    let mut seen: Vec<(String, PathBuf)> = Vec::new();
    for input in inputs {
        if let Ok(full) = input.canonicalize() {
            seen.push((format!("the input {}", input.display()), full));
        }
    }
    for (option, path) in outputs {
        let Some(path) = path else { continue };
        if written_through(path) {
            // A device takes any number of outputs (`--out /dev/null --csv /dev/null`).
            continue;
        }
        let full = identity(path, option)?;
        if let Some((other, _)) = seen.iter().find(|(_, p)| *p == full) {
            return Err(bad_input(format!("{option} {}: is the same file as {other}", path.display())));
        }
        seen.push((format!("{option} {}", path.display()), full));
    }
    Ok(())
}

/// Whether `path` names something that exists and is not a regular file (a device such
/// as /dev/null, a pipe): it is written through, never replaced by a regular file.
fn written_through(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// Writes every output only after all of them are rendered: a regular file through a
/// temporary file beside it renamed into place, so a failure leaves no partial file; a
/// device or pipe (`--out /dev/null`) written through, before any file is renamed, so
/// a failure there (/dev/full) leaves nothing either.
pub(crate) fn write_all(outputs: Vec<(PathBuf, Vec<u8>)>) -> Result<(), Failure> {
    let mut staged: Vec<(PathBuf, PathBuf)> = Vec::new();
    let discard = |staged: &[(PathBuf, PathBuf)]| {
        for (tmp, _) in staged {
            let _ = std::fs::remove_file(tmp);
        }
    };
    let (through, regular): (Vec<_>, Vec<_>) = outputs.iter().partition(|(path, _)| written_through(path));
    for (path, bytes) in regular {
        // The process id keeps two runs writing the same target apart.
        let tmp = path.with_file_name(format!(
            ".{}.{}.formshift-tmp",
            path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
            std::process::id()
        ));
        if let Err(e) = std::fs::write(&tmp, bytes) {
            let _ = std::fs::remove_file(&tmp);
            discard(&staged);
            return Err(bad_input(format!("{}: cannot write: {e}", path.display())));
        }
        staged.push((tmp, path.clone()));
    }
    for (path, bytes) in through {
        let written = std::fs::OpenOptions::new().write(true).open(path).and_then(|mut f| {
            f.write_all(bytes)?;
            f.flush()
        });
        if let Err(e) = written {
            discard(&staged);
            return Err(bad_input(format!("{}: cannot write: {e}", path.display())));
        }
    }
    for (i, (tmp, path)) in staged.iter().enumerate() {
        if let Err(e) = std::fs::rename(tmp, path) {
            discard(&staged[i..]);
            return Err(bad_input(format!("{}: cannot write: {e}", path.display())));
        }
    }
    Ok(())
}

pub(crate) fn csv_bytes<P: GroupPath<2>>(path: &P, law: &TimeLaw, samples: usize) -> Vec<u8> {
    let mut buf = Vec::new();
    write_csv(&mut buf, path, law, samples).expect("writing to memory cannot fail");
    buf
}

/// Most samples a CSV may have: 10 million sample times (with the agents, the rows
/// are bounded again by [`MAX_CSV_ROWS`]).
pub(crate) const MAX_SAMPLES: usize = 10_000_000;

/// Most rows a CSV may have (about 5 GB of text).
pub(crate) const MAX_CSV_ROWS: u64 = 100_000_000;

/// `--samples`: at least both ends, at most [`MAX_SAMPLES`].
pub(crate) fn check_samples(samples: usize) -> Result<(), Failure> {
    if samples < 2 {
        return Err(bad_input(format!("--samples must be at least 2 (both ends), got {samples}")));
    }
    if samples > MAX_SAMPLES {
        return Err(bad_input(format!(
            "--samples {samples} is more than {MAX_SAMPLES}: the CSV would take about {} of memory and disk",
            bytes(samples as f64 * 60.0)
        )));
    }
    Ok(())
}

/// `--samples` for `agents` agents: the rows within [`MAX_CSV_ROWS`].
pub(crate) fn check_rows(samples: usize, agents: usize) -> Result<(), Failure> {
    let rows = samples as u64 * agents as u64;
    if rows > MAX_CSV_ROWS {
        return Err(bad_input(format!(
            "--samples {samples} for {agents} agents is {rows} rows, more than {MAX_CSV_ROWS}: the CSV would take about {}; give fewer samples",
            bytes(rows as f64 * 60.0)
        )));
    }
    Ok(())
}

/// A byte count for a message.
pub(crate) fn bytes(b: f64) -> String {
    if b >= 1e9 {
        format!("{:.0} GB", b / 1e9)
    } else {
        format!("{:.0} MB", (b / 1e6).max(1.0))
    }
}
