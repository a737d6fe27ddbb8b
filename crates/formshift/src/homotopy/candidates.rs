//! The candidate paths and the choice among them: each γ tracked, its path built in σ
//! only when it is certified or wins, and the choice that puts the certified separation
//! first among paths of near-shortest length, in bounded memory for large groups.

use super::joint;
use super::per_root;
use super::problem::{Prepared, Reduced, RootTrackingOptions, TrackFailure};
use super::reparam::to_path;
use super::tracked::{Tracked, TrackedRoots};
use super::{Candidate, CandidateFailure, Normalisation};
use crate::geometry::closest_pair;
use crate::path::HermitePath;
use crate::verify::path_separation;
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use std::f64::consts::{PI, TAU};

pub(super) struct Trial {
    pub(super) candidate: Candidate,
    pub(super) result: Option<TrialPath>,
}

/// A tracked candidate, and its path once it is needed.
pub(super) struct TrialPath {
    pub(super) tracked: Tracked,
    /// Built when the candidate is certified or wins ([`to_path`]).
    pub(super) built: Option<BuiltPath>,
}

/// A candidate's group path in σ, its μ knots and dμ/dσ at each of them.
pub(super) struct BuiltPath {
    pub(super) path: HermitePath<2>,
    pub(super) mu_knots: Vec<f64>,
    pub(super) speed_factors: Vec<f64>,
}

impl TrialPath {
    /// The tracking and the group path (built if it was not).
    pub(super) fn into_built(mut self, problem: &Problem) -> (Tracked, BuiltPath) {
        self.path(problem);
        let built = self.built.expect("the path was just built");
        (self.tracked, built)
    }

    /// The group path, built once.
    pub(super) fn path(&mut self, problem: &Problem) -> &BuiltPath {
        let tracked = &self.tracked;
        self.built.get_or_insert_with(|| {
            let at = tracked.at_knots(&problem.reduced, &problem.prepared);
            let (path, mu_knots, speed_factors) = to_path(problem.start, problem.goal, tracked, &at, &problem.norm);
            BuiltPath {
                path,
                mu_knots,
                speed_factors,
            }
        })
    }
}

pub(super) struct Problem<'a> {
    pub(super) start: &'a [[f64; 2]],
    pub(super) goal: &'a [[f64; 2]],
    pub(super) reduced: Reduced,
    pub(super) prepared: Prepared,
    pub(super) norm: Normalisation,
    /// The smaller closest-pair distance of the start and of the goal formation:
    /// every path's separation is at most this.
    pub(super) ends_separation: f64,
}

impl<'a> Problem<'a> {
    /// The normalised problem and everything about it that does not depend on γ.
    pub(super) fn new(start: &'a [[f64; 2]], goal: &'a [[f64; 2]]) -> Self {
        let norm = Normalisation::of(start.iter().chain(goal).copied());
        let a: Vec<C64> = start.iter().map(|&p| norm.to_complex(p)).collect();
        let b: Vec<C64> = goal.iter().map(|&p| norm.to_complex(p)).collect();
        let reduced = Reduced::new(&a, &b);
        let closest = |points: &[[f64; 2]]| closest_pair(points).map_or(f64::INFINITY, |(_, _, d)| d);
        Problem {
            start,
            goal,
            prepared: Prepared::new(&reduced),
            reduced,
            norm,
            ends_separation: closest(start).min(closest(goal)),
        }
    }
}

impl Trial {
    /// Drops the candidate's path to bound memory. The own paths of per-root tracking
    /// stay: far smaller than the path (a few kilobytes per agent), they spare a second
    /// tracking if the path is needed after all.
    pub(super) fn drop_path(&mut self) {
        if let Some(result) = &mut self.result {
            result.built = None;
            if !matches!(result.tracked.roots, TrackedRoots::PerRoot(_)) {
                self.result = None;
            }
        }
    }

    /// Certifies the separation along the path (once); a zero separation fails it.
    pub(super) fn certify(&mut self, problem: &Problem) {
        if self.candidate.separation.is_some() {
            return;
        }
        let Some(result) = &mut self.result else { return };
        let separation = path_separation(&result.path(problem).path).map(|s| s.min).unwrap_or(f64::INFINITY);
        self.candidate.separation = Some(separation);
        if !(separation > 0.0) {
            self.candidate.failure = Some(CandidateFailure::Failed("certified separation is zero".into()));
        }
    }
}

pub(super) fn try_gamma(problem: &Problem, gamma: C64, angle: f64, options: &RootTrackingOptions) -> Trial {
    let (reduced, norm) = (&problem.reduced, &problem.norm);
    match track(reduced, &problem.prepared, gamma, options) {
        Ok(tracked) => {
            let knot_separation = (tracked.knot_separation * norm.scale).min(problem.ends_separation);
            let mut result = TrialPath { tracked, built: None };
            let (length, knots) = match result.tracked.length {
                // The start and goal formations at both ends (see `to_path`).
                Some(length) => (length * norm.scale, result.tracked.knots.len() + 2),
                // Tracked jointly (a small group): the path in σ, built now.
                None => {
                    let path = &result.path(problem).path;
                    (path.total_arc_length(), path.knots().len())
                }
            };
            Trial {
                candidate: Candidate {
                    angle,
                    gamma: [gamma.re, gamma.im],
                    separation: None,
                    knot_separation,
                    length,
                    knots,
                    failure: None,
                },
                result: Some(result),
            }
        }
        Err(f) => {
            let failure = if f.outpaced {
                CandidateFailure::Outpaced {
                    agent: f.agents.0,
                    length: f.distance * norm.scale,
                    s: f.s,
                }
            } else {
                let at = norm.to_point(f.z);
                CandidateFailure::Failed(format!(
                    "{} (agents {} and {} at distance {:.3e} near ({:.4}, {:.4}), s = {:.6})",
                    f.reason,
                    f.agents.0,
                    f.agents.1,
                    f.distance * norm.scale,
                    at[0],
                    at[1],
                    f.s
                ))
            };
            Trial {
                candidate: Candidate {
                    angle,
                    gamma: [gamma.re, gamma.im],
                    separation: Some(0.0),
                    knot_separation: 0.0,
                    length: f64::INFINITY,
                    knots: 0,
                    failure: Some(failure),
                },
                result: None,
            }
        }
    }
}

/// Tracks per root for large enough groups ([`RootTrackingOptions::per_root_from`]), falling
/// back to tracking all roots together if any root fails (the joint tracker's failure
/// report names the two agents that meet), but not after a root outpaced
/// [`RootTrackingOptions::longest_root`].
pub(super) fn track(reduced: &Reduced, prepared: &Prepared, gamma: C64, options: &RootTrackingOptions) -> Result<Tracked, TrackFailure> {
    if prepared.moving() >= options.per_root_from.max(1) {
        match per_root::track(reduced, prepared, gamma, options) {
            Ok(tracked) => return Ok(tracked),
            // Not a failure of the path: it is only too long to be wanted.
            Err(failure) if failure.outpaced => return Err(failure),
            Err(_) => {}
        }
    }
    joint::track(reduced, prepared, gamma, options)
}

/// Whether a normalised point set equals its complex conjugate (mirror image in
/// the real axis), to 1e-12: then P has real coefficients.
pub(super) fn mirror_symmetric(points: &[C64]) -> bool {
    let key = |z: C64| ((z.re * 1e12).round() as i64, (z.im * 1e12).round() as i64);
    let set: std::collections::HashSet<(i64, i64)> = points.iter().map(|&z| key(z)).collect();
    points.iter().all(|&z| set.contains(&key(z.conj())))
}

/// The candidates of [`GammaChoice::Auto`](super::GammaChoice::Auto): `options.candidates`
/// angles evenly spaced on the unit circle (φ = π excluded: there the leading
/// coefficient vanishes at s = 1/2), each tracked by `single`, in parallel. Returns the
/// trials in order of |φ| and the index of the straight path (φ = 0).
pub(super) fn sweep_circle(
    problem: &Problem,
    options: &super::HomotopyOptions,
    single: &(dyn Fn(C64) -> Result<Trial, super::HomotopyError> + Sync),
) -> (Vec<Trial>, Option<usize>) {
    let count = options.candidates.max(1);
    let mut angles: Vec<f64> = (0..count)
        .map(|k| {
            let phi = TAU * k as f64 / count as f64;
            if phi > PI {
                phi - TAU
            } else {
                phi
            }
        })
        .filter(|phi| (phi.abs() - PI).abs() > 1e-9)
        .collect();
    angles.sort_by(|x, y| x.abs().total_cmp(&y.abs()).then(y.total_cmp(x)));
    // Mirror-symmetric formations: γ̄ gives the mirror image of γ's path (same
    // separation and length), so only φ ≥ 0 needs tracking.
    if mirror_symmetric(&problem.reduced.start) && mirror_symmetric(&problem.reduced.goal) {
        angles.retain(|&phi| phi >= 0.0);
    }
    let run = |&phi: &f64| {
        let gamma = C64::from_polar(1.0, phi);
        single(gamma).unwrap_or_else(|e| Trial {
            candidate: Candidate {
                angle: phi,
                gamma: [gamma.re, gamma.im],
                separation: Some(0.0),
                knot_separation: 0.0,
                length: f64::INFINITY,
                knots: 0,
                failure: Some(CandidateFailure::Failed(e.to_string())),
            },
            result: None,
        })
    };
    // Candidates in parallel: better than splitting each sweep (measured for
    // n = 1000: 105 s instead of 138 s for grid → circle).
    let trials: Vec<Trial> = if problem.start.len() < options.keep_paths_below {
        angles.par_iter().map(run).collect()
    } else {
        // Each thread takes the next candidate as soon as it is free (no batches:
        // it does not wait for another thread's candidate), and only the group
        // paths of the few likeliest to win are kept: a candidate whose path was
        // dropped builds it again from its roots' own paths, or if it was tracked
        // jointly is tracked again, should it be certified or win (the same path:
        // tracking is deterministic). Memory holds the candidates in flight, those
        // few and the roots' own paths.
        let done = std::sync::Mutex::new(Vec::<Trial>::with_capacity(angles.len()));
        angles.par_iter().with_max_len(1).for_each(|phi| {
            let mut trial = run(phi);
            // The straight path is certified for the summary anyway.
            if trial.candidate.angle == 0.0 {
                trial.certify(problem);
            }
            let mut done = done.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
            done.push(trial);
            keep_likeliest_paths(&mut done, options.length_slack);
        });
        let mut trials = done.into_inner().unwrap_or_else(|poisoned| poisoned.into_inner());
        // In the candidates' own order, whichever finished first.
        let order = |t: &Trial| angles.iter().position(|&phi| phi == t.candidate.angle);
        trials.sort_by_key(order);
        trials
    };
    let straight = angles.iter().position(|&phi| phi == 0.0);
    (trials, straight)
}

/// How many candidates keep their paths while `auto` tracks in bounded memory.
pub(super) const KEPT_PATHS: usize = 2;

/// Drops the paths of all but the [`KEPT_PATHS`] candidates with the largest
/// separation at the knots among those within `1 + slack` of the shortest so far. The
/// shortest can only fall as more candidates are tracked, so a candidate outside that
/// window now is never eligible again.
pub(super) fn keep_likeliest_paths(trials: &mut [Trial], slack: f64) {
    let shortest = trials
        .iter()
        .filter(|t| t.candidate.failure.is_none())
        .map(|t| t.candidate.length)
        .fold(f64::INFINITY, f64::min);
    let mut likeliest: Vec<usize> = (0..trials.len())
        .filter(|&i| trials[i].result.is_some() && trials[i].candidate.length <= (1.0 + slack) * shortest)
        .collect();
    likeliest.sort_by(|&i, &j| trials[j].candidate.knot_separation.total_cmp(&trials[i].candidate.knot_separation));
    likeliest.truncate(KEPT_PATHS);
    for (i, t) in trials.iter_mut().enumerate() {
        if !likeliest.contains(&i) {
            t.drop_path();
        }
    }
}

/// The candidate with the largest certified separation among those whose length is
/// within `1 + slack` of the shortest; `None` if every candidate failed.
///
/// Candidates are certified in decreasing order of their knot separation (an upper
/// bound on the certified one) and the search stops once no remaining upper bound
/// exceeds the best certified separation, so most candidates are never certified.
/// Separations within `tie` of each other are ties (the verifier's accuracy: when every
/// path's closest approach is the same pair of the start formation, their certified
/// separations differ only by its error), and ties go to the candidate certified
/// first. A candidate that fails certification is dropped, and the selection restarts
/// if it was the shortest.
///
/// A candidate whose tracking was dropped to bound memory (joint tracking only) is
/// tracked again by `retrack` before it is certified; a certified candidate that
/// cannot win any more drops its path again.
pub(super) fn choose(
    trials: &mut [Trial],
    problem: &Problem,
    slack: f64,
    tie: f64,
    retrack: &dyn Fn(&Candidate) -> Option<TrialPath>,
) -> Option<usize> {
    'select: loop {
        let ok: Vec<usize> = (0..trials.len()).filter(|&i| trials[i].candidate.failure.is_none()).collect();
        let shortest = ok.iter().map(|&i| trials[i].candidate.length).fold(f64::INFINITY, f64::min);
        let mut eligible: Vec<usize> = ok
            .into_iter()
            .filter(|&i| trials[i].candidate.length <= (1.0 + slack) * shortest)
            .collect();
        eligible.sort_by(|&i, &j| trials[j].candidate.knot_separation.total_cmp(&trials[i].candidate.knot_separation));
        let mut best: Option<(usize, f64)> = None;
        for i in eligible {
            if best.is_some_and(|(_, s)| trials[i].candidate.knot_separation <= s + tie) {
                break;
            }
            if trials[i].result.is_none() && trials[i].candidate.separation.is_none() {
                trials[i].result = retrack(&trials[i].candidate);
            }
            trials[i].certify(problem);
            let candidate = &trials[i].candidate;
            if candidate.failure.is_some() {
                if candidate.length == shortest {
                    continue 'select;
                }
                continue;
            }
            let separation = candidate.separation.unwrap_or(0.0);
            if best.is_none_or(|(_, s)| separation > s + tie) {
                if let Some((previous, _)) = best {
                    trials[previous].drop_path();
                }
                best = Some((i, separation));
            } else {
                trials[i].drop_path();
            }
        }
        return best.map(|(i, _)| i);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With every path dropped, `choose` tracks again exactly the candidates it must
    /// certify and picks the same one as with every path kept.
    #[test]
    fn choose_re_tracks_dropped_paths_it_needs() {
        let start = [[0.0, 0.0], [3.0, 0.5], [1.0, 2.0], [-1.0, 2.5], [2.0, -2.0], [4.0, 1.0]];
        let goal = [[5.0, 5.0], [7.0, 5.5], [6.0, 7.5], [4.0, 6.0], [8.0, 7.0], [5.5, 3.0]];
        let problem = Problem::new(&start, &goal);
        let options = RootTrackingOptions::default();
        let angles: Vec<f64> = (0..8).map(|k| -2.5 + 0.7 * k as f64).collect();
        let track_all = || -> Vec<Trial> {
            angles
                .iter()
                .map(|&phi| try_gamma(&problem, C64::from_polar(1.0, phi), phi, &options))
                .collect()
        };
        let retracks = std::cell::Cell::new(0);
        let retrack = |c: &Candidate| {
            retracks.set(retracks.get() + 1);
            try_gamma(&problem, C64::new(c.gamma[0], c.gamma[1]), c.angle, &options).result
        };
        let never = |_: &Candidate| -> Option<TrialPath> { panic!("every path is kept") };
        let tie = crate::verify::separation_accuracy(&start, &goal);
        let mut kept = track_all();
        let kept_best = choose(&mut kept, &problem, 0.25, tie, &never).expect("a candidate wins");
        let mut lean = track_all();
        for t in &mut lean {
            t.result = None;
        }
        let lean_best = choose(&mut lean, &problem, 0.25, tie, &retrack).expect("a candidate wins");
        assert_eq!(kept_best, lean_best, "same winner");
        let certified = lean.iter().filter(|t| t.candidate.separation.is_some()).count();
        assert_eq!(retracks.get(), certified, "one re-tracking per certified candidate");
        assert!(
            certified >= 1 && certified < angles.len(),
            "some certified, some skipped: {certified}"
        );
        let built = |t: &Trial| t.result.as_ref().and_then(|r| r.built.as_ref()).map(|b| b.path.clone());
        let kept_path = built(&kept[kept_best]).expect("the winner keeps its path");
        let lean_path = built(&lean[lean_best]).expect("the winner's path was tracked again");
        assert_eq!(kept_path, lean_path, "the same path, bit for bit");
        let losers_with_paths = (0..lean.len()).filter(|&i| i != lean_best && built(&lean[i]).is_some()).count();
        assert_eq!(losers_with_paths, 0, "certified losers drop their paths again");
    }

    /// A root longer than `longest_root` stops per-root tracking as outpaced (no joint
    /// tracking after it), and the candidate fails so; a limit no root reaches changes
    /// nothing.
    #[test]
    fn an_outpaced_root_stops_its_candidate() {
        let start = [[0.0, 0.0], [3.0, 0.5], [1.0, 2.0], [-1.0, 2.5], [2.0, -2.0], [4.0, 1.0]];
        let goal = [[5.0, 5.0], [7.0, 5.5], [6.0, 7.5], [4.0, 6.0], [8.0, 7.0], [5.5, 3.0]];
        let problem = Problem::new(&start, &goal);
        let per_root = RootTrackingOptions {
            per_root_from: 0,
            ..RootTrackingOptions::default()
        };
        let gamma = C64::from_polar(1.0, 0.7);
        let free = track(&problem.reduced, &problem.prepared, gamma, &per_root).expect("tracked");
        let total = free.length.expect("per root");
        let limit = |longest: f64| RootTrackingOptions {
            longest_root: Some(longest),
            ..per_root.clone()
        };
        let stopped = track(&problem.reduced, &problem.prepared, gamma, &limit(0.05 * total)).expect_err("outpaced");
        assert!(stopped.outpaced, "{stopped:?}");
        assert!(stopped.distance > 0.05 * total, "the length reached: {}", stopped.distance);
        let trial = try_gamma(&problem, gamma, 0.7, &limit(0.05 * total));
        assert!(
            trial
                .candidate
                .failure
                .as_ref()
                .is_some_and(|f| f.is_outpaced() && f.to_string().starts_with("outpaced: agent")),
            "{:?}",
            trial.candidate
        );
        // The whole length bounds every root's chords.
        let same = track(&problem.reduced, &problem.prepared, gamma, &limit(total)).expect("no root is that long");
        assert_eq!((same.knots, same.length), (free.knots, free.length));
    }

    #[test]
    fn mirror_symmetry_is_detected_exactly() {
        let symmetric = [C64::new(0.5, 0.25), C64::new(0.5, -0.25), C64::new(-0.3, 0.0)];
        assert!(mirror_symmetric(&symmetric), "closed under conjugation");
        let skewed = [C64::new(0.5, 0.25), C64::new(0.5, -0.2), C64::new(-0.3, 0.0)];
        assert!(!mirror_symmetric(&skewed), "not closed under conjugation");
    }
}
