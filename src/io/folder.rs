//! `RunFolder`: the folder itself: creating (or replacing) it under its lock (`lock`),
//! `scenario.toml` and `summary.json`, written whole and atomically.

use std::path::{Path, PathBuf};

use super::atomic::write_text_atomically;
use super::checkpoint::CHECKPOINT_FILE;
use super::format::{BodySummary, CylinderSummary, RunStatus, Summary};
use super::lock::FolderLock;
use crate::dynamics::{Dim3, Dimension, Shape};
use crate::error::RunError;
use crate::pipeline::{RunReport, Simulation};

/// The resolved scenario's file name in a run folder.
pub const SCENARIO_FILE: &str = "scenario.toml";

/// A run folder being written, locked against other processes while this value lives.
pub struct RunFolder {
    /// Its path.
    pub dir: PathBuf,
    _lock: FolderLock,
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
                return Err(exists(dir));
            }
            let entries = replaceable_entries(dir)?;
            // Locked before anything is removed: a folder another run writes is left alone.
            let lock = FolderLock::acquire(dir)?;
            for p in &entries {
                let removed = if p.is_dir() { std::fs::remove_dir_all(p) } else { std::fs::remove_file(p) };
                removed.map_err(|e| format!("cannot replace {}: {e}", p.display()))?;
            }
            return Ok(RunFolder { dir: dir.to_path_buf(), _lock: lock });
        }
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        let lock = FolderLock::acquire(dir)?;
        // Another process may have made and filled the folder since we looked.
        let others = std::fs::read_dir(dir)
            .map_err(|e| format!("cannot read {}: {e}", dir.display()))?
            .filter_map(|e| e.ok())
            .next()
            .is_some();
        if others && !force {
            return Err(exists(dir));
        }
        Ok(RunFolder { dir: dir.to_path_buf(), _lock: lock })
    }

    /// The existing run folder `dir`, locked (resuming it).
    pub fn open(dir: &Path) -> Result<RunFolder, String> {
        Ok(RunFolder { dir: dir.to_path_buf(), _lock: FolderLock::acquire(dir)? })
    }

    /// Writes `scenario.toml` (atomically): `resolved`, the resolved scenario's TOML, with a
    /// header naming the version.
    pub fn write_scenario(&self, resolved: &str) -> Result<(), RunError> {
        let header = format!(
            "# Resolved scenario written by cheerios {}: every default filled in, cylinders listed\n\
             # one by one. `cheerios run` on this file reproduces the run. Units: the paper's\n\
             # dimensionless units (README, \"Units\").\n",
            crate::VERSION
        );
        write_text_atomically(&self.dir.join(SCENARIO_FILE), &(header + resolved))
    }

    /// Removes `checkpoint.bin` (a finished run needs it no more); none is no error.
    pub fn remove_checkpoint(&self) -> Result<(), RunError> {
        super::atomic::remove_if_present(&self.dir.join(CHECKPOINT_FILE))
    }

    /// Writes `summary.json` (atomically: to a temporary file, fsync, rename).
    pub fn write_summary(&self, summary: &Summary) -> Result<(), RunError> {
        let text = serde_json::to_string_pretty(summary).expect("a summary serialises");
        write_text_atomically(&self.dir.join("summary.json"), &(text + "\n"))
    }

    /// Seals the folder (`seal`: every file's size and digest in `checksums.json`), last, once
    /// its run has ended (finished or failed; an interrupted run is resumed, not sealed).
    pub fn seal(&self) -> Result<(), RunError> {
        super::seal::write(&self.dir)
    }

    /// Reads this folder's `summary.json`, typed (None when there is none: a run killed
    /// before writing it); `Err` names the file and what is wrong with it.
    pub fn read_summary(dir: &Path) -> Result<Option<Summary>, String> {
        let path = dir.join("summary.json");
        match super::read::read_text(&path, super::read::JSON_CAP) {
            Ok(text) => serde_json::from_str(&text)
                .map(Some)
                .map_err(|e| format!("{}: not a cheerios summary: {e}", path.display())),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(format!("{}: cannot read: {e}", path.display())),
        }
    }
}

fn exists(dir: &Path) -> String {
    format!("output folder {} exists; choose another --out or pass --force to replace it", dir.display())
}

/// The entries of the existing folder `dir` that `--force` removes; `Err` when it is not a
/// folder or not a run folder. Only a folder that looks like a run folder (it holds
/// `scenario.toml` or `summary.json`, or only files a run writes) or an empty one is emptied:
/// `--force` never wipes another folder.
fn replaceable_entries(dir: &Path) -> Result<Vec<PathBuf>, String> {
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
        super::writers::all_files().contains(&name.as_str())
            || name == super::seal::SEAL_FILE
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
    Ok(entries)
}

impl Summary {
    /// The summary of `sim`, run from the scenario called `name`, with the run's result.
    pub fn new(name: &str, sim: &Simulation, result: &Result<RunReport, RunError>) -> Summary {
        let cylinders = sim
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
            .collect();
        Summary { cylinders, ..Self::of(name, sim, result) }
    }

    /// The summary of a 3D run (`new`, with its spheres and rods).
    pub fn new_3d(name: &str, sim: &Simulation<Dim3>, result: &Result<RunReport, RunError>) -> Summary {
        let bodies = sim
            .bodies()
            .iter()
            .enumerate()
            .map(|(id, b)| {
                let (shape, length) = match b.shape {
                    Shape::Sphere => ("sphere", 0.0),
                    Shape::Rod { length } => ("rod", length),
                };
                BodySummary {
                    id,
                    shape: shape.into(),
                    radius: b.radius,
                    length,
                    sigma: b.sigma,
                    weight: b.weight,
                    mass: b.mass,
                }
            })
            .collect();
        Summary { bodies, period_z: sim.gel().periods_3d()[1], ..Self::of(name, sim, result) }
    }

    /// What every summary holds, with no bodies listed.
    fn of<D: Dimension>(name: &str, sim: &Simulation<D>, result: &Result<RunReport, RunError>) -> Summary {
        Summary {
            cheerios_version: crate::VERSION.to_string(),
            scenario: name.to_string(),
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
            cylinders: Vec::new(),
            bodies: Vec::new(),
            period_z: None,
            relax: None,
        }
    }
}
