//! The Crazyflie's compressed trajectory format (bitcraze/crazyflie-firmware
//! `docs/functional-areas/trajectory_formats.md`, `src/modules/src/pptraj_compressed.c`;
//! cflib's `CompressedStart` and `CompressedSegment`):
//!
//! - a start: x, y, z in millimetres and yaw in tenths of a degree, 4 × int16;
//! - per segment a header byte (2 bits per axis: x bits 0–1, y 2–3, z 4–5, yaw 6–7;
//!   3 = a degree-7 Bézier, 0 = constant), the duration in milliseconds (uint16), then
//!   each Bézier axis's control points but the first (7 × int16 millimetres): the first
//!   is the previous segment's end as the firmware evaluated it;
//! - a zero-duration segment ends the list (cflib does not append it; stale bytes of an
//!   earlier upload would follow).
//!
//! The firmware rebuilds each segment's power form in float32 (`polybezier`, then
//! `polystretchtime`, `src/modules/src/pptraj.c`) and evaluates it by float32 Horner;
//! [`firmware_pieces`] does the same, so the verifier certifies what the drone flies.

use formshift_motion::path::Point;
use formshift_motion::poly::{Piece, PiecewisePoly, COEFFICIENTS};

/// The most degree-7 segments a drone holds: 8 start bytes, 45 per segment and the
/// 3-byte end marker within the 4096-byte memory.
pub const MAX_SEGMENTS: usize = (crate::TRAJECTORY_MEMORY - START_BYTES - END_BYTES) / SEGMENT_BYTES;

/// Bytes of the start.
pub const START_BYTES: usize = 8;

/// Bytes of one segment with three degree-7 axes and a constant yaw.
pub const SEGMENT_BYTES: usize = 1 + 2 + 3 * 7 * 2;

/// Bytes of the end marker (a header and a zero duration).
pub const END_BYTES: usize = 3;

/// The header of a segment: x, y, z degree-7 Béziers (3), yaw constant (0).
pub const HEADER: u8 = 0b0011_1111;

/// The largest coordinate the format holds, in metres (int16 millimetres).
pub const MAX_COORDINATE: f64 = 32.767;

/// The longest segment, in milliseconds (uint16).
pub const MAX_SEGMENT_MS: u16 = u16::MAX;

/// One drone's compressed trajectory.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Drone {
    /// The start, in millimetres.
    pub start: [i16; 3],
    /// Each segment's duration in milliseconds and, per axis, its control points but
    /// the first, in millimetres.
    pub segments: Vec<(u16, [[i16; 7]; 3])>,
}

impl Drone {
    /// Its bytes, as the firmware reads them (the end marker included).
    pub fn bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(START_BYTES + SEGMENT_BYTES * self.segments.len() + END_BYTES);
        for c in self.start {
            out.extend_from_slice(&c.to_le_bytes());
        }
        out.extend_from_slice(&0i16.to_le_bytes());
        for (ms, axes) in &self.segments {
            out.push(HEADER);
            out.extend_from_slice(&ms.to_le_bytes());
            for axis in axes {
                for c in axis {
                    out.extend_from_slice(&c.to_le_bytes());
                }
            }
        }
        out.extend_from_slice(&[0, 0, 0]);
        out
    }

    /// How many bytes it takes.
    pub fn byte_count(&self) -> usize {
        START_BYTES + SEGMENT_BYTES * self.segments.len() + END_BYTES
    }
}

/// A coordinate in millimetres, rounded to the nearest; `None` beyond the int16 range.
pub fn millimetres(x: f64) -> Option<i16> {
    let mm = (x * 1000.0).round();
    (mm.abs() <= f64::from(i16::MAX)).then_some(mm as i16)
}

/// One drone's Bézier segments (8 control points each, in metres) and durations in
/// milliseconds, quantised: `Err` with the first coordinate out of range.
pub fn quantised(bezier: &[Vec<Point<3>>], durations_ms: &[u16]) -> Result<Drone, f64> {
    let mm = |x: f64| millimetres(x).ok_or(x);
    let first = bezier[0][0];
    let start = [mm(first[0])?, mm(first[1])?, mm(first[2])?];
    let segments = bezier
        .iter()
        .zip(durations_ms)
        .map(|(points, &ms)| {
            let mut axes = [[0i16; 7]; 3];
            for (c, axis) in axes.iter_mut().enumerate() {
                for (k, value) in axis.iter_mut().enumerate() {
                    *value = mm(points[k + 1][c])?;
                }
            }
            Ok((ms, axes))
        })
        .collect::<Result<Vec<_>, f64>>()?;
    Ok(Drone { start, segments })
}

/// The firmware's `polybezier` and `polystretchtime` in float32: the power form, in
/// time local to the segment, of a degree-7 Bézier of `duration` seconds.
fn polybezier(x: &[f32; COEFFICIENTS], duration: f32) -> [f32; COEFFICIENTS] {
    const FACS: [i32; COEFFICIENTS] = [1, 1, 2, 6, 24, 120, 720, 5040];
    let n = COEFFICIENTS - 1;
    let mut p = [0.0f32; COEFFICIENTS];
    for (j, pj) in p.iter_mut().enumerate() {
        let mut coeff = 0.0f32;
        let mut sign: i32 = if j % 2 == 1 { -1 } else { 1 };
        for (i, xi) in x.iter().enumerate().take(j + 1) {
            coeff += (sign as f32 * xi) / FACS[i] as f32 / FACS[j - i] as f32;
            sign = -sign;
        }
        *pj = coeff * FACS[n] as f32 / FACS[n - j] as f32;
    }
    let recip = 1.0f32 / duration;
    let mut scale = recip;
    for pi in p.iter_mut().skip(1) {
        *pi *= scale;
        scale *= recip;
    }
    p
}

/// float32 Horner, as the firmware's `polyval`.
fn polyval(p: &[f32; COEFFICIENTS], t: f32) -> f32 {
    let mut x = 0.0f32;
    for c in p.iter().rev() {
        x = x * t + c;
    }
    x
}

/// The pieces the firmware flies for a compressed trajectory: each segment's first
/// control point the previous segment's end as the firmware evaluates it, the power
/// form rebuilt in float32 as it does (held as the doubles they are).
pub fn firmware_pieces(drone: &Drone) -> PiecewisePoly<3> {
    let mut previous: [f32; 3] = drone.start.map(|mm| f32::from(mm) / 1000.0f32);
    let pieces = drone
        .segments
        .iter()
        .map(|(ms, axes)| {
            let duration = (f64::from(*ms) / 1000.0) as f32;
            let mut coefficients = [[0.0f64; COEFFICIENTS]; 3];
            let mut end = [0.0f32; 3];
            for c in 0..3 {
                let mut x = [0.0f32; COEFFICIENTS];
                x[0] = previous[c];
                for k in 0..7 {
                    x[k + 1] = f32::from(axes[c][k]) / 1000.0f32;
                }
                let p = polybezier(&x, duration);
                end[c] = polyval(&p, duration);
                coefficients[c] = p.map(f64::from);
            }
            previous = end;
            Piece {
                duration: f64::from(duration),
                coefficients,
            }
        })
        .collect();
    PiecewisePoly::new(pieces).expect("segments of at least a millisecond")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The firmware's rebuild of a segment is the Bézier curve itself, to float32
    /// rounding; the bytes have the documented layout and end marker.
    #[test]
    fn segments_rebuild_their_bezier_curves_and_pack_as_documented() {
        let points: Vec<Point<3>> = (0..8).map(|k| [0.1 * k as f64, 1.0 - 0.05 * (k * k) as f64, 2.0]).collect();
        let drone = quantised(
            &[points.clone(), points.iter().map(|p| [p[0] + 0.7, p[1] - 2.2, 2.0]).collect()],
            &[1500, 800],
        )
        .expect("in range");
        assert_eq!(drone.start, [0, 1000, 2000]);
        let flown = firmware_pieces(&drone);
        assert_eq!(flown.pieces().len(), 2);
        let first = &flown.pieces()[0];
        for u in [0.0, 0.25, 0.6, 1.0] {
            let exact: [f64; 3] = {
                let b: [Point<3>; 8] = std::array::from_fn(|k| points[k].map(|x| (x * 1000.0).round() / 1000.0));
                formshift_motion::poly::bezier_at(&b, u)
            };
            let p = first.at(u * first.duration)[0];
            for c in 0..3 {
                // float32 power form of a 1.5 s segment: some tens of float32 units.
                assert!((p[c] - exact[c]).abs() < 2e-5, "u {u}: {p:?} against {exact:?}");
            }
        }
        let bytes = drone.bytes();
        assert_eq!(bytes.len(), drone.byte_count());
        assert_eq!(bytes.len(), START_BYTES + 2 * SEGMENT_BYTES + END_BYTES);
        assert_eq!(&bytes[0..2], &0i16.to_le_bytes(), "x of the start");
        assert_eq!(&bytes[2..4], &1000i16.to_le_bytes(), "y of the start");
        assert_eq!(bytes[8], HEADER);
        assert_eq!(&bytes[9..11], &1500u16.to_le_bytes());
        assert_eq!(&bytes[bytes.len() - 3..], &[0, 0, 0], "the end marker");
        assert_eq!(MAX_SEGMENTS, 90);
        assert!(millimetres(32.7675).is_none() && millimetres(-32.767) == Some(-32767));
    }
}
