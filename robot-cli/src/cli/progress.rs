//! What a long command shows on a terminal: a spinner while the equations are derived, a
//! progress bar while simulating, then a spinner naming the file being written. Nothing
//! when standard output is not a terminal.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use robot_sim::TorqueInput;
use robot_sim::nalgebra::SVector;
use std::cell::{Cell, RefCell};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// Runs shorter than this show no progress bar.
const PROGRESS_DELAY: Duration = Duration::from_secs(1);

/// A spinner while the equations are derived (large arms take seconds), on a terminal.
pub fn deriving_spinner() -> Option<ProgressBar> {
    std::io::stdout().is_terminal().then(|| {
        let s = ProgressBar::new_spinner();
        if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
            s.set_style(style);
        }
        s.set_message("deriving the equations of motion");
        s.enable_steady_tick(Duration::from_millis(100));
        s
    })
}

/// Progress on a terminal, shown only once a run has taken [`PROGRESS_DELAY`]: a bar while
/// simulating, then a spinner naming the file being written.
pub struct Progress {
    bar: Option<ProgressBar>,
    spinner: RefCell<Option<ProgressBar>>,
    start: Instant,
    duration: f64,
    /// Simulated time of the next update (updates every 0.2 % of the run).
    next: Cell<f64>,
    shown: Cell<bool>,
}

impl Progress {
    pub fn new(duration: f64) -> Self {
        let bar = std::io::stdout().is_terminal().then(|| {
            let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::hidden());
            if let Ok(style) = ProgressStyle::with_template(
                "simulating [{bar:40}] {percent:>3}% ({elapsed}, about {eta} left)",
            ) {
                bar.set_style(style.progress_chars("=> "));
            }
            bar
        });
        Progress {
            bar,
            spinner: RefCell::new(None),
            start: Instant::now(),
            duration,
            next: Cell::new(0.0),
            shown: Cell::new(false),
        }
    }

    /// Whether progress is (now) on screen.
    fn reveal(&self) -> bool {
        let Some(bar) = &self.bar else { return false };
        if !self.shown.get() && self.start.elapsed() >= PROGRESS_DELAY {
            bar.set_draw_target(ProgressDrawTarget::stderr());
            self.shown.set(true);
        }
        self.shown.get()
    }

    #[inline]
    fn at(&self, t: f64) {
        if t < self.next.get() {
            return;
        }
        self.next.set(t + self.duration / 500.0);
        if let Some(bar) = self.bar.as_ref().filter(|_| self.reveal()) {
            bar.set_position(((t / self.duration).clamp(0.0, 1.0) * 1000.0) as u64);
        }
    }

    /// The simulation is done: removes its bar.
    pub fn done(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }

    /// Shows (once the whole command has taken long enough) which file is being written.
    pub fn writing(&self, what: &str) {
        if !self.reveal() {
            return;
        }
        let mut spinner = self.spinner.borrow_mut();
        let s = spinner.get_or_insert_with(|| {
            let s = ProgressBar::new_spinner();
            if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
                s.set_style(style);
            }
            s.enable_steady_tick(Duration::from_millis(100));
            s
        });
        s.set_message(format!("writing {what}"));
    }

    pub fn clear(&self) {
        self.done();
        if let Some(s) = self.spinner.borrow_mut().take() {
            s.finish_and_clear();
        }
    }
}

/// The torque input, reporting the simulated time it is asked at (every right-hand side
/// evaluation asks it) to the progress bar: `simulate` itself has no progress hook.
pub struct Reporting<'a, I> {
    pub inner: &'a I,
    pub progress: &'a Progress,
}

impl<const N: usize, I: TorqueInput<N>> TorqueInput<N> for Reporting<'_, I> {
    #[inline]
    fn torque(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, robot_sim::input::InputError> {
        self.progress.at(t);
        if super::interrupt::requested() {
            // Stops the run; `execute` reports the interrupt.
            return Err(robot_sim::input::InputError::NonFinite {
                joint: 1,
                t,
                value: f64::NAN,
            });
        }
        self.inner.torque(t, q, qd)
    }
}
