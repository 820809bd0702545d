//! Damped leap-frog for x'' = F/m - b x' (docs/model.md, "Time stepping"): second order in dt,
//! with the damping centred on the half steps so that it is second order too.
//!
//! ```text
//! v(n+1/2) = [ (1 - b dt/2) v(n-1/2) + dt F(n)/m ] / (1 + b dt/2)
//! x(n+1)   = x(n) + dt v(n+1/2)
//! ```
//!
//! Fixed components (walls, dish) have mobility 0 and never move.

use rapier2d_f64::math::Vector;

use crate::gel::ArrayBeads;

/// Moves the beads one step; returns the largest displacement of the step and its bead (the
/// first one, in index order, so the answer does not depend on threads).
pub fn leapfrog_step(gel: &mut ArrayBeads, dt: f64) -> (f64, usize) {
    use rayon::prelude::*;
    let half = 0.5 * gel.damping * dt;
    let step = Coefficients { dt, keep: (1.0 - half) / (1.0 + half), kick: dt / (gel.mass * (1.0 + half)) };
    // Bead by bead and independent, so chunks in parallel give the same bits as one loop; a
    // small gel stays on this thread (handing work to a pool costs more than it saves).
    let (speed2, bead) = if gel.len() < PARALLEL_MIN_BEADS {
        step.chunk(0, &mut gel.pos, &mut gel.vel, &gel.force, &gel.mobility)
    } else {
        let largest: Vec<(f64, usize)> = gel
            .pos
            .par_chunks_mut(CHUNK)
            .zip(gel.vel.par_chunks_mut(CHUNK))
            .zip(gel.force.par_chunks(CHUNK).zip(gel.mobility.par_chunks(CHUNK)))
            .enumerate()
            .map(|(c, ((pos, vel), (force, mobility)))| step.chunk(c * CHUNK, pos, vel, force, mobility))
            .collect();
        largest.into_iter().fold((0.0, 0), |a, b| if b.0.is_nan() || b.0 > a.0 { b } else { a })
    };
    (speed2.sqrt() * dt, bead)
}

/// Beads per parallel chunk, and the gel size from which chunks go to rayon's pool (about
/// where the bond kernel goes parallel too).
const CHUNK: usize = 16384;
const PARALLEL_MIN_BEADS: usize = 2 * CHUNK;

struct Coefficients {
    dt: f64,
    keep: f64,
    kick: f64,
}

impl Coefficients {
    /// Advances one run of beads starting at index `first`; returns its largest squared speed
    /// and where it is (a NaN is always reported).
    #[inline]
    fn chunk(
        &self,
        first: usize,
        pos: &mut [Vector],
        vel: &mut [Vector],
        force: &[Vector],
        mobility: &[Vector],
    ) -> (f64, usize) {
        let mut largest = (0.0, first);
        for (j, (((x, v), f), m)) in pos.iter_mut().zip(vel.iter_mut()).zip(force).zip(mobility).enumerate() {
            *v = (self.keep * *v + self.kick * *f) * *m;
            *x += self.dt * *v;
            let speed2 = v.length_squared();
            if speed2.is_nan() || speed2 > largest.0 {
                largest = (speed2, first + j);
            }
        }
        largest
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::force::bond::{rest_length, BondTerm};
    use crate::force::GelForce;
    use crate::gel::lattice;
    use crate::gel::{LatticeKind, Walls};
    use crate::util::SplitMix64;

    /// One free bead under a constant force reaches the terminal speed F/(m b) exactly, and its
    /// approach follows the exact discrete recursion of the formula above.
    #[test]
    fn terminal_velocity_is_f_over_mb() {
        let l = lattice::build(LatticeKind::Triangular, 1.0, 4.0, 2.0, Walls::Free);
        let mut gel = ArrayBeads::from_lattice(&l, 2.0, 10.0);
        gel.mobility.iter_mut().for_each(|m| *m = Vector::ONE);
        for _ in 0..2000 {
            gel.force.iter_mut().for_each(|f| *f = Vector::new(3.0, 0.0));
            leapfrog_step(&mut gel, 0.01);
        }
        // The recursion converges geometrically with ratio (1-0.05)/(1+0.05): after 2000 steps the
        // residual is 0.905^2000 ~ 1e-87, so only rounding is left.
        assert!((gel.vel[0].x - 3.0 / (2.0 * 10.0)).abs() < 1e-12);
    }

    /// Without damping, leap-frog conserves a shadow energy: the energy error oscillates but does
    /// not grow. A free 8x4 network (nothing pinned) with random initial velocities, 100,000 steps.
    #[test]
    fn undamped_leapfrog_energy_error_stays_bounded() {
        let k = 2000.0;
        let r0 = rest_length(k, 1.0, 1.0).unwrap();
        let l = lattice::build(LatticeKind::Triangular, r0, 8.0, 4.0, Walls::Free);
        let mut bonds = BondTerm::new(l.bonds.clone(), l.bond_scale.clone(), k, 1.0, None, l.pos.len());
        let mut gel = ArrayBeads::from_lattice(&l, 1.0, 0.0);
        gel.mobility.iter_mut().for_each(|m| *m = Vector::ONE);
        let mut rng = SplitMix64::new(11);
        gel.vel.iter_mut().for_each(|v| *v = Vector::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5) * 0.2);
        let dt = 0.005;
        let mut errors = Vec::new();
        let mut e0 = None;
        for step in 0..100_000 {
            // At step n: U and F at x(n); v(n) = mean of v(n-1/2) and v(n+1/2).
            gel.force.iter_mut().for_each(|f| *f = Vector::ZERO);
            let u = bonds.accumulate(&gel.pos, &mut gel.force);
            let before = gel.vel.clone();
            leapfrog_step(&mut gel, dt);
            if step % 100 == 0 {
                let ke: f64 =
                    gel.vel.iter().zip(&before).map(|(a, b)| (0.5 * (*a + *b)).length_squared()).sum::<f64>()
                        * 0.5;
                let e = u + ke;
                errors.push(e - *e0.get_or_insert(e));
            }
        }
        // Initial kinetic energy: velocities uniform in [-0.1, 0.1]^2, mean square 0.01/3 each.
        let ke0 = 0.5 * gel.len() as f64 * 2.0 * 0.01 / 3.0;
        let max_err = errors.iter().map(|e| e.abs()).fold(0.0, f64::max);
        let n = errors.len() / 10;
        let early: f64 = errors[..n].iter().sum::<f64>() / n as f64;
        let late: f64 = errors[errors.len() - n..].iter().sum::<f64>() / n as f64;
        // Leap-frog's energy error is bounded, O((omega dt)^2 / 8) of the energy in the fastest modes
        // (omega dt ~ 0.55 here): a few percent. 10 % of the initial kinetic energy is the bound; a
        // first-order integrator, or any stray damping, drifts by far more over 1e5 steps.
        assert!(max_err < 0.1 * ke0, "energy error {max_err} vs kinetic energy {ke0}");
        assert!((late - early).abs() < 0.02 * ke0, "energy drifts: early mean {early}, late mean {late}");
    }
}
