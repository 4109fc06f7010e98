//! Output for people (aligned tables) and for scripts (JSON, CSV).
//!
//! Every command builds its whole output as a `String` before anything is printed, so a
//! failure half-way leaves stdout empty.

pub use atv_report::text::{Table, csv, fixed};
use clap::ValueEnum;
use serde::Serialize;

use crate::failure::{Failure, internal};

/// Output for commands that print a summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum SummaryFormat {
    /// Aligned text for people.
    #[default]
    Table,
    /// One JSON object; every key carries its unit.
    Json,
}

/// Output for commands that also print rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum RowsFormat {
    /// Aligned text for people.
    #[default]
    Table,
    /// One JSON object; every key carries its unit.
    Json,
    /// Comma-separated values with a header line; every column carries its unit.
    Csv,
}

/// Pretty JSON with a trailing newline (the records' [`atv_records::to_json`]).
pub fn json(value: &impl Serialize) -> Result<String, Failure> {
    atv_records::to_json(value).map_err(internal)
}
