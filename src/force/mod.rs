//! Force terms, LAMMPS-style: each term adds its forces into a force array and returns its
//! energy, so every term can be checked against a finite-difference gradient of that energy.
//!
//! - `bond`: the network's springs with the paper's -(L/r)^6 term (eq. 5);
//! - `cohesion`: optional -(L/r)^6 between non-bonded beads;
//! - `coupling`: the (sigma/r)^12 gel-cylinder repulsion (eqs. 5-6), equal and opposite;
//! - `soft_contact`: the paper's (2R/r)^12 cylinder-cylinder pair, for `contact = "soft"`.

pub mod bond;
pub mod cohesion;
pub mod coupling;
pub mod soft_contact;

use rapier2d_f64::math::Vector;

/// A force term acting among the gel's beads only.
pub trait GelForce: Send {
    /// The name used in error messages (`non-finite value ... after the bond stage`).
    fn name(&self) -> &'static str;
    /// Adds this term's forces on `pos` into `force` and returns its energy.
    fn accumulate(&mut self, pos: &[Vector], force: &mut [Vector]) -> f64;
}

/// Body force on every bead (gravity on the gel, off by default).
pub struct BodyForce(pub Vector);

impl GelForce for BodyForce {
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
}
