//! Bonded bilayer cross-section: paper laminated to tape.
//!
//! The section is a transformed (modulus-weighted) section about its neutral axis, not the
//! unbonded-stack sum `Σ E_i I_i` of the seed's Table 1 (brief, section 3).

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
}

impl BilayerSection {
    /// Section of tape (bottom) and paper (top), with the eigenstrain of each layer.
    ///
    /// The eigencurvature follows from the force and moment balance of the free bilayer
    /// (`N = 0`, `M = 0`): a two-by-two system in the reference-axis strain and the curvature,
    /// solved here directly. [`crate::analytic::timoshenko_curvature`] is the independent
    /// closed form it is tested against.
    pub fn new(tape: Layer, paper: Layer, width: f64) -> Self {
        // Layer bounds from the tape face.
        let layers = [(tape, 0.0, tape.thickness), (paper, tape.thickness, tape.thickness + paper.thickness)];
        // Stiffness integrals about z = 0: A = ∫E, S = ∫E z, D = ∫E z², and the eigenstrain
        // resultants F = ∫E ε*, G = ∫E ε* z, all per unit width.
        let (mut a, mut s, mut d, mut f, mut g) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (layer, z0, z1) in layers {
            let e = layer.modulus;
            a += e * (z1 - z0);
            s += e * (z1 * z1 - z0 * z0) / 2.0;
            d += e * (z1.powi(3) - z0.powi(3)) / 3.0;
            f += e * layer.eigenstrain * (z1 - z0);
            g += e * layer.eigenstrain * (z1 * z1 - z0 * z0) / 2.0;
        }
        // Strain ε(z) = ε0 + k z with k > 0 lengthening the paper face (toward-tape bending).
        // N = A ε0 + S k − F = 0, M = S ε0 + D k − G = 0.
        let det = a * d - s * s;
        let k = (a * g - s * f) / det;
        let neutral_axis = s / a;
        let bending_rigidity = width * (d - s * s / a);
        BilayerSection { bending_rigidity, axial_rigidity: width * a, neutral_axis, eigencurvature: k }
    }
}
