//! Headless Chromium from its own command line, for testing and measuring the player
//! in a real browser: `--dump-dom` gives the page's document after its scripts ran
//! (a probe script appended to the page writes what it read into it), `--screenshot`
//! the pixels, both from one run.
//!
//! Chromium's command line rather than a DevTools-protocol driver crate: nothing to
//! keep in step with the browser's protocol version, no WebSocket stack in the test
//! build, and the page is probed by a script the test appends, so what the page
//! reports is read from the page itself.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The flags every run takes: headless, as root in a container, and no connection of
/// Chromium's own (updates, sync, metrics), which a closed network refuses.
const FLAGS: &[&str] = &[
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-extensions",
    "--disable-default-apps",
    "--hide-scrollbars",
    "--mute-audio",
    "--enable-logging=stderr",
    "--v=0",
];

/// A Chromium executable.
#[derive(Clone, Debug)]
pub struct Chromium {
    executable: PathBuf,
}

/// What a page's run printed: the document (for `--dump-dom`) and Chromium's log.
#[derive(Clone, Debug)]
pub struct Run {
    /// Standard output: the serialised document after the scripts ran.
    pub document: String,
    /// Standard error: Chromium's log, the page's console messages among it
    /// (`CONSOLE(line)] "message"`).
    pub log: String,
}

impl Run {
    /// The page's console messages and uncaught errors, from the log.
    pub fn console(&self) -> Vec<&str> {
        self.log.lines().filter(|l| l.contains(":CONSOLE")).collect()
    }
}

impl Chromium {
    /// The browser named by `FORMSHIFT_CHROMIUM`, else the first of `chromium`,
    /// `chromium-browser`, `google-chrome` on the `PATH`.
    pub fn find() -> Option<Chromium> {
        if let Some(p) = std::env::var_os("FORMSHIFT_CHROMIUM") {
            return Some(Chromium { executable: p.into() });
        }
        let path = std::env::var_os("PATH")?;
        ["chromium", "chromium-browser", "google-chrome"].iter().find_map(|name| {
            std::env::split_paths(&path)
                .map(|dir| dir.join(name))
                .find(|p| p.is_file())
                .map(|executable| Chromium { executable })
        })
    }

    fn command(&self, profile: &Path, window: (u32, u32)) -> Command {
        let mut c = Command::new(&self.executable);
        c.args(FLAGS)
            .arg(format!("--user-data-dir={}", profile.display()))
            .arg(format!("--window-size={},{}", window.0, window.1));
        c
    }

    /// Loads `page` (a file) with `fragment` after `#` in a window of `window` pixels,
    /// runs its scripts (and, with `budget_ms`, its timers for up to that much virtual
    /// time; without, the document is taken at the load event, in real time), and
    /// gives the document; with `screenshot`, also writes a PNG of the window there, taken
    /// at the end (Chromium lays the page out again at the window's full height for
    /// it: a probe that measures the drawing should fix the sizes it depends on).
    /// `profile` is a scratch folder for Chromium's profile.
    pub fn run(
        &self,
        page: &Path,
        fragment: &str,
        window: (u32, u32),
        budget_ms: Option<u32>,
        screenshot: Option<&Path>,
        profile: &Path,
    ) -> std::io::Result<Run> {
        let mut command = self.command(profile, window);
        if let Some(budget) = budget_ms {
            command.arg(format!("--virtual-time-budget={budget}"));
        }
        command.arg("--dump-dom");
        if let Some(png) = screenshot {
            command.arg(format!("--screenshot={}", png.display()));
        }
        let out = command.arg(url(page, fragment)?).output()?;
        Ok(Run {
            document: String::from_utf8_lossy(&out.stdout).into_owned(),
            log: String::from_utf8_lossy(&out.stderr).into_owned(),
        })
    }
}

/// The `file://` address of `page` with `fragment`.
fn url(page: &Path, fragment: &str) -> std::io::Result<String> {
    let full = page.canonicalize()?;
    let mut u = format!("file://{}", full.display());
    if !fragment.is_empty() {
        u.push('#');
        u.push_str(fragment);
    }
    Ok(u)
}

/// `page` with `script` appended as the last element of its body: the probe runs
/// after the page's own script, on the page as it loaded.
pub fn with_probe(page: &str, script: &str) -> String {
    let at = page.rfind("</body>").unwrap_or(page.len());
    format!("{}<script>\n{script}\n</script>\n{}", &page[..at], &page[at..])
}

/// The text of the element `<pre id="probe">` that a probe script wrote into the
/// document (HTML entities `&amp;`, `&lt;`, `&gt;`, `&quot;` undone).
pub fn probe_output(document: &str) -> Option<String> {
    let start = document.find("<pre id=\"probe\">")? + "<pre id=\"probe\">".len();
    let end = start + document[start..].find("</pre>")?;
    Some(
        document[start..end]
            .replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&quot;", "\"")
            .replace("&amp;", "&"),
    )
}
