//! The design file as written: schema version 1. Every key with a unit says it in its name.
//!
//! All structs deny unknown keys; no `flatten` and no untagged enums, so that unknown-key
//! detection and error spans keep working.

use serde::{Deserialize, Serialize};

/// The current (and only) design schema version.
pub const SCHEMA_VERSION: u32 = 1;

/// A whole design file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DesignFile {
    pub schema_version: u32,
    pub name: String,
    pub strip: StripSection,
    pub paper: PaperSection,
    pub tape: TapeSection,
    pub fluid: FluidSection,
    #[serde(default)]
    pub feed: FeedSection,
    pub valve: ValveSection,
    #[serde(default)]
    pub environment: EnvironmentSection,
    #[serde(default)]
    pub solver: SolverSection,
    #[serde(default)]
    pub load: LoadSection,
    /// `[robustness]`: spreads of the properties and a sample count.
    pub robustness: Option<RobustnessSection>,
    /// `[target]`: the actuation time the valve aims for, and its window.
    pub target: Option<TargetSection>,
    /// `[sample]`: the liquid applied at the inlet (unlimited without it).
    pub sample: Option<SampleSection>,
}

/// `[sample]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SampleSection {
    /// Liquid applied at the inlet, µL; unlimited when absent.
    pub volume_ul: Option<f64>,
}

/// `[target]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSection {
    /// The actuation time `actuation_error_s` measures against, s.
    pub actuation_time_s: f64,
    /// Half-width of the acceptable window around the target, s.
    pub window_s: Option<f64>,
}

/// `[robustness]`, in a design or a sweep file: how the properties vary from sheet to sheet.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RobustnessSection {
    /// Number of samples (model runs) per design.
    pub samples: u64,
    /// `lognormal` (default) or `normal`, both truncated at each key's physical range.
    #[serde(default)]
    pub distribution: DistributionKey,
    /// Master seed of the sample stream (default 0).
    pub seed: Option<u64>,
    /// The key of the sample stream (design files only): by default the design's hash; a
    /// case exported from a sweep sets its case id, so `bmac run` draws the sweep's samples.
    pub stream_id: Option<String>,
    /// Relative standard deviation per dotted design key.
    #[serde(default)]
    pub relative_sd: std::collections::BTreeMap<String, f64>,
    /// `common` (default): sample `i` of every design sees the same paper; `independent`:
    /// each design draws its own stream.
    #[serde(default)]
    pub streams: StreamsKey,
}

/// Whether designs share their samples.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StreamsKey {
    /// Common random numbers: the uniforms of each key depend on (seed, key, sample) only.
    #[default]
    Common,
    /// A stream per design, keyed by its case id or hash.
    Independent,
}

/// The distribution of a perturbed property.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DistributionKey {
    /// Median the nominal value, `ln X` normal.
    #[default]
    Lognormal,
    /// Mean the nominal value.
    Normal,
}

/// `[strip]`: the cantilever, paper laminated to tape.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StripSection {
    pub length_mm: f64,
    pub width_mm: f64,
    /// Incline of the strip's flow direction above horizontal, degrees (the liquid climbs for
    /// > 0); default `[environment] path_incline_deg`.
    pub incline_deg: Option<f64>,
}

/// `[paper]`: a catalog grade and per-property overrides.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PaperSection {
    pub grade: Option<String>,
    pub thickness_um: Option<f64>,
    pub basis_weight_g_m2: Option<f64>,
    pub porosity: Option<f64>,
    pub modulus_dry_mpa: Option<f64>,
    pub modulus_wet_mpa: Option<f64>,
    pub hygro_strain_max: Option<f64>,
    pub hygro_strain_exponent: Option<f64>,
    pub washburn_mm2_per_s: Option<f64>,
    pub permeability_m2: Option<f64>,
}

impl PaperSection {
    /// The given values in the order of the key table `design::keys::PAPER`.
    pub fn given(&self) -> [Option<f64>; 9] {
        [
            self.thickness_um,
            self.basis_weight_g_m2,
            self.porosity,
            self.modulus_dry_mpa,
            self.modulus_wet_mpa,
            self.hygro_strain_max,
            self.hygro_strain_exponent,
            self.washburn_mm2_per_s,
            self.permeability_m2,
        ]
    }
}

/// `[tape]`: a catalog tape and overrides.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TapeSection {
    pub kind: Option<String>,
    pub thickness_um: Option<f64>,
    pub modulus_mpa: Option<f64>,
    pub density_kg_m3: Option<f64>,
}

impl TapeSection {
    /// The given values in the order of the key table `design::keys::TAPE`.
    pub fn given(&self) -> [Option<f64>; 3] {
        [self.thickness_um, self.modulus_mpa, self.density_kg_m3]
    }
}

/// `[fluid]`: a catalog fluid and overrides.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FluidSection {
    pub kind: Option<String>,
    pub density_kg_m3: Option<f64>,
    pub viscosity_mpa_s: Option<f64>,
    pub surface_tension_mn_m: Option<f64>,
    pub contact_angle_deg: Option<f64>,
    pub swelling_factor: Option<f64>,
}

impl FluidSection {
    /// The given values in the order of the key table `design::keys::FLUID`.
    pub fn given(&self) -> [Option<f64>; 5] {
        [
            self.density_kg_m3,
            self.viscosity_mpa_s,
            self.surface_tension_mn_m,
            self.contact_angle_deg,
            self.swelling_factor,
        ]
    }
}

/// Which end of the strip the liquid enters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FeedSideKey {
    /// Through the clamped end.
    #[default]
    Clamp,
    /// At the free end.
    Tip,
}

/// `[feed]`: where the liquid enters, and the delay channels before the strip.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FeedSection {
    #[serde(default)]
    pub side: FeedSideKey,
    #[serde(default)]
    pub channel: Vec<ChannelSection>,
    /// Reservoir head at the inlet, Pa (gauge). Default 0.
    pub inlet_pressure_pa: Option<f64>,
}

/// `[[feed.channel]]`: one delay-channel segment, upstream first.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelSection {
    /// Length, mm; zero means no channel.
    pub length_mm: f64,
    pub width_mm: f64,
    /// Incline of the channel above horizontal, degrees; default `[environment] path_incline_deg`.
    pub incline_deg: Option<f64>,
    /// Paper grade of the channel; the strip's paper when absent.
    pub grade: Option<String>,
    /// Backed on one face (one face exposed to evaporation instead of two). Default false.
    pub backed: Option<bool>,
}

/// `[valve]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ValveSection {
    /// Tip travel toward the tape side that closes the valve, mm.
    pub gap_mm: f64,
}

/// Direction of gravity relative to the strip.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum GravityKey {
    #[default]
    None,
    TowardTape,
    AwayFromTape,
}

/// `[environment]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentSection {
    #[serde(default)]
    pub gravity: GravityKey,
    /// Incline of the feed path above horizontal, degrees (liquid flows uphill for > 0): the
    /// default of every channel's and the strip's own `incline_deg`.
    pub path_incline_deg: Option<f64>,
    /// Liquid volume evaporated per unit exposed area and time, µm/s. Default 0.
    pub evaporation_um_per_s: Option<f64>,
    /// Relative humidity (a fraction): with `temperature_c`, the evaporation from Carrier's
    /// equation for still air instead of `evaporation_um_per_s`.
    pub relative_humidity: Option<f64>,
    /// Air temperature, °C (with `relative_humidity`).
    pub temperature_c: Option<f64>,
}

/// Model fidelity.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FidelityKey {
    #[default]
    Auto,
    Reduced,
    Full,
}

/// Beam mode of the full model.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BeamModeKey {
    #[default]
    Auto,
    QuasiStatic,
    Dynamic,
}

/// `[solver]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSection {
    #[serde(default)]
    pub fidelity: FidelityKey,
    /// End of the simulated time, s. Default 300.
    pub t_end_s: Option<f64>,
    /// Cells of the flow grid on the strip. Default 200.
    pub cells: Option<usize>,
    /// Nodes of the beam. Default: `cells`.
    pub beam_nodes: Option<usize>,
    /// Relative error `auto` may accept on every reported number. Default 1e-3.
    pub error_budget: Option<f64>,
    /// Largest estimated work of a run, node-steps (about 0.1 µs each). Default 1e9.
    pub max_work: Option<f64>,
    /// Modal damping ratio of the dynamic beam. Default 0.05.
    pub damping_ratio: Option<f64>,
    /// HSMAC over-relaxation factor ω, in (0, 2). Default 1.
    pub omega: Option<f64>,
    /// HSMAC tolerance on the largest divergence, relative to the flux. Default 1e-12.
    pub divergence_tolerance: Option<f64>,
    /// Largest fraction of a cell the front fills in one step. Default 0.5.
    pub max_cell_fraction: Option<f64>,
    /// Largest HSMAC time step, s. Default unbounded.
    pub max_step_s: Option<f64>,
    /// Start each HSMAC correction from the flux-consistent line solution. Default true.
    pub hsmac_predictor: Option<bool>,
    /// Beam mode of the full model: "auto", "quasi-static" or "dynamic". Default "auto".
    #[serde(default)]
    pub beam_mode: BeamModeKey,
}

/// `[load]`: the seed's extra loads, for reproducing its parametric study.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSection {
    /// Applied axial tension N (the seed's "hygro-expansion loading" ζ), newtons. Default 0.
    pub axial_tension_n: Option<f64>,
    /// Scale of the fluid-conveying term `m_f u²` (the seed's "dynamic pressure"). Default 1.
    pub dynamic_pressure_scale: Option<f64>,
}
