//! Crash-safe whole-file writes: `summary.json`, `scenario.toml` and `checkpoint.bin` are
//! written to a temporary file in the same folder, flushed to disk (fsync), and renamed over
//! the target, so a reader (or a resume after a crash or a full disk) sees either the old file
//! or the new one, never half of one. The temporary file is removed when anything fails, and
//! the error names the file that could not be written.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::RunError;

/// The temporary name of `path` while it is written: `.NAME.tmp` beside it.
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp"))
}

/// Writes `path` whole through `fill`, atomically (see the module doc).
pub fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), RunError> {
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
    written.map_err(|e: std::io::Error| {
        let _ = std::fs::remove_file(&tmp);
        RunError::Write { file: path.to_path_buf(), message: e.to_string() }
    })
}

/// `write_atomically` for a whole text.
pub fn write_text_atomically(path: &Path, text: &str) -> Result<(), RunError> {
    write_atomically(path, |out| out.write_all(text.as_bytes()))
}
