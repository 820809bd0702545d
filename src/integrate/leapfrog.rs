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

use crate::gel::Gel;

/// Moves the beads one step; returns the largest displacement of the step and its bead (the
/// first one, in index order, so the answer does not depend on threads).
pub fn leapfrog_step(gel: &mut Gel, dt: f64) -> (f64, usize) {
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
    use crate::gel::lattice;
    use crate::gel::{LatticeKind, Walls};

    /// One free bead under a constant force reaches the terminal speed F/(m b) exactly, and its
    /// approach follows the exact discrete recursion of the formula above.
    #[test]
    fn terminal_velocity_is_f_over_mb() {
        let l = lattice::build(LatticeKind::Triangular, 1.0, 4.0, 2.0, Walls::Free);
        let mut gel = Gel::from_lattice(l, 2.0, 10.0);
        gel.mobility.iter_mut().for_each(|m| *m = Vector::ONE);
        for _ in 0..2000 {
            gel.force.iter_mut().for_each(|f| *f = Vector::new(3.0, 0.0));
            leapfrog_step(&mut gel, 0.01);
        }
        // The recursion converges geometrically with ratio (1-0.05)/(1+0.05): after 2000 steps the
        // residual is 0.905^2000 ~ 1e-87, so only rounding is left.
        assert!((gel.vel[0].x - 3.0 / (2.0 * 10.0)).abs() < 1e-12);
    }
}
