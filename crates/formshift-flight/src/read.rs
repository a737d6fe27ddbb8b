//! Flyable files read back as their clients read them, whoever wrote them: every
//! drone's trajectory as the degree-7 pieces it flies.
//!
//! - A folder of Crazyswarm CSVs (`uav_trajectory.py`): every `*.csv` in it, one drone
//!   each, in the natural order of their names (`agent2` before `agent10`); 33 columns,
//!   `duration` then x, y, z, yaw coefficients in ascending powers.
//! - A cflib JSON file as `formshift export --format cflib` writes it: `Poly4D` pieces,
//!   or the compressed form (each number taken as cflib takes it, `int(value * 1000)`,
//!   and the segments rebuilt in float32 as the firmware does,
//!   [`crate::compressed::firmware_pieces`]).
//! - A Skybrush `.skyc` (a ZIP): `show.json` at its root with every `$ref` resolved
//!   inside the archive, each drone's `settings.trajectory`: keyframes relative to its
//!   `takeoffTime`, each ending a line, quadratic or cubic Bézier segment (0, 1 or 2
//!   inner control points), the first point held before the first keyframe and the last
//!   after the end (`packages/show-format/src/trajectory.ts` in skybrush-io/skybrush.js).
//!   Lights, yaw and other assets are not read.

use crate::compressed::{firmware_pieces, Drone};
use formshift_motion::fit::elevated;
use formshift_motion::path::Point;
use formshift_motion::poly::{Piece, PiecewisePoly, COEFFICIENTS};
use serde_json::Value;
use std::io::Read;
use std::path::Path;

/// Which client's file it was.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShowFormat {
    /// A folder of Crazyswarm trajectory CSVs.
    Crazyswarm,
    /// cflib `Poly4D` pieces.
    Cflib,
    /// cflib's compressed segments.
    CflibCompressed,
    /// A Skybrush compiled show.
    Skyc,
}

impl ShowFormat {
    /// In words.
    pub fn words(self) -> &'static str {
        match self {
            ShowFormat::Crazyswarm => "Crazyswarm trajectory CSVs",
            ShowFormat::Cflib => "cflib Poly4D pieces",
            ShowFormat::CflibCompressed => "cflib compressed segments",
            ShowFormat::Skyc => "Skybrush show",
        }
    }
}

/// A show: every drone's name and trajectory.
#[derive(Clone, Debug)]
pub struct Show {
    /// The format read.
    pub format: ShowFormat,
    /// The show's title, if it has one.
    pub title: Option<String>,
    /// Each drone's name, in the file's order.
    pub names: Vec<String>,
    /// Each drone's trajectory from t = 0 (the show's start), in the same order.
    pub drones: Vec<PiecewisePoly<3>>,
    /// Whether the drone evaluates the pieces in float32 (the Crazyflie formats).
    pub float32: bool,
    /// A Skybrush show's `settings.validation`, as written.
    pub validation: Option<Value>,
    /// A Skybrush show's `environment.type` ("outdoor" when absent).
    pub environment: Option<String>,
}

/// Why a show cannot be read: the entry (a file, an archive's entry, a key path) and,
/// where it is one drone's, the drone.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{entry}{}: {message}", drone.map_or(String::new(), |d| format!(": drone {d}")))]
pub struct ReadError {
    /// The file or entry at fault, with the key where there is one.
    pub entry: String,
    /// The drone, by its index in the file.
    pub drone: Option<usize>,
    /// What is wrong.
    pub message: String,
}

fn error(entry: impl Into<String>, drone: Option<usize>, message: impl Into<String>) -> ReadError {
    ReadError {
        entry: entry.into(),
        drone,
        message: message.into(),
    }
}

/// Reads a folder of Crazyswarm CSVs, a `.skyc` (any ZIP) or a cflib JSON file.
pub fn read_path(path: &Path) -> Result<Show, ReadError> {
    let name = path.display().to_string();
    if path.is_dir() {
        return read_crazyswarm(path);
    }
    let bytes = std::fs::read(path).map_err(|e| error(&name, None, format!("cannot read: {e}")))?;
    if bytes.starts_with(b"PK") {
        return read_skyc(&bytes, &name);
    }
    let text = String::from_utf8(bytes).map_err(|_| error(&name, None, "neither a ZIP (.skyc) nor JSON text"))?;
    read_cflib(&text, &name)
}

/// Natural order of names: digit runs compare as numbers.
fn natural_key(name: &str) -> Vec<(String, u128)> {
    let mut key = Vec::new();
    let mut text = String::new();
    let mut digits = String::new();
    for ch in name.chars() {
        if ch.is_ascii_digit() {
            digits.push(ch);
        } else {
            if !digits.is_empty() {
                key.push((std::mem::take(&mut text), digits.parse().unwrap_or(u128::MAX)));
                digits.clear();
            }
            text.push(ch);
        }
    }
    key.push((text, digits.parse().unwrap_or(0)));
    key
}

/// A folder of Crazyswarm CSVs.
pub fn read_crazyswarm(dir: &Path) -> Result<Show, ReadError> {
    let folder = dir.display().to_string();
    let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| error(&folder, None, format!("cannot read the folder: {e}")))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("csv")) && p.is_file())
        .collect();
    files.sort_by_key(|p| natural_key(&p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()));
    if files.is_empty() {
        return Err(error(&folder, None, "holds no .csv trajectory"));
    }
    let mut show = Show {
        format: ShowFormat::Crazyswarm,
        title: dir.file_name().map(|n| n.to_string_lossy().into_owned()),
        names: Vec::new(),
        drones: Vec::new(),
        float32: true,
        validation: None,
        environment: None,
    };
    for (k, file) in files.iter().enumerate() {
        let entry = file.display().to_string();
        let text = std::fs::read_to_string(file).map_err(|e| error(&entry, Some(k), format!("cannot read: {e}")))?;
        show.drones.push(crazyswarm_pieces(&text, &entry, k)?);
        show.names
            .push(file.file_stem().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default());
    }
    Ok(show)
}

/// A number that must be finite.
fn finite(x: f64, entry: &str, drone: usize, what: &str) -> Result<f64, ReadError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(error(entry, Some(drone), format!("{what}: {x} is not a finite number")))
    }
}

/// One Crazyswarm CSV's pieces.
fn crazyswarm_pieces(text: &str, entry: &str, drone: usize) -> Result<PiecewisePoly<3>, ReadError> {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines.next().ok_or_else(|| error(entry, Some(drone), "is empty"))?;
    if !header.trim_start().starts_with("duration") {
        return Err(error(entry, Some(drone), "the header must start with `duration`"));
    }
    let mut pieces = Vec::new();
    for (row, line) in lines.enumerate() {
        let at = format!("{entry}: row {}", row + 1);
        let values: Vec<f64> = line
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| error(&at, Some(drone), "a value is not a number"))?;
        if values.len() != 1 + 4 * COEFFICIENTS {
            return Err(error(&at, Some(drone), format!("has {} columns, needs 33", values.len())));
        }
        let duration = finite(values[0], &at, drone, "duration")?;
        if !(duration > 0.0) {
            return Err(error(&at, Some(drone), format!("duration {duration} must be positive")));
        }
        let mut coefficients = [[0.0; COEFFICIENTS]; 3];
        for (c, axis) in coefficients.iter_mut().enumerate() {
            for (j, x) in axis.iter_mut().enumerate() {
                *x = finite(values[1 + c * COEFFICIENTS + j], &at, drone, "a coefficient")?;
            }
        }
        pieces.push(Piece { duration, coefficients });
    }
    PiecewisePoly::new(pieces).ok_or_else(|| error(entry, Some(drone), "has no piece"))
}

/// A key of an object, or an error naming it.
fn field<'a>(v: &'a Value, key: &str, entry: &str, drone: Option<usize>) -> Result<&'a Value, ReadError> {
    v.get(key).ok_or_else(|| error(format!("{entry}: {key}"), drone, "is missing"))
}

/// A list of numbers of the given length.
fn numbers(v: &Value, len: Option<usize>, entry: &str, drone: usize) -> Result<Vec<f64>, ReadError> {
    let list = v.as_array().ok_or_else(|| error(entry, Some(drone), "must be a list of numbers"))?;
    if let Some(n) = len.filter(|&n| n != list.len()) {
        return Err(error(entry, Some(drone), format!("has {} numbers, needs {n}", list.len())));
    }
    list.iter()
        .map(|x| x.as_f64().filter(|x| x.is_finite()))
        .collect::<Option<Vec<f64>>>()
        .ok_or_else(|| error(entry, Some(drone), "must hold finite numbers"))
}

/// A cflib JSON file (Poly4D pieces or compressed segments per drone).
pub fn read_cflib(text: &str, name: &str) -> Result<Show, ReadError> {
    let root: Value = serde_json::from_str(text).map_err(|e| error(name, None, format!("not JSON: {e}")))?;
    let drones = field(&root, "drones", name, None)?
        .as_array()
        .ok_or_else(|| error(format!("{name}: drones"), None, "must be a list"))?;
    if drones.is_empty() {
        return Err(error(format!("{name}: drones"), None, "is empty"));
    }
    let compressed = drones.iter().any(|d| d.get("format").and_then(Value::as_str) == Some("compressed"));
    let mut show = Show {
        format: if compressed {
            ShowFormat::CflibCompressed
        } else {
            ShowFormat::Cflib
        },
        title: None,
        names: Vec::new(),
        drones: Vec::new(),
        float32: true,
        validation: None,
        environment: None,
    };
    for (k, d) in drones.iter().enumerate() {
        let pieces = if compressed {
            compressed_pieces(d, name, k)?
        } else {
            poly4d_pieces(d, name, k)?
        };
        show.drones.push(pieces);
        show.names.push(d.get("id").map_or(format!("drone{k}"), |id| format!("id {id}")));
    }
    Ok(show)
}

fn poly4d_pieces(d: &Value, name: &str, k: usize) -> Result<PiecewisePoly<3>, ReadError> {
    let list = field(d, "pieces", name, Some(k))?
        .as_array()
        .ok_or_else(|| error(format!("{name}: pieces"), Some(k), "must be a list"))?;
    let mut pieces = Vec::new();
    for (i, p) in list.iter().enumerate() {
        let at = format!("{name}: pieces[{i}]");
        let duration = field(p, "duration", &at, Some(k))?
            .as_f64()
            .filter(|x| x.is_finite() && *x > 0.0)
            .ok_or_else(|| error(format!("{at}: duration"), Some(k), "must be a positive number"))?;
        let mut coefficients = [[0.0; COEFFICIENTS]; 3];
        for (c, axis) in ["x", "y", "z"].iter().enumerate() {
            let values = numbers(field(p, axis, &at, Some(k))?, Some(COEFFICIENTS), &format!("{at}: {axis}"), k)?;
            coefficients[c].copy_from_slice(&values);
        }
        pieces.push(Piece { duration, coefficients });
    }
    PiecewisePoly::new(pieces).ok_or_else(|| error(format!("{name}: pieces"), Some(k), "has no piece"))
}

/// cflib's `int(value * 1000)`: truncation towards zero, within int16.
fn truncated_i16(x: f64, entry: &str, k: usize) -> Result<i16, ReadError> {
    let v = (x * 1000.0).trunc();
    if (f64::from(i16::MIN)..=f64::from(i16::MAX)).contains(&v) {
        Ok(v as i16)
    } else {
        Err(error(entry, Some(k), format!("{x} m is outside ±32.767 m")))
    }
}

fn compressed_pieces(d: &Value, name: &str, k: usize) -> Result<PiecewisePoly<3>, ReadError> {
    let start = numbers(field(d, "start", name, Some(k))?, Some(4), &format!("{name}: start"), k)?;
    let mut drone = Drone {
        start: [0; 3],
        segments: Vec::new(),
    };
    for (stored, x) in drone.start.iter_mut().zip(&start) {
        *stored = truncated_i16(*x, &format!("{name}: start"), k)?;
    }
    let list = field(d, "segments", name, Some(k))?
        .as_array()
        .ok_or_else(|| error(format!("{name}: segments"), Some(k), "must be a list"))?;
    for (i, s) in list.iter().enumerate() {
        let at = format!("{name}: segments[{i}]");
        let duration = field(s, "duration", &at, Some(k))?
            .as_f64()
            .filter(|x| x.is_finite() && *x >= 0.0)
            .ok_or_else(|| error(format!("{at}: duration"), Some(k), "must be a number ≥ 0"))?;
        let ms = (duration * 1000.0).trunc();
        if ms == 0.0 {
            // The end marker.
            break;
        }
        if ms > f64::from(u16::MAX) {
            return Err(error(format!("{at}: duration"), Some(k), format!("{duration} s is over 65.535 s")));
        }
        let mut axes = [[0i16; 7]; 3];
        for (c, axis) in ["x", "y", "z"].iter().enumerate() {
            let values = numbers(field(s, axis, &at, Some(k))?, Some(7), &format!("{at}: {axis}"), k)?;
            for (j, v) in values.iter().enumerate() {
                axes[c][j] = truncated_i16(*v, &format!("{at}: {axis}"), k)?;
            }
        }
        drone.segments.push((ms as u16, axes));
    }
    if drone.segments.is_empty() {
        return Err(error(format!("{name}: segments"), Some(k), "has no segment before the end marker"));
    }
    Ok(firmware_pieces(&drone))
}

/// The most nested `$ref`s followed (a cycle ends there).
const MAX_REF_DEPTH: usize = 16;

/// The archive's entries by name.
struct Archive<'a> {
    zip: zip::ZipArchive<std::io::Cursor<&'a [u8]>>,
    name: String,
}

impl Archive<'_> {
    fn entry_json(&mut self, entry: &str) -> Result<Value, ReadError> {
        let mut file = self
            .zip
            .by_name(entry)
            .map_err(|_| error(format!("{}: {entry}", self.name), None, "no such entry in the archive"))?;
        let mut text = String::new();
        file.read_to_string(&mut text)
            .map_err(|e| error(format!("{}: {entry}", self.name), None, format!("cannot read: {e}")))?;
        if entry.ends_with(".yaml") || entry.ends_with(".yml") {
            return Err(error(format!("{}: {entry}", self.name), None, "YAML entries are not read"));
        }
        serde_json::from_str(&text).map_err(|e| error(format!("{}: {entry}", self.name), None, format!("not JSON: {e}")))
    }

    /// `value` with every `{"$ref": …}` replaced by the entry it names, relative to
    /// the entry `base` it was found in.
    fn resolve(&mut self, value: Value, base: &str, depth: usize) -> Result<Value, ReadError> {
        match value {
            Value::Object(map) => {
                if let Some(Value::String(target)) = map.get("$ref") {
                    if depth >= MAX_REF_DEPTH {
                        return Err(error(format!("{}: {base}", self.name), None, "`$ref`s nest too deep (a cycle?)"));
                    }
                    let entry = ref_entry(target, base).ok_or_else(|| {
                        error(
                            format!("{}: {base}", self.name),
                            None,
                            format!("`$ref` {target:?} points outside the archive"),
                        )
                    })?;
                    let found = self.entry_json(&entry)?;
                    return self.resolve(found, &entry, depth + 1);
                }
                let mut out = serde_json::Map::new();
                for (k, v) in map {
                    out.insert(k, self.resolve(v, base, depth)?);
                }
                Ok(Value::Object(out))
            }
            Value::Array(list) => list
                .into_iter()
                .map(|v| self.resolve(v, base, depth))
                .collect::<Result<Vec<_>, _>>()
                .map(Value::Array),
            other => Ok(other),
        }
    }
}

/// The archive entry a `$ref` names, relative to the entry `base`: `zip:` or a relative
/// path, no fragment but an empty one; `None` when it leaves the archive (an absolute
/// path, another scheme, `..` above the root).
fn ref_entry(target: &str, base: &str) -> Option<String> {
    let target = target.strip_prefix("zip:").unwrap_or(target);
    let (path, fragment) = target.split_once('#').unwrap_or((target, ""));
    if !(fragment.is_empty() || fragment == "/") || path.starts_with('/') || path.contains("://") || path.contains(':') {
        return None;
    }
    let mut parts: Vec<&str> = base.split('/').collect();
    parts.pop();
    for part in path.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                parts.pop()?;
            }
            p => parts.push(p),
        }
    }
    (!parts.is_empty()).then(|| parts.join("/"))
}

/// A Skybrush `.skyc`.
pub fn read_skyc(bytes: &[u8], name: &str) -> Result<Show, ReadError> {
    let zip = zip::ZipArchive::new(std::io::Cursor::new(bytes)).map_err(|e| error(name, None, format!("not a ZIP archive: {e}")))?;
    let mut archive = Archive {
        zip,
        name: name.to_string(),
    };
    let show = archive.entry_json("show.json")?;
    let show = archive.resolve(show, "show.json", 0)?;
    let entry = format!("{name}: show.json");
    if show.get("version").and_then(Value::as_u64) != Some(1) {
        return Err(error(format!("{entry}: version"), None, "must be 1"));
    }
    let drones = show
        .pointer("/swarm/drones")
        .and_then(Value::as_array)
        .ok_or_else(|| error(format!("{entry}: swarm.drones"), None, "must be a list"))?;
    if drones.is_empty() {
        return Err(error(format!("{entry}: swarm.drones"), None, "is empty"));
    }
    let mut keyframes = Vec::new();
    let mut names = Vec::new();
    for (k, d) in drones.iter().enumerate() {
        let trajectory = d
            .pointer("/settings/trajectory")
            .ok_or_else(|| error(format!("{entry}: swarm.drones[{k}].settings.trajectory"), Some(k), "is missing"))?;
        keyframes.push(skyc_keyframes(
            trajectory,
            &format!("{entry}: swarm.drones[{k}].settings.trajectory"),
            k,
        )?);
        names.push(
            d.pointer("/settings/name")
                .and_then(Value::as_str)
                .map_or(format!("drone{k}"), str::to_string),
        );
    }
    let end = keyframes.iter().filter_map(|k| k.last().map(|f| f.0)).fold(0.0, f64::max);
    let drones = keyframes.iter().map(|k| skyc_pieces(k, end)).collect();
    Ok(Show {
        format: ShowFormat::Skyc,
        title: show.pointer("/meta/title").and_then(Value::as_str).map(str::to_string),
        names,
        drones,
        float32: false,
        validation: show.pointer("/settings/validation").cloned(),
        environment: Some(
            show.pointer("/environment/type")
                .and_then(Value::as_str)
                .unwrap_or("outdoor")
                .to_string(),
        ),
    })
}

/// One keyframe: its time from the show's start, its point, and the segment's inner
/// control points that end there.
type Keyframe = (f64, Point<3>, Vec<Point<3>>);

fn point(v: &Value, entry: &str, k: usize) -> Result<Point<3>, ReadError> {
    let p = numbers(v, Some(3), entry, k)?;
    Ok([p[0], p[1], p[2]])
}

/// A trajectory's keyframes, times made absolute by its `takeoffTime`.
fn skyc_keyframes(trajectory: &Value, entry: &str, k: usize) -> Result<Vec<Keyframe>, ReadError> {
    let takeoff = match trajectory.get("takeoffTime") {
        None | Some(Value::Null) => 0.0,
        Some(v) => v
            .as_f64()
            .filter(|x| x.is_finite())
            .ok_or_else(|| error(format!("{entry}.takeoffTime"), Some(k), "must be a number"))?,
    };
    let points = field(trajectory, "points", entry, Some(k))?
        .as_array()
        .ok_or_else(|| error(format!("{entry}.points"), Some(k), "must be a list"))?;
    if points.is_empty() {
        return Err(error(format!("{entry}.points"), Some(k), "is empty"));
    }
    let mut frames: Vec<Keyframe> = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        let at = format!("{entry}.points[{i}]");
        let parts = p
            .as_array()
            .filter(|a| (2..=3).contains(&a.len()))
            .ok_or_else(|| error(&at, Some(k), "must be [t, [x, y, z], [control points]]"))?;
        let t = parts[0]
            .as_f64()
            .filter(|x| x.is_finite())
            .ok_or_else(|| error(&at, Some(k), "its time must be a number"))?
            + takeoff;
        let position = point(&parts[1], &format!("{at}[1]"), k)?;
        let controls = match parts.get(2) {
            None | Some(Value::Null) => Vec::new(),
            Some(list) => list
                .as_array()
                .ok_or_else(|| error(format!("{at}[2]"), Some(k), "must be a list of control points"))?
                .iter()
                .map(|c| point(c, &format!("{at}[2]"), k))
                .collect::<Result<Vec<_>, _>>()?,
        };
        if controls.len() > 2 {
            return Err(error(
                format!("{at}[2]"),
                Some(k),
                format!(
                    "{} control points: only lines (0), quadratic (1) and cubic (2) Bézier segments exist",
                    controls.len()
                ),
            ));
        }
        if let Some(before) = frames.last() {
            if !(t > before.0) {
                return Err(error(&at, Some(k), format!("time {t} s does not increase (after {} s)", before.0)));
            }
        }
        frames.push((t, position, controls));
    }
    Ok(frames)
}

/// A drone's pieces from t = 0 to `end`: its first point held until its first
/// keyframe, a Bézier segment (elevated to degree 7) between keyframes, its last
/// point held to the show's end.
fn skyc_pieces(frames: &[Keyframe], end: f64) -> PiecewisePoly<3> {
    let hold = |p: Point<3>, duration: f64| {
        let mut coefficients = [[0.0; COEFFICIENTS]; 3];
        for c in 0..3 {
            coefficients[c][0] = p[c];
        }
        Piece { duration, coefficients }
    };
    let mut pieces = Vec::new();
    let first = &frames[0];
    if first.0 > 0.0 {
        pieces.push(hold(first.1, first.0));
    }
    for pair in frames.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let mut control = vec![a.1];
        control.extend(&b.2);
        control.push(b.1);
        pieces.push(Piece::from_bezier(b.0 - a.0, &elevated(&control)));
    }
    let last = frames[frames.len() - 1].0.max(0.0);
    if end > last || pieces.is_empty() {
        pieces.push(hold(frames[frames.len() - 1].1, (end - last).max(1.0e-3)));
    }
    PiecewisePoly::new(pieces).expect("positive durations")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refs_stay_inside_the_archive() {
        assert_eq!(
            ref_entry("./drones/d1/trajectory.json#", "show.json").as_deref(),
            Some("drones/d1/trajectory.json")
        );
        assert_eq!(ref_entry("zip:show.json", "show.json").as_deref(), Some("show.json"));
        assert_eq!(ref_entry("../t.json", "drones/d1.json").as_deref(), Some("t.json"));
        assert_eq!(ref_entry("../../t.json", "drones/d1.json"), None);
        assert_eq!(ref_entry("/etc/passwd", "show.json"), None);
        assert_eq!(ref_entry("https://example.com/t.json", "show.json"), None);
        assert_eq!(ref_entry("t.json#/points", "show.json"), None);
    }

    /// A show whose trajectory sits in its own entry, starts at its takeoff time and
    /// flies a quadratic then a line segment: held before, the Bézier curves between,
    /// held after, to the closed forms.
    #[test]
    fn a_skyc_trajectory_flies_its_bezier_segments_from_its_takeoff_time() {
        use std::io::Write;
        let show = r#"{"version": 1, "meta": {"title": "t"}, "swarm": {"drones": [
            {"type": "generic", "settings": {"name": "a", "trajectory": {"$ref": "./drones/a.json#"}}},
            {"type": "generic", "settings": {"name": "b", "trajectory": {"version": 1, "points": [[0, [5, 5, 5], []]]}}}]}}"#;
        let a = r#"{"version": 1, "takeoffTime": 2, "points": [[0, [0, 0, 0], []], [1, [2, 0, 0], [[1, 2, 0]]], [3, [2, 4, 0]]]}"#;
        let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        for (name, text) in [("show.json", show), ("drones/a.json", a)] {
            zip.start_file(name, zip::write::SimpleFileOptions::default()).expect("entry");
            zip.write_all(text.as_bytes()).expect("write");
        }
        let bytes = zip.finish().expect("zip").into_inner();
        let read = read_skyc(&bytes, "t.skyc").expect("reads");
        assert_eq!(read.names, ["a", "b"]);
        assert_eq!(read.title.as_deref(), Some("t"));
        let (a, b) = (&read.drones[0], &read.drones[1]);
        assert_eq!(a.duration(), 5.0, "takeoff 2 s, keyframes to 3 s");
        let close = |p: [f64; 3], q: [f64; 3]| (0..3).all(|c| (p[c] - q[c]).abs() < 1e-12);
        assert!(close(a.evaluate(1.0)[0], [0.0, 0.0, 0.0]), "held before its first keyframe");
        // The quadratic at u = 1/2: (p0 + 2c + p1) / 4.
        assert!(close(a.evaluate(2.5)[0], [1.0, 1.0, 0.0]), "{:?}", a.evaluate(2.5));
        // The line from (2, 0, 0) to (2, 4, 0) over 2 s, at 1 s.
        assert!(close(a.evaluate(4.0)[0], [2.0, 2.0, 0.0]), "{:?}", a.evaluate(4.0));
        assert!(close(a.evaluate(4.0)[1], [0.0, 2.0, 0.0]), "velocity {:?}", a.evaluate(4.0)[1]);
        assert!(close(a.evaluate(9.0)[0], [2.0, 4.0, 0.0]), "held after its end");
        assert_eq!(b.duration(), 5.0, "one keyframe: held over the whole show");
        assert!(close(b.evaluate(3.0)[0], [5.0, 5.0, 5.0]), "held");
    }

    #[test]
    fn names_sort_naturally() {
        let mut names = vec!["agent10.csv", "agent2.csv", "agent1.csv", "b.csv", "agent0.csv"];
        names.sort_by_key(|n| natural_key(n));
        assert_eq!(names, ["agent0.csv", "agent1.csv", "agent2.csv", "agent10.csv", "b.csv"]);
    }
}
