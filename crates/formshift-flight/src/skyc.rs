//! A Skybrush compiled show (`.skyc`): a ZIP holding `show.json`, as Skybrush Live and
//! the Skybrush Viewer load it (skybrush-io/skybrush.js `packages/show-format`:
//! `src/types.ts`, `src/validation.ts`, `src/trajectory.ts`).
//!
//! - `show.json`: `version` 1, the environment, `settings.validation` written from the
//!   plan (`minDistance` = 2 × radius; speed and acceleration from the limits, else the
//!   flown curves' certified peaks; `maxAltitude` the flown curves' highest point), and
//!   one drone per agent (named `agent<k>`, in agent order) with its `home` and its
//!   trajectory.
//! - A trajectory: `{"version": 1, "points": [[t, [x, y, z], [c1, c2]], …],
//!   "takeoffTime": 0}`. The first keyframe is the home at t = 0 with no control
//!   points; each later keyframe ends a cubic Bézier segment from the one before, its
//!   two inner control points listed (the player takes 0, 1 or 2: line, quadratic,
//!   cubic). Times are relative to `takeoffTime`, strictly increasing by at least 1 ms
//!   (the server requires `round(t − t_prev, 3) > 0`). The player holds the first point
//!   before the first keyframe and the last after the end, so the curves start and end
//!   at rest; they are C² at every keyframe.

use crate::{Flight, SpeedAndAcceleration, Target};
use serde::Serialize;
use serde_json::json;
use std::io::Write;

/// The shortest segment written: 1 ms.
pub const MIN_SEGMENT: f64 = 1e-3;

/// The show's environment (the Viewer's default limits differ: indoor 0.5 m, 2.5 / 1
/// m/s, 6 m; outdoor 3 m, 10 / 2 m/s, 150 m — written explicitly here either way).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Environment {
    /// Outdoors (Skybrush's default).
    Outdoor,
    /// Indoors (Crazyflie shows).
    Indoor,
}

/// Why no show could be written.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SkycError {
    /// The flight was fitted for another stack.
    #[error("a Skybrush show is written from a flight fitted for Skybrush")]
    WrongTarget,
    /// A segment shorter than a millisecond.
    #[error("agent {agent}: segment {segment} lasts {duration:.3e} s, under the 1 ms Skybrush requires between keyframes")]
    ShortSegment {
        /// The agent.
        agent: usize,
        /// The segment.
        segment: usize,
        /// Its duration.
        duration: f64,
    },
}

/// The show's `settings.validation`: from the limits where given, else the flown curves'
/// certified peaks.
fn validation(flight: &Flight, radius: f64, limits: Option<SpeedAndAcceleration>) -> serde_json::Value {
    let (speed, accel) = limits.unwrap_or((None, None));
    let speed = speed.unwrap_or(flight.report.speed.bound);
    let accel = accel.unwrap_or(flight.report.acceleration.bound);
    // The control points' hull holds each curve: its highest point bounds the altitude.
    let altitude = flight
        .bezier
        .iter()
        .flatten()
        .flatten()
        .map(|p| p[2])
        .fold(f64::NEG_INFINITY, f64::max);
    json!({
        "minDistance": 2.0 * radius,
        "maxVelocityXY": speed,
        "maxVelocityZ": speed,
        "maxAccelerationXY": accel,
        "maxAccelerationZ": accel,
        "maxAltitude": altitude,
    })
}

/// One drone's trajectory object.
fn trajectory(flight: &Flight, agent: usize) -> Result<serde_json::Value, SkycError> {
    let traj = &flight.agents[agent];
    let bezier = &flight.bezier[agent];
    let mut points = vec![json!([0.0, bezier[0][0], []])];
    for (segment, ((piece, start), control)) in traj.pieces().iter().zip(traj.starts()).zip(bezier).enumerate() {
        if !(piece.duration >= MIN_SEGMENT) {
            return Err(SkycError::ShortSegment {
                agent,
                segment,
                duration: piece.duration,
            });
        }
        points.push(json!([start + piece.duration, control[3], [control[1], control[2]]]));
    }
    Ok(json!({"version": 1, "points": points, "takeoffTime": 0.0}))
}

/// `show.json` for a flight fitted for Skybrush: `title` is the plan's name, `radius`
/// the agents', `limits` those the flight was checked against.
pub fn show_json(
    flight: &Flight,
    title: &str,
    radius: f64,
    environment: Environment,
    limits: Option<SpeedAndAcceleration>,
) -> Result<String, SkycError> {
    if flight.target != Target::Skybrush {
        return Err(SkycError::WrongTarget);
    }
    let drones = (0..flight.agents.len())
        .map(|k| {
            Ok(json!({
                "type": "generic",
                "settings": {
                    "name": format!("agent{k}"),
                    "home": flight.bezier[k][0][0],
                    "trajectory": trajectory(flight, k)?,
                }
            }))
        })
        .collect::<Result<Vec<_>, SkycError>>()?;
    let show = json!({
        "version": 1,
        "environment": {"type": environment},
        "meta": {"title": title},
        "settings": {"validation": validation(flight, radius, limits)},
        "swarm": {"drones": drones},
    });
    Ok(serde_json::to_string(&show).expect("finite numbers serialise"))
}

/// The `.skyc` file: a ZIP with `show.json` at its root (deflated, dated 1980-01-01 so
/// that the same show gives the same bytes).
pub fn skyc(show_json: &str) -> Vec<u8> {
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    zip.start_file("show.json", options).expect("writing to memory");
    zip.write_all(show_json.as_bytes()).expect("writing to memory");
    zip.finish().expect("writing to memory").into_inner()
}
