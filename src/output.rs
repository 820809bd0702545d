//! The run folder: `scenario.toml` (resolved, so the folder alone reproduces the run), the
//! dumps, and `summary.json` (written at the end, also when the run fails).

use serde::Serialize;
use std::path::{Path, PathBuf};

use crate::compute::Outcome;
use crate::dump::{WriterContext, ALL_FILES};
use crate::error::RunError;
use crate::gel::LatticeInfo;
use crate::pipeline::{Observer, Relaxation, RunReport, Simulation};
use crate::scenario::Scenario;

/// A run folder being written.
pub struct RunFolder {
    /// Its path.
    pub dir: PathBuf,
}

impl RunFolder {
    /// Creates `dir`; an existing folder is refused unless `force` (then files are replaced).
    pub fn create(dir: &Path, force: bool) -> Result<RunFolder, String> {
        if dir.exists() {
            if !force {
                return Err(format!(
                    "output folder {} exists; choose another --out or pass --force to replace it",
                    dir.display()
                ));
            }
            for name in ["scenario.toml", "summary.json"].iter().chain(ALL_FILES) {
                let p = dir.join(name);
                if p.exists() {
                    std::fs::remove_file(&p).map_err(|e| format!("cannot replace {}: {e}", p.display()))?;
                }
            }
        }
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        Ok(RunFolder { dir: dir.to_path_buf() })
    }

    /// Writes `scenario.toml`: the resolved scenario, with a header naming the version.
    pub fn write_scenario(&self, scenario: &Scenario) -> std::io::Result<()> {
        let header = format!(
            "# Resolved scenario written by cheerios {}: every default filled in, cylinders listed\n\
             # one by one. `cheerios run` on this file reproduces the run. Units: the paper's\n\
             # dimensionless units (README, \"Units\").\n",
            crate::VERSION
        );
        std::fs::write(self.dir.join("scenario.toml"), header + &scenario.resolved().to_toml())
    }

    /// The writers a scenario asks for, each on a new file in this folder, for `sim`.
    pub fn dumps(&self, scenario: &Scenario, sim: &Simulation) -> Result<Vec<Box<dyn Observer>>, RunError> {
        let tallest = sim.cylinders().iter().map(|c| c.radius).fold(0.0, f64::max);
        let cell = [sim.gel().period().unwrap_or(scenario.gel.width), scenario.gel.depth + 4.0 * tallest];
        scenario.output.writers(&WriterContext { dir: &self.dir, cell })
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
        self.execute_with(scenario, sim, &mut [], progress)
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
        self.write_scenario(scenario)?;
        let mut dumps = self.dumps(scenario, sim)?;
        let mut observers: Vec<&mut dyn Observer> =
            dumps.iter_mut().map(|d| d.as_mut() as &mut dyn Observer).collect();
        observers.extend(extra.iter_mut().map(|o| &mut **o as &mut dyn Observer));
        let mut result = sim.run(&scenario.run_plan(), &mut observers, progress);
        if let Ok(report) = &mut result {
            if report.outcome == Outcome::Running && sim.cylinder_count() > 1 {
                // The run has not decided: say when its open pairs would touch.
                let law = crate::lone::law(scenario);
                report.predicted_contacts = sim.predict_contacts(law.as_ref().map_err(String::as_str));
                report.lone_law = law.ok();
            }
        }
        self.write_summary(&Summary::new(scenario, sim, &result))?;
        result
    }

    /// Writes `summary.json` (atomically: to a temporary file, then renamed).
    pub fn write_summary(&self, summary: &Summary) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(summary).expect("a summary serialises");
        // Write then rename, so a reader never sees half a file.
        let tmp = self.dir.join(".summary.json.tmp");
        std::fs::write(&tmp, text + "\n")?;
        std::fs::rename(tmp, self.dir.join("summary.json"))
    }
}

/// `summary.json`.
#[derive(Debug, Serialize)]
pub struct Summary {
    /// Version of the program that ran.
    pub cheerios_version: &'static str,
    /// Scenario name.
    pub scenario: String,
    /// `finished` or `failed`.
    pub status: &'static str,
    /// The error of a failed run.
    pub error: Option<String>,
    /// The run report of a finished run (its fields written at the top level).
    #[serde(flatten)]
    pub report: Option<RunReport>,
    /// The lattice as built.
    pub lattice: LatticeInfo,
    /// The gel-only relaxation before loading.
    pub gel_relaxation: Relaxation,
    /// The time step.
    pub dt: f64,
    /// The stability bound dt was checked against.
    pub dt_stability_bound: f64,
    /// Each cylinder's resolved properties.
    pub cylinders: Vec<CylinderSummary>,
}

/// One cylinder in `summary.json`.
#[derive(Debug, Serialize)]
pub struct CylinderSummary {
    /// Cylinder id (the `id` of cylinders.csv).
    pub id: usize,
    /// Radius R.
    pub radius: f64,
    /// Gel-cylinder length scale sigma.
    pub sigma: f64,
    /// Weight.
    pub weight: f64,
    /// Inertial mass.
    pub mass: f64,
}

impl Summary {
    /// The summary of `sim`, run from `scenario`, with the run's result.
    pub fn new(scenario: &Scenario, sim: &Simulation, result: &Result<RunReport, RunError>) -> Summary {
        Summary {
            cheerios_version: crate::VERSION,
            scenario: scenario.name.clone(),
            status: if result.is_ok() { "finished" } else { "failed" },
            error: result.as_ref().err().map(|e| e.to_string()),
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
        }
    }
}
