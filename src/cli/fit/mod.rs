//! `bmac fit wetting|deflection DATA.csv`: calibrate a paper from measurements (the fitting
//! itself is [`crate::calibrate`]); print the fitted values with their 95 % intervals and
//! correlations, and optionally write a catalog entry and a plot of the fit with its residuals.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand, ValueEnum};

use super::{load_catalog, Cli, CliError, Format, Outcome};
use crate::calibrate::data::DataError;
use crate::calibrate::{entry, FitError};
use crate::design::Catalog;
use crate::files::atomic::check_writable;
use crate::materials::{Fluid, Paper};
use crate::output::plot::{write_chart, LineChart, RefLine, Series};

mod deflection;
mod wetting;

use deflection::fit_deflection;
use wetting::fit_wetting;

/// Arguments of `bmac fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// What to fit.
    #[command(subcommand)]
    pub what: FitCommand,
}

/// The fits.
#[derive(Debug, Subcommand)]
pub enum FitCommand {
    /// The Lucas–Washburn coefficient from a wetting front (columns `time_s`, `front_mm`).
    Wetting(WettingArgs),
    /// The hygro strain (and optionally A and the wet modulus) from a deflection curve
    /// (columns `wetted_length_mm` or `time_s`, and `deflection_mm`).
    Deflection(DeflectionArgs),
}

/// Options shared by the fits.
#[derive(Debug, Args)]
pub struct CommonArgs {
    /// The measurements (CSV with a header row).
    pub data: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Write a plot of the fit and of its residuals (SVG and PNG) into this directory.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// Write a catalog file with the calibrated paper (load it with `--catalog FILE`).
    #[arg(long, value_name = "FILE", requires = "name")]
    pub write_catalog: Option<PathBuf>,
    /// Name of the calibrated paper in the catalog file.
    #[arg(long, value_name = "NAME")]
    pub name: Option<String>,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
}

/// Arguments of `bmac fit wetting`.
#[derive(Debug, Args)]
pub struct WettingArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// A design whose paper and fluid the measurement used (the catalog entry starts from its
    /// paper, and `ψ` is converted to water at 20 °C from its fluid).
    #[arg(long, value_name = "D.toml", conflicts_with_all = ["paper", "fluid"])]
    pub design: Option<PathBuf>,
    /// Without --design: the catalog paper the catalog entry starts from.
    #[arg(long, value_name = "GRADE", default_value = "whatman-41")]
    pub paper: String,
    /// Without --design: the catalog fluid of the measurement.
    #[arg(long, value_name = "KIND", default_value = "water-20c")]
    pub fluid: String,
    /// The strip's incline during the measurement, degrees (the front climbs for > 0; 90:
    /// vertical): fits the permeability (hence P_c) together with ψ, starting from the paper's.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub incline_deg: Option<f64>,
}

/// The sign convention of deflection data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SignArg {
    /// Negative if every value is <= 0 (with a warning), else positive.
    Auto,
    /// Positive toward the tape side.
    Positive,
    /// Negative toward the tape side (seed Table 3).
    Negative,
}

/// The measured point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PointArg {
    /// The free end.
    Tip,
    /// The strip point at the wetting front.
    Front,
}

/// Arguments of `bmac fit deflection`.
#[derive(Debug, Args)]
pub struct DeflectionArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// The design of the measured strip (geometry, tape, feed, loads; the starting values).
    #[arg(long, value_name = "D.toml")]
    pub design: PathBuf,
    /// Which point was measured.
    #[arg(long, value_enum)]
    pub point: PointArg,
    /// Sign convention of `deflection_mm`.
    #[arg(long, value_enum, default_value_t = SignArg::Auto)]
    pub sign: SignArg,
    /// Extra parameters to fit besides hygro_strain_max: `A` (hygro_strain_exponent),
    /// `modulus_wet` (modulus_wet_mpa), comma-separated.
    #[arg(long, value_name = "A,modulus_wet", value_delimiter = ',')]
    pub fit: Vec<String>,
}

/// Run `bmac fit`.
pub fn execute(cli: &Cli, args: &FitArgs) -> Result<Outcome, CliError> {
    let catalog = load_catalog(cli)?;
    match &args.what {
        FitCommand::Wetting(a) => fit_wetting(&catalog, a),
        FitCommand::Deflection(a) => fit_deflection(&catalog, a),
    }
}

pub(super) fn data_error(e: DataError) -> CliError {
    CliError::Usage(e.to_string())
}

pub(super) fn fit_error(e: FitError, file: &Path) -> CliError {
    match e {
        FitError::NotConverged(_) => CliError::Failed(format!("{}: {e}", file.display())),
        _ => CliError::Usage(format!("{}: {e}", file.display())),
    }
}

/// Refuse existing outputs before fitting.
pub(super) fn check_outputs(common: &CommonArgs, stems: &[&str]) -> Result<(), CliError> {
    if let Some(name) = &common.name {
        if !entry::valid_name(name) {
            return Err(CliError::Usage(format!("--name must be letters, digits, '-' or '_', but is `{name}`")));
        }
    }
    if let Some(path) = &common.write_catalog {
        check_writable(path, common.force)?;
    }
    if let Some(dir) = &common.plot {
        for stem in stems {
            for ext in ["svg", "png"] {
                let path = dir.join(format!("{stem}.{ext}"));
                if path.exists() && !common.force {
                    return Err(crate::files::atomic::WriteError::Exists(path).into());
                }
            }
        }
    }
    Ok(())
}

pub(super) fn catalog_paper(catalog: &Catalog, name: &str) -> Result<Paper, CliError> {
    let entry = catalog
        .paper
        .get(name)
        .ok_or_else(|| CliError::Usage(format!("unknown paper `{name}` (see `bmac materials`)")))?;
    let values = entry.values();
    let mut si = [0.0; 9];
    for (k, (key, v)) in crate::design::keys::PAPER.iter().zip(values).enumerate() {
        si[k] = v.value * key.to_si;
    }
    Ok(Paper::from_si(si))
}

pub(super) fn catalog_fluid(catalog: &Catalog, name: &str) -> Result<Fluid, CliError> {
    let entry = catalog
        .fluid
        .get(name)
        .ok_or_else(|| CliError::Usage(format!("unknown fluid `{name}` (see `bmac materials`)")))?;
    let mut si = [0.0; 5];
    for (k, (key, v)) in crate::design::keys::FLUID.iter().zip(entry.values()).enumerate() {
        si[k] = v.value * key.to_si;
    }
    Ok(Fluid::from_si(si))
}

/// Write the fit chart and its residual chart into `dir`.
pub(super) fn plots(
    dir: &Path,
    stem: &str,
    chart: LineChart,
    x_label: &str,
    residuals: Vec<(f64, f64)>,
    force: bool,
) -> Result<Vec<String>, CliError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::Failed(format!("cannot create the plot directory {}: {e}", dir.display())))?;
    let residual_chart = LineChart::new(format!("{} - residuals", chart.title), x_label, "measured - fit (mm)")
        .with_series(Series::markers("residual", residuals))
        .with_hline(RefLine::new(0.0, "zero"));
    let mut out = Vec::new();
    for (s, c) in [(stem.to_string(), chart), (format!("{stem}-residuals"), residual_chart)] {
        let paths = write_chart(dir, &s, &c.into(), force)?;
        out.extend(paths.iter().map(|p| p.display().to_string()));
    }
    Ok(out)
}
