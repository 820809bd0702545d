//! Studies of run folders: `analyze` (the library's `lone::analyze_run`, as `cheerios
//! analyze`) and grid sweeps (the library's `sweep` functions, as `cheerios sweep`).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use cheerios::analysis::lone::analyze_run;
use cheerios::analysis::slab::{analyze_slab_folder, SlabReference};
use cheerios::plot::figures;
use cheerios::sweep::{self, Axis};
use cheerios::InputError;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::to_py;
use crate::errors::{analysis_error, scenario_error};
use crate::scenario::PyScenario;

/// Checks the files ``names`` of the run folder ``run_dir`` against its seal
/// (``checksums.json``, written when the run ended): raises ``AnalysisError`` naming the first
/// file changed since; a folder without a seal passes.
#[pyfunction]
pub fn verify_run(py: Python<'_>, run_dir: PathBuf, names: Vec<String>) -> PyResult<()> {
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    py.detach(|| cheerios::io::seal::verify(&run_dir, &names))
        .map_err(|e| analysis_error(py, &cheerios::analysis::AnalysisError::new(&e.file, &e.message)))
}

/// Measures a run folder as ``cheerios analyze RUN_DIR [--reference DIR]`` does and returns
/// the analysis (analysis.json's content) as a dict. A many-cylinder run needs the
/// lone-cylinder profile of its gel: from ``reference`` (a single-cylinder run folder) or,
/// by default, settled in-process (a lone run with the GIL released; Ctrl-C is seen when it
/// ends). A 3D run folder gets the 3D analysis (`analysis::slab`; ``reference`` a lone
/// sphere's run folder, used by two spheres' law, or a lone rod's, which two rods' turn is
/// set against). With ``write=True`` also writes
/// analysis.json and the figures into the folder, as the CLI does, and returns their paths
/// under ``"figures"``.
#[pyfunction]
#[pyo3(signature = (run_dir, reference = None, write = false))]
pub fn analyze<'py>(
    py: Python<'py>,
    run_dir: PathBuf,
    reference: Option<PathBuf>,
    write: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let reference = reference.as_deref();
    if let Ok(true) = cheerios::ops::folder_is_3d(&run_dir) {
        let a = py
            .detach(|| {
                reference
                    .map(SlabReference::read)
                    .transpose()
                    .and_then(|lone| analyze_slab_folder(&run_dir, lone.as_ref()))
            })
            .map_err(|e| analysis_error(py, &e))?;
        return written(py, &run_dir, &a, write, || figures::draw_for_slab(&a, &run_dir));
    }
    let a = py.detach(|| analyze_run(&run_dir, reference)).map_err(|e| analysis_error(py, &e))?;
    written(py, &run_dir, &a, write, || figures::draw_for_run(&a, &run_dir))
}

/// `a` as a dict; with `write`, analysis.json and the figures `draw` makes written into the
/// folder first, their paths under ``"figures"``.
fn written<'py, T: serde::Serialize + Sync>(
    py: Python<'py>,
    run_dir: &Path,
    a: &T,
    write: bool,
    draw: impl FnOnce() -> Result<Vec<PathBuf>, String> + Send,
) -> PyResult<Bound<'py, PyAny>> {
    let out = to_py(py, a)?;
    if write {
        let json = serde_json::to_string_pretty(a).expect("an analysis serialises");
        // Whole or not at all, as the CLI's (a full disk leaves no torn analysis.json).
        cheerios::io::atomic::write_text_atomically(&run_dir.join("analysis.json"), &(json + "\n"))
            .map_err(|e| PyOSError::new_err(e.to_string()))?;
        let drawn = py.detach(draw).map_err(|e| {
            PyRuntimeError::new_err(format!("drawing the figures of {}: {e}", run_dir.display()))
        })?;
        let paths: Vec<String> = drawn.iter().map(|p| p.display().to_string()).collect();
        out.set_item("figures", paths)?;
    }
    Ok(out)
}

/// The native half of ``cheerios.sweep``: runs every point of the grid as ``cheerios sweep``
/// does (one run folder each, ``jobs`` at a time, by default one per core, resuming finished points), writes
/// sweep.csv and the figure, and returns ``{"dir", "csv", "figure", "ran", "skipped",
/// "failed"}``. Ctrl-C is seen between batches of ``jobs`` runs (a stopped sweep resumes);
/// ``progress(done, total)`` is called after each batch.
#[pyfunction]
#[pyo3(signature = (scenario, grid, jobs = None, out = None, progress = None))]
pub fn sweep_grid<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyScenario>,
    grid: Vec<String>,
    jobs: Option<usize>,
    out: Option<PathBuf>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let usage = |m: String| scenario_error(py, &InputError::Usage(m));
    if jobs == Some(0) {
        return Err(usage("jobs must be at least 1".into()));
    }
    if grid.is_empty() {
        return Err(usage("a sweep needs at least one grid axis".into()));
    }
    let axes: Vec<Axis> = grid.iter().map(|g| Axis::parse(g)).collect::<Result<_, _>>().map_err(usage)?;
    let base = &scenario.get().scenario;
    let out = out.unwrap_or_else(|| PathBuf::from("sweeps").join(&base.name));
    let (file, set) = scenario.get().sweep_source(&out).map_err(|e| {
        PyOSError::new_err(format!("cannot write the sweep's scenario into {}: {e}", out.display()))
    })?;
    let points = sweep::points(&file, &set, &axes, &out).map_err(|e| scenario_error(py, &e))?;
    std::fs::create_dir_all(&out)
        .map_err(|e| PyOSError::new_err(format!("cannot create {}: {e}", out.display())))?;
    // As `cheerios sweep`: a point per core unless told (`sweep::auto_jobs`).
    let jobs = jobs.unwrap_or_else(|| sweep::auto_jobs(points.len()));
    let mut rows = Vec::new();
    let mut tally = sweep::Tally::default();
    let mut last_check = Instant::now();
    for batch in points.chunks(jobs) {
        let (r, t) = py.detach(|| sweep::run(batch, jobs, &())).map_err(PyRuntimeError::new_err)?;
        rows.extend(r);
        tally.ran += t.ran;
        tally.skipped += t.skipped;
        tally.failed += t.failed;
        if let Some(f) = &progress {
            f.call1((rows.len(), points.len()))?;
        }
        if last_check.elapsed() > Duration::from_millis(50) {
            py.check_signals()?;
            last_check = Instant::now();
        }
    }
    let csv = out.join("sweep.csv");
    sweep::write_csv(&csv, &axes, &rows).map_err(PyOSError::new_err)?;
    let keys: Vec<&str> = axes.iter().map(|a| a.short()).collect();
    let png = out.join("sweep.png");
    let title = format!("{}: {}", base.name, keys.join(" x "));
    let drawn = sweep::plot::draw(&png, &title, &axes, &rows)
        .map_err(|e| PyRuntimeError::new_err(format!("cannot draw the figure: {e}")))?;
    let d = PyDict::new(py);
    d.set_item("dir", out.display().to_string())?;
    d.set_item("csv", csv.display().to_string())?;
    d.set_item("figure", drawn.then(|| png.display().to_string()))?;
    d.set_item("ran", tally.ran)?;
    d.set_item("skipped", tally.skipped)?;
    d.set_item("failed", tally.failed)?;
    Ok(d)
}

/// The grid axes of a sweep, checked: ``["KEY=START:STOP:STEP", "KEY=V1,V2"]`` into
/// ``[(key, [values])]`` (values are TOML text, as ``--set`` takes them).
#[pyfunction]
pub fn parse_grid(grid: Vec<String>) -> PyResult<Vec<(String, Vec<String>)>> {
    grid.iter().map(|g| Axis::parse(g).map(|a| (a.key, a.values)).map_err(PyValueError::new_err)).collect()
}
