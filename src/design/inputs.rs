//! A design's inputs in SI units ([`DesignInputs`], no TOML left), with where every value came
//! from, and the [`ValveSpec`] they make. Sweeps change the inputs and rebuild the spec without
//! parsing.

use serde::Serialize;

use crate::flow::hsmac::HsmacSettings;
use crate::flow::{FeedPath, PathSegment};
use crate::materials::{Fluid, Laminate, Paper, Tape, WickingMedium};
use crate::sim::{BeamMode, FeedSide, Fidelity, Gravity, ValveSpec};

/// Smallest and largest `[solver] cells` and `beam_nodes`.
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

/// One name-valued key as resolved (a catalog grade or kind, the feed side, the gravity, the
/// solver's fidelity and beam mode), with its origin: the design file's line or the default.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResolvedName {
    /// Dotted key, e.g. `paper.grade`.
    pub key: String,
    /// The name.
    pub value: String,
    /// Where it came from.
    pub origin: Origin,
}

/// One delay channel, SI.
#[derive(Clone, PartialEq)]
pub struct ChannelInputs {
    /// Length, m (zero: no channel).
    pub length: f64,
    /// Width, m.
    pub width: f64,
    /// Incline of the flow, rad (`None`: the path's).
    pub incline: Option<f64>,
    /// Its own paper (another grade's wicking properties), or the strip's.
    pub paper: Option<Paper>,
    /// Backed (one face exposed to the air) rather than open on both faces.
    pub backed: bool,
}

/// By hand, so that the hash of a design without `backed` is what it was before the key
/// existed: `backed` is written only when set.
impl std::fmt::Debug for ChannelInputs {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let ChannelInputs { length, width, incline, paper, backed } = self;
        let mut d = f.debug_struct("ChannelInputs");
        d.field("length", length).field("width", width).field("incline", incline).field("paper", paper);
        if *backed {
            d.field("backed", backed);
        }
        d.finish()
    }
}

/// Which papers' permeabilities are the catalog's estimates (quality `estimate`, not given by
/// the design): where they come from, not what they are, so the design's hash leaves it out.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EstimatedPermeability {
    /// The strip's paper (and every channel without a grade of its own).
    pub strip: bool,
    /// Each channel's own grade, by channel index (`false` without one).
    pub channels: Vec<bool>,
}

/// Every input of a design, resolved to SI: what a [`ValveSpec`] is built from.
#[derive(Clone, PartialEq)]
pub struct DesignInputs {
    /// Strip length, m.
    pub strip_length: f64,
    /// Strip width, m.
    pub width: f64,
    /// Incline of the strip's flow, rad (`None`: the path's).
    pub strip_incline: Option<f64>,
    /// Strip paper.
    pub paper: Paper,
    /// Tape.
    pub tape: Tape,
    /// Fluid.
    pub fluid: Fluid,
    /// Delay channels, upstream first.
    pub channels: Vec<ChannelInputs>,
    /// Feed side.
    pub feed_side: FeedSide,
    /// Inlet head, Pa.
    pub inlet_pressure: f64,
    /// Gap, m.
    pub gap: f64,
    /// Gravity setting.
    pub gravity: Gravity,
    /// Default incline of the path, rad.
    pub path_incline: f64,
    /// Liquid volume evaporated per unit exposed area and time, m/s.
    pub evaporation: f64,
    /// Liquid applied at the inlet, m³ (infinite: unlimited).
    pub sample_volume: f64,
    /// Axial tension, N.
    pub axial_tension: f64,
    /// Scale of the fluid-conveying term.
    pub dynamic_pressure_scale: f64,
    /// `[solver]`.
    pub solver: SolverInputs,
    /// Which permeabilities are estimates (not hashed).
    pub estimated_permeability: EstimatedPermeability,
}

/// By hand, to leave the provenance out: [`DesignInputs::hash`] is a hash of this text, and it
/// is the derived format of the inputs (the destructuring fails to compile on a new field).
impl std::fmt::Debug for DesignInputs {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let DesignInputs {
            strip_length,
            width,
            strip_incline,
            paper,
            tape,
            fluid,
            channels,
            feed_side,
            inlet_pressure,
            gap,
            gravity,
            path_incline,
            evaporation,
            sample_volume,
            axial_tension,
            dynamic_pressure_scale,
            solver,
            estimated_permeability: _,
        } = self;
        let mut d = f.debug_struct("DesignInputs");
        d.field("strip_length", strip_length)
            .field("width", width)
            .field("strip_incline", strip_incline)
            .field("paper", paper)
            .field("tape", tape)
            .field("fluid", fluid)
            .field("channels", channels)
            .field("feed_side", feed_side)
            .field("inlet_pressure", inlet_pressure)
            .field("gap", gap)
            .field("gravity", gravity)
            .field("path_incline", path_incline)
            .field("axial_tension", axial_tension)
            .field("dynamic_pressure_scale", dynamic_pressure_scale)
            .field("solver", solver);
        // Written only when set, so that the hash of a design without it is unchanged.
        if *evaporation != 0.0 {
            d.field("evaporation", evaporation);
        }
        if sample_volume.is_finite() {
            d.field("sample_volume", sample_volume);
        }
        d.finish()
    }
}

/// `[solver]`, resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverInputs {
    /// Requested fidelity.
    pub fidelity: Fidelity,
    /// Beam mode.
    pub beam_mode: BeamMode,
    /// End time, s.
    pub t_end: f64,
    /// Flow cells on the strip.
    pub cells: usize,
    /// Beam nodes (`None`: the cells).
    pub beam_nodes: Option<usize>,
    /// Modal damping ratio.
    pub damping_ratio: f64,
    /// Error budget.
    pub error_budget: f64,
    /// Work limit, node-steps.
    pub max_work: f64,
    /// HSMAC settings.
    pub hsmac: HsmacSettings,
}

impl DesignInputs {
    /// A hash of every resolved input (16 hex digits): equal for designs that describe the
    /// same valve and solver settings however they are written (comments, order, catalog or
    /// explicit values), different otherwise. Numbers enter exactly (shortest round-trip form).
    pub fn hash(&self) -> String {
        use sha2::{Digest, Sha256};
        let digest = Sha256::digest(format!("bmac-design/1\n{self:?}").as_bytes());
        digest[..8].iter().map(|b| format!("{b:02x}")).collect()
    }

    /// The solver inputs of this design.
    pub fn spec(&self) -> ValveSpec {
        let fluid = self.fluid;
        let segment = |length: f64, width: f64, incline: Option<f64>, paper: &Paper, faces: f64| PathSegment {
            length,
            width,
            incline: incline.unwrap_or(self.path_incline),
            medium: WickingMedium::new(paper, &fluid),
            evaporation: self.evaporation,
            exposed_faces: faces,
        };
        let mut segments: Vec<PathSegment> = self
            .channels
            .iter()
            .filter(|c| c.length > 0.0)
            .map(|c| {
                let faces = if c.backed { 1.0 } else { 2.0 };
                segment(c.length, c.width, c.incline, c.paper.as_ref().unwrap_or(&self.paper), faces)
            })
            .collect();
        // The laminated strip exposes its paper face only.
        segments.push(segment(self.strip_length, self.width, self.strip_incline, &self.paper, 1.0));
        let est = &self.estimated_permeability;
        let mut estimated: Vec<bool> = (self.channels.iter().enumerate())
            .filter(|(_, c)| c.length > 0.0)
            .map(|(i, c)| if c.paper.is_some() { est.channels.get(i).copied().unwrap_or(false) } else { est.strip })
            .collect();
        estimated.push(est.strip);
        let s = &self.solver;
        ValveSpec {
            path: FeedPath { segments },
            laminate: Laminate { paper: self.paper, tape: self.tape, fluid, width: self.width },
            strip_length: self.strip_length,
            feed_side: self.feed_side,
            gap: self.gap,
            closing_point: Default::default(),
            gravity: self.gravity,
            fidelity: s.fidelity,
            t_end: s.t_end,
            cells: s.cells,
            beam_nodes: s.beam_nodes.unwrap_or(s.cells),
            inlet_pressure: self.inlet_pressure,
            damping_ratio: s.damping_ratio,
            axial_tension: self.axial_tension,
            dynamic_pressure_scale: self.dynamic_pressure_scale,
            hsmac: s.hsmac,
            beam_mode: s.beam_mode,
            error_budget: s.error_budget,
            max_work: s.max_work,
            estimated_permeability: estimated,
            sample_volume: self.sample_volume,
        }
    }
}
