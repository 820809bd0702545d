//! `cheerios reproduce`: every simulated result of the paper regenerated from scratch into
//! one folder: the runs (each a run folder, made by this same program's `run`), their
//! analyses and figures, the movies, the FIRE-against-dynamics check, the sensitivity study,
//! and `REPORT.md` with the paper-against-model table.
//!
//! - `studies`: the runs and what is measured on each;
//! - `sensitivity`: one unstated parameter at a time around the defaults;
//! - `markdown`: REPORT.md.

pub mod markdown;
pub mod sensitivity;
pub mod studies;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use crate::analysis::{analyze, Analysis, ReferenceSource};
use crate::plot::figures::draw_for_run;

pub struct ReproduceOptions {
    pub out: PathBuf,
    /// Reduced version: sensitivity pairs at gap 4 instead of 10.
    pub quick: bool,
    /// The `cheerios` executable that runs each scenario.
    pub exe: PathBuf,
    /// The scenarios folder (single.toml, pair.toml, five.toml, complete.toml, arrested.toml).
    pub scenarios: PathBuf,
}

/// One run and its analysis.
pub struct Study {
    pub name: String,
    pub dir: PathBuf,
    pub analysis: Analysis,
    pub wall_seconds: f64,
    /// Figures copied into the report's figures/ folder (paths relative to the report).
    pub figures: Vec<String>,
}

/// Runs `cheerios run FILE --out DIR -q --force --set ...` and analyses the folder.
pub fn run_study(
    opts: &ReproduceOptions,
    name: &str,
    file: &str,
    sets: &[String],
    figures: bool,
) -> Result<Study, String> {
    let dir = opts.out.join("runs").join(name);
    let started = Instant::now();
    run_scenario(&opts.exe, &opts.scenarios.join(file), sets, &dir)?;
    let wall_seconds = started.elapsed().as_secs_f64();
    let analysis = analyze(&dir, ReferenceSource::Simulate).map_err(|e| e.to_string())?;
    let mut copied = Vec::new();
    if figures {
        std::fs::create_dir_all(opts.out.join("figures")).map_err(|e| e.to_string())?;
        for f in draw_for_run(&analysis, &dir)? {
            if f.extension().is_some_and(|e| e == "png") {
                let rel = format!("figures/{name}-{}", f.file_name().unwrap().to_string_lossy());
                std::fs::copy(&f, opts.out.join(&rel)).map_err(|e| format!("{}: {e}", f.display()))?;
                copied.push(rel);
            }
        }
    }
    Ok(Study { name: name.into(), dir, analysis, wall_seconds, figures: copied })
}

pub fn run_scenario(exe: &Path, file: &Path, sets: &[String], dir: &Path) -> Result<(), String> {
    let mut cmd = Command::new(exe);
    cmd.arg("run").arg(file).arg("--out").arg(dir).arg("--force").arg("-q");
    for s in sets {
        cmd.arg("--set").arg(s);
    }
    let out = cmd.output().map_err(|e| format!("cannot start {}: {e}", exe.display()))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "cheerios run {} failed: {}",
            file.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}
