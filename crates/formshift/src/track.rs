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
//! jump of ω_r), the control being recomputed at every stage. Optional limits saturate
//! |v| and |ω|.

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
            kx: 20.0 / law.duration,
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
    let e = error_pose(&reference.pose, robot);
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
/// constant, estimated as K_x + v_max (√K_y + K_θ) + max |ω_r| over a sampled reference.
pub fn auto_steps(path: &impl GroupPath<2>, law: &TimeLaw, gains: &Gains) -> usize {
    const SAMPLES: usize = 2000;
    let (_, diameter) = path_scales(path);
    let tiny = 1e-12 * diameter.max(1e-300);
    let mut fastest: f64 = 0.0;
    for j in 0..path.agent_count() {
        for i in 0..=SAMPLES {
            let r = reference(path, law, j, law.duration * i as f64 / SAMPLES as f64, 0.0, tiny);
            let rate = gains.kx + r.speed * (gains.ky.sqrt() + gains.ktheta) + r.turn_rate.abs();
            fastest = fastest.max(rate);
        }
    }
    let needed = (4.0 * law.duration * fastest).ceil();
    if needed.is_finite() {
        (needed as usize).clamp(SAMPLES, 10_000_000)
    } else {
        SAMPLES
    }
}

/// The tracked robots: poses at every integration step, beside their references.
#[derive(Clone, Debug)]
pub struct Tracking {
    /// Step times 0, h, 2h, ..., T.
    pub times: Vec<f64>,
    /// Number of robots.
    pub agents: usize,
    /// `poses[i * agents + j]`: robot j at step i.
    pub poses: Vec<Pose>,
    /// `references[i * agents + j]`: its reference pose then.
    pub references: Vec<Pose>,
    /// The gains used.
    pub gains: Gains,
    /// Number of (robot, step) pairs at which a limit saturated the control.
    pub saturated: usize,
}

/// Simulates every robot tracking its planned trajectory.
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
    let steps = options.steps.unwrap_or_else(|| auto_steps(path, law, &gains)).max(1);
    let (_, diameter) = path_scales(path);
    let tiny = 1e-12 * diameter.max(1e-300);
    let duration = law.duration;
    let h = duration / steps as f64;
    let times: Vec<f64> = (0..=steps).map(|i| if i == steps { duration } else { i as f64 * h }).collect();

    // Held headings start from the first defined tangent ahead on the path.
    let mut held: Vec<f64> = (0..n)
        .map(|j| {
            (0..=1000)
                .map(|i| path.velocity(j, i as f64 / 1000.0))
                .find(|d| d[0].hypot(d[1]) > tiny)
                .map_or(0.0, |d| d[1].atan2(d[0]))
        })
        .collect();
    let mut poses = Vec::with_capacity((steps + 1) * n);
    let mut references = Vec::with_capacity((steps + 1) * n);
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
    let mut saturated = 0;
    let mut stage_times: Vec<f64> = Vec::new();
    for i in 0..steps {
        let (t0, t1) = (times[i], times[i + 1]);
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
        for j in 0..n {
            let mut q = poses[i * n + j];
            let hold = held[j];
            let mut any_saturated = false;
            let mut field = |t: f64, p: &Pose| -> [f64; 3] {
                let r = reference(path, law, j, t, hold, tiny);
                let (v, w, sat) = control(&gains, &r, p, &options.limits);
                any_saturated |= sat;
                [v * p.theta.cos(), v * p.theta.sin(), w]
            };
            let shift = |p: &Pose, k: [f64; 3], f: f64| Pose {
                x: p.x + f * k[0],
                y: p.y + f * k[1],
                theta: p.theta + f * k[2],
            };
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
                q = Pose {
                    x: q.x + dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
                    y: q.y + dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
                    theta: q.theta + dt / 6.0 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
                };
            }
            saturated += usize::from(any_saturated);
            poses.push(q);
        }
        for (j, held_j) in held.iter_mut().enumerate() {
            let r = reference(path, law, j, t1, *held_j, tiny);
            if r.heading_defined {
                *held_j = r.pose.theta;
            }
            references.push(r.pose);
        }
    }
    Ok(Tracking {
        times,
        agents: n,
        poses,
        references,
        gains,
        saturated,
    })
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

/// How well the robots tracked their plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackReport {
    /// Gains used.
    pub gains: Gains,
    /// Number of RK4 steps and their length.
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
    /// Verifier's report on the tracked positions (straight lines between steps):
    /// separation of the tracked robots, speeds, goal reached within tolerance.
    pub verification: Report,
    /// How far an integration step's arc can leave its chord (a_max h² / 8, with
    /// a_max the largest acceleration seen between steps): the tracked robots'
    /// separation over continuous time is the chords' separation within twice this.
    pub chord_allowance: f64,
    /// Fraction of (robot, step) pairs at which a limit saturated the control.
    pub saturated_fraction: f64,
}

impl Tracking {
    /// The tracked positions as samples in time (for the verifier and CSV files).
    pub fn sampled(&self) -> Sampled<2> {
        Sampled {
            times: self.times.clone(),
            agents: self.agents,
            positions: self.poses.iter().map(|p| [p.x, p.y]).collect(),
        }
    }

    /// Errors, separation and the verifier's report; `goal` and `goal_tolerance` are
    /// what the final positions are checked against.
    pub fn report(&self, radius: f64, goal: Option<Vec<[f64; 2]>>, goal_tolerance: Option<f64>) -> TrackReport {
        let n = self.agents;
        let steps = self.times.len() - 1;
        let duration = self.times[steps];
        let distance = |i: usize, j: usize| {
            let (r, p) = (&self.references[i * n + j], &self.poses[i * n + j]);
            (r.x - p.x).hypot(r.y - p.y)
        };
        let mut max_error = ErrorAt {
            value: 0.0,
            agent: 0,
            at_t: 0.0,
        };
        let mut sum_sq = 0.0;
        let mut quarters = [0.0f64; 4];
        for i in 0..=steps {
            let quarter = ((4.0 * self.times[i] / duration) as usize).min(3);
            for j in 0..n {
                let e = distance(i, j);
                sum_sq += e * e;
                quarters[quarter] = quarters[quarter].max(e);
                if e > max_error.value {
                    max_error = ErrorAt {
                        value: e,
                        agent: j,
                        at_t: self.times[i],
                    };
                }
            }
        }
        let largest_at_end = |f: &dyn Fn(usize) -> f64| {
            (0..n).fold(
                ErrorAt {
                    value: 0.0,
                    agent: 0,
                    at_t: duration,
                },
                |best, j| {
                    let e = f(j);
                    if e > best.value {
                        ErrorAt {
                            value: e,
                            agent: j,
                            at_t: duration,
                        }
                    } else {
                        best
                    }
                },
            )
        };
        let final_position_error = largest_at_end(&|j| distance(steps, j));
        let final_heading_error = largest_at_end(&|j| {
            let (r, p) = (&self.references[steps * n + j], &self.poses[steps * n + j]);
            wrap_angle(r.theta - p.theta).abs()
        });
        // Largest acceleration between steps, from the velocity vectors at the steps.
        let mut accel: f64 = 0.0;
        let velocity = |i: usize, j: usize| {
            let h = if i < steps {
                self.times[i + 1] - self.times[i]
            } else {
                self.times[i] - self.times[i - 1]
            };
            let (a, b) = if i < steps { (i, i + 1) } else { (i - 1, i) };
            let (p, q) = (&self.poses[a * n + j], &self.poses[b * n + j]);
            [(q.x - p.x) / h, (q.y - p.y) / h]
        };
        for i in 1..steps {
            let h = self.times[i] - self.times[i - 1];
            for j in 0..n {
                let (u, w) = (velocity(i - 1, j), velocity(i, j));
                accel = accel.max((w[0] - u[0]).hypot(w[1] - u[1]) / h);
            }
        }
        let step = duration / steps as f64;
        let verification = verify(
            &Trajectories::Sampled(self.sampled()),
            &VerifyOptions {
                radius,
                goal,
                goal_tolerance,
            },
        );
        TrackReport {
            gains: self.gains,
            steps,
            step,
            max_error,
            rms_error: (sum_sq / ((steps + 1) * n) as f64).sqrt(),
            max_error_by_quarter: quarters,
            final_position_error,
            final_heading_error,
            verification,
            chord_allowance: accel * step * step / 8.0,
            saturated_fraction: self.saturated as f64 / (steps * n) as f64,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::HermitePath;
    use crate::timing::LawShape;

    /// One agent on a straight line from (0, 0) to (10, 0).
    fn line() -> HermitePath<2> {
        HermitePath {
            knots: vec![0.0, 1.0],
            agents: 1,
            positions: vec![[0.0, 0.0], [10.0, 0.0]],
            derivatives: vec![[10.0, 0.0], [10.0, 0.0]],
        }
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
        let still = HermitePath {
            knots: vec![0.0, 1.0],
            agents: 1,
            positions: vec![[1.0, 1.0], [1.0, 1.0]],
            derivatives: vec![[0.0, 0.0], [0.0, 0.0]],
        };
        let r = reference(&still, &law, 0, 2.0, 0.25, 1e-12);
        assert!(!r.heading_defined && r.pose.theta == 0.25, "holds the given heading: {r:?}");
    }

    #[test]
    fn rk4_on_the_reference_stays_on_it() {
        // Starting exactly on the reference, the closed loop reproduces the reference
        // to RK4's accuracy.
        let law = TimeLaw::new(LawShape::Smooth, 4.0);
        let tracked = track(&line(), &law, &TrackOptions::default()).expect("tracks");
        let report = tracked.report(0.0, None, None);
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
            .positions
            .windows(2)
            .zip(s.times.windows(2))
            .map(|(p, t)| (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]) / (t[1] - t[0]))
            .fold(0.0, f64::max);
        assert!(fastest <= 2.0 + 1e-9, "speed within the limit: {fastest}");
        assert!(tracked.saturated > 0, "the limit was active");
        // The reference peaks at 1.875 × 10/4 = 4.69 > 2: the robot falls behind.
        assert!(tracked.report(0.0, None, None).max_error.value > 1.0, "falls behind");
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
