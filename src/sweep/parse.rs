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
//! objectives, and the plan's size. [`validate`] then checks each key and every value that
//! the plan can produce against the base design: that the key exists there and that its values
//! are in the key's physical range. Numeric axes are checked at their ends (every grid and
//! range value lies between them, and the design rules are intervals).

use std::path::{Path, PathBuf};

use super::metrics::{Constraint, Metric, Objective, Target};
use super::sample::{self, Plan};
use super::schema::{self, Sampler, Scale, SweepFile, VarySection};
use crate::design::error::{fmt_value, nearest, DesignError, SourceFile};
use crate::design::robustness::{self, Robustness};

/// A checked sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The file's schema version (always [`schema::SWEEP_SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// The base design as written, relative to the sweep file (see [`Sweep::base_path`]).
    pub base: String,
    pub sampler: Sampler,
    /// Seed of the stochastic samplers (0 when not given).
    pub seed: u32,
    /// Number of cases of the stochastic samplers; `None` for a grid.
    pub samples: Option<u64>,
    /// The parameters in file order (the `i`-th is the file's `[[vary]]` number `i`).
    pub params: Vec<Param>,
    pub target: Option<Target>,
    pub objectives: Vec<Objective>,
    pub constraints: Vec<Constraint>,
    /// The selection rule (`lexicographic` when `[select]` is absent).
    pub select: SelectRule,
    /// `[robustness]`: the spreads every case is also run over.
    pub robustness: Option<Robustness>,
}

impl Sweep {
    /// The base design's path: `base` relative to the directory of the sweep file at
    /// `sweep_path` (or as is when absolute).
    pub fn base_path(&self, sweep_path: &Path) -> PathBuf {
        let base = Path::new(&self.base);
        if base.is_absolute() {
            base.to_path_buf()
        } else {
            sweep_path.parent().unwrap_or(Path::new("")).join(base)
        }
    }

    /// The varied keys, in file order.
    pub fn keys(&self) -> impl Iterator<Item = &str> {
        self.params.iter().map(|p| p.key.as_str())
    }

    /// The case list. Infallible for a sweep from [`parse`], which has checked the size.
    pub fn plan(&self) -> Result<Plan, String> {
        Plan::new(self)
    }
}

/// One varied parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Canonical dotted key, e.g. `feed.channel[0].length_mm`.
    pub key: String,
    pub domain: Domain,
}

impl Param {
    /// The key's segments in the form [`SourceFile`] paths take (`["feed", "channel", "0",
    /// "length_mm"]`), for locating the key in the base design.
    pub fn key_path(&self) -> Vec<String> {
        key_segments(&self.key)
    }

    /// Whether the key takes names (`paper.grade`, …) rather than numbers.
    pub fn is_name(&self) -> bool {
        is_name_key(&self.key)
    }
}

/// A parameter's values as the sweep file gives them.
#[derive(Debug, Clone, PartialEq)]
pub enum Domain {
    /// Explicit values (all numbers or all names, no duplicates). A grid axis, or a discrete
    /// choice for the samplers.
    Values(Vec<ParamValue>),
    /// `count` evenly spaced values from `start` to `stop`, both included (grid only).
    Linspace { start: f64, stop: f64, count: u64 },
    /// `count` geometrically spaced values from `start` to `stop`, both included; the ends
    /// are values, not exponents, of one sign (grid only).
    Logspace { start: f64, stop: f64, count: u64 },
    /// `lo ≤ x ≤ hi`, sampled uniformly or log-uniformly (lhs and sobol only).
    Range { lo: f64, hi: f64, scale: Scale },
}

/// A parameter's value in one case.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    /// A number in the key's unit.
    Number(f64),
    /// A name: a catalog entry (`whatman-41`) or a variant (`tip`).
    Name(String),
}

impl ParamValue {
    /// The number, if this is one.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            ParamValue::Number(x) => Some(*x),
            ParamValue::Name(_) => None,
        }
    }

    /// The name, if this is one.
    pub fn as_name(&self) -> Option<&str> {
        match self {
            ParamValue::Number(_) => None,
            ParamValue::Name(s) => Some(s),
        }
    }
}

impl std::fmt::Display for ParamValue {
    /// Numbers in Rust's shortest round-trip form, names as they are.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamValue::Number(x) => write!(f, "{}", x + 0.0),
            ParamValue::Name(s) => f.write_str(s),
        }
    }
}

/// How the best design is chosen, and cases are ordered inside a Pareto front.
#[derive(Debug, Clone, PartialEq)]
pub enum SelectRule {
    /// Objectives compared in file order.
    Lexicographic,
    /// Weighted sum of normalised objectives, one weight per objective.
    Weighted(Vec<f64>),
    /// Farthest from the hyperplane through the first front's extreme points.
    Knee,
}

impl SelectRule {
    /// The rule's name as written in files.
    pub fn name(&self) -> &'static str {
        match self {
            SelectRule::Lexicographic => "lexicographic",
            SelectRule::Weighted(_) => "weighted",
            SelectRule::Knee => "knee",
        }
    }
}

/// The base design's keys, as the sweep sees them: whether a key exists and whether a value
/// is valid for it. Implemented by the design layer over a resolved base design; kept as a
/// trait so that the sweep core does not depend on how values are applied.
pub trait KeyCatalog {
    /// Whether the base design has `key` (canonical dotted form, e.g.
    /// `feed.channel[0].length_mm`; `feed.channel[3].length_mm` is unknown for a design with
    /// one channel).
    fn knows(&self, key: &str) -> bool;

    /// Check one value of `key`. `Err` carries the message as
    /// [`Rule::message`](crate::design::rules::Rule::message) words it: the rule broken and
    /// the value found (e.g. `must lie in [1e-6, 1000000] (…), but is -2`), or for a name
    /// the reason it is unknown.
    fn check(&self, key: &str, value: &ParamValue) -> Result<(), String>;

    /// The base design's value of the numeric `key`, in its unit (what a `[robustness]`
    /// spread perturbs), or why it has none.
    fn nominal(&self, key: &str) -> Result<f64, String> {
        Err(format!("the base design has no value for `{key}`"))
    }

    /// Keys to suggest for an unknown one ("did you mean"); none by default.
    fn keys(&self) -> Vec<String> {
        Vec::new()
    }
}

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

impl Domain {
    /// The name of the domain's list in the file (`values`, `linspace`, …).
    pub fn list_name(&self) -> &'static str {
        match self {
            Domain::Values(_) => "values",
            Domain::Linspace { .. } => "linspace",
            Domain::Logspace { .. } => "logspace",
            Domain::Range { .. } => "range",
        }
    }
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

/// Keys whose values are names: the string-valued keys of the design schema.
const NAME_KEYS: [&str; 8] = [
    "paper.grade",
    "tape.kind",
    "fluid.kind",
    "feed.side",
    "feed.channel[].grade",
    "environment.gravity",
    "solver.fidelity",
    "solver.beam_mode",
];

/// Whether the design key `key` (canonical dotted form) takes names.
pub fn is_name_key(key: &str) -> bool {
    let mut pattern = String::with_capacity(key.len());
    let mut in_index = false;
    for c in key.chars() {
        match c {
            '[' => {
                in_index = true;
                pattern.push('[');
            }
            ']' => {
                in_index = false;
                pattern.push(']');
            }
            _ if in_index => {}
            _ => pattern.push(c),
        }
    }
    NAME_KEYS.contains(&pattern.as_str())
}

/// `feed.channel[0].length_mm` → `["feed", "channel", "0", "length_mm"]`.
pub fn key_segments(key: &str) -> Vec<String> {
    let mut out = Vec::new();
    for part in key.split('.') {
        match part.split_once('[') {
            Some((name, rest)) => {
                out.push(name.to_string());
                for index in rest.split('[') {
                    out.push(index.trim_end_matches(']').to_string());
                }
            }
            None => out.push(part.to_string()),
        }
    }
    out
}

/// Check the syntax of a dotted key and return its canonical form (indices without leading
/// zeros). Segments are names of letters, digits, `_` and `-` starting with a letter, each
/// optionally followed by `[n]`.
pub fn canonical_key(key: &str) -> Result<String, String> {
    let bad = || format!("`{key}` is not a dotted design key (like `strip.length_mm` or `feed.channel[0].length_mm`)");
    if key.is_empty() {
        return Err("the key is empty; give a dotted design key like `strip.length_mm`".into());
    }
    let mut out = String::with_capacity(key.len());
    for (n, part) in key.split('.').enumerate() {
        let (name, indices) = match part.find('[') {
            Some(at) => (&part[..at], &part[at..]),
            None => (part, ""),
        };
        let mut chars = name.chars();
        let starts_with_letter = chars.next().is_some_and(|c| c.is_ascii_alphabetic());
        if !starts_with_letter || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
            return Err(bad());
        }
        if n > 0 {
            out.push('.');
        }
        out.push_str(name);
        let mut rest = indices;
        while !rest.is_empty() {
            let Some(close) = rest.find(']') else { return Err(bad()) };
            let digits = rest.get(1..close).ok_or_else(bad)?;
            if !rest.starts_with('[') || digits.is_empty() || !digits.chars().all(|c| c.is_ascii_digit()) {
                return Err(bad());
            }
            let index: usize = digits.parse().map_err(|_| bad())?;
            out.push_str(&format!("[{index}]"));
            rest = &rest[close + 1..];
        }
    }
    Ok(out)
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
            return Err(self.err(at, message, None));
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
        let key = canonical_key(&v.key).map_err(|m| self.err(&["vary", &si, "key"], m, None))?;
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

    /// The one domain a `[[vary]]` gives (`values`, `linspace`, `logspace` or `range`), by name.
    fn domain_list<'v>(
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
    fn check_domain_kind(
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
    fn value_element(&self, at: &[&str], j: usize, v: &toml::Value) -> Result<ParamValue, DesignError> {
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

    fn values(&self, si: &str, key: &str, list: &[toml::Value], name_key: bool) -> Result<Domain, DesignError> {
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

    fn spaced(&self, si: &str, key: &str, which: &str, list: &[toml::Value]) -> Result<Domain, DesignError> {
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
    fn spaced_count(&self, at: &[&str], which: &str, value: &toml::Value) -> Result<u64, DesignError> {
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

    fn range(&self, si: &str, key: &str, list: &[toml::Value], scale: Scale) -> Result<Domain, DesignError> {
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

/// Whether two values are the same case value (numbers by value, `0 == -0`).
fn same(a: &ParamValue, b: &ParamValue) -> bool {
    match (a, b) {
        (ParamValue::Number(x), ParamValue::Number(y)) => x == y,
        (ParamValue::Name(x), ParamValue::Name(y)) => x == y,
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys() {
        assert_eq!(canonical_key("feed.channel[00].length_mm").unwrap(), "feed.channel[0].length_mm");
        assert_eq!(key_segments("feed.channel[2].length_mm"), ["feed", "channel", "2", "length_mm"]);
        for bad in ["", "strip.", ".x", "a..b", "feed.channel[].x", "feed.channel[a]", "x[1", "9lives", "a b"] {
            assert!(canonical_key(bad).is_err(), "{bad:?} accepted");
        }
        assert!(is_name_key("feed.channel[3].grade"));
        assert!(is_name_key("paper.grade"));
        assert!(!is_name_key("paper.thickness_um"));
        assert!(!is_name_key("feed.channel[0].length_mm"));
    }
}
