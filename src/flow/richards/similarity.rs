//! The self-similar wetting of a uniform, semi-infinite paper from an inlet held at
//! saturation `S_b`: Richards' equation `∂θ/∂t = ∂/∂x (D(θ) ∂θ/∂x)` with `θ(0, t) = θ_b`,
//! `θ(x, 0) = θ_i`, solved by the Boltzmann transform `λ = x/√t`: `S(x, t) = f(λ)` with
//! `−(λ/2) f' = (D f')'` (Philip 1955; what `fronts` solves).
//!
//! **Flux–concentration form.** Integrating from `λ` to the far field, where `D f' → 0`,
//! gives `D f' = −F/2` with `F(S) = ∫_{S_i}^{S} λ(s) ds`. Taking `S` as the variable:
//! `dλ/dS = −2 D(S)/F`, `dF/dS = λ`, with `λ(S_b) = 0` and `F(S_i) = 0`. We shoot from the
//! inlet: given `F_b = F(S_b)`, integrate down to `S_i` and adjust `F_b` until `F(S_i) = 0`
//! (a smaller `F_b` drives `F` to zero before `S_i`; a larger one leaves it positive). The
//! sorptivity is `Δθ F_b`: the uptake per unit cross-section is `I = Δθ F_b √t` and the Darcy
//! flux is `q(x, t) = Δθ F(f(λ)) / (2√t)`.
//!
//! Where `D` is infinite at `S_b = 1` (van Genuchten, `D ~ (1 − S)^{−m}`), the variable is
//! stretched, `S = S_b − (S_b − S_i) τ^q` with `q = n`, which makes `dλ/dτ` finite. Where `D`
//! vanishes at `S_i` (the paper starts at its residual content) the front is sharp and stands
//! at `λ_f = λ(S_i)`; otherwise the profile has an infinite tail.

use crate::materials::hydraulic::{Hydraulic, RetentionCurve};
use crate::numerics::root::{bracketed_root, RootSettings};

use crate::numerics::ode::{integrate, Step};

/// Why a similarity profile could not be computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SimilarityError {
    /// The inlet saturation is not above the initial one (or either is outside [0, 1]).
    NoWetting { initial: f64, boundary: f64 },
    /// No inlet flux could be bracketed, or the root finder did not converge.
    NotConverged { flux_integral: f64 },
}

impl std::fmt::Display for SimilarityError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SimilarityError::NoWetting { initial, boundary } => {
                write!(f, "the inlet saturation {boundary} must exceed the initial {initial}, both in [0, 1]")
            }
            SimilarityError::NotConverged { flux_integral } => {
                write!(
                    f,
                    "the similarity shooting did not converge (last inlet flux integral {flux_integral:e} m/s^0.5)"
                )
            }
        }
    }
}

/// One node of the profile: effective saturation, Boltzmann variable (m/√s), `F(S)` (m/√s).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    saturation: f64,
    boltzmann: f64,
    flux_integral: f64,
    /// `dS/dλ = −F/(2D)`, √s/m.
    slope: f64,
}

/// The similarity profile `S = f(λ)` of one material and inlet state.
#[derive(Debug, Clone, PartialEq)]
pub struct Similarity {
    /// The material.
    pub hydraulic: Hydraulic,
    /// Initial effective saturation `S_i`.
    pub initial: f64,
    /// Inlet effective saturation `S_b`.
    pub boundary: f64,
    /// `F_b = ∫ λ dS` over the profile, m/√s: the sorptivity over `Δθ`.
    pub flux_integral: f64,
    /// Nodes in increasing `λ` (decreasing `S`).
    nodes: Vec<Node>,
}

/// Relative tolerance of the profile's integration.
const TOLERANCE: f64 = 1e-10;
/// Largest step in the stretched variable `τ ∈ [0, 1]`, so that the nodes resolve the profile
/// for interpolation.
const MAX_STEP: f64 = 1.0 / 200.0;

/// The state of the shooting problem in the stretched variable.
struct Shot<'a> {
    hydraulic: &'a Hydraulic,
    initial: f64,
    boundary: f64,
    stretch: f64,
}

impl Shot<'_> {
    /// Saturation and its deficit `1 − S` at `τ`, and `dS/dτ`.
    fn saturation(&self, tau: f64) -> (f64, f64, f64) {
        let span = self.boundary - self.initial;
        let drop = span * tau.powf(self.stretch);
        let deficit = (1.0 - self.boundary) + drop;
        let ds = -span * self.stretch * tau.powf(self.stretch - 1.0);
        (self.boundary - drop, deficit, ds)
    }

    /// `d(λ, F)/dτ` at `τ`.
    fn rate(&self, tau: f64, y: [f64; 2]) -> [f64; 2] {
        let (s, deficit, ds) = self.saturation(tau);
        let d = self.hydraulic.diffusivity_with_deficit(s, deficit);
        [-2.0 * d * ds / y[1], y[0] * ds]
    }

    /// Integrate from the inlet with `F_b = fb`; `Ok` with the nodes when `F` stays positive
    /// to `S_i`, `Err(τ)` where it reached zero first.
    fn run(&self, fb: f64, record: bool) -> Result<(f64, Vec<[f64; 3]>), f64> {
        // Start a little inside: the rate is finite at τ = 0 but evaluated there as 0·∞.
        let tau0 = 1e-9;
        let lambda0 = self.rate(tau0, [0.0, fb])[0] * tau0;
        let mut nodes = Vec::new();
        let mut observe = |tau: f64, y: [f64; 2]| {
            if record {
                nodes.push([tau, y[0], y[1]]);
            }
        };
        let end = integrate(
            |t, y| self.rate(t, y),
            (tau0, [lambda0, fb]),
            1.0,
            Step { tolerance: TOLERANCE, max_step: MAX_STEP },
            |y| y[1] > 0.0,
            &mut observe,
        )?;
        Ok((end[1], nodes))
    }
}

impl Similarity {
    /// A van Genuchten paper of exponent `n`, porosity `porosity` (saturated water content,
    /// residual zero) and saturated conductivity `conductivity` (m/s) whose sorptivity from a
    /// dry start is Lucas–Washburn's `porosity √ψ` (`psi` in m²/s): the estimate for a filter
    /// paper that has a Washburn coefficient and no measured curve. `D` scales as `1/α` and
    /// the flux integral as `α^(-1/2)`, so one solve at `α = 1` fixes `α`.
    pub fn washburn_matched(n: f64, porosity: f64, psi: f64, conductivity: f64) -> Result<Hydraulic, SimilarityError> {
        let mut h = Hydraulic {
            curve: RetentionCurve::VanGenuchten { alpha: 1.0, n },
            water_content_residual: 0.0,
            water_content_saturated: porosity,
            conductivity,
        };
        let at_one = Similarity::solve(&h, 0.0, 1.0)?.flux_integral;
        h.curve = RetentionCurve::VanGenuchten { alpha: (at_one / psi.sqrt()).powi(2), n };
        Ok(h)
    }

    /// Solve for the profile of `hydraulic` from `initial` to the inlet's `boundary`
    /// (effective saturations).
    pub fn solve(hydraulic: &Hydraulic, initial: f64, boundary: f64) -> Result<Similarity, SimilarityError> {
        if !((0.0..1.0).contains(&initial) && boundary > initial && boundary <= 1.0) {
            return Err(SimilarityError::NoWetting { initial, boundary });
        }
        let stretch = hydraulic.saturation_stretch();
        let shot = Shot { hydraulic, initial, boundary, stretch };
        let residual = |fb: f64| match shot.run(fb, false) {
            Ok((f_end, _)) => f_end / fb,
            Err(tau) => tau - 1.0,
        };
        let fb = bracket_and_solve(residual)?;
        let (_, raw) = shot.run(fb, true).map_err(|_| SimilarityError::NotConverged { flux_integral: fb })?;
        let nodes = raw
            .iter()
            .map(|&[tau, lambda, f]| {
                let (s, deficit, _) = shot.saturation(tau);
                let d = hydraulic.diffusivity_with_deficit(s, deficit);
                Node { saturation: s, boltzmann: lambda, flux_integral: f, slope: -f.max(0.0) / (2.0 * d) }
            })
            .collect();
        let mut sim = Similarity { hydraulic: *hydraulic, initial, boundary, flux_integral: fb, nodes };
        sim.close_front();
        Ok(sim)
    }

    /// Append the far end `S = S_i` at the last node's `λ` extrapolated along its slope when
    /// `D(S_i) = 0` (the sharp front), so that the profile ends at its front.
    fn close_front(&mut self) {
        let last = *self.nodes.last().expect("the integration records its start");
        if last.saturation > self.initial {
            let slope = if last.slope < 0.0 { last.slope } else { -f64::INFINITY };
            let dl = (self.initial - last.saturation) / slope;
            let lambda = last.boltzmann + if dl.is_finite() { dl } else { 0.0 };
            self.nodes.push(Node {
                saturation: self.initial,
                boltzmann: lambda,
                flux_integral: 0.0,
                slope: last.slope,
            });
        }
    }

    /// Effective saturation at the Boltzmann variable `lambda = x/√t`, m/√s.
    pub fn saturation(&self, lambda: f64) -> f64 {
        let nodes = &self.nodes;
        if lambda <= nodes[0].boltzmann {
            return self.boundary;
        }
        let last = nodes[nodes.len() - 1];
        if lambda >= last.boltzmann {
            return self.initial;
        }
        let k = nodes.partition_point(|n| n.boltzmann <= lambda).clamp(1, nodes.len() - 1);
        let (a, b) = (nodes[k - 1], nodes[k]);
        let h = b.boltzmann - a.boltzmann;
        let u = (lambda - a.boltzmann) / h;
        // Cubic Hermite with the exact slopes; linear where a slope is not finite.
        if !(a.slope.is_finite() && b.slope.is_finite()) {
            return a.saturation + u * (b.saturation - a.saturation);
        }
        let (h00, h10, h01, h11) = (
            2.0 * u.powi(3) - 3.0 * u * u + 1.0,
            u.powi(3) - 2.0 * u * u + u,
            -2.0 * u.powi(3) + 3.0 * u * u,
            u.powi(3) - u * u,
        );
        h00 * a.saturation + h10 * h * a.slope + h01 * b.saturation + h11 * h * b.slope
    }

    /// The Boltzmann variable where the profile falls to `level` (between `S_i` and `S_b`),
    /// m/√s: the front at that level is at `x = λ √t`.
    pub fn boltzmann_at(&self, level: f64) -> f64 {
        let nodes = &self.nodes;
        let k = nodes.partition_point(|n| n.saturation > level).clamp(1, nodes.len() - 1);
        let (mut lo, mut hi) = (nodes[k - 1].boltzmann, nodes[k].boltzmann);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.saturation(mid) > level {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo <= 1e-15 * hi.abs() {
                break;
            }
        }
        0.5 * (lo + hi)
    }

    /// The largest `λ` of the profile, m/√s: the sharp front when `D(S_i) = 0`, else where
    /// the tail's integration ended.
    pub fn reach(&self) -> f64 {
        self.nodes[self.nodes.len() - 1].boltzmann
    }

    /// Sorptivity `Δθ F_b`, m/√s: the uptake per unit cross-section is `I = sorptivity · √t`.
    pub fn sorptivity(&self) -> f64 {
        self.hydraulic.water_content_range() * self.flux_integral
    }

    /// Darcy flux times `√t` at `lambda`, m/√s: `q(x, t) = flux_scaled(x/√t)/√t`.
    pub fn flux_scaled(&self, lambda: f64) -> f64 {
        let nodes = &self.nodes;
        let k = nodes.partition_point(|n| n.boltzmann <= lambda).clamp(1, nodes.len() - 1);
        let (a, b) = (nodes[k - 1], nodes[k]);
        let u = ((lambda - a.boltzmann) / (b.boltzmann - a.boltzmann)).clamp(0.0, 1.0);
        0.5 * self.hydraulic.water_content_range() * (a.flux_integral + u * (b.flux_integral - a.flux_integral))
    }
}

/// Find `F_b` where `residual` (increasing, negative for too small `F_b`) crosses zero.
fn bracket_and_solve(residual: impl Fn(f64) -> f64) -> Result<f64, SimilarityError> {
    let (mut lo, mut hi) = (1e-6, 1e-6);
    let (mut r_lo, mut r_hi) = (residual(lo), residual(hi));
    for _ in 0..200 {
        if r_lo < 0.0 {
            break;
        }
        lo /= 2.0;
        r_lo = residual(lo);
    }
    for _ in 0..200 {
        if r_hi >= 0.0 {
            break;
        }
        hi *= 2.0;
        r_hi = residual(hi);
    }
    if !(r_lo < 0.0 && r_hi >= 0.0) {
        return Err(SimilarityError::NotConverged { flux_integral: hi });
    }
    let settings = RootSettings { x_tolerance: 1e-14 * hi, f_tolerance: 0.0, max_iterations: 300 };
    let out = bracketed_root(|x| Ok::<f64, ()>(residual(x)), (lo, r_lo), (hi, r_hi), 0.0, settings)
        .map_err(|_| SimilarityError::NotConverged { flux_integral: hi })?;
    Ok(out.x)
}
