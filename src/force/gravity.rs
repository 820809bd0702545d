//! Gravity on the gel's beads (off by default; the paper's eq. 4 has none): a uniform force
//! -m g in y on every bead, energy m g y.

use rapier2d_f64::math::Vector;

use super::GelForce;
use crate::gel::Gel;

/// A uniform force on every bead: the vector is the force on one bead (-m g in y).
pub struct GelGravity(pub Vector);

impl GelForce for GelGravity {
    fn name(&self) -> &'static str {
        "gel gravity"
    }

    fn accumulate(&mut self, pos: &[Vector], force: &mut [Vector]) -> f64 {
        let mut e = 0.0;
        for (p, f) in pos.iter().zip(force.iter_mut()) {
            *f += self.0;
            e -= self.0.dot(*p);
        }
        e
    }

    /// A uniform force has no stiffness.
    fn max_mode_rate(&self, _gel: &Gel) -> f64 {
        0.0
    }
}
