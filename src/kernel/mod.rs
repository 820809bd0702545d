//! The structured lattice kernel: bond forces of a triangular or square lattice gel (2D) or an
//! FCC slab (3D, `LatticeKernel::fcc`) and the damped leap-frog, fused into one sweep over the
//! rows of a `gel::store::BeadStore`, on SIMD lanes chosen at run time and on one band of rows
//! per thread, with outputs that are byte-identical whatever the path and the thread count.
//! Both dimensions run the same sweep (`sweep`), generic over the plan's links per row and the
//! number of components; the summation order below is stated for 2D, and is in both one rule:
//! a bead's bonds by the key (class of dy, dz, dx) of the neighbour (`plan`).
//!
//! - `params`: the parameter and option types every file below uses (the lowest file);
//! - `plan`: the implicit topology (the links of each row: the half stencil), derived from the
//!   bond list and checked to give each bond once;
//! - `lanes`: eight f64 lanes, the unit the sweep is written in; `scalar`, `avx2`, `avx512`
//!   implement it;
//! - `sweep`: the fused sweep (each block's bonds, then its gather and leap-frog update);
//! - `schedule`: each band's rows in sweep order, which updates wait, each row's buffer slot;
//! - `bands`: the band split, persistent workers, the barrier between phases;
//! - `tuner`: the thread count when the caller leaves it to the engine, timed on the run;
//! - `divider`: the square root and division throughput that bounds the sweep (for `bench`);
//! - `reference`: the generic bond-list kernel in the canonical order (the tests' reference).
//!
//! # Physics
//! Per bond U(r) = K/2 (r - l)^2 - (L/r)^6, l = L (straight) or sqrt 2 L (square diagonals),
//! with `force::bond`'s expression (one correctly rounded sqrt, one division). The step is
//! `integrate::leapfrog`'s: v = (keep v + kick F) * mobility, x += dt v.
//!
//! # Summation order (the determinism contract)
//! Each bond's force f is computed once, on its owner (the lower bead, or the left one in a
//! row; across a periodic seam the row's last bead owns the bond to its first); the other end
//! receives -f (subtracting f, which IEEE defines as adding -f). Bead i's force is
//!
//! ```text
//! F = ((((0 + b_1) + b_2) + ... + b_m) + external_i) + body
//! ```
//!
//! where b_1..b_m are its bonds in canonical order: neighbours in the row below by increasing
//! x, then the left and the right neighbour, then the row above by increasing x (x measured by
//! minimum image on a periodic gel); triangular: down-left, down-right, left, right, up-left,
//! up-right; square: the three below, left, right, the three above. Missing bonds (walls)
//! are skipped, which is the same as adding +0 since the sum starts at +0 and so is never -0.
//! `external_i` is what other terms added to the store this step, `body` the uniform body
//! force. Energy: per row, eight lane sums (lane = column mod 8) of the owned bonds' energies,
//! each bead's in the order right, then the up types by x, columns in increasing order; the row
//! is lane 0 + lane 1 + ... + lane 7 in that order, and the total adds rows bottom up.
//!
//! Compared with `BondTerm` today: on a non-periodic gel of up to two of its blocks (8,192
//! beads, so the paper's 4.7k gel) each bead receives its bonds in exactly this order (bonds
//! sorted by first bead; a test checks the bits); on bigger gels its even-then-odd block
//! phases make the beads at the start of every even block from the third on receive their
//! bonds from the block below last; on periodic gels the seam bonds come in id order rather
//! than x order (a row's last bead gets its seam bond to the row's first bead before its left
//! neighbour's; an unshifted row's first bead gets its two lower neighbours in id order).
//! Energies are summed differently (per block in bond order).
//!
//! # Step contract
//! Before `LatticeKernel::step`, other terms (coupling, cohesion, friction reactions) add
//! their step-n forces, computed from x(n), into the store (`BeadStore::add_force`). The step
//! computes the bonds at x(n), adds those forces and the body force as above, updates v and x,
//! and leaves the accumulator zeroed. It returns the step's largest displacement dt |v| and its
//! bead (a NaN ranks above everything, ties go to the lower id). `evaluate` computes the same
//! forces (the same bits) and the energy without moving anything.
//!
//! # SIMD
//! `SimdPath` picks the instruction set: by default the best the CPU has
//! (`is_x86_feature_detected!`), overridden by `CHEERIOS_SIMD=scalar|avx2|avx512` or
//! `KernelOptions::simd`. Every path uses only exactly rounded operations in the same order.
//! `std::arch` rather than a SIMD crate: the sweep needs about twenty operations per width,
//! `std::simd` is not stable, and the wrappers here keep FMA and approximations out by
//! construction. The AVX-512 intrinsics are stable from Rust 1.89 (`build.rs`); on older
//! compilers and on other architectures only the scalar path exists.

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
mod avx2;
#[cfg(all(any(target_arch = "x86", target_arch = "x86_64"), cheerios_avx512))]
// The crate supports Rust 1.85; `build.rs` enables this module from 1.89 on, where its
// intrinsics are stable.
#[allow(clippy::incompatible_msrv)]
mod avx512;
mod bands;
pub mod divider;
mod lanes;
mod params;
mod plan;
pub mod reference;
mod scalar;
mod schedule;
mod sweep;
mod tuner;

use rapier2d_f64::math::Vector;

pub use params::{
    auto_threads, BondParams, KernelError, KernelOptions, Leapfrog, SimdPath, StepReport, Threading,
    SIMD_ENV, TWO_THREADS_FROM,
};
pub use tuner::ThreadTrial;

use crate::gel::fcc::FccSlab;
use crate::gel::lattice::Lattice;
use crate::gel::store::{row_slots, slots_of, Aligned, BeadStore, RowSlots, FCC_GHOSTS};
use plan::Plan;
use sweep::{Arrays, Best, Job, Mode, Phase, RowBonds, Scalars};

/// The structured row-sweep kernel for one gel (a 2D lattice or an FCC slab): bond forces and
/// the fused leap-frog.
pub struct LatticeKernel {
    plan: Plan,
    slots: Vec<RowSlots>,
    scalars: Scalars,
    simd: SimdPath,
    threading: Threading,
    /// The band cut in use, and the other one a tuned kernel switches to.
    bands: Bands,
    spare: Option<Bands>,
    /// Set when the engine chooses the thread count (`KernelOptions::tune_threads`).
    tuner: Option<tuner::Tuner>,
    /// The row of zeros a missing link reads.
    zeros: Aligned,
    row_energy: Vec<f64>,
}

/// The gel cut into bands for some thread count: each band's schedule and buffers, and the
/// workers that run them.
struct Bands {
    /// Each band's order of rows, deferred updates and buffer slots.
    schedule: Vec<schedule::BandSchedule>,
    /// Per band: its buffer slots in one allocation.
    buffers: Vec<Aligned>,
    /// Each row's buffers in them.
    row_bonds: Vec<RowBonds>,
    best: Vec<Best>,
    pool: Option<bands::Pool>,
}

impl Bands {
    /// The bands of `plan` on `threads` threads (at most one per layer), workers started.
    fn new(plan: &Plan, threads: usize, threading: Threading) -> Bands {
        let schedule = schedule::Schedule::new(plan, threads.max(1));
        let cap = RowBonds::capacity(plan.max_stride);
        let row_len = plan.stencil.links() * plan.stencil.dims() * cap;
        let mut buffers: Vec<Aligned> =
            schedule.bands.iter().map(|b| Aligned::zeros(b.slots.max(1) * row_len)).collect();
        let bases: Vec<*mut f64> = buffers.iter_mut().map(|b| b.as_mut_ptr()).collect();
        // SAFETY: each slot lies inside its band's allocation of `slots` rows.
        let row_bonds = (schedule.slot_of.iter())
            .map(|&(band, slot)| RowBonds { base: unsafe { bases[band].add(slot * row_len) }, cap })
            .collect();
        let n = schedule.bands.len();
        Bands {
            schedule: schedule.bands,
            buffers,
            row_bonds,
            best: vec![Best::NONE; n],
            pool: (n > 1).then(|| bands::Pool::new(n, threading)),
        }
    }

    fn threads(&self) -> usize {
        self.schedule.len()
    }
}

// SAFETY: `row_bonds` points into `buffers`' heap allocations, owned by the kernel and never shared
// outside a call; the pool's workers only touch them during a call.
unsafe impl Send for LatticeKernel {}

impl LatticeKernel {
    /// A kernel for this lattice, if its stencil reproduces the lattice's bonds exactly.
    pub fn new(lattice: &Lattice, bonds: BondParams, options: KernelOptions) -> Result<Self, KernelError> {
        Self::with_plan(Plan::new(lattice)?, row_slots(&lattice.rows), bonds, options)
    }

    /// A kernel for this FCC slab (3D), if its stencil reproduces the slab's bonds exactly.
    pub fn fcc(slab: &FccSlab, bonds: BondParams, options: KernelOptions) -> Result<Self, KernelError> {
        let slots = slots_of(slab.rows.iter().map(|r| (r.first, r.len)), FCC_GHOSTS);
        Self::with_plan(Plan::fcc(slab)?, slots, bonds, options)
    }

    fn with_plan(
        plan: Plan,
        slots: Vec<RowSlots>,
        bonds: BondParams,
        options: KernelOptions,
    ) -> Result<Self, KernelError> {
        let scalars = Scalars {
            stiffness: bonds.stiffness,
            l6: bonds.lj_length.powi(6),
            bond_length: bonds.bond_length,
            period_x: plan.period_x.unwrap_or(0.0),
            period_z: plan.period_z.unwrap_or(0.0),
            dt: 0.0,
            keep: 0.0,
            kick: 0.0,
            body: [0.0; 3],
            ghosts: plan.ghosts,
        };
        let bands = Bands::new(&plan, options.threads, options.threading);
        let mut kernel = LatticeKernel {
            slots,
            row_energy: vec![0.0; plan.rows.len()],
            // Read as an incoming link's components, `cap` apart.
            zeros: Aligned::zeros(plan.stencil.dims() * RowBonds::capacity(plan.max_stride)),
            plan,
            scalars,
            simd: SimdPath::resolve(options.simd)?,
            threading: options.threading,
            bands,
            spare: None,
            tuner: None,
        };
        if options.tune_threads && kernel.bands.threads() > 1 {
            kernel.tuner = Some(tuner::Tuner::new(kernel.bands.threads()));
        }
        Ok(kernel)
    }

    /// The SIMD path in use.
    pub fn simd(&self) -> SimdPath {
        self.simd
    }

    /// Components per bead: 2, or 3 for an FCC slab.
    pub fn dims(&self) -> usize {
        self.plan.stencil.dims()
    }

    /// Bond evaluations per step, counted in lanes: every block of every row computes each of
    /// its links on all eight lanes, padding and masked lanes included, since they occupy the
    /// divider all the same (one square root and one division each).
    pub fn bond_lanes_per_step(&self) -> usize {
        self.plan.rows.iter().map(|r| r.blocks * lanes::LANES * r.n_links).sum()
    }

    /// Threads in use (at most one per layer).
    pub fn threads(&self) -> usize {
        self.bands.threads()
    }

    /// Re-cuts the bands for `threads` threads (and starts their workers) from the next step
    /// on; the engine no longer chooses the count.
    pub fn set_threads(&mut self, threads: usize) {
        self.tuner = None;
        self.switch_to(threads.max(1));
    }

    /// The last thread trial of a kernel whose thread count the engine chooses.
    pub fn thread_trial(&self) -> Option<ThreadTrial> {
        self.tuner.as_ref().and_then(|t| t.last_trial())
    }

    /// Runs on `threads` threads from now on, swapping in the spare cut if it has them.
    fn switch_to(&mut self, threads: usize) {
        let wanted = schedule::Schedule::bands_for(&self.plan, threads);
        if wanted == self.bands.threads() {
            return;
        }
        let next = match self.spare.take() {
            Some(spare) if spare.threads() == wanted => spare,
            _ => Bands::new(&self.plan, threads, self.threading),
        };
        self.spare = Some(std::mem::replace(&mut self.bands, next));
    }

    /// The bonds of the stencil: ids (a < b) and rest length in bond lengths, in sweep order.
    pub fn bonds(&self) -> Vec<([u32; 2], f64)> {
        self.plan.bonds()
    }

    /// Bytes of scratch the kernel holds (bond buffers, per-row tables), independent of the
    /// gel's depth except for the per-row tables.
    pub fn scratch_bytes(&self) -> usize {
        [Some(&self.bands), self.spare.as_ref()]
            .into_iter()
            .flatten()
            .flat_map(|b| &b.buffers)
            .map(|b| b.bytes())
            .sum::<usize>()
            + self.zeros.bytes()
            + self.plan.rows.len()
                * (std::mem::size_of::<plan::RowPlan>() + 8 + std::mem::size_of::<RowSlots>())
    }

    /// One step of a 2D gel (see the module docs, "Step contract").
    pub fn step(
        &mut self,
        store: &mut BeadStore,
        leapfrog: &Leapfrog,
        body: Vector,
        energy: bool,
    ) -> StepReport {
        self.step_3d(store, leapfrog, [body.x, body.y, 0.0], energy)
    }

    /// One step (see the module docs, "Step contract"); `body` in x, y, z (z unused in 2D).
    pub fn step_3d(
        &mut self,
        store: &mut BeadStore,
        leapfrog: &Leapfrog,
        body: [f64; 3],
        energy: bool,
    ) -> StepReport {
        if let Some(tuner) = &mut self.tuner {
            let threads = tuner.tick(std::time::Instant::now());
            let trial = tuner.in_trial();
            self.switch_to(threads);
            for bands in std::iter::once(&self.bands).chain(&self.spare) {
                if let Some(pool) = &bands.pool {
                    pool.stay_awake(trial);
                }
            }
        }
        let scalars =
            Scalars { dt: leapfrog.dt, keep: leapfrog.keep, kick: leapfrog.kick, body, ..self.scalars };
        self.run(store, scalars, if energy { Mode::StepWithEnergy } else { Mode::Step });
        // Ghosts take the new positions only now: during the sweep no thread may write a slot
        // another thread can read.
        store.sync_ghosts();
        let mut best = Best::NONE;
        for b in &self.bands.best {
            best.merge(*b);
        }
        StepReport {
            max_displacement: best.speed2.sqrt() * leapfrog.dt,
            bead: best.id,
            energy: energy.then(|| self.total_energy()),
        }
    }

    /// Forces at the current positions of a 2D gel (bonds, then the store's external forces,
    /// then `body`: the bits a step would use) into `forces`, in id order; returns the bond
    /// energy. The external accumulator is consumed (zeroed); positions and velocities are
    /// untouched.
    pub fn evaluate(&mut self, store: &mut BeadStore, body: Vector, forces: &mut [Vector]) -> f64 {
        assert!(self.dims() == 2 && forces.len() == store.len(), "one 2D force per bead");
        let scalars = Scalars { body: [body.x, body.y, 0.0], ..self.scalars };
        self.run(store, scalars, Mode::Evaluate(forces.as_mut_ptr()));
        self.total_energy()
    }

    /// `evaluate` for a 3D gel.
    pub fn evaluate_3d(&mut self, store: &mut BeadStore, body: [f64; 3], forces: &mut [[f64; 3]]) -> f64 {
        assert!(self.dims() == 3 && forces.len() == store.len(), "one 3D force per bead");
        let scalars = Scalars { body, ..self.scalars };
        self.run(store, scalars, Mode::Evaluate3(forces.as_mut_ptr()));
        self.total_energy()
    }

    fn total_energy(&self) -> f64 {
        let mut e = 0.0;
        for r in &self.row_energy {
            e += r;
        }
        e
    }

    fn run(&mut self, store: &mut BeadStore, scalars: Scalars, mode: Mode) {
        assert!(
            store.rows() == self.slots.as_slice() && store.dims() == self.dims(),
            "the store was built for another gel"
        );
        let [pos, vel, force, mobility] = store.component_pointers();
        let arrays = Arrays { pos, vel, force, mobility };
        let job = Job {
            plan: &self.plan,
            arrays,
            scalars,
            schedule: &self.bands.schedule,
            row_bonds: &self.bands.row_bonds,
            zeros: RowBonds { base: self.zeros.as_mut_ptr(), cap: RowBonds::capacity(self.plan.max_stride) },
            row_energy: self.row_energy.as_mut_ptr(),
            best: self.bands.best.as_mut_ptr(),
            mode,
        };
        let path = self.simd;
        // SAFETY: the store matches the plan (checked above), the buffers were sized for it,
        // and the pool runs Deferred phases only after every Main phase (`bands::Pool::run`).
        let phase = |band: usize, phase: Phase| unsafe { dispatch(path, &job, band, phase) };
        let threads = self.bands.threads();
        match &mut self.bands.pool {
            None => {
                phase(0, Phase::Main);
                phase(0, Phase::Deferred)
            }
            Some(pool) => pool.run(threads, &|t| phase(t, Phase::Main), &|t| phase(t, Phase::Deferred)),
        }
    }
}

/// # Safety
/// As `sweep::run`; `path` must be available (`SimdPath::resolve` checked it).
unsafe fn dispatch(path: SimdPath, job: &Job, band: usize, phase: Phase) {
    match path {
        #[cfg(all(any(target_arch = "x86", target_arch = "x86_64"), cheerios_avx512))]
        SimdPath::Avx512 => avx512::run(job, band, phase),
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        SimdPath::Avx2 => avx2::run(job, band, phase),
        _ => scalar::run(job, band, phase),
    }
}

#[cfg(test)]
mod tests {
    use super::lanes::{Lanes, LANES};
    use super::*;
    use crate::geometry::separation;

    /// The seam's minimum image on every path, at the values where rounding conventions part:
    /// exact halves of the period (round half away from zero, as `f64::round`), just past the
    /// wrap threshold, huge values, infinities, NaN and signed zeros.
    #[test]
    fn min_image_is_separations_on_every_path() {
        let p = 10.0;
        let half_up = f64::from_bits(5.0f64.to_bits() + 1);
        let values = [
            25.0,
            -25.0,
            15.0,
            -15.0,
            35.0,
            -45.0,
            5.0,
            -5.0,
            half_up,
            -half_up,
            1e300,
            -1e17,
            0.0,
            -0.0,
            7.3,
            -9.999,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            4.999,
            95.0,
            -105.0,
            12.5,
            -2.5e15,
        ];
        let want = |x: f64| separation(Vector::ZERO, Vector::new(x, 0.0), Some(p)).x;
        for chunk in values.chunks(LANES) {
            let mut x = [0.0; LANES];
            x[..chunk.len()].copy_from_slice(chunk);
            let expected = x.map(want);
            let scalar = unsafe { scalar::Scalar::loadu(x.as_ptr()) }.min_image(p, 0.5 * p).to_array();
            let mut paths = vec![("scalar", scalar)];
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            {
                if SimdPath::Avx2.is_available() {
                    paths.push(("avx2", unsafe { avx2::min_image_of(&x, p) }));
                }
                #[cfg(cheerios_avx512)]
                if SimdPath::Avx512.is_available() {
                    paths.push(("avx512", unsafe { avx512::min_image_of(&x, p) }));
                }
            }
            for (name, got) in paths {
                for l in 0..LANES {
                    assert_eq!(
                        got[l].to_bits(),
                        expected[l].to_bits(),
                        "{name}: x = {}: {} vs {}",
                        x[l],
                        got[l],
                        expected[l]
                    );
                }
            }
        }
    }
}
