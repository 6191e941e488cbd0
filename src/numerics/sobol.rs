//! Sobol sensitivity indices from the Saltelli design: model outputs `f(A)`, `f(B)` and
//! `f(A_B^i)` over `N` rows, where `A_B^i` is `A` with column `i` taken from `B`
//! (`N (k + 2)` runs for `k` parameters).
//!
//! - first order (Saltelli et al. 2010, eq. (b) of Table 2):
//!   `S_i = (1/N) Σ_j f(B)_j (f(A_B^i)_j − f(A)_j) / V`;
//! - total (Jansen 1999): `S_Ti = (1/2N) Σ_j (f(A)_j − f(A_B^i)_j)² / V`;
//!
//! with `V` the variance of the `2N` outputs `f(A) ∪ f(B)`. The first-order sum takes
//! `f(B) − f̄` (`f̄` the mean of those outputs) in place of `f(B)`: the expectation is the same
//! (`f(A_B^i) − f(A)` has mean zero), but the estimator's variance no longer grows with `f̄²`,
//! which for an actuation time of 1.8 ± 0.2 s is what would otherwise dominate its error. An
//! output that does not vary (`V = 0`) has no indices (NaN).
//!
//! These are the estimators Saltelli et al. (2010) recommend (their Table 2: (b) for the
//! first order, (f), Jansen's, for the total), and those of SALib's `sobol.analyze`. The
//! intervals come from independent replicates of the design
//! (`sweep::sensitivity::estimate`), not from here: the rows of a scrambled Sobol
//! design are not independent, so resampling them (a bootstrap) measures the error of a
//! Monte Carlo design, many times the design's own.

/// The outputs of one Saltelli design: `a[j]`, `b[j]`, and `ab[i][j]` for parameter `i`.
#[derive(Debug, Clone, Copy)]
pub struct SaltelliOutputs<'a> {
    pub a: &'a [f64],
    pub b: &'a [f64],
    pub ab: &'a [Vec<f64>],
}

/// First-order and total indices of each parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Indices {
    pub s1: Vec<f64>,
    pub st: Vec<f64>,
}

/// One parameter's indices with their 95 % intervals `[lo, hi]` (NaN where there is none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IndexEstimate {
    pub s1: f64,
    pub s1_ci95: [f64; 2],
    pub st: f64,
    pub st_ci95: [f64; 2],
}

/// The indices over the rows `rows` of `f` (all of them, or one replicate's).
pub fn indices(f: SaltelliOutputs, rows: &[usize]) -> Indices {
    let n = rows.len() as f64;
    let mean = rows.iter().map(|&j| f.a[j] + f.b[j]).sum::<f64>() / (2.0 * n);
    let var = rows.iter().map(|&j| (f.a[j] - mean).powi(2) + (f.b[j] - mean).powi(2)).sum::<f64>() / (2.0 * n);
    let (mut s1, mut st) = (Vec::with_capacity(f.ab.len()), Vec::with_capacity(f.ab.len()));
    for ab in f.ab {
        if var == 0.0 {
            s1.push(f64::NAN);
            st.push(f64::NAN);
            continue;
        }
        let first: f64 = rows.iter().map(|&j| (f.b[j] - mean) * (ab[j] - f.a[j])).sum();
        let total: f64 = rows.iter().map(|&j| (f.a[j] - ab[j]).powi(2)).sum();
        s1.push(first / n / var);
        st.push(total / (2.0 * n) / var);
    }
    Indices { s1, st }
}

/// The type-7 `p`-quantile of ascending `sorted` (non-empty, finite).
pub fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    let (a, b) = (sorted[lo], sorted[hi]);
    if a == b {
        a
    } else {
        a + (h - lo as f64) * (b - a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `f(A)`, `f(B)`, `f(A_B^i)` of `model` on `n` rows of a scrambled Sobol design over
    /// `[lo, hi]^k`.
    fn design(
        k: usize,
        n: usize,
        lo: f64,
        hi: f64,
        model: impl Fn(&[f64]) -> f64,
    ) -> (Vec<f64>, Vec<f64>, Vec<Vec<f64>>) {
        let x = |j: usize, d: usize| lo + (hi - lo) * f64::from(sobol_burley::sample(j as u32, d as u32, 7));
        let rows: Vec<(Vec<f64>, Vec<f64>)> =
            (0..n).map(|j| ((0..k).map(|d| x(j, d)).collect(), (0..k).map(|d| x(j, k + d)).collect())).collect();
        let a = rows.iter().map(|(ra, _)| model(ra)).collect();
        let b = rows.iter().map(|(_, rb)| model(rb)).collect();
        let ab = (0..k)
            .map(|i| {
                rows.iter()
                    .map(|(ra, rb)| {
                        let mut m = ra.clone();
                        m[i] = rb[i];
                        model(&m)
                    })
                    .collect()
            })
            .collect();
        (a, b, ab)
    }

    /// `got` against `exact` within `tol`.
    fn assert_near(name: &str, got: &[f64], exact: &[f64], tol: f64) {
        for (i, (g, e)) in got.iter().zip(exact).enumerate() {
            assert!((g - e).abs() < tol, "{name}[{i}]: {g} against {e} (tolerance {tol})");
        }
    }

    #[test]
    fn ishigami_indices_match_the_closed_form() {
        // Ishigami & Homma (1990), a = 7, b = 0.1, x ~ U(-π, π)³; exact indices from
        // V = a²/8 + b π⁴/5 + b² π⁸/18 + 1/2 (Saltelli et al. 2008, §3.6).
        let (a7, b) = (7.0, 0.1);
        let pi = std::f64::consts::PI;
        let model = |x: &[f64]| x[0].sin() + a7 * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin();
        let v1 = 0.5 * (1.0 + b * pi.powi(4) / 5.0).powi(2);
        let v2 = a7 * a7 / 8.0;
        let v13 = b * b * pi.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
        let v = v1 + v2 + v13;
        let s1 = [v1 / v, v2 / v, 0.0];
        let st = [(v1 + v13) / v, v2 / v, v13 / v];
        assert!((s1[0] - 0.3139).abs() < 1e-4 && (s1[1] - 0.4424).abs() < 1e-4 && (st[2] - 0.2437).abs() < 1e-4);
        let (fa, fb, fab) = design(3, 8192, -pi, pi, model);
        let all: Vec<usize> = (0..8192).collect();
        let got = indices(SaltelliOutputs { a: &fa, b: &fb, ab: &fab }, &all);
        // One scrambled sequence of N = 8192 rows: largest errors measured 1.65e-3 (S1) and
        // 1.4e-4 (ST).
        assert_near("ishigami S1", &got.s1, &s1, 4e-3);
        assert_near("ishigami ST", &got.st, &st, 5e-4);
    }

    #[test]
    fn additive_linear_indices_are_the_variance_shares() {
        // f = Σ c_i x_i, x_i ~ U(0, 1): S1_i = ST_i = c_i² / Σ c_j².
        let c = [1.0, 2.0, 3.0, 0.5];
        let total: f64 = c.iter().map(|x| x * x).sum();
        let exact: Vec<f64> = c.iter().map(|x| x * x / total).collect();
        let (fa, fb, fab) = design(4, 4096, 0.0, 1.0, |x| x.iter().zip(c).map(|(x, c)| c * x).sum());
        let all: Vec<usize> = (0..4096).collect();
        let got = indices(SaltelliOutputs { a: &fa, b: &fb, ab: &fab }, &all);
        // N = 4096: largest errors measured 9.6e-5 (S1) and 7.1e-5 (ST).
        assert_near("linear S1", &got.s1, &exact, 3e-4);
        assert_near("linear ST", &got.st, &exact, 3e-4);
        let constant = vec![1.0; 8];
        let nan =
            indices(SaltelliOutputs { a: &constant, b: &constant, ab: std::slice::from_ref(&constant) }, &[0, 1, 2]);
        assert!(nan.s1[0].is_nan() && nan.st[0].is_nan());
    }
}
