//! The statistics of a robust design over its samples.
//!
//! Percentiles are the linearly interpolated order statistics (Hyndman–Fan type 7): the
//! `p`-quantile of sorted values `x₀ ≤ … ≤ x_{n−1}` at `h = (n − 1) p` is
//! `x_⌊h⌋ + (h − ⌊h⌋)(x_⌈h⌉ − x_⌊h⌋)`, which is `x₀` exactly when every value is `x₀`. A sample
//! that never closes counts as an actuation time of `+∞`, so a percentile is `None` (null,
//! an empty field) when either order statistic it interpolates is such a sample: "the valve
//! may not close at all" is what the 95th percentile then says.

/// Actuation and travel percentiles and probabilities over a design's samples.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct RobustSummary {
    /// Samples run.
    pub samples: u32,
    pub actuation_p05_s: Option<f64>,
    pub actuation_p50_s: Option<f64>,
    pub actuation_p95_s: Option<f64>,
    /// Fraction of the samples that close.
    pub p_closes: f64,
    /// Fraction that close inside the target window; `None` without a window.
    pub p_in_window: Option<f64>,
    pub tip_travel_max_p05_mm: Option<f64>,
    pub tip_travel_max_p50_mm: Option<f64>,
    pub tip_travel_max_p95_mm: Option<f64>,
}

/// The type-7 `p`-quantile of `sorted` (ascending, `+∞` allowed at the top); `None` when
/// it falls on or next to a `+∞`, or there are no values.
pub fn quantile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let h = (sorted.len() - 1) as f64 * p;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    let finite = sorted[lo].is_finite() && sorted[hi].is_finite();
    finite.then(|| crate::numerics::sobol::quantile_sorted(sorted, p))
}

/// One sample's outcome: its actuation time (`None`: never closes) and maximum travel, mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleOutcome {
    pub actuation_s: Option<f64>,
    pub travel_mm: f64,
}

/// The summary of `outcomes`; `in_window(t)` tells whether a closing time is in the target
/// window (`None`: no window).
pub fn summarise(outcomes: &[SampleOutcome], in_window: Option<&dyn Fn(f64) -> bool>) -> RobustSummary {
    let n = outcomes.len();
    let mut times: Vec<f64> = outcomes.iter().map(|o| o.actuation_s.unwrap_or(f64::INFINITY)).collect();
    let mut travel: Vec<f64> = outcomes.iter().map(|o| o.travel_mm).collect();
    times.sort_by(f64::total_cmp);
    travel.sort_by(f64::total_cmp);
    let fraction = |k: usize| if n == 0 { 0.0 } else { k as f64 / n as f64 };
    let closes = outcomes.iter().filter(|o| o.actuation_s.is_some()).count();
    let p_in_window = in_window.map(|w| fraction(outcomes.iter().filter(|o| o.actuation_s.is_some_and(w)).count()));
    RobustSummary {
        samples: n as u32,
        actuation_p05_s: quantile(&times, 0.05),
        actuation_p50_s: quantile(&times, 0.50),
        actuation_p95_s: quantile(&times, 0.95),
        p_closes: fraction(closes),
        p_in_window,
        tip_travel_max_p05_mm: quantile(&travel, 0.05),
        tip_travel_max_p50_mm: quantile(&travel, 0.50),
        tip_travel_max_p95_mm: quantile(&travel, 0.95),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_and_the_never_closing_rule() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&x, 0.5), Some(3.0));
        assert_eq!(quantile(&x, 0.05), Some(1.2));
        assert_eq!(quantile(&[7.25; 9], 0.95), Some(7.25));
        let y = [1.0, 2.0, 3.0, f64::INFINITY];
        assert_eq!(quantile(&y, 0.5), Some(2.5));
        assert_eq!(quantile(&y, 0.95), None);
        let o = |t: Option<f64>| SampleOutcome { actuation_s: t, travel_mm: 1.0 };
        let s = summarise(&[o(Some(1.0)), o(None), o(Some(3.0)), o(Some(2.0))], Some(&|t: f64| t < 2.5));
        assert_eq!((s.p_closes, s.p_in_window), (0.75, Some(0.5)));
        assert_eq!(s.actuation_p95_s, None);
        assert_eq!(s.tip_travel_max_p95_mm, Some(1.0));
    }
}
