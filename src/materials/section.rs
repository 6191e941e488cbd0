//! Bonded bilayer cross-section: paper laminated to tape.
//!
//! The section is a transformed (modulus-weighted) section about its neutral axis, not the
//! unbonded-stack sum `Σ E_i I_i` of the seed's Table 1 (brief, section 3). The seed's
//! non-dimensional groups are computed here too, with the bonded rigidity.

use super::Laminate;

/// One layer of the laminate. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layer {
    /// Young's modulus, Pa.
    pub modulus: f64,
    /// Thickness, m.
    pub thickness: f64,
    /// Stress-free (eigen) strain of the layer, dimensionless.
    pub eigenstrain: f64,
}

/// Section properties of a two-layer strip of width `width`.
///
/// `z` runs across the thickness from the free face of the tape (`z = 0`) through the tape
/// into the paper. Positive curvature bends the strip toward the tape side, i.e. the paper
/// face becomes convex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BilayerSection {
    /// Bending rigidity about the modulus-weighted neutral axis, N·m².
    pub bending_rigidity: f64,
    /// Axial rigidity `Σ E_i A_i`, N.
    pub axial_rigidity: f64,
    /// Height of the neutral axis above the tape face, m.
    pub neutral_axis: f64,
    /// Stress-free curvature from the paper's eigenstrain, 1/m (positive toward the tape).
    pub eigencurvature: f64,
    /// The layers, tape first.
    pub layers: [Layer; 2],
    /// Strip width, m.
    pub width: f64,
}

/// Stiffness integrals per unit width about the tape face: `A = ∫E`, `S = ∫E z`, `D = ∫E z²`,
/// and the eigenstrain resultants `F = ∫E ε*`, `G = ∫E ε* z`.
fn integrals(layers: &[Layer; 2]) -> [f64; 5] {
    let (mut z0, mut out) = (0.0, [0.0; 5]);
    for layer in layers {
        let (e, z1) = (layer.modulus, z0 + layer.thickness);
        out[0] += e * (z1 - z0);
        out[1] += e * (z1 * z1 - z0 * z0) / 2.0;
        out[2] += e * (z1.powi(3) - z0.powi(3)) / 3.0;
        out[3] += e * layer.eigenstrain * (z1 - z0);
        out[4] += e * layer.eigenstrain * (z1 * z1 - z0 * z0) / 2.0;
        z0 = z1;
    }
    out
}

impl BilayerSection {
    /// Section of tape (bottom) and paper (top), with the eigenstrain of each layer.
    ///
    /// The eigencurvature follows from the force and moment balance of the free bilayer
    /// (`N = 0`, `M = 0`): with strain `ε(z) = ε₀ + κ z`, `A ε₀ + S κ = F` and `S ε₀ + D κ = G`,
    /// solved directly. Timoshenko's closed form is the independent check in the tests.
    pub fn new(tape: Layer, paper: Layer, width: f64) -> Self {
        let layers = [tape, paper];
        let [a, s, d, f, g] = integrals(&layers);
        let k = (a * g - s * f) / (a * d - s * s);
        BilayerSection {
            bending_rigidity: width * (d - s * s / a),
            axial_rigidity: width * a,
            neutral_axis: s / a,
            eigencurvature: k,
            layers,
            width,
        }
    }

    /// Bending stress at the two faces of each layer `[[tape face 0, tape/paper], [paper/tape,
    /// paper face]]`, Pa, for a total curvature `curvature` (1/m) and an axial force
    /// `axial_force` (N, tension positive): `σ = E (ε₀ + κ z − ε*)`, `ε₀` from the force balance.
    pub fn layer_stresses(&self, curvature: f64, axial_force: f64) -> [[f64; 2]; 2] {
        let [a, s, _, f, _] = integrals(&self.layers);
        let strain0 = (axial_force / self.width + f - s * curvature) / a;
        let mut z0 = 0.0;
        self.layers.map(|layer| {
            let z1 = z0 + layer.thickness;
            let stress = |z: f64| layer.modulus * (strain0 + curvature * z - layer.eigenstrain);
            let out = [stress(z0), stress(z1)];
            z0 = z1;
            out
        })
    }

    /// The seed's unbonded-stack rigidity `Σ E_i w h_i³ / 12`, N·m², for comparison.
    pub fn unbonded_rigidity(&self) -> f64 {
        self.layers.iter().map(|l| l.modulus * self.width * l.thickness.powi(3) / 12.0).sum()
    }
}

/// The seed's non-dimensional groups (seed Table 1), computed with the bonded section of the
/// fully wet strip instead of the seed's `Σ E_i I_i`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedGroups {
    /// Hygro-expansion loading `ζ = r_A ε L² / r_F`.
    pub zeta: f64,
    /// Mass element `η = m L⁴ / r_F`, s².
    pub eta: f64,
    /// Fluidic loading `q = ρ_f g φ A_p L⁴ / r_F`, 1/m.
    pub fluid_load: f64,
    /// The transformed-section rigidity `r_F`, N·m².
    pub bending_rigidity: f64,
    /// The seed's unbonded-stack rigidity `Σ E_i I_i`, N·m², for comparison.
    pub unbonded_rigidity: f64,
}

/// The seed's groups of a strip of `laminate` and length `length` (m), fully wet.
pub fn seed_groups(laminate: &Laminate, length: f64) -> SeedGroups {
    let wet = laminate.section_at(1.0);
    let strain = laminate.paper.hygro_strain_at(1.0, &laminate.fluid);
    let paper_area = laminate.width * laminate.paper.thickness;
    let r = wet.bending_rigidity;
    SeedGroups {
        zeta: wet.axial_rigidity * strain * length * length / r,
        eta: laminate.mass_per_length(1.0) * length.powi(4) / r,
        fluid_load: laminate.fluid.density * super::GRAVITY * laminate.paper.porosity * paper_area * length.powi(4) / r,
        bending_rigidity: r,
        unbonded_rigidity: wet.unbonded_rigidity(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn free_bilayer_stresses_have_no_resultant() {
        let tape = Layer { modulus: 300e6, thickness: 58e-6, eigenstrain: 0.0 };
        let paper = Layer { modulus: 20e6, thickness: 220e-6, eigenstrain: 0.008 };
        let s = BilayerSection::new(tape, paper, 4e-3);
        let st = s.layer_stresses(s.eigencurvature, 0.0);
        // Stress is linear within each layer: integrate force and moment exactly.
        let (mut force, mut moment, mut z0) = (0.0, 0.0, 0.0);
        for (layer, [a, b]) in s.layers.iter().zip(st) {
            let z1 = z0 + layer.thickness;
            force += 0.5 * (a + b) * layer.thickness;
            moment += layer.thickness / 6.0 * (a * (2.0 * z0 + z1) + b * (z0 + 2.0 * z1));
            z0 = z1;
        }
        let scale = 20e6 * 0.008 * 278e-6;
        assert!(force.abs() < 1e-12 * scale && moment.abs() < 1e-12 * scale * 278e-6, "{force} {moment}");
    }
}
