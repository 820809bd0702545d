//! Running a scenario into a run folder: the resolved `scenario.toml`, the folder's writers
//! (and the caller's observers after them), the run, the lone-cylinder law of an undecided
//! many-cylinder run, then `summary.json`, written also when the run fails or a signal stops
//! it. `cheerios run`, sweep points, the report and Python's `run_folder` run through here,
//! in either dimension (`FolderRun`: what differs, the writers and the summary).

use crate::analysis::lone;
use crate::analysis::reference::LONE_SETTLE_TIME;
use crate::compute::Outcome;
use crate::dynamics::{Dim2, Dim3};
use crate::error::RunError;
use crate::io::{RunFolder, StopFlag, Summary, WriterContext};
use crate::pipeline::{Observer, Relaxation, RunDimension, RunReport, Simulation};
use crate::scenario::Scenario;

/// How a run is controlled from outside: the stop flag its checkpointer watches.
#[derive(Debug, Clone, Default)]
pub struct RunControl {
    /// Raised to stop the run with a checkpoint (none: only the scenario's intervals write one).
    pub stop: Option<StopFlag>,
    /// Threads of the gel kernel (None: `kernel::auto_threads`; results do not depend on it).
    pub threads: Option<usize>,
}

/// What running into a folder needs of a dimension: its writers, what a finished report gains,
/// its summary.
pub trait FolderRun: RunDimension {
    /// The writers `scenario` asks for, each on a new file in `folder` (or, `append`, on the
    /// existing files of a resumed run), for `sim`; the checkpointer watches `stop`.
    fn dumps(
        folder: &RunFolder,
        scenario: &Scenario,
        sim: &Simulation<Self>,
        append: bool,
        stop: Option<StopFlag>,
    ) -> Result<Vec<Box<dyn Observer<Self>>>, RunError>;
    /// What a finished run's report gains after the run (2D: the predicted contacts).
    fn complete_report(_scenario: &Scenario, _sim: &Simulation<Self>, _report: &mut RunReport) {}
    /// `summary.json` of the run.
    fn summary(name: &str, sim: &Simulation<Self>, result: &Result<RunReport, RunError>) -> Summary;
    /// The simulation of `scenario` on `threads` kernel threads, to restore a checkpoint into
    /// (the gel's relaxation taken as `relaxed`, not run again); `Err` is the build's message.
    fn rebuild(
        scenario: &Scenario,
        relaxed: Relaxation,
        threads: Option<usize>,
    ) -> Result<Simulation<Self>, String>;
}

impl FolderRun for Dim2 {
    fn dumps(
        folder: &RunFolder,
        scenario: &Scenario,
        sim: &Simulation,
        append: bool,
        stop: Option<StopFlag>,
    ) -> Result<Vec<Box<dyn Observer>>, RunError> {
        let tallest = sim.cylinders().iter().map(|c| c.radius).fold(0.0, f64::max);
        let cell =
            [sim.gel().period().unwrap_or(scenario.gel.width), scenario.gel.depth + 4.0 * tallest, 0.0];
        scenario.output.writers(&WriterContext { dir: &folder.dir, cell, append, stop, outputs: &[] })
    }

    fn complete_report(scenario: &Scenario, sim: &Simulation, report: &mut RunReport) {
        predict_open_contacts(scenario, sim, report);
    }

    fn summary(name: &str, sim: &Simulation, result: &Result<RunReport, RunError>) -> Summary {
        Summary::new(name, sim, result)
    }

    fn rebuild(
        scenario: &Scenario,
        relaxed: Relaxation,
        threads: Option<usize>,
    ) -> Result<Simulation, String> {
        let mut builder = scenario.builder().map_err(|e| e.to_string())?.relaxed_before(relaxed);
        if let Some(t) = threads {
            builder = builder.threads(t);
        }
        builder.build().map_err(|e| scenario.build_error(e).to_string())
    }
}

impl FolderRun for Dim3 {
    fn dumps(
        folder: &RunFolder,
        scenario: &Scenario,
        sim: &Simulation<Dim3>,
        append: bool,
        stop: Option<StopFlag>,
    ) -> Result<Vec<Box<dyn Observer<Dim3>>>, RunError> {
        let tallest = sim.bodies().iter().map(|b| b.radius).fold(0.0, f64::max);
        let [(x0, x1), (z0, z1)] = sim.gel().spans();
        let [px, pz] = sim.gel().periods_3d();
        // The unloaded slab's top (a resumed run's surface is dented): the same box in every leg.
        let cell = [px.unwrap_or(x1 - x0), sim.gel().lattice().top_y + 4.0 * tallest, pz.unwrap_or(z1 - z0)];
        scenario.output.writers_3d(&WriterContext { dir: &folder.dir, cell, append, stop, outputs: &[] })
    }

    fn summary(name: &str, sim: &Simulation<Dim3>, result: &Result<RunReport, RunError>) -> Summary {
        Summary::new_3d(name, sim, result)
    }

    /// The stress-free slab takes no relaxation step (`pipeline::slab`): it is built whole, and
    /// the checkpoint's state, relaxation record included, replaces its state.
    fn rebuild(
        scenario: &Scenario,
        _relaxed: Relaxation,
        threads: Option<usize>,
    ) -> Result<Simulation<Dim3>, String> {
        let mut sim = scenario.slab_simulation().map_err(|e| e.to_string())?;
        if let Some(t) = threads {
            sim.set_threads(t);
        }
        Ok(sim)
    }
}

/// Runs `sim`, built from `scenario`, into `folder` under `control` (its stop flag stops the
/// run between two steps with a checkpoint and an `interrupted` summary): the resolved
/// scenario, the writers and `extra` observers (called after them; they write nothing into
/// the folder), the run, and summary.json.
pub fn execute<D: FolderRun>(
    folder: &RunFolder,
    scenario: &Scenario,
    sim: &mut Simulation<D>,
    control: &RunControl,
    extra: &mut [&mut dyn Observer<D>],
    progress: &mut dyn FnMut(&Simulation<D>),
) -> Result<RunReport, RunError> {
    folder.write_scenario(&scenario.resolved().to_toml())?;
    run_observed(folder, scenario, sim, control, false, extra, progress)
}

/// Continues a run restored from `folder`'s checkpoint (`resume::prepare_resume`), writing on
/// at the end of its files, then summary.json.
pub fn continue_run<D: FolderRun>(
    folder: &RunFolder,
    scenario: &Scenario,
    sim: &mut Simulation<D>,
    control: &RunControl,
    extra: &mut [&mut dyn Observer<D>],
    progress: &mut dyn FnMut(&Simulation<D>),
) -> Result<RunReport, RunError> {
    run_observed(folder, scenario, sim, control, true, extra, progress)
}

/// The run itself, on new files or (`append`) on a resumed run's files, then summary.json.
fn run_observed<D: FolderRun>(
    folder: &RunFolder,
    scenario: &Scenario,
    sim: &mut Simulation<D>,
    control: &RunControl,
    append: bool,
    extra: &mut [&mut dyn Observer<D>],
    progress: &mut dyn FnMut(&Simulation<D>),
) -> Result<RunReport, RunError> {
    let mut dumps = D::dumps(folder, scenario, sim, append, control.stop.clone())?;
    let mut observers: Vec<&mut dyn Observer<D>> =
        dumps.iter_mut().map(|d| d.as_mut() as &mut dyn Observer<D>).collect();
    observers.extend(extra.iter_mut().map(|o| &mut **o as &mut dyn Observer<D>));
    let mut result = sim.run(&scenario.run_plan(), &mut observers, progress);
    drop(observers);
    drop(dumps);
    if let Ok(report) = &mut result {
        D::complete_report(scenario, sim, report);
    }
    folder.write_summary(&D::summary(&scenario.name, sim, &result))?;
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
