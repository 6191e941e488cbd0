//! Implicit time stepping of the finite-difference beam: the Newmark family in its HHT-α form
//! (Hilber, Hughes and Taylor 1977), with mass-proportional damping tuned to a modal damping
//! ratio of the first bending mode.
//!
//! With the static residual `R(w, t) = M'' + (P w')' − q` (the loads of time `t`), each step
//! solves
//!
//! `m ẅₙ₊₁ + (1 − α)(c ẇₙ₊₁ + Rₙ₊₁(wₙ₊₁)) + α (c ẇₙ + Rₙ(wₙ)) = 0`,
//!
//! with Newmark's updates, `β = (1 + α)²/4`, `γ = 1/2 + α`. The old residual `Rₙ(wₙ)` is the
//! residual of the old state under the *old* loads, kept from the previous step. `α = 0` is
//! Newmark's average acceleration: second order, unconditionally stable, no numerical damping,
//! so modes far above the step's resolution (`ω Δt ≫ 1`, excited whenever the wetting front
//! crosses a node) keep ringing. A small `α` (default [`DEFAULT_ALPHA`]) damps them and keeps
//! second order. Its damping of a well-resolved mode is tiny: the algorithmic damping ratio
//! of the amplification matrix is 2.2e-5 at 40 steps per period with `α = 0.05` (1.7e-4 at
//! 20, 0.023 at 2), so the first mode keeps the damping ratio asked for (`tests/regression.rs`
//! checks the spectral radius against an independent evaluation of the matrix).
//!
//! [`sdof_step`] applies the same formulas to one degree of freedom `m ü + c u̇ + k u = f`,
//! which the tests compare with the method's amplification matrix and with closed forms.

use super::fdm::{self, BeamSolution, DynamicTerms, NodalBeam, SolveTerms};
use crate::numerics::banded::Singular;

/// Default HHT-α parameter.
pub const DEFAULT_ALPHA: f64 = 0.05;

/// The constants of one HHT-α step of size `dt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    /// HHT parameter α.
    pub alpha: f64,
    /// Newmark γ.
    pub gamma: f64,
    /// Step, s.
    pub dt: f64,
    /// `ẅₙ₊₁ = a0 (wₙ₊₁ − wₙ) − a1 vₙ − a2 aₙ`.
    pub a: [f64; 3],
    /// `ẇₙ₊₁ = g0 (wₙ₊₁ − wₙ) + g1 vₙ + g2 aₙ`.
    pub g: [f64; 3],
}

impl Coefficients {
    /// The constants for `alpha` in `[0, 1/3]` and step `dt`.
    pub fn new(alpha: f64, dt: f64) -> Coefficients {
        let alpha = alpha.clamp(0.0, 1.0 / 3.0);
        let beta = (1.0 + alpha).powi(2) / 4.0;
        let gamma = 0.5 + alpha;
        Coefficients {
            alpha,
            gamma,
            dt,
            a: [1.0 / (beta * dt * dt), 1.0 / (beta * dt), 1.0 / (2.0 * beta) - 1.0],
            g: [gamma / (beta * dt), 1.0 - gamma / beta, dt * (1.0 - gamma / (2.0 * beta))],
        }
    }

    /// Coefficient of `m wₙ₊₁` in the step equation, per unit mass (with damping `c/m`).
    pub fn diagonal_per_mass(&self, damping_per_mass: f64) -> f64 {
        self.a[0] + (1.0 - self.alpha) * damping_per_mass * self.g[0]
    }

    /// Right-hand side of one degree of freedom: everything of the step equation that is known
    /// (old state `(w, v, a)`, old residual `r_old`), for mass `mass`.
    pub fn history(&self, mass: f64, damping_per_mass: f64, (w, v, a): (f64, f64, f64), r_old: f64) -> f64 {
        let c = damping_per_mass * mass;
        let [a0, a1, a2] = self.a;
        let [g0, g1, g2] = self.g;
        mass * (a0 * w + a1 * v + a2 * a) + (1.0 - self.alpha) * c * (g0 * w - g1 * v - g2 * a)
            - self.alpha * (c * v + r_old)
    }

    /// The new state from the solved displacement `w_new`.
    pub fn update(&self, w_new: f64, (w, v, a): (f64, f64, f64)) -> (f64, f64, f64) {
        let a_new = self.a[0] * (w_new - w) - self.a[1] * v - self.a[2] * a;
        (w_new, v + self.dt * ((1.0 - self.gamma) * a + self.gamma * a_new), a_new)
    }
}

/// One HHT-α step of `m ü + c u̇ + k u = f` from `state = (u, v, a)`, with the loads `f_old`
/// at the old time and `f_new` at the new one. Returns the new state.
pub fn sdof_step(
    coefficients: &Coefficients,
    (mass, damping, stiffness): (f64, f64, f64),
    (f_old, f_new): (f64, f64),
    state: (f64, f64, f64),
) -> (f64, f64, f64) {
    let r_old = stiffness * state.0 - f_old;
    let rhs = coefficients.history(mass, damping / mass, state, r_old) + (1.0 - coefficients.alpha) * f_new;
    let lhs = mass * coefficients.diagonal_per_mass(damping / mass) + (1.0 - coefficients.alpha) * stiffness;
    coefficients.update(rhs / lhs, state)
}

/// Damping per mass `c/m = 2 ζ ω₁` that gives the first mode the damping ratio `ζ`.
pub fn damping_per_mass(damping_ratio: f64, first_frequency: f64) -> f64 {
    2.0 * damping_ratio * first_frequency
}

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
    /// Static residual of the current state under the current loads, per node (zero at rest in
    /// static equilibrium).
    residual: Vec<f64>,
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
            residual: vec![0.0; n],
        }
    }

    /// A quasi-static step (of `dt`, for the record): the deflection in equilibrium with the loads
    /// of `beam` and `terms` and with the damping force `c ẇ` of the strip moving at `velocity`
    /// (the lag `c/k` of a strip that follows a slow forcing), `R(w) = −c m ẇ`. The state keeps
    /// `velocity` until [`Newmark::follow`] sets the new one; its acceleration is zero.
    pub fn quasi_static_step(
        &mut self,
        beam: &NodalBeam,
        terms: &SolveTerms,
        velocity: &[f64],
    ) -> Result<BeamSolution, Singular> {
        let c = self.damping_per_mass;
        let history = (0..beam.nodes()).map(|i| -c * beam.mass[i] * velocity[i]).collect();
        let lag = DynamicTerms { static_weight: 1.0, diagonal_per_mass: 0.0, history };
        let solution = fdm::solve(beam, &SolveTerms { dynamic: Some(lag), ..terms.clone() })?;
        let with_load = terms.external_moment.is_none();
        self.deflection.copy_from_slice(&solution.deflection);
        self.velocity.copy_from_slice(velocity);
        self.acceleration.fill(0.0);
        for (i, r) in self.residual.iter_mut().enumerate() {
            *r = if i == 0 { 0.0 } else { fdm::static_residual(beam, &solution.unknowns, i, with_load) };
        }
        Ok(solution)
    }

    /// Replace the velocity by `velocity` and the acceleration by the one the equation of motion
    /// gives the state with it, `ẅ = −R/m − (c/m) ẇ` (for masses per length `mass`): the state
    /// of a strip that follows its forcing quasi-statically at that rate, with none of the
    /// velocity and acceleration that HHT-α's steps far longer than a period leave behind (they
    /// ring at `(α − 1)/(α + 1)` per step, a numerical mode of the method, not the strip's).
    pub fn follow(&mut self, velocity: Vec<f64>, mass: &[f64]) {
        for (i, a) in self.acceleration.iter_mut().enumerate() {
            *a = if mass[i] > 0.0 { -self.residual[i] / mass[i] - self.damping_per_mass * velocity[i] } else { 0.0 };
        }
        self.velocity = velocity;
    }

    /// The estimate of the local error of the last step's deflection, root-mean-square over
    /// the nodes, from the accelerations before it (`previous`): `Δt² |β − 1/6| |ẅₙ₊₁ − ẅₙ|`
    /// (Zienkiewicz and Xie 1991). It is the third-order term of the Taylor series that the
    /// Newmark update truncates, with `u‴` taken as the step's change of acceleration over
    /// `Δt`: zero while the beam follows a load quadratic in time, `|β − 1/6| (ωΔt)³` of the
    /// amplitude of a mode that rings at `ω`. The mean square, not the largest, so that the
    /// spike of acceleration at the node the wetting front crosses counts for its share of the
    /// strip.
    pub fn local_error(&self, previous: &[f64]) -> f64 {
        let beta = (1.0 + self.alpha).powi(2) / 4.0;
        let squares: f64 = self.acceleration.iter().zip(previous).map(|(a, b)| (a - b) * (a - b)).sum();
        self.dt * self.dt * (beta - 1.0 / 6.0).abs() * (squares / self.acceleration.len() as f64).sqrt()
    }

    /// The root-mean-square deflection over the nodes, m.
    pub fn rms_deflection(&self) -> f64 {
        (self.deflection.iter().map(|w| w * w).sum::<f64>() / self.deflection.len() as f64).sqrt()
    }

    /// Advance one step with the loads of `beam` and `terms` at the new time.
    pub fn step(&mut self, beam: &NodalBeam, terms: &SolveTerms) -> Result<BeamSolution, Singular> {
        let k = Coefficients::new(self.alpha, self.dt);
        let c = self.damping_per_mass;
        let history = (0..beam.nodes())
            .map(|i| {
                let state = (self.deflection[i], self.velocity[i], self.acceleration[i]);
                k.history(beam.mass[i], c, state, self.residual[i])
            })
            .collect();
        let dynamic = DynamicTerms { static_weight: 1.0 - k.alpha, diagonal_per_mass: k.diagonal_per_mass(c), history };
        let solution = fdm::solve(beam, &SolveTerms { dynamic: Some(dynamic), ..terms.clone() })?;
        let with_load = terms.external_moment.is_none();
        for i in 0..beam.nodes() {
            let state = (self.deflection[i], self.velocity[i], self.acceleration[i]);
            (self.deflection[i], self.velocity[i], self.acceleration[i]) = k.update(solution.deflection[i], state);
            // The clamp row is a constraint, not an equation of motion.
            self.residual[i] = if i == 0 { 0.0 } else { fdm::static_residual(beam, &solution.unknowns, i, with_load) };
        }
        Ok(solution)
    }
}
