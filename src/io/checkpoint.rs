//! Checkpoint files. `checkpoint.bin` in a run folder holds the engine's whole state
//! (`pipeline::State`), the run folder's `scenario.toml` and the length of every output
//! file, written between two steps (`writers::Checkpointer`: every `output.checkpoint_interval`
//! of simulated time, every `output.checkpoint_wall_seconds` of wall-clock time, and when a
//! signal stops the run). Resuming from one is an operation (`ops::resume`): it truncates each
//! output file to its recorded length, rebuilds the simulation from `scenario.toml`, restores
//! the state and runs on, so every output file then holds the bytes of the uninterrupted run.
//!
//! Encoding: postcard (compact, stable, documented wire format; serde). The file starts with
//! `format::CHECKPOINT_MAGIC` and is written atomically (`atomic`), so a crash while writing
//! leaves the previous checkpoint.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use super::atomic::write_atomically;
use super::format::{Checkpoint, FileLength, CHECKPOINT_MAGIC};
use crate::error::RunError;
use crate::pipeline::State;

/// The checkpoint's file name in a run folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.bin";

/// A request to stop a run between two steps, with a checkpoint: shared by whoever asks (the
/// CLI's signal handlers, the Python front) and the run's `writers::Checkpointer`, which looks at
/// it after every step. It holds the number of the signal that asked (0: nobody asked).
#[derive(Debug, Clone, Default)]
pub struct StopFlag(pub Arc<AtomicUsize>);

impl StopFlag {
    /// A flag nobody has raised.
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks the run to stop, for `signal` (2 SIGINT, 15 SIGTERM; it sets the exit status).
    pub fn request(&self, signal: i32) {
        self.0.store(signal.max(1) as usize, Ordering::SeqCst);
    }

    /// The signal that asked, if one did.
    pub fn requested(&self) -> Option<i32> {
        match self.0.load(Ordering::SeqCst) {
            0 => None,
            s => Some(s as i32),
        }
    }
}

/// Whether `dir` holds a checkpoint (a run that can be resumed).
pub fn has_checkpoint(dir: &Path) -> bool {
    dir.join(CHECKPOINT_FILE).is_file()
}

/// Writes `dir/checkpoint.bin` for `state` (between two steps), with the current length of
/// each of the run's output files `outputs` that exists (the writers flush whole rows at every
/// output time, so these are whole intervals).
pub fn write_checkpoint(
    dir: &Path,
    state: &State,
    scenario_toml: &str,
    outputs: &[&str],
) -> Result<(), RunError> {
    let mut files = Vec::new();
    for name in outputs.iter().filter(|&&n| n != CHECKPOINT_FILE) {
        match std::fs::metadata(dir.join(name)) {
            Ok(m) => files.push(FileLength { file: name.to_string(), bytes: m.len() }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(RunError::Write { file: dir.join(name), message: e.to_string() }),
        }
    }
    let checkpoint = CheckpointRef { cheerios_version: crate::VERSION, scenario_toml, files: &files, state };
    write_atomically(&dir.join(CHECKPOINT_FILE), |out| {
        out.write_all(CHECKPOINT_MAGIC)?;
        postcard::to_io(&checkpoint, &mut *out).map_err(|e| std::io::Error::other(e.to_string()))?;
        Ok(())
    })
}

/// `format::Checkpoint` by reference, field for field (the same bytes): writing a checkpoint
/// copies no state.
#[derive(serde::Serialize)]
struct CheckpointRef<'a> {
    cheerios_version: &'a str,
    scenario_toml: &'a str,
    files: &'a [FileLength],
    state: &'a State,
}

/// Reads `dir/checkpoint.bin`; every failure is a `RunError::Resume` naming the file.
pub fn read_checkpoint(dir: &Path) -> Result<Checkpoint, RunError> {
    let path = dir.join(CHECKPOINT_FILE);
    let bad = |message: String| RunError::Resume { path: path.clone(), message };
    let bytes = std::fs::read(&path).map_err(|e| {
        bad(if e.kind() == std::io::ErrorKind::NotFound {
            "no checkpoint: the run wrote none (it finished, or was killed before its first checkpoint; run \
             it again)"
                .into()
        } else {
            format!("cannot read: {e}")
        })
    })?;
    let body = bytes
        .strip_prefix(CHECKPOINT_MAGIC.as_slice())
        .ok_or_else(|| bad("not a cheerios checkpoint (or one of another format version)".into()))?;
    let checkpoint: Checkpoint =
        postcard::from_bytes(body).map_err(|e| bad(format!("damaged ({e}); run again")))?;
    if checkpoint.cheerios_version != crate::VERSION {
        return Err(bad(format!(
            "written by cheerios {}, this is {}: only the same program promises the same bits",
            checkpoint.cheerios_version,
            crate::VERSION
        )));
    }
    Ok(checkpoint)
}

/// The checkpoint of `dir` (for messages).
pub fn checkpoint_path(dir: &Path) -> PathBuf {
    dir.join(CHECKPOINT_FILE)
}
