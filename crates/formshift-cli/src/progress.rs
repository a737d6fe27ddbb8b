//! Progress on stderr for long runs: a spinner with the stage and the elapsed time,
//! drawn only when stderr is a terminal (quiet in pipes, files and CI).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::Duration;

/// A spinner that says what the program is doing; hidden unless stderr is a terminal.
pub struct Spinner {
    bar: ProgressBar,
}

impl Spinner {
    /// Starts spinning with `message`.
    pub fn start(message: String) -> Self {
        let target = if std::io::stderr().is_terminal() {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        };
        let bar = ProgressBar::with_draw_target(None, target);
        bar.set_style(ProgressStyle::with_template("{spinner} {msg} ({elapsed})").unwrap_or_else(|_| ProgressStyle::default_spinner()));
        bar.set_message(message);
        bar.enable_steady_tick(Duration::from_millis(120));
        Spinner { bar }
    }

    /// Says that the run has moved on to `stage`.
    pub fn stage(&self, stage: &str) {
        self.bar.set_message(stage.to_string());
    }

    /// Says what a stage of the pipeline is doing.
    pub fn on(&self, stage: formshift::pipeline::Stage) {
        use formshift::pipeline::Stage;
        match stage {
            // The first message (how many agents, which method) stays while planning.
            Stage::Planning => {}
            Stage::TimeLaw => self.stage("the time-optimal law under the limits"),
            Stage::Verifying => self.stage("verifying"),
        }
    }

    /// Clears the spinner before the summary is printed.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Drop for Spinner {
    fn drop(&mut self) {
        // An early return (a refusal) clears it too, so the message is not mixed with it.
        self.bar.finish_and_clear();
    }
}
