//! The full model with a quasi-static strip: HSMAC flow, and after the flow steps the strip's
//! shape from [`crate::beam::statics`] (the wet and dry sections, the dead loads and the
//! fluid-conveying compression of the flux through the strip).
//!
//! Work a scene does not need is skipped: the beam is solved when the wetted length has moved
//! by [`RESOLVE_FRACTION`] of the strip (never while the front is still in the channels), and
//! at the run's start and end. Events are refined from those samples by exact solves at the
//! flow state interpolated in time, so the skipping costs no accuracy: the actuation by a
//! bracketed root, the maximum by golden section around every local maximum of the samples,
//! the run's end included.

use std::cell::Cell;

use crate::beam::profile::StripProfile;
use crate::beam::statics::{StaticShape, StaticSolver};
use crate::flow::hsmac::HsmacSolver;
use crate::flow::run::{run_flow, FlowRun, Proceed};

use super::coupled::{self, CoupledOptions, CoupledRun, RESOLVE_FRACTION};
use super::events;
use super::frames;
use super::record::with_time;
use super::reduced::{static_status, Travel};
use super::result::{BeamModel, Status};
use super::spec::ValveSpec;
use super::strip::StripModel;

/// The strip's quasi-static travel at any flow state, counting its solves.
struct Beam<'a> {
    strip: &'a StripModel,
    statics: StaticSolver,
    solves: Cell<u64>,
}

impl Beam<'_> {
    fn shape(&self, l: f64, flux: f64, time: f64) -> Result<(StripProfile, StaticShape), Status> {
        self.solves.set(self.solves.get() + 1);
        let profile = self.strip.profile(l, flux);
        let shape = self.statics.solve(&profile).map_err(|e| static_status(e, time))?;
        Ok((profile, shape))
    }

    fn travel(&self, l: f64, flux: f64, time: f64) -> Result<Travel, Status> {
        let (_, shape) = self.shape(l, flux, time)?;
        Ok(self.strip.travel_of(shape.pose_at(self.strip.length), shape.pose_at(self.strip.front_arc(l)).z))
    }

    fn at(&self, spec: &ValveSpec, flow: &FlowRun, t: f64) -> Result<Travel, Status> {
        self.travel(coupled::wetted(spec, flow.position_at(t)), flow.front_flux_at(t), t)
    }
}

/// Run the full model of `spec` with a quasi-static strip.
pub fn run(spec: &ValveSpec, strip: &StripModel, options: &CoupledOptions) -> CoupledRun {
    let beam = Beam { strip, statics: StaticSolver::new(spec.beam_nodes), solves: Cell::new(0) };
    let mut samples: Vec<(f64, Travel)> = Vec::new();
    let mut last_l = f64::NEG_INFINITY;
    let resolve = RESOLVE_FRACTION * spec.strip_length;
    let mut observer = |solver: &HsmacSolver| -> Result<Proceed, Status> {
        let l = coupled::wetted(spec, solver.front_position());
        if !(samples.is_empty() || (l - last_l).abs() >= resolve || solver.is_full()) {
            return Ok(Proceed::Continue);
        }
        let travel = beam.travel(l, solver.front_flux(), solver.time())?;
        samples.push((solver.time(), travel));
        last_l = l;
        let stop = options.stop_at_actuation && travel.tip >= spec.gap;
        Ok(if stop { Proceed::Stop } else { Proceed::Continue })
    };
    let grid = coupled::flow_grid(spec);
    let (flow, end) = run_flow(coupled::flow_inputs(spec, &grid, &options.field_times), &mut observer);
    let mut status = coupled::flow_status(end);
    let mut result = CoupledRun::new(flow, Status::Ok, BeamModel::FdmQuasiStatic);
    if status.is_ok() {
        status = events_of(spec, &beam, &mut samples, options, &mut result).err().unwrap_or(Status::Ok);
    }
    if status.is_ok() {
        status = series(spec, &beam, options, &mut result).err().unwrap_or(Status::Ok);
    }
    if status.is_ok() {
        status = frames_of(spec, &beam, options, &mut result).err().unwrap_or(Status::Ok);
    }
    result.status = status;
    result.beam_solves = beam.solves.get();
    result
}

/// The actuation and the maximum travel (the facing corner's, and the mid-plane's) from the
/// samples, the run's end included.
fn events_of(
    spec: &ValveSpec,
    beam: &Beam,
    samples: &mut Vec<(f64, Travel)>,
    options: &CoupledOptions,
    result: &mut CoupledRun,
) -> Result<(), Status> {
    let flow = &result.flow;
    let end = flow.end_time();
    if samples.last().is_some_and(|s| s.0 < end) {
        samples.push((end, beam.at(spec, flow, end)?));
    }
    let tip = |t: f64| beam.at(spec, flow, t).map(|tr| tr.tip);
    let midplane = |t: f64| beam.at(spec, flow, t).map(|tr| tr.midplane);
    let corners: Vec<(f64, f64)> = samples.iter().map(|(t, tr)| (*t, tr.tip)).collect();
    let (crossing, mut maximum) = events::crossing_and_maximum(tip, &corners, spec.gap, |t| t)?;
    result.actuation_time = crossing.map(|c| c.x);
    result.stopped_at_actuation = options.stop_at_actuation && crossing.is_some();
    if result.stopped_at_actuation {
        // The maximum up to actuation: the samples end where the tip first reached the gap.
        let t_act = crossing.map_or(end, |c| c.x);
        samples.retain(|s| s.0 < t_act);
        samples.push((t_act, Travel { tip: spec.gap, ..beam.at(spec, flow, t_act)? }));
        let corners: Vec<(f64, f64)> = samples.iter().map(|(t, tr)| (*t, tr.tip)).collect();
        maximum = events::maximum(tip, &corners, |t| t)?;
    }
    let mids: Vec<(f64, f64)> = samples.iter().map(|(t, tr)| (*t, tr.midplane)).collect();
    let midplane_max = events::maximum(midplane, &mids, |t| t)?;
    result.tip_travel_max = maximum.value;
    result.midplane_travel_max = midplane_max.value;
    result.event_iterations =
        (crossing.map_or(0, |c| c.iterations) + maximum.iterations + midplane_max.iterations) as u64;
    Ok(())
}

/// The series rows at the requested times, from exact solves at the interpolated flow states.
fn series(spec: &ValveSpec, beam: &Beam, options: &CoupledOptions, result: &mut CoupledRun) -> Result<(), Status> {
    let end = horizon(spec, result);
    for &t in options.series_times.iter().filter(|t| **t <= end) {
        let travel = beam.at(spec, &result.flow, t)?;
        result.series.push(coupled::series_row(spec, &result.flow, t, travel));
    }
    Ok(())
}

/// The strip frames at the requested times (and at actuation), from exact solves.
fn frames_of(spec: &ValveSpec, beam: &Beam, options: &CoupledOptions, result: &mut CoupledRun) -> Result<(), Status> {
    let times = with_time(&options.frame_times, result.actuation_time.filter(|_| options.frame_at_actuation));
    let (flow, end) = (&result.flow, horizon(spec, result));
    for &t in times.iter().filter(|t| **t <= end) {
        let l = coupled::wetted(spec, flow.position_at(t));
        let (profile, shape) = beam.shape(l, flow.front_flux_at(t), t)?;
        let saturation = |s: f64| coupled::strip_saturation(spec, flow, t, s);
        result.frames.push(frames::frame(&spec.laminate, &profile, &shape.pieces, spec.beam_nodes, (t, l), saturation));
    }
    Ok(())
}

/// The last time the run's records reach: `t_end` when the flow ran to its end (a full path
/// stays full and still: its state holds), the flow's end when the run stopped at actuation.
fn horizon(spec: &ValveSpec, result: &CoupledRun) -> f64 {
    if result.stopped_at_actuation {
        result.flow.end_time()
    } else {
        spec.t_end
    }
}
