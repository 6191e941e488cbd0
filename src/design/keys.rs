//! The one table of numeric design keys: each key's name (with its unit), the factor that
//! takes it to SI, and the range rule it must satisfy. The catalog's entries, the design
//! resolver and the materials listing all read their keys from here, so they cannot drift
//! apart.

use super::rules::{self, Rule};

/// A numeric key: its name in the file, its scale to SI, its rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Key {
    /// Name with unit, e.g. `thickness_um`.
    pub name: &'static str,
    /// Multiply the file value by this for SI.
    pub to_si: f64,
    /// The range rule, on the file value.
    pub rule: Rule,
}

const fn key(name: &'static str, to_si: f64, rule: Rule) -> Key {
    Key { name, to_si, rule }
}

/// `[paper]` properties, in the order of [`crate::materials::Paper::from_si`].
pub const PAPER: [Key; 9] = [
    key("thickness_um", 1e-6, rules::THICKNESS_UM),
    key("basis_weight_g_m2", 1e-3, rules::BASIS_WEIGHT),
    key("porosity", 1.0, rules::FRACTION),
    key("modulus_dry_mpa", 1e6, rules::MODULUS_MPA),
    key("modulus_wet_mpa", 1e6, rules::MODULUS_MPA),
    key("hygro_strain_max", 1.0, rules::STRAIN),
    key("hygro_strain_exponent", 1.0, rules::EXPONENT),
    key("washburn_mm2_per_s", 1e-6, rules::WASHBURN),
    key("permeability_m2", 1.0, rules::PERMEABILITY),
];

/// `[tape]` properties, in the order of [`crate::materials::Tape::from_si`].
pub const TAPE: [Key; 3] = [
    key("thickness_um", 1e-6, rules::THICKNESS_UM),
    key("modulus_mpa", 1e6, rules::MODULUS_MPA),
    key("density_kg_m3", 1.0, rules::DENSITY),
];

/// `[fluid]` properties, in the order of [`crate::materials::Fluid::from_si`].
pub const FLUID: [Key; 5] = [
    key("density_kg_m3", 1.0, rules::DENSITY),
    key("viscosity_mpa_s", 1e-3, rules::VISCOSITY_MPA_S),
    key("surface_tension_mn_m", 1e-3, rules::SURFACE_TENSION),
    key("contact_angle_deg", std::f64::consts::PI / 180.0, rules::CONTACT_ANGLE),
    key("swelling_factor", 1.0, rules::SWELLING),
];

/// The paper properties a channel of another grade takes from its own catalog entry (the
/// wicking ones); the mechanical ones do not matter in a channel.
pub const CHANNEL_PAPER: [usize; 5] = [0, 1, 2, 7, 8];

/// Keys of the other sections: `(section, key)`, with the default where the key may be
/// omitted (`None`: required).
pub const OTHER: [(&str, Key, Option<f64>); 16] = [
    ("strip", key("length_mm", 1e-3, rules::LENGTH_MM), None),
    ("strip", key("width_mm", 1e-3, rules::LENGTH_MM), None),
    ("strip", key("incline_deg", std::f64::consts::PI / 180.0, rules::INCLINE), None),
    ("feed", key("inlet_pressure_pa", 1.0, rules::PRESSURE_PA), Some(0.0)),
    ("valve", key("gap_mm", 1e-3, rules::LENGTH_MM), None),
    ("environment", key("path_incline_deg", std::f64::consts::PI / 180.0, rules::INCLINE), Some(0.0)),
    ("solver", key("t_end_s", 1.0, rules::TIME_S), Some(300.0)),
    ("solver", key("damping_ratio", 1.0, rules::DAMPING), Some(0.05)),
    ("solver", key("omega", 1.0, rules::RELAXATION), Some(1.0)),
    ("solver", key("divergence_tolerance", 1.0, rules::TOLERANCE), Some(1e-12)),
    ("solver", key("max_cell_fraction", 1.0, rules::CELL_FRACTION), Some(0.125)),
    ("solver", key("max_step_s", 1.0, rules::TIME_S), Some(f64::INFINITY)),
    ("solver", key("error_budget", 1.0, rules::BUDGET), Some(1e-3)),
    ("solver", key("max_work", 1.0, rules::POSITIVE), Some(crate::sim::budget::DEFAULT_MAX_WORK)),
    ("load", key("axial_tension_n", 1.0, rules::FORCE_N), Some(0.0)),
    ("load", key("dynamic_pressure_scale", 1.0, rules::SCALE), Some(1.0)),
];

/// The shortest channel that is not zero, mm (the shortest length of the length rule).
pub const CHANNEL_MIN_MM: f64 = 1e-6;

/// `[[feed.channel]]` numeric keys.
pub const CHANNEL: [Key; 3] = [
    key("length_mm", 1e-3, rules::CHANNEL_LENGTH_MM),
    key("width_mm", 1e-3, rules::LENGTH_MM),
    key("incline_deg", std::f64::consts::PI / 180.0, rules::INCLINE),
];

/// The key `name` of `section` among the tables.
pub fn find(section: &str, name: &str) -> Option<Key> {
    let table: &[Key] = match section {
        "paper" => &PAPER,
        "tape" => &TAPE,
        "fluid" => &FLUID,
        "channel" => &CHANNEL,
        _ => return OTHER.iter().find(|(s, k, _)| *s == section && k.name == name).map(|(_, k, _)| *k),
    };
    table.iter().find(|k| k.name == name).copied()
}

/// The default of `[section] name`, if it has one.
pub fn default_of(section: &str, name: &str) -> Option<f64> {
    OTHER.iter().find(|(s, k, _)| *s == section && k.name == name).and_then(|(_, _, d)| *d)
}
