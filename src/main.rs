//! The `cheerios` command line: `run`, `sweep`, `check`.

mod cli;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

use cli::ScenarioArgs;

#[derive(Parser)]
#[command(
    name = "cheerios",
    version,
    about = "Rigid cylinders on a soft bead-network gel: the elastic Cheerios effect"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario and write its run folder
    Run {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Output folder (default runs/<name>/, or runs/<name>-2/, ... when taken)
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace the files of an existing --out folder
        #[arg(long)]
        force: bool,
        /// No progress bar and no summary
        #[arg(long, short)]
        quiet: bool,
    },
    /// Run a scenario over a grid of parameters (parallel, resumable): run folders,
    /// sweep.csv and a phase diagram
    Sweep(cli::sweep::SweepArgs),
    /// Validate a scenario and print it fully resolved
    Check {
        #[command(flatten)]
        scenario: ScenarioArgs,
    },
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { cli::BAD_INPUT } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match cli.command {
        Command::Check { scenario } => cli::run::check(&scenario),
        Command::Run { scenario, out, force, quiet } => cli::run::run_command(&scenario, out, force, quiet),
        Command::Sweep(args) => cli::sweep::sweep_command(&args),
    }
}
