//! Events of the reduced dynamic strip from its steps: the cubic Hermite interpolant of the tip's
//! travel and rate over a step, its first crossing of the gap and its interior peaks (used by
//! [`super::arc_modal`]).

use super::arc_modal::Sample;

/// The cubic Hermite interpolant of the travel over a step, at `x ∈ [0, 1]`.
pub(super) fn hermite(p: &Sample, n: &Sample, x: f64) -> f64 {
    let h = n.t - p.t;
    let (x2, x3) = (x * x, x * x * x);
    (2.0 * x3 - 3.0 * x2 + 1.0) * p.z
        + (x3 - 2.0 * x2 + x) * h * p.z_rate
        + (-2.0 * x3 + 3.0 * x2) * n.z
        + (x3 - x2) * h * n.z_rate
}

/// Where the interpolant's slope turns from + to − inside the step, if it does.
pub(super) fn interior_peak(p: &Sample, n: &Sample) -> Option<f64> {
    if !(p.z_rate > 0.0 && n.z_rate <= 0.0) {
        return None;
    }
    let h = n.t - p.t;
    // The interpolant's derivative in x, a quadratic.
    let a = 6.0 * p.z + 3.0 * h * p.z_rate - 6.0 * n.z + 3.0 * h * n.z_rate;
    let b = -6.0 * p.z - 4.0 * h * p.z_rate + 6.0 * n.z - 2.0 * h * n.z_rate;
    let c = h * p.z_rate;
    let slope = |x: f64| (a * x + b) * x + c;
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if slope(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// Where the interpolant first reaches `level` in the step, if it does.
pub(super) fn crossing(p: &Sample, n: &Sample, level: f64) -> Option<f64> {
    if p.z >= level {
        return Some(p.t);
    }
    let end = if n.z >= level {
        1.0
    } else {
        let x = interior_peak(p, n)?;
        if hermite(p, n, x) < level {
            return None;
        }
        x
    };
    let (mut lo, mut hi) = (0.0, end);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if hermite(p, n, mid) >= level {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(p.t + hi * (n.t - p.t))
}

/// The events seen so far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Events {
    pub(super) actuation: Option<f64>,
    pub(super) max: f64,
    pub(super) max_time: f64,
    pub(super) peaks_after_stop: u32,
}

impl Events {
    pub(super) fn record(&mut self, p: &Sample, n: &Sample, gap: f64, stop: f64) {
        if self.actuation.is_none() {
            self.actuation = crossing(p, n, gap);
        }
        if n.z > self.max {
            (self.max, self.max_time) = (n.z, n.t);
        }
        if let Some(x) = interior_peak(p, n) {
            let value = hermite(p, n, x);
            if value > self.max {
                (self.max, self.max_time) = (value, p.t + x * (n.t - p.t));
            }
            if p.t >= stop {
                self.peaks_after_stop += 1;
            }
        }
    }
}
