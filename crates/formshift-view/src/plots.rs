//! The player's charts as one SVG: smallest separation, largest speed, largest
//! acceleration and (with obstacles) smallest clearance against time, each with its
//! threshold (2 × radius, the limits, the required clearance) and the verifier's
//! certified figure over continuous time marked where it is attained.

use crate::escape;
use crate::scene::Scene;
use std::fmt::Write;

const WIDTH: f64 = 860.0;
const CHART_HEIGHT: f64 = 150.0;
const LEFT: f64 = 70.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 24.0;
const BOTTOM: f64 = 26.0;
const TITLE: f64 = 34.0;

/// A number to four significant digits, as the page writes it.
pub fn short(x: f64) -> String {
    if !x.is_finite() {
        return "—".into();
    }
    let a = x.abs();
    if a == 0.0 {
        return "0".into();
    }
    if !(1e-3..1e6).contains(&a) {
        return format!("{x:.3e}");
    }
    // Within [1e-3, 1e6) the exponent is between -3 and 5: 0 to 6 decimals.
    let digits = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A round step (1, 2 or 5 × 10^k) giving about `count` intervals over `span`.
pub fn nice_step(span: f64, count: f64) -> f64 {
    let raw = span / count.max(1.0);
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    }
}

/// One chart's content.
struct Chart<'a> {
    title: &'a str,
    unit: &'a str,
    values: &'a [f64],
    threshold: Option<(f64, &'a str)>,
    /// (time, value, words) of the certified figure.
    certified: Option<(f64, f64, String)>,
}

fn chart(s: &mut String, top: f64, times: &[f64], duration: f64, c: &Chart) {
    let finite = c.values.iter().copied().filter(|v| v.is_finite());
    let extra = c.threshold.map(|t| t.0).into_iter().chain(c.certified.as_ref().map(|x| x.1));
    let all: Vec<f64> = finite.chain(extra).chain([0.0]).collect();
    let (mut hi, lo) = (
        all.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        all.iter().copied().fold(f64::INFINITY, f64::min),
    );
    if hi <= lo {
        hi = lo + 1.0;
    }
    hi += 0.06 * (hi - lo);
    let plot_h = CHART_HEIGHT - TOP - BOTTOM;
    let x = |t: f64| LEFT + t / duration * (WIDTH - LEFT - RIGHT);
    let y = |v: f64| top + TOP + (1.0 - (v - lo) / (hi - lo)) * plot_h;
    let _ = writeln!(
        s,
        r##"<text x="{LEFT}" y="{:.1}" font-size="13" fill="#222">{}</text>"##,
        top + 15.0,
        escape(c.title)
    );
    let _ = writeln!(
        s,
        r##"<rect x="{LEFT}" y="{:.1}" width="{:.1}" height="{plot_h:.1}" fill="none" stroke="#bbb"/>"##,
        top + TOP,
        WIDTH - LEFT - RIGHT
    );
    let step = nice_step(hi - lo, 4.0);
    let mut v = (lo / step).ceil() * step;
    while v <= hi {
        let _ = writeln!(
            s,
            r##"<line x1="{LEFT}" x2="{:.1}" y1="{:.1}" y2="{:.1}" stroke="#eee"/><text x="{:.1}" y="{:.1}" font-size="11" fill="#555" text-anchor="end">{}</text>"##,
            WIDTH - RIGHT,
            y(v),
            y(v),
            LEFT - 5.0,
            y(v) + 4.0,
            short(if v.abs() < step * 1e-9 { 0.0 } else { v })
        );
        v += step;
    }
    let _ = writeln!(
        s,
        r##"<text x="14" y="{:.1}" font-size="11" fill="#555" transform="rotate(-90 14 {:.1})" text-anchor="middle">{}</text>"##,
        top + TOP + plot_h / 2.0,
        top + TOP + plot_h / 2.0,
        escape(c.unit)
    );
    let tstep = nice_step(duration, 10.0);
    let mut t = 0.0;
    while t <= duration * (1.0 + 1e-9) {
        let _ = writeln!(
            s,
            r##"<line x1="{:.1}" x2="{:.1}" y1="{:.1}" y2="{:.1}" stroke="#eee"/><text x="{:.1}" y="{:.1}" font-size="11" fill="#555" text-anchor="middle">{}</text>"##,
            x(t),
            x(t),
            top + TOP,
            top + TOP + plot_h,
            x(t),
            top + TOP + plot_h + 14.0,
            short(t)
        );
        t += tstep;
    }
    let _ = writeln!(
        s,
        r##"<text x="{:.1}" y="{:.1}" font-size="11" fill="#555" text-anchor="end">t [s]</text>"##,
        WIDTH - RIGHT,
        top + CHART_HEIGHT - 2.0
    );
    if let Some((value, label)) = c.threshold {
        let _ = writeln!(
            s,
            r##"<line class="threshold" x1="{LEFT}" x2="{:.1}" y1="{:.1}" y2="{:.1}" stroke="#d00020" stroke-dasharray="6 4"/><text x="{:.1}" y="{:.1}" font-size="11" fill="#d00020" text-anchor="end">{} {}</text>"##,
            WIDTH - RIGHT,
            y(value),
            y(value),
            WIDTH - RIGHT - 3.0,
            y(value) - 4.0,
            escape(label),
            short(value)
        );
    }
    let mut d = String::new();
    for (i, (&t, &v)) in times.iter().zip(c.values).enumerate() {
        let v = if v.is_finite() { v } else { hi };
        let _ = write!(d, "{}{:.2},{:.2}", if i == 0 { "M" } else { " L" }, x(t), y(v));
    }
    let _ = writeln!(
        s,
        r##"<path class="series" d="{d}" fill="none" stroke="#1f4fa8" stroke-width="1.5"/>"##
    );
    if let Some((t, v, words)) = &c.certified {
        let _ = writeln!(
            s,
            r##"<circle class="certified" cx="{:.2}" cy="{:.2}" r="4" fill="#000"/><text x="{:.1}" y="{:.1}" font-size="11" fill="#000" text-anchor="end">● {}</text>"##,
            x(*t),
            y(*v),
            WIDTH - RIGHT,
            top + 15.0,
            escape(words)
        );
    }
}

/// The charts of `scene` as one SVG.
pub fn svg(scene: &Scene) -> String {
    let h = &scene.header;
    let report = h.report.as_ref();
    let series = &h.series;
    let mut charts = Vec::new();
    if let Some(values) = &series.separation {
        charts.push(Chart {
            title: "smallest distance between two agents",
            unit: "m",
            values,
            threshold: (h.radius > 0.0).then_some((2.0 * h.radius, "2 × radius")),
            certified: report.and_then(|r| r.separation.as_ref()).map(|s| {
                let words = format!(
                    "certified ≥ {} m; {} m at t = {} s, agents {} and {}",
                    short(s.min),
                    short(s.attained),
                    short(s.at_t),
                    s.agents.0,
                    s.agents.1
                );
                (s.at_t, s.attained, words)
            }),
        });
    }
    let extremum = |e: &formshift_verify::Extremum, unit: &str| {
        let words = format!(
            "≤ {} {unit}; {} at t = {} s, agent {}",
            short(e.bound),
            short(e.attained),
            short(e.at_t),
            e.agent
        );
        (e.at_t, e.attained, words)
    };
    charts.push(Chart {
        title: "largest speed",
        unit: "m/s",
        values: &series.speed,
        threshold: h.max_speed.map(|v| (v, "limit")),
        certified: report.map(|r| extremum(&r.speed, "m/s")),
    });
    charts.push(Chart {
        title: "largest acceleration",
        unit: "m/s²",
        values: &series.accel,
        threshold: h.max_accel.map(|v| (v, "limit")),
        certified: report.map(|r| extremum(&r.acceleration, "m/s²")),
    });
    if let Some(values) = &series.clearance {
        charts.push(Chart {
            title: "smallest clearance to an obstacle",
            unit: "m",
            values,
            threshold: Some((h.clearance, "required")),
            certified: report.and_then(|r| r.clearance.as_ref()).map(|c| {
                let words = format!(
                    "certified ≥ {} m; {} m at t = {} s, agent {}, obstacle {}",
                    short(c.min),
                    short(c.attained),
                    short(c.at_t),
                    c.agent,
                    c.obstacle
                );
                (c.at_t, c.attained, words)
            }),
        });
    }
    let height = TITLE + CHART_HEIGHT * charts.len() as f64 + 24.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" viewBox="0 0 {WIDTH} {height}" font-family="sans-serif">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r##"<text x="{LEFT}" y="22" font-size="16" fill="#111">{} — {} agents, {}-D, T = {} s</text>"##,
        escape(&h.name),
        h.agents,
        h.dimension,
        short(h.duration)
    );
    for (i, c) in charts.iter().enumerate() {
        chart(&mut s, TITLE + CHART_HEIGHT * i as f64, &h.times, h.duration, c);
    }
    let _ = writeln!(
        s,
        r##"<text x="{LEFT}" y="{:.1}" font-size="11" fill="#555">blue: the figure at {} instants ({}); ● the verifier's over continuous time; red dashed: the threshold</text>"##,
        height - 8.0,
        h.times.len(),
        escape(&h.basis)
    );
    s.push_str("</svg>\n");
    s
}
