//! One JSON file for cflib (bitcraze/crazyflie-lib-python,
//! `cflib/crazyflie/mem/trajectory_memory.py`): per drone its pieces as `Poly4D` takes
//! them (`Poly4D(duration, Poly(x), Poly(y), Poly(z), Poly(yaw))`, 8 coefficients each in
//! ascending powers), where they go in the trajectory memory (`offset`, `bytes`) and the
//! id to define them under (`define_trajectory(trajectory_id, offset, len(pieces))`).
//!
//! Every number is the float32 value the drone stores, written exactly.

use crate::{Flight, PIECE_BYTES};
use serde::Serialize;

/// The trajectory id written: 1 (the firmware has ids 0 to 30; Skybrush's shows use 0).
pub const TRAJECTORY_ID: u8 = 1;

/// The file.
#[derive(Clone, Debug, Serialize)]
pub struct File {
    /// One entry per agent, in agent order.
    pub drones: Vec<Drone>,
}

/// One drone's trajectory.
#[derive(Clone, Debug, Serialize)]
pub struct Drone {
    /// The agent's index in the plan's start list.
    pub id: usize,
    /// The id to define the trajectory under.
    pub trajectory_id: u8,
    /// Its first byte in the trajectory memory.
    pub offset: usize,
    /// Its bytes there (132 per piece).
    pub bytes: usize,
    /// Its pieces.
    pub pieces: Vec<Poly4D>,
}

/// One piece as `Poly4D` takes it.
#[derive(Clone, Debug, Serialize)]
pub struct Poly4D {
    /// Seconds.
    pub duration: f64,
    /// x coefficients, ascending powers of the time local to the piece.
    pub x: [f64; 8],
    /// y coefficients.
    pub y: [f64; 8],
    /// z coefficients.
    pub z: [f64; 8],
    /// yaw coefficients (0: yaw held at 0).
    pub yaw: [f64; 8],
}

/// The file for a flight.
pub fn file(flight: &Flight) -> File {
    File {
        drones: flight
            .agents
            .iter()
            .enumerate()
            .map(|(id, traj)| Drone {
                id,
                trajectory_id: TRAJECTORY_ID,
                offset: 0,
                bytes: traj.pieces().len() * PIECE_BYTES,
                pieces: traj
                    .pieces()
                    .iter()
                    .map(|p| Poly4D {
                        duration: p.duration,
                        x: p.coefficients[0],
                        y: p.coefficients[1],
                        z: p.coefficients[2],
                        yaw: [0.0; 8],
                    })
                    .collect(),
            })
            .collect(),
    }
}

/// The file as JSON text (the compressed form if the flight was fitted for it).
pub fn json(flight: &Flight) -> String {
    match &flight.compressed {
        Some(drones) => serde_json::to_string(&compressed_file(drones)).expect("finite numbers serialise"),
        None => serde_json::to_string(&file(flight)).expect("finite numbers serialise"),
    }
}

/// The compressed file: per drone cflib's `CompressedStart(x, y, z, yaw)` and its
/// `CompressedSegment(duration, x, y, z, yaw)` list, the last of duration 0 (the end
/// marker cflib does not add). cflib truncates (`int(x * 1000)`), so every number is
/// written half a unit off its millimetre or millisecond, away from zero, to give that
/// integer back.
#[derive(Clone, Debug, Serialize)]
pub struct CompressedFile {
    /// One entry per agent, in agent order.
    pub drones: Vec<CompressedDrone>,
}

/// One drone's compressed trajectory.
#[derive(Clone, Debug, Serialize)]
pub struct CompressedDrone {
    /// The agent's index in the plan's start list.
    pub id: usize,
    /// The id to define the trajectory under (type COMPRESSED).
    pub trajectory_id: u8,
    /// Its first byte in the trajectory memory.
    pub offset: usize,
    /// Its bytes there, the end marker included.
    pub bytes: usize,
    /// The format: "compressed".
    pub format: &'static str,
    /// x, y, z (m) and yaw (rad) of the start.
    pub start: [f64; 4],
    /// The segments, the end marker last.
    pub segments: Vec<CompressedSegment>,
}

/// One segment as `CompressedSegment` takes it.
#[derive(Clone, Debug, Serialize)]
pub struct CompressedSegment {
    /// Seconds.
    pub duration: f64,
    /// x control points but the first (m): 7, or none for the end marker.
    pub x: Vec<f64>,
    /// y control points.
    pub y: Vec<f64>,
    /// z control points.
    pub z: Vec<f64>,
    /// yaw control points: none (constant).
    pub yaw: Vec<f64>,
}

/// A stored integer as cflib's `int(value * 1000)` gives it back.
fn thousandths(units: i32) -> f64 {
    (f64::from(units) + 0.5 * f64::from(units.signum())) / 1000.0
}

/// The compressed file of these drones.
pub fn compressed_file(drones: &[crate::compressed::Drone]) -> CompressedFile {
    CompressedFile {
        drones: drones
            .iter()
            .enumerate()
            .map(|(id, d)| {
                let mut segments: Vec<CompressedSegment> = d
                    .segments
                    .iter()
                    .map(|(ms, axes)| {
                        let axis = |c: usize| axes[c].iter().map(|&mm| thousandths(i32::from(mm))).collect();
                        CompressedSegment {
                            duration: thousandths(i32::from(*ms)),
                            x: axis(0),
                            y: axis(1),
                            z: axis(2),
                            yaw: Vec::new(),
                        }
                    })
                    .collect();
                segments.push(CompressedSegment {
                    duration: 0.0,
                    x: Vec::new(),
                    y: Vec::new(),
                    z: Vec::new(),
                    yaw: Vec::new(),
                });
                CompressedDrone {
                    id,
                    trajectory_id: TRAJECTORY_ID,
                    offset: 0,
                    bytes: d.byte_count(),
                    format: "compressed",
                    start: [
                        thousandths(i32::from(d.start[0])),
                        thousandths(i32::from(d.start[1])),
                        thousandths(i32::from(d.start[2])),
                        0.0,
                    ],
                    segments,
                }
            })
            .collect(),
    }
}
