//! What the player and the charts show: a motion sampled at even instants, with the
//! figures at each instant (closest pair, largest speed and acceleration, smallest
//! obstacle clearance) and the verifier's certified figures over continuous time.

use formshift_motion::geometry::{closest_pair, Obstacle, Point, Shape};
use formshift_motion::path::GroupPath;
use formshift_motion::poly::PiecewisePoly;
use formshift_motion::timing::TimeLaw;
use formshift_motion::trajectory::Sampled;
use formshift_verify::Report;
use rayon::prelude::*;
use serde::Serialize;

/// The state of one agent at one instant: position, velocity and acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State<const D: usize> {
    /// Position.
    pub position: Point<D>,
    /// Velocity.
    pub velocity: Point<D>,
    /// Acceleration.
    pub acceleration: Point<D>,
}

/// A group's motion in time, as the player samples it.
pub trait Motion<const D: usize>: Sync {
    /// Number of agents.
    fn agents(&self) -> usize;
    /// Duration in seconds; the motion runs over [0, duration].
    fn duration(&self) -> f64;
    /// Every agent's state at time `t`, into `out` (cleared first), in agent order.
    fn states(&self, t: f64, out: &mut Vec<State<D>>);
    /// How speeds and accelerations are obtained, in words for the page.
    fn basis(&self) -> &'static str;
}

/// A group path run by a time law: x(t) = p(s(t)).
pub struct Timed<'a, P> {
    /// The path in s.
    pub path: &'a P,
    /// The law s(t).
    pub law: &'a TimeLaw,
}

impl<P: GroupPath<D> + Sync, const D: usize> Motion<D> for Timed<'_, P> {
    fn agents(&self) -> usize {
        self.path.agent_count()
    }

    fn duration(&self) -> f64 {
        self.law.duration()
    }

    fn states(&self, t: f64, out: &mut Vec<State<D>>) {
        let (s, rate, accel) = (self.law.s(t), self.law.rate(t), self.law.accel(t));
        let mut derivatives = Vec::new();
        self.path.derivatives_into(s, &mut derivatives);
        out.clear();
        out.extend(derivatives.iter().enumerate().map(|(k, (v, a))| State {
            position: self.path.position(k, s),
            // Chain rule: ẋ = p' ṡ, ẍ = p'' ṡ² + p' s̈.
            velocity: v.map(|c| c * rate),
            acceleration: std::array::from_fn(|c| a[c] * rate * rate + v[c] * accel),
        }));
    }

    fn basis(&self) -> &'static str {
        "exact derivatives of the plan"
    }
}

/// Sampled trajectories, straight lines between samples (as the verifier reads a CSV):
/// the velocity is a segment's slope, the acceleration the change of slope at the
/// nearest sample over the mean of the two segments' durations.
pub struct Linear<'a, const D: usize>(pub &'a Sampled<D>);

impl<const D: usize> Linear<'_, D> {
    /// The segment `[i, i + 1]` holding `t` (the first or the last outside the range).
    fn segment(&self, t: f64) -> usize {
        let times = self.0.times();
        times.partition_point(|&x| x <= t).clamp(1, times.len() - 1) - 1
    }

    fn slope(&self, i: usize, k: usize) -> Point<D> {
        let (times, n, p) = (self.0.times(), self.0.agents(), self.0.positions());
        let dt = times[i + 1] - times[i];
        std::array::from_fn(|c| (p[(i + 1) * n + k][c] - p[i * n + k][c]) / dt)
    }
}

impl<const D: usize> Motion<D> for Linear<'_, D> {
    fn agents(&self) -> usize {
        self.0.agents()
    }

    fn duration(&self) -> f64 {
        let times = self.0.times();
        times[times.len() - 1] - times[0]
    }

    fn states(&self, t: f64, out: &mut Vec<State<D>>) {
        let (times, n, p) = (self.0.times(), self.0.agents(), self.0.positions());
        let t = times[0] + t;
        let i = self.segment(t);
        let w = ((t - times[i]) / (times[i + 1] - times[i])).clamp(0.0, 1.0);
        // The sample nearest to t, where the slope changes.
        let near = if w < 0.5 { i } else { i + 1 };
        out.clear();
        out.extend((0..n).map(|k| {
            let velocity = self.slope(i, k);
            let acceleration = if near == 0 || near + 1 == times.len() {
                [0.0; D]
            } else {
                let (before, after) = (self.slope(near - 1, k), self.slope(near, k));
                let span = 0.5 * (times[near + 1] - times[near - 1]);
                std::array::from_fn(|c| (after[c] - before[c]) / span)
            };
            State {
                position: std::array::from_fn(|c| p[i * n + k][c] * (1.0 - w) + p[(i + 1) * n + k][c] * w),
                velocity,
                acceleration,
            }
        }));
    }

    fn basis(&self) -> &'static str {
        "straight lines between the file's samples: speeds exact, accelerations by finite differences"
    }
}

/// Degree-7 pieces per agent in time, as a flight controller flies them (the firmware's
/// piece rule; each drone at rest at its last point after its end).
pub struct Flown<'a>(pub &'a [PiecewisePoly<3>]);

impl Motion<3> for Flown<'_> {
    fn agents(&self) -> usize {
        self.0.len()
    }

    fn duration(&self) -> f64 {
        self.0.iter().map(PiecewisePoly::duration).fold(0.0, f64::max)
    }

    fn states(&self, t: f64, out: &mut Vec<State<3>>) {
        out.clear();
        out.extend(self.0.iter().map(|p| {
            let [position, velocity, acceleration] = p.evaluate(t);
            State {
                position,
                velocity,
                acceleration,
            }
        }));
    }

    fn basis(&self) -> &'static str {
        "exact derivatives of the flown pieces"
    }
}

/// What the page shows besides the motion: the plan's name, the agents' radius, the
/// obstacles and required clearance, the limits, the verifier's report and the group's
/// outlines (drawn from above).
#[derive(Clone, Debug, Default)]
pub struct Context<'a> {
    /// Title.
    pub name: String,
    /// Where the motion comes from, in words (`plan.json (homotopy plan)`).
    pub source: String,
    /// Agent radius.
    pub radius: f64,
    /// Stationary obstacles.
    pub obstacles: &'a [Obstacle],
    /// The gap every agent keeps from the obstacles beyond its radius.
    pub clearance: f64,
    /// Largest speed allowed.
    pub max_speed: Option<f64>,
    /// Largest acceleration allowed.
    pub max_accel: Option<f64>,
    /// The verifier's report on the motion.
    pub report: Option<&'a Report>,
    /// The group's outlines seen from above: closed rings (its box at a few poses) and
    /// discs (centre, radius: the travelling disc or sphere at a few instants).
    pub rings: Vec<Vec<[f64; 2]>>,
    /// Discs (centre, radius) drawn dashed.
    pub discs: Vec<([f64; 2], f64)>,
}

/// Coordinates the page holds at most (positions over all samples) before it takes
/// fewer samples: 1000 agents × 600 samples in space, about 10 MB of base64 float32.
pub const COORDINATE_BUDGET: usize = 1_800_000;

/// Samples the page takes by default.
pub const DEFAULT_SAMPLES: usize = 600;

/// Fewest samples the page takes, however many agents.
pub const MIN_SAMPLES: usize = 24;

/// How many samples a motion of `agents` agents in `dimension` dimensions gets: the
/// default, fewer when the positions would pass [`COORDINATE_BUDGET`], never fewer
/// than [`MIN_SAMPLES`].
pub fn auto_samples(agents: usize, dimension: usize) -> usize {
    (COORDINATE_BUDGET / (agents.max(1) * dimension)).clamp(MIN_SAMPLES, DEFAULT_SAMPLES)
}

/// The figures at every sample instant.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Series {
    /// Smallest distance between two agents' centres (`None` for one agent).
    pub separation: Option<Vec<f64>>,
    /// The pair attaining it.
    pub pair: Option<Vec<[usize; 2]>>,
    /// Largest speed.
    pub speed: Vec<f64>,
    /// The agent attaining it.
    pub speed_agent: Vec<usize>,
    /// Largest acceleration.
    pub accel: Vec<f64>,
    /// The agent attaining it.
    pub accel_agent: Vec<usize>,
    /// Smallest gap between an agent's disc (ball) and an obstacle (`None` without
    /// obstacles): distance minus radius.
    pub clearance: Option<Vec<f64>>,
    /// The agent and the obstacle attaining it.
    pub clearance_pair: Option<Vec<[usize; 2]>>,
}

/// An obstacle as the page draws it.
#[derive(Clone, Debug, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Drawn {
    /// A polygon in the plane (a prism in space).
    Polygon {
        /// Vertices.
        points: Vec<[f64; 2]>,
    },
    /// A disc in the plane (a cylinder in space).
    Disc {
        /// Centre.
        center: [f64; 2],
        /// Radius.
        radius: f64,
    },
    /// A ball.
    Ball {
        /// Centre.
        center: [f64; 3],
        /// Radius.
        radius: f64,
    },
    /// An axis-aligned box.
    Box {
        /// Lower corner.
        min: [f64; 3],
        /// Upper corner.
        max: [f64; 3],
    },
}

impl From<&Obstacle> for Drawn {
    fn from(o: &Obstacle) -> Drawn {
        match o.shape() {
            Shape::Polygon(p) => Drawn::Polygon {
                points: p.vertices().to_vec(),
            },
            Shape::Circle { center, radius } => Drawn::Disc {
                center: *center,
                radius: *radius,
            },
            Shape::Sphere { center, radius } => Drawn::Ball {
                center: *center,
                radius: *radius,
            },
            Shape::Box { min, max } => Drawn::Box { min: *min, max: *max },
        }
    }
}

/// The scene's header: everything but the sampled positions and speeds.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Header {
    /// Title.
    pub name: String,
    /// Where the motion comes from.
    pub source: String,
    /// 2 or 3.
    pub dimension: usize,
    /// Number of agents.
    pub agents: usize,
    /// Duration in seconds.
    pub duration: f64,
    /// Agent radius.
    pub radius: f64,
    /// The sample instants, evenly spaced over [0, duration], both ends included.
    pub times: Vec<f64>,
    /// Whether fewer than [`DEFAULT_SAMPLES`] were taken to keep the page small.
    pub reduced: bool,
    /// How speeds and accelerations were obtained.
    pub basis: String,
    /// Lower and upper corners of everything drawn (agents at every sample and the
    /// bounded obstacles), in D coordinates.
    pub bounds: [Vec<f64>; 2],
    /// The figures at every sample.
    pub series: Series,
    /// Obstacles.
    pub obstacles: Vec<Drawn>,
    /// The required clearance from the obstacles.
    pub clearance: f64,
    /// Largest speed allowed.
    pub max_speed: Option<f64>,
    /// Largest acceleration allowed.
    pub max_accel: Option<f64>,
    /// The verifier's report, if there is one.
    pub report: Option<Report>,
    /// The group's rings (from above).
    pub rings: Vec<Vec<[f64; 2]>>,
    /// The group's discs (from above).
    pub discs: Vec<([f64; 2], f64)>,
}

/// A motion sampled for the page: the header and, per sample, every agent's position
/// (`positions[(i * agents + k) * dimension + c]`) and speed (`speeds[i * agents + k]`),
/// in float32.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The header.
    pub header: Header,
    /// Positions.
    pub positions: Vec<f32>,
    /// Speeds.
    pub speeds: Vec<f32>,
}

/// The figures of one sample.
struct Instant<const D: usize> {
    positions: Vec<Point<D>>,
    speeds: Vec<f64>,
    closest: Option<(usize, usize, f64)>,
    speed: (f64, usize),
    accel: (f64, usize),
    clearance: Option<(f64, usize, usize)>,
}

fn norm<const D: usize>(v: &Point<D>) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The largest of `values` and its index.
fn largest(values: impl Iterator<Item = f64>) -> (f64, usize) {
    values
        .enumerate()
        .fold((0.0, 0), |best, (k, v)| if v > best.0 { (v, k) } else { best })
}

fn instant<const D: usize>(motion: &impl Motion<D>, t: f64, context: &Context) -> Instant<D> {
    let mut states = Vec::with_capacity(motion.agents());
    motion.states(t, &mut states);
    let positions: Vec<Point<D>> = states.iter().map(|s| s.position).collect();
    let speeds: Vec<f64> = states.iter().map(|s| norm(&s.velocity)).collect();
    let clearance = context
        .obstacles
        .iter()
        .enumerate()
        .flat_map(|(o, obstacle)| {
            positions
                .iter()
                .enumerate()
                .map(move |(k, p)| (obstacle.signed_distance(p) - context.radius, k, o))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0));
    Instant {
        closest: closest_pair(&positions),
        speed: largest(speeds.iter().copied()),
        accel: largest(states.iter().map(|s| norm(&s.acceleration))),
        positions,
        speeds,
        clearance,
    }
}

/// How many instants the page samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Samples {
    /// [`auto_samples`]: the default, fewer for many agents (the page says so).
    Auto,
    /// Exactly this many (at least 2).
    Exactly(usize),
}

/// Samples `motion` at even instants over [0, T], both ends included, and computes the
/// figures at each.
pub fn scene<const D: usize>(motion: &impl Motion<D>, context: &Context, samples: Samples) -> Scene {
    let (samples, reduced) = match samples {
        Samples::Auto => {
            let auto = auto_samples(motion.agents(), D);
            (auto, auto < DEFAULT_SAMPLES)
        }
        Samples::Exactly(m) => (m.max(2), false),
    };
    let duration = motion.duration();
    let times = formshift_motion::trajectory::even_times(duration, samples);
    let instants: Vec<Instant<D>> = times.par_iter().map(|&t| instant(motion, t, context)).collect();
    let n = motion.agents();
    let (mut lo, mut hi) = (vec![f64::INFINITY; D], vec![f64::NEG_INFINITY; D]);
    for p in instants.iter().flat_map(|i| &i.positions) {
        for c in 0..D {
            lo[c] = lo[c].min(p[c] - context.radius);
            hi[c] = hi[c].max(p[c] + context.radius);
        }
    }
    // Obstacles near the agents are drawn whole; a long wall is cut where it passes half
    // the agents' extent beyond them (a planar obstacle in space is unbounded along z).
    let reach: Vec<[f64; 2]> = (0..D)
        .map(|c| {
            let margin = 0.5 * (hi[c] - lo[c]).max(context.radius).max(1e-9);
            [lo[c] - margin, hi[c] + margin]
        })
        .collect();
    for o in context.obstacles {
        let b = o.aabb::<D>();
        if (0..D).any(|c| b.lo[c] > reach[c][1] || b.hi[c] < reach[c][0]) {
            continue;
        }
        for c in (0..D).filter(|&c| b.lo[c].is_finite() && b.hi[c].is_finite()) {
            lo[c] = lo[c].min(b.lo[c].max(reach[c][0]));
            hi[c] = hi[c].max(b.hi[c].min(reach[c][1]));
        }
    }
    let series = Series {
        separation: (n > 1).then(|| instants.iter().map(|i| i.closest.map_or(f64::INFINITY, |c| c.2)).collect()),
        pair: (n > 1).then(|| instants.iter().map(|i| i.closest.map_or([0, 0], |c| [c.0, c.1])).collect()),
        speed: instants.iter().map(|i| i.speed.0).collect(),
        speed_agent: instants.iter().map(|i| i.speed.1).collect(),
        accel: instants.iter().map(|i| i.accel.0).collect(),
        accel_agent: instants.iter().map(|i| i.accel.1).collect(),
        clearance: (!context.obstacles.is_empty()).then(|| instants.iter().map(|i| i.clearance.map_or(f64::INFINITY, |c| c.0)).collect()),
        clearance_pair: (!context.obstacles.is_empty())
            .then(|| instants.iter().map(|i| i.clearance.map_or([0, 0], |c| [c.1, c.2])).collect()),
    };
    let positions = instants
        .iter()
        .flat_map(|i| i.positions.iter().flat_map(|p| p.iter().map(|&x| x as f32)))
        .collect();
    let speeds = instants.iter().flat_map(|i| i.speeds.iter().map(|&v| v as f32)).collect();
    Scene {
        header: Header {
            name: context.name.clone(),
            source: context.source.clone(),
            dimension: D,
            agents: n,
            duration,
            radius: context.radius,
            reduced,
            times,
            basis: motion.basis().to_string(),
            bounds: [lo, hi],
            series,
            obstacles: context.obstacles.iter().map(Drawn::from).collect(),
            clearance: context.clearance,
            max_speed: context.max_speed.filter(|v| v.is_finite()),
            max_accel: context.max_accel.filter(|v| v.is_finite()),
            report: context.report.cloned(),
            rings: context.rings.clone(),
            discs: context.discs.clone(),
        },
        positions,
        speeds,
    }
}
