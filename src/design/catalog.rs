//! The materials catalog: paper grades, tapes and fluids, each value with its source.
//!
//! The built-in catalog is `data/catalog.toml`, compiled into the binary. A user catalog in the
//! same format adds entries (and replaces built-in ones of the same name).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::error::{DesignError, SourceFile};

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
        for (name, e) in &self.paper {
            for (key, v) in [
                ("thickness_um", &e.thickness_um),
                ("basis_weight_g_m2", &e.basis_weight_g_m2),
                ("modulus_dry_mpa", &e.modulus_dry_mpa),
                ("modulus_wet_mpa", &e.modulus_wet_mpa),
                ("hygro_strain_exponent", &e.hygro_strain_exponent),
                ("washburn_mm2_per_s", &e.washburn_mm2_per_s),
                ("permeability_m2", &e.permeability_m2),
            ] {
                file.check(&["paper", name, key, "value"], v.value, super::rules::POSITIVE)?;
            }
            file.check(&["paper", name, "porosity", "value"], e.porosity.value, super::rules::FRACTION)?;
            file.check(&["paper", name, "hygro_strain_max", "value"], e.hygro_strain_max.value, super::rules::STRAIN)?;
        }
        for (name, e) in &self.tape {
            for (key, v) in [
                ("thickness_um", &e.thickness_um),
                ("modulus_mpa", &e.modulus_mpa),
                ("density_kg_m3", &e.density_kg_m3),
            ] {
                file.check(&["tape", name, key, "value"], v.value, super::rules::POSITIVE)?;
            }
        }
        for (name, e) in &self.fluid {
            for (key, v) in [
                ("density_kg_m3", &e.density_kg_m3),
                ("viscosity_mpa_s", &e.viscosity_mpa_s),
                ("surface_tension_mn_m", &e.surface_tension_mn_m),
            ] {
                file.check(&["fluid", name, key, "value"], v.value, super::rules::POSITIVE)?;
            }
            file.check(
                &["fluid", name, "contact_angle_deg", "value"],
                e.contact_angle_deg.value,
                super::rules::CONTACT_ANGLE,
            )?;
            file.check(
                &["fluid", name, "swelling_factor", "value"],
                e.swelling_factor.value,
                super::rules::NON_NEGATIVE,
            )?;
        }
        Ok(())
    }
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
