//! Straight lines with an optimal assignment: the plan a user would pick instead of
//! either method of the text (CAPT: Turpin, Michael and Kumar, IJRR 2014).
//!
//! Goals are assigned by minimum Σ‖start − goal‖² (or in the order given, `labelled`),
//! and every agent moves on its straight line to its goal, all on one shared time law:
//! x_j(s) = a_j + s (b_σ(j) − a_j). With the minimum-sum-of-squares assignment no two
//! agents of radius R meet if the start points and the goal points are each more than
//! 2√2·R apart (the CAPT condition); the planner also computes the exact closest
//! approach of every pair (the distance of two agents is |p + s q| for fixed p and q),
//! which the independent verifier then brackets.
//!
//! The shared plan is the two point sets: agent k solves the same assignment on board
//! ([`agent_line`]) and needs no other message.
//!
//! ```
//! use formshift::lines::{plan, Assignment};
//! let start = [[0.0, 0.0], [1.0, 0.0]];
//! let goal = [[1.0, 3.0], [0.0, 3.0]];
//! let planned = plan(&start, &goal, 0.0, Assignment::Optimal).unwrap();
//! assert_eq!(planned.goal_of, vec![1, 0]);
//! assert!((planned.closest.unwrap().distance - 1.0).abs() < 1e-12);
//! ```

use crate::geometry::{closest_pair, Point};
use crate::path::HermitePath;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Largest group the optimal assignment takes: it holds a few nearest goals per agent,
/// but checks every one of the n² pairs against its duals (10⁴ agents: 10⁸ pairs).
pub const MAX_ASSIGNMENT_AGENTS: usize = 50_000;

/// How goals are given to agents.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Assignment {
    /// Minimum Σ‖start − goal‖² over all assignments (anonymous goals).
    #[default]
    Optimal,
    /// Agent i goes to goal i.
    Labelled,
}

/// The CAPT condition: start and goal points each more than 2√2·R apart.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaptCondition {
    /// The smaller closest-pair distance of the start and of the goal formation.
    pub spacing: f64,
    /// 2√2·R.
    pub needed: f64,
    /// `spacing > needed` (and the assignment optimal): then no two agents meet.
    pub holds: bool,
}

/// The closest approach of two agents over the whole motion, computed exactly.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinesClosest {
    /// The distance between their centres.
    pub distance: f64,
    /// The two agents.
    pub agents: (usize, usize),
    /// The path parameter s where they are closest.
    pub s: f64,
}

/// A straight-line plan.
#[derive(Clone, Debug, PartialEq)]
pub struct LinesPlan<const D: usize> {
    /// Every agent's line, in s (two knots: the start and goal formations).
    pub path: HermitePath<D>,
    /// The goal index each agent takes.
    pub goal_of: Vec<usize>,
    /// How the goals were assigned.
    pub assignment: Assignment,
    /// Σ‖start − goal‖² of the assignment.
    pub cost: f64,
    /// Σ‖start − goal‖ (the group's total path length).
    pub length: f64,
    /// The CAPT condition for the agent radius.
    pub capt: CaptCondition,
    /// The exact closest approach (`None` for one agent).
    pub closest: Option<LinesClosest>,
}

/// Why no straight-line plan came out.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LinesError {
    /// Too many agents for the optimal assignment.
    #[error("{agents} agents is more than the optimal assignment takes ({MAX_ASSIGNMENT_AGENTS}: it checks all n² pairs); use assignment = \"labelled\" or fewer agents")]
    TooMany {
        /// The group's size.
        agents: usize,
    },
    /// The start and goal formations differ in size or are empty.
    #[error("{start} start points and {goal} goal points: every agent needs one goal point")]
    Sizes {
        /// Start points.
        start: usize,
        /// Goal points.
        goal: usize,
    },
    /// A point is out of the planners' range.
    #[error(
        "{formation} point {index}: coordinates must be finite and within ±{:e}",
        crate::geometry::MAX_PLAN_COORDINATE
    )]
    OutOfRange {
        /// "start" or "goal".
        formation: &'static str,
        /// The point's index.
        index: usize,
    },
    /// The assignment solver refused the costs.
    #[error("the assignment could not be solved: {0}")]
    Assignment(String),
    /// Two agents come closer than twice the radius (or meet).
    #[error(
        "on straight lines agents {} and {} come within {:.6} of each other at s = {:.4}{}; {}",
        .closest.agents.0, .closest.agents.1, .closest.distance, .closest.s,
        if *.radius > 0.0 { format!(", not more than twice the radius {}", .radius) } else { String::new() },
        if *.assignment == Assignment::Labelled { "the labelled order crosses: try assignment = \"optimal\" or the homotopy method" } else { "the start or goal points are closer than 2√2·R: use the homotopy method, or a smaller radius" }
    )]
    Collides {
        /// The closest approach.
        closest: LinesClosest,
        /// The agent radius.
        radius: f64,
        /// How the goals were assigned.
        assignment: Assignment,
    },
}

/// The goal of each agent: minimum Σ‖start − goal‖², or the given order.
///
/// The solver is deterministic: every agent that solves the same problem gets the same
/// assignment ([`agent_line`]).
pub fn assign<const D: usize>(start: &[Point<D>], goal: &[Point<D>], assignment: Assignment) -> Result<Vec<usize>, LinesError> {
    check_inputs(start, goal)?;
    let n = start.len();
    match assignment {
        Assignment::Labelled => Ok((0..n).collect()),
        Assignment::Optimal => {
            if n > MAX_ASSIGNMENT_AGENTS {
                return Err(LinesError::TooMany { agents: n });
            }
            let (goal_of, _) = crate::assignment::optimal(start, goal);
            let mut taken = vec![false; n];
            if goal_of.iter().any(|&g| g >= n || std::mem::replace(&mut taken[g], true)) {
                return Err(LinesError::Assignment("an agent was left without a goal".into()));
            }
            Ok(goal_of)
        }
    }
}

/// Plans straight lines for agents of radius `radius`: refused if two of them come
/// within 2·radius (or meet, for points).
pub fn plan<const D: usize>(
    start: &[Point<D>],
    goal: &[Point<D>],
    radius: f64,
    assignment: Assignment,
) -> Result<LinesPlan<D>, LinesError> {
    let goal_of = assign(start, goal, assignment)?;
    let ends: Vec<Point<D>> = goal_of.iter().map(|&g| goal[g]).collect();
    let cost = start.iter().zip(&ends).map(|(a, b)| squared(a, b)).sum();
    let length = start.iter().zip(&ends).map(|(a, b)| squared(a, b).sqrt()).sum();
    let closest_of = |points: &[Point<D>]| closest_pair(points).map_or(f64::INFINITY, |c| c.2);
    let spacing = closest_of(start).min(closest_of(goal));
    let needed = 2.0 * std::f64::consts::SQRT_2 * radius;
    let capt = CaptCondition {
        spacing,
        needed,
        holds: assignment == Assignment::Optimal && spacing > needed,
    };
    let closest = closest_approach(start, &ends);
    if let Some(c) = closest {
        if !(c.distance > 2.0 * radius) {
            return Err(LinesError::Collides {
                closest: c,
                radius,
                assignment,
            });
        }
    }
    Ok(LinesPlan {
        path: line_path(start, &ends),
        goal_of,
        assignment,
        cost,
        length,
        capt,
        closest,
    })
}

/// The group path of agents moving on straight lines from `start` to `ends` (agent j
/// to `ends[j]`), linear in s: a cubic Hermite piece whose tangents both equal the
/// chord is the chord itself.
pub fn line_path<const D: usize>(start: &[Point<D>], ends: &[Point<D>]) -> HermitePath<D> {
    HermitePath::straight_lines(start, ends).expect("points within the planners' range give chords within the readers' range")
}

/// One agent's line, computed on board from the shared start and goal sets and its own
/// index: the same assignment the planner solved, then its own chord. Returns its goal
/// index and its path (a group of one).
pub fn agent_line<const D: usize>(
    start: &[Point<D>],
    goal: &[Point<D>],
    assignment: Assignment,
    index: usize,
) -> Result<(usize, HermitePath<D>), LinesError> {
    let goal_of = assign(start, goal, assignment)?;
    let g = goal_of[index];
    Ok((g, line_path(&start[index..=index], &[goal[g]])))
}

/// The exact closest approach of two agents on straight lines over s ∈ [0, 1]; `None`
/// for fewer than two agents. O(n²) pairs, in parallel.
pub fn closest_approach<const D: usize>(start: &[Point<D>], ends: &[Point<D>]) -> Option<LinesClosest> {
    let n = start.len();
    if n < 2 {
        return None;
    }
    (0..n)
        .into_par_iter()
        .map(|i| {
            let mut best = LinesClosest {
                distance: f64::INFINITY,
                agents: (i, i),
                s: 0.0,
            };
            for j in i + 1..n {
                let p: Point<D> = std::array::from_fn(|c| start[i][c] - start[j][c]);
                let q: Point<D> = std::array::from_fn(|c| (ends[i][c] - start[i][c]) - (ends[j][c] - start[j][c]));
                let qq: f64 = q.iter().map(|x| x * x).sum();
                let pq: f64 = p.iter().zip(&q).map(|(x, y)| x * y).sum();
                let s = if qq > 0.0 { (-pq / qq).clamp(0.0, 1.0) } else { 0.0 };
                let d = p.iter().zip(&q).map(|(x, y)| (x + s * y).powi(2)).sum::<f64>().sqrt();
                if d < best.distance {
                    best = LinesClosest {
                        distance: d,
                        agents: (i, j),
                        s,
                    };
                }
            }
            best
        })
        .reduce_with(|x, y| if y.distance < x.distance { y } else { x })
}

fn check_inputs<const D: usize>(start: &[Point<D>], goal: &[Point<D>]) -> Result<(), LinesError> {
    if start.is_empty() || start.len() != goal.len() {
        return Err(LinesError::Sizes {
            start: start.len(),
            goal: goal.len(),
        });
    }
    for (formation, points) in [("start", start), ("goal", goal)] {
        if let Some(index) = crate::geometry::first_out_of_plan_range(points) {
            return Err(LinesError::OutOfRange { formation, index });
        }
    }
    Ok(())
}

fn squared<const D: usize>(a: &Point<D>, b: &Point<D>) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::GroupPath;
    use proptest::prelude::*;

    /// Every permutation of n ≤ 7 agents, and the smallest Σ‖a − b‖² among them.
    fn brute_force_cost<const D: usize>(start: &[Point<D>], goal: &[Point<D>]) -> f64 {
        fn permute(k: usize, perm: &mut Vec<usize>, best: &mut f64, cost: &dyn Fn(&[usize]) -> f64) {
            if k == perm.len() {
                *best = best.min(cost(perm));
                return;
            }
            for i in k..perm.len() {
                perm.swap(k, i);
                permute(k + 1, perm, best, cost);
                perm.swap(k, i);
            }
        }
        let mut perm: Vec<usize> = (0..start.len()).collect();
        let mut best = f64::INFINITY;
        let cost = |p: &[usize]| -> f64 { p.iter().enumerate().map(|(j, &g)| squared(&start[j], &goal[g])).sum() };
        permute(0, &mut perm, &mut best, &cost);
        best
    }

    fn points(n: usize) -> impl Strategy<Value = Vec<[f64; 2]>> {
        proptest::collection::vec((-10.0..10.0f64, -10.0..10.0f64).prop_map(|(x, y)| [x, y]), n)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// The assignment is a permutation of least cost (against every permutation).
        #[test]
        fn the_assignment_is_optimal((start, goal) in (2usize..7).prop_flat_map(|n| (points(n), points(n)))) {
            let goal_of = assign(&start, &goal, Assignment::Optimal).unwrap();
            let mut seen = goal_of.clone();
            seen.sort_unstable();
            prop_assert_eq!(seen, (0..start.len()).collect::<Vec<_>>());
            let cost: f64 = goal_of.iter().enumerate().map(|(j, &g)| squared(&start[j], &goal[g])).sum();
            let best = brute_force_cost(&start, &goal);
            prop_assert!(cost <= best * (1.0 + 1e-12) + 1e-12, "cost {} vs brute force {}", cost, best);
        }

        /// The exact closest approach matches dense sampling of the lines, and is never above it.
        #[test]
        fn the_closest_approach_matches_dense_sampling((start, goal) in (2usize..8).prop_flat_map(|n| (points(n), points(n)))) {
            let plan = match plan(&start, &goal, 0.0, Assignment::Labelled) {
                Ok(p) => p,
                Err(LinesError::Collides { .. }) => return Ok(()),
                Err(e) => panic!("{e}"),
            };
            let c = plan.closest.unwrap();
            let mut sampled = f64::INFINITY;
            for k in 0..=4000 {
                let s = k as f64 / 4000.0;
                for i in 0..start.len() {
                    for j in i + 1..start.len() {
                        let (p, q) = (plan.path.position(i, s), plan.path.position(j, s));
                        sampled = sampled.min(((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt());
                    }
                }
            }
            prop_assert!(c.distance <= sampled + 1e-12, "exact {} above sampled {}", c.distance, sampled);
            prop_assert!(sampled - c.distance < 2e-2, "exact {} far below sampled {}", c.distance, sampled);
        }
    }

    #[test]
    fn the_path_is_the_straight_line_linear_in_s() {
        let start = [[0.0, 0.0, 0.0], [4.0, 0.0, 1.0]];
        let goal = [[4.0, 4.0, 2.0], [0.0, 4.0, 3.0]];
        let planned = plan(&start, &goal, 0.0, Assignment::Labelled).unwrap();
        for s in [0.0, 0.25, 0.5, 0.9, 1.0] {
            for j in 0..2 {
                let p = planned.path.position(j, s);
                for c in 0..3 {
                    let expected = start[j][c] + s * (goal[j][c] - start[j][c]);
                    assert!((p[c] - expected).abs() < 1e-12, "agent {j} at s = {s}: {p:?}");
                }
                let a = planned.path.acceleration(j, s);
                assert!(a.iter().all(|x| x.abs() < 1e-9), "no acceleration in s: {a:?}");
            }
        }
    }

    #[test]
    fn crossing_labelled_lines_are_refused_and_the_optimal_assignment_uncrosses_them() {
        // Two agents swapping sides meet at the centre in the given order.
        let start = [[-1.0, 0.0], [1.0, 0.0]];
        let goal = [[1.0, 0.0], [-1.0, 0.0]];
        let refused = plan(&start, &goal, 0.0, Assignment::Labelled);
        assert!(
            matches!(refused, Err(LinesError::Collides { closest, .. }) if closest.distance < 1e-12 && (closest.s - 0.5).abs() < 1e-12)
        );
        let planned = plan(&start, &goal, 0.1, Assignment::Optimal).expect("nobody moves");
        assert_eq!(planned.goal_of, vec![1, 0]);
        assert!(planned.capt.holds && (planned.capt.needed - 0.2 * std::f64::consts::SQRT_2).abs() < 1e-15);
        assert_eq!(planned.cost, 0.0);
    }

    #[test]
    fn an_agent_solves_the_same_assignment_on_board() {
        let start: Vec<[f64; 2]> = (0..30).map(|k| [(k % 6) as f64, (k / 6) as f64]).collect();
        let goal: Vec<[f64; 2]> = (0..30)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 30.0;
                [2.5 + 6.0 * a.cos(), 2.0 + 6.0 * a.sin()]
            })
            .collect();
        let planned = plan(&start, &goal, 0.0, Assignment::Optimal).unwrap();
        for k in [0, 7, 29] {
            let (g, own) = agent_line(&start, &goal, Assignment::Optimal, k).unwrap();
            assert_eq!(g, planned.goal_of[k]);
            for s in [0.0, 0.3, 1.0] {
                assert_eq!(own.position(0, s), planned.path.position(k, s), "agent {k} at s = {s}");
            }
        }
    }

    #[test]
    fn too_many_agents_for_the_assignment_are_refused_up_front() {
        let n = MAX_ASSIGNMENT_AGENTS + 1;
        let start: Vec<[f64; 2]> = (0..n).map(|k| [k as f64, 0.0]).collect();
        let goal: Vec<[f64; 2]> = (0..n).map(|k| [k as f64, 1.0]).collect();
        assert!(matches!(
            assign(&start, &goal, Assignment::Optimal),
            Err(LinesError::TooMany { .. })
        ));
        assert_eq!(assign(&start, &goal, Assignment::Labelled).unwrap().len(), n);
    }
}
