//! The domains of `[[vary]]` parameters: one list by name (`values`, `linspace`, `logspace` or
//! `range`), each element checked for its kind, count and range, names only for name keys,
//! and no value given twice.

use super::{describe, number, Checker, DOMAINS};
use crate::design::error::{fmt_value, DesignError};
use crate::sweep::schema::{Sampler, Scale, VarySection};
use crate::sweep::spec::{Domain, ParamValue};

impl Checker<'_> {
    /// The one domain a `[[vary]]` gives (`values`, `linspace`, `logspace` or `range`), by name.
    pub(super) fn domain_list<'v>(
        &self,
        si: &str,
        key: &str,
        v: &'v VarySection,
        sampler: Sampler,
    ) -> Result<(&'static str, &'v Vec<toml::Value>), DesignError> {
        let given: Vec<(&str, &Vec<toml::Value>)> = [&v.values, &v.linspace, &v.logspace, &v.range]
            .into_iter()
            .zip(DOMAINS)
            .filter_map(|(list, name)| list.as_ref().map(|l| (name, l)))
            .collect();
        Ok(match given.as_slice() {
            [] => {
                return Err(self.err(
                    &["vary", si],
                    format!("`{key}` has no values: give one of `values`, `linspace`, `logspace` or `range`"),
                    Some(format!("e.g. `values = [1.0, 2.0]`, or `linspace = [start, stop, count]`{}", match sampler {
                        Sampler::Grid => "",
                        _ => ", or `range = [lo, hi]`",
                    })),
                ))
            }
            [one] => *one,
            [first, second, ..] => {
                return Err(self.err(
                    &["vary", si, second.0],
                    format!(
                        "`{}` and `{}` are both given for `{key}`; give exactly one of `values`, `linspace`, `logspace` or `range`",
                        first.0, second.0
                    ),
                    None,
                ))
            }
        })
    }

    /// The domain must suit the key and the sampler: `scale` only with `range`, names only in
    /// `values`, grids for the grid sampler and ranges for lhs and sobol.
    pub(super) fn check_domain_kind(
        &self,
        si: &str,
        key: &str,
        (which, has_scale): (&str, bool),
        name_key: bool,
        sampler: Sampler,
    ) -> Result<(), DesignError> {
        if has_scale && which != "range" {
            return Err(self.err(
                &["vary", si, "scale"],
                format!("`scale` applies to `range` only, but `{key}` has `{which}`"),
                Some(if which == "linspace" {
                    "use `logspace` for a log-spaced grid".into()
                } else {
                    "remove `scale`".to_string()
                }),
            ));
        }
        if name_key && which != "values" {
            return Err(self.err(
                &["vary", si, which],
                format!("`{key}` takes names, which are listed with `values = [\"...\", ...]`, not `{which}`"),
                None,
            ));
        }
        match (sampler, which) {
            (Sampler::Grid, "range") => {
                return Err(self.err(
                    &["vary", si, "range"],
                    "`range` is for the lhs and sobol samplers; a grid takes `values`, `linspace` or `logspace`".into(),
                    Some("use `linspace = [lo, hi, count]`, or set `sampler = \"lhs\"`".into()),
                ))
            }
            (Sampler::Lhs | Sampler::Sobol, "linspace" | "logspace") => {
                return Err(self.err(
                    &["vary", si, which],
                    format!(
                        "`{which}` is a grid axis; the {} sampler takes `range = [lo, hi]` or `values`",
                        sampler.name()
                    ),
                    Some(if which == "logspace" {
                        "use `range = [lo, hi]` with `scale = \"log\"`".into()
                    } else {
                        "use `range = [lo, hi]`".to_string()
                    }),
                ))
            }
            _ => {}
        }
        Ok(())
    }

    /// Element `j` of `values`: a number or a name.
    pub(super) fn value_element(&self, at: &[&str], j: usize, v: &toml::Value) -> Result<ParamValue, DesignError> {
        match v {
            toml::Value::String(s) => Ok(ParamValue::Name(s.clone())),
            toml::Value::Integer(_) | toml::Value::Float(_) => {
                Ok(ParamValue::Number(number(v).map_err(|m| self.err(at, format!("values[{j}] {m}"), None))?))
            }
            other => Err(self.err(
                at,
                format!("values[{j}] must be a number or a name (a string), but is {}", describe(other)),
                None,
            )),
        }
    }

    pub(super) fn values(
        &self,
        si: &str,
        key: &str,
        list: &[toml::Value],
        name_key: bool,
    ) -> Result<Domain, DesignError> {
        if list.is_empty() {
            return Err(self.err(
                &["vary", si, "values"],
                format!("empty range: `values` of `{key}` is empty"),
                Some("list at least one value".into()),
            ));
        }
        let mut out: Vec<ParamValue> = Vec::with_capacity(list.len());
        for (j, v) in list.iter().enumerate() {
            let sj = j.to_string();
            let at = ["vary", si, "values", sj.as_str()];
            let value = self.value_element(&at, j, v)?;
            let is_name = matches!(value, ParamValue::Name(_));
            if let Some(first) = out.first() {
                let first_is_name = matches!(first, ParamValue::Name(_));
                if first_is_name != is_name {
                    let kind = |n: bool| if n { "a name" } else { "a number" };
                    return Err(self.err(
                        &at,
                        format!(
                            "values mix numbers and names: values[0] is {}, values[{j}] is {}",
                            kind(first_is_name),
                            describe(v)
                        ),
                        None,
                    ));
                }
            }
            if name_key && !is_name {
                return Err(self.err(
                    &at,
                    format!("`{key}` takes names (strings), but values[{j}] is {}", describe(v)),
                    Some("quote the names: `values = [\"...\"]`".into()),
                ));
            }
            if !name_key && is_name {
                return Err(self.err(&at, format!("`{key}` takes numbers, but values[{j}] is {}", describe(v)), None));
            }
            if let Some(k) = out.iter().position(|o| same(o, &value)) {
                return Err(self.err(
                    &at,
                    format!("duplicate value: values[{j}] = {} repeats values[{k}]", value),
                    Some("each value makes one case; list it once".into()),
                ));
            }
            out.push(value);
        }
        Ok(Domain::Values(out))
    }

    pub(super) fn spaced(&self, si: &str, key: &str, which: &str, list: &[toml::Value]) -> Result<Domain, DesignError> {
        if list.len() != 3 {
            return Err(self.err(
                &["vary", si, which],
                format!("`{which}` takes [start, stop, count], but has {} element(s)", list.len()),
                None,
            ));
        }
        let elem = |j: usize, what: &str| -> Result<f64, DesignError> {
            number(&list[j]).map_err(|m| self.err(&["vary", si, which, &j.to_string()], format!("{what} {m}"), None))
        };
        let start = elem(0, "start")?;
        let stop = elem(1, "stop")?;
        let count_at = ["vary", si, which, "2"];
        let count = self.spaced_count(&count_at, which, &list[2])?;
        if which == "logspace" && (start == 0.0 || stop == 0.0 || (start < 0.0) != (stop < 0.0)) {
            let (j, what, v) = if start == 0.0 { (0, "start", start) } else { (1, "stop", stop) };
            return Err(self.err(
                &["vary", si, which, &j.to_string()],
                format!(
                    "a log range must not reach or cross zero, but runs from {} to {} ({what} = {})",
                    fmt_value(start),
                    fmt_value(stop),
                    fmt_value(v)
                ),
                Some("give both ends the same sign, away from zero; or use `linspace`".into()),
            ));
        }
        if count == 1 && start != stop {
            return Err(self.err(
                &count_at,
                format!("a count of 1 gives only start = {}, never stop = {}", fmt_value(start), fmt_value(stop)),
                Some("use `values = [x]` for a single value, or a count of 2 or more".into()),
            ));
        }
        if count > 1 && start == stop {
            return Err(self.err(
                &["vary", si, which, "1"],
                format!("empty range: start and stop are both {} for {count} values of `{key}`", fmt_value(start)),
                None,
            ));
        }
        Ok(if which == "linspace" {
            Domain::Linspace { start, stop, count }
        } else {
            Domain::Logspace { start, stop, count }
        })
    }

    /// The count of a `linspace` or `logspace`: a whole number of at least 1.
    pub(super) fn spaced_count(&self, at: &[&str], which: &str, value: &toml::Value) -> Result<u64, DesignError> {
        match value {
            toml::Value::Integer(n) if *n >= 1 => Ok(*n as u64),
            toml::Value::Integer(n) => Err(self.err(
                at,
                format!("count must be at least 1, but is {n}"),
                Some(format!("`{which} = [start, stop, count]`: count is the number of values")),
            )),
            other => Err(self.err(at, format!("count must be a whole number, but is {}", describe(other)), None)),
        }
    }

    pub(super) fn range(&self, si: &str, key: &str, list: &[toml::Value], scale: Scale) -> Result<Domain, DesignError> {
        if list.len() != 2 {
            return Err(self.err(
                &["vary", si, "range"],
                format!("`range` takes [lo, hi], but has {} element(s)", list.len()),
                None,
            ));
        }
        let elem = |j: usize, what: &str| -> Result<f64, DesignError> {
            number(&list[j]).map_err(|m| self.err(&["vary", si, "range", &j.to_string()], format!("{what} {m}"), None))
        };
        let lo = elem(0, "lo")?;
        let hi = elem(1, "hi")?;
        if lo >= hi {
            return Err(self.err(
                &["vary", si, "range", "1"],
                format!(
                    "empty range: lo must be less than hi, but `{key}` has range = [{}, {}]",
                    fmt_value(lo),
                    fmt_value(hi)
                ),
                None,
            ));
        }
        if scale == Scale::Log && lo <= 0.0 && hi >= 0.0 {
            let j = if lo == 0.0 || hi > 0.0 { 0 } else { 1 };
            return Err(self.err(
                &["vary", si, "range", &j.to_string()],
                format!(
                    "a log range must not reach or cross zero, but `{key}` has range = [{}, {}]",
                    fmt_value(lo),
                    fmt_value(hi)
                ),
                Some("give both ends the same sign, away from zero; or drop `scale = \"log\"`".into()),
            ));
        }
        Ok(Domain::Range { lo, hi, scale })
    }
}

/// Whether two values are the same case value (numbers by value, `0 == -0`).
fn same(a: &ParamValue, b: &ParamValue) -> bool {
    match (a, b) {
        (ParamValue::Number(x), ParamValue::Number(y)) => x == y,
        (ParamValue::Name(x), ParamValue::Name(y)) => x == y,
        _ => false,
    }
}
