//! The continuum planner against closed forms, brute force and the independent verifier.

use formshift::continuum::{
    agent_position, matrix, plan, quadratic_window, ContinuumOptions, ContinuumPlan, GoalSpec, MapChoice, Mat, QuadraticFamily,
};
use formshift::geometry::closest_pair;
use formshift::path::Point;
use formshift::scenario::{AnyScenario, ContinuumProblem, Format};
use formshift::timing::{LawShape, TimeLaw};
use formshift::verify::{verify, Report, Trajectories, VerifyOptions};
use proptest::prelude::*;

fn rng(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed | 1;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn formation<const D: usize>(seed: u64, n: usize, scale: f64) -> Vec<Point<D>> {
    let mut next = rng(seed);
    (0..n).map(|_| std::array::from_fn(|_| scale * (2.0 * next() - 1.0))).collect()
}

/// A random matrix with det > 0 and singular values in a sane range.
fn goal_matrix<const D: usize>(seed: u64) -> Mat<D> {
    let mut next = rng(seed.wrapping_mul(7919).wrapping_add(3));
    loop {
        let mut m: Mat<D> = std::array::from_fn(|_| std::array::from_fn(|_| 3.0 * (2.0 * next() - 1.0)));
        if matrix::det(&m) < 0.0 {
            for row in m.iter_mut() {
                row[0] = -row[0];
            }
        }
        let sv = matrix::singular_values(&m);
        if sv[D - 1] > 0.05 && sv[0] < 20.0 {
            return m;
        }
    }
}

fn verified<const D: usize>(planned: &ContinuumPlan<D>, start: &[Point<D>], goal: Option<Vec<Point<D>>>) -> Report {
    verify(
        &Trajectories::Affine {
            map: planned.map.clone(),
            start: start.to_vec(),
            law: planned.law.clone(),
        },
        &VerifyOptions {
            goal,
            ..Default::default()
        },
    )
}

fn image<const D: usize>(q: &Mat<D>, b: &Point<D>, x: &[Point<D>]) -> Vec<Point<D>> {
    x.iter()
        .map(|p| {
            let y = matrix::apply(q, p);
            std::array::from_fn(|i| y[i] + b[i])
        })
        .collect()
}

/// Dense brute force: the smallest pairwise distance over many sampled times.
fn sampled_min<const D: usize>(planned: &ContinuumPlan<D>, start: &[Point<D>], samples: usize) -> f64 {
    let mut out = vec![[0.0; D]; start.len()];
    (0..=samples)
        .map(|k| {
            planned.map.positions_into(k as f64 / samples as f64, start, &mut out);
            closest_pair(&out).map_or(f64::INFINITY, |c| c.2)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The planner's exact figures and the verifier's bracket must agree, and both must
/// respect the σ_min bound.
fn check_certificates<const D: usize>(planned: &ContinuumPlan<D>, start: &[Point<D>], report: &Report) -> Result<(), TestCaseError> {
    let c = &planned.certificates;
    let exact = c.min_distance.expect("two agents or more").value;
    let sep = report.separation.as_ref().expect("two agents or more");
    let bound = c.start_min_distance.expect("pairs") * c.sigma_min.value;
    // The verifier's measured minimum never falls below the σ_min bound; its certified
    // lower bound is within its accuracy (1e-9 of the formation's scale) of that.
    prop_assert!(
        sep.attained >= bound * (1.0 - 1e-12),
        "verifier {} below the σ_min bound {bound}",
        sep.attained
    );
    let b = formshift::geometry::Aabb::of_points(start);
    let diameter = (0..D).map(|i| (b.hi[i] - b.lo[i]).powi(2)).sum::<f64>().sqrt();
    let accuracy = 1e-8 * diameter * planned.map.q_bounds()[0];
    prop_assert!(
        sep.min >= bound - accuracy,
        "verifier's lower bound {} far below the σ_min bound {bound}",
        sep.min
    );
    prop_assert!(exact >= bound * (1.0 - 1e-9), "exact {exact} below the σ_min bound {bound}");
    // The verifier locates the minimum to its accuracy, absolute (1e-9 of the scale):
    // for a close pair in a large formation that is more than 1e-6 of the distance
    // (a 6-agent case of scale 4 came within 7.5e-10 of a 4.5e-4 minimum).
    prop_assert!(
        (sep.attained - exact).abs() <= (1e-6 * exact).max(accuracy),
        "verifier attained {} vs exact {exact}",
        sep.attained
    );
    prop_assert!(
        sep.min <= exact * (1.0 + 1e-9),
        "verifier lower bound {} above exact {exact}",
        sep.min
    );
    let brute = sampled_min(planned, start, 400);
    prop_assert!(brute >= exact * (1.0 - 1e-12), "a sample {brute} beats the exact minimum {exact}");
    prop_assert!(c.det_min.value > 0.0, "det stays positive");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    /// Random formations and random goals with det > 0, polar path, 2-D.
    #[test]
    fn random_affine_goals_2d(seed in any::<u64>(), n in 3usize..40, log_scale in -2.0f64..3.0) {
        let scale = 10f64.powf(log_scale);
        let start: Vec<Point<2>> = formation(seed, n, scale);
        prop_assume!(closest_pair(&start).is_some_and(|c| c.2 > 1e-6 * scale));
        let q = goal_matrix::<2>(seed);
        let b = [scale * 3.0, -scale];
        let goal = image(&q, &b, &start);
        let law = TimeLaw::new(LawShape::Smooth, 7.0);
        let planned = plan(&start, &GoalSpec::Positions(goal.clone()), law, &ContinuumOptions::default()).expect("affine goal");
        let report = verified(&planned, &start, Some(goal));
        prop_assert!(report.passed(), "{report:?}");
        check_certificates(&planned, &start, &report)?;
    }

    /// The same in 3-D.
    #[test]
    fn random_affine_goals_3d(seed in any::<u64>(), n in 2usize..40) {
        let start: Vec<Point<3>> = formation(seed, n, 5.0);
        prop_assume!(closest_pair(&start).is_some_and(|c| c.2 > 1e-6));
        let q = goal_matrix::<3>(seed);
        let b = [1.0, 2.0, -3.0];
        let law = TimeLaw::new(LawShape::Linear, 3.0);
        let planned = plan(&start, &GoalSpec::Transform { matrix: q, translation: b }, law, &ContinuumOptions::default()).expect("det > 0");
        let report = verified(&planned, &start, Some(image(&q, &b, &start)));
        prop_assert!(report.passed(), "{report:?}");
        check_certificates(&planned, &start, &report)?;
    }

    /// The quadratic family inside its exact window is certified; just outside it is refused.
    #[test]
    fn random_quadratic_family_inside_its_window(seed in any::<u64>(), n in 3usize..20, gamma in 0.1f64..3.0, family in 1u8..=2) {
        let start: Vec<Point<2>> = formation(seed, n, 4.0);
        prop_assume!(closest_pair(&start).is_some_and(|c| c.2 > 1e-3));
        let q = goal_matrix::<2>(seed);
        let c = gamma / (4.0 * 2f64.sqrt());
        let window = quadratic_window(&q, c);
        let Some(&(lo, Some(hi))) = window.first() else { return Ok(()) };
        prop_assume!(lo == 0.0);
        let family = if family == 1 { QuadraticFamily::One } else { QuadraticFamily::Two };
        let options = ContinuumOptions { map: MapChoice::Quadratic { family, accel_bound: gamma }, ..Default::default() };
        let goal = GoalSpec::Transform { matrix: q, translation: [2.0, 1.0] };
        let inside = plan(&start, &goal, TimeLaw::new(LawShape::Linear, 0.9 * hi), &options).expect("inside the window");
        let report = verified(&inside, &start, Some(image(&q, &[2.0, 1.0], &start)));
        prop_assert!(report.passed(), "{report:?}");
        check_certificates(&inside, &start, &report)?;
        let beyond = plan(&start, &goal, TimeLaw::new(LawShape::Linear, hi * (1.0 + 1e-6)), &options);
        if window.len() == 1 {
            prop_assert!(beyond.is_err(), "just beyond T* = {hi} is refused");
        }
    }
}

fn load(name: &str) -> AnyScenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name);
    let text = std::fs::read_to_string(&path).expect("example exists");
    AnyScenario::parse(&text, Format::of_path(name), name).expect("example parses")
}

#[test]
fn the_3d_example_is_certified_and_every_agent_computes_its_own_path() {
    let AnyScenario::Continuum(s) = load("continuum-block-3d.toml") else {
        panic!("a continuum scenario")
    };
    let ContinuumProblem::Spatial(setup) = &s.problem else {
        panic!("3-D")
    };
    let options = ContinuumOptions {
        map: setup.map,
        radius: s.radius,
        ..Default::default()
    };
    let planned = plan(&setup.start, &setup.goal, s.time_law.clone(), &options).expect("plans");
    let goal = setup.goal_positions().expect("goal");
    let report = verified(&planned, &setup.start, Some(goal.clone()));
    assert!(report.passed(), "{report:?}");
    assert_eq!(planned.certificates.hull_vertices, 8, "a cube's hull has 8 vertices");
    // Agent side: the map and its own start only.
    for (k, x) in setup.start.iter().enumerate() {
        let end = agent_position(&planned.map, &planned.law, x, s.time_law.duration());
        let err = (0..3).map(|i| (end[i] - goal[k][i]).powi(2)).sum::<f64>().sqrt();
        assert!(err < 1e-12, "agent {k} ends on its goal ({err:e})");
    }
    // Speed maxima at hull vertices are the maxima over every agent (convexity).
    let v_all = setup
        .start
        .iter()
        .flat_map(|x| {
            (0..=200).map(|i| {
                let t = s.time_law.duration() * i as f64 / 200.0;
                let v = formshift::continuum::agent_velocity(&planned.map, &planned.law, x, t);
                (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
            })
        })
        .fold(0.0, f64::max);
    assert!(
        v_all <= report.speed.bound,
        "sampled speed {v_all} within the certified bound {}",
        report.speed.bound
    );
    assert!(
        v_all >= 0.999 * report.speed.attained,
        "and the hull's maximum is the group's: {v_all} vs {}",
        report.speed.attained
    );
}

#[test]
fn the_texts_example_reports_the_exact_window_and_refuses_beyond_it() {
    let AnyScenario::Continuum(s) = load("continuum-square-to-rectangle.toml") else {
        panic!("a continuum scenario")
    };
    let ContinuumProblem::Planar(setup) = &s.problem else {
        panic!("2-D")
    };
    let options = ContinuumOptions {
        map: setup.map,
        ..Default::default()
    };
    let planned = plan(&setup.start, &setup.goal, s.time_law, &options).expect("T = 3 is inside the window");
    let q = planned.quadratic.as_ref().expect("quadratic report");
    let t_star = q.largest_duration.expect("bounded");
    assert!((t_star - 3.3578).abs() < 1e-3, "γ = 1: T* = {t_star} (the text says 5)");
    assert!(
        q.max_accel > q.accel_bound,
        "the text's acceleration claim fails at the square's corners: {}",
        q.max_accel
    );
    let report = verified(&planned, &setup.start, setup.goal_positions());
    assert!(report.passed(), "{report:?}");
    // Constant acceleration: the verifier's certified maximum is the closed form.
    assert!(
        (report.acceleration.attained - q.max_accel).abs() < 1e-9 * q.max_accel,
        "{:?}",
        report.acceleration
    );
    let AnyScenario::Continuum(long) = load("continuum-quadratic-too-long.toml") else {
        panic!("continuum")
    };
    assert!(
        plan(&setup.start, &setup.goal, long.time_law, &options).is_err(),
        "T = 4 (the text's T < 5) is refused"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]
    /// Random continuum plans under random limits: the certified maxima respect the
    /// limits and the duration is within the reported gap of the grid optimum.
    #[test]
    fn random_limits_hold_for_continuum_plans(seed in any::<u64>(), n in 3usize..30, v in 0.2f64..5.0, a in 0.05f64..3.0) {
        use formshift::continuum::AffineFormation;
        use formshift::timing::optimal::{plan_law, Limits};
        let start: Vec<Point<2>> = formation(seed, n, 5.0);
        prop_assume!(closest_pair(&start).is_some_and(|c| c.2 > 1e-3));
        let q = goal_matrix::<2>(seed);
        let goal = GoalSpec::Transform { matrix: q, translation: [20.0, -5.0] };
        let first = plan(&start, &goal, TimeLaw::new(LawShape::Smooth, 1.0), &ContinuumOptions::default()).expect("plans");
        let formation = AffineFormation { map: &first.map, start: &start };
        let limits = Limits { max_speed: v, max_accel: a };
        let measure = |law: &TimeLaw| {
            let (s, acc) = formshift::verify::affine_motion_bounds(&first.map, &start, law);
            (s.bound, acc.bound)
        };
        let (law, report) = plan_law(&formation, &limits, None, 400, measure).expect("a law");
        let (speed, accel) = formshift::verify::affine_motion_bounds(&first.map, &start, &law);
        prop_assert!(speed.bound <= v * (1.0 + 1e-6), "speed {} > {v}", speed.bound);
        prop_assert!(accel.bound <= a * (1.0 + 1e-6), "accel {} > {a}", accel.bound);
        prop_assert!(report.minimum_duration >= report.grid_duration * (1.0 - 1e-12), "not below the grid optimum");
        prop_assert!(report.minimum_duration <= report.grid_duration * report.slowdown * (1.0 + 1e-9), "within the stated gap");
        prop_assert!(report.slowdown < 1.5, "the grid resolves the path: slow-down {}", report.slowdown);
    }
}
