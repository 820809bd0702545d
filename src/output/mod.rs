//! The run folder: `scenario.toml` (resolved, so the folder alone reproduces the run), the
//! dumps, `checkpoint.bin` while a run is unfinished, and `summary.json` (written at the end,
//! also when the run fails or a signal stops it).
//!
//! - `format`: the serde types of every file of a run folder (writers and readers share them);
//! - `checkpoint`: checkpoints, the stop flag, and `resume_run` (bitwise resume);
//! - `atomic`: crash-safe whole-file writes (temporary file, fsync, rename).

pub mod atomic;
pub mod checkpoint;
pub mod format;

pub use checkpoint::{has_checkpoint, resume_run, RunControl, StopFlag};
pub use format::{CylinderSummary, RunStatus, Summary};

use std::path::{Path, PathBuf};

use crate::analysis::reference::LONE_SETTLE_TIME;
use crate::compute::Outcome;
use crate::dump::WriterContext;
use crate::error::RunError;
use crate::pipeline::{Observer, RunReport, Simulation};
use crate::scenario::Scenario;
use atomic::write_text_atomically;

/// A run folder being written.
pub struct RunFolder {
    /// Its path.
    pub dir: PathBuf,
}

impl RunFolder {
    /// Creates `dir`; an existing folder is refused unless `force`, and then emptied whole
    /// (the old run's analysis, figures and checkpoint go too: nothing of it may pass for
    /// the new run's). Only a folder that looks like a run folder (it holds `scenario.toml`
    /// or `summary.json`, or only files a run writes) or an empty one is emptied: `--force`
    /// never wipes another folder.
    pub fn create(dir: &Path, force: bool) -> Result<RunFolder, String> {
        if dir.exists() {
            if !force {
                return Err(format!(
                    "output folder {} exists; choose another --out or pass --force to replace it",
                    dir.display()
                ));
            }
            if !dir.is_dir() {
                return Err(format!("{} exists and is not a folder; choose another --out", dir.display()));
            }
            let entries: Vec<PathBuf> = std::fs::read_dir(dir)
                .map_err(|e| format!("cannot read {}: {e}", dir.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .collect();
            // A folder killed before its scenario.toml was renamed into place holds only
            // run-folder files (or their temporary copies): that is a run folder too.
            let own_file = |p: &PathBuf| {
                let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                crate::dump::ALL_FILES.contains(&name.as_str())
                    || (name.starts_with('.') && name.ends_with(".tmp"))
            };
            let run_folder = ["scenario.toml", "summary.json"].iter().any(|n| dir.join(n).is_file())
                || entries.iter().all(own_file);
            if !entries.is_empty() && !run_folder {
                return Err(format!(
                    "{} exists and is not a run folder (no scenario.toml or summary.json): --force replaces \
                     run folders only; choose another --out",
                    dir.display()
                ));
            }
            for p in entries {
                let removed = if p.is_dir() { std::fs::remove_dir_all(&p) } else { std::fs::remove_file(&p) };
                removed.map_err(|e| format!("cannot replace {}: {e}", p.display()))?;
            }
        }
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        Ok(RunFolder { dir: dir.to_path_buf() })
    }

    /// Writes `scenario.toml` (atomically): the resolved scenario, with a header naming the version.
    pub fn write_scenario(&self, scenario: &Scenario) -> Result<(), RunError> {
        let header = format!(
            "# Resolved scenario written by cheerios {}: every default filled in, cylinders listed\n\
             # one by one. `cheerios run` on this file reproduces the run. Units: the paper's\n\
             # dimensionless units (README, \"Units\").\n",
            crate::VERSION
        );
        write_text_atomically(&self.dir.join("scenario.toml"), &(header + &scenario.resolved().to_toml()))
    }

    /// The writers a scenario asks for, each on a new file in this folder (or, `append`, on
    /// the existing files of a resumed run), for `sim`; the checkpointer watches `stop`.
    pub fn dumps(
        &self,
        scenario: &Scenario,
        sim: &Simulation,
        append: bool,
        stop: Option<StopFlag>,
    ) -> Result<Vec<Box<dyn Observer>>, RunError> {
        let tallest = sim.cylinders().iter().map(|c| c.radius).fold(0.0, f64::max);
        let cell = [sim.gel().period().unwrap_or(scenario.gel.width), scenario.gel.depth + 4.0 * tallest];
        scenario.output.writers(&WriterContext { dir: &self.dir, cell, append, stop })
    }

    /// Runs `sim` into this folder: the resolved scenario, the dumps, the run, and
    /// summary.json (written also when the run fails). `cheerios run` and `cheerios sweep`
    /// both run through here.
    pub fn execute(
        &self,
        scenario: &Scenario,
        sim: &mut Simulation,
        progress: &mut dyn FnMut(&Simulation),
    ) -> Result<RunReport, RunError> {
        self.execute_controlled(scenario, sim, &RunControl::default(), &mut [], progress)
    }

    /// `execute` with more observers, called after the folder's own writers (they write
    /// nothing into the folder, so its files are those of `execute`: the Python front).
    pub fn execute_with(
        &self,
        scenario: &Scenario,
        sim: &mut Simulation,
        extra: &mut [&mut dyn Observer],
        progress: &mut dyn FnMut(&Simulation),
    ) -> Result<RunReport, RunError> {
        self.execute_controlled(scenario, sim, &RunControl::default(), extra, progress)
    }

    /// `execute_with` under `control`: its stop flag stops the run between two steps with a
    /// checkpoint and an `interrupted` summary (`RunError::Interrupted`).
    pub fn execute_controlled(
        &self,
        scenario: &Scenario,
        sim: &mut Simulation,
        control: &RunControl,
        extra: &mut [&mut dyn Observer],
        progress: &mut dyn FnMut(&Simulation),
    ) -> Result<RunReport, RunError> {
        self.write_scenario(scenario)?;
        self.run_observed(scenario, sim, control, false, extra, progress)
    }

    /// Continues a run restored from this folder's checkpoint (`checkpoint::prepare_resume`),
    /// writing on at the end of its files, then summary.json.
    pub fn continue_run(
        &self,
        scenario: &Scenario,
        sim: &mut Simulation,
        control: &RunControl,
        extra: &mut [&mut dyn Observer],
        progress: &mut dyn FnMut(&Simulation),
    ) -> Result<RunReport, RunError> {
        self.run_observed(scenario, sim, control, true, extra, progress)
    }

    /// The run itself, on new files or (`append`) on a resumed run's files, then summary.json.
    fn run_observed(
        &self,
        scenario: &Scenario,
        sim: &mut Simulation,
        control: &RunControl,
        append: bool,
        extra: &mut [&mut dyn Observer],
        progress: &mut dyn FnMut(&Simulation),
    ) -> Result<RunReport, RunError> {
        let mut dumps = self.dumps(scenario, sim, append, control.stop.clone())?;
        let mut observers: Vec<&mut dyn Observer> =
            dumps.iter_mut().map(|d| d.as_mut() as &mut dyn Observer).collect();
        observers.extend(extra.iter_mut().map(|o| &mut **o as &mut dyn Observer));
        let mut result = sim.run(&scenario.run_plan(), &mut observers, progress);
        drop(observers);
        drop(dumps);
        if let Ok(report) = &mut result {
            if report.outcome == Outcome::Running && sim.cylinder_count() > 1 {
                // The run has not decided: say when its open pairs would touch. The law takes a
                // lone-cylinder run of LONE_SETTLE_TIME on this gel; it is made only when this
                // run has been at least as long, so the prediction never costs more than the run
                // (a few steps of a 1M-bead gel would otherwise be followed by a 100 s settle).
                let lone_steps = (LONE_SETTLE_TIME / sim.dt()).round() as u64;
                let law = if sim.step_count() >= lone_steps {
                    crate::lone::law(scenario)
                } else {
                    Err(format!(
                        "it takes a {LONE_SETTLE_TIME}-time-unit run on this gel, longer than this run \
                         (`cheerios analyze` measures it)"
                    ))
                };
                report.predicted_contacts = sim.predict_contacts(law.as_ref().map_err(String::as_str));
                report.lone_law = law.ok();
            }
        }
        self.write_summary(&Summary::new(scenario, sim, &result))?;
        if result.is_ok() {
            // Only now: a run killed between its last step and a whole summary.json is
            // resumed from its last checkpoint (and ends with the same bytes).
            let path = self.dir.join(checkpoint::CHECKPOINT_FILE);
            match std::fs::remove_file(&path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(RunError::Write { file: path, message: format!("cannot remove: {e}") })
                }
                _ => {}
            }
        }
        result
    }

    /// Writes `summary.json` (atomically: to a temporary file, fsync, rename).
    pub fn write_summary(&self, summary: &Summary) -> Result<(), RunError> {
        let text = serde_json::to_string_pretty(summary).expect("a summary serialises");
        write_text_atomically(&self.dir.join("summary.json"), &(text + "\n"))
    }

    /// Reads this folder's `summary.json`, typed (None when there is none: a run killed
    /// before writing it); `Err` names the file and what is wrong with it.
    pub fn read_summary(dir: &Path) -> Result<Option<Summary>, String> {
        let path = dir.join("summary.json");
        match std::fs::read_to_string(&path) {
            Ok(text) => serde_json::from_str(&text)
                .map(Some)
                .map_err(|e| format!("{}: not a cheerios summary: {e}", path.display())),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(format!("{}: cannot read: {e}", path.display())),
        }
    }
}

impl Summary {
    /// The summary of `sim`, run from `scenario`, with the run's result.
    pub fn new(scenario: &Scenario, sim: &Simulation, result: &Result<RunReport, RunError>) -> Summary {
        Summary {
            cheerios_version: crate::VERSION.to_string(),
            scenario: scenario.name.clone(),
            status: match result {
                Ok(_) => RunStatus::Finished,
                Err(RunError::Interrupted { .. }) => RunStatus::Interrupted,
                Err(_) => RunStatus::Failed,
            },
            error: result.as_ref().err().map(|e| e.to_string()),
            interrupted_at_step: match result {
                Err(RunError::Interrupted { step, .. }) => Some(*step),
                _ => None,
            },
            report: result.as_ref().ok().cloned(),
            lattice: sim.gel().lattice().clone(),
            gel_relaxation: sim.relaxation(),
            dt: sim.dt(),
            dt_stability_bound: sim.dt_bound(),
            cylinders: sim
                .cylinders()
                .iter()
                .enumerate()
                .map(|(id, c)| CylinderSummary {
                    id,
                    radius: c.radius,
                    sigma: c.sigma,
                    weight: c.weight,
                    mass: c.mass,
                })
                .collect(),
            relax: None,
        }
    }
}
