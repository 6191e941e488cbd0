//! Robustness: how the paper's sheet-to-sheet variation spreads a design's actuation time and
//! travel ([`eval`], [`stats`], over the seeded sample [`stream`]). Above the physics layers
//! (it applies design keys through the design layer and runs [`crate::sim`]) and below
//! `sweep`, which uses it; the Sobol sensitivity built on sweeps lives in `sweep/sensitivity.rs`.

pub mod eval;
pub mod stats;
pub mod stream;

pub use eval::{evaluate, outcomes, SampleError, SampleFailure};
pub use stats::{paired_difference, paired_quantile_difference, proportion, quantile, RobustSummary, SampleOutcome};
