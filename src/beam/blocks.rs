//! The finite-difference beam's system ([`super::fdm::assemble`]) solved as the block
//! tridiagonal system it is: node `i`'s two rows (equilibrium and constitutive) couple only its
//! own unknowns `xᵢ = (wᵢ, Mᵢ)` and its neighbours', so block elimination with 2 × 2 blocks
//! (the block Thomas algorithm) solves it in about 60 flops a node, where the band LU of the
//! interleaved unknowns does a band of eleven diagonals with pivoting (several times the work:
//! the dynamic beam solves once a step).
//!
//! The ghost node past the tip is eliminated first. Its transverse-force row,
//! `Mₙ + P wₙ = Mₙ₋₂ + P wₙ₋₂ − 2hF`, is `1/s` times the part of the last equilibrium row that
//! holds the ghost (`s (Mₙ + P wₙ)`), so adding `s` times it (a row operation: the determinant
//! stays) leaves that row on nodes `n − 2` and `n − 1` only; the tip's `Mₙ₋₁ = 0` takes the
//! place of the last constitutive row, which then gives `wₙ` once the rest is solved, and the
//! force row `Mₙ`. The determinant of the full system is the product of the determinants of
//! the eliminated 2 × 2 pivots (the two ghost rows contribute `+1`: one row swap and a block
//! of determinant `−1`), so its sign, which the buckling check follows, comes for free.

use super::fdm::{unpack, BeamSolution, NodalBeam, SolveTerms};
use crate::numerics::banded::{FactorInfo, Singular};

/// A 2 × 2 matrix, row-major.
type Block = [f64; 4];

fn mul(a: &Block, b: &Block) -> Block {
    [a[0] * b[0] + a[1] * b[2], a[0] * b[1] + a[1] * b[3], a[2] * b[0] + a[3] * b[2], a[2] * b[1] + a[3] * b[3]]
}

fn apply(a: &Block, x: [f64; 2]) -> [f64; 2] {
    [a[0] * x[0] + a[1] * x[1], a[2] * x[0] + a[3] * x[1]]
}

/// What every node's rows share: the spacing, the static weight and the optional terms.
struct Rows<'a> {
    beam: &'a NodalBeam,
    terms: &'a SolveTerms,
    h2: f64,
    s: f64,
}

impl Rows<'_> {
    /// The constitutive row's right-hand side at node `i`.
    fn constitutive(&self, i: usize) -> f64 {
        let ext = self.terms.external_moment.as_ref().map_or(0.0, |e| e[i]);
        -(ext / self.beam.rigidity[i] + self.beam.eigencurvature[i]) * self.h2
    }

    /// The rows of node `i`: the blocks on `x_{i−1}`, `xᵢ`, `x_{i+1}` and the right-hand side.
    fn at(&self, i: usize) -> (Block, Block, Block, [f64; 2]) {
        let (beam, terms, h2, s) = (self.beam, self.terms, self.h2, self.s);
        let constitutive = self.constitutive(i);
        if i == 0 {
            return ([0.0; 4], [1.0, 0.0, 2.0, h2 / beam.rigidity[0]], [0.0, 0.0, -2.0, 0.0], [0.0, constitutive]);
        }
        let (p_left, p_right) = (s * beam.interval_compression[i - 1], s * beam.interval_compression[i]);
        let q = if terms.external_moment.is_some() { 0.0 } else { beam.load[i] };
        let mut diagonal = -(p_left + p_right);
        let mut equilibrium = s * q * h2;
        if let Some(d) = &terms.dynamic {
            diagonal += beam.mass[i] * d.diagonal_per_mass * h2;
            equilibrium += d.history[i] * h2;
        }
        if i + 1 < beam.nodes() {
            let a = [p_left, s, -1.0, 0.0];
            let b = [diagonal, -2.0 * s, 2.0, h2 / beam.rigidity[i]];
            return (a, b, [p_right, s, -1.0, 0.0], [equilibrium, constitutive]);
        }
        // The tip node, with the ghost's force row added s times and the tip's M = 0.
        let a = [p_left + p_right, 2.0 * s, 0.0, 0.0];
        let b = [diagonal, -2.0 * s, 0.0, 1.0];
        (a, b, [0.0; 4], [equilibrium + 2.0 * s * beam.spacing * terms.tip_force, 0.0])
    }
}

/// Solve the beam of `beam` with `terms` (the same system as the band LU of
/// [`super::fdm::assemble`], at least 3 nodes). The factor facts are those of the 2 × 2 pivots:
/// their smallest and largest `|det|`, and the sign of their product, the determinant's.
pub fn solve(beam: &NodalBeam, terms: &SolveTerms) -> Result<BeamSolution, Singular> {
    let n = beam.nodes();
    let h2 = beam.spacing * beam.spacing;
    let rows = Rows { beam, terms, h2, s: terms.dynamic.as_ref().map_or(1.0, |d| d.static_weight) };
    let mut info = FactorInfo { min_pivot: f64::INFINITY, max_pivot: 0.0, det_sign: 1 };
    // Forward: Sᵢ = Bᵢ − Aᵢ Gᵢ₋₁, Gᵢ = Sᵢ⁻¹ Cᵢ, gᵢ = Sᵢ⁻¹ (dᵢ − Aᵢ gᵢ₋₁).
    let mut big_g: Vec<Block> = Vec::with_capacity(n);
    let mut small_g: Vec<[f64; 2]> = Vec::with_capacity(n);
    for i in 0..n {
        let (a, b, c, d) = rows.at(i);
        let (s, rhs) = match (big_g.last(), small_g.last()) {
            (Some(gp), Some(xp)) => {
                let ag = mul(&a, gp);
                let ax = apply(&a, *xp);
                ([b[0] - ag[0], b[1] - ag[1], b[2] - ag[2], b[3] - ag[3]], [d[0] - ax[0], d[1] - ax[1]])
            }
            _ => (b, d),
        };
        let det = s[0] * s[3] - s[1] * s[2];
        if !(det != 0.0 && det.is_finite()) {
            return Err(Singular { row: 2 * i });
        }
        info.min_pivot = info.min_pivot.min(det.abs());
        info.max_pivot = info.max_pivot.max(det.abs());
        if det < 0.0 {
            info.det_sign = -info.det_sign;
        }
        let r = 1.0 / det;
        let inverse = [s[3] * r, -s[1] * r, -s[2] * r, s[0] * r];
        big_g.push(mul(&inverse, &c));
        small_g.push(apply(&inverse, rhs));
    }
    // Back: x_{n−1} = g_{n−1}, xᵢ = gᵢ − Gᵢ xᵢ₊₁; then the ghost.
    let mut x = vec![0.0; 2 * (n + 1)];
    let mut next = [0.0; 2];
    for i in (0..n).rev() {
        let gx = apply(&big_g[i], next);
        next = [small_g[i][0] - gx[0], small_g[i][1] - gx[1]];
        (x[2 * i], x[2 * i + 1]) = (next[0], next[1]);
    }
    let tip = n - 1;
    let ghost_w = 2.0 * x[2 * tip] - x[2 * tip - 2] + h2 / beam.rigidity[tip] * x[2 * tip + 1] - rows.constitutive(tip);
    let p = beam.interval_compression[tip];
    x[2 * n] = ghost_w;
    x[2 * n + 1] = x[2 * tip - 1] - p * (ghost_w - x[2 * tip - 2]) - 2.0 * beam.spacing * terms.tip_force;
    Ok(unpack(beam, terms, &x, info))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::beam::fdm::{self, DynamicTerms};
    use crate::beam::profile::{ProfilePiece, StripProfile};

    fn beams() -> Vec<NodalBeam> {
        let piece = |length: f64, kappa: f64, rigidity: f64, load: f64, compression: f64| ProfilePiece {
            load,
            load_along: 0.0,
            compression,
            ..ProfilePiece::unloaded(length, kappa, rigidity, 1.2e-3)
        };
        let mut out = Vec::new();
        for (nodes, compression, tension) in
            [(3, 0.0, 0.0), (7, 2e-4, 0.0), (57, 1e-3, 3e-3), (200, 0.0, -2e-3), (120, 0.0, -9e-3)]
        {
            let pieces = vec![piece(0.0061, 41.0, 3.1e-7, 0.004, compression), piece(0.0139, 0.0, 9.7e-7, 0.002, 0.0)];
            let profile = StripProfile { pieces, tip_force: [tension, 0.0] };
            out.push(NodalBeam::new(&profile, nodes));
        }
        out
    }

    fn terms(beam: &NodalBeam, k: usize) -> SolveTerms {
        let n = beam.nodes();
        match k {
            0 => SolveTerms::default(),
            1 => SolveTerms { tip_force: 2e-5, ..SolveTerms::default() },
            2 => SolveTerms {
                external_moment: Some((0..n).map(|i| 1e-6 * (i as f64).sin()).collect()),
                ..SolveTerms::default()
            },
            _ => SolveTerms {
                tip_force: -1e-5,
                dynamic: Some(DynamicTerms {
                    static_weight: 0.95,
                    diagonal_per_mass: 3.7e7,
                    history: (0..n).map(|i| 1e-2 * (0.3 * i as f64).cos()).collect(),
                }),
                ..SolveTerms::default()
            },
        }
    }

    #[test]
    fn block_elimination_matches_the_band_lu() {
        let mut signs = Vec::new();
        for beam in beams() {
            for k in 0..4 {
                let t = terms(&beam, k);
                let (blocks, banded) = (solve(&beam, &t).unwrap(), fdm::solve_banded(&beam, &t).unwrap());
                let largest = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                let (w, m) = (largest(&banded.deflection), largest(&banded.moment).max(1e-12));
                let close =
                    |a: &[f64], b: &[f64], scale: f64| a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-11 * scale);
                let ghost = |s: &BeamSolution| s.unknowns[2 * beam.nodes()..].to_vec();
                assert!(
                    close(&blocks.deflection, &banded.deflection, w),
                    "{} nodes, terms {k}: deflection",
                    beam.nodes()
                );
                assert!(close(&blocks.moment, &banded.moment, m), "{} nodes, terms {k}: moment", beam.nodes());
                assert!(
                    (ghost(&blocks)[0] - ghost(&banded)[0]).abs() <= 1e-11 * w,
                    "{} nodes, terms {k}: ghost",
                    beam.nodes()
                );
                assert!(
                    (ghost(&blocks)[1] - ghost(&banded)[1]).abs() <= 1e-11 * m,
                    "{} nodes, terms {k}: ghost",
                    beam.nodes()
                );
                signs.push(banded.info.det_sign);
                assert_eq!(blocks.info.det_sign, banded.info.det_sign, "{} nodes, terms {k}", beam.nodes());
            }
        }
        // A compression past the Euler load of the strip (9 mN against about 4) flips the sign.
        assert!(signs.contains(&1) && signs.contains(&-1), "{signs:?}");
    }
}
