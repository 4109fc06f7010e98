//! One module per `atv` subcommand: parse its flags, call the model, format the answer.

pub mod attitude;
pub mod capability;
pub mod mechanism;
pub mod sweep;
pub mod vehicle;
