//! `cheerios sweep`: a sweep as a plan on disk (docs/cluster.md). `FILE --grid ... --out DIR`
//! plans, runs every point on this machine and collects; `--plan` only plans; `--point K DIR`
//! runs one point; `--collect DIR` writes sweep.csv and the figure; `--slurm DIR` writes
//! (and with `--submit` submits) the Slurm array job and its collect job.

use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use super::{BAD_INPUT, FAILED};
use cheerios::sweep::collect::{collect, Collected};
use cheerios::sweep::plan::{plan, Plan, Planned, Written};
use cheerios::sweep::point::{run_point, Done, State};
use cheerios::sweep::{self, slurm, Axis, Holder, Monitor, Point, Row, SweepError};

/// Exit code of `--collect` (and of an in-process sweep) while some points have no result:
/// a dependent job or a shell loop can wait on it.
pub const INCOMPLETE: u8 = 3;

/// Slurm's default `MaxArraySize`: array indices above this minus one are refused unless the
/// cluster raised it.
const SLURM_DEFAULT_MAX_ARRAY_SIZE: usize = 1001;

#[derive(clap::Args)]
pub struct SweepArgs {
    /// Scenario file (TOML) to plan a sweep of
    #[arg(required_unless_present_any = ["point", "collect", "slurm"])]
    pub file: Option<PathBuf>,
    /// Override a field, e.g. --set gel.stiffness=500 (repeatable)
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// A swept key: KEY=START:STOP:STEP (inclusive) or KEY=V1,V2,... (repeatable, one per key;
    /// the first axis varies slowest)
    #[arg(long = "grid", value_name = "KEY=VALUES", required_unless_present_any = ["point", "collect", "slurm"])]
    pub grid: Vec<String>,
    /// Runs at the same time (default: one per core, at most one per point; the results do
    /// not depend on it; at most 4 x the cores)
    #[arg(long, allow_negative_numbers = true)]
    pub jobs: Option<usize>,
    /// Gel kernel threads of each point (default: the cores shared among the jobs, or the
    /// engine's choice for a point run alone; the results do not depend on it)
    #[arg(long, allow_negative_numbers = true)]
    pub threads: Option<usize>,
    /// Sweep folder (default sweeps/<name>/); the same sweep in it is resumed
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Only write the plan (plan.json, plan/, manifest.tsv) into the sweep folder; run nothing
    #[arg(long, conflicts_with_all = ["point", "collect", "slurm"])]
    pub plan: bool,
    /// Replace a different sweep planned in the same folder (its points' folders are removed)
    #[arg(long)]
    pub force: bool,
    /// Run point K of the sweep planned in DIR (a finished point exits 0 at once)
    #[arg(long, num_args = 2, value_names = ["K", "DIR"], conflicts_with_all = ["file", "collect", "slurm"])]
    pub point: Option<Vec<String>>,
    /// Write DIR/sweep.csv and the figure from the finished points; exit 3 while any is missing
    #[arg(long, value_name = "DIR", conflicts_with_all = ["file", "slurm"])]
    pub collect: Option<PathBuf>,
    /// Write DIR/sweep.sbatch (the array job) and DIR/collect.sbatch (its collect job)
    #[arg(long, value_name = "DIR", conflicts_with = "file")]
    pub slurm: Option<PathBuf>,
    /// An #SBATCH option of both jobs, as sbatch takes it: --slurm-option time=01:00:00
    /// (repeatable)
    #[arg(long = "slurm-option", value_name = "KEY=VALUE", requires = "slurm")]
    pub slurm_option: Vec<String>,
    /// At most M array tasks at once (--array=0-N%M)
    #[arg(long, value_name = "M", requires = "slurm")]
    pub throttle: Option<usize>,
    /// Submit the two jobs with sbatch and print their ids
    #[arg(long, requires = "slurm")]
    pub submit: bool,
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
    fn point_busy(&self, folder: &str, holder: Option<&Holder>) {
        let who = holder.map(|h| h.to_string()).unwrap_or_else(|| "another process".into());
        self.0.println(format!("  {folder} left to {who}, which holds its lock"));
    }
    fn took_over(&self, folder: &str, why: &str) {
        self.0.println(format!("  {folder}: took over its lock: {why}"));
    }
}

/// `--point`'s messages: only the lock taken over (the rest is its one line of output).
struct PointNotes;

impl Monitor for PointNotes {
    fn took_over(&self, folder: &str, why: &str) {
        eprintln!("note: {folder}: took over its lock: {why}");
    }
}

fn fail(e: SweepError) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(e.exit_code())
}

fn bad(message: String) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::from(BAD_INPUT)
}

pub fn sweep_command(args: &SweepArgs) -> ExitCode {
    if let Some(t) = args.threads {
        if !(1..=256).contains(&t) {
            return bad(format!("--threads {t}: expected 1 to 256 kernel threads per point"));
        }
        sweep::point::set_kernel_threads(Some(t));
    }
    if let Some(point) = &args.point {
        return point_command(&point[0], Path::new(&point[1]));
    }
    if let Some(dir) = &args.collect {
        return collect_command(dir, true);
    }
    if let Some(dir) = &args.slurm {
        return slurm_command(args, dir);
    }
    if let Some(Err(e)) = args.jobs.map(sweep::check_jobs) {
        return bad(e);
    }
    let axes: Vec<Axis> = match args.grid.iter().map(|g| Axis::parse(g)).collect() {
        Ok(a) => a,
        Err(e) => return bad(e),
    };
    let file = args.file.as_deref().expect("clap requires FILE without --point/--collect/--slurm");
    // The plan's points are built from the file's text with `--out`'s default resolved
    // first, so the name comes from the scenario.
    let name = match cheerios::Scenario::load(file, &args.set) {
        Ok(s) => s.name,
        Err(e) => return bad(e.to_string()),
    };
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("sweeps").join(&name));
    let planned = match plan(file, &args.set, &axes, &out) {
        Ok(p) => p,
        Err(e) => return bad(e.to_string()),
    };
    if let Err(e) = std::fs::create_dir_all(&out) {
        return bad(format!("cannot create {}: {e}", out.display()));
    }
    let written = match planned.write(&out, args.force) {
        Ok(w) => w,
        Err(e) => return fail(e),
    };
    if args.plan {
        return report_plan(&planned, &written, &out);
    }
    if let Written::Replaced(n) = written {
        eprintln!(
            "note: --force replaced a different sweep in {} ({n} point folders removed)",
            out.display()
        );
    }
    run_in_process(args, &name, &axes, planned.points, &out)
}

/// What `--plan` wrote, and how to run it.
fn report_plan(planned: &Planned, written: &Written, out: &Path) -> ExitCode {
    let what = match written {
        Written::New => "planned".to_string(),
        Written::Unchanged => "already planned (unchanged)".to_string(),
        Written::Replaced(n) => format!("planned, replacing a different sweep ({n} point folders removed)"),
    };
    println!(
        "{} points {what} in {} (settings digest {})",
        planned.plan.points,
        out.display(),
        planned.plan.digest
    );
    println!(
        "  run them with `cheerios sweep --point K {}` (K = 0..{}), then `cheerios sweep --collect {}`",
        out.display(),
        planned.plan.points - 1,
        out.display()
    );
    ExitCode::SUCCESS
}

/// Runs the planned `points` on this machine with a progress bar, collects them and reports.
fn run_in_process(args: &SweepArgs, name: &str, axes: &[Axis], points: Vec<Point>, out: &Path) -> ExitCode {
    let pending: u64 = points.iter().filter(|p| !sweep::is_done(p)).map(sweep::planned_steps).sum();
    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(pending) };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {percent}% of steps  ETA {eta}",
        )
        .expect("a valid template"),
    );
    sweep::point::stop_with(super::signals::install());
    let started = Instant::now();
    let jobs = args.jobs.unwrap_or_else(|| sweep::auto_jobs(points.len()));
    let result = sweep::run(&points, jobs, &Bar(bar.clone()));
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let tally = match result {
        Ok((_, tally)) => tally,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(FAILED);
        }
    };
    let collected = match collect(out) {
        Ok(c) => c,
        Err(e) => return fail(e),
    };
    let keys: Vec<&str> = axes.iter().map(|a| a.short()).collect();
    let counts: Vec<String> =
        sweep::outcome_counts(&collected.rows).iter().map(|(k, n)| format!("{k} {n}")).collect();
    println!("cheerios {} · sweep of {name} over {}", cheerios::VERSION, keys.join(" x "));
    let busy =
        if tally.busy > 0 { format!(", {} left to other processes", tally.busy) } else { String::new() };
    println!(
        "  points     {} ({} run, {} kept from before, {} failed{busy})",
        points.len(),
        tally.ran,
        tally.skipped,
        tally.failed
    );
    println!("  outcomes   {}", counts.join(", "));
    println!("  wall       {wall:.2} s with --jobs {jobs}");
    if let Some(signal) = tally.signal {
        eprintln!(
            "interrupted by signal {signal}: {} points stopped with a checkpoint (or before they started); run \
             the same sweep again to resume them",
            tally.interrupted
        );
        return ExitCode::from((128 + signal) as u8);
    }
    report_and_exit(&collected)
}

/// The table, the figure, the missing and failed points, and the exit code (0, 1 when some
/// failed, `INCOMPLETE` while some are missing).
fn report_and_exit(c: &Collected) -> ExitCode {
    println!("  table      {}", c.csv.display());
    match &c.figure {
        Ok(Some(png)) => println!("  figure     {}", png.display()),
        Ok(None) if c.rows.is_empty() => println!("  figure     none (no point has a result yet)"),
        Ok(None) => println!("  figure     none (a figure needs one or two axes)"),
        Err(e) => eprintln!("error: cannot draw the figure: {e}"),
    }
    let failed = c.failed();
    for r in &failed {
        eprintln!("  failed   point {} ({}): {}", r.index, r.folder, r.error.as_deref().unwrap_or(""));
    }
    for m in &c.missing {
        eprintln!("  missing  point {} ({}): {}", m.index, m.folder, m.why);
    }
    if !c.missing.is_empty() {
        eprintln!(
            "error: {} of {} points have no result yet; run them with --point, then collect again",
            c.missing.len(),
            c.plan.points
        );
        return ExitCode::from(INCOMPLETE);
    }
    if !failed.is_empty() {
        eprintln!(
            "error: {} run(s) failed; their summary.json says why (sweep.csv, column error)",
            failed.len()
        );
        return ExitCode::from(FAILED);
    }
    ExitCode::SUCCESS
}

fn point_command(k: &str, dir: &Path) -> ExitCode {
    let Ok(k) = k.parse::<usize>() else {
        return bad(format!(
            "--point {k}: K is a point index (0, 1, ...), see {}/manifest.tsv",
            dir.display()
        ));
    };
    let point = match Plan::read(dir).and_then(|plan| plan.point(dir, k)) {
        Ok(p) => p,
        Err(e) => return bad(e.to_string()),
    };
    sweep::point::stop_with(super::signals::install());
    let started = Instant::now();
    let done = match run_point(&point, &PointNotes) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("error: point {k} ({}): {e}", point.dir.display());
            return ExitCode::from(FAILED);
        }
    };
    let wall = started.elapsed().as_secs_f64();
    match done {
        Done::Kept => println!("point {k} ({}): finished already", point.folder()),
        Done::Busy(holder) => {
            let who = holder.map(|h| h.to_string()).unwrap_or_else(|| "another process".into());
            println!("point {k} ({}): left to {who}, which holds its lock", point.folder());
        }
        Done::Ran(State::Finished) => println!("point {k} ({}): finished in {wall:.2} s", point.folder()),
        Done::Interrupted(signal) => {
            eprintln!(
                "point {k} ({}): interrupted by signal {signal}; its checkpoint is kept, and running the point \
                 again resumes it",
                point.folder()
            );
            return ExitCode::from((128 + signal) as u8);
        }
        Done::Ran(State::Failed(error)) => {
            eprintln!("error: point {k} ({}) failed: {error}", point.folder());
            return ExitCode::from(FAILED);
        }
        Done::Ran(other) => {
            eprintln!("error: point {k} ({}): {other:?}", point.folder());
            return ExitCode::from(FAILED);
        }
    }
    ExitCode::SUCCESS
}

fn collect_command(dir: &Path, verbose: bool) -> ExitCode {
    let c = match collect(dir) {
        Ok(c) => c,
        Err(e) => return fail(e),
    };
    if verbose {
        let counts: Vec<String> =
            sweep::outcome_counts(&c.rows).iter().map(|(k, n)| format!("{k} {n}")).collect();
        println!(
            "cheerios {} · collected {} of {} points of {}",
            cheerios::VERSION,
            c.rows.len(),
            c.plan.points,
            dir.display()
        );
        println!("  outcomes   {}", counts.join(", "));
    }
    report_and_exit(&c)
}

fn slurm_command(args: &SweepArgs, dir: &Path) -> ExitCode {
    let plan = match Plan::read(dir) {
        Ok(p) => p,
        Err(e) => return bad(e.to_string()),
    };
    let options =
        match args.slurm_option.iter().map(|o| slurm::parse_option(o)).collect::<Result<Vec<_>, _>>() {
            Ok(o) => o,
            Err(e) => return bad(e.to_string()),
        };
    let exe = match std::env::current_exe() {
        Ok(e) => e,
        Err(e) => return bad(format!("cannot find the cheerios binary's path for the job scripts: {e}")),
    };
    let scripts = match slurm::write_scripts(dir, &plan, &options, args.throttle, &exe) {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    println!("  array job    {} (points 0-{})", scripts.array.display(), plan.points - 1);
    println!("  collect job  {}", scripts.collect.display());
    if plan.points > SLURM_DEFAULT_MAX_ARRAY_SIZE {
        eprintln!(
            "warning: {} points need array indices up to {}; Slurm's default MaxArraySize ({}) refuses \
             that unless the cluster raised it (scontrol show config | grep MaxArraySize)",
            plan.points,
            plan.points - 1,
            SLURM_DEFAULT_MAX_ARRAY_SIZE
        );
    }
    if args.submit {
        match slurm::submit(&scripts) {
            Ok((array, collect)) => {
                println!("submitted array job {array} and collect job {collect} (after the array)");
            }
            Err(e) => return fail(e),
        }
    }
    ExitCode::SUCCESS
}
