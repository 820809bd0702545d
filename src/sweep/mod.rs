//! Parameter sweeps: one run folder per grid point, run in parallel (one run per rayon worker;
//! runs share nothing and their arithmetic does not depend on the thread count, so the results
//! do not depend on the number of jobs), resumable (a point
//! whose folder holds a finished summary.json of the same scenario is not run again), and
//! summarised in `sweep.csv` (grid order) and a phase diagram (`plot`).

mod grid;
pub mod plot;

pub use grid::{combinations, Axis, MAX_POINTS};

use rayon::prelude::*;
use std::path::{Path, PathBuf};

use crate::error::InputError;
use crate::output::RunFolder;
use crate::{Scenario, Simulation};

/// One grid point: its values (one per axis), its folder and its scenario.
#[derive(Debug, Clone)]
pub struct Point {
    /// Index in grid order.
    pub index: usize,
    /// One value per axis.
    pub values: Vec<String>,
    /// Its run folder.
    pub dir: PathBuf,
    /// Its scenario, with the point's values applied.
    pub scenario: Scenario,
}

/// One row of sweep.csv, read back from the point's summary.json.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Index of the point in grid order.
    pub index: usize,
    /// The point's values, one per axis.
    pub values: Vec<String>,
    /// `finished` or `failed`.
    pub status: String,
    /// `complete`, `arrested` or `running` (empty when failed).
    pub outcome: String,
    /// Why the run stopped (summary.json; empty when failed).
    pub stopped_because: String,
    /// Number of clusters at the end.
    pub cluster_count: Option<u64>,
    /// When the outcome was reached.
    pub outcome_time: Option<f64>,
    /// Simulated time at the end.
    pub simulated_time: Option<f64>,
    /// Gaps between neighbours at the end.
    pub final_gaps: Vec<f64>,
    /// The error of a failed run.
    pub error: Option<String>,
    /// The point's folder name (inside the sweep folder).
    pub folder: String,
}

/// What happened to the points of one invocation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tally {
    /// Points run and finished.
    pub ran: usize,
    /// Points already done, not run again.
    pub skipped: usize,
    /// Points run that failed.
    pub failed: usize,
}

/// Hooks for a progress display; called from worker threads.
pub trait Monitor: Sync {
    /// `steps` more simulation steps are done.
    fn steps(&self, _steps: u64) {}
    /// A point is done (run or skipped).
    fn point_done(&self, _row: &Row, _skipped: bool) {}
}

impl Monitor for () {}

/// Reads the scenario once per point (the file, then `set`, then the point's values), so a
/// bad value anywhere is refused before anything runs.
pub fn points(file: &Path, set: &[String], axes: &[Axis], out: &Path) -> Result<Vec<Point>, InputError> {
    let combos = combinations(axes).map_err(InputError::Usage)?;
    combos
        .into_iter()
        .enumerate()
        .map(|(index, combo)| {
            let values: Vec<String> = combo.iter().zip(axes).map(|(&i, a)| a.values[i].clone()).collect();
            let mut overrides = set.to_vec();
            overrides.extend(axes.iter().zip(&values).map(|(a, v)| format!("{}={v}", a.key)));
            let mut scenario = Scenario::load(file, &overrides)?;
            let name = folder_name(index, axes, &values);
            // `name` is one folder name (no `/`: scenario::limits::name_problem).
            scenario.name = format!("{}.{name}", scenario.name);
            Ok(Point { index, values, dir: out.join(name), scenario })
        })
        .collect()
}

/// `007_gap-8_mu_static-0.005`: the index keeps grid order, the rest says what it holds.
fn folder_name(index: usize, axes: &[Axis], values: &[String]) -> String {
    let mut name = format!("{index:03}");
    for (a, v) in axes.iter().zip(values) {
        let v: String =
            v.chars().map(|c| if c.is_ascii_alphanumeric() || ".-+".contains(c) { c } else { '_' }).collect();
        name.push_str(&format!("_{}-{v}", a.short()));
    }
    name
}

/// Steps a point runs at most (for a progress total).
pub fn planned_steps(p: &Point) -> u64 {
    (p.scenario.run.duration / p.scenario.run.dt).round() as u64
}

/// Whether a point's folder already holds a finished run of exactly this scenario.
pub fn is_done(p: &Point) -> bool {
    let finished = read_row(p).is_some_and(|r| r.status == "finished");
    let same = std::fs::read_to_string(p.dir.join("scenario.toml"))
        .is_ok_and(|text| text.ends_with(&p.scenario.resolved().to_toml()));
    finished && same
}

/// Runs every point not done yet on `jobs` threads; returns the rows in grid order.
pub fn run(points: &[Point], jobs: usize, monitor: &dyn Monitor) -> Result<(Vec<Row>, Tally), String> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| format!("cannot start {jobs} worker threads: {e}"))?;
    let results: Vec<(Row, bool)> = pool.install(|| {
        points
            .par_iter()
            .map(|p| {
                let skipped = is_done(p);
                if !skipped {
                    run_point(p, monitor);
                }
                let row = read_row(p).unwrap_or_else(|| failed_row(p, "no summary.json was written".into()));
                monitor.point_done(&row, skipped);
                (row, skipped)
            })
            .collect()
    });
    let mut tally = Tally::default();
    for (row, skipped) in &results {
        match (skipped, row.status.as_str()) {
            (true, _) => tally.skipped += 1,
            (false, "finished") => tally.ran += 1,
            _ => tally.failed += 1,
        }
    }
    Ok((results.into_iter().map(|(r, _)| r).collect(), tally))
}

/// One run into the point's folder (replacing a stale or failed one).
fn run_point(p: &Point, monitor: &dyn Monitor) {
    let fail = |message: String| {
        // A run that cannot start still leaves a summary, so the sweep shows why.
        let _ = std::fs::create_dir_all(&p.dir);
        let text = serde_json::json!({ "status": "failed", "error": message }).to_string();
        let _ = std::fs::write(p.dir.join("summary.json"), text);
    };
    let mut sim = match p.scenario.simulation() {
        Ok(sim) => sim,
        Err(e) => return fail(e.to_string()),
    };
    let folder = match RunFolder::create(&p.dir, true) {
        Ok(f) => f,
        Err(e) => return fail(e),
    };
    let mut reported = 0;
    let mut progress = |sim: &Simulation| {
        monitor.steps(sim.step_count() - reported);
        reported = sim.step_count();
    };
    // A failed run writes its own summary.json (status "failed", the error).
    let _ = folder.execute(&p.scenario, &mut sim, &mut progress);
    monitor.steps(planned_steps(p).saturating_sub(reported));
}

fn failed_row(p: &Point, error: String) -> Row {
    Row {
        index: p.index,
        values: p.values.clone(),
        status: "failed".into(),
        outcome: String::new(),
        stopped_because: String::new(),
        cluster_count: None,
        outcome_time: None,
        simulated_time: None,
        final_gaps: Vec::new(),
        error: Some(error),
        folder: folder_of(p),
    }
}

fn folder_of(p: &Point) -> String {
    p.dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
}

/// The row of a point from its summary.json, if there is one.
pub(crate) fn read_row(p: &Point) -> Option<Row> {
    let text = std::fs::read_to_string(p.dir.join("summary.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let s = |k: &str| v.get(k).and_then(|x| x.as_str()).unwrap_or_default().to_string();
    Some(Row {
        index: p.index,
        values: p.values.clone(),
        status: s("status"),
        outcome: s("outcome"),
        stopped_because: s("stopped_because"),
        cluster_count: v.get("cluster_count").and_then(|x| x.as_u64()),
        outcome_time: v.get("outcome_time").and_then(|x| x.as_f64()),
        simulated_time: v.get("simulated_time").and_then(|x| x.as_f64()),
        final_gaps: v
            .get("final_gaps")
            .and_then(|x| x.as_array())
            .map(|a| a.iter().filter_map(|g| g.as_f64()).collect())
            .unwrap_or_default(),
        error: v.get("error").and_then(|x| x.as_str()).map(str::to_string),
        folder: folder_of(p),
    })
}

/// Writes sweep.csv: one row per point in grid order, the swept values first. No wall-clock
/// column, so the file is the same whatever the number of jobs.
pub fn write_csv(path: &Path, axes: &[Axis], rows: &[Row]) -> Result<(), String> {
    let err = |e: csv::Error| format!("cannot write {}: {e}", path.display());
    let mut w = csv::Writer::from_path(path).map_err(err)?;
    let mut header = vec!["point".to_string()];
    header.extend(axes.iter().map(|a| a.key.clone()));
    header.extend(
        [
            "status",
            "outcome",
            "stopped_because",
            "clusters",
            "outcome_time",
            "simulated_time",
            "min_gap",
            "final_gaps",
            "folder",
            "error",
        ]
        .map(String::from),
    );
    w.write_record(&header).map_err(err)?;
    let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
    for r in rows {
        let min_gap = r.final_gaps.iter().copied().reduce(f64::min);
        let gaps: Vec<String> = r.final_gaps.iter().map(|g| g.to_string()).collect();
        let mut record = vec![r.index.to_string()];
        record.extend(r.values.iter().cloned());
        record.extend([
            r.status.clone(),
            r.outcome.clone(),
            r.stopped_because.clone(),
            r.cluster_count.map(|c| c.to_string()).unwrap_or_default(),
            opt(r.outcome_time),
            opt(r.simulated_time),
            opt(min_gap),
            gaps.join(" "),
            r.folder.clone(),
            r.error.clone().unwrap_or_default(),
        ]);
        w.write_record(&record).map_err(err)?;
    }
    w.flush().map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// How many rows have each outcome (failed runs count as `failed`).
pub fn outcome_counts(rows: &[Row]) -> Vec<(String, usize)> {
    let mut counts: Vec<(String, usize)> = Vec::new();
    for r in rows {
        let key = if r.status == "finished" { r.outcome.clone() } else { "failed".into() };
        match counts.iter_mut().find(|(k, _)| *k == key) {
            Some((_, n)) => *n += 1,
            None => counts.push((key, 1)),
        }
    }
    counts
}
