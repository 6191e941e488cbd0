//! The exact sharp-front (Lucas–Washburn) model on a path of segments (brief, section 2).
//!
//! With `∂(A u)/∂x = 0` the volume flux `Q` is uniform behind the front, inertia has died out,
//! and the driving pressure `P_c + P_in` of the medium at the front is spent on Darcy drag:
//! `P = Q Σ μ ℓ_i / (k_i A_i)`. The front in segment `j` moves at `ds/dt = Q / (φ_j A_j)`, so
//!
//! `dt = (φ_j A_j / P_j) · (R_j + μ (s − s_j) / (k_j A_j)) ds`, with `R_j = Σ_{i<j} μ ℓ_i/(k_i A_i)`.
//!
//! Both the time at a position and the position at a time are closed forms (a quadratic per
//! segment). For one paper of uniform width this is `l² = ψ t`, `ψ = 2 k P_c / (φ μ)`.

use super::path::FeedPath;

/// Precomputed closed-form front motion on a path.
#[derive(Debug, Clone)]
pub struct WashburnPath {
    segments: Vec<Piece>,
}

#[derive(Debug, Clone, Copy)]
struct Piece {
    start: f64,
    length: f64,
    start_time: f64,
    /// Upstream resistance `R_j`, Pa·s/m³.
    upstream_resistance: f64,
    /// Own resistance per length `μ / (k A)`, Pa·s/m⁴.
    resistance_per_length: f64,
    /// `φ A / P`, s·m/(Pa·s) — time per unit of `resistance × length`.
    storage_over_drive: f64,
    /// Driving pressure `P_c + P_in` while the front is in this piece, Pa.
    drive: f64,
}

impl Piece {
    /// Time spent to advance `d` into this piece.
    fn time_for(&self, d: f64) -> f64 {
        self.storage_over_drive * (self.upstream_resistance * d + 0.5 * self.resistance_per_length * d * d)
    }

    /// Distance advanced into this piece after time `tau` (stable root of the quadratic).
    fn distance_after(&self, tau: f64) -> f64 {
        let c = tau / self.storage_over_drive;
        let b = self.upstream_resistance;
        let a = 0.5 * self.resistance_per_length;
        2.0 * c / (b + (b * b + 4.0 * a * c).sqrt())
    }
}

impl WashburnPath {
    /// The front model of `path` with an inlet head `inlet_pressure` (gauge, Pa).
    pub fn new(path: &FeedPath, inlet_pressure: f64) -> Self {
        let mut segments = Vec::with_capacity(path.segments.len());
        let (mut start, mut time, mut resistance) = (0.0, 0.0, 0.0);
        for seg in &path.segments {
            let drive = seg.medium.capillary_pressure + inlet_pressure;
            let piece = Piece {
                start,
                length: seg.length,
                start_time: time,
                upstream_resistance: resistance,
                resistance_per_length: seg.resistance_per_length(),
                storage_over_drive: seg.medium.porosity * seg.area() / drive,
                drive,
            };
            time += piece.time_for(seg.length);
            resistance += piece.resistance_per_length * seg.length;
            start += seg.length;
            segments.push(piece);
        }
        WashburnPath { segments }
    }

    /// Path length, m.
    pub fn length(&self) -> f64 {
        self.segments.last().map(|p| p.start + p.length).unwrap_or(0.0)
    }

    /// Time at which the front reaches path position `s`, s. Positions past the end give the
    /// time of full wetting.
    pub fn time_at(&self, s: f64) -> f64 {
        let s = s.clamp(0.0, self.length());
        let piece = self.piece_at_position(s);
        piece.start_time + piece.time_for(s - piece.start)
    }

    /// Front position at time `t`, m, clamped to the path length.
    pub fn position_at(&self, t: f64) -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        let i = self.segments.partition_point(|p| p.start_time <= t).saturating_sub(1);
        let piece = self.segments[i];
        (piece.start + piece.distance_after(t - piece.start_time).min(piece.length)).min(self.length())
    }

    /// Time to wet the whole path, s.
    pub fn full_wet_time(&self) -> f64 {
        self.time_at(self.length())
    }

    /// Volume flux behind the front when the front is at path position `front`, m³/s.
    pub fn flux_at_front(&self, front: f64) -> f64 {
        let front = front.clamp(0.0, self.length());
        let piece = self.piece_at_position(front);
        let resistance = piece.upstream_resistance + piece.resistance_per_length * (front - piece.start);
        if resistance > 0.0 {
            piece.drive / resistance
        } else {
            f64::INFINITY
        }
    }

    fn piece_index(&self, s: f64) -> usize {
        self.segments.partition_point(|p| p.start <= s).saturating_sub(1)
    }

    fn piece_at_position(&self, s: f64) -> Piece {
        self.segments[self.piece_index(s)]
    }
}
