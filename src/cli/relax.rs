//! `cheerios relax FILE`: the loaded static equilibrium by FIRE energy minimisation, written
//! as a one-frame run folder (the files of `run`; summary.json holds the FIRE report).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::{ScenarioArgs, BAD_INPUT, FAILED};
use cheerios::io::RunFolder;
use cheerios::ops::{interrupted_message, relax_into_until};
use cheerios::relax::{RelaxOptions, RelaxReport};
use cheerios::scenario::default_run_dir;
use cheerios::{RunError, Scenario};

pub fn relax_command(
    args: &ScenarioArgs,
    out: Option<PathBuf>,
    force: bool,
    tolerance: Option<f64>,
    max_steps: Option<u64>,
    quiet: bool,
) -> ExitCode {
    let loaded = Scenario::load(&args.file, &args.set).and_then(|s| args.simulation(&s).map(|sim| (s, sim)));
    let (s, mut sim) = match loaded {
        Ok(v) => v,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    let options = match RelaxOptions::given(tolerance, max_steps) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: --tolerance: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    let dir = out.unwrap_or_else(|| default_run_dir(&format!("{}-relaxed", s.name)));
    let folder = match RunFolder::create(&dir, force) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    let stop = super::signals::install();
    let result = relax_into_until(&s, &mut sim, options, Some(&folder), Some(&stop));
    relax_ended(&s.name, result, &folder.dir, quiet)
}

/// What `relax` (and `resume` of an interrupted relaxation) says and exits with.
pub fn relax_ended(name: &str, result: Result<RelaxReport, RunError>, dir: &Path, quiet: bool) -> ExitCode {
    let report = match result {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: relaxation failed: {e}");
            return ExitCode::from(FAILED);
        }
    };
    if let Some(signal) = report.interrupted_by {
        eprintln!("{} ({})", interrupted_message(signal, report.steps), dir.display());
        return ExitCode::from(128u8.saturating_add(signal as u8));
    }
    if !quiet {
        print_report(name, &report, dir);
    }
    if report.converged {
        ExitCode::SUCCESS
    } else {
        eprintln!("error: not converged after {} steps (raise --max-steps or --tolerance)", report.steps);
        ExitCode::from(FAILED)
    }
}

fn print_report(name: &str, report: &RelaxReport, dir: &Path) {
    println!("cheerios {} · {name} (FIRE relaxation)", cheerios::VERSION);
    println!(
        "  {} in {} steps, largest free force {:.3e} (tolerance {:.1e}), energy {:.6}",
        if report.converged { "converged" } else { "NOT converged" },
        report.steps,
        report.residual_force,
        report.force_tolerance,
        report.energy
    );
    println!("  wall {:.2} s; output {}", report.wall_seconds, dir.display());
}
