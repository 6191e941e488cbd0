//! A bracketed root: the Illinois variant of regula falsi (Dowell and Jarratt 1971). It keeps a
//! bracket like bisection, converges superlinearly, and halves the retained end's weight when
//! the same end is kept twice, so it never stalls the way plain regula falsi can.

use super::{Outcome, Termination};

/// Settings of [`bracketed_root`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootSettings {
    /// Stop when the bracket is at most this wide (absolute, in `x`).
    pub x_tolerance: f64,
    /// Stop when `|f(x) − level|` is at most this (absolute, in `f`).
    pub f_tolerance: f64,
    /// Iteration limit.
    pub max_iterations: usize,
}

/// The point in `[lo, hi]` where a continuous, (locally) increasing-through-the-level `f`
/// crosses `level`, given `f(lo) < level ≤ f(hi)` as `(lo, f_lo)`, `(hi, f_hi)`.
///
/// Returns the upper end of the final bracket (the first point known to have reached the
/// level) with its value and the termination: `BracketLost` if the given ends do not bracket the level,
/// `NonFinite` if `f` returns a non-finite value, `IterationLimit` if the tolerances are not
/// met in time. Errors of `f` itself pass through.
pub fn bracketed_root<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    (mut lo, f_lo): (f64, f64),
    (mut hi, f_hi): (f64, f64),
    level: f64,
    settings: RootSettings,
) -> Result<Outcome, E> {
    let (g_lo, mut g_hi) = (f_lo - level, f_hi - level);
    let done = |x: f64, g: f64, termination, iterations, evaluations| Outcome {
        x,
        value: g + level,
        termination,
        iterations,
        evaluations,
    };
    if !(g_lo < 0.0 && g_hi >= 0.0) || lo > hi {
        return Ok(done(hi, g_hi, Termination::BracketLost, 0, 0));
    }
    // The Illinois weights of the ends (`w_lo`, `w_hi`) are halved to keep the secant moving;
    // the convergence test and the returned value use the function's own value `g_hi`, never
    // a halved weight (a halved weight under `f_tolerance` once stopped the search at an end
    // twice as far from the level as the tolerance allows: issue 19, item 5).
    let (mut w_lo, mut w_hi) = (g_lo, g_hi);
    let mut side = 0i8;
    for iteration in 0..settings.max_iterations {
        if hi - lo <= settings.x_tolerance || g_hi.abs() <= settings.f_tolerance {
            return Ok(done(hi, g_hi, Termination::Converged, iteration, iteration));
        }
        let x = (lo * w_hi - hi * w_lo) / (w_hi - w_lo);
        let x = if x.is_finite() && x > lo && x < hi { x } else { 0.5 * (lo + hi) };
        let g = f(x)? - level;
        if !g.is_finite() {
            return Ok(done(x, g, Termination::NonFinite, iteration + 1, iteration + 1));
        }
        if g >= 0.0 {
            (hi, g_hi, w_hi) = (x, g, g);
            if side == 1 {
                w_lo *= 0.5;
            }
            side = 1;
        } else {
            (lo, w_lo) = (x, g);
            if side == -1 {
                w_hi *= 0.5;
            }
            side = -1;
        }
    }
    let converged = hi - lo <= settings.x_tolerance || g_hi.abs() <= settings.f_tolerance;
    let termination = if converged { Termination::Converged } else { Termination::IterationLimit };
    Ok(done(hi, g_hi, termination, settings.max_iterations, settings.max_iterations))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(x_tolerance: f64) -> RootSettings {
        RootSettings { x_tolerance, f_tolerance: 0.0, max_iterations: 100 }
    }

    #[test]
    fn finds_the_crossing_of_a_sine_superlinearly() {
        let f = |x: f64| Ok::<_, ()>(x.sin());
        let out = bracketed_root(f, (0.0, 0.0), (1.0, 1f64.sin()), 0.5, settings(1e-14)).unwrap();
        assert_eq!(out.termination, Termination::Converged);
        assert!((out.x - std::f64::consts::FRAC_PI_6).abs() < 1e-14);
        // Bisection needs 47 halvings for 1e-14 on [0, 1]; Illinois needs far fewer.
        assert!(out.iterations < 15, "{}", out.iterations);
    }

    /// Issue 19, item 5: Illinois keeps the upper end twice and halves its weight; that
    /// halved weight, not the function, once passed the `f_tolerance` test, and the search
    /// returned an upper end whose value was off by more than the tolerance (in the measured
    /// case, the 15 mm seed strip's maximum travel against its tape thickness, by 5.7e-9
    /// against a tolerance of 3.4e-9). Here the same shape: a convex increasing function
    /// (secant steps land below the root, so the upper end is kept) with the upper end 1.5
    /// tolerances above the level; before the fix, 2 iterations returned that end unmoved.
    #[test]
    fn converges_on_the_function_value_not_on_a_halved_weight() {
        let f = |x: f64| Ok::<_, ()>(x.exp() - 1.0);
        for tolerance in [1e-3f64, 1e-6] {
            let hi = (1.5 + 1.5 * tolerance).ln();
            let settings = RootSettings { x_tolerance: 0.0, f_tolerance: tolerance, max_iterations: 200 };
            let out = bracketed_root(f, (-1.0, (-1f64).exp() - 1.0), (hi, hi.exp() - 1.0), 0.5, settings).unwrap();
            assert_eq!(out.termination, Termination::Converged);
            // The reported value is the function's at the returned point, within the tolerance.
            assert_eq!(out.value, out.x.exp() - 1.0);
            assert!((out.value - 0.5).abs() <= tolerance, "{tolerance}: {out:?}");
        }
    }

    #[test]
    fn reports_a_lost_bracket_and_an_iteration_limit() {
        let f = |x: f64| Ok::<_, ()>(x);
        let lost = bracketed_root(f, (1.0, 1.0), (2.0, 2.0), 0.5, settings(1e-12)).unwrap();
        assert_eq!(lost.termination, Termination::BracketLost);
        let short = RootSettings { x_tolerance: 0.0, f_tolerance: 0.0, max_iterations: 2 };
        let cubic = |x: f64| Ok::<_, ()>(x * x * x);
        let limited = bracketed_root(cubic, (-1.0, -1.0), (2.0, 8.0), 0.3, short).unwrap();
        assert_eq!(limited.termination, Termination::IterationLimit);
        assert_eq!(limited.iterations, 2);
    }
}
