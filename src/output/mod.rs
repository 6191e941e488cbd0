//! Results to the outside world: readable summaries, JSON, CSV, plots, VTK animations, and
//! atomic file writes.

pub mod animation;
pub mod atomic;
pub mod csv;
pub mod folder;
pub mod json;
pub mod plot;
pub mod run_plots;
pub mod sensitivity;
pub mod table;
pub mod vtk;
pub mod vtk_size;

pub use atomic::write_atomic;
