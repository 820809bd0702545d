//! A relaxed state written as a run folder with the files of `run` (one output frame):
//! `scenario.toml`, `cylinders.csv`, `surface.csv`, `frames.xyz` when asked for, and
//! `summary.json`, which also records the FIRE report under `relax`. An interrupted
//! relaxation also leaves `checkpoint.bin` with its progress, and `continue_relax` goes on from it.

use super::run::FolderRun;
use crate::compute::{neighbour_gaps, surface_profile, Outcome};
use crate::dynamics::Dim2;
use crate::error::RunError;
use crate::io::atomic::remove_if_present;
use crate::io::checkpoint::{write_checkpoint, PrefixDigests};
use crate::io::read::{read_text, TOML_CAP};
use crate::io::{RunFolder, RunStatus, StopFlag, Summary, CHECKPOINT_FILE, SCENARIO_FILE};
use crate::pipeline::{Observation, RunReport, Simulation, StopReason};
use crate::relax::{relax_from, RelaxOptions, RelaxProgress, RelaxReport};
use crate::scenario::Scenario;

/// Relaxes `sim` (built from `scenario`) by FIRE and, with a `folder`, writes it as a one-frame
/// run folder: `cheerios relax` and Python's `Simulation.relax` both run this.
pub fn relax_into(
    scenario: &Scenario,
    sim: &mut Simulation,
    options: RelaxOptions,
    folder: Option<&RunFolder>,
) -> Result<RelaxReport, RunError> {
    relax_into_until(scenario, sim, options, folder, None)
}

/// `relax_into` stopped by `stop` (a signal): the folder then holds the state of the last
/// FIRE step, its files whole, and a summary with status `interrupted` (the report's
/// `interrupted_by` says which signal); `cheerios relax` exits 130 or 143 on it.
pub fn relax_into_until(
    scenario: &Scenario,
    sim: &mut Simulation,
    options: RelaxOptions,
    folder: Option<&RunFolder>,
    stop: Option<&StopFlag>,
) -> Result<RelaxReport, RunError> {
    relax_folder(scenario, sim, options, folder, stop, None)
}

/// Continues the interrupted relaxation of `folder` from `progress` (`cheerios resume`: the
/// simulation restored by `resume::prepare_resume`, which also gave `progress`): the same
/// steps, bit for bit, as if it had not stopped; the folder's files are written again from
/// the state it ends in.
pub fn continue_relax(
    scenario: &Scenario,
    sim: &mut Simulation,
    folder: &RunFolder,
    stop: Option<&StopFlag>,
    progress: RelaxProgress,
) -> Result<RelaxReport, RunError> {
    let options = RelaxOptions { force_tolerance: progress.force_tolerance, max_steps: progress.max_steps };
    for name in crate::io::writers::all_files().iter().filter(|&&n| n != CHECKPOINT_FILE) {
        remove_if_present(&folder.dir.join(name))?;
    }
    relax_folder(scenario, sim, options, Some(folder), stop, Some(progress))
}

/// The relaxation from `from` (or the start), then the folder; an interrupted one also writes
/// `checkpoint.bin` with its progress, after the folder's files.
fn relax_folder(
    scenario: &Scenario,
    sim: &mut Simulation,
    options: RelaxOptions,
    folder: Option<&RunFolder>,
    stop: Option<&StopFlag>,
    from: Option<RelaxProgress>,
) -> Result<RelaxReport, RunError> {
    let (report, progress) = relax_from(sim, options, &|| stop.and_then(StopFlag::requested), from)?;
    if let Some(folder) = folder {
        // A second Ctrl-C waits for the files to be whole (the signal handler's rule).
        let _writing = crate::io::atomic::Writing::start();
        write_relaxed(scenario, sim, folder, &report)?;
        if report.interrupted_by.is_some() {
            let scenario_path = folder.dir.join(SCENARIO_FILE);
            let scenario_toml = read_text(&scenario_path, TOML_CAP).map_err(|e| RunError::Write {
                file: scenario_path,
                message: format!("cannot read back: {e}"),
            })?;
            let mut digests = PrefixDigests::default();
            write_checkpoint(&folder.dir, sim.state(), &scenario_toml, &[], &mut digests, Some(&progress))?;
            crate::io::checkpoint::mark_stop_saved();
        }
    }
    Ok(report)
}

/// Writes the folder from the relaxed simulation of `scenario` (call right after `relax`).
pub fn write_relaxed(
    scenario: &Scenario,
    sim: &Simulation,
    folder: &RunFolder,
    relax: &RelaxReport,
) -> Result<(), RunError> {
    folder.write_scenario(&scenario.resolved().to_toml())?;
    let mut dumps = Dim2::dumps(folder, scenario, sim, false, None)?;
    let states = sim.cylinder_states();
    let clusters = sim.clusters();
    let pos: Vec<_> = states.iter().map(|s| s.pos).collect();
    let gaps = neighbour_gaps(&pos, &sim.radii(), sim.gel().period());
    let cluster_count = clusters.iter().max().map_or(0, |m| m + 1);
    // Friction is left out of the minimisation, so nothing is held: several clusters at a
    // force balance are not an arrest (docs/model.md, "Outcome").
    let outcome = if cluster_count <= 1 { Outcome::Complete } else { Outcome::Running };
    let obs = Observation {
        time: sim.time(),
        step: sim.step_count(),
        state: sim.state(),
        cylinders: sim.cylinders(),
        records: sim.records(),
        contact_radii: &sim.contact_radii(),
        surface: &surface_profile(sim.gel()),
        energies: sim.energies(),
        clusters: &clusters,
        cluster_count,
        gaps: &gaps,
        outcome,
        is_output: true,
        is_frame: true,
    };
    let report = RunReport {
        outcome,
        stopped_because: StopReason::Relaxed,
        outcome_time: Some(sim.time()),
        steps: relax.steps,
        simulated_time: sim.time(),
        wall_seconds: relax.wall_seconds,
        steps_per_second: relax.steps as f64 / relax.wall_seconds.max(1e-9),
        bead_steps_per_second: (relax.steps as f64 * sim.gel().len() as f64) / relax.wall_seconds.max(1e-9),
        clusters: clusters.clone(),
        cluster_count,
        final_gaps: gaps.clone(),
        final_x: pos.iter().map(|p| p.x).collect(),
        final_z: Vec::new(),
        static_friction_use: None,
        lone_law: None,
        predicted_contacts: Vec::new(),
    };
    for d in dumps.iter_mut() {
        d.observe(&obs)?;
        d.finish(&report)?;
    }
    close_relaxed(folder, &relaxed_summary(scenario, sim, report, relax))
}

/// The summary, then, for a relaxation that has ended (not an interrupted one), the removal
/// of a resumed one's checkpoint and the seal.
fn close_relaxed(folder: &RunFolder, summary: &Summary) -> Result<(), RunError> {
    folder.write_summary(summary)?;
    if summary.status != RunStatus::Interrupted {
        folder.remove_checkpoint()?;
        folder.seal()?;
    }
    Ok(())
}

/// The summary of a relaxed folder: the FIRE report under `relax`; an interrupted
/// minimisation has status `interrupted` and says so.
fn relaxed_summary(scenario: &Scenario, sim: &Simulation, report: RunReport, relax: &RelaxReport) -> Summary {
    let mut summary =
        Summary { relax: Some(relax.clone()), ..Summary::new(&scenario.name, sim, &Ok(report)) };
    if let Some(signal) = relax.interrupted_by {
        summary.status = RunStatus::Interrupted;
        summary.interrupted_at_step = Some(relax.steps);
        summary.error = Some(interrupted_message(signal, relax.steps));
    }
    summary
}

/// What an interrupted relaxation's summary and `cheerios relax` say.
pub fn interrupted_message(signal: i32, steps: u64) -> String {
    format!(
        "relaxation interrupted by {} after {steps} FIRE steps, not converged: the folder holds that \
         state and its checkpoint; `cheerios resume` on the folder continues the relaxation",
        crate::error::signal_name(signal)
    )
}
