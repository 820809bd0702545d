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

/// Below this many bonds one thread does the work in one pass (on the paper's 4.7k-bead gel
/// that is 1.6x less CPU than two parallel passes). Above it the work is split into chunks of
/// `CHUNK` bonds (or beads). Both choices depend only on the system size, never on the number
/// of threads, so results are bit-identical with any number of threads.
pub const PARALLEL_MIN_BONDS: usize = 100_000;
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
        if self.pairs.len() < PARALLEL_MIN_BONDS {
            self.accumulate_serial(pos, force)
        } else {
            self.accumulate_parallel(pos, force)
        }
    }
}

impl BondTerm {
    /// One pass, scattering each bond's force to its two beads.
    pub fn accumulate_serial(&mut self, pos: &[Vector], force: &mut [Vector]) -> f64 {
        let (k, l6, period) = (self.stiffness, self.lj_length.powi(6), self.period);
        let mut energy = 0.0;
        let mut kernel = |period: Option<f64>| {
            for (&[a, b], &rest) in self.pairs.iter().zip(&self.rest) {
                let (a, b) = (a as usize, b as usize);
                let (e, f) = bond_force(pos[a], pos[b], rest, k, l6, period);
                energy += e;
                force[a] += f;
                force[b] -= f;
            }
        };
        // Matched so that the non-periodic loop carries no minimum-image rounding.
        match period {
            Some(_) => kernel(period),
            None => kernel(None),
        }
        energy
    }

    /// Two passes in parallel chunks: bond by bond with no writes to shared beads, then bead
    /// by bead, each bead gathering its bonds in a fixed order.
    pub fn accumulate_parallel(&mut self, pos: &[Vector], force: &mut [Vector]) -> f64 {
        use rayon::prelude::*;
        let (k, l6, period) = (self.stiffness, self.lj_length.powi(6), self.period);
        let energies: Vec<f64> = self
            .bond_force
            .par_chunks_mut(CHUNK)
            .zip(self.pairs.par_chunks(CHUNK).zip(self.rest.par_chunks(CHUNK)))
            .map(|(out, (pairs, rest))| {
                let mut energy = 0.0;
                for ((&[a, b], &rest), out) in pairs.iter().zip(rest).zip(out) {
                    let (e, f) = bond_force(pos[a as usize], pos[b as usize], rest, k, l6, period);
                    energy += e;
                    *out = f;
                }
                energy
            })
            .collect();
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
