//! Valve simulation: fidelity choice, the models, events and results with status.

pub mod events;
pub mod reduced;
pub mod result;
pub mod spec;

use std::time::Instant;

pub use reduced::ReducedModel;
pub use result::{BeamModel, Counters, FlowModel, RunResult, SeriesRow, Status};
pub use spec::{FeedSide, Fidelity, Gravity, ValveSpec};

/// Why a requested fidelity cannot run on a spec.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FidelityError {
    /// The reduced model was asked for a scene it does not represent.
    #[error("the reduced model cannot represent {0}; use fidelity \"auto\" or \"full\"")]
    ReducedInexact(String),
    /// The full model is not available for this scene.
    #[error("the full model is not available: {0}")]
    FullUnavailable(String),
}

/// Which models run on `spec`, and why.
pub fn choose_models(spec: &ValveSpec) -> Result<(FlowModel, BeamModel, String), FidelityError> {
    let inexact = reduced_inexact_reason(spec);
    match (spec.fidelity, inexact) {
        (Fidelity::Reduced, Some(why)) => Err(FidelityError::ReducedInexact(why)),
        (Fidelity::Reduced, None) => Ok((FlowModel::WashburnExact, BeamModel::ArcExact, "requested".into())),
        (Fidelity::Auto, None) => Ok((
            FlowModel::WashburnExact,
            BeamModel::ArcExact,
            "sharp front with negligible inertia, no incline, no inlet head, no axial load: the reduced model is exact"
                .into(),
        )),
        (Fidelity::Auto, Some(why)) | (Fidelity::Full, Some(why)) => {
            Err(FidelityError::FullUnavailable(format!("needed for {why}, but not built yet")))
        }
        (Fidelity::Full, None) => Err(FidelityError::FullUnavailable("not built yet".into())),
    }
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
    None
}

/// Run the simulation of `spec`.
pub fn run(spec: &ValveSpec) -> Result<RunResult, FidelityError> {
    let start = Instant::now();
    let (flow_model, beam_model, fidelity_reason) = choose_models(spec)?;
    let model = ReducedModel::new(spec);
    let ev = reduced::events(&model, spec.gap, spec.t_end);
    Ok(RunResult {
        closes: ev.actuation_time.is_some(),
        status: ev.status,
        actuation_time: ev.actuation_time,
        tip_travel_max: ev.tip_travel_max,
        full_wet_time: ev.full_wet_time,
        curvature_wet: model.wet_state().eigencurvature,
        flow_model,
        beam_model,
        fidelity_reason,
        counters: Counters { beam_solves: model.evaluations.get(), ..Counters::default() },
        wall_time: start.elapsed().as_secs_f64(),
    })
}

/// The time series of `spec` at `samples + 1` evenly spaced times from 0 to `t_end`.
pub fn series(spec: &ValveSpec, samples: usize) -> Result<Vec<SeriesRow>, Status> {
    let model = ReducedModel::new(spec);
    (0..=samples)
        .map(|k| {
            let t = spec.t_end * k as f64 / samples as f64;
            model.sample(t).map_err(|e| Status::NotConverged {
                what: "weight-moment fixed point".into(),
                residual: e.residual,
                time: t,
            })
        })
        .collect()
}
