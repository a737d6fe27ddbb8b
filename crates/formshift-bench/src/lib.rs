//! Shared scenarios for the benchmarks (fixed seeds).

/// A square grid of spacing 1 going to a circle around its centre (radius 0.8 × side).
pub fn grid_to_circle(n: usize) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let side = (n as f64).sqrt().ceil() as usize;
    let start = (0..n).map(|k| [(k % side) as f64, (k / side) as f64]).collect();
    let c = (side as f64 - 1.0) / 2.0;
    let r = side as f64 * 0.8;
    let goal = (0..n)
        .map(|k| {
            let t = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            [c + r * t.cos(), c + r * t.sin()]
        })
        .collect();
    (start, goal)
}

/// A stream of uniform numbers in [0, 1) (xorshift, fixed seed).
pub fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed | 1;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` uniform random points in `[0, span]²` (xorshift, fixed seed).
pub fn random_points(n: usize, span: f64, seed: u64) -> Vec<[f64; 2]> {
    let mut next = uniform(seed);
    (0..n).map(|_| [span * next(), span * next()]).collect()
}

/// Uniform random points in the grid's square (fixed seed) going to the grid.
pub fn random_to_grid(n: usize, seed: u64) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let side = (n as f64).sqrt().ceil() as usize;
    let start = random_points(n, side as f64, seed)
        .into_iter()
        .map(|p| [p[0] - 0.5, p[1] - 0.5])
        .collect();
    let goal = (0..n).map(|k| [(k % side) as f64, (k / side) as f64]).collect();
    (start, goal)
}

/// `n` random points in `[0, span]²` at least `spacing` apart (rejection sampling with
/// a fixed seed; gives up on a point after 10 000 tries, so it may return fewer).
pub fn spaced_points(n: usize, span: f64, spacing: f64, seed: u64) -> Vec<[f64; 2]> {
    let candidates = random_points(10_000 * n.max(1), span, seed);
    let mut kept: Vec<[f64; 2]> = Vec::with_capacity(n);
    for p in candidates {
        if kept.len() == n {
            break;
        }
        if kept
            .iter()
            .all(|q| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) >= spacing * spacing)
        {
            kept.push(p);
        }
    }
    kept
}

/// A scenario file's text for these formations (any method; `compare` reads its
/// formations, radius and limits).
pub fn scenario_text<const D: usize>(start: &[[f64; D]], goal: &[[f64; D]], radius: f64, limits: Option<(f64, f64)>) -> String {
    let point = |x: &[f64; D]| format!("[{}]", x.iter().map(|c| format!("{c:?}")).collect::<Vec<_>>().join(", "));
    let list = |p: &[[f64; D]]| p.iter().map(point).collect::<Vec<_>>().join(", ");
    let timing = match limits {
        Some((v, a)) => format!("[limits]\nmax_speed = {v:?}\nmax_accel = {a:?}\n"),
        None => "duration = 10.0\n".to_string(),
    };
    format!(
        "method = \"lines\"\n{timing}[agents]\nradius = {radius:?}\nstart = [{}]\ngoal = [{}]\n",
        list(start),
        list(goal)
    )
}

/// A cube grid of n points (spacing 1, the last layer partly filled) and a goal set of n
/// points spread evenly on a sphere (a Fibonacci lattice) whose spacing is about 1.2,
/// centred 2 radii away along x.
pub fn cube_to_sphere(n: usize) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let side = (n as f64).cbrt().ceil() as usize;
    let start = (0..n)
        .map(|k| [(k % side) as f64, ((k / side) % side) as f64, (k / (side * side)) as f64])
        .collect();
    // Area per point about 1.2²: 4πR² = 1.44 n.
    let radius = (1.44 * n as f64 / (4.0 * std::f64::consts::PI)).sqrt().max(1.0);
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let c = (side as f64 - 1.0) / 2.0;
    let goal = (0..n)
        .map(|i| {
            let z = 1.0 - (i as f64 + 0.5) / n as f64 * 2.0;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * i as f64;
            [
                c + 2.0 * radius + radius * r * phi.cos(),
                c + radius * r * phi.sin(),
                c + radius * z,
            ]
        })
        .collect();
    (start, goal)
}

/// `n` random points in `[0, span]³` at least `spacing` apart (rejection sampling with a
/// fixed seed; may return fewer).
pub fn spaced_points_3d(n: usize, span: f64, spacing: f64, seed: u64) -> Vec<[f64; 3]> {
    let mut next = uniform(seed);
    let mut kept: Vec<[f64; 3]> = Vec::with_capacity(n);
    for _ in 0..10_000 * n.max(1) {
        if kept.len() == n {
            break;
        }
        let p = [span * next(), span * next(), span * next()];
        if kept
            .iter()
            .all(|q| (0..3).map(|c| (p[c] - q[c]).powi(2)).sum::<f64>() >= spacing * spacing)
        {
            kept.push(p);
        }
    }
    kept
}

/// The kernel benchmark's data: random start, goal and root points in the unit square.
pub fn sweep_bench(n: usize, seed: u64) -> formshift::homotopy::SweepBench {
    let (a, b, z) = (
        random_points(n, 1.0, seed),
        random_points(n, 1.0, seed + 1),
        random_points(n, 1.0, seed + 2),
    );
    formshift::homotopy::SweepBench::new(&a, &b, &z)
}

/// The per-root pass benchmark's data: random start and goal points in the unit
/// square, and 64 random evaluation points.
pub fn root_pass_bench(n: usize, seed: u64) -> formshift::homotopy::RootPassBench {
    let (a, b, z) = (
        random_points(n, 1.0, seed),
        random_points(n, 1.0, seed + 1),
        random_points(64, 1.0, seed + 2),
    );
    formshift::homotopy::RootPassBench::new(&a, &b, &z)
}

/// `n` random points in a 3-D cube of side `span` (fixed seed), a jittered lattice so
/// that no two are closer than a tenth of the lattice spacing.
pub fn random_block(n: usize, span: f64, seed: u64) -> Vec<[f64; 3]> {
    let side = (n as f64).cbrt().ceil() as usize;
    let h = span / side as f64;
    let jitter = random_points(n, 0.8 * h, seed);
    let lift = random_points(n, 0.8 * h, seed + 1);
    (0..n)
        .map(|k| {
            let (i, j, l) = (k % side, (k / side) % side, k / (side * side));
            [i as f64 * h + jitter[k][0], j as f64 * h + jitter[k][1], l as f64 * h + lift[k][0]]
        })
        .collect()
}

/// A fixed 3-D goal map with det > 0 (a turn, a stretch and a shear) for benchmarks.
pub fn block_goal() -> formshift::continuum::GoalSpec<3> {
    formshift::continuum::GoalSpec::Transform {
        matrix: [[0.2, -1.6, 0.1], [1.4, 0.3, 0.2], [0.1, 0.0, 0.6]],
        translation: [50.0, -20.0, 10.0],
    }
}

/// A smooth synthetic group path: `n` agents on random cubic Hermite curves with
/// `knots` shared knots (fixed seed), for the time-optimal law's benchmark.
pub fn random_hermite_path(n: usize, knots: usize, seed: u64) -> formshift::path::HermitePath<2> {
    let points = random_points(n * knots, 50.0, seed);
    let tangents = random_points(n * knots, 40.0, seed + 1);
    formshift::path::HermitePath::try_new(
        (0..knots).map(|i| i as f64 / (knots - 1) as f64).collect(),
        n,
        points,
        tangents.iter().map(|t| [t[0] - 20.0, t[1] - 20.0]).collect(),
    )
    .expect("a valid path: finite points, knots from 0 to 1")
}

/// A scenario of 9 agents (a 3 × 3 grid at the origin to a circle at (60, 0)) through
/// `polygons` regular polygons of `vertices` vertices each, scattered over
/// [10, 50] × [−20, 20] (fixed seed), for `method` ("homotopy" with γ's family,
/// "lines", or "continuum" with the grid flattened to 8 × 2 at the goal), in TOML.
pub fn obstacle_field_scenario(method: &str, polygons: usize, vertices: usize, seed: u64) -> String {
    let mut next = uniform(seed);
    let point = |p: [f64; 2]| format!("[{}, {}]", p[0], p[1]);
    let start: Vec<String> = (0..9)
        .map(|k| point([2.0 * (k % 3) as f64 - 2.0, 2.0 * (k / 3) as f64 - 2.0]))
        .collect();
    let goal: Vec<String> = (0..9)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 9.0;
            point([60.0 + 3.0 * a.cos(), 3.0 * a.sin()])
        })
        .collect();
    let mut text = format!(
        "method = \"{method}\"\nduration = 40.0\n[agents]\nradius = 0.2\nstart = [{}]\n",
        start.join(", ")
    );
    if method == "continuum" {
        // The continuum method reaches affine images only: the grid flattened to 8 × 2 there.
        text += "[continuum.transform]\nmatrix = [[2.0, 0.0], [0.0, 0.5]]\ntranslation = [60.0, 0.0]\n";
    } else {
        text += &format!("goal = [{}]\n", goal.join(", "));
    }
    if method == "homotopy" {
        text += "[homotopy]\npath = \"gamma\"\n";
    }
    for _ in 0..polygons {
        let (cx, cy, size, turn) = (10.0 + 40.0 * next(), -20.0 + 40.0 * next(), 0.5 + next(), next());
        let ring: Vec<String> = (0..vertices)
            .map(|i| {
                let a = std::f64::consts::TAU * (i as f64 + turn) / vertices as f64;
                point([cx + size * a.cos(), cy + size * a.sin()])
            })
            .collect();
        text += &format!("[[obstacles]]\npolygon = [{}]\n", ring.join(", "));
    }
    text
}
