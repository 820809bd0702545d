//! Parameter sweeps as a plan on disk whose points any process on any machine runs, in any
//! order, exactly once in effect, then collected (docs/cluster.md):
//!
//! - `plan`: the grid, every point's resolved scenario, the manifest and the settings digest;
//! - `point`: one point as an idempotent unit of work (lock, work folder, atomic placement);
//! - `collect`: sweep.csv (grid order) and the figure (`plot`) from the placed results;
//! - `slurm`: the array job that runs the points, and its dependent collect job;
//! - `types`: what they share (the error, a point, a row, progress hooks), below them all.
//!
//! An in-process sweep is the same three steps on this machine, the points on a rayon pool
//! (one run per worker; runs share nothing and their arithmetic does not depend on the
//! thread count, so the results do not depend on the number of jobs).

pub mod collect;
mod grid;
mod lock;
pub mod plan;
pub mod plot;
pub mod point;
pub mod slurm;
mod types;

pub use grid::{check_axes, combination_at, combinations, Axis, MAX_SWEEP_POINTS};
pub use lock::{Holder, HEARTBEAT_INTERVAL, STALE_AFTER};
pub use types::{planned_steps, Monitor, Point, Row, SweepError, Tally};
pub(crate) use types::{read_row, read_row_at};

use rayon::prelude::*;
use std::path::Path;

use crate::error::InputError;

pub use crate::scenario::limits::{max_jobs, JOBS_PER_CORE};

/// `--jobs` when not given: a point per core (at most one per point). Independent points
/// scale without a barrier, so this beats kernel threads on every gel `cheerios bench
/// --sweep` measured (docs/cluster.md, "Throughput").
pub fn auto_jobs(points: usize) -> usize {
    let cores = crate::util::cores();
    cores.min(points).max(1)
}

/// Checks `--jobs`: at least 1, at most `max_jobs()`.
pub fn check_jobs(jobs: usize) -> Result<(), String> {
    let cores = crate::util::cores();
    if jobs == 0 {
        Err("--jobs must be at least 1".into())
    } else if jobs > max_jobs() {
        Err(format!(
            "--jobs {jobs} is more than {} ({JOBS_PER_CORE} x the {cores} cores of this machine); \
             more runs at once than that only wait for the cores",
            max_jobs()
        ))
    } else {
        Ok(())
    }
}

/// Reads the scenario once per point (the file, then `set`, then the point's values), so a
/// bad value anywhere is refused before anything runs. The same points as `plan::plan`.
pub fn points(file: &Path, set: &[String], axes: &[Axis], out: &Path) -> Result<Vec<Point>, InputError> {
    Ok(plan::plan(file, set, axes, out)?.points)
}

/// Whether a point's folder holds a whole, finished result of exactly this scenario (its
/// files as recorded when it was placed).
pub fn is_done(p: &Point) -> bool {
    point::state(p) == point::State::Finished
}

/// Runs every point not done yet on `jobs` threads, each as `cheerios sweep --point` runs it
/// (`point::run_point`); returns the rows of the points that have a result, in grid order.
pub fn run(points: &[Point], jobs: usize, monitor: &dyn Monitor) -> Result<(Vec<Row>, Tally), String> {
    check_jobs(jobs)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| format!("cannot start {jobs} worker threads: {e}"))?;
    let results: Vec<(Option<Row>, point::Done)> = pool.install(|| {
        points
            .par_iter()
            .map(|p| {
                let done = point::run_point(p, monitor).unwrap_or_else(|e| {
                    point::Done::Ran(point::State::Damaged(format!("{}: {e}", p.dir.display())))
                });
                if let point::Done::Busy(holder) = &done {
                    monitor.point_busy(&p.folder(), holder.as_ref());
                    return (None, done);
                }
                if let point::Done::Interrupted(_) = &done {
                    return (None, done);
                }
                let row = match &done {
                    point::Done::Ran(point::State::Damaged(why)) => failed_row(p, why.clone()),
                    _ => read_row(p).unwrap_or_else(|| failed_row(p, "no summary.json was written".into())),
                };
                monitor.point_done(&row, done == point::Done::Kept);
                (Some(row), done)
            })
            .collect()
    });
    let mut tally = Tally::default();
    for (row, done) in &results {
        match (done, row.as_ref().map(|r| r.status.as_str())) {
            (point::Done::Kept, _) => tally.skipped += 1,
            (point::Done::Busy(_), _) => tally.busy += 1,
            (point::Done::Interrupted(s), _) => {
                tally.interrupted += 1;
                tally.signal = Some(*s);
            }
            (_, Some("finished")) => tally.ran += 1,
            _ => tally.failed += 1,
        }
    }
    Ok((results.into_iter().filter_map(|(r, _)| r).collect(), tally))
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
    p.folder()
}

/// Writes sweep.csv: one row per point in grid order, the swept values first. No wall-clock
/// column, so the file is the same whatever the number of jobs.
pub fn write_csv(path: &Path, axes: &[Axis], rows: &[Row]) -> Result<(), String> {
    let err = |e: csv::Error| format!("cannot write {}: {e}", path.display());
    // Built in memory, then written crash-safely: a reader never sees half a table.
    let mut w = csv::Writer::from_writer(Vec::new());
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
    let bytes = w.into_inner().map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    crate::io::atomic::write_bytes_atomically(path, &bytes)
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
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
