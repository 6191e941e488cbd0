//! Newmark average-acceleration time stepping of the finite-difference beam
//! (`β = 1/4`, `γ = 1/2`: unconditionally stable, no numerical damping, period error
//! `≈ (ωΔt)²/12`), with mass-proportional damping tuned to a modal damping ratio of the first
//! bending mode.

use super::banded::Singular;
use super::fdm::{self, BeamSolution, DynamicTerms, NodalBeam, SolveTerms};

/// The state of a dynamic beam.
#[derive(Debug, Clone, PartialEq)]
pub struct Newmark {
    /// Time step, s.
    pub dt: f64,
    /// Damping per unit mass `c/m`, 1/s.
    pub damping_per_mass: f64,
    /// Nodal deflection, m.
    pub deflection: Vec<f64>,
    /// Nodal velocity, m/s.
    pub velocity: Vec<f64>,
    /// Nodal acceleration, m/s².
    pub acceleration: Vec<f64>,
}

/// Damping per mass `c/m = 2 ζ ω₁` that gives the first mode the damping ratio `ζ`.
pub fn damping_per_mass(damping_ratio: f64, first_frequency: f64) -> f64 {
    2.0 * damping_ratio * first_frequency
}

impl Newmark {
    /// Start at rest in the deflected shape `deflection`.
    pub fn at_rest(deflection: Vec<f64>, dt: f64, damping_per_mass: f64) -> Newmark {
        let n = deflection.len();
        Newmark { dt, damping_per_mass, deflection, velocity: vec![0.0; n], acceleration: vec![0.0; n] }
    }

    /// Advance one step with the loads of `beam` and `terms` at the new time.
    pub fn step(&mut self, beam: &NodalBeam, terms: &SolveTerms) -> Result<BeamSolution, Singular> {
        let dt = self.dt;
        let (a0, a1) = (4.0 / (dt * dt), 4.0 / dt);
        let c = self.damping_per_mass;
        let history = (0..beam.nodes())
            .map(|i| {
                let (w, v, a) = (self.deflection[i], self.velocity[i], self.acceleration[i]);
                beam.mass[i] * (a0 * w + a1 * v + a) + c * beam.mass[i] * (2.0 / dt * w + v)
            })
            .collect();
        let dynamic = DynamicTerms { stiffness_per_mass: a0 + c * 2.0 / dt, history };
        let solution = fdm::solve(beam, &SolveTerms { dynamic: Some(dynamic), ..terms.clone() })?;
        for i in 0..beam.nodes() {
            let w_new = solution.deflection[i];
            let a_new = a0 * (w_new - self.deflection[i]) - a1 * self.velocity[i] - self.acceleration[i];
            self.velocity[i] += 0.5 * dt * (self.acceleration[i] + a_new);
            self.acceleration[i] = a_new;
            self.deflection[i] = w_new;
        }
        Ok(solution)
    }
}
