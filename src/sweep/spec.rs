//! A checked sweep: its varied parameters, their domains and values, the rule that picks the
//! best design, and the trait through which the base design's keys are checked.

use std::path::{Path, PathBuf};

use super::objectives::{Constraint, Objective, Target};
use super::sample::Plan;
use super::schema::{Sampler, Scale};
use crate::design::apply::KeyError;
use crate::design::keys::{is_name_key, key_segments};
use crate::design::robustness::Robustness;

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
    pub fn plan(&self) -> Result<Plan, super::sample::PlanError> {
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
    fn check(&self, key: &str, value: &ParamValue) -> Result<(), KeyError>;

    /// The base design's value of the numeric `key`, in its unit (what a `[robustness]`
    /// spread perturbs), or why it has none.
    fn nominal(&self, key: &str) -> Result<f64, KeyError> {
        Err(KeyError::NoValue(key.to_string()))
    }

    /// Keys to suggest for an unknown one ("did you mean"); none by default.
    fn keys(&self) -> Vec<String> {
        Vec::new()
    }
}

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
