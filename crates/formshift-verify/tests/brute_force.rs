//! The verifier against brute force, for every kind of trajectory it takes (a planned
//! path under a time law, samples joined by straight lines, an affine map of a
//! formation, degree-7 pieces evaluated exactly or as a drone does in float32), in the plane and in space, among every obstacle shape (polygon, disc,
//! ball, box, and a polygon seen in space as its prism): no planner is involved.
//!
//! Every certified lower bound (separation, clearance) must lie below the dense
//! brute-force minimum, and every certified upper bound (speed, acceleration) above the
//! brute-force maximum; where the verifier claims tightness, it is checked too.

use formshift_motion::affine::{AffineMap, MapSpec};
use formshift_motion::fit::{fit_group, FitKind, Samples};
use formshift_motion::geometry::Obstacle;
use formshift_motion::path::{HermitePath, Point};
use formshift_motion::poly::PiecewisePoly;
use formshift_motion::timing::{LawShape, TimeLaw};
use formshift_verify::{verify, Report, Sampled, Trajectories, VerifyOptions};
use proptest::prelude::*;

/// A small deterministic generator in [−1, 1).
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

    fn point<const D: usize>(&mut self, scale: f64) -> Point<D> {
        std::array::from_fn(|_| scale * self.next())
    }
}

/// Where every agent is at time t, by the trajectory's own definition.
fn positions_at<const D: usize>(trajectory: &Trajectories<D>, t: f64) -> Vec<Point<D>> {
    use formshift_motion::path::GroupPath;
    match trajectory {
        Trajectories::Planned { path, law } => (0..path.agents()).map(|j| path.position(j, law.s(t))).collect(),
        Trajectories::Affine { map, start, law } => {
            let (q, b) = map.at(law.s(t));
            start
                .iter()
                .map(|x| std::array::from_fn(|i| (0..D).map(|k| q[i][k] * x[k]).sum::<f64>() + b[i]))
                .collect()
        }
        Trajectories::Pieces { agents, float32 } => agents
            .iter()
            .map(|a| if *float32 { a.position_f32(t) } else { a.evaluate(t)[0] })
            .collect(),
        Trajectories::Sampled(s) => {
            let times = s.times();
            let k = times.partition_point(|&u| u <= t).clamp(1, times.len() - 1);
            let (t0, t1) = (times[k - 1], times[k]);
            let u = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
            (0..s.agents())
                .map(|j| {
                    let n = s.agents();
                    let (p, q) = (s.positions()[(k - 1) * n + j], s.positions()[k * n + j]);
                    std::array::from_fn(|i| p[i] + u * (q[i] - p[i]))
                })
                .collect()
        }
    }
}

fn duration<const D: usize>(trajectory: &Trajectories<D>) -> f64 {
    match trajectory {
        Trajectories::Planned { law, .. } | Trajectories::Affine { law, .. } => law.duration(),
        Trajectories::Sampled(s) => s.times().last().copied().unwrap_or(0.0),
        Trajectories::Pieces { agents, .. } => agents.iter().map(|a| a.duration()).fold(0.0, f64::max),
    }
}

fn distance<const D: usize>(p: &Point<D>, q: &Point<D>) -> f64 {
    p.iter().zip(q).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt()
}

/// The brute force's figures over `steps` equal steps of time: the smallest pair
/// distance, the smallest clearance (beyond `radius`), the largest speed and the
/// largest acceleration by finite differences.
struct Brute {
    separation: f64,
    clearance: f64,
    speed: f64,
    acceleration: f64,
}

fn brute<const D: usize>(trajectory: &Trajectories<D>, obstacles: &[Obstacle], radius: f64, steps: usize) -> Brute {
    let total = duration(trajectory);
    let h = total / steps as f64;
    let frames: Vec<Vec<Point<D>>> = (0..=steps).map(|k| positions_at(trajectory, k as f64 * h)).collect();
    let n = frames[0].len();
    let mut out = Brute {
        separation: f64::INFINITY,
        clearance: f64::INFINITY,
        speed: 0.0,
        acceleration: 0.0,
    };
    for (k, frame) in frames.iter().enumerate() {
        for i in 0..n {
            for j in i + 1..n {
                out.separation = out.separation.min(distance(&frame[i], &frame[j]));
            }
            for o in obstacles {
                out.clearance = out.clearance.min(o.signed_distance(&frame[i]) - radius);
            }
            if k > 0 {
                out.speed = out.speed.max(distance(&frame[i], &frames[k - 1][i]) / h);
            }
            if k > 0 && k < steps {
                let second: Point<D> = std::array::from_fn(|c| (frames[k + 1][i][c] - 2.0 * frame[i][c] + frames[k - 1][i][c]) / (h * h));
                out.acceleration = out.acceleration.max(second.iter().map(|x| x * x).sum::<f64>().sqrt());
            }
        }
    }
    out
}

/// The certified bounds against the brute force; `tight` where the verifier's search
/// is exact up to its accuracy (outside obstacles, between samples of smooth paths).
fn check<const D: usize>(trajectory: &Trajectories<D>, obstacles: &[Obstacle], radius: f64) -> Result<Report, TestCaseError> {
    let options = VerifyOptions {
        radius,
        obstacles: obstacles.to_vec(),
        ..Default::default()
    };
    let report = verify(trajectory, &options);
    let b = brute(trajectory, obstacles, radius, 3000);
    if let Some(s) = &report.separation {
        prop_assert!(
            s.min <= b.separation + 1e-12,
            "separation bound {} above brute {}",
            s.min,
            b.separation
        );
        prop_assert!(s.attained >= s.min, "attained {} below the bound {}", s.attained, s.min);
        // The attained pair distance is one the motion has: within the sampling of the brute force.
        // Evaluated in float32, a position is known to the evaluation's allowance.
        let evaluation = match trajectory {
            Trajectories::Pieces { agents, float32: true } => agents.iter().map(PiecewisePoly::evaluation_allowance).fold(0.0, f64::max),
            _ => 0.0,
        };
        prop_assert!(
            s.attained <= b.separation + 1e-9 + 2.0 * evaluation,
            "attained {} above the brute minimum {}",
            s.attained,
            b.separation
        );
    }
    if let Some(c) = &report.clearance {
        prop_assert!(
            c.min <= b.clearance + 1e-12,
            "clearance bound {} above brute {}",
            c.min,
            b.clearance
        );
        prop_assert!(c.attained >= c.min, "attained below the bound");
        if b.clearance <= 0.0 {
            prop_assert!(!report.clearance_ok(), "an agent that touches an obstacle fails");
        }
    }
    // Rounded to float32, positions jump by a rounding at the joints: finite
    // differences there are no speed or acceleration (the pieces before rounding are
    // checked, and the bounds' own test samples one piece densely).
    if matches!(trajectory, Trajectories::Pieces { float32: true, .. }) {
        return Ok(report);
    }
    // Finite differences average the speed over a step (below the largest) and the
    // acceleration over two (below it, to second order in the step).
    let speed = report.speed.bound;
    prop_assert!(
        speed >= b.speed * (1.0 - 1e-9) - 1e-12,
        "speed bound {speed} below brute {}",
        b.speed
    );
    prop_assert!(
        report.speed.attained <= speed * (1.0 + 1e-12) + 1e-12,
        "attained speed above its bound"
    );
    if !matches!(trajectory, Trajectories::Sampled(_)) {
        let accel = report.acceleration.bound;
        prop_assert!(
            accel >= b.acceleration * (1.0 - 1e-3) - 1e-9,
            "acceleration bound {accel} below brute {}",
            b.acceleration
        );
    }
    Ok(report)
}

/// The smallest pair distance of samples joined by straight lines, in closed form: on
/// each piece a pair's offset r(u) = r₀ + u (r₁ − r₀) is nearest at u = −r₀·Δ/|Δ|².
fn piecewise_linear_separation<const D: usize>(samples: &Sampled<D>) -> f64 {
    let (n, p) = (samples.agents(), samples.positions());
    let mut best = f64::INFINITY;
    for k in 1..samples.times().len() {
        for i in 0..n {
            for j in i + 1..n {
                let r0: Point<D> = std::array::from_fn(|c| p[(k - 1) * n + i][c] - p[(k - 1) * n + j][c]);
                let r1: Point<D> = std::array::from_fn(|c| p[k * n + i][c] - p[k * n + j][c]);
                let delta: Point<D> = std::array::from_fn(|c| r1[c] - r0[c]);
                let dd: f64 = delta.iter().map(|x| x * x).sum();
                let u = if dd > 0.0 {
                    (-(0..D).map(|c| r0[c] * delta[c]).sum::<f64>() / dd).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let r: Point<D> = std::array::from_fn(|c| r0[c] + u * delta[c]);
                best = best.min(r.iter().map(|x| x * x).sum::<f64>().sqrt());
            }
        }
    }
    best
}

fn random_path<const D: usize>(noise: &mut Noise, agents: usize, knots: usize) -> HermitePath<D> {
    let knot_list: Vec<f64> = (0..knots).map(|i| i as f64 / (knots - 1) as f64).collect();
    let positions = (0..knots * agents).map(|_| noise.point(4.0)).collect();
    let derivatives = (0..knots * agents).map(|_| noise.point(3.0)).collect();
    HermitePath::try_new(knot_list, agents, positions, derivatives).expect("a valid path")
}

fn random_samples<const D: usize>(noise: &mut Noise, agents: usize, samples: usize) -> Sampled<D> {
    let times: Vec<f64> = (0..samples).map(|k| 2.0 * k as f64 / (samples - 1) as f64).collect();
    let positions = (0..samples * agents).map(|_| noise.point(4.0)).collect();
    Sampled::try_new(times, agents, positions).expect("valid samples")
}

/// x(s) = (I + s Q₁ + s² Q₂) X + s b₁: a polynomial map, det Q(s) possibly passing 0.
fn random_map<const D: usize>(noise: &mut Noise) -> AffineMap<D> {
    let matrix = |noise: &mut Noise, scale: f64, identity: bool| -> Vec<Vec<f64>> {
        (0..D)
            .map(|i| {
                (0..D)
                    .map(|j| if identity && i == j { 1.0 } else { scale * noise.next() })
                    .collect()
            })
            .collect()
    };
    let q = vec![matrix(noise, 0.0, true), matrix(noise, 0.8, false), matrix(noise, 0.5, false)];
    let b = vec![vec![0.0; D], (0..D).map(|_| 3.0 * noise.next()).collect(), vec![0.0; D]];
    AffineMap::from_spec(&MapSpec::Polynomial { q, b }).expect("a valid map")
}

/// One agent's smooth random motion (three sines per axis) fitted by `pieces` degree-7
/// pieces over `duration`: C³, so finite differences see no jumps.
fn random_pieces<const D: usize>(noise: &mut Noise, pieces: usize, duration: f64) -> PiecewisePoly<D> {
    let terms: Vec<[(f64, f64, f64); 3]> = (0..D)
        .map(|_| std::array::from_fn(|_| (3.0 * noise.next(), 2.0 * noise.next(), 3.0 * noise.next())))
        .collect();
    let samples = Samples::even(1, duration, 40 * pieces + 40, |_, t| {
        std::array::from_fn(|c| terms[c].iter().map(|(a, w, phase)| a * (w * t + phase).sin()).sum())
    });
    let mut fit = fit_group(&samples, pieces, FitKind::CRAZYFLIE).expect("a fit");
    fit.agents.pop().expect("one agent")
}

fn planar_obstacles(noise: &mut Noise) -> Vec<Obstacle> {
    let c: Point<2> = noise.point(3.0);
    vec![
        Obstacle::polygon(&[
            [c[0], c[1]],
            [c[0] + 2.0, c[1]],
            [c[0] + 2.0, c[1] + 1.0],
            [c[0] + 1.0, c[1] + 1.0],
            [c[0] + 1.0, c[1] + 2.0],
            [c[0], c[1] + 2.0],
        ])
        .expect("an L"),
        Obstacle::circle(noise.point(4.0), 0.8).expect("a disc"),
    ]
}

fn spatial_obstacles(noise: &mut Noise) -> Vec<Obstacle> {
    let lo: Point<3> = noise.point(3.0);
    vec![
        Obstacle::sphere(noise.point(4.0), 0.9).expect("a ball"),
        Obstacle::cuboid(lo, [lo[0] + 1.5, lo[1] + 0.7, lo[2] + 1.2]).expect("a box"),
        // A polygon in space is its prism along z.
        Obstacle::polygon(&[[lo[0] - 3.0, lo[1]], [lo[0] - 2.0, lo[1]], [lo[0] - 2.5, lo[1] + 1.0]]).expect("a triangle"),
    ]
}

/// Samples joined by straight lines, random in the plane and in space, against brute
/// force; in the plane the separation is also the closed form's, to the search's accuracy.
fn sampled_case(seed: u64, agents: usize, samples: usize, radius: f64) -> Result<(), TestCaseError> {
    let mut noise = Noise(seed | 1);
    let planar = Trajectories::Sampled(random_samples::<2>(&mut noise, agents, samples));
    let report = check(&planar, &planar_obstacles(&mut noise), radius)?;
    // Straight lines between samples: the separation is exact (the closed form of
    // each pair on each piece), not only bounded.
    if let (Some(s), Trajectories::Sampled(samples)) = (&report.separation, &planar) {
        let exact = piecewise_linear_separation(samples);
        prop_assert!(s.min <= exact + 1e-12, "bound {} above the closed form {exact}", s.min);
        // The search stops within its accuracy, 1e-9 of the larger diameter of the
        // first and last formations (`DEFAULT_RELATIVE_ACCURACY`), which reaches
        // 1.1e-8 here (coordinates within ±4).
        let n = samples.agents();
        let frame = |k: usize| -> Vec<Point<2>> { samples.positions()[k * n..(k + 1) * n].to_vec() };
        let scale =
            formshift_motion::geometry::diameter(&frame(0)).max(formshift_motion::geometry::diameter(&frame(samples.times().len() - 1)));
        let accuracy = formshift_verify::DEFAULT_RELATIVE_ACCURACY * scale + 1e-12;
        prop_assert!(
            exact - s.min <= accuracy,
            "bound {} below the closed form {exact} by more than {accuracy}",
            s.min
        );
    }
    let spatial = Trajectories::Sampled(random_samples::<3>(&mut noise, agents, samples));
    check(&spatial, &spatial_obstacles(&mut noise), radius)?;
    Ok(())
}

/// A case a random run found: the bound 1.01e-8 below the closed form, within the
/// search's accuracy (1e-9 of a diameter of 11) though beyond a fixed 1e-8.
#[test]
fn a_sampled_case_within_the_search_accuracy() {
    sampled_case(4719382099496237476, 5, 6, 0.0).expect("within the accuracy");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn planned_paths_in_the_plane_and_in_space(seed in any::<u64>(), agents in 1usize..6, knots in 2usize..5, radius in 0.0f64..0.3) {
        let mut noise = Noise(seed | 1);
        let law = TimeLaw::new(LawShape::Smooth, 3.0);
        let planar = Trajectories::Planned { path: random_path::<2>(&mut noise, agents, knots), law: law.clone() };
        check(&planar, &planar_obstacles(&mut noise), radius)?;
        let spatial = Trajectories::Planned { path: random_path::<3>(&mut noise, agents, knots), law };
        check(&spatial, &spatial_obstacles(&mut noise), radius)?;
    }

    #[test]
    fn samples_joined_by_straight_lines(seed in any::<u64>(), agents in 1usize..6, samples in 2usize..8, radius in 0.0f64..0.3) {
        sampled_case(seed, agents, samples, radius)?;
    }

    #[test]
    fn degree_7_pieces_exact_and_as_flown_in_float32(seed in any::<u64>(), agents in 1usize..6, radius in 0.0f64..0.3) {
        let mut noise = Noise(seed | 1);
        // Each agent its own joints and its own end (a shorter one holds its last point).
        let planar: Vec<PiecewisePoly<2>> = (0..agents)
            .map(|k| random_pieces(&mut noise, 1 + k % 4, 2.0 + 0.5 * k as f64))
            .collect();
        let obstacles = planar_obstacles(&mut noise);
        check(&Trajectories::Pieces { agents: planar.clone(), float32: false }, &obstacles, radius)?;
        let flown = planar.iter().map(PiecewisePoly::rounded_to_f32).collect();
        check(&Trajectories::Pieces { agents: flown, float32: true }, &obstacles, radius)?;
        let spatial: Vec<PiecewisePoly<3>> = (0..agents)
            .map(|k| random_pieces(&mut noise, 1 + (k + 1) % 3, 3.0 - 0.25 * k as f64))
            .collect();
        let flown = spatial.iter().map(PiecewisePoly::rounded_to_f32).collect();
        check(&Trajectories::Pieces { agents: flown, float32: true }, &spatial_obstacles(&mut noise), radius)?;
    }

    #[test]
    fn affine_maps_of_a_formation(seed in any::<u64>(), agents in 2usize..7, radius in 0.0f64..0.2) {
        let mut noise = Noise(seed | 1);
        let law = TimeLaw::new(LawShape::Smooth, 2.0);
        let start: Vec<Point<2>> = (0..agents).map(|_| noise.point(3.0)).collect();
        let planar = Trajectories::Affine { map: random_map::<2>(&mut noise), start, law: law.clone() };
        check(&planar, &planar_obstacles(&mut noise), radius)?;
        let start: Vec<Point<3>> = (0..agents).map(|_| noise.point(3.0)).collect();
        let spatial = Trajectories::Affine { map: random_map::<3>(&mut noise), start, law };
        check(&spatial, &spatial_obstacles(&mut noise), radius)?;
    }
}
