//! Running the `atv` binary from integration tests.

use std::process::{Command, Output};

/// Runs `atv` with `args` and returns what it did.
pub fn atv(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_atv"))
        .args(args)
        .output()
        .expect("the atv binary runs")
}

/// Its stdout as text.
pub fn stdout(output: &Output) -> String {
    String::from_utf8(output.stdout.clone()).expect("utf-8 stdout")
}

/// Its stderr as text.
pub fn stderr(output: &Output) -> String {
    String::from_utf8(output.stderr.clone()).expect("utf-8 stderr")
}
