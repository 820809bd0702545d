//! One study: a bundled scenario run in-process into a run folder of its own, analysed, and
//! its figures drawn; the scenarios `reproduce` runs.

use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::analysis::Analysis;
use crate::io::StopFlag;
use crate::ops::{run_or_continue, RunControl};
use crate::plot::figures::draw_for_run;
use crate::Scenario;

/// Fig. 2B (the sensitivity study varies it and `PAIR`).
pub const SINGLE: &str = "single.toml";
/// Figs. 2C-2D and Movie 4.
pub const PAIR: &str = "pair.toml";
/// Fig. 3.
pub const FIVE: &str = "five.toml";
/// Movie 6.
pub const COMPLETE: &str = "complete.toml";
/// Movie 5.
pub const ARRESTED: &str = "arrested.toml";
/// The bundled scenarios `reproduce` runs.
pub const SCENARIOS: [&str; 5] = [SINGLE, PAIR, FIVE, COMPLETE, ARRESTED];

/// Where and how `reproduce` runs.
pub struct ReproduceOptions {
    /// The report folder.
    pub out: PathBuf,
    /// Reduced version: sensitivity pairs at gap 4 instead of 10.
    pub quick: bool,
    /// The scenarios folder (it must hold `SCENARIOS`).
    pub scenarios: PathBuf,
    /// Raised by a signal: the running study stops with a checkpoint, the others do not start.
    pub stop: Option<StopFlag>,
    /// Continuing an interrupted reproduction: a study whose folder holds a finished run of
    /// the same resolved scenario is reused, one with a checkpoint of it is resumed.
    pub resume: bool,
}

/// One run and its analysis.
#[derive(Debug, Clone, Serialize)]
pub struct Study {
    /// The study's name (its folder under `runs/`).
    pub name: String,
    /// Its run folder.
    pub dir: PathBuf,
    /// The scenario as run (file plus overrides, every default filled in).
    pub scenario: Scenario,
    /// Lattice spacing of the gel as built (r0 by default, L when pre-stressed).
    pub spacing: f64,
    /// Steps of gel-only relaxation before loading (0 for a stress-free lattice).
    pub relaxation_steps: u64,
    /// Steps of the run itself.
    pub steps: u64,
    /// The run folder's analysis.
    pub analysis: Analysis,
    /// Wall time of the run loop (RunReport), in seconds.
    pub run_wall_seconds: f64,
    /// Wall time of the whole study (run, files, analysis, figures), in seconds.
    pub wall_seconds: f64,
    /// Figures copied into the report's figures/ folder (paths relative to the report).
    pub figures: Vec<String>,
}

/// Writes a run folder's `analysis.json`, as `cheerios analyze` does (atomically).
pub(super) fn write_analysis(dir: &Path, analysis: &impl Serialize) -> Result<(), String> {
    let json = serde_json::to_string_pretty(analysis).expect("an analysis serialises");
    let path = dir.join("analysis.json");
    crate::io::atomic::write_bytes_atomically(&path, (json + "\n").as_bytes())
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Copies the PNGs of `drawn` into the report's `figures/` as `NAME-FILE`; returns their paths
/// relative to the report.
pub(super) fn copy_figures(
    opts: &ReproduceOptions,
    name: &str,
    drawn: &[PathBuf],
) -> Result<Vec<String>, String> {
    let folder = opts.out.join("figures");
    std::fs::create_dir_all(&folder).map_err(|e| format!("{}: {e}", folder.display()))?;
    let mut copied = Vec::new();
    for f in drawn.iter().filter(|f| f.extension().is_some_and(|e| e == "png")) {
        let rel = format!("figures/{name}-{}", f.file_name().unwrap_or_default().to_string_lossy());
        std::fs::copy(f, opts.out.join(&rel)).map_err(|e| format!("{}: {e}", f.display()))?;
        copied.push(rel);
    }
    Ok(copied)
}

/// Loads `file` from the scenarios folder with `sets` applied, runs it in-process into
/// `runs/NAME/` (the run folder of `cheerios run`), analyses it (writing `analysis.json`
/// there as `cheerios analyze` does) and, with `figures`, draws and copies its figures.
pub fn run_study(
    opts: &ReproduceOptions,
    name: &str,
    file: &str,
    sets: &[String],
    figures: bool,
) -> Result<Study, String> {
    if let Some(signal) = opts.stop.as_ref().and_then(StopFlag::requested) {
        return Err(format!("interrupted by {} before {name}", crate::error::signal_name(signal)));
    }
    let path = opts.scenarios.join(file);
    let scenario = Scenario::load(&path, sets).map_err(|e| e.to_string())?;
    let mut sim = scenario.simulation().map_err(|e| e.to_string())?;
    let dir = opts.out.join("runs").join(name);
    let started = Instant::now();
    let control = RunControl { stop: opts.stop.clone(), threads: None };
    let (run, _) = run_or_continue(&dir, &scenario, &mut sim, &control, opts.resume).map_err(|e| {
        format!("{} ({name}) failed: {e} (output so far in {})", path.display(), dir.display())
    })?;
    let analysis = crate::analysis::lone::analyze_run(&dir, None).map_err(|e| e.to_string())?;
    write_analysis(&dir, &analysis)?;
    let copied =
        if figures { copy_figures(opts, name, &draw_for_run(&analysis, &dir)?)? } else { Vec::new() };
    let wall_seconds = started.elapsed().as_secs_f64();
    Ok(Study {
        name: name.into(),
        dir,
        scenario: scenario.resolved(),
        spacing: sim.gel().lattice().spacing,
        relaxation_steps: sim.relaxation().steps,
        steps: run.steps,
        analysis,
        run_wall_seconds: run.wall_seconds,
        wall_seconds,
        figures: copied,
    })
}
