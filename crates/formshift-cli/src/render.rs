//! SVG pictures: a plan (every agent's trajectory, start and goal marked) and a
//! tracking run (planned and actual paths).

use formshift::path::GroupPath;
use formshift::timing::TimeLaw;
use formshift::track::Tracking;
use formshift_view::escape;
use formshift_view::plots::{nice_step, short};
use std::fmt::Write;

const WIDTH: f64 = 800.0;
const MARGIN: f64 = 40.0;
const CURVE_SAMPLES: usize = 240;
const MAX_DRAWN: usize = 2000;
const TIME_DOTS: usize = 40;

/// Distinct, readable colours for up to a few hundred agents (golden-angle hues).
fn colour(k: usize) -> String {
    let hue = (k as f64 * 137.507_764) % 360.0;
    format!("hsl({hue:.1},70%,42%)")
}

/// The drawing area: world bounds mapped onto the picture (y flipped, since SVG's y
/// axis points down, so the picture has the usual orientation).
struct Canvas {
    lo: [f64; 2],
    hi: [f64; 2],
    scale: f64,
    width: f64,
    height: f64,
}

impl Canvas {
    /// Bounds of the points, each grown by `pad`.
    fn around<'a>(points: impl Iterator<Item = &'a [f64; 2]>, pad: f64) -> Canvas {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in points {
            for c in 0..2 {
                lo[c] = lo[c].min(p[c] - pad);
                hi[c] = hi[c].max(p[c] + pad);
            }
        }
        let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-12);
        let scale = (WIDTH - 2.0 * MARGIN) / span;
        Canvas {
            lo,
            hi,
            scale,
            width: ((hi[0] - lo[0]) * scale + 2.0 * MARGIN).max(420.0),
            height: (hi[1] - lo[1]) * scale + 2.0 * MARGIN + 30.0,
        }
    }

    fn x(&self, p: [f64; 2]) -> f64 {
        MARGIN + (p[0] - self.lo[0]) * self.scale
    }

    fn y(&self, p: [f64; 2]) -> f64 {
        self.height - MARGIN - (p[1] - self.lo[1]) * self.scale
    }

    /// Opens the SVG: background, title (with how many of `n` were drawn) and a legend
    /// line ending in the scale.
    fn open(&self, title: &str, n: usize, noun: &str, stride: usize, legend: &str) -> String {
        let (width, height) = (self.width, self.height);
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif">"#
        );
        let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
        let drawn = if stride > 1 {
            format!(" (every {stride}th drawn)")
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            r#"<text x="{MARGIN}" y="22" font-size="16">{} — {n} {noun}{drawn}</text>"#,
            escape(title)
        );
        let _ = writeln!(
            s,
            r##"<text x="{MARGIN}" y="{:.1}" font-size="12" fill="#444" xml:space="preserve">{legend}   scale: {:.3} m per 100 px</text>"##,
            height - 10.0,
            100.0 / self.scale
        );
        s
    }

    /// An SVG path through the points.
    fn polyline(&self, curve: &[[f64; 2]]) -> String {
        let mut d = String::new();
        for (i, p) in curve.iter().enumerate() {
            let _ = write!(d, "{}{:.2},{:.2}", if i == 0 { "M" } else { " L" }, self.x(*p), self.y(*p));
        }
        d
    }
}

/// Renders trajectories (sampled along the path) with start (○) and goal (■) marks.
/// With a time law, small dots mark every agent's position at equal time steps, so the
/// picture shows where agents move fast (sparse dots) and slow (dense).
///
/// An obstacle seen from above: a closed ring or a disc.
enum Footprint {
    Ring(Vec<[f64; 2]>),
    Disc([f64; 2], f64),
}

fn footprint(o: &formshift::geometry::Obstacle) -> Footprint {
    use formshift::geometry::Shape;
    match o.shape() {
        Shape::Polygon(p) => {
            let mut ring = p.vertices().to_vec();
            ring.push(ring[0]);
            Footprint::Ring(ring)
        }
        Shape::Circle { center, radius } => Footprint::Disc(*center, *radius),
        Shape::Sphere { center, radius } => Footprint::Disc([center[0], center[1]], *radius),
        Shape::Box { min, max } => Footprint::Ring(vec![
            [min[0], min[1]],
            [max[0], min[1]],
            [max[0], max[1]],
            [min[0], max[1]],
            [min[0], min[1]],
        ]),
    }
}

/// What a picture shows besides the paths.
#[derive(Clone, Debug, Default)]
pub struct Decorations {
    /// Rings drawn dashed: the group's box at its poses.
    pub rings: Vec<Vec<[f64; 2]>>,
    /// Discs drawn dashed (centre, radius): the group's travelling disc at a few instants.
    pub discs: Vec<([f64; 2], f64)>,
    /// The obstacles grown by this distance, drawn translucent under them: where the
    /// travelling disc's centre (or an agent's centre) may not go.
    pub grown: Option<f64>,
    /// The discs are a sphere in space seen from above (the legend says so).
    pub spheres: bool,
}

/// The obstacles (grown by the travelling disc's radius when it has one), the group's
/// discs and its box outlines.
fn draw_obstacles(s: &mut String, canvas: &Canvas, obstacles: &[formshift::geometry::Obstacle], decorations: &Decorations) {
    let scale = canvas.scale;
    let x = |p: [f64; 2]| canvas.x(p);
    let y = |p: [f64; 2]| canvas.y(p);
    let footprints: Vec<Footprint> = obstacles.iter().map(footprint).collect();
    if let Some(rho) = decorations.grown.filter(|r| *r > 0.0) {
        // A stroke 2ρ wide with round joins, over the fill, covers exactly the
        // obstacle grown by ρ (its Minkowski sum with a disc of radius ρ).
        for f in &footprints {
            let _ = match f {
                Footprint::Ring(ring) => writeln!(
                    s,
                    r##"<path class="grown" d="{}Z" fill="#f2b8b5" fill-opacity="0.45" stroke="#f2b8b5" stroke-opacity="0.45" stroke-width="{:.2}" stroke-linejoin="round"/>"##,
                    canvas.polyline(ring),
                    2.0 * rho * scale
                ),
                Footprint::Disc(center, radius) => writeln!(
                    s,
                    r##"<circle class="grown" cx="{:.2}" cy="{:.2}" r="{:.2}" fill="#f2b8b5" fill-opacity="0.45"/>"##,
                    x(*center),
                    y(*center),
                    (radius + rho) * scale
                ),
            };
        }
    }
    for f in &footprints {
        let _ = match f {
            Footprint::Ring(ring) => writeln!(
                s,
                r##"<path d="{}Z" fill="#9aa0a6" stroke="#555" stroke-width="1"/>"##,
                canvas.polyline(ring)
            ),
            Footprint::Disc(center, radius) => writeln!(
                s,
                r##"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="#9aa0a6" stroke="#555" stroke-width="1"/>"##,
                x(*center),
                y(*center),
                radius * scale
            ),
        };
    }
    for &(center, r) in &decorations.discs {
        let _ = writeln!(
            s,
            r##"<circle class="group-disc" cx="{:.2}" cy="{:.2}" r="{:.2}" fill="none" stroke="#1a73e8" stroke-width="1" stroke-dasharray="4 3"/>"##,
            x(center),
            y(center),
            r * scale
        );
    }
    for ring in &decorations.rings {
        let mut closed = ring.clone();
        if let Some(&first) = ring.first() {
            closed.push(first);
        }
        let _ = writeln!(
            s,
            r##"<path class="group-box" d="{}" fill="none" stroke="#1a73e8" stroke-width="1" stroke-dasharray="4 3"/>"##,
            canvas.polyline(&closed)
        );
    }
}

/// What a picture marks besides the paths: the verifier's closest approach (the two
/// agents where they are at that instant) and the names of the axes shown.
pub struct Marks<'a> {
    /// The certified minimum separation, with its pair and instant.
    pub closest: Option<&'a formshift::verify::Separation>,
    /// The coordinates across and up ("x", "y").
    pub axes: [&'a str; 2],
}

/// Ticks with numbers along the frame's bottom and left edges, and the axes' names
/// with their unit.
fn draw_axes(s: &mut String, canvas: &Canvas, names: [&str; 2]) {
    let (lo, hi) = (canvas.lo, canvas.hi);
    let bottom = canvas.y(lo);
    let left = canvas.x(lo);
    for c in 0..2 {
        let step = nice_step(hi[c] - lo[c], if c == 0 { 8.0 } else { 6.0 });
        let mut v = (lo[c] / step).ceil() * step;
        while v <= hi[c] {
            let label = short(if v.abs() < step * 1e-9 { 0.0 } else { v });
            let _ = if c == 0 {
                let x = canvas.x([v, lo[1]]);
                writeln!(
                    s,
                    r##"<line x1="{x:.1}" x2="{x:.1}" y1="{bottom:.1}" y2="{:.1}" stroke="#888"/><text x="{x:.1}" y="{:.1}" font-size="10" fill="#555" text-anchor="middle">{label}</text>"##,
                    bottom + 4.0,
                    bottom + 14.0
                )
            } else {
                let y = canvas.y([lo[0], v]);
                writeln!(
                    s,
                    r##"<line x1="{:.1}" x2="{left:.1}" y1="{y:.1}" y2="{y:.1}" stroke="#888"/><text x="{:.1}" y="{:.1}" font-size="10" fill="#555" text-anchor="end">{label}</text>"##,
                    left - 4.0,
                    left - 6.0,
                    y + 3.5
                )
            };
            v += step;
        }
    }
    let _ = writeln!(
        s,
        r##"<text x="{:.1}" y="{:.1}" font-size="11" fill="#333" text-anchor="end">{} [m] →</text>"##,
        canvas.x(hi),
        bottom + 26.0,
        escape(names[0])
    );
    let _ = writeln!(
        s,
        r##"<text x="{:.1}" y="{:.1}" font-size="11" fill="#333">↑ {} [m]</text>"##,
        left + 4.0,
        canvas.y(hi) + 12.0,
        escape(names[1])
    );
}

/// The closest approach: the two agents where they are at its instant, joined by a
/// red line, with its distance.
fn draw_closest(
    s: &mut String,
    canvas: &Canvas,
    path: &impl GroupPath<2>,
    law: &TimeLaw,
    closest: &formshift::verify::Separation,
    mark: f64,
) {
    let (i, j) = closest.agents;
    if i.max(j) >= path.agent_count() {
        return;
    }
    let at = law.s(closest.at_t);
    let (a, b) = (path.position(i, at), path.position(j, at));
    let (xa, ya, xb, yb) = (canvas.x(a), canvas.y(a), canvas.x(b), canvas.y(b));
    // The label reads to the left in the picture's right half.
    let anchor = if 0.5 * (xa + xb) > 0.5 * canvas.width { "end" } else { "start" };
    let _ = writeln!(
        s,
        r##"<g class="closest"><line x1="{xa:.2}" y1="{ya:.2}" x2="{xb:.2}" y2="{yb:.2}" stroke="#d00020" stroke-width="1.6"/><circle cx="{xa:.2}" cy="{ya:.2}" r="{:.2}" fill="none" stroke="#d00020" stroke-width="1.6"/><circle cx="{xb:.2}" cy="{yb:.2}" r="{:.2}" fill="none" stroke="#d00020" stroke-width="1.6"/><text x="{:.1}" y="{:.1}" font-size="11" fill="#d00020" stroke="white" stroke-width="3" paint-order="stroke" text-anchor="{anchor}">agents {i}, {j}: {} m at t = {} s</text></g>"##,
        mark + 3.0,
        mark + 3.0,
        0.5 * (xa + xb) + if anchor == "end" { -6.0 } else { 6.0 },
        0.5 * (ya + yb) - 6.0,
        short(closest.attained),
        short(closest.at_t)
    );
}

/// The stationary obstacles are drawn under the paths (seen from above in 3-D), with
/// the `decorations`; the `marks` over them.
#[allow(clippy::too_many_arguments)]
pub fn svg_among(
    title: &str,
    path: &impl GroupPath<2>,
    goal: &[[f64; 2]],
    radius: f64,
    law: Option<&TimeLaw>,
    obstacles: &[formshift::geometry::Obstacle],
    decorations: &Decorations,
    marks: &Marks,
) -> String {
    let n = path.agent_count();
    // A picture of more than a few thousand curves is unreadable (and huge): draw an
    // evenly spread subset and say so in the title.
    let stride = n.div_ceil(MAX_DRAWN).max(1);
    let samples: Vec<Vec<[f64; 2]>> = (0..n)
        .step_by(stride)
        .map(|j| {
            (0..=CURVE_SAMPLES)
                .map(|i| path.position(j, i as f64 / CURVE_SAMPLES as f64))
                .collect()
        })
        .collect();
    // The obstacles' corners are in the picture too, cut where they pass half the
    // agents' extent beyond them (a long wall would shrink the agents to dots).
    let reach = Canvas::around(samples.iter().flatten().chain(goal), radius);
    let margin = |c: usize| 0.5 * (reach.hi[c] - reach.lo[c]);
    let clip = |v: f64, c: usize| v.clamp(reach.lo[c] - margin(c), reach.hi[c] + margin(c));
    let corners: Vec<[f64; 2]> = obstacles
        .iter()
        .flat_map(|o| {
            let b = o.aabb::<2>();
            [[clip(b.lo[0], 0), clip(b.lo[1], 1)], [clip(b.hi[0], 0), clip(b.hi[1], 1)]]
        })
        .collect();
    let canvas = Canvas::around(samples.iter().flatten().chain(goal).chain(&corners), radius);
    let (lo, hi, scale) = (canvas.lo, canvas.hi, canvas.scale);
    let x = |p: [f64; 2]| canvas.x(p);
    let y = |p: [f64; 2]| canvas.y(p);
    let mark = (4.0f64).min(0.25 * WIDTH / (n as f64).sqrt()).max(1.2);
    let stroke = if n > 200 { 0.6 } else { 1.4 };
    let legend = if marks.closest.is_some() && law.is_some() {
        "○ start   ■ goal   — paths   red: the closest approach (the verifier's)"
    } else {
        "○ start   ■ goal   — paths"
    };
    let mut s = canvas.open(title, n, "agents", stride, legend);
    let mut extras = Vec::new();
    if !decorations.rings.is_empty() {
        extras.push("dashed: the group's box at its poses".to_string());
    }
    if !decorations.discs.is_empty() {
        extras.push(
            if decorations.spheres {
                "dashed: the group's sphere"
            } else {
                "dashed: the group's disc"
            }
            .to_string(),
        );
    }
    if let Some(rho) = decorations.grown {
        extras.push(format!("shaded: obstacles grown by {rho:.3}"));
    }
    if !extras.is_empty() {
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="40" font-size="12" fill="#444" text-anchor="end">{}</text>"##,
            canvas.width - MARGIN,
            extras.join(" · ")
        );
    }
    let frame = format!(
        r##"x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}""##,
        MARGIN,
        y([lo[0], hi[1]]),
        (hi[0] - lo[0]) * scale,
        (hi[1] - lo[1]) * scale
    );
    let _ = writeln!(s, r##"<rect {frame} fill="none" stroke="#ccc"/>"##);
    let _ = writeln!(s, r##"<clipPath id="frame"><rect {frame}/></clipPath>"##);
    draw_axes(&mut s, &canvas, marks.axes);
    // Obstacles cut at the frame.
    s.push_str("<g clip-path=\"url(#frame)\">\n");
    draw_obstacles(&mut s, &canvas, obstacles, decorations);
    s.push_str("</g>\n");
    for (j, curve) in samples.iter().enumerate() {
        let _ = writeln!(
            s,
            r#"<path d="{}" fill="none" stroke="{}" stroke-width="{stroke}" stroke-opacity="0.85"/>"#,
            canvas.polyline(curve),
            colour(j)
        );
    }
    if let Some(law) = law.filter(|_| samples.len() <= 200) {
        for agent in (0..n).step_by(stride) {
            for k in 1..TIME_DOTS {
                let p = path.position(agent, law.s(law.duration() * k as f64 / TIME_DOTS as f64));
                let _ = writeln!(
                    s,
                    r##"<circle cx="{:.2}" cy="{:.2}" r="2.2" fill="#111" fill-opacity="0.75"/>"##,
                    x(p),
                    y(p)
                );
            }
        }
        let _ = writeln!(
            s,
            r##"<text x="{MARGIN}" y="40" font-size="12" fill="#444">dots every {:.4} s (T/{TIME_DOTS})</text>"##,
            law.duration() / TIME_DOTS as f64
        );
    }
    for (j, curve) in samples.iter().enumerate() {
        let p = curve[0];
        if radius > 0.0 {
            let _ = writeln!(
                s,
                r#"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="{}" fill-opacity="0.12"/>"#,
                x(p),
                y(p),
                radius * scale,
                colour(j)
            );
        }
        let _ = writeln!(
            s,
            r#"<circle cx="{:.2}" cy="{:.2}" r="{mark:.2}" fill="white" stroke="{}" stroke-width="1.2"/>"#,
            x(p),
            y(p),
            colour(j)
        );
        let q = curve[curve.len() - 1];
        let _ = writeln!(
            s,
            r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="{}"/>"#,
            x(q) - mark,
            y(q) - mark,
            2.0 * mark,
            2.0 * mark,
            colour(j)
        );
    }
    if let (Some(closest), Some(law)) = (marks.closest, law) {
        draw_closest(&mut s, &canvas, path, law, closest, mark);
    }
    s.push_str("</svg>\n");
    s
}

/// Which two coordinates a picture of a 3-D plan shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum View {
    /// Seen from above: x and y.
    #[default]
    Top,
    /// Seen from the front: x and z.
    Front,
    /// Seen from the side: y and z.
    Side,
}

impl View {
    /// The coordinates shown, across and up.
    pub(crate) fn axes(self) -> [usize; 2] {
        match self {
            View::Top => [0, 1],
            View::Front => [0, 2],
            View::Side => [1, 2],
        }
    }

    /// The picture's subtitle, e.g. "seen from above: x, y".
    pub(crate) fn words(self) -> &'static str {
        match self {
            View::Top => "seen from above: x, y",
            View::Front => "seen from the front: x, z",
            View::Side => "seen from the side: y, z",
        }
    }

    /// A point's two shown coordinates.
    pub(crate) fn of<const D: usize>(self, p: &[f64; D]) -> [f64; 2] {
        let [a, b] = self.axes();
        [p[a], p[b.min(D - 1)]]
    }

    /// An obstacle in space with its shown coordinates first, so that its footprint is
    /// the view's (the others are not shown).
    pub(crate) fn obstacle(self, o: &formshift::geometry::Obstacle) -> formshift::geometry::Obstacle {
        use formshift::geometry::{Obstacle, Shape};
        let [a, b] = self.axes();
        let c = 3 - a - b;
        let order = |p: &[f64; 3]| [p[a], p[b], p[c]];
        match o.shape() {
            Shape::Sphere { center, radius } => Obstacle::sphere(order(center), *radius).unwrap_or_else(|_| o.clone()),
            Shape::Box { min, max } => Obstacle::cuboid(order(min), order(max)).unwrap_or_else(|_| o.clone()),
            _ => o.clone(),
        }
    }
}

/// A group path in space seen along one axis (two of its coordinates), for pictures.
pub struct Projected<'a, const D: usize, P: GroupPath<D>>(pub &'a P, pub [usize; 2]);

impl<const D: usize, P: GroupPath<D>> GroupPath<2> for Projected<'_, D, P> {
    fn agent_count(&self) -> usize {
        self.0.agent_count()
    }
    fn position(&self, agent: usize, s: f64) -> [f64; 2] {
        let p = self.0.position(agent, s);
        [p[self.1[0]], p[self.1[1]]]
    }
    fn velocity(&self, agent: usize, s: f64) -> [f64; 2] {
        let p = self.0.velocity(agent, s);
        [p[self.1[0]], p[self.1[1]]]
    }
    fn acceleration(&self, agent: usize, s: f64) -> [f64; 2] {
        let p = self.0.acceleration(agent, s);
        [p[self.1[0]], p[self.1[1]]]
    }
}

/// Renders tracked unicycles: each robot's planned path (dashed) and its actual path
/// (solid), its initial pose as a triangle pointing along its heading, goal points (■).
pub fn track_svg(title: &str, path: &impl GroupPath<2>, law: &TimeLaw, tracked: &Tracking, goal: &[[f64; 2]]) -> String {
    let n = tracked.agents;
    let stride = n.div_ceil(MAX_DRAWN).max(1);
    let reference: Vec<Vec<[f64; 2]>> = (0..n)
        .step_by(stride)
        .map(|j| {
            (0..=CURVE_SAMPLES)
                .map(|i| path.position(j, law.s(law.duration() * i as f64 / CURVE_SAMPLES as f64)))
                .collect()
        })
        .collect();
    let steps = tracked.times.len();
    let every = steps.div_ceil(4 * CURVE_SAMPLES).max(1);
    let actual: Vec<Vec<[f64; 2]>> = (0..n)
        .step_by(stride)
        .map(|j| {
            (0..steps)
                .step_by(every)
                .chain(std::iter::once(steps - 1))
                .map(|i| {
                    let p = tracked.poses[i * n + j];
                    [p.x, p.y]
                })
                .collect()
        })
        .collect();
    let canvas = Canvas::around(reference.iter().chain(&actual).flatten().chain(goal), 0.0);
    let x = |p: [f64; 2]| canvas.x(p);
    let y = |p: [f64; 2]| canvas.y(p);
    let mark = (5.0f64).min(0.25 * WIDTH / (n as f64).sqrt()).max(1.5);
    let mut s = canvas.open(
        title,
        n,
        "robots",
        stride,
        "dashed: plan   solid: robot   ▲ initial pose and heading   ■ goal",
    );
    for (k, curve) in reference.iter().enumerate() {
        let _ = writeln!(
            s,
            r#"<path d="{}" fill="none" stroke="{}" stroke-width="1.2" stroke-dasharray="5,4" stroke-opacity="0.55"/>"#,
            canvas.polyline(curve),
            colour(k)
        );
    }
    for (k, curve) in actual.iter().enumerate() {
        let _ = writeln!(
            s,
            r#"<path d="{}" fill="none" stroke="{}" stroke-width="1.6" stroke-opacity="0.9"/>"#,
            canvas.polyline(curve),
            colour(k)
        );
    }
    for (k, j) in (0..n).step_by(stride).enumerate() {
        let p = tracked.poses[j];
        // SVG's y points down: a heading θ is drawn at −θ.
        let (sin, cos) = p.theta.sin_cos();
        let tip = [x([p.x, p.y]) + 2.0 * mark * cos, y([p.x, p.y]) - 2.0 * mark * sin];
        let left = [x([p.x, p.y]) - mark * sin, y([p.x, p.y]) - mark * cos];
        let right = [x([p.x, p.y]) + mark * sin, y([p.x, p.y]) + mark * cos];
        let _ = writeln!(
            s,
            r#"<polygon points="{:.2},{:.2} {:.2},{:.2} {:.2},{:.2}" fill="{}"/>"#,
            tip[0],
            tip[1],
            left[0],
            left[1],
            right[0],
            right[1],
            colour(k)
        );
    }
    for (k, g) in goal.iter().enumerate().step_by(stride) {
        let _ = writeln!(
            s,
            r##"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="none" stroke="#333" stroke-width="1" data-goal="{k}"/>"##,
            x(*g) - mark,
            y(*g) - mark,
            2.0 * mark,
            2.0 * mark
        );
    }
    s.push_str("</svg>\n");
    s
}

/// The potential flow's coefficient curves (the text's Fig. 7): the real part of every
/// coefficient a_0 … a_{n−1} of the monic polynomial against the pseudo-time τ, solid,
/// and the imaginary part dashed where it is not zero.
pub fn coefficients_svg(title: &str, curves: &[(f64, Vec<num_complex::Complex64>)]) -> String {
    let n = curves.first().map_or(0, |c| c.1.len());
    let tau_end = curves.last().map_or(1.0, |c| c.0).max(1e-12);
    let complex: Vec<bool> = (0..n).map(|j| curves.iter().any(|c| c.1[j].im.abs() > 1e-9)).collect();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (_, a) in curves {
        for (j, x) in a.iter().enumerate() {
            lo = lo.min(x.re);
            hi = hi.max(x.re);
            if complex[j] {
                lo = lo.min(x.im);
                hi = hi.max(x.im);
            }
        }
    }
    if hi.is_nan() || lo.is_nan() || hi <= lo {
        (lo, hi) = (lo - 1.0, hi + 1.0);
    }
    let pad = 0.05 * (hi - lo);
    let (lo, hi) = (lo - pad, hi + pad);
    let (width, height) = (WIDTH, 520.0);
    let (left, right, top, bottom) = (70.0, 130.0, 40.0, 50.0);
    let x = |t: f64| left + (width - left - right) * t / tau_end;
    let y = |v: f64| height - bottom - (height - top - bottom) * (v - lo) / (hi - lo);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{left}" y="22" font-size="16">{} — coefficients of the potential path (Fig. 7)</text>"#,
        escape(title)
    );
    // Axes with five ticks each.
    let _ = writeln!(
        s,
        r##"<path d="M{left},{top} L{left},{:.1} L{:.1},{:.1}" stroke="#444" fill="none"/>"##,
        height - bottom,
        width - right,
        height - bottom
    );
    for i in 0..=5 {
        let t = tau_end * i as f64 / 5.0;
        let v = lo + (hi - lo) * i as f64 / 5.0;
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-size="11" text-anchor="middle" fill="#444">{t:.2}</text>"##,
            x(t),
            height - bottom + 16.0
        );
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-size="11" text-anchor="end" fill="#444">{v:.2}</text>"##,
            left - 6.0,
            y(v) + 4.0
        );
    }
    let _ = writeln!(
        s,
        r##"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle" fill="#444">pseudo-time τ</text>"##,
        0.5 * (left + width - right),
        height - 12.0
    );
    for j in 0..n {
        for (part, dashed) in [(0, false), (1, true)] {
            if dashed && !complex[j] {
                continue;
            }
            let mut d = String::new();
            for (i, (t, a)) in curves.iter().enumerate() {
                let v = if part == 0 { a[j].re } else { a[j].im };
                let _ = write!(d, "{}{:.2},{:.2}", if i == 0 { "M" } else { " L" }, x(*t), y(v));
            }
            let dash = if dashed { r#" stroke-dasharray="6 4""# } else { "" };
            let _ = writeln!(s, r#"<path d="{d}" stroke="{}" stroke-width="2" fill="none"{dash}/>"#, colour(j));
        }
        let last = curves.last().map_or(0.0, |c| c.1[j].re);
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="12" fill="{}">a{}{}</text>"#,
            width - right + 8.0,
            y(last) + 4.0,
            colour(j),
            j,
            if complex[j] { " (Im dashed)" } else { "" }
        );
    }
    s.push_str("</svg>\n");
    s
}
