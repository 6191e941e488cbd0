//! Gauss–Legendre quadrature on `[−1, 1]` with its cumulative (spectral) integration matrix.
//!
//! The `n` nodes are the roots of the Legendre polynomial `Pₙ`, found by Newton's method from
//! Tricomi's estimate `cos(π(i − 1/4)/(n + 1/2))`; the weights are `2/((1 − x²) Pₙ'(x)²)`. The
//! rule integrates polynomials of degree `2n − 1` exactly. The integration matrix `S` gives
//! `∫₋₁^{xᵢ} f ≈ Σⱼ Sᵢⱼ f(xⱼ)`, exact for polynomials of degree `n − 1`: `Sᵢⱼ` is the integral
//! of the `j`-th Lagrange polynomial of the nodes from −1 to `xᵢ`, itself computed with the
//! same rule mapped onto `[−1, xᵢ]`.

/// A Gauss–Legendre rule of `n` points with its integration matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussRule {
    /// Nodes in `(−1, 1)`, increasing.
    pub nodes: Vec<f64>,
    /// Weights, summing to 2.
    pub weights: Vec<f64>,
    /// `integration[i][j]`: the integral from −1 to `nodes[i]` of the `j`-th Lagrange
    /// polynomial of the nodes.
    pub integration: Vec<Vec<f64>>,
}

/// `Pₙ(x)` and `Pₙ'(x)` by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let k = k as f64;
        let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    let n = n as f64;
    (p1, n * (x * p1 - p0) / (x * x - 1.0))
}

/// Nodes and weights of the `n`-point rule.
fn nodes_and_weights(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        for _ in 0..100 {
            let (p, dp) = legendre(n, x);
            let dx = p / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let (_, dp) = legendre(n, x);
        nodes[n - 1 - i] = x;
        weights[n - 1 - i] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
    (nodes, weights)
}

impl GaussRule {
    /// The rule of `n ≥ 1` points.
    pub fn new(n: usize) -> GaussRule {
        let n = n.max(1);
        let (nodes, weights) = nodes_and_weights(n);
        let lagrange = |j: usize, x: f64| {
            (0..n).filter(|&k| k != j).map(|k| (x - nodes[k]) / (nodes[j] - nodes[k])).product::<f64>()
        };
        let integration = nodes
            .iter()
            .map(|&xi| {
                let half = 0.5 * (xi + 1.0);
                (0..n)
                    .map(|j| {
                        nodes.iter().zip(&weights).map(|(&y, &w)| w * half * lagrange(j, -1.0 + half * (y + 1.0))).sum()
                    })
                    .collect()
            })
            .collect();
        GaussRule { nodes, weights, integration }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the rule has no points (never: a rule has at least one).
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_polynomials_of_degree_two_n_minus_one_exactly() {
        let rule = GaussRule::new(6);
        for degree in 0..12 {
            let exact = if degree % 2 == 1 { 0.0 } else { 2.0 / (degree as f64 + 1.0) };
            let sum: f64 = rule.nodes.iter().zip(&rule.weights).map(|(x, w)| w * x.powi(degree)).sum();
            assert!((sum - exact).abs() < 1e-14, "degree {degree}: {sum} vs {exact}");
        }
    }

    #[test]
    fn cumulative_integrals_are_exact_for_degree_n_minus_one() {
        let rule = GaussRule::new(8);
        for degree in 0..8 {
            for (i, &x) in rule.nodes.iter().enumerate() {
                let f = |y: f64| y.powi(degree);
                let approx: f64 = rule.integration[i].iter().zip(&rule.nodes).map(|(s, &y)| s * f(y)).sum();
                let exact = (x.powi(degree + 1) - (-1f64).powi(degree + 1)) / (degree as f64 + 1.0);
                assert!((approx - exact).abs() < 1e-13, "degree {degree} node {i}: {approx} vs {exact}");
            }
        }
    }
}
