//! How much the reported times depend on the permeabilities a spec marks as estimates
//! ([`ValveSpec::estimated_permeability`]).
//!
//! With `ψ` given, the capillary pressure is `P_c = ψ φ μ / (2k)`. On a level path of one
//! paper without an inlet head only `k P_c = ψ φ μ / 2` enters the front, so `k` does not
//! matter; gravity along the path, the curled strip's own head, an inlet head or papers in
//! series weigh `P_c` against other pressures, and then the times move with `k` (docs/model.md). The reduced model finds its
//! events in wetted length, and the strip's shape depends on the wetted length alone, so an
//! event's time moves with `k` only through the front's time to reach it: the sensitivity
//! `S = d ln t / d ln k` is a central difference of the exact front in `ln k`, one paper's `k`
//! scaled by `e^{±h}` and its `P_c` by `e^{∓h}` (microseconds). Each paper is scaled on its
//! own (the segments of one paper together): scaling every `k` of a level path together
//! changes nothing, though the times depend on their ratios.

use crate::flow::{FeedPath, WashburnPath};

use super::reduced::ReducedEvents;
use super::result::Warning;
use super::spec::ValveSpec;

/// The step in `ln k` of the central difference (its truncation error is `O(h²)`, 1e-6 of `S`).
pub const LOG_STEP: f64 = 1e-3;

/// One reported time and its sensitivity to the estimated permeabilities.
#[derive(Debug, Clone, PartialEq)]
pub struct Dependence {
    /// Which time: "actuation" or "full wetting".
    pub what: &'static str,
    /// The time, s.
    pub time: f64,
    /// The segments of the paper whose `k` is varied: "the strip", "channel 1", ...
    pub paper: String,
    /// `d ln t / d ln k` of that paper, `ψ` fixed.
    pub sensitivity: f64,
    /// The relative change of the time when those `k` are halved and doubled.
    pub halved_doubled: (f64, f64),
}

/// `path` with the `k` of the segments `group` scaled by `factor`, `ψ` fixed.
fn scaled(path: &FeedPath, group: &[usize], factor: f64) -> FeedPath {
    let mut out = path.clone();
    for &i in group {
        let m = &mut out.segments[i].medium;
        m.permeability *= factor;
        m.capillary_pressure /= factor;
    }
    out
}

/// The estimated segments of `spec`, grouped by paper (equal `k` and `P_c`), path order.
fn papers(spec: &ValveSpec) -> Vec<Vec<usize>> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let segs = &spec.path.segments;
    let same = |a: usize, b: usize| {
        let (x, y) = (segs[a].medium, segs[b].medium);
        x.permeability == y.permeability && x.capillary_pressure == y.capillary_pressure
    };
    for i in (0..segs.len()).filter(|&i| spec.estimated_permeability.get(i).copied().unwrap_or(false)) {
        match groups.iter_mut().find(|g| same(g[0], i)) {
            Some(g) => g.push(i),
            None => groups.push(vec![i]),
        }
    }
    groups
}

/// The sensitivities of the actuation and full-wetting times of `events` (those that happen)
/// to each estimated paper's permeability in `spec`; empty when none is estimated.
pub fn dependences(spec: &ValveSpec, events: &ReducedEvents, front: &WashburnPath) -> Vec<Dependence> {
    papers(spec).iter().flat_map(|group| paper_dependences(spec, events, front, group)).collect()
}

/// The sensitivities of the times of `events` to the `k` of the segments `group`.
fn paper_dependences(
    spec: &ValveSpec,
    events: &ReducedEvents,
    nominal: &WashburnPath,
    group: &[usize],
) -> Vec<Dependence> {
    // The strip's deformation head does not depend on k: each scaled front keeps it.
    let front = |f: f64| {
        let path = WashburnPath::new(&scaled(&spec.path, group, f), spec.inlet_pressure);
        match nominal.strip_head() {
            Some(extra) => path.with_strip_head(extra.clone()),
            None => path,
        }
    };
    let (up, down) = (front(LOG_STEP.exp()), front((-LOG_STEP).exp()));
    let (half, double) = (front(0.5), front(2.0));
    let paper = segment_names(spec, group);
    let strip_start = spec.path.strip_start();
    let positions = [
        ("actuation", events.actuation_time, events.actuation_wetted.map(|l| strip_start + l)),
        ("full wetting", events.full_wet_time, Some(spec.path.length())),
    ];
    positions
        .into_iter()
        .filter_map(|(what, time, position)| {
            let (time, s) = (time?, position?);
            (time > 0.0).then(|| {
                let sensitivity = (up.time_at(s).ln() - down.time_at(s).ln()) / (2.0 * LOG_STEP);
                let halved_doubled = (half.time_at(s) / time - 1.0, double.time_at(s) / time - 1.0);
                Dependence { what, paper: paper.clone(), time, sensitivity, halved_doubled }
            })
        })
        .collect()
}

/// The names of the segments `group`: "the strip", "channel 1", ...
fn segment_names(spec: &ValveSpec, group: &[usize]) -> String {
    let last = spec.path.segments.len().saturating_sub(1);
    let names: Vec<String> =
        group.iter().map(|&i| if i == last { "the strip".to_string() } else { format!("channel {}", i + 1) }).collect();
    names.join(" and ")
}

/// Whether no time can depend on the estimated permeabilities, exactly: one paper (every
/// segment estimated, with equal `k` and `P_c`) on a level path with no inlet head and no
/// head of the curled strip, where only `k P_c` enters the front (the sensitivities are then
/// rounding, below 1e-12, and no warning is due).
fn independent_of_k(spec: &ValveSpec, front: &WashburnPath) -> bool {
    let segs = &spec.path.segments;
    let (k, pc) = (segs[0].medium.permeability, segs[0].medium.capillary_pressure);
    spec.inlet_pressure == 0.0
        && front.strip_head().is_none()
        && segs.iter().enumerate().all(|(i, s)| {
            spec.estimated_permeability.get(i).copied().unwrap_or(false)
                && s.incline == 0.0
                && s.medium.permeability == k
                && s.medium.capillary_pressure == pc
        })
}

/// A `permeability-estimated` warning when a reported time of `events` depends on the
/// estimated permeabilities of `spec` by more than its error budget (`|S| > budget`).
pub fn warning(spec: &ValveSpec, events: &ReducedEvents, front: &WashburnPath) -> Option<Warning> {
    if independent_of_k(spec, front) {
        return None;
    }
    let over: Vec<Dependence> =
        // A NaN sensitivity (a front that stalls within the step) counts as over the budget.
        dependences(spec, events, front).into_iter().filter(|d| d.sensitivity.abs() > spec.error_budget || d.sensitivity.is_nan()).collect();
    if over.is_empty() {
        return None;
    }
    let worst = over.iter().map(|d| d.sensitivity.abs()).fold(0.0, f64::max);
    let each: Vec<String> = over
        .iter()
        .map(|d| {
            let (half, double) = d.halved_doubled;
            format!(
                "{} at {:.6e} s has d ln t/d ln k = {:.3e} for the k of {} (halving it moves the time by {:+.2} %, doubling by {:+.2} %)",
                d.what,
                d.time,
                d.sensitivity,
                d.paper,
                half * 100.0,
                double * 100.0
            )
        })
        .collect();
    let message = format!(
        "a permeability k that is an estimate sets the front's speed here through the capillary pressure P_c = psi phi mu / (2k) (an incline, a strip curled under its weight, an inlet head or papers in series): {} (budget {:.0e}); measure k, e.g. from fronts on an inclined strip",
        each.join("; "),
        spec.error_budget
    );
    Some(Warning { code: "permeability-estimated", message, estimated_error: Some(worst) })
}
