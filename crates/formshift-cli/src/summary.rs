//! The printed summaries of plans and verifier reports.

use formshift::continuum::{self, ContinuumPlan};
use formshift::homotopy::{self, HomotopyPlan};
use formshift::lines::{Assignment, LinesPlan};
use formshift::scenario::{number, ContinuumScenario, ContinuumSetup, HomotopyScenario, LinesScenario};
use formshift::timing::optimal;
use formshift::verify::Report;
use std::path::Path;

pub(crate) fn fmt_vec(v: &[f64]) -> String {
    format!("({})", v.iter().map(|x| format!("{:.6}", Num(*x))).collect::<Vec<_>>().join(", "))
}

/// The path families compared by `path = "auto"`, and the one chosen.
pub(crate) fn print_families(families: &[formshift::pipeline::FamilyFigures], limits: bool) {
    if families.is_empty() {
        return;
    }
    let speed = if limits {
        "fastest duration under the limits"
    } else {
        "peak acceleration"
    };
    println!("  path families (auto: safe for the radius first, then the {speed}, then the shorter path):");
    for f in families {
        match &f.failure {
            Some(reason) => println!("    {:<10} failed: {reason}", f.family),
            None => println!(
                "    {:<10} separation {}{}, {speed} {}, length {:.4}{}{}",
                f.family,
                separation_text(f.separation),
                if f.safe { "" } else { " (not safe for the radius)" },
                f.speed_figure.map_or("n/a".into(), |v| format!("{v:.4}")),
                f.length.unwrap_or(f64::NAN),
                f.stopped_early.as_ref().map_or(String::new(), |s| format!(
                    " ({} of {} angles stopped early: an agent path over {:.4} cannot win)",
                    s.stopped, s.tried, s.length
                )),
                if f.chosen { "  ← chosen" } else { "" }
            ),
        }
    }
}

/// The straight-line planner's summary: the assignment, the CAPT condition and the
/// exact closest approach.
pub(crate) fn print_lines_summary<const D: usize>(
    scenario: &LinesScenario,
    planned: &LinesPlan<D>,
    dimension: usize,
    seconds: f64,
    route: Option<&formshift::plan::sections::RouteReport>,
) {
    let n = planned.goal_of.len();
    println!(
        "formshift plan: {} ({}, straight lines, {dimension}-D, {:.3} s to plan)",
        scenario.name,
        count(n, "agent"),
        seconds
    );
    match planned.assignment {
        Assignment::Optimal => println!(
            "  assignment: optimal (least Σ‖start − goal‖² = {:.6}); every agent solves it again on board",
            planned.cost
        ),
        Assignment::Labelled => println!("  assignment: labelled (agent i to goal i; Σ‖start − goal‖² = {:.6})", planned.cost),
    }
    match route {
        Some(r) if r.route_length > r.straight_length => println!(
            "  {} obstacles, clearance {}: the disc about the group's centroid (radius {:.6} with the agents' size and the clearance) travels round them: route {:.6} long through {} turning points, the straight line {:.6}; every agent adds it to its own line",
            scenario.obstacles.len(),
            short(scenario.clearance),
            Num(r.disc_radius),
            Num(r.route_length),
            r.waypoints.len().saturating_sub(2),
            Num(r.straight_length)
        ),
        Some(r) => println!(
            "  {} obstacles, clearance {}: the disc about the group's centroid (radius {:.6}) passes them on the straight line",
            scenario.obstacles.len(),
            short(scenario.clearance),
            Num(r.disc_radius)
        ),
        None => {}
    }
    let frame = if route.is_some_and(|r| r.route_length > r.straight_length) {
        " in the group's moving frame"
    } else {
        ""
    };
    println!(
        "  total path length {:.6} (every agent on its straight line{frame})",
        planned.length
    );
    let c = &planned.capt;
    if scenario.radius > 0.0 || c.holds {
        let verdict = if c.holds {
            "holds: no two agents can come within 2R"
        } else if planned.assignment == Assignment::Labelled {
            "does not apply to a labelled assignment: the exact check below decides"
        } else {
            "does not hold: not guaranteed; the exact check below decides"
        };
        println!(
            "  CAPT condition: start and goal points {:.6} apart, 2√2·R = {:.6}: {verdict}",
            c.spacing, c.needed
        );
    }
    match &planned.closest {
        Some(x) => println!(
            "  exact closest approach {:.6} (agents {} and {} at s = {:.4}){}",
            x.distance,
            x.agents.0,
            x.agents.1,
            x.s,
            if scenario.radius > 0.0 {
                format!(", more than 2R = {}", number(2.0 * scenario.radius))
            } else {
                String::new()
            }
        ),
        None => println!("  one agent: no pair to keep apart"),
    }
}

pub(crate) fn print_continuum_summary<const D: usize>(
    scenario: &ContinuumScenario,
    setup: &ContinuumSetup<D>,
    planned: &ContinuumPlan<D>,
    boxes: Option<&formshift::continuum::boxes::BoxReport>,
    seconds: f64,
) {
    let n = setup.start.len();
    println!(
        "formshift plan: {} ({}, continuum, {D}-D, {:.3} s to plan)",
        scenario.name,
        count(n, "agent"),
        seconds
    );
    let rows: Vec<String> = planned.final_matrix.iter().map(|r| fmt_vec(r)).collect();
    println!(
        "  goal map Q_T = [{}], b_T = {}",
        rows.join(", "),
        fmt_vec(&planned.final_translation)
    );
    if let Some(r) = planned.fit_residual {
        println!("  fitted to the goal positions by least squares: largest residual {r:.3e}");
    }
    match &planned.map {
        continuum::AffineMap::Polar(p) => {
            let angle = formshift::geometry::matrix::frobenius(&p.generator) / std::f64::consts::SQRT_2;
            println!(
                "  polar path Q(s) = R(sθ) exp(s log S): rotation {:.6} rad, log-stretches {}, about the centroid {}",
                angle,
                fmt_vec(&p.stretch_logs()),
                fmt_vec(&p.center)
            );
        }
        continuum::AffineMap::Boxes(chain) => {
            if let Some(b) = boxes {
                let how = match b.source.as_str() {
                    "direct" => "the direct way is clear".to_string(),
                    "placed" => format!("through the {} placed boxes", b.poses.len().saturating_sub(2)),
                    _ => match &b.roadmap {
                        Some(r) => format!(
                            "found by a roadmap (seed {}, {} poses, {} legs checked, {} blocked, {} poses on the route before shortcuts)",
                            r.options.seed, r.poses, r.legs_checked, r.legs_blocked, r.route_poses
                        ),
                        None => "found by a roadmap".to_string(),
                    },
                };
                let sides: Vec<String> = b.reference_sides.iter().map(|x| format!("{x:.4}")).collect();
                println!(
                    "  box chain (Sec. IV.E): the group's bounding box ({}) through {} poses, {how}; centre, turn and log-stretches interpolated per leg on a quintic smoothstep (the group rests at each pose)",
                    sides.join(" × "),
                    chain.knots().len()
                );
                for (k, p) in b.poses.iter().enumerate() {
                    let sides: Vec<String> = p.sides.iter().map(|x| format!("{x:.4}")).collect();
                    println!(
                        "    pose {k} at s = {:.4}: centre {}, angle {:.2}°, box {} ({} {:.4})",
                        p.s,
                        fmt_vec(&p.center),
                        p.angle_deg,
                        sides.join(" × "),
                        if D == 2 { "area" } else { "volume" },
                        p.measure
                    );
                }
                match b.box_clearance {
                    Some(gap) => println!(
                        "    the swept box keeps {gap:.6} from every obstacle beyond the agents' radius (certified; {} required); the narrowest the group can become is {:.6} wide",
                        scenario.clearance, b.smallest_width
                    ),
                    None => println!(
                        "    no obstacle comes near the swept box; the narrowest the group can become is {:.6} wide",
                        b.smallest_width
                    ),
                }
            }
        }
        continuum::AffineMap::Polynomial(_) => {
            if let Some(q) = &planned.quadratic {
                println!(
                    "  quadratic family (Sec. IV.B.2, solution {}): γ = {}, every t² coefficient of Q = γ/(4√2) = {:.6}, T = {}",
                    q.family, q.accel_bound, q.coefficient, q.duration
                );
                let window: Vec<String> = q
                    .admissible
                    .iter()
                    .map(|(a, b)| match b {
                        Some(b) => format!("{a:.6} < T < {b:.6}"),
                        None => format!("T > {a:.6}"),
                    })
                    .collect();
                println!(
                    "    admissible T (det Q(t) > 0 on [0, T], exact): {}; det Q(t) has {} real roots in [0, T] (Sturm)",
                    window.join(", "),
                    q.det_roots
                );
                println!(
                    "    acceleration (constant in time) at most {:.6} over the formation: {} the text's claim |a| ≤ γ = {}",
                    q.max_accel,
                    if q.max_accel <= q.accel_bound * (1.0 + 1e-12) {
                        "meets"
                    } else {
                        "BREAKS"
                    },
                    q.accel_bound
                );
            }
        }
    }
    let c = &planned.certificates;
    println!("certificates (planner, exact):");
    println!("  min det Q(t)     {:.6} at t = {:.4} s", c.det_min.value, c.det_min.at_t);
    println!(
        "  min σ_min(Q(t))  {:.6} at t = {:.4} s (smallest singular value; the text's \"minimum eigenvalue\" is no bound for non-normal Q)",
        c.sigma_min.value, c.sigma_min.at_t
    );
    if let (Some(d), Some(m)) = (c.start_min_distance, &c.min_distance) {
        println!(
            "  closest approach {:.6} (agents {} and {} at t = {:.4} s; {} candidate pairs examined); at the start D_min = {d:.6}",
            m.value, m.agents.0, m.agents.1, m.at_t, c.candidate_pairs
        );
        println!(
            "  largest agent radius: {:.6} exactly, {:.6} by D_min · min σ_min / 2",
            c.radius_exact.unwrap_or(0.0),
            c.radius_bound.unwrap_or(0.0)
        );
    }
    println!(
        "  speed and acceleration maxima at the {} vertices of the formation's convex hull",
        c.hull_vertices
    );
}

/// Why a verified plan fails, naming the file it came from.
pub(crate) fn failure_reason(file: &Path, report: &Report) -> String {
    let mut reasons = Vec::new();
    if !report.separation_ok() {
        if let Some(s) = &report.separation {
            reasons.push(format!(
                "certified separation {:.6} is not above 2 × radius = {:.6} (agents {} and {} at t = {:.4} s)",
                Num(s.min),
                Num(2.0 * report.radius),
                s.agents.0,
                s.agents.1,
                s.at_t
            ));
        }
    }
    if !report.clearance_ok() {
        if let Some(c) = &report.clearance {
            reasons.push(format!(
                "certified obstacle clearance {:.6} is {} (agent {} and obstacles[{}] at t = {:.4} s: {})",
                Num(c.min),
                if report.required_clearance > 0.0 {
                    format!("below planning.clearance = {}", short(report.required_clearance))
                } else {
                    "not positive".to_string()
                },
                c.agent,
                c.obstacle,
                c.at_t,
                if c.attained <= 0.0 {
                    "the agent's disc touches or enters the obstacle"
                } else {
                    "the agent passes too close"
                }
            ));
        }
    }
    if let Some(g) = &report.goal {
        if !g.reached {
            reasons.push(format!(
                "the goal set is not reached: {} agent(s) end farther than {:.3e} from a free goal point (largest error {:.3e}); first: agent {}",
                g.unmatched.len(),
                g.tolerance,
                g.max_error,
                g.unmatched.first().copied().unwrap_or(0)
            ));
        }
    }
    if let Some(l) = &report.limits {
        for (what, bound, extremum, limit, ok) in [
            ("speed", report.speed.bound, &report.speed, l.max_speed, l.speed_ok),
            (
                "acceleration",
                report.acceleration.bound,
                &report.acceleration,
                l.max_accel,
                l.accel_ok,
            ),
        ] {
            if let (Some(limit), false) = (limit, ok) {
                reasons.push(format!(
                    "the {what} bound {:.6} is above the limit {} (agent {} at t = {:.4} s)",
                    Num(bound),
                    short(limit),
                    extremum.agent,
                    extremum.at_t
                ));
            }
        }
    }
    format!("{}: {}", file.display(), reasons.join("; "))
}

pub(crate) fn print_timing(t: &optimal::TimingReport) {
    let fmt = |x: Option<f64>| x.map_or("none".to_string(), |v| format!("{v}"));
    println!(
        "  time-optimal law (limits: speed {}, acceleration {}; grid of {} intervals in s):",
        fmt(t.max_speed),
        fmt(t.max_accel),
        t.grid
    );
    println!(
        "    fastest admissible duration {:.6} s; grid optimum {:.6} s (limits at the grid points only); gap {:.3}% (slow-down for continuous time)",
        t.minimum_duration,
        t.grid_duration,
        100.0 * (t.minimum_duration / t.grid_duration - 1.0)
    );
    if let Some(d) = t.requested_duration {
        println!("    slowed to the requested duration {d} s");
    }
}

/// s* for display: plain in the middle, by ln λ* (λ* = s*/(1 - s*)) where s* is within 1e-4 of 0 or 1.
pub(crate) fn fmt_s(s: [f64; 2], mu: f64) -> String {
    if mu.abs() > 9.2 && s[1].abs() < 1e-6 {
        format!("s*/(1-s*) = e^{mu:.3}")
    } else {
        fmt_c(s)
    }
}

pub(crate) fn fmt_c(z: [f64; 2]) -> String {
    if !(z[0].is_finite() && z[1].is_finite()) {
        return "(not a finite number)".into();
    }
    if z[1] >= 0.0 {
        format!("{:.4}+{:.4}i", Num(z[0]), Num(z[1]))
    } else {
        format!("{:.4}{:.4}i", Num(z[0]), Num(z[1]))
    }
}

/// A candidate's certified separation: n/a for a single agent (no pair; ∞).
pub(crate) fn separation_text(separation: Option<f64>) -> String {
    match separation.unwrap_or(0.0) {
        s if s.is_finite() => format!("{:.6}", Num(s)),
        _ => "n/a (one agent)".into(),
    }
}

pub(crate) fn print_plan_summary(scenario: &HomotopyScenario, planned: &HomotopyPlan, seconds: f64) {
    println!(
        "formshift plan: {} ({}, homotopy, {:.3} s to plan)",
        scenario.name,
        count(scenario.start.len(), "agent"),
        seconds
    );
    print_plane_plan(scenario, planned);
}

/// A 3-D homotopy plan: the map, the separations it gives and implies, then the plane's plan.
pub(crate) fn print_spatial_summary(
    scenario: &formshift::scenario::SpatialHomotopyScenario,
    plane: &HomotopyScenario,
    outcome: &formshift::pipeline::SpatialHomotopyOutcome,
) {
    let planned = &outcome.planned;
    let chosen = &planned.projection;
    let m = chosen.projection.rows;
    println!(
        "formshift plan: {} ({}, homotopy in 3-D through a map onto the plane, {:.3} s to plan)",
        scenario.name,
        count(scenario.start.len(), "agent"),
        outcome.planning_seconds
    );
    let row = |r: [f64; 3]| format!("{:.4} x {:+.4} y {:+.4} z", r[0], r[1], r[2]);
    match scenario.projection {
        formshift::homotopy::spatial::ProjectionChoice::Text { a, b } => println!(
            "  map (the text's, Sec. III.E): l = {} x {:+} y, z kept; y runs linearly, x = (l − b y)/a (condition number {:.3})",
            short(a),
            b,
            chosen.projection.condition()
        ),
        formshift::homotopy::spatial::ProjectionChoice::Auto => println!(
            "  map: a rotation chosen from {} (depth axes on the sphere) to keep the mapped points apart; the depth runs linearly",
            chosen.evaluated
        ),
    }
    println!("    l = {}, m = {}, depth w = {}", row(m[0]), row(m[1]), row(m[2]));
    println!(
        "  mapped start and goal points at least {:.6} apart (in space {:.6}); separation factor {:.6}: |Δp| ≥ factor × |Δ(l + i m)|",
        Num(chosen.closest),
        Num(chosen.closest_in_space),
        Num(chosen.projection.separation_factor())
    );
    println!(
        "  separation along the path: certified in the plane {:.6}, so in space at least {:.6}; the verifier's in space {:.6}",
        Num(planned.plane_separation),
        Num(planned.implied_separation),
        Num(outcome.space_separation)
    );
    let sphere = &outcome.sphere;
    println!(
        "  bounding sphere about the line between the centroids: radius {:.6} (certified; {:.6} attained)",
        Num(sphere.tight_radius),
        Num(sphere.tight_radius_attained)
    );
    if let Some((gap, k)) = sphere.straight_gap {
        if gap > 0.0 {
            println!(
                "    with the agents' size and the clearance, along the straight way it clears obstacles[{k}] by at least {:.6}",
                Num(gap)
            );
        } else {
            println!(
                "    with the agents' size and the clearance, along the straight way it may touch obstacles[{k}] (gap bound {:.6})",
                Num(gap)
            );
        }
    }
    if let (Some(t), Some(r)) = (&outcome.travel, &outcome.route) {
        println!("    {}", t.forced_by);
        println!(
            "    so the group gathers about the start's centroid (sphere {:.6}) into a flat hexagonal disc across the depth axis (agents {:.6} apart, sphere {:.6}), the disc travels a route {:.6} long through {} (the straight line {:.6}; every piece at least {:.6} from every obstacle), and the group spreads about the goal's centroid (sphere {:.6})",
            Num(t.start_radius),
            Num(t.spacing),
            Num(t.radius),
            Num(r.length),
            count(r.points.len().saturating_sub(4), "corner"),
            Num(r.straight_length),
            Num(r.clear_by),
            Num(t.goal_radius)
        );
    } else if let Some(r) = &outcome.route {
        println!(
            "    so it travels round them: route {:.6} long through {} (the straight line {:.6}), every piece at least {:.6} from every obstacle; the group rests at each corner",
            Num(r.length),
            count(r.points.len().saturating_sub(2), "corner"),
            Num(r.straight_length),
            Num(r.clear_by)
        );
    }
    if let Some(f) = &outcome.route_failure {
        println!("    {f}; the straight plan goes to the verifier");
    }
    let touching = sphere.straight_gap.is_some_and(|(gap, _)| gap <= 0.0);
    if touching && outcome.route.is_none() && outcome.route_failure.is_none() {
        println!("    but the agents themselves keep the clearance from every obstacle on the straight way (certified), so they take it");
    }
    println!("  in the plane:");
    print_plane_plan(plane, &planned.plane);
}

/// The bounding disc about the group's frame, and its route among obstacles.
fn print_bounding_disc(scenario: &HomotopyScenario, planned: &HomotopyPlan, d: &formshift::homotopy::obstacles::BoundingDisc) {
    println!(
        "  bounding disc about the group's frame: tight radius {:.6} (certified; {:.6} attained){}",
        Num(d.tight_radius),
        Num(d.tight_radius_attained),
        d.fujiwara_radius
            .map_or(String::new(), |f| format!("; the text's Fujiwara bound {:.6}", Num(f)))
    );
    if let Some(t) = &d.travel {
        println!("  {}", t.forced_by);
        println!(
            "  so the group gathers into a compact travel formation (a hexagonal lattice of spacing {:.6}, radius {:.6}) about the start's centroid (disc {:.6}), travels, and spreads into the goal about its centroid (disc {:.6})",
            Num(t.spacing),
            Num(t.radius),
            Num(t.start_radius),
            Num(t.goal_radius)
        );
    }
    if let Some(r) = &d.route {
        let size = format!(
            "{} obstacles, clearance {}: the disc (radius {:.6} with the agents' size and the clearance)",
            scenario.obstacles.len(),
            short(scenario.clearance),
            Num(r.disc_radius)
        );
        if planned.detour.is_some() {
            println!(
                "  {size} travels round them: route {:.6} long through {} turning points, the straight line {:.6}",
                Num(r.route_length),
                r.waypoints.len().saturating_sub(2),
                Num(r.straight_length)
            );
        } else {
            println!("  {size} passes them on the straight line");
        }
    }
}

/// The waypoint (or potential-flow) chain's part of a plan in the plane.
fn print_chain_plan(planned: &HomotopyPlan, chain: &formshift::homotopy::SharedChain, n: usize) {
    let moves = chain.formations.len() - 2;
    let whose = match &planned.potential {
        Some(_) => "the potential flow's, at equal steps of the largest distance travelled",
        None => "the straight-line plan's at equal steps, bent apart where two come closer than the ends' spacing",
    };
    println!(
        "  path through {} intermediate formations ({whose}): {} straight homotopies, each tracked root by root",
        moves,
        chain.legs.len()
    );
    if let Some(p) = &planned.potential {
        println!(
            "  potential flow (Sec. III.B.5): ξ = {}, {} = {}, influence ρ₀ = {:.6} ({}{}); converged at τ = {:.3} in {} steps ({} rejected)",
            p.xi,
            if p.log_delta0.is_some() { "η/Δ₀²" } else { "η" },
            p.eta,
            p.influence,
            match p.log_delta0 {
                Some(l) => format!("the discriminant |Δ|, ln Δ₀ = {l:.4}"),
                None => "the pairs within ρ₀, measured from contact".into(),
            },
            if p.attempts > 1 { format!("; the best of {} distances", p.attempts) } else { String::new() },
            p.tau,
            p.steps[0],
            p.steps[1]
        );
        println!(
            "  the flow's closest pair {:.6}; {}",
            p.flow_closest,
            if p.least_log_ratio < 0.0 {
                format!(
                    "the repulsion acted (down to e^{:.3} of its threshold, up to {:.3} times the attraction)",
                    p.least_log_ratio, p.peak_repulsion
                )
            } else {
                "the repulsion never acted: the flow is the straight homotopy".to_string()
            }
        );
    }
    println!(
        "  chosen path:   separation {}, total length {:.4}, {} knots",
        separation_text(planned.chosen.separation),
        planned.chosen.length,
        planned.chosen.knots
    );
    println!(
        "  {} O(n) passes in all ({:.1} per agent and leg); every agent tracks its own root through the legs on board",
        planned.stats.root_evaluations,
        planned.stats.root_evaluations as f64 / (n.max(1) * chain.legs.len()) as f64
    );
}

/// The plane's plan: route, family, γ, crossings and tracking.
fn print_plane_plan(scenario: &HomotopyScenario, planned: &HomotopyPlan) {
    let n = scenario.start.len();
    if let Some(d) = &planned.disc {
        print_bounding_disc(scenario, planned, d);
    }
    if let Some(chain) = &planned.chain {
        print_chain_plan(planned, chain, n);
        return;
    }
    let c = &planned.chosen;
    println!("  γ = {} (angle {:.4} rad)", fmt_c(c.gamma), c.angle);
    match scenario.homotopy.gamma {
        homotopy::GammaChoice::Auto => {
            println!(
                "  auto: {} candidates on the unit circle; chosen: largest certified separation among paths within 25% of the shortest",
                planned.candidates.len()
            );
            let certified = planned
                .candidates
                .iter()
                .filter(|c| c.failure.is_none() && c.separation.is_some())
                .count();
            let failed = planned.candidates.iter().filter(|c| c.failure.is_some()).count();
            println!(
                "    {certified} certified, {failed} failed, {} skipped (their separation at the knots was already no better, to the verifier's accuracy)",
                planned.candidates.len() - certified - failed
            );
            if planned.retracked > 0 {
                println!("    {} tracked twice (their paths were dropped to bound memory)", planned.retracked);
            }
        }
        homotopy::GammaChoice::Straight => println!("  straight line in polynomial space (the text's γ = 1)"),
        homotopy::GammaChoice::Fixed(_) => println!("  γ as given"),
    }
    if let Some(t) = planned.shared.translation {
        let world = planned.path.total_arc_length();
        println!(
            "  frame: centroid; the group translates from ({:.4}, {:.4}) to ({:.4}, {:.4}) while it deforms; lengths below are of the deformation (with the translation: {world:.4})",
            t.from[0], t.from[1], t.to[0], t.to[1]
        );
    }
    println!(
        "  chosen path:   separation {}, total length {:.4}, {} knots",
        separation_text(c.separation),
        c.length,
        c.knots
    );
    match &planned.straight {
        Some(s) if s.failure.is_none() => println!(
            "  straight path: separation {}, total length {:.4}",
            separation_text(s.separation),
            s.length
        ),
        Some(s) => println!(
            "  straight path: failed: {}",
            s.failure.as_ref().map_or(String::new(), ToString::to_string)
        ),
        None => {}
    }
    if let Some(cross) = &planned.straight_crossings {
        let on: Vec<_> = cross.iter().filter(|c| c.on_path).collect();
        if cross.is_empty() {
            println!(
                "  straight-path crossing parameters s*: none (the Wronskian has no isolated zeros: no point where two agents could meet)"
            );
        } else if cross.len() <= 12 {
            // A symmetric pair of formations gives the same s* at two points (two
            // double roots at once): shown once, with its count, in first-seen order.
            let mut list: Vec<(String, usize)> = Vec::new();
            for text in cross.iter().map(|c| fmt_s(c.s, c.mu)) {
                match list.iter_mut().find(|(t, _)| *t == text) {
                    Some(entry) => entry.1 += 1,
                    None => list.push((text, 1)),
                }
            }
            let shown: Vec<String> = list
                .iter()
                .map(|(t, k)| if *k > 1 { format!("{t} (×{k})") } else { t.clone() })
                .collect();
            println!(
                "  straight-path crossing parameters s* (Sec. III.B.2, by Wronskian roots): {}",
                shown.join(", ")
            );
            if list.iter().any(|(_, k)| *k > 1) {
                println!("    (×k: k points where two roots would meet at the same s, as in symmetric formations)");
            }
        } else {
            println!("  straight-path crossing parameters: {} computed (by Wronskian roots)", cross.len());
        }
        if on.is_empty() {
            println!("    none is real in [0, 1]: the straight path avoids the discriminant variety");
        } else {
            for c in on {
                println!(
                    "    real in [0, 1]: s* = {} at ({:.4}, {:.4}): the straight path makes two agents meet",
                    fmt_s(c.s, c.mu),
                    c.at[0],
                    c.at[1]
                );
            }
        }
    }
    let st = &planned.stats;
    if st.per_root {
        println!(
            "  tracking: each root on its own: {} root steps accepted ({:.1} per agent), {} rejected ({} predictor, {} corrector, {} isolation)",
            st.accepted,
            st.accepted as f64 / n.max(1) as f64,
            st.rejected,
            st.rejected_predictor,
            st.rejected_corrector,
            st.rejected_isolation
        );
        println!(
            "    {} steps certified by a tube over the whole step, {} by discs at both ends (largest move {:.2} of its limit, 0.8 of the isolating radius)",
            st.tube_steps,
            st.accepted - st.tube_steps,
            st.worst_disc_ratio
        );
        println!(
            "    {} passes of O(n) over the start and goal points (the work of {} full sweeps)",
            st.root_evaluations, st.sweeps
        );
        return;
    }
    println!(
        "  tracking: {} steps accepted, {} rejected ({} predictor, {} corrector, {} isolation), {} sweeps",
        st.accepted, st.rejected, st.rejected_predictor, st.rejected_corrector, st.rejected_isolation, st.sweeps
    );
    println!(
        "    {:.1}% of roots active per sweep on average (the rest frozen at a start or goal point); worst inclusion-disc ratio {:.2e}",
        100.0 * st.root_evaluations as f64 / (st.sweeps.max(1) * n) as f64,
        st.worst_disc_ratio
    );
}

/// A figure for a report: fixed-point at the format's precision, but in exponent
/// form from 10¹⁵ up (a plain 1e300 has 300 digits).
pub(crate) struct Num(f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let digits = f.precision().unwrap_or(6);
        if self.0.is_finite() && self.0.abs() >= 1e15 {
            write!(f, "{:.*e}", digits, self.0)
        } else {
            write!(f, "{:.*}", digits, self.0)
        }
    }
}

/// "1 agent", "3 agents".
pub(crate) fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

pub(crate) fn print_report(r: &Report, title: &str) {
    println!("{title}:");
    println!("  agents {}, duration {:.4} s", r.agents, Num(r.duration));
    match &r.separation {
        Some(s) => {
            println!(
                "  min separation   {:.6} (certified ≥ {:.6}) at t = {:.4} s, agents {} and {}",
                Num(s.attained),
                Num(s.min),
                s.at_t,
                s.agents.0,
                s.agents.1
            );
            if let (Some(a), Some(b), Some(ratio)) = (r.start_separation, r.end_separation, r.separation_ratio()) {
                println!(
                    "  at the endpoints {:.6} (start), {:.6} (goal); along the path / endpoints = {ratio:.4}",
                    Num(a),
                    Num(b)
                );
            }
            if r.radius > 0.0 {
                println!(
                    "  agent radius {}: clearance {:.6} {}",
                    short(r.radius),
                    Num(s.min - 2.0 * r.radius),
                    if r.separation_ok() { "ok" } else { "TOO SMALL" }
                );
            }
        }
        None => println!("  min separation   n/a (one agent)"),
    }
    if let Some(c) = &r.clearance {
        println!(
            "  obstacle clearance {:.6} (certified ≥ {:.6}) at t = {:.4} s, agent {} and obstacles[{}]; required {}: {}",
            Num(c.attained),
            Num(c.min),
            c.at_t,
            c.agent,
            c.obstacle,
            short(r.required_clearance),
            if r.clearance_ok() { "ok" } else { "TOO SMALL" }
        );
    }
    if let Some(g) = &r.goal {
        println!(
            "  goal set reached {} (largest error {:.3e}, tolerance {:.3e})",
            if g.reached { "yes" } else { "NO" },
            g.max_error,
            g.tolerance
        );
    }
    let basis = match r.motion_basis {
        formshift::verify::MotionBasis::Certified => "certified over continuous time",
        formshift::verify::MotionBasis::PiecewiseLinear => "straight lines between samples; acceleration by finite differences",
    };
    println!(
        "  max speed        {:.6} (≤ {:.6}) agent {} at t = {:.4} s",
        Num(r.speed.attained),
        Num(r.speed.bound),
        r.speed.agent,
        r.speed.at_t
    );
    println!(
        "  max acceleration {:.6} (≤ {:.6}) agent {} at t = {:.4} s ({basis})",
        Num(r.acceleration.attained),
        Num(r.acceleration.bound),
        r.acceleration.agent,
        r.acceleration.at_t
    );
    if let Some(l) = &r.limits {
        let verdict = |limit: Option<f64>, ok: bool| match limit {
            Some(v) => format!("{} {}", short(v), if ok { "ok" } else { "EXCEEDED" }),
            None => "none".to_string(),
        };
        println!(
            "  limits: speed {}, acceleration {}",
            verdict(l.max_speed, l.speed_ok),
            verdict(l.max_accel, l.accel_ok)
        );
    }
    println!("  result: {}", if r.passed() { "PASS" } else { "FAIL" });
}

/// A figure to six decimals without trailing zeros (0.30000000000000004 prints 0.3).
fn short(x: f64) -> String {
    let text = format!("{x:.6}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    text.to_string()
}
