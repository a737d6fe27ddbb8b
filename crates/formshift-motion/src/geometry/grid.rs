//! Uniform grid over axis-aligned boxes for fixed-radius neighbour queries.
//!
//! Counting-sort layout (compressed rows): cell index → items, built in O(items + cells).

use super::Point;

/// Axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb<const D: usize> {
    /// Lower corner.
    pub lo: Point<D>,
    /// Upper corner.
    pub hi: Point<D>,
}

impl<const D: usize> Aabb<D> {
    /// The box of one point.
    pub fn point(p: Point<D>) -> Self {
        Aabb { lo: p, hi: p }
    }

    /// Smallest box holding all points.
    pub fn of_points(points: &[Point<D>]) -> Self {
        let mut lo = [f64::INFINITY; D];
        let mut hi = [f64::NEG_INFINITY; D];
        for p in points {
            for c in 0..D {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
        }
        Aabb { lo, hi }
    }

    /// Squared Euclidean distance between two boxes (0 if they overlap).
    pub fn distance_2(&self, other: &Aabb<D>) -> f64 {
        let mut d2 = 0.0;
        for c in 0..D {
            let gap = (self.lo[c] - other.hi[c]).max(other.lo[c] - self.hi[c]).max(0.0);
            d2 += gap * gap;
        }
        d2
    }

    /// Squared distance from the origin to the box.
    pub fn origin_distance_2(&self) -> f64 {
        let mut d2 = 0.0;
        for c in 0..D {
            let gap = self.lo[c].max(-self.hi[c]).max(0.0);
            d2 += gap * gap;
        }
        d2
    }

    /// Longest side.
    pub fn extent(&self) -> f64 {
        (0..D).map(|c| self.hi[c] - self.lo[c]).fold(0.0, f64::max)
    }
}

/// Items (boxes) bucketed in a uniform grid.
pub struct Grid<const D: usize> {
    origin: Point<D>,
    cell: f64,
    dims: [usize; D],
    starts: Vec<u32>,
    items: Vec<u32>,
    boxes: Vec<Aabb<D>>,
}

impl<const D: usize> Grid<D> {
    /// Buckets `boxes` in cells of side at least `cell` (grown if the grid would
    /// have far more cells than items).
    pub fn new(boxes: Vec<Aabb<D>>, cell: f64) -> Self {
        let all = Aabb::of_points(&boxes.iter().flat_map(|b| [b.lo, b.hi]).collect::<Vec<_>>());
        let mut cell = if cell.is_finite() && cell > 0.0 { cell } else { 1.0 };
        let max_cells = (4 * boxes.len()).max(64) as f64;
        let widest = (0..D).map(|c| all.hi[c] - all.lo[c]).fold(0.0, f64::max);
        // If the count overflows, cells at least as wide as the widest side over the
        // cell budget's D-th root bound it whatever the coordinates (overflowing
        // extents put everything in one cell).
        let floor = if widest.is_finite() {
            widest / max_cells.powf(1.0 / D as f64)
        } else {
            f64::INFINITY
        };
        if !(0..D)
            .map(|c| ((all.hi[c] - all.lo[c]) / cell).floor() + 1.0)
            .product::<f64>()
            .is_finite()
        {
            cell = cell.max(floor);
        }
        let cells_along = |c: usize, cell: f64| -> f64 {
            let k = ((all.hi[c] - all.lo[c]) / cell).floor() + 1.0;
            if k.is_finite() {
                k.max(1.0)
            } else {
                1.0
            }
        };
        loop {
            let count: f64 = (0..D).map(|c| cells_along(c, cell)).product();
            if count <= max_cells || !cell.is_finite() {
                break;
            }
            cell *= (count / max_cells).powf(1.0 / D as f64).max(1.01);
        }
        let dims: [usize; D] = std::array::from_fn(|c| cells_along(c, cell) as usize);
        let total: usize = dims.iter().product();
        let mut grid = Grid {
            origin: if boxes.is_empty() { [0.0; D] } else { all.lo },
            cell,
            dims,
            starts: vec![0; total + 1],
            items: Vec::new(),
            boxes,
        };
        // Count, prefix-sum, fill.
        let mut counts = vec![0u32; total];
        for b in &grid.boxes {
            grid.for_cells(b, |idx| counts[idx] += 1);
        }
        let mut acc = 0u32;
        for (i, c) in counts.iter().enumerate() {
            grid.starts[i] = acc;
            acc += c;
        }
        grid.starts[total] = acc;
        let mut fill = grid.starts.clone();
        grid.items = vec![0; acc as usize];
        for (id, b) in grid.boxes.iter().enumerate() {
            let (items, origin, cell, dims) = (&mut grid.items, grid.origin, grid.cell, grid.dims);
            for_cells_of(origin, cell, dims, b, |idx| {
                items[fill[idx] as usize] = id as u32;
                fill[idx] += 1;
            });
        }
        grid
    }

    fn for_cells(&self, b: &Aabb<D>, f: impl FnMut(usize)) {
        for_cells_of(self.origin, self.cell, self.dims, b, f)
    }

    /// Calls `f(j)` once for every item j ≠ `id`, j > `id` if `upper_only`, whose box
    /// is within distance `radius` of item `id`'s box. `marks` must have one entry per
    /// item and is used to avoid duplicates (pass the same buffer each time).
    pub fn neighbours(&self, id: usize, radius: f64, upper_only: bool, marks: &mut [u32], mut f: impl FnMut(usize, f64)) {
        let b = self.boxes[id];
        let expanded = Aabb {
            lo: std::array::from_fn(|c| b.lo[c] - radius),
            hi: std::array::from_fn(|c| b.hi[c] + radius),
        };
        let tag = id as u32 + 1;
        let r2 = radius * radius;
        self.for_cells(&expanded, |idx| {
            for &j in &self.items[self.starts[idx] as usize..self.starts[idx + 1] as usize] {
                let j = j as usize;
                if j == id || (upper_only && j < id) || marks[j] == tag {
                    continue;
                }
                marks[j] = tag;
                let d2 = b.distance_2(&self.boxes[j]);
                if d2 <= r2 {
                    f(j, d2);
                }
            }
        });
    }

    /// Number of items.
    pub fn len(&self) -> usize {
        self.boxes.len()
    }

    /// Whether there are no items.
    pub fn is_empty(&self) -> bool {
        self.boxes.is_empty()
    }
}

fn for_cells_of<const D: usize>(origin: Point<D>, cell: f64, dims: [usize; D], b: &Aabb<D>, mut f: impl FnMut(usize)) {
    let lo: [usize; D] = std::array::from_fn(|c| (((b.lo[c] - origin[c]) / cell).floor().max(0.0) as usize).min(dims[c] - 1));
    let hi: [usize; D] = std::array::from_fn(|c| (((b.hi[c] - origin[c]) / cell).floor().max(0.0) as usize).min(dims[c] - 1));
    let mut idx = lo;
    loop {
        let mut linear = 0;
        for c in (0..D).rev() {
            linear = linear * dims[c] + idx[c];
        }
        f(linear);
        let mut c = 0;
        loop {
            if c == D {
                return;
            }
            if idx[c] < hi[c] {
                idx[c] += 1;
                break;
            }
            idx[c] = lo[c];
            c += 1;
        }
    }
}

/// The closest pair over a sequence of point sets of the same size (the group at
/// successive knots): `(set, i, j, distance)` with i < j, `None` for fewer than two
/// points. The first set's closest pair gives a cutoff; each later set is only
/// searched for pairs closer than the best so far, by a sweep along an oblique axis
/// over an order kept by insertion sort (which costs little when the sets change
/// little from one to the next). Amortised O(n) per set. The axis is oblique so that
/// formations on a grid do not put whole rows at the same place on it.
pub fn closest_pair_over<const D: usize>(sets: usize, mut set: impl FnMut(usize) -> Vec<Point<D>>) -> Option<(usize, usize, usize, f64)> {
    if sets == 0 {
        return None;
    }
    let first = set(0);
    let n = first.len();
    let (i, j, d) = closest_pair(&first)?;
    let mut best = (0, i, j, d);
    let mut order: Vec<u32> = (0..n as u32).collect();
    let mut xs: Vec<f64> = Vec::with_capacity(n);
    for k in 1..sets {
        if !(best.3 > 0.0) {
            break;
        }
        let points = set(k);
        xs.clear();
        xs.extend(order.iter().map(|&a| sweep_key(&points[a as usize])));
        // Insertion sort while the order changes little; a full sort once it has
        // moved points more than 16 n places in all (sets unrelated to the last).
        let mut shifts = 0;
        for a in 1..n {
            let (x, id) = (xs[a], order[a]);
            let mut b = a;
            while b > 0 && xs[b - 1] > x {
                xs[b] = xs[b - 1];
                order[b] = order[b - 1];
                b -= 1;
            }
            xs[b] = x;
            order[b] = id;
            shifts += a - b;
            if shifts > 16 * n {
                xs.clear();
                xs.extend(points.iter().map(sweep_key));
                order.sort_unstable_by(|&u, &v| xs[u as usize].total_cmp(&xs[v as usize]));
                xs.clear();
                xs.extend(order.iter().map(|&a| sweep_key(&points[a as usize])));
                break;
            }
        }
        // The keys' rounding (a few ulps of the largest) is allowed for in the cutoff.
        let slack = 8.0 * f64::EPSILON * xs.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let mut best2 = best.3 * best.3;
        for a in 0..n {
            let p = points[order[a] as usize];
            for b in a + 1..n {
                let dx = (xs[b] - xs[a] - slack).max(0.0);
                if dx * dx >= best2 {
                    break;
                }
                let q = points[order[b] as usize];
                let d2: f64 = (0..D).map(|c| (p[c] - q[c]) * (p[c] - q[c])).sum();
                if d2 < best2 {
                    best2 = d2;
                    let (u, v) = (order[a] as usize, order[b] as usize);
                    best = (k, u.min(v), u.max(v), d2.sqrt());
                }
            }
        }
    }
    Some(best)
}

/// A point's place on the sweep axis of [`closest_pair_over`]: its projection on a
/// unit vector with irrational ratios of components (no lattice of small integers puts
/// two points at one place), shortened by 1e-9 so that a difference of keys never
/// exceeds the distance it stands for.
fn sweep_key<const D: usize>(p: &Point<D>) -> f64 {
    // (cos 0.5, sin 0.5) in 2-D, (1, √2, √3)/√6 in 3-D.
    const PLANE: [f64; 2] = [0.877_582_561_890_372_8, 0.479_425_538_604_203];
    const SPACE: [f64; 3] = [0.408_248_290_463_863_1, 0.577_350_269_189_625_8, std::f64::consts::FRAC_1_SQRT_2];
    let axis = |c: usize| if D == 2 { PLANE[c] } else { SPACE.get(c).copied().unwrap_or(0.0) };
    (1.0 - 1e-9) * (0..D).map(|c| axis(c) * p[c]).sum::<f64>()
}

/// Up to this many points [`closest_pair`] compares every pair.
const BRUTE_FORCE_MAX: usize = 96;

/// The closest pair of points: (i, j, distance), i < j. `None` for fewer than two points.
pub fn closest_pair<const D: usize>(points: &[Point<D>]) -> Option<(usize, usize, f64)> {
    if points.len() < 2 {
        return None;
    }
    // Few points: every pair is cheaper than building a grid.
    if points.len() <= BRUTE_FORCE_MAX {
        let mut best = (0, 1, f64::INFINITY);
        for i in 0..points.len() {
            for j in i + 1..points.len() {
                let d2: f64 = (0..D).map(|c| (points[i][c] - points[j][c]).powi(2)).sum();
                if d2 < best.2 {
                    best = (i, j, d2);
                }
            }
        }
        return Some((best.0, best.1, best.2.sqrt()));
    }
    let all = Aabb::of_points(points);
    let volume: f64 = (0..D).map(|c| (all.hi[c] - all.lo[c]).max(1e-300)).product();
    let mut cell = (volume / points.len() as f64).powf(1.0 / D as f64);
    if !(cell > 0.0) || !cell.is_finite() {
        cell = all.extent().max(1e-300);
    }
    let boxes: Vec<Aabb<D>> = points.iter().map(|&p| Aabb::point(p)).collect();
    loop {
        let grid = Grid::new(boxes.clone(), cell);
        let mut marks = vec![0u32; points.len()];
        let mut best: Option<(usize, usize, f64)> = None;
        for i in 0..points.len() {
            grid.neighbours(i, cell, true, &mut marks, |j, d2| {
                if best.is_none_or(|b| d2 < b.2) {
                    best = Some((i, j, d2));
                }
            });
        }
        if let Some((i, j, d2)) = best {
            return Some((i, j, d2.sqrt()));
        }
        cell *= 2.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute_closest(points: &[[f64; 2]]) -> f64 {
        let mut best = f64::INFINITY;
        for i in 0..points.len() {
            for j in i + 1..points.len() {
                let d = ((points[i][0] - points[j][0]).powi(2) + (points[i][1] - points[j][1]).powi(2)).sqrt();
                best = best.min(d);
            }
        }
        best
    }

    /// Lattices (whole rows and columns of points share a coordinate), with one point
    /// of a later set moved next to a neighbour, in 2-D and in 3-D: the sweep finds the
    /// brute-force pair.
    #[test]
    fn closest_pair_over_lattices_matches_brute_force() {
        let lattice = |shift: f64| -> Vec<[f64; 2]> { (0..400).map(|k| [(k % 20) as f64 + shift, (k / 20) as f64]).collect() };
        let mut sets = [lattice(0.0), lattice(0.25), lattice(0.5)];
        sets[1][210] = [sets[1][211][0] - 0.3, sets[1][211][1] + 0.1];
        let (k, i, j, d) = closest_pair_over(sets.len(), |k| sets[k].clone()).expect("points");
        let brute = sets.iter().map(|s| brute_closest(s)).fold(f64::INFINITY, f64::min);
        assert!(
            (d - brute).abs() <= 1e-12 && (k, i, j) == (1, 210, 211),
            "({k}, {i}, {j}) at {d} vs {brute}"
        );
        let cube: Vec<[f64; 3]> = (0..512).map(|k| [(k % 8) as f64, ((k / 8) % 8) as f64, (k / 64) as f64]).collect();
        let mut moved = cube.clone();
        moved[100][2] += 0.6;
        let (k, _, _, d) = closest_pair_over(2, |k| if k == 0 { cube.clone() } else { moved.clone() }).expect("points");
        assert!((d - 0.4).abs() <= 1e-12 && k == 1, "3-D: set {k} at {d}");
    }

    proptest! {
        #[test]
        fn closest_pair_matches_brute_force(points in prop::collection::vec((-100.0f64..100.0, -3.0f64..3.0), 2..200)) {
            let pts: Vec<[f64; 2]> = points.iter().map(|&(x, y)| [x, y]).collect();
            let (i, j, d) = closest_pair(&pts).expect("two points or more");
            prop_assert!(i < j, "ordered pair");
            prop_assert!((d - brute_closest(&pts)).abs() <= 1e-12, "grid {} vs brute {}", d, brute_closest(&pts));
        }

        #[test]
        fn closest_pair_over_sets_matches_brute_force(
            sets in prop::collection::vec(prop::collection::vec((-10.0f64..10.0, -10.0f64..10.0), 100), 1..6),
            drift in -3.0f64..3.0,
        ) {
            // Later sets drift, so the order in x changes from set to set.
            let sets: Vec<Vec<[f64; 2]>> = sets
                .iter()
                .enumerate()
                .map(|(k, s)| s.iter().map(|&(x, y)| [x + drift * k as f64 * (y / 10.0), y]).collect())
                .collect();
            let (k, i, j, d) = closest_pair_over(sets.len(), |k| sets[k].clone()).expect("two points or more");
            // Sets unrelated to each other (the full sort: reversing 100 points takes 4950
            // shifts): reversed every other set.
            let mixed: Vec<Vec<[f64; 2]>> = sets
                .iter()
                .enumerate()
                .map(|(k, s)| if k % 2 == 1 { s.iter().rev().copied().collect() } else { s.clone() })
                .collect();
            let (_, _, _, d_mixed) = closest_pair_over(mixed.len(), |k| mixed[k].clone()).expect("two points or more");
            let brute = sets.iter().map(|s| brute_closest(s)).fold(f64::INFINITY, f64::min);
            prop_assert!(i < j, "ordered pair");
            prop_assert!((d - brute).abs() <= 1e-12, "sweep {} vs brute {}", d, brute);
            prop_assert!((d_mixed - brute).abs() <= 1e-12, "sweep over mixed sets {} vs brute {}", d_mixed, brute);
            let pair = ((sets[k][i][0] - sets[k][j][0]).powi(2) + (sets[k][i][1] - sets[k][j][1]).powi(2)).sqrt();
            prop_assert!((pair - d).abs() <= 1e-12, "the pair reported is at {} not {}", pair, d);
        }

        #[test]
        fn box_neighbours_match_brute_force(
            boxes in prop::collection::vec((-50.0f64..50.0, -50.0f64..50.0, 0.0f64..8.0, 0.0f64..8.0), 1..120),
            radius in 0.0f64..10.0,
        ) {
            let bs: Vec<Aabb<2>> = boxes.iter().map(|&(x, y, w, h)| Aabb { lo: [x, y], hi: [x + w, y + h] }).collect();
            let grid = Grid::new(bs.clone(), 3.0);
            let mut marks = vec![0u32; bs.len()];
            for i in 0..bs.len() {
                let mut found = Vec::new();
                grid.neighbours(i, radius, true, &mut marks, |j, _| found.push(j));
                found.sort();
                let expected: Vec<usize> = (i + 1..bs.len()).filter(|&j| bs[i].distance_2(&bs[j]) <= radius * radius).collect();
                prop_assert_eq!(found, expected, "neighbours of {}", i);
            }
        }
    }

    #[test]
    fn huge_and_overflowing_extents_keep_the_grid_small_and_correct() {
        for scale in [1e160, 1e300, f64::MAX] {
            let points = [[-scale, 0.0], [scale, 0.0], [0.0, 1.0], [0.0, 2.0]];
            let grid = Grid::new(points.iter().map(|&p| Aabb::point(p)).collect(), 1.0);
            let mut marks = vec![0u32; grid.len()];
            let mut found = Vec::new();
            grid.neighbours(2, 1.5, false, &mut marks, |j, d2| found.push((j, d2)));
            assert_eq!(found, vec![(3, 1.0)], "scale {scale:e}: the one neighbour within 1.5");
        }
    }
}
