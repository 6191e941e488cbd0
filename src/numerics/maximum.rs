//! Golden-section search for the maximum of a unimodal function on an interval (Kiefer 1953):
//! each step keeps the sub-interval that holds the larger of two interior values, shrinking
//! the bracket by the golden ratio.

use super::{Outcome, Termination};

/// The largest value of `f` on `[a, b]`, for `f` unimodal there, to an interval width of
/// `x_tolerance`. The ends themselves are candidates too, so a maximum at an end is found.
pub fn golden_maximum<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    (mut a, mut b): (f64, f64),
    x_tolerance: f64,
    max_iterations: usize,
) -> Result<Outcome, E> {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (fa, fb) = (f(a)?, f(b)?);
    let mut best = if fb > fa { (b, fb) } else { (a, fa) };
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    let mut evaluations = 4;
    let mut iterations = 0;
    while b - a > x_tolerance && iterations < max_iterations {
        if !(fc.is_finite() && fd.is_finite()) {
            let x = if fc.is_finite() { d } else { c };
            return Ok(Outcome { x, value: f64::NAN, termination: Termination::NonFinite, iterations, evaluations });
        }
        if fc > fd {
            (b, d, fd) = (d, c, fc);
            c = b - r * (b - a);
            fc = f(c)?;
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + r * (b - a);
            fd = f(d)?;
        }
        evaluations += 1;
        iterations += 1;
    }
    for candidate in [(c, fc), (d, fd)] {
        if candidate.1 > best.1 {
            best = candidate;
        }
    }
    let termination = if b - a <= x_tolerance { Termination::Converged } else { Termination::IterationLimit };
    Ok(Outcome { x: best.0, value: best.1, termination, iterations, evaluations })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maximum_of_a_parabola_and_at_an_end() {
        let f = |x: f64| Ok::<_, ()>(1.0 - (x - 0.3) * (x - 0.3));
        let out = golden_maximum(f, (0.0, 1.0), 1e-10, 200).unwrap();
        assert_eq!(out.termination, Termination::Converged);
        // The abscissa of a maximum is resolved to about √ε (the values are flat there).
        assert!((out.x - 0.3).abs() < 1e-7 && (out.value - 1.0).abs() < 1e-15, "{out:?}");
        let rising = |x: f64| Ok::<_, ()>(x);
        assert_eq!(golden_maximum(rising, (0.0, 2.0), 1e-9, 200).unwrap().value, 2.0);
        let capped = golden_maximum(f, (0.0, 1.0), 0.0, 5).unwrap();
        assert_eq!(capped.termination, Termination::IterationLimit);
    }
}
