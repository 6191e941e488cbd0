//! Evaporation from the wet paper (docs/model.md, "Evaporation").
//!
//! A wet segment loses `q = e · faces · w` of liquid volume per unit length and time (`e` the
//! liquid volume per unit exposed area and time). Behind a sharp front the paper stays
//! saturated, so the flux falls along the wet path by what evaporates: `dQ/dx = −q(x)`, and
//! Darcy's law from the inlet to the front gives
//!
//! `Q_f R(s) = D(s) − ∫₀ˢ r(x) (C(s) − C(x)) dx`, `C(x) = ∫₀ˣ q`,
//!
//! with `R(s) = ∫₀ˢ r` the resistance and `D(s)` the drive of the level-free path. Inside
//! segment `j`, `u` into it, the evaporation's loss of drive is `K_j + q_j R_j u + r_j q_j u²/2`
//! (`K_j` that of the upstream segments), so the front's drive is the quadratic
//! `c − b u − a u²` and its time a rational integral with a closed form ([`rational_integral`]).
//! For one uniform strip it is `s² = (ψφh/e)(1 − exp(−e t/(φh)))`.

/// `∫₀ᵘ (n₀ + n₁ v + n₂ v²)/(c − b v − a v²) dv` for `a > 0`, `c > 0` and `u` below the
/// positive root of the denominator (the stall); infinite at or past it.
///
/// With the roots `v₁ < 0 < v₂` of `c − b v − a v² = a (v − v₁)(v₂ − v)`, the quadratic part
/// of the numerator divides out (`−n₂/a` per length) and the rest is partial fractions:
/// `∫₀ᵘ (α + β v)/(a (v − v₁)(v₂ − v)) dv =
/// [(α + β v₁) ln(1 + u/|v₁|) − (α + β v₂) ln(1 − u/v₂)] / (a (v₂ − v₁))`.
pub fn rational_integral([n0, n1, n2]: [f64; 3], (c, b, a): (f64, f64, f64), u: f64) -> f64 {
    if u <= 0.0 {
        return 0.0;
    }
    let v2 = positive_root((c, b, a));
    if u >= v2 {
        return f64::INFINITY;
    }
    let v1 = -c / (a * v2);
    let (alpha, beta) = (n0 + n2 * c / a, n1 - n2 * b / a);
    let logs = (alpha + beta * v1) * (u / -v1).ln_1p() - (alpha + beta * v2) * (-u / v2).ln_1p();
    -n2 / a * u + logs / (a * (v2 - v1))
}

/// The positive root of `c − b v − a v²` (`a > 0`): where the drive runs out; 0 when `c ≤ 0`.
pub fn positive_root((c, b, a): (f64, f64, f64)) -> f64 {
    if c <= 0.0 {
        return 0.0;
    }
    2.0 * c / (b + (b * b + 4.0 * a * c).sqrt())
}

/// The evaporation rate of water into still air from Carrier's equation (ASHRAE Handbook —
/// HVAC Applications, ch. "Places of Assembly", natatoriums; W. H. Carrier, 1918):
/// `W = (0.089 + 0.0782 V) (p_w − p_a) / Y` in kg/(m² s), with the vapour pressures in kPa,
/// `Y` the latent heat in kJ/kg and the air speed `V = 0` (still air); `p_w` the saturation
/// pressure at `temperature_c` (Buck 1981), `p_a = RH · p_w` (air at the liquid's temperature)
/// and `Y = 2501 − 2.361 T` kJ/kg. Returns the liquid volume flux `W/ρ`, m/s. At 25 °C and
/// 50 % RH, 5.8e-8 m/s (0.058 µm/s).
pub fn carrier_rate(relative_humidity: f64, temperature_c: f64, density: f64) -> f64 {
    let t = temperature_c;
    let saturation_kpa = 0.61121 * ((18.678 - t / 234.5) * (t / (257.14 + t))).exp();
    let latent_kj_per_kg = 2501.0 - 2.361 * t;
    let mass_flux = 0.089 * saturation_kpa * (1.0 - relative_humidity) / latent_kj_per_kg;
    mass_flux / density
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rational_integral_matches_a_midpoint_sum() {
        let (c, b, a) = (1500.0, 2.0e4, 3.0e6);
        let u = 0.8 * positive_root((c, b, a));
        let n = 200_000;
        let h = u / n as f64;
        let f = |v: f64| (2.0 + 3.0 * v + 5.0 * v * v) / (c - b * v - a * v * v);
        let sum: f64 = (0..n).map(|i| f((i as f64 + 0.5) * h) * h).sum();
        let exact = rational_integral([2.0, 3.0, 5.0], (c, b, a), u);
        // The midpoint rule's error is O(h²): about 1e-10 relative here.
        assert!((sum / exact - 1.0).abs() < 1e-8, "{sum} vs {exact}");
    }

    #[test]
    fn carrier_gives_the_still_air_rate() {
        // 0.089 · 3.169 kPa · 0.5 / 2442 kJ/kg = 5.775e-5 kg/(m² s); / 997 kg/m³.
        let e = carrier_rate(0.5, 25.0, 997.0);
        assert!((e / 5.79e-8 - 1.0).abs() < 3e-3, "{e}");
    }
}
