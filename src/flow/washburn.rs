//! The exact sharp-front (Lucas–Washburn) model on a path of segments (brief, section 2).
//!
//! With `∂(A u)/∂x = 0` the volume flux `Q` is uniform behind the front and inertia has died
//! out, so Darcy's law integrated from the inlet (head `P_in`) to the front (liquid pressure
//! `−P_c`) gives `Q R(s) = P_c + P_in − ρ g H(s)`, with `R(s) = Σ μ ℓ_i/(k_i A_i)` the
//! resistance and `H(s)` the height of the front above the inlet. In segment `j`, at a distance
//! `u` into it, `R = R_j + r_j u` and the drive is `D = c_j − g_j u` (`g_j = ρ g sin α_j`); the
//! front moves at `du/dt = Q/(φ_j A_j)`, so
//!
//! `t_j(u) = φ_j A_j ∫₀ᵘ (R_j + r_j v)/(c_j − g_j v) dv
//!        = (φ_j A_j / c_j) · (R_j u φ₁(x) + r_j u² φ₂(x))`, `x = g_j u / c_j`,
//!
//! with `φ₁(x) = −ln(1−x)/x` and `φ₂(x) = (−ln(1−x) − x)/x²` (both → 1 and ½ as `x → 0`,
//! which is the level path: a quadratic, and `l² = ψ t` for one uniform paper with
//! `ψ = 2 k P_c/(φ μ)`). A climbing path whose drive reaches zero stalls at the capillary rise
//! height `u = c_j/g_j`, approached only as `t → ∞`; a drive that is not positive where a
//! segment starts (suction at the inlet stronger than the capillary pressure) never lets the
//! front in. Times past a stall are infinite.
//!
//! With evaporation ([`super::evaporation`]) the drive of piece `j` loses the quadratic
//! `K_j + q_j R_j u + r_j q_j u²/2`: `c_j` and `g_j` take its first two terms and the piece's
//! `curvature` `a_j = r_j q_j/2` the last, and the time is the closed form of
//! [`super::evaporation::rational_integral`]. Without evaporation every coefficient is the
//! one above, bit for bit.

use super::evaporation::{positive_root, rational_integral};
use super::path::FeedPath;
use super::strip_head::{HeadProfile, HeadedSegment};
use crate::numerics::root::{bracketed_root, RootSettings};

/// Precomputed closed-form front motion on a path.
#[derive(Debug, Clone)]
pub struct WashburnPath {
    pieces: Vec<Piece>,
    /// Where the front stops for good (the path end, or a stall), m.
    reach: f64,
    /// The last piece (the strip) with the head of its deformation, if it has one.
    strip: Option<HeadedSegment>,
    /// When and where a finite sample runs out, if it does ([`WashburnPath::with_sample`]).
    exhausted: Option<(f64, f64)>,
}

#[derive(Debug, Clone, Copy)]
struct Piece {
    start: f64,
    length: f64,
    /// Time the front enters this piece (infinite if it never does), s.
    start_time: f64,
    /// Upstream resistance `R_j`, Pa·s/m³.
    upstream_resistance: f64,
    /// Own resistance per length `r_j = μ / (k A)`, Pa·s/m⁴.
    resistance_per_length: f64,
    /// Pore area `φ A`, m².
    storage: f64,
    /// Drive where the piece starts, `c_j`, Pa.
    drive: f64,
    /// Loss of drive per length, `g_j = ρ g sin α` (plus `q_j R_j` with evaporation), Pa/m.
    head_gradient: f64,
    /// Loss of drive per length squared from evaporation, `a_j = r_j q_j / 2`, Pa/m².
    curvature: f64,
    /// Evaporation rate of the wet path upstream, `C_j`, m³/s.
    upstream_evaporation: f64,
    /// Evaporation per length of this piece, `q_j`, m²/s.
    evaporation_per_length: f64,
    /// Volume evaporated by the time the front enters this piece, m³.
    start_evaporated: f64,
}

/// `φ₁(x) = −ln(1−x)/x` and `φ₂(x) = (−ln(1−x) − x)/x²`, accurate near `x = 0`.
fn log_factors(x: f64) -> (f64, f64) {
    if x.abs() < 0.1 {
        let (mut p1, mut p2, mut power) = (1.0, 0.5, 1.0);
        for k in 2..40 {
            power *= x;
            p1 += power / k as f64;
            p2 += power / (k + 1) as f64;
            if power.abs() < 1e-18 {
                break;
            }
        }
        (p1, p2)
    } else {
        let log = -(-x).ln_1p();
        (log / x, (log - x) / (x * x))
    }
}

impl Piece {
    /// Distance into the piece at which the front stalls (drive zero), if within reach.
    fn stall(&self) -> Option<f64> {
        if self.drive <= 0.0 {
            return Some(0.0);
        }
        if self.curvature > 0.0 {
            return Some(positive_root(self.quadratic())).filter(|u| *u <= self.length);
        }
        (self.head_gradient > 0.0).then(|| self.drive / self.head_gradient).filter(|u| *u <= self.length)
    }

    /// Time spent to advance `u` into this piece (infinite at or past a stall).
    fn time_for(&self, u: f64) -> f64 {
        if u <= 0.0 {
            return 0.0;
        }
        if self.curvature > 0.0 {
            let (r0, r) = (self.upstream_resistance, self.resistance_per_length);
            return self.storage * rational_integral([r0, r, 0.0], self.quadratic(), u);
        }
        let x = self.head_gradient * u / self.drive;
        if self.drive <= 0.0 || x >= 1.0 {
            return f64::INFINITY;
        }
        let (p1, p2) = log_factors(x);
        self.storage / self.drive * (self.upstream_resistance * u * p1 + self.resistance_per_length * u * u * p2)
    }

    /// Distance advanced into this piece after time `tau` (level: the stable root of the
    /// quadratic; inclined: a bracketed root of the monotone `t_j(u) = τ`).
    fn distance_after(&self, tau: f64) -> f64 {
        let (a, b) = (0.5 * self.resistance_per_length, self.upstream_resistance);
        let c = tau * self.drive / self.storage;
        let level = 2.0 * c / (b + (b * b + 4.0 * a * c).sqrt());
        if (self.head_gradient == 0.0 && self.curvature == 0.0) || tau <= 0.0 {
            return level;
        }
        let end = self.stall().unwrap_or(self.length).min(self.length);
        let t_end = self.time_for(end);
        if t_end <= tau {
            return end;
        }
        // At a stall the time is infinite: bracket the root below it, where it is finite.
        let (lo, hi) = if t_end.is_finite() {
            ((0.0, 0.0), (end, t_end))
        } else {
            match self.below_stall(end, tau) {
                Some(bracket) => bracket,
                None => return end,
            }
        };
        let settings = RootSettings { x_tolerance: 1e-15 * end, f_tolerance: 1e-15 * tau, max_iterations: 200 };
        let t = |u: f64| Ok::<f64, ()>(self.time_for(u));
        match bracketed_root(t, lo, hi, tau, settings) {
            Ok(out) => out.x,
            Err(()) => level.min(end),
        }
    }

    /// The drive `(c, b, a)` of the front `u` into the piece: `c − b u − a u²`.
    fn quadratic(&self) -> (f64, f64, f64) {
        (self.drive, self.head_gradient, self.curvature)
    }

    /// The drive at `u` into the piece, Pa.
    fn drive_at(&self, u: f64) -> f64 {
        if self.curvature > 0.0 {
            self.drive - (self.head_gradient + self.curvature * u) * u
        } else {
            self.drive - self.head_gradient * u
        }
    }

    /// Volume evaporated while the front advances `u` into this piece, m³:
    /// `φA ∫₀ᵘ (C_j + q_j v)(R_j + r_j v)/D(v) dv`.
    fn evaporated_for(&self, u: f64) -> f64 {
        if self.curvature <= 0.0 || u <= 0.0 {
            return 0.0;
        }
        let (c0, q, r0, r) = (
            self.upstream_evaporation,
            self.evaporation_per_length,
            self.upstream_resistance,
            self.resistance_per_length,
        );
        self.storage * rational_integral([c0 * r0, c0 * r + q * r0, q * r], self.quadratic(), u)
    }

    /// A bracket `((u₀, t₀), (u₁, t₁))` of the time `tau` below the stall at `end`, both times
    /// finite: the distance to the stall halved until the time there has reached `tau` (it grows
    /// like `−ln(1 − u/end)`); `None` when that takes the distance to round-off (the front is
    /// at the stall to machine precision).
    fn below_stall(&self, end: f64, tau: f64) -> Option<((f64, f64), (f64, f64))> {
        let mut lo = (0.0, 0.0);
        for k in 1..64 {
            let u = end * (1.0 - 0.5f64.powi(k));
            let t = self.time_for(u);
            if u >= end || !t.is_finite() {
                return None;
            }
            if t >= tau {
                return Some((lo, (u, t)));
            }
            lo = (u, t);
        }
        None
    }
}

impl WashburnPath {
    /// The front model of `path` with an inlet head `inlet_pressure` (gauge, Pa).
    pub fn new(path: &FeedPath, inlet_pressure: f64) -> Self {
        let mut pieces = Vec::with_capacity(path.segments.len());
        let (mut start, mut time, mut resistance, mut height) = (0.0, 0.0, 0.0, 0.0);
        // The evaporation upstream: its loss of drive `K`, its rate `C` and its volume so far.
        let (mut loss, mut rate, mut evaporated) = (0.0, 0.0, 0.0);
        let mut reach = f64::NAN;
        for seg in &path.segments {
            let (r, q) = (seg.resistance_per_length(), seg.evaporation_per_length());
            let piece = Piece {
                start,
                length: seg.length,
                start_time: time,
                upstream_resistance: resistance,
                resistance_per_length: r,
                storage: seg.medium.porosity * seg.area(),
                drive: seg.medium.capillary_pressure + inlet_pressure
                    - seg.medium.density * crate::materials::GRAVITY * height
                    - loss,
                head_gradient: seg.head_gradient() + q * resistance,
                curvature: 0.5 * r * q,
                upstream_evaporation: rate,
                evaporation_per_length: q,
                start_evaporated: evaporated,
            };
            if reach.is_nan() {
                if let Some(u) = piece.stall() {
                    reach = start + u;
                }
            }
            time += piece.time_for(seg.length);
            evaporated += piece.evaporated_for(seg.length);
            loss += q * seg.length * (resistance + 0.5 * r * seg.length);
            rate += q * seg.length;
            resistance += r * seg.length;
            height += seg.incline.sin() * seg.length;
            start += seg.length;
            pieces.push(piece);
        }
        WashburnPath { pieces, reach: if reach.is_nan() { start } else { reach }, strip: None, exhausted: None }
    }

    /// The same path with the strip (its last segment) losing `extra(u)` of drive, Pa, at a
    /// distance `u` into it: the hydrostatic head of the strip's deformation
    /// ([`super::strip_head`]).
    pub fn with_strip_head(mut self, extra: HeadProfile) -> Self {
        let Some(p) = self.pieces.last().copied() else { return self };
        let coefficients =
            (p.upstream_resistance, p.resistance_per_length, p.storage, p.drive, p.head_gradient, p.length);
        let strip = HeadedSegment::evaporating(coefficients, p.curvature, extra);
        let closed_form_stall = p.stall().map(|u| p.start + u);
        if self.reach >= self.length() || closed_form_stall == Some(self.reach) {
            self.reach = strip.stall().map_or(p.start + p.length, |u| p.start + u);
        }
        self.strip = Some(strip);
        self
    }

    /// The headed strip, if `piece` is the last one and has a head.
    fn headed(&self, piece: &Piece) -> Option<&HeadedSegment> {
        let last = self.pieces.last()?;
        (piece.start == last.start && piece.length == last.length).then_some(self.strip.as_ref()).flatten()
    }

    /// The extra head of the strip's deformation, if the path has one.
    pub fn strip_head(&self) -> Option<&HeadProfile> {
        self.strip.as_ref().map(HeadedSegment::extra)
    }

    /// Path length, m.
    pub fn length(&self) -> f64 {
        self.pieces.last().map(|p| p.start + p.length).unwrap_or(0.0)
    }

    /// The farthest position the front ever reaches, m: the path length, where it stalls, or
    /// where the sample runs out.
    pub fn reach(&self) -> f64 {
        self.exhausted.map_or(self.reach, |(_, s)| s.min(self.reach))
    }

    /// Whether the front stalls before the end of the path (a sample running out is not a
    /// stall).
    pub fn stalls(&self) -> bool {
        self.reach < self.length()
    }

    /// Where the front stalls (the path length when it does not), m.
    pub fn stall_reach(&self) -> f64 {
        self.reach
    }

    /// Time at which the front reaches path position `s`, s (infinite at or past a stall or
    /// where the sample ran out; positions past the end give the time of full wetting).
    pub fn time_at(&self, s: f64) -> f64 {
        let s = s.clamp(0.0, self.length());
        if self.exhausted.is_some_and(|(_, at)| s > at) {
            return f64::INFINITY;
        }
        let piece = self.piece_at_position(s);
        let u = s - piece.start;
        piece.start_time + self.headed(&piece).map_or_else(|| piece.time_for(u), |h| h.time_for(u))
    }

    /// Front position at time `t`, m.
    pub fn position_at(&self, t: f64) -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        let i = self.pieces.partition_point(|p| p.start_time <= t).saturating_sub(1);
        let piece = self.pieces[i];
        let tau = t - piece.start_time;
        let u = self.headed(&piece).map_or_else(|| piece.distance_after(tau), |h| h.distance_after(tau));
        (piece.start + u.min(piece.length)).min(self.reach())
    }

    /// Time to wet the whole path, s (infinite if the front stalls).
    pub fn full_wet_time(&self) -> f64 {
        self.time_at(self.length())
    }

    /// Volume flux behind the front when the front is at path position `front`, m³/s
    /// (zero at a stall, infinite at the inlet).
    pub fn flux_at_front(&self, front: f64) -> f64 {
        let front = front.clamp(0.0, self.length());
        if self.exhausted.is_some_and(|(_, at)| front >= at) {
            return 0.0;
        }
        let piece = self.piece_at_position(front);
        let u = front - piece.start;
        let resistance = piece.upstream_resistance + piece.resistance_per_length * u;
        let drive = self.headed(&piece).map_or_else(|| piece.drive_at(u), |h| h.drive_at(u)).max(0.0);
        if resistance > 0.0 {
            drive / resistance
        } else if drive > 0.0 {
            f64::INFINITY
        } else {
            0.0
        }
    }

    /// Evaporation rate of the wet path when the front is at `s`, m³/s.
    pub fn evaporation_rate_at(&self, s: f64) -> f64 {
        let piece = self.piece_at_position(s.clamp(0.0, self.length()));
        piece.upstream_evaporation + piece.evaporation_per_length * (s - piece.start).clamp(0.0, piece.length)
    }

    /// Volume evaporated by the time the front reaches `s`, m³ (infinite at or past a stall).
    pub fn evaporated_to(&self, s: f64) -> f64 {
        let piece = self.piece_at_position(s.clamp(0.0, self.length()));
        let u = (s - piece.start).clamp(0.0, piece.length);
        let within = match self.headed(&piece) {
            Some(h) => h.evaporated_for(u, piece.upstream_evaporation, piece.evaporation_per_length),
            None => piece.evaporated_for(u),
        };
        piece.start_evaporated + within
    }

    /// Volume evaporated by time `t`, m³: to where the front is, then at that front's rate
    /// (the front stands still at a stall, at the path's end or where the sample ran out).
    pub fn evaporated_at(&self, t: f64) -> f64 {
        if t <= 0.0 || self.pieces.iter().all(|p| p.evaporation_per_length == 0.0) {
            return 0.0;
        }
        let mut s = self.position_at(t);
        // At a stall the time is infinite: step back to where it is finite.
        let mut back = (s - self.piece_at_position(s).start).max(0.0);
        while !self.evaporated_to(s).is_finite() || !self.time_at(s).is_finite() {
            back *= 0.5;
            s -= back;
            if back <= 0.0 {
                return f64::INFINITY;
            }
        }
        let since = (t - self.time_at(s)).max(0.0);
        self.evaporated_to(s) + self.evaporation_rate_at(s) * since
    }

    /// Liquid taken from the inlet by the time the front reaches `s`: the pore volume behind
    /// the front and the evaporated volume, m³.
    pub fn intake_to(&self, s: f64) -> f64 {
        let pores: f64 = self.pieces.iter().map(|p| p.storage * (s - p.start).clamp(0.0, p.length)).sum();
        pores + self.evaporated_to(s)
    }

    /// The same path fed by a sample of `volume`, m³: the fronts stop where the pore volume
    /// behind them and the evaporated volume reach it (docs/model.md, "A finite sample").
    pub fn with_sample(mut self, volume: f64) -> Self {
        if !volume.is_finite() {
            return self;
        }
        let (end, total) = (self.reach, self.intake_to(self.reach));
        if total.is_finite() && total <= volume {
            let rate = self.evaporation_rate_at(end);
            if end >= self.length() && rate > 0.0 && self.time_at(end).is_finite() {
                self.exhausted = Some((self.time_at(end) + (volume - total) / rate, end));
            }
            return self;
        }
        let settings = RootSettings { x_tolerance: 1e-15 * end, f_tolerance: 1e-15 * volume, max_iterations: 200 };
        let f = |s: f64| Ok::<f64, ()>(self.intake_to(s).min(f64::MAX));
        let hi = if total.is_finite() { end } else { self.below_reach(volume) };
        let at = bracketed_root(f, (0.0, 0.0), (hi, self.intake_to(hi).min(f64::MAX)), volume, settings)
            .map_or(hi, |out| out.x);
        self.exhausted = Some((self.time_at(at), at));
        self
    }

    /// A position below a stall whose intake exceeds `volume` (the intake grows without bound
    /// toward the stall).
    fn below_reach(&self, volume: f64) -> f64 {
        let start = self.piece_at_position(self.reach).start;
        let mut s = self.reach;
        for k in 1..64 {
            s = self.reach - (self.reach - start) * 0.5f64.powi(k);
            if self.intake_to(s) >= volume {
                break;
            }
        }
        s
    }

    /// When and where the sample ran out: `(time, position)`, if it does.
    pub fn exhaustion(&self) -> Option<(f64, f64)> {
        self.exhausted
    }

    fn piece_at_position(&self, s: f64) -> Piece {
        let i = self.pieces.partition_point(|p| p.start <= s).saturating_sub(1);
        // A zero-length piece never holds the front: step past it.
        let mut i = i.min(self.pieces.len() - 1);
        while i + 1 < self.pieces.len() && self.pieces[i].length == 0.0 {
            i += 1;
        }
        self.pieces[i]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_factors_are_continuous_across_the_series_switch() {
        for x in [0.0999999, 0.1, -0.0999999, -0.1, 0.5, -3.0] {
            let (p1, p2) = log_factors(x);
            let log = -(-x).ln_1p();
            assert!((p1 - log / x).abs() < 1e-13 * p1.abs(), "{x}");
            assert!((p2 - (log - x) / (x * x)).abs() < 1e-9 * p2.abs(), "{x}");
        }
        assert_eq!(log_factors(0.0), (1.0, 0.5));
    }
}
