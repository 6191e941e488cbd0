//! The library's integration tests, one binary (one link of the library): one module per
//! former `tests/*.rs` file that calls the library only. The tests that run the `bmac` binary
//! are in `tests/cli/`. Run one module with `cargo test --release --test it MODULE::`.

#[path = "../common/mod.rs"]
mod common;
#[path = "../fuzz_support/mod.rs"]
mod fuzz_support;
#[path = "../vtk_support/mod.rs"]
mod vtk_support;

mod architecture;
mod beam;
mod coupled;
mod curled_head;
mod dynamic_reference;
mod envelope;
mod evaporation;
mod fuzz;
mod hsmac;
mod network;
mod permeability;
mod plot;
mod reduced_model;
mod richards;
mod robustness;
mod self_contact;
mod sweep_file;
mod sweep_plan;
mod sweep_rank;
mod sweep_top;
mod vtk;
mod vtk_clients;
