//! Threads for the sweep: the gel cut into one band per thread (`schedule`), and persistent
//! workers that run a step's two phases (every band's schedule, then each band's deferred
//! updates) with a barrier between them.
//!
//! Two ways to run them (`Threading`), measured against each other by
//! `LATTICE_BENCH=threads cargo bench --bench lattice_kernel`:
//! - `SpinBarrier` (the default): our own workers, woken through an atomic counter, meeting at
//!   a counting barrier. A waiting thread spins for `SPIN`, then mostly spins with a yield of
//!   its core every 64 rounds until `YIELD`, then parks on a condition variable, so an
//!   oversubscribed machine loses little to spinning;
//! - `Rayon`: a rayon pool of the same size, one `scope` per phase (rayon has no barrier). Kept
//!   so that the comparison can be rerun on other machines.
//!
//! Measured on the 2-core development VM (Xeon with AVX-512, shared with other jobs; only rounds
//! with two free cores counted), time per step with the AVX-512 path:
//!
//! | gel                          | 1 thread | 2, spin barrier | 2, rayon scopes |
//! |------------------------------|----------|-----------------|-----------------|
//! | 26 beads (the sync cost)     | 0.40 us  | 1.5-1.6 us      | 15-17 us        |
//! | 4,724 beads (the paper's)    | 27.4-27.9 us | 18.5 us (1.5x) | 39-41 us (0.7x) |
//!
//! Rayon's two scopes cost ~15 us a step (waking parked workers), more than half the paper
//! gel's whole step, so it loses to one thread there; the spin barrier's three hand-offs cost
//! ~1.2 us. When the second core is busy with other work both lose to one thread, and two
//! 2-thread kernels side by side (a sweep's two workers) take ~1.4x as long as two 1-thread
//! ones with either scheme: a sweep should pass one thread per simulation. A 50 us spin before
//! yielding (tried first) made that case 4.5x slower: a spinning thread holds the core its
//! descheduled partner needs.
//!
//! The caller's thread always runs band 0.

use std::cell::UnsafeCell;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering::Relaxed, Ordering::SeqCst};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::params::Threading;

/// How long a waiting thread spins before it starts yielding its core, and until when it
/// yields before it parks. A step of the paper's gel takes ~15-30 us and the engine's other
/// stages run between two steps, so a worker stays awake from step to step, and parks once
/// nothing has come for 0.3 ms.
const SPIN: Duration = Duration::from_micros(2);
const YIELD: Duration = Duration::from_micros(300);
/// How long a waiting thread yields before it parks while the pool is kept awake: longer than
/// a step of any gel that two threads are timed on, short enough that a caller who stops
/// stepping mid-trial does not leave a core busy.
const AWAKE_YIELD: Duration = Duration::from_millis(20);

/// The bands `partition` cuts `layers` layers into for `threads` threads.
pub(crate) fn band_count(layers: usize, threads: usize) -> usize {
    threads.clamp(1, layers.max(1))
}

/// Consecutive ranges of `layers` layers, one per band, as equal as whole layers allow (a
/// gel's layers hold nearly equal bead counts); never more bands than layers.
pub(crate) fn partition(layers: usize, threads: usize) -> Vec<(usize, usize)> {
    let (n, bands) = (layers, band_count(layers, threads));
    (0..bands).map(|t| (n * t / bands, n * (t + 1) / bands)).collect()
}

/// A pool that runs two-phase jobs on `threads` threads (the caller and `threads - 1` workers).
pub(crate) enum Pool {
    Spin(SpinPool),
    Rayon(rayon::ThreadPool),
}

impl Pool {
    pub(crate) fn new(threads: usize, how: Threading) -> Pool {
        match how {
            Threading::SpinBarrier => Pool::Spin(SpinPool::new(threads)),
            Threading::Rayon => Pool::Rayon(
                rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a rayon pool"),
            ),
        }
    }

    /// Keeps idle workers from parking while `on` (they yield their core instead): a parked
    /// worker that is woken tends to be placed on its waker's core, and shares it until the
    /// scheduler moves one of them, which a thread trial (`kernel::tuner`) would time as the
    /// second band's cost.
    pub(crate) fn stay_awake(&self, on: bool) {
        if let Pool::Spin(p) = self {
            p.shared.awake.store(on, Relaxed);
        }
    }

    /// Runs `first(t)` for every thread t, then, once all have returned, `second(t)`.
    pub(crate) fn run(
        &mut self,
        threads: usize,
        first: &(dyn Fn(usize) + Sync),
        second: &(dyn Fn(usize) + Sync),
    ) {
        match self {
            Pool::Spin(p) => p.run(&|t: usize, sync: &Barrier| {
                first(t);
                sync.wait();
                second(t);
            }),
            Pool::Rayon(p) => p.install(|| {
                rayon::scope(|s| {
                    for t in 1..threads {
                        s.spawn(move |_| first(t));
                    }
                    first(0);
                });
                rayon::scope(|s| {
                    for t in 1..threads {
                        s.spawn(move |_| second(t));
                    }
                    second(0);
                });
            }),
        }
    }
}

type Task<'a> = dyn Fn(usize, &Barrier) + Sync + 'a;

struct Shared {
    threads: usize,
    /// Jobs started so far; a worker runs job e when it sees the count reach e.
    epoch: AtomicU64,
    /// The current job, valid while a job runs (the caller waits for every worker to finish).
    task: UnsafeCell<*const Task<'static>>,
    /// Arrivals at barriers so far (all threads), and workers finished so far.
    arrived: AtomicU64,
    finished: AtomicU64,
    quit: AtomicBool,
    /// While set, waiting threads yield for up to `AWAKE_YIELD` before parking (`Pool::stay_awake`).
    awake: AtomicBool,
    sleepers: AtomicUsize,
    lock: Mutex<()>,
    wake: Condvar,
}

// SAFETY: `task` is written by the caller only between jobs (no worker reads it then) and read
// by workers only while a job runs; the epoch counter orders the two (SeqCst).
unsafe impl Sync for Shared {}
unsafe impl Send for Shared {}

impl Shared {
    /// Waits for `ready`: spins, then yields, then parks.
    fn wait_until(&self, ready: impl Fn() -> bool) {
        let start = Instant::now();
        let mut spins = 0u32;
        while !ready() {
            spins = spins.wrapping_add(1);
            if spins % 64 != 0 {
                std::hint::spin_loop();
                continue;
            }
            let waited = start.elapsed();
            if waited < SPIN {
                std::hint::spin_loop();
            } else if waited < YIELD || (waited < AWAKE_YIELD && self.awake.load(Relaxed)) {
                std::thread::yield_now();
            } else {
                let mut guard = self.lock.lock().unwrap_or_else(|e| e.into_inner());
                self.sleepers.fetch_add(1, SeqCst);
                while !ready() {
                    guard = self.wake.wait(guard).unwrap_or_else(|e| e.into_inner());
                }
                self.sleepers.fetch_sub(1, SeqCst);
                return;
            }
        }
    }

    /// Wakes parked threads after a change they may be waiting for (made with SeqCst, so that
    /// either they see it before parking or we see them parked).
    fn notify(&self) {
        if self.sleepers.load(SeqCst) > 0 {
            let _guard = self.lock.lock().unwrap_or_else(|e| e.into_inner());
            self.wake.notify_all();
        }
    }
}

/// A thread's handle on the barrier of the current job.
pub(crate) struct Barrier<'a> {
    shared: &'a Shared,
    /// Barriers this thread has passed since the pool started.
    passed: std::cell::Cell<u64>,
}

impl Barrier<'_> {
    /// Returns once every thread of the pool has called it as many times.
    pub(crate) fn wait(&self) {
        let target = (self.passed.get() + 1) * self.shared.threads as u64;
        self.passed.set(self.passed.get() + 1);
        self.shared.arrived.fetch_add(1, SeqCst);
        self.shared.notify();
        self.shared.wait_until(|| self.shared.arrived.load(SeqCst) >= target);
    }
}

pub(crate) struct SpinPool {
    shared: Arc<Shared>,
    workers: Vec<JoinHandle<()>>,
    passed: u64,
}

impl SpinPool {
    pub(crate) fn new(threads: usize) -> SpinPool {
        let shared = Arc::new(Shared {
            threads,
            epoch: AtomicU64::new(0),
            task: UnsafeCell::new(std::ptr::null::<fn(usize, &Barrier)>() as *const Task<'static>),
            arrived: AtomicU64::new(0),
            finished: AtomicU64::new(0),
            quit: AtomicBool::new(false),
            awake: AtomicBool::new(false),
            sleepers: AtomicUsize::new(0),
            lock: Mutex::new(()),
            wake: Condvar::new(),
        });
        let workers = (1..threads)
            .map(|t| {
                let shared = Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("cheerios-band-{t}"))
                    .spawn(move || worker(&shared, t))
                    .expect("spawning a band worker")
            })
            .collect();
        SpinPool { shared, workers, passed: 0 }
    }

    /// Runs `task(t, barrier)` on every thread t (t = 0 here) and returns when all are done.
    /// A panic inside a task aborts the process: the other threads hold pointers into the
    /// caller's data and cannot be unwound safely.
    pub(crate) fn run(&mut self, task: &Task<'_>) {
        let s = &*self.shared;
        let epoch = s.epoch.load(SeqCst) + 1;
        // SAFETY: no job runs now (the last `run` waited for every worker), and the pointer is
        // only used until this function returns, while `task` is borrowed.
        unsafe { *s.task.get() = std::mem::transmute::<*const Task<'_>, *const Task<'static>>(task) };
        s.epoch.store(epoch, SeqCst);
        s.notify();
        let sync = Barrier { shared: s, passed: std::cell::Cell::new(self.passed) };
        abort_on_panic(|| task(0, &sync));
        self.passed = sync.passed.get();
        let workers = (s.threads - 1) as u64;
        s.wait_until(|| s.finished.load(SeqCst) >= epoch * workers);
    }
}

fn worker(s: &Shared, t: usize) {
    let sync = Barrier { shared: s, passed: std::cell::Cell::new(0) };
    let mut seen = 0;
    loop {
        s.wait_until(|| s.epoch.load(SeqCst) > seen || s.quit.load(SeqCst));
        if s.quit.load(SeqCst) {
            return;
        }
        seen += 1;
        // SAFETY: set before the epoch was published, valid until we report finished.
        let task = unsafe { &**s.task.get() };
        abort_on_panic(|| task(t, &sync));
        s.finished.fetch_add(1, SeqCst);
        s.notify();
    }
}

fn abort_on_panic(f: impl FnOnce()) {
    if std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).is_err() {
        eprintln!("cheerios: a band of the lattice kernel panicked; aborting");
        std::process::abort();
    }
}

impl Drop for SpinPool {
    fn drop(&mut self) {
        self.shared.quit.store(true, SeqCst);
        self.shared.notify();
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_cover_the_layers_in_order_and_balance_them() {
        for (layers, threads) in [(47, 2), (47, 3), (3, 3), (2, 4), (1, 2)] {
            let b = partition(layers, threads);
            assert_eq!(b.len(), threads.min(layers));
            assert_eq!(b[0].0, 0);
            assert_eq!(b.last().unwrap().1, layers);
            assert!(b.windows(2).all(|w| w[0].1 == w[1].0 && w[0].0 < w[0].1), "{b:?}");
            let sizes: Vec<usize> = b.iter().map(|(lo, hi)| hi - lo).collect();
            assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1, "{b:?}");
        }
    }

    #[test]
    fn spin_pool_runs_every_thread_and_orders_the_phases() {
        let mut pool = SpinPool::new(3);
        for _ in 0..200 {
            let counter = AtomicUsize::new(0);
            let seen = [AtomicUsize::new(0), AtomicUsize::new(0), AtomicUsize::new(0)];
            pool.run(&|t, sync| {
                counter.fetch_add(1, SeqCst);
                sync.wait();
                // After the barrier every thread has done the first phase.
                seen[t].store(counter.load(SeqCst), SeqCst);
            });
            assert!(seen.iter().all(|s| s.load(SeqCst) == 3));
        }
    }
}
