//! Files a command writes: whole or not at all.

use std::io::Write;
use std::path::{Path, PathBuf};

use atv_planning::Plan;
use atv_report::animation::{Animation, AnimationError, plan_animation, write_html};
use atv_vehicle::Vehicle;

use crate::failure::{Failure, bad_input, internal};

/// Writes `text` to `path` through a temporary created exclusively beside it and renamed
/// into place, so a reader never sees half a file, a failure leaves no temporary behind,
/// and several runs writing the same folder at once each replace whole files.
pub fn write_atomically(path: &Path, text: &str) -> Result<(), (PathBuf, std::io::Error)> {
    write_atomically_with(path, |out| out.write_all(text.as_bytes()))
}

/// [`write_atomically`] for output streamed by `write` (buffered), which may fail with
/// its own error: the file is replaced only when `write` succeeds and everything reached
/// the disk.
pub fn write_atomically_with<E: From<std::io::Error>>(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> Result<(), E>,
) -> Result<(), (PathBuf, E)> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temporary = path.with_file_name(format!(
        ".{name}.{}.{}.tmp",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let written = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&temporary)
        .map_err(E::from)
        .and_then(|file| {
            let mut out = std::io::BufWriter::new(file);
            write(&mut out)?;
            let file = out.into_inner().map_err(|e| E::from(e.into_error()))?;
            file.sync_all()?;
            Ok(())
        })
        .and_then(|()| Ok(std::fs::rename(&temporary, path)?));
    written.map_err(|error| {
        // Nothing partial stays behind: the temporary goes whatever failed.
        let _ = std::fs::remove_file(&temporary);
        (path.to_path_buf(), error)
    })
}

/// Writes a crossing animation of `vehicle` to `path`, one self-contained HTML page, whole
/// or not at all; `flag` names the path in messages. A path that cannot be written is bad
/// input (exit 2); an animation the library refuses is an internal failure (exit 1).
pub fn write_animation(
    path: &Path,
    flag: &str,
    vehicle: &Vehicle,
    animation: &Animation,
) -> Result<(), Failure> {
    write_atomically_with(path, |out| write_html(vehicle, animation, out)).map_err(|(at, error)| {
        match error {
            AnimationError::Write(error) => bad_input(format!(
                "{flag} {}: cannot write {}: {error}",
                path.display(),
                at.display()
            )),
            other => internal(other),
        }
    })
}

/// `--animate FILE` of `atv plan`: the plan animated at its samples over its wall.
pub fn write_plan_animation(path: &Path, vehicle: &Vehicle, plan: &Plan) -> Result<(), Failure> {
    let animation = plan_animation(vehicle, plan).map_err(internal)?;
    write_animation(path, "--animate", vehicle, &animation)
}
