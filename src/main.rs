//! The `cheerios` command line: `run`, `resume`, `sweep`, `check`, `analyze`, `render`, `relax`, `reproduce`, `units`.

mod cli;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

use cli::{OutputArgs, ScenarioArgs};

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
        #[command(flatten)]
        output: OutputArgs,
        /// No progress bar and no summary
        #[arg(long, short)]
        quiet: bool,
    },
    /// Continue a run stopped by Ctrl-C, SIGTERM or a kill from its last checkpoint, into the
    /// same folder (its files end as the uninterrupted run's)
    Resume {
        /// The run folder (it must hold checkpoint.bin)
        run_dir: PathBuf,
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
    /// Measure a run folder: profile fit, depths, coalescence law, clusters; writes analysis.json and figures
    Analyze {
        /// The run folder
        run_dir: PathBuf,
        /// Single-cylinder run folder on the same gel giving Lc and A for a many-cylinder run
        /// (default: settle a lone cylinder in-process); for a 3D run, a lone sphere's run on
        /// the same slab (two spheres) or a lone rod's from one rod's start (two rods)
        #[arg(long)]
        reference: Option<PathBuf>,
        #[arg(long, short)]
        quiet: bool,
    },
    /// Find the loaded static equilibrium by FIRE energy minimisation; writes a one-frame run folder
    Relax {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// --out defaults to runs/<name>-relaxed/
        #[command(flatten)]
        output: OutputArgs,
        /// Converged when every free force component is below this [default: 1e-7]
        #[arg(long, allow_negative_numbers = true)]
        tolerance: Option<f64>,
        /// ...or after this many FIRE steps [default: 500000]
        #[arg(long, allow_negative_numbers = true)]
        max_steps: Option<u64>,
        #[arg(long, short)]
        quiet: bool,
    },
    /// Regenerate every simulated result of the paper and write REPORT.md
    Reproduce {
        /// A reduced version (sensitivity pairs at gap 4) that takes a few minutes
        #[arg(long)]
        quick: bool,
        /// Report folder
        #[arg(long, default_value = "report")]
        out: PathBuf,
        /// Replace an existing report folder
        #[arg(long)]
        force: bool,
        /// Folder holding single.toml, pair.toml, five.toml, complete.toml and arrested.toml
        #[arg(long, default_value = "scenarios")]
        scenarios: PathBuf,
    },
    /// Time the whole coupled step on gels of several sizes, structured kernel against the generic baseline
    Bench(cli::bench::BenchArgs),
    /// A physical gel and rods (SI) in the model's units: K, H, R, rho and the scales back
    Units(cli::units::UnitsArgs),
    /// Draw a run from its frames.xyz: a snapshot of the last frame, or a movie with --gif. A 3D
    /// run folder is drawn from surface.csv and bodies.csv: the top view of its height field
    /// (snapshot.png/.svg) and the cross-section through body --body (section.png/.svg), or a
    /// movie of the top view with --gif
    Render {
        /// The run folder (2D: it must hold frames.xyz, run with --set output.frames=true)
        run_dir: PathBuf,
        /// Write an animated GIF here
        #[arg(long)]
        gif: Option<PathBuf>,
        /// At most this many frames in the movie (evenly spaced)
        #[arg(long, default_value_t = 200, allow_negative_numbers = true)]
        max_frames: usize,
        /// 3D runs: the body (its index, bodies.csv's id column) the cross-section goes through,
        /// along x at its z [default: 0]; not with --gif
        #[arg(long, value_name = "K")]
        body: Option<usize>,
        /// Replace the --gif file if it exists
        #[arg(long)]
        force: bool,
        #[arg(long, short)]
        quiet: bool,
    },
}

fn main() -> ExitCode {
    cli::signals::catch_file_size_signal();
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
        Command::Run { scenario, output, quiet } => {
            cli::run::run_command(&scenario, output.out, output.force, quiet)
        }
        Command::Analyze { run_dir, reference, quiet } => {
            cli::analyze::analyze_command(&run_dir, reference, quiet)
        }
        Command::Relax { scenario, output, tolerance, max_steps, quiet } => {
            cli::relax::relax_command(&scenario, output.out, output.force, tolerance, max_steps, quiet)
        }
        Command::Reproduce { quick, out, force, scenarios } => {
            cli::reproduce::reproduce_command(out, quick, force, scenarios)
        }
        Command::Render { run_dir, gif, max_frames, body, force, quiet } => {
            cli::render::render_command(&run_dir, gif, max_frames, body, force, quiet)
        }
        Command::Resume { run_dir, quiet } => cli::resume::resume_command(&run_dir, quiet),
        Command::Sweep(args) => cli::sweep::sweep_command(&args),
        Command::Bench(args) => cli::bench::bench_command(&args),
        Command::Units(args) => cli::units::units_command(&args),
    }
}
