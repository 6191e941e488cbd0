//! Seed Table 3: the deflection against the wetted length, bmac's travel of the point at the
//! front of the clamp-fed strip beside the paper's, and ε_max fitted to the paper's rows.

use serde::Serialize;

use super::{rms, seed};
use crate::calibrate::data::seed_table3;
use crate::calibrate::deflection::{fit_deflection, Abscissa, DeflectionModel, Parameter, Point};
use crate::design::Catalog;
use crate::sim::{ReducedModel, ValveSpec};

/// One row of Table 3.
#[derive(Debug, Serialize)]
pub struct Table3Row {
    pub wetted_length_mm: f64,
    /// The paper's deflection magnitude (it prints it negative), mm.
    pub paper_mm: f64,
    /// bmac: travel of the point at the front, fed at the clamp, mm.
    pub model_mm: f64,
    pub difference_mm: f64,
    /// bmac: the tip of the clamp-fed strip (which does not fit), mm.
    pub tip_clamp_fed_mm: f64,
}

#[derive(Debug, Serialize)]
pub struct Table3 {
    pub point: &'static str,
    pub feed: &'static str,
    /// What was chosen to fit: no value is fitted, but the feed side and the point are.
    pub chosen_to_fit: &'static str,
    pub rows: Vec<Table3Row>,
    pub rms_mm: f64,
    pub max_error_mm: f64,
    /// The physics brief's reference RMS of the exact arc.
    pub brief_rms_mm: f64,
    /// RMS of the clamp-fed tip, for comparison (the brief: > 1 mm).
    pub tip_clamp_fed_rms_mm: f64,
    pub wet_radius_mm: f64,
    pub fitted_hygro_strain_max: Option<f64>,
    pub fitted_ci95: Option<[f64; 2]>,
}

/// What Table 3's comparison fixed to fit the paper's numbers.
const TABLE3_CHOICE: &str = "no value is fitted to Table 3, but the feed side (the clamp) and the point compared (the strip point at the front, not the tip) were chosen because they fit it: the paper does not say which it measured";

pub(super) fn table3(spec: &ValveSpec) -> Table3 {
    let model = ReducedModel::new(spec);
    let rows: Vec<Table3Row> = seed_table3()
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
        let m = DeflectionModel {
            design: d,
            catalog: &catalog,
            point: Point::Front,
            parameters: vec![Parameter::HygroStrainMax],
        };
        let lengths: Vec<f64> = seed_table3().iter().map(|(l, _)| l * 1e-3).collect();
        let d: Vec<f64> = seed_table3().iter().map(|(_, w)| -w).collect();
        fit_deflection(&m, &Abscissa::WettedLength(lengths), &d).ok()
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
