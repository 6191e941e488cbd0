//! Results to the outside world: readable summaries, JSON, CSV, plots and VTK animations. The
//! atomic file writes they use live one floor down, in [`crate::files`].

pub mod animation;
pub mod csv;
pub mod fit;
pub mod json;
pub mod plot;
pub mod reproduce;
pub mod run_plots;
pub mod sensitivity;
pub mod size_report;
pub mod sweep_reports;
pub mod table;
pub mod vtk;
pub mod vtk_size;
