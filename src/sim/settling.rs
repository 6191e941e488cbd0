//! Where the reduced dynamic strip needs its dynamics, and where the quasi-static strip with its
//! lag is exact to the budget (docs/model.md, "The reduced dynamic strip", "Where it steps").
//!
//! The strip's start transient (the first mode rung by the load's abrupt `√t` start) has the
//! relative size of [`super::choice::transient_error`] and decays monotonically; past the
//! *settling time* it is below a fraction of the budget and the strip follows the quasi-static
//! strip `lag = c/ω₁²` late. Before it, an event can come from the transient only where the
//! quasi-static travel plus an envelope of the transient reaches the event's level: the
//! envelope is the transient's relative size, doubled, times the quasi-static travel. Where it
//! does not, no step is taken. The stop of the forcing (the front reaching the end of the
//! strip) rings the strip by the free response of its first mode from the lagged state: below
//! half the budget that response is added in closed form; above it the stop is stepped.

use super::choice::transient_error;

/// The time after the wetting's start from which the start transient of a strip of first
/// period `period` and damping ratio `zeta` stays below `limit` (relative), s.
pub fn settling_time(period: f64, zeta: f64, limit: f64) -> f64 {
    // `2 √u e^{−ζ/u} = limit` with `u = r/2π = period/(2π t)`: for `y = ζ/u`,
    // `y + ½ ln y = ½ ln ζ − ln(limit/2)`, solved by Newton in `z = ln y` (the left side is
    // convex and increasing in `z`, so the iterates converge from the right after one step).
    // The answer is kept within `[10⁻⁶, 10⁹]` periods, as the bracket of the search was.
    let tau = 2.0 * std::f64::consts::PI;
    if limit.is_nan() || limit <= 0.0 || zeta < 0.0 {
        return f64::INFINITY;
    }
    let t = if zeta == 0.0 {
        period / (tau * (0.5 * limit).powi(2))
    } else {
        let c = 0.5 * zeta.ln() - (0.5 * limit).ln();
        let mut z = c.max(1.0).ln();
        for _ in 0..100 {
            let y = z.exp();
            let step = (y + 0.5 * z - c) / (y + 0.5);
            z -= step;
            if step.abs() <= 4.0 * f64::EPSILON * z.abs().max(1.0) {
                break;
            }
        }
        period * z.exp() / (tau * zeta)
    };
    if t > 1e9 * period {
        return f64::INFINITY;
    }
    t.max(1e-6 * period)
}

/// Samples of an envelope check over a time interval (logarithmic in the time from the
/// wetting's start).
pub const ENVELOPE_SAMPLES: usize = 48;

/// Whether the quasi-static travel `qs(t)` plus the start transient's envelope stays below
/// `level` over `(from, to]`, the transient counted from `start` (first period `period`,
/// damping ratio `zeta`).
pub fn envelope_below(
    qs: &mut dyn FnMut(f64) -> Option<f64>,
    (start, from, to): (f64, f64, f64),
    (period, zeta): (f64, f64),
    level: f64,
) -> bool {
    if to <= from {
        return true;
    }
    let (a, b) = ((from - start).max(1e-9 * period), to - start);
    (0..=ENVELOPE_SAMPLES).all(|i| {
        let tau = a * (b / a).powf(i as f64 / ENVELOPE_SAMPLES as f64);
        let Some(z) = qs(start + tau) else { return false };
        z + 2.0 * transient_error(period, tau, zeta) * z.abs() < level
    })
}

/// `βₙL` of the first cantilever modes.
const BETA_L: [f64; 5] = [
    1.875_104_068_711_961,
    4.694_091_132_974_175,
    7.854_757_438_237_613,
    10.995_540_734_875_467,
    14.137_168_391_046_47,
];

/// The free ringing after the forcing stops, of a strip that was turning about its clamp as a
/// rigid body (the quasi-static strip fed at its tip when the front reaches the clamp) with
/// its tip rising at `rate` (m/s), first frequency `omega`, damping per mass `c`. Each
/// cantilever mode `n` (frequency `ω₁ (βₙ/β₁)²`) carries the share `pₙ = 4 (−1)ⁿ⁺¹/(βₙL)²`
/// of the tip's rate (the modal expansion of the rigid turn, `Σ pₙ = 1`) and rings from its
/// lagged state `y = −(c/ωₙ²) pₙ rate`, `ẏ = pₙ rate` as `e^{−ct/2}(A cos ω_d t + B sin
/// ω_d t)`. Returns the first peak of the sum above the final travel (m, not negative) and
/// its time after the stop, s.
///
/// The ringing is `(rate/ω) Y(ωt; c/ω)`: the peak scales with `rate/ω` and its time with
/// `1/ω`, so the shape is found once for each ratio `c/ω` (the last one is kept per thread:
/// a design's samples, and the model choice of a sweep's cases, share `c/ω = 2ζ`).
pub fn stop_overshoot(rate: f64, omega: f64, c: f64) -> (f64, f64) {
    if rate <= 0.0 || omega <= 0.5 * c || !(rate.is_finite() && omega.is_finite()) {
        return (0.0, 0.0);
    }
    thread_local! {
        static LAST: std::cell::Cell<Option<(u64, (f64, f64))>> = const { std::cell::Cell::new(None) };
    }
    let ratio = c / omega;
    let (peak, at) = LAST.with(|last| match last.get() {
        Some((bits, unit)) if bits == ratio.to_bits() => unit,
        _ => {
            let unit = unit_overshoot(ratio);
            last.set(Some((ratio.to_bits(), unit)));
            unit
        }
    });
    (rate / omega * peak, at / omega)
}

/// [`stop_overshoot`] at unit rate and frequency, damping per mass `c`.
fn unit_overshoot(c: f64) -> (f64, f64) {
    let (rate, omega) = (1.0, 1.0);
    let decay = 0.5 * c;
    if rate <= 0.0 || omega <= decay {
        return (0.0, 0.0);
    }
    let modes: Vec<(f64, f64, f64)> = BETA_L
        .iter()
        .enumerate()
        .map(|(n, b)| {
            let share = 4.0 * if n % 2 == 0 { 1.0 } else { -1.0 } / (b * b) * rate;
            let w = omega * (b / BETA_L[0]).powi(2);
            let wd = (w * w - decay * decay).max(0.0).sqrt();
            let a = -c / (w * w) * share;
            (wd, a, (share + decay * a) / wd)
        })
        .collect();
    let y = |t: f64| {
        let sum: f64 = modes.iter().map(|(wd, a, b)| a * (wd * t).cos() + b * (wd * t).sin()).sum();
        (-decay * t).exp() * sum
    };
    // The first peak lies before the first mode's half period: sample, then golden section.
    let half = std::f64::consts::PI / modes[0].0;
    const SAMPLES: usize = 200;
    let k = (0..=SAMPLES).map(|i| i as f64 * half / SAMPLES as f64).enumerate().fold(
        (0, f64::NEG_INFINITY),
        |best, (i, t)| {
            let v = y(t);
            if v > best.1 {
                (i, v)
            } else {
                best
            }
        },
    );
    let step = half / SAMPLES as f64;
    let (mut lo, mut hi) = ((k.0 as f64 - 1.0).max(0.0) * step, (k.0 as f64 + 1.0) * step);
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    while hi - lo > 1e-12 * half {
        let (a, b) = (hi - golden * (hi - lo), lo + golden * (hi - lo));
        if y(a) >= y(b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    let t = 0.5 * (lo + hi);
    (y(t).max(0.0), t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_settling_time_is_where_the_transient_meets_the_limit() {
        let (period, zeta) = (0.0434, 0.05);
        let t = settling_time(period, zeta, 2e-5);
        assert!((transient_error(period, t, zeta) / 2e-5 - 1.0).abs() < 1e-9);
        assert!(transient_error(period, 0.99 * t, zeta) > 2e-5);
    }

    #[test]
    fn the_settling_time_solves_its_equation_over_the_range() {
        // The definition is the reference: the transient equals the limit there and falls
        // monotonically. Measured residuals at most 3e-15 relative; tolerance 3e-14.
        let period = 0.0434;
        for zeta in [0.0, 1e-3, 0.02, 0.05, 0.3, 1.0] {
            for limit in [1e-6, 2e-5, 1e-3, 0.1] {
                let t = settling_time(period, zeta, limit);
                if zeta == 0.0 && limit < 1e-4 {
                    // Undamped, `2 √u` falls below 2e-5 only after 1.6e9 periods: past the range.
                    assert!(t.is_infinite());
                    continue;
                }
                assert!(t.is_finite() && t > 1e-6 * period, "zeta {zeta} limit {limit}: {t}");
                let residual = transient_error(period, t, zeta) / limit - 1.0;
                assert!(residual.abs() < 3e-14, "zeta {zeta} limit {limit}: residual {residual:e}");
                assert!(transient_error(period, t * (1.0 - 1e-9), zeta) > limit);
            }
        }
    }

    #[test]
    fn the_stop_overshoot_is_the_first_peak_of_the_rung_modes() {
        // Reference: the five oscillators stepped by a fine RK4 from their lagged states.
        let (omega, zeta, rate) = (144.84_f64, 0.05, 5.5e-3);
        let c = 2.0 * zeta * omega;
        let (peak, at) = stop_overshoot(rate, omega, c);
        let modes: Vec<(f64, f64)> = BETA_L
            .iter()
            .enumerate()
            .map(|(n, b)| (omega * (b / BETA_L[0]).powi(2), 4.0 * (-1f64).powi(n as i32) / (b * b) * rate))
            .collect();
        let mut state: Vec<(f64, f64)> = modes.iter().map(|&(w, p)| (-c / (w * w) * p, p)).collect();
        let (dt, mut t, mut best, mut best_t) = (2e-8, 0.0, f64::NEG_INFINITY, 0.0);
        while t < 0.02 {
            for ((y, v), &(w, _)) in state.iter_mut().zip(&modes) {
                let f = |y: f64, v: f64| -c * v - w * w * y;
                let (k1y, k1v) = (*v, f(*y, *v));
                let (k2y, k2v) = (*v + 0.5 * dt * k1v, f(*y + 0.5 * dt * k1y, *v + 0.5 * dt * k1v));
                let (k3y, k3v) = (*v + 0.5 * dt * k2v, f(*y + 0.5 * dt * k2y, *v + 0.5 * dt * k2v));
                let (k4y, k4v) = (*v + dt * k3v, f(*y + dt * k3y, *v + dt * k3v));
                *y += dt / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
                *v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            }
            t += dt;
            let sum: f64 = state.iter().map(|s| s.0).sum();
            if sum > best {
                (best, best_t) = (sum, t);
            }
        }
        assert!((peak / best - 1.0).abs() < 1e-6, "{peak} vs {best}");
        assert!((at - best_t).abs() < 1e-6, "{at} vs {best_t}");
        // The shares of the rigid turn sum to one (the rest is in the modes left out).
        let shares: f64 = BETA_L.iter().enumerate().map(|(n, b)| 4.0 * (-1f64).powi(n as i32) / (b * b)).sum();
        assert!((shares - 1.0).abs() < 0.01, "{shares}");
    }
}
