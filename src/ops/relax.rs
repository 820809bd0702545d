//! A relaxed state written as a run folder with the files of `run` (one output frame):
//! `scenario.toml`, `cylinders.csv`, `surface.csv`, `frames.xyz` when asked for, and
//! `summary.json`, which also records the FIRE report under `relax`.

use super::run::dumps;
use crate::compute::{neighbour_gaps, surface_profile, Outcome};
use crate::error::RunError;
use crate::io::{RunFolder, RunStatus, StopFlag, Summary};
use crate::pipeline::{Observation, RunReport, Simulation, StopReason};
use crate::relax::{relax_until, RelaxOptions, RelaxReport};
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
    let report = relax_until(sim, options, &|| stop.and_then(StopFlag::requested))?;
    if let Some(folder) = folder {
        // A second Ctrl-C waits for the files to be whole (the signal handler's rule).
        let _writing = crate::io::checkpoint::Writing::start();
        write_relaxed(scenario, sim, folder, &report)?;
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
    let mut dumps = dumps(folder, scenario, sim, false, None)?;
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
        static_friction_use: None,
        lone_law: None,
        predicted_contacts: Vec::new(),
    };
    for d in dumps.iter_mut() {
        d.observe(&obs)?;
        d.finish(&report)?;
    }
    folder.write_summary(&relaxed_summary(scenario, sim, report, relax))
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
         state; run `cheerios relax` again (with --force) to relax from the start",
        crate::error::signal_name(signal)
    )
}
