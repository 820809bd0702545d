//! The implicit topology of a row-structured gel, in 2D (triangular and square lattices) and
//! 3D (the FCC slab): per row, its *links* (each a bond type it owns: the row it reaches, the
//! column offset, the columns that have it) and its *incoming* links (the bonds other rows
//! own to it), derived from the explicit bond list and the unloaded positions, and checked
//! to give every bond exactly once.
//!
//! Rows and layers: a row is the beads along x at one (layer, row in layer); a 2D lattice is
//! layers of one row. Rows are numbered bottom layer first, z order within a layer, so bead
//! ids are row-major.
//!
//! Ownership and the canonical order are geometric. A bead's neighbours are ordered by the
//! key (class of dy, dz, dx) of their separation on the unloaded gel (minimum image on a
//! periodic axis; the class of dy is -1, 0 or 1): the layer below first, then the row below
//! in the layer, the left and the right neighbour, the row above, the layer above, each by x.
//! A bond is owned by the end whose key for the other is positive (the lower, or left, end),
//! so a bead's incoming bonds all come before its own in that order. The stencils this gives:
//! - triangular (2D): the right neighbour and two up types in the row above (offsets -1, 0
//!   or 0, +1 by the rows' shift);
//! - square (2D): right, and the up-left diagonal, up and up-right diagonal;
//! - FCC (3D): right, two in the next row of the layer, three in the layer above (in one or
//!   two rows).
//!
//! Walls: without a period a link covers the columns that have its bond (a contiguous range);
//! pinned, roller and free walls differ only in mobility, which the store holds. With a period
//! in x every column has every link, the neighbour across the seam being read from the row's
//! ghost slots (`gel::store`); a period in z is a link from a layer's last row to its first.

use std::cmp::Ordering;

use super::params::KernelError;
use crate::gel::fcc::FccSlab;
use crate::gel::lattice::Lattice;
use crate::gel::store::{row_slots, RowSlots, FCC_GHOSTS, LANES};

/// Links a row owns at most (the FCC's 6 of 12 bonds; also its incoming links at most).
pub(crate) const MAX_LINKS: usize = 6;

/// A bond type a row owns.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Link {
    /// The row the other ends are in, and its first slot.
    pub row: usize,
    pub slot: usize,
    /// The other end of column c's bond is column c + offset (in -1..=1; the ghost slots
    /// hold columns -1 and len of a periodic row).
    pub offset: isize,
    /// Columns `lo..hi` that have the bond.
    pub range: (usize, usize),
    /// Rest length in bond lengths (1, or sqrt 2 for a square lattice's diagonals).
    pub scale: f64,
    /// The separation owner to other on the unloaded gel (the canonical order's key).
    pub d: [f64; 3],
}

/// A link another row (or this row's left neighbour) owns to this row: column c receives
/// `-` the force `row`'s link `link` stored at column c - offset.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Incoming {
    pub row: usize,
    pub link: usize,
    pub offset: isize,
}

#[derive(Debug, Clone)]
pub(crate) struct RowPlan {
    pub first_id: usize,
    pub len: usize,
    pub slot: usize,
    /// Blocks of `LANES` columns covering the row.
    pub blocks: usize,
    pub layer: usize,
    /// Owned links in canonical order (the first `n_links`).
    pub links: [Link; MAX_LINKS],
    pub n_links: usize,
    /// Incoming links in canonical order (the first `n_in`).
    pub incoming: [Incoming; MAX_LINKS],
    pub n_in: usize,
}

/// Which sweep a plan needs: the links per row it is compiled for and the components.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stencil {
    Triangular,
    Square,
    Fcc,
}

impl Stencil {
    /// Links (and incoming links) per row the sweep is unrolled for.
    pub(crate) fn links(self) -> usize {
        match self {
            Stencil::Triangular => 3,
            Stencil::Square => 4,
            Stencil::Fcc => 6,
        }
    }

    pub(crate) fn dims(self) -> usize {
        if self == Stencil::Fcc {
            3
        } else {
            2
        }
    }
}

#[derive(Debug, Clone)]
pub(crate) struct Plan {
    pub rows: Vec<RowPlan>,
    /// Rows `lo..hi` of each layer, bottom up.
    pub layers: Vec<(usize, usize)>,
    pub stencil: Stencil,
    pub period_x: Option<f64>,
    pub period_z: Option<f64>,
    /// The largest row stride in slots, and the most rows a layer has.
    pub max_stride: usize,
    pub max_layer_rows: usize,
    /// Ghost slots per side of each row (`RowSlots::ghosts`): a link's offset is at most this.
    pub ghosts: usize,
}

/// A gel as the plan reads it: rows (first id, length, layer), positions, bonds and their rest
/// lengths in bond lengths, periods in x and z.
struct RowGel<'a> {
    rows: Vec<(usize, usize, usize)>,
    pos: &'a dyn Fn(usize) -> [f64; 3],
    bonds: &'a [[u32; 2]],
    scale: &'a dyn Fn(usize) -> f64,
    period: [Option<f64>; 2],
}

impl Plan {
    /// The plan of a 2D lattice (each row its own layer).
    pub(crate) fn new(l: &Lattice) -> Result<Plan, KernelError> {
        let stencil = match l.info.kind {
            crate::gel::LatticeKind::Triangular => Stencil::Triangular,
            crate::gel::LatticeKind::Square => Stencil::Square,
        };
        let pos = |i: usize| [l.pos[i].x, l.pos[i].y, 0.0];
        let scale = |k: usize| l.bond_scale[k];
        let gel = RowGel {
            rows: l.rows.iter().enumerate().map(|(j, r)| (r.first, r.len, j)).collect(),
            pos: &pos,
            bonds: &l.bonds,
            scale: &scale,
            period: [l.info.period, None],
        };
        Plan::derive(&gel, row_slots(&l.rows), stencil)
    }

    /// The plan of an FCC slab.
    pub(crate) fn fcc(s: &FccSlab) -> Result<Plan, KernelError> {
        let pos = |i: usize| s.pos[i];
        let scale = |_: usize| 1.0;
        let gel = RowGel {
            rows: s.rows.iter().map(|r| (r.first, r.len, r.layer)).collect(),
            pos: &pos,
            bonds: &s.bonds,
            scale: &scale,
            period: [s.period_x, s.period_z],
        };
        let slots = crate::gel::store::slots_of(s.rows.iter().map(|r| (r.first, r.len)), FCC_GHOSTS);
        Plan::derive(&gel, slots, Stencil::Fcc)
    }

    fn derive(g: &RowGel, slots: Vec<RowSlots>, stencil: Stencil) -> Result<Plan, KernelError> {
        let unsupported = |why: String| Err(KernelError::Unsupported(why));
        let mut rows: Vec<RowPlan> = g
            .rows
            .iter()
            .zip(&slots)
            .map(|(&(first_id, len, layer), s)| RowPlan {
                first_id,
                len,
                slot: s.slot,
                blocks: len.div_ceil(LANES),
                layer,
                links: [Link::default(); MAX_LINKS],
                n_links: 0,
                incoming: [Incoming::default(); MAX_LINKS],
                n_in: 0,
            })
            .collect();
        let layers = layer_ranges(&rows)?;
        if g.period[0].is_some() {
            if let Some(r) = rows.iter().find(|r| r.len < 3) {
                return unsupported(format!(
                    "a periodic row of {} beads (a bead would be bonded to its own image)",
                    r.len
                ));
            }
        }
        if g.period[1].is_some() && layers.iter().any(|(lo, hi)| hi - lo < 4) {
            return unsupported("a z-periodic layer of fewer than 4 rows".into());
        }
        let ghosts = slots.first().map_or(1, |s| s.ghosts);
        let counts = link_bonds(g, &mut rows, stencil.links(), ghosts)?;
        close_links(&mut rows, &counts, g.period[0].is_some())?;
        add_incoming(&mut rows, ghosts)?;
        check_interiors(&rows)?;
        let max_stride = slots.iter().map(|s| s.stride()).max().unwrap_or(LANES);
        let max_layer_rows = layers.iter().map(|(lo, hi)| hi - lo).max().unwrap_or(0);
        Ok(Plan {
            rows,
            layers,
            stencil,
            period_x: g.period[0],
            period_z: g.period[1],
            max_stride,
            max_layer_rows,
            ghosts,
        })
    }

    /// The bonds the stencil implies, as (ids a < b, rest length in bond lengths), in sweep
    /// order: row by row, column by column, each column's links in canonical order.
    pub(crate) fn bonds(&self) -> Vec<([u32; 2], f64)> {
        let mut out = Vec::new();
        for row in &self.rows {
            for c in 0..row.len {
                let id = (row.first_id + c) as u32;
                for l in &row.links[..row.n_links] {
                    if (l.range.0..l.range.1).contains(&c) {
                        let other = &self.rows[l.row];
                        let k = (c as isize + l.offset).rem_euclid(other.len as isize) as usize;
                        let o = (other.first_id + k) as u32;
                        out.push(([id.min(o), id.max(o)], l.scale));
                    }
                }
            }
        }
        out
    }
}

/// The canonical order's key of a separation (see the module docs).
fn key_cmp(a: &[f64; 3], b: &[f64; 3]) -> Ordering {
    let class = |y: f64| (y > 0.0) as i8 - (y < 0.0) as i8;
    class(a[1]).cmp(&class(b[1])).then(a[2].total_cmp(&b[2])).then(a[0].total_cmp(&b[0]))
}

/// The separation p to q, by minimum image on the periodic axes (x, z).
fn separation(p: [f64; 3], q: [f64; 3], period: [Option<f64>; 2]) -> [f64; 3] {
    let wrap = |d: f64, per: Option<f64>| per.map_or(d, |p| d - p * (d / p).round());
    [wrap(q[0] - p[0], period[0]), q[1] - p[1], wrap(q[2] - p[2], period[1])]
}

fn layer_ranges(rows: &[RowPlan]) -> Result<Vec<(usize, usize)>, KernelError> {
    let mut layers: Vec<(usize, usize)> = Vec::new();
    for (j, r) in rows.iter().enumerate() {
        let n = layers.len();
        if n > 0 && r.layer == n - 1 {
            layers[n - 1].1 = j + 1;
        } else if r.layer == n {
            layers.push((j, j + 1));
        } else {
            return Err(KernelError::Unsupported(format!("row {j} is out of layer order")));
        }
    }
    Ok(layers)
}

/// Assigns every bond to a link of its owner's row (grouped by the row the other end is in
/// and the column offset); returns each link's column count, to check the ranges.
fn link_bonds(
    g: &RowGel,
    rows: &mut [RowPlan],
    max_links: usize,
    ghosts: usize,
) -> Result<Vec<[usize; MAX_LINKS]>, KernelError> {
    let unsupported = |why: String| Err(KernelError::Unsupported(why));
    let ends: Vec<usize> = rows.iter().map(|r| r.first_id + r.len).collect();
    let row_of = |id: usize| ends.partition_point(|&end| end <= id);
    let mut counts = vec![[0usize; MAX_LINKS]; rows.len()];
    let mut lo_hi = vec![[(usize::MAX, 0usize); MAX_LINKS]; rows.len()];
    // One bit per (bead, link): a bond listed twice would otherwise pass for a missing one.
    let mut seen = vec![0u8; rows.last().map_or(0, |r| r.first_id + r.len)];
    for (k, &[a, b]) in g.bonds.iter().enumerate() {
        let (a, b) = (a as usize, b as usize);
        let d = separation((g.pos)(a), (g.pos)(b), g.period);
        let (owner, other, d) = match key_cmp(&d, &[0.0; 3]) {
            Ordering::Greater => (a, b, d),
            Ordering::Less => (b, a, d.map(|v| -v)),
            Ordering::Equal => return unsupported(format!("beads {a} and {b} coincide")),
        };
        let (j, t) = (row_of(owner), row_of(other));
        let (c, ct) = (owner - rows[j].first_id, other - rows[t].first_id);
        let mut offset = ct as isize - c as isize;
        let len_t = rows[t].len as isize;
        if g.period[0].is_some() && 2 * offset.abs() > len_t {
            offset -= offset.signum() * len_t;
        }
        let (slot, scale) = (rows[t].slot, (g.scale)(k));
        let row = &mut rows[j];
        let u = match row.links[..row.n_links].iter().position(|l| l.row == t && l.offset == offset) {
            Some(u) => u,
            None if row.n_links < max_links => {
                row.links[row.n_links] = Link { row: t, slot, offset, range: (0, 0), scale, d };
                row.n_links += 1;
                row.n_links - 1
            }
            None => return unsupported(format!("row {j} has more than {max_links} kinds of bond")),
        };
        if row.links[u].scale != scale || offset.unsigned_abs() > ghosts || seen[owner] & (1 << u) != 0 {
            return unsupported(format!(
                "the bond {:?} does not fit row {j}'s stencil, or appears twice",
                [a, b]
            ));
        }
        seen[owner] |= 1 << u;
        counts[j][u] += 1;
        let r = &mut lo_hi[j][u];
        *r = (r.0.min(c), r.1.max(c + 1));
    }
    for (row, r) in rows.iter_mut().zip(&lo_hi) {
        for (link, range) in row.links.iter_mut().zip(r) {
            link.range = *range;
        }
    }
    Ok(counts)
}

/// Each link's columns must be one contiguous range with one bond each (every column on a
/// periodic row); links go in canonical order.
fn close_links(
    rows: &mut [RowPlan],
    counts: &[[usize; MAX_LINKS]],
    periodic_x: bool,
) -> Result<(), KernelError> {
    for (j, row) in rows.iter_mut().enumerate() {
        for (link, count) in row.links[..row.n_links].iter().zip(counts[j]) {
            let (lo, hi) = link.range;
            if count != hi - lo || (periodic_x && (lo, hi) != (0, row.len)) {
                return Err(KernelError::Unsupported(format!(
                    "row {j}'s bonds of one kind are not one run of columns"
                )));
            }
        }
        row.links[..row.n_links].sort_by(|a, b| key_cmp(&a.d, &b.d));
    }
    Ok(())
}

/// Every row's incoming links, in canonical order; the gather of column c reads the owner's
/// column c - offset, and only columns -1 ..= len of a row's bond buffers are kept valid
/// (`sweep`).
fn add_incoming(rows: &mut [RowPlan], ghosts: usize) -> Result<(), KernelError> {
    let mut incoming: Vec<Vec<(Incoming, [f64; 3])>> = vec![Vec::new(); rows.len()];
    for (j, row) in rows.iter().enumerate() {
        for (u, l) in row.links[..row.n_links].iter().enumerate() {
            let target_len = rows[l.row].len as isize;
            if target_len - 1 - l.offset > (row.len + ghosts - 1) as isize {
                return Err(KernelError::Unsupported(format!(
                    "row {} is too long for row {j}, which bonds to it",
                    l.row
                )));
            }
            incoming[l.row].push((Incoming { row: j, link: u, offset: l.offset }, l.d.map(|v| -v)));
        }
    }
    for (j, (row, mut inc)) in rows.iter_mut().zip(incoming).enumerate() {
        if inc.len() > MAX_LINKS {
            return Err(KernelError::Unsupported(format!(
                "row {j} receives more than {MAX_LINKS} kinds of bond"
            )));
        }
        inc.sort_by(|a, b| key_cmp(&a.1, &b.1));
        row.n_in = inc.len();
        for (k, (i, _)) in inc.into_iter().enumerate() {
            row.incoming[k] = i;
        }
    }
    Ok(())
}

/// The sweep masks only a row's first and last block: every block between must hold
/// every bond in every lane.
fn check_interiors(rows: &[RowPlan]) -> Result<(), KernelError> {
    for (j, row) in rows.iter().enumerate().filter(|(_, r)| r.blocks > 2) {
        let inner = (LANES, (row.blocks - 1) * LANES);
        if row.links[..row.n_links].iter().any(|l| l.range.0 > inner.0 || l.range.1 < inner.1) {
            return Err(KernelError::Unsupported(format!("row {j} lacks bonds in its interior")));
        }
    }
    Ok(())
}
