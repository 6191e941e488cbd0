//! Objectives and constraints over a case's metrics, and the feasibility of a case: a missing
//! metric violates every constraint on it and makes the case infeasible for every objective on
//! it.

use std::str::FromStr;

use serde::Serialize;

use super::metrics::{CaseMetrics, Metric, Sense};

/// `[target]`: the actuation time a sweep aims for (the design layer's, shared with design
/// files).
pub use crate::design::target::Target;

/// `[[objective]]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Objective {
    pub metric: Metric,
    pub sense: Sense,
}

impl FromStr for Objective {
    type Err = String;

    /// `metric:sense`, as `bmac sweep rank --objective actuation_error_s:min` takes it.
    fn from_str(s: &str) -> Result<Objective, String> {
        let (metric, sense) = s.split_once(':').ok_or_else(|| format!("`{s}` is not `metric:min` or `metric:max`"))?;
        Ok(Objective { metric: metric.trim().parse()?, sense: sense.trim().parse()? })
    }
}

/// `[[constraint]]`: `min ≤ metric ≤ max`, either bound optional (at least one given).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Constraint {
    pub metric: Metric,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

impl Constraint {
    /// Whether `metrics` satisfies the constraint; a missing metric does not.
    pub fn holds(&self, metrics: &CaseMetrics) -> bool {
        match metrics.get(self.metric) {
            None => false,
            Some(v) => self.min.is_none_or(|lo| v >= lo) && self.max.is_none_or(|hi| v <= hi),
        }
    }
}

/// Whether a case is feasible, and why not.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize)]
pub struct Feasibility {
    /// Every constraint holds and every objective's metric is present.
    pub feasible: bool,
    /// The metrics of the violated constraints, in file order, then those of objectives
    /// whose metric is missing (each once).
    pub violated: Vec<Metric>,
}

impl Feasibility {
    /// The violated names joined with `;` (the CSV `violated` column).
    pub fn violated_names(&self) -> String {
        self.violated.iter().map(|m| m.name()).collect::<Vec<_>>().join(";")
    }
}

/// Evaluate the constraints and objectives of a sweep on one case.
pub fn evaluate(constraints: &[Constraint], objectives: &[Objective], metrics: &CaseMetrics) -> Feasibility {
    let mut violated: Vec<Metric> = Vec::new();
    let mut push = |m: Metric| {
        if !violated.contains(&m) {
            violated.push(m);
        }
    };
    for c in constraints.iter().filter(|c| !c.holds(metrics)) {
        push(c.metric);
    }
    for o in objectives.iter().filter(|o| metrics.get(o.metric).is_none()) {
        push(o.metric);
    }
    Feasibility { feasible: violated.is_empty(), violated }
}

/// The objective values of a feasible case in objective order, or `None` if it is
/// infeasible (the row the Pareto sort and the selection rules take).
/// The 95 % interval of the first objective's metric in `metrics`, where it is a robust
/// statistic with one.
pub fn first_interval(objectives: &[Objective], metrics: &CaseMetrics) -> Option<[f64; 2]> {
    let (lo, hi) = objectives.first()?.metric.interval()?;
    Some([metrics.get(lo)?, metrics.get(hi)?])
}

pub fn objective_row(constraints: &[Constraint], objectives: &[Objective], metrics: &CaseMetrics) -> Option<Vec<f64>> {
    if !evaluate(constraints, objectives, metrics).feasible {
        return None;
    }
    objectives.iter().map(|o| metrics.get(o.metric)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constraints_and_missing_metrics() {
        let m = CaseMetrics { margin_mm: Some(0.4), uptake_ul: Some(2.0), ..Default::default() };
        let c = [
            Constraint { metric: Metric::MarginMm, min: Some(0.5), max: None },
            Constraint { metric: Metric::UptakeUl, min: None, max: Some(2.0) },
        ];
        let o = [Objective { metric: Metric::ActuationErrorS, sense: Sense::Min }];
        let f = evaluate(&c, &o, &m);
        assert!(!f.feasible);
        assert_eq!(f.violated, vec![Metric::MarginMm, Metric::ActuationErrorS]);
        assert_eq!(f.violated_names(), "margin_mm;actuation_error_s");
        let ok = CaseMetrics { margin_mm: Some(0.5), uptake_ul: Some(2.0), actuation_error_s: Some(1.0), ..m };
        assert!(evaluate(&c, &o, &ok).feasible);
        assert_eq!(objective_row(&c, &o, &ok), Some(vec![1.0]));
        let nan = CaseMetrics { margin_mm: Some(f64::NAN), ..ok };
        assert_eq!(evaluate(&c, &o, &nan).violated, vec![Metric::MarginMm]);
    }

    #[test]
    fn objective_flags() {
        let o: Objective = "uptake_ul:max".parse().unwrap();
        assert_eq!(o, Objective { metric: Metric::UptakeUl, sense: Sense::Max });
        assert!("uptake_ul".parse::<Objective>().unwrap_err().contains("metric:min"));
        assert!("uptake:min".parse::<Objective>().unwrap_err().contains("did you mean `uptake_ul`?"));
        assert!("uptake_ul:least".parse::<Objective>().unwrap_err().contains("`min` or `max`"));
    }

    #[test]
    fn target_window() {
        let t = Target { actuation_time_s: 120.0, window_s: Some(10.0) };
        assert_eq!(t.error(105.0), 15.0);
        assert!(t.in_window(Some(130.0)));
        assert!(!t.in_window(Some(130.5)));
        assert!(!t.in_window(None));
    }
}
