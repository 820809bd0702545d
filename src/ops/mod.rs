//! Operations: what the fronts (the command line, Python, sweeps, the report) ask of the
//! library, one function each, with every policy of a run in one place: running a scenario
//! into a run folder (`run`: the folder's writers, the run, the lone-cylinder law of an
//! undecided many-cylinder run, `summary.json`), resuming one from its checkpoint (`resume`),
//! reusing or resuming a study's run when a reproduction is continued (`continuing`), a run's
//! results in SI units (`si`), and writing a relaxed state as a run folder (`relax`).

mod continuing;
mod relax;
mod resume;
mod run;
mod si;

pub use continuing::{run_or_continue, Continued};
pub use relax::{continue_relax, interrupted_message, relax_into, relax_into_until, write_relaxed};
pub use resume::{folder_is_3d, prepare_resume, prepare_resume_of, resume_run, resume_run_of, Prepared};
pub use run::{continue_run, execute, FolderRun, RunControl};
pub use si::{summary_si, SUMMARY_SI_FILE};
