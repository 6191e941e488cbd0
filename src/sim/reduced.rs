//! The reduced valve model, exact within its assumptions (a sharp wetting front, binary
//! saturation): the Lucas–Washburn front on the path, and a strip whose wet part has the
//! Timoshenko curvature at `a = 1` (seed eqs. 9–10). Without gravity the centreline is exact
//! arcs; with gravity the weight moment is taken on the deformed centreline by fixed-point
//! iteration ([`crate::beam::determinate`]).

use crate::beam::determinate::{self, LoadedPiece};
use crate::beam::kinematics::{pose_at, ArcPiece};
use crate::flow::WashburnPath;

use super::events;
use super::result::{SeriesRow, Status};
use super::spec::{FeedSide, ValveSpec};

/// Bending properties of the strip in one state (dry or fully wet).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StripState {
    /// Stress-free curvature, 1/m.
    pub eigencurvature: f64,
    /// Bending rigidity, N·m².
    pub rigidity: f64,
    /// Load per length toward the tape, N/m.
    pub load_per_length: f64,
}

/// Travel of the two reported points, m, toward the tape side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Travel {
    /// The tip.
    pub tip: f64,
    /// The strip point at the wetting front.
    pub front_point: f64,
}

/// A shape that could not be computed: the weight iteration did not converge.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeFailure {
    /// Largest rotation change left, rad (the iteration's residual).
    pub residual: f64,
    /// Wetted length at which it failed, m.
    pub wetted_length: f64,
}

/// The reduced model of one valve.
#[derive(Debug, Clone)]
pub struct ReducedModel {
    front: WashburnPath,
    strip_start: f64,
    strip_length: f64,
    feed_side: FeedSide,
    wet: StripState,
    dry: StripState,
    cells: usize,
    /// Shape evaluations done so far.
    pub evaluations: std::cell::Cell<u64>,
}

impl ReducedModel {
    /// Build the model of `spec`.
    pub fn new(spec: &ValveSpec) -> Self {
        let state = |a: f64| {
            let section = spec.laminate.section_at(a);
            StripState {
                eigencurvature: section.eigencurvature,
                rigidity: section.bending_rigidity,
                load_per_length: spec.laminate.mass_per_length(a) * spec.gravity.acceleration(),
            }
        };
        ReducedModel {
            front: WashburnPath::new(&spec.path, spec.inlet_pressure),
            strip_start: spec.path.strip_start(),
            strip_length: spec.strip_length,
            feed_side: spec.feed_side,
            wet: state(1.0),
            dry: state(0.0),
            cells: spec.cells.max(1),
            evaluations: std::cell::Cell::new(0),
        }
    }

    /// The closed-form front model.
    pub fn front(&self) -> &WashburnPath {
        &self.front
    }

    /// The fully wet strip state.
    pub fn wet_state(&self) -> StripState {
        self.wet
    }

    /// Wetted strip length at time `t`, m.
    pub fn wetted_length(&self, t: f64) -> f64 {
        (self.front.position_at(t) - self.strip_start).clamp(0.0, self.strip_length)
    }

    /// Time at which the strip's wetted length reaches `l`, s.
    pub fn time_at_wetted_length(&self, l: f64) -> f64 {
        self.front.time_at(self.strip_start + l.clamp(0.0, self.strip_length))
    }

    /// Arc length from the clamp of the wetting front, for wetted length `l`, m.
    pub fn front_arc_position(&self, l: f64) -> f64 {
        match self.feed_side {
            FeedSide::Clamp => l,
            FeedSide::Tip => self.strip_length - l,
        }
    }

    /// Centreline pieces for wetted length `l`.
    pub fn shape(&self, l: f64) -> Result<Vec<ArcPiece>, ShapeFailure> {
        self.evaluations.set(self.evaluations.get() + 1);
        let l = l.clamp(0.0, self.strip_length);
        let dry = self.strip_length - l;
        let (first, second) = match self.feed_side {
            FeedSide::Clamp => ((l, self.wet), (dry, self.dry)),
            FeedSide::Tip => ((dry, self.dry), (l, self.wet)),
        };
        if self.wet.load_per_length == 0.0 && self.dry.load_per_length == 0.0 {
            return Ok(vec![
                ArcPiece { length: first.0, curvature: first.1.eigencurvature },
                ArcPiece { length: second.0, curvature: second.1.eigencurvature },
            ]);
        }
        // Uniform cells, split at the front so each piece has one state.
        let h = self.strip_length / self.cells as f64;
        let mut loaded = Vec::with_capacity(self.cells + 1);
        for i in 0..self.cells {
            let (a, b) = (i as f64 * h, (i + 1) as f64 * h);
            for (lo, hi, state) in [(a, b.min(first.0), first.1), (a.max(first.0), b, second.1)] {
                if hi > lo {
                    loaded.push(LoadedPiece {
                        length: hi - lo,
                        eigencurvature: state.eigencurvature,
                        rigidity: state.rigidity,
                        load_per_length: state.load_per_length,
                    });
                }
            }
        }
        let solved = determinate::solve(&loaded);
        if !solved.converged {
            return Err(ShapeFailure { residual: solved.residual, wetted_length: l });
        }
        Ok(solved.pieces)
    }

    /// Travel of the tip and of the front point at wetted length `l`.
    pub fn travel(&self, l: f64) -> Result<Travel, ShapeFailure> {
        let pieces = self.shape(l)?;
        Ok(Travel {
            tip: pose_at(&pieces, self.strip_length).z,
            front_point: pose_at(&pieces, self.front_arc_position(l)).z,
        })
    }

    /// The series sample at time `t`.
    pub fn sample(&self, t: f64) -> Result<SeriesRow, ShapeFailure> {
        let l = self.wetted_length(t);
        let travel = self.travel(l)?;
        Ok(SeriesRow {
            time: t,
            front_position: self.front.position_at(t),
            wetted_length: l,
            tip_travel: travel.tip,
            front_point_travel: travel.front_point,
        })
    }
}

/// Events of the reduced model up to `t_end`.
#[derive(Debug, Clone, PartialEq)]
pub struct ReducedEvents {
    /// Status: ok, or not converged (weight iteration).
    pub status: Status,
    /// First time the tip travel reaches the gap, s.
    pub actuation_time: Option<f64>,
    /// Largest tip travel up to `t_end`, m.
    pub tip_travel_max: f64,
    /// Time the whole path is wet, if by `t_end`, s.
    pub full_wet_time: Option<f64>,
}

/// Samples per strip used to bracket events in wetted length (at least this many, or the
/// cell count if larger).
pub const EVENT_SAMPLES: usize = 512;

/// Samples used instead when gravity is on, where every sample is an iterative solve; the
/// travel curve is as smooth, and the crossing and maximum are still refined to tolerance.
pub const EVENT_SAMPLES_GRAVITY: usize = 128;

/// Actuation time, maximum travel and full-wetting time of `model` up to `t_end`.
///
/// The tip travel is a function of the wetted length alone, which grows monotonically in
/// time, so events are found in wetted length and mapped to time by the exact front formula.
pub fn events(model: &ReducedModel, gap: f64, t_end: f64) -> ReducedEvents {
    let l_end = model.wetted_length(t_end);
    let loaded = model.wet.load_per_length != 0.0 || model.dry.load_per_length != 0.0;
    let samples = if loaded { EVENT_SAMPLES_GRAVITY } else { EVENT_SAMPLES.max(model.cells) };
    let tip = |l: f64| model.travel(l).map(|t| t.tip);
    let full_wet = model.front.full_wet_time();
    let full_wet_time = (full_wet <= t_end).then_some(full_wet);
    let failed = |e: ShapeFailure| ReducedEvents {
        status: Status::NotConverged {
            what: "weight-moment fixed point".into(),
            residual: e.residual,
            time: model.time_at_wetted_length(e.wetted_length),
        },
        actuation_time: None,
        tip_travel_max: f64::NAN,
        full_wet_time,
    };
    let crossing = match events::first_crossing(tip, l_end, samples, gap) {
        Ok(c) => c,
        Err(e) => return failed(e),
    };
    let tip_travel_max = match events::maximum(tip, l_end, samples) {
        Ok(m) => m,
        Err(e) => return failed(e),
    };
    // A strip that already touches at zero wetted length (sag under gravity) closes at t = 0.
    let actuation_time = crossing.map(|l| if l == 0.0 { 0.0 } else { model.time_at_wetted_length(l).min(t_end) });
    ReducedEvents { status: Status::Ok, actuation_time, tip_travel_max, full_wet_time }
}
