//! The scene against closed forms and finite differences, and the charts' SVG.

use formshift_motion::path::HermitePath;
use formshift_motion::timing::{LawShape, TimeLaw};
use formshift_motion::trajectory::Sampled;
use formshift_view::plots::{nice_step, short, svg};
use formshift_view::scene::{auto_samples, scene, Context, Linear, Motion, Samples, State, Timed, COORDINATE_BUDGET};
use proptest::prelude::*;

/// Two agents on one line, 10 m apart, meeting head-on at 1 m/s each over 4 s: their
/// distance is 10 − 2t, each speed 1, no acceleration.
fn head_on() -> Sampled<2> {
    Sampled::try_new(vec![0.0, 4.0], 2, vec![[-5.0, 0.0], [5.0, 0.0], [-1.0, 0.0], [1.0, 0.0]]).expect("samples")
}

#[test]
fn straight_lines_give_the_closed_form_figures_at_every_sample() {
    let sampled = head_on();
    let context = Context {
        radius: 0.25,
        ..Default::default()
    };
    let s = scene(&Linear(&sampled), &context, Samples::Exactly(9));
    let h = &s.header;
    assert_eq!(h.times.len(), 9, "samples");
    let separation = h.series.separation.as_ref().expect("two agents");
    for (i, &t) in h.times.iter().enumerate() {
        assert!((t - 0.5 * i as f64).abs() < 1e-15, "even times: {t}");
        assert!(
            (separation[i] - (10.0 - 2.0 * t)).abs() < 1e-12,
            "distance at {t}: {}",
            separation[i]
        );
        assert!((h.series.speed[i] - 1.0).abs() < 1e-12, "speed at {t}");
        assert_eq!(h.series.accel[i], 0.0, "no acceleration at {t}");
        assert_eq!(h.series.pair.as_ref().expect("pairs")[i], [0, 1], "the pair");
        for k in 0..2 {
            let x = s.positions[(i * 2 + k) * 2];
            let want = if k == 0 { -5.0 + t } else { 5.0 - t };
            assert_eq!(f64::from(x), want, "agent {k} at {t}: float32 of an exact value");
            assert_eq!(s.speeds[i * 2 + k], 1.0, "agent {k}'s speed at {t}");
        }
    }
    // Bounds: the agents' extent grown by the radius.
    assert_eq!(h.bounds[0], vec![-5.25, -0.25], "lower corner");
    assert_eq!(h.bounds[1], vec![5.25, 0.25], "upper corner");
}

#[test]
fn samples_of_a_parabola_give_its_acceleration_by_differences() {
    // x = t² sampled every 0.5 s: the change of slope over the mean step is 2 exactly.
    let times: Vec<f64> = (0..9).map(|i| 0.5 * i as f64).collect();
    let positions: Vec<[f64; 2]> = times.iter().map(|t| [t * t, 0.0]).collect();
    let sampled = Sampled::try_new(times, 1, positions).expect("samples");
    let mut out: Vec<State<2>> = Vec::new();
    Linear(&sampled).states(1.0, &mut out);
    assert!((out[0].acceleration[0] - 2.0).abs() < 1e-12, "{:?}", out[0]);
    // Between samples the slope is the segment's: (1.5² − 1²) / 0.5 = 2.5.
    Linear(&sampled).states(1.2, &mut out);
    assert!((out[0].velocity[0] - 2.5).abs() < 1e-12, "{:?}", out[0]);
    assert!((out[0].position[0] - (1.0 + 0.2 * 2.5)).abs() < 1e-12, "{:?}", out[0]);
}

/// A random smooth group path run by a smooth law.
fn random_path(seed: u64) -> HermitePath<2> {
    let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    let mut next = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
    };
    let knots = vec![0.0, 0.3, 0.7, 1.0];
    let agents = 3;
    // `[knot * agents + agent]`.
    let positions: Vec<[f64; 2]> = (0..4 * agents).map(|_| [next(), next()]).collect();
    let derivatives: Vec<[f64; 2]> = (0..4 * agents).map(|_| [next(), next()]).collect();
    HermitePath::try_new(knots, agents, positions, derivatives).expect("a path")
}

proptest! {
    /// The planned motion's velocity and acceleration are the time derivatives of its
    /// positions (central differences).
    #[test]
    fn planned_states_are_the_derivatives_of_the_positions(seed in 0u64..1000, t in 0.5f64..9.5) {
        let path = random_path(seed);
        let law = TimeLaw::new(LawShape::Smooth, 10.0);
        let motion = Timed { path: &path, law: &law };
        let h = 1e-4;
        let (mut a, mut b, mut c) = (Vec::new(), Vec::new(), Vec::new());
        motion.states(t - h, &mut a);
        motion.states(t, &mut b);
        motion.states(t + h, &mut c);
        for k in 0..3 {
            for d in 0..2 {
                let v = (c[k].position[d] - a[k].position[d]) / (2.0 * h);
                let acc = (c[k].position[d] - 2.0 * b[k].position[d] + a[k].position[d]) / (h * h);
                prop_assert!((v - b[k].velocity[d]).abs() < 1e-6, "velocity {v} vs {}", b[k].velocity[d]);
                prop_assert!((acc - b[k].acceleration[d]).abs() < 1e-3 * (1.0 + acc.abs()), "acceleration {acc} vs {}", b[k].acceleration[d]);
            }
        }
    }

    /// The automatic sample count keeps the positions within the budget, and never
    /// goes below the floor or above the default.
    #[test]
    fn automatic_samples_stay_within_the_budget(agents in 1usize..200_000, dimension in 2usize..4) {
        let m = auto_samples(agents, dimension);
        prop_assert!((24..=600).contains(&m), "{m}");
        prop_assert!(m == 24 || m * agents * dimension <= COORDINATE_BUDGET, "{m} × {agents} × {dimension}");
    }
}

#[test]
fn short_numbers_and_round_steps() {
    for (x, s) in [
        (0.0, "0"),
        (1.0, "1"),
        (12.3456, "12.35"),
        (-0.5, "-0.5"),
        (1234.6, "1235"),
        (2.5e-5, "2.500e-5"),
    ] {
        assert_eq!(short(x), s, "{x}");
    }
    for (span, count, step) in [
        (10.0, 10.0, 1.0),
        (10.0, 4.0, 2.0),
        (1.0, 2.0, 0.5),
        (1.0, 3.0, 0.2),
        (700.0, 8.0, 100.0),
    ] {
        assert!((nice_step(span, count) - step).abs() < 1e-12, "{span}/{count}");
    }
}

#[test]
fn the_charts_show_each_series_with_its_threshold() {
    let sampled = head_on();
    let context = Context {
        name: "head on".into(),
        radius: 0.25,
        max_speed: Some(2.0),
        ..Default::default()
    };
    let picture = svg(&scene(&Linear(&sampled), &context, Samples::Exactly(9)));
    assert_eq!(picture.matches("class=\"series\"").count(), 3, "separation, speed, acceleration");
    assert_eq!(picture.matches("class=\"threshold\"").count(), 2, "2 × radius and the speed limit");
    assert!(picture.contains("2 × radius 0.5"), "the separation threshold");
    assert!(picture.contains("head on"), "the title");
    assert!(!picture.contains("class=\"certified\""), "no report, no certified figure");
}
