//! Unicycle tracking of a planned group motion (Sec. III.D and IV.D of the text).
//!
//! Every agent is a unicycle (x, y, θ) that can only drive along its heading:
//! ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω. It follows its planned trajectory with
//! Kanayama's law
//!
//! v = v_r cos θ_e + K_x x_e,   ω = ω_r + v_r (K_y y_e + K_θ sin θ_e),
//!
//! where (x_e, y_e, θ_e) is the reference pose seen from the robot: the position
//! error rotated into the robot's frame (the text writes p_e = p_r − p_c, the world
//! frame difference; Kanayama's law and its stability proof need the robot frame).
//! The reference comes from the group path x(s) and the time law s(t):
//! θ_r = atan2 of x'(s) (the direction of ẋ = x' ṡ), v_r = |x'| ṡ and
//! ω_r = ṡ (x' × x'') / |x'|², the curvature times the speed.
//!
//! **Rest.** At the start and end of a rest-to-rest law ṡ = 0, so v_r = ω_r = 0 and
//! the heading of ẋ is undefined. The reference heading is taken from the path's
//! tangent x'(s) instead, which is defined at rest: a robot that starts on its
//! reference faces the way it is about to move. Where x'(s) itself vanishes (an agent
//! that does not move, or a cusp) the reference heading holds its last defined value
//! (before any, the first one ahead on the path). While v_r = 0 the law gives
//! ω = 0 and v = K_x x_e: the robot only drives along its heading to cancel the
//! longitudinal error; a sideways error cannot be corrected until the reference moves
//! again, and one left at the end stays (it is reported as the final pose error).
//!
//! The closed loop is integrated with the classical Runge–Kutta method at a fixed step
//! (steps are split where the path's curvature may jump, so that no step straddles a
//! jump of ω_r), the control being recomputed at every stage. Without a turn-rate limit
//! the heading is integrated as θ_e = θ_r − θ, whose rate −v_r (K_y y_e + K_θ sin θ_e)
//! holds no ω_r: near a cusp of a path, where the reference turns on the spot and ω_r
//! spikes, the robot turns with it exactly. Optional limits saturate |v| and |ω|.

use crate::path::GroupPath;
use crate::timing::TimeLaw;
use crate::verify::{verify, Report, Sampled, Trajectories, VerifyOptions};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Kanayama's gains.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Gains {
    /// K_x, 1/s: rate at which the error along the heading closes.
    pub kx: f64,
    /// K_y, 1/length²: stiffness of the sideways error per unit distance travelled.
    pub ky: f64,
    /// K_θ, 1/length: damping of the heading error per unit distance travelled.
    pub ktheta: f64,
}

impl Gains {
    /// Gains scaled to a plan: sideways and heading errors critically damped
    /// (K_θ = 2√K_y) with a recovery length of 1/√K_y = L, and the error along the
    /// heading closing at K_x = 20/T. `L` is a twentieth of the agents' mean path
    /// length (a twentieth of the formation's diameter when nobody moves).
    pub fn for_plan(path: &impl GroupPath<2>, law: &TimeLaw) -> Gains {
        let (mean_length, diameter) = path_scales(path);
        let mut length = mean_length / 20.0;
        if !(length > 0.0) {
            length = diameter / 20.0;
        }
        if !(length > 0.0) {
            length = 1.0;
        }
        Gains {
            kx: 20.0 / law.duration(),
            ky: 1.0 / (length * length),
            ktheta: 2.0 / length,
        }
    }
}

/// A unicycle's pose.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// Heading θ in radians (counter-clockwise from the x-axis).
    pub theta: f64,
}

/// Actuator limits of the unicycles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct UnicycleLimits {
    /// Largest |v|.
    pub max_speed: Option<f64>,
    /// Largest |ω| in rad/s.
    pub max_turn_rate: Option<f64>,
}

/// Settings of a tracking run.
#[derive(Clone, Debug, Default)]
pub struct TrackOptions {
    /// Controller gains; `None` picks [`Gains::for_plan`].
    pub gains: Option<Gains>,
    /// Every robot starts at its reference pose plus this offset (x and y in world
    /// coordinates, θ in radians).
    pub initial_error: Pose,
    /// Saturation of |v| and |ω|.
    pub limits: UnicycleLimits,
    /// Number of RK4 steps over [0, T]; `None` picks [`auto_steps`].
    pub steps: Option<usize>,
    /// Keep the poses of every this many steps (and the last) in [`Tracking::poses`];
    /// 0 or 1 keeps every step. The report covers every step either way.
    pub record_every: usize,
    /// What the tracked robots are checked against: their radius and the goal set
    /// (with its tolerance).
    pub check: VerifyOptions<2>,
}

/// Why a tracking run cannot start.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrackError {
    /// A gain or limit is not a positive finite number.
    #[error("{name} must be a positive finite number, got {value}")]
    NotPositive {
        /// Which setting.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A setting is not a finite number.
    #[error("{name} must be a finite number, got {value}")]
    NotFinite {
        /// Which setting.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The gains make the closed loop so fast that a fixed step cannot follow it.
    #[error("the gains make the closed loop too fast for a fixed step: RK4 would need {needed:.3e} steps (at most {MAX_STEPS}); lower the gains")]
    TooStiff {
        /// Steps the automatic choice would need.
        needed: f64,
    },
    /// A robot's state left the finite numbers (the step is too long for the gains,
    /// or the initial error is enormous).
    #[error("the simulation diverged: robot {agent} left the finite numbers at t = {at_t:.6} s; give more --steps or lower the gains")]
    Diverged {
        /// The robot.
        agent: usize,
        /// When.
        at_t: f64,
    },
    /// The initial offset is far beyond the formation (positions would lose every digit).
    #[error("the initial position error {offset:e} is more than {limit:e} (10⁶ times the formation's size)")]
    InitialErrorTooLarge {
        /// |(dx, dy)|.
        offset: f64,
        /// The largest accepted.
        limit: f64,
    },
    /// There is nothing to track.
    #[error("the plan has no agents")]
    NoAgents,
}

/// The reference an agent tracks at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    /// Position and heading.
    pub pose: Pose,
    /// v_r = |ẋ|.
    pub speed: f64,
    /// ω_r.
    pub turn_rate: f64,
    /// Whether the heading came from the path's tangent (false: held).
    pub heading_defined: bool,
}

/// The reference of `agent` at time `t`; `held_heading` is used where the path's
/// tangent vanishes. `tiny` is the tangent length below which it counts as zero.
pub fn reference(path: &impl GroupPath<2>, law: &TimeLaw, agent: usize, t: f64, held_heading: f64, tiny: f64) -> Reference {
    let s = law.s(t);
    let rate = law.rate(t);
    let p = path.position(agent, s);
    let d1 = path.velocity(agent, s);
    let d2 = path.acceleration(agent, s);
    let m2 = d1[0] * d1[0] + d1[1] * d1[1];
    let m = m2.sqrt();
    if m > tiny {
        Reference {
            pose: Pose {
                x: p[0],
                y: p[1],
                theta: d1[1].atan2(d1[0]),
            },
            speed: m * rate,
            turn_rate: rate * (d1[0] * d2[1] - d1[1] * d2[0]) / m2,
            heading_defined: true,
        }
    } else {
        Reference {
            pose: Pose {
                x: p[0],
                y: p[1],
                theta: held_heading,
            },
            speed: m * rate,
            turn_rate: 0.0,
            heading_defined: false,
        }
    }
}

/// Angle wrapped into (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

/// The reference pose seen from the robot: (x_e, y_e, θ_e) in the robot's frame.
pub fn error_pose(reference: &Pose, robot: &Pose) -> Pose {
    let (dx, dy) = (reference.x - robot.x, reference.y - robot.y);
    let (sin, cos) = robot.theta.sin_cos();
    Pose {
        x: cos * dx + sin * dy,
        y: -sin * dx + cos * dy,
        theta: wrap_angle(reference.theta - robot.theta),
    }
}

/// Kanayama's law, saturated by the limits: (v, ω, whether a limit was active).
pub fn control(gains: &Gains, reference: &Reference, robot: &Pose, limits: &UnicycleLimits) -> (f64, f64, bool) {
    control_from_error(gains, reference, &error_pose(&reference.pose, robot), limits)
}

/// [`control`] from the error pose `e` already at hand.
fn control_from_error(gains: &Gains, reference: &Reference, e: &Pose, limits: &UnicycleLimits) -> (f64, f64, bool) {
    let v = reference.speed * e.theta.cos() + gains.kx * e.x;
    let w = reference.turn_rate + reference.speed * (gains.ky * e.y + gains.ktheta * e.theta.sin());
    let clamp = |x: f64, limit: Option<f64>| match limit {
        Some(l) if x.abs() > l => (l.copysign(x), true),
        _ => (x, false),
    };
    let (v, sv) = clamp(v, limits.max_speed);
    let (w, sw) = clamp(w, limits.max_turn_rate);
    (v, w, sv || sw)
}

/// Mean path length of the agents and the diameter of the start formation's bounding
/// box (by sampling; for choosing scales, not for certificates).
fn path_scales(path: &impl GroupPath<2>) -> (f64, f64) {
    const SAMPLES: usize = 400;
    let n = path.agent_count();
    if n == 0 {
        return (0.0, 0.0);
    }
    let mut total = 0.0;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for j in 0..n {
        let mut prev = path.position(j, 0.0);
        for c in 0..2 {
            lo[c] = lo[c].min(prev[c]);
            hi[c] = hi[c].max(prev[c]);
        }
        for i in 1..=SAMPLES {
            let p = path.position(j, i as f64 / SAMPLES as f64);
            total += ((p[0] - prev[0]).powi(2) + (p[1] - prev[1]).powi(2)).sqrt();
            prev = p;
        }
    }
    let diameter = ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2)).sqrt();
    (total / n as f64, diameter)
}

/// A step count that keeps RK4 well inside its stability region: at least 2000
/// steps, and a step no longer than a quarter of the fastest closed-loop time
/// constant, estimated as K_x + v_max (√K_y + K_θ) over a sampled reference, plus the
/// turn-rate limit when there is one. (The reference's own turn rate does not count:
/// without a limit the heading is integrated relative to the reference, see [`track`].)
pub fn auto_steps(path: &impl GroupPath<2>, law: &TimeLaw, gains: &Gains, limits: &UnicycleLimits) -> Result<usize, TrackError> {
    const SAMPLES: usize = 2000;
    let (_, diameter) = path_scales(path);
    let tiny = 1e-12 * diameter.max(1e-300);
    let mut fastest: f64 = 0.0;
    for j in 0..path.agent_count() {
        for i in 0..=SAMPLES {
            let r = reference(path, law, j, law.duration() * i as f64 / SAMPLES as f64, 0.0, tiny);
            fastest = fastest.max(gains.kx + r.speed * (gains.ky.sqrt() + gains.ktheta));
        }
    }
    fastest += limits.max_turn_rate.unwrap_or(0.0);
    let needed = (4.0 * law.duration() * fastest).ceil();
    if !(needed <= MAX_STEPS as f64) {
        return Err(TrackError::TooStiff { needed });
    }
    Ok((needed as usize).max(SAMPLES))
}

/// Largest initial offset |(dx, dy)|, as a multiple of the formation's size (at least 1).
pub const MAX_INITIAL_OFFSET: f64 = 1e6;

/// Most RK4 steps [`auto_steps`] picks.
pub const MAX_STEPS: usize = 10_000_000;

/// The tracked robots: their poses at the recorded steps, and the report on every step.
#[derive(Clone, Debug)]
pub struct Tracking {
    /// Recorded times: every [`TrackOptions::record_every`]-th step, and T.
    pub times: Vec<f64>,
    /// Number of robots.
    pub agents: usize,
    /// `poses[i * agents + j]`: robot j at recorded time i.
    pub poses: Vec<Pose>,
    /// Errors, separation and the verifier's figures over every step.
    pub report: TrackReport,
}

impl Tracking {
    /// The recorded positions as samples in time (for CSV files).
    pub fn sampled(&self) -> Sampled<2> {
        Sampled::try_new(self.times.clone(), self.agents, self.poses.iter().map(|p| [p.x, p.y]).collect())
            .expect("recorded at increasing step times, within the coordinates' range (farther is divergence)")
    }
}

/// A largest error: its value, which robot, when.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ErrorAt {
    /// The error.
    pub value: f64,
    /// Robot index.
    pub agent: usize,
    /// Time.
    pub at_t: f64,
}

impl ErrorAt {
    fn none(at_t: f64) -> ErrorAt {
        ErrorAt {
            value: 0.0,
            agent: 0,
            at_t,
        }
    }

    fn raise(&mut self, value: f64, agent: usize, at_t: f64) {
        if value > self.value {
            *self = ErrorAt { value, agent, at_t };
        }
    }
}

/// How well the robots tracked their plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackReport {
    /// Gains used.
    pub gains: Gains,
    /// Number of RK4 steps.
    pub steps: usize,
    /// Step length in seconds.
    pub step: f64,
    /// Largest position error |p_r − p| over robots and steps.
    pub max_error: ErrorAt,
    /// Root mean square of the position error over robots and steps.
    pub rms_error: f64,
    /// Largest position error in each quarter of [0, T] (shows the decay).
    pub max_error_by_quarter: [f64; 4],
    /// Largest position error at t = T.
    pub final_position_error: ErrorAt,
    /// Largest |θ_r − θ| at t = T, wrapped into [0, π].
    pub final_heading_error: ErrorAt,
    /// The verifier's report on the tracked positions at every step (straight lines
    /// between steps): separation of the tracked robots, speeds, goal set.
    pub verification: Report,
    /// How far an integration step's arc can leave its chord (a_max h² / 8, with
    /// a_max the largest acceleration seen between steps): the tracked robots'
    /// separation over continuous time is the chords' separation within twice this.
    pub chord_allowance: f64,
    /// Fraction of (robot, step) pairs at which a limit saturated the control.
    pub saturated_fraction: f64,
}

/// Positions held for the verifier: at most this many (robot, step) entries at once.
const VERIFY_BLOCK_ENTRIES: usize = 1 << 20;

/// The verifier's reports on consecutive blocks of steps, merged into one. Blocks
/// overlap by two samples, so every chord and every interior sample (where the
/// acceleration is differenced) lies inside some block.
struct BlockVerifier {
    agents: usize,
    capacity: usize,
    times: Vec<f64>,
    positions: Vec<[f64; 2]>,
    merged: Option<Report>,
}

impl BlockVerifier {
    fn new(agents: usize) -> Self {
        Self::with_capacity(agents, (VERIFY_BLOCK_ENTRIES / agents.max(1)).max(4))
    }

    /// Blocks of `capacity` sample times (at least 3).
    fn with_capacity(agents: usize, capacity: usize) -> Self {
        BlockVerifier {
            agents,
            capacity: capacity.max(3),
            times: Vec::new(),
            positions: Vec::new(),
            merged: None,
        }
    }

    fn push(&mut self, t: f64, poses: &[Pose], check: &VerifyOptions<2>) {
        self.times.push(t);
        self.positions.extend(poses.iter().map(|p| [p.x, p.y]));
        if self.times.len() >= self.capacity {
            self.flush(check, false);
        }
    }

    fn flush(&mut self, check: &VerifyOptions<2>, last: bool) {
        if self.times.len() < 2 {
            return;
        }
        let options = VerifyOptions {
            radius: check.radius,
            goal: if last { check.goal.clone() } else { None },
            goal_tolerance: check.goal_tolerance,
            obstacles: check.obstacles.clone(),
            clearance: check.clearance,
        };
        let sampled = Sampled::try_new(std::mem::take(&mut self.times), self.agents, std::mem::take(&mut self.positions))
            .expect("RK4 steps are increasing times, and diverged robots are refused before");
        let traj = Trajectories::Sampled(sampled);
        let report = verify(&traj, &options);
        let Trajectories::Sampled(block) = traj else {
            unreachable!("built above")
        };
        let (times, _, positions) = block.into_parts();
        (self.times, self.positions) = (times, positions);
        self.merged = Some(match self.merged.take() {
            None => report,
            Some(mut m) => {
                if let Some(s) = report.separation {
                    if m.separation.as_ref().is_none_or(|ms| s.min < ms.min) {
                        m.separation = Some(s);
                    }
                }
                if report.speed.bound > m.speed.bound {
                    m.speed = report.speed;
                }
                if report.acceleration.bound > m.acceleration.bound {
                    m.acceleration = report.acceleration;
                }
                m.end_separation = report.end_separation;
                m.goal = report.goal;
                m
            }
        });
        // Keep the last two samples: the next block starts from them.
        let keep = self.times.len().saturating_sub(2);
        self.times.drain(..keep);
        self.positions.drain(..keep * self.agents);
    }

    fn finish(mut self, check: &VerifyOptions<2>, duration: f64) -> Report {
        self.flush(check, true);
        let mut report = self.merged.expect("at least one step");
        report.duration = duration;
        report
    }
}

/// Simulates every robot tracking its planned trajectory, and reports on it.
#[allow(
    clippy::too_many_lines,
    reason = "one RK4 loop: each robot's closed-loop state and the report's running extrema are updated together at every step"
)]
pub fn track(path: &impl GroupPath<2>, law: &TimeLaw, options: &TrackOptions) -> Result<Tracking, TrackError> {
    let n = path.agent_count();
    if n == 0 {
        return Err(TrackError::NoAgents);
    }
    let gains = options.gains.unwrap_or_else(|| Gains::for_plan(path, law));
    for (name, value) in [("gain K_x", gains.kx), ("gain K_y", gains.ky), ("gain K_θ", gains.ktheta)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(TrackError::NotPositive { name, value });
        }
    }
    for (name, value) in [
        ("max speed", options.limits.max_speed),
        ("max turn rate", options.limits.max_turn_rate),
    ] {
        if let Some(v) = value.filter(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(TrackError::NotPositive { name, value: v });
        }
    }
    let e0 = options.initial_error;
    for (name, value) in [("initial error x", e0.x), ("initial error y", e0.y), ("initial error θ", e0.theta)] {
        if !value.is_finite() {
            return Err(TrackError::NotFinite { name, value });
        }
    }
    let (_, diameter) = path_scales(path);
    let offset = e0.x.hypot(e0.y);
    if offset > MAX_INITIAL_OFFSET * diameter.max(1.0) {
        return Err(TrackError::InitialErrorTooLarge {
            offset,
            limit: MAX_INITIAL_OFFSET * diameter.max(1.0),
        });
    }
    let steps = match options.steps {
        Some(steps) => steps.max(1),
        None => auto_steps(path, law, &gains, &options.limits)?,
    };
    let record_every = options.record_every.max(1);
    let tiny = 1e-12 * diameter.max(1e-300);
    let duration = law.duration();
    let h = duration / steps as f64;
    let time_of = |i: usize| if i == steps { duration } else { i as f64 * h };

    // Held headings start from the first defined tangent ahead on the path.
    let mut held: Vec<f64> = (0..n)
        .map(|j| {
            (0..=1000)
                .map(|i| path.velocity(j, i as f64 / 1000.0))
                .find(|d| d[0].hypot(d[1]) > tiny)
                .map_or(0.0, |d| d[1].atan2(d[0]))
        })
        .collect();
    let mut poses: Vec<Pose> = Vec::with_capacity(n);
    let mut references: Vec<Pose> = Vec::with_capacity(n);
    for (j, held_j) in held.iter_mut().enumerate() {
        let r = reference(path, law, j, 0.0, *held_j, tiny);
        *held_j = r.pose.theta;
        references.push(r.pose);
        poses.push(Pose {
            x: r.pose.x + e0.x,
            y: r.pose.y + e0.y,
            theta: r.pose.theta + e0.theta,
        });
    }
    // Without a turn-rate limit the heading is integrated as θ_e = θ_r − θ: near a
    // cusp of the path (x' ≈ 0) the reference turns on the spot, ω_r spikes (10⁵ rad/s
    // on the 100-agent grid → circle plan) and θ itself would need steps far shorter
    // than the spike; θ_e's rate has no ω_r in it, and the robot turns with the
    // reference exactly. With a limit, ω is bounded and θ is integrated directly.
    let heading_free = options.limits.max_turn_rate.is_none();
    let mut third: Vec<f64> = poses
        .iter()
        .zip(&references)
        .map(|(p, r)| if heading_free { r.theta - p.theta } else { p.theta })
        .collect();
    // Statistics over every step, gathered as the integration goes.
    let mut max_error = ErrorAt::none(0.0);
    let mut quarters = [0.0f64; 4];
    let mut sum_sq = 0.0;
    let mut errors = |i: usize, poses: &[Pose], references: &[Pose]| {
        let t = time_of(i);
        let quarter = ((4.0 * t / duration) as usize).min(3);
        for (j, (p, r)) in poses.iter().zip(references).enumerate() {
            let e = (r.x - p.x).hypot(r.y - p.y);
            sum_sq += e * e;
            quarters[quarter] = quarters[quarter].max(e);
            max_error.raise(e, j, t);
        }
    };
    errors(0, &poses, &references);
    let mut verifier = BlockVerifier::new(n);
    verifier.push(0.0, &poses, &options.check);
    let mut recorded_times = vec![0.0];
    let mut recorded = poses.clone();
    // Largest acceleration between steps, from consecutive chords' velocities.
    let mut chord_velocity: Vec<Option<[f64; 2]>> = vec![None; n];
    let mut accel: f64 = 0.0;

    // The reference's turn rate jumps where the path's second derivative does (the
    // knots of a piecewise cubic): RK4 steps end there, or they would lose their order.
    let mut break_times: Vec<f64> = path
        .breakpoints()
        .into_iter()
        .map(|s| law.t_of_s(s))
        .filter(|t| *t > 0.0 && *t < duration)
        .collect();
    break_times.sort_by(f64::total_cmp);
    break_times.dedup();
    let mut saturated = 0usize;
    let mut stage_times: Vec<f64> = Vec::new();
    for i in 0..steps {
        let (t0, t1) = (time_of(i), time_of(i + 1));
        stage_times.clear();
        stage_times.push(t0);
        let from = break_times.partition_point(|&b| b <= t0);
        stage_times.extend(
            break_times[from..]
                .iter()
                .take_while(|&&b| b < t1)
                .filter(|&&b| b - t0 > 1e-9 * h && t1 - b > 1e-9 * h),
        );
        stage_times.push(t1);
        for (j, pose) in poses.iter_mut().enumerate() {
            // State (x, y, third): third is θ_e = θ_r − θ when the turn rate is free,
            // else θ itself.
            let mut q = [pose.x, pose.y, third[j]];
            let hold = held[j];
            let mut any_saturated = false;
            let mut field = |t: f64, st: &[f64; 3]| -> [f64; 3] {
                let r = reference(path, law, j, t, hold, tiny);
                let theta = if heading_free { r.pose.theta - st[2] } else { st[2] };
                let e = error_pose(&r.pose, &Pose { x: st[0], y: st[1], theta });
                let (v, w, sat) = control_from_error(&gains, &r, &e, &options.limits);
                any_saturated |= sat;
                let turn = if heading_free {
                    // θ̇_e = ω_r − ω = −v_r (K_y y_e + K_θ sin θ_e): ω_r cancels.
                    -r.speed * (gains.ky * e.y + gains.ktheta * e.theta.sin())
                } else {
                    w
                };
                [v * theta.cos(), v * theta.sin(), turn]
            };
            let shift = |st: &[f64; 3], k: [f64; 3], f: f64| -> [f64; 3] { std::array::from_fn(|c| st[c] + f * k[c]) };
            for w in stage_times.windows(2) {
                let (a, b) = (w[0], w[1]);
                let dt = b - a;
                // The end stages read the reference just inside the substep: at a
                // knot itself s(t) rounds to either side, and the wrong side's ω_r
                // would cost dt·Δω_r/6, a first-order error.
                let inside = 1e-9 * dt;
                let k1 = field(a + inside, &q);
                let k2 = field(a + 0.5 * dt, &shift(&q, k1, 0.5 * dt));
                let k3 = field(a + 0.5 * dt, &shift(&q, k2, 0.5 * dt));
                let k4 = field(b - inside, &shift(&q, k3, dt));
                q = std::array::from_fn(|c| q[c] + dt / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]));
            }
            saturated += usize::from(any_saturated);
            let v = [(q[0] - pose.x) / (t1 - t0), (q[1] - pose.y) / (t1 - t0)];
            if let Some(u) = chord_velocity[j] {
                accel = accel.max((v[0] - u[0]).hypot(v[1] - u[1]) / (t1 - t0));
            }
            chord_velocity[j] = Some(v);
            // Positions beyond the coordinates' range (or not finite) are divergence:
            // nothing past it could be verified.
            let bound = crate::path::MAX_COORDINATE;
            if !(q[0].abs() <= bound && q[1].abs() <= bound && q[2].is_finite()) {
                return Err(TrackError::Diverged { agent: j, at_t: t1 });
            }
            (pose.x, pose.y, third[j]) = (q[0], q[1], q[2]);
        }
        for (j, held_j) in held.iter_mut().enumerate() {
            let r = reference(path, law, j, t1, *held_j, tiny);
            if r.heading_defined {
                *held_j = r.pose.theta;
            }
            references[j] = r.pose;
            poses[j].theta = if heading_free {
                wrap_angle(r.pose.theta - third[j])
            } else {
                third[j]
            };
        }
        errors(i + 1, &poses, &references);
        verifier.push(t1, &poses, &options.check);
        if (i + 1) % record_every == 0 || i + 1 == steps {
            recorded_times.push(t1);
            recorded.extend_from_slice(&poses);
        }
    }
    let mut final_position_error = ErrorAt::none(duration);
    let mut final_heading_error = ErrorAt::none(duration);
    for (j, (p, r)) in poses.iter().zip(&references).enumerate() {
        final_position_error.raise((r.x - p.x).hypot(r.y - p.y), j, duration);
        final_heading_error.raise(wrap_angle(r.theta - p.theta).abs(), j, duration);
    }
    let report = TrackReport {
        gains,
        steps,
        step: h,
        max_error,
        rms_error: (sum_sq / ((steps + 1) * n) as f64).sqrt(),
        max_error_by_quarter: quarters,
        final_position_error,
        final_heading_error,
        verification: verifier.finish(&options.check, duration),
        chord_allowance: accel * h * h / 8.0,
        saturated_fraction: saturated as f64 / (steps * n) as f64,
    };
    Ok(Tracking {
        times: recorded_times,
        agents: n,
        poses: recorded,
        report,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::HermitePath;
    use crate::timing::LawShape;

    /// One agent on a straight line from (0, 0) to (10, 0).
    fn line() -> HermitePath<2> {
        HermitePath::try_new(vec![0.0, 1.0], 1, vec![[0.0, 0.0], [10.0, 0.0]], vec![[10.0, 0.0], [10.0, 0.0]]).expect("a valid test path")
    }

    /// One agent once round a circle of the given radius, exactly.
    struct Circle(f64);

    impl GroupPath<2> for Circle {
        fn agent_count(&self) -> usize {
            1
        }
        fn position(&self, _: usize, s: f64) -> [f64; 2] {
            let (sin, cos) = (2.0 * PI * s).sin_cos();
            [self.0 * cos, self.0 * sin]
        }
        fn velocity(&self, _: usize, s: f64) -> [f64; 2] {
            let (sin, cos) = (2.0 * PI * s).sin_cos();
            let w = 2.0 * PI * self.0;
            [-w * sin, w * cos]
        }
        fn acceleration(&self, _: usize, s: f64) -> [f64; 2] {
            let (sin, cos) = (2.0 * PI * s).sin_cos();
            let w = 4.0 * PI * PI * self.0;
            [-w * cos, -w * sin]
        }
    }

    #[test]
    fn error_pose_is_in_the_robot_frame() {
        // The robot faces +y; a reference 1 unit ahead of it in world +y is x_e = 1.
        let robot = Pose {
            x: 0.0,
            y: 0.0,
            theta: PI / 2.0,
        };
        let r = Pose {
            x: 0.0,
            y: 1.0,
            theta: PI / 2.0,
        };
        let e = error_pose(&r, &robot);
        assert!((e.x - 1.0).abs() < 1e-15 && e.y.abs() < 1e-15, "ahead is +x_e: {e:?}");
        // A reference to the robot's left (world −x) is +y_e.
        let left = Pose { x: -1.0, y: 0.0, ..r };
        let e = error_pose(&left, &robot);
        assert!(e.x.abs() < 1e-15 && (e.y - 1.0).abs() < 1e-15, "left is +y_e: {e:?}");
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12, "wraps to π");
        assert!((wrap_angle(-PI / 2.0) + PI / 2.0).abs() < 1e-15, "keeps −π/2");
    }

    #[test]
    fn reference_turn_rate_is_speed_times_curvature() {
        // A circle of radius 2 traversed once: ω_r = v_r / 2 (closed form), and the
        // heading is the tangent's direction.
        let path = Circle(2.0);
        let law = TimeLaw::new(LawShape::Smooth, 5.0);
        for &t in &[0.7, 2.5, 4.1] {
            let r = reference(&path, &law, 0, t, 0.0, 1e-12);
            assert!(
                (r.turn_rate - r.speed / 2.0).abs() < 1e-9 * (1.0 + r.speed),
                "ω_r = v_r/R at t = {t}"
            );
            let s = law.s(t);
            let angle = 2.0 * PI * s;
            let tangent = wrap_angle(angle + PI / 2.0);
            assert!(
                wrap_angle(r.pose.theta - tangent).abs() < 1e-9,
                "heading along the tangent at t = {t}"
            );
        }
    }

    #[test]
    fn heading_at_rest_comes_from_the_path_tangent() {
        let law = TimeLaw::new(LawShape::Smooth, 4.0);
        let r = reference(&line(), &law, 0, 0.0, 1.0, 1e-12);
        assert!(r.heading_defined && r.pose.theta.abs() < 1e-15, "faces +x at rest: {r:?}");
        assert!(r.speed == 0.0 && r.turn_rate == 0.0, "at rest: {r:?}");
        let still =
            HermitePath::try_new(vec![0.0, 1.0], 1, vec![[1.0, 1.0], [1.0, 1.0]], vec![[0.0, 0.0], [0.0, 0.0]]).expect("a valid test path");
        let r = reference(&still, &law, 0, 2.0, 0.25, 1e-12);
        assert!(!r.heading_defined && r.pose.theta == 0.25, "holds the given heading: {r:?}");
    }

    #[test]
    fn rk4_on_the_reference_stays_on_it() {
        // Starting exactly on the reference, the closed loop reproduces the reference
        // to RK4's accuracy.
        let law = TimeLaw::new(LawShape::Smooth, 4.0);
        let tracked = track(&line(), &law, &TrackOptions::default()).expect("tracks");
        let report = &tracked.report;
        assert!(report.max_error.value < 1e-9, "stays on a straight reference: {report:?}");
    }

    #[test]
    fn rk4_converges_at_fourth_order() {
        // Same run at two step counts: the error against a fine run falls ~16×.
        let path = Circle(2.0);
        let law = TimeLaw::new(LawShape::Smooth, 5.0);
        let run = |steps: usize| {
            let options = TrackOptions {
                initial_error: Pose {
                    x: 0.3,
                    y: -0.2,
                    theta: 0.4,
                },
                steps: Some(steps),
                ..Default::default()
            };
            let t = track(&path, &law, &options).expect("tracks");
            *t.poses.last().expect("poses")
        };
        let fine = run(8000);
        let err = |p: Pose| (p.x - fine.x).hypot(p.y - fine.y) + (p.theta - fine.theta).abs();
        let (coarse, half) = (err(run(250)), err(run(500)));
        let ratio = coarse / half;
        assert!(
            ratio > 12.0 && ratio < 20.0,
            "fourth order: errors {coarse:e} and {half:e}, ratio {ratio}"
        );
    }

    #[test]
    fn limits_saturate_the_control() {
        let law = TimeLaw::new(LawShape::Smooth, 4.0);
        let options = TrackOptions {
            limits: UnicycleLimits {
                max_speed: Some(2.0),
                max_turn_rate: None,
            },
            ..Default::default()
        };
        let tracked = track(&line(), &law, &options).expect("tracks");
        let s = tracked.sampled();
        let fastest = s
            .positions()
            .windows(2)
            .zip(s.times().windows(2))
            .map(|(p, t)| (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]) / (t[1] - t[0]))
            .fold(0.0, f64::max);
        assert!(fastest <= 2.0 + 1e-9, "speed within the limit: {fastest}");
        assert!(tracked.report.saturated_fraction > 0.0, "the limit was active");
        // The reference peaks at 1.875 × 10/4 = 4.69 > 2: the robot falls behind.
        assert!(tracked.report.max_error.value > 1.0, "falls behind");
    }

    /// One agent out along the x-axis and back: a cusp at s = ½ where x' = 0 and the
    /// heading reverses.
    struct OutAndBack;

    impl GroupPath<2> for OutAndBack {
        fn agent_count(&self) -> usize {
            1
        }
        fn position(&self, _: usize, s: f64) -> [f64; 2] {
            [1.0 - (2.0 * s - 1.0).powi(2), 0.0]
        }
        fn velocity(&self, _: usize, s: f64) -> [f64; 2] {
            [-4.0 * (2.0 * s - 1.0), 0.0]
        }
        fn acceleration(&self, _: usize, _: f64) -> [f64; 2] {
            [-8.0, 0.0]
        }
    }

    #[test]
    fn a_robot_turns_with_its_reference_at_a_cusp() {
        // The reference heading jumps by π at the cusp (ω_r is an impulse there). The
        // heading is integrated relative to the reference, so the robot turns with it
        // and stays on its path; integrating θ itself would leave it facing backwards.
        let law = TimeLaw::new(LawShape::Smooth, 4.0);
        let tracked = track(&OutAndBack, &law, &TrackOptions::default()).expect("tracks");
        let r = &tracked.report;
        assert!(r.max_error.value < 1e-9, "on its path through the cusp: {:?}", r.max_error);
        assert!(
            r.final_heading_error.value < 1e-9,
            "faces back along −x at the end: {:?}",
            r.final_heading_error
        );
        let last = tracked.poses.last().expect("poses");
        assert!(wrap_angle(last.theta - PI).abs() < 1e-9, "heading π at the end: {last:?}");
    }

    #[test]
    fn blocks_of_steps_verify_like_the_whole() {
        // Three robots on wiggly sampled paths, one closest approach in the middle.
        let (n, count) = (3, 101);
        let times: Vec<f64> = (0..count).map(|i| i as f64 * 0.1).collect();
        let positions: Vec<[f64; 2]> = times
            .iter()
            .flat_map(|&t| [[t, (3.0 * t).sin()], [10.0 - t, 0.3 + (2.0 * t).cos()], [5.0, 4.0 - 0.5 * t]])
            .collect();
        let check = VerifyOptions {
            radius: 0.0,
            goal: Some(positions[(count - 1) * n..].to_vec()),
            ..Default::default()
        };
        let whole = verify(
            &Trajectories::Sampled(Sampled::try_new(times.clone(), n, positions.clone()).expect("a valid test path")),
            &check,
        );
        for capacity in [3, 4, 7, 50, 1000] {
            let mut blocks = BlockVerifier::with_capacity(n, capacity);
            for (i, &t) in times.iter().enumerate() {
                let poses: Vec<Pose> = positions[i * n..(i + 1) * n]
                    .iter()
                    .map(|p| Pose {
                        x: p[0],
                        y: p[1],
                        theta: 0.0,
                    })
                    .collect();
                blocks.push(t, &poses, &check);
            }
            let mut merged = blocks.finish(&check, whole.duration);
            // The certified lower bound is a branch and bound's bracket end: blocks
            // split the work differently, so it agrees to the verifier's accuracy.
            let (m, w) = (merged.separation.clone().expect("pairs"), whole.separation.clone().expect("pairs"));
            assert_eq!(m.attained, w.attained, "blocks of {capacity}: same closest approach");
            assert!(
                m.min <= m.attained && (m.min - w.min).abs() <= 1e-7 * w.min,
                "blocks of {capacity}: {m:?} vs {w:?}"
            );
            merged.separation = whole.separation.clone();
            assert_eq!(merged, whole, "blocks of {capacity} samples");
        }
    }

    #[test]
    fn bad_settings_are_refused() {
        let law = TimeLaw::new(LawShape::Smooth, 4.0);
        let bad_gain = TrackOptions {
            gains: Some(Gains {
                kx: 1.0,
                ky: 0.0,
                ktheta: 1.0,
            }),
            ..Default::default()
        };
        assert!(
            matches!(
                track(&line(), &law, &bad_gain),
                Err(TrackError::NotPositive { name: "gain K_y", .. })
            ),
            "zero K_y"
        );
        let bad_limit = TrackOptions {
            limits: UnicycleLimits {
                max_speed: None,
                max_turn_rate: Some(-1.0),
            },
            ..Default::default()
        };
        assert!(
            matches!(track(&line(), &law, &bad_limit), Err(TrackError::NotPositive { .. })),
            "negative ω limit"
        );
    }
}
