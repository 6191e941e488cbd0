//! The strip as a beam: exact centreline kinematics and the statically determinate
//! cantilever under its own weight.

pub mod determinate;
pub mod kinematics;

pub use kinematics::{ArcPiece, Pose};
