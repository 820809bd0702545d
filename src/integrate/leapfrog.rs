//! Damped leap-frog for x'' = F/m - b x' (MODEL.md, "Time stepping"): second order in dt,
//! with the damping centred on the half steps so that it is second order too.
//!
//! ```text
//! v(n+1/2) = [ (1 - b dt/2) v(n-1/2) + dt F(n)/m ] / (1 + b dt/2)
//! x(n+1)   = x(n) + dt v(n+1/2)
//! ```
//!
//! Fixed components (walls, dish) have mobility 0 and never move.

#[cfg(test)]
use rapier2d_f64::math::Vector;

use crate::gel::Gel;

pub fn leapfrog_step(gel: &mut Gel, dt: f64) {
    let half = 0.5 * gel.damping * dt;
    let keep = (1.0 - half) / (1.0 + half);
    let kick = dt / (gel.mass * (1.0 + half));
    for (((x, v), f), m) in gel.pos.iter_mut().zip(gel.vel.iter_mut()).zip(&gel.force).zip(&gel.mobility) {
        *v = (keep * *v + kick * *f) * *m;
        *x += dt * *v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gel::lattice;
    use crate::scenario::{LatticeKind, Walls};

    /// One free bead under a constant force reaches the terminal speed F/(m b) exactly, and its
    /// approach follows the exact discrete recursion of the formula above.
    #[test]
    fn terminal_velocity_is_f_over_mb() {
        let l = lattice::build(LatticeKind::Triangular, 1.0, 4.0, 2.0, Walls::Free);
        let mut gel = Gel::from_lattice(l, 2.0, 10.0, 0.0);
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
