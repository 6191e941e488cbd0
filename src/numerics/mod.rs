//! Scalar and banded numerics shared by the solvers: a bracketed root, a golden-section
//! maximum, a banded LU, Sobol indices and scrambled Sobol points. Every iterative routine
//! returns a typed [`Termination`] with its counters (in the manner of argmin's
//! `TerminationStatus`), never a bare number.

pub mod banded;
pub mod chebyshev;
pub mod gauss;
pub mod maximum;
pub mod ode;
pub mod qmc;
pub mod root;
pub mod sobol;

/// Why an iteration stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// The tolerance was met.
    Converged,
    /// The iteration limit was reached before the tolerance.
    IterationLimit,
    /// The function values at the ends no longer bracket the level.
    BracketLost,
    /// The function returned a value that is not finite.
    NonFinite,
}

impl Termination {
    /// Machine name: "converged", "iteration-limit", "bracket-lost" or "non-finite".
    pub fn name(self) -> &'static str {
        match self {
            Termination::Converged => "converged",
            Termination::IterationLimit => "iteration-limit",
            Termination::BracketLost => "bracket-lost",
            Termination::NonFinite => "non-finite",
        }
    }

    /// Whether the tolerance was met.
    pub fn is_converged(self) -> bool {
        self == Termination::Converged
    }
}

/// The result of an iterative routine: its best value, why it stopped and what it cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// The abscissa found (root or argmax).
    pub x: f64,
    /// The function value there.
    pub value: f64,
    /// Why the iteration stopped.
    pub termination: Termination,
    /// Iterations taken.
    pub iterations: usize,
    /// Function evaluations made.
    pub evaluations: usize,
}
