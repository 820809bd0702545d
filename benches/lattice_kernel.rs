//! The structured lattice kernel (`cheerios::kernel`) against today's gel step, at the
//! paper's 4.7k beads (W = 100, H = 40), 74k (W = 400, H = 160) and 1M (W = 1600, H = 560).
//!
//! Baseline: what `Simulation` does for the gel each step, calling the library as it is:
//! zero the force array, `BondTerm::accumulate` (on rayon's global pool above 100k bonds),
//! `leapfrog_step` (rayon above 32k beads); also the same pinned to one thread. New: the fused
//! `LatticeKernel::step` on one and two threads, per SIMD path.
//!
//! Two measurements, in one run (the machine is shared, so only ratios mean anything):
//! - criterion groups ("gel step", "threads"), one variant after another;
//! - an interleaved table: rounds of every variant in turn (so that load drifting during the
//!   run hits all of them alike); the median time per bead-step of each, and its ratio to the
//!   baseline's median. This is the table to quote.
//!
//! Plus: the rayon-vs-spin-barrier cost per step (a 3-row gel, where the work is ~0, and the
//! 4.7k gel on two threads), two 2-thread kernels at once on the 2-core machine (the
//! oversubscribed sweep case), and the time of the sqrt + division alone per bond on each
//! path, for the share of the step it takes.
//!
//! Run: `cargo bench --bench lattice_kernel`, everything; LATTICE_BENCH=criterion,
//! =rest (all but criterion), =table, =threads, =divider, or =probe (how many cores are free)
//! for one part; LATTICE_WIDTHS=400,1600 restricts the table to those gels.

use std::hint::black_box;
use std::time::{Duration, Instant};

use cheerios::force::bond::{rest_length, BondTerm};
use cheerios::force::GelForce;
use cheerios::gel::lattice::{self, Lattice};
use cheerios::gel::store::BeadStore;
use cheerios::integrate::{leapfrog_step, ArrayBeads};
use cheerios::kernel::{BondParams, KernelOptions, LatticeKernel, Leapfrog, SimdPath, Threading};
use cheerios::scenario::{LatticeKind, Walls};
use criterion::{BenchmarkId, Criterion, Throughput};
use rapier2d_f64::math::Vector;

const K: f64 = 2000.0;
const DT: f64 = 0.01;
const SIZES: [(f64, f64); 3] = [(100.0, 40.0), (400.0, 160.0), (1600.0, 560.0)];

fn lattice(width: f64, depth: f64) -> Lattice {
    let r0 = rest_length(K, 1.0, 1.0).unwrap();
    lattice::build(LatticeKind::Triangular, r0, width, depth, Walls::Pinned)
}

/// A small smooth deformation so that no bond sits at rest, and the engine's defaults.
fn deform(p: Vector) -> Vector {
    p + Vector::new(0.0, -0.01 * (p.x * 0.1).sin())
}

struct Baseline {
    gel: ArrayBeads,
    bonds: BondTerm,
}

impl Baseline {
    fn new(width: f64, depth: f64) -> Self {
        let l = lattice(width, depth);
        let n = l.pos.len();
        let bonds = BondTerm::new(l.bonds.clone(), l.bond_scale.clone(), K, 1.0, None, n);
        let mut gel = ArrayBeads::from_lattice(&l, 1.0, 10.0);
        gel.pos.iter_mut().for_each(|p| *p = deform(*p));
        Baseline { gel, bonds }
    }

    /// The gel's part of `Simulation::step` before the structured kernel: the generic path.
    fn step(&mut self) -> (f64, usize) {
        self.gel.force.iter_mut().for_each(|f| *f = Vector::ZERO);
        self.bonds.accumulate(&self.gel.pos, &mut self.gel.force);
        leapfrog_step(&mut self.gel, DT)
    }
}

struct Fused {
    store: BeadStore,
    kernel: LatticeKernel,
    lf: Leapfrog,
}

impl Fused {
    fn new(width: f64, depth: f64, threads: usize, simd: SimdPath, threading: Threading) -> Self {
        let l = lattice(width, depth);
        let mut store = BeadStore::from_lattice(&l);
        let moved: Vec<Vector> = store.positions().map(deform).collect();
        for (i, p) in moved.into_iter().enumerate() {
            store.set_position(i, p);
        }
        let params = BondParams { stiffness: K, bond_length: 1.0, lj_length: 1.0 };
        let kernel = LatticeKernel::new(
            &l,
            params,
            KernelOptions { threads, simd: Some(simd), threading, tune_threads: false },
        )
        .unwrap();
        Fused { store, kernel, lf: Leapfrog::new(1.0, 10.0, DT) }
    }

    fn step(&mut self) -> f64 {
        self.kernel.step(&mut self.store, &self.lf, Vector::ZERO, false).max_displacement
    }
}

fn paths() -> Vec<SimdPath> {
    SimdPath::ALL.into_iter().filter(|p| p.is_available()).collect()
}

fn one_thread_pool() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap()
}

fn label(width: f64, depth: f64) -> String {
    format!("{} beads", lattice(width, depth).pos.len())
}

fn gel_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("gel step");
    g.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    let pool = one_thread_pool();
    for (w, h) in SIZES {
        let name = label(w, h);
        let mut base = Baseline::new(w, h);
        g.throughput(Throughput::Elements(base.gel.pos.len() as u64));
        g.bench_function(BenchmarkId::new("baseline (library defaults)", &name), |b| {
            b.iter(|| black_box(base.step()))
        });
        g.bench_function(BenchmarkId::new("baseline, 1 thread", &name), |b| {
            b.iter_custom(|n| {
                pool.install(|| {
                    let t = Instant::now();
                    for _ in 0..n {
                        black_box(base.step());
                    }
                    t.elapsed()
                })
            })
        });
        drop(base);
        for path in paths() {
            for threads in [1, 2] {
                let mut f = Fused::new(w, h, threads, path, Threading::SpinBarrier);
                let id = BenchmarkId::new(format!("fused {path}, {threads} thread(s)"), &name);
                g.bench_function(id, |b| b.iter(|| black_box(f.step())));
            }
        }
    }
    g.finish();
}

fn threads(c: &mut Criterion) {
    let mut g = c.benchmark_group("threads");
    g.sample_size(20).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    let best = SimdPath::best();
    for (w, h) in [(8.0, 1.8), (100.0, 40.0)] {
        let name = label(w, h);
        for (threads, threading) in
            [(1, Threading::SpinBarrier), (2, Threading::SpinBarrier), (2, Threading::Rayon)]
        {
            let mut f = Fused::new(w, h, threads, best, threading);
            let id = BenchmarkId::new(format!("{best}, {threads} thread(s), {threading:?}"), &name);
            g.bench_function(id, |b| b.iter(|| black_box(f.step())));
        }
    }
    g.finish();
}

/// Median of a sample.
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

type Variant<'a> = (String, Box<dyn FnMut(usize) -> Duration + 'a>);

/// Medians of interleaved rounds, and how many rounds had two free cores.
struct Rounds {
    ns: Vec<f64>,
    kept: usize,
    tried: usize,
}

/// Rounds of every variant in turn, each variant measuring `steps` steps; returns ns per
/// bead-step. The machine is shared: a round counts only if two cores were free just before
/// and just after it (`cores_available` >= 1.8); after `4 rounds` tries with fewer than 3 such
/// rounds, every round counts (and the caller says so).
fn interleave(variants: &mut [Variant], beads: usize, steps: usize, rounds: usize) -> Rounds {
    for (_, run) in variants.iter_mut() {
        run(steps); // warm up
    }
    let (mut kept, mut all) = (vec![Vec::new(); variants.len()], vec![Vec::new(); variants.len()]);
    let mut tried = 0;
    while kept[0].len() < rounds && tried < 4 * rounds {
        tried += 1;
        let free_before = cores_available() >= 1.8;
        let times: Vec<f64> = variants
            .iter_mut()
            .map(|(_, run)| run(steps).as_secs_f64() * 1e9 / (steps * beads) as f64)
            .collect();
        let free = free_before && cores_available() >= 1.8;
        for (i, t) in times.into_iter().enumerate() {
            all[i].push(t);
            if free {
                kept[i].push(t);
            }
        }
    }
    let n = kept[0].len();
    let use_kept = n >= 3;
    let ns = if use_kept { kept } else { all }.into_iter().map(median).collect();
    Rounds { ns, kept: if use_kept { n } else { 0 }, tried }
}

fn describe(r: &Rounds) -> String {
    if r.kept > 0 {
        format!("{} of {} rounds with two free cores", r.kept, r.tried)
    } else {
        format!("CONTENDED: fewer than 3 of {} rounds had two free cores; all rounds used", r.tried)
    }
}

fn timed(steps: usize, mut f: impl FnMut()) -> Duration {
    let t = Instant::now();
    for _ in 0..steps {
        f();
    }
    t.elapsed()
}

/// How much of a second core this process can get right now: the time of a fixed CPU-bound
/// job on one thread over the time of two such jobs at once (2.0: two free cores; 1.0: one).
fn cores_available() -> f64 {
    fn work() -> f64 {
        let mut x = 1.0f64;
        for i in 0..3_000_000 {
            x = black_box(x * 1.000_000_1 + (i & 1) as f64 * 1e-9);
        }
        x
    }
    let t = Instant::now();
    black_box(work());
    let one = t.elapsed().as_secs_f64();
    let t = Instant::now();
    std::thread::scope(|s| {
        let h = s.spawn(work);
        black_box(work());
        black_box(h.join().unwrap());
    });
    2.0 * one / t.elapsed().as_secs_f64()
}

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .unwrap_or_default()
        .split_whitespace()
        .take(3)
        .collect::<Vec<_>>()
        .join(" ")
}

/// The gel sizes of the table: all, or those whose width is listed in LATTICE_WIDTHS
/// (e.g. "400,1600").
fn sizes() -> Vec<(f64, f64)> {
    match std::env::var("LATTICE_WIDTHS") {
        Ok(list) => {
            SIZES.into_iter().filter(|(w, _)| list.split(',').any(|x| x.trim().parse() == Ok(*w))).collect()
        }
        Err(_) => SIZES.to_vec(),
    }
}

fn table() {
    println!("\n== Interleaved table (median ns per bead-step; ratio = baseline time / this time)");
    println!("load average before: {}; cores available to us: {:.2}", loadavg(), cores_available());
    let pool = one_thread_pool();
    for (w, h) in sizes() {
        let mut base = Baseline::new(w, h);
        let beads = base.gel.len();
        let bonds = base.bonds.pairs.len();
        // About 0.1 s per variant per round.
        let steps = (20_000_000 / beads).clamp(3, 20_000);
        let mut base1 = Baseline::new(w, h);
        let mut variants: Vec<Variant> = vec![
            (
                "baseline (library defaults)".into(),
                Box::new(move |n| {
                    timed(n, || {
                        black_box(base.step());
                    })
                }),
            ),
            (
                "baseline, 1 thread".into(),
                Box::new(|n| {
                    pool.install(|| {
                        timed(n, || {
                            black_box(base1.step());
                        })
                    })
                }),
            ),
        ];
        for path in paths() {
            for threads in [1, 2] {
                let mut f = Fused::new(w, h, threads, path, Threading::SpinBarrier);
                variants.push((
                    format!("fused {path}, {threads} thread(s)"),
                    Box::new(move |n| {
                        timed(n, || {
                            black_box(f.step());
                        })
                    }),
                ));
            }
        }
        let rounds = interleave(&mut variants, beads, steps, 7);
        let ns = &rounds.ns;
        let store = Fused::new(w, h, 1, SimdPath::Scalar, Threading::SpinBarrier);
        println!(
            "\n{beads} beads ({bonds} bonds, W = {w}, H = {h}); store {:.1} bytes/bead, kernel scratch {} kB; {steps} steps per variant per round, {}",
            store.store.bytes_per_bead(),
            store.kernel.scratch_bytes() / 1024,
            describe(&rounds)
        );
        println!("{:<32} {:>12} {:>14} {:>10}", "variant", "ns/bead-step", "Mbead-steps/s", "speed-up");
        for ((name, _), t) in variants.iter().zip(ns) {
            println!("{name:<32} {t:>12.2} {:>14.1} {:>9.2}x", 1e3 / t, ns[0] / t);
        }
    }
    println!("load average after: {}; cores available to us: {:.2}", loadavg(), cores_available());
}

/// The per-step cost of each way of running two bands, where the sweep's work is ~0 (a gel
/// of 3 rows of 9 beads) and on the paper's gel.
fn barrier_cost() {
    println!("\n== Rayon scopes vs the spin barrier (median us per step, interleaved)");
    println!("cores available to us: {:.2}", cores_available());
    let best = SimdPath::best();
    for (w, h) in [(8.0, 1.8), (100.0, 40.0)] {
        let beads = lattice(w, h).pos.len();
        let mut variants: Vec<Variant> = Vec::new();
        for (threads, how) in
            [(1, Threading::SpinBarrier), (2, Threading::SpinBarrier), (2, Threading::Rayon)]
        {
            let mut f = Fused::new(w, h, threads, best, how);
            variants.push((
                format!("{threads} thread(s), {how:?}"),
                Box::new(move |n| {
                    timed(n, || {
                        black_box(f.step());
                    })
                }),
            ));
        }
        let steps = if beads < 100 { 20_000 } else { 4_000 };
        let rounds = interleave(&mut variants, beads, steps, 9);
        println!("{beads} beads ({best}), {}:", describe(&rounds));
        for ((name, _), t) in variants.iter().zip(&rounds.ns) {
            println!("  {name:<26} {:>8.2} us/step", t * beads as f64 / 1e3);
        }
    }
}

/// Two simulations' kernels at once, each in its own thread (a sweep's two workers on this
/// 2-core machine): 1 thread each, or 2 threads each (oversubscribed 2x).
fn oversubscribed() {
    println!("\n== Two kernels at once on the 4.7k gel (wall time of both doing 4000 steps)");
    let best = SimdPath::best();
    for (threads, how) in [(1, Threading::SpinBarrier), (2, Threading::SpinBarrier), (2, Threading::Rayon)] {
        let mut walls = Vec::new();
        for _ in 0..3 {
            let t = Instant::now();
            std::thread::scope(|s| {
                for _ in 0..2 {
                    s.spawn(move || {
                        let mut f = Fused::new(100.0, 40.0, threads, best, how);
                        for _ in 0..4000 {
                            black_box(f.step());
                        }
                    });
                }
            });
            walls.push(t.elapsed().as_secs_f64());
        }
        println!("  {threads} thread(s) each, {how:?}: {:.3} s (median of 3)", median(walls));
    }
}

/// The sqrt and division of a bond alone (1 / sqrt(r2)), per path, in ns per bond: against
/// the step's ns per bead (about 2.9 bonds per bead) it gives the share of the step they take.
fn divider_share() {
    println!("\n== sqrt + division alone (ns per bond, interleaved medians)");
    let r2: Vec<f64> = (0..3072).map(|i| 0.98 + 1e-5 * i as f64).collect();
    let mut out = vec![0.0; r2.len()];
    let reps = 2000;
    let mut variants: Vec<Variant> = vec![(
        "scalar path (SSE2 pairs)".into(),
        Box::new(|n| {
            timed(n, || {
                for (o, &r) in out.iter_mut().zip(&r2) {
                    *o = 1.0 / r.sqrt();
                }
                black_box(&mut out);
            })
        }),
    )];
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        #[target_feature(enable = "avx2")]
        unsafe fn avx2(r2: &[f64], out: &mut [f64]) {
            let one = _mm256_set1_pd(1.0);
            for (o, r) in out.chunks_exact_mut(4).zip(r2.chunks_exact(4)) {
                _mm256_storeu_pd(
                    o.as_mut_ptr(),
                    _mm256_div_pd(one, _mm256_sqrt_pd(_mm256_loadu_pd(r.as_ptr()))),
                );
            }
        }
        #[cfg(cheerios_avx512)] // see build.rs
        #[allow(clippy::incompatible_msrv)]
        #[target_feature(enable = "avx512f")]
        unsafe fn avx512(r2: &[f64], out: &mut [f64]) {
            let one = _mm512_set1_pd(1.0);
            for (o, r) in out.chunks_exact_mut(8).zip(r2.chunks_exact(8)) {
                _mm512_storeu_pd(
                    o.as_mut_ptr(),
                    _mm512_div_pd(one, _mm512_sqrt_pd(_mm512_loadu_pd(r.as_ptr()))),
                );
            }
        }
        let (r2a, mut oa) = (r2.clone(), vec![0.0; r2.len()]);
        #[cfg(cheerios_avx512)]
        let (r2b, mut ob) = (r2.clone(), vec![0.0; r2.len()]);
        if SimdPath::Avx2.is_available() {
            variants.push((
                "avx2".into(),
                Box::new(move |n| timed(n, || unsafe { avx2(&r2a, black_box(&mut oa)) })),
            ));
        }
        if SimdPath::Avx512.is_available() {
            variants.push((
                "avx512".into(),
                Box::new(move |n| timed(n, || unsafe { avx512(&r2b, black_box(&mut ob)) })),
            ));
        }
    }
    let rounds = interleave(&mut variants, 3072, reps, 7);
    for ((name, _), t) in variants.iter().zip(&rounds.ns) {
        println!("  {name:<26} {t:>6.3} ns per bond, {:>6.2} ns per bead (2.94 bonds)", t * 2.94);
    }
}

fn main() {
    let which = std::env::var("LATTICE_BENCH").unwrap_or_default();
    println!(
        "SIMD paths available: {:?}; machine: {} cores",
        paths(),
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    match which.as_str() {
        "probe" => {
            for _ in 0..5 {
                println!("cores available to us: {:.2}", cores_available());
            }
        }
        "table" => table(),
        "threads" => {
            barrier_cost();
            oversubscribed();
        }
        "divider" => divider_share(),
        _ => {
            if which != "rest" {
                let mut c = Criterion::default().configure_from_args();
                gel_step(&mut c);
                threads(&mut c);
                c.final_summary();
            }
            if which != "criterion" {
                table();
                barrier_cost();
                oversubscribed();
                divider_share();
            }
        }
    }
}
