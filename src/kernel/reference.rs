//! The generic bond-list kernel in the canonical summation order: the reference the structured
//! kernel is tested against, bit for bit. It works from the explicit bond list of
//! `lattice::build` (not from the stencil), computes each bond with `force::bond`'s expression,
//! and gathers each bead's bonds in the canonical order, which it derives from geometry alone:
//! a bead's neighbours sorted by (row below, same row, row above), then by x, from the
//! minimum-image separations of the unloaded lattice. The step is `force::bond`'s forces summed
//! that way, then the library's own `leapfrog_step`.
//!
//! It is O(bonds) with an adjacency list, allocation-free per call apart from one scratch
//! array of bond forces; it is not meant to be fast.

use rapier2d_f64::math::Vector;

use super::params::BondParams;
use crate::gel::lattice::Lattice;

use crate::geometry::separation;
use crate::integrate::{leapfrog_step, ArrayBeads};

/// Energy of one bond a-b and its force on bead a: the expression of `force::bond`'s private
/// `bond_force`, operation for operation (a test checks the bits against `BondTerm`).
#[inline(always)]
pub fn bond_force(pa: Vector, pb: Vector, rest: f64, k: f64, l6: f64, period: Option<f64>) -> (f64, Vector) {
    let d = match period {
        Some(_) => separation(pa, pb, period),
        None => pb - pa,
    };
    let r2 = d.length_squared();
    let inv_r = 1.0 / r2.sqrt();
    let inv_r2 = inv_r * inv_r;
    let s6 = l6 * inv_r2 * inv_r2 * inv_r2;
    let stretch = r2 * inv_r - rest;
    (0.5 * k * stretch * stretch - s6, d * ((k * stretch + 6.0 * s6 * inv_r) * inv_r))
}

/// Where a neighbour lies, for the canonical order: -1 the row below, 0 the same row, 1 above.
fn row_class(d: Vector) -> i8 {
    if d.y < 0.0 {
        -1
    } else if d.y > 0.0 {
        1
    } else {
        0
    }
}

/// The generic bond list evaluated in the structured kernel's canonical per-bead order:
/// the bit-exact reference the kernel is tested against.
pub struct CanonicalBonds {
    /// Bonds (a < b) and their rest lengths.
    pairs: Vec<[u32; 2]>,
    rest: Vec<f64>,
    stiffness: f64,
    l6: f64,
    period: Option<f64>,
    /// Bead i's bonds in canonical order, `adjacency[start[i]..start[i + 1]]`: (bond, whether
    /// i is the bond's first bead).
    adjacency: Vec<(u32, bool)>,
    start: Vec<usize>,
    /// Bonds owned by each bead (the other end above, or to the right in the same row), in
    /// canonical order, `owned[owned_start[i]..owned_start[i + 1]]`.
    owned: Vec<u32>,
    owned_start: Vec<usize>,
    /// First id and length of each row (energy lanes are columns mod 8 within a row).
    rows: Vec<(usize, usize)>,
}

impl CanonicalBonds {
    /// The bonds of lattice `l` with parameters `p`.
    pub fn new(l: &Lattice, p: BondParams) -> CanonicalBonds {
        let period = l.info.period;
        let n = l.pos.len();
        let pairs: Vec<[u32; 2]> = l.bonds.iter().map(|&[a, b]| [a.min(b), a.max(b)]).collect();
        let rest = l.bond_scale.iter().map(|s| s * p.bond_length).collect();
        // (class, dx) of each bond seen from each end, on the unloaded lattice.
        let mut seen: Vec<Vec<(i8, f64, u32, bool)>> = vec![Vec::new(); n];
        for (k, &[a, b]) in pairs.iter().enumerate() {
            let d = separation(l.pos[a as usize], l.pos[b as usize], period);
            seen[a as usize].push((row_class(d), d.x, k as u32, true));
            seen[b as usize].push((row_class(-d), -d.x, k as u32, false));
        }
        let (mut adjacency, mut start, mut owned, mut owned_start) =
            (Vec::new(), vec![0], Vec::new(), vec![0]);
        for mut list in seen {
            list.sort_by(|x, y| (x.0, x.1).partial_cmp(&(y.0, y.1)).expect("finite lattice"));
            adjacency.extend(list.iter().map(|&(_, _, k, first)| (k, first)));
            start.push(adjacency.len());
            owned.extend(
                list.iter().filter(|&&(class, dx, _, _)| class > 0 || (class == 0 && dx > 0.0)).map(|e| e.2),
            );
            owned_start.push(owned.len());
        }
        CanonicalBonds {
            pairs,
            rest,
            stiffness: p.stiffness,
            l6: p.lj_length.powi(6),
            period,
            adjacency,
            start,
            owned,
            owned_start,
            rows: l.rows.iter().map(|r| (r.first, r.len)).collect(),
        }
    }

    /// Total force on every bead at `pos` into `out`: its bonds in canonical order starting from
    /// +0, then `external[i]`, then `body`; returns the bond energy (per row: eight lane sums
    /// over the beads' owned bonds in column order, added lane 0 to 7; rows added bottom up).
    pub fn forces(&self, pos: &[Vector], external: &[Vector], body: Vector, out: &mut [Vector]) -> f64 {
        let bonds: Vec<(f64, Vector)> = self
            .pairs
            .iter()
            .zip(&self.rest)
            .map(|(&[a, b], &rest)| {
                bond_force(pos[a as usize], pos[b as usize], rest, self.stiffness, self.l6, self.period)
            })
            .collect();
        for (i, f) in out.iter_mut().enumerate() {
            let mut s = Vector::ZERO;
            for &(k, first) in &self.adjacency[self.start[i]..self.start[i + 1]] {
                let fk = bonds[k as usize].1;
                s = if first { s + fk } else { s - fk };
            }
            *f = s + external[i] + body;
        }
        let mut energy = 0.0;
        for &(first, len) in &self.rows {
            let mut lanes = [0.0; 8];
            for c in 0..len {
                let i = first + c;
                for &k in &self.owned[self.owned_start[i]..self.owned_start[i + 1]] {
                    lanes[c % 8] += bonds[k as usize].0;
                }
            }
            let mut row = lanes[0];
            for l in &lanes[1..] {
                row += l;
            }
            energy += row;
        }
        energy
    }

    /// One step of the beads: forces at `beads.pos` (plus `external` and `body`) into
    /// `beads.force`, then the library's `leapfrog_step`; returns its (displacement, bead) and
    /// the bond energy at the start of the step.
    pub fn step(
        &self,
        beads: &mut ArrayBeads,
        external: &[Vector],
        body: Vector,
        dt: f64,
    ) -> ((f64, usize), f64) {
        let mut force = std::mem::take(&mut beads.force);
        let energy = self.forces(&beads.pos, external, body, &mut force);
        beads.force = force;
        (leapfrog_step(beads, dt), energy)
    }
}
