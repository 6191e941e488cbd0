//! The statistics of a robust design over its samples.
//!
//! Percentiles are the linearly interpolated order statistics (Hyndman–Fan type 7): the
//! `p`-quantile of sorted values `x₀ ≤ … ≤ x_{n−1}` at `h = (n − 1) p` is
//! `x_⌊h⌋ + (h − ⌊h⌋)(x_⌈h⌉ − x_⌊h⌋)`, which is `x₀` exactly when every value is `x₀`. A sample
//! that never closes counts as an actuation time of `+∞`, so a percentile is `None` (null,
//! an empty field) when either order statistic it interpolates is such a sample: "the valve
//! may not close at all" is what the 95th percentile then says.
//!
//! Every statistic has a 95 % interval beside it (`_ci95_lo`, `_ci95_hi`):
//! - a probability from the spread of its [`super::stream::REPLICATES`] independent
//!   randomised-QMC replicates: `p̂ ± t₀.₉₇₅,R−1 s_R / √R`, `s_R` the standard deviation of the
//!   replicates' fractions, clipped to [0, 1]. Wilson's score interval for `k` of `n` would be
//!   valid too, but the Sobol points stratify each key, so it is several times too wide. Where
//!   the replicates all agree (`s_R = 0`: every sample closes, say) or there is one replicate
//!   (under 16 samples), Wilson's interval is the one given: agreement is no proof that the
//!   probability is exactly 0 or 1.
//! - a percentile `ξ_p` from the order statistics, distribution-free: `[x₍ₐ₎, x₍ᵦ₎]` with `a` the
//!   largest and `b` the smallest ranks for which `P(B < a) ≤ 2.5 %` and `P(B ≥ b) ≤ 2.5 %`,
//!   `B ~ Bin(n, p)` the count of samples below `ξ_p` (conservative under stratified points).
//!   A bound past the samples (too few of them: the 5th percentile's lower bound needs 72) or
//!   on a sample that never closes is `None`.

use statrs::distribution::{ContinuousCDF, StudentsT};

/// Actuation and travel percentiles and probabilities over a design's samples, each with
/// its 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct RobustSummary {
    /// Samples run.
    pub samples: u32,
    /// Independent replicates the intervals come from.
    pub replicates: u32,
    pub actuation_p05_s: Option<f64>,
    pub actuation_p05_s_ci95_lo: Option<f64>,
    pub actuation_p05_s_ci95_hi: Option<f64>,
    pub actuation_p50_s: Option<f64>,
    pub actuation_p50_s_ci95_lo: Option<f64>,
    pub actuation_p50_s_ci95_hi: Option<f64>,
    pub actuation_p95_s: Option<f64>,
    pub actuation_p95_s_ci95_lo: Option<f64>,
    pub actuation_p95_s_ci95_hi: Option<f64>,
    /// Fraction of the samples that close.
    pub p_closes: f64,
    pub p_closes_ci95_lo: f64,
    pub p_closes_ci95_hi: f64,
    /// Fraction that close inside the target window; `None` without a window.
    pub p_in_window: Option<f64>,
    pub p_in_window_ci95_lo: Option<f64>,
    pub p_in_window_ci95_hi: Option<f64>,
    pub tip_travel_max_p05_mm: Option<f64>,
    pub tip_travel_max_p05_mm_ci95_lo: Option<f64>,
    pub tip_travel_max_p05_mm_ci95_hi: Option<f64>,
    pub tip_travel_max_p50_mm: Option<f64>,
    pub tip_travel_max_p50_mm_ci95_lo: Option<f64>,
    pub tip_travel_max_p50_mm_ci95_hi: Option<f64>,
    pub tip_travel_max_p95_mm: Option<f64>,
    pub tip_travel_max_p95_mm_ci95_lo: Option<f64>,
    pub tip_travel_max_p95_mm_ci95_hi: Option<f64>,
}

/// The two-sided 95 % level.
const Z95: f64 = 1.959_963_984_540_054;

/// Wilson's score interval for `k` successes in `n` trials.
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (n, p) = (n as f64, k as f64 / n as f64);
    let z2 = Z95 * Z95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z95 / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The half-width of Wilson's interval at fraction `p` of `n` samples.
pub fn wilson_half_width(p: f64, n: u32) -> f64 {
    let (lo, hi) = wilson((p * f64::from(n)).round() as usize, n as usize);
    0.5 * (hi - lo)
}

/// The fewest samples whose Wilson interval at fraction `p` is at most `half` wide on each
/// side (at most the stream's 65 536).
pub fn samples_for_half_width(p: f64, half: f64) -> u32 {
    (1..=1u32 << 16).find(|&n| wilson_half_width(p, n) <= half).unwrap_or(1 << 16)
}

/// The 95 % interval of the mean of `values` (one per independent replicate) about
/// `estimate`: Student's t on their spread, or `None` when they agree or are fewer than two.
pub fn replicate_interval(values: &[f64], estimate: f64) -> Option<(f64, f64)> {
    let r = values.len();
    if r < 2 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / r as f64;
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (r - 1) as f64;
    if var <= 0.0 {
        return None;
    }
    let t = StudentsT::new(0.0, 1.0, (r - 1) as f64).ok()?.inverse_cdf(0.975);
    let half = t * (var / r as f64).sqrt();
    Some((estimate - half, estimate + half))
}

/// The fraction of `hits` in each replicate (sample `i` is in replicate `i mod replicates`).
fn replicate_fractions(hits: &[bool], replicates: u32) -> Vec<f64> {
    let reps = replicates.max(1) as usize;
    (0..reps)
        .map(|r| {
            let own: Vec<bool> = hits.iter().skip(r).step_by(reps).copied().collect();
            own.iter().filter(|h| **h).count() as f64 / own.len().max(1) as f64
        })
        .collect()
}

/// The fraction of `hits` and its 95 % interval over `replicates` replicates (sample `i` is
/// in replicate `i mod replicates`).
pub fn proportion(hits: &[bool], replicates: u32) -> (f64, f64, f64) {
    let (n, k) = (hits.len(), hits.iter().filter(|h| **h).count());
    let p = if n == 0 { 0.0 } else { k as f64 / n as f64 };
    let fractions = replicate_fractions(hits, replicates);
    let (lo, hi) = replicate_interval(&fractions, p).unwrap_or_else(|| wilson(k, n));
    (p, lo.max(0.0), hi.min(1.0))
}

/// The difference `p_A − p_B` of two designs' fractions of `hits` over the same samples (in
/// sample order, `replicates` replicates) and its 95 % interval, from the replicates' paired
/// differences (where they all agree, `±` Wilson's upper bound on the probability that a pair
/// differs). Under common random numbers the pairs share their paper, and the interval is that
/// of the designs' difference alone.
pub fn paired_difference(a: &[bool], b: &[bool], replicates: u32) -> (f64, f64, f64) {
    let (pa, _, _) = proportion(a, replicates);
    let (pb, _, _) = proportion(b, replicates);
    let d = pa - pb;
    let (fa, fb) = (replicate_fractions(a, replicates), replicate_fractions(b, replicates));
    let diffs: Vec<f64> = fa.iter().zip(&fb).map(|(x, y)| x - y).collect();
    let (lo, hi) = replicate_interval(&diffs, d).unwrap_or_else(|| {
        // The replicates agree: |p_A − p_B| is at most the probability that a pair differs,
        // bounded by Wilson's interval on the pairs seen to differ.
        let discordant = a.iter().zip(b).filter(|(x, y)| x != y).count();
        let w = wilson(discordant, a.len()).1;
        (d - w, d + w)
    });
    (d, lo.max(-1.0), hi.min(1.0))
}

/// The difference of the `p`-quantiles of two designs' `values` over the same samples (in
/// sample order, `replicates` replicates, `+∞` allowed) and its 95 % interval from the
/// replicates' paired differences of their own quantiles (a point where they all agree);
/// `None` where a quantile falls on a `+∞`.
pub fn paired_quantile_difference(a: &[f64], b: &[f64], p: f64, replicates: u32) -> Option<(f64, f64, f64)> {
    let sorted = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        v
    };
    let reps = replicates.max(1) as usize;
    let own = |v: &[f64], r: usize| sorted(&v.iter().skip(r).step_by(reps).copied().collect::<Vec<_>>());
    let d = quantile(&sorted(a), p)? - quantile(&sorted(b), p)?;
    let diffs: Option<Vec<f64>> =
        (0..reps).map(|r| Some(quantile(&own(a, r), p)? - quantile(&own(b, r), p)?)).collect();
    // Replicates that agree exactly leave no spread: the difference is the same on every
    // replicate's paper.
    let (lo, hi) = replicate_interval(&diffs?, d).unwrap_or((d, d));
    Some((d, lo, hi))
}

/// `P(B ≤ k)` for `k = 0..n`, `B ~ Bin(n, p)`: the probabilities by their ratio in log space
/// (`ln P(k+1) = ln P(k) + ln((n − k)/(k + 1)) + ln(p/(1 − p))`), one pass for every rank.
fn binomial_cdf(n: usize, p: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(n + 1);
    if p <= 0.0 || p >= 1.0 {
        out.resize(n + 1, if p <= 0.0 { 1.0 } else { 0.0 });
        if p >= 1.0 {
            out[n] = 1.0;
        }
        return out;
    }
    let (odds, mut ln_pmf, mut sum) = ((p / (1.0 - p)).ln(), n as f64 * (1.0 - p).ln(), 0.0);
    for k in 0..=n {
        sum += ln_pmf.exp();
        out.push(sum.min(1.0));
        ln_pmf += ((n - k) as f64 / (k + 1) as f64).ln() + odds;
    }
    out
}

/// The distribution-free 95 % interval of the `p`-quantile of `sorted` (ascending, `+∞`
/// allowed): its order-statistic bounds, `None` on a side the samples do not reach.
pub fn quantile_interval(sorted: &[f64], p: f64) -> (Option<f64>, Option<f64>) {
    let n = sorted.len();
    let cdf = binomial_cdf(n, p);
    // 1-based ranks: the largest a with P(B ≤ a − 1) ≤ 2.5 %, the smallest b with
    // P(B ≤ b − 1) ≥ 97.5 %.
    let lower = (1..=n).rev().find(|&a| cdf[a - 1] <= 0.025);
    let upper = (1..=n).find(|&k| cdf[k - 1] >= 0.975);
    let at = |rank: Option<usize>| rank.map(|r| sorted[r - 1]).filter(|x| x.is_finite());
    (at(lower), at(upper))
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

/// A percentile and its interval.
type Percentile = (Option<f64>, Option<f64>, Option<f64>);

fn percentile(sorted: &[f64], p: f64) -> Percentile {
    let (lo, hi) = quantile_interval(sorted, p);
    (quantile(sorted, p), lo, hi)
}

/// The summary of `outcomes` (in sample order, over `replicates` replicates); `in_window(t)`
/// tells whether a closing time is in the target window (`None`: no window).
pub fn summarise(
    outcomes: &[SampleOutcome],
    replicates: u32,
    in_window: Option<&dyn Fn(f64) -> bool>,
) -> RobustSummary {
    let mut times: Vec<f64> = outcomes.iter().map(|o| o.actuation_s.unwrap_or(f64::INFINITY)).collect();
    let mut travel: Vec<f64> = outcomes.iter().map(|o| o.travel_mm).collect();
    times.sort_by(f64::total_cmp);
    travel.sort_by(f64::total_cmp);
    let closes: Vec<bool> = outcomes.iter().map(|o| o.actuation_s.is_some()).collect();
    let (p_closes, p_closes_ci95_lo, p_closes_ci95_hi) = proportion(&closes, replicates);
    let inside = in_window.map(|w| {
        let hits: Vec<bool> = outcomes.iter().map(|o| o.actuation_s.is_some_and(w)).collect();
        proportion(&hits, replicates)
    });
    let [a05, a50, a95] = [0.05, 0.50, 0.95].map(|p| percentile(&times, p));
    let [z05, z50, z95] = [0.05, 0.50, 0.95].map(|p| percentile(&travel, p));
    RobustSummary {
        samples: outcomes.len() as u32,
        replicates: replicates.max(1),
        actuation_p05_s: a05.0,
        actuation_p05_s_ci95_lo: a05.1,
        actuation_p05_s_ci95_hi: a05.2,
        actuation_p50_s: a50.0,
        actuation_p50_s_ci95_lo: a50.1,
        actuation_p50_s_ci95_hi: a50.2,
        actuation_p95_s: a95.0,
        actuation_p95_s_ci95_lo: a95.1,
        actuation_p95_s_ci95_hi: a95.2,
        p_closes,
        p_closes_ci95_lo,
        p_closes_ci95_hi,
        p_in_window: inside.map(|x| x.0),
        p_in_window_ci95_lo: inside.map(|x| x.1),
        p_in_window_ci95_hi: inside.map(|x| x.2),
        tip_travel_max_p05_mm: z05.0,
        tip_travel_max_p05_mm_ci95_lo: z05.1,
        tip_travel_max_p05_mm_ci95_hi: z05.2,
        tip_travel_max_p50_mm: z50.0,
        tip_travel_max_p50_mm_ci95_lo: z50.1,
        tip_travel_max_p50_mm_ci95_hi: z50.2,
        tip_travel_max_p95_mm: z95.0,
        tip_travel_max_p95_mm_ci95_lo: z95.1,
        tip_travel_max_p95_mm_ci95_hi: z95.2,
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
        let s = summarise(&[o(Some(1.0)), o(None), o(Some(3.0)), o(Some(2.0))], 1, Some(&|t: f64| t < 2.5));
        assert_eq!((s.p_closes, s.p_in_window), (0.75, Some(0.5)));
        assert_eq!(s.actuation_p95_s, None);
        assert_eq!(s.tip_travel_max_p95_mm, Some(1.0));
    }

    #[test]
    fn wilson_interval_matches_the_published_value() {
        // 8 of 10: the textbook 0.4902 to 0.9433 (the closed form evaluated in Python).
        let (lo, hi) = wilson(8, 10);
        assert!((lo - 0.490_162_471_5).abs() < 1e-9 && (hi - 0.943_317_848_5).abs() < 1e-9, "{lo} {hi}");
        // All of 64: the interval still reaches below 1 (to 1 − 0.0566).
        let (lo, hi) = wilson(64, 64);
        assert!((lo - 0.943_375_940_2).abs() < 1e-9 && hi == 1.0, "{lo}");
    }

    #[test]
    fn order_statistic_ranks_match_the_binomial() {
        // Ranks from scipy.stats.binom for n = 64: the median's interval is [x(24), x(41)];
        // the 5th percentile has no lower bound (0.95^64 = 0.0375 > 2.5 %) and the upper x(8);
        // the 95th the lower x(57) and no upper.
        let x: Vec<f64> = (1..=64).map(f64::from).collect();
        assert_eq!(quantile_interval(&x, 0.5), (Some(24.0), Some(41.0)));
        assert_eq!(quantile_interval(&x, 0.05), (None, Some(8.0)));
        assert_eq!(quantile_interval(&x, 0.95), (Some(57.0), None));
        // A bound on a sample that never closes is none.
        let mut y = x.clone();
        y[40] = f64::INFINITY;
        assert_eq!(quantile_interval(&y, 0.5), (Some(24.0), None));
    }

    #[test]
    fn binomial_cdf_matches_statrs() {
        use statrs::distribution::{Binomial, DiscreteCDF};
        for (n, p) in [(64usize, 0.05), (256, 0.5), (1000, 0.95), (7, 0.3)] {
            let table = binomial_cdf(n, p);
            let b = Binomial::new(p, n as u64).unwrap();
            for (k, value) in table.iter().enumerate() {
                assert!((value - b.cdf(k as u64)).abs() < 1e-12, "n {n} p {p} k {k}");
            }
        }
    }

    #[test]
    fn replicate_interval_is_students_t() {
        // Fractions 0.5 and 0.75 alternating over 8 replicates: s = 0.1336306, t(0.975, 7) =
        // 2.3646243 (scipy.stats.t.ppf), half-width t s / sqrt 8.
        let f = [0.5, 0.75, 0.5, 0.75, 0.5, 0.75, 0.5, 0.75];
        let (lo, hi) = replicate_interval(&f, 0.625).unwrap();
        let half = 2.364_624_251_592_784 * (0.017_857_142_857_142_856f64 / 8.0).sqrt();
        assert!((hi - 0.625 - half).abs() < 1e-12 && (0.625 - lo - half).abs() < 1e-12, "{lo} {hi}");
        assert_eq!(replicate_interval(&[1.0; 8], 1.0), None);
    }
}
