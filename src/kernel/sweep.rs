//! The fused sweep, written once over `Lanes` and the stencil (`plan`), compiled for each
//! instruction set, each stencil (`T` links a row, `D` components) and each periodicity.
//!
//! Each band walks its `schedule` (which rows, in which order, which updates wait, which
//! buffers), each row eight columns (one block) at a time. For block b of row j, `bonds_block`
//! computes the bonds its beads own (the row's links: the half stencil) and stores each bond's
//! force on its owner in the row's bond buffers, indexed by the owner's column. Once every
//! row that bonds to row j has done so, `finalize_block` gathers each bead's force in the
//! canonical order (incoming links subtracted, then the row's own links added, each in
//! `plan`'s order), adds the external and body forces, and either applies the leap-frog
//! update (a step) or writes the force out (an evaluation). A `Fused` row does this for each
//! block right behind its bonds, so that the update's memory traffic overlaps the next
//! block's divisions; on an x-periodic row block 0 goes last (its left neighbour's bond
//! crosses the seam and is computed in the last block). Rows bonded to from another band wait
//! for the barrier (`Phase::Deferred`) and read that band's buffers.
//!
//! A link a row lacks reads a shared buffer of zeros. Every bead's force is the same
//! expression on every path, band split and order, hence the same bits.
//!
//! Memory discipline between threads: bond loads in a row's first and last block are masked
//! to the lanes that hold each bond, the gather's loads stay inside the row's own slots (its
//! beads and spare slots), and stores to the store are masked to the row's beads; spare and
//! ghost slots are written by nobody during a sweep (the caller refreshes ghosts after it). So
//! no thread reads a slot another thread may be writing.

// Index loops over the const component count D and link count T are the sweep's shape: they
// unroll, and the same index reaches a position, a buffer and an array of lanes.
#![allow(clippy::needless_range_loop)]

use rapier2d_f64::math::Vector;

use super::lanes::{prefetch, range_bits, Lanes, LANES};
use super::plan::{Plan, RowPlan, Stencil};
use super::schedule::{Action, BandSchedule};

/// The store's arrays, indexed by slot (the z arrays are used only in 3D).
#[derive(Clone, Copy)]
pub(crate) struct Arrays {
    /// Positions, velocities, external forces, mobility factors: x, y, z each.
    pub pos: [*mut f64; 3],
    pub vel: [*mut f64; 3],
    pub force: [*mut f64; 3],
    pub mobility: [*mut f64; 3],
}

/// The bond buffers of one row: `D T` arrays of `cap` f64 (each link's components in turn),
/// column 0 at offset `LANES` so that column -1 exists. Entry c of an array is the force of
/// that bond on the bead in column c (+0 where the bond does not exist); columns -1 and `len`
/// hold the seam's ghosts on an x-periodic gel and +0 otherwise.
#[derive(Clone, Copy)]
pub(crate) struct RowBonds {
    pub base: *mut f64,
    pub cap: usize,
}

impl RowBonds {
    /// Column 0 of array k.
    #[inline(always)]
    unsafe fn col0(self, k: usize) -> *mut f64 {
        self.base.add(k * self.cap + LANES)
    }

    /// f64 per array for rows of at most `max_stride` slots.
    pub(crate) fn capacity(max_stride: usize) -> usize {
        max_stride + 2 * LANES
    }
}

/// The step's numbers: bond parameters, the leap-frog's coefficients, the body force.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Scalars {
    pub stiffness: f64,
    pub l6: f64,
    pub bond_length: f64,
    pub period_x: f64,
    pub period_z: f64,
    pub dt: f64,
    pub keep: f64,
    pub kick: f64,
    pub body: [f64; 3],
    /// Ghost slots per side of a row (`Plan::ghosts`).
    pub ghosts: usize,
}

struct Consts<V> {
    k: V,
    half_k: V,
    six: V,
    one: V,
    minus_one: V,
    l6: V,
    bond_length: f64,
    period: [f64; 2],
    half_period: [f64; 2],
    dt: V,
    keep: V,
    kick: V,
    body: [V; 3],
    ghosts: usize,
}

impl<V: Lanes> Consts<V> {
    #[inline(always)]
    fn new(s: &Scalars) -> Self {
        Consts {
            k: V::splat(s.stiffness),
            half_k: V::splat(0.5 * s.stiffness),
            six: V::splat(6.0),
            one: V::splat(1.0),
            minus_one: V::splat(-1.0),
            l6: V::splat(s.l6),
            bond_length: s.bond_length,
            period: [s.period_x, s.period_z],
            half_period: [0.5 * s.period_x, 0.5 * s.period_z],
            dt: V::splat(s.dt),
            keep: V::splat(s.keep),
            kick: V::splat(s.kick),
            body: [V::splat(s.body[0]), V::splat(s.body[1]), V::splat(s.body[2])],
            ghosts: s.ghosts,
        }
    }
}

/// The largest squared speed of a step and its bead, in the order the engine wants: NaN above
/// everything, then larger; ties go to the lower id.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Best {
    pub speed2: f64,
    pub id: usize,
}

impl Best {
    pub(crate) const NONE: Best = Best { speed2: -1.0, id: usize::MAX };

    pub(crate) fn ranks_above(&self, o: &Best) -> bool {
        let (s, b) = (self.speed2, o.speed2);
        if s.is_nan() != b.is_nan() {
            return s.is_nan();
        }
        if s.is_nan() || s == b {
            return self.id < o.id;
        }
        s > b
    }

    pub(crate) fn merge(&mut self, o: Best) {
        if o.ranks_above(self) {
            *self = o;
        }
    }
}

#[derive(Clone, Copy)]
pub(crate) enum Mode {
    Step,
    StepWithEnergy,
    /// Forces into this id-indexed array (2D), no update.
    Evaluate(*mut Vector),
    /// Forces into this id-indexed array (3D), no update.
    Evaluate3(*mut [f64; 3]),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Phase {
    /// The band's schedule: every row's bonds, and the updates that need nothing from
    /// another band.
    Main,
    /// The band's deferred updates, once every band has finished `Main`.
    Deferred,
}

/// One sweep's shared description; each band works on its own layers and buffers.
pub(crate) struct Job<'a> {
    pub plan: &'a Plan,
    pub arrays: Arrays,
    pub scalars: Scalars,
    /// Each band's schedule.
    pub schedule: &'a [BandSchedule],
    /// Each row's bond buffers (its slot in its band's buffers).
    pub row_bonds: &'a [RowBonds],
    /// A row of zeros, read for the links a row lacks (never written).
    pub zeros: RowBonds,
    /// Per row (written when energy is asked for).
    pub row_energy: *mut f64,
    /// Per band.
    pub best: *mut Best,
    pub mode: Mode,
}

// SAFETY: the raw pointers are only dereferenced by `run`, whose contract keeps the bands'
// accesses disjoint (see the module docs).
unsafe impl Sync for Job<'_> {}

/// Where a row's gather reads: each incoming link's x array (subtracted; component k is `k
/// cap` further), shifted so that column c is read at `+ c`, then the row's own links (added;
/// link u's component k is `(u D + k) cap` from `own`). One pointer per term, not per array:
/// fewer registers in the hot loop.
struct Gather<const T: usize> {
    incoming: [*const f64; T],
    own: *const f64,
    n_own: usize,
    cap: usize,
}

impl<const T: usize> Gather<T> {
    #[inline(always)]
    unsafe fn new<const D: usize>(job: &Job, j: usize) -> Self {
        let row = &job.plan.rows[j];
        let cur = job.row_bonds[j];
        let mut g =
            Gather { incoming: [job.zeros.col0(0); T], own: cur.col0(0), n_own: row.n_links, cap: cur.cap };
        for (t, inc) in row.incoming[..row.n_in].iter().enumerate() {
            g.incoming[t] = job.row_bonds[inc.row].col0(inc.link * D).offset(-inc.offset);
        }
        g
    }
}

/// Runs one phase of one band.
///
/// # Safety
/// The job's pointers must cover the store and buffers laid out for `job.plan`, the schedule
/// must be `Schedule::new`'s for it; `Main` phases of different bands may run at once,
/// `Deferred` phases only after every `Main` phase has returned.
#[inline(always)]
pub(crate) unsafe fn run<V: Lanes>(job: &Job, band: usize, phase: Phase) {
    macro_rules! modes {
        ($t:literal, $d:literal, $px:literal, $pz:literal) => {
            match job.mode {
                Mode::Step => run_band::<V, $t, $d, $px, $pz, false, true>(job, band, phase),
                Mode::StepWithEnergy => run_band::<V, $t, $d, $px, $pz, true, true>(job, band, phase),
                Mode::Evaluate(_) | Mode::Evaluate3(_) => {
                    run_band::<V, $t, $d, $px, $pz, true, false>(job, band, phase)
                }
            }
        };
    }
    let plan = job.plan;
    match (plan.stencil, plan.period_x.is_some(), plan.period_z.is_some()) {
        (Stencil::Triangular, false, _) => modes!(3, 2, false, false),
        (Stencil::Triangular, true, _) => modes!(3, 2, true, false),
        (Stencil::Square, false, _) => modes!(4, 2, false, false),
        (Stencil::Square, true, _) => modes!(4, 2, true, false),
        (Stencil::Fcc, false, false) => modes!(6, 3, false, false),
        (Stencil::Fcc, true, false) => modes!(6, 3, true, false),
        (Stencil::Fcc, false, true) => modes!(6, 3, false, true),
        (Stencil::Fcc, true, true) => modes!(6, 3, true, true),
    }
}

#[inline(always)]
unsafe fn run_band<
    V: Lanes,
    const T: usize,
    const D: usize,
    const PX: bool,
    const PZ: bool,
    const EN: bool,
    const STEP: bool,
>(
    job: &Job,
    band: usize,
    phase: Phase,
) {
    let c = Consts::<V>::new(&job.scalars);
    let sched = &job.schedule[band];
    let mut best = Best::NONE;
    match phase {
        Phase::Main => {
            for (i, action) in sched.main.iter().enumerate() {
                let ahead = Ahead::of::<T, D>(job, sched.main.get(i + 1));
                match *action {
                    Action::Bonds(j) => {
                        let e = sweep_row::<V, T, D, PX, PZ, EN, STEP, false>(j, job, &c, &ahead, &mut best);
                        if EN {
                            *job.row_energy.add(j) = e;
                        }
                    }
                    Action::Fused(j) => {
                        let e = sweep_row::<V, T, D, PX, PZ, EN, STEP, true>(j, job, &c, &ahead, &mut best);
                        if EN {
                            *job.row_energy.add(j) = e;
                        }
                    }
                    // Only a z-periodic layer's first row waits within a band (`schedule`);
                    // compiling the arm out elsewhere keeps the hot loop's code as small as it was.
                    Action::Finalize(j) if PZ => finalize_row::<V, T, D, STEP>(j, job, &c, &mut best),
                    Action::Finalize(_) => unreachable!("a Main-phase update waits only on a z-periodic gel"),
                }
            }
            *job.best.add(band) = best;
        }
        Phase::Deferred => {
            for &j in &sched.deferred {
                finalize_row::<V, T, D, STEP>(j, job, &c, &mut best);
            }
            (*job.best.add(band)).merge(best);
        }
    }
}

/// Energy and force on bead a of the bonds a-b in eight lanes: `force::bond`'s expression,
/// operation for operation (one square root, one division), r^2 summed x, y, then z.
#[inline(always)]
fn bond<V: Lanes, const D: usize, const PX: bool, const PZ: bool>(
    pa: &[V; 3],
    pb: &[V; 3],
    rest: V,
    c: &Consts<V>,
) -> (V, [V; 3]) {
    let mut d = [pb[0].sub(pa[0]), pb[1].sub(pa[1]), V::splat(0.0)];
    if PX {
        d[0] = d[0].min_image(c.period[0], c.half_period[0]);
    }
    let mut r2 = d[0].mul(d[0]).add(d[1].mul(d[1]));
    if D == 3 {
        d[2] = pb[2].sub(pa[2]);
        if PZ {
            d[2] = d[2].min_image(c.period[1], c.half_period[1]);
        }
        r2 = r2.add(d[2].mul(d[2]));
    }
    let inv_r = c.one.div(r2.sqrt());
    let inv_r2 = inv_r.mul(inv_r);
    let s6 = c.l6.mul(inv_r2).mul(inv_r2).mul(inv_r2);
    let stretch = r2.mul(inv_r).sub(rest);
    let coef = c.k.mul(stretch).add(c.six.mul(s6).mul(inv_r)).mul(inv_r);
    let energy = c.half_k.mul(stretch).mul(stretch).sub(s6);
    // Loops, not `map`: a closure is compiled without the caller's target features, so its
    // intrinsics would not inline.
    for v in &mut d {
        *v = v.mul(coef);
    }
    (energy, d)
}

/// A row's links as its blocks read them: the other ends' position arrays, shifted so that
/// column c's neighbour is read at `+ slot(c)`, each link's columns and rest length.
struct RowLinks<V, const T: usize, const D: usize> {
    n: usize,
    targets: [[*const f64; D]; T],
    range: [(usize, usize); T],
    rest: [V; T],
}

impl<V: Lanes, const T: usize, const D: usize> RowLinks<V, T, D> {
    #[inline(always)]
    fn new(row: &RowPlan, a: &Arrays, c: &Consts<V>) -> Self {
        let mut l = RowLinks {
            n: row.n_links.min(T),
            targets: [[a.pos[0] as *const f64; D]; T],
            range: [(0, 0); T],
            rest: [V::splat(0.0); T],
        };
        for (u, link) in row.links[..l.n].iter().enumerate() {
            for k in 0..D {
                // Pointer arithmetic only: the sweep reads these at columns of the link's range.
                l.targets[u][k] =
                    a.pos[k].wrapping_add(link.slot).wrapping_offset(link.offset - row.slot as isize);
            }
            l.range[u] = link.range;
            l.rest[u] = V::splat(link.scale * c.bond_length);
        }
        l
    }
}

/// The row the band sweeps next, as the addresses its blocks will read, for a 3D sweep: while
/// block b of this row is swept, block b of the next is asked into L2, a row (some
/// microseconds) ahead of its use. A 3D wave sweeps one row in each layer, far apart in
/// memory: more streams than the hardware prefetcher follows, and at 300k beads the kernel
/// waited on L3 (cachegrind with a 1 MB L2: 3.5 misses a bead-step against 2D's 1.0). Asking
/// for L1 instead thrashed it (a row's lines are ~30 kB). A hint only: no value changes. 2D
/// sweeps one long stream per array, which the hardware follows, and asks for nothing.
struct Ahead {
    blocks: usize,
    lines: [*const f64; Ahead::MAX],
    n: usize,
}

impl Ahead {
    /// A 3D row's own arrays (position, velocity, force, mobility: 4 x 3) and its links' other
    /// ends (6 x 3).
    const MAX: usize = 12 + 18;

    #[inline(always)]
    fn of<const T: usize, const D: usize>(job: &Job, next: Option<&Action>) -> Self {
        let mut ahead = Ahead { blocks: 0, lines: [std::ptr::null(); Ahead::MAX], n: 0 };
        let Some(Action::Bonds(j) | Action::Fused(j)) = next.copied().filter(|_| D == 3) else {
            return ahead;
        };
        let (row, a) = (&job.plan.rows[j], &job.arrays);
        ahead.blocks = row.blocks;
        let mut put = |p: *const f64| {
            ahead.lines[ahead.n] = p;
            ahead.n += 1;
        };
        for k in 0..D {
            for array in [a.pos[k], a.vel[k], a.force[k], a.mobility[k]] {
                put(array.wrapping_add(row.slot));
            }
        }
        for link in &row.links[..row.n_links.min(T)] {
            for k in 0..D {
                put(a.pos[k].wrapping_add(link.slot).wrapping_offset(link.offset));
            }
        }
        ahead
    }

    /// Asks for block `b` of the next row (nothing past its end).
    #[inline(always)]
    fn block(&self, b: usize) {
        if b < self.blocks {
            for p in &self.lines[..self.n] {
                prefetch(p.wrapping_add(b * LANES));
            }
        }
    }
}

/// The bonds row j owns, into its buffers; returns the row's energy if `EN` (lane sums in
/// column order, then the eight lanes in order). `FUSE`: each block's gather and update right
/// behind its bonds, so that the update's loads and stores overlap the next block's
/// divisions; on an x-periodic row block 0 goes last (its left neighbour's bond crosses the
/// seam and is computed in the last block). Without `FUSE` the update comes later
/// (`finalize_row`).
#[inline(always)]
unsafe fn sweep_row<
    V: Lanes,
    const T: usize,
    const D: usize,
    const PX: bool,
    const PZ: bool,
    const EN: bool,
    const STEP: bool,
    const FUSE: bool,
>(
    j: usize,
    job: &Job,
    c: &Consts<V>,
    ahead: &Ahead,
    best: &mut Best,
) -> f64 {
    let (row, a) = (&job.plan.rows[j], &job.arrays);
    let cur = job.row_bonds[j];
    let g = Gather::<T>::new::<D>(job, j);
    let links = RowLinks::<V, T, D>::new(row, a, c);
    let mut acc = V::splat(0.0);
    let mut lanes = (V::splat(-1.0), V::splat(0.0)); // per lane: largest speed^2, its column
    let last = row.blocks - 1;
    if D == 3 {
        ahead.block(0);
    }
    bonds_block::<V, T, D, PX, PZ, EN, true>(row, 0, a, cur, c, &links, &mut acc);
    if FUSE && !PX {
        finalize_block::<V, T, D, STEP, true, false>(row, 0, &g, job, c, &mut lanes);
    }
    for b in 1..last {
        if D == 3 {
            ahead.block(b);
        }
        bonds_block::<V, T, D, PX, PZ, EN, false>(row, b, a, cur, c, &links, &mut acc);
        if FUSE {
            finalize_block::<V, T, D, STEP, false, false>(row, b, &g, job, c, &mut lanes);
        }
    }
    if last > 0 {
        for b in last..if D == 3 { ahead.blocks } else { 0 } {
            ahead.block(b);
        }
        bonds_block::<V, T, D, PX, PZ, EN, true>(row, last, a, cur, c, &links, &mut acc);
        if FUSE {
            finalize_block::<V, T, D, STEP, true, false>(row, last, &g, job, c, &mut lanes);
        }
    }
    let energy = close_row::<V, D, PX, EN>(row, cur, c.ghosts, acc);
    if FUSE && PX {
        finalize_block::<V, T, D, STEP, true, true>(row, 0, &g, job, c, &mut lanes);
    }
    if FUSE && STEP {
        reduce_lanes(row, lanes, best);
    }
    energy
}

/// After a row's bonds: columns -1 and len of its buffers (read by the gathers at the row's
/// ends), and the row's energy if `EN` (lane sums in column order, then lanes 0 to 7).
#[inline(always)]
unsafe fn close_row<V: Lanes, const D: usize, const PX: bool, const EN: bool>(
    row: &RowPlan,
    out: RowBonds,
    ghosts: usize,
    acc: V,
) -> f64 {
    let n = row.len;
    for k in 0..row.n_links * D {
        let p = out.col0(k);
        for g in 1..=ghosts {
            if PX {
                *p.sub(g) = *p.add(n - g);
                *p.add(n + g - 1) = *p.add(g - 1);
            } else {
                *p.sub(g) = 0.0;
                *p.add(n + g - 1) = 0.0;
            }
        }
    }
    if EN {
        let lanes = acc.to_array();
        let mut e = lanes[0];
        for l in &lanes[1..] {
            e += l;
        }
        e
    } else {
        0.0
    }
}

/// The row's fastest bead from the per-lane ones (ties to the lower column).
#[inline(always)]
fn reduce_lanes<V: Lanes>(row: &RowPlan, lanes: (V, V), best: &mut Best) {
    let (speed2, col) = (lanes.0.to_array(), lanes.1.to_array());
    for l in 0..LANES {
        if speed2[l] != -1.0 {
            best.merge(Best { speed2: speed2[l], id: row.first_id + col[l] as usize });
        }
    }
}

/// One block of eight columns. `EDGE` blocks (a row's first and last) mask their loads and
/// results to the lanes that hold each bond; the plan guarantees that every other block has
/// every bond in every lane.
#[inline(always)]
unsafe fn bonds_block<
    V: Lanes,
    const T: usize,
    const D: usize,
    const PX: bool,
    const PZ: bool,
    const EN: bool,
    const EDGE: bool,
>(
    row: &RowPlan,
    b: usize,
    a: &Arrays,
    out: RowBonds,
    c: &Consts<V>,
    links: &RowLinks<V, T, D>,
    acc: &mut V,
) {
    let col = b * LANES;
    let s = row.slot + col;
    let own = V::mask(range_bits(col, 0, row.len));
    let mut pa = [V::splat(0.0); 3];
    for k in 0..D {
        pa[k] = if EDGE { V::load_masked(a.pos[k].add(s), own) } else { V::load(a.pos[k].add(s)) };
    }
    for u in 0..T {
        // Unrolled over T; a row lacking link u (and every later one) stops here.
        if u >= links.n {
            break;
        }
        let m = V::mask(range_bits(col, links.range[u].0, links.range[u].1));
        let mut pb = [V::splat(0.0); 3];
        for k in 0..D {
            pb[k] = edge_load::<V, EDGE>(links.targets[u][k].add(s), m);
        }
        let (mut e, mut f) = bond::<V, D, PX, PZ>(&pa, &pb, links.rest[u], c);
        if EDGE {
            e = e.keep(m);
            for v in &mut f {
                *v = v.keep(m);
            }
        }
        for k in 0..D {
            f[k].store(out.col0(u * D + k).add(col));
        }
        if EN {
            *acc = acc.add(e);
        }
    }
}

/// An unaligned load, masked in edge blocks.
#[inline(always)]
unsafe fn edge_load<V: Lanes, const EDGE: bool>(p: *const f64, m: V::Mask) -> V {
    if EDGE {
        V::load_masked(p, m)
    } else {
        V::loadu(p)
    }
}

/// Gathers each bead's force in the canonical order and updates (or reports) the row (one
/// whose bonds were computed earlier: a band's deferred bottom layer, a z-periodic layer's
/// first row).
#[inline(always)]
unsafe fn finalize_row<V: Lanes, const T: usize, const D: usize, const STEP: bool>(
    j: usize,
    job: &Job,
    c: &Consts<V>,
    best: &mut Best,
) {
    let row = &job.plan.rows[j];
    let g = Gather::<T>::new::<D>(job, j);
    let mut lanes = (V::splat(-1.0), V::splat(0.0));
    let last = row.blocks - 1;
    finalize_block::<V, T, D, STEP, true, false>(row, 0, &g, job, c, &mut lanes);
    for b in 1..last {
        finalize_block::<V, T, D, STEP, false, false>(row, b, &g, job, c, &mut lanes);
    }
    if last > 0 {
        finalize_block::<V, T, D, STEP, true, false>(row, last, &g, job, c, &mut lanes);
    }
    if STEP {
        reduce_lanes(row, lanes, best);
    }
}

/// One block's gather and update. `LATE`: the block comes after blocks of higher columns
/// (block 0 of an x-periodic row), so it wins ties in the per-lane fastest bead.
// Long: the hot loop, one SIMD block's fused bond gather and leap-frog update in one pass.
#[inline(always)]
unsafe fn finalize_block<
    V: Lanes,
    const T: usize,
    const D: usize,
    const STEP: bool,
    const EDGE: bool,
    const LATE: bool,
>(
    row: &RowPlan,
    b: usize,
    g: &Gather<T>,
    job: &Job,
    c: &Consts<V>,
    lanes: &mut (V, V),
) {
    let a = &job.arrays;
    let col = b * LANES;
    let s = row.slot + col;
    // Canonical order: the incoming links, then the row's own, starting from +0, so that a
    // missing bond (+0) changes nothing.
    let mut f = [V::splat(0.0); 3];
    for t in 0..T {
        for k in 0..D {
            f[k] = f[k].sub(V::loadu(g.incoming[t].add(k * g.cap + col)));
        }
    }
    for u in 0..T {
        // A link the row lacks adds +0, which changes nothing: skip it.
        if u < g.n_own {
            for k in 0..D {
                f[k] = f[k].add(V::load(g.own.add((u * D + k) * g.cap + col)));
            }
        }
    }
    let own = V::mask(range_bits(col, 0, row.len));
    let zero = V::splat(0.0);
    for k in 0..D {
        f[k] = f[k].add(V::load(a.force[k].add(s))).add(c.body[k]);
        edge_store::<V, EDGE>(zero, a.force[k].add(s), own);
    }
    if STEP {
        // leapfrog.rs: v = (keep v + kick f) * mobility; x += dt v.
        let mut v = [zero; 3];
        for k in 0..D {
            v[k] =
                c.keep.mul(V::load(a.vel[k].add(s))).add(c.kick.mul(f[k])).mul(V::load(a.mobility[k].add(s)));
            edge_store::<V, EDGE>(v[k], a.vel[k].add(s), own);
            edge_store::<V, EDGE>(V::load(a.pos[k].add(s)).add(c.dt.mul(v[k])), a.pos[k].add(s), own);
        }
        let mut speed2 = v[0].mul(v[0]).add(v[1].mul(v[1]));
        if D == 3 {
            speed2 = speed2.add(v[2].mul(v[2]));
        }
        if EDGE {
            speed2 = V::select(own, speed2, c.minus_one);
        }
        let take = if LATE { speed2.at_least(lanes.0) } else { speed2.beats(lanes.0) };
        lanes.0 = V::select(take, speed2, lanes.0);
        lanes.1 = V::select(take, V::splat(col as f64).add(V::iota()), lanes.1);
    } else {
        let f = [f[0].to_array(), f[1].to_array(), f[2].to_array()];
        let first = row.first_id + col;
        for l in 0..LANES.min(row.len - col) {
            match job.mode {
                Mode::Evaluate(out) => *out.add(first + l) = Vector::new(f[0][l], f[1][l]),
                Mode::Evaluate3(out) => *out.add(first + l) = [f[0][l], f[1][l], f[2][l]],
                _ => {}
            }
        }
    }
}

/// An aligned store, masked to the row's beads in edge blocks.
#[inline(always)]
unsafe fn edge_store<V: Lanes, const EDGE: bool>(v: V, p: *mut f64, own: V::Mask) {
    if EDGE {
        v.store_masked(p, own)
    } else {
        v.store(p)
    }
}
