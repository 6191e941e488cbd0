//! From the parameters to the case list: a pure function of the sweep file, with random
//! access to every case, so that a shard or a resumed run generates only its own cases with
//! flat memory.
//!
//! - **grid**: the full factorial of the parameters' axes in file order, the last key varying
//!   fastest. Case `k` is `k` written in the mixed radix of the axis counts. `linspace =
//!   [a, b, n]` is `a + (b − a)·j/(n − 1)`, `logspace = [a, b, n]` is `a·(b/a)^(j/(n − 1))`
//!   (`j = 0 … n − 1`; both ends exact).
//! - **lhs**: a Latin hypercube of `samples = n` points: in dimension `d`, case `k` lies in
//!   stratum `π_d(k)` of `n` equal strata of `[0, 1)`, at `u = (π_d(k) + ξ)/n` with a jitter
//!   `ξ ∈ [0, 1)`. `π_d` is a seeded pseudo-random permutation of `0 … n − 1` (a four-round
//!   Feistel network over the next even power of two with cycle walking), and `ξ` a seeded
//!   hash of `(d, k)`, so `π_d(k)` and `u` are computed for one `k` without the others. Each
//!   stratum of each dimension holds exactly one point.
//! - **sobol**: the Owen-scrambled Sobol sequence of `sobol_burley` (Burley 2020): dimension
//!   `d` of case `k` is `sobol_burley::sample(k, d, seed)`. At most 2¹⁶ samples and 256
//!   parameters (the crate's limits).
//!
//! - **saltelli** (derived by `bmac sensitivity`, never written in a file): the Saltelli
//!   design of `samples = N` rows over `k` ranges, `N (k + 2)` cases. Case `r` is run `m = r
//!   mod (k + 2)` of row `j = ⌊r / (k + 2)⌋`: `m = 0` is the row of matrix `A`, `m = 1` of `B`,
//!   `m = 2 + i` of `A_B^i` (`A` with column `i` from `B`). The rows are `R`
//!   ([`saltelli_replicates`]) independent randomised-QMC replicates, as the samples of
//!   [`crate::robust::stream`] are: row `j` is point `⌊j / R⌋` of replicate `j mod R`, a
//!   scrambled Sobol stream [`crate::numerics::qmc`] with the seed of `(seed,
//!   "sensitivity/r")`; `A` is its dimensions `0 … k − 1` and `B` its dimensions `k … 2k − 1`.
//!   At most 2¹⁶ rows and 128 parameters.
//!
//! A sampler maps its unit coordinate `u ∈ [0, 1)` to a value: `range = [lo, hi]` to `lo +
//! (hi − lo)·u`, or with `scale = "log"` to `lo·(hi/lo)^u` (log-uniform; `u = 0` gives `lo`
//! and `u = 1` gives `hi` exactly); `values` of length `m` to the choice `values[⌊u·m⌋]`.

use super::case_id::case_id;
use super::schema::{Sampler, Scale, SWEEP_SCHEMA_VERSION};
use super::spec::{Domain, Param, ParamValue, Sweep};
use crate::numerics::qmc;

/// The largest plan: a grid or `samples` beyond this is an error.
pub const MAX_CASES: u64 = 100_000_000;
/// The largest Sobol plan (`sobol_burley` supports indices below 2¹⁶).
pub const SOBOL_MAX_SAMPLES: u64 = 1 << 16;
/// The most Sobol dimensions (`sobol_burley::NUM_DIMENSIONS`).
pub const SOBOL_MAX_DIMENSIONS: usize = sobol_burley::NUM_DIMENSIONS as usize;

/// One case: its index in the plan and the value of each parameter, in parameter order.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Position in the plan, `0 … plan.len() − 1`.
    pub index: u64,
    /// `values[d]` is the value of `plan.params()[d]`.
    pub values: Vec<ParamValue>,
}

/// The deterministic case list of a sweep.
#[derive(Debug, Clone)]
pub struct Plan {
    sampler: Sampler,
    seed: u32,
    params: Vec<Param>,
    /// Grid: the count of each axis.
    counts: Vec<u64>,
    /// Lhs: the permutation key of each dimension.
    keys: Vec<u64>,
    /// Saltelli: the scramble seed of each replicate.
    replicate_seeds: Vec<u32>,
    len: u64,
}

/// Why a sweep has no plan: a sampler and domains that do not fit, or too many cases.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PlanError {
    /// A grid axis given as a `range`.
    #[error("`{0}`: a grid takes `values`, `linspace` or `logspace`, not `range`")]
    RangeInGrid(String),
    /// A grid over the case limit (`product` is its axes' lengths, `a × b`).
    #[error("the grid has {product} = {cases} cases, more than the limit of {limit}")]
    GridTooLarge { product: String, cases: u64, limit: u64 },
    /// A grid over 2^64 cases.
    #[error("the grid has {product} cases, more than 2^64 (the limit is {limit})")]
    GridOverflow { product: String, limit: u64 },
    /// A sampler without `samples`.
    #[error("the {0} sampler needs `samples`")]
    NoSamples(&'static str),
    /// `samples` outside its range.
    #[error("`samples` must lie in [1, {cap}], but is {samples}")]
    Samples { cap: u64, samples: u64 },
    /// More Sobol' dimensions than the sequence has.
    #[error("the sobol sampler takes at most {max} parameters, but the sweep has {params}")]
    SobolDimensions { max: usize, params: usize },
    /// A grid axis under a sampler.
    #[error("`{key}`: the {sampler} sampler takes `range` or `values`, not a grid axis")]
    GridAxisSampled { key: String, sampler: &'static str },
    /// A Saltelli design without `samples`.
    #[error("the saltelli design needs `samples`, its number of rows")]
    SaltelliNoSamples,
    /// A Saltelli parameter that is not a `range`.
    #[error("`{0}`: the saltelli design takes `range` parameters only")]
    SaltelliNotRange(String),
    /// A Saltelli design with no parameter, or too many.
    #[error("the saltelli design takes 1 to {max} `range` parameters, but has {params}")]
    SaltelliParams { max: usize, params: usize },
    /// A Saltelli design with too few or too many rows.
    #[error("the saltelli design takes 2 to {max} rows, but has {rows}")]
    SaltelliRows { max: u64, rows: u64 },
    /// A Saltelli design over the case limit.
    #[error("the saltelli design has {rows} × {per_row} = {runs} runs, more than the limit of {limit}")]
    SaltelliTooLarge { rows: u64, per_row: usize, runs: u64, limit: u64 },
}

impl Plan {
    /// The plan of `sweep`; `Err` names the limit a too-large plan exceeds.
    pub fn new(sweep: &Sweep) -> Result<Plan, PlanError> {
        Plan::with_limit(sweep, MAX_CASES)
    }

    /// The plan of `sweep`, with at most `limit` cases.
    pub fn with_limit(sweep: &Sweep, limit: u64) -> Result<Plan, PlanError> {
        let params = sweep.params.clone();
        let mut counts = Vec::new();
        let len = match sweep.sampler {
            Sampler::Grid => {
                for p in &params {
                    counts.push(p.domain.grid_len().ok_or_else(|| PlanError::RangeInGrid(p.key.clone()))?);
                }
                let total = counts.iter().try_fold(1u64, |acc, &n| acc.checked_mul(n));
                let product = counts.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(" × ");
                match total {
                    Some(t) if t <= limit => t,
                    Some(cases) => return Err(PlanError::GridTooLarge { product, cases, limit }),
                    None => return Err(PlanError::GridOverflow { product, limit }),
                }
            }
            Sampler::Saltelli => saltelli_len(sweep, limit)?,
            Sampler::Lhs | Sampler::Sobol => {
                let n = sweep.samples.ok_or(PlanError::NoSamples(sweep.sampler.name()))?;
                let cap = if sweep.sampler == Sampler::Sobol { limit.min(SOBOL_MAX_SAMPLES) } else { limit };
                if n == 0 || n > cap {
                    return Err(PlanError::Samples { cap, samples: n });
                }
                if sweep.sampler == Sampler::Sobol && params.len() > SOBOL_MAX_DIMENSIONS {
                    return Err(PlanError::SobolDimensions { max: SOBOL_MAX_DIMENSIONS, params: params.len() });
                }
                if let Some(p) = params.iter().find(|p| !p.domain.is_sampled()) {
                    return Err(PlanError::GridAxisSampled { key: p.key.clone(), sampler: sweep.sampler.name() });
                }
                n
            }
        };
        let keys = (0..params.len() as u64).map(|d| dimension_key(sweep.seed, d)).collect();
        let replicate_seeds = match sweep.sampler {
            Sampler::Saltelli => (0..saltelli_replicates(len / (params.len() as u64 + 2)))
                .map(|r| qmc::stream_seed(u64::from(sweep.seed), &format!("sensitivity/{r}")))
                .collect(),
            _ => Vec::new(),
        };
        Ok(Plan { sampler: sweep.sampler, seed: sweep.seed, params, counts, keys, replicate_seeds, len })
    }

    /// The number of cases.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Whether the plan has no case (never, for a plan from [`Plan::new`]).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The sampler.
    pub fn sampler(&self) -> Sampler {
        self.sampler
    }

    /// The parameters, in file order.
    pub fn params(&self) -> &[Param] {
        &self.params
    }

    /// The varied keys, in file order (the plan's CSV columns).
    pub fn keys(&self) -> impl Iterator<Item = &str> {
        self.params.iter().map(|p| p.key.as_str())
    }

    /// Case `k`, computed on its own. Panics if `k ≥ len()`.
    pub fn case(&self, k: u64) -> Case {
        let mut values = Vec::with_capacity(self.params.len());
        self.fill(k, &mut values);
        Case { index: k, values }
    }

    /// Case `k`'s values written into `values` (cleared first), reusing its allocation.
    /// Panics if `k ≥ len()`.
    pub fn fill(&self, k: u64, values: &mut Vec<ParamValue>) {
        assert!(k < self.len, "case {k} of a plan of {} cases", self.len);
        values.clear();
        match self.sampler {
            Sampler::Grid => {
                let start = values.len();
                let mut rest = k;
                for (p, &n) in self.params.iter().zip(&self.counts).rev() {
                    values.push(p.domain.grid_value(rest % n));
                    rest /= n;
                }
                values[start..].reverse();
            }
            Sampler::Lhs | Sampler::Sobol | Sampler::Saltelli => {
                for (d, p) in self.params.iter().enumerate() {
                    values.push(p.domain.from_unit(self.unit_unchecked(k, d)));
                }
            }
        }
    }

    /// For a grid, the index of case `k`'s value on each axis (in parameter order) written into
    /// `digits`; `false` (and `digits` empty) for the other samplers. Panics if `k ≥ len()`.
    pub fn grid_digits(&self, k: u64, digits: &mut Vec<u64>) -> bool {
        assert!(k < self.len, "case {k} of a plan of {} cases", self.len);
        digits.clear();
        if self.sampler != Sampler::Grid {
            return false;
        }
        let mut rest = k;
        for &n in self.counts.iter().rev() {
            digits.push(rest % n);
            rest /= n;
        }
        digits.reverse();
        true
    }

    /// Every case in order.
    pub fn cases(&self) -> impl Iterator<Item = Case> + '_ {
        (0..self.len).map(|k| self.case(k))
    }

    /// The case indices of shard `i` of `n` (0-based): every `n`-th case from `i`. Panics
    /// unless `i < n`.
    pub fn shard(&self, i: u64, n: u64) -> impl Iterator<Item = u64> {
        assert!(i < n, "shard {i} of {n}");
        (i..self.len).step_by(usize::try_from(n).unwrap_or(usize::MAX))
    }

    /// How many cases shard `i` of `n` holds: those of [`Plan::shard`].
    pub fn shard_len(&self, i: u64, n: u64) -> u64 {
        if i < self.len {
            (self.len - i).div_ceil(n)
        } else {
            0
        }
    }

    /// The unit coordinate `u ∈ [0, 1)` of case `k` in dimension `d` for the lhs and sobol
    /// samplers; `None` for a grid. Panics if `k ≥ len()` or `d` is not a parameter.
    pub fn unit(&self, k: u64, d: usize) -> Option<f64> {
        assert!(k < self.len && d < self.params.len());
        match self.sampler {
            Sampler::Grid => None,
            _ => Some(self.unit_unchecked(k, d)),
        }
    }

    fn unit_unchecked(&self, k: u64, d: usize) -> f64 {
        match self.sampler {
            Sampler::Sobol => f64::from(sobol_burley::sample(k as u32, d as u32, self.seed)),
            Sampler::Saltelli => {
                let (j, m) = self.saltelli_run(k);
                let from_b = m == 1 || m == 2 + d;
                let dimension = if from_b { self.params.len() + d } else { d };
                let r = self.replicate_seeds.len() as u64;
                qmc::unit(self.replicate_seeds[(j % r) as usize], (j / r) as u32, dimension as u32)
            }
            _ => lhs_unit(self.keys[d], k, self.len),
        }
    }

    /// For a Saltelli plan, case `k`'s row `j` and run `m` (`0`: `A`, `1`: `B`, `2 + i`:
    /// `A_B^i`); `(k, 0)` for the other samplers.
    pub fn saltelli_run(&self, k: u64) -> (u64, usize) {
        match self.sampler {
            Sampler::Saltelli => {
                let runs = self.params.len() as u64 + 2;
                (k / runs, (k % runs) as usize)
            }
            _ => (k, 0),
        }
    }

    /// For a Saltelli plan, its independent replicates `R` (row `j` is in replicate
    /// `j mod R`); 1 for the other samplers.
    pub fn replicates(&self) -> u32 {
        self.replicate_seeds.len().max(1) as u32
    }

    /// The parameters of `case` with their keys, in parameter order.
    pub fn named<'a>(&'a self, case: &'a Case) -> Vec<(&'a str, &'a ParamValue)> {
        self.keys().zip(&case.values).collect()
    }

    /// The stable id of `case` (see [`case_id`]).
    pub fn case_id(&self, case: &Case, base_hash: &str) -> String {
        case_id(SWEEP_SCHEMA_VERSION, base_hash, &self.named(case))
    }
}

impl Domain {
    /// The number of values of a grid axis; `None` for a `range`.
    pub fn grid_len(&self) -> Option<u64> {
        match self {
            Domain::Values(v) => Some(v.len() as u64),
            Domain::Linspace { count, .. } | Domain::Logspace { count, .. } => Some(*count),
            Domain::Range { .. } => None,
        }
    }

    /// Whether the lhs and sobol samplers can draw from the domain (`values`, `range`).
    pub fn is_sampled(&self) -> bool {
        matches!(self, Domain::Values(_) | Domain::Range { .. })
    }

    /// Value `j` of a grid axis. Panics for a `range` or `j` past the end.
    pub fn grid_value(&self, j: u64) -> ParamValue {
        match self {
            Domain::Values(v) => v[j as usize].clone(),
            &Domain::Linspace { start, stop, count } => {
                ParamValue::Number(grid_point(j, count, (start, stop), |j, n| start + (stop - start) * j / n))
            }
            &Domain::Logspace { start, stop, count } => {
                ParamValue::Number(grid_point(j, count, (start, stop), |j, n| start * (stop / start).powf(j / n)))
            }
            Domain::Range { .. } => panic!("a range is not a grid axis"),
        }
    }

    /// The value at unit coordinate `u ∈ [0, 1]` (see the module docs). A grid axis maps
    /// like `values` over its grid values.
    pub fn from_unit(&self, u: f64) -> ParamValue {
        let u = if u.is_nan() { 0.0 } else { u.clamp(0.0, 1.0) };
        match self {
            &Domain::Range { lo, hi, scale } => ParamValue::Number(map_range(lo, hi, scale, u)),
            _ => {
                let n = self.grid_len().expect("a grid axis");
                let j = ((u * n as f64).floor() as u64).min(n - 1);
                self.grid_value(j)
            }
        }
    }
}

/// The independent replicates of a Saltelli design of `rows` rows: those of a robust design
/// of as many samples ([`crate::robust::stream::replicates`]: 8, or 1 below 16 rows).
pub fn saltelli_replicates(rows: u64) -> u32 {
    crate::robust::stream::replicates(u32::try_from(rows).unwrap_or(u32::MAX))
}

/// The number of cases of a Saltelli plan: `samples (k + 2)` for `k` ranges.
fn saltelli_len(sweep: &Sweep, limit: u64) -> Result<u64, PlanError> {
    let k = sweep.params.len();
    let n = sweep.samples.ok_or(PlanError::SaltelliNoSamples)?;
    if let Some(p) = sweep.params.iter().find(|p| !matches!(p.domain, Domain::Range { .. })) {
        return Err(PlanError::SaltelliNotRange(p.key.clone()));
    }
    if k == 0 || 2 * k > SOBOL_MAX_DIMENSIONS {
        return Err(PlanError::SaltelliParams { max: SOBOL_MAX_DIMENSIONS / 2, params: k });
    }
    if !(2..=SOBOL_MAX_SAMPLES).contains(&n) {
        return Err(PlanError::SaltelliRows { max: SOBOL_MAX_SAMPLES, rows: n });
    }
    let len = n * (k as u64 + 2);
    if len > limit {
        return Err(PlanError::SaltelliTooLarge { rows: n, per_row: k + 2, runs: len, limit });
    }
    Ok(len)
}

/// `u ∈ [0, 1]` to `[lo, hi]`, uniformly or log-uniformly; the ends map exactly.
pub fn map_range(lo: f64, hi: f64, scale: Scale, u: f64) -> f64 {
    if u <= 0.0 {
        return lo;
    }
    if u >= 1.0 {
        return hi;
    }
    let x = match scale {
        Scale::Linear => lo + (hi - lo) * u,
        Scale::Log => lo * (hi / lo).powf(u),
    };
    x.clamp(lo, hi)
}

/// SplitMix64's finaliser: a bijective 64-bit mix.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The LHS key of dimension `d` for `seed`.
fn dimension_key(seed: u32, d: u64) -> u64 {
    mix(mix(u64::from(seed) ^ 0x6a09_e667_f3bc_c908).wrapping_add(d.wrapping_mul(0x9e37_79b9_7f4a_7c15)))
}

/// A keyed pseudo-random permutation of `0 … n − 1`, evaluated at `index`: a four-round
/// balanced Feistel network on `2·h` bits (`2^{2h}` the smallest even power of two `≥ n`, so
/// below `4n`), iterated until it lands below `n` (cycle walking keeps it a bijection).
pub(crate) fn permute(index: u64, n: u64, key: u64) -> u64 {
    debug_assert!(index < n);
    if n <= 1 {
        return 0;
    }
    let bits = 64 - (n - 1).leading_zeros();
    let half = bits.div_ceil(2);
    let mask = (1u64 << half) - 1;
    let mut x = index;
    loop {
        let (mut l, mut r) = (x >> half, x & mask);
        for round in 0..4u64 {
            let f = mix(r ^ key.wrapping_add(round.wrapping_mul(0xd1b5_4a32_d192_ed03))) & mask;
            (l, r) = (r, l ^ f);
        }
        x = (l << half) | r;
        if x < n {
            return x;
        }
    }
}

/// The LHS unit coordinate of case `k` of `n` in the dimension with `key`.
fn lhs_unit(key: u64, k: u64, n: u64) -> f64 {
    let stratum = permute(k, n, key);
    let jitter = (mix(key ^ mix(k.wrapping_add(0x3c6e_f372_fe94_f82b))) >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    let u = (stratum as f64 + jitter) / n as f64;
    // Keep rounding from pushing the point into the next stratum.
    let next = (stratum + 1) as f64 / n as f64;
    if u >= next {
        next.next_down()
    } else {
        u
    }
}

/// Point `j` of `count` from `start` to `stop`: the ends exactly, between them `at(j, count − 1)`.
fn grid_point(j: u64, count: u64, (start, stop): (f64, f64), at: impl Fn(f64, f64) -> f64) -> f64 {
    assert!(j < count);
    if j == 0 {
        start
    } else if j == count - 1 {
        stop
    } else {
        at(j as f64, (count - 1) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutations_are_bijections() {
        for n in [1u64, 2, 3, 5, 8, 17, 64, 100, 1000, 4097] {
            for key in [0u64, 1, 0xdead_beef] {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let p = permute(i, n, key);
                    assert!(p < n && !seen[p as usize], "n {n} key {key}");
                    seen[p as usize] = true;
                }
            }
        }
        let a: Vec<u64> = (0..100).map(|i| permute(i, 100, 1)).collect();
        let b: Vec<u64> = (0..100).map(|i| permute(i, 100, 2)).collect();
        assert_ne!(a, b, "keys give different permutations");
        assert_ne!(a, (0..100).collect::<Vec<_>>(), "not the identity");
    }

    #[test]
    fn linspace_and_logspace_values() {
        let lin = Domain::Linspace { start: 0.0, stop: 40.0, count: 41 };
        let v: Vec<f64> = (0..41).map(|j| lin.grid_value(j).as_f64().unwrap()).collect();
        assert_eq!(v, (0..41).map(f64::from).collect::<Vec<_>>());
        let log = Domain::Logspace { start: 1.0, stop: 100.0, count: 3 };
        let v: Vec<f64> = (0..3).map(|j| log.grid_value(j).as_f64().unwrap()).collect();
        assert_eq!(v[0], 1.0);
        assert!((v[1] - 10.0).abs() < 1e-13);
        assert_eq!(v[2], 100.0);
        let neg = Domain::Logspace { start: -1000.0, stop: -1.0, count: 4 };
        let v: Vec<f64> = (0..4).map(|j| neg.grid_value(j).as_f64().unwrap()).collect();
        for (a, b) in v.iter().zip([-1000.0, -100.0, -10.0, -1.0]) {
            assert!((a - b).abs() < 1e-12 * b.abs(), "{v:?}");
        }
    }
}
