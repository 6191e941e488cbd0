//! The first bending frequency of a strip with piecewise properties, by the Rayleigh quotient
//! `ω² = ∫ EI φ''² ds / ∫ m φ² ds` with the first mode shape of the uniform cantilever,
//! `φ = cosh βs − cos βs − σ (sinh βs − sin βs)`, `βL = 1.8751`. For a uniform strip the
//! quotient is exact; for a partly wet one it is an upper bound within a few percent (the
//! mode of the stiffer dry part is close to the uniform one). The dynamic beam takes its step
//! from it, so the step follows the fastest first mode present as the strip wets.

use super::profile::StripProfile;

/// `βL` of the first cantilever mode.
pub const BETA_L: f64 = 1.875_104_068_711_961;

/// The first bending frequency of `profile`, rad/s.
pub fn first_frequency(profile: &StripProfile) -> f64 {
    let length = profile.length();
    if let [p] = profile.pieces.as_slice() {
        // Uniform: the quotient with the exact mode is `(βL)² √(EI / (m L⁴))`.
        return BETA_L * BETA_L * (p.rigidity / (p.mass * length.powi(4))).sqrt();
    }
    let beta = BETA_L / length;
    let sigma = (BETA_L.cosh() + BETA_L.cos()) / (BETA_L.sinh() + BETA_L.sin());
    let shape = |s: f64| {
        let b = beta * s;
        (
            b.cosh() - b.cos() - sigma * (b.sinh() - b.sin()),
            beta * beta * (b.cosh() + b.cos() - sigma * (b.sinh() + b.sin())),
        )
    };
    // Gauss–Legendre, 5 points, on up to 16 sub-intervals of each piece (smooth integrands).
    const X: [f64; 5] =
        [0.0, -0.538_469_310_105_683, 0.538_469_310_105_683, -0.906_179_845_938_664, 0.906_179_845_938_664];
    const W: [f64; 5] = [
        0.568_888_888_888_889,
        0.478_628_670_499_366,
        0.478_628_670_499_366,
        0.236_926_885_056_189,
        0.236_926_885_056_189,
    ];
    let (mut stiffness, mut mass, mut start) = (0.0, 0.0, 0.0);
    for p in &profile.pieces {
        let parts = ((16.0 * p.length / length).ceil() as usize).max(1);
        let h = p.length / parts as f64;
        for k in 0..parts {
            let mid = start + (k as f64 + 0.5) * h;
            for (x, w) in X.iter().zip(W) {
                let (phi, curvature) = shape(mid + 0.5 * h * x);
                stiffness += 0.5 * h * w * p.rigidity * curvature * curvature;
                mass += 0.5 * h * w * p.mass * phi * phi;
            }
        }
        start += p.length;
    }
    (stiffness / mass).sqrt()
}

/// The first bending period of `profile`, s.
pub fn first_period(profile: &StripProfile) -> f64 {
    2.0 * std::f64::consts::PI / first_frequency(profile)
}
