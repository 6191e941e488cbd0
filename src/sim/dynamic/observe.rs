//! What the dynamic beam's steps are observed for: the events (the crossing of the gap, the
//! largest travel), the series and the animation frames, from the cubic Hermite interpolant of
//! the tip over each step.

use crate::beam::fdm::StripShape;
use crate::beam::profile::StripProfile;

use super::tracker::Tracker;
use crate::sim::arc_modal::Sample;
use crate::sim::frames;
use crate::sim::reduced::Travel;
use crate::sim::result::{BeamFailure, Status};
use crate::sim::travel_events::{hermite, interior_peak};

impl Tracker<'_> {
    /// Frames at the requested times in `(t₀, t]` (and at the crossing of the gap `crossed`,
    /// when asked): the new shape's stations, each moved to its linear interpolation with the
    /// old shape at the same arc length, by the fraction that puts the tip where the step's
    /// Hermite interpolant of its travel has it (so the frames, the series and the actuation
    /// agree).
    pub(super) fn record_frames(
        &mut self,
        next: &Sample,
        l: f64,
        profile: &StripProfile,
        shape: &StripShape,
        crossed: Option<f64>,
    ) {
        let (t0, t) = (self.last.t, next.t);
        let mut times = Vec::new();
        while let Some(tau) = self.frame_pending.next_if(|&tau| tau <= t) {
            times.push(tau);
        }
        if self.frame_at_actuation {
            times.extend(crossed);
        }
        times.sort_by(f64::total_cmp);
        for tau in times {
            let x = if t > t0 { ((tau - t0) / (t - t0)).clamp(0.0, 1.0) } else { 1.0 };
            let rise = next.z - self.last.z;
            let r =
                if rise.abs() > 1e-15 * next.z.abs() { (hermite(&self.last, next, x) - self.last.z) / rise } else { x };
            let wet = |s: f64| if self.strip.is_wet(s, l) { 1.0 } else { 0.0 };
            let mut frame = frames::frame(self.laminate, profile, &shape.pieces, self.nodes, (tau, l), wet);
            for station in &mut frame.stations {
                let old = self.shape.pose_at(station.s);
                station.x = old.x + r * (station.x - old.x);
                station.z = old.z + r * (station.z - old.z);
                station.theta = old.theta + r * (station.theta - old.theta);
            }
            self.frames.push(frame);
        }
    }

    /// Events and records between the last step and `next` (the mid-plane tip's travel on the
    /// step's Hermite interpolant, its facing corner's that less its lag `offset` interpolated
    /// linearly, the front point's linear in time); `crossed` is the step's first crossing of
    /// the gap by the facing corner, if it has one and none came before.
    pub(super) fn observe(&mut self, next: Sample, offset: f64, crossed: Option<f64>) -> Result<(), Status> {
        let p = self.last;
        let (pc, nc) = corners((&p, self.last_offset), (&next, offset));
        let peak = interior_peak(&p, &next).map(|x| hermite(&p, &next, x));
        let length = self.strip.length;
        if let Some(travel) = peak.filter(|z| z.is_nan() || z.abs() > length) {
            // A clamped inextensible strip's tip is never farther than its length from the
            // clamp: the tip's rate no longer belongs to its travel.
            return Err(Status::Beam { failure: BeamFailure::Diverged { travel, length }, time: next.t });
        }
        let h = next.t - p.t;
        let at = |tau: f64| if h > 0.0 { ((tau - p.t) / h).clamp(0.0, 1.0) } else { 1.0 };
        if let (None, Some(t_act)) = (self.actuation_time, crossed) {
            self.actuation_time = crossed;
            // Before its first crossing the corner is below the gap: up to it, the gap is the
            // largest; the mid-plane's largest is its own up to then.
            let midplane = hermite(&p, &next, at(t_act));
            self.travel_max_at_actuation =
                (self.tip_travel_max.max(self.gap), self.midplane_travel_max.max(midplane).max(p.z));
        }
        let corner_peak = interior_peak(&pc, &nc).map(|x| hermite(&pc, &nc, x));
        self.tip_travel_max = self.tip_travel_max.max(nc.z).max(corner_peak.unwrap_or(f64::NEG_INFINITY));
        self.midplane_travel_max = self.midplane_travel_max.max(next.z).max(peak.unwrap_or(f64::NEG_INFINITY));
        while let Some(tau) = self.pending.next_if(|&tau| tau <= next.t) {
            let x = at(tau);
            let row = Travel {
                tip: hermite(&pc, &nc, x),
                front_point: p.front_point + x * (next.front_point - p.front_point),
                midplane: hermite(&p, &next, x),
            };
            self.recorded.push((tau, row));
        }
        self.last = next;
        self.last_offset = offset;
        Ok(())
    }

    /// After the ring-down the strip is at rest in its last shape: the records asked for up to
    /// `t_end` take it.
    pub(super) fn hold(&mut self, t_end: f64) {
        let last = self.last;
        let travel = Travel { tip: last.z - self.last_offset, front_point: last.front_point, midplane: last.z };
        let t = last.t;
        while let Some(tau) = self.pending.next_if(|&tau| tau <= t_end) {
            self.recorded.push((tau, travel));
        }
        let times: Vec<f64> = std::iter::from_fn(|| self.frame_pending.next_if(|&tau| tau <= t_end)).collect();
        debug_assert!(times.first().is_none_or(|&first| first >= t));
        let l = self.last_wetted;
        let profile = self.strip.profile(l, 0.0);
        let wet = |s: f64| if self.strip.is_wet(s, l) { 1.0 } else { 0.0 };
        for tau in times {
            let frame = frames::frame(self.laminate, &profile, &self.shape.pieces, self.nodes, (tau, l), wet);
            self.frames.push(frame);
        }
    }
}

/// The facing corner's samples over the step from `p` to `n`, given each end's lag behind the
/// mid-plane: the values less their lags, the rates less the lag's mean rate over the step, so
/// that the corner's cubic Hermite interpolant is the mid-plane's less the lag interpolated
/// linearly (its error, `Δt²/8` of the lag's second derivative, is far below the travel's).
pub(super) fn corners((p, p_offset): (&Sample, f64), (n, n_offset): (&Sample, f64)) -> (Sample, Sample) {
    let h = n.t - p.t;
    let slope = if h > 0.0 { (n_offset - p_offset) / h } else { 0.0 };
    let corner = |s: &Sample, offset: f64| Sample { z: s.z - offset, z_rate: s.z_rate - slope, ..*s };
    (corner(p, p_offset), corner(n, n_offset))
}
