//! The paper, regenerated: which of its numbers this model reproduces, and the figures.
//!
//! - [`facts`]: the paper's printed numbers and claims, from `fixtures/paper/*.json`;
//! - [`model`]: the model's value for each, computed from the vehicle;
//! - [`rows`]: paper against model with a deviation, a [`rows::Verdict`] and a reason;
//! - [`markdown`] / [`csv`]: the comparison as text, at fixed precision (stable across
//!   platforms, so it can be committed and snapshot-tested);
//! - [`calibration`]: the paper's suspension-dependent numbers as measurements, the
//!   vehicle fitted to them, and every fact against each calibrated vehicle;
//! - [`figures`]: the paper's curves as SVG documents (plotters, SVG backend only);
//! - [`drawing`]: the vehicle itself in a solved pose, an SVG side view;
//! - [`animation`]: a crossing animated, a self-contained HTML page (SVG frames, a time
//!   slider, histories).
//!
//! A layer above `atv-planning`, used by the `atv report` command and by `cargo xtask`.
//! It returns strings, or writes to a `std::io::Write` it is given (the animation,
//! streamed); opening files is the caller's job.
//!
//! ```no_run
//! use atv_vehicle::Vehicle;
//!
//! let rows = atv_report::paper_comparison(&Vehicle::paper())?;
//! let (reproduced, close, off) = atv_report::rows::tally(&rows);
//! assert_eq!(reproduced + close + off, rows.len());
//! # Ok::<(), atv_report::ReportError>(())
//! ```

pub mod animation;
pub mod calibration;
pub mod drawing;
pub mod facts;
pub mod figures;
pub mod model;
pub mod rows;
pub mod summary;
pub mod text;

use std::fmt::Write as _;

use thiserror::Error;

use crate::rows::{Row, VERDICT_RULE, tally};

/// Evenly spaced values from `from` to `to` by `step` (fixed figure and table grids,
/// known to be small).
pub(crate) fn grid_by_step(from: f64, to: f64, step: f64) -> impl Iterator<Item = f64> {
    atv_numeric::by_step(from, to, step, 100_000)
        .into_iter()
        .flatten()
}

/// Why a report could not be made.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ReportError {
    /// A paper fixture does not parse.
    #[error("fixtures/paper/{file}: {message}")]
    Fixture {
        /// File name.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// A vehicle could not be built (e.g. a stiffness variant).
    #[error(transparent)]
    Vehicle(#[from] atv_vehicle::VehicleError),
    /// A static attitude failed.
    #[error(transparent)]
    Solve(#[from] atv_dynamics::SolveError),
    /// A driving state failed.
    #[error(transparent)]
    Drive(#[from] atv_dynamics::DriveError),
    /// The capability search failed.
    #[error(transparent)]
    Capability(#[from] atv_planning::capability::CapabilityError),
    /// The wall-crossing plan failed.
    #[error(transparent)]
    Plan(#[from] atv_planning::plan::PlanError),
    /// Anything else the comparison needs.
    #[error("{0}")]
    Model(String),
}

/// Every paper number and claim against the model, for `vehicle` (the paper's).
pub fn paper_comparison(vehicle: &atv_vehicle::Vehicle) -> Result<Vec<Row>, ReportError> {
    let facts = facts::paper_facts()?;
    let values = model::model_values(vehicle)?;
    Ok(rows::compare(&facts, &values))
}

/// Decimals to print a model value with: one more than the paper printed, at least two.
fn model_decimals(row: &Row) -> usize {
    if row.fact.unit.is_empty() {
        0
    } else {
        (row.fact.printed_decimals() + 1).max(2)
    }
}

/// `value` at `decimals`, with anything that rounds to zero printed as zero (so round-off
/// of either sign renders the same on every platform).
pub(crate) fn rounded(value: f64, decimals: usize, signed: bool) -> String {
    let value = if value.abs() < 0.5 * 10f64.powi(-(decimals as i32)) {
        0.0
    } else {
        value
    };
    if signed {
        format!("{value:+.decimals$}")
    } else {
        format!("{value:.decimals$}")
    }
}

/// The rows of one section as a Markdown table.
pub fn markdown_table(rows: &[&Row]) -> String {
    let mut out = String::from(
        "| quantity | unit | paper | model | deviation | verdict | reason |\n|---|---|---|---|---|---|---|\n",
    );
    for row in rows {
        let decimals = model_decimals(row);
        let (model, deviation) = match (row.model, row.deviation, &row.detail) {
            (Some(model), Some(deviation), _) => (
                rounded(model, decimals, false),
                rounded(deviation, decimals, true),
            ),
            (_, _, Some(detail)) => (detail.clone(), "—".to_string()),
            _ => ("—".to_string(), "—".to_string()),
        };
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} |",
            row.fact.quantity,
            row.fact.unit,
            row.fact.paper,
            model,
            deviation,
            row.verdict.label(),
            row.reason
        );
    }
    out
}

/// Rows grouped by section, in paper order.
pub fn sections(rows: &[Row]) -> Vec<(String, Vec<&Row>)> {
    let mut groups: Vec<(String, Vec<&Row>)> = Vec::new();
    for row in rows {
        match groups
            .iter_mut()
            .find(|(section, _)| *section == row.fact.section)
        {
            Some((_, group)) => group.push(row),
            None => groups.push((row.fact.section.clone(), vec![row])),
        }
    }
    groups
}

/// The whole comparison as a Markdown document (what `docs/reproduction.md` holds).
pub fn markdown(rows: &[Row]) -> String {
    let (reproduced, close, off) = tally(rows);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Reproduction of Li et al., *Biomimetics* 2026, 11, 121\n"
    );
    let _ = writeln!(
        out,
        "Generated by `cargo xtask tables` from `fixtures/paper/*.json` (the paper's printed numbers) and the model \
         (`atv-report`). Do not edit by hand: a test regenerates it and fails when it is stale.\n"
    );
    let _ = writeln!(out, "Verdicts — {VERDICT_RULE}.\n");
    let _ = writeln!(
        out,
        "**Summary: {} numbers and claims — {reproduced} reproduced, {close} close, {off} not reproduced.**\n",
        rows.len()
    );
    for (section, group) in sections(rows) {
        let (r, c, n) = tally(&group.iter().map(|row| (*row).clone()).collect::<Vec<_>>());
        let _ = writeln!(
            out,
            "## Section {section}\n\n{r} reproduced, {c} close, {n} not reproduced.\n"
        );
        out.push_str(&markdown_table(&group));
        out.push('\n');
    }
    out
}

/// The whole comparison followed by the calibrated section (what `docs/reproduction.md`
/// holds): [`markdown`] and [`calibration::markdown`].
pub fn markdown_calibrated(rows: &[Row], calibrations: &[calibration::Calibrated]) -> String {
    let mut out = markdown(rows);
    out.push_str(&calibration::markdown(rows, calibrations));
    out
}

/// The comparison as CSV.
pub fn csv(rows: &[Row]) -> String {
    let quote = |text: &str| format!("\"{}\"", text.replace('"', "\"\""));
    let mut out = String::from("id,section,quantity,unit,paper,model,deviation,verdict,reason\n");
    for row in rows {
        let decimals = model_decimals(row) + 2;
        let model = row.model.map_or_else(
            || row.detail.clone().unwrap_or_default(),
            |m| format!("{m:.decimals$}"),
        );
        let deviation = row
            .deviation
            .map_or_else(String::new, |d| format!("{d:.decimals$}"));
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{}",
            row.fact.id,
            quote(&row.fact.section),
            quote(&row.fact.quantity),
            quote(&row.fact.unit),
            row.fact.paper,
            quote(&model),
            deviation,
            row.verdict.label(),
            quote(&row.reason)
        );
    }
    out
}
