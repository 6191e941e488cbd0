//! The coupled HSMAC–FDM model (`fidelity = "full"`): at every flow step the saturation
//! field gives the strip's stress-free curvature, rigidity, mass and loads; the
//! finite-difference beam gives the shape; events are found between steps and refined.
//!
//! Work a scene does not need is skipped: the beam is re-solved only when the wetted length has
//! moved by more than [`CoupledOptions::resolve_length`] (and never while the front is still in
//! the channels); events are refined by exact solves at interpolated flow states, so the
//! skipping costs no accuracy in the actuation time.

use crate::beam::dynamics::{damping_per_mass, Newmark};
use crate::beam::fdm::{self, BeamSolution, NodalBeam, ProfilePiece, SolveTerms, StripProfile, StripShape};
use crate::beam::stability;
use crate::flow::hsmac::{HsmacSettings, HsmacSolver};

use super::hsmac_run::{self, FlowRun, Proceed};
use super::result::{BeamModel, SeriesRow, Status};
use super::spec::{FeedSide, ValveSpec};

/// Properties of the strip in one saturation state.
#[derive(Debug, Clone, Copy, PartialEq)]
struct StateProps {
    eigencurvature: f64,
    rigidity: f64,
    mass: f64,
    liquid_mass: f64,
}

/// Tolerance on the tip pose change of the weight-moment iteration, relative to the length.
pub const GRAVITY_TOLERANCE: f64 = 1e-12;
/// Iteration limit of the weight-moment iteration.
pub const GRAVITY_MAX_ITERATIONS: usize = 200;

/// Options of a coupled run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoupledOptions {
    /// Re-solve the beam when the wetted length moved by more than this, m.
    pub resolve_length: f64,
    /// Stop at actuation (the maximum travel is then the largest up to actuation).
    pub stop_at_actuation: bool,
    /// Record every beam state for a time series.
    pub record: bool,
}

/// The strip as a finite-difference beam whose properties follow the wetting front.
#[derive(Debug, Clone)]
pub struct CoupledStrip {
    wet: StateProps,
    dry: StateProps,
    length: f64,
    feed_side: FeedSide,
    nodes: usize,
    gravity: f64,
    axial_tension: f64,
    dynamic_pressure_scale: f64,
    porosity: f64,
    strip_area: f64,
    unloaded_sign: i8,
    /// Beam solves so far.
    pub solves: std::cell::Cell<u64>,
}

/// Tip and front-point travel of one beam state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamTravel {
    /// Tip travel toward the tape, m.
    pub tip: f64,
    /// Travel of the point at the front, m.
    pub front_point: f64,
}

/// The first bending frequency of the fully wet strip of `spec`, rad/s.
pub fn wet_first_frequency(spec: &ValveSpec) -> f64 {
    let lam = &spec.laminate;
    crate::analytic::cantilever_first_frequency(
        lam.section_at(1.0).bending_rigidity,
        lam.mass_per_length(1.0),
        spec.strip_length,
    )
}

impl CoupledStrip {
    /// The coupled strip of `spec`.
    pub fn new(spec: &ValveSpec) -> Self {
        let lam = &spec.laminate;
        let state = |a: f64| {
            let s = lam.section_at(a);
            StateProps {
                eigencurvature: s.eigencurvature,
                rigidity: s.bending_rigidity,
                mass: lam.mass_per_length(a),
                liquid_mass: lam.liquid_mass_per_length(a),
            }
        };
        let mut strip = CoupledStrip {
            wet: state(1.0),
            dry: state(0.0),
            length: spec.strip_length,
            feed_side: spec.feed_side,
            nodes: spec.cells.max(3),
            gravity: spec.gravity.acceleration(),
            axial_tension: spec.axial_tension,
            dynamic_pressure_scale: spec.dynamic_pressure_scale,
            porosity: lam.paper.porosity,
            strip_area: lam.width * lam.paper.thickness,
            unloaded_sign: 1,
            solves: std::cell::Cell::new(0),
        };
        let unloaded = strip.nodal(&strip.profile_with(strip.length, 0.0, 0.0));
        strip.unloaded_sign = fdm::solve(&unloaded, &SolveTerms::default()).map(|s| s.info.det_sign).unwrap_or(1);
        strip
    }

    /// The first bending frequency of the fully wet strip, rad/s.
    pub fn first_frequency(&self) -> f64 {
        crate::analytic::cantilever_first_frequency(self.wet.rigidity, self.wet.mass, self.length)
    }

    /// The profile at wetted length `wetted` with volume flux `flux` through the strip.
    pub fn profile(&self, wetted: f64, flux: f64) -> StripProfile {
        let velocity = flux / self.strip_area / self.porosity; // interstitial
        self.profile_with(wetted, velocity, self.axial_tension)
    }

    fn profile_with(&self, wetted: f64, velocity: f64, tension: f64) -> StripProfile {
        let l = wetted.clamp(0.0, self.length);
        let piece = |len: f64, s: StateProps, wet: bool| ProfilePiece {
            length: len,
            eigencurvature: s.eigencurvature,
            rigidity: s.rigidity,
            mass: s.mass,
            load: s.mass * self.gravity,
            compression: if wet { self.dynamic_pressure_scale * s.liquid_mass * velocity * velocity } else { 0.0 }
                - tension,
        };
        let (wet, dry) = (piece(l, self.wet, true), piece(self.length - l, self.dry, false));
        let pieces = match self.feed_side {
            FeedSide::Clamp => [wet, dry],
            FeedSide::Tip => [dry, wet],
        };
        StripProfile { pieces: pieces.into_iter().filter(|p| p.length > 0.0).collect() }
    }

    fn nodal(&self, profile: &StripProfile) -> NodalBeam {
        NodalBeam::new(profile, self.nodes)
    }

    /// Arc length of the front point for wetted length `l`.
    pub fn front_arc(&self, l: f64) -> f64 {
        match self.feed_side {
            FeedSide::Clamp => l,
            FeedSide::Tip => self.length - l,
        }
    }

    fn checked(&self, beam: &NodalBeam, terms: &SolveTerms, time: f64) -> Result<BeamSolution, Status> {
        self.solves.set(self.solves.get() + 1);
        let sol = fdm::solve(beam, terms).map_err(|e| Status::NotConverged {
            what: format!("beam factorisation (zero pivot at row {})", e.row),
            residual: f64::NAN,
            time,
        })?;
        stability::check(beam, &sol.info, self.unloaded_sign).map_err(|b| Status::Unstable {
            load: b.load,
            critical: b.critical,
            time,
        })?;
        Ok(sol)
    }

    /// Quasi-static shape of `profile`, with the weight moment taken on the deformed
    /// centreline when gravity is on.
    pub fn static_shape(&self, profile: &StripProfile, time: f64) -> Result<StripShape, Status> {
        self.static_solution(profile, time).map(|(_, shape)| shape)
    }

    /// The quasi-static solution and shape of `profile` (weight moment iterated to tolerance).
    pub fn static_solution(&self, profile: &StripProfile, time: f64) -> Result<(BeamSolution, StripShape), Status> {
        let beam = self.nodal(profile);
        let mut sol = self.checked(&beam, &SolveTerms::default(), time)?;
        let mut shape = StripShape::new(profile, &beam, &sol);
        if self.gravity == 0.0 {
            return Ok((sol, shape));
        }
        let mut tip = shape.pose_at(self.length);
        for _ in 0..GRAVITY_MAX_ITERATIONS {
            let moment = fdm::weight_moment(profile, &beam, &shape);
            sol = self.checked(&beam, &SolveTerms { external_moment: Some(moment), ..SolveTerms::default() }, time)?;
            shape = StripShape::new(profile, &beam, &sol);
            let next = shape.pose_at(self.length);
            let change = (next.x - tip.x).hypot(next.z - tip.z);
            tip = next;
            if change <= GRAVITY_TOLERANCE * self.length {
                return Ok((sol, shape));
            }
        }
        Err(Status::NotConverged { what: "weight moment on the deformed centreline".into(), residual: f64::NAN, time })
    }

    /// Quasi-static travel at wetted length `l` and strip flux `flux`.
    pub fn travel(&self, l: f64, flux: f64, time: f64) -> Result<BeamTravel, Status> {
        let shape = self.static_shape(&self.profile(l, flux), time)?;
        Ok(BeamTravel { tip: shape.pose_at(self.length).z, front_point: shape.pose_at(self.front_arc(l)).z })
    }
}

/// A beam state sampled during the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamSample {
    /// Time, s.
    pub time: f64,
    /// Wetted strip length, m.
    pub wetted: f64,
    /// Travel.
    pub travel: BeamTravel,
}

/// The outcome of a coupled run.
#[derive(Debug, Clone)]
pub struct CoupledRun {
    /// The flow.
    pub flow: FlowRun,
    /// How the run ended (flow or beam failure).
    pub status: Status,
    /// Beam model used.
    pub beam_model: BeamModel,
    /// First time the tip travel reached the gap, s.
    pub actuation_time: Option<f64>,
    /// Largest tip travel, m.
    pub tip_travel_max: f64,
    /// Beam samples (every solve when recording; otherwise the solves of the event search).
    pub samples: Vec<BeamSample>,
    /// Beam solves.
    pub beam_solves: u64,
}

/// Whether the dynamic beam is needed: the strip wets within `DYNAMIC_RATIO` first bending
/// periods (otherwise inertia of the strip is negligible and the beam is quasi-static).
pub const DYNAMIC_RATIO: f64 = 100.0;

/// Which beam mode `spec` needs, with the reason.
pub fn beam_mode(spec: &ValveSpec) -> (BeamModel, String) {
    let period = 2.0 * std::f64::consts::PI / wet_first_frequency(spec);
    let front = crate::flow::WashburnPath::new(&spec.path, spec.inlet_pressure);
    let wetting = front.full_wet_time() - front.time_at(spec.path.strip_start());
    if wetting < DYNAMIC_RATIO * period {
        (
            BeamModel::FdmDynamic,
            format!("strip wets in {wetting:.3e} s, within {DYNAMIC_RATIO} bending periods of {period:.3e} s"),
        )
    } else {
        (
            BeamModel::FdmQuasiStatic,
            format!("strip wets in {wetting:.3e} s, far longer than its bending period {period:.3e} s"),
        )
    }
}

/// Wetted strip length for a front at path position `front`.
fn wetted(spec: &ValveSpec, front: f64) -> f64 {
    (front - spec.path.strip_start()).clamp(0.0, spec.strip_length)
}

/// Run the coupled model of `spec` in `mode`.
pub fn run(spec: &ValveSpec, mode: BeamModel, options: CoupledOptions) -> CoupledRun {
    let strip = CoupledStrip::new(spec);
    match mode {
        BeamModel::FdmDynamic => run_dynamic(spec, &strip, options),
        _ => run_quasi_static(spec, &strip, options),
    }
}

fn run_quasi_static(spec: &ValveSpec, strip: &CoupledStrip, options: CoupledOptions) -> CoupledRun {
    let mut samples: Vec<BeamSample> = Vec::new();
    let mut last_l = f64::NEG_INFINITY;
    let mut observer = |solver: &HsmacSolver| -> hsmac_run::Observed {
        let l = wetted(spec, solver.front_position());
        let needed = samples.is_empty() || (l - last_l).abs() >= options.resolve_length || solver.is_full();
        if !needed {
            return Ok(Proceed::Continue);
        }
        let travel = strip.travel(l, solver.front_flux(), solver.time())?;
        samples.push(BeamSample { time: solver.time(), wetted: l, travel });
        last_l = l;
        if travel.tip >= spec.gap && options.stop_at_actuation {
            return Ok(Proceed::Stop);
        }
        Ok(Proceed::Continue)
    };
    let flow = hsmac_run::run_flow_observed(spec, spec.hsmac, &[], &mut observer);
    let mut status = flow.status.clone();
    let at = |t: f64| -> Result<BeamTravel, Status> {
        strip.travel(wetted(spec, flow.position_at(t)), flow.front_flux_at(t), t)
    };
    // Actuation: the first sampled crossing, refined by regula falsi in time to 1e-9 relative.
    let mut actuation_time = None;
    if status.is_ok() {
        if let Some(k) = samples.iter().position(|s| s.travel.tip >= spec.gap) {
            if k == 0 {
                actuation_time = Some(samples[0].time);
            } else {
                let (a, b) = (&samples[k - 1], &samples[k]);
                let refined = super::events::refine_crossing(
                    |t| at(t).map(|tr| tr.tip),
                    (a.time, a.travel.tip),
                    (b.time, b.travel.tip),
                    spec.gap,
                    1e-9 * b.time,
                );
                match refined {
                    Ok(t) => actuation_time = Some(t),
                    Err(s) => status = s,
                }
            }
        }
    }
    // Maximum: the best sample, refined by golden section between its neighbours.
    let mut tip_travel_max = samples.iter().map(|s| s.travel.tip).fold(f64::NEG_INFINITY, f64::max);
    if let Some(k) = samples.iter().position(|s| s.travel.tip == tip_travel_max) {
        let (a, b) = (samples[k.saturating_sub(1)].time, samples[(k + 1).min(samples.len() - 1)].time);
        if b > a && status.is_ok() {
            if let Ok(m) = super::events::maximum(|x| at(a + x).map(|t| t.tip), b - a, 8) {
                tip_travel_max = tip_travel_max.max(m);
            }
        }
    }
    if !options.record {
        samples.retain(|_| false);
    }
    CoupledRun {
        flow,
        status,
        beam_model: BeamModel::FdmQuasiStatic,
        actuation_time,
        tip_travel_max,
        samples,
        beam_solves: strip.solves.get(),
    }
}

/// The dynamic beam's state and the events seen so far.
struct DynamicTracker<'a> {
    strip: &'a CoupledStrip,
    gap: f64,
    record: bool,
    newmark: Newmark,
    actuation_time: Option<f64>,
    tip_travel_max: f64,
    last: Option<(f64, f64)>,
    samples: Vec<BeamSample>,
    /// Shape of the previous step, on which the weight moment of the next is taken.
    shape: StripShape,
}

impl DynamicTracker<'_> {
    /// One Newmark step to time `t` with wetted length `l` and strip flux `flux`.
    fn step(&mut self, t: f64, l: f64, flux: f64) -> Result<(), Status> {
        let strip = self.strip;
        if strip.solves.get() >= MAX_NEWMARK_STEPS {
            return Err(Status::NotConverged {
                what: format!("dynamic beam step budget ({MAX_NEWMARK_STEPS} steps)"),
                residual: f64::NAN,
                time: t,
            });
        }
        let profile = strip.profile(l, flux);
        let beam = NodalBeam::new(&profile, strip.nodes);
        strip.solves.set(strip.solves.get() + 1);
        // The weight moment is taken on the previous step's centreline (lagged one step of
        // 1/40 period; the quasi-static mode iterates it to convergence instead).
        let terms = if strip.gravity != 0.0 {
            SolveTerms {
                external_moment: Some(fdm::weight_moment(&profile, &beam, &self.shape)),
                ..SolveTerms::default()
            }
        } else {
            SolveTerms::default()
        };
        let sol = self.newmark.step(&beam, &terms).map_err(|e| Status::NotConverged {
            what: format!("beam factorisation (zero pivot at row {})", e.row),
            residual: f64::NAN,
            time: t,
        })?;
        stability::check(&beam, &sol.info, strip.unloaded_sign).map_err(|b| Status::Unstable {
            load: b.load,
            critical: b.critical,
            time: t,
        })?;
        let shape = StripShape::new(&profile, &beam, &sol);
        let travel =
            BeamTravel { tip: shape.pose_at(strip.length).z, front_point: shape.pose_at(strip.front_arc(l)).z };
        self.shape = shape;
        if self.actuation_time.is_none() && travel.tip >= self.gap {
            // Linear between Newmark steps (which resolve the bending period 40 times).
            self.actuation_time = Some(match self.last {
                Some((t0, z0)) if travel.tip > z0 => t0 + (t - t0) * (self.gap - z0) / (travel.tip - z0),
                _ => t,
            });
        }
        self.tip_travel_max = self.tip_travel_max.max(travel.tip);
        self.last = Some((t, travel.tip));
        if self.record {
            self.samples.push(BeamSample { time: t, wetted: l, travel });
        }
        Ok(())
    }
}

/// Newmark steps per first bending period.
pub const STEPS_PER_PERIOD: f64 = 40.0;
/// Newmark step budget of a run; past it the run stops with a typed failure.
pub const MAX_NEWMARK_STEPS: u64 = 2_000_000;
/// Bending periods simulated after the flow has stopped, for the ring-down.
pub const RING_DOWN_PERIODS: f64 = 40.0;

fn run_dynamic(spec: &ValveSpec, strip: &CoupledStrip, options: CoupledOptions) -> CoupledRun {
    let omega = strip.first_frequency();
    let period = 2.0 * std::f64::consts::PI / omega;
    let dt = period / STEPS_PER_PERIOD;
    // Start at rest in the static shape of the initial state (nothing wet on the strip yet).
    let initial = strip.profile(0.0, 0.0);
    let (w0, shape0) = match strip.static_solution(&initial, 0.0) {
        Ok((sol, shape)) => (sol.deflection, shape),
        Err(status) => {
            let flow = hsmac_run::run_flow(spec, HsmacSettings { max_steps: 0, ..spec.hsmac }, &[]);
            return CoupledRun {
                flow,
                status,
                beam_model: BeamModel::FdmDynamic,
                actuation_time: None,
                tip_travel_max: f64::NAN,
                samples: Vec::new(),
                beam_solves: strip.solves.get(),
            };
        }
    };
    let mut tracker = DynamicTracker {
        strip,
        gap: spec.gap,
        record: options.record,
        newmark: Newmark::at_rest(w0, dt, damping_per_mass(spec.damping_ratio, omega)),
        actuation_time: None,
        tip_travel_max: f64::NEG_INFINITY,
        last: None,
        samples: Vec::new(),
        shape: shape0,
    };
    let mut prev: Option<(f64, f64, f64)> = None; // (time, front, flux) of the last flow step
    let mut observer = |solver: &HsmacSolver| -> hsmac_run::Observed {
        let (t, front, flux) = (solver.time(), solver.front_position(), solver.front_flux());
        if let Some((t0, f0, q0)) = prev {
            let substeps = ((t - t0) / dt).ceil().max(1.0) as usize;
            tracker.newmark.dt = (t - t0) / substeps as f64;
            for k in 1..=substeps {
                let r = k as f64 / substeps as f64;
                tracker.step(t0 + r * (t - t0), wetted(spec, f0 + r * (front - f0)), q0 + r * (flux - q0))?;
            }
        }
        prev = Some((t, front, flux));
        if options.stop_at_actuation && tracker.actuation_time.is_some() {
            return Ok(Proceed::Stop);
        }
        Ok(Proceed::Continue)
    };
    let flow = hsmac_run::run_flow_observed(spec, spec.hsmac, &[], &mut observer);
    let mut status = flow.status.clone();
    // After full wetting (or a pinned front) the strip rings down toward its static shape.
    if status.is_ok() && !(options.stop_at_actuation && tracker.actuation_time.is_some()) {
        if let Some((t0, front, _)) = prev {
            let t_stop = spec.t_end.min(t0 + RING_DOWN_PERIODS * period);
            tracker.newmark.dt = dt;
            let mut t = t0;
            while t < t_stop {
                t += dt;
                if let Err(s) = tracker.step(t, wetted(spec, front), 0.0) {
                    status = s;
                    break;
                }
            }
        }
    }
    CoupledRun {
        flow,
        status,
        beam_model: BeamModel::FdmDynamic,
        actuation_time: tracker.actuation_time,
        tip_travel_max: tracker.tip_travel_max,
        samples: tracker.samples,
        beam_solves: strip.solves.get(),
    }
}

/// The series of a coupled run at `samples + 1` evenly spaced times from 0 to `t_end`.
pub fn series(spec: &ValveSpec, mode: BeamModel, samples: usize) -> Result<Vec<SeriesRow>, Status> {
    let strip = CoupledStrip::new(spec);
    let times: Vec<f64> = (0..=samples).map(|k| spec.t_end * k as f64 / samples as f64).collect();
    let row = |t: f64, front: f64, travel: BeamTravel| SeriesRow {
        time: t,
        front_position: front,
        wetted_length: wetted(spec, front),
        tip_travel: travel.tip,
        front_point_travel: travel.front_point,
    };
    match mode {
        BeamModel::FdmDynamic => {
            let run = run_dynamic(
                spec,
                &strip,
                CoupledOptions { resolve_length: 0.0, stop_at_actuation: false, record: true },
            );
            if !run.status.is_ok() {
                return Err(run.status);
            }
            let s = &run.samples;
            Ok(times
                .iter()
                .map(|&t| {
                    let k = s.partition_point(|x| x.time <= t).min(s.len().saturating_sub(1));
                    let travel = s.get(k).map_or(BeamTravel { tip: 0.0, front_point: 0.0 }, |x| x.travel);
                    row(t, run.flow.position_at(t), travel)
                })
                .collect())
        }
        _ => {
            let flow = hsmac_run::run_flow(spec, spec.hsmac, &[]);
            if !flow.status.is_ok() {
                return Err(flow.status);
            }
            times
                .iter()
                .map(|&t| {
                    let front = flow.position_at(t);
                    strip.travel(wetted(spec, front), flow.front_flux_at(t), t).map(|tr| row(t, front, tr))
                })
                .collect()
        }
    }
}
