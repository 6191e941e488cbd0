//! Self-contact of the centreline: where a strip of piecewise-constant curvature meets itself
//! or turns past a full turn. The shape is the inextensible centreline of
//! [`super::kinematics`]; the strip's thickness and its clamp are not part of it.
//!
//! An arc of curvature `κ` and length `l` overlaps itself once `|κ| l ≥ 2π`. A straight part
//! that follows an arc is tangent to the arc's circle, and a tangent meets its circle only at
//! the point of tangency, so an unloaded strip (one wet arc, one straight dry part, either
//! order) meets itself exactly when its wet arc closes, `|κ| l ≥ 2π`, when the tip has turned
//! a full turn too (docs/model.md). A loaded shape is checked here by its chords.

use super::kinematics::{ArcPiece, Pose};

/// Largest turn of one chord of the polygon a shape is checked on, rad (1°): a chord's sagitta
/// is `R δ²/8`, 3.8e-5 of the local radius.
pub const CHORD_TURN: f64 = std::f64::consts::PI / 180.0;

/// How a centreline comes into contact with itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Contact {
    /// The tip has turned past a full turn, `|θ(L)| ≥ 2π` (rad).
    FullTurn(f64),
    /// Two parts of the centreline cross, at arc lengths `(s₁, s₂)` from the clamp, m.
    Crossing(f64, f64),
}

/// The first contact of the centreline `pieces`, if it touches itself: a tip turned past a
/// full turn, or two chords that cross (checked only where the tangent turns through at least
/// a half turn: a curve whose tangent stays within an angle below `π` is monotone along the
/// bisector, so it cannot meet itself).
pub fn self_contact(pieces: &[ArcPiece]) -> Option<Contact> {
    let points = chords(pieces);
    let tip = points.last().map_or(0.0, |p| p.1.theta);
    if tip.abs() >= 2.0 * std::f64::consts::PI {
        return Some(Contact::FullTurn(tip));
    }
    let (lo, hi) = points.iter().fold((0.0f64, 0.0f64), |(lo, hi), p| (lo.min(p.1.theta), hi.max(p.1.theta)));
    if hi - lo < std::f64::consts::PI {
        return None;
    }
    first_crossing(&points)
}

/// The vertices of the chord polygon of `pieces` (arc length, pose), at most [`CHORD_TURN`]
/// apart in turn, clamp first.
fn chords(pieces: &[ArcPiece]) -> Vec<(f64, Pose)> {
    let mut out = vec![(0.0, Pose::default())];
    let (mut s, mut pose) = (0.0, Pose::default());
    for p in pieces.iter().filter(|p| p.length > 0.0) {
        let n = ((p.curvature * p.length).abs() / CHORD_TURN).ceil().max(1.0) as usize;
        let h = p.length / n as f64;
        for _ in 0..n {
            pose = pose.advance(h, p.curvature);
            s += h;
            out.push((s, pose));
        }
    }
    out
}

/// The first pair of non-adjacent chords of `points` that cross or touch, by the later chord.
fn first_crossing(points: &[(f64, Pose)]) -> Option<Contact> {
    let seg = |i: usize| ([points[i].1.x, points[i].1.z], [points[i + 1].1.x, points[i + 1].1.z]);
    for j in 2..points.len().saturating_sub(1) {
        let b = seg(j);
        for i in 0..j - 1 {
            let a = seg(i);
            if segments_meet(a, b) {
                return Some(Contact::Crossing(points[i].0, points[j].0));
            }
        }
    }
    None
}

type Point = [f64; 2];

/// Twice the signed area of `(p, q, r)`.
fn orient(p: Point, q: Point, r: Point) -> f64 {
    (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
}

/// Whether `r`, collinear with the segment `(p, q)`, lies on it.
fn on_segment(p: Point, q: Point, r: Point) -> bool {
    r[0] >= p[0].min(q[0]) && r[0] <= p[0].max(q[0]) && r[1] >= p[1].min(q[1]) && r[1] <= p[1].max(q[1])
}

/// Whether the closed segments `a` and `b` share a point.
fn segments_meet(a: (Point, Point), b: (Point, Point)) -> bool {
    let (d1, d2) = (orient(b.0, b.1, a.0), orient(b.0, b.1, a.1));
    let (d3, d4) = (orient(a.0, a.1, b.0), orient(a.0, a.1, b.1));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    (d1 == 0.0 && on_segment(b.0, b.1, a.0))
        || (d2 == 0.0 && on_segment(b.0, b.1, a.1))
        || (d3 == 0.0 && on_segment(a.0, a.1, b.0))
        || (d4 == 0.0 && on_segment(a.0, a.1, b.1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_segments_meet_and_parallel_ones_do_not() {
        assert!(segments_meet(([0.0, 0.0], [1.0, 1.0]), ([0.0, 1.0], [1.0, 0.0])));
        assert!(!segments_meet(([0.0, 0.0], [1.0, 0.0]), ([0.0, 1.0], [1.0, 1.0])));
        assert!(segments_meet(([0.0, 0.0], [2.0, 0.0]), ([1.0, 0.0], [3.0, 0.0])));
        assert!(!segments_meet(([0.0, 0.0], [1.0, 0.0]), ([2.0, 0.0], [3.0, 0.0])));
    }
}
