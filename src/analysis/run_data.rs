//! Reading a run folder back: `scenario.toml` (re-created as a `Scenario`), `cylinders.csv`,
//! `surface.csv` and `summary.json`. Every failure names the file it came from.

use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::AnalysisError;
use crate::scenario::Scenario;

/// One row of `cylinders.csv`.
#[derive(Debug, Clone, Copy, Deserialize)]
pub struct CylinderRow {
    /// Output time.
    pub t: f64,
    /// Cylinder id.
    pub id: usize,
    /// Centre x.
    pub x: f64,
    /// Centre y.
    pub y: f64,
    /// Rotation angle.
    pub angle: f64,
    /// Velocity of the centre, x.
    pub vx: f64,
    /// Velocity of the centre, y.
    pub vy: f64,
    /// Angular velocity.
    pub omega: f64,
    /// The gel's total force on the cylinder, x.
    pub fx_gel: f64,
    /// The gel's total force on the cylinder, y.
    pub fy_gel: f64,
    /// Friction force, x.
    pub fx_friction: f64,
    /// Friction force, y.
    pub fy_friction: f64,
    /// Cluster label (0, 1, ... from the left).
    pub cluster: usize,
}

/// One row of `surface.csv`.
#[derive(Debug, Clone, Copy, Deserialize)]
pub struct SurfaceRow {
    /// Output time.
    pub t: f64,
    /// Bead x.
    pub x: f64,
    /// Bead y.
    pub y: f64,
    /// Height minus the height in the unloaded gel.
    pub xi: f64,
}

/// The cylinders at one output time, in id order.
#[derive(Debug, Clone)]
pub struct CylinderFrame {
    /// Output time.
    pub t: f64,
    /// One row per cylinder, in id order.
    pub rows: Vec<CylinderRow>,
}

/// A run folder, read.
pub struct RunData {
    /// The folder.
    pub dir: PathBuf,
    /// Its `scenario.toml`, loaded and validated.
    pub scenario: Scenario,
    /// Output times in order, each with every cylinder.
    pub cylinders: Vec<CylinderFrame>,
    /// The top-row beads of the last output time.
    pub final_surface: Vec<SurfaceRow>,
    /// summary.json as written (absent when the run was killed before writing it).
    pub summary: Option<serde_json::Value>,
}

impl RunData {
    /// Reads the run folder `dir`; an incomplete last output interval (a killed run) is dropped.
    pub fn read(dir: &Path) -> Result<RunData, AnalysisError> {
        if !dir.is_dir() {
            return Err(AnalysisError::new(dir, "is not a run folder (no such directory)"));
        }
        let scenario_path = dir.join("scenario.toml");
        if !scenario_path.is_file() {
            return Err(AnalysisError::new(
                &scenario_path,
                "missing: not a run folder written by `cheerios run`",
            ));
        }
        let scenario = Scenario::load(&scenario_path, &[])
            .map_err(|e| AnalysisError::new(&scenario_path, &e.to_string()))?;
        let cyl_path = dir.join("cylinders.csv");
        let rows: Vec<CylinderRow> = read_csv(&cyl_path)?;
        let n = scenario.cylinder_specs().len();
        let cylinders = group_frames(&rows, n, &cyl_path)?;
        let surf_path = dir.join("surface.csv");
        let surface: Vec<SurfaceRow> = read_csv(&surf_path)?;
        let last_t = surface.last().map(|r| r.t);
        let final_surface: Vec<SurfaceRow> = surface.into_iter().filter(|r| Some(r.t) == last_t).collect();
        if final_surface.is_empty() {
            return Err(AnalysisError::new(&surf_path, "holds no rows (the run wrote no output interval)"));
        }
        let summary_path = dir.join("summary.json");
        let summary = match std::fs::read_to_string(&summary_path) {
            Ok(text) => Some(
                serde_json::from_str(&text)
                    .map_err(|e| AnalysisError::new(&summary_path, &format!("not valid JSON: {e}")))?,
            ),
            Err(_) => None,
        };
        Ok(RunData { dir: dir.to_path_buf(), scenario, cylinders, final_surface, summary })
    }

    /// The gel's period with periodic walls (the lattice as built, from summary.json).
    pub fn period(&self) -> Option<f64> {
        self.summary.as_ref().and_then(|v| v["lattice"]["period"].as_f64())
    }

    /// The last output time at which cylinder data exist.
    pub fn last_cylinders(&self) -> &CylinderFrame {
        self.cylinders.last().expect("read() refuses a run without rows")
    }
}

fn read_csv<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<Vec<T>, AnalysisError> {
    let mut reader =
        csv::Reader::from_path(path).map_err(|e| AnalysisError::new(path, &format!("cannot read: {e}")))?;
    let mut rows = Vec::new();
    for (k, row) in reader.deserialize().enumerate() {
        let row: T = row.map_err(|e| AnalysisError::new(path, &format!("corrupt row {}: {e}", k + 2)))?;
        rows.push(row);
    }
    Ok(rows)
}

fn group_frames(rows: &[CylinderRow], n: usize, path: &Path) -> Result<Vec<CylinderFrame>, AnalysisError> {
    let mut by_time: BTreeMap<u64, CylinderFrame> = BTreeMap::new();
    for r in rows {
        if !(r.t.is_finite() && r.x.is_finite() && r.y.is_finite()) {
            return Err(AnalysisError::new(path, &format!("non-finite value at t = {}", r.t)));
        }
        if r.id >= n {
            return Err(AnalysisError::new(path, &format!("cylinder id {} but the scenario has {n}", r.id)));
        }
        let key = (r.t * 1e6).round() as u64;
        by_time.entry(key).or_insert_with(|| CylinderFrame { t: r.t, rows: Vec::new() }).rows.push(*r);
    }
    let mut frames: Vec<CylinderFrame> = by_time.into_values().collect();
    // A run killed mid-write may leave its last interval incomplete: drop it.
    while frames.last().is_some_and(|f| f.rows.len() != n) {
        frames.pop();
    }
    if frames.is_empty() {
        return Err(AnalysisError::new(path, "holds no complete output interval"));
    }
    for f in &mut frames {
        f.rows.sort_by_key(|r| r.id);
        if f.rows.len() != n {
            return Err(AnalysisError::new(
                path,
                &format!("t = {}: {} rows for {n} cylinders", f.t, f.rows.len()),
            ));
        }
    }
    Ok(frames)
}
