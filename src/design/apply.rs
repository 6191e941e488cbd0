//! Setting one design key of a resolved design, by its dotted name, without parsing anything:
//! what sweeps and inverse sizing vary. Numbers are checked by the key's rule and converted to
//! SI through the key table; names swap catalog entries, re-resolving only the properties that
//! came from the catalog (a property the base design gives keeps its value).

use super::catalog::{Catalog, Quality, Sourced};
use super::inputs::{DesignInputs, Origin};
use super::keys::{self, channel_key, Key};
use super::resolve::Design;
use super::rules::Rule;
use crate::materials::{Fluid, Paper, Tape};
use crate::sim::{BeamMode, FeedSide, Fidelity, Gravity};

/// A value for a key: a number in the key's unit, or a name.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum KeyValue<'a> {
    /// A number in the key's unit (`mm` for `length_mm`).
    Number(f64),
    /// A catalog entry or a variant.
    Name(&'a str),
}

/// Why a key does not take a value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KeyError {
    /// The base design has no such key.
    #[error("the base design has no key `{0}`")]
    Unknown(String),
    /// The number breaks the key's rule (the rule's own words and the value).
    #[error("{0}")]
    Rule(String),
    /// A channel shorter than the shortest one the flow models resolve.
    #[error("must be zero (no channel) or at least {min} mm, but is {value}")]
    ChannelTooShort {
        /// The shortest channel, mm.
        min: f64,
        /// The value given, mm.
        value: f64,
    },
    /// A cell or node count outside its range, or not whole.
    #[error("must be a whole number in [{lo}, {hi}], but is {value}")]
    Count {
        /// The smallest count.
        lo: usize,
        /// The largest count.
        hi: usize,
        /// The value given.
        value: f64,
    },
    /// A name that is not one of the key's variants.
    #[error("must be one of {allowed}, but is `{value}`")]
    NotAVariant {
        /// The variants, comma-separated.
        allowed: String,
        /// The name given.
        value: String,
    },
    /// A name not in the catalog's section.
    #[error("unknown {section} entry `{name}` in the catalog (see `bmac materials`)")]
    NotInCatalog {
        /// `paper`, `tape` or `fluid`.
        section: String,
        /// The name given.
        name: String,
    },
    /// A name for a numeric key.
    #[error("must be a number, but is `{0}`")]
    NotANumber(String),
    /// A number for a name key.
    #[error("must be a name, but is {0}")]
    NotAName(f64),
    /// The value leaves the wet modulus above the dry one.
    #[error("the wet modulus must not exceed the dry one, but {wet_mpa} > {dry_mpa} MPa")]
    WetAboveDry {
        /// The wet modulus, MPa.
        wet_mpa: f64,
        /// The dry modulus, MPa.
        dry_mpa: f64,
    },
    /// An optional numeric key that the design does not give.
    #[error("`{0}` has no value in this design (an optional key it does not give)")]
    NoValue(String),
    /// A name or count key, which takes no spread.
    #[error("`{0}` is not a numeric property (names and counts take no spread)")]
    NotNumeric(String),
}

/// A key that does not take one value: the key, the value, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{key}` = {value}: {why}")]
pub struct ValueError {
    /// The dotted key.
    pub key: String,
    /// The value, as the sweep or sample gave it.
    pub value: String,
    /// Why the key does not take it.
    pub why: KeyError,
}

/// The keys a sweep can set on a base design.
#[derive(Debug, Clone, Copy)]
pub struct KeyedDesign<'a> {
    /// The base design.
    pub design: &'a Design,
    /// The catalog its names resolve in.
    pub catalog: &'a Catalog,
}

/// Name keys and their allowed variants (catalog names are checked against the catalog).
const VARIANTS: [(&str, &[&str]); 4] = [
    ("feed.side", &["clamp", "tip"]),
    ("environment.gravity", &["none", "toward-tape", "away-from-tape"]),
    ("solver.fidelity", &["auto", "reduced", "full"]),
    ("solver.beam_mode", &["auto", "quasi-static", "dynamic"]),
];

/// What a dotted key addresses.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Target {
    /// A number of a section, or of channel `i`.
    Number(Key, Option<usize>),
    /// `solver.cells` or `solver.beam_nodes`.
    Count(&'static str),
    /// A catalog name: "paper", "tape", "fluid", or a channel's grade.
    Catalog(&'static str, Option<usize>),
    /// A variant of [`VARIANTS`].
    Variant(usize),
}

impl KeyedDesign<'_> {
    fn target(&self, key: &str) -> Option<Target> {
        if let Some((i, name)) = channel_key(key) {
            if i >= self.design.inputs.channels.len() {
                return None;
            }
            return if name == "grade" {
                Some(Target::Catalog("paper", Some(i)))
            } else {
                keys::find("channel", name).map(|k| Target::Number(k, Some(i)))
            };
        }
        match key {
            "paper.grade" => return Some(Target::Catalog("paper", None)),
            "tape.kind" => return Some(Target::Catalog("tape", None)),
            "fluid.kind" => return Some(Target::Catalog("fluid", None)),
            "solver.cells" => return Some(Target::Count("cells")),
            "solver.beam_nodes" => return Some(Target::Count("beam_nodes")),
            _ => {}
        }
        if let Some(i) = VARIANTS.iter().position(|(k, _)| *k == key) {
            return Some(Target::Variant(i));
        }
        let (section, name) = key.split_once('.')?;
        keys::find(section, name).map(|k| Target::Number(k, None))
    }

    /// Every key of this design that can be set.
    pub fn keys(&self) -> Vec<String> {
        let mut out: Vec<String> = ["paper.grade", "tape.kind", "fluid.kind", "solver.cells", "solver.beam_nodes"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        out.extend(VARIANTS.iter().map(|(k, _)| k.to_string()));
        for (section, table) in [("paper", &keys::PAPER[..]), ("tape", &keys::TAPE[..]), ("fluid", &keys::FLUID[..])] {
            out.extend(table.iter().map(|k| format!("{section}.{}", k.name)));
        }
        out.extend(keys::OTHER.iter().map(|(s, k, _)| format!("{s}.{}", k.name)));
        for i in 0..self.design.inputs.channels.len() {
            out.extend(keys::CHANNEL.iter().map(|k| format!("feed.channel[{i}].{}", k.name)));
            out.push(format!("feed.channel[{i}].grade"));
        }
        out
    }

    /// Whether the design has `key`.
    pub fn knows(&self, key: &str) -> bool {
        self.target(key).is_some()
    }

    /// Check `value` for `key`: the key's rule for a number, the catalog or the variants for a
    /// name. The message names the rule and the value.
    pub fn check(&self, key: &str, value: KeyValue) -> Result<(), KeyError> {
        let target = self.target(key).ok_or_else(|| KeyError::Unknown(key.to_string()))?;
        match (target, value) {
            (Target::Number(k, _), KeyValue::Number(v)) => check_rule(k.rule, v, key),
            (Target::Count(_), KeyValue::Number(v)) => check_count(v),
            (Target::Catalog(section, _), KeyValue::Name(n)) => self.catalog_has(section, n),
            (Target::Variant(i), KeyValue::Name(n)) => {
                let allowed = VARIANTS[i].1;
                if allowed.contains(&n) {
                    Ok(())
                } else {
                    Err(KeyError::NotAVariant { allowed: allowed.join(", "), value: n.to_string() })
                }
            }
            (Target::Number(..) | Target::Count(_), KeyValue::Name(n)) => Err(KeyError::NotANumber(n.to_string())),
            (_, KeyValue::Number(v)) => Err(KeyError::NotAName(v)),
        }
    }

    /// The current value of the numeric `key` in `inputs`, in the key's unit, with the key's
    /// rule: what a robustness spread perturbs (the design's own value, or the one its grade,
    /// kind or default supplies).
    pub fn number(&self, inputs: &DesignInputs, key: &str) -> Result<(f64, Rule), KeyError> {
        match self.target(key) {
            None => Err(KeyError::Unknown(key.to_string())),
            Some(Target::Number(k, channel)) => get_number(inputs, key, k, channel)
                .map(|si| (si / k.to_si, k.rule))
                .ok_or_else(|| KeyError::NoValue(key.to_string())),
            Some(_) => Err(KeyError::NotNumeric(key.to_string())),
        }
    }

    fn catalog_has(&self, section: &str, name: &str) -> Result<(), KeyError> {
        let known = match section {
            "paper" => self.catalog.paper.contains_key(name),
            "tape" => self.catalog.tape.contains_key(name),
            _ => self.catalog.fluid.contains_key(name),
        };
        if known {
            Ok(())
        } else {
            Err(KeyError::NotInCatalog { section: section.to_string(), name: name.to_string() })
        }
    }

    /// Set `key` to `value` in `inputs` (a copy of this design's inputs).
    pub fn apply(&self, inputs: &mut DesignInputs, key: &str, value: KeyValue) -> Result<(), KeyError> {
        self.check(key, value)?;
        match (self.target(key).expect("checked"), value) {
            (Target::Number(k, channel), KeyValue::Number(v)) => set_number(inputs, key, k, channel, v * k.to_si),
            (Target::Count(name), KeyValue::Number(v)) => {
                let n = v.round() as usize;
                match name {
                    "cells" => inputs.solver.cells = n,
                    _ => inputs.solver.beam_nodes = Some(n),
                }
            }
            (Target::Catalog(section, channel), KeyValue::Name(n)) => self.swap(inputs, section, channel, n),
            (Target::Variant(i), KeyValue::Name(n)) => set_variant(inputs, i, n),
            _ => unreachable!("checked"),
        }
        if inputs.paper.modulus_wet > inputs.paper.modulus_dry {
            let (wet_mpa, dry_mpa) = (inputs.paper.modulus_wet * 1e-6, inputs.paper.modulus_dry * 1e-6);
            return Err(KeyError::WetAboveDry { wet_mpa, dry_mpa });
        }
        Ok(())
    }

    /// Whether `[section] key` of the base came from the catalog (and so follows a swap).
    fn came_from_catalog(&self, section: &str, key: &str) -> bool {
        let dotted = format!("{section}.{key}");
        self.design.resolved.iter().any(|v| v.key == dotted && matches!(v.origin, Origin::Catalog { .. }))
    }

    /// The SI values of `table` from `entry`, keeping the base's own values where it gave them.
    fn swapped<const N: usize>(
        &self,
        section: &str,
        table: &[Key; N],
        entry: [&Sourced; N],
        current: [f64; N],
    ) -> [f64; N] {
        let mut out = current;
        for i in 0..N {
            if self.came_from_catalog(section, table[i].name) {
                out[i] = entry[i].value * table[i].to_si;
            }
        }
        out
    }

    fn swap(&self, inputs: &mut DesignInputs, section: &str, channel: Option<usize>, name: &str) {
        let c = self.catalog;
        let estimate = |name: &str| c.paper[name].permeability_m2.quality == Quality::Estimate;
        match (section, channel) {
            ("paper", Some(i)) => {
                let (values, mut si) = (c.paper[name].values(), inputs.paper.to_si());
                for k in keys::CHANNEL_PAPER {
                    si[k] = values[k].value * keys::PAPER[k].to_si;
                }
                inputs.channels[i].paper = Some(Paper::from_si(si));
                let flags = &mut inputs.estimated_permeability.channels;
                flags.resize(inputs.channels.len(), false);
                flags[i] = estimate(name);
            }
            ("paper", None) => {
                let si = self.swapped("paper", &keys::PAPER, c.paper[name].values(), inputs.paper.to_si());
                inputs.paper = Paper::from_si(si);
                if self.came_from_catalog("paper", "permeability_m2") {
                    inputs.estimated_permeability.strip = estimate(name);
                }
            }
            ("tape", _) => {
                inputs.tape =
                    Tape::from_si(self.swapped("tape", &keys::TAPE, c.tape[name].values(), inputs.tape.to_si()))
            }
            _ => {
                let si = self.swapped("fluid", &keys::FLUID, c.fluid[name].values(), inputs.fluid.to_si());
                inputs.fluid = Fluid::from_si(si);
            }
        }
    }
}

fn check_rule(rule: Rule, v: f64, key: &str) -> Result<(), KeyError> {
    if !rule.accepts(v) {
        return Err(KeyError::Rule(rule.message(v)));
    }
    if key.ends_with("].length_mm") && v > 0.0 && v < keys::CHANNEL_MIN_MM {
        return Err(KeyError::ChannelTooShort { min: keys::CHANNEL_MIN_MM, value: v });
    }
    Ok(())
}

fn check_count(v: f64) -> Result<(), KeyError> {
    let (lo, hi) = super::inputs::CELLS_RANGE;
    if v.fract() == 0.0 && v >= lo as f64 && v <= hi as f64 {
        Ok(())
    } else {
        Err(KeyError::Count { lo, hi, value: v })
    }
}

fn set_number(inputs: &mut DesignInputs, key: &str, k: Key, channel: Option<usize>, si: f64) {
    if let Some(i) = channel {
        let c = &mut inputs.channels[i];
        match k.name {
            "length_mm" => c.length = si,
            "width_mm" => c.width = si,
            _ => c.incline = Some(si),
        }
        return;
    }
    let (section, name) = key.split_once('.').expect("a dotted key");
    let index = |table: &[Key]| table.iter().position(|t| t.name == name).expect("a key of the table");
    match section {
        "paper" => {
            let mut v = inputs.paper.to_si();
            v[index(&keys::PAPER)] = si;
            inputs.paper = Paper::from_si(v);
            // A permeability the sweep or the sample sets is not the catalog's estimate.
            if name == "permeability_m2" {
                inputs.estimated_permeability.strip = false;
            }
        }
        "tape" => {
            let mut v = inputs.tape.to_si();
            v[index(&keys::TAPE)] = si;
            inputs.tape = Tape::from_si(v);
        }
        "fluid" => {
            let mut v = inputs.fluid.to_si();
            v[index(&keys::FLUID)] = si;
            inputs.fluid = Fluid::from_si(v);
        }
        _ => set_other(inputs, name, si),
    }
}

/// The SI value [`set_number`] would set, if the design has one.
fn get_number(inputs: &DesignInputs, key: &str, k: Key, channel: Option<usize>) -> Option<f64> {
    if let Some(i) = channel {
        let c = &inputs.channels[i];
        return match k.name {
            "length_mm" => Some(c.length),
            "width_mm" => Some(c.width),
            _ => c.incline,
        };
    }
    let (section, name) = key.split_once('.')?;
    let index = |table: &[Key]| table.iter().position(|t| t.name == name);
    match section {
        "paper" => Some(inputs.paper.to_si()[index(&keys::PAPER)?]),
        "tape" => Some(inputs.tape.to_si()[index(&keys::TAPE)?]),
        "fluid" => Some(inputs.fluid.to_si()[index(&keys::FLUID)?]),
        _ => get_other(inputs, name),
    }
}

fn get_other(inputs: &DesignInputs, name: &str) -> Option<f64> {
    let s = &inputs.solver;
    Some(match name {
        "length_mm" => inputs.strip_length,
        "width_mm" => inputs.width,
        "incline_deg" => return inputs.strip_incline,
        "inlet_pressure_pa" => inputs.inlet_pressure,
        "gap_mm" => inputs.gap,
        "path_incline_deg" => inputs.path_incline,
        "t_end_s" => s.t_end,
        "damping_ratio" => s.damping_ratio,
        "omega" => s.hsmac.omega,
        "divergence_tolerance" => s.hsmac.divergence_tolerance,
        "max_cell_fraction" => s.hsmac.max_cell_fraction,
        "max_step_s" => s.hsmac.max_step,
        "error_budget" => s.error_budget,
        "max_work" => s.max_work,
        "axial_tension_n" => inputs.axial_tension,
        _ => inputs.dynamic_pressure_scale,
    })
}

fn set_other(inputs: &mut DesignInputs, name: &str, si: f64) {
    let s = &mut inputs.solver;
    match name {
        "length_mm" => inputs.strip_length = si,
        "width_mm" => inputs.width = si,
        "incline_deg" => inputs.strip_incline = Some(si),
        "inlet_pressure_pa" => inputs.inlet_pressure = si,
        "gap_mm" => inputs.gap = si,
        "path_incline_deg" => inputs.path_incline = si,
        "t_end_s" => s.t_end = si,
        "damping_ratio" => s.damping_ratio = si,
        "omega" => s.hsmac.omega = si,
        "divergence_tolerance" => s.hsmac.divergence_tolerance = si,
        "max_cell_fraction" => s.hsmac.max_cell_fraction = si,
        "max_step_s" => s.hsmac.max_step = si,
        "error_budget" => s.error_budget = si,
        "max_work" => s.max_work = si,
        "axial_tension_n" => inputs.axial_tension = si,
        _ => inputs.dynamic_pressure_scale = si,
    }
}

fn set_variant(inputs: &mut DesignInputs, i: usize, name: &str) {
    match (i, name) {
        (0, "clamp") => inputs.feed_side = FeedSide::Clamp,
        (0, _) => inputs.feed_side = FeedSide::Tip,
        (1, "none") => inputs.gravity = Gravity::None,
        (1, "toward-tape") => inputs.gravity = Gravity::TowardTape,
        (1, _) => inputs.gravity = Gravity::AwayFromTape,
        (2, "auto") => inputs.solver.fidelity = Fidelity::Auto,
        (2, "reduced") => inputs.solver.fidelity = Fidelity::Reduced,
        (2, _) => inputs.solver.fidelity = Fidelity::Full,
        (_, "auto") => inputs.solver.beam_mode = BeamMode::Auto,
        (_, "quasi-static") => inputs.solver.beam_mode = BeamMode::QuasiStatic,
        _ => inputs.solver.beam_mode = BeamMode::Dynamic,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::{parse, SourceFile};

    fn seed() -> Design {
        let text = include_str!("../../designs/seed-bmac.toml");
        parse(&SourceFile::new("seed.toml", text.into()), &Catalog::builtin()).unwrap()
    }

    #[test]
    fn applying_keys_equals_writing_them_in_the_file() {
        let catalog = Catalog::builtin();
        let design = seed();
        let keyed = KeyedDesign { design: &design, catalog: &catalog };
        let mut inputs = design.inputs.clone();
        keyed.apply(&mut inputs, "strip.length_mm", KeyValue::Number(15.0)).unwrap();
        keyed.apply(&mut inputs, "paper.grade", KeyValue::Name("whatman-1")).unwrap();
        keyed.apply(&mut inputs, "feed.side", KeyValue::Name("tip")).unwrap();
        keyed.apply(&mut inputs, "paper.hygro_strain_max", KeyValue::Number(0.006)).unwrap();
        let text = include_str!("../../designs/seed-bmac.toml")
            .replace("length_mm = 20.0", "length_mm = 15.0")
            .replace("grade = \"whatman-41\"", "grade = \"whatman-1\"\nhygro_strain_max = 0.006")
            .replace("side = \"clamp\"", "side = \"tip\"");
        let written = parse(&SourceFile::new("x.toml", text), &catalog).unwrap();
        assert_eq!(inputs.spec(), written.spec);
        assert!(keyed.check("strip.length_mm", KeyValue::Number(-1.0)).unwrap_err().to_string().contains("but is -1"));
        assert!(!keyed.knows("feed.channel[0].length_mm"));
        assert!(keyed.check("paper.grade", KeyValue::Name("whatman-99")).is_err());
        // Every numeric key reads back what applying it wrote.
        for key in keyed.keys() {
            let Ok((v, _)) = keyed.number(&inputs, &key) else { continue };
            let mut copy = inputs.clone();
            if keyed.apply(&mut copy, &key, KeyValue::Number(v)).is_err() {
                continue; // a default outside the rule's finite range (max_step_s = inf)
            }
            assert_eq!(keyed.number(&copy, &key).unwrap().0, v, "{key}");
        }
        assert_eq!(keyed.number(&inputs, "paper.grade"), Err(KeyError::NotNumeric("paper.grade".into())));
        assert_eq!(keyed.number(&inputs, "strip.incline_deg"), Err(KeyError::NoValue("strip.incline_deg".into())));
        assert!(keyed.number(&inputs, "paper.washburn_mm2_per_s").is_ok());
    }
}
