//! The one table of numeric design keys: each key's name (with its unit), the factor that
//! takes it to SI, and the range rule it must satisfy. The catalog's entries, the design
//! resolver and the materials listing all read their keys from here, so they cannot drift
//! apart.
//!
//! It also holds the one grammar of dotted design keys (`feed.channel[0].length_mm`), which
//! sweeps, `bmac size` and the key catalog all parse with.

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
pub const OTHER: [(&str, Key, Option<f64>); 20] = [
    ("strip", key("length_mm", 1e-3, rules::LENGTH_MM), None),
    ("strip", key("width_mm", 1e-3, rules::LENGTH_MM), None),
    ("strip", key("incline_deg", std::f64::consts::PI / 180.0, rules::INCLINE), None),
    ("feed", key("inlet_pressure_pa", 1.0, rules::PRESSURE_PA), Some(0.0)),
    ("valve", key("gap_mm", 1e-3, rules::LENGTH_MM), None),
    ("environment", key("path_incline_deg", std::f64::consts::PI / 180.0, rules::INCLINE), Some(0.0)),
    ("environment", key("evaporation_um_per_s", 1e-6, rules::EVAPORATION_UM_PER_S), Some(0.0)),
    ("environment", key("relative_humidity", 1.0, rules::HUMIDITY), None),
    ("environment", key("temperature_c", 1.0, rules::TEMPERATURE_C), None),
    ("solver", key("t_end_s", 1.0, rules::TIME_S), Some(300.0)),
    ("solver", key("damping_ratio", 1.0, rules::DAMPING), Some(0.05)),
    ("solver", key("omega", 1.0, rules::RELAXATION), Some(1.0)),
    ("solver", key("divergence_tolerance", 1.0, rules::TOLERANCE), Some(1e-12)),
    ("solver", key("max_cell_fraction", 1.0, rules::CELL_FRACTION), Some(0.125)),
    ("solver", key("max_step_s", 1.0, rules::TIME_S), Some(f64::INFINITY)),
    ("solver", key("error_budget", 1.0, rules::BUDGET), Some(1e-3)),
    ("solver", key("max_work", 1.0, rules::POSITIVE), Some(crate::sim::budget::DEFAULT_MAX_WORK)),
    ("load", key("axial_tension_n", 1.0, rules::FORCE_N), Some(0.0)),
    ("sample", key("volume_ul", 1e-9, rules::POSITIVE), Some(f64::INFINITY)),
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

/// `feed.channel[3].length_mm` → `(3, "length_mm")`.
pub fn channel_key(key: &str) -> Option<(usize, &str)> {
    let rest = key.strip_prefix("feed.channel[")?;
    let (index, name) = rest.split_once("].")?;
    Some((index.parse().ok()?, name))
}

/// Why a text is not a dotted design key.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum KeySyntaxError {
    /// Nothing was given.
    #[error("the key is empty; give a dotted design key like `strip.length_mm`")]
    Empty,
    /// The text breaks the grammar.
    #[error("`{0}` is not a dotted design key (like `strip.length_mm` or `feed.channel[0].length_mm`)")]
    Malformed(String),
}

/// Keys whose values are names: the string-valued keys of the design schema.
const NAME_KEYS: [&str; 8] = [
    "paper.grade",
    "tape.kind",
    "fluid.kind",
    "feed.side",
    "feed.channel[].grade",
    "environment.gravity",
    "solver.fidelity",
    "solver.beam_mode",
];

/// Whether the design key `key` (canonical dotted form) takes names.
pub fn is_name_key(key: &str) -> bool {
    let mut pattern = String::with_capacity(key.len());
    let mut in_index = false;
    for c in key.chars() {
        match c {
            '[' => {
                in_index = true;
                pattern.push('[');
            }
            ']' => {
                in_index = false;
                pattern.push(']');
            }
            _ if in_index => {}
            _ => pattern.push(c),
        }
    }
    NAME_KEYS.contains(&pattern.as_str())
}

/// `feed.channel[0].length_mm` → `["feed", "channel", "0", "length_mm"]`.
pub fn key_segments(key: &str) -> Vec<String> {
    let mut out = Vec::new();
    for part in key.split('.') {
        match part.split_once('[') {
            Some((name, rest)) => {
                out.push(name.to_string());
                for index in rest.split('[') {
                    out.push(index.trim_end_matches(']').to_string());
                }
            }
            None => out.push(part.to_string()),
        }
    }
    out
}

/// Check the syntax of a dotted key and return its canonical form (indices without leading
/// zeros). Segments are names of letters, digits, `_` and `-` starting with a letter, each
/// optionally followed by `[n]`.
pub fn canonical_key(key: &str) -> Result<String, KeySyntaxError> {
    let bad = || KeySyntaxError::Malformed(key.to_string());
    if key.is_empty() {
        return Err(KeySyntaxError::Empty);
    }
    let mut out = String::with_capacity(key.len());
    for (n, part) in key.split('.').enumerate() {
        let (name, indices) = match part.find('[') {
            Some(at) => (&part[..at], &part[at..]),
            None => (part, ""),
        };
        let mut chars = name.chars();
        let starts_with_letter = chars.next().is_some_and(|c| c.is_ascii_alphabetic());
        if !starts_with_letter || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
            return Err(bad());
        }
        if n > 0 {
            out.push('.');
        }
        out.push_str(name);
        let mut rest = indices;
        while !rest.is_empty() {
            let Some(close) = rest.find(']') else { return Err(bad()) };
            let digits = rest.get(1..close).ok_or_else(bad)?;
            if !rest.starts_with('[') || digits.is_empty() || !digits.chars().all(|c| c.is_ascii_digit()) {
                return Err(bad());
            }
            let index: usize = digits.parse().map_err(|_| bad())?;
            out.push_str(&format!("[{index}]"));
            rest = &rest[close + 1..];
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dotted_keys() {
        assert_eq!(canonical_key("feed.channel[00].length_mm").unwrap(), "feed.channel[0].length_mm");
        assert_eq!(key_segments("feed.channel[2].length_mm"), ["feed", "channel", "2", "length_mm"]);
        for bad in ["", "strip.", ".x", "a..b", "feed.channel[].x", "feed.channel[a]", "x[1", "9lives", "a b"] {
            assert!(canonical_key(bad).is_err(), "{bad:?} accepted");
        }
        assert!(is_name_key("feed.channel[3].grade"));
        assert!(is_name_key("paper.grade"));
        assert!(!is_name_key("paper.thickness_um"));
        assert!(!is_name_key("feed.channel[0].length_mm"));
    }

    #[test]
    fn channel_keys() {
        assert_eq!(channel_key("feed.channel[3].length_mm"), Some((3, "length_mm")));
        assert_eq!(channel_key("strip.length_mm"), None);
        assert_eq!(channel_key("feed.channel[x].length_mm"), None);
    }
}
