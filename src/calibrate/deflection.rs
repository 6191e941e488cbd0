//! The paper's hygro strain from a measured deflection curve: the travel of the tip or of the
//! strip point at the wetting front (the seed's Table 3 is the latter, fed at the clamp),
//! against the wetted length or the time, fitted with the reduced model of a design
//! ([`crate::sim::ReducedModel`]: exact arcs, or the elastica under the design's loads).
//!
//! The fitted parameters are design keys, set on the design's inputs by name
//! ([`crate::design::apply::KeyedDesign`]): `paper.hygro_strain_max` always, and optionally
//! `paper.hygro_strain_exponent` (`A` of seed eq. 9) and `paper.modulus_wet_mpa`. A time
//! column is mapped to the wetted length by the design's own front (its feed path and `ψ`).
//!
//! What the data can tell apart: behind bmac's sharp front the paper is saturated (`a = 1`), so
//! `ε_h = ε_max a^A = ε_max` whatever `A` is, and the deflection does not depend on `A` at all —
//! it is reported as not identifiable and held. The curvature depends on the wet modulus only
//! through `E_p/E_t`, and is largest near `E_p h_p² = E_t h_t²` (20.85 MPa for the seed strip,
//! brief section 4): near there the wet modulus is almost unidentifiable and strongly
//! correlated with `ε_max`; the correlation matrix says so.

use crate::design::apply::{KeyValue, KeyedDesign};
use crate::design::{Catalog, Design};
use crate::sim::ReducedModel;

use super::least_squares::{fit, Fit, FitError, PredictError};
use crate::design::apply::ValueError;

/// Which point of the strip was measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Point {
    /// The free end.
    Tip,
    /// The strip point at the wetting front.
    Front,
}

impl Point {
    /// Name in files: "tip" or "front".
    pub fn name(self) -> &'static str {
        match self {
            Point::Tip => "tip",
            Point::Front => "front",
        }
    }
}

/// What the deflection was measured against.
#[derive(Debug, Clone, PartialEq)]
pub enum Abscissa {
    /// The wetted length of the strip, m, per row.
    WettedLength(Vec<f64>),
    /// The time from first contact, s, per row.
    Time(Vec<f64>),
}

/// A fittable parameter: its design key and its name in reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parameter {
    /// `ε_max`, dimensionless (`paper.hygro_strain_max`).
    HygroStrainMax,
    /// `A` of seed eq. 9, dimensionless (`paper.hygro_strain_exponent`).
    Exponent,
    /// The wet modulus, MPa (`paper.modulus_wet_mpa`).
    ModulusWet,
}

impl Parameter {
    /// Every parameter, in report order.
    pub const ALL: [Parameter; 3] = [Parameter::HygroStrainMax, Parameter::Exponent, Parameter::ModulusWet];

    /// The design key (`paper.` followed by the catalog key).
    pub fn key(self) -> &'static str {
        match self {
            Parameter::HygroStrainMax => "paper.hygro_strain_max",
            Parameter::Exponent => "paper.hygro_strain_exponent",
            Parameter::ModulusWet => "paper.modulus_wet_mpa",
        }
    }

    /// The report name (the catalog key).
    pub fn name(self) -> &'static str {
        &self.key()["paper.".len()..]
    }

    /// The value in `design`, in the key's unit.
    pub fn value_in(self, design: &Design) -> f64 {
        let p = &design.inputs.paper;
        match self {
            Parameter::HygroStrainMax => p.hygro_strain_max,
            Parameter::Exponent => p.hygro_strain_exponent,
            Parameter::ModulusWet => p.modulus_wet * 1e-6,
        }
    }

    /// Parse a `--fit` name: `A`, `hygro_strain_exponent`, `modulus_wet`, `modulus_wet_mpa`,
    /// `hygro_strain_max`, `eps_max`.
    pub fn parse(name: &str) -> Option<Parameter> {
        Some(match name.trim() {
            "eps_max" | "hygro_strain_max" | "epsilon_max" => Parameter::HygroStrainMax,
            "A" | "hygro_strain_exponent" | "exponent" => Parameter::Exponent,
            "modulus_wet" | "modulus_wet_mpa" | "E_wet" => Parameter::ModulusWet,
            _ => return None,
        })
    }
}

/// A deflection fit.
#[derive(Debug, Clone, PartialEq)]
pub struct DeflectionFit {
    /// The parameters, in [`Parameter::ALL`] order restricted to those asked for.
    pub parameters: Vec<Parameter>,
    /// The fit (values in the keys' units, residuals in mm).
    pub fit: Fit,
    /// Wetted length of every row, m.
    pub wetted_lengths: Vec<f64>,
}

/// The model of a deflection measurement on a design.
pub struct DeflectionModel<'a> {
    /// The design the parameters are set on.
    pub design: &'a Design,
    /// Its catalog.
    pub catalog: &'a Catalog,
    /// The point measured.
    pub point: Point,
    /// The parameters, in order.
    pub parameters: Vec<Parameter>,
}

impl DeflectionModel<'_> {
    /// The reduced model with `values` set (in the keys' units).
    pub fn reduced(&self, values: &[f64]) -> Result<ReducedModel, ValueError> {
        let keyed = KeyedDesign { design: self.design, catalog: self.catalog };
        let mut inputs = self.design.inputs.clone();
        for (p, v) in self.parameters.iter().zip(values) {
            keyed.apply(&mut inputs, p.key(), KeyValue::Number(*v)).map_err(|why| ValueError {
                key: p.key().to_string(),
                value: v.to_string(),
                why,
            })?;
        }
        Ok(ReducedModel::new(&inputs.spec()))
    }

    /// The travel of the measured point, mm, at wetted lengths `lengths` (m), for `values`.
    pub fn travel_mm(&self, values: &[f64], lengths: &[f64]) -> Result<Vec<f64>, PredictError> {
        let model = self.reduced(values)?;
        lengths
            .iter()
            .map(|&l| {
                let shape = |e| PredictError::Shape { length_mm: l * 1e3, why: format!("{e:?}") };
                let t = model.travel(l).map_err(shape)?;
                Ok(1e3
                    * match self.point {
                        Point::Tip => t.tip,
                        Point::Front => t.front_point,
                    })
            })
            .collect()
    }

    /// The wetted length of every row, m.
    pub fn wetted_lengths(&self, abscissa: &Abscissa) -> Vec<f64> {
        match abscissa {
            Abscissa::WettedLength(l) => l.clone(),
            Abscissa::Time(t) => {
                let model = ReducedModel::new(&self.design.spec);
                t.iter().map(|&t| model.wetted_length(t)).collect()
            }
        }
    }
}

/// Fit the parameters of `model` to deflections `deflections_mm` (toward the tape side) at
/// `abscissa`, starting from the design's values.
pub fn fit_deflection(
    model: &DeflectionModel,
    abscissa: &Abscissa,
    deflections_mm: &[f64],
) -> Result<DeflectionFit, FitError> {
    let lengths = model.wetted_lengths(abscissa);
    let start: Vec<f64> = model.parameters.iter().map(|p| p.value_in(model.design)).collect();
    if !deflections_mm.iter().any(|d| *d != 0.0) {
        return Err(FitError::NoSignal("every deflection is zero, so nothing bent"));
    }
    let predict = |p: &[f64]| model.travel_mm(p, &lengths);
    let mask = vec![true; start.len()];
    let result = fit(&predict, deflections_mm, &start, &mask)?;
    Ok(DeflectionFit { parameters: model.parameters.clone(), fit: result, wetted_lengths: lengths })
}

/// The sign convention of deflection data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sign {
    /// Decide from the data: negative when every value is `≤ 0` and one is `< 0`.
    Auto,
    /// Positive toward the tape side (bmac's convention).
    Positive,
    /// Negative toward the tape side (the seed's Table 3).
    Negative,
}

/// Turn `values` into bmac's convention (positive toward the tape) under `sign`; returns
/// whether they were negated and, when that was detected rather than asked for, a warning.
pub fn orient(values: &mut [f64], sign: Sign) -> (bool, Option<String>) {
    let detected = values.iter().all(|v| *v <= 0.0) && values.iter().any(|v| *v < 0.0);
    let negate = match sign {
        Sign::Positive => false,
        Sign::Negative => true,
        Sign::Auto => detected,
    };
    if negate {
        values.iter_mut().for_each(|v| *v = -*v);
    }
    let warning = (sign == Sign::Auto && detected).then(|| {
        "every deflection is <= 0: read as the opposite sign convention (negative toward the tape side, as in seed Table 3) and negated; pass --sign negative to say so, or --sign positive to fit the values as given".to_string()
    });
    (negate, warning)
}

/// Warnings for parameters the data cannot fit and for pairs they cannot separate.
pub fn deflection_warnings(fit: &Fit, parameters: &[Parameter], names: &[&str]) -> Vec<String> {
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
