//! The reports of `bmac fit` (`src/cli/fit/`): the fitted parameters with their intervals,
//! the fit's statistics and correlations, as JSON-serialisable structs and as text. They format
//! a [`Fit`]; the fitting itself is [`crate::calibrate`].

use serde::Serialize;

use crate::calibrate::Fit;

/// One parameter in a report.
#[derive(Debug, Serialize)]
pub struct ParameterReport {
    pub name: &'static str,
    pub unit: &'static str,
    pub value: f64,
    pub start: f64,
    pub identifiable: bool,
    /// Why it is not identifiable, with its correlation (null where it is).
    pub reason: Option<String>,
    pub std_error: Option<f64>,
    pub ci95: Option<[f64; 2]>,
}

/// What every fit reports besides its main value.
#[derive(Debug, Serialize)]
pub struct Statistics {
    pub rows: usize,
    pub dof: usize,
    pub residual_std_mm: f64,
    pub rms_residual_mm: f64,
    pub max_abs_residual_mm: f64,
    pub t_quantile: f64,
    /// Parameter names, the order of `correlation`.
    pub correlation_names: Vec<&'static str>,
    pub correlation: Vec<Vec<Option<f64>>>,
    pub termination: String,
    pub evaluations: usize,
}

pub fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

pub fn statistics(fit: &Fit, names: Vec<&'static str>) -> Statistics {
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
        termination: fit.termination.to_string(),
        evaluations: fit.evaluations,
    }
}

pub fn parameter_report(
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
pub struct Written {
    pub catalog: Option<String>,
    pub plots: Vec<String>,
}

#[derive(Debug, Serialize)]
pub struct WettingReport {
    pub schema: &'static str,
    pub kind: &'static str,
    pub data: String,
    /// ψ of the measured liquid, mm²/s.
    pub washburn_mm2_per_s: f64,
    pub ci95: [f64; 2],
    pub std_error: f64,
    pub fluid: String,
    /// ψ converted to water at 20 °C (the catalog's reference), mm²/s.
    pub washburn_water_mm2_per_s: f64,
    /// `--incline-deg` (null without it, and so are the four below).
    pub incline_deg: Option<f64>,
    /// The fitted permeability, m², with its 95 % interval (null if not identifiable).
    pub permeability_m2: Option<f64>,
    pub permeability_ci95: Option<[f64; 2]>,
    /// `P_c = ψ φ μ/(2k)` of the measured liquid, Pa, with its 95 % interval.
    pub capillary_pressure_pa: Option<f64>,
    pub capillary_pressure_ci95: Option<[f64; 2]>,
    /// The correlation of ψ and k.
    pub correlation_psi_k: Option<f64>,
    pub parameters: Vec<ParameterReport>,
    pub statistics: Statistics,
    pub warnings: Vec<String>,
    pub written: Written,
}

/// `v` to six decimals, or six significant digits below 1e-3 (a permeability).
pub fn decimals(v: f64) -> String {
    if v != 0.0 && v.abs() < 1e-3 {
        format!("{v:.6e}")
    } else {
        format!("{v:.6}")
    }
}

pub fn interval(ci: Option<[f64; 2]>) -> String {
    match ci {
        Some([lo, hi]) => format!("95 % interval [{}, {}]", decimals(lo), decimals(hi)),
        None => "not identifiable from these data (held at its design value)".into(),
    }
}

pub fn common_text(out: &mut String, parameters: &[ParameterReport], s: &Statistics, warnings: &[String], w: &Written) {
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

pub fn wetting_text(r: &WettingReport) -> String {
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
pub struct DeflectionReport {
    pub schema: &'static str,
    pub kind: &'static str,
    pub data: String,
    pub design: String,
    pub point: &'static str,
    /// Whether the data were negated into bmac's convention (positive toward the tape).
    pub negated: bool,
    pub abscissa: String,
    pub hygro_strain_max: f64,
    pub ci95: [f64; 2],
    pub std_error: f64,
    pub parameters: Vec<ParameterReport>,
    pub statistics: Statistics,
    pub warnings: Vec<String>,
    pub written: Written,
}

pub fn deflection_text(report: &DeflectionReport) -> String {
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
