//! The homotopy plan file: every agent's path in the plane (or in the plane of the 3-D
//! map), with the shared data an agent needs to compute its own.

use crate::sections::{BoundingDisc, HomotopySection, SpatialSection, WaypointsSection, MAX_CORNERS, MAX_LEGS, MAX_SAMPLES_PER_LEG};
use crate::{bad, bad_data, check_numbers, check_radius, parse, Header, PlanError, Summary};
use formshift_motion::geometry::{centroid, diameter};
use formshift_motion::lift::{lift_path, mapped, mapped_about};
use formshift_motion::path::{HermitePath, MAX_COORDINATE};
use formshift_motion::route::Detour;
use formshift_motion::timing::optimal::TimingReport;
use formshift_motion::timing::TimeLaw;
use serde::{Deserialize, Serialize};

/// The parts of a homotopy plan file as the pipeline fills them in or a reader finds
/// them, unchecked: [`HomotopyPlanFile::try_new`] checks them.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HomotopyPlanParts {
    /// Always [`crate::PLAN_FORMAT`].
    pub format: String,
    /// [`crate::PLAN_VERSION`] when written by this version.
    pub version: u32,
    /// Scenario name.
    pub name: String,
    /// Always "homotopy".
    pub method: String,
    /// 2 (the plane) or 3 (space, with a `spatial` section).
    pub dimension: usize,
    /// Time law with duration.
    pub time_law: TimeLaw,
    /// Agent radius the plan was checked for.
    pub radius: f64,
    /// Start positions in agent order (in 3-D: the mapped points ℓ + i m).
    pub start: Vec<[f64; 2]>,
    /// Goal set (in 3-D: the mapped points).
    pub goal: Vec<[f64; 2]>,
    /// Goal index reached by each agent.
    pub goal_of: Vec<usize>,
    /// Homotopy data of a path bent by γ.
    pub homotopy: Option<HomotopySection>,
    /// The shared formations of a path through intermediate formations (instead of
    /// `homotopy`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<WaypointsSection>,
    /// The map onto the plane and the points in space (3-D plans only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spatial: Option<SpatialSection>,
    /// The group's route among obstacles: every agent adds it to its own path (absent:
    /// the straight line between the frame's ends).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detour: Option<Detour>,
    /// The bounding disc about the group's frame (and, with obstacles, its route).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disc: Option<BoundingDisc>,
    /// Every agent's path in s (in 3-D: in the plane of the map).
    pub path: HermitePath<2>,
    /// The time-optimal law's figures, when `[limits]` were given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timing: Option<TimingReport>,
    /// The verifier's report at planning time.
    pub summary: Summary,
}

/// A homotopy plan file: a value that exists is consistent (see
/// [`HomotopyPlanFile::try_new`]). Its parts are read through `Deref`; it cannot be
/// changed in place.
#[derive(Clone, Debug, PartialEq)]
pub struct HomotopyPlanFile(HomotopyPlanParts);

plan_file!(HomotopyPlanFile, HomotopyPlanParts);

impl HomotopyPlanFile {
    /// Parses and checks a homotopy plan file.
    pub fn from_json(text: &str) -> Result<HomotopyPlanFile, PlanError> {
        Header::of(text)?.check()?;
        parse(text).and_then(HomotopyPlanFile::try_new)
    }

    /// A homotopy plan file, if its parts are consistent: method "homotopy" in 2-D (or
    /// in 3-D with its spatial section), a finite radius ≥ 0, finite start and goal
    /// points within the coordinates' range, an assignment that is a permutation, a path
    /// of as many agents that starts at the start points and ends at each agent's goal
    /// point, and homotopy or waypoint data that match the path's knots (the path and
    /// the time law check themselves).
    pub fn try_new(parts: HomotopyPlanParts) -> Result<Self, PlanError> {
        check_numbers(&parts)?;
        parts.check_kind()?;
        check_radius(parts.radius)?;
        if let Some(space) = &parts.spatial {
            parts.check_spatial(space)?;
        }
        parts.check_points()?;
        parts.check_path_ends()?;
        if let Some(d) = &parts.detour {
            d.check().map_err(bad_data("detour"))?;
            if d.knots() != parts.path.knots() {
                return Err(bad(
                    "detour.path_knots",
                    "with the route's knots they must give the path's knots".into(),
                ));
            }
        }
        if let Some(chain) = &parts.waypoints {
            parts.check_waypoints(chain)?;
        }
        if let Some(h) = &parts.homotopy {
            parts.check_homotopy(h)?;
        }
        Ok(HomotopyPlanFile(parts))
    }
}

/// A point with a coordinate that is not a finite number within the readers' range.
fn out_of_range<const D: usize>(p: &[f64; D]) -> bool {
    p.iter().any(|x| !(x.abs() <= MAX_COORDINATE))
}

impl HomotopyPlanParts {
    /// The method, and a spatial section exactly in 3-D.
    fn check_kind(&self) -> Result<(), PlanError> {
        if self.method != "homotopy" {
            return Err(bad("method", format!("\"{}\" is not a homotopy plan's method", self.method)));
        }
        match (self.dimension, &self.spatial) {
            (2, None) | (3, Some(_)) => Ok(()),
            (2, Some(_)) => Err(bad("spatial", "a 2-D homotopy plan has no spatial section".into())),
            (3, None) => Err(bad("spatial", "a 3-D homotopy plan needs its spatial section".into())),
            (d, _) => Err(bad("dimension", format!("must be 2 or 3 for a homotopy plan, got {d}"))),
        }
    }

    /// The map, the points in space against the plan's mapped points, the travel
    /// formation and the route in space.
    fn check_spatial(&self, space: &SpatialSection) -> Result<(), PlanError> {
        space.projection.check().map_err(bad_data("spatial.projection"))?;
        // A travel plan's plane holds the points about their centroids.
        let frame = space.travel_frame();
        let centres = frame.map_or(([0.0; 3], [0.0; 3]), |f| (f.from, f.to));
        for (key, points, plane, centre) in [
            ("spatial.start", &space.start, &self.start, centres.0),
            ("spatial.goal", &space.goal, &self.goal, centres.1),
        ] {
            if points.len() != plane.len() {
                return Err(bad(key, format!("has {} points for {} mapped ones", points.len(), plane.len())));
            }
            if let Some(i) = points.iter().position(out_of_range) {
                return Err(bad(
                    &format!("{key}[{i}]"),
                    format!("{:?} is not a finite number within ±{MAX_COORDINATE:e}", points[i]),
                ));
            }
            let sent = match frame {
                Some(_) => mapped_about(&space.projection, points, &centre),
                None => mapped(&space.projection, points),
            };
            if let Some(i) = sent.iter().zip(plane.iter()).position(|(p, q)| p != q) {
                let about = if frame.is_some() { " about its centroid" } else { "" };
                return Err(bad(
                    &format!("{key}[{i}]"),
                    format!("the map sends it{about} to {:?}, but the plan's point is {:?}", sent[i], plane[i]),
                ));
            }
        }
        if let Some(travel) = &space.travel {
            travel.check().map_err(bad_data("spatial.travel"))?;
            let Some(route) = &space.route else {
                return Err(bad("spatial.route", "a travel plan needs the travelling disc's route".into()));
            };
            let (p, k, last) = (&route.points, &route.knots, route.points.len().saturating_sub(1));
            let rests = last >= 3
                && k.len() == p.len()
                && p[0] == p[1]
                && p[last] == p[last - 1]
                && k[1] == travel.window[0]
                && k[last - 1] == travel.window[1];
            if !rests {
                return Err(bad(
                    "spatial.route",
                    "a travel plan's route must rest at the start's centroid until the travel window and at the goal's after it".into(),
                ));
            }
        }
        if self.detour.is_some() {
            return Err(bad("detour", "a 3-D homotopy plan has no route in the plane".into()));
        }
        if let Some(route) = &space.route {
            route
                .check(&centroid(&space.start), &centroid(&space.goal))
                .map_err(bad_data("spatial.route"))?;
            if route.points.len() > MAX_CORNERS {
                return Err(bad(
                    "spatial.route",
                    format!("has {} corners, at most {MAX_CORNERS}", route.points.len()),
                ));
            }
        }
        Ok(())
    }

    /// At least one agent, finite points in range, and an assignment that is a
    /// permutation.
    fn check_points(&self) -> Result<(), PlanError> {
        let n = self.start.len();
        if n == 0 {
            return Err(bad("start", "needs at least one agent".into()));
        }
        for (key, points) in [("start", &self.start), ("goal", &self.goal)] {
            if let Some(i) = points.iter().position(out_of_range) {
                return Err(bad(
                    &format!("{key}[{i}]"),
                    format!("{:?} is not a finite number within ±{MAX_COORDINATE:e}", points[i]),
                ));
            }
        }
        if self.goal.len() != n || self.goal_of.len() != n {
            return Err(bad(
                "goal",
                format!(
                    "{} goal points and {} assignments for {n} agents",
                    self.goal.len(),
                    self.goal_of.len()
                ),
            ));
        }
        let mut taken = vec![false; n];
        for (agent, &g) in self.goal_of.iter().enumerate() {
            if g >= n || std::mem::replace(&mut taken[g], true) {
                return Err(bad(
                    &format!("goal_of[{agent}]"),
                    format!("is {g}: every agent needs its own goal point among the {n}"),
                ));
            }
        }
        Ok(())
    }

    /// A path of the plan's agents from the start points to each agent's goal point.
    fn check_path_ends(&self) -> Result<(), PlanError> {
        let (p, n) = (&self.path, self.start.len());
        if p.agents() != n {
            return Err(bad("path.agents", format!("is {}, but the plan has {n} agents", p.agents())));
        }
        let last = (p.knots().len() - 1) * n;
        for j in 0..n {
            let (from, to) = (p.positions()[j], p.positions()[last + j]);
            if from != self.start[j] || to != self.goal[self.goal_of[j]] {
                return Err(bad(
                    "path.positions",
                    format!(
                        "agent {j}: the path must start at start[{j}] and end at its goal goal[{}]",
                        self.goal_of[j]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The waypoint chain: its formations and legs against the plan's points and knots.
    fn check_waypoints(&self, c: &WaypointsSection) -> Result<(), PlanError> {
        let n = self.start.len();
        if self.homotopy.is_some() {
            return Err(bad(
                "waypoints",
                "a plan has either a homotopy section or waypoints, not both".into(),
            ));
        }
        let k = c.legs.len();
        if k == 0 || k > MAX_LEGS || c.formations.len() != k + 1 {
            return Err(bad(
                "waypoints.formations",
                format!(
                    "{} formations for {k} legs: needs one more than the legs, 1 to {MAX_LEGS} legs",
                    c.formations.len(),
                ),
            ));
        }
        let own = self.deformation_knots().len();
        if c.samples_per_leg == 0 || c.samples_per_leg > MAX_SAMPLES_PER_LEG || own != k * c.samples_per_leg + 1 {
            return Err(bad(
                "waypoints.samples_per_leg",
                format!(
                    "is {}: 1 to {MAX_SAMPLES_PER_LEG}, and the path's {own} knots must be legs × samples + 1",
                    c.samples_per_leg
                ),
            ));
        }
        for (i, f) in c.formations.iter().enumerate() {
            if f.len() != n || f.iter().any(out_of_range) {
                return Err(bad(
                    &format!("waypoints.formations[{i}]"),
                    format!("needs {n} points of finite coordinates within ±{MAX_COORDINATE:e}"),
                ));
            }
        }
        if !(self.same_formation(&c.formations[0], &self.start, true) && self.same_formation(&c.formations[k], &self.goal, false)) {
            return Err(bad(
                "waypoints.formations",
                "must begin with the start formation and end with the goal set".into(),
            ));
        }
        for (i, leg) in c.legs.iter().enumerate() {
            let finite = leg.window.iter().all(|x| x.is_finite()) && leg.window[1] > leg.window[0];
            let norm = leg.normalisation;
            if !(finite && norm.scale > 0.0 && norm.scale.is_finite()) || norm.center.iter().any(|x| !x.is_finite()) {
                return Err(bad(
                    &format!("waypoints.legs[{i}]"),
                    "needs a finite increasing window and a finite positive scale".into(),
                ));
            }
        }
        Ok(())
    }

    /// Whether a chain's end formation is the plan's `world` points: exactly, or, for a
    /// travel formation's chain (relative to the frame, which starts and ends at the
    /// route's ends), up to the rounding of the frame's sum.
    fn same_formation(&self, formation: &[[f64; 2]], world: &[[f64; 2]], at_start: bool) -> bool {
        let centre = match &self.detour {
            Some(d) if d.relative => {
                if at_start {
                    d.route.from()
                } else {
                    d.route.to()
                }
            }
            _ => [0.0; 2],
        };
        let scale = diameter(&self.start).max(diameter(&self.goal)).max(1.0);
        formation.len() == world.len()
            && formation.iter().zip(world).all(|(p, q)| {
                let e = (p[0] + centre[0] - q[0]).hypot(p[1] + centre[1] - q[1]);
                if centre == [0.0; 2] {
                    e == 0.0
                } else {
                    e <= 1e-9 * (scale + centre[0].hypot(centre[1]))
                }
            })
    }

    /// The homotopy section: its knots against the path's, finite figures, γ ≠ 0.
    fn check_homotopy(&self, h: &HomotopySection) -> Result<(), PlanError> {
        let k = h.mu_knots.len();
        if h.speed_factors.len() != k {
            return Err(bad(
                "homotopy.speed_factors",
                format!("has {} entries; needs one per μ knot ({k})", h.speed_factors.len()),
            ));
        }
        let own = self.deformation_knots().len();
        if k < 1 || (own != k + 2 && own != 2) {
            return Err(bad(
                "homotopy.mu_knots",
                format!("has {k} knots; the path's {own} σ knots are 0, one per μ knot, 1"),
            ));
        }
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !finite(&h.mu_knots) || h.mu_knots.windows(2).any(|w| !(w[1] > w[0])) {
            return Err(bad("homotopy.mu_knots", "must be finite and increase strictly".into()));
        }
        if !finite(&h.speed_factors) || h.speed_factors.iter().any(|&x| !(x >= 0.0)) {
            return Err(bad("homotopy.speed_factors", "must be finite numbers ≥ 0".into()));
        }
        let g = h.gamma;
        if !(finite(&g) && g[0].hypot(g[1]) > 0.0) {
            return Err(bad(
                "homotopy.gamma",
                format!("must be two finite numbers, not both zero; got {g:?}"),
            ));
        }
        let norm = h.normalisation;
        if !(finite(&norm.center) && norm.scale.is_finite() && norm.scale > 0.0) {
            return Err(bad(
                "homotopy.normalisation",
                "needs a finite centre and a positive finite scale".into(),
            ));
        }
        if let Some(t) = h.translation {
            if !(finite(&t.from) && finite(&t.to)) {
                return Err(bad("homotopy.translation", "must be finite".into()));
            }
        }
        Ok(())
    }

    /// Every agent's path in space for a 3-D plan: the plane's path lifted by the map
    /// (`None` for a plan in the plane).
    pub fn space_path(&self) -> Option<HermitePath<3>> {
        let space = self.spatial.as_ref()?;
        lift_path(
            &space.projection,
            &self.path,
            &space.start,
            &space.goal,
            &self.goal_of,
            space.route.as_ref(),
            space.travel_frame().as_ref(),
        )
    }

    /// The knots of the deformation: the path's, without those a detour added.
    pub fn deformation_knots(&self) -> &[f64] {
        self.detour.as_ref().map_or(self.path.knots(), |d| &d.path_knots)
    }
}
