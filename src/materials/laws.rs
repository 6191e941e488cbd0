//! Wet-paper material laws (seed eqs. 9–10).

/// Hygro-expansion strain of paper at liquid fraction `a` (seed eq. 9):
/// `ε_h = ε_max · a^A`, dimensionless. `a` is clamped to `[0, 1]`.
pub fn hygro_strain(strain_max: f64, exponent: f64, saturation: f64) -> f64 {
    let a = saturation.clamp(0.0, 1.0);
    if a == 0.0 {
        0.0
    } else {
        strain_max * a.powf(exponent)
    }
}

/// Paper Young's modulus at liquid fraction `a` (seed eq. 10): `E_p = E_dry · e^{−B a}`, Pa.
pub fn paper_modulus(modulus_dry: f64, softening_b: f64, saturation: f64) -> f64 {
    modulus_dry * (-softening_b * saturation.clamp(0.0, 1.0)).exp()
}

/// The softening exponent `B = ln(E_dry / E_wet)` that makes seed eq. 10 pass through the
/// wet modulus at `a = 1`. Dimensionless, `≥ 0` when `E_wet ≤ E_dry`.
pub fn softening_exponent(modulus_dry: f64, modulus_wet: f64) -> f64 {
    (modulus_dry / modulus_wet).ln()
}

/// A Washburn coefficient `washburn` measured with `fluid`, converted to water at 20 °C (the
/// catalog's reference liquid): divided by the fluid's Washburn factor.
pub fn washburn_in_water(washburn: f64, fluid: &super::Fluid) -> f64 {
    washburn / fluid.washburn_factor()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modulus_law_hits_both_ends() {
        let b = softening_exponent(286e6, 20e6);
        assert!((paper_modulus(286e6, b, 0.0) - 286e6).abs() < 1e-6);
        assert!((paper_modulus(286e6, b, 1.0) - 20e6).abs() < 1e-6);
    }

    #[test]
    fn strain_law_is_power_of_saturation() {
        assert_eq!(hygro_strain(0.008, 1.0, 0.0), 0.0);
        assert!((hygro_strain(0.008, 2.0, 0.5) - 0.002).abs() < 1e-15);
        assert!((hygro_strain(0.008, 1.0, 1.0) - 0.008).abs() < 1e-15);
    }
}
