//! The optimal assignment of start points to goal points, least Σ ‖start − goal‖²
//! (CAPT's), exact, for show-sized groups.
//!
//! A dense solver needs the n² costs (800 MB at n = 10⁴) and O(n³) time. Here each start
//! first gets its nearest goals as candidates (a counting-sort uniform grid); shortest
//! augmenting paths (Dijkstra on reduced costs, as in Jonker–Volgenant) solve the sparse
//! problem and keep dual potentials u_i + v_j ≤ c_ij on every candidate edge, with
//! equality on the matched ones. Then every one of the n² pairs is checked against the
//! duals: none below means the duals are feasible for the whole problem, so by LP
//! duality the assignment is optimal for it, not only for the candidates. A pair below
//! joins its start's candidates, that start is freed and matched again, and the check
//! runs again.

use crate::path::Point;
use rayon::prelude::*;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Candidate goals per start before any repair.
pub const CANDIDATES: usize = 12;

/// Up to this many agents the dense solver is used directly.
const DENSE_MAX: usize = 64;

fn squared<const D: usize>(a: &Point<D>, b: &Point<D>) -> f64 {
    (0..D).map(|c| (a[c] - b[c]).powi(2)).sum()
}

/// A uniform grid over points, sorted into cells by counting sort.
struct Cells<const D: usize> {
    origin: Point<D>,
    cell: f64,
    dims: [usize; D],
    /// `starts[c]..starts[c + 1]` indexes `items` for cell c.
    starts: Vec<usize>,
    items: Vec<usize>,
}

impl<const D: usize> Cells<D> {
    /// About two points per cell.
    fn new(points: &[Point<D>]) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; D], [f64::NEG_INFINITY; D]);
        for p in points {
            for c in 0..D {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
        }
        // About two points per cell over the axes the points spread along (a flat
        // formation in space has one fewer), and never more cells than 4n + 16.
        let extent = (0..D).map(|c| hi[c] - lo[c]).fold(0.0, f64::max).max(1e-300);
        let spread: Vec<f64> = (0..D).map(|c| hi[c] - lo[c]).filter(|&e| e > 1e-9 * extent).collect();
        let volume: f64 = spread.iter().product::<f64>().max(1e-300);
        let mut cell = (2.0 * volume / points.len().max(1) as f64)
            .powf(1.0 / spread.len().max(1) as f64)
            .clamp(extent * 1e-6, extent)
            .max(1e-300);
        let dims_for = |cell: f64| -> [usize; D] { std::array::from_fn(|c| (((hi[c] - lo[c]) / cell).floor() as usize + 1).min(1 << 20)) };
        let mut dims = dims_for(cell);
        while dims.iter().product::<usize>() > 4 * points.len() + 16 {
            cell *= 1.5;
            dims = dims_for(cell);
        }
        let mut grid = Cells {
            origin: lo,
            cell,
            dims,
            starts: Vec::new(),
            items: Vec::new(),
        };
        let total: usize = dims.iter().product();
        let mut counts = vec![0usize; total + 1];
        let keys: Vec<usize> = points.iter().map(|p| grid.key(&grid.coords(p))).collect();
        for &k in &keys {
            counts[k + 1] += 1;
        }
        for k in 0..total {
            counts[k + 1] += counts[k];
        }
        let mut fill = counts.clone();
        let mut items = vec![0; points.len()];
        for (i, &k) in keys.iter().enumerate() {
            items[fill[k]] = i;
            fill[k] += 1;
        }
        grid.starts = counts;
        grid.items = items;
        grid
    }

    fn coords(&self, p: &Point<D>) -> [usize; D] {
        std::array::from_fn(|c| (((p[c] - self.origin[c]) / self.cell).floor().max(0.0) as usize).min(self.dims[c] - 1))
    }

    fn key(&self, coords: &[usize; D]) -> usize {
        let mut k = 0;
        for c in (0..D).rev() {
            k = k * self.dims[c] + coords[c];
        }
        k
    }

    /// About the `k` points nearest to `q`: the cells ring by ring about q's (clamped
    /// to the grid) until `k` are found, one ring more, and the `k` nearest of those.
    /// Candidates need not be the exact nearest: the dual check makes the result exact.
    fn nearest(&self, points: &[Point<D>], q: &Point<D>, k: usize) -> Vec<usize> {
        let centre = self.coords(q);
        let mut found: Vec<(f64, usize)> = Vec::new();
        let largest = self.dims.iter().copied().max().unwrap_or(1);
        let mut last_ring = largest;
        let mut ring = 0;
        while ring <= last_ring.min(largest) {
            self.shell(centre, ring, |key| {
                for &i in &self.items[self.starts[key]..self.starts[key + 1]] {
                    found.push((squared(q, &points[i]), i));
                }
            });
            if found.len() >= k && last_ring == largest {
                last_ring = ring + 1;
            }
            ring += 1;
        }
        found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        found.truncate(k);
        found.into_iter().map(|(_, i)| i).collect()
    }

    /// Every cell at Chebyshev distance `ring` from `centre`'s, by key.
    fn shell(&self, centre: [usize; D], ring: usize, mut f: impl FnMut(usize)) {
        let lo: [isize; D] = std::array::from_fn(|c| centre[c] as isize - ring as isize);
        let side = 2 * ring + 1;
        for m in 0..side.pow(D as u32) {
            let mut rest = m;
            let mut at = [0isize; D];
            let mut on_shell = ring == 0;
            for c in 0..D {
                let o = (rest % side) as isize;
                rest /= side;
                at[c] = lo[c] + o;
                on_shell |= o == 0 || o == side as isize - 1;
            }
            if on_shell && (0..D).all(|c| at[c] >= 0 && at[c] < self.dims[c] as isize) {
                f(self.key(&std::array::from_fn(|c| at[c] as usize)));
            }
        }
    }
}

/// A column reached at a distance, for the heap (least first).
#[derive(PartialEq)]
struct Reached(f64, usize);

impl Eq for Reached {}

impl PartialOrd for Reached {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Reached {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

/// The sparse problem's state: candidate edges, the matching, the column duals and
/// Dijkstra's scratch (reset only where touched).
struct Solver<'a, const D: usize> {
    start: &'a [Point<D>],
    goal: &'a [Point<D>],
    edges: Vec<Vec<usize>>,
    col_of: Vec<usize>,
    row_of: Vec<usize>,
    v: Vec<f64>,
    dist: Vec<f64>,
    pred: Vec<usize>,
    done: Vec<bool>,
    touched: Vec<usize>,
}

const NONE: usize = usize::MAX;

impl<const D: usize> Solver<'_, D> {
    fn cost(&self, i: usize, j: usize) -> f64 {
        squared(&self.start[i], &self.goal[j])
    }

    /// Matches the free row `f` by a shortest augmenting path; false if no free column
    /// is reachable through the candidate edges.
    fn augment(&mut self, f: usize) -> bool {
        let mut heap = BinaryHeap::new();
        for t in self.touched.drain(..) {
            self.dist[t] = f64::INFINITY;
            self.done[t] = false;
        }
        for &j in &self.edges[f] {
            let d = self.cost(f, j) - self.v[j];
            if d < self.dist[j] {
                if self.dist[j].is_infinite() {
                    self.touched.push(j);
                }
                self.dist[j] = d;
                self.pred[j] = f;
                heap.push(Reached(d, j));
            }
        }
        let mut end = NONE;
        let mut scanned = Vec::new();
        while let Some(Reached(d, j)) = heap.pop() {
            if self.done[j] || d > self.dist[j] {
                continue;
            }
            self.done[j] = true;
            scanned.push(j);
            let i = self.row_of[j];
            if i == NONE {
                end = j;
                break;
            }
            // Row i's dual: its matched edge's reduced cost is 0.
            let base = d - (self.cost(i, j) - self.v[j]);
            for k in 0..self.edges[i].len() {
                let jj = self.edges[i][k];
                if self.done[jj] {
                    continue;
                }
                let nd = base + self.cost(i, jj) - self.v[jj];
                if nd < self.dist[jj] {
                    if self.dist[jj].is_infinite() {
                        self.touched.push(jj);
                    }
                    self.dist[jj] = nd;
                    self.pred[jj] = i;
                    heap.push(Reached(nd, jj));
                }
            }
        }
        if end == NONE {
            return false;
        }
        let total = self.dist[end];
        for &j in &scanned {
            self.v[j] += self.dist[j] - total;
        }
        let mut j = end;
        loop {
            let i = self.pred[j];
            let previous = self.col_of[i];
            self.col_of[i] = j;
            self.row_of[j] = i;
            if i == f {
                break;
            }
            j = previous;
        }
        true
    }

    /// Matches row `f`, adding edges to the nearest free columns when none is
    /// reachable.
    fn match_row(&mut self, f: usize) {
        while !self.augment(f) {
            let mut free: Vec<usize> = (0..self.goal.len()).filter(|&j| self.row_of[j] == NONE).collect();
            free.sort_by(|&a, &b| self.cost(f, a).total_cmp(&self.cost(f, b)));
            let added: Vec<usize> = free.into_iter().filter(|j| !self.edges[f].contains(j)).take(CANDIDATES).collect();
            let before = self.edges[f].len();
            self.edges[f].extend(added);
            assert!(self.edges[f].len() > before, "a free column is always left to add");
        }
    }

    /// Every pair whose reduced cost is below zero (beyond rounding), most negative
    /// first per row: (row, columns).
    fn violations(&self) -> Vec<(usize, Vec<usize>)> {
        let scale = self.start.iter().chain(self.goal).flatten().fold(1.0f64, |m, x| m.max(x.abs()));
        let tolerance = 1e-12 * scale * scale;
        (0..self.start.len())
            .into_par_iter()
            .filter_map(|i| {
                let j0 = self.col_of[i];
                let u = self.cost(i, j0) - self.v[j0];
                let mut below: Vec<(f64, usize)> = (0..self.goal.len())
                    .filter_map(|j| {
                        let r = self.cost(i, j) - self.v[j] - u;
                        (r < -tolerance).then_some((r, j))
                    })
                    .collect();
                if below.is_empty() {
                    return None;
                }
                below.sort_by(|a, b| a.0.total_cmp(&b.0));
                Some((i, below.into_iter().take(CANDIDATES).map(|(_, j)| j).collect()))
            })
            .collect()
    }
}

/// How the optimum was found, for reports and benchmarks.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct AssignmentStats {
    /// Candidate edges at the end.
    pub edges: usize,
    /// Checks of every pair against the duals (the last found none below).
    pub checks: usize,
    /// Starts freed and matched again after a check.
    pub repaired: usize,
}

/// `goal_of[i]`: the goal point of start i in an assignment of least Σ ‖start − goal‖²,
/// exact (see the module's description), with how it was found. Both sets must have
/// the same size.
pub fn optimal<const D: usize>(start: &[Point<D>], goal: &[Point<D>]) -> (Vec<usize>, AssignmentStats) {
    let n = start.len();
    assert_eq!(n, goal.len(), "one goal point per start");
    if n <= DENSE_MAX {
        let cost: Vec<f64> = start.iter().flat_map(|a| goal.iter().map(move |b| squared(a, b))).collect();
        let (rows, cols) = lsap::solve(n, n, &cost, false).expect("finite costs");
        let mut goal_of = vec![0; n];
        for (r, c) in rows.into_iter().zip(cols) {
            goal_of[r] = c;
        }
        let stats = AssignmentStats {
            edges: n * n,
            checks: 0,
            repaired: 0,
        };
        return (goal_of, stats);
    }
    // Translating the goals changes every perfect matching's cost by the same amount
    // (Σ (s_i − g_σ(i)) · t = (Σ s − Σ g) · t): the optimum is found with the goals'
    // centroid on the starts', where each start's nearest goals are good candidates.
    let centroid = |p: &[Point<D>]| -> Point<D> { std::array::from_fn(|c| p.iter().map(|x| x[c]).sum::<f64>() / n as f64) };
    let (cs, cg) = (centroid(start), centroid(goal));
    let moved: Vec<Point<D>> = goal.iter().map(|g| std::array::from_fn(|c| g[c] - cg[c] + cs[c])).collect();
    let goal = moved.as_slice();
    let cells = Cells::new(goal);
    let k = CANDIDATES.min(n);
    let edges: Vec<Vec<usize>> = start.par_iter().map(|p| cells.nearest(goal, p, k)).collect();
    let mut solver = Solver {
        start,
        goal,
        edges,
        col_of: vec![NONE; n],
        row_of: vec![NONE; n],
        v: vec![0.0; n],
        dist: vec![f64::INFINITY; n],
        pred: vec![NONE; n],
        done: vec![false; n],
        touched: Vec::new(),
    };
    let mut stats = AssignmentStats::default();
    for f in 0..n {
        solver.match_row(f);
    }
    loop {
        stats.checks += 1;
        let below = solver.violations();
        if below.is_empty() {
            break;
        }
        for (i, columns) in &below {
            let new: Vec<usize> = columns.iter().copied().filter(|j| !solver.edges[*i].contains(j)).collect();
            solver.edges[*i].extend(new);
            // Freed, the row's dual is no longer bound by its new edges.
            let j = solver.col_of[*i];
            solver.row_of[j] = NONE;
            solver.col_of[*i] = NONE;
        }
        stats.repaired += below.len();
        for (i, _) in &below {
            solver.match_row(*i);
        }
    }
    stats.edges = solver.edges.iter().map(Vec::len).sum();
    (solver.col_of, stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The dense optimum's cost (lsap, scipy's algorithm).
    fn dense_cost<const D: usize>(start: &[Point<D>], goal: &[Point<D>]) -> f64 {
        let n = start.len();
        let cost: Vec<f64> = start.iter().flat_map(|a| goal.iter().map(move |b| squared(a, b))).collect();
        let (rows, cols) = lsap::solve(n, n, &cost, false).expect("finite costs");
        rows.iter().zip(&cols).map(|(&r, &c)| cost[r * n + c]).sum()
    }

    fn cost_of<const D: usize>(start: &[Point<D>], goal: &[Point<D>], goal_of: &[usize]) -> f64 {
        let mut taken = vec![false; goal.len()];
        for &g in goal_of {
            assert!(!std::mem::replace(&mut taken[g], true), "goal {g} given twice");
        }
        start.iter().zip(goal_of).map(|(s, &g)| squared(s, &goal[g])).sum()
    }

    struct Noise(u64);
    impl Noise {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn points<const D: usize>(&mut self, n: usize, span: f64, shift: f64) -> Vec<Point<D>> {
            (0..n)
                .map(|_| std::array::from_fn(|c| span * self.next() + if c == 0 { shift } else { 0.0 }))
                .collect()
        }
    }

    /// Grid → circle, a translated copy (every matching costs the same up to a
    /// constant: ties everywhere) and clustered goals, in the plane and in space.
    #[test]
    fn structured_cases_match_the_dense_optimum() {
        let n = 300;
        let side = (n as f64).sqrt().ceil() as usize;
        let grid: Vec<Point<2>> = (0..n).map(|k| [(k % side) as f64, (k / side) as f64]).collect();
        let circle: Vec<Point<2>> = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                [30.0 + 10.0 * a.cos(), 10.0 * a.sin()]
            })
            .collect();
        let shifted: Vec<Point<2>> = grid.iter().map(|p| [p[0] + 100.0, p[1] - 3.0]).collect();
        let mut noise = Noise(99);
        let clustered: Vec<Point<2>> = (0..n).map(|k| [5.0 * (k % 3) as f64 + noise.next(), noise.next()]).collect();
        for goal in [&circle, &shifted, &clustered] {
            let (goal_of, stats) = optimal(&grid, goal);
            let (ours, dense) = (cost_of(&grid, goal, &goal_of), dense_cost(&grid, goal));
            assert!(
                (ours - dense).abs() <= 1e-9 * dense.max(1.0),
                "{ours} against the dense {dense} ({stats:?})"
            );
        }
        let cube: Vec<Point<3>> = (0..n).map(|k| [(k % 7) as f64, ((k / 7) % 7) as f64, (k / 49) as f64]).collect();
        let sphere: Vec<Point<3>> = (0..n)
            .map(|i| {
                let z = 1.0 - (i as f64 + 0.5) / n as f64 * 2.0;
                let (r, phi) = ((1.0 - z * z).sqrt(), 2.399963 * i as f64);
                [40.0 + 6.0 * r * phi.cos(), 6.0 * r * phi.sin(), 6.0 * z]
            })
            .collect();
        let (goal_of, _) = optimal(&cube, &sphere);
        let (ours, dense) = (cost_of(&cube, &sphere, &goal_of), dense_cost(&cube, &sphere));
        assert!((ours - dense).abs() <= 1e-9 * dense, "{ours} against the dense {dense}");
    }

    /// A flat formation in space (every z the same) and points on one line: the grid
    /// stays small and the optimum is the dense one.
    #[test]
    fn flat_and_collinear_sets_match_the_dense_optimum() {
        let mut noise = Noise(5);
        let flat: Vec<Point<3>> = (0..200).map(|_| [10.0 * noise.next(), 10.0 * noise.next(), 1.5]).collect();
        let lifted: Vec<Point<3>> = (0..200).map(|_| [10.0 * noise.next(), 10.0 * noise.next(), 4.0]).collect();
        let (goal_of, _) = optimal(&flat, &lifted);
        let (ours, dense) = (cost_of(&flat, &lifted, &goal_of), dense_cost(&flat, &lifted));
        assert!((ours - dense).abs() <= 1e-9 * dense, "{ours} against the dense {dense}");
        let line: Vec<Point<2>> = (0..150).map(|k| [k as f64, 0.0]).collect();
        let other: Vec<Point<2>> = (0..150).map(|k| [0.5 * k as f64, 0.0]).collect();
        let (goal_of, _) = optimal(&line, &other);
        let (ours, dense) = (cost_of(&line, &other, &goal_of), dense_cost(&line, &other));
        assert!((ours - dense).abs() <= 1e-9 * dense, "{ours} against the dense {dense}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        /// Random sets (the goals possibly far off), against the dense optimum: the
        /// same cost, and the same assignment (random costs have one optimum).
        #[test]
        fn random_sets_match_the_dense_optimum(seed in 1u64.., n in 65usize..260, shift in 0.0f64..50.0, three in any::<bool>()) {
            let mut noise = Noise(seed | 1);
            if three {
                let (start, goal) = (noise.points::<3>(n, 10.0, 0.0), noise.points::<3>(n, 6.0, shift));
                let (goal_of, _) = optimal(&start, &goal);
                let (ours, dense) = (cost_of(&start, &goal, &goal_of), dense_cost(&start, &goal));
                prop_assert!((ours - dense).abs() <= 1e-9 * dense.max(1.0), "{} against {}", ours, dense);
            } else {
                let (start, goal) = (noise.points::<2>(n, 10.0, 0.0), noise.points::<2>(n, 6.0, shift));
                let (goal_of, _) = optimal(&start, &goal);
                let (ours, dense) = (cost_of(&start, &goal, &goal_of), dense_cost(&start, &goal));
                prop_assert!((ours - dense).abs() <= 1e-9 * dense.max(1.0), "{} against {}", ours, dense);
            }
        }
    }
}
