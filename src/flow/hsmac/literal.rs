//! The seed's literal HSMAC iteration (`predictor = false`): sweeps over the wet faces,
//! warm-started from the last step, each face's flux and pressure corrected in turn.

use super::{FlowFailure, HsmacSolver, Solved};

/// Per-face state of the seed's literal iteration (`predictor = false`).
#[derive(Debug, Clone)]
pub(super) struct Literal {
    pub(super) flux: Vec<f64>,
    pub(super) pressure: Vec<f64>,
    pub(super) trial_flux: Vec<f64>,
    pub(super) trial_pressure: Vec<f64>,
    pub(super) denom: Vec<f64>,
    pub(super) rhs: Vec<f64>,
    pub(super) head: Vec<f64>,
}

impl Literal {
    /// The state of `n` cells at rest.
    pub(super) fn new(n: usize) -> Literal {
        Literal {
            flux: vec![0.0; n + 1],
            pressure: vec![0.0; n],
            trial_flux: vec![0.0; n + 1],
            trial_pressure: vec![0.0; n],
            denom: vec![0.0; n + 1],
            rhs: vec![0.0; n + 1],
            head: vec![0.0; n + 1],
        }
    }
}

/// The seed's literal HSMAC iteration (`predictor = false`).
impl HsmacSolver {
    /// Face coefficients for a front at (f, a): `denom = L/Δt + r`, `rhs = L Q⁰/Δt + ρ g_x d`.
    pub(super) fn coefficients(&self, lit: &mut Literal, f: usize, a: f64, dt: f64) {
        let (mu, rho) = (self.cond.viscosity, self.cond.density);
        let joining = self.joining(&self.grid.cells[f]);
        let extra = self.extra_head(f, a);
        let old_front = self.front_cell();
        let cells = &self.grid.cells;
        for i in 0..=f {
            let left = (i > 0).then(|| (&cells[i - 1], cells[i - 1].length / 2.0));
            let right = if i < f { (&cells[i], cells[i].length / 2.0) } else { (&cells[f], a * cells[f].length) };
            let (mut r, mut l, mut head) = (0.0, 0.0, 0.0);
            for (c, len) in left.into_iter().chain(std::iter::once(right)) {
                r += c.resistance(len, mu);
                l += c.inertance(len, rho);
                head += rho * c.gravity_along * len;
            }
            if i == f {
                head += extra;
            }
            let q_old = lit.flux[i.min(old_front)];
            lit.denom[i] = l / dt + r + if i == f { joining } else { 0.0 };
            lit.rhs[i] = l * q_old / dt + head;
            lit.head[i] = head;
        }
    }

    /// Warm start from the previous pressures; new cells interpolate to the front.
    pub(super) fn warm_start(&self, lit: &mut Literal, f: usize) {
        let old_f = self.front_cell();
        let (p_in, p_front) = (self.cond.inlet_pressure, -self.grid.cells[f].capillary_pressure);
        let last = if old_f > 0 { lit.pressure[old_f - 1] } else { p_in };
        for i in 0..f {
            lit.trial_pressure[i] = if i < old_f {
                lit.pressure[i]
            } else {
                last + (p_front - last) * (i - old_f + 1) as f64 / (f - old_f + 1) as f64
            };
        }
        for i in 0..=f {
            let left = if i == 0 { p_in } else { lit.trial_pressure[i - 1] };
            let right = if i == f { p_front } else { lit.trial_pressure[i] };
            lit.trial_flux[i] = (lit.rhs[i] + left - right) / lit.denom[i];
        }
    }

    /// HSMAC sweeps over the full cells (seed eqs. 17–20) until the divergence tolerance.
    pub(super) fn solve_sweeps(&mut self, lit: &mut Literal, f: usize, a: f64, dt: f64) -> Result<Solved, FlowFailure> {
        self.coefficients(lit, f, a, dt);
        self.warm_start(lit, f);
        let (omega, tol, max_sweeps, time) =
            (self.settings.omega, self.settings.divergence_tolerance, self.settings.max_sweeps, self.time);
        let p_in = self.cond.inlet_pressure;
        let (q, p, denom) = (&mut lit.trial_flux, &mut lit.trial_pressure, &lit.denom);
        let residual = |q: &[f64]| {
            let scale = q[..=f].iter().fold(0.0f64, |m, x| m.max(x.abs()));
            ((0..f).fold(0.0f64, |m, i| m.max((q[i + 1] - q[i]).abs())), scale)
        };
        let (mut worst, mut scale) = residual(q);
        let mut sweeps = 0usize;
        while worst > tol * scale {
            if sweeps >= max_sweeps || !worst.is_finite() {
                let residual = worst / scale.max(f64::MIN_POSITIVE);
                return Err(FlowFailure::PressureNotConverged { residual, sweeps, time });
            }
            for i in 0..f {
                let dp = -omega * (q[i + 1] - q[i]) / (1.0 / denom[i + 1] + 1.0 / denom[i]);
                p[i] += dp;
                q[i + 1] += dp / denom[i + 1];
                q[i] -= dp / denom[i];
            }
            sweeps += 1;
            (worst, scale) = residual(q);
        }
        let cells = &self.grid.cells;
        let div = (0..f).fold(0.0f64, |m, i| m.max((q[i + 1] - q[i]).abs() / (cells[i].area * cells[i].length)));
        if !q[f].is_finite() || !q[0].is_finite() {
            return Err(FlowFailure::NonFinite { time });
        }
        if q[f] < 0.0 {
            // The front cannot recede: pin it, with the liquid at rest (hydrostatic pressure).
            q[..=f].iter_mut().for_each(|x| *x = 0.0);
            let mut prev = p_in;
            for i in 0..f {
                p[i] = prev + lit.head[i];
                prev = p[i];
            }
        }
        let solved = Solved { inflow: q[0], front_flux: q[f] };
        self.counters.sweeps += sweeps as u64;
        self.counters.corrections += 1;
        self.counters.max_divergence = self.counters.max_divergence.max(div);
        Ok(solved)
    }
}
