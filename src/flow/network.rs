//! Lucas–Washburn on a tree of paper segments fed by one inlet (docs/model.md, "Networks").
//!
//! Each edge is a segment whose upstream end is the inlet or the downstream end of its parent.
//! An edge starts to wet when its parent is full. Every wet edge is a Darcy resistance with its
//! own evaporation sink and head; a partly wet edge ends at its front (liquid at `−P_c`), a full
//! edge without wet children is a dead end (it carries only what evaporates). The junction
//! pressures follow from the flux balance: each edge's inflow is affine in its upstream
//! pressure, summed from the leaves up, and the pressures are then set from the inlet down.
//! Each front moves with its own flux, `dx/dt = Q/(φA)`: an ODE system, stepped by
//! [`crate::numerics::ode`] with every arrival and every requested wetted length located as an
//! event. An edge fed by the inlet starts with an infinite flux, so its state is `x²`
//! (`d(x²)/dt = 2 (P_in − p_front)/(r φ A)` stays finite); the others start from their
//! parent's finite flux and their state is `x`.

use super::path::PathSegment;
use crate::numerics::ode::{Integrator, Stop};

/// One edge of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Edge {
    /// The parent edge (`None`: fed by the inlet). Parents come before their children.
    pub parent: Option<usize>,
    /// The paper of the edge.
    pub segment: PathSegment,
}

/// What a network run found: for each edge, the time each of its requested wetted lengths is
/// reached (`None`: not by the end); the wet lengths at the end; the liquid's balance.
#[derive(Debug, Clone, PartialEq)]
pub struct NetworkRun {
    /// Per edge, per requested length, the time it is reached, s.
    pub times: Vec<Vec<Option<f64>>>,
    /// Per edge, the wet length at the end, m.
    pub wet: Vec<f64>,
    /// When the sample ran out, s.
    pub exhausted: Option<f64>,
    /// Pore volume wet at the end, m³.
    pub uptake: f64,
    /// Evaporated by the end, m³.
    pub evaporated: f64,
    /// Accepted and rejected steps.
    pub steps: (u64, u64),
}

/// The tree and its inlet head.
#[derive(Debug, Clone, PartialEq)]
pub struct Network {
    /// Edges, parents first.
    pub edges: Vec<Edge>,
    /// Head at the inlet, Pa.
    pub inlet_pressure: f64,
}

/// The state's index of the evaporated volume (after one entry per edge).
fn evaporated_index(n: usize) -> usize {
    n
}

impl Network {
    fn storage(&self, e: usize) -> f64 {
        let s = &self.edges[e].segment;
        s.medium.porosity * s.area()
    }

    /// The wet length of edge `e` from its state.
    fn wet_length(&self, e: usize, y: &[f64]) -> f64 {
        let x = if self.edges[e].parent.is_none() { y[e].max(0.0).sqrt() } else { y[e].max(0.0) };
        x.min(self.edges[e].segment.length)
    }

    fn full(&self, e: usize, y: &[f64]) -> bool {
        self.wet_length(e, y) >= self.edges[e].segment.length
    }

    fn active(&self, e: usize, y: &[f64]) -> bool {
        self.edges[e].parent.is_none_or(|p| self.full(p, y))
    }

    /// The state's rate: each active front's, the evaporation's; frozen when `frozen`. A front
    /// whose flux would be negative (it would recede) is held: it carries no flux, and the
    /// balance is solved again without it until every moving front draws liquid.
    fn rate(&self, y: &[f64], d: &mut [f64], frozen: bool) {
        d.iter_mut().for_each(|v| *v = 0.0);
        if frozen {
            return;
        }
        let n = self.edges.len();
        let wet: Vec<f64> = (0..n).map(|e| self.wet_length(e, y)).collect();
        let full: Vec<bool> = (0..n).map(|e| wet[e] >= self.edges[e].segment.length).collect();
        let active: Vec<bool> = (0..n).map(|e| self.edges[e].parent.is_none_or(|p| full[p])).collect();
        let mut blocked = vec![false; n];
        for _ in 0..=n {
            let upstream = self.pressures(&wet, &full, &active, &blocked);
            let mut again = false;
            for e in 0..n {
                if !active[e] || full[e] || blocked[e] {
                    continue;
                }
                d[e] = self.front_rate(e, wet[e], upstream[e]);
                if d[e] < 0.0 {
                    (blocked[e], again, d[e]) = (true, true, 0.0);
                }
            }
            if !again {
                break;
            }
        }
        d[evaporated_index(n)] =
            (0..n).filter(|&e| active[e]).map(|e| self.edges[e].segment.evaporation_per_length() * wet[e]).sum();
    }

    /// Each active edge's upstream pressure: the inflows `α p + β` summed from the leaves up,
    /// then the pressures from the inlet down.
    fn pressures(&self, wet: &[f64], full: &[bool], active: &[bool], blocked: &[bool]) -> Vec<f64> {
        let n = self.edges.len();
        let (mut sum_a, mut sum_b) = (vec![0.0; n], vec![0.0; n]);
        for e in (0..n).rev().filter(|&e| active[e]) {
            let (a, b) = if blocked[e] {
                (0.0, self.edges[e].segment.evaporation_per_length() * wet[e])
            } else {
                self.affine(e, wet[e], full[e], (sum_a[e], sum_b[e]))
            };
            if let Some(p) = self.edges[e].parent {
                sum_a[p] += a;
                sum_b[p] += b;
            }
        }
        let mut upstream = vec![self.inlet_pressure; n];
        for e in (0..n).filter(|&e| active[e]) {
            if let Some(q) = self.edges[e].parent {
                upstream[e] = self.downstream_pressure(q, wet, &sum_a, &sum_b, upstream[q]);
            }
        }
        upstream
    }

    /// The flux into each front, m³/s, with the edges wet over `wet` (zero for edges that are
    /// full, not yet reached or held).
    pub fn front_fluxes(&self, wet: &[f64]) -> Vec<f64> {
        let n = self.edges.len();
        let mut y: Vec<f64> = (0..n).map(|e| self.state_of(e, wet[e])).collect();
        y.push(0.0);
        let mut d = vec![0.0; n + 1];
        self.rate(&y, &mut d, false);
        (0..n)
            .map(|e| {
                let rate = d[e] * self.storage(e);
                if self.edges[e].parent.is_none() {
                    rate / (2.0 * wet[e].max(f64::MIN_POSITIVE))
                } else {
                    rate
                }
            })
            .collect()
    }

    /// Coefficients of the segment: resistance per length, sink per length, head per length.
    fn coefficients(&self, e: usize) -> (f64, f64, f64) {
        let s = &self.edges[e].segment;
        (s.resistance_per_length(), s.evaporation_per_length(), s.head_gradient())
    }

    /// Edge `e`'s inflow `α p + β` in its upstream pressure, wet over `x`, with its children's
    /// inflow `(a, b)` at its far end when it is full.
    fn affine(&self, e: usize, x: f64, full: bool, (a, b): (f64, f64)) -> (f64, f64) {
        let (r, q, g) = self.coefficients(e);
        let drop = r * q * x * x / 2.0 + g * x;
        if !full {
            // Q_down = (p − c)/(r x), c = −P_c + drop (a front just started: a tiny length).
            let x = x.max(1e-9 * self.edges[e].segment.length);
            let c = -self.edges[e].segment.medium.capillary_pressure + r * q * x * x / 2.0 + g * x;
            return (1.0 / (r * x), -c / (r * x) + q * x);
        }
        // Q_down = a p_m + b with p_m = p − r L Q_down − drop.
        let denominator = 1.0 + a * r * x;
        (a / denominator, (b - a * drop) / denominator + q * x)
    }

    /// The pressure at the far end of the full edge `e` whose upstream pressure is `p`.
    fn downstream_pressure(&self, e: usize, wet: &[f64], sum_a: &[f64], sum_b: &[f64], p: f64) -> f64 {
        let (r, q, g) = self.coefficients(e);
        let x = wet[e];
        let drop = r * q * x * x / 2.0 + g * x;
        let q_down = (sum_a[e] * (p - drop) + sum_b[e]) / (1.0 + sum_a[e] * r * x);
        p - r * x * q_down - drop
    }

    /// The rate of edge `e`'s state with its front at `x` and upstream pressure `p`.
    fn front_rate(&self, e: usize, x: f64, p: f64) -> f64 {
        let (r, q, g) = self.coefficients(e);
        let pc = self.edges[e].segment.medium.capillary_pressure;
        // (p − c) = r x Q_down + ... : the drive left for the front's own flux, times x.
        let drive = p + pc - r * q * x * x / 2.0 - g * x;
        let storage = self.storage(e);
        if self.edges[e].parent.is_none() {
            2.0 * drive / (r * storage)
        } else {
            let x = x.max(1e-9 * self.edges[e].segment.length);
            drive / (r * x) / storage
        }
    }

    fn intake(&self, y: &[f64]) -> f64 {
        let n = self.edges.len();
        (0..n).map(|e| self.storage(e) * self.wet_length(e, y)).sum::<f64>() + y[evaporated_index(n)]
    }

    /// The state at which edge `e` is wet over `l`.
    fn state_of(&self, e: usize, l: f64) -> f64 {
        if self.edges[e].parent.is_none() {
            l * l
        } else {
            l
        }
    }

    /// Run to `t_end`, locating the times edge `e` is wet over each of `targets[e]` (and its
    /// arrival at its end), with a sample of `sample` m³ (infinite: unlimited). `rtol` is the
    /// relative tolerance of the steps and of the event times.
    pub fn run(&self, targets: &[Vec<f64>], t_end: f64, sample: f64, rtol: f64) -> NetworkRun {
        let n = self.edges.len();
        let mut atol: Vec<f64> = (0..n).map(|e| rtol * self.state_of(e, self.edges[e].segment.length)).collect();
        let pores: f64 = (0..n).map(|e| self.storage(e) * self.edges[e].segment.length).sum();
        atol.push(rtol * pores);
        let mut it = Integrator { atol, h: 1e-9, steps: (0, 0) };
        let (mut t, mut y): (f64, Vec<f64>) = (0.0, vec![0.0; n + 1]);
        let mut times: Vec<Vec<Option<f64>>> = targets.iter().map(|v| vec![None; v.len()]).collect();
        let mut exhausted = None;
        // The next events: every requested length, the arrivals, the sample.
        loop {
            let frozen = exhausted.is_some();
            let pending = self.pending(targets, &times, &y);
            let event = |s: &[f64]| {
                let mut worst = if frozen { -1.0 } else { self.intake(s) / sample - 1.0 };
                for &(e, l) in &pending {
                    worst = worst.max(s[e] / self.state_of(e, l) - 1.0);
                }
                worst
            };
            let mut f = |_: f64, s: &[f64], d: &mut [f64]| self.rate(s, d, frozen);
            let tolerance = rtol * t.max(1e-6);
            match it.advance(&mut f, &event, (&mut t, &mut y), t_end, tolerance) {
                Stop::Time => break,
                Stop::Event => {
                    self.record(targets, &mut times, &mut y, t, &pending);
                    if !frozen && self.intake(&y) >= sample * (1.0 - 1e-12) {
                        exhausted = Some(t);
                    }
                    it.h = it.h.max(1e-9 * t.max(1e-3));
                }
            }
        }
        let wet = (0..n).map(|e| self.wet_length(e, &y)).collect();
        let uptake = (0..n).map(|e| self.storage(e) * self.wet_length(e, &y)).sum();
        NetworkRun { times, wet, exhausted, uptake, evaporated: y[n], steps: it.steps }
    }

    /// The `(edge, length)` events still ahead: the requested lengths and the arrival of every
    /// active edge not yet full.
    fn pending(&self, targets: &[Vec<f64>], times: &[Vec<Option<f64>>], y: &[f64]) -> Vec<(usize, f64)> {
        let mut out = Vec::new();
        for e in 0..self.edges.len() {
            if !self.active(e, y) || self.full(e, y) {
                continue;
            }
            out.push((e, self.edges[e].segment.length));
            for (k, &l) in targets[e].iter().enumerate() {
                if times[e][k].is_none() && l < self.edges[e].segment.length {
                    out.push((e, l));
                }
            }
        }
        out
    }

    /// Record the events reached at `t` (snapping a front that arrived onto its end).
    fn record(
        &self,
        targets: &[Vec<f64>],
        times: &mut [Vec<Option<f64>>],
        y: &mut [f64],
        t: f64,
        pending: &[(usize, f64)],
    ) {
        for &(e, l) in pending {
            let reached = y[e] >= self.state_of(e, l) * (1.0 - 1e-12);
            if !reached {
                continue;
            }
            if l >= self.edges[e].segment.length {
                y[e] = self.state_of(e, l);
            }
            for (k, &target) in targets[e].iter().enumerate() {
                if times[e][k].is_none() && target <= l {
                    times[e][k] = Some(t);
                }
            }
        }
    }
}
