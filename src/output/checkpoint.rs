//! Checkpoints and bitwise resume. `checkpoint.bin` in a run folder holds the engine's whole
//! state (`pipeline::EngineState`), the run folder's `scenario.toml` and the length of every
//! output file, written between two steps (`dump::Checkpointer`: every
//! `output.checkpoint_interval` of simulated time, every `output.checkpoint_wall_seconds` of
//! wall-clock time, and when a signal stops the run). `resume_run` truncates each output file
//! to its recorded length, rebuilds the simulation from `scenario.toml` (skipping the gel's
//! relaxation, whose result the checkpoint holds), restores the state and runs on: every
//! output file then holds the bytes of the uninterrupted run.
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
use super::RunFolder;
use crate::dump::ALL_FILES;
use crate::error::RunError;
use crate::pipeline::{Observer, RunReport, Simulation};
use crate::scenario::Scenario;

/// The checkpoint's file name in a run folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.bin";

/// A request to stop a run between two steps, with a checkpoint: shared by whoever asks (the
/// CLI's signal handlers, the Python front) and the run's `dump::Checkpointer`, which looks at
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

/// How a run is controlled from outside: the stop flag its checkpointer watches.
#[derive(Debug, Clone, Default)]
pub struct RunControl {
    /// Raised to stop the run with a checkpoint (none: only the scenario's intervals write one).
    pub stop: Option<StopFlag>,
    /// Threads of the gel kernel (None: every core; results do not depend on it).
    pub threads: Option<usize>,
}

/// Whether `dir` holds a checkpoint (a run that can be resumed).
pub fn has_checkpoint(dir: &Path) -> bool {
    dir.join(CHECKPOINT_FILE).is_file()
}

/// Writes `dir/checkpoint.bin` for `sim` now (between two steps), with the current length of
/// each output file (the writers flush whole rows at every output time, so these are whole
/// intervals).
pub fn write_checkpoint(dir: &Path, sim: &Simulation, scenario_toml: &str) -> Result<(), RunError> {
    let mut files = Vec::new();
    for name in ALL_FILES.iter().filter(|&&n| n != CHECKPOINT_FILE) {
        match std::fs::metadata(dir.join(name)) {
            Ok(m) => files.push(FileLength { file: name.to_string(), bytes: m.len() }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(RunError::Write { file: dir.join(name), message: e.to_string() }),
        }
    }
    let checkpoint = Checkpoint {
        cheerios_version: crate::VERSION.to_string(),
        scenario_toml: scenario_toml.to_string(),
        files,
        engine: sim.snapshot(),
    };
    write_atomically(&dir.join(CHECKPOINT_FILE), |out| {
        out.write_all(CHECKPOINT_MAGIC)?;
        postcard::to_io(&checkpoint, &mut *out).map_err(|e| std::io::Error::other(e.to_string()))?;
        Ok(())
    })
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

/// Continues the run in `dir` from its checkpoint: checks the folder against it, truncates
/// each output file to its recorded length, rebuilds the simulation from the folder's
/// `scenario.toml`, restores the state, and runs to the end with the folder's writers (and
/// `extra` observers, called after them), writing summary.json as `cheerios run` does.
/// `cheerios resume` and the sweep's resume of an unfinished point run through here.
pub fn resume_run(
    dir: &Path,
    control: &RunControl,
    extra: &mut [&mut dyn Observer],
    progress: &mut dyn FnMut(&Simulation),
) -> Result<RunReport, RunError> {
    let (scenario, mut sim) = prepare_resume(dir, control)?;
    let folder = RunFolder { dir: dir.to_path_buf() };
    folder.continue_run(&scenario, &mut sim, control, extra, progress)
}

/// Everything of a resume up to the run: the scenario and the restored simulation, with the
/// folder's files truncated to the checkpoint.
pub fn prepare_resume(dir: &Path, control: &RunControl) -> Result<(Scenario, Simulation), RunError> {
    let checkpoint = read_checkpoint(dir)?;
    let scenario_path = dir.join("scenario.toml");
    let resume_error = |path: &Path, message: String| RunError::Resume { path: path.to_path_buf(), message };
    let text = std::fs::read_to_string(&scenario_path)
        .map_err(|e| resume_error(&scenario_path, format!("cannot read: {e}")))?;
    if text != checkpoint.scenario_toml {
        return Err(resume_error(
            &scenario_path,
            "changed since the checkpoint was written: a resumed run must be the run that stopped (restore \
             the file, or start a new run)"
                .into(),
        ));
    }
    // Check every file before changing any.
    for f in &checkpoint.files {
        let path = dir.join(&f.file);
        let len = std::fs::metadata(&path)
            .map_err(|e| {
                resume_error(&path, format!("missing ({e}); the checkpoint records {} bytes", f.bytes))
            })?
            .len();
        if len < f.bytes {
            return Err(resume_error(
                &path,
                format!(
                    "holds {len} bytes, fewer than the {} the checkpoint records: it was damaged",
                    f.bytes
                ),
            ));
        }
    }
    let scenario =
        Scenario::load(&scenario_path, &[]).map_err(|e| resume_error(&scenario_path, e.to_string()))?;
    let mut builder = scenario
        .builder()
        .map_err(|e| resume_error(&scenario_path, e.to_string()))?
        .relaxed_before(checkpoint.engine.relaxation());
    if let Some(t) = control.threads {
        builder = builder.threads(t);
    }
    let mut sim =
        builder.build().map_err(|e| resume_error(&scenario_path, scenario.build_error(e).to_string()))?;
    sim.restore(checkpoint.engine).map_err(|m| resume_error(&dir.join(CHECKPOINT_FILE), m))?;
    for f in &checkpoint.files {
        let path = dir.join(&f.file);
        let file = std::fs::OpenOptions::new().write(true).open(&path);
        file.and_then(|file| file.set_len(f.bytes).and_then(|_| file.sync_all()))
            .map_err(|e| RunError::Write { file: path.clone(), message: format!("cannot truncate: {e}") })?;
    }
    // A file being written when the run was killed left its temporary file (named with the
    // dead process's id: `atomic::temporary_path`); a run folder has one writer, so every
    // temporary file in it is such a leftover.
    for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') && name.ends_with(".tmp") && entry.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
    Ok((scenario, sim))
}

/// The checkpoint of `dir` (for messages).
pub fn checkpoint_path(dir: &Path) -> PathBuf {
    dir.join(CHECKPOINT_FILE)
}
