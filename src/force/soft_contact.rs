//! The paper's cylinder-cylinder pair energy (eq. 6), U(r) = ((Ri + Rj)/r)^12, cut at
//! `cutoff_factor (Ri + Rj)` and shifted; used instead of Rapier contacts with `contact = "soft"`.

use rapier2d_f64::math::Vector;

use super::coupling::wall_energy;
use super::{Body, CylinderForce};
use crate::geometry::{separation, SpaceVector};

/// The soft pair between every two of `bodies` into `force` (and, if given, the torques about
/// their centres into `torque`), in a box with `periods`, its cutoff `cutoff_factor` (Ri + Rj);
/// returns the energy. r is the distance between the bodies' axes: their centres for cylinders
/// and spheres (no torque), the closest points of the axis segments for rods, where the pair's
/// force acts.
pub fn soft_pairs<V: SpaceVector>(
    bodies: &[Body<V>],
    force: &mut [V],
    mut torque: Option<&mut [V::Angular]>,
    cutoff_factor: f64,
    periods: V::Periods,
) -> f64 {
    let mut energy = 0.0;
    for i in 0..bodies.len() {
        for j in i + 1..bodies.len() {
            let sigma = bodies[i].radius + bodies[j].radius;
            let cutoff = cutoff_factor * sigma;
            let centres = separation(bodies[i].pos, bodies[j].pos, periods);
            let (ui, uj) = (bodies[i].half_axis, bodies[j].half_axis);
            let points = (ui == V::ZERO && uj == V::ZERO).then_some((V::ZERO, centres));
            let (pi, pj) = points.unwrap_or_else(|| closest_points(ui, centres, uj));
            let d = pj - pi;
            let r = d.length_squared().sqrt();
            if r < cutoff {
                let (e, push) = wall_energy(sigma, cutoff, r);
                energy += e;
                let f = d * (push / r);
                force[j] += f;
                force[i] -= f;
                if let Some(t) = torque.as_deref_mut() {
                    t[i] += pi.cross(-f);
                    t[j] += (pj - centres).cross(f);
                }
            }
        }
    }
    energy
}

/// The closest points of the segment [-u1, u1] and the segment [d - u2, d + u2] (either may be
/// a point: a zero half axis), by the clamped minimisation of |d + t u2 - s u1|^2 over s, t in
/// [-1, 1] (after Ericson, Real-Time Collision Detection, 5.1.9).
pub fn closest_points<V: SpaceVector>(u1: V, d: V, u2: V) -> (V, V) {
    let (a, e) = (u1.length_squared(), u2.length_squared());
    let (c, f) = (u1.dot(d), u2.dot(d));
    // Minimise |d + t u2 - s u1|^2: the normal equations are a s - b t = c, b s - e t = f.
    let (s, t) = if a == 0.0 && e == 0.0 {
        (0.0, 0.0)
    } else if a == 0.0 {
        (0.0, (-f / e).clamp(-1.0, 1.0))
    } else if e == 0.0 {
        ((c / a).clamp(-1.0, 1.0), 0.0)
    } else {
        let b = u1.dot(u2);
        let denom = a * e - b * b;
        // Parallel axes (denom 0): any s gives a closest pair; take the middle.
        let s = if denom > 0.0 { ((c * e - b * f) / denom).clamp(-1.0, 1.0) } else { 0.0 };
        let t = (b * s - f) / e;
        if t < -1.0 {
            (((c - b) / a).clamp(-1.0, 1.0), -1.0)
        } else if t > 1.0 {
            (((c + b) / a).clamp(-1.0, 1.0), 1.0)
        } else {
            (s, t)
        }
    };
    (u1 * s, d + u2 * t)
}

/// The soft pair between every two bodies (`V` the dimension's vector; 2D by default).
pub struct SoftContact<V: SpaceVector = Vector> {
    /// Cutoff in units of the summed radii Ri + Rj.
    pub cutoff_factor: f64,
    /// The box's periods, with periodic walls.
    pub period: V::Periods,
}

impl<V: SpaceVector> CylinderForce<V> for SoftContact<V> {
    fn name(&self) -> &'static str {
        "soft contact"
    }

    fn accumulate(&mut self, bodies: &[Body<V>], force: &mut [V], torque: &mut [V::Angular]) -> f64 {
        soft_pairs(bodies, force, Some(torque), self.cutoff_factor, self.period)
    }

    /// At touching, r = Ri + Rj = s, U'' = 156 / s^2; a disk touches at most six others, so
    /// by Gershgorin its row of M^-1 H is at most 12 U'' / m (the same at any r >= s). (A
    /// sphere in 3D touches at most twelve: the bound's 12 is then 24, and a rod's turn adds the
    /// 3x of its lever, as in the coupling.)
    fn max_mode_rate(&self, bodies: &[Body<V>]) -> f64 {
        let mut worst: f64 = 0.0;
        for (i, a) in bodies.iter().enumerate() {
            for b in &bodies[i + 1..] {
                let s = a.radius + b.radius;
                let contacts = if V::DIM == 2 { 12.0 } else { 24.0 };
                let turn = if a.half_axis != V::ZERO || b.half_axis != V::ZERO { 3.0 } else { 1.0 };
                worst = worst.max(turn * contacts * 156.0 / (s * s) / a.mass.min(b.mass));
            }
        }
        worst
    }
}
