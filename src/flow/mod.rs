//! Capillary flow along the feed path: the exact Lucas–Washburn path model and the HSMAC
//! solver.

pub mod grid;
pub mod hsmac;
pub mod path;
pub mod washburn;

pub use path::{FeedPath, PathSegment};
pub use washburn::WashburnPath;
