//! The paper's cylinder-cylinder pair energy (eq. 6), U(r) = ((Ri + Rj)/r)^12, cut at
//! `cutoff_factor (Ri + Rj)` and shifted; used instead of Rapier contacts with `contact = "soft"`.

use rapier2d_f64::math::Vector;

use super::coupling::wall_energy;
use super::{Body, CylinderForce};
use crate::geometry::{separation, SpaceVector};

/// The soft pair between every two of `bodies` (cylinders, spheres: centre distances) into
/// `force`, in a box with `periods`, its cutoff `cutoff_factor` (Ri + Rj); returns the energy.
/// Rods need the distance between their axis segments instead, which this does not measure.
pub fn soft_pairs<V: SpaceVector>(
    bodies: &[Body<V>],
    force: &mut [V],
    cutoff_factor: f64,
    periods: V::Periods,
) -> f64 {
    let mut energy = 0.0;
    for i in 0..bodies.len() {
        for j in i + 1..bodies.len() {
            let sigma = bodies[i].radius + bodies[j].radius;
            let cutoff = cutoff_factor * sigma;
            let d = separation(bodies[i].pos, bodies[j].pos, periods);
            let r = d.length_squared().sqrt();
            if r < cutoff {
                let (e, push) = wall_energy(sigma, cutoff, r);
                energy += e;
                let f = d * (push / r);
                force[j] += f;
                force[i] -= f;
            }
        }
    }
    energy
}

/// The soft pair between every two cylinders.
pub struct SoftContact {
    /// Cutoff in units of the summed radii Ri + Rj.
    pub cutoff_factor: f64,
    /// Period in x, with periodic walls.
    pub period: Option<f64>,
}

impl CylinderForce for SoftContact {
    fn name(&self) -> &'static str {
        "soft contact"
    }

    fn accumulate(&mut self, bodies: &[Body], force: &mut [Vector]) -> f64 {
        soft_pairs(bodies, force, self.cutoff_factor, self.period)
    }

    /// At touching, r = Ri + Rj = s, U'' = 156 / s^2; a disk touches at most six others, so
    /// by Gershgorin its row of M^-1 H is at most 12 U'' / m (the same at any r >= s).
    fn max_mode_rate(&self, bodies: &[Body]) -> f64 {
        let mut worst: f64 = 0.0;
        for (i, a) in bodies.iter().enumerate() {
            for b in &bodies[i + 1..] {
                let s = a.radius + b.radius;
                worst = worst.max(12.0 * 156.0 / (s * s) / a.mass.min(b.mass));
            }
        }
        worst
    }
}
