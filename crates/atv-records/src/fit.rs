//! `atv fit --format json`: calibrated vehicle-file fields with their standard errors,
//! intervals and correlations, what the data determine, and every residual.

use atv_calibration::{Fit, KeyUnit, Measurements};
use serde::Serialize;

/// One fitted field.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct FittedParameterRecord {
    /// The field path.
    pub path: String,
    /// Its value in the file, in its file unit.
    pub start: f64,
    /// The fitted value, in its file unit.
    pub value: f64,
    /// Left out, with `not_computed` saying why, for a field the data do not determine.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub std_error: Option<f64>,
    /// Standard error scaled by the reduced χ².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub std_error_scaled: Option<f64>,
    /// 95 % interval.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interval: Option<[f64; 2]>,
    /// The keys left out and why.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub not_computed: Vec<&'static str>,
    /// Whether the data determine it on its own.
    pub identifiable: bool,
    /// Whether it ended at a bound.
    pub at_bound: bool,
    /// Its bounds, in its file unit.
    pub bounds: Option<[f64; 2]>,
}

/// One measurement against the fitted model, in the unit its key names.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct ResidualRecord {
    /// Line of the measurements file.
    pub line: usize,
    /// The measured quantity (an `atv attitude` JSON key).
    pub key: String,
    /// Unit of measured, model and sigma.
    pub unit: &'static str,
    /// Measured value.
    pub measured: f64,
    /// The fitted model's value.
    pub model: f64,
    /// Measurement standard deviation.
    pub sigma: f64,
    /// (model − measured) / sigma.
    pub weighted: f64,
}

/// One combination of the parameters (an SVD direction of the scaled Jacobian).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct CombinationRecord {
    /// One coefficient per parameter, of its relative change.
    pub relative_coefficients: Vec<f64>,
    /// `None` (null) for a combination the data do not move at all.
    pub std_error: Option<f64>,
    /// Whether the data determine it.
    pub determined: bool,
}

/// `atv fit --format json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct FitRecord {
    /// Every free parameter.
    pub parameters: Vec<FittedParameterRecord>,
    /// Correlation of every pair of parameters (null where undetermined).
    pub correlation: Vec<Vec<Option<f64>>>,
    /// The SVD's parameter combinations, best determined first.
    pub combinations: Vec<CombinationRecord>,
    /// Every measurement's residual.
    pub residuals: Vec<ResidualRecord>,
    /// χ² at the optimum.
    pub chi_square: f64,
    /// Degrees of freedom.
    pub dof: usize,
    /// χ² / dof.
    pub reduced_chi_square: f64,
    /// χ² at the start.
    pub start_chi_square: f64,
    /// Condition number of the scaled Jacobian (null if infinite).
    pub condition_number: Option<f64>,
    /// Whether every parameter is identifiable.
    pub all_identifiable: bool,
    /// Model evaluations.
    pub evaluations: usize,
    /// Why the optimiser stopped.
    pub termination: String,
    /// Where the calibrated vehicle file was written.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vehicle_written: Option<String>,
}

/// The unit a measurement key carries, as printed.
pub fn unit_name(unit: KeyUnit) -> &'static str {
    match unit {
        KeyUnit::Degrees => "deg",
        KeyUnit::Millimetres => "mm",
        KeyUnit::Newtons => "N",
        KeyUnit::NewtonMetres => "N·m",
        KeyUnit::Count => "",
    }
}

/// A finite number or `None` (JSON null): no NaN or infinity in output.
fn finite(value: f64) -> Option<f64> {
    value.is_finite().then_some(value)
}

impl FitRecord {
    /// The record of a fit to `data`; `vehicle_written` is where the caller saved the
    /// calibrated vehicle file, if it did.
    pub fn new(data: &Measurements, result: &Fit, vehicle_written: Option<String>) -> Self {
        let measured = data
            .conditions
            .iter()
            .flat_map(|c| c.measurements.iter().map(move |m| (c.line, m)));
        FitRecord {
        parameters: result
            .parameters
            .iter()
            .map(|p| FittedParameterRecord {
                path: p.path.clone(),
                start: p.start,
                value: p.value,
                std_error: p.std_error,
                std_error_scaled: p.std_error_scaled,
                interval: p.interval,
                not_computed: if p.std_error.is_none() {
                    vec![
                        "std_error, std_error_scaled, interval: the data do not determine this field \
                         on its own (see combinations for what they do determine)",
                    ]
                } else {
                    Vec::new()
                },
                identifiable: p.identifiable,
                at_bound: p.at_bound,
                bounds: p.bounds,
            })
            .collect(),
        correlation: result.correlation.clone(),
        combinations: result
            .combinations
            .iter()
            .map(|c| CombinationRecord {
                relative_coefficients: c.coefficients.clone(),
                std_error: finite(c.std_error),
                determined: c.determined,
            })
            .collect(),
        residuals: measured
            .zip(&result.residuals)
            .map(|((line, m), r)| {
                let per = 1.0 / m.key.unit.to_si();
                ResidualRecord {
                    line,
                    key: m.key.text.clone(),
                    unit: unit_name(m.key.unit),
                    measured: m.value * per,
                    model: r.model * per,
                    sigma: m.sigma * per,
                    weighted: r.weighted,
                }
            })
            .collect(),
        chi_square: result.chi_square,
        dof: result.dof,
        reduced_chi_square: result.chi_square / result.dof as f64,
        start_chi_square: result.start_chi_square,
        condition_number: result.condition_number.and_then(finite),
        all_identifiable: result.all_identifiable(),
        evaluations: result.evaluations,
        termination: result.termination.clone(),
        vehicle_written,
    }
    }
}
