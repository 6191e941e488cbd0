//! Range rules for design and catalog values: each rule rejects values with no physical
//! meaning. Bounds are wide (a strip of a nanometre to a kilometre) and exist so that no value
//! a solver cannot represent in floating point gets through.

use super::error::fmt_value;

/// An interval a value must lie in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rule {
    /// Lower bound.
    pub min: f64,
    /// Whether the lower bound itself is excluded.
    pub min_open: bool,
    /// Upper bound (may be infinite; infinity itself is never accepted).
    pub max: f64,
    /// Whether the upper bound itself is excluded.
    pub max_open: bool,
    /// Why the bounds are what they are, appended to the message when set.
    pub why: &'static str,
}

const fn rule(min: f64, min_open: bool, max: f64, max_open: bool, why: &'static str) -> Rule {
    Rule { min, min_open, max, max_open, why }
}

impl Rule {
    /// Whether `x` satisfies the rule.
    pub fn accepts(&self, x: f64) -> bool {
        x.is_finite()
            && (if self.min_open { x > self.min } else { x >= self.min })
            && (if self.max_open { x < self.max } else { x <= self.max })
    }

    /// The error message for `x`: a non-positive value of a positive quantity is told so
    /// plainly (with the interval after it), anything else gets the interval.
    pub fn message(&self, x: f64) -> String {
        let positive = self.min > 0.0 || (self.min == 0.0 && self.min_open);
        let bounds = self.description();
        if positive && (x.is_nan() || x <= 0.0) && bounds != "must be positive and finite" {
            format!("must be positive and finite, but is {} (it {bounds})", fmt_value(x))
        } else {
            format!("{bounds}, but is {}", fmt_value(x))
        }
    }

    /// What the value must be, as an error reads it.
    pub fn description(&self) -> String {
        let text = if self.min == 0.0 && self.min_open && self.max == f64::INFINITY {
            "must be positive and finite".to_string()
        } else if self.min == 0.0 && !self.min_open && self.max == f64::INFINITY {
            "must be zero or positive, and finite".to_string()
        } else if self.min == f64::NEG_INFINITY && self.max == f64::INFINITY {
            "must be finite".to_string()
        } else {
            format!(
                "must lie in {}{}, {}{}",
                if self.min_open { "(" } else { "[" },
                fmt_value(self.min),
                fmt_value(self.max),
                if self.max_open { ")" } else { "]" }
            )
        };
        if self.why.is_empty() {
            text
        } else {
            format!("{text} ({})", self.why)
        }
    }
}

/// Factors with no natural scale: `0 < x < ∞`.
pub const POSITIVE: Rule = rule(0.0, true, f64::INFINITY, true, "");
/// Factors that may vanish: `0 ≤ x < ∞`.
pub const NON_NEGATIVE: Rule = rule(0.0, false, f64::INFINITY, true, "");
/// Any finite number.
pub const FINITE: Rule = rule(f64::NEG_INFINITY, true, f64::INFINITY, true, "");
/// Porosity: `0 < x < 1`.
pub const FRACTION: Rule = rule(0.0, true, 1.0, true, "");
/// Hygro strain: `0 ≤ x < 0.5` (paper swells; beyond 50 % it is not paper).
pub const STRAIN: Rule = rule(0.0, false, 0.5, true, "");
/// Contact angle in degrees: a liquid that wicks wets the paper.
pub const CONTACT_ANGLE: Rule = rule(0.0, false, 90.0, true, "a liquid with a larger angle does not wick");
/// Path incline in degrees.
pub const INCLINE: Rule = rule(-90.0, false, 90.0, false, "");
/// Damping ratio (underdamped modal damping).
pub const DAMPING: Rule = rule(0.0, false, 1.0, true, "");
/// Over-relaxation factor.
pub const RELAXATION: Rule = rule(0.0, true, 2.0, true, "");
/// A fraction of a cell.
pub const CELL_FRACTION: Rule = rule(0.0, true, 1.0, false, "");
/// A relative tolerance.
pub const TOLERANCE: Rule = rule(0.0, true, 1.0, true, "");
/// Lengths and widths in mm: a nanometre to a kilometre.
pub const LENGTH_MM: Rule = rule(1e-6, false, 1e6, false, "a nanometre to a kilometre");
/// Delay-channel lengths in mm: zero (no channel) to a kilometre.
pub const CHANNEL_LENGTH_MM: Rule = rule(0.0, false, 1e6, false, "zero means no channel");
/// An error budget: a relative error in (0, 1).
pub const BUDGET: Rule = rule(0.0, true, 1.0, true, "");
/// Layer thicknesses in µm: a nanometre to ten centimetres.
pub const THICKNESS_UM: Rule = rule(1e-3, false, 1e5, false, "a nanometre to ten centimetres");
/// Young's moduli in MPa: a pascal to a petapascal.
pub const MODULUS_MPA: Rule = rule(1e-6, false, 1e9, false, "");
/// Densities in kg/m³.
pub const DENSITY: Rule = rule(1e-3, false, 1e5, false, "");
/// Basis weights in g/m².
pub const BASIS_WEIGHT: Rule = rule(1e-3, false, 1e6, false, "");
/// Viscosities in mPa·s.
pub const VISCOSITY_MPA_S: Rule = rule(1e-6, false, 1e12, false, "");
/// Surface tensions in mN/m.
pub const SURFACE_TENSION: Rule = rule(1e-6, false, 1e5, false, "");
/// Lucas–Washburn coefficients in mm²/s.
pub const WASHBURN: Rule = rule(1e-12, false, 1e9, false, "");
/// Permeabilities in m².
pub const PERMEABILITY: Rule = rule(1e-25, false, 1e-3, false, "");
/// The exponent of the hygro-strain law.
pub const EXPONENT: Rule = rule(0.0, true, 100.0, false, "");
/// Times in s: a nanosecond to thirty years.
pub const TIME_S: Rule = rule(1e-9, false, 1e9, false, "a nanosecond to thirty years");
/// Pressures in Pa (gauge): up to a gigapascal either way.
pub const PRESSURE_PA: Rule = rule(-1e9, false, 1e9, false, "");
/// Forces in N.
pub const FORCE_N: Rule = rule(-1e9, false, 1e9, false, "");
/// A swelling factor relative to water.
pub const SWELLING: Rule = rule(0.0, false, 100.0, false, "");
/// The scale of the fluid-conveying term.
pub const SCALE: Rule = rule(0.0, false, 1e12, false, "");

/// Evaporation, µm/s of liquid per exposed area (still air evaporates about 0.06).
pub const EVAPORATION_UM_PER_S: Rule = rule(0.0, false, 1e3, false, "");
/// Relative humidity, a fraction (0.5 for 50 %).
pub const HUMIDITY: Rule = rule(0.0, false, 1.0, false, "a fraction: 0.5 for 50 %");
/// Air and liquid temperature, °C (liquid water, and the range of the vapour-pressure fit).
pub const TEMPERATURE_C: Rule = rule(-40.0, false, 100.0, false, "the range of Buck's vapour-pressure fit");
