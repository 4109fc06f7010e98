//! One module per `atv` subcommand: parse its flags, call the model, format the answer.

pub mod attitude;
pub mod capability;
pub mod cross;
pub mod draw;
pub mod drive;
pub mod fit;
pub mod mechanism;
pub mod plan;
pub mod pressure;
pub mod report;
pub mod sweep;
pub mod terrain;
pub mod vehicle;
