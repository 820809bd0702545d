//! Continuing an interrupted study (`cheerios reproduce` run again on its folder): a run
//! folder that holds a finished run of the same resolved scenario is reused, one with a
//! checkpoint of it is resumed (`resume`, which checks every file against the checkpoint),
//! anything else is run anew; in either dimension.

use std::path::Path;

use super::resume::resume_run_of;
use super::run::{execute, FolderRun, RunControl};
use crate::io::read::{read_text, TOML_CAP};
use crate::io::{has_checkpoint, RunFolder, RunStatus, SCENARIO_FILE};
use crate::pipeline::{RunReport, Simulation};
use crate::scenario::Scenario;

/// How `run_or_continue` came by its run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Continued {
    /// Run from the start into a new folder.
    New,
    /// The folder's finished run, not run again (its report read from summary.json).
    Reused,
    /// Resumed from the folder's checkpoint and run to its end.
    Resumed,
}

/// The run of `scenario` (built as `sim`) into `dir` under `control`: a new one, or, when
/// `resume` and `dir` holds this same resolved scenario, the finished run's report (reused)
/// or the run resumed from its checkpoint (every file checked against it first).
pub fn run_or_continue<D: FolderRun>(
    dir: &Path,
    scenario: &Scenario,
    sim: &mut Simulation<D>,
    control: &RunControl,
    resume: bool,
) -> Result<(RunReport, Continued), String> {
    // The folder's scenario.toml is a header (comments) and the resolved scenario.
    let same = read_text(&dir.join(SCENARIO_FILE), TOML_CAP)
        .is_ok_and(|t| t.ends_with(&scenario.resolved().to_toml()));
    if resume && same {
        if let Some(summary) = RunFolder::read_summary(dir)? {
            if let (RunStatus::Finished, Some(report)) = (summary.status, summary.report) {
                return Ok((report, Continued::Reused));
            }
        }
        if has_checkpoint(dir) {
            let report = resume_run_of::<D>(dir, control, &mut [], &mut |_| {}).map_err(|e| e.to_string())?;
            return Ok((report, Continued::Resumed));
        }
    }
    let folder = RunFolder::create(dir, true)?;
    let report = execute(&folder, scenario, sim, control, &mut [], &mut |_| {}).map_err(|e| e.to_string())?;
    Ok((report, Continued::New))
}
