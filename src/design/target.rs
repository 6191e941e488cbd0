//! `[target]` of a design or sweep file: the actuation time a valve aims for and the window
//! around it. `bmac run` reports `actuation_error_s` and `in_window` against it (and, with
//! `[robustness]`, `p_in_window`); a sweep measures every case against its own `[target]`, or
//! its base design's when it has none.

use serde::Serialize;

use super::error::{fmt_value, DesignError, SourceFile};
use super::schema::TargetSection;

/// A checked `[target]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Target {
    /// Target actuation time, s.
    pub actuation_time_s: f64,
    /// Half-width of the acceptable window, s, if given.
    pub window_s: Option<f64>,
}

impl Target {
    /// `actuation_error_s` of a valve closing at `actuation_time_s`: `|t − target|`.
    pub fn error(&self, actuation_time_s: f64) -> f64 {
        (actuation_time_s - self.actuation_time_s).abs()
    }

    /// Whether a valve closing at `actuation_time_s` closes inside target ± window (one that
    /// never closes, or a target without a window, is not in the window).
    pub fn in_window(&self, actuation_time_s: Option<f64>) -> bool {
        match (actuation_time_s, self.window_s) {
            (Some(t), Some(w)) if t.is_finite() => self.error(t) <= w,
            _ => false,
        }
    }
}

/// Check `[target]`: a positive, finite actuation time and a window of zero or more.
pub fn parse(raw: &TargetSection, file: &SourceFile) -> Result<Target, DesignError> {
    if !(raw.actuation_time_s.is_finite() && raw.actuation_time_s > 0.0) {
        return Err(file.error(
            &["target", "actuation_time_s"],
            format!("must be positive and finite, but is {}", fmt_value(raw.actuation_time_s)),
            None,
        ));
    }
    if let Some(w) = raw.window_s.filter(|w| !(w.is_finite() && *w >= 0.0)) {
        return Err(file.error(
            &["target", "window_s"],
            format!("must be zero or positive, and finite, but is {}", fmt_value(w)),
            None,
        ));
    }
    Ok(Target { actuation_time_s: raw.actuation_time_s, window_s: raw.window_s })
}
