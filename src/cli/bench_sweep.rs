//! `cheerios bench --sweep`: sweep throughput in points per hour, for a short grid of the
//! bundled `friction-pair.toml` (the friction study's base), run in process as `cheerios sweep`
//! runs it with `--jobs` 1 and 2 and kernel threads 1 and 2 per point. The combinations run in
//! interleaved rounds (each round plans a fresh sweep folder and removes it after), so a
//! machine whose speed drifts slows them alike; the table gives each one's median round.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use cheerios::sweep::{self, plan::plan, Axis};

/// The benchmark's sweep: the bundled scenario, four gaps, each point run for exactly 300 time
/// units (30,000 steps at dt 0.01, whatever its outcome, so every point does the same work;
/// long enough that start-up is a small share, as in real sweeps).
const SCENARIO: &str = include_str!("../../scenarios/friction-pair.toml");
const GRID: &str = "cylinders.gap=4,8,12,16";
const SETS: [&str; 3] = ["run.duration=300", "run.stop_when=never", "output.interval=5"];

/// Rounds per combination (the median of 3).
const ROUNDS: usize = 3;

/// (jobs, kernel threads per point) measured.
const COMBINATIONS: [(usize, usize); 4] = [(1, 1), (1, 2), (2, 1), (2, 2)];

/// Measures every combination; returns the table (also written to `out/sweep.md`).
pub fn sweep_bench(out: &Path) -> Result<String, String> {
    let io = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    let work = out.join("sweep-bench");
    std::fs::create_dir_all(&work).map_err(|e| io(&work, e))?;
    let file = work.join("friction-pair.toml");
    std::fs::write(&file, SCENARIO).map_err(|e| io(&file, e))?;
    let axes = vec![Axis::parse(GRID)?];
    let sets: Vec<String> = SETS.iter().map(|s| s.to_string()).collect();
    let mut walls = vec![Vec::new(); COMBINATIONS.len()];
    let mut points = 0;
    for round in 0..ROUNDS {
        for (c, &(jobs, threads)) in COMBINATIONS.iter().enumerate() {
            let dir = work.join(format!("j{jobs}-t{threads}-r{round}"));
            let planned = plan(&file, &sets, &axes, &dir).map_err(|e| e.to_string())?;
            planned.write(&dir, true).map_err(|e| e.to_string())?;
            points = planned.points.len();
            sweep::point::set_kernel_threads(Some(threads));
            let started = Instant::now();
            let (rows, _) = sweep::run(&planned.points, jobs, &())?;
            walls[c].push(started.elapsed().as_secs_f64());
            sweep::point::set_kernel_threads(None);
            if let Some(bad) = rows.iter().find(|r| r.status != "finished") {
                return Err(format!(
                    "point {} of the benchmark sweep did not finish: {:?}",
                    bad.index, bad.error
                ));
            }
            std::fs::remove_dir_all(&dir).map_err(|e| io(&dir, e))?;
        }
    }
    let table = table(points, &mut walls);
    let md = out.join("sweep.md");
    std::fs::write(&md, &table).map_err(|e| io(&md, e))?;
    Ok(table)
}

fn table(points: usize, walls: &mut [Vec<f64>]) -> String {
    let cores = cheerios::util::cores();
    let mut out = format!(
        "Sweep throughput: `friction-pair.toml` over {GRID} ({points} points, {}), in process, on {cores} cores; \
         median of {ROUNDS} interleaved rounds.\n\n\
         | --jobs | kernel threads per point | wall (s) | points per hour | x slowest |\n|---:|---:|---:|---:|---:|\n",
        SETS.join(", ")
    );
    let median: Vec<f64> = walls
        .iter_mut()
        .map(|w| {
            w.sort_by(f64::total_cmp);
            w[w.len() / 2]
        })
        .collect();
    let slowest = median.iter().cloned().fold(0.0, f64::max);
    for (&(jobs, threads), &wall) in COMBINATIONS.iter().zip(&median) {
        let _ = writeln!(
            out,
            "| {jobs} | {threads} | {wall:.2} | {:.0} | {:.2} |",
            points as f64 / wall * 3600.0,
            slowest / wall
        );
    }
    let best = (0..median.len()).min_by(|&a, &b| median[a].total_cmp(&median[b])).unwrap_or(0);
    let (jobs, threads) = COMBINATIONS[best];
    let auto = sweep::auto_jobs(points);
    let _ = writeln!(
        out,
        "\nFastest here: --jobs {jobs} with {threads} kernel thread(s) per point. `cheerios sweep`'s default on this \
         machine: --jobs {auto} with {} kernel thread(s) per point.",
        (cores / auto).max(1)
    );
    out
}
