//! The fit: vehicle-file fields chosen by path, moved by Levenberg–Marquardt (the
//! `levenberg-marquardt` crate, MINPACK's algorithm) until the weighted residuals
//! (model − measured) / σ are least in the sum of squares; then the statistics from the
//! Jacobian at the optimum.
//!
//! Bounds `LO:HI` are kept by the transform x = LO + (HI − LO)(1 + sin u)/2 (MINUIT's), so
//! the optimiser works unbounded in u; a parameter without bounds moves as
//! x = x0 + |x0| u. A trial point the model cannot answer (an invalid vehicle, a stroke at
//! which the vehicle does not stand) counts as far worse than any answered one, so the
//! optimiser steps back from it; at the start or at the optimum it is an error.
//!
//! Statistics: J is the Jacobian of the weighted residuals in the fields' own units
//! (central differences, columns in parallel). Its columns scaled by |x_j| have the
//! singular value decomposition U S Vᵀ; a right singular vector v_k is a combination
//! Σ v_jk Δx_j/|x_j| of relative changes whose standard error is 1/s_k. A combination
//! with s_k < [`RANK_TOLERANCE`] s_max (rank deficient) or 1/s_k > [`MAX_RELATIVE_ERROR`]
//! (the data move it by less than its size) is *not determined*; every parameter with a
//! component above [`NOT_DETERMINED_SHARE`] in one is reported as not identifiable, with no
//! standard error, and the determined combinations are listed instead. The covariance is
//! the pseudo-inverse over the determined directions, C = D V S⁻² Vᵀ D; the standard
//! error is √C_jj and the 95 % interval ±1.96 of it (σ taken as known, not rescaled by
//! χ²/dof).

use std::str::FromStr;
use std::sync::atomic::{AtomicUsize, Ordering};

use atv_vehicle::{Override, RawVehicle, apply_overrides, field_values};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector, Dyn};
use rayon::prelude::*;
use serde::Serialize;
use thiserror::Error;

/// A combination whose singular value is below this fraction of the largest is numerically
/// rank deficient.
pub const RANK_TOLERANCE: f64 = 1e-7;
/// A combination of relative changes whose standard error exceeds this is not determined
/// by the data.
pub const MAX_RELATIVE_ERROR: f64 = 0.5;
/// A parameter taking more than this share (|v_jk|) of an undetermined combination is not
/// identifiable.
pub const NOT_DETERMINED_SHARE: f64 = 0.1;
/// Two-sided 95 % quantile of the normal distribution.
pub const Z_95: f64 = 1.959_963_984_540_054;
/// Weighted residual given to a trial point the model cannot answer.
const PENALTY: f64 = 1e8;

/// One measured value, in any consistent units (the residual is (model − value) / σ).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Observed {
    /// What it is, for reports (`line 3 eta1_deg`).
    pub label: String,
    /// The file line it came from, if any.
    pub line: Option<usize>,
    /// The measured value.
    pub value: f64,
    /// Its standard deviation (> 0).
    pub sigma: f64,
}

/// Why the model gave no prediction.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PredictError {
    /// The vehicle with these parameter values fails validation.
    #[error("the vehicle is invalid: {0}")]
    Vehicle(String),
    /// A static solve failed.
    #[error("{}{message}", line.map(|l| format!("line {l}: ")).unwrap_or_default())]
    Solve {
        /// The measurement file line of the condition.
        line: Option<usize>,
        /// The solver's message.
        message: String,
        /// Whether the solver refused the condition (a stroke outside the cylinder's
        /// range, a vehicle that cannot stand or that would stand through the ground there)
        /// rather than failed: the data's or the vehicle's, not the solver's.
        refused: bool,
    },
    /// Anything else the model needs.
    #[error("{0}")]
    Model(String),
}

/// What a fit is fitted to: observations, and the model's prediction of each for a
/// vehicle file. `predict` must return one value per observation, in order.
pub trait Model: Sync {
    /// The observations.
    fn observed(&self) -> Vec<Observed>;
    /// The model's value of each observation for this vehicle file.
    fn predict(&self, raw: &RawVehicle) -> Result<Vec<f64>, PredictError>;
}

/// `PATH` or `PATH=LO:HI`: a vehicle-file field to fit (`[*]` moves every element
/// together), with optional bounds in the field's own unit.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeParameter {
    /// The field path, e.g. `units[*].suspension.torsion_stiffness_n_m_per_rad`.
    pub path: String,
    /// Bounds (LO < HI), in the field's unit.
    pub bounds: Option<(f64, f64)>,
}

impl FromStr for FreeParameter {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let (path, bounds) = match text.split_once('=') {
            None => (text.trim(), None),
            Some((path, range)) => {
                let (lo, hi) = range
                    .split_once(':')
                    .ok_or_else(|| format!("`{text}`: bounds are LO:HI, e.g. {path}=60:200"))?;
                let number = |s: &str| {
                    s.trim()
                        .parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| format!("`{text}`: bound `{s}` is not a finite number"))
                };
                let (lo, hi) = (number(lo)?, number(hi)?);
                if lo >= hi {
                    return Err(format!(
                        "`{text}`: the lower bound {lo} must be below the upper {hi}"
                    ));
                }
                // The bounded transform scales by HI − LO: it must be a number too.
                if !(hi - lo).is_finite() {
                    return Err(format!(
                        "`{text}`: the bounds are {lo:e} and {hi:e}, a range wider than any number \
                         (give bounds the field could take)"
                    ));
                }
                (path.trim(), Some((lo, hi)))
            }
        };
        if path.is_empty() {
            return Err(format!("`{text}`: expected PATH or PATH=LO:HI"));
        }
        // The path is checked like an override's (syntax here, existence at the fit).
        Override::from_str(&format!("{path}=0")).map_err(|e| e.to_string())?;
        Ok(FreeParameter {
            path: path.to_string(),
            bounds,
        })
    }
}

/// Why a fit failed.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum FitError {
    /// A free parameter cannot be fitted (no such numeric field, elements that differ,
    /// a start outside its bounds, named twice).
    #[error("--free {path}: {reason}")]
    Parameter {
        /// The path.
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// Fewer measurements than parameters.
    #[error(
        "{measurements} measurement(s) cannot determine {parameters} parameter(s): give more rows or fewer --free"
    )]
    TooFewMeasurements {
        /// Measured values.
        measurements: usize,
        /// Free parameters.
        parameters: usize,
    },
    /// The model cannot answer at the starting vehicle.
    #[error("at the starting vehicle: {0}")]
    Start(PredictError),
    /// The optimiser stopped without an optimum.
    #[error(
        "the optimiser stopped without converging ({termination}); χ² = {chi_square:.6e} at {at}"
    )]
    Solver {
        /// Why it stopped.
        termination: String,
        /// χ² where it stopped.
        chi_square: f64,
        /// The parameter values there.
        at: String,
    },
    /// The model cannot answer at the optimum (for the statistics).
    #[error("at the optimum {at}: {error}")]
    Optimum {
        /// The parameter values.
        at: String,
        /// Why.
        error: PredictError,
    },
}

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct FittedParameter {
    /// The field path.
    pub path: String,
    /// The value at the start, in the field's unit.
    pub start: f64,
    /// The fitted value.
    pub value: f64,
    /// Its standard error, `None` when the data do not determine it.
    pub std_error: Option<f64>,
    /// The standard error times √(χ²/dof) when χ²/dof > 1: the spread if the misfit,
    /// rather than the given σ, is the measurements' noise. `None` when not determined.
    pub std_error_scaled: Option<f64>,
    /// value ± 1.96 std_error, `None` when not determined.
    pub interval: Option<[f64; 2]>,
    /// Whether the data determine it.
    pub identifiable: bool,
    /// Whether it ended at one of its bounds (its interval then means little).
    pub at_bound: bool,
    /// Its bounds.
    pub bounds: Option<[f64; 2]>,
}

/// A combination of relative parameter changes Σ c_j Δx_j / |x_j|.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Combination {
    /// One coefficient per parameter (unit length).
    pub coefficients: Vec<f64>,
    /// Its standard error (1/s_k).
    pub std_error: f64,
    /// Whether the data determine it.
    pub determined: bool,
}

/// One measured value at the optimum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Residual {
    /// The observation.
    #[serde(flatten)]
    pub observed: Observed,
    /// The model's value at the optimum.
    pub model: f64,
    /// (model − value) / σ.
    pub weighted: f64,
}

/// A finished fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Fit {
    /// The fitted parameters, in the order given.
    pub parameters: Vec<FittedParameter>,
    /// Correlation matrix of the parameters (`None` where one is not identifiable).
    pub correlation: Vec<Vec<Option<f64>>>,
    /// Every measured value at the optimum.
    pub residuals: Vec<Residual>,
    /// Σ weighted², at the optimum.
    pub chi_square: f64,
    /// χ² at the start.
    pub start_chi_square: f64,
    /// Degrees of freedom, measurements − parameters.
    pub dof: usize,
    /// Largest over smallest singular value of the scaled Jacobian (∞ shown as `None`).
    pub condition_number: Option<f64>,
    /// Every combination (right singular vector), most determined first.
    pub combinations: Vec<Combination>,
    /// Model evaluations (each: every condition solved once).
    pub evaluations: usize,
    /// Why the optimiser stopped.
    pub termination: String,
    /// The calibrated vehicle file.
    #[serde(skip)]
    pub vehicle: RawVehicle,
}

impl Fit {
    /// Whether every parameter is determined by the data.
    pub fn all_identifiable(&self) -> bool {
        self.parameters.iter().all(|p| p.identifiable)
    }
}

#[derive(Debug, Clone, Copy)]
struct Transform {
    start: f64,
    scale: f64,
    bounds: Option<(f64, f64)>,
}

impl Transform {
    fn external(&self, u: f64) -> f64 {
        match self.bounds {
            Some((lo, hi)) => lo + (hi - lo) * (1.0 + u.sin()) / 2.0,
            None => self.start + self.scale * u,
        }
    }
    fn internal(&self, x: f64) -> f64 {
        match self.bounds {
            Some((lo, hi)) => (2.0 * (x - lo) / (hi - lo) - 1.0).clamp(-1.0, 1.0).asin(),
            None => (x - self.start) / self.scale,
        }
    }
}

struct Evaluator<'a> {
    base: &'a RawVehicle,
    paths: Vec<String>,
    model: &'a dyn Model,
    observed: Vec<Observed>,
    evaluations: AtomicUsize,
}

fn show(paths: &[String], x: &[f64]) -> String {
    paths
        .iter()
        .zip(x)
        .map(|(p, v)| format!("{p}={v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

impl Evaluator<'_> {
    fn vehicle(&self, x: &[f64]) -> Result<RawVehicle, PredictError> {
        let overrides = self
            .paths
            .iter()
            .zip(x)
            .map(|(path, value)| Override::from_str(&format!("{path}={value}")))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| PredictError::Vehicle(e.to_string()))?;
        apply_overrides(self.base, &overrides).map_err(|e| PredictError::Vehicle(e.to_string()))
    }

    /// Weighted residuals at x (external).
    fn residuals(&self, x: &[f64]) -> Result<Vec<f64>, PredictError> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let predicted = self.model.predict(&self.vehicle(x)?)?;
        if predicted.len() != self.observed.len() {
            return Err(PredictError::Model(format!(
                "{} predictions for {} observations",
                predicted.len(),
                self.observed.len()
            )));
        }
        let r: Vec<f64> = predicted
            .iter()
            .zip(&self.observed)
            .map(|(p, o)| (p - o.value) / o.sigma)
            .collect();
        match r.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(PredictError::Model(format!(
                "{}: the model value is not finite",
                self.observed[i].label
            ))),
            None => Ok(r),
        }
    }

    /// Central-difference Jacobian (one-sided where a side fails or a bound is met) of the
    /// residuals r0 at `x`, columns in parallel; `step(j)` is the step of column j and
    /// `limits(j)` the interval the column's samples must stay in.
    fn jacobian(
        &self,
        x: &[f64],
        r0: &[f64],
        step: impl Fn(usize) -> f64 + Sync,
        limits: impl Fn(usize) -> (f64, f64) + Sync,
    ) -> Result<DMatrix<f64>, PredictError> {
        let m = r0.len();
        let columns: Vec<Result<Vec<f64>, PredictError>> = (0..x.len())
            .into_par_iter()
            .map(|j| {
                let h = step(j);
                let (lo, hi) = limits(j);
                let at = |v: f64| {
                    let mut p = x.to_vec();
                    p[j] = v;
                    self.residuals(&p)
                };
                let plus = (x[j] + h <= hi).then(|| at(x[j] + h)).and_then(Result::ok);
                let minus = (x[j] - h >= lo).then(|| at(x[j] - h)).and_then(Result::ok);
                match (plus, minus) {
                    (Some(p), Some(n)) => Ok((0..m).map(|i| (p[i] - n[i]) / (2.0 * h)).collect()),
                    (Some(p), None) => Ok((0..m).map(|i| (p[i] - r0[i]) / h).collect()),
                    (None, Some(n)) => Ok((0..m).map(|i| (r0[i] - n[i]) / h).collect()),
                    (None, None) => at(x[j] + h).and_then(|_| at(x[j] - h)).map(|_| Vec::new()),
                }
            })
            .collect();
        let mut jac = DMatrix::zeros(m, x.len());
        for (j, column) in columns.into_iter().enumerate() {
            let column = column?;
            if column.len() != m {
                return Err(PredictError::Model("no Jacobian column".into()));
            }
            jac.set_column(j, &DVector::from_vec(column));
        }
        Ok(jac)
    }
}

struct Problem<'a> {
    evaluator: &'a Evaluator<'a>,
    transforms: Vec<Transform>,
    u: DVector<f64>,
    residuals: Option<Vec<f64>>,
}

impl Problem<'_> {
    fn external(&self, u: &DVector<f64>) -> Vec<f64> {
        self.transforms
            .iter()
            .zip(u.iter())
            .map(|(t, &u)| t.external(u))
            .collect()
    }
}

/// Step of the internal-coordinate differences.
const INTERNAL_STEP: f64 = 1e-5;

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, u: &DVector<f64>) {
        self.u.copy_from(u);
        self.residuals = Some(
            self.evaluator
                .residuals(&self.external(u))
                .unwrap_or_else(|_| vec![PENALTY; self.evaluator.observed.len()]),
        );
    }

    fn params(&self) -> DVector<f64> {
        self.u.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        self.residuals.clone().map(DVector::from_vec)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let r0 = self.residuals.as_ref()?;
        // Differences in u: evaluate through the transform.
        let m = r0.len();
        let u = self.u.clone();
        let columns: Vec<Option<Vec<f64>>> = (0..u.len())
            .into_par_iter()
            .map(|j| {
                let at = |d: f64| {
                    let mut p = u.clone();
                    p[j] += d;
                    self.evaluator.residuals(&self.external(&p)).ok()
                };
                let h = INTERNAL_STEP;
                match (at(h), at(-h)) {
                    (Some(p), Some(n)) => Some((0..m).map(|i| (p[i] - n[i]) / (2.0 * h)).collect()),
                    (Some(p), None) => Some((0..m).map(|i| (p[i] - r0[i]) / h).collect()),
                    (None, Some(n)) => Some((0..m).map(|i| (r0[i] - n[i]) / h).collect()),
                    (None, None) => None,
                }
            })
            .collect();
        let mut jac = DMatrix::zeros(m, u.len());
        for (j, column) in columns.into_iter().enumerate() {
            jac.set_column(j, &DVector::from_vec(column?));
        }
        Some(jac)
    }
}

fn termination_name(t: &TerminationReason) -> String {
    match t {
        TerminationReason::Converged { ftol, xtol } => match (ftol, xtol) {
            (true, true) => "converged (χ² and parameters)".into(),
            (true, false) => "converged (χ²)".into(),
            _ => "converged (parameters)".into(),
        },
        TerminationReason::ResidualsZero => "residuals zero".into(),
        TerminationReason::Orthogonal => "converged (gradient orthogonal)".into(),
        TerminationReason::NoImprovementPossible(what) => {
            format!("converged (no further improvement within {what})")
        }
        TerminationReason::LostPatience => "too many evaluations".into(),
        TerminationReason::User(what) => format!("the model failed computing the {what}"),
        TerminationReason::Numerical(what) => format!("non-finite {what}"),
        other => format!("{other:?}"),
    }
}

fn converged(t: &TerminationReason) -> bool {
    matches!(
        t,
        TerminationReason::Converged { .. }
            | TerminationReason::ResidualsZero
            | TerminationReason::Orthogonal
            | TerminationReason::NoImprovementPossible(_)
    )
}

/// Fits `free` fields of the vehicle file `raw` to `model`'s observations.
///
/// ```
/// use atv_calibration::{FreeParameter, Measurements, fit};
/// use atv_vehicle::{RawVehicle, Vehicle};
///
/// // Pitches measured on a vehicle with softer torsion bars (k_t = 110, not 123).
/// let csv = "stroke_change_mm,eta1_deg,eta1_deg_sigma,eta2_deg,eta2_deg_sigma
/// -40,21.315,0.01,-16.250,0.01
/// -20,10.428,0.01,-8.133,0.01
/// -10,4.873,0.01,-4.395,0.01
/// ";
/// let measured = Measurements::from_csv(csv, &Vehicle::paper())?;
/// let free: FreeParameter = "units[*].suspension.torsion_stiffness_n_m_per_rad=60:250".parse()?;
/// let found = fit(&RawVehicle::paper(), &[free], &measured)?;
/// assert!((found.parameters[0].value - 110.0).abs() < 5.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
///
/// [`FitError`]: a parameter path or bound that does not apply, a model that cannot
/// predict at the start, or an optimiser that cannot go on.
pub fn fit(raw: &RawVehicle, free: &[FreeParameter], model: &dyn Model) -> Result<Fit, FitError> {
    let tree = serde_json::to_value(raw).map_err(|e| FitError::Parameter {
        path: "(vehicle)".into(),
        reason: e.to_string(),
    })?;
    let mut transforms = Vec::new();
    for (index, parameter) in free.iter().enumerate() {
        let bad = |reason: String| FitError::Parameter {
            path: parameter.path.clone(),
            reason,
        };
        if free[..index].iter().any(|p| p.path == parameter.path) {
            return Err(bad("named twice".into()));
        }
        let values = field_values(&tree, &parameter.path).map_err(|e| bad(e.to_string()))?;
        let start = values[0];
        if values
            .iter()
            .any(|v| (v - start).abs() > 1e-12 * start.abs().max(1.0))
        {
            return Err(bad(format!(
                "the elements differ ({}); [*] fits one value for all: fit them one by one, or --set them equal first",
                values
                    .iter()
                    .map(f64::to_string)
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        if let Some((lo, hi)) = parameter.bounds
            && !(lo..=hi).contains(&start)
        {
            return Err(bad(format!(
                "the start {start} is outside the bounds {lo}:{hi}"
            )));
        }
        transforms.push(Transform {
            start,
            scale: if start == 0.0 { 1.0 } else { start.abs() },
            bounds: parameter.bounds,
        });
    }
    let observed = model.observed();
    if observed.len() <= free.len() {
        return Err(FitError::TooFewMeasurements {
            measurements: observed.len(),
            parameters: free.len(),
        });
    }
    let evaluator = Evaluator {
        base: raw,
        paths: free.iter().map(|p| p.path.clone()).collect(),
        model,
        observed,
        evaluations: AtomicUsize::new(0),
    };
    let start: Vec<f64> = transforms.iter().map(|t| t.start).collect();
    let r_start = evaluator.residuals(&start).map_err(FitError::Start)?;
    let start_chi_square = r_start.iter().map(|r| r * r).sum::<f64>();

    let u0 = DVector::from_iterator(
        transforms.len(),
        transforms.iter().map(|t| t.internal(t.start)),
    );
    let problem = Problem {
        evaluator: &evaluator,
        transforms: transforms.clone(),
        u: u0,
        residuals: Some(r_start),
    };
    let (problem, report) = LevenbergMarquardt::new()
        .with_patience(200)
        .minimize(problem);
    let x = problem.external(&problem.u);
    let termination = termination_name(&report.termination);
    let r = match &problem.residuals {
        Some(r) if r.iter().all(|v| v.abs() < PENALTY) => r.clone(),
        _ => evaluator.residuals(&x).map_err(|error| FitError::Optimum {
            at: show(&evaluator.paths, &x),
            error,
        })?,
    };
    let chi_square = r.iter().map(|v| v * v).sum::<f64>();
    if !converged(&report.termination) {
        return Err(FitError::Solver {
            termination,
            chi_square,
            at: show(&evaluator.paths, &x),
        });
    }

    // Statistics in the fields' own units.
    let scale: Vec<f64> = x
        .iter()
        .map(|v| if *v == 0.0 { 1.0 } else { v.abs() })
        .collect();
    let jac = evaluator
        .jacobian(
            &x,
            &r,
            |j| match transforms[j].bounds {
                Some((lo, hi)) => 1e-5 * (hi - lo),
                None => 1e-5 * scale[j],
            },
            |j| {
                transforms[j]
                    .bounds
                    .unwrap_or((f64::NEG_INFINITY, f64::INFINITY))
            },
        )
        .map_err(|error| FitError::Optimum {
            at: show(&evaluator.paths, &x),
            error,
        })?;
    let p = x.len();
    let scaled = &jac * DMatrix::from_diagonal(&DVector::from_vec(scale.clone()));
    let svd = scaled.svd(false, true);
    let v_t = svd.v_t.unwrap_or_else(|| DMatrix::identity(p, p));
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    let s_max = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let combinations: Vec<Combination> = order
        .iter()
        .map(|&k| {
            let s = svd.singular_values[k];
            let mut coefficients: Vec<f64> = v_t.row(k).iter().copied().collect();
            // Sign: the largest coefficient positive, so the output is stable.
            let lead = coefficients
                .iter()
                .copied()
                .max_by(|a, b| a.abs().total_cmp(&b.abs()))
                .unwrap_or(1.0);
            if lead < 0.0 {
                coefficients.iter_mut().for_each(|c| *c = -*c);
            }
            Combination {
                coefficients,
                std_error: if s > 0.0 { 1.0 / s } else { f64::INFINITY },
                determined: s > RANK_TOLERANCE * s_max && s > 0.0 && 1.0 / s <= MAX_RELATIVE_ERROR,
            }
        })
        .collect();
    let identifiable: Vec<bool> = (0..p)
        .map(|j| {
            combinations
                .iter()
                .filter(|c| !c.determined)
                .all(|c| c.coefficients[j].abs() <= NOT_DETERMINED_SHARE)
        })
        .collect();
    let mut covariance = DMatrix::zeros(p, p);
    for c in combinations.iter().filter(|c| c.determined) {
        let v = DVector::from_vec(c.coefficients.clone());
        covariance += (&v * v.transpose()) * (c.std_error * c.std_error);
    }
    for i in 0..p {
        for j in 0..p {
            covariance[(i, j)] *= scale[i] * scale[j];
        }
    }
    let dof = evaluator.observed.len() - p;
    let inflation = (chi_square / dof as f64).sqrt().max(1.0);
    let parameters: Vec<FittedParameter> = free
        .iter()
        .enumerate()
        .map(|(j, parameter)| {
            let se = identifiable[j].then(|| covariance[(j, j)].max(0.0).sqrt());
            let at_bound = parameter.bounds.is_some_and(|(lo, hi)| {
                let tol = 1e-6 * (hi - lo);
                x[j] - lo <= tol || hi - x[j] <= tol
            });
            FittedParameter {
                path: parameter.path.clone(),
                start: transforms[j].start,
                value: x[j],
                std_error: se,
                std_error_scaled: se.map(|se| se * inflation),
                interval: se.map(|se| [x[j] - Z_95 * se, x[j] + Z_95 * se]),
                identifiable: identifiable[j],
                at_bound,
                bounds: parameter.bounds.map(|(lo, hi)| [lo, hi]),
            }
        })
        .collect();
    let correlation = (0..p)
        .map(|i| {
            (0..p)
                .map(|j| {
                    (identifiable[i] && identifiable[j]).then(|| {
                        let d = (covariance[(i, i)] * covariance[(j, j)]).sqrt();
                        if d > 0.0 { covariance[(i, j)] / d } else { 0.0 }
                    })
                })
                .collect()
        })
        .collect();
    let vehicle = evaluator.vehicle(&x).map_err(|error| FitError::Optimum {
        at: show(&evaluator.paths, &x),
        error,
    })?;
    let residuals = evaluator
        .observed
        .iter()
        .zip(&r)
        .map(|(o, w)| Residual {
            observed: o.clone(),
            model: o.value + w * o.sigma,
            weighted: *w,
        })
        .collect();
    let s_min = svd
        .singular_values
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    Ok(Fit {
        parameters,
        correlation,
        residuals,
        chi_square,
        start_chi_square,
        dof,
        condition_number: (s_min > 0.0).then(|| s_max / s_min),
        combinations,
        evaluations: evaluator.evaluations.load(Ordering::Relaxed),
        termination,
        vehicle,
    })
}
