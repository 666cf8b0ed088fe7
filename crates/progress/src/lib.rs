//! Progress on standard error for the long runs of any command (a long trace or waveform, a
//! sweep, an exploration): a bar with the count done, the time spent and the time left. It is drawn
//! only when standard error is a terminal, and only once the run has lasted [`DELAY`], so
//! short runs and runs whose output goes to a file or a pipe print nothing; it is cleared when
//! the run ends.
//!
//! This crate depends on indicatif only; it must not depend on the chip model or any other
//! crate of the workspace.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How long a run goes before its bar appears.
pub const DELAY: Duration = Duration::from_millis(700);

/// A progress bar for `len` units of work (clocks, runs, points).
pub struct Progress {
    bar: ProgressBar,
    /// Where the bar would be drawn: standard error, or nowhere.
    terminal: bool,
    delay: Duration,
    start: Instant,
    shown: bool,
}

impl Progress {
    /// A bar for `len` units named `unit` (`clocks`), labelled `what` (`tracing`): drawn on
    /// standard error when it is a terminal, once [`DELAY`] has passed.
    pub fn new(len: u64, what: &str, unit: &str) -> Progress {
        Progress::to(len, what, unit, std::io::stderr().is_terminal(), DELAY)
    }

    /// A bar that is never drawn.
    pub fn hidden() -> Progress {
        Progress::to(0, "", "", false, DELAY)
    }

    /// A bar drawn on standard error (when `terminal`) once `delay` has passed.
    pub fn to(len: u64, what: &str, unit: &str, terminal: bool, delay: Duration) -> Progress {
        let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::hidden());
        let template = format!(
            "{{msg}} [{{bar:36}}] {{percent:>3}}% {{human_pos}}/{{human_len}} {unit}, \
             {{elapsed}} (about {{eta}} left)"
        );
        bar.set_style(
            ProgressStyle::with_template(&template)
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        bar.set_message(what.to_string());
        Progress {
            bar,
            terminal,
            delay,
            start: Instant::now(),
            shown: false,
        }
    }

    /// Record that `pos` units are done (at most the length).
    pub fn set(&mut self, pos: u64) {
        let len = self.bar.length().unwrap_or(u64::MAX);
        self.bar.set_position(pos.min(len));
        if !self.shown && self.terminal && self.start.elapsed() >= self.delay {
            self.shown = true;
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }

    /// Record `n` more units done.
    pub fn inc(&mut self, n: u64) {
        let pos = self.bar.position().saturating_add(n);
        self.set(pos);
    }

    /// Units done so far.
    pub fn position(&self) -> u64 {
        self.bar.position()
    }

    /// True once the bar is drawn.
    pub fn is_visible(&self) -> bool {
        self.shown
    }

    /// Clear the bar.
    pub fn finish(self) {
        self.bar.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn not_drawn_when_not_a_terminal() {
        let mut p = Progress::to(100, "x", "clocks", false, Duration::ZERO);
        p.set(50);
        assert!(!p.is_visible());
        assert_eq!(p.position(), 50);
        p.finish();
    }

    #[test]
    fn drawn_on_a_terminal_only_after_the_delay() {
        let mut p = Progress::to(100, "x", "clocks", true, Duration::from_secs(3600));
        p.set(10);
        assert!(!p.is_visible(), "a short run draws nothing");
        let mut p = Progress::to(100, "x", "clocks", true, Duration::ZERO);
        p.inc(30);
        p.inc(200);
        assert!(p.is_visible());
        assert_eq!(p.position(), 100, "clamped to the length");
        p.finish();
    }
}
