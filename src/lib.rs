//! bmac: design paper-microfluidic B-MaC valves.
//!
//! A B-MaC is a strip of filter paper laminated to tape and clamped at one end. Liquid wicks
//! into the paper, the paper swells and softens, the strip curls toward the tape, and its tip
//! closes a gap. This crate models that with an exact reduced model (Lucas–Washburn front,
//! Timoshenko bilayer, exact arcs) and the coupled HSMAC–FDM model of Kumar et al.,
//! *Micro* 2023, 3, 785, as corrected in the project's physics brief.
//!
//! Layers, lowest first (`tests/it/architecture.rs` checks that no module imports one above
//! it): [`numerics`] and [`files`] (atomic writes that never replace a file unless asked, and
//! output-folder checks); [`materials`]; [`flow`] and [`beam`]; [`sim`] (the model choice and
//! the solvers) — these are physics and numerics with plain typed inputs, no files and no
//! terminal; [`design`] turns TOML files into those inputs, [`calibrate`] fits them to
//! measurements and [`analytic`] holds the closed forms that tests and benchmarks compare
//! against; [`robust`] (samples and their statistics) and [`reproduce`] (the seed paper's
//! results as a typed report); [`sweep`] (plans, ranking, sizing, sensitivity); [`output`]
//! (tables, CSV, JSON, VTK and plots, formatting only); [`cli`] wires them together.

pub mod analytic;
pub mod beam;
pub mod calibrate;
pub mod cli;
pub mod design;
pub mod files;
pub mod flow;
pub mod materials;
pub mod numerics;
pub mod output;
pub mod reproduce;
pub mod robust;
pub mod sim;
pub mod size;
pub mod sweep;
