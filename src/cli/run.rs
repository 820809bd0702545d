//! `cheerios run` and `cheerios check`: load, validate, run, write the run folder.

use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;

use super::{ScenarioArgs, BAD_INPUT};
use cheerios::compute::Outcome;
use cheerios::io::RunFolder;
use cheerios::ops::{self, FolderRun, RunControl};
use cheerios::scenario::default_run_dir;
use cheerios::{InputError, RunError, RunReport, Scenario, Simulation};

/// Validates and prints the resolved scenario; builds the lattice and checks the time step
/// (the first two build steps), without relaxing the gel or running anything.
pub fn check(args: &ScenarioArgs) -> ExitCode {
    let s = match Scenario::load(&args.file, &args.set) {
        Ok(s) if s.is_3d() => return check_3d(&s),
        Ok(s) => s,
        Err(e) => return bad_input(&e),
    };
    let checked = s.builder().and_then(|b| {
        let b = b.check_time_step().map_err(|e| s.build_error(e))?;
        Ok((&s, b))
    });
    match checked {
        Ok((s, b)) => {
            print!("{}", s.resolved().to_toml());
            eprintln!(
                "ok: {} beads, {} cylinders, dt = {} (stability bound {:.5})",
                b.gel().map_or(0, |g| g.len()),
                b.params().cylinders.len(),
                cheerios::util::number(s.run.dt),
                b.dt_bound().unwrap_or(f64::NAN)
            );
            ExitCode::SUCCESS
        }
        Err(e) => bad_input(&e),
    }
}

/// `check` of a 3D scenario: the whole build (the stress-free slab takes no relaxation step).
fn check_3d(s: &Scenario) -> ExitCode {
    match s.slab_simulation() {
        Ok(sim) => {
            print!("{}", s.resolved().to_toml());
            eprintln!(
                "ok: 3D, {} beads, {} bodies, dt = {} (stability bound {:.5})",
                sim.gel().len(),
                sim.body_count(),
                cheerios::util::number(s.run.dt),
                sim.dt_bound()
            );
            ExitCode::SUCCESS
        }
        Err(e) => bad_input(&e),
    }
}

pub fn run_command(args: &ScenarioArgs, out: Option<PathBuf>, force: bool, quiet: bool) -> ExitCode {
    let s = match Scenario::load(&args.file, &args.set) {
        Ok(s) => s,
        Err(e) => return bad_input(&e),
    };
    if s.is_3d() {
        let built = s.slab_simulation().map(|mut sim| {
            if let Some(t) = args.threads {
                sim.set_threads(usize::from(t));
            }
            sim
        });
        return match built {
            Ok(mut sim) => run_new(&s, &mut sim, out, force, quiet),
            Err(e) => bad_input(&e),
        };
    }
    match args.simulation(&s) {
        Ok(mut sim) => run_new(&s, &mut sim, out, force, quiet),
        Err(e) => bad_input(&e),
    }
}

/// `run_in` on a new folder (`out`, or the scenario's default).
fn run_new<D: FolderRun>(
    s: &Scenario,
    sim: &mut Simulation<D>,
    out: Option<PathBuf>,
    force: bool,
    quiet: bool,
) -> ExitCode {
    let dir = out.unwrap_or_else(|| default_run_dir(&s.name));
    let folder = match RunFolder::create(&dir, force) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    if let Some(warning) = s.trajectory_warning() {
        eprintln!("{warning}");
    }
    let control = RunControl { stop: Some(super::signals::install()), threads: None };
    run_in(s, sim, &folder, &control, false, quiet)
}

fn bad_input(e: &InputError) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(BAD_INPUT)
}

/// Runs `sim` into `folder` (a new run, or `resumed` from a checkpoint) and reports it; the
/// exit status comes from the error's type (`RunError::exit_code`).
pub fn run_in<D: FolderRun>(
    s: &Scenario,
    sim: &mut Simulation<D>,
    folder: &RunFolder,
    control: &RunControl,
    resumed: bool,
    quiet: bool,
) -> ExitCode {
    let bar = progress_bar(s, quiet);
    let started = std::time::Instant::now();
    let mut progress = |sim: &Simulation<D>| {
        let wall = started.elapsed().as_secs_f64().max(1e-9);
        bar.set_position((sim.time() * 100.0).round() as u64);
        bar.set_message(format!("t = {:.1}  {:.0} steps/s", sim.time(), sim.step_count() as f64 / wall));
    };
    let result = if resumed {
        ops::continue_run(folder, s, sim, control, &mut [], &mut progress)
    } else {
        ops::execute(folder, s, sim, control, &mut [], &mut progress)
    };
    bar.finish_and_clear();
    match result {
        Ok(report) => {
            if !quiet {
                print_summary(s, sim, &report, folder);
            }
            ExitCode::SUCCESS
        }
        Err(e @ RunError::Interrupted { .. }) => {
            eprintln!("{e}");
            ExitCode::from(e.exit_code())
        }
        Err(e @ RunError::Write { .. }) => {
            eprintln!(
                "error: run failed: {e}\n(the other files of {} are whole up to their last interval)",
                folder.dir.display()
            );
            ExitCode::from(e.exit_code())
        }
        Err(e) => {
            eprintln!(
                "error: run failed: {e}\n(output up to the last interval is in {})",
                folder.dir.display()
            );
            ExitCode::from(e.exit_code())
        }
    }
}

fn progress_bar(s: &Scenario, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new((s.run.duration * 100.0).round() as u64);
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {wide_bar} {msg}  ETA {eta}")
            .expect("a valid template"),
    );
    bar
}

/// The scenario's own word for a value (its serde name: `triangular`, `coalesced`).
fn word<T: serde::Serialize>(value: &T) -> String {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::String(s)) => s,
        Ok(other) => other.to_string(),
        Err(_) => "?".into(),
    }
}

/// The kernel's threads, and what the engine timed when it chose them.
fn threads_line<D: FolderRun>(sim: &Simulation<D>) -> String {
    match sim.thread_trial() {
        Some(t) => format!(
            "{} (chosen by timing this run's steps: {:.1} us/step on {}, {:.1} on {})",
            t.threads,
            t.per_step[0].1 * 1e6,
            t.per_step[0].0,
            t.per_step[1].1 * 1e6,
            t.per_step[1].0
        ),
        None => sim.threads().to_string(),
    }
}

fn print_summary<D: FolderRun>(s: &Scenario, sim: &Simulation<D>, r: &RunReport, folder: &RunFolder) {
    let gaps: Vec<String> = r.final_gaps.iter().map(|g| format!("{g:.3}")).collect();
    let lattice = sim.gel().lattice();
    let plural = |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
    let (one, many) = if s.is_3d() { ("body", "bodies") } else { ("cylinder", "cylinders") };
    println!("cheerios {} · {}", cheerios::VERSION, s.name);
    println!(
        "  gel        {} beads ({}, spacing {:.5}), {}",
        sim.gel().len(),
        word(&lattice.kind),
        lattice.spacing,
        plural(sim.body_count(), one, many)
    );
    let reached = r.outcome_time.map(|t| format!(" at t = {t:.2}")).unwrap_or_default();
    // One body in 3D: its one cluster answers no question, so it is not printed.
    let clusters = match r.outcome {
        Outcome::NotApplicable => String::new(),
        _ => format!(" ({})", plural(r.cluster_count, "cluster", "clusters")),
    };
    println!("  outcome    {}{clusters}{reached}", r.outcome.describe());
    println!(
        "  stopped    {} (run.stop_when = {}, run.duration = {})",
        word(&r.stopped_because),
        word(&s.run.stop_when),
        s.run.duration
    );
    if r.final_z.is_empty() {
        println!("  final gaps [{}]", gaps.join(", "));
    } else {
        let centres: Vec<String> =
            r.final_x.iter().zip(&r.final_z).map(|(x, z)| format!("({x:.3}, {z:.3})")).collect();
        println!("  final x, z [{}]", centres.join(", "));
    }
    println!(
        "  simulated  t = {:.2} in {} steps; wall {:.2} s ({:.0} steps/s, {:.3e} bead-steps/s)",
        r.simulated_time, r.steps, r.wall_seconds, r.steps_per_second, r.bead_steps_per_second
    );
    println!("  threads    {}", threads_line(sim));
    let dir = folder.dir.display();
    println!("  output     {dir}");
    if s.is_3d() {
        // `analyze` and `render` read 2D run folders so far.
        return;
    }
    println!("next:");
    println!("  cheerios analyze {dir}    measure it (Lc and A, the coalescence law) and draw its figures");
    if s.output.xyz.frames {
        println!("  cheerios render {dir}     a snapshot of the gel (add --gif movie.gif for a movie)");
    } else {
        println!(
            "  cheerios render {dir}     a snapshot of the gel: needs frames, so run again with \
             --set output.frames=true --set output.frame_interval={}",
            s.run.duration / 100.0
        );
    }
}
