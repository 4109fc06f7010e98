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

/// Asserts the bad-input contract: exit 2, nothing on stdout, a message on stderr that
/// names every one of `needles`, and no panic.
pub fn assert_bad_input(args: &[&str], needles: &[&str]) {
    let output = atv(args);
    let message = stderr(&output);
    assert_eq!(
        output.status.code(),
        Some(2),
        "args {args:?}, stderr: {message}"
    );
    assert!(
        output.stdout.is_empty(),
        "args {args:?}: stdout must stay empty, got: {}",
        stdout(&output)
    );
    assert!(!message.contains("panicked"), "args {args:?}: {message}");
    assert!(message.starts_with("error: "), "args {args:?}: {message}");
    for needle in needles {
        assert!(
            message.contains(needle),
            "args {args:?}: stderr should name `{needle}`: {message}"
        );
    }
}
