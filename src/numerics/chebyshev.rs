//! Polynomial interpolation at the Chebyshev–Lobatto points `xⱼ = cos(jπ/n)` of an interval,
//! evaluated by the second (true) barycentric formula with weights `(−1)ʲ`, halved at the ends
//! (Berrut & Trefethen, SIAM Review 46, 2004). For a function analytic near the interval the
//! error falls geometrically with `n`; the formula is stable for every `n`.

/// The interpolant of samples at the Chebyshev–Lobatto points of `[a, b]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Chebyshev {
    a: f64,
    b: f64,
    /// The points, increasing from `a` to `b`.
    points: Vec<f64>,
    values: Vec<f64>,
}

/// The `n + 1` Chebyshev–Lobatto points of `[a, b]`, increasing.
pub fn lobatto_points(a: f64, b: f64, n: usize) -> Vec<f64> {
    let n = n.max(1);
    (0..=n)
        .map(|j| {
            let c = -(std::f64::consts::PI * j as f64 / n as f64).cos();
            0.5 * (a + b) + 0.5 * (b - a) * c
        })
        .collect()
}

impl Chebyshev {
    /// The interpolant of degree `n` of `f` on `[a, b]`; the first error of `f` is returned.
    pub fn try_from_fn<E>(a: f64, b: f64, n: usize, mut f: impl FnMut(f64) -> Result<f64, E>) -> Result<Self, E> {
        let points = lobatto_points(a, b, n);
        let values = points.iter().map(|&x| f(x)).collect::<Result<Vec<_>, E>>()?;
        Ok(Chebyshev { a, b, points, values })
    }

    /// The interpolant of `values` at the points of [`lobatto_points`]`(a, b, values.len() − 1)`.
    pub fn from_values(a: f64, b: f64, values: Vec<f64>) -> Self {
        Chebyshev { a, b, points: lobatto_points(a, b, values.len().saturating_sub(1)), values }
    }

    /// The interval's ends.
    pub fn interval(&self) -> (f64, f64) {
        (self.a, self.b)
    }

    /// The samples at the points.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The interpolant at `x` (clamped into the interval).
    pub fn eval(&self, x: f64) -> f64 {
        let x = x.clamp(self.a, self.b);
        let n = self.points.len() - 1;
        let (mut num, mut den) = (0.0, 0.0);
        for (j, (&p, &v)) in self.points.iter().zip(&self.values).enumerate() {
            let d = x - p;
            if d == 0.0 {
                return v;
            }
            let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
            let w = if j == 0 || j == n { 0.5 * sign } else { sign } / d;
            num += w * v;
            den += w;
        }
        num / den
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_interpolant_of_an_entire_function_converges_geometrically() {
        // exp on [0, 2]: the error of degree n is about 2 (1/2)^n / (n+1)! e^2 (Bernstein).
        let error = |n| {
            let c = Chebyshev::try_from_fn(0.0, 2.0, n, |x| Ok::<_, ()>(f64::exp(x))).unwrap();
            (0..=200).map(|i| 0.01 * i as f64).map(|x| (c.eval(x) - x.exp()).abs()).fold(0.0, f64::max)
        };
        assert!(error(4) > 1e-4 && error(4) < 1e-2, "{}", error(4));
        assert!(error(12) < 1e-12, "{}", error(12));
    }

    #[test]
    fn it_reproduces_its_samples_and_a_cubic_exactly() {
        let f = |x: f64| 1.0 - 2.0 * x + 0.5 * x.powi(3);
        let c = Chebyshev::try_from_fn(-1.0, 3.0, 3, |x| Ok::<_, ()>(f(x))).unwrap();
        for x in [-1.0, -0.3, 0.0, 1.7, 3.0] {
            assert!((c.eval(x) - f(x)).abs() < 1e-13, "{x}");
        }
    }
}
