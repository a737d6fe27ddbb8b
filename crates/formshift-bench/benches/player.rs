//! The HTML player at show sizes, in headless Chromium on this machine: n = 1000
//! agents in space over 600 samples, and n = 10⁴ in the plane (fewer samples, chosen
//! automatically; straight lines stand in for a plan). For each: the time to build the page (sampling, the figures at each
//! sample, the file), its size, the time from navigation to the first frame drawn
//! (reading the file, parsing, decoding the data), and the cost of a frame while
//! playing (interpolation, the live closest pair, drawing, flushed to pixels), with
//! trails on and off. Medians of three browser runs.
//! Run by hand: `cargo bench -p formshift-bench --bench player` (needs Chromium).

use formshift::pipeline::run;
use formshift::plan::AnyPlan;
use formshift::scenario::{AnyScenario, Format};
use formshift::verify::{verify, Sampled, Trajectories, VerifyOptions};
use formshift_bench::{cube_to_sphere, random_to_grid, scenario_text};
use formshift_view::browser::{probe_output, with_probe, Chromium};
use formshift_view::scene::{scene, Context, Linear, Motion, Samples, Timed};
use std::time::Instant;

/// Runs in the page as it parses (before its load event, so the dump waits for it):
/// the page's own load time, then the cost of 120 frames with trails on and off.
const PROBE: &str = r#"
(function () {
  const f = window.formshift;
  const out = { loadMs: f.loadMs, samples: f.scene.times.length };
  f.setTrails(true); f.frameCost(5); out.trails = f.frameCost(120);
  f.setTrails(false); f.frameCost(5); out.plain = f.frameCost(120);
  out.errors = f.errors;
  const pre = document.createElement("pre"); pre.id = "probe"; pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
})();
"#;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn page_of<const D: usize>(text: &str) -> (String, f64) {
    let parsed = AnyScenario::parse(text, Format::Toml, "bench.toml").expect("a scenario");
    let outcome = run(&parsed, &|_| {}).expect("a plan");
    let plan = AnyPlan::from_json(&outcome.plan_json()).expect("reads");
    let motion = plan.motion::<D>(None).expect("the plan's motion");
    let options = VerifyOptions {
        radius: plan.radius(),
        ..Default::default()
    };
    let report = verify(&motion.clone().into_trajectories(), &options);
    let law = motion.law().clone();
    let context = Context {
        name: plan.name().to_string(),
        source: "bench".into(),
        radius: plan.radius(),
        report: Some(&report),
        ..Default::default()
    };
    timed_build(&Timed { path: &motion, law: &law }, &context)
}

/// The page of a motion, and the median time of three builds.
fn timed_build<const D: usize>(motion: &impl Motion<D>, context: &Context) -> (String, f64) {
    let mut builds = Vec::new();
    let mut html = String::new();
    for _ in 0..3 {
        let started = Instant::now();
        html = formshift_view::player::html(&scene(motion, context, Samples::Auto));
        builds.push(started.elapsed().as_secs_f64());
    }
    (html, median(builds))
}

fn measure(label: &str, html: &str, build: f64, browser: &Chromium) {
    let dir = std::env::temp_dir().join(format!("formshift-bench-player-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch");
    let page = dir.join("page.html");
    std::fs::write(&page, with_probe(html, PROBE)).expect("write");
    let (mut load, mut trails, mut plain, mut wall, mut samples) = (vec![], vec![], vec![], vec![], 0);
    for _ in 0..3 {
        let started = Instant::now();
        let run = browser
            .run(&page, "", (1280, 900), None, None, &dir.join("profile"))
            .expect("Chromium runs");
        wall.push(started.elapsed().as_secs_f64());
        let out: serde_json::Value = serde_json::from_str(&probe_output(&run.document).expect("probe output")).expect("JSON");
        assert_eq!(out["errors"], serde_json::json!([]), "no errors");
        load.push(out["loadMs"].as_f64().expect("load"));
        trails.push(out["trails"].as_f64().expect("trails"));
        plain.push(out["plain"].as_f64().expect("plain"));
        samples = out["samples"].as_u64().expect("samples");
    }
    let (trails, plain) = (median(trails), median(plain));
    println!(
        "{label}: {samples} samples, {:.1} MB; built in {build:.2} s; first frame {:.0} ms after navigation \
         (Chromium's whole run {:.2} s); a frame {trails:.1} ms with trails ({:.0} fps), {plain:.1} ms without ({:.0} fps)",
        html.len() as f64 / 1e6,
        median(load),
        median(wall),
        1000.0 / trails,
        1000.0 / plain,
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn main() {
    // `cargo bench` passes --bench; a filter argument is not used here.
    let Some(browser) = Chromium::find() else {
        eprintln!("the player benchmark needs headless Chromium (apt-get install chromium)");
        return;
    };
    let (start, goal) = cube_to_sphere(1000);
    let (html, build) = page_of::<3>(&scenario_text(&start, &goal, 0.0, None));
    measure("n = 1000 in space, lines cube → sphere", &html, build, &browser);
    // No planner takes 10⁴ agents yet: the page's cost does not depend on the plan,
    // so straight lines at constant speed over 60 s stand in.
    let (start, goal) = random_to_grid(10_000, 7);
    let sampled = Sampled::try_new(vec![0.0, 60.0], start.len(), [start, goal].concat()).expect("samples");
    let report = verify(&Trajectories::Sampled(sampled.clone()), &VerifyOptions::default());
    let context = Context {
        name: "random → grid".into(),
        source: "bench".into(),
        report: Some(&report),
        ..Default::default()
    };
    let (html, build) = timed_build(&Linear(&sampled), &context);
    measure("n = 10000 in the plane, straight lines random → grid", &html, build, &browser);
}
