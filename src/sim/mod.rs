//! Valve simulation: fidelity choice, the models, events and results with status.

pub mod coupled;
pub mod events;
pub mod hsmac_run;
pub mod reduced;
pub mod result;
pub mod spec;

use std::time::Instant;

pub use reduced::ReducedModel;
pub use result::{BeamModel, Counters, FlowModel, RunResult, SeriesRow, Status};
pub use spec::{BeamMode, FeedSide, Fidelity, Gravity, ValveSpec};

/// Why a requested fidelity cannot run on a spec.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FidelityError {
    /// The reduced model was asked for a scene it does not represent.
    #[error("the reduced model cannot represent {0}; use fidelity \"auto\" or \"full\"")]
    ReducedInexact(String),
}

/// The models chosen for a spec, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelChoice {
    /// Flow model.
    pub flow: FlowModel,
    /// Beam model.
    pub beam: BeamModel,
    /// Why.
    pub reason: String,
}

/// The coupled model re-solves the beam when the wetted length moved by this fraction of the
/// strip (events are refined by exact solves regardless).
pub const RESOLVE_FRACTION: f64 = 0.01;

/// Inertia is negligible when the flow's inertia time `ρ k / μ` is below this fraction of
/// the time to wet the path.
pub const INERTIA_NEGLIGIBLE: f64 = 1e-6;

/// Whether the requested fidelity can run on `spec` (only a forced reduced model can fail).
/// Cheap: the design layer calls it to reject a design before any solver runs.
pub fn check_fidelity(spec: &ValveSpec) -> Result<(), FidelityError> {
    match (spec.fidelity, reduced_inexact_reason(spec)) {
        (Fidelity::Reduced, Some(why)) => Err(FidelityError::ReducedInexact(why)),
        _ => Ok(()),
    }
}

/// Which models run on `spec`, and why.
pub fn choose_models(spec: &ValveSpec) -> Result<ModelChoice, FidelityError> {
    let inexact = reduced_inexact_reason(spec);
    let full = |why: String| {
        let (auto_beam, beam_why) = coupled::beam_mode(spec);
        let beam = match spec.beam_mode {
            BeamMode::Auto => auto_beam,
            BeamMode::QuasiStatic => BeamModel::FdmQuasiStatic,
            BeamMode::Dynamic => BeamModel::FdmDynamic,
        };
        let beam_why = if spec.beam_mode == BeamMode::Auto { beam_why } else { "beam mode requested".into() };
        Ok(ModelChoice { flow: FlowModel::Hsmac, beam, reason: format!("{why}; {beam_why}") })
    };
    match (spec.fidelity, inexact) {
        (Fidelity::Reduced, Some(why)) => Err(FidelityError::ReducedInexact(why)),
        (Fidelity::Reduced, None) => choose_reduced("requested"),
        (Fidelity::Auto, None) => {
            choose_reduced("auto: sharp front, negligible inertia, no incline, no inlet head, no axial load")
        }
        (Fidelity::Auto, Some(why)) => full(format!("auto: full model for {why}")),
        (Fidelity::Full, _) => full("full model requested".into()),
    }
}

fn choose_reduced(why: &str) -> Result<ModelChoice, FidelityError> {
    Ok(ModelChoice { flow: FlowModel::WashburnExact, beam: BeamModel::ArcExact, reason: why.into() })
}

/// What the reduced model does not represent in `spec`, if anything.
pub fn reduced_inexact_reason(spec: &ValveSpec) -> Option<String> {
    if spec.path_incline != 0.0 {
        return Some("an inclined feed path".into());
    }
    if spec.inlet_pressure != 0.0 {
        return Some("an inlet pressure head".into());
    }
    if spec.axial_tension != 0.0 {
        return Some("an applied axial load".into());
    }
    if spec.dynamic_pressure_scale != 1.0 {
        return Some("a scaled fluid-conveying term".into());
    }
    let inertia = spec
        .path
        .segments
        .iter()
        .map(|s| s.medium.density * s.medium.permeability / s.medium.viscosity)
        .fold(0.0, f64::max);
    let wetting = crate::flow::WashburnPath::new(&spec.path, 0.0).full_wet_time();
    if inertia > INERTIA_NEGLIGIBLE * wetting {
        return Some(format!("flow inertia (time rho k / mu = {inertia:.3e} s against {wetting:.3e} s of wetting)"));
    }
    None
}

/// Options of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunOptions {
    /// Stop the full model at actuation: the maximum travel is then the largest up to
    /// actuation (the reduced model answers both in closed form and ignores this).
    pub stop_at_actuation: bool,
}

/// Run the simulation of `spec` to `t_end`.
pub fn run(spec: &ValveSpec) -> Result<RunResult, FidelityError> {
    run_with(spec, RunOptions::default())
}

/// Run the simulation of `spec` with `options`.
pub fn run_with(spec: &ValveSpec, options: RunOptions) -> Result<RunResult, FidelityError> {
    let start = Instant::now();
    let choice = choose_models(spec)?;
    let model = ReducedModel::new(spec);
    let mut result = match choice.flow {
        FlowModel::WashburnExact => {
            let ev = reduced::events(&model, spec.gap, spec.t_end);
            RunResult {
                closes: ev.actuation_time.is_some(),
                status: ev.status,
                actuation_time: ev.actuation_time,
                tip_travel_max: ev.tip_travel_max,
                full_wet_time: ev.full_wet_time,
                curvature_wet: model.wet_state().eigencurvature,
                flow_model: choice.flow,
                beam_model: choice.beam,
                fidelity_reason: choice.reason,
                counters: Counters::default(),
                wall_time: 0.0,
                stopped_at_actuation: false,
            }
        }
        FlowModel::Hsmac => {
            let options = coupled::CoupledOptions {
                resolve_length: RESOLVE_FRACTION * spec.strip_length,
                stop_at_actuation: options.stop_at_actuation,
                record: false,
            };
            let run = coupled::run(spec, choice.beam, options);
            RunResult {
                closes: run.actuation_time.is_some(),
                status: run.status,
                actuation_time: run.actuation_time,
                tip_travel_max: run.tip_travel_max,
                full_wet_time: run.flow.full_wet_time,
                curvature_wet: model.wet_state().eigencurvature,
                flow_model: choice.flow,
                beam_model: run.beam_model,
                fidelity_reason: choice.reason,
                counters: Counters {
                    steps: run.flow.counters.steps,
                    pressure_iterations: run.flow.counters.sweeps,
                    pressure_corrections: run.flow.counters.corrections,
                    max_divergence: run.flow.counters.max_divergence,
                    beam_solves: run.beam_solves,
                },
                wall_time: 0.0,
                stopped_at_actuation: options.stop_at_actuation && run.actuation_time.is_some(),
            }
        }
    };
    result.counters.beam_solves += model.evaluations.get();
    result.wall_time = start.elapsed().as_secs_f64();
    Ok(result)
}

/// The time series of `spec` at `samples + 1` evenly spaced times from 0 to `t_end`.
pub fn series(spec: &ValveSpec, samples: usize) -> Result<Vec<SeriesRow>, Status> {
    let model = ReducedModel::new(spec);
    let choice =
        choose_models(spec).map_err(|e| Status::NotConverged { what: e.to_string(), residual: f64::NAN, time: 0.0 })?;
    if choice.flow == FlowModel::Hsmac {
        return coupled::series(spec, choice.beam, samples);
    }
    let strip_start = spec.path.strip_start();
    (0..=samples)
        .map(|k| {
            let t = spec.t_end * k as f64 / samples as f64;
            let front = model.front().position_at(t);
            let l = (front - strip_start).clamp(0.0, spec.strip_length);
            let travel = model.travel(l).map_err(|e| Status::NotConverged {
                what: "weight-moment fixed point".into(),
                residual: e.residual,
                time: t,
            })?;
            Ok(SeriesRow {
                time: t,
                front_position: front,
                wetted_length: l,
                tip_travel: travel.tip,
                front_point_travel: travel.front_point,
            })
        })
        .collect()
}

/// Flow fields at `times` from the model that runs on `spec` (HSMAC, or the exact fields of
/// the reduced model).
pub fn fields(spec: &ValveSpec, times: &[f64]) -> Result<Vec<crate::flow::hsmac::FlowSnapshot>, Status> {
    let choice =
        choose_models(spec).map_err(|e| Status::NotConverged { what: e.to_string(), residual: f64::NAN, time: 0.0 })?;
    match choice.flow {
        FlowModel::Hsmac => {
            let flow = hsmac_run::run_flow(spec, spec.hsmac, times);
            if !flow.status.is_ok() {
                return Err(flow.status);
            }
            Ok(flow.snapshots)
        }
        FlowModel::WashburnExact => Ok(times.iter().map(|&t| hsmac_run::exact_snapshot(spec, t)).collect()),
    }
}

/// The seed's non-dimensional groups (seed Table 1), computed with the bonded section of the
/// fully wet strip instead of the seed's `Σ E_i I_i`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedGroups {
    /// Hygro-expansion loading `ζ = r_A ε L² / r_F`.
    pub zeta: f64,
    /// Mass element `η = m L⁴ / r_F`, s².
    pub eta: f64,
    /// Fluidic loading `q = ρ_f g φ A_p L⁴ / r_F`, 1/m.
    pub fluid_load: f64,
    /// The transformed-section rigidity `r_F`, N·m².
    pub bending_rigidity: f64,
    /// The seed's unbonded-stack rigidity `Σ E_i I_i`, N·m², for comparison.
    pub unbonded_rigidity: f64,
}

/// The seed's groups of `spec`.
pub fn seed_groups(spec: &ValveSpec) -> SeedGroups {
    let lam = &spec.laminate;
    let wet = lam.section_at(1.0);
    let l = spec.strip_length;
    let strain = lam.paper.hygro_strain_at(1.0, &lam.fluid);
    let paper_area = lam.width * lam.paper.thickness;
    let unbonded = lam.width / 12.0
        * (lam.paper.modulus_wet * lam.paper.thickness.powi(3) + lam.tape.modulus * lam.tape.thickness.powi(3));
    SeedGroups {
        zeta: wet.axial_rigidity * strain * l * l / wet.bending_rigidity,
        eta: lam.mass_per_length(1.0) * l.powi(4) / wet.bending_rigidity,
        fluid_load: lam.fluid.density * crate::materials::GRAVITY * lam.paper.porosity * paper_area * l.powi(4)
            / wet.bending_rigidity,
        bending_rigidity: wet.bending_rigidity,
        unbonded_rigidity: unbonded,
    }
}
