//! Files a command writes: whole or not at all.

use std::path::Path;

/// Writes `text` to `path` through a temporary created exclusively beside it and renamed
/// into place, so a reader never sees half a file, a failure leaves no temporary behind,
/// and several runs writing the same folder at once each replace whole files.
pub fn write_atomically(
    path: &Path,
    text: &str,
) -> Result<(), (std::path::PathBuf, std::io::Error)> {
    use std::io::Write as _;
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
        .and_then(|mut file| {
            file.write_all(text.as_bytes())?;
            file.sync_all()
        })
        .and_then(|()| std::fs::rename(&temporary, path));
    written.map_err(|error| {
        // Nothing partial stays behind: the temporary goes whatever failed.
        let _ = std::fs::remove_file(&temporary);
        (path.to_path_buf(), error)
    })
}
