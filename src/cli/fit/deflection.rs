//! `bmac fit deflection`: the hygroscopic strain (and optionally the wet modulus) from the
//! strip's deflections against wetted length or time.

use std::path::Path;

use super::{check_outputs, data_error, fit_error, plots, DeflectionArgs, PointArg, SignArg};
use crate::calibrate::data::{self, Rule};
use crate::calibrate::deflection::{self, Abscissa, DeflectionModel, Parameter, Point, Sign};
use crate::calibrate::entry::{self, Fitted};
use crate::calibrate::Fit;
use crate::cli::{to_json, CliError, Format, Outcome};
use crate::design::{Catalog, Design};
use crate::files::write_atomic;
use crate::output::fit::{deflection_text, parameter_report, statistics, DeflectionReport, ParameterReport, Written};
use crate::output::plot::{LineChart, Series};

pub(super) fn fit_deflection(catalog: &Catalog, args: &DeflectionArgs) -> Result<Outcome, CliError> {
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
    warnings.extend(deflection::deflection_warnings(fit, &parameters, &names));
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
    let curve = model.travel_mm(&result.fit.values, &lengths).map_err(|e| CliError::Failed(e.to_string()))?;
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
