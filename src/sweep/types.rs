//! What the files of a sweep share, below all of them (so imports go one way: `plan`,
//! `point`, `collect` and the module's own functions use these, these use none of them):
//! the error type, a grid point, a row of sweep.csv read from a point's summary, the tally
//! and progress hooks, folder names and planned steps.

use std::path::{Path, PathBuf};

use super::grid::Axis;
use super::lock::Holder;
use crate::error::InputError;
use crate::Scenario;

/// A sweep command that could not go on: bad input (exit 2), or a file that could not be
/// written (exit 1).
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// Bad input: a grid, a plan, a scenario, a refused `--out`.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A file or folder that could not be written.
    #[error("{0}")]
    Io(String),
}

impl SweepError {
    /// The exit code: 2 for bad input, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            SweepError::Input(_) => 2,
            SweepError::Io(_) => 1,
        }
    }
}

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

impl Point {
    /// Its folder's name inside the sweep folder.
    pub fn folder(&self) -> String {
        self.dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
    }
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
    /// Points left to another live process that holds their lock.
    pub busy: usize,
    /// Points a signal stopped (or kept from starting); each resumes from its checkpoint.
    pub interrupted: usize,
    /// The signal that stopped them.
    pub signal: Option<i32>,
}

/// Hooks for a progress display; called from worker threads.
pub trait Monitor: Sync {
    /// `steps` more simulation steps are done.
    fn steps(&self, _steps: u64) {}
    /// A point is done (run or skipped).
    fn point_done(&self, _row: &Row, _skipped: bool) {}
    /// A point is left to the live process that holds its lock.
    fn point_busy(&self, _folder: &str, _holder: Option<&Holder>) {}
    /// A point's lock was taken over from a dead holder (why).
    fn took_over(&self, _folder: &str, _why: &str) {}
}

impl Monitor for () {}

/// `007_gap-8_mu_static-0.005`: the index keeps grid order, the rest says what it holds.
pub(crate) fn folder_name(index: usize, axes: &[Axis], values: &[String]) -> String {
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

/// The row of a point from its summary.json, if there is one.
pub(crate) fn read_row(p: &Point) -> Option<Row> {
    read_row_at(p.index, &p.values, &p.dir)
}

/// The row of point `index` (with `values`) from the summary.json in `dir`, if there is one.
pub(crate) fn read_row_at(index: usize, values: &[String], dir: &Path) -> Option<Row> {
    let text = crate::io::read::read_text(&dir.join("summary.json"), crate::io::read::JSON_CAP).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let s = |k: &str| v.get(k).and_then(|x| x.as_str()).unwrap_or_default().to_string();
    Some(Row {
        index,
        values: values.to_vec(),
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
        folder: dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
    })
}
