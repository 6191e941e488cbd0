//! The reduced valve model, exact within its assumptions (a sharp wetting front, binary
//! saturation, a quasi-static strip): the Lucas–Washburn front on the path (with inlet head and
//! inclines), and a strip whose wet part has the Timoshenko curvature at `a = 1` (seed
//! eqs. 9–10). Without loads the centreline is two circular arcs; with dead loads (weight, an
//! axial force) it is the large-rotation elastica of [`crate::beam::statics`].
//!
//! **Events without loads** are closed forms of the wetted length `l`, with `κ` the wet
//! curvature, `L` the strip length (the dry part is straight) and `h` the laminate's thickness.
//! The tip turns by `θ = κl` either way; the valve closes when the facing corner of the tip,
//! `z_c = z_tip − (h/2)(1 − cos κl)`, reaches the gap (`h = 0` gives the mid-plane):
//! - fed at the clamp, `z_tip(l) = (1 − cos κl)/κ + (L − l) sin κl`, so with `a = 1/κ − h/2`,
//!   `z_c = a (1 − cos κl) + (L − l) sin κl` and `dz_c/dl = κ ((L − l) cos κl − (h/2) sin κl)`:
//!   it rises until `κl = atan(2(L − l)/h)` (`π/2` for the mid-plane; or full wetting). Its
//!   later local maxima are where `tan κl = 2b/h`, `b = L − l`, with value
//!   `a + (b² − ah/2)/√(b² + h²/4)`, which grows with `b`: each is lower than the first. A
//!   rise that runs to full wetting (`κL > π`, so `b₁ > π/2κ`) ends below `2a`, and the first
//!   peak is above `2a` when `b₁² ≥ a(a + h)`, true for `κh < 2.9`. So the first crossing lies
//!   on that first rise and the maximum over `[0, l_end]` is the larger of `z_c` at the rise's
//!   end (or `l_end`) and `z_c(l_end)`;
//! - fed at the tip, `z_tip(l) = (1 − cos κl)/κ`, so `z_c = a (1 − cos κl)`: it rises until a
//!   half turn `κl = π`, where it is `2a`, its largest value; the crossing is
//!   `l = acos(1 − g/a)/κ`.
//!
//! (A laminate thicker than its wet diameter of curvature, `κh ≥ 2`, is outside these forms
//! and far outside any real valve: `a ≤ 0`, the corner never rises.)
//!
//! With loads, or with a curved dry part, the events come from an interpolant of the travel
//! ([`super::loaded_events`]), or where it cannot be trusted from the travel sampled and refined
//! by the event finders. Either way the wetted length maps to time by the exact front formula.
//!
//! **Self-contact.** An unloaded strip meets itself exactly when its wet arc closes,
//! `|κ| l = 2π` ([`crate::beam::contact`]); a loaded one is checked at the samples and the
//! first contact bisected between them.

use std::cell::{Cell, OnceCell};

use crate::beam::contact::{self, Contact};
use crate::beam::statics::{StaticFailure, StaticShape, StaticSolver};
use crate::flow::{FeedPath, WashburnPath};
use crate::numerics::root::{bracketed_root, RootSettings};

use super::events;
use super::result::{BeamFailure, SeriesRow, Status};
use super::spec::{FeedSide, ValveSpec};
use super::strip::StripModel;
pub use super::strip::Travel;

/// The reduced model of one valve.
#[derive(Debug, Clone)]
pub struct ReducedModel {
    /// The front, built when first needed: under weight it takes the elastica at a few wetted
    /// lengths ([`super::head`]), which a fit of shapes against wetted lengths never needs.
    front: OnceCell<WashburnPath>,
    path: FeedPath,
    inlet_pressure: f64,
    sample_volume: f64,
    beam_nodes: usize,
    strip: StripModel,
    statics: StaticSolver,
    strip_start: f64,
    /// Shape evaluations done so far.
    pub evaluations: Cell<u64>,
}

/// The status of a failed quasi-static shape at time `time`.
pub fn static_status(failure: StaticFailure, time: f64) -> Status {
    match failure {
        StaticFailure::NotConverged { termination, iterations, residual } => {
            Status::Beam { failure: BeamFailure::Newton { termination, iterations, residual }, time }
        }
        StaticFailure::Unstable { compression, critical } => Status::Unstable { load: compression, critical, time },
    }
}

impl ReducedModel {
    /// Build the model of `spec`.
    pub fn new(spec: &ValveSpec) -> Self {
        ReducedModel {
            front: OnceCell::new(),
            path: spec.path.clone(),
            inlet_pressure: spec.inlet_pressure,
            sample_volume: spec.sample_volume,
            beam_nodes: spec.beam_nodes,
            strip: StripModel::new(spec),
            statics: StaticSolver::new(spec.beam_nodes),
            strip_start: spec.path.strip_start(),
            evaluations: Cell::new(0),
        }
    }

    /// The closed-form front model.
    pub fn front(&self) -> &WashburnPath {
        // A solver of its own, so that the shapes' warm starts do not depend on when it is built.
        self.front.get_or_init(|| {
            super::head::front_on(&self.path, self.inlet_pressure, &self.strip, &StaticSolver::new(self.beam_nodes))
                .with_sample(self.sample_volume)
        })
    }

    /// The strip.
    pub fn strip(&self) -> &StripModel {
        &self.strip
    }

    /// Wetted strip length at time `t`, m.
    pub fn wetted_length(&self, t: f64) -> f64 {
        (self.front().position_at(t) - self.strip_start).clamp(0.0, self.strip.length)
    }

    /// Time at which the strip's wetted length reaches `l`, s (infinite if it never does).
    pub fn time_at_wetted_length(&self, l: f64) -> f64 {
        self.front().time_at(self.strip_start + l.clamp(0.0, self.strip.length))
    }

    /// Time at which liquid reaches the strip, s (infinite if it never does).
    pub fn strip_start_time(&self) -> f64 {
        if self.front().reach() <= self.strip_start && self.strip_start > 0.0 {
            return f64::INFINITY;
        }
        self.front().time_at(self.strip_start)
    }

    /// Whether the shape needs the elastica (dead loads, or a curved dry part).
    pub fn is_loaded(&self) -> bool {
        self.strip.has_dead_loads() || self.strip.dry.section.eigencurvature != 0.0
    }

    /// The quasi-static shape at wetted length `l`.
    pub fn shape(&self, l: f64) -> Result<StaticShape, StaticFailure> {
        self.evaluations.set(self.evaluations.get() + 1);
        self.statics.solve(&self.strip.profile(l, 0.0))
    }

    /// Travel of the tip (its facing corner and its mid-plane) and of the front point at
    /// wetted length `l`.
    pub fn travel(&self, l: f64) -> Result<Travel, StaticFailure> {
        if !self.is_loaded() {
            return Ok(self.arc_travel(l));
        }
        let shape = self.shape(l)?;
        Ok(self.strip.travel_of(shape.pose_at(self.strip.length), shape.pose_at(self.strip.front_arc(l)).z))
    }

    /// How the strip touches itself at wetted length `l`, if it does: for an unloaded strip
    /// when its wet arc closes, `|κ| l ≥ 2π` (exact); otherwise on the shape's chords.
    pub fn contact_at(&self, l: f64) -> Result<Option<Contact>, StaticFailure> {
        if !self.is_loaded() {
            let turn = self.strip.wet.section.eigencurvature * l.clamp(0.0, self.strip.length);
            return Ok((turn.abs() >= 2.0 * std::f64::consts::PI).then_some(Contact::FullTurn(turn)));
        }
        Ok(contact::self_contact(&self.shape(l)?.pieces))
    }

    /// The closed-form travel of an unloaded strip with a straight dry part.
    fn arc_travel(&self, l: f64) -> Travel {
        self.evaluations.set(self.evaluations.get() + 1);
        let (k, length) = (self.strip.wet.section.eigencurvature, self.strip.length);
        let l = l.clamp(0.0, length);
        let arc = if k == 0.0 { 0.0 } else { 2.0 * (0.5 * k * l).sin().powi(2) / k };
        let tip = |z: f64| crate::beam::Pose { x: 0.0, z, theta: k * l };
        match self.strip.feed_side {
            FeedSide::Clamp => self.strip.travel_of(tip(arc + (length - l) * (k * l).sin()), arc),
            FeedSide::Tip => self.strip.travel_of(tip(arc), 0.0),
        }
    }

    /// The series sample at time `t`.
    pub fn sample(&self, t: f64) -> Result<SeriesRow, Status> {
        let l = self.wetted_length(t);
        let travel = self.travel(l).map_err(|e| static_status(e, t))?;
        Ok(SeriesRow {
            time: t,
            front_position: self.front().position_at(t),
            wetted_length: l,
            tip_travel: travel.tip,
            front_point_travel: travel.front_point,
            midplane_travel: travel.midplane,
        })
    }
}

/// Events of the reduced model up to `t_end`.
#[derive(Debug, Clone, PartialEq)]
pub struct ReducedEvents {
    /// Status: ok, or the failure of a shape or an event finder.
    pub status: Status,
    /// First time the tip's facing corner reaches the gap, s.
    pub actuation_time: Option<f64>,
    /// Wetted strip length at actuation, m.
    pub actuation_wetted: Option<f64>,
    /// Largest travel of the tip's facing corner up to `t_end`, m.
    pub tip_travel_max: f64,
    /// Largest travel of the tip's mid-plane up to `t_end`, m.
    pub midplane_travel_max: f64,
    /// Time of the largest tip travel, s.
    pub max_time: f64,
    /// Time the whole path is wet, if by `t_end`, s.
    pub full_wet_time: Option<f64>,
    /// Iterations of the event refinements.
    pub iterations: u64,
    /// The first time the strip touches itself, if by `t_end`.
    pub self_contact: Option<SelfContact>,
}

/// The first self-contact of a strip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelfContact {
    /// Time, s.
    pub time: f64,
    /// Wetted strip length, m.
    pub wetted: f64,
    /// How it touches.
    pub contact: Contact,
}

/// Samples of the travel curve used to bracket events when it is not a closed form.
pub const EVENT_SAMPLES: usize = 128;

/// Actuation time, maximum travel and full-wetting time of `model` up to `t_end`.
pub fn events(model: &ReducedModel, gap: f64, t_end: f64) -> ReducedEvents {
    let l_end = model.wetted_length(t_end);
    let full = model.front().full_wet_time();
    let full_wet_time = (full <= t_end).then_some(full);
    let found = loaded_or_arc_events(model, gap, l_end);
    let time = |l: f64| if l <= 0.0 { 0.0 } else { model.time_at_wetted_length(l).min(t_end) };
    match found {
        Ok(Located { crossing, maximum: (l_max, travel_max), iterations, touch, midplane_max }) => ReducedEvents {
            status: Status::Ok,
            actuation_time: crossing.map(time),
            actuation_wetted: crossing,
            tip_travel_max: travel_max,
            midplane_travel_max: midplane_max,
            max_time: time(l_max).min(if l_max >= l_end { t_end } else { f64::INFINITY }),
            full_wet_time,
            iterations,
            self_contact: touch.map(|(l, contact)| SelfContact { time: time(l), wetted: l, contact }),
        },
        Err(status) => ReducedEvents {
            status,
            actuation_time: None,
            actuation_wetted: None,
            tip_travel_max: f64::NAN,
            midplane_travel_max: f64::NAN,
            max_time: f64::NAN,
            full_wet_time,
            iterations: 0,
            self_contact: None,
        },
    }
}

/// The largest travel of the tip's facing corner of the quasi-static strip as it wets, from
/// dry to fully wet, m: the largest gap it can close (at any time, if the front gets that
/// far), whatever `t_end`.
pub fn full_wetting_travel_max(model: &ReducedModel) -> Result<f64, Status> {
    let length = model.strip.length;
    Ok(loaded_or_arc_events(model, f64::INFINITY, length)?.maximum.1)
}

/// The events of `model` up to wetted length `l_end`: closed forms without loads; with them,
/// from the interpolant of the travel ([`super::loaded_events`]) where it can be trusted, else
/// from dense samples.
fn loaded_or_arc_events(model: &ReducedModel, gap: f64, l_end: f64) -> Result<Located, Status> {
    if !model.is_loaded() {
        return Ok(arc_events(model, gap, l_end));
    }
    match super::loaded_events::located(model, gap, l_end) {
        Some(found) => Ok(found),
        None => sampled_events(model, gap, l_end),
    }
}

/// [`events`] of a loaded strip from dense samples of its travel alone (the reference of the
/// interpolated events, and their fallback).
pub fn sampled_events_reference(model: &ReducedModel, gap: f64, t_end: f64) -> (Option<f64>, f64, f64) {
    let l_end = model.wetted_length(t_end);
    match sampled_events(model, gap, l_end) {
        Ok(found) => (found.crossing.map(|l| model.time_at_wetted_length(l)), found.maximum.1, found.midplane_max),
        Err(_) => (None, f64::NAN, f64::NAN),
    }
}

/// What the event finders located, in wetted length.
pub(super) struct Located {
    /// The facing corner's first crossing of the gap.
    pub(super) crossing: Option<f64>,
    /// The facing corner's maximum: (wetted length, travel).
    pub(super) maximum: (f64, f64),
    /// The refinements' iterations.
    pub(super) iterations: u64,
    /// The wetted length and kind of the first self-contact.
    pub(super) touch: Option<(f64, Contact)>,
    /// The mid-plane's largest travel.
    pub(super) midplane_max: f64,
}

/// Events of an unloaded strip, from the closed forms of the module doc.
fn arc_events(model: &ReducedModel, gap: f64, l_end: f64) -> Located {
    let k = model.strip.wet.section.eigencurvature;
    let h = model.strip.facing_thickness;
    let full_turn = 2.0 * std::f64::consts::PI;
    let closes = full_turn / k.abs();
    let touch = (closes <= l_end).then_some((closes, Contact::FullTurn(full_turn.copysign(k))));
    let midplane_max = arc_maximum(model, 0.0, l_end).1 .1;
    let located = |crossing, maximum| Located { crossing, maximum, iterations: 0, touch, midplane_max };
    let (rise_end, maximum) = arc_maximum(model, h, l_end);
    let peak = model.arc_travel(rise_end).tip;
    if gap <= 0.0 {
        return located(Some(0.0), maximum);
    }
    if peak < gap {
        return located(None, maximum);
    }
    let crossing = match model.strip.feed_side {
        FeedSide::Tip => (1.0 - gap / (1.0 / k - 0.5 * h)).acos() / k,
        FeedSide::Clamp => {
            let settings =
                RootSettings { x_tolerance: 1e-15 * rise_end, f_tolerance: 1e-16 * gap, max_iterations: 200 };
            let tip = |l: f64| Ok::<f64, ()>(model.arc_travel(l).tip);
            let root = bracketed_root(tip, (0.0, 0.0), (rise_end, peak), gap, settings);
            root.map(|o| o.x).unwrap_or(rise_end)
        }
    };
    located(Some(crossing.min(rise_end)), maximum)
}

/// The end of the first rise of the closed-form travel of the point at thickness `h` (the
/// facing corner; `h = 0` the mid-plane) within `[0, l_end]`, and the maximum (wetted length,
/// travel) over `[0, l_end]`, from the module doc.
fn arc_maximum(model: &ReducedModel, h: f64, l_end: f64) -> (f64, (f64, f64)) {
    let (k, length) = (model.strip.wet.section.eigencurvature, model.strip.length);
    let travel = |l: f64| {
        let t = model.arc_travel(l);
        if h == 0.0 {
            t.midplane
        } else {
            t.tip
        }
    };
    let rise_end = match model.strip.feed_side {
        FeedSide::Clamp if k > 0.0 && h > 0.0 => {
            // The facing corner's peak: κl = atan(2(L − l)/h), bracketed below π/2κ and L.
            let top = (0.5 * std::f64::consts::PI / k).min(length);
            let slope = |l: f64| Ok::<f64, ()>(k * l - (2.0 * (length - l)).atan2(h));
            let settings = RootSettings { x_tolerance: 1e-15 * top, f_tolerance: 1e-16, max_iterations: 200 };
            let root =
                bracketed_root(slope, (0.0, -(2.0 * length).atan2(h)), (top, slope(top).unwrap_or(0.0)), 0.0, settings);
            root.map(|o| o.x).unwrap_or(top).min(l_end)
        }
        FeedSide::Clamp if k > 0.0 => (0.5 * std::f64::consts::PI / k).min(l_end),
        FeedSide::Tip if k > 0.0 => (std::f64::consts::PI / k).min(l_end),
        _ => l_end,
    };
    let (peak, end) = (travel(rise_end), travel(l_end));
    (rise_end, if end > peak { (l_end, end) } else { (rise_end, peak) })
}

/// Events of a loaded strip: sampled in wetted length, refined by the event finders (the
/// facing corner's crossing and maximum, and the mid-plane's maximum).
fn sampled_events(model: &ReducedModel, gap: f64, l_end: f64) -> Result<Located, Status> {
    let time = |l: f64| model.time_at_wetted_length(l);
    let travel = |l: f64| model.travel(l).map_err(|e| static_status(e, time(l)));
    let mut samples = Vec::with_capacity(EVENT_SAMPLES + 1);
    let mut midplane = Vec::with_capacity(EVENT_SAMPLES + 1);
    let mut touch = None;
    for i in 0..=EVENT_SAMPLES {
        let l = l_end * i as f64 / EVENT_SAMPLES as f64;
        // One shape gives the tip and the contact.
        let shape = model.shape(l).map_err(|e| static_status(e, time(l)))?;
        let tip = model.strip.travel_of(shape.pose_at(model.strip.length), 0.0);
        samples.push((l, tip.tip));
        midplane.push((l, tip.midplane));
        if let (None, Some(found)) = (touch, contact::self_contact(&shape.pieces)) {
            touch = Some(first_contact(model, samples.iter().rev().nth(1).map_or(0.0, |s| s.0), (l, found)));
        }
        if l_end == 0.0 {
            break;
        }
    }
    let (crossing, maximum) = events::crossing_and_maximum(|l| travel(l).map(|t| t.tip), &samples, gap, time)?;
    let midplane_max = events::maximum(|l| travel(l).map(|t| t.midplane), &midplane, time)?;
    let iterations = (crossing.map_or(0, |c| c.iterations) + maximum.iterations + midplane_max.iterations) as u64;
    Ok(Located {
        crossing: crossing.map(|c| c.x),
        maximum: (maximum.x, maximum.value),
        iterations,
        touch,
        midplane_max: midplane_max.value,
    })
}

/// Bisections of the first contact between two samples of the wetted length.
pub const CONTACT_BISECTIONS: usize = 40;

/// The first wetted length of contact in `(free, touching]`, and its kind, by bisection (a
/// shape that fails to solve counts as free: the contact reported is always one found).
fn first_contact(model: &ReducedModel, mut free: f64, mut touching: (f64, Contact)) -> (f64, Contact) {
    for _ in 0..CONTACT_BISECTIONS {
        let mid = 0.5 * (free + touching.0);
        if mid <= free || mid >= touching.0 {
            break;
        }
        match model.contact_at(mid) {
            Ok(Some(found)) => touching = (mid, found),
            _ => free = mid,
        }
    }
    touching
}
