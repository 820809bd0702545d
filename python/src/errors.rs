//! The library's errors as the package's Python exceptions (defined in `cheerios/_errors.py`,
//! so that they carry docstrings and attributes): `InputError` becomes `ScenarioError`
//! (a `ValueError`: the file and each field with its message), `RunError` becomes `RunError`
//! (a `RuntimeError`), `AnalysisError` becomes `AnalysisError` (a `ValueError`).

use std::path::Path;

use cheerios::analysis::AnalysisError;
use cheerios::{InputError, RunError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// An instance of `cheerios._errors.<class>(*args)` as a `PyErr`.
fn raise<'py>(py: Python<'py>, class: &str, args: Bound<'py, PyTuple>) -> PyErr {
    let made = py.import("cheerios._errors").and_then(|m| m.getattr(class)).and_then(|cls| cls.call1(args));
    match made {
        Ok(instance) => PyErr::from_value(instance),
        Err(e) => e,
    }
}

fn path_text(p: &Path) -> String {
    p.display().to_string()
}

/// (field, message) pairs.
type Problems = Vec<(Option<String>, String)>;

/// `ScenarioError(message, file, problems, kind)`: `problems` is a list of (field, message),
/// field None where the error is about no one field (unreadable file, TOML syntax).
pub fn scenario_error(py: Python<'_>, e: &InputError) -> PyErr {
    let (file, problems, kind): (Option<String>, Problems, &str) = match e {
        InputError::Io { path, message } => (Some(path_text(path)), vec![(None, message.clone())], "io"),
        InputError::Parse { path, message } => {
            (Some(path_text(path)), vec![(None, message.clone())], "parse")
        }
        InputError::Schema { path, field, message } => {
            (Some(path_text(path)), vec![(Some(field.clone()), message.clone())], "schema")
        }
        InputError::Override { path, item, message } => {
            let key = item.split_once('=').map(|(k, _)| k.trim().to_string()).filter(|k| !k.is_empty());
            (Some(path_text(path)), vec![(key, format!("--set {item}: {message}"))], "override")
        }
        InputError::Invalid { path, problems } => (
            Some(path_text(path)),
            problems.iter().map(|p| (Some(p.field.clone()), p.message.clone())).collect(),
            "invalid",
        ),
        InputError::Usage(message) => (None, vec![(None, message.clone())], "usage"),
    };
    match (e.to_string(), file, problems, kind).into_pyobject(py) {
        Ok(args) => raise(py, "ScenarioError", args),
        Err(err) => err,
    }
}

/// `RunError(message, step, time)`: a run that started and could not go on.
pub fn run_error(py: Python<'_>, e: &RunError) -> PyErr {
    let (step, time) = match e {
        RunError::Unstable { step, time, .. }
        | RunError::LeftGel { step, time, .. }
        | RunError::Unphysical { step, time, .. } => (Some(*step), Some(*time)),
        _ => (None, None),
    };
    match (e.to_string(), step, time).into_pyobject(py) {
        Ok(args) => raise(py, "RunError", args),
        Err(err) => err,
    }
}

/// `AnalysisError(message, file)`: a run folder that cannot be analysed.
pub fn analysis_error(py: Python<'_>, e: &AnalysisError) -> PyErr {
    match (e.to_string(), path_text(&e.path)).into_pyobject(py) {
        Ok(args) => raise(py, "AnalysisError", args),
        Err(err) => err,
    }
}

/// A `ScenarioError` of one field, made here (a dict that is no scenario).
pub fn field_error(py: Python<'_>, file: &str, field: &str, message: &str) -> PyErr {
    let text = format!("{file}: field `{field}`: {message}");
    let problems = vec![(Some(field.to_string()), message.to_string())];
    match (text, Some(file.to_string()), problems, "schema").into_pyobject(py) {
        Ok(args) => raise(py, "ScenarioError", args),
        Err(err) => err,
    }
}
