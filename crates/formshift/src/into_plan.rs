//! The planners' output as the plan file's own sections, and back where an agent needs
//! the planner's type: the one place where planner types meet the file's, so that a
//! planner's change shows here as a compile error instead of a silent format change.

use crate::continuum::{self, boxes};
use crate::homotopy::{self, obstacles, space_travel, spatial};
use crate::lines;
use crate::plan::{self, sections};

impl From<homotopy::Normalisation> for sections::Normalisation {
    fn from(n: homotopy::Normalisation) -> Self {
        sections::Normalisation {
            center: n.center,
            scale: n.scale,
        }
    }
}

impl From<sections::Normalisation> for homotopy::Normalisation {
    fn from(n: sections::Normalisation) -> Self {
        homotopy::Normalisation {
            center: n.center,
            scale: n.scale,
        }
    }
}

impl From<homotopy::GroupTranslation> for sections::GroupTranslation {
    fn from(t: homotopy::GroupTranslation) -> Self {
        sections::GroupTranslation { from: t.from, to: t.to }
    }
}

impl From<sections::GroupTranslation> for homotopy::GroupTranslation {
    fn from(t: sections::GroupTranslation) -> Self {
        homotopy::GroupTranslation { from: t.from, to: t.to }
    }
}

impl From<homotopy::Tracking> for sections::Tracking {
    fn from(t: homotopy::Tracking) -> Self {
        match t {
            homotopy::Tracking::Joint => sections::Tracking::Joint,
            homotopy::Tracking::PerRoot => sections::Tracking::PerRoot,
        }
    }
}

impl From<sections::Tracking> for homotopy::Tracking {
    fn from(t: sections::Tracking) -> Self {
        match t {
            sections::Tracking::Joint => homotopy::Tracking::Joint,
            sections::Tracking::PerRoot => homotopy::Tracking::PerRoot,
        }
    }
}

impl From<&homotopy::Candidate> for sections::Candidate {
    fn from(c: &homotopy::Candidate) -> Self {
        sections::Candidate {
            angle: c.angle,
            gamma: c.gamma,
            // A single agent has no pair: its separation (∞) is written as no figure.
            separation: c.separation.filter(|s| s.is_finite()),
            knot_separation: c.knot_separation,
            length: c.length,
            knots: c.knots,
            failure: c.failure.as_ref().map(ToString::to_string),
        }
    }
}

impl From<&homotopy::CrossingReport> for sections::Crossing {
    fn from(c: &homotopy::CrossingReport) -> Self {
        sections::Crossing {
            s: c.s,
            at: c.at,
            on_path: c.on_path,
            mu: c.mu,
        }
    }
}

impl From<&homotopy::SharedChain> for sections::WaypointsSection {
    fn from(c: &homotopy::SharedChain) -> Self {
        sections::WaypointsSection {
            formations: c.formations.clone(),
            legs: c
                .legs
                .iter()
                .map(|leg| sections::WaypointLeg {
                    normalisation: leg.normalisation.into(),
                    window: leg.window,
                })
                .collect(),
            samples_per_leg: c.samples_per_leg,
        }
    }
}

/// The homotopy section of a plan bent by γ.
pub(crate) fn homotopy_section(planned: &homotopy::HomotopyPlan) -> sections::HomotopySection {
    let shared = &planned.shared;
    sections::HomotopySection {
        gamma: shared.gamma,
        normalisation: shared.normalisation.into(),
        mu_knots: shared.mu_knots.clone(),
        speed_factors: shared.speed_factors.clone(),
        translation: shared.translation.map(Into::into),
        tracking: shared.tracking.into(),
        chosen: (&planned.chosen).into(),
        straight: planned.straight.as_ref().map(Into::into),
        candidates: planned.candidates.iter().map(Into::into).collect(),
        straight_crossings: planned.straight_crossings.as_ref().map(|c| c.iter().map(Into::into).collect()),
    }
}

impl From<&crate::route::RouteReport> for sections::RouteReport {
    fn from(r: &crate::route::RouteReport) -> Self {
        sections::RouteReport {
            disc_radius: r.disc_radius,
            route_length: r.route_length,
            straight_length: r.straight_length,
            waypoints: r.waypoints.clone(),
        }
    }
}

impl From<&obstacles::BoundingDisc> for sections::BoundingDisc {
    fn from(d: &obstacles::BoundingDisc) -> Self {
        sections::BoundingDisc {
            fujiwara_radius: d.fujiwara_radius,
            tight_radius: d.tight_radius,
            tight_radius_attained: d.tight_radius_attained,
            route: d.route.as_ref().map(Into::into),
            travel: d.travel.as_ref().map(|t| sections::DiscTravel {
                forced_by: t.forced_by.clone(),
                spacing: t.spacing,
                radius: t.radius,
                start_radius: t.start_radius,
                goal_radius: t.goal_radius,
            }),
        }
    }
}

impl From<&spatial::BoundingSphere> for sections::BoundingSphere {
    fn from(s: &spatial::BoundingSphere) -> Self {
        sections::BoundingSphere {
            tight_radius: s.tight_radius,
            tight_radius_attained: s.tight_radius_attained,
            from: s.from,
            to: s.to,
            straight_gap: s.straight_gap,
        }
    }
}

impl From<&space_travel::SpaceTravel> for sections::SpaceTravel {
    fn from(t: &space_travel::SpaceTravel) -> Self {
        sections::SpaceTravel {
            forced_by: t.forced_by.clone(),
            spacing: t.spacing,
            radius: t.radius,
            start_radius: t.start_radius,
            goal_radius: t.goal_radius,
            window: t.window,
        }
    }
}

impl From<continuum::Attained> for plan::Attained {
    fn from(a: continuum::Attained) -> Self {
        plan::Attained {
            value: a.value,
            at_s: a.at_s,
            at_t: a.at_t,
        }
    }
}

impl From<&continuum::Certificates> for plan::Certificates {
    fn from(c: &continuum::Certificates) -> Self {
        plan::Certificates {
            det_min: c.det_min.into(),
            sigma_min: c.sigma_min.into(),
            start_min_distance: c.start_min_distance,
            min_distance: c.min_distance.map(|d| plan::ClosestApproach {
                value: d.value,
                at_t: d.at_t,
                agents: d.agents,
            }),
            radius_bound: c.radius_bound,
            radius_exact: c.radius_exact,
            hull_vertices: c.hull_vertices,
            candidate_pairs: c.candidate_pairs,
        }
    }
}

impl From<&continuum::QuadraticReport> for plan::QuadraticReport {
    fn from(q: &continuum::QuadraticReport) -> Self {
        plan::QuadraticReport {
            family: q.family,
            accel_bound: q.accel_bound,
            coefficient: q.coefficient,
            duration: q.duration,
            admissible: q.admissible.clone(),
            largest_duration: q.largest_duration,
            det_roots: q.det_roots,
            max_accel: q.max_accel,
        }
    }
}

impl From<&boxes::BoxReport> for plan::BoxReport {
    fn from(b: &boxes::BoxReport) -> Self {
        plan::BoxReport {
            source: b.source.clone(),
            reference_sides: b.reference_sides.clone(),
            poses: b
                .poses
                .iter()
                .map(|p| plan::PoseReport {
                    s: p.s,
                    center: p.center.clone(),
                    angle_deg: p.angle_deg,
                    sides: p.sides.clone(),
                    measure: p.measure,
                })
                .collect(),
            box_clearance: b.box_clearance,
            roadmap: b.roadmap.as_ref().map(|r| plan::RoadmapReport {
                options: plan::RoadmapSettings {
                    samples: r.options.samples,
                    seed: r.options.seed,
                    neighbours: r.options.neighbours,
                },
                poses: r.poses,
                legs_checked: r.legs_checked,
                legs_blocked: r.legs_blocked,
                route_poses: r.route_poses,
            }),
            smallest_width: b.smallest_width,
        }
    }
}

impl From<lines::Assignment> for plan::Assignment {
    fn from(a: lines::Assignment) -> Self {
        match a {
            lines::Assignment::Optimal => plan::Assignment::Optimal,
            lines::Assignment::Labelled => plan::Assignment::Labelled,
        }
    }
}

impl From<plan::Assignment> for lines::Assignment {
    fn from(a: plan::Assignment) -> Self {
        match a {
            plan::Assignment::Optimal => lines::Assignment::Optimal,
            plan::Assignment::Labelled => lines::Assignment::Labelled,
        }
    }
}

impl From<lines::CaptCondition> for plan::CaptCondition {
    fn from(c: lines::CaptCondition) -> Self {
        plan::CaptCondition {
            spacing: c.spacing,
            needed: c.needed,
            holds: c.holds,
        }
    }
}

impl From<lines::LinesClosest> for plan::LinesClosest {
    fn from(c: lines::LinesClosest) -> Self {
        plan::LinesClosest {
            distance: c.distance,
            agents: c.agents,
            s: c.s,
        }
    }
}
