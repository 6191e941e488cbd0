//! Seed Fig. 7, a consistency check of the HSMAC front: run with the paper's ψ, ψ fitted back.

use serde::Serialize;

use super::ReproduceError;
use crate::calibrate::wetting;
use crate::sim::{self, Fidelity, ReducedModel, Request, RunOptions, ValveSpec};

#[derive(Debug, Serialize)]
pub struct Fig7 {
    /// What this is: a consistency check of the solver, not a comparison with measured data.
    pub check: &'static str,
    /// The paper's Lucas–Washburn coefficient, mm²/s.
    pub paper_lw_mm2_per_s: f64,
    /// The paper's "C/D" of its CFD model (not the same quantity: brief, section 2).
    pub paper_cfd_value: f64,
    /// ψ fitted to bmac's HSMAC front (cells on the strip), mm²/s.
    pub solver_fit_mm2_per_s: f64,
    pub solver_fit_ci95: [f64; 2],
    pub difference_from_paper_lw: f64,
    pub relative_difference_from_paper_lw: f64,
    pub difference_from_paper_cfd: f64,
    pub cells: usize,
    /// Largest |HSMAC − √(ψ t)| over the samples, mm.
    pub max_front_difference_mm: f64,
    pub full_wet_time_s: f64,
    pub full_wet_time_lw_s: f64,
    /// (time s, HSMAC wetted length mm, Lucas–Washburn mm).
    pub samples: Vec<[f64; 3]>,
}

/// What Fig. 7's number is.
const FIG7_CHECK: &str = "a consistency check, not a comparison with data: bmac's HSMAC front is run with the paper's psi (the catalog's 8.344 mm^2/s) and psi is fitted back to it, so agreement shows that the solver reproduces the Lucas-Washburn front it is given; the paper's measured fronts are not tabulated";

pub(super) fn fig7(spec: &ValveSpec) -> Result<Fig7, ReproduceError> {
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
        return Err(ReproduceError::Run(result.status.name()));
    }
    let t: Vec<f64> = recording.series.iter().map(|r| r.time).collect();
    let l: Vec<f64> = recording.series.iter().map(|r| r.wetted_length * 1e3).collect();
    let f = wetting::fit_wetting(&t, &l)?;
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
