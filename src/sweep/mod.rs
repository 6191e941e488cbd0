//! Design-space sweeps (issue 13). The pure-logic core: the sweep file, the case plan, stable
//! case ids, metrics and constraints, Pareto ranks and the selection rules, which reach the
//! base design only through [`KeyCatalog`]. Around it: [`base`] (the base design's keys and
//! hash), [`engine`] (running a case on the resolved base and writing its row), [`results`]
//! (the columns, reading and rewriting rows), [`run`] (the run, resume, merge and rank
//! pipelines, with memory flat in the rows), [`size`] (inverse sizing of one key) and
//! [`sensitivity`] (Sobol indices over a sweep's Saltelli sweep), [`study`] (a sweep file
//! loaded and checked against its base design, for every command that reads one),
//! [`sidecar`] (the `.sweep` file beside a results file: what its rows were computed from)
//! and [`status`] (how a case ended).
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
pub mod compare;
pub mod cost;
pub mod engine;
pub mod metrics;
pub mod objectives;
pub mod pareto;
pub mod parse;
pub mod results;
pub mod retarget;
pub mod run;
pub mod sample;
pub mod schema;
pub mod select;
pub mod sensitivity;
pub mod sidecar;
pub mod spec;
pub mod status;
pub mod study;
pub mod validate;

pub use case_id::case_id;
pub use metrics::{CaseMetrics, Metric, Sense};
pub use objectives::{evaluate, Constraint, Feasibility, Objective, Target};
pub use pareto::{ranks, ObjectiveTable};
pub use parse::{load, parse};
pub use sample::{Case, Plan, PlanError, MAX_CASES};
pub use schema::{Sampler, Scale, SWEEP_SCHEMA_VERSION};
pub use select::{rank, top, Ranking, Top};
pub use spec::{Domain, KeyCatalog, Param, ParamValue, SelectRule, Sweep};
pub use status::CaseStatus;
pub use validate::validate;
