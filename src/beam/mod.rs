//! The strip as a beam: exact centreline kinematics and the statically determinate
//! cantilever under its own weight.

pub mod banded;
pub mod determinate;
pub mod dynamics;
pub mod fdm;
pub mod kinematics;
pub mod stability;

pub use kinematics::{ArcPiece, Pose};
