//! What a run records besides its result, only when asked: the time series and the flow
//! fields at requested times. A run without a request stores nothing beyond its result.

use crate::flow::hsmac::FlowSnapshot;

use super::result::SeriesRow;

/// The outputs to record.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Request {
    /// Times of the series rows, s, increasing.
    pub series_times: Vec<f64>,
    /// Times of the flow fields, s.
    pub field_times: Vec<f64>,
}

impl Request {
    /// `samples + 1` evenly spaced series times from 0 to `t_end`.
    pub fn series(t_end: f64, samples: usize) -> Vec<f64> {
        (0..=samples).map(|k| t_end * k as f64 / samples as f64).collect()
    }

    /// Whether anything is asked for.
    pub fn is_empty(&self) -> bool {
        self.series_times.is_empty() && self.field_times.is_empty()
    }
}

/// The recorded outputs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    /// Series rows at the requested times (up to where the run stopped).
    pub series: Vec<SeriesRow>,
    /// Flow fields at the requested times.
    pub fields: Vec<FlowSnapshot>,
}
