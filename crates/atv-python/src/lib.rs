//! Python bindings of the `atv` library: the extension module `atv._atv`, which the
//! Python package in `python/` (`import atv`) re-exports.
//!
//! It wraps the library (the `atv` facade crate), not the command line: every quantity
//! crossing into Python carries its unit in its name (`stroke_change_mm`, `eta1_deg`), as
//! on the command line, and is converted once, here; inside, everything is SI. Results'
//! `to_dict()` keys come from the library's `Serialize` types, the same the command line's
//! JSON is made from. Library errors become `atv.VehicleError`, `atv.SolveError`, … (never
//! a crash of the interpreter); long solves release the GIL.
//!
//! This crate does file I/O (`Vehicle.from_file`) like the command line: it is a boundary.

mod convert;
mod errors;
mod records;
mod strokes;
mod sweep;
mod vehicle;

use pyo3::prelude::*;

/// Millimetres per metre: the one conversion of lengths at the boundary.
pub(crate) const MM_PER_M: f64 = 1e3;

/// A grid value rounded to 1e-9 of its unit, as the command line's grids are, so that a
/// stroke of -49.7 mm is solved (and shown) as -49.7, not -49.699999999999996.
pub(crate) fn round_grid(value: f64) -> f64 {
    (value * 1e9).round() / 1e9
}

/// The extension module `atv._atv`.
#[pymodule]
fn _atv(module: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = module.py();
    module.add_class::<vehicle::Vehicle>()?;
    module.add_class::<sweep::Sweep>()?;
    module.add("AtvError", py.get_type::<errors::AtvError>())?;
    module.add("VehicleError", py.get_type::<errors::VehicleError>())?;
    module.add("SolveError", py.get_type::<errors::SolveError>())?;
    module.add("DriveError", py.get_type::<errors::DriveError>())?;
    module.add("CapabilityError", py.get_type::<errors::CapabilityError>())?;
    module.add("PlanError", py.get_type::<errors::PlanError>())?;
    records::add_classes(module)?;
    Ok(())
}
