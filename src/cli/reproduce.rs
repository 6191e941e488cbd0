//! `bmac reproduce [--out DIR] [--format json]`: rerun the seed paper's results (Kumar et al.,
//! *Micro* 2023, 3, 785) with bmac's corrected model and print each beside the paper's number,
//! with the difference: Table 3 (deflection against wetted length), Fig. 7 (wetted length
//! against time, with the Lucas–Washburn coefficient fitted to the solver's own front), the
//! trends of Figs. 10–13, and Table 1's groups with the paper's `Σ E_i I_i` and with the bonded
//! section. `docs/errata.md` lists what bmac does instead where the paper is wrong.
//!
//! The seed design is compiled in (`designs/seed-bmac.toml`), so the command runs anywhere.

use std::path::{Path, PathBuf};

use clap::Args;
use serde::Serialize;

use super::{to_json, CliError, Format, Outcome};
use crate::analytic::SEED_TABLE3;
use crate::beam::statics::StaticSolver;
use crate::calibrate::wetting;
use crate::design::{Catalog, SourceFile};
use crate::files::folder::check_folder;
use crate::files::{occupied, write_atomic};
use crate::materials::section::{seed_groups, BilayerSection, Layer};
use crate::materials::GRAVITY;
use crate::output::plot::{write_chart, Chart, LineChart, RefLine, Series};
use crate::sim::{self, strip::StripModel, Fidelity, ReducedModel, Request, RunOptions, ValveSpec};

/// Named curves of one figure: `(figure stem, [(legend, centreline points)])`.
type Shapes = Vec<(String, Vec<(String, Vec<(f64, f64)>)>)>;

/// The seed design, compiled in.
const SEED_DESIGN: &str = include_str!("../../designs/seed-bmac.toml");

/// Arguments of `bmac reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Write the plots (SVG and PNG) and `reproduce.json` into this directory.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Overwrite existing files in --out.
    #[arg(long)]
    pub force: bool,
}

/// One row of Table 3.
#[derive(Debug, Serialize)]
struct Table3Row {
    wetted_length_mm: f64,
    /// The paper's deflection magnitude (it prints it negative), mm.
    paper_mm: f64,
    /// bmac: travel of the point at the front, fed at the clamp, mm.
    model_mm: f64,
    difference_mm: f64,
    /// bmac: the tip of the clamp-fed strip (which does not fit), mm.
    tip_clamp_fed_mm: f64,
}

#[derive(Debug, Serialize)]
struct Table3 {
    point: &'static str,
    feed: &'static str,
    /// What was chosen to fit: no value is fitted, but the feed side and the point are.
    chosen_to_fit: &'static str,
    rows: Vec<Table3Row>,
    rms_mm: f64,
    max_error_mm: f64,
    /// The physics brief's reference RMS of the exact arc.
    brief_rms_mm: f64,
    /// RMS of the clamp-fed tip, for comparison (the brief: > 1 mm).
    tip_clamp_fed_rms_mm: f64,
    wet_radius_mm: f64,
    fitted_hygro_strain_max: Option<f64>,
    fitted_ci95: Option<[f64; 2]>,
}

#[derive(Debug, Serialize)]
struct Fig7 {
    /// What this is: a consistency check of the solver, not a comparison with measured data.
    check: &'static str,
    /// The paper's Lucas–Washburn coefficient, mm²/s.
    paper_lw_mm2_per_s: f64,
    /// The paper's "C/D" of its CFD model (not the same quantity: brief, section 2).
    paper_cfd_value: f64,
    /// ψ fitted to bmac's HSMAC front (cells on the strip), mm²/s.
    solver_fit_mm2_per_s: f64,
    solver_fit_ci95: [f64; 2],
    difference_from_paper_lw: f64,
    relative_difference_from_paper_lw: f64,
    difference_from_paper_cfd: f64,
    cells: usize,
    /// Largest |HSMAC − √(ψ t)| over the samples, mm.
    max_front_difference_mm: f64,
    full_wet_time_s: f64,
    full_wet_time_lw_s: f64,
    /// (time s, HSMAC wetted length mm, Lucas–Washburn mm).
    samples: Vec<[f64; 3]>,
}

#[derive(Debug, Serialize)]
struct Trend {
    figure: &'static str,
    varies: &'static str,
    parameter: Vec<f64>,
    /// Tip travel of the (fully wet or mid-wetting) strip, mm.
    tip_travel_mm: Vec<f64>,
    paper_trend: &'static str,
    model_trend: String,
    agrees: bool,
    note: String,
}

#[derive(Debug, Serialize)]
struct Groups {
    zeta: f64,
    eta_s2: f64,
    q_per_m: f64,
    flexural_rigidity_n_m2: f64,
    axial_rigidity_n: f64,
    strain: f64,
    mass_per_length_kg_m: f64,
}

#[derive(Debug, Serialize)]
struct Table1 {
    /// The paper's groups as printed (its r_F = Σ E_i I_i, its ε_o = 2.5e-6 and its misprinted
    /// densities 1.44e-3 and 85e-3 kg/m³).
    paper_literal: Groups,
    /// The paper's Σ E_i I_i with the corrected inputs (ε_max = 0.008, tape 1440 kg/m³, paper
    /// 85 g/m², the liquid in the pores).
    sum_ei: Groups,
    /// The bonded transformed section about the modulus-weighted neutral axis (bmac).
    bonded: Groups,
    rigidity_ratio_bonded_over_sum: f64,
    paper_values_printed: bool,
    explanation: &'static str,
}

#[derive(Debug, Serialize)]
struct Report {
    schema: &'static str,
    table3: Table3,
    fig7: Fig7,
    trends: Vec<Trend>,
    table1: Table1,
    files: Vec<String>,
}

fn seed() -> Result<crate::design::Design, CliError> {
    Ok(crate::design::parse(&SourceFile::new("designs/seed-bmac.toml", SEED_DESIGN.into()), &Catalog::builtin())?)
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = values.collect();
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

/// What Table 3's comparison fixed to fit the paper's numbers.
const TABLE3_CHOICE: &str = "no value is fitted to Table 3, but the feed side (the clamp) and the point compared (the strip point at the front, not the tip) were chosen because they fit it: the paper does not say which it measured";

fn table3(spec: &ValveSpec) -> Table3 {
    let model = ReducedModel::new(spec);
    let rows: Vec<Table3Row> = SEED_TABLE3
        .iter()
        .map(|&(l, w)| {
            let t = model.travel(l * 1e-3).expect("the unloaded seed strip has closed-form arcs");
            let model_mm = t.front_point * 1e3;
            Table3Row {
                wetted_length_mm: l,
                paper_mm: 0.0 - w,
                model_mm,
                difference_mm: model_mm - (-w),
                tip_clamp_fed_mm: t.tip * 1e3,
            }
        })
        .collect();
    let design = seed().ok();
    let fitted = design.as_ref().and_then(|d| {
        let catalog = Catalog::builtin();
        let m = crate::calibrate::deflection::DeflectionModel {
            design: d,
            catalog: &catalog,
            point: crate::calibrate::deflection::Point::Front,
            parameters: vec![crate::calibrate::deflection::Parameter::HygroStrainMax],
        };
        let lengths: Vec<f64> = SEED_TABLE3.iter().map(|(l, _)| l * 1e-3).collect();
        let d: Vec<f64> = SEED_TABLE3.iter().map(|(_, w)| -w).collect();
        crate::calibrate::deflection::fit_deflection(
            &m,
            &crate::calibrate::deflection::Abscissa::WettedLength(lengths),
            &d,
        )
        .ok()
    });
    Table3 {
        point: "front",
        feed: "clamp",
        chosen_to_fit: TABLE3_CHOICE,
        rms_mm: rms(rows.iter().map(|r| r.difference_mm)),
        max_error_mm: rows.iter().fold(0.0, |m, r| m.max(r.difference_mm.abs())),
        brief_rms_mm: 0.08,
        tip_clamp_fed_rms_mm: rms(rows.iter().map(|r| r.tip_clamp_fed_mm - r.paper_mm)),
        wet_radius_mm: 1e3 / model.strip().wet.section.eigencurvature,
        fitted_hygro_strain_max: fitted.as_ref().map(|f| f.fit.values[0]),
        fitted_ci95: fitted.as_ref().map(|f| [f.fit.ci95[0].0, f.fit.ci95[0].1]),
        rows,
    }
}

/// What Fig. 7's number is.
const FIG7_CHECK: &str = "a consistency check, not a comparison with data: bmac's HSMAC front is run with the paper's psi (the catalog's 8.344 mm^2/s) and psi is fitted back to it, so agreement shows that the solver reproduces the Lucas-Washburn front it is given; the paper's measured fronts are not tabulated";

fn fig7(spec: &ValveSpec) -> Result<Fig7, CliError> {
    let psi = spec.laminate.paper.washburn_water * 1e6;
    // The paper's printed value (the catalog's, which is the same number in SI).
    let paper_psi = 8.344;
    let reduced = ReducedModel::new(spec);
    let full_wet_lw = reduced.time_at_wetted_length(spec.strip_length);
    let mut full = spec.clone();
    full.fidelity = Fidelity::Full;
    full.t_end = full_wet_lw * 1.02;
    let times: Vec<f64> = (1..=96).map(|k| 0.5 * k as f64).filter(|t| *t <= full_wet_lw).collect();
    let options =
        RunOptions { stop_at_actuation: false, request: Request { series_times: times.clone(), ..Request::default() } };
    let (result, recording) = sim::plan(&full, &options)?.run(&options);
    if !result.status.is_ok() {
        return Err(CliError::Failed(format!("the HSMAC run of Fig. 7 failed: {}", result.status.name())));
    }
    let t: Vec<f64> = recording.series.iter().map(|r| r.time).collect();
    let l: Vec<f64> = recording.series.iter().map(|r| r.wetted_length * 1e3).collect();
    let f = wetting::fit_wetting(&t, &l).map_err(|e| CliError::Failed(format!("fitting the HSMAC front: {e}")))?;
    let samples: Vec<[f64; 3]> = t.iter().zip(&l).map(|(&t, &l)| [t, l, wetting::front_mm(psi, t)]).collect();
    Ok(Fig7 {
        check: FIG7_CHECK,
        paper_lw_mm2_per_s: paper_psi,
        paper_cfd_value: 9.0,
        solver_fit_mm2_per_s: f.washburn_mm2_per_s,
        solver_fit_ci95: [f.ci95.0, f.ci95.1],
        difference_from_paper_lw: f.washburn_mm2_per_s - paper_psi,
        relative_difference_from_paper_lw: (f.washburn_mm2_per_s - paper_psi) / paper_psi,
        difference_from_paper_cfd: f.washburn_mm2_per_s - 9.0,
        cells: full.cells,
        max_front_difference_mm: samples.iter().fold(0.0, |m, s| m.max((s[1] - s[2]).abs())),
        full_wet_time_s: result.full_wet_time.unwrap_or(f64::NAN),
        full_wet_time_lw_s: full_wet_lw,
        samples,
    })
}

/// Tip travel and centreline `(x, z)` (mm) of a strip of length `length` with uniform curvature.
fn arc(curvature: f64, length: f64) -> (f64, Vec<(f64, f64)>) {
    let points = (0..=100)
        .map(|k| {
            let s = length * k as f64 / 100.0;
            let (x, z) = if curvature == 0.0 {
                (s, 0.0)
            } else {
                ((curvature * s).sin() / curvature, (1.0 - (curvature * s).cos()) / curvature)
            };
            (x * 1e3, z * 1e3)
        })
        .collect::<Vec<_>>();
    (points.last().map_or(0.0, |p| p.1), points)
}

fn increasing(v: &[f64]) -> bool {
    v.windows(2).all(|w| w[1] >= w[0]) && v.last() > v.first()
}

/// The trends of Figs. 10–13, with the centrelines of Figs. 10, 12 and 13 for the plots.
/// The strain levels and saturations of the uniform-strip trends.
const LEVELS: [f64; 6] = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0];

fn trends(spec: &ValveSpec) -> (Vec<Trend>, Shapes) {
    let mut strip = UniformStrip { spec, shapes: Vec::new() };
    let out = vec![fig10(&mut strip), fig11(spec), fig12(&mut strip), fig13(&mut strip)];
    (out, strip.shapes)
}

/// A strip wetted uniformly: its tip travel and shape for each of [`LEVELS`].
struct UniformStrip<'a> {
    spec: &'a ValveSpec,
    shapes: Shapes,
}

impl UniformStrip<'_> {
    fn paper(&self, modulus: f64, strain: f64) -> Layer {
        Layer { modulus, thickness: self.spec.laminate.paper.thickness, eigenstrain: strain }
    }

    fn travel(&mut self, name: &str, layers: &dyn Fn(&Self, f64) -> Layer, label: &dyn Fn(f64) -> String) -> Vec<f64> {
        let lam = self.spec.laminate;
        let tape = Layer { modulus: lam.tape.modulus, thickness: lam.tape.thickness, eigenstrain: 0.0 };
        let mut travel = Vec::new();
        let mut lines = Vec::new();
        for &a in &LEVELS {
            let k = BilayerSection::new(tape, layers(self, a), lam.width).eigencurvature;
            let (tip, points) = arc(k, self.spec.strip_length);
            travel.push(tip);
            lines.push((label(a), points));
        }
        self.shapes.push((name.to_string(), lines));
        travel
    }
}

fn fig10(strip: &mut UniformStrip) -> Trend {
    let lam = strip.spec.laminate;
    let eps = lam.paper.hygro_strain_at(1.0, &lam.fluid);
    let zeta = seed_groups(&lam, strip.spec.strip_length).zeta;
    let fig10 = strip.travel("fig10", &|s, f| s.paper(lam.paper.modulus_wet, f * eps), &|f| format!("{f:.1} x strain"));
    Trend {
        figure: "Fig. 10",
        varies: "strain loading: 0, 0.2, ..., 1 x the hygro strain (the paper's 0..1 x zeta), fully wet strip",
        parameter: LEVELS.to_vec(),
        paper_trend: "deflection grows with the strain loading",
        model_trend: format!(
            "tip travel grows with the strain, {} (zeta = {zeta:.3} with the bonded section)",
            proportion_text(&fig10, "x", "the curvature is proportional to the strain")
        ),
        agrees: increasing(&fig10),
        note: "bmac's driver is the mismatch curvature, not the paper's axial tension zeta (which with its sign would reduce the deflection)".into(),
        tip_travel_mm: fig10,
    }
}

/// Fig. 11: the fluid-conveying term scaled, mid-wetting (front moving at psi/(2 l)).
fn fig11(spec: &ValveSpec) -> Trend {
    let (lam, length) = (spec.laminate, spec.strip_length);
    let wetted = 0.5 * length;
    let medium = spec.path.segments[spec.path.segments.len() - 1].medium;
    let flux = medium.porosity * medium.washburn() / (2.0 * wetted) * lam.width * lam.paper.thickness;
    let scales = [0.0, 1e-4, 1e-3, 1e-2, 1e-1, 1.0];
    let travel_at = |scale: f64| {
        let mut s = spec.clone();
        s.dynamic_pressure_scale = scale;
        let strip = StripModel::new(&s);
        StaticSolver::new(200).solve(&strip.profile(wetted, flux)).map(|shape| shape.pose_at(strip.length).z * 1e3)
    };
    let fig11: Vec<f64> = scales.iter().map(|&s| travel_at(s).unwrap_or(f64::NAN)).collect();
    let change = fig11[5] - fig11[0];
    Trend {
        figure: "Fig. 11",
        varies: "scale of the dynamic pressure (fluid-conveying term m_f u^2): 0, 1e-4 ... 1, strip wet to mid-length",
        parameter: scales.to_vec(),
        paper_trend: "deflection falls as the dynamic pressure falls and settles at a minimum (the static response)",
        model_trend: format!(
            "the travel rises with the scale and settles on the static {:.6} mm; at the seed's own scale 1 the term adds {change:.3e} mm ({:.1e} relative)",
            fig11[0],
            change / fig11[0]
        ),
        agrees: fig11.windows(2).all(|w| w[1] >= w[0]) && change > 0.0,
        note: "the effect is real but negligible for paper (the paper scaled it up to see it)".into(),
        tip_travel_mm: fig11,
    }
}

/// Whether the travel at the last of [`LEVELS`] is in proportion to the first step, in words
/// with both numbers: an arc's tip `(1 − cos κL)/κ` grows less than its curvature `κ`.
fn proportion_text(travel: &[f64], unit: &str, driver: &str) -> String {
    let (first, last) = (LEVELS[1], LEVELS[LEVELS.len() - 1]);
    let proportional = travel[1] / first * last;
    let at_end = travel[travel.len() - 1];
    let deviation = at_end / proportional - 1.0;
    let at = |level: f64| if unit == "x" { format!("{level:.1} x") } else { format!("{unit} {level:.1}") };
    if deviation.abs() <= PROPORTIONAL {
        return format!("in proportion: {at_end:.3} mm at {}", at(last));
    }
    let how = if deviation < 0.0 { "less" } else { "more" };
    format!(
        "{how} than in proportion: {at_end:.3} mm at {}, against {proportional:.3} mm in proportion to its {:.3} mm at {} ({:+.1} %); {driver}, the travel of the arc's tip (1 - cos kL)/k is not",
        at(last),
        travel[1],
        at(first),
        100.0 * deviation
    )
}

/// Largest relative departure from proportion that [`proportion_text`] calls proportional.
const PROPORTIONAL: f64 = 1e-3;

fn fig12(strip: &mut UniformStrip) -> Trend {
    let lam = strip.spec.laminate;
    let fig12 =
        strip.travel("fig12", &|s, a| s.paper(lam.paper.modulus_wet, lam.paper.hygro_strain_at(a, &lam.fluid)), &|a| {
            format!("a = {a:.1}")
        });
    Trend {
        figure: "Fig. 12",
        varies:
            "saturation a = 0 ... 1 through the hygro strain eps_max a^A (seed eq. 9), modulus held wet, whole strip",
        parameter: LEVELS.to_vec(),
        paper_trend: "deflection rises with saturation",
        model_trend: format!("tip travel rises from 0 to {:.3} mm (A = {})", fig12[5], lam.paper.hygro_strain_exponent),
        agrees: increasing(&fig12),
        note: format!(
            "with A = 1 (not published) the hygro strain is proportional to a; the travel grows {}",
            proportion_text(&fig12, "a =", "the curvature is proportional to a")
        ),
        tip_travel_mm: fig12,
    }
}

fn fig13(strip: &mut UniformStrip) -> Trend {
    let lam = strip.spec.laminate;
    let eps = lam.paper.hygro_strain_at(1.0, &lam.fluid);
    let fig13 = strip.travel("fig13", &|s, a| s.paper(lam.paper.modulus_at(a), eps), &|a| format!("a = {a:.1}"));
    let b = lam.paper.softening_exponent();
    let peak_modulus = lam.tape.modulus * (lam.tape.thickness / lam.paper.thickness).powi(2);
    Trend {
        figure: "Fig. 13",
        varies: "saturation a = 0 ... 1 through the modulus E_dry e^(-B a) (seed eq. 10), full hygro strain, whole strip",
        parameter: LEVELS.to_vec(),
        paper_trend: "deflection rises with saturation (the modulus falls)",
        model_trend: format!(
            "tip travel rises from {:.3} mm (dry modulus) to {:.3} mm (wet)",
            fig13[0], fig13[5]
        ),
        agrees: increasing(&fig13),
        note: format!(
            "not through the rigidity: the curvature is largest at E_p h_p^2 = E_t h_t^2 (E_p = {:.2} MPa, a = {:.3}) and falls again beyond; the seed's wet 20 MPa sits just past it",
            peak_modulus * 1e-6,
            (lam.paper.modulus_dry / peak_modulus).ln() / b
        ),
        tip_travel_mm: fig13,
    }
}

fn table1(spec: &ValveSpec) -> Table1 {
    let lam = spec.laminate;
    let length = spec.strip_length;
    let bonded = seed_groups(&lam, length);
    let wet = lam.section_at(1.0);
    let sum_ei = wet.unbonded_rigidity();
    let axial = wet.axial_rigidity;
    let strain = lam.paper.hygro_strain_at(1.0, &lam.fluid);
    let mass = lam.mass_per_length(1.0);
    let paper_area = lam.width * lam.paper.thickness;
    let fluid_load = |r: f64| lam.fluid.density * GRAVITY * lam.paper.porosity * paper_area * length.powi(4) / r;
    let groups = |r: f64, eps: f64, m: f64, q: f64| Groups {
        zeta: axial * eps * length * length / r,
        eta_s2: m * length.powi(4) / r,
        q_per_m: q,
        flexural_rigidity_n_m2: r,
        axial_rigidity_n: axial,
        strain: eps,
        mass_per_length_kg_m: m,
    };
    // The paper as printed: eps_o = 2.5e-6, rho_t = 1.44e-3, rho_p = 85e-3 kg/m^3, rho_f = 1000,
    // q with the whole paper area A_p.
    let literal_mass = lam.width * (1.44e-3 * lam.tape.thickness + 85e-3 * lam.paper.thickness);
    let literal_q = 1000.0 * GRAVITY * paper_area * length.powi(4) / sum_ei;
    Table1 {
        paper_literal: groups(sum_ei, 2.5e-6, literal_mass, literal_q),
        sum_ei: groups(sum_ei, strain, mass, fluid_load(sum_ei)),
        bonded: Groups { zeta: bonded.zeta, eta_s2: bonded.eta, q_per_m: bonded.fluid_load, ..groups(bonded.bending_rigidity, strain, mass, 0.0) },
        rigidity_ratio_bonded_over_sum: bonded.bending_rigidity / sum_ei,
        paper_values_printed: false,
        explanation: "Sum E_i I_i bends each layer about its own centroid, as if the paper and the tape slid on each other (an unbonded stack). Bonded layers bend about one modulus-weighted neutral axis, and each layer adds its parallel-axis term E_i A_i d_i^2; for the wet seed strip that makes r_F 4.0 times larger. Every group divides by r_F, so zeta, eta and q are 4.0 times smaller with the bonded section. The paper prints the expressions only, not values; its literal inputs (eps_o = 2.5e-6, densities 1.44e-3 and 85e-3 kg/m^3) are misprints (docs/errata.md).",
    }
}

/// The stems of the plots `--out` writes (each as `.svg` and `.png`), in writing order.
const PLOT_STEMS: [&str; 6] = ["table3", "fig7", "fig10", "fig12", "fig13", "fig11"];

/// Every file `--out DIR` writes: the plots and `reproduce.json`.
fn output_files(dir: &Path) -> Vec<PathBuf> {
    let plots = PLOT_STEMS.iter().flat_map(|s| [dir.join(format!("{s}.svg")), dir.join(format!("{s}.png"))]);
    plots.chain([dir.join("reproduce.json")]).collect()
}

fn write_plots(dir: &Path, report: &Report, shapes: &Shapes, force: bool) -> Result<Vec<String>, CliError> {
    std::fs::create_dir_all(dir).map_err(|e| CliError::Failed(format!("cannot create {}: {e}", dir.display())))?;
    let mut charts: Vec<(String, Chart)> =
        vec![("table3".into(), table3_chart(report).into()), ("fig7".into(), fig7_chart(report).into())];
    for (name, lines) in shapes {
        let title = match name.as_str() {
            "fig10" => "Seed Fig. 10: strip shape for strain loading 0..1",
            "fig12" => "Seed Fig. 12: shape vs saturation via the hygro strain",
            _ => "Seed Fig. 13: shape vs saturation via the modulus",
        };
        let mut chart = LineChart::new(title, "x along the clamp axis (mm)", "travel toward the tape (mm)");
        for (label, points) in lines {
            chart = chart.with_series(Series::line(label.clone(), points.clone()));
        }
        charts.push((name.clone(), chart.into()));
    }
    charts.push(("fig11".into(), fig11_chart(report).into()));
    debug_assert!(charts.iter().map(|c| c.0.as_str()).eq(PLOT_STEMS), "PLOT_STEMS lists every chart");
    let mut files = Vec::new();
    for (stem, chart) in &charts {
        let written = write_chart(dir, stem, chart, force)?;
        files.extend(written.iter().map(|p| p.display().to_string()));
    }
    Ok(files)
}

fn table3_chart(report: &Report) -> LineChart {
    let t3 = &report.table3;
    LineChart::new(
        format!("Seed Table 3: deflection vs wetted length (RMS {:.3} mm)", t3.rms_mm),
        "wetted length (mm)",
        "travel toward the tape (mm)",
    )
    .with_series(Series::markers(
        "paper Table 3 (sign flipped)",
        t3.rows.iter().map(|r| (r.wetted_length_mm, r.paper_mm)).collect(),
    ))
    .with_series(Series::line(
        "bmac: point at the front, clamp-fed",
        t3.rows.iter().map(|r| (r.wetted_length_mm, r.model_mm)).collect(),
    ))
    .with_series(
        Series::line(
            "bmac: tip, clamp-fed",
            t3.rows.iter().map(|r| (r.wetted_length_mm, r.tip_clamp_fed_mm)).collect(),
        )
        .dashed(),
    )
}

fn fig7_chart(report: &Report) -> LineChart {
    let f7 = &report.fig7;
    LineChart::new(
        format!("Seed Fig. 7, consistency check: HSMAC front refitted, psi = {:.4} mm^2/s", f7.solver_fit_mm2_per_s),
        "time (s)",
        "wetted length (mm)",
    )
    .with_series(Series::line(
        format!("Lucas-Washburn, psi = {} mm^2/s", f7.paper_lw_mm2_per_s),
        f7.samples.iter().map(|s| (s[0], s[2])).collect(),
    ))
    .with_series(Series::markers(
        format!("bmac HSMAC, {} cells", f7.cells),
        f7.samples.iter().map(|s| (s[0], s[1])).collect(),
    ))
    .with_vline(RefLine::new(f7.full_wet_time_s, format!("full wetting {:.2} s", f7.full_wet_time_s)))
}

fn fig11_chart(report: &Report) -> LineChart {
    let f11 = &report.trends[1];
    let base = f11.tip_travel_mm[0];
    LineChart::new(
        "Seed Fig. 11: travel change vs dynamic pressure scale",
        "dynamic pressure scale",
        "tip travel - static (mm)",
    )
    .log_x()
    .log_y()
    .with_series(Series::markers(
        "mid-wetting, l = L/2",
        f11.parameter.iter().zip(&f11.tip_travel_mm).skip(1).map(|(s, t)| (*s, t - base)).collect(),
    ))
}

fn text(r: &Report) -> String {
    let mut out = String::from("Reproducing Kumar et al., Micro 2023, 3, 785 (seed), with bmac's corrected model\n\n");
    table3_text(&mut out, r);
    fig7_text(&mut out, r);
    trends_text(&mut out, r);
    table1_text(&mut out, r);
    out.push_str("\nErrata of the paper and what bmac does instead: docs/errata.md\n");
    for f in &r.files {
        out.push_str(&format!("wrote {f}\n"));
    }
    out
}

fn table3_text(out: &mut String, r: &Report) {
    let t = &r.table3;
    out.push_str(&format!(
        "Table 3: deflection vs wetted length; bmac = travel of the point at the front, fed at the clamp (R = {:.2} mm)\n  {}\n",
        t.wet_radius_mm, t.chosen_to_fit
    ));
    out.push_str("  wetted mm   paper mm   bmac mm   bmac - paper mm\n");
    for row in &t.rows {
        out.push_str(&format!(
            "  {:>9.1}   {:>8.2}   {:>7.3}   {:>+8.3}\n",
            row.wetted_length_mm, row.paper_mm, row.model_mm, row.difference_mm
        ));
    }
    out.push_str(&format!(
        "  RMS {:.4} mm (brief: ~{:.2}), max error {:.4} mm; the clamp-fed tip instead: RMS {:.3} mm\n",
        t.rms_mm, t.brief_rms_mm, t.max_error_mm, t.tip_clamp_fed_rms_mm
    ));
    if let (Some(e), Some([lo, hi])) = (t.fitted_hygro_strain_max, t.fitted_ci95) {
        out.push_str(&format!(
            "  eps_max fitted to Table 3: {e:.6} (95 % interval {lo:.6} .. {hi:.6}; catalog 0.008)\n"
        ));
    }
}

fn fig7_text(out: &mut String, r: &Report) {
    let f = &r.fig7;
    out.push_str(&format!(
        "\nFig. 7: wetted length vs time, {}\n  paper Lucas-Washburn psi {:.3} mm^2/s; bmac HSMAC ({} cells) run with it, psi fitted back {:.5} mm^2/s (95 % {:.5} .. {:.5}), difference {:+.2e} ({:+.2e} relative)\n  paper CFD value 9 (its C/D, not psi): difference {:+.3}\n  largest |HSMAC - LW| front difference {:.4} mm; full wetting {:.3} s (LW {:.3} s)\n",
        f.check,
        f.paper_lw_mm2_per_s,
        f.cells,
        f.solver_fit_mm2_per_s,
        f.solver_fit_ci95[0],
        f.solver_fit_ci95[1],
        f.difference_from_paper_lw,
        f.relative_difference_from_paper_lw,
        f.difference_from_paper_cfd,
        f.max_front_difference_mm,
        f.full_wet_time_s,
        f.full_wet_time_lw_s
    ));
}

fn trends_text(out: &mut String, r: &Report) {
    out.push_str("\nTrends (the paper prints no values for Figs. 10-13, only the curves)\n");
    for tr in &r.trends {
        let values: Vec<String> = tr.tip_travel_mm.iter().map(|v| format!("{v:.9}")).collect();
        out.push_str(&format!(
            "  {}: {}\n    parameter {:?}\n    tip travel mm {}\n    paper: {}; bmac: {}; {}\n    note: {}\n",
            tr.figure,
            tr.varies,
            tr.parameter,
            values.join(", "),
            tr.paper_trend,
            tr.model_trend,
            if tr.agrees { "agrees" } else { "DISAGREES" },
            tr.note
        ));
    }
}

fn table1_text(out: &mut String, r: &Report) {
    let g = &r.table1;
    out.push_str("\nTable 1 groups (fully wet seed strip; the paper prints the expressions only)\n");
    out.push_str(&format!(
        "  {:<40} {:>11}  {:>11}  {:>11}  {:>11}\n",
        "version", "r_F N m^2", "zeta", "eta s^2", "q 1/m"
    ));
    for (name, v) in [
        ("paper as printed (Sum EI, eps_o 2.5e-6)", &g.paper_literal),
        ("Sum E_i I_i, corrected inputs", &g.sum_ei),
        ("bonded section (bmac)", &g.bonded),
    ] {
        out.push_str(&format!(
            "  {name:<40} {:>11.4e}  {:>11.4e}  {:>11.4e}  {:>11.4e}\n",
            v.flexural_rigidity_n_m2, v.zeta, v.eta_s2, v.q_per_m
        ));
    }
    out.push_str(&format!(
        "  bonded / Sum E_i I_i rigidity: {:.3}\n  {}\n",
        g.rigidity_ratio_bonded_over_sum, g.explanation
    ));
}

/// Every result of the report (no files yet), and the shapes of its figures.
fn solve() -> Result<(Report, Shapes), CliError> {
    let design = seed()?;
    let mut spec = design.spec.clone();
    spec.fidelity = Fidelity::Reduced;
    let (trend_list, shapes) = trends(&spec);
    let report = Report {
        schema: "bmac.reproduce/1",
        table3: table3(&spec),
        fig7: fig7(&design.spec)?,
        trends: trend_list,
        table1: table1(&spec),
        files: Vec::new(),
    };
    Ok((report, shapes))
}

/// Run `bmac reproduce`.
pub fn execute(args: &ReproduceArgs) -> Result<Outcome, CliError> {
    if let Some(dir) = &args.out {
        // Every file it will write, checked before solving.
        check_folder(dir, args.force, |d| output_files(d).into_iter().filter(|p| occupied(p)).collect())?;
    }
    let (mut report, shapes) = solve()?;
    if let Some(dir) = &args.out {
        report.files = write_plots(dir, &report, &shapes, args.force)?;
        let path = dir.join("reproduce.json");
        write_atomic(&path, to_json(&report).as_bytes(), args.force)?;
        report.files.push(path.display().to_string());
    }
    Ok(Outcome::from(match args.format {
        Format::Json => to_json(&report),
        Format::Text => text(&report),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::files::WriteError;

    /// Issue 21: a plot refused while writing (a file that appeared after the check before
    /// solving) ended in exit 1; it is a refused overwrite, exit 2, and the file is left alone.
    #[test]
    fn a_plot_refused_while_writing_is_a_refused_overwrite() {
        let (report, shapes) = solve().unwrap();
        let dir = tempfile::tempdir().unwrap();
        let mine = dir.path().join("fig7.png");
        std::fs::write(&mine, "mine").unwrap();
        let e = write_plots(dir.path(), &report, &shapes, false).unwrap_err();
        assert!(matches!(&e, CliError::Write(WriteError::Exists(p)) if *p == mine), "{e}");
        assert_eq!(e.exit_code(), 2);
        assert_eq!(std::fs::read_to_string(&mine).unwrap(), "mine");
    }
}
