//! The sweep file as written: schema version 1.
//!
//! Like the design schema, every struct denies unknown keys and there is no `flatten` and no
//! untagged enum, so that serde reports unknown keys and variants with their spans (and
//! [`SourceFile::toml_error`](crate::design::SourceFile::toml_error) adds "did you mean").
//! Parameter lists (`values`, `linspace`, `logspace`, `range`) are read as raw TOML values and
//! checked element by element in [`parse`](mod@super::parse), so that a bad element is reported at
//! its own line and column.

use serde::{Deserialize, Serialize};

use super::metrics::{Metric, Sense};

/// The current (and only) sweep schema version.
pub const SWEEP_SCHEMA_VERSION: u32 = 1;

/// A whole sweep file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    pub schema_version: u32,
    /// The base design, relative to the sweep file.
    pub base: String,
    /// How the cases are drawn. Default `grid`.
    #[serde(default)]
    pub sampler: Sampler,
    /// Seed of the stochastic samplers. Default 0.
    pub seed: Option<u32>,
    /// Number of cases of the stochastic samplers.
    pub samples: Option<u64>,
    /// The parameters, in file order.
    #[serde(default)]
    pub vary: Vec<VarySection>,
    pub target: Option<TargetSection>,
    #[serde(default)]
    pub objective: Vec<ObjectiveSection>,
    #[serde(default)]
    pub constraint: Vec<ConstraintSection>,
    pub select: Option<SelectSection>,
    /// `[robustness]`: every case is also run over these samples.
    pub robustness: Option<crate::design::schema::RobustnessSection>,
}

/// How the cases are drawn.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Sampler {
    /// Full factorial over `values`, `linspace` and `logspace` axes.
    #[default]
    Grid,
    /// Latin hypercube with `samples` points.
    Lhs,
    /// Owen-scrambled Sobol sequence with `samples` points.
    Sobol,
    /// The Saltelli design of `bmac sensitivity` over the `range` parameters: `samples` rows
    /// of `k + 2` runs each. Not written in files: `bmac sensitivity` derives it from a sweep.
    #[serde(skip)]
    Saltelli,
}

impl Sampler {
    /// The name as written in the file.
    pub fn name(self) -> &'static str {
        match self {
            Sampler::Grid => "grid",
            Sampler::Lhs => "lhs",
            Sampler::Sobol => "sobol",
            Sampler::Saltelli => "saltelli",
        }
    }

    /// Whether the sampler draws `samples` points from `range`s (lhs, sobol, saltelli).
    pub fn is_stochastic(self) -> bool {
        self != Sampler::Grid
    }
}

/// `[[vary]]`: one parameter. Exactly one of `values`, `linspace`, `logspace`, `range`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VarySection {
    /// Dotted key of the base design, e.g. `feed.channel[0].length_mm`.
    pub key: String,
    /// Explicit values: all numbers, or all names.
    pub values: Option<Vec<toml::Value>>,
    /// `[start, stop, count]`, evenly spaced, both ends included.
    pub linspace: Option<Vec<toml::Value>>,
    /// `[start, stop, count]`, geometrically spaced (the ends are values, not exponents).
    pub logspace: Option<Vec<toml::Value>>,
    /// `[lo, hi]` for the samplers.
    pub range: Option<Vec<toml::Value>>,
    /// How a `range` is sampled. Default `linear`.
    pub scale: Option<Scale>,
}

/// How a `range` maps the unit interval.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scale {
    /// Uniform in the value.
    #[default]
    Linear,
    /// Uniform in the logarithm of the value.
    Log,
}

/// `[target]` (the design file's table).
pub use crate::design::schema::TargetSection;

/// `[[objective]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSection {
    pub metric: Metric,
    pub sense: Sense,
}

/// `[[constraint]]`: `min` and/or `max`, both inclusive.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ConstraintSection {
    pub metric: Metric,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// The selection rule.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RuleKey {
    #[default]
    Lexicographic,
    Weighted,
    Knee,
}

/// `[select]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SelectSection {
    #[serde(default)]
    pub rule: RuleKey,
    /// One weight per `[[objective]]`, for `rule = "weighted"`.
    pub weights: Option<Vec<f64>>,
}
