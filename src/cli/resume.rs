//! `cheerios resume RUN_DIR`: continues a run stopped by a signal or killed, from its last
//! checkpoint (`io::checkpoint`), into the same folder; its files end as the uninterrupted
//! run's would. An interrupted `relax` folder continues its minimisation the same way.

use std::path::Path;
use std::process::ExitCode;

use cheerios::dynamics::Dim3;
use cheerios::ops::{self, RunControl};

pub fn resume_command(dir: &Path, quiet: bool) -> ExitCode {
    let control = RunControl { stop: Some(super::signals::install()), threads: None };
    if let Ok(true) = ops::folder_is_3d(dir) {
        return match ops::prepare_resume_of::<Dim3>(dir, &control) {
            Ok(ops::Prepared { scenario, mut sim, folder, .. }) => {
                if !quiet {
                    eprintln!("resuming {} at step {} (t = {})", dir.display(), sim.step_count(), sim.time());
                }
                super::run::run_in(&scenario, &mut sim, &folder, &control, true, quiet)
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(e.exit_code())
            }
        };
    }
    let ops::Prepared { scenario, mut sim, folder, relax } = match ops::prepare_resume(dir, &control) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(e.exit_code());
        }
    };
    if let Some(progress) = relax {
        if !quiet {
            eprintln!("resuming the relaxation of {} at FIRE step {}", dir.display(), progress.steps);
        }
        let result = ops::continue_relax(&scenario, &mut sim, &folder, control.stop.as_ref(), progress);
        return super::relax::relax_ended(&scenario.name, result, &folder.dir, quiet);
    }
    if !quiet {
        eprintln!("resuming {} at step {} (t = {})", dir.display(), sim.step_count(), sim.time());
    }
    super::run::run_in(&scenario, &mut sim, &folder, &control, true, quiet)
}
