//! Events of a loaded strip from an interpolant of its travel in the wetted length (issue 26,
//! "loaded strips"): the travel of the quasi-static elastica is a smooth function of the
//! wetted length, so the shapes at the 33 Chebyshev–Lobatto points of `[0, l_end]` give an
//! interpolant whose error falls geometrically. Its own error is estimated by the interpolant
//! of degree 16 on every other point (the difference bounds the coarser one's error and so,
//! generously, the finer one's). Where that estimate is within [`TRUST`] of the strip length
//! the events are located on the interpolant and refined by exact shapes: the crossing by the
//! bracketed root between exact shapes either side of the interpolant's root, the maxima by
//! an exact shape at the interpolant's maximum (a maximum's value is second order in its
//! location). Otherwise (a shape that fails, a strip that touches itself, an estimate over
//! the limit) the caller samples the travel densely, as before; that path stays the reference.

use crate::beam::contact;
use crate::numerics::chebyshev::{lobatto_points, Chebyshev};
use crate::numerics::maximum::golden_maximum;
use crate::numerics::root::{bracketed_root, RootSettings};

use super::events::{EVENT_ITERATIONS, EVENT_TOLERANCE};
use super::reduced::{Located, ReducedModel};

/// Degree of the interpolant of the travel.
pub const DEGREE: usize = 32;
/// Largest estimated error of the interpolant, relative to the strip length, for the events
/// to be located on it.
pub const TRUST: f64 = 1e-9;
/// Points at which the interpolant is scanned for the first crossing and the maxima.
const SCAN: usize = 2048;

/// The corner's and the mid-plane's travel at wetted length `l` from an exact shape; `None`
/// if it fails or the strip touches itself there.
fn exact(model: &ReducedModel, l: f64) -> Option<(f64, f64)> {
    let shape = model.shape(l).ok()?;
    if contact::self_contact(&shape.pieces).is_some() {
        return None;
    }
    let t = model.strip().travel_of(shape.pose_at(model.strip().length), 0.0);
    Some((t.tip, t.midplane))
}

/// The events of `model` up to wetted length `l_end` for the gap `gap`, from the interpolant;
/// `None` where it cannot be trusted (the caller then samples).
pub fn located(model: &ReducedModel, gap: f64, l_end: f64) -> Option<Located> {
    if l_end <= 0.0 {
        return None;
    }
    let samples: Vec<(f64, f64)> =
        lobatto_points(0.0, l_end, DEGREE).into_iter().map(|l| exact(model, l)).collect::<Option<_>>()?;
    let corner = Chebyshev::from_values(0.0, l_end, samples.iter().map(|s| s.0).collect());
    let midplane = Chebyshev::from_values(0.0, l_end, samples.iter().map(|s| s.1).collect());
    let limit = TRUST * model.strip().length;
    if error_estimate(&corner) > limit || error_estimate(&midplane) > limit {
        return None;
    }
    let mut solves = 0u64;
    let mut exact_at = |l: f64| {
        solves += 1;
        exact(model, l)
    };
    let (l_max, _) = proxy_maximum(&corner);
    let maximum = (l_max, exact_at(l_max)?.0);
    let midplane_max = exact_at(proxy_maximum(&midplane).0)?.1;
    let crossing = crossing(&corner, gap, &mut |l| exact_at(l).map(|t| t.0))?;
    if crossing.is_none() && maximum.1 >= gap {
        return None;
    }
    Some(Located { crossing, maximum, iterations: solves, touch: None, midplane_max })
}

/// The largest difference between `p` and its interpolant on every other point.
fn error_estimate(p: &Chebyshev) -> f64 {
    let (a, b) = p.interval();
    let coarse = Chebyshev::from_values(a, b, p.values().iter().step_by(2).copied().collect());
    (0..=SCAN)
        .map(|i| a + (b - a) * i as f64 / SCAN as f64)
        .map(|x| (p.eval(x) - coarse.eval(x)).abs())
        .fold(0.0, f64::max)
}

/// The interpolant's largest value and where: the best scan point, refined by golden section
/// between its neighbours.
fn proxy_maximum(p: &Chebyshev) -> (f64, f64) {
    let (a, b) = p.interval();
    let x = |i: usize| a + (b - a) * i as f64 / SCAN as f64;
    let best = (0..=SCAN).max_by(|&i, &j| p.eval(x(i)).total_cmp(&p.eval(x(j)))).unwrap_or(0);
    let (lo, hi) = (x(best.saturating_sub(1)), x((best + 1).min(SCAN)));
    let f = |l: f64| Ok::<f64, ()>(p.eval(l));
    match golden_maximum(f, (lo, hi), 1e-14 * (b - a), EVENT_ITERATIONS) {
        Ok(out) if out.value >= p.eval(x(best)) => (out.x, out.value),
        _ => (x(best), p.eval(x(best))),
    }
}

/// The first crossing of `gap`: the interpolant's first scan point at or above it, and the
/// exact root between exact shapes a scan step either side of the interpolant's root;
/// `Some(None)` when the interpolant never reaches the gap, `None` when the exact shapes do
/// not bracket it.
fn crossing(p: &Chebyshev, gap: f64, exact: &mut impl FnMut(f64) -> Option<f64>) -> Option<Option<f64>> {
    let (a, b) = p.interval();
    let step = (b - a) / SCAN as f64;
    let Some(i) = (0..=SCAN).find(|&i| p.eval(a + step * i as f64) >= gap) else { return Some(None) };
    if i == 0 {
        return Some(Some(a));
    }
    let (mut lo, mut hi) = (a + step * (i - 1) as f64, a + step * i as f64);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if p.eval(mid) >= gap {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let (lo, hi) = ((hi - step).max(a), (hi + step).min(b));
    let (f_lo, f_hi) = (exact(lo)?, exact(hi)?);
    if !(f_lo < gap && f_hi >= gap) {
        return None;
    }
    let settings = RootSettings {
        x_tolerance: EVENT_TOLERANCE * hi,
        f_tolerance: 1e-15 * gap.abs(),
        max_iterations: EVENT_ITERATIONS,
    };
    let f = |l: f64| exact(l).ok_or(());
    let out = bracketed_root(f, (lo, f_lo), (hi, f_hi), gap, settings).ok()?;
    out.termination.is_converged().then_some(Some(out.x))
}
