//! `cheerios reproduce [--quick] --out report/`: regenerates every simulated result of the
//! paper in-process and writes REPORT.md, sensitivity.json and reproduction.json (the work is
//! in `cheerios::report`).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use super::{BAD_INPUT, FAILED};
use cheerios::report::studies::reproduce;
use cheerios::report::{write_report, ReproduceOptions};

pub fn reproduce_command(out: PathBuf, quick: bool, force: bool, scenarios: PathBuf) -> ExitCode {
    if out.exists() && !force {
        eprintln!("error: {} exists; pass --force to regenerate it", out.display());
        return ExitCode::from(BAD_INPUT);
    }
    for f in cheerios::report::SCENARIOS {
        if !scenarios.join(f).is_file() {
            eprintln!(
                "error: {}: missing (run from the repository root or pass --scenarios)",
                scenarios.join(f).display()
            );
            return ExitCode::from(BAD_INPUT);
        }
    }
    let opts = ReproduceOptions { out: out.clone(), quick, scenarios };
    let started = Instant::now();
    let mut log = |what: &str| eprintln!("[{:7.1} s] {what}", started.elapsed().as_secs_f64());
    let r = match reproduce(&opts, &mut log) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(FAILED);
        }
    };
    let path = match write_report(&r, &out) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot write the report: {e}");
            return ExitCode::from(FAILED);
        }
    };
    println!("wrote {} ({:.0} s)", path.display(), r.wall_seconds);
    ExitCode::SUCCESS
}
