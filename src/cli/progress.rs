//! The one progress reporter of the long commands (`sweep run`, `sensitivity`, `size`): an
//! `indicatif` bar when stderr is a terminal; off one (a Slurm log, a pipe, CI) one line at most
//! every [`INTERVAL_S`] seconds,
//!
//! ```text
//! progress: 1 200/5 400 cases (22 %), 300 cases/s, ETA 14.0 s, 4.0 s elapsed
//! ```
//!
//! and a last line when the work is done, if any line was printed. A line is printed when the
//! count moves and the interval has passed, and also by a ticker thread when the count has
//! not moved for an interval (a first chunk of slow cases still shows that the run is alive).
//! `--quiet` turns both off. The interval can be shortened for tests by the environment
//! variable [`INTERVAL_ENV`] (seconds, e.g. `0` for a line at every update; the ticker then
//! wakes every [`MIN_TICK_S`]).

use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Seconds between two progress lines off a terminal.
pub const INTERVAL_S: f64 = 10.0;
/// The environment variable that overrides [`INTERVAL_S`] (for tests).
pub const INTERVAL_ENV: &str = "BMAC_PROGRESS_INTERVAL_S";
/// The shortest sleep of the ticker thread, s.
pub const MIN_TICK_S: f64 = 0.05;

/// Progress of a count of items (cases, runs) toward a total.
pub struct Progress {
    mode: Mode,
}

enum Mode {
    Off,
    Bar(indicatif::ProgressBar),
    Lines(Arc<Lines>, Mutex<Option<std::thread::JoinHandle<()>>>),
}

/// The state of the line reporter; updated from any thread.
struct Lines {
    what: &'static str,
    started: Instant,
    interval: Duration,
    total: AtomicU64,
    done: AtomicU64,
    /// Nanoseconds after `started` of the last line (or of the start).
    last: AtomicU64,
    printed: AtomicBool,
    /// Set when the work is done: the ticker stops.
    stop: AtomicBool,
}

impl Progress {
    /// A reporter of `what` (the plural noun, e.g. "cases"): a bar on a terminal, lines off
    /// one, nothing when `quiet`.
    pub fn new(what: &'static str, quiet: bool) -> Progress {
        let mode = if quiet {
            Mode::Off
        } else if std::io::stderr().is_terminal() {
            Mode::Bar(bar(what))
        } else {
            let lines = Arc::new(Lines {
                what,
                started: Instant::now(),
                interval: interval(),
                total: AtomicU64::new(0),
                done: AtomicU64::new(0),
                last: AtomicU64::new(0),
                printed: AtomicBool::new(false),
                stop: AtomicBool::new(false),
            });
            let ticker = Arc::clone(&lines);
            let handle = std::thread::Builder::new().name("progress".into()).spawn(move || ticker.tick()).ok();
            Mode::Lines(lines, Mutex::new(handle))
        };
        Progress { mode }
    }

    /// Set the total (the items still to do).
    pub fn set_total(&self, total: u64) {
        match &self.mode {
            Mode::Off => {}
            Mode::Bar(b) => b.set_length(total),
            Mode::Lines(l, _) => l.total.store(total, Ordering::Relaxed),
        }
    }

    /// `n` more items are done.
    pub fn inc(&self, n: u64) {
        match &self.mode {
            Mode::Off => {}
            Mode::Bar(b) => b.inc(n),
            Mode::Lines(l, _) => {
                l.done.fetch_add(n, Ordering::Relaxed);
                l.maybe_print();
            }
        }
    }

    /// The work is done: clear the bar, or stop the ticker and print a last line if any line
    /// was printed.
    pub fn finish(&self) {
        match &self.mode {
            Mode::Off => {}
            Mode::Bar(b) => b.finish_and_clear(),
            Mode::Lines(l, handle) => {
                if l.stop_ticker(handle) && l.printed.load(Ordering::Relaxed) {
                    l.print();
                }
            }
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        match &self.mode {
            Mode::Bar(b) => b.finish_and_clear(),
            Mode::Lines(l, handle) => {
                l.stop_ticker(handle);
            }
            Mode::Off => {}
        }
    }
}

/// The interval between lines: [`INTERVAL_ENV`] if it holds a number of seconds, else
/// [`INTERVAL_S`].
fn interval() -> Duration {
    let seconds = std::env::var(INTERVAL_ENV)
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s >= 0.0)
        .unwrap_or(INTERVAL_S);
    Duration::from_secs_f64(seconds)
}

fn bar(what: &'static str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(0);
    let template = format!("{{bar:40.cyan/blue}} {{pos}}/{{len}} {what}  {{rate}}  ETA {{eta}}  {{elapsed}} elapsed");
    bar.set_style(
        indicatif::ProgressStyle::with_template(&template)
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .with_key("rate", move |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{:.0} {what}/s", state.per_sec());
            }),
    );
    bar
}

impl Lines {
    /// The ticker: wake every interval (at least [`MIN_TICK_S`]) and print a line if none was
    /// printed for an interval, until stopped.
    fn tick(&self) {
        let sleep = self.interval.max(Duration::from_secs_f64(MIN_TICK_S));
        while !self.stop.load(Ordering::Relaxed) {
            std::thread::park_timeout(sleep);
            if !self.stop.load(Ordering::Relaxed) {
                self.maybe_print();
            }
        }
    }

    /// Stop the ticker thread and wait for it; whether it was still running.
    fn stop_ticker(&self, handle: &Mutex<Option<std::thread::JoinHandle<()>>>) -> bool {
        let was_running = !self.stop.swap(true, Ordering::Relaxed);
        let taken = handle.lock().map(|mut h| h.take()).unwrap_or(None);
        if let Some(h) = taken {
            h.thread().unpark();
            let _ = h.join();
        }
        was_running
    }

    /// Print a line if the interval has passed since the last one (one thread wins the race).
    fn maybe_print(&self) {
        let now = self.started.elapsed().as_nanos().min(u128::from(u64::MAX)) as u64;
        let last = self.last.load(Ordering::Relaxed);
        if now.saturating_sub(last) < self.interval.as_nanos().min(u128::from(u64::MAX)) as u64 {
            return;
        }
        if self.last.compare_exchange(last, now, Ordering::Relaxed, Ordering::Relaxed).is_ok() {
            self.printed.store(true, Ordering::Relaxed);
            self.print();
        }
    }

    fn print(&self) {
        let line = line(
            self.what,
            self.done.load(Ordering::Relaxed),
            self.total.load(Ordering::Relaxed),
            self.started.elapsed().as_secs_f64(),
        );
        let mut err = std::io::stderr().lock();
        let _ = writeln!(err, "{line}");
    }
}

/// One progress line: done of total (percent), rate, ETA and elapsed time.
pub fn line(what: &str, done: u64, total: u64, elapsed: f64) -> String {
    let rate = if elapsed > 0.0 { done as f64 / elapsed } else { 0.0 };
    let percent = (100 * done.min(total)).checked_div(total).unwrap_or(0);
    let eta = if total == 0 {
        "unknown".to_string()
    } else if done >= total {
        "0 s".to_string()
    } else if rate > 0.0 {
        duration((total - done) as f64 / rate)
    } else {
        "unknown".to_string()
    };
    format!(
        "progress: {}/{} {what} ({percent} %), {} {what}/s, ETA {eta}, {} elapsed",
        grouped(done),
        grouped(total),
        rate_text(rate),
        duration(elapsed)
    )
}

fn rate_text(rate: f64) -> String {
    if rate >= 100.0 {
        format!("{rate:.0}")
    } else if rate >= 1.0 {
        format!("{rate:.1}")
    } else {
        format!("{rate:.3}")
    }
}

/// A duration in the largest unit that keeps it readable: `4.2 s`, `3 min 20 s`, `2 h 5 min`.
pub fn duration(seconds: f64) -> String {
    if !seconds.is_finite() {
        return "unknown".into();
    }
    let s = seconds.max(0.0);
    if s < 60.0 {
        format!("{s:.1} s")
    } else if s < 3600.0 {
        format!("{} min {} s", (s / 60.0).floor(), (s % 60.0).floor())
    } else {
        format!("{} h {} min", (s / 3600.0).floor(), ((s % 3600.0) / 60.0).floor())
    }
}

/// An estimated duration, `≈` and two significant figures below ten seconds (`≈ 0.12 s`,
/// `≈ 3.5 s`), else as [`duration`] gives it; `< 1 ms` below a millisecond, `0 s` for none.
pub fn approx_seconds(seconds: f64) -> String {
    if seconds <= 0.0 {
        "0 s".into()
    } else if seconds < 1e-3 {
        "< 1 ms".into()
    } else if seconds < 10.0 {
        let digits = (1 - seconds.log10().floor() as i32).max(0) as usize;
        format!("≈ {seconds:.digits$} s")
    } else if seconds < 60.0 {
        format!("≈ {seconds:.0} s")
    } else {
        format!("≈ {}", duration(seconds))
    }
}

/// A count with its thousands grouped by spaces: `5 400`, `1 000 000`.
pub fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_are_grouped_by_thousands() {
        assert_eq!(grouped(0), "0");
        assert_eq!(grouped(999), "999");
        assert_eq!(grouped(5400), "5 400");
        assert_eq!(grouped(1_000_000), "1 000 000");
    }

    #[test]
    fn a_line_has_the_count_the_rate_and_the_eta() {
        // 1200 of 5400 in 4 s: 300 per second, 4200 left, 14 s.
        assert_eq!(
            line("cases", 1200, 5400, 4.0),
            "progress: 1 200/5 400 cases (22 %), 300 cases/s, ETA 14.0 s, 4.0 s elapsed"
        );
        assert_eq!(line("runs", 3, 3, 200.0), "progress: 3/3 runs (100 %), 0.015 runs/s, ETA 0 s, 3 min 20 s elapsed");
        assert_eq!(duration(7500.0), "2 h 5 min");
        let approx: Vec<String> = [0.0, 2e-4, 0.1234, 3.45, 40.2, 200.0].map(approx_seconds).into();
        assert_eq!(approx, ["0 s", "< 1 ms", "≈ 0.12 s", "≈ 3.5 s", "≈ 40 s", "≈ 3 min 20 s"]);
    }
}
