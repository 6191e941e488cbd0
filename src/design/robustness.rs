//! `[robustness]` of a design or sweep file, checked: the sample count, the distribution, the
//! master seed and the relative spread of each perturbed key.
//!
//! [`parse`] checks what the table says by itself (a sample count in `1 ..= 65536`, spreads
//! zero or positive and finite, well-formed keys); [`check_keys`] checks each key against a
//! resolved design: it must be a numeric key the design has a value for (its own, or the one
//! its grade, kind or the key's default supplies: that resolved value is the nominal one the
//! spread perturbs), and a lognormal spread needs a positive nominal value. Every error is a
//! located [`DesignError`] at the key's line and column.

use super::error::{fmt_value, DesignError, SourceFile};
use super::schema::{DistributionKey, RobustnessSection, StreamsKey};

/// The most samples per design: `sobol_burley` draws points of index below 2¹⁶.
pub const MAX_SAMPLES: u64 = 1 << 16;

/// The distribution of a perturbed property.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Distribution {
    /// `X = x₀ exp(σ z)`, `σ = √ln(1 + cv²)`: median `x₀`, relative standard deviation `cv`.
    Lognormal,
    /// `X = x₀ + cv |x₀| z`: mean `x₀`, standard deviation `cv |x₀|`.
    Normal,
}

impl Distribution {
    /// The name as written in files.
    pub fn name(self) -> &'static str {
        match self {
            Distribution::Lognormal => "lognormal",
            Distribution::Normal => "normal",
        }
    }
}

/// Whether the designs of a sweep share their samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Streams {
    /// Common random numbers (the default): sample `i` of every design draws the same
    /// uniforms for each key, from `(seed, key, i)`, so two designs are compared on the same
    /// paper.
    #[default]
    Common,
    /// Each design draws its own stream, from `(seed, case id or design hash, i)`.
    Independent,
}

impl Streams {
    /// The name as written in files.
    pub fn name(self) -> &'static str {
        match self {
            Streams::Common => "common",
            Streams::Independent => "independent",
        }
    }
}

/// One perturbed key.
#[derive(Debug, Clone, PartialEq)]
pub struct Spread {
    /// Dotted design key, e.g. `paper.washburn_mm2_per_s`.
    pub key: String,
    /// Relative standard deviation (0.1 for 10 %).
    pub relative_sd: f64,
}

/// A checked `[robustness]` table. The spreads are in key order (the file's table is a map);
/// spread `d` is dimension `d` of the sample stream.
#[derive(Debug, Clone, PartialEq)]
pub struct Robustness {
    pub samples: u32,
    pub distribution: Distribution,
    /// Master seed (0 when not given).
    pub seed: u64,
    pub spreads: Vec<Spread>,
    /// The key of the sample stream, when the file gives one (`stream_id`): a design's run
    /// draws from the stream of (seed, stream_id), by default (seed, design hash).
    pub stream_id: Option<String>,
    /// Whether designs share their samples.
    pub streams: Streams,
}

/// The path of a spread's value in the file.
fn spread_path(key: &str) -> [&str; 3] {
    ["robustness", "relative_sd", key]
}

/// Check the table by itself.
pub fn parse(raw: &RobustnessSection, file: &SourceFile) -> Result<Robustness, DesignError> {
    if raw.samples == 0 || raw.samples > MAX_SAMPLES {
        return Err(file.error(
            &["robustness", "samples"],
            format!("must lie in [1, {MAX_SAMPLES}], but is {}", raw.samples),
            Some("e.g. `samples = 256` (a power of two balances the Sobol points best)".into()),
        ));
    }
    if raw.relative_sd.len() > sobol_burley::NUM_DIMENSIONS as usize {
        return Err(file.error(
            &["robustness", "relative_sd"],
            format!(
                "at most {} keys can carry a spread, but {} do",
                sobol_burley::NUM_DIMENSIONS,
                raw.relative_sd.len()
            ),
            None,
        ));
    }
    let mut spreads = Vec::with_capacity(raw.relative_sd.len());
    for (key, &sd) in &raw.relative_sd {
        if !(sd.is_finite() && sd >= 0.0) {
            return Err(file.error(
                &spread_path(key),
                format!("a relative standard deviation must be zero or positive, and finite, but is {}", fmt_value(sd)),
                Some("write 0.1 for a 10 % spread".into()),
            ));
        }
        spreads.push(Spread { key: key.clone(), relative_sd: sd });
    }
    let distribution = match raw.distribution {
        DistributionKey::Lognormal => Distribution::Lognormal,
        DistributionKey::Normal => Distribution::Normal,
    };
    if raw.stream_id.as_ref().is_some_and(|s| s.trim().is_empty()) {
        return Err(file.error(
            &["robustness", "stream_id"],
            "must not be empty".into(),
            Some("omit it to draw the design's own stream (its hash)".into()),
        ));
    }
    let samples = raw.samples as u32;
    let stream_id = raw.stream_id.clone();
    let streams = match raw.streams {
        StreamsKey::Common => Streams::Common,
        StreamsKey::Independent => Streams::Independent,
    };
    Ok(Robustness { samples, distribution, seed: raw.seed.unwrap_or(0), spreads, stream_id, streams })
}

/// Check every key against a design: `nominal(key)` gives the key's resolved value in its
/// unit, or why it has none (unknown key, a name or count key, an optional key not given).
pub fn check_keys(
    r: &Robustness,
    file: &SourceFile,
    nominal: impl Fn(&str) -> Result<f64, super::apply::KeyError>,
    known: &[String],
) -> Result<(), DesignError> {
    for s in &r.spreads {
        let value = nominal(&s.key).map_err(|m| {
            let help = super::error::nearest(&s.key, known.iter().map(String::as_str))
                .filter(|k| *k != s.key)
                .map(|k| format!("did you mean `{k}`?"))
                .unwrap_or_else(|| "any numeric design key can carry a spread; `bmac check` lists them".into());
            file.error(&spread_path(&s.key), format!("cannot carry a spread: {m}"), Some(help))
        })?;
        if r.distribution == Distribution::Lognormal && s.relative_sd > 0.0 && (value.is_nan() || value <= 0.0) {
            return Err(file.error(
                &spread_path(&s.key),
                format!("a lognormal spread needs a positive nominal value, but `{}` is {}", s.key, fmt_value(value)),
                Some("use `distribution = \"normal\"`".into()),
            ));
        }
    }
    Ok(())
}
