//! `cheerios resume RUN_DIR`: continues a run stopped by a signal or killed, from its last
//! checkpoint (`output::checkpoint`), into the same folder; its files end as the
//! uninterrupted run's would.

use std::path::Path;
use std::process::ExitCode;

use cheerios::ops::{self, RunControl};

pub fn resume_command(dir: &Path, quiet: bool) -> ExitCode {
    let control = RunControl { stop: Some(super::signals::install()), threads: None };
    let (scenario, mut sim, folder) = match ops::prepare_resume(dir, &control) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(e.exit_code());
        }
    };
    if !quiet {
        eprintln!("resuming {} at step {} (t = {})", dir.display(), sim.step_count(), sim.time());
    }
    super::run::run_in(&scenario, &mut sim, &folder, &control, true, quiet)
}
