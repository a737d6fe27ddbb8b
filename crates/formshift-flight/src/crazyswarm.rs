//! Crazyswarm's trajectory CSV (Crazyswarm 1 and 2, `uav_trajectory.py` in
//! IMRCLab/crazyswarm2 `crazyflie_py/crazyflie_py/`): a header
//! `duration,x^0,…,x^7,y^0,…,y^7,z^0,…,z^7,yaw^0,…,yaw^7` and one row per piece, 33
//! columns, ascending powers of the time local to the piece.
//!
//! Numbers are written with 9 significant digits, enough to give back the float32 value
//! the drone stores exactly (the tools' usual `%.6f` costs metres on long pieces), and
//! yaw is 0.

use formshift_motion::poly::{PiecewisePoly, COEFFICIENTS};

/// The header row.
pub fn header() -> String {
    let mut columns = vec!["duration".to_string()];
    for axis in ["x", "y", "z", "yaw"] {
        columns.extend((0..COEFFICIENTS).map(|k| format!("{axis}^{k}")));
    }
    columns.join(",")
}

/// A number with 9 significant digits (`%.9g`-like, in exponent form).
pub fn number(x: f64) -> String {
    if x == 0.0 {
        "0".to_string()
    } else {
        format!("{x:.8e}")
    }
}

/// One drone's file: the header and a row per piece.
pub fn csv(trajectory: &PiecewisePoly<3>) -> String {
    let mut out = header();
    out.push('\n');
    for piece in trajectory.pieces() {
        let mut row = vec![number(piece.duration)];
        for axis in &piece.coefficients {
            row.extend(axis.iter().map(|&c| number(c)));
        }
        // yaw: 0.
        row.extend(std::iter::repeat_n("0".to_string(), COEFFICIENTS));
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// The file name of agent `k`'s trajectory.
pub fn file_name(agent: usize) -> String {
    format!("agent{agent}.csv")
}

#[cfg(test)]
mod tests {
    use super::*;
    use formshift_motion::poly::Piece;

    /// 33 columns in the header and in every row, and every number gives back its
    /// float32 value exactly.
    #[test]
    fn rows_have_33_columns_and_float32_values_exactly() {
        let piece = Piece {
            duration: f64::from(1.1f32),
            coefficients: [
                [
                    f64::from(0.1f32),
                    0.0,
                    0.0,
                    f64::from(-1.0e-7f32),
                    0.0,
                    0.0,
                    0.0,
                    f64::from(3.3e-9f32),
                ],
                [f64::from(12.345678f32), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            ],
        };
        let traj = PiecewisePoly::new(vec![piece.clone(), piece.clone()]).expect("pieces");
        let text = csv(&traj);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        for line in &lines {
            assert_eq!(line.split(',').count(), 33, "{line}");
        }
        let values: Vec<f32> = lines[1].split(',').map(|v| v.parse::<f32>().expect("a number")).collect();
        assert_eq!(values[0], 1.1f32);
        assert_eq!(values[1], 0.1f32);
        assert_eq!(values[4], -1.0e-7f32);
        assert_eq!(values[8], 3.3e-9f32);
        assert_eq!(values[9], 12.345678f32);
    }
}
