//! `bmac fit wetting|deflection DATA.csv`: calibrate a paper from measurements (the fitting
//! itself is [`crate::calibrate`]); print the fitted values with their 95 % intervals and
//! correlations, and optionally write a catalog entry and a plot of the fit with its residuals.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand, ValueEnum};
use serde::Serialize;

use super::{load_catalog, to_json, Cli, CliError, Format, Outcome};
use crate::calibrate::data::{self, DataError, Rule};
use crate::calibrate::deflection::{self, Abscissa, DeflectionModel, Parameter, Point, Sign};
use crate::calibrate::entry::{self, Fitted};
use crate::calibrate::{wetting, Fit, FitError};
use crate::design::{Catalog, Design};
use crate::files::atomic::check_writable;
use crate::files::write_atomic;
use crate::materials::{Fluid, Paper};
use crate::output::plot::{write_chart, LineChart, RefLine, Series};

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

fn data_error(e: DataError) -> CliError {
    CliError::Usage(e.to_string())
}

fn fit_error(e: FitError, file: &Path) -> CliError {
    match e {
        FitError::NotConverged(_) => CliError::Failed(format!("{}: {e}", file.display())),
        _ => CliError::Usage(format!("{}: {e}", file.display())),
    }
}

/// Refuse existing outputs before fitting.
fn check_outputs(common: &CommonArgs, stems: &[&str]) -> Result<(), CliError> {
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

/// One parameter in a report.
#[derive(Debug, Serialize)]
struct ParameterReport {
    name: &'static str,
    unit: &'static str,
    value: f64,
    start: f64,
    identifiable: bool,
    /// Why it is not identifiable, with its correlation (null where it is).
    reason: Option<String>,
    std_error: Option<f64>,
    ci95: Option<[f64; 2]>,
}

/// What every fit reports besides its main value.
#[derive(Debug, Serialize)]
struct Statistics {
    rows: usize,
    dof: usize,
    residual_std_mm: f64,
    rms_residual_mm: f64,
    max_abs_residual_mm: f64,
    t_quantile: f64,
    /// Parameter names, the order of `correlation`.
    correlation_names: Vec<&'static str>,
    correlation: Vec<Vec<Option<f64>>>,
    termination: String,
    evaluations: usize,
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

fn statistics(fit: &Fit, names: Vec<&'static str>) -> Statistics {
    let n = fit.residuals.len();
    Statistics {
        rows: n,
        dof: fit.dof,
        residual_std_mm: fit.residual_std,
        rms_residual_mm: (fit.residuals.iter().map(|r| r * r).sum::<f64>() / n as f64).sqrt(),
        max_abs_residual_mm: fit.residuals.iter().fold(0.0, |m, r| m.max(r.abs())),
        t_quantile: fit.t_quantile,
        correlation_names: names,
        correlation: fit.correlation.iter().map(|row| row.iter().map(|v| finite(*v)).collect()).collect(),
        termination: fit.termination.clone(),
        evaluations: fit.evaluations,
    }
}

fn parameter_report(
    (fit, names): (&Fit, &[&str]),
    i: usize,
    name: &'static str,
    unit: &'static str,
    start: f64,
) -> ParameterReport {
    ParameterReport {
        name,
        unit,
        value: fit.values[i],
        start,
        identifiable: fit.identifiable[i],
        reason: fit.unidentified.get(i).cloned().flatten().map(|u| u.describe(names)),
        std_error: finite(fit.std_errors[i]),
        ci95: fit.identifiable[i].then_some([fit.ci95[i].0, fit.ci95[i].1]),
    }
}

/// The catalog and plot files written, for the report.
#[derive(Debug, Default, Serialize)]
struct Written {
    catalog: Option<String>,
    plots: Vec<String>,
}

#[derive(Debug, Serialize)]
struct WettingReport {
    schema: &'static str,
    kind: &'static str,
    data: String,
    /// ψ of the measured liquid, mm²/s.
    washburn_mm2_per_s: f64,
    ci95: [f64; 2],
    std_error: f64,
    fluid: String,
    /// ψ converted to water at 20 °C (the catalog's reference), mm²/s.
    washburn_water_mm2_per_s: f64,
    /// `--incline-deg` (null without it, and so are the four below).
    incline_deg: Option<f64>,
    /// The fitted permeability, m², with its 95 % interval (null if not identifiable).
    permeability_m2: Option<f64>,
    permeability_ci95: Option<[f64; 2]>,
    /// `P_c = ψ φ μ/(2k)` of the measured liquid, Pa, with its 95 % interval.
    capillary_pressure_pa: Option<f64>,
    capillary_pressure_ci95: Option<[f64; 2]>,
    /// The correlation of ψ and k.
    correlation_psi_k: Option<f64>,
    parameters: Vec<ParameterReport>,
    statistics: Statistics,
    warnings: Vec<String>,
    written: Written,
}

/// `ψ` of `fluid` converted to water at 20 °C: `ψ ∝ σ cos θ / μ` (brief, section 2).
fn to_water(washburn: f64, fluid: &Fluid) -> f64 {
    let w = crate::materials::WATER_20C;
    washburn
        * (w.surface_tension / (fluid.surface_tension * fluid.contact_angle.cos()))
        * (fluid.viscosity / w.viscosity)
}

/// A wetting fit: `ψ` alone, or with `k` on an inclined strip.
struct WettingFitted {
    /// Parameters `[ψ]` or `[ψ, k]`.
    fit: Fit,
    /// `ψ` of the measured liquid and its 95 % interval, mm²/s.
    psi: (f64, (f64, f64)),
    /// With `--incline-deg`: the incline in degrees, its model, and the joint fit.
    inclined: Option<(f64, wetting::Incline, wetting::InclinedWettingFit)>,
}

impl WettingFitted {
    /// The fitted front at `times`, mm.
    fn fronts_mm(&self, times: &[f64]) -> Vec<f64> {
        match &self.inclined {
            Some((_, incline, f)) => incline.fronts_mm(self.psi.0, f.permeability_m2.0, times),
            None => times.iter().map(|&t| wetting::front_mm(self.psi.0, t)).collect(),
        }
    }

    /// `k` with its interval, when fitted.
    fn permeability(&self) -> Option<(f64, (f64, f64))> {
        self.inclined.as_ref().filter(|(_, _, f)| f.fit.identifiable[1]).map(|(_, _, f)| f.permeability_m2)
    }
}

/// Fit the fronts: `ψ` on a level strip, `ψ` and `k` with `--incline-deg`.
fn wetting_fit(
    args: &WettingArgs,
    (times, fronts): (&[f64], &[f64]),
    paper: &Paper,
    fluid: &Fluid,
) -> Result<WettingFitted, CliError> {
    let file = &args.common.data;
    let Some(deg) = args.incline_deg else {
        let r = wetting::fit_wetting(times, fronts).map_err(|e| fit_error(e, file))?;
        return Ok(WettingFitted { psi: (r.washburn_mm2_per_s, r.ci95), fit: r.fit, inclined: None });
    };
    if !(deg.is_finite() && (-90.0..=90.0).contains(&deg)) {
        return Err(CliError::Usage(format!("--incline-deg must lie in [-90, 90] degrees, but is {deg}")));
    }
    let incline = wetting::Incline {
        angle: deg.to_radians(),
        density: fluid.density,
        viscosity: fluid.viscosity,
        porosity: paper.porosity,
    };
    let r =
        wetting::fit_inclined_wetting(times, fronts, &incline, paper.permeability).map_err(|e| fit_error(e, file))?;
    Ok(WettingFitted { fit: r.fit.clone(), psi: r.washburn_mm2_per_s, inclined: Some((deg, incline, r)) })
}

/// The warnings of a wetting fit: large residuals, a permeability the fronts cannot give.
fn wetting_warnings(fitted: &WettingFitted, fronts: &[f64]) -> Vec<String> {
    let (fit, largest) = (&fitted.fit, fronts.iter().fold(0.0_f64, |m, v| m.max(*v)));
    let mut warnings = Vec::new();
    if fit.residual_std > 0.1 * largest {
        let model = if fitted.inclined.is_some() { "the inclined front" } else { "l = sqrt(psi t)" };
        warnings.push(format!(
            "the residuals are large ({:.3} mm against a largest front of {largest:.3} mm): the front may not follow {model} (an offset in time, a width change, evaporation)",
            fit.residual_std
        ));
    }
    if let Some((deg, _, f)) = &fitted.inclined {
        if !f.fit.identifiable[1] {
            warnings.push(format!("permeability_m2 cannot be fitted from fronts at {deg} degrees (on a level strip only k P_c enters the front): it is held at {:e}", f.permeability_m2.0));
        } else if f.permeability_m2.1 .1 - f.permeability_m2.1 .0 > f.permeability_m2.0 {
            // ψ and k are always correlated (both speed the early front; 0.97 on a vertical
            // strip whose front climbs half its rise height): the interval says how well.
            warnings.push(format!("the 95 % interval of permeability_m2 is wider than +-50 % (correlation with psi {:.3}): these fronts barely determine it (a front that climbs closer to its rise height, or a steeper strip, would)", f.correlation));
        }
    }
    warnings
}

fn fit_wetting(catalog: &Catalog, args: &WettingArgs) -> Result<Outcome, CliError> {
    let common = &args.common;
    check_outputs(common, &["fit-wetting", "fit-wetting-residuals"])?;
    let (design, paper, fluid, base_name, fluid_name) = wetting_materials(catalog, args)?;
    let table = wetting_table(&common.data)?;
    let (times, fronts) = (table.column("time_s"), table.column("front_mm"));
    let fitted = wetting_fit(args, (times, fronts), &paper, &fluid)?;
    let warnings = wetting_warnings(&fitted, fronts);
    let mut written = Written::default();
    if let (Some(path), Some(name)) = (&common.write_catalog, &common.name) {
        let from = match (&design, catalog.paper.get(&args.paper)) {
            (Some(d), _) => entry::Base::Design(d),
            (None, Some(e)) => entry::Base::Entry(e),
            (None, None) => entry::Base::Unknown,
        };
        let fitted_values = wetting_entry_values(common, &fitted, &fluid, &fluid_name);
        let description = format!("{} calibrated by bmac fit wetting on {}", base_name, common.data.display());
        let text = entry::paper_entry(name, &description, &paper, &base_name, from, &fitted_values);
        write_atomic(path, text.as_bytes(), common.force)?;
        written.catalog = Some(path.display().to_string());
    }
    if let Some(dir) = &common.plot {
        written.plots = wetting_plots(dir, &fitted, times, fronts, common.force)?;
    }
    let report = wetting_report(common, &fitted, (&fluid, fluid_name), (&paper, warnings, written));
    Ok(Outcome::from(match common.format {
        Format::Json => to_json(&report),
        Format::Text => wetting_text(&report),
    }))
}

/// The catalog values a wetting fit measured: `ψ` (converted to water at 20 °C), and `k`
/// where the incline identified it.
fn wetting_entry_values(common: &CommonArgs, fitted: &WettingFitted, fluid: &Fluid, fluid_name: &str) -> Vec<Fitted> {
    let (psi, (lo, hi)) = fitted.psi;
    let incline = fitted.inclined.as_ref().map_or(String::new(), |(deg, _, _)| format!(" at {deg} degrees"));
    let source = format!(
        "bmac fit wetting on {}{incline}: {psi:.6} mm2/s (95 % interval {lo:.6} .. {hi:.6}) in {fluid_name}, converted to water at 20 C",
        common.data.display(),
    );
    let mut out = vec![Fitted { key: "washburn_mm2_per_s", value: to_water(psi, fluid), source }];
    if let Some((k, (lo, hi))) = fitted.permeability() {
        let source = format!(
            "bmac fit wetting on {}{incline}, with psi: {k:.6e} m2 (95 % interval {lo:.6e} .. {hi:.6e})",
            common.data.display()
        );
        out.push(Fitted { key: "permeability_m2", value: k, source });
    }
    out
}

/// The report of a wetting fit.
fn wetting_report(
    common: &CommonArgs,
    fitted: &WettingFitted,
    (fluid, fluid_name): (&Fluid, String),
    (paper, warnings, written): (&Paper, Vec<String>, Written),
) -> WettingReport {
    let fit = &fitted.fit;
    let pair = |(v, (lo, hi)): (f64, (f64, f64))| (v, [lo, hi]);
    let inclined = fitted.inclined.as_ref().map(|(_, _, f)| f);
    let k = fitted.permeability().map(pair);
    let pc = inclined.filter(|f| f.fit.identifiable[1]).map(|f| pair(f.capillary_pressure_pa));
    let all = ["washburn_mm2_per_s", "permeability_m2"];
    let mut parameters = vec![parameter_report((fit, &all), 0, "washburn_mm2_per_s", "mm2/s", fit.values[0])];
    let mut names = vec!["washburn_mm2_per_s"];
    if fitted.inclined.is_some() {
        parameters.push(parameter_report((fit, &all), 1, "permeability_m2", "m2", paper.permeability));
        names.push("permeability_m2");
    }
    WettingReport {
        schema: "bmac.fit-wetting/1",
        kind: "wetting",
        data: common.data.display().to_string(),
        washburn_mm2_per_s: fitted.psi.0,
        ci95: [fitted.psi.1 .0, fitted.psi.1 .1],
        std_error: fit.std_errors[0],
        fluid: fluid_name,
        washburn_water_mm2_per_s: to_water(fitted.psi.0, fluid),
        incline_deg: fitted.inclined.as_ref().map(|(deg, _, _)| *deg),
        permeability_m2: k.map(|v| v.0),
        permeability_ci95: k.map(|v| v.1),
        capillary_pressure_pa: pc.map(|v| v.0),
        capillary_pressure_ci95: pc.map(|v| v.1),
        correlation_psi_k: inclined.filter(|f| f.fit.identifiable[1]).map(|f| f.correlation),
        parameters,
        statistics: statistics(fit, names),
        warnings,
        written,
    }
}

/// The paper and fluid of a wetting fit: a design's, or the catalog's by name; with the names
/// the catalog entry and the report give them.
#[allow(clippy::type_complexity)]
fn wetting_materials(
    catalog: &Catalog,
    args: &WettingArgs,
) -> Result<(Option<Design>, Paper, Fluid, String, String), CliError> {
    Ok(match &args.design {
        Some(path) => {
            let d = crate::design::load(path, catalog)?;
            let (p, f) = (d.inputs.paper, d.inputs.fluid);
            let name = format!("the paper of design {}", path.display());
            let fluid_name = format!("the fluid of design {}", path.display());
            (Some(d), p, f, name, fluid_name)
        }
        None => {
            let paper = catalog_paper(catalog, &args.paper)?;
            let fluid = catalog_fluid(catalog, &args.fluid)?;
            (None, paper, fluid, format!("catalog paper {}", args.paper), args.fluid.clone())
        }
    })
}

/// The measured fronts: `time_s` (not decreasing) and `front_mm`, at least three rows.
fn wetting_table(path: &Path) -> Result<data::Table, CliError> {
    let columns: [(&[&str], Rule); 2] = [(&["time_s"], Rule::NonNegative), (&["front_mm"], Rule::NonNegative)];
    let table = data::read(path, &columns, 3).map_err(data_error)?;
    let times = table.column("time_s");
    if let Some(i) = times.windows(2).position(|w| w[1] < w[0]) {
        return Err(data_error(table.error_at(
            i + 1,
            "time_s",
            format!("times must not decrease, but {} follows {}", times[i + 1], times[i]),
        )));
    }
    Ok(table)
}

/// The measured fronts with the fitted `l = sqrt(psi t)`, and the residuals.
fn wetting_plots(
    dir: &Path,
    fitted: &WettingFitted,
    times: &[f64],
    fronts: &[f64],
    force: bool,
) -> Result<Vec<String>, CliError> {
    let t_max = times.iter().fold(0.0_f64, |m, v| m.max(*v));
    let grid: Vec<f64> = (0..=200).map(|k| t_max * k as f64 / 200.0).collect();
    let curve: Vec<(f64, f64)> = grid.iter().copied().zip(fitted.fronts_mm(&grid)).collect();
    let data_points: Vec<(f64, f64)> = times.iter().copied().zip(fronts.iter().copied()).collect();
    let (title, label) = match fitted.permeability() {
        Some((k, _)) => (
            format!("Wetting front: psi = {:.4} mm^2/s, k = {k:.3e} m^2", fitted.psi.0),
            "fit (inclined Lucas-Washburn)",
        ),
        None => (format!("Wetting front: psi = {:.4} mm^2/s", fitted.psi.0), "fit l = sqrt(psi t)"),
    };
    let chart = LineChart::new(title, "time (s)", "front (mm)")
        .with_series(Series::markers("measured", data_points))
        .with_series(Series::line(label, curve));
    let residuals: Vec<(f64, f64)> = times.iter().copied().zip(fitted.fit.residuals.iter().copied()).collect();
    plots(dir, "fit-wetting", chart, "time (s)", residuals, force)
}

fn catalog_paper(catalog: &Catalog, name: &str) -> Result<Paper, CliError> {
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

fn catalog_fluid(catalog: &Catalog, name: &str) -> Result<Fluid, CliError> {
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
fn plots(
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

/// `v` to six decimals, or six significant digits below 1e-3 (a permeability).
fn decimals(v: f64) -> String {
    if v != 0.0 && v.abs() < 1e-3 {
        format!("{v:.6e}")
    } else {
        format!("{v:.6}")
    }
}

fn interval(ci: Option<[f64; 2]>) -> String {
    match ci {
        Some([lo, hi]) => format!("95 % interval [{}, {}]", decimals(lo), decimals(hi)),
        None => "not identifiable from these data (held at its design value)".into(),
    }
}

fn common_text(out: &mut String, parameters: &[ParameterReport], s: &Statistics, warnings: &[String], w: &Written) {
    for p in parameters {
        out.push_str(&format!("{:<24} {:>14.6e} {:<6} {}\n", p.name, p.value, p.unit, interval(p.ci95)));
    }
    out.push_str(&format!(
        "rows {}  dof {}  residual std {:.4} mm  rms {:.4} mm  max |residual| {:.4} mm  (t quantile {:.3})\n{}\n",
        s.rows, s.dof, s.residual_std_mm, s.rms_residual_mm, s.max_abs_residual_mm, s.t_quantile, s.termination
    ));
    if s.correlation_names.len() > 1 {
        out.push_str("correlation:\n");
        for (name, row) in s.correlation_names.iter().zip(&s.correlation) {
            let cells: Vec<String> =
                row.iter().map(|v| v.map_or_else(|| "     -".to_string(), |v| format!("{v:>6.3}"))).collect();
            out.push_str(&format!("  {name:<24} {}\n", cells.join(" ")));
        }
    }
    for warning in warnings {
        out.push_str(&format!("warning: {warning}\n"));
    }
    if let Some(c) = &w.catalog {
        out.push_str(&format!("wrote catalog entry {c}\n"));
    }
    for p in &w.plots {
        out.push_str(&format!("wrote {p}\n"));
    }
}

fn wetting_text(r: &WettingReport) -> String {
    let mut out = format!(
        "{}: washburn_mm2_per_s = {:.6} mm2/s, 95 % interval [{:.6}, {:.6}] ({}); {:.6} mm2/s for water at 20 C\n",
        r.data, r.washburn_mm2_per_s, r.ci95[0], r.ci95[1], r.fluid, r.washburn_water_mm2_per_s
    );
    if let (Some(deg), Some(k), Some([lo, hi])) = (r.incline_deg, r.permeability_m2, r.permeability_ci95) {
        out.push_str(&format!(
            "at {deg} degrees: permeability_m2 = {k:.6e} m2, 95 % interval [{lo:.6e}, {hi:.6e}]; correlation with psi {:.3}\n",
            r.correlation_psi_k.unwrap_or(f64::NAN)
        ));
        if let (Some(pc), Some([lo, hi])) = (r.capillary_pressure_pa, r.capillary_pressure_ci95) {
            out.push_str(&format!(
                "capillary pressure P_c = {pc:.4} Pa, 95 % interval [{lo:.4}, {hi:.4}] ({})\n",
                r.fluid
            ));
        }
    }
    common_text(&mut out, &r.parameters, &r.statistics, &r.warnings, &r.written);
    out
}

#[derive(Debug, Serialize)]
struct DeflectionReport {
    schema: &'static str,
    kind: &'static str,
    data: String,
    design: String,
    point: &'static str,
    /// Whether the data were negated into bmac's convention (positive toward the tape).
    negated: bool,
    abscissa: String,
    hygro_strain_max: f64,
    ci95: [f64; 2],
    std_error: f64,
    parameters: Vec<ParameterReport>,
    statistics: Statistics,
    warnings: Vec<String>,
    written: Written,
}

fn fit_deflection(catalog: &Catalog, args: &DeflectionArgs) -> Result<Outcome, CliError> {
    let common = &args.common;
    check_outputs(common, &["fit-deflection", "fit-deflection-residuals"])?;
    let parameters = deflection_parameters(&args.fit)?;
    let design = crate::design::load(&args.design, catalog)?;
    let columns: [(&[&str], Rule); 2] =
        [(&["wetted_length_mm", "time_s"], Rule::NonNegative), (&["deflection_mm"], Rule::Finite)];
    let table = data::read(&common.data, &columns, parameters.len() + 2).map_err(data_error)?;
    let (x_name, x, abscissa) = deflection_abscissa(&table, &design)?;
    let mut deflections = table.column("deflection_mm").to_vec();
    let (negated, sign_warning) = deflection::orient(&mut deflections, args.sign.into());
    let mut warnings: Vec<String> = sign_warning.into_iter().collect();
    let point = Point::from(args.point);
    if point == Point::Front && design.spec.feed_side == crate::sim::FeedSide::Tip {
        warnings.push("fed at the tip, the point at the front does not move (the dry part by the clamp stays straight): use --point tip".into());
    }
    let model = DeflectionModel { design: &design, catalog, point, parameters: parameters.clone() };
    let result = deflection::fit_deflection(&model, &abscissa, &deflections).map_err(|e| fit_error(e, &common.data))?;
    let fit = &result.fit;
    let names: Vec<&'static str> = parameters.iter().map(|p| p.name()).collect();
    warnings.extend(fit_warnings(fit, &parameters, &names));
    let point_name = point.name();
    let units: Vec<&'static str> =
        parameters.iter().map(|p| if *p == Parameter::ModulusWet { "MPa" } else { "-" }).collect();
    let mut written = Written::default();
    if let (Some(path), Some(name)) = (&common.write_catalog, &common.name) {
        write_deflection_entry(path, name, args, &design, (&parameters, fit), point_name)?;
        written.catalog = Some(path.display().to_string());
    }
    if let Some(dir) = &common.plot {
        written.plots = deflection_plots(dir, &model, &result, &x, &x_name, &deflections, common.force)?;
    }
    let names: Vec<&str> = parameters.iter().map(|p| p.name()).collect();
    let parameter_reports: Vec<ParameterReport> = parameters
        .iter()
        .enumerate()
        .map(|(i, p)| parameter_report((fit, &names), i, p.name(), units[i], p.value_in(&design)))
        .collect();
    let report = DeflectionReport {
        schema: "bmac.fit-deflection/1",
        kind: "deflection",
        data: common.data.display().to_string(),
        design: args.design.display().to_string(),
        point: point_name,
        negated,
        abscissa: x_name,
        hygro_strain_max: fit.values[0],
        ci95: [fit.ci95[0].0, fit.ci95[0].1],
        std_error: fit.std_errors[0],
        parameters: parameter_reports,
        statistics: statistics(fit, names),
        warnings,
        written,
    };
    Ok(Outcome::from(match common.format {
        Format::Json => to_json(&report),
        Format::Text => deflection_text(&report),
    }))
}

impl From<SignArg> for Sign {
    fn from(arg: SignArg) -> Self {
        match arg {
            SignArg::Auto => Sign::Auto,
            SignArg::Positive => Sign::Positive,
            SignArg::Negative => Sign::Negative,
        }
    }
}

impl From<PointArg> for Point {
    fn from(arg: PointArg) -> Self {
        match arg {
            PointArg::Tip => Point::Tip,
            PointArg::Front => Point::Front,
        }
    }
}

/// The parameters `--fit` names, with `hygro_strain_max` always first, in catalog order.
fn deflection_parameters(names: &[String]) -> Result<Vec<Parameter>, CliError> {
    let mut parameters = vec![Parameter::HygroStrainMax];
    for name in names {
        let p = Parameter::parse(name).ok_or_else(|| {
            CliError::Usage(format!(
                "--fit takes A (hygro_strain_exponent) and modulus_wet (modulus_wet_mpa), but one is `{name}`"
            ))
        })?;
        if !parameters.contains(&p) {
            parameters.push(p);
        }
    }
    parameters.sort_by_key(|p| Parameter::ALL.iter().position(|q| q == p));
    Ok(parameters)
}

/// The data's abscissa (`wetted_length_mm`, which must not exceed the strip, or `time_s`) in SI.
fn deflection_abscissa(table: &data::Table, design: &Design) -> Result<(String, Vec<f64>, Abscissa), CliError> {
    let x_name = table.names[0].clone();
    let x = table.column(&x_name).to_vec();
    let abscissa = if x_name == "time_s" {
        Abscissa::Time(x.clone())
    } else {
        let length_mm = design.spec.strip_length * 1e3;
        if let Some(i) = x.iter().position(|l| *l > length_mm * (1.0 + 1e-12)) {
            return Err(data_error(table.error_at(
                i,
                &x_name,
                format!("the wetted length must not exceed the strip's {length_mm} mm, but is {}", x[i]),
            )));
        }
        Abscissa::WettedLength(x.iter().map(|l| l * 1e-3).collect())
    };
    Ok((x_name, x, abscissa))
}

/// Warnings for parameters the data cannot fit and for pairs they cannot separate.
fn fit_warnings(fit: &Fit, parameters: &[Parameter], names: &[&str]) -> Vec<String> {
    let mut warnings = Vec::new();
    for (i, p) in parameters.iter().enumerate() {
        if !fit.identifiable[i] {
            let why = match (p, fit.unidentified[i].as_ref()) {
                (Parameter::Exponent, _) => "behind bmac's sharp front the paper is saturated (a = 1), so eps_h = eps_max a^A does not depend on A".to_string(),
                (_, Some(reason)) => reason.describe(names),
                _ => "the modelled deflection does not change with it".to_string(),
            };
            warnings.push(format!(
                "{} cannot be fitted from deflection data: {why}; it is held at {}",
                p.name(),
                fit.values[i]
            ));
        }
    }
    for i in 0..parameters.len() {
        for j in (i + 1)..parameters.len() {
            let c = fit.correlation[i][j];
            if c.abs() > 0.95 {
                warnings.push(format!(
                    "{} and {} are correlated at {c:.3}: these data cannot separate them (see the correlation matrix)",
                    names[i], names[j]
                ));
            }
        }
    }
    warnings
}

/// The calibrated paper as a catalog entry, with each fitted value's provenance.
fn write_deflection_entry(
    path: &Path,
    name: &str,
    args: &DeflectionArgs,
    design: &Design,
    (parameters, fit): (&[Parameter], &Fit),
    point_name: &str,
) -> Result<(), CliError> {
    let common = &args.common;
    let fitted: Vec<Fitted> = parameters
        .iter()
        .enumerate()
        .filter(|(i, _)| fit.identifiable[*i])
        .map(|(i, p)| Fitted {
            key: p.name(),
            value: fit.values[i],
            source: format!(
                "bmac fit deflection on {} ({} point, design {}): {:.6e} (95 % interval {:.6e} .. {:.6e})",
                common.data.display(),
                point_name,
                args.design.display(),
                fit.values[i],
                fit.ci95[i].0,
                fit.ci95[i].1
            ),
        })
        .collect();
    let grade = design.catalog_entries.iter().find(|(s, _)| s == "paper").map(|(_, n)| n.clone());
    let base_name = grade.map_or_else(|| "the design's paper".to_string(), |g| format!("catalog paper {g}"));
    let description = format!("{base_name} calibrated by bmac fit deflection on {}", common.data.display());
    let text =
        entry::paper_entry(name, &description, &design.inputs.paper, &base_name, entry::Base::Design(design), &fitted);
    write_atomic(path, text.as_bytes(), common.force)?;
    Ok(())
}

fn deflection_text(report: &DeflectionReport) -> String {
    let mut out = format!(
        "{}: hygro_strain_max = {:.6e}, 95 % interval [{:.6e}, {:.6e}] ({} point, design {}{})\n",
        report.data,
        report.hygro_strain_max,
        report.ci95[0],
        report.ci95[1],
        report.point,
        report.design,
        if report.negated { ", data negated" } else { "" }
    );
    common_text(&mut out, &report.parameters, &report.statistics, &report.warnings, &report.written);
    out
}

fn deflection_plots(
    dir: &Path,
    model: &DeflectionModel,
    result: &deflection::DeflectionFit,
    x: &[f64],
    x_name: &str,
    deflections: &[f64],
    force: bool,
) -> Result<Vec<String>, CliError> {
    let time = x_name == "time_s";
    let x_max = x.iter().fold(0.0_f64, |m, v| m.max(*v));
    let xs: Vec<f64> = (0..=200).map(|k| x_max * k as f64 / 200.0).collect();
    let lengths =
        if time { model.wetted_lengths(&Abscissa::Time(xs.clone())) } else { xs.iter().map(|l| l * 1e-3).collect() };
    let curve = model.travel_mm(&result.fit.values, &lengths).map_err(CliError::Failed)?;
    let x_label = if time { "time (s)" } else { "wetted length (mm)" };
    let chart = LineChart::new(
        format!("Deflection of the {} point: eps_max = {:.5}", model.point.name(), result.fit.values[0]),
        x_label,
        "travel toward the tape (mm)",
    )
    .with_series(Series::markers("measured", x.iter().copied().zip(deflections.iter().copied()).collect()))
    .with_series(Series::line("fit (reduced model)", xs.into_iter().zip(curve).collect()));
    let residuals = x.iter().copied().zip(result.fit.residuals.iter().copied()).collect();
    plots(dir, "fit-deflection", chart, x_label, residuals, force)
}
