//! A relaxed state written as a run folder with the files of `run` (one output frame):
//! `scenario.toml`, `cylinders.csv`, `surface.csv`, `frames.xyz` when asked for, and
//! `summary.json`, which also records the FIRE report under `relax`.

use super::RelaxReport;
use crate::compute::{neighbour_gaps, Outcome};
use crate::error::RunError;
use crate::output::{RunFolder, Summary};
use crate::pipeline::{Observation, RunReport, StopReason};
use crate::{Scenario, Simulation};

/// Writes the folder from the relaxed simulation of `scenario` (call right after `relax`).
pub fn write_relaxed(
    scenario: &Scenario,
    sim: &Simulation,
    folder: &RunFolder,
    relax: &RelaxReport,
) -> Result<(), RunError> {
    folder.write_scenario(scenario)?;
    let mut dumps = folder.dumps(scenario, sim, false, None)?;
    let states: Vec<_> = (0..sim.cylinder_count()).map(|i| sim.cylinder_state(i)).collect();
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
        states: &states,
        gel_force: sim.gel_forces_on_cylinders(),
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
        d.observe(sim, &obs)?;
        d.finish(sim, &report)?;
    }
    let summary = Summary { relax: Some(relax.clone()), ..Summary::new(scenario, sim, &Ok(report)) };
    folder.write_summary(&summary)
}
