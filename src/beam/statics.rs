//! The quasi-static cantilever with large rotations (brief, section 3, "Kinematics" and
//! "Large rotation"): the shape of a strip whose stress-free curvature, rigidity and dead loads
//! are piecewise constant ([`StripProfile`]).
//!
//! With `θ(s)` the rotation and `M(s)` the bending moment, the inextensible elastica is
//!
//! `θ' = κ_h + M/EI`, `M' = −cos θ · V_z + sin θ · V_x`, `θ(0) = 0`, `M(L) = 0`,
//!
//! where `V(s) = F_tip + ∫ₛᴸ q ds − (P(s), 0)` is the resultant of the dead loads beyond `s`
//! (known before the shape is: the loads keep their direction) and `P` the fluid-conveying
//! compression. Without loads `M = 0` and the shape is the chain of circular arcs of `κ_h`,
//! returned in closed form. With loads the equations are discretised by the box scheme
//! (trapezoidal rule on each interval, second order) on the nodes of a uniform grid plus every
//! piece boundary, so a sharp wetting front is a node; the nonlinear system in
//! `[θ₀, M₀, θ₁, M₁, …]` is banded (two diagonals each side) and is solved by Newton's method
//! with the banded LU, warm-started from the previous shape. Between nodes the curvature
//! `(θₖ₊₁ − θₖ)/hₖ` is integrated into exact arcs.
//!
//! **Stability.** The Jacobian of the discrete system is the tangent stiffness. Its determinant
//! has a fixed sign for the unloaded strip; where it has the other sign an eigenvalue has
//! crossed zero (a bifurcation or limit point, e.g. a straight strip compressed past
//! `π² EI / 4L²`), and the solution is reported unstable.

use std::cell::RefCell;

use super::kinematics::{pose_at, ArcPiece, Pose};
use super::profile::StripProfile;
use crate::numerics::banded::BandMatrix;
use crate::numerics::Termination;

/// Newton tolerance on the rotation update, rad.
pub const ROTATION_TOLERANCE: f64 = 1e-13;
/// Newton iteration limit.
pub const MAX_NEWTON: usize = 60;

/// A solved quasi-static shape.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticShape {
    /// Constant-curvature pieces of the centreline, clamp first.
    pub pieces: Vec<ArcPiece>,
    /// Node arc lengths, m (empty for a closed-form shape).
    pub nodes: Vec<f64>,
    /// Bending moment at the nodes, N·m (empty for a closed-form shape).
    pub moment: Vec<f64>,
    /// Newton iterations taken (0 for a closed-form shape).
    pub iterations: usize,
}

impl StaticShape {
    /// Pose at arc length `s`.
    pub fn pose_at(&self, s: f64) -> Pose {
        pose_at(&self.pieces, s)
    }
}

/// Why a shape could not be found.
#[derive(Debug, Clone, PartialEq)]
pub enum StaticFailure {
    /// Newton's method did not converge.
    NotConverged {
        /// How it ended.
        termination: Termination,
        /// Iterations taken.
        iterations: usize,
        /// Largest rotation update of the last iteration, rad.
        residual: f64,
    },
    /// The tangent stiffness lost its definiteness: the strip buckled.
    Unstable {
        /// Largest compression in the strip, N (0 if the loss comes from transverse loads).
        compression: f64,
        /// That compression scaled to the critical load factor of its distribution (the
        /// Rayleigh quotient with the cantilever's buckling mode), N.
        critical: f64,
    },
}

/// A solution kept to start the next solve: node arc lengths, rotations, moments.
#[derive(Debug, Clone)]
struct Previous {
    s: Vec<f64>,
    theta: Vec<f64>,
    moment: Vec<f64>,
}

/// The quasi-static shape solver of one strip, keeping its last solution as the start of the
/// next (shapes along a run change gradually).
#[derive(Debug, Clone)]
pub struct StaticSolver {
    nodes: usize,
    last: RefCell<Option<Previous>>,
    reference_sign: RefCell<Vec<(usize, i8)>>,
}

impl StaticSolver {
    /// A solver on `nodes` uniform nodes (at least 3), plus the profile's piece boundaries.
    pub fn new(nodes: usize) -> StaticSolver {
        StaticSolver { nodes: nodes.max(3), last: RefCell::new(None), reference_sign: RefCell::new(Vec::new()) }
    }

    /// The shape of `profile`.
    pub fn solve(&self, profile: &StripProfile) -> Result<StaticShape, StaticFailure> {
        if !profile.is_loaded() {
            return Ok(closed_form(profile));
        }
        let grid = Nodes::new(profile, self.nodes);
        let unstable = || {
            let fraction = grid.load_fraction();
            StaticFailure::Unstable { compression: grid.max_compression, critical: grid.max_compression / fraction }
        };
        let (x, iterations, det_sign) = match newton(&grid, self.initial_guess(&grid, profile)) {
            Ok(solved) => solved,
            Err(StaticFailure::NotConverged { .. }) if grid.load_fraction() >= 1.0 => return Err(unstable()),
            Err(e) => return Err(e),
        };
        if det_sign != self.reference_sign(&grid) {
            return Err(unstable());
        }
        let shape = grid.shape(&x, iterations);
        let theta = x.iter().step_by(2).copied().collect();
        *self.last.borrow_mut() = Some(Previous { s: grid.s.clone(), theta, moment: shape.moment.clone() });
        Ok(shape)
    }

    /// The previous solution on the new nodes, or the stress-free arcs.
    fn initial_guess(&self, grid: &Nodes, profile: &StripProfile) -> Vec<f64> {
        let n = grid.s.len();
        let mut x = vec![0.0; 2 * n];
        if let Some(p) = self.last.borrow().as_ref() {
            if p.s.last() == grid.s.last() {
                // The nodes increase: the interval of each is found by walking on from the last.
                let mut at = 0;
                for k in 0..n {
                    let xk = grid.s[k];
                    while at < p.s.len() && p.s[at] <= xk {
                        at += 1;
                    }
                    x[2 * k] = interpolate(&p.s, &p.theta, xk, at);
                    x[2 * k + 1] = interpolate(&p.s, &p.moment, xk, at);
                }
                return x;
            }
        }
        let mut theta = 0.0;
        for k in 1..n {
            let p = profile.piece_at(0.5 * (grid.s[k - 1] + grid.s[k]));
            theta += p.eigencurvature * (grid.s[k] - grid.s[k - 1]);
            x[2 * k] = theta;
        }
        x
    }

    /// The determinant sign of the unloaded system of this size (cached per size).
    fn reference_sign(&self, grid: &Nodes) -> i8 {
        let n = grid.s.len();
        if let Some(&(_, sign)) = self.reference_sign.borrow().iter().find(|(m, _)| *m == n) {
            return sign;
        }
        let unloaded = Nodes { resultant: vec![[0.0; 4]; n - 1], ..grid.clone() };
        let (j, _) = assemble(&unloaded, &vec![0.0; 2 * n]);
        let sign = j.factor().map(|lu| lu.info.det_sign).unwrap_or(1);
        self.reference_sign.borrow_mut().push((n, sign));
        sign
    }
}

/// Newton's method on the box scheme from `x`: the solution, the iterations, and the
/// determinant sign of the Jacobian at the solution (0 if singular).
fn newton(grid: &Nodes, mut x: Vec<f64>) -> Result<(Vec<f64>, usize, i8), StaticFailure> {
    let mut step = f64::INFINITY;
    for iterations in 1..=MAX_NEWTON {
        let (jacobian, residual) = assemble(grid, &x);
        let Ok(lu) = jacobian.factor() else { return Ok((x, iterations, 0)) };
        let mut dx: Vec<f64> = residual.iter().map(|r| -r).collect();
        lu.solve(&mut dx);
        step = (0..grid.s.len()).map(|k| dx[2 * k].abs()).fold(0.0, f64::max);
        if !step.is_finite() {
            return Err(StaticFailure::NotConverged {
                termination: Termination::NonFinite,
                iterations,
                residual: step,
            });
        }
        // Rotations move by at most half a radian per iteration.
        let scale = (0.5 / step).min(1.0);
        x.iter_mut().zip(&dx).for_each(|(xi, d)| *xi += scale * d);
        if step <= ROTATION_TOLERANCE {
            // The Jacobian a tolerance away from the solution has its determinant's sign.
            return Ok((x, iterations, lu.info.det_sign));
        }
    }
    Err(StaticFailure::NotConverged {
        termination: Termination::IterationLimit,
        iterations: MAX_NEWTON,
        residual: step,
    })
}

/// The stress-free shape: one arc per piece.
fn closed_form(profile: &StripProfile) -> StaticShape {
    let pieces = profile.pieces.iter().map(|p| ArcPiece { length: p.length, curvature: p.eigencurvature }).collect();
    StaticShape { pieces, nodes: Vec::new(), moment: Vec::new(), iterations: 0 }
}

/// `y` linear in `s` at `x`, `at` being the number of `s` at most `x` (the partition point).
fn interpolate(s: &[f64], y: &[f64], x: f64, at: usize) -> f64 {
    let k = at.clamp(1, s.len() - 1);
    let t = ((x - s[k - 1]) / (s[k] - s[k - 1])).clamp(0.0, 1.0);
    y[k - 1] + t * (y[k] - y[k - 1])
}

/// The discrete strip: nodes, and per interval its section and the load resultants at its ends.
#[derive(Debug, Clone)]
struct Nodes {
    s: Vec<f64>,
    /// Per interval: (κ_h, EI).
    section: Vec<(f64, f64)>,
    /// Per interval: V at its start and end, `[Vx⁺, Vz⁺, Vx⁻, Vz⁻]`, N.
    resultant: Vec<[f64; 4]>,
    max_compression: f64,
}

impl Nodes {
    fn new(profile: &StripProfile, nodes: usize) -> Nodes {
        let length = profile.length();
        let h = length / (nodes - 1) as f64;
        let mut s: Vec<f64> = (0..nodes).map(|i| i as f64 * h).collect();
        s.extend(profile.breakpoints());
        s.sort_by(f64::total_cmp);
        s.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * h);
        *s.last_mut().expect("nodes") = length;
        let mut section = Vec::with_capacity(s.len() - 1);
        let mut resultant = Vec::with_capacity(s.len() - 1);
        let mut max_compression: f64 = 0.0;
        for w in s.windows(2) {
            let piece = profile.piece_at(0.5 * (w[0] + w[1]));
            section.push((piece.eigencurvature, piece.rigidity));
            let (v0, v1) = (profile.resultant_beyond(w[0]), profile.resultant_beyond(w[1]));
            resultant.push([v0[0] - piece.compression, v0[1], v1[0] - piece.compression, v1[1]]);
            max_compression = max_compression.max(piece.compression - v0[0]).max(piece.compression - v1[0]);
        }
        Nodes { s, section, resultant, max_compression }
    }

    /// The load factor `1/λ` of the compression: the larger of the Rayleigh quotient
    /// `∫ P φ'² / ∫ EI φ''²` with the uniform cantilever's buckling mode `φ = 1 − cos(πs/2L)`
    /// (1 at the Euler load of a uniform strip) and the local factor of a compressed stretch
    /// at the clamp (a fast front's compression acts on a short wet part only).
    fn load_fraction(&self) -> f64 {
        let length = self.s[self.s.len() - 1];
        let k = std::f64::consts::PI / (2.0 * length);
        let (mut axial, mut bending, mut local) = (0.0, 0.0, 0.0f64);
        for (i, w) in self.s.windows(2).enumerate() {
            let (h, mid) = (w[1] - w[0], 0.5 * (w[0] + w[1]));
            let compression = -0.5 * (self.resultant[i][0] + self.resultant[i][2]);
            axial += compression * (k * (k * mid).sin()).powi(2) * h;
            bending += self.section[i].1 * (k * k * (k * mid).cos()).powi(2) * h;
            // A compressed stretch from the clamp buckles on its own when its compression
            // reaches π² EI / (4 s²), s its distance from the clamp.
            local = local.max(compression * 4.0 * w[1] * w[1] / (std::f64::consts::PI.powi(2) * self.section[i].1));
        }
        (axial / bending).max(local).max(0.0)
    }

    /// The shape of solved unknowns `x`.
    fn shape(&self, x: &[f64], iterations: usize) -> StaticShape {
        let n = self.s.len();
        let pieces = (0..n - 1)
            .map(|k| {
                let h = self.s[k + 1] - self.s[k];
                ArcPiece { length: h, curvature: (x[2 * k + 2] - x[2 * k]) / h }
            })
            .collect();
        let moment = (0..n).map(|k| x[2 * k + 1]).collect();
        StaticShape { pieces, nodes: self.s.clone(), moment, iterations }
    }
}

/// `g(θ, V) = −cos θ V_z + sin θ V_x` and its derivative in θ, from `(sin θ, cos θ)`.
fn moment_slope((sin, cos): (f64, f64), vx: f64, vz: f64) -> (f64, f64) {
    (-cos * vz + sin * vx, sin * vz + cos * vx)
}

/// The Newton system at `x = [θ₀, M₀, …]`: Jacobian (band 2/2) and residual.
fn assemble(nodes: &Nodes, x: &[f64]) -> (BandMatrix, Vec<f64>) {
    let n = nodes.s.len();
    let mut j = BandMatrix::zeros(2 * n, 2, 2);
    let mut r = vec![0.0; 2 * n];
    let (th, m) = (|k: usize| 2 * k, |k: usize| 2 * k + 1);
    j.set(0, th(0), 1.0);
    r[0] = x[th(0)];
    // Each node's (sin θ, cos θ) serves the intervals on both sides of it.
    let mut trig0 = x[th(0)].sin_cos();
    for k in 0..n - 1 {
        let h = nodes.s[k + 1] - nodes.s[k];
        let (kappa, ei) = nodes.section[k];
        let [vx0, vz0, vx1, vz1] = nodes.resultant[k];
        // θₖ₊₁ − θₖ − h κ_h − h (Mₖ + Mₖ₊₁)/(2 EI) = 0
        let row = 1 + 2 * k;
        j.set(row, th(k), -1.0);
        j.set(row, th(k + 1), 1.0);
        j.set(row, m(k), -h / (2.0 * ei));
        j.set(row, m(k + 1), -h / (2.0 * ei));
        r[row] = x[th(k + 1)] - x[th(k)] - h * kappa - h * (x[m(k)] + x[m(k + 1)]) / (2.0 * ei);
        // Mₖ₊₁ − Mₖ − (h/2)(g(θₖ, Vₖ) + g(θₖ₊₁, Vₖ₊₁)) = 0
        let row = 2 + 2 * k;
        let trig1 = x[th(k + 1)].sin_cos();
        let (g0, dg0) = moment_slope(trig0, vx0, vz0);
        let (g1, dg1) = moment_slope(trig1, vx1, vz1);
        trig0 = trig1;
        j.set(row, m(k), -1.0);
        j.set(row, m(k + 1), 1.0);
        j.set(row, th(k), -0.5 * h * dg0);
        j.set(row, th(k + 1), -0.5 * h * dg1);
        r[row] = x[m(k + 1)] - x[m(k)] - 0.5 * h * (g0 + g1);
    }
    j.set(2 * n - 1, m(n - 1), 1.0);
    r[2 * n - 1] = x[m(n - 1)];
    (j, r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::beam::profile::ProfilePiece;

    fn uniform(load: f64, tip: [f64; 2]) -> StripProfile {
        let piece = ProfilePiece { load, ..ProfilePiece::unloaded(0.02, 0.0, 1e-4, 1e-3) };
        StripProfile { pieces: vec![piece], tip_force: tip }
    }

    #[test]
    fn small_uniform_load_matches_beam_theory() {
        // q L⁴ / 8 EI for a light load: the box scheme integrates the quadratic moment of a
        // uniform load exactly, so only the large-rotation correction (~θ², here 8e-11) is left.
        let (l, ei, q): (f64, f64, f64) = (0.02, 1e-4, 1e-3);
        let exact = q * l.powi(4) / (8.0 * ei);
        for n in [11, 51, 101] {
            let z = StaticSolver::new(n).solve(&uniform(q, [0.0, 0.0])).unwrap().pose_at(l).z;
            assert!(((z - exact) / exact).abs() < 1e-9, "{n}: {z} vs {exact}");
        }
    }

    #[test]
    fn large_rotation_under_an_axial_load_converges_at_second_order() {
        // A pre-curved strip (43 1/m) under a dead compression: errors against a fine grid.
        let piece = ProfilePiece::unloaded(0.02, 43.16, 3.62e-7, 1e-3);
        let profile = StripProfile { pieces: vec![piece], tip_force: [-1e-3, 0.0] };
        let tip = |n: usize| StaticSolver::new(n).solve(&profile).unwrap().pose_at(0.02).z;
        let fine = tip(3201);
        let (e1, e2) = (tip(101) - fine, tip(201) - fine);
        assert!(((e1 / e2).log2() - 2.0).abs() < 0.1, "order {}", (e1 / e2).log2());
    }

    #[test]
    fn straight_strip_buckles_at_the_euler_load() {
        let (l, ei) = (0.02, 1e-4);
        let critical = std::f64::consts::PI.powi(2) * ei / (4.0 * l * l);
        let solver = StaticSolver::new(201);
        assert!(solver.solve(&uniform(0.0, [-0.99 * critical, 0.0])).is_ok());
        assert!(matches!(
            StaticSolver::new(201).solve(&uniform(0.0, [-1.01 * critical, 0.0])),
            Err(StaticFailure::Unstable { .. })
        ));
    }
}
