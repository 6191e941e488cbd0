//! Values the hard rules accept but no real B-MaC valve has: warnings (`implausible-value`),
//! not errors. Each names the key, its value, the range real valves use, and the likely slip
//! when the value times or over a thousand lands in that range (a unit off by 10³: metres or
//! micrometres typed as millimetres).
//!
//! The ranges, in file units: strip length 2–100 mm, width 0.5–30 mm, paper thickness
//! 50–1000 µm, tape thickness 10–500 µm, gap 0.05 mm up to the strip's length, each delay
//! channel up to 300 mm, and the paper's Lucas–Washburn coefficient ψ 0.1–100 mm²/s. The
//! checks read the resolved inputs (SI), so a sweep case costs a few comparisons.

use super::inputs::DesignInputs;
use crate::sim::Warning;

/// The warning's code (a contract: results and the README name it).
pub const CODE: &str = "implausible-value";

/// One checked value: its dotted key, value and typical range, in the key's unit.
#[derive(Debug, Clone, PartialEq)]
struct Checked {
    key: String,
    value: f64,
    range: (f64, f64),
    /// The range as a reader sees it, e.g. `2-100 mm`.
    range_text: String,
    /// The units a thousand times larger and smaller than the key's (`m`, `um` for `mm`).
    units: (&'static str, &'static str),
}

impl Checked {
    fn plausible(&self) -> bool {
        !outside(self.value, self.range)
    }
}

/// A key of fixed typical range: its value in file units from the inputs, the range, its unit
/// and the units a thousand times larger and smaller.
struct Typical {
    key: &'static str,
    value: fn(&DesignInputs) -> f64,
    range: (f64, f64),
    unit: &'static str,
    units: (&'static str, &'static str),
}

const MM: (&str, &str) = ("m", "um");
const UM: (&str, &str) = ("mm", "nm");

const FIXED: [Typical; 5] = [
    Typical { key: "strip.length_mm", value: |i| i.strip_length * 1e3, range: (2.0, 100.0), unit: "mm", units: MM },
    Typical { key: "strip.width_mm", value: |i| i.width * 1e3, range: (0.5, 30.0), unit: "mm", units: MM },
    Typical {
        key: "paper.thickness_um",
        value: |i| i.paper.thickness * 1e6,
        range: (50.0, 1000.0),
        unit: "um",
        units: UM,
    },
    Typical {
        key: "tape.thickness_um",
        value: |i| i.tape.thickness * 1e6,
        range: (10.0, 500.0),
        unit: "um",
        units: UM,
    },
    Typical {
        key: "paper.washburn_mm2_per_s",
        value: |i| i.paper.washburn_water * 1e6,
        range: (0.1, 100.0),
        unit: "mm2/s",
        units: ("", ""),
    },
];

/// Typical channel lengths, mm.
const CHANNEL_MM: (f64, f64) = (0.0, 300.0);
/// The smallest typical gap, mm (the largest is the strip's length).
const GAP_MIN_MM: f64 = 0.05;

/// `[lo, hi]` in `unit`, as the warning prints it.
fn span(lo: f64, hi: f64, unit: &str) -> String {
    format!("{}-{} {unit}", short(lo), short(hi))
}

/// Each checked value of `inputs` (file units) and its typical range, until `each` says stop;
/// `make` builds the full description only when `each` asks for it, so that sweeps count
/// without allocating. Whether `each` stopped.
fn checked(inputs: &DesignInputs, mut each: impl FnMut(&dyn Fn() -> Checked, f64, (f64, f64)) -> bool) -> bool {
    for t in &FIXED {
        let value = (t.value)(inputs);
        let make = || Checked {
            key: t.key.into(),
            value,
            range: t.range,
            range_text: span(t.range.0, t.range.1, t.unit),
            units: t.units,
        };
        if each(&make, value, t.range) {
            return true;
        }
    }
    let (length, gap) = (inputs.strip_length * 1e3, inputs.gap * 1e3);
    let make = || Checked {
        key: "valve.gap_mm".into(),
        value: gap,
        range: (GAP_MIN_MM, length),
        range_text: format!("{GAP_MIN_MM} mm up to the strip's length ({} mm)", short(length)),
        units: MM,
    };
    if each(&make, gap, (GAP_MIN_MM, length)) {
        return true;
    }
    inputs.channels.iter().enumerate().any(|(i, c)| {
        let value = c.length * 1e3;
        let make = || Checked {
            key: format!("feed.channel[{i}].length_mm"),
            value,
            range: CHANNEL_MM,
            range_text: span(CHANNEL_MM.0, CHANNEL_MM.1, "mm"),
            units: MM,
        };
        each(&make, value, CHANNEL_MM)
    })
}

fn outside(value: f64, (lo, hi): (f64, f64)) -> bool {
    !(value >= lo && value <= hi)
}

/// Whether any value of `inputs` is implausible: a few comparisons, no allocation.
pub fn any(inputs: &DesignInputs) -> bool {
    checked(inputs, |_, value, range| outside(value, range))
}

/// The `implausible-value` warnings of `inputs`, one per implausible value, in key order.
pub fn warnings(inputs: &DesignInputs) -> Vec<Warning> {
    let mut out = Vec::new();
    checked(inputs, |make, value, range| {
        if outside(value, range) {
            out.push(warning(&make()));
        }
        false
    });
    out
}

/// The warning of one implausible value.
fn warning(c: &Checked) -> Warning {
    debug_assert!(!c.plausible());
    let mut message =
        format!("{} = {} is outside the {} that real B-MaC valves use", c.key, short(c.value), c.range_text);
    let unit = c.key.rsplit('_').next().unwrap_or("");
    let scaled = |factor: f64| Checked { value: c.value * factor, ..c.clone() };
    let slip = if scaled(1e3).plausible() {
        Some((1e3, c.units.0))
    } else if scaled(1e-3).plausible() {
        Some((1e-3, c.units.1))
    } else {
        None
    };
    if let Some((factor, typed)) = slip {
        let op = if factor > 1.0 { "x 1000" } else { "/ 1000" };
        message.push_str(&format!(
            "; likely slip: a unit off by 10^3 ({} {op} = {} is in range",
            short(c.value),
            short(c.value * factor)
        ));
        if !typed.is_empty() {
            message.push_str(&format!(": a value in {typed} written as {unit}?"));
        }
        message.push(')');
    }
    Warning { code: CODE, message, estimated_error: None }
}

/// `x` rounded to 12 significant digits, as errors print values: the file's value back from
/// SI (`0.015`, not `0.015000000000000001`; `1000`, and `1e-6` only for extreme magnitudes).
fn short(x: f64) -> String {
    super::error::fmt_value(format!("{x:.11e}").parse().unwrap_or(x))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_gives_the_file_value_back() {
        assert_eq!(short(0.015e-3 * 1e3), "0.015");
        assert_eq!(short(1e-9 * 1e6), "0.001");
        assert_eq!(short(2.0), "2");
        assert_eq!(short(1e3), "1000");
        assert_eq!(short(1e6), "1e6");
    }
}
