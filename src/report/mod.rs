//! `cheerios reproduce`: every simulated result of the paper regenerated from scratch into
//! one folder: the runs (each a run folder, written in-process by the same `RunFolder` as
//! `cheerios run`), their analyses and figures, the movies, the FIRE-against-dynamics check,
//! the sensitivity study, and `REPORT.md` with the paper-against-model table. Every number and
//! every conclusion of REPORT.md is computed from the `Reproduction` (`reproduction.json`
//! holds it, with the comparisons and findings derived from it).
//!
//! - `studies`: the runs and what is measured on each;
//! - `sensitivity`: one unstated parameter at a time around the defaults, and what the rows say;
//! - `study`: one run of a bundled scenario and its analysis (the unit every study is made of);
//! - `paper`: the paper's numbers;
//! - `compare`: the one function that compares a model value with a reference;
//! - `three_d`: the 3D runs, their findings and REPORT.md's section on them;
//! - `markdown`: REPORT.md.

pub mod compare;
pub mod markdown;
pub mod paper;
pub mod sensitivity;
pub mod studies;
mod study;
pub mod three_d;

pub use study::{run_study, ReproduceOptions, Study, ARRESTED, COMPLETE, FIVE, PAIR, SCENARIOS, SINGLE};

use std::path::{Path, PathBuf};

use studies::Reproduction;

/// Everything REPORT.md is computed from: the reproduction, and the comparisons and findings
/// derived from it (what `reproduction.json` holds).
pub fn report_data(r: &Reproduction) -> serde_json::Value {
    serde_json::json!({
        "reproduction": r,
        "comparisons": compare::comparisons(r),
        "sensitivity_findings": sensitivity::findings(&r.sensitivity),
    })
}

/// Writes REPORT.md, sensitivity.json and reproduction.json into `out`; returns REPORT.md's path.
pub fn write_report(r: &Reproduction, out: &Path) -> Result<PathBuf, String> {
    let path = out.join("REPORT.md");
    let write =
        |p: PathBuf, text: String| std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()));
    write(path.clone(), markdown::report(r))?;
    write(
        out.join("sensitivity.json"),
        serde_json::to_string_pretty(&r.sensitivity).expect("rows serialise"),
    )?;
    write(out.join("reproduction.json"), serde_json::to_string_pretty(&report_data(r)).expect("serialises"))?;
    Ok(path)
}
