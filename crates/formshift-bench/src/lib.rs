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

/// Uniform random points in the grid's square (fixed seed) going to the grid.
pub fn random_to_grid(n: usize, seed: u64) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let side = (n as f64).sqrt().ceil() as usize;
    let mut state = seed | 1;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let span = side as f64;
    let start = (0..n).map(|_| [span * next() - 0.5, span * next() - 0.5]).collect();
    let goal = (0..n).map(|k| [(k % side) as f64, (k / side) as f64]).collect();
    (start, goal)
}
