//! Random obstacle fields (seeded): every plan that comes back passes the independent
//! verifier with positive clearance, and the same seed gives the same plan.

use formshift::geometry::Obstacle;
use formshift::pipeline::{run, Outcome};
use formshift::scenario::{AnyScenario, Format};

/// A xorshift stream in [0, 1).
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `count` obstacles (regular polygons and discs) scattered over [10, 50] × [−20, 20],
/// between a 3 × 3 grid at the origin and a circle of 9 at (60, 0), in TOML.
pub fn field(seed: u64, count: usize, vertices: usize) -> String {
    let mut rng = Stream(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let mut text = String::new();
    for k in 0..count {
        let (cx, cy) = (10.0 + 40.0 * rng.next(), -20.0 + 40.0 * rng.next());
        let size = 1.0 + 2.0 * rng.next();
        if k % 3 == 2 {
            text += &format!("[[obstacles]]\ncircle = {{ center = [{cx}, {cy}], radius = {size} }}\n");
        } else {
            let turn = rng.next();
            let ring: Vec<String> = (0..vertices)
                .map(|i| {
                    let a = std::f64::consts::TAU * (i as f64 + turn) / vertices as f64;
                    format!("[{}, {}]", cx + size * a.cos(), cy + size * a.sin())
                })
                .collect();
            text += &format!("[[obstacles]]\npolygon = [{}]\n", ring.join(", "));
        }
    }
    text
}

fn scenario(method: &str, seed: u64) -> String {
    let start: Vec<String> = (0..9)
        .map(|k| format!("[{}, {}]", 2.0 * (k % 3) as f64 - 2.0, 2.0 * (k / 3) as f64 - 2.0))
        .collect();
    let goal: Vec<String> = (0..9)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 9.0;
            format!("[{}, {}]", 60.0 + 3.0 * a.cos(), 3.0 * a.sin())
        })
        .collect();
    format!(
        "method = \"{method}\"\nduration = 40.0\n[agents]\nradius = 0.2\nstart = [{}]\ngoal = [{}]\n[planning]\nclearance = 0.1\n{}",
        start.join(", "),
        goal.join(", "),
        field(seed, 8, 6)
    )
}

#[test]
fn random_fields_give_verified_reproducible_plans() {
    let mut planned = [0usize; 2];
    for seed in 0..6u64 {
        for (m, method) in ["homotopy", "lines"].iter().enumerate() {
            let text = scenario(method, seed);
            let parsed = match AnyScenario::parse(&text, Format::Toml, "field.toml") {
                Ok(s) => s,
                // An obstacle fell on a start or goal agent: bad input, as it should be.
                Err(e) => {
                    assert!(e.key.starts_with("agents."), "seed {seed}: {e}");
                    continue;
                }
            };
            let Ok(outcome) = run(&parsed, &|_| {}) else { continue };
            let report = outcome.report();
            let clearance = report.clearance.as_ref().expect("obstacles given");
            assert!(outcome.passed() && clearance.min > 0.1, "seed {seed} {method}: {report:?}");
            planned[m] += 1;
            let again = run(&parsed, &|_| {}).expect("the same scenario plans again");
            assert_eq!(again.plan_json(), outcome.plan_json(), "seed {seed} {method}: the same plan");
            if let Outcome::HomotopyPlanar(h) = &outcome {
                let disc = h.planned.disc.as_ref().expect("a bounding disc");
                assert!(disc.route.is_some(), "seed {seed}: obstacles give a route report");
            }
        }
    }
    // Open fields: most seeds plan.
    assert!(planned[0] >= 4 && planned[1] >= 4, "plans per method: {planned:?}");
}

#[test]
fn obstacles_are_valid_once_they_exist() {
    let square = Obstacle::polygon(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]).expect("a square");
    assert_eq!(square.dimension(), 2, "a polygon is planar");
    assert!(square.signed_distance(&[0.5, 0.5]) < 0.0, "inside is negative");
}
