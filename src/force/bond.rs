//! Bonds of the network (paper eq. 5): U(r) = K/2 (r - l)^2 - (L/r)^6 for each bonded pair,
//! l the bond's spring rest length (L, or sqrt 2 L for a square lattice's diagonals).

use rapier2d_f64::math::Vector;

pub use super::law::rest_length;

use super::law::bond_energy;
use super::stability::{band_edge_rate, power_iteration_rate, BondList, POWER_ITERATIONS, POWER_MARGIN};
use super::GelForce;
use crate::gel::lattice::Lattice;
use crate::gel::Gel;
use crate::geometry::separation;

/// The bonds of the network, eq. 5 (a `GelForce`), cut into blocks for the parallel kernel.
pub struct BondTerm {
    /// Bonded pairs (a < b), sorted by a.
    pub pairs: Vec<[u32; 2]>,
    /// Spring rest length l of each bond.
    pub rest: Vec<f64>,
    /// Spring constant K.
    pub stiffness: f64,
    /// L of the -(L/r)^6 term.
    pub lj_length: f64,
    /// Period in x, with periodic walls.
    pub period: Option<f64>,
    /// Beads per block (B), and the bonds whose first bead lies in block k:
    /// `block_start[k]..block_start[k + 1]`.
    block: usize,
    block_start: Vec<usize>,
}

/// Beads per block, at least. A bond reaches at most a row ahead (b - a <= reach), so with
/// blocks longer than the reach the bonds of block k touch only blocks k and k + 1, and all
/// even blocks can run at once, then all odd ones. A bead then receives its bonds in the same order
/// whatever the number of threads, and energies are summed block by block in order, so the
/// results are bit-identical with any number of threads. Gels of fewer than
/// `PARALLEL_MIN_BONDS` bonds stay on the calling thread (handing work to a pool costs more
/// than it saves there).
const MIN_BLOCK: usize = 4096;
pub(crate) const PARALLEL_MIN_BONDS: usize = 100_000;

impl BondTerm {
    /// Sorts the bonds by first bead and cuts them into blocks (see `MIN_BLOCK`).
    pub fn new(
        pairs: Vec<[u32; 2]>,
        rest: Vec<f64>,
        stiffness: f64,
        lj_length: f64,
        period: Option<f64>,
        beads: usize,
    ) -> Self {
        let mut bonds: Vec<([u32; 2], f64)> =
            pairs.iter().zip(rest).map(|(&[a, b], r)| ([a.min(b), a.max(b)], r)).collect();
        bonds.sort_by_key(|(p, _)| p[0]); // stable: the lattice's order within a bead
        let (pairs, rest): (Vec<[u32; 2]>, Vec<f64>) = bonds.into_iter().unzip();
        let reach = pairs.iter().map(|&[a, b]| (b - a) as usize).max().unwrap_or(0);
        let block = MIN_BLOCK.max(reach + 1);
        let blocks = beads.div_ceil(block).max(1);
        let block_start =
            (0..=blocks).map(|k| pairs.partition_point(|&[a, _]| (a as usize) < k * block)).collect();
        Self { pairs, rest, stiffness, lj_length, period, block, block_start }
    }

    /// The bonds as the stability estimates read them; `rest` reads `self.rest`.
    pub(crate) fn list<'a>(&'a self, rest: &'a dyn Fn(usize) -> f64) -> BondList<'a> {
        BondList {
            pairs: &self.pairs,
            rest,
            stiffness: self.stiffness,
            lj_length: self.lj_length,
            period: self.period,
        }
    }

    /// Number of blocks.
    pub fn block_count(&self) -> usize {
        self.block_start.len() - 1
    }

    /// The bonds of block k.
    pub fn block(&self, k: usize) -> &[[u32; 2]] {
        &self.pairs[self.block_start[k]..self.block_start[k + 1]]
    }

    /// Stiffness d2U/dr2, tension (dU/dr)/r and direction of each bond at the given positions:
    /// the parts of the Hessian used for the time-step bound.
    pub(crate) fn linear_stiffness(&self, pos: &[Vector]) -> Vec<(f64, f64, Vector)> {
        let l6 = self.lj_length.powi(6);
        self.pairs
            .iter()
            .zip(&self.rest)
            .map(|(&[a, b], &rest)| {
                let d = separation(pos[a as usize], pos[b as usize], self.period);
                let r = d.length();
                let (_, du) = bond_energy(self.stiffness, rest, l6, r);
                let d2u = self.stiffness - 42.0 * l6 / r.powi(8);
                (d2u, du / r, d / r)
            })
            .collect()
    }

    /// The kernel, block by block (even blocks, then odd ones), on this thread or on rayon's
    /// pool. Both give the same bits (see `MIN_BLOCK`). Block k writes only beads
    /// `k B .. (k + 2) B`, so each block of a phase gets its own window of the force array.
    pub fn accumulate_with(&self, pos: &[Vector], force: &mut [Vector], parallel: bool) -> f64 {
        use rayon::prelude::*;
        let (k, l6, period) = (self.stiffness, self.lj_length.powi(6), self.period);
        let b = self.block;
        let mut energy = 0.0;
        for parity in 0..2 {
            let windows = force.get_mut(parity * b..).unwrap_or_default();
            let block = |(j, window): (usize, &mut [Vector])| {
                let kb = 2 * j + parity;
                let range = self.block_start[kb]..self.block_start[kb + 1];
                let (pairs, rest) = (&self.pairs[range.clone()], &self.rest[range]);
                let first = kb * b;
                match period {
                    Some(_) => bond_block(pairs, rest, pos, window, first, k, l6, period),
                    None => bond_block(pairs, rest, pos, window, first, k, l6, None),
                }
            };
            let partial: Vec<f64> = if parallel {
                windows.par_chunks_mut(2 * b).enumerate().map(block).collect()
            } else {
                windows.chunks_mut(2 * b).enumerate().map(block).collect()
            };
            energy += partial.iter().sum::<f64>();
        }
        energy
    }
}

impl BondTerm {
    /// Power iteration on this network's mass-weighted Hessian at the gel's positions
    /// (`stability::power_iteration_rate`): converges from below.
    pub(crate) fn power_iteration_rate(&self, gel: &Gel, iterations: usize) -> f64 {
        let pos: Vec<Vector> = gel.positions().collect();
        power_iteration_rate(gel, &self.pairs, self.linear_stiffness(&pos), iterations)
    }
}

/// The bond network's share of omega_max^2 for a just-built lattice: its band edge, or (an
/// irregular network) power iteration with a 5 % margin on the bond term built from it.
pub(crate) fn lattice_bond_rate(gel: &Gel, lattice: Lattice, stiffness: f64, bond_length: f64) -> f64 {
    let scale = &lattice.bond_scale;
    let list = BondList {
        pairs: &lattice.bonds,
        rest: &|i| scale[i] * bond_length,
        stiffness,
        lj_length: bond_length,
        period: lattice.info.period,
    };
    if let Some(rate) = band_edge_rate(gel, &list) {
        return rate;
    }
    let rest = lattice.bond_scale.iter().map(|s| s * bond_length).collect();
    let n = lattice.pos.len();
    let bonds = BondTerm::new(lattice.bonds, rest, stiffness, bond_length, lattice.info.period, n);
    bonds.power_iteration_rate(gel, POWER_ITERATIONS) * POWER_MARGIN
}

impl GelForce for BondTerm {
    fn name(&self) -> &'static str {
        "bond"
    }

    fn accumulate(&mut self, pos: &[Vector], force: &mut [Vector]) -> f64 {
        self.accumulate_with(pos, force, self.pairs.len() >= PARALLEL_MIN_BONDS)
    }

    /// The lattice's band edge when the network is an undeformed lattice (a bound, one pass over
    /// the bonds); otherwise power iteration on the network's mass-weighted Hessian, which
    /// converges from below, so a 5 % margin is added (`force::stability`).
    fn max_mode_rate(&self, gel: &Gel) -> f64 {
        band_edge_rate(gel, &self.list(&|i| self.rest[i]))
            .unwrap_or_else(|| self.power_iteration_rate(gel, POWER_ITERATIONS) * POWER_MARGIN)
    }
}

/// Forces and energy of one block of bonds into its window of the force array, which starts
/// at bead `first`; the caller matches `period` so that the non-periodic loop carries no
/// minimum-image rounding.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn bond_block(
    pairs: &[[u32; 2]],
    rest: &[f64],
    pos: &[Vector],
    window: &mut [Vector],
    first: usize,
    k: f64,
    l6: f64,
    period: Option<f64>,
) -> f64 {
    let mut energy = 0.0;
    for (&[a, b], &rest) in pairs.iter().zip(rest) {
        let (a, b) = (a as usize, b as usize);
        let (e, f) = bond_force(pos[a], pos[b], rest, k, l6, period);
        energy += e;
        window[a - first] += f;
        window[b - first] -= f;
    }
    energy
}

/// Energy of one bond and its force on bead a (minus that on b): one square root and one
/// division, the hot loop's whole arithmetic.
#[inline(always)]
fn bond_force(pa: Vector, pb: Vector, rest: f64, k: f64, l6: f64, period: Option<f64>) -> (f64, Vector) {
    let d = match period {
        Some(_) => separation(pa, pb, period),
        None => pb - pa,
    };
    let r2 = d.length_squared();
    let inv_r = 1.0 / r2.sqrt();
    let inv_r2 = inv_r * inv_r;
    let s6 = l6 * inv_r2 * inv_r2 * inv_r2;
    let stretch = r2 * inv_r - rest;
    // (dU/dr) / r with dU/dr = K (r - l) + 6 s6 / r.
    (0.5 * k * stretch * stretch - s6, d * ((k * stretch + 6.0 * s6 * inv_r) * inv_r))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/model.md: r0 is about L - 6/(K L); the exact root must satisfy U'(r0) = 0.
    #[test]
    fn rest_length_is_the_stable_root() {
        let r0 = rest_length(2000.0, 1.0, 1.0).unwrap();
        assert!(bond_energy(2000.0, 1.0, 1.0, r0).1.abs() < 1e-9);
        // First-order estimate; the second-order correction is ~ 42*6^2/K^3 relative ~ 1e-6.
        assert!((r0 - (1.0 - 6.0 / 2000.0)).abs() < 1e-4, "r0 = {r0}");
        assert!(rest_length(50.0, 1.0, 1.0).is_none(), "K = 50 cannot hold the r^-6 term");
    }
}
