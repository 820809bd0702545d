//! Resuming a run folder from its checkpoint (`cheerios resume`, a sweep point taken over):
//! the folder checked against the checkpoint, every output file truncated to its recorded
//! length, the simulation rebuilt from `scenario.toml` (the gel's relaxation skipped: the
//! checkpoint holds its result) and restored, then run on with the folder's writers.

use std::path::Path;

use super::run::{continue_run, RunControl};
use crate::error::RunError;
use crate::io::checkpoint::read_checkpoint;
use crate::io::{RunFolder, CHECKPOINT_FILE};
use crate::pipeline::{Observer, RunReport, Simulation};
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
    let (scenario, mut sim) = prepare_resume(dir, control)?;
    let folder = RunFolder { dir: dir.to_path_buf() };
    continue_run(&folder, &scenario, &mut sim, control, extra, progress)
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
        .relaxed_before(checkpoint.state.relaxation());
    if let Some(t) = control.threads {
        builder = builder.threads(t);
    }
    let mut sim =
        builder.build().map_err(|e| resume_error(&scenario_path, scenario.build_error(e).to_string()))?;
    sim.restore(checkpoint.state).map_err(|m| resume_error(&dir.join(CHECKPOINT_FILE), m))?;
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
