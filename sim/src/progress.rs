//! The planner's progress on a terminal: a bar on stderr that names the phase and counts its
//! steps ("P3 refinement of the candidates 2/4"), shown only when stderr is a terminal and only
//! once the plan has taken [`SHOW_AFTER`], so that a quick plan prints nothing and a pipe or a
//! log file never sees it. Cleared when the plan ends.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// How long a plan runs before its progress is shown.
pub const SHOW_AFTER: Duration = Duration::from_secs(2);

/// A study's bar of `len` steps: drawn when `enabled` and stderr is a terminal, hidden
/// otherwise (so a pipe or a log file never sees it).
pub fn study_bar(enabled: bool, len: usize) -> ProgressBar {
    if enabled && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        ProgressBar::new(len as u64)
    } else {
        ProgressBar::hidden()
    }
}

/// A [`planner::progress::Progress`] drawn by indicatif. Dropping it clears the bar.
pub struct TerminalProgress {
    bar: ProgressBar,
    done: Arc<AtomicBool>,
}

impl TerminalProgress {
    /// A bar that appears after [`SHOW_AFTER`] when `enabled` and stderr is a terminal, and
    /// never otherwise.
    pub fn new(enabled: bool) -> Self {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
        let style =
            ProgressStyle::with_template("{spinner} planning: {msg} {pos}/{len} [{elapsed}]")
                .expect("a valid template");
        bar.set_style(style);
        let done = Arc::new(AtomicBool::new(false));
        if enabled && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            let (bar, done) = (bar.clone(), done.clone());
            std::thread::spawn(move || {
                let step = Duration::from_millis(50);
                let mut waited = Duration::ZERO;
                while waited < SHOW_AFTER {
                    if done.load(Ordering::Relaxed) {
                        return;
                    }
                    std::thread::sleep(step);
                    waited += step;
                }
                if !done.load(Ordering::Relaxed) {
                    bar.set_draw_target(ProgressDrawTarget::stderr());
                    bar.enable_steady_tick(Duration::from_millis(200));
                }
            });
        }
        TerminalProgress { bar, done }
    }
}

impl planner::progress::Progress for TerminalProgress {
    fn phase(&self, name: &str, total: usize) {
        // The count first: a draw in between shows the old name with the new count at worst.
        self.bar.set_length(total as u64);
        self.bar.set_position(0);
        self.bar.set_message(name.to_string());
    }

    fn advance(&self, n: usize) {
        self.bar.inc(n as u64);
    }
}

impl Drop for TerminalProgress {
    fn drop(&mut self) {
        self.done.store(true, Ordering::Relaxed);
        self.bar.finish_and_clear();
    }
}
