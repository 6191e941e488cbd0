//! The materials catalog: paper grades, tapes and fluids, each value with its source.
//!
//! The built-in catalog is `data/catalog.toml`, compiled into the binary. A user catalog in the
//! same format adds entries (and replaces built-in ones of the same name).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::error::{DesignError, SourceFile};
use super::keys;
use super::rules::Rule;

/// The built-in catalog text.
pub const BUILTIN_CATALOG: &str = include_str!("../../data/catalog.toml");

/// How much a catalog value can be trusted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Quality {
    /// A published measurement of this material.
    Measured,
    /// A handbook or datasheet value.
    Typical,
    /// No published value; a stated assumption.
    Estimate,
}

impl Quality {
    /// Lower-case name as written in the catalog.
    pub fn as_str(self) -> &'static str {
        match self {
            Quality::Measured => "measured",
            Quality::Typical => "typical",
            Quality::Estimate => "estimate",
        }
    }
}

/// One catalog value with its provenance. The unit is in the key that holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sourced {
    /// The value, in the unit its key names.
    pub value: f64,
    /// Measured, typical or estimate.
    pub quality: Quality,
    /// Where the value comes from.
    pub source: String,
}

/// A paper grade. Units in the key names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperEntry {
    pub description: String,
    pub thickness_um: Sourced,
    pub basis_weight_g_m2: Sourced,
    pub porosity: Sourced,
    pub modulus_dry_mpa: Sourced,
    pub modulus_wet_mpa: Sourced,
    pub hygro_strain_max: Sourced,
    pub hygro_strain_exponent: Sourced,
    pub washburn_mm2_per_s: Sourced,
    pub permeability_m2: Sourced,
    /// The wet strip's modal damping ratio, the default of `[solver] damping_ratio` for a
    /// design of this grade (optional in a user catalog: 0.05 otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<Sourced>,
}

/// A tape. Units in the key names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TapeEntry {
    pub description: String,
    pub thickness_um: Sourced,
    pub modulus_mpa: Sourced,
    pub density_kg_m3: Sourced,
}

/// A fluid. Units in the key names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidEntry {
    pub description: String,
    pub density_kg_m3: Sourced,
    pub viscosity_mpa_s: Sourced,
    pub surface_tension_mn_m: Sourced,
    pub contact_angle_deg: Sourced,
    pub swelling_factor: Sourced,
}

/// The whole catalog.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Catalog {
    #[serde(default)]
    pub paper: BTreeMap<String, PaperEntry>,
    #[serde(default)]
    pub tape: BTreeMap<String, TapeEntry>,
    #[serde(default)]
    pub fluid: BTreeMap<String, FluidEntry>,
}

impl Catalog {
    /// The built-in catalog.
    pub fn builtin() -> Catalog {
        // The built-in file is checked by a unit test; a parse failure here is a build defect.
        Catalog::parse(&SourceFile::new("<built-in catalog>", BUILTIN_CATALOG.to_string()))
            .unwrap_or_else(|e| panic!("built-in catalog is invalid: {e}"))
    }

    /// Parse catalog text, reporting errors against `file`.
    pub fn parse(file: &SourceFile) -> Result<Catalog, DesignError> {
        let catalog: Catalog = toml::from_str(&file.text).map_err(|e| file.toml_error(&e))?;
        catalog.validate(file)?;
        Ok(catalog)
    }

    /// The built-in catalog extended by the user catalog at `path`.
    pub fn with_user_file(path: &Path) -> Result<Catalog, DesignError> {
        let file = SourceFile::read(path)?;
        let user = Catalog::parse(&file)?;
        let mut catalog = Catalog::builtin();
        catalog.paper.extend(user.paper);
        catalog.tape.extend(user.tape);
        catalog.fluid.extend(user.fluid);
        Ok(catalog)
    }

    fn validate(&self, file: &SourceFile) -> Result<(), DesignError> {
        for (section, entries) in self.sections() {
            for (name, _, properties) in entries {
                for (key, v, rule) in properties {
                    file.check(&[section, name, key, "value"], v.value, rule)?;
                }
            }
        }
        for (name, e) in &self.paper {
            if e.modulus_wet_mpa.value > e.modulus_dry_mpa.value {
                return Err(file.error(
                    &["paper", name, "modulus_wet_mpa", "value"],
                    format!(
                        "the wet modulus must not exceed the dry one, but {} > {}",
                        e.modulus_wet_mpa.value, e.modulus_dry_mpa.value
                    ),
                    None,
                ));
            }
        }
        Ok(())
    }
}

/// One catalog property: key (with unit), value, and the rule it must satisfy.
pub type Property<'a> = (&'static str, &'a Sourced, Rule);

/// One catalog entry: name, description, properties.
pub type EntryView<'a> = (&'a str, &'a str, Vec<Property<'a>>);

impl Catalog {
    /// The three sections ("paper", "tape", "fluid") with their entries, in name order.
    pub fn sections(&self) -> [(&'static str, Vec<EntryView<'_>>); 3] {
        [
            ("paper", self.paper.iter().map(|(n, e)| (n.as_str(), e.description.as_str(), e.properties())).collect()),
            ("tape", self.tape.iter().map(|(n, e)| (n.as_str(), e.description.as_str(), e.properties())).collect()),
            ("fluid", self.fluid.iter().map(|(n, e)| (n.as_str(), e.description.as_str(), e.properties())).collect()),
        ]
    }
}

impl PaperEntry {
    /// The values in the order of the key table [`keys::PAPER`].
    pub fn values(&self) -> [&Sourced; 9] {
        [
            &self.thickness_um,
            &self.basis_weight_g_m2,
            &self.porosity,
            &self.modulus_dry_mpa,
            &self.modulus_wet_mpa,
            &self.hygro_strain_max,
            &self.hygro_strain_exponent,
            &self.washburn_mm2_per_s,
            &self.permeability_m2,
        ]
    }

    /// Every property with its key and rule (the damping ratio last, where given).
    pub fn properties(&self) -> Vec<Property<'_>> {
        let mut out = with_keys(&keys::PAPER, &self.values());
        if let Some(d) = &self.damping_ratio {
            out.push(("damping_ratio", d, super::rules::DAMPING));
        }
        out
    }
}

impl TapeEntry {
    /// The values in the order of the key table [`keys::TAPE`].
    pub fn values(&self) -> [&Sourced; 3] {
        [&self.thickness_um, &self.modulus_mpa, &self.density_kg_m3]
    }

    /// Every property with its key and rule.
    pub fn properties(&self) -> Vec<Property<'_>> {
        with_keys(&keys::TAPE, &self.values())
    }
}

impl FluidEntry {
    /// The values in the order of the key table [`keys::FLUID`].
    pub fn values(&self) -> [&Sourced; 5] {
        [
            &self.density_kg_m3,
            &self.viscosity_mpa_s,
            &self.surface_tension_mn_m,
            &self.contact_angle_deg,
            &self.swelling_factor,
        ]
    }

    /// Every property with its key and rule.
    pub fn properties(&self) -> Vec<Property<'_>> {
        with_keys(&keys::FLUID, &self.values())
    }
}

fn with_keys<'a>(table: &[keys::Key], values: &[&'a Sourced]) -> Vec<Property<'a>> {
    table.iter().zip(values).map(|(k, v)| (k.name, *v, k.rule)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_catalog_has_required_entries() {
        let c = Catalog::builtin();
        for p in ["whatman-41", "whatman-1", "whatman-4", "whatman-42", "chr-1", "3mm-chr"] {
            assert!(c.paper.contains_key(p), "{p}");
        }
        assert!(c.tape.contains_key("scotch-magic-810"));
        for f in ["water-20c", "water-25c", "water-37c", "pbs-20c", "pbs-tween20", "plasma-37c", "ethanol-20c"] {
            assert!(c.fluid.contains_key(f), "{f}");
        }
        assert_eq!(c.paper["whatman-41"].washburn_mm2_per_s.value, 8.344);
    }
}
