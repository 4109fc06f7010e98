//! Calibration: vehicle-file fields fitted to measured attitudes.
//!
//! A built vehicle differs from its drawings. This crate reads measurements (CSV text:
//! one row per set of cylinder strokes, quantities named by their `atv attitude` JSON
//! keys, converted to SI on reading: [`Measurements`]), and fits chosen vehicle-file
//! fields ([`FreeParameter`], paths as in `--set`, `[*]` for every element) by bounded
//! Levenberg–Marquardt ([`fit()`]). The answer ([`Fit`]) has each parameter's value,
//! standard error and 95 % interval from the Jacobian at the optimum, the correlation
//! matrix, every weighted residual, χ² and its degrees of freedom, and says which
//! parameters the data cannot separate, with the combinations they do determine.
//!
//! The predictions come from [`atv_dynamics::StaticSolver`]; any other prediction (the
//! paper's derived facts, in `atv-report`) implements [`Model`]. This crate does no file
//! or terminal I/O and knows nothing of the command line.
//!
//! ```
//! use atv_calibration::{FreeParameter, Measurements, fit};
//! use atv_dynamics::StaticSolver;
//! use atv_vehicle::{PAPER_VEHICLE_JSON, Vehicle, load, parse_raw};
//!
//! // "Measure" η1 on a vehicle whose bars are 10 % softer than the drawing's 123 N·m/rad.
//! let softer = load(PAPER_VEHICLE_JSON, &["units[*].suspension.torsion_stiffness_n_m_per_rad=110.7".parse()?])?;
//! let solver = StaticSolver::new(&softer);
//! let mut csv = String::from("stroke_change_mm,eta1_deg,eta1_deg_sigma\n");
//! for stroke_mm in [-19.0, -10.0, 10.0] {
//!     let eta1 = solver.solve_common(stroke_mm * 1e-3)?.units[0].pitch.to_degrees();
//!     csv.push_str(&format!("{stroke_mm},{eta1:.4},0.01\n"));
//! }
//!
//! let raw = parse_raw(PAPER_VEHICLE_JSON)?;
//! let data = Measurements::from_csv(&csv, &Vehicle::try_from(&raw)?)?;
//! let free: FreeParameter = "units[*].suspension.torsion_stiffness_n_m_per_rad=50:250".parse()?;
//! let result = fit(&raw, &[free], &data)?;
//! let k = &result.parameters[0];
//! assert!((k.value - 110.7).abs() < 0.1, "{}", k.value);
//! let [lo, hi] = k.interval.expect("determined");
//! assert!(lo < 110.7 && 110.7 < hi && result.dof == 2);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod fit;
pub mod measurements;
pub mod quantity;

pub use fit::{
    Combination, Fit, FitError, FittedParameter, FreeParameter, Model, Observed, PredictError,
    Residual, fit,
};
pub use measurements::{
    Condition, Measurement, MeasurementErrors, MeasurementProblem, Measurements,
};
pub use quantity::{Key, KeyUnit, Quantity, parse_key};

#[cfg(test)]
mod tests;
