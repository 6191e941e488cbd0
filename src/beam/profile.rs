//! The strip's properties along its length at one instant: pieces of uniform section, mass and
//! load, clamp first, plus a dead force at the tip. Both the quasi-static shape solver and the
//! finite-difference beam take their inputs from here.
//!
//! Loads are *dead*: they keep their direction in space as the strip deforms. `x` runs along
//! the undeformed strip from the clamp, `z` across it toward the tape side.

/// A stretch of strip with uniform properties.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfilePiece {
    /// Length, m.
    pub length: f64,
    /// Stress-free curvature, 1/m.
    pub eigencurvature: f64,
    /// Bending rigidity, N·m².
    pub rigidity: f64,
    /// Mass per length (strip and liquid), kg/m.
    pub mass: f64,
    /// Dead load per length across the strip, toward the tape, N/m (weight `m g cos α`).
    pub load: f64,
    /// Dead load per length along the strip, toward the tip, N/m (weight `−m g sin α`).
    pub load_along: f64,
    /// Compression from the liquid's momentum flux `m_f u²` here, N (the fluid-conveying
    /// term, in conservation form: see [`crate::beam::fdm`]).
    pub compression: f64,
}

impl ProfilePiece {
    /// A piece with no loads.
    pub fn unloaded(length: f64, eigencurvature: f64, rigidity: f64, mass: f64) -> ProfilePiece {
        ProfilePiece { length, eigencurvature, rigidity, mass, load: 0.0, load_along: 0.0, compression: 0.0 }
    }
}

/// Properties along the strip, clamp first.
#[derive(Debug, Clone, PartialEq)]
pub struct StripProfile {
    /// Pieces in order from the clamp; their lengths add to the strip length.
    pub pieces: Vec<ProfilePiece>,
    /// Dead force at the tip `(along, across)`, N: an applied axial tension is `(N, 0)`.
    pub tip_force: [f64; 2],
}

impl StripProfile {
    /// A profile of `pieces` with no tip force.
    pub fn new(pieces: Vec<ProfilePiece>) -> StripProfile {
        StripProfile { pieces, tip_force: [0.0, 0.0] }
    }

    /// Strip length, m.
    pub fn length(&self) -> f64 {
        self.pieces.iter().map(|p| p.length).sum()
    }

    /// Whether any load acts (then the shape is not the stress-free one).
    pub fn is_loaded(&self) -> bool {
        self.tip_force != [0.0, 0.0]
            || self.pieces.iter().any(|p| p.load != 0.0 || p.load_along != 0.0 || p.compression != 0.0)
    }

    /// Arc lengths where the pieces meet (excluding the clamp and the tip), m.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut s = 0.0;
        let n = self.pieces.len();
        self.pieces[..n.saturating_sub(1)]
            .iter()
            .map(|p| {
                s += p.length;
                s
            })
            .collect()
    }

    /// Index of the piece holding arc length `s` (the later one at a boundary).
    pub fn piece_index(&self, s: f64) -> usize {
        let mut start = 0.0;
        for (i, p) in self.pieces.iter().enumerate() {
            if s < start + p.length {
                return i;
            }
            start += p.length;
        }
        self.pieces.len() - 1
    }

    /// The piece holding arc length `s`.
    pub fn piece_at(&self, s: f64) -> &ProfilePiece {
        &self.pieces[self.piece_index(s)]
    }

    /// Resultant `(along, across)` of the dead loads beyond arc length `s`, tip force
    /// included, N.
    pub fn resultant_beyond(&self, s: f64) -> [f64; 2] {
        let mut out = self.tip_force;
        let mut start = 0.0;
        for p in &self.pieces {
            let d = (start + p.length - s.max(start)).max(0.0);
            out[0] += p.load_along * d;
            out[1] += p.load * d;
            start += p.length;
        }
        out
    }

    /// Averages over `[a, b]` of (κ_h, 1/EI, m, q, P), for the finite-difference nodes.
    pub fn average(&self, a: f64, b: f64) -> [f64; 5] {
        let mut acc = [0.0; 5];
        let mut start = 0.0;
        for p in &self.pieces {
            let (lo, hi) = (a.max(start), b.min(start + p.length));
            if hi > lo {
                let w = hi - lo;
                acc[0] += w * p.eigencurvature;
                acc[1] += w / p.rigidity;
                acc[2] += w * p.mass;
                acc[3] += w * p.load;
                acc[4] += w * p.compression;
            }
            start += p.length;
        }
        let span = (b - a).max(f64::MIN_POSITIVE);
        acc.map(|x| x / span)
    }

    /// Mean axial tension over `[a, b]` from the dead loads (`F_x` at the tip plus the
    /// along-strip loads beyond each point), N.
    pub fn mean_tension(&self, a: f64, b: f64) -> f64 {
        if self.tip_force[0] == 0.0 && self.pieces.iter().all(|p| p.load_along == 0.0) {
            return 0.0;
        }
        if b <= a {
            return self.resultant_beyond(a)[0];
        }
        // The tension is piecewise linear in s: Simpson's rule on each piece part is exact.
        let mut cuts = vec![a];
        cuts.extend(self.breakpoints().into_iter().filter(|s| *s > a && *s < b));
        cuts.push(b);
        let integral: f64 = cuts
            .windows(2)
            .map(|w| {
                let m = 0.5 * (w[0] + w[1]);
                (w[1] - w[0]) / 6.0
                    * (self.resultant_beyond(w[0])[0]
                        + 4.0 * self.resultant_beyond(m)[0]
                        + self.resultant_beyond(w[1])[0])
            })
            .sum();
        integral / (b - a)
    }
}
