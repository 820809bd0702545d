//! `cheerios sweep`: every combination of the `--grid` axes, one run folder each, in
//! parallel; then sweep.csv and the phase diagram (or line plot) in the sweep folder.

use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use super::{ScenarioArgs, BAD_INPUT, FAILED};
use cheerios::sweep::{self, Axis, Monitor, Row};
use cheerios::Scenario;

#[derive(clap::Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// A swept key: KEY=START:STOP:STEP (inclusive) or KEY=V1,V2,... (repeatable; the first
    /// axis varies slowest)
    #[arg(long = "grid", value_name = "KEY=VALUES", required = true)]
    pub grid: Vec<String>,
    /// Runs at the same time (one per thread; the results do not depend on it)
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Sweep folder (default sweeps/<name>/); an existing one is resumed
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar
    #[arg(long, short)]
    pub quiet: bool,
}

struct Bar(ProgressBar);

impl Monitor for Bar {
    fn steps(&self, steps: u64) {
        self.0.inc(steps);
    }
    fn point_done(&self, row: &Row, skipped: bool) {
        let what = if skipped { "kept" } else { row.status.as_str() };
        self.0.println(format!("  {} {what} {}", row.folder, row.outcome));
    }
}

pub fn sweep_command(args: &SweepArgs) -> ExitCode {
    let bad = |message: String| {
        eprintln!("error: {message}");
        ExitCode::from(BAD_INPUT)
    };
    if args.jobs == 0 {
        return bad("--jobs must be at least 1".into());
    }
    let axes: Vec<Axis> = match args.grid.iter().map(|g| Axis::parse(g)).collect() {
        Ok(a) => a,
        Err(e) => return bad(e),
    };
    let base = match Scenario::load(&args.scenario.file, &args.scenario.set) {
        Ok(s) => s,
        Err(e) => return bad(e.to_string()),
    };
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("sweeps").join(&base.name));
    let points = match sweep::points(&args.scenario.file, &args.scenario.set, &axes, &out) {
        Ok(p) => p,
        Err(e) => return bad(e.to_string()),
    };
    if let Err(e) = std::fs::create_dir_all(&out) {
        return bad(format!("cannot create {}: {e}", out.display()));
    }
    let pending: u64 = points.iter().filter(|p| !sweep::is_done(p)).map(sweep::planned_steps).sum();
    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(pending) };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {percent}% of steps  ETA {eta}",
        )
        .expect("a valid template"),
    );
    let started = Instant::now();
    let result = sweep::run(&points, args.jobs, &Bar(bar.clone()));
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let (rows, tally) = match result {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(FAILED);
        }
    };
    let csv = out.join("sweep.csv");
    if let Err(e) = sweep::write_csv(&csv, &axes, &rows) {
        eprintln!("error: {e}");
        return ExitCode::from(FAILED);
    }
    let keys: Vec<&str> = axes.iter().map(|a| a.short()).collect();
    let png = out.join("sweep.png");
    let plotted = sweep::plot::draw(&png, &format!("{}: {}", base.name, keys.join(" x ")), &axes, &rows);
    let counts: Vec<String> = sweep::outcome_counts(&rows).iter().map(|(k, n)| format!("{k} {n}")).collect();
    println!("cheerios {} · sweep of {} over {}", cheerios::VERSION, base.name, keys.join(" x "));
    println!(
        "  points     {} ({} run, {} kept from before, {} failed)",
        rows.len(),
        tally.ran,
        tally.skipped,
        tally.failed
    );
    println!("  outcomes   {}", counts.join(", "));
    println!("  wall       {wall:.2} s with --jobs {}", args.jobs);
    println!("  table      {}", csv.display());
    match plotted {
        Ok(true) => println!("  figure     {}", png.display()),
        Ok(false) => println!("  figure     none (a figure needs one or two axes)"),
        Err(e) => eprintln!("error: cannot draw the figure: {e}"),
    }
    if tally.failed > 0 {
        eprintln!(
            "error: {} run(s) failed; their summary.json says why (sweep.csv, column error)",
            tally.failed
        );
        return ExitCode::from(FAILED);
    }
    ExitCode::SUCCESS
}
