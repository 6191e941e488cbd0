//! The front on the strip when the strip's own deformation adds a hydrostatic head.
//!
//! The closed form of [`super::washburn`] takes the head along each segment as linear in the
//! distance (a straight, inclined segment). A strip that curls moves its wetted points up or
//! down, so the height of the front above the strip's feed point gains `δ(u)/(ρ g)`, a smooth
//! function of the wetted length `u` given by the caller (docs/model.md, "The head on the
//! curled strip"). The drive is then `D(u) = c − g u − δ(u)` and the time
//!
//! `t(u) = φA ∫₀ᵘ (R + r v)/D(v) dv`
//!
//! is a quadrature: Gauss–Legendre on panels. Where the drive reaches zero at `u*` (a stall),
//! the variable `w = −ln(1 − v/u*)` takes the logarithmic singularity out: the integrand
//! `(R + r v)(u* − v)/D(v)` is smooth and bounded in `w`.

use crate::numerics::chebyshev::Chebyshev;
use crate::numerics::gauss::GaussRule;
use crate::numerics::root::{bracketed_root, RootSettings};

/// Panels of the quadrature.
const PANELS: usize = 24;
/// Points of each panel's Gauss–Legendre rule.
const POINTS: usize = 8;
/// Samples of the drive that look for a stall.
const STALL_SCAN: usize = 256;
/// Largest `w` integrated past a stall (the front is then within `e⁻³⁰` of it).
const W_MAX: f64 = 30.0;

/// The extra loss of drive along the strip, Pa, as a function of the distance into it.
pub type HeadProfile = Chebyshev;

/// One segment of uniform paper whose drive loses `δ(u)` besides its linear head.
#[derive(Debug, Clone)]
pub struct HeadedSegment {
    /// `R`, `r`, `φA`, `c`, `g` of the segment (as in [`super::washburn`]).
    pub upstream_resistance: f64,
    pub resistance_per_length: f64,
    pub storage: f64,
    pub drive: f64,
    pub head_gradient: f64,
    pub length: f64,
    /// Loss of drive per length squared from evaporation, Pa/m² ([`super::evaporation`]).
    pub curvature: f64,
    extra: HeadProfile,
    /// Where the drive first reaches zero, if within the segment.
    stall: Option<f64>,
    rule: GaussRule,
    /// Panel ends in the quadrature variable, and the times at them.
    knots: Vec<f64>,
    times: Vec<f64>,
}

/// The closed-form coefficients of a segment: `(R, r, φA, c, g, length)`.
pub type Coefficients = (f64, f64, f64, f64, f64, f64);

impl HeadedSegment {
    /// The segment with coefficients `(R, r, φA, c, g, length)` and the extra loss `extra`.
    pub fn new(coefficients: Coefficients, extra: HeadProfile) -> Self {
        Self::evaporating(coefficients, 0.0, extra)
    }

    /// [`HeadedSegment::new`] with evaporation's loss of drive `curvature · u²` besides.
    pub fn evaporating((r0, r, storage, drive, g, length): Coefficients, curvature: f64, extra: HeadProfile) -> Self {
        let mut seg = HeadedSegment {
            upstream_resistance: r0,
            resistance_per_length: r,
            storage,
            drive,
            head_gradient: g,
            length,
            curvature,
            extra,
            stall: None,
            rule: GaussRule::new(POINTS),
            knots: Vec::new(),
            times: Vec::new(),
        };
        seg.stall = seg.find_stall();
        let end = seg.stall.map_or(length, |_| W_MAX);
        seg.knots = (0..=PANELS).map(|k| end * k as f64 / PANELS as f64).collect();
        seg.times = vec![0.0];
        for k in 0..PANELS {
            let t = seg.times[k] + seg.panel(seg.knots[k], seg.knots[k + 1]);
            seg.times.push(t);
        }
        seg
    }

    /// The drive at distance `u`, Pa.
    pub fn drive_at(&self, u: f64) -> f64 {
        if self.curvature > 0.0 {
            return self.drive - (self.head_gradient + self.curvature * u) * u - self.extra.eval(u);
        }
        self.drive - self.head_gradient * u - self.extra.eval(u)
    }

    /// The extra loss of drive.
    pub fn extra(&self) -> &HeadProfile {
        &self.extra
    }

    /// Where the front stalls, if it does within the segment.
    pub fn stall(&self) -> Option<f64> {
        self.stall
    }

    fn find_stall(&self) -> Option<f64> {
        if self.drive_at(0.0) <= 0.0 {
            return Some(0.0);
        }
        let u = |i: usize| self.length * i as f64 / STALL_SCAN as f64;
        let i = (1..=STALL_SCAN).find(|&i| self.drive_at(u(i)) <= 0.0)?;
        let (mut lo, mut hi) = (u(i - 1), u(i));
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if self.drive_at(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(0.5 * (lo + hi))
    }

    /// Distance for quadrature variable `w`, and `du/dw`.
    fn position(&self, w: f64) -> (f64, f64) {
        match self.stall {
            Some(s) => (s * (-(-w).exp_m1()), s * (-w).exp()),
            None => (w, 1.0),
        }
    }

    /// Quadrature variable of distance `u`.
    fn variable(&self, u: f64) -> f64 {
        match self.stall {
            Some(s) => (-(-u / s).ln_1p()).min(W_MAX),
            None => u,
        }
    }

    /// `φA ∫ (R + r v)/D(v) dv` over the panel `[w0, w1]` of the quadrature variable.
    fn panel(&self, w0: f64, w1: f64) -> f64 {
        self.weighted_panel(w0, w1, |_| 1.0)
    }

    /// `φA ∫ f(v) (R + r v)/D(v) dv` over the panel `[w0, w1]` of the quadrature variable.
    fn weighted_panel(&self, w0: f64, w1: f64, f: impl Fn(f64) -> f64) -> f64 {
        let half = 0.5 * (w1 - w0);
        let sum: f64 = self
            .rule
            .nodes
            .iter()
            .zip(&self.rule.weights)
            .map(|(&x, &wt)| {
                let (v, dv) = self.position(w0 + half * (x + 1.0));
                wt * f(v) * (self.upstream_resistance + self.resistance_per_length * v) * dv / self.drive_at(v)
            })
            .sum();
        self.storage * half * sum
    }

    /// Volume evaporated while the front advances `u` into the segment, m³, with `rate`
    /// evaporating upstream and `per_length` on each wet length of the segment: the time's
    /// quadrature weighted by the evaporation rate (infinite at or past a stall).
    pub fn evaporated_for(&self, u: f64, rate: f64, per_length: f64) -> f64 {
        if u <= 0.0 || (rate == 0.0 && per_length == 0.0) {
            return 0.0;
        }
        if self.stall.is_some_and(|s| u >= s) {
            return f64::INFINITY;
        }
        let w = self.variable(u.min(self.length));
        let f = |v: f64| rate + per_length * v;
        let k = self.knots.partition_point(|&x| x <= w).saturating_sub(1).min(PANELS - 1);
        let whole: f64 = (0..k).map(|i| self.weighted_panel(self.knots[i], self.knots[i + 1], f)).sum();
        whole + self.weighted_panel(self.knots[k], w, f)
    }

    /// Time to advance `u` into the segment (infinite at or past a stall).
    pub fn time_for(&self, u: f64) -> f64 {
        if u <= 0.0 {
            return 0.0;
        }
        if self.stall.is_some_and(|s| u >= s) {
            return f64::INFINITY;
        }
        let w = self.variable(u.min(self.length));
        let k = self.knots.partition_point(|&x| x <= w).saturating_sub(1).min(PANELS - 1);
        self.times[k] + self.panel(self.knots[k], w)
    }

    /// Distance advanced after time `tau` in the segment.
    pub fn distance_after(&self, tau: f64) -> f64 {
        let end = self.stall.unwrap_or(self.length);
        if tau <= 0.0 {
            return 0.0;
        }
        if self.stall.is_none() && self.times[PANELS] <= tau {
            return self.length;
        }
        let k = self.times.partition_point(|&t| t <= tau).saturating_sub(1);
        if k >= PANELS {
            return end;
        }
        let (lo, hi) = (self.position(self.knots[k]).0, self.position(self.knots[k + 1]).0);
        let settings = RootSettings { x_tolerance: 1e-15 * end, f_tolerance: 1e-15 * tau, max_iterations: 200 };
        let t = |u: f64| Ok::<f64, ()>(self.time_for(u));
        match bracketed_root(t, (lo, self.times[k]), (hi, self.times[k + 1]), tau, settings) {
            Ok(out) => out.x.min(end),
            Err(()) => hi,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile(length: f64, f: impl Fn(f64) -> f64) -> HeadProfile {
        Chebyshev::try_from_fn(0.0, length, 16, |u| Ok::<_, ()>(f(u))).unwrap()
    }

    #[test]
    fn a_linear_extra_head_gives_the_closed_form_of_the_incline() {
        // δ(u) = g' u is an incline of the same gradient: t(u) = (φA/c)(R u φ₁ + r u² φ₂),
        // x = g' u / c (the level path with the extra head folded into g).
        let (r0, r, storage, c, length) = (1e12, 4e14, 5e-10, 2500.0, 0.02);
        let gp = 3e4;
        let seg = HeadedSegment::new((r0, r, storage, c, 0.0, length), profile(length, |u| gp * u));
        for u in [1e-4, 0.005, 0.0137, 0.02] {
            let x: f64 = gp * u / c;
            let log = -(-x).ln_1p();
            let exact = storage / c * (r0 * u * log / x + r * u * u * (log - x) / (x * x));
            assert!((seg.time_for(u) / exact - 1.0).abs() < 1e-12, "{u}: {} vs {exact}", seg.time_for(u));
            assert!((seg.distance_after(exact) / u - 1.0).abs() < 1e-12, "{u}");
        }
    }

    #[test]
    fn a_stall_is_found_and_approached_logarithmically() {
        // D = c − g' u stalls at u* = c/g' = 10 mm: t(u) = (φA r/g')(−u* ln(1 − u/u*) − u) with R = 0.
        let (r, storage, c, length, gp) = (4e14, 5e-10, 2500.0, 0.02, 2.5e5);
        let seg = HeadedSegment::new((0.0, r, storage, c, 0.0, length), profile(length, |u| gp * u));
        let stall = c / gp;
        assert!((seg.stall().unwrap() / stall - 1.0).abs() < 1e-12);
        for u in [0.002, 0.009, 0.0099999] {
            let exact = storage * r / gp * (-stall * (-u / stall).ln_1p() - u);
            assert!((seg.time_for(u) / exact - 1.0).abs() < 1e-9, "{u}: {} vs {exact}", seg.time_for(u));
        }
        assert!(seg.time_for(stall).is_infinite());
    }
}
