//! Capillary flow along the feed path: the exact Lucas–Washburn path model and its fields, the
//! HSMAC grid and solver, and the driver that runs the solver over time.

pub mod evaporation;
pub mod fields;
pub mod grid;
pub mod hsmac;
pub mod network;
pub mod path;
pub mod richards;
pub mod run;
pub mod strip_head;
pub mod washburn;

pub use path::{FeedPath, PathSegment};
pub use washburn::WashburnPath;
