//! Trajectory CSV files: `t,agent,x,y` (or `t,agent,x,y,z`), one row per agent per sample.

use crate::path::{check_points, PathError, MAX_COORDINATE, MIN_KNOT_GAP};
use crate::path::{GroupPath, Point};
use crate::timing::TimeLaw;
use std::io::Write;

/// Positions of all agents at increasing sample times. A value that exists is valid
/// (see [`Sampled::try_new`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Sampled<const D: usize> {
    /// Sample times, strictly increasing.
    pub(crate) times: Vec<f64>,
    /// Number of agents.
    pub(crate) agents: usize,
    /// `positions[i * agents + j]`: agent j at time i.
    pub(crate) positions: Vec<Point<D>>,
}

impl<const D: usize> Sampled<D> {
    /// Samples, if they are valid: one agent or more; two sample times or more, finite,
    /// each at least [`MIN_KNOT_GAP`] seconds after the one before; one position per
    /// time per agent (`[time * agents + agent]`), finite and within [`MAX_COORDINATE`].
    pub fn try_new(times: Vec<f64>, agents: usize, positions: Vec<Point<D>>) -> Result<Self, PathError> {
        if agents == 0 {
            return Err(PathError {
                key: "agents",
                agent: None,
                message: "must be at least 1".into(),
            });
        }
        if times.len() < 2 {
            return Err(PathError {
                key: "times",
                agent: None,
                message: format!("needs two sample times or more, has {}", times.len()),
            });
        }
        if let Some(i) = times.iter().position(|t| !t.is_finite()) {
            return Err(PathError {
                key: "times",
                agent: None,
                message: format!("sample {i} is {}, not a finite number", times[i]),
            });
        }
        if let Some(i) = times.windows(2).position(|w| !(w[1] - w[0] >= MIN_KNOT_GAP)) {
            return Err(PathError {
                key: "times",
                agent: None,
                message: format!(
                    "must increase by at least {MIN_KNOT_GAP:e} s: sample {} is at {} after {}",
                    i + 1,
                    times[i + 1],
                    times[i]
                ),
            });
        }
        if Some(positions.len()) != times.len().checked_mul(agents) {
            return Err(PathError {
                key: "positions",
                agent: None,
                message: format!(
                    "has {} entries; needs one per time per agent: {} times × {agents} agents",
                    positions.len(),
                    times.len()
                ),
            });
        }
        check_points(&positions, agents, "positions", "sample")?;
        Ok(Sampled { times, agents, positions })
    }

    /// Sample times, strictly increasing.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Number of agents.
    pub fn agents(&self) -> usize {
        self.agents
    }

    /// `positions()[i * agents + j]`: agent j at time i.
    pub fn positions(&self) -> &[Point<D>] {
        &self.positions
    }

    /// The times, the agent count and the positions, to change and build again with
    /// [`Sampled::try_new`].
    pub fn into_parts(self) -> (Vec<f64>, usize, Vec<Point<D>>) {
        (self.times, self.agents, self.positions)
    }
}

/// `count` (at least 2) evenly spaced times over [0, `duration`], both ends included
/// (the last exactly `duration`).
pub fn even_times(duration: f64, count: usize) -> Vec<f64> {
    let count = count.max(2);
    (0..count)
        .map(|i| {
            if i + 1 == count {
                duration
            } else {
                duration * i as f64 / (count - 1) as f64
            }
        })
        .collect()
}

/// Writes `samples` evenly spaced samples over [0, T] (both ends included).
pub fn write_csv<W: Write, const D: usize>(out: &mut W, path: &impl GroupPath<D>, law: &TimeLaw, samples: usize) -> std::io::Result<()> {
    let ids: Vec<usize> = (0..path.agent_count()).collect();
    write_csv_with_ids(out, path, law, samples, &ids)
}

/// As [`write_csv`], with `ids[j]` written as the agent index of path agent j (for
/// example one agent's own trajectory under its index in the whole group).
pub fn write_csv_with_ids<W: Write, const D: usize>(
    out: &mut W,
    path: &impl GroupPath<D>,
    law: &TimeLaw,
    samples: usize,
    ids: &[usize],
) -> std::io::Result<()> {
    let names = ["x", "y", "z"];
    let mut w = csv::Writer::from_writer(out);
    let mut header = vec!["t".to_string(), "agent".to_string()];
    header.extend(names.iter().take(D).map(|s| s.to_string()));
    w.write_record(&header)?;
    let mut row: Vec<String> = Vec::with_capacity(D + 2);
    for t in even_times(law.duration, samples) {
        let s = law.s(t);
        for (j, id) in ids.iter().enumerate().take(path.agent_count()) {
            let p = path.position(j, s);
            row.clear();
            row.push(t.to_string());
            row.push(id.to_string());
            row.extend(p.iter().map(|x| x.to_string()));
            w.write_record(&row)?;
        }
    }
    w.flush()?;
    Ok(())
}

/// Writes every `stride`-th sample time of sampled trajectories (the first and, when
/// `stride` divides the sample count minus one, the last included), in the same format.
pub fn write_sampled_csv<W: Write, const D: usize>(out: &mut W, sampled: &Sampled<D>, stride: usize) -> std::io::Result<()> {
    let names = ["x", "y", "z"];
    let mut w = csv::Writer::from_writer(out);
    let mut header = vec!["t".to_string(), "agent".to_string()];
    header.extend(names.iter().take(D).map(|s| s.to_string()));
    w.write_record(&header)?;
    let n = sampled.agents;
    let mut row: Vec<String> = Vec::with_capacity(D + 2);
    for i in (0..sampled.times.len()).step_by(stride.max(1)) {
        for j in 0..n {
            row.clear();
            row.push(sampled.times[i].to_string());
            row.push(j.to_string());
            row.extend(sampled.positions[i * n + j].iter().map(|x| x.to_string()));
            w.write_record(&row)?;
        }
    }
    w.flush()?;
    Ok(())
}

/// A CSV problem, with the line it is on.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct CsvError {
    /// 1-based line number (1 is the header).
    pub line: u64,
    /// What is wrong.
    pub message: String,
}

/// Sampled trajectories of either dimension.
#[derive(Clone, Debug, PartialEq)]
pub enum AnySampled {
    /// `t,agent,x,y`.
    Planar(Sampled<2>),
    /// `t,agent,x,y,z`.
    Spatial(Sampled<3>),
}

/// Reads a trajectory CSV. Rows may come in any order; every sample time must list
/// every agent 0..n-1 exactly once.
pub fn read_csv(text: &str) -> Result<AnySampled, CsvError> {
    let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| CsvError {
            line: 1,
            message: e.to_string(),
        })?
        .iter()
        .map(|h| h.to_ascii_lowercase())
        .collect();
    let dim = match header.iter().map(String::as_str).collect::<Vec<_>>().as_slice() {
        ["t", "agent", "x", "y"] => 2,
        ["t", "agent", "x", "y", "z"] => 3,
        _ => {
            return Err(CsvError {
                line: 1,
                message: format!("header must be t,agent,x,y or t,agent,x,y,z, got {}", header.join(",")),
            })
        }
    };
    let mut rows: Vec<(f64, usize, [f64; 3], u64)> = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| CsvError {
            line: e.position().map(|p| p.line()).unwrap_or(0),
            message: e.to_string(),
        })?;
        let line = record.position().map(|p| p.line()).unwrap_or(0);
        let bad = |message: String| CsvError { line, message };
        if record.len() != dim + 2 {
            return Err(bad(format!("expected {} fields, got {}", dim + 2, record.len())));
        }
        let num = |i: usize| -> Result<f64, CsvError> {
            let v: f64 = record[i]
                .parse()
                .map_err(|_| bad(format!("{} = \"{}\" is not a number", header[i], &record[i])))?;
            if !v.is_finite() {
                Err(bad(format!("{} = {v} is not finite", header[i])))
            } else if v.abs() > MAX_COORDINATE {
                Err(bad(format!(
                    "{} = {v:e} is larger than {MAX_COORDINATE:e}: use larger units",
                    header[i]
                )))
            } else {
                Ok(v)
            }
        };
        let t = num(0)?;
        let agent: usize = record[1]
            .parse()
            .map_err(|_| bad(format!("agent = \"{}\" is not a non-negative integer", &record[1])))?;
        let mut p = [0.0; 3];
        for (c, value) in p.iter_mut().take(dim).enumerate() {
            *value = num(2 + c)?;
        }
        rows.push((t, agent, p, line));
    }
    if rows.is_empty() {
        return Err(CsvError {
            line: 1,
            message: "no rows".into(),
        });
    }
    // Every time lists agents 0..n-1, so an index of at least the row count is a gap.
    if let Some(r) = rows.iter().find(|r| r.1 >= rows.len()) {
        return Err(CsvError {
            line: r.3,
            message: format!(
                "agent {} cannot be: the file has {} rows, and every sample time lists agents 0, 1, … each once",
                r.1,
                rows.len()
            ),
        });
    }
    let agents = rows.iter().map(|r| r.1).max().unwrap_or(0) + 1;
    rows.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    let mut times = Vec::new();
    let mut positions: Vec<[f64; 3]> = Vec::new();
    for chunk in rows.chunk_by(|x, y| x.0 == y.0) {
        let t = chunk[0].0;
        if chunk.len() != agents || chunk.iter().enumerate().any(|(k, r)| r.1 != k) {
            // The rows are sorted by agent: the first out of place is a gap or a repeat
            // (found in one pass, whatever the largest index is).
            let line = chunk[0].3;
            let message = match chunk.iter().enumerate().find(|(k, r)| r.1 != *k) {
                Some((k, r)) if r.1 > k => format!("time {} has no row for agent {k}", crate::number(t)),
                Some((_, r)) => format!("time {} lists agent {} twice", crate::number(t), r.1),
                None => format!("time {} has no row for agent {}", crate::number(t), chunk.len()),
            };
            return Err(CsvError { line, message });
        }
        if let Some(&previous) = times.last() {
            if !(t - previous >= MIN_KNOT_GAP) {
                return Err(CsvError {
                    line: chunk[0].3,
                    message: format!(
                        "time {} is less than {MIN_KNOT_GAP:e} s after the sample time {}",
                        crate::number(t),
                        crate::number(previous)
                    ),
                });
            }
        }
        times.push(t);
        positions.extend(chunk.iter().map(|r| r.2));
    }
    if times.len() < 2 {
        return Err(CsvError {
            line: 2,
            message: "needs at least two sample times".into(),
        });
    }
    fn take<const D: usize>(p: &[[f64; 3]]) -> Vec<Point<D>> {
        p.iter().map(|q| std::array::from_fn(|c| q[c])).collect()
    }
    // Every invariant was checked row by row above, with its line.
    let invalid = |e: PathError| CsvError {
        line: 1,
        message: e.to_string(),
    };
    Ok(if dim == 2 {
        AnySampled::Planar(Sampled::try_new(times, agents, take(&positions)).map_err(invalid)?)
    } else {
        AnySampled::Spatial(Sampled::try_new(times, agents, take(&positions)).map_err(invalid)?)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::HermitePath;
    use crate::timing::LawShape;

    #[test]
    fn written_csv_reads_back() {
        let path = HermitePath::<2>::try_new(
            vec![0.0, 1.0],
            2,
            vec![[0.0, 0.0], [1.0, 0.0], [0.0, 2.0], [1.0, 2.0]],
            vec![[0.0, 2.0], [0.0, 2.0], [0.0, 2.0], [0.0, 2.0]],
        )
        .expect("a valid test path");
        let law = TimeLaw::new(LawShape::Linear, 4.0);
        let mut buf = Vec::new();
        write_csv(&mut buf, &path, &law, 5).expect("write to memory");
        let text = String::from_utf8(buf).expect("utf-8");
        assert!(text.starts_with("t,agent,x,y\n"), "header: {text}");
        assert_eq!(text.lines().count(), 1 + 5 * 2, "one row per agent per sample");
        let AnySampled::Planar(s) = read_csv(&text).expect("reads back") else {
            panic!("planar")
        };
        assert_eq!(s.times, vec![0.0, 1.0, 2.0, 3.0, 4.0], "sample times include both ends");
        assert_eq!(s.positions[9], [1.0, 2.0], "last agent at its goal");
    }

    #[test]
    fn bad_rows_name_their_line() {
        let e = read_csv("t,agent,x,y\n0,0,1,2\n0,1,x,2\n").expect_err("not a number");
        assert_eq!(e.line, 3, "{e}");
        let e = read_csv("t,agent,x,y\n0,0,1,2\n0,1,1,3\n1,0,2,2\n").expect_err("missing agent");
        assert!(e.message.contains("agent 1"), "{e}");
        let e = read_csv("time,id,x,y\n").expect_err("bad header");
        assert_eq!(e.line, 1, "{e}");
    }

    #[test]
    fn invalid_samples_are_refused() {
        let key = |r: Result<Sampled<2>, PathError>| r.expect_err("invalid").key;
        assert_eq!(key(Sampled::try_new(vec![0.0, 1.0], 0, vec![])), "agents", "no agent");
        assert_eq!(key(Sampled::try_new(vec![0.0], 1, vec![[0.0; 2]])), "times", "one time");
        assert_eq!(
            key(Sampled::try_new(vec![0.0, 0.0], 1, vec![[0.0; 2]; 2])),
            "times",
            "repeated time"
        );
        assert_eq!(key(Sampled::try_new(vec![0.0, 1.0], 1, vec![[0.0; 2]; 3])), "positions", "length");
        assert_eq!(
            key(Sampled::try_new(vec![0.0, 1.0], 1, vec![[0.0; 2], [1e160, 0.0]])),
            "positions",
            "huge"
        );
        assert!(Sampled::try_new(vec![0.0, 1.0], 1, vec![[0.0; 2]; 2]).is_ok(), "valid");
        let e = read_csv("t,agent,x,y\n0,0,0,0\n1e-19,0,1,1\n").expect_err("times too close");
        assert_eq!(e.line, 3, "{e}");
        let e = read_csv("t,agent,x,y\n0,0,0,0\n0,0,1,0\n1,0,0,1\n1,1,1,1\n").expect_err("agent 0 twice");
        assert!(e.message.contains("agent 0 twice"), "{e}");
    }
}
