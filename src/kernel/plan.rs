//! The implicit topology of a lattice: per row, which columns have a bond to the right and
//! which have each of the bonds to the row above (the half stencil), worked out from the row
//! layout `lattice::build` records, and checked against the bond list it builds.
//!
//! Stencils (c = column offset of the neighbour in the row above, "up types" in x order):
//! - triangular, row above shifted right by a/2: up-left c = -1, up-right c = 0;
//! - triangular, row above shifted left: up-left c = 0, up-right c = +1;
//! - square: up-left diagonal c = -1, up c = 0, up-right diagonal c = +1.
//!
//! Walls: without a period a bond exists where both ends are in their rows (column ranges
//! below); pinned, roller and free walls differ only in mobility, which the store holds. With a
//! period every column has every bond, the neighbour across the seam being read from the row's
//! ghost slots (`gel::store`).

use std::f64::consts::SQRT_2;

use super::params::KernelError;
use crate::gel::lattice::{Lattice, LatticeRow};
use crate::gel::store::{row_slots, LANES};
use crate::gel::LatticeKind;

/// Bonds from a row to the row above (at most three: the square lattice).
pub(crate) const MAX_UP: usize = 3;

#[derive(Debug, Clone)]
pub(crate) struct UpPlan {
    /// First slot of the row above.
    pub slot: usize,
    /// Column offset of each up type (the first `Plan::up_types`).
    pub offset: [isize; MAX_UP],
    /// Columns `lo..hi` that have a bond of each up type.
    pub range: [(usize, usize); MAX_UP],
}

#[derive(Debug, Clone)]
pub(crate) struct RowPlan {
    pub first_id: usize,
    pub len: usize,
    pub slot: usize,
    /// Blocks of `LANES` columns covering the row.
    pub blocks: usize,
    /// Columns `0..right` have a bond to the right (across the seam for the last one, if periodic).
    pub right: usize,
    pub up: Option<UpPlan>,
}

#[derive(Debug, Clone)]
pub(crate) struct Plan {
    pub rows: Vec<RowPlan>,
    /// 2 (triangular) or 3 (square).
    pub up_types: usize,
    /// Rest length of each up type in bond lengths (1 or sqrt 2), as `lattice::build` records.
    pub up_scale: [f64; MAX_UP],
    pub periodic: bool,
    /// The largest row stride in slots.
    pub max_stride: usize,
}

impl Plan {
    pub(crate) fn new(l: &Lattice) -> Result<Plan, KernelError> {
        let slots = row_slots(&l.rows);
        let periodic = l.info.period.is_some();
        let (up_types, up_scale) = match l.info.kind {
            LatticeKind::Triangular => (2, [1.0, 1.0, 0.0]),
            LatticeKind::Square => (3, [SQRT_2, 1.0, SQRT_2]),
        };
        if periodic {
            if let Some(r) = l.rows.iter().find(|r| r.len < 3) {
                return Err(KernelError::Unsupported(format!(
                    "a periodic row of {} beads (a bead would be bonded to its own image)",
                    r.len
                )));
            }
        }
        let mut rows = Vec::with_capacity(l.rows.len());
        for (j, (r, s)) in l.rows.iter().zip(&slots).enumerate() {
            let up = match (l.rows.get(j + 1), slots.get(j + 1)) {
                (Some(above), Some(above_slots)) => {
                    let stack = Stack { kind: l.info.kind, up_types, periodic };
                    Some(stack.up_plan(j, r, above, above_slots.slot)?)
                }
                _ => None,
            };
            rows.push(RowPlan {
                first_id: r.first,
                len: r.len,
                slot: s.slot,
                blocks: r.len.div_ceil(LANES),
                right: if periodic { r.len } else { r.len.saturating_sub(1) },
                up,
            });
        }
        check_interiors(&rows, up_types)?;
        let max_stride = slots.iter().map(|s| s.stride()).max().unwrap_or(LANES);
        let plan = Plan { rows, up_types, up_scale, periodic, max_stride };
        plan.check_bonds(l)?;
        Ok(plan)
    }

    /// The bonds the stencil implies, as (ids a < b, rest length in bond lengths), in sweep
    /// order: row by row, column by column, right bond then up types in x order.
    pub(crate) fn bonds(&self) -> Vec<([u32; 2], f64)> {
        let mut out = Vec::new();
        for (j, row) in self.rows.iter().enumerate() {
            let above = self.rows.get(j + 1);
            for c in 0..row.len {
                let id = (row.first_id + c) as u32;
                let pair = |other: usize| [id.min(other as u32), id.max(other as u32)];
                if c < row.right {
                    out.push((pair(row.first_id + (c + 1) % row.len), 1.0));
                }
                if let (Some(up), Some(above)) = (&row.up, above) {
                    for u in 0..self.up_types {
                        let (lo, hi) = up.range[u];
                        if (lo..hi).contains(&c) {
                            let k = (c as isize + up.offset[u]).rem_euclid(above.len as isize) as usize;
                            out.push((pair(above.first_id + k), self.up_scale[u]));
                        }
                    }
                }
            }
        }
        out
    }

    /// The stencil bond from `owner` to `other`, if there is one: its kind (0 the bond to the
    /// right, 1 + u up type u) and rest length in bond lengths.
    fn stencil_bond(&self, owner: usize, other: usize) -> Option<(usize, f64)> {
        let j = self.rows.partition_point(|r| r.first_id + r.len <= owner);
        let row = self.rows.get(j)?;
        let c = owner - row.first_id;
        if c < row.right && other == row.first_id + (c + 1) % row.len {
            return Some((0, 1.0));
        }
        let (up, above) = (row.up.as_ref()?, self.rows.get(j + 1)?);
        (0..self.up_types).find_map(|u| {
            let (lo, hi) = up.range[u];
            let k = (c as isize + up.offset[u]).rem_euclid(above.len as isize) as usize;
            ((lo..hi).contains(&c) && other == above.first_id + k).then_some((1 + u, self.up_scale[u]))
        })
    }

    /// The stencil must give exactly the builder's bonds and rest lengths, or the kernel would
    /// silently simulate another network: as many bonds, each of the builder's a stencil bond
    /// with its rest length, none twice. One pass and a flag per stencil bond (a few bytes a
    /// bead), not two sorted copies of the bond list (which cost 100 MB on 1M beads).
    fn check_bonds(&self, l: &Lattice) -> Result<(), KernelError> {
        let implied: usize = self
            .rows
            .iter()
            .enumerate()
            .map(|(j, r)| {
                let up: usize = match (&r.up, self.rows.get(j + 1)) {
                    (Some(up), Some(_)) => up.range[..self.up_types].iter().map(|(lo, hi)| hi - lo).sum(),
                    _ => 0,
                };
                r.right + up
            })
            .sum();
        if implied != l.bonds.len() {
            return Err(KernelError::Unsupported(format!(
                "the stencil gives {implied} bonds, the lattice has {}",
                l.bonds.len()
            )));
        }
        let kinds = 1 + self.up_types;
        let mut seen = vec![false; kinds * l.pos.len()];
        for (&[a, b], &scale) in l.bonds.iter().zip(&l.bond_scale) {
            let (a, b) = (a as usize, b as usize);
            let found = (self.stencil_bond(a, b).map(|(k, rest)| (a, k, rest)))
                .or_else(|| self.stencil_bond(b, a).map(|(k, rest)| (b, k, rest)));
            match found {
                Some((owner, k, rest)) if rest == scale && !seen[owner * kinds + k] => {
                    seen[owner * kinds + k] = true
                }
                _ => {
                    return Err(KernelError::Unsupported(format!(
                        "the lattice's bond {:?} (rest {scale}) is not a stencil bond, or appears twice",
                        [a, b]
                    )))
                }
            }
        }
        Ok(())
    }
}

/// What the bonds between two rows depend on besides the rows themselves.
struct Stack {
    kind: LatticeKind,
    up_types: usize,
    periodic: bool,
}

impl Stack {
    /// The bonds from row `j` (`r`) to the row above it (`above`, from slot `slot`): each up
    /// type's column offset and the columns that have it. Refused unless the two rows are
    /// stacked as the lattice's rows are.
    fn up_plan(
        &self,
        j: usize,
        r: &LatticeRow,
        above: &LatticeRow,
        slot: usize,
    ) -> Result<UpPlan, KernelError> {
        let unsupported = |why: String| Err(KernelError::Unsupported(why));
        let offset = match (self.kind, r.shifted, above.shifted) {
            (LatticeKind::Triangular, false, true) => [-1, 0, 0],
            (LatticeKind::Triangular, true, false) => [0, 1, 0],
            (LatticeKind::Square, false, false) => [-1, 0, 1],
            _ => return unsupported(format!("rows {j} and {} are not stacked as a lattice", j + 1)),
        };
        if self.periodic && above.len != r.len {
            return unsupported(format!("periodic rows {j} and {} differ in length", j + 1));
        }
        // The gather of row j + 1 reads this row's up-type buffers at columns
        // k - c for its columns k; only -1 ..= len are kept valid (`sweep`).
        if offset.iter().take(self.up_types).any(|&c| above.len as isize - 1 - c > r.len as isize) {
            return unsupported(format!("row {} is too long for the row below it", j + 1));
        }
        let mut range = [(0, 0); MAX_UP];
        for (u, &c) in offset.iter().take(self.up_types).enumerate() {
            range[u] = if self.periodic {
                (0, r.len)
            } else {
                let lo = (-c).max(0) as usize;
                let hi = (above.len as isize - c).clamp(0, r.len as isize) as usize;
                (lo, hi.max(lo))
            };
        }
        Ok(UpPlan { slot, offset, range })
    }
}

/// The sweep masks only a row's first and last block: every block between must hold
/// every bond in every lane.
fn check_interiors(rows: &[RowPlan], up_types: usize) -> Result<(), KernelError> {
    for (j, row) in rows.iter().enumerate().filter(|(_, r)| r.blocks > 2) {
        let inner = (LANES, (row.blocks - 1) * LANES);
        let mut ranges = row.up.iter().flat_map(|u| u.range.iter().take(up_types).copied());
        if row.right < inner.1 || ranges.any(|(lo, hi)| lo > inner.0 || hi < inner.1) {
            return Err(KernelError::Unsupported(format!("row {j} lacks bonds in its interior")));
        }
    }
    Ok(())
}
