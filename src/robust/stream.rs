//! The sample stream of a robust design: sample `i` of the design with key `case_key` (the
//! case id in a sweep, the design hash for `bmac run`) under master seed `s` is the point `i`
//! of the Owen-scrambled Sobol sequence of `sobol_burley`, seeded by a hash of `(s,
//! case_key)`, one dimension per spread. A sample depends only on `(s, case_key, i)`, never on
//! threads, shards or the order of cases, and the first `2^m` points stratify every dimension
//! (one point in each interval `[j 2^-m, (j+1) 2^-m)`).
//!
//! Points are mapped through the inverse CDF of the spread's distribution truncated at the
//! key's physical range ([`Rule`]); a Sobol coordinate `k 2^-23` is taken at the middle of its
//! cell, `(k + ½) 2^-23`, so that it lies in the open interval (0, 1).

use statrs::distribution::{ContinuousCDF, Normal};

use crate::design::robustness::Distribution;
use crate::design::rules::Rule;
pub use crate::numerics::qmc::{stream_seed, unit};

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
