//! From a parsed design file and the catalog to the design's inputs in SI units
//! ([`DesignInputs`](super::inputs::DesignInputs), no TOML left), recording where every value
//! came from.

use std::path::Path;

use serde::Serialize;

use super::catalog::{Catalog, Quality, Sourced};
use super::error::{dotted, fmt_value, nearest, DesignError, SourceFile};
use super::inputs::{
    ChannelInputs, DesignInputs, EstimatedPermeability, Origin, ResolvedName, ResolvedValue, SolverInputs, CELLS_RANGE,
};
use super::keys::{self, Key};
use super::schema::{self, BeamModeKey, DesignFile, FeedSideKey, FidelityKey, GravityKey};
use crate::flow::hsmac::HsmacSettings;
use crate::materials::{Fluid, Paper, Tape};
use crate::sim::{BeamMode, FeedSide, Fidelity, Gravity, ValveSpec};

/// A validated design: its name, its inputs, the solver inputs, and the provenance of every
/// value.
#[derive(Debug, Clone)]
pub struct Design {
    /// The design's name.
    pub name: String,
    /// Inputs, SI.
    pub inputs: DesignInputs,
    /// Solver inputs, SI.
    pub spec: ValveSpec,
    /// Every numeric value as resolved, in design units.
    pub resolved: Vec<ResolvedValue>,
    /// Every name-valued key as resolved.
    pub names: Vec<ResolvedName>,
    /// Catalog names used: (section, name).
    pub catalog_entries: Vec<(String, String)>,
    /// `[robustness]`, checked against this design.
    pub robustness: Option<super::robustness::Robustness>,
    /// `[target]`: the actuation time the valve aims for.
    pub target: Option<super::target::Target>,
}

/// Read, parse and validate the design at `path`.
pub fn load(path: &Path, catalog: &Catalog) -> Result<Design, DesignError> {
    parse(&SourceFile::read(path)?, catalog)
}

/// Parse and validate a design file's text.
pub fn parse(file: &SourceFile, catalog: &Catalog) -> Result<Design, DesignError> {
    check_version(file)?;
    let raw: DesignFile = toml::from_str(&file.text).map_err(|e| file.toml_error(&e))?;
    if raw.name.trim().is_empty() {
        return Err(file.error(&["name"], "must not be empty".into(), None));
    }
    let mut resolver = Resolver { file, catalog, resolved: Vec::new(), entries: Vec::new() };
    let inputs = resolver.inputs(&raw)?;
    let spec = inputs.spec();
    let mut design = Design {
        name: raw.name.clone(),
        inputs,
        spec,
        resolved: resolver.resolved,
        names: names(file, &raw),
        catalog_entries: resolver.entries,
        robustness: None,
        target: raw.target.as_ref().map(|t| super::target::parse(t, file)).transpose()?,
    };
    if let Some(section) = &raw.robustness {
        let r = super::robustness::parse(section, file)?;
        let keyed = super::apply::KeyedDesign { design: &design, catalog };
        let nominal = |key: &str| keyed.number(&design.inputs, key).map(|(v, _)| v);
        super::robustness::check_keys(&r, file, nominal, &keyed.keys())?;
        design.robustness = Some(r);
    }
    Ok(design)
}

/// The name-valued keys of `raw`: those given, and the enumerations' defaults.
fn names(file: &SourceFile, raw: &DesignFile) -> Vec<ResolvedName> {
    let mut out: Vec<(Vec<String>, String)> = Vec::new();
    let mut put = |path: &[&str], value: Option<String>| {
        if let Some(v) = value {
            out.push((path.iter().map(|p| p.to_string()).collect(), v));
        }
    };
    put(&["paper", "grade"], raw.paper.grade.clone());
    put(&["tape", "kind"], raw.tape.kind.clone());
    put(&["fluid", "kind"], raw.fluid.kind.clone());
    put(&["feed", "side"], Some(serde_name(&raw.feed.side)));
    for (i, ch) in raw.feed.channel.iter().enumerate() {
        put(&["feed", "channel", &i.to_string(), "grade"], ch.grade.clone());
    }
    put(&["environment", "gravity"], Some(serde_name(&raw.environment.gravity)));
    put(&["solver", "fidelity"], Some(serde_name(&raw.solver.fidelity)));
    put(&["solver", "beam_mode"], Some(serde_name(&raw.solver.beam_mode)));
    out.into_iter()
        .map(|(path, value)| {
            let path: Vec<&str> = path.iter().map(String::as_str).collect();
            let origin = match file.value_span(&path) {
                Some(span) => Origin::Design { line: file.text[..span.start].matches('\n').count() + 1 },
                None => Origin::Default,
            };
            ResolvedName { key: dotted(&path), value, origin }
        })
        .collect()
}

/// The file spelling of one of the schema's enumerations (its serde name).
fn serde_name<T: Serialize>(v: &T) -> String {
    match serde_json::to_value(v) {
        Ok(serde_json::Value::String(s)) => s,
        _ => String::new(),
    }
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

    /// The value of key `k` at `path`: from the design if given (checked by the key's rule),
    /// else the catalog entry, else the default. Returns it in SI.
    fn pick(
        &mut self,
        path: &[&str],
        k: &Key,
        given: Option<f64>,
        catalog: Option<(&str, &Sourced)>,
        default: Option<f64>,
    ) -> Result<f64, DesignError> {
        let key = dotted(path);
        let (value, origin) = match (given, catalog, default) {
            (Some(v), _, _) => {
                self.file.check(path, v, k.rule)?;
                (v, Origin::Design { line: self.line_of(path) })
            }
            (None, Some((entry, s)), _) => (
                s.value,
                Origin::Catalog { entry: entry.into(), quality: s.quality.as_str().into(), source: s.source.clone() },
            ),
            (None, None, Some(d)) => (d, Origin::Default),
            (None, None, None) => return Err(self.missing(path)),
        };
        if value.is_finite() {
            self.resolved.push(ResolvedValue { key, value, origin });
        }
        Ok(value * k.to_si)
    }

    fn missing(&self, path: &[&str]) -> DesignError {
        let section = path[0];
        let kind = if section == "paper" { "grade" } else { "kind" };
        self.file.error(
            path,
            format!("missing key `{}`: without a catalog `{kind}`, [{section}] must give every property", dotted(path)),
            Some(format!("add `{kind} = \"...\"` (see `bmac materials`) or `{}`", path[path.len() - 1])),
        )
    }

    /// `[solver] damping_ratio`: from the design, else the paper grade's catalog entry, else the
    /// table default.
    fn damping_ratio(&mut self, given: Option<f64>, grade: Option<&str>) -> Result<f64, DesignError> {
        let catalog = self.catalog;
        let entry = grade.and_then(|g| catalog.paper.get(g).and_then(|p| p.damping_ratio.as_ref()).map(|s| (g, s)));
        let k = keys::find("solver", "damping_ratio").expect("a key of the table");
        self.pick(&["solver", "damping_ratio"], &k, given, entry, keys::default_of("solver", "damping_ratio"))
    }

    /// A numeric key of the non-material sections, with its table default.
    fn number(&mut self, section: &str, name: &str, given: Option<f64>) -> Result<f64, DesignError> {
        let k = keys::find(section, name).expect("a key of the table");
        self.pick(&[section, name], &k, given, None, keys::default_of(section, name))
    }

    fn lookup<'c, T>(
        &mut self,
        section: &str,
        name: &str,
        table: &'c std::collections::BTreeMap<String, T>,
        path: &[&str],
    ) -> Result<&'c T, DesignError> {
        if let Some(entry) = table.get(name) {
            self.entries.push((section.to_string(), name.to_string()));
            return Ok(entry);
        }
        let help = match nearest(name, table.keys().map(String::as_str)) {
            Some(best) => format!("did you mean `{best}`? (`bmac materials` lists the catalog)"),
            None => format!("known {section} entries: {}", table.keys().cloned().collect::<Vec<_>>().join(", ")),
        };
        let what = if section == "paper" { "grade" } else { "kind" };
        Err(self.file.error(path, format!("unknown {section} {what} `{name}` in the catalog"), Some(help)))
    }

    /// The `N` properties of a material section, SI, each from the design or the catalog.
    fn material<const N: usize>(
        &mut self,
        section: &str,
        table: &[Key; N],
        given: [Option<f64>; N],
        entry: Option<(&str, [&Sourced; N])>,
    ) -> Result<[f64; N], DesignError> {
        let mut out = [0.0; N];
        for i in 0..N {
            let catalog = entry.map(|(name, values)| (name, values[i]));
            out[i] = self.pick(&[section, table[i].name], &table[i], given[i], catalog, None)?;
        }
        Ok(out)
    }

    fn paper(&mut self, raw: &schema::PaperSection) -> Result<Paper, DesignError> {
        let catalog = self.catalog;
        let entry = match &raw.grade {
            Some(g) => Some((g.as_str(), self.lookup("paper", g, &catalog.paper, &["paper", "grade"])?.values())),
            None => None,
        };
        let paper = Paper::from_si(self.material("paper", &keys::PAPER, raw.given(), entry)?);
        if paper.modulus_wet > paper.modulus_dry {
            let key = if raw.modulus_wet_mpa.is_some() || raw.modulus_dry_mpa.is_none() {
                "modulus_wet_mpa"
            } else {
                "modulus_dry_mpa"
            };
            let message = format!(
                "the wet modulus must not exceed the dry one (paper softens when wet), but modulus_wet_mpa = {} > modulus_dry_mpa = {}",
                fmt_value(paper.modulus_wet * 1e-6),
                fmt_value(paper.modulus_dry * 1e-6)
            );
            return Err(self.file.error(&["paper", key], message, None));
        }
        Ok(paper)
    }

    fn tape(&mut self, raw: &schema::TapeSection) -> Result<Tape, DesignError> {
        let catalog = self.catalog;
        let entry = match &raw.kind {
            Some(k) => Some((k.as_str(), self.lookup("tape", k, &catalog.tape, &["tape", "kind"])?.values())),
            None => None,
        };
        Ok(Tape::from_si(self.material("tape", &keys::TAPE, raw.given(), entry)?))
    }

    fn fluid(&mut self, raw: &schema::FluidSection) -> Result<Fluid, DesignError> {
        let catalog = self.catalog;
        let entry = match &raw.kind {
            Some(k) => Some((k.as_str(), self.lookup("fluid", k, &catalog.fluid, &["fluid", "kind"])?.values())),
            None => None,
        };
        let mut given = raw.given();
        // The contact angle alone has a default: a liquid that wets cellulose fully.
        if entry.is_none() && given[3].is_none() {
            given[3] = Some(0.0);
        }
        Ok(Fluid::from_si(self.material("fluid", &keys::FLUID, given, entry)?))
    }

    /// A channel's own grade: its wicking properties from the catalog, the rest the strip's;
    /// and whether its permeability is an estimate.
    fn channel_paper(&mut self, index: usize, grade: &str, strip: &Paper) -> Result<(Paper, bool), DesignError> {
        let i = index.to_string();
        let e = self.lookup("paper", grade, &self.catalog.paper, &["feed", "channel", &i, "grade"])?;
        let (values, mut si) = (e.values(), strip.to_si());
        for k in keys::CHANNEL_PAPER {
            si[k] = values[k].value * keys::PAPER[k].to_si;
        }
        Ok((Paper::from_si(si), e.permeability_m2.quality == Quality::Estimate))
    }

    /// Whether the strip paper's permeability came from the catalog as an estimate.
    fn strip_permeability_estimated(&self) -> bool {
        let from_estimate = |o: &Origin| matches!(o, Origin::Catalog { quality, .. } if quality == "estimate");
        self.resolved.iter().any(|v| v.key == "paper.permeability_m2" && from_estimate(&v.origin))
    }

    /// The channels, and whether each one's own grade has an estimated permeability.
    fn channels(
        &mut self,
        raw: &[schema::ChannelSection],
        strip: &Paper,
    ) -> Result<(Vec<ChannelInputs>, Vec<bool>), DesignError> {
        let (mut out, mut estimated) = (Vec::with_capacity(raw.len()), Vec::with_capacity(raw.len()));
        for (i, ch) in raw.iter().enumerate() {
            let idx = i.to_string();
            let [length_key, width_key, incline_key] = keys::CHANNEL;
            let length =
                self.pick(&["feed", "channel", &idx, "length_mm"], &length_key, Some(ch.length_mm), None, None)?;
            if length > 0.0 && ch.length_mm < keys::CHANNEL_MIN_MM {
                let message = format!(
                    "must be zero (no channel) or at least {} mm (a nanometre), but is {}",
                    fmt_value(keys::CHANNEL_MIN_MM),
                    fmt_value(ch.length_mm)
                );
                return Err(self.file.error(&["feed", "channel", &idx, "length_mm"], message, None));
            }
            let width = self.pick(&["feed", "channel", &idx, "width_mm"], &width_key, Some(ch.width_mm), None, None)?;
            let incline = match ch.incline_deg {
                Some(v) => {
                    Some(self.pick(&["feed", "channel", &idx, "incline_deg"], &incline_key, Some(v), None, None)?)
                }
                None => None,
            };
            let (paper, estimate) = match &ch.grade {
                Some(g) => self.channel_paper(i, g, strip).map(|(p, e)| (Some(p), e))?,
                None => (None, false),
            };
            out.push(ChannelInputs { length, width, incline, paper, backed: ch.backed.unwrap_or(false) });
            estimated.push(estimate);
        }
        Ok((out, estimated))
    }

    fn count(&mut self, name: &str, value: Option<usize>, default: usize) -> Result<usize, DesignError> {
        let n = value.unwrap_or(default);
        if !(CELLS_RANGE.0..=CELLS_RANGE.1).contains(&n) {
            let message = format!("must lie in [{}, {}], but is {n}", CELLS_RANGE.0, CELLS_RANGE.1);
            return Err(self.file.error(&["solver", name], message, None));
        }
        let origin =
            if value.is_some() { Origin::Design { line: self.line_of(&["solver", name]) } } else { Origin::Default };
        self.resolved.push(ResolvedValue { key: format!("solver.{name}"), value: n as f64, origin });
        Ok(n)
    }

    fn solver(&mut self, raw: &schema::SolverSection, grade: Option<&str>) -> Result<SolverInputs, DesignError> {
        let defaults = HsmacSettings::default();
        let cells = self.count("cells", raw.cells, 200)?;
        let beam_nodes = match raw.beam_nodes {
            Some(n) => Some(self.count("beam_nodes", Some(n), n)?),
            None => None,
        };
        let hsmac = HsmacSettings {
            omega: self.number("solver", "omega", raw.omega)?,
            divergence_tolerance: self.number("solver", "divergence_tolerance", raw.divergence_tolerance)?,
            max_cell_fraction: self.number("solver", "max_cell_fraction", raw.max_cell_fraction)?,
            max_step: self.number("solver", "max_step_s", raw.max_step_s)?,
            predictor: raw.hsmac_predictor.unwrap_or(defaults.predictor),
            ..defaults
        };
        Ok(SolverInputs {
            fidelity: match raw.fidelity {
                FidelityKey::Auto => Fidelity::Auto,
                FidelityKey::Reduced => Fidelity::Reduced,
                FidelityKey::Full => Fidelity::Full,
            },
            beam_mode: match raw.beam_mode {
                BeamModeKey::Auto => BeamMode::Auto,
                BeamModeKey::QuasiStatic => BeamMode::QuasiStatic,
                BeamModeKey::Dynamic => BeamMode::Dynamic,
            },
            t_end: self.number("solver", "t_end_s", raw.t_end_s)?,
            cells,
            beam_nodes,
            damping_ratio: self.damping_ratio(raw.damping_ratio, grade)?,
            error_budget: self.number("solver", "error_budget", raw.error_budget)?,
            max_work: self.number("solver", "max_work", raw.max_work)?,
            hsmac,
        })
    }

    /// `[environment]`'s evaporation, m/s: given, or from the humidity and temperature by
    /// Carrier's equation ([`crate::flow::evaporation::carrier_rate`]).
    fn evaporation(&mut self, raw: &schema::EnvironmentSection, density: f64) -> Result<f64, DesignError> {
        let (rh, t) = (raw.relative_humidity, raw.temperature_c);
        if rh.is_none() && t.is_none() {
            return self.number("environment", "evaporation_um_per_s", raw.evaporation_um_per_s);
        }
        if raw.evaporation_um_per_s.is_some() {
            let message = "give either evaporation_um_per_s or relative_humidity with temperature_c, not both".into();
            return Err(self.file.error(&["environment", "evaporation_um_per_s"], message, None));
        }
        let (Some(rh), Some(t)) = (rh, t) else {
            let (given, missing) = if rh.is_some() {
                ("relative_humidity", "temperature_c")
            } else {
                ("temperature_c", "relative_humidity")
            };
            let message = format!("{given} needs {missing} too (the evaporation comes from both)");
            return Err(self.file.error(&["environment", given], message, None));
        };
        let rh = self.number("environment", "relative_humidity", Some(rh))?;
        let t = self.number("environment", "temperature_c", Some(t))?;
        let rate = crate::flow::evaporation::carrier_rate(rh, t, density);
        let origin = Origin::Catalog {
            entry: "carrier-still-air".into(),
            quality: "estimate".into(),
            source: "Carrier's equation, still air (ASHRAE Handbook, HVAC Applications), from relative_humidity and temperature_c".into(),
        };
        self.resolved.push(ResolvedValue { key: "environment.evaporation_um_per_s".into(), value: rate * 1e6, origin });
        Ok(rate)
    }

    fn inputs(&mut self, raw: &DesignFile) -> Result<DesignInputs, DesignError> {
        let inputs = self.inputs_unchecked(raw)?;
        if inputs.evaporation > 0.0 && !inputs.solver.hsmac.predictor {
            let message =
                "must be true (or absent) with evaporation: the literal HSMAC sweeps have no evaporation sink".into();
            return Err(self.file.error(&["solver", "hsmac_predictor"], message, None));
        }
        Ok(inputs)
    }

    fn inputs_unchecked(&mut self, raw: &DesignFile) -> Result<DesignInputs, DesignError> {
        let strip_length = self.number("strip", "length_mm", Some(raw.strip.length_mm))?;
        let width = self.number("strip", "width_mm", Some(raw.strip.width_mm))?;
        let strip_incline = match raw.strip.incline_deg {
            Some(v) => Some(self.number("strip", "incline_deg", Some(v))?),
            None => None,
        };
        let paper = self.paper(&raw.paper)?;
        let tape = self.tape(&raw.tape)?;
        let fluid = self.fluid(&raw.fluid)?;
        let (channels, estimated_channels) = self.channels(&raw.feed.channel, &paper)?;
        let estimated_permeability =
            EstimatedPermeability { strip: self.strip_permeability_estimated(), channels: estimated_channels };
        Ok(DesignInputs {
            strip_length,
            width,
            strip_incline,
            paper,
            tape,
            fluid,
            channels,
            feed_side: match raw.feed.side {
                FeedSideKey::Clamp => FeedSide::Clamp,
                FeedSideKey::Tip => FeedSide::Tip,
            },
            inlet_pressure: self.number("feed", "inlet_pressure_pa", raw.feed.inlet_pressure_pa)?,
            gap: self.number("valve", "gap_mm", Some(raw.valve.gap_mm))?,
            gravity: match raw.environment.gravity {
                GravityKey::None => Gravity::None,
                GravityKey::TowardTape => Gravity::TowardTape,
                GravityKey::AwayFromTape => Gravity::AwayFromTape,
            },
            path_incline: self.number("environment", "path_incline_deg", raw.environment.path_incline_deg)?,
            evaporation: self.evaporation(&raw.environment, fluid.density)?,
            sample_volume: self.number("sample", "volume_ul", raw.sample.as_ref().and_then(|s| s.volume_ul))?,
            axial_tension: self.number("load", "axial_tension_n", raw.load.axial_tension_n)?,
            dynamic_pressure_scale: self.number("load", "dynamic_pressure_scale", raw.load.dynamic_pressure_scale)?,
            solver: self.solver(&raw.solver, raw.paper.grade.as_deref())?,
            estimated_permeability,
        })
    }
}
