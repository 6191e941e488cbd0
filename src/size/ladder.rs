//! The ladder of `bmac size`: the values it tries on each side of the nominal value of a
//! key, in ×2 steps outward within a range (see [`super`] for the search around it).

/// Doublings the ladder makes at most on each side of the nominal value.
pub const MAX_DOUBLINGS: i32 = 20;

/// The ladder on one side of `x0` within `[lo, hi]`: `up` away from zero (for a zero
/// nominal, toward +∞), else toward zero (for a zero nominal, toward −∞). Each point doubles
/// (or halves) the one before, at most [`MAX_DOUBLINGS`] times; the range's end is the last
/// point where the ladder reaches it. Halving toward a range that holds zero ends at zero; a
/// zero nominal steps through ±1, ±2, ±4, … of the key's unit.
pub fn ladder(x0: f64, (lo, hi): (f64, f64), up: bool) -> Vec<f64> {
    if x0 == 0.0 {
        let (s, far) = if up { (1.0, hi) } else { (-1.0, -lo) };
        return doubling(1.0, far, true).into_iter().map(|m| s * m).collect();
    }
    let s = x0.signum();
    // The range as magnitudes on x0's side of zero: `near` may be ≤ 0 (the range holds zero).
    let (far, near) = if s > 0.0 { (hi, lo) } else { (-lo, -hi) };
    let magnitudes = if up { doubling(x0.abs(), far, false) } else { halving(x0.abs(), near) };
    magnitudes.into_iter().map(|m| s * m).collect()
}

/// `m0·2, m0·4, …` (from `m0` itself when `include_start`) below `far`, then `far` if reached
/// within [`MAX_DOUBLINGS`] doublings.
fn doubling(m0: f64, far: f64, include_start: bool) -> Vec<f64> {
    let mut out = Vec::new();
    if far <= 0.0 {
        return out;
    }
    let mut m = if include_start { m0 } else { 2.0 * m0 };
    for _ in 0..MAX_DOUBLINGS {
        if m >= far {
            if far > m0 || (include_start && far > 0.0) {
                out.push(far);
            }
            return out;
        }
        out.push(m);
        m *= 2.0;
    }
    out
}

/// `m0/2, m0/4, …` above `near`, then `near` if reached within [`MAX_DOUBLINGS`] halvings; or,
/// for a range that holds zero (`near ≤ 0`), zero after the last halving.
fn halving(m0: f64, near: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut m = 0.5 * m0;
    for _ in 0..MAX_DOUBLINGS {
        if m <= near {
            if near < m0 {
                out.push(near);
            }
            return out;
        }
        out.push(m);
        m *= 0.5;
    }
    if near <= 0.0 {
        out.push(0.0);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ladder_doubles_outward_to_the_range_ends() {
        assert_eq!(ladder(10.0, (0.0, 40.0), true), vec![20.0, 40.0]);
        assert_eq!(ladder(10.0, (5.0, 40.0), false), vec![5.0]);
        assert_eq!(ladder(10.0, (3.0, 40.0), false), vec![5.0, 3.0]);
        // Toward a range that holds zero: 20 halvings, then zero.
        let down = ladder(10.0, (0.0, 40.0), false);
        assert_eq!(down.len(), MAX_DOUBLINGS as usize + 1);
        assert_eq!((down[0], down[19], down[20]), (5.0, 10.0 / 2f64.powi(20), 0.0));
        // An open-ended range: 20 doublings, no end point.
        let up = ladder(2.0, (0.0, f64::INFINITY), true);
        assert_eq!((up.len(), *up.last().unwrap()), (20, 2.0 * 2f64.powi(20)));
        // A nominal at the range's end has nothing beyond it.
        assert!(ladder(40.0, (0.0, 40.0), true).is_empty());
        assert!(ladder(5.0, (5.0, 40.0), false).is_empty());
    }

    #[test]
    fn a_zero_or_negative_nominal_steps_by_units_and_keeps_its_sign() {
        assert_eq!(ladder(0.0, (0.0, 5.0), true), vec![1.0, 2.0, 4.0, 5.0]);
        assert!(ladder(0.0, (0.0, 5.0), false).is_empty());
        assert_eq!(ladder(0.0, (-3.0, 5.0), false), vec![-1.0, -2.0, -3.0]);
        assert_eq!(ladder(0.0, (0.0, 0.5), true), vec![0.5]);
        assert_eq!(ladder(-10.0, (-90.0, 90.0), true), vec![-20.0, -40.0, -80.0, -90.0]);
        let toward = ladder(-10.0, (-90.0, 90.0), false);
        assert_eq!((toward[0], *toward.last().unwrap()), (-5.0, 0.0));
        assert!(toward.iter().all(|x| *x <= 0.0));
    }
}
