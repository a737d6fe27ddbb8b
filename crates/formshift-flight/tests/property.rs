//! Random plans (2-D and 3-D, among obstacles, under limits) made flyable: every export
//! that comes out is certified as flown, and its certified figures are never beyond a
//! dense-sampling oracle of the flown curves evaluated as the drone evaluates them
//! (float32 Horner for the Crazyflie, its compressed segments rebuilt in float32 as the
//! firmware does, double precision for Skybrush), nor its deviation
//! beyond the tolerance at the plan's own times.

use formshift_flight::{fly, lift, FlightError, FlightOptions, Target};
use formshift_motion::geometry::Obstacle;
use formshift_motion::path::{GroupPath, HermitePath, Point};
use formshift_motion::timing::{LawShape, TimeLaw};
use formshift_plan::PlanMotion;
use formshift_verify::{verify, VerifyOptions};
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
}

/// Agents on a grid, each wandering by a smooth random path of a few knots, at rest in
/// s-velocity at the ends only through the law.
fn random_plan<const D: usize>(noise: &mut Noise, agents: usize, knots: usize) -> HermitePath<D> {
    let spacing = 3.0;
    let knot_list: Vec<f64> = (0..knots).map(|i| i as f64 / (knots - 1) as f64).collect();
    let mut positions = Vec::new();
    let mut derivatives = Vec::new();
    for _ in 0..knots {
        for a in 0..agents {
            let home: Point<D> = std::array::from_fn(|c| if c == 0 { spacing * a as f64 } else { 0.0 });
            positions.push(std::array::from_fn(|c| home[c] + 0.8 * noise.next()));
            derivatives.push(std::array::from_fn(|_| 1.5 * noise.next()));
        }
    }
    HermitePath::try_new(knot_list, agents, positions, derivatives).expect("a valid path")
}

/// The oracle: the flown curves evaluated in float32 at `steps` times, and their exact
/// speed at the same times.
struct Oracle {
    separation: f64,
    clearance: f64,
    speed: f64,
}

fn oracle(agents: &[formshift_motion::poly::PiecewisePoly<3>], obstacles: &[Obstacle], radius: f64, steps: usize, float32: bool) -> Oracle {
    let end = agents.iter().map(|a| a.duration()).fold(0.0, f64::max);
    let mut out = Oracle {
        separation: f64::INFINITY,
        clearance: f64::INFINITY,
        speed: 0.0,
    };
    for k in 0..=steps {
        let t = end * k as f64 / steps as f64;
        let frame: Vec<Point<3>> = agents
            .iter()
            .map(|a| if float32 { a.position_f32(t) } else { a.evaluate(t)[0] })
            .collect();
        for i in 0..frame.len() {
            for j in i + 1..frame.len() {
                let d = (0..3).map(|c| (frame[i][c] - frame[j][c]).powi(2)).sum::<f64>().sqrt();
                out.separation = out.separation.min(d);
            }
            for o in obstacles {
                out.clearance = out.clearance.min(o.signed_distance(&frame[i]) - radius);
            }
            let v = agents[i].evaluate(t)[1];
            out.speed = out.speed.max(v.iter().map(|x| x * x).sum::<f64>().sqrt());
        }
    }
    out
}

fn check_flight<const D: usize>(
    noise: &mut Noise,
    (agents, knots): (usize, usize),
    target: Target,
    limits: bool,
    obstacles: bool,
) -> Result<(), TestCaseError> {
    let path = random_plan::<D>(noise, agents, knots);
    let law = TimeLaw::new(LawShape::Smooth, 6.0);
    let motion = PlanMotion::Path {
        path: path.clone(),
        law: law.clone(),
    };
    let world: Vec<Obstacle> = if obstacles {
        vec![Obstacle::circle([1.5, 5.0 + noise.next()], 0.5).expect("a disc")]
    } else {
        Vec::new()
    };
    let check = VerifyOptions {
        radius: 0.1,
        goal: None,
        goal_tolerance: None,
        obstacles: world.clone(),
        clearance: 0.0,
    };
    let plan_report = verify(&motion.clone().into_trajectories(), &check);
    let options = FlightOptions {
        target,
        altitude: 1.5,
        tolerance: Some(0.02),
        pieces: None,
        // Limits a little above the plan's own peaks: the flown curve may need a stretch.
        limits: limits.then_some((Some(plan_report.speed.bound * 1.001), Some(plan_report.acceleration.bound * 1.001))),
    };
    let flight = match fly(&motion, &check, &plan_report, &options) {
        Ok(f) => f,
        // A wandering random path may need more than 31 pieces for 2 cm: said, not flown.
        Err(FlightError::Tolerance { deviation, tolerance, .. }) => {
            prop_assert!(deviation > tolerance);
            return Ok(());
        }
        Err(e) => return Err(TestCaseError::fail(format!("{e}"))),
    };
    prop_assert!(flight.deviation <= 0.02, "deviation {}", flight.deviation);
    prop_assert!(flight.pieces <= target.max_pieces());
    if target != Target::Skybrush {
        prop_assert!(flight.bytes_per_drone() <= 4096);
    }
    let r = &flight.report;
    let o = oracle(&flight.agents, &world, check.radius, 4000, target.float32());
    if let Some(s) = &r.separation {
        prop_assert!(
            s.min <= o.separation + 1e-12,
            "certified {} above the oracle {}",
            s.min,
            o.separation
        );
    }
    if let Some(c) = &r.clearance {
        prop_assert!(
            c.min <= o.clearance + 1e-12,
            "certified clearance {} above the oracle {}",
            c.min,
            o.clearance
        );
    }
    prop_assert!(
        r.speed.bound >= o.speed * (1.0 - 1e-12),
        "speed bound {} below the oracle {}",
        r.speed.bound,
        o.speed
    );
    if let (true, Some(l)) = (limits, &r.limits) {
        prop_assert!(
            l.speed_ok && l.accel_ok,
            "stretched within the limits: {l:?}, stretch {}",
            flight.stretch
        );
    }
    // The deviation at the plan's own times (unstretched): the flown curve within the
    // tolerance and float32 storage of the plan.
    if flight.stretch == 1.0 {
        for k in 0..=200 {
            let t = law.duration() * k as f64 / 200.0;
            for a in 0..agents {
                let planned = lift(&path.position(a, law.s(t)), 1.5);
                let flown = if target.float32() {
                    flight.agents[a].position_f32(t)
                } else {
                    flight.agents[a].evaluate(t)[0]
                };
                let d = (0..3).map(|c| (planned[c] - flown[c]).powi(2)).sum::<f64>().sqrt();
                prop_assert!(d <= 0.02 + 1e-4, "agent {a} at t = {t}: {d}");
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn random_plans_fly_certified_in_the_plane(seed in any::<u64>(), agents in 2usize..5, knots in 2usize..9, which in 0u8..3, limits in any::<bool>(), obstacles in any::<bool>()) {
        let mut noise = Noise(seed | 1);
        let target = [Target::Crazyflie, Target::CrazyflieCompressed, Target::Skybrush][usize::from(which)];
        check_flight::<2>(&mut noise, (agents, knots), target, limits, obstacles)?;
    }

    #[test]
    fn random_plans_fly_certified_in_space(seed in any::<u64>(), agents in 2usize..5, knots in 2usize..5, which in 0u8..3, limits in any::<bool>()) {
        let mut noise = Noise(seed | 1);
        let target = [Target::Crazyflie, Target::CrazyflieCompressed, Target::Skybrush][usize::from(which)];
        check_flight::<3>(&mut noise, (agents, knots), target, limits, false)?;
    }
}
