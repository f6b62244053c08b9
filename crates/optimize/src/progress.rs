//! Progress reporting while a search runs.
//!
//! The library reports through the [`Progress`] trait; [`NoProgress`]
//! discards everything, [`TerminalProgress`] draws an indicatif bar on
//! stderr (hidden when stderr is not a terminal, or when asked to be quiet).
//! Progress never affects the result; a sink may only stop the search
//! ([`Progress::cancelled`]).

use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

/// Receives progress events. Called from worker threads during a grid.
pub trait Progress: Sync {
    /// A stage starts; `total` evaluations if known (a grid), else `None`.
    fn stage(&self, _name: &str, _total: Option<u64>) {}
    /// One evaluation finished; `best` is the best cost so far.
    fn evaluated(&self, _best: f64) {}
    /// The search is over.
    fn finish(&self) {}
    /// Whether the caller wants the search stopped (a keyboard interrupt in
    /// the Python package). Polled before each evaluation; once it is true,
    /// no more simulations run and the search ends with
    /// [`crate::OptimizeError::Cancelled`].
    fn cancelled(&self) -> bool {
        false
    }
}

/// Reports nothing.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoProgress;

impl Progress for NoProgress {}

/// An indicatif progress bar on stderr.
#[derive(Debug)]
pub struct TerminalProgress {
    bar: ProgressBar,
    /// The best cost last shown (its bits): the message is formatted only
    /// when it changes (a search evaluates thousands of points a second).
    shown: AtomicU64,
}

impl TerminalProgress {
    /// A bar on stderr; hidden when `quiet` or when stderr is not a terminal.
    pub fn new(quiet: bool) -> Self {
        let bar = if quiet || !std::io::stderr().is_terminal() {
            ProgressBar::hidden()
        } else {
            ProgressBar::new_spinner()
        };
        bar.enable_steady_tick(Duration::from_millis(200));
        TerminalProgress {
            bar,
            shown: AtomicU64::new(f64::NAN.to_bits()),
        }
    }
}

impl Progress for TerminalProgress {
    fn stage(&self, name: &str, total: Option<u64>) {
        let style = match total {
            Some(n) => {
                self.bar.set_length(n);
                ProgressStyle::with_template(
                    "{prefix:>12} [{bar:30}] {pos}/{len} evaluations, {per_sec}, eta {eta}  best {msg}",
                )
            }
            None => ProgressStyle::with_template(
                "{prefix:>12} {spinner} {pos} evaluations, {per_sec}, {elapsed}  best {msg}",
            ),
        };
        if let Ok(style) = style {
            self.bar.set_style(style.progress_chars("=> "));
        }
        self.bar.set_prefix(name.to_string());
        self.bar.set_position(0);
        self.bar.reset_eta();
    }

    fn evaluated(&self, best: f64) {
        self.bar.inc(1);
        if self.bar.is_hidden()
            || self.shown.swap(best.to_bits(), Ordering::Relaxed) == best.to_bits()
        {
            return;
        }
        self.bar.set_message(format!("{best:.4}"));
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
