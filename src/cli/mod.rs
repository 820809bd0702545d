//! The command line's subcommands, one file each.

pub mod analyze;
pub mod bench;
pub mod bench_3d;
pub mod bench_sweep;
pub mod relax;
pub mod render;
pub mod reproduce;
pub mod resume;
pub mod run;
pub mod signals;
pub mod slab_print;
pub mod sweep;
pub mod units;

use std::path::PathBuf;

/// Exit codes: 0 success, 1 failed run, 2 bad input.
pub const FAILED: u8 = 1;
pub const BAD_INPUT: u8 = 2;

#[derive(clap::Args)]
pub struct ScenarioArgs {
    /// Scenario file (TOML)
    pub file: PathBuf,
    /// Override a field, e.g. --set gel.stiffness=500 (repeatable)
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Threads of the gel kernel (default: one below 3,000 beads; from there one or every core, whichever the run's steps time faster); the output does not depend on it
    #[arg(long, allow_negative_numbers = true, value_parser = clap::value_parser!(u16).range(1..=256))]
    pub threads: Option<u16>,
}

impl ScenarioArgs {
    /// The scenario's simulation, every build step done, on `--threads` kernel threads.
    pub fn simulation(
        &self,
        s: &cheerios::scenario::Scenario,
    ) -> Result<cheerios::pipeline::Simulation, cheerios::error::InputError> {
        s.simulation_on(self.threads.map(usize::from))
    }
}

/// Where a command writes its run folder.
#[derive(clap::Args)]
pub struct OutputArgs {
    /// Output folder (default runs/<name>/, or runs/<name>-2/, ... when taken)
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace the files of an existing --out folder
    #[arg(long)]
    pub force: bool,
}
