//! The strip as a geometrically exact Ritz (Galerkin) model of a few degrees of freedom, for
//! the reduced dynamic strip (`beam_model = "arc-modal"`; docs/model.md derives it).
//!
//! The tangent angle is `θ(s, t) = κ_d s + Σₙ qₙ ψₙ(s, l)`, `ψₙ(s) = ∫₀ˢ Pₙ/EI`, with the
//! moment shapes `Pₙ = (1 − s/L)ⁿ`, `n = 0 … N−1`, over the current rigidity: the jump of
//! `EI` at the front is in the basis, and the constant and linear shapes make the static
//! rotation and travel of the tip exact in the small-rotation limit for any stress-free
//! curvature. The stress-free curvature enters as a load (its moment `EI κ_h` against
//! `ψₙ'`), so nothing in the equations is singular when the front starts infinitely fast.
//!
//! The centreline is the exact inextensible one, `r = ∫ (cos θ, sin θ)`, and the equations are
//! those of virtual work with `δr = Σ Jₙ δqₙ`, `Jₙ(s) = ∫₀ˢ n ψₙ` (`n = (−sin θ, cos θ)`):
//!
//! `∫ m (r̈ + c ṙ)·Jₙ − ∫ f·Jₙ − F·Jₙ(L) + ∫ EI (θ' − κ_h) ψₙ' = 0`,
//!
//! with `m` the mass per length, `c` the mass-proportional damping, `f` the weight per length
//! and `F` the dead tip force. The basis moves with the front `s_f(l)` (it is rheonomic), so
//! `θ̇ = Σ q̇ₙ ψₙ + l̇ D H(s − s_f)` with `D = Σ qₙ ΔF Pₙ(s_f)`, `ΔF = 1/EI_w − 1/EI_d`, and
//! `r̈ = Σ Jₙ q̈ₙ + b`, where `b` holds the centripetal term `−∫ t θ̇²` and, beyond the
//! front, `E_H n⊥(r − r_f) + E_δ n(s_f)` with `E_H = 2 l̇ D_v + l̈ D + l̇² D_l`,
//! `E_δ = −s_f' l̇² D` (the front's kink moving through the strip).
//!
//! Integrals are Gauss–Legendre on the wet and dry pieces (split at the front), with the
//! rule's integration matrix for the running integrals `r(s)` and `Jₙ(s)`; every integrand is
//! smooth inside a piece. The model's static shape is the Galerkin approximation of the arcs;
//! the reduced dynamic strip adds only its *dynamic deviation* to the exact arcs
//! (mode acceleration).

use nalgebra::{SMatrix, SVector};

use crate::numerics::gauss::GaussRule;

/// Moment shapes in the basis: the degrees of freedom.
pub const DOF: usize = 6;
/// Gauss points on each of the two pieces.
pub const POINTS_PER_PIECE: usize = 14;

/// A vector of generalized coordinates.
pub type Coordinates = SVector<f64, DOF>;
/// A matrix over the generalized coordinates.
pub type DofMatrix = SMatrix<f64, DOF, DOF>;

/// A uniform stretch of the strip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RitzSection {
    /// Bending rigidity, N·m².
    pub rigidity: f64,
    /// Stress-free curvature, 1/m.
    pub eigencurvature: f64,
    /// Mass per length, kg/m.
    pub mass: f64,
}

/// Where the front is and how it moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontMotion {
    /// Wetted length, m.
    pub wetted: f64,
    /// Its rate, m/s.
    pub rate: f64,
    /// Its acceleration, m/s².
    pub acceleration: f64,
}

impl FrontMotion {
    /// A front at rest at wetted length `wetted`.
    pub fn at_rest(wetted: f64) -> FrontMotion {
        FrontMotion { wetted, rate: 0.0, acceleration: 0.0 }
    }
}

/// The strip of the Ritz model.
#[derive(Debug, Clone)]
pub struct RitzStrip {
    /// Length, m.
    pub length: f64,
    /// Whether the liquid enters at the clamp (else at the tip).
    pub fed_at_clamp: bool,
    /// The wet section.
    pub wet: RitzSection,
    /// The dry section.
    pub dry: RitzSection,
    /// Weight per unit mass `(along, across)`, m/s².
    pub weight: [f64; 2],
    /// Dead tip force `(along, across)`, N.
    pub tip_force: [f64; 2],
    /// Mass-proportional damping `c`, 1/s.
    pub damping: f64,
    rule: GaussRule,
}

/// What one evaluation gives: the mass matrix, the rest of the equations of motion, and the
/// tip's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// `Mₙₖ = ∫ m Jₙ·Jₖ`.
    pub mass: DofMatrix,
    /// Everything but `M q̈`: `M q̈ + rest = 0`.
    pub rest: Coordinates,
    /// The elastic stiffness `Kₙₘ = ∫ Pₙ Pₘ / EI`: the part of `rest` linear in `q` is `K q`.
    pub stiffness: DofMatrix,
    /// The tip: `(x, z)`, m.
    pub tip: [f64; 2],
    /// The tip's velocity `(ẋ, ż)`, m/s.
    pub tip_velocity: [f64; 2],
    /// `J(L)` per coordinate, z component: the tip's travel per unit of each coordinate, m.
    pub tip_sensitivity: Coordinates,
    /// Travel of the centreline point at the front, m.
    pub front_point: f64,
    /// The generalized momentum of the front's share of the velocity, `∫ m Jₙ·l̇ D n⊥(r −
    /// r_f)` beyond the front, per unit mass-matrix velocity: when the front stops, `M q̇`
    /// takes it over (the strip's velocity does not jump).
    pub front_momentum: Coordinates,
    /// `J(s_f)` per coordinate, z component: the front point's travel per unit of each
    /// coordinate, m.
    pub front_sensitivity: Coordinates,
    /// `∫ m Jₙ·n⊥(r − r_f)` beyond the front: the generalized force of a unit rotation
    /// acceleration of the strip beyond the front about the front point (kg·m²).
    pub front_arm: Coordinates,
    /// `∫ m Jₙ·n(s_f)` beyond the front: that of a unit acceleration along the front's normal
    /// (kg·m).
    pub kink_arm: Coordinates,
    /// `(r_tip − r_f)ₓ`: the tip's travel per unit rotation beyond the front, m.
    pub tip_arm: f64,
}

/// Per-node values of one evaluation.
struct Node {
    s: f64,
    weight: f64,
    mass: f64,
    eigencurvature: f64,
    rigidity: f64,
    beyond: bool,
    psi: Coordinates,
    dpsi: Coordinates,
}

/// The nodes of both pieces, and the basis at the front.
struct Layout {
    nodes: Vec<Node>,
    front: f64,
    psi_front: Coordinates,
}

/// Running integrals at the nodes, and their values at the front and at the tip.
struct Running {
    r: Vec<[f64; 2]>,
    jac: Vec<[Coordinates; 2]>,
    centripetal: Vec<[f64; 2]>,
    r_front: [f64; 2],
    jac_front: Coordinates,
    r_tip: [f64; 2],
    jac_tip: [Coordinates; 2],
}

fn rot90([x, z]: [f64; 2]) -> [f64; 2] {
    [-z, x]
}

impl RitzStrip {
    /// The strip of length `length`, fed at the clamp or the tip, with its wet and dry
    /// sections, weight per mass `(along, across)`, tip force and damping.
    pub fn new(
        length: f64,
        fed_at_clamp: bool,
        (wet, dry): (RitzSection, RitzSection),
        weight: [f64; 2],
        tip_force: [f64; 2],
        damping: f64,
    ) -> RitzStrip {
        RitzStrip { length, fed_at_clamp, wet, dry, weight, tip_force, damping, rule: GaussRule::new(POINTS_PER_PIECE) }
    }

    /// Whether any dead load acts.
    pub fn is_loaded(&self) -> bool {
        self.weight != [0.0, 0.0] || self.tip_force != [0.0, 0.0]
    }

    /// Arc length of the front from the clamp for wetted length `l`.
    pub fn front_arc(&self, l: f64) -> f64 {
        let l = l.clamp(0.0, self.length);
        if self.fed_at_clamp {
            l
        } else {
            self.length - l
        }
    }

    /// `s_f'(l)`.
    pub fn front_direction(&self) -> f64 {
        if self.fed_at_clamp {
            1.0
        } else {
            -1.0
        }
    }

    /// `Pₙ(s)` and `Pₙ'(s)`.
    fn moment_shape(&self, n: usize, s: f64) -> (f64, f64) {
        let xi = (1.0 - s / self.length).max(0.0);
        let k = n as i32;
        if k == 0 {
            return (1.0, 0.0);
        }
        (xi.powi(k), -(k as f64) * xi.powi(k - 1) / self.length)
    }

    /// `∫ₐᵇ Pₙ ds`.
    fn moment_integral(&self, n: usize, a: f64, b: f64) -> f64 {
        let k = n as i32 + 1;
        let xi = |s: f64| (1.0 - s / self.length).max(0.0);
        self.length / k as f64 * (xi(a).powi(k) - xi(b).powi(k))
    }

    /// `ψ(s)` and `ψ'(s)` in a piece that starts at `a` with values `start`.
    fn basis_at(&self, s: f64, (a, start): (f64, Coordinates), rigidity: f64) -> (Coordinates, Coordinates) {
        let mut psi = start;
        let mut dpsi = Coordinates::zeros();
        for n in 0..DOF {
            psi[n] += self.moment_integral(n, a, s) / rigidity;
            dpsi[n] = self.moment_shape(n, s).0 / rigidity;
        }
        (psi, dpsi)
    }

    /// The nodes of both pieces with their basis values at wetted length `l`.
    fn layout(&self, l: f64) -> Layout {
        let front = self.front_arc(l);
        let mut nodes = Vec::with_capacity(2 * self.rule.len());
        let mut psi_start = Coordinates::zeros();
        let mut psi_front = Coordinates::zeros();
        for (piece, (a, b)) in [(0.0, front), (front, self.length)].into_iter().enumerate() {
            let wet = (piece == 0) == self.fed_at_clamp;
            let section = if wet { self.wet } else { self.dry };
            let half = 0.5 * (b - a);
            for (x, w) in self.rule.nodes.iter().zip(&self.rule.weights) {
                let s = a + half * (x + 1.0);
                let (psi, dpsi) = self.basis_at(s, (a, psi_start), section.rigidity);
                nodes.push(Node {
                    s,
                    weight: half * w,
                    mass: section.mass,
                    eigencurvature: section.eigencurvature,
                    rigidity: section.rigidity,
                    beyond: piece == 1,
                    psi,
                    dpsi,
                });
            }
            psi_start = self.basis_at(b, (a, psi_start), section.rigidity).0;
            if piece == 0 {
                psi_front = psi_start;
            }
        }
        Layout { nodes, front, psi_front }
    }

    /// `ΔF Pₙ(s_f)` and `s_f' ΔF Pₙ'(s_f)`.
    pub fn front_jumps(&self, sf: f64) -> (Coordinates, Coordinates) {
        let flexibility = 1.0 / self.wet.rigidity - 1.0 / self.dry.rigidity;
        let mut jump = Coordinates::zeros();
        let mut slope = Coordinates::zeros();
        for n in 0..DOF {
            let (p, dp) = self.moment_shape(n, sf);
            jump[n] = flexibility * p;
            slope[n] = self.front_direction() * flexibility * dp;
        }
        (jump, slope)
    }

    /// The static coordinates of the unloaded strip at wetted length `l`: the Galerkin
    /// solution of `K q = F`, `Kₙₘ = ∫ Pₙ Pₘ / EI`, `Fₙ = ∫ (κ_h − κ_d) Pₙ`.
    pub fn unloaded_static(&self, l: f64) -> Coordinates {
        let layout = self.layout(l);
        let mut stiffness = DofMatrix::zeros();
        let mut load = Coordinates::zeros();
        for node in &layout.nodes {
            let w = node.weight * node.rigidity;
            stiffness += node.dpsi * node.dpsi.transpose() * w;
            load += node.dpsi * (w * (node.eigencurvature - self.dry.eigencurvature));
        }
        stiffness.lu().solve(&load).unwrap_or_else(Coordinates::zeros)
    }

    /// `dqₛ/dl` of [`RitzStrip::unloaded_static`] at `l`, from its `qₛ` and stiffness `K`:
    /// `K qₛ = F` gives `K qₛ' = F' − K' qₛ`, where the wet stretch grows at the front, so
    /// `F' = (κ_w − κ_d) P(s_f)` and `K' = ΔF P(s_f) P(s_f)ᵀ`.
    pub fn unloaded_static_slope(&self, l: f64, statics: &Coordinates, stiffness: &DofMatrix) -> Coordinates {
        stiffness.lu().solve(&self.unloaded_static_slope_load(l, statics)).unwrap_or_else(Coordinates::zeros)
    }

    /// The right-hand side `F' − K' qₛ` of [`RitzStrip::unloaded_static_slope`].
    pub fn unloaded_static_slope_load(&self, l: f64, statics: &Coordinates) -> Coordinates {
        let sf = self.front_arc(l);
        let p = Coordinates::from_fn(|n, _| self.moment_shape(n, sf).0);
        let (jump, _) = self.front_jumps(sf);
        p * (self.wet.eigencurvature - self.dry.eigencurvature) - jump * p.dot(statics)
    }

    /// `Σ qₙ ψₙ'` is the centreline's rotation beyond `κ_d s`; the rotation rate beyond the
    /// front adds `l̇ D`.
    fn running(&self, layout: &Layout, q: &Coordinates, v: &Coordinates, rate_beyond: f64) -> Running {
        let g = self.rule.len();
        let count = layout.nodes.len();
        let kd = self.dry.eigencurvature;
        let mut out = Running {
            r: vec![[0.0; 2]; count],
            jac: vec![[Coordinates::zeros(); 2]; count],
            centripetal: vec![[0.0; 2]; count],
            r_front: [0.0; 2],
            jac_front: Coordinates::zeros(),
            r_tip: [0.0; 2],
            jac_tip: [Coordinates::zeros(); 2],
        };
        let (mut r0, mut j0, mut c0) = ([0.0; 2], [Coordinates::zeros(); 2], [0.0; 2]);
        for piece in 0..2 {
            let block = &layout.nodes[piece * g..(piece + 1) * g];
            let half = block[0].weight / self.rule.weights[0];
            let mut f_t = [[0.0; 2]; POINTS_PER_PIECE];
            let mut f_j = [[Coordinates::zeros(); 2]; POINTS_PER_PIECE];
            let mut f_c = [[0.0; 2]; POINTS_PER_PIECE];
            for (j, node) in block.iter().enumerate() {
                let (sin, cos) = (kd * node.s + q.dot(&node.psi)).sin_cos();
                let rate = v.dot(&node.psi) + if node.beyond { rate_beyond } else { 0.0 };
                f_t[j] = [cos, sin];
                f_j[j] = [node.psi * -sin, node.psi * cos];
                f_c[j] = [cos * rate * rate, sin * rate * rate];
            }
            for i in 0..g {
                let row = &self.rule.integration[i];
                let k = piece * g + i;
                out.r[k] = r0;
                out.jac[k] = j0;
                out.centripetal[k] = c0;
                for (j, &w) in row.iter().enumerate() {
                    let hw = half * w;
                    for c in 0..2 {
                        out.r[k][c] += hw * f_t[j][c];
                        out.jac[k][c] += f_j[j][c] * hw;
                        out.centripetal[k][c] += hw * f_c[j][c];
                    }
                }
            }
            for (j, &w) in self.rule.weights.iter().enumerate() {
                let hw = half * w;
                for c in 0..2 {
                    r0[c] += hw * f_t[j][c];
                    j0[c] += f_j[j][c] * hw;
                    c0[c] += hw * f_c[j][c];
                }
            }
            if piece == 0 {
                out.r_front = r0;
                out.jac_front = j0[1];
            }
        }
        out.r_tip = r0;
        out.jac_tip = j0;
        out
    }

    /// The equations of motion at the front `front`, coordinates `q` and rates `v`.
    pub fn evaluate(&self, front: FrontMotion, q: &Coordinates, v: &Coordinates) -> Evaluation {
        let layout = self.layout(front.wetted);
        let (jump, slope) = self.front_jumps(layout.front);
        let d = jump.dot(q);
        let rate = front.rate;
        let e_h = 2.0 * rate * jump.dot(v) + front.acceleration * d + rate * rate * slope.dot(q);
        let e_delta = -self.front_direction() * rate * rate * d;
        let theta_f = self.dry.eigencurvature * layout.front + q.dot(&layout.psi_front);
        let n_f = [-theta_f.sin(), theta_f.cos()];
        let run = self.running(&layout, q, v, rate * d);
        let mut mass = DofMatrix::zeros();
        let mut stiffness = DofMatrix::zeros();
        let mut rest = Coordinates::zeros();
        let mut front_momentum = Coordinates::zeros();
        let (mut front_arm, mut kink_arm) = (Coordinates::zeros(), Coordinates::zeros());
        let kd = self.dry.eigencurvature;
        for (i, node) in layout.nodes.iter().enumerate() {
            let jn = &run.jac[i];
            let wm = node.weight * node.mass;
            let mut rdot = [v.dot(&jn[0]), v.dot(&jn[1])];
            let mut b = [-run.centripetal[i][0], -run.centripetal[i][1]];
            if node.beyond {
                let rel = rot90([run.r[i][0] - run.r_front[0], run.r[i][1] - run.r_front[1]]);
                for c in 0..2 {
                    rdot[c] += rate * d * rel[c];
                    b[c] += e_h * rel[c] + e_delta * n_f[c];
                }
                let arm = (jn[0] * rel[0] + jn[1] * rel[1]) * wm;
                front_momentum += arm * (rate * d);
                front_arm += arm;
                kink_arm += (jn[0] * n_f[0] + jn[1] * n_f[1]) * wm;
            }
            let load = [b[0] + self.damping * rdot[0] - self.weight[0], b[1] + self.damping * rdot[1] - self.weight[1]];
            mass += (jn[0] * jn[0].transpose() + jn[1] * jn[1].transpose()) * wm;
            rest += (jn[0] * load[0] + jn[1] * load[1]) * wm;
            // The elastic moment EI (θ' − κ_h) against ψₙ'.
            let excess = kd + q.dot(&node.dpsi) - node.eigencurvature;
            rest += node.dpsi * (node.weight * node.rigidity * excess);
            stiffness += node.dpsi * node.dpsi.transpose() * (node.weight * node.rigidity);
        }
        rest -= run.jac_tip[0] * self.tip_force[0] + run.jac_tip[1] * self.tip_force[1];
        let rel = rot90([run.r_tip[0] - run.r_front[0], run.r_tip[1] - run.r_front[1]]);
        let tip_velocity = [v.dot(&run.jac_tip[0]) + rate * d * rel[0], v.dot(&run.jac_tip[1]) + rate * d * rel[1]];
        Evaluation {
            mass,
            rest,
            stiffness,
            tip: run.r_tip,
            tip_velocity,
            tip_sensitivity: run.jac_tip[1],
            front_point: run.r_front[1],
            front_momentum,
            front_sensitivity: run.jac_front,
            front_arm,
            kink_arm,
            tip_arm: rel[1],
        }
    }

    /// The centripetal part of the equations at `(q, v)` and its derivative in `v` (for the
    /// linearised strip): `−∫ m J·C` with `C(s) = ∫₀ˢ t θ̇²`, and `∂C/∂vₖ = ∫₀ˢ 2 t θ̇ ψₖ`.
    pub fn centripetal(&self, front: FrontMotion, q: &Coordinates, v: &Coordinates) -> (Coordinates, DofMatrix) {
        let layout = self.layout(front.wetted);
        let rate_beyond = front.rate * self.front_jumps(layout.front).0.dot(q);
        let run = self.running(&layout, q, v, rate_beyond);
        let (kd, g) = (self.dry.eigencurvature, self.rule.len());
        let integrand: Vec<[Coordinates; 2]> = layout
            .nodes
            .iter()
            .map(|node| {
                let (sin, cos) = (kd * node.s + q.dot(&node.psi)).sin_cos();
                let rate = v.dot(&node.psi) + if node.beyond { rate_beyond } else { 0.0 };
                [node.psi * (2.0 * cos * rate), node.psi * (2.0 * sin * rate)]
            })
            .collect();
        let (mut force, mut tangent) = (Coordinates::zeros(), DofMatrix::zeros());
        let mut start = [Coordinates::zeros(); 2];
        for piece in 0..2 {
            let half = layout.nodes[piece * g].weight / self.rule.weights[0];
            for i in 0..g {
                let k = piece * g + i;
                let mut dc = start;
                for (j, &w) in self.rule.integration[i].iter().enumerate() {
                    for (c, part) in dc.iter_mut().enumerate() {
                        *part += integrand[piece * g + j][c] * (half * w);
                    }
                }
                let (jn, wm) = (&run.jac[k], layout.nodes[k].weight * layout.nodes[k].mass);
                force -= (jn[0] * run.centripetal[k][0] + jn[1] * run.centripetal[k][1]) * wm;
                tangent -= (jn[0] * dc[0].transpose() + jn[1] * dc[1].transpose()) * wm;
            }
            for (j, &w) in self.rule.weights.iter().enumerate() {
                for (c, part) in start.iter_mut().enumerate() {
                    *part += integrand[piece * g + j][c] * (half * w);
                }
            }
        }
        (force, tangent)
    }

    /// `ψₙ(L)` at wetted length `l`: the tip's rotation per unit of each coordinate (the tip's
    /// rotation is exactly `κ_d L + Σ qₙ ψₙ(L)`).
    pub fn tip_basis(&self, l: f64) -> Coordinates {
        let front = self.front_arc(l);
        let (first, second) = if self.fed_at_clamp { (self.wet, self.dry) } else { (self.dry, self.wet) };
        let at_front = self.basis_at(front, (0.0, Coordinates::zeros()), first.rigidity).0;
        self.basis_at(self.length, (front, at_front), second.rigidity).0
    }

    /// The curvature `Σ qₙ ψₙ'(s)` that coordinates `q` add at arc length `s` beyond `κ_d`,
    /// for wetted length `l`, 1/m.
    pub fn curvature_of(&self, l: f64, q: &Coordinates, s: f64) -> f64 {
        let wet = (s <= self.front_arc(l)) == self.fed_at_clamp;
        let rigidity = if wet { self.wet.rigidity } else { self.dry.rigidity };
        (0..DOF).map(|n| q[n] * self.moment_shape(n, s).0 / rigidity).sum()
    }

    /// The centreline at `count + 1` evenly spaced arc lengths for coordinates `q` at wetted
    /// length `l`: `(s, x, z, θ)` each, clamp first (exporters draw it).
    pub fn centreline(&self, l: f64, q: &Coordinates, count: usize) -> Vec<[f64; 4]> {
        let front = self.front_arc(l);
        let count = count.max(1);
        let theta = |s: f64| {
            let (wet_first, a) = (self.fed_at_clamp, front);
            let first_piece = s <= a;
            let wet = first_piece == wet_first;
            let mut start = Coordinates::zeros();
            let mut from = 0.0;
            if !first_piece {
                let section = if wet_first { self.wet } else { self.dry };
                start = self.basis_at(a, (0.0, start), section.rigidity).0;
                from = a;
            }
            let section = if wet { self.wet } else { self.dry };
            self.dry.eigencurvature * s + q.dot(&self.basis_at(s, (from, start), section.rigidity).0)
        };
        // Simpson on each interval between stations, each split in two.
        let h = self.length / count as f64;
        let mut out = vec![[0.0, 0.0, 0.0, 0.0]];
        let (mut x, mut z) = (0.0, 0.0);
        for k in 0..count {
            let (a, b) = (k as f64 * h, (k + 1) as f64 * h);
            let (ta, tm, tb) = (theta(a), theta(0.5 * (a + b)), theta(b));
            x += h / 6.0 * (ta.cos() + 4.0 * tm.cos() + tb.cos());
            z += h / 6.0 * (ta.sin() + 4.0 * tm.sin() + tb.sin());
            out.push([b, x, z, tb]);
        }
        out
    }
}

#[cfg(test)]
mod tests;
