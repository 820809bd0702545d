//! The fused sweep, written once over `Lanes` and compiled for each instruction set.
//!
//! A band of rows is swept bottom to top, each row eight columns (one block) at a time. For
//! block b of row j, `bonds_block` computes the bonds its beads own (the half stencil: to the
//! right, and the up types to row j + 1) and stores each bond's force on its owner (the lower,
//! or left, bead) in the row's bond buffers, indexed by the owner's column. The block's force
//! is then complete: its bonds to row j - 1 sit in that row's buffers, its left neighbours'
//! right bonds in block b - 1's. `finalize_block` gathers it in the canonical order (see the
//! `kernel` docs), adds the external and body forces, and either applies the leap-frog update
//! (a step) or writes the force out (an evaluation), right behind the bonds so that its memory
//! traffic overlaps the next block's divisions. Updating row j early is safe: row j's
//! remaining blocks read only columns to their right, and row j + 1 bonds only upward and to
//! the right. On a periodic row block 0 is finalized last, after the seam bond.
//!
//! Bands (`bands.rs`): a band's bottom row is bonded to by the band below, so its update waits
//! for a barrier (`Phase::Deferred`); its bonds are computed first (`Phase::Main`) and kept in
//! the band's first buffer set, and the forces from below arrive through the lower band's last
//! buffer set (the halo). Every bead's force is the same expression on every path and band
//! split, hence the same bits.
//!
//! Memory discipline between threads: bond loads in a row's first and last block are masked
//! to the lanes that hold each bond, the gather's loads stay inside the row's own slots (its
//! beads and spare slots), and stores to the store are masked to the row's beads; spare and
//! ghost slots are written by nobody during a sweep (the caller refreshes ghosts after it). So
//! no thread reads a slot another thread may be writing.

use rapier2d_f64::math::Vector;

use super::lanes::{range_bits, Lanes, LANES};
use super::plan::{Plan, RowPlan, MAX_UP};

/// The store's arrays, indexed by slot.
#[derive(Clone, Copy)]
pub(crate) struct Arrays {
    pub x: *mut f64,
    pub y: *mut f64,
    pub vx: *mut f64,
    pub vy: *mut f64,
    pub fx: *mut f64,
    pub fy: *mut f64,
    pub mx: *mut f64,
    pub my: *mut f64,
}

/// The bond buffers of one row: `2 + 2 U` arrays of `cap` f64 (right bond x, y; then x, y of
/// each up type), column 0 at offset `LANES` so that column -1 exists. Entry c of an array is
/// the force of that bond on the bead in column c (+0 where the bond does not exist); columns
/// -1 and `len` hold the seam's ghosts on a periodic gel and +0 otherwise.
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

    pub(crate) fn arrays(up_types: usize) -> usize {
        2 + 2 * up_types
    }
}

/// The step's numbers: bond parameters, the leap-frog's coefficients, the body force.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Scalars {
    pub stiffness: f64,
    pub l6: f64,
    /// Rest length of the right bond, then of each up type.
    pub rest: [f64; 1 + MAX_UP],
    pub period: f64,
    pub dt: f64,
    pub keep: f64,
    pub kick: f64,
    pub body: Vector,
}

struct Consts<V> {
    k: V,
    half_k: V,
    six: V,
    one: V,
    minus_one: V,
    l6: V,
    rest: [V; 1 + MAX_UP],
    period: f64,
    half_period: f64,
    dt: V,
    keep: V,
    kick: V,
    body_x: V,
    body_y: V,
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
            rest: s.rest.map(V::splat),
            period: s.period,
            half_period: 0.5 * s.period,
            dt: V::splat(s.dt),
            keep: V::splat(s.keep),
            kick: V::splat(s.kick),
            body_x: V::splat(s.body.x),
            body_y: V::splat(s.body.y),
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
    /// Forces into this id-indexed array, no update.
    Evaluate(*mut Vector),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Phase {
    /// A band starting at row 0, or the only band: every row, nothing deferred.
    Whole,
    /// Every row of the band; the bottom row's bonds only (its update is deferred).
    Main,
    /// The bottom row's update, once every band has finished `Main`.
    Deferred,
}

/// One sweep's shared description; each band works on its own rows and buffers.
pub(crate) struct Job<'a> {
    pub plan: &'a Plan,
    pub arrays: Arrays,
    pub scalars: Scalars,
    /// Rows `lo..hi` of each band, in order.
    pub bands: &'a [(usize, usize)],
    /// Per band: the bottom row's buffers, then two that alternate over the other rows.
    pub sets: &'a [[RowBonds; 3]],
    /// Per row (written when energy is asked for).
    pub row_energy: *mut f64,
    /// Per band.
    pub best: *mut Best,
    pub mode: Mode,
}

// SAFETY: the raw pointers are only dereferenced by `run`, whose contract keeps the bands'
// accesses disjoint (see the module docs).
unsafe impl Sync for Job<'_> {}

/// The buffer set of row j in a band starting at row lo.
#[inline(always)]
fn set_index(lo: usize, j: usize) -> usize {
    if j == lo {
        0
    } else {
        1 + (j - lo - 1) % 2
    }
}

/// Runs one phase of one band.
///
/// # Safety
/// The job's pointers must cover the store and buffers laid out for `job.plan`; the bands must
/// be consecutive row ranges from row 0; `Main` phases of different bands may run at once,
/// `Deferred` phases only after every `Main` phase has returned; `Whole` only for a band that
/// starts at row 0.
#[inline(always)]
pub(crate) unsafe fn run<V: Lanes>(job: &Job, band: usize, phase: Phase) {
    macro_rules! go {
        ($u:literal, $per:literal) => {
            match job.mode {
                Mode::Step => run_band::<V, $u, $per, false, true>(job, band, phase),
                Mode::StepWithEnergy => run_band::<V, $u, $per, true, true>(job, band, phase),
                Mode::Evaluate(_) => run_band::<V, $u, $per, true, false>(job, band, phase),
            }
        };
    }
    match (job.plan.up_types, job.plan.periodic) {
        (2, false) => go!(2, false),
        (2, true) => go!(2, true),
        (_, false) => go!(3, false),
        (_, true) => go!(3, true),
    }
}

#[inline(always)]
unsafe fn run_band<V: Lanes, const U: usize, const PER: bool, const EN: bool, const STEP: bool>(
    job: &Job,
    band: usize,
    phase: Phase,
) {
    let c = Consts::<V>::new(&job.scalars);
    let (lo, hi) = job.bands[band];
    let rows = &job.plan.rows;
    let sets = &job.sets[band];
    let mut best = Best::NONE;
    match phase {
        Phase::Whole | Phase::Main => {
            debug_assert!(phase == Phase::Main || lo == 0);
            for j in lo..hi {
                let cur = sets[set_index(lo, j)];
                let e = if j == lo && phase == Phase::Main {
                    bonds_row::<V, U, PER, EN>(&rows[j], &job.arrays, cur, &c)
                } else {
                    let below = (j > lo).then(|| (&rows[j - 1], sets[set_index(lo, j - 1)]));
                    fused_row::<V, U, PER, EN, STEP>(&rows[j], below, cur, job, &c, &mut best)
                };
                if EN {
                    *job.row_energy.add(j) = e;
                }
            }
            *job.best.add(band) = best;
        }
        Phase::Deferred => {
            let (below_lo, below_hi) = job.bands[band - 1];
            let halo = job.sets[band - 1][set_index(below_lo, below_hi - 1)];
            finalize_row::<V, U, STEP>(&rows[lo], Some((&rows[lo - 1], halo)), sets[0], job, &c, &mut best);
            (*job.best.add(band)).merge(best);
        }
    }
}

/// Energy and force on bead a of the bonds a-b in eight lanes: `force::bond`'s expression,
/// operation for operation (one square root, one division).
#[inline(always)]
fn bond<V: Lanes, const PER: bool>(xa: V, ya: V, xb: V, yb: V, rest: V, c: &Consts<V>) -> (V, V, V) {
    let mut dx = xb.sub(xa);
    if PER {
        dx = dx.min_image(c.period, c.half_period);
    }
    let dy = yb.sub(ya);
    let r2 = dx.mul(dx).add(dy.mul(dy));
    let inv_r = c.one.div(r2.sqrt());
    let inv_r2 = inv_r.mul(inv_r);
    let s6 = c.l6.mul(inv_r2).mul(inv_r2).mul(inv_r2);
    let stretch = r2.mul(inv_r).sub(rest);
    let coef = c.k.mul(stretch).add(c.six.mul(s6).mul(inv_r)).mul(inv_r);
    let energy = c.half_k.mul(stretch).mul(stretch).sub(s6);
    (energy, dx.mul(coef), dy.mul(coef))
}

/// The bonds row `row` owns, into `out`; returns the row's energy if `EN` (lane sums in column
/// order, then the eight lanes in order).
#[inline(always)]
unsafe fn bonds_row<V: Lanes, const U: usize, const PER: bool, const EN: bool>(
    row: &RowPlan,
    a: &Arrays,
    out: RowBonds,
    c: &Consts<V>,
) -> f64 {
    let mut acc = V::splat(0.0);
    let last = row.blocks - 1;
    bonds_block::<V, U, PER, EN, true>(row, 0, a, out, c, &mut acc);
    for b in 1..last {
        bonds_block::<V, U, PER, EN, false>(row, b, a, out, c, &mut acc);
    }
    if last > 0 {
        bonds_block::<V, U, PER, EN, true>(row, last, a, out, c, &mut acc);
    }
    close_row::<V, U, PER, EN>(row, out, acc)
}

/// A row's bonds with each block's gather and update right behind its bonds, so that the
/// update's loads and stores overlap the next block's divisions (the divider is the
/// bottleneck). On a periodic row block 0 goes last: its left neighbour's bond crosses the
/// seam and is computed in the last block.
#[inline(always)]
unsafe fn fused_row<V: Lanes, const U: usize, const PER: bool, const EN: bool, const STEP: bool>(
    row: &RowPlan,
    below: Option<(&RowPlan, RowBonds)>,
    cur: RowBonds,
    job: &Job,
    c: &Consts<V>,
    best: &mut Best,
) -> f64 {
    let a = &job.arrays;
    let mut acc = V::splat(0.0);
    let mut lanes = (V::splat(-1.0), V::splat(0.0)); // per lane: largest speed^2, its column
    let last = row.blocks - 1;
    bonds_block::<V, U, PER, EN, true>(row, 0, a, cur, c, &mut acc);
    if !PER {
        finalize_block::<V, U, STEP, true, false>(row, 0, below, cur, job, c, &mut lanes);
    }
    for b in 1..last {
        bonds_block::<V, U, PER, EN, false>(row, b, a, cur, c, &mut acc);
        finalize_block::<V, U, STEP, false, false>(row, b, below, cur, job, c, &mut lanes);
    }
    if last > 0 {
        bonds_block::<V, U, PER, EN, true>(row, last, a, cur, c, &mut acc);
        finalize_block::<V, U, STEP, true, false>(row, last, below, cur, job, c, &mut lanes);
    }
    let energy = close_row::<V, U, PER, EN>(row, cur, acc);
    if PER {
        finalize_block::<V, U, STEP, true, true>(row, 0, below, cur, job, c, &mut lanes);
    }
    if STEP {
        reduce_lanes(row, lanes, best);
    }
    energy
}

/// After a row's bonds: columns -1 and len of its buffers (read by the gathers at the row's
/// ends), and the row's energy if `EN` (lane sums in column order, then lanes 0 to 7).
#[inline(always)]
unsafe fn close_row<V: Lanes, const U: usize, const PER: bool, const EN: bool>(
    row: &RowPlan,
    out: RowBonds,
    acc: V,
) -> f64 {
    let n = row.len;
    let arrays = if row.up.is_some() { RowBonds::arrays(U) } else { 2 };
    for k in 0..arrays {
        let p = out.col0(k);
        if PER {
            *p.sub(1) = *p.add(n - 1);
            *p.add(n) = *p;
        } else {
            *p.sub(1) = 0.0;
            *p.add(n) = 0.0;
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
unsafe fn bonds_block<V: Lanes, const U: usize, const PER: bool, const EN: bool, const EDGE: bool>(
    row: &RowPlan,
    b: usize,
    a: &Arrays,
    out: RowBonds,
    c: &Consts<V>,
    acc: &mut V,
) {
    let col = b * LANES;
    let s = row.slot + col;
    let own = V::mask(range_bits(col, 0, row.len));
    let (xa, ya) = if EDGE {
        (V::load_masked(a.x.add(s), own), V::load_masked(a.y.add(s), own))
    } else {
        (V::load(a.x.add(s)), V::load(a.y.add(s)))
    };
    let m = V::mask(range_bits(col, 0, row.right));
    let (xb, yb) = (edge_load::<V, EDGE>(a.x.add(s + 1), m), edge_load::<V, EDGE>(a.y.add(s + 1), m));
    let right = bond::<V, PER>(xa, ya, xb, yb, c.rest[0], c);
    put::<V, EN, EDGE>(out, 0, col, right, m, acc);
    if let Some(up) = &row.up {
        for u in 0..U {
            let t = (up.slot + col).wrapping_add_signed(up.offset[u]);
            let (lo, hi) = up.range[u];
            let m = V::mask(range_bits(col, lo, hi));
            let (xb, yb) = (edge_load::<V, EDGE>(a.x.add(t), m), edge_load::<V, EDGE>(a.y.add(t), m));
            let upward = bond::<V, PER>(xa, ya, xb, yb, c.rest[1 + u], c);
            put::<V, EN, EDGE>(out, 2 + 2 * u, col, upward, m, acc);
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

/// A bond's (energy, fx, fy) into bond buffer arrays k, k + 1 and the energy lanes.
#[inline(always)]
unsafe fn put<V: Lanes, const EN: bool, const EDGE: bool>(
    out: RowBonds,
    k: usize,
    col: usize,
    (e, fx, fy): (V, V, V),
    m: V::Mask,
    acc: &mut V,
) {
    let (e, fx, fy) = if EDGE { (e.keep(m), fx.keep(m), fy.keep(m)) } else { (e, fx, fy) };
    fx.store(out.col0(k).add(col));
    fy.store(out.col0(k + 1).add(col));
    if EN {
        *acc = acc.add(e);
    }
}

/// Gathers each bead's force in the canonical order and updates (or reports) the row (a
/// band's deferred bottom row, whose bonds were computed earlier).
#[inline(always)]
unsafe fn finalize_row<V: Lanes, const U: usize, const STEP: bool>(
    row: &RowPlan,
    below: Option<(&RowPlan, RowBonds)>,
    cur: RowBonds,
    job: &Job,
    c: &Consts<V>,
    best: &mut Best,
) {
    let mut lanes = (V::splat(-1.0), V::splat(0.0));
    let last = row.blocks - 1;
    finalize_block::<V, U, STEP, true, false>(row, 0, below, cur, job, c, &mut lanes);
    for b in 1..last {
        finalize_block::<V, U, STEP, false, false>(row, b, below, cur, job, c, &mut lanes);
    }
    if last > 0 {
        finalize_block::<V, U, STEP, true, false>(row, last, below, cur, job, c, &mut lanes);
    }
    if STEP {
        reduce_lanes(row, lanes, best);
    }
}

/// One block's gather and update. `LATE`: the block comes after blocks of higher columns
/// (block 0 of a periodic row), so it wins ties in the per-lane fastest bead.
// Long: the hot loop, one SIMD block's fused bond gather and leap-frog update in one pass.
#[inline(always)]
unsafe fn finalize_block<V: Lanes, const U: usize, const STEP: bool, const EDGE: bool, const LATE: bool>(
    row: &RowPlan,
    b: usize,
    below: Option<(&RowPlan, RowBonds)>,
    cur: RowBonds,
    job: &Job,
    c: &Consts<V>,
    lanes: &mut (V, V),
) {
    let a = &job.arrays;
    let col = b * LANES;
    let s = row.slot + col;
    // Canonical order: the row below in x order, the left then the right neighbour, the row
    // above in x order; starting from +0, so that a missing bond (+0) changes nothing.
    let (mut sx, mut sy) = (V::splat(0.0), V::splat(0.0));
    if let Some((below_row, bonds)) = below {
        if let Some(up) = &below_row.up {
            // The lower neighbours in x order are the lower beads' up types in reverse order.
            for u in (0..U).rev() {
                let at = col as isize - up.offset[u];
                sx = sx.sub(V::loadu(bonds.col0(2 + 2 * u).offset(at)));
                sy = sy.sub(V::loadu(bonds.col0(3 + 2 * u).offset(at)));
            }
        }
    }
    sx = sx.sub(V::loadu(cur.col0(0).add(col).sub(1)));
    sy = sy.sub(V::loadu(cur.col0(1).add(col).sub(1)));
    sx = sx.add(V::load(cur.col0(0).add(col)));
    sy = sy.add(V::load(cur.col0(1).add(col)));
    if row.up.is_some() {
        for u in 0..U {
            sx = sx.add(V::load(cur.col0(2 + 2 * u).add(col)));
            sy = sy.add(V::load(cur.col0(3 + 2 * u).add(col)));
        }
    }
    let fx = sx.add(V::load(a.fx.add(s))).add(c.body_x);
    let fy = sy.add(V::load(a.fy.add(s))).add(c.body_y);
    let own = V::mask(range_bits(col, 0, row.len));
    let zero = V::splat(0.0);
    edge_store::<V, EDGE>(zero, a.fx.add(s), own);
    edge_store::<V, EDGE>(zero, a.fy.add(s), own);
    if STEP {
        // leapfrog.rs: v = (keep v + kick f) * mobility; x += dt v.
        let vx = c.keep.mul(V::load(a.vx.add(s))).add(c.kick.mul(fx)).mul(V::load(a.mx.add(s)));
        let vy = c.keep.mul(V::load(a.vy.add(s))).add(c.kick.mul(fy)).mul(V::load(a.my.add(s)));
        edge_store::<V, EDGE>(vx, a.vx.add(s), own);
        edge_store::<V, EDGE>(vy, a.vy.add(s), own);
        edge_store::<V, EDGE>(V::load(a.x.add(s)).add(c.dt.mul(vx)), a.x.add(s), own);
        edge_store::<V, EDGE>(V::load(a.y.add(s)).add(c.dt.mul(vy)), a.y.add(s), own);
        let mut speed2 = vx.mul(vx).add(vy.mul(vy));
        if EDGE {
            speed2 = V::select(own, speed2, c.minus_one);
        }
        let take = if LATE { speed2.at_least(lanes.0) } else { speed2.beats(lanes.0) };
        lanes.0 = V::select(take, speed2, lanes.0);
        lanes.1 = V::select(take, V::splat(col as f64).add(V::iota()), lanes.1);
    } else if let Mode::Evaluate(out) = job.mode {
        let (fx, fy) = (fx.to_array(), fy.to_array());
        let out = out.add(row.first_id + col);
        for l in 0..LANES.min(row.len - col) {
            *out.add(l) = Vector::new(fx[l], fy[l]);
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
