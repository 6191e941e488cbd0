//! The quasi-static strip between the stepped windows: its travel sampled in the wetted length,
//! its peak, and its events.

use crate::beam::ritz::Coordinates;
use crate::sim::travel_events::{hermite, Events};

use super::{ArcModalRun, Model};

/// Samples of the quasi-static travel over a stretch of wetted length.
pub(super) const QS_SAMPLES: usize = 32;

/// The quasi-static travel at [`QS_SAMPLES`] + 1 wetted lengths over `[la, lb]`.
pub(super) fn quasi_static_points(model: &mut Model, la: f64, lb: f64) -> Vec<(f64, f64)> {
    (0..=QS_SAMPLES)
        .map(|i| {
            let l = la + (lb - la) * i as f64 / QS_SAMPLES as f64;
            (l, model.travel(l))
        })
        .collect()
}

/// The largest quasi-static travel over `[la, lb]` of wetted length and where it is: the
/// largest of the samples refined by golden section.
pub(super) fn quasi_static_peak(model: &mut Model, la: f64, lb: f64) -> (f64, f64) {
    let points = quasi_static_points(model, la, lb);
    peak_of(model, &points)
}

pub(super) fn peak_of(model: &mut Model, points: &[(f64, f64)]) -> (f64, f64) {
    let best = (0..points.len()).max_by(|&a, &b| points[a].1.total_cmp(&points[b].1)).unwrap_or(0);
    let (mut lo, mut hi) = (points[best.saturating_sub(1)].0, points[(best + 1).min(points.len() - 1)].0);
    let (mut value, mut at) = (points[best].1, points[best].0);
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        if hi - lo <= 1e-10 * model.front.length {
            break;
        }
        let (a, b) = (hi - golden * (hi - lo), lo + golden * (hi - lo));
        let (fa, fb) = (model.travel(a), model.travel(b));
        for (l, f) in [(a, fa), (b, fb)] {
            if f > value {
                (value, at) = (f, l);
            }
        }
        if fa >= fb {
            hi = b;
        } else {
            lo = a;
        }
    }
    (value, at)
}

/// Events of the quasi-static strip over `(from, to)`, each `c/ω₁²` late (the first mode's
/// lag at its wetted length): the first crossing of the gap (if none was seen), by bisection
/// from the samples, and the largest travel.
pub(super) fn quasi_static_events(model: &mut Model, events: &mut Events, (from, to): (f64, f64), gap: f64) {
    let (la, lb) = (model.front.wetted(from), model.front.wetted(to));
    let time =
        |m: &mut Model, l: f64| (m.front.path.time_at(m.front.strip_start + l) + m.lag_at(l)).clamp(from, to.max(from));
    let points = quasi_static_points(model, la, lb);
    if events.actuation.is_none() {
        if let Some(k) = points.iter().position(|p| p.1 >= gap) {
            let (mut lo, mut hi) = (points[k.saturating_sub(1)].0, points[k].0);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if model.travel(mid) >= gap {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            events.actuation = Some(if k == 0 { from } else { time(model, hi) });
        }
    }
    let (value, at) = peak_of(model, &points);
    if value > events.max {
        events.max = value;
        events.max_time = time(model, at);
    }
}

impl ArcModalRun {
    /// The Ritz strip's coordinates at `t`, if `t` lies in a dynamic window (linear over its
    /// step).
    pub fn coordinates_at(&self, t: f64) -> Option<Coordinates> {
        if !self.windows.iter().any(|&(a, b)| t >= a && t <= b) {
            return None;
        }
        let k = self.samples.partition_point(|s| s.t < t);
        let n = self.samples.get(k)?;
        if k == 0 || n.t <= self.samples[k - 1].t {
            return Some(n.q);
        }
        let p = &self.samples[k - 1];
        let x = (t - p.t) / (n.t - p.t);
        Some(p.q + (n.q - p.q) * x)
    }

    /// The tip's travel and rotation (rad) at `t`, if `t` lies in a dynamic window (the
    /// travel as [`ArcModalRun::travel_at`], the rotation linear over the step).
    pub fn travel_and_rotation_at(&self, t: f64) -> Option<(f64, f64)> {
        let (z, _) = self.travel_at(t)?;
        let k = self.samples.partition_point(|s| s.t < t).min(self.samples.len() - 1);
        if k == 0 || self.samples[k].t <= self.samples[k - 1].t {
            return Some((z, self.rotations[k]));
        }
        let (p, n) = (&self.samples[k - 1], &self.samples[k]);
        let x = (t - p.t) / (n.t - p.t);
        Some((z, self.rotations[k - 1] + x * (self.rotations[k] - self.rotations[k - 1])))
    }

    /// The tip's travel and the front point's at `t`, if `t` lies in a dynamic window
    /// (interpolated over its step; outside the windows the strip is quasi-static).
    pub fn travel_at(&self, t: f64) -> Option<(f64, f64)> {
        if !self.windows.iter().any(|&(a, b)| t >= a && t <= b) {
            return None;
        }
        let k = self.samples.partition_point(|s| s.t < t);
        let n = self.samples.get(k)?;
        if k == 0 || n.t == t {
            return Some((n.z, n.front_point));
        }
        let p = &self.samples[k - 1];
        if n.t <= p.t {
            return Some((n.z, n.front_point));
        }
        let x = (t - p.t) / (n.t - p.t);
        Some((hermite(p, n, x), p.front_point + x * (n.front_point - p.front_point)))
    }
}
