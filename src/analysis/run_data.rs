//! Reading a run folder back: `scenario.toml` (re-created as a `Scenario`), `cylinders.csv`,
//! `surface.csv` and `summary.json`, with the types that write them (`output::format`). Every
//! failure names the file it came from.
//!
//! Validation: a sealed run (`io::seal`) is checked against its seal first, so an edited file
//! of an ended run is refused, not measured. A run stopped mid-write (a kill, a full disk) may end a CSV file with a torn
//! row or an incomplete last output interval. Those are dropped with a warning
//! (`RunData::warnings`), never measured: an interval of `surface.csv` with fewer rows than
//! the others would give a partial profile and a wrong settling depth. Both files are then cut
//! to the last output time complete in both, so cylinders and surface are of the same time.

use serde::Deserialize;

use crate::io::format::Summary;
use crate::io::RunFolder;
use std::collections::BTreeMap;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use super::error::AnalysisError;
use crate::scenario::Scenario;

pub use crate::io::format::{CylinderRow, SurfaceRow};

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
    pub summary: Option<Summary>,
    /// What was dropped while reading (a torn last row, an incomplete last interval).
    pub warnings: Vec<String>,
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
        // A sealed (ended) run is read only as it ended: an edited file is refused, by name.
        crate::io::seal::verify(dir, &["scenario.toml", "cylinders.csv", "surface.csv", "summary.json"])
            .map_err(|e| AnalysisError::new(&e.file, &e.message))?;
        let scenario = Scenario::load(&scenario_path, &[])
            .map_err(|e| AnalysisError::new(&scenario_path, &e.to_string()))?;
        let mut warnings = Vec::new();
        let cyl_path = dir.join("cylinders.csv");
        let rows: Vec<CylinderRow> = read_csv(&cyl_path, &mut warnings)?;
        let n = scenario.cylinder_specs().len();
        let mut cylinders = group_frames(&rows, n, &cyl_path, &mut warnings)?;
        let surf_path = dir.join("surface.csv");
        let surface: Vec<SurfaceRow> = read_csv(&surf_path, &mut warnings)?;
        let mut intervals = surface_intervals(surface, &surf_path, &mut warnings)?;
        // The last output time complete in both files.
        let last = cylinders
            .last()
            .map_or(f64::NEG_INFINITY, |f| f.t)
            .min(intervals.last().map_or(f64::NEG_INFINITY, |f| f[0].t));
        let cut = |file: &Path, dropped: usize, warnings: &mut Vec<String>| {
            if dropped > 0 {
                warnings.push(format!(
                    "{}: {dropped} output interval(s) after t = {last} dropped (the other file has no complete interval there)",
                    file.display()
                ));
            }
        };
        let before = cylinders.len();
        cylinders.retain(|f| f.t <= last);
        cut(&cyl_path, before - cylinders.len(), &mut warnings);
        let before = intervals.len();
        intervals.retain(|f| f[0].t <= last);
        cut(&surf_path, before - intervals.len(), &mut warnings);
        let (Some(final_surface), false) = (intervals.pop(), cylinders.is_empty()) else {
            return Err(AnalysisError::new(
                &surf_path,
                "holds no complete output interval of the same time as cylinders.csv",
            ));
        };
        let summary =
            RunFolder::read_summary(dir).map_err(|m| AnalysisError::new(&dir.join("summary.json"), &m))?;
        Ok(RunData { dir: dir.to_path_buf(), scenario, cylinders, final_surface, summary, warnings })
    }

    /// The gel's period with periodic walls (the lattice as built, from summary.json).
    pub fn period(&self) -> Option<f64> {
        self.summary.as_ref().and_then(|s| s.lattice.period)
    }

    /// The last output time at which cylinder data exist.
    pub fn last_cylinders(&self) -> &CylinderFrame {
        self.cylinders.last().expect("read() refuses a run without rows")
    }
}

/// Every row of a CSV file. The writers end every row with a newline, so a file that does not
/// end with one ends with a torn row (a write cut short), which may still parse as numbers
/// that were never written: it is dropped with a warning. A row that does not parse is an
/// error, except the file's last, also dropped with a warning.
pub(crate) fn read_csv<T: for<'de> Deserialize<'de>>(
    path: &Path,
    warnings: &mut Vec<String>,
) -> Result<Vec<T>, AnalysisError> {
    let cannot = |e: std::io::Error| AnalysisError::new(path, &format!("cannot read: {e}"));
    let mut file = crate::io::read::open_regular(path, crate::io::read::OUTPUT_CAP).map_err(cannot)?;
    let whole = whole_lines_length(&mut file).map_err(cannot)?;
    if whole < file.metadata().map_err(cannot)?.len() {
        warnings.push(format!("{}: torn last row (no end of line) dropped", path.display()));
    }
    file.seek(SeekFrom::Start(0)).map_err(cannot)?;
    let mut reader = csv::Reader::from_reader(std::io::BufReader::new(file).take(whole));
    let mut rows = Vec::new();
    let mut records = reader.deserialize().enumerate().peekable();
    while let Some((k, row)) = records.next() {
        match row {
            Ok(row) => rows.push(row),
            Err(e) if records.peek().is_none() => {
                warnings.push(format!("{}: unreadable last row {} dropped ({e})", path.display(), k + 2));
            }
            Err(e) => return Err(AnalysisError::new(path, &format!("corrupt row {}: {e}", k + 2))),
        }
    }
    Ok(rows)
}

/// The length of `file` up to and including its last newline (0 without one).
fn whole_lines_length(file: &mut std::fs::File) -> std::io::Result<u64> {
    let len = file.metadata()?.len();
    let mut end = len;
    let mut chunk = vec![0u8; 64 * 1024];
    while end > 0 {
        let start = end.saturating_sub(chunk.len() as u64);
        let part = &mut chunk[..(end - start) as usize];
        file.seek(SeekFrom::Start(start))?;
        file.read_exact(part)?;
        if let Some(i) = part.iter().rposition(|&b| b == b'\n') {
            return Ok(start + i as u64 + 1);
        }
        end = start;
    }
    Ok(0)
}

/// The rows of `surface.csv` grouped by output time, in order; every interval must have as
/// many rows as the first (the top-row beads), except the last, which a run cut short may have
/// left incomplete: it is dropped with a warning.
fn surface_intervals(
    rows: Vec<SurfaceRow>,
    path: &Path,
    warnings: &mut Vec<String>,
) -> Result<Vec<Vec<SurfaceRow>>, AnalysisError> {
    let mut intervals: Vec<Vec<SurfaceRow>> = Vec::new();
    for r in rows {
        if !(r.t.is_finite() && r.x.is_finite() && r.y.is_finite() && r.xi.is_finite()) {
            return Err(AnalysisError::new(path, &format!("non-finite value at t = {}", r.t)));
        }
        match intervals.last_mut() {
            Some(last) if last[0].t == r.t => last.push(r),
            Some(last) if last[0].t > r.t => {
                return Err(AnalysisError::new(
                    path,
                    &format!("t = {} after t = {}: rows out of order", r.t, last[0].t),
                ))
            }
            _ => intervals.push(vec![r]),
        }
    }
    let Some(beads) = intervals.first().map(Vec::len) else {
        return Err(AnalysisError::new(path, "holds no rows (the run wrote no output interval)"));
    };
    let last = intervals.len() - 1;
    if let Some((k, bad)) = intervals.iter().enumerate().find(|(k, f)| f.len() != beads && *k != last) {
        return Err(AnalysisError::new(
            path,
            &format!("t = {}: {} rows, the first interval has {beads} (interval {k})", bad[0].t, bad.len()),
        ));
    }
    if intervals.len() > 1 && intervals[last].len() < beads {
        let dropped = intervals.pop().expect("one at least");
        warnings.push(format!(
            "{}: incomplete last output interval t = {} ({} of {beads} rows) dropped",
            path.display(),
            dropped[0].t,
            dropped.len()
        ));
    }
    Ok(intervals)
}

fn group_frames(
    rows: &[CylinderRow],
    n: usize,
    path: &Path,
    warnings: &mut Vec<String>,
) -> Result<Vec<CylinderFrame>, AnalysisError> {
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
    while let Some(f) = frames.last().filter(|f| f.rows.len() != n) {
        warnings.push(format!(
            "{}: incomplete last output interval t = {} ({} of {n} rows) dropped",
            path.display(),
            f.t,
            f.rows.len()
        ));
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
