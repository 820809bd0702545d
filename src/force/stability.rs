//! The time-step bound: leap-frog is stable while omega_max dt < 2, omega_max^2 the largest
//! eigenvalue of M^-1 H (H the Hessian of the energy, restricted to mobile components). Each
//! force term bounds its own share (`GelForce::max_mode_rate`, ...); the eigenvalue of a sum
//! of symmetric terms is at most the sum of theirs (Weyl), so the shares add. (Centred damping
//! does not change the bound.)
//!
//! The bond network's share, by far the largest, comes from one of two estimates:
//! - `band_edge_rate`, when every bond is a translate of a few stencil bonds (the built
//!   lattices, before any load): the largest
//!   eigenvalue of the infinite lattice's dynamical matrix (a compressed bond's negative
//!   transverse term left out, which can only raise it). It is an upper bound for the
//!   finite gel: each bond's Hessian block is positive semi-definite then, so dropping the bonds
//!   past a free edge can only lower the spectrum, pinning a component takes a principal
//!   submatrix (Cauchy interlacing), and a periodic gel's modes are a subset of the lattice's
//!   plane waves. It costs one pass over the bonds, so start-up stays short on 1M beads.
//! - `power_iteration_rate` otherwise (a deformed or irregular network): it converges from
//!   below, and the caller adds a margin.

use std::f64::consts::TAU;

use rapier2d_f64::math::Vector;

use super::law::bond_energy;
use crate::gel::Gel;
use crate::geometry::separation;
use crate::util::SplitMix64;

/// The leap-frog's largest stable time step for a summed omega_max^2 of `rate`.
pub(crate) fn time_step_bound(rate: f64) -> f64 {
    2.0 / rate.sqrt()
}

/// A bond network as the estimates read it, borrowed from a `BondTerm` or a built lattice.
pub(crate) struct BondList<'a> {
    /// Bonded pairs.
    pub pairs: &'a [[u32; 2]],
    /// Rest length of bond i.
    pub rest: &'a dyn Fn(usize) -> f64,
    /// Spring constant K.
    pub stiffness: f64,
    /// L of the -(L/r)^6 term.
    pub lj_length: f64,
    /// Period in x, with periodic walls.
    pub period: Option<f64>,
}

/// Power iteration's steps and the margin over its estimate (it converges from below).
pub(crate) const POWER_ITERATIONS: usize = 300;
pub(crate) const POWER_MARGIN: f64 = 1.05;

/// One class of bonds: the separation from the lower-id bead to the other, and the bond's
/// Hessian block k u u^T + t (I - u u^T).
#[derive(Debug, Clone, Copy)]
struct StencilBond {
    d: Vector,
    rest: f64,
    along: f64,
    across: f64,
}

/// Bonds of one stencil at most (the square lattice with diagonals has four per bead).
const MAX_STENCIL: usize = 6;

/// Phase samples per reciprocal axis, a multiple of 6 so that the high-symmetry points of the
/// triangular and square lattices (phases pi, 2 pi / 3, pi / 2) are samples. The maximum
/// sits at one of them for both lattices; elsewhere a smooth maximum between samples is
/// missed by (pi / 384)^2 / 2 ~ 3e-5 of the band width at most, covered by `SAMPLING_MARGIN`.
const PHASE_SAMPLES: usize = 384;
const SAMPLING_MARGIN: f64 = 1.0e-3;

/// omega_max^2 of the infinite lattice whose bonds are this gel's, if the gel is one: every
/// bond a translate of one of a few stencil bonds (same rest length) with a non-negative
/// along-bond stiffness (negative tensions are dropped, see below). `None` otherwise (the caller falls back to
/// power iteration). See the module's first lines for why this bounds the finite gel.
pub(crate) fn band_edge_rate(gel: &Gel, bonds: &BondList) -> Option<f64> {
    let scale = (0..bonds.pairs.len()).map(|i| (bonds.rest)(i)).fold(0.0, f64::max);
    if bonds.pairs.is_empty() || scale.is_nan() || scale <= 0.0 {
        return None;
    }
    let stencil = stencil_of(gel, bonds, scale)?;
    let steps = lattice_steps(&stencil, scale)?;
    Some(dynamical_matrix_maximum(&stencil, &steps) / gel.mass * (1.0 + SAMPLING_MARGIN))
}

/// The stencil bonds of which every bond is a translate (`scale` the largest rest length);
/// `None` if two translates differ in rest length, there are more than `MAX_STENCIL` of them,
/// or one's along-bond stiffness is negative.
fn stencil_of(gel: &Gel, bonds: &BondList, scale: f64) -> Option<Vec<StencilBond>> {
    let same = |a: Vector, b: Vector| (a - b).length() <= 1e-9 * scale;
    let l6 = bonds.lj_length.powi(6);
    let mut stencil: Vec<StencilBond> = Vec::new();
    for (i, &[a, b]) in bonds.pairs.iter().enumerate() {
        let rest = (bonds.rest)(i);
        let d = separation(gel.position(a as usize), gel.position(b as usize), bonds.period);
        if let Some(c) = stencil.iter().find(|c| same(c.d, d) || same(c.d, -d)) {
            if (c.rest - rest).abs() > 1e-12 * scale {
                return None;
            }
            continue;
        }
        if stencil.len() == MAX_STENCIL {
            return None;
        }
        let r = d.length();
        let (_, du) = bond_energy(bonds.stiffness, rest, l6, r);
        // A compressed bond (the square lattice's diagonals, rest sqrt 2 l on a spacing below
        // l) has a negative transverse term t (I - u u^T): semi-definite negative, so dropping
        // it can only raise the spectrum, and the band edge of the rest still bounds the gel.
        let (along, across) = (bonds.stiffness - 42.0 * l6 / r.powi(8), (du / r).max(0.0));
        if along.is_nan() || along < 0.0 {
            return None;
        }
        stencil.push(StencilBond { d, rest, along, across });
    }
    Some(stencil)
}

/// Each stencil bond as integer steps (n1, n2) along two primitive vectors: the shortest
/// bond and the shortest one not parallel to it. `None` unless every stencil bond is an
/// integer combination of them (a Bravais lattice).
fn lattice_steps(stencil: &[StencilBond], scale: f64) -> Option<Vec<(f64, f64)>> {
    let mut by_length = stencil.to_vec();
    by_length.sort_by(|p, q| p.d.length().total_cmp(&q.d.length()));
    let a1 = by_length[0].d;
    let a2 = by_length.iter().map(|c| c.d).find(|d| a1.perp_dot(*d).abs() > 1e-6 * scale * scale)?;
    let det = a1.perp_dot(a2);
    let mut steps: Vec<(f64, f64)> = Vec::with_capacity(stencil.len());
    for c in stencil {
        let (n1, n2) = (c.d.perp_dot(a2) / det, a1.perp_dot(c.d) / det);
        if (n1 - n1.round()).abs() > 1e-6 || (n2 - n2.round()).abs() > 1e-6 {
            return None;
        }
        steps.push((n1.round(), n2.round()));
    }
    Some(steps)
}

/// The largest eigenvalue of m D(q) over the sampled phases: D(q) = (1/m) sum over stencil
/// bonds of 2 (1 - cos(q . d)) P_d (each bond is the pair of neighbours +d and -d);
/// q . d = n1 theta1 + n2 theta2 with theta_i = q . a_i on the torus.
fn dynamical_matrix_maximum(stencil: &[StencilBond], steps: &[(f64, f64)]) -> f64 {
    let blocks: Vec<[f64; 3]> = stencil
        .iter()
        .map(|c| {
            let u = c.d / c.d.length();
            let (k, t) = (c.along, c.across);
            [t + (k - t) * u.x * u.x, (k - t) * u.x * u.y, t + (k - t) * u.y * u.y]
        })
        .collect();
    let mut best = 0.0f64;
    for i in 0..PHASE_SAMPLES {
        let theta1 = TAU * i as f64 / PHASE_SAMPLES as f64;
        for j in 0..PHASE_SAMPLES {
            let theta2 = TAU * j as f64 / PHASE_SAMPLES as f64;
            let mut m = [0.0; 3];
            for (&(n1, n2), p) in steps.iter().zip(&blocks) {
                let w = 2.0 * (1.0 - (n1 * theta1 + n2 * theta2).cos());
                m.iter_mut().zip(p).for_each(|(m, p)| *m += w * p);
            }
            let (mean, half) = (0.5 * (m[0] + m[2]), 0.5 * (m[0] - m[2]));
            best = best.max(mean + (half * half + m[1] * m[1]).sqrt());
        }
    }
    best
}

/// FCC phase samples per reciprocal axis (a multiple of 6, as `PHASE_SAMPLES`, so that the
/// high-symmetry phases are samples; the maximum of a stress-free slab sits at one of them).
const FCC_PHASE_SAMPLES: usize = 48;

/// The FCC lattice's nearest-neighbour half stencil as integer steps along its primitive
/// vectors a1 = a (1, 0, 0), a2 = a (1/2, 0, sqrt 3/2) (in the layer) and a3 = a (1/2,
/// sqrt(2/3), 1/(2 sqrt 3)) (to the layer above): 6 of the 12 bonds, the others their negatives.
const FCC_STEPS: [[f64; 3]; 6] =
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 1.0], [0.0, -1.0, 1.0]];

/// omega_max^2 of the infinite FCC lattice (the 3D front's slab, `gel::fcc`) of beads of
/// `mass` at spacing `a`, bonded to their 12 nearest neighbours by the bond law of `stiffness`
/// and `lj_length` (which is also the bonds' rest length, as for the straight bonds of 2D), with the sampling margin: the bound of `band_edge_rate` for the 3D slab
/// (a negative tension's transverse term left out, as there).
pub fn fcc_band_edge_rate(stiffness: f64, lj_length: f64, a: f64, mass: f64) -> f64 {
    let l6 = lj_length.powi(6);
    let (_, du) = bond_energy(stiffness, lj_length, l6, a);
    let (along, across) = (stiffness - 42.0 * l6 / a.powi(8), (du / a).max(0.0));
    let (s3, h) = (3f64.sqrt(), (2.0f64 / 3.0).sqrt());
    let primitive = [[1.0, 0.0, 0.0], [0.5, 0.0, 0.5 * s3], [0.5, h, 0.5 / s3]];
    // Each bond's block along u u^T + across (I - u u^T), as [xx, xy, xz, yy, yz, zz].
    let blocks: Vec<[f64; 6]> = FCC_STEPS
        .iter()
        .map(|n| {
            let d: [f64; 3] = std::array::from_fn(|c| (0..3).map(|i| n[i] * primitive[i][c]).sum());
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let u = d.map(|x| x / len);
            let (k, t) = (along, across);
            [
                t + (k - t) * u[0] * u[0],
                (k - t) * u[0] * u[1],
                (k - t) * u[0] * u[2],
                t + (k - t) * u[1] * u[1],
                (k - t) * u[1] * u[2],
                t + (k - t) * u[2] * u[2],
            ]
        })
        .collect();
    let phase = |i: usize| TAU * i as f64 / FCC_PHASE_SAMPLES as f64;
    let mut best = 0.0f64;
    for i in 0..FCC_PHASE_SAMPLES {
        for j in 0..FCC_PHASE_SAMPLES {
            for k in 0..FCC_PHASE_SAMPLES {
                let theta = [phase(i), phase(j), phase(k)];
                let mut m = [0.0; 6];
                for (n, p) in FCC_STEPS.iter().zip(&blocks) {
                    let w = 2.0 * (1.0 - (n[0] * theta[0] + n[1] * theta[1] + n[2] * theta[2]).cos());
                    m.iter_mut().zip(p).for_each(|(m, p)| *m += w * p);
                }
                best = best.max(largest_symmetric_eigenvalue(m));
            }
        }
    }
    best / mass * (1.0 + SAMPLING_MARGIN)
}

/// The largest eigenvalue of the symmetric 3 x 3 matrix [xx, xy, xz, yy, yz, zz], in closed
/// form (the trigonometric solution of its characteristic cubic).
fn largest_symmetric_eigenvalue(m: [f64; 6]) -> f64 {
    let [a, b, c, d, e, f] = m;
    let q = (a + d + f) / 3.0;
    let off = b * b + c * c + e * e;
    let p = (((a - q).powi(2) + (d - q).powi(2) + (f - q).powi(2) + 2.0 * off) / 6.0).sqrt();
    if p == 0.0 {
        return q;
    }
    let (a, d, f) = ((a - q) / p, (d - q) / p, (f - q) / p);
    let (b, c, e) = (b / p, c / p, e / p);
    let half_det = 0.5 * (a * (d * f - e * e) - b * (b * f - e * c) + c * (b * e - d * c));
    q + 2.0 * p * (half_det.clamp(-1.0, 1.0).acos() / 3.0).cos()
}

/// Estimated omega_max^2 of the bond network. Power iteration converges from below; the
/// caller adds a margin. The iteration runs on the stiffness blocks divided by the largest of
/// them (and the result is multiplied back), so that a huge K (1e160) does not overflow the
/// vector norms to infinity and report a rate of 0; a block that is not finite gives an
/// infinite rate, which the time-step check refuses.
pub(crate) fn power_iteration_rate(
    gel: &Gel,
    pairs: &[[u32; 2]],
    mut blocks: Vec<(f64, f64, Vector)>,
    iterations: usize,
) -> f64 {
    let mobility: Vec<Vector> = gel.mobilities().collect();
    let scale = blocks.iter().map(|&(k, t, _)| k.abs().max(t.abs())).fold(0.0, f64::max);
    if !scale.is_finite()
        || blocks.iter().any(|&(k, t, u)| !(k.is_finite() && t.is_finite() && u.is_finite()))
    {
        return f64::INFINITY;
    }
    if scale == 0.0 {
        return 0.0;
    }
    blocks.iter_mut().for_each(|(k, t, _)| {
        *k /= scale;
        *t /= scale;
    });
    let n = gel.len();
    let mut rng = SplitMix64::new(0x5eed);
    let mut v: Vec<Vector> =
        (0..n).map(|i| Vector::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5) * mobility[i]).collect();
    let mut hv = vec![Vector::ZERO; n];
    let mut lambda = 0.0;
    for _ in 0..iterations {
        let norm = v.iter().map(|x| x.length_squared()).sum::<f64>().sqrt();
        if norm == 0.0 {
            return 0.0;
        }
        v.iter_mut().for_each(|x| *x /= norm);
        hv.iter_mut().for_each(|x| *x = Vector::ZERO);
        for (&[a, b], &(k, t, u)) in pairs.iter().zip(&blocks) {
            let (a, b) = (a as usize, b as usize);
            let d = v[a] - v[b];
            // (k u u^T + t (I - u u^T)) d
            let along = u.dot(d);
            let f = u * (k * along) + (d - u * along) * t;
            hv[a] += f;
            hv[b] -= f;
        }
        for (h, m) in hv.iter_mut().zip(&mobility) {
            *h = *h * *m / gel.mass;
        }
        lambda = v.iter().zip(&hv).map(|(a, b)| a.dot(*b)).sum::<f64>();
        std::mem::swap(&mut v, &mut hv);
    }
    lambda * scale
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::force::bond::BondTerm;
    use crate::gel::lattice;
    use crate::gel::{LatticeKind, Walls};

    /// A triangular network of springs K has omega_max^2 = 6 K / m in the bulk (the M point of
    /// the Brillouin zone); with the small -(L/r)^6 softening and walls the estimate sits within
    /// a few percent below it.
    #[test]
    fn triangular_lattice_band_edge_is_near_6k_over_m() {
        let k = 2000.0;
        let r0 = crate::force::bond::rest_length(k, 1.0, 1.0).unwrap();
        let l = lattice::build(LatticeKind::Triangular, r0, 40.0, 20.0, Walls::Periodic);
        let bonds = BondTerm::new(l.bonds.clone(), l.bond_scale.clone(), k, 1.0, l.info.period, l.pos.len());
        let gel = Gel::from_lattice(&l, 1.0, 10.0);
        let rate = bonds.power_iteration_rate(&gel, 400);
        let exact = 6.0 * (k - 42.0 / r0.powi(8)); // along-bond curvature at r0 (tension 0)
        assert!(rate <= exact * 1.0001, "rate {rate} above the analytic band edge {exact}");
        assert!(rate > 0.95 * exact, "rate {rate} far below the band edge {exact}");
        // The band edge itself is the analytic value, to the sampling margin.
        let edge = band_edge_rate(&gel, &bonds.list(&|i| bonds.rest[i]))
            .expect("a built lattice is a Bravais lattice");
        assert!((edge / (exact * (1.0 + SAMPLING_MARGIN)) - 1.0).abs() < 1e-9, "band edge {edge} vs {exact}");
    }

    /// On every built lattice and wall the band edge bounds power iteration's estimate from
    /// above, and not by much: power iteration converges from below to the finite gel's
    /// largest eigenvalue, which the interlacing argument puts below the band edge; the walls
    /// cost a finite gel only a few % of it.
    #[test]
    fn band_edge_bounds_every_built_lattice() {
        let k = 2000.0;
        let r0 = crate::force::bond::rest_length(k, 1.0, 1.0).unwrap();
        for kind in [LatticeKind::Triangular, LatticeKind::Square] {
            for walls in [Walls::Pinned, Walls::Roller, Walls::Free, Walls::Periodic] {
                let l = lattice::build(kind, r0, 31.0, 12.0, walls);
                let bonds =
                    BondTerm::new(l.bonds.clone(), l.bond_scale.clone(), k, 1.0, l.info.period, l.pos.len());
                let gel = Gel::from_lattice(&l, 1.0, 10.0);
                let edge = band_edge_rate(&gel, &bonds.list(&|i| bonds.rest[i]))
                    .unwrap_or_else(|| panic!("{kind:?} {walls:?}: a built lattice is a Bravais lattice"));
                let power = bonds.power_iteration_rate(&gel, 2000);
                assert!(
                    power <= edge,
                    "{kind:?} {walls:?}: power iteration {power} above the band edge {edge}"
                );
                assert!(power > 0.9 * edge, "{kind:?} {walls:?}: power iteration {power} far below {edge}");
            }
        }
    }

    /// A deformed network is not a lattice: the estimate falls back to power iteration.
    #[test]
    fn a_deformed_gel_has_no_band_edge() {
        let k = 2000.0;
        let r0 = crate::force::bond::rest_length(k, 1.0, 1.0).unwrap();
        let l = lattice::build(LatticeKind::Triangular, r0, 20.0, 8.0, Walls::Pinned);
        let bonds = BondTerm::new(l.bonds.clone(), l.bond_scale.clone(), k, 1.0, l.info.period, l.pos.len());
        let mut gel = Gel::from_lattice(&l, 1.0, 10.0);
        let p = gel.position(40);
        gel.store.set_position(40, p + Vector::new(0.01, 0.02));
        assert!(band_edge_rate(&gel, &bonds.list(&|i| bonds.rest[i])).is_none());
    }

    /// The iteration is scale-free: K = 1e160 gives 1e157 times the rate of K = 1000 (to the
    /// last few digits: the -(L/r)^6 share differs, 1e-4 relative at K = 1000), not 0 from an
    /// overflowed norm (issue 10: `gel.stiffness=1e160` passed `check`).
    #[test]
    fn huge_stiffness_does_not_overflow_the_iteration() {
        let l = lattice::build(LatticeKind::Triangular, 1.0, 20.0, 10.0, Walls::Pinned);
        let gel = Gel::from_lattice(&l, 1.0, 10.0);
        let rate = |k: f64| {
            let bonds = BondTerm::new(l.bonds.clone(), l.bond_scale.clone(), k, 1.0, None, l.pos.len());
            bonds.power_iteration_rate(&gel, 200)
        };
        let (small, huge) = (rate(1000.0), rate(1e160));
        assert!(huge.is_finite() && huge > 0.0, "rate at K = 1e160 is {huge}");
        let ratio = huge / small / 1e157;
        assert!((ratio - 1.0).abs() < 0.05, "rate ratio {ratio} (times 1e157)");
    }
}
