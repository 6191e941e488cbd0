//! Results to the outside world: readable summaries, JSON, CSV, and atomic file writes.

pub mod atomic;
pub mod csv;
pub mod json;
pub mod plot;
pub mod table;
pub mod vtk;

pub use atomic::write_atomic;
