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

/// The file as JSON text.
pub fn json(flight: &Flight) -> String {
    serde_json::to_string(&file(flight)).expect("finite numbers serialise")
}
