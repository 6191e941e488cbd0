//! The reduced valve model, exact within its assumptions (a sharp wetting front, binary
//! saturation, a quasi-static strip): the Lucas–Washburn front on the path (with inlet head and
//! inclines), and a strip whose wet part has the Timoshenko curvature at `a = 1` (seed
//! eqs. 9–10). Without loads the centreline is two circular arcs; with dead loads (weight, an
//! axial force) it is the large-rotation elastica of [`crate::beam::statics`].
//!
//! **Events without loads** are closed forms of the wetted length `l`, with `κ` the wet
//! curvature and `L` the strip length (the dry part is straight):
//! - fed at the clamp, `z_tip(l) = (1 − cos κl)/κ + (L − l) sin κl`, with
//!   `dz/dl = κ (L − l) cos κl`: it rises until `κl = π/2` (or full wetting), and every later
//!   local maximum, `1/κ + L − l`, is lower, so the first crossing lies on that first rise and
//!   the maximum over `[0, l_end]` is the larger of `z(min(l_end, π/2κ))` and `z(l_end)`;
//! - fed at the tip, `z_tip(l) = (1 − cos κl)/κ`: it rises until a half turn `κl = π`, where it
//!   is `2/κ`, its largest value; the crossing is `l = acos(1 − κ g)/κ`.
//!
//! With loads, or with a curved dry part, the travel is sampled and refined by the event
//! finders. Either way the wetted length maps to time by the exact front formula.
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

/// Travel of the two reported points, m, toward the tape side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Travel {
    /// The tip.
    pub tip: f64,
    /// The strip point at the wetting front.
    pub front_point: f64,
}

/// The reduced model of one valve.
#[derive(Debug, Clone)]
pub struct ReducedModel {
    /// The front, built when first needed: under weight it takes the elastica at a few wetted
    /// lengths ([`super::head`]), which a fit of shapes against wetted lengths never needs.
    front: OnceCell<WashburnPath>,
    path: FeedPath,
    inlet_pressure: f64,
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

    /// Travel of the tip and of the front point at wetted length `l`.
    pub fn travel(&self, l: f64) -> Result<Travel, StaticFailure> {
        if !self.is_loaded() {
            return Ok(self.arc_travel(l));
        }
        let shape = self.shape(l)?;
        Ok(Travel { tip: shape.pose_at(self.strip.length).z, front_point: shape.pose_at(self.strip.front_arc(l)).z })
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
        match self.strip.feed_side {
            FeedSide::Clamp => Travel { tip: arc + (length - l) * (k * l).sin(), front_point: arc },
            FeedSide::Tip => Travel { tip: arc, front_point: 0.0 },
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
        })
    }
}

/// Events of the reduced model up to `t_end`.
#[derive(Debug, Clone, PartialEq)]
pub struct ReducedEvents {
    /// Status: ok, or the failure of a shape or an event finder.
    pub status: Status,
    /// First time the tip travel reaches the gap, s.
    pub actuation_time: Option<f64>,
    /// Wetted strip length at actuation, m.
    pub actuation_wetted: Option<f64>,
    /// Largest tip travel up to `t_end`, m.
    pub tip_travel_max: f64,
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
    let found = if model.is_loaded() { sampled_events(model, gap, l_end) } else { Ok(arc_events(model, gap, l_end)) };
    let time = |l: f64| if l <= 0.0 { 0.0 } else { model.time_at_wetted_length(l).min(t_end) };
    match found {
        Ok((crossing, (l_max, travel_max), iterations, touch)) => ReducedEvents {
            status: Status::Ok,
            actuation_time: crossing.map(time),
            actuation_wetted: crossing,
            tip_travel_max: travel_max,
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
            max_time: f64::NAN,
            full_wet_time,
            iterations: 0,
            self_contact: None,
        },
    }
}

/// The largest tip travel of the quasi-static strip as it wets, from dry to fully wet, m:
/// the largest gap it can close (at any time, if the front gets that far), whatever `t_end`.
pub fn full_wetting_travel_max(model: &ReducedModel) -> Result<f64, Status> {
    let length = model.strip.length;
    let (_, (_, travel), _, _) = if model.is_loaded() {
        sampled_events(model, f64::INFINITY, length)?
    } else {
        arc_events(model, f64::INFINITY, length)
    };
    Ok(travel)
}

/// The crossing, the maximum (wetted length, travel), the refinements' iterations, and the
/// wetted length and kind of the first self-contact.
type Located = (Option<f64>, (f64, f64), u64, Option<(f64, Contact)>);

/// Events of an unloaded strip, from the closed forms of the module doc.
fn arc_events(model: &ReducedModel, gap: f64, l_end: f64) -> Located {
    let k = model.strip.wet.section.eigencurvature;
    let tip = |l: f64| model.arc_travel(l).tip;
    let rise_end = match model.strip.feed_side {
        FeedSide::Clamp if k > 0.0 => (0.5 * std::f64::consts::PI / k).min(l_end),
        FeedSide::Tip if k > 0.0 => (std::f64::consts::PI / k).min(l_end),
        _ => l_end,
    };
    let (peak, end) = (tip(rise_end), tip(l_end));
    let maximum = if end > peak { (l_end, end) } else { (rise_end, peak) };
    let full_turn = 2.0 * std::f64::consts::PI;
    let closes = full_turn / k.abs();
    let touch = (closes <= l_end).then_some((closes, Contact::FullTurn(full_turn.copysign(k))));
    if gap <= 0.0 {
        return (Some(0.0), maximum, 0, touch);
    }
    if peak < gap {
        return (None, maximum, 0, touch);
    }
    let crossing = match model.strip.feed_side {
        FeedSide::Tip => (1.0 - k * gap).acos() / k,
        FeedSide::Clamp => {
            let settings =
                RootSettings { x_tolerance: 1e-15 * rise_end, f_tolerance: 1e-16 * gap, max_iterations: 200 };
            let root = bracketed_root(|l| Ok::<f64, ()>(tip(l)), (0.0, 0.0), (rise_end, peak), gap, settings);
            root.map(|o| o.x).unwrap_or(rise_end)
        }
    };
    (Some(crossing.min(rise_end)), maximum, 0, touch)
}

/// Events of a loaded strip: sampled in wetted length, refined by the event finders.
fn sampled_events(model: &ReducedModel, gap: f64, l_end: f64) -> Result<Located, Status> {
    let time = |l: f64| model.time_at_wetted_length(l);
    let tip = |l: f64| model.travel(l).map(|t| t.tip).map_err(|e| static_status(e, time(l)));
    let mut samples = Vec::with_capacity(EVENT_SAMPLES + 1);
    let mut touch = None;
    for i in 0..=EVENT_SAMPLES {
        let l = l_end * i as f64 / EVENT_SAMPLES as f64;
        // One shape gives the tip and the contact.
        let shape = model.shape(l).map_err(|e| static_status(e, time(l)))?;
        samples.push((l, shape.pose_at(model.strip.length).z));
        if let (None, Some(found)) = (touch, contact::self_contact(&shape.pieces)) {
            touch = Some(first_contact(model, samples.iter().rev().nth(1).map_or(0.0, |s| s.0), (l, found)));
        }
        if l_end == 0.0 {
            break;
        }
    }
    let (crossing, maximum) = events::crossing_and_maximum(tip, &samples, gap, time)?;
    let iterations = (crossing.map_or(0, |c| c.iterations) + maximum.iterations) as u64;
    Ok((crossing.map(|c| c.x), (maximum.x, maximum.value), iterations, touch))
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
