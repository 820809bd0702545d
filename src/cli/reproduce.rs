//! `cheerios reproduce [--quick] --out report/`: regenerates every simulated result of the
//! paper in-process and writes REPORT.md, sensitivity.json and reproduction.json (the work is
//! in `cheerios::report`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use super::{BAD_INPUT, FAILED};
use cheerios::report::studies::reproduce;
use cheerios::report::{write_report, ReproduceOptions};

/// The file an interrupted reproduction leaves in its folder (the build's numerics identity):
/// the same command continues it (finished runs reused, the interrupted one resumed).
const INTERRUPTED: &str = ".interrupted";

pub fn reproduce_command(out: PathBuf, quick: bool, force: bool, scenarios: PathBuf) -> ExitCode {
    let marker = out.join(INTERRUPTED);
    let resume = !force && std::fs::read_to_string(&marker).is_ok_and(|m| m == cheerios::NUMERICS);
    if out.exists() && !force && !resume {
        eprintln!("error: {} exists; pass --force to regenerate it", out.display());
        return ExitCode::from(BAD_INPUT);
    }
    if resume {
        eprintln!("continuing the interrupted reproduction in {}", out.display());
    }
    for f in cheerios::report::SCENARIOS.iter().chain(&cheerios::report::three_d::SCENARIOS_3D) {
        if !scenarios.join(f).is_file() {
            eprintln!(
                "error: {}: missing (run from the repository root or pass --scenarios)",
                scenarios.join(f).display()
            );
            return ExitCode::from(BAD_INPUT);
        }
    }
    let stop = super::signals::install();
    let opts = ReproduceOptions { out: out.clone(), quick, scenarios, stop: Some(stop.clone()), resume };
    let started = Instant::now();
    let mut log = |what: &str| eprintln!("[{:7.1} s] {what}", started.elapsed().as_secs_f64());
    let r = match reproduce(&opts, &mut log) {
        Ok(r) => r,
        Err(e) => match stop.requested() {
            Some(signal) => return interrupted(&out, &e, signal),
            None => {
                eprintln!("error: {e}");
                return ExitCode::from(FAILED);
            }
        },
    };
    let path = match write_report(&r, &out) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot write the report: {e}");
            return ExitCode::from(FAILED);
        }
    };
    let _ = std::fs::remove_file(&marker);
    println!("wrote {} ({:.0} s)", path.display(), r.wall_seconds);
    ExitCode::SUCCESS
}

/// A signal stopped the reproduction: the marker that lets the same command continue it,
/// the message, and 128 + the signal.
fn interrupted(out: &Path, error: &str, signal: i32) -> ExitCode {
    let marker = out.join(INTERRUPTED);
    if let Err(e) = cheerios::io::atomic::write_bytes_atomically(&marker, cheerios::NUMERICS.as_bytes()) {
        eprintln!("error: {}: {e}", marker.display());
    }
    eprintln!(
        "{error}\nreproduction interrupted: the finished runs in {} are kept and the one running has a \
         checkpoint; run the same command again (without --force) to continue",
        out.join("runs").display()
    );
    ExitCode::from(128u8.saturating_add(signal as u8))
}
