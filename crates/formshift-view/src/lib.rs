//! # formshift-view
//!
//! Pictures of a group's motion, for deciding whether to fly it:
//! - [`scene`]: the motion sampled at even instants with the figures at each instant
//!   (closest pair, largest speed and acceleration, smallest obstacle clearance) beside
//!   the verifier's certified figures over continuous time;
//! - [`player`]: one self-contained HTML file that plays a scene (2-D from above, 3-D
//!   with orbit, zoom and pan) with charts synced to the time slider; it makes no network
//!   request of any kind and opens from `file://`;
//! - [`plots`]: the player's charts as one SVG;
//! - [`browser`]: headless Chromium from its command line, to test and measure pages.
//!
//! It reads motions through [`scene::Motion`] and depends on no planner.

pub mod browser;
pub mod player;
pub mod plots;
pub mod scene;

/// Text for HTML or SVG: `&`, `<`, `>` and `"` escaped.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
