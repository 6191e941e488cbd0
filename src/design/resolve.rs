//! From a parsed design file and the catalog to a [`ValveSpec`] in SI units, recording where
//! every value came from.

use std::path::Path;

use serde::Serialize;

use super::catalog::{Catalog, Sourced};
use super::error::{fmt_value, nearest, DesignError, SourceFile};
use super::rules::{self, Rule};
use super::schema::{self, BeamModeKey, DesignFile, FeedSideKey, FidelityKey, GravityKey};
use crate::flow::hsmac::HsmacSettings;
use crate::flow::{FeedPath, PathSegment};
use crate::materials::{Fluid, Laminate, Paper, Tape, WickingMedium};
use crate::sim::{BeamMode, FeedSide, Fidelity, Gravity, ValveSpec};

/// Smallest and largest `[solver] cells`.
pub const CELLS_RANGE: (usize, usize) = (4, 200_000);

/// Where a resolved value came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Origin {
    /// Written in the design file, at this line.
    Design { line: usize },
    /// The default of the key.
    Default,
    /// A catalog entry.
    Catalog { entry: String, quality: String, source: String },
}

impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Origin::Design { line } => write!(f, "design file, line {line}"),
            Origin::Default => write!(f, "default"),
            Origin::Catalog { entry, quality, source } => write!(f, "catalog {entry} ({quality}: {source})"),
        }
    }
}

/// One resolved value in design units, with its origin.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResolvedValue {
    /// Dotted key, e.g. `paper.thickness_um`.
    pub key: String,
    /// Value in the key's unit.
    pub value: f64,
    /// Where it came from.
    pub origin: Origin,
}

/// A validated design: its name, the solver inputs, and the provenance of every value.
#[derive(Debug, Clone)]
pub struct Design {
    /// The design's name.
    pub name: String,
    /// Solver inputs, SI.
    pub spec: ValveSpec,
    /// Every numeric value as resolved, in design units.
    pub resolved: Vec<ResolvedValue>,
    /// Catalog names used: (section, name).
    pub catalog_entries: Vec<(String, String)>,
}

/// Read, parse and validate the design at `path`.
pub fn load(path: &Path, catalog: &Catalog) -> Result<Design, DesignError> {
    parse(&SourceFile::read(path)?, catalog)
}

/// Parse and validate a design file's text.
pub fn parse(file: &SourceFile, catalog: &Catalog) -> Result<Design, DesignError> {
    check_version(file)?;
    let raw: DesignFile = toml::from_str(&file.text).map_err(|e| file.toml_error(&e))?;
    Resolver { file, catalog, resolved: Vec::new(), entries: Vec::new() }.design(&raw)
}

fn check_version(file: &SourceFile) -> Result<(), DesignError> {
    let Ok(doc) = file.text.parse::<toml::Table>() else { return Ok(()) };
    match doc.get("schema_version") {
        Some(toml::Value::Integer(v)) if *v != i64::from(schema::SCHEMA_VERSION) => Err(file.error(
            &["schema_version"],
            format!("unsupported schema version {v}; this bmac reads version {}", schema::SCHEMA_VERSION),
            Some("set `schema_version = 1`".into()),
        )),
        _ => Ok(()),
    }
}

struct Resolver<'a> {
    file: &'a SourceFile,
    catalog: &'a Catalog,
    resolved: Vec<ResolvedValue>,
    entries: Vec<(String, String)>,
}

impl Resolver<'_> {
    fn line_of(&self, path: &[&str]) -> usize {
        self.file.value_span(path).map(|s| self.file.text[..s.start].matches('\n').count() + 1).unwrap_or(0)
    }

    /// A value written in the design file, checked by `rule`.
    fn given(&mut self, path: &[&str], value: f64, rule: Rule) -> Result<f64, DesignError> {
        self.file.check(path, value, rule)?;
        let line = self.line_of(path);
        self.resolved.push(ResolvedValue { key: super::error::dotted(path), value, origin: Origin::Design { line } });
        Ok(value)
    }

    /// A value from the design if given, else from the catalog entry, else the default.
    fn pick(
        &mut self,
        path: &[&str],
        given: Option<f64>,
        catalog: Option<(&str, &Sourced)>,
        default: Option<f64>,
        rule: Rule,
    ) -> Result<f64, DesignError> {
        if let Some(v) = given {
            return self.given(path, v, rule);
        }
        let key = super::error::dotted(path);
        let (value, origin) = match (catalog, default) {
            (Some((entry, s)), _) => (
                s.value,
                Origin::Catalog {
                    entry: entry.to_string(),
                    quality: s.quality.as_str().into(),
                    source: s.source.clone(),
                },
            ),
            (None, Some(d)) => (d, Origin::Default),
            (None, None) => {
                let section = path[0];
                let kind = if section == "paper" { "grade" } else { "kind" };
                return Err(self.file.error(
                    path,
                    format!("missing key `{key}`: without a catalog `{kind}`, [{section}] must give every property"),
                    Some(format!("add `{kind} = \"...\"` (see `bmac materials`) or `{}`", path[path.len() - 1])),
                ));
            }
        };
        self.resolved.push(ResolvedValue { key, value, origin });
        Ok(value)
    }

    fn lookup<'c, T>(
        &mut self,
        section: &str,
        key: &str,
        name: &str,
        table: &'c std::collections::BTreeMap<String, T>,
        path: &[&str],
    ) -> Result<&'c T, DesignError> {
        match table.get(name) {
            Some(entry) => {
                self.entries.push((section.to_string(), name.to_string()));
                Ok(entry)
            }
            None => {
                let help = match nearest(name, table.keys().map(String::as_str)) {
                    Some(best) => format!("did you mean `{best}`? (`bmac materials` lists the catalog)"),
                    None => {
                        format!("known {section} entries: {}", table.keys().cloned().collect::<Vec<_>>().join(", "))
                    }
                };
                Err(self.file.error(path, format!("unknown {section} {key} `{name}` in the catalog"), Some(help)))
            }
        }
    }

    fn paper(&mut self, raw: &schema::PaperSection) -> Result<Paper, DesignError> {
        let catalog = self.catalog;
        let entry = match &raw.grade {
            Some(g) => Some((g.as_str(), self.lookup("paper", "grade", g, &catalog.paper, &["paper", "grade"])?)),
            None => None,
        };
        let c = |f: fn(&super::catalog::PaperEntry) -> &Sourced| entry.map(|(n, e)| (n, f(e)));
        let paper = Paper {
            thickness: 1e-6
                * self.pick(
                    &["paper", "thickness_um"],
                    raw.thickness_um,
                    c(|e| &e.thickness_um),
                    None,
                    rules::THICKNESS_UM,
                )?,
            basis_weight: 1e-3
                * self.pick(
                    &["paper", "basis_weight_g_m2"],
                    raw.basis_weight_g_m2,
                    c(|e| &e.basis_weight_g_m2),
                    None,
                    rules::BASIS_WEIGHT,
                )?,
            porosity: self.pick(&["paper", "porosity"], raw.porosity, c(|e| &e.porosity), None, rules::FRACTION)?,
            modulus_dry: 1e6
                * self.pick(
                    &["paper", "modulus_dry_mpa"],
                    raw.modulus_dry_mpa,
                    c(|e| &e.modulus_dry_mpa),
                    None,
                    rules::MODULUS_MPA,
                )?,
            modulus_wet: 1e6
                * self.pick(
                    &["paper", "modulus_wet_mpa"],
                    raw.modulus_wet_mpa,
                    c(|e| &e.modulus_wet_mpa),
                    None,
                    rules::MODULUS_MPA,
                )?,
            hygro_strain_max: self.pick(
                &["paper", "hygro_strain_max"],
                raw.hygro_strain_max,
                c(|e| &e.hygro_strain_max),
                None,
                rules::STRAIN,
            )?,
            hygro_strain_exponent: self.pick(
                &["paper", "hygro_strain_exponent"],
                raw.hygro_strain_exponent,
                c(|e| &e.hygro_strain_exponent),
                None,
                rules::EXPONENT,
            )?,
            washburn_water: 1e-6
                * self.pick(
                    &["paper", "washburn_mm2_per_s"],
                    raw.washburn_mm2_per_s,
                    c(|e| &e.washburn_mm2_per_s),
                    None,
                    rules::WASHBURN,
                )?,
            permeability: self.pick(
                &["paper", "permeability_m2"],
                raw.permeability_m2,
                c(|e| &e.permeability_m2),
                None,
                rules::PERMEABILITY,
            )?,
        };
        if paper.modulus_wet > paper.modulus_dry {
            let key = if raw.modulus_wet_mpa.is_some() || raw.modulus_dry_mpa.is_none() {
                "modulus_wet_mpa"
            } else {
                "modulus_dry_mpa"
            };
            return Err(self.file.error(
                &["paper", key],
                format!(
                    "the wet modulus must not exceed the dry one (paper softens when wet), but modulus_wet_mpa = {} > modulus_dry_mpa = {}",
                    fmt_value(paper.modulus_wet * 1e-6),
                    fmt_value(paper.modulus_dry * 1e-6)
                ),
                None,
            ));
        }
        Ok(paper)
    }

    fn tape(&mut self, raw: &schema::TapeSection) -> Result<Tape, DesignError> {
        let catalog = self.catalog;
        let entry = match &raw.kind {
            Some(k) => Some((k.as_str(), self.lookup("tape", "kind", k, &catalog.tape, &["tape", "kind"])?)),
            None => None,
        };
        let c = |f: fn(&super::catalog::TapeEntry) -> &Sourced| entry.map(|(n, e)| (n, f(e)));
        Ok(Tape {
            thickness: 1e-6
                * self.pick(
                    &["tape", "thickness_um"],
                    raw.thickness_um,
                    c(|e| &e.thickness_um),
                    None,
                    rules::THICKNESS_UM,
                )?,
            modulus: 1e6
                * self.pick(
                    &["tape", "modulus_mpa"],
                    raw.modulus_mpa,
                    c(|e| &e.modulus_mpa),
                    None,
                    rules::MODULUS_MPA,
                )?,
            density: self.pick(
                &["tape", "density_kg_m3"],
                raw.density_kg_m3,
                c(|e| &e.density_kg_m3),
                None,
                rules::DENSITY,
            )?,
        })
    }

    fn fluid(&mut self, raw: &schema::FluidSection) -> Result<Fluid, DesignError> {
        let catalog = self.catalog;
        let entry = match &raw.kind {
            Some(k) => Some((k.as_str(), self.lookup("fluid", "kind", k, &catalog.fluid, &["fluid", "kind"])?)),
            None => None,
        };
        let c = |f: fn(&super::catalog::FluidEntry) -> &Sourced| entry.map(|(n, e)| (n, f(e)));
        Ok(Fluid {
            density: self.pick(
                &["fluid", "density_kg_m3"],
                raw.density_kg_m3,
                c(|e| &e.density_kg_m3),
                None,
                rules::DENSITY,
            )?,
            viscosity: 1e-3
                * self.pick(
                    &["fluid", "viscosity_mpa_s"],
                    raw.viscosity_mpa_s,
                    c(|e| &e.viscosity_mpa_s),
                    None,
                    rules::VISCOSITY_MPA_S,
                )?,
            surface_tension: 1e-3
                * self.pick(
                    &["fluid", "surface_tension_mn_m"],
                    raw.surface_tension_mn_m,
                    c(|e| &e.surface_tension_mn_m),
                    None,
                    rules::SURFACE_TENSION,
                )?,
            contact_angle: self
                .pick(
                    &["fluid", "contact_angle_deg"],
                    raw.contact_angle_deg,
                    c(|e| &e.contact_angle_deg),
                    Some(0.0),
                    rules::CONTACT_ANGLE,
                )?
                .to_radians(),
            swelling_factor: self.pick(
                &["fluid", "swelling_factor"],
                raw.swelling_factor,
                c(|e| &e.swelling_factor),
                None,
                rules::SWELLING,
            )?,
        })
    }

    fn channel_paper(&mut self, index: usize, grade: &str, strip: &Paper) -> Result<Paper, DesignError> {
        let i = index.to_string();
        let e = self.lookup("paper", "grade", grade, &self.catalog.paper, &["feed", "channel", &i, "grade"])?;
        Ok(Paper {
            thickness: 1e-6 * e.thickness_um.value,
            basis_weight: 1e-3 * e.basis_weight_g_m2.value,
            porosity: e.porosity.value,
            washburn_water: 1e-6 * e.washburn_mm2_per_s.value,
            permeability: e.permeability_m2.value,
            ..*strip
        })
    }

    fn design(mut self, raw: &DesignFile) -> Result<Design, DesignError> {
        if raw.name.trim().is_empty() {
            return Err(self.file.error(&["name"], "must not be empty".into(), None));
        }
        let strip_length = 1e-3 * self.given(&["strip", "length_mm"], raw.strip.length_mm, rules::LENGTH_MM)?;
        let width = 1e-3 * self.given(&["strip", "width_mm"], raw.strip.width_mm, rules::LENGTH_MM)?;
        let paper = self.paper(&raw.paper)?;
        let tape = self.tape(&raw.tape)?;
        let fluid = self.fluid(&raw.fluid)?;

        let mut segments = Vec::with_capacity(raw.feed.channel.len() + 1);
        for (i, ch) in raw.feed.channel.iter().enumerate() {
            let idx = i.to_string();
            let length = 1e-3 * self.given(&["feed", "channel", &idx, "length_mm"], ch.length_mm, rules::LENGTH_MM)?;
            let ch_width = 1e-3 * self.given(&["feed", "channel", &idx, "width_mm"], ch.width_mm, rules::LENGTH_MM)?;
            let ch_paper = match &ch.grade {
                Some(g) => self.channel_paper(i, g, &paper)?,
                None => paper,
            };
            segments.push(PathSegment { length, width: ch_width, medium: WickingMedium::new(&ch_paper, &fluid) });
        }
        segments.push(PathSegment { length: strip_length, width, medium: WickingMedium::new(&paper, &fluid) });

        let inlet_pressure =
            self.pick(&["feed", "inlet_pressure_pa"], raw.feed.inlet_pressure_pa, None, Some(0.0), rules::PRESSURE_PA)?;
        let gap = 1e-3 * self.given(&["valve", "gap_mm"], raw.valve.gap_mm, rules::LENGTH_MM)?;
        let incline = self.pick(
            &["environment", "path_incline_deg"],
            raw.environment.path_incline_deg,
            None,
            Some(0.0),
            rules::INCLINE,
        )?;
        let t_end = self.pick(&["solver", "t_end_s"], raw.solver.t_end_s, None, Some(300.0), rules::TIME_S)?;
        let cells = raw.solver.cells.unwrap_or(200);
        if !(CELLS_RANGE.0..=CELLS_RANGE.1).contains(&cells) {
            return Err(self.file.error(
                &["solver", "cells"],
                format!("must lie in [{}, {}], but is {cells}", CELLS_RANGE.0, CELLS_RANGE.1),
                None,
            ));
        }
        self.pick(&["solver", "cells"], raw.solver.cells.map(|c| c as f64), None, Some(200.0), rules::POSITIVE)?;
        let damping_ratio =
            self.pick(&["solver", "damping_ratio"], raw.solver.damping_ratio, None, Some(0.05), rules::DAMPING)?;
        let axial_tension =
            self.pick(&["load", "axial_tension_n"], raw.load.axial_tension_n, None, Some(0.0), rules::FORCE_N)?;
        let dynamic_pressure_scale = self.pick(
            &["load", "dynamic_pressure_scale"],
            raw.load.dynamic_pressure_scale,
            None,
            Some(1.0),
            rules::SCALE,
        )?;

        let defaults = HsmacSettings::default();
        let hsmac = HsmacSettings {
            omega: self.pick(&["solver", "omega"], raw.solver.omega, None, Some(defaults.omega), rules::RELAXATION)?,
            divergence_tolerance: self.pick(
                &["solver", "divergence_tolerance"],
                raw.solver.divergence_tolerance,
                None,
                Some(defaults.divergence_tolerance),
                rules::TOLERANCE,
            )?,
            max_cell_fraction: self.pick(
                &["solver", "max_cell_fraction"],
                raw.solver.max_cell_fraction,
                None,
                Some(defaults.max_cell_fraction),
                rules::CELL_FRACTION,
            )?,
            max_step: match raw.solver.max_step_s {
                Some(v) => self.given(&["solver", "max_step_s"], v, rules::TIME_S)?,
                None => defaults.max_step,
            },
            predictor: raw.solver.hsmac_predictor.unwrap_or(defaults.predictor),
            ..defaults
        };
        let spec = ValveSpec {
            path: FeedPath { segments },
            laminate: Laminate { paper, tape, fluid, width },
            strip_length,
            feed_side: match raw.feed.side {
                FeedSideKey::Clamp => FeedSide::Clamp,
                FeedSideKey::Tip => FeedSide::Tip,
            },
            gap,
            gravity: match raw.environment.gravity {
                GravityKey::None => Gravity::None,
                GravityKey::TowardTape => Gravity::TowardTape,
                GravityKey::AwayFromTape => Gravity::AwayFromTape,
            },
            fidelity: match raw.solver.fidelity {
                FidelityKey::Auto => Fidelity::Auto,
                FidelityKey::Reduced => Fidelity::Reduced,
                FidelityKey::Full => Fidelity::Full,
            },
            t_end,
            cells,
            inlet_pressure,
            path_incline: incline.to_radians(),
            damping_ratio,
            axial_tension,
            dynamic_pressure_scale,
            hsmac,
            beam_mode: match raw.solver.beam_mode {
                BeamModeKey::Auto => BeamMode::Auto,
                BeamModeKey::QuasiStatic => BeamMode::QuasiStatic,
                BeamModeKey::Dynamic => BeamMode::Dynamic,
            },
        };
        if let Err(e) = crate::sim::check_fidelity(&spec) {
            return Err(self.file.error(&["solver", "fidelity"], e.to_string(), None));
        }
        Ok(Design { name: raw.name.clone(), spec, resolved: self.resolved, catalog_entries: self.entries })
    }
}
