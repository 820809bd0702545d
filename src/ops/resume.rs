//! Resuming a run folder from its checkpoint (`cheerios resume`, a sweep point taken over):
//! the folder locked, checked against the checkpoint (its scenario, each file's checkpointed
//! part), every output file truncated to its recorded
//! length, the simulation rebuilt from `scenario.toml` (the gel's relaxation skipped: the
//! checkpoint holds its result) and restored, then run on with the folder's writers.

use std::path::Path;

use super::run::{continue_run, FolderRun, RunControl};
use crate::dynamics::Dim2;
use crate::error::RunError;
use crate::io::checkpoint::{prefix_digest, read_checkpoint, read_checkpoint_of, run_identity};
use crate::io::format::FileLength;
use crate::io::read::{read_text, TOML_CAP};
use crate::io::writers::refuse_link;
use crate::io::{RunFolder, CHECKPOINT_FILE, SCENARIO_FILE};
use crate::pipeline::{Observer, RunReport, Simulation};
use crate::relax::RelaxProgress;
use crate::scenario::Scenario;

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
    resume_run_of(dir, control, extra, progress)
}

/// `resume_run` of a run in dimension `D`.
pub fn resume_run_of<D: FolderRun>(
    dir: &Path,
    control: &RunControl,
    extra: &mut [&mut dyn Observer<D>],
    progress: &mut dyn FnMut(&Simulation<D>),
) -> Result<RunReport, RunError> {
    let Prepared { scenario, mut sim, folder, relax } = prepare_resume_of::<D>(dir, control)?;
    if relax.is_some() {
        return Err(resume_error(
            &dir.join(CHECKPOINT_FILE),
            "the checkpoint of an interrupted relaxation, not of a run: `cheerios resume` continues it"
                .into(),
        ));
    }
    continue_run(&folder, &scenario, &mut sim, control, extra, progress)
}

/// A run folder ready to go on from its checkpoint (`D` the dimension, 2D by default).
pub struct Prepared<D: FolderRun = Dim2> {
    /// The folder's scenario.
    pub scenario: Scenario,
    /// The simulation, restored to the checkpoint's state.
    pub sim: Simulation<D>,
    /// The folder, locked.
    pub folder: RunFolder,
    /// The minimisation's progress when the checkpoint is of an interrupted `relax`
    /// (`ops::continue_relax` goes on from it); `None` for a run.
    pub relax: Option<RelaxProgress>,
}

fn resume_error(path: &Path, message: String) -> RunError {
    RunError::Resume { path: path.to_path_buf(), message }
}

/// Everything of a resume up to the run: the scenario, the restored simulation and the
/// folder, locked (a second process is refused), with its files truncated to the checkpoint.
pub fn prepare_resume(dir: &Path, control: &RunControl) -> Result<Prepared, RunError> {
    prepare_resume_of(dir, control)
}

/// Whether the run folder `dir` holds a 3D run (its `scenario.toml` says `dimensions = 3`);
/// `Err` when the file cannot be read or parsed (the resume reports that in full).
pub fn folder_is_3d(dir: &Path) -> Result<bool, RunError> {
    let path = dir.join(SCENARIO_FILE);
    let text = read_text(&path, TOML_CAP).map_err(|e| resume_error(&path, format!("cannot read: {e}")))?;
    let value: toml::Table = text.parse().map_err(|e| resume_error(&path, format!("not TOML: {e}")))?;
    Ok(value.get("dimensions").and_then(toml::Value::as_integer) == Some(3))
}

/// `prepare_resume` of a run in dimension `D` (`folder_is_3d` tells which a folder holds).
pub fn prepare_resume_of<D: FolderRun>(dir: &Path, control: &RunControl) -> Result<Prepared<D>, RunError> {
    if !dir.join(CHECKPOINT_FILE).exists() {
        read_checkpoint(dir)?; // its error says there is none
    }
    let folder = RunFolder::open(dir).map_err(|m| resume_error(dir, m))?;
    let checkpoint = read_checkpoint_of::<D>(dir)?;
    let scenario_path = dir.join("scenario.toml");
    let text = read_text(&scenario_path, TOML_CAP)
        .map_err(|e| resume_error(&scenario_path, format!("cannot read: {e}")))?;
    if text != checkpoint.scenario_toml {
        return Err(resume_error(
            &scenario_path,
            format!(
                "changed since the checkpoint was written (its digest is {}, the checkpoint's run is {}): a \
                 resumed run must be the run that stopped (restore the file, or start a new run)",
                run_identity(&text),
                checkpoint.run
            ),
        ));
    }
    check_files(dir, &checkpoint.files)?;
    let scenario =
        Scenario::load(&scenario_path, &[]).map_err(|e| resume_error(&scenario_path, e.to_string()))?;
    let mut sim = D::rebuild(&scenario, checkpoint.state.relaxation(), control.threads)
        .map_err(|m| resume_error(&scenario_path, m))?;
    sim.restore(checkpoint.state).map_err(|m| resume_error(&dir.join(CHECKPOINT_FILE), m))?;
    truncate_files(dir, &checkpoint.files)?;
    Ok(Prepared { scenario, sim, folder, relax: checkpoint.relax })
}

/// Every output file the checkpoint records, checked before any is changed: a regular file
/// (no link), at least as long as recorded, and its recorded part unchanged.
fn check_files(dir: &Path, files: &[FileLength]) -> Result<(), RunError> {
    for f in files {
        let path = dir.join(&f.file);
        refuse_link(&path).map_err(|e| resume_error(&path, e.to_string()))?;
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
        let now =
            prefix_digest(&path, f.bytes).map_err(|e| resume_error(&path, format!("cannot read: {e}")))?;
        if now != f.fnv1a64 {
            return Err(resume_error(
                &path,
                format!(
                    "its first {} bytes are not the ones the checkpoint recorded (digest {now}, recorded {}): \
                     the file was edited, or belongs to another run; start a new run",
                    f.bytes, f.fnv1a64
                ),
            ));
        }
    }
    Ok(())
}

/// Cuts each output file back to its recorded length, and removes the temporary files a
/// killed writer left and the seal of a failed run (its files grow again).
fn truncate_files(dir: &Path, files: &[FileLength]) -> Result<(), RunError> {
    crate::io::seal::remove(dir)?;
    for f in files {
        let path = dir.join(&f.file);
        let file = std::fs::OpenOptions::new().write(true).open(&path);
        file.and_then(|file| file.set_len(f.bytes).and_then(|_| file.sync_all()))
            .map_err(|e| RunError::Write { file: path.clone(), message: format!("cannot truncate: {e}") })?;
    }
    // A file being written when the run was killed left its temporary file (named with the
    // dead process's id: `atomic::temporary_path`); a run folder has one writer (its lock's
    // holder, this process), so every temporary file in it is such a leftover.
    for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') && name.ends_with(".tmp") && entry.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
    Ok(())
}
