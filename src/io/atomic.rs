//! Crash-safe whole-file writes: `summary.json`, `scenario.toml` and `checkpoint.bin` are
//! written to a temporary file in the same folder, flushed to disk (fsync), and renamed over
//! the target, so a reader (or a resume after a crash or a full disk) sees either the old file
//! or the new one, never half of one. The temporary file is removed when anything fails, and
//! the error names the file that could not be written.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::error::RunError;

/// How many whole-file writes (or groups of them: a checkpoint, a relaxed folder) this
/// process has under way: the CLI's second-signal exit waits while any is (an exit between
/// a temporary file and its rename leaves the temporary file, and no checkpoint of the stop).
static WRITING: AtomicUsize = AtomicUsize::new(0);

/// Whether a whole-file write is under way (read by signal handlers: an atomic load only).
pub fn writing() -> bool {
    WRITING.load(Ordering::SeqCst) > 0
}

/// Marks a write that a second signal must not cut for as long as it lives, however it ends.
pub struct Writing(());

impl Writing {
    /// Marks a write under way (guards nest).
    pub fn start() -> Writing {
        WRITING.fetch_add(1, Ordering::SeqCst);
        Writing(())
    }
}

impl Drop for Writing {
    fn drop(&mut self) {
        WRITING.fetch_sub(1, Ordering::SeqCst);
    }
}

/// The temporary name of `path` while this process writes it: `.NAME.PID.tmp` beside it (the
/// process id keeps two writers of one file, as two sweep processes placing one point, from
/// sharing a temporary file).
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Writes `path` whole through `fill`, atomically (see the module doc); the error names the file.
pub fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), RunError> {
    write_atomically_io(path, fill)
        .map_err(|e| RunError::Write { file: path.to_path_buf(), message: e.to_string() })
}

/// `write_atomically` with the plain I/O error (for callers with their own error types).
pub fn write_atomically_io(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let _writing = Writing::start();
    let tmp = temporary_path(path);
    let written = (|| {
        let mut out = BufWriter::with_capacity(1 << 20, File::create(&tmp)?);
        fill(&mut out)?;
        let file = out.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&tmp, path)?;
        // The rename itself reaches the disk with the folder's own fsync.
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            File::open(dir)?.sync_all()?;
        }
        Ok(())
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// Writes `bytes` to `path` atomically, with the plain I/O error (sweep plans and records).
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomically_io(path, |out| out.write_all(bytes))
}

/// Removes the file at `path` if there is one (a missing file is no error); the error names it.
pub fn remove_if_present(path: &Path) -> Result<(), RunError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(RunError::Write { file: path.to_path_buf(), message: format!("cannot remove: {e}") })
        }
        _ => Ok(()),
    }
}

/// `write_atomically` for a whole text.
pub fn write_text_atomically(path: &Path, text: &str) -> Result<(), RunError> {
    write_atomically(path, |out| out.write_all(text.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A write that fails half way (as on a full disk) leaves the old file whole, no temporary
    /// file, and an error naming the file; a write that succeeds replaces the file.
    #[test]
    fn a_failed_write_keeps_the_old_file_and_names_the_new_one() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.json");
        write_text_atomically(&path, "old\n").unwrap();
        let err = write_atomically(&path, |out| {
            out.write_all(b"half a new fi")?;
            Err(std::io::Error::new(std::io::ErrorKind::StorageFull, "No space left on device"))
        })
        .unwrap_err();
        let text = err.to_string();
        assert!(text.contains("summary.json") && text.contains("No space left"), "{text}");
        assert!(matches!(err, RunError::Write { ref file, .. } if file == &path));
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old\n");
        assert!(!temporary_path(&path).exists(), "the temporary file is removed");
        write_text_atomically(&path, "new\n").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new\n");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, ["summary.json"]);
    }
}
