//! Valve simulation: the model choice, the reduced and full models, events, and typed results
//! with status.
//!
//! A run has two stages. [`plan`] solves the reduced model (microseconds), estimates from its
//! events what it neglects, chooses the models once ([`choice`]) and estimates the work
//! ([`budget`]); a run over the budget is refused there, before any solving. [`Plan::run`]
//! then runs the chosen model (reusing the reduced model's answer when that is the choice) and
//! records what the [`Request`] asks for. [`run`] does both with no request.

pub mod arc_modal;
pub mod budget;
pub mod choice;
pub mod coupled;
pub mod dynamic;
pub mod events;
mod forcing;
pub mod frames;
pub mod head;
mod linear_step;
mod loaded_events;
mod modal_step;
mod modal_table;
pub mod permeability;
pub mod quasi_static;
pub mod record;
pub mod reduced;
pub mod result;
pub mod richards_strip;
pub mod sample;
mod settling;
pub mod spec;
pub mod step_control;
pub mod strip;
mod travel_events;

use std::time::Instant;

use crate::flow::fields::exact_snapshot;

pub use budget::BudgetExceeded;
pub use choice::ModelChoice;
pub use record::{Recording, Request};
pub use reduced::ReducedModel;
pub use result::{BeamModel, Counters, FlowModel, RunResult, SeriesRow, Status, Warning};
pub use spec::{BeamMode, ClosingPoint, FeedSide, Fidelity, Gravity, ValveSpec};

/// Options of a run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunOptions {
    /// Stop the full model at actuation: the maximum travel is then the largest up to
    /// actuation (the reduced model answers both in closed form and ignores this).
    pub stop_at_actuation: bool,
    /// What to record besides the result.
    pub request: Request,
}

/// A run that has been planned: its model choice and work estimate, and the reduced model's
/// answer.
#[derive(Debug, Clone)]
pub struct Plan<'a> {
    spec: &'a ValveSpec,
    /// The model choice.
    pub choice: ModelChoice,
    /// Estimated work, node-steps.
    pub work: f64,
    model: ReducedModel,
    events: reduced::ReducedEvents,
    started: Instant,
}

/// Plan the run of `spec` with `options`: choose the models and check the work and output
/// budgets.
pub fn plan<'a>(spec: &'a ValveSpec, options: &RunOptions) -> Result<Plan<'a>, BudgetExceeded> {
    let started = Instant::now();
    let model = ReducedModel::new(spec);
    let events = reduced::events(&model, spec.gap, spec.t_end);
    let estimates = choice::estimates(spec, &model, &events);
    let mut choice = choice::choose(spec, estimates);
    if let Some(w) = front_warning(spec, &model) {
        choice.warnings.push(w);
    }
    if let Some(w) = events.self_contact.as_ref().map(contact_warning) {
        choice.warnings.push(w);
    }
    if let Some(w) = permeability::warning(spec, &events, model.front()) {
        choice.warnings.push(w);
    }
    let output = budget::OutputSize {
        series_samples: options.request.series_times.len(),
        field_times: options.request.field_times.len(),
        frames: options.request.frame_times.len() + usize::from(options.request.frame_at_actuation),
    };
    let work = budget::check(spec, &choice, model.is_loaded(), output)?;
    Ok(Plan { spec, choice, work, model, events, started })
}

/// A warning when the front stops before the end of the path.
fn front_warning(spec: &ValveSpec, model: &ReducedModel) -> Option<Warning> {
    let front = model.front();
    if !front.stalls() {
        return None;
    }
    let strip_start = spec.path.strip_start();
    let reach = front.stall_reach();
    let evaporates = spec.path.segments.iter().any(|s| s.evaporation > 0.0);
    let why = if evaporates { "evaporation balances the wicking, or " } else { "" };
    let message = if reach <= strip_start && (strip_start > 0.0 || reach == 0.0) {
        format!(
            "the front stops at {:.3} mm along the path and never reaches the strip ({why}the drive P_c + P_in - rho g H falls to zero)",
            reach * 1e3
        )
    } else {
        format!(
            "the front stops {:.3} mm into the strip ({why}capillary rise height or suction): the strip never wets fully",
            (reach - strip_start) * 1e3
        )
    };
    Some(Warning { code: "front-stalls", message, estimated_error: None })
}

/// `x` to five significant digits, in plain form for ordinary magnitudes (`4.6885`, `1000`).
fn significant(x: f64) -> String {
    let rounded: f64 = format!("{x:.4e}").parse().unwrap_or(x);
    if rounded != 0.0 && (rounded.abs() < 1e-3 || rounded.abs() >= 1e6) {
        format!("{rounded:e}")
    } else {
        format!("{rounded}")
    }
}

/// A warning that the strip touches itself, from the reduced model's quasi-static shape.
fn contact_warning(c: &reduced::SelfContact) -> Warning {
    let how = match c.contact {
        crate::beam::contact::Contact::FullTurn(turn) => {
            format!("the strip's tip turns past a full turn ({turn:.4} rad)")
        }
        crate::beam::contact::Contact::Crossing(a, b) => {
            format!("the strip's centreline crosses itself ({:.3} mm and {:.3} mm from the clamp)", a * 1e3, b * 1e3)
        }
    };
    let message = format!(
        "{how} at t = {:.6e} s (wetted length {:.3} mm): the strip would pass through itself, so the travel after that is not physical (quasi-static reduced shape; the strip's thickness is not counted)",
        c.time,
        c.wetted * 1e3
    );
    Warning { code: "self-contact", message, estimated_error: None }
}

/// Run the simulation of `spec` to `t_end` with the default options. A run over the work
/// budget gives its budget error as a result too, so sweeps never stop on one case.
pub fn run(spec: &ValveSpec) -> Result<RunResult, BudgetExceeded> {
    Ok(plan(spec, &RunOptions::default())?.run(&RunOptions::default()).0)
}

impl Plan<'_> {
    /// Run the planned model, recording what `options` asks for.
    pub fn run(self, options: &RunOptions) -> (RunResult, Recording) {
        let (mut result, recording) = match (self.choice.flow, self.choice.beam) {
            (FlowModel::WashburnExact, BeamModel::ArcModal) => self.run_arc_modal(options),
            (FlowModel::WashburnExact, _) => self.run_reduced(options),
            (FlowModel::Hsmac, _) => self.run_full(options),
        };
        let wetted = match result.flow_model {
            FlowModel::WashburnExact if result.beam_model != BeamModel::ArcModal => self.events.actuation_wetted,
            _ => result.actuation_time.map(|t| self.model.wetted_length(t)),
        };
        let (sample, exhausted) = sample::sample_use(self.spec, &self.model, wetted);
        result.sample = sample;
        result.warnings.extend(exhausted);
        if !result.closes && result.status.is_ok() {
            result.warnings.extend(self.gap_warning());
        }
        result.wall_time = self.started.elapsed().as_secs_f64();
        (result, recording)
    }

    /// `gap-unreachable` when the gap is larger than the largest travel of the quasi-static
    /// strip up to full wetting (the events' own maximum when the strip is wet through by
    /// `t_end`, otherwise the reduced model's over the whole wetting).
    pub fn gap_warning(&self) -> Option<Warning> {
        let wet_through = self.model.wetted_length(self.spec.t_end) >= self.spec.strip_length;
        let reach = if wet_through && self.events.status.is_ok() {
            self.events.tip_travel_max
        } else {
            reduced::full_wetting_travel_max(&self.model).ok()?
        };
        (self.spec.gap > reach).then(|| Warning {
            code: "gap-unreachable",
            message: format!(
                "the gap, {} mm, is larger than the largest tip travel the strip reaches as it wets fully, {} mm (its tip's facing corner; the reduced model's quasi-static strip): it does not close at any t_end",
                significant(self.spec.gap * 1e3),
                significant(reach * 1e3)
            ),
            estimated_error: None,
        })
    }

    fn base(&self) -> RunResult {
        RunResult {
            status: Status::Ok,
            closes: false,
            actuation_time: None,
            tip_travel_max: f64::NAN,
            midplane_travel_max: f64::NAN,
            full_wet_time: None,
            uptake_at_actuation: None,
            curvature_wet: self.model.strip().wet.section.eigencurvature,
            flow_model: self.choice.flow,
            beam_model: self.choice.beam,
            fidelity_reason: self.choice.reason,
            warnings: self.choice.warnings.clone(),
            counters: Counters::default(),
            wall_time: 0.0,
            stopped_at_actuation: false,
            sample: Default::default(),
        }
    }

    fn run_reduced(&self, options: &RunOptions) -> (RunResult, Recording) {
        let (spec, ev) = (self.spec, &self.events);
        let uptake = ev.actuation_wetted.map(|l| spec.path.pore_volume_to(spec.path.strip_start() + l));
        let mut result = RunResult {
            status: ev.status.clone(),
            closes: ev.actuation_time.is_some(),
            actuation_time: ev.actuation_time,
            tip_travel_max: ev.tip_travel_max,
            midplane_travel_max: ev.midplane_travel_max,
            full_wet_time: ev.full_wet_time,
            uptake_at_actuation: uptake,
            ..self.base()
        };
        let mut recording = Recording::default();
        let frame_times = record::with_time(
            &options.request.frame_times,
            ev.actuation_time.filter(|_| options.request.frame_at_actuation),
        );
        for &t in &frame_times {
            match self.reduced_frame(t) {
                Ok(frame) => recording.frames.push(frame),
                Err(status) if result.status.is_ok() => result.status = status,
                Err(_) => {}
            }
        }
        for &t in &options.request.series_times {
            match self.model.sample(t) {
                Ok(row) => recording.series.push(row),
                Err(status) if result.status.is_ok() => result.status = status,
                Err(_) => {}
            }
        }
        if !options.request.field_times.is_empty() {
            let grid = coupled::flow_grid(spec);
            let fluid = (spec.laminate.fluid.viscosity, spec.laminate.fluid.density);
            recording.fields = options
                .request
                .field_times
                .iter()
                .map(|&t| exact_snapshot(&grid, self.model.front(), fluid, spec.inlet_pressure, t))
                .collect();
        }
        result.counters.beam_solves = self.model.evaluations.get();
        result.counters.event_iterations = ev.iterations;
        (result, recording)
    }

    /// The reduced model's strip frame at time `t`.
    fn reduced_frame(&self, t: f64) -> Result<frames::StripFrame, Status> {
        let (spec, strip) = (self.spec, self.model.strip());
        let l = self.model.wetted_length(t);
        let profile = strip.profile(l, 0.0);
        let pieces = if self.model.is_loaded() {
            self.model.shape(l).map_err(|e| reduced::static_status(e, t))?.pieces
        } else {
            profile
                .pieces
                .iter()
                .map(|p| crate::beam::ArcPiece { length: p.length, curvature: p.eigencurvature })
                .collect()
        };
        let wet = |s: f64| strip.is_wet(s, l);
        Ok(frames::frame(
            &spec.laminate,
            &profile,
            &pieces,
            spec.beam_nodes,
            (t, l),
            |s| if wet(s) { 1.0 } else { 0.0 },
        ))
    }

    /// The reduced dynamic strip: the reduced model's records outside the dynamic windows, the
    /// Ritz strip's inside them, and its events.
    fn run_arc_modal(&self, options: &RunOptions) -> (RunResult, Recording) {
        let (mut result, mut recording) = self.run_reduced(options);
        let spec = self.spec;
        let settings = arc_modal::Settings {
            gap: spec.gap,
            t_end: spec.t_end,
            budget: spec.error_budget,
            damping_ratio: spec.damping_ratio,
            stop_at_actuation: options.stop_at_actuation,
            linearised: true,
        };
        // The Ritz strip observes the facing corner through its quasi-static part, which is
        // the reduced model's corner (docs/model.md, "The reduced dynamic strip").
        let mut qs = |l: f64| self.model.travel(l).ok().map(|t| (t.tip, t.front_point));
        let run = arc_modal::run(spec, settings, &mut qs);
        let wetted = |t: f64| self.model.wetted_length(t);
        // The corner's lag behind the mid-plane, quasi-static, where the wetted length is `l`.
        let offset = |l: f64| self.model.travel(l).map_or(0.0, |t| t.midplane - t.tip);
        result.status = if run.status.is_ok() { result.status } else { run.status.clone() };
        result.closes = run.actuation_time.is_some();
        result.actuation_time = run.actuation_time;
        result.tip_travel_max = run.tip_travel_max;
        result.midplane_travel_max = if options.stop_at_actuation && run.actuation_time.is_some() {
            run.tip_travel_max + offset(wetted(run.max_time))
        } else {
            // The quasi-static mid-plane's largest travel, with the corner's dynamic overshoot.
            self.events.midplane_travel_max + (run.tip_travel_max - self.events.tip_travel_max)
        };
        result.uptake_at_actuation =
            run.actuation_time.map(|t| spec.path.pore_volume_to(spec.path.strip_start() + wetted(t)));
        result.stopped_at_actuation = options.stop_at_actuation && run.actuation_time.is_some();
        result.counters.steps = run.steps;
        result.counters.dynamic_steps = run.steps;
        result.counters.rejected_steps = run.rejected;
        result.counters.beam_solves += run.evaluations;
        for row in &mut recording.series {
            if let Some((z, front_point)) = run.travel_at(row.time) {
                let midplane = z + (row.midplane_travel - row.tip_travel);
                (row.tip_travel, row.front_point_travel, row.midplane_travel) = (z, front_point, midplane);
            }
        }
        if !recording.frames.is_empty() || options.request.frame_at_actuation {
            let times = record::with_time(
                &options.request.frame_times,
                run.actuation_time.filter(|_| options.request.frame_at_actuation),
            );
            let ritz = arc_modal::ritz_strip(spec);
            recording.frames = times.iter().filter_map(|&t| self.arc_modal_frame(&run, &ritz, t)).collect();
        }
        (result, recording)
    }

    /// The reduced dynamic strip's frame at `t`: the reduced model's, moved by the Ritz strip's
    /// deviation from its own static state (mode acceleration on the whole centreline).
    fn arc_modal_frame(
        &self,
        run: &arc_modal::ArcModalRun,
        ritz: &crate::beam::ritz::RitzStrip,
        t: f64,
    ) -> Option<frames::StripFrame> {
        let frame = self.reduced_frame(t).ok()?;
        let Some(q) = run.coordinates_at(t) else { return Some(frame) };
        let l = self.model.wetted_length(t);
        let qs = ritz.unloaded_static(l);
        const COUNT: usize = 512;
        let (moved, rest) = (ritz.centreline(l, &q, COUNT), ritz.centreline(l, &qs, COUNT));
        let h = self.spec.strip_length / COUNT as f64;
        let delta = |s: f64| {
            let x = (s / h).clamp(0.0, COUNT as f64);
            let k = (x.floor() as usize).min(COUNT - 1);
            let w = x - k as f64;
            let d = |i: usize, c: usize| moved[i][c] - rest[i][c];
            [1, 2, 3].map(|c| (1.0 - w) * d(k, c) + w * d(k + 1, c))
        };
        let dq = q - qs;
        let profile = self.model.strip().profile(l, 0.0);
        Some(frames::deviated(frame, &self.spec.laminate, &profile, delta, |s| ritz.curvature_of(l, &dq, s)))
    }

    fn run_full(&self, options: &RunOptions) -> (RunResult, Recording) {
        let spec = self.spec;
        let coupled_options = coupled::CoupledOptions {
            stop_at_actuation: options.stop_at_actuation,
            series_times: options.request.series_times.clone(),
            field_times: options.request.field_times.clone(),
            frame_times: options.request.frame_times.clone(),
            frame_at_actuation: options.request.frame_at_actuation,
        };
        let strip = strip::StripModel::new(spec);
        let (run, dynamic_steps) = match self.choice.beam {
            BeamModel::FdmDynamic => dynamic::run(spec, &strip, &coupled_options),
            _ => (quasi_static::run(spec, &strip, &coupled_options), dynamic::StepCounts::default()),
        };
        let counters = Counters {
            steps: run.flow.counters.steps,
            pressure_iterations: run.flow.counters.sweeps,
            pressure_corrections: run.flow.counters.corrections,
            max_divergence: run.flow.counters.max_divergence,
            beam_solves: run.beam_solves + self.model.evaluations.get(),
            event_iterations: run.event_iterations,
            dynamic_steps: dynamic_steps.accepted,
            rejected_steps: dynamic_steps.rejected,
        };
        let result = RunResult {
            status: run.status.clone(),
            closes: run.actuation_time.is_some(),
            actuation_time: run.actuation_time,
            tip_travel_max: run.tip_travel_max,
            midplane_travel_max: run.midplane_travel_max,
            full_wet_time: run.flow.full_wet_time,
            uptake_at_actuation: run.actuation_time.map(|t| run.flow.volume_at(t)),
            beam_model: run.beam_model,
            counters,
            stopped_at_actuation: run.stopped_at_actuation,
            ..self.base()
        };
        let recording = Recording { series: run.series, fields: run.flow.snapshots, frames: run.frames };
        (result, recording)
    }
}
