//! Nonlinear least squares for the calibration fits: Levenberg–Marquardt from the
//! `levenberg-marquardt` crate (a port of MINPACK's `lmder` on nalgebra), with the Jacobian by
//! central differences, and the statistics of the optimum.
//!
//! **Parameters.** Every fitted parameter is positive, so the optimiser works on `x = ln p`:
//! a step can never leave the positive range, and the scaling of parameters of very different
//! magnitudes (a strain of 0.008, a modulus of 2·10⁷ Pa) is uniform. A parameter set the
//! model rejects (a wet modulus above the dry one) gets large residuals, so the trust region
//! shrinks away from it instead of stopping the fit.
//!
//! **Intervals.** At the optimum `p̂` the Jacobian `J = ∂r/∂p` (in the parameters themselves,
//! not their logarithms) gives the asymptotic covariance `C = s² (JᵀJ)⁻¹`, with the residual
//! variance `s² = Σ r² / (n − k)` for `n` rows and `k` parameters. The 95 % interval of
//! parameter `i` is `p̂ᵢ ± t₀.₉₇₅,ₙ₋ₖ √Cᵢᵢ` (Student's t: with 20 rows and one parameter the
//! factor is 2.09, not 1.96), and the correlation matrix is `Cᵢⱼ / √(Cᵢᵢ Cⱼⱼ)`. A parameter whose
//! Jacobian column is zero (the data do not depend on it) is reported as not identifiable and
//! held at its starting value.
//!
//! **Identifiability at the optimum.** Parameters the data depend on only together (a product,
//! a ratio) leave `JᵀJ` singular or nearly so, and their intervals are then meaningless (±7 800
//! on a strain of 0.008). At the optimum, the Jacobian scaled to relative changes, `J diag(p)`,
//! is decomposed: where its condition number exceeds [`MAX_CONDITION`], the covariance is not
//! finite, or two parameters correlate beyond [`MAX_CORRELATION`], the parameter that carries
//! most of the weakest direction (the right singular vector of the smallest singular value) is
//! not identifiable: it is held at its starting value with the reason and its correlation, and
//! the rest are fitted again. No interval is returned for a held parameter.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// A model of the observations: the predicted value of every row for parameters `p`, or why
/// `p` is not a valid parameter set.
pub trait Model {
    /// Predictions for `params`, one per row.
    fn predict(&self, params: &[f64]) -> Result<Vec<f64>, PredictError>;
}

impl<F: Fn(&[f64]) -> Result<Vec<f64>, PredictError>> Model for F {
    fn predict(&self, params: &[f64]) -> Result<Vec<f64>, PredictError> {
        self(params)
    }
}

/// Why a model has no prediction at some parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PredictError {
    /// A parameter's value does not apply to the design.
    #[error(transparent)]
    Value(#[from] crate::design::apply::ValueError),
    /// The strip's shape could not be solved at a wetted length.
    #[error("the strip's shape failed at {length_mm} mm: {why}")]
    Shape {
        /// The wetted length, mm.
        length_mm: f64,
        /// The solver's failure.
        why: String,
    },
}

/// The result of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// Fitted values (held values for parameters that are not identifiable).
    pub values: Vec<f64>,
    /// Standard errors (NaN where not identifiable).
    pub std_errors: Vec<f64>,
    /// 95 % confidence intervals `(lo, hi)` (NaN where not identifiable).
    pub ci95: Vec<(f64, f64)>,
    /// Whether the data determine each parameter (fitted ones only).
    pub identifiable: Vec<bool>,
    /// Why a requested parameter is not identifiable (`None` where it is, or is not fitted).
    pub unidentified: Vec<Option<Unidentified>>,
    /// Correlation matrix of the parameters (NaN rows and columns where not identifiable).
    pub correlation: Vec<Vec<f64>>,
    /// Residuals `observed − predicted` at the optimum, one per row.
    pub residuals: Vec<f64>,
    /// Residual standard deviation `s = √(Σ r² / (n − k))`.
    pub residual_std: f64,
    /// Degrees of freedom `n − k`.
    pub dof: usize,
    /// Student's t quantile used for the intervals.
    pub t_quantile: f64,
    /// How the optimiser ended.
    pub termination: Termination,
    /// Model evaluations of the optimiser.
    pub evaluations: usize,
}

/// Why the data do not determine a parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum Unidentified {
    /// The data do not depend on it.
    Ignored,
    /// The data determine it only together with others: its largest correlation (with the
    /// parameter of that index) and the scaled Jacobian's condition number.
    Together { partner: Option<usize>, correlation: f64, condition: f64 },
}

impl Unidentified {
    /// In words, with the parameters' `names`.
    pub fn describe(&self, names: &[&str]) -> String {
        match self {
            Unidentified::Ignored => "the data do not depend on it".into(),
            Unidentified::Together { partner, correlation, condition } => {
                let with = match partner.and_then(|i| names.get(i)) {
                    Some(name) if correlation.is_finite() => format!(" ({name}: correlation {correlation:.4})"),
                    Some(name) => format!(" ({name}: correlation undefined)"),
                    None => String::new(),
                };
                format!("the data determine it only together with the others{with}; the scaled Jacobian's condition number is {condition:.2e}")
            }
        }
    }
}

/// Why a fit failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Fewer rows than parameters plus two.
    #[error(
        "{rows} data rows are too few to fit {parameters} parameter(s) with an interval: at least {needed} are needed"
    )]
    TooFewRows {
        /// Rows given.
        rows: usize,
        /// Parameters fitted.
        parameters: usize,
        /// Rows needed.
        needed: usize,
    },
    /// The model rejected the starting parameters.
    #[error("the model cannot be evaluated at the starting parameters: {0}")]
    Start(PredictError),
    /// The data leave nothing to fit (the same words as [`FitError::Start`]: the model has
    /// nothing to start from).
    #[error("the model cannot be evaluated at the starting parameters: {0}")]
    NoSignal(&'static str),
    /// The optimiser failed.
    #[error("the least-squares fit did not converge: {0}")]
    NotConverged(String),
    /// No parameter can be identified from the data.
    #[error("the data do not depend on any of the fitted parameters")]
    NothingToFit,
}

/// The least-squares problem in log parameters, for the crate's optimiser.
struct Problem<'a, M: Model> {
    model: &'a M,
    observed: &'a [f64],
    /// Starting values (kept for the parameters not fitted).
    base: Vec<f64>,
    /// Indices of the fitted parameters.
    free: Vec<usize>,
    /// Log of the fitted parameters.
    x: DVector<f64>,
    /// Residual of a row where the model rejects the parameters.
    penalty: f64,
}

impl<M: Model> Problem<'_, M> {
    fn params_at(&self, x: &DVector<f64>) -> Vec<f64> {
        let mut p = self.base.clone();
        for (k, &i) in self.free.iter().enumerate() {
            p[i] = x[k].exp();
        }
        p
    }

    fn residuals_at(&self, x: &DVector<f64>) -> DVector<f64> {
        match self.model.predict(&self.params_at(x)) {
            Ok(pred) if pred.iter().all(|v| v.is_finite()) => {
                DVector::from_iterator(self.observed.len(), self.observed.iter().zip(&pred).map(|(o, p)| o - p))
            }
            _ => DVector::from_element(self.observed.len(), self.penalty),
        }
    }
}

impl<M: Model> LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_, M> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        Some(self.residuals_at(&self.x))
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let (n, k) = (self.observed.len(), self.free.len());
        let mut jac = DMatrix::zeros(n, k);
        for j in 0..k {
            let h = 1e-6;
            let (mut up, mut down) = (self.x.clone(), self.x.clone());
            up[j] += h;
            down[j] -= h;
            let diff = (self.residuals_at(&up) - self.residuals_at(&down)) / (2.0 * h);
            jac.set_column(j, &diff);
        }
        Some(jac)
    }
}

/// Jacobian of the predictions in the parameters themselves at `p`, by central differences
/// with a relative step (columns of zero where the model does not depend on a parameter).
fn jacobian_in_parameters(model: &impl Model, p: &[f64], rows: usize) -> Result<DMatrix<f64>, PredictError> {
    let mut jac = DMatrix::zeros(rows, p.len());
    for j in 0..p.len() {
        let h = 1e-6 * p[j].abs().max(f64::MIN_POSITIVE);
        let (mut up, mut down) = (p.to_vec(), p.to_vec());
        up[j] += h;
        down[j] -= h;
        let (fu, fd) = (model.predict(&up)?, model.predict(&down)?);
        for i in 0..rows {
            jac[(i, j)] = (fu[i] - fd[i]) / (2.0 * h);
        }
    }
    Ok(jac)
}

/// The scaled Jacobian's condition number beyond which the data cannot determine the
/// parameters separately (a relative error of the data amplified 10⁶ times).
pub const MAX_CONDITION: f64 = 1e6;
/// The correlation beyond which two parameters cannot be told apart.
pub const MAX_CORRELATION: f64 = 0.999;

/// Fit `model` to `observed` from `start` (all positive). `fit_mask[i]` says whether parameter
/// `i` is fitted (otherwise it is held at its start value). A parameter the data do not
/// determine is held with its reason, and the rest are fitted again.
pub fn fit(model: &impl Model, observed: &[f64], start: &[f64], fit_mask: &[bool]) -> Result<Fit, FitError> {
    let n = observed.len();
    let requested = fit_mask.iter().filter(|f| **f).count();
    if n < requested + 2 {
        return Err(FitError::TooFewRows { rows: n, parameters: requested, needed: requested + 2 });
    }
    let (mut identifiable, scale) = identifiable(model, observed, start, fit_mask)?;
    let mut unidentified: Vec<Option<Unidentified>> =
        (0..start.len()).map(|j| (fit_mask[j] && !identifiable[j]).then_some(Unidentified::Ignored)).collect();
    loop {
        let mut f = fit_free(model, observed, start, &identifiable, scale)?;
        match weakest(model, &f, n)? {
            Some((j, reason)) if identifiable.iter().filter(|x| **x).count() > 1 || !f.std_errors[j].is_finite() => {
                identifiable[j] = false;
                unidentified[j] = Some(reason);
                if !identifiable.iter().any(|x| *x) {
                    return Err(FitError::NothingToFit);
                }
            }
            _ => {
                f.unidentified = unidentified;
                return Ok(f);
            }
        }
    }
}

/// The parameter the fit `f` cannot determine, if any, with the reason: the largest share of
/// the weakest direction of the scaled Jacobian, where that direction is ill-conditioned or
/// the covariance says so.
fn weakest(model: &impl Model, f: &Fit, n: usize) -> Result<Option<(usize, Unidentified)>, FitError> {
    let free: Vec<usize> = (0..f.values.len()).filter(|&j| f.identifiable[j]).collect();
    let full = jacobian_in_parameters(model, &f.values, n).map_err(|e| FitError::NotConverged(e.to_string()))?;
    let scaled = DMatrix::from_fn(n, free.len(), |i, a| full[(i, free[a])] * f.values[free[a]]);
    let svd = scaled.svd(false, true);
    let (Some(vt), sv) = (svd.v_t, svd.singular_values) else { return Ok(None) };
    let (low, high) = (sv.iter().copied().fold(f64::INFINITY, f64::min), sv.iter().copied().fold(0.0, f64::max));
    let condition = if low > 0.0 { high / low } else { f64::INFINITY };
    let row = (0..sv.len()).min_by(|&a, &b| sv[a].total_cmp(&sv[b])).unwrap_or(0);
    let a = (0..free.len()).max_by(|&x, &y| vt[(row, x)].abs().total_cmp(&vt[(row, y)].abs())).unwrap_or(0);
    let j = free[a];
    let partner = free
        .iter()
        .copied()
        .filter(|&i| i != j)
        .max_by(|&x, &y| f.correlation[j][x].abs().total_cmp(&f.correlation[j][y].abs()));
    let correlation = partner.map(|i| f.correlation[j][i]);
    let covariance_bad = !f.std_errors[j].is_finite();
    let correlated = correlation.is_some_and(|c| !c.is_finite() || c.abs() > MAX_CORRELATION);
    if !(condition > MAX_CONDITION || covariance_bad || correlated) {
        return Ok(None);
    }
    Ok(Some((j, Unidentified::Together { partner, correlation: correlation.unwrap_or(f64::NAN), condition })))
}

/// The fit of the parameters marked `free` (the others held at `start`).
fn fit_free(
    model: &impl Model,
    observed: &[f64],
    start: &[f64],
    is_free: &[bool],
    scale: f64,
) -> Result<Fit, FitError> {
    let n = observed.len();
    let free: Vec<usize> = (0..start.len()).filter(|&j| is_free[j]).collect();
    if free.is_empty() {
        return Err(FitError::NothingToFit);
    }
    let x0 = DVector::from_iterator(free.len(), free.iter().map(|&i| start[i].ln()));
    let penalty = 1e6 * scale;
    let problem = Problem { model, observed, base: start.to_vec(), free: free.clone(), x: x0, penalty };
    let (problem, report) = LevenbergMarquardt::new().with_patience(PATIENCE).minimize(problem);
    let termination = Termination::from(&report.termination);
    if !termination.converged() {
        return Err(FitError::NotConverged(termination.to_string()));
    }
    let values = problem.params_at(&problem.x);
    let predicted = model.predict(&values).map_err(|e| FitError::NotConverged(e.to_string()))?;
    let residuals: Vec<f64> = observed.iter().zip(&predicted).map(|(o, p)| o - p).collect();
    let dof = n - free.len();
    let variance = residuals.iter().map(|r| r * r).sum::<f64>() / dof as f64;
    let t_quantile = StudentsT::new(0.0, 1.0, dof as f64).map(|d| d.inverse_cdf(0.975)).unwrap_or(f64::NAN);
    let (std_errors, ci95, correlation) = uncertainties(model, (&values, n), &free, variance, t_quantile)?;
    Ok(Fit {
        values,
        std_errors,
        ci95,
        identifiable: is_free.to_vec(),
        unidentified: vec![None; start.len()],
        correlation,
        residuals,
        residual_std: variance.sqrt(),
        dof,
        t_quantile,
        termination,
        evaluations: report.number_of_evaluations,
    })
}

/// The Levenberg–Marquardt crate's tolerances (its defaults, `ftol = xtol = gtol`): 30 ε.
const TOLERANCE: f64 = 30.0 * f64::EPSILON;
/// Evaluations per parameter (plus one) before the optimiser gives up.
const PATIENCE: usize = 400;

/// How the Levenberg–Marquardt optimiser ended: the crate's reason (its `TerminationReason`
/// is neither `Clone` nor shown in words: its text is a Rust debug value such as
/// `Converged { ftol: true, xtol: false }`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// Converged: the sum of squares' relative reduction (`ftol`) and/or the parameters'
    /// relative step (`xtol`) fell below the tolerance.
    Converged {
        /// The reduction in the sum of squares.
        ftol: bool,
        /// The step in the parameters.
        xtol: bool,
    },
    /// Converged: the residuals are orthogonal to the Jacobian's columns.
    Orthogonal,
    /// Converged: the residuals are zero.
    ResidualsZero,
    /// Not converged: out of evaluations.
    LostPatience,
    /// Not converged: no improvement possible in machine precision, in the named tolerance.
    NoImprovementPossible(&'static str),
    /// Not converged: the named quantity was not finite.
    Numerical(&'static str),
    /// Not converged: the model could not be evaluated.
    User(&'static str),
    /// Not converged: nothing to fit.
    NoParameters,
    /// Not converged: no residuals.
    NoResiduals,
    /// Not converged: the named quantity had the wrong dimensions.
    WrongDimensions(&'static str),
}

impl From<&TerminationReason> for Termination {
    fn from(reason: &TerminationReason) -> Termination {
        match *reason {
            TerminationReason::Converged { ftol, xtol } => Termination::Converged { ftol, xtol },
            TerminationReason::Orthogonal => Termination::Orthogonal,
            TerminationReason::ResidualsZero => Termination::ResidualsZero,
            TerminationReason::LostPatience => Termination::LostPatience,
            TerminationReason::NoImprovementPossible(what) => Termination::NoImprovementPossible(what),
            TerminationReason::Numerical(what) => Termination::Numerical(what),
            TerminationReason::User(what) => Termination::User(what),
            TerminationReason::NoParameters => Termination::NoParameters,
            TerminationReason::NoResiduals => Termination::NoResiduals,
            TerminationReason::WrongDimensions(what) => Termination::WrongDimensions(what),
        }
    }
}

impl Termination {
    /// Whether the optimiser met its tolerance.
    pub fn converged(self) -> bool {
        matches!(self, Termination::Converged { .. } | Termination::Orthogonal | Termination::ResidualsZero)
    }
}

impl std::fmt::Display for Termination {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let tol = format!("{TOLERANCE:.1e}");
        match *self {
            Termination::Converged { ftol: true, xtol: true } => write!(
                f,
                "converged: the relative reduction in the sum of squares and the relative step in the parameters fell below {tol}"
            ),
            Termination::Converged { ftol: true, .. } => {
                write!(f, "converged: the relative reduction in the sum of squares fell below {tol}")
            }
            Termination::Converged { .. } => write!(f, "converged: the relative step in the parameters fell below {tol}"),
            Termination::Orthogonal => {
                write!(f, "converged: the residuals are orthogonal to the Jacobian's columns (cosine below {tol})")
            }
            Termination::ResidualsZero => f.write_str("converged: the residuals are zero"),
            Termination::LostPatience => write!(
                f,
                "not converged: {PATIENCE} evaluations per parameter (plus one) without meeting the tolerance {tol}"
            ),
            Termination::NoImprovementPossible(what) => {
                write!(f, "not converged: no improvement possible in machine precision ({what} tolerance {tol})")
            }
            Termination::Numerical(what) => write!(f, "not converged: a non-finite {what} was computed"),
            Termination::User(what) => write!(f, "not converged: the model could not be evaluated ({what})"),
            Termination::NoParameters => f.write_str("not converged: there is no parameter to fit"),
            Termination::NoResiduals => f.write_str("not converged: there are no residuals"),
            Termination::WrongDimensions(what) => write!(f, "not converged: wrong dimensions of the {what}"),
        }
    }
}

/// Which parameters the data depend on at all, at the start (a zero column cannot be fitted),
/// and the scale of the data that sets "zero".
fn identifiable(
    model: &impl Model,
    observed: &[f64],
    start: &[f64],
    fit_mask: &[bool],
) -> Result<(Vec<bool>, f64), FitError> {
    let first = model.predict(start).map_err(FitError::Start)?;
    let jac0 = jacobian_in_parameters(model, start, observed.len()).map_err(FitError::Start)?;
    let scale = observed.iter().chain(&first).fold(0.0_f64, |m, v| m.max(v.abs())).max(f64::MIN_POSITIVE);
    let identifiable = (0..start.len())
        .map(|j| {
            let sensitivity = jac0.column(j).amax() * start[j].abs();
            fit_mask[j] && sensitivity > 1e-9 * scale
        })
        .collect();
    Ok((identifiable, scale))
}

/// Standard errors, 95 % intervals and correlations of the `free` parameters from the
/// covariance `variance (JᵀJ)⁻¹` at the optimum; NaN for the parameters held fixed.
#[allow(clippy::type_complexity)]
fn uncertainties(
    model: &impl Model,
    (values, n): (&[f64], usize),
    free: &[usize],
    variance: f64,
    t_quantile: f64,
) -> Result<(Vec<f64>, Vec<(f64, f64)>, Vec<Vec<f64>>), FitError> {
    let k = free.len();
    let full = jacobian_in_parameters(model, values, n).map_err(|e| FitError::NotConverged(e.to_string()))?;
    let jac = DMatrix::from_fn(n, k, |i, j| full[(i, free[j])]);
    let normal = jac.transpose() * &jac;
    let inverse = normal.try_inverse().unwrap_or_else(|| DMatrix::from_element(k, k, f64::NAN));
    let cov = inverse * variance;
    let m = values.len();
    let (mut std_errors, mut ci95) = (vec![f64::NAN; m], vec![(f64::NAN, f64::NAN); m]);
    let mut correlation = vec![vec![f64::NAN; m]; m];
    for (a, &i) in free.iter().enumerate() {
        let se = cov[(a, a)].sqrt();
        std_errors[i] = se;
        ci95[i] = (values[i] - t_quantile * se, values[i] + t_quantile * se);
        for (b, &j) in free.iter().enumerate() {
            correlation[i][j] = cov[(a, b)] / (cov[(a, a)] * cov[(b, b)]).sqrt();
        }
    }
    Ok((std_errors, ci95, correlation))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_termination_converges_where_the_crate_says_it_succeeded() {
        let reasons = [
            TerminationReason::Converged { ftol: true, xtol: false },
            TerminationReason::Converged { ftol: false, xtol: true },
            TerminationReason::Orthogonal,
            TerminationReason::ResidualsZero,
            TerminationReason::LostPatience,
            TerminationReason::NoImprovementPossible("gtol"),
            TerminationReason::Numerical("jacobian"),
            TerminationReason::User("predict"),
            TerminationReason::NoParameters,
            TerminationReason::NoResiduals,
            TerminationReason::WrongDimensions("jacobian"),
        ];
        for r in &reasons {
            let t = Termination::from(r);
            assert_eq!(t.converged(), r.was_successful(), "{r:?}");
            assert_eq!(t.to_string().starts_with("converged"), t.converged(), "{t}");
        }
    }

    #[test]
    fn straight_line_through_exact_data_and_its_interval() {
        // y = a x + b with a = 2, b = 3, and a small alternating residual.
        let xs: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let obs: Vec<f64> =
            xs.iter().enumerate().map(|(i, x)| 2.0 * x + 3.0 + if i % 2 == 0 { 0.01 } else { -0.01 }).collect();
        let model = |p: &[f64]| Ok(xs.iter().map(|x| p[0] * x + p[1]).collect());
        let f = fit(&model, &obs, &[1.0, 1.0], &[true, true]).unwrap();
        assert!((f.values[0] - 2.0).abs() < 1e-2 && (f.values[1] - 3.0).abs() < 3e-2, "{:?}", f.values);
        assert!(f.ci95[0].0 < 2.0 && f.ci95[0].1 > 2.0);
        assert!(f.correlation[0][1] < -0.5, "slope and intercept anti-correlate: {:?}", f.correlation);
        assert_eq!(f.dof, 8);
    }

    #[test]
    fn a_parameter_the_data_ignore_is_held() {
        let model = |p: &[f64]| Ok(vec![p[0], 2.0 * p[0], 3.0 * p[0], 4.0 * p[0]]);
        let f = fit(&model, &[1.1, 2.0, 2.9, 4.1], &[0.5, 7.0], &[true, true]).unwrap();
        assert_eq!(f.identifiable, vec![true, false]);
        assert_eq!(f.values[1], 7.0);
        assert!(f.std_errors[1].is_nan());
        assert!(matches!(fit(&model, &[1.0], &[0.5, 7.0], &[true, false]), Err(FitError::TooFewRows { .. })));
    }

    #[test]
    fn parameters_the_data_see_only_together_are_held_with_the_reason() {
        // y = a b x: only the product is determined. One of the two is held (with its reason
        // and no interval), and the other then fits the product exactly: a b = 6.
        let xs: Vec<f64> = (1..12).map(|i| i as f64).collect();
        let obs: Vec<f64> =
            xs.iter().enumerate().map(|(i, x)| 6.0 * x + if i % 2 == 0 { 1e-3 } else { -1e-3 }).collect();
        let model = |p: &[f64]| Ok(xs.iter().map(|x| p[0] * p[1] * x).collect());
        let f = fit(&model, &obs, &[1.0, 2.0], &[true, true]).unwrap();
        assert_eq!(f.identifiable.iter().filter(|x| **x).count(), 1, "{:?}", f.identifiable);
        let held = f.identifiable.iter().position(|x| !x).unwrap();
        let why = f.unidentified[held].as_ref().unwrap().describe(&["a", "b"]);
        assert!(why.contains("condition number") && why.contains(["b", "a"][held]), "{why}");
        assert!(f.std_errors[held].is_nan() && f.ci95[held].0.is_nan());
        assert!((f.values[0] * f.values[1] - 6.0).abs() < 1e-4, "{:?}", f.values);
        // y = a x + b x²: both determined, nothing held.
        let obs2: Vec<f64> = xs.iter().map(|x| 2.0 * x + 0.5 * x * x).collect();
        let model2 = |p: &[f64]| Ok(xs.iter().map(|x| p[0] * x + p[1] * x * x).collect());
        let f2 = fit(&model2, &obs2, &[1.0, 1.0], &[true, true]).unwrap();
        assert_eq!(f2.identifiable, vec![true, true]);
        assert!(f2.unidentified.iter().all(Option::is_none));
    }
}
