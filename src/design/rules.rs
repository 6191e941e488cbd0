//! Range rules for design and catalog values: each rule rejects values with no physical meaning.

/// A named predicate on a number.
#[derive(Debug, Clone, Copy)]
pub struct Rule {
    /// What the value must be, as it reads in an error ("must be positive and finite").
    pub description: &'static str,
    /// The test itself.
    pub accepts: fn(f64) -> bool,
}

/// Lengths, thicknesses, moduli, densities, viscosities: `0 < x < ∞`.
pub const POSITIVE: Rule = Rule { description: "must be positive and finite", accepts: |x| x.is_finite() && x > 0.0 };
/// Factors that may vanish: `0 ≤ x < ∞`.
pub const NON_NEGATIVE: Rule =
    Rule { description: "must be zero or positive, and finite", accepts: |x| x.is_finite() && x >= 0.0 };
/// Porosity: `0 < x < 1`.
pub const FRACTION: Rule =
    Rule { description: "must lie strictly between 0 and 1", accepts: |x| x.is_finite() && x > 0.0 && x < 1.0 };
/// Hygro strain: `0 ≤ x < 0.5` (paper swells; beyond 50 % it is not paper).
pub const STRAIN: Rule =
    Rule { description: "must lie in [0, 0.5)", accepts: |x| x.is_finite() && (0.0..0.5).contains(&x) };
/// Contact angle in degrees: a liquid that wicks wets the paper, `0 ≤ θ < 90`.
pub const CONTACT_ANGLE: Rule = Rule {
    description: "must lie in [0, 90) degrees (a liquid with a larger angle does not wick)",
    accepts: |x| x.is_finite() && (0.0..90.0).contains(&x),
};
/// Any finite number.
pub const FINITE: Rule = Rule { description: "must be finite", accepts: |x| x.is_finite() };
/// Path incline in degrees: `−90 ≤ α ≤ 90`.
pub const INCLINE: Rule =
    Rule { description: "must lie in [-90, 90] degrees", accepts: |x| x.is_finite() && (-90.0..=90.0).contains(&x) };
/// Damping ratio: `0 ≤ ζ < 1` (underdamped modal damping).
pub const DAMPING: Rule =
    Rule { description: "must lie in [0, 1)", accepts: |x| x.is_finite() && (0.0..1.0).contains(&x) };
/// Over-relaxation factor: `0 < ω < 2`.
pub const RELAXATION: Rule =
    Rule { description: "must lie strictly between 0 and 2", accepts: |x| x.is_finite() && x > 0.0 && x < 2.0 };
/// A fraction of a cell: `0 < x ≤ 1`.
pub const CELL_FRACTION: Rule =
    Rule { description: "must lie in (0, 1]", accepts: |x| x.is_finite() && x > 0.0 && x <= 1.0 };
/// A relative tolerance: `0 < x < 1`.
pub const TOLERANCE: Rule =
    Rule { description: "must lie strictly between 0 and 1", accepts: |x| x.is_finite() && x > 0.0 && x < 1.0 };
