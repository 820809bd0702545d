//! Running a scenario into a run folder: the resolved `scenario.toml`, the folder's writers
//! (and the caller's observers after them), the run, the lone-cylinder law of an undecided
//! many-cylinder run, then `summary.json`, written also when the run fails or a signal stops
//! it. `cheerios run`, sweep points, the report and Python's `run_folder` run through here.

use crate::analysis::lone;
use crate::analysis::reference::LONE_SETTLE_TIME;
use crate::compute::Outcome;
use crate::error::RunError;
use crate::io::{RunFolder, StopFlag, Summary, WriterContext};
use crate::pipeline::{Observer, RunReport, Simulation};
use crate::scenario::Scenario;

/// How a run is controlled from outside: the stop flag its checkpointer watches.
#[derive(Debug, Clone, Default)]
pub struct RunControl {
    /// Raised to stop the run with a checkpoint (none: only the scenario's intervals write one).
    pub stop: Option<StopFlag>,
    /// Threads of the gel kernel (None: `kernel::auto_threads`; results do not depend on it).
    pub threads: Option<usize>,
}

/// The writers `scenario` asks for, each on a new file in `folder` (or, `append`, on the
/// existing files of a resumed run), for `sim`; the checkpointer watches `stop`.
pub fn dumps(
    folder: &RunFolder,
    scenario: &Scenario,
    sim: &Simulation,
    append: bool,
    stop: Option<StopFlag>,
) -> Result<Vec<Box<dyn Observer>>, RunError> {
    let tallest = sim.cylinders().iter().map(|c| c.radius).fold(0.0, f64::max);
    let cell = [sim.gel().period().unwrap_or(scenario.gel.width), scenario.gel.depth + 4.0 * tallest];
    scenario.output.writers(&WriterContext { dir: &folder.dir, cell, append, stop, outputs: &[] })
}

/// Runs `sim`, built from `scenario`, into `folder` under `control` (its stop flag stops the
/// run between two steps with a checkpoint and an `interrupted` summary): the resolved
/// scenario, the writers and `extra` observers (called after them; they write nothing into
/// the folder), the run, and summary.json.
pub fn execute(
    folder: &RunFolder,
    scenario: &Scenario,
    sim: &mut Simulation,
    control: &RunControl,
    extra: &mut [&mut dyn Observer],
    progress: &mut dyn FnMut(&Simulation),
) -> Result<RunReport, RunError> {
    folder.write_scenario(&scenario.resolved().to_toml())?;
    run_observed(folder, scenario, sim, control, false, extra, progress)
}

/// Continues a run restored from `folder`'s checkpoint (`resume::prepare_resume`), writing on
/// at the end of its files, then summary.json.
pub fn continue_run(
    folder: &RunFolder,
    scenario: &Scenario,
    sim: &mut Simulation,
    control: &RunControl,
    extra: &mut [&mut dyn Observer],
    progress: &mut dyn FnMut(&Simulation),
) -> Result<RunReport, RunError> {
    run_observed(folder, scenario, sim, control, true, extra, progress)
}

/// The run itself, on new files or (`append`) on a resumed run's files, then summary.json.
fn run_observed(
    folder: &RunFolder,
    scenario: &Scenario,
    sim: &mut Simulation,
    control: &RunControl,
    append: bool,
    extra: &mut [&mut dyn Observer],
    progress: &mut dyn FnMut(&Simulation),
) -> Result<RunReport, RunError> {
    let mut dumps = dumps(folder, scenario, sim, append, control.stop.clone())?;
    let mut observers: Vec<&mut dyn Observer> =
        dumps.iter_mut().map(|d| d.as_mut() as &mut dyn Observer).collect();
    observers.extend(extra.iter_mut().map(|o| &mut **o as &mut dyn Observer));
    let mut result = sim.run(&scenario.run_plan(), &mut observers, progress);
    drop(observers);
    drop(dumps);
    if let Ok(report) = &mut result {
        predict_open_contacts(scenario, sim, report);
    }
    folder.write_summary(&Summary::new(&scenario.name, sim, &result))?;
    if let Ok(report) = &result {
        super::si::write_summary_si(folder, scenario, report)?;
    }
    if result.is_ok() {
        // Only now: a run killed between its last step and a whole summary.json is resumed
        // from its last checkpoint (and ends with the same bytes).
        folder.remove_checkpoint()?;
    }
    if !matches!(result, Err(RunError::Interrupted { .. })) {
        folder.seal()?;
    }
    result
}

/// A run that has not decided: when its open pairs would touch. The law takes a lone-cylinder
/// run of LONE_SETTLE_TIME on this gel; it is made only when this run has been at least as
/// long, so the prediction never costs more than the run (a few steps of a 1M-bead gel would
/// otherwise be followed by a 100 s settle).
fn predict_open_contacts(scenario: &Scenario, sim: &Simulation, report: &mut RunReport) {
    if report.outcome != Outcome::Running || sim.cylinder_count() <= 1 {
        return;
    }
    let lone_steps = (LONE_SETTLE_TIME / sim.dt()).round() as u64;
    let law = if sim.step_count() >= lone_steps {
        lone::law(scenario)
    } else {
        Err(format!(
            "it takes a {LONE_SETTLE_TIME}-time-unit run on this gel, longer than this run (`cheerios analyze` \
             measures it)"
        ))
    };
    report.predicted_contacts = sim.predict_contacts(law.as_ref().map_err(String::as_str));
    report.lone_law = law.ok();
}
