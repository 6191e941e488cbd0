//! The statically determinate cantilever (brief, section 3): with no axial load and no
//! dynamics, `w'' = κ_h + M_load / EI`, and the load moment of the strip's own weight is taken
//! on the deformed centreline. The weight moment depends on the shape, so the shape is found
//! by fixed-point iteration to a stated tolerance.

use super::kinematics::{ArcPiece, Pose};

/// A piece of strip with uniform section and load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadedPiece {
    /// Arc length, m.
    pub length: f64,
    /// Stress-free curvature from swelling, 1/m.
    pub eigencurvature: f64,
    /// Bending rigidity, N·m².
    pub rigidity: f64,
    /// Load per length across the strip, N/m, positive toward the tape side.
    pub load_per_length: f64,
}

/// Converged shape, or the last iterate with `converged == false`.
#[derive(Debug, Clone, PartialEq)]
pub struct DeterminateShape {
    /// Constant-curvature pieces of the solved centreline.
    pub pieces: Vec<ArcPiece>,
    /// Fixed-point iterations taken.
    pub iterations: usize,
    /// Whether the rotation change fell below the tolerance.
    pub converged: bool,
    /// Largest rotation change of the last iteration, rad.
    pub residual: f64,
}

/// Tolerance on the largest change of piece rotation `Δκ · length` between iterations, rad.
pub const ROTATION_TOLERANCE: f64 = 1e-12;
/// Iteration limit of the fixed-point loop.
pub const MAX_ITERATIONS: usize = 500;

/// Solve the self-weight shape. The moment at each piece's midpoint is the moment of all
/// loads beyond it about that point, with horizontal lever arms on the deformed centreline;
/// the piece's curvature takes that midpoint value (second order in the piece length).
pub fn solve(loaded: &[LoadedPiece]) -> DeterminateShape {
    let mut pieces: Vec<ArcPiece> =
        loaded.iter().map(|p| ArcPiece { length: p.length, curvature: p.eigencurvature }).collect();
    let has_load = loaded.iter().any(|p| p.load_per_length != 0.0);
    if !has_load {
        return DeterminateShape { pieces, iterations: 0, converged: true, residual: 0.0 };
    }
    let n = loaded.len();
    let mut mid_x = vec![0.0; n];
    let mut mid_cos = vec![0.0; n];
    for iteration in 1..=MAX_ITERATIONS {
        // Midpoints on the current shape.
        let mut pose = Pose::default();
        for (i, p) in pieces.iter().enumerate() {
            let mid = pose.advance(p.length / 2.0, p.curvature);
            mid_x[i] = mid.x;
            mid_cos[i] = mid.theta.cos();
            pose = pose.advance(p.length, p.curvature);
        }
        // Moments from the tip inward: M_i = Σ_{j>i} F_j (x_j − x_i) + own outer half.
        let mut change: f64 = 0.0;
        let (mut force, mut first_moment) = (0.0, 0.0); // Σ F_j and Σ F_j x_j beyond i
        for i in (0..n).rev() {
            let p = &loaded[i];
            let half = p.load_per_length * p.length / 2.0;
            let own = half * (p.length / 4.0) * mid_cos[i];
            let moment = first_moment - force * mid_x[i] + own;
            let curvature = p.eigencurvature + moment / p.rigidity;
            change = change.max(((curvature - pieces[i].curvature) * p.length).abs());
            pieces[i].curvature = curvature;
            force += p.load_per_length * p.length;
            first_moment += p.load_per_length * p.length * mid_x[i];
        }
        let converged = change < ROTATION_TOLERANCE;
        if !change.is_finite() || converged || iteration == MAX_ITERATIONS {
            return DeterminateShape { pieces, iterations: iteration, converged, residual: change };
        }
    }
    unreachable!("the loop returns on its last iteration")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::beam::kinematics::pose_at;

    #[test]
    fn small_uniform_load_matches_beam_theory_at_second_order() {
        // q L⁴ / 8 EI for a light load; errors fall ~4× per halving of the piece length.
        let (l, ei, q): (f64, f64, f64) = (0.02, 1e-4, 1e-3);
        let exact = q * l.powi(4) / (8.0 * ei);
        let err = |n: usize| {
            let pieces =
                vec![LoadedPiece { length: l / n as f64, eigencurvature: 0.0, rigidity: ei, load_per_length: q }; n];
            let shape = solve(&pieces);
            assert!(shape.converged);
            (pose_at(&shape.pieces, l).z - exact).abs() / exact
        };
        let (e1, e2) = (err(50), err(100));
        assert!(e2 < 2e-4, "{e2}");
        assert!((e1 / e2).log2() > 1.8, "order {}", (e1 / e2).log2());
    }
}
