//! The time-step bound: leap-frog is stable while omega_max dt < 2, omega_max^2 the largest
//! eigenvalue of M^-1 H (H the Hessian of the energy, restricted to mobile components). Each
//! force term bounds its own share (`GelForce::max_mode_rate`, ...); the eigenvalue of a sum
//! of symmetric terms is at most the sum of theirs (Weyl), so the shares add. The bond
//! network's share, by far the largest, is found here by power iteration: no lattice factor is
//! assumed, so the square lattice, walls and pre-stress are all covered. (Centred damping does
//! not change the bound.)

use rapier2d_f64::math::Vector;

use crate::force::bond::BondTerm;
use crate::gel::Gel;
use crate::util::SplitMix64;

/// The leap-frog's largest stable time step for a summed omega_max^2 of `rate`.
pub(crate) fn time_step_bound(rate: f64) -> f64 {
    2.0 / rate.sqrt()
}

/// Estimated omega_max^2 of the bond network. Power iteration converges from below; the
/// caller adds a margin. The iteration runs on the stiffness blocks divided by the largest of
/// them (and the result is multiplied back), so that a huge K (1e160) does not overflow the
/// vector norms to infinity and report a rate of 0; a block that is not finite gives an
/// infinite rate, which the time-step check refuses.
pub(crate) fn power_iteration_rate(gel: &Gel, bonds: &BondTerm, iterations: usize) -> f64 {
    let pos: Vec<Vector> = gel.positions().collect();
    let mobility: Vec<Vector> = gel.mobilities().collect();
    let mut blocks = bonds.linear_stiffness(&pos);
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
        for (&[a, b], &(k, t, u)) in bonds.pairs.iter().zip(&blocks) {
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
        let rate = power_iteration_rate(&gel, &bonds, 400);
        let exact = 6.0 * (k - 42.0 / r0.powi(8)); // along-bond curvature at r0 (tension 0)
        assert!(rate <= exact * 1.0001, "rate {rate} above the analytic band edge {exact}");
        assert!(rate > 0.95 * exact, "rate {rate} far below the band edge {exact}");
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
            power_iteration_rate(&gel, &bonds, 200)
        };
        let (small, huge) = (rate(1000.0), rate(1e160));
        assert!(huge.is_finite() && huge > 0.0, "rate at K = 1e160 is {huge}");
        let ratio = huge / small / 1e157;
        assert!((ratio - 1.0).abs() < 0.05, "rate ratio {ratio} (times 1e157)");
    }
}
