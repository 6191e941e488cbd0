//! The command-line tests, one binary: one module per former `tests/*.rs` file that runs the
//! `bmac` binary (`assert_cmd`, or `CARGO_BIN_EXE_bmac`). The library-only tests are in
//! `tests/it/`. Run one module with `cargo test --release --test cli MODULE::`.

#[path = "../common/mod.rs"]
mod common;

mod bad_inputs;
mod cli;
mod determinism;
mod dynamic_stepping;
mod extremes;
mod facing_gap;
mod fit;
mod fit_incline;
mod implausible;
mod json_schemas;
mod output_defects;
mod regression;
mod reproduce;
mod robust_intervals;
mod robust_percentiles;
mod run_animation;
mod run_plots;
mod sensitivity;
mod stdout_pipe;
mod sweep_cli;
mod sweep_cost;
mod sweep_roundtrip;
mod sweep_sizing;
mod vtk_budget;
