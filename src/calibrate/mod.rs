//! Calibration from measurements: the Lucas–Washburn coefficient from a wetting front, and the
//! paper's hygro strain (optionally the exponent `A` of seed eq. 9 and the wet modulus) from a
//! deflection curve, by nonlinear least squares ([`least_squares`], Levenberg–Marquardt from
//! the `levenberg-marquardt` crate), with confidence intervals and correlations from the
//! Jacobian at the optimum; and the catalog entry of the fitted paper ([`entry`]).
//!
//! The fits use the reduced model (the exact front, the exact quasi-static strip), which is the
//! model of a measurement of a slow wetting front; they never run HSMAC.

pub mod data;
pub mod deflection;
pub mod entry;
pub mod least_squares;
pub mod wetting;

pub use least_squares::{Fit, FitError};
