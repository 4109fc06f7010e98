//! One module per `atv` subcommand: parse its flags, call the model, format the answer.

pub mod mechanism;
pub mod vehicle;
