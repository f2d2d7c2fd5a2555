//! Progress bars on the terminal: the fast loop in shaft revolutions, the slow loop in epochs.
//! Drawn on stderr only when it is a terminal (indicatif hides them otherwise) and not asked
//! to be quiet; they never change a run.

use crate::dynamics::observe::{Sample, Sink};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

pub struct Bars {
    multi: MultiProgress,
    slow: Option<ProgressBar>,
    fast: ProgressBar,
    /// Shaft period, s, of the current fast-loop run.
    period: f64,
}

impl Bars {
    /// Bars for a run; `epochs` gives the slow-loop bar its length (none for a lone fast loop).
    pub fn new(quiet: bool, epochs: Option<u64>) -> Self {
        let target = if quiet {
            ProgressDrawTarget::hidden()
        } else {
            ProgressDrawTarget::stderr()
        };
        let multi = MultiProgress::with_draw_target(target);
        let slow = epochs.map(|n| {
            multi.add(ProgressBar::new(n).with_style(style(
                "{prefix:>12} [{bar:30}] {pos}/{len} epochs {msg} ({elapsed})",
            )))
        });
        if let Some(s) = &slow {
            s.set_prefix("wear epochs");
        }
        let fast = multi.add(
            ProgressBar::new(1).with_style(style("{prefix:>12} [{bar:30}] {msg} (eta {eta})")),
        );
        fast.set_prefix("fast loop");
        Self {
            multi,
            slow,
            fast,
            period: 1.0,
        }
    }

    /// A fast-loop run of `revolutions` at shaft period `period` (s) starts.
    pub fn begin_run(&mut self, revolutions: f64, period: f64) {
        self.period = period;
        self.fast.reset();
        self.fast.set_length((revolutions.max(0.0) * 100.0) as u64);
    }

    /// Fast-loop runs side by side: the bar counts the revolutions of all of them. `first`:
    /// the first of a new set of runs. The ticker moves the bar from the run's thread.
    pub fn side_by_side(&mut self, first: bool, revolutions: f64, period: f64) -> Ticker {
        if first {
            self.fast.reset();
            self.fast.set_length(0);
            self.fast.set_message("segments side by side".to_string());
        }
        self.fast.inc_length((revolutions.max(0.0) * 100.0) as u64);
        Ticker {
            bar: self.fast.clone(),
            period,
            done: 0,
        }
    }

    /// An epoch ended; `message` says where the wear stands.
    pub fn epoch_done(&self, message: String) {
        if let Some(s) = &self.slow {
            s.inc(1);
            s.set_message(message);
        }
    }

    /// A line above the bars (or plainly, when they are hidden).
    pub fn println(&self, line: &str) {
        if self.multi.is_hidden() {
            use std::io::Write as _;
            let _ = writeln!(std::io::stdout(), "{line}");
        } else {
            let _ = self.multi.println(line);
        }
    }

    pub fn finish(&self) {
        self.fast.finish_and_clear();
        if let Some(s) = &self.slow {
            s.finish();
        }
    }
}

fn style(template: &str) -> ProgressStyle {
    ProgressStyle::with_template(template)
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ")
}

impl Sink for Bars {
    fn record(&mut self, sample: &Sample) {
        let revolutions = sample.time / self.period;
        self.fast.set_position((revolutions * 100.0) as u64);
        self.fast
            .set_message(format!("{revolutions:.1} shaft revolutions"));
    }
}

/// Moves the fast-loop bar by one run's progress, from any thread.
pub struct Ticker {
    bar: ProgressBar,
    period: f64,
    /// Hundredths of a revolution counted so far.
    done: u64,
}

impl Sink for Ticker {
    fn record(&mut self, sample: &Sample) {
        let now = (sample.time / self.period * 100.0) as u64;
        if now > self.done {
            self.bar.inc(now - self.done);
            self.done = now;
        }
    }
}
