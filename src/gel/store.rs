//! The beads as structure-of-arrays, laid out for the structured lattice kernel
//! (`crate::kernel`): one contiguous array per component (positions, velocities, the external
//! force accumulator, mobility factors, reference positions), each row of the lattice starting
//! on a 64-byte boundary (one vector of 8 f64) and padded to a whole number of vectors.
//!
//! Why this layout: the kernel sweeps a row eight beads at a time with aligned loads, reads a
//! bead's right neighbour and its neighbours in the row above with unaligned loads at fixed
//! offsets, and folds the wall mask into the update as a multiplication by the mobility
//! factors (0 pinned, (0, 1) roller, 1 free) instead of branching on it.
//!
//! Slots and ids: bead ids stay the row-major order of `gel::lattice::build` (outputs and tests
//! index beads by them). Row j's beads occupy slots `slot .. slot + len` in id order; every row
//! is followed by at least two spare slots, so each row has a slot just before it and one just
//! after it that belong to no bead. On a periodic gel those two hold copies ("ghosts") of the
//! row's last and first bead, so that the neighbour across the seam is read like any other; on
//! other gels they (and the rest of the padding) hold the lattice continued by whole spacings,
//! finite values that the kernel masks out. Padding never moves (mobility 0, no force).
//!
//! Memory: 10 f64 arrays, 80 bytes per slot; with the padding about 83 bytes per bead on the
//! paper's 100-wide gel and 81 on a 1600-wide one (`bytes_per_bead`). A 3D gel (an FCC slab,
//! `from_fcc`) adds the five z arrays (120 bytes per slot); in 2D they are empty.

use rapier2d_f64::math::Vector;

use super::fcc::FccSlab;
use super::lattice::{Lattice, LatticeRow};
use super::ArrayBeads;

/// f64 lanes of the widest vector the kernel uses (AVX-512): rows are aligned to this.
pub const LANES: usize = 8;
/// Spare slots before the first row (the first row's left ghost lives in the last of them).
const FRONT: usize = LANES;
/// Ghost slots per side of an FCC slab's rows (`RowSlots::ghosts`).
pub const FCC_GHOSTS: usize = 2;
/// Spare slots after the last row: vector loads near a row's end may read past it.
const TAIL: usize = 2 * LANES;

#[repr(C, align(64))]
#[derive(Clone, Copy)]
struct Line([f64; LANES]);

/// A zero-initialised f64 array whose first element is 64-byte aligned.
#[derive(Clone)]
pub(crate) struct Aligned {
    lines: Vec<Line>,
    len: usize,
}

/// As a plain sequence of its f64 (the alignment is the allocation's, restored on reading).
impl serde::Serialize for Aligned {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.as_slice())
    }
}

impl<'de> serde::Deserialize<'de> for Aligned {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let values = Vec::<f64>::deserialize(d)?;
        let mut a = Aligned::zeros(values.len());
        a.as_mut_slice().copy_from_slice(&values);
        Ok(a)
    }
}

impl Aligned {
    pub(crate) fn zeros(len: usize) -> Self {
        Self { lines: vec![Line([0.0; LANES]); len.div_ceil(LANES)], len }
    }

    pub(crate) fn as_slice(&self) -> &[f64] {
        // SAFETY: `Line` is repr(C) over [f64; 8], so the lines are a contiguous run of f64.
        unsafe { std::slice::from_raw_parts(self.lines.as_ptr() as *const f64, self.len) }
    }

    pub(crate) fn as_mut_slice(&mut self) -> &mut [f64] {
        // SAFETY: as above, and `&mut self` makes the borrow unique.
        unsafe { std::slice::from_raw_parts_mut(self.lines.as_mut_ptr() as *mut f64, self.len) }
    }

    pub(crate) fn as_mut_ptr(&mut self) -> *mut f64 {
        self.lines.as_mut_ptr() as *mut f64
    }

    pub(crate) fn bytes(&self) -> usize {
        self.lines.len() * std::mem::size_of::<Line>()
    }
}

/// Where one row of beads lives: ids `first_id .. first_id + len` in slots `slot .. slot + len`
/// (`slot` a multiple of `LANES`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct RowSlots {
    /// Id of the row's first bead.
    pub first_id: usize,
    /// Beads in the row.
    pub len: usize,
    /// Storage slot of the row's first bead (rows are padded to the SIMD width).
    pub slot: usize,
    /// Ghost slots on each side: 1 in 2D, 2 on an FCC slab (whose rows reach columns two
    /// away across an x seam, the layers being shifted by up to 3 half spacings).
    pub ghosts: usize,
}

impl RowSlots {
    /// Slots reserved for the row: its beads, its right ghosts, the next row's left ghosts,
    /// and rounding up to whole vectors.
    pub fn stride(&self) -> usize {
        (self.len + 2 * self.ghosts).next_multiple_of(LANES)
    }
}

/// The slot layout of a lattice's rows (the kernel and the store derive it from here alone).
pub fn row_slots(rows: &[LatticeRow]) -> Vec<RowSlots> {
    slots_of(rows.iter().map(|r| (r.first, r.len)), 1)
}

/// The slot layout of rows given as (first id, length), bottom first, with `ghosts` ghost
/// slots on each side.
pub fn slots_of(rows: impl Iterator<Item = (usize, usize)>, ghosts: usize) -> Vec<RowSlots> {
    let mut slot = FRONT;
    rows.map(|(first_id, len)| {
        let s = RowSlots { first_id, len, slot, ghosts };
        slot += s.stride();
        s
    })
    .collect()
}

/// The beads of a lattice gel in structure-of-arrays form (see the module docs). A checkpoint
/// holds it whole, padding and ghosts included, so a restored store is the same bits.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct BeadStore {
    pub(crate) x: Aligned,
    pub(crate) y: Aligned,
    pub(crate) vx: Aligned,
    pub(crate) vy: Aligned,
    /// External forces of this step (coupling, cohesion, friction reactions), added by their
    /// terms before the kernel runs; the kernel consumes them and leaves zeros.
    pub(crate) fx: Aligned,
    pub(crate) fy: Aligned,
    /// Mobility factors: a bead's velocity is multiplied by them at every update.
    pub(crate) mx: Aligned,
    pub(crate) my: Aligned,
    /// The unloaded, relaxed gel (reference of the surface profile).
    pub(crate) rx: Aligned,
    pub(crate) ry: Aligned,
    /// The z components of all the above (3D; empty in 2D).
    z: Aligned,
    vz: Aligned,
    fz: Aligned,
    mz: Aligned,
    rz: Aligned,
    rows: Vec<RowSlots>,
    /// The slot of each bead id (4 bytes a bead for an O(1) lookup: the coupling and friction
    /// read hundreds of beads by id each step).
    slot_of: Vec<u32>,
    beads: usize,
    period: Option<f64>,
}

impl BeadStore {
    /// Whether `other` (from a checkpoint) is a store of the same lattice: the same beads in
    /// the same slots, held by the same walls; `Err` says what differs.
    pub fn check_layout(&self, other: &BeadStore) -> Result<(), String> {
        let same_mobility = self.mx.as_slice() == other.mx.as_slice()
            && self.my.as_slice() == other.my.as_slice()
            && self.mz.as_slice() == other.mz.as_slice();
        if self.beads != other.beads
            || self.rows != other.rows
            || self.period != other.period
            || !same_mobility
        {
            return Err(format!(
                "the checkpoint holds a gel of {} beads in {} rows, the scenario's gel {} beads in {} rows{}",
                other.beads,
                other.rows.len(),
                self.beads,
                self.rows.len(),
                if same_mobility { "" } else { " (or other walls)" }
            ));
        }
        Ok(())
    }
}

impl BeadStore {
    /// The lattice's beads at rest, its positions as the reference, its wall mask as mobility.
    pub fn from_lattice(l: &Lattice) -> Self {
        let mut s = BeadStore::empty(row_slots(&l.rows), l.pos.len(), l.info.period, false);
        // Padding first: each row continued by whole spacings on both sides (finite, about a
        // spacing from the row's end beads), then the beads themselves.
        let a = l.info.spacing;
        let (x, y) = (s.x.as_mut_slice(), s.y.as_mut_slice());
        for r in &s.rows {
            let (first, last) = (l.pos[r.first_id], l.pos[r.first_id + r.len - 1]);
            for k in r.len..r.stride() {
                x[r.slot + k] = last.x + (k - r.len + 1) as f64 * a;
                y[r.slot + k] = last.y;
            }
            // The slot before the row: the previous row's last padding slot, or the front pad.
            x[r.slot - 1] = first.x - a;
            y[r.slot - 1] = first.y;
        }
        let slots: Vec<usize> = s.bead_slots().collect();
        for (&slot, (p, m)) in slots.iter().zip(l.pos.iter().zip(&l.mobility)) {
            s.x.as_mut_slice()[slot] = p.x;
            s.y.as_mut_slice()[slot] = p.y;
            s.mx.as_mut_slice()[slot] = m.x;
            s.my.as_mut_slice()[slot] = m.y;
        }
        s.set_reference_to_positions();
        s.sync_ghosts();
        s
    }

    /// Zeroed arrays for `rows` (and the z arrays if `three_d`).
    fn empty(rows: Vec<RowSlots>, beads: usize, period: Option<f64>, three_d: bool) -> Self {
        let slots = rows.last().map_or(FRONT, |r| r.slot + r.stride()) + TAIL;
        let zeros = Aligned::zeros(slots);
        let z = Aligned::zeros(if three_d { slots } else { 0 });
        let mut s = BeadStore {
            x: zeros.clone(),
            y: zeros.clone(),
            vx: zeros.clone(),
            vy: zeros.clone(),
            fx: zeros.clone(),
            fy: zeros.clone(),
            mx: zeros.clone(),
            my: zeros.clone(),
            rx: zeros.clone(),
            ry: zeros,
            z: z.clone(),
            vz: z.clone(),
            fz: z.clone(),
            mz: z.clone(),
            rz: z,
            rows,
            slot_of: Vec::new(),
            beads,
            period,
        };
        s.slot_of = s.bead_slots().map(|slot| slot as u32).collect();
        s
    }

    /// An FCC slab's beads at rest (3D), its positions as the reference, its walls as mobility.
    /// Padding continues each row by whole spacings along x, as in 2D.
    pub fn from_fcc(slab: &FccSlab, spacing: f64) -> Self {
        let rows = slots_of(slab.rows.iter().map(|r| (r.first, r.len)), FCC_GHOSTS);
        let mut s = BeadStore::empty(rows, slab.pos.len(), slab.period_x, true);
        for r in s.rows.clone() {
            let (first, last) = (slab.pos[r.first_id], slab.pos[r.first_id + r.len - 1]);
            let mut put = |slot: usize, p: [f64; 3]| {
                for (a, v) in [&mut s.x, &mut s.y, &mut s.z].into_iter().zip(p) {
                    a.as_mut_slice()[slot] = v;
                }
            };
            for k in r.len..r.stride() {
                put(r.slot + k, [last[0] + (k - r.len + 1) as f64 * spacing, last[1], last[2]]);
            }
            for g in 1..=r.ghosts {
                put(r.slot - g, [first[0] - g as f64 * spacing, first[1], first[2]]);
            }
            for k in 0..r.len {
                put(r.slot + k, slab.pos[r.first_id + k]);
                let m = slab.mobility[r.first_id + k];
                for (a, v) in [&mut s.mx, &mut s.my, &mut s.mz].into_iter().zip(m) {
                    a.as_mut_slice()[r.slot + k] = v;
                }
            }
        }
        s.set_reference_to_positions();
        s.sync_ghosts();
        s
    }

    /// Components per bead: 2, or 3 for an FCC slab.
    pub fn dims(&self) -> usize {
        if self.z.as_slice().is_empty() {
            2
        } else {
            3
        }
    }

    /// The arrays of positions, velocities, external forces and mobility factors, each as
    /// x, y, z (z dangling in 2D), for the kernel's sweep.
    pub(crate) fn component_pointers(&mut self) -> [[*mut f64; 3]; 4] {
        [
            [self.x.as_mut_ptr(), self.y.as_mut_ptr(), self.z.as_mut_ptr()],
            [self.vx.as_mut_ptr(), self.vy.as_mut_ptr(), self.vz.as_mut_ptr()],
            [self.fx.as_mut_ptr(), self.fy.as_mut_ptr(), self.fz.as_mut_ptr()],
            [self.mx.as_mut_ptr(), self.my.as_mut_ptr(), self.mz.as_mut_ptr()],
        ]
    }

    /// Bead `id`'s position, velocity and external force accumulated so far, as x, y, z
    /// (z = 0 in 2D).
    pub fn state_3d(&self, id: usize) -> [[f64; 3]; 3] {
        let s = self.slot(id);
        let get = |a: &Aligned| a.as_slice().get(s).copied().unwrap_or(0.0);
        [
            [get(&self.x), get(&self.y), get(&self.z)],
            [get(&self.vx), get(&self.vy), get(&self.vz)],
            [get(&self.fx), get(&self.fy), get(&self.fz)],
        ]
    }

    /// Bead `id`'s reference position, as x, y, z.
    pub fn reference_3d(&self, id: usize) -> [f64; 3] {
        let s = self.slot(id);
        let get = |a: &Aligned| a.as_slice().get(s).copied().unwrap_or(0.0);
        [get(&self.rx), get(&self.ry), get(&self.rz)]
    }

    /// Moves bead `id` of a 3D gel (and its ghost copy, on an x-periodic gel).
    pub fn set_position_3d(&mut self, id: usize, p: [f64; 3]) {
        let s = self.slot(id);
        for (a, v) in [&mut self.x, &mut self.y, &mut self.z].into_iter().zip(p) {
            a.as_mut_slice()[s] = v;
        }
        let r = *self.row_of(id);
        self.sync_row_ghosts(&r);
    }

    /// Sets bead `id`'s velocity in a 3D gel.
    pub fn set_velocity_3d(&mut self, id: usize, v: [f64; 3]) {
        let s = self.slot(id);
        for (a, v) in [&mut self.vx, &mut self.vy, &mut self.vz].into_iter().zip(v) {
            a.as_mut_slice()[s] = v;
        }
    }

    /// Adds a force on bead `id` of a 3D gel for this step.
    pub fn add_force_3d(&mut self, id: usize, f: [f64; 3]) {
        let s = self.slot(id);
        for (a, v) in [&mut self.fx, &mut self.fy, &mut self.fz].into_iter().zip(f) {
            a.as_mut_slice()[s] += v;
        }
    }

    /// Number of beads (padding excluded).
    pub fn len(&self) -> usize {
        self.beads
    }

    /// Whether the store holds no bead.
    pub fn is_empty(&self) -> bool {
        self.beads == 0
    }

    /// The periodic width along x, if the gel wraps.
    pub fn period(&self) -> Option<f64> {
        self.period
    }

    /// The rows' slot layout, bottom row first.
    pub fn rows(&self) -> &[RowSlots] {
        &self.rows
    }

    /// The slot of bead `id`.
    #[inline]
    pub fn slot(&self, id: usize) -> usize {
        self.slot_of[id] as usize
    }

    fn row_of(&self, id: usize) -> &RowSlots {
        assert!(id < self.beads, "bead {id} of {}", self.beads);
        &self.rows[self.rows.partition_point(|r| r.first_id + r.len <= id)]
    }

    /// The id of the bead in `slot`, if a bead lives there.
    pub fn id_of_slot(&self, slot: usize) -> Option<usize> {
        let j = self.rows.partition_point(|r| r.slot + r.len <= slot);
        let r = self.rows.get(j)?;
        (r.slot..r.slot + r.len).contains(&slot).then(|| r.first_id + (slot - r.slot))
    }

    /// Bead `id`'s position.
    pub fn position(&self, id: usize) -> Vector {
        let s = self.slot(id);
        Vector::new(self.x.as_slice()[s], self.y.as_slice()[s])
    }

    /// Bead `id`'s velocity.
    pub fn velocity(&self, id: usize) -> Vector {
        let s = self.slot(id);
        Vector::new(self.vx.as_slice()[s], self.vy.as_slice()[s])
    }

    /// Bead `id`'s mobility factors (0 on a pinned axis, 1 on a free one).
    pub fn mobility(&self, id: usize) -> Vector {
        let s = self.slot(id);
        Vector::new(self.mx.as_slice()[s], self.my.as_slice()[s])
    }

    /// Bead `id`'s mobility per component, as x, y, z (z = 0 in 2D).
    pub fn mobility_3d(&self, id: usize) -> [f64; 3] {
        let s = self.slot(id);
        let get = |a: &Aligned| a.as_slice().get(s).copied().unwrap_or(0.0);
        [get(&self.mx), get(&self.my), get(&self.mz)]
    }

    /// Bead `id`'s reference (undeformed) position.
    pub fn reference(&self, id: usize) -> Vector {
        let s = self.slot(id);
        Vector::new(self.rx.as_slice()[s], self.ry.as_slice()[s])
    }

    /// The external force accumulated so far this step.
    pub fn external_force(&self, id: usize) -> Vector {
        let s = self.slot(id);
        Vector::new(self.fx.as_slice()[s], self.fy.as_slice()[s])
    }

    /// Moves one bead (and its ghost copy, on a periodic gel).
    pub fn set_position(&mut self, id: usize, p: Vector) {
        let s = self.slot(id);
        self.x.as_mut_slice()[s] = p.x;
        self.y.as_mut_slice()[s] = p.y;
        let r = *self.row_of(id);
        self.sync_row_ghosts(&r);
    }

    /// Sets bead `id`'s velocity.
    pub fn set_velocity(&mut self, id: usize, v: Vector) {
        let s = self.slot(id);
        self.vx.as_mut_slice()[s] = v.x;
        self.vy.as_mut_slice()[s] = v.y;
    }

    /// Adds a force on bead `id` for this step (what `GelForce::accumulate` does on `Gel`).
    #[inline]
    pub fn add_force(&mut self, id: usize, f: Vector) {
        let s = self.slot(id);
        self.fx.as_mut_slice()[s] += f.x;
        self.fy.as_mut_slice()[s] += f.y;
    }

    /// Adds an id-ordered force array (what a `GelForce` term fills) to the accumulator.
    pub fn add_forces(&mut self, forces: &[Vector]) {
        assert_eq!(forces.len(), self.beads, "one force per bead");
        let (fx, fy) = (self.fx.as_mut_slice(), self.fy.as_mut_slice());
        for r in &self.rows {
            for (k, f) in forces[r.first_id..r.first_id + r.len].iter().enumerate() {
                fx[r.slot + k] += f.x;
                fy[r.slot + k] += f.y;
            }
        }
    }

    /// Zeroes the force accumulator.
    pub fn clear_forces(&mut self) {
        self.fx.as_mut_slice().fill(0.0);
        self.fy.as_mut_slice().fill(0.0);
        self.fz.as_mut_slice().fill(0.0);
    }

    /// Zeroes every velocity.
    pub fn zero_velocities(&mut self) {
        self.vx.as_mut_slice().fill(0.0);
        self.vy.as_mut_slice().fill(0.0);
        self.vz.as_mut_slice().fill(0.0);
    }

    /// The current positions become the reference (after a relaxation).
    pub fn set_reference_to_positions(&mut self) {
        self.rx.as_mut_slice().copy_from_slice(self.x.as_slice());
        self.ry.as_mut_slice().copy_from_slice(self.y.as_slice());
        self.rz.as_mut_slice().copy_from_slice(self.z.as_slice());
    }

    /// Slots of the beads, in id order.
    fn bead_slots(&self) -> impl Iterator<Item = usize> + '_ {
        self.rows.iter().flat_map(|r| r.slot..r.slot + r.len)
    }

    fn pairs<'a>(&'a self, a: &'a Aligned, b: &'a Aligned) -> impl Iterator<Item = Vector> + 'a {
        let (a, b) = (a.as_slice(), b.as_slice());
        self.bead_slots().map(move |s| Vector::new(a[s], b[s]))
    }

    /// Positions in id order.
    pub fn positions(&self) -> impl Iterator<Item = Vector> + '_ {
        self.pairs(&self.x, &self.y)
    }

    /// Velocities in id order (after a step: v(n + 1/2)).
    pub fn velocities(&self) -> impl Iterator<Item = Vector> + '_ {
        self.pairs(&self.vx, &self.vy)
    }

    /// Mobility factors in id order.
    pub fn mobilities(&self) -> impl Iterator<Item = Vector> + '_ {
        self.pairs(&self.mx, &self.my)
    }

    /// Reference positions in id order.
    pub fn references(&self) -> impl Iterator<Item = Vector> + '_ {
        self.pairs(&self.rx, &self.ry)
    }

    /// Positions as `[x0, y0, x1, y1, ...]` in id order into `out` (length at least 2 N).
    pub fn copy_positions_to(&self, out: &mut [f64]) {
        for (o, p) in out.chunks_exact_mut(2).zip(self.positions()) {
            o[0] = p.x;
            o[1] = p.y;
        }
    }

    /// Velocities as `[vx0, vy0, ...]` in id order into `out`.
    pub fn copy_velocities_to(&self, out: &mut [f64]) {
        for (o, v) in out.chunks_exact_mut(2).zip(self.velocities()) {
            o[0] = v.x;
            o[1] = v.y;
        }
    }

    /// Sets every position from `[x0, y0, x1, y1, ...]` in id order (e.g. a minimiser's state).
    pub fn set_positions_from(&mut self, flat: &[f64]) {
        assert!(flat.len() >= 2 * self.beads);
        let slots: Vec<usize> = self.bead_slots().collect();
        let (x, y) = (self.x.as_mut_slice(), self.y.as_mut_slice());
        for (s, p) in slots.into_iter().zip(flat.chunks_exact(2)) {
            x[s] = p[0];
            y[s] = p[1];
        }
        self.sync_ghosts();
    }

    /// Sets every velocity from `[vx0, vy0, ...]` in id order.
    pub fn set_velocities_from(&mut self, flat: &[f64]) {
        assert!(flat.len() >= 2 * self.beads);
        let slots: Vec<usize> = self.bead_slots().collect();
        let (x, y) = (self.vx.as_mut_slice(), self.vy.as_mut_slice());
        for (s, v) in slots.into_iter().zip(flat.chunks_exact(2)) {
            x[s] = v[0];
            y[s] = v[1];
        }
    }

    /// Copies positions, velocities and the force accumulator into `beads` (id order), for the
    /// generic bond path; the accumulator is zeroed (its forces now live in `beads.force`).
    pub(crate) fn export_to(&mut self, beads: &mut ArrayBeads) {
        let (x, y, vx, vy) = (self.x.as_slice(), self.y.as_slice(), self.vx.as_slice(), self.vy.as_slice());
        let (fx, fy) = (self.fx.as_slice(), self.fy.as_slice());
        for r in &self.rows {
            for k in 0..r.len {
                let (i, s) = (r.first_id + k, r.slot + k);
                beads.pos[i] = Vector::new(x[s], y[s]);
                beads.vel[i] = Vector::new(vx[s], vy[s]);
                beads.force[i] = Vector::new(fx[s], fy[s]);
            }
        }
        self.clear_forces();
    }

    /// Takes positions and velocities back from `beads` (after the generic path's step).
    pub(crate) fn import_from(&mut self, beads: &ArrayBeads) {
        let (x, y) = (self.x.as_mut_slice(), self.y.as_mut_slice());
        let (vx, vy) = (self.vx.as_mut_slice(), self.vy.as_mut_slice());
        for r in &self.rows {
            for k in 0..r.len {
                let (i, s) = (r.first_id + k, r.slot + k);
                (x[s], y[s], vx[s], vy[s]) = (beads.pos[i].x, beads.pos[i].y, beads.vel[i].x, beads.vel[i].y);
            }
        }
        self.sync_ghosts();
    }

    /// Refreshes the ghost copies of every row (periodic gels; a no-op otherwise).
    pub(crate) fn sync_ghosts(&mut self) {
        if self.period.is_some() {
            for j in 0..self.rows.len() {
                let r = self.rows[j];
                self.sync_row_ghosts(&r);
            }
        }
    }

    fn sync_row_ghosts(&mut self, r: &RowSlots) {
        if self.period.is_some() {
            for a in [&mut self.x, &mut self.y, &mut self.z] {
                let a = a.as_mut_slice();
                if a.is_empty() {
                    continue;
                }
                for g in 1..=r.ghosts {
                    a[r.slot - g] = a[r.slot + r.len - g];
                    a[r.slot + r.len + g - 1] = a[r.slot + g - 1];
                }
            }
        }
    }

    /// Bytes held per bead, padding included.
    pub fn bytes_per_bead(&self) -> f64 {
        let arrays = [
            &self.x, &self.y, &self.vx, &self.vy, &self.fx, &self.fy, &self.mx, &self.my, &self.rx, &self.ry,
            &self.z, &self.vz, &self.fz, &self.mz, &self.rz,
        ];
        let bytes: usize = arrays.iter().map(|a| a.bytes()).sum::<usize>()
            + self.rows.len() * std::mem::size_of::<RowSlots>()
            + self.slot_of.len() * std::mem::size_of::<u32>();
        bytes as f64 / self.beads.max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gel::lattice::build;
    use crate::gel::{LatticeKind, Walls};

    #[test]
    fn ids_and_slots_round_trip_and_rows_are_aligned() {
        for (kind, walls) in
            [(LatticeKind::Triangular, Walls::Pinned), (LatticeKind::Square, Walls::Periodic)]
        {
            let l = build(kind, 1.0, 13.0, 5.0, walls);
            let s = BeadStore::from_lattice(&l);
            assert_eq!(s.len(), l.pos.len());
            for r in s.rows() {
                assert_eq!(r.slot % LANES, 0);
                assert_eq!(
                    (s.x.as_slice().as_ptr() as usize + 8 * r.slot) % 64,
                    0,
                    "row start not 64-byte aligned"
                );
                assert!(r.stride() >= r.len + 2);
            }
            let mut seen = std::collections::HashSet::new();
            for id in 0..s.len() {
                let slot = s.slot(id);
                assert!(seen.insert(slot));
                assert_eq!(s.id_of_slot(slot), Some(id));
                assert_eq!(s.position(id), l.pos[id]);
                assert_eq!(s.mobility(id), l.mobility[id]);
            }
            assert_eq!(s.id_of_slot(s.rows()[0].slot + s.rows()[0].len), None, "padding holds no bead");
            assert!(s.positions().eq(l.pos.iter().copied()));
            assert!(s.references().eq(l.pos.iter().copied()));
        }
    }

    #[test]
    fn flat_copies_round_trip_and_ghosts_follow_the_seam_beads() {
        let l = build(LatticeKind::Triangular, 1.0, 9.0, 3.0, Walls::Periodic);
        let mut s = BeadStore::from_lattice(&l);
        let flat: Vec<f64> = (0..2 * s.len()).map(|k| k as f64 * 0.25).collect();
        s.set_positions_from(&flat);
        s.set_velocities_from(&flat);
        let (mut p, mut v) = (vec![0.0; flat.len()], vec![0.0; flat.len()]);
        s.copy_positions_to(&mut p);
        s.copy_velocities_to(&mut v);
        assert_eq!((p.as_slice(), v.as_slice()), (flat.as_slice(), flat.as_slice()));
        let x = s.x.as_slice();
        for r in s.rows() {
            assert_eq!(x[r.slot - 1], x[r.slot + r.len - 1], "left ghost is the row's last bead");
            assert_eq!(x[r.slot + r.len], x[r.slot], "right ghost is the row's first bead");
        }
        let last = s.rows()[1].first_id + s.rows()[1].len - 1;
        s.set_position(last, Vector::new(-7.0, 1.0));
        assert_eq!(s.x.as_slice()[s.rows()[1].slot - 1], -7.0);
        s.add_force(3, Vector::new(1.0, 2.0));
        let mut all = vec![Vector::ZERO; s.len()];
        all[3] = Vector::new(1.0, 2.0);
        all[s.len() - 1] = Vector::new(0.5, 0.0);
        s.add_forces(&all);
        assert_eq!(s.external_force(3), Vector::new(2.0, 4.0));
        assert_eq!(s.external_force(s.len() - 1), Vector::new(0.5, 0.0));
        s.clear_forces();
        assert_eq!(s.external_force(3), Vector::ZERO);
        assert!(s.bytes_per_bead() >= 80.0);
    }
}
