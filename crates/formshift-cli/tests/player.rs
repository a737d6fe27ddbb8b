//! The HTML player in a real browser (headless Chromium): on every shipped example's
//! plan, the page loads with no console message, no error and no request; seeking to
//! several times draws the agents where the plan puts them and reads out the plan's
//! closest pair; a screenshot shows the agents' colours at their places.

mod common;
use common::*;
use formshift::geometry::closest_pair;
use formshift::path::GroupPath;
use formshift::plan::AnyPlan;
use formshift::scenario::{AnyScenario, Format};
use formshift_view::browser::{probe_output, with_probe, Chromium};
use serde_json::Value;
use std::path::{Path, PathBuf};

const WINDOW: (u32, u32) = (1200, 900);

fn chromium() -> Chromium {
    Chromium::find()
        .expect("the player's tests need headless Chromium: `apt-get install chromium` (bash .ci/setup does it), or set FORMSHIFT_CHROMIUM")
}

/// Once the page has loaded: fixes the view's height (the screenshot lays the page out
/// again at the window's full height), seeks to the first, a third, two thirds and the
/// last sample, a midpoint between two samples and the instant of the certified
/// closest approach, and writes what the page shows at each into `<pre id="probe">`;
/// then turns trails and paths off and seeks to the second time again, for the
/// screenshot.
const PROBE: &str = r#"
window.addEventListener("load", () => setTimeout(function () {
  const f = window.formshift;
  const out = { errors: f ? f.errors.slice() : ["window.formshift is missing"], seeks: [] };
  if (f) {
    document.getElementById("view").style.height = "480px";
    window.dispatchEvent(new Event("resize"));
    const ts = f.scene.times, M = ts.length, h = Math.floor(M / 2);
    const times = [0, Math.floor(M / 3), Math.floor((2 * M) / 3), M - 1].map((i) => ts[i]);
    times.push(0.5 * (ts[h - 1] + ts[h]));
    if (f.scene.report && f.scene.report.separation) times.push(f.scene.report.separation.at_t);
    for (const t of times) {
      f.seek(t);
      out.seeks.push({ t: f.time(), positions: f.positions(), screen: f.screen(), closest: f.closest(),
        clock: document.getElementById("clock").textContent, readout: document.getElementById("closest").textContent });
    }
    out.rect = f.canvasRect();
    out.radius = f.agentRadius();
    out.samples = M;
    out.charts = f.charts();
    out.colours = Array.from({ length: f.scene.agents }, (_, k) => f.colour(k));
    f.setTrails(false);
    f.setPaths(false);
    f.seek(out.seeks[1].t);
  }
  out.resources = performance.getEntriesByType("resource").map((e) => e.name);
  const pre = document.createElement("pre");
  pre.id = "probe";
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
}, 100));
"#;

/// The page's own report of a probe run, with Chromium's log checked: no console
/// message (an uncaught error is one), no error seen by the page, no request.
fn probe(browser: &Chromium, page: &Path, dir: &Path) -> Value {
    let probed = dir.join("probed.html");
    let html = std::fs::read_to_string(page).expect("the page");
    std::fs::write(&probed, with_probe(&html, PROBE)).expect("write the probed page");
    let run = browser
        .run(&probed, "", WINDOW, Some(2000), Some(&dir.join("shot.png")), &dir.join("profile"))
        .expect("Chromium runs");
    assert!(
        run.console().is_empty(),
        "{}: console messages: {:?}",
        page.display(),
        run.console()
    );
    let text = probe_output(&run.document).unwrap_or_else(|| panic!("{}: no probe output; log:\n{}", page.display(), run.log));
    let out: Value = serde_json::from_str(&text).expect("the probe's JSON");
    assert_eq!(out["errors"], Value::Array(vec![]), "{}: errors", page.display());
    assert_eq!(out["resources"], Value::Array(vec![]), "{}: requests", page.display());
    out
}

fn points(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|p| {
            p.as_array()
                .expect("a point")
                .iter()
                .map(|x| x.as_f64().expect("a number"))
                .collect()
        })
        .collect()
}

/// Least-squares affine map from `world` (D coordinates) to `screen` (2): its largest
/// residual in pixels, and the map's rows [a_1 … a_D, b] per screen coordinate.
fn affine_fit(world: &[Vec<f64>], screen: &[Vec<f64>]) -> (f64, Vec<Vec<f64>>) {
    let d = world[0].len() + 1;
    let row = |w: &Vec<f64>| w.iter().copied().chain([1.0]).collect::<Vec<f64>>();
    // Normal equations, with a tiny ridge so that flat formations (a line, a plane in
    // space) still give a map; the residual judges it.
    let mut a = vec![vec![0.0; d]; d];
    let mut rhs = vec![vec![0.0; d]; 2];
    for (w, s) in world.iter().zip(screen) {
        let r = row(w);
        for i in 0..d {
            for j in 0..d {
                a[i][j] += r[i] * r[j];
            }
            for c in 0..2 {
                rhs[c][i] += r[i] * s[c];
            }
        }
    }
    let ridge = 1e-9 * (0..d).map(|i| a[i][i]).fold(0.0, f64::max);
    for (i, row) in a.iter_mut().enumerate() {
        row[i] += ridge;
    }
    let maps: Vec<Vec<f64>> = rhs.iter().map(|b| solve(a.clone(), b.clone())).collect();
    let residual = world
        .iter()
        .zip(screen)
        .map(|(w, s)| {
            let r = row(w);
            (0..2)
                .map(|c| (r.iter().zip(&maps[c]).map(|(x, m)| x * m).sum::<f64>() - s[c]).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    (residual, maps)
}

/// Least-squares fit of sx = a x + b y + c, sy = b x − a y + d (a uniform scale, a
/// turn and the mirror of y, as a picture from above draws): its largest residual in
/// pixels, and [a, b].
fn mirrored_similarity_fit(world: &[Vec<f64>], screen: &[Vec<f64>]) -> (f64, [f64; 2]) {
    let rows = |w: &Vec<f64>| [[w[0], w[1], 1.0, 0.0], [-w[1], w[0], 0.0, 1.0]];
    let mut a = vec![vec![0.0; 4]; 4];
    let mut rhs = vec![0.0; 4];
    for (w, s) in world.iter().zip(screen) {
        for (row, value) in rows(w).iter().zip(s) {
            for i in 0..4 {
                for j in 0..4 {
                    a[i][j] += row[i] * row[j];
                }
                rhs[i] += row[i] * value;
            }
        }
    }
    let m = solve(a, rhs);
    let residual = world
        .iter()
        .zip(screen)
        .flat_map(|(w, s)| {
            rows(w)
                .map(|row| (0..4).map(|i| row[i] * m[i]).sum::<f64>())
                .into_iter()
                .zip(s.clone())
        })
        .map(|(fit, value)| (fit - value).abs())
        .fold(0.0, f64::max);
    (residual, [m[0], m[1]])
}

/// Gaussian elimination with partial pivoting.
fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let d = b.len();
    for col in 0..d {
        let pivot = (col..d).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs())).expect("rows");
        a.swap(col, pivot);
        b.swap(col, pivot);
        let pivot_row = a[col].clone();
        for r in col + 1..d {
            let f = a[r][col] / pivot_row[col];
            for (x, p) in a[r].iter_mut().zip(&pivot_row).skip(col) {
                *x -= f * p;
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = vec![0.0; d];
    for r in (0..d).rev() {
        x[r] = (b[r] - (r + 1..d).map(|c| a[r][c] * x[c]).sum::<f64>()) / a[r][r];
    }
    x
}

/// The plan's motion: every agent's position at time t.
struct Plan<const D: usize> {
    motion: formshift::plan::PlanMotion<D>,
}

impl<const D: usize> Plan<D> {
    fn load(plan: &AnyPlan, scenario: &AnyScenario) -> Plan<D> {
        let start = (!plan.holds_start()).then(|| scenario.start_formation::<D>().expect("the scenario's start"));
        Plan {
            motion: plan.motion::<D>(start).expect("the plan's motion"),
        }
    }

    fn at(&self, t: f64) -> Vec<[f64; D]> {
        let s = self.motion.law().s(t);
        (0..self.motion.agent_count()).map(|k| self.motion.position(k, s)).collect()
    }

    fn duration(&self) -> f64 {
        self.motion.law().duration()
    }
}

/// Checks one seek of the page against the plan: positions to float32 at sample
/// instants (within the linear interpolation's error between them), the closest pair
/// and its readout, the clock, and the drawing (an affine image of the positions).
fn check_seek<const D: usize>(stem: &str, plan: &Plan<D>, seek: &Value, interpolation: f64) -> Vec<Vec<f64>> {
    let t = seek["t"].as_f64().expect("t");
    let shown = points(&seek["positions"]);
    let exact = plan.at(t);
    let largest = exact.iter().flatten().fold(1.0_f64, |m, x| m.max(x.abs()));
    let tolerance = 4.0 * f64::from(f32::EPSILON) * largest + interpolation;
    let error = shown
        .iter()
        .zip(&exact)
        .map(|(s, e)| s.iter().zip(e).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max);
    assert_eq!(shown.len(), exact.len(), "{stem}: one position per agent");
    assert!(
        error <= tolerance,
        "{stem} at t = {t}: positions {error:e} from the plan's (allowed {tolerance:e})"
    );
    let clock = seek["clock"].as_str().expect("clock");
    assert!(clock.starts_with(&format!("t = {t:.3} s")), "{stem}: the clock says {clock} at {t}");
    if let Some((i, j, d)) = closest_pair(&exact) {
        let page = &seek["closest"];
        let distance = page["distance"].as_f64().expect("the page's closest distance");
        assert!(
            (distance - d).abs() <= 2.0 * tolerance,
            "{stem} at t = {t}: closest {distance} on the page, {d} in the plan"
        );
        let (pi, pj) = (page["i"].as_u64().expect("i") as usize, page["j"].as_u64().expect("j") as usize);
        let dist = |a: usize, b: usize| (0..D).map(|c| (exact[a][c] - exact[b][c]).powi(2)).sum::<f64>().sqrt();
        // A tie may name another pair, at the same distance.
        assert!(
            (pi, pj) == (i, j) || (dist(pi, pj) - d).abs() <= 2.0 * tolerance,
            "{stem} at t = {t}: the page's closest pair ({pi}, {pj}), the plan's ({i}, {j})"
        );
        let readout = seek["readout"].as_str().expect("readout");
        assert!(readout.contains(&format!("agents {pi} and {pj}")), "{stem}: readout {readout}");
    }
    let screen = points(&seek["screen"]);
    if exact.len() > D {
        // Against the positions the page drew (checked against the plan above).
        let world = &shown;
        let (residual, _) = affine_fit(world, &screen);
        assert!(
            residual < 0.75,
            "{stem} at t = {t}: the drawing is {residual} px off an affine image of the plan"
        );
        if D == 2 {
            // From above: x to the right, y up, one scale (sx = a x + b y + c,
            // sy = b x − a y + d with b = 0).
            let (residual, [a, b]) = mirrored_similarity_fit(world, &screen);
            assert!(residual < 0.75, "{stem} at t = {t}: {residual} px off a similarity");
            assert!(
                a > 0.0 && b.abs() <= 1e-6 * a,
                "{stem}: the view turned or mirrored: a = {a}, b = {b}"
            );
        }
    }
    screen
}

/// A pixel at (x, y): RGB.
fn pixel(image: &(Vec<u8>, png::OutputInfo), x: f64, y: f64) -> [i32; 3] {
    let (data, info) = image;
    let channels = info.color_type.samples();
    let (xi, yi) = (x.round() as usize, y.round() as usize);
    let at = (yi * info.width as usize + xi) * channels;
    [data[at] as i32, data[at + 1] as i32, data[at + 2] as i32]
}

fn read_png(path: &Path) -> (Vec<u8>, png::OutputInfo) {
    let decoder = png::Decoder::new(std::fs::File::open(path).expect("the screenshot"));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut data = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut data).expect("a frame");
    (data, info)
}

/// The probe's screenshot, at its second seek with trails and paths off: every agent's
/// centre (from the probe's drawing) has a saturated colour, nine in ten at least
/// their own; the picture is not blank.
fn check_screenshot(stem: &str, dir: &Path, probe: &Value) {
    let seek = &probe["seeks"][1];
    let image = read_png(&dir.join("shot.png"));
    let rect = points(&Value::Array(vec![probe["rect"].clone()]))[0].clone();
    let screen = points(&seek["screen"]);
    let colours = points(&probe["colours"]);
    let (mut coloured, mut own) = (0, 0);
    for (k, s) in screen.iter().enumerate() {
        let (x, y) = (rect[0] + s[0], rect[1] + s[1]);
        if !(0.0..f64::from(WINDOW.0)).contains(&x) || !(0.0..f64::from(WINDOW.1)).contains(&y) {
            continue;
        }
        let p = pixel(&image, x, y);
        if p.iter().max().expect("rgb") - p.iter().min().expect("rgb") >= 40 {
            coloured += 1;
        }
        if (0..3).all(|c| (p[c] - colours[k][c] as i32).abs() <= 40) {
            own += 1;
        }
    }
    let drawn = screen.len();
    assert_eq!(
        coloured, drawn,
        "{stem}: {coloured} of {drawn} agents' centres are coloured in the screenshot"
    );
    // In space a nearer agent may cover another.
    assert!(own * 10 >= drawn * 9, "{stem}: {own} of {drawn} agents in their own colour");
    let (data, info) = &image;
    let channels = info.color_type.samples();
    let inked = data.chunks(channels).filter(|p| p[..3].iter().any(|&c| c < 200)).count();
    let total = (info.width * info.height) as usize;
    assert!(
        inked * 100 > total,
        "{stem}: the screenshot is blank ({inked} of {total} pixels inked)"
    );
}

/// The example's scenario file.
fn scenario_of(stem: &str) -> PathBuf {
    ["toml", "json"]
        .iter()
        .map(|e| example(&format!("{stem}.{e}")))
        .find(|p| p.exists())
        .expect("the example's scenario")
}

fn check_example<const D: usize>(browser: &Chromium, stem: &str, plan_file: &Path, scenario_file: &Path, dir: &Path) {
    let page = dir.join(format!("{stem}.html"));
    let (code, out, err) = run(bin()
        .arg("view")
        .arg(plan_file)
        .arg("--scenario")
        .arg(scenario_file)
        .arg("--html")
        .arg(&page));
    assert_eq!(code, 0, "{stem}: view: {out}{err}");
    let plan = AnyPlan::from_json(&std::fs::read_to_string(plan_file).expect("plan")).expect("a plan");
    let text = std::fs::read_to_string(scenario_file).expect("scenario");
    let name = scenario_file.display().to_string();
    let scenario = AnyScenario::parse(&text, Format::of_path(&name), &name).expect("the scenario");
    let expected = Plan::<D>::load(&plan, &scenario);
    let probed = probe(browser, &page, dir);
    let samples = probed["samples"].as_u64().expect("samples") as usize;
    let report = probed["seeks"].as_array().expect("seeks");
    assert!(report.len() >= 5, "{stem}: seeks");
    // Between samples the page interpolates linearly: off the motion by at most
    // a_max dt² / 8, a_max bounded here by second differences of the plan.
    let dt = expected.duration() / (samples - 1) as f64;
    let accel = (1..samples - 1)
        .map(|i| {
            let (a, b, c) = (
                expected.at((i - 1) as f64 * dt),
                expected.at(i as f64 * dt),
                expected.at((i + 1) as f64 * dt),
            );
            (0..a.len())
                .map(|k| (0..D).map(|x| (a[k][x] - 2.0 * b[k][x] + c[k][x]).abs()).fold(0.0, f64::max))
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
        / (dt * dt);
    for (s, seek) in report.iter().enumerate() {
        let t = seek["t"].as_f64().expect("t");
        let on_sample = ((t / dt).round() * dt - t).abs() <= 1e-9 * expected.duration();
        let interpolation = if on_sample { 0.0 } else { 2.0 * accel * dt * dt / 8.0 };
        check_seek(&format!("{stem} seek {s}"), &expected, seek, interpolation);
    }
    let charts = probed["charts"].as_array().expect("charts").len();
    let want = 3 + usize::from(!scenario.obstacles().0.is_empty()) - usize::from(expected.motion.agent_count() < 2);
    assert_eq!(charts, want, "{stem}: charts {:?}", probed["charts"]);
    check_screenshot(stem, dir, &probed);
}

#[test]
fn every_example_plays_in_a_real_browser_where_its_plan_puts_the_agents() {
    let browser = chromium();
    let references = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference");
    let mut stems: Vec<String> = std::fs::read_dir(&references)
        .expect("references")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|s| references.join(s).join("plan.json").exists())
        .collect();
    stems.sort();
    assert!(stems.len() >= 20, "the examples with plans: {stems:?}");
    for stem in &stems {
        let dir = scratch("player", stem);
        let plan_file = references.join(stem).join("plan.json");
        let scenario_file = scenario_of(stem);
        let plan = AnyPlan::from_json(&std::fs::read_to_string(&plan_file).expect("plan")).expect("a plan");
        match plan.dimension() {
            2 => check_example::<2>(&browser, stem, &plan_file, &scenario_file, &dir),
            _ => check_example::<3>(&browser, stem, &plan_file, &scenario_file, &dir),
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// Runs `script` (which must write `<pre id="probe">`) on `page` after it loaded; the
/// probe's JSON, the log checked as in [`probe`].
fn run_script(browser: &Chromium, page: &Path, dir: &Path, script: &str, budget_ms: u32) -> Value {
    let probed = dir.join("scripted.html");
    let html = std::fs::read_to_string(page).expect("the page");
    let wrapped = format!(
        "window.addEventListener(\"load\", () => setTimeout(function () {{\n{script}\n}}, 50));\n\
         function report(out) {{ const pre = document.createElement(\"pre\"); pre.id = \"probe\"; \
         pre.textContent = JSON.stringify(out); document.body.appendChild(pre); }}"
    );
    std::fs::write(&probed, with_probe(&html, &wrapped)).expect("write the page");
    let run = browser
        .run(&probed, "", WINDOW, Some(budget_ms), None, &dir.join("profile"))
        .expect("Chromium runs");
    assert!(run.console().is_empty(), "console messages: {:?}", run.console());
    let text = probe_output(&run.document).unwrap_or_else(|| panic!("no probe output; log:\n{}", run.log));
    serde_json::from_str(&text).expect("the probe's JSON")
}

#[test]
fn the_controls_play_step_seek_and_show_an_agent() {
    let browser = chromium();
    let dir = scratch("player", "controls");
    let page = dir.join("ball.html");
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(example("homotopy-drones-round-a-ball-3d.toml"))
        .arg("--html")
        .arg(&page));
    assert_eq!(code, 0, "{out}{err}");
    let script = r##"
      const f = window.formshift, out = { errors: f.errors };
      const key = (k, shift) => document.dispatchEvent(new KeyboardEvent("keydown", { key: k, shiftKey: !!shift, bubbles: true }));
      const frame = f.scene.times[1] - f.scene.times[0];
      key("ArrowRight"); out.oneFrame = f.time() / frame;
      key("ArrowRight", true); out.elevenFrames = f.time() / frame;
      key("ArrowLeft"); out.tenFrames = f.time() / frame;
      key("End"); out.end = f.time();
      key("Home"); out.home = f.time();
      // A click on the first chart at 3/4 of its time axis seeks there.
      const chart = document.querySelector("#charts canvas"), r = chart.getBoundingClientRect();
      const left = 64, right = 14;
      chart.dispatchEvent(new MouseEvent("click", { clientX: r.left + left + 0.75 * (r.width - left - right), clientY: r.top + 40, bubbles: true }));
      out.chartSeek = f.time() / f.scene.duration;
      // The summary's link goes to the certified closest approach.
      document.getElementById("closest-approach").click();
      out.approach = f.time() - f.scene.report.separation.at_t;
      // Hovering over an agent shows its index, position, speed and goal.
      f.seek(0.5 * f.scene.duration);
      const s = f.screen()[3], c = f.canvasRect();
      document.getElementById("view").dispatchEvent(new MouseEvent("mousemove", { clientX: c[0] + s[0], clientY: c[1] + s[1], bubbles: true }));
      out.speed3 = f.speeds()[3];
      setTimeout(() => {
        const tipEl = document.getElementById("tip");
        out.tip = tipEl.hidden ? null : tipEl.textContent;
        // The front view draws x to the right and z up, whatever y.
        f.setView("front");
        f.seek(0.5 * f.scene.duration);
        out.front = { positions: f.positions(), screen: f.screen() };
        // Playing at ×10 moves time on ten times as fast (headless Chromium draws no
        // animation frames under virtual time: the page's frame step is called here),
        // and stops at the end.
        f.seek(0); f.setRate(10); key(" ");
        out.playing = f.isPlaying();
        f.advance(100);
        out.after = f.time();
        key(" "); out.paused = !f.isPlaying();
        key(" "); f.advance(1e6);
        out.stoppedAt = f.time(); out.stopped = !f.isPlaying();
        report(out);
      }, 100);
    "##;
    let out = run_script(&browser, &page, &dir, script, 3000);
    assert_eq!(out["errors"], Value::Array(vec![]), "errors");
    let close = |key: &str, want: f64| {
        let got = out[key].as_f64().unwrap_or(f64::NAN);
        assert!((got - want).abs() < 1e-6, "{key}: {got}, want {want}");
    };
    close("oneFrame", 1.0);
    close("elevenFrames", 11.0);
    close("tenFrames", 10.0);
    close("end", 20.0);
    close("home", 0.0);
    let chart = out["chartSeek"].as_f64().expect("chart seek");
    assert!((chart - 0.75).abs() < 0.01, "the chart click seeks to 3/4: {chart}");
    close("approach", 0.0);
    let tip = out["tip"].as_str().expect("a tip over agent 3");
    assert!(tip.starts_with("agent 3\n"), "{tip}");
    for line in ["position (", "speed ", "start ", "goal "] {
        assert!(tip.contains(line), "{line} in {tip}");
    }
    let speed = out["speed3"].as_f64().expect("speed");
    assert!(
        tip.contains(&format!("speed    {}", &format!("{speed:.6}")[..3])),
        "the speed {speed} in {tip}"
    );
    let (world, screen) = (points(&out["front"]["positions"]), points(&out["front"]["screen"]));
    let xz: Vec<Vec<f64>> = world.iter().map(|p| vec![p[0], -p[2]]).collect();
    let (residual, [a, b]) = mirrored_similarity_fit(&xz.iter().map(|p| vec![p[0], -p[1]]).collect::<Vec<_>>(), &screen);
    assert!(
        residual < 0.75 && a > 0.0 && b.abs() < 1e-6 * a,
        "front view: x right, z up ({residual}, {a}, {b})"
    );
    assert_eq!(out["playing"], Value::Bool(true), "space plays");
    close("after", 1.0);
    assert_eq!(out["paused"], Value::Bool(true), "space pauses");
    close("stoppedAt", 20.0);
    assert_eq!(out["stopped"], Value::Bool(true), "playing stops at the end");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_trajectory_csv_plays_its_own_samples() {
    let browser = chromium();
    let dir = scratch("player", "csv");
    let csv = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/square-to-line/traj.csv");
    let page = dir.join("csv.html");
    let (code, out, err) = run(bin()
        .arg("view")
        .arg(&csv)
        .arg("--scenario")
        .arg(example("square-to-line.toml"))
        .args(["--samples", "21", "--html"])
        .arg(&page));
    assert_eq!(code, 0, "{out}{err}");
    let script = r#"
      const f = window.formshift, out = { errors: f.errors, times: f.scene.times, positions: [] };
      for (const t of f.scene.times) { f.seek(t); out.positions.push(f.positions()); }
      out.source = f.scene.source;
      report(out);
    "#;
    let out = run_script(&browser, &page, &dir, script, 2000);
    assert_eq!(out["errors"], Value::Array(vec![]), "errors");
    let text = std::fs::read_to_string(&csv).expect("csv");
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().expect("a number")).collect())
        .collect();
    let times = out["times"].as_array().expect("times");
    assert_eq!(times.len(), 21, "the page holds the 21 samples asked for");
    let mut compared = 0;
    for row in &rows {
        let i = times
            .iter()
            .position(|t| (t.as_f64().expect("t") - row[0]).abs() < 1e-12)
            .expect("each CSV time is a page sample");
        let k = row[1] as usize;
        let shown = points(&out["positions"][i])[k].clone();
        for c in 0..2 {
            assert!(
                (shown[c] - row[2 + c]).abs() <= 4.0 * f64::from(f32::EPSILON) * row[2 + c].abs().max(1.0),
                "t = {}, agent {k}: {} on the page, {} in the CSV",
                row[0],
                shown[c],
                row[2 + c]
            );
        }
        compared += 1;
    }
    assert_eq!(compared, 21 * 4, "every row compared");
    assert!(
        out["source"].as_str().expect("source").contains("traj.csv"),
        "the page names its source"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_exits_2_naming_the_file_and_writes_no_page() {
    let dir = scratch("player", "bad");
    let page = dir.join("page.html");
    let garbage = dir.join("garbage.json");
    std::fs::write(&garbage, "{\"format\": \"nothing\"}").expect("write");
    let plan = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/square-to-line/plan.json");
    let continuum = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/continuum-rotate-circle/plan.json");
    let cases: Vec<(Vec<std::ffi::OsString>, &str)> = vec![
        (vec![garbage.clone().into(), "--html".into(), page.clone().into()], "garbage.json"),
        (
            vec![dir.join("missing.json").into(), "--html".into(), page.clone().into()],
            "missing.json",
        ),
        (vec![plan.clone().into()], "--html"),
        (vec![plan.clone().into(), "--html".into(), plan.clone().into()], "same file"),
        (
            vec![
                plan.clone().into(),
                "--samples".into(),
                "1".into(),
                "--html".into(),
                page.clone().into(),
            ],
            "--samples",
        ),
        (
            vec![plan.clone().into(), "--radius=-1".into(), "--html".into(), page.clone().into()],
            "--radius",
        ),
        (vec![continuum.into(), "--html".into(), page.clone().into()], "--scenario"),
    ];
    for (args, named) in cases {
        let (code, out, err) = run(bin().arg("view").args(&args));
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert!(err.contains(named), "{args:?}: the message names {named}: {err}");
        assert!(!page.exists(), "{args:?}: no page written");
    }
    // A refused plan writes no page either.
    let (code, out, err) = run(bin().arg("plan").arg(example("axis-swap-straight.toml")).arg("--html").arg(&page));
    assert_eq!(code, 1, "{out}{err}");
    assert!(!page.exists(), "a refused plan writes no page");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_pictures_mark_the_closest_approach_and_chart_the_figures() {
    let dir = scratch("player", "pictures");
    let (svg, plots) = (dir.join("door.svg"), dir.join("plots.svg"));
    let (code, out, err) = run(bin()
        .arg("plan")
        .arg(example("obstacles-through-a-door.toml"))
        .args(["--json", "--svg"])
        .arg(&svg)
        .arg("--plots")
        .arg(&plots));
    assert_eq!(code, 0, "{out}{err}");
    let summary: Value = serde_json::from_str(&out).expect("the summary");
    let separation = &summary["verification"]["separation"];
    let (i, j) = (separation["agents"][0].clone(), separation["agents"][1].clone());
    let picture = std::fs::read_to_string(&svg).expect("svg");
    assert!(picture.contains("class=\"closest\""), "the closest approach is marked");
    assert!(picture.contains(&format!("agents {i}, {j}:")), "with the verifier's pair {i}, {j}");
    for axis in ["x [m]", "y [m]"] {
        assert!(picture.contains(axis), "the axis {axis}");
    }
    assert!(picture.contains("red: the closest approach"), "the legend says so");
    let charts = std::fs::read_to_string(&plots).expect("plots");
    assert_eq!(
        charts.matches("class=\"series\"").count(),
        4,
        "separation, speed, acceleration, clearance"
    );
    assert_eq!(charts.matches("class=\"certified\"").count(), 4, "each with the verifier's figure");
    assert!(
        charts.contains("2 × radius 0.4") && charts.contains("required 0.2"),
        "the thresholds"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn ten_thousand_agents_open_with_fewer_samples_and_the_page_says_so() {
    let browser = chromium();
    let dir = scratch("player", "ten-thousand");
    // A 100 × 100 grid moving 50 m along x in 60 s: straight lines, 1 m apart.
    let mut csv = String::from("t,agent,x,y\n");
    for (t, shift) in [(0.0, 0.0), (60.0, 50.0)] {
        for k in 0..10_000 {
            csv.push_str(&format!("{t},{k},{},{}\n", (k % 100) as f64 + shift, (k / 100) as f64));
        }
    }
    let input = dir.join("grid.csv");
    std::fs::write(&input, csv).expect("write");
    let page = dir.join("grid.html");
    let (code, out, err) = run(bin().arg("view").arg(&input).arg("--html").arg(&page));
    assert_eq!(code, 0, "{out}{err}");
    let size = std::fs::metadata(&page).expect("the page").len();
    assert!(size < 25_000_000, "the page is {size} bytes");
    let script = r#"
      const f = window.formshift, out = { errors: f.errors, samples: f.scene.times.length, reduced: f.scene.reduced };
      out.notes = document.getElementById("notes").textContent;
      f.seek(30);
      out.closest = f.closest();
      out.first = f.positions()[0];
      report(out);
    "#;
    let out = run_script(&browser, &page, &dir, script, 5000);
    assert_eq!(out["errors"], Value::Array(vec![]), "errors");
    assert_eq!(out["samples"], 90, "1.8 M coordinates / (10⁴ × 2)");
    assert_eq!(out["reduced"], Value::Bool(true), "reduced");
    let notes = out["notes"].as_str().expect("notes");
    assert!(
        notes.contains("With 10000 agents it holds fewer samples than the default 600"),
        "{notes}"
    );
    let distance = out["closest"]["distance"].as_f64().expect("closest");
    assert!((distance - 1.0).abs() < 1e-5, "the grid's spacing: {distance}");
    let first = points(&Value::Array(vec![out["first"].clone()]))[0].clone();
    assert!(
        (first[0] - 25.0).abs() < 1e-5 && first[1].abs() < 1e-9,
        "agent 0 halfway: {first:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The scene header a page holds.
fn scene_of(page: &Path) -> Value {
    let html = std::fs::read_to_string(page).expect("the page");
    let start = html.find("<script id=\"scene\" type=\"application/json\">").expect("the scene") + 43;
    let end = start + html[start..].find("</script>").expect("its end");
    serde_json::from_str(&html[start..end].replace("<\\/", "</")).expect("the scene's JSON")
}

#[test]
fn a_plan_file_shows_the_same_group_outlines_as_its_planner() {
    let references = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference");
    for stem in [
        "obstacles-through-a-door",
        "obstacles-placed-boxes",
        "obstacles-square-to-rectangle",
        "homotopy-drones-through-a-window-3d",
    ] {
        let dir = scratch("player", &format!("outlines-{stem}"));
        let scenario = scenario_of(stem);
        let (planned, viewed, plan) = (dir.join("planned.html"), dir.join("viewed.html"), dir.join("plan.json"));
        let (code, out, err) = run(bin().arg("plan").arg(&scenario).arg("--out").arg(&plan).arg("--html").arg(&planned));
        assert_eq!(code, 0, "{stem}: {out}{err}");
        let (code, out, err) = run(bin()
            .arg("view")
            .arg(&plan)
            .arg("--scenario")
            .arg(&scenario)
            .arg("--html")
            .arg(&viewed));
        assert_eq!(code, 0, "{stem}: {out}{err}");
        let (a, b) = (scene_of(&planned), scene_of(&viewed));
        let outlines = a["rings"].as_array().map_or(0, Vec::len) + a["discs"].as_array().map_or(0, Vec::len);
        assert!(outlines > 0, "{stem}: the plan has the group's outlines");
        for key in ["rings", "discs", "obstacles", "times", "series", "radius", "clearance"] {
            assert_eq!(a[key], b[key], "{stem}: {key} from the plan file as from the planner");
        }
        assert!(references.join(stem).exists(), "{stem} is a shipped example");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// `formshift export`'s printed deviation from the plan (m).
fn printed_deviation(stdout: &str) -> f64 {
    let line = stdout
        .lines()
        .find(|l| l.contains("largest deviation from the plan"))
        .expect("the deviation line");
    line.split("largest deviation from the plan ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|x| x.parse().ok())
        .expect("a figure")
}

#[test]
fn every_export_format_plays_where_the_plan_puts_the_agents() {
    let browser = chromium();
    let references = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference");
    for stem in ["homotopy-drones-round-a-ball-3d", "square-to-circle-limits"] {
        let dir = scratch("player", &format!("exports-{stem}"));
        let plan_file = references.join(stem).join("plan.json");
        let scenario_file = scenario_of(stem);
        let plan = AnyPlan::from_json(&std::fs::read_to_string(&plan_file).expect("plan")).expect("a plan");
        let text = std::fs::read_to_string(&scenario_file).expect("scenario");
        let name = scenario_file.display().to_string();
        let scenario = AnyScenario::parse(&text, Format::of_path(&name), &name).expect("the scenario");
        let exports: [(&str, &[&str], &str); 4] = [
            ("crazyswarm", &[], "csvs"),
            ("cflib", &[], "cflib.json"),
            ("cflib", &["--compressed"], "compressed.json"),
            ("skyc", &[], "show.skyc"),
        ];
        for (format, extra, out) in exports {
            let file = dir.join(out);
            let (code, stdout, err) = run(bin()
                .arg("export")
                .arg(&plan_file)
                .args(["--format", format, "--altitude", "1.5", "--out"])
                .arg(&file)
                .args(extra));
            assert_eq!(code, 0, "{stem} {out}: {stdout}{err}");
            // Millimetres and milliseconds for the compressed format and float32 for
            // the Crazyflie's: within a few millimetres of the fit.
            let allowed = printed_deviation(&stdout) + 3e-3;
            let page = dir.join(format!("{out}.html"));
            let (code, o, e) = run(bin()
                .arg("view")
                .arg(&file)
                .arg("--scenario")
                .arg(&scenario_file)
                .arg("--html")
                .arg(&page));
            assert_eq!(code, 0, "{stem} {out}: view: {o}{e}");
            let script = r#"
              const f = window.formshift, out = { errors: f.errors, times: [], positions: [], source: f.scene.source };
              const ts = f.scene.times;
              for (const i of [0, Math.floor(ts.length / 4), Math.floor(ts.length / 2), ts.length - 1]) {
                f.seek(ts[i]); out.times.push(f.time()); out.positions.push(f.positions());
              }
              report(out);
            "#;
            let shown = run_script(&browser, &page, &dir, script, 3000);
            assert_eq!(shown["errors"], Value::Array(vec![]), "{stem} {out}: errors");
            let times = shown["times"].as_array().expect("times");
            let worst = times
                .iter()
                .enumerate()
                .map(|(i, t)| {
                    let t = t.as_f64().expect("t");
                    let page_points = points(&shown["positions"][i]);
                    let planned: Vec<[f64; 3]> = match plan.dimension() {
                        2 => Plan::<2>::load(&plan, &scenario).at(t).iter().map(|p| [p[0], p[1], 1.5]).collect(),
                        _ => Plan::<3>::load(&plan, &scenario).at(t),
                    };
                    page_points
                        .iter()
                        .zip(&planned)
                        .map(|(a, b)| (0..3).map(|c| (a[c] - b[c]).powi(2)).sum::<f64>().sqrt())
                        .fold(0.0, f64::max)
                })
                .fold(0.0, f64::max);
            assert!(
                worst <= allowed,
                "{stem} {out}: the page is {worst} m from the plan (allowed {allowed})"
            );
            let source = shown["source"].as_str().expect("source");
            assert!(source.contains(out), "{stem}: the page names {out}: {source}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// A ZIP of `entries` (name, text).
fn zip_of(entries: &[(&str, String)]) -> Vec<u8> {
    use std::io::Write;
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for (name, text) in entries {
        zip.start_file(*name, zip::write::SimpleFileOptions::default()).expect("entry");
        zip.write_all(text.as_bytes()).expect("write");
    }
    zip.finish().expect("zip").into_inner()
}

#[test]
fn a_bad_show_file_exits_2_naming_the_entry_and_the_drone() {
    let dir = scratch("player", "bad-shows");
    let page = dir.join("page.html");
    let show = |trajectory: &str| {
        format!(
            r#"{{"version": 1, "swarm": {{"drones": [{{"type": "generic", "settings": {{"name": "a", "trajectory": {trajectory}}}}}]}}}}"#
        )
    };
    let good = r#"{"version": 1, "points": [[0, [0, 0, 0], []], [1, [1, 0, 0], []]]}"#;
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("no-show.skyc", zip_of(&[("other.json", "{}".into())]), "show.json: no such entry"),
        (
            "outside.skyc",
            zip_of(&[("show.json", show(r#"{"$ref": "../../etc/t.json"}"#))]),
            "points outside the archive",
        ),
        (
            "missing.skyc",
            zip_of(&[("show.json", show(r#"{"$ref": "./drones/t.json#"}"#))]),
            "drones/t.json: no such entry",
        ),
        (
            "three.skyc",
            zip_of(&[(
                "show.json",
                show(r#"{"version": 1, "points": [[0, [0, 0, 0], []], [1, [1, 0, 0], [[0, 1, 0], [1, 1, 0], [2, 1, 0]]]]}"#),
            )]),
            "points[1][2]: drone 0: 3 control points",
        ),
        (
            "times.skyc",
            zip_of(&[(
                "show.json",
                show(r#"{"version": 1, "points": [[0, [0, 0, 0], []], [0, [1, 0, 0], []]]}"#),
            )]),
            "points[1]: drone 0: time 0 s does not increase",
        ),
        (
            "cflib.json",
            br#"{"drones": [{"id": 0, "pieces": [{"duration": 1, "y": [0,0,0,0,0,0,0,0], "z": [0,0,0,0,0,0,0,0]}]}]}"#.to_vec(),
            "pieces[0]: x: drone 0: is missing",
        ),
    ];
    for (name, bytes, named) in cases {
        let input = dir.join(name);
        std::fs::write(&input, bytes).expect("write");
        let (code, out, err) = run(bin().arg("view").arg(&input).arg("--html").arg(&page));
        assert_eq!(code, 2, "{name}: {out}{err}");
        assert!(
            err.contains(name) && err.contains(named),
            "{name}: the message names {named}: {err}"
        );
        assert!(!page.exists(), "{name}: no page written");
    }
    // The same show with its trajectory in its own entry is read.
    let input = dir.join("ref.skyc");
    std::fs::write(
        &input,
        zip_of(&[
            ("show.json", show(r#"{"$ref": "./drones/t.json#"}"#)),
            ("drones/t.json", good.to_string()),
        ]),
    )
    .expect("write");
    let (code, out, err) = run(bin().arg("view").arg(&input).arg("--html").arg(&page));
    assert_eq!(code, 0, "a $ref inside the archive: {out}{err}");
    let scene = scene_of(&page);
    assert_eq!(scene["agents"], 1, "one drone");
    assert_eq!(scene["duration"], 1.0, "one second");
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).expect("dir");
    let _ = std::fs::remove_file(&page);
    let (code, _, err) = run(bin().arg("view").arg(&empty).arg("--html").arg(&page));
    assert!(code == 2 && err.contains("holds no .csv trajectory"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
