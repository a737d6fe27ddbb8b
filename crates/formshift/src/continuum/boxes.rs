//! The continuum method among obstacles (Sec. IV.E of the text): the group's
//! bounding box translates, turns and changes its aspect through a chain of poses,
//! and the agents inside follow the affine map of box to box.
//!
//! The poses come from the direct way (start box to goal box, when it is clear),
//! from boxes the user places (the text's "simply place rectangles"), or from a
//! seeded probabilistic roadmap over (centre, orientation, aspect) whose every
//! edge is checked continuously for the swept box. Between poses the centre, the
//! orientation (one rotation generator per leg) and the log-stretches are
//! interpolated, not the matrix entries. The roadmap keeps the box's area fixed at
//! the smaller of the start and goal areas, and the legs to and from it change the
//! area monotonically, so the area of the whole motion is monotone (constant when
//! start and goal boxes have equal areas).
//!
//! A swept box is clear of an obstacle on an interval of a leg when the box at the
//! interval's middle is farther from it than the radius, the clearance and the most
//! any point of the box can move in half the interval (a Lipschitz bound from the
//! leg's translation, turn and stretch): intervals are halved until that holds, or
//! the box at a middle is too close (the leg is blocked there).

use super::{matrix, ContinuumError, Mat};
use crate::affine::{BoxChain, BoxKnot};
use crate::geometry::{Aabb, Obstacle, OrientedBox};
use crate::path::{norm, Point};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// A box the user places: the group's bounding box (of the agents' centres) there.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedBox<const D: usize> {
    /// The box's centre.
    pub center: Point<D>,
    /// Its sides along its own axes; the first axis carries the reference box's first axis.
    pub sides: Point<D>,
    /// Its orientation in the world: the axes as columns (a rotation).
    pub rotation: Mat<D>,
}

/// Where the poses come from.
#[derive(Clone, Debug, PartialEq)]
pub enum BoxSource<const D: usize> {
    /// The direct way if it is clear, else a roadmap.
    Roadmap(RoadmapOptions),
    /// The user's boxes, in order, between the start box and the goal box.
    Placed(Vec<PlacedBox<D>>),
}

/// Settings of the probabilistic roadmap.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoadmapOptions {
    /// Collision-free poses sampled per round (a second round adds four times as many).
    pub samples: usize,
    /// Seed of the sampler (ChaCha8): the same seed gives the same roadmap and plan.
    pub seed: u64,
    /// Each pose is joined to this many nearest poses.
    pub neighbours: usize,
}

impl Default for RoadmapOptions {
    fn default() -> Self {
        RoadmapOptions {
            samples: 300,
            seed: 0,
            neighbours: 12,
        }
    }
}

/// The largest stretch or squeeze of a box side the roadmap samples (e^LOG_CAP = 4).
const LOG_CAP: f64 = std::f64::consts::LN_2 * 2.0;

/// The group's reference box: its start formation's bounding box in the axes V in
/// which the goal map is a pure stretch (Q_T = U Σ Vᵀ).
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceBox<const D: usize> {
    /// c₀.
    pub center: Point<D>,
    /// V, the axes as columns.
    pub axes: Mat<D>,
    /// Half the side along each axis.
    pub half: Point<D>,
}

/// A pose of the group's box.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Pose<const D: usize> {
    center: Point<D>,
    /// In 2-D the box's angle (unwrapped: turns beyond π are kept); unused in 3-D.
    angle: f64,
    rotation: Mat<D>,
    log_scale: Point<D>,
}

/// One pose of the plan, for reports and pictures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseReport {
    /// Group parameter s at the pose.
    pub s: f64,
    /// Centre.
    pub center: Vec<f64>,
    /// In 2-D the angle of the box's first axis, in degrees; in 3-D the rotation
    /// angle from the world axes, in degrees.
    pub angle_deg: f64,
    /// Sides of the group's box (agent centres).
    pub sides: Vec<f64>,
    /// Its area (2-D) or volume (3-D).
    pub measure: f64,
}

/// How the chain was found and what it keeps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoxReport {
    /// "direct", "placed" or "roadmap".
    pub source: String,
    /// The reference box's sides (the start formation's bounding box in the axes
    /// where the goal map is a pure stretch).
    pub reference_sides: Vec<f64>,
    /// The poses, start and goal included.
    pub poses: Vec<PoseReport>,
    /// Certified lower bound on the gap between the swept box and every obstacle,
    /// beyond the agents' radius (so at least the required clearance).
    /// None: no obstacle comes near the swept box (a plan file holds finite numbers only).
    pub box_clearance: Option<f64>,
    /// Roadmap figures, when one was built.
    pub roadmap: Option<RoadmapReport>,
    /// The smallest side the group's box can take while every pair keeps 2 × radius
    /// (by σ_min times the start's closest distance), plus the agents' diameter.
    pub smallest_width: f64,
}

/// What the roadmap did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoadmapReport {
    /// Its settings.
    pub options: RoadmapOptions,
    /// Collision-free poses in the roadmap (start and goal included).
    pub poses: usize,
    /// Legs checked for the swept box.
    pub legs_checked: usize,
    /// Legs found blocked.
    pub legs_blocked: usize,
    /// Poses on the route before shortcuts.
    pub route_poses: usize,
}

/// Why the box planner found no chain.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BoxError {
    /// A pose's box comes too close to an obstacle.
    #[error(
        "the group's box at {pose} ({sides}) comes within {gap:.6} of obstacle {obstacle}, below radius + clearance = {need:.6}: the box method keeps the whole box clear (an obstacle between the agents cannot be passed this way; use the homotopy method)"
    )]
    PoseBlocked {
        /// Which pose, in words.
        pose: String,
        /// Its sides, in words.
        sides: String,
        /// The obstacle's index.
        obstacle: usize,
        /// The box's distance to it.
        gap: f64,
        /// radius + clearance.
        need: f64,
    },
    /// A leg between two of the user's poses sweeps the box into an obstacle.
    #[error(
        "the group's box moving from {from} to {to} comes within {gap:.6} of obstacle {obstacle} (below radius + clearance = {need:.6}) {fraction:.0}% of the way: place a box between them"
    )]
    LegBlocked {
        /// From which pose, in words.
        from: String,
        /// To which pose.
        to: String,
        /// The obstacle.
        obstacle: usize,
        /// The box's distance to it there.
        gap: f64,
        /// radius + clearance.
        need: f64,
        /// Where along the leg, in percent.
        fraction: f64,
    },
    /// The roadmap found no chain.
    #[error(
        "no chain of boxes from the start box to the goal box among {poses} collision-free poses (seed {seed}; {blocked} of {checked} legs checked were blocked): the group's box is {start_sides} at the start, and the narrowest it can become is {smallest_width:.6} wide (agents included, keeping 2 × radius apart, sides stretched at most ×4); a passage narrower than that plus 2 × clearance ({clearance:.6}) cannot be passed, a wider one may need more samples ([continuum.roadmap] samples) or placed boxes{passage}"
    )]
    NoChain {
        /// Poses sampled.
        poses: usize,
        /// The seed.
        seed: u64,
        /// Legs checked.
        checked: usize,
        /// Legs blocked.
        blocked: usize,
        /// The start box's sides, in words.
        start_sides: String,
        /// Narrowest width reachable, agents included.
        smallest_width: f64,
        /// The clearance kept on each side.
        clearance: f64,
        /// In 2-D, the narrowest passage on the best way for a disc from the start
        /// box's centre to the goal box's, in words (empty in 3-D).
        passage: String,
    },
}

/// The obstacles, the gap to keep and the bounds of a leg's motion.
struct World<'a, const D: usize> {
    obstacles: Vec<(&'a Obstacle, Aabb<D>)>,
    /// radius + clearance.
    need: f64,
    reference: &'a ReferenceBox<D>,
}

impl<'a, const D: usize> World<'a, D> {
    fn new(obstacles: &'a [Obstacle], need: f64, reference: &'a ReferenceBox<D>) -> Self {
        World {
            obstacles: obstacles.iter().map(|o| (o, o.aabb::<D>())).collect(),
            need,
            reference,
        }
    }

    fn oriented(&self, pose: &Pose<D>) -> OrientedBox<D> {
        OrientedBox {
            center: pose.center,
            axes: pose.rotation,
            half: std::array::from_fn(|i| self.reference.half[i] * pose.log_scale[i].exp()),
        }
    }

    /// (lower bound on the distance from the pose's box to the nearest obstacle
    /// within `reach` of it, that obstacle); obstacles farther than `reach` are skipped.
    fn distance(&self, pose: &Pose<D>, reach: f64) -> (f64, usize) {
        let b = self.oriented(pose);
        let extent = norm(&b.half);
        let mut best = (f64::INFINITY, usize::MAX);
        for (k, (o, aabb)) in self.obstacles.iter().enumerate() {
            let gap = aabb.distance_2(&Aabb::point(b.center)).sqrt() - extent;
            if gap > reach.min(best.0) {
                continue;
            }
            let d = o.box_distance_lower_bound(&b);
            if d < best.0 {
                best = (d, k);
            }
        }
        best
    }

    /// Checks the leg from `a` to `b` continuously: Ok(certified lower bound on the
    /// gap beyond `need`) or Err((h, obstacle, gap)) where the box is too close.
    fn leg(&self, a: &Pose<D>, b: &Pose<D>) -> Result<f64, (f64, usize, f64)> {
        let turn = turn_between(a, b);
        let lipschitz = leg_lipschitz(a, b, &turn, &self.reference.half);
        let mut stack = vec![(0.0f64, 1.0f64, 0u32)];
        let mut certified = f64::INFINITY;
        while let Some((h0, h1, depth)) = stack.pop() {
            let hm = 0.5 * (h0 + h1);
            let dev = 0.5 * (h1 - h0) * lipschitz;
            let pose = leg_pose(a, b, &turn, hm);
            let (d, k) = self.distance(&pose, self.need + dev + 1.0);
            if !(d > self.need) {
                return Err((hm, k, d));
            }
            if d - dev > self.need {
                certified = certified.min(d - dev - self.need);
                continue;
            }
            if depth >= 40 {
                return Err((hm, k, d - dev));
            }
            stack.push((hm, h1, depth + 1));
            stack.push((h0, hm, depth + 1));
        }
        Ok(certified)
    }
}

/// The 2-D skew generator of a turn by `theta`, as a D × D matrix.
fn planar_turn<const D: usize>(theta: f64) -> Mat<D> {
    let mut g = matrix::zero::<D>();
    g[0][1] = -theta;
    g[1][0] = theta;
    g
}

fn angle_of<const D: usize>(r: &Mat<D>) -> f64 {
    r[1][0].atan2(r[0][0])
}

/// The generator Ω with b.rotation = a.rotation · exp Ω.
fn turn_between<const D: usize>(a: &Pose<D>, b: &Pose<D>) -> Mat<D> {
    if D == 2 {
        planar_turn(b.angle - a.angle)
    } else {
        matrix::rotation_generator(&matrix::mul(&matrix::transpose(&a.rotation), &b.rotation))
    }
}

fn leg_pose<const D: usize>(a: &Pose<D>, b: &Pose<D>, turn: &Mat<D>, h: f64) -> Pose<D> {
    Pose {
        center: std::array::from_fn(|i| a.center[i] + h * (b.center[i] - a.center[i])),
        angle: a.angle + h * (b.angle - a.angle),
        rotation: matrix::mul(&a.rotation, &matrix::rotation_exp(&matrix::scaled(h, turn))),
        log_scale: std::array::from_fn(|i| a.log_scale[i] + h * (b.log_scale[i] - a.log_scale[i])),
    }
}

/// The most any point of the box moves per unit h along the leg: |Δc| + |half| ·
/// e^{max l} · (|Ω| + max |Δl|).
fn leg_lipschitz<const D: usize>(a: &Pose<D>, b: &Pose<D>, turn: &Mat<D>, half: &Point<D>) -> f64 {
    let dc = norm(&std::array::from_fn::<f64, D, _>(|i| b.center[i] - a.center[i]));
    let e_max = (0..D)
        .map(|i| a.log_scale[i].max(b.log_scale[i]))
        .fold(f64::NEG_INFINITY, f64::max)
        .exp();
    let rho =
        matrix::frobenius(turn) / std::f64::consts::SQRT_2 + (0..D).map(|i| (b.log_scale[i] - a.log_scale[i]).abs()).fold(0.0, f64::max);
    (dc + norm(half) * e_max * rho) * (1.0 + 1e-12)
}

/// The `k` nearest poses of every pose by `cost` (ties by index), each list nearest
/// first: exactly what sorting all n − 1 costs of each pose gives, found by a sweep
/// along the first coordinate of the centres (a leg's cost is at least the distance its
/// centre moves, so the sweep stops where that distance alone passes the k-th cost), in
/// parallel over the poses.
fn nearest_poses<const D: usize>(
    nodes: &[Pose<D>],
    k: usize,
    cost: &(impl Fn(&Pose<D>, &Pose<D>) -> f64 + Sync),
) -> Vec<Vec<(f64, usize)>> {
    let n = nodes.len();
    let mut by_x: Vec<usize> = (0..n).collect();
    by_x.sort_by(|&i, &j| nodes[i].center[0].total_cmp(&nodes[j].center[0]).then(i.cmp(&j)));
    let mut rank = vec![0; n];
    for (r, &i) in by_x.iter().enumerate() {
        rank[i] = r;
    }
    let order = |x: &(f64, usize), y: &(f64, usize)| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1));
    (0..n)
        .into_par_iter()
        .map(|i| {
            let x = nodes[i].center[0];
            // The best k so far, worst last.
            let mut best: Vec<(f64, usize)> = Vec::with_capacity(k + 1);
            let (mut left, mut right) = (rank[i], rank[i] + 1);
            loop {
                let gap = |r: usize| (nodes[by_x[r]].center[0] - x).abs();
                let next = match (left.checked_sub(1), (right < n).then_some(right)) {
                    (Some(l), Some(r)) => {
                        if gap(l) <= gap(r) {
                            left = l;
                            l
                        } else {
                            right += 1;
                            r
                        }
                    }
                    (Some(l), None) => {
                        left = l;
                        l
                    }
                    (None, Some(r)) => {
                        right += 1;
                        r
                    }
                    (None, None) => break,
                };
                // Every pose not yet seen is at least this far along x, and so costs at least this.
                if best.len() == k && best.last().is_some_and(|w| gap(next) > w.0) {
                    break;
                }
                let j = by_x[next];
                let candidate = (cost(&nodes[i], &nodes[j]), j);
                if best.len() < k || best.last().is_some_and(|w| order(&candidate, w).is_lt()) {
                    let at = best.partition_point(|e| order(e, &candidate).is_lt());
                    best.insert(at, candidate);
                    best.truncate(k);
                }
            }
            best
        })
        .collect()
}

/// The reference box and the goal pose of the map X ↦ Q_T X + b_T: Q_T = U Σ Vᵀ
/// with U, V rotations; the reference box is the start's bounding box in the axes V.
fn frame<const D: usize>(start: &[Point<D>], q_t: &Mat<D>, b_t: &Point<D>) -> (ReferenceBox<D>, Pose<D>, Pose<D>) {
    let qtq = matrix::mul(&matrix::transpose(q_t), q_t);
    let (mut values, mut v) = matrix::symmetric_eigen(&qtq);
    let spread = values.iter().copied().fold(f64::NEG_INFINITY, f64::max) - values.iter().copied().fold(f64::INFINITY, f64::min);
    if spread <= 1e-12 * values.iter().copied().fold(0.0, f64::max) {
        // A similarity: any axes diagonalise it; keep the world's.
        v = matrix::identity();
        values = [values.iter().sum::<f64>() / D as f64; D];
    }
    if matrix::det(&v) < 0.0 {
        for row in v.iter_mut() {
            row[D - 1] = -row[D - 1];
        }
    }
    let sigma: Point<D> = values.map(|x| x.max(0.0).sqrt());
    // U = Q_T V Σ⁻¹ (a rotation, as det Q_T > 0).
    let qv = matrix::mul(q_t, &v);
    let mut u: Mat<D> = std::array::from_fn(|i| std::array::from_fn(|j| qv[i][j] / sigma[j]));
    u = orthonormalised(&u);
    let local: Vec<Point<D>> = start
        .iter()
        .map(|x| std::array::from_fn(|k| (0..D).map(|i| v[i][k] * x[i]).sum()))
        .collect();
    let lo: Point<D> = std::array::from_fn(|k| local.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min));
    let hi: Point<D> = std::array::from_fn(|k| local.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max));
    let mid: Point<D> = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
    let center = matrix::apply(&v, &mid);
    let half = std::array::from_fn(|k| 0.5 * (hi[k] - lo[k]));
    let reference = ReferenceBox { center, axes: v, half };
    let start_pose = Pose {
        center,
        angle: angle_of(&v),
        rotation: v,
        log_scale: [0.0; D],
    };
    let qc = matrix::apply(q_t, &center);
    let mut turn = angle_of(&u) - angle_of(&v);
    turn -= (turn / std::f64::consts::TAU).round() * std::f64::consts::TAU;
    let goal_pose = Pose {
        center: std::array::from_fn(|i| qc[i] + b_t[i]),
        angle: start_pose.angle + turn,
        rotation: u,
        log_scale: sigma.map(f64::ln),
    };
    (reference, start_pose, goal_pose)
}

/// Gram–Schmidt on the columns (U from Q_T V Σ⁻¹ is orthonormal up to rounding).
fn orthonormalised<const D: usize>(m: &Mat<D>) -> Mat<D> {
    let mut cols: Vec<Point<D>> = (0..D).map(|j| std::array::from_fn(|i| m[i][j])).collect();
    for j in 0..D {
        for k in 0..j {
            let (done, rest) = cols.split_at_mut(j);
            let dot: f64 = rest[0].iter().zip(&done[k]).map(|(a, b)| a * b).sum();
            for (x, y) in rest[0].iter_mut().zip(&done[k]) {
                *x -= dot * y;
            }
        }
        let n = norm(&cols[j]);
        for x in cols[j].iter_mut() {
            *x /= n;
        }
    }
    std::array::from_fn(|i| std::array::from_fn(|j| cols[j][i]))
}

fn describe_sides<const D: usize>(reference: &ReferenceBox<D>, pose: &Pose<D>) -> String {
    let sides: Vec<String> = (0..D)
        .map(|i| format!("{:.4}", 2.0 * reference.half[i] * pose.log_scale[i].exp()))
        .collect();
    sides.join(" × ")
}

fn pose_report<const D: usize>(reference: &ReferenceBox<D>, pose: &Pose<D>, s: f64) -> PoseReport {
    let sides: Vec<f64> = (0..D).map(|i| 2.0 * reference.half[i] * pose.log_scale[i].exp()).collect();
    let angle = if D == 2 {
        pose.angle
    } else {
        matrix::frobenius(&matrix::rotation_generator(&pose.rotation)) / std::f64::consts::SQRT_2
    };
    PoseReport {
        s,
        center: pose.center.to_vec(),
        angle_deg: angle.to_degrees(),
        measure: sides.iter().product(),
        sides,
    }
}

/// The chain's group parameter at each pose: each leg gets a share of s in
/// proportion to the square root of the most any agent moves on it (the time of a
/// rest-to-rest move under an acceleration limit), so no leg is rushed.
fn knot_params<const D: usize>(poses: &[Pose<D>], half: &Point<D>) -> Vec<f64> {
    let weights: Vec<f64> = poses
        .windows(2)
        .map(|w| leg_lipschitz(&w[0], &w[1], &turn_between(&w[0], &w[1]), half).sqrt().max(1e-9))
        .collect();
    let total: f64 = weights.iter().sum();
    let mut s = vec![0.0];
    let mut acc = 0.0;
    for (k, w) in weights.iter().enumerate() {
        acc += w;
        s.push(if k + 1 == weights.len() { 1.0 } else { acc / total });
    }
    s
}

fn chain_of<const D: usize>(reference: &ReferenceBox<D>, poses: &[Pose<D>]) -> Result<BoxChain<D>, ContinuumError> {
    let s = knot_params(poses, &reference.half);
    let mut knots = vec![BoxKnot {
        s: 0.0,
        center: reference.center,
        turn: matrix::zero(),
        log_scale: [0.0; D],
    }];
    for k in 1..poses.len() {
        knots.push(BoxKnot {
            s: s[k],
            center: poses[k].center,
            turn: turn_between(&poses[k - 1], &poses[k]),
            log_scale: poses[k].log_scale,
        });
    }
    BoxChain::new(reference.center, reference.axes, knots).map_err(ContinuumError::BoxChain)
}

/// The chain of box poses from the start formation's box to the goal map's box,
/// clear of every obstacle by radius + clearance, and its report.
#[allow(clippy::too_many_arguments)]
pub fn plan_chain<const D: usize>(
    start: &[Point<D>],
    q_t: &Mat<D>,
    b_t: &Point<D>,
    obstacles: &[Obstacle],
    radius: f64,
    clearance: f64,
    source: &BoxSource<D>,
) -> Result<(BoxChain<D>, BoxReport), ContinuumError> {
    let (reference, start_pose, goal_pose) = frame(start, q_t, b_t);
    let need = radius + clearance;
    let world = World::new(obstacles, need, &reference);
    let d0 = crate::geometry::closest_pair(start).map(|c| c.2);
    // σ_min ≥ e^{min l} keeps every pair 2r apart when e^{min l} d₀ ≥ 2r.
    let log_floor = match d0 {
        Some(d) if radius > 0.0 => (2.0 * radius / d * (1.0 + 1e-9)).ln().max(-LOG_CAP),
        _ => -LOG_CAP,
    };
    let short = reference.half.iter().copied().fold(f64::INFINITY, f64::min);
    let smallest_width = 2.0 * short * log_floor.exp() + 2.0 * radius;
    for (name, pose) in [("the start", &start_pose), ("the goal", &goal_pose)] {
        let (gap, k) = world.distance(pose, f64::INFINITY);
        if !(gap > need) {
            return Err(ContinuumError::Boxes(BoxError::PoseBlocked {
                pose: name.into(),
                sides: describe_sides(&reference, pose),
                obstacle: k,
                gap,
                need,
            }));
        }
    }
    let mut roadmap = None;
    let (poses, source_name) = match source {
        BoxSource::Placed(placed) => {
            let mut poses = vec![start_pose];
            for (i, p) in placed.iter().enumerate() {
                let previous: Pose<D> = poses[poses.len() - 1];
                let angle = if D == 2 {
                    // The user's angles are absolute; the turn is the nearest way round.
                    let a = angle_of(&p.rotation);
                    let mut d = a - previous.angle;
                    d -= (d / std::f64::consts::TAU).round() * std::f64::consts::TAU;
                    previous.angle + d
                } else {
                    0.0
                };
                let log_scale = std::array::from_fn(|k| {
                    if reference.half[k] > 0.0 {
                        (p.sides[k] / (2.0 * reference.half[k])).ln()
                    } else {
                        0.0
                    }
                });
                let pose = Pose {
                    center: p.center,
                    angle,
                    rotation: p.rotation,
                    log_scale,
                };
                let (gap, k) = world.distance(&pose, f64::INFINITY);
                if !(gap > need) {
                    return Err(ContinuumError::Boxes(BoxError::PoseBlocked {
                        pose: format!("continuum.boxes[{i}]"),
                        sides: describe_sides(&reference, &pose),
                        obstacle: k,
                        gap,
                        need,
                    }));
                }
                poses.push(pose);
            }
            let mut goal = goal_pose;
            if D == 2 {
                let last = poses[poses.len() - 1].angle;
                let mut d = goal.angle - last;
                d -= (d / std::f64::consts::TAU).round() * std::f64::consts::TAU;
                goal.angle = last + d;
            }
            poses.push(goal);
            let name = |k: usize| match k {
                0 => "the start box".to_string(),
                k if k == poses.len() - 1 => "the goal box".to_string(),
                k => format!("continuum.boxes[{}]", k - 1),
            };
            for k in 1..poses.len() {
                if let Err((h, obstacle, gap)) = world.leg(&poses[k - 1], &poses[k]) {
                    return Err(ContinuumError::Boxes(BoxError::LegBlocked {
                        from: name(k - 1),
                        to: name(k),
                        obstacle,
                        gap,
                        need,
                        fraction: 100.0 * h,
                    }));
                }
            }
            (poses, "placed")
        }
        BoxSource::Roadmap(options) => {
            if world.leg(&start_pose, &goal_pose).is_ok() {
                (vec![start_pose, goal_pose], "direct")
            } else {
                let (poses, report) =
                    roadmap_chain(&world, &start_pose, &goal_pose, log_floor, smallest_width, options).map_err(ContinuumError::Boxes)?;
                roadmap = Some(report);
                (poses, "roadmap")
            }
        }
    };
    let mut box_clearance = f64::INFINITY;
    for w in poses.windows(2) {
        box_clearance = box_clearance.min(world.leg(&w[0], &w[1]).unwrap_or(0.0));
    }
    let chain = chain_of(&reference, &poses)?;
    let params = knot_params(&poses, &reference.half);
    let report = BoxReport {
        source: source_name.into(),
        poses: poses.iter().zip(&params).map(|(p, &s)| pose_report(&reference, p, s)).collect(),
        reference_sides: reference.half.iter().map(|h| 2.0 * h).collect(),
        box_clearance: box_clearance.is_finite().then_some(box_clearance + clearance),
        roadmap,
        smallest_width,
    };
    Ok((chain, report))
}

/// In 2-D: the widest disc that travels from the start box's centre to the goal box's
/// among the obstacles (the tangent graph of [`crate::route`], by bisection), in words.
fn narrowest_passage<const D: usize>(world: &World<'_, D>, start: &Pose<D>, goal: &Pose<D>) -> String {
    if D != 2 {
        return String::new();
    }
    let obstacles: Vec<Obstacle> = world.obstacles.iter().map(|(o, _)| (*o).clone()).collect();
    let top = norm(&world.reference.half) * LOG_CAP.exp() + world.need;
    let slack = 1e-6 * top.max(1e-300);
    let widest = crate::route::widest_passing(
        [start.center[0], start.center[1]],
        [goal.center[0], goal.center[1]],
        &obstacles,
        slack,
        top,
    );
    if widest >= top * (1.0 - 2e-3) {
        format!("; a disc of radius {top:.6}, wider than the group's box, does travel from the start box's centre to the goal box's: a way round exists, which more samples or placed boxes may find")
    } else {
        format!(
            "; the widest disc that travels from the start box's centre to the goal box's has radius {widest:.6}, so the narrowest passage on its best way is about {:.6} wide",
            2.0 * widest
        )
    }
}

fn short_side<const D: usize>(half: &Point<D>) -> f64 {
    half.iter().copied().fold(f64::INFINITY, f64::min)
}

/// Moves every inner pose's shape towards the goal's (or else the start's), at the
/// pose's own area, as far as its two legs stay clear (bisection on the fraction):
/// a sample squeezed flatter than its passage needs keeps the agents closer than
/// they need be. Returns the legs checked.
fn relax_shapes<const D: usize>(world: &World<'_, D>, poses: &mut [Pose<D>], log_floor: f64) -> usize {
    let mut checked = 0;
    let shape_of = |p: &Pose<D>| -> Point<D> {
        let mean = p.log_scale.iter().sum::<f64>() / D as f64;
        p.log_scale.map(|l| l - mean)
    };
    let last = poses.len() - 1;
    for i in 1..last {
        let pose = poses[i];
        let mean = pose.log_scale.iter().sum::<f64>() / D as f64;
        for target in [shape_of(&poses[last]), shape_of(&poses[0])] {
            let to: Point<D> = target.map(|w| mean + w);
            if to.iter().any(|&l| l < log_floor) {
                continue;
            }
            let at = |t: f64| Pose {
                log_scale: std::array::from_fn(|k| pose.log_scale[k] + t * (to[k] - pose.log_scale[k])),
                ..pose
            };
            let clear = |p: &Pose<D>, checked: &mut usize| {
                *checked += 2;
                world.leg(&poses[i - 1], p).is_ok() && world.leg(p, &poses[i + 1]).is_ok()
            };
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            if clear(&at(1.0), &mut checked) {
                lo = 1.0;
            } else {
                for _ in 0..8 {
                    let mid = 0.5 * (lo + hi);
                    if clear(&at(mid), &mut checked) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
            }
            if lo > 0.0 {
                poses[i] = at(lo);
                break;
            }
        }
    }
    checked
}

/// The log-stretches, at log-area m per axis, of `end`'s own shape and of the shapes
/// squeezed flat along each axis (the others stretched alike), within [floor, cap].
fn end_and_flat_shapes<const D: usize>(end: &Pose<D>, m: f64, log_floor: f64) -> Vec<Point<D>> {
    let mean = end.log_scale.iter().sum::<f64>() / D as f64;
    let mut shapes = vec![end.log_scale.map(|l| (l - mean + m).max(log_floor))];
    let squeeze = (m - log_floor).min((LOG_CAP - m) * (D as f64 - 1.0)).max(0.0);
    for axis in 0..D {
        shapes.push(std::array::from_fn(|i| {
            if i == axis {
                m - squeeze
            } else {
                m + squeeze / (D as f64 - 1.0)
            }
        }));
    }
    shapes
}

/// A unit vector uniform on the circle (2-D) or the sphere (3-D).
fn random_direction<const D: usize>(rng: &mut rand_chacha::ChaCha8Rng) -> Point<D> {
    let phi = std::f64::consts::TAU * unit(rng);
    if D == 2 {
        return std::array::from_fn(|i| if i == 0 { phi.cos() } else { phi.sin() });
    }
    let z = 2.0 * unit(rng) - 1.0;
    let r = (1.0 - z * z).max(0.0).sqrt();
    std::array::from_fn(|i| match i {
        0 => r * phi.cos(),
        1 => r * phi.sin(),
        _ => z,
    })
}

/// A 3-D roadmap pose at `center`: the start's or the goal's orientation or a uniform
/// random one (Shoemake's quaternion), and the start's or the goal's shape, one axis
/// squeezed flat (the other two stretched alike), or a random shape, all of volume
/// e^{3m} with every log-stretch within [floor, cap].
fn spatial_pose<const D: usize>(
    rng: &mut rand_chacha::ChaCha8Rng,
    center: Point<D>,
    start: &Pose<D>,
    goal: &Pose<D>,
    m: f64,
    log_floor: f64,
) -> Pose<D> {
    let rotation = match (unit(rng) * 3.0) as usize {
        0 => start.rotation,
        1 => goal.rotation,
        _ => {
            let (u1, u2, u3) = (unit(rng), unit(rng), unit(rng));
            let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
            let (t2, t3) = (std::f64::consts::TAU * u2, std::f64::consts::TAU * u3);
            let [w, x, y, z] = [b * t3.cos(), a * t2.sin(), a * t2.cos(), b * t3.sin()];
            let r = [
                [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
                [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
                [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
            ];
            std::array::from_fn(|i| std::array::from_fn(|j| r[i.min(2)][j.min(2)]))
        }
    };
    let shape_of = |p: &Pose<D>| -> Point<D> {
        let mean = p.log_scale.iter().sum::<f64>() / D as f64;
        p.log_scale.map(|l| l - mean)
    };
    let mut w: Point<D> = match (unit(rng) * 5.0) as usize {
        0 => shape_of(start),
        1 => shape_of(goal),
        2 => {
            let axis = ((unit(rng) * D as f64) as usize).min(D - 1);
            std::array::from_fn(|i| if i == axis { -(D as f64 - 1.0) } else { 1.0 }).map(|x| x * 2.0 * LOG_CAP)
        }
        _ => {
            let raw: Point<D> = std::array::from_fn(|_| 2.0 * unit(rng) - 1.0);
            let mean = raw.iter().sum::<f64>() / D as f64;
            raw.map(|x| (x - mean) * 2.0 * LOG_CAP)
        }
    };
    // Shrink the shape towards a cube until every log-stretch is within its bounds.
    let over = w
        .iter()
        .map(|&x| {
            if x < 0.0 {
                x / (log_floor - m).min(-1e-12)
            } else {
                x / (LOG_CAP - m).max(1e-12)
            }
        })
        .fold(1.0, f64::max);
    w = w.map(|x| x / over);
    Pose {
        center,
        angle: 0.0,
        rotation,
        log_scale: w.map(|x| m + x),
    }
}

/// A uniform f64 in [0, 1) from the generator (53 bits: value-stable across platforms).
fn unit(rng: &mut rand_chacha::ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// The roadmap's search: sample collision-free poses at the roadmap's area, join
/// each to its nearest, search lazily (check the legs of the cheapest route, drop
/// the blocked ones, search again), then shortcut the route.
#[allow(
    clippy::too_many_lines,
    reason = "sampling, the lazy search and the shortcuts share the roadmap's poses, its cache of checked legs and its counts"
)]
fn roadmap_chain<const D: usize>(
    world: &World<'_, D>,
    start: &Pose<D>,
    goal: &Pose<D>,
    log_floor: f64,
    smallest_width: f64,
    options: &RoadmapOptions,
) -> Result<(Vec<Pose<D>>, RoadmapReport), BoxError> {
    let half = &world.reference.half;
    // The roadmap's log-area per axis: the smaller of the two ends' (see the module notes).
    let mean = |p: &Pose<D>| p.log_scale.iter().sum::<f64>() / D as f64;
    let m = mean(start).min(mean(goal));
    // Where the centres may go: every obstacle, the two ends, and a margin of the box's size.
    let extent = norm(half) * m.exp() + world.need;
    // Room round the obstacles' ends for the box to go round them.
    let reach = 3.0 * extent;
    let mut lo = [f64::INFINITY; D];
    let mut hi = [f64::NEG_INFINITY; D];
    let mut grow = |p: &[f64]| {
        for i in 0..D {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    };
    grow(&start.center);
    grow(&goal.center);
    for (_, aabb) in &world.obstacles {
        // Obstacles unbounded along an axis (none today) would not widen the map.
        let finite = |v: &Point<D>| v.iter().all(|x| x.is_finite());
        if finite(&aabb.lo) && finite(&aabb.hi) {
            grow(&aabb.lo);
            grow(&aabb.hi);
        }
    }
    let (a_lo, a_hi) = (
        start.angle.min(goal.angle) - std::f64::consts::FRAC_PI_2,
        start.angle.max(goal.angle) + std::f64::consts::FRAC_PI_2,
    );
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(options.seed);
    let mut nodes = vec![*start, *goal];
    // Seeds along the straight way: at 16 places between the ends, the ends' shapes and
    // orientations and the shapes squeezed flat along each axis, so that "flatten, pass,
    // spread" (the common case, Fig. 24) needs no lucky sample.
    for k in 1..16 {
        let u = k as f64 / 16.0;
        let center: Point<D> = std::array::from_fn(|i| start.center[i] + u * (goal.center[i] - start.center[i]));
        for end in [start, goal] {
            for shape in end_and_flat_shapes(end, m, log_floor) {
                let pose = Pose {
                    center,
                    log_scale: shape,
                    ..*end
                };
                if world.distance(&pose, world.need + 1.0).0 > world.need {
                    nodes.push(pose);
                }
            }
        }
    }
    let mut checked = 0usize;
    let mut blocked_count = 0usize;
    let mut status: std::collections::HashMap<(usize, usize), bool> = std::collections::HashMap::new();
    for round in 0..2 {
        let target = nodes.len() + if round == 0 { options.samples } else { 4 * options.samples };
        let mut attempts = 0usize;
        while nodes.len() < target && attempts < 50 * (target + 1) {
            attempts += 1;
            let mut bridge: Option<(Point<D>, Point<D>)> = None;
            // Where: uniform over the map, or near the straight way from start to goal
            // (passages on it are the common case), or by the bridge test (two poses in
            // obstacles with a free one between them: the middle of a narrow passage).
            let mode = unit(&mut rng);
            let uniform = |rng: &mut rand_chacha::ChaCha8Rng| -> Point<D> {
                std::array::from_fn(|i| lo[i] - reach + (hi[i] - lo[i] + 2.0 * reach) * unit(rng))
            };
            let center: Point<D> = if mode < 0.4 {
                uniform(&mut rng)
            } else if mode < 0.7 {
                let u = unit(&mut rng);
                let off: Point<D> = std::array::from_fn(|_| 2.0 * unit(&mut rng) - 1.0);
                std::array::from_fn(|i| start.center[i] + u * (goal.center[i] - start.center[i]) + 2.0 * extent * off[i])
            } else {
                let a = uniform(&mut rng);
                let dir: Point<D> = random_direction(&mut rng);
                let len = extent * (0.5 + 2.5 * unit(&mut rng));
                let b: Point<D> = std::array::from_fn(|i| a[i] + len * dir[i]);
                bridge = Some((a, b));
                std::array::from_fn(|i| 0.5 * (a[i] + b[i]))
            };
            let pose = if D == 2 {
                // Aspect: l = m ± w, within the floor that keeps agents apart and the cap.
                let w_max = (m - log_floor).min(LOG_CAP - m).max(0.0);
                let aspect = |p: &Pose<D>| 0.5 * (p.log_scale[0] - p.log_scale[1]);
                // Narrow passages are usually passed in the start's or the goal's shape, or
                // squeezed flat: half the samples take one of those shapes at a random place.
                let (angle, w) = match (unit(&mut rng) * 10.0) as usize {
                    0 => (start.angle, aspect(start)),
                    1 => (goal.angle, aspect(goal)),
                    2 => (start.angle, w_max),
                    3 => (start.angle, -w_max),
                    4 => (goal.angle, if aspect(goal) >= 0.0 { w_max } else { -w_max }),
                    _ => (a_lo + (a_hi - a_lo) * unit(&mut rng), w_max * (2.0 * unit(&mut rng) - 1.0)),
                };
                let w = w.clamp(-w_max, w_max);
                Pose {
                    center,
                    angle,
                    rotation: matrix::rotation_exp(&planar_turn(angle)),
                    log_scale: std::array::from_fn(|i| if i == 0 { m + w } else { m - w }),
                }
            } else {
                spatial_pose(&mut rng, center, start, goal, m, log_floor)
            };
            if let Some((a, b)) = bridge.take() {
                let blocked = |c: Point<D>| world.distance(&Pose { center: c, ..pose }, world.need + 1.0).0 <= world.need;
                if !(blocked(a) && blocked(b)) {
                    continue;
                }
            }
            if world.distance(&pose, world.need + 1.0).0 > world.need {
                nodes.push(pose);
            }
        }
        let cost = |a: &Pose<D>, b: &Pose<D>| leg_lipschitz(a, b, &turn_between(a, b), half);
        // Each pose's nearest neighbours (by the leg's motion bound), both ways.
        let n = nodes.len();
        let mut adjacency: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
        let nearest = nearest_poses(&nodes, options.neighbours, &cost);
        for (i, near) in nearest.iter().enumerate() {
            for &(c, j) in near {
                if !adjacency[i].iter().any(|e| e.0 == j) {
                    adjacency[i].push((j, c));
                    adjacency[j].push((i, c));
                }
            }
        }
        // Lazy search.
        while let Some(route) = crate::route::dijkstra(&adjacency, 0, 1, |i, j| status.get(&(i.min(j), i.max(j))) != Some(&false)) {
            let mut all_clear = true;
            for w in route.windows(2) {
                let key = (w[0].min(w[1]), w[0].max(w[1]));
                if status.contains_key(&key) {
                    continue;
                }
                checked += 1;
                let clear = world.leg(&nodes[w[0]], &nodes[w[1]]).is_ok();
                status.insert(key, clear);
                if !clear {
                    blocked_count += 1;
                    all_clear = false;
                    break;
                }
            }
            if all_clear {
                let route_poses = route.len();
                let poses: Vec<Pose<D>> = route.iter().map(|&i| nodes[i]).collect();
                let mut shortcut = vec![poses[0]];
                let mut i = 0;
                while i + 1 < poses.len() {
                    let mut j = poses.len() - 1;
                    while j > i + 1 {
                        checked += 1;
                        if world.leg(&poses[i], &poses[j]).is_ok() {
                            break;
                        }
                        j -= 1;
                    }
                    shortcut.push(poses[j]);
                    i = j;
                }
                checked += relax_shapes(world, &mut shortcut, log_floor);
                return Ok((
                    shortcut,
                    RoadmapReport {
                        options: *options,
                        poses: nodes.len(),
                        legs_checked: checked,
                        legs_blocked: blocked_count,
                        route_poses,
                    },
                ));
            }
        }
    }
    let start_sides = half.iter().map(|h| format!("{:.4}", 2.0 * h)).collect::<Vec<_>>().join(" × ");
    Err(BoxError::NoChain {
        poses: nodes.len(),
        seed: options.seed,
        checked,
        blocked: blocked_count,
        start_sides,
        smallest_width,
        clearance: world.need - (smallest_width - 2.0 * short_side(half) * log_floor.exp()) / 2.0,
        passage: narrowest_passage(world, start, goal),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The k nearest by sorting every cost: what the roadmap's sweep must give.
    fn brute_nearest<const D: usize>(nodes: &[Pose<D>], k: usize, cost: impl Fn(&Pose<D>, &Pose<D>) -> f64) -> Vec<Vec<(f64, usize)>> {
        (0..nodes.len())
            .map(|i| {
                let mut near: Vec<(f64, usize)> = (0..nodes.len())
                    .filter(|&j| j != i)
                    .map(|j| (cost(&nodes[i], &nodes[j]), j))
                    .collect();
                near.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
                near.truncate(k);
                near
            })
            .collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn the_roadmaps_nearest_poses_are_those_of_sorting_every_cost(
            poses in prop::collection::vec((prop::array::uniform2(-5.0f64..5.0), -3.0f64..3.0, -0.7f64..0.7), 1..60),
            k in 1usize..14,
            on_a_grid in any::<bool>(),
        ) {
            // On a grid many costs tie: the order by index must still be the brute force's.
            let nodes: Vec<Pose<2>> = poses
                .iter()
                .map(|&(c, angle, w)| {
                    let center = if on_a_grid { c.map(|x| x.round()) } else { c };
                    let angle = if on_a_grid { angle.round() } else { angle };
                    Pose { center, angle, rotation: matrix::rotation_exp(&planar_turn(angle)), log_scale: [w, -w] }
                })
                .collect();
            let half = [1.5, 0.5];
            let cost = |a: &Pose<2>, b: &Pose<2>| leg_lipschitz(a, b, &turn_between(a, b), &half);
            prop_assert_eq!(nearest_poses(&nodes, k, &cost), brute_nearest(&nodes, k, cost));
        }
    }
}
