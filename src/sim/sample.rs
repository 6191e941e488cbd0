//! The sample's balance of a run (docs/model.md, "A finite sample"): when it runs out, what is
//! left at actuation (or missing, when it ran out first) and what evaporated by then.

use super::reduced::{self, ReducedModel};
use super::result::Warning;
use super::spec::ValveSpec;

/// The liquid of one run: the sample, its exhaustion and its margin, and the evaporation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SampleUse {
    /// Liquid applied at the inlet, m³ (infinite: unlimited).
    pub volume: f64,
    /// When the sample ran out, s (`None`: it did not, by the model's own end).
    pub exhausted: Option<f64>,
    /// The sample less the liquid taken up by the valve's actuation, m³: left over at
    /// actuation, or negative, missing, when the valve would close with more liquid (the
    /// unlimited sample's actuation); `None` when it does not close either way.
    pub margin: Option<f64>,
    /// Liquid evaporated by the actuation, m³.
    pub evaporated_at_actuation: Option<f64>,
}

/// The sample's use by a run of `spec` whose valve closes with the front `actuation_wetted`
/// into the strip (`None`: it does not close), and the `sample-exhausted` warning when the
/// valve does not close only for want of liquid.
pub fn sample_use(
    spec: &ValveSpec,
    model: &ReducedModel,
    actuation_wetted: Option<f64>,
) -> (SampleUse, Option<Warning>) {
    let front = model.front();
    let strip_start = spec.path.strip_start();
    let exhausted = front.exhaustion().map(|(t, _)| t);
    let evaporated_at_actuation = actuation_wetted.map(|l| front.evaporated_at(front.time_at(strip_start + l)));
    let mut out = SampleUse { volume: spec.sample_volume, exhausted, margin: None, evaporated_at_actuation };
    if !spec.sample_volume.is_finite() {
        return (out, None);
    }
    let (needed, warning) = match actuation_wetted {
        Some(l) => (Some(l), None),
        None => {
            let unlimited = ValveSpec { sample_volume: f64::INFINITY, ..spec.clone() };
            let model = ReducedModel::new(&unlimited);
            let events = reduced::events(&model, spec.gap, spec.t_end);
            let warning = events.actuation_time.map(|t| exhausted_warning(spec, exhausted, t));
            (events.actuation_wetted, warning)
        }
    };
    out.margin = needed.map(|l| spec.sample_volume - front.intake_to(strip_start + l));
    (out, warning)
}

fn exhausted_warning(spec: &ValveSpec, exhausted: Option<f64>, unlimited_actuation: f64) -> Warning {
    let when = exhausted.map_or_else(String::new, |t| format!(" at {t:.6e} s"));
    Warning {
        code: "sample-exhausted",
        message: format!(
            "the sample ({:.4} uL) runs out{when} and the fronts stop: the valve never closes for want of liquid (with an unlimited sample it closes at {unlimited_actuation:.6e} s)",
            spec.sample_volume * 1e9
        ),
        estimated_error: None,
    }
}
