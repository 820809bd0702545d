//! Bonds of the network (paper eq. 5): U(r) = K/2 (r - l)^2 - (L/r)^6 for each bonded pair,
//! l the bond's spring rest length (L, or sqrt 2 L for a square lattice's diagonals).

use rapier2d_f64::math::Vector;

use super::GelForce;
use crate::geometry::separation;

pub struct BondTerm {
    pub pairs: Vec<[u32; 2]>,
    /// Spring rest length l of each bond.
    pub rest: Vec<f64>,
    pub stiffness: f64,
    /// L of the -(L/r)^6 term.
    pub lj_length: f64,
    pub period: Option<f64>,
    /// Bonds of each bead (CSR: `incident[start[i]..start[i+1]]`), signed +1 for its first bead.
    start: Vec<u32>,
    incident: Vec<(u32, f64)>,
    /// Scratch: each bond's force on its first bead, this evaluation.
    bond_force: Vec<Vector>,
}

/// Work is split into chunks of this many bonds (or beads). The split depends only on the
/// system size, never on the thread count, so sums come out bit-identical with any number of
/// threads; it is also large enough that a 4.7k-bead gel runs in one or two chunks.
const CHUNK: usize = 8192;

/// Energy and dU/dr of one bond at length r.
#[inline(always)]
pub fn bond_energy(k: f64, rest: f64, l6: f64, r: f64) -> (f64, f64) {
    let inv_r2 = 1.0 / (r * r);
    let s6 = l6 * inv_r2 * inv_r2 * inv_r2;
    let stretch = r - rest;
    (0.5 * k * stretch * stretch - s6, k * stretch + 6.0 * s6 / r)
}

/// The stable zero-force length r0 of a bond (root of U'(r) = 0 with U'' > 0), if it has one:
/// about `rest - 6 / (K L)` for stiff bonds; too soft a bond collapses under the r^-6 term.
pub fn rest_length(k: f64, rest: f64, lj_length: f64) -> Option<f64> {
    let l6 = lj_length.powi(6);
    let du = |r: f64| bond_energy(k, rest, l6, r).1;
    let d2u = |r: f64| k - 42.0 * l6 / r.powi(8);
    // U' is convex for r > 0 with its minimum at r* where U'' = 0; the stable root lies in (r*, rest].
    let r_star = (42.0 * l6 / k).powf(1.0 / 8.0);
    if r_star >= rest || du(r_star) >= 0.0 {
        return None;
    }
    let (mut lo, mut hi) = (r_star, rest);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if du(mid) < 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    let r0 = 0.5 * (lo + hi);
    (d2u(r0) > 0.0).then_some(r0)
}

impl BondTerm {
    pub fn new(
        pairs: Vec<[u32; 2]>,
        rest: Vec<f64>,
        stiffness: f64,
        lj_length: f64,
        period: Option<f64>,
        beads: usize,
    ) -> Self {
        let mut count = vec![0u32; beads + 1];
        for &[a, b] in &pairs {
            count[a as usize + 1] += 1;
            count[b as usize + 1] += 1;
        }
        for i in 0..beads {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut incident = vec![(0, 0.0); 2 * pairs.len()];
        for (k, &[a, b]) in pairs.iter().enumerate() {
            for (bead, sign) in [(a, 1.0), (b, -1.0)] {
                incident[fill[bead as usize] as usize] = (k as u32, sign);
                fill[bead as usize] += 1;
            }
        }
        let n = pairs.len();
        Self {
            pairs,
            rest,
            stiffness,
            lj_length,
            period,
            start: count,
            incident,
            bond_force: vec![Vector::ZERO; n],
        }
    }

    pub fn linear_stiffness(&self, pos: &[Vector]) -> Vec<(f64, f64, Vector)> {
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
}

impl GelForce for BondTerm {
    fn name(&self) -> &'static str {
        "bond"
    }

    fn accumulate(&mut self, pos: &[Vector], force: &mut [Vector]) -> f64 {
        use rayon::prelude::*;
        let (k, l6, period) = (self.stiffness, self.lj_length.powi(6), self.period);
        // Pass 1, bond by bond (in parallel chunks): no writes to shared beads, so the square
        // roots and divisions of successive bonds overlap in the pipeline.
        let energies: Vec<f64> = self
            .bond_force
            .par_chunks_mut(CHUNK)
            .zip(self.pairs.par_chunks(CHUNK).zip(self.rest.par_chunks(CHUNK)))
            .map(|(out, (pairs, rest))| match period {
                Some(_) => bond_chunk(pairs, rest, pos, out, k, l6, period),
                None => bond_chunk(pairs, rest, pos, out, k, l6, None),
            })
            .collect();
        // Pass 2, bead by bead: each bead gathers its bonds in a fixed order.
        let (start, incident, bond_force) = (&self.start, &self.incident, &self.bond_force);
        force.par_chunks_mut(CHUNK).enumerate().for_each(|(c, chunk)| {
            for (j, f) in chunk.iter_mut().enumerate() {
                let i = c * CHUNK + j;
                for &(bond, sign) in &incident[start[i] as usize..start[i + 1] as usize] {
                    *f += bond_force[bond as usize] * sign;
                }
            }
        });
        energies.iter().sum()
    }
}

/// Forces and energy of a run of bonds; `period` is matched by the caller so that the
/// non-periodic loop carries no minimum-image rounding.
#[inline(always)]
fn bond_chunk(
    pairs: &[[u32; 2]],
    rest: &[f64],
    pos: &[Vector],
    out: &mut [Vector],
    k: f64,
    l6: f64,
    period: Option<f64>,
) -> f64 {
    let mut energy = 0.0;
    for ((&[a, b], &rest), out) in pairs.iter().zip(rest).zip(out) {
        let (a, b) = (a as usize, b as usize);
        let d = match period {
            Some(_) => separation(pos[a], pos[b], period),
            None => pos[b] - pos[a],
        };
        // One square root and one division per bond.
        let r2 = d.length_squared();
        let inv_r = 1.0 / r2.sqrt();
        let inv_r2 = inv_r * inv_r;
        let s6 = l6 * inv_r2 * inv_r2 * inv_r2;
        let stretch = r2 * inv_r - rest;
        energy += 0.5 * k * stretch * stretch - s6;
        // (dU/dr) / r with dU/dr = K (r - l) + 6 s6 / r.
        *out = d * ((k * stretch + 6.0 * s6 * inv_r) * inv_r);
    }
    energy
}

#[cfg(test)]
mod tests {
    use super::*;

    /// MODEL.md: r0 is about L - 6/(K L); the exact root must satisfy U'(r0) = 0.
    #[test]
    fn rest_length_is_the_stable_root() {
        let r0 = rest_length(2000.0, 1.0, 1.0).unwrap();
        assert!(bond_energy(2000.0, 1.0, 1.0, r0).1.abs() < 1e-9);
        // First-order estimate; the second-order correction is ~ 42*6^2/K^3 relative ~ 1e-6.
        assert!((r0 - (1.0 - 6.0 / 2000.0)).abs() < 1e-4, "r0 = {r0}");
        assert!(rest_length(50.0, 1.0, 1.0).is_none(), "K = 50 cannot hold the r^-6 term");
    }
}
