//! `cheerios bench`: the whole coupled step (gel, coupling, friction, Rapier, leap-frog; no
//! output) on gels of several sizes, on the structured kernel and on the generic bond-list
//! path as the baseline, measured in the same run; a table (stdout and `bench.md`), `bench.csv`
//! and `bench.png` (bead-steps/s against bead count).
//!
//! The machine is shared and its speed drifts, so only ratios measured side by side mean
//! anything: every variant of one gel runs in interleaved rounds (each round times every
//! variant in turn), and the table gives each variant's median round, and its ratio to the
//! baseline's median at the same thread count.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use plotters::prelude::*;

use super::{BAD_INPUT, FAILED};
use cheerios::force::BondPath;
use cheerios::kernel::divider::bond_pair_seconds;
use cheerios::kernel::SimdPath;
use cheerios::pipeline::{Simulation, StageTimes};
use cheerios::plot::figure::series_colour;
use cheerios::plot::{init_fonts, FIGURE_SIZE, FONT};
use cheerios::scenario::Scenario;

/// The benchmark's physics: `scenarios/single.toml` (one cylinder on the paper's gel), its gel
/// widened to the bead count asked for at the paper's aspect (depth 0.4 of the width).
const SCENARIO: &str = include_str!("../../scenarios/single.toml");

/// Beads per unit area of the default triangular gel (4,724 beads on 100 x 40).
const BEADS_PER_AREA: f64 = 4724.0 / 4000.0;

/// Rounds per variant: the median of 7 is robust to a round that a neighbour's job slowed.
const ROUNDS: usize = 7;

/// Options of `cheerios bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Bead counts (each rounded to a gel of the paper's aspect)
    #[arg(long, value_delimiter = ',', default_values_t = [4724usize, 74_000, 1_000_000])]
    pub beads: Vec<usize>,
    /// Thread counts of the gel kernel
    #[arg(long, value_delimiter = ',', default_values_t = [1usize, 2])]
    pub threads: Vec<usize>,
    /// Wall time of one round of one variant, in seconds
    #[arg(long, default_value_t = 0.3)]
    pub round: f64,
    /// Folder for bench.md, bench.csv and bench.png
    #[arg(long, default_value = "bench")]
    pub out: PathBuf,
    /// Measure sweep throughput instead (points per hour of a short `friction-pair.toml` grid
    /// with --jobs 1 and 2 and kernel threads 1 and 2; into sweep.md)
    #[arg(long)]
    pub sweep: bool,
    /// 3: the kernel alone on an FCC slab against a 2D gel of as many beads (into bench-3d.md)
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
    pub dimensions: u8,
}

/// One measured variant.
struct Row {
    beads: usize,
    threads: usize,
    path: String,
    baseline: bool,
    /// Median over rounds of the whole step's wall time per step.
    step: Duration,
    /// The gel stage's (bonds + leap-frog) share of that round.
    gel: Duration,
    /// Each stage's share of the step, over every round.
    times: StageTimes,
    /// The structured kernel's bond evaluations per step in lanes (None for the baseline).
    bond_lanes: Option<usize>,
    /// The engine chose the threads (`kernel::tuner`, between one and `threads`), and kept
    /// this many at the end.
    auto: Option<usize>,
}

impl Row {
    fn bead_steps(&self, per_step: Duration) -> f64 {
        self.beads as f64 / per_step.as_secs_f64()
    }

    /// The kernel's divider bound in bead-steps/s: every thread's divider busy with nothing
    /// but the bonds' square roots and divisions, at the cost per lane measured with as many
    /// threads running at once.
    fn divider_bound(&self, divider: &Divider) -> Option<f64> {
        let lanes = self.bond_lanes? as f64;
        let (threads, pair) = divider.pair(self.auto.unwrap_or(self.threads))?;
        Some(threads as f64 * self.beads as f64 / (lanes * pair))
    }

    /// Wall time per step outside the gel kernel: coupling, friction, Rapier, checks.
    fn fixed_per_step(&self) -> Duration {
        let t = &self.times;
        (t.total() - t.gel) / t.steps.max(1) as u32
    }
}

/// The divider's cost on the SIMD path the structured kernel uses: seconds per lane of one
/// square root and one division on each thread, for every thread count measured, up to the
/// cores there are (`kernel::divider`).
struct Divider {
    path: SimdPath,
    pairs: Vec<(usize, f64)>,
}

impl Divider {
    fn measure(path: SimdPath, threads: &[usize]) -> Result<Divider, String> {
        let cores = cheerios::util::cores();
        let mut counts: Vec<usize> = threads.iter().map(|&t| t.min(cores)).collect();
        counts.sort_unstable();
        counts.dedup();
        let pairs = (counts.into_iter())
            .map(|t| bond_pair_seconds(path, 0.5, t).map(|p| (t, p)))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| format!("the {} path is not available", path.name()))?;
        Ok(Divider { path, pairs })
    }

    /// The threads that run at once for a kernel of `threads` threads (no more than the
    /// cores), and the seconds per lane each of them takes then.
    fn pair(&self, threads: usize) -> Option<(usize, f64)> {
        let t = threads.min(cheerios::util::cores());
        self.pairs.iter().find(|p| p.0 == t).copied()
    }
}

/// Runs the benchmark.
pub fn bench_command(args: &BenchArgs) -> ExitCode {
    if args.beads.iter().any(|&n| !(100..=20_000_000).contains(&n))
        || args.threads.iter().any(|&t| !(1..=256).contains(&t))
        || !(args.round > 0.0 && args.round <= 60.0)
    {
        eprintln!(
            "error: --beads must lie in 100..=20000000, --threads in 1..=256, --round in (0, 60] seconds"
        );
        return ExitCode::from(BAD_INPUT);
    }
    let result = if args.sweep {
        super::bench_sweep::sweep_bench(&args.out).map(|table| print!("{table}"))
    } else if args.dimensions == 3 {
        super::bench_3d::bench_3d(&args.beads, &args.threads, args.round, &args.out)
            .map(|table| print!("{table}"))
    } else {
        run(args)
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(FAILED)
        }
    }
}

fn run(args: &BenchArgs) -> Result<(), String> {
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let path = SimdPath::resolve(None).map_err(|e| e.to_string())?;
    let divider = Divider::measure(path, &args.threads)?;
    let mut rows = Vec::new();
    for &beads in &args.beads {
        let width = (beads as f64 / (0.4 * BEADS_PER_AREA)).sqrt().round();
        let sets = [format!("gel.width={width}"), format!("gel.depth={}", (0.4 * width).round())];
        let scenario = Scenario::from_toml_str(SCENARIO, Path::new("single.toml"), Some("bench"), &sets)
            .map_err(|e| e.to_string())?;
        rows.extend(measure(&scenario, &args.threads, args.round)?);
    }
    let table = table(&rows, &divider);
    print!("{}\n{table}", divider_line(&divider));
    let write = |name: &str, text: &str| {
        let path = args.out.join(name);
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))
    };
    write("bench.md", &format!("{}{}\n\n{table}", machine(), divider_line(&divider)))?;
    write("bench.csv", &csv(&rows, &divider))?;
    let png = args.out.join("bench.png");
    draw(&png, &rows).map_err(|e| format!("{}: {e}", png.display()))?;
    println!("wrote {}, bench.csv and bench.png", args.out.join("bench.md").display());
    Ok(())
}

/// One variant's simulation and the pool its rayon work runs on (the generic path uses
/// rayon; the structured kernel has its own threads).
struct Variant {
    sim: Simulation,
    pool: rayon::ThreadPool,
    threads: usize,
    baseline: bool,
    auto: bool,
    rounds: Vec<(Duration, Duration)>,
    times: StageTimes,
    steps_per_round: u64,
}

/// Each thread count on both paths, and the structured kernel with the threads left to the
/// engine (up to the most asked for) when that is more than one.
fn variants(scenario: &Scenario, threads: &[usize]) -> Result<Vec<Variant>, String> {
    let most = threads.iter().copied().max().unwrap_or(1);
    let mut kinds: Vec<(usize, bool, bool)> =
        threads.iter().flat_map(|&t| [(t, true, false), (t, false, false)]).collect();
    if most > 1 {
        kinds.push((most, false, true));
    }
    let mut variants = Vec::new();
    for (t, baseline, auto) in kinds {
        let path = if baseline { BondPath::Generic } else { BondPath::Structured };
        let mut builder = scenario.builder().map_err(|e| e.to_string())?.bond_path(path);
        if !auto {
            builder = builder.threads(t);
        }
        let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build().map_err(|e| e.to_string())?;
        let sim = pool.install(|| builder.build()).map_err(|e| scenario.build_error(e).to_string())?;
        let (rounds, times) = (Vec::new(), StageTimes::default());
        variants.push(Variant { sim, pool, threads: t, baseline, auto, rounds, times, steps_per_round: 1 });
    }
    Ok(variants)
}

fn measure(scenario: &Scenario, threads: &[usize], round: f64) -> Result<Vec<Row>, String> {
    let mut variants = variants(scenario, threads)?;
    // Warm-up, which also sizes each variant's round to about `round` seconds.
    for v in &mut variants {
        let mut warm = StageTimes::default();
        let clock = Instant::now();
        // The engine's own choice is timed once its first thread trial has ended (at most a
        // minute of warm-up), so that its rounds time the choice rather than the trial.
        let trying = |v: &Variant| v.auto && v.sim.thread_trial().is_none() && clock.elapsed().as_secs() < 60;
        while clock.elapsed().as_secs_f64() < 0.2 * round || warm.steps < 3 || trying(v) {
            step(v, &mut warm)?;
        }
        let per_step = clock.elapsed().as_secs_f64() / warm.steps as f64;
        v.steps_per_round = ((round / per_step) as u64).max(3);
    }
    for _ in 0..ROUNDS {
        for v in &mut variants {
            let mut times = StageTimes::default();
            for _ in 0..v.steps_per_round {
                step(v, &mut times)?;
            }
            let n = times.steps as u32;
            v.rounds.push((times.total() / n, times.gel / n));
            add(&mut v.times, &times);
        }
    }
    Ok(variants
        .into_iter()
        .map(|mut v| {
            v.rounds.sort();
            let (step, gel) = v.rounds[ROUNDS / 2];
            Row {
                beads: v.sim.gel().len(),
                threads: v.threads,
                path: v.sim.bond_path_name(),
                baseline: v.baseline,
                step,
                gel,
                bond_lanes: v.sim.kernel_divider_load().map(|(_, lanes)| lanes),
                auto: v.auto.then(|| v.sim.thread_trial().map_or(v.sim.threads(), |t| t.threads)),
                times: v.times,
            }
        })
        .collect())
}

fn step(v: &mut Variant, times: &mut StageTimes) -> Result<(), String> {
    let sim = &mut v.sim;
    v.pool.install(|| sim.step_with(Some(times))).map_err(|e| e.to_string())
}

fn add(total: &mut StageTimes, t: &StageTimes) {
    total.field += t.field;
    total.friction += t.friction;
    total.rigid += t.rigid;
    total.gel += t.gel;
    total.checks += t.checks;
    total.steps += t.steps;
}

/// The baseline of a row: the generic path on the same gel and threads.
fn baseline_of<'a>(rows: &'a [Row], r: &Row) -> Option<&'a Row> {
    rows.iter().find(|b| b.baseline && b.beads == r.beads && b.threads == r.threads)
}

fn table(rows: &[Row], divider: &Divider) -> String {
    let mut out = String::from(
        "| beads | threads | path | whole step (bead-steps/s) | steps/s | x baseline | gel kernel (bead-steps/s) | x baseline | bond lanes / bead | divider bound (bead-steps/s) | kernel / bound | fixed (us/step) | field | friction | Rapier | gel | checks |\n\
         |---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let base = baseline_of(rows, r).expect("every gel has its baseline");
        let t = &r.times;
        let share = |d: Duration| format!("{:.1} %", 100.0 * d.as_secs_f64() / t.total().as_secs_f64());
        let bound = r.divider_bound(divider);
        let _ = writeln!(
            out,
            "| {} | {} | {}{} | {:.3e} | {:.0} | {:.2} | {:.3e} | {:.2} | {} | {} | {} | {:.1} | {} | {} | {} | {} | {} |",
            r.beads,
            r.auto.map_or(r.threads.to_string(), |kept| format!("auto: {kept}")),
            r.path,
            if r.baseline { " (baseline)" } else { "" },
            r.bead_steps(r.step),
            1.0 / r.step.as_secs_f64(),
            base.step.as_secs_f64() / r.step.as_secs_f64(),
            r.bead_steps(r.gel),
            base.gel.as_secs_f64() / r.gel.as_secs_f64(),
            r.bond_lanes.map_or("-".into(), |l| format!("{:.2}", l as f64 / r.beads as f64)),
            bound.map_or("-".into(), |b| format!("{b:.3e}")),
            bound.map_or("-".into(), |b| format!("{:.0} %", 100.0 * r.bead_steps(r.gel) / b)),
            r.fixed_per_step().as_secs_f64() * 1e6,
            share(t.field),
            share(t.friction),
            share(t.rigid),
            share(t.gel),
            share(t.checks),
        );
    }
    out
}

/// The divider's measured cost, and what the bound assumes.
fn divider_line(d: &Divider) -> String {
    let per_thread: Vec<String> = (d.pairs.iter())
        .map(|&(t, p)| format!("{:.3} ns on each of {t} thread{}", p * 1e9, if t == 1 { "" } else { "s" }))
        .collect();
    let shared = match (d.pair(1), d.pairs.iter().rfind(|p| p.0 > 1)) {
        (Some((_, one)), Some(&(t, many))) => format!(
            " With {t} threads at once the divider did {:.2}x one thread's work{}.",
            t as f64 * one / many,
            if t as f64 * one / many < 1.5 {
                " while it was measured: the CPUs shared a divider (hardware threads of one core, where a \
                 VM's host may put its virtual CPUs for a while)"
            } else {
                ""
            }
        ),
        _ => String::new(),
    };
    format!(
        "Divider ({} path): one square root and one division cost {} per lane, the threads running at once.{shared} \
         The bound is threads x beads / (bond lanes per step x that), every lane of every block counted (padding included).\n",
        d.path.name(),
        per_thread.join(", ")
    )
}

fn csv(rows: &[Row], divider: &Divider) -> String {
    let mut out = String::from(
        "beads,threads,path,baseline,step_seconds,gel_seconds,divider_bound,fixed_seconds,field,friction,rigid,gel,checks,auto_kept\n",
    );
    for r in rows {
        let t = &r.times;
        let f = |d: Duration| d.as_secs_f64() / t.total().as_secs_f64();
        let _ = writeln!(
            out,
            "{},{},{},{},{:e},{:e},{},{:e},{:.4},{:.4},{:.4},{:.4},{:.4},{}",
            r.beads,
            r.threads,
            r.path,
            r.baseline,
            r.step.as_secs_f64(),
            r.gel.as_secs_f64(),
            r.divider_bound(divider).map_or(String::new(), |b| format!("{b:e}")),
            r.fixed_per_step().as_secs_f64(),
            f(t.field),
            f(t.friction),
            f(t.rigid),
            f(t.gel),
            f(t.checks),
            r.auto.map_or(String::new(), |kept| kept.to_string())
        );
    }
    out
}

/// What the numbers were measured on (the table alone does not say).
fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = cheerios::util::cores();
    format!(
        "cheerios {} bench on {cpu}, {cores} cores. Whole step = gel + coupling + friction + Rapier + leap-frog, output off; \
         ratios against the generic bond-list path at the same thread count, measured in this run.\n",
        env!("CARGO_PKG_VERSION")
    )
}

fn draw(path: &Path, rows: &[Row]) -> Result<(), String> {
    init_fonts();
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let root = BitMapBackend::new(path, FIGURE_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let rate = |r: &Row| r.bead_steps(r.step);
    let ((x0, x1), (y0, y1)) = log_axes(rows);
    let mut chart = ChartBuilder::on(&root)
        .caption("Whole coupled step: bead-steps per second", (FONT, 28))
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(100)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("beads")
        .y_desc("bead-steps / s")
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .y_max_light_lines(1)
        .axis_desc_style((FONT, 22))
        .label_style((FONT, 16))
        .draw()
        .map_err(e)?;
    // The engine's own choice is a table row, not a curve of its own.
    let rows: Vec<&Row> = rows.iter().filter(|r| r.auto.is_none()).collect();
    let mut series: Vec<(bool, usize)> = rows.iter().map(|r| (r.baseline, r.threads)).collect();
    series.sort();
    series.dedup();
    for (i, &(baseline, threads)) in series.iter().enumerate() {
        let colour = series_colour(i);
        let points: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| (r.baseline, r.threads) == (baseline, threads))
            .map(|r| (r.beads as f64, rate(r)))
            .collect();
        chart
            .draw_series(LineSeries::new(points.clone(), colour.stroke_width(3)))
            .map_err(e)?
            .label(series_name(baseline, threads))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3)));
        chart.draw_series(points.iter().map(|&p| Circle::new(p, 5, colour.filled()))).map_err(e)?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font((FONT, 18))
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(e)?;
    root.present().map_err(|e| e.to_string())
}

/// The log axes' (x, y) ranges: bead counts widened 1.5 times and rates 2 times each way.
fn log_axes(rows: &[Row]) -> ((f64, f64), (f64, f64)) {
    let (xs, ys): (Vec<f64>, Vec<f64>) = rows.iter().map(|r| (r.beads as f64, r.bead_steps(r.step))).unzip();
    let x = (xs.iter().cloned().fold(f64::MAX, f64::min) / 1.5, xs.iter().cloned().fold(0.0, f64::max) * 1.5);
    let y = (ys.iter().cloned().fold(f64::MAX, f64::min) / 2.0, ys.iter().cloned().fold(0.0, f64::max) * 2.0);
    (x, y)
}

/// The legend name of one series of the bench figure.
fn series_name(baseline: bool, threads: usize) -> String {
    format!(
        "{}, {threads} thread{}",
        if baseline { "generic (baseline)" } else { "structured" },
        if threads == 1 { "" } else { "s" }
    )
}
