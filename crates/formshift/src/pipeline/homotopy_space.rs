//! The homotopy pipeline in space: the map onto the plane, the plane's plan lifted, and
//! among obstacles the bounding sphere's route or the compact travel formation.

use super::*;

/// A homotopy group whose disc's route is more than this times the straight line tries
/// a compact travel formation through a straighter passage too, and takes it if its
/// route is shorter by this factor again.
pub const TRAVEL_DETOUR_RATIO: f64 = 1.25;

/// A 3-D homotopy scenario planned, timed and verified.
#[derive(Clone, Debug)]
pub struct SpatialHomotopyOutcome {
    /// The planner's output: the map, the plane's plan and the paths in space.
    pub planned: SpatialPlan,
    /// The verifier's certified 3-D separation of the planned path (before timing: the
    /// same for any time law).
    pub space_separation: f64,
    /// The time law the plan runs with.
    pub law: TimeLaw,
    /// The time-optimal law's figures, under `[limits]`.
    pub timing: Option<TimingReport>,
    /// The verifier's report, in space.
    pub report: Report,
    /// The plan file.
    pub file: HomotopyPlanFile,
    /// Seconds the planner took (without the time law and the verification).
    pub planning_seconds: f64,
    /// With `path = "auto"`: each family's figures (separations in space), and which
    /// was chosen.
    pub families: Vec<FamilyFigures>,
    /// The group's bounding sphere, and among obstacles its gap along the straight way.
    pub sphere: spatial::BoundingSphere,
    /// The sphere's route among obstacles, when the straight way may touch one.
    pub route: Option<homotopy::space_route::SpaceRoute>,
    /// Why no route was found, when one was needed (the straight plan was verified).
    pub route_failure: Option<homotopy::space_route::NoSpaceRoute>,
    /// The compact travel formation, when the group's sphere had no route or a long one
    /// (`route` is then the travelling disc's).
    pub travel: Option<homotopy::space_travel::SpaceTravel>,
}

/// One family of a homotopy scenario in space: its map chosen, planned in the plane
/// and lifted, with the certified separation in space. `outpace` is the early stop's
/// length in space ([`choice::outpace_length`]): an agent's path in space is at least its
/// root's over σ_max of the map's top rows (the root is z = M_top x, so
/// |z′| ≤ σ_max |x′|), so in the plane the length is the one in space over the map's
/// separation factor, 1/σ_max.
pub(super) fn plan_in_space(
    scenario: &SpatialHomotopyScenario,
    options: &HomotopyOptions,
    path: PathFamily,
    outpace: Option<f64>,
) -> Result<(SpatialPlan, f64), HomotopyError> {
    let chosen = spatial::projection_for_family(scenario.projection, &scenario.start, &scenario.goal, path)?;
    let outpace_length = outpace.map(|l| l / chosen.projection.separation_factor());
    let p = spatial::plan_with(
        &scenario.start,
        &scenario.goal,
        chosen,
        &HomotopyOptions {
            path,
            outpace_length,
            ..options.clone()
        },
    )?;
    let separation = crate::verify::path_separation(&p.path).map_or(f64::INFINITY, |s| s.min);
    Ok((p, separation))
}

/// What the choice judges a family in space by (see [`choice::choose_family`]).
pub(super) fn measure_in_space((p, separation): &(SpatialPlan, f64)) -> choice::Measured<'_, 3> {
    let candidates = &p.plane.candidates;
    (
        &p.path,
        *separation,
        p.path.total_arc_length(),
        (choice::stopped_early(candidates), candidates.len()),
    )
}

/// [`run`] for a homotopy scenario in space: the map chosen, every family (with
/// `path = "auto"`) planned in the plane, lifted, and judged by its certified separation
/// in space; then timed and verified in space like any plan.
pub fn plan_homotopy3(scenario: &SpatialHomotopyScenario, progress: &dyn Fn(Stage)) -> Result<SpatialHomotopyOutcome, PipelineError> {
    progress(Stage::Planning);
    let started = std::time::Instant::now();
    let options = scenario.homotopy.options();
    let plan_one = |path: PathFamily, outpace: Option<f64>| plan_in_space(scenario, &options, path, outpace);
    let ((mut planned, mut space_separation), families, mut law) = match options.path {
        PathFamily::Auto => {
            let choice = family_choice(scenario.start.len(), scenario.radius, &scenario.time_law, scenario.limits.as_ref());
            choice::choose_family(&choice, plan_one, measure_in_space, |group| {
                timed(group, &scenario.time_law, scenario.limits.as_ref(), progress).ok()
            })?
        }
        family => (plan_one(family, None)?, Vec::new(), None),
    };
    let sphere = spatial::bounding_sphere(
        &planned.path,
        &scenario.start,
        &scenario.goal,
        &scenario.obstacles,
        scenario.radius + scenario.clearance,
    );
    let among = among_obstacles_in_space(scenario, &mut planned, &sphere);
    if among.replanned {
        // Routed or gathered: the law is found again, and a travel plan is a new plan.
        law = None;
        if among.travel.is_some() {
            space_separation = crate::verify::path_separation(&planned.path).map_or(f64::INFINITY, |s| s.min);
        }
    }
    let SpaceObstacles {
        route,
        route_failure,
        travel,
        ..
    } = among;
    let planning_seconds = started.elapsed().as_secs_f64();
    let judged = Judged::new(
        (&scenario.time_law, scenario.limits.as_ref()),
        scenario.radius,
        Some(scenario.goal.clone()),
        (&scenario.obstacles, scenario.clearance),
    );
    let (law, timing, report) = time_and_verify_path(&planned.path, law, judged, progress)?;
    // A travel plan's plane holds the points about their centroids.
    let projection = &planned.projection.projection;
    let (plane_start, plane_goal) = match &travel {
        Some(_) => (
            homotopy::spatial::mapped_about(projection, &scenario.start, &sphere.from),
            homotopy::spatial::mapped_about(projection, &scenario.goal, &sphere.to),
        ),
        None => (
            spatial::mapped(projection, &scenario.start),
            spatial::mapped(projection, &scenario.goal),
        ),
    };
    let plane_scenario = scenario.in_plane(plane_start, plane_goal, law.clone());
    let mut parts = homotopy_plan_parts(&plane_scenario, &planned.plane, &law, timing.clone(), &report);
    parts.dimension = 3;
    parts.spatial = Some(crate::plan::sections::SpatialSection {
        projection: planned.projection.projection,
        start: scenario.start.clone(),
        goal: scenario.goal.clone(),
        separation_factor: planned.projection.projection.separation_factor(),
        mapped_closest: planned.projection.closest,
        plane_separation: planned.plane_separation,
        implied_separation: planned.implied_separation,
        space_separation,
        sphere: Some((&sphere).into()),
        route: route.clone(),
        travel: travel.as_ref().map(Into::into),
    });
    let file = HomotopyPlanFile::try_new(parts)?;
    Ok(SpatialHomotopyOutcome {
        planned,
        space_separation,
        law,
        timing,
        report,
        file,
        planning_seconds,
        families,
        sphere,
        route,
        route_failure,
        travel,
    })
}

/// What the obstacles in space did to a 3-D homotopy plan.
#[derive(Default)]
pub(super) struct SpaceObstacles {
    /// The plan changed (routed or gathered): its law must be found again.
    replanned: bool,
    /// The sphere's route (or, with `travel`, the travelling disc's).
    route: Option<homotopy::space_route::SpaceRoute>,
    /// Why no route was found, when one was needed.
    route_failure: Option<homotopy::space_route::NoSpaceRoute>,
    /// The flat travel formation, when the group gathered.
    travel: Option<homotopy::space_travel::SpaceTravel>,
}

/// The obstacles in space: the plan as it is where the sphere (or else every agent)
/// clears them on the straight way; else moved onto the sphere's route, or replaced by
/// the flat travel formation; with neither, the reason.
pub(super) fn among_obstacles_in_space(
    scenario: &SpatialHomotopyScenario,
    planned: &mut SpatialPlan,
    sphere: &spatial::BoundingSphere,
) -> SpaceObstacles {
    // A sphere that may touch an obstacle on the straight way travels round them; the
    // group follows (its law is found again). With no way for it (or only a long one)
    // the group gathers into a flat travel formation whose smaller sphere travels. With
    // neither, the straight plan goes to the verifier, which checks every agent.
    let mut out = SpaceObstacles::default();
    // The sphere is a sufficient test: agents that clear every obstacle on the straight
    // way themselves (the verifier's certified clearance) take it.
    let agents_clear = |path: &HermitePath<3>| {
        crate::verify::path_clearance(path, &scenario.obstacles, scenario.radius)
            .is_some_and(|c| c.min >= scenario.clearance && c.min > 0.0)
    };
    let straight_gap = sphere.straight_gap.filter(|(gap, _)| *gap <= 0.0 && !agents_clear(&planned.path));
    let Some((gap, _)) = straight_gap else {
        return out;
    };
    let need = sphere.tight_radius + scenario.radius + scenario.clearance;
    let chosen = planned.projection;
    let gather = |forced_by: String| {
        homotopy::space_travel::plan_space_travel(
            &scenario.start,
            &scenario.goal,
            &chosen,
            &scenario.obstacles,
            (scenario.radius, scenario.clearance),
            forced_by,
        )
    };
    let gathered = match homotopy::space_route::plan_route(sphere.from, sphere.to, &scenario.obstacles, need, 0) {
        Ok(r) => {
            // A long way round for the whole group: the travel formation's sphere may
            // take a much straighter one; only a much shorter way is worth it.
            let shorter = if r.length > TRAVEL_DETOUR_RATIO * r.straight_length {
                gather(format!(
                    "the whole group's sphere (radius {:.6}) goes {:.6} round where the straight way is {:.6}",
                    sphere.tight_radius, r.length, r.straight_length
                ))
                .ok()
                .filter(|t| t.route.length * TRAVEL_DETOUR_RATIO < r.length)
            } else {
                None
            };
            if shorter.is_none() {
                let path = spatial::lift_path(
                    &planned.projection.projection,
                    &planned.plane.path,
                    &scenario.start,
                    &scenario.goal,
                    &planned.plane.goal_of,
                    Some(&r),
                    None,
                );
                if let Some(path) = path {
                    planned.path = path;
                    out.route = Some(r);
                    out.replanned = true;
                }
            }
            shorter
        }
        Err(reason) => {
            let why = format!("{reason} (the straight way's gap bound is {gap:.6})");
            match gather(format!(
                "the whole group's sphere (radius {:.6}) has no route: {why}",
                sphere.tight_radius
            )) {
                Ok(t) => Some(t),
                Err(failed) => {
                    let widest = homotopy::space_travel::widest_sphere(sphere.from, sphere.to, &scenario.obstacles, need);
                    out.route_failure = Some(homotopy::space_route::NoSpaceRoute {
                            sphere: sphere.tight_radius,
                            need,
                            obstacles: scenario.obstacles.len(),
                            reason: format!(
                                "{why}; gathered into a flat travel formation: {}; a centre keeping {widest:.6} from every obstacle has a route, so the narrowest passage on the best way is about {:.6} wide",
                                failed.reason,
                                2.0 * widest
                            ),
                        });
                    None
                }
            }
        }
    };
    if let Some(t) = gathered {
        *planned = t.planned;
        out.route = Some(t.route);
        out.travel = Some(t.travel);
        out.replanned = true;
    }
    out
}
