//! bmac: design paper-microfluidic B-MaC valves.
//!
//! A B-MaC is a strip of filter paper laminated to tape and clamped at one end. Liquid wicks
//! into the paper, the paper swells and softens, the strip curls toward the tape, and its tip
//! closes a gap. This crate models that with an exact reduced model (Lucas–Washburn front,
//! Timoshenko bilayer, exact arcs) and the coupled HSMAC–FDM model of Kumar et al.,
//! *Micro* 2023, 3, 785, as corrected in the project's physics brief.
//!
//! Layers: [`materials`], [`flow`], [`beam`] and [`sim`] are physics and numerics with plain
//! typed inputs; [`design`] turns TOML files into those inputs; [`output`] turns results into
//! tables, CSV and JSON; [`files`] is the ground floor of file output (atomic writes that never
//! replace a file unless asked, and output-folder checks), used by `sweep`, `output` and `cli`;
//! [`cli`] wires them together. [`analytic`] holds the closed forms that
//! tests and benchmarks compare against.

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
pub mod sweep;
