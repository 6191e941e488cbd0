//! Finding events on a sampled curve: first crossing of a level, and the maximum.

/// Bisection tolerance on the abscissa, relative to the bracket's scale.
const BISECT_RELATIVE: f64 = 1e-14;

/// First `x` in `[0, x_end]` where `f(x) ≥ level`, for a continuous `f`.
///
/// `f` is sampled at `samples + 1` points; the first sample pair that brackets the level is
/// refined by bisection to `1e-14 · x_end`. A crossing and a re-crossing both between two
/// samples is not seen, so `samples` should resolve the curve's features.
pub fn first_crossing<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    x_end: f64,
    samples: usize,
    level: f64,
) -> Result<Option<f64>, E> {
    let mut prev_x = 0.0;
    if f(0.0)? >= level {
        return Ok(Some(0.0));
    }
    for k in 1..=samples {
        let x = x_end * k as f64 / samples as f64;
        if f(x)? >= level {
            let (mut lo, mut hi) = (prev_x, x);
            while hi - lo > BISECT_RELATIVE * x_end.max(f64::MIN_POSITIVE) {
                let mid = 0.5 * (lo + hi);
                if f(mid)? >= level {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Ok(Some(hi));
        }
        prev_x = x;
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
