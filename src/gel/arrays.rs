//! Beads as plain arrays in id order: the generic path's storage (the bond list and the
//! leap-frog of `crate::integrate` run on it), and the structured kernel's test reference.

use rapier2d_f64::math::Vector;

use super::lattice::Lattice;

/// Beads as plain arrays in id order: the generic path.
#[derive(Debug, Clone, PartialEq)]
pub struct ArrayBeads {
    /// Positions.
    pub pos: Vec<Vector>,
    /// Leap-frog velocities (after a step, v(n + 1/2)).
    pub vel: Vec<Vector>,
    /// Forces of this step.
    pub force: Vec<Vector>,
    /// Mobility per component (1 free, 0 held).
    pub mobility: Vec<Vector>,
    /// Mass of a bead.
    pub mass: f64,
    /// Damping b.
    pub damping: f64,
}

impl ArrayBeads {
    /// A lattice's beads at rest.
    pub fn from_lattice(l: &Lattice, mass: f64, damping: f64) -> Self {
        let n = l.pos.len();
        Self {
            pos: l.pos.clone(),
            vel: vec![Vector::ZERO; n],
            force: vec![Vector::ZERO; n],
            mobility: l.mobility.clone(),
            mass,
            damping,
        }
    }

    /// Number of beads.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Whether there is no bead.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
}
