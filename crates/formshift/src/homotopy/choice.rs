//! `path = "auto"`: every path family planned and compared (safe for the radius first,
//! then the fastest under the limits, then the shorter). The pipelines in the plane and
//! in space give it their own planning, measuring and timing.

use super::{Candidate, CandidateFailure, FamilyName, HomotopyError, PathFamily, PotentialSettings, POTENTIAL_MAX_AGENTS};
use crate::path::HermitePath;
use crate::timing::optimal::{Limits, TimingReport};
use crate::timing::TimeLaw;
use crate::verify::motion_bounds;

/// A law and, under limits, the time-optimal law's report.
pub type TimedLaw = (TimeLaw, Option<TimingReport>);

/// What one planned family is judged by: its group path, certified separation, total
/// length, and how many of its γ candidates stopped early of how many were tried.
pub type Measured<'a, const D: usize> = (&'a HermitePath<D>, f64, f64, (usize, usize));

/// One path family's figures in the choice of `path = "auto"`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FamilyFigures {
    /// The family.
    pub family: FamilyName,
    /// The certified separation (`None` if the family gave no path).
    pub separation: Option<f64>,
    /// Whether it exceeds twice the radius.
    pub safe: bool,
    /// Under `[limits]`: the fastest duration; else the certified peak acceleration
    /// under the scenario's law.
    pub speed_figure: Option<f64>,
    /// Total path length.
    pub length: Option<f64>,
    /// Why the family gave no path.
    pub failure: Option<String>,
    /// Whether it was chosen.
    pub chosen: bool,
    /// The γ family's candidates stopped early as too long to win, if any were.
    pub stopped_early: Option<StoppedEarly>,
}

/// The γ candidates of `path = "auto"` that stopped early: each had an agent path
/// longer than `length`, which cannot beat the waypoint plan's speed figure.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StoppedEarly {
    /// The agent path length (world units) beyond which a candidate stopped.
    pub length: f64,
    /// How many candidates stopped.
    pub stopped: usize,
    /// How many were tried.
    pub tried: usize,
}

/// How many γ candidates stopped early as too long to win.
pub fn stopped_early(candidates: &[Candidate]) -> usize {
    candidates
        .iter()
        .filter(|c| c.failure.as_ref().is_some_and(CandidateFailure::is_outpaced))
        .count()
}

/// How much slower than the best other family a family must certainly be before it is
/// dropped: the choice's tie (1%), with room for the gap between a root's chords and
/// its agent's path in σ (far below this).
pub const OUTPACE_MARGIN: f64 = 1.05;

/// The agent path length beyond which a plan cannot beat a safe plan whose speed figure
/// is `figure` (the choice's [`FamilyChoice`] figure: duration under the limits, else
/// peak acceleration under the law), by more than the choice's 1% tie: `None` where no
/// such length exists (a law that leaves or reaches s = 1 at speed bounds no
/// acceleration by length).
///
/// One agent's speed v(t) is Lipschitz with constant its peak acceleration A (|d|ẋ|/dt|
/// ≤ |ẍ|), so from rest to rest over T it covers at most A T²/4 (A T²/2 when only the
/// start is at rest): a path of length L needs A ≥ 4L/T². Under limits on speed v and
/// acceleration a, from rest to rest, it needs at least L/v + v/a (L ≥ v²/a) or
/// 2√(L/a). Any law shared by the group is such a law for each agent.
pub fn outpace_length(choice: &FamilyChoice, figure: f64) -> Option<f64> {
    if !(figure.is_finite() && figure > 0.0) {
        return None;
    }
    let bar = 1.01 * figure;
    let length = match choice.limits {
        Some(settings) => {
            let (v, a) = (settings.max_speed, settings.max_accel);
            match (v.is_finite(), a.is_finite()) {
                // The shortest time over L: L/v + v/a once the top speed is reached.
                (true, true) if bar >= 2.0 * v / a => v * (bar - v / a),
                (_, true) => 0.25 * a * bar * bar,
                (true, false) => v * bar,
                (false, false) => return None,
            }
        }
        None => {
            let law = choice.time_law;
            let t = law.duration();
            let at_rest = [law.rate(0.0) == 0.0, law.rate(t) == 0.0];
            let per_square = match at_rest {
                [true, true] => 4.0,
                [true, false] | [false, true] => 2.0,
                [false, false] => return None,
            };
            bar * t * t / per_square
        }
    };
    Some(OUTPACE_MARGIN * length)
}

/// What [`choose_family`] judges the families by.
pub struct FamilyChoice<'a> {
    /// The number of agents.
    pub agents: usize,
    /// Their radius.
    pub radius: f64,
    /// The scenario's time law.
    pub time_law: &'a TimeLaw,
    /// The scenario's limits.
    pub limits: Option<&'a Limits>,
}

/// `path = "auto"`: every family planned (the potential path up to its size limit),
/// the choice by safety first (certified separation more than twice the radius, the
/// margin included), then speed (the fastest duration under limits, else the lowest
/// certified peak acceleration under the scenario's law, ties within 1%), then the
/// shorter path. With no safe family, the larger separation (the verification then
/// refuses it with the figure). Under limits the chosen family's law comes back too
/// (it was computed for the choice).
///
/// For plans of any kind: `plan_one` plans a family,
/// `measure` gives what a plan is judged by ([`Measured`]), and under limits
/// `time_law` gives a group path's time-optimal law (`None`: no law meets the limits).
///
/// The γ family is planned last: once the waypoint plan is safe, a γ candidate stops
/// as soon as one of its agents' paths is long enough that its speed figure must lose
/// to the waypoints' by more than the tie ([`outpace_length`]); it could not be chosen.
/// `plan_one` takes that length (`None`: track every candidate to the end).
pub fn choose_family<T, const D: usize>(
    choice: &FamilyChoice,
    plan_one: impl Fn(PathFamily, Option<f64>) -> Result<T, HomotopyError>,
    measure: impl Fn(&T) -> Measured<'_, D>,
    time_law: impl Fn(&HermitePath<D>) -> Option<TimedLaw>,
) -> Result<(T, Vec<FamilyFigures>, Option<TimedLaw>), HomotopyError> {
    let potential = PathFamily::Potential(PotentialSettings {
        radius: choice.radius,
        ..Default::default()
    });
    let mut families = vec![(FamilyName::Waypoints, PathFamily::Waypoints { legs: None })];
    // The potential flow is tried where it works (see POTENTIAL_MAX_AGENTS).
    if choice.agents <= POTENTIAL_MAX_AGENTS {
        families.push((FamilyName::Potential, potential));
    }
    families.push((FamilyName::Gamma, PathFamily::Gamma));
    let mut planned: Vec<(T, FamilyFigures, Option<TimedLaw>)> = Vec::new();
    let mut figures: Vec<FamilyFigures> = Vec::new();
    let mut errors = Vec::new();
    for (name, path) in families {
        let outpace = match path {
            PathFamily::Gamma => planned
                .iter()
                .find(|(_, f, _)| f.family == FamilyName::Waypoints && f.safe)
                .and_then(|(_, f, _)| f.speed_figure)
                .and_then(|figure| outpace_length(choice, figure)),
            _ => None,
        };
        match plan_one(path, outpace) {
            Ok(p) => {
                let (group, separation, length, (stopped, tried)) = measure(&p);
                let law = match choice.limits {
                    Some(_) => time_law(group),
                    None => None,
                };
                let speed_figure = match &law {
                    Some((law, _)) => Some(law.duration()),
                    None if choice.limits.is_some() => None,
                    None => Some(motion_bounds(group, choice.time_law).1.bound),
                };
                let f = FamilyFigures {
                    family: name,
                    separation: Some(separation),
                    safe: separation > 2.0 * choice.radius && separation > 0.0,
                    speed_figure,
                    length: Some(length),
                    failure: None,
                    chosen: false,
                    stopped_early: outpace
                        .filter(|_| stopped > 0)
                        .map(|length| StoppedEarly { length, stopped, tried }),
                };
                planned.push((p, f, law));
            }
            Err(e) => {
                let stopped = match (&e, outpace) {
                    (HomotopyError::NoPath { candidates }, Some(length)) if stopped_early(candidates) > 0 => Some(StoppedEarly {
                        length,
                        stopped: stopped_early(candidates),
                        tried: candidates.len(),
                    }),
                    _ => None,
                };
                let failure = match &stopped {
                    Some(s) if s.stopped == s.tried => format!(
                        "every one of the {} candidates stopped early: each had an agent path longer than {:.4}, too long to beat the waypoints",
                        s.tried, s.length
                    ),
                    _ => e.to_string(),
                };
                figures.push(FamilyFigures {
                    family: name,
                    separation: None,
                    safe: false,
                    speed_figure: None,
                    length: None,
                    failure: Some(failure),
                    chosen: false,
                    stopped_early: stopped,
                });
                errors.push((name, e));
            }
        }
    }
    let better = |a: &FamilyFigures, b: &FamilyFigures| -> bool {
        // Safety, then speed, then length.
        if a.safe != b.safe {
            return a.safe;
        }
        if !a.safe {
            return a.separation > b.separation;
        }
        let (x, y) = (a.speed_figure.unwrap_or(f64::INFINITY), b.speed_figure.unwrap_or(f64::INFINITY));
        if (x - y).abs() > 0.01 * x.min(y) {
            return x < y;
        }
        a.length < b.length
    };
    // Compared in the order γ, waypoints, potential (γ is planned last, for its early
    // stop): a tie keeps the earlier.
    planned.sort_by_key(|(_, f, _)| f.family);
    let Some(best) = (0..planned.len()).reduce(|i, j| if better(&planned[j].1, &planned[i].1) { j } else { i }) else {
        // Every family failed: the first in the families' order speaks.
        errors.sort_by_key(|&(name, _)| name);
        return Err(errors.into_iter().next().expect("a family failed").1);
    };
    let mut chosen = None;
    for (i, (p, mut f, law)) in planned.into_iter().enumerate() {
        f.chosen = i == best;
        if i == best {
            chosen = Some((p, law));
        }
        figures.push(f);
    }
    figures.sort_by_key(|f| f.family);
    let (plan, law) = chosen.expect("the best exists");
    Ok((plan, figures, law))
}
