//! Finding events on a sampled curve: first crossing of a level, and the maximum.

/// Root tolerance on the abscissa, relative to the bracket's scale.
const ROOT_RELATIVE: f64 = 1e-14;

/// The point in `[lo, hi]` where a continuous `f` crosses `level`, given `f(lo) < level ≤
/// f(hi)`: the Illinois variant of regula falsi (superlinear, and it keeps the bracket), to
/// `tolerance` in `x` or until `f − level` vanishes to `1e-15 |level|`.
pub fn refine_crossing<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    (mut lo, f_lo): (f64, f64),
    (mut hi, f_hi): (f64, f64),
    level: f64,
    tolerance: f64,
) -> Result<f64, E> {
    let (mut g_lo, mut g_hi) = (f_lo - level, f_hi - level);
    let mut side = 0i8;
    for _ in 0..200 {
        if hi - lo <= tolerance {
            break;
        }
        let x = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
        let x = if x.is_finite() && x > lo && x < hi { x } else { 0.5 * (lo + hi) };
        let g = f(x)? - level;
        if g.abs() <= 1e-15 * level.abs() {
            return Ok(x);
        }
        if g >= 0.0 {
            (hi, g_hi) = (x, g);
            if side == 1 {
                g_lo *= 0.5;
            }
            side = 1;
        } else {
            (lo, g_lo) = (x, g);
            if side == -1 {
                g_hi *= 0.5;
            }
            side = -1;
        }
    }
    Ok(hi)
}

/// First `x` in `[0, x_end]` where `f(x) ≥ level`, for a continuous `f`.
///
/// `f` is sampled at `samples + 1` points; the first sample pair that brackets the level is
/// refined by [`refine_crossing`] to `1e-14 · x_end`. A crossing and a re-crossing both between
/// two samples is not seen, so `samples` should resolve the curve's features.
pub fn first_crossing<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    x_end: f64,
    samples: usize,
    level: f64,
) -> Result<Option<f64>, E> {
    let mut prev = (0.0, f(0.0)?);
    if prev.1 >= level {
        return Ok(Some(0.0));
    }
    for k in 1..=samples {
        let x = x_end * k as f64 / samples as f64;
        let v = f(x)?;
        if v >= level {
            let tolerance = ROOT_RELATIVE * x_end.max(f64::MIN_POSITIVE);
            return refine_crossing(f, prev, (x, v), level, tolerance).map(Some);
        }
        prev = (x, v);
    }
    Ok(None)
}

/// Largest value of `f` on `[0, x_end]`: the best of `samples + 1` samples, refined by golden
/// section over its neighbouring interval.
pub fn maximum<E>(mut f: impl FnMut(f64) -> Result<f64, E>, x_end: f64, samples: usize) -> Result<f64, E> {
    let mut best = (0.0, f(0.0)?);
    for k in 1..=samples {
        let x = x_end * k as f64 / samples as f64;
        let v = f(x)?;
        if v > best.1 {
            best = (x, v);
        }
    }
    let h = x_end / samples as f64;
    let (mut a, mut b) = ((best.0 - h).max(0.0), (best.0 + h).min(x_end));
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    for _ in 0..80 {
        if b - a <= 1e-9 * x_end {
            break;
        }
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d)?;
        }
    }
    Ok(best.1.max(fc).max(fd))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_and_maximum_of_a_sine() {
        let f = |x: f64| Ok::<_, ()>(x.sin());
        let x = first_crossing(f, 3.0, 64, 0.5).unwrap().unwrap();
        assert!((x - std::f64::consts::FRAC_PI_6).abs() < 1e-13);
        let m = maximum(f, 3.0, 16).unwrap();
        assert!((m - 1.0).abs() < 1e-14);
        assert_eq!(first_crossing(f, 3.0, 64, 1.5).unwrap(), None);
    }
}
