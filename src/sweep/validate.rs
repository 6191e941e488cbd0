//! The check of a parsed sweep against its base design: every varied key exists there, and
//! every value the plan can produce is in the key's physical range. Numeric axes are checked at
//! their ends (every grid and range value lies between them, and the design rules are
//! intervals); grid axes up to [`INTERIOR_CHECK_LIMIT`] values have every value checked.

use super::metrics::Metric;
use super::spec::{Domain, KeyCatalog, ParamValue, Sweep};
use crate::design::error::{nearest, DesignError, SourceFile};
use crate::design::robustness;

/// The metrics that measure against `[target]` need one: `actuation_error_s` its time,
/// `p_in_window` its window. `sweep.target` is the sweep file's `[target]`, or the base
/// design's when the sweep file has none (the caller sets it before validating).
fn check_target_metrics(sweep: &Sweep, file: &SourceFile) -> Result<(), DesignError> {
    let objectives = sweep.objectives.iter().enumerate().map(|(i, o)| ("objective", i, o.metric));
    let constraints = sweep.constraints.iter().enumerate().map(|(i, c)| ("constraint", i, c.metric));
    for (table, i, metric) in objectives.chain(constraints) {
        let i = i.to_string();
        let (needs, what) = match metric {
            Metric::PInWindow if sweep.target.is_none_or(|t| t.window_s.is_none()) => (
                "counts the samples inside [target] actuation_time_s ± window_s, but neither the sweep nor its base design has a window",
                "`[target]` with `actuation_time_s` and `window_s`",
            ),
            Metric::ActuationErrorS if sweep.target.is_none() => (
                "measures against [target] actuation_time_s, but neither the sweep nor its base design has a [target]",
                "`[target]` with `actuation_time_s = ...`",
            ),
            _ => continue,
        };
        return Err(file.error(
            &[table, &i, "metric"],
            format!("`{metric}` {needs}"),
            Some(format!("add {what} to the sweep file (or to its base design)")),
        ));
    }
    Ok(())
}

/// Check every varied key and every value the plan can produce against the base design.
/// Errors point at the key or the value in the sweep file.
pub fn validate(sweep: &Sweep, file: &SourceFile, catalog: &dyn KeyCatalog) -> Result<(), DesignError> {
    check_target_metrics(sweep, file)?;
    if let Some(r) = &sweep.robustness {
        robustness::check_keys(r, file, |k| catalog.nominal(k), &catalog.keys())?;
    }
    for (i, p) in sweep.params.iter().enumerate() {
        let i = i.to_string();
        if !catalog.knows(&p.key) {
            let keys = catalog.keys();
            let help = nearest(&p.key, keys.iter().map(String::as_str)).map(|k| format!("did you mean `{k}`?"));
            return Err(file.error(
                &["vary", &i, "key"],
                format!("the base design has no key `{}`", p.key),
                help.or_else(|| Some("a sweep varies keys the base design has; `bmac check BASE` lists them".into())),
            ));
        }
        for (list, j, value) in ends(&p.domain) {
            if let Err(rule) = catalog.check(&p.key, &value) {
                let what = match list {
                    "values" => format!("values[{j}]"),
                    "range" => ["lo", "hi"][j].to_string(),
                    _ => ["start", "stop"][j].to_string(),
                };
                return Err(file.error(
                    &["vary", &i, list, &j.to_string()],
                    format!("{what} of `{}`: {rule}", p.key),
                    None,
                ));
            }
        }
        // The rules are intervals, but a few keys also take whole numbers only (`solver.cells`)
        // or exclude a gap (a channel is zero or at least a nanometre long): check the interior
        // values of a grid axis too, up to a size where that costs nothing noticeable.
        if let Domain::Linspace { count, .. } | Domain::Logspace { count, .. } = &p.domain {
            let list = p.domain.list_name();
            if *count <= INTERIOR_CHECK_LIMIT {
                for j in 1..count.saturating_sub(1) {
                    let value = p.domain.grid_value(j);
                    if let Err(rule) = catalog.check(&p.key, &value) {
                        return Err(file.error(
                            &["vary", &i, list],
                            format!("value {j} of the {list} of `{}` is {value}: {rule}", p.key),
                            None,
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

/// The values of a domain that [`validate`] checks against the key's rule: every one of
/// `values`, the two ends of the others; with the list's name and the element's index.
fn ends(domain: &Domain) -> Vec<(&'static str, usize, ParamValue)> {
    let two = |list, a: f64, b: f64| vec![(list, 0, ParamValue::Number(a)), (list, 1, ParamValue::Number(b))];
    match domain {
        Domain::Values(vs) => vs.iter().enumerate().map(|(j, v)| ("values", j, v.clone())).collect(),
        Domain::Linspace { start, stop, .. } => two("linspace", *start, *stop),
        Domain::Logspace { start, stop, .. } => two("logspace", *start, *stop),
        Domain::Range { lo, hi, .. } => two("range", *lo, *hi),
    }
}

/// Grid axes up to this many values have every value checked by [`validate`].
const INTERIOR_CHECK_LIMIT: u64 = 100_000;
