//! Closed-form reference solutions and published reference data, shared by tests and
//! benchmarks. Nothing here calls the solvers.

/// Timoshenko's bimetal curvature (Timoshenko 1925) for a free bilayer whose layer 1 has a
/// mismatch strain `delta_strain` relative to layer 2, 1/m:
///
/// `κ = 6 Δε (1+m)² / (h [3 (1+m)² + (1 + m n)(m² + 1/(m n))])`, `m = h1/h2`, `n = E1/E2`,
/// `h = h1 + h2`.
pub fn timoshenko_curvature(
    modulus_1: f64,
    thickness_1: f64,
    modulus_2: f64,
    thickness_2: f64,
    delta_strain: f64,
) -> f64 {
    let m = thickness_1 / thickness_2;
    let n = modulus_1 / modulus_2;
    let h = thickness_1 + thickness_2;
    6.0 * delta_strain * (1.0 + m).powi(2) / (h * (3.0 * (1.0 + m).powi(2) + (1.0 + m * n) * (m * m + 1.0 / (m * n))))
}

/// Lucas–Washburn front on a uniform strip, `l = √(ψ t)`, m.
pub fn washburn_front(washburn: f64, time: f64) -> f64 {
    (washburn * time.max(0.0)).sqrt()
}

/// Time for the front to reach `s` on a path of one paper whose width steps from `width_1`
/// (first `length_1` metres) to `width_2` (brief, section 2):
/// `t = s²/ψ` for `s ≤ ℓ₁`, else `ℓ₁²/ψ + (2/ψ)(ℓ₁ (w₂/w₁) d + d²/2)` with `d = s − ℓ₁`.
pub fn two_width_time(washburn: f64, length_1: f64, width_1: f64, width_2: f64, s: f64) -> f64 {
    if s <= length_1 {
        s * s / washburn
    } else {
        let d = s - length_1;
        length_1 * length_1 / washburn + 2.0 / washburn * (length_1 * width_2 / width_1 * d + 0.5 * d * d)
    }
}

/// Travel of the end of a circular arc of radius `radius` and length `length`, `R (1 − cos(l/R))`, m.
pub fn arc_travel(radius: f64, length: f64) -> f64 {
    radius * (1.0 - (length / radius).cos())
}

/// Tip travel of a strip of length `strip_length` wetted over `wetted` from the clamp: an arc
/// then a tangent straight part, `R (1 − cos(l/R)) + (L − l) sin(l/R)`, m.
pub fn clamp_fed_tip_travel(radius: f64, strip_length: f64, wetted: f64) -> f64 {
    arc_travel(radius, wetted) + (strip_length - wetted) * (wetted / radius).sin()
}

/// Small-rotation travel of an arc end, `l² / 2R`, m.
pub fn small_rotation_travel(radius: f64, length: f64) -> f64 {
    length * length / (2.0 * radius)
}

/// Root-mean-square difference between `model(l_mm)` (mm, positive toward the tape) and the
/// magnitude of seed Table 3's deflections, mm.
pub fn table3_rms(mut model: impl FnMut(f64) -> f64) -> f64 {
    let table = crate::calibrate::data::seed_table3();
    let sum: f64 = table.iter().map(|&(l, w)| (model(l) - (-w)).powi(2)).sum();
    (sum / table.len() as f64).sqrt()
}

/// Front position with flow inertia: Bosanquet's momentum balance of the liquid column of a
/// uniform strip, `(ρ/φ) d(l u)/dt = P − μ l u / k`, `dl/dt = u / φ` (`u` the Darcy velocity,
/// `u/φ` the liquid's), from `l(0) = l0`, `u(0) = 0`; for `l0 → 0` its solution is
/// `l² = ψ (t − τ (1 − e^{−t/τ}))`, `τ = ρ k / (μ φ)`.
///
/// Integrated by classical RK4 with `steps` equal steps to `time` in `(y = l u, l)`; returns
/// `l(time)`, m.
#[allow(clippy::too_many_arguments)]
pub fn inertial_front(
    density: f64,
    viscosity: f64,
    permeability: f64,
    porosity: f64,
    drive: f64,
    l0: f64,
    time: f64,
    steps: usize,
) -> f64 {
    let rhs = |y: f64, l: f64| (porosity * (drive - viscosity * y / permeability) / density, y / (l * porosity));
    let h = time / steps as f64;
    let (mut y, mut l) = (0.0, l0);
    for _ in 0..steps {
        let (a1, b1) = rhs(y, l);
        let (a2, b2) = rhs(y + 0.5 * h * a1, l + 0.5 * h * b1);
        let (a3, b3) = rhs(y + 0.5 * h * a2, l + 0.5 * h * b2);
        let (a4, b4) = rhs(y + h * a3, l + h * b3);
        y += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        l += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
    }
    l
}

/// Bosanquet's front for a column started at zero length, `l = √(ψ (t − τ (1 − e^{−t/τ})))`, m.
pub fn bosanquet_front(washburn: f64, tau: f64, time: f64) -> f64 {
    (washburn * (time - tau * (1.0 - (-time / tau).exp()))).max(0.0).sqrt()
}

/// Tip deflection of a cantilever under a uniform load `q`, `q L⁴ / 8EI`, m.
pub fn cantilever_uniform_load(load: f64, length: f64, rigidity: f64) -> f64 {
    load * length.powi(4) / (8.0 * rigidity)
}

/// Tip deflection of a cantilever under a tip force `F`, `F L³ / 3EI`, m.
pub fn cantilever_tip_load(force: f64, length: f64, rigidity: f64) -> f64 {
    force * length.powi(3) / (3.0 * rigidity)
}

/// Small-rotation tip deflection of a cantilever wetted over `wetted` from the clamp, with
/// eigencurvature `κ` there: `κ l²/2 + κ l (L − l)`, m.
pub fn clamp_fed_small_rotation_tip(curvature: f64, length: f64, wetted: f64) -> f64 {
    curvature * wetted * wetted / 2.0 + curvature * wetted * (length - wetted)
}

/// Tip deflection of a beam-column cantilever under a tip force `F` and an axial tension `N`
/// (`N > 0`) or compression (`N < 0`, below buckling), m:
/// tension `(F/N)(L − tanh(kL)/k)`, compression `(F/|N|)(tan(kL)/k − L)`, `k = √(|N|/EI)`.
pub fn beam_column_tip_load(force: f64, tension: f64, length: f64, rigidity: f64) -> f64 {
    if tension == 0.0 {
        return cantilever_tip_load(force, length, rigidity);
    }
    let k = (tension.abs() / rigidity).sqrt();
    if tension > 0.0 {
        force / tension * (length - (k * length).tanh() / k)
    } else {
        force / tension.abs() * ((k * length).tan() / k - length)
    }
}

/// Euler buckling load of a uniform cantilever under a dead axial load, `π² EI / (4 L²)`, N.
pub fn cantilever_buckling_load(length: f64, rigidity: f64) -> f64 {
    std::f64::consts::PI.powi(2) * rigidity / (4.0 * length * length)
}

/// First bending frequency of a uniform cantilever, `1.8751² √(EI / (m L⁴))`, rad/s.
pub fn cantilever_first_frequency(rigidity: f64, mass_per_length: f64, length: f64) -> f64 {
    1.875_104_068_711_961_f64.powi(2) * (rigidity / (mass_per_length * length.powi(4))).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brief_reference_values() {
        let k = timoshenko_curvature(20e6, 220e-6, 300e6, 58e-6, 0.008);
        assert!((k - 43.16).abs() < 0.05, "{k}");
        let r = 1e3 / k;
        assert!((table3_rms(|l| arc_travel(r, l)) - 0.08).abs() < 0.01);
        assert!((table3_rms(|l| small_rotation_travel(r, l)) - 0.16).abs() < 0.02);
        assert!(table3_rms(|l| clamp_fed_tip_travel(r, 20.0, l)) > 1.0);
    }
}
