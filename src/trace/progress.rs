//! How far a render is, as it goes: a bar on a terminal, lines in a log otherwise.
//!
//! Progress counts samples, added as each tile of a pass finishes, so it moves smoothly
//! instead of jumping at pass ends. With an spp budget the bar's length is every pixel's
//! samples and it shows an ETA; with a time budget its length is the budget and it shows the
//! time left; with neither (a target error alone) it is a spinner. When stderr is not a
//! terminal there is no bar: at `-v` (log level info) a line goes to the log at most every
//! [`LINE_INTERVAL`].

use std::io::IsTerminal;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressState, ProgressStyle};

/// The shortest time between two progress lines without a terminal.
pub const LINE_INTERVAL: Duration = Duration::from_secs(5);

/// What the render is working towards.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Goal {
    /// `spp` samples in each of `pixels` pixels.
    Samples { spp: u32, pixels: u64 },
    /// A wall-time budget.
    Time(Duration),
    /// Neither (a target error alone): no end known in advance.
    Open,
}

impl Goal {
    /// The goal of a render with `spp` (0: none) and an optional time budget.
    pub fn new(spp: u32, pixels: u64, time_budget: Option<Duration>) -> Self {
        match time_budget {
            Some(t) => Goal::Time(t),
            None if spp > 0 => Goal::Samples { spp, pixels },
            None => Goal::Open,
        }
    }

    /// How far `samples` taken after `elapsed` are, in [0, 1]; `None` for an open goal.
    pub fn fraction(&self, samples: u64, elapsed: Duration) -> Option<f64> {
        match *self {
            Goal::Samples { spp, pixels } => {
                let total = spp as f64 * pixels as f64;
                Some((samples as f64 / total.max(1.0)).min(1.0))
            }
            Goal::Time(budget) => {
                Some((elapsed.as_secs_f64() / budget.as_secs_f64().max(1e-9)).min(1.0))
            }
            Goal::Open => None,
        }
    }
}

/// One line of progress in words, e.g. `37 % (1.5 of 4 spp), ETA 12 s`.
pub fn line(goal: &Goal, samples: u64, elapsed: Duration) -> String {
    let Some(f) = goal.fraction(samples, elapsed) else {
        return format!("{} samples in {}", samples, seconds(elapsed));
    };
    let percent = (f * 100.0).floor() as u32;
    match *goal {
        Goal::Samples { spp, pixels } => {
            let per_pixel = samples as f64 / pixels.max(1) as f64;
            let eta = if f > 0.0 {
                format!("ETA {}", seconds(elapsed.mul_f64((1.0 - f) / f.max(1e-12))))
            } else {
                "ETA unknown".into()
            };
            format!("{percent} % ({per_pixel:.1} of {spp} spp), {eta}")
        }
        Goal::Time(budget) => format!(
            "{percent} % of the time budget, {} left",
            seconds(budget.saturating_sub(elapsed))
        ),
        Goal::Open => unreachable!("an open goal has no fraction"),
    }
}

/// Whole seconds, or tenths below ten seconds.
fn seconds(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s < 10.0 {
        format!("{s:.1} s")
    } else {
        format!("{} s", s.round() as u64)
    }
}

/// Decides when a line is due without a terminal: the first after [`LINE_INTERVAL`], then
/// one every interval.
#[derive(Debug)]
pub struct LineClock {
    next: Duration,
}

impl LineClock {
    pub fn new() -> Self {
        Self {
            next: LINE_INTERVAL,
        }
    }

    /// Whether a line is due at `elapsed`; if so, the next is one interval later.
    pub fn due(&mut self, elapsed: Duration) -> bool {
        if elapsed < self.next {
            return false;
        }
        self.next = elapsed + LINE_INTERVAL;
        true
    }
}

impl Default for LineClock {
    fn default() -> Self {
        Self::new()
    }
}

/// A render's progress display, shared by the worker threads.
pub(super) struct Progress {
    goal: Goal,
    start: Instant,
    samples: AtomicU64,
    bar: Option<ProgressBar>,
    lines: Option<Mutex<LineClock>>,
}

impl Progress {
    /// A bar when stderr is a terminal and `show`; log lines when it is not and the log
    /// shows info; otherwise nothing.
    pub fn new(show: bool, goal: Goal) -> Self {
        let terminal = std::io::stderr().is_terminal();
        let bar = (show && terminal).then(|| bar(goal));
        let lines = (show && !terminal && log::log_enabled!(log::Level::Info))
            .then(|| Mutex::new(LineClock::new()));
        Self {
            goal,
            start: Instant::now(),
            samples: AtomicU64::new(0),
            bar,
            lines,
        }
    }

    /// `n` more samples are done (called as each tile finishes).
    pub fn add(&self, n: u64) {
        let samples = self.samples.fetch_add(n, Ordering::Relaxed) + n;
        let elapsed = self.start.elapsed();
        if let Some(bar) = &self.bar {
            bar.set_position(match self.goal {
                Goal::Time(_) => elapsed.as_millis() as u64,
                _ => samples,
            });
        }
        if let Some(lines) = &self.lines {
            let due = lines.lock().map(|mut c| c.due(elapsed)).unwrap_or(false);
            if due {
                log::info!("path tracer: {}", line(&self.goal, samples, elapsed));
            }
        }
    }

    /// A pass ended: the whole spp every pixel has, the ray rate and the error estimate.
    pub fn pass_done(&self, spp: u32, rays_per_s: f64, error: f64) {
        if let Some(bar) = &self.bar {
            bar.set_message(format!(
                "{spp} spp done, {:.1} Mrays/s, error {error:.4}",
                rays_per_s / 1e6
            ));
        }
    }

    /// Takes the bar off the terminal, so that the summary starts on a line of its own.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

fn bar(goal: Goal) -> ProgressBar {
    let (bar, template) = match goal {
        Goal::Samples { spp, pixels } => (
            ProgressBar::new((spp as u64).saturating_mul(pixels)),
            "{elapsed_precise} [{bar:30}] {percent:>3}%  ETA {eta}  {msg}",
        ),
        Goal::Time(budget) => (
            ProgressBar::new(budget.as_millis() as u64),
            "{elapsed_precise} [{bar:30}] {percent:>3}%  {left} left  {msg}",
        ),
        Goal::Open => (
            ProgressBar::new_spinner(),
            "{elapsed_precise} {spinner}  {msg}",
        ),
    };
    let style = ProgressStyle::with_template(template)
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .with_key(
            "left",
            |state: &ProgressState, w: &mut dyn std::fmt::Write| {
                let left = state.len().unwrap_or(0).saturating_sub(state.pos());
                let _ = write!(w, "{}", seconds(Duration::from_millis(left)));
            },
        )
        .progress_chars("=> ");
    bar.set_style(style);
    bar.enable_steady_tick(Duration::from_millis(200));
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_goal_gives_the_fraction_and_an_eta() {
        let goal = Goal::new(4, 100, None);
        assert_eq!(
            goal,
            Goal::Samples {
                spp: 4,
                pixels: 100
            }
        );
        // A quarter of 400 samples in 3 s: 9 s to go.
        assert_eq!(
            line(&goal, 100, Duration::from_secs(3)),
            "25 % (1.0 of 4 spp), ETA 9.0 s"
        );
        assert_eq!(
            line(&goal, 0, Duration::ZERO),
            "0 % (0.0 of 4 spp), ETA unknown"
        );
    }

    #[test]
    fn time_goal_gives_the_time_left() {
        let goal = Goal::new(64, 100, Some(Duration::from_secs(40)));
        assert_eq!(
            line(&goal, 12345, Duration::from_secs(10)),
            "25 % of the time budget, 30 s left"
        );
        // Past the budget: 100 %, nothing left, never negative.
        assert_eq!(
            line(&goal, 0, Duration::from_secs(50)),
            "100 % of the time budget, 0.0 s left"
        );
    }

    #[test]
    fn open_goal_counts_samples() {
        let goal = Goal::new(0, 100, None);
        assert_eq!(goal, Goal::Open);
        assert_eq!(
            line(&goal, 640, Duration::from_millis(1500)),
            "640 samples in 1.5 s"
        );
    }

    #[test]
    fn lines_come_at_most_once_an_interval() {
        let mut clock = LineClock::new();
        let at = |s: f64| Duration::from_secs_f64(s);
        assert!(!clock.due(at(0.0)));
        assert!(!clock.due(at(4.9)));
        assert!(clock.due(at(5.0)));
        assert!(!clock.due(at(5.1)));
        assert!(!clock.due(at(9.9)));
        assert!(clock.due(at(10.2)));
        // A long tile: one line, not one for each interval it spanned.
        assert!(clock.due(at(40.0)));
        assert!(!clock.due(at(44.0)));
    }
}
