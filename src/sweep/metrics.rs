//! The metrics a sweep reports per case ([`Metric`], [`CaseMetrics`]) and the sense of an
//! objective over one; the objectives, constraints and feasibility are in
//! [`objectives`](super::objectives).
//!
//! Every metric is a CSV column named with its unit. A metric is *missing* when the case has no
//! value for it (a valve that never closes has no actuation time, error or uptake) or when the
//! value is not finite; a missing metric violates every constraint on it and makes the case
//! infeasible for every objective on it.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// A per-case metric.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Deserialize, Serialize)]
pub enum Metric {
    /// Time from liquid contact to the tip closing the gap, s.
    #[serde(rename = "actuation_time_s")]
    ActuationTimeS,
    /// `|actuation_time_s − target.actuation_time_s|`, s.
    #[serde(rename = "actuation_error_s")]
    ActuationErrorS,
    /// Largest travel of the tip's facing corner toward the tape side (the point that closes
    /// on the pad), mm.
    #[serde(rename = "tip_travel_max_mm")]
    TipTravelMaxMm,
    /// `tip_travel_max_mm − valve.gap_mm`, mm.
    #[serde(rename = "margin_mm")]
    MarginMm,
    /// Liquid held by the wetted paper, channels included, at actuation, µL.
    #[serde(rename = "uptake_ul")]
    UptakeUl,
    /// Strip length × width, mm².
    #[serde(rename = "strip_area_mm2")]
    StripAreaMm2,
    /// Length of the feed path, channels and strip, mm.
    #[serde(rename = "path_length_mm")]
    PathLengthMm,
    /// Time until the whole path is wet, s.
    #[serde(rename = "full_wet_time_s")]
    FullWetTimeS,
    /// 5th percentile of the actuation time over the `[robustness]` samples, s.
    #[serde(rename = "actuation_p05_s")]
    ActuationP05S,
    /// Median actuation time over the samples, s.
    #[serde(rename = "actuation_p50_s")]
    ActuationP50S,
    /// 95th percentile of the actuation time over the samples, s.
    #[serde(rename = "actuation_p95_s")]
    ActuationP95S,
    /// Fraction of the samples that close.
    #[serde(rename = "p_closes")]
    PCloses,
    /// Fraction of the samples that close inside target ± window.
    #[serde(rename = "p_in_window")]
    PInWindow,
    /// 5th percentile of the maximum travel over the samples, mm.
    #[serde(rename = "tip_travel_max_p05_mm")]
    TipTravelMaxP05Mm,
    /// Median maximum travel over the samples, mm.
    #[serde(rename = "tip_travel_max_p50_mm")]
    TipTravelMaxP50Mm,
    /// 95th percentile of the maximum travel over the samples, mm.
    #[serde(rename = "tip_travel_max_p95_mm")]
    TipTravelMaxP95Mm,
    /// Lower bound of the 95 % interval of `p_closes`.
    #[serde(rename = "p_closes_ci95_lo")]
    PClosesCi95Lo,
    /// Upper bound of the 95 % interval of `p_closes`.
    #[serde(rename = "p_closes_ci95_hi")]
    PClosesCi95Hi,
    /// Lower bound of the 95 % interval of `p_in_window`.
    #[serde(rename = "p_in_window_ci95_lo")]
    PInWindowCi95Lo,
    /// Upper bound of the 95 % interval of `p_in_window`.
    #[serde(rename = "p_in_window_ci95_hi")]
    PInWindowCi95Hi,
    /// Lower bound of the 95 % interval of `actuation_p05_s`.
    #[serde(rename = "actuation_p05_s_ci95_lo")]
    ActuationP05SCi95Lo,
    /// Upper bound of the 95 % interval of `actuation_p05_s`.
    #[serde(rename = "actuation_p05_s_ci95_hi")]
    ActuationP05SCi95Hi,
    /// Lower bound of the 95 % interval of `actuation_p50_s`.
    #[serde(rename = "actuation_p50_s_ci95_lo")]
    ActuationP50SCi95Lo,
    /// Upper bound of the 95 % interval of `actuation_p50_s`.
    #[serde(rename = "actuation_p50_s_ci95_hi")]
    ActuationP50SCi95Hi,
    /// Lower bound of the 95 % interval of `actuation_p95_s`.
    #[serde(rename = "actuation_p95_s_ci95_lo")]
    ActuationP95SCi95Lo,
    /// Upper bound of the 95 % interval of `actuation_p95_s`.
    #[serde(rename = "actuation_p95_s_ci95_hi")]
    ActuationP95SCi95Hi,
    /// Lower bound of the 95 % interval of `tip_travel_max_p05_mm`.
    #[serde(rename = "tip_travel_max_p05_mm_ci95_lo")]
    TipTravelMaxP05MmCi95Lo,
    /// Upper bound of the 95 % interval of `tip_travel_max_p05_mm`.
    #[serde(rename = "tip_travel_max_p05_mm_ci95_hi")]
    TipTravelMaxP05MmCi95Hi,
    /// Lower bound of the 95 % interval of `tip_travel_max_p50_mm`.
    #[serde(rename = "tip_travel_max_p50_mm_ci95_lo")]
    TipTravelMaxP50MmCi95Lo,
    /// Upper bound of the 95 % interval of `tip_travel_max_p50_mm`.
    #[serde(rename = "tip_travel_max_p50_mm_ci95_hi")]
    TipTravelMaxP50MmCi95Hi,
    /// Lower bound of the 95 % interval of `tip_travel_max_p95_mm`.
    #[serde(rename = "tip_travel_max_p95_mm_ci95_lo")]
    TipTravelMaxP95MmCi95Lo,
    /// Upper bound of the 95 % interval of `tip_travel_max_p95_mm`.
    #[serde(rename = "tip_travel_max_p95_mm_ci95_hi")]
    TipTravelMaxP95MmCi95Hi,
    /// Largest travel of the tip's mid-plane, mm.
    #[serde(rename = "midplane_travel_max_mm")]
    MidplaneTravelMaxMm,
}

impl Metric {
    /// Every metric, in CSV column order.
    pub const ALL: [Metric; 33] = [
        Metric::ActuationTimeS,
        Metric::ActuationErrorS,
        Metric::TipTravelMaxMm,
        Metric::MarginMm,
        Metric::UptakeUl,
        Metric::StripAreaMm2,
        Metric::PathLengthMm,
        Metric::FullWetTimeS,
        Metric::ActuationP05S,
        Metric::ActuationP50S,
        Metric::ActuationP95S,
        Metric::PCloses,
        Metric::PInWindow,
        Metric::TipTravelMaxP05Mm,
        Metric::TipTravelMaxP50Mm,
        Metric::TipTravelMaxP95Mm,
        Metric::PClosesCi95Lo,
        Metric::PClosesCi95Hi,
        Metric::PInWindowCi95Lo,
        Metric::PInWindowCi95Hi,
        Metric::ActuationP05SCi95Lo,
        Metric::ActuationP05SCi95Hi,
        Metric::ActuationP50SCi95Lo,
        Metric::ActuationP50SCi95Hi,
        Metric::ActuationP95SCi95Lo,
        Metric::ActuationP95SCi95Hi,
        Metric::TipTravelMaxP05MmCi95Lo,
        Metric::TipTravelMaxP05MmCi95Hi,
        Metric::TipTravelMaxP50MmCi95Lo,
        Metric::TipTravelMaxP50MmCi95Hi,
        Metric::TipTravelMaxP95MmCi95Lo,
        Metric::TipTravelMaxP95MmCi95Hi,
        Metric::MidplaneTravelMaxMm,
    ];

    /// The metrics over `[robustness]` samples.
    pub const ROBUST: [Metric; 24] = [
        Metric::ActuationP05S,
        Metric::ActuationP50S,
        Metric::ActuationP95S,
        Metric::PCloses,
        Metric::PInWindow,
        Metric::TipTravelMaxP05Mm,
        Metric::TipTravelMaxP50Mm,
        Metric::TipTravelMaxP95Mm,
        Metric::PClosesCi95Lo,
        Metric::PClosesCi95Hi,
        Metric::PInWindowCi95Lo,
        Metric::PInWindowCi95Hi,
        Metric::ActuationP05SCi95Lo,
        Metric::ActuationP05SCi95Hi,
        Metric::ActuationP50SCi95Lo,
        Metric::ActuationP50SCi95Hi,
        Metric::ActuationP95SCi95Lo,
        Metric::ActuationP95SCi95Hi,
        Metric::TipTravelMaxP05MmCi95Lo,
        Metric::TipTravelMaxP05MmCi95Hi,
        Metric::TipTravelMaxP50MmCi95Lo,
        Metric::TipTravelMaxP50MmCi95Hi,
        Metric::TipTravelMaxP95MmCi95Lo,
        Metric::TipTravelMaxP95MmCi95Hi,
    ];

    /// The name as written in files and CSV headers.
    pub fn name(self) -> &'static str {
        match self {
            Metric::ActuationTimeS => "actuation_time_s",
            Metric::ActuationErrorS => "actuation_error_s",
            Metric::TipTravelMaxMm => "tip_travel_max_mm",
            Metric::MarginMm => "margin_mm",
            Metric::UptakeUl => "uptake_ul",
            Metric::StripAreaMm2 => "strip_area_mm2",
            Metric::PathLengthMm => "path_length_mm",
            Metric::FullWetTimeS => "full_wet_time_s",
            Metric::ActuationP05S => "actuation_p05_s",
            Metric::ActuationP50S => "actuation_p50_s",
            Metric::ActuationP95S => "actuation_p95_s",
            Metric::PCloses => "p_closes",
            Metric::PInWindow => "p_in_window",
            Metric::TipTravelMaxP05Mm => "tip_travel_max_p05_mm",
            Metric::TipTravelMaxP50Mm => "tip_travel_max_p50_mm",
            Metric::TipTravelMaxP95Mm => "tip_travel_max_p95_mm",
            Metric::PClosesCi95Lo => "p_closes_ci95_lo",
            Metric::PClosesCi95Hi => "p_closes_ci95_hi",
            Metric::PInWindowCi95Lo => "p_in_window_ci95_lo",
            Metric::PInWindowCi95Hi => "p_in_window_ci95_hi",
            Metric::ActuationP05SCi95Lo => "actuation_p05_s_ci95_lo",
            Metric::ActuationP05SCi95Hi => "actuation_p05_s_ci95_hi",
            Metric::ActuationP50SCi95Lo => "actuation_p50_s_ci95_lo",
            Metric::ActuationP50SCi95Hi => "actuation_p50_s_ci95_hi",
            Metric::ActuationP95SCi95Lo => "actuation_p95_s_ci95_lo",
            Metric::ActuationP95SCi95Hi => "actuation_p95_s_ci95_hi",
            Metric::TipTravelMaxP05MmCi95Lo => "tip_travel_max_p05_mm_ci95_lo",
            Metric::TipTravelMaxP05MmCi95Hi => "tip_travel_max_p05_mm_ci95_hi",
            Metric::TipTravelMaxP50MmCi95Lo => "tip_travel_max_p50_mm_ci95_lo",
            Metric::TipTravelMaxP50MmCi95Hi => "tip_travel_max_p50_mm_ci95_hi",
            Metric::TipTravelMaxP95MmCi95Lo => "tip_travel_max_p95_mm_ci95_lo",
            Metric::TipTravelMaxP95MmCi95Hi => "tip_travel_max_p95_mm_ci95_hi",
            Metric::MidplaneTravelMaxMm => "midplane_travel_max_mm",
        }
    }

    /// The unit, as a table prints it.
    pub fn unit(self) -> &'static str {
        match self {
            Metric::ActuationTimeS | Metric::ActuationErrorS | Metric::FullWetTimeS => "s",
            Metric::ActuationP05S | Metric::ActuationP50S | Metric::ActuationP95S => "s",
            Metric::TipTravelMaxMm | Metric::MarginMm | Metric::PathLengthMm => "mm",
            Metric::MidplaneTravelMaxMm => "mm",
            Metric::TipTravelMaxP05Mm | Metric::TipTravelMaxP50Mm | Metric::TipTravelMaxP95Mm => "mm",
            Metric::PCloses | Metric::PInWindow => "",
            Metric::PClosesCi95Lo | Metric::PClosesCi95Hi | Metric::PInWindowCi95Lo | Metric::PInWindowCi95Hi => "",
            Metric::ActuationP05SCi95Lo
            | Metric::ActuationP05SCi95Hi
            | Metric::ActuationP50SCi95Lo
            | Metric::ActuationP50SCi95Hi
            | Metric::ActuationP95SCi95Lo
            | Metric::ActuationP95SCi95Hi => "s",
            Metric::TipTravelMaxP05MmCi95Lo
            | Metric::TipTravelMaxP05MmCi95Hi
            | Metric::TipTravelMaxP50MmCi95Lo
            | Metric::TipTravelMaxP50MmCi95Hi
            | Metric::TipTravelMaxP95MmCi95Lo
            | Metric::TipTravelMaxP95MmCi95Hi => "mm",
            Metric::UptakeUl => "µL",
            Metric::StripAreaMm2 => "mm²",
        }
    }

    /// Whether the metric exists only for a sweep with `[robustness]`.
    pub fn is_robust(self) -> bool {
        Metric::ROBUST.contains(&self)
    }

    /// The lower and upper bounds of the metric's 95 % interval, for a robust statistic.
    pub fn interval(self) -> Option<(Metric, Metric)> {
        Some(match self {
            Metric::PCloses => (Metric::PClosesCi95Lo, Metric::PClosesCi95Hi),
            Metric::PInWindow => (Metric::PInWindowCi95Lo, Metric::PInWindowCi95Hi),
            Metric::ActuationP05S => (Metric::ActuationP05SCi95Lo, Metric::ActuationP05SCi95Hi),
            Metric::ActuationP50S => (Metric::ActuationP50SCi95Lo, Metric::ActuationP50SCi95Hi),
            Metric::ActuationP95S => (Metric::ActuationP95SCi95Lo, Metric::ActuationP95SCi95Hi),
            Metric::TipTravelMaxP05Mm => (Metric::TipTravelMaxP05MmCi95Lo, Metric::TipTravelMaxP05MmCi95Hi),
            Metric::TipTravelMaxP50Mm => (Metric::TipTravelMaxP50MmCi95Lo, Metric::TipTravelMaxP50MmCi95Hi),
            Metric::TipTravelMaxP95Mm => (Metric::TipTravelMaxP95MmCi95Lo, Metric::TipTravelMaxP95MmCi95Hi),
            _ => return None,
        })
    }

    /// The metric named `name`, if any.
    pub fn parse(name: &str) -> Option<Metric> {
        Metric::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Every metric name, for messages and suggestions.
    pub fn names() -> impl Iterator<Item = &'static str> {
        Metric::ALL.into_iter().map(Metric::name)
    }
}

impl fmt::Display for Metric {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Metric {
    type Err = String;

    fn from_str(s: &str) -> Result<Metric, String> {
        Metric::parse(s).ok_or_else(|| {
            let hint = crate::design::error::nearest(s, Metric::names())
                .map(|n| format!("; did you mean `{n}`?"))
                .unwrap_or_else(|| format!(" (metrics: {})", Metric::names().collect::<Vec<_>>().join(", ")));
            format!("unknown metric `{s}`{hint}")
        })
    }
}

/// Whether an objective is minimised or maximised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Sense {
    Min,
    Max,
}

impl Sense {
    /// `value` as a quantity to minimise: itself for `min`, negated for `max` (and `-0` as
    /// `0`, so that equal values compare equal in every ordering).
    pub fn to_min(self, value: f64) -> f64 {
        match self {
            Sense::Min => value + 0.0,
            Sense::Max => -value + 0.0,
        }
    }

    /// The name as written in files.
    pub fn name(self) -> &'static str {
        match self {
            Sense::Min => "min",
            Sense::Max => "max",
        }
    }
}

impl FromStr for Sense {
    type Err = String;

    fn from_str(s: &str) -> Result<Sense, String> {
        match s {
            "min" => Ok(Sense::Min),
            "max" => Ok(Sense::Max),
            _ => Err(format!("unknown sense `{s}`: expected `min` or `max`")),
        }
    }
}

/// One case's metrics; `None` where the case has no value.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct CaseMetrics {
    pub actuation_time_s: Option<f64>,
    pub actuation_error_s: Option<f64>,
    pub tip_travel_max_mm: Option<f64>,
    pub margin_mm: Option<f64>,
    pub uptake_ul: Option<f64>,
    pub strip_area_mm2: Option<f64>,
    pub path_length_mm: Option<f64>,
    pub full_wet_time_s: Option<f64>,
    pub actuation_p05_s: Option<f64>,
    pub actuation_p50_s: Option<f64>,
    pub actuation_p95_s: Option<f64>,
    pub p_closes: Option<f64>,
    pub p_in_window: Option<f64>,
    pub tip_travel_max_p05_mm: Option<f64>,
    pub tip_travel_max_p50_mm: Option<f64>,
    pub tip_travel_max_p95_mm: Option<f64>,
    pub p_closes_ci95_lo: Option<f64>,
    pub p_closes_ci95_hi: Option<f64>,
    pub p_in_window_ci95_lo: Option<f64>,
    pub p_in_window_ci95_hi: Option<f64>,
    pub actuation_p05_s_ci95_lo: Option<f64>,
    pub actuation_p05_s_ci95_hi: Option<f64>,
    pub actuation_p50_s_ci95_lo: Option<f64>,
    pub actuation_p50_s_ci95_hi: Option<f64>,
    pub actuation_p95_s_ci95_lo: Option<f64>,
    pub actuation_p95_s_ci95_hi: Option<f64>,
    pub tip_travel_max_p05_mm_ci95_lo: Option<f64>,
    pub tip_travel_max_p05_mm_ci95_hi: Option<f64>,
    pub tip_travel_max_p50_mm_ci95_lo: Option<f64>,
    pub tip_travel_max_p50_mm_ci95_hi: Option<f64>,
    pub tip_travel_max_p95_mm_ci95_lo: Option<f64>,
    pub tip_travel_max_p95_mm_ci95_hi: Option<f64>,
    pub midplane_travel_max_mm: Option<f64>,
}

impl CaseMetrics {
    /// Set the robust metrics from `summary`.
    pub fn set_robust(&mut self, summary: &crate::robust::RobustSummary) {
        self.actuation_p05_s = summary.actuation_p05_s;
        self.actuation_p50_s = summary.actuation_p50_s;
        self.actuation_p95_s = summary.actuation_p95_s;
        self.p_closes = Some(summary.p_closes);
        self.p_in_window = summary.p_in_window;
        self.tip_travel_max_p05_mm = summary.tip_travel_max_p05_mm;
        self.tip_travel_max_p50_mm = summary.tip_travel_max_p50_mm;
        self.tip_travel_max_p95_mm = summary.tip_travel_max_p95_mm;
        self.p_closes_ci95_lo = Some(summary.p_closes_ci95_lo);
        self.p_closes_ci95_hi = Some(summary.p_closes_ci95_hi);
        self.p_in_window_ci95_lo = summary.p_in_window_ci95_lo;
        self.p_in_window_ci95_hi = summary.p_in_window_ci95_hi;
        self.actuation_p05_s_ci95_lo = summary.actuation_p05_s_ci95_lo;
        self.actuation_p05_s_ci95_hi = summary.actuation_p05_s_ci95_hi;
        self.actuation_p50_s_ci95_lo = summary.actuation_p50_s_ci95_lo;
        self.actuation_p50_s_ci95_hi = summary.actuation_p50_s_ci95_hi;
        self.actuation_p95_s_ci95_lo = summary.actuation_p95_s_ci95_lo;
        self.actuation_p95_s_ci95_hi = summary.actuation_p95_s_ci95_hi;
        self.tip_travel_max_p05_mm_ci95_lo = summary.tip_travel_max_p05_mm_ci95_lo;
        self.tip_travel_max_p05_mm_ci95_hi = summary.tip_travel_max_p05_mm_ci95_hi;
        self.tip_travel_max_p50_mm_ci95_lo = summary.tip_travel_max_p50_mm_ci95_lo;
        self.tip_travel_max_p50_mm_ci95_hi = summary.tip_travel_max_p50_mm_ci95_hi;
        self.tip_travel_max_p95_mm_ci95_lo = summary.tip_travel_max_p95_mm_ci95_lo;
        self.tip_travel_max_p95_mm_ci95_hi = summary.tip_travel_max_p95_mm_ci95_hi;
    }

    /// The value of `metric`, if present and finite.
    pub fn get(&self, metric: Metric) -> Option<f64> {
        let v = match metric {
            Metric::ActuationTimeS => self.actuation_time_s,
            Metric::ActuationErrorS => self.actuation_error_s,
            Metric::TipTravelMaxMm => self.tip_travel_max_mm,
            Metric::MarginMm => self.margin_mm,
            Metric::UptakeUl => self.uptake_ul,
            Metric::StripAreaMm2 => self.strip_area_mm2,
            Metric::PathLengthMm => self.path_length_mm,
            Metric::FullWetTimeS => self.full_wet_time_s,
            Metric::ActuationP05S => self.actuation_p05_s,
            Metric::ActuationP50S => self.actuation_p50_s,
            Metric::ActuationP95S => self.actuation_p95_s,
            Metric::PCloses => self.p_closes,
            Metric::PInWindow => self.p_in_window,
            Metric::TipTravelMaxP05Mm => self.tip_travel_max_p05_mm,
            Metric::TipTravelMaxP50Mm => self.tip_travel_max_p50_mm,
            Metric::TipTravelMaxP95Mm => self.tip_travel_max_p95_mm,
            Metric::PClosesCi95Lo => self.p_closes_ci95_lo,
            Metric::PClosesCi95Hi => self.p_closes_ci95_hi,
            Metric::PInWindowCi95Lo => self.p_in_window_ci95_lo,
            Metric::PInWindowCi95Hi => self.p_in_window_ci95_hi,
            Metric::ActuationP05SCi95Lo => self.actuation_p05_s_ci95_lo,
            Metric::ActuationP05SCi95Hi => self.actuation_p05_s_ci95_hi,
            Metric::ActuationP50SCi95Lo => self.actuation_p50_s_ci95_lo,
            Metric::ActuationP50SCi95Hi => self.actuation_p50_s_ci95_hi,
            Metric::ActuationP95SCi95Lo => self.actuation_p95_s_ci95_lo,
            Metric::ActuationP95SCi95Hi => self.actuation_p95_s_ci95_hi,
            Metric::TipTravelMaxP05MmCi95Lo => self.tip_travel_max_p05_mm_ci95_lo,
            Metric::TipTravelMaxP05MmCi95Hi => self.tip_travel_max_p05_mm_ci95_hi,
            Metric::TipTravelMaxP50MmCi95Lo => self.tip_travel_max_p50_mm_ci95_lo,
            Metric::TipTravelMaxP50MmCi95Hi => self.tip_travel_max_p50_mm_ci95_hi,
            Metric::TipTravelMaxP95MmCi95Lo => self.tip_travel_max_p95_mm_ci95_lo,
            Metric::TipTravelMaxP95MmCi95Hi => self.tip_travel_max_p95_mm_ci95_hi,
            Metric::MidplaneTravelMaxMm => self.midplane_travel_max_mm,
        };
        v.filter(|x| x.is_finite())
    }

    /// Set `metric` to `value`.
    pub fn set(&mut self, metric: Metric, value: Option<f64>) {
        let slot = match metric {
            Metric::ActuationTimeS => &mut self.actuation_time_s,
            Metric::ActuationErrorS => &mut self.actuation_error_s,
            Metric::TipTravelMaxMm => &mut self.tip_travel_max_mm,
            Metric::MarginMm => &mut self.margin_mm,
            Metric::UptakeUl => &mut self.uptake_ul,
            Metric::StripAreaMm2 => &mut self.strip_area_mm2,
            Metric::PathLengthMm => &mut self.path_length_mm,
            Metric::FullWetTimeS => &mut self.full_wet_time_s,
            Metric::ActuationP05S => &mut self.actuation_p05_s,
            Metric::ActuationP50S => &mut self.actuation_p50_s,
            Metric::ActuationP95S => &mut self.actuation_p95_s,
            Metric::PCloses => &mut self.p_closes,
            Metric::PInWindow => &mut self.p_in_window,
            Metric::TipTravelMaxP05Mm => &mut self.tip_travel_max_p05_mm,
            Metric::TipTravelMaxP50Mm => &mut self.tip_travel_max_p50_mm,
            Metric::TipTravelMaxP95Mm => &mut self.tip_travel_max_p95_mm,
            Metric::PClosesCi95Lo => &mut self.p_closes_ci95_lo,
            Metric::PClosesCi95Hi => &mut self.p_closes_ci95_hi,
            Metric::PInWindowCi95Lo => &mut self.p_in_window_ci95_lo,
            Metric::PInWindowCi95Hi => &mut self.p_in_window_ci95_hi,
            Metric::ActuationP05SCi95Lo => &mut self.actuation_p05_s_ci95_lo,
            Metric::ActuationP05SCi95Hi => &mut self.actuation_p05_s_ci95_hi,
            Metric::ActuationP50SCi95Lo => &mut self.actuation_p50_s_ci95_lo,
            Metric::ActuationP50SCi95Hi => &mut self.actuation_p50_s_ci95_hi,
            Metric::ActuationP95SCi95Lo => &mut self.actuation_p95_s_ci95_lo,
            Metric::ActuationP95SCi95Hi => &mut self.actuation_p95_s_ci95_hi,
            Metric::TipTravelMaxP05MmCi95Lo => &mut self.tip_travel_max_p05_mm_ci95_lo,
            Metric::TipTravelMaxP05MmCi95Hi => &mut self.tip_travel_max_p05_mm_ci95_hi,
            Metric::TipTravelMaxP50MmCi95Lo => &mut self.tip_travel_max_p50_mm_ci95_lo,
            Metric::TipTravelMaxP50MmCi95Hi => &mut self.tip_travel_max_p50_mm_ci95_hi,
            Metric::TipTravelMaxP95MmCi95Lo => &mut self.tip_travel_max_p95_mm_ci95_lo,
            Metric::TipTravelMaxP95MmCi95Hi => &mut self.tip_travel_max_p95_mm_ci95_hi,
            Metric::MidplaneTravelMaxMm => &mut self.midplane_travel_max_mm,
        };
        *slot = value;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for m in Metric::ALL {
            assert_eq!(Metric::parse(m.name()), Some(m));
            assert_eq!(m.name().parse::<Metric>(), Ok(m));
            let toml = format!("metric = \"{}\"", m.name());
            #[derive(Deserialize)]
            struct T {
                metric: Metric,
            }
            assert_eq!(toml::from_str::<T>(&toml).unwrap().metric, m);
        }
        let e = "actuation_tiem_s".parse::<Metric>().unwrap_err();
        assert!(e.contains("did you mean `actuation_time_s`?"), "{e}");
    }
}
