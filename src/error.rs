//! Errors: bad input (exit code 2) and failed runs (exit code 1).

use std::path::PathBuf;
use thiserror::Error;

/// A scenario or command line the program refuses before running anything.
#[derive(Debug, Error)]
pub enum InputError {
    #[error("{}: cannot read: {message}", path.display())]
    Io { path: PathBuf, message: String },
    #[error("{}: not valid TOML: {message}", path.display())]
    Parse { path: PathBuf, message: String },
    #[error("{}: field `{field}`: {message}", path.display())]
    Schema { path: PathBuf, field: String, message: String },
    #[error("{}: --set {item}: {message}", path.display())]
    Override { path: PathBuf, item: String, message: String },
    #[error("{}: {}", path.display(), format_problems(problems))]
    Invalid { path: PathBuf, problems: Vec<Problem> },
    #[error("{0}")]
    Usage(String),
}

/// One invalid field: its dotted name, what it holds and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub field: String,
    pub message: String,
}

fn format_problems(problems: &[Problem]) -> String {
    let lines: Vec<String> = problems.iter().map(|p| format!("field `{}`: {}", p.field, p.message)).collect();
    if lines.len() == 1 {
        lines[0].clone()
    } else {
        format!("{} problems:\n  {}", lines.len(), lines.join("\n  "))
    }
}

/// A run that started and could not go on.
#[derive(Debug, Error)]
pub enum RunError {
    #[error("unstable at step {step} (t = {time}): {particle} after the `{term}` stage{detail}")]
    Unstable { step: u64, time: f64, particle: String, term: String, detail: String },
    #[error(
        "cylinder {cylinder} left the gel at step {step} (t = {time}): centre at ({x:.3}, {y:.3}), the gel \
         spans {lo:.3} <= x <= {hi:.3}; nothing holds a cylinder past a side wall (use a wider gel, \
         periodic walls, or static friction)"
    )]
    LeftGel { step: u64, time: f64, cylinder: usize, x: f64, y: f64, lo: f64, hi: f64 },
    #[error("cannot write output: {0}")]
    Output(#[from] std::io::Error),
    #[error("{0}")]
    Csv(#[from] csv::Error),
    /// An observer stopped the run (the Python front: an exception in a callback, or Ctrl-C).
    #[error("stopped: {0}")]
    Stopped(String),
}
