//! What a run records besides its result, only when asked: the time series and the flow
//! fields at requested times. A run without a request stores nothing beyond its result.

use crate::flow::hsmac::FlowSnapshot;

use super::frames::StripFrame;
use super::result::SeriesRow;

/// The outputs to record.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Request {
    /// Times of the series rows, s, increasing.
    pub series_times: Vec<f64>,
    /// Times of the flow fields, s.
    pub field_times: Vec<f64>,
    /// Times of strip frames, s, increasing.
    pub frame_times: Vec<f64>,
    /// Add a frame at the actuation time, if the valve closes.
    pub frame_at_actuation: bool,
}

impl Request {
    /// `samples + 1` evenly spaced series times from 0 to `t_end`.
    pub fn series(t_end: f64, samples: usize) -> Vec<f64> {
        (0..=samples).map(|k| t_end * k as f64 / samples as f64).collect()
    }

    /// [`Request::series`], with rows packed around an event at `event` (the actuation): a row
    /// at exactly `event`, and [`EVENT_ROWS`] rows spaced `event / 20` over `(0, 2·event]`
    /// (those within `t_end`), so that the approach to the event and what follows it are
    /// resolved however early it comes. Increasing, exact duplicates dropped.
    pub fn series_with_event(t_end: f64, samples: usize, event: Option<f64>) -> Vec<f64> {
        let mut out = Self::series(t_end, samples);
        if let Some(t) = event.filter(|t| t.is_finite() && *t > 0.0 && *t <= t_end) {
            let half = EVENT_ROWS / 2;
            let dense = (1..=EVENT_ROWS).filter(|&k| k != half).map(|k| t * k as f64 / half as f64);
            out.extend(dense.filter(|x| *x <= t_end));
            out.sort_by(f64::total_cmp);
            out.dedup();
            return with_time(&out, Some(t));
        }
        out
    }

    /// Whether anything is asked for.
    pub fn is_empty(&self) -> bool {
        self.series_times.is_empty()
            && self.field_times.is_empty()
            && self.frame_times.is_empty()
            && !self.frame_at_actuation
    }
}

/// Rows that [`Request::series_with_event`] packs around an event.
pub const EVENT_ROWS: usize = 40;

/// The recorded outputs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    /// Series rows at the requested times (up to where the run stopped).
    pub series: Vec<SeriesRow>,
    /// Flow fields at the requested times.
    pub fields: Vec<FlowSnapshot>,
    /// Strip frames at the requested times (and at actuation when asked), in time order.
    pub frames: Vec<StripFrame>,
}

/// Insert `time` into sorted `times` unless an equal time is there already.
pub fn with_time(times: &[f64], time: Option<f64>) -> Vec<f64> {
    let mut out = times.to_vec();
    if let Some(t) = time {
        if !out.iter().any(|x| (x - t).abs() <= 1e-12 * t.abs().max(1e-300)) {
            let k = out.partition_point(|x| *x < t);
            out.insert(k, t);
        }
    }
    out
}
