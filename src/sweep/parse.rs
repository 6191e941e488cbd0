//! From a sweep file's text to a checked [`Sweep`], and the check of its keys and values
//! against the base design through a [`KeyCatalog`].
//!
//! Every error is a located [`DesignError`]: file, line, column, dotted key, the rule broken
//! and the value found, pointing at the offending element (`vary[1].linspace[2]` for a
//! count of zero), exactly as design errors do.
//!
//! [`parse`] checks everything the sweep file says by itself: the schema, exactly one domain
//! per parameter, non-empty ranges and counts, log ranges that stay clear of zero, domains that
//! suit the sampler, names only for name keys, duplicate keys and metrics, weights against
//! objectives, and the plan's size. [`validate`](super::validate) then checks each key and every value that
//! the plan can produce against the base design: that the key exists there and that its values
//! are in the key's physical range. Numeric axes are checked at their ends (every grid and
//! range value lies between them, and the design rules are intervals).

mod domains;

use std::path::Path;

use super::metrics::Metric;
use super::objectives::{Constraint, Objective, Target};
use super::sample::{self, Plan};
use super::schema::{self, Sampler, SweepFile, VarySection};
use super::spec::{Param, SelectRule, Sweep};
use crate::design::error::{fmt_value, DesignError, SourceFile};
use crate::design::keys::{canonical_key, is_name_key};
use crate::design::robustness::{self, Robustness};

/// Read and parse the sweep file at `path`.
pub fn load(path: &Path) -> Result<(Sweep, SourceFile), DesignError> {
    let file = SourceFile::read(path)?;
    let sweep = parse(&file)?;
    Ok((sweep, file))
}

/// Parse and check a sweep file's text (everything but the base design; see [`validate`]).
pub fn parse(file: &SourceFile) -> Result<Sweep, DesignError> {
    check_version(file)?;
    let raw: SweepFile = toml::from_str(&file.text).map_err(|e| file.toml_error(&e))?;
    Checker { file }.sweep(&raw)
}

fn check_version(file: &SourceFile) -> Result<(), DesignError> {
    let Ok(doc) = file.text.parse::<toml::Table>() else { return Ok(()) };
    match doc.get("schema_version") {
        Some(toml::Value::Integer(v)) if *v != i64::from(schema::SWEEP_SCHEMA_VERSION) => Err(file.error(
            &["schema_version"],
            format!("unsupported schema version {v}; this bmac reads sweep version {}", schema::SWEEP_SCHEMA_VERSION),
            Some("set `schema_version = 1`".into()),
        )),
        _ => Ok(()),
    }
}

/// The kind of a TOML value, as an error names it.
fn describe(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("the name \"{s}\""),
        toml::Value::Integer(i) => format!("the number {i}"),
        toml::Value::Float(f) => format!("the number {}", fmt_value(*f)),
        toml::Value::Boolean(b) => format!("the boolean {b}"),
        toml::Value::Datetime(d) => format!("the date-time {d}"),
        toml::Value::Array(_) => "an array".into(),
        toml::Value::Table(_) => "a table".into(),
    }
}

/// A finite number (integers accepted), or the message saying why not.
fn number(v: &toml::Value) -> Result<f64, String> {
    match v {
        toml::Value::Integer(i) => Ok(*i as f64),
        toml::Value::Float(f) if f.is_finite() => Ok(*f),
        toml::Value::Float(f) => Err(format!("must be a finite number, but is {}", fmt_value(*f))),
        other => Err(format!("must be a number, but is {}", describe(other))),
    }
}

const DOMAINS: [&str; 4] = ["values", "linspace", "logspace", "range"];

struct Checker<'a> {
    file: &'a SourceFile,
}

impl Checker<'_> {
    fn err(&self, path: &[&str], message: String, help: Option<String>) -> DesignError {
        self.file.error(path, message, help)
    }

    fn line(&self, path: &[&str]) -> usize {
        self.file.value_span(path).map(|s| self.file.text[..s.start].matches('\n').count() + 1).unwrap_or(0)
    }

    fn sweep(&self, raw: &SweepFile) -> Result<Sweep, DesignError> {
        if raw.base.trim().is_empty() {
            return Err(self.err(
                &["base"],
                "must name the base design file, but is empty".into(),
                Some("e.g. `base = \"valve.toml\"` (relative to the sweep file)".into()),
            ));
        }
        let samples = self.samples(raw)?;
        if raw.vary.is_empty() {
            return Err(self.err(
                &["base"],
                "a sweep needs at least one [[vary]] parameter".into(),
                Some("add `[[vary]]` with `key = \"strip.length_mm\"` and `values = [...]`".into()),
            ));
        }
        let params = self.params(raw)?;
        let target = self.target(raw)?;
        let objectives = self.objectives(raw)?;
        let constraints = self.constraints(raw)?;
        let select = self.select(raw, objectives.len())?;
        let sweep = Sweep {
            schema_version: raw.schema_version,
            base: raw.base.clone(),
            sampler: raw.sampler,
            seed: raw.seed.unwrap_or(0),
            samples,
            params,
            target,
            objectives,
            constraints,
            select,
            robustness: raw.robustness.as_ref().map(|r| self.robustness(r)).transpose()?,
        };
        if let Err(message) = Plan::new(&sweep) {
            let at: &[&str] = if self.file.value_span(&["sampler"]).is_some() { &["sampler"] } else { &["vary"] };
            return Err(self.err(at, message.to_string(), None));
        }
        Ok(sweep)
    }

    /// The `[[vary]]` parameters: each key once, and no more than the sampler takes.
    fn params(&self, raw: &SweepFile) -> Result<Vec<Param>, DesignError> {
        let mut params: Vec<Param> = Vec::with_capacity(raw.vary.len());
        for (i, v) in raw.vary.iter().enumerate() {
            let param = self.param(i, v, raw.sampler)?;
            if let Some(j) = params.iter().position(|p| p.key == param.key) {
                let (si, sj) = (i.to_string(), j.to_string());
                return Err(self.err(
                    &["vary", &si, "key"],
                    format!(
                        "duplicate key `{}`: already varied by [[vary]] number {} (line {})",
                        param.key,
                        j + 1,
                        self.line(&["vary", &sj, "key"])
                    ),
                    Some("vary each key once; list all its values there".into()),
                ));
            }
            params.push(param);
        }
        if raw.sampler == Sampler::Sobol && params.len() > sample::SOBOL_MAX_DIMENSIONS {
            let i = sample::SOBOL_MAX_DIMENSIONS.to_string();
            return Err(self.err(
                &["vary", &i, "key"],
                format!(
                    "the sobol sampler takes at most {} parameters, but the sweep has {}",
                    sample::SOBOL_MAX_DIMENSIONS,
                    params.len()
                ),
                Some("use `sampler = \"lhs\"`".into()),
            ));
        }
        Ok(params)
    }

    /// `[target]`: a positive actuation time and a window of zero or more.
    /// `[robustness]` of a sweep: each case draws the stream of its own case id, so the
    /// table takes no `stream_id`.
    fn robustness(&self, raw: &crate::design::schema::RobustnessSection) -> Result<Robustness, DesignError> {
        if raw.stream_id.is_some() {
            return Err(self.err(
                &["robustness", "stream_id"],
                "is for design files: each case of a sweep draws the samples of its own case id".into(),
                None,
            ));
        }
        robustness::parse(raw, self.file)
    }

    fn target(&self, raw: &SweepFile) -> Result<Option<Target>, DesignError> {
        raw.target.as_ref().map(|t| crate::design::target::parse(t, self.file)).transpose()
    }

    fn samples(&self, raw: &SweepFile) -> Result<Option<u64>, DesignError> {
        let name = raw.sampler.name();
        match (raw.sampler.is_stochastic(), raw.samples) {
            (false, None) => Ok(None),
            (false, Some(_)) => Err(self.err(
                &["samples"],
                "`samples` is for the lhs and sobol samplers; a grid's size is the product of its counts".into(),
                Some("remove `samples`, or set `sampler = \"lhs\"`".into()),
            )),
            (true, None) => Err(self.err(
                &["sampler"],
                format!("the {name} sampler needs `samples`, the number of cases"),
                Some("add e.g. `samples = 256`".into()),
            )),
            (true, Some(0)) => Err(self.err(&["samples"], "must be at least 1, but is 0".into(), None)),
            (true, Some(n)) if raw.sampler == Sampler::Sobol && n > sample::SOBOL_MAX_SAMPLES => Err(self.err(
                &["samples"],
                format!("the sobol sampler draws at most {} samples, but is {n}", sample::SOBOL_MAX_SAMPLES),
                Some("use `sampler = \"lhs\"` for more".into()),
            )),
            (true, Some(n)) if n > sample::MAX_CASES => Err(self.err(
                &["samples"],
                format!("must be at most {} (the plan limit), but is {n}", sample::MAX_CASES),
                None,
            )),
            (true, Some(n)) => Ok(Some(n)),
        }
    }

    fn param(&self, i: usize, v: &VarySection, sampler: Sampler) -> Result<Param, DesignError> {
        let si = i.to_string();
        let key = canonical_key(&v.key).map_err(|m| self.err(&["vary", &si, "key"], m.to_string(), None))?;
        let (which, list) = self.domain_list(&si, &key, v, sampler)?;
        let name_key = is_name_key(&key);
        self.check_domain_kind(&si, &key, (which, v.scale.is_some()), name_key, sampler)?;
        let domain = match which {
            "values" => self.values(&si, &key, list, name_key)?,
            "linspace" | "logspace" => self.spaced(&si, &key, which, list)?,
            _ => self.range(&si, &key, list, v.scale.unwrap_or_default())?,
        };
        Ok(Param { key, domain })
    }

    fn needs_robustness(&self, raw: &SweepFile, path: &[&str], metric: Metric) -> Result<(), DesignError> {
        if metric.is_robust() && raw.robustness.is_none() {
            return Err(self.err(
                path,
                format!("`{metric}` is a statistic over [robustness] samples, but the sweep has no [robustness]"),
                Some("add `[robustness]` with `samples` and `[robustness.relative_sd]`".into()),
            ));
        }
        Ok(())
    }

    fn objectives(&self, raw: &SweepFile) -> Result<Vec<Objective>, DesignError> {
        let mut out: Vec<Objective> = Vec::new();
        for (i, o) in raw.objective.iter().enumerate() {
            let si = i.to_string();
            self.needs_robustness(raw, &["objective", &si, "metric"], o.metric)?;
            if let Some(j) = out.iter().position(|p| p.metric == o.metric) {
                return Err(self.err(
                    &["objective", &si, "metric"],
                    format!(
                        "duplicate objective `{}`: already objective number {} (line {})",
                        o.metric,
                        j + 1,
                        self.line(&["objective", &j.to_string(), "metric"])
                    ),
                    None,
                ));
            }
            out.push(Objective { metric: o.metric, sense: o.sense });
        }
        Ok(out)
    }

    fn constraints(&self, raw: &SweepFile) -> Result<Vec<Constraint>, DesignError> {
        let mut out: Vec<Constraint> = Vec::new();
        for (i, c) in raw.constraint.iter().enumerate() {
            let si = i.to_string();
            self.needs_robustness(raw, &["constraint", &si, "metric"], c.metric)?;
            if c.min.is_none() && c.max.is_none() {
                return Err(self.err(
                    &["constraint", &si],
                    format!("the constraint on `{}` has neither `min` nor `max`", c.metric),
                    Some("add `min = ...` and/or `max = ...`".into()),
                ));
            }
            for (name, bound) in [("min", c.min), ("max", c.max)] {
                if let Some(b) = bound.filter(|b| !b.is_finite()) {
                    return Err(self.err(
                        &["constraint", &si, name],
                        format!("must be a finite number, but is {}", fmt_value(b)),
                        None,
                    ));
                }
            }
            if let (Some(lo), Some(hi)) = (c.min, c.max) {
                if lo > hi {
                    return Err(self.err(
                        &["constraint", &si, "max"],
                        format!(
                            "empty constraint: min must not exceed max, but `{}` has min = {}, max = {}",
                            c.metric,
                            fmt_value(lo),
                            fmt_value(hi)
                        ),
                        None,
                    ));
                }
            }
            if let Some(j) = out.iter().position(|p| p.metric == c.metric) {
                return Err(self.err(
                    &["constraint", &si, "metric"],
                    format!(
                        "duplicate constraint on `{}`: already constraint number {} (line {})",
                        c.metric,
                        j + 1,
                        self.line(&["constraint", &j.to_string(), "metric"])
                    ),
                    Some("give `min` and `max` in one [[constraint]]".into()),
                ));
            }
            out.push(Constraint { metric: c.metric, min: c.min, max: c.max });
        }
        Ok(out)
    }

    /// The weights of rule `weighted`: one per objective, each zero or more, one positive.
    fn weights(&self, w: &[f64], objectives: usize) -> Result<SelectRule, DesignError> {
        if w.len() != objectives {
            return Err(self.err(
                &["select", "weights"],
                format!(
                    "one weight per [[objective]]: the sweep has {objectives} objective(s), but {} weight(s)",
                    w.len()
                ),
                None,
            ));
        }
        for (j, x) in w.iter().enumerate() {
            if !(x.is_finite() && *x >= 0.0) {
                return Err(self.err(
                    &["select", "weights", &j.to_string()],
                    format!("weights[{j}] must be zero or positive, and finite, but is {}", fmt_value(*x)),
                    None,
                ));
            }
        }
        if w.iter().all(|x| *x == 0.0) {
            return Err(self.err(
                &["select", "weights"],
                "at least one weight must be positive, but all are 0".into(),
                None,
            ));
        }
        Ok(SelectRule::Weighted(w.to_vec()))
    }

    fn select(&self, raw: &SweepFile, objectives: usize) -> Result<SelectRule, DesignError> {
        let Some(s) = &raw.select else { return Ok(SelectRule::Lexicographic) };
        let rule = match s.rule {
            schema::RuleKey::Lexicographic => "lexicographic",
            schema::RuleKey::Weighted => "weighted",
            schema::RuleKey::Knee => "knee",
        };
        if objectives == 0 {
            return Err(self.err(
                &["select", "rule"],
                format!("rule `{rule}` ranks by objectives, but the sweep has no [[objective]]"),
                Some("add `[[objective]]` with `metric` and `sense`, or remove [select]".into()),
            ));
        }
        match (s.rule, &s.weights) {
            (schema::RuleKey::Weighted, None) => Err(self.err(
                &["select", "rule"],
                format!("rule `weighted` needs `weights`, one per [[objective]] ({objectives})"),
                Some(format!("add `weights = [{}]`", vec!["1.0"; objectives].join(", "))),
            )),
            (schema::RuleKey::Weighted, Some(w)) => self.weights(w, objectives),
            (_, Some(_)) => Err(self.err(
                &["select", "weights"],
                format!("`weights` are used by rule `weighted` only, but the rule is `{rule}`"),
                Some("remove `weights`, or set `rule = \"weighted\"`".into()),
            )),
            (schema::RuleKey::Knee, None) if objectives < 2 => Err(self.err(
                &["select", "rule"],
                format!("rule `knee` needs at least 2 objectives, but the sweep has {objectives}"),
                Some("use `rule = \"lexicographic\"`".into()),
            )),
            (schema::RuleKey::Knee, None) => Ok(SelectRule::Knee),
            (schema::RuleKey::Lexicographic, None) => Ok(SelectRule::Lexicographic),
        }
    }
}
