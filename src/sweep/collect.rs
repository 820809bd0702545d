//! `cheerios sweep --collect DIR`: sweep.csv and the figure from the points placed so far,
//! and the list of those that are missing or failed. Reads only the plan's manifest and the
//! points' results (no scenario is parsed), so collecting 10,000 points is quick.

use std::path::{Path, PathBuf};

use super::plan::{read_manifest, Plan};
use super::point::{state_of, State};
use super::{plot, read_row_at, write_csv, Row, SweepError};

/// A point without a whole result, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Missing {
    /// Point index.
    pub index: usize,
    /// Its folder name.
    pub folder: String,
    /// `not run yet`, or what is wrong with what its folder holds.
    pub why: String,
}

/// What `collect` found and wrote.
#[derive(Debug, Clone)]
pub struct Collected {
    /// The plan.
    pub plan: Plan,
    /// One row per point with a result (finished or failed), in grid order: sweep.csv.
    pub rows: Vec<Row>,
    /// Points without a whole result.
    pub missing: Vec<Missing>,
    /// `DIR/sweep.csv`.
    pub csv: PathBuf,
    /// `DIR/sweep.png` when drawn (one or two axes), or why not.
    pub figure: Result<Option<PathBuf>, String>,
}

impl Collected {
    /// The rows of failed runs.
    pub fn failed(&self) -> Vec<&Row> {
        self.rows.iter().filter(|r| r.status != "finished").collect()
    }
}

/// Reads every point's state in `dir` and writes sweep.csv and sweep.png from the results.
pub fn collect(dir: &Path) -> Result<Collected, SweepError> {
    let plan = Plan::read(dir)?;
    let entries = read_manifest(dir, &plan)?;
    let mut rows = Vec::new();
    let mut missing = Vec::new();
    for e in &entries {
        let folder = dir.join(&e.folder);
        let why = match state_of(&folder, &e.scenario_digest) {
            State::Finished | State::Failed(_) => match read_row_at(e.index, &e.values, &folder) {
                Some(row) => {
                    rows.push(row);
                    continue;
                }
                None => "its summary.json is unreadable".to_string(),
            },
            State::Missing => "not run yet".to_string(),
            State::Damaged(why) => why,
        };
        missing.push(Missing { index: e.index, folder: e.folder.clone(), why });
    }
    let csv = dir.join("sweep.csv");
    write_csv(&csv, &plan.axes, &rows).map_err(SweepError::Io)?;
    let keys: Vec<&str> = plan.axes.iter().map(|a| a.short()).collect();
    let png = dir.join("sweep.png");
    // Nothing placed yet: no figure (an empty one would say nothing).
    let figure = if rows.is_empty() {
        Ok(None)
    } else {
        plot::draw(&png, &format!("{}: {}", plan.name, keys.join(" x ")), &plan.axes, &rows)
            .map(|drawn| drawn.then_some(png))
    };
    Ok(Collected { plan, rows, missing, csv, figure })
}
