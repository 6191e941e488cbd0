//! The Ritz strip linearised about its own static state, tabulated in the wetted length (the
//! fast path of the reduced dynamic strip, [`super::arc_modal`]; docs/model.md, "The reduced
//! dynamic strip", "Linearised about the static state").
//!
//! The unloaded strip's static state is linear, `K(l) qₛ = F(l)`, and its elastic force is
//! exactly `K q − F`; only the inertia is non-linear. Within the dynamic deviation `q − qₛ`
//! (1e-3 … 1e-1 of the static shape) the inertia is taken on the static shape: the mass matrix
//! `M(qₛ(l))`, and the front's (rheonomic) terms, which are linear in `q` and `q̇` once their
//! lever arms `∫ m J·n⊥(r − r_f)` and `∫ m J·n(s_f)` are taken on the static shape. The
//! centripetal term (quadratic in the rotation rate) is left out. Every coefficient is then a
//! smooth function of `l` alone and is interpolated on Chebyshev points of `l`: a step costs
//! table look-ups, not evaluations of the strip.

use crate::beam::ritz::{Coordinates, DofMatrix, FrontMotion, RitzStrip, DOF};

/// Upper-triangle entries of a symmetric matrix over the coordinates.
const TRIANGLE: usize = DOF * (DOF + 1) / 2;
/// Tabulated numbers at one wetted length.
const FIELDS: usize = 2 * TRIANGLE + 7 * DOF + DOF * DOF + 1;
/// Chebyshev points (and terms) on each panel of the table.
const PANEL_POINTS: usize = 10;
/// Dyadic stretches of the strip below the last, `[L/2, L]`, and the halvings of a stretch's
/// panel at most.
const DYADIC: usize = 8;
const MAX_DEPTH: usize = 5;
/// Relative size of the last coefficients at which the table counts as converged.
const TAIL: f64 = 1e-6;

/// The linearised strip's coefficients at one wetted length.
#[derive(Debug, Clone, Copy)]
pub(super) struct Frozen {
    /// Mass matrix on the static shape.
    pub(super) mass: DofMatrix,
    /// Elastic stiffness `K(l)`.
    pub(super) stiffness: DofMatrix,
    /// The static coordinates `qₛ(l)` (`K qₛ` is the stress-free curvature's load).
    pub(super) statics: Coordinates,
    /// `dqₛ/dl`, 1/m.
    pub(super) statics_slope: Coordinates,
    /// Tip travel per coordinate, m.
    pub(super) tip: Coordinates,
    /// Front point's travel per coordinate, m.
    pub(super) front: Coordinates,
    /// `∫ m J·n⊥(r − r_f)` beyond the front.
    pub(super) arm: Coordinates,
    /// `∫ m J·n(s_f)` beyond the front.
    pub(super) kink: Coordinates,
    /// Tip rotation per coordinate, rad.
    pub(super) rotation: Coordinates,
    /// `(r_tip − r_f)ₓ`, m.
    pub(super) tip_arm: f64,
    /// The centripetal force of the static state moving at a unit front rate, and its
    /// derivative in the coordinate rates (it scales as `l̇²`, its derivative as `l̇`).
    pub(super) centripetal: Coordinates,
    pub(super) centripetal_tangent: DofMatrix,
    /// `ΔF Pₙ(s_f)` and `s_f' ΔF Pₙ'(s_f)`.
    pub(super) jump: Coordinates,
    pub(super) slope: Coordinates,
}

fn pack(f: &Frozen) -> [f64; FIELDS] {
    let mut out = [0.0; FIELDS];
    let mut k = 0;
    for m in [&f.mass, &f.stiffness] {
        for i in 0..DOF {
            for j in i..DOF {
                out[k] = m[(i, j)];
                k += 1;
            }
        }
    }
    for v in [&(f.stiffness * f.statics), &f.tip, &f.front, &f.arm, &f.kink, &f.rotation, &f.centripetal] {
        out[k..k + DOF].copy_from_slice(v.as_slice());
        k += DOF;
    }
    out[k..k + DOF * DOF].copy_from_slice(f.centripetal_tangent.as_slice());
    out[FIELDS - 1] = f.tip_arm;
    out
}

/// The coefficients from the table's numbers at `l`: the static state from `K qₛ = F` (the
/// stiffness and the load are polynomials in the front's position and interpolate exactly,
/// while the coordinates, in a basis as ill-conditioned as the monomials', converge slowly).
fn unpack(x: &[f64; FIELDS], strip: &RitzStrip, l: f64) -> Frozen {
    let mut k = 0;
    let mut sym = || {
        let mut m = DofMatrix::zeros();
        for i in 0..DOF {
            for j in i..DOF {
                (m[(i, j)], m[(j, i)]) = (x[k], x[k]);
                k += 1;
            }
        }
        m
    };
    let (mass, stiffness) = (sym(), sym());
    let v = |n: usize| Coordinates::from_column_slice(&x[2 * TRIANGLE + n * DOF..2 * TRIANGLE + (n + 1) * DOF]);
    let lu = stiffness.lu();
    let statics = lu.solve(&v(0)).unwrap_or_else(Coordinates::zeros);
    let statics_slope = lu.solve(&strip.unloaded_static_slope_load(l, &statics)).unwrap_or_else(Coordinates::zeros);
    let (jump, slope) = strip.front_jumps(strip.front_arc(l));
    Frozen {
        mass,
        stiffness,
        statics,
        statics_slope,
        tip: v(1),
        front: v(2),
        arm: v(3),
        kink: v(4),
        rotation: v(5),
        centripetal: v(6),
        centripetal_tangent: DofMatrix::from_column_slice(&x[2 * TRIANGLE + 7 * DOF..FIELDS - 1]),
        tip_arm: x[FIELDS - 1],
        jump,
        slope,
    }
}

/// The exact coefficients at wetted length `l` (one static solve and one evaluation).
fn exact(strip: &RitzStrip, l: f64) -> Frozen {
    let statics = strip.unloaded_static(l);
    let e = strip.evaluate(FrontMotion::at_rest(l), &statics, &Coordinates::zeros());
    let statics_slope = strip.unloaded_static_slope(l, &statics, &e.stiffness);
    let (centripetal, centripetal_tangent) =
        strip.centripetal(FrontMotion { wetted: l, rate: 1.0, acceleration: 0.0 }, &statics, &statics_slope);
    Frozen {
        mass: e.mass,
        stiffness: e.stiffness,
        statics,
        statics_slope,
        tip: e.tip_sensitivity,
        front: e.front_sensitivity,
        arm: e.front_arm,
        kink: e.kink_arm,
        rotation: strip.tip_basis(l),
        tip_arm: e.tip_arm,
        centripetal,
        centripetal_tangent,
        jump: Coordinates::zeros(),
        slope: Coordinates::zeros(),
    }
}

/// One panel of the table: the coefficients' Chebyshev series over `[la, lb]`.
#[derive(Debug, Clone)]
struct Panel {
    la: f64,
    lb: f64,
    coefficients: [[f64; FIELDS]; PANEL_POINTS],
}

impl Panel {
    /// The panel over `[la, lb]` from the exact coefficients at its Chebyshev points.
    fn new(strip: &RitzStrip, la: f64, lb: f64) -> Panel {
        let (pi, n) = (std::f64::consts::PI, PANEL_POINTS);
        let values: Vec<[f64; FIELDS]> = (0..n)
            .map(|k| {
                let x = (pi * (k as f64 + 0.5) / n as f64).cos();
                pack(&exact(strip, la + 0.5 * (lb - la) * (x + 1.0)))
            })
            .collect();
        let mut coefficients = [[0.0; FIELDS]; PANEL_POINTS];
        for (j, c) in coefficients.iter_mut().enumerate() {
            let scale = if j == 0 { 1.0 } else { 2.0 } / n as f64;
            for (k, v) in values.iter().enumerate() {
                let w = scale * (pi * j as f64 * (k as f64 + 0.5) / n as f64).cos();
                for f in 0..FIELDS {
                    c[f] += w * v[f];
                }
            }
        }
        Panel { la, lb, coefficients }
    }

    /// The interpolated numbers at `l` (Clenshaw's recurrence).
    fn at(&self, l: f64) -> [f64; FIELDS] {
        let x = if self.lb > self.la {
            (2.0 * (l.clamp(self.la, self.lb) - self.la) / (self.lb - self.la)) - 1.0
        } else {
            0.0
        };
        let (mut b1, mut b2) = ([0.0; FIELDS], [0.0; FIELDS]);
        for c in self.coefficients.iter().skip(1).rev() {
            for f in 0..FIELDS {
                let b0 = 2.0 * x * b1[f] - b2[f] + c[f];
                (b2[f], b1[f]) = (b1[f], b0);
            }
        }
        let mut out = [0.0; FIELDS];
        for f in 0..FIELDS {
            out[f] = x * b1[f] - b2[f] + self.coefficients[0][f];
        }
        out
    }
}

/// The coefficients as Chebyshev series of [`PANEL_POINTS`] terms on panels over `[0, L]`,
/// built where the run looks: the strip is split into dyadic stretches `[0, L/2ᴷ]`, `[L/2ᴷ,
/// L/2ᴷ⁻¹]`, …, `[L/2, L]` ([`DYADIC`] = K), each tabulated when a look-up first falls in it,
/// its panels halved until the last two coefficients of each group of numbers (a matrix, a
/// vector) are below [`TAIL`] of that group's largest on the panel (at most [`MAX_DEPTH`]
/// halvings).
#[derive(Debug, Clone)]
pub(super) struct Table {
    stretches: Vec<Option<Vec<Panel>>>,
    strip: RitzStrip,
    /// Relative size of the last coefficients, the largest over the panels built (the
    /// interpolation's error estimate).
    pub(super) tail: f64,
    evaluations: usize,
}

impl Table {
    /// The table of `strip` (nothing is evaluated until it is looked up).
    pub(super) fn new(strip: &RitzStrip) -> Table {
        Table { stretches: vec![None; DYADIC + 1], strip: strip.clone(), tail: 0.0, evaluations: 0 }
    }

    /// Whether the interpolation met its tolerance on every panel built.
    pub(super) fn converged(&self) -> bool {
        self.tail <= TAIL
    }

    /// Evaluations of the exact strip the table took.
    pub(super) fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// The dyadic stretch of `l` (clamped to the strip) and its ends.
    fn stretch(&self, l: f64) -> (usize, f64, f64) {
        let length = self.strip.length;
        let first = length / (1u64 << DYADIC) as f64;
        let l = l.clamp(0.0, length);
        let k = if l <= first { 0 } else { ((l / first).log2().ceil() as usize).min(DYADIC) };
        let lb = first * (1u64 << k) as f64;
        let la = if k == 0 { 0.0 } else { 0.5 * lb };
        (k, la, lb.min(length))
    }

    /// The panels over `[la, lb]`, halved where they do not converge.
    fn build(&mut self, la: f64, lb: f64) -> Vec<Panel> {
        let mut panels = Vec::new();
        let mut pending = vec![(Panel::new(&self.strip, la, lb), 0)];
        self.evaluations += PANEL_POINTS;
        while let Some((panel, depth)) = pending.pop() {
            let t = panel_tail(&panel.coefficients);
            if t <= TAIL || depth >= MAX_DEPTH {
                self.tail = self.tail.max(t);
                panels.push(panel);
                continue;
            }
            let mid = 0.5 * (panel.la + panel.lb);
            pending.push((Panel::new(&self.strip, mid, panel.lb), depth + 1));
            pending.push((Panel::new(&self.strip, panel.la, mid), depth + 1));
            self.evaluations += 2 * PANEL_POINTS;
        }
        panels
    }

    /// The coefficients at `l` (on its panel), or `None` where the table did not converge.
    pub(super) fn at(&mut self, l: f64) -> Option<Frozen> {
        let (k, la, lb) = self.stretch(l);
        if self.stretches[k].is_none() {
            self.stretches[k] = Some(self.build(la, lb));
        }
        if !self.converged() {
            return None;
        }
        let panels = self.stretches[k].as_ref()?;
        let j = panels.partition_point(|p| p.lb < l).min(panels.len() - 1);
        Some(unpack(&panels[j].at(l), &self.strip, l))
    }
}

/// The field ranges of the groups of numbers (a matrix, a vector, a scalar).
fn groups() -> Vec<(usize, usize)> {
    let mut groups = vec![(0, TRIANGLE), (TRIANGLE, 2 * TRIANGLE)];
    groups.extend((0..7).map(|k| (2 * TRIANGLE + k * DOF, 2 * TRIANGLE + (k + 1) * DOF)));
    groups.push((2 * TRIANGLE + 7 * DOF, FIELDS - 1));
    groups.push((FIELDS - 1, FIELDS));
    groups
}

fn largest(c: &[f64; FIELDS], (a, b): (usize, usize)) -> f64 {
    c[a..b].iter().map(|x| x.abs()).fold(0.0, f64::max)
}

/// The largest of a panel's last two coefficients of each group over that group's largest
/// coefficient on the panel, over the groups (groups that vanish count as converged).
fn panel_tail(coefficients: &[[f64; FIELDS]; PANEL_POINTS]) -> f64 {
    let n = PANEL_POINTS;
    groups()
        .into_iter()
        .map(|g| {
            let scale = coefficients.iter().map(|c| largest(c, g)).fold(0.0, f64::max);
            let last = largest(&coefficients[n - 2], g).max(largest(&coefficients[n - 1], g));
            if scale > 0.0 {
                last / scale
            } else {
                0.0
            }
        })
        .fold(0.0, f64::max)
}

impl Frozen {
    /// Everything of the linearised equations of motion but `M q̈`: `M q̈ + rest = 0`, with
    /// `rest = c M q̇ + K (q − qₛ) + A (e_H + c l̇ D) + B e_δ + C l̇² + C' l̇ (q̇ − qₛ' l̇)` (the
    /// front's terms of [`crate::beam::ritz`] on the static shape's lever arms `A`, `B`, and the
    /// centripetal force of the static motion `C`, linearised in the coordinate rates).
    pub(super) fn rest(
        &self,
        front: &FrontMotion,
        c: f64,
        direction: f64,
        (q, v): (&Coordinates, &Coordinates),
    ) -> Coordinates {
        let d = self.jump.dot(q);
        let rate = front.rate;
        let e_h = 2.0 * rate * self.jump.dot(v) + front.acceleration * d + rate * rate * self.slope.dot(q);
        let e_delta = -direction * rate * rate * d;
        let turning =
            self.centripetal * (rate * rate) + self.centripetal_tangent * (v - self.statics_slope * rate) * rate;
        self.mass * v * c
            + self.stiffness * (q - self.statics)
            + self.arm * (e_h + c * rate * d)
            + self.kink * e_delta
            + turning
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::beam::ritz::RitzSection;

    fn seed(fed_at_clamp: bool) -> RitzStrip {
        let wet = RitzSection { rigidity: 3.1e-7, eigencurvature: 43.16, mass: 1.17e-3 };
        let dry = RitzSection { rigidity: 1.8e-6, eigencurvature: 0.0, mass: 6.74e-4 };
        RitzStrip::new(0.02, fed_at_clamp, (wet, dry), [0.0, 0.0], [0.0, 0.0], 14.5)
    }

    #[test]
    fn the_table_interpolates_the_exact_coefficients() {
        // Reference: the strip's own evaluation at lengths between the Chebyshev points.
        for clamp in [true, false] {
            let strip = seed(clamp);
            let mut table = Table::new(&strip);
            for l in [1e-5, 3.3e-3, 0.0123, 0.02] {
                let (a, b) = (table.at(l).expect("converged"), exact(&strip, l));
                let rel = |x: f64, y: f64, scale: f64| (x - y).abs() / scale;
                let m = b.mass.amax();
                assert!(rel(a.mass.amax(), b.mass.amax(), m) < 1e-7, "{clamp} {l}");
                assert!((a.mass - b.mass).amax() < 1e-7 * m, "{clamp} {l}");
                assert!((a.stiffness - b.stiffness).amax() < 1e-7 * b.stiffness.amax(), "{clamp} {l}");
                // The static state where it is well conditioned: the tip's travel and rotation.
                let full = exact(&strip, 0.02);
                let travel = |q: &Coordinates| b.tip.dot(q);
                assert!((travel(&a.statics) - travel(&b.statics)).abs() < 1e-8 * travel(&full.statics), "{clamp} {l}");
                let turn = |q: &Coordinates| b.rotation.dot(q);
                assert!((turn(&a.statics) - turn(&b.statics)).abs() < 1e-8 * turn(&full.statics), "{clamp} {l}");
                assert!((a.tip - b.tip).amax() < 1e-7 * b.tip.amax(), "{clamp} {l}");
                // The slope against a central difference of the static solve.
                let h = 1e-3 * l;
                let (hi, lo) = ((l + h).min(0.02), (l - h).max(0.0));
                let fd = (strip.unloaded_static(hi) - strip.unloaded_static(lo)) / (hi - lo);
                if l >= 0.02 {
                    continue;
                }
                let tip = |q: &Coordinates| b.tip.dot(q);
                let exact_slope = tip(&strip.unloaded_static_slope(l, &b.statics, &b.stiffness));
                assert!(
                    (tip(&a.statics_slope) - tip(&fd)).abs() < 1e-5 * tip(&fd).abs(),
                    "{clamp} {l}: {} (exact {exact_slope}) vs {}",
                    tip(&a.statics_slope),
                    tip(&fd)
                );
            }
        }
    }

    #[test]
    fn the_linear_rest_is_the_strips_own_on_the_static_shape() {
        // At the static state and at rest the linearised rest vanishes as the exact one does;
        // with the front moving and small coordinate rates the two differ only by the
        // centripetal term, quadratic in the rates.
        for clamp in [true, false] {
            let strip = seed(clamp);
            let mut table = Table::new(&strip);
            let l = 0.007;
            let f = table.at(l).expect("converged");
            let front = FrontMotion { wetted: l, rate: 1e-3, acceleration: -1e-4 };
            let v = f.statics * 1e-3;
            let exact = strip.evaluate(front, &f.statics, &v).rest;
            let linear = f.rest(&front, strip.damping, strip.front_direction(), (&f.statics, &v));
            let scale = (f.stiffness * f.statics).amax();
            assert!((exact - linear).amax() < 1e-6 * scale, "{clamp}: {exact} vs {linear}");
        }
    }
}
