//! The sample stream of a robust design. Sample `i` is sample `j = i / R` of replicate
//! `r = i mod R` (`R` = [`replicates`]): point `j` of an Owen-scrambled Sobol sequence of
//! `sobol_burley`, each replicate scrambled by its own seed, so the `R` replicates are
//! independent randomised-QMC estimates and their spread gives each statistic an interval
//! ([`super::stats`]).
//!
//! - Common random numbers ([`Streams::Common`], the default): the uniforms of spread key `k`
//!   come from dimension 0 of the stream seeded by `(master seed, k, r)`: they depend on the
//!   key and the sample only, never on the design, so sample `i` of every design sees the same
//!   paper, and differences between designs are the designs'. (Each key's own scramble also
//!   shuffles the point order, which pads the keys against each other: every key is stratified
//!   on its own, and their pairing is random.)
//! - Independent streams: the uniforms come from dimension `d` (the spread's place in key
//!   order) of the stream seeded by `(master seed, case key, r)`, the case key being the case
//!   id in a sweep, the design hash for `bmac run`.
//!
//! Either way a sample depends only on its seeds and `i`, never on threads, shards or the
//! order of cases, and the first `2^m` points of a replicate stratify every dimension.
//!
//! Points are mapped through the inverse CDF of the spread's distribution truncated at the
//! key's physical range ([`Rule`]); a Sobol coordinate `k 2^-23` is taken at the middle of its
//! cell, `(k + ½) 2^-23`, so that it lies in the open interval (0, 1).

use statrs::distribution::{ContinuousCDF, Normal};

use crate::design::robustness::{Distribution, Robustness, Streams};
use crate::design::rules::Rule;
pub use crate::numerics::qmc::{stream_seed, unit};

/// Independent replicates of a design's samples, where it has at least twice as many samples.
pub const REPLICATES: u32 = 8;

/// The replicates of `samples` samples: [`REPLICATES`], or 1 below `2 × REPLICATES` samples.
pub fn replicates(samples: u32) -> u32 {
    if samples >= 2 * REPLICATES {
        REPLICATES
    } else {
        1
    }
}

/// The scramble seeds and dimensions of a design's samples, per replicate and spread.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleStream {
    replicates: u32,
    /// `seeds[r][d]`: the seed of spread `d` in replicate `r`.
    seeds: Vec<Vec<u32>>,
    common: bool,
}

impl SampleStream {
    /// The stream of `r`'s spreads for the design keyed `case_key`.
    pub fn new(r: &Robustness, case_key: &str) -> SampleStream {
        let replicates = replicates(r.samples);
        let common = r.streams == Streams::Common;
        let seeds = (0..replicates)
            .map(|rep| {
                r.spreads
                    .iter()
                    .map(|s| match common {
                        true => stream_seed(r.seed, &format!("key/{}/{rep}", s.key)),
                        false => stream_seed(r.seed, &format!("{case_key}/{rep}")),
                    })
                    .collect()
            })
            .collect();
        SampleStream { replicates, seeds, common }
    }

    /// The replicates.
    pub fn replicates(&self) -> u32 {
        self.replicates
    }

    /// Coordinate of spread `d` for sample `i`, in (0, 1).
    pub fn unit(&self, i: u32, d: usize) -> f64 {
        let (rep, j) = (i % self.replicates, i / self.replicates);
        let dimension = if self.common { 0 } else { d as u32 };
        unit(self.seeds[rep as usize][d], j, dimension)
    }
}

fn standard() -> Normal {
    Normal::standard()
}

/// The value of a property with nominal value `x0` (in its unit), relative spread `cv` and
/// range `rule`, at the unit coordinate `u ∈ (0, 1)`: the `u`-quantile of the distribution
/// truncated at the rule's bounds. `cv = 0` gives `x0` exactly.
pub fn perturb(distribution: Distribution, x0: f64, cv: f64, rule: &Rule, u: f64) -> f64 {
    if cv == 0.0 || x0 == 0.0 {
        return x0;
    }
    // The value as a function of a standard normal z, and the z of each bound.
    let sigma = (1.0 + cv * cv).ln().sqrt();
    let s = cv * x0.abs();
    let lognormal = distribution == Distribution::Lognormal;
    let value = |z: f64| if lognormal { x0 * (sigma * z).exp() } else { x0 + s * z };
    let z_of = |x: f64| match (lognormal, x <= 0.0) {
        (true, true) => f64::NEG_INFINITY,
        (true, false) => (x / x0).ln() / sigma,
        (false, _) => (x - x0) / s,
    };
    let n = standard();
    let (lo, hi) = (n.cdf(z_of(rule.min)), n.cdf(z_of(rule.max)));
    let p = (lo + u * (hi - lo)).clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON / 2.0);
    let x = value(n.inverse_cdf(p));
    // An open bound reached by rounding: step inside.
    if rule.accepts(x) {
        x
    } else {
        x.clamp(rule.min, rule.max.min(f64::MAX))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::rules;

    #[test]
    fn quantiles_of_both_distributions() {
        let r = rules::WASHBURN;
        let cv = 0.1;
        let sigma = (1.0f64 + cv * cv).ln().sqrt();
        let z95 = 1.6448536269514722;
        let x = perturb(Distribution::Lognormal, 8.0, cv, &r, 0.95);
        assert!((x - 8.0 * (sigma * z95).exp()).abs() < 1e-9, "{x}");
        assert_eq!(perturb(Distribution::Lognormal, 8.0, cv, &r, 0.5), 8.0);
        let y = perturb(Distribution::Normal, 8.0, cv, &r, 0.05);
        assert!((y - 8.0 * (1.0 - cv * z95)).abs() < 1e-9, "{y}");
        assert_eq!(perturb(Distribution::Normal, 8.0, 0.0, &r, 0.999), 8.0);
        // Truncated at a positive quantity's zero: a 200 % normal spread stays positive.
        for k in 1..100 {
            let v = perturb(Distribution::Normal, 1.0, 2.0, &r, k as f64 / 100.0);
            assert!(r.accepts(v), "{v}");
        }
    }
}
