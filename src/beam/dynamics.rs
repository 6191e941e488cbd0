//! Implicit time stepping of the finite-difference beam: the Newmark family in its HHT-α form
//! (Hilber, Hughes and Taylor 1977), with mass-proportional damping tuned to a modal damping
//! ratio of the first bending mode.
//!
//! `α = 0` is Newmark's average acceleration (`β = 1/4`, `γ = 1/2`): second order,
//! unconditionally stable, no numerical damping. Its one weakness here is that modes far above
//! the step's resolution (`ω Δt ≫ 1`, excited whenever the wetting front crosses a node) keep
//! ringing with amplification → 1 whatever their physical damping. A small `α` (default
//! [`DEFAULT_ALPHA`]) damps those modes and keeps second order; at 40 steps per first period it
//! adds about `α ω₁ Δt / 2 ≈ 0.4 %` damping to the first mode.
//!
//! With static residual `R = M'' + (P w')' − q`, each step solves
//! `m ẅₙ₊₁ + (1 − α)(c ẇₙ₊₁ + Rₙ₊₁) + α (c ẇₙ + Rₙ) = 0`,
//! `β = (1 + α)²/4`, `γ = 1/2 + α`.

use super::banded::Singular;
use super::fdm::{self, BeamSolution, DynamicTerms, NodalBeam, SolveTerms};

/// Default HHT-α parameter.
pub const DEFAULT_ALPHA: f64 = 0.05;

/// The state of a dynamic beam.
#[derive(Debug, Clone, PartialEq)]
pub struct Newmark {
    /// Time step, s.
    pub dt: f64,
    /// Damping per unit mass `c/m`, 1/s.
    pub damping_per_mass: f64,
    /// HHT-α parameter, in [0, 1/3].
    pub alpha: f64,
    /// Nodal deflection, m.
    pub deflection: Vec<f64>,
    /// Nodal velocity, m/s.
    pub velocity: Vec<f64>,
    /// Nodal acceleration, m/s².
    pub acceleration: Vec<f64>,
    /// Solved unknowns of the last step (none while at rest in static equilibrium).
    previous: Option<Vec<f64>>,
}

/// Damping per mass `c/m = 2 ζ ω₁` that gives the first mode the damping ratio `ζ`.
pub fn damping_per_mass(damping_ratio: f64, first_frequency: f64) -> f64 {
    2.0 * damping_ratio * first_frequency
}

impl Newmark {
    /// Start at rest, in static equilibrium, in the deflected shape `deflection`, with
    /// [`DEFAULT_ALPHA`].
    pub fn at_rest(deflection: Vec<f64>, dt: f64, damping_per_mass: f64) -> Newmark {
        Self::with_alpha(deflection, dt, damping_per_mass, DEFAULT_ALPHA)
    }

    /// As [`Newmark::at_rest`] with HHT parameter `alpha` (0: average acceleration).
    pub fn with_alpha(deflection: Vec<f64>, dt: f64, damping_per_mass: f64, alpha: f64) -> Newmark {
        let n = deflection.len();
        Newmark {
            dt,
            damping_per_mass,
            alpha: alpha.clamp(0.0, 1.0 / 3.0),
            deflection,
            velocity: vec![0.0; n],
            acceleration: vec![0.0; n],
            previous: None,
        }
    }

    /// Advance one step with the loads of `beam` and `terms` at the new time.
    pub fn step(&mut self, beam: &NodalBeam, terms: &SolveTerms) -> Result<BeamSolution, Singular> {
        let (dt, alpha) = (self.dt, self.alpha);
        let beta = (1.0 + alpha).powi(2) / 4.0;
        let gamma = 0.5 + alpha;
        let (a0, a1, a2) = (1.0 / (beta * dt * dt), 1.0 / (beta * dt), 1.0 / (2.0 * beta) - 1.0);
        let (g0, g1, g2) = (gamma / (beta * dt), 1.0 - gamma / beta, dt * (1.0 - gamma / (2.0 * beta)));
        let c = self.damping_per_mass;
        let n = beam.nodes();
        let history = (0..n)
            .map(|i| {
                let (w, v, a) = (self.deflection[i], self.velocity[i], self.acceleration[i]);
                let mass = beam.mass[i];
                // ẇₙ₊₁ = g0 wₙ₊₁ − (g0 wₙ − g1 vₙ − g2 aₙ); ẅₙ₊₁ = a0 wₙ₊₁ − (a0 wₙ + a1 vₙ + a2 aₙ).
                let residual = match (&self.previous, i) {
                    (Some(x), i) if i > 0 => fdm::static_residual(beam, x, i, terms.external_moment.is_none()),
                    _ => 0.0, // at rest in equilibrium
                };
                mass * (a0 * w + a1 * v + a2 * a) + (1.0 - alpha) * c * mass * (g0 * w - g1 * v - g2 * a)
                    - alpha * (c * mass * v + residual)
            })
            .collect();
        let dynamic =
            DynamicTerms { static_weight: 1.0 - alpha, diagonal_per_mass: a0 + (1.0 - alpha) * c * g0, history };
        let solution = fdm::solve(beam, &SolveTerms { dynamic: Some(dynamic), ..terms.clone() })?;
        for i in 0..n {
            let w_new = solution.deflection[i];
            let (w, v, a) = (self.deflection[i], self.velocity[i], self.acceleration[i]);
            let a_new = a0 * (w_new - w) - a1 * v - a2 * a;
            self.velocity[i] = v + dt * ((1.0 - gamma) * a + gamma * a_new);
            self.acceleration[i] = a_new;
            self.deflection[i] = w_new;
        }
        self.previous = Some(solution.unknowns.clone());
        Ok(solution)
    }
}
