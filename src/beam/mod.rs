//! The strip as a beam.
//!
//! - [`profile`]: the strip's sections and dead loads along its length at one instant;
//! - [`kinematics`]: the exact inextensible centreline of piecewise-constant curvature;
//! - [`statics`]: quasi-static shapes with large rotations (closed-form arcs without loads,
//!   Newton on the finite-difference elastica with them), and their stability;
//! - [`fdm`]: the linear finite-difference beam in moment form, the dynamic mode's operator;
//! - [`blocks`]: its system solved by block elimination of the 2 × 2 node blocks;
//! - [`dynamics`]: HHT-α time stepping of that beam;
//! - [`modal`]: the first bending frequency of a profile (Rayleigh quotient);
//! - [`stability`]: buckling checks of the dynamic beam;
//! - [`contact`]: whether a centreline meets itself or turns past a full turn.

pub mod blocks;
pub mod contact;
pub mod dynamics;
pub mod fdm;
pub mod kinematics;
pub mod modal;
pub mod profile;
pub mod ritz;
pub mod stability;
pub mod statics;

pub use kinematics::{facing_travel, ArcPiece, Pose};
pub use profile::{ProfilePiece, StripProfile};
