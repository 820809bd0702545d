//! Errors: bad input (exit code 2) and failed runs (exit code 1).

use std::path::PathBuf;
use thiserror::Error;

/// A scenario or command line the program refuses before running anything.
#[derive(Debug, Error)]
pub enum InputError {
    /// The scenario file cannot be read.
    #[error("{}: cannot read: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's reason.
        message: String,
    },
    /// The file is not valid TOML.
    #[error("{}: not valid TOML: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// A field has the wrong type, or is unknown.
    #[error("{}: field `{field}`: {message}", path.display())]
    Schema {
        /// The file.
        path: PathBuf,
        /// The field's dotted name.
        field: String,
        /// What was expected.
        message: String,
    },
    /// A `--set KEY=VALUE` override cannot be applied.
    #[error("{}: --set {item}: {message}", path.display())]
    Override {
        /// The scenario file the override applies to.
        path: PathBuf,
        /// The override as given.
        item: String,
        /// Why it cannot be applied.
        message: String,
    },
    /// Fields with invalid values (ranges, geometry, the time-step bound): every problem found.
    #[error("{}: {}", path.display(), format_problems(problems))]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Each invalid field.
        problems: Vec<Problem>,
    },
    /// A bad command line (a sweep grid with too many points).
    #[error("{0}")]
    Usage(String),
}

/// One invalid field: its dotted name, what it holds and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Dotted field name, e.g. `gel.stiffness` or `cylinders.list[2].x`.
    pub field: String,
    /// What is wrong and what was expected.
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
    /// A value went non-finite or a bead ran away: the integration is unstable.
    #[error("unstable at step {step} (t = {time}): {particle} after the `{term}` stage{detail}")]
    Unstable {
        /// The step at which it was found.
        step: u64,
        /// Simulated time of that step.
        time: f64,
        /// The bead or cylinder at fault, with its position when known.
        particle: String,
        /// The stage or force term after which it was found.
        term: String,
        /// More about it, and what to try (starts with its own separator).
        detail: String,
    },
    /// A cylinder's centre left the gel (past a side wall of a non-periodic gel, or below the
    /// dish).
    #[error(
        "cylinder {cylinder} left the gel at step {step} (t = {time}): centre at ({x:.3}, {y:.3}), the gel \
         spans {lo:.3} <= x <= {hi:.3}; nothing holds a cylinder past a side wall (use a wider gel, \
         periodic walls, or static friction)"
    )]
    LeftGel {
        /// The step at which it was found.
        step: u64,
        /// Simulated time of that step.
        time: f64,
        /// The cylinder's id.
        cylinder: usize,
        /// Its centre's x.
        x: f64,
        /// Its centre's y.
        y: f64,
        /// Smallest x of a bead.
        lo: f64,
        /// Largest x of a bead.
        hi: f64,
    },
    /// A 3D body's centre left the slab along z (past a wall in z).
    #[error(
        "body {body} left the gel at step {step} (t = {time}): centre at z = {z:.3}, y = {y:.3}, the slab \
         spans {lo:.3} <= z <= {hi:.3}; nothing holds a body past a side wall (use a longer slab, \
         periodic walls in z, or static friction)"
    )]
    LeftSlab {
        /// The step at which it was found.
        step: u64,
        /// Simulated time of that step.
        time: f64,
        /// The body's id.
        body: usize,
        /// Its centre's z.
        z: f64,
        /// Its centre's y.
        y: f64,
        /// Smallest z of a bead.
        lo: f64,
        /// Largest z of a bead.
        hi: f64,
    },
    /// The state is finite but no longer a gel holding cylinders (`compute::sanity`): beads
    /// through the pinned bottom row, a cylinder sunk to it.
    #[error("not physical at step {step} (t = {time}): {detail} [{quantity}]")]
    Unphysical {
        /// The step at which it was found.
        step: u64,
        /// Simulated time of that step.
        time: f64,
        /// The scenario quantity most likely at fault (`gel.gravity`, `cylinders.weight`).
        quantity: String,
        /// What was found and what to change.
        detail: String,
    },
    /// A file of the run folder cannot be written.
    #[error("cannot write output: {0}")]
    Output(#[from] std::io::Error),
    /// A CSV file of the run folder cannot be written.
    #[error("{0}")]
    Csv(#[from] csv::Error),
    /// An observer stopped the run (the Python front: an exception in a callback, or Ctrl-C).
    #[error("stopped: {0}")]
    Stopped(String),
    /// A file of the run folder could not be written (a full disk, a file size limit, a
    /// read-only folder): the system's reason, as it says it. The row files are cut back to
    /// their last whole row (the message says so), the files written atomically keep their
    /// previous version (or stay absent).
    #[error("cannot write {}: {message}{}", file.display(), read_only_hint(message))]
    Write {
        /// The file.
        file: PathBuf,
        /// The system's reason.
        message: String,
    },
    /// A signal (SIGINT, SIGTERM) asked the run to stop: it finished its step and wrote a
    /// checkpoint (`cheerios resume` continues it).
    #[error(
        "interrupted by {} at step {step} (t = {time}); checkpoint written to {}: continue with \
         `cheerios resume {}`",
        signal_name(*signal), checkpoint.display(), checkpoint.parent().unwrap_or(checkpoint).display()
    )]
    Interrupted {
        /// The signal's number (2 SIGINT, 15 SIGTERM).
        signal: i32,
        /// The step reached.
        step: u64,
        /// Simulated time of that step.
        time: f64,
        /// The checkpoint written.
        checkpoint: PathBuf,
    },
    /// A run folder cannot be resumed (no checkpoint, a damaged one, files shorter than it
    /// records, a scenario changed since): nothing was run.
    #[error("{}: cannot resume: {message}", path.display())]
    Resume {
        /// The file at fault.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Exit status of bad input (the scenario, the command line, a run folder that cannot be resumed).
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit status of a run that started and failed.
pub const EXIT_FAILED: u8 = 1;

impl RunError {
    /// The process exit status this error gives: 128 + the signal for an interrupted run (130
    /// SIGINT, 143 SIGTERM, the shells' convention), 2 for a run folder that cannot be resumed,
    /// 1 for a run that failed.
    pub fn exit_code(&self) -> u8 {
        match self {
            RunError::Interrupted { signal, .. } => 128u8.saturating_add(*signal as u8),
            RunError::Resume { .. } => EXIT_BAD_INPUT,
            _ => EXIT_FAILED,
        }
    }
}

impl InputError {
    /// The process exit status this error gives: always 2 (nothing was run).
    pub fn exit_code(&self) -> u8 {
        EXIT_BAD_INPUT
    }
}

/// What a permission error means for a run folder (EACCES, EROFS: the system's words say
/// "permission", not why).
fn read_only_hint(message: &str) -> &'static str {
    if message.contains("(os error 13)") || message.contains("(os error 30)") {
        " (the folder is read-only, or not writable by this user)"
    } else {
        ""
    }
}

/// The usual name of a signal number.
pub fn signal_name(signal: i32) -> String {
    match signal {
        2 => "SIGINT".into(),
        15 => "SIGTERM".into(),
        1 => "SIGHUP".into(),
        n => format!("signal {n}"),
    }
}
