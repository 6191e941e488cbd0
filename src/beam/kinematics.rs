//! Exact inextensible centreline of a strip whose curvature is constant on pieces:
//! `θ(s) = ∫ κ ds`, `x = ∫ cos θ ds`, `z = ∫ sin θ ds` (brief, section 3), integrated in closed
//! form over each piece (a circular arc or a straight segment).
//!
//! `x` runs along the undeformed strip from the clamp, `z` across it, positive toward the tape
//! side; `θ` is the rotation toward the tape side.

/// A piece of strip of constant curvature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArcPiece {
    /// Arc length, m.
    pub length: f64,
    /// Curvature, 1/m, positive toward the tape side.
    pub curvature: f64,
}

/// Position and rotation of a point on the centreline.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// Along the undeformed strip, m.
    pub x: f64,
    /// Across it, toward the tape side, m.
    pub z: f64,
    /// Rotation toward the tape side, rad.
    pub theta: f64,
}

/// How far the facing corner of a section lags its mid-plane point in travel, m: the corner
/// of the face toward `+z` (the pad's side) of a laminate of thickness `thickness` whose
/// mid-plane point has turned by `theta` sits at `z + (h/2) cos θ`, so measured from its place
/// on the flat strip (`h/2`) it has travelled `(h/2)(1 − cos θ) = h sin²(θ/2)` less.
pub fn facing_offset(theta: f64, thickness: f64) -> f64 {
    let half = (0.5 * theta).sin();
    thickness * half * half
}

/// The travel of the facing corner of a section whose mid-plane point has travelled
/// `midplane` (m) and turned by `theta` (rad), for a laminate of thickness `thickness` (m):
/// `midplane − (h/2)(1 − cos θ)`. The one copy of this formula: every model observes the
/// valve's closing point through it.
pub fn facing_travel(midplane: f64, theta: f64, thickness: f64) -> f64 {
    midplane - facing_offset(theta, thickness)
}

/// `sin φ / φ`, accurate near zero.
fn sinc(phi: f64) -> f64 {
    if phi.abs() < 1e-4 {
        1.0 - phi * phi / 6.0
    } else {
        phi.sin() / phi
    }
}

/// `(1 − cos φ) / φ`, accurate near zero.
fn versc(phi: f64) -> f64 {
    if phi.abs() < 1e-4 {
        phi / 2.0 - phi.powi(3) / 24.0
    } else {
        let h = (phi / 2.0).sin();
        2.0 * h * h / phi
    }
}

impl Pose {
    /// The travel of the facing corner of this section, for a laminate of `thickness`.
    pub fn facing_travel(&self, thickness: f64) -> f64 {
        facing_travel(self.z, self.theta, thickness)
    }

    /// The pose after an arc of `length` at `curvature` from this one.
    pub fn advance(self, length: f64, curvature: f64) -> Pose {
        let phi = curvature * length;
        let (s0, c0) = self.theta.sin_cos();
        let (a, b) = (sinc(phi), versc(phi));
        Pose { x: self.x + length * (c0 * a - s0 * b), z: self.z + length * (s0 * a + c0 * b), theta: self.theta + phi }
    }
}

/// The pose at arc length `s` along `pieces`, starting from the clamp (`Pose::default()`).
/// Positions beyond the last piece give the tip.
pub fn pose_at(pieces: &[ArcPiece], s: f64) -> Pose {
    let mut pose = Pose::default();
    let mut travelled = 0.0;
    for p in pieces {
        if s <= travelled + p.length {
            return pose.advance((s - travelled).max(0.0), p.curvature);
        }
        pose = pose.advance(p.length, p.curvature);
        travelled += p.length;
    }
    pose
}

/// Poses at the start of every piece and at the tip (`pieces.len() + 1` poses).
pub fn poses(pieces: &[ArcPiece]) -> Vec<Pose> {
    let mut out = Vec::with_capacity(pieces.len() + 1);
    let mut pose = Pose::default();
    out.push(pose);
    for p in pieces {
        pose = pose.advance(p.length, p.curvature);
        out.push(pose);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_matches_circle() {
        let r = 0.02317;
        let l = 0.02;
        let end = pose_at(&[ArcPiece { length: l, curvature: 1.0 / r }], l);
        assert!((end.z - r * (1.0 - (l / r).cos())).abs() < 1e-15);
        assert!((end.x - r * (l / r).sin()).abs() < 1e-15);
        assert!((end.theta - l / r).abs() < 1e-15);
    }

    #[test]
    fn straight_after_arc_is_tangent() {
        let r = 0.02;
        let l = 0.005;
        let rest = 0.01;
        let tip =
            pose_at(&[ArcPiece { length: l, curvature: 1.0 / r }, ArcPiece { length: rest, curvature: 0.0 }], 1.0);
        let expect = r * (1.0 - (l / r).cos()) + rest * (l / r).sin();
        assert!((tip.z - expect).abs() < 1e-15);
    }
}
