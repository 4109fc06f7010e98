//! How a command fails: bad input (exit 2) or an internal failure (exit 1).

use std::fmt;
use std::process::ExitCode;

/// A failed command. The message goes to stderr; stdout stays empty.
#[derive(Debug)]
pub enum Failure {
    /// The user's input is wrong: a vehicle file, a flag value, a limit. Exit code 2.
    BadInput(anyhow::Error),
    /// The model could not produce an answer for valid input. Exit code 1.
    Internal(anyhow::Error),
    /// Output could not be written (a closed pipe is not a failure: `main` exits 0).
    Write(std::io::Error),
}

impl Failure {
    /// The process exit code for this failure.
    pub fn exit_code(&self) -> ExitCode {
        match self {
            Failure::BadInput(_) => ExitCode::from(2),
            Failure::Internal(_) => ExitCode::from(1),
            Failure::Write(error) if error.kind() == std::io::ErrorKind::BrokenPipe => {
                ExitCode::SUCCESS
            }
            Failure::Write(_) => ExitCode::from(1),
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::BadInput(error) | Failure::Internal(error) => write!(f, "error: {error:#}"),
            Failure::Write(error) => write!(f, "error: cannot write output: {error}"),
        }
    }
}

/// Marks an error as the user's: `result.bad_input()?`.
pub trait BadInput<T> {
    /// Turns the error into [`Failure::BadInput`].
    fn bad_input(self) -> Result<T, Failure>;
}

impl<T, E: Into<anyhow::Error>> BadInput<T> for Result<T, E> {
    fn bad_input(self) -> Result<T, Failure> {
        self.map_err(|error| Failure::BadInput(error.into()))
    }
}

/// Shorthand for a bad-input failure with a message.
pub fn bad_input(message: impl fmt::Display) -> Failure {
    Failure::BadInput(anyhow::anyhow!("{message}"))
}

/// Shorthand for an internal failure with a message.
pub fn internal(error: impl Into<anyhow::Error>) -> Failure {
    Failure::Internal(error.into())
}

/// Writes one line to stderr. A stderr that cannot be written (a full disk, a closed
/// pipe) loses the message but never panics, as `eprintln!` would; the exit code still
/// says what happened.
pub fn note(message: impl fmt::Display) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr().lock(), "{message}");
}
