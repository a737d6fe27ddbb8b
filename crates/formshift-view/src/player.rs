//! The HTML player: one file holding the page, its script and style, and the scene's
//! data (the header as JSON, positions and speeds as base64 float32, little-endian).
//!
//! The page's Content-Security-Policy forbids every fetch (`default-src 'none'`): it
//! cannot load anything from anywhere, so it works offline by construction.

use crate::escape;
use crate::scene::Scene;
use base64::Engine as _;

const STYLE: &str = include_str!("player.css");
const SCRIPT: &str = include_str!("player.js");

/// Text that cannot end the `<script>` element it sits in: `</` written as `<\/`
/// (the same string to JSON and to base64 readers).
fn script_safe(text: &str) -> String {
    text.replace("</", "<\\/")
}

fn base64_f32(values: &[f32]) -> String {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// The player page for `scene`.
pub fn html(scene: &Scene) -> String {
    let header = serde_json::to_string(&scene.header).expect("a scene's header is serialisable");
    let positions = base64_f32(&scene.positions);
    let speeds = base64_f32(&scene.speeds);
    let mut page = String::with_capacity(positions.len() + speeds.len() + header.len() + SCRIPT.len() + 4096);
    page.push_str("<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    page.push_str(
        "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:\">\n",
    );
    page.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    page.push_str(&format!("<title>{} — formshift player</title>\n", escape(&scene.header.name)));
    page.push_str("<style>\n");
    page.push_str(STYLE);
    page.push_str("</style>\n</head>\n<body>\n");
    page.push_str(BODY);
    page.push_str("<script id=\"scene\" type=\"application/json\">");
    page.push_str(&script_safe(&header));
    page.push_str("</script>\n<script id=\"positions\" type=\"application/octet-stream\">");
    page.push_str(&positions);
    page.push_str("</script>\n<script id=\"speeds\" type=\"application/octet-stream\">");
    page.push_str(&speeds);
    page.push_str("</script>\n<script>\n");
    page.push_str(&script_safe(SCRIPT));
    page.push_str("</script>\n</body>\n</html>\n");
    page
}

/// The page's elements; the script fills them.
const BODY: &str = r#"<header>
<h1 id="title"></h1>
<div id="summary"></div>
</header>
<div id="stage">
<canvas id="view" tabindex="0" aria-label="the agents at the current time"></canvas>
<div id="tip" hidden></div>
<div id="closest"></div>
</div>
<div id="controls">
<button id="play" title="play or pause (space)">▶</button>
<button id="back" title="one frame back (←)">‹ frame</button>
<button id="forward" title="one frame forward (→)">frame ›</button>
<input id="slider" type="range" min="0" max="1000" step="1" value="0" aria-label="time">
<span id="clock"></span>
<label>speed <select id="rate">
<option value="0.1">×0.1</option><option value="0.25">×0.25</option><option value="0.5">×0.5</option>
<option value="1" selected>×1</option><option value="2">×2</option><option value="5">×5</option><option value="10">×10</option>
</select></label>
<label><input id="trails" type="checkbox"> trails</label>
<label><input id="paths" type="checkbox"> paths</label>
<span id="views"></span>
</div>
<div id="charts"></div>
<footer id="notes"></footer>
"#;
