//! End-to-end tests of the homotopy planner against the text's examples and oracles.

use formshift::homotopy::{agent_path, plan, Frame, GammaChoice, GroupTranslation, HomotopyError, HomotopyOptions};
use formshift::scenario::{Format, HomotopyScenario};
use formshift::timing::{LawShape, TimeLaw};
use formshift::verify::{verify, Trajectories, VerifyOptions};
use num_complex::Complex64 as C64;
use proptest::prelude::*;

fn examples_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn load(name: &str) -> HomotopyScenario {
    let path = examples_dir().join(name);
    let text = std::fs::read_to_string(&path).expect("example exists");
    HomotopyScenario::parse(&text, Format::of_path(name), name).expect("example is valid")
}

/// The verifier's report on a planned path run by the smooth law, against the goal set.
fn certify(path: &formshift::path::HermitePath<2>, goal: &[[f64; 2]], duration: f64) -> formshift::verify::Report {
    let law = TimeLaw::new(LawShape::Smooth, duration);
    verify(
        &Trajectories::Planned { path: path.clone(), law },
        &VerifyOptions {
            goal: Some(goal.to_vec()),
            ..Default::default()
        },
    )
}

fn options(s: &HomotopyScenario) -> HomotopyOptions {
    HomotopyOptions {
        gamma: s.homotopy.gamma,
        frame: s.homotopy.frame,
        candidates: s.homotopy.candidates,
        ..Default::default()
    }
}

#[test]
fn the_texts_examples_are_collision_free_and_reach_the_goal() {
    for name in [
        "square-to-line.toml",
        "square-to-triangle.toml",
        "arbitrary-to-circle.toml",
        "eight-agents-bounding-disc.toml",
        "square-to-line-power.json",
        "grid-to-circle-100.toml",
    ] {
        let s = load(name);
        let planned = plan(&s.start, &s.goal, &options(&s)).unwrap_or_else(|e| panic!("{name}: {e}"));
        let report = verify(
            &Trajectories::Planned {
                path: planned.path.clone(),
                law: s.time_law,
            },
            &VerifyOptions {
                radius: s.radius,
                goal: Some(s.goal.clone()),
                ..Default::default()
            },
        );
        assert!(report.passed(), "{name}: {report:?}");
        let sep = report.separation.expect("several agents");
        assert!(sep.min > 0.0, "{name}: positive certified separation");
        assert_eq!(
            report.goal.expect("goal checked").max_error,
            0.0,
            "{name}: ends exactly on the goal set"
        );
        // The planner's own figure is the verifier's.
        assert!(
            (planned.chosen.separation.expect("chosen is certified") - sep.min).abs() <= 1e-9 * sep.min.max(1.0),
            "{name}: separation agrees"
        );
    }
}

/// Discriminant of a polynomial (coefficients, highest first) by the Sylvester
/// determinant of p and p' (complex Gaussian elimination): an oracle independent of
/// the planner's Wronskian construction.
fn discriminant(coeffs: &[C64]) -> C64 {
    let n = coeffs.len() - 1;
    let deriv: Vec<C64> = coeffs[..n].iter().enumerate().map(|(i, &c)| c * (n - i) as f64).collect();
    let size = 2 * n - 1;
    let mut m = vec![vec![C64::new(0.0, 0.0); size]; size];
    for r in 0..n - 1 {
        for (i, &c) in coeffs.iter().enumerate() {
            m[r][r + i] = c;
        }
    }
    for r in 0..n {
        for (i, &c) in deriv.iter().enumerate() {
            m[n - 1 + r][r + i] = c;
        }
    }
    let mut det = C64::new(1.0, 0.0);
    for col in 0..size {
        let pivot = (col..size)
            .max_by(|&a, &b| m[a][col].norm().total_cmp(&m[b][col].norm()))
            .expect("rows");
        if m[pivot][col].norm() == 0.0 {
            return C64::new(0.0, 0.0);
        }
        if pivot != col {
            m.swap(pivot, col);
            det = -det;
        }
        det *= m[col][col];
        let pivot_row = m[col].clone();
        for row in m.iter_mut().skip(col + 1) {
            let f = row[col] / pivot_row[col];
            for (x, &p) in row.iter_mut().zip(&pivot_row).skip(col) {
                *x -= f * p;
            }
        }
    }
    det
}

fn expand(roots: &[C64]) -> Vec<C64> {
    let mut c = vec![C64::new(1.0, 0.0)];
    for &r in roots {
        let mut next = vec![C64::new(0.0, 0.0); c.len() + 1];
        for (i, &x) in c.iter().enumerate() {
            next[i] += x;
            next[i + 1] -= x * r;
        }
        c = next;
    }
    c
}

/// Roots of a polynomial (coefficients highest first) by Durand–Kerner.
fn poly_roots(coeffs: &[C64]) -> Vec<C64> {
    let n = coeffs.len() - 1;
    let lead = coeffs[0];
    let eval = |z: C64| coeffs.iter().fold(C64::new(0.0, 0.0), |acc, &c| acc * z + c) / lead;
    let mut z: Vec<C64> = (0..n).map(|k| C64::new(0.4, 0.9).powu(k as u32 + 1)).collect();
    for _ in 0..2000 {
        let old = z.clone();
        for i in 0..n {
            let denom: C64 = (0..n).filter(|&j| j != i).map(|j| old[i] - old[j]).product();
            z[i] = old[i] - eval(old[i]) / denom;
        }
    }
    z
}

#[test]
fn straight_check_matches_an_independent_discriminant_in_s() {
    // Sec. III.B.3.a: the square to line example.
    let s = load("square-to-line.toml");
    let a: Vec<C64> = s.start.iter().map(|p| C64::new(p[0], p[1])).collect();
    let b: Vec<C64> = s.goal.iter().map(|p| C64::new(p[0], p[1])).collect();
    let (pa, pb) = (expand(&a), expand(&b));
    // D(s) = Disc((1 - s) P_a + s P_b) is a polynomial in s of degree ≤ 2n - 2:
    // sample it on a circle and interpolate (discrete Fourier transform).
    let degree = 2 * a.len() - 2;
    let count = degree + 1;
    let radius = 2.0;
    let values: Vec<C64> = (0..count)
        .map(|k| {
            let sk = C64::from_polar(radius, 2.0 * std::f64::consts::PI * k as f64 / count as f64);
            let h: Vec<C64> = pa.iter().zip(&pb).map(|(x, y)| x * (1.0 - sk) + y * sk).collect();
            discriminant(&h)
        })
        .collect();
    let mut coeffs: Vec<C64> = (0..count)
        .map(|p| {
            let sum: C64 = (0..count)
                .map(|k| values[k] * C64::from_polar(1.0, -2.0 * std::f64::consts::PI * (k * p) as f64 / count as f64))
                .sum();
            sum / count as f64 / radius.powi(p as i32)
        })
        .collect();
    let scale = coeffs.iter().map(|c| c.norm()).fold(0.0, f64::max);
    while coeffs.last().is_some_and(|c| c.norm() < 1e-10 * scale) {
        coeffs.pop();
    }
    coeffs.reverse();
    let oracle = poly_roots(&coeffs);

    let planned = plan(
        &s.start,
        &s.goal,
        &HomotopyOptions {
            gamma: GammaChoice::Straight,
            ..Default::default()
        },
    )
    .expect("the straight path is fine");
    let ours: Vec<C64> = planned
        .straight_crossings
        .expect("exact check ran")
        .iter()
        .map(|c| C64::new(c.s[0], c.s[1]))
        .collect();
    assert_eq!(
        ours.len(),
        oracle.len(),
        "same number of crossing parameters: ours {ours:?}, oracle {oracle:?}"
    );
    for o in &oracle {
        assert!(
            ours.iter().any(|x| (x - o).norm() < 1e-6 * (1.0 + o.norm())),
            "oracle root {o} among ours {ours:?}"
        );
    }
    // The text's conclusion: no crossing parameter is real in [0, 1].
    assert!(
        oracle.iter().all(|o| o.im.abs() > 1e-6 || o.re < 0.0 || o.re > 1.0),
        "oracle agrees: no crossing"
    );
}

#[test]
fn two_agents_onto_the_other_axis_need_a_complex_gamma() {
    let start = [[-1.0, 0.0], [1.0, 0.0]];
    let goal = [[0.0, -1.0], [0.0, 1.0]];
    let straight = plan(
        &start,
        &goal,
        &HomotopyOptions {
            gamma: GammaChoice::Straight,
            ..Default::default()
        },
    );
    match straight {
        Err(HomotopyError::Crosses { crossings, .. }) => {
            assert_eq!(crossings.len(), 1, "one crossing");
            assert!(
                (crossings[0].s[0] - 0.5).abs() < 1e-12 && crossings[0].s[1].abs() < 1e-12,
                "at s = 1/2"
            );
            assert!(
                crossings[0].at[0].abs() < 1e-12 && crossings[0].at[1].abs() < 1e-12,
                "at the origin"
            );
        }
        other => panic!("straight must be refused, got {other:?}"),
    }
    let auto = plan(&start, &goal, &HomotopyOptions::default()).expect("auto solves it");
    assert!(auto.chosen.separation.is_some_and(|s| s > 0.5), "well separated: {:?}", auto.chosen);
}

/// Every agent recomputes its own path from the shared plan: bit for bit when the
/// roots were tracked one at a time (the agent reruns the same steps), and to 1e-9 of
/// the scale when they were tracked together (the agent converges its root at each
/// shared knot by its own Newton iterations).
#[test]
fn every_agent_computes_its_own_path_from_the_shared_plan() {
    use formshift::homotopy::Tracking;
    for per_root in [true, false] {
        for name in ["square-to-line.toml", "arbitrary-to-circle.toml", "grid-to-circle-100.toml"] {
            let s = load(name);
            let mut o = options(&s);
            o.track.per_root_from = if per_root { 0 } else { usize::MAX };
            let planned = plan(&s.start, &s.goal, &o).expect("plans");
            let expected = if per_root { Tracking::PerRoot } else { Tracking::Joint };
            assert_eq!(planned.shared.tracking, expected, "{name}: tracked as asked");
            let n = s.start.len();
            let scale = planned.shared.normalisation.scale;
            for k in 0..n {
                let mine = agent_path(&planned.shared, k).expect("agent converges");
                assert_eq!(mine.goal, planned.goal_of[k], "{name}: agent {k} reaches the same goal");
                assert_eq!(mine.knots, planned.path.knots(), "{name}: same knots");
                for (i, p) in mine.positions.iter().enumerate() {
                    let q = planned.path.positions()[i * n + k];
                    let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
                    if per_root {
                        assert_eq!(*p, q, "{name}: agent {k} knot {i} differs from the plan");
                        assert_eq!(
                            mine.derivatives[i],
                            planned.path.derivatives()[i * n + k],
                            "{name}: agent {k} knot {i} derivative"
                        );
                    } else {
                        assert!(d <= 1e-9 * scale, "{name}: agent {k} knot {i} off by {d}");
                    }
                }
            }
        }
    }
}

#[test]
fn a_single_agent_goes_to_its_goal() {
    let (start, goal) = ([[0.0, 0.0]], [[3.0, 4.0]]);
    for gamma in [GammaChoice::Straight, GammaChoice::Auto] {
        let planned = plan(
            &start,
            &goal,
            &HomotopyOptions {
                gamma,
                ..Default::default()
            },
        )
        .expect("one agent always plans");
        let report = certify(&planned.path, &goal, 2.0);
        assert!(report.passed() && report.separation.is_none(), "{report:?}");
        // With γ = 1 the root (a + λ b)/(1 + λ) runs straight from a to b. (The σ
        // reparameterisation wiggles back and forth along it by < 1e-4 of the length
        // near the end: a known defect, see the README.)
        if gamma == GammaChoice::Straight {
            for i in 0..planned.path.knots().len() {
                let p = planned.path.positions()[i];
                assert!((0.8 * p[0] - 0.6 * p[1]).abs() < 1e-9, "on the line at knot {i}: {p:?}");
            }
            // In the centroid frame a lone agent's deformation is nil: its whole
            // path is the translation.
            let length = planned.path.arc_length(0);
            assert!((length - 5.0).abs() < 1e-12, "straight line of length 5: {length}");
        }
        let mine = agent_path(&planned.shared, 0).expect("agent side");
        assert_eq!(mine.positions.last().copied(), Some([3.0, 4.0]), "ends on the goal");
    }
}

#[test]
fn a_start_point_on_a_goal_point_stays_put() {
    let start = [[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]];
    let goal = [[0.0, 0.0], [-4.0, 1.0], [2.0, -3.0]];
    for per_root_from in [0, usize::MAX] {
        // In the fixed frame; the centroid frame carries every agent with the centroid.
        let mut fixed = HomotopyOptions {
            frame: Frame::Fixed,
            ..Default::default()
        };
        fixed.track.per_root_from = per_root_from;
        let planned = plan(&start, &goal, &fixed).expect("plans");
        let report = certify(&planned.path, &goal, 5.0);
        assert!(report.passed(), "{report:?}");
        let n = start.len();
        for i in 0..planned.path.knots().len() {
            assert_eq!(planned.path.positions()[i * n], [0.0, 0.0], "agent 0 never moves");
        }
        for k in 0..n {
            let mine = agent_path(&planned.shared, k).expect("agent side");
            assert_eq!(mine.goal, planned.goal_of[k], "agent {k}'s goal");
        }
        // Nobody moves: every start is a goal point.
        let still = plan(&start, &start, &fixed).expect("a group already in place plans");
        assert!(
            still.path.positions().iter().zip(start.iter().cycle()).all(|(p, q)| p == q),
            "nobody moves"
        );
        assert!(
            still.shared.mu_knots.iter().all(|m| m.is_finite()),
            "finite knots: {:?}",
            still.shared.mu_knots
        );
    }
}

fn formation(seed: u64, n: usize, scale: f64, offset: (f64, f64)) -> Vec<[f64; 2]> {
    let mut state = seed | 1;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| [offset.0 + scale * (2.0 * next() - 1.0), offset.1 + scale * (2.0 * next() - 1.0)])
        .collect()
}

/// 100 random agents going to a grid: every candidate's closest approach is the
/// start's closest pair, at the start, so their certificates differ only by the
/// verifier's error. That is a tie: `auto` certifies one candidate, not six, and no
/// eligible candidate beats the choice by more than the verifier's accuracy.
#[test]
fn candidates_tied_by_the_start_are_certified_once() {
    for per_root_from in [0, usize::MAX] {
        let mut options = HomotopyOptions::default();
        options.track.per_root_from = per_root_from;
        candidates_tied_by_the_start_are_certified_once_with(&options);
    }
}

fn candidates_tied_by_the_start_are_certified_once_with(options: &HomotopyOptions) {
    let start = formation(7, 100, 5.0, (4.5, 4.5));
    let goal: Vec<[f64; 2]> = (0..100).map(|k| [(k % 10) as f64, (k / 10) as f64]).collect();
    let auto = plan(&start, &goal, options).expect("auto plans");
    let certified = auto.candidates.iter().filter(|c| c.separation.is_some()).count();
    // The straight path is certified for the summary; the choice needs one more at most.
    assert!(certified <= 2, "{certified} of {} candidates certified", auto.candidates.len());
    let chosen = auto.chosen.separation.expect("the winner is certified");
    let start_pair = (0..100)
        .flat_map(|i| (i + 1..100).map(move |j| (i, j)))
        .map(|(i, j)| (start[i][0] - start[j][0]).hypot(start[i][1] - start[j][1]))
        .fold(f64::INFINITY, f64::min);
    let tie = formation_accuracy(&start, &goal);
    assert!(
        chosen <= start_pair && chosen >= start_pair - tie,
        "limited by the start's pair {start_pair}: {chosen}"
    );
    let shortest = auto.candidates.iter().map(|c| c.length).fold(f64::INFINITY, f64::min);
    for c in auto.candidates.iter().filter(|c| c.length <= 1.25 * shortest) {
        let fixed = HomotopyOptions {
            gamma: GammaChoice::Fixed(C64::new(c.gamma[0], c.gamma[1])),
            ..options.clone()
        };
        let s = plan(&start, &goal, &fixed)
            .expect("an eligible candidate plans")
            .chosen
            .separation
            .expect("certified");
        assert!(
            s <= chosen + tie,
            "candidate {} beats the choice by more than a tie: {s} > {chosen}",
            c.angle
        );
    }
}

/// The verifier's accuracy for paths between these formations.
fn formation_accuracy(start: &[[f64; 2]], goal: &[[f64; 2]]) -> f64 {
    formshift::verify::separation_accuracy(start, goal)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    /// Random formations: a certified plan ending on the goal set, or an explicit
    /// failure; never a silent collision.
    #[test]
    fn random_formations_plan_or_fail_explicitly(
        seed in any::<u64>(),
        n in 2usize..64,
        log_scale in -3.0f64..4.0,
        ox in -1e3f64..1e3,
        oy in -1e3f64..1e3,
        per_root in any::<bool>(),
    ) {
        let scale = 10f64.powf(log_scale);
        let start = formation(seed, n, scale, (ox, oy));
        let goal = formation(seed.wrapping_mul(31).wrapping_add(7), n, scale * 1.3, (ox + scale, oy - scale));
        let mut options = HomotopyOptions { candidates: 6, ..Default::default() };
        // Half the cases track every root on its own (by default only groups of 128 or more).
        options.track.per_root_from = if per_root { 0 } else { usize::MAX };
        match plan(&start, &goal, &options) {
            Ok(planned) => {
                let law = TimeLaw::new(LawShape::Smooth, 1.0);
                let report = verify(&Trajectories::Planned { path: planned.path.clone(), law }, &VerifyOptions { goal: Some(goal.clone()), ..Default::default() });
                prop_assert!(report.passed(), "a returned plan must verify: {:?}", report);
                let g = report.goal.expect("goal checked");
                let diameter = scale * 4.0;
                prop_assert!(g.max_error <= 1e-9 * diameter, "on the goal set: {}", g.max_error);
                // The reported length is the path's in σ, without the translation (per
                // root too: the candidates' own figures, from the roots' cubic pieces,
                // are replaced for the chosen one).
                let mut deformation = planned.path.clone();
                if let Some(t) = planned.shared.translation {
                    let back = GroupTranslation { from: t.from.map(|x| -x), to: t.to.map(|x| -x) };
                    deformation = back.apply(deformation);
                }
                let length = deformation.total_arc_length();
                prop_assert!(
                    (planned.chosen.length - length).abs() <= 1e-9 * length,
                    "reported length {} against the path's {}", planned.chosen.length, length
                );
            }
            Err(e) => {
                // An explicit failure must say why.
                prop_assert!(!e.to_string().is_empty(), "failure explains itself");
            }
        }
    }
}

/// `auto` certifies only the candidates whose knot separation could still win; the
/// choice must equal the one made by certifying every candidate.
#[test]
fn auto_chooses_what_certifying_every_candidate_would() {
    let mut skipped = 0;
    for seed in [3u64, 11, 29] {
        let start = formation(seed, 12, 5.0, (0.0, 0.0));
        let goal = formation(seed * 7 + 1, 12, 6.0, (3.0, -2.0));
        let auto = plan(&start, &goal, &HomotopyOptions::default()).expect("auto plans");
        skipped += auto.candidates.iter().filter(|c| c.separation.is_none()).count();
        let mut exhaustive = Vec::new();
        for c in &auto.candidates {
            let fixed = HomotopyOptions {
                gamma: GammaChoice::Fixed(C64::new(c.gamma[0], c.gamma[1])),
                ..Default::default()
            };
            match plan(&start, &goal, &fixed) {
                Ok(p) => {
                    let separation = p.chosen.separation.expect("a single candidate is certified");
                    assert!(
                        separation <= c.knot_separation * (1.0 + 1e-12),
                        "knot separation {} bounds the certified {separation}",
                        c.knot_separation
                    );
                    if let Some(s) = c.separation {
                        assert!((s - separation).abs() <= 1e-12 * separation, "same certificate");
                    }
                    exhaustive.push((p.chosen.length, separation));
                }
                Err(_) => assert!(c.failure.is_some(), "a failed fixed γ failed in auto too"),
            }
        }
        let shortest = exhaustive.iter().map(|e| e.0).fold(f64::INFINITY, f64::min);
        let best = exhaustive
            .iter()
            .filter(|e| e.0 <= 1.25 * shortest)
            .map(|e| e.1)
            .fold(0.0, f64::max);
        // Separations within the verifier's accuracy are ties, and a tie goes to the
        // candidate certified first (seed 11: two candidates 9e-9 apart, at scale 10).
        let chosen = auto.chosen.separation.expect("the winner is certified");
        let tie = formation_accuracy(&start, &goal);
        assert!(
            chosen <= best && chosen >= best - tie,
            "seed {seed}: auto picks the best certified separation {best} (to {tie:.1e}), not {chosen}"
        );
    }
    assert!(skipped > 0, "the cases exercise skipping");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]
    /// Random homotopy plans under random limits: the verifier's certified maxima
    /// respect the limits, and the duration is within the reported gap of the grid optimum.
    #[test]
    fn random_limits_hold_for_homotopy_plans(seed in any::<u64>(), n in 2usize..12, v in 0.2f64..5.0, a in 0.05f64..3.0) {
        use formshift::timing::optimal::{plan_law, Limits};
        use formshift::verify::motion_bounds;
        let start = formation(seed, n, 5.0, (0.0, 0.0));
        let goal = formation(seed.wrapping_mul(31).wrapping_add(7), n, 6.0, (4.0, -3.0));
        let Ok(planned) = plan(&start, &goal, &HomotopyOptions { candidates: 4, ..Default::default() }) else { return Ok(()) };
        let limits = Limits { max_speed: v, max_accel: a };
        let measure = |law: &TimeLaw| {
            let (s, acc) = motion_bounds(&planned.path, law);
            (s.bound, acc.bound)
        };
        let (law, report) = plan_law(&planned.path, &limits, None, 400, measure).expect("a law");
        let (speed, accel) = motion_bounds(&planned.path, &law);
        prop_assert!(speed.bound <= v * (1.0 + 1e-6), "speed {} > {v}", speed.bound);
        prop_assert!(accel.bound <= a * (1.0 + 1e-6), "accel {} > {a}", accel.bound);
        prop_assert!(report.minimum_duration <= report.grid_duration * report.slowdown * (1.0 + 1e-9), "within the stated gap");
        // Meeting a longer duration slows the law down; a shorter one is refused.
        let (slow, _) = plan_law(&planned.path, &limits, Some(2.0 * report.minimum_duration), 400, measure).expect("feasible");
        prop_assert!((slow.duration() - 2.0 * report.minimum_duration).abs() < 1e-9 * slow.duration(), "duration met");
        prop_assert!(plan_law(&planned.path, &limits, Some(0.5 * report.minimum_duration), 400, measure).is_err(), "too short");
    }
}
