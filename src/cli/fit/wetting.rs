//! `bmac fit wetting`: ψ from fronts against time, and with `--incline-deg` the permeability
//! too.

use std::path::Path;

use super::{catalog_fluid, catalog_paper, check_outputs, data_error, fit_error, plots, CommonArgs, WettingArgs};
use crate::calibrate::data::{self, Rule};
use crate::calibrate::entry::{self, Fitted};
use crate::calibrate::{wetting, Fit};
use crate::cli::{to_json, CliError, Format, Outcome};
use crate::design::{Catalog, Design};
use crate::files::write_atomic;
use crate::materials::laws::washburn_in_water;
use crate::materials::{Fluid, Paper};
use crate::output::fit::{parameter_report, statistics, wetting_text, WettingReport, Written};
use crate::output::plot::{LineChart, Series};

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

pub(super) fn fit_wetting(catalog: &Catalog, args: &WettingArgs) -> Result<Outcome, CliError> {
    let common = &args.common;
    check_outputs(common, &["fit-wetting", "fit-wetting-residuals"])?;
    let (design, paper, fluid, base_name, fluid_name) = wetting_materials(catalog, args)?;
    let table = wetting_table(&common.data)?;
    let (times, fronts) = (table.column("time_s"), table.column("front_mm"));
    let fitted = wetting_fit(args, (times, fronts), &paper, &fluid)?;
    let inclined = fitted.inclined.as_ref().map(|(deg, _, f)| (*deg, f));
    let warnings = wetting::wetting_warnings(&fitted.fit, inclined, fronts);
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
    let mut out = vec![Fitted { key: "washburn_mm2_per_s", value: washburn_in_water(psi, fluid), source }];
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
        washburn_water_mm2_per_s: washburn_in_water(fitted.psi.0, fluid),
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
