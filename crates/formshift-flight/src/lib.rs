//! # formshift-flight
//!
//! A plan made flyable: every agent's motion fitted by degree-7 pieces in time, as the
//! Crazyflie's high-level commander flies them (`poly4d` in bitcraze/crazyflie-firmware
//! `src/modules/interface/pptraj.h`), then certified **as the drone evaluates them** —
//! float32 coefficients, float32 Horner, the firmware's piece rule at joints, the last
//! point held after the end — by the independent verifier, and written in the clients'
//! formats: [`crazyswarm`] (one CSV per drone), [`cflib`] (one JSON file of `Poly4D`
//! pieces) and [`skyc`] (a Skybrush show of cubic Bézier segments, C², evaluated in
//! double precision as its JavaScript player does); [`read`] reads all three back as
//! their clients do.
//!
//! The fit ([`formshift_motion::fit`]) shares its joints across the group: continuous
//! in position, velocity, acceleration and jerk, at rest at both ends, starting and
//! ending at the plan's own points. Its largest deviation from the plan is kept within a
//! tolerance (by default a small fraction of the plan's margin, [`default_tolerance`]).
//! Where a flown curve would exceed the plan's speed or acceleration limits, the pieces
//! are stretched in time by the smallest factor that keeps them within (exactly: a piece
//! of duration kh and coefficients c_j / k^j is the same curve, slower).

// `!(x <= limit)` is deliberate throughout: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod cflib;
pub mod compressed;
pub mod crazyswarm;
pub mod read;
pub mod skyc;

use formshift_motion::fit::{fit_adaptive, FitError, FitKind, RestAtEnds, Samples, Spline};
use formshift_motion::path::{GroupPath, Point};
use formshift_motion::poly::{Piece, PiecewisePoly, F32_UNIT};
use formshift_plan::PlanMotion;
use formshift_verify::{verify, Report, Trajectories, VerifyOptions};

/// The Crazyflie's trajectory memory in bytes (`TRAJECTORY_MEMORY_SIZE`,
/// `src/modules/src/crtp_commander_high_level.c`).
pub const TRAJECTORY_MEMORY: usize = 4096;

/// Bytes of one `poly4d` piece: 4 × 8 float32 coefficients and a float32 duration.
pub const PIECE_BYTES: usize = 132;

/// The most pieces that fit the memory: 31 (4092 bytes).
pub const MAX_PIECES: usize = TRAJECTORY_MEMORY / PIECE_BYTES;

/// The fewest pieces written: Crazyswarm's CSV loader cannot read a one-row file
/// (`np.loadtxt` without `ndmin=2`).
pub const MIN_PIECES: usize = 2;

/// The deviation a default tolerance never exceeds: 1 cm.
pub const MAX_DEFAULT_TOLERANCE: f64 = 0.01;

/// The share of the plan's margin a default tolerance takes.
pub const MARGIN_SHARE: f64 = 0.1;

/// The fit's least squares and the deviation are taken at this many evenly spaced times
/// (64 per possible Crazyflie piece), or 20 per possible piece where more are possible.
const SAMPLES: usize = 64 * MAX_PIECES + 1;

/// The samples for a target: enough for its most pieces.
fn sample_count(target: Target) -> usize {
    SAMPLES.max(20 * target.max_pieces() + 1)
}

/// The flight stack an export is for: what it is fitted with, how many pieces a drone
/// holds, and how the drone evaluates them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// The Crazyflie's `poly4d`: degree 7, C³, at most [`MAX_PIECES`], float32.
    Crazyflie,
    /// The Crazyflie's compressed format ([`compressed`]): degree-7 Bézier segments of
    /// whole milliseconds with int16 millimetre control points, at most
    /// [`compressed::MAX_SEGMENTS`], rebuilt and evaluated in float32 by the firmware.
    CrazyflieCompressed,
    /// Skybrush's shows: cubic Bézier segments, C², at most [`MAX_SEGMENTS`], evaluated
    /// in double precision (the player is JavaScript).
    Skybrush,
}

/// The most cubic segments per drone in a Skybrush show fitted here.
pub const MAX_SEGMENTS: usize = 400;

/// The cubic segments a Crazyflie's compressed trajectory memory holds (about 194 in
/// its 4085 usable bytes): a show with more does not fly on Crazyflies through
/// Skybrush, and the export says so.
pub const CRAZYFLIE_CUBIC_SEGMENTS: usize = 194;

impl Target {
    /// The spline and the rest it keeps at the ends.
    pub fn kind(self) -> FitKind {
        match self {
            Target::Crazyflie | Target::CrazyflieCompressed => FitKind::CRAZYFLIE,
            Target::Skybrush => FitKind {
                spline: Spline::CubicC2,
                rest: RestAtEnds::Velocity,
            },
        }
    }

    /// The most pieces per drone.
    pub fn max_pieces(self) -> usize {
        match self {
            Target::Crazyflie => MAX_PIECES,
            Target::CrazyflieCompressed => compressed::MAX_SEGMENTS,
            Target::Skybrush => MAX_SEGMENTS,
        }
    }

    /// Whether the drone evaluates in float32.
    pub fn float32(self) -> bool {
        self != Target::Skybrush
    }
}

/// Speed and acceleration limits (a missing one is not checked).
pub type SpeedAndAcceleration = (Option<f64>, Option<f64>);

/// How an export is made.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightOptions {
    /// The flight stack.
    pub target: Target,
    /// The height a 2-D plan flies at (metres).
    pub altitude: f64,
    /// The largest deviation from the plan allowed (metres); `None`: [`default_tolerance`].
    pub tolerance: Option<f64>,
    /// Exactly this many pieces ([`MIN_PIECES`] to [`MAX_PIECES`]); `None`: the fewest
    /// that meet the tolerance. Either way the worst piece is halved until there are
    /// enough ([`formshift_motion::fit::fit_adaptive`]).
    pub pieces: Option<usize>,
    /// The speed and acceleration limits the flown curves must keep (a missing one is
    /// not checked).
    pub limits: Option<SpeedAndAcceleration>,
}

impl Default for FlightOptions {
    fn default() -> Self {
        FlightOptions {
            target: Target::Crazyflie,
            altitude: 1.0,
            tolerance: None,
            pieces: None,
            limits: None,
        }
    }
}

/// Where the tolerance came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ToleranceBasis {
    /// Given by the user.
    Given,
    /// [`MARGIN_SHARE`] of the plan's margin (the smaller of half the separation beyond
    /// twice the radius and the clearance beyond the required one).
    Margin {
        /// The margin.
        margin: f64,
    },
    /// [`MAX_DEFAULT_TOLERANCE`]: the margin is wide (or there is none to keep: one
    /// agent, no obstacles).
    Cap,
}

/// A plan fitted, rounded as the drone stores it, and certified as flown.
#[derive(Clone, Debug)]
pub struct Flight {
    /// The flight stack.
    pub target: Target,
    /// Every agent's pieces as the drone stores them (for the Crazyflie float32 values,
    /// held as doubles), in 3-D, in agent order; Skybrush's cubics raised to degree 7.
    pub agents: Vec<PiecewisePoly<3>>,
    /// Every agent's pieces as Bézier control points of the target's degree (before
    /// float32 rounding; a stretch in time leaves them as they are).
    pub bezier: Vec<Vec<Vec<Point<3>>>>,
    /// For the compressed format, every drone's trajectory as stored.
    pub compressed: Option<Vec<compressed::Drone>>,
    /// Pieces per agent (every agent has the same joints).
    pub pieces: usize,
    /// The largest distance between the flown curves and the plan, at the fit's
    /// sample times (in the plan's time, before any stretch).
    pub deviation: f64,
    /// The agent and plan time of that distance.
    pub worst: (usize, f64),
    /// The tolerance the deviation was kept within.
    pub tolerance: f64,
    /// Where the tolerance came from.
    pub tolerance_basis: ToleranceBasis,
    /// The factor the pieces were stretched in time by to keep within the limits (1:
    /// not stretched).
    pub stretch: f64,
    /// The verifier's report on the flown curves (float32 evaluation), the limits
    /// checked.
    pub report: Report,
}

impl Flight {
    /// Bytes per drone in the trajectory memory (the largest, compressed).
    pub fn bytes_per_drone(&self) -> usize {
        match &self.compressed {
            Some(drones) => drones.iter().map(compressed::Drone::byte_count).max().unwrap_or(0),
            None => self.pieces * PIECE_BYTES,
        }
    }
}

/// A plan that is not at rest at an end: its fastest agent there.
#[derive(Clone, Debug, PartialEq)]
pub struct MovingEnd {
    /// At the start (else at the end).
    pub at_start: bool,
    /// The agent.
    pub agent: usize,
    /// Its speed (m/s).
    pub speed: f64,
}

/// The plan's fastest agent at its start or end, if one moves faster than `at_least`.
fn moving_end<const D: usize>(motion: &PlanMotion<D>, at_least: f64) -> Option<MovingEnd> {
    let law = motion.law();
    let duration = law.duration();
    [true, false]
        .into_iter()
        .flat_map(|at_start| {
            let t = if at_start { 0.0 } else { duration };
            let (s, rate) = (law.s(t), law.rate(t));
            (0..motion.agent_count()).map(move |agent| {
                let v = motion.velocity(agent, s);
                let speed = rate.abs() * v.iter().map(|x| x * x).sum::<f64>().sqrt();
                MovingEnd { at_start, agent, speed }
            })
        })
        .filter(|m| m.speed > at_least)
        .max_by(|a, b| a.speed.total_cmp(&b.speed))
}

/// Why no export could be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FlightError {
    /// An option out of its range.
    #[error("{option}: {message}")]
    Option {
        /// The option.
        option: &'static str,
        /// What is wrong.
        message: String,
    },
    /// Even the most pieces leave the fit farther from the plan than the tolerance.
    #[error(
        "{pieces} pieces leave agent {agent} {deviation:.3e} m from the plan at t = {at_t:.3} s, beyond the tolerance {tolerance:.3e} m{}",
        moving_end.as_ref().map_or(format!(": give a larger --tolerance{}", if pieces < most { format!(" or more --pieces (up to {most})") } else { String::new() }), |m| format!(
            "; the plan is not at rest at its {}: agent {} moves at {:.3e} m/s there, and a drone starts and ends at rest (plan with a time law at rest at both ends, e.g. the default smooth law, or under [limits])",
            if m.at_start { "start" } else { "end" }, m.agent, m.speed
        ))
    )]
    Tolerance {
        /// Pieces tried.
        pieces: usize,
        /// The most pieces the target holds.
        most: usize,
        /// The largest deviation.
        deviation: f64,
        /// Its agent.
        agent: usize,
        /// Its plan time.
        at_t: f64,
        /// The tolerance.
        tolerance: f64,
        /// The plan's fastest agent at an end, when it moves there.
        moving_end: Option<MovingEnd>,
    },
    /// A coordinate beyond what the compressed format holds (±32.767 m).
    #[error("agent {agent}: coordinate {value} m is beyond the ±32.767 m the compressed format holds (int16 millimetres): export without --compressed, or plan nearer the origin")]
    OutOfRange {
        /// The agent.
        agent: usize,
        /// The coordinate.
        value: f64,
    },
    /// The plan itself has no margin to fit within (it fails its own check).
    #[error("the plan has no margin to fly within: {0}")]
    NoMargin(String),
    /// The fit could not be made.
    #[error(transparent)]
    Fit(#[from] FitError),
}

/// The default tolerance for a plan whose verification is `plan`: [`MARGIN_SHARE`] of
/// its margin, at most [`MAX_DEFAULT_TOLERANCE`]. Each agent within d of its planned
/// position moves a pair's distance by at most 2d and an agent's clearance by d, so a
/// tenth of the margin keeps nine tenths of it.
pub fn default_tolerance(plan: &Report) -> Result<(f64, ToleranceBasis), FlightError> {
    let separation = plan.separation.as_ref().map(|s| 0.5 * (s.min - 2.0 * plan.radius));
    let clearance = plan.clearance.as_ref().map(|c| c.min - plan.required_clearance);
    let margin = separation.into_iter().chain(clearance).fold(f64::INFINITY, f64::min);
    if !(margin > 0.0) {
        return Err(FlightError::NoMargin(format!(
            "its certified separation and clearance leave {margin:.3e} m beyond the radius and the clearance required"
        )));
    }
    let share = MARGIN_SHARE * margin;
    Ok(if share < MAX_DEFAULT_TOLERANCE {
        (share, ToleranceBasis::Margin { margin })
    } else {
        (MAX_DEFAULT_TOLERANCE, ToleranceBasis::Cap)
    })
}

/// A point in 3-D: a 2-D one at `altitude`.
pub fn lift<const D: usize>(p: &Point<D>, altitude: f64) -> Point<3> {
    std::array::from_fn(|c| if c < D { p[c] } else { altitude })
}

/// The plan's motion made flyable and certified as flown: `check` holds what the flown
/// curves are verified against (radius, goal set, obstacles; in the plan's dimension,
/// lifted to `options.altitude` for a 2-D plan), `plan` the plan's own verification
/// (for the default tolerance).
pub fn fly<const D: usize>(
    motion: &PlanMotion<D>,
    check: &VerifyOptions<D>,
    plan: &Report,
    options: &FlightOptions,
) -> Result<Flight, FlightError> {
    if !(options.altitude.is_finite() && options.altitude.abs() <= 1e6) {
        return Err(FlightError::Option {
            option: "--altitude",
            message: format!("must be a finite height (m), got {}", options.altitude),
        });
    }
    let (tolerance, tolerance_basis) = match options.tolerance {
        Some(t) if !(t > 0.0 && t.is_finite()) => {
            return Err(FlightError::Option {
                option: "--tolerance",
                message: format!("must be a positive distance (m), got {t}"),
            })
        }
        Some(t) => (t, ToleranceBasis::Given),
        None => default_tolerance(plan)?,
    };
    let target = options.target;
    let most = target.max_pieces();
    if let Some(p) = options.pieces.filter(|p| !(MIN_PIECES..=most).contains(p)) {
        let holds = match target {
            Target::Crazyflie => format!("the Crazyflie's memory holds {MAX_PIECES}"),
            Target::CrazyflieCompressed => format!("the Crazyflie's memory holds {} compressed segments", compressed::MAX_SEGMENTS),
            Target::Skybrush => format!("a show's drone holds {MAX_SEGMENTS} segments here"),
        };
        return Err(FlightError::Option {
            option: "--pieces",
            message: format!("must be {MIN_PIECES} to {most} ({holds}), got {p}"),
        });
    }
    let law = motion.law();
    let duration = law.duration();
    let count = sample_count(target);
    let is_compressed = target == Target::CrazyflieCompressed;
    // Compressed segments last whole milliseconds: the fit runs to the next whole
    // millisecond, the plan held at its end meanwhile.
    let fitted_duration = if is_compressed {
        (duration * 1000.0).ceil() / 1000.0
    } else {
        duration
    };
    let samples = Samples::even(motion.agent_count(), fitted_duration, count, |a, t| {
        lift(&motion.position(a, law.s(t.min(duration))), options.altitude)
    });
    let fewest = if is_compressed {
        MIN_PIECES.max((fitted_duration / (f64::from(compressed::MAX_SEGMENT_MS) / 1000.0)).ceil() as usize)
    } else {
        MIN_PIECES
    };
    // Rounded to millimetres, a compressed control point moves by up to √3/2 mm, and the
    // curve with it: the fit leaves room for that.
    let fit_tolerance = if is_compressed {
        (tolerance - 0.5e-3 * 3f64.sqrt()).max(0.25 * tolerance)
    } else {
        tolerance
    };
    let mut fit = match options.pieces {
        Some(p) => fit_adaptive(&samples, fewest, p, None, target.kind())?,
        None => fit_adaptive(&samples, fewest, most, Some(fit_tolerance), target.kind())?,
    };
    if is_compressed {
        // The joints on the millisecond grid.
        let mut joints: Vec<f64> = fit.joints.iter().map(|j| (j * 1000.0).round() / 1000.0).collect();
        joints.dedup();
        joints.retain(|&j| j > 0.0 && j < fitted_duration);
        fit = formshift_motion::fit::fit_group_at(&samples, &joints, target.kind())?;
    }
    if fit.deviation > tolerance {
        return Err(FlightError::Tolerance {
            pieces: fit.agents[0].pieces().len(),
            most,
            deviation: fit.deviation,
            agent: fit.worst.0,
            at_t: fit.worst.1,
            tolerance,
            // Moving at an end fast enough to leave the tolerance while the shortest
            // piece (32 samples) brings it to rest.
            moving_end: moving_end(motion, tolerance / (32.0 * duration / (count - 1) as f64)),
        });
    }
    let pieces = fit.agents[0].pieces().len();
    let lifted = VerifyOptions {
        radius: check.radius,
        goal: check.goal.as_ref().map(|g| g.iter().map(|p| lift(p, options.altitude)).collect()),
        goal_tolerance: check.goal_tolerance,
        obstacles: check.obstacles.clone(),
        clearance: check.clearance,
    };
    let stored = |traj: PiecewisePoly<3>| if target.float32() { traj.rounded_to_f32() } else { traj };
    let mut stretch = 1.0;
    let mut drones = is_compressed.then(|| compressed_drones(&fit, 1.0)).transpose()?;
    let flown = |drones: &Option<Vec<compressed::Drone>>, stretch: f64| -> Vec<PiecewisePoly<3>> {
        match drones {
            Some(d) => d.iter().map(compressed::firmware_pieces).collect(),
            None => fit.agents.iter().map(|a| stored(stretched(a, stretch))).collect(),
        }
    };
    let mut agents = flown(&drones, 1.0);
    let mut report = flown_report(&agents, &lifted, options.limits, target);
    // Over a limit by the fit's own wobble: stretched in time until within (the exact
    // factor, then again only if float32 rounding undid it).
    for _ in 0..4 {
        let factor = limit_factor(&report, options.limits);
        if factor <= 1.0 {
            break;
        }
        stretch *= factor;
        if is_compressed {
            drones = Some(compressed_drones(&fit, stretch)?);
        }
        agents = flown(&drones, stretch);
        report = flown_report(&agents, &lifted, options.limits, target);
    }
    // Stored as millimetres, a compressed flight is measured against the plan again.
    let (deviation, worst) = match &drones {
        Some(_) if stretch == 1.0 => flown_deviation(&samples, &agents),
        _ => (fit.deviation, fit.worst),
    };
    if deviation > tolerance {
        return Err(FlightError::Tolerance {
            pieces,
            most,
            deviation,
            agent: worst.0,
            at_t: worst.1,
            tolerance,
            moving_end: None,
        });
    }
    Ok(Flight {
        target,
        agents,
        bezier: fit.bezier,
        compressed: drones,
        pieces,
        deviation,
        worst,
        tolerance,
        tolerance_basis,
        stretch,
        report,
    })
}

/// Every agent's fit as compressed drones, each segment `stretch` times longer (whole
/// milliseconds).
fn compressed_drones(fit: &formshift_motion::fit::GroupFit<3>, stretch: f64) -> Result<Vec<compressed::Drone>, FlightError> {
    fit.bezier
        .iter()
        .zip(&fit.agents)
        .enumerate()
        .map(|(agent, (bezier, traj))| {
            let ms: Vec<u16> = traj
                .pieces()
                .iter()
                .map(|p| {
                    // Never shorter than asked (a stretch must not round back over a
                    // limit); the joints are on the millisecond grid already.
                    ((p.duration * stretch * 1000.0 - 1e-6)
                        .ceil()
                        .clamp(1.0, f64::from(compressed::MAX_SEGMENT_MS))) as u16
                })
                .collect();
            compressed::quantised(bezier, &ms).map_err(|value| FlightError::OutOfRange { agent, value })
        })
        .collect()
}

/// The largest distance between flown curves (float32) and the samples, with its agent
/// and time.
fn flown_deviation(samples: &Samples<3>, agents: &[PiecewisePoly<3>]) -> (f64, (usize, f64)) {
    let mut worst = (0.0, (0, 0.0));
    for (a, traj) in agents.iter().enumerate() {
        for (m, &t) in samples.times.iter().enumerate() {
            let p = traj.position_f32(t);
            let x = samples.positions[a][m];
            let d = (0..3).map(|c| (p[c] - x[c]).powi(2)).sum::<f64>().sqrt();
            if d > worst.0 {
                worst = (d, (a, t));
            }
        }
    }
    worst
}

/// The verifier on flown curves (in float32 if `float32`), with the limits checked. The
/// goal is reached within what float32 storage and evaluation allow unless told
/// otherwise.
fn flown_report(agents: &[PiecewisePoly<3>], check: &VerifyOptions<3>, limits: Option<SpeedAndAcceleration>, target: Target) -> Report {
    let float32 = target.float32();
    let largest = agents
        .iter()
        .flat_map(|a| {
            a.pieces()
                .iter()
                .map(|p| p.coefficients.iter().map(|c| c[0].abs()).fold(0.0, f64::max))
        })
        .fold(0.0, f64::max);
    let goal_tolerance = if float32 {
        let evaluation = agents.iter().map(PiecewisePoly::evaluation_allowance).fold(0.0, f64::max);
        // Stored in millimetres, a compressed goal is off by up to half of one per axis.
        let millimetres = if target == Target::CrazyflieCompressed {
            0.5e-3 * 3f64.sqrt()
        } else {
            0.0
        };
        evaluation + 4.0 * F32_UNIT * (1.0 + largest) + millimetres
    } else {
        1e-9 * (1.0 + largest)
    };
    let options = VerifyOptions {
        goal_tolerance: check.goal_tolerance.or(Some(goal_tolerance)),
        ..check.clone()
    };
    let mut report = verify(
        &Trajectories::Pieces {
            agents: agents.to_vec(),
            float32,
        },
        &options,
    );
    if let Some((speed, accel)) = limits {
        report.check_limits(speed, accel);
    }
    report
}

/// The smallest factor that brings the flown speed and acceleration within the limits
/// (speed falls as 1/k, acceleration as 1/k²), a little above it; 1 when within.
fn limit_factor(report: &Report, limits: Option<SpeedAndAcceleration>) -> f64 {
    let Some((speed, accel)) = limits else {
        return 1.0;
    };
    let over_speed = speed.map_or(1.0, |v| report.speed.bound / v);
    let over_accel = accel.map_or(1.0, |a| (report.acceleration.bound / a).sqrt());
    let factor = over_speed.max(over_accel);
    if factor > 1.0 {
        // Above by the certified bounds' own resolution (1e-6 of them), so that one
        // stretch suffices.
        factor * (1.0 + 4e-6)
    } else {
        1.0
    }
}

/// The same curves flown `factor` times slower.
fn stretched(traj: &PiecewisePoly<3>, factor: f64) -> PiecewisePoly<3> {
    let pieces = traj
        .pieces()
        .iter()
        .map(|p| {
            let mut coefficients = p.coefficients;
            for axis in &mut coefficients {
                let mut scale = 1.0;
                for c in axis.iter_mut() {
                    *c /= scale;
                    scale *= factor;
                }
            }
            Piece {
                duration: p.duration * factor,
                coefficients,
            }
        })
        .collect();
    PiecewisePoly::new(pieces).expect("stretched pieces keep positive durations")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stretched curve passes the same points k times later, k times slower.
    #[test]
    fn a_stretched_curve_is_the_same_curve_slower() {
        let piece = Piece {
            duration: 2.0,
            coefficients: [
                [0.0, 1.0, 0.5, -0.2, 0.01, 0.0, 0.0, 0.001],
                [1.0, 0.0, 0.3, 0.0, -0.02, 0.003, 0.0, 0.0],
                [2.0, 0.0, 0.0, 0.1, 0.0, 0.0, -0.001, 0.0],
            ],
        };
        let traj = PiecewisePoly::new(vec![piece]).expect("a piece");
        let slow = stretched(&traj, 1.5);
        assert!((slow.duration() - 3.0).abs() < 1e-15);
        for t in [0.0, 0.7, 1.9] {
            let [p, v, a] = traj.evaluate(t);
            let [q, w, b] = slow.evaluate(1.5 * t);
            for c in 0..3 {
                assert!((p[c] - q[c]).abs() < 1e-12);
                assert!((v[c] / 1.5 - w[c]).abs() < 1e-12);
                assert!((a[c] / 2.25 - b[c]).abs() < 1e-12);
            }
        }
    }
}
