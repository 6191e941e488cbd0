//! The finite-difference bilayer beam (seed eqs. 1, 7, 8, 21–25, Appendix A, made consistent
//! as in the physics brief, section 3):
//!
//! `∂²/∂x² [EI (w'' − κ_h)] + ∂/∂x [(m_f u² − N) w'] + m ẅ + c ẇ = q`,
//!
//! on `n` nodes from the clamp to the tip, with `w = w' = 0` at the clamp and zero moment and
//! zero transverse force `M' + P w'` at the free end. The axial term is written in
//! conservation form, `(P w')'`: for a uniform `P = m_f u² − N` it is the `P w''` of the brief,
//! and where `P` changes along the strip (the liquid's momentum flux `m_f u²` ends at the
//! wetting front) it also carries the transverse component `ΔP w'` of the force that the
//! stopping liquid exerts there. With that form a fluid-conveying wet segment adds bending
//! toward the tape side (seed Fig. 11), as a compressive load does.
//!
//! **Moment form.** The unknowns are the deflection `w` and the bending moment
//! `M = EI (w'' − κ_h)` (less any known external moment `M_ext`) at every node (plus one ghost node past the tip), solved
//! together: `M'' + P w'' + m ẅ + c ẇ = q` and `M − EI w'' = M_ext − EI κ_h`, each a central
//! second difference, so every row is second order and the conditioning grows like `n²`, not
//! the `n⁴` of the plain fourth-order stencil (which has no correct digit left at 10⁵ nodes).
//! Boundary rows use ghost nodes: the clamp's `w' = 0` as `w₋₁ = w₁`; the tip's `M = 0` and
//! transverse force `M' + P w' = −F_tip` by central differences through the ghost node.
//! The interleaved unknowns `[w₀, M₀, w₁, M₁, …]` give a band of five diagonals each side
//! ([`crate::numerics::banded`] factorises it in O(n)); each node's two rows couple only its
//! neighbours, so [`solve`] eliminates 2 × 2 node blocks instead ([`super::blocks`]).
//!
//! **Sharp fronts.** Properties come from a piecewise-constant [`StripProfile`]; every node
//! takes the average over its dual cell of `κ_h`, of the compliance `1/EI` and of the masses,
//! so a front between nodes costs no accuracy. The axial force on each interval is the fluid
//! compression less the tension of the dead loads beyond it (an applied axial load, the weight
//! along an inclined strip).
//!
//! This linear, small-rotation beam is the spatial operator of the dynamic mode
//! ([`super::dynamics`]); quasi-static shapes with large rotations come from
//! [`super::statics`].
//!
//! **Kinematics.** The solved curvature `κ = κ_h + M/EI` is integrated into the
//! exact inextensible centreline piece by piece, with the pieces split at the profile's
//! discontinuities ([`StripShape`]).

use super::kinematics::{pose_at, poses, ArcPiece, Pose};
use super::profile::StripProfile;
use crate::numerics::banded::{BandLu, BandMatrix, FactorInfo, Singular};

/// Nodal properties of the discretised beam.
#[derive(Debug, Clone, PartialEq)]
pub struct NodalBeam {
    /// Node spacing, m.
    pub spacing: f64,
    /// Dual-cell mean stress-free curvature, 1/m.
    pub eigencurvature: Vec<f64>,
    /// Dual-cell harmonic mean rigidity, N·m².
    pub rigidity: Vec<f64>,
    /// Dual-cell mean mass per length, kg/m.
    pub mass: Vec<f64>,
    /// Dual-cell mean transverse load, N/m.
    pub load: Vec<f64>,
    /// Dual-cell mean compression, N.
    pub compression: Vec<f64>,
    /// Mean compression over each interval `[xᵢ, xᵢ₊₁]`, the last one past the tip, N.
    pub interval_compression: Vec<f64>,
    /// The dead loads' share of the interval force, as a tension, N.
    pub interval_tension: Vec<f64>,
}

impl NodalBeam {
    /// Discretise `profile` on `nodes` nodes (at least 3).
    pub fn new(profile: &StripProfile, nodes: usize) -> NodalBeam {
        let n = nodes.max(3);
        let length = profile.length();
        let h = length / (n - 1) as f64;
        let mut out = NodalBeam {
            spacing: h,
            eigencurvature: Vec::with_capacity(n),
            rigidity: Vec::with_capacity(n),
            mass: Vec::with_capacity(n),
            load: Vec::with_capacity(n),
            compression: Vec::with_capacity(n),
            interval_compression: Vec::with_capacity(n),
            interval_tension: Vec::with_capacity(n),
        };
        let tensioned = profile.tip_force[0] != 0.0 || profile.pieces.iter().any(|p| p.load_along != 0.0);
        let tension = |a: f64, b: f64| if tensioned { profile.mean_tension(a, b) } else { 0.0 };
        let mut within = Within::new(profile);
        for i in 0..n {
            let x = i as f64 * h;
            let (a, b) = ((x - h / 2.0).max(0.0), (x + h / 2.0).min(length));
            let ([k, c, m, q, p], rigidity) = within.average(a, b);
            out.eigencurvature.push(k);
            out.rigidity.push(rigidity.unwrap_or(1.0 / c));
            out.mass.push(m);
            out.load.push(q);
            out.compression.push(p - tension(a, b));
            let end = if i + 1 < n { (x + h).min(length) } else { length };
            let start = if i + 1 < n { x } else { (length - h / 2.0).max(0.0) };
            let pulled = tension(start, end);
            out.interval_compression.push(within.average(start, end).0[4] - pulled);
            out.interval_tension.push(pulled);
        }
        out
    }

    /// Node count.
    pub fn nodes(&self) -> usize {
        self.rigidity.len()
    }
}

/// The profile's averages over intervals that move from the clamp to the tip: an interval
/// inside one piece takes that piece's values (no quadrature), the others the profile's own
/// average. Nodes ask in increasing order, so the piece is found from the last one.
struct Within<'a> {
    profile: &'a StripProfile,
    /// Each piece's (κ_h, 1/EI, m, q, P).
    values: Vec<[f64; 5]>,
    /// Index and start of the piece the last interval began in.
    piece: usize,
    start: f64,
}

impl<'a> Within<'a> {
    fn new(profile: &'a StripProfile) -> Within<'a> {
        let values = profile
            .pieces
            .iter()
            .map(|p| [p.eigencurvature, 1.0 / p.rigidity, p.mass, p.load, p.compression])
            .collect();
        Within { profile, values, piece: 0, start: 0.0 }
    }

    /// The averages of (κ_h, 1/EI, m, q, P) over `[a, b]`, as [`StripProfile::average`], and
    /// the piece's `EI` when the interval lies in one piece.
    fn average(&mut self, a: f64, b: f64) -> ([f64; 5], Option<f64>) {
        let pieces = &self.profile.pieces;
        if a < self.start {
            (self.piece, self.start) = (0, 0.0);
        }
        while self.piece + 1 < pieces.len() && a >= self.start + pieces[self.piece].length {
            self.start += pieces[self.piece].length;
            self.piece += 1;
        }
        let p = &pieces[self.piece];
        if b <= self.start + p.length && b > a {
            (self.values[self.piece], Some(p.rigidity))
        } else {
            (self.profile.average(a, b), None)
        }
    }
}

/// Extra terms of one solve: tip force, an external moment field, and the Newmark terms.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SolveTerms {
    /// Transverse tip force toward the tape, N.
    pub tip_force: f64,
    /// Known external moment at the nodes (the weight moment on the deformed centreline), N·m.
    /// When given, `q` is taken as already accounted for in it.
    pub external_moment: Option<Vec<f64>>,
    /// Time-stepping terms of one dynamic step, if any.
    pub dynamic: Option<DynamicTerms>,
}

/// The terms one implicit time step adds to the equilibrium rows: with weight `s` on the
/// static terms, `s [M'' + (P w')' − q] + m d wᵢ = history` (see [`super::dynamics`]).
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicTerms {
    /// Weight `s` of the static terms (`1 − α` for HHT-α).
    pub static_weight: f64,
    /// Coefficient `d` of `m wᵢ` on the diagonal, 1/s².
    pub diagonal_per_mass: f64,
    /// Right-hand side per node, N/m.
    pub history: Vec<f64>,
}

/// A solved beam: deflection and moment at the nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamSolution {
    /// Small-rotation deflection toward the tape, m.
    pub deflection: Vec<f64>,
    /// Bending moment `EI (w'' − κ_h)`, N·m (with the external moment included).
    pub moment: Vec<f64>,
    /// Pivot facts of the factorisation.
    pub info: FactorInfo,
    /// The solved unknowns `[w₀, M₀, …, w_n, M_n]` (with the ghost node), for time stepping.
    pub unknowns: Vec<f64>,
}

/// Band half-widths of the interleaved system.
const BAND: usize = 5;

/// Solve the beam of `beam` with `terms`: the system of [`assemble`] by block elimination of
/// its 2 × 2 node blocks ([`super::blocks`]).
pub fn solve(beam: &NodalBeam, terms: &SolveTerms) -> Result<BeamSolution, Singular> {
    super::blocks::solve(beam, terms)
}

/// Assemble and solve the beam of `beam` with `terms` by the band LU with partial pivoting of
/// the interleaved unknowns (the reference [`solve`] is checked against).
pub fn solve_banded(beam: &NodalBeam, terms: &SolveTerms) -> Result<BeamSolution, Singular> {
    let (a, mut b) = assemble(beam, terms);
    let lu: BandLu = a.factor()?;
    lu.solve(&mut b);
    Ok(unpack(beam, terms, &b, lu.info))
}

/// The solution of the assembled system `x` as nodal deflection and total moment.
pub fn unpack(beam: &NodalBeam, terms: &SolveTerms, x: &[f64], info: FactorInfo) -> BeamSolution {
    let n = beam.nodes();
    let ext = |i: usize| terms.external_moment.as_ref().map_or(0.0, |e| e[i]);
    let deflection = (0..n).map(|i| x[2 * i]).collect();
    let moment = (0..n).map(|i| x[2 * i + 1] + ext(i)).collect();
    BeamSolution { deflection, moment, info, unknowns: x.to_vec() }
}

/// The band system `A x = b` of the beam, unknowns interleaved `[w₀, M₀, w₁, M₁, …, w_n, M_n]`
/// (node `n` is the ghost past the tip).
pub fn assemble(beam: &NodalBeam, terms: &SolveTerms) -> (BandMatrix, Vec<f64>) {
    let n = beam.nodes();
    let h = beam.spacing;
    let h2 = h * h;
    let size = 2 * (n + 1);
    let (w, m) = (|i: usize| 2 * i, |i: usize| 2 * i + 1);
    let mut a = BandMatrix::zeros(size, BAND, BAND);
    let mut b = vec![0.0; size];
    let ext = |i: usize| terms.external_moment.as_ref().map_or(0.0, |e| e[i]);
    let q = |i: usize| if terms.external_moment.is_some() { 0.0 } else { beam.load[i] };
    for i in 0..n {
        // Equilibrium row (×h²): M'' + (P w')' + dyn = q, with P on the intervals.
        let r = 2 * i;
        if i == 0 {
            a.set(r, w(0), 1.0);
        } else {
            let s = terms.dynamic.as_ref().map_or(1.0, |d| d.static_weight);
            let (p_left, p_right) = (s * beam.interval_compression[i - 1], s * beam.interval_compression[i]);
            a.add(r, m(i - 1), s);
            a.add(r, m(i), -2.0 * s);
            a.add(r, m(i + 1), s);
            a.add(r, w(i - 1), p_left);
            a.add(r, w(i), -(p_left + p_right));
            a.add(r, w(i + 1), p_right);
            b[r] = s * q(i) * h2;
            if let Some(d) = &terms.dynamic {
                a.add(r, w(i), beam.mass[i] * d.diagonal_per_mass * h2);
                b[r] += d.history[i] * h2;
            }
        }
        // Constitutive row (×h²/EI), for the moment M_r = EI (w'' − κ_h) − M_ext carried by
        // the rows above: M_r h²/EI − (w_{i−1} − 2 w_i + w_{i+1}) = −(M_ext/EI + κ_h) h².
        let r = 2 * i + 1;
        let ei = beam.rigidity[i];
        a.set(r, m(i), h2 / ei);
        if i == 0 {
            // Ghost w₋₁ = w₁ (clamp slope zero).
            a.add(r, w(0), 2.0);
            a.add(r, w(1), -2.0);
        } else {
            a.add(r, w(i - 1), -1.0);
            a.add(r, w(i), 2.0);
            a.add(r, w(i + 1), -1.0);
        }
        b[r] = -(ext(i) / ei + beam.eigencurvature[i]) * h2;
    }
    // Tip rows on the ghost node n: M_{n−1} = 0 and (M_n − M_{n−2} + P (w_n − w_{n−2})) / 2h = −F.
    let (r0, r1) = (2 * n, 2 * n + 1);
    let tip = n - 1;
    let p = beam.interval_compression[tip];
    a.set(r0, m(tip), 1.0);
    a.set(r1, m(n), 1.0);
    a.set(r1, m(tip - 1), -1.0);
    a.set(r1, w(n), p);
    a.add(r1, w(tip - 1), -p);
    b[r1] = -2.0 * h * terms.tip_force;
    (a, b)
}

/// The exact centreline of a solved beam.
#[derive(Debug, Clone, PartialEq)]
pub struct StripShape {
    /// Constant-curvature pieces, split at nodes and at profile discontinuities.
    pub pieces: Vec<ArcPiece>,
}

impl StripShape {
    /// Integrate the curvature `κ_h + M / EI` of `solution` on `profile` exactly: within each
    /// piece between breakpoints, `κ_h` and `EI` are the profile's and `M` is the nodal moment
    /// linearly interpolated to the piece's midpoint.
    pub fn new(profile: &StripProfile, beam: &NodalBeam, solution: &BeamSolution) -> StripShape {
        let h = beam.spacing;
        let n = beam.nodes();
        // The nodes and the profile's breakpoints, both in order, merged.
        let mut breaks: Vec<f64> = Vec::with_capacity(n + profile.pieces.len());
        let mut inner = profile.breakpoints().into_iter().peekable();
        for x in (0..n).map(|i| i as f64 * h) {
            while let Some(b) = inner.next_if(|&b| b < x) {
                breaks.push(b);
            }
            breaks.push(x);
        }
        breaks.extend(inner);
        breaks.dedup_by(|a, b| (*a - *b).abs() < 1e-15 * h);
        let moment_at = |x: f64| {
            let i = ((x / h) as usize).min(n - 2);
            let t = (x - i as f64 * h) / h;
            solution.moment[i] * (1.0 - t) + solution.moment[i + 1] * t
        };
        let pieces = breaks
            .windows(2)
            .filter(|w| w[1] > w[0])
            .map(|w| {
                let mid = 0.5 * (w[0] + w[1]);
                let p = profile.piece_at(mid);
                ArcPiece { length: w[1] - w[0], curvature: p.eigencurvature + moment_at(mid) / p.rigidity }
            })
            .collect();
        StripShape { pieces }
    }

    /// Pose at arc length `s`.
    pub fn pose_at(&self, s: f64) -> Pose {
        pose_at(&self.pieces, s)
    }

    /// Poses at every breakpoint, clamp to tip.
    pub fn poses(&self) -> Vec<Pose> {
        poses(&self.pieces)
    }

    /// The poses of the tip and of arc length `at`, and the rates of the tip's travel for the
    /// nodal rates `rates` (velocities, accelerations, …) of a beam with node spacing `spacing`:
    /// for a velocity field
    /// `ż_tip = ∫ κ̇(s) (x_tip − x(s)) ds` (the time derivative of `z = ∫ sin θ ds` with
    /// `θ̇ = ∫₀ˢ κ̇`), by the trapezoidal rule on the nodes, where the constitutive rows make
    /// the curvature the second difference of the deflection, so `κ̇ᵢ = (ẇᵢ₋₁ − 2ẇᵢ + ẇᵢ₊₁)/h²`
    /// (the clamp's ghost node mirrors node 1; the tip's arm is zero). For an acceleration field
    /// the same sum is the tip's acceleration less the centripetal part, quadratic in the rates.
    pub fn tip_rates<const K: usize>(&self, spacing: f64, at: f64, rates: [&[f64]; K]) -> ([Pose; 2], [f64; K]) {
        let h = spacing;
        let n = rates.first().map_or(0, |r| r.len());
        let all = self.poses();
        let tip = all[all.len() - 1];
        let at_pose = self.pose_among(&all, at);
        let mut arms = vec![0.0; n];
        let mut s = 0.0;
        for (k, pose) in all.iter().enumerate() {
            let i = (s / h).round() as usize;
            if i < n && (s - i as f64 * h).abs() <= 1e-9 * h {
                arms[i] = tip.x - pose.x;
            }
            s += self.pieces.get(k).map_or(0.0, |p| p.length);
        }
        let rate = |v: &[f64]| {
            let clamp = 2.0 * (v[1] - v[0]) / (h * h) * arms[0] * h / 2.0;
            let inner: f64 = (1..n - 1).map(|i| (v[i - 1] - 2.0 * v[i] + v[i + 1]) / (h * h) * arms[i] * h).sum();
            clamp + inner
        };
        ([tip, at_pose], rates.map(rate))
    }

    /// The pose at arc length `s` from the poses at the pieces' starts (`all`, from
    /// [`StripShape::poses`]), as [`StripShape::pose_at`] gives it.
    fn pose_among(&self, all: &[Pose], s: f64) -> Pose {
        let mut start = 0.0;
        for (p, pose) in self.pieces.iter().zip(all) {
            if s <= start + p.length {
                return pose.advance((s - start).max(0.0), p.curvature);
            }
            start += p.length;
        }
        all[all.len() - 1]
    }
}

/// Moment about each node of `beam` of every dead load beyond it (distributed loads across
/// and along the strip, and the tip force), taken on the deformed centreline `shape`:
/// `M(sᵢ) = Σ (x' − x(sᵢ)) F_z − (z' − z(sᵢ)) F_x`, N·m. Each piece's load acts at its midpoint.
pub fn dead_load_moment(profile: &StripProfile, beam: &NodalBeam, shape: &StripShape) -> Vec<f64> {
    // (start, F_x, F_z, x, z) of each shape piece's load resultant.
    let mut pose = Pose::default();
    let mut s0 = 0.0;
    let mut loads = Vec::with_capacity(shape.pieces.len());
    for p in &shape.pieces {
        let mid = pose.advance(p.length / 2.0, p.curvature);
        let piece = profile.piece_at(s0 + p.length / 2.0);
        loads.push((s0, piece.load_along * p.length, piece.load * p.length, mid.x, mid.z));
        pose = pose.advance(p.length, p.curvature);
        s0 += p.length;
    }
    let poses = shape.poses();
    let tip = poses[poses.len() - 1];
    let [fx, fz] = profile.tip_force;
    // Running sums beyond each node, from the tip: Σ F_x, Σ F_z, Σ F_x z', Σ F_z x'.
    let mut sums = [fx, fz, fx * tip.z, fz * tip.x];
    let n = beam.nodes();
    let mut out = vec![0.0; n];
    let mut k = loads.len();
    for i in (0..n).rev() {
        let s = i as f64 * beam.spacing;
        while k > 0 && loads[k - 1].0 >= s - 1e-12 * beam.spacing {
            k -= 1;
            let (_, lx, lz, x, z) = loads[k];
            sums = [sums[0] + lx, sums[1] + lz, sums[2] + lx * z, sums[3] + lz * x];
        }
        let at = poses[k];
        out[i] = (sums[3] - at.x * sums[1]) - (sums[2] - at.z * sums[0]);
    }
    out
}

/// The small-rotation moment that the tension of the dead loads carries in the beam's
/// `(P w')'` term, `M(sᵢ) = −Σ_{j ≥ i} Tⱼ (wⱼ₊₁ − wⱼ)` for deflections `w`, N·m. The dynamic
/// beam keeps that part implicit and adds the lagged difference to the exact moment.
pub fn axial_linear_moment(beam: &NodalBeam, deflection: &[f64]) -> Vec<f64> {
    let n = beam.nodes();
    let mut out = vec![0.0; n];
    for i in (0..n - 1).rev() {
        out[i] = out[i + 1] - beam.interval_tension[i] * (deflection[i + 1] - deflection[i]);
    }
    out
}

/// The static residual `M'' + (P w')' − q` at node `i` (`1 ≤ i < n`) of solved unknowns `x`;
/// without `q` when the load is carried by an external moment instead.
pub fn static_residual(beam: &NodalBeam, x: &[f64], i: usize, with_load: bool) -> f64 {
    let h2 = beam.spacing * beam.spacing;
    let (w, m) = (|j: usize| x[2 * j], |j: usize| x[2 * j + 1]);
    let (p_left, p_right) = (beam.interval_compression[i - 1], beam.interval_compression[i]);
    let load = if with_load { beam.load[i] } else { 0.0 };
    (m(i - 1) - 2.0 * m(i) + m(i + 1) + p_right * (w(i + 1) - w(i)) - p_left * (w(i) - w(i - 1))) / h2 - load
}
