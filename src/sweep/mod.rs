//! Design-space sweeps (issue 13), the pure-logic core: the sweep file, the case plan, stable
//! case ids, metrics and constraints, Pareto ranks and the selection rules. Nothing here runs
//! a simulation or reads a design: the base design is reached through [`KeyCatalog`], and the
//! caller supplies each case's [`CaseMetrics`].
//!
//! The flow a `bmac sweep` command follows:
//!
//! 1. [`load`] (or [`parse()`]) the sweep file into a [`Sweep`]; [`validate`] its keys and values
//!    against the base design (resolved from [`Sweep::base_path`]) through a [`KeyCatalog`].
//!    Every error is a located [`DesignError`](crate::design::DesignError).
//! 2. [`Sweep::plan`] gives the [`Plan`]: `plan.len()` cases, case `k` by `plan.case(k)` on
//!    its own (shards and resumed runs need no other case), its id by `plan.case_id(&case,
//!    base_hash)`.
//! 3. For each case the caller applies the values to the resolved base, runs it, and fills a
//!    [`CaseMetrics`]; [`evaluate`] gives `feasible` and `violated`.
//! 4. An [`ObjectiveTable`] of the feasible cases' objective values (pushed in any order with
//!    their case indices) goes to [`rank`], which gives the Pareto ranks, the ranked order and
//!    the selected design under the sweep's [`SelectRule`].

pub mod base;
pub mod case_id;
pub mod engine;
pub mod metrics;
pub mod pareto;
pub mod parse;
pub mod results;
pub mod run;
pub mod sample;
pub mod schema;
pub mod select;
pub mod size;

pub use case_id::case_id;
pub use metrics::{evaluate, CaseMetrics, Constraint, Feasibility, Metric, Objective, Sense, Target};
pub use pareto::{ranks, ObjectiveTable};
pub use parse::{load, parse, validate, Domain, KeyCatalog, Param, ParamValue, SelectRule, Sweep};
pub use sample::{Case, Plan, MAX_CASES};
pub use schema::{Sampler, Scale, SWEEP_SCHEMA_VERSION};
pub use select::{rank, top, Ranking, Top};
